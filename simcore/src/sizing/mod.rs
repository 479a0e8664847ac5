//! Sizing (report "Vehicle Powertrain Sizing Algorithms", Figure 229): find the smallest engine that
//! meets the vehicle technical specifications — 0-60 mph and 50-80 mph within 0.1 s of the Table 73
//! targets, and 6 % grade at 65 mph at GVWR — iterating engine power and the mass it implies (engine
//! mass regression, GVWR = 1.224 × curb + 279.59).
//!
//! Both accelerations are read from one full-pedal run from standstill
//! ([`acceleration_times`]). First the power needed for gradeability is found (a bisection on the steady full-load force
//! balance at GVWR), then the acceleration loop runs: each iteration rebuilds the vehicle at the
//! current power, simulates both accelerations, and moves the power by a secant step on
//! `log(time / target)` against `log(power)` (the first step assumes time ∝ 1 / power). It stops when
//! the binding acceleration is within 0.1 s of its target with the other one met, or when the grade
//! power governs; at most 10 iterations.

use std::path::Path;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::procedures::performance::{acceleration_times, max_steady_speed};
use crate::units::mps_to_mph;
use crate::vehicle::{build, Targets, Vehicle, VehicleSpec};

/// Iteration limit (the report: sizing converges in 5 to 10 iterations).
pub const MAX_ITERATIONS: usize = 10;
/// Time tolerance on the binding acceleration target (s).
pub const TIME_TOLERANCE_S: f64 = 0.1;
/// Largest engine the loop will try (kW).
const MAX_POWER_KW: f64 = 800.0;
/// Smallest engine the loop will try (kW).
const MIN_POWER_KW: f64 = 20.0;

/// Which specification sets the engine size.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Constraint {
    /// 0-60 mph.
    ZeroToSixty,
    /// 50-80 mph.
    FiftyToEighty,
    /// 6 % grade at 65 mph at GVWR.
    Gradeability,
}

/// One pass of the loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Iteration {
    /// Engine power tried (kW).
    pub engine_power_kw: f64,
    /// Test mass (kg).
    pub test_mass_kg: f64,
    /// 0-60 mph (s).
    pub zero_to_sixty_s: f64,
    /// 50-80 mph (s).
    pub fifty_to_eighty_s: f64,
}

/// Result of sizing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SizingResult {
    /// Sized engine peak power (kW).
    pub engine_power_kw: f64,
    /// Engine mass (kg).
    pub engine_mass_kg: f64,
    /// Curb mass (kg).
    pub curb_mass_kg: f64,
    /// Test mass (kg).
    pub test_mass_kg: f64,
    /// GVWR (kg).
    pub gvwr_kg: f64,
    /// 0-60 mph (s).
    pub zero_to_sixty_s: f64,
    /// 50-80 mph (s).
    pub fifty_to_eighty_s: f64,
    /// Sustained speed on 6 % at GVWR (mph).
    pub grade_speed_mph: f64,
    /// Targets used.
    pub targets: Targets,
    /// The binding specification.
    pub binding: Constraint,
    /// Power the grade alone needs (kW).
    pub grade_power_kw: f64,
    /// The iteration log.
    pub iterations: Vec<Iteration>,
}

fn at_power(spec: &VehicleSpec, base: &Path, p_kw: f64) -> Result<Vehicle> {
    let mut s = spec.clone();
    s.engine.power_kw = Some(p_kw);
    s.engine.mass_kg = None;
    build(&s, base)
}

fn grade_ok(veh: &Vehicle, t: &Targets) -> bool {
    max_steady_speed(veh, t.grade, veh.masses.gvwr_kg) >= t.grade_speed_mps
}

/// Sizes the engine of a vehicle description to its targets.
pub fn size(spec: &VehicleSpec, base: &Path) -> Result<SizingResult> {
    let first = build(spec, base)?;
    let targets = first.targets.ok_or_else(|| Error::Sizing {
        reason: "no targets: give a `class` or `[targets]` zero_to_sixty_s and fifty_to_eighty_s"
            .into(),
    })?;
    let p0 = first.powertrain_peak_power_kw();

    // Gradeability: smallest power that holds the grade speed at GVWR.
    let (mut lo, mut hi) = (MIN_POWER_KW, MAX_POWER_KW);
    if !grade_ok(&at_power(spec, base, hi)?, &targets) {
        return Err(Error::Sizing {
            reason: format!(
                "even a {MAX_POWER_KW:.0} kW engine cannot hold {:.0} mph on a {:.0} % grade at GVWR",
                mps_to_mph(targets.grade_speed_mps),
                targets.grade * 100.0
            ),
        });
    }
    while hi - lo > 0.25 {
        let mid = 0.5 * (lo + hi);
        if grade_ok(&at_power(spec, base, mid)?, &targets) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let p_grade = hi;

    // Acceleration loop.
    let mut log: Vec<Iteration> = Vec::new();
    let mut p = p0.max(p_grade);
    let mut prev: Option<(f64, f64)> = None; // (ln p, ln ratio)
    for _ in 0..MAX_ITERATIONS {
        let veh = at_power(spec, base, p)?;
        let times = acceleration_times(&veh)?;
        let (t060, t5080) = (times.zero_to_sixty_s, times.fifty_to_eighty_s);
        log.push(Iteration {
            engine_power_kw: p,
            test_mass_kg: veh.body.chassis.mass_kg,
            zero_to_sixty_s: t060,
            fifty_to_eighty_s: t5080,
        });
        let e1 = t060 - targets.zero_to_sixty_s;
        let e2 = t5080 - targets.fifty_to_eighty_s;
        let worst = e1.max(e2);
        let accel_binding = if e1 >= e2 {
            Constraint::ZeroToSixty
        } else {
            Constraint::FiftyToEighty
        };
        let grade_governs = p <= p_grade + 1e-9 && worst <= 0.0;
        if worst.abs() <= TIME_TOLERANCE_S || grade_governs {
            let binding = if grade_governs && worst < -TIME_TOLERANCE_S {
                Constraint::Gradeability
            } else {
                accel_binding
            };
            return Ok(SizingResult {
                engine_power_kw: p,
                engine_mass_kg: veh.masses.engine_kg,
                curb_mass_kg: veh.masses.curb_kg,
                test_mass_kg: veh.body.chassis.mass_kg,
                gvwr_kg: veh.masses.gvwr_kg,
                zero_to_sixty_s: t060,
                fifty_to_eighty_s: t5080,
                grade_speed_mph: mps_to_mph(max_steady_speed(
                    &veh,
                    targets.grade,
                    veh.masses.gvwr_kg,
                )),
                targets,
                binding,
                grade_power_kw: p_grade,
                iterations: log,
            });
        }
        let ratio = (t060 / targets.zero_to_sixty_s).max(t5080 / targets.fifty_to_eighty_s);
        let (lp, lr) = (p.ln(), ratio.ln());
        let slope = match prev {
            Some((lp0, lr0)) if (lp - lp0).abs() > 1e-6 && (lr - lr0).abs() > 1e-9 => {
                ((lr - lr0) / (lp - lp0)).clamp(-3.0, -0.3)
            }
            _ => -1.0,
        };
        prev = Some((lp, lr));
        let next = (lp - lr / slope).exp().clamp(p_grade, MAX_POWER_KW);
        if next >= MAX_POWER_KW && p >= MAX_POWER_KW {
            return Err(Error::Sizing {
                reason: format!("the targets cannot be met: at {MAX_POWER_KW:.0} kW 0-60 mph takes {t060:.2} s and 50-80 mph {t5080:.2} s"),
            });
        }
        p = next;
    }
    let last = log.last().copied();
    Err(Error::Sizing {
        reason: format!(
            "no convergence in {MAX_ITERATIONS} iterations (last: {:.1} kW, 0-60 {:.2} s for {:.1}, 50-80 {:.2} s for {:.1})",
            last.map_or(0.0, |l| l.engine_power_kw),
            last.map_or(0.0, |l| l.zero_to_sixty_s),
            targets.zero_to_sixty_s,
            last.map_or(0.0, |l| l.fifty_to_eighty_s),
            targets.fifty_to_eighty_s
        ),
    })
}

impl Vehicle {
    /// Peak power of the vehicle's engine (kW).
    pub fn powertrain_peak_power_kw(&self) -> f64 {
        match &self.powertrain {
            crate::powertrain::Powertrain::Conventional(c) => c.engine.peak_power_w / 1000.0,
        }
    }
}
