//! `cafesim plan --check-sizing`: sizes every reference of a study (report "Vehicle Powertrain
//! Sizing Algorithms") without running its procedures or its dependents, in parallel on a rayon
//! pool, and reports each failure with its reason, the binding constraints and the achieved times.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{bail, Result};
use rayon::prelude::*;
use serde_json::json;
use simcore::sizing::{self, SizingResult};
use simcore::vehicle::VehicleSpec;

/// What the check reports of a sized reference: the engine's sizing, or a BEV's.
struct Sized {
    engine_power_kw: Option<f64>,
    motor_power_kw: Option<f64>,
    binding: sizing::Constraint,
    zero_to_thirty_s: f64,
    zero_to_sixty_s: f64,
    fifty_to_eighty_s: f64,
    grade_speed_mph: f64,
    top_speed_mph: f64,
    targets: simcore::vehicle::Targets,
    iterations: usize,
}

impl Sized {
    fn of_engine(s: SizingResult) -> Self {
        Self {
            engine_power_kw: Some(s.engine_power_kw),
            motor_power_kw: None,
            binding: s.binding,
            zero_to_thirty_s: s.zero_to_thirty_s,
            zero_to_sixty_s: s.zero_to_sixty_s,
            fifty_to_eighty_s: s.fifty_to_eighty_s,
            grade_speed_mph: s.grade_speed_mph,
            top_speed_mph: s.top_speed_mph,
            targets: s.targets,
            iterations: s.iterations.len(),
        }
    }

    fn of_bev(s: sizing::bev::BevSizing) -> Self {
        Self {
            engine_power_kw: None,
            motor_power_kw: Some(s.motor_power_kw),
            binding: s.binding,
            zero_to_thirty_s: s.zero_to_thirty_s,
            zero_to_sixty_s: s.zero_to_sixty_s,
            fifty_to_eighty_s: s.fifty_to_eighty_s,
            grade_speed_mph: s.grade_speed_mph,
            top_speed_mph: s.top_speed_mph,
            targets: s.targets,
            iterations: s.passes.len(),
        }
    }
}

/// The outcome of sizing one reference.
struct Checked {
    key: String,
    outcome: std::result::Result<Sized, String>,
}

fn size_key(key: &str) -> std::result::Result<Sized, String> {
    let spec = VehicleSpec::from_catalog_key(key).map_err(|e| e.to_string())?;
    if matches!(
        spec.powertrain,
        simcore::vehicle::spec::PowertrainSpec::Bev(_)
    ) {
        return sizing::bev::size_bev(&spec, Path::new("."))
            .map(Sized::of_bev)
            .map_err(|e| e.to_string());
    }
    sizing::size_vehicle(&spec, Path::new("."))
        .map(|(r, _)| Sized::of_engine(r))
        .map_err(|e| e.to_string())
}

/// Sizes every reference of the study at `path` on `threads` threads (default: one per core).
/// Returns the report; with any reference that cannot be sized, prints the report and fails
/// (the command exits non-zero).
pub fn check_sizing(path: &Path, json_out: bool, threads: Option<usize>) -> Result<String> {
    let t0 = std::time::Instant::now();
    let study = crate::study::load(path)?;
    let keys: Vec<String> = study
        .variants
        .iter()
        .filter(|v| v.reference.is_none())
        .map(|v| study.key(v).to_string())
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()?;
    let checked: Vec<Checked> = pool.install(|| {
        keys.par_iter()
            .map(|k| Checked {
                key: k.clone(),
                outcome: size_key(k),
            })
            .collect()
    });
    let secs = t0.elapsed().as_secs_f64();
    let failed: Vec<(&str, &str)> = checked
        .iter()
        .filter_map(|c| {
            c.outcome
                .as_ref()
                .err()
                .map(|e| (c.key.as_str(), e.as_str()))
        })
        .collect();
    let sized: Vec<(&str, &Sized)> = checked
        .iter()
        .filter_map(|c| c.outcome.as_ref().ok().map(|s| (c.key.as_str(), s)))
        .collect();
    let mut binding: std::collections::BTreeMap<&str, usize> = Default::default();
    for (_, s) in &sized {
        *binding.entry(s.binding.as_str()).or_default() += 1;
    }
    // How far the binding acceleration ended from its target (s): within ±0.1 s by construction
    // unless the grade or the top speed set the size.
    let miss = |s: &Sized| {
        (s.zero_to_sixty_s - s.targets.zero_to_sixty_s)
            .max(s.fifty_to_eighty_s - s.targets.fifty_to_eighty_s)
    };
    let text = if json_out {
        format!(
            "{}\n",
            serde_json::to_string_pretty(&json!({
                "study": study.name,
                "references": keys.len(),
                "sized": sized.len(),
                "failed": failed.len(),
                "seconds": secs,
                "binding": binding,
                "failures": failed.iter().map(|(k, e)| json!({"key": k, "reason": e})).collect::<Vec<_>>(),
                "references_sized": sized.iter().map(|(k, s)| json!({
                    "key": k,
                    "engine_power_kw": s.engine_power_kw,
                    "motor_power_kw": s.motor_power_kw,
                    "binding": s.binding.as_str(),
                    "zero_to_thirty_s": s.zero_to_thirty_s,
                    "zero_to_sixty_s": s.zero_to_sixty_s,
                    "fifty_to_eighty_s": s.fifty_to_eighty_s,
                    "grade_speed_mph": s.grade_speed_mph,
                    "top_speed_mph": s.top_speed_mph,
                    "iterations": s.iterations,
                })).collect::<Vec<_>>(),
            }))?
        )
    } else {
        let mut out = String::new();
        for (k, e) in &failed {
            let _ = writeln!(out, "FAILED  {k}: {e}");
        }
        let _ = writeln!(out, "study        {}", study.name);
        let _ = writeln!(
            out,
            "references   {} ({} sized, {} failed) in {secs:.1} s",
            keys.len(),
            sized.len(),
            failed.len()
        );
        for (b, n) in &binding {
            let _ = writeln!(out, "binding      {b}: {n}");
        }
        if let (Some(lo), Some(hi)) = (
            sized.iter().map(|(_, s)| miss(s)).reduce(f64::min),
            sized.iter().map(|(_, s)| miss(s)).reduce(f64::max),
        ) {
            let _ = writeln!(
                out,
                "achieved     binding time minus target from {lo:+.3} to {hi:+.3} s"
            );
        }
        if let Some(n) = sized.iter().map(|(_, s)| s.iterations).max() {
            let _ = writeln!(out, "iterations   at most {n}");
        }
        out
    };
    if !failed.is_empty() {
        print!("{text}");
        bail!(
            "{} of {} references cannot be sized",
            failed.len(),
            keys.len()
        );
    }
    Ok(text)
}
