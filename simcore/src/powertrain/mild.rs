//! Mild hybrid with a belt-integrated starter generator (BISG, 48 V): a conventional driveline
//! whose engine has a 10 kW machine on its belt (report "Micro- and Mild HEV": the engine is turned
//! off as soon as the vehicle is fully stopped; regenerative braking; "the electric machine also
//! provides some limited assist during propelling to improve engine efficiency"; "Electric
//! Machines": 10 kW peak; Table 68: the EM1 map; Tables 69-70: 96 % peak, continuous torque half
//! the peak; Table 16 and 25: the LFP 48 V pack, 0.403 kWh and 7.69 kW).
//!
//! The controller, each rule a reading of the report:
//! - **Stop-start** as [`super::stop_start`] reads the report, the engine cranked by the BISG
//!   from the 48 V battery (at most the battery's discharge power).
//! - **Regenerative braking through the belt**: whatever the driver's braking asks beyond the
//!   engine's own drag is taken by the machine, within its generating torque and the battery's
//!   charge power, before the friction brakes.
//! - **Assist and charge-sustaining**: the machine's preferred power is proportional to the SOC's
//!   distance from the middle of its window, full scale ([`CS_POWER_FRACTION`] of the machine's
//!   peak) a quarter-window away: above the middle it assists (the engine's load drops), below it
//!   charges (the engine's load rises); when the request exceeds what the engine can give now
//!   (full load, turbo lag) the machine gives the rest.
//! - **Accessories**: Table 71's HEV load is drawn from the 48 V bus as a constant power (Eq 53);
//!   the engine carries none.
//! - The machine adds no mass beyond its battery: a belt starter generator replaces the
//!   conventional alternator and starter (the report's machine-weight regression, Figure 138, is
//!   fit to traction drives).
//!
//! The belt turns the machine at its top speed when the engine is at its own.

use std::sync::Arc;

use crate::components::battery::{Battery, BatteryState};
use crate::components::electric_machine::{ElectricMachine, EmHeatState};
use crate::num;
use crate::powertrain::conventional::{self, ConvState, Conventional};
use crate::powertrain::electric_drive::Drive;
use crate::powertrain::stop_start::{
    book_crank, book_spin_down, restarted, CrankEnergy, StopStart,
};
use crate::powertrain::{Body, CrankMachine, Demand, EnergyLedger, StepEnv, StepOut};

/// The machine's charge-sustaining power at full scale, as a share of its peak power.
pub const CS_POWER_FRACTION: f64 = 0.3;

/// A BISG mild hybrid, built once per vehicle.
#[derive(Debug, Clone)]
pub struct MildBisg {
    /// The conventional driveline and its controller.
    pub conv: Conventional,
    /// The belt machine (EM1, 10 kW).
    pub machine: Arc<ElectricMachine>,
    /// Machine speed per engine speed.
    pub belt_ratio: f64,
    /// The 48 V battery.
    pub battery: Battery,
    /// One restart by the belt machine, at most the battery's power.
    pub crank: CrankEnergy,
    /// Inertia that stops and restarts with the engine (kg·m²).
    pub j_engine_kgm2: f64,
}

/// State of a BISG mild hybrid between steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MildState {
    /// The driveline's state.
    pub conv: ConvState,
    /// Engine running.
    pub engine_on: bool,
    /// The vehicle has moved since the engine was started.
    pub moved: bool,
    /// Battery state.
    pub battery: BatteryState,
    /// Machine heat index (Eq 52).
    pub heat: EmHeatState,
}

impl MildState {
    /// Equal to the bit.
    pub fn same_bits(&self, o: &Self) -> bool {
        let b = |x: f64, y: f64| x.to_bits() == y.to_bits();
        self.conv.same_bits(&o.conv)
            && self.engine_on == o.engine_on
            && self.moved == o.moved
            && self.battery.same_bits(&o.battery)
            && b(self.heat.index, o.heat.index)
    }
}

impl MildBisg {
    /// Assembles the powertrain; an error when the machine cannot crank the engine to idle on the
    /// battery's power.
    pub fn new(
        conv: Conventional,
        machine: Arc<ElectricMachine>,
        battery: Battery,
    ) -> crate::error::Result<Self> {
        let belt_ratio = machine.max_speed_radps / conv.engine.max_speed_radps;
        // The belt turns the rotor with the crankshaft at all times: its inertia, reflected to
        // the crank by the belt ratio squared, is accelerated, cranked and stopped with the engine.
        let j_rotor = machine.inertia_kgm2 * belt_ratio * belt_ratio;
        let conv = conv.with_crank_inertia(j_rotor);
        let j = conv.engine.inertia_kgm2
            + j_rotor
            + conv
                .converter
                .as_ref()
                .map_or(0.0, |c| c.impeller_inertia_kgm2);
        let (lo, hi) = battery.soc_window();
        let mid = BatteryState::at_rest(0.5 * (lo + hi));
        let p_max = battery.max_discharge_power_w(&mid);
        let crank =
            CrankEnergy::of_machine(&conv, &machine, (belt_ratio, j), p_max, "belt machine")?;
        Ok(Self {
            conv,
            machine,
            belt_ratio,
            battery,
            crank,
            j_engine_kgm2: j,
        })
    }

    /// The SOC the controller holds: the middle of the window.
    pub fn soc_target(&self) -> f64 {
        let (lo, hi) = self.battery.soc_window();
        0.5 * (lo + hi)
    }

    /// Standstill, engine idling, battery at `soc` (default: the target).
    pub fn initial_state(&self, soc: Option<f64>) -> MildState {
        MildState {
            conv: self.conv.initial_state(),
            engine_on: true,
            moved: false,
            battery: BatteryState::at_rest(soc.unwrap_or_else(|| self.soc_target())),
            heat: EmHeatState::default(),
        }
    }

    /// Steady state at speed `v`, engine running, battery at the target.
    pub fn state_at_speed(&self, body: &Body, v: f64) -> MildState {
        MildState {
            conv: self.conv.state_at_speed(body, v),
            moved: true,
            ..self.initial_state(None)
        }
    }

    /// The powertrain prepared for stepping with `body`.
    pub fn prepare<'a>(&'a self, body: &'a Body) -> Prepared<'a> {
        Prepared {
            pt: self,
            body,
            conv: self.conv.prepare(body),
        }
    }
}

/// A BISG mild hybrid prepared for one body.
#[derive(Debug, Clone, Copy)]
pub struct Prepared<'a> {
    pt: &'a MildBisg,
    body: &'a Body,
    conv: conventional::Prepared<'a>,
}

impl Prepared<'_> {
    /// One step: stop-start, then the engine stopped at rest or the driveline with the belt
    /// machine; the battery serves the machine and the accessories.
    #[inline(always)]
    pub fn step<const FULL: bool>(
        &self,
        st: &mut MildState,
        demand: Demand,
        env: &StepEnv,
    ) -> StepOut {
        match StopStart::decide(st.engine_on, st.moved, demand, env) {
            StopStart::Stop => {
                st.engine_on = false;
                let w_e = st.conv.w_e;
                let mut out = self.engine_off::<FULL>(st, env);
                if FULL {
                    book_spin_down(&mut out.energy, self.pt.j_engine_kgm2, w_e);
                }
                out
            }
            StopStart::Off => self.engine_off::<FULL>(st, env),
            StopStart::Restart => self.restart::<FULL>(st, demand, env),
            StopStart::Run => self.running::<FULL>(st, demand, env, 0.0),
        }
    }

    /// At rest with the engine stopped: the accessories run on the battery.
    #[inline(always)]
    fn engine_off<const FULL: bool>(&self, st: &mut MildState, env: &StepEnv) -> StepOut {
        let p_acc = self.body.accessories.power_w;
        let b = self.pt.battery.step(&mut st.battery, p_acc, env.dt);
        let mut out = StepOut {
            battery_j: b.net_energy_j,
            gear: st.conv.gear,
            ratio: self.pt.conv.gearbox.ratio(st.conv.gear.max(1)),
            engine_off: true,
            ..StepOut::default()
        };
        if FULL {
            let e = &mut out.energy;
            e.battery_internal_j = b.net_energy_j;
            e.battery_terminal_j = b.terminal_power_w * env.dt;
            e.battery_loss_j = b.loss_power_w * env.dt;
            e.electrical_accessory_j = b.terminal_power_w * env.dt;
        }
        out
    }

    /// The brake released: the belt machine cranks the engine to idle from the battery, then the
    /// engine drives the step.
    #[cold]
    #[inline(never)]
    fn restart<const FULL: bool>(
        &self,
        st: &mut MildState,
        demand: Demand,
        env: &StepEnv,
    ) -> StepOut {
        let pt = self.pt;
        st.conv = restarted(&pt.conv, &st.conv);
        st.engine_on = true;
        let c = pt.crank;
        // The crank draws its energy over its own duration, before the step.
        let mut crank = EnergyLedger::default();
        let (net, terminal) =
            self.drive()
                .draw::<FULL>(&mut st.battery, c.electrical_j, c.duration_s, &mut crank);
        let mut out = self.running::<FULL>(st, demand, env, net);
        if FULL {
            book_crank(&mut crank, &c, terminal);
            out.energy.add(&crank);
        }
        out
    }

    /// The belt machine and the 48 V bus.
    #[inline(always)]
    fn drive(&self) -> Drive<'_> {
        Drive {
            machine: &self.pt.machine,
            ratio: self.pt.belt_ratio,
            battery: &self.pt.battery,
            accessory_w: self.body.accessories.power_w,
        }
    }

    /// The engine running with the belt machine: its limits from the machine and the battery, its
    /// preferred torque from the SOC; `battery_before_j` is the net battery energy already drawn
    /// in this step (a restart's).
    #[inline(always)]
    fn running<const FULL: bool>(
        &self,
        st: &mut MildState,
        demand: Demand,
        env: &StepEnv,
        battery_before_j: f64,
    ) -> StepOut {
        let pt = self.pt;
        let drive = self.drive();
        let p_acc = drive.accessory_w;
        let w_e = st.conv.w_e;
        let lim = drive.limits(w_e, &st.battery, st.heat.heat_index());
        // Charge-sustaining: preferred machine power proportional to the SOC's distance from the
        // target, full scale a quarter-window away.
        let (lo, hi) = pt.battery.soc_window();
        let x = ((st.battery.soc - pt.soc_target()) / (0.25 * (hi - lo))).clamp(-1.0, 1.0);
        let p_pref = x * CS_POWER_FRACTION * pt.machine.peak_power_w;
        let preferred = if w_e > 1.0 { p_pref / w_e } else { 0.0 };
        let before = st.conv;
        let conv = &mut st.conv;
        let mut out = StepOut::default();
        let served = drive.serve(w_e, lim, &mut out, |assist_max, regen_max, out| {
            let env_m = StepEnv {
                // The accessories are on the bus: the engine carries none of them.
                engine_extra_load_w: -p_acc,
                crank_machine: Some(CrankMachine {
                    assist_max_nm: assist_max,
                    regen_max_nm: regen_max,
                    preferred_nm: num::clamp(preferred, -regen_max, assist_max),
                    engine_min_nm: f64::NEG_INFINITY,
                    rotor_inertia_kgm2: 0.0,
                }),
                ..*env
            };
            *conv = before;
            *out = self.conv.step::<FULL>(conv, demand, &env_m);
            out.engine_speed_radps
        });
        if out.v_next > 0.0 {
            st.moved = true;
        }
        drive.book::<FULL>(
            served,
            &mut out,
            (&mut st.battery, &mut st.heat),
            env.dt,
            battery_before_j,
        );
        out
    }
}
