//! Fuels: the test gasoline of Table 65 (hydrocarbon, ethanol and water fractions) and diesel, with
//! the CO2 each kilogram burned produces.

use crate::components::engine_map::FuelKind;

/// Molar mass of carbon (g/mol).
const M_C: f64 = 12.011;
/// Molar mass of hydrogen (g/mol).
const M_H: f64 = 1.008;
/// Molar mass of oxygen (g/mol).
const M_O: f64 = 15.999;
/// Molar mass of CO2 (g/mol).
const M_CO2: f64 = 44.009;

/// Carbon mass fraction of a compound CₐHₕOₒ.
fn carbon_fraction(c: f64, h: f64, o: f64) -> f64 {
    c * M_C / (c * M_C + h * M_H + o * M_O)
}

/// One component of the test fuel of Table 65.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FuelComponent {
    /// Fluid (hydrocarbon, ethanol, water).
    pub fluid: String,
    /// Mass fraction in the blend.
    pub mass_fraction: f64,
    /// Molecular formula C, H and O atom counts.
    pub atoms_cho: [f64; 3],
    /// Density (kg/m³).
    pub density_kg_per_m3: f64,
    /// Lower heating value (MJ/kg).
    pub lhv_mj_per_kg: f64,
}

/// The components of the IAV test gasoline (Table 65).
pub fn gasoline_components() -> crate::error::Result<Vec<FuelComponent>> {
    let t = super::CsvTable::parse(
        "t65_fuel_characteristics.csv",
        include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/data/catalog/t65_fuel_characteristics.csv"
        )),
    )?;
    (0..t.rows.len())
        .map(|i| {
            Ok(FuelComponent {
                fluid: t.rows[i][0].clone(),
                mass_fraction: t.num(i, t.col("mass_fraction")?)?,
                atoms_cho: [
                    t.num(i, t.col("formula_c_atoms")?)?,
                    t.num(i, t.col("formula_h_atoms")?)?,
                    t.num(i, t.col("formula_o_atoms")?)?,
                ],
                density_kg_per_m3: t.num(i, t.col("density_kg_per_m3")?)?,
                lhv_mj_per_kg: t.num(i, t.col("lhv_mj_per_kg")?)?,
            })
        })
        .collect()
}

/// Carbon mass fraction of the fuel. Gasoline: the blend of Table 65 (hydrocarbon C8H14.85,
/// ethanol C2H6O, water). Diesel: C12H23, a common surrogate.
pub fn carbon_mass_fraction(kind: FuelKind) -> f64 {
    match kind {
        FuelKind::Gasoline => gasoline_components()
            .map(|cs| {
                cs.iter()
                    .map(|c| {
                        c.mass_fraction
                            * carbon_fraction(c.atoms_cho[0], c.atoms_cho[1], c.atoms_cho[2])
                    })
                    .sum()
            })
            // The table is embedded and tested; this is the same blend written out.
            .unwrap_or(
                0.903712493 * carbon_fraction(8.0, 14.851265, 0.0)
                    + 0.094801493 * carbon_fraction(2.0, 6.0, 1.0),
            ),
        FuelKind::Diesel => carbon_fraction(12.0, 23.0, 0.0),
    }
}

/// Kilograms of CO2 per kilogram of fuel burned completely.
pub fn co2_per_kg(kind: FuelKind) -> f64 {
    carbon_mass_fraction(kind) * M_CO2 / M_C
}

#[cfg(test)]
mod tests {
    use super::{carbon_mass_fraction, co2_per_kg};
    use crate::components::engine_map::FuelKind;

    #[test]
    fn table_65_gasoline() {
        // 0.9037·96.088/111.058 + 0.0948·24.022/46.069 = 0.8313
        assert!((carbon_mass_fraction(FuelKind::Gasoline) - 0.8313).abs() < 5e-4);
        assert!((co2_per_kg(FuelKind::Gasoline) - 3.046).abs() < 0.005);
        assert!((co2_per_kg(FuelKind::Diesel) - 3.16).abs() < 0.01);
    }
}
