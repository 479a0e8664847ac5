//! Drive cycles: the speed and grade trace a vehicle is asked to follow, its phases (bags), and the same
//! trace resampled at the simulation's fixed time step.
//!
//! Layout:
//! - `mod.rs` (this file): [`DriveCycle`] (the trace as given), [`Phase`], and [`SampledCycle`] (the trace
//!   at the fixed step, read inside the step loop without allocating).
//! - `builtin.rs`: [`BuiltinCycle`], the EPA cycles embedded from `simcore/data/cycles/`.
//! - `io.rs`: the CSV reader for user cycles, also used for the embedded files.
//!
//! Between given points speed and grade are linear in time; outside the cycle they are clamped to the end
//! values. Distances integrate that piecewise-linear speed, i.e. the trapezoidal rule over the points.

mod builtin;
mod io;

pub use builtin::BuiltinCycle;

use crate::error::{Error, Result};

/// Largest grade magnitude accepted (fraction, rise/run): 50 %, far steeper than any road.
pub const MAX_GRADE: f64 = 0.5;

/// Most points [`DriveCycle::resample`] produces; a smaller time step is refused rather than allocated.
pub const MAX_SAMPLES: usize = 10_000_000;

/// Tolerance (s) when comparing sample times with phase boundaries and the cycle end; the times are
/// products `k * dt` and may be one rounding step off a boundary.
const TIME_EPS_S: f64 = 1e-6;

/// A drive cycle as given: time (s, strictly increasing, starting at 0), speed (m/s, >= 0) and grade
/// (fraction, rise/run; 0 where the source has none), one entry per point, plus its phases.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveCycle {
    /// Cycle name, e.g. `udds` or a user file's stem.
    pub name: String,
    /// Time of each point (s); strictly increasing, first point at 0.
    pub time_s: Vec<f64>,
    /// Speed at each point (m/s), >= 0.
    pub speed_mps: Vec<f64>,
    /// Grade at each point (fraction, rise/run), within ±[`MAX_GRADE`].
    pub grade: Vec<f64>,
    /// Phases (bags) in time order, not overlapping.
    pub phases: Vec<Phase>,
}

/// A named phase (bag) `[start_s, end_s)` of a cycle, e.g. FTP bag 1 = UDDS 0-505 s.
#[derive(Debug, Clone, PartialEq)]
pub struct Phase {
    /// Phase name, e.g. `bag1_cold_transient`.
    pub name: String,
    /// Start time (s), included.
    pub start_s: f64,
    /// End time (s), excluded, except that the cycle's last point belongs to the phase ending there.
    pub end_s: f64,
}

impl Phase {
    /// Length of the phase (s).
    pub fn duration_s(&self) -> f64 {
        self.end_s - self.start_s
    }
}

impl DriveCycle {
    /// Builds a cycle from its columns and checks it: at least two points, equal column lengths (an empty
    /// `grade` means level road), time finite, strictly increasing and starting at 0, speed finite and
    /// >= 0, grade within ±[`MAX_GRADE`], phases inside the cycle, in order and not overlapping.
    pub fn new(
        name: impl Into<String>,
        time_s: Vec<f64>,
        speed_mps: Vec<f64>,
        grade: Vec<f64>,
        phases: Vec<Phase>,
    ) -> Result<DriveCycle> {
        let grade = if grade.is_empty() {
            vec![0.0; time_s.len()]
        } else {
            grade
        };
        let cycle = DriveCycle {
            name: name.into(),
            time_s,
            speed_mps,
            grade,
            phases,
        };
        cycle.check()?;
        Ok(cycle)
    }

    /// Cycle length (s): the time of the last point.
    pub fn duration_s(&self) -> f64 {
        self.time_s.last().copied().unwrap_or(0.0)
    }

    /// Distance driven (m): trapezoidal integral of speed over the given points.
    pub fn distance_m(&self) -> f64 {
        trapezoid(&self.time_s, &self.speed_mps)
    }

    /// Distance driven (m) between two times, integrating the piecewise-linear speed exactly; the
    /// interval is clipped to the cycle. `distance_between_m(p.start_s, p.end_s)` is a phase's distance.
    pub fn distance_between_m(&self, start_s: f64, end_s: f64) -> f64 {
        let ts = &self.time_s;
        let vs = &self.speed_mps;
        let n = ts.len().min(vs.len());
        let (a, b) = (start_s.max(0.0), end_s.min(self.duration_s()));
        if n < 2 || b.is_nan() || a.is_nan() || b <= a {
            return 0.0;
        }
        let at = |i: usize, t: f64| vs[i] + (t - ts[i]) / (ts[i + 1] - ts[i]) * (vs[i + 1] - vs[i]);
        let first = ts[..n].partition_point(|&t| t <= a).saturating_sub(1);
        let mut d = 0.0;
        for i in first..n - 1 {
            if ts[i] >= b {
                break;
            }
            let lo = ts[i].max(a);
            let hi = ts[i + 1].min(b);
            d += 0.5 * (at(i, lo) + at(i, hi)) * (hi - lo);
        }
        d
    }

    /// Speed (m/s) at time `t` (s), linear between points, clamped to the end values outside the cycle
    /// (a NaN time gives the first value).
    pub fn speed_at(&self, t: f64) -> f64 {
        lerp_clamped(&self.time_s, &self.speed_mps, t)
    }

    /// Grade (fraction) at time `t` (s), linear between points, clamped like [`DriveCycle::speed_at`].
    pub fn grade_at(&self, t: f64) -> f64 {
        lerp_clamped(&self.time_s, &self.grade, t)
    }

    /// The trace at a fixed step `dt_s`: points `t_k = k * dt_s` from 0, plus a last point at the cycle's
    /// end exactly. When the duration is a multiple of `dt_s` (within 1 µs) every interval is `dt_s`;
    /// otherwise the last interval is the shorter remainder. Speed and grade are interpolated linearly.
    /// Refuses a step that is not finite, not positive, longer than the cycle, or so small that more than
    /// [`MAX_SAMPLES`] points would be needed; also refuses a cycle that [`DriveCycle::new`] would refuse.
    pub fn resample(&self, dt_s: f64) -> Result<SampledCycle> {
        self.check()?;
        let duration = self.duration_s();
        let refuse = |reason: String| Err(Error::param(&self.component(), "dt_s", reason));
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return refuse(format!(
                "time step must be a positive number of seconds, got {dt_s}"
            ));
        }
        if dt_s > duration {
            return refuse(format!(
                "time step {dt_s} s is longer than the cycle ({duration} s)"
            ));
        }
        let steps = ((duration - TIME_EPS_S) / dt_s).ceil().max(1.0);
        if steps >= MAX_SAMPLES as f64 {
            return refuse(format!(
                "time step {dt_s} s needs {steps} steps over {duration} s (at most {MAX_SAMPLES} points)"
            ));
        }
        let steps = steps as usize;
        let mut time_s: Vec<f64> = (0..steps).map(|k| k as f64 * dt_s).collect();
        time_s.push(duration);
        let speed_mps: Vec<f64> = time_s.iter().map(|&t| self.speed_at(t)).collect();
        let grade = time_s.iter().map(|&t| self.grade_at(t)).collect();
        Ok(SampledCycle {
            name: self.name.clone(),
            dt_s,
            distance_m: trapezoid(&time_s, &speed_mps),
            time_s,
            speed_mps,
            grade,
            phases: self.phases.clone(),
        })
    }

    fn component(&self) -> String {
        format!("cycle `{}`", self.name)
    }

    /// Checks the invariants listed at [`DriveCycle::new`].
    fn check(&self) -> Result<()> {
        let bad = |field: &str, reason: String| Err(Error::param(&self.component(), field, reason));
        let n = self.time_s.len();
        if n < 2 {
            return bad("time_s", format!("needs at least 2 points, got {n}"));
        }
        if self.speed_mps.len() != n || self.grade.len() != n {
            return bad(
                "speed_mps",
                format!(
                    "columns differ in length: {n} times, {} speeds, {} grades",
                    self.speed_mps.len(),
                    self.grade.len()
                ),
            );
        }
        if self.time_s[0] != 0.0 {
            return bad(
                "time_s",
                format!("must start at 0, starts at {}", self.time_s[0]),
            );
        }
        for (i, w) in self.time_s.windows(2).enumerate() {
            if !(w[1].is_finite() && w[1] > w[0]) {
                return bad(
                    "time_s",
                    format!(
                        "must increase strictly: point {} is {} after {}",
                        i + 1,
                        w[1],
                        w[0]
                    ),
                );
            }
        }
        if let Some(i) = self
            .speed_mps
            .iter()
            .position(|v| !(v.is_finite() && *v >= 0.0))
        {
            let v = self.speed_mps[i];
            return bad(
                "speed_mps",
                format!("point {i} is {v}; must be finite and >= 0"),
            );
        }
        if let Some(i) = self
            .grade
            .iter()
            .position(|g| !(g.is_finite() && g.abs() <= MAX_GRADE))
        {
            let g = self.grade[i];
            return bad(
                "grade",
                format!("point {i} is {g}; must be within ±{MAX_GRADE}"),
            );
        }
        let duration = self.duration_s();
        let mut prev_end = 0.0;
        for p in &self.phases {
            let inside = p.start_s >= prev_end - TIME_EPS_S && p.end_s <= duration + TIME_EPS_S;
            if !(inside && p.start_s < p.end_s) {
                return bad(
                    "phases",
                    format!(
                        "phase `{}` [{}, {}) s must lie in [{prev_end}, {duration}] s with start < end",
                        p.name, p.start_s, p.end_s
                    ),
                );
            }
            prev_end = p.end_s;
        }
        Ok(())
    }
}

/// The trace at the simulation's fixed step: `n + 1` points `t_k = k * dt_s` covering `[0, duration]`,
/// the last one at the cycle's end exactly (see [`DriveCycle::resample`]). Built once per run; its
/// methods do not allocate, so the step loop may call them freely.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledCycle {
    /// Cycle name.
    pub name: String,
    /// The fixed step (s); every interval has this length except perhaps the last, which may be shorter.
    pub dt_s: f64,
    /// Time of each point (s).
    pub time_s: Vec<f64>,
    /// Speed at each point (m/s).
    pub speed_mps: Vec<f64>,
    /// Grade at each point (fraction, rise/run).
    pub grade: Vec<f64>,
    /// Phases of the cycle, as in [`DriveCycle::phases`].
    pub phases: Vec<Phase>,
    /// The trapezoidal distance of the points (m), worked out when the cycle was sampled (every
    /// simulation over it reports it).
    distance_m: f64,
}

/// A look-ahead offset on a sampled trace: `steps` whole steps plus `frac` of one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LookAhead {
    /// The look-ahead time (s).
    pub seconds: f64,
    /// Whole steps.
    pub steps: usize,
    /// Fraction of a step, in [0, 1).
    pub frac: f64,
}

impl SampledCycle {
    /// Number of points (`n + 1` for `n` steps).
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// True when there are no points (never the case for a trace from [`DriveCycle::resample`]).
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// Cycle length (s): the time of the last point.
    pub fn duration_s(&self) -> f64 {
        self.time_s.last().copied().unwrap_or(0.0)
    }

    /// Distance (m): trapezoidal integral of speed over the points, as sampled.
    pub fn distance_m(&self) -> f64 {
        self.distance_m
    }

    /// A look-ahead time split once into whole steps and a fraction of a step, for
    /// [`Self::speed_ahead_by`] inside the step loop.
    pub fn look_ahead(&self, lookahead_s: f64) -> LookAhead {
        let x = if lookahead_s.is_finite() && lookahead_s > 0.0 && self.dt_s > 0.0 {
            lookahead_s / self.dt_s
        } else {
            0.0
        };
        let steps = x.floor();
        LookAhead {
            seconds: lookahead_s,
            steps: steps as usize,
            frac: x - steps,
        }
    }

    /// [`Self::speed_ahead`] with a precomputed look-ahead: on the evenly spaced part of the trace it
    /// interpolates between two samples at a fixed offset; near the (possibly shorter) last interval
    /// it takes the general path.
    #[inline]
    pub fn speed_ahead_by(&self, k: usize, la: &LookAhead) -> f64 {
        let i = k + la.steps;
        // `i + 2 < len`: the two samples and one more, so the last interval takes the general path.
        match self.speed_mps.get(i..i + 3) {
            Some(v) => v[0] + la.frac * (v[1] - v[0]),
            None => self.speed_ahead(k, la.seconds),
        }
    }

    /// Trace speed (m/s) at `t_k + lookahead_s`, linear between samples and clamped to the ends; `k` past
    /// the last point means the last point. Exact at the samples; allocates nothing.
    pub fn speed_ahead(&self, k: usize, lookahead_s: f64) -> f64 {
        let ts = &self.time_s;
        let vs = &self.speed_mps;
        let n = ts.len().min(vs.len());
        if n == 0 {
            return 0.0;
        }
        let k = k.min(n - 1);
        if lookahead_s == 0.0 || lookahead_s.is_nan() || n == 1 {
            return vs[k];
        }
        let t = ts[k] + lookahead_s;
        let last = n - 1;
        if t <= ts[0] {
            return vs[0];
        }
        if t >= ts[last] {
            return vs[last];
        }
        // Uniform grid: start from the computed cell and correct for rounding (at most a step or two).
        let mut i = ((t / self.dt_s) as usize).min(last - 1);
        while i > 0 && ts[i] > t {
            i -= 1;
        }
        while i + 1 < last && ts[i + 1] <= t {
            i += 1;
        }
        let f = (t - ts[i]) / (ts[i + 1] - ts[i]);
        vs[i] + f * (vs[i + 1] - vs[i])
    }

    /// Index into [`SampledCycle::phases`] of the phase holding point `k`: the one whose `[start_s, end_s)`
    /// contains `t_k`, or for the last point the phase ending at the cycle's end. `None` for `k` past the
    /// end or a point in no phase. Pairing the interval `[t_k, t_k+1]` with the phase of point `k` splits
    /// a cycle's totals exactly at phase boundaries that fall on the grid.
    pub fn phase_index_of_step(&self, k: usize) -> Option<usize> {
        let t = *self.time_s.get(k)?;
        let is_last = k + 1 == self.time_s.len();
        self.phases.iter().position(|p| {
            t >= p.start_s - TIME_EPS_S
                && (t < p.end_s - TIME_EPS_S || (is_last && t <= p.end_s + TIME_EPS_S))
        })
    }

    /// The first point after `k` at which [`Self::phase_index_of_step`] may answer differently than
    /// at `k` (`usize::MAX` when it cannot change any more), so that a step loop asks only there: on
    /// the increasing time grid a phase holds the points from the first at or after its start to the
    /// last before its end, plus perhaps the last point of the cycle.
    pub fn next_phase_change(&self, k: usize) -> usize {
        let ts = &self.time_s;
        let first_at = |b: f64| ts.partition_point(|&t| t < b - TIME_EPS_S);
        self.phases
            .iter()
            .flat_map(|p| [first_at(p.start_s), first_at(p.end_s)])
            .chain([ts.len().saturating_sub(1)])
            .filter(|&e| e > k)
            .min()
            .unwrap_or(usize::MAX)
    }
}

/// Linear interpolation of `ys` over increasing `ts`, clamped to the end values.
fn lerp_clamped(ts: &[f64], ys: &[f64], t: f64) -> f64 {
    let n = ts.len().min(ys.len());
    if n == 0 {
        return 0.0;
    }
    if n == 1 || t.is_nan() || t <= ts[0] {
        return ys[0];
    }
    if t >= ts[n - 1] {
        return ys[n - 1];
    }
    // First index with ts[idx] > t; t lies in [ts[idx - 1], ts[idx]).
    let i = ts[..n].partition_point(|&v| v <= t) - 1;
    let f = (t - ts[i]) / (ts[i + 1] - ts[i]);
    ys[i] + f * (ys[i + 1] - ys[i])
}

/// Trapezoidal integral of `ys` over `ts`.
fn trapezoid(ts: &[f64], ys: &[f64]) -> f64 {
    ts.windows(2)
        .zip(ys.windows(2))
        .map(|(t, y)| 0.5 * (y[0] + y[1]) * (t[1] - t[0]))
        .sum()
}

#[cfg(test)]
mod tests {
    use super::{BuiltinCycle, DriveCycle, Phase, MAX_SAMPLES};
    use crate::error::Error;
    use crate::units::M_PER_MILE;

    /// 0 -> 10 m/s over 10 s, back to 0 at 20 s: a triangle of 100 m; grade 0 -> 0.02 -> 0.
    fn triangle() -> DriveCycle {
        let phases = vec![
            Phase {
                name: "up".into(),
                start_s: 0.0,
                end_s: 10.0,
            },
            Phase {
                name: "down".into(),
                start_s: 10.0,
                end_s: 20.0,
            },
        ];
        DriveCycle::new(
            "triangle",
            vec![0.0, 10.0, 20.0],
            vec![0.0, 10.0, 0.0],
            vec![0.0, 0.02, 0.0],
            phases,
        )
        .unwrap()
    }

    #[test]
    fn triangle_distance_and_interpolation() {
        let c = triangle();
        assert_eq!(c.duration_s(), 20.0);
        assert_eq!(c.distance_m(), 100.0);
        assert_eq!(c.speed_at(5.0), 5.0);
        assert_eq!(c.speed_at(12.5), 7.5);
        assert_eq!(c.speed_at(-3.0), 0.0);
        assert_eq!(c.speed_at(99.0), 0.0);
        assert!((c.grade_at(15.0) - 0.01).abs() < 1e-15);
        // Area under v = t from 0 to 5 s is 12.5 m; from 5 to 15 s: 37.5 + 37.5 = 75 m.
        assert!((c.distance_between_m(0.0, 5.0) - 12.5).abs() < 1e-12);
        assert!((c.distance_between_m(5.0, 15.0) - 75.0).abs() < 1e-12);
        assert_eq!(c.distance_between_m(-5.0, 50.0), 100.0);
        assert_eq!(c.distance_between_m(8.0, 8.0), 0.0);
    }

    #[test]
    fn new_fills_missing_grade_and_refuses_bad_traces() {
        let c = DriveCycle::new("flat", vec![0.0, 1.0], vec![0.0, 1.0], vec![], vec![]).unwrap();
        assert_eq!(c.grade, vec![0.0, 0.0]);
        let t = || vec![0.0, 1.0, 2.0];
        let v = || vec![0.0, 1.0, 0.0];
        // (time, speed, grade, phases) of each refused trace.
        type Columns = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<Phase>);
        let bad: Vec<Columns> = vec![
            (vec![0.0], vec![0.0], vec![], vec![]),
            (vec![1.0, 2.0, 3.0], v(), vec![], vec![]),
            (vec![0.0, 2.0, 2.0], v(), vec![], vec![]),
            (t(), vec![0.0, -1.0, 0.0], vec![], vec![]),
            (t(), vec![0.0, f64::NAN, 0.0], vec![], vec![]),
            (t(), vec![0.0, 1.0], vec![], vec![]),
            (t(), v(), vec![0.0, 0.6, 0.0], vec![]),
            (
                t(),
                v(),
                vec![],
                vec![Phase {
                    name: "p".into(),
                    start_s: 0.0,
                    end_s: 3.0,
                }],
            ),
        ];
        for (time, speed, grade, phases) in bad {
            let r = DriveCycle::new("bad", time.clone(), speed, grade, phases);
            assert!(
                matches!(r, Err(Error::Param { .. })),
                "accepted {time:?}: {r:?}"
            );
        }
    }

    #[test]
    fn resample_ends_exactly_at_the_cycle_end() {
        let c = triangle();
        let s = c.resample(3.0).unwrap();
        assert_eq!(s.time_s, vec![0.0, 3.0, 6.0, 9.0, 12.0, 15.0, 18.0, 20.0]);
        assert_eq!(s.speed_mps, vec![0.0, 3.0, 6.0, 9.0, 8.0, 5.0, 2.0, 0.0]);
        assert_eq!(s.len(), 8);
        let whole = c.resample(20.0).unwrap();
        assert_eq!(whole.time_s, vec![0.0, 20.0]);
        let udds = DriveCycle::builtin(BuiltinCycle::Udds);
        let s = udds.resample(0.1).unwrap();
        assert_eq!(s.len(), 13_691);
        assert_eq!(s.duration_s(), 1369.0);
        // 1369 / 0.3 = 4563.3: 4564 steps, the last one 0.1 s long.
        let s = udds.resample(0.3).unwrap();
        assert_eq!(s.len(), 4565);
        assert_eq!(s.time_s[4564], 1369.0);
        assert!((s.time_s[4563] - 1368.9).abs() < 1e-9);
    }

    #[test]
    fn phase_changes_are_found_where_the_phase_of_a_step_changes() {
        for b in BuiltinCycle::ALL {
            for dt in [0.1, 0.3, 1.0] {
                let s = DriveCycle::builtin(b).resample(dt).unwrap();
                let mut next = 0;
                for k in 0..s.len() {
                    if k < next {
                        assert_eq!(s.phase_index_of_step(k), s.phase_index_of_step(k - 1));
                    } else {
                        next = s.next_phase_change(k);
                        assert!(next > k);
                    }
                }
            }
        }
    }

    #[test]
    fn resample_refuses_bad_steps() {
        let c = triangle();
        let tiny = 20.0 / MAX_SAMPLES as f64;
        for dt in [0.0, -0.1, f64::NAN, f64::INFINITY, 20.5, tiny] {
            match c.resample(dt) {
                Err(Error::Param { field, .. }) => assert_eq!(field, "dt_s"),
                other => panic!("dt {dt} accepted: {other:?}"),
            }
        }
    }

    #[test]
    fn resampled_distance_matches_the_original() {
        for b in BuiltinCycle::ALL {
            let c = DriveCycle::builtin(b);
            let s = c.resample(0.1).unwrap();
            let rel = (s.distance_m() - c.distance_m()).abs() / c.distance_m();
            assert!(
                rel < 1e-3,
                "{b}: {} vs {} m",
                s.distance_m(),
                c.distance_m()
            );
        }
    }

    #[test]
    fn precomputed_look_ahead_agrees_with_the_general_one() {
        // UDDS at 0.3 s: 1369 s is no multiple of 0.3, so the last interval is shorter and the
        // general path must take over there.
        let s = DriveCycle::builtin(BuiltinCycle::Udds)
            .resample(0.3)
            .unwrap();
        for la_s in [0.0, 0.45, 0.7, 1.0, 2.9] {
            let la = s.look_ahead(la_s);
            for k in 0..s.len() {
                let (a, b) = (s.speed_ahead_by(k, &la), s.speed_ahead(k, la_s));
                assert!((a - b).abs() < 1e-9, "k {k}, look-ahead {la_s}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn speed_ahead_is_exact_at_samples_and_linear_between() {
        let udds = DriveCycle::builtin(BuiltinCycle::Udds);
        let s = udds.resample(0.5).unwrap();
        for k in 0..s.len() {
            assert_eq!(s.speed_ahead(k, 0.0), s.speed_mps[k]);
        }
        for k in (0..s.len() - 4).step_by(7) {
            assert!((s.speed_ahead(k, 2.0) - s.speed_mps[k + 4]).abs() < 1e-9);
            let mid = 0.5 * (s.speed_mps[k + 1] + s.speed_mps[k + 2]);
            assert!((s.speed_ahead(k, 0.75) - mid).abs() < 1e-9);
            let quarter = 0.75 * s.speed_mps[k] + 0.25 * s.speed_mps[k + 1];
            assert!((s.speed_ahead(k, 0.125) - quarter).abs() < 1e-9);
        }
        // udds.csv rows t = 20, 21, 22 s: 0.0, 3.0, 5.9 mph.
        let s1 = udds.resample(1.0).unwrap();
        assert!((s1.speed_ahead(20, 1.5) - 0.5 * (3.0 + 5.9) * 0.44704).abs() < 1e-9);
        let last = s.len() - 1;
        assert_eq!(s.speed_ahead(last - 3, 100.0), s.speed_mps[last]);
        assert_eq!(s.speed_ahead(last + 10, 1.0), s.speed_mps[last]);
        assert_eq!(s.speed_ahead(2, -50.0), s.speed_mps[0]);
    }

    #[test]
    fn phase_of_each_step_splits_udds_into_its_bags() {
        let s = DriveCycle::builtin(BuiltinCycle::Udds)
            .resample(0.1)
            .unwrap();
        assert_eq!(s.phase_index_of_step(0), Some(0));
        assert_eq!(s.phase_index_of_step(5049), Some(0));
        assert_eq!(s.phase_index_of_step(5050), Some(1));
        assert_eq!(s.phase_index_of_step(s.len() - 1), Some(1));
        assert_eq!(s.phase_index_of_step(s.len()), None);
        // Left-point pairing reproduces the bag distances (cycle_phases.csv: 3.5910 and 3.8594 mi).
        let mut bag_m = [0.0; 2];
        for k in 0..s.len() - 1 {
            let p = s.phase_index_of_step(k).unwrap();
            let dt = s.time_s[k + 1] - s.time_s[k];
            bag_m[p] += 0.5 * (s.speed_mps[k] + s.speed_mps[k + 1]) * dt;
        }
        assert!((bag_m[0] / M_PER_MILE - 3.5910).abs() < 1e-4, "{bag_m:?}");
        assert!((bag_m[1] / M_PER_MILE - 3.8594).abs() < 1e-4, "{bag_m:?}");
    }
}
