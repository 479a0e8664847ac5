//! Gearbox plant: automatic (AU), dual-clutch (DCT), manual (DM) and CVT (report "Transmission
//! Model", Eq 9-28). A geared box is a sequence of torque gains with a loss table
//! `T_loss = f(gear, ω_in, T_in)` (Eq 13-14, 21-23) and reflects its input inertia to the output
//! through the square of the ratio (Eq 16-17, 24-25). During an AU shift the input speed follows the
//! new ratio through a first-order low-pass filter (Eq 10). The CVT's ratio is continuous, its losses
//! the pump and belt model of `gearbox_loss`.

use crate::components::gearbox_loss::{
    automatic_loss_table, dct_loss_table_with, manual_loss_table_with, AuLevel, CvtKind,
    CvtLossModel, LayshaftLossParams,
};
use crate::error::{Error, Result};
use crate::interp::{GridTable2, Table3};

/// Transmission technology.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GearboxKind {
    /// Planetary automatic with torque converter, at an efficiency level (AU, AU+, AU++).
    Automatic(AuLevel),
    /// Dual-clutch transmission with launch clutch.
    Dct,
    /// Manual gearbox with launch clutch.
    Manual,
    /// Continuously variable transmission with torque converter.
    Cvt(CvtKind),
}

impl GearboxKind {
    /// True when a torque converter is the start-up device (AU and CVT).
    pub fn has_torque_converter(&self) -> bool {
        matches!(self, GearboxKind::Automatic(_) | GearboxKind::Cvt(_))
    }

    /// True for the CVT.
    pub fn is_cvt(&self) -> bool {
        matches!(self, GearboxKind::Cvt(_))
    }
}

/// How a gear change unfolds in time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShiftDynamics {
    /// Duration of a shift (s).
    pub duration_s: f64,
    /// Depth of the torque hole as a fraction of the torque before the shift (report Figure 52-53);
    /// 1.0 means a full interruption (manual: clutch open).
    pub torque_hole_depth: f64,
    /// Time constant of the input-speed low-pass filter during the shift (s), Eq 10.
    pub speed_filter_tau_s: f64,
}

impl ShiftDynamics {
    /// Defaults by technology: AU 0.4 s with a 30 % torque hole; DCT 0.3 s, 15 %; manual 0.9 s with
    /// the torque interrupted. The AU figures follow the report's Figure 53 (a dip of a few tenths of
    /// a second); DCTs shift clutch-to-clutch faster; a manual's driver opens the clutch.
    pub fn default_for(kind: GearboxKind) -> Self {
        match kind {
            GearboxKind::Automatic(_) | GearboxKind::Cvt(_) => Self {
                duration_s: 0.4,
                torque_hole_depth: 0.3,
                speed_filter_tau_s: 0.12,
            },
            GearboxKind::Dct => Self {
                duration_s: 0.3,
                torque_hole_depth: 0.15,
                speed_filter_tau_s: 0.08,
            },
            GearboxKind::Manual => Self {
                duration_s: 0.9,
                torque_hole_depth: 1.0,
                speed_filter_tau_s: 0.25,
            },
        }
    }

    /// Multiplier (0-1) on the engine torque `elapsed` seconds into a shift: a half-sine dip.
    #[inline]
    pub fn torque_factor(&self, elapsed_s: f64) -> f64 {
        if elapsed_s < 0.0 || elapsed_s >= self.duration_s {
            return 1.0;
        }
        let x = elapsed_s / self.duration_s;
        1.0 - self.torque_hole_depth * (std::f64::consts::PI * x).sin()
    }
}

/// Most cells of the even grids the loss tables are resampled on (per axis); the tables of
/// `gearbox_loss` need 14 (speed) and 300 (torque).
const MAX_CELLS: usize = 512;

#[derive(Debug, Clone)]
enum Loss {
    /// One table per gear (first gear first), over even grids of input speed and torque.
    Geared(Vec<GridTable2>),
    Cvt(Box<CvtLossModel>),
}

/// Resamples each gear's loss table on even grids (exactly: the tables' nodes share a step).
fn on_grids(t: &Table3) -> Result<Vec<GridTable2>> {
    (0..t.layers())
        .map(|k| GridTable2::resample("gearbox loss", t.layer(k), None, (MAX_CELLS, MAX_CELLS)))
        .collect()
}

/// The gearbox plant.
#[derive(Debug, Clone)]
pub struct Gearbox {
    /// Catalog or user name (e.g. `6AU`).
    pub name: String,
    /// Technology.
    pub kind: GearboxKind,
    /// Gear ratios, first gear first (for a CVT: `[ratio_max, ratio_min]`).
    pub ratios: Vec<f64>,
    loss: Loss,
    /// Input-side inertia (kg·m²), Eq 16.
    pub input_inertia_kgm2: f64,
    /// Output-side inertia (kg·m²), Eq 16-17.
    pub output_inertia_kgm2: f64,
    /// Shift timing.
    pub shift: ShiftDynamics,
}

impl Gearbox {
    /// Builds a gearbox; `rated_torque_nm` is the input torque the box is rated for (the engine's
    /// peak torque with a margin), which normalises the loss rules; the DCT and manual spin-loss rule
    /// is written over the overall ratio, so it takes the final drive ratio too.
    pub fn new(
        name: &str,
        kind: GearboxKind,
        ratios: Vec<f64>,
        rated_torque_nm: f64,
        final_drive_ratio: f64,
    ) -> Result<Self> {
        if ratios.is_empty() {
            return Err(Error::param(
                "gearbox",
                "ratios",
                "at least one ratio is needed",
            ));
        }
        if let Some(r) = ratios
            .iter()
            .find(|r| !(r.is_finite() && **r > 0.1 && **r < 20.0))
        {
            return Err(Error::param(
                "gearbox",
                "ratios",
                format!("ratio {r} is outside (0.1, 20)"),
            ));
        }
        let loss = match kind {
            GearboxKind::Cvt(k) => {
                if ratios.len() != 2 || ratios[0] <= ratios[1] {
                    return Err(Error::param(
                        "gearbox",
                        "ratios",
                        "a CVT takes [ratio_max, ratio_min] with ratio_max > ratio_min",
                    ));
                }
                Loss::Cvt(Box::new(CvtLossModel::new(
                    k,
                    ratios[1],
                    ratios[0],
                    rated_torque_nm,
                )?))
            }
            _ => {
                if ratios.windows(2).any(|w| w[1] >= w[0]) {
                    return Err(Error::param(
                        "gearbox",
                        "ratios",
                        "gear ratios must decrease from first gear to top gear",
                    ));
                }
                Loss::Geared(on_grids(&match kind {
                    GearboxKind::Automatic(level) => {
                        automatic_loss_table(&ratios, level, rated_torque_nm)?
                    }
                    GearboxKind::Dct | GearboxKind::Manual => {
                        let mut p = LayshaftLossParams::new(0.995, rated_torque_nm);
                        p.final_drive_ratio = final_drive_ratio;
                        if kind == GearboxKind::Dct {
                            dct_loss_table_with(&ratios, &p)?
                        } else {
                            manual_loss_table_with(&ratios, &p)?
                        }
                    }
                    GearboxKind::Cvt(_) => unreachable!("handled above"),
                })?)
            }
        };
        // Inertias of a passenger-car box: about 0.05 kg·m² at the input, 0.02 at the output.
        Ok(Self {
            name: name.to_string(),
            kind,
            ratios,
            loss,
            input_inertia_kgm2: 0.05,
            output_inertia_kgm2: 0.02,
            shift: ShiftDynamics::default_for(kind),
        })
    }

    /// Number of gears (1 for a CVT).
    pub fn n_gears(&self) -> usize {
        if self.kind.is_cvt() {
            1
        } else {
            self.ratios.len()
        }
    }

    /// Ratio of a gear, 1-based (`gear` is clamped into range).
    #[inline]
    pub fn ratio(&self, gear: usize) -> f64 {
        let g = gear.clamp(1, self.ratios.len());
        self.ratios[g - 1]
    }

    /// Smallest and largest ratio.
    pub fn ratio_range(&self) -> (f64, f64) {
        let lo = self.ratios.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = self.ratios.iter().cloned().fold(0.0, f64::max);
        (lo, hi)
    }

    /// Loss torque at the input shaft (N·m, ≥ 0) in `gear` (geared) or at `ratio` (CVT), Eq 14.
    #[inline(always)]
    pub fn loss_torque(&self, gear: usize, ratio: f64, w_in: f64, t_in: f64) -> f64 {
        let l = match &self.loss {
            Loss::Geared(t) => t[(gear.max(1) - 1).min(t.len() - 1)].at(w_in.abs(), t_in),
            Loss::Cvt(m) => m.loss_torque_nm(ratio, w_in.abs(), t_in),
        };
        // Blend to zero at standstill so a stopped vehicle is not pushed backwards (as the final
        // drive's blending block does, Eq 72).
        l * (w_in.abs() / 1.0).min(1.0)
    }
}
