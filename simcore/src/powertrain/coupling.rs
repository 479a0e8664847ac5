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
    /// Accessory torque on the engine (N·m).
    pub t_acc: f64,
}

impl Ctx {
    #[inline]
    fn f_res(&self) -> f64 {
        self.f_drag + self.f_roll + self.f_grade
    }

    /// The drive force `f_drive` (N) less the brake force that brings it down to the demand: the
    /// demand itself when the brakes can meet it (nearly always), which takes the drive force off
    /// the step's chain of dependent operations while braking.
    #[inline(always)]
    fn after_brakes(&self, f_drive: f64) -> f64 {
        if !self.braking {
            return f_drive;
        }
        let want = f_drive - self.f_dem;
        if want >= 0.0 && want <= self.f_brake_max {
            self.f_dem
        } else {
            f_drive - num::clamp(want, 0.0, self.f_brake_max)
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

/// Books the vehicle side of a step given the axle force (N, the axle torque over the wheel radius)
/// and the new speed; handles the stop (the brakes hold the vehicle at zero and take the remainder).
#[inline(always)]
fn book_vehicle<const FULL: bool>(
    c: &Ctx,
    m_eff: f64,
    f_axle: f64,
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
    e.brake_j = f_axle * v_mid * c.dt - e.vehicle_ke_j - e.drag_j - e.rolling_j - e.grade_j;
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

/// The axle force (N) for gearbox-input torque `t_in` at input speed `w_in`: [`driveline`]'s axle
/// torque over the wheel radius. When the gear's loss is a line in the torque (the automatic rule)
/// and `|t_in|` is within the line's range, it is worked out in a form through which `t_in` passes
/// few dependent operations, the step's chain: with u = T_in − (a + b·|T_in|) the gearbox output
/// over k_g, the final drive takes c0 + c1·k_g·|u| of k_g·u, and the force is
/// (k_g·u − c0 − c1·k_g·|u|)·k_fd/r. Otherwise (a CVT, a loss table, a torque beyond the range,
/// NaN) it is [`driveline`]'s.
#[inline(always)]
fn axle_force(gb: &Gearbox, fd: &FinalDrive, c: &Ctx, w_in: f64, t_in: f64) -> f64 {
    if let Some((a, b, t_max)) = gb.loss_line(c.gear, w_in) {
        if t_in.abs() <= t_max {
            let (c0, c1) = fd.loss_line(c.w_fd);
            let u = (t_in - a) - b * t_in.abs();
            let fd_r = fd.ratio * c.inv_r;
            return (c.kr * u - c0 * fd_r) - (c1 * c.kr) * u.abs();
        }
    }
    driveline(gb, fd, c, w_in, t_in).2 * c.inv_r
}

/// The speed at the end of the step for axle force `f_axle` on equivalent mass `m_eff`.
#[inline(always)]
fn next_speed(c: &Ctx, m_eff: Mass, f_axle: f64) -> f64 {
    let v_next = (c.v - c.dt * c.f_res() * m_eff.inv) + c.after_brakes(f_axle) * (c.dt * m_eff.inv);
    num::at_least_rare(v_next, 0.0)
}

/// Rigid coupling (engine torque `t_e`, of which `t_in_q` reaches the gearbox input past the
/// accessories): engine speed follows the wheels through the ratio, low-pass filtered with weight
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
    (t_e, t_in_q): (f64, f64),
    j_es: f64,
    alpha: f64,
    inv_m_locked: f64,
    out: &mut StepOut,
) -> f64 {
    let w_kin = c.kr * c.v;
    // Axle force is f0 − kr·J·(w_next − w_e)/dt with w_next = α·kr·v_next + (1−α)·w_e, so
    // m_w·(v_next − v)/dt = f0 − kr·J·(w_next − w_e)/dt − brake − road load is linear in v_next:
    // (m_w + J·α·kr²)·v_next = m_w·v + J·α·kr·w_e + dt·(f0 − brake − road load).
    let f0 = axle_force(gb, fd, c, w_kin, t_in_q);
    // With the demand's own equivalent mass, the brake force that meets the demand is f0 − f_dem.
    let f_drive = c.after_brakes(f0);
    let ja = j_es * alpha * c.kr;
    let inv_m = if alpha == 1.0 {
        inv_m_locked
    } else {
        1.0 / (c.m_w + ja * c.kr)
    };
    // The terms known before the engine torque first, so that f0 meets one product and one sum.
    let v_next = (c.m_w * c.v + ja * w_e - c.dt * c.f_res()) * inv_m + f_drive * (c.dt * inv_m);
    let v_next = num::at_least_rare(v_next, 0.0);
    let w_next = alpha * c.kr * v_next + (1.0 - alpha) * w_e;
    let t_j = j_es * (w_next - w_e) * c.inv_dt;
    let f_axle = f0 - t_j * c.kr;
    let w_mid = 0.5 * (w_e + w_next);
    out.engine_work_j = t_e * w_mid * c.dt;
    if FULL {
        let (l_gb, l_fd, _) = driveline(gb, fd, c, w_kin, t_in_q);
        let v_mid = 0.5 * (c.v + v_next);
        let w_kin_mid = c.kr * v_mid;
        let e = &mut out.energy;
        e.accessory_j = c.t_acc * w_mid * c.dt;
        e.engine_inertia_j = t_j * w_mid * c.dt;
        e.gearbox_loss_j = l_gb * w_kin_mid * c.dt;
        e.final_drive_loss_j = l_fd * (fd.ratio * v_mid * c.inv_r) * c.dt;
        // During a filtered shift the engine turns at another speed than the new gear implies: the
        // difference is slip of the shifting clutches, which pass the torque left after the
        // inertia, t_in_q − t_j (the gearbox loss is taken after them, at the gearbox speed).
        e.clutch_loss_j = (t_in_q - t_j) * (w_mid - w_kin_mid) * c.dt;
    }
    book_vehicle::<FULL>(c, c.m_w, f_axle, v_next, out);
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
    let f_axle = axle_force(gb, fd, c, w_t, t_tur);
    let v_next = next_speed(c, m_slip, f_axle);
    let w_mid = 0.5 * (w_e + w_next);
    out.engine_work_j = t_e * w_mid * c.dt;
    if FULL {
        let (l_gb, l_fd, _) = driveline(gb, fd, c, w_t, t_tur);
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
    book_vehicle::<FULL>(c, m_slip.m, f_axle, v_next, out);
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
    let f_axle = axle_force(gb, fd, c, w_in, t_clutch);
    let v_next = next_speed(c, m_slip, f_axle);
    let w_mid = 0.5 * (w_e + w_next);
    out.engine_work_j = t_e * w_mid * c.dt;
    if FULL {
        let (l_gb, l_fd, _) = driveline(gb, fd, c, w_in, t_clutch);
        let v_mid = 0.5 * (c.v + v_next);
        let w_in_mid = c.kr * v_mid;
        let e = &mut out.energy;
        e.accessory_j = c.t_acc * w_mid * c.dt;
        e.engine_inertia_j = (t_e - c.t_acc - t_clutch) * w_mid * c.dt;
        e.clutch_loss_j = t_clutch * (w_mid - w_in_mid) * c.dt;
        e.gearbox_loss_j = l_gb * w_in_mid * c.dt;
        e.final_drive_loss_j = l_fd * (fd.ratio * v_mid * c.inv_r) * c.dt;
    }
    book_vehicle::<FULL>(c, m_slip.m, f_axle, v_next, out);
}

#[cfg(test)]
mod tests {
    use super::{axle_force, driveline, Ctx};
    use crate::components::final_drive::FinalDrive;
    use crate::components::gearbox::{six_speed_automatic, Gearbox, GearboxKind, R6};
    use crate::components::gearbox_loss::CvtKind;

    fn ctx(gear: usize, k_g: f64, kfd: f64, r: f64, v: f64) -> Ctx {
        Ctx {
            v,
            dt: 0.1,
            inv_r: 1.0 / r,
            inv_dt: 10.0,
            w_fd: v * kfd / r,
            kr: k_g * kfd / r,
            m_w: 1700.0,
            f_drag: 0.0,
            f_roll: 0.0,
            f_grade: 0.0,
            f_dem: 0.0,
            braking: false,
            f_brake_max: 1e4,
            gear,
            k_g,
            t_acc: 0.0,
        }
    }

    /// The axle force in its short form (a line in the torque) is the driveline's axle torque over
    /// the radius, to rounding, in every gear, driving and overrunning, at standstill and beyond the
    /// table's torque range (where the general form is taken).
    #[test]
    fn axle_force_is_the_driveline_over_the_radius() {
        let gb = six_speed_automatic();
        // Physical road load, and coastdown input (the final drive's spin loss is then in the
        // coastdown curve).
        let fd = FinalDrive::new(3.3).unwrap();
        let mut fd_coastdown = fd;
        fd_coastdown.spin_in_road_load = true;
        let r = 0.33;
        let mut checked = 0;
        for fd in [fd, fd_coastdown] {
            for (i, &k_g) in R6.iter().enumerate() {
                // The hot automatic's gears are lines up to their torque range.
                let (_, _, t_max) = gb.loss_line(i + 1, 100.0).expect("a line");
                for v in [0.0, 0.01, 0.3, 2.0, 8.0, 17.5, 31.0, 45.0] {
                    let c = ctx(i + 1, k_g, 3.3, r, v);
                    let w_in = c.kr * v;
                    for t_in in [
                        -120.0,
                        -30.0,
                        -2.0,
                        -0.1,
                        0.0,
                        0.1,
                        1.5,
                        20.0,
                        95.0,
                        260.0,
                        0.999 * t_max,
                        2.0 * t_max,
                    ] {
                        let want = driveline(&gb, &fd, &c, w_in, t_in).2 * c.inv_r;
                        let got = axle_force(&gb, &fd, &c, w_in, t_in);
                        let scale = want.abs().max(1.0);
                        assert!(
                            (got - want).abs() <= 1e-12 * scale,
                            "gear {} v {v} T {t_in}: {got} vs {want}",
                            i + 1
                        );
                        checked += 1;
                    }
                }
            }
        }
        assert_eq!(checked, 2 * 6 * 8 * 12);
    }

    /// A DCT's loss table and a CVT's loss model are no lines: their axle force is the driveline's.
    #[test]
    fn other_gearboxes_take_the_general_driveline() {
        let dct = Gearbox::new("6DCT", GearboxKind::Dct, R6.to_vec(), 300.0, 3.3).unwrap();
        let cvt = Gearbox::new(
            "CVT",
            GearboxKind::Cvt(CvtKind::Cvt),
            vec![2.6, 0.45],
            300.0,
            3.3,
        )
        .unwrap();
        for gb in [&dct, &cvt] {
            for w in [0.0, 50.0, 300.0] {
                assert!(gb.loss_line(1, w).is_none(), "{} at {w} rad/s", gb.name);
            }
        }
        let fd = FinalDrive::new(3.3).unwrap();
        let c = ctx(2, R6[1], 3.3, 0.33, 12.0);
        let w_in = c.kr * c.v;
        let want = driveline(&dct, &fd, &c, w_in, 80.0).2 * c.inv_r;
        assert_eq!(axle_force(&dct, &fd, &c, w_in, 80.0), want);
    }
}
