//! The battery-electric vehicle's test (report "Battery Electric Vehicles": "start the battery at
//! full SOC and run until minimum SOC is reached"), as SAE J1634's multi-cycle test (MCT) runs it
//! (40 CFR 600.116-12(a); `../shared/data/cycles/J1634_MCT.md`): UDDS, HWFET, UDDS, a mid-test
//! constant-speed cycle (CSC), UDDS, HWFET, UDDS and an end-of-test CSC driven until the battery
//! is spent, on one battery from a full charge.
//!
//! - The soaks between segments are not driven (the simulation is hot, as all of the report's).
//! - The CSC's speed is 65 mph: J1634's usual cruise, which the shared note could not verify; its
//!   ramps in and out are not driven (the segments start and end at speed).
//! - The mid-test CSC is as long as leaves the rest of the test the energy of the three fixed
//!   cycles before it plus 20 % (the tester's choice the note describes: "so that the rest of the
//!   sequence can still be completed"); none when there is not that much.
//! - The test ends in the step where the SOC reaches the bottom of its window, where the battery
//!   can give nothing more (`Battery::max_discharge_power_w`): the usable battery energy (UBE) is
//!   all the net energy `∫ V_oc I dt` drawn (Eq 13) to the end of that step.
//! - Each cycle's consumption (DC, at the battery) is the mean over its runs (four UDDS, two
//!   HWFET), net energy over distance; the combined figure weighs city and highway 55/45 (Eq 3);
//!   each range is the UBE over that consumption ("determined using both the energy consumption
//!   of the cycle and the usable battery energy"); the wall (AC) figures divide by the battery's
//!   and the charger's efficiencies (Eq 19: 0.99 and 0.88 unless the file gives others).

use crate::cycle::{BuiltinCycle, DriveCycle};
use crate::error::{Error, Result};
use crate::powertrain::Powertrain;
use crate::sim::{simulate, CycleResult, SimOptions, Trace};
use crate::units::mph_to_mps;
use crate::vehicle::Vehicle;

/// The constant-speed cycles' speed (mph).
pub const CSC_SPEED_MPH: f64 = 65.0;
/// The constant-speed cycles are driven in pieces of this length (s).
const CSC_PIECE_S: f64 = 600.0;
/// The mid-test CSC leaves the rest of the test this share more than the three fixed cycles
/// before it used.
const MID_CSC_MARGIN: f64 = 0.2;
/// Most constant-speed pieces of one CSC (100 h at 65 mph: no pack of the tree lasts that long).
const MAX_PIECES: usize = 600;

/// One driven segment of the test.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Segment {
    /// `udds`, `hwfet`, `csc_mid` or `csc_end`.
    pub name: String,
    /// Distance driven (m).
    pub distance_m: f64,
    /// Net battery energy `∫ V_oc I dt` (J).
    pub battery_j: f64,
    /// Time driven (s).
    pub duration_s: f64,
    /// SOC at its start and end.
    pub soc: (f64, f64),
}

impl Segment {
    /// A segment not yet driven, from SOC `soc`.
    fn starting(name: &str, soc: f64) -> Self {
        Self {
            name: name.into(),
            distance_m: 0.0,
            battery_j: 0.0,
            duration_s: 0.0,
            soc: (soc, soc),
        }
    }

    /// Adds a driven piece that ended at SOC `end`.
    fn add(&mut self, r: &CycleResult, end: f64) {
        self.distance_m += r.distance_m;
        self.battery_j += r.battery_j;
        self.duration_s += r.duration_s;
        self.soc.1 = end;
    }
}

/// The MCT's results.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BevTest {
    /// The segments in the order driven.
    pub segments: Vec<Segment>,
    /// Usable battery energy: the net energy drawn over the whole test (J, DC).
    pub usable_battery_j: f64,
    /// What recharging it takes from the wall (J, AC; Eq 19).
    pub recharge_ac_j: f64,
    /// DC consumption (J/m): UDDS, HWFET, combined 55/45.
    pub dc_j_per_m: (f64, f64, f64),
    /// AC (wall) consumption (J/m), same order.
    pub ac_j_per_m: (f64, f64, f64),
    /// Range (m): UDDS, HWFET, combined.
    pub range_m: (f64, f64, f64),
    /// Distance the test drove (m).
    pub test_distance_m: f64,
    /// SOC at the start and at the end of the test.
    pub soc: (f64, f64),
    /// The bottom of the SOC window, where the test ends.
    pub soc_min: f64,
}

/// Runs the MCT at step `dt_s` from a full charge.
pub fn run_bev_test(veh: &Vehicle, dt_s: f64) -> Result<BevTest> {
    let Powertrain::Bev(b) = &veh.powertrain else {
        return Err(Error::param(
            "procedure",
            "powertrain",
            format!(
                "the J1634 test is for a BEV, not a `{}` vehicle",
                veh.powertrain.kind()
            ),
        ));
    };
    crate::sim::check_step(dt_s)?;
    let (soc_min, soc_max) = b.battery.soc_window();
    let (eta_ess, eta_charger) = b.charge_efficiencies;
    let mut t = Mct {
        veh,
        dt_s,
        soc: soc_max,
        soc_min,
        segments: Vec::new(),
    };
    let udds = BuiltinCycle::Udds;
    let hwfet = BuiltinCycle::Hwfet;
    t.cycle(udds)?;
    t.cycle(hwfet)?;
    t.cycle(udds)?;
    // The mid-test CSC: the energy left, less what the remaining fixed cycles need and a margin.
    let fixed3: f64 = t.segments.iter().map(|s| s.battery_j).sum();
    let left = b.battery.energy_between_j(soc_min, t.soc);
    let mid = left - (1.0 + MID_CSC_MARGIN) * fixed3;
    if mid > 0.0 {
        t.csc_mid(mid)?;
    }
    t.cycle(udds)?;
    t.cycle(hwfet)?;
    t.cycle(udds)?;
    t.csc_end()?;

    let ube: f64 = t.segments.iter().map(|s| s.battery_j).sum();
    let mean = |name: &str| {
        let (e, d) = t
            .segments
            .iter()
            .filter(|s| s.name == name)
            .fold((0.0, 0.0), |(e, d), s| (e + s.battery_j, d + s.distance_m));
        e / d
    };
    let (ec_u, ec_h) = (mean("udds"), mean("hwfet"));
    let ec_c = 0.55 * ec_u + 0.45 * ec_h;
    let ac = 1.0 / (eta_ess * eta_charger);
    Ok(BevTest {
        usable_battery_j: ube,
        recharge_ac_j: ube * ac,
        dc_j_per_m: (ec_u, ec_h, ec_c),
        ac_j_per_m: (ec_u * ac, ec_h * ac, ec_c * ac),
        range_m: (ube / ec_u, ube / ec_h, ube / ec_c),
        test_distance_m: t.segments.iter().map(|s| s.distance_m).sum(),
        soc: (soc_max, t.soc),
        soc_min,
        segments: t.segments,
    })
}

/// The test as it is driven: the battery's SOC carried from segment to segment.
struct Mct<'a> {
    veh: &'a Vehicle,
    dt_s: f64,
    soc: f64,
    soc_min: f64,
    segments: Vec<Segment>,
}

impl Mct<'_> {
    fn opts(&self, record: bool) -> SimOptions {
        SimOptions {
            record_trace: record,
            initial_soc: Some(self.soc),
            ..SimOptions::default()
        }
    }

    fn push(&mut self, name: &str, r: &CycleResult) {
        let end = r.soc_end.unwrap_or(self.soc);
        self.segments.push(Segment {
            name: name.into(),
            distance_m: r.distance_m,
            battery_j: r.battery_j,
            duration_s: r.duration_s,
            soc: (self.soc, end),
        });
        self.soc = end;
    }

    /// A fixed cycle, which the vehicle must complete on its charge.
    fn cycle(&mut self, c: BuiltinCycle) -> Result<()> {
        let sampled = c.sampled(self.dt_s)?;
        let (r, _) = simulate(self.veh, &sampled, &self.opts(false))?;
        if r.soc_end.is_some_and(|s| s <= self.soc_min) {
            return Err(Error::Simulation {
                cycle: c.to_string(),
                step: 0,
                time_s: r.duration_s,
                reason: format!(
                    "the battery is spent before the multi-cycle test's fixed cycles end (after {} segments): J1634 calls for its single-cycle test",
                    self.segments.len()
                ),
            });
        }
        self.push(&c.to_string(), &r);
        Ok(())
    }

    /// A piece `name` of constant-speed cycle of `piece_s` at the CSC speed from the current SOC, with its
    /// time series when `record`.
    fn piece(
        &self,
        name: &str,
        piece_s: f64,
        record: bool,
    ) -> Result<(CycleResult, Option<Trace>)> {
        let v = mph_to_mps(CSC_SPEED_MPH);
        let cycle = DriveCycle::new(name, vec![0.0, piece_s], vec![v, v], vec![], vec![])?
            .resample(self.dt_s)?;
        simulate(self.veh, &cycle, &self.opts(record))
    }

    /// The mid-test constant-speed cycle, of net energy `target_j`: whole pieces while they fit,
    /// then one as long as the energy left at the last piece's power.
    fn csc_mid(&mut self, target_j: f64) -> Result<()> {
        let mut seg = Segment::starting("csc_mid", self.soc);
        let mut piece_s = CSC_PIECE_S;
        for _ in 0..MAX_PIECES {
            if seg.battery_j >= target_j {
                break;
            }
            let (r, _) = self.piece("csc_mid", piece_s, false)?;
            let end = r.soc_end.unwrap_or(self.soc);
            if end <= self.soc_min {
                return Err(Error::Simulation {
                    cycle: seg.name,
                    step: 0,
                    time_s: seg.duration_s + r.duration_s,
                    reason: "the battery is spent in the mid-test constant-speed cycle".into(),
                });
            }
            let left = target_j - seg.battery_j;
            if r.battery_j > left && piece_s == CSC_PIECE_S {
                piece_s = (CSC_PIECE_S * left / r.battery_j / self.dt_s).round() * self.dt_s;
                if piece_s < self.dt_s {
                    break;
                }
                continue;
            }
            seg.add(&r, end);
            self.soc = end;
            if piece_s < CSC_PIECE_S {
                break;
            }
        }
        self.segments.push(seg);
        Ok(())
    }

    /// The end-of-test constant-speed cycle, until the battery is spent: whole pieces, and the one
    /// in which it is spent driven again step by step to the step in which the SOC reaches the
    /// bottom of its window.
    fn csc_end(&mut self) -> Result<()> {
        let mut seg = Segment::starting("csc_end", self.soc);
        for _ in 0..MAX_PIECES {
            let (r, _) = self.piece("csc_end", CSC_PIECE_S, false)?;
            let end = r.soc_end.unwrap_or(self.soc);
            if end <= self.soc_min {
                let (_, trace) = self.piece("csc_end", CSC_PIECE_S, true)?;
                let tr = trace.expect("a recorded trace");
                let dt = self.dt_s;
                let (mut d, mut e, mut v_prev) = (0.0, 0.0, mph_to_mps(CSC_SPEED_MPH));
                for k in 0..tr.time_s.len() {
                    d += 0.5 * (v_prev + tr.speed_mps[k]) * dt;
                    e += tr.battery_power_w[k] * dt;
                    v_prev = tr.speed_mps[k];
                    let soc = tr.soc[k].unwrap_or(end);
                    if soc <= self.soc_min {
                        seg.distance_m += d;
                        seg.battery_j += e;
                        seg.duration_s += tr.time_s[k];
                        seg.soc.1 = soc;
                        self.soc = soc;
                        self.segments.push(seg);
                        return Ok(());
                    }
                }
            }
            seg.add(&r, end);
            self.soc = end;
        }
        Err(Error::Simulation {
            cycle: seg.name,
            step: 0,
            time_s: seg.duration_s,
            reason: format!(
                "the battery is not spent after {:.0} h at {CSC_SPEED_MPH} mph",
                seg.duration_s / 3600.0
            ),
        })
    }
}
