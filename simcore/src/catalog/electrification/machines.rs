//! Electric machines: the efficiency map sources and types of Table 68, the peak efficiency the maps
//! are scaled to (Tables 69-70) and the constant peak/continuous torque ratios listed after them.

use std::fmt;

use serde::{Deserialize, Serialize};

use super::{not_listed, ElectrifiedPowertrain, Fleet, Motor};
use crate::error::Result;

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

const fn map_type(
    id: EmMapId,
    speed_class: SpeedClass,
    application: EmApplication,
    description: &'static str,
) -> EmMapType {
    EmMapType {
        id,
        machine_type: MachineType::PermanentMagnet,
        speed_class,
        application,
        description,
    }
}

/// The map types listed below Table 68, EM1-EM5 in order.
pub const EM_MAP_TYPES: [EmMapType; 5] = {
    use EmApplication::{FullElectricSystems as Full, HybridSystems as Hybrid};
    use EmMapId::{Em1, Em2, Em3, Em4, Em5};
    use SpeedClass::{High, Low};
    const PM_HIGH_HYBRID: &str = "Permanent magnet (high speed) for hybrid systems";
    const PM_LOW_HYBRID: &str = "Permanent magnet (low speed) for hybrid systems";
    const PM_LOW_FULL: &str = "Permanent magnet (low speed) for full electric systems";
    [
        map_type(Em1, High, Hybrid, PM_HIGH_HYBRID),
        map_type(Em2, Low, Hybrid, PM_LOW_HYBRID),
        map_type(Em3, High, Hybrid, PM_HIGH_HYBRID),
        map_type(Em4, Low, Full, PM_LOW_FULL),
        map_type(Em5, Low, Full, PM_LOW_FULL),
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

const fn map_ref(id: EmMapId, source: &'static str) -> EmMapRef {
    EmMapRef { id, source }
}

const CAMRY_EM1: &str = "EM1 – Camry HEV Electric Machine Data (Burress et al., 2008)";
const SONATA_EM2: &str = "EM2 – Sonata HEV Electric Machine Data (Olszewski, 2011)";

/// Table 68, row by row. Rows that name no fleet apply to both; the report gives no map for
/// parallel PHEVs. Citations are kept as printed (`Buress, 2012` is probably Burress).
pub const EM_MAP_SOURCES: [EmMapSource; 6] = {
    use ElectrifiedPowertrain as P;
    [
        EmMapSource {
            label: "Micro 12-V HEV, BISG",
            fleet: None,
            powertrains: &[P::Micro, P::MildBisg],
            motor1: map_ref(
                EmMapId::Em1,
                "EM1 – Camry HEV Electric Machine Data (Buress, 2012)",
            ),
            motor2: None,
        },
        EmMapSource {
            label: "Parallel HEV",
            fleet: None,
            powertrains: &[P::ParallelHev],
            motor1: map_ref(EmMapId::Em2, SONATA_EM2),
            motor2: None,
        },
        EmMapSource {
            label: "Split HEV and Blended PHEV",
            fleet: None,
            powertrains: &[P::SplitHev, P::SplitPhev],
            motor1: map_ref(EmMapId::Em1, CAMRY_EM1),
            motor2: Some(map_ref(
                EmMapId::Em3,
                "EM3 – Camry HEV Electric Machine 2 Data (Burress et al., 2008)",
            )),
        },
        EmMapSource {
            label: "EREV PHEV",
            fleet: None,
            powertrains: &[P::Erev],
            motor1: map_ref(EmMapId::Em1, CAMRY_EM1),
            motor2: Some(map_ref(EmMapId::Em2, SONATA_EM2)),
        },
        EmMapSource {
            label: "Fuel Cell HEV & BEV (LDV)",
            fleet: Some(Fleet::LightDuty),
            powertrains: &[P::FuelCellHev, P::Bev],
            motor1: map_ref(
                EmMapId::Em4,
                "EM4 – Chevrolet Bolt Electric Machine Data (Momen et al., 2016)",
            ),
            motor2: None,
        },
        EmMapSource {
            label: "Fuel Cell HEV & BEV (HDPUV)",
            fleet: Some(Fleet::Hdpuv),
            powertrains: &[P::FuelCellHev, P::Bev],
            motor1: map_ref(
                EmMapId::Em5,
                "EM5 – BorgWarner Electric Machine data (BorgWarner Inc., n.d.)",
            ),
            motor2: None,
        },
    ]
};

/// The Table 68 row of a powertrain in a fleet.
pub fn em_map_source(
    fleet: Fleet,
    powertrain: ElectrifiedPowertrain,
) -> Result<&'static EmMapSource> {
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

const fn efficiency(
    fleet: Fleet,
    label: &'static str,
    powertrains: &'static [ElectrifiedPowertrain],
    peak_efficiency_pct: f64,
) -> EmPeakEfficiency {
    EmPeakEfficiency {
        fleet,
        label,
        powertrains,
        peak_efficiency_pct,
    }
}

/// Tables 69 (first three rows) and 70 (last three), row by row.
pub const EM_PEAK_EFFICIENCY: [EmPeakEfficiency; 6] = {
    use ElectrifiedPowertrain as P;
    use Fleet::{Hdpuv, LightDuty};
    const LDV_HEV: &str = "Micro-HEV, Mild Hybrid BISG, Split HEV, Par HEV";
    const LDV_PHEV: &str = "Split PHEV20, EREV PHEV50, Par PHEV20, Par PHEV50";
    [
        efficiency(
            LightDuty,
            LDV_HEV,
            &[P::Micro, P::MildBisg, P::SplitHev, P::ParallelHev],
            96.0,
        ),
        efficiency(
            LightDuty,
            LDV_PHEV,
            &[P::SplitPhev, P::Erev, P::ParallelPhev],
            96.0,
        ),
        efficiency(LightDuty, "BEV and FCEV", &[P::Bev, P::FuelCellHev], 98.0),
        efficiency(
            Hdpuv,
            "Micro-HEV, Mild Hybrid BISG",
            &[P::Micro, P::MildBisg],
            93.0,
        ),
        efficiency(
            Hdpuv,
            "Parallel HEV & PHEV",
            &[P::ParallelHev, P::ParallelPhev],
            93.0,
        ),
        efficiency(Hdpuv, "FC HEV & BEV", &[P::FuelCellHev, P::Bev], 93.0),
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

const fn ratio(
    fleet: Fleet,
    label: &'static str,
    powertrains: &'static [ElectrifiedPowertrain],
    motor: Option<Motor>,
    peak_to_continuous_torque_ratio: f64,
) -> EmTorqueRatio {
    EmTorqueRatio {
        fleet,
        label,
        powertrains,
        motor,
        peak_to_continuous_torque_ratio,
    }
}

/// The torque ratios after Tables 69 (first four) and 70 (last three). The light-duty list gives
/// none for parallel HEVs and PHEVs.
pub const EM_TORQUE_RATIOS: [EmTorqueRatio; 7] = {
    use ElectrifiedPowertrain as P;
    use Fleet::{Hdpuv, LightDuty};
    use Motor::{Motor1, Motor2};
    const MICRO_MILD: &str = "micro-HEV; mild hybrid BISG";
    const MICRO: &[ElectrifiedPowertrain] = &[P::Micro, P::MildBisg];
    const SPLIT_LABEL: &str = "power-split HEV; blended PHEV; Voltec PHEV";
    const SPLIT: &[ElectrifiedPowertrain] = &[P::SplitHev, P::SplitPhev, P::Erev];
    const PARALLEL: &[ElectrifiedPowertrain] = &[P::ParallelHev, P::ParallelPhev];
    const ELECTRIC: &[ElectrifiedPowertrain] = &[P::Bev, P::FuelCellHev];
    [
        ratio(LightDuty, MICRO_MILD, MICRO, None, 2.0),
        ratio(LightDuty, SPLIT_LABEL, SPLIT, Some(Motor1), 2.0),
        ratio(LightDuty, SPLIT_LABEL, SPLIT, Some(Motor2), 1.5),
        ratio(LightDuty, "BEV; fuel cell HEV", ELECTRIC, None, 1.0),
        ratio(Hdpuv, MICRO_MILD, MICRO, None, 1.6),
        ratio(Hdpuv, "parallel HEV; parallel PHEV", PARALLEL, None, 2.0),
        ratio(Hdpuv, "BEV; FC HEV", ELECTRIC, None, 1.4),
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
