//! Stop-start, shared by the micro and mild hybrids (report "Micro- and Mild HEV": the engine is
//! turned off as soon as the vehicle is fully stopped and restarted as soon as the brake pedal is
//! released): the decision of each step, one restart's cost ([`CrankEnergy`]), and what stopping and
//! restarting book in the energy ledger.
//!
//! **Fully stopped** is read as a stop after the vehicle has moved: the engine idles through a
//! cycle's initial idle (it has just started) and stops at every later stop as soon as the vehicle
//! is at rest with no demand to move. The brake released is the driver asking to move again (or a
//! full-pedal test): the engine is restarted in that step and drives it.

use crate::components::electric_machine::ElectricMachine;
use crate::num;
use crate::powertrain::conventional::{ConvState, Conventional};
use crate::powertrain::{Demand, EnergyLedger, StepEnv};

/// What the stop-start controller does in a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopStart {
    /// The vehicle has just come fully to rest: stop the engine.
    Stop,
    /// At rest with the engine stopped.
    Off,
    /// The driver asks to move with the engine stopped: restart it.
    Restart,
    /// The engine runs.
    Run,
}

impl StopStart {
    /// The decision for a step from rest speed `env.v` with the engine `engine_on`, the vehicle
    /// having `moved` since the engine was started.
    #[inline(always)]
    pub fn decide(engine_on: bool, moved: bool, demand: Demand, env: &StepEnv) -> Self {
        let wants_to_move = match demand {
            Demand::Acceleration(a) => a > 0.0,
            Demand::FullThrottle => true,
        };
        let at_rest = env.v == 0.0 && !wants_to_move;
        match (engine_on, at_rest) {
            (true, true) if moved => Self::Stop,
            (true, _) => Self::Run,
            (false, true) => Self::Off,
            (false, false) => Self::Restart,
        }
    }
}

/// Books, on top of the step's own flows, an engine stopping from speed `w_e` (rad/s) with the
/// rotating inertia `j_kgm2` that stops with it: its kinetic energy goes into its own friction.
#[inline(always)]
pub fn book_spin_down(e: &mut EnergyLedger, j_kgm2: f64, w_e: f64) {
    let ke = 0.5 * j_kgm2 * w_e * w_e;
    e.engine_work_j -= ke;
    e.engine_loss_j += ke;
    e.engine_inertia_j -= ke;
}

/// The driveline state of a restart: the engine at idle in first gear, the brake timer kept.
#[inline(always)]
pub fn restarted(conv: &Conventional, st: &ConvState) -> ConvState {
    let mut s = conv.initial_state();
    s.brake_time_s = st.brake_time_s;
    s
}

/// Books a crank: the starter's work from `terminal_j` of battery terminal energy (its loss the
/// difference), the engine's motoring work during the crank and the rotating parts' kinetic
/// energy at idle.
#[inline(always)]
pub fn book_crank(e: &mut EnergyLedger, c: &CrankEnergy, terminal_j: f64) {
    let friction = c.mechanical_j - c.kinetic_j;
    e.machine_work_j += c.mechanical_j;
    e.machine_loss_j += terminal_j - c.mechanical_j;
    e.engine_work_j -= friction;
    e.engine_loss_j += friction;
    e.engine_inertia_j += c.kinetic_j;
}

/// Time step of the crank integration (s).
const CRANK_STEP_S: f64 = 1e-4;

/// What one restart costs: the starter's work and its electrical energy, and how long the crank
/// takes, from rest to idle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrankEnergy {
    /// Mechanical work of the starter at the crank (J): the engine side's kinetic energy at idle
    /// plus the engine's motoring (friction and pumping) work during the crank.
    pub mechanical_j: f64,
    /// Electrical energy drawn from the battery (J).
    pub electrical_j: f64,
    /// Kinetic energy of the engine side at idle (J).
    pub kinetic_j: f64,
    /// Duration of the crank (s).
    pub duration_s: f64,
}

impl CrankEnergy {
    /// [`Self::integrate`] at the battery's power `max_electrical_w`, or the error naming the
    /// vehicle file's `powertrain.machine` when the machine (`what`: "belt machine", "machine")
    /// cannot crank the engine to idle on it.
    pub fn of_machine(
        conv: &Conventional,
        machine: &ElectricMachine,
        (ratio, j_kgm2): (f64, f64),
        max_electrical_w: f64,
        what: &str,
    ) -> crate::error::Result<Self> {
        Self::integrate(conv, machine, ratio, j_kgm2, max_electrical_w).ok_or_else(|| {
            crate::error::Error::param(
                "powertrain",
                "machine",
                format!(
                    "a {:.1} kW {what} on a {:.1} kW battery cannot crank this engine to idle",
                    machine.peak_power_w / 1000.0,
                    max_electrical_w / 1000.0
                ),
            )
        })
    }

    /// Integrates a crank: the starter at its peak torque (through `ratio`, machine speed per
    /// engine speed), or at the torque `max_electrical_w` of electrical power allows, against the
    /// engine's closed-throttle torque, inertia `j_kgm2`, from rest to idle. `None` when the
    /// starter cannot reach idle within 5 s.
    pub fn integrate(
        conv: &Conventional,
        starter: &ElectricMachine,
        ratio: f64,
        j_kgm2: f64,
        max_electrical_w: f64,
    ) -> Option<Self> {
        let idle = conv.engine.idle_speed_radps;
        let (mut w, mut t, mut mech, mut elec) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
        while w < idle {
            if t > 5.0 {
                return None;
            }
            let w_m = w * ratio;
            let t_m = if max_electrical_w.is_finite() && w_m > 0.0 {
                num::min(
                    starter.peak_motor_torque_nm(w_m),
                    starter.torque_for_electrical_power(w_m, max_electrical_w),
                )
            } else {
                starter.peak_motor_torque_nm(w_m)
            };
            let t_crank = t_m * ratio;
            // The motoring torque the map gives at idle holds below it (the map starts there).
            let t_fric = -conv.engine.ctt_torque(w.max(idle));
            let dw = (t_crank - t_fric) / j_kgm2 * CRANK_STEP_S;
            if dw <= 0.0 {
                return None;
            }
            let w_n = (w + dw).min(idle);
            let h = CRANK_STEP_S * (w_n - w) / dw;
            let w_mid = 0.5 * (w + w_n);
            mech += t_crank * w_mid * h;
            elec += starter.electrical_power_w(w_mid * ratio, t_m) * h;
            w = w_n;
            t += h;
        }
        Some(Self {
            mechanical_j: mech,
            electrical_j: elec,
            kinetic_j: 0.5 * j_kgm2 * idle * idle,
            duration_s: t,
        })
    }
}
