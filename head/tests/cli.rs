//! The command line as a user runs it: the example vehicle on the two-cycle procedure, JSON output,
//! determinism, and clear errors on bad input.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn cafesim(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_cafesim"))
        .args(args)
        .current_dir(repo())
        .output()
        .expect("runs")
}

#[test]
fn simulate_json_has_the_procedure_figures_and_is_deterministic() {
    let args = [
        "simulate",
        "examples/midsize_base.toml",
        "--procedure",
        "epa2cycle",
        "--json",
    ];
    let a = cafesim(&args);
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    let v: serde_json::Value = serde_json::from_slice(&a.stdout).expect("one JSON object");
    let (ftp, hwy, comb) = (
        v["ftp_mpg"].as_f64().unwrap(),
        v["hwfet_mpg"].as_f64().unwrap(),
        v["combined_mpg"].as_f64().unwrap(),
    );
    // Eq 3 is a harmonic (fuel-consumption) weighting.
    let expect = 1.0 / (0.55 / ftp + 0.45 / hwy);
    assert!((comb - expect).abs() < 1e-6 * comb, "{comb} vs {expect}");
    assert!(v["shifts"]["udds"]["up"].as_u64().unwrap() > 0);
    assert!(v["trace_miss_s"]["hwfet"].is_number());
    let b = cafesim(&args);
    assert_eq!(a.stdout, b.stdout, "same input, same bytes");
}

#[test]
fn us06_and_a_user_trace_run() {
    let o = cafesim(&[
        "simulate",
        "examples/midsize_base.toml",
        "--procedure",
        "us06",
        "--json",
    ]);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["us06_mpg"].is_number());
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("ramp.csv");
    std::fs::write(&trace, "time_s,speed_mph\n0,0\n10,30\n40,30\n50,0\n").unwrap();
    let rec = dir.path().join("rec.csv");
    let o = cafesim(&[
        "simulate",
        "examples/midsize_base.toml",
        "--trace",
        trace.to_str().unwrap(),
        "--record",
        rec.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // 0.5·10 s·30 mph + 30 s·30 mph + 0.5·10 s·30 mph = 0.333 mi.
    let d = v["cycles"][0]["distance_mi"].as_f64().unwrap();
    assert!((d - 1.0 / 3.0).abs() < 0.005, "{d} mi");
    let rows = std::fs::read_to_string(&rec).unwrap().lines().count();
    assert_eq!(rows, 1 + 500, "header + one row per 0.1 s step");
}

#[test]
fn bad_inputs_fail_with_a_message_naming_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "time_s,speed_mph\n0,0\n1,-5\n").unwrap();
    let o = cafesim(&[
        "simulate",
        "examples/midsize_base.toml",
        "--trace",
        bad.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("line 3") && err.contains("negative"), "{err}");
    let car = dir.path().join("car.toml");
    std::fs::write(&car, "class = \"midsize\"\n[engine]\ncatalog = \"eng01\"\nturbo = true\n[transmission]\ncatalog = \"6AU\"\n").unwrap();
    let o = cafesim(&["simulate", car.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("turbo"));
    let o = cafesim(&[
        "simulate",
        "examples/midsize_base.toml",
        "--procedure",
        "nedc",
    ]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("epa2cycle"));
}

#[test]
fn size_prints_the_binding_constraint() {
    let o = cafesim(&["size", "examples/midsize_base.toml", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["binding"].is_string());
    let p = v["engine_power_kw"].as_f64().unwrap();
    // Mass follows the NA engine regression of the report.
    assert!((v["engine_mass_kg"].as_f64().unwrap() - (0.494526 * p + 58.7248)).abs() < 1e-9);
}

#[test]
fn plan_check_sizing_sizes_every_reference_to_table_73() {
    let o = cafesim(&["plan", "studies/demo.toml", "--check-sizing", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // The demo's 18 references (two classes, four engines, two sized MR levels of conventional
    // vehicles; the midsize eng01 parallel HEV and PHEV20), none failed.
    assert_eq!(
        (v["references"].as_u64(), v["failed"].as_u64()),
        (Some(18), Some(0))
    );
    for r in v["references_sized"].as_array().unwrap() {
        let key = r["key"].as_str().unwrap();
        // Table 73: midsize base 9 s, pickup base 7 s, for both times.
        let target = if key.starts_with("midsize/") {
            9.0
        } else {
            7.0
        };
        let (t060, t5080) = (
            r["zero_to_sixty_s"].as_f64().unwrap(),
            r["fifty_to_eighty_s"].as_f64().unwrap(),
        );
        assert!(t060.max(t5080) <= target + 0.1 + 1e-9, "{key}");
        // The binding acceleration within 0.1 s of its target (the grade or the top speed may
        // need more power and leave both faster).
        let t = match r["binding"].as_str().unwrap() {
            "zero_to_sixty" => Some(t060),
            "fifty_to_eighty" => Some(t5080),
            _ => None,
        };
        if let Some(t) = t {
            assert!((t - target).abs() <= 0.1 + 1e-9, "{key}: {t} s");
        }
    }
}

#[test]
fn catalog_lists_every_engine_of_tables_64_and_67() {
    let o = cafesim(&["catalog", "engines", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = v.as_array().unwrap();
    assert_eq!(
        rows.len(),
        32 + 8,
        "Table 64 has 32 engines, Table 67 has 8"
    );
    let find = |n: &str| {
        rows.iter()
            .find(|r| r["name"] == n)
            .unwrap_or_else(|| panic!("{n} missing"))
    };
    assert_eq!(find("eng01")["ref_peak_power_kw"], 108.0);
    assert_eq!(find("eng23b")["ref_displacement_l"], 2.0);
    assert_eq!(find("eng4a")["ref_peak_power_kw"], 324.0);
    assert_eq!(find("eng1c")["ref_displacement_l"], 6.7);
    for what in ["transmissions", "classes", "levels"] {
        let o = cafesim(&["catalog", what]);
        assert!(o.status.success(), "{what}");
        assert!(
            String::from_utf8_lossy(&o.stdout).lines().count() > 5,
            "{what}"
        );
    }
}

#[test]
fn catalog_engine_writes_its_map_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let (map, png) = (dir.path().join("e.csv"), dir.path().join("e.png"));
    let o = cafesim(&[
        "catalog",
        "engine",
        "eng12",
        "--map",
        map.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&map).unwrap();
    assert!(
        text.lines().any(|l| l.starts_with("speed_rpm")),
        "CSV header"
    );
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let o = cafesim(&["catalog", "engine", "eng99", "--map", map.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("eng99"));
}

#[test]
fn run_writes_one_row_per_variant_and_dependents_carry_their_reference_power() {
    let dir = tempfile::tempdir().unwrap();
    let o = cafesim(&[
        "run",
        "studies/demo.toml",
        "--data",
        dir.path().to_str().unwrap(),
        "--workers",
        "2",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut r = csv::Reader::from_path(dir.path().join("results.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(rows.len(), 294, "one row per variant of the demo study");
    let keys: std::collections::HashSet<&str> = rows.iter().map(|r| &r[0]).collect();
    assert_eq!(keys.len(), rows.len(), "exactly one result per variant");
    let power: std::collections::HashMap<&str, &str> = rows
        .iter()
        .map(|r| (&r[0], &r[col("engine_power_kw")]))
        .collect();
    // The reference's sizing figures and binding constraint, which its dependents carry.
    let sized_cols = [
        "binding_constraint",
        "zero_to_thirty_s",
        "zero_to_sixty_s",
        "fifty_to_eighty_s",
        "grade_speed_mph",
        "top_speed_mph",
    ];
    let figures = |r: &csv::StringRecord| -> Vec<String> {
        sized_cols.iter().map(|c| r[col(c)].to_string()).collect()
    };
    let by_key: std::collections::HashMap<&str, Vec<String>> =
        rows.iter().map(|r| (&r[0], figures(r))).collect();
    let mut inherited = 0;
    for row in &rows {
        if &row[col("sized_or_inherited")] == "inherited" {
            inherited += 1;
            let reference = &row[col("reference")];
            assert_eq!(
                power[&row[0]], power[reference],
                "{} inherits {}",
                &row[0], reference
            );
            assert_eq!(by_key[&row[0]], by_key[reference], "{} carries", &row[0]);
        } else {
            assert!(row[col("binding_constraint")].len() > 3);
            // A reference sized to an acceleration target meets it within 0.1 s (Table 73:
            // 9 s for midsize base, the demo's class).
            let t060: f64 = row[col("zero_to_sixty_s")].parse().unwrap();
            let t5080: f64 = row[col("fifty_to_eighty_s")].parse().unwrap();
            let t030: f64 = row[col("zero_to_thirty_s")].parse().unwrap();
            assert!(t060.max(t5080) <= 9.1 && t030 < t060, "{}", &row[0]);
            let top: f64 = row[col("top_speed_mph")].parse().unwrap();
            assert!(top > 100.0, "{} top speed {top}", &row[0]);
        }
    }
    assert_eq!(inherited, 294 - 18);
}

#[test]
fn a_stored_run_resumes_without_rerunning_and_refuses_another_study() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().to_str().unwrap();
    let o = cafesim(&["run", "studies/demo.toml", "--data", data]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let first = std::fs::read(dir.path().join("results.csv")).unwrap();
    let o = cafesim(&["run", "studies/demo.toml", "--data", data]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("294 of 294 variants stored (0 by this run"),
        "{text}"
    );
    assert_eq!(
        std::fs::read(dir.path().join("results.csv")).unwrap(),
        first,
        "same export"
    );
    let out = dir.path().join("export.csv");
    let o = cafesim(&[
        "export",
        "--data",
        data,
        "--format",
        "csv",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert_eq!(std::fs::read(&out).unwrap(), first);
    let o = cafesim(&["status", "--data", data]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("294 of 294 variants stored"));
    let o = cafesim(&["run", "studies/ldv-conventional.toml", "--data", data]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("belongs to study `demo`"));
}

#[test]
fn plan_counts_the_full_light_duty_tree() {
    let o = cafesim(&["plan", "studies/ldv-conventional.toml", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["variants"], 520_800);
    assert_eq!(v["references"], 1240);
    assert_eq!(v["cycles"], 2 * 520_800);
    let o = cafesim(&["plan", "tests/does-not-exist.toml"]);
    assert!(!o.status.success());
}

#[test]
fn a_step_outside_zero_to_one_second_is_refused_naming_the_option() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().to_str().unwrap();
    for step in ["100", "1.5", "0", "-0.1", "NaN"] {
        let step = format!("--step={step}");
        for args in [
            vec!["simulate", "examples/midsize_base.toml", &step],
            vec![
                "run",
                "studies/demo.toml",
                "--in-process",
                "--data",
                data,
                &step,
            ],
        ] {
            let o = cafesim(&args);
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(
                !o.status.success() && err.contains("--step") && err.contains("(0, 1] s"),
                "{args:?}: {err}"
            );
        }
    }
}

#[test]
fn inputs_that_are_not_regular_files_or_are_too_large_are_refused_before_reading() {
    let dir = tempfile::tempdir().unwrap();
    let car = dir.path().join("car.toml");
    std::fs::write(
        &car,
        "name = \"m\"\nclass = \"midsize\"\nperformance = \"base\"\n[engine]\nmap_csv = \"/dev/zero\"\n[transmission]\ncatalog = \"6AU\"\n",
    )
    .unwrap();
    // 1 byte above the 16 MiB limit, sparse: nothing is written.
    let big = dir.path().join("big.csv");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(16 * 1024 * 1024 + 1)
        .unwrap();
    let d = dir.path().to_str().unwrap();
    let data = dir.path().join("data");
    let data = data.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str, &str)> = vec![
        (vec!["simulate", "/dev/zero"], "/dev/zero", "a device"),
        (
            vec![
                "simulate",
                "examples/midsize_base.toml",
                "--trace",
                "/dev/zero",
            ],
            "/dev/zero",
            "a device",
        ),
        (
            vec!["simulate", car.to_str().unwrap()],
            "/dev/zero",
            "a device",
        ),
        (vec!["plan", "/dev/zero"], "/dev/zero", "a device"),
        (vec!["plan", d], d, "a directory"),
        (
            vec!["run", "/dev/zero", "--in-process", "--data", data],
            "/dev/zero",
            "a device",
        ),
        (
            vec!["run", "/dev/zero", "--data", data],
            "/dev/zero",
            "a device",
        ),
        (
            vec![
                "simulate",
                "examples/midsize_base.toml",
                "--trace",
                big.to_str().unwrap(),
            ],
            "big.csv",
            "16777217 bytes is more than the 16777216-byte (16 MiB) limit",
        ),
    ];
    for (args, file, why) in cases {
        let o = cafesim(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && err.contains(file) && err.contains(why),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn a_study_spelt_with_aliases_exports_each_physical_variant_once_under_its_catalog_key() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("aliases.toml");
    std::fs::write(
        &study,
        "name = \"aliases\"\nclasses = [\"Midsize\"]\nperformance = [\" base\"]\npowertrains = [\"CONV\"]\n\
         engines = [\"ENG01\"]\ntransmissions = [\"6au\", \"10AU+\"]\nmass_reduction = [\"mr00\"]\n\
         aero = [\"aero0\"]\nrolling = [\"Roll0\"]\nprocedures = [\"UDDS\"]\n",
    )
    .unwrap();
    let data = dir.path().join("data");
    let o = cafesim(&[
        "run",
        study.to_str().unwrap(),
        "--in-process",
        "--data",
        data.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut r = csv::Reader::from_path(data.join("results.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    let rows: Vec<(String, String)> = r
        .records()
        .map(|x| {
            let x = x.unwrap();
            (x[0].to_string(), x[col("reference")].to_string())
        })
        .collect();
    let reference = "midsize/base/conv/eng01/6AU/MR0/AERO0/ROLL0";
    let dependent = "midsize/base/conv/eng01/10AUp/MR0/AERO0/ROLL0";
    let keys: Vec<&str> = rows.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(keys.len(), 2, "{rows:?}");
    assert!(
        keys.contains(&reference) && keys.contains(&dependent),
        "{rows:?}"
    );
    let dep = rows.iter().find(|(k, _)| k == dependent).unwrap();
    assert_eq!(
        dep.1, reference,
        "the 10AUp variant inherits from the 6AU one"
    );
    // Two spellings of one transmission are one physical variant: refused, not run twice.
    let dup = dir.path().join("dup.toml");
    std::fs::write(
        &dup,
        std::fs::read_to_string(&study)
            .unwrap()
            .replace("[\"6au\", \"10AU+\"]", "[\"6au\", \"10AU+\", \"10AUp\"]"),
    )
    .unwrap();
    let o = cafesim(&["plan", dup.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("transmissions: `10AUp` and `10AU+` (line 6) are both `10AUp`"),
        "{err}"
    );
}

#[test]
fn plan_and_run_refuse_a_study_above_its_limit_or_with_nothing_left() {
    let dir = tempfile::tempdir().unwrap();
    let demo = std::fs::read_to_string(repo().join("studies/demo.toml")).unwrap();
    let big = dir.path().join("big.toml");
    std::fs::write(&big, format!("max_variants = 293\n{demo}")).unwrap();
    let empty = dir.path().join("empty.toml");
    std::fs::write(
        &empty,
        format!("{demo}[[exclude]]\nreason = \"nothing\"\nrolling = [\"ROLL0\", \"ROLL2\"]\n"),
    )
    .unwrap();
    let data = dir.path().join("data");
    let data = data.to_str().unwrap();
    for (study, why) in [
        (
            &big,
            "294 variants (864 combinations, 570 excluded), more than the limit of 293",
        ),
        (&empty, "every variant is excluded"),
    ] {
        let s = study.to_str().unwrap();
        for args in [
            vec!["plan", s],
            vec!["run", s, "--data", data],
            vec!["run", s, "--in-process", "--data", data],
        ] {
            let o = cafesim(&args);
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(!o.status.success() && err.contains(why), "{args:?}: {err}");
        }
    }
    assert!(!dir.path().join("data").exists(), "nothing was stored");
}

/// The stop-start study end to end in process: the plan counts each powertrain; every micro and
/// BISG row carries its conventional reference's engine power and mass to the bit and its
/// battery's catalog mass and cost (Tables 23-25); a BISG's label figures are charge-sustaining
/// within SAE J1711's 0.5 % of SOC; Eq 3 holds in every row.
#[test]
fn a_stop_start_study_runs_with_hybrids_inheriting_from_conventional_references() {
    let o = cafesim(&["plan", "studies/stop-start.toml"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        text.contains("conv       8 variants, 4 sized")
            && text.contains("micro      8 variants, 0 sized")
            && text.contains("bisg       8 variants, 0 sized"),
        "{text}"
    );
    let dir = tempfile::tempdir().unwrap();
    let o = cafesim(&[
        "run",
        "studies/stop-start.toml",
        "--in-process",
        "--data",
        dir.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut r = csv::Reader::from_path(dir.path().join("results.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(rows.len(), 24);
    let by_key: std::collections::HashMap<&str, &csv::StringRecord> =
        rows.iter().map(|r| (&r[0], r)).collect();
    let num = |r: &csv::StringRecord, c: &str| -> f64 { r[col(c)].parse().unwrap() };
    for row in &rows {
        let comb = 0.55 * num(row, "ftp_gal_per_100mi") + 0.45 * num(row, "hwfet_gal_per_100mi");
        assert!(
            (num(row, "combined_gal_per_100mi") - comb).abs() < 1e-12,
            "{}",
            &row[0]
        );
        let pt = row[col("powertrains")].to_string();
        if pt == "conv" {
            assert_eq!(&row[col("powertrain_kind")], "conventional");
            assert_eq!(&row[col("label_procedure")], "two_cycle");
            assert_eq!(&row[col("battery_mass_kg")], "");
            continue;
        }
        let reference = by_key[&row[col("reference")]];
        assert_eq!(&reference[col("powertrains")], "conv", "{}", &row[0]);
        for c in ["engine_power_kw", "engine_mass_kg"] {
            assert_eq!(&row[col(c)], &reference[col(c)], "{} {c}", &row[0]);
        }
        let twin = by_key[row[0].replace(&format!("/{pt}/"), "/conv/").as_str()];
        if pt == "bisg" {
            assert_eq!(&row[col("powertrain_kind")], "bisg");
            assert_eq!(&row[col("label_procedure")], "charge_sustaining");
            let (s0, s1) = (num(row, "soc_start"), num(row, "soc_end"));
            assert!((s1 - s0).abs() <= 0.005, "{}: SOC {s0} -> {s1}", &row[0]);
            assert_eq!(num(row, "motor_power_kw"), 10.0, "the report's 10 kW BISG");
            // Table 25 between 0.40 and 0.60 kWh at 7.69 kW: 9.4 and 11.4 kg, $294 and $319.
            let f = (0.403 - 0.40) / 0.20;
            assert!((num(row, "battery_mass_kg") - (9.4 + f * 2.0)).abs() < 1e-9);
            assert!((num(row, "battery_cost_usd") - (294.0 + f * 25.0)).abs() < 1e-9);
            assert!(num(row, "ftp_mpg") > num(twin, "ftp_mpg"), "{}", &row[0]);
            continue;
        }
        assert_eq!(&row[col("label_procedure")], "two_cycle");
        assert_eq!(&row[col("powertrain_kind")], "micro");
        assert_eq!(num(row, "battery_cost_usd"), 113.0, "Table 23");
        let class_battery_kg = if row[0].starts_with("midsize") {
            18.0
        } else {
            20.0
        };
        assert_eq!(
            num(row, "battery_mass_kg"),
            class_battery_kg,
            "Table 24 (gasoline)"
        );
        // The same vehicle with and without stop-start: the micro-HEV is the battery heavier.
        assert!(
            (num(row, "curb_mass_kg") - num(twin, "curb_mass_kg") - class_battery_kg).abs() < 1e-9,
            "{}",
            &row[0]
        );
        assert!(num(row, "ftp_mpg") > num(twin, "ftp_mpg"), "{}", &row[0]);
        // What the 12 V battery still owes at the end of the cycles is at most a stop's worth.
        let owed = num(row, "combined_battery_wh_per_mi");
        assert!((0.0..1.0).contains(&owed), "{}: {owed} Wh/mi", &row[0]);
    }
}

/// The hybrids study end to end in process: parallel HEVs and PHEV20/50 are sized as references of
/// their own (report "Inheritance", Figures 224-227), micro and BISG hybrids take the conventional
/// reference's; every dependent row carries every sized value of its reference to the bit (engine
/// kW and kg, motor kW, battery kWh, kW, kg and USD); a parallel HEV's machine lies in the report's
/// 19-45 kW for light-duty parallel HEVs and its engine is at least 70 % of the conventional
/// reference's; a plug-in's AER on the test cycles is its design range over EPA's 0.7 adjustment
/// (the pack was sized for the design range on adjusted energies), and its UF-weighted fuel is
/// below its charge-sustaining fuel.
#[test]
fn a_hybrids_study_sizes_parallel_references_and_dependents_inherit_every_knob() {
    let o = cafesim(&["plan", "studies/hybrids.toml"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for pt in ["par_hev", "par_phev20", "par_phev50"] {
        assert!(
            text.contains(&format!("{pt:<10} 8 variants, 4 sized")),
            "{text}"
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let o = cafesim(&[
        "run",
        "studies/hybrids.toml",
        "--in-process",
        "--data",
        dir.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut r = csv::Reader::from_path(dir.path().join("results.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(rows.len(), 48);
    let by_key: std::collections::HashMap<&str, &csv::StringRecord> =
        rows.iter().map(|r| (&r[0], r)).collect();
    let num = |r: &csv::StringRecord, c: &str| -> f64 { r[col(c)].parse().unwrap() };
    let knobs = [
        "engine_power_kw",
        "engine_mass_kg",
        "motor_power_kw",
        "battery_energy_kwh",
        "battery_power_kw",
        "battery_mass_kg",
        "battery_cost_usd",
    ];
    let mut dependents = 0;
    for row in &rows {
        let pt = row[col("powertrains")].to_string();
        if !row[col("reference")].is_empty() {
            let reference = by_key[&row[col("reference")]];
            let own = matches!(pt.as_str(), "par_hev" | "par_phev20" | "par_phev50");
            let expected_pt = if own { pt.as_str() } else { "conv" };
            assert_eq!(&reference[col("powertrains")], expected_pt, "{}", &row[0]);
            let carried: &[&str] = if own { &knobs } else { &knobs[..2] };
            for c in carried {
                assert_eq!(&row[col(c)], &reference[col(c)], "{} {c}", &row[0]);
            }
            dependents += 1;
            continue;
        }
        if pt == "par_hev" {
            let m = num(row, "motor_power_kw");
            assert!((19.0..=45.0).contains(&m), "{}: {m} kW", &row[0]);
            let conv = by_key[row[0].replace("/par_hev/", "/conv/").as_str()];
            assert!(
                num(row, "engine_power_kw") >= 0.7 * num(conv, "engine_power_kw"),
                "{}",
                &row[0]
            );
            assert!(num(row, "combined_mpg") > num(conv, "combined_mpg"));
            assert_eq!(&row[col("label_procedure")], "charge_sustaining");
        }
        if let Some(design) = pt.strip_prefix("par_phev") {
            let design: f64 = design.parse().unwrap();
            let aer = num(row, "aer_mi");
            assert!(
                (aer / (design / 0.7) - 1.0).abs() < 0.15,
                "{}: AER {aer} mi for a {design} mi design",
                &row[0]
            );
            assert!(num(row, "uf_combined_gal_per_100mi") < num(row, "combined_gal_per_100mi"));
            let uf = num(row, "utility_factor");
            assert!(uf > 0.0 && uf < 1.0, "{uf}");
        }
    }
    assert_eq!(dependents, 48 - 16);
}

/// BEVs end to end in process: each range's reference is sized on its own (machine for the
/// acceleration targets or the US06, pack for the range on adjusted energy), the MR2 dependent
/// carries every sized value of its reference to the bit, and each row's J1634 combined range
/// over EPA's 0.7 is its design range (the pack was sized for it), with no fuel.
#[test]
fn a_bev_study_sizes_each_range_and_its_test_range_is_the_design_range() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("bev.toml");
    std::fs::write(
        &study,
        "name = \"bev-e2e\"\nclasses = [\"midsize\", \"pickup\"]\nperformance = [\"base\"]\n\
         powertrains = [\"bev150\", \"bev300\"]\nmass_reduction = [\"MR0\", \"MR2\"]\n\
         aero = [\"AERO0\"]\nrolling = [\"ROLL0\"]\nprocedures = [\"epa2cycle\"]\n",
    )
    .unwrap();
    let data = dir.path().join("data");
    let o = cafesim(&[
        "run",
        study.to_str().unwrap(),
        "--in-process",
        "--data",
        data.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut r = csv::Reader::from_path(data.join("results.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(rows.len(), 8);
    let by_key: std::collections::HashMap<&str, &csv::StringRecord> =
        rows.iter().map(|r| (&r[0], r)).collect();
    let num = |r: &csv::StringRecord, c: &str| -> f64 { r[col(c)].parse().unwrap() };
    for row in &rows {
        let key = &row[0];
        assert!(key.contains("/none/none/"), "{key}");
        assert_eq!(&row[col("label_procedure")], "multi_cycle", "{key}");
        assert_eq!(num(row, "combined_gal_per_100mi"), 0.0, "{key}");
        assert!(row[col("engine_power_kw")].is_empty(), "{key}: no engine");
        if !row[col("reference")].is_empty() {
            let reference = by_key[&row[col("reference")]];
            assert_eq!(
                &row[col("reference")],
                key.replace("/MR2/", "/MR0/").as_str()
            );
            for c in [
                "motor_power_kw",
                "battery_energy_kwh",
                "battery_power_kw",
                "battery_mass_kg",
                "battery_cost_usd",
            ] {
                assert_eq!(&row[col(c)], &reference[col(c)], "{key} {c}");
            }
            continue;
        }
        let design: f64 = row[col("powertrains")]
            .strip_prefix("bev")
            .unwrap()
            .parse()
            .unwrap();
        let range = num(row, "bev_range_mi");
        assert!(
            (0.7 * range / design - 1.0).abs() < 0.02,
            "{key}: {range} mi for a {design} mi design"
        );
        // The wall takes the battery's and the charger's efficiencies (Eq 19).
        let (dc, ac) = (
            num(row, "bev_combined_battery_wh_per_mi"),
            num(row, "bev_combined_wall_wh_per_mi"),
        );
        assert!((ac * 0.99 * 0.88 / dc - 1.0).abs() < 1e-9, "{key}");
    }
}
