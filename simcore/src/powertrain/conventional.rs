//! Conventional powertrain: engine, start-up device (torque converter or launch clutch), gearbox and
//! final drive, with its vehicle-level controller (report "Low-Level Controller Summary for Engine
//! and Transmission Models", Tables 5-7): driver demand to engine torque and brake, gear selection,
//! lock-up, fuel cut-off, cylinder deactivation, idle hold, CVT ratio. The physics of each step is in
//! `coupling`; this module decides.

use crate::components::engine::{Engine, EngineState};
use crate::components::final_drive::FinalDrive;
use crate::components::gearbox::Gearbox;
use crate::components::torque_converter::TorqueConverter;
use crate::control::engine_ctrl::{DeacRule, FuelCutRule};
use crate::control::lockup::LockupRule;
use crate::control::shift_controller::{ShiftController, ShiftInputs, ShiftState};
use crate::error::Result;
use crate::interp::Table1;
use crate::num;
use crate::powertrain::coupling::{self, Ctx};
use crate::powertrain::{Body, Demand, StepEnv, StepOut};
use crate::units::rpm_to_radps;

/// A conventional powertrain, built once per vehicle.
#[derive(Debug, Clone)]
pub struct Conventional {
    /// Engine plant.
    pub engine: Engine,
    /// Torque converter (AU and CVT), or `None` for a launch clutch (DCT, manual).
    pub converter: Option<TorqueConverter>,
    /// Gearbox plant.
    pub gearbox: Gearbox,
    /// Final drive plant.
    pub final_drive: FinalDrive,
    /// Shift maps and state machine (unused by a CVT).
    pub shift: ShiftController,
    /// Lock-up rule.
    pub lockup: LockupRule,
    /// Fuel cut-off rule.
    pub fuel_cut: FuelCutRule,
    /// Cylinder deactivation rule (used when the engine has a deactivation map).
    pub deac: DeacRule,
    /// CVT only: engine speed of best efficiency (rad/s) over output power (W).
    pub cvt_line: Option<Table1>,
    /// Inertia turning at engine speed when the driveline is rigid (engine, converter, gearbox
    /// input), kg·m².
    j_engine_side_kgm2: f64,
}

/// State of a conventional powertrain between steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConvState {
    /// Engine speed (rad/s).
    pub w_e: f64,
    /// Gear engaged.
    pub gear: usize,
    /// Shift state machine.
    pub shift: ShiftState,
    /// Converter locked or launch clutch engaged.
    pub locked: bool,
    /// CVT ratio.
    pub cvt_ratio: f64,
    /// Engine plant state (turbo).
    pub eng: EngineState,
    /// Cylinders deactivated.
    pub deac: bool,
    /// Time the brake has been applied without interruption (s).
    pub brake_time_s: f64,
    /// Accelerator pedal of the previous step (the shift maps read it).
    pub pedal: f64,
}

/// Estimated driveline efficiency used to turn a wheel-force demand into an engine torque request;
/// the driver's feedback absorbs the difference to the real losses.
const ETA_ESTIMATE: f64 = 0.93;

impl Conventional {
    /// Assembles the powertrain; builds the CVT's best-efficiency line when the box is a CVT.
    pub fn new(
        engine: Engine,
        converter: Option<TorqueConverter>,
        gearbox: Gearbox,
        final_drive: FinalDrive,
        shift: ShiftController,
    ) -> Result<Self> {
        // A CVT locks by vehicle speed; give it the six-gear rule's idle margin.
        let lockup = LockupRule::for_gears(if gearbox.kind.is_cvt() {
            6
        } else {
            gearbox.n_gears()
        });
        let cvt_line = if gearbox.kind.is_cvt() {
            Some(best_efficiency_line(&engine)?)
        } else {
            None
        };
        let j_engine_side_kgm2 = engine.inertia_kgm2
            + converter
                .as_ref()
                .map_or(0.0, |c| c.impeller_inertia_kgm2 + c.turbine_inertia_kgm2)
            + gearbox.input_inertia_kgm2;
        Ok(Self {
            j_engine_side_kgm2,
            engine,
            converter,
            gearbox,
            final_drive,
            shift,
            lockup,
            fuel_cut: FuelCutRule::default(),
            deac: DeacRule::default(),
            cvt_line,
        })
    }

    /// Standstill: engine idling in first gear, converter unlocked.
    pub fn initial_state(&self) -> ConvState {
        ConvState {
            w_e: self.engine.idle_speed_radps,
            gear: 1,
            shift: ShiftState::Hold,
            locked: false,
            cvt_ratio: self.gearbox.ratio_range().1,
            eng: EngineState::default(),
            deac: false,
            brake_time_s: 0.0,
            pedal: 0.0,
        }
    }

    /// Steady state at speed `v`: the gear the economical map holds at light pedal, locked when the
    /// lock-up rule allows.
    pub fn state_at_speed(&self, body: &Body, v: f64) -> ConvState {
        let mut st = self.initial_state();
        let r = body.wheel.radius_m;
        let w_per_ratio = self.final_drive.ratio * v / r;
        if self.gearbox.kind.is_cvt() {
            let (lo, hi) = self.gearbox.ratio_range();
            let k = (rpm_to_radps(1500.0) / w_per_ratio.max(1e-6)).clamp(lo, hi);
            st.cvt_ratio = k;
            st.w_e = (k * w_per_ratio).max(self.engine.idle_speed_radps);
            st.locked = self
                .lockup
                .cvt_locked(v, k * w_per_ratio, self.engine.idle_speed_radps);
            return st;
        }
        let mut g = 1;
        while g < self.gearbox.n_gears() && v > self.shift.map.up_speed(g, 0.0) {
            g += 1;
        }
        st.gear = g;
        let w = self.gearbox.ratio(g) * w_per_ratio;
        st.locked = if self.converter.is_some() {
            self.lockup.locked(g, w, self.engine.idle_speed_radps)
        } else {
            w >= self.engine.idle_speed_radps
        };
        st.w_e = w.max(self.engine.idle_speed_radps);
        st
    }

    /// The powertrain prepared for stepping with `body`: the quantities of the step that depend on
    /// the vehicle only, worked out once.
    pub fn prepare<'a>(&'a self, body: &'a Body) -> Prepared<'a> {
        let m = body.chassis.mass_kg;
        let r = body.wheel.radius_m;
        let kfd = self.final_drive.ratio;
        let coastdown = body.chassis.road_load.is_coastdown();
        let j_wheels = if coastdown {
            body.wheel.driven_inertia_kgm2
        } else {
            body.wheel.inertia_kgm2
        };
        let j_dl =
            j_wheels + self.final_drive.inertia_kgm2 + self.gearbox.output_inertia_kgm2 * kfd * kfd;
        Prepared {
            pt: self,
            body,
            m_w: m + j_dl / (r * r),
            f_brake_max: body.wheel.max_brake_torque_nm / r,
            t_traction_wheel: body.wheel.traction_force(m) * r,
            coastdown,
            cvt: self.gearbox.kind.is_cvt(),
        }
    }
}

/// A conventional powertrain prepared for one body (see [`Conventional::prepare`]).
#[derive(Debug, Clone, Copy)]
pub struct Prepared<'a> {
    pt: &'a Conventional,
    body: &'a Body,
    /// Static mass plus the wheel-side rotating inertia (wheels, final drive, gearbox output) over
    /// r² (kg), Eq 60, 74 and 17.
    m_w: f64,
    /// Largest brake force (N), Eq 58.
    f_brake_max: f64,
    /// Largest tractive force times the wheel radius (N·m).
    t_traction_wheel: f64,
    /// Road load given as a coastdown curve.
    coastdown: bool,
    /// The gearbox is a CVT.
    cvt: bool,
}

impl Prepared<'_> {
    /// One step of the controller and the plant. With `FULL` the step books its energy flows and the
    /// brake pedal too; the physics is the same either way.
    #[inline(always)]
    pub fn step<const FULL: bool>(
        &self,
        st: &mut ConvState,
        demand: Demand,
        env: &StepEnv,
    ) -> StepOut {
        let this = self.pt;
        let body = self.body;
        let mut out = StepOut::default();
        let (v, dt) = (env.v, env.dt);
        let r = body.wheel.radius_m;
        let kfd = this.final_drive.ratio;
        let idle = this.engine.idle_speed_radps;
        let full = matches!(demand, Demand::FullThrottle);

        // Road load at the start of the step.
        let m = body.chassis.mass_kg;
        let (f_grade, cos_g) = body.chassis.grade_force(env.grade);
        let f_drag = body.chassis.drag_force(v);
        let f_roll = if self.coastdown {
            0.0
        } else {
            body.wheel.rolling_force(v, m, cos_g)
        };
        let m_w = self.m_w;

        // Gear (or CVT ratio) selection.
        let w_per_ratio = kfd * v / r;
        let mut alpha = 1.0;
        let mut torque_factor = 1.0;
        let k_g = if self.cvt {
            st.gear = 1;
            this.cvt_ratio(st, v, w_per_ratio, demand, body, dt)
        } else {
            let inp = ShiftInputs {
                v,
                pedal: if full { 1.0 } else { st.pedal },
                w_per_ratio,
                idle_radps: idle,
                max_radps: this.engine.max_speed_radps,
                shift_duration_s: this.gearbox.shift.duration_s,
                braking: st.brake_time_s > 0.0,
            };
            let from = st.gear;
            let (g, started) = this.shift.step(&mut st.shift, st.gear, &inp, dt);
            st.gear = g;
            if started {
                out.shift_started = true;
                out.upshift = g > from;
            }
            if let ShiftState::Shifting { elapsed_s, .. } = st.shift {
                torque_factor = this.gearbox.shift.torque_factor(elapsed_s);
                // Eq 10: input speed low-pass filtered during shifts, but not in performance tests.
                if !full {
                    let tau = this.gearbox.shift.speed_filter_tau_s;
                    alpha = dt / (tau + dt);
                }
            }
            this.gearbox.ratio(g)
        };
        let k_tot = k_g * kfd;
        let w_kin = k_tot * v / r;

        // Coupling state.
        let has_tc = this.converter.is_some();
        st.locked = if self.cvt {
            this.lockup.cvt_locked(v, w_kin, idle)
        } else if has_tc {
            this.lockup.locked(st.gear, w_kin, idle)
        } else {
            // Launch clutch: engaged once the gearbox input catches the engine, open near standstill.
            (st.locked && w_kin >= 0.9 * idle) || (w_kin >= st.w_e && w_kin >= idle)
        };

        // Wheel-force demand.
        let j_es = this.j_engine_side_kgm2;
        let m_eff = if st.locked {
            m_w + j_es * k_tot * k_tot / (r * r)
        } else {
            m_w
        };
        let f_res = f_drag + f_roll + f_grade;
        let f_dem = match demand {
            Demand::Acceleration(a) => m_eff * a + f_res,
            Demand::FullThrottle => f64::INFINITY,
        };

        // Engine torque request at the gearbox input.
        let w_e = st.w_e;
        let t_acc = body.accessories.engine_torque(w_e);
        let cv = this.engine.curves(w_e);
        let tr = match (&this.converter, st.locked) {
            (Some(tc), false) if w_e > 1.0 => tc.torque_ratio(w_kin / w_e),
            _ => 1.0,
        };
        let t_wheel = f_dem * r;
        let t_in_req = if t_wheel >= 0.0 {
            t_wheel / (k_tot * ETA_ESTIMATE * tr)
        } else {
            t_wheel * ETA_ESTIMATE / (k_tot * tr)
        };
        let t_req = t_in_req + t_acc;
        this.engine.update_turbo_at(
            &cv,
            if full { f64::INFINITY } else { t_req },
            dt,
            &mut st.eng,
        );
        let t_avail = this.engine.available_at(&cv, &st.eng);

        // Brake and fuel cut-off: the engine gives at least zero brake torque when fuelled, and its
        // closed-throttle torque when the fuel is cut.
        let braking = !full && t_req < 0.0 && v > 0.0;
        st.brake_time_s = if braking { st.brake_time_s + dt } else { 0.0 };
        let idling = v < 0.05 && !full && f_dem <= f_res.max(0.0) + 1e-9;
        let fuel_cut = braking
            && st.brake_time_s >= this.fuel_cut.min_brake_time_s
            && w_e > this.fuel_cut.min_speed_radps
            && (st.locked || !has_tc);
        let t_min = if fuel_cut { cv.ctt } else { 0.0 };
        // Traction control: the engine torque is held to what the tyres can pass to the road.
        let t_traction = self.t_traction_wheel / (k_tot * ETA_ESTIMATE * tr) + t_acc;
        let t_top = num::max(num::min(t_avail, t_traction), t_min);
        let mut t_e = if full {
            t_top
        } else {
            num::clamp(t_req, t_min, t_top)
        };
        if t_e > 0.0 {
            t_e *= torque_factor;
        }
        let c = Ctx {
            v,
            dt,
            r,
            m_w,
            f_drag,
            f_roll,
            f_grade,
            f_dem,
            braking,
            f_brake_max: self.f_brake_max,
            gear: st.gear,
            k_g,
            t_acc,
        };
        let w_next = if st.locked {
            coupling::rigid::<FULL>(
                &this.gearbox,
                &this.final_drive,
                &c,
                w_e,
                t_e,
                j_es,
                alpha,
                &mut out,
            )
        } else if let Some(tc) = &this.converter {
            let j_e = this.engine.inertia_kgm2 + tc.impeller_inertia_kgm2;
            let j_ts = tc.turbine_inertia_kgm2 + this.gearbox.input_inertia_kgm2;
            if idling {
                // Report Mode 1 (idle): the converter transmits nothing; the governor holds idle.
                t_e = num::clamp(
                    t_acc + j_e * (idle - w_e) / dt,
                    cv.ctt,
                    num::max(t_avail, 0.0),
                );
                let w_n = w_e + (t_e - t_acc) * dt / j_e;
                out.engine_work_j = t_e * 0.5 * (w_e + w_n) * dt;
                if FULL {
                    out.energy.accessory_j = t_acc * 0.5 * (w_e + w_n) * dt;
                    out.energy.engine_inertia_j = (t_e - t_acc) * 0.5 * (w_e + w_n) * dt;
                }
                out.v_next = 0.0;
                w_n
            } else {
                let w_t = w_kin;
                let mut w_n = tc.solve_impeller_speed(w_e, w_t, t_e - t_acc, j_e, dt);
                if w_n < idle {
                    // Idle governor: raise torque to keep the engine at idle.
                    let hold = j_e * (idle - w_e) / dt + t_acc + tc.coupling_torques(idle, w_t).0;
                    t_e = num::min(num::max(t_e, hold), num::max(t_avail, 0.0));
                    // Unless the engine cannot make the hold torque, the solution is idle.
                    w_n = tc.solve_impeller_speed_from(idle, w_e, w_t, t_e - t_acc, j_e, dt);
                }
                coupling::converter::<FULL>(
                    tc,
                    &this.gearbox,
                    &this.final_drive,
                    &c,
                    w_e,
                    w_n,
                    t_e,
                    j_ts,
                    &mut out,
                );
                w_n
            }
        } else {
            this.launch_clutch::<FULL>(&c, st, demand, t_in_req, t_avail, &mut out)
        };
        let fuel_cut = fuel_cut && t_e <= cv.ctt + 1e-9;

        // Cylinder deactivation and fuel.
        if this.engine.has_deac() {
            let load = this.engine.bmep_pa(t_e) / this.engine.max_bmep_pa();
            let saves = this.engine.fuel_rate_at(&cv, t_e, true)
                < this.engine.fuel_rate_at(&cv, t_e, false);
            let can = this.engine.deac_can_make(w_e, t_e);
            st.deac = !fuel_cut
                && this
                    .deac
                    .next(st.deac, w_e, st.gear, load, saves, can, idling);
        }
        out.fuel_kg = if fuel_cut {
            0.0
        } else {
            this.engine.fuel_rate_at(&cv, t_e, st.deac) * dt
        };

        st.w_e = w_next;
        // The accelerator pedal as the maps read it: the share of the steady full-load torque.
        st.pedal = if full {
            1.0
        } else {
            (t_e.max(0.0) / cv.wot.max(1.0)).min(1.0)
        };
        out.engine_speed_radps = w_next;
        out.engine_torque_nm = t_e;
        out.accel_pedal = st.pedal;
        if FULL {
            let brake_j = out.energy.brake_j;
            out.brake_pedal = if brake_j > 0.0 && out.v_next + v > 0.0 {
                (brake_j / (0.5 * (v + out.v_next) * dt) * r / body.wheel.max_brake_torque_nm)
                    .min(1.0)
            } else {
                0.0
            };
        }
        out.gear = st.gear;
        out.ratio = k_g;
        out.locked = st.locked;
        out.fuel_cut = fuel_cut;
        out.deac = st.deac;
        out.idling = idling;
        out
    }
}

impl Conventional {
    /// Launch-clutch step (DCT, manual) while the clutch slips or is open.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn launch_clutch<const FULL: bool>(
        &self,
        c: &Ctx,
        st: &mut ConvState,
        demand: Demand,
        t_in_req: f64,
        t_avail: f64,
        out: &mut StepOut,
    ) -> f64 {
        let idle = self.engine.idle_speed_radps;
        let j_e = self.engine.inertia_kgm2;
        let full = matches!(demand, Demand::FullThrottle);
        let wants = full || t_in_req > 0.0;
        // Launch speed rises with the pedal: idle + 300 rpm gently, up to 2500 rpm at full pedal.
        let pedal = if full {
            1.0
        } else {
            (t_in_req / t_avail.max(1.0)).clamp(0.0, 1.0)
        };
        let target = if wants {
            idle + rpm_to_radps(300.0) + pedal * rpm_to_radps(1500.0)
        } else {
            idle
        };
        let w_e = st.w_e;
        let w_next =
            w_e + (target - w_e).clamp(-rpm_to_radps(3000.0) * c.dt, rpm_to_radps(3000.0) * c.dt);
        let t_acc = c.t_acc;
        let t_inertia = j_e * (w_next - w_e) / c.dt;
        let (t_e, t_clutch) = if wants {
            let t_c = if full {
                t_avail - t_acc - t_inertia
            } else {
                t_in_req
            };
            let t_e = (t_c + t_acc + t_inertia).clamp(0.0, t_avail.max(0.0));
            (t_e, (t_e - t_acc - t_inertia).max(0.0))
        } else {
            let t_e = (t_acc + t_inertia).clamp(self.engine.ctt_torque(w_e), t_avail.max(0.0));
            (t_e, 0.0)
        };
        // Torque the engine cannot deliver leaves the engine speed short of its target.
        let w_next = w_e + (t_e - t_acc - t_clutch) * c.dt / j_e;
        coupling::clutch_slip::<FULL>(
            &self.gearbox,
            &self.final_drive,
            c,
            w_e,
            w_next,
            t_e,
            t_clutch,
            self.gearbox.input_inertia_kgm2,
            out,
        );
        w_next
    }

    /// CVT ratio control: the ratio that puts the engine on its best-efficiency line for the power
    /// asked (report "CVT Controller"), followed with a first-order lag (Eq 28's proportional form).
    fn cvt_ratio(
        &self,
        st: &mut ConvState,
        v: f64,
        w_per_ratio: f64,
        demand: Demand,
        body: &Body,
        dt: f64,
    ) -> f64 {
        let (lo, hi) = self.gearbox.ratio_range();
        if w_per_ratio < 1e-3 {
            st.cvt_ratio = hi;
            return hi;
        }
        let w_target = match demand {
            Demand::FullThrottle => self.engine.peak_power_speed_radps,
            _ => {
                let m = body.chassis.mass_kg;
                let a = if let Demand::Acceleration(a) = demand {
                    a
                } else {
                    0.0
                };
                let p = ((m * a + body.chassis.drag_force(v)) * v).max(0.0) / ETA_ESTIMATE;
                self.cvt_line
                    .as_ref()
                    .map_or(rpm_to_radps(1500.0), |t| t.at(p))
            }
        };
        let desired = (w_target / w_per_ratio).clamp(lo, hi);
        let tau = 0.5;
        st.cvt_ratio += dt / (tau + dt) * (desired - st.cvt_ratio);
        st.cvt_ratio = st.cvt_ratio.clamp(lo, hi);
        st.cvt_ratio
    }
}

/// The engine's best-efficiency operating line: for each output power the speed of lowest fuel rate,
/// never below 1200 rpm (drivability floor).
fn best_efficiency_line(engine: &Engine) -> Result<Table1> {
    let p_max = engine.peak_power_w;
    let n = 41;
    let w_lo = rpm_to_radps(1200.0).max(engine.idle_speed_radps);
    let w_hi = engine.max_speed_radps;
    let mut powers = Vec::with_capacity(n);
    let mut speeds = Vec::with_capacity(n);
    for i in 0..n {
        let p = p_max * i as f64 / (n - 1) as f64 * 0.999;
        speeds.push(engine.best_speed_for_power(p, w_lo, w_hi, 199));
        powers.push(p);
    }
    powers[0] = 0.0;
    Table1::new("cvt best-efficiency line", powers, speeds)
}
