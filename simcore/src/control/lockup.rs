//! Torque-converter lock-up control (report "Torque Converter", Figure 56): a slipping start-up
//! device in first gear, mechanically locked in second and higher gears for transmissions of six
//! gears or more (five-speed boxes: third and higher), and never locked when locking would pull the
//! engine under idle. CVTs lock once the vehicle moves at 15 km/h.

use crate::units::rpm_to_radps;

/// Lock-up rule parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LockupRule {
    /// Lowest gear that locks (geared boxes).
    pub min_locked_gear: usize,
    /// Margin over idle (rad/s) the locked engine speed must keep.
    pub idle_margin_radps: f64,
    /// For CVTs: vehicle speed above which the converter locks (m/s).
    pub cvt_lock_speed_mps: f64,
}

impl LockupRule {
    /// The report's rule for a box with `n_gears` gears.
    pub fn for_gears(n_gears: usize) -> Self {
        Self {
            min_locked_gear: if n_gears >= 6 { 2 } else { 3 },
            idle_margin_radps: rpm_to_radps(100.0),
            cvt_lock_speed_mps: 15.0 / 3.6,
        }
    }

    /// Lock-up decision for a geared box in `gear` with kinematic engine speed `w_locked`.
    #[inline]
    pub fn locked(&self, gear: usize, w_locked: f64, idle: f64) -> bool {
        gear >= self.min_locked_gear && w_locked >= idle + self.idle_margin_radps
    }

    /// Lock-up decision for a CVT at vehicle speed `v` and kinematic engine speed `w_locked`.
    #[inline]
    pub fn cvt_locked(&self, v: f64, w_locked: f64, idle: f64) -> bool {
        v >= self.cvt_lock_speed_mps && w_locked >= idle + self.idle_margin_radps
    }
}
