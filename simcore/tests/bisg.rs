//! The BISG mild hybrid (48 V belt starter generator) against physics and the report: the ledger
//! closes with the battery and the machine in it, the charge-sustaining procedure balances the SOC
//! within SAE J1711's 0.5 %, the SOC stays in its window, and the hybrid saves more in the city
//! than stop-start alone. The belt turns the machine's rotor with the crankshaft, and the step
//! accelerates it with the engine, reflected by the belt ratio squared.

use std::path::{Path, PathBuf};

use simcore::cycle::BuiltinCycle;
use simcore::powertrain::{Demand, Powertrain, StepEnv};
use simcore::procedures::hev::SOC_TOLERANCE;
use simcore::procedures::{run_cycle, run_two_cycle};
use simcore::units::mph_to_mps;
use simcore::vehicle::{build, Vehicle, VehicleSpec};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

fn midsize(kind: &str) -> Vehicle {
    let text = format!(
        "class = \"midsize\"\nperformance = \"base\"\n[powertrain]\nkind = \"{kind}\"\n\
         [powertrain.engine]\ncatalog = \"eng01\"\npower_kw = 108.0\n\
         [powertrain.transmission]\ncatalog = \"6AU\"\n"
    );
    let spec = VehicleSpec::from_toml_str("test.toml", &text).expect("valid spec");
    build(&spec, &examples()).expect("builds")
}

#[test]
fn the_ledger_closes_at_every_node_with_the_battery_and_the_machine() {
    let v = midsize("bisg");
    for c in [BuiltinCycle::Udds, BuiltinCycle::Hwfet, BuiltinCycle::Us06] {
        let (r, _) = run_cycle(&v, c, 0.1, false).unwrap();
        let e = r.energy.expect("booked");
        let scale = e.fuel_j;
        let close = |a: f64, b: f64, what: &str| {
            assert!((a - b).abs() < 1e-9 * scale, "{c}: {what}: {a} J vs {b} J")
        };
        close(
            e.mechanical_work_j(),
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
        // The accessories run on the bus: the engine carries none of them.
        assert_eq!(e.accessory_j, 0.0, "{c}");
        let p_acc = v.body.accessories.power_w;
        close(
            e.electrical_accessory_j,
            p_acc * r.duration_s,
            "accessories",
        );
    }
}

#[test]
fn the_charge_sustaining_procedure_balances_the_soc_within_j1711() {
    let v = midsize("bisg");
    let t = run_two_cycle(&v, 0.1).unwrap();
    let cs = t
        .charge_sustaining
        .expect("a hybrid's two-cycle is charge-sustaining");
    assert!(cs.balanced, "{cs:?}");
    for (start, end) in [cs.udds_soc, cs.hwfet_soc] {
        assert!((end - start).abs() <= SOC_TOLERANCE, "{cs:?}");
    }
    // The balanced runs are the ones reported: their SOC is the cycle results'.
    assert_eq!(t.udds.soc_start, Some(cs.udds_soc.0));
    assert_eq!(t.udds.soc_end, Some(cs.udds_soc.1));
    let Powertrain::MildBisg(m) = &v.powertrain else {
        panic!("a BISG")
    };
    let (lo, hi) = m.battery.soc_window();
    for s in [cs.udds_soc.0, cs.udds_soc.1, cs.hwfet_soc.0, cs.hwfet_soc.1] {
        assert!(s >= lo && s <= hi, "SOC {s} outside [{lo}, {hi}]");
    }
    // A conventional vehicle's two-cycle is not.
    assert!(run_two_cycle(&midsize("conventional"), 0.1)
        .unwrap()
        .charge_sustaining
        .is_none());
}

/// Hard stops from 60 mph starting at the top of the window, and hard launches starting at its
/// bottom: the SOC never leaves the window by more than one step's charge at the battery's
/// largest current.
#[test]
fn the_soc_stays_in_its_window() {
    let v = midsize("bisg");
    let Powertrain::MildBisg(m) = &v.powertrain else {
        panic!("a BISG")
    };
    let (lo, hi) = m.battery.soc_window();
    let dt = 0.1;
    // One step at 300 A moves the SOC by at most this much.
    let slack = 300.0 * dt / m.battery.capacity_c();
    let pt = v.powertrain.prepare(&v.body);
    for (start, accel) in [(hi - 1e-4, -3.0), (lo + 1e-4, 2.5)] {
        let mut st = v.powertrain.initial_state_at_soc(start, false);
        let mut speed = if accel < 0.0 { mph_to_mps(60.0) } else { 0.0 };
        if accel < 0.0 {
            st = v.powertrain.state_at_speed(&v.body, speed);
            st = match st {
                simcore::powertrain::PowertrainState::MildBisg(mut s) => {
                    s.battery.soc = start;
                    simcore::powertrain::PowertrainState::MildBisg(s)
                }
                other => other,
            };
        }
        for _ in 0..20 {
            for _ in 0..400 {
                let a = if accel < 0.0 && speed <= 0.0 {
                    0.0
                } else {
                    accel
                };
                let out = pt.step::<false>(
                    &mut st,
                    Demand::Acceleration(a),
                    &StepEnv::new(speed, 0.0, dt),
                );
                speed = out.v_next;
                let soc = st.soc().unwrap();
                assert!(
                    soc >= lo - slack && soc <= hi + slack,
                    "SOC {soc} at {speed} m/s"
                );
                if (accel > 0.0 && speed > mph_to_mps(60.0)) || (accel < 0.0 && speed <= 0.0) {
                    break;
                }
            }
            speed = if accel < 0.0 { mph_to_mps(60.0) } else { 0.0 };
        }
    }
}

#[test]
fn regeneration_and_assist_save_more_in_the_city_than_stop_start_alone() {
    let conv = run_two_cycle(&midsize("conventional"), 0.1).unwrap();
    let micro = run_two_cycle(&midsize("micro"), 0.1).unwrap();
    let bisg = run_two_cycle(&midsize("bisg"), 0.1).unwrap();
    assert!(
        bisg.ftp.mpg > micro.ftp.mpg && micro.ftp.mpg > conv.ftp.mpg,
        "FTP: conv {} micro {} bisg {}",
        conv.ftp.mpg,
        micro.ftp.mpg,
        bisg.ftp.mpg
    );
    // The friction brakes do less: the belt machine takes part of every stop.
    let (be, ce) = (bisg.udds.energy.unwrap(), conv.udds.energy.unwrap());
    assert!(be.brake_j < ce.brake_j, "{} vs {}", be.brake_j, ce.brake_j);
}

const BISG_FILE: &str =
    "class = \"midsize\"\nperformance = \"base\"\n[powertrain]\nkind = \"bisg\"\n\
    [powertrain.engine]\ncatalog = \"eng01\"\npower_kw = 108.0\n\
    [powertrain.transmission]\ncatalog = \"6AU\"\n";

/// A 14-cell LFP pack written out in the vehicle file (the catalog pack's own figures).
fn battery_section(capacity_ah: &str) -> String {
    format!(
        "[powertrain.battery]\nmodel = \"high_power\"\ncells_in_series = 14\ncells_in_parallel = 1\n\
         cell_capacity_ah = {capacity_ah}\nocv_v = {{ soc = [0.0, 1.0], values = [3.0, 3.4] }}\n\
         r0_discharge_ohm = {{ soc = [0.0, 1.0], values = [0.0012, 0.0012] }}\n\
         rc_branches = [{{ resistance_ohm = 0.0006, time_constant_s = 20.0 }}]\n\
         cell_min_voltage_v = 2.0\ncell_max_voltage_v = 3.6\nsoc_min = 0.45\nsoc_max = 0.55\n\
         mass_kg = 9.4\ncost_usd = 294.0\n"
    )
}

/// The belt machine and the 48 V pack can be given in the vehicle file; a bad value is refused
/// naming the field as the file writes it.
#[test]
fn a_vehicle_file_gives_the_machine_and_the_battery_or_is_refused_by_field() {
    let spec = |extra: &str| VehicleSpec::from_toml_str("car.toml", &format!("{BISG_FILE}{extra}"));
    let v = build(
        &spec("[powertrain.machine]\nmap = \"EM1\"\npower_kw = 12.0\n").unwrap(),
        &examples(),
    )
    .unwrap();
    let Powertrain::MildBisg(m) = &v.powertrain else {
        panic!("a BISG")
    };
    assert_eq!(m.machine.peak_power_w, 12_000.0);
    // The catalog's efficiency for the powertrain fills what the file leaves out (Table 69).
    assert_eq!(m.machine.peak_efficiency, 0.96);
    let v = build(&spec(&battery_section("8.6")).unwrap(), &examples()).unwrap();
    let Powertrain::MildBisg(m) = &v.powertrain else {
        panic!("a BISG")
    };
    assert_eq!(m.battery.capacity_ah(), 8.6);
    assert!((m.battery.ocv_v(0.5) - 14.0 * 3.2).abs() < 1e-12);
    let e = spec(&battery_section("-8.6")).unwrap_err().to_string();
    assert!(e.contains("powertrain.battery.cell_capacity_ah"), "{e}");
    let e = spec("[powertrain.machine]\nmap = \"EM1\"\npower_kw = -3.0\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("powertrain.machine.power_kw"), "{e}");
    let e = spec("[powertrain.battery]\ncapacity = 3\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("capacity"), "{e}");
    // A conventional vehicle has no place for a battery.
    let e = VehicleSpec::from_toml_str(
        "car.toml",
        &format!(
            "{}{}",
            BISG_FILE.replace("kind = \"bisg\"", "kind = \"conventional\""),
            battery_section("8.6")
        ),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("battery"), "{e}");
}

/// The grammar's charge-sustaining powertrains are those whose vehicles have a traction battery
/// and an engine to balance it with (a BEV's battery is spent by its test, not balanced).
#[test]
fn the_charge_sustaining_powertrains_of_the_grammar_are_those_with_a_traction_battery() {
    for p in simcore::variant::POWERTRAINS {
        let engine = simcore::variant::has_engine(p);
        let key = if engine {
            format!("midsize/base/{p}/eng01/6AU/MR0/AERO0/ROLL0")
        } else {
            format!("midsize/base/{p}/none/none/MR0/AERO0/ROLL0")
        };
        let v = build(&VehicleSpec::from_catalog_key(&key).unwrap(), &examples()).unwrap();
        assert_eq!(
            v.powertrain.soc_window_and_target().is_some() && engine,
            simcore::variant::is_charge_sustaining(p),
            "{p}"
        );
        assert_eq!(v.powertrain.driveline().is_some(), engine, "{p}");
    }
}

/// Micro and mild hybrids are sized as their conventional twins (report "Inheritance"): the same
/// engine power to the bit, whatever the starter or belt machine could crank.
#[test]
fn micro_and_mild_hybrids_size_as_their_conventional_twin() {
    let dir = examples();
    let sized = |name: &str| {
        let spec = VehicleSpec::from_path(&dir.join(name)).unwrap();
        simcore::sizing::size(&spec, &dir).unwrap().engine_power_kw
    };
    let base = sized("midsize_base.toml");
    assert_eq!(sized("midsize_micro.toml").to_bits(), base.to_bits());
    assert_eq!(sized("midsize_bisg.toml").to_bits(), base.to_bits());
}

#[test]
fn the_belt_turns_the_rotor_with_the_crankshaft() {
    let v = midsize("bisg");
    let Powertrain::MildBisg(p) = &v.powertrain else {
        panic!("a BISG")
    };
    let tc = p.conv.converter.as_ref().expect("a torque converter");
    // With the converter locked the shaft is rigid from the crank to the gearbox input.
    let j_rotor = p.machine.inertia_kgm2 * p.belt_ratio * p.belt_ratio;
    let j_shaft = p.conv.engine.inertia_kgm2
        + j_rotor
        + tc.impeller_inertia_kgm2
        + tc.turbine_inertia_kgm2
        + p.conv.gearbox.input_inertia_kgm2;
    assert!(
        j_rotor > 0.05 * j_shaft,
        "the reflected rotor is a sizeable part of the shaft: {j_rotor} of {j_shaft} kg·m²"
    );
    let prepared = p.prepare(&v.body);
    let dt = 0.1;
    let mut speed = 15.0;
    let mut st = p.state_at_speed(&v.body, speed);
    let mut checked = 0;
    for _ in 0..60 {
        let (w0, locked) = (st.conv.w_e, st.conv.locked);
        let out = prepared.step::<true>(
            &mut st,
            Demand::Acceleration(0.8),
            &StepEnv::new(speed, 0.0, dt),
        );
        speed = out.v_next;
        if locked && st.conv.locked && st.engine_on {
            let w1 = out.engine_speed_radps;
            let expect = j_shaft * (w1 - w0) / dt * 0.5 * (w0 + w1) * dt;
            let got = out.energy.engine_inertia_j;
            assert!(
                (got - expect).abs() <= 1e-9 * expect.abs().max(1.0),
                "{speed} m/s: shaft kinetic energy {got} J, J·ω·dω gives {expect} J"
            );
            checked += 1;
        }
    }
    assert!(checked >= 40, "{checked} locked steps of 60");
}
