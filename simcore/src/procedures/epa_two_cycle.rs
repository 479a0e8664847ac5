//! The EPA two-cycle procedure for conventional vehicles (report Eq 1-3): the UDDS is run hot and
//! split into bag 1 (0-505 s) and bag 2; bag 3 is the hot bag 1. Urban fuel consumption weights the
//! cold half 0.43 and the hot half 0.57 (Eq 1) after the cold-start correction; highway is one hot
//! HWFET (Eq 2); combined = 0.55 urban + 0.45 highway, in fuel consumption (Eq 3).

use serde::Serialize;

use super::cold_start::ColdStart;
use super::run_builtin_cycle_with;
use crate::cycle::BuiltinCycle;
use crate::error::{Error, Result};
use crate::procedures::hev;
use crate::sim::{CycleResult, SimOptions, Trace};
use crate::units::{L_PER_GAL, M_PER_MILE};
use crate::vehicle::Vehicle;

/// FTP figures from the hot UDDS.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FtpResult {
    /// Cold-start factors used.
    pub cold_start: ColdStart,
    /// Bag volumes of fuel (L): cold bag 1, bag 2 (corrected), hot bag 3.
    pub bag_fuel_l: [f64; 3],
    /// Bag distances (m).
    pub bag_distance_m: [f64; 3],
    /// Urban fuel consumption (gal/100 mi), Eq 1.
    pub gal_per_100mi: f64,
    /// Urban fuel consumption (L/100 km).
    pub l_per_100km: f64,
    /// Urban fuel economy (mpg).
    pub mpg: f64,
    /// CO2 (g/mi), from the weighted fuel.
    pub co2_g_per_mi: f64,
}

/// Result of the two-cycle procedure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TwoCycleResult {
    /// The hot UDDS.
    pub udds: CycleResult,
    /// FTP (Eq 1).
    pub ftp: FtpResult,
    /// The hot HWFET (Eq 2).
    pub hwfet: CycleResult,
    /// Combined fuel consumption (gal/100 mi), Eq 3.
    pub combined_gal_per_100mi: f64,
    /// Combined (L/100 km).
    pub combined_l_per_100km: f64,
    /// Combined fuel economy (mpg).
    pub combined_mpg: f64,
    /// Combined CO2 (g/mi).
    pub combined_co2_g_per_mi: f64,
    /// For a vehicle with a traction battery, how the charge-sustaining runs went (SAE J1711).
    pub charge_sustaining: Option<ChargeSustaining>,
}

/// The charge-sustaining runs of a hybrid's two-cycle procedure (report "Hybrid EVs": the cycles
/// are repeated until the initial and final SOC are within 0.5 %, SAE J1711): each cycle starts at
/// the SOC its controller holds and is driven again from where it ended until it balances, at most
/// [`MAX_CS_RUNS`] times; the figures are those of its last run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChargeSustaining {
    /// UDDS runs driven.
    pub udds_runs: usize,
    /// HWFET runs driven.
    pub hwfet_runs: usize,
    /// Both cycles' last runs are within the tolerance.
    pub balanced: bool,
    /// SOC at the start and the end of the last UDDS.
    pub udds_soc: (f64, f64),
    /// SOC at the start and the end of the last HWFET.
    pub hwfet_soc: (f64, f64),
}

/// Most runs of one cycle in a charge-sustaining procedure.
pub const MAX_CS_RUNS: usize = 10;

/// gal/100 mi to L/100 km.
fn to_l_per_100km(gal_per_100mi: f64) -> f64 {
    gal_per_100mi * L_PER_GAL / (M_PER_MILE / 1000.0)
}

/// Computes the FTP figures of Eq 1 from a hot UDDS with its two bags.
pub fn ftp_from_udds(
    udds: &CycleResult,
    density: f64,
    co2_per_kg: f64,
    cold: ColdStart,
) -> Result<FtpResult> {
    if udds.phases.len() != 2 {
        return Err(Error::Simulation {
            cycle: udds.cycle.clone(),
            step: 0,
            time_s: 0.0,
            reason: format!(
                "the FTP needs the UDDS split in 2 bags, got {}",
                udds.phases.len()
            ),
        });
    }
    let litres = |kg: f64| kg / density * 1000.0;
    let (b1, b2) = (&udds.phases[0], &udds.phases[1]);
    let v1 = litres(b1.fuel_kg * cold.bag1_factor + cold.bag1_extra_kg);
    let v2 = litres(b2.fuel_kg) * cold.bag2_factor;
    let v3 = litres(b1.fuel_kg);
    let (d1, d2, d3) = (b1.distance_m, b2.distance_m, b1.distance_m);
    let mi = |m: f64| m / M_PER_MILE;
    let gal = |l: f64| l / L_PER_GAL;
    // Eq 1, in gallons per mile.
    let fc = 0.43 * gal(v1 + v2) / mi(d1 + d2) + 0.57 * gal(v3 + v2) / mi(d3 + d2);
    let kg_per_mi = fc * L_PER_GAL * density / 1000.0;
    Ok(FtpResult {
        cold_start: cold,
        bag_fuel_l: [v1, v2, v3],
        bag_distance_m: [d1, d2, d3],
        gal_per_100mi: fc * 100.0,
        l_per_100km: to_l_per_100km(fc * 100.0),
        mpg: 1.0 / fc,
        co2_g_per_mi: kg_per_mi * co2_per_kg * 1000.0,
    })
}

/// Runs the two-cycle procedure at step `dt_s`, booking the energy flows of both cycles.
pub fn run_two_cycle(veh: &Vehicle, dt_s: f64) -> Result<TwoCycleResult> {
    Ok(run_two_cycle_traced(veh, dt_s, false)?.0)
}

/// Runs the two-cycle procedure at step `dt_s`, booking the energy flows; with `record`, also
/// returns the UDDS and HWFET traces.
pub fn run_two_cycle_traced(
    veh: &Vehicle,
    dt_s: f64,
    record: bool,
) -> Result<(TwoCycleResult, Option<(Trace, Trace)>)> {
    let opts = SimOptions {
        record_trace: record,
        energy_balance: true,
        initial_soc: None,
        charge_depleting: false,
    };
    run_two_cycle_with(veh, dt_s, &opts)
}

/// Runs the two-cycle procedure at step `dt_s` with explicit options (`SimOptions::default()`: the
/// figures only, no energy flows, no traces; what a study's jobs need).
pub fn run_two_cycle_with(
    veh: &Vehicle,
    dt_s: f64,
    opts: &SimOptions,
) -> Result<(TwoCycleResult, Option<(Trace, Trace)>)> {
    let ((udds, udds_trace), (hwfet, hwfet_trace), charge_sustaining) =
        match veh.powertrain.soc_window_and_target() {
            None => {
                let cycle = |c: BuiltinCycle| run_builtin_cycle_with(veh, c, dt_s, opts);
                (
                    cycle(BuiltinCycle::Udds)?,
                    cycle(BuiltinCycle::Hwfet)?,
                    None,
                )
            }
            Some((_, target)) => {
                let balanced = |c: BuiltinCycle| {
                    hev::repeat_until_balanced(target, hev::SOC_TOLERANCE, MAX_CS_RUNS, |soc| {
                        let o = SimOptions {
                            initial_soc: Some(soc),
                            ..*opts
                        };
                        let r = run_builtin_cycle_with(veh, c, dt_s, &o)?;
                        let end = r.0.soc_end.unwrap_or(soc);
                        Ok((r, end))
                    })
                };
                let (u, h) = (
                    balanced(BuiltinCycle::Udds)?,
                    balanced(BuiltinCycle::Hwfet)?,
                );
                let soc = |r: &hev::Repeated<_>| {
                    let n = r.soc_history.len();
                    (r.soc_history[n - 2], r.soc_history[n - 1])
                };
                let cs = ChargeSustaining {
                    udds_runs: u.runs,
                    hwfet_runs: h.runs,
                    balanced: u.balanced && h.balanced,
                    udds_soc: soc(&u),
                    hwfet_soc: soc(&h),
                };
                (u.last, h.last, Some(cs))
            }
        };
    let (_, density) = veh.powertrain.fuel_properties();
    let ftp = ftp_from_udds(
        &udds,
        density,
        veh.co2_per_kg_fuel,
        ColdStart::for_rule(veh.cold_start, veh.turbo)?,
    )?;
    let combined = 0.55 * ftp.gal_per_100mi + 0.45 * hwfet.gal_per_100mi;
    let traces = udds_trace.zip(hwfet_trace);
    let result = TwoCycleResult {
        combined_l_per_100km: to_l_per_100km(combined),
        combined_mpg: 100.0 / combined,
        combined_co2_g_per_mi: 0.55 * ftp.co2_g_per_mi + 0.45 * hwfet.co2_g_per_mi,
        combined_gal_per_100mi: combined,
        charge_sustaining,
        udds,
        ftp,
        hwfet,
    };
    Ok((result, traces))
}
