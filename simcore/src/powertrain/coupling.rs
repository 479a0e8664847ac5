//! The three ways a conventional driveline can be coupled within one step, as plant physics:
//! rigid (converter locked or clutch engaged, Eq 9-17, 55-67, 71-74), through the unlocked torque
//! converter (Eq 33-35, engine and vehicle as two bodies), and through a slipping launch clutch.
//!
//! Each solver integrates the vehicle speed over the step with the forces at the start of the step
//! and, asked for it (`FULL`), books every energy flow with mid-step speeds, so the energy balance of
//! a cycle closes: engine work = accessories + Δ(rotating KE) + converter, clutch, gearbox and
//! final-drive losses + Δ(vehicle KE) + brakes + drag + rolling + grade. The engine work is booked
//! always (the engine efficiency of the summary reads it).

use crate::components::final_drive::FinalDrive;
use crate::components::gearbox::Gearbox;
use crate::components::torque_converter::TorqueConverter;
use crate::num;
use crate::powertrain::StepOut;

/// Quantities of the step shared by the three solvers.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ctx {
    /// Vehicle speed at the start (m/s).
    pub v: f64,
    /// Step (s).
    pub dt: f64,
    /// Reciprocal of the wheel radius (1/m).
    pub inv_r: f64,
    /// Reciprocal of the step (1/s).
    pub inv_dt: f64,
    /// Final-drive input speed (rad/s) at the start of the step.
    pub w_fd: f64,
    /// Gearbox-input speed per vehicle speed in the gear (rad/m): k_g·k_fd/r.
    pub kr: f64,
    /// Static mass plus wheel-side rotating inertia (wheels, final drive, gearbox output) over r² (kg).
    pub m_w: f64,
    /// Drag (or coastdown) force (N).
    pub f_drag: f64,
    /// Rolling force (N).
    pub f_roll: f64,
    /// Grade force (N).
    pub f_grade: f64,
    /// Wheel force the controller asks for (N); with `braking`, the brakes take whatever the
    /// powertrain delivers above it.
    pub f_dem: f64,
    /// The driver is braking.
    pub braking: bool,
    /// Largest brake force (N).
    pub f_brake_max: f64,
    /// Gear (1-based).
    pub gear: usize,
    /// Gearbox ratio.
    pub k_g: f64,
    /// Overall ratio k_g·k_fd.
    pub k_tot: f64,
    /// Accessory torque on the engine (N·m).
    pub t_acc: f64,
}

impl Ctx {
    #[inline]
    fn f_res(&self) -> f64 {
        self.f_drag + self.f_roll + self.f_grade
    }

    /// Brake force (N) that brings the drive force `f_drive` down to the demand.
    #[inline]
    fn brake_for(&self, f_drive: f64) -> f64 {
        if self.braking {
            num::clamp(f_drive - self.f_dem, 0.0, self.f_brake_max)
        } else {
            0.0
        }
    }
}

/// An equivalent mass (kg) and its reciprocal, worked out once per gear.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Mass {
    /// The mass (kg).
    pub m: f64,
    /// 1 / m (1/kg).
    pub inv: f64,
}

impl Mass {
    /// The mass `m` with its reciprocal.
    pub fn new(m: f64) -> Self {
        Self { m, inv: 1.0 / m }
    }
}

/// Books the vehicle side of a step given the axle torque and the new speed; handles the stop
/// (the brakes hold the vehicle at zero and take the remainder).
#[inline(always)]
fn book_vehicle<const FULL: bool>(
    c: &Ctx,
    m_eff: f64,
    t_axle: f64,
    v_next: f64,
    out: &mut StepOut,
) {
    out.v_next = v_next;
    if !FULL {
        return;
    }
    let v_mid = 0.5 * (c.v + v_next);
    let e = &mut out.energy;
    e.vehicle_ke_j = 0.5 * m_eff * (v_next * v_next - c.v * c.v);
    e.drag_j = c.f_drag * v_mid * c.dt;
    e.rolling_j = c.f_roll * v_mid * c.dt;
    e.grade_j = c.f_grade * v_mid * c.dt;
    // Brake work is what the axle delivered beyond kinetic energy and road load: equal to
    // f_brake·v_mid·dt in a free step, and the holding remainder in a step that ends at rest.
    e.brake_j =
        t_axle * c.inv_r * v_mid * c.dt - e.vehicle_ke_j - e.drag_j - e.rolling_j - e.grade_j;
}

/// Losses downstream of the gearbox input for input torque `t_in` at input speed `w_in`; returns
/// (gearbox loss torque, final-drive loss torque, axle torque).
#[inline(always)]
fn driveline(gb: &Gearbox, fd: &FinalDrive, c: &Ctx, w_in: f64, t_in: f64) -> (f64, f64, f64) {
    let l_gb = gb.loss_torque(c.gear, c.k_g, w_in, t_in);
    let t_fd_in = (t_in - l_gb) * c.k_g;
    let l_fd = fd.loss_torque(c.w_fd, t_fd_in);
    (l_gb, l_fd, (t_fd_in - l_fd) * fd.ratio)
}

#[inline(always)]
fn next_speed(c: &Ctx, m_eff: Mass, t_axle: f64) -> f64 {
    let f_axle = t_axle * c.inv_r;
    let f_brake = c.brake_for(f_axle);
    let v_next = c.v + c.dt * (f_axle - f_brake - c.f_res()) * m_eff.inv;
    if v_next > 0.0 {
        v_next
    } else {
        0.0
    }
}

/// Rigid coupling: engine speed follows the wheels through the ratio, low-pass filtered with weight
/// `alpha` during a shift (Eq 10; `alpha` = 1 outside shifts). `j_es` is the inertia turning at engine
/// speed (engine, converter, gearbox input); `inv_m_locked` is 1 / (m_w + j_es·kr²), the reciprocal
/// of the equivalent mass of the rigid driveline (Eq 17, 60), used outside shifts. Returns the
/// engine speed at the end of the step.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn rigid<const FULL: bool>(
    gb: &Gearbox,
    fd: &FinalDrive,
    c: &Ctx,
    w_e: f64,
    t_e: f64,
    j_es: f64,
    alpha: f64,
    inv_m_locked: f64,
    out: &mut StepOut,
) -> f64 {
    let k_tot = c.k_tot;
    let t_in_q = t_e - c.t_acc;
    let w_kin = c.kr * c.v;
    let (l_gb, l_fd, t0) = driveline(gb, fd, c, w_kin, t_in_q);
    // Axle torque is t0 − k_tot·J·(w_next − w_e)/dt with w_next = α·kr·v_next + (1−α)·w_e, so
    // m_w·(v_next − v)/dt = t0/r − k_tot·J·(w_next − w_e)/(r·dt) − brake − road load is linear in
    // v_next: (m_w + J·α·kr²)·v_next = m_w·v + J·α·kr·w_e + dt·(t0/r − brake − road load).
    let f0 = t0 * c.inv_r;
    // With the demand's own equivalent mass, the brake force that meets the demand is t0/r − f_dem.
    let f_brake = c.brake_for(f0);
    let ja = j_es * alpha * c.kr;
    let b = c.m_w * c.v + ja * w_e + c.dt * (f0 - f_brake - c.f_res());
    let v_next = if alpha == 1.0 {
        b * inv_m_locked
    } else {
        b / (c.m_w + ja * c.kr)
    };
    let v_next = v_next.max(0.0);
    let w_next = alpha * c.kr * v_next + (1.0 - alpha) * w_e;
    let t_j = j_es * (w_next - w_e) * c.inv_dt;
    let t_axle = t0 - t_j * k_tot;
    let w_mid = 0.5 * (w_e + w_next);
    out.engine_work_j = t_e * w_mid * c.dt;
    if FULL {
        let v_mid = 0.5 * (c.v + v_next);
        let w_kin_mid = c.kr * v_mid;
        let e = &mut out.energy;
        e.accessory_j = c.t_acc * w_mid * c.dt;
        e.engine_inertia_j = t_j * w_mid * c.dt;
        e.gearbox_loss_j = l_gb * w_kin_mid * c.dt;
        e.final_drive_loss_j = l_fd * (fd.ratio * v_mid * c.inv_r) * c.dt;
        // During a filtered shift the engine turns at another speed than the new gear implies: the
        // difference is slip of the shifting clutches.
        e.clutch_loss_j = (t_in_q - t_j - l_gb) * (w_mid - w_kin_mid) * c.dt;
    }
    book_vehicle::<FULL>(c, c.m_w, t_axle, v_next, out);
    w_next
}

/// Unlocked torque converter: engine (with impeller) and vehicle (with turbine) as two bodies.
/// `t_e` is the engine torque; `m_slip` is m_w + J_ts·kr² with `J_ts` the turbine-side inertia.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn converter<const FULL: bool>(
    tc: &TorqueConverter,
    gb: &Gearbox,
    fd: &FinalDrive,
    c: &Ctx,
    w_e: f64,
    w_next: f64,
    t_e: f64,
    m_slip: Mass,
    out: &mut StepOut,
) {
    let w_t = c.kr * c.v;
    let (t_imp, t_tur) = tc.coupling_torques(w_next, w_t);
    let (l_gb, l_fd, t_axle) = driveline(gb, fd, c, w_t, t_tur);
    let v_next = next_speed(c, m_slip, t_axle);
    let w_mid = 0.5 * (w_e + w_next);
    out.engine_work_j = t_e * w_mid * c.dt;
    if FULL {
        let v_mid = 0.5 * (c.v + v_next);
        let w_t_mid = c.kr * v_mid;
        let e = &mut out.energy;
        e.accessory_j = c.t_acc * w_mid * c.dt;
        e.engine_inertia_j = (t_e - c.t_acc - t_imp) * w_mid * c.dt;
        e.converter_loss_j = (t_imp * w_mid - t_tur * w_t_mid) * c.dt;
        e.gearbox_loss_j = l_gb * w_t_mid * c.dt;
        e.final_drive_loss_j = l_fd * (fd.ratio * v_mid * c.inv_r) * c.dt;
    }
    // The turbine-side inertia is part of m_eff, so its kinetic energy is in vehicle_ke_j.
    book_vehicle::<FULL>(c, m_slip.m, t_axle, v_next, out);
}

/// Slipping launch clutch (DCT, manual): the engine runs at `w_next` set by the controller and the
/// clutch passes torque `t_clutch` to the gearbox input. `m_slip` is m_w + J_cs·kr² with `J_cs` the
/// clutch-output-side inertia.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn clutch_slip<const FULL: bool>(
    gb: &Gearbox,
    fd: &FinalDrive,
    c: &Ctx,
    w_e: f64,
    w_next: f64,
    t_e: f64,
    t_clutch: f64,
    m_slip: Mass,
    out: &mut StepOut,
) {
    let w_in = c.kr * c.v;
    let (l_gb, l_fd, t_axle) = driveline(gb, fd, c, w_in, t_clutch);
    let v_next = next_speed(c, m_slip, t_axle);
    let w_mid = 0.5 * (w_e + w_next);
    out.engine_work_j = t_e * w_mid * c.dt;
    if FULL {
        let v_mid = 0.5 * (c.v + v_next);
        let w_in_mid = c.kr * v_mid;
        let e = &mut out.energy;
        e.accessory_j = c.t_acc * w_mid * c.dt;
        e.engine_inertia_j = (t_e - c.t_acc - t_clutch) * w_mid * c.dt;
        e.clutch_loss_j = t_clutch * (w_mid - w_in_mid) * c.dt;
        e.gearbox_loss_j = l_gb * w_in_mid * c.dt;
        e.final_drive_loss_j = l_fd * (fd.ratio * v_mid * c.inv_r) * c.dt;
    }
    book_vehicle::<FULL>(c, m_slip.m, t_axle, v_next, out);
}
