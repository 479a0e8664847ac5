//! The conventional driveline with its engine decoupled (a pre-transmission parallel hybrid in EV
//! mode, report "Parallel HEV"): the engine clutch open and the engine stopped, the electric machine
//! alone turning the shaft upstream of the start-up device (torque converter or launch clutch) and
//! driving the gearbox through it, or braking the vehicle regeneratively.
//!
//! A parallel hybrid's controller calls [`Prepared::step_decoupled`] instead of
//! [`Prepared::step`] in EV mode (a separate entry point, so that the engine's step carries no
//! test for it). The step asks of the [`CrankMachine`] its torque bounds at the shaft
//! (`assist_max_nm`, `regen_max_nm`; `preferred_nm` is not read) and its rotor inertia; the
//! request is the driver's, turned into a gearbox-input torque as in the engine's step, served by
//! the machine within its bounds (the friction brakes take the rest of a braking request). The engine burns nothing, has no closed-throttle drag, no idle
//! governor, and its inertia is off the shaft; the mechanical accessories, which the engine drives,
//! are off too (a hybrid carries its accessories on the battery bus). [`ConvState::w_e`] holds the
//! shaft's speed (the machine's); [`StepOut::engine_speed_radps`] is zero.
//!
//! - Launch clutch (DCT, manual): the machine gives torque from standstill, so the clutch stays
//!   engaged and the driveline is rigid (machine, gearbox input and the wheel side as one body);
//!   the shaft stops with the vehicle.
//! - Torque converter: locked by the engine's lock-up rule. Unlocked, the machine takes the
//!   impeller speed at which the turbine passes the request (Eq 33-35), within its bounds; a
//!   request to coast or brake gets no machine torque (the friction brakes take it); at standstill
//!   without demand the machine brings the shaft to rest and the converter passes nothing.
//!
//! The step books [`StepOut::machine_work_j`] and [`StepOut::machine_torque_nm`]; the engine's work
//! and fuel are zero, and the energy ledger's mechanical node closes with the machine's work as its
//! source (the caller books it in the ledger with the machine's loss and the battery, as the BISG
//! does).

use super::{ConvState, GearConst, Prepared};
use crate::num;
use crate::powertrain::coupling::{self, Ctx, Mass};
use crate::powertrain::{CrankMachine, Demand, StepEnv, StepOut};

impl Prepared<'_> {
    /// One step with the engine clutch open, the engine stopped and the machine `m` alone on the
    /// shaft upstream of the start-up device (see the module documentation); `env.crank_machine`
    /// and `env.engine_extra_load_w` are not read. With `FULL` the step books its energy flows and
    /// the brake pedal, as [`Prepared::step`] does.
    pub fn step_decoupled<const FULL: bool>(
        &self,
        st: &mut ConvState,
        demand: Demand,
        env: &StepEnv,
        m: &CrankMachine,
    ) -> StepOut {
        let this = self.pt;
        let body = self.body;
        let mut out = StepOut::default();
        let (v, dt, inv_dt) = (env.v, env.dt, env.inv_dt);
        let r = body.wheel.radius_m;
        let idle = this.engine.idle_speed_radps;
        let full = matches!(demand, Demand::FullThrottle);

        let mass = body.chassis.mass_kg;
        let (f_grade, cos_g) = body.chassis.grade_force(env.grade);
        let f_drag = body.chassis.drag_force(v);
        let f_roll = if self.coastdown {
            0.0
        } else {
            body.wheel.rolling_force(v, mass, cos_g)
        };
        let m_w = self.consts.m_w;
        let f_res = f_drag + f_roll + f_grade;

        let mut alpha = 1.0;
        let mut torque_factor = None;
        let mut cvt_gear = GearConst::default();
        let gc = self.decoupled_gear(
            st,
            demand,
            env,
            &mut out,
            (&mut alpha, &mut torque_factor),
            &mut cvt_gear,
        );
        let w_kin = gc.kr * v;

        // Inertia upstream of the start-up device (rotor, impeller), and of the rigid driveline.
        let j_up = m.rotor_inertia_kgm2
            + this
                .converter
                .as_ref()
                .map_or(0.0, |tc| tc.impeller_inertia_kgm2);
        let j_rigid = j_up + self.consts.j_slip;
        let m_locked = Mass::new(m_w + j_rigid * gc.kr * gc.kr);
        st.locked = if self.cvt {
            this.lockup.cvt_locked(v, w_kin, idle)
        } else if this.converter.is_some() {
            this.lockup.locked(st.gear, w_kin, idle)
        } else {
            true
        };
        let rigid = st.locked || this.converter.is_none();

        let m_eff = if rigid { m_locked.m } else { m_w };
        let f_dem = match demand {
            Demand::Acceleration(a) => m_eff * a + f_res,
            Demand::FullThrottle => f64::INFINITY,
        };
        let t_in_req = if f_dem >= 0.0 {
            f_dem * gc.r_inv_k_eta
        } else {
            f_dem * gc.r_eta_over_k
        };
        let t_lo = -num::max(m.regen_max_nm, 0.0);
        let t_hi = num::max(
            num::min(m.assist_max_nm, self.f_traction * gc.r_inv_k_eta),
            t_lo,
        );
        let braking = !full && t_in_req < 0.0 && v > 0.0;
        st.brake_time_s = if braking { st.brake_time_s + dt } else { 0.0 };
        let idling = v < 0.05 && !full && f_dem <= f_res.max(0.0) + 1e-9;
        let scale = |t: f64| match torque_factor {
            Some(f) if t > 0.0 => t * f,
            _ => t,
        };

        let c = Ctx {
            v,
            dt,
            inv_r: self.consts.inv_r,
            inv_dt,
            w_fd: v * self.fd_per_r,
            kr: gc.kr,
            m_w,
            f_drag,
            f_roll,
            f_grade,
            f_dem,
            braking,
            f_brake_max: self.f_brake_max,
            gear: st.gear,
            k_g: gc.k_g,
            t_acc: 0.0,
        };
        let w = st.w_e;
        let (w_next, t_m) = match (&this.converter, rigid) {
            (Some(_), false) if idling => {
                // The machine brings the shaft to rest (within its bounds); the converter, its
                // turbine held with the vehicle, passes nothing.
                let t = if j_up > 0.0 {
                    num::clamp(-j_up * w * inv_dt, t_lo, num::max(t_hi, 0.0))
                } else {
                    0.0
                };
                let w_n = if j_up > 0.0 {
                    num::max(w + t * dt / j_up, 0.0)
                } else {
                    0.0
                };
                out.engine_work_j = t * 0.5 * (w + w_n) * dt;
                if FULL {
                    out.energy.engine_inertia_j = out.engine_work_j;
                }
                out.v_next = 0.0;
                (w_n, t)
            }
            (Some(tc), false) => {
                let w_t = w_kin;
                let t = if full {
                    t_hi
                } else if t_in_req > 0.0 {
                    // The impeller speed at which the turbine passes the request, and the machine
                    // torque that takes the shaft there over the step.
                    let w_star = tc.impeller_speed_for_turbine_torque(w_t, t_in_req);
                    let t_imp = tc.coupling_torques(w_star, w_t).0;
                    num::clamp(
                        j_up * (w_star - w) * inv_dt + t_imp,
                        0.0,
                        num::max(t_hi, 0.0),
                    )
                } else {
                    0.0
                };
                let t = scale(t);
                let w_n = tc.solve_impeller_speed_from(w + st.dw_e, w, w_t, t, j_up, dt);
                coupling::converter::<FULL>(
                    tc,
                    &this.gearbox,
                    &this.final_drive,
                    &c,
                    w,
                    w_n,
                    t,
                    gc.slip,
                    &mut out,
                );
                (w_n, t)
            }
            _ => {
                // At rest and asked to stay there the brakes hold the vehicle: the machine gives
                // nothing (pushing against the road load's constant term would creep the vehicle
                // forward at stall current), and the road load brings a residual speed to rest.
                let t = if full {
                    t_hi
                } else if idling {
                    0.0
                } else {
                    num::clamp(t_in_req, t_lo, t_hi)
                };
                let t = scale(t);
                let w_n = coupling::rigid::<FULL>(
                    &this.gearbox,
                    &this.final_drive,
                    &c,
                    w,
                    (t, t),
                    j_rigid,
                    alpha,
                    m_locked.inv,
                    &mut out,
                );
                (w_n, t)
            }
        };
        // The solvers book the shaft's work as the engine's: here it is the machine's.
        out.machine_torque_nm = t_m;
        out.machine_work_j = out.engine_work_j;
        out.engine_work_j = 0.0;
        out.fuel_kg = 0.0;
        st.deac = false;
        st.dw_e = w_next - w;
        st.w_e = w_next;
        st.pedal = if full {
            1.0
        } else {
            (t_m.max(0.0) / num::max(m.assist_max_nm, 1.0)).min(1.0)
        };
        out.engine_speed_radps = 0.0;
        out.engine_torque_nm = 0.0;
        out.accel_pedal = st.pedal;
        if FULL {
            out.energy
                .book_engine(0.0, this.engine.lhv_j_per_kg, out.engine_work_j);
            let brake_j = out.energy.brake_j;
            out.brake_pedal = if brake_j > 0.0 && out.v_next + v > 0.0 {
                (brake_j / (0.5 * (v + out.v_next) * dt) * r / body.wheel.max_brake_torque_nm)
                    .min(1.0)
            } else {
                0.0
            };
        }
        out.gear = st.gear;
        out.ratio = gc.k_g;
        out.locked = st.locked;
        out.idling = idling;
        out.engine_off = true;
        out
    }

    /// The gear of a decoupled step: the CVT's ratio, or the shift controller's gear (with the
    /// shift's speed filter weight and torque factor).
    #[inline(always)]
    fn decoupled_gear<'g>(
        &'g self,
        st: &mut ConvState,
        demand: Demand,
        env: &StepEnv,
        out: &mut StepOut,
        filter: (&mut f64, &mut Option<f64>),
        cvt_gear: &'g mut GearConst,
    ) -> &'g GearConst {
        let (v, dt) = (env.v, env.dt);
        if self.cvt {
            st.gear = 1;
            *cvt_gear = self.consts.gear(self.pt.cvt_ratio(
                st,
                v,
                v * self.fd_per_r,
                demand,
                self.body,
                dt,
            ));
            cvt_gear
        } else {
            let g = self.shift_gear(st, demand, v, dt, out, filter);
            &self.gears[g]
        }
    }

    /// Whether a decoupled step is at rest: vehicle and shaft stopped, on the flat, asked to stay
    /// stopped (a deceleration or none). Then the brakes hold the vehicle, the machine gives
    /// nothing and nothing moves: [`Self::step_decoupled_at_rest`] is that step.
    #[inline(always)]
    pub fn decoupled_at_rest(st: &ConvState, demand: Demand, env: &StepEnv) -> bool {
        matches!(demand, Demand::Acceleration(a) if a <= 0.0)
            && env.v == 0.0
            && st.w_e == 0.0
            && env.grade == 0.0
    }

    /// [`Self::step_decoupled`] at rest ([`Self::decoupled_at_rest`]), without the force balance
    /// whose every term is zero there: the controller's state moves as in the full step (the
    /// shift controller, the CVT's ratio, lock-up, the pedals and timers), the vehicle and the
    /// shaft stay stopped and no energy flows. A waiting hybrid takes this step for most of its
    /// stops; `simcore`'s tests check it against the full step.
    pub fn step_decoupled_at_rest<const FULL: bool>(
        &self,
        st: &mut ConvState,
        demand: Demand,
        env: &StepEnv,
    ) -> StepOut {
        let this = self.pt;
        let mut out = StepOut::default();
        let (mut alpha, mut torque_factor) = (1.0, None);
        let mut cvt_gear = GearConst::default();
        let gc = *self.decoupled_gear(
            st,
            demand,
            env,
            &mut out,
            (&mut alpha, &mut torque_factor),
            &mut cvt_gear,
        );
        let idle = this.engine.idle_speed_radps;
        st.locked = if self.cvt {
            this.lockup.cvt_locked(0.0, 0.0, idle)
        } else if this.converter.is_some() {
            this.lockup.locked(st.gear, 0.0, idle)
        } else {
            true
        };
        st.brake_time_s = 0.0;
        st.deac = false;
        st.dw_e = 0.0;
        st.pedal = 0.0;
        out.gear = st.gear;
        out.ratio = gc.k_g;
        out.locked = st.locked;
        out.idling = true;
        out.engine_off = true;
        out
    }
}
