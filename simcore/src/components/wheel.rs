//! Wheel plant: rolling resistance, friction brakes and wheel inertia (report "Wheel Model",
//! Eq 55-60). There is no tyre slip: `ω_wheel = V / R` (Eq 55).

use crate::error::{Error, Result};
use crate::units::G;

/// Wheel and tyre parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wheel {
    /// Effective rolling radius (m), Eq 55-56.
    pub radius_m: f64,
    /// Constant rolling-resistance coefficient C1 of Eq 59 (report: 0.009).
    pub rr_c1: f64,
    /// Speed term C2 of Eq 59 (s/m; report: 0.00012). With C1 it reproduces the B term of
    /// typical EPA coastdown fits (about 2 N per m/s for a 1600 kg car).
    pub rr_c2_s_per_m: f64,
    /// Rotational inertia of all wheels together (kg·m²), Eq 60.
    pub inertia_kgm2: f64,
    /// Inertia of the wheels on the driven axle only (kg·m²); on a two-wheel-drive dynamometer the
    /// other axle does not turn.
    pub driven_inertia_kgm2: f64,
    /// Maximum friction-brake torque of all wheels (N·m), Eq 58: constant across vehicles.
    pub max_brake_torque_nm: f64,
    /// Largest tractive force over vehicle weight: tyre friction 0.9 times a 55 % share of the weight
    /// on the driven axle under acceleration. The report's wheel has no slip model (its 0-60 mph
    /// clock starts after 1 ft to keep "tire and clutch slip" out of the test, section "Vehicle
    /// Powertrain Sizing Algorithms"); without this limit sizing would accept 0-60 mph times no
    /// tyre can deliver. 0.9 is the upper end of the peak friction of a tyre on dry asphalt
    /// (Wong, *Theory of Ground Vehicles*, Table 1.3: 0.8-0.9). The powertrain applies it as
    /// traction control: the tyre force, not the engine torque, is held to it, the rotating parts'
    /// share of the torque counted (`Conventional`'s full-pedal step).
    pub traction_coefficient: f64,
}

impl Wheel {
    /// The report's rolling-resistance coefficients (section "Rolling Resistance"): 0.009 and 0.00012.
    pub const REPORT_RR_C1: f64 = 0.009;
    /// Speed-dependent rolling-resistance term (s/m).
    pub const REPORT_RR_C2: f64 = 0.00012;
    /// Maximum brake torque (N·m), the same for every vehicle (Eq 58): enough for 1 g on a 3.5 t vehicle.
    pub const MAX_BRAKE_TORQUE_NM: f64 = 15_000.0;

    /// Checks the parameters.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, why: &str| Err(Error::param("wheel", field, why));
        if !(self.radius_m > 0.1 && self.radius_m < 1.0) {
            return bad("radius_m", "must be between 0.1 and 1.0 m");
        }
        if !(self.rr_c1 >= 0.0 && self.rr_c1 < 0.05) {
            return bad("rr_c1", "must be in [0, 0.05)");
        }
        if !(self.rr_c2_s_per_m >= 0.0 && self.rr_c2_s_per_m < 0.01) {
            return bad("rr_c2_s_per_m", "must be in [0, 0.01)");
        }
        if !(self.inertia_kgm2 >= 0.0 && self.driven_inertia_kgm2 >= 0.0) {
            return bad("inertia_kgm2", "must be >= 0");
        }
        Ok(())
    }

    /// Rolling-resistance force (N) at speed `v` (m/s) for mass `m` (kg) on a grade angle with
    /// cosine `cos_grade`, Eq 59 (written as a force at the contact patch).
    #[inline]
    pub fn rolling_force(&self, v: f64, m: f64, cos_grade: f64) -> f64 {
        (self.rr_c1 + self.rr_c2_s_per_m * v) * m * G * cos_grade
    }

    /// Largest tractive force (N) for a vehicle of mass `m` (kg).
    #[inline]
    pub fn traction_force(&self, m: f64) -> f64 {
        self.traction_coefficient * m * G
    }

    /// Default traction coefficient (0.9 × 0.55).
    pub const TRACTION_COEFFICIENT: f64 = 0.9 * 0.55;

    /// Typical inertia of all four wheels (kg·m²) for a radius, from 0.8 kg·m² per passenger-car
    /// wheel of 0.33 m, scaled with r² (constant tyre mass ratio).
    pub fn default_inertia_kgm2(radius_m: f64) -> f64 {
        4.0 * 0.8 * (radius_m / 0.33).powi(2)
    }
}
