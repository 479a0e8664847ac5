//! The time-step loop: the driver follows the sampled trace, the powertrain steps, the accumulator
//! sums. The loop allocates nothing (the trace, when asked for, is sized before the loop).

pub mod summary;
pub mod trace;

use crate::cycle::SampledCycle;
use crate::error::{Error, Result};
use crate::powertrain::{Demand, StepEnv};
use crate::vehicle::Vehicle;

pub use summary::{CycleResult, EnergyBalance, ShiftCounts};
pub use trace::Trace;

/// Options of one simulation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SimOptions {
    /// Record the time-series trace.
    pub record_trace: bool,
}

/// Simulates a vehicle over a sampled cycle from a hot standstill.
pub fn simulate(
    veh: &Vehicle,
    cyc: &SampledCycle,
    opts: &SimOptions,
) -> Result<(CycleResult, Option<Trace>)> {
    let n = cyc.len();
    let mut st = veh.powertrain.initial_state();
    let mut drv = crate::control::driver::DriverState::default();
    let mut acc = summary::Accumulator::new(cyc.phases.len());
    let mut trace = opts.record_trace.then(|| Trace::with_capacity(n));
    let band = veh.driver.miss_band_mps;
    let la = cyc.look_ahead(veh.driver.lookahead_s);
    let mut v = cyc.speed_mps[0];
    let mut phase = 0;
    for k in 0..n.saturating_sub(1) {
        let dt = cyc.time_s[k + 1] - cyc.time_s[k];
        let a = veh.driver.desired_acceleration(
            &mut drv,
            v,
            cyc.speed_mps[k],
            cyc.speed_ahead_by(k, &la),
            dt,
        );
        let env = StepEnv {
            v,
            grade: cyc.grade[k],
            dt,
        };
        let out = veh
            .powertrain
            .step(&veh.body, &mut st, Demand::Acceleration(a), &env);
        if !(out.v_next.is_finite()
            && out.fuel_kg.is_finite()
            && out.engine_speed_radps.is_finite())
        {
            return Err(Error::Simulation {
                cycle: cyc.name.clone(),
                step: k,
                time_s: cyc.time_s[k],
                reason: format!(
                    "non-finite state (speed {}, engine speed {}, fuel {})",
                    out.v_next, out.engine_speed_radps, out.fuel_kg
                ),
            });
        }
        if let Some(p) = cyc.phase_index_of_step(k) {
            phase = p;
        }
        acc.add(
            &out,
            v,
            cyc.speed_mps[k],
            cyc.speed_mps[k + 1],
            dt,
            band,
            phase,
        );
        if let Some(t) = trace.as_mut() {
            t.push(cyc.time_s[k + 1], cyc.speed_mps[k + 1], &out, dt);
        }
        v = out.v_next;
    }
    let names: Vec<String> = cyc.phases.iter().map(|p| p.name.clone()).collect();
    let (lhv, density) = veh.powertrain.fuel_properties();
    let result = acc.finish(
        &cyc.name,
        cyc.time_s[n - 1] - cyc.time_s[0],
        &names,
        veh.powertrain.n_gears(),
        density,
        lhv,
        veh.co2_per_kg_fuel,
    );
    Ok((result, trace))
}
