//! Tests of the electrification catalog: the typed tables against their embedded copies, the copies
//! and scalars against the shared seed tables, and the look-ups and helpers against hand values.

use std::collections::BTreeMap;
use std::path::Path;

use super::{
    em_map_source, em_mass_kg, em_peak_efficiency, fcev_range_m, fixed_em_peak_power_w,
    fuel_cell_peak_efficiency, fuel_cell_system_mass_kg, peak_to_continuous_torque_ratio,
    usable_soc_window, ElectrifiedPowertrain as P, EmMapId, Fleet, HydrogenStorage, Motor,
    EM_MAP_SOURCES, EM_MAP_TYPES, EM_PEAK_EFFICIENCY, EM_TORQUE_RATIOS,
};
use crate::units::M_PER_MILE;

/// The embedded copies of Tables 68-70, `(file name, text)`.
macro_rules! copy {
    ($file:literal) => {
        (
            $file,
            include_str!(concat!("../../../data/catalog/", $file)),
        )
    };
}
const COPIES: [(&str, &str); 6] = [
    copy!("t68_em_efficiency_map_sources.csv"),
    copy!("t68_em_map_types.csv"),
    copy!("t69_ldv_em_peak_efficiency.csv"),
    copy!("t69_ldv_em_torque_ratio.csv"),
    copy!("t70_hdpuv_em_peak_efficiency.csv"),
    copy!("t70_hdpuv_em_torque_ratio.csv"),
];

/// The shared seed tables; see `cycle::builtin`'s tests for the layout this assumes.
const SHARED_SEED_DIR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../shared/data/seed-tables/"
);

fn records(text: &str) -> Vec<BTreeMap<String, String>> {
    let mut rdr = csv::Reader::from_reader(text.as_bytes());
    let h = rdr.headers().unwrap().clone();
    let rows = rdr.records().map(|r| {
        let r = r.unwrap();
        h.iter()
            .map(str::to_string)
            .zip(r.iter().map(str::to_string))
            .collect()
    });
    rows.collect()
}

fn copy(file: &str) -> Vec<BTreeMap<String, String>> {
    records(COPIES.iter().find(|c| c.0 == file).unwrap().1)
}

fn num(cell: &str) -> f64 {
    cell.parse()
        .unwrap_or_else(|_| panic!("`{cell}` is not a number"))
}

#[test]
fn tables_68_to_70_equal_their_copies() {
    let rows = copy("t68_em_map_types.csv");
    assert_eq!(rows.len(), EM_MAP_TYPES.len());
    for (r, t) in rows.iter().zip(&EM_MAP_TYPES) {
        assert_eq!(r["em_map_id"], t.id.label());
        assert_eq!(r["machine_type"], "permanent magnet");
        let speed = match t.speed_class {
            super::SpeedClass::High => "high",
            super::SpeedClass::Low => "low",
        };
        assert_eq!(r["speed_class"], speed);
        let application = match t.application {
            super::EmApplication::HybridSystems => "hybrid systems",
            super::EmApplication::FullElectricSystems => "full electric systems",
        };
        assert_eq!(r["application"], application);
        assert_eq!(r["description_as_printed"], t.description);
        assert_eq!(t.id.map_type().id, t.id);
    }
    let rows = copy("t68_em_efficiency_map_sources.csv");
    assert_eq!(rows.len(), EM_MAP_SOURCES.len());
    for (r, s) in rows.iter().zip(&EM_MAP_SOURCES) {
        assert_eq!(r["powertrain_type"], s.label);
        assert_eq!(r["motor1_map_id"], s.motor1.id.label());
        assert_eq!(
            r["motor1_traction_motor_inverter_map_source"],
            s.motor1.source
        );
        let m2 = s.motor2.map_or(("", ""), |m| (m.id.label(), m.source));
        assert_eq!(r["motor2_map_id"], m2.0);
        assert_eq!(r["motor2_motor_generator_inverter_map_source"], m2.1);
    }
    let mut eff = copy("t69_ldv_em_peak_efficiency.csv");
    eff.extend(copy("t70_hdpuv_em_peak_efficiency.csv"));
    assert_eq!(eff.len(), EM_PEAK_EFFICIENCY.len());
    for (r, e) in eff.iter().zip(&EM_PEAK_EFFICIENCY) {
        assert_eq!(r["vehicle_powertrains"], e.label);
        assert_eq!(num(&r["peak_efficiency_scaled_pct"]), e.peak_efficiency_pct);
    }
    let mut ratios = copy("t69_ldv_em_torque_ratio.csv");
    ratios.extend(copy("t70_hdpuv_em_torque_ratio.csv"));
    assert_eq!(ratios.len(), EM_TORQUE_RATIOS.len());
    for (r, t) in ratios.iter().zip(&EM_TORQUE_RATIOS) {
        assert_eq!(r["vehicle_powertrains"], t.label);
        let motor = match t.motor {
            None => "all",
            Some(Motor::Motor1) => "motor 1",
            Some(Motor::Motor2) => "motor 2",
        };
        assert_eq!(r["motor"], motor);
        let ratio = t.peak_to_continuous_torque_ratio;
        assert_eq!(num(&r["peak_to_continuous_torque_ratio"]), ratio);
    }
    // Rows 0-2 of EM_PEAK_EFFICIENCY and 0-3 of EM_TORQUE_RATIOS are the light-duty tables.
    assert!(EM_PEAK_EFFICIENCY[..3]
        .iter()
        .all(|e| e.fleet == Fleet::LightDuty));
    assert!(EM_TORQUE_RATIOS[..4]
        .iter()
        .all(|e| e.fleet == Fleet::LightDuty));
}

#[test]
fn copies_and_scalars_equal_the_shared_tables() {
    let dir = Path::new(SHARED_SEED_DIR);
    if !dir.is_dir() {
        println!("skipped: shared seed tables not found at {SHARED_SEED_DIR}");
        return;
    }
    for (file, embedded) in COPIES {
        let shared = std::fs::read(dir.join(file)).unwrap();
        assert!(
            shared == embedded.as_bytes(),
            "{file}: embedded copy differs"
        );
    }
    let scalars = records(&std::fs::read_to_string(dir.join("scalars.csv")).unwrap());
    let held = [
        ("em_weight_slope", "kg/kW", super::EM_WEIGHT_SLOPE_KG_PER_KW),
        ("em_weight_intercept", "kg", super::EM_WEIGHT_INTERCEPT_KG),
        ("bisg_em_peak_power", "kW", super::BISG_EM_PEAK_POWER_KW),
        (
            "micro_12v_em_peak_power",
            "kW",
            super::MICRO_12V_EM_PEAK_POWER_KW,
        ),
        (
            "fuel_cell_system_power_density",
            "W/kg",
            super::FUEL_CELL_SPECIFIC_POWER_W_PER_KG,
        ),
        (
            "fuel_cell_peak_system_efficiency",
            "%",
            super::FUEL_CELL_PEAK_EFFICIENCY_PCT,
        ),
        (
            "h2_storage_specific_weight_ldv",
            "kg H2/kg",
            super::H2_STORAGE_SPECIFIC_WEIGHT_LDV_KG_H2_PER_KG,
        ),
        (
            "h2_storage_specific_energy_hdpuv",
            "kWh/kg",
            super::H2_STORAGE_SPECIFIC_ENERGY_HDPUV_KWH_PER_KG,
        ),
        ("fcev_range_ldv", "mi", super::FCEV_RANGE_LDV_MI),
        ("fcev_range_hdpuv", "mi", super::FCEV_RANGE_HDPUV_MI),
        (
            "usable_soc_window_micro_mild_hev",
            "%",
            super::USABLE_SOC_WINDOW_MICRO_MILD_PCT,
        ),
        (
            "usable_soc_window_full_hev",
            "%",
            super::USABLE_SOC_WINDOW_FULL_HEV_PCT,
        ),
        (
            "usable_soc_window_phev",
            "%",
            super::USABLE_SOC_WINDOW_PHEV_PCT,
        ),
        (
            "usable_soc_window_bev",
            "%",
            super::USABLE_SOC_WINDOW_BEV_PCT,
        ),
    ];
    for (name, unit, value) in held {
        let r = scalars.iter().find(|r| r["name"] == name).unwrap();
        assert_eq!(
            (num(&r["value"]), r["unit"].as_str()),
            (value, unit),
            "{name}"
        );
    }
}

#[test]
fn peak_efficiency_and_torque_ratio_lookups() {
    let ldv = Fleet::LightDuty;
    assert_eq!(em_peak_efficiency(ldv, P::SplitHev).unwrap(), 0.96);
    assert_eq!(em_peak_efficiency(ldv, P::Erev).unwrap(), 0.96);
    assert_eq!(em_peak_efficiency(ldv, P::Bev).unwrap(), 0.98);
    for p in [P::Micro, P::ParallelPhev, P::FuelCellHev] {
        assert_eq!(em_peak_efficiency(Fleet::Hdpuv, p).unwrap(), 0.93);
    }
    let msg = em_peak_efficiency(Fleet::Hdpuv, P::SplitHev)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("Tables 69-70") && msg.contains("split_hev"),
        "{msg}"
    );
    let ratio = |f, p, m| peak_to_continuous_torque_ratio(f, p, m);
    assert_eq!(ratio(ldv, P::MildBisg, Motor::Motor1).unwrap(), 2.0);
    assert_eq!(ratio(ldv, P::SplitPhev, Motor::Motor1).unwrap(), 2.0);
    assert_eq!(ratio(ldv, P::Erev, Motor::Motor2).unwrap(), 1.5);
    assert_eq!(ratio(ldv, P::Bev, Motor::Motor1).unwrap(), 1.0);
    assert!(ratio(ldv, P::ParallelHev, Motor::Motor1).is_err());
    assert_eq!(ratio(Fleet::Hdpuv, P::Micro, Motor::Motor1).unwrap(), 1.6);
    assert_eq!(
        ratio(Fleet::Hdpuv, P::ParallelPhev, Motor::Motor1).unwrap(),
        2.0
    );
    assert_eq!(
        ratio(Fleet::Hdpuv, P::FuelCellHev, Motor::Motor1).unwrap(),
        1.4
    );
}

#[test]
fn map_sources_of_table_68() {
    let erev = em_map_source(Fleet::LightDuty, P::Erev).unwrap();
    assert_eq!(erev.motor1.id, EmMapId::Em1);
    assert_eq!(erev.motor2.map(|m| m.id), Some(EmMapId::Em2));
    assert_eq!(
        em_map_source(Fleet::LightDuty, P::Bev).unwrap().motor1.id,
        EmMapId::Em4
    );
    assert_eq!(
        em_map_source(Fleet::Hdpuv, P::FuelCellHev)
            .unwrap()
            .motor1
            .id,
        EmMapId::Em5
    );
    assert_eq!(
        em_map_source(Fleet::Hdpuv, P::Micro).unwrap().motor1.id,
        EmMapId::Em1
    );
    assert!(em_map_source(Fleet::LightDuty, P::ParallelPhev).is_err());
    assert_eq!(EmMapId::Em4.map_type().speed_class, super::SpeedClass::Low);
}

#[test]
fn masses_powers_windows_and_ranges() {
    // 0.0639176 · 100 + 46.0497 = 52.44146 kg.
    assert!((em_mass_kg(100e3) - 52.44146).abs() < 1e-9);
    assert_eq!(em_mass_kg(0.0), 46.0497);
    assert_eq!(fixed_em_peak_power_w(P::MildBisg), Some(10e3));
    assert_eq!(fixed_em_peak_power_w(P::Micro), Some(5e3));
    assert_eq!(fixed_em_peak_power_w(P::Bev), None);
    let windows = [
        (P::Micro, 0.1),
        (P::ParallelHev, 0.2),
        (P::Erev, 0.7),
        (P::Bev, 0.9),
    ];
    for (p, w) in windows {
        assert_eq!(usable_soc_window(p).unwrap(), w, "{p}");
    }
    assert!(usable_soc_window(P::FuelCellHev).is_err());
    // 100 kW at 860 W/kg is 116.28 kg.
    assert!((fuel_cell_system_mass_kg(100e3) - 116.279_069_767).abs() < 1e-6);
    assert_eq!(fuel_cell_peak_efficiency(), 0.64);
    // 5 kg of usable H2: 5 / 0.044 = 113.6 kg of LDV tank; 5 kg × 33.33 kWh/kg / 1.7 kWh/kg
    // = 98.0 kg of HDPUV storage.
    let lhv_j_per_kg = 120e6;
    let ldv = HydrogenStorage::of(Fleet::LightDuty).system_mass_kg(5.0, lhv_j_per_kg);
    assert!((ldv - 5.0 / 0.044).abs() < 1e-9);
    let hd = HydrogenStorage::of(Fleet::Hdpuv).system_mass_kg(5.0, lhv_j_per_kg);
    assert!((hd - 5.0 * 120e6 / (1.7 * 3.6e6)).abs() < 1e-9);
    assert_eq!(fcev_range_m(Fleet::LightDuty), 360.0 * M_PER_MILE);
    assert_eq!(fcev_range_m(Fleet::Hdpuv), 300.0 * M_PER_MILE);
    for p in P::ALL {
        assert_eq!(p.name().parse::<P>().unwrap(), p);
    }
}
