//! Heavy-duty pickups and vans (class 2b and 3): frontal area (Table 44), drag coefficient (45),
//! tyres (46), glider mass (55), technical requirements (Table 39, repeated as Table 74 under a wrong
//! caption), the sizing test weights and payload rule, the transmissions of Tables 60-61 and the
//! component weight regressions (report "Heavy-Duty Pickups and Vans" sections).

use std::fmt;
use std::str::FromStr;

use serde::Serialize;

use super::CsvTable;
use crate::error::{Error, Result};
use crate::units::KG_PER_LB;

/// HDPUV weight class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum HdClass {
    /// Class 2b (GVWR 8,501-10,000 lb).
    Class2b,
    /// Class 3 (GVWR 10,001-14,000 lb).
    Class3,
}

/// HDPUV purpose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum Purpose {
    /// Van.
    Van,
    /// Pickup.
    Pickup,
}

impl HdClass {
    /// Both classes.
    pub const ALL: [HdClass; 2] = [Self::Class2b, Self::Class3];

    /// The label of the report's tables.
    pub fn table_label(self) -> &'static str {
        match self {
            Self::Class2b => "HD (2b)",
            Self::Class3 => "HD (3)",
        }
    }

    /// The key used in variant names (`2b`, `3`).
    pub fn key(self) -> &'static str {
        match self {
            Self::Class2b => "2b",
            Self::Class3 => "3",
        }
    }
}

impl Purpose {
    /// Both purposes.
    pub const ALL: [Purpose; 2] = [Self::Van, Self::Pickup];

    /// The label of the report's tables.
    pub fn table_label(self) -> &'static str {
        match self {
            Self::Van => "Van",
            Self::Pickup => "Pickup",
        }
    }
}

impl fmt::Display for HdClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.key())
    }
}

impl FromStr for HdClass {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|c| c.key() == s.trim())
            .ok_or_else(|| Error::UnknownName {
                kind: "HDPUV class".into(),
                name: s.into(),
                known: "2b, 3".into(),
            })
    }
}

impl FromStr for Purpose {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s.trim() {
            "van" => Ok(Self::Van),
            "pickup" => Ok(Self::Pickup),
            _ => Err(Error::UnknownName {
                kind: "HDPUV purpose".into(),
                name: s.into(),
                known: "van, pickup".into(),
            }),
        }
    }
}

/// Technical requirements of Table 39 (= Table 74).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Requirements {
    /// 0-30 mph (s).
    pub zero_to_thirty_s: f64,
    /// 0-60 mph (s).
    pub zero_to_sixty_s: f64,
    /// Sustained speed on 6 % grade (mph).
    pub grade_6pct_speed_mph: f64,
    /// Cruise speed (mph) on the cruise grade.
    pub cruise_speed_mph: f64,
    /// Cruise grade (%).
    pub cruise_grade_pct: f64,
    /// Maximum speed (mph).
    pub max_speed_mph: f64,
    /// Start-ability grade (%).
    pub startability_pct: f64,
    /// Towing weight (lb).
    pub towing_lb: f64,
}

/// Everything the catalog holds for one HDPUV class and purpose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HdClassData {
    /// Class.
    pub class: HdClass,
    /// Purpose.
    pub purpose: Purpose,
    /// Frontal area (m², Table 44).
    pub frontal_area_m2: f64,
    /// Drag coefficient (Table 45).
    pub cd: f64,
    /// Effective wheel radius (m, Table 46).
    pub wheel_radius_m: f64,
    /// Glider mass (kg, Table 55).
    pub glider_kg: f64,
    /// Requirements (Table 39).
    pub requirements: Requirements,
    /// Test weight for sizing (kg): 10,000 lb for class 2b, 14,000 lb for class 3.
    pub sizing_test_mass_kg: f64,
}

/// Payload as a fraction of the baseline vehicle's maximum loading.
pub const PAYLOAD_FRACTION_OF_MAX_LOADING: f64 = 0.5;

macro_rules! table {
    ($file:literal) => {
        (
            $file,
            include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/data/catalog/", $file)),
        )
    };
}

fn cell(
    tbl: (&'static str, &'static str),
    class: HdClass,
    purpose: Purpose,
    column: &str,
) -> Result<f64> {
    let t = CsvTable::parse(tbl.0, tbl.1)?;
    let row = t.find2(class.table_label(), purpose.table_label())?;
    t.num(row, t.col(column)?)
}

fn scalar(name: &str) -> Result<f64> {
    let (n, text) = table!("scalars.csv");
    let t = CsvTable::parse(n, text)?;
    t.num(t.find(name)?, t.col("value")?)
}

impl HdClassData {
    /// Looks up a class and purpose.
    pub fn get(class: HdClass, purpose: Purpose) -> Result<Self> {
        let req = |c: &str| {
            cell(
                table!("t39_hdpuv_performance_requirements.csv"),
                class,
                purpose,
                c,
            )
        };
        let test_lb = scalar(match class {
            HdClass::Class2b => "hdpuv_test_weight_sizing_class_2b",
            HdClass::Class3 => "hdpuv_test_weight_sizing_class_3",
        })?;
        Ok(Self {
            class,
            purpose,
            frontal_area_m2: cell(
                table!("t44_hdpuv_frontal_area.csv"),
                class,
                purpose,
                "frontal_area_m2",
            )?,
            cd: cell(
                table!("t45_hdpuv_drag_coefficient.csv"),
                class,
                purpose,
                "drag_coefficient",
            )?,
            wheel_radius_m: cell(
                table!("t46_hdpuv_tire.csv"),
                class,
                purpose,
                "effective_wheel_radius_m",
            )?,
            glider_kg: cell(
                table!("t55_hdpuv_glider_weight.csv"),
                class,
                purpose,
                "glider_mass_kg",
            )?,
            requirements: Requirements {
                zero_to_thirty_s: req("time_0_30_mph_s")?,
                zero_to_sixty_s: req("time_0_60_mph_s")?,
                grade_6pct_speed_mph: req("speed_at_6pct_grade_mph")?,
                cruise_speed_mph: req("cruise_speed_mph")?,
                cruise_grade_pct: req("cruise_grade_pct")?,
                max_speed_mph: req("max_speed_mph")?,
                startability_pct: req("startability_grade_pct")?,
                towing_lb: req("towing_weight_lb")?,
            },
            sizing_test_mass_kg: test_lb * KG_PER_LB,
        })
    }
}

/// An HDPUV transmission of Table 61 with its final drive for a purpose.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HdTransmission {
    /// Name (`6AU`, `10AUp`...).
    pub name: String,
    /// Purpose row used (`Van`, `Pickup` or `Van/Pickup`).
    pub purpose_row: String,
    /// Gear ratios.
    pub ratios: Vec<f64>,
    /// Final drive ratio.
    pub final_drive: f64,
    /// Gear span (Table 60).
    pub gear_span: f64,
}

/// Every HDPUV transmission name of Table 61.
pub fn transmission_names() -> Result<Vec<String>> {
    let (n, text) = table!("t61_hdpuv_gear_ratios.csv");
    let mut names: Vec<String> = CsvTable::parse(n, text)?
        .rows
        .iter()
        .map(|r| r[0].clone())
        .collect();
    names.dedup();
    Ok(names)
}

/// An HDPUV transmission for a purpose (Table 61 ratios and final drive, Table 60 span).
pub fn transmission(name: &str, purpose: Purpose) -> Result<HdTransmission> {
    let (n, text) = table!("t61_hdpuv_gear_ratios.csv");
    let t = CsvTable::parse(n, text)?;
    let key = name.trim().replace('+', "p");
    let row = t
        .rows
        .iter()
        .position(|r| r[0] == key && (r[1] == purpose.table_label() || r[1] == "Van/Pickup"))
        .ok_or_else(|| Error::UnknownName {
            kind: "HDPUV transmission".into(),
            name: name.into(),
            known: transmission_names().unwrap_or_default().join(", "),
        })?;
    let mut ratios = Vec::new();
    for g in 1..=10 {
        let c = t.col(&format!("gear_{g}_ratio"))?;
        if t.rows[row][c].trim().is_empty() {
            break;
        }
        ratios.push(t.num(row, c)?);
    }
    let (n60, text60) = table!("t60_hdpuv_gear_span_final_drive.csv");
    let t60 = CsvTable::parse(n60, text60)?;
    let span = t60.num(
        t60.find2(&t.rows[row][0], &t.rows[row][1])?,
        t60.col("gear_span")?,
    )?;
    Ok(HdTransmission {
        name: t.rows[row][0].clone(),
        purpose_row: t.rows[row][1].clone(),
        ratios,
        final_drive: t.num(row, t.col("final_drive_ratio")?)?,
        gear_span: span,
    })
}

/// Automatic gearbox mass (kg) from the gearbox's peak torque (N·m): 0.1544·T + 21.612.
pub fn gearbox_mass_kg(peak_torque_nm: f64) -> Result<f64> {
    Ok(scalar("hdpuv_auto_gearbox_weight_slope")? * peak_torque_nm
        + scalar("hdpuv_auto_gearbox_weight_intercept")?)
}

/// HDPUV diesel engine mass (kg) from peak torque (N·m): 0.001·T² + 0.2897·T + 51.493.
pub fn diesel_engine_mass_kg(peak_torque_nm: f64) -> Result<f64> {
    let t = peak_torque_nm;
    Ok(scalar("engine_weight_diesel_hdpuv_quadratic")? * t * t
        + scalar("engine_weight_diesel_hdpuv_linear")? * t
        + scalar("engine_weight_diesel_hdpuv_intercept")?)
}

#[cfg(test)]
mod tests {
    use super::{
        diesel_engine_mass_kg, gearbox_mass_kg, transmission, HdClass, HdClassData, Purpose,
    };

    #[test]
    fn class_2b_pickup_and_class_3_van() {
        let p = HdClassData::get(HdClass::Class2b, Purpose::Pickup).unwrap();
        assert_eq!(
            (p.frontal_area_m2, p.cd, p.wheel_radius_m, p.glider_kg),
            (3.95, 0.50, 0.393, 2000.0)
        );
        assert_eq!(
            (p.requirements.zero_to_sixty_s, p.requirements.towing_lb),
            (13.0, 15000.0)
        );
        assert!((p.sizing_test_mass_kg - 10000.0 * 0.45359237).abs() < 1e-9);
        let v = HdClassData::get(HdClass::Class3, Purpose::Van).unwrap();
        assert_eq!(
            (
                v.cd,
                v.requirements.zero_to_sixty_s,
                v.requirements.max_speed_mph
            ),
            (0.60, 20.0, 70.0)
        );
    }

    #[test]
    fn table_61_and_regressions() {
        let t = transmission("10AU+", Purpose::Van).unwrap();
        assert_eq!(t.ratios.len(), 10);
        assert_eq!((t.final_drive, t.gear_span), (3.73, 7.38));
        let six = transmission("6AU", Purpose::Van).unwrap();
        assert_eq!((six.final_drive, six.ratios[0]), (3.42, 4.03));
        assert_eq!(
            transmission("6AU", Purpose::Pickup).unwrap().final_drive,
            3.73
        );
        assert!(transmission("7AU", Purpose::Van).is_err());
        assert!((gearbox_mass_kg(1000.0).unwrap() - 176.012).abs() < 1e-9);
        assert!((diesel_engine_mass_kg(920.0).unwrap() - (846.4 + 266.524 + 51.493)).abs() < 1e-9);
    }
}
