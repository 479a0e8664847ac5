//! Unit conversions, kept in one place. Everything inside simcore is SI (m, s, kg, N, N·m, rad/s, W, J);
//! these constants convert at the input and output edges only.

/// Standard gravity (m/s²).
pub const G: f64 = 9.80665;
/// Metres per mile.
pub const M_PER_MILE: f64 = 1609.344;
/// Metres per foot.
pub const M_PER_FT: f64 = 0.3048;
/// Kilograms per pound-mass.
pub const KG_PER_LB: f64 = 0.453_592_37;
/// Newtons per pound-force.
pub const N_PER_LBF: f64 = 4.448_221_615_260_5;
/// Litres per US gallon.
pub const L_PER_GAL: f64 = 3.785_411_784;
/// (m/s) per mph.
pub const MPS_PER_MPH: f64 = M_PER_MILE / 3600.0;
/// (rad/s) per rpm.
pub const RADPS_PER_RPM: f64 = std::f64::consts::PI / 30.0;
/// Pascal per bar.
pub const PA_PER_BAR: f64 = 1.0e5;

/// mph to m/s.
#[inline]
pub fn mph_to_mps(v_mph: f64) -> f64 {
    v_mph * MPS_PER_MPH
}
/// m/s to mph.
#[inline]
pub fn mps_to_mph(v_mps: f64) -> f64 {
    v_mps / MPS_PER_MPH
}
/// rpm to rad/s.
#[inline]
pub fn rpm_to_radps(n_rpm: f64) -> f64 {
    n_rpm * RADPS_PER_RPM
}
/// rad/s to rpm.
#[inline]
pub fn radps_to_rpm(w_radps: f64) -> f64 {
    w_radps / RADPS_PER_RPM
}
