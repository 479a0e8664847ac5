//! Performance tests (report "Vehicle Powertrain Sizing Algorithms"): one full-pedal acceleration
//! from standstill gives 0-60 mph timed from initial vehicle movement (the clock starts after 1 ft),
//! 0-30 mph, and the 50-80 mph passing time within the same run; a rolling start at any speed is also
//! available; the highest speed sustained on a grade (gradeability, at a given mass) and top speed.
//!
//! Accelerations are simulated with the same plant and controller as the cycles, at full pedal
//! (performance shift speeds, no shift-speed filter). Steady speeds are found from the full-load
//! force balance in the best gear, with the gearbox and final-drive losses at that point.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::powertrain::{Demand, StepEnv};
use crate::units::{mph_to_mps, mps_to_mph, M_PER_FT};
use crate::vehicle::Vehicle;

/// Step of the acceleration simulations (s).
pub const PERFORMANCE_STEP_S: f64 = 0.05;
/// Longest acceleration simulated before the test is declared unreachable (s).
const MAX_TIME_S: f64 = 90.0;

/// All performance figures of a vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PerformanceResult {
    /// 0-60 mph from initial vehicle movement (s).
    pub zero_to_sixty_s: f64,
    /// 0-30 mph from initial vehicle movement (s).
    pub zero_to_thirty_s: f64,
    /// 50-80 mph (s).
    pub fifty_to_eighty_s: f64,
    /// Highest speed sustained on a 6 % grade at GVWR (mph).
    pub grade_6pct_speed_mph: f64,
    /// Top speed on the level at test mass (mph).
    pub top_speed_mph: f64,
}

/// The acceleration times of one full-pedal run from standstill (s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AccelerationTimes {
    /// 0-30 mph from initial vehicle movement.
    pub zero_to_thirty_s: f64,
    /// 0-60 mph from initial vehicle movement.
    pub zero_to_sixty_s: f64,
    /// 50-80 mph within the same run.
    pub fifty_to_eighty_s: f64,
}

/// One full-pedal run from standstill to 80 mph, timed as Autonomie's performance test does: the
/// clock starts after 1 ft of movement (IVM) for 0-30 and 0-60, and the 50-80 mph passing time is
/// read in the same run, so no kick-down from a cruising gear enters it.
pub fn acceleration_times(veh: &Vehicle) -> Result<AccelerationTimes> {
    let marks = [
        mph_to_mps(30.0),
        mph_to_mps(50.0),
        mph_to_mps(60.0),
        mph_to_mps(80.0),
    ];
    let (t_ivm, t) = full_pedal_run(veh, 0.0, &marks)?;
    let t0 = t_ivm.unwrap_or(0.0);
    Ok(AccelerationTimes {
        zero_to_thirty_s: t[0] - t0,
        zero_to_sixty_s: t[2] - t0,
        fifty_to_eighty_s: t[3] - t[1],
    })
}

/// Full pedal from speed `v0` (standstill, or a steady start in the gear the economical map holds,
/// which then kicks down): the time the vehicle has moved 1 ft (IVM) and the time each speed of
/// `marks` (increasing, m/s) is first reached, both interpolated within the step.
fn full_pedal_run<const N: usize>(
    veh: &Vehicle,
    v0: f64,
    marks: &[f64; N],
) -> Result<(Option<f64>, [f64; N])> {
    let test = format!("{:.0}-{:.0} mph", mps_to_mph(v0), mps_to_mph(marks[N - 1]));
    let mut st = if v0 > 0.0 {
        veh.powertrain.state_at_speed(&veh.body, v0)
    } else {
        veh.powertrain.initial_state()
    };
    let dt = PERFORMANCE_STEP_S;
    let (mut t, mut x, mut v) = (0.0_f64, 0.0_f64, v0);
    let mut t_ivm = None;
    let mut times = [f64::NAN; N];
    let mut next = 0;
    let pt = veh.powertrain.prepare(&veh.body);
    while t < MAX_TIME_S {
        let out = pt.step::<false>(&mut st, Demand::FullThrottle, &StepEnv::new(v, 0.0, dt));
        if !out.v_next.is_finite() {
            return Err(Error::Performance {
                test,
                reason: format!("non-finite speed at t = {t:.2} s"),
            });
        }
        let x_next = x + 0.5 * (v + out.v_next) * dt;
        if t_ivm.is_none() && x_next >= M_PER_FT {
            t_ivm = Some(t + (M_PER_FT - x) / (x_next - x).max(1e-12) * dt);
        }
        while next < N && out.v_next >= marks[next] {
            times[next] = t + (marks[next] - v) / (out.v_next - v).max(1e-12) * dt;
            next += 1;
        }
        if next == N {
            return Ok((t_ivm, times));
        }
        t += dt;
        x = x_next;
        v = out.v_next;
    }
    Err(Error::Performance {
        test,
        reason: format!(
            "the vehicle reaches only {:.1} mph after {MAX_TIME_S} s at full pedal",
            mps_to_mph(v)
        ),
    })
}

/// Time (s) to accelerate at full pedal from `v0` to `v1` (m/s), from a steady start in the gear the
/// economical map holds (a rolling start kicks down first). From standstill with `ivm`, the
/// clock starts once the vehicle has moved 1 ft.
pub fn acceleration_time(veh: &Vehicle, v0: f64, v1: f64, ivm: bool) -> Result<f64> {
    let (t_ivm, [t1]) = full_pedal_run(veh, v0, &[v1])?;
    let start = if ivm && v0 == 0.0 {
        t_ivm.unwrap_or(0.0)
    } else {
        0.0
    };
    Ok(t1 - start)
}

/// Largest full-load wheel force (N) at speed `v` over all gears (or CVT ratios), with losses.
pub fn max_wheel_force(veh: &Vehicle, v: f64) -> f64 {
    if let crate::powertrain::Powertrain::Bev(b) = &veh.powertrain {
        // The machine's peak torque at its speed, within the pack's rated power, through the
        // reduction and its loss.
        let r = veh.body.wheel.radius_m;
        let k = b.reduction.ratio;
        let w = k * v / r;
        if w > b.machine.max_speed_radps {
            return 0.0;
        }
        let p_batt = b.rating.battery_power_kw * 1000.0 - veh.body.accessories.power_w;
        let t_max = b.machine.peak_motor_torque_nm(w);
        let t =
            crate::powertrain::electric_drive::power_limited_torque(&b.machine, w, t_max, p_batt);
        let t = t.max(0.0);
        return ((t - b.reduction.loss_torque(w, t)) * k / r).max(0.0);
    }
    let Some(c) = veh.powertrain.driveline() else {
        return 0.0;
    };
    let r = veh.body.wheel.radius_m;
    let kfd = c.final_drive.ratio;
    let eng = &c.engine;
    let force = |gear: usize, k: f64| {
        let w = k * kfd * v / r;
        if w > eng.max_speed_radps || w < eng.idle_speed_radps {
            return 0.0;
        }
        let t_in = eng.wot_torque(w) - veh.body.accessories.engine_torque(w);
        let l_gb = c.gearbox.loss_torque(gear, k, w, t_in);
        let t_fd = (t_in - l_gb) * k;
        let l_fd = c.final_drive.loss_torque(kfd * v / r, t_fd);
        ((t_fd - l_fd) * kfd / r).max(0.0)
    };
    if c.gearbox.kind.is_cvt() {
        let (lo, hi) = c.gearbox.ratio_range();
        (0..=60)
            .map(|i| force(1, lo + (hi - lo) * i as f64 / 60.0))
            .fold(0.0, f64::max)
    } else {
        (1..=c.gearbox.n_gears())
            .map(|g| force(g, c.gearbox.ratio(g)))
            .fold(0.0, f64::max)
    }
}

/// The speeds the steady-speed search tries (m/s): from 0.5 in steps of 0.05 (each the previous
/// plus 0.05) while below 70, i.e. up to 250 km/h.
fn searched_speeds() -> &'static [f64] {
    static SPEEDS: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    SPEEDS.get_or_init(|| {
        let mut out = Vec::with_capacity(1400);
        let mut v = 0.5;
        while v < 70.0 {
            out.push(v);
            v += 0.05;
        }
        out
    })
}

/// Whether the full-load force holds speed `v` on `grade` at mass `mass_kg`.
fn holds(veh: &Vehicle, grade: f64, mass_kg: f64, v: f64) -> bool {
    max_wheel_force(veh, v) >= steady_force_needed(veh, grade, mass_kg, v)
}

/// Highest steady speed (m/s) on `grade` (fraction) at mass `mass_kg`, or 0 if the vehicle cannot
/// climb it at all: the highest of the searched speeds (0.5 to 250 km/h in 0.05 m/s steps) that
/// the full-load force holds, found from the top.
pub fn max_steady_speed(veh: &Vehicle, grade: f64, mass_kg: f64) -> f64 {
    searched_speeds()
        .iter()
        .rev()
        .copied()
        .find(|&v| holds(veh, grade, mass_kg, v))
        .unwrap_or(0.0)
}

/// Whether [`max_steady_speed`] is at least `v_min` (`strict`: above it), without searching for
/// it: some searched speed at least (above) `v_min` is held.
pub fn steady_speed_reaches(
    veh: &Vehicle,
    grade: f64,
    mass_kg: f64,
    v_min: f64,
    strict: bool,
) -> bool {
    let enough = |v: f64| if strict { v > v_min } else { v >= v_min };
    // The search's answer is never below 0.
    enough(0.0)
        || searched_speeds()
            .iter()
            .copied()
            .skip_while(|&v| !enough(v))
            .any(|v| holds(veh, grade, mass_kg, v))
}

/// Wheel force (N) that holds speed `v` (m/s) on `grade` (fraction) at mass `mass_kg`: drag (or
/// the whole coastdown curve), rolling resistance and the grade force.
pub fn steady_force_needed(veh: &Vehicle, grade: f64, mass_kg: f64, v: f64) -> f64 {
    let mut ch = veh.body.chassis;
    ch.mass_kg = mass_kg;
    let (f_grade, cos_g) = ch.grade_force(grade);
    let f_roll = if ch.road_load.is_coastdown() {
        0.0
    } else {
        veh.body.wheel.rolling_force(v, mass_kg, cos_g)
    };
    ch.drag_force(v) + f_roll + f_grade
}

/// Runs every performance test; gradeability at the vehicle's GVWR.
pub fn run_performance(veh: &Vehicle) -> Result<PerformanceResult> {
    let times = acceleration_times(veh)?;
    Ok(PerformanceResult {
        zero_to_sixty_s: times.zero_to_sixty_s,
        zero_to_thirty_s: times.zero_to_thirty_s,
        fifty_to_eighty_s: times.fifty_to_eighty_s,
        grade_6pct_speed_mph: mps_to_mph(max_steady_speed(veh, 0.06, veh.masses.gvwr_kg)),
        top_speed_mph: mps_to_mph(max_steady_speed(veh, 0.0, veh.body.chassis.mass_kg)),
    })
}

#[cfg(test)]
mod tests {
    use super::{max_steady_speed, max_wheel_force, steady_force_needed, steady_speed_reaches};
    use crate::vehicle::{build, VehicleSpec};

    /// The search as a plain upward scan: the last speed held.
    fn scanned(veh: &crate::vehicle::Vehicle, grade: f64, mass: f64) -> f64 {
        let (mut best, mut v) = (0.0, 0.5);
        while v < 70.0 {
            if max_wheel_force(veh, v) >= steady_force_needed(veh, grade, mass, v) {
                best = v;
            }
            v += 0.05;
        }
        best
    }

    #[test]
    fn steady_speeds_are_those_of_the_full_scan() {
        let spec =
            VehicleSpec::from_catalog_key("pickup/base/conv/eng01/6AU/MR0/AERO0/ROLL0").unwrap();
        let veh = build(&spec, std::path::Path::new(".")).unwrap();
        let m = veh.body.chassis.mass_kg;
        // Level, the 6 % grade at two masses, and a grade no engine climbs.
        for (grade, mass) in [(0.0, m), (0.06, m), (0.06, 2.0 * m), (0.9, m)] {
            let best = scanned(&veh, grade, mass);
            assert_eq!(
                max_steady_speed(&veh, grade, mass).to_bits(),
                best.to_bits()
            );
            for v_min in [
                -1.0,
                0.0,
                0.3,
                best - 0.05,
                best,
                best + 0.01,
                best + 0.05,
                80.0,
            ] {
                assert_eq!(
                    steady_speed_reaches(&veh, grade, mass, v_min, false),
                    best >= v_min,
                    "grade {grade}, {mass} kg, {v_min} m/s"
                );
                assert_eq!(
                    steady_speed_reaches(&veh, grade, mass, v_min, true),
                    best > v_min,
                    "grade {grade}, {mass} kg, above {v_min} m/s"
                );
            }
        }
        assert_eq!(scanned(&veh, 0.9, m), 0.0, "the steep grade is not climbed");
    }
}
