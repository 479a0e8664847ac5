//! The two-worker localhost harness: a head and two worker processes on loopback run the demo
//! study (294 variants, 18 references) — once with the real simcore, once with the fake runner
//! whose attempts log shows when each job started; and the demo in process with the maths
//! library's CPU-specific code masked, to the bit the same.

use std::time::Duration;

use cafesim_tests::{dispatches, fake_runner, serial, Attempts, Harness, Setup};

const EXE: &str = env!("CARGO_BIN_EXE_cafesim-under-test");
const DEMO: &str = include_str!("../../studies/demo.toml");
/// The demo study, its results from the fake runner.
const FAKE_DEMO: &str = concat!(
    "simulator = \"fake\"\n",
    include_str!("../../studies/demo.toml")
);

#[test]
fn two_workers_run_the_demo_with_simcore_and_store_every_variant_once() {
    let _g = serial();
    let mut h = Harness::new(EXE);
    let study = h.write("demo.toml", DEMO);
    let data = h.path("data");
    let (mut head, url) = h.head(&data, Some(&study), 0, &[]);
    let mut w1 = h.worker(&url, "w1", &[], None);
    let mut w2 = h.worker(&url, "w2", &[], None);
    let st = head.expect_exit(Duration::from_secs(240));
    assert!(st.success(), "head: {st}\n{}", head.log());
    // At the end the head drains its workers: both leave cleanly.
    for w in [&mut w1, &mut w2] {
        let s = w.expect_exit(Duration::from_secs(30));
        assert!(s.success(), "{}: {s}\n{}", w.name, w.log());
    }
    let export = h.export(&data);
    let rows = export.by_key();
    assert_eq!(export.rows.len(), 294, "one row per variant");
    assert_eq!(rows.len(), 294);
    let sized: Vec<_> = rows
        .values()
        .filter(|r| r["sized_or_inherited"] == "sized")
        .collect();
    assert_eq!(sized.len(), 18);
    // Inherited rows carry their reference's sized values, to the bit (the export prints
    // shortest round-trip decimals).
    for r in rows
        .values()
        .filter(|r| r["sized_or_inherited"] == "inherited")
    {
        let reference = &rows[&r["reference"]];
        assert_eq!(reference["sized_or_inherited"], "sized");
        // Every sized value: a parallel HEV's or PHEV's machine and battery too.
        for c in [
            "engine_power_kw",
            "engine_mass_kg",
            "motor_power_kw",
            "battery_energy_kwh",
            "battery_power_kw",
            "battery_mass_kg",
            "battery_cost_usd",
        ] {
            assert_eq!(r[c], reference[c], "{} {c}", r["key"]);
        }
    }
    // Both workers did work, and the combined figure obeys Eq 3 in every row.
    for w in ["w1", "w2"] {
        assert!(
            rows.values().any(|r| r["worker"] == w),
            "{w} stored nothing"
        );
    }
    for r in rows.values() {
        let f = |c: &str| r[c].parse::<f64>().unwrap();
        let combined = 0.55 * f("ftp_gal_per_100mi") + 0.45 * f("hwfet_gal_per_100mi");
        assert!(
            (combined - f("combined_gal_per_100mi")).abs() < 1e-12,
            "{}",
            r["key"]
        );
    }
}

#[test]
fn references_are_stored_before_any_of_their_dependents_starts() {
    let _g = serial();
    let Setup {
        mut h,
        study,
        data,
        log,
        log_s,
    } = Harness::with_study(EXE, "demo.toml", FAKE_DEMO);
    let fake = fake_runner(&log_s, "5");
    h.head_log = "info,cafesim_head::server::event_loop=debug".into();
    let (mut head, url) = h.head(&data, Some(&study), 0, &[]);
    let _w1 = h.fake_worker(&url, "w1", &fake, None);
    let _w2 = h.fake_worker(&url, "w2", &fake, None);
    let st = head.expect_exit(Duration::from_secs(120));
    assert!(st.success(), "head: {st}\n{}", head.log());
    let rows = h.export(&data).by_key();
    assert_eq!(rows.len(), 294);
    let attempts = Attempts::read(&log);
    let starts = attempts.starts_by_key();
    assert_eq!(starts.len(), 294, "every variant ran");
    // The head's own dispatch log: every dependent was dispatched after its reference's commit.
    let key_of: std::collections::HashMap<u64, &str> = attempts
        .lines
        .iter()
        .map(|l| (l.job, l.key.as_str()))
        .collect();
    let sent = dispatches(&head.log());
    assert!(sent.len() >= 294, "{} dispatches logged", sent.len());
    for (job, at) in &sent {
        let r = &rows[key_of[job]];
        if r["sized_or_inherited"] == "inherited" {
            let committed: u128 = rows[&r["reference"]]["committed_unix_ns"].parse().unwrap();
            assert!(
                *at > committed,
                "{} dispatched at {at}, its reference stored at {committed}",
                r["key"]
            );
        }
    }
    for l in attempts.events("start") {
        let r = &rows[&l.key];
        if r["sized_or_inherited"] == "inherited" {
            let reference = &rows[&r["reference"]];
            let committed: u128 = reference["committed_unix_ns"].parse().unwrap();
            assert!(
                l.unix_ns > committed,
                "{} started at {} before its reference {} was stored at {committed}",
                l.key,
                l.unix_ns,
                r["reference"]
            );
            // The fake dependent reports what it inherited: its reference's stored power.
            assert_eq!(r["engine_power_kw"], reference["engine_power_kw"]);
        }
    }
}

/// Bitwise-identical results on any worker, whatever its CPU: glibc picks its `pow`, `exp` and
/// `sin` by the CPU's features at run time (FMA, AVX2), so a worker without them would compute
/// through other code. The demo run, and the stop-start study's conventional, micro-HEV and BISG
/// vehicles (batteries, machines), with those features masked (`GLIBC_TUNABLES`, which glibc reads
/// at start-up; another C library ignores it and the two runs are the same build on the same path)
/// give every result column of the default run to the bit; only the provenance columns (commit
/// time) differ.
#[test]
fn results_are_the_same_to_the_bit_with_the_cpu_features_of_the_maths_library_masked() {
    let _g = serial();
    let h = Harness::new(EXE);
    for (name, text, variants) in [
        ("demo", DEMO, 294),
        (
            "stop-start",
            include_str!("../../studies/stop-start.toml"),
            24,
        ),
    ] {
        let study = h.write(&format!("{name}.toml"), text);
        let run = |data_name: &str, tunables: Option<&str>| {
            let data = h.path(&format!("{name}-{data_name}"));
            let mut cmd = std::process::Command::new(EXE);
            cmd.args(["run", &study.display().to_string(), "--data"])
                .arg(&data)
                .args(["--in-process", "--workers", "2"]);
            if let Some(t) = tunables {
                cmd.env("GLIBC_TUNABLES", t);
            }
            let out = cmd.output().expect("running cafesim");
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            cafesim_tests::Export::read(&data.join("results.csv")).by_key()
        };
        let default = run("default", None);
        let masked = run(
            "masked",
            Some("glibc.cpu.hwcaps=-AVX2_Usable,-FMA_Usable,-AVX2,-FMA,-AVX512F"),
        );
        assert_eq!(default.len(), variants, "{name}");
        assert_eq!(masked.len(), variants, "{name}");
        for (key, a) in &default {
            let b = &masked[key];
            for (col, v) in a {
                if col == "committed_unix_ns" {
                    continue;
                }
                assert_eq!(v, &b[col], "{name}: {key}: {col}");
            }
        }
    }
}
