//! Comparisons for the time-step loop. `f64::max` and `f64::min` return the other operand when one
//! is NaN, and `f64::clamp` checks its bounds; on x86-64 that costs a few instructions per call for
//! operands not known at compile time. The loop has no NaN to handle (a step ending in a non-finite
//! state is refused), so these plain comparisons, one `maxsd` or `minsd` each, give the same values.
//! With a NaN operand they return the second operand (`max`, `min`) or a bound (`clamp`).
//! [`at_least_rare`] gives [`max`]'s result as a predicted branch instead, for the step's chain.

/// The larger of `a` and `b`.
#[inline(always)]
pub fn max(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// The smaller of `a` and `b`.
#[inline(always)]
pub fn min(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// `x` held to `[lo, hi]` (`hi` when `lo > hi`, where `f64::clamp` would panic).
#[inline(always)]
pub fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    min(max(x, lo), hi)
}

/// [`max`]`(x, lo)` for an `x` nearly always above `lo`, as a branch rather than as `maxsd`. The step
/// loop is bound by the latency of its chain of dependent operations (speed → demand → engine torque
/// → axle force → speed); a `maxsd` is one more operation on it, a branch the processor predicts is
/// none. The same to the bit as [`max`] (with a NaN `x`, or `x` equal to `lo`, `lo`).
#[inline(always)]
pub fn at_least_rare(x: f64, lo: f64) -> f64 {
    if x > lo {
        x
    } else {
        max_outside(x, lo)
    }
}

/// The rare branch of [`at_least_rare`].
#[cold]
#[inline(never)]
fn max_outside(x: f64, lo: f64) -> f64 {
    max(x, lo)
}

/// Tolerance of the controllers' timers (s): a timer that has run for a threshold less this has
/// run for the threshold. Summing a step of 0.1 s ten times gives 0.9999999999999999, not 1; a
/// timer must not need an eleventh step for that.
pub const TIMER_EPS_S: f64 = 1e-9;

#[cfg(test)]
mod tests {
    use super::{at_least_rare, clamp, max, min};

    #[test]
    fn agree_with_the_standard_library_without_nan() {
        let xs = [
            -3.5,
            -1.0,
            -0.25,
            0.0,
            0.5,
            2.0,
            7.25,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for &a in &xs {
            for &b in &xs {
                assert_eq!(max(a, b), a.max(b));
                assert_eq!(min(a, b), a.min(b));
                for &c in &xs {
                    if b <= c {
                        assert_eq!(clamp(a, b, c), a.clamp(b, c));
                    }
                }
            }
        }
    }

    #[test]
    fn the_branch_form_agrees_with_max_to_the_bit() {
        // Signed zeros and NaN included.
        let xs = [
            f64::NAN,
            f64::NEG_INFINITY,
            -3.5,
            -1.0,
            -0.0,
            0.0,
            0.5,
            2.0,
            f64::INFINITY,
        ];
        for &a in &xs {
            for &b in &xs {
                assert_eq!(
                    at_least_rare(a, b).to_bits(),
                    max(a, b).to_bits(),
                    "{a} {b}"
                );
            }
        }
    }
}
