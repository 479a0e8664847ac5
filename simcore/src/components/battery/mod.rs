//! Battery pack plant: an open-circuit voltage source in series with an internal resistance and one
//! or two RC polarization branches, charge counted in coulombs (report "Energy Storage Model",
//! "High-Power Battery Model (Used for HEVs)", Eq 40-43, and "High Energy Battery Model (Used for
//! PHEVs and BEVs)").
//!
//! ```text
//!            R0(SOC)        R1          R2 (high-energy model only)
//!   +Voc ───/\/\/───┬──/\/\/──┬──┬──/\/\/──┬── Vt   →  I (positive = discharge)
//!  (SOC)            └── C1 ───┘  └── C2 ───┘
//! ```
//!
//! Layout:
//! - this file: the parameters a vehicle file gives ([`BatteryParams`], validated), and the pack
//!   built from them ([`Battery`]) with its helpers (usable energy, nominal voltage, mass, cost);
//! - `step`: the per-step state ([`BatteryState`]), the step solving the current from the terminal
//!   power ([`Battery::step`], Eq 40-43) and the power limits against SOC;
//! - `catalog`: a pack built from the BatPaC tables (Tables 16-37) and the cell data in
//!   `data/battery/` ([`BatteryParams::from_catalog`]);
//! - `tests`, and `tests_lfp` for the LFP/graphite cell and the mild-BISG pack.
//!
//! Readings of the report made here:
//! - Eq 40 subtracts from `V_oc` a term "OCV × ∫I dt" whose coefficient the report calls a series
//!   capacitance. The OCV of this model is a function of SOC and SOC is the integral of the current
//!   (Eq 42-43), so that term is the change of `V_oc(SOC)` and is not subtracted a second time.
//! - Eq 41 is one first-order lag per branch, `τ dI_p/dt + I_p = I`, with the branch voltage
//!   `R_p · I_p`; the high-power model has one branch, the high-energy model two (report: "two
//!   polarization resistances").
//! - SOC is charge over the maximum charge capacity (Eq 43), here the pack capacity in coulombs.
//!
//! Units are SI (V, A, Ω, s, C, J, W) except where a name carries its unit (`cell_capacity_ah`,
//! `cost_usd`).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::interp::Table1;

mod catalog;
mod step;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_lfp;

pub use catalog::{
    branch_ratios, lfp_cell_ocv, model_of, nmc_cell_ocv, pack_r0_ohm, CellData, BATPAC_PULSE_S,
    BATPAC_RATING_SOC, BATPAC_VOLTAGE_FRACTION_OF_OCV,
};
pub use step::{BatteryPoint, BatteryState, BatteryStep, PowerLimit};

/// Component name used in errors.
const COMPONENT: &str = "battery";

/// Coulombs per ampere-hour.
pub const C_PER_AH: f64 = 3600.0;

/// Which equivalent circuit the pack uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BatteryModel {
    /// R0 and one RC branch: the report's high-power model, used for micro, mild and full HEVs.
    HighPower,
    /// R0 and two RC branches: the report's high-energy model, used for PHEVs and BEVs.
    HighEnergy,
}

impl BatteryModel {
    /// Number of RC polarization branches of the model.
    pub fn rc_branches(self) -> usize {
        match self {
            Self::HighPower => 1,
            Self::HighEnergy => 2,
        }
    }
}

/// A cell quantity against SOC (fraction 0-1), linear between points and clamped at the ends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SocTable {
    /// SOC points (fraction), strictly increasing within [0, 1].
    pub soc: Vec<f64>,
    /// The quantity at each point (V for the OCV, Ω for a resistance).
    pub values: Vec<f64>,
}

impl SocTable {
    /// A table with the same value at every SOC.
    pub fn constant(value: f64) -> Self {
        Self {
            soc: vec![0.0, 1.0],
            values: vec![value, value],
        }
    }

    /// Refuses a table with fewer than two points, unequal lengths, SOC points outside [0, 1] or
    /// not strictly increasing, or values that are not finite and positive; `field` names it.
    fn validate(&self, field: &str) -> Result<()> {
        let bad = |reason: String| Error::param(COMPONENT, field, reason);
        if self.soc.len() < 2 {
            return Err(bad(format!(
                "needs at least 2 SOC points, got {}",
                self.soc.len()
            )));
        }
        if self.values.len() != self.soc.len() {
            return Err(bad(format!(
                "{} SOC points but {} values",
                self.soc.len(),
                self.values.len()
            )));
        }
        for (i, &s) in self.soc.iter().enumerate() {
            if !(0.0..=1.0).contains(&s) {
                return Err(bad(format!("SOC point {i} is {s}, outside [0, 1]")));
            }
            if i > 0 && s <= self.soc[i - 1] {
                return Err(bad(format!(
                    "SOC points must be strictly increasing (point {i}: {} then {s})",
                    self.soc[i - 1]
                )));
            }
        }
        if let Some(i) = self
            .values
            .iter()
            .position(|v| !(v.is_finite() && *v > 0.0))
        {
            return Err(bad(format!(
                "value {i} is {}, must be finite and positive",
                self.values[i]
            )));
        }
        Ok(())
    }

    /// The table scaled by `k` as an interpolation table.
    fn scaled(&self, name: &str, k: f64) -> Result<Table1> {
        Table1::new(
            name,
            self.soc.clone(),
            self.values.iter().map(|v| v * k).collect(),
        )
    }
}

/// One RC polarization branch of a cell (Eq 41).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RcBranch {
    /// Polarization resistance `R_p` of a cell (Ω).
    pub resistance_ohm: f64,
    /// Time constant `τ_p = R_p C_p` (s).
    pub time_constant_s: f64,
}

/// Battery pack parameters, at cell level where the report's model is (Eq 40: "of a cell"), with
/// the pack arrangement that scales them: `Ns` cells in series multiply voltages and resistances,
/// `Np` strings in parallel multiply the capacity and divide resistances.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BatteryParams {
    /// Equivalent circuit (high-power: one RC branch; high-energy: two).
    pub model: BatteryModel,
    /// Cells in series `Ns`.
    pub cells_in_series: u32,
    /// Parallel strings `Np` (cells in parallel across the pack).
    pub cells_in_parallel: u32,
    /// Capacity of one cell (Ah).
    pub cell_capacity_ah: f64,
    /// Cell open-circuit voltage against SOC (V).
    pub ocv_v: SocTable,
    /// Cell internal resistance on discharge against SOC (Ω).
    pub r0_discharge_ohm: SocTable,
    /// Cell internal resistance on charge against SOC (Ω); the discharge table when absent.
    #[serde(default)]
    pub r0_charge_ohm: Option<SocTable>,
    /// The RC branches of a cell: exactly [`BatteryModel::rc_branches`] of them.
    pub rc_branches: Vec<RcBranch>,
    /// Lowest cell terminal voltage on discharge (V).
    pub cell_min_voltage_v: f64,
    /// Highest cell terminal voltage on charge (V).
    pub cell_max_voltage_v: f64,
    /// Lowest terminal voltage on discharge as a fraction of the OCV (0 for none). BatPaC designs a
    /// pack to give its rated power at 80 % of its OCV ([`BATPAC_VOLTAGE_FRACTION_OF_OCV`]); with
    /// that floor the discharge limit is the rated power where the pack was rated.
    #[serde(default)]
    pub min_voltage_fraction_of_ocv: f64,
    /// Lowest SOC of the usable window (fraction): no discharge at or below it.
    pub soc_min: f64,
    /// Highest SOC of the usable window (fraction): no charge at or above it.
    pub soc_max: f64,
    /// Pack mass (kg).
    pub mass_kg: f64,
    /// Pack manufacturing cost (USD).
    pub cost_usd: f64,
}

impl BatteryParams {
    /// Refuses every value out of its physical range, naming the field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, reason: String| Err(Error::param(COMPONENT, field, reason));
        if self.cells_in_series == 0 {
            return bad("cells_in_series", "must be at least 1, got 0".into());
        }
        if self.cells_in_parallel == 0 {
            return bad("cells_in_parallel", "must be at least 1, got 0".into());
        }
        positive("cell_capacity_ah", self.cell_capacity_ah)?;
        self.ocv_v.validate("ocv_v")?;
        self.r0_discharge_ohm.validate("r0_discharge_ohm")?;
        if let Some(t) = &self.r0_charge_ohm {
            t.validate("r0_charge_ohm")?;
        }
        let n = self.model.rc_branches();
        if self.rc_branches.len() != n {
            return bad(
                "rc_branches",
                format!(
                    "the {:?} model has {n} RC branch(es), got {}",
                    self.model,
                    self.rc_branches.len()
                ),
            );
        }
        for (k, b) in self.rc_branches.iter().enumerate() {
            let field = format!("rc_branches[{k}]");
            positive(&format!("{field}.resistance_ohm"), b.resistance_ohm)?;
            positive(&format!("{field}.time_constant_s"), b.time_constant_s)?;
        }
        positive("cell_min_voltage_v", self.cell_min_voltage_v)?;
        positive("cell_max_voltage_v", self.cell_max_voltage_v)?;
        if self.cell_max_voltage_v <= self.cell_min_voltage_v {
            return bad(
                "cell_max_voltage_v",
                format!(
                    "{} V must exceed cell_min_voltage_v ({} V)",
                    self.cell_max_voltage_v, self.cell_min_voltage_v
                ),
            );
        }
        let f = self.min_voltage_fraction_of_ocv;
        if !(f.is_finite() && (0.0..1.0).contains(&f)) {
            return bad(
                "min_voltage_fraction_of_ocv",
                format!("{f} must be in [0, 1)"),
            );
        }
        fraction("soc_min", self.soc_min)?;
        fraction("soc_max", self.soc_max)?;
        if self.soc_min >= self.soc_max {
            return bad(
                "soc_min",
                format!("{} must be below soc_max ({})", self.soc_min, self.soc_max),
            );
        }
        positive("mass_kg", self.mass_kg)?;
        if !(self.cost_usd.is_finite() && self.cost_usd >= 0.0) {
            return bad(
                "cost_usd",
                format!("{} must be finite and not negative", self.cost_usd),
            );
        }
        Ok(())
    }
}

/// Refuses a value that is not finite and positive.
fn positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::param(
            COMPONENT,
            field,
            format!("{v} must be finite and positive"),
        ))
    }
}

/// Refuses a value outside [0, 1].
fn fraction(field: &str, v: f64) -> Result<()> {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(Error::param(
            COMPONENT,
            field,
            format!("{v} must be a fraction in [0, 1]"),
        ))
    }
}

/// One RC branch scaled to the pack, with the factor its voltage needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PackBranch {
    /// Pack polarization resistance (Ω): cell × Ns / Np.
    pub(crate) resistance_ohm: f64,
    /// Time constant (s), the cell's.
    pub(crate) time_constant_s: f64,
}

/// A battery pack ready to step: the parameters with every table scaled to the pack once.
#[derive(Debug, Clone)]
pub struct Battery {
    params: BatteryParams,
    /// Pack OCV against SOC (V).
    ocv: Table1,
    /// Pack R0 on discharge and on charge against SOC (Ω).
    r0_discharge: Table1,
    r0_charge: Table1,
    /// Both resistances when neither varies with SOC (the catalog's packs): the step's look-ups
    /// skipped, the same values.
    r0_constant: Option<(f64, f64)>,
    /// Pack RC branches; only the first `n_branches` are used.
    branches: [PackBranch; 2],
    n_branches: usize,
    /// Pack capacity (C).
    capacity_c: f64,
    /// Pack voltage limits (V).
    min_voltage_v: f64,
    max_voltage_v: f64,
    /// OCV integrated over charge across the SOC window (J), and over the whole SOC range.
    usable_energy_j: f64,
    total_energy_j: f64,
    /// The branches' decay `e^{−dt/τ}` over a step of [`DECAY_DT_S`], worked out once.
    decay: [f64; 2],
    decay_dt_s: f64,
}

/// The step whose branch decay a pack keeps worked out (s): the cycles' 0.1 s.
const DECAY_DT_S: f64 = 0.1;

impl Battery {
    /// Validates the parameters and builds the pack's tables.
    pub fn new(params: BatteryParams) -> Result<Self> {
        params.validate()?;
        let ns = f64::from(params.cells_in_series);
        let np = f64::from(params.cells_in_parallel);
        let r_scale = ns / np;
        let ocv = params.ocv_v.scaled("battery pack OCV", ns)?;
        let r0_discharge = params
            .r0_discharge_ohm
            .scaled("battery pack R0 (discharge)", r_scale)?;
        let r0_charge = params
            .r0_charge_ohm
            .as_ref()
            .unwrap_or(&params.r0_discharge_ohm)
            .scaled("battery pack R0 (charge)", r_scale)?;
        let mut branches = [PackBranch {
            resistance_ohm: 0.0,
            time_constant_s: 1.0,
        }; 2];
        for (slot, b) in branches.iter_mut().zip(&params.rc_branches) {
            *slot = PackBranch {
                resistance_ohm: b.resistance_ohm * r_scale,
                time_constant_s: b.time_constant_s,
            };
        }
        let capacity_c = params.cell_capacity_ah * np * C_PER_AH;
        let usable_energy_j =
            ocv_charge_integral(&ocv, params.soc_min, params.soc_max) * capacity_c;
        let total_energy_j = ocv_charge_integral(&ocv, 0.0, 1.0) * capacity_c;
        let decay = branches.map(|b| (-DECAY_DT_S / b.time_constant_s).exp());
        let constant = |t: &Table1| {
            let v = t.values();
            v.iter().all(|x| *x == v[0]).then_some(v[0])
        };
        let r0_constant = constant(&r0_discharge).zip(constant(&r0_charge));
        Ok(Self {
            decay,
            decay_dt_s: DECAY_DT_S,
            n_branches: params.model.rc_branches(),
            min_voltage_v: params.cell_min_voltage_v * ns,
            max_voltage_v: params.cell_max_voltage_v * ns,
            params,
            ocv,
            r0_discharge,
            r0_charge,
            r0_constant,
            branches,
            capacity_c,
            usable_energy_j,
            total_energy_j,
        })
    }

    /// The parameters the pack was built from.
    pub fn params(&self) -> &BatteryParams {
        &self.params
    }

    /// Equivalent circuit.
    pub fn model(&self) -> BatteryModel {
        self.params.model
    }

    /// Pack capacity (C), the `capacity_max` of Eq 43.
    pub fn capacity_c(&self) -> f64 {
        self.capacity_c
    }

    /// Pack capacity (Ah).
    pub fn capacity_ah(&self) -> f64 {
        self.capacity_c / C_PER_AH
    }

    /// Pack open-circuit voltage at a SOC (V), clamped to the table's ends.
    pub fn ocv_v(&self, soc: f64) -> f64 {
        self.ocv.at(soc)
    }

    /// Pack R0 on discharge at a SOC (Ω).
    pub fn r0_discharge_ohm(&self, soc: f64) -> f64 {
        self.r0_discharge.at(soc)
    }

    /// Pack R0 on charge at a SOC (Ω).
    pub fn r0_charge_ohm(&self, soc: f64) -> f64 {
        self.r0_charge.at(soc)
    }

    /// Pack polarization resistances and time constants, `(R_p (Ω), τ_p (s))` per branch.
    pub fn rc_branches(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.branches[..self.n_branches]
            .iter()
            .map(|b| (b.resistance_ohm, b.time_constant_s))
    }

    /// Pack terminal voltage limits `(min on discharge, max on charge)` (V).
    pub fn voltage_limits_v(&self) -> (f64, f64) {
        (self.min_voltage_v, self.max_voltage_v)
    }

    /// Usable SOC window `(min, max)` (fractions).
    pub fn soc_window(&self) -> (f64, f64) {
        (self.params.soc_min, self.params.soc_max)
    }

    /// Usable energy (J): the OCV integrated over the charge between the window's SOC limits,
    /// `Q · ∫ V_oc(s) ds` from `soc_min` to `soc_max` (exact for the piecewise-linear table).
    pub fn usable_energy_j(&self) -> f64 {
        self.usable_energy_j
    }

    /// Net energy (J) the pack gives from SOC `hi` down to `lo`: `Q · ∫ V_oc(s) ds`, what
    /// `∫ V_oc I dt` (Eq 13) adds up to over that charge, whatever the current.
    pub fn energy_between_j(&self, lo: f64, hi: f64) -> f64 {
        ocv_charge_integral(&self.ocv, lo, hi) * self.capacity_c
    }

    /// Total energy (J): the same integral over SOC 0-1.
    pub fn total_energy_j(&self) -> f64 {
        self.total_energy_j
    }

    /// Nominal pack voltage (V): total energy over capacity, the charge-weighted mean OCV.
    pub fn nominal_voltage_v(&self) -> f64 {
        self.total_energy_j / self.capacity_c
    }

    /// Pack mass (kg).
    pub fn mass_kg(&self) -> f64 {
        self.params.mass_kg
    }

    /// Pack manufacturing cost (USD).
    pub fn cost_usd(&self) -> f64 {
        self.params.cost_usd
    }
}

/// `∫ V(s) ds` from `a` to `b` of a piecewise-linear, end-clamped table, exact: the trapezoids of
/// the table's points inside `[a, b]` with the interpolated values at `a` and `b`.
fn ocv_charge_integral(t: &Table1, a: f64, b: f64) -> f64 {
    let pts = t.axis().points();
    let mut knots: Vec<f64> = vec![a];
    knots.extend(pts.iter().copied().filter(|&s| s > a && s < b));
    knots.push(b);
    knots
        .windows(2)
        .map(|w| 0.5 * (t.at(w[0]) + t.at(w[1])) * (w[1] - w[0]))
        .sum()
}
