//! Pre-transmission parallel hybrid (report "Parallel HEV", after the 2013 VW Jetta HEV; "Engine
//! Start Control for Pre-Transmission HEVs", Figure 54), and its plug-in (parallel PHEV20/50): an
//! engine, a clutch (CPL2, inside the machine), one electric machine on the shaft between the
//! clutch and the start-up device (torque converter or launch clutch), the conventional gearbox and
//! final drive. The machine is the report's EM2 (Table 68, scaled to its peak power, 96 % peak
//! efficiency, Table 69), its battery a BatPaC full-HEV (Tables 17, 26-27) or PHEV20/50 pack
//! (Tables 18-19, 28-31).
//!
//! The controller, each rule a reading of the report ("operation in electric mode during low and
//! medium power demands in addition to the ICE ON/OFF operation"; Figure 95, the Jetta's wheel
//! torque against speed with the engine on and in pure electric driving):
//! - **Engine on or off** from the wheel power the driver asks for, `P = (m·a + F_road(v))·v`:
//!   - charge-sustaining (a hybrid, or a plug-in once depleted): electric below the threshold
//!     [`EV_POWER_SHARE`] of the machine's peak power, scaled by the SOC (twice it at the top of
//!     the charge-sustaining band, none at its bottom) and below [`EV_MAX_SPEED_MPS`]; the engine
//!     stays on until the demand falls under [`ENGINE_OFF_HYSTERESIS`] of the threshold and it
//!     has run [`MIN_ENGINE_ON_S`] (coasting and braking too, unless the vehicle stops);
//!   - charge-depleting (a plug-in above its charge-sustaining SOC): electric at every speed
//!     while the machine and battery can give the demand ([`CD_EV_SHARE`] of their power); the
//!     engine only for what they cannot;
//!   - braking, coasting and standstill are electric (the engine clutch open), the machine
//!     regenerating within its and the battery's limits, the friction brakes taking the rest;
//!     full pedal runs the engine and the machine together.
//! - **Electric drive** is [`conventional::Prepared::step_decoupled`]: the machine alone on the
//!   shaft, its rotor's inertia with it.
//! - **Engine start** (Figure 54): the clutch closes on the turning shaft and slips while the
//!   engine comes up to the shaft's speed; the machine adds the clutch torque to its own (the
//!   report's torque intervention). Over [`START_DURATION_S`] (longer when the machine's torque or
//!   the battery's power cannot give the clutch torque that takes) at constant clutch torque from a
//!   shaft at constant speed ω, the machine gives `J·ω² + T_f·ω·τ` of work: half of `J·ω²` is the
//!   engine's kinetic energy, the other half and half of the friction work is the clutch's slip
//!   loss, the rest the engine's motoring work (`T_f`, the closed-throttle torque at half the
//!   speed). Below idle speed the machine cranks the engine and the shaft to idle, as a stop-start
//!   does. When it cannot overcome the engine's drag at all, the engine stays off.
//! - **Engine running**: the conventional driveline with the machine on its crank at ratio 1
//!   ([`CrankMachine`]); charge-sustaining as the BISG ([`super::mild::CS_POWER_FRACTION`]: the
//!   machine's preferred power proportional to the SOC's distance from the target); in
//!   charge-depleting the machine gives all it can and the engine the rest.
//! - **Accessories**: Table 71's HEV or PHEV load on the battery bus; the engine carries none.
//!
//! The charge-sustaining SOC is the middle of the window for a hybrid (Table "Energy Storage
//! System": 20 % wide); a plug-in, whose window is 70 % wide, holds a band of
//! [`PLUG_IN_CS_BAND`] at the bottom of it, its target in the middle of the band, and starts a
//! charge-depleting test at the top of the window. With the engine coupled, the rotor's inertia is
//! not added to the shaft's (the driveline's engine-side inertia stands for it, as for the BISG).

use std::sync::Arc;

use crate::components::battery::{Battery, BatteryState};
use crate::components::electric_machine::{ElectricMachine, EmHeatState};
use crate::components::engine::{Engine, EngineState};
use crate::interp::Table1;
use crate::num;
use crate::powertrain::conventional::{self, ConvState, Conventional};
use crate::powertrain::electric_drive::{power_limited_torque, Drive, LIMIT_MARGIN};
use crate::powertrain::mild::CS_POWER_FRACTION;
use crate::powertrain::stop_start::{book_crank, book_spin_down, restarted, CrankEnergy};
use crate::powertrain::{Body, CrankMachine, Demand, EnergyLedger, StepEnv, StepOut};

/// Electric-drive power threshold in charge-sustaining at the SOC target, as a share of the
/// machine's peak power.
pub const EV_POWER_SHARE: f64 = 0.25;
/// Highest speed of electric drive in charge-sustaining (m/s): 44 mph.
pub const EV_MAX_SPEED_MPS: f64 = 27.716_48;
/// The engine stops when the demand falls under this share of the threshold that started it.
pub const ENGINE_OFF_HYSTERESIS: f64 = 0.7;
/// Shortest engine run in charge-sustaining (s).
pub const MIN_ENGINE_ON_S: f64 = 2.0;
/// Share of the machine's and battery's power a plug-in drives on electrically in
/// charge-depleting.
pub const CD_EV_SHARE: f64 = 0.9;
/// Duration of an engine start by the slipping clutch (s).
pub const START_DURATION_S: f64 = 0.4;
/// Width of a plug-in's charge-sustaining SOC band, at the bottom of its window (the full HEV's
/// window width).
pub const PLUG_IN_CS_BAND: f64 = 0.1;

/// Load-point shifting at the SOC target: the engine is asked for at least this share of its
/// best-efficiency torque at its speed (the machine generating the difference); the share grows to
/// 1 half a band below the target and falls to 0 half a band above it.
pub const LOAD_SHIFT_AT_TARGET: f64 = 0.5;

/// A parallel hybrid, built once per vehicle.
#[derive(Debug, Clone)]
pub struct Parallel {
    /// The conventional driveline and its controller.
    pub conv: Conventional,
    /// The machine between the engine clutch and the start-up device.
    pub machine: Arc<ElectricMachine>,
    /// The traction battery.
    pub battery: Battery,
    /// The sized values it was built from, as the vehicle file or the sizing gave them (the
    /// record's knobs, which a dependent inherits to the bit).
    pub rating: Rating,
    /// A plug-in (charge-depleting operation from a full charge).
    pub plug_in: bool,
    /// A crank from rest to idle by the machine at the battery's power.
    pub crank: CrankEnergy,
    /// The engine's inertia (kg·m²), what the clutch brings up to speed.
    pub j_engine_kgm2: f64,
    /// The engine's torque of best efficiency at each speed (N·m against rad/s).
    pub best_torque: Table1,
    /// The SOC charge-sustaining holds.
    cs_target: f64,
    /// Half the width of the charge-sustaining band.
    cs_half_band: f64,
}

/// A parallel hybrid's sized values, in the units of the vehicle file's knobs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rating {
    /// Machine peak power (kW).
    pub motor_power_kw: f64,
    /// Battery total energy (kWh) the BatPaC pack was looked up for (the pack's own, from its
    /// cells, differs by the look-up's capacity).
    pub battery_energy_kwh: f64,
    /// Battery rated power (kW).
    pub battery_power_kw: f64,
}

/// State of a parallel hybrid between steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParallelState {
    /// The driveline's state; with the engine off, `w_e` is the shaft's (the machine's) speed.
    pub conv: ConvState,
    /// Engine running (clutch closed).
    pub engine_on: bool,
    /// Time since the engine started (s).
    pub on_s: f64,
    /// A plug-in still above its charge-sustaining SOC.
    pub depleting: bool,
    /// Battery state.
    pub battery: BatteryState,
    /// Machine heat index (Eq 52).
    pub heat: EmHeatState,
}

impl ParallelState {
    /// Equal to the bit.
    pub fn same_bits(&self, o: &Self) -> bool {
        let b = |x: f64, y: f64| x.to_bits() == y.to_bits();
        self.conv.same_bits(&o.conv)
            && self.engine_on == o.engine_on
            && b(self.on_s, o.on_s)
            && self.depleting == o.depleting
            && self.battery.same_bits(&o.battery)
            && b(self.heat.index, o.heat.index)
    }
}

impl Parallel {
    /// Assembles the powertrain; an error when the machine cannot crank the engine to idle on the
    /// battery's power.
    pub fn new(
        conv: Conventional,
        machine: Arc<ElectricMachine>,
        battery: Battery,
        rating: Rating,
        plug_in: bool,
    ) -> crate::error::Result<Self> {
        let j = conv.engine.inertia_kgm2;
        // From rest the machine cranks the engine and the shaft it turns (its rotor, a torque
        // converter's impeller) to idle.
        let j_crank = j
            + machine.inertia_kgm2
            + conv
                .converter
                .as_ref()
                .map_or(0.0, |c| c.impeller_inertia_kgm2);
        // With the clutch closed the rotor turns with the crankshaft: the coupled step
        // accelerates it with the engine, as the decoupled one does alone.
        let conv = conv.with_crank_inertia(machine.inertia_kgm2);
        let (lo, hi) = battery.soc_window();
        let (cs_target, cs_half_band) = if plug_in {
            let band = num::min(PLUG_IN_CS_BAND, hi - lo);
            (lo + 0.5 * band, 0.5 * band)
        } else {
            (0.5 * (lo + hi), 0.5 * (hi - lo))
        };
        let p_max = battery.max_discharge_power_w(&BatteryState::at_rest(cs_target));
        let crank = CrankEnergy::of_machine(&conv, &machine, (1.0, j_crank), p_max, "machine")?;
        let best_torque = best_efficiency_torque(&conv.engine)?;
        Ok(Self {
            best_torque,
            conv,
            machine,
            battery,
            rating,
            plug_in,
            crank,
            j_engine_kgm2: j,
            cs_target,
            cs_half_band,
        })
    }

    /// The SOC charge-sustaining holds.
    pub fn soc_target(&self) -> f64 {
        self.cs_target
    }

    /// The SOC a test starts at by default: the top of the window for a plug-in (fully charged),
    /// the target for a hybrid.
    pub fn initial_soc(&self) -> f64 {
        if self.plug_in {
            self.battery.soc_window().1
        } else {
            self.cs_target
        }
    }

    /// Standstill, engine off, battery at `soc` (default [`Self::initial_soc`]).
    pub fn initial_state(&self, soc: Option<f64>) -> ParallelState {
        let soc = soc.unwrap_or_else(|| self.initial_soc());
        let mut conv = self.conv.initial_state();
        conv.w_e = 0.0;
        ParallelState {
            conv,
            engine_on: false,
            on_s: 0.0,
            depleting: self.plug_in && soc > self.cs_target,
            battery: BatteryState::at_rest(soc),
            heat: EmHeatState::default(),
        }
    }

    /// Steady state at speed `v`, engine running, battery at the charge-sustaining target.
    pub fn state_at_speed(&self, body: &Body, v: f64) -> ParallelState {
        ParallelState {
            conv: self.conv.state_at_speed(body, v),
            engine_on: true,
            on_s: MIN_ENGINE_ON_S,
            ..self.initial_state(Some(self.cs_target))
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

/// A parallel hybrid prepared for one body.
#[derive(Debug, Clone, Copy)]
pub struct Prepared<'a> {
    pt: &'a Parallel,
    body: &'a Body,
    conv: conventional::Prepared<'a>,
}

impl Prepared<'_> {
    /// One step: the engine on or off (see the module documentation), then electric drive, an
    /// engine start, or the driveline with the machine.
    #[inline(always)]
    pub fn step<const FULL: bool>(
        &self,
        st: &mut ParallelState,
        demand: Demand,
        env: &StepEnv,
    ) -> StepOut {
        let (wanted, side) = self.engine_wanted(st, demand, env);
        let out = match (st.engine_on, wanted) {
            (true, true) => {
                st.on_s += env.dt;
                self.running::<FULL>(st, demand, env, 0.0)
            }
            (true, false) => {
                // The clutch opens; the engine's kinetic energy goes into its own friction.
                st.engine_on = false;
                let w_e = st.conv.w_e;
                let mut out = self.electric::<FULL>(st, demand, env, side);
                if FULL {
                    book_spin_down(&mut out.energy, self.pt.j_engine_kgm2, w_e);
                }
                out
            }
            (false, false) => self.electric::<FULL>(st, demand, env, side),
            (false, true) => self.start::<FULL>(st, demand, env),
        };
        if st.depleting && st.battery.soc <= self.pt.cs_target {
            st.depleting = false;
        }
        out
    }

    /// The machine and the bus.
    #[inline(always)]
    fn drive(&self) -> Drive<'_> {
        Drive {
            machine: &self.pt.machine,
            ratio: 1.0,
            battery: &self.pt.battery,
            accessory_w: self.body.accessories.power_w,
        }
    }

    /// The SOC's distance from the charge-sustaining target, in half-bands, within [-1, 1].
    #[inline(always)]
    fn soc_error(&self, st: &ParallelState) -> f64 {
        ((st.battery.soc - self.pt.cs_target) / self.pt.cs_half_band).clamp(-1.0, 1.0)
    }

    /// Whether the engine runs in this step, and the sign of the machine's torque in electric
    /// drive where the demand fixes it (`Some(true)` motoring: accelerating or holding speed
    /// against the road; `Some(false)` generating: no wheel power asked for; `None` either: a
    /// gentle deceleration, which the road load may or may not exceed).
    #[inline(always)]
    fn engine_wanted(
        &self,
        st: &ParallelState,
        demand: Demand,
        env: &StepEnv,
    ) -> (bool, Option<bool>) {
        let a = match demand {
            Demand::FullThrottle => return (true, Some(true)),
            Demand::Acceleration(a) => a,
        };
        let v = env.v;
        let ch = &self.body.chassis;
        let (f_grade, cos_g) = ch.grade_force(env.grade);
        let f_road =
            ch.drag_force(v) + self.body.wheel.rolling_force(v, ch.mass_kg, cos_g) + f_grade;
        let v_mid = num::max(v + 0.5 * a * env.dt, 0.0);
        let p_wheel = (ch.mass_kg * a + f_road) * v_mid;
        if p_wheel <= 0.0 {
            // Coasting or braking: electric (the clutch open), but an engine just started runs
            // its shortest time unless the vehicle stops. Accelerating down a grade, the
            // driveline's rotating mass may still ask for torque: either sign.
            let on = st.engine_on && st.on_s < MIN_ENGINE_ON_S && v > 0.0;
            return (on, if a > 0.0 { None } else { Some(false) });
        }
        let side = if a >= 0.0 { Some(true) } else { None };
        let pt = self.pt;
        if st.depleting {
            let p_batt = LIMIT_MARGIN * pt.battery.max_discharge_power_w(&st.battery)
                - self.body.accessories.power_w;
            let threshold = CD_EV_SHARE * num::min(pt.machine.peak_power_w, p_batt);
            let on = if st.engine_on {
                p_wheel > ENGINE_OFF_HYSTERESIS * threshold
            } else {
                p_wheel > threshold
            };
            return (on, side);
        }
        let x = self.soc_error(st);
        let threshold = EV_POWER_SHARE * pt.machine.peak_power_w * (1.0 + x);
        let on = if st.engine_on {
            st.on_s < MIN_ENGINE_ON_S
                || v > EV_MAX_SPEED_MPS
                || p_wheel > ENGINE_OFF_HYSTERESIS * threshold
        } else {
            v > EV_MAX_SPEED_MPS || p_wheel > threshold
        };
        (on, side)
    }

    /// Electric drive: the clutch open, the machine alone on the shaft; `side` the sign of its
    /// torque where the demand fixes it (see [`Self::engine_wanted`]).
    #[inline(always)]
    fn electric<const FULL: bool>(
        &self,
        st: &mut ParallelState,
        demand: Demand,
        env: &StepEnv,
        side: Option<bool>,
    ) -> StepOut {
        let drive = self.drive();
        if conventional::Prepared::decoupled_at_rest(&st.conv, demand, env) {
            // Waiting at a stop: the machine at rest, the battery feeding the accessories.
            let mut out = self
                .conv
                .step_decoupled_at_rest::<FULL>(&mut st.conv, demand, env);
            let served = drive.served_at_rest(&st.battery);
            let state = (&mut st.battery, &mut st.heat);
            drive.book::<FULL>(served, &mut out, state, env.dt, 0.0);
            return out;
        }
        let w = st.conv.w_e;
        let heat = st.heat.heat_index();
        let lim = match side {
            _ if w <= 1.0 => drive.launch_limits(&st.battery, heat),
            Some(motoring) => drive.limits_one_side(w, &st.battery, heat, motoring),
            None => drive.limits(w, &st.battery, heat),
        };
        let j_rotor = self.pt.machine.inertia_kgm2;
        let before = st.conv;
        let conv = &mut st.conv;
        let mut out = StepOut::default();
        let served = drive.serve(w, lim, &mut out, |assist_max, regen_max, out| {
            let m = CrankMachine {
                assist_max_nm: assist_max,
                regen_max_nm: regen_max,
                preferred_nm: 0.0,
                engine_min_nm: f64::NEG_INFINITY,
                rotor_inertia_kgm2: j_rotor,
            };
            *conv = before;
            *out = self.conv.step_decoupled::<FULL>(conv, demand, env, &m);
            conv.w_e
        });
        drive.book::<FULL>(
            served,
            &mut out,
            (&mut st.battery, &mut st.heat),
            env.dt,
            0.0,
        );
        out
    }

    /// The engine started by the clutch and the machine (see the module documentation), then the
    /// step with the engine running.
    #[cold]
    #[inline(never)]
    fn start<const FULL: bool>(
        &self,
        st: &mut ParallelState,
        demand: Demand,
        env: &StepEnv,
    ) -> StepOut {
        let pt = self.pt;
        let drive = self.drive();
        let idle = pt.conv.engine.idle_speed_radps;
        let w_s = st.conv.w_e;
        let mut start = EnergyLedger::default();
        let net = if w_s < idle {
            // The machine cranks the engine (and the shaft) to idle.
            if env.v == 0.0 {
                st.conv = restarted(&pt.conv, &st.conv);
            } else {
                st.conv.w_e = idle;
                st.conv.eng = EngineState::default();
            }
            let c = pt.crank;
            let (net, terminal) =
                drive.draw::<FULL>(&mut st.battery, c.electrical_j, c.duration_s, &mut start);
            if FULL {
                book_crank(&mut start, &c, terminal);
            }
            net
        } else {
            let j = pt.j_engine_kgm2;
            let m = &*pt.machine;
            let t_f = -pt.conv.engine.ctt_torque(num::max(0.5 * w_s, idle));
            // The clutch torque the machine can add, within its peak torque and what the battery
            // gives beyond the accessories.
            let p_dis =
                LIMIT_MARGIN * pt.battery.max_discharge_power_w(&st.battery) - drive.accessory_w;
            let t_avail = power_limited_torque(m, w_s, m.peak_motor_torque_nm(w_s), p_dis);
            let t_c = num::min(j * w_s / START_DURATION_S + t_f, t_avail);
            if t_c <= t_f {
                // The machine cannot bring the engine up to the shaft's speed: it stays off.
                return self.electric::<FULL>(st, demand, env, None);
            }
            st.conv.eng = EngineState::default();
            let tau = j * w_s / (t_c - t_f);
            let mech = t_c * w_s * tau;
            let elec = m.electrical_power_w(w_s, t_c) * tau;
            let (net, terminal) = drive.draw::<FULL>(&mut st.battery, elec, tau, &mut start);
            if FULL {
                let kinetic = 0.5 * j * w_s * w_s;
                let friction = 0.5 * t_f * w_s * tau;
                start.machine_work_j += mech;
                start.machine_loss_j += terminal - mech;
                start.engine_work_j -= friction;
                start.engine_loss_j += friction;
                start.engine_inertia_j += kinetic;
                start.clutch_loss_j += mech - kinetic - friction;
            }
            net
        };
        st.engine_on = true;
        st.on_s = env.dt;
        let mut out = self.running::<FULL>(st, demand, env, net);
        if FULL {
            out.energy.add(&start);
        }
        out
    }

    /// The engine running with the machine on its crank.
    #[inline(always)]
    fn running<const FULL: bool>(
        &self,
        st: &mut ParallelState,
        demand: Demand,
        env: &StepEnv,
        battery_before_j: f64,
    ) -> StepOut {
        let pt = self.pt;
        let drive = self.drive();
        let p_acc = drive.accessory_w;
        let w_e = st.conv.w_e;
        let lim = drive.limits(w_e, &st.battery, st.heat.heat_index());
        let x = self.soc_error(st);
        let (preferred, engine_min) = if st.depleting {
            (f64::INFINITY, f64::NEG_INFINITY)
        } else if w_e > 1.0 {
            (
                x * CS_POWER_FRACTION * pt.machine.peak_power_w / w_e,
                pt.best_torque.at(w_e) * (LOAD_SHIFT_AT_TARGET - x).clamp(0.0, 1.0),
            )
        } else {
            (0.0, f64::NEG_INFINITY)
        };
        let before = st.conv;
        let conv = &mut st.conv;
        let mut out = StepOut::default();
        let served = drive.serve(w_e, lim, &mut out, |assist_max, regen_max, out| {
            let env_m = StepEnv {
                engine_extra_load_w: -p_acc,
                crank_machine: Some(CrankMachine {
                    assist_max_nm: assist_max,
                    regen_max_nm: regen_max,
                    preferred_nm: num::clamp(preferred, -regen_max, assist_max),
                    rotor_inertia_kgm2: 0.0,
                    engine_min_nm: engine_min,
                }),
                ..*env
            };
            *conv = before;
            *out = self.conv.step::<FULL>(conv, demand, &env_m);
            out.engine_speed_radps
        });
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

/// Points of the best-efficiency torque line and of its torque search.
const BEST_LINE_SPEEDS: usize = 40;
const BEST_LINE_TORQUES: usize = 80;

/// The engine's torque of best brake efficiency (work per fuel) at each speed from idle to the
/// maximum, searched on a grid up to full load.
fn best_efficiency_torque(engine: &Engine) -> crate::error::Result<Table1> {
    let (lo, hi) = (engine.idle_speed_radps, engine.max_speed_radps);
    let mut speeds = Vec::with_capacity(BEST_LINE_SPEEDS);
    let mut torques = Vec::with_capacity(BEST_LINE_SPEEDS);
    for i in 0..BEST_LINE_SPEEDS {
        let w = lo + (hi - lo) * i as f64 / (BEST_LINE_SPEEDS - 1) as f64;
        let wot = engine.wot_torque(w);
        let mut best = (0.0, 0.0);
        for j in 1..=BEST_LINE_TORQUES {
            let t = wot * j as f64 / BEST_LINE_TORQUES as f64;
            let f = engine.fuel_rate(w, t, false);
            if f > 0.0 && t * w / f > best.0 {
                best = (t * w / f, t);
            }
        }
        speeds.push(w);
        torques.push(best.1);
    }
    Table1::new("engine best-efficiency torque", speeds, torques)
}
