//! Runs an example vehicle (`VEHICLE`, default `midsize_base.toml` of `examples/`) over the UDDS `N`
//! times (default 500) and prints the time per cycle: a steady workload for profilers
//! (`N=10 valgrind --tool=callgrind target/release/examples/udds_loop` counts instructions, which
//! do not vary with the machine's load the way wall-clock time does).

use std::path::Path;

use simcore::cycle::{BuiltinCycle, DriveCycle};
use simcore::sim::{simulate, SimOptions};
use simcore::vehicle::{build, VehicleSpec};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let file = std::env::var("VEHICLE").unwrap_or_else(|_| "midsize_base.toml".into());
    let spec = VehicleSpec::from_path(&dir.join(file))?;
    let veh = build(&spec, &dir)?;
    let cyc = DriveCycle::builtin(BuiltinCycle::Udds).resample(0.1)?;
    let n: usize = std::env::var("N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(500);
    let t0 = std::time::Instant::now();
    let mut fuel = 0.0;
    for _ in 0..n {
        fuel += simulate(&veh, &cyc, &SimOptions::default())?.0.fuel_kg;
    }
    let per = t0.elapsed().as_secs_f64() * 1e3 / n.max(1) as f64;
    println!("{n} UDDS runs: {per:.3} ms per cycle (fuel {fuel:.6} kg in all)");
    Ok(())
}
