#![warn(missing_docs)]
//! The cafesim head and operator command line.
//!
//! # Layout
//! - [`commands`]: the `simulate` and `size` commands (vehicle file in, summary out).
//! - [`store`]: the sled result store (first commit wins, flushed before it counts).
//! - [`study`]: study files, their validation and expansion into variants and references.
//! - [`local`]: a whole study in this process on a rayon pool (the no-head baseline) and the CSV
//!   export.
//! - [`plot`]: PNG plot of an engine's BSFC map.
//! - [`catalog_cmd`]: the `catalog` command (the technology catalog as tables or JSON).
//!
//! The head proper (study expansion, inheritance graph, scheduler, store, gRPC services) arrives
//! with issue 4.

pub mod catalog_cmd;
pub mod commands;
pub mod local;
pub mod plot;
pub mod store;
pub mod study;
