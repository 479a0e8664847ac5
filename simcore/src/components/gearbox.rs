//! Gearbox plant: automatic (AU), dual-clutch (DCT), manual (DM) and CVT (report "Transmission
//! Model", Eq 9-28). A geared box is a sequence of torque gains with a loss table
//! `T_loss = f(gear, ω_in, T_in)` (Eq 13-14, 21-23) and reflects its input inertia to the output
//! through the square of the ratio (Eq 16-17, 24-25). During an AU shift the input speed follows the
//! new ratio through a first-order low-pass filter (Eq 10). The CVT's ratio is continuous, its losses
//! the pump and belt model of `gearbox_loss`.

use crate::cache::Memo;
use crate::components::gearbox_loss::{
    automatic_loss_table, dct_loss_table_with, manual_loss_table_with, AuLevel, CvtKind,
    CvtLossModel, LayshaftLossParams,
};
use crate::error::{Error, Result};
use crate::interp::{GridCurves, GridTable2, Table1, Table2, Table3};
use crate::num;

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

/// Most gears a gearbox may have (the report's largest is 10).
pub const MAX_GEARS: usize = 12;

#[derive(Debug, Clone)]
enum Loss {
    /// One loss per gear (first gear first).
    Geared(Vec<GearLoss>),
    Cvt(Box<CvtLossModel>),
}

/// The loss table of one gear, read in the time-step loop.
#[derive(Debug, Clone)]
enum GearLoss {
    /// A table that is, at every speed node, a drag plus a share of `|T_in|` (the automatic rule
    /// with hot oil): `a(ω) + b(ω)·min(|T_in|, T_max)` with `a`, `b` linear in speed between the
    /// nodes, which is the bilinear table itself.
    Linear {
        /// `a` and `b` over an even speed grid.
        ab: GridCurves<2>,
        /// End of the torque axis (the table is clamped beyond).
        t_max: f64,
    },
    /// Any other table, on even grids of input speed and torque.
    Table(GridTable2),
}

impl GearLoss {
    /// The form of `t` read fastest: [`GearLoss::Linear`] when every node lies on its speed's line
    /// (to 1e-12 relative), otherwise the table on even grids (exactly: the nodes share a step).
    fn new(t: &Table2) -> Result<Self> {
        let (ws, ts, z) = (t.x_axis().points(), t.y_axis().points(), t.values());
        let t_max = t.y_axis().last();
        let zero = ts.iter().position(|&x| x == 0.0);
        let symmetric = (t.y_axis().first() + t_max).abs() <= 1e-12 * t_max;
        if let (Some(j0), true) = (zero, symmetric) {
            let nt = ts.len();
            let ab: Vec<[f64; 2]> = (0..ws.len())
                .map(|i| {
                    let a = z[i * nt + j0];
                    [a, (z[i * nt + nt - 1] - a) / t_max]
                })
                .collect();
            let linear = (0..ws.len()).all(|i| {
                let [a, b] = ab[i];
                (0..nt).all(|j| {
                    let (zij, line) = (z[i * nt + j], a + b * ts[j].abs());
                    (zij - line).abs() <= 1e-12 * zij.abs().max(1.0)
                })
            });
            if linear {
                let a = Table1::new(
                    "gearbox drag",
                    ws.to_vec(),
                    ab.iter().map(|v| v[0]).collect(),
                )?;
                let b = Table1::new(
                    "gearbox share",
                    ws.to_vec(),
                    ab.iter().map(|v| v[1]).collect(),
                )?;
                return Ok(GearLoss::Linear {
                    ab: GridCurves::resample("gearbox loss", [&a, &b], MAX_CELLS)?,
                    t_max,
                });
            }
        }
        Ok(GearLoss::Table(GridTable2::resample(
            "gearbox loss",
            t,
            None,
            (MAX_CELLS, MAX_CELLS),
        )?))
    }

    /// Loss torque (N·m) at input speed `w` (≥ 0) and input torque `t`.
    #[inline(always)]
    fn at(&self, w: f64, t: f64) -> f64 {
        match self {
            GearLoss::Linear { ab, t_max } => {
                let [a, b] = ab.at(w);
                a + b * num::min(t.abs(), *t_max)
            }
            GearLoss::Table(z) => z.at(w, t),
        }
    }
}

/// Each gear's loss table in the form read fastest.
fn on_grids(t: &Table3) -> Result<Vec<GearLoss>> {
    (0..t.layers()).map(|k| GearLoss::new(t.layer(k))).collect()
}

/// The loss model of a gearbox: the rule of its technology for its ratios and rated torque (and
/// final drive, which the layshaft rules use), on the grids the time-step loop reads.
fn loss_model(
    kind: GearboxKind,
    ratios: &[f64],
    rated_torque_nm: f64,
    final_drive_ratio: f64,
) -> Result<Loss> {
    Ok(match kind {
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
                    automatic_loss_table(ratios, level, rated_torque_nm)?
                }
                GearboxKind::Dct | GearboxKind::Manual => {
                    let mut p = LayshaftLossParams::new(0.995, rated_torque_nm);
                    p.final_drive_ratio = final_drive_ratio;
                    if kind == GearboxKind::Dct {
                        dct_loss_table_with(ratios, &p)?
                    } else {
                        manual_loss_table_with(ratios, &p)?
                    }
                }
                GearboxKind::Cvt(_) => unreachable!("handled above"),
            })?)
        }
    })
}

/// Loss models already built, by their inputs ([`loss_model`]): bounded so that a study of any
/// size keeps a few megabytes of them (one per transmission and sized power in use).
static LOSSES: Memo<(String, Vec<u64>, u64, u64), Loss> = Memo::new(1024);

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
        if ratios.len() > MAX_GEARS {
            return Err(Error::param(
                "gearbox",
                "ratios",
                format!("at most {MAX_GEARS} gears, got {}", ratios.len()),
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
        // Built once per (technology, ratios, rated torque, final drive) and copied: the dependents
        // of a sized reference share their box and engine, so most vehicles of a study find it.
        let key = (
            format!("{kind:?}"),
            ratios.iter().map(|r| r.to_bits()).collect::<Vec<u64>>(),
            rated_torque_nm.to_bits(),
            final_drive_ratio.to_bits(),
        );
        let loss = LOSSES
            .get_or_try_insert(key, || {
                loss_model(kind, &ratios, rated_torque_nm, final_drive_ratio)
            })?
            .as_ref()
            .clone();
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

    /// The loss of `gear` at input speed `w_in` as a line in the input torque, when the gear's
    /// table is one (the automatic rule, [`GearLoss::Linear`]): `(a, b, t_max)` such that
    /// [`Self::loss_torque`] is `a + b·|T_in|` for `|T_in| ≤ t_max`, the standstill blend included
    /// (equal to rounding). `None` for other tables and for a CVT.
    #[inline(always)]
    pub fn loss_line(&self, gear: usize, w_in: f64) -> Option<(f64, f64, f64)> {
        let Loss::Geared(t) = &self.loss else {
            return None;
        };
        match &t[table_index(gear, t.len())] {
            GearLoss::Linear { ab, t_max } => {
                let [a, b] = ab.at(w_in.abs());
                let blend = standstill_blend(w_in);
                Some((a * blend, b * blend, *t_max))
            }
            GearLoss::Table(_) => None,
        }
    }

    /// Loss torque at the input shaft (N·m, ≥ 0) in `gear` (geared) or at `ratio` (CVT), Eq 14.
    #[inline(always)]
    pub fn loss_torque(&self, gear: usize, ratio: f64, w_in: f64, t_in: f64) -> f64 {
        let l = match &self.loss {
            Loss::Geared(t) => t[table_index(gear, t.len())].at(w_in.abs(), t_in),
            Loss::Cvt(m) => m.loss_torque_nm(ratio, w_in.abs(), t_in),
        };
        l * standstill_blend(w_in)
    }
}

/// Index of `gear` (1-based) among `n` loss tables, clamped to them.
#[inline(always)]
fn table_index(gear: usize, n: usize) -> usize {
    (gear.max(1) - 1).min(n - 1)
}

/// Blend of the loss to zero at standstill, so a stopped vehicle is not pushed backwards (as the
/// final drive's blending block does, Eq 72): 1 from 1 rad/s up.
#[inline(always)]
fn standstill_blend(w_in: f64) -> f64 {
    (w_in.abs() / 1.0).min(1.0)
}

/// The ratios of a 6-speed automatic, for tests.
#[cfg(test)]
pub(crate) const R6: [f64; 6] = [4.074, 2.4867, 1.6241, 1.135, 0.8487, 0.679];

/// A hot 6-speed automatic over [`R6`] (rated for 300 N·m, final drive 3.3), for tests.
#[cfg(test)]
pub(crate) fn six_speed_automatic() -> Gearbox {
    Gearbox::new(
        "6AU",
        GearboxKind::Automatic(AuLevel::Au),
        R6.to_vec(),
        300.0,
        3.3,
    )
    .expect("a valid 6AU")
}

#[cfg(test)]
mod tests {
    use super::{six_speed_automatic, GearLoss, Gearbox, GearboxKind, R6};
    use crate::components::gearbox_loss::{
        automatic_loss_table, automatic_loss_table_with, dct_loss_table_with, AuLevel,
        AuLossParams, LayshaftLossParams,
    };
    use crate::interp::Table3;

    /// The largest difference between the plant's loss and the table it came from, over a dense set
    /// of points inside and outside the table, relative to the largest loss.
    fn worst(t: &Table3, loss: &[GearLoss]) -> f64 {
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for (k, l) in loss.iter().enumerate() {
            for a in 0..=160 {
                for b in 0..=240 {
                    let w = a as f64 * 5.0;
                    let tq = -700.0 + b as f64 * 5.833;
                    let want = t.at(k, w, tq);
                    scale = scale.max(want.abs());
                    worst = worst.max((l.at(w, tq) - want).abs());
                }
            }
        }
        worst / scale
    }

    #[test]
    fn a_box_built_again_shares_the_loss_model_of_the_first_and_another_rating_does_not() {
        let first = six_speed_automatic();
        let again = six_speed_automatic();
        let model =
            super::loss_model(GearboxKind::Automatic(AuLevel::Au), &R6, 300.0, 3.3).unwrap();
        let uprated = Gearbox::new(
            "6AU",
            GearboxKind::Automatic(AuLevel::Au),
            R6.to_vec(),
            450.0,
            3.3,
        )
        .unwrap();
        let super::Loss::Geared(fresh) = model else {
            panic!("an automatic has a loss per gear")
        };
        for gear in 1..=6 {
            for (w, t) in [(50.0, 20.0), (200.0, 150.0), (400.0, -80.0)] {
                let (a, b) = (
                    first.loss_torque(gear, R6[gear - 1], w, t),
                    again.loss_torque(gear, R6[gear - 1], w, t),
                );
                assert_eq!(a.to_bits(), b.to_bits());
                assert_eq!(a.to_bits(), fresh[gear - 1].at(w, t).to_bits());
                // The automatic rule's drag and share scale with the rated torque.
                assert_ne!(a, uprated.loss_torque(gear, R6[gear - 1], w, t));
            }
        }
    }

    #[test]
    fn hot_automatic_tables_are_read_as_lines_and_others_as_tables_without_changing_them() {
        let au = automatic_loss_table(&R6, AuLevel::Au, 300.0).unwrap();
        let loss = super::on_grids(&au).unwrap();
        assert!(loss.iter().all(|l| matches!(l, GearLoss::Linear { .. })));
        assert!(worst(&au, &loss) < 1e-12);
        let mut cold = AuLossParams::new(AuLevel::Au, 300.0);
        cold.oil_temp_c = 38.0;
        let cold = automatic_loss_table_with(&R6, &cold).unwrap();
        let loss = super::on_grids(&cold).unwrap();
        assert!(loss.iter().all(|l| matches!(l, GearLoss::Table(_))));
        assert!(worst(&cold, &loss) < 1e-12);
        let dct = dct_loss_table_with(&R6, &LayshaftLossParams::new(0.995, 300.0)).unwrap();
        let loss = super::on_grids(&dct).unwrap();
        assert!(worst(&dct, &loss) < 1e-12);
    }

    #[test]
    fn loss_blends_to_zero_at_standstill() {
        let g = six_speed_automatic();
        assert_eq!(g.loss_torque(2, 0.0, 0.0, 100.0), 0.0);
        let full = g.loss_torque(2, 0.0, 100.0, 100.0);
        assert!((g.loss_torque(2, 0.0, 0.5, 100.0) / full - 0.5).abs() < 0.05);
    }

    #[test]
    fn more_gears_than_the_step_keeps_constants_for_are_refused_by_name() {
        let ratios: Vec<f64> = (0..13).map(|i| 5.0 - 0.3 * i as f64).collect();
        let e = Gearbox::new(
            "13AU",
            GearboxKind::Automatic(AuLevel::Au),
            ratios,
            300.0,
            3.3,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("ratios") && e.contains("at most 12 gears, got 13"),
            "{e}"
        );
    }
}
