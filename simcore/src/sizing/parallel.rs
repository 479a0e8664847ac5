//! Sizing of the parallel hybrid and plug-in hybrid (report "Parallel HEV (Par HEV) Sizing
//! Algorithm", Figure 231, and "Parallel PHEV Sizing Algorithm", Figures 232-233), on the named
//! knobs of the vehicle file (`motor_power_kw`, `battery_energy_kwh`, `battery_power_kw`, the
//! engine's `power_kw`), each pass rebuilding the vehicle so that every mass follows (engine,
//! machine and battery):
//!
//! 1. **Machine and battery power**.
//!    - Hybrid: "sized for maximum regenerative braking": the largest braking power at the wheels
//!      the UDDS and the HWFET ask of the vehicle at its test mass,
//!      `max −(m_eq·a + F_road(v))·v` (the wheels' inertia in `m_eq`); the battery's rated power
//!      is the machine's.
//!    - Plug-in: "sized to follow the US06 cycle in EV mode ... at low SOC (beginning of CS mode)
//!      or to meet the acceleration performance requirement": the largest traction power of the
//!      US06 at the wheels, `max (m_eq·a + F_road(v))·v`, over the driveline's efficiency
//!      [`DRIVELINE_EFFICIENCY`]; the battery's power covers the machine at that power (its
//!      efficiency there) and the accessories.
//! 2. **Battery energy** (plug-in): "the specified AER on the combined cycle (UDDS + HWFET), based
//!    on the adjusted energy values": the electricity the vehicle draws per distance driving the
//!    UDDS and the HWFET from a full charge, combined 55/45 and divided by EPA's 0.7 on-road
//!    adjustment, times the AER (20 or 50 mi), over the share of the pack the charge-depleting test
//!    uses (from the top of the window to the charge-sustaining target). The hybrid's pack energy
//!    is not sized by the report: the file's or the default.
//! 3. **Engine**: the smallest engine with which the vehicle, machine assisting, meets the
//!    technical specifications ([`super::size_engine`]: acceleration with the machine; gradeability
//!    and top speed on the engine alone), and "at least 70 percent of the peak power required to
//!    meet VTS": read as 70 % of the engine the conventional twin (the same engine technology and
//!    transmission, with the hybrid's mass) needs to meet them; when that floor governs, the binding
//!    constraint is [`Constraint::EngineShare`]. Where the search with the machine does not
//!    converge, or ends above the twin's engine (the tyres' grip bounds the times, which no longer
//!    fall with the engine's power), the engine is the twin's, with the twin's binding constraint.
//!
//! The passes repeat until machine and battery power move less than 0.5 kW, the engine's less than
//! [`ENGINE_TOLERANCE`] and the battery energy less than 1 %, or come back to where an earlier
//! pass was (a cycle: then the largest engine of the passes in it is taken); a sizing that has
//! not converged in [`MAX_PASSES`] is an error. A pack given in full (`[powertrain.battery]`) keeps its power and energy; a machine given in full is
//! sized through its `power_kw`.

use std::path::Path;

use serde::Serialize;

use super::{size_engine, Constraint, SizingResult};
use crate::catalog::levels::{Fleet, LevelEffect};
use crate::cycle::BuiltinCycle;
use crate::error::{Error, Result};
use crate::powertrain::Powertrain;
use crate::procedures::run_builtin_cycle_with;
use crate::record::Knob;
use crate::sim::SimOptions;
use crate::vehicle::spec::PowertrainSpec;
use crate::vehicle::{build, Vehicle, VehicleSpec};

/// Engine power change (share of the power) within which the passes have converged: the engine
/// search ends anywhere within its 0.1 s time tolerance, a band of about 1 % of the power, so a
/// tenth of a kilowatt more machine can move the engine it finds by that much.
pub const ENGINE_TOLERANCE: f64 = 0.01;

/// Most passes of the machine, battery and engine sizing (the report: 5 to 10 iterations).
pub const MAX_PASSES: usize = 10;
/// Share of the engine power the conventional twin needs that a parallel hybrid's engine keeps
/// (report: "at least 70 percent").
pub const ENGINE_SHARE: f64 = 0.70;
/// Efficiency from the machine to the wheels assumed for the US06 power (gearbox and final drive).
pub const DRIVELINE_EFFICIENCY: f64 = 0.90;
/// EPA's adjustment of electric consumption from the test cycles to the road (the 0.7 of the
/// derived five-cycle label): the adjusted energy per distance is the test's divided by it.
pub const ADJUSTMENT: f64 = 0.7;

/// What the electric sizing found, beside the engine's [`SizingResult`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ElectricSizing {
    /// Machine peak power (kW).
    pub motor_power_kw: f64,
    /// Battery rated power (kW).
    pub battery_power_kw: f64,
    /// Battery total energy (kWh).
    pub battery_energy_kwh: f64,
    /// The power the machine was sized to (kW): the largest regenerative braking power
    /// (hybrid) or the US06's traction power at the wheels (plug-in).
    pub sizing_power_kw: f64,
    /// Adjusted combined electricity per distance the pack was sized with (Wh/mi; plug-in).
    pub adjusted_wh_per_mi: Option<f64>,
    /// Engine power the conventional twin needs (kW).
    pub conventional_engine_kw: f64,
    /// Passes run.
    pub passes: usize,
}

/// Sizes a parallel hybrid or plug-in (see the module documentation).
pub fn size_parallel(spec: &VehicleSpec, base: &Path) -> Result<(SizingResult, ElectricSizing)> {
    let (plug_in, aer_mi) = match &spec.powertrain {
        PowertrainSpec::ParallelHev(_) => (false, None),
        PowertrainSpec::ParallelPhev(p) => (true, p.aer_mi),
        _ => {
            return Err(Error::Sizing {
                reason: format!(
                    "the parallel sizing takes a parallel hybrid, not `{}`",
                    spec.powertrain.kind()
                ),
            })
        }
    };
    let mut s = spec.clone();
    let start_kw = spec.engine().and_then(|e| e.power_kw);
    let mut history: Vec<(Sizes, SizingResult, ElectricSizing)> = Vec::new();
    for pass in 1..=MAX_PASSES {
        let veh = build(&s, base)?;
        // The machine's and the battery's power (W), and the wheel power they were sized to.
        let (p_m, p_b, sizing_power) = if plug_in {
            let wheel = peak_wheel_power_w(&veh, BuiltinCycle::Us06, 1.0)?;
            let p_m = wheel / DRIVELINE_EFFICIENCY;
            let p_b = machine_electrical_w(&veh, p_m) + veh.body.accessories.power_w;
            (p_m, p_b, wheel)
        } else {
            let brake = peak_wheel_power_w(&veh, BuiltinCycle::Udds, -1.0)?
                .max(peak_wheel_power_w(&veh, BuiltinCycle::Hwfet, -1.0)?);
            (brake, brake, brake)
        };
        s.set_knob(Knob::MotorPowerKw, round_kw(p_m))?;
        // A pack given in full keeps its own power and energy.
        let sized_pack = s.parallel().is_some_and(|p| p.battery.is_none());
        if sized_pack {
            s.set_knob(Knob::BatteryPowerKw, round_kw(p_b))?;
        }
        let mut adjusted = None;
        if let Some(aer) = aer_mi.filter(|_| sized_pack) {
            let veh = build(&s, base)?;
            let wh_mi = adjusted_wh_per_mi(&veh)?;
            let share = cd_share(&veh)?;
            let kwh = f64::from(aer) * wh_mi / 1000.0 / share;
            s.set_knob(Knob::BatteryEnergyKwh, (kwh * 100.0).round() / 100.0)?;
            adjusted = Some(wh_mi);
        }
        // The engine, with the machine and battery as sized in this pass.
        // Both engine searches start from the file's engine, not the last pass's: a search ends
        // anywhere within its time tolerance, and started from its own last answer it could
        // alternate between two of them.
        let mut search = s.clone();
        let e = search.engine_mut()?;
        e.power_kw = start_kw;
        e.mass_kg = None;
        let twin = conventional_twin(&search, base)?;
        let conv = size_engine(&twin, base)?;
        let floor = ENGINE_SHARE * conv.engine_power_kw;
        // A search with the machine whose times no longer fall with the engine's power (the
        // tyres' grip) may not converge, or end on the plateau at a larger engine than the twin
        // needs: then the engine is the twin's (with the machine's help the hybrid is at least as
        // quick).
        let hybrid = match size_engine(&search, base) {
            Ok(r) if r.engine_power_kw <= conv.engine_power_kw => r,
            _ => super::result_at(
                &search,
                base,
                &conv.targets,
                conv.engine_power_kw,
                conv.binding,
            )?,
        };
        let mut result = hybrid;
        if result.engine_power_kw < floor {
            s.set_knob(Knob::EnginePowerKw, floor)?;
            result = super::result_at(&s, base, &result.targets, floor, Constraint::EngineShare)?;
        } else {
            s.set_knob(Knob::EnginePowerKw, result.engine_power_kw)?;
        }
        // What the vehicle is built with now: the knobs as its powertrain reads them.
        let rating = match &build(&s, base)?.powertrain {
            Powertrain::Parallel(p) => p.rating,
            _ => unreachable!("a parallel spec builds a parallel powertrain"),
        };
        let now = (
            rating.motor_power_kw,
            result.engine_power_kw,
            rating.battery_energy_kwh,
            rating.battery_power_kw,
        );
        let electric = ElectricSizing {
            motor_power_kw: rating.motor_power_kw,
            battery_power_kw: rating.battery_power_kw,
            battery_energy_kwh: rating.battery_energy_kwh,
            sizing_power_kw: sizing_power / 1000.0,
            adjusted_wh_per_mi: adjusted,
            conventional_engine_kw: conv.engine_power_kw,
            passes: pass,
        };
        // Converged: the same as the last pass. A search that ends within its tolerance can
        // also cycle between answers, each pass the masses of another: the same as any earlier
        // pass ends the passes too, with the largest engine of the cycle (each meets the
        // specifications).
        let n = history.len();
        if let Some(j) = (0..n).rev().find(|&j| same(&history[j].0, &now)) {
            if j == n - 1 {
                return Ok((result, electric));
            }
            let mut best = (now.1, result, electric);
            for (sizes, r, e) in history.drain(j + 1..) {
                if sizes.1 > best.0 {
                    best = (sizes.1, r, e);
                }
            }
            return Ok((
                best.1,
                ElectricSizing {
                    passes: pass,
                    ..best.2
                },
            ));
        }
        history.push((now, result, electric));
    }
    let (m, e, b, q) = history.last().expect("at least one pass").0;
    Err(Error::Sizing {
        reason: format!(
            "the parallel sizing did not converge in {MAX_PASSES} passes (last: machine {m:.1} kW, \
             engine {e:.1} kW, battery {b:.2} kWh, {q:.1} kW)"
        ),
    })
}

/// A pass's machine power, engine power, battery energy and battery power (kW, kW, kWh, kW).
type Sizes = (f64, f64, f64, f64);

/// Two passes' sizes the same within the tolerances: 0.5 kW, [`ENGINE_TOLERANCE`], 1 %, 0.5 kW.
fn same(a: &Sizes, b: &Sizes) -> bool {
    (a.0 - b.0).abs() < 0.5
        && (a.1 - b.1).abs() < ENGINE_TOLERANCE * a.1.max(1.0)
        && (a.2 / b.2 - 1.0).abs() < 0.01
        && (a.3 - b.3).abs() < 0.5
}

/// A power (W) as the knob holds it: kW to 0.1 kW.
fn round_kw(p_w: f64) -> f64 {
    (p_w / 100.0).round() / 10.0
}

/// The largest wheel power (W) of `sign` (1 traction, −1 braking) the cycle's trace asks of the
/// vehicle on the level, `±(m_eq·a + F_road(v))·v` at each step's mean speed and acceleration.
pub(super) fn peak_wheel_power_w(veh: &Vehicle, cycle: BuiltinCycle, sign: f64) -> Result<f64> {
    let c = cycle.sampled(0.1)?;
    let ch = &veh.body.chassis;
    let w = &veh.body.wheel;
    let m_eq = ch.mass_kg + w.inertia_kgm2 / (w.radius_m * w.radius_m);
    let (_, cos_g) = ch.grade_force(0.0);
    let mut best: f64 = 0.0;
    for i in 1..c.speed_mps.len() {
        let (v0, v1) = (c.speed_mps[i - 1], c.speed_mps[i]);
        let dt = c.time_s[i] - c.time_s[i - 1];
        let v = 0.5 * (v0 + v1);
        let a = (v1 - v0) / dt;
        let f = m_eq * a + ch.drag_force(v) + w.rolling_force(v, ch.mass_kg, cos_g);
        best = best.max(sign * f * v);
    }
    Ok(best)
}

/// The machine's electrical power (W) at mechanical power `p_w`: at the speed of its base, where
/// its peak power starts.
pub(super) fn machine_electrical_w(veh: &Vehicle, p_w: f64) -> f64 {
    match &veh.powertrain {
        Powertrain::Parallel(p) => at_base(&p.machine, p_w),
        Powertrain::Bev(b) => at_base(&b.machine, p_w),
        _ => p_w,
    }
}

/// A machine's electrical power (W) at mechanical power `p_w` at its base speed.
fn at_base(m: &crate::components::electric_machine::ElectricMachine, p_w: f64) -> f64 {
    let w = m.base_speed_radps;
    m.electrical_power_w(w, (p_w / w).min(m.peak_torque_nm * p_w / m.peak_power_w))
}

/// The adjusted combined electricity (Wh/mi) of a plug-in or a BEV driving the UDDS and the HWFET
/// from a full charge: the net battery energy per distance, 55/45, over [`ADJUSTMENT`].
pub(super) fn adjusted_wh_per_mi(veh: &Vehicle) -> Result<f64> {
    let full = match &veh.powertrain {
        Powertrain::Parallel(p) => p.battery.soc_window().1,
        Powertrain::Bev(b) => b.battery.soc_window().1,
        _ => {
            return Err(Error::Sizing {
                reason: "a battery's energy for a range is sized on a plug-in or a BEV".into(),
            })
        }
    };
    let o = SimOptions {
        initial_soc: Some(full),
        charge_depleting: true,
        ..SimOptions::default()
    };
    let wh_mi = |c: BuiltinCycle| -> Result<f64> {
        let r = run_builtin_cycle_with(veh, c, 0.1, &o)?.0;
        Ok(r.battery_j / 3600.0 / (r.distance_m / crate::units::M_PER_MILE))
    };
    let combined = 0.55 * wh_mi(BuiltinCycle::Udds)? + 0.45 * wh_mi(BuiltinCycle::Hwfet)?;
    Ok(combined / ADJUSTMENT)
}

/// The share of a plug-in's pack the charge-depleting test uses: from the top of the window to the
/// charge-sustaining target.
fn cd_share(veh: &Vehicle) -> Result<f64> {
    match &veh.powertrain {
        Powertrain::Parallel(p) => Ok(p.battery.soc_window().1 - p.soc_target()),
        _ => Err(Error::Sizing {
            reason: "a plug-in's battery energy is sized on a plug-in".into(),
        }),
    }
}

/// The conventional twin of a parallel hybrid: its engine and transmission without machine and
/// battery, carrying their mass in the body (divided by the mass-reduction level's factor, which
/// the glider's other mass takes).
fn conventional_twin(s: &VehicleSpec, base: &Path) -> Result<VehicleSpec> {
    let hybrid = build(s, base)?;
    let (engine, transmission) = s
        .powertrain
        .driveline()
        .map(|(e, t)| (e.clone(), t.clone()))
        .ok_or_else(|| Error::Sizing {
            reason: "a parallel hybrid has an engine and a transmission".into(),
        })?;
    let mut twin = s.clone();
    twin.powertrain = PowertrainSpec::conventional(engine, transmission);
    let plain = build(&twin, base)?;
    let extra = hybrid.masses.curb_kg - plain.masses.curb_kg;
    let mr = match &s.levels.mass_reduction {
        Some(n) => LevelEffect::get(n.parse()?, Fleet::LightDuty)?.reduction,
        None => 0.0,
    };
    twin.body.other_kg = Some(twin.body.other_kg.unwrap_or(0.0) + extra / (1.0 - mr));
    Ok(twin)
}
