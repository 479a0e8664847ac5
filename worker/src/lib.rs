#![warn(missing_docs)]
//! The cafesim worker library. It will hold the session with the head (hello, pull, heartbeats,
//! results kept until acknowledged), the rayon bridge and the outbox (issue 4); for now it only
//! names the simulator and protocol versions a worker would announce.
//!
//! # Layout
//! - [`build_info`]: the versions a worker states in its hello.

/// Simulator and protocol versions, as a worker announces them.
pub fn build_info() -> String {
    format!(
        "simcore {} / protocol v{}",
        simcore::SIMULATOR_VERSION,
        cafesim_proto::PROTOCOL_VERSION
    )
}
