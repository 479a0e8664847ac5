//! Sizing of the battery-electric vehicle (report "BEV Sizing Algorithm", Figure 236), on the
//! named knobs of the vehicle file (`motor_power_kw`, `battery_energy_kwh`, `battery_power_kw`),
//! each pass rebuilding the vehicle so that the machine's and the pack's masses follow ("the
//! vehicle weight is a function of the electric machine (EM) peak power and battery energy"):
//!
//! 1. **Machine power**: "sized to follow the US06 cycle ... or to meet the acceleration
//!    performance requirement": the larger of the US06's largest traction power at the wheels
//!    over the reduction's efficiency ([`super::parallel::DRIVELINE_EFFICIENCY`]) and the
//!    smallest power with which the full-pedal run meets the 0-60 and 50-80 mph targets (Table
//!    73), searched to 0.5 kW; the 6 % grade at 65 mph at GVWR and the top speed (the class's
//!    minimum) must hold too, and a power that meets the times but not these is raised until it
//!    does. The binding constraint is the one that set the power.
//! 2. **Battery power**: the machine's electrical power at its peak (its efficiency there) and
//!    the accessories.
//! 3. **Battery energy**: "the specified AER on the combined cycle (UDDS + HWFET), based on the
//!    adjusted energy values": the net battery energy per distance of the UDDS and the HWFET from
//!    a full charge, combined 55/45 and divided by EPA's 0.7 adjustment
//!    ([`super::parallel::ADJUSTMENT`], as the plug-in's sizing reads the same words), times the
//!    range, over the pack's usable window (90 %).
//!
//! The passes repeat until the machine and battery power move less than 0.5 kW and the energy
//! less than 1 %; a sizing that has not converged in [`MAX_PASSES`] (the report: "between five
//! and 10 iterations") is an error naming the last sizes. A pack given in full keeps its power
//! and energy.

use std::path::Path;

use serde::Serialize;

use super::parallel::{
    adjusted_wh_per_mi, machine_electrical_w, peak_wheel_power_w, DRIVELINE_EFFICIENCY,
};
use super::{grade_mass_kg, targets_of, Constraint};
use crate::cycle::BuiltinCycle;
use crate::error::{Error, Result};
use crate::powertrain::Powertrain;
use crate::procedures::performance::{acceleration_times, max_steady_speed};
use crate::record::Knob;
use crate::units::{mph_to_mps, mps_to_mph, M_PER_MILE};
use crate::vehicle::spec::PowertrainSpec;
use crate::vehicle::{build, Targets, Vehicle, VehicleSpec};

/// Most passes (the report: 5 to 10 iterations).
pub const MAX_PASSES: usize = 10;
/// The machine power search's resolution (kW).
const POWER_TOLERANCE_KW: f64 = 0.5;
/// The machine powers the search stays within (kW).
const POWER_RANGE_KW: (f64, f64) = (20.0, 800.0);

/// One pass of the sizing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BevPass {
    /// Machine peak power (kW).
    pub motor_power_kw: f64,
    /// Battery total energy (kWh).
    pub battery_energy_kwh: f64,
    /// Battery rated power (kW).
    pub battery_power_kw: f64,
    /// Test mass (kg).
    pub test_mass_kg: f64,
}

/// What the BEV sizing found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BevSizing {
    /// Machine peak power (kW).
    pub motor_power_kw: f64,
    /// Battery total energy (kWh).
    pub battery_energy_kwh: f64,
    /// Battery rated power (kW).
    pub battery_power_kw: f64,
    /// Battery pack mass (kg) and cost (USD).
    pub battery_mass_kg: f64,
    /// Battery pack cost (USD).
    pub battery_cost_usd: f64,
    /// Curb and test mass, GVWR (kg).
    pub curb_mass_kg: f64,
    /// Test mass (kg).
    pub test_mass_kg: f64,
    /// GVWR (kg).
    pub gvwr_kg: f64,
    /// The US06's traction power at the wheels (kW).
    pub us06_power_kw: f64,
    /// The smallest power meeting the acceleration targets (kW).
    pub acceleration_power_kw: f64,
    /// The adjusted combined consumption the pack was sized on (Wh/mi, DC).
    pub adjusted_wh_per_mi: f64,
    /// Achieved 0-30 mph (s).
    pub zero_to_thirty_s: f64,
    /// Achieved 0-60 mph (s).
    pub zero_to_sixty_s: f64,
    /// Achieved 50-80 mph (s).
    pub fifty_to_eighty_s: f64,
    /// Sustained speed on 6 % at the grade mass (mph).
    pub grade_speed_mph: f64,
    /// Top speed on the level (mph).
    pub top_speed_mph: f64,
    /// Targets used.
    pub targets: Targets,
    /// The constraint that set the machine's power.
    pub binding: Constraint,
    /// The passes.
    pub passes: Vec<BevPass>,
}

/// Sizes a BEV file.
pub fn size_bev(spec: &VehicleSpec, base: &Path) -> Result<BevSizing> {
    let PowertrainSpec::Bev(b) = &spec.powertrain else {
        return Err(Error::Sizing {
            reason: format!(
                "the BEV sizing is for a BEV, not a `{}` vehicle",
                spec.powertrain.kind()
            ),
        });
    };
    let fixed_pack = b.battery.is_some();
    let d = b.defaults();
    let (mut motor, mut energy, mut bpower) =
        (d.motor_power_kw, d.battery_energy_kwh, d.battery_power_kw);
    let range_m = f64::from(b.range_mi) * M_PER_MILE;
    let mut passes: Vec<BevPass> = Vec::new();
    for _ in 0..MAX_PASSES {
        let veh = at(spec, base, motor, energy, bpower, fixed_pack)?;
        let targets = targets_of(&veh)?;
        let us06 = peak_wheel_power_w(&veh, BuiltinCycle::Us06, 1.0)? / DRIVELINE_EFFICIENCY;
        let meets = |p_kw: f64| -> Result<bool> {
            let v = at(spec, base, p_kw, energy, bpower, fixed_pack)?;
            Ok(match acceleration_times(&v) {
                Ok(t) => {
                    t.zero_to_sixty_s <= targets.zero_to_sixty_s
                        && t.fifty_to_eighty_s <= targets.fifty_to_eighty_s
                }
                Err(Error::Performance { .. }) => false,
                Err(e) => return Err(e),
            })
        };
        let accel = search(&meets)?;
        let specs = |p_kw: f64| -> Result<bool> {
            let v = at(spec, base, p_kw, energy, bpower, fixed_pack)?;
            Ok(holds_specs(&v, &targets))
        };
        let (mut new_motor, mut binding) = if us06 / 1000.0 > accel {
            ((us06 / 100.0).round() / 10.0, Constraint::Us06)
        } else {
            (accel, Constraint::ZeroToSixty)
        };
        if !specs(new_motor)? {
            new_motor = search(&|p| Ok(p >= new_motor && specs(p)?))?;
            binding = Constraint::Gradeability;
        }
        let veh = at(spec, base, new_motor, energy, bpower, fixed_pack)?;
        let adjusted = adjusted_wh_per_mi(&veh)?;
        let (new_energy, new_bpower) = if fixed_pack {
            (energy, bpower)
        } else {
            let Powertrain::Bev(pt) = &veh.powertrain else {
                unreachable!("built from a BEV file")
            };
            let (lo, hi) = pt.battery.soc_window();
            let e = adjusted * (range_m / M_PER_MILE) / (hi - lo) / 1000.0;
            let p = (machine_electrical_w(&veh, new_motor * 1000.0) + veh.body.accessories.power_w)
                / 1000.0;
            (round_to(e, 0.01), round_to(p, 0.1))
        };
        passes.push(BevPass {
            motor_power_kw: new_motor,
            battery_energy_kwh: new_energy,
            battery_power_kw: new_bpower,
            test_mass_kg: veh.masses.test_kg,
        });
        let converged = (new_motor - motor).abs() < POWER_TOLERANCE_KW
            && (new_bpower - bpower).abs() < POWER_TOLERANCE_KW
            && (new_energy / energy - 1.0).abs() < 0.01;
        (motor, energy, bpower) = (new_motor, new_energy, new_bpower);
        if converged {
            // The search ran at the previous pass's pack; at this one's, a machine a tenth of a
            // kilowatt larger may be what meets the times.
            let mut veh = at(spec, base, motor, energy, bpower, fixed_pack)?;
            let mut t = acceleration_times(&veh)?;
            let late = |t: &crate::procedures::performance::AccelerationTimes| {
                t.zero_to_sixty_s > targets.zero_to_sixty_s
                    || t.fifty_to_eighty_s > targets.fifty_to_eighty_s
            };
            for _ in 0..10 {
                if !late(&t) {
                    break;
                }
                motor = round_to(motor + 0.1, 0.1);
                veh = at(spec, base, motor, energy, bpower, fixed_pack)?;
                t = acceleration_times(&veh)?;
            }
            let Powertrain::Bev(pt) = &veh.powertrain else {
                unreachable!("built from a BEV file")
            };
            if binding == Constraint::ZeroToSixty
                && t.fifty_to_eighty_s / targets.fifty_to_eighty_s
                    > t.zero_to_sixty_s / targets.zero_to_sixty_s
            {
                binding = Constraint::FiftyToEighty;
            }
            return Ok(BevSizing {
                motor_power_kw: motor,
                battery_energy_kwh: energy,
                battery_power_kw: bpower,
                battery_mass_kg: pt.battery.mass_kg(),
                battery_cost_usd: pt.battery.cost_usd(),
                curb_mass_kg: veh.masses.curb_kg,
                test_mass_kg: veh.masses.test_kg,
                gvwr_kg: veh.masses.gvwr_kg,
                us06_power_kw: us06 / 1000.0,
                acceleration_power_kw: accel,
                adjusted_wh_per_mi: adjusted,
                zero_to_thirty_s: t.zero_to_thirty_s,
                zero_to_sixty_s: t.zero_to_sixty_s,
                fifty_to_eighty_s: t.fifty_to_eighty_s,
                grade_speed_mph: mps_to_mph(max_steady_speed(
                    &veh,
                    targets.grade,
                    grade_mass_kg(&veh, &targets),
                )),
                top_speed_mph: mps_to_mph(max_steady_speed(&veh, 0.0, veh.masses.test_kg)),
                targets,
                binding,
                passes,
            });
        }
    }
    Err(Error::Sizing {
        reason: format!(
            "the BEV sizing did not converge in {MAX_PASSES} passes (last: machine {motor:.1} kW, \
             battery {energy:.2} kWh, {bpower:.1} kW)"
        ),
    })
}

/// The vehicle at these sizes (the pack's given in full when `fixed_pack`).
fn at(
    spec: &VehicleSpec,
    base: &Path,
    motor_kw: f64,
    energy_kwh: f64,
    power_kw: f64,
    fixed_pack: bool,
) -> Result<Vehicle> {
    let mut s = spec.clone();
    s.set_knob(Knob::MotorPowerKw, motor_kw)?;
    if !fixed_pack {
        s.set_knob(Knob::BatteryEnergyKwh, energy_kwh)?;
        s.set_knob(Knob::BatteryPowerKw, power_kw)?;
        if let PowertrainSpec::Bev(b) = &mut s.powertrain {
            // The look-up's mass and cost at the new sizes, not the file's.
            b.battery_mass_kg = None;
            b.battery_cost_usd = None;
        }
    }
    build(&s, base)
}

/// Whether the vehicle holds the 6 % grade at 65 mph at its grade mass and reaches the class's
/// top speed.
fn holds_specs(veh: &Vehicle, t: &Targets) -> bool {
    let grade = max_steady_speed(veh, t.grade, grade_mass_kg(veh, t)) >= t.grade_speed_mps;
    let top = t
        .min_top_speed_mps
        .is_none_or(|v| max_steady_speed(veh, 0.0, veh.masses.test_kg) > v.min(mph_to_mps(150.0)));
    grade && top
}

/// The smallest machine power (kW, to [`POWER_TOLERANCE_KW`]) for which `ok` holds, by bisection
/// within [`POWER_RANGE_KW`]; an error when even the largest does not.
fn search(ok: &dyn Fn(f64) -> Result<bool>) -> Result<f64> {
    let (mut lo, mut hi) = POWER_RANGE_KW;
    if !ok(hi)? {
        return Err(Error::Sizing {
            reason: format!(
                "no machine up to {hi} kW meets the specifications (0-60, 50-80 mph, 6 % grade, top speed)"
            ),
        });
    }
    if ok(lo)? {
        return Ok(lo);
    }
    while hi - lo > POWER_TOLERANCE_KW {
        let mid = 0.5 * (lo + hi);
        if ok(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok((hi * 10.0).ceil() / 10.0)
}

/// `x` to the step of `step` (0.1, 0.01), divided back so that the value prints as written.
fn round_to(x: f64, step: f64) -> f64 {
    let per = (1.0 / step).round();
    (x * per).round() / per
}
