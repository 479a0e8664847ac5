//! Test fuels a vehicle can be simulated on (`fuel = "..."` in the vehicle file): the report's IAV
//! test gasoline (Table 65, the default for rulemaking runs), EPA Tier 2 certification gasoline
//! (E0) and EPA Tier 3 certification gasoline (E10) for comparisons with measured vehicles, and the
//! SwRI diesel of the diesel maps.
//!
//! An engine map gives fuel mass for the fuel it was made on (the IAV gasoline, or the SwRI diesel).
//! On another fuel of the same kind the engine is taken to need the same fuel energy at each
//! operating point (same brake efficiency), so the fuel mass scales by `LHV_map / LHV_fuel`; the
//! volume then follows from the fuel's density and the CO2 from its carbon mass fraction. The
//! scaling is done once, on the map, when the vehicle is built ([`engine_on`]).
//!
//! Sources of the certification fuels' properties: 40 CFR 600.113-12(f) defines the three
//! properties that enter EPA fuel economy (specific gravity, carbon weight fraction, net heating
//! value); the values below are the analyses of one batch of each fuel by EPA's National Vehicle
//! and Fuel Emissions Laboratory (NVFEL Fuel Analysis Reports FTAG 25842, Tier 2 regular, and
//! FTAG 25206, Tier 3 regular E10 with 9.9 vol% ethanol, published with EPA's benchmarking test
//! package of the 2016 Honda 1.5 L L15B7 engine): density at 60 °F by ASTM D4052, carbon weight
//! fraction by ASTM D3343 (E0) or D5291 (E10), net heating value by ASTM D240 in Btu/lb
//! (1 Btu(IT)/lb = 2326 J/kg exactly). Specifications of both fuels: 40 CFR 1065.710 and 86.113.

use serde::{Deserialize, Serialize};

use crate::catalog::fuels;
use crate::components::engine::Engine;
use crate::components::engine_map::{
    EngineMap, FuelKind, DIESEL_DENSITY_KG_PER_M3, DIESEL_LHV_J_PER_KG, GASOLINE_DENSITY_KG_PER_M3,
    GASOLINE_LHV_J_PER_KG,
};
use crate::error::{Error, Result};

/// J/kg per Btu(IT)/lb.
const J_PER_KG_PER_BTU_PER_LB: f64 = 2326.0;
/// Molar mass of CO2 over that of carbon (44.009 / 12.011 g/mol).
const CO2_PER_C: f64 = 44.009 / 12.011;

/// A test fuel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TestFuel {
    /// The IAV test gasoline of the report (Table 65: 90.4 % hydrocarbon, 9.5 % ethanol by mass;
    /// 41.58 MJ/kg, 746.4 kg/m³): the fuel the light-duty gasoline maps were made on.
    IavGasoline,
    /// EPA Tier 2 certification gasoline, E0 (NVFEL FTAG 25842: 0.74227 g/cm³, carbon 0.8665,
    /// 18,443 Btu/lb).
    Tier2E0,
    /// EPA Tier 3 certification gasoline, E10 (NVFEL FTAG 25206: 0.74776 g/cm³, carbon 0.8267,
    /// 17,978 Btu/lb).
    Tier3E10,
    /// The SwRI diesel of the diesel maps (43.08 MJ/kg, 835 kg/m³, C12H23).
    Diesel,
}

impl TestFuel {
    /// Every fuel.
    pub const ALL: [TestFuel; 4] = [
        Self::IavGasoline,
        Self::Tier2E0,
        Self::Tier3E10,
        Self::Diesel,
    ];

    /// The name used in vehicle files.
    pub fn key(self) -> &'static str {
        match self {
            Self::IavGasoline => "iav_gasoline",
            Self::Tier2E0 => "tier2_e0",
            Self::Tier3E10 => "tier3_e10",
            Self::Diesel => "diesel",
        }
    }

    /// The fuel an engine map of kind `kind` was made on (the default test fuel).
    pub fn of_map(kind: FuelKind) -> Self {
        match kind {
            FuelKind::Gasoline => Self::IavGasoline,
            FuelKind::Diesel => Self::Diesel,
        }
    }

    /// The kind of engine that burns it.
    pub fn kind(self) -> FuelKind {
        match self {
            Self::Diesel => FuelKind::Diesel,
            _ => FuelKind::Gasoline,
        }
    }

    /// Density (kg/m³).
    pub fn density_kg_per_m3(self) -> f64 {
        match self {
            Self::IavGasoline => GASOLINE_DENSITY_KG_PER_M3,
            Self::Tier2E0 => 742.27,
            Self::Tier3E10 => 747.76,
            Self::Diesel => DIESEL_DENSITY_KG_PER_M3,
        }
    }

    /// Lower (net) heating value (J/kg).
    pub fn lhv_j_per_kg(self) -> f64 {
        match self {
            Self::IavGasoline => GASOLINE_LHV_J_PER_KG,
            Self::Tier2E0 => 18_443.0 * J_PER_KG_PER_BTU_PER_LB,
            Self::Tier3E10 => 17_978.0 * J_PER_KG_PER_BTU_PER_LB,
            Self::Diesel => DIESEL_LHV_J_PER_KG,
        }
    }

    /// Carbon mass fraction.
    pub fn carbon_mass_fraction(self) -> f64 {
        match self {
            Self::IavGasoline => fuels::carbon_mass_fraction(FuelKind::Gasoline),
            Self::Tier2E0 => 0.8665,
            Self::Tier3E10 => 0.8267,
            Self::Diesel => fuels::carbon_mass_fraction(FuelKind::Diesel),
        }
    }

    /// Kilograms of CO2 per kilogram burned completely. The maps' own fuels give exactly
    /// [`fuels::co2_per_kg`], so a vehicle on its default fuel is unchanged.
    pub fn co2_per_kg(self) -> f64 {
        match self {
            Self::IavGasoline => fuels::co2_per_kg(FuelKind::Gasoline),
            Self::Diesel => fuels::co2_per_kg(FuelKind::Diesel),
            other => other.carbon_mass_fraction() * CO2_PER_C,
        }
    }

    /// Energy per volume (J/m³).
    pub fn energy_per_m3(self) -> f64 {
        self.density_kg_per_m3() * self.lhv_j_per_kg()
    }
}

impl std::fmt::Display for TestFuel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.key())
    }
}

impl std::str::FromStr for TestFuel {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|f| f.key() == s.trim())
            .ok_or_else(|| Error::UnknownName {
                kind: "test fuel".into(),
                name: s.into(),
                known: Self::ALL.map(|f| f.key()).join(", "),
            })
    }
}

/// The engine plant of `map` burning `fuel` (default: the map's own fuel). The map's fuel rates
/// are scaled by `LHV_map / LHV_fuel` (same fuel energy at each operating point) and the plant
/// takes the fuel's heating value and density. A fuel of the other kind (gasoline on a diesel
/// engine or the reverse) is refused naming the field `fuel`. On the map's own fuel nothing is
/// changed. The plant's map then holds the test fuel's rates while its `fuel` kind (and so the
/// map-level `efficiency_at`, used by the controls only to compare points) keeps the map fuel's
/// heating value; the plant's `lhv_j_per_kg` and `density_kg_per_m3`, which the procedures and
/// the summaries read, are the test fuel's.
pub fn engine_on(map: EngineMap, fuel: Option<TestFuel>) -> Result<(Engine, TestFuel)> {
    let own = TestFuel::of_map(map.fuel);
    let fuel = fuel.unwrap_or(own);
    if fuel.kind() != map.fuel {
        return Err(Error::Spec {
            file: "vehicle".into(),
            field: "fuel".into(),
            reason: format!(
                "`{fuel}` is a {} fuel and the engine `{}` burns {}",
                fuel.kind().as_str(),
                map.name,
                map.fuel.as_str()
            ),
        });
    }
    if fuel == own {
        return Ok((Engine::new(map)?, fuel));
    }
    let k = own.lhv_j_per_kg() / fuel.lhv_j_per_kg();
    let mut map = map;
    map.fuel_kgps.iter_mut().for_each(|f| *f *= k);
    map.idle_fuel_kgps *= k;
    if let Some(d) = map.deac.as_mut() {
        d.fuel_kgps.iter_mut().for_each(|f| *f *= k);
    }
    let mut engine = Engine::new(map)?;
    engine.lhv_j_per_kg = fuel.lhv_j_per_kg();
    engine.density_kg_per_m3 = fuel.density_kg_per_m3();
    Ok((engine, fuel))
}

#[cfg(test)]
mod tests {
    use super::{engine_on, TestFuel};
    use crate::catalog::engines;

    #[test]
    fn properties_as_published() {
        // 18,443 Btu/lb × 2326 J/kg per Btu/lb; 17,978 × 2326.
        assert_eq!(TestFuel::Tier2E0.lhv_j_per_kg(), 42_898_418.0);
        assert_eq!(TestFuel::Tier3E10.lhv_j_per_kg(), 41_816_828.0);
        // CO2 per kg: carbon fraction × 44.009 / 12.011.
        assert!((TestFuel::Tier2E0.co2_per_kg() - 3.174906).abs() < 1e-6);
        assert!((TestFuel::Tier3E10.co2_per_kg() - 3.029077).abs() < 1e-6);
        // E0 holds 2.6 % more energy per litre than the IAV fuel:
        // 742.27 × 42.898 / (746.4 × 41.58) = 1.02600.
        let r = TestFuel::Tier2E0.energy_per_m3() / TestFuel::IavGasoline.energy_per_m3();
        assert!((r - 1.025999).abs() < 1e-6, "{r}");
        for f in TestFuel::ALL {
            assert_eq!(f.key().parse::<TestFuel>().ok(), Some(f));
        }
    }

    #[test]
    fn own_fuel_changes_nothing_and_other_kind_is_refused() {
        let map = engines::map("eng01").expect("eng01");
        let (e, f) = engine_on(map.clone(), None).expect("default fuel");
        assert_eq!(f, TestFuel::IavGasoline);
        assert_eq!(e.map, map);
        let err = engine_on(map.clone(), Some(TestFuel::Diesel)).expect_err("diesel on eng01");
        assert!(err.to_string().contains("field `fuel`"), "{err}");
        let (e0, _) = engine_on(map.clone(), Some(TestFuel::Tier2E0)).expect("E0");
        let k = 41.58e6 / 42_898_418.0;
        assert_eq!(e0.map.fuel_kgps[40], map.fuel_kgps[40] * k);
        assert_eq!(e0.lhv_j_per_kg, 42_898_418.0);
        assert_eq!(e0.density_kg_per_m3, 742.27);
    }
}
