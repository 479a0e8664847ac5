//! Technology levels that apply to a vehicle (report "Lightweighting Technologies", "Aerodynamic
//! Drag Reduction Technologies", "Rolling Resistance Reduction Technologies"): mass reduction of the
//! glider except its safety systems (LD MR0-MR5, HDPUV MR0-MR2), drag-coefficient reduction (LD
//! AERO0-AERO4, HDPUV AERO0-AERO2) and rolling-resistance reduction (LD ROLL0-ROLL3, HDPUV
//! ROLL0-ROLL2). The percentages are read from the report's standalone figures (`scalars.csv`).

use std::fmt;
use std::str::FromStr;

use serde::Serialize;

use super::CsvTable;
use crate::error::{Error, Result};
use std::sync::Arc;

/// Which kind of level.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LevelKind {
    /// Mass reduction (`MR`).
    MassReduction,
    /// Aerodynamic drag reduction (`AERO`).
    Aero,
    /// Rolling-resistance reduction (`ROLL`).
    Rolling,
}

impl LevelKind {
    /// The prefix of the level names.
    pub fn prefix(self) -> &'static str {
        match self {
            Self::MassReduction => "MR",
            Self::Aero => "AERO",
            Self::Rolling => "ROLL",
        }
    }

    fn scalar_stem(self) -> &'static str {
        match self {
            Self::MassReduction => "mass_reduction_mr",
            Self::Aero => "aero_reduction_aero",
            Self::Rolling => "roll_reduction_roll",
        }
    }
}

/// The fleet a level belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Fleet {
    /// Light-duty vehicles.
    LightDuty,
    /// Heavy-duty pickups and vans.
    Hdpuv,
}

impl Fleet {
    fn scalar_prefix(self) -> &'static str {
        match self {
            Self::LightDuty => "ldv_",
            Self::Hdpuv => "hdpuv_",
        }
    }
}

/// A named technology level, e.g. `MR3`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub struct Level {
    /// Kind.
    pub kind: LevelKind,
    /// Index (the digit of the name).
    pub index: u8,
}

impl fmt::Display for Level {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}{}", self.kind.prefix(), self.index)
    }
}

impl FromStr for Level {
    type Err = Error;
    /// Parses `MR0`..`MR5`, `AERO0`..`AERO4`, `ROLL0`..`ROLL3` (case-insensitive).
    fn from_str(s: &str) -> Result<Self> {
        let up = s.trim().to_ascii_uppercase();
        for kind in [
            LevelKind::Aero,
            LevelKind::Rolling,
            LevelKind::MassReduction,
        ] {
            if let Some(d) = up.strip_prefix(kind.prefix()) {
                if let Ok(index) = d.parse::<u8>() {
                    return Ok(Self { kind, index });
                }
            }
        }
        Err(Error::UnknownName {
            kind: "technology level".into(),
            name: s.into(),
            known: "MR0-MR5, AERO0-AERO4, ROLL0-ROLL3 (HDPUV: MR0-MR2, AERO0-AERO2, ROLL0-ROLL2)"
                .into(),
        })
    }
}

/// What a level does to a vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LevelEffect {
    /// The level.
    pub level: Level,
    /// Fleet.
    pub fleet: Fleet,
    /// Reduction as a fraction (0.10 for 10 %).
    pub reduction: f64,
    /// Mass reduction only: the vehicle keeps the sized engine of its MR0 reference (LD MR1 and MR2)
    /// instead of being sized anew.
    pub inherits_sizing: bool,
}

fn scalars() -> Result<Arc<CsvTable>> {
    CsvTable::parse(
        "scalars.csv",
        include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/data/catalog/scalars.csv"
        )),
    )
}

impl LevelEffect {
    /// Looks up a level of a fleet; a level the fleet does not have is an error.
    pub fn get(level: Level, fleet: Fleet) -> Result<Self> {
        let t = scalars()?;
        let key = format!(
            "{}{}{}",
            fleet.scalar_prefix(),
            level.kind.scalar_stem(),
            level.index
        );
        let row = t.find(&key).map_err(|_| Error::UnknownName {
            kind: format!(
                "{} level for {}",
                level.kind.prefix(),
                if fleet == Fleet::LightDuty {
                    "light duty"
                } else {
                    "HDPUV"
                }
            ),
            name: level.to_string(),
            known: Self::all(fleet)
                .map(|v| {
                    v.iter()
                        .map(|e| e.level.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                })
                .unwrap_or_default(),
        })?;
        let pct = t.num(row, t.col("value")?)?;
        let inherits_sizing = level.kind == LevelKind::MassReduction
            && fleet == Fleet::LightDuty
            && (1..=2).contains(&level.index);
        Ok(Self {
            level,
            fleet,
            reduction: pct / 100.0,
            inherits_sizing,
        })
    }

    /// Every level of a fleet, in name order.
    pub fn all(fleet: Fleet) -> Result<Vec<Self>> {
        let t = scalars()?;
        let mut out = Vec::new();
        for kind in [
            LevelKind::MassReduction,
            LevelKind::Aero,
            LevelKind::Rolling,
        ] {
            for index in 0..10u8 {
                let key = format!("{}{}{}", fleet.scalar_prefix(), kind.scalar_stem(), index);
                if t.find(&key).is_err() {
                    break;
                }
                let level = Level { kind, index };
                let pct = t.num(t.find(&key)?, t.col("value")?)?;
                let inherits_sizing = kind == LevelKind::MassReduction
                    && fleet == Fleet::LightDuty
                    && (1..=2).contains(&index);
                out.push(Self {
                    level,
                    fleet,
                    reduction: pct / 100.0,
                    inherits_sizing,
                });
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::{Fleet, Level, LevelEffect, LevelKind};

    #[test]
    fn report_percentages() {
        let get = |s: &str, f| LevelEffect::get(s.parse::<Level>().unwrap(), f).unwrap();
        assert_eq!(get("MR3", Fleet::LightDuty).reduction, 0.10);
        assert!(
            get("MR1", Fleet::LightDuty).inherits_sizing
                && get("MR2", Fleet::LightDuty).inherits_sizing
        );
        assert!(
            !get("MR3", Fleet::LightDuty).inherits_sizing
                && !get("MR0", Fleet::LightDuty).inherits_sizing
        );
        assert!((get("MR2", Fleet::Hdpuv).reduction - 0.13).abs() < 1e-12);
        assert_eq!(get("AERO4", Fleet::LightDuty).reduction, 0.20);
        assert_eq!(get("ROLL3", Fleet::LightDuty).reduction, 0.30);
        assert!(LevelEffect::get("ROLL3".parse().unwrap(), Fleet::Hdpuv).is_err());
        assert!("XYZ1".parse::<Level>().is_err());
        let ld = LevelEffect::all(Fleet::LightDuty).unwrap();
        let count = |k| ld.iter().filter(|e| e.level.kind == k).count();
        assert_eq!(
            (
                count(LevelKind::MassReduction),
                count(LevelKind::Aero),
                count(LevelKind::Rolling)
            ),
            (6, 5, 4)
        );
        assert_eq!(LevelEffect::all(Fleet::Hdpuv).unwrap().len(), 9);
    }
}
