//! One UDDS at 0.1 s for the midsize example vehicle, for its BISG mild-hybrid and parallel HEV
//! versions, and for the midsize BEV300: the speed targets of the simulation core.

use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use simcore::cycle::{BuiltinCycle, DriveCycle};
use simcore::sim::{simulate, SimOptions};
use simcore::vehicle::{build, VehicleSpec};

fn udds(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let spec = VehicleSpec::from_path(&dir.join("midsize_base.toml")).expect("example vehicle");
    let veh = build(&spec, &dir).expect("builds");
    let cyc = DriveCycle::builtin(BuiltinCycle::Udds)
        .resample(0.1)
        .expect("resample");
    c.bench_function("udds_midsize_0p1s", |b| {
        b.iter(|| simulate(&veh, &cyc, &SimOptions::default()).expect("runs"))
    });
    let spec = VehicleSpec::from_path(&dir.join("midsize_bisg.toml")).expect("example vehicle");
    let bisg = build(&spec, &dir).expect("builds");
    c.bench_function("udds_bisg_0p1s", |b| {
        b.iter(|| simulate(&bisg, &cyc, &SimOptions::default()).expect("runs"))
    });
    let spec = VehicleSpec::from_path(&dir.join("midsize_par_hev.toml")).expect("example vehicle");
    let par = build(&spec, &dir).expect("builds");
    c.bench_function("udds_par_hev_0p1s", |b| {
        b.iter(|| simulate(&par, &cyc, &SimOptions::default()).expect("runs"))
    });
    let spec = VehicleSpec::from_path(&dir.join("midsize_bev300.toml")).expect("example vehicle");
    let bev = build(&spec, &dir).expect("builds");
    c.bench_function("udds_bev300_0p1s", |b| {
        b.iter(|| simulate(&bev, &cyc, &SimOptions::default()).expect("runs"))
    });
}

criterion_group!(benches, udds);
criterion_main!(benches);
