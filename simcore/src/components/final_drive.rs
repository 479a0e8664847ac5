//! Final drive plant (report "Final Drive Model", Eq 71-74): a fixed reduction with a load-dependent
//! mesh loss and a speed-dependent spin (churning, bearing) loss. The report gives the loss only as a
//! function `T_loss = f(ω_in, T_in)` (Eq 73); we use 97.5 % mesh efficiency, typical of a hypoid or
//! helical final drive, and a spin loss of 0.4 N·m + 0.0015 N·m/(rad/s) at the input. The loss is
//! blended to zero at zero speed, as the report's blending block does, so a stopped vehicle is not
//! pushed backwards.

use crate::error::{Error, Result};

/// Final drive parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FinalDrive {
    /// Reduction ratio `K_finaldrive` (Eq 71).
    pub ratio: f64,
    /// Mesh efficiency of the load-dependent part.
    pub mesh_efficiency: f64,
    /// Constant part of the spin loss at the input (N·m).
    pub spin_loss_nm: f64,
    /// Speed-proportional part of the spin loss at the input (N·m per rad/s).
    pub spin_loss_per_radps: f64,
    /// Inertia of the final drive at its output (kg·m²), Eq 74.
    pub inertia_kgm2: f64,
    /// When true (coastdown road-load input), the spin loss is already inside the coastdown curve and
    /// only the mesh loss is counted here.
    pub spin_in_road_load: bool,
}

impl FinalDrive {
    /// A final drive of the given ratio with the default loss model.
    pub fn new(ratio: f64) -> Result<Self> {
        if !(ratio > 1.0 && ratio < 10.0) {
            return Err(Error::param(
                "final_drive",
                "ratio",
                "must be between 1 and 10",
            ));
        }
        Ok(Self {
            ratio,
            mesh_efficiency: 0.975,
            spin_loss_nm: 0.4,
            spin_loss_per_radps: 0.0015,
            inertia_kgm2: 0.1,
            spin_in_road_load: false,
        })
    }

    /// The standstill blend (Eq 72: the loss fades to zero below 1 rad/s) and the spin loss (N·m) at
    /// input speed `w_in`; no spin loss when the coastdown road load holds it.
    #[inline(always)]
    fn blend_and_spin(&self, w_in: f64) -> (f64, f64) {
        let blend = (w_in.abs() / 1.0).min(1.0);
        let spin = if self.spin_in_road_load {
            0.0
        } else {
            self.spin_loss_nm + self.spin_loss_per_radps * w_in.abs()
        };
        (blend, spin)
    }

    /// [`Self::loss_torque`] at input speed `w_in` as a line in the input torque: `(c0, c1)` with the
    /// loss `c0 + c1·|T_in|` (equal to rounding).
    #[inline(always)]
    pub fn loss_line(&self, w_in: f64) -> (f64, f64) {
        let (blend, spin) = self.blend_and_spin(w_in);
        (blend * spin, blend * (1.0 - self.mesh_efficiency))
    }

    /// Loss torque at the input (N·m, ≥ 0) for input speed `w_in` and input torque `t_in` (Eq 73).
    #[inline]
    pub fn loss_torque(&self, w_in: f64, t_in: f64) -> f64 {
        let (blend, spin) = self.blend_and_spin(w_in);
        blend * (spin + (1.0 - self.mesh_efficiency) * t_in.abs())
    }
}
