#![warn(missing_docs)]
//! The cafesim head and operator command line.
//!
//! # Layout
//! - [`cli`]: the `cafesim` command line.
//! - [`check_sizing`]: `cafesim plan --check-sizing` (every reference of a study sized, nothing run).
//! - [`commands`]: the `simulate` and `size` commands (vehicle file in, summary out).
//! - [`store`]: the sled result store (first commit wins, flushed before it counts).
//! - [`study`]: study files, their validation and expansion into variants and references.
//! - [`local`]: a whole study in this process on a rayon pool (the no-head baseline) and the CSV
//!   export.
//! - [`plot`]: PNG plot of an engine's BSFC map.
//! - [`catalog_cmd`]: the `catalog` command (the technology catalog as tables or JSON).
//! - [`launch`]: `cafesim run` (a head and local worker processes), `cafesim head`, and the
//!   operator client commands.
//! - [`validate_cmd`], [`validate_stats`]: `cafesim validate` (measured vehicles of EPA's Test
//!   Car List through the two-cycle procedure, error table) and `cafesim import-epa` (the same
//!   rows as vehicle files); the statistics (median, nearest-rank P90, groups).
//! - [`server`]: the head proper: gRPC services, the event loop that owns the scheduler, leases,
//!   the store writer.

pub mod catalog_cmd;
pub mod check_sizing;
pub mod cli;
pub mod commands;
pub mod launch;
pub mod local;
pub mod plot;
pub mod server;
pub mod store;
pub mod study;
pub mod validate_cmd;
pub mod validate_stats;
