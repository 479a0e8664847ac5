//! BatPaC battery packs (report "Battery Performance and Cost Model" and "BatPaC Lookup Tables"):
//! the power × energy lookup tables of pack cost, pack mass and cell capacity (Tables 25-37), read by
//! bilinear interpolation, with the pack designs behind them (Tables 16-22) and the fixed micro-HEV
//! battery (Tables 23-24) in [`pack`].
//!
//! The tables are copies of the report's, embedded from `data/catalog/` (provenance in
//! `data/catalog/PROVENANCE_ELECTRIFICATION.md`). They keep the report's units, which the names
//! carry (`power_kw`, `energy_kwh`, `cost_usd`, `mass_kg`, `capacity_ah`); [`BatpacTable::lookup_si`]
//! and [`BatpacPoint::capacity_c`] convert at the edge.
//!
//! ```text
//! vehicle class ──ClassGroup::of_class──┐
//!                                       ├─ PackKind::for_design ─ BatpacTable::new ─ lookup(P, E)
//! powertrain ──────────── PackDesign ───┘                                      └─ BatpacPoint
//! ```

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Embeds a file of `simcore/data/catalog/` as `(file name, text)`. The path is relative to this
/// source file, so it holds wherever the crate is built from; it is the one place that names the
/// data directory for this module and [`pack`].
macro_rules! catalog_file {
    ($file:literal) => {
        (
            $file,
            include_str!(concat!("../../../data/catalog/", $file)),
        )
    };
}

pub mod pack;
mod sheet;

#[cfg(test)]
mod crosscheck;
#[cfg(test)]
mod tests;

pub use pack::{CellChemistry, MicroHevBattery, PackAssumptions};

use sheet::Sheet;

/// The pack design of a powertrain family: one BatPaC spreadsheet and one assumptions table
/// (Tables 16-22) each.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PackDesign {
    /// Mild hybrid BISG, 48 V class (Table 16).
    MildBisg,
    /// Full HEV, power-split or parallel (Table 17).
    FullHev,
    /// PHEV with 20 miles of all-electric range, power-split or parallel (Table 18).
    Phev20,
    /// PHEV with 50 miles of all-electric range, Voltec EREV or parallel (Table 19).
    Phev50,
    /// BEV with 150, 200 or 250 miles of range (Table 20).
    Bev150To250,
    /// BEV with 300 miles of range (Table 21).
    Bev300,
    /// BEV with 400 miles of range (Table 22).
    Bev400,
}

impl PackDesign {
    /// Every design, in table order.
    pub const ALL: [PackDesign; 7] = [
        Self::MildBisg,
        Self::FullHev,
        Self::Phev20,
        Self::Phev50,
        Self::Bev150To250,
        Self::Bev300,
        Self::Bev400,
    ];

    /// Number of the report table that gives this design's pack assumptions (16-22).
    pub fn assumptions_table(self) -> u8 {
        match self {
            Self::MildBisg => 16,
            Self::FullHev => 17,
            Self::Phev20 => 18,
            Self::Phev50 => 19,
            Self::Bev150To250 => 20,
            Self::Bev300 => 21,
            Self::Bev400 => 22,
        }
    }

    /// Key (`mild_bisg`, `full_hev`, `phev20`...).
    pub fn name(self) -> &'static str {
        match self {
            Self::MildBisg => "mild_bisg",
            Self::FullHev => "full_hev",
            Self::Phev20 => "phev20",
            Self::Phev50 => "phev50",
            Self::Bev150To250 => "bev150_250",
            Self::Bev300 => "bev300",
            Self::Bev400 => "bev400",
        }
    }
}

impl fmt::Display for PackDesign {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The vehicle groups the BatPaC tables are split by (the columns of Tables 16-22).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClassGroup {
    /// Compact and midsize cars.
    CompactMidsize,
    /// Small SUV, midsize SUV and pickup.
    SuvPickup,
    /// Heavy-duty pickups and vans.
    Hdpuv,
}

impl ClassGroup {
    /// Every group, in column order.
    pub const ALL: [ClassGroup; 3] = [Self::CompactMidsize, Self::SuvPickup, Self::Hdpuv];

    /// The group of a light-duty class.
    pub fn of_class(class: super::classes::VehicleClass) -> Self {
        use super::classes::VehicleClass;
        match class {
            VehicleClass::Compact | VehicleClass::Midsize => Self::CompactMidsize,
            VehicleClass::SmallSuv | VehicleClass::MidsizeSuv | VehicleClass::Pickup => {
                Self::SuvPickup
            }
        }
    }

    /// The label of the group's column in Tables 16-22.
    pub fn table_label(self) -> &'static str {
        match self {
            Self::CompactMidsize => "Compact, Midsize",
            Self::SuvPickup => "Small SUV, Midsize SUV, Pickup",
            Self::Hdpuv => "HDPUVs",
        }
    }
}

/// One BatPaC lookup table of the report (Tables 25-37).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PackKind {
    /// Table 25: mild hybrid BISG, every class.
    MildBisg,
    /// Table 26: full HEV, compact and midsize.
    FullHevCompactMidsize,
    /// Table 27: full HEV, SUVs, pickups and HDPUVs.
    FullHevSuvPickup,
    /// Table 28: PHEV20, compact and midsize.
    Phev20CompactMidsize,
    /// Table 29: PHEV20, SUVs, pickups and HDPUVs.
    Phev20SuvPickup,
    /// Table 30: PHEV50, compact and midsize.
    Phev50CompactMidsize,
    /// Table 31: PHEV50, SUVs, pickups and HDPUVs.
    Phev50SuvPickup,
    /// Table 32: BEV200-250, compact and midsize (also used for BEV150, the design of Table 20).
    Bev200To250CompactMidsize,
    /// Table 33: BEV150-250, SUVs and pickups (the text says HDPUVs too).
    Bev150To250SuvPickup,
    /// Table 34: BEV300, compact and midsize. Printed identical to the first five energy columns of
    /// Table 33; kept as printed.
    Bev300CompactMidsize,
    /// Table 35: BEV300, SUVs, pickups and HDPUVs. Part of its cell-capacity sub-table is rebuilt
    /// from damaged text; [`BatpacTable::note`] says which cells.
    Bev300SuvPickup,
    /// Table 36: BEV400, compact and midsize.
    Bev400CompactMidsize,
    /// Table 37: BEV400, SUVs and pickups (the text says HDPUVs too).
    Bev400SuvPickup,
}

impl PackKind {
    /// Every table, in report order.
    pub const ALL: [PackKind; 13] = [
        Self::MildBisg,
        Self::FullHevCompactMidsize,
        Self::FullHevSuvPickup,
        Self::Phev20CompactMidsize,
        Self::Phev20SuvPickup,
        Self::Phev50CompactMidsize,
        Self::Phev50SuvPickup,
        Self::Bev200To250CompactMidsize,
        Self::Bev150To250SuvPickup,
        Self::Bev300CompactMidsize,
        Self::Bev300SuvPickup,
        Self::Bev400CompactMidsize,
        Self::Bev400SuvPickup,
    ];

    /// The report's table number (25-37).
    pub fn table_number(self) -> u8 {
        match self {
            Self::MildBisg => 25,
            Self::FullHevCompactMidsize => 26,
            Self::FullHevSuvPickup => 27,
            Self::Phev20CompactMidsize => 28,
            Self::Phev20SuvPickup => 29,
            Self::Phev50CompactMidsize => 30,
            Self::Phev50SuvPickup => 31,
            Self::Bev200To250CompactMidsize => 32,
            Self::Bev150To250SuvPickup => 33,
            Self::Bev300CompactMidsize => 34,
            Self::Bev300SuvPickup => 35,
            Self::Bev400CompactMidsize => 36,
            Self::Bev400SuvPickup => 37,
        }
    }

    /// Key (`mild_bisg`, `full_hev_compact_midsize`...), also the serde name.
    pub fn name(self) -> &'static str {
        match self {
            Self::MildBisg => "mild_bisg",
            Self::FullHevCompactMidsize => "full_hev_compact_midsize",
            Self::FullHevSuvPickup => "full_hev_suv_pickup",
            Self::Phev20CompactMidsize => "phev20_compact_midsize",
            Self::Phev20SuvPickup => "phev20_suv_pickup",
            Self::Phev50CompactMidsize => "phev50_compact_midsize",
            Self::Phev50SuvPickup => "phev50_suv_pickup",
            Self::Bev200To250CompactMidsize => "bev200_to250_compact_midsize",
            Self::Bev150To250SuvPickup => "bev150_to250_suv_pickup",
            Self::Bev300CompactMidsize => "bev300_compact_midsize",
            Self::Bev300SuvPickup => "bev300_suv_pickup",
            Self::Bev400CompactMidsize => "bev400_compact_midsize",
            Self::Bev400SuvPickup => "bev400_suv_pickup",
        }
    }

    /// The pack design whose assumptions (Tables 16-22) produced this table.
    pub fn design(self) -> PackDesign {
        match self {
            Self::MildBisg => PackDesign::MildBisg,
            Self::FullHevCompactMidsize | Self::FullHevSuvPickup => PackDesign::FullHev,
            Self::Phev20CompactMidsize | Self::Phev20SuvPickup => PackDesign::Phev20,
            Self::Phev50CompactMidsize | Self::Phev50SuvPickup => PackDesign::Phev50,
            Self::Bev200To250CompactMidsize | Self::Bev150To250SuvPickup => PackDesign::Bev150To250,
            Self::Bev300CompactMidsize | Self::Bev300SuvPickup => PackDesign::Bev300,
            Self::Bev400CompactMidsize | Self::Bev400SuvPickup => PackDesign::Bev400,
        }
    }

    /// The table for a design and vehicle group. The mild-BISG table serves every group; HDPUVs use
    /// the SUV/pickup tables, as the report's text says for each of them.
    pub fn for_design(design: PackDesign, group: ClassGroup) -> Self {
        let car = group == ClassGroup::CompactMidsize;
        match (design, car) {
            (PackDesign::MildBisg, _) => Self::MildBisg,
            (PackDesign::FullHev, true) => Self::FullHevCompactMidsize,
            (PackDesign::FullHev, false) => Self::FullHevSuvPickup,
            (PackDesign::Phev20, true) => Self::Phev20CompactMidsize,
            (PackDesign::Phev20, false) => Self::Phev20SuvPickup,
            (PackDesign::Phev50, true) => Self::Phev50CompactMidsize,
            (PackDesign::Phev50, false) => Self::Phev50SuvPickup,
            (PackDesign::Bev150To250, true) => Self::Bev200To250CompactMidsize,
            (PackDesign::Bev150To250, false) => Self::Bev150To250SuvPickup,
            (PackDesign::Bev300, true) => Self::Bev300CompactMidsize,
            (PackDesign::Bev300, false) => Self::Bev300SuvPickup,
            (PackDesign::Bev400, true) => Self::Bev400CompactMidsize,
            (PackDesign::Bev400, false) => Self::Bev400SuvPickup,
        }
    }

    /// The embedded copy of the table: `(file name, CSV text)`.
    pub fn csv(self) -> (&'static str, &'static str) {
        match self {
            Self::MildBisg => catalog_file!("t25_batpac_lookup_mild_bisg.csv"),
            Self::FullHevCompactMidsize => {
                catalog_file!("t26_batpac_lookup_full_hev_compact_midsize.csv")
            }
            Self::FullHevSuvPickup => {
                catalog_file!("t27_batpac_lookup_full_hev_suv_pickup_hdpuv.csv")
            }
            Self::Phev20CompactMidsize => {
                catalog_file!("t28_batpac_lookup_phev20_compact_midsize.csv")
            }
            Self::Phev20SuvPickup => catalog_file!("t29_batpac_lookup_phev20_suv_pickup_hdpuv.csv"),
            Self::Phev50CompactMidsize => {
                catalog_file!("t30_batpac_lookup_phev50_compact_midsize.csv")
            }
            Self::Phev50SuvPickup => catalog_file!("t31_batpac_lookup_phev50_suv_pickup_hdpuv.csv"),
            Self::Bev200To250CompactMidsize => {
                catalog_file!("t32_batpac_lookup_bev200_250_compact_midsize.csv")
            }
            Self::Bev150To250SuvPickup => {
                catalog_file!("t33_batpac_lookup_bev150_250_suv_pickup.csv")
            }
            Self::Bev300CompactMidsize => {
                catalog_file!("t34_batpac_lookup_bev300_compact_midsize.csv")
            }
            Self::Bev300SuvPickup => catalog_file!("t35_batpac_lookup_bev300_suv_pickup_hdpuv.csv"),
            Self::Bev400CompactMidsize => {
                catalog_file!("t36_batpac_lookup_bev400_compact_midsize.csv")
            }
            Self::Bev400SuvPickup => catalog_file!("t37_batpac_lookup_bev400_suv_pickup.csv"),
        }
    }
}

impl fmt::Display for PackKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for PackKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s.trim())
            .ok_or_else(|| Error::UnknownName {
                kind: "BatPaC table".into(),
                name: s.into(),
                known: Self::ALL.map(|k| k.name()).join(", "),
            })
    }
}

/// One of the three quantities a BatPaC lookup table gives (its three sub-tables).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BatpacQuantity {
    /// Pack manufacturing cost (USD).
    CostUsd,
    /// Pack mass (kg).
    MassKg,
    /// Cell capacity (Ah).
    CapacityAh,
}

impl BatpacQuantity {
    /// The three quantities, in the report's sub-table order.
    pub const ALL: [BatpacQuantity; 3] = [Self::CostUsd, Self::MassKg, Self::CapacityAh];

    /// Position in [`BatpacQuantity::ALL`].
    fn slot(self) -> usize {
        match self {
            Self::CostUsd => 0,
            Self::MassKg => 1,
            Self::CapacityAh => 2,
        }
    }

    /// The CSV column holding the quantity.
    pub fn column(self) -> &'static str {
        match self {
            Self::CostUsd => "pack_cost_usd",
            Self::MassKg => "pack_mass_kg",
            Self::CapacityAh => "cell_capacity_ah",
        }
    }
}

/// What a BatPaC table gives for one pack power and energy.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BatpacPoint {
    /// Pack manufacturing cost (USD).
    pub cost_usd: f64,
    /// Pack mass (kg).
    pub mass_kg: f64,
    /// Capacity of one cell (Ah); a pack's capacity multiplies it by the cells in parallel
    /// ([`PackAssumptions::pack_capacity_ah`]).
    pub capacity_ah: f64,
}

impl BatpacPoint {
    /// Cell capacity in coulombs (SI).
    pub fn capacity_c(&self) -> f64 {
        self.capacity_ah * 3600.0
    }
}

/// A BatPaC lookup table over its full power × energy grid, built once from its CSV. A blank cell of
/// the report (an infeasible or blank power/energy combination) is kept as absent, per quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct BatpacTable {
    kind: PackKind,
    /// Pack power axis (kW), strictly increasing.
    power_kw: Vec<f64>,
    /// Pack energy axis (kWh), strictly increasing.
    energy_kwh: Vec<f64>,
    /// Values per quantity (in [`BatpacQuantity::ALL`] order), row-major over power
    /// (`[i_power * n_energy + i_energy]`).
    values: [Vec<Option<f64>>; 3],
    /// The CSV's `note` per grid point (empty when none).
    notes: Vec<String>,
}

impl BatpacTable {
    /// Builds the embedded table of `kind`.
    pub fn new(kind: PackKind) -> Result<Self> {
        let (file, text) = kind.csv();
        Self::from_csv(kind, file, text)
    }

    /// Builds a table from CSV text in the seed-table layout (columns `pack_power_kw`,
    /// `pack_energy_kwh`, `pack_cost_usd`, `pack_mass_kg`, `cell_capacity_ah`, optional `note`; one
    /// row per grid point, every point of the power × energy grid once; an empty value is absent).
    /// `file` names the source in errors; `kind` says which report table it stands for.
    pub fn from_csv(kind: PackKind, file: &str, text: &str) -> Result<Self> {
        let sheet = Sheet::parse(file, text)?;
        let (c_power, c_energy) = (sheet.col("pack_power_kw")?, sheet.col("pack_energy_kwh")?);
        let c_values = [
            sheet.col(BatpacQuantity::CostUsd.column())?,
            sheet.col(BatpacQuantity::MassKg.column())?,
            sheet.col(BatpacQuantity::CapacityAh.column())?,
        ];
        let c_note = sheet.col("note").ok();
        let mut points = Vec::with_capacity(sheet.len());
        for row in 0..sheet.len() {
            let power = sheet.positive(row, c_power)?;
            let energy = sheet.positive(row, c_energy)?;
            points.push((power, energy));
        }
        let power_kw = axis(&sheet, points.iter().map(|p| p.0), "pack_power_kw")?;
        let energy_kwh = axis(&sheet, points.iter().map(|p| p.1), "pack_energy_kwh")?;
        let n = power_kw.len() * energy_kwh.len();
        if sheet.len() != n {
            return Err(sheet.error(
                sheet.len() + 1,
                format!(
                    "{} rows, but the {} × {} power × energy grid has {n} points",
                    sheet.len(),
                    power_kw.len(),
                    energy_kwh.len()
                ),
            ));
        }
        let mut values = [vec![None; n], vec![None; n], vec![None; n]];
        let mut notes = vec![String::new(); n];
        let mut seen = vec![false; n];
        for (row, &(power, energy)) in points.iter().enumerate() {
            // The axes were built from these very values, so both searches find them.
            let i = power_kw.partition_point(|&p| p < power);
            let j = energy_kwh.partition_point(|&e| e < energy);
            let k = i * energy_kwh.len() + j;
            if std::mem::replace(&mut seen[k], true) {
                return Err(sheet.error(
                    row + 2,
                    format!("grid point ({power} kW, {energy} kWh) appears twice"),
                ));
            }
            for (slot, &c) in values.iter_mut().zip(&c_values) {
                slot[k] = sheet.optional_positive(row, c)?;
            }
            if let Some(c) = c_note {
                notes[k] = sheet.cell(row, c).to_string();
            }
        }
        Ok(Self {
            kind,
            power_kw,
            energy_kwh,
            values,
            notes,
        })
    }

    /// Which report table this is.
    pub fn kind(&self) -> PackKind {
        self.kind
    }

    /// The pack power axis (kW).
    pub fn power_axis_kw(&self) -> &[f64] {
        &self.power_kw
    }

    /// The pack energy axis (kWh).
    pub fn energy_axis_kwh(&self) -> &[f64] {
        &self.energy_kwh
    }

    /// The value printed at grid point (`i_power`, `i_energy`), `None` where the report leaves it
    /// blank or the indices are outside the grid.
    pub fn grid_value(&self, q: BatpacQuantity, i_power: usize, i_energy: usize) -> Option<f64> {
        let k = self.index(i_power, i_energy)?;
        self.values[q.slot()][k]
    }

    /// The seed table's note on a grid point (e.g. how a Table 35 capacity was read), if any.
    pub fn note(&self, i_power: usize, i_energy: usize) -> Option<&str> {
        let k = self.index(i_power, i_energy)?;
        Some(self.notes[k].as_str()).filter(|s| !s.is_empty())
    }

    /// Cost, mass and cell capacity at a pack power (kW) and energy (kWh), by bilinear interpolation
    /// over the grid; exact at grid points. Fails when the point is outside the grid or a grid point
    /// it depends on is blank (see [`BatpacTable::lookup_quantity`]).
    pub fn lookup(&self, power_kw: f64, energy_kwh: f64) -> Result<BatpacPoint> {
        Ok(BatpacPoint {
            cost_usd: self.lookup_quantity(BatpacQuantity::CostUsd, power_kw, energy_kwh)?,
            mass_kg: self.lookup_quantity(BatpacQuantity::MassKg, power_kw, energy_kwh)?,
            capacity_ah: self.lookup_quantity(BatpacQuantity::CapacityAh, power_kw, energy_kwh)?,
        })
    }

    /// [`BatpacTable::lookup`] with the pack power in W and energy in J.
    pub fn lookup_si(&self, power_w: f64, energy_j: f64) -> Result<BatpacPoint> {
        self.lookup(power_w / 1e3, energy_j / 3.6e6)
    }

    /// One quantity at a pack power (kW) and energy (kWh), bilinear over the enclosing grid cell.
    /// The grid points it needs are those with a non-zero weight: all four corners inside a cell,
    /// two on a grid line, one at a grid point. Fails, naming the table, the quantity, the point and
    /// the valid ranges, when the point is outside the grid (or not finite) or one of those grid
    /// points is blank.
    pub fn lookup_quantity(
        &self,
        q: BatpacQuantity,
        power_kw: f64,
        energy_kwh: f64,
    ) -> Result<f64> {
        let (p, e) = (&self.power_kw, &self.energy_kwh);
        let inside = |axis: &[f64], x: f64| x >= axis[0] && x <= axis[axis.len() - 1];
        if !(inside(p, power_kw) && inside(e, energy_kwh)) {
            return Err(self.error(
                q,
                format!(
                    "({power_kw} kW, {energy_kwh} kWh) is outside the grid ({})",
                    self.ranges()
                ),
            ));
        }
        let (i, fp) = bracket(p, power_kw);
        let (j, fe) = bracket(e, energy_kwh);
        let mut sum = 0.0;
        let mut blank = Vec::new();
        for (a, wa) in [(i, 1.0 - fp), (i + 1, fp)] {
            for (b, wb) in [(j, 1.0 - fe), (j + 1, fe)] {
                let w = wa * wb;
                if w == 0.0 {
                    continue;
                }
                match self.values[q.slot()][a * e.len() + b] {
                    Some(z) => sum += w * z,
                    None => blank.push(format!("({} kW, {} kWh)", p[a], e[b])),
                }
            }
        }
        if blank.is_empty() {
            return Ok(sum);
        }
        let rows: Vec<String> = [i, i + 1]
            .iter()
            .filter_map(|&a| {
                self.present_energy_span(q, a)
                    .map(|(lo, hi)| format!("at {} kW: {lo}-{hi} kWh", p[a]))
            })
            .collect();
        Err(self.error(
            q,
            format!(
                "({power_kw} kW, {energy_kwh} kWh) needs grid point(s) {} that the report leaves \
                 blank (infeasible); the grid spans {}, and the quantity is given {}",
                blank.join(", "),
                self.ranges(),
                if rows.is_empty() {
                    "nowhere at those powers".to_string()
                } else {
                    rows.join(", ")
                }
            ),
        ))
    }

    fn index(&self, i_power: usize, i_energy: usize) -> Option<usize> {
        (i_power < self.power_kw.len() && i_energy < self.energy_kwh.len())
            .then(|| i_power * self.energy_kwh.len() + i_energy)
    }

    /// Lowest and highest energy (kWh) with a value of `q` at power row `i_power`.
    fn present_energy_span(&self, q: BatpacQuantity, i_power: usize) -> Option<(f64, f64)> {
        let n = self.energy_kwh.len();
        let row = &self.values[q.slot()][i_power * n..(i_power + 1) * n];
        let first = row.iter().position(Option::is_some)?;
        let last = row.iter().rposition(Option::is_some)?;
        Some((self.energy_kwh[first], self.energy_kwh[last]))
    }

    fn ranges(&self) -> String {
        let (p, e) = (&self.power_kw, &self.energy_kwh);
        format!(
            "power {}-{} kW, energy {}-{} kWh",
            p[0],
            p[p.len() - 1],
            e[0],
            e[e.len() - 1]
        )
    }

    fn error(&self, q: BatpacQuantity, reason: String) -> Error {
        let component = format!("BatPaC Table {} ({})", self.kind.table_number(), self.kind);
        Error::param(&component, q.column(), reason)
    }
}

/// The sorted distinct values of one axis column; at least two are needed.
fn axis(sheet: &Sheet, values: impl Iterator<Item = f64>, column: &str) -> Result<Vec<f64>> {
    let mut v: Vec<f64> = values.collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    if v.len() < 2 {
        return Err(sheet.error(
            1,
            format!(
                "column `{column}` needs at least 2 distinct values, got {}",
                v.len()
            ),
        ));
    }
    Ok(v)
}

/// Lower cell index `i` and fraction `f` in [0, 1] of `x` on `axis`, for `axis[0] <= x <= last`.
/// `f` is exactly 0 at `axis[i]`, and exactly 1 at the last point, so grid values come back exact.
fn bracket(axis: &[f64], x: f64) -> (usize, f64) {
    let i = (axis.partition_point(|&v| v <= x).max(1) - 1).min(axis.len() - 2);
    (i, (x - axis[i]) / (axis[i + 1] - axis[i]))
}
