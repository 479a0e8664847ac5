//! Conventional powertrain: engine, start-up device (torque converter or launch clutch), gearbox and
//! final drive, with its vehicle-level controller (report "Low-Level Controller Summary for Engine
//! and Transmission Models", Tables 5-7): driver demand to engine torque and brake, gear selection,
//! lock-up, fuel cut-off, cylinder deactivation, idle hold, CVT ratio. The physics of each step is in
//! `coupling`; this module decides.

use crate::components::engine::{Engine, EngineState};
use crate::components::final_drive::FinalDrive;
use crate::components::gearbox::{Gearbox, MAX_GEARS};
use crate::components::torque_converter::TorqueConverter;
use crate::control::engine_ctrl::{DeacRule, FuelCutRule};
use crate::control::lockup::LockupRule;
use crate::control::shift_controller::{ShiftController, ShiftInputs, ShiftState};
use crate::error::Result;
use crate::interp::Table1;
use crate::num;
use crate::powertrain::coupling::{self, Ctx, Mass};
use crate::powertrain::{Body, Demand, StepEnv, StepOut};
use crate::units::rpm_to_radps;

mod decoupled;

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
    /// Inertia turning with the crankshaft (kg·m²): the engine's, plus that of a machine coupled
    /// to it ([`Self::with_crank_inertia`]).
    j_crank_kgm2: f64,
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
    /// Engine speed change over the previous step (rad/s): extrapolated, the first guess of the
    /// converter's implicit solve.
    pub dw_e: f64,
}

impl ConvState {
    /// Equal to the bit (floats compared by their bits): a step from either gives the same result.
    pub fn same_bits(&self, o: &Self) -> bool {
        let b = |x: f64, y: f64| x.to_bits() == y.to_bits();
        b(self.w_e, o.w_e)
            && self.gear == o.gear
            && self.shift.same_bits(&o.shift)
            && self.locked == o.locked
            && b(self.cvt_ratio, o.cvt_ratio)
            && b(self.eng.boost_torque_nm, o.eng.boost_torque_nm)
            && self.deac == o.deac
            && b(self.brake_time_s, o.brake_time_s)
            && b(self.pedal, o.pedal)
            && b(self.dw_e, o.dw_e)
    }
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
            j_crank_kgm2: engine.inertia_kgm2,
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

    /// The same powertrain with `j_kgm2` more inertia turning with the crankshaft whenever the
    /// engine turns: a machine's rotor on the shaft between the engine clutch and the gearbox (a
    /// parallel hybrid's), which the coupled step then accelerates with the engine.
    pub fn with_crank_inertia(mut self, j_kgm2: f64) -> Self {
        self.j_crank_kgm2 += j_kgm2;
        self.j_engine_side_kgm2 += j_kgm2;
        self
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
            dw_e: 0.0,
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
        let m_w = m + j_dl / (r * r);
        let j_slip = self.gearbox.input_inertia_kgm2
            + self
                .converter
                .as_ref()
                .map_or(0.0, |c| c.turbine_inertia_kgm2);
        let consts = GearConsts {
            kfd,
            r,
            inv_r: 1.0 / r,
            m_w,
            j_es: self.j_engine_side_kgm2,
            j_slip,
        };
        let n_gears = self.gearbox.n_gears().min(MAX_GEARS);
        let mut gears = [GearConst::default(); MAX_GEARS + 1];
        for (g, gc) in gears.iter_mut().enumerate().take(n_gears + 1).skip(1) {
            *gc = consts.gear(self.gearbox.ratio(g));
        }
        Prepared {
            pt: self,
            body,
            consts,
            gears,
            n_gears,
            fd_per_r: kfd * (1.0 / r),
            f_brake_max: body.wheel.max_brake_torque_nm / r,
            f_traction: body.wheel.traction_force(m),
            coastdown,
            cvt: self.gearbox.kind.is_cvt(),
        }
    }
}

/// What a step needs of one gear (or one CVT ratio), worked out once per vehicle so that the step
/// multiplies where it would divide.
#[derive(Debug, Clone, Copy, Default)]
struct GearConst {
    /// Gearbox ratio.
    k_g: f64,
    /// Gearbox-input speed per vehicle speed k_tot/r (rad/m).
    kr: f64,
    /// r / (k_tot·η̂): wheel force to gearbox-input torque when driving (m).
    r_inv_k_eta: f64,
    /// r·η̂ / k_tot: the same when the wheels drive (m).
    r_eta_over_k: f64,
    /// Equivalent mass of the rigid driveline, m_w + J_engine-side·kr² (Eq 17, 60).
    locked: Mass,
    /// Equivalent mass with the converter or clutch slipping, m_w + J_turbine-side·kr².
    slip: Mass,
}

/// The vehicle constants a [`GearConst`] is built from.
#[derive(Debug, Clone, Copy)]
struct GearConsts {
    kfd: f64,
    r: f64,
    inv_r: f64,
    m_w: f64,
    j_es: f64,
    j_slip: f64,
}

impl GearConsts {
    #[inline(always)]
    fn gear(&self, k_g: f64) -> GearConst {
        let k_tot = k_g * self.kfd;
        let kr = k_tot * self.inv_r;
        GearConst {
            k_g,
            kr,
            r_inv_k_eta: self.r / (k_tot * ETA_ESTIMATE),
            r_eta_over_k: self.r * ETA_ESTIMATE / k_tot,
            locked: Mass::new(self.m_w + self.j_es * kr * kr),
            slip: Mass::new(self.m_w + self.j_slip * kr * kr),
        }
    }
}

/// A conventional powertrain prepared for one body (see [`Conventional::prepare`]).
#[derive(Debug, Clone, Copy)]
pub struct Prepared<'a> {
    pt: &'a Conventional,
    body: &'a Body,
    /// What the gear constants are built from (the CVT builds its ratio's every step).
    consts: GearConsts,
    /// Constants of gears 1..=n_gears (index 0 unused).
    gears: [GearConst; MAX_GEARS + 1],
    /// Gears of the box (at most `MAX_GEARS`).
    n_gears: usize,
    /// Final-drive input speed per vehicle speed k_fd/r (rad/m).
    fd_per_r: f64,
    /// Largest brake force (N), Eq 58.
    f_brake_max: f64,
    /// Largest tractive force (N).
    f_traction: f64,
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
        let inv_dt = env.inv_dt;
        let r = body.wheel.radius_m;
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
        let m_w = self.consts.m_w;

        // Gear (or CVT ratio) selection.
        let w_per_ratio = v * self.fd_per_r;
        let mut alpha = 1.0;
        // Engine torque scale in a shift's torque hole (`None` outside shifts).
        let mut torque_factor = None;
        let cvt_gear;
        let gc: &GearConst = if self.cvt {
            st.gear = 1;
            cvt_gear = self
                .consts
                .gear(this.cvt_ratio(st, v, w_per_ratio, demand, body, dt));
            &cvt_gear
        } else {
            let g = self.shift_gear(
                st,
                demand,
                v,
                dt,
                &mut out,
                (&mut alpha, &mut torque_factor),
            );
            &self.gears[g]
        };
        let k_g = gc.k_g;
        let w_kin = gc.kr * v;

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
        let m_eff = if st.locked { gc.locked.m } else { m_w };
        let f_res = f_drag + f_roll + f_grade;
        let f_dem = match demand {
            Demand::Acceleration(a) => m_eff * a + f_res,
            Demand::FullThrottle => f64::INFINITY,
        };

        // Engine torque request at the gearbox input.
        let w_e = st.w_e;
        let t_acc = body
            .accessories
            .engine_torque_with(w_e, env.engine_extra_load_w);
        let cv = this.engine.curves(w_e);
        // For the pedal at the end of the step, worked out now, off the critical path.
        let inv_wot = 1.0 / num::max(cv.wot, 1.0);
        let inv_tr = match (&this.converter, st.locked) {
            (Some(tc), false) if w_e > 1.0 => Some(1.0 / tc.torque_ratio(w_kin / w_e)),
            _ => None,
        };
        // The wheel torque f_dem·r turned into a gearbox-input torque; the radius is in the gear's
        // factors, so that the product is one multiplication on the step's chain.
        let t_in_req = if f_dem >= 0.0 {
            f_dem * gc.r_inv_k_eta
        } else {
            f_dem * gc.r_eta_over_k
        };
        let (t_in_req, inv_tr) = match inv_tr {
            Some(x) => (t_in_req * x, x),
            None => (t_in_req, 1.0),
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
            && st.brake_time_s >= this.fuel_cut.min_brake_time_s - num::TIMER_EPS_S
            && w_e > this.fuel_cut.min_speed_radps
            && (st.locked || !has_tc);
        let t_min = if fuel_cut { cv.ctt } else { 0.0 };
        // Traction control: the engine torque is held to what the tyres can pass to the road. At
        // full pedal the rotating parts' share is counted (see `full_pedal_traction`); following a
        // trace the demand is a wheel force, capped as it stands.
        let (t_traction, t_clutch_max) = if full {
            self.full_pedal_traction(st, gc, (v, w_kin), f_res, t_acc, dt)
        } else {
            (
                self.f_traction * gc.r_inv_k_eta * inv_tr + t_acc,
                f64::INFINITY,
            )
        };
        let t_top = num::max(num::min(t_avail, t_traction), t_min);
        // With a crank machine, engine and machine together serve the request.
        let t_min_engine = t_min;
        let (t_min, t_top, t_avail_c) = match env.crank_machine {
            None => (t_min, t_top, t_avail),
            Some(m) => {
                let lo = t_min - m.regen_max_nm;
                let avail = t_avail + m.assist_max_nm;
                (lo, num::max(num::min(avail, t_traction), lo), avail)
            }
        };
        // The request is nearly always strictly within its bounds; then it is the torque, as
        // `num::clamp` would give (at a bound, the rare branch gives clamp's own result). A branch
        // the processor predicts keeps the bounds (read from the engine speed) off the step's chain
        // of dependent operations, where `minsd`/`maxsd` would put them, and the torque at the
        // gearbox input is the request's own, t_in_req, not (t_in_req + t_acc) − t_acc.
        let (mut t_e, mut t_in_q) = if !full && t_req > t_min && t_req < t_top {
            (t_req, t_in_req)
        } else {
            bounded_request(full, t_req, t_min, t_top, t_acc)
        };
        if let Some(f) = torque_factor {
            if t_e > 0.0 {
                t_e *= f;
                t_in_q = t_e - t_acc;
            }
        }
        let c = Ctx {
            v,
            dt,
            inv_r: self.consts.inv_r,
            inv_dt,
            w_fd: w_per_ratio,
            kr: gc.kr,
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
            let w = coupling::rigid::<FULL>(
                &this.gearbox,
                &this.final_drive,
                &c,
                w_e,
                (t_e, t_in_q),
                j_es,
                alpha,
                gc.locked.inv,
                &mut out,
            );
            if full
                && torque_factor.is_some()
                && w_e > w_kin
                && m_w * (out.v_next - v) * inv_dt + f_res > self.f_traction
            {
                let (w_slip, t_e_slip) =
                    self.upshift_at_traction::<FULL>(&c, gc, (w_e, t_e), t_clutch_max, &mut out);
                t_e = t_e_slip;
                w_slip
            } else {
                w
            }
        } else if let Some(tc) = &this.converter {
            let j_e = this.j_crank_kgm2 + tc.impeller_inertia_kgm2;
            if idling {
                // Report Mode 1 (idle): the converter transmits nothing; the governor holds idle.
                t_e = num::clamp(
                    t_acc + j_e * (idle - w_e) * inv_dt,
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
                // The torque that holds the engine at idle over the step. The implicit balance
                // J·(ω − ω₀)/dt = T_e − T_acc − T_impeller(ω) is increasing in ω, so with less
                // torque than that its solution lies below idle, and the idle governor acts
                // without the solve being needed first.
                let hold = j_e * (idle - w_e) * inv_dt + t_acc + tc.coupling_torques(idle, w_t).0;
                let w_n = if t_e < hold {
                    // Idle governor: raise torque to keep the engine at idle.
                    t_e = num::min(hold, num::max(t_avail, 0.0));
                    // Unless the engine cannot make the hold torque, the solution is idle.
                    tc.solve_impeller_speed_from(idle, w_e, w_t, t_e - t_acc, j_e, dt)
                } else {
                    tc.solve_impeller_speed_from(w_e + st.dw_e, w_e, w_t, t_e - t_acc, j_e, dt)
                };
                coupling::converter::<FULL>(
                    tc,
                    &this.gearbox,
                    &this.final_drive,
                    &c,
                    w_e,
                    w_n,
                    t_e,
                    gc.slip,
                    &mut out,
                );
                w_n
            }
        } else {
            let (w, t_clutch_e) = this.launch_clutch::<FULL>(
                &c,
                st,
                demand,
                t_in_req,
                (t_avail_c, t_clutch_max),
                gc.slip,
                &mut out,
            );
            // At full pedal the launch controller sets the engine torque (traction control
            // holds it below full load); following a trace the request stands.
            if full {
                t_e = t_clutch_e;
            }
            w
        };
        // The crank torque split between the machine and the engine: the engine at the torque
        // left by the machine's preferred share, within its bounds and the machine's limits.
        let t_crank = t_e;
        if let Some(m) = env.crank_machine {
            let lo = num::max(t_min_engine, t_crank - m.assist_max_nm);
            let hi = num::min(num::max(t_avail, t_min_engine), t_crank + m.regen_max_nm);
            t_e = num::clamp(
                num::max(t_crank - m.preferred_nm, m.engine_min_nm),
                lo,
                num::max(hi, lo),
            );
            let t_m = t_crank - t_e;
            let w_mid = 0.5 * (w_e + w_next);
            out.machine_torque_nm = t_m;
            out.machine_work_j = t_m * w_mid * dt;
            out.engine_work_j -= out.machine_work_j;
        }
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

        st.dw_e = w_next - w_e;
        st.w_e = w_next;
        // The accelerator pedal as the maps read it: the share of the steady full-load torque.
        st.pedal = if full {
            1.0
        } else {
            (t_crank.max(0.0) * inv_wot).min(1.0)
        };
        out.engine_speed_radps = w_next;
        out.engine_torque_nm = t_e;
        out.accel_pedal = st.pedal;
        if FULL {
            out.energy
                .book_engine(out.fuel_kg, this.engine.lhv_j_per_kg, out.engine_work_j);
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

impl Prepared<'_> {
    /// Gear selection of a stepped box (shift maps and state machine) for a step at speed `v`:
    /// returns the gear (its index in the gear constants), records a shift that starts in `out`,
    /// and during a shift sets the input-speed filter weight (Eq 10; left at 1 outside shifts) and
    /// the engine-torque scale of the torque hole (left `None` outside shifts).
    #[inline(always)]
    fn shift_gear(
        &self,
        st: &mut ConvState,
        demand: Demand,
        v: f64,
        dt: f64,
        out: &mut StepOut,
        (alpha, torque_factor): (&mut f64, &mut Option<f64>),
    ) -> usize {
        let this = self.pt;
        let full = matches!(demand, Demand::FullThrottle);
        let inp = ShiftInputs {
            v,
            pedal: if full { 1.0 } else { st.pedal },
            w_per_ratio: v * self.fd_per_r,
            idle_radps: this.engine.idle_speed_radps,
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
            *torque_factor = Some(this.gearbox.shift.torque_factor(elapsed_s));
            // Eq 10: input speed low-pass filtered during shifts, but not in performance tests.
            if !full {
                let tau = this.gearbox.shift.speed_filter_tau_s;
                *alpha = dt / (tau + dt);
            }
        }
        g.clamp(1, self.n_gears)
    }
}

impl Prepared<'_> {
    /// Traction control at full pedal: the largest engine torque, and the largest clutch torque,
    /// that keep the tyre force at the traction limit `F` (see
    /// [`Wheel::traction_coefficient`](crate::components::wheel::Wheel)). The vehicle then
    /// accelerates at `a = (F − road load) / m_w`, and the rotating parts between engine and tyre
    /// take their share of the torque before the tyre sees it (Eq 17, 60: they are part of the
    /// equivalent mass). With the driveline rigid the axle must pass `F + kr·T_j`, where
    /// `T_j = J_engine-side·(kr·(v + a·dt) − ω)/dt` is the rigid solver's inertia torque
    /// (`J·kr·a` in a fixed gear); with the converter unlocked the turbine must pass
    /// `F + J_turbine-side·kr²·a` at the axle, reached at the impeller speed ω* where the turbine
    /// torque of Eq 33-35 equals it, and the engine torque that brings the engine there over the
    /// step is `J_e·(ω* − ω)/dt + T_impeller(ω*) + T_acc` (the converter solver's implicit
    /// balance); a slipping clutch (launch clutch, or the shifting clutches in
    /// [`Self::upshift_at_traction`]) passes the turbine-side figure. Axle forces are turned into
    /// gearbox-input torques through the gearbox and final-drive losses. Holding the engine torque
    /// to the tyre's share alone would let the engine's inertia (which grows with its power) rob
    /// the tyre of its grip, and 0-60 mph would grow with more power.
    #[cold]
    #[inline(never)]
    fn full_pedal_traction(
        &self,
        st: &ConvState,
        gc: &GearConst,
        (v, w_kin): (f64, f64),
        f_res: f64,
        t_acc: f64,
        dt: f64,
    ) -> (f64, f64) {
        let pt = self.pt;
        let f = self.f_traction;
        let a = num::max((f - f_res) / self.consts.m_w, 0.0);
        let kr2 = gc.kr * gc.kr;
        // The gearbox-input torque that gives axle force `f_axle` through the gearbox and final
        // drive losses (the solvers' own `driveline`), by fixed-point steps from the η̂ estimate:
        // the axle force rises with slope ≈ k·η/r, so each step shrinks the error by |1 − η/η̂|.
        let w_fd = v * self.fd_per_r;
        let input_for = |f_axle: f64| {
            let axle = |t: f64| {
                let t_fd = (t - pt.gearbox.loss_torque(st.gear, gc.k_g, w_kin, t)) * gc.k_g;
                (t_fd - pt.final_drive.loss_torque(w_fd, t_fd)) * self.fd_per_r
            };
            let mut t = f_axle * gc.r_inv_k_eta;
            for _ in 0..4 {
                t += (f_axle - axle(t)) * gc.r_inv_k_eta;
            }
            t
        };
        let t_slip = input_for(f + self.consts.j_slip * kr2 * a);
        if st.locked {
            // The engine-side inertia torque of the rigid step: the engine goes to kr·v at the
            // end of the step (kr·a·J in a fixed gear; in a CVT whose ratio falls as the vehicle
            // gathers speed, what the engine speed actually does).
            let t_j = self.consts.j_es * (gc.kr * (v + a * dt) - st.w_e) / dt;
            let t_in = input_for(f + gc.kr * t_j);
            return (t_in + t_acc, t_slip);
        }
        match &pt.converter {
            Some(tc) => {
                let j_e = pt.j_crank_kgm2 + tc.impeller_inertia_kgm2;
                let w_star = tc.impeller_speed_for_turbine_torque(w_kin, t_slip);
                let t_imp = tc.coupling_torques(w_star, w_kin).0;
                (j_e * (w_star - st.w_e) / dt + t_imp + t_acc, t_slip)
            }
            None => (f64::INFINITY, t_slip),
        }
    }

    /// An upshift at full pedal whose rigid step would pass the tyre more than its traction limit
    /// (the engine's inertia released in one step, a surge that grows with the engine's size): the
    /// shifting clutches slip instead, passing at most `t_clutch_max` (the traction-limited torque
    /// at the gearbox input, see [`Self::full_pedal_traction`]), while the engine speed falls
    /// towards the new gear's speed with the report's shift lag (Eq 10, time constant
    /// `speed_filter_tau_s`), the engine torque cut as far as that needs (never below zero).
    /// Returns the engine speed at the end of the step and the engine torque.
    #[cold]
    #[inline(never)]
    fn upshift_at_traction<const FULL: bool>(
        &self,
        c: &Ctx,
        gc: &GearConst,
        (w_e, t_e): (f64, f64),
        t_clutch_max: f64,
        out: &mut StepOut,
    ) -> (f64, f64) {
        let pt = self.pt;
        // Inertia upstream of the shifting clutches: everything at engine speed but the gearbox
        // input side, which turns with the new gear.
        let j_up = pt.j_engine_side_kgm2 - self.consts.j_slip;
        let tau = pt.gearbox.shift.speed_filter_tau_s;
        let w_target = w_e + c.dt / (tau + c.dt) * (c.kr * c.v - w_e);
        let t_lag = j_up * (w_target - w_e) * c.inv_dt;
        let t_clutch = num::max(num::min(t_e - c.t_acc - t_lag, t_clutch_max), 0.0);
        let t_e = num::clamp(t_clutch + c.t_acc + t_lag, 0.0, num::max(t_e, 0.0));
        let w_next = w_e + (t_e - c.t_acc - t_clutch) * c.dt / j_up;
        coupling::clutch_slip::<FULL>(
            &pt.gearbox,
            &pt.final_drive,
            c,
            w_e,
            w_next,
            t_e,
            t_clutch,
            gc.slip,
            out,
        );
        (w_next, t_e)
    }
}

/// The engine torque and the gearbox-input torque (less the accessories) when the request is out of
/// its bounds or the pedal is held down (`full`): kept out of line, so that the test before it
/// stays a branch.
#[cold]
#[inline(never)]
fn bounded_request(full: bool, t_req: f64, t_min: f64, t_top: f64, t_acc: f64) -> (f64, f64) {
    let t_e = if full {
        t_top
    } else {
        num::clamp(t_req, t_min, t_top)
    };
    (t_e, t_e - t_acc)
}

impl Conventional {
    /// Launch-clutch step (DCT, manual) while the clutch slips or is open; at full pedal the clutch
    /// passes at most `t_clutch_max` (traction control). Returns the engine speed at the end of
    /// the step and the engine torque.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn launch_clutch<const FULL: bool>(
        &self,
        c: &Ctx,
        st: &mut ConvState,
        demand: Demand,
        t_in_req: f64,
        (t_avail, t_clutch_max): (f64, f64),
        m_slip: Mass,
        out: &mut StepOut,
    ) -> (f64, f64) {
        let idle = self.engine.idle_speed_radps;
        let j_e = self.j_crank_kgm2;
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
                num::min(t_avail - t_acc - t_inertia, t_clutch_max)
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
            m_slip,
            out,
        );
        (w_next, t_e)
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
        // At full pedal the model-based ratio control (report Figure 34) holds the engine at its
        // peak-power speed as the vehicle gathers speed, as a CVT does at wide-open throttle:
        // the ratio follows the demand within the step. A first-order lag there trails the falling
        // demand by τ·di/dt, which near the traction limit carries the engine past its maximum
        // speed, where it gives no torque. Following a trace the lag smooths the ratio.
        let tau = if matches!(demand, Demand::FullThrottle) {
            0.0
        } else {
            0.5
        };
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
