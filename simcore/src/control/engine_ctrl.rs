//! Engine low-level control (report Tables 5-7 and "Fuel Cutoff", "Cylinder Deactivation"):
//! fuel cut-off while braking, the cylinder-deactivation state machine, and the idle-speed hold.

use crate::units::rpm_to_radps;

/// Fuel cut-off rule: fuel is cut when the driver has been braking for a minimum time and the engine
/// turns faster than a threshold (report: "e.g. 1,000 rpm").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FuelCutRule {
    /// Minimum braking time before the cut (s).
    pub min_brake_time_s: f64,
    /// Minimum engine speed (rad/s).
    pub min_speed_radps: f64,
}

impl Default for FuelCutRule {
    /// 0.3 s of braking, 1000 rpm.
    fn default() -> Self {
        Self {
            min_brake_time_s: 0.3,
            min_speed_radps: rpm_to_radps(1000.0),
        }
    }
}

/// Cylinder-deactivation enabling rule (report "Cylinder Deactivation"): 1000-3000 rpm, not in gears
/// 1-2, load below half the maximum BMEP with hysteresis, and only when it burns less fuel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeacRule {
    /// Lowest engine speed (rad/s).
    pub min_speed_radps: f64,
    /// Highest engine speed (rad/s).
    pub max_speed_radps: f64,
    /// Lowest gear in which deactivation is allowed.
    pub min_gear: usize,
    /// Load (fraction of maximum BMEP) above which deactivation ends.
    pub exit_load: f64,
    /// Load below which deactivation may start (hysteresis: below `exit_load`).
    pub enter_load: f64,
}

impl Default for DeacRule {
    /// The report's limits, with a 0.05 hysteresis band under the half-BMEP limit.
    fn default() -> Self {
        Self {
            min_speed_radps: rpm_to_radps(1000.0),
            max_speed_radps: rpm_to_radps(3000.0),
            min_gear: 3,
            exit_load: 0.5,
            enter_load: 0.45,
        }
    }
}

impl DeacRule {
    /// Next deactivation state. `load` is BMEP over maximum BMEP; `fuel_saves` tells whether the
    /// deactivated map burns less at this point; `can_make` whether the active cylinders can make the
    /// torque.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn next(
        &self,
        active: bool,
        w: f64,
        gear: usize,
        load: f64,
        fuel_saves: bool,
        can_make: bool,
        idling: bool,
    ) -> bool {
        let window = !idling
            && w >= self.min_speed_radps
            && w <= self.max_speed_radps
            && gear >= self.min_gear
            && fuel_saves
            && can_make;
        let limit = if active {
            self.exit_load
        } else {
            self.enter_load
        };
        window && load < limit
    }
}
