//! Variant keys: the stable name of a variant, one segment per technology dimension, in a fixed
//! order: `class/performance/powertrain/engine/transmission/MR/AERO/ROLL`.

use std::fmt;

/// Number of technology dimensions.
pub const DIMS: usize = 8;

/// The technology dimensions, in key order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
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
}

/// The stable key of a variant.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VariantKey(String);

impl VariantKey {
    /// Joins the names of each dimension.
    pub fn from_parts(parts: [&str; DIMS]) -> Self {
        Self(parts.join("/"))
    }

    /// The key as text.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl fmt::Display for VariantKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}
