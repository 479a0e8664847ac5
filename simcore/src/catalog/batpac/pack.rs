//! Pack designs behind the BatPaC tables (Tables 16-22: cells, modules, electrode thickness limit,
//! production volumes, nominal voltage) and the fixed micro-HEV battery (Tables 23-24).

use std::fmt;

use serde::{Deserialize, Serialize};

use super::sheet::Sheet;
use super::{ClassGroup, PackDesign};
use crate::catalog::classes::{Performance, VehicleClass};
use crate::error::Result;

/// Cell chemistry (cathode-anode pair and cell variant) of a pack design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CellChemistry {
    /// Lithium iron phosphate with graphite (`LFP-G`), the mild-BISG pack.
    LfpG,
    /// NMC622 with graphite, power cell (`NMC622-G-Power`): full HEVs and PHEV20s.
    Nmc622GPower,
    /// NMC622 with graphite, energy cell (`NMC622-G-Energy`): PHEV50s and BEVs.
    Nmc622GEnergy,
}

impl CellChemistry {
    /// Every chemistry.
    pub const ALL: [CellChemistry; 3] = [Self::LfpG, Self::Nmc622GPower, Self::Nmc622GEnergy];

    /// The label printed in Tables 16-22.
    pub fn table_label(self) -> &'static str {
        match self {
            Self::LfpG => "LFP-G",
            Self::Nmc622GPower => "NMC622-G-Power",
            Self::Nmc622GEnergy => "NMC622-G-Energy",
        }
    }
}

impl fmt::Display for CellChemistry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.table_label())
    }
}

/// The BatPaC pack assumptions of one design and vehicle group (one column of Tables 16-22).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PackAssumptions {
    /// Design (which table).
    pub design: PackDesign,
    /// Vehicle group (which column).
    pub group: ClassGroup,
    /// Cell chemistry.
    pub cell_chemistry: CellChemistry,
    /// Cells per module.
    pub cells_per_module: u32,
    /// Cells in each parallel group of a module.
    pub cells_in_parallel: u32,
    /// Modules in a row.
    pub modules_in_row: u32,
    /// Rows of modules per pack.
    pub rows_of_modules_per_pack: u32,
    /// Modules per pack.
    pub modules_per_pack: u32,
    /// Modules in parallel.
    pub modules_in_parallel: u32,
    /// Cells per pack, as printed. For the full-HEV SUV/pickup/HDPUV pack (Table 17) the report
    /// prints 60 cells per module and 2 modules, yet 60 cells per pack; the 239 V nominal voltage
    /// fits 60 cells in series, so this is the count used.
    pub cells_per_pack: u32,
    /// Maximum positive electrode thickness (µm).
    pub max_positive_electrode_thickness_um: f64,
    /// Packs produced per year (the BatPaC production volume).
    pub batteries_produced_per_year: u32,
    /// Capacity of the cell plant (GWh per year).
    pub cell_plant_capacity_gwh: f64,
    /// Nominal pack voltage (V).
    pub nominal_pack_voltage_v: f64,
}

impl PackAssumptions {
    /// The assumptions of a design for a vehicle group, read from the embedded Table 16-22 copy.
    pub fn get(design: PackDesign, group: ClassGroup) -> Result<Self> {
        let (file, text) = Self::csv(design);
        let s = Sheet::parse(file, text)?;
        let row = s.find(&[s.col("vehicle_class_group")?], &[group.table_label()])?;
        let count = |column: &str| s.count(row, s.col(column)?);
        let positive = |column: &str| s.positive(row, s.col(column)?);
        let chemistry_col = s.col("cell_chemistry")?;
        let label = s.cell(row, chemistry_col);
        let cell_chemistry = CellChemistry::ALL
            .into_iter()
            .find(|c| c.table_label() == label)
            .ok_or_else(|| {
                s.error(
                    row + 2,
                    format!(
                        "unknown cell chemistry `{label}` (known: {})",
                        CellChemistry::ALL.map(|c| c.table_label()).join(", ")
                    ),
                )
            })?;
        Ok(Self {
            design,
            group,
            cell_chemistry,
            cells_per_module: count("cells_per_module")?,
            cells_in_parallel: count("cells_in_parallel")?,
            modules_in_row: count("modules_in_row")?,
            rows_of_modules_per_pack: count("rows_of_modules_per_pack")?,
            modules_per_pack: count("modules_per_pack")?,
            modules_in_parallel: count("modules_in_parallel")?,
            cells_per_pack: count("cells_per_pack")?,
            max_positive_electrode_thickness_um: positive("max_positive_electrode_thickness_um")?,
            batteries_produced_per_year: count("batteries_produced_per_year")?,
            cell_plant_capacity_gwh: positive("cell_plant_capacity_gwh")?,
            nominal_pack_voltage_v: positive("nominal_pack_voltage_v")?,
        })
    }

    /// The embedded copy of a design's assumptions table: `(file name, CSV text)`.
    pub fn csv(design: PackDesign) -> (&'static str, &'static str) {
        match design {
            PackDesign::MildBisg => catalog_file!("t16_batpac_pack_assumptions_mild_bisg.csv"),
            PackDesign::FullHev => catalog_file!("t17_batpac_pack_assumptions_full_hev.csv"),
            PackDesign::Phev20 => catalog_file!("t18_batpac_pack_assumptions_phev20.csv"),
            PackDesign::Phev50 => catalog_file!("t19_batpac_pack_assumptions_phev50.csv"),
            PackDesign::Bev150To250 => {
                catalog_file!("t20_batpac_pack_assumptions_bev150_200_250.csv")
            }
            PackDesign::Bev300 => catalog_file!("t21_batpac_pack_assumptions_bev300.csv"),
            PackDesign::Bev400 => catalog_file!("t22_batpac_pack_assumptions_bev400.csv"),
        }
    }

    /// Maximum positive electrode thickness (m).
    pub fn max_positive_electrode_thickness_m(&self) -> f64 {
        self.max_positive_electrode_thickness_um * 1e-6
    }

    /// Cells connected in parallel across the pack (per parallel group × modules in parallel).
    pub fn cells_in_parallel_per_pack(&self) -> u32 {
        self.cells_in_parallel * self.modules_in_parallel
    }

    /// Pack capacity (Ah) from a BatPaC cell capacity: the cell's times the cells in parallel. With
    /// the nominal voltage it gives back the table's energy to within 1 % at every grid point.
    pub fn pack_capacity_ah(&self, cell_capacity_ah: f64) -> f64 {
        cell_capacity_ah * f64::from(self.cells_in_parallel_per_pack())
    }
}

/// The micro-HEV 12 V battery of one class and performance category: a fixed cost (Table 23) and
/// mass (Table 24), not a BatPaC look-up.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MicroHevBattery {
    /// Vehicle class.
    pub class: VehicleClass,
    /// Performance category.
    pub performance: Performance,
    /// Battery cost (USD, Table 23).
    pub cost_usd: f64,
    /// Battery mass with a gasoline engine (kg, Table 24).
    pub mass_gasoline_kg: f64,
    /// Battery mass with a diesel engine (kg, Table 24).
    pub mass_diesel_kg: f64,
}

impl MicroHevBattery {
    /// The battery of a class and performance category.
    pub fn get(class: VehicleClass, performance: Performance) -> Result<Self> {
        let keys = [class.table_label(), performance.table_label()];
        let (file, text) = Self::cost_csv();
        let cost = Sheet::parse(file, text)?;
        let key_cols = [
            cost.col("vehicle_class")?,
            cost.col("performance_category")?,
        ];
        let row = cost.find(&key_cols, &keys)?;
        let cost_usd = cost.positive(row, cost.col("battery_cost_usd")?)?;
        let (file, text) = Self::mass_csv();
        let mass = Sheet::parse(file, text)?;
        let key_cols = [
            mass.col("vehicle_class")?,
            mass.col("performance_category")?,
        ];
        let row = mass.find(&key_cols, &keys)?;
        Ok(Self {
            class,
            performance,
            cost_usd,
            mass_gasoline_kg: mass.positive(row, mass.col("battery_mass_gasoline_kg")?)?,
            mass_diesel_kg: mass.positive(row, mass.col("battery_mass_diesel_kg")?)?,
        })
    }

    /// The embedded copy of Table 23: `(file name, CSV text)`.
    pub fn cost_csv() -> (&'static str, &'static str) {
        catalog_file!("t23_micro_hev_battery_cost.csv")
    }

    /// The embedded copy of Table 24: `(file name, CSV text)`.
    pub fn mass_csv() -> (&'static str, &'static str) {
        catalog_file!("t24_micro_hev_battery_mass.csv")
    }
}
