//! Test procedures (report "Test Procedure and Energy Consumption Calculations"): the EPA two-cycle
//! procedure with the cold-start correction of Table 72, single cycles, and the performance tests
//! used by sizing.

pub mod bev_test;
pub mod cold_start;
pub mod epa_two_cycle;
pub mod hev;
pub mod performance;
pub mod phev;
pub mod phev_test;
pub mod utility_factor;

use std::fmt;
use std::str::FromStr;

use serde::Serialize;

use crate::cycle::{BuiltinCycle, DriveCycle};
use crate::error::{Error, Result};
use crate::sim::{simulate, CycleResult, SimOptions, Trace};
use crate::vehicle::Vehicle;

pub use epa_two_cycle::{
    run_two_cycle, run_two_cycle_traced, run_two_cycle_with, FtpResult, TwoCycleResult,
};

/// A procedure the command line and the head can ask for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Procedure {
    /// FTP (UDDS, cold-corrected) + HWFET, combined 55/45.
    Epa2Cycle,
    /// One hot UDDS.
    Udds,
    /// One hot HWFET.
    Hwfet,
    /// One hot US06.
    Us06,
}

impl FromStr for Procedure {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "epa2cycle" => Ok(Self::Epa2Cycle),
            "udds" => Ok(Self::Udds),
            "hwfet" => Ok(Self::Hwfet),
            "us06" => Ok(Self::Us06),
            _ => Err(Error::UnknownName {
                kind: "procedure".into(),
                name: s.into(),
                known: "epa2cycle, udds, hwfet, us06".into(),
            }),
        }
    }
}

impl fmt::Display for Procedure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Epa2Cycle => "epa2cycle",
            Self::Udds => "udds",
            Self::Hwfet => "hwfet",
            Self::Us06 => "us06",
        })
    }
}

/// Options that book the energy flows, with or without the time series.
fn booked(record: bool) -> SimOptions {
    SimOptions {
        record_trace: record,
        energy_balance: true,
        initial_soc: None,
        charge_depleting: false,
    }
}

/// Runs one built-in cycle hot at step `dt_s`, booking the energy flows. Every procedure refuses a
/// step outside (0, [`MAX_STEP_S`](crate::sim::MAX_STEP_S)] s.
pub fn run_cycle(
    veh: &Vehicle,
    cycle: BuiltinCycle,
    dt_s: f64,
    record: bool,
) -> Result<(CycleResult, Option<Trace>)> {
    run_builtin_cycle_with(veh, cycle, dt_s, &booked(record))
}

/// Runs one built-in cycle hot at step `dt_s` with explicit options, on the trace resampled once
/// per process ([`BuiltinCycle::sampled`]).
pub fn run_builtin_cycle_with(
    veh: &Vehicle,
    cycle: BuiltinCycle,
    dt_s: f64,
    opts: &SimOptions,
) -> Result<(CycleResult, Option<Trace>)> {
    crate::sim::check_step(dt_s)?;
    let sampled = cycle.sampled(dt_s)?;
    simulate(veh, &sampled, opts)
}

/// Runs any drive cycle hot at step `dt_s`, booking the energy flows.
pub fn run_drive_cycle(
    veh: &Vehicle,
    cycle: &DriveCycle,
    dt_s: f64,
    record: bool,
) -> Result<(CycleResult, Option<Trace>)> {
    run_drive_cycle_with(veh, cycle, dt_s, &booked(record))
}

/// Runs any drive cycle hot at step `dt_s` with explicit options (figures only, without energy
/// flows, for `SimOptions::default()`).
pub fn run_drive_cycle_with(
    veh: &Vehicle,
    cycle: &DriveCycle,
    dt_s: f64,
    opts: &SimOptions,
) -> Result<(CycleResult, Option<Trace>)> {
    crate::sim::check_step(dt_s)?;
    let sampled = cycle.resample(dt_s)?;
    simulate(veh, &sampled, opts)
}
