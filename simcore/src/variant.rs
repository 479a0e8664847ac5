//! The variant grammar: the technology dimensions of the report's tree, the catalog name each
//! accepts, and the variant key `class/performance/powertrain/engine/transmission/MR/AERO/ROLL`
//! that names one combination (report "Vehicle Simulation Process": one model per combination).
//!
//! This is the one place the grammar lives: the head expands studies with [`Dim::canonical`] and
//! [`VariantKey`], and a worker turns the key it is sent back into a vehicle with
//! [`crate::vehicle::VehicleSpec::from_variant`]. A name is looked up the way the catalog does
//! (trimmed, any case, `MR00` = `MR0`, `10AU+` = `10AUp`) and always written in the catalog's own
//! spelling, so two spellings of one technology are one key.

use std::fmt;
use std::str::FromStr;

use crate::catalog::classes::{Performance, VehicleClass};
use crate::catalog::levels::{Fleet, Level, LevelEffect, LevelKind};
use crate::catalog::{engines, transmissions};
use crate::components::engine_map::EngineDesign;
use crate::error::{Error, Result};

/// Number of technology dimensions.
pub const DIMS: usize = 8;

/// The powertrains a variant may name (the `powertrain` segment).
pub const POWERTRAINS: [&str; 11] = [
    "conv",
    "micro",
    "bisg",
    "par_hev",
    "par_phev20",
    "par_phev50",
    "bev150",
    "bev200",
    "bev250",
    "bev300",
    "bev400",
];

/// The engine and transmission segments of a powertrain without either (a BEV).
pub const NONE: &str = "none";

/// Whether a powertrain has an engine and a transmission (every one but the BEVs). A variant of a
/// powertrain without them names [`NONE`] for both segments, one with them a catalog engine and
/// transmission.
pub fn has_engine(powertrain: &str) -> bool {
    bev_range_mi(powertrain).is_none()
}

/// A BEV powertrain's range design (mi): `bev300` → 300.
pub fn bev_range_mi(powertrain: &str) -> Option<u32> {
    powertrain.strip_prefix("bev").and_then(|r| r.parse().ok())
}

/// The powertrain whose sized reference a powertrain's variants inherit from, when it is not
/// their own (report "Inheritance", Conventional Powertrain: "the micro-hybrid and mild hybrid
/// powertrains inherit from conventional vehicles"): `conv` for `micro` and `bisg`; `None` for a
/// powertrain whose references are its own (the parallel hybrids and plug-ins, Figures 224-227).
pub fn inherits_from_powertrain(powertrain: &str) -> Option<&'static str> {
    match powertrain {
        "micro" | "bisg" => Some("conv"),
        _ => None,
    }
}

/// Whether a powertrain's two-cycle procedure is charge-sustaining (report "Hybrid EVs": the cycles
/// are repeated until the SOC balances, for mild BISG, split, parallel and fuel-cell HEVs; a
/// plug-in's charge-sustaining test is the same).
pub fn is_charge_sustaining(powertrain: &str) -> bool {
    matches!(powertrain, "bisg" | "par_hev") || is_plug_in(powertrain)
}

/// Whether a powertrain is a plug-in hybrid (report "Plug-In HEVs": charge-depleting cycles from a
/// full charge, then charge-sustaining, weighted by the utility factor).
pub fn is_plug_in(powertrain: &str) -> bool {
    matches!(powertrain, "par_phev20" | "par_phev50")
}

/// The technology dimensions, in key order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Dim {
    /// Vehicle class.
    Class = 0,
    /// Performance category.
    Performance = 1,
    /// Powertrain.
    Powertrain = 2,
    /// Engine.
    Engine = 3,
    /// Transmission.
    Transmission = 4,
    /// Mass-reduction level.
    MassReduction = 5,
    /// Drag-reduction level.
    Aero = 6,
    /// Rolling-resistance level.
    Rolling = 7,
}

/// A name a dimension does not accept, with the reason (the dimension is named by the caller,
/// e.g. with the study file's field and line).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{reason}")]
pub struct NameError {
    /// The dimension.
    pub dim: Dim,
    /// Why the name is refused.
    pub reason: String,
}

impl Dim {
    /// Every dimension, in key order.
    pub const ALL: [Dim; DIMS] = [
        Dim::Class,
        Dim::Performance,
        Dim::Powertrain,
        Dim::Engine,
        Dim::Transmission,
        Dim::MassReduction,
        Dim::Aero,
        Dim::Rolling,
    ];

    /// The study file's field for the dimension.
    pub fn field(self) -> &'static str {
        match self {
            Dim::Class => "classes",
            Dim::Performance => "performance",
            Dim::Powertrain => "powertrains",
            Dim::Engine => "engines",
            Dim::Transmission => "transmissions",
            Dim::MassReduction => "mass_reduction",
            Dim::Aero => "aero",
            Dim::Rolling => "rolling",
        }
    }

    /// Checks a name of this dimension against the catalog and returns its canonical spelling:
    /// the catalog's name for what its look-up accepts.
    pub fn canonical(self, name: &str) -> std::result::Result<String, NameError> {
        let refuse = |reason: String| NameError { dim: self, reason };
        let looked_up = |e: Error| refuse(e.to_string());
        match self {
            Dim::Class => VehicleClass::from_str(name)
                .map(|c| c.key().to_string())
                .map_err(looked_up),
            Dim::Performance => Performance::from_str(name)
                .map(|p| p.table_label().to_string())
                .map_err(looked_up),
            Dim::Powertrain => POWERTRAINS
                .iter()
                .find(|p| name.trim().eq_ignore_ascii_case(p))
                .map(|p| p.to_string())
                .ok_or_else(|| {
                    refuse(format!(
                        "`{name}` is not modelled yet (known: {})",
                        POWERTRAINS.join(", ")
                    ))
                }),
            Dim::Engine | Dim::Transmission if name.trim().eq_ignore_ascii_case(NONE) => {
                Ok(NONE.to_string())
            }
            Dim::Engine => {
                let e = engines::get(name).map_err(looked_up)?;
                if e.fleet != Fleet::LightDuty {
                    return Err(refuse(format!(
                        "`{name}` is a heavy-duty engine (Table 67); light-duty studies take Table 64 engines"
                    )));
                }
                if EngineDesign::preset(&e.name).is_none() {
                    return Err(refuse(format!("no generated map for `{name}`")));
                }
                Ok(e.name)
            }
            Dim::Transmission => transmissions::get(name)
                .map(|t| t.name.to_string())
                .map_err(looked_up),
            Dim::MassReduction | Dim::Aero | Dim::Rolling => {
                let kind = match self {
                    Dim::MassReduction => LevelKind::MassReduction,
                    Dim::Aero => LevelKind::Aero,
                    _ => LevelKind::Rolling,
                };
                let level = Level::from_str(name).map_err(looked_up)?;
                if level.kind != kind {
                    return Err(refuse(format!("`{name}` is not a {} level", kind.prefix())));
                }
                LevelEffect::get(level, Fleet::LightDuty)
                    .map(|_| level.to_string())
                    .map_err(looked_up)
            }
        }
    }
}

/// The key of a variant: the canonical name of each dimension, joined by `/` in [`Dim::ALL`]
/// order (`midsize/base/conv/eng01/6AU/MR0/AERO0/ROLL0`).
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VariantKey(String);

impl VariantKey {
    /// The key of names that are already canonical (each the output of [`Dim::canonical`] for its
    /// dimension), as a study's expansion holds them; [`VariantKey::parse`] checks a key's text.
    pub fn from_canonical(parts: [&str; DIMS]) -> Self {
        Self(parts.join("/"))
    }

    /// Reads a key: eight segments, or seven without the powertrain (then `conv`), each checked
    /// and written in its canonical spelling. The error names the segment.
    pub fn parse(key: &str) -> Result<Self> {
        let bad = |field: &str, reason: String| Error::Spec {
            file: key.into(),
            field: field.into(),
            reason,
        };
        let mut parts: Vec<&str> = key.trim().split('/').collect();
        if parts.len() == DIMS - 1 {
            parts.insert(Dim::Powertrain as usize, "conv");
        }
        if parts.len() != DIMS {
            return Err(bad(
                "key",
                "expected class/performance/powertrain/engine/transmission/MRx/AEROx/ROLLx".into(),
            ));
        }
        let mut names: [String; DIMS] = Default::default();
        for (d, part) in Dim::ALL.iter().zip(&parts) {
            names[*d as usize] = d.canonical(part).map_err(|e| bad(segment(*d), e.reason))?;
        }
        let p = &names[Dim::Powertrain as usize];
        for d in [Dim::Engine, Dim::Transmission] {
            let none = names[d as usize] == NONE;
            if none == has_engine(p) {
                return Err(bad(
                    segment(d),
                    if none {
                        format!("`{p}` has an engine and a transmission: name them")
                    } else {
                        format!("`{p}` has no engine or transmission: `{NONE}`")
                    },
                ));
            }
        }
        Ok(Self::from_canonical(std::array::from_fn(|d| {
            names[d].as_str()
        })))
    }

    /// The key as text.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// The canonical name of dimension `d`.
    pub fn part(&self, d: Dim) -> &str {
        self.0.split('/').nth(d as usize).unwrap_or("")
    }
}

impl fmt::Display for VariantKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl FromStr for VariantKey {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        Self::parse(s)
    }
}

/// The name of a key's segment in errors (the vehicle file's field it fills).
fn segment(d: Dim) -> &'static str {
    match d {
        Dim::Class => "class",
        Dim::Performance => "performance",
        Dim::Powertrain => "powertrain",
        Dim::Engine => "engine",
        Dim::Transmission => "transmission",
        Dim::MassReduction => "mass_reduction",
        Dim::Aero => "aero",
        Dim::Rolling => "rolling",
    }
}

#[cfg(test)]
mod tests {
    use super::{Dim, VariantKey};

    #[test]
    fn spellings_of_one_technology_are_one_key() {
        let a = VariantKey::parse(" Midsize/BASE/conv/ENG01/10au+/mr00/aero0/roll0 ").unwrap();
        let b = VariantKey::parse("midsize/base/conv/eng01/10AUp/MR0/AERO0/ROLL0").unwrap();
        assert_eq!(a, b);
        assert_eq!(a.as_str(), "midsize/base/conv/eng01/10AUp/MR0/AERO0/ROLL0");
        assert_eq!(a.part(Dim::Transmission), "10AUp");
        assert_eq!(a.part(Dim::Rolling), "ROLL0");
    }

    #[test]
    fn a_key_without_powertrain_is_conventional() {
        let k = VariantKey::parse("compact/premium/eng12/8AU/MR2/AERO1/ROLL3").unwrap();
        assert_eq!(k.as_str(), "compact/premium/conv/eng12/8AU/MR2/AERO1/ROLL3");
    }

    #[test]
    fn a_bad_segment_is_named() {
        for (key, field, says) in [
            (
                "midsize/base/fcev/eng01/6AU/MR0/AERO0/ROLL0",
                "powertrain",
                "not modelled yet",
            ),
            (
                "midsize/base/bev300/eng01/none/MR0/AERO0/ROLL0",
                "engine",
                "no engine",
            ),
            (
                "midsize/base/conv/none/6AU/MR0/AERO0/ROLL0",
                "engine",
                "name them",
            ),
            (
                "midsize/base/conv/eng99/6AU/MR0/AERO0/ROLL0",
                "engine",
                "eng99",
            ),
            (
                "midsize/base/conv/eng01/6AU/AERO0/AERO0/ROLL0",
                "mass_reduction",
                "not a MR level",
            ),
            ("midsize/base/conv/eng01/6AU", "key", "expected"),
        ] {
            let e = VariantKey::parse(key).unwrap_err().to_string();
            assert!(
                e.contains(&format!("field `{field}`")) && e.contains(says),
                "{key}: {e}"
            );
        }
    }

    #[test]
    fn a_bev_key_names_no_engine_or_transmission() {
        let k = VariantKey::parse("Midsize/base/BEV300/NONE/none/MR0/AERO0/ROLL0").unwrap();
        assert_eq!(k.as_str(), "midsize/base/bev300/none/none/MR0/AERO0/ROLL0");
        assert_eq!(super::bev_range_mi(k.part(Dim::Powertrain)), Some(300));
        assert!(!super::has_engine("bev150") && super::has_engine("par_phev50"));
    }

    #[test]
    fn canonical_names_read_back_unchanged() {
        for (d, name) in [
            (Dim::Class, "small_suv"),
            (Dim::Performance, "premium"),
            (Dim::Powertrain, "conv"),
            (Dim::Engine, "eng26"),
            (Dim::Transmission, "CVTp"),
            (Dim::MassReduction, "MR5"),
            (Dim::Aero, "AERO4"),
            (Dim::Rolling, "ROLL3"),
        ] {
            assert_eq!(d.canonical(name).unwrap(), name, "{d:?}");
        }
    }
}
