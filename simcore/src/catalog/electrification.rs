//! Electrification catalog: electric-machine map sources and types (Table 68), peak-efficiency
//! scaling and continuous/peak torque ratios (Tables 69-70), the machine weight regression, the fixed
//! BISG and micro-HEV machine powers, usable battery SOC windows, and the fuel-cell system and
//! hydrogen storage assumptions.
//!
//! Values are kept as the report prints them, in constants and fields whose names carry the printed
//! unit (`_pct`, `_kw`, `_kg_per_kw`, `_kwh_per_kg`, `_mi`); the functions return SI (fractions, W,
//! kg, J/kg, m). The table copies in `data/catalog/` (t68-t70) are checked against these values by the
//! tests; provenance in `data/catalog/PROVENANCE_ELECTRIFICATION.md`.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::units::M_PER_MILE;

/// Joules per kilowatt-hour.
const J_PER_KWH: f64 = 3.6e6;

/// The fleet a value applies to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Fleet {
    /// Light-duty vehicles.
    LightDuty,
    /// Heavy-duty pickups and vans.
    Hdpuv,
}

impl Fleet {
    /// Key (`light_duty`, `hdpuv`).
    pub fn name(self) -> &'static str {
        match self {
            Self::LightDuty => "light_duty",
            Self::Hdpuv => "hdpuv",
        }
    }
}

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
// Table 68: electric machine map sources and types.

/// An electric-machine efficiency map of Table 68 (the maps themselves are the report's Figure 194).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum EmMapId {
    /// EM1: Camry HEV machine (Burress et al., 2008).
    Em1,
    /// EM2: Sonata HEV machine (Olszewski, 2011).
    Em2,
    /// EM3: Camry HEV machine 2 (Burress et al., 2008).
    Em3,
    /// EM4: Chevrolet Bolt machine (Momen et al., 2016).
    Em4,
    /// EM5: BorgWarner machine (BorgWarner Inc., n.d.).
    Em5,
}

impl EmMapId {
    /// The identifier as printed (`EM1`...).
    pub fn label(self) -> &'static str {
        match self {
            Self::Em1 => "EM1",
            Self::Em2 => "EM2",
            Self::Em3 => "EM3",
            Self::Em4 => "EM4",
            Self::Em5 => "EM5",
        }
    }

    /// The map's type, from the list below Table 68.
    pub fn map_type(self) -> &'static EmMapType {
        let i = match self {
            Self::Em1 => 0,
            Self::Em2 => 1,
            Self::Em3 => 2,
            Self::Em4 => 3,
            Self::Em5 => 4,
        };
        &EM_MAP_TYPES[i]
    }
}

impl fmt::Display for EmMapId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.label())
    }
}

/// Kind of electric machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MachineType {
    /// Permanent-magnet machine (every map of Table 68).
    PermanentMagnet,
}

/// Speed class of a machine map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpeedClass {
    /// High-speed machine.
    High,
    /// Low-speed machine.
    Low,
}

/// What a machine map was meant for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EmApplication {
    /// Hybrid systems.
    HybridSystems,
    /// Full electric systems.
    FullElectricSystems,
}

/// One entry of the list below Table 68.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EmMapType {
    /// Map identifier.
    pub id: EmMapId,
    /// Machine type.
    pub machine_type: MachineType,
    /// Speed class.
    pub speed_class: SpeedClass,
    /// Intended application.
    pub application: EmApplication,
    /// The description as printed (with the OCR's `electic` corrected).
    pub description: &'static str,
}

/// The map types listed below Table 68, EM1-EM5 in order.
pub const EM_MAP_TYPES: [EmMapType; 5] = {
    use EmApplication::{FullElectricSystems as Full, HybridSystems as Hybrid};
    use MachineType::PermanentMagnet as Pm;
    use SpeedClass::{High, Low};
    [
        EmMapType {
            id: EmMapId::Em1,
            machine_type: Pm,
            speed_class: High,
            application: Hybrid,
            description: "Permanent magnet (high speed) for hybrid systems",
        },
        EmMapType {
            id: EmMapId::Em2,
            machine_type: Pm,
            speed_class: Low,
            application: Hybrid,
            description: "Permanent magnet (low speed) for hybrid systems",
        },
        EmMapType {
            id: EmMapId::Em3,
            machine_type: Pm,
            speed_class: High,
            application: Hybrid,
            description: "Permanent magnet (high speed) for hybrid systems",
        },
        EmMapType {
            id: EmMapId::Em4,
            machine_type: Pm,
            speed_class: Low,
            application: Full,
            description: "Permanent magnet (low speed) for full electric systems",
        },
        EmMapType {
            id: EmMapId::Em5,
            machine_type: Pm,
            speed_class: Low,
            application: Full,
            description: "Permanent magnet (low speed) for full electric systems",
        },
    ]
};

/// The map of one machine: identifier and the source as printed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EmMapRef {
    /// Map identifier.
    pub id: EmMapId,
    /// Source as printed (`EM1 – Camry HEV Electric Machine Data (Burress et al., 2008)`).
    pub source: &'static str,
}

/// One row of Table 68: the machine maps of a group of powertrains.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EmMapSource {
    /// The powertrain type as printed.
    pub label: &'static str,
    /// The fleet the row is restricted to; `None` when the row names no fleet.
    pub fleet: Option<Fleet>,
    /// The powertrains the row covers.
    pub powertrains: &'static [ElectrifiedPowertrain],
    /// Motor 1 (traction motor) with its inverter.
    pub motor1: EmMapRef,
    /// Motor 2 (motor/generator) with its inverter, for two-machine powertrains.
    pub motor2: Option<EmMapRef>,
}

const CAMRY_EM1: &str = "EM1 – Camry HEV Electric Machine Data (Burress et al., 2008)";
const SONATA_EM2: &str = "EM2 – Sonata HEV Electric Machine Data (Olszewski, 2011)";

/// Table 68, row by row. The report gives no map for parallel PHEVs, nor for split HEVs or EREVs
/// in the HDPUV fleet (which has none).
pub const EM_MAP_SOURCES: [EmMapSource; 6] = {
    use ElectrifiedPowertrain as P;
    [
        EmMapSource {
            label: "Micro 12-V HEV, BISG",
            fleet: None,
            powertrains: &[P::Micro, P::MildBisg],
            motor1: EmMapRef {
                id: EmMapId::Em1,
                source: "EM1 – Camry HEV Electric Machine Data (Buress, 2012)",
            },
            motor2: None,
        },
        EmMapSource {
            label: "Parallel HEV",
            fleet: None,
            powertrains: &[P::ParallelHev],
            motor1: EmMapRef {
                id: EmMapId::Em2,
                source: SONATA_EM2,
            },
            motor2: None,
        },
        EmMapSource {
            label: "Split HEV and Blended PHEV",
            fleet: None,
            powertrains: &[P::SplitHev, P::SplitPhev],
            motor1: EmMapRef {
                id: EmMapId::Em1,
                source: CAMRY_EM1,
            },
            motor2: Some(EmMapRef {
                id: EmMapId::Em3,
                source: "EM3 – Camry HEV Electric Machine 2 Data (Burress et al., 2008)",
            }),
        },
        EmMapSource {
            label: "EREV PHEV",
            fleet: None,
            powertrains: &[P::Erev],
            motor1: EmMapRef {
                id: EmMapId::Em1,
                source: CAMRY_EM1,
            },
            motor2: Some(EmMapRef {
                id: EmMapId::Em2,
                source: SONATA_EM2,
            }),
        },
        EmMapSource {
            label: "Fuel Cell HEV & BEV (LDV)",
            fleet: Some(Fleet::LightDuty),
            powertrains: &[P::FuelCellHev, P::Bev],
            motor1: EmMapRef {
                id: EmMapId::Em4,
                source: "EM4 – Chevrolet Bolt Electric Machine Data (Momen et al., 2016)",
            },
            motor2: None,
        },
        EmMapSource {
            label: "Fuel Cell HEV & BEV (HDPUV)",
            fleet: Some(Fleet::Hdpuv),
            powertrains: &[P::FuelCellHev, P::Bev],
            motor1: EmMapRef {
                id: EmMapId::Em5,
                source: "EM5 – BorgWarner Electric Machine data (BorgWarner Inc., n.d.)",
            },
            motor2: None,
        },
    ]
};

/// The Table 68 row of a powertrain in a fleet.
pub fn em_map_source(fleet: Fleet, powertrain: ElectrifiedPowertrain) -> Result<&'static EmMapSource> {
    EM_MAP_SOURCES
        .iter()
        .find(|r| r.fleet.is_none_or(|f| f == fleet) && r.powertrains.contains(&powertrain))
        .ok_or_else(|| {
            not_listed(
                "electric machine map source (Table 68)",
                fleet,
                powertrain,
                EM_MAP_SOURCES.iter().map(|r| r.label),
            )
        })
}

// ---------------------------------------------------------------------------------------------
// Tables 69-70: peak efficiency scaling and continuous/peak torque ratios.

/// One row of Table 69 (light duty) or 70 (HDPUV): the peak efficiency machine maps are scaled to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EmPeakEfficiency {
    /// Fleet (Table 69: light duty, Table 70: HDPUV).
    pub fleet: Fleet,
    /// The powertrains as printed.
    pub label: &'static str,
    /// The powertrains the row covers.
    pub powertrains: &'static [ElectrifiedPowertrain],
    /// Peak efficiency after scaling (%).
    pub peak_efficiency_pct: f64,
}

/// Tables 69 (first three rows) and 70 (last three), row by row.
pub const EM_PEAK_EFFICIENCY: [EmPeakEfficiency; 6] = {
    use ElectrifiedPowertrain as P;
    use Fleet::{Hdpuv, LightDuty};
    [
        EmPeakEfficiency {
            fleet: LightDuty,
            label: "Micro-HEV, Mild Hybrid BISG, Split HEV, Par HEV",
            powertrains: &[P::Micro, P::MildBisg, P::SplitHev, P::ParallelHev],
            peak_efficiency_pct: 96.0,
        },
        EmPeakEfficiency {
            fleet: LightDuty,
            label: "Split PHEV20, EREV PHEV50, Par PHEV20, Par PHEV50",
            powertrains: &[P::SplitPhev, P::Erev, P::ParallelPhev],
            peak_efficiency_pct: 96.0,
        },
        EmPeakEfficiency {
            fleet: LightDuty,
            label: "BEV and FCEV",
            powertrains: &[P::Bev, P::FuelCellHev],
            peak_efficiency_pct: 98.0,
        },
        EmPeakEfficiency {
            fleet: Hdpuv,
            label: "Micro-HEV, Mild Hybrid BISG",
            powertrains: &[P::Micro, P::MildBisg],
            peak_efficiency_pct: 93.0,
        },
        EmPeakEfficiency {
            fleet: Hdpuv,
            label: "Parallel HEV & PHEV",
            powertrains: &[P::ParallelHev, P::ParallelPhev],
            peak_efficiency_pct: 93.0,
        },
        EmPeakEfficiency {
            fleet: Hdpuv,
            label: "FC HEV & BEV",
            powertrains: &[P::FuelCellHev, P::Bev],
            peak_efficiency_pct: 93.0,
        },
    ]
};

/// Peak efficiency (fraction) a powertrain's machine maps are scaled to, Tables 69-70. The same for
/// both machines of a two-machine powertrain.
pub fn em_peak_efficiency(fleet: Fleet, powertrain: ElectrifiedPowertrain) -> Result<f64> {
    EM_PEAK_EFFICIENCY
        .iter()
        .find(|r| r.fleet == fleet && r.powertrains.contains(&powertrain))
        .map(|r| r.peak_efficiency_pct / 100.0)
        .ok_or_else(|| {
            not_listed(
                "electric machine peak efficiency (Tables 69-70)",
                fleet,
                powertrain,
                EM_PEAK_EFFICIENCY
                    .iter()
                    .filter(|r| r.fleet == fleet)
                    .map(|r| r.label),
            )
        })
}

/// One ratio from the lists after Tables 69 and 70: peak torque over continuous torque, constant
/// over speed (the continuous torque curve is the peak curve divided by it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EmTorqueRatio {
    /// Fleet (after Table 69: light duty, after Table 70: HDPUV).
    pub fleet: Fleet,
    /// The powertrains as in the seed table (`micro-HEV; mild hybrid BISG`).
    pub label: &'static str,
    /// The powertrains it covers.
    pub powertrains: &'static [ElectrifiedPowertrain],
    /// The machine it applies to; `None` for every machine of the powertrain.
    pub motor: Option<Motor>,
    /// Peak torque / continuous torque.
    pub peak_to_continuous_torque_ratio: f64,
}

/// The torque ratios after Tables 69 (first four) and 70 (last three). The light-duty list gives
/// none for parallel HEVs and PHEVs.
pub const EM_TORQUE_RATIOS: [EmTorqueRatio; 7] = {
    use ElectrifiedPowertrain as P;
    use Fleet::{Hdpuv, LightDuty};
    const SPLIT: &[ElectrifiedPowertrain] = &[P::SplitHev, P::SplitPhev, P::Erev];
    const SPLIT_LABEL: &str = "power-split HEV; blended PHEV; Voltec PHEV";
    [
        EmTorqueRatio {
            fleet: LightDuty,
            label: "micro-HEV; mild hybrid BISG",
            powertrains: &[P::Micro, P::MildBisg],
            motor: None,
            peak_to_continuous_torque_ratio: 2.0,
        },
        EmTorqueRatio {
            fleet: LightDuty,
            label: SPLIT_LABEL,
            powertrains: SPLIT,
            motor: Some(Motor::Motor1),
            peak_to_continuous_torque_ratio: 2.0,
        },
        EmTorqueRatio {
            fleet: LightDuty,
            label: SPLIT_LABEL,
            powertrains: SPLIT,
            motor: Some(Motor::Motor2),
            peak_to_continuous_torque_ratio: 1.5,
        },
        EmTorqueRatio {
            fleet: LightDuty,
            label: "BEV; fuel cell HEV",
            powertrains: &[P::Bev, P::FuelCellHev],
            motor: None,
            peak_to_continuous_torque_ratio: 1.0,
        },
        EmTorqueRatio {
            fleet: Hdpuv,
            label: "micro-HEV; mild hybrid BISG",
            powertrains: &[P::Micro, P::MildBisg],
            motor: None,
            peak_to_continuous_torque_ratio: 1.6,
        },
        EmTorqueRatio {
            fleet: Hdpuv,
            label: "parallel HEV; parallel PHEV",
            powertrains: &[P::ParallelHev, P::ParallelPhev],
            motor: None,
            peak_to_continuous_torque_ratio: 2.0,
        },
        EmTorqueRatio {
            fleet: Hdpuv,
            label: "BEV; FC HEV",
            powertrains: &[P::Bev, P::FuelCellHev],
            motor: None,
            peak_to_continuous_torque_ratio: 1.4,
        },
    ]
};

/// Peak-to-continuous torque ratio of one machine of a powertrain (lists after Tables 69-70).
pub fn peak_to_continuous_torque_ratio(
    fleet: Fleet,
    powertrain: ElectrifiedPowertrain,
    motor: Motor,
) -> Result<f64> {
    EM_TORQUE_RATIOS
        .iter()
        .find(|r| {
            r.fleet == fleet
                && r.powertrains.contains(&powertrain)
                && r.motor.is_none_or(|m| m == motor)
        })
        .map(|r| r.peak_to_continuous_torque_ratio)
        .ok_or_else(|| {
            let what = match motor {
                Motor::Motor1 => "peak/continuous torque ratio of motor 1 (Tables 69-70)",
                Motor::Motor2 => "peak/continuous torque ratio of motor 2 (Tables 69-70)",
            };
            let known = EM_TORQUE_RATIOS.iter().filter(|r| r.fleet == fleet);
            not_listed(what, fleet, powertrain, known.map(|r| r.label))
        })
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
        kind: format!("{what} for the {} fleet", fleet.name()),
        name: powertrain.name().into(),
        known: format!("rows `{}`", rows.join("`, `")),
    }
}

#[cfg(test)]
#[path = "electrification_tests.rs"]
mod tests;
