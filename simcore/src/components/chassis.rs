//! Chassis plant: vehicle mass, aerodynamic drag and grade (report "Chassis Model", Eq 61-67),
//! or the EPA coastdown road-load curve as an alternative description of the same losses.

use crate::error::{Error, Result};
use crate::units::{G, MPS_PER_MPH, N_PER_LBF};

/// Air density (kg/m³) used by the chassis model; Eq 68-69 (altitude and temperature) are not used
/// in the report's runs either.
pub const AIR_DENSITY: f64 = 1.2;

/// How road load is described.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RoadLoad {
    /// Physical description: drag here (Eq 67), rolling resistance in the wheel (Eq 59).
    Physical {
        /// Drag coefficient.
        cd: f64,
        /// Frontal area (m²).
        frontal_area_m2: f64,
    },
    /// EPA coastdown target coefficients, converted to SI: `F = a + b·v + c·v²` (N, v in m/s).
    /// They already contain tyre rolling, brake drag and the driveline parts that turn in a neutral
    /// coastdown (wheel bearings, axles, final drive spin), so those are not added again.
    Coastdown {
        /// Constant term (N).
        a_n: f64,
        /// Linear term (N per m/s); may be negative, as real fits often are.
        b_n_per_mps: f64,
        /// Quadratic term (N per (m/s)²).
        c_n_per_mps2: f64,
    },
}

impl RoadLoad {
    /// Builds the coastdown form from the EPA units: A (lbf), B (lbf/mph), C (lbf/mph²).
    pub fn from_coastdown_lbf(a_lbf: f64, b_lbf_per_mph: f64, c_lbf_per_mph2: f64) -> Self {
        RoadLoad::Coastdown {
            a_n: a_lbf * N_PER_LBF,
            b_n_per_mps: b_lbf_per_mph * N_PER_LBF / MPS_PER_MPH,
            c_n_per_mps2: c_lbf_per_mph2 * N_PER_LBF / (MPS_PER_MPH * MPS_PER_MPH),
        }
    }

    /// True for the coastdown description.
    pub fn is_coastdown(&self) -> bool {
        matches!(self, RoadLoad::Coastdown { .. })
    }
}

/// Chassis parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chassis {
    /// Static test mass (kg): curb mass plus the test load (or the ETW for coastdown input).
    pub mass_kg: f64,
    /// Road-load description.
    pub road_load: RoadLoad,
}

impl Chassis {
    /// Checks the parameters.
    pub fn validate(&self) -> Result<()> {
        if !(self.mass_kg > 100.0 && self.mass_kg < 20_000.0) {
            return Err(Error::param(
                "chassis",
                "mass_kg",
                "must be between 100 and 20000 kg",
            ));
        }
        match self.road_load {
            RoadLoad::Physical {
                cd,
                frontal_area_m2,
            } => {
                if !(cd > 0.05 && cd < 1.5) {
                    return Err(Error::param(
                        "chassis",
                        "cd",
                        "must be between 0.05 and 1.5",
                    ));
                }
                if !(frontal_area_m2 > 0.5 && frontal_area_m2 < 10.0) {
                    return Err(Error::param(
                        "chassis",
                        "frontal_area_m2",
                        "must be between 0.5 and 10 m²",
                    ));
                }
            }
            RoadLoad::Coastdown {
                a_n,
                b_n_per_mps,
                c_n_per_mps2,
            } => {
                if !(a_n > 0.0 && c_n_per_mps2 > 0.0) {
                    return Err(Error::param(
                        "chassis",
                        "coastdown",
                        "A and C must be positive",
                    ));
                }
                // B may be negative, but the curve must stay positive over the driving range.
                let v_min = -b_n_per_mps / (2.0 * c_n_per_mps2);
                if v_min > 0.0 && a_n + b_n_per_mps * v_min + c_n_per_mps2 * v_min * v_min <= 0.0 {
                    return Err(Error::param(
                        "chassis",
                        "coastdown",
                        "A + B·v + C·v² becomes zero or negative at some speed",
                    ));
                }
            }
        }
        Ok(())
    }

    /// Aerodynamic (or, for coastdown input, the whole speed-dependent road-load) force (N) at `v`,
    /// Eq 67. For coastdown input this returns `a + b·v + c·v²`.
    #[inline]
    pub fn drag_force(&self, v: f64) -> f64 {
        match self.road_load {
            RoadLoad::Physical {
                cd,
                frontal_area_m2,
            } => 0.5 * AIR_DENSITY * cd * frontal_area_m2 * v * v,
            RoadLoad::Coastdown {
                a_n,
                b_n_per_mps,
                c_n_per_mps2,
            } => a_n + b_n_per_mps * v + c_n_per_mps2 * v * v,
        }
    }

    /// Grade force (N) for a grade given as a fraction (rise over run), Eq 66; returns the force
    /// and the cosine of the grade angle (for the rolling-resistance normal force).
    #[inline]
    pub fn grade_force(&self, grade: f64) -> (f64, f64) {
        if grade == 0.0 {
            return (0.0, 1.0);
        }
        let theta = grade.atan();
        (self.mass_kg * G * theta.sin(), theta.cos())
    }
}

#[cfg(test)]
mod tests {
    use super::{Chassis, RoadLoad};
    use crate::units::{MPS_PER_MPH, N_PER_LBF};

    #[test]
    fn coastdown_conversion_round_trips() {
        let rl = RoadLoad::from_coastdown_lbf(30.0, -0.2, 0.02);
        let ch = Chassis {
            mass_kg: 1600.0,
            road_load: rl,
        };
        ch.validate().unwrap();
        let v_mph = 50.0;
        let f_lbf = 30.0 - 0.2 * v_mph + 0.02 * v_mph * v_mph;
        let f = ch.drag_force(v_mph * MPS_PER_MPH);
        assert!((f - f_lbf * N_PER_LBF).abs() < 1e-9);
    }

    #[test]
    fn refuses_a_coastdown_curve_that_turns_negative() {
        let ch = Chassis {
            mass_kg: 1600.0,
            road_load: RoadLoad::from_coastdown_lbf(5.0, -2.0, 0.01),
        };
        assert!(ch.validate().is_err());
    }
}
