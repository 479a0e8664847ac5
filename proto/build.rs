//! Generates the Rust code of the `cafesim.v1` protocol at build time, with `protoc` from the
//! `protoc-bin-vendored` crate so that no system package is needed.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let protoc = protoc_bin_vendored::protoc_bin_path()?;
    // SAFETY: build scripts are single-threaded; PROTOC is read by tonic-prost-build below.
    unsafe { std::env::set_var("PROTOC", protoc) };
    let files = [
        "proto/cafesim/v1/common.proto",
        "proto/cafesim/v1/worker.proto",
        "proto/cafesim/v1/operator.proto",
    ];
    for f in files {
        println!("cargo:rerun-if-changed={f}");
    }
    tonic_prost_build::configure().compile_protos(&files, &["proto"])?;
    Ok(())
}
