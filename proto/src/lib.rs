#![warn(missing_docs)]
//! Wire protocol of cafesim: the versioned `cafesim.v1` package shared by the head and workers.
//!
//! # Layout
//! - [`PROTOCOL_VERSION`]: the version a worker states in its hello and the head checks.
//!
//! The service definitions (`proto/cafesim/v1/*.proto`) and their generated code arrive with the
//! head/worker work (issue 4).

/// Protocol version checked on every worker hello.
pub const PROTOCOL_VERSION: u32 = 1;
