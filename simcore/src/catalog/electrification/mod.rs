//! Electrification catalog: electric-machine map sources and types (Table 68), peak-efficiency
//! scaling and continuous/peak torque ratios (Tables 69-70), the machine weight regression, the fixed
//! BISG and micro-HEV machine powers, usable battery SOC windows, and the fuel-cell system and
//! hydrogen storage assumptions.
//!
//! Values are kept as the report prints them, in constants and fields whose names carry the printed
//! unit (`_pct`, `_kw`, `_kg_per_kw`, `_kwh_per_kg`, `_mi`); the functions return SI (fractions, W,
//! kg, J/kg, m). The table copies in `data/catalog/` (t68-t70) are checked against these values by the
//! tests; provenance in `data/catalog/PROVENANCE_ELECTRIFICATION.md`.
//!
//! Layout: this file holds the powertrain keys and the scalar assumptions; `machines` holds the
//! machine tables (68-70) and their look-ups, re-exported here; `tests` checks both.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::units::M_PER_MILE;

mod machines;
#[cfg(test)]
mod tests;

pub use super::levels::Fleet;
pub use machines::{
    em_map_source, em_peak_efficiency, peak_to_continuous_torque_ratio, EmApplication, EmMapId,
    EmMapRef, EmMapSource, EmMapType, EmPeakEfficiency, EmTorqueRatio, MachineType, SpeedClass,
    EM_MAP_SOURCES, EM_MAP_TYPES, EM_PEAK_EFFICIENCY, EM_TORQUE_RATIOS,
};

/// Joules per kilowatt-hour.
const J_PER_KWH: f64 = 3.6e6;

/// The electrified powertrains the report's electrification tables distinguish.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ElectrifiedPowertrain {
    /// Micro-HEV: 12 V stop-start machine, no regenerative braking.
    Micro,
    /// Mild hybrid with a belt-integrated starter generator (BISG).
    MildBisg,
    /// Power-split full HEV.
    SplitHev,
    /// Parallel (pre-transmission) full HEV.
    ParallelHev,
    /// Power-split (blended) PHEV, PHEV20.
    SplitPhev,
    /// Parallel PHEV, PHEV20 or PHEV50.
    ParallelPhev,
    /// Voltec extended-range PHEV, PHEV50.
    Erev,
    /// Fuel-cell hybrid.
    FuelCellHev,
    /// Battery electric vehicle.
    Bev,
}

impl ElectrifiedPowertrain {
    /// Every powertrain.
    pub const ALL: [ElectrifiedPowertrain; 9] = [
        Self::Micro,
        Self::MildBisg,
        Self::SplitHev,
        Self::ParallelHev,
        Self::SplitPhev,
        Self::ParallelPhev,
        Self::Erev,
        Self::FuelCellHev,
        Self::Bev,
    ];

    /// Key (`micro`, `mild_bisg`, `split_hev`...), also the serde name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Micro => "micro",
            Self::MildBisg => "mild_bisg",
            Self::SplitHev => "split_hev",
            Self::ParallelHev => "parallel_hev",
            Self::SplitPhev => "split_phev",
            Self::ParallelPhev => "parallel_phev",
            Self::Erev => "erev",
            Self::FuelCellHev => "fuel_cell_hev",
            Self::Bev => "bev",
        }
    }
}

impl fmt::Display for ElectrifiedPowertrain {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ElectrifiedPowertrain {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == s.trim())
            .ok_or_else(|| Error::UnknownName {
                kind: "electrified powertrain".into(),
                name: s.into(),
                known: Self::ALL.map(|p| p.name()).join(", "),
            })
    }
}

/// Which electric machine of a powertrain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Motor {
    /// Motor 1, the traction motor.
    Motor1,
    /// Motor 2, the motor/generator of two-machine powertrains.
    Motor2,
}

// ---------------------------------------------------------------------------------------------
// Machine mass and fixed machine powers.

/// Slope of the electric-machine weight regression (kg per kW of peak output power), report
/// "Electric Drive System Weight Determination" (the generalized EV regression of Figure 138).
pub const EM_WEIGHT_SLOPE_KG_PER_KW: f64 = 0.0639176;
/// Intercept of the electric-machine weight regression (kg), same section.
pub const EM_WEIGHT_INTERCEPT_KG: f64 = 46.0497;

/// Electric machine mass with its controller (kg) for a peak output power (W):
/// `0.0639176 · P(kW) + 46.0497`.
pub fn em_mass_kg(peak_power_w: f64) -> f64 {
    EM_WEIGHT_SLOPE_KG_PER_KW * (peak_power_w / 1e3) + EM_WEIGHT_INTERCEPT_KG
}

/// Peak power of the BISG machine (kW), report "Electric Machines".
pub const BISG_EM_PEAK_POWER_KW: f64 = 10.0;
/// Peak power of the micro-HEV 12 V machine (kW), report "Electric Machines"; it has no regenerative
/// braking.
pub const MICRO_12V_EM_PEAK_POWER_KW: f64 = 5.0;

/// The machine peak power (W) fixed by the report for micro-HEVs (5 kW) and BISG mild hybrids
/// (10 kW); `None` for the powertrains whose machines are sized.
pub fn fixed_em_peak_power_w(powertrain: ElectrifiedPowertrain) -> Option<f64> {
    match powertrain {
        ElectrifiedPowertrain::Micro => Some(MICRO_12V_EM_PEAK_POWER_KW * 1e3),
        ElectrifiedPowertrain::MildBisg => Some(BISG_EM_PEAK_POWER_KW * 1e3),
        _ => None,
    }
}

// ---------------------------------------------------------------------------------------------
// Energy storage system: usable SOC windows.

/// Usable SOC range of micro and mild HEV batteries (%), report "Energy Storage System".
pub const USABLE_SOC_WINDOW_MICRO_MILD_PCT: f64 = 10.0;
/// Usable SOC range of full HEV batteries (%), same section.
pub const USABLE_SOC_WINDOW_FULL_HEV_PCT: f64 = 20.0;
/// Usable SOC range of PHEV batteries (%), same section.
pub const USABLE_SOC_WINDOW_PHEV_PCT: f64 = 70.0;
/// Usable SOC range of BEV batteries (%), same section.
pub const USABLE_SOC_WINDOW_BEV_PCT: f64 = 90.0;

/// Usable SOC window (fraction of the pack's energy) of a powertrain's battery. The report gives
/// none for the fuel-cell hybrid's battery.
pub fn usable_soc_window(powertrain: ElectrifiedPowertrain) -> Result<f64> {
    use ElectrifiedPowertrain as P;
    let pct = match powertrain {
        P::Micro | P::MildBisg => USABLE_SOC_WINDOW_MICRO_MILD_PCT,
        P::SplitHev | P::ParallelHev => USABLE_SOC_WINDOW_FULL_HEV_PCT,
        P::SplitPhev | P::ParallelPhev | P::Erev => USABLE_SOC_WINDOW_PHEV_PCT,
        P::Bev => USABLE_SOC_WINDOW_BEV_PCT,
        P::FuelCellHev => {
            return Err(Error::UnknownName {
                kind: "usable SOC window (report \"Energy Storage System\")".into(),
                name: powertrain.name().into(),
                known: "micro, mild_bisg (10 %), split_hev, parallel_hev (20 %), split_phev, \
                        parallel_phev, erev (70 %), bev (90 %)"
                    .into(),
            })
        }
    };
    Ok(pct / 100.0)
}

// ---------------------------------------------------------------------------------------------
// Fuel cell system and hydrogen storage.

/// Fuel cell system power density (W per kg of system), report "Fuel Cell System" (status values of
/// DOE Hydrogen and Fuel Cells Program Record #20005).
pub const FUEL_CELL_SPECIFIC_POWER_W_PER_KG: f64 = 860.0;
/// Fuel cell system peak efficiency (%), same record.
pub const FUEL_CELL_PEAK_EFFICIENCY_PCT: f64 = 64.0;

/// Fuel cell system mass (kg) for a rated power (W), at 860 W/kg.
pub fn fuel_cell_system_mass_kg(power_w: f64) -> f64 {
    power_w / FUEL_CELL_SPECIFIC_POWER_W_PER_KG
}

/// Fuel cell system peak efficiency (fraction).
pub fn fuel_cell_peak_efficiency() -> f64 {
    FUEL_CELL_PEAK_EFFICIENCY_PCT / 100.0
}

/// Hydrogen stored per kg of light-duty storage system (kg H2 / kg), a high-pressure tank, report
/// "Fuel Cell System". The report also phrases it as "0.044 kg per kg usable H2 fuel mass"; only the
/// H2-per-system reading gives a plausible tank (4.4 % by weight, the DOE's usual figure of merit).
pub const H2_STORAGE_SPECIFIC_WEIGHT_LDV_KG_H2_PER_KG: f64 = 0.044;
/// Energy stored per kg of HDPUV hydrogen storage system (kWh/kg), same section.
pub const H2_STORAGE_SPECIFIC_ENERGY_HDPUV_KWH_PER_KG: f64 = 1.7;

/// Hydrogen storage system of a fleet, as the report specifies it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum HydrogenStorage {
    /// Light duty: usable hydrogen mass per kg of storage system (kg/kg).
    MassFraction {
        /// kg of H2 per kg of system.
        kg_h2_per_kg: f64,
    },
    /// HDPUV: stored hydrogen energy per kg of storage system.
    SpecificEnergy {
        /// kWh per kg of system.
        kwh_per_kg: f64,
    },
}

impl HydrogenStorage {
    /// The storage of a fleet.
    pub fn of(fleet: Fleet) -> Self {
        match fleet {
            Fleet::LightDuty => Self::MassFraction {
                kg_h2_per_kg: H2_STORAGE_SPECIFIC_WEIGHT_LDV_KG_H2_PER_KG,
            },
            Fleet::Hdpuv => Self::SpecificEnergy {
                kwh_per_kg: H2_STORAGE_SPECIFIC_ENERGY_HDPUV_KWH_PER_KG,
            },
        }
    }

    /// Storage system mass (kg) holding `h2_kg` of usable hydrogen. The HDPUV figure is an energy
    /// density, so it needs the hydrogen heating value it is based on (`h2_heating_value_j_per_kg`;
    /// the report does not print one, DOE storage targets use the lower heating value, about
    /// 120 MJ/kg); the light-duty figure ignores it.
    pub fn system_mass_kg(&self, h2_kg: f64, h2_heating_value_j_per_kg: f64) -> f64 {
        match *self {
            Self::MassFraction { kg_h2_per_kg } => h2_kg / kg_h2_per_kg,
            Self::SpecificEnergy { kwh_per_kg } => {
                h2_kg * h2_heating_value_j_per_kg / (kwh_per_kg * J_PER_KWH)
            }
        }
    }
}

/// Range the light-duty FCEV hydrogen storage is sized for (miles, combined UDDS + HWFET cycle on
/// adjusted energy values), report "Fuel Cell System".
pub const FCEV_RANGE_LDV_MI: f64 = 360.0;
/// Range the HDPUV FCEV hydrogen storage is sized for (miles, adjusted energy values), same section.
pub const FCEV_RANGE_HDPUV_MI: f64 = 300.0;

/// Range (m) a fleet's FCEV hydrogen storage is sized for.
pub fn fcev_range_m(fleet: Fleet) -> f64 {
    let mi = match fleet {
        Fleet::LightDuty => FCEV_RANGE_LDV_MI,
        Fleet::Hdpuv => FCEV_RANGE_HDPUV_MI,
    };
    mi * M_PER_MILE
}

/// The error of a look-up the report's table does not cover.
fn not_listed<'a>(
    what: &str,
    fleet: Fleet,
    powertrain: ElectrifiedPowertrain,
    rows: impl Iterator<Item = &'a str>,
) -> Error {
    let rows: Vec<&str> = rows.collect();
    Error::UnknownName {
        kind: format!("{what} for the {} fleet", fleet_name(fleet)),
        name: powertrain.name().into(),
        known: format!("rows `{}`", rows.join("`, `")),
    }
}

/// The fleet as named in errors.
fn fleet_name(fleet: Fleet) -> &'static str {
    match fleet {
        Fleet::LightDuty => "light-duty",
        Fleet::Hdpuv => "HDPUV",
    }
}
