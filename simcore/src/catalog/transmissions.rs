//! Light-duty transmissions of Table 56 with the gear ratios of Table 59, and the column keys under
//! which Tables 57-58 (final drive ratio) and 62-63 (final drive and gearbox mass) list them.
//! The manual gearbox (6DM) is not simulated in the report's runs; it takes the 6DCT ratios (both are
//! layshaft boxes of the same span) and the 6DM masses of Tables 62-63.

use serde::Serialize;

use super::CsvTable;
use crate::components::gearbox::GearboxKind;
use crate::components::gearbox_loss::{AuLevel, CvtKind};
use crate::error::{Error, Result};
use std::sync::Arc;

/// A catalog transmission.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TransmissionData {
    /// Simulation name (Table 56 spelling, `p` for `+`).
    pub name: &'static str,
    /// Technology.
    #[serde(skip)]
    pub kind: GearboxKind,
    /// Gear ratios (CVT: `[ratio_max, ratio_min]`).
    pub ratios: Vec<f64>,
    /// Column key of Tables 57-58.
    pub final_drive_key: &'static str,
    /// Column key of Tables 62-63.
    pub mass_key: &'static str,
    /// Table 59 row the ratios come from.
    pub ratio_row: &'static str,
}

/// (name, kind, Table 59 row, Tables 57-58 key, Tables 62-63 key).
const ENTRIES: [(&str, GearboxKind, &str, &str, &str); 14] = [
    (
        "5AU",
        GearboxKind::Automatic(AuLevel::Au),
        "5AU",
        "5au",
        "5au",
    ),
    (
        "6AU",
        GearboxKind::Automatic(AuLevel::Au),
        "6AU",
        "6au",
        "6au",
    ),
    (
        "7AUp",
        GearboxKind::Automatic(AuLevel::AuPlus),
        "7AU+",
        "7au",
        "7au",
    ),
    (
        "8AU",
        GearboxKind::Automatic(AuLevel::Au),
        "8AU/+/++",
        "8au",
        "8au",
    ),
    (
        "8AUp",
        GearboxKind::Automatic(AuLevel::AuPlus),
        "8AU/+/++",
        "8au",
        "8au",
    ),
    (
        "8AUpp",
        GearboxKind::Automatic(AuLevel::AuPlusPlus),
        "8AU/+/++",
        "8au",
        "8au",
    ),
    (
        "9AUp",
        GearboxKind::Automatic(AuLevel::AuPlus),
        "9AU+",
        "9au",
        "9au",
    ),
    (
        "10AUp",
        GearboxKind::Automatic(AuLevel::AuPlus),
        "10AU+",
        "10au",
        "10au",
    ),
    (
        "10AUpp",
        GearboxKind::Automatic(AuLevel::AuPlusPlus),
        "10AU++",
        "10aupp",
        "10au",
    ),
    ("6DCT", GearboxKind::Dct, "6DCT", "6dct", "6dct"),
    ("8DCT", GearboxKind::Dct, "8DCT", "8dct", "8dct"),
    (
        "CVT",
        GearboxKind::Cvt(CvtKind::Cvt),
        "CVT",
        "cvt",
        "cvt_cvtp",
    ),
    (
        "CVTp",
        GearboxKind::Cvt(CvtKind::CvtPlus),
        "CVTp",
        "cvtp",
        "cvt_cvtp",
    ),
    ("6DM", GearboxKind::Manual, "6DCT", "6dct", "6dm"),
];

fn table59() -> Result<Arc<CsvTable>> {
    CsvTable::parse(
        "t59_ldv_gear_ratios.csv",
        include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/data/catalog/t59_ldv_gear_ratios.csv"
        )),
    )
}

/// Every catalog transmission name.
pub fn names() -> Vec<&'static str> {
    ENTRIES.iter().map(|e| e.0).collect()
}

/// Normalises `10AU+` to `10AUp` and `8AU++` to `8AUpp`.
fn normalise(name: &str) -> String {
    name.trim().replace("++", "pp").replace('+', "p")
}

/// Looks up a transmission by name.
pub fn get(name: &str) -> Result<TransmissionData> {
    let key = normalise(name);
    let e = ENTRIES
        .iter()
        .find(|e| e.0.eq_ignore_ascii_case(&key))
        .ok_or_else(|| Error::UnknownName {
            kind: "transmission".into(),
            name: name.into(),
            known: names().join(", "),
        })?;
    let t = table59()?;
    let row = t.find(e.2)?;
    let ratios = if e.1.is_cvt() {
        vec![
            t.num(row, t.col("cvt_ratio_max")?)?,
            t.num(row, t.col("cvt_ratio_min")?)?,
        ]
    } else {
        let mut r = Vec::new();
        for g in 1..=10 {
            let c = t.col(&format!("gear_{g}_ratio"))?;
            if t.rows[row][c].trim().is_empty() {
                break;
            }
            r.push(t.num(row, c)?);
        }
        r
    };
    Ok(TransmissionData {
        name: e.0,
        kind: e.1,
        ratios,
        final_drive_key: e.3,
        mass_key: e.4,
        ratio_row: e.2,
    })
}

/// A row of Table 56: the transmission technology and the source of its efficiency.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TechnologyRow {
    /// Simulation name as printed (`6AU`, `10AUp`).
    pub simulation_name: String,
    /// Transmission type.
    pub transmission_type: String,
    /// Description and source.
    pub description: String,
}

/// Every row of Table 56 (the 5AU and 6AU have a base and a premium row).
pub fn technologies() -> Result<Vec<TechnologyRow>> {
    let t = CsvTable::parse(
        "t56_transmission_technologies.csv",
        include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/data/catalog/t56_transmission_technologies.csv"
        )),
    )?;
    Ok(t.rows
        .iter()
        .map(|r| TechnologyRow {
            simulation_name: r[0].clone(),
            transmission_type: r[1].clone(),
            description: r[2].clone(),
        })
        .collect())
}

/// A planetary gear set of Table 59, recorded for the power-split powertrains.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlanetaryGear {
    /// Sun gear teeth.
    pub sun_teeth: u32,
    /// Ring gear teeth.
    pub ring_teeth: u32,
}

impl PlanetaryGear {
    /// Ring-to-sun ratio.
    pub fn ratio(&self) -> f64 {
        self.ring_teeth as f64 / self.sun_teeth as f64
    }
}

/// The planetary gear of the power-split HEV (`Planetary Gear`, Prius) or the Voltec.
pub fn planetary(row: &str) -> Result<PlanetaryGear> {
    let t = table59()?;
    let i = t.find(row)?;
    Ok(PlanetaryGear {
        sun_teeth: t.num(i, t.col("sun_gear_teeth")?)? as u32,
        ring_teeth: t.num(i, t.col("ring_gear_teeth")?)? as u32,
    })
}

#[cfg(test)]
mod tests {
    use super::get;

    #[test]
    fn table_59_ratios() {
        assert_eq!(
            get("6AU").unwrap().ratios,
            vec![4.074, 2.4867, 1.6241, 1.135, 0.8487, 0.679]
        );
        let t = get("10AU+").unwrap();
        assert_eq!(t.name, "10AUp");
        assert_eq!(
            t.ratios,
            vec![4.7, 2.99, 2.15, 1.8, 1.52, 1.28, 1.0, 0.85, 0.69, 0.64]
        );
        assert_eq!(get("CVT").unwrap().ratios, vec![3.172, 0.529]);
        assert!(get("11AU").is_err());
        let p = super::planetary("Planetary Gear").unwrap();
        assert_eq!((p.sun_teeth, p.ring_teeth), (30, 78));
        assert_eq!(super::planetary("Voltec").unwrap().ring_teeth, 83);
        assert_eq!(super::technologies().unwrap().len(), 15);
    }
}
