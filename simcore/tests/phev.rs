//! The parallel plug-in hybrid (PHEV20, PHEV50) and its test (report "Plug-In HEVs") against
//! physics and the report: from a full charge it drives the UDDS on electricity alone; the
//! charge-depleting cycles draw from the battery the energy its SOC fell by (the open-circuit
//! voltage integrated over the charge); the ledger closes; the weighted figures are Eq 17-18's
//! over the J2841 utility factors at the cycles' distances; the bigger pack drives further.

use std::path::{Path, PathBuf};

use simcore::cycle::BuiltinCycle;
use simcore::powertrain::Powertrain;
use simcore::procedures::phev_test::run_phev_test;
use simcore::procedures::run_builtin_cycle_with;
use simcore::procedures::utility_factor::{UfCurve, UtilityFactor};
use simcore::sim::SimOptions;
use simcore::vehicle::{build, Vehicle, VehicleSpec};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

fn midsize_phev(aer_mi: u32) -> Vehicle {
    let text = format!(
        "class = \"midsize\"\nperformance = \"base\"\n[powertrain]\nkind = \"parallel_phev\"\n\
         aer_mi = {aer_mi}\n[powertrain.engine]\ncatalog = \"eng01\"\npower_kw = 108.0\n\
         [powertrain.transmission]\ncatalog = \"6DCT\"\n"
    );
    let spec = VehicleSpec::from_toml_str("test.toml", &text).expect("valid spec");
    build(&spec, &examples()).expect("builds")
}

fn booked(soc: f64) -> SimOptions {
    SimOptions {
        record_trace: false,
        energy_balance: true,
        initial_soc: Some(soc),
        charge_depleting: true,
    }
}

#[test]
fn from_a_full_charge_the_udds_is_driven_on_electricity_alone_and_the_ledger_closes() {
    let v = midsize_phev(20);
    let Powertrain::Parallel(p) = &v.powertrain else {
        panic!("a parallel plug-in")
    };
    let full = p.battery.soc_window().1;
    let (r, _) = run_builtin_cycle_with(&v, BuiltinCycle::Udds, 0.1, &booked(full)).unwrap();
    assert_eq!(r.fuel_kg, 0.0);
    assert_eq!(r.engine_first_on_m, None);
    let e = r.energy.unwrap();
    let scale = e.battery_internal_j;
    let close = |a: f64, b: f64, what: &str| {
        assert!((a - b).abs() < 1e-9 * scale, "{what}: {a} J vs {b} J")
    };
    close(
        e.mechanical_work_j(),
        e.mechanical_destinations_j(),
        "mechanical node",
    );
    close(e.battery_terminal_j, e.bus_destinations_j(), "bus");
    close(e.sources_j(), e.sinks_j(), "sources and sinks");
    assert_eq!(e.fuel_j, 0.0);
}

#[test]
fn the_cd_cycles_draw_the_energy_the_soc_fell_by() {
    let v = midsize_phev(20);
    let Powertrain::Parallel(p) = &v.powertrain else {
        panic!("a parallel plug-in")
    };
    let t = run_phev_test(&v, 0.1, &SimOptions::default()).unwrap();
    for part in [&t.city, &t.highway] {
        let drawn: f64 = part.cycles.iter().map(|c| c.battery_net_j).sum();
        // Q ∫ V_oc(s) ds from the end SOC to the start SOC (Eq 13), by the trapezoid rule.
        let (s1, s0) = (part.soc.0, part.soc.1);
        let n = 2000;
        let h = (s1 - s0) / n as f64;
        let integral: f64 = (0..n)
            .map(|i| {
                let a = s0 + h * i as f64;
                0.5 * (p.battery.ocv_v(a) + p.battery.ocv_v(a + h)) * h
            })
            .sum::<f64>()
            * p.battery.capacity_c();
        assert!(
            (drawn / integral - 1.0).abs() < 0.01,
            "{drawn} J drawn, {integral} J from the SOC"
        );
        // The transition cycle ends inside the band charge-sustaining holds, at the bottom of the
        // window (0.1 wide, its target in the middle).
        let lo = p.battery.soc_window().0;
        assert!(s0 >= lo && s0 <= lo + 0.1, "{s0}");
    }
}

#[test]
fn the_weighted_figures_are_eq_17_and_18_over_the_j2841_factors() {
    let v = midsize_phev(20);
    let t = run_phev_test(&v, 0.1, &SimOptions::default()).unwrap();
    for (part, curve) in [
        (&t.city, UfCurve::FufCity),
        (&t.highway, UfCurve::FufHighway),
    ] {
        let uf = UtilityFactor::j2841(curve).unwrap();
        let n = part.part.range.n_cd;
        let d: f64 = part.cycles[..n].iter().map(|c| c.distance_m).sum();
        assert!((part.part.uf_cd - uf.value(d)).abs() < 1e-12);
        // Eq 17: Σ μ_i FC_i + (1 − Σ μ_i) FC_cs; Eq 18: Σ μ_i EC_i.
        let fc: f64 = part
            .part
            .cycle_uf
            .iter()
            .zip(&part.cycles)
            .map(|(u, c)| u * c.fuel_kg / c.distance_m)
            .sum::<f64>()
            + (1.0 - part.part.uf_cd) * part.part.fuel_cs_kg_per_m;
        assert!(
            (fc - part.part.fuel_kg_per_m).abs() <= 1e-15,
            "{fc} vs {}",
            part.part.fuel_kg_per_m
        );
        let ec: f64 = part
            .part
            .cycle_uf
            .iter()
            .zip(&part.cycles)
            .map(|(u, c)| u * c.battery_net_j / c.distance_m)
            .sum();
        assert!((ec - part.part.electricity_dc_j_per_m).abs() < 1e-9 * ec);
        // Less fuel than charge-sustaining alone: the CD cycles burned less.
        assert!(part.part.fuel_kg_per_m < part.part.fuel_cs_kg_per_m);
    }
}

#[test]
fn the_phev50_drives_further_on_its_charge_than_the_phev20() {
    let t20 = run_phev_test(&midsize_phev(20), 0.1, &SimOptions::default()).unwrap();
    let t50 = run_phev_test(&midsize_phev(50), 0.1, &SimOptions::default()).unwrap();
    assert!(
        t50.city.aer_m > 2.0 * t20.city.aer_m,
        "{} vs {}",
        t50.city.aer_m,
        t20.city.aer_m
    );
    assert!(t50.utility_factor() > t20.utility_factor());
}

#[test]
fn a_plug_in_names_its_range_design_and_a_hybrid_has_none() {
    let base = "class = \"midsize\"\nperformance = \"base\"\n[powertrain]\nkind = \"KIND\"\nEXTRA\
        [powertrain.engine]\ncatalog = \"eng01\"\n[powertrain.transmission]\ncatalog = \"6DCT\"\n";
    let parse = |kind: &str, extra: &str| {
        VehicleSpec::from_toml_str(
            "v.toml",
            &base.replace("KIND", kind).replace("EXTRA", extra),
        )
    };
    let e = parse("parallel_phev", "").unwrap_err().to_string();
    assert!(e.contains("powertrain.aer_mi"), "{e}");
    let e = parse("parallel_phev", "aer_mi = 35\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("powertrain.aer_mi") && e.contains("35"), "{e}");
    let e = parse("parallel_hev", "aer_mi = 20\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("powertrain.aer_mi"), "{e}");
    let e = parse("parallel_hev", "motor_power_kw = -3.0\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("powertrain.motor_power_kw"), "{e}");
    // A plug-in without a battery: no energy, or a pack without its cells.
    let e = parse("parallel_phev", "aer_mi = 20\nbattery_energy_kwh = 0.0\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("powertrain.battery_energy_kwh"), "{e}");
    let e = parse(
        "parallel_phev",
        "aer_mi = 20\n[powertrain.battery]\nmodel = \"high_energy\"\ncells_in_series = 0\n",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("cells_in_parallel"), "{e}");
    assert!(parse("parallel_phev", "aer_mi = 50\n").is_ok());
    // The plug-in test refuses a vehicle that is not a plug-in.
    let hev = build(&parse("parallel_hev", "").unwrap(), &examples()).unwrap();
    let e = run_phev_test(&hev, 0.1, &SimOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("plug-in"), "{e}");
}

/// A plug-in whose machine cannot drive the UDDS alone burns fuel in its first, cold, CD cycle:
/// Eq 8-10 weigh it `α_cold M/(1 − CF) + α_hot M` with `M/(1 − CF)` the FTP's cold-corrected
/// fuel of its bags (Eq 1), i.e. `0.43 M* + 0.57 M`; the other cycles count hot.
#[test]
fn the_first_cd_udds_is_weighted_cold_with_the_ftp_correction() {
    let text = "class = \"midsize\"\nperformance = \"base\"\n[powertrain]\nkind = \"parallel_phev\"\n\
         aer_mi = 20\nmotor_power_kw = 12.0\n[powertrain.engine]\ncatalog = \"eng01\"\npower_kw = 108.0\n\
         [powertrain.transmission]\ncatalog = \"6DCT\"\n";
    let v = build(
        &VehicleSpec::from_toml_str("t.toml", text).unwrap(),
        &examples(),
    )
    .unwrap();
    let t = run_phev_test(&v, 0.1, &SimOptions::default()).unwrap();
    let first = t.city.cycles[0];
    assert!(first.cold && first.fuel_kg > 0.0, "{first:?}");
    assert!(t.city.cycles[1..].iter().all(|c| !c.cold));
    assert!(t.highway.cycles.iter().all(|c| !c.cold));
    let Powertrain::Parallel(p) = &v.powertrain else {
        panic!("a parallel plug-in")
    };
    let (r, _) = run_builtin_cycle_with(
        &v,
        BuiltinCycle::Udds,
        0.1,
        &booked(p.battery.soc_window().1),
    )
    .unwrap();
    assert_eq!(r.fuel_kg.to_bits(), first.fuel_kg.to_bits());
    let c = simcore::procedures::cold_start::ColdStart::for_rule(v.cold_start, v.turbo).unwrap();
    let m_star =
        r.phases[0].fuel_kg * c.bag1_factor + c.bag1_extra_kg + r.phases[1].fuel_kg * c.bag2_factor;
    let expected = (0.43 * m_star + 0.57 * r.fuel_kg) / r.distance_m;
    let got = t.city.part.cycle_fuel_kg_per_m[0];
    assert!((got / expected - 1.0).abs() < 1e-12, "{got} vs {expected}");
    assert!(t.city.cold_factor > 0.0 && t.city.cold_factor < 1.0);
}
