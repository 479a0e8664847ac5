//! The components of a battery-electric vehicle file (`[powertrain] kind = "bev"`): one traction
//! machine (Table 68's EM4, the Bolt's, at 98 % peak with continuous torque equal to peak, Table 69
//! and the list after it), a single reduction (Tables 57-58's final drive behind a one-speed
//! gear) and a BatPaC BEV pack
//! (Tables 20-22, 32-37). There is no engine and no gearbox: a file that gives one is refused
//! naming it.
//!
//! ```toml
//! [powertrain]
//! kind = "bev"
//! range_mi = 300
//! motor_power_kw = 150.0
//! battery_energy_kwh = 80.0
//! battery_power_kw = 180.0
//! ```

use serde::{Deserialize, Serialize};

use crate::catalog::batpac::PackDesign;
use crate::catalog::electrification::{ElectrifiedPowertrain, Fleet, Motor};
use crate::components::battery::BatteryParams;
use crate::components::electric_machine::{CatalogContext, ElectricMachineParams};
use crate::error::{Error, Result};

/// The ranges of the report's light-duty tree (mi; `ldv_bev_aer_values`).
pub const BEV_RANGES_MI: [u32; 5] = [150, 200, 250, 300, 400];

/// The components of a battery-electric vehicle. The machine and the battery are the catalog's at
/// the sized values (`motor_power_kw`, `battery_energy_kwh`, `battery_power_kw`, by default
/// [`BevSpec::defaults`]), or given in full (`[powertrain.machine]`, `[powertrain.battery]`).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BevSpec {
    /// The range design (mi): 150, 200, 250, 300 or 400; it picks the BatPaC pack design.
    pub range_mi: u32,
    /// Machine peak power (kW).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor_power_kw: Option<f64>,
    /// Battery total energy (kWh).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub battery_energy_kwh: Option<f64>,
    /// Battery rated power (kW).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub battery_power_kw: Option<f64>,
    /// Battery pack mass (kg) instead of the BatPaC look-up's (what a dependent inherits).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub battery_mass_kg: Option<f64>,
    /// Battery pack cost (USD) instead of the BatPaC look-up's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub battery_cost_usd: Option<f64>,
    /// Overall reduction ratio, machine to wheels; default Table 57's single-gear final drive
    /// behind the one-speed gear that puts the machine's maximum speed at 105 mph
    /// (`vehicle::build_bev`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub final_drive: Option<f64>,
    /// Efficiency of the battery while charging (Eq 19 `η_ess`); default 0.99.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub battery_charge_efficiency: Option<f64>,
    /// Average efficiency of the charger (Eq 19 `η_charger`); default 0.88.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub charger_efficiency: Option<f64>,
    /// The machine in full, instead of the catalog's EM4 at `motor_power_kw`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub machine: Option<ElectricMachineParams>,
    /// The battery in full, instead of the BatPaC pack.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub battery: Option<BatteryParams>,
}

/// A BEV's machine and battery before sizing (kW, kWh, kW).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BevDefaults {
    /// Machine peak power (kW).
    pub motor_power_kw: f64,
    /// Battery total energy (kWh).
    pub battery_energy_kwh: f64,
    /// Battery rated power (kW).
    pub battery_power_kw: f64,
}

/// Default charging efficiencies of the report's Eq 15 and 19: battery 0.99, charger 0.88.
pub const BATTERY_CHARGE_EFFICIENCY: f64 = 0.99;
/// See [`BATTERY_CHARGE_EFFICIENCY`].
pub const CHARGER_EFFICIENCY: f64 = 0.88;

impl BevSpec {
    /// A catalog variant of range `range_mi`, every value the catalog's (sized later).
    pub fn of_range(range_mi: u32) -> Self {
        Self {
            range_mi,
            motor_power_kw: None,
            battery_energy_kwh: None,
            battery_power_kw: None,
            battery_mass_kg: None,
            battery_cost_usd: None,
            final_drive: None,
            battery_charge_efficiency: None,
            charger_efficiency: None,
            machine: None,
            battery: None,
        }
    }

    /// The values of a file that gives none, where sizing starts: a 150 kW machine (the Bolt's
    /// EM4 at its own power), a pack of 0.28 kWh per mile of range over the 90 % window, at 1.2
    /// times the machine's power (inside the BatPaC grids of Tables 32-37).
    pub fn defaults(&self) -> BevDefaults {
        let motor = self.motor_power_kw.unwrap_or(150.0);
        BevDefaults {
            motor_power_kw: motor,
            battery_energy_kwh: self
                .battery_energy_kwh
                .unwrap_or(0.28 * f64::from(self.range_mi) / 0.9),
            battery_power_kw: self.battery_power_kw.unwrap_or(1.2 * motor),
        }
    }

    /// The BatPaC pack design of the range (Tables 20-22).
    pub fn pack_design(&self) -> PackDesign {
        match self.range_mi {
            r if r <= 250 => PackDesign::Bev150To250,
            300 => PackDesign::Bev300,
            _ => PackDesign::Bev400,
        }
    }

    /// The machine: the one given in full, or the catalog's (Table 68's light-duty BEV map, EM4)
    /// at `power_kw`.
    pub fn machine_params(&self, power_kw: f64) -> Result<ElectricMachineParams> {
        Ok(match &self.machine {
            Some(m) => m.clone(),
            None => ElectricMachineParams {
                map: crate::catalog::electrification::em_map_source(
                    Fleet::LightDuty,
                    ElectrifiedPowertrain::Bev,
                )?
                .motor1
                .id,
                power_kw,
                peak_efficiency_pct: None,
                peak_to_continuous_torque_ratio: None,
                heat_time_constant_s: None,
                inertia_kgm2: None,
                regen: None,
            },
        })
    }

    /// Eq 19's charging efficiencies: battery and charger.
    pub fn charge_efficiencies(&self) -> (f64, f64) {
        (
            self.battery_charge_efficiency
                .unwrap_or(BATTERY_CHARGE_EFFICIENCY),
            self.charger_efficiency.unwrap_or(CHARGER_EFFICIENCY),
        )
    }
}

/// The catalog context of a light-duty BEV's machine (Table 69: 98 %; ratio 1 after it).
pub fn bev_machine_context() -> CatalogContext {
    CatalogContext {
        fleet: Fleet::LightDuty,
        powertrain: ElectrifiedPowertrain::Bev,
        motor: Motor::Motor1,
    }
}

/// Checks a BEV's fields; `bad(field, reason)` makes the error naming the field as the file
/// writes it.
pub fn check_bev(p: &BevSpec, bad: &dyn Fn(&str, String) -> Error) -> Result<()> {
    if !BEV_RANGES_MI.contains(&p.range_mi) {
        return Err(bad(
            "range_mi",
            format!(
                "{} is not a range of the report's tree (150, 200, 250, 300 or 400)",
                p.range_mi
            ),
        ));
    }
    let within = |field: &str, v: Option<f64>, lo: f64, hi: f64| -> Result<()> {
        match v {
            Some(x) if !(x.is_finite() && x >= lo && x <= hi) => Err(bad(
                field,
                format!("{x} is outside the valid range [{lo}, {hi}]"),
            )),
            _ => Ok(()),
        }
    };
    within("motor_power_kw", p.motor_power_kw, 10.0, 800.0)?;
    within("battery_energy_kwh", p.battery_energy_kwh, 5.0, 400.0)?;
    within("battery_power_kw", p.battery_power_kw, 10.0, 1000.0)?;
    within("battery_mass_kg", p.battery_mass_kg, 10.0, 4000.0)?;
    within("battery_cost_usd", p.battery_cost_usd, 1.0, 1e6)?;
    within("final_drive", p.final_drive, 1.5, 20.0)?;
    within(
        "battery_charge_efficiency",
        p.battery_charge_efficiency,
        0.5,
        1.0,
    )?;
    within("charger_efficiency", p.charger_efficiency, 0.5, 1.0)?;
    let component = |section: &str, e: Error| match e {
        Error::Param { field, reason, .. } => bad(&format!("{section}.{field}"), reason),
        other => bad(section, other.to_string()),
    };
    if let Some(m) = &p.machine {
        if p.motor_power_kw.is_some() {
            return Err(bad(
                "motor_power_kw",
                "give it or `[powertrain.machine]` (with its own `power_kw`), not both".into(),
            ));
        }
        m.resolve(Some(bev_machine_context()))
            .and_then(|r| r.validate())
            .map_err(|e| component("machine", e))?;
    }
    if let Some(b) = &p.battery {
        for (name, given) in [
            ("battery_energy_kwh", p.battery_energy_kwh.is_some()),
            ("battery_power_kw", p.battery_power_kw.is_some()),
            ("battery_mass_kg", p.battery_mass_kg.is_some()),
            ("battery_cost_usd", p.battery_cost_usd.is_some()),
        ] {
            if given {
                return Err(bad(
                    name,
                    "sizes the BatPaC pack: it does not apply with `[powertrain.battery]` given in full"
                        .into(),
                ));
            }
        }
        b.validate().map_err(|e| component("battery", e))?;
    }
    Ok(())
}
