//! Validation and expansion of a study: every name is checked against the catalog (with the line
//! it stands on), the technology lists are combined, exclusion rules applied, and each variant is
//! marked as a reference (sized) or a dependent that inherits its reference's sized values
//! (report "Vehicle Sizing Process", "Inheritance").

use std::collections::HashMap;
use std::ops::Range;
use std::str::FromStr;

use simcore::procedures::Procedure;
use toml::Spanned;

use super::count::{Combinations, Mask};
use super::keys::{Dim, VariantKey, DIMS};
use super::spec::{ExcludeRule, InheritanceSpec, StudySpec};
use super::StudyError;

/// A variant: an index into each dimension's name list, and where its sizing comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Variant {
    /// Index into each dimension (see [`Dim`]).
    pub dims: [u16; DIMS],
    /// `None` for a reference (sized); otherwise the index of the variant it inherits from.
    pub reference: Option<u32>,
}

/// An expanded, validated study.
#[derive(Debug, Clone)]
pub struct Study {
    /// Name.
    pub name: String,
    /// Hash of the study file's bytes (FNV-1a, 64 bit), recorded with every result.
    pub hash: u64,
    /// The names of each dimension, in the study's order.
    pub names: [Vec<String>; DIMS],
    /// Procedures run on every variant.
    pub procedures: Vec<Procedure>,
    /// Every variant; references come before their dependents.
    pub variants: Vec<Variant>,
    /// The simulator whose results the run stores (what a result's `simulator` must be).
    pub simulator: String,
}

impl Study {
    /// The key of a variant (`midsize/base/conv/eng01/6AU/MR0/AERO0/ROLL0`).
    pub fn key(&self, v: &Variant) -> VariantKey {
        VariantKey::from_canonical(std::array::from_fn(|d| {
            self.names[d][v.dims[d] as usize].as_str()
        }))
    }

    /// Number of references (variants that are sized).
    pub fn references(&self) -> usize {
        self.variants
            .iter()
            .filter(|v| v.reference.is_none())
            .count()
    }

    /// Cycles simulated per variant by the study's procedures.
    pub fn cycles_per_variant(&self) -> usize {
        self.procedures
            .iter()
            .map(|p| if *p == Procedure::Epa2Cycle { 2 } else { 1 })
            .sum()
    }
}

/// Variants a study may expand to unless it sets `max_variants`: well above the full light-duty
/// conventional tree (520,800 variants).
pub const DEFAULT_MAX_VARIANTS: u64 = 10_000_000;

/// FNV-1a over bytes.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

struct Ctx<'a> {
    file: &'a str,
    text: &'a str,
}

impl Ctx<'_> {
    fn line(&self, span: Range<usize>) -> usize {
        1 + self.text.as_bytes()[..span.start.min(self.text.len())]
            .iter()
            .filter(|b| **b == b'\n')
            .count()
    }

    fn err<T>(&self, s: &Spanned<String>, reason: String) -> Result<T, StudyError> {
        Err(StudyError::Invalid {
            file: self.file.into(),
            line: self.line(s.span()),
            reason,
        })
    }
}

/// Checks one name of a dimension against the catalog and returns its canonical spelling
/// ([`Dim::canonical`]), or the error on the name's line.
fn canonical(cx: &Ctx<'_>, dim: Dim, s: &Spanned<String>) -> Result<String, StudyError> {
    dim.canonical(s.get_ref())
        .or_else(|e| cx.err(s, format!("{}: {e}", dim.field())))
}

/// Validates a list: known names, no two spellings of one technology; returns the canonical names
/// in order.
fn check_list(cx: &Ctx<'_>, dim: Dim, list: &[Spanned<String>]) -> Result<Vec<String>, StudyError> {
    if list.is_empty() {
        return Err(StudyError::Invalid {
            file: cx.file.into(),
            line: 1,
            reason: format!("`{}` is empty", dim.field()),
        });
    }
    let mut names: Vec<String> = Vec::with_capacity(list.len());
    for (i, s) in list.iter().enumerate() {
        let name = canonical(cx, dim, s)?;
        if let Some(j) = names.iter().position(|n| *n == name) {
            let first = &list[j];
            let spelling = if first.get_ref() == s.get_ref() {
                format!(
                    "`{}` is listed twice (first on line {})",
                    s.get_ref(),
                    cx.line(first.span())
                )
            } else {
                format!(
                    "`{}` and `{}` (line {}) are both `{name}`, listed twice",
                    s.get_ref(),
                    first.get_ref(),
                    cx.line(first.span())
                )
            };
            return cx.err(
                s,
                format!(
                    "{}: {spelling}: its variants would have duplicate keys",
                    dim.field()
                ),
            );
        }
        debug_assert_eq!(names.len(), i);
        names.push(name);
    }
    Ok(names)
}

fn rule_mask(
    cx: &Ctx<'_>,
    rule: &ExcludeRule,
    names: &[Vec<String>; DIMS],
) -> Result<Mask, StudyError> {
    let lists = rule.lists();
    let mut mask: Mask = Default::default();
    for (d, list) in lists.iter().enumerate() {
        if let Some(list) = list {
            let mut m = vec![false; names[d].len()];
            for s in list {
                let name = canonical(cx, Dim::ALL[d], s)?;
                if let Some(i) = names[d].iter().position(|n| *n == name) {
                    m[i] = true;
                }
            }
            mask[d] = Some(m);
        }
    }
    Ok(mask)
}

/// The combinations no powertrain has, as exclusion boxes: a powertrain without an engine
/// (a BEV) with an engine or a transmission other than `none`, and one with them with `none`.
fn drivetrain_masks(names: &[Vec<String>; DIMS]) -> Vec<Mask> {
    let pts = &names[Dim::Powertrain as usize];
    let engineless: Vec<bool> = pts
        .iter()
        .map(|p| !simcore::variant::has_engine(p))
        .collect();
    let mut masks = Vec::new();
    for d in [Dim::Engine, Dim::Transmission] {
        let none: Vec<bool> = names[d as usize]
            .iter()
            .map(|n| n == simcore::variant::NONE)
            .collect();
        for (pt_mask, value_mask) in [
            (
                engineless.clone(),
                none.iter().map(|x| !x).collect::<Vec<_>>(),
            ),
            (engineless.iter().map(|x| !x).collect(), none.clone()),
        ] {
            if pt_mask.iter().any(|x| *x) && value_mask.iter().any(|x| *x) {
                let mut m: Mask = Default::default();
                m[Dim::Powertrain as usize] = Some(pt_mask);
                m[d as usize] = Some(value_mask);
                masks.push(m);
            }
        }
    }
    masks
}

fn excluded(masks: &[Mask], dims: &[u16; DIMS]) -> Option<usize> {
    masks.iter().position(|m| {
        m.iter()
            .enumerate()
            .all(|(d, md)| md.as_ref().is_none_or(|v| v[dims[d] as usize]))
    })
}

/// The report's light-duty conventional rule, in the study's own terms.
fn default_inheritance() -> InheritanceSpec {
    let s = |v: &str| Spanned::new(0..0, v.to_string());
    InheritanceSpec {
        reference_transmission: s("6AU"),
        reference_aero: s("AERO0"),
        reference_rolling: s("ROLL0"),
        mass_reduction_from: vec![(s("MR1"), s("MR0")), (s("MR2"), s("MR0"))],
    }
}

/// The procedures, each once.
fn check_procedures(cx: &Ctx<'_>, list: &[Spanned<String>]) -> Result<Vec<Procedure>, StudyError> {
    let mut procedures: Vec<Procedure> = Vec::with_capacity(list.len());
    for (i, p) in list.iter().enumerate() {
        let proc =
            Procedure::from_str(p.get_ref()).or_else(|e| cx.err(p, format!("procedures: {e}")))?;
        if let Some(j) = procedures.iter().position(|q| *q == proc) {
            return cx.err(
                p,
                format!(
                    "procedures: `{}` is listed twice (first on line {}): it would run twice on every variant",
                    p.get_ref(),
                    cx.line(list[j].span())
                ),
            );
        }
        debug_assert_eq!(procedures.len(), i);
        procedures.push(proc);
    }
    if procedures.is_empty() {
        return Err(StudyError::Invalid {
            file: cx.file.into(),
            line: 1,
            reason: "`procedures` is empty".into(),
        });
    }
    Ok(procedures)
}

fn too_intricate(cx: &Ctx<'_>) -> StudyError {
    StudyError::Invalid {
        file: cx.file.into(),
        line: 1,
        reason: "the `exclude` rules are too many and too intricate to count the variants they leave: merge rules that exclude the same values".into(),
    }
}

/// The line of an exclusion rule (its first list), if it has one.
fn rule_line(cx: &Ctx<'_>, rule: &ExcludeRule) -> Option<usize> {
    rule.lists()
        .into_iter()
        .filter_map(|l| l.as_ref().and_then(|l| l.first()))
        .map(|s| cx.line(s.span()))
        .min()
}

/// Counts the variants the study leaves after its exclusions and refuses none, or more than its
/// limit (`max_variants`, default [`DEFAULT_MAX_VARIANTS`]).
fn check_count(
    cx: &Ctx<'_>,
    spec: &StudySpec,
    combinations: &mut Combinations,
) -> Result<usize, StudyError> {
    let (limit, limit_line) = match &spec.max_variants {
        Some(m) if *m.get_ref() == 0 => {
            return Err(StudyError::Invalid {
                file: cx.file.into(),
                line: cx.line(m.span()),
                reason: "max_variants: must be at least 1".into(),
            })
        }
        Some(m) => (*m.get_ref(), cx.line(m.span())),
        None => (DEFAULT_MAX_VARIANTS, 1),
    };
    let product = combinations.product();
    let total = combinations.count().map_err(|_| too_intricate(cx))?;
    if total == 0 {
        let rules: Vec<String> = spec
            .exclude
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let at = rule_line(cx, r).map_or_else(
                    || " (no list: matches every variant)".to_string(),
                    |l| format!(" on line {l}"),
                );
                let why = r
                    .reason
                    .as_ref()
                    .map_or(String::new(), |w| format!(": {w}"));
                format!("rule {}{at}{why}", i + 1)
            })
            .collect();
        return Err(StudyError::Invalid {
            file: cx.file.into(),
            line: 1,
            reason: format!(
                "every variant is excluded: the `exclude` rules match all {product} combinations of the technology lists ({})",
                rules.join("; ")
            ),
        });
    }
    if total > limit as u128 {
        let excluded = product - total;
        return Err(StudyError::Invalid {
            file: cx.file.into(),
            line: limit_line,
            reason: format!(
                "the study expands to {total} variants ({product} combinations, {excluded} excluded), more than the limit of {limit}: narrow the technology lists or exclude combinations, or raise the limit with `max_variants = N` at the top of the study"
            ),
        });
    }
    usize::try_from(total).map_err(|_| StudyError::Invalid {
        file: cx.file.into(),
        line: limit_line,
        reason: format!("the study expands to {total} variants, more than this machine can index"),
    })
}

/// Validates and expands a study file's text.
pub fn expand(file: &str, text: &str) -> Result<Study, StudyError> {
    let spec: StudySpec = toml::from_str(text).map_err(|e| {
        let line = e.span().map_or(1, |s| {
            1 + text.as_bytes()[..s.start.min(text.len())]
                .iter()
                .filter(|b| **b == b'\n')
                .count()
        });
        StudyError::Invalid {
            file: file.into(),
            line,
            reason: e.message().to_string(),
        }
    })?;
    let cx = Ctx { file, text };
    let lists: [&Vec<Spanned<String>>; DIMS] = [
        &spec.classes,
        &spec.performance,
        &spec.powertrains,
        &spec.engines,
        &spec.transmissions,
        &spec.mass_reduction,
        &spec.aero,
        &spec.rolling,
    ];
    let mut names: [Vec<String>; DIMS] = Default::default();
    names[Dim::Powertrain as usize] =
        check_list(&cx, Dim::Powertrain, lists[Dim::Powertrain as usize])?;
    // A powertrain without an engine and a transmission (a BEV) names `none` for both: the
    // study's lists gain it, and the engines and transmissions may be empty when every powertrain
    // is such a one.
    let pts = &names[Dim::Powertrain as usize];
    let engineless = pts.iter().any(|p| !simcore::variant::has_engine(p));
    let all_engineless = pts.iter().all(|p| !simcore::variant::has_engine(p));
    for d in 0..DIMS {
        if d == Dim::Powertrain as usize {
            continue;
        }
        let drivetrain = d == Dim::Engine as usize || d == Dim::Transmission as usize;
        names[d] = if drivetrain && all_engineless && lists[d].is_empty() {
            Vec::new()
        } else {
            check_list(&cx, Dim::ALL[d], lists[d])?
        };
        if drivetrain && engineless && !names[d].iter().any(|n| n == simcore::variant::NONE) {
            names[d].push(simcore::variant::NONE.to_string());
        }
    }
    let procedures = check_procedures(&cx, &spec.procedures)?;
    let masks = spec
        .exclude
        .iter()
        .map(|r| rule_mask(&cx, r, &names))
        .chain(drivetrain_masks(&names).into_iter().map(Ok))
        .collect::<Result<Vec<_>, _>>()?;
    let user_rules = spec.exclude.len();
    // Counted before anything is built: a study of runaway size is refused without allocating it.
    let sizes: [usize; DIMS] = std::array::from_fn(|d| names[d].len());
    let mut combinations = Combinations::new(sizes, &masks);
    let total = check_count(&cx, &spec, &mut combinations)?;

    // Inheritance: reference values must be in the study; MR chains must end at a sized level.
    let inh = spec.inheritance.clone().unwrap_or_else(default_inheritance);
    let index_in = |d: Dim, s: &Spanned<String>| -> Result<u16, StudyError> {
        let name = canonical(&cx, d, s)?;
        match names[d as usize].iter().position(|n| *n == name) {
            Some(i) => Ok(i as u16),
            None if s.span().is_empty() => Err(StudyError::Invalid {
                file: file.into(),
                line: 1,
                reason: format!(
                    "the default inheritance rule needs {} `{}` in `{}`",
                    d.field(),
                    s.get_ref(),
                    d.field()
                ),
            }),
            None => cx.err(
                s,
                format!(
                    "inheritance: `{}` is not among the study's {}",
                    s.get_ref(),
                    d.field()
                ),
            ),
        }
    };
    // The reference transmission matters only to powertrains that have one.
    let ref_trans = if all_engineless {
        0
    } else {
        index_in(Dim::Transmission, &inh.reference_transmission)?
    };
    let ref_aero = index_in(Dim::Aero, &inh.reference_aero)?;
    let ref_roll = index_in(Dim::Rolling, &inh.reference_rolling)?;
    let n_mr = names[Dim::MassReduction as usize].len();
    let mut mr_from: Vec<Option<(u16, &Spanned<String>)>> = vec![None; n_mr];
    for (from, to) in &inh.mass_reduction_from {
        let (from_name, to_name) = (
            canonical(&cx, Dim::MassReduction, from)?,
            canonical(&cx, Dim::MassReduction, to)?,
        );
        // Levels of the rule that the study does not use are ignored (a study may omit MR1).
        let (Some(f), Some(t)) = (
            names[Dim::MassReduction as usize]
                .iter()
                .position(|n| *n == from_name),
            names[Dim::MassReduction as usize]
                .iter()
                .position(|n| *n == to_name),
        ) else {
            continue;
        };
        mr_from[f] = Some((t as u16, from));
    }
    let mut mr_sized = vec![0u16; n_mr];
    for (start, sized) in mr_sized.iter_mut().enumerate() {
        let mut at = start as u16;
        for _ in 0..=n_mr {
            match mr_from[at as usize] {
                Some((next, _)) => at = next,
                None => break,
            }
        }
        if mr_from[at as usize].is_some() {
            let (_, s) = mr_from[start].expect("a chain starts with a rule");
            return cx.err(
                s,
                format!(
                    "inheritance: mass-reduction levels inherit in a cycle starting at `{}`",
                    s.get_ref()
                ),
            );
        }
        *sized = at;
    }

    // Expansion: references first, then dependents.
    let mut all = Vec::with_capacity(total);
    combinations
        .each(|dims| all.push(dims))
        .map_err(|_| too_intricate(&cx))?;
    // A powertrain that inherits from another's references (micro from conventional) maps to that
    // powertrain's index, which the study must hold.
    let pt_names = &names[Dim::Powertrain as usize];
    let mut pt_from: Vec<Option<u16>> = Vec::with_capacity(pt_names.len());
    for p in pt_names {
        pt_from.push(match simcore::variant::inherits_from_powertrain(p) {
            None => None,
            Some(from) => match pt_names.iter().position(|n| n == from) {
                Some(i) => Some(i as u16),
                None => {
                    return Err(StudyError::Invalid {
                        file: file.into(),
                        line: 1,
                        reason: format!(
                            "powertrain `{p}` inherits its sizing from `{from}` (report \
                             \"Inheritance\"): add `{from}` to `powertrains`"
                        ),
                    })
                }
            },
        });
    }
    let engined: Vec<bool> = pt_names
        .iter()
        .map(|p| simcore::variant::has_engine(p))
        .collect();
    let reference_of = |v: &[u16; DIMS]| -> Option<[u16; DIMS]> {
        let mut r = *v;
        if let Some(p) = pt_from[v[Dim::Powertrain as usize] as usize] {
            r[Dim::Powertrain as usize] = p;
        }
        // A BEV's references are its own, without a transmission to choose.
        if engined[v[Dim::Powertrain as usize] as usize] {
            r[Dim::Transmission as usize] = ref_trans;
        }
        r[Dim::Aero as usize] = ref_aero;
        r[Dim::Rolling as usize] = ref_roll;
        r[Dim::MassReduction as usize] = mr_sized[v[Dim::MassReduction as usize] as usize];
        (r != *v).then_some(r)
    };
    let mut variants: Vec<Variant> = Vec::with_capacity(all.len());
    let mut index: HashMap<[u16; DIMS], u32> = HashMap::with_capacity(all.len());
    for v in all.iter().filter(|v| reference_of(v).is_none()) {
        index.insert(*v, variants.len() as u32);
        variants.push(Variant {
            dims: *v,
            reference: None,
        });
    }
    for v in all.iter() {
        let Some(r) = reference_of(v) else { continue };
        let Some(&ri) = index.get(&r) else {
            let rule = excluded(&masks, &r).map_or(String::new(), |i| {
                if i < user_rules {
                    format!(" (exclude rule {})", i + 1)
                } else {
                    " (its powertrain has no engine and transmission, or needs them)".into()
                }
            });
            let key = |d: &[u16; DIMS]| {
                VariantKey::from_canonical(std::array::from_fn(|k| {
                    names[k][d[k] as usize].as_str()
                }))
            };
            return Err(StudyError::Invalid {
                file: file.into(),
                line: 1,
                reason: format!("`{}` inherits from `{}`, which the study excludes{rule}: an impossible combination", key(v), key(&r)),
            });
        };
        variants.push(Variant {
            dims: *v,
            reference: Some(ri),
        });
    }
    let simulator = match &spec.simulator {
        None => simcore::SIMULATOR_VERSION.to_string(),
        Some(s) => {
            let v = s.get_ref();
            if v.is_empty() || v.len() > 64 || !v.chars().all(|c| c.is_ascii_graphic()) {
                return cx.err(
                    s,
                    "simulator: 1-64 printable characters without spaces".into(),
                );
            }
            v.clone()
        }
    };
    Ok(Study {
        name: spec.name,
        hash: fnv1a(text.as_bytes()),
        names,
        procedures,
        variants,
        simulator,
    })
}
