//! Driver model: the look-ahead controller of the report ("Driver Model", Figures 74-76). It asks
//! for the wheel force that would bring the vehicle to the trace speed a look-ahead time ahead,
//! plus the road load at the current speed, plus a small integral correction of the speed error.
//! The powertrain controller turns that force into accelerator and brake pedal positions (0-1).

/// Driver parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Driver {
    /// Look-ahead time Δ (s): the driver aims at the trace speed this far ahead.
    pub lookahead_s: f64,
    /// Integral gain on the speed error (1/s²): corrects steady offsets of the force estimate.
    pub ki_per_s2: f64,
    /// Half-width of the tolerance band for trace misses (m/s): the EPA's ±2 mph.
    pub miss_band_mps: f64,
}

impl Default for Driver {
    /// Look-ahead 0.7 s (long enough to avoid the unrealistic torque spikes the report mentions,
    /// short enough to follow the UDDS within the ±2 mph band), integral gain 0.3 s⁻².
    fn default() -> Self {
        Self {
            lookahead_s: 0.7,
            ki_per_s2: 0.3,
            miss_band_mps: 2.0 * crate::units::MPS_PER_MPH,
        }
    }
}

/// Driver state carried between steps.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriverState {
    /// Integral of the speed error (m).
    pub error_integral_m: f64,
}

impl Driver {
    /// Desired acceleration (m/s²) at speed `v` with trace speed `v_now` now and `v_ahead` one
    /// look-ahead time ahead; updates the integral term over `dt`.
    #[inline]
    pub fn desired_acceleration(
        &self,
        st: &mut DriverState,
        v: f64,
        v_now: f64,
        v_ahead: f64,
        dt: f64,
    ) -> f64 {
        let err = v_now - v;
        // Anti-windup: integrate only while the trace is moving and the error is moderate.
        if v_now > 0.0 && err.abs() < 2.0 * self.miss_band_mps {
            st.error_integral_m = (st.error_integral_m + err * dt).clamp(-2.0, 2.0);
        } else if v_now == 0.0 {
            st.error_integral_m = 0.0;
        }
        if v_now <= 0.0 && v_ahead <= 0.0 {
            // The trace stands still: stop now and hold (the brakes take the remainder).
            return -v / dt;
        }
        // A product with the reciprocal (loop-invariant: the compiler hoists it out of the loop).
        let inv_lookahead = 1.0 / self.lookahead_s;
        (v_ahead - v) * inv_lookahead + self.ki_per_s2 * st.error_integral_m
    }
}
