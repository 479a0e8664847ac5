//! Powertrains: one enum member per architecture, each with its own vehicle-level controller,
//! sharing the step interface below and reporting an [`EnergyLedger`]: the conventional powertrain,
//! the micro-HEV (its driveline with 12 V stop-start), the BISG mild hybrid and the parallel hybrid
//! and plug-in hybrid. The report's other electrified powertrains (split hybrids and plug-ins,
//! E-REV, fuel cell, BEV) come as members of their own.

pub mod bev;
pub mod conventional;
mod coupling;
pub mod electric_drive;
pub mod ledger;
pub mod micro;
pub mod mild;
pub mod parallel;
pub mod stop_start;

use crate::components::accessories::Accessories;
use crate::components::chassis::Chassis;
use crate::components::wheel::Wheel;

pub use conventional::{ConvState, Conventional};
pub use ledger::EnergyLedger;
pub use micro::{Micro, MicroState};
pub use mild::{MildBisg, MildState};
pub use parallel::{Parallel, ParallelState, Rating};

/// The powertrain of a vehicle.
#[derive(Debug, Clone)]
pub enum Powertrain {
    /// Engine, start-up device (torque converter or clutch), gearbox and final drive.
    Conventional(Box<Conventional>),
    /// A conventional driveline with 12 V stop-start.
    Micro(Box<Micro>),
    /// A conventional driveline with a 48 V belt starter generator.
    MildBisg(Box<MildBisg>),
    /// A pre-transmission parallel hybrid or plug-in hybrid.
    Parallel(Box<Parallel>),
    /// A battery-electric vehicle.
    Bev(Box<bev::Bev>),
}

/// Powertrain state carried between steps (one member per powertrain).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PowertrainState {
    /// State of a conventional powertrain.
    Conventional(ConvState),
    /// State of a micro-HEV.
    Micro(MicroState),
    /// State of a BISG mild hybrid.
    MildBisg(MildState),
    /// State of a parallel hybrid.
    Parallel(ParallelState),
    /// State of a BEV.
    Bev(bev::BevState),
}

impl PowertrainState {
    /// The traction battery's SOC, where there is one.
    pub fn soc(&self) -> Option<f64> {
        match self {
            PowertrainState::MildBisg(s) => Some(s.battery.soc),
            PowertrainState::Parallel(s) => Some(s.battery.soc),
            PowertrainState::Bev(s) => Some(s.battery.soc),
            _ => None,
        }
    }
}

/// What the vehicle-level controller is asked for in a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Demand {
    /// The driver's desired acceleration (m/s²) while following a trace.
    Acceleration(f64),
    /// Full accelerator pedal (performance tests); no shift-speed filter, performance shift speeds.
    FullThrottle,
}

/// The vehicle body the powertrain drives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Chassis (mass, road load).
    pub chassis: Chassis,
    /// Wheels.
    pub wheel: Wheel,
    /// Accessory load.
    pub accessories: Accessories,
}

/// Environment of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepEnv {
    /// Vehicle speed at the start of the step (m/s).
    pub v: f64,
    /// Road grade (fraction).
    pub grade: f64,
    /// Step (s).
    pub dt: f64,
    /// 1 / `dt` (1/s).
    pub inv_dt: f64,
    /// Load on the engine beyond the vehicle's accessories (W): a micro-HEV's alternator putting
    /// back what its 12 V battery gave while the engine was off; zero otherwise.
    pub engine_extra_load_w: f64,
    /// A machine on the engine's crankshaft (a BISG through its belt), with what it may give and
    /// take this step; `None` for a conventional driveline.
    pub crank_machine: Option<CrankMachine>,
}

/// What a machine on the crankshaft may do in a step, in crank torques (N·m, ≥ 0): the
/// conventional step adds them to the engine's torque bounds, serves the request with engine and
/// machine together, and gives the machine the rest of the request once the engine is at its
/// preferred torque ([`StepOut::machine_torque_nm`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CrankMachine {
    /// Largest motoring torque at the crank.
    pub assist_max_nm: f64,
    /// Largest generating torque at the crank.
    pub regen_max_nm: f64,
    /// The machine torque the controller prefers (positive assist, negative charge), within the
    /// limits; the engine takes the rest of the request within its own bounds.
    pub preferred_nm: f64,
    /// The least engine torque the controller asks for (load-point shifting: the machine
    /// generates the difference, within its limit); `f64::NEG_INFINITY` for none.
    pub engine_min_nm: f64,
    /// Inertia of the machine's rotor at crank speed (kg·m²), on the shaft when the engine is
    /// decoupled ([`conventional::Prepared::step_decoupled`]). The coupled step does not read it:
    /// a machine that turns with the engine is part of the powertrain's crank inertia
    /// ([`conventional::Conventional::with_crank_inertia`]).
    pub rotor_inertia_kgm2: f64,
}

impl StepEnv {
    /// The environment of a step of `dt` at speed `v` on `grade`.
    pub fn new(v: f64, grade: f64, dt: f64) -> Self {
        Self {
            v,
            grade,
            dt,
            inv_dt: 1.0 / dt,
            engine_extra_load_w: 0.0,
            crank_machine: None,
        }
    }
}

/// Everything a step produced.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepOut {
    /// Vehicle speed at the end of the step (m/s).
    pub v_next: f64,
    /// Fuel burned (kg).
    pub fuel_kg: f64,
    /// Net battery energy drawn, `∫ V_oc·I dt` (J, negative when charged; Eq 13): booked by every
    /// step, like the fuel.
    pub battery_j: f64,
    /// Engine brake work (J).
    pub engine_work_j: f64,
    /// Torque of a crank machine at the crank (N·m; positive motoring), and its work (J).
    pub machine_torque_nm: f64,
    /// Mechanical work of a crank machine at the crank (J).
    pub machine_work_j: f64,
    /// Engine speed at the end of the step (rad/s).
    pub engine_speed_radps: f64,
    /// Engine torque (N·m).
    pub engine_torque_nm: f64,
    /// Accelerator pedal (0-1).
    pub accel_pedal: f64,
    /// Brake pedal (0-1); like the energy flows, only from a `FULL` step.
    pub brake_pedal: f64,
    /// Gear engaged (1-based; 1 for a CVT).
    pub gear: usize,
    /// Gearbox ratio used.
    pub ratio: f64,
    /// True when a shift started in this step; `upshift` tells its direction.
    pub shift_started: bool,
    /// Direction of the shift that started.
    pub upshift: bool,
    /// Torque converter locked (or launch clutch engaged).
    pub locked: bool,
    /// Fuel cut off.
    pub fuel_cut: bool,
    /// Cylinders deactivated.
    pub deac: bool,
    /// Engine idling (vehicle stopped, idle governor).
    pub idling: bool,
    /// Engine stopped by a stop-start controller (micro and mild hybrids).
    pub engine_off: bool,
    /// Energy ledger of the step (`FULL` steps only).
    pub energy: EnergyLedger,
}

/// A powertrain with the per-vehicle quantities of its step worked out for one body, for a
/// time-step loop (built once per run; holds references only).
#[derive(Debug, Clone, Copy)]
pub enum Prepared<'a> {
    /// A conventional powertrain.
    Conventional(conventional::Prepared<'a>),
    /// A micro-HEV.
    Micro(micro::Prepared<'a>),
    /// A BISG mild hybrid.
    MildBisg(mild::Prepared<'a>),
    /// A parallel hybrid.
    Parallel(parallel::Prepared<'a>),
    /// A BEV.
    Bev(bev::Prepared<'a>),
}

impl Prepared<'_> {
    /// Advances one step. With `FULL` the step also books its energy flows and the brake pedal
    /// (what the energy balance and the trace need); without, only what the cycle summary reads.
    /// The physics is the same either way.
    #[inline(always)]
    pub fn step<const FULL: bool>(
        &self,
        st: &mut PowertrainState,
        demand: Demand,
        env: &StepEnv,
    ) -> StepOut {
        match (self, st) {
            (Prepared::Conventional(p), PowertrainState::Conventional(s)) => {
                p.step::<FULL>(s, demand, env)
            }
            (Prepared::Micro(p), PowertrainState::Micro(s)) => p.step::<FULL>(s, demand, env),
            (Prepared::MildBisg(p), PowertrainState::MildBisg(s)) => p.step::<FULL>(s, demand, env),
            (Prepared::Parallel(p), PowertrainState::Parallel(s)) => p.step::<FULL>(s, demand, env),
            (Prepared::Bev(p), PowertrainState::Bev(s)) => p.step::<FULL>(s, demand, env),
            _ => mismatched_state(),
        }
    }
}

impl Powertrain {
    /// Initial state at standstill (engine idling, first gear).
    pub fn initial_state(&self) -> PowertrainState {
        match self {
            Powertrain::Conventional(c) => PowertrainState::Conventional(c.initial_state()),
            Powertrain::Micro(m) => PowertrainState::Micro(m.initial_state()),
            Powertrain::MildBisg(m) => PowertrainState::MildBisg(m.initial_state(None)),
            Powertrain::Parallel(p) => PowertrainState::Parallel(p.initial_state(None)),
            Powertrain::Bev(b) => PowertrainState::Bev(b.initial_state(None)),
        }
    }

    /// State for a start at speed `v` (m/s) in the gear the maps select (passing tests).
    pub fn state_at_speed(&self, body: &Body, v: f64) -> PowertrainState {
        match self {
            Powertrain::Conventional(c) => PowertrainState::Conventional(c.state_at_speed(body, v)),
            Powertrain::Micro(m) => PowertrainState::Micro(m.state_at_speed(body, v)),
            Powertrain::MildBisg(m) => PowertrainState::MildBisg(m.state_at_speed(body, v)),
            Powertrain::Parallel(p) => PowertrainState::Parallel(p.state_at_speed(body, v)),
            // A BEV's state does not depend on its speed: one body, no gear.
            Powertrain::Bev(b) => {
                let _ = (body, v);
                PowertrainState::Bev(b.initial_state(None))
            }
        }
    }

    /// The powertrain prepared for stepping with `body` (see [`Prepared`]).
    pub fn prepare<'a>(&'a self, body: &'a Body) -> Prepared<'a> {
        match self {
            Powertrain::Conventional(c) => Prepared::Conventional(c.prepare(body)),
            Powertrain::Micro(m) => Prepared::Micro(m.prepare(body)),
            Powertrain::MildBisg(m) => Prepared::MildBisg(m.prepare(body)),
            Powertrain::Parallel(p) => Prepared::Parallel(p.prepare(body)),
            Powertrain::Bev(b) => Prepared::Bev(b.prepare(body)),
        }
    }

    /// The conventional driveline (engine, start-up device, gearbox, final drive) of a powertrain
    /// built on one.
    pub fn driveline(&self) -> Option<&Conventional> {
        match self {
            Powertrain::Conventional(c) => Some(c),
            Powertrain::Micro(m) => Some(&m.conv),
            Powertrain::MildBisg(m) => Some(&m.conv),
            Powertrain::Parallel(p) => Some(&p.conv),
            Powertrain::Bev(_) => None,
        }
    }

    /// The kind, as a vehicle file names it.
    pub fn kind(&self) -> &'static str {
        match self {
            Powertrain::Conventional(_) => "conventional",
            Powertrain::Micro(_) => "micro",
            Powertrain::MildBisg(_) => "bisg",
            Powertrain::Parallel(p) if p.plug_in => "parallel_phev",
            Powertrain::Parallel(_) => "parallel_hev",
            Powertrain::Bev(_) => "bev",
        }
    }

    /// Initial state at standstill with the traction battery at `soc` (a hybrid's charge-sustaining
    /// runs start where the previous one ended), a plug-in charge-depleting when `depleting` and
    /// the SOC is above its charge-sustaining level; a powertrain without a battery ignores both.
    pub fn initial_state_at_soc(&self, soc: f64, depleting: bool) -> PowertrainState {
        match self {
            Powertrain::MildBisg(m) => PowertrainState::MildBisg(m.initial_state(Some(soc))),
            Powertrain::Parallel(p) => {
                let mut st = p.initial_state(Some(soc));
                st.depleting &= depleting;
                PowertrainState::Parallel(st)
            }
            Powertrain::Bev(b) => PowertrainState::Bev(b.initial_state(Some(soc))),
            _ => self.initial_state(),
        }
    }

    /// The traction battery's SOC window and the SOC its controller holds, where it has one.
    pub fn soc_window_and_target(&self) -> Option<((f64, f64), f64)> {
        match self {
            Powertrain::MildBisg(m) => Some((m.battery.soc_window(), m.soc_target())),
            Powertrain::Parallel(p) => Some((p.battery.soc_window(), p.soc_target())),
            Powertrain::Bev(b) => Some((b.battery.soc_window(), b.battery.soc_window().1)),
            _ => None,
        }
    }

    /// Whether the powertrain is a plug-in hybrid (charged from the wall; the PHEV test).
    pub fn is_plug_in(&self) -> bool {
        matches!(self, Powertrain::Parallel(p) if p.plug_in)
    }

    /// Fuel lower heating value (J/kg) and density (kg/m³).
    pub fn fuel_properties(&self) -> (f64, f64) {
        match self.driveline() {
            Some(c) => (c.engine.lhv_j_per_kg, c.engine.density_kg_per_m3),
            None => (f64::NAN, f64::NAN),
        }
    }

    /// Number of gears.
    pub fn n_gears(&self) -> usize {
        self.driveline().map_or(1, |c| c.gearbox.n_gears())
    }
}

/// One powertrain's prepared step and its state, so that a time-step loop is compiled for each
/// powertrain (dispatched once per cycle, not in every step).
pub trait StepModel: Copy {
    /// The state carried between steps.
    type State: Copy;
    /// Advances one step (see [`Prepared::step`]).
    fn step_model<const FULL: bool>(
        &self,
        st: &mut Self::State,
        demand: Demand,
        env: &StepEnv,
    ) -> StepOut;
    /// Equal to the bit.
    fn same_bits(a: &Self::State, b: &Self::State) -> bool;
    /// The traction battery's SOC, where there is one.
    fn soc(st: &Self::State) -> Option<f64>;
    /// A plug-in hybrid still charge-depleting.
    fn depleting(_st: &Self::State) -> bool {
        false
    }
}

impl StepModel for conventional::Prepared<'_> {
    type State = ConvState;
    #[inline(always)]
    fn step_model<const FULL: bool>(
        &self,
        st: &mut ConvState,
        demand: Demand,
        env: &StepEnv,
    ) -> StepOut {
        self.step::<FULL>(st, demand, env)
    }
    fn same_bits(a: &ConvState, b: &ConvState) -> bool {
        a.same_bits(b)
    }
    fn soc(_: &ConvState) -> Option<f64> {
        None
    }
}

impl StepModel for micro::Prepared<'_> {
    type State = MicroState;
    #[inline(always)]
    fn step_model<const FULL: bool>(
        &self,
        st: &mut MicroState,
        demand: Demand,
        env: &StepEnv,
    ) -> StepOut {
        self.step::<FULL>(st, demand, env)
    }
    fn same_bits(a: &MicroState, b: &MicroState) -> bool {
        a.same_bits(b)
    }
    fn soc(_: &MicroState) -> Option<f64> {
        None
    }
}

impl StepModel for mild::Prepared<'_> {
    type State = MildState;
    #[inline(always)]
    fn step_model<const FULL: bool>(
        &self,
        st: &mut MildState,
        demand: Demand,
        env: &StepEnv,
    ) -> StepOut {
        self.step::<FULL>(st, demand, env)
    }
    fn same_bits(a: &MildState, b: &MildState) -> bool {
        a.same_bits(b)
    }
    fn soc(st: &MildState) -> Option<f64> {
        Some(st.battery.soc)
    }
}

impl StepModel for parallel::Prepared<'_> {
    type State = ParallelState;
    #[inline(always)]
    fn step_model<const FULL: bool>(
        &self,
        st: &mut ParallelState,
        demand: Demand,
        env: &StepEnv,
    ) -> StepOut {
        self.step::<FULL>(st, demand, env)
    }
    fn same_bits(a: &ParallelState, b: &ParallelState) -> bool {
        a.same_bits(b)
    }
    fn soc(st: &ParallelState) -> Option<f64> {
        Some(st.battery.soc)
    }
    fn depleting(st: &ParallelState) -> bool {
        st.depleting
    }
}

impl StepModel for bev::Prepared<'_> {
    type State = bev::BevState;
    #[inline(always)]
    fn step_model<const FULL: bool>(
        &self,
        st: &mut bev::BevState,
        demand: Demand,
        env: &StepEnv,
    ) -> StepOut {
        self.step::<FULL>(st, demand, env)
    }
    fn same_bits(a: &bev::BevState, b: &bev::BevState) -> bool {
        a.same_bits(b)
    }
    fn soc(st: &bev::BevState) -> Option<f64> {
        Some(st.battery.soc)
    }
}

/// A prepared powertrain stepped with another powertrain's state: a caller's error, never a user's
/// (states come from [`Powertrain::initial_state`] of the same powertrain).
#[cold]
#[inline(never)]
fn mismatched_state() -> ! {
    panic!("a powertrain was stepped with the state of another kind of powertrain")
}
