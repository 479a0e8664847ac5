//! Sizing (report "Vehicle Powertrain Sizing Algorithms", Figure 229): find the smallest engine that
//! meets the vehicle technical specifications — 0-60 mph and 50-80 mph within 0.1 s of the Table 73
//! targets, 6 % grade at 65 mph at GVWR (with the 900 kg payload for pickups) and a top speed above
//! 100 mph (section "Vehicle Technical Specifications") — iterating engine power and the mass it
//! implies (engine mass regression, GVWR = 1.224 × curb + 279.59).
//!
//! Both accelerations are read from one full-pedal run from standstill
//! ([`acceleration_times`]). First the powers needed for gradeability and for top speed are found
//! (bisections on the steady full-load force balance; the larger is the floor), then the
//! acceleration loop runs: each iteration rebuilds the vehicle at the current power, simulates both
//! accelerations, and moves the power by a secant step on `log(time / target)` against `log(power)`
//! (the first step assumes time ∝ 1 / power). The powers tried keep a bracket — the largest power
//! found too slow and the smallest found fast enough — and a step that leaves it (as one can where
//! the time no longer falls with power, traction-limited) is replaced by the bracket's geometric
//! mean. It stops when the binding acceleration is within 0.1 s of its target with the other one
//! met, or when the floor governs; at most 10 iterations.
//!
//! [`size_engine`] gives the same engine, figures and binding constraint without the two floor
//! bisections where the floor cannot bind: one vehicle at an estimate of the floor (the powers
//! whose full-load force meets the grade's and the top speed's needs, plus the bisections' 4 %
//! margin) meeting both shows the floor to be at most that power plus the bisections' resolution
//! (both tests pass at every power above the one they first pass at), and as long as every power
//! the loop tries and every step it takes stays above that bound, the floor's value changes
//! nothing. When one comes near it, the bisections run and the loop starts again. When even the largest engine misses the
//! targets (the tyres' grip bounds the acceleration, see
//! [`Wheel::traction_coefficient`](crate::components::wheel::Wheel)), the loop aims, with
//! another 10 iterations, 0.1 s above the largest engine's times, and says so
//! ([`Constraint::Traction`]).
//!
//! Towing (3000 kg pickup base, 4500 kg pickup premium) is listed by the report among the
//! requirements without the test it is checked by (grade, speed or start), so it does not size the
//! engine here; [`ClassData::towing_kg`](crate::catalog::classes::ClassData) carries it.

use std::path::Path;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::procedures::performance::{
    acceleration_times, max_steady_speed, max_wheel_force, steady_force_needed,
    steady_speed_reaches,
};
use crate::units::mps_to_mph;
use crate::vehicle::{build, Targets, Vehicle, VehicleSpec};

pub mod bev;
pub mod parallel;

/// Iteration limit (the report: sizing converges in 5 to 10 iterations).
pub const MAX_ITERATIONS: usize = 10;
/// Time tolerance on the binding acceleration target (s).
pub const TIME_TOLERANCE_S: f64 = 0.1;
/// Largest engine the loop will try (kW).
pub const MAX_POWER_KW: f64 = 800.0;
/// Smallest engine the loop will try (kW).
const MIN_POWER_KW: f64 = 20.0;
/// Resolution of the gradeability and top-speed bisections (kW).
const FLOOR_RESOLUTION_KW: f64 = 0.25;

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
    /// Top speed above 100 mph.
    TopSpeed,
    /// No engine meets the acceleration targets: the tyres' grip (with the shifts' torque
    /// interruptions) bounds the times, and the engine is the smallest whose times are at most
    /// 0.2 s longer than the largest one's (800 kW; the loop aims 0.1 s above them, within its
    /// 0.1 s tolerance). The report allows vehicles to miss a target "owing to other
    /// constraints" (Vehicle Technical Specifications).
    Traction,
    /// A parallel hybrid's engine at the report's share (70 %) of the engine its conventional twin
    /// needs: the machine would meet the specifications with a smaller one
    /// ([`parallel::size_parallel`]).
    EngineShare,
    /// A BEV's machine at the power the US06 asks at the wheels ([`bev::size_bev`]).
    Us06,
}

impl Constraint {
    /// The name used in exports and messages (`zero_to_sixty`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::ZeroToSixty => "zero_to_sixty",
            Self::FiftyToEighty => "fifty_to_eighty",
            Self::Gradeability => "gradeability",
            Self::TopSpeed => "top_speed",
            Self::Traction => "traction",
            Self::EngineShare => "engine_share",
            Self::Us06 => "us06",
        }
    }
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
    /// 0-30 mph from initial vehicle movement (s).
    pub zero_to_thirty_s: f64,
    /// 0-60 mph (s).
    pub zero_to_sixty_s: f64,
    /// 50-80 mph (s).
    pub fifty_to_eighty_s: f64,
    /// Sustained speed on 6 % at the grade mass (mph).
    pub grade_speed_mph: f64,
    /// Mass the grade is climbed with (kg): GVWR, or curb + payload when larger.
    pub grade_mass_kg: f64,
    /// Top speed on the level at test mass (mph); the search ends at 70 m/s (156.6 mph), so a
    /// faster vehicle shows that.
    pub top_speed_mph: f64,
    /// Targets used.
    pub targets: Targets,
    /// The binding specification.
    pub binding: Constraint,
    /// Power the grade alone needs (kW); `None` from [`size_engine`] when it was not searched.
    pub grade_power_kw: Option<f64>,
    /// Power the top speed alone needs (kW); `None` from [`size_engine`] when it was not searched.
    pub top_speed_power_kw: Option<f64>,
    /// The iteration log.
    pub iterations: Vec<Iteration>,
}

fn at_power(spec: &VehicleSpec, base: &Path, p_kw: f64) -> Result<Vehicle> {
    let mut s = spec.clone();
    let e = s.engine_mut()?;
    e.power_kw = Some(p_kw);
    e.mass_kg = None;
    build(&s, base)
}

/// The mass the grade is climbed with: GVWR, or curb + payload when that is more (pickups).
fn grade_mass_kg(veh: &Vehicle, t: &Targets) -> f64 {
    veh.masses.gvwr_kg.max(veh.masses.curb_kg + t.payload_kg)
}

fn grade_ok(veh: &Vehicle, t: &Targets) -> bool {
    // The highest steady speed on the grade is at least the target.
    steady_speed_reaches(
        veh,
        t.grade,
        grade_mass_kg(veh, t),
        t.grade_speed_mps,
        false,
    )
}

fn top_speed_mps(veh: &Vehicle) -> f64 {
    max_steady_speed(veh, 0.0, veh.body.chassis.mass_kg)
}

fn top_ok(veh: &Vehicle, t: &Targets) -> bool {
    // The top speed is above the minimum.
    t.min_top_speed_mps
        .is_none_or(|v| steady_speed_reaches(veh, 0.0, veh.body.chassis.mass_kg, v, true))
}

/// Smallest power in `[lo, hi]` (kW) whose vehicle passes `ok`, by bisection to
/// [`FLOOR_RESOLUTION_KW`], given that `hi` passes. With an estimate `guess`, the bracket is first
/// narrowed to a few per cent around it (two builds instead of the bisection's first seven); the
/// bisection then gives the same answer to its resolution.
fn smallest_power(
    spec: &VehicleSpec,
    base: &Path,
    (mut lo, mut hi): (f64, f64),
    guess: Option<f64>,
    ok: impl Fn(&Vehicle) -> bool,
) -> Result<f64> {
    if let Some(g) = guess.filter(|g| g.is_finite() && *g > lo && *g < hi) {
        let above = (g * (1.0 + GUESS_MARGIN)).min(hi);
        if above < hi {
            if ok(&at_power(spec, base, above)?) {
                hi = above;
            } else {
                lo = above;
            }
        }
        let below = (g * (1.0 - GUESS_MARGIN)).max(lo);
        if below > lo && below < hi {
            if ok(&at_power(spec, base, below)?) {
                hi = below;
            } else {
                lo = below;
            }
        }
    }
    while hi - lo > FLOOR_RESOLUTION_KW {
        let mid = 0.5 * (lo + hi);
        if ok(&at_power(spec, base, mid)?) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(hi)
}

/// Half-width of the bracket around a floor estimate (fraction of the estimate).
const GUESS_MARGIN: f64 = 0.04;

/// Estimate of the power (kW) at which `veh`'s full-load wheel force at `v` equals `need` (N):
/// the full-load force grows in proportion to the engine's power (its torque scales with it).
fn power_for_force(veh: &Vehicle, v: f64, need: f64) -> Option<f64> {
    let f = max_wheel_force(veh, v);
    (f > 0.0).then(|| veh.powertrain_peak_power_kw() * need / f)
}

/// The powers the grade and the top speed need (kW), each found alone. The bisections start from
/// estimates read off `first` (the vehicle at its own power): the power whose full-load force
/// meets the force the grade, or the top speed, needs.
fn floor_powers(
    spec: &VehicleSpec,
    base: &Path,
    targets: &Targets,
    first: &Vehicle,
) -> Result<(f64, f64)> {
    let biggest = at_power(spec, base, MAX_POWER_KW)?;
    if !grade_ok(&biggest, targets) {
        return Err(Error::Sizing {
            reason: format!(
                "even a {MAX_POWER_KW:.0} kW engine cannot hold {:.0} mph on a {:.0} % grade at {:.0} kg",
                mps_to_mph(targets.grade_speed_mps),
                targets.grade * 100.0,
                grade_mass_kg(&biggest, targets)
            ),
        });
    }
    if !top_ok(&biggest, targets) {
        return Err(Error::Sizing {
            reason: format!(
                "even a {MAX_POWER_KW:.0} kW engine reaches only {:.1} mph on the level (more than {:.0} mph needed)",
                mps_to_mph(top_speed_mps(&biggest)),
                mps_to_mph(targets.min_top_speed_mps.unwrap_or(0.0))
            ),
        });
    }
    let v_grade = targets.grade_speed_mps;
    let grade_guess = power_for_force(
        first,
        v_grade,
        steady_force_needed(first, targets.grade, grade_mass_kg(first, targets), v_grade),
    );
    let p_grade = smallest_power(spec, base, (MIN_POWER_KW, MAX_POWER_KW), grade_guess, |v| {
        grade_ok(v, targets)
    })?;
    let top_guess = targets.min_top_speed_mps.and_then(|v_top| {
        power_for_force(
            first,
            v_top,
            steady_force_needed(first, 0.0, first.body.chassis.mass_kg, v_top),
        )
    });
    // The top speed rarely needs more than the grade: bisect only when the grade's engine fails it.
    let p_top = if top_ok(&at_power(spec, base, p_grade)?, targets) {
        smallest_power(spec, base, (MIN_POWER_KW, p_grade), top_guess, |v| {
            top_ok(v, targets)
        })?
    } else {
        smallest_power(spec, base, (p_grade, MAX_POWER_KW), top_guess, |v| {
            top_ok(v, targets)
        })?
    };
    Ok((p_grade, p_top))
}

/// What the acceleration loop knows of the floor, the larger of the powers the grade and the top
/// speed need.
#[derive(Debug, Clone, Copy)]
enum Floor {
    /// Found by the bisections: the grade's and the top speed's powers (kW).
    Searched(f64, f64),
    /// Not searched, known to be at most this power (kW).
    AtMost(f64),
}

impl Floor {
    /// `p <= floor + 1e-9` (the floor governs at `p`), or `None` when it cannot be told.
    fn governs_at(self, p: f64) -> Option<bool> {
        match self {
            Floor::Searched(g, t) => Some(p <= g.max(t) + 1e-9),
            Floor::AtMost(u) => (p > u + 1e-9).then_some(false),
        }
    }
}

/// The next power of the acceleration loop: the secant step `next`, kept strictly inside the
/// bracket (`lo` too slow, `hi` fast enough; the floor and `MAX_POWER_KW` where a side is unknown);
/// `None` when the answer depends on a floor that was not searched.
fn within_bracket(next: f64, lo: Option<f64>, hi: Option<f64>, floor: Floor) -> Option<f64> {
    let hi_b = hi.unwrap_or(MAX_POWER_KW);
    let lo_b = match (lo, floor) {
        (Some(l), _) => l,
        (None, Floor::Searched(g, t)) => g.max(t),
        (None, Floor::AtMost(u)) => {
            // Above the bound, the floor only enters the geometric mean below.
            return (next > u && (next < hi_b || hi.is_none())).then_some(if next < hi_b {
                next
            } else {
                MAX_POWER_KW
            });
        }
    };
    Some(if next > lo_b && next < hi_b {
        next
    } else if next <= lo_b && lo.is_none() {
        lo_b
    } else if next >= hi_b && hi.is_none() {
        MAX_POWER_KW
    } else {
        (lo_b * hi_b).sqrt()
    })
}

/// An upper bound of the floor (kW) from one vehicle: the floor estimates read off `first` plus
/// the bisections' margin, when the vehicle at that power meets both the grade and the top speed
/// (each bisection then ends within its resolution above the power its test first passes at, which
/// is at most this one). `None` when no estimate is at hand or that vehicle misses one of them.
fn floor_bound(
    spec: &VehicleSpec,
    base: &Path,
    targets: &Targets,
    first: &Vehicle,
) -> Result<Option<f64>> {
    let v_grade = targets.grade_speed_mps;
    let Some(grade_guess) = power_for_force(
        first,
        v_grade,
        steady_force_needed(first, targets.grade, grade_mass_kg(first, targets), v_grade),
    ) else {
        return Ok(None);
    };
    let top_guess = match targets.min_top_speed_mps {
        None => 0.0,
        Some(v_top) => match power_for_force(
            first,
            v_top,
            steady_force_needed(first, 0.0, first.body.chassis.mass_kg, v_top),
        ) {
            Some(g) => g,
            None => return Ok(None),
        },
    };
    let q = (grade_guess.max(top_guess) * (1.0 + GUESS_MARGIN)).max(MIN_POWER_KW);
    if q.is_nan() || q >= MAX_POWER_KW {
        return Ok(None);
    }
    let veh = at_power(spec, base, q)?;
    Ok((grade_ok(&veh, targets) && top_ok(&veh, targets)).then_some(q + 2.0 * FLOOR_RESOLUTION_KW))
}

/// Sizes the engine of a vehicle description to its targets, with the power the grade and the
/// top speed each need alone. A micro or mild hybrid is sized as its conventional twin
/// ([`VehicleSpec::sizing_twin`]).
pub fn size(spec: &VehicleSpec, base: &Path) -> Result<SizingResult> {
    let twin = spec.sizing_twin();
    let spec = twin.as_ref();
    let first = build(spec, base)?;
    let targets = targets_of(&first)?;
    size_with_searched_floor(spec, base, &targets, &first)
}

/// The acceleration loop above the floor powers searched for the grade and the top speed.
fn size_with_searched_floor(
    spec: &VehicleSpec,
    base: &Path,
    targets: &Targets,
    first: &Vehicle,
) -> Result<SizingResult> {
    let (p_grade, p_top) = floor_powers(spec, base, targets, first)?;
    acceleration_loop(spec, base, targets, first, Floor::Searched(p_grade, p_top))?
        .ok_or_else(unreachable_floor)
}

/// Sizes the engine as [`size`] does (the same engine, figures, binding constraint and iterations,
/// bit for bit), searching the powers the grade and the top speed need alone only when they might
/// bind (see the module documentation); otherwise `grade_power_kw` and `top_speed_power_kw` are
/// `None`. Jobs size references with it.
pub fn size_engine(spec: &VehicleSpec, base: &Path) -> Result<SizingResult> {
    let twin = spec.sizing_twin();
    let spec = twin.as_ref();
    let first = build(spec, base)?;
    let targets = targets_of(&first)?;
    // Any doubt, an error included, goes the way of `size`, which then gives its own answer.
    let unsearched = floor_bound(spec, base, &targets, &first)
        .ok()
        .flatten()
        .and_then(|u| {
            acceleration_loop(spec, base, &targets, &first, Floor::AtMost(u))
                .ok()
                .flatten()
        });
    match unsearched {
        Some(r) => Ok(r),
        None => size_with_searched_floor(spec, base, &targets, &first),
    }
}

/// Sizes a vehicle as its reference job does: the engine ([`size_engine`]), and for a parallel
/// hybrid or plug-in its machine and battery with it ([`parallel::size_parallel`]).
pub fn size_vehicle(
    spec: &VehicleSpec,
    base: &Path,
) -> Result<(SizingResult, Option<parallel::ElectricSizing>)> {
    if spec.parallel().is_some() {
        let (r, e) = parallel::size_parallel(spec, base)?;
        Ok((r, Some(e)))
    } else {
        Ok((size_engine(spec, base)?, None))
    }
}

/// A searched floor always answers the loop's questions; this error cannot occur.
fn unreachable_floor() -> Error {
    Error::Sizing {
        reason: "internal: the acceleration loop asked for the floor it was given".into(),
    }
}

fn targets_of(first: &Vehicle) -> Result<Targets> {
    first.targets.ok_or_else(|| Error::Sizing {
        reason: "no targets: give a `class` or `[targets]` zero_to_sixty_s and fifty_to_eighty_s"
            .into(),
    })
}

/// The acceleration loop from `first` (the vehicle at its own power); `None` when a step depends
/// on a floor that was not searched.
fn acceleration_loop(
    spec: &VehicleSpec,
    base: &Path,
    targets: &Targets,
    first: &Vehicle,
    floor: Floor,
) -> Result<Option<SizingResult>> {
    let targets = *targets;
    let p0 = first.powertrain_peak_power_kw();
    let (floor_value, floor_binding, grade_power_kw, top_speed_power_kw) = match floor {
        Floor::Searched(p_grade, p_top) => (
            p_grade.max(p_top),
            if p_top > p_grade {
                Constraint::TopSpeed
            } else {
                Constraint::Gradeability
            },
            Some(p_grade),
            Some(p_top),
        ),
        Floor::AtMost(u) => {
            if p0.is_nan() || p0 <= u {
                return Ok(None);
            }
            (u, Constraint::Gradeability, None, None)
        }
    };

    // Acceleration loop, towards `goal`: the targets, or, once even the largest engine misses
    // them, the times that engine reaches plus the tolerance (traction-limited).
    let mut goal = (targets.zero_to_sixty_s, targets.fifty_to_eighty_s);
    let mut traction_limited = false;
    let mut log: Vec<Iteration> = Vec::new();
    let mut p = p0.clamp(floor_value, MAX_POWER_KW);
    let mut prev: Option<(f64, f64)> = None; // (ln p, ln ratio)
    let (mut lo, mut hi): (Option<f64>, Option<f64>) = (None, None);
    let mut budget = MAX_ITERATIONS;
    while budget > 0 {
        budget -= 1;
        let veh = at_power(spec, base, p)?;
        let times = acceleration_times(&veh)?;
        let (t060, t5080) = (times.zero_to_sixty_s, times.fifty_to_eighty_s);
        log.push(Iteration {
            engine_power_kw: p,
            test_mass_kg: veh.body.chassis.mass_kg,
            zero_to_sixty_s: t060,
            fifty_to_eighty_s: t5080,
        });
        let e1 = t060 - goal.0;
        let e2 = t5080 - goal.1;
        let worst = e1.max(e2);
        let accel_binding = if traction_limited {
            Constraint::Traction
        } else if e1 >= e2 {
            Constraint::ZeroToSixty
        } else {
            Constraint::FiftyToEighty
        };
        let floor_governs = if worst <= 0.0 {
            match floor.governs_at(p) {
                Some(g) => g,
                None => return Ok(None),
            }
        } else {
            false
        };
        if worst.abs() <= TIME_TOLERANCE_S || floor_governs {
            let binding = if floor_governs && worst < -TIME_TOLERANCE_S {
                floor_binding
            } else {
                accel_binding
            };
            return Ok(Some(result_of(
                &veh,
                p,
                &times,
                targets,
                binding,
                (grade_power_kw, top_speed_power_kw),
                log,
            )));
        }
        if worst > 0.0 && p >= MAX_POWER_KW {
            // No engine meets the targets: the tyres' grip (with the shifts' torque interruptions)
            // bounds the acceleration. Size to the smallest engine within the tolerance of what
            // the largest reaches, with a fresh iteration budget; the largest brackets it.
            traction_limited = true;
            goal = (
                goal.0.max(t060 + TIME_TOLERANCE_S),
                goal.1.max(t5080 + TIME_TOLERANCE_S),
            );
            budget = MAX_ITERATIONS;
            prev = None;
            hi = Some(MAX_POWER_KW);
            match within_bracket(0.5 * MAX_POWER_KW, lo, hi, floor) {
                Some(next) => p = next,
                None => return Ok(None),
            }
            continue;
        }
        if worst > 0.0 {
            lo = Some(lo.map_or(p, |l: f64| l.max(p)));
        } else {
            hi = Some(hi.map_or(p, |h: f64| h.min(p)));
        }
        let ratio = (t060 / goal.0).max(t5080 / goal.1);
        let (lp, lr) = (p.ln(), ratio.ln());
        let slope = match prev {
            Some((lp0, lr0)) if (lp - lp0).abs() > 1e-6 && (lr - lr0).abs() > 1e-9 => {
                ((lr - lr0) / (lp - lp0)).clamp(-3.0, -0.3)
            }
            _ => -1.0,
        };
        prev = Some((lp, lr));
        match within_bracket((lp - lr / slope).exp(), lo, hi, floor) {
            Some(next) => p = next,
            None => return Ok(None),
        }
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

/// The result for the vehicle `veh` at engine power `p` with its acceleration `times`.
fn result_of(
    veh: &Vehicle,
    p: f64,
    times: &crate::procedures::performance::AccelerationTimes,
    targets: Targets,
    binding: Constraint,
    (grade_power_kw, top_speed_power_kw): (Option<f64>, Option<f64>),
    iterations: Vec<Iteration>,
) -> SizingResult {
    let grade_mass = grade_mass_kg(veh, &targets);
    SizingResult {
        engine_power_kw: p,
        engine_mass_kg: veh.masses.engine_kg,
        curb_mass_kg: veh.masses.curb_kg,
        test_mass_kg: veh.body.chassis.mass_kg,
        gvwr_kg: veh.masses.gvwr_kg,
        zero_to_thirty_s: times.zero_to_thirty_s,
        zero_to_sixty_s: times.zero_to_sixty_s,
        fifty_to_eighty_s: times.fifty_to_eighty_s,
        grade_speed_mph: mps_to_mph(max_steady_speed(veh, targets.grade, grade_mass)),
        grade_mass_kg: grade_mass,
        top_speed_mph: mps_to_mph(top_speed_mps(veh)),
        targets,
        binding,
        grade_power_kw,
        top_speed_power_kw,
        iterations,
    }
}

/// The result of a vehicle description at engine power `p_kw`, bound by `binding` (a floor the
/// caller set, [`parallel`]'s engine share).
pub(crate) fn result_at(
    spec: &VehicleSpec,
    base: &Path,
    targets: &Targets,
    p_kw: f64,
    binding: Constraint,
) -> Result<SizingResult> {
    let veh = at_power(spec, base, p_kw)?;
    let times = acceleration_times(&veh)?;
    let it = Iteration {
        engine_power_kw: p_kw,
        test_mass_kg: veh.body.chassis.mass_kg,
        zero_to_sixty_s: times.zero_to_sixty_s,
        fifty_to_eighty_s: times.fifty_to_eighty_s,
    };
    Ok(result_of(
        &veh,
        p_kw,
        &times,
        *targets,
        binding,
        (None, None),
        vec![it],
    ))
}

impl Vehicle {
    /// Peak power of the vehicle's engine (kW).
    pub fn powertrain_peak_power_kw(&self) -> f64 {
        self.powertrain
            .driveline()
            .map_or(0.0, |c| c.engine.peak_power_w / 1000.0)
    }
}
