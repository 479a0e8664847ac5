//! The pre-transmission parallel hybrid against physics and the report: the ledger closes at every
//! node with the engine starts, the clutch and the electric drive in it (a torque converter and a
//! dual-clutch box); the charge-sustaining procedure balances the SOC within SAE J1711's 0.5 %; it
//! drives electrically at low power (report "Parallel HEV": "operation in electric mode during low
//! and medium power demands"); and it saves more in the city than the BISG, its friction brakes
//! doing less. With the clutch closed the machine's rotor turns with the engine, and the coupled
//! step accelerates it with the crankshaft.

use std::path::{Path, PathBuf};

use simcore::cycle::BuiltinCycle;
use simcore::powertrain::{Demand, Powertrain, StepEnv};
use simcore::procedures::hev::SOC_TOLERANCE;
use simcore::procedures::{run_cycle, run_two_cycle};
use simcore::vehicle::{build, Vehicle, VehicleSpec};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

fn midsize(kind: &str, transmission: &str) -> Vehicle {
    let text = format!(
        "class = \"midsize\"\nperformance = \"base\"\n[powertrain]\nkind = \"{kind}\"\n\
         [powertrain.engine]\ncatalog = \"eng01\"\npower_kw = 108.0\n\
         [powertrain.transmission]\ncatalog = \"{transmission}\"\n"
    );
    let spec = VehicleSpec::from_toml_str("test.toml", &text).expect("valid spec");
    build(&spec, &examples()).expect("builds")
}

#[test]
fn the_ledger_closes_at_every_node_with_starts_clutch_and_electric_drive() {
    for t in ["6AU", "6DCT", "CVT"] {
        let v = midsize("parallel_hev", t);
        for c in [BuiltinCycle::Udds, BuiltinCycle::Hwfet, BuiltinCycle::Us06] {
            let (r, _) = run_cycle(&v, c, 0.1, false).unwrap();
            let e = r.energy.expect("booked");
            let scale = e.fuel_j + e.battery_internal_j.abs() + e.drag_j;
            let close = |a: f64, b: f64, what: &str| {
                assert!(
                    (a - b).abs() < 1e-9 * scale,
                    "{t} {c}: {what}: {a} J vs {b} J"
                )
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
            // The accessories run on the bus all cycle, engine on or off.
            assert_eq!(e.accessory_j, 0.0, "{t} {c}");
            close(
                e.electrical_accessory_j,
                v.body.accessories.power_w * r.duration_s,
                "accessories",
            );
            // The trace is followed: the distance is the cycle's within 0.5 %.
            assert!(
                (r.distance_m / r.trace_distance_m - 1.0).abs() < 0.005,
                "{t} {c}: {} m of {} m",
                r.distance_m,
                r.trace_distance_m
            );
        }
    }
}

#[test]
fn the_charge_sustaining_procedure_balances_the_soc_within_j1711() {
    for t in ["6AU", "6DCT"] {
        let v = midsize("parallel_hev", t);
        let cs = run_two_cycle(&v, 0.1)
            .unwrap()
            .charge_sustaining
            .expect("a hybrid's two-cycle is charge-sustaining");
        assert!(cs.balanced, "{t}: {cs:?}");
        let Powertrain::Parallel(p) = &v.powertrain else {
            panic!("a parallel hybrid")
        };
        let (lo, hi) = p.battery.soc_window();
        for (start, end) in [cs.udds_soc, cs.hwfet_soc] {
            assert!((end - start).abs() <= SOC_TOLERANCE, "{t}: {cs:?}");
            assert!(start >= lo && start <= hi, "{t}: {cs:?}");
        }
    }
}

/// On the UDDS the engine is off for much of the driving, not only at the stops: the time with the
/// engine off exceeds the cycle's time at rest.
#[test]
fn it_drives_electrically_at_low_power() {
    let v = midsize("parallel_hev", "6DCT");
    let (r, _) = run_cycle(&v, BuiltinCycle::Udds, 0.1, false).unwrap();
    let cyc = BuiltinCycle::Udds.sampled(0.1).unwrap();
    let at_rest_s = cyc.speed_mps.iter().filter(|v| **v == 0.0).count() as f64 * 0.1;
    assert!(
        r.engine_off_s > at_rest_s + 200.0,
        "engine off {} s, at rest {} s",
        r.engine_off_s,
        at_rest_s
    );
}

#[test]
fn it_saves_more_in_the_city_than_the_bisg_and_brakes_less() {
    let bisg = run_two_cycle(&midsize("bisg", "6AU"), 0.1).unwrap();
    let par = run_two_cycle(&midsize("parallel_hev", "6AU"), 0.1).unwrap();
    assert!(
        par.ftp.mpg > bisg.ftp.mpg,
        "{} vs {}",
        par.ftp.mpg,
        bisg.ftp.mpg
    );
    let (pe, be) = (par.udds.energy.unwrap(), bisg.udds.energy.unwrap());
    assert!(
        pe.brake_j < 0.5 * be.brake_j,
        "{} vs {}",
        pe.brake_j,
        be.brake_j
    );
}

#[test]
fn with_the_clutch_closed_the_rotor_turns_with_the_engine() {
    // A dual-clutch box: with the launch clutch engaged the shaft from the engine to the gearbox
    // input is rigid, and its inertia is the engine's, the rotor's and the gearbox input's.
    let v = midsize("parallel_hev", "6DCT");
    let Powertrain::Parallel(p) = &v.powertrain else {
        panic!("a parallel hybrid")
    };
    let j_shaft =
        p.conv.engine.inertia_kgm2 + p.machine.inertia_kgm2 + p.conv.gearbox.input_inertia_kgm2;
    assert!(
        p.machine.inertia_kgm2 > 0.1 * j_shaft,
        "the rotor is a sizeable part of the shaft: {} of {j_shaft} kg·m²",
        p.machine.inertia_kgm2
    );
    let prepared = p.prepare(&v.body);
    let dt = 0.1;
    let mut speed = 15.0;
    let mut st = p.state_at_speed(&v.body, speed);
    let mut checked = 0;
    for _ in 0..60 {
        let (w0, on) = (st.conv.w_e, st.engine_on);
        let out = prepared.step::<true>(
            &mut st,
            Demand::Acceleration(0.8),
            &StepEnv::new(speed, 0.0, dt),
        );
        speed = out.v_next;
        if on && st.engine_on && st.conv.locked {
            // The inertia torque J·dω/dt of the rigid shaft, times its mean speed, over the step.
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
    assert!(checked >= 40, "{checked} rigid engine-on steps of 60");
}
