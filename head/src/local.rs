//! Runs a whole study in this process on a rayon pool: references are sized first, then every
//! dependent runs with the values its stored reference was sized to; results go to the store in
//! flushed batches, so a run that stops resumes where it was. This is the no-head baseline of the
//! distributed run (the same jobs, in one process). Also the CSV export from the store.

use std::path::Path;

use anyhow::{Context, Result};
use rayon::prelude::*;
use std::collections::HashMap;

use simcore::job::{run_job, Inherited, JobKind, JobSpec};
use simcore::record::{Knob, RecordKind};

use crate::store::{Commit, Store, StoredResult};

use crate::study::{Dim, Study};

/// Jobs run between two commits to the store.
const BATCH: usize = 64;

/// Outcome of a local run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunSummary {
    /// Jobs run now.
    pub ran: usize,
    /// Jobs found already stored (a resumed run does not run them again).
    pub resumed: usize,
    /// Results that differed from a stored one (quarantined).
    pub conflicts: usize,
}

/// Runs every job of a study that `store` does not hold yet, on `threads` threads: references
/// first, then dependents with the values their (stored) reference was sized to. Results are
/// committed in batches, each flushed before the next batch starts. Gives the store back.
pub fn run_study(
    study: &Study,
    store: Store,
    threads: usize,
    step_s: f64,
) -> Result<(RunSummary, Store)> {
    let (mut store, stored) = store.count()?;
    // Done/total, rate and ETA on the terminal (hidden when stderr is not one).
    let bar = indicatif::ProgressBar::new(study.variants.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} jobs  {per_sec}  ETA {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_position(stored as u64);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()?;
    let n_ref = study.references();
    let mut summary = RunSummary {
        ran: 0,
        resumed: stored,
        conflicts: 0,
    };
    let job = |i: usize, kind: JobKind| JobSpec {
        key: study.key(&study.variants[i]).to_string(),
        kind,
        procedures: study.procedures.clone(),
        step_s,
    };
    // The variants some other variant inherits from.
    let mut referenced = vec![false; study.variants.len()];
    for r in study.variants.iter().filter_map(|v| v.reference) {
        referenced[r as usize] = true;
    }
    for range in [0..n_ref, n_ref..study.variants.len()] {
        // What is stored, read from the store without holding the results: which variants are
        // done, and the values each stored reference hands down.
        let mut done = vec![false; study.variants.len()];
        let mut inherit: HashMap<u32, (String, Inherited)> = HashMap::new();
        store = store.scan(|idx, s| -> Result<()> {
            if let Some(d) = done.get_mut(idx as usize) {
                *d = true;
            }
            if referenced.get(idx as usize).copied().unwrap_or(false) {
                let inherited = Inherited::from_result(&s.result);
                inherit.insert(idx, (s.result.key, inherited));
            }
            Ok(())
        })?;
        let todo: Vec<usize> = range.filter(|&i| !done[i]).collect();
        for chunk in todo.chunks(BATCH) {
            let results: Vec<(u32, StoredResult)> = pool.install(|| {
                chunk
                    .par_iter()
                    .map(|&i| {
                        let v = &study.variants[i];
                        let kind = match v.reference {
                            None => JobKind::SizeReference,
                            Some(r) => {
                                let (reference, inherited) =
                                    inherit.get(&r).with_context(|| {
                                        format!("the reference of {} is not stored", study.key(v))
                                    })?;
                                JobKind::Dependent {
                                    reference: reference.clone(),
                                    inherited: *inherited,
                                }
                            }
                        };
                        let result = run_job(&job(i, kind))
                            .with_context(|| format!("running {}", study.key(v)))?;
                        Ok((
                            i as u32,
                            StoredResult {
                                result,
                                worker: "local".into(),
                                attempt: 1,
                                committed_unix_ns: 0,
                                epoch: 0,
                            },
                        ))
                    })
                    .collect::<Result<Vec<_>>>()
            })?;
            let outcomes = store.commit(&results)?;
            summary.ran += results.len();
            bar.inc(results.len() as u64);
            summary.conflicts += outcomes.iter().filter(|o| **o == Commit::Conflict).count();
        }
    }
    bar.finish_and_clear();
    Ok((summary, store))
}

/// Cycles whose statistics get columns of their own.
const CYCLES: [&str; 3] = ["udds", "hwfet", "us06"];
/// The statistics of each cycle, in column order (`time_in_gear_s`: seconds per gear, first gear
/// first, separated by spaces).
const CYCLE_FIELDS: [&str; 6] = [
    "engine_efficiency",
    "lockup_share",
    "upshifts",
    "downshifts",
    "trace_miss_s",
    "time_in_gear_s",
];

/// Writes the export: one row per variant with its technologies, sizing provenance (with the
/// reference's binding constraint and achieved 0-30, 0-60, 50-80 mph times, grade and top speeds,
/// which its dependents carry), figures and the run's provenance (study hash, simulator version,
/// worker, attempt). The rows are streamed from the store one at a time, in variant order; returns
/// the number written.
pub fn write_csv(study: &Study, store: Store, path: &Path) -> Result<usize> {
    let mut w =
        csv::Writer::from_path(path).with_context(|| format!("writing {}", path.display()))?;
    let mut header: Vec<String> = vec!["key".into()];
    header.extend(Dim::ALL.iter().map(|d| d.field().to_string()));
    header.extend(["sized_or_inherited", "reference", "powertrain_kind"].map(String::from));
    header.extend(Knob::ALL.iter().map(|k| k.name().to_string()));
    header.extend(
        [
            "curb_mass_kg",
            "test_mass_kg",
            "binding_constraint",
            "zero_to_thirty_s",
            "zero_to_sixty_s",
            "fifty_to_eighty_s",
            "grade_speed_mph",
            "top_speed_mph",
            "label_procedure",
            "ftp_gal_per_100mi",
            "hwfet_gal_per_100mi",
            "combined_gal_per_100mi",
            "ftp_mpg",
            "hwfet_mpg",
            "combined_mpg",
            "us06_mpg",
            "combined_co2_g_per_mi",
            "combined_battery_wh_per_mi",
            "soc_start",
            "soc_end",
            "uf_city_gal_per_100mi",
            "uf_highway_gal_per_100mi",
            "uf_combined_gal_per_100mi",
            "uf_city_battery_wh_per_mi",
            "uf_highway_battery_wh_per_mi",
            "uf_combined_battery_wh_per_mi",
            "uf_city_wall_wh_per_mi",
            "uf_highway_wall_wh_per_mi",
            "uf_combined_wall_wh_per_mi",
            "aer_mi",
            "utility_factor",
            "bev_range_mi",
            "bev_udds_battery_wh_per_mi",
            "bev_hwfet_battery_wh_per_mi",
            "bev_combined_battery_wh_per_mi",
            "bev_udds_wall_wh_per_mi",
            "bev_hwfet_wall_wh_per_mi",
            "bev_combined_wall_wh_per_mi",
            "trace_miss_s",
            "study_hash",
            "simulator",
            "worker",
            "attempt",
            "epoch",
            "committed_unix_ns",
        ]
        .map(String::from),
    );
    // Each cycle's statistics, in columns of their own.
    for c in CYCLES {
        for f in CYCLE_FIELDS {
            header.push(format!("{c}_{f}"));
        }
    }
    w.write_record(&header)?;
    let opt = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x}"));
    let mut rows = 0;
    store.scan(|idx, stored| -> Result<()> {
        let v = study
            .variants
            .get(idx as usize)
            .with_context(|| format!("the store holds variant #{idx}, which the study has not"))?;
        let r = &stored.result;
        let mut row = vec![r.key.clone()];
        row.extend((0..Dim::ALL.len()).map(|d| study.names[d][v.dims[d] as usize].clone()));
        row.push(if r.inherited_from.is_some() {
            "inherited".into()
        } else {
            "sized".into()
        });
        row.push(r.inherited_from.clone().unwrap_or_default());
        row.push(r.powertrain.clone());
        row.extend(Knob::ALL.iter().map(|k| opt(r.sized.get(*k))));
        row.push(format!("{}", r.curb_mass_kg));
        row.push(format!("{}", r.test_mass_kg));
        // The reference's binding constraint and achieved figures, carried by its dependents.
        let binding = r.sizing.map(|f| f.binding).or(r.binding);
        row.push(binding.map_or(String::new(), |b| format!("{b:?}")));
        let f = r.sizing;
        for x in [
            f.map(|f| f.zero_to_thirty_s),
            f.map(|f| f.zero_to_sixty_s),
            f.map(|f| f.fifty_to_eighty_s),
            f.map(|f| f.grade_speed_mph),
            f.map(|f| f.top_speed_mph),
        ] {
            row.push(opt(x));
        }
        // The label figures: the two-cycle record, a hybrid's charge-sustaining one, or a BEV's
        // multi-cycle test.
        let mct = r.record(RecordKind::MultiCycle);
        let label = r.two_cycle().or(mct);
        row.push(label.map_or(String::new(), |l| l.procedure.to_string()));
        let fuel = label.map(|l| l.fuel_gal_per_100mi).unwrap_or_default();
        let mpg = label.map(|l| l.mpg).unwrap_or_default();
        let us06 = r.record(RecordKind::Us06).and_then(|u| u.mpg.combined);
        for x in [
            fuel.city,
            fuel.highway,
            fuel.combined,
            mpg.city,
            mpg.highway,
            mpg.combined,
            us06,
            label.and_then(|l| l.co2_g_per_mi.combined),
            label.and_then(|l| l.battery_wh_per_mi.combined),
            label.and_then(|l| l.soc_start),
            label.and_then(|l| l.soc_end),
        ] {
            row.push(opt(x));
        }
        // A plug-in's utility-factor weighted figures (Eq 17-18).
        let cd = r.record(RecordKind::ChargeDepleting);
        for split in [
            cd.map(|c| c.fuel_gal_per_100mi),
            cd.map(|c| c.battery_wh_per_mi),
            cd.map(|c| c.wall_wh_per_mi),
        ] {
            let s = split.unwrap_or_default();
            for (_, x) in s.parts() {
                row.push(opt(x));
            }
        }
        row.push(opt(cd.and_then(|c| c.aer_mi)));
        row.push(opt(cd.and_then(|c| c.utility_factor)));
        // A BEV's J1634 range and consumption (Eq 19).
        row.push(opt(mct.and_then(|m| m.aer_mi)));
        for split in [
            mct.map(|m| m.battery_wh_per_mi),
            mct.map(|m| m.wall_wh_per_mi),
        ] {
            for (_, x) in split.unwrap_or_default().parts() {
                row.push(opt(x));
            }
        }
        row.push(format!("{}", r.trace_miss_s));
        row.push(format!("{:016x}", study.hash));
        row.push(r.simulator.clone());
        row.push(stored.worker.clone());
        row.push(stored.attempt.to_string());
        row.push(stored.epoch.to_string());
        row.push(stored.committed_unix_ns.to_string());
        for c in CYCLES {
            match r.cycles.iter().find(|s| s.cycle == c) {
                Some(s) => {
                    row.push(format!("{}", s.engine_efficiency));
                    row.push(format!("{}", s.lockup_share));
                    row.push(s.upshifts.to_string());
                    row.push(s.downshifts.to_string());
                    row.push(format!("{}", s.trace_miss_s));
                    row.push(
                        s.time_in_gear_s
                            .iter()
                            .map(|t| format!("{t}"))
                            .collect::<Vec<_>>()
                            .join(" "),
                    );
                }
                None => row.extend(std::iter::repeat_n(String::new(), CYCLE_FIELDS.len())),
            }
        }
        w.write_record(&row)?;
        rows += 1;
        Ok(())
    })?;
    w.flush()?;
    Ok(rows)
}
