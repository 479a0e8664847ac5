//! Cycle results: fuel, distance, energy flows and the statistics the report's QA/QC looks at
//! (engine efficiency, shifts, time in gear, lock-up share, fuel cut-off and deactivation time,
//! trace misses), accumulated step by step without allocation.

use serde::Serialize;

use crate::powertrain::{EnergyLedger, StepOut};
use crate::units::{L_PER_GAL, M_PER_MILE};

pub use crate::components::gearbox::MAX_GEARS;

/// Fuel and distance of one phase (bag) of a cycle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PhaseResult {
    /// Phase name.
    pub name: String,
    /// Distance driven (m).
    pub distance_m: f64,
    /// Fuel burned (kg).
    pub fuel_kg: f64,
}

/// Shift counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct ShiftCounts {
    /// Upshift events.
    pub up: u32,
    /// Downshift events.
    pub down: u32,
    /// All shift events.
    pub total: u32,
}

/// Result of one cycle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleResult {
    /// Cycle name.
    pub cycle: String,
    /// Duration (s).
    pub duration_s: f64,
    /// Distance driven (m).
    pub distance_m: f64,
    /// Distance of the trace (m).
    pub trace_distance_m: f64,
    /// Fuel burned (kg).
    pub fuel_kg: f64,
    /// Net battery energy drawn, `∫ V_oc·I dt` (J; Eq 13), negative when the cycle charged it.
    pub battery_j: f64,
    /// Traction battery SOC at the start and the end, where there is one.
    pub soc_start: Option<f64>,
    /// SOC at the end.
    pub soc_end: Option<f64>,
    /// A plug-in hybrid still charge-depleting at the end (it has not reached its
    /// charge-sustaining SOC in the cycle).
    pub charge_depleting_at_end: bool,
    /// Fuel volume (L).
    pub fuel_l: f64,
    /// Fuel consumption (L/100 km).
    pub l_per_100km: f64,
    /// Fuel consumption (gal/100 mi).
    pub gal_per_100mi: f64,
    /// Fuel economy (mpg).
    pub mpg: f64,
    /// CO2 (g/mi).
    pub co2_g_per_mi: f64,
    /// Per-phase fuel and distance.
    pub phases: Vec<PhaseResult>,
    /// Energy flows, when asked for (`None` otherwise).
    pub energy: Option<EnergyLedger>,
    /// Average engine efficiency: positive brake work over the fuel energy burned.
    pub engine_efficiency: f64,
    /// Shift events.
    pub shifts: ShiftCounts,
    /// Time in each gear (s), index 0 = first gear.
    pub time_in_gear_s: Vec<f64>,
    /// Share of the time the converter (or launch clutch) was locked while the vehicle moved.
    pub lockup_share: f64,
    /// Time with the fuel cut off (s).
    pub fuel_cut_s: f64,
    /// Time with cylinders deactivated (s).
    pub deac_s: f64,
    /// Time idling at standstill (s).
    pub idle_s: f64,
    /// Time with the engine stopped by stop-start (s).
    pub engine_off_s: f64,
    /// Distance driven before the engine first ran (m): 0 for an engine running from the start,
    /// `None` when it never ran (a plug-in's electric driving; the all-electric range).
    pub engine_first_on_m: Option<f64>,
    /// Time outside the ±2 mph band of the trace (s).
    pub trace_miss_s: f64,
    /// Distance driven while outside the band (m).
    pub trace_miss_distance_m: f64,
    /// Largest speed error (m/s).
    pub max_speed_error_mps: f64,
}

/// Accumulator filled by the step loop.
#[derive(Debug, Clone)]
pub struct Accumulator {
    pub(crate) energy: EnergyLedger,
    pub(crate) positive_engine_work_j: f64,
    pub(crate) fuel_kg: f64,
    pub(crate) battery_j: f64,
    pub(crate) distance_m: f64,
    pub(crate) phase_fuel_kg: Vec<f64>,
    pub(crate) phase_distance_m: Vec<f64>,
    /// Phase the steps are booked to now, and its fuel and distance not yet in the vectors above.
    pub(crate) phase: usize,
    pub(crate) phase_now_fuel_kg: f64,
    pub(crate) phase_now_distance_m: f64,
    pub(crate) shifts: ShiftCounts,
    pub(crate) gear_s: [f64; MAX_GEARS],
    pub(crate) locked_moving_s: f64,
    pub(crate) fuel_cut_s: f64,
    pub(crate) deac_s: f64,
    pub(crate) idle_s: f64,
    pub(crate) engine_off_s: f64,
    /// Distance driven before the step in which the engine first ran (m).
    pub(crate) engine_first_on_m: Option<f64>,
    pub(crate) miss_s: f64,
    pub(crate) miss_m: f64,
    pub(crate) max_err: f64,
}

impl Accumulator {
    /// An empty accumulator for a cycle of `n_phases` phases.
    pub fn new(n_phases: usize) -> Self {
        Self {
            energy: EnergyLedger::default(),
            positive_engine_work_j: 0.0,
            fuel_kg: 0.0,
            battery_j: 0.0,
            distance_m: 0.0,
            phase_fuel_kg: vec![0.0; n_phases.max(1)],
            phase_distance_m: vec![0.0; n_phases.max(1)],
            phase: 0,
            phase_now_fuel_kg: 0.0,
            phase_now_distance_m: 0.0,
            shifts: ShiftCounts::default(),
            gear_s: [0.0; MAX_GEARS],
            locked_moving_s: 0.0,
            fuel_cut_s: 0.0,
            deac_s: 0.0,
            idle_s: 0.0,
            engine_off_s: 0.0,
            engine_first_on_m: None,
            miss_s: 0.0,
            miss_m: 0.0,
            max_err: 0.0,
        }
    }

    /// Books the following steps to phase `phase` (index into the cycle's phases; past the last
    /// means the last).
    pub fn set_phase(&mut self, phase: usize) {
        let p = phase.min(self.phase_fuel_kg.len() - 1);
        if p != self.phase {
            self.flush_phase();
            self.phase = p;
        }
    }

    /// Moves the running sums of the phase into its totals and the cycle's (the step adds to the
    /// running sums only).
    fn flush_phase(&mut self) {
        self.phase_fuel_kg[self.phase] += self.phase_now_fuel_kg;
        self.phase_distance_m[self.phase] += self.phase_now_distance_m;
        self.fuel_kg += self.phase_now_fuel_kg;
        self.distance_m += self.phase_now_distance_m;
        self.phase_now_fuel_kg = 0.0;
        self.phase_now_distance_m = 0.0;
    }

    /// Adds one step, to the phase of [`Self::set_phase`]: `v` the speed at its start,
    /// `trace_v_next` the trace's speed at its end, `band` the miss tolerance (m/s); with `ENERGY`,
    /// its energy flows.
    #[inline(always)]
    pub fn add<const ENERGY: bool>(
        &mut self,
        o: &StepOut,
        v: f64,
        trace_v_next: f64,
        dt: f64,
        band: f64,
    ) {
        if ENERGY {
            self.energy.add(&o.energy);
        }
        if o.engine_work_j > 0.0 {
            self.positive_engine_work_j += o.engine_work_j;
        }
        let d = 0.5 * (v + o.v_next) * dt;
        self.phase_now_fuel_kg += o.fuel_kg;
        self.battery_j += o.battery_j;
        if !o.engine_off && self.engine_first_on_m.is_none() {
            // The distance before this step: the finished phases' and this phase's so far.
            self.engine_first_on_m = Some(self.distance_m + self.phase_now_distance_m);
        }
        self.phase_now_distance_m += d;
        if o.shift_started {
            if o.upshift {
                self.shifts.up += 1;
            } else {
                self.shifts.down += 1;
            }
        }
        if o.v_next > 0.0 || v > 0.0 {
            self.gear_s[(o.gear.max(1) - 1).min(MAX_GEARS - 1)] += dt;
            if o.locked {
                self.locked_moving_s += dt;
            }
        }
        if o.fuel_cut {
            self.fuel_cut_s += dt;
        }
        if o.deac {
            self.deac_s += dt;
        }
        if o.idling {
            self.idle_s += dt;
        }
        if o.engine_off {
            self.engine_off_s += dt;
        }
        let err = (o.v_next - trace_v_next).abs();
        if err > self.max_err {
            self.max_err = err;
        }
        if err > band {
            self.miss_s += dt;
            self.miss_m += d;
        }
    }

    /// Final figures. `trace_distance_m` is the trace's own distance; `density` (kg/m³) and
    /// `co2_per_kg` (kg CO2 per kg fuel) come from the fuel; `lhv` (J/kg) for the engine efficiency;
    /// `energy` tells whether the energy flows were booked.
    #[allow(clippy::too_many_arguments)]
    pub fn finish(
        &mut self,
        cycle: &str,
        duration_s: f64,
        trace_distance_m: f64,
        phase_names: &[String],
        n_gears: usize,
        density: f64,
        lhv: f64,
        co2_per_kg: f64,
        energy: bool,
    ) -> CycleResult {
        self.flush_phase();
        // Time moving is the sum of the time in each gear, and every shift is up or down.
        let moving_s: f64 = self.gear_s.iter().sum();
        self.shifts.total = self.shifts.up + self.shifts.down;
        let fuel_l = self.fuel_kg / density * 1000.0;
        let km = self.distance_m / 1000.0;
        let mi = self.distance_m / M_PER_MILE;
        let gal = fuel_l / L_PER_GAL;
        let phases = self
            .phase_fuel_kg
            .iter()
            .zip(&self.phase_distance_m)
            .enumerate()
            .map(|(i, (f, d))| PhaseResult {
                name: phase_names
                    .get(i)
                    .cloned()
                    .unwrap_or_else(|| cycle.to_string()),
                distance_m: *d,
                fuel_kg: *f,
            })
            .collect();
        CycleResult {
            cycle: cycle.to_string(),
            duration_s,
            distance_m: self.distance_m,
            trace_distance_m,
            fuel_kg: self.fuel_kg,
            battery_j: self.battery_j,
            soc_start: None,
            soc_end: None,
            charge_depleting_at_end: false,
            fuel_l,
            l_per_100km: if km > 0.0 {
                fuel_l / km * 100.0
            } else {
                f64::NAN
            },
            gal_per_100mi: if mi > 0.0 { gal / mi * 100.0 } else { f64::NAN },
            mpg: if gal > 0.0 { mi / gal } else { f64::INFINITY },
            co2_g_per_mi: if mi > 0.0 {
                self.fuel_kg * co2_per_kg * 1000.0 / mi
            } else {
                f64::NAN
            },
            phases,
            energy: energy.then_some(self.energy),
            engine_efficiency: if self.fuel_kg > 0.0 {
                self.positive_engine_work_j / (self.fuel_kg * lhv)
            } else {
                0.0
            },
            shifts: self.shifts,
            time_in_gear_s: self.gear_s[..n_gears.clamp(1, MAX_GEARS)].to_vec(),
            lockup_share: if moving_s > 0.0 {
                self.locked_moving_s / moving_s
            } else {
                0.0
            },
            fuel_cut_s: self.fuel_cut_s,
            deac_s: self.deac_s,
            idle_s: self.idle_s,
            engine_off_s: self.engine_off_s,
            engine_first_on_m: self.engine_first_on_m,
            trace_miss_s: self.miss_s,
            trace_miss_distance_m: self.miss_m,
            max_speed_error_mps: self.max_err,
        }
    }
}
