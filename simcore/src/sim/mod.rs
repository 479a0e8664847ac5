//! The time-step loop: the driver follows the sampled trace, the powertrain steps, the accumulator
//! sums. The loop allocates nothing (the trace, when asked for, is sized before the loop).

pub mod summary;
pub mod trace;

use crate::cycle::SampledCycle;
use crate::error::{Error, Result};
use crate::powertrain::{Demand, PowertrainState, Prepared, StepEnv, StepModel, StepOut};
use crate::vehicle::Vehicle;

pub use crate::powertrain::EnergyLedger;
pub use summary::{CycleResult, ShiftCounts};
pub use trace::Trace;

/// Longest simulation step (s). The EPA drive schedules are given at 1 s intervals: a longer step
/// skips points of the schedule, so the driver no longer follows it, and the shift, lock-up and
/// fuel-cut controls, whose delays are about a second, act less often than they are defined.
pub const MAX_STEP_S: f64 = 1.0;

/// Checks a simulation step: in (0, [`MAX_STEP_S`]] seconds.
pub fn check_step(dt_s: f64) -> Result<()> {
    if dt_s > 0.0 && dt_s <= MAX_STEP_S {
        Ok(())
    } else {
        Err(Error::param(
            "simulation",
            "step_s",
            format!("the time step must be in (0, {MAX_STEP_S}] s (the drive schedules are given at 1 s intervals), got {dt_s}"),
        ))
    }
}

/// Options of one simulation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SimOptions {
    /// Record the time-series trace.
    pub record_trace: bool,
    /// Book the energy flows ([`CycleResult::energy`]); a trace books them too (its brake pedal
    /// comes from the brake work).
    pub energy_balance: bool,
    /// Start with the traction battery at this SOC (default: where its controller holds it); no
    /// effect without one.
    pub initial_soc: Option<f64>,
    /// With `initial_soc`, start a plug-in hybrid charge-depleting (when the SOC is above its
    /// charge-sustaining level); otherwise it starts charge-sustaining, whatever the SOC (the
    /// runs of a charge-sustaining test). Without `initial_soc` a plug-in starts fully charged,
    /// charge-depleting.
    pub charge_depleting: bool,
}

/// Simulates a vehicle over a sampled cycle from a hot standstill.
pub fn simulate(
    veh: &Vehicle,
    cyc: &SampledCycle,
    opts: &SimOptions,
) -> Result<(CycleResult, Option<Trace>)> {
    if opts.record_trace || opts.energy_balance {
        run::<true>(veh, cyc, opts)
    } else {
        run::<false>(veh, cyc, opts)
    }
}

/// Prepares the powertrain and runs the loop compiled for it.
fn run<const FULL: bool>(
    veh: &Vehicle,
    cyc: &SampledCycle,
    opts: &SimOptions,
) -> Result<(CycleResult, Option<Trace>)> {
    let st = match opts.initial_soc {
        Some(soc) => veh
            .powertrain
            .initial_state_at_soc(soc, opts.charge_depleting),
        None => veh.powertrain.initial_state(),
    };
    match (veh.powertrain.prepare(&veh.body), st) {
        (Prepared::Conventional(p), PowertrainState::Conventional(s)) => {
            run_loop::<FULL, _>(veh, &p, s, cyc, opts)
        }
        (Prepared::Micro(p), PowertrainState::Micro(s)) => {
            run_loop::<FULL, _>(veh, &p, s, cyc, opts)
        }
        (Prepared::MildBisg(p), PowertrainState::MildBisg(s)) => {
            run_loop::<FULL, _>(veh, &p, s, cyc, opts)
        }
        (Prepared::Parallel(p), PowertrainState::Parallel(s)) => {
            run_loop::<FULL, _>(veh, &p, s, cyc, opts)
        }
        (Prepared::Bev(p), PowertrainState::Bev(s)) => run_loop::<FULL, _>(veh, &p, s, cyc, opts),
        _ => unreachable!("a powertrain's initial state is its own kind"),
    }
}

/// The time-step loop for one powertrain; `FULL` books the energy flows (and the trace, when asked
/// for).
fn run_loop<const FULL: bool, M: StepModel>(
    veh: &Vehicle,
    pt: &M,
    mut st: M::State,
    cyc: &SampledCycle,
    opts: &SimOptions,
) -> Result<(CycleResult, Option<Trace>)> {
    let n = cyc
        .time_s
        .len()
        .min(cyc.speed_mps.len())
        .min(cyc.grade.len());
    let (ts, vs, gs) = (&cyc.time_s[..n], &cyc.speed_mps[..n], &cyc.grade[..n]);
    let soc_start = M::soc(&st);
    let mut drv = crate::control::driver::DriverState::default();
    let mut acc = summary::Accumulator::new(cyc.phases.len());
    let mut trace = (FULL && opts.record_trace).then(|| Trace::with_capacity(n));
    let band = veh.driver.miss_band_mps;
    let la = cyc.look_ahead(veh.driver.lookahead_s);
    let mut v = vs.first().copied().unwrap_or(0.0);
    let mut standstill = Standstill::<M::State>::default();
    let mut next_phase_change = 0;
    let steps = ts.windows(2).zip(vs.windows(2)).zip(gs).enumerate();
    // Every step is the cycle's fixed step, except perhaps the last, which ends the cycle; taking the
    // step itself rather than the difference of two times keeps it the same to the bit.
    let last = n.saturating_sub(2);
    let inv_dt_fixed = 1.0 / cyc.dt_s;
    for (k, ((t, trace_v), &grade)) in steps {
        let (dt, inv_dt) = if k < last {
            (cyc.dt_s, inv_dt_fixed)
        } else {
            let dt = t[1] - t[0];
            (dt, 1.0 / dt)
        };
        let a = veh.driver.desired_acceleration(
            &mut drv,
            v,
            trace_v[0],
            cyc.speed_ahead_by(k, &la),
            dt,
        );
        let env = StepEnv {
            v,
            grade,
            dt,
            inv_dt,
            engine_extra_load_w: 0.0,
            crank_machine: None,
        };
        let out = if v == 0.0 {
            standstill.step::<FULL, M>(pt, &mut st, a, &env)
        } else {
            pt.step_model::<FULL>(&mut st, Demand::Acceleration(a), &env)
        };
        // One test for the three: a NaN or an infinity in any makes the sum non-finite (finite
        // values as large as 1e308 would too, which is no state to go on from either).
        if !(out.v_next + out.fuel_kg + out.engine_speed_radps).is_finite() {
            return Err(non_finite(
                cyc,
                k,
                [out.v_next, out.engine_speed_radps, out.fuel_kg],
            ));
        }
        if k == next_phase_change {
            if let Some(p) = cyc.phase_index_of_step(k) {
                acc.set_phase(p);
            }
            next_phase_change = cyc.next_phase_change(k);
        }
        acc.add::<FULL>(&out, v, trace_v[1], dt, band);
        if FULL {
            if let Some(tr) = trace.as_mut() {
                tr.push(t[1], trace_v[1], &out, dt, M::soc(&st));
            }
        }
        v = out.v_next;
    }
    let names: Vec<String> = cyc.phases.iter().map(|p| p.name.clone()).collect();
    let (lhv, density) = veh.powertrain.fuel_properties();
    let mut result = acc.finish(
        &cyc.name,
        ts[n - 1] - ts[0],
        cyc.distance_m(),
        &names,
        veh.powertrain.n_gears(),
        density,
        lhv,
        veh.co2_per_kg_fuel,
        FULL,
    );
    result.soc_start = soc_start;
    result.soc_end = M::soc(&st);
    result.charge_depleting_at_end = M::depleting(&st);
    Ok((result, trace))
}

/// The step at standstill, remembered: a vehicle waiting at a stop with its engine idling is at a
/// fixed point of the step (the same state in, the same state and output out), and the step is a
/// pure function of state and inputs. When the state and the inputs equal, to the bit, those of a
/// step that left the state unchanged, that step's output is the answer; else the step runs. The
/// results are bitwise those of running every step.
struct Standstill<S> {
    /// The fixed point: state, acceleration asked (bits), grade and step (bits), output.
    fixed: Option<(S, u64, u64, u64, StepOut)>,
}

impl<S> Default for Standstill<S> {
    fn default() -> Self {
        Self { fixed: None }
    }
}

impl<S: Copy> Standstill<S> {
    #[inline(always)]
    fn step<const FULL: bool, M: StepModel<State = S>>(
        &mut self,
        pt: &M,
        st: &mut S,
        a: f64,
        env: &StepEnv,
    ) -> StepOut {
        let key = (a.to_bits(), env.grade.to_bits(), env.dt.to_bits());
        if let Some((s, ka, kg, kd, out)) = &self.fixed {
            if env.v.to_bits() == 0 && (*ka, *kg, *kd) == key && M::same_bits(s, st) {
                return *out;
            }
        }
        let before = *st;
        let out = pt.step_model::<FULL>(st, Demand::Acceleration(a), env);
        self.fixed = (env.v.to_bits() == 0 && M::same_bits(st, &before))
            .then_some((before, key.0, key.1, key.2, out));
        out
    }
}

/// The error of a step that ended in a non-finite state (speed, engine speed, fuel); kept out of
/// the loop so that the step's output stays in registers.
#[cold]
#[inline(never)]
fn non_finite(cyc: &SampledCycle, k: usize, [v, w, fuel]: [f64; 3]) -> Error {
    Error::Simulation {
        cycle: cyc.name.clone(),
        step: k,
        time_s: cyc.time_s[k],
        reason: format!("non-finite state (speed {v}, engine speed {w}, fuel {fuel})"),
    }
}
