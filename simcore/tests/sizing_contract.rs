//! The sizing contract over the light-duty catalog (report "Vehicle Powertrain Sizing Algorithms",
//! "Vehicle Technical Specifications"): one reference of every class × performance category ×
//! transmission family sizes, and what it achieves is what Table 73 asks within 0.1 s, or the
//! constraint that bound it says why it is faster. Engines are being recalibrated in parallel, so
//! the sized powers are not pinned; the contract is.

use std::path::Path;

use simcore::procedures::performance::acceleration_times;
use simcore::sizing::{size, size_engine, Constraint, SizingResult, TIME_TOLERANCE_S};
use simcore::units::mph_to_mps;
use simcore::units::{G, M_PER_FT};
use simcore::vehicle::{build, VehicleSpec};

/// One engine per transmission family (automatic, dual clutch, CVT, manual), with naturally
/// aspirated, turbocharged and diesel engines among them.
const FAMILIES: [(&str, &str); 5] = [
    ("6AU", "eng01"),
    ("10AUp", "eng12"),
    ("8DCT", "eng13"),
    ("CVTp", "eng18"),
    ("6DM", "eng45"),
];
const CLASSES: [&str; 5] = ["compact", "midsize", "small_suv", "midsize_suv", "pickup"];
const PERFORMANCE: [&str; 2] = ["base", "premium"];

fn keys() -> Vec<String> {
    let mut out = Vec::new();
    for c in CLASSES {
        for p in PERFORMANCE {
            for (t, e) in FAMILIES {
                out.push(format!("{c}/{p}/conv/{e}/{t}/MR0/AERO0/ROLL0"));
            }
        }
    }
    out
}

/// A sizing function: [`size`] or [`size_engine`].
type Sizer = fn(&VehicleSpec, &Path) -> simcore::error::Result<SizingResult>;

/// Sizes every key on the machine's cores with `sizer` (each sizing is serial, as the jobs are).
fn size_all(keys: &[String], sizer: Sizer) -> Vec<(String, Result<SizingResult, String>)> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let chunk = keys.len().div_ceil(threads);
    std::thread::scope(|s| {
        let handles: Vec<_> = keys
            .chunks(chunk)
            .map(|part| {
                s.spawn(move || {
                    part.iter()
                        .map(|k| {
                            let r = VehicleSpec::from_catalog_key(k)
                                .and_then(|spec| sizer(&spec, Path::new(".")))
                                .map_err(|e| e.to_string());
                            (k.clone(), r)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("a sizing thread"))
            .collect()
    })
}

#[test]
fn every_class_performance_and_transmission_family_sizes_to_table_73() {
    let keys = keys();
    assert_eq!(keys.len(), 50);
    let mut failures = Vec::new();
    for (key, r) in size_all(&keys, size) {
        let r = match r {
            Ok(r) => r,
            Err(e) => {
                failures.push(format!("{key}: {e}"));
                continue;
            }
        };
        let t = &r.targets;
        let (e060, e5080) = (
            r.zero_to_sixty_s - t.zero_to_sixty_s,
            r.fifty_to_eighty_s - t.fifty_to_eighty_s,
        );
        // Both accelerations met within the tolerance; the binding one within ±0.1 s of its
        // target unless the grade or the top speed needed more power.
        let tol = TIME_TOLERANCE_S + 1e-12;
        let ok = (r.binding == Constraint::Traction || (e060 <= tol && e5080 <= tol))
            && match r.binding {
                Constraint::ZeroToSixty => e060.abs() <= tol,
                Constraint::FiftyToEighty => e5080.abs() <= tol,
                Constraint::Gradeability => r
                    .grade_power_kw
                    .is_some_and(|p| (r.engine_power_kw - p).abs() < 1e-9),
                Constraint::TopSpeed => r
                    .top_speed_power_kw
                    .is_some_and(|p| (r.engine_power_kw - p).abs() < 1e-9),
                // Missed only because no engine meets it: the largest one's time is beyond the
                // target too (checked on its own below).
                Constraint::Traction => traction_explains(&key, &r),
                // A parallel hybrid's floor and a BEV's US06 power; the conventional references
                // sized here have neither.
                Constraint::EngineShare | Constraint::Us06 => false,
            };
        if !ok {
            failures.push(format!(
                "{key}: {:?} with 0-60 {:.3} s (target {}), 50-80 {:.3} s (target {})",
                r.binding,
                r.zero_to_sixty_s,
                t.zero_to_sixty_s,
                r.fifty_to_eighty_s,
                t.fifty_to_eighty_s
            ));
        }
        // The other specifications of the section hold: 6 % at 65 mph at the grade mass, top
        // speed above 100 mph; 0-30 comes before 0-60.
        if !(r.grade_speed_mph >= 65.0
            && r.top_speed_mph > 100.0
            && r.zero_to_thirty_s < r.zero_to_sixty_s)
        {
            failures.push(format!(
                "{key}: grade {:.1} mph, top speed {:.1} mph, 0-30 {:.2} s",
                r.grade_speed_mph, r.top_speed_mph, r.zero_to_thirty_s
            ));
        }
        // Pickups climb with their payload when GVWR leaves less than 900 kg.
        if key.starts_with("pickup/") {
            assert!(r.grade_mass_kg >= r.curb_mass_kg + 900.0 - 1e-9, "{key}");
        }
    }
    assert!(
        failures.is_empty(),
        "{} of 50:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// Jobs size references with `size_engine`, which searches the powers the grade and the top
/// speed need only where the floor might bind: the engine, the figures, the binding constraint and
/// the iterations are those of `size` to the bit (`Debug` prints each `f64` exactly), and so is
/// any error.
#[test]
fn size_engine_gives_what_size_gives() {
    let keys = keys();
    let searched = size_all(&keys, size);
    let unsearched = size_all(&keys, size_engine);
    let mut skipped = 0;
    for ((key, a), (_, b)) in searched.iter().zip(&unsearched) {
        let b = b.clone().map(|mut b| {
            if b.grade_power_kw.is_none() {
                skipped += 1;
                if let Ok(a) = a {
                    (b.grade_power_kw, b.top_speed_power_kw) =
                        (a.grade_power_kw, a.top_speed_power_kw);
                }
            }
            b
        });
        assert_eq!(format!("{a:?}"), format!("{b:?}"), "{key}");
    }
    // Most references are sized by their accelerations, far above the floor: those skip it.
    assert!(
        skipped * 2 > keys.len(),
        "{skipped} of {} skipped the floor",
        keys.len()
    );
}

/// A traction-limited result: the largest engine misses a target, and the sized one is within
/// 0.2 s of the largest one's times.
fn traction_explains(key: &str, r: &SizingResult) -> bool {
    let Some(best) = r
        .iterations
        .iter()
        .find(|i| i.engine_power_kw == simcore::sizing::MAX_POWER_KW)
    else {
        return false;
    };
    let t = &r.targets;
    let misses = best.zero_to_sixty_s > t.zero_to_sixty_s + TIME_TOLERANCE_S
        || best.fifty_to_eighty_s > t.fifty_to_eighty_s + TIME_TOLERANCE_S;
    let close = r.zero_to_sixty_s <= best.zero_to_sixty_s + 2.0 * TIME_TOLERANCE_S + 1e-9
        && r.fifty_to_eighty_s <= best.fifty_to_eighty_s + 2.0 * TIME_TOLERANCE_S + 1e-9;
    eprintln!(
        "{key}: traction-limited, 0-60 {:.2} s at {:.0} kW ({:.2} s at 800 kW)",
        r.zero_to_sixty_s, r.engine_power_kw, best.zero_to_sixty_s
    );
    misses && close
}

/// The defect of issue 9: 0-60 mph rose with power (9.8 s at 800 kW for a midsize premium car,
/// 7.06 s at 181 kW). With traction control counting the rotating parts, more power never makes
/// a car slower (a few hundredths from the engine-mass regression and the step), and no car beats
/// the grip: at 0.9 × 0.55 g it passes 1 ft, where the clock starts, at √(2·a·0.3048) = 1.72 m/s,
/// and needs at least (26.82 − 1.72) / 4.854 = 5.17 s more to 60 mph.
#[test]
fn zero_to_sixty_does_not_rise_with_power() {
    let a = 0.9 * 0.55 * G;
    let bound = (mph_to_mps(60.0) - (2.0 * a * M_PER_FT).sqrt()) / a;
    let keys: Vec<String> = FAMILIES
        .iter()
        .map(|(t, e)| format!("midsize/premium/conv/{e}/{t}/MR0/AERO0/ROLL0"))
        .collect();
    std::thread::scope(|s| {
        for key in &keys {
            s.spawn(move || {
                let spec = VehicleSpec::from_catalog_key(key).unwrap();
                let mut last = f64::INFINITY;
                for kw in [150.0, 200.0, 300.0, 400.0, 600.0, 800.0] {
                    let mut sp = spec.clone();
                    sp.engine_mut().unwrap().power_kw = Some(kw);
                    let veh = build(&sp, Path::new(".")).unwrap();
                    let t = acceleration_times(&veh).unwrap().zero_to_sixty_s;
                    assert!(
                        t <= last + 0.05,
                        "{key}: {t:.3} s at {kw} kW after {last:.3} s"
                    );
                    assert!(t >= bound, "{key}: {t:.3} s at {kw} kW beats the grip");
                    last = t;
                }
            });
        }
    });
}

/// A full-pedal run at 500 kW, where traction control holds every family at the grip: no step
/// accelerates the car beyond 0.9 × 0.55 g (the tyre force over the static mass bounds the
/// acceleration of the heavier equivalent mass), and the energy booked by each step (the
/// traction-limited converter launch, launch clutch, CVT and the upshifts whose shifting clutches
/// slip) closes the balance against the engine work to rounding.
#[test]
fn full_pedal_runs_stay_within_the_grip_and_close_their_energy_balance() {
    use simcore::powertrain::{Demand, StepEnv};
    let a_max = 0.9 * 0.55 * G;
    for (t, e) in FAMILIES {
        let key = format!("midsize/premium/conv/{e}/{t}/MR0/AERO0/ROLL0");
        let mut spec = VehicleSpec::from_catalog_key(&key).unwrap();
        spec.engine_mut().unwrap().power_kw = Some(500.0);
        let veh = build(&spec, Path::new(".")).unwrap();
        let pt = veh.powertrain.prepare(&veh.body);
        let mut st = veh.powertrain.initial_state();
        let (dt, mut v) = (0.05, 0.0);
        let (mut work, mut dest) = (0.0, 0.0);
        let mut shifts = 0;
        while v < mph_to_mps(80.0) {
            let out = pt.step::<true>(&mut st, Demand::FullThrottle, &StepEnv::new(v, 0.0, dt));
            let a = (out.v_next - v) / dt;
            assert!(a <= a_max * (1.0 + 1e-9), "{key}: {a} m/s² at {v} m/s");
            let x = &out.energy;
            work += out.engine_work_j;
            assert_eq!(x.engine_work_j.to_bits(), out.engine_work_j.to_bits());
            dest += x.mechanical_destinations_j();
            shifts += usize::from(out.shift_started);
            v = out.v_next;
        }
        let rel = (work - dest).abs() / work;
        assert!(rel < 1e-9, "{key}: {work} J vs {dest} J");
        // Geared boxes shift on the way to 80 mph, so the slipping upshift is exercised.
        assert!(
            t.starts_with("CVT") || shifts >= 2,
            "{key}: {shifts} shifts"
        );
    }
}
