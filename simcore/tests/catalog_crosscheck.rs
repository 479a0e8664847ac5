//! The catalog against the report's tables in `../shared/data/seed-tables/`: every embedded copy is
//! byte-identical, and every typed value the catalog serves equals the table's cell as printed.
//! Skipped (with a message) where the shared folder is absent, as it is for users.

use std::path::{Path, PathBuf};

use simcore::catalog::classes::{
    cold_start_penalty, lugging_speed_radps, ClassData, Performance, VehicleClass,
};
use simcore::catalog::hdpuv::{self, HdClass, HdClassData, Purpose};
use simcore::catalog::levels::{Fleet, LevelEffect};
use simcore::catalog::{engines, transmissions};

/// (file, column, the catalog value that column holds).
type Field<T> = (&'static str, &'static str, fn(&T) -> f64);

fn shared() -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data/seed-tables");
    if p.is_dir() {
        Some(p)
    } else {
        eprintln!(
            "skipped: {} not found (the shared data is for developers and CI)",
            p.display()
        );
        None
    }
}

fn read(dir: &Path, file: &str) -> Vec<csv::StringRecord> {
    let mut r = csv::Reader::from_path(dir.join(file)).unwrap();
    let mut rows = vec![r.headers().unwrap().clone()];
    rows.extend(r.records().map(|x| x.unwrap()));
    rows
}

fn col(rows: &[csv::StringRecord], name: &str) -> usize {
    rows[0]
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

fn num(s: &str) -> f64 {
    s.trim()
        .parse()
        .unwrap_or_else(|_| panic!("`{s}` is not a number"))
}

#[test]
fn embedded_copies_are_the_seed_tables() {
    let Some(dir) = shared() else { return };
    let ours = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/catalog");
    let mut n = 0;
    for e in std::fs::read_dir(&ours).unwrap() {
        let p = e.unwrap().path();
        if p.extension().and_then(|x| x.to_str()) != Some("csv") {
            continue;
        }
        let name = p.file_name().unwrap();
        let theirs = std::fs::read(dir.join(name))
            .unwrap_or_else(|_| panic!("{name:?} is not a seed table"));
        assert_eq!(
            std::fs::read(&p).unwrap(),
            theirs,
            "{name:?} differs from the seed table"
        );
        n += 1;
    }
    assert!(n >= 25, "only {n} tables embedded");
}

#[test]
fn class_values_equal_the_tables() {
    let Some(dir) = shared() else { return };
    let tables: [Field<ClassData>; 12] = [
        ("t40_ldv_drag_coefficient.csv", "drag_coefficient", |c| c.cd),
        ("t41_ldv_frontal_area.csv", "frontal_area_m2", |c| {
            c.frontal_area_m2
        }),
        (
            "t43_ldv_effective_wheel_radius.csv",
            "effective_wheel_radius_m",
            |c| c.wheel_radius_m,
        ),
        ("t47_ldv_body_weight.csv", "body_mass_kg", |c| {
            c.glider.body_kg
        }),
        ("t48_ldv_chassis_weight.csv", "chassis_mass_kg", |c| {
            c.glider.chassis_kg
        }),
        ("t49_ldv_interior_weight.csv", "interior_mass_kg", |c| {
            c.glider.interior_kg
        }),
        (
            "t50_ldv_safety_system_weight.csv",
            "safety_system_mass_kg",
            |c| c.glider.safety_kg,
        ),
        (
            "t51_ldv_thermal_system_weight.csv",
            "thermal_system_mass_kg",
            |c| c.glider.thermal_kg,
        ),
        (
            "t52_ldv_brake_mechanism_weight.csv",
            "brake_mechanism_mass_kg",
            |c| c.glider.brakes_kg,
        ),
        (
            "t53_ldv_steering_system_weight.csv",
            "steering_system_mass_kg",
            |c| c.glider.steering_kg,
        ),
        (
            "t54_ldv_electrical_accessories_weight.csv",
            "electrical_accessories_mass_kg",
            |c| c.glider.electrical_kg,
        ),
        (
            "t71_ldv_base_accessory_load.csv",
            "accessory_load_conventional_w",
            |c| c.accessory_conventional_w,
        ),
    ];
    for (file, column, get) in tables {
        let rows = read(&dir, file);
        let c = col(&rows, column);
        for r in &rows[1..] {
            let class = VehicleClass::ALL
                .into_iter()
                .find(|k| k.table_label() == &r[0])
                .unwrap();
            let perf: Performance = r[1].parse().unwrap();
            let d = ClassData::get(class, perf).unwrap();
            assert_eq!(get(&d), num(&r[c]), "{file} {} {}", &r[0], &r[1]);
        }
    }
    let t73 = read(&dir, "t73_ldv_performance_times.csv");
    for r in &t73[1..] {
        let class = VehicleClass::ALL
            .into_iter()
            .find(|k| k.table_label() == &r[0])
            .unwrap();
        let d = ClassData::get(class, r[1].parse().unwrap()).unwrap();
        assert_eq!(d.target_0_60_s, num(&r[col(&t73, "time_0_60_mph_s")]));
        assert_eq!(d.target_50_80_s, num(&r[col(&t73, "time_50_80_mph_s")]));
    }
    // Masses and final drive ratios by transmission column.
    for (file, prefix, suffix, turbo) in [
        (
            "t62_ldv_final_drive_weight.csv",
            "final_drive_mass_",
            "_kg",
            None,
        ),
        ("t63_ldv_gearbox_weight.csv", "gearbox_mass_", "_kg", None),
        (
            "t57_ldv_final_drive_ratio_na.csv",
            "final_drive_ratio_",
            "",
            Some(false),
        ),
        (
            "t58_ldv_final_drive_ratio_turbo.csv",
            "final_drive_ratio_",
            "",
            Some(true),
        ),
    ] {
        let rows = read(&dir, file);
        for r in &rows[1..] {
            let class = VehicleClass::ALL
                .into_iter()
                .find(|k| k.table_label() == &r[0])
                .unwrap();
            let d = ClassData::get(class, r[1].parse().unwrap()).unwrap();
            for (i, h) in rows[0].iter().enumerate().skip(2) {
                let key = h
                    .strip_prefix(prefix)
                    .unwrap()
                    .strip_suffix(suffix)
                    .unwrap();
                let got = match turbo {
                    None if prefix.starts_with("final") => d.final_drive_mass_kg(key).unwrap(),
                    None => d.gearbox_mass_kg(key).unwrap(),
                    Some(t) => d.final_drive_ratio(key, t).unwrap(),
                };
                assert_eq!(got, num(&r[i]), "{file} {} {} {h}", &r[0], &r[1]);
            }
        }
    }
}

#[test]
fn engines_transmissions_levels_and_penalties_equal_the_tables() {
    let Some(dir) = shared() else { return };
    for file in [
        "t64_ldv_engine_technologies.csv",
        "t67_hdpuv_engine_technologies.csv",
    ] {
        let rows = read(&dir, file);
        for r in &rows[1..] {
            let e = engines::get(&r[0]).unwrap();
            assert_eq!(e.technology, &r[1]);
            assert_eq!(e.ref_peak_power_kw, num(&r[2]), "{}", &r[0]);
            assert_eq!(e.ref_displacement_l, num(&r[3]), "{}", &r[0]);
            assert_eq!(
                e.boost,
                if r[4].trim().is_empty() {
                    None
                } else {
                    Some(num(&r[4]))
                }
            );
        }
    }
    let t59 = read(&dir, "t59_ldv_gear_ratios.csv");
    for name in transmissions::names() {
        let t = transmissions::get(name).unwrap();
        let r = t59.iter().find(|r| &r[0] == t.ratio_row).unwrap();
        let expected: Vec<f64> = if t.kind.is_cvt() {
            vec![
                num(&r[col(&t59, "cvt_ratio_max")]),
                num(&r[col(&t59, "cvt_ratio_min")]),
            ]
        } else {
            (1..=10)
                .map(|g| r[col(&t59, &format!("gear_{g}_ratio"))].to_string())
                .filter(|s| !s.is_empty())
                .map(|s| num(&s))
                .collect()
        };
        assert_eq!(t.ratios, expected, "{name}");
    }
    let scalars = read(&dir, "scalars.csv");
    for fleet in [Fleet::LightDuty, Fleet::Hdpuv] {
        for e in LevelEffect::all(fleet).unwrap() {
            let stem = match e.level.kind {
                simcore::catalog::levels::LevelKind::MassReduction => "mass_reduction_mr",
                simcore::catalog::levels::LevelKind::Aero => "aero_reduction_aero",
                simcore::catalog::levels::LevelKind::Rolling => "roll_reduction_roll",
            };
            let pre = if fleet == Fleet::LightDuty {
                "ldv_"
            } else {
                "hdpuv_"
            };
            let key = format!("{pre}{stem}{}", e.level.index);
            let r = scalars.iter().find(|r| r[0] == key).unwrap();
            assert_eq!(e.reduction, num(&r[1]) / 100.0, "{key}");
        }
    }
    let t72 = read(&dir, "t72_cold_start_penalty.csv");
    let pct = |label: &str, bag: &str| {
        num(&t72.iter().find(|r| &r[0] == label && &r[1] == bag).unwrap()[2]) / 100.0
    };
    assert_eq!(
        cold_start_penalty(false).unwrap(),
        (
            pct("Naturally Aspirated", "1"),
            pct("Naturally Aspirated", "2")
        )
    );
    assert_eq!(
        cold_start_penalty(true).unwrap(),
        (pct("Turbo-Charged", "1"), pct("Turbo-Charged", "2"))
    );
    for (file, turbo) in [
        ("t01_engine_lugging_na.csv", false),
        ("t02_engine_lugging_turbo.csv", true),
    ] {
        for r in &read(&dir, file)[1..] {
            assert_eq!(
                lugging_speed_radps(num(&r[0]) as usize, turbo).unwrap(),
                num(&r[1])
            );
        }
    }
}

#[test]
fn hdpuv_values_equal_the_tables() {
    let Some(dir) = shared() else { return };
    let class = |s: &str| {
        HdClass::ALL
            .into_iter()
            .find(|c| c.table_label() == s)
            .unwrap()
    };
    let purpose = |s: &str| {
        Purpose::ALL
            .into_iter()
            .find(|p| p.table_label() == s)
            .unwrap()
    };
    let fields: [Field<HdClassData>; 12] = [
        ("t44_hdpuv_frontal_area.csv", "frontal_area_m2", |d| {
            d.frontal_area_m2
        }),
        ("t45_hdpuv_drag_coefficient.csv", "drag_coefficient", |d| {
            d.cd
        }),
        ("t46_hdpuv_tire.csv", "effective_wheel_radius_m", |d| {
            d.wheel_radius_m
        }),
        ("t55_hdpuv_glider_weight.csv", "glider_mass_kg", |d| {
            d.glider_kg
        }),
        (
            "t39_hdpuv_performance_requirements.csv",
            "time_0_30_mph_s",
            |d| d.requirements.zero_to_thirty_s,
        ),
        (
            "t39_hdpuv_performance_requirements.csv",
            "time_0_60_mph_s",
            |d| d.requirements.zero_to_sixty_s,
        ),
        (
            "t74_hdpuv_technical_requirements.csv",
            "speed_at_6pct_grade_mph",
            |d| d.requirements.grade_6pct_speed_mph,
        ),
        (
            "t74_hdpuv_technical_requirements.csv",
            "cruise_speed_mph",
            |d| d.requirements.cruise_speed_mph,
        ),
        (
            "t74_hdpuv_technical_requirements.csv",
            "cruise_grade_pct",
            |d| d.requirements.cruise_grade_pct,
        ),
        (
            "t74_hdpuv_technical_requirements.csv",
            "max_speed_mph",
            |d| d.requirements.max_speed_mph,
        ),
        (
            "t74_hdpuv_technical_requirements.csv",
            "startability_grade_pct",
            |d| d.requirements.startability_pct,
        ),
        (
            "t74_hdpuv_technical_requirements.csv",
            "towing_weight_lb",
            |d| d.requirements.towing_lb,
        ),
    ];
    for (file, column, get) in fields {
        let rows = read(&dir, file);
        let c = col(&rows, column);
        for r in &rows[1..] {
            let d = HdClassData::get(class(&r[0]), purpose(&r[1])).unwrap();
            assert_eq!(get(&d), num(&r[c]), "{file} {} {} {column}", &r[0], &r[1]);
        }
    }
    let t61 = read(&dir, "t61_hdpuv_gear_ratios.csv");
    for r in &t61[1..] {
        let p = if &r[1] == "Van/Pickup" {
            Purpose::Van
        } else {
            purpose(&r[1])
        };
        let t = hdpuv::transmission(&r[0], p).unwrap();
        let expected: Vec<f64> = (2..12)
            .map(|i| r[i].to_string())
            .filter(|s| !s.is_empty())
            .map(|s| num(&s))
            .collect();
        assert_eq!(t.ratios, expected, "{}", &r[0]);
        assert_eq!(t.final_drive, num(&r[12]));
    }
}

#[test]
fn remaining_tables_equal_the_typed_catalog() {
    let Some(dir) = shared() else { return };
    let t38 = read(&dir, "t38_ldv_performance_categories.csv");
    for r in &t38[1..] {
        let class = VehicleClass::ALL
            .into_iter()
            .find(|k| k.table_label() == &r[0])
            .unwrap();
        let d = ClassData::get(class, r[1].parse().unwrap()).unwrap();
        assert_eq!(d.table38_0_60_s, num(&r[2]));
    }
    let t42 = read(&dir, "t42_ldv_tire_radius_stats_my2020.csv");
    let stats = simcore::catalog::classes::tire_radius_stats().unwrap();
    assert_eq!(stats.len(), t42.len() - 1);
    for (s, r) in stats.iter().zip(&t42[1..]) {
        assert_eq!(
            (s.vehicle_class.as_str(), s.premium),
            (&r[0], &r[1] == "yes")
        );
        assert_eq!(
            (s.count, s.mean_m, s.p50_m),
            (num(&r[3]), num(&r[4]), num(&r[8]))
        );
    }
    let t56 = read(&dir, "t56_transmission_technologies.csv");
    let tech = transmissions::technologies().unwrap();
    for (t, r) in tech.iter().zip(&t56[1..]) {
        assert_eq!(
            (
                t.simulation_name.as_str(),
                t.transmission_type.as_str(),
                t.description.as_str()
            ),
            (&r[0], &r[1], &r[2])
        );
    }
    let t65 = read(&dir, "t65_fuel_characteristics.csv");
    let fuel = simcore::catalog::fuels::gasoline_components().unwrap();
    for (f, r) in fuel.iter().zip(&t65[1..]) {
        assert_eq!(f.fluid, &r[0]);
        assert_eq!(
            [
                f.mass_fraction,
                f.atoms_cho[0],
                f.atoms_cho[1],
                f.atoms_cho[2],
                f.density_kg_per_m3,
                f.lhv_mj_per_kg
            ],
            [1, 2, 3, 4, 5, 6].map(|i| num(&r[i]))
        );
    }
    for (file, events) in [
        (
            "t03_f150_10speed_shift_events.csv",
            simcore::catalog::validation::f150_test().unwrap(),
        ),
        (
            "t04_argonne_10speed_shift_events.csv",
            simcore::catalog::validation::argonne_10_speed().unwrap(),
        ),
    ] {
        let rows = read(&dir, file);
        for (e, r) in events.iter().zip(&rows[1..]) {
            assert_eq!(e.cycle, &r[0]);
            assert_eq!(e.total as f64, num(&r[rows[0].len() - 1]));
            for (a, b, n) in &e.pairs {
                assert_eq!(
                    *n as f64,
                    num(&r[col(&rows, &format!("shifts_{a}_to_{b}"))]),
                    "{file} {a}-{b}"
                );
            }
        }
    }
    let pg = transmissions::planetary("Planetary Gear").unwrap();
    let t59 = read(&dir, "t59_ldv_gear_ratios.csv");
    let r = t59.iter().find(|r| &r[0] == "Planetary Gear").unwrap();
    assert_eq!(
        (pg.sun_teeth as f64, pg.ring_teeth as f64),
        (
            num(&r[col(&t59, "sun_gear_teeth")]),
            num(&r[col(&t59, "ring_gear_teeth")])
        )
    );
}
