//! The driveline with its engine decoupled (a pre-transmission parallel hybrid in EV mode), driven
//! step by step: an acceleration from rest and a braking to rest with a machine of ample torque, with
//! the torque converter (6AU) and with a launch clutch (6DCT). Fuel and engine work are zero to the
//! bit, the mechanical node of the ledger closes on the machine's work, and the vehicle follows
//! Newton with the equivalent mass of the driveline and the rotor (the engine's inertia left out),
//! worked out here from the components. At rest, the step that skips the force balance gives the
//! full step's state and output, after a stop and on a fresh start.

use std::path::{Path, PathBuf};

use simcore::control::shift_controller::ShiftState;
use simcore::powertrain::conventional::Prepared;
use simcore::powertrain::{ConvState, Conventional, CrankMachine, Demand, Powertrain, StepEnv};
use simcore::vehicle::{build, Vehicle, VehicleSpec};

const DT: f64 = 0.1;
const ROTOR_KGM2: f64 = 0.06;
const T_MAX_NM: f64 = 400.0;

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

fn midsize(trans: &str) -> Vehicle {
    let text = format!(
        "class = \"midsize\"\nperformance = \"base\"\n[powertrain]\nkind = \"conventional\"\n\
         [powertrain.engine]\ncatalog = \"eng01\"\npower_kw = 108.0\n\
         [powertrain.transmission]\ncatalog = \"{trans}\"\n"
    );
    let spec = VehicleSpec::from_toml_str("test.toml", &text).expect("valid spec");
    build(&spec, &examples()).expect("builds")
}

const MACHINE: CrankMachine = CrankMachine {
    assist_max_nm: T_MAX_NM,
    regen_max_nm: T_MAX_NM,
    preferred_nm: 0.0,
    rotor_inertia_kgm2: ROTOR_KGM2,
    engine_min_nm: f64::NEG_INFINITY,
};

/// The physics the step is checked against, from the vehicle's components.
struct Expect<'a> {
    c: &'a Conventional,
    v: &'a Vehicle,
}

impl Expect<'_> {
    fn r(&self) -> f64 {
        self.v.body.wheel.radius_m
    }
    /// Gearbox-input speed per vehicle speed in `gear` (rad/m).
    fn kr(&self, gear: usize) -> f64 {
        self.c.gearbox.ratio(gear) * self.c.final_drive.ratio / self.r()
    }
    /// Static mass plus the wheel-side rotating parts (wheels, final drive, gearbox output).
    fn m_wheel_side(&self) -> f64 {
        let b = &self.v.body;
        let kfd = self.c.final_drive.ratio;
        let j_wheels = if b.chassis.road_load.is_coastdown() {
            b.wheel.driven_inertia_kgm2
        } else {
            b.wheel.inertia_kgm2
        };
        let r = self.r();
        b.chassis.mass_kg
            + (j_wheels
                + self.c.final_drive.inertia_kgm2
                + self.c.gearbox.output_inertia_kgm2 * kfd * kfd)
                / (r * r)
    }
    /// Inertia turning with the gearbox input behind the start-up device (turbine, gearbox input).
    fn j_turbine_side(&self) -> f64 {
        self.c.gearbox.input_inertia_kgm2
            + self
                .c
                .converter
                .as_ref()
                .map_or(0.0, |tc| tc.turbine_inertia_kgm2)
    }
    /// Inertia upstream of the start-up device with the engine decoupled: rotor and impeller.
    fn j_shaft(&self) -> f64 {
        ROTOR_KGM2
            + self
                .c
                .converter
                .as_ref()
                .map_or(0.0, |tc| tc.impeller_inertia_kgm2)
    }
    fn road_load(&self, v: f64) -> f64 {
        let b = &self.v.body;
        let roll = if b.chassis.road_load.is_coastdown() {
            0.0
        } else {
            b.wheel.rolling_force(v, b.chassis.mass_kg, 1.0)
        };
        b.chassis.drag_force(v) + roll + b.chassis.grade_force(0.0).0
    }
    /// Axle force (N) for gearbox-input torque `t` in `gear` at speed `v`, through the gearbox and
    /// final-drive losses.
    fn axle_force(&self, gear: usize, v: f64, t: f64) -> f64 {
        let k_g = self.c.gearbox.ratio(gear);
        let kfd = self.c.final_drive.ratio;
        let l_gb = self.c.gearbox.loss_torque(gear, k_g, self.kr(gear) * v, t);
        let t_fd = (t - l_gb) * k_g;
        let l_fd = self.c.final_drive.loss_torque(v * kfd / self.r(), t_fd);
        (t_fd - l_fd) * kfd / self.r()
    }
}

#[derive(Default, Debug)]
struct Tally {
    steps: usize,
    newton_rigid: usize,
    newton_converter: usize,
    /// Rigid steps checked against Newton with the machine braking the vehicle.
    regen_newton: usize,
    machine_work_j: f64,
    brake_j: f64,
}

/// Drives `n` steps from `st` at `v0` with demand `a`, checking every step; returns the final speed.
fn drive(v: &Vehicle, st: &mut ConvState, v0: f64, a: f64, n: usize, tally: &mut Tally) -> f64 {
    let Powertrain::Conventional(c) = &v.powertrain else {
        panic!("a conventional driveline")
    };
    let p = c.prepare(&v.body);
    let x = Expect { c, v };
    let mut speed = v0;
    for i in 0..n {
        let before = *st;
        let env = StepEnv::new(speed, 0.0, DT);
        let out = p.step_decoupled::<true>(st, Demand::Acceleration(a), &env, &MACHINE);
        let e = out.energy;
        let what = format!("step {i} at {speed:.4} m/s, gear {}", out.gear);
        // No fuel, no engine work, to the bit; the machine within its bounds.
        assert_eq!(out.fuel_kg, 0.0, "{what}");
        assert_eq!(e.fuel_j, 0.0, "{what}");
        assert_eq!(out.engine_work_j, 0.0, "{what}");
        assert_eq!(e.engine_work_j, 0.0, "{what}");
        assert_eq!(
            e.accessory_j, 0.0,
            "{what}: the engine's accessories are off"
        );
        assert!(out.engine_off && out.engine_speed_radps == 0.0, "{what}");
        assert!(out.machine_torque_nm.abs() <= T_MAX_NM, "{what}");
        // The mechanical node closes on the machine's work.
        let dest = e.mechanical_destinations_j();
        assert!(
            (out.machine_work_j - dest).abs() <= 1e-9 * out.machine_work_j.abs().max(1.0),
            "{what}: machine {} J vs destinations {dest} J",
            out.machine_work_j
        );
        // Newton, with the brakes idle and no shift in the step.
        let steady = matches!(before.shift, ShiftState::Hold | ShiftState::Pending { .. })
            && matches!(st.shift, ShiftState::Hold | ShiftState::Pending { .. })
            && before.gear == st.gear
            && out.v_next > 0.0;
        let brakes_idle = e.brake_j.abs() <= 1e-9;
        let g = st.gear;
        let kr = x.kr(g);
        if steady && out.locked && before.locked {
            // Rigid: the shaft turned at kr·v at the start (the previous step ended rigid in this
            // gear), and machine, impeller, turbine and gearbox input go with the wheels.
            let w_start_matches = (before.w_e - kr * speed).abs() <= 1e-9 * kr * speed.max(1.0);
            if w_start_matches {
                let m_eq = x.m_wheel_side() + (x.j_shaft() + x.j_turbine_side()) * kr * kr;
                let f = x.axle_force(g, speed, out.machine_torque_nm);
                if brakes_idle {
                    let want = speed + DT * (f - x.road_load(speed)) / m_eq;
                    assert!(
                        (out.v_next - want).abs() <= 1e-9 * want.max(1.0),
                        "{what}: rigid v_next {} vs Newton {want}",
                        out.v_next
                    );
                } else {
                    // The brakes take what the machine gives beyond the demand: the vehicle
                    // decelerates as asked, and the brake force is the rest of Newton's balance.
                    let want = speed + a * DT;
                    assert!(
                        (out.v_next - want).abs() <= 1e-9 * want.max(1.0),
                        "{what}: braked v_next {} vs {want}",
                        out.v_next
                    );
                    let f_brake = f - m_eq * a - x.road_load(speed);
                    let brake_j = f_brake * 0.5 * (speed + out.v_next) * DT;
                    assert!(
                        (e.brake_j - brake_j).abs() <= 1e-9 * brake_j.abs().max(1.0),
                        "{what}: brake {} J vs {brake_j} J",
                        e.brake_j
                    );
                }
                tally.newton_rigid += 1;
                if out.machine_torque_nm < 0.0 {
                    tally.regen_newton += 1;
                }
            }
        } else if steady && brakes_idle && !out.locked {
            if let Some(tc) = &c.converter {
                // Two bodies: the shaft (rotor, impeller) under the machine and the impeller
                // torque; the vehicle (with turbine and gearbox input) under the turbine torque.
                let w_t = kr * speed;
                let (t_imp, t_tur) = tc.coupling_torques(st.w_e, w_t);
                let shaft = x.j_shaft() * (st.w_e - before.w_e) / DT;
                assert!(
                    (shaft - (out.machine_torque_nm - t_imp)).abs() <= 1e-6 * T_MAX_NM,
                    "{what}: shaft J·dω/dt {shaft} vs T_m − T_imp {}",
                    out.machine_torque_nm - t_imp
                );
                let m_eq = x.m_wheel_side() + x.j_turbine_side() * kr * kr;
                let f = x.axle_force(g, speed, t_tur);
                let want = speed + DT * (f - x.road_load(speed)) / m_eq;
                assert!(
                    (out.v_next - want).abs() <= 1e-9 * want.max(1.0),
                    "{what}: converter v_next {} vs Newton {want}",
                    out.v_next
                );
                tally.newton_converter += 1;
            }
        }
        tally.steps += 1;
        tally.machine_work_j += out.machine_work_j;
        tally.brake_j += e.brake_j;
        speed = out.v_next;
    }
    speed
}

fn accelerate_then_brake(trans: &str) -> (Tally, Tally) {
    let v = midsize(trans);
    let Powertrain::Conventional(c) = &v.powertrain else {
        panic!("a conventional driveline")
    };
    let mut st = c.initial_state();
    // The engine is stopped and declutched: the shaft is at rest with the vehicle.
    st.w_e = 0.0;
    let mut up = Tally::default();
    let v_top = drive(&v, &mut st, 0.0, 1.5, 120, &mut up);
    // 1.5 m/s² for 12 s, less the driveline losses the controller's estimate leaves.
    assert!(
        v_top > 0.8 * 18.0 && v_top < 18.0 * 1.05,
        "{trans}: {v_top} m/s"
    );
    let mut down = Tally::default();
    let v_end = drive(&v, &mut st, v_top, -2.0, 120, &mut down);
    assert_eq!(v_end, 0.0, "{trans}: stops");
    (up, down)
}

#[test]
fn ev_mode_with_the_torque_converter() {
    let (up, down) = accelerate_then_brake("6AU");
    eprintln!("6AU up {up:?}\n6AU down {down:?}");
    assert!(up.newton_converter >= 5 && up.newton_rigid >= 20, "{up:?}");
    // The machine brakes the vehicle (regeneration) in steps that follow Newton.
    assert!(down.regen_newton >= 5, "{down:?}");
}

#[test]
fn ev_mode_with_a_launch_clutch() {
    let (up, down) = accelerate_then_brake("6DCT");
    eprintln!("6DCT up {up:?}\n6DCT down {down:?}");
    // The clutch stays engaged: the driveline is rigid from rest.
    assert_eq!(up.newton_converter, 0);
    assert!(up.newton_rigid >= 60, "{up:?}");
    assert!(down.regen_newton >= 20, "{down:?}");
}

#[test]
fn at_rest_the_short_step_is_the_full_step() {
    for trans in ["6AU", "6DCT", "CVT", "8AU"] {
        let v = midsize(trans);
        let Powertrain::Conventional(c) = &v.powertrain else {
            panic!("a conventional driveline")
        };
        let p = c.prepare(&v.body);
        // From a fresh start, and after driving off and braking to a stop.
        let mut fresh = c.initial_state();
        fresh.w_e = 0.0;
        let mut stopped = fresh;
        let mut speed = 0.0;
        for a in [1.5; 80].into_iter().chain([-2.5; 120]) {
            let env = StepEnv::new(speed, 0.0, DT);
            speed = p
                .step_decoupled::<true>(&mut stopped, Demand::Acceleration(a), &env, &MACHINE)
                .v_next;
        }
        assert_eq!(speed, 0.0, "{trans}: stops");
        for (which, start) in [("fresh", fresh), ("after a stop", stopped)] {
            let (mut full, mut short) = (start, start);
            for (i, a) in [0.0, -0.5, 0.0, -1e-3].iter().cycle().take(40).enumerate() {
                let demand = Demand::Acceleration(*a);
                let env = StepEnv::new(0.0, 0.0, DT);
                assert!(
                    Prepared::decoupled_at_rest(&short, demand, &env),
                    "{trans} {which} {i}"
                );
                let want = p.step_decoupled::<true>(&mut full, demand, &env, &MACHINE);
                let got = p.step_decoupled_at_rest::<true>(&mut short, demand, &env);
                assert_eq!(got, want, "{trans} {which}: step {i}");
                assert!(
                    short.same_bits(&full),
                    "{trans} {which}: state after step {i}"
                );
            }
        }
    }
}
