//! Torque converter plant: the hydrodynamic coupling between engine and automatic gearbox.
//!
//! The report models the converter (section "Torque Converter", Eq 33-39) as two rigid bodies when
//! unlocked and one when locked. Unlocked, the impeller (engine side) absorbs
//! `T_impeller = K_in(SR) · ω_impeller²` with `K_in = 1 / capacity_factor²` (Eq 33, 35) and the
//! turbine delivers `T_turbine = T_ratio(SR) · T_impeller` (Eq 34), `SR = ω_turbine / ω_impeller`.
//! Locked, it passes torque and speed through unchanged.
//!
//! The report gives the characteristic curves (Figures 153-154) only as plots, so the shapes below
//! are representative of a modern automotive converter: stall torque ratio 2.0 (LDV) / 2.2 (HDPUV)
//! falling linearly to 1.0 at the coupling point (SR 0.85 / 0.87), and a capacity factor that is flat
//! at low speed ratio and rises steeply towards SR = 1, where the converter transmits no torque.
//! Capacity is matched to the engine, as converter suppliers do: the stall speed at the engine's peak
//! torque is 2400 rpm (LDV) or 2000 rpm (HDPUV). In overrun (`SR > 1`, engine braking) the roles of
//! impeller and turbine swap with torque ratio 1.

use crate::error::Result;
use crate::interp::{GridCurves, Table1};
use crate::num;
use crate::units::rpm_to_radps;

/// Which family of characteristic curves (report Figure 153 for light duty, Figure 154 for HDPUV).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConverterFamily {
    /// Light-duty vehicles.
    LightDuty,
    /// Heavy-duty pickups and vans.
    HeavyDuty,
}

/// Speed-ratio axis of the characteristic curves.
const SR_AXIS: [f64; 12] = [
    0.0, 0.2, 0.4, 0.6, 0.7, 0.8, 0.85, 0.9, 0.95, 0.98, 0.995, 1.0,
];
/// Capacity factor relative to its stall value, on `SR_AXIS`. At SR = 1 the value is large
/// (the converter transmits almost nothing), which keeps the curve finite.
const CF_REL: [f64; 12] = [
    1.0, 1.005, 1.02, 1.06, 1.11, 1.22, 1.33, 1.55, 2.1, 3.3, 6.5, 40.0,
];

/// Most cells of the even speed-ratio grid the curves are resampled on; `SR_AXIS` needs 200.
const MAX_CELLS: usize = 400;

/// Torque converter parameters and its characteristic curves, built once per vehicle.
#[derive(Debug, Clone)]
pub struct TorqueConverter {
    /// Capacity factor `ω_impeller / sqrt(T_impeller)` ((rad/s)/sqrt(N·m)) and torque ratio
    /// `T_turbine / T_impeller` over speed ratio, on an even grid holding every node of `SR_AXIS`.
    curves: GridCurves<2>,
    /// Reciprocal of the capacity factor at stall (SR 0).
    inv_cf_stall: f64,
    /// Impeller inertia (kg·m²), added to the engine side.
    pub impeller_inertia_kgm2: f64,
    /// Turbine inertia (kg·m²), added to the gearbox input.
    pub turbine_inertia_kgm2: f64,
}

impl TorqueConverter {
    /// Builds the converter of a family, matched to an engine of peak torque `engine_peak_torque_nm`.
    pub fn new(family: ConverterFamily, engine_peak_torque_nm: f64) -> Result<Self> {
        let (stall_tr, coupling_sr, stall_rpm) = match family {
            ConverterFamily::LightDuty => (2.0, 0.85, 2400.0),
            ConverterFamily::HeavyDuty => (2.2, 0.87, 2000.0),
        };
        let cf0 = rpm_to_radps(stall_rpm) / engine_peak_torque_nm.max(1.0).sqrt();
        let tr: Vec<f64> = SR_AXIS
            .iter()
            .map(|&sr| {
                if sr >= coupling_sr {
                    1.0
                } else {
                    stall_tr - (stall_tr - 1.0) * sr / coupling_sr
                }
            })
            .collect();
        let cf: Vec<f64> = CF_REL.iter().map(|r| r * cf0).collect();
        let torque_ratio = Table1::new("torque converter torque ratio", SR_AXIS.to_vec(), tr)?;
        let capacity = Table1::new("torque converter capacity factor", SR_AXIS.to_vec(), cf)?;
        let curves = GridCurves::resample(
            "torque converter curves",
            [&capacity, &torque_ratio],
            MAX_CELLS,
        )?;
        Ok(Self {
            inv_cf_stall: 1.0 / curves.at(0.0)[0],
            curves,
            impeller_inertia_kgm2: 0.05,
            turbine_inertia_kgm2: 0.03,
        })
    }

    /// Torque ratio at a speed ratio (clamped to [0, 1]).
    #[inline]
    pub fn torque_ratio(&self, sr: f64) -> f64 {
        self.curves.at(sr)[1]
    }

    /// Capacity factor ((rad/s)/sqrt(N·m)) at a speed ratio.
    #[inline]
    pub fn capacity_factor(&self, sr: f64) -> f64 {
        self.curves.at(sr)[0]
    }

    /// Impeller and turbine torque (N·m) of the unlocked converter at impeller speed `w_imp` and
    /// turbine speed `w_tur` (rad/s), Eq 33-35. Positive impeller torque loads the engine; in overrun
    /// the returned impeller torque is negative (the wheels drive the engine).
    #[inline]
    pub fn coupling_torques(&self, w_imp: f64, w_tur: f64) -> (f64, f64) {
        if w_imp >= w_tur {
            if w_imp <= 1e-6 {
                return (0.0, 0.0);
            }
            let [cf, tr] = self.curves.at(num::max(w_tur / w_imp, 0.0));
            let t_imp = (w_imp / cf) * (w_imp / cf);
            (t_imp, tr * t_imp)
        } else {
            // Overrun: the turbine is the driving member; torque ratio 1.
            let sr = (w_imp / w_tur).max(0.0);
            let cf = self.capacity_factor(sr);
            let t = (w_tur / cf) * (w_tur / cf);
            (-t, -t)
        }
    }

    /// Impeller torque (N·m) and its derivative with respect to impeller speed at fixed turbine
    /// speed, analytically from the piecewise-linear capacity curve (used by the implicit update):
    /// with `T = (ω/CF(SR))²`, `SR = ω_t/ω`: `dT/dω = 2ω/CF² + 2·CF'·ω_t/CF³`; in overrun
    /// `T = −(ω_t/CF(ω/ω_t))²`: `dT/dω = 2·CF'·ω_t/CF³` (written with one division, by `CF`).
    #[inline(always)]
    pub fn impeller_torque_and_slope(&self, w_imp: f64, w_tur: f64) -> (f64, f64) {
        if w_imp >= w_tur {
            if w_imp <= 1e-6 {
                return (0.0, 0.0);
            }
            let ([cf, _], [dcf, _]) = self.curves.value_and_slope(num::max(w_tur / w_imp, 0.0));
            let inv = 1.0 / cf;
            let q = w_imp * inv;
            (q * q, 2.0 * inv * (q + dcf * w_tur * inv * inv))
        } else {
            let ([cf, _], [dcf, _]) = self.curves.value_and_slope(num::max(w_imp / w_tur, 0.0));
            let inv = 1.0 / cf;
            let q = w_tur * inv;
            (-(q * q), 2.0 * dcf * q * inv * inv)
        }
    }

    /// The impeller speed (rad/s, ≥ `w_tur`) at which the turbine delivers `t_tur` (N·m) with the
    /// turbine at `w_tur`: the root of `TR(SR)·(ω/CF(SR))² = t_tur`, `SR = ω_t/ω` (Eq 33-35). The
    /// turbine torque rises with the impeller speed (ω/CF grows and TR grows as SR falls), so the
    /// root is bracketed and found by bisection to 1e-3 rad/s. Used by traction control at full
    /// pedal, not in the cycles' steps.
    pub fn impeller_speed_for_turbine_torque(&self, w_tur: f64, t_tur: f64) -> f64 {
        let w_t = num::max(w_tur, 0.0);
        // (NaN and non-positive torques alike need no slip.)
        if t_tur.is_nan() || t_tur <= 0.0 {
            return w_t;
        }
        let turbine = |w: f64| {
            let [cf, tr] = self.curves.at(if w > 0.0 { w_t / w } else { 0.0 });
            tr * (w / cf) * (w / cf)
        };
        let mut lo = w_t;
        let mut hi = num::max(w_t, 1.0) * 2.0;
        while turbine(hi) < t_tur && hi < 1e5 {
            lo = hi;
            hi *= 2.0;
        }
        while hi - lo > 1e-3 {
            let mid = 0.5 * (lo + hi);
            if turbine(mid) < t_tur {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// Impeller torque (N·m) with the impeller at rest (SR 0 in overrun, the stall capacity).
    #[inline(always)]
    fn impeller_torque_at_rest(&self, w_tur: f64) -> f64 {
        if w_tur > 0.0 {
            let q = w_tur * self.inv_cf_stall;
            -(q * q)
        } else {
            0.0
        }
    }

    /// Solves the impeller (engine) speed at the end of a step, implicitly:
    /// `J·(ω − ω₀)/dt = T_net − T_impeller(ω, ω_turbine)` (Eq 33 integrated backward-Euler, which
    /// stays stable at the 0.1 s step where the explicit form would oscillate). `t_net` is the engine
    /// torque less accessories; `j` the engine-side inertia. Returns the new impeller speed, ≥ 0.
    #[inline]
    pub fn solve_impeller_speed(&self, w0: f64, w_tur: f64, t_net: f64, j: f64, dt: f64) -> f64 {
        self.solve_impeller_speed_from(w0, w0, w_tur, t_net, j, dt)
    }

    /// [`Self::solve_impeller_speed`] with the Newton iteration started at `guess` (the speed at the
    /// start of the step is the natural guess; a known better one saves iterations).
    ///
    /// Each Newton step is written over a common denominator so that it costs one division besides
    /// the speed ratio: with `A = J·(ω − ω₀)/dt − T_net`, `C = CF(SR)` and `C' = dCF/dSR`, the
    /// residual is `A + ω²/C²` and its slope `J/dt + 2ω/C² + 2·C'·ω_t/C³`, so the step is
    /// `(C³·A + ω²·C) / (J/dt·C³ + 2·ω·C + 2·C'·ω_t)`; in overrun (`ω < ω_t`, `SR = ω/ω_t`) the
    /// residual is `A − ω_t²/C²` and the step `(C³·A − ω_t²·C) / (J/dt·C³ + 2·C'·ω_t)`. The
    /// residual's sign, which keeps the bracket, needs no division either.
    pub fn solve_impeller_speed_from(
        &self,
        guess: f64,
        w0: f64,
        w_tur: f64,
        t_net: f64,
        j: f64,
        dt: f64,
    ) -> f64 {
        let j_dt = j / dt;
        if -j_dt * w0 - t_net + self.impeller_torque_at_rest(w_tur) >= 0.0 {
            return 0.0;
        }
        // The residual is increasing in ω: bracket the root and refine by Newton steps kept inside
        // the bracket. At `hi ≥ ω_t` the impeller torque is ≥ 0, so the residual at `hi` is at least
        // J·(hi − ω₀)/dt − T_net, which the `hi` below makes ≥ 0.
        let mut lo = 0.0_f64;
        let mut hi = num::max(num::max(w0 + t_net.abs() / j_dt, w_tur), w0) + 50.0;
        let f = |w: f64| j_dt * (w - w0) - t_net + self.impeller_torque_and_slope(w, w_tur).0;
        while !(hi >= w_tur && j_dt * (hi - w0) - t_net >= 0.0) && f(hi) < 0.0 {
            hi *= 2.0;
        }
        let inv_wt = if w_tur > 0.0 { 1.0 / w_tur } else { 0.0 };
        let mut w = num::clamp(guess, lo, hi);
        for _ in 0..30 {
            let a = j_dt * (w - w0) - t_net;
            // (the residual times C², C², the step's numerator and denominator)
            let (r_c2, c2, num_, den) = if w >= w_tur {
                if w <= 1e-6 {
                    (a, 1.0, a, j_dt)
                } else {
                    let ([cf, _], [dcf, _]) = self.curves.value_and_slope(w_tur / w);
                    let c2 = cf * cf;
                    let r = c2 * a + w * w;
                    (r, c2, r * cf, j_dt * c2 * cf + 2.0 * (w * cf + dcf * w_tur))
                }
            } else {
                let ([cf, _], [dcf, _]) = self.curves.value_and_slope(w * inv_wt);
                let c2 = cf * cf;
                let r = c2 * a - w_tur * w_tur;
                (r, c2, r * cf, j_dt * c2 * cf + 2.0 * dcf * w_tur)
            };
            // Residual below 1e-9 N·m: converged (the idle governor's guess often is the root).
            if r_c2.abs() < 1e-9 * c2 {
                break;
            }
            if r_c2 > 0.0 {
                hi = w;
            } else {
                lo = w;
            }
            let mut next = w - num_ / den;
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            // Newton converges quadratically: after a step under 1e-3 rad/s (0.01 rpm) the error
            // left is orders of magnitude smaller.
            if (next - w).abs() < 1e-3 {
                w = next;
                break;
            }
            w = next;
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::{ConverterFamily, TorqueConverter};
    use crate::units::rpm_to_radps;

    #[test]
    fn stall_speed_matches_engine_peak_torque() {
        // At stall (turbine held) the impeller absorbs the engine's peak torque at 2400 rpm.
        let tc = TorqueConverter::new(ConverterFamily::LightDuty, 200.0).unwrap();
        let w = rpm_to_radps(2400.0);
        let (t_imp, t_tur) = tc.coupling_torques(w, 0.0);
        assert!((t_imp - 200.0).abs() < 1e-9);
        assert!((t_tur - 400.0).abs() < 1e-9, "stall torque ratio 2.0");
    }

    #[test]
    fn coupling_point_and_lockup_limit() {
        let tc = TorqueConverter::new(ConverterFamily::LightDuty, 200.0).unwrap();
        assert_eq!(tc.torque_ratio(0.9), 1.0);
        let (t_imp, _) = tc.coupling_torques(300.0, 300.0 * 0.9999);
        assert!(t_imp < 0.5, "almost no torque at SR = 1, got {t_imp}");
    }

    #[test]
    fn impeller_speed_for_a_turbine_torque_delivers_it() {
        let tc = TorqueConverter::new(ConverterFamily::LightDuty, 200.0).unwrap();
        // At stall the turbine gives twice the impeller's torque: 400 N·m at the 2400 rpm stall
        // speed of a 200 N·m engine.
        let w = tc.impeller_speed_for_turbine_torque(0.0, 400.0);
        assert!((w - rpm_to_radps(2400.0)).abs() < 1e-2, "{w} rad/s");
        for (w_t, t) in [(50.0, 150.0), (200.0, 300.0), (400.0, 60.0)] {
            let w = tc.impeller_speed_for_turbine_torque(w_t, t);
            let (_, t_tur) = tc.coupling_torques(w, w_t);
            assert!(
                w > w_t && (t_tur - t).abs() < 0.01 * t,
                "{w_t}: {t_tur} vs {t}"
            );
        }
        assert_eq!(tc.impeller_speed_for_turbine_torque(120.0, 0.0), 120.0);
    }

    #[test]
    fn implicit_speed_balances_torques() {
        let tc = TorqueConverter::new(ConverterFamily::LightDuty, 180.0).unwrap();
        let (j, dt) = (0.2, 0.1);
        let w = tc.solve_impeller_speed(100.0, 20.0, 120.0, j, dt);
        let (t_imp, _) = tc.coupling_torques(w, 20.0);
        let residual = j * (w - 100.0) / dt - 120.0 + t_imp;
        assert!(residual.abs() < 1e-6, "residual {residual}");
    }
}
