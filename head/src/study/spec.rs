//! The study file (TOML): which technologies to combine, what to exclude, how variants inherit
//! their sizing, and which procedures to run. Every list entry keeps its position in the file, so
//! a bad name is reported with its line.

use serde::Deserialize;
use toml::Spanned;

/// A study as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// Study name.
    pub name: String,
    /// Vehicle classes (`compact`, `midsize`, `small_suv`, `midsize_suv`, `pickup`).
    pub classes: Vec<Spanned<String>>,
    /// Performance categories (`base`, `premium`).
    pub performance: Vec<Spanned<String>>,
    /// Powertrains (`conv`, `micro`, `bisg`, `par_hev`, `par_phev20`, `par_phev50`, `bev150`-`bev400`).
    pub powertrains: Vec<Spanned<String>>,
    /// Engines (catalog names); may be left out when every powertrain is a BEV.
    #[serde(default)]
    pub engines: Vec<Spanned<String>>,
    /// Transmissions (catalog names); may be left out when every powertrain is a BEV.
    #[serde(default)]
    pub transmissions: Vec<Spanned<String>>,
    /// Mass-reduction levels (`MR0`..).
    pub mass_reduction: Vec<Spanned<String>>,
    /// Drag-reduction levels (`AERO0`..).
    pub aero: Vec<Spanned<String>>,
    /// Rolling-resistance levels (`ROLL0`..).
    pub rolling: Vec<Spanned<String>>,
    /// Most variants the study may expand to (default
    /// [`DEFAULT_MAX_VARIANTS`](super::expand::DEFAULT_MAX_VARIANTS)); a study above it is refused
    /// before its variants are built.
    #[serde(default)]
    pub max_variants: Option<Spanned<u64>>,
    /// Procedures to run on every variant (`epa2cycle`, `udds`, `hwfet`, `us06`).
    pub procedures: Vec<Spanned<String>>,
    /// Combinations to leave out.
    #[serde(default)]
    pub exclude: Vec<ExcludeRule>,
    /// How variants inherit from references (default: the report's light-duty conventional rule).
    #[serde(default)]
    pub inheritance: Option<InheritanceSpec>,
    /// The simulator whose results the run stores (a result names its simulator; default: the
    /// simcore version of this build). Results of any other simulator are refused.
    #[serde(default)]
    pub simulator: Option<Spanned<String>>,
}

/// Leaves out every combination that matches all the fields given (an absent field matches all).
/// E.g. `{ engines = ["eng26"], powertrains = ["conv"] }`: eng26 only in power-split hybrids.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ExcludeRule {
    /// Why (printed by `cafesim plan`).
    #[serde(default)]
    pub reason: Option<String>,
    /// Classes matched.
    #[serde(default)]
    pub classes: Option<Vec<Spanned<String>>>,
    /// Performance categories matched.
    #[serde(default)]
    pub performance: Option<Vec<Spanned<String>>>,
    /// Powertrains matched.
    #[serde(default)]
    pub powertrains: Option<Vec<Spanned<String>>>,
    /// Engines matched.
    #[serde(default)]
    pub engines: Option<Vec<Spanned<String>>>,
    /// Transmissions matched.
    #[serde(default)]
    pub transmissions: Option<Vec<Spanned<String>>>,
    /// Mass-reduction levels matched.
    #[serde(default)]
    pub mass_reduction: Option<Vec<Spanned<String>>>,
    /// Drag levels matched.
    #[serde(default)]
    pub aero: Option<Vec<Spanned<String>>>,
    /// Rolling levels matched.
    #[serde(default)]
    pub rolling: Option<Vec<Spanned<String>>>,
}

impl ExcludeRule {
    /// The rule's lists, one per dimension in the order of `keys::Dim::ALL`.
    pub fn lists(&self) -> [&Option<Vec<Spanned<String>>>; super::keys::DIMS] {
        [
            &self.classes,
            &self.performance,
            &self.powertrains,
            &self.engines,
            &self.transmissions,
            &self.mass_reduction,
            &self.aero,
            &self.rolling,
        ]
    }
}

/// Inheritance rule: which variant is a reference, and where the others take their sizing from.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InheritanceSpec {
    /// The reference's transmission (report: `6AU`).
    pub reference_transmission: Spanned<String>,
    /// The reference's drag level (report: `AERO0`).
    pub reference_aero: Spanned<String>,
    /// The reference's rolling level (report: `ROLL0`).
    pub reference_rolling: Spanned<String>,
    /// Mass-reduction levels that take their sizing from another level, as `[from, to]` pairs
    /// (report: MR1 and MR2 inherit from MR0); every other level is sized anew.
    #[serde(default)]
    pub mass_reduction_from: Vec<(Spanned<String>, Spanned<String>)>,
}
