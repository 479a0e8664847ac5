//! The battery-electric vehicle against physics and the report: the ledger closes at every node
//! (battery, bus, machine, reduction, vehicle) on the UDDS, HWFET and US06; the J1634 multi-cycle
//! test ends in the step where the usable energy is spent and its ranges and wall figures are the
//! report's arithmetic on its own segments (Eq 3, 19); a BEV file with an engine, an unknown
//! range or a charger efficiency above one is refused naming the field.

use std::path::{Path, PathBuf};

use simcore::cycle::BuiltinCycle;
use simcore::powertrain::Powertrain;
use simcore::procedures::bev_test::{run_bev_test, CSC_SPEED_MPH};
use simcore::procedures::run_cycle;
use simcore::vehicle::{build, Vehicle, VehicleSpec};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

fn bev(extra: &str) -> simcore::Result<Vehicle> {
    let text = format!(
        "class = \"midsize\"\nperformance = \"base\"\n[powertrain]\nkind = \"bev\"\nrange_mi = 300\n\
         motor_power_kw = 150.0\nbattery_energy_kwh = 90.0\nbattery_power_kw = 180.0\n{extra}"
    );
    let spec = VehicleSpec::from_toml_str("test.toml", &text)?;
    build(&spec, &examples())
}

#[test]
fn the_ledger_closes_at_every_node() {
    let v = bev("").unwrap();
    for c in [BuiltinCycle::Udds, BuiltinCycle::Hwfet, BuiltinCycle::Us06] {
        let (r, _) = run_cycle(&v, c, 0.1, false).unwrap();
        let e = r.energy.expect("booked");
        let scale = e.battery_internal_j.abs() + e.drag_j;
        let close = |a: f64, b: f64, what: &str| {
            assert!((a - b).abs() < 1e-9 * scale, "{c}: {what}: {a} J vs {b} J")
        };
        assert_eq!(r.fuel_kg, 0.0, "{c}");
        close(
            e.machine_work_j,
            e.mechanical_destinations_j(),
            "mechanical node",
        );
        close(e.battery_terminal_j, e.bus_destinations_j(), "bus");
        close(
            e.battery_internal_j,
            e.battery_terminal_j + e.battery_loss_j,
            "battery",
        );
        close(e.sources_j(), e.sinks_j(), "sources and sinks");
        close(e.battery_internal_j, r.battery_j, "net battery energy");
        close(
            e.electrical_accessory_j,
            v.body.accessories.power_w * r.duration_s,
            "accessories",
        );
        // The trace is followed (the US06's hardest accelerations ask more of this car's
        // 150 kW through the 3.5 reduction than it has: within 1 % there).
        let tol = if c == BuiltinCycle::Us06 { 0.01 } else { 0.005 };
        assert!(
            (r.distance_m / r.trace_distance_m - 1.0).abs() < tol,
            "{c}: {} m of {} m",
            r.distance_m,
            r.trace_distance_m
        );
        // The UDDS and HWFET decelerate at most 1.5 m/s², within what the machine's generating
        // torque gives this car (some 3.8 kN at the wheels): the friction brakes stay all but idle.
        if c != BuiltinCycle::Us06 {
            assert!(e.brake_j < 1e-3 * e.drag_j, "{c}: brakes {} J", e.brake_j);
        }
    }
}

#[test]
fn the_multi_cycle_test_ends_when_the_usable_energy_is_spent() {
    let v = bev("").unwrap();
    let Powertrain::Bev(b) = &v.powertrain else {
        panic!("a BEV")
    };
    let dt = 0.1;
    let t = run_bev_test(&v, dt).unwrap();
    let names: Vec<&str> = t.segments.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        names,
        ["udds", "hwfet", "udds", "csc_mid", "udds", "hwfet", "udds", "csc_end"]
    );
    // It ends in the step the SOC reaches the bottom of the window: below it by at most one
    // step of the end-of-test cruise.
    let end = t.segments.last().unwrap();
    let step_j = end.battery_j / end.duration_s * dt;
    let (lo, hi) = b.battery.soc_window();
    assert!(t.soc.1 <= lo, "SOC {} at the end", t.soc.1);
    let window_j = b.battery.energy_between_j(lo, hi);
    assert!(
        (t.usable_battery_j - window_j).abs() <= 1.5 * step_j,
        "UBE {} J, the window's energy {window_j} J, one step {step_j} J",
        t.usable_battery_j
    );
    // The segments follow one another on one battery.
    for w in t.segments.windows(2) {
        assert_eq!(w[0].soc.1, w[1].soc.0, "{} -> {}", w[0].name, w[1].name);
    }
    // The end-of-test cruise is driven at the CSC speed: its distance is speed × time.
    let v_csc = CSC_SPEED_MPH * 0.44704;
    assert!((end.distance_m / (v_csc * end.duration_s) - 1.0).abs() < 1e-3);

    // By hand from the segments: consumption per cycle over its runs, 55/45 combined (Eq 3),
    // range = UBE / consumption, wall = DC / (0.99 · 0.88) (Eq 19).
    let of = |name: &str| {
        let s: Vec<_> = t.segments.iter().filter(|s| s.name == name).collect();
        s.iter().map(|s| s.battery_j).sum::<f64>() / s.iter().map(|s| s.distance_m).sum::<f64>()
    };
    let (u, h) = (of("udds"), of("hwfet"));
    let c = 0.55 * u + 0.45 * h;
    let ube: f64 = t.segments.iter().map(|s| s.battery_j).sum();
    let rel = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-12;
    assert!(rel(t.range_m.0, ube / u) && rel(t.range_m.1, ube / h) && rel(t.range_m.2, ube / c));
    assert!(rel(t.ac_j_per_m.2, c / (0.99 * 0.88)));
    assert!(rel(t.recharge_ac_j, ube / (0.99 * 0.88)));
    // The city cycle costs less than the highway one for a BEV (regeneration, low speed).
    assert!(u < h, "UDDS {u} J/m, HWFET {h} J/m");
}

#[test]
fn bad_bev_files_are_refused_naming_the_field() {
    let err = |extra: &str| bev(extra).expect_err("refused").to_string();
    let e = err("[powertrain.engine]\ncatalog = \"eng01\"\n");
    assert!(e.contains("engine"), "{e}");
    let e = err("charger_efficiency = 1.5\n");
    assert!(e.contains("powertrain.charger_efficiency"), "{e}");
    let text = "class = \"midsize\"\n[powertrain]\nkind = \"bev\"\nrange_mi = 123\n";
    let e = VehicleSpec::from_toml_str("t.toml", text)
        .expect_err("refused")
        .to_string();
    assert!(e.contains("powertrain.range_mi"), "{e}");
}

#[test]
fn a_sized_bev300_drives_its_design_range_on_the_adjusted_consumption() {
    let text = "class = \"midsize\"\nperformance = \"base\"\n[powertrain]\nkind = \"bev\"\nrange_mi = 300\n";
    let spec = VehicleSpec::from_toml_str("bev300.toml", text).unwrap();
    let r = simcore::sizing::bev::size_bev(&spec, &examples()).unwrap();
    // The binding acceleration target is met within the search's resolution.
    assert!(
        r.zero_to_sixty_s <= r.targets.zero_to_sixty_s + 1e-9,
        "{r:?}"
    );
    assert!(
        r.fifty_to_eighty_s <= r.targets.fifty_to_eighty_s + 1e-9,
        "{r:?}"
    );
    // The sized vehicle: its J1634 combined range, adjusted by the 0.7 the pack was sized with,
    // is the 300 mi design (the test's usable energy is the window's; its consumption the mean
    // of four UDDS and two HWFET runs down the whole charge, the sizing's one run of each from
    // full: within 2 %).
    let mut sized = spec.clone();
    use simcore::record::Knob;
    sized
        .set_knob(Knob::MotorPowerKw, r.motor_power_kw)
        .unwrap();
    sized
        .set_knob(Knob::BatteryEnergyKwh, r.battery_energy_kwh)
        .unwrap();
    sized
        .set_knob(Knob::BatteryPowerKw, r.battery_power_kw)
        .unwrap();
    let v = build(&sized, &examples()).unwrap();
    assert!((v.masses.test_kg / r.test_mass_kg - 1.0).abs() < 1e-12);
    let t = run_bev_test(&v, 0.1).unwrap();
    let adjusted_range_mi = 0.7 * t.range_m.2 / 1609.344;
    assert!(
        (adjusted_range_mi / 300.0 - 1.0).abs() < 0.02,
        "{adjusted_range_mi} mi adjusted, {r:?}"
    );
    // The pack is inside the BatPaC grid of Table 34 (30-120 kWh, 20-400 kW), its mass the
    // look-up's, and the machine's mass the report's regression on its power.
    assert!((30.0..=120.0).contains(&r.battery_energy_kwh), "{r:?}");
    let Powertrain::Bev(b) = &v.powertrain else {
        panic!("a BEV")
    };
    assert!((b.battery.mass_kg() - r.battery_mass_kg).abs() < 1e-9);
    let machine_kg = 0.0639176 * r.motor_power_kw + 46.0497;
    assert!(
        (b.machine.mass_kg - machine_kg).abs() < 1e-6,
        "{} kg",
        b.machine.mass_kg
    );
}
