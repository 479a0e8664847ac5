//! Metal V-belt CVT losses: hydraulic pump loss from the clamping force (report "Continuously
//! Variable Transmission", Eq 26) plus belt/pulley mechanical loss (van der Sluis et al., 2007,
//! report Figure 32), for the CVT and CVT+ of report Table 56 and Table 59.
//!
//! Per call, with `T = |T_in|`, `ω = |ω_in|` and the ratio `i = ω_in/ω_out` clamped to the range:
//! 1. belt geometry: primary pitch radius `R_p(i)` of an open belt of fixed length on a fixed centre
//!    distance (tabulated once at construction);
//! 2. Eq 26 with a safety factor: `F_s = S_f · T cos(α/2) / (2 μ R_p)`; secondary (= line) pressure
//!    `p = max(p_min, F_s / A_s)`; the primary piston is assumed large enough never to need more
//!    than the line pressure, so the thrust-ratio map (Eq 27) does not set the pump pressure;
//! 3. pump torque at the input shaft: `T_pump = p D / (2π η_pump) + c_v ω` (pump on the input
//!    shaft: hydraulic power `p · Q` with `Q = D ω / 2π`, over its hydromechanical efficiency, plus
//!    its viscous drag);
//! 4. mechanical loss: `T_drag = c_0 + c_1 ω` plus `(T − T_pump − T_drag)⁺ · (1 − η_belt(i))`,
//!    `η_belt(i) = η_peak − k_r (ln i)²`: best at 1:1, worst in the deepest underdrive.

use serde::{Deserialize, Serialize};

use super::check_positive;
use crate::error::{Error, Result};
use crate::interp::Table1;

const COMPONENT: &str = "cvt_loss";
/// Points of the tabulated primary pitch radius over `ln(ratio)`.
const RADIUS_TABLE_POINTS: usize = 65;

/// Rated input torque (N·m) of the reference CVT whose pump, piston and drag values are given in
/// [`CvtLossParams::for_kind`]; those scale with `rated_torque_nm / 250`.
pub const CVT_REFERENCE_TORQUE_NM: f64 = 250.0;

/// CVT technology (report Table 56).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CvtKind {
    /// Baseline CVT (Son et al., 2015).
    Cvt,
    /// CVT with improved efficiency: lower minimum pressure and clamping margin, better pump, belt.
    CvtPlus,
}

impl CvtKind {
    /// Ratio range `(ratio_min, ratio_max)` of report Table 59: 0.529-3.172 and 0.45-3.6.
    pub fn table59_ratio_range(self) -> (f64, f64) {
        match self {
            CvtKind::Cvt => (0.529, 3.172),
            CvtKind::CvtPlus => (0.45, 3.6),
        }
    }
}

/// Geometry, hydraulic and mechanical parameters of the CVT loss model (SI).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CvtLossParams {
    /// Smallest ratio `ω_in/ω_out` (overdrive).
    pub ratio_min: f64,
    /// Largest ratio (launch).
    pub ratio_max: f64,
    /// Rated input torque (N·m); informative here, [`CvtLossParams::for_kind`] scales with it.
    pub rated_torque_nm: f64,
    /// Distance between the pulley shafts (m).
    pub centre_distance_m: f64,
    /// Primary pitch radius at `ratio_max` (m); with the centre distance it sets the belt length.
    pub min_pitch_radius_m: f64,
    /// Belt-pulley friction coefficient μ of Eq 26.
    pub friction_coeff: f64,
    /// Sheave (V) angle α of Eq 26 (rad).
    pub sheave_angle_rad: f64,
    /// Clamping safety factor on Eq 26 against belt slip (≥ 1).
    pub clamping_safety_factor: f64,
    /// Secondary piston area (m²): line pressure = clamping force / area.
    pub secondary_piston_area_m2: f64,
    /// Minimum line pressure (Pa), held even at zero torque.
    pub min_line_pressure_pa: f64,
    /// Pump displacement per revolution of the input shaft (m³/rev).
    pub pump_displacement_m3: f64,
    /// Pump hydromechanical efficiency in (0, 1].
    pub pump_efficiency: f64,
    /// Pump viscous drag (N·m per rad/s).
    pub pump_viscous_nm_per_radps: f64,
    /// Belt/pulley efficiency at 1:1 and high torque, in (0, 1].
    pub belt_peak_efficiency: f64,
    /// Belt efficiency lost per `(ln i)²`.
    pub belt_ratio_penalty: f64,
    /// Torque-independent mechanical drag (N·m): bearings, belt bending, seals.
    pub mech_drag_nm: f64,
    /// Speed-proportional mechanical drag (N·m per rad/s).
    pub mech_drag_nm_per_radps: f64,
}

impl CvtLossParams {
    /// Parameters of the CVT or CVT+ with the given ratio range and rated torque; piston area, pump
    /// displacement and drags scale with `rated_torque_nm / 250` (values are those of the
    /// 250 N·m reference, see `docs/transmission-losses.md`).
    pub fn for_kind(kind: CvtKind, ratio_min: f64, ratio_max: f64, rated_torque_nm: f64) -> Self {
        let s = rated_torque_nm / CVT_REFERENCE_TORQUE_NM;
        let plus = kind == CvtKind::CvtPlus;
        let pick = |cvt: f64, cvt_plus: f64| if plus { cvt_plus } else { cvt };
        Self {
            ratio_min,
            ratio_max,
            rated_torque_nm,
            centre_distance_m: 0.155,
            min_pitch_radius_m: 0.030,
            friction_coeff: 0.09,
            sheave_angle_rad: 22f64.to_radians(),
            clamping_safety_factor: pick(1.3, 1.2),
            secondary_piston_area_m2: 0.012 * s,
            min_line_pressure_pa: pick(1.0e6, 0.8e6),
            pump_displacement_m3: pick(14.0e-6, 12.0e-6) * s,
            pump_efficiency: pick(0.85, 0.88),
            pump_viscous_nm_per_radps: pick(6.0e-4, 5.0e-4) * s,
            belt_peak_efficiency: pick(0.950, 0.955),
            belt_ratio_penalty: pick(0.020, 0.015),
            mech_drag_nm: pick(1.5, 1.1) * s,
            mech_drag_nm_per_radps: pick(1.5e-3, 1.2e-3) * s,
        }
    }

    /// Checks every field's range.
    pub fn validate(&self) -> Result<()> {
        for (field, v) in [
            ("ratio_min", self.ratio_min),
            ("ratio_max", self.ratio_max),
            ("rated_torque_nm", self.rated_torque_nm),
            ("centre_distance_m", self.centre_distance_m),
            ("min_pitch_radius_m", self.min_pitch_radius_m),
            ("friction_coeff", self.friction_coeff),
            ("sheave_angle_rad", self.sheave_angle_rad),
            ("secondary_piston_area_m2", self.secondary_piston_area_m2),
            ("min_line_pressure_pa", self.min_line_pressure_pa),
            ("pump_displacement_m3", self.pump_displacement_m3),
            ("pump_efficiency", self.pump_efficiency),
            ("belt_peak_efficiency", self.belt_peak_efficiency),
        ] {
            check_positive(COMPONENT, field, v)?;
        }
        for (field, v) in [
            ("pump_viscous_nm_per_radps", self.pump_viscous_nm_per_radps),
            ("belt_ratio_penalty", self.belt_ratio_penalty),
            ("mech_drag_nm", self.mech_drag_nm),
            ("mech_drag_nm_per_radps", self.mech_drag_nm_per_radps),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::param(
                    COMPONENT,
                    field,
                    format!("must be finite and ≥ 0, got {v}"),
                ));
            }
        }
        if self.ratio_max <= self.ratio_min {
            return Err(Error::param(
                COMPONENT,
                "ratio_max",
                format!(
                    "must exceed ratio_min ({} ≤ {})",
                    self.ratio_max, self.ratio_min
                ),
            ));
        }
        if !(self.clamping_safety_factor.is_finite() && self.clamping_safety_factor >= 1.0) {
            return Err(Error::param(
                COMPONENT,
                "clamping_safety_factor",
                "must be finite and ≥ 1",
            ));
        }
        if self.sheave_angle_rad >= std::f64::consts::PI / 2.0 {
            return Err(Error::param(
                COMPONENT,
                "sheave_angle_rad",
                "must be below 90°",
            ));
        }
        if self.pump_efficiency > 1.0 || self.belt_peak_efficiency > 1.0 {
            return Err(Error::param(
                COMPONENT,
                "pump_efficiency",
                "efficiencies must be ≤ 1",
            ));
        }
        let worst_ln = self.ratio_min.ln().abs().max(self.ratio_max.ln().abs());
        if self.belt_peak_efficiency - self.belt_ratio_penalty * worst_ln * worst_ln < 0.5 {
            return Err(Error::param(
                COMPONENT,
                "belt_ratio_penalty",
                "belt efficiency would fall below 0.5 inside the ratio range",
            ));
        }
        Ok(())
    }
}

/// Length of an open belt on pitch radii `rp`, `rs` at centre distance `a` (m).
fn belt_length_m(rp: f64, rs: f64, a: f64) -> f64 {
    let d = rs - rp;
    let phi = (d / a).asin();
    2.0 * (a * a - d * d).sqrt() + std::f64::consts::PI * (rp + rs) + 2.0 * phi * d
}

/// Primary pitch radius for ratio `i` (`R_s = i R_p`) on belt length `len`, by bisection; `None`
/// when the pulleys would touch before the belt is taken up.
fn primary_radius_m(i: f64, len: f64, a: f64) -> Option<f64> {
    let mut hi = a / (1.0 + i);
    if belt_length_m(hi, i * hi, a) < len {
        return None;
    }
    let mut lo = 0.0;
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if belt_length_m(mid, i * mid, a) < len {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// CVT loss model, built once per vehicle; [`CvtLossModel::loss_torque_nm`] allocates nothing.
#[derive(Debug, Clone)]
pub struct CvtLossModel {
    p: CvtLossParams,
    /// Primary pitch radius (m) over `ln(ratio)`.
    radius: Table1,
    /// `S_f cos(α/2) / (2 μ)`: clamping force per unit of `T / R_p`.
    clamp_gain: f64,
    /// `D / (2π η_pump)`: pump torque per pascal.
    pump_gain: f64,
}

impl CvtLossModel {
    /// Model of a CVT or CVT+ with the given ratio range (Table 59: [`CvtKind::table59_ratio_range`])
    /// and rated input torque (N·m), from [`CvtLossParams::for_kind`].
    pub fn new(
        kind: CvtKind,
        ratio_min: f64,
        ratio_max: f64,
        rated_torque_nm: f64,
    ) -> Result<Self> {
        Self::from_params(CvtLossParams::for_kind(
            kind,
            ratio_min,
            ratio_max,
            rated_torque_nm,
        ))
    }

    /// Model from explicit parameters; refuses ranges or a belt geometry that cannot be built.
    pub fn from_params(p: CvtLossParams) -> Result<Self> {
        p.validate()?;
        let a = p.centre_distance_m;
        let r0 = p.min_pitch_radius_m;
        if r0 * (1.0 + p.ratio_max) >= a {
            return Err(Error::param(
                COMPONENT,
                "centre_distance_m",
                "the pulleys overlap at ratio_max; increase the centre distance or reduce min_pitch_radius_m",
            ));
        }
        let len = belt_length_m(r0, p.ratio_max * r0, a);
        let (l0, l1) = (p.ratio_min.ln(), p.ratio_max.ln());
        let n = RADIUS_TABLE_POINTS;
        let xs: Vec<f64> = (0..n)
            .map(|j| l0 + (l1 - l0) * j as f64 / (n - 1) as f64)
            .collect();
        let mut ys = Vec::with_capacity(n);
        for &x in &xs {
            match primary_radius_m(x.exp(), len, a) {
                Some(r) => ys.push(r),
                None => {
                    return Err(Error::param(
                        COMPONENT,
                        "ratio_min",
                        format!("the belt geometry cannot reach ratio {:.3}", x.exp()),
                    ))
                }
            }
        }
        let radius = Table1::new("cvt primary pitch radius", xs, ys)?;
        let clamp_gain =
            p.clamping_safety_factor * (0.5 * p.sheave_angle_rad).cos() / (2.0 * p.friction_coeff);
        let pump_gain = p.pump_displacement_m3 / (2.0 * std::f64::consts::PI * p.pump_efficiency);
        Ok(Self {
            p,
            radius,
            clamp_gain,
            pump_gain,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &CvtLossParams {
        &self.p
    }

    #[inline]
    fn clamp_ratio(&self, ratio: f64) -> f64 {
        ratio.clamp(self.p.ratio_min, self.p.ratio_max)
    }

    /// Primary pitch radius (m) at `ratio` (clamped to the range).
    #[inline]
    pub fn primary_pitch_radius_m(&self, ratio: f64) -> f64 {
        self.radius.at(self.clamp_ratio(ratio).ln())
    }

    /// Secondary clamping force (N) for input torque `t_in_nm`: Eq 26 times the safety factor.
    #[inline]
    pub fn secondary_clamping_force_n(&self, ratio: f64, t_in_nm: f64) -> f64 {
        self.clamp_gain * t_in_nm.abs() / self.primary_pitch_radius_m(ratio)
    }

    /// Line pressure (Pa): the secondary pressure of the clamping force, at least the minimum.
    #[inline]
    pub fn line_pressure_pa(&self, ratio: f64, t_in_nm: f64) -> f64 {
        let p_s = self.secondary_clamping_force_n(ratio, t_in_nm) / self.p.secondary_piston_area_m2;
        p_s.max(self.p.min_line_pressure_pa)
    }

    /// Pump loss torque at the input shaft (N·m, ≥ 0).
    #[inline]
    pub fn pump_loss_torque_nm(&self, ratio: f64, w_in_radps: f64, t_in_nm: f64) -> f64 {
        self.pump_gain * self.line_pressure_pa(ratio, t_in_nm)
            + self.p.pump_viscous_nm_per_radps * w_in_radps.abs()
    }

    /// Belt/pulley efficiency on the torque left after pump and drag: `η_peak − k_r (ln i)²`.
    #[inline]
    pub fn belt_efficiency(&self, ratio: f64) -> f64 {
        let l = self.clamp_ratio(ratio).ln();
        self.p.belt_peak_efficiency - self.p.belt_ratio_penalty * l * l
    }

    /// Mechanical (belt, pulley, bearing) loss torque at the input shaft (N·m, ≥ 0).
    #[inline]
    pub fn mechanical_loss_torque_nm(&self, ratio: f64, w_in_radps: f64, t_in_nm: f64) -> f64 {
        let pump = self.pump_loss_torque_nm(ratio, w_in_radps, t_in_nm);
        self.mechanical_after_pump(ratio, w_in_radps, t_in_nm, pump)
    }

    /// Mechanical loss once the pump torque is known.
    #[inline]
    fn mechanical_after_pump(
        &self,
        ratio: f64,
        w_in_radps: f64,
        t_in_nm: f64,
        pump_nm: f64,
    ) -> f64 {
        let drag = self.p.mech_drag_nm + self.p.mech_drag_nm_per_radps * w_in_radps.abs();
        let rest = t_in_nm.abs() - pump_nm - drag;
        drag + rest.max(0.0) * (1.0 - self.belt_efficiency(ratio))
    }

    /// Total loss torque at the input shaft (N·m, ≥ 0; finite for finite inputs): pump plus
    /// mechanical. The ratio is clamped to the range, torque and speed enter as magnitudes.
    #[inline]
    pub fn loss_torque_nm(&self, ratio: f64, w_in_radps: f64, t_in_nm: f64) -> f64 {
        let pump = self.pump_loss_torque_nm(ratio, w_in_radps, t_in_nm);
        pump + self.mechanical_after_pump(ratio, w_in_radps, t_in_nm, pump)
    }

    /// Whole-transmission efficiency `1 − T_loss / |T_in|` at a driving point (may be negative at
    /// very low torque; 0 at zero torque).
    pub fn efficiency(&self, ratio: f64, w_in_radps: f64, t_in_nm: f64) -> f64 {
        let t = t_in_nm.abs();
        if t > 0.0 {
            1.0 - self.loss_torque_nm(ratio, w_in_radps, t_in_nm) / t
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{belt_length_m, CvtKind, CvtLossModel, CvtLossParams};
    use crate::error::Error;
    use crate::units::rpm_to_radps;

    fn model(kind: CvtKind) -> CvtLossModel {
        let (lo, hi) = kind.table59_ratio_range();
        CvtLossModel::new(kind, lo, hi, 250.0).unwrap()
    }

    #[test]
    fn geometry_keeps_the_belt_length() {
        let m = model(CvtKind::Cvt);
        let a = 0.155;
        let len = belt_length_m(0.030, 3.172 * 0.030, a);
        assert!((m.primary_pitch_radius_m(3.172) - 0.030).abs() < 1e-9);
        // At 1:1 both radii are (L - 2a) / 2π.
        let r1 = (len - 2.0 * a) / (2.0 * std::f64::consts::PI);
        assert!((m.primary_pitch_radius_m(1.0) - r1).abs() < 1e-6);
        for i in [0.529, 0.8, 1.7, 2.5] {
            let rp = m.primary_pitch_radius_m(i);
            assert!(
                (belt_length_m(rp, i * rp, a) - len).abs() < 1e-4,
                "ratio {i}"
            );
        }
    }

    #[test]
    fn clamping_force_follows_eq26() {
        let m = model(CvtKind::Cvt);
        let rp = m.primary_pitch_radius_m(1.0);
        let expected = 1.3 * 100.0 * (11f64.to_radians()).cos() / (2.0 * 0.09 * rp);
        assert!((m.secondary_clamping_force_n(1.0, 100.0) - expected).abs() < 1e-6);
        assert!((m.secondary_clamping_force_n(1.0, -100.0) - expected).abs() < 1e-6);
        // At zero torque the minimum pressure holds.
        assert_eq!(m.line_pressure_pa(1.0, 0.0), 1.0e6);
        // Full torque at launch ratio: 250 N·m on R_p = 30 mm, over 0.012 m².
        let p = 1.3 * 250.0 * (11f64.to_radians()).cos() / (2.0 * 0.09 * 0.030) / 0.012;
        assert!((m.line_pressure_pa(3.172, 250.0) - p).abs() < 1.0);
    }

    #[test]
    fn pump_torque_is_pressure_times_displacement_and_grows_with_speed() {
        let m = model(CvtKind::Cvt);
        let w = rpm_to_radps(2000.0);
        let expected = 1.0e6 * 14.0e-6 / (2.0 * std::f64::consts::PI * 0.85) + 6.0e-4 * w;
        assert!((m.pump_loss_torque_nm(1.0, w, 50.0) - expected).abs() < 1e-12);
        for kind in [CvtKind::Cvt, CvtKind::CvtPlus] {
            let m = model(kind);
            for t in [0.0, 60.0, 200.0] {
                let mut prev = m.pump_loss_torque_nm(1.0, 0.0, t);
                for n in [500.0, 1500.0, 3000.0, 6000.0] {
                    let p = m.pump_loss_torque_nm(1.0, rpm_to_radps(n), t);
                    assert!(p > prev);
                    prev = p;
                }
            }
        }
    }

    #[test]
    fn losses_positive_and_cvt_plus_below_cvt() {
        let (cvt, plus) = (model(CvtKind::Cvt), model(CvtKind::CvtPlus));
        for r in [0.529, 0.7, 1.0, 1.6, 2.4, 3.172] {
            for n in [0.0, 800.0, 2000.0, 4000.0, 6000.0] {
                for t in [-150.0, -20.0, 0.0, 10.0, 50.0, 100.0, 180.0, 250.0] {
                    let w = rpm_to_radps(n);
                    let a = cvt.loss_torque_nm(r, w, t);
                    let b = plus.loss_torque_nm(r, w, t);
                    assert!(a > 0.0 && b > 0.0 && a.is_finite());
                    assert!(b < a, "ratio {r} n {n} T {t}: {b} !< {a}");
                    assert!(a <= t.abs() + cvt.loss_torque_nm(r, w, 0.0) + 1e-9);
                }
            }
        }
    }

    #[test]
    fn efficiency_at_2000_rpm_100_nm_ratio_1_is_in_the_published_band() {
        let w = rpm_to_radps(2000.0);
        let e_cvt = model(CvtKind::Cvt).efficiency(1.0, w, 100.0);
        let e_plus = model(CvtKind::CvtPlus).efficiency(1.0, w, 100.0);
        assert!((0.85..=0.93).contains(&e_cvt), "{e_cvt}");
        assert!((0.85..=0.93).contains(&e_plus), "{e_plus}");
        // The figures the doc states, to 0.1 %.
        assert!((e_cvt - 0.907).abs() < 1e-3, "{e_cvt}");
        assert!((e_plus - 0.924).abs() < 1e-3, "{e_plus}");
        // Worse at low torque and in deep underdrive.
        let m = model(CvtKind::Cvt);
        assert!(m.efficiency(1.0, w, 20.0) < e_cvt);
        assert!(m.efficiency(3.172, w, 100.0) < e_cvt);
    }

    #[test]
    fn bad_inputs_are_param_errors() {
        let is_param = |r: Result<CvtLossModel, Error>| matches!(r, Err(Error::Param { .. }));
        assert!(is_param(CvtLossModel::new(CvtKind::Cvt, 0.529, 3.172, 0.0)));
        assert!(is_param(CvtLossModel::new(CvtKind::Cvt, 0.0, 3.172, 250.0)));
        assert!(is_param(CvtLossModel::new(CvtKind::Cvt, 3.0, 1.0, 250.0)));
        assert!(is_param(CvtLossModel::new(
            CvtKind::Cvt,
            0.5,
            f64::NAN,
            250.0
        )));
        let mut p = CvtLossParams::for_kind(CvtKind::Cvt, 0.529, 3.172, 250.0);
        p.min_pitch_radius_m = 0.05; // 50 mm + 159 mm secondary on a 155 mm centre distance
        assert!(is_param(CvtLossModel::from_params(p)));
        let mut p = CvtLossParams::for_kind(CvtKind::Cvt, 0.529, 3.172, 250.0);
        p.pump_efficiency = 1.5;
        assert!(is_param(CvtLossModel::from_params(p)));
    }
}
