//! Runs a whole study in this process on a rayon pool: references are sized first, then every
//! dependent runs with the values it inherits. This is the no-head baseline of the distributed
//! run (the same jobs, in one process), and writes the same export.

use std::path::Path;

use anyhow::{Context, Result};
use rayon::prelude::*;
use simcore::job::{run_job, Inherited, JobKind, JobResult, JobSpec};

use crate::study::{Dim, Study};

/// Runs every job of a study on `threads` threads; results are in variant order.
pub fn run_study(study: &Study, threads: usize, step_s: f64) -> Result<Vec<JobResult>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()?;
    let n_ref = study.references();
    let job = |i: usize, kind: JobKind| JobSpec {
        key: study.key(&study.variants[i]).to_string(),
        kind,
        procedures: study.procedures.clone(),
        step_s,
    };
    let refs: Vec<JobResult> = pool.install(|| {
        (0..n_ref)
            .into_par_iter()
            .map(|i| {
                run_job(&job(i, JobKind::SizeReference))
                    .with_context(|| format!("sizing {}", study.key(&study.variants[i])))
            })
            .collect::<Result<Vec<_>>>()
    })?;
    let deps: Vec<JobResult> = pool.install(|| {
        (n_ref..study.variants.len())
            .into_par_iter()
            .map(|i| {
                let r = study.variants[i]
                    .reference
                    .expect("dependents follow the references") as usize;
                let inherited = Inherited {
                    engine_power_kw: refs[r].engine_power_kw,
                    engine_mass_kg: refs[r].engine_mass_kg,
                };
                let kind = JobKind::Dependent {
                    reference: refs[r].key.clone(),
                    inherited,
                };
                run_job(&job(i, kind))
                    .with_context(|| format!("simulating {}", study.key(&study.variants[i])))
            })
            .collect::<Result<Vec<_>>>()
    })?;
    Ok(refs.into_iter().chain(deps).collect())
}

/// Writes the export: one row per variant with its technologies, sizing provenance, figures and
/// the run's provenance (study hash, simulator version, worker, attempt).
pub fn write_csv(study: &Study, results: &[JobResult], worker: &str, path: &Path) -> Result<()> {
    let mut w =
        csv::Writer::from_path(path).with_context(|| format!("writing {}", path.display()))?;
    let mut header: Vec<String> = vec!["key".into()];
    header.extend(Dim::ALL.iter().map(|d| d.field().to_string()));
    header.extend(
        [
            "sized_or_inherited",
            "reference",
            "engine_power_kw",
            "engine_mass_kg",
            "curb_mass_kg",
            "test_mass_kg",
            "binding_constraint",
            "ftp_gal_per_100mi",
            "hwfet_gal_per_100mi",
            "combined_gal_per_100mi",
            "ftp_mpg",
            "hwfet_mpg",
            "combined_mpg",
            "us06_mpg",
            "upshifts",
            "trace_miss_s",
            "study_hash",
            "simulator",
            "worker",
            "attempt",
        ]
        .map(String::from),
    );
    w.write_record(&header)?;
    let opt = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x}"));
    for (v, r) in study.variants.iter().zip(results) {
        let mut row = vec![r.key.clone()];
        row.extend((0..Dim::ALL.len()).map(|d| study.names[d][v.dims[d] as usize].clone()));
        row.push(if r.inherited_from.is_some() {
            "inherited".into()
        } else {
            "sized".into()
        });
        row.push(r.inherited_from.clone().unwrap_or_default());
        row.push(format!("{}", r.engine_power_kw));
        row.push(format!("{}", r.engine_mass_kg));
        row.push(format!("{}", r.curb_mass_kg));
        row.push(format!("{}", r.test_mass_kg));
        row.push(r.binding.map_or(String::new(), |b| format!("{b:?}")));
        for x in [
            r.ftp_gal_per_100mi,
            r.hwfet_gal_per_100mi,
            r.combined_gal_per_100mi,
            r.ftp_mpg,
            r.hwfet_mpg,
            r.combined_mpg,
            r.us06_mpg,
        ] {
            row.push(opt(x));
        }
        row.push(
            r.upshifts
                .iter()
                .map(|(c, n)| format!("{c}:{n}"))
                .collect::<Vec<_>>()
                .join(" "),
        );
        row.push(format!("{}", r.trace_miss_s));
        row.push(format!("{:016x}", study.hash));
        row.push(r.simulator.clone());
        row.push(worker.into());
        row.push("1".into());
        w.write_record(&row)?;
    }
    w.flush()?;
    Ok(())
}
