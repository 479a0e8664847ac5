//! Plausibility of every preset against the report's tables (64, 66, 67, 75) and against
//! physics: monotone fuel, peak power, deactivation, efficiency of diesel and Atkinson engines,
//! boost and full-load BMEP, friction reduction.

use std::f64::consts::PI;
use std::sync::OnceLock;

use super::{cylinders_for_displacement, EngineDesign, EngineMap, FuelKind, PRESET_NAMES};
use crate::units::rpm_to_radps;

/// Every preset's design and map, generated once for all tests.
pub(super) fn preset_maps() -> &'static [(EngineDesign, EngineMap)] {
    static MAPS: OnceLock<Vec<(EngineDesign, EngineMap)>> = OnceLock::new();
    MAPS.get_or_init(|| {
        PRESET_NAMES
            .iter()
            .map(|name| {
                let d = EngineDesign::preset(name).expect("preset");
                let m = EngineMap::generate(&d).unwrap_or_else(|e| panic!("{name}: {e}"));
                (d, m)
            })
            .collect()
    })
}

/// The preset `name`'s design and map.
pub(super) fn preset(name: &str) -> &'static (EngineDesign, EngineMap) {
    preset_maps()
        .iter()
        .find(|(d, _)| d.name == name)
        .unwrap_or_else(|| panic!("no preset {name}"))
}

/// Torque (N m) of a BMEP (bar) on the map's displacement.
pub(super) fn torque_at_bmep(m: &EngineMap, bmep_bar: f64) -> f64 {
    bmep_bar * 1e5 * m.displacement_m3 / (4.0 * PI)
}

/// BMEP (bar) of a torque (N m) on the map's displacement.
pub(super) fn bmep_of(m: &EngineMap, torque_nm: f64) -> f64 {
    torque_nm * 4.0 * PI / m.displacement_m3 / 1e5
}

/// The map with its deactivated fuel grid in place of the all-cylinder one.
pub(super) fn deac_view(m: &EngineMap) -> Option<EngineMap> {
    m.deac.as_ref().map(|d| EngineMap {
        fuel_kgps: d.fuel_kgps.clone(),
        ..m.clone()
    })
}

/// Index of `n_rpm` on the map's speed axis, if it is a grid speed.
fn speed_index(m: &EngineMap, n_rpm: f64) -> Option<usize> {
    let w = rpm_to_radps(n_rpm);
    m.speed_radps.iter().position(|&x| (x - w).abs() < 1e-9)
}

pub(super) fn kg_per_h(kgps: f64) -> f64 {
    kgps * 3600.0
}

/// Rows of a CSV file of simcore's catalog data (header dropped).
fn catalog_rows(text: &str) -> Vec<Vec<String>> {
    csv::Reader::from_reader(text.as_bytes())
        .records()
        .map(|r| r.expect("catalog csv").iter().map(str::to_string).collect())
        .collect()
}

const T64: &str = include_str!("../../../data/catalog/t64_ldv_engine_technologies.csv");
const T66: &str = include_str!("../../../data/catalog/t66_ldv_idle_fuel_rate.csv");
const T67: &str = include_str!("../../../data/catalog/t67_hdpuv_engine_technologies.csv");
const T75: &str = include_str!("../../../data/catalog/t75_displacement_vs_cylinders.csv");

/// Table 66 spells `Eng1`, `Eng12Deac`, `eng32`; presets spell `eng01`, `eng12Deac`, `eng32`.
fn table66_name(label: &str) -> String {
    let rest = label
        .trim()
        .trim_start_matches(['E', 'e'])
        .trim_start_matches("ng");
    let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
    let tail = &rest[digits.len()..];
    if tail.is_empty() {
        format!("eng{digits:0>2}")
    } else {
        format!("eng{digits}{tail}")
    }
}

/// Table 66 warm idle (kg/h): `(all cylinders, deactivated)` per preset name. eng8a's single
/// 0.216 is read as its deactivated idle: it is 80% of eng04's deactivated 0.270, while its
/// all-cylinder idle cannot fall 43% below eng04's 0.380 for a 0.1 bar friction reduction.
pub(super) fn table66() -> Vec<(String, Option<f64>, Option<f64>)> {
    catalog_rows(T66)
        .iter()
        .map(|r| {
            let num = |s: &str| s.trim().parse::<f64>().ok();
            let name = table66_name(&r[0]);
            let (all, deac) = (num(&r[2]), num(&r[3]));
            if name == "eng8a" {
                (name, None, all)
            } else {
                (name, all, deac)
            }
        })
        .collect()
}

/// Engines whose Table 66 idle the model cannot meet within 5%, with the idle the model gives
/// (kg/h), as docs/engine-map-generator.md explains.
const IDLE_EXCEPTIONS: [(&str, f64); 1] = [("eng26a", 0.278)];

#[test]
fn presets_are_the_engines_of_tables_64_and_67() {
    let mut rows = catalog_rows(T64);
    rows.extend(catalog_rows(T67));
    let names: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    assert_eq!(names, PRESET_NAMES.to_vec());
    for r in &rows {
        let (d, m) = preset(&r[0]);
        let num = |s: &str| s.trim().parse::<f64>().ok();
        assert_eq!(Some(d.peak_power_kw), num(&r[2]), "{}", r[0]);
        assert_eq!(Some(d.displacement_l), num(&r[3]), "{}", r[0]);
        // Table 64's last column is the boost; Table 67 has none.
        if let Some(boost) = r.get(4).and_then(|s| num(s)) {
            assert_eq!(d.turbo.as_ref().map(|t| t.max_boost_ratio), Some(boost));
        }
        let diesel = r[1].contains("Diesel") || r[1].contains("diesel");
        assert_eq!(m.fuel == FuelKind::Diesel, diesel, "{}", r[0]);
    }
    let deac = [
        "eng04",
        "eng8a",
        "eng12Deac",
        "eng19",
        "eng20",
        "eng21",
        "eng34",
        "eng38",
        "eng39",
        "eng40",
        "eng46",
        "eng4c",
        "eng3c",
        "eng1c",
    ];
    for (d, m) in preset_maps() {
        assert_eq!(
            m.deac.is_some(),
            deac.contains(&d.name.as_str()),
            "{}",
            d.name
        );
        let advanced = d.deac.as_ref().is_some_and(|dd| dd.advanced);
        assert_eq!(advanced, ["eng39", "eng40"].contains(&d.name.as_str()));
    }
}

#[test]
fn idle_fuel_matches_table66_within_5_percent() {
    let rows = table66();
    assert_eq!(rows.len(), 27);
    for (name, all, deac) in rows {
        let (_, m) = preset(&name);
        let idle = kg_per_h(m.idle_fuel_kgps);
        if let Some(&(_, documented)) = IDLE_EXCEPTIONS.iter().find(|(n, _)| *n == name) {
            assert!((idle / documented - 1.0).abs() < 0.02, "{name}: {idle}");
            assert!(
                idle / all.unwrap() - 1.0 > 0.05,
                "{name} now meets Table 66"
            );
            continue;
        }
        if let Some(fig) = all {
            assert!(
                (idle / fig - 1.0).abs() < 0.05,
                "{name}: {idle:.3} vs {fig}"
            );
        }
        if let Some(fig) = deac {
            let dm = m.deac.as_ref().expect("deac map");
            let idle = kg_per_h(dm.fuel_kgps[m.torque_nm.len()]);
            assert!(
                (idle / fig - 1.0).abs() < 0.05,
                "{name} deac: {idle:.3} vs {fig}"
            );
        }
    }
}

#[test]
fn every_preset_has_monotone_fuel_and_its_peak_power() {
    for (d, m) in preset_maps() {
        let name = &d.name;
        m.validate().unwrap();
        assert!(
            (m.peak_power_w() / (d.peak_power_kw * 1e3) - 1.0).abs() < 0.005,
            "{name}: {} W",
            m.peak_power_w()
        );
        let nt = m.torque_nm.len();
        let mut grids = vec![&m.fuel_kgps];
        grids.extend(m.deac.as_ref().map(|dm| &dm.fuel_kgps));
        for g in grids {
            for row in g.chunks(nt) {
                assert!(row[0] > 0.0, "{name}");
                assert!(
                    row.windows(2).all(|p| p[1] > p[0]),
                    "{name}: fuel not increasing"
                );
            }
        }
        let (eff, _, _) = m.peak_efficiency();
        let band = match m.fuel {
            FuelKind::Gasoline => 0.34..0.41,
            FuelKind::Diesel => 0.39..0.46,
        };
        assert!(band.contains(&eff), "{name}: peak BTE {eff}");
        let scale = d.breathing_scale().unwrap();
        assert!((0.75..1.3).contains(&scale), "{name}: breathing {scale}");
        assert!(m.wot_torque_nm.iter().all(|&t| t > 0.0));
        assert!(m.ctt_torque_nm.iter().all(|&t| t < 0.0));
    }
}

#[test]
fn deactivation_saves_fuel_at_light_load_and_stops_at_its_limit() {
    for (d, m) in preset_maps() {
        let (Some(dm), Some(deac)) = (&m.deac, deac_view(m)) else {
            continue;
        };
        let name = &d.name;
        let (w, t) = (rpm_to_radps(2000.0), torque_at_bmep(m, 2.0));
        let (full, part) = (m.fuel_at(w, t), deac.fuel_at(w, t));
        assert!(part < 0.97 * full, "{name}: {part} vs {full}");
        // The limit lies above 2 bar at 2,000 rpm and below full load everywhere.
        let i = speed_index(m, 2000.0).unwrap();
        assert!(dm.max_torque_nm[i] > t, "{name}");
        for (k, (&lim, &wot)) in dm.max_torque_nm.iter().zip(&m.wot_torque_nm).enumerate() {
            assert!(
                lim > 0.0 && lim < 0.9 * wot,
                "{name} at {k}: {lim} vs {wot}"
            );
        }
    }
    // eng4c: one bank up to 4 bar BMEP (SwRI).
    let (_, m) = preset("eng4c");
    let dm = m.deac.as_ref().unwrap();
    assert_eq!(dm.active_cylinders, 4);
    for (&w, &lim) in m.speed_radps.iter().zip(&dm.max_torque_nm) {
        // Up to 4 bar; where the controller uses it the four cylinders can make more, so the
        // limit is exactly 4 bar (below 1,500 and near 6,000 rpm they make less).
        let b = bmep_of(m, lim);
        let used = (rpm_to_radps(1500.0)..=rpm_to_radps(3000.0)).contains(&w);
        assert!(b <= 4.0 + 1e-9 && (!used || b > 4.0 - 1e-9), "{b}");
    }
    // Diesels: three of six firing until the air-fuel ratio falls to 20, which the report
    // puts between about 2 and 3.5 bar BMEP (Cummins) or "below about 3 bar" (Duramax).
    for name in ["eng46", "eng3c", "eng1c"] {
        let (_, m) = preset(name);
        let dm = m.deac.as_ref().unwrap();
        assert_eq!((dm.active_cylinders, m.cylinders), (3, 6));
        for n in [1000.0, 1500.0, 2000.0, 2500.0] {
            let i = speed_index(m, n).unwrap();
            let b = bmep_of(m, dm.max_torque_nm[i]);
            assert!((2.5..4.5).contains(&b), "{name} at {n}: {b} bar");
        }
    }
}

#[test]
fn diesels_and_atkinson_engines_beat_eng01_peak_efficiency() {
    let (base, _, _) = preset("eng01").1.peak_efficiency();
    assert!((base - 0.364).abs() < 0.002, "{base}");
    for name in [
        "eng17", "eng45", "eng46", "eng3a", "eng3c", "eng1a", "eng1c", "eng26", "eng22b", "eng32",
        "eng33", "eng34",
    ] {
        let (eff, _, _) = preset(name).1.peak_efficiency();
        assert!(eff > base + 0.015, "{name}: {eff} vs eng01 {base}");
    }
}

/// Full-load BMEP against boost. The relation tested: at the speed of peak torque, the
/// full-load torque over the 1-bar (NA-line) torque, both measured from the closed-throttle
/// curve so that friction and pumping cancel, is the charge-density ratio of the boost,
/// `PR·T_amb/(T_amb + 25 K·(PR − 1))`, less knock retard and enrichment: 0.8 to 1.05 times it
/// where breathing sets full load, at most 1.05 times it where a rating caps the BMEP. And in
/// the family that differs only in boost (eng12 1.53, eng36 1.67, eng13 2.04), higher boost
/// gives higher peak BMEP.
#[test]
fn boosted_full_load_follows_the_boost() {
    for (d, m) in preset_maps() {
        let Some(turbo) = &d.turbo else {
            continue;
        };
        let pr = turbo.max_boost_ratio;
        let density = pr * 298.15 / (298.15 + 25.0 * (pr - 1.0));
        let i = (0..m.wot_torque_nm.len())
            .max_by(|&a, &b| m.wot_torque_nm[a].total_cmp(&m.wot_torque_nm[b]))
            .unwrap();
        let ctt = m.ctt_torque_nm[i];
        let ratio = (m.wot_torque_nm[i] - ctt) / (m.na_torque_nm[i] - ctt) / density;
        let low = if d.max_bmep_bar.is_some() { 0.7 } else { 0.8 };
        assert!((low..1.05).contains(&ratio), "{}: {ratio}", d.name);
    }
    let peak = |name: &str| {
        let m = &preset(name).1;
        bmep_of(m, m.peak_torque_nm())
    };
    assert!(peak("eng12") < peak("eng36") && peak("eng36") < peak("eng13"));
    // The rated figures the report gives.
    assert!((peak("eng45") - 26.0).abs() < 0.05);
    assert!((peak("eng4d") - 14.5).abs() < 0.05);
    assert!((preset("eng1a").1.peak_torque_nm() - 920.0).abs() < 1.0);
}

#[test]
fn friction_reduction_saves_fuel_at_every_point() {
    for (reduced, base) in [
        ("eng5b", "eng01"),
        ("eng6a", "eng02"),
        ("eng7a", "eng03"),
        ("eng8a", "eng04"),
    ] {
        let (r, b) = (&preset(reduced).1, &preset(base).1);
        let (_, wb, tb) = b.peak_efficiency();
        let mut points = vec![(b.idle_speed_radps, 0.0), (wb, tb)];
        for (n, bmep) in [(1500.0, 2.0), (2000.0, 8.0), (3000.0, 12.0)] {
            points.push((rpm_to_radps(n), torque_at_bmep(b, bmep)));
        }
        for &(w, t) in &points {
            assert!(
                r.fuel_at(w, t) < b.fuel_at(w, t),
                "{reduced} at {w} rad/s {t} N m"
            );
        }
        // Every grid point up to the base's full load too.
        for (i, &w) in b.speed_radps.iter().enumerate() {
            for &t in b.torque_nm.iter().filter(|&&t| t <= b.wot_torque_nm[i]) {
                assert!(r.fuel_at(w, t) < b.fuel_at(w, t), "{reduced} at {w} {t}");
            }
        }
        // The full-load line rises ("raises the full-load line").
        assert!(r.peak_torque_nm() > b.peak_torque_nm(), "{reduced}");
    }
    let (r, b) = (deac_view(&preset("eng8a").1), deac_view(&preset("eng04").1));
    let (r, b) = (r.unwrap(), b.unwrap());
    for n in [1000.0, 1500.0, 2000.0, 3000.0] {
        let (w, t) = (rpm_to_radps(n), torque_at_bmep(&b, 2.0));
        assert!(r.fuel_at(w, t) < b.fuel_at(w, t), "eng8a deac at {n}");
    }
}

#[test]
fn table75_cylinders_for_displacement() {
    // Every listed displacement maps onto itself with its row's cylinders and layout.
    for r in catalog_rows(T75) {
        let cylinders: u32 = r[1].parse().unwrap();
        // "4-cylinder, in-line (I4)", "6-cylinder, V6": the layout is the last word.
        let layout = r[0].rsplit(' ').next().unwrap().trim_matches(['(', ')']);
        for v in r[3].split(';') {
            let l: f64 = v.parse().unwrap();
            assert_eq!(
                cylinders_for_displacement(l, r[2] == "TC"),
                (cylinders, l, layout),
                "{v} {}",
                r[2]
            );
        }
    }
    // Rounding to the nearest listed displacement; half-way rounds up.
    for (l, turbo, expected) in [
        (2.2, false, (4, 2.0, "I4")),
        (2.9, false, (4, 2.5, "I4")),
        (3.0, false, (6, 3.5, "V6")),
        (4.7, false, (6, 4.3, "V6")),
        (4.8, false, (8, 5.3, "V8")),
        (7.3, false, (8, 6.2, "V8")),
        (0.9, false, (4, 1.5, "I4")),
        (1.7, true, (4, 1.5, "I4")),
        (1.8, true, (4, 2.0, "I4")),
        (2.4, true, (4, 2.0, "I4")),
        (2.5, true, (6, 3.0, "V6")),
        (4.5, true, (6, 3.0, "V6")),
        (f64::NAN, true, (4, 1.4, "I4")),
        (-1.0, false, (4, 1.5, "I4")),
    ] {
        assert_eq!(
            cylinders_for_displacement(l, turbo),
            expected,
            "{l} {turbo}"
        );
    }
}

#[test]
fn scaling_takes_the_cylinder_count_of_table75() {
    let (_, m) = preset("eng19");
    // 113 kW from 2.0 L NA; 200 kW needs 3.54 L: a V6, three of six cylinders deactivatable.
    let s = m.scaled_to_power(200e3).unwrap();
    assert_eq!(s.cylinders, 6);
    assert_eq!(s.deac.as_ref().unwrap().active_cylinders, 3);
    assert!((s.displacement_m3 / m.displacement_m3 - 200.0 / 113.0).abs() < 1e-3);
    let s = m.scaled_to_power(100e3).unwrap();
    assert_eq!(
        (s.cylinders, s.deac.as_ref().unwrap().active_cylinders),
        (4, 2)
    );
    // A 1.6 L turbo at 300 kW is 3.6 L: the largest turbo engine Table 75 lists, a V6.
    let s = preset("eng12").1.scaled_to_power(300e3).unwrap();
    assert_eq!(s.cylinders, 6);
}
