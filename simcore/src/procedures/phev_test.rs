//! The plug-in hybrid test of the report's "Plug-In HEVs" section, driven: the charge-depleting (CD)
//! cycles from a full charge until the battery reaches its charge-sustaining level, the
//! charge-sustaining (CS) two-cycle (SAE J1711, as a hybrid's), and the arithmetic of
//! [`super::phev`] over them (Eq 8-18): CD range and cycle count, utility-factor weights, the
//! weighted fuel and electricity, the all-electric range.
//!
//! - Each CD cycle starts hot where the previous ended (the report's 10-minute soak between UDDS
//!   cycles and 4-second wait between HWFET cycles change no state the model carries but the SOC,
//!   which they keep). The UDDS (city) and HWFET (highway) parts are driven from a full charge
//!   each; a part's last cycle is the transition cycle, the first in which the battery reached its
//!   charge-sustaining SOC and the controller went over to charge-sustaining (the next cycle
//!   would start there). The charge-sustaining runs start charge-sustaining whatever their SOC.
//! - The first UDDS of the CD test is the cold one (Eq 8-10, `N_cold` = 1): its cold-start fuel
//!   penalty `CF` is the FTP's correction (Eq 1, the vehicle's [`ColdStart`]) of that cycle's own
//!   bags, `CF = 1 − M / M*` with `M* = f₁·M₁ + m_extra + f₂·M₂`; a cycle that burns no fuel
//!   carries none. The HWFET cycles are hot; the CS figures carry the FTP's (Eq 1).
//! - The transition cycle's CD share is interpolated from the net battery energy
//!   ([`Transition::EnergyRate`]).
//! - Utility factors: SAE J2841's fleet curves of city and highway driving (`FUF_city`,
//!   `FUF_highway`) for the two parts; combined 55/45 (Eq 3).
//! - The all-electric range of a part is the distance driven before the engine first ran, or the
//!   cycle CD range when it never ran; the equivalent all-electric range is
//!   [`super::phev::equivalent_all_electric_range_m`]'s.

use serde::Serialize;

use super::cold_start::ColdStart;
use super::epa_two_cycle::{run_two_cycle_with, TwoCycleResult};
use super::phev::{
    all_electric_range_m, combined, equivalent_all_electric_range_m, phev_part, CdCycle,
    PhevCombined, PhevParams, PhevPart, Transition,
};
use super::run_builtin_cycle_with;
use super::utility_factor::{UfCurve, UtilityFactor};
use crate::cycle::BuiltinCycle;
use crate::error::{Error, Result};
use crate::sim::{CycleResult, SimOptions};
use crate::units::{L_PER_GAL, M_PER_MILE};
use crate::vehicle::Vehicle;

/// Most CD cycles of one part (a 60 kWh pack at 150 Wh/mi would need 53 UDDS).
pub const MAX_CD_CYCLES: usize = 80;

/// One part (city or highway) of the CD test.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CdTest {
    /// The cycles driven, the transition cycle last.
    pub cycles: Vec<CdCycle>,
    /// SOC at the start of the first and the end of the last.
    pub soc: (f64, f64),
    /// The cold-start fuel penalty `CF` of its cold cycle (Eq 10; 0 without one).
    pub cold_factor: f64,
    /// All-electric range (m).
    pub aer_m: f64,
    /// Equivalent all-electric range (m), SAE J1711: the CD range times the share of the CS fuel
    /// the CD cycles did not burn.
    pub eaer_m: f64,
    /// The weighted figures.
    pub part: PhevPart,
}

/// The whole PHEV test.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PhevTest {
    /// The charge-sustaining two-cycle.
    pub cs: TwoCycleResult,
    /// The UDDS part.
    pub city: CdTest,
    /// The HWFET part.
    pub highway: CdTest,
    /// City and highway combined 55/45.
    pub combined: PhevCombined,
    /// The parameters of the weighting.
    pub params: PhevParams,
}

impl PhevTest {
    /// Utility-factor weighted fuel consumption (gal/100 mi): city, highway, combined.
    pub fn fuel_gal_per_100mi(&self, density_kg_per_m3: f64) -> (f64, f64, f64) {
        let g = |kg_per_m: f64| super::phev::fuel_gal_per_100mi(kg_per_m, density_kg_per_m3);
        (
            g(self.city.part.fuel_kg_per_m),
            g(self.highway.part.fuel_kg_per_m),
            g(self.combined.fuel_kg_per_m),
        )
    }

    /// The combined utility factor of the CD range: the parts' weighted 55/45.
    pub fn utility_factor(&self) -> f64 {
        super::phev::CITY_WEIGHT * self.city.part.uf_cd
            + super::phev::HIGHWAY_WEIGHT * self.highway.part.uf_cd
    }
}

/// Runs the PHEV test at step `dt_s` (`opts` as for the two-cycle: figures only, or booked).
pub fn run_phev_test(veh: &Vehicle, dt_s: f64, opts: &SimOptions) -> Result<PhevTest> {
    let ((_, full), target) = veh
        .powertrain
        .soc_window_and_target()
        .filter(|_| veh.powertrain.is_plug_in())
        .ok_or_else(|| Error::Simulation {
            cycle: "phev".into(),
            step: 0,
            time_s: 0.0,
            reason: format!(
                "the plug-in test needs a plug-in hybrid, not a `{}` powertrain",
                veh.powertrain.kind()
            ),
        })?;
    let cs = run_two_cycle_with(veh, dt_s, opts)?.0;
    let params = PhevParams::default();
    let cold = ColdStart::for_rule(veh.cold_start, veh.turbo)?;
    let (_, density) = veh.powertrain.fuel_properties();
    // The CS fuel of each part (kg/m): the FTP's (Eq 1, cold-corrected) and the HWFET's.
    let ftp_kg_per_m = cs.ftp.gal_per_100mi / 100.0 / M_PER_MILE * L_PER_GAL / 1000.0 * density;
    let hwfet_kg_per_m = cs.hwfet.fuel_kg / cs.hwfet.distance_m;
    let part = |cycle: BuiltinCycle, curve: UfCurve, fuel_cs: f64| -> Result<CdTest> {
        let mut cold_factor = 0.0;
        let mut soc = full;
        let mut cycles = Vec::new();
        let mut first_on_m = None;
        let mut driven_m = 0.0;
        loop {
            let o = SimOptions {
                initial_soc: Some(soc),
                charge_depleting: true,
                ..*opts
            };
            let r = run_builtin_cycle_with(veh, cycle, dt_s, &o)?.0;
            if first_on_m.is_none() {
                first_on_m = r.engine_first_on_m.map(|d| driven_m + d);
            }
            driven_m += r.distance_m;
            let first_city = cycle == BuiltinCycle::Udds && cycles.is_empty();
            if first_city {
                cold_factor = cold_start_factor(&r, &cold);
            }
            cycles.push(CdCycle {
                fuel_kg: r.fuel_kg,
                battery_net_j: r.battery_j,
                distance_m: r.distance_m,
                cold: first_city,
            });
            soc = r.soc_end.unwrap_or(soc);
            if !r.charge_depleting_at_end {
                break;
            }
            if cycles.len() == MAX_CD_CYCLES {
                return Err(Error::Simulation {
                    cycle: cycle.to_string(),
                    step: 0,
                    time_s: 0.0,
                    reason: format!(
                        "the battery did not reach its charge-sustaining SOC {target:.3} in \
                         {MAX_CD_CYCLES} charge-depleting cycles (SOC {soc:.3})"
                    ),
                });
            }
        }
        let uf = UtilityFactor::j2841(curve)?;
        let p = PhevParams {
            cold_factor,
            ..params
        };
        let part = phev_part(&cycles, fuel_cs, &uf, &p, Transition::EnergyRate)?;
        let aer_m = all_electric_range_m(&part.range, first_on_m)?;
        let eaer_m = equivalent_all_electric_range_m(&cycles, fuel_cs)?;
        Ok(CdTest {
            cycles,
            soc: (full, soc),
            cold_factor,
            aer_m,
            eaer_m,
            part,
        })
    };
    let city = part(BuiltinCycle::Udds, UfCurve::FufCity, ftp_kg_per_m)?;
    let highway = part(BuiltinCycle::Hwfet, UfCurve::FufHighway, hwfet_kg_per_m)?;
    let combined = combined(&city.part, &highway.part);
    Ok(PhevTest {
        cs,
        city,
        highway,
        combined,
        params,
    })
}

/// The cold-start fuel penalty `CF` of Eq 10 for a UDDS driven cold: `1 − M / M*`, `M*` the
/// FTP's cold-corrected fuel of the cycle's two bags (Eq 1's bag 1 and 2 factors and the extra
/// fuel); 0 for a cycle that burned no fuel (the engine never ran cold) or has no bags.
fn cold_start_factor(r: &CycleResult, cold: &ColdStart) -> f64 {
    if r.fuel_kg <= 0.0 || r.phases.len() != 2 {
        return 0.0;
    }
    let (b1, b2) = (r.phases[0].fuel_kg, r.phases[1].fuel_kg);
    let corrected = b1 * cold.bag1_factor + cold.bag1_extra_kg + b2 * cold.bag2_factor;
    if corrected > r.fuel_kg {
        (1.0 - r.fuel_kg / corrected).clamp(0.0, 0.999)
    } else {
        0.0
    }
}
