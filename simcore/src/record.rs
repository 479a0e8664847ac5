//! What a job records and what a dependent inherits, for every powertrain: the sized quantities
//! as named knobs ([`Knob`], [`SizedValues`]) and one record per procedure run
//! ([`ProcedureRecord`]: fuel and electricity per part of the procedure, SOC at its start and end,
//! ranges and the utility factor where they apply).
//!
//! Report "Inheritance": a dependent takes its reference's sized values (engine power and mass for
//! the conventional tree; motor power, battery energy and power, battery mass and cost for the
//! electrified ones). A knob is one such value; a powertrain that has no component for a knob
//! refuses it ([`crate::vehicle::VehicleSpec::set_knob`]).

use std::fmt;

use serde::{Deserialize, Serialize};

/// A sized quantity: set by a reference's sizing, inherited by its dependents.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Knob {
    /// Engine peak power (kW).
    EnginePowerKw,
    /// Engine mass (kg).
    EngineMassKg,
    /// Traction machine peak power (kW).
    MotorPowerKw,
    /// Battery total energy (kWh).
    BatteryEnergyKwh,
    /// Battery pulse power (kW).
    BatteryPowerKw,
    /// Battery pack mass (kg).
    BatteryMassKg,
    /// Battery pack cost (USD).
    BatteryCostUsd,
}

impl Knob {
    /// Every knob, in the order of the digest and the export.
    pub const ALL: [Knob; 7] = [
        Knob::EnginePowerKw,
        Knob::EngineMassKg,
        Knob::MotorPowerKw,
        Knob::BatteryEnergyKwh,
        Knob::BatteryPowerKw,
        Knob::BatteryMassKg,
        Knob::BatteryCostUsd,
    ];

    /// Field and column name (`engine_power_kw`...).
    pub fn name(self) -> &'static str {
        match self {
            Knob::EnginePowerKw => "engine_power_kw",
            Knob::EngineMassKg => "engine_mass_kg",
            Knob::MotorPowerKw => "motor_power_kw",
            Knob::BatteryEnergyKwh => "battery_energy_kwh",
            Knob::BatteryPowerKw => "battery_power_kw",
            Knob::BatteryMassKg => "battery_mass_kg",
            Knob::BatteryCostUsd => "battery_cost_usd",
        }
    }
}

impl fmt::Display for Knob {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Values of the knobs a vehicle has (absent: the powertrain has no such component, or the value
/// was not sized). Serialised as one optional field per knob, so a conventional record reads
/// `{"engine_power_kw": .., "engine_mass_kg": ..}` as it always has.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SizedValues {
    /// Engine peak power (kW).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub engine_power_kw: Option<f64>,
    /// Engine mass (kg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub engine_mass_kg: Option<f64>,
    /// Traction machine peak power (kW).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor_power_kw: Option<f64>,
    /// Battery total energy (kWh).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub battery_energy_kwh: Option<f64>,
    /// Battery pulse power (kW).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub battery_power_kw: Option<f64>,
    /// Battery pack mass (kg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub battery_mass_kg: Option<f64>,
    /// Battery pack cost (USD).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub battery_cost_usd: Option<f64>,
}

impl SizedValues {
    fn slot(&mut self, k: Knob) -> &mut Option<f64> {
        match k {
            Knob::EnginePowerKw => &mut self.engine_power_kw,
            Knob::EngineMassKg => &mut self.engine_mass_kg,
            Knob::MotorPowerKw => &mut self.motor_power_kw,
            Knob::BatteryEnergyKwh => &mut self.battery_energy_kwh,
            Knob::BatteryPowerKw => &mut self.battery_power_kw,
            Knob::BatteryMassKg => &mut self.battery_mass_kg,
            Knob::BatteryCostUsd => &mut self.battery_cost_usd,
        }
    }

    /// The value of a knob, when present.
    pub fn get(&self, k: Knob) -> Option<f64> {
        let mut c = *self;
        *c.slot(k)
    }

    /// Sets a knob's value.
    pub fn set(&mut self, k: Knob, v: f64) {
        *self.slot(k) = Some(v);
    }

    /// The values present, in [`Knob::ALL`] order.
    pub fn iter(&self) -> impl Iterator<Item = (Knob, f64)> + '_ {
        Knob::ALL
            .into_iter()
            .filter_map(|k| self.get(k).map(|v| (k, v)))
    }

    /// The 64-bit words of the digest of the values present: each value's bits in [`Knob::ALL`]
    /// order (for a conventional vehicle: the engine power's, then the engine mass's).
    pub fn digest_words(&self) -> Vec<u64> {
        self.iter().map(|(_, v)| v.to_bits()).collect()
    }
}

/// The procedures a record can come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RecordKind {
    /// EPA two-cycle (FTP cold-corrected, HWFET, combined 55/45) of a vehicle without a battery
    /// to balance.
    TwoCycle,
    /// Charge-sustaining two-cycle (SAE J1711) of a hybrid or of a PHEV in CS.
    ChargeSustaining,
    /// Charge-depleting cycles of a PHEV, utility-factor weighted with its CS figures.
    ChargeDepleting,
    /// A BEV's SAE J1634 multi-cycle test from a full charge: consumption per cycle and combined,
    /// the combined range as `aer_mi`.
    MultiCycle,
    /// One hot UDDS.
    Udds,
    /// One hot HWFET.
    Hwfet,
    /// One hot US06.
    Us06,
}

impl RecordKind {
    /// Every kind, in export order.
    pub const ALL: [RecordKind; 7] = [
        RecordKind::TwoCycle,
        RecordKind::ChargeSustaining,
        RecordKind::ChargeDepleting,
        RecordKind::MultiCycle,
        RecordKind::Udds,
        RecordKind::Hwfet,
        RecordKind::Us06,
    ];

    /// Name, also the serde name and the export's column prefix.
    pub fn name(self) -> &'static str {
        match self {
            RecordKind::TwoCycle => "two_cycle",
            RecordKind::ChargeSustaining => "charge_sustaining",
            RecordKind::ChargeDepleting => "charge_depleting",
            RecordKind::MultiCycle => "multi_cycle",
            RecordKind::Udds => "udds",
            RecordKind::Hwfet => "hwfet",
            RecordKind::Us06 => "us06",
        }
    }
}

impl fmt::Display for RecordKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A figure per part of a procedure: city (FTP, or the UDDS part), highway (HWFET) and combined
/// (report Eq 3, 55/45). A single-cycle procedure fills `combined` only, with its cycle's figure.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Split {
    /// City part.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub city: Option<f64>,
    /// Highway part.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub highway: Option<f64>,
    /// Combined, or the single cycle's figure.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub combined: Option<f64>,
}

impl Split {
    /// City, highway and combined.
    pub fn of(city: f64, highway: f64, combined: f64) -> Self {
        Self {
            city: Some(city),
            highway: Some(highway),
            combined: Some(combined),
        }
    }

    /// A single cycle's figure.
    pub fn single(v: f64) -> Self {
        Self {
            combined: Some(v),
            ..Self::default()
        }
    }

    /// The parts in order (city, highway, combined) with their names.
    pub fn parts(&self) -> [(&'static str, Option<f64>); 3] {
        [
            ("city", self.city),
            ("highway", self.highway),
            ("combined", self.combined),
        ]
    }
}

/// The record of one procedure (report "Test Procedure and Energy Consumption Calculations").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProcedureRecord {
    /// The procedure.
    pub procedure: RecordKind,
    /// Fuel consumption (gal/100 mi; gasoline-equivalent for a fuel other than gasoline).
    pub fuel_gal_per_100mi: Split,
    /// Fuel economy (mpg).
    pub mpg: Split,
    /// CO2 from the fuel (g/mi).
    pub co2_g_per_mi: Split,
    /// Electricity from the battery, `∫ V_oc·I dt` per distance (Wh/mi; Eq 13).
    #[serde(default)]
    pub battery_wh_per_mi: Split,
    /// Electricity from the wall, with the battery's charging and the charger's efficiencies
    /// (Wh/mi; Eq 15).
    #[serde(default)]
    pub wall_wh_per_mi: Split,
    /// Battery SOC at the start of the procedure's counted cycles.
    #[serde(default)]
    pub soc_start: Option<f64>,
    /// Battery SOC at their end.
    #[serde(default)]
    pub soc_end: Option<f64>,
    /// All-electric range (mi), where it applies.
    #[serde(default)]
    pub aer_mi: Option<f64>,
    /// Utility factor of the charge-depleting range, where it applies.
    #[serde(default)]
    pub utility_factor: Option<f64>,
}

impl ProcedureRecord {
    /// A record of fuel figures only (a vehicle without a battery).
    pub fn fuel_only(procedure: RecordKind, gal_per_100mi: Split, mpg: Split, co2: Split) -> Self {
        Self {
            procedure,
            fuel_gal_per_100mi: gal_per_100mi,
            mpg,
            co2_g_per_mi: co2,
            battery_wh_per_mi: Split::default(),
            wall_wh_per_mi: Split::default(),
            soc_start: None,
            soc_end: None,
            aer_mi: None,
            utility_factor: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Knob, SizedValues, Split};

    #[test]
    fn sized_values_read_the_conventional_fields_and_digest_them_in_knob_order() {
        let v: SizedValues =
            serde_json::from_str(r#"{"engine_power_kw":101.5,"engine_mass_kg":109.0}"#).unwrap();
        assert_eq!(v.get(Knob::EnginePowerKw), Some(101.5));
        assert_eq!(v.get(Knob::EngineMassKg), Some(109.0));
        assert_eq!(v.get(Knob::BatteryEnergyKwh), None);
        assert_eq!(
            v.digest_words(),
            vec![101.5_f64.to_bits(), 109.0_f64.to_bits()]
        );
        // Absent knobs are not written, so the conventional form round-trips unchanged.
        assert_eq!(
            serde_json::to_string(&v).unwrap(),
            r#"{"engine_power_kw":101.5,"engine_mass_kg":109.0}"#
        );
        let mut h = v;
        h.set(Knob::BatteryEnergyKwh, 1.4);
        let names: Vec<_> = h.iter().map(|(k, _)| k.name()).collect();
        assert_eq!(
            names,
            ["engine_power_kw", "engine_mass_kg", "battery_energy_kwh"]
        );
        // Knob names are the serde names.
        for k in Knob::ALL {
            assert_eq!(serde_json::to_string(&k).unwrap(), format!("\"{k}\""));
        }
    }

    #[test]
    fn a_split_names_its_parts() {
        let s = Split::of(1.0, 2.0, 1.45);
        assert_eq!(
            s.parts(),
            [
                ("city", Some(1.0)),
                ("highway", Some(2.0)),
                ("combined", Some(1.45))
            ]
        );
        assert_eq!(Split::single(3.0).parts()[2], ("combined", Some(3.0)));
        assert_eq!(Split::single(3.0).city, None);
    }
}
