//! From a BEV file to a runnable vehicle: the machine (Table 68's EM4 at its power, Table 69's
//! 98 %, continuous torque equal to peak), the BatPaC BEV pack of its range (Tables 20-22,
//! 32-37), the single reduction (Tables 57-58), and the masses: the glider (Tables 47-54), the
//! machine (its catalog mass, the report's `0.0639176·P + 46.0497` kg of "Electric Drive System
//! Weight Determination"), the
//! pack (the BatPaC look-up) and the reduction.
//!
//! The reduction: Tables 57-58 give the single gear's final drive, 3.5 in every class, but not
//! the one-speed gear ahead of it (an Autonomie single-gear transmission has one). Through 3.5
//! alone the Bolt's machine (8810 rpm) would be torque-bound to some 90 mph and reach 197 mph,
//! and the 0-60 mph target would take a machine of some 250 kW in a midsize car. The default
//! overall ratio is the one-speed gear with that final drive that puts the machine's maximum
//! speed at [`REDUCTION_TOP_SPEED_MPH`]: 6.57 for a midsize car (the Bolt's own is 7.05, its top
//! speed 93 mph). `final_drive` in the file gives the overall ratio instead.
//!
//! The report's row for the single gear's mass
//! ("FD-Front Single Gear", Figure 215) is unreadable in its text; the reduction takes the
//! class's final-drive mass of the automatic transmissions (Table 62).

use super::bev_spec::{bev_machine_context, BevSpec};
use super::build::{
    accessories, chassis_and_wheel, glider_kg, gvwr_kg, targets, traction_pack, Levels,
};
use super::spec::VehicleSpec;
use super::{MassBreakdown, Vehicle};
use crate::catalog::batpac::ClassGroup;
use crate::catalog::classes::{ClassData, VehicleClass};
use crate::components::electric_machine::ElectricMachine;
use crate::components::final_drive::FinalDrive;
use crate::control::driver::Driver;
use crate::error::{Error, Result};
use crate::powertrain::bev::{Bev, BevRating};
use crate::powertrain::{Body, Powertrain};
use crate::procedures::cold_start::ColdStartRule;
use crate::units::mph_to_mps;

/// The speed (mph) at which the default reduction puts the machine's maximum speed: the report's
/// 100 mph top-speed requirement (Vehicle Technical Specifications) and 5 % to spare.
pub const REDUCTION_TOP_SPEED_MPH: f64 = 105.0;

/// Builds a BEV.
pub(super) fn build_bev(
    spec: &VehicleSpec,
    b: &BevSpec,
    class: Option<&ClassData>,
) -> Result<Vehicle> {
    let d = b.defaults();
    let machine = ElectricMachine::from_params(
        &b.machine_params(d.motor_power_kw)?,
        Some(bev_machine_context()),
    )?;
    let group = ClassGroup::of_class(class.map_or(VehicleClass::Midsize, |c| c.class));
    let (battery, battery_energy_kwh, battery_power_kw) = traction_pack(
        b.battery.as_ref(),
        (b.pack_design(), group),
        (d.battery_energy_kwh, d.battery_power_kw),
        (b.battery_mass_kg, b.battery_cost_usd),
    )?;
    let levels = Levels::of(spec)?;
    let glider_kg = glider_kg(spec, class, levels.mass_reduction);
    let reduction_kg = match class {
        Some(c) => c.final_drive_mass_kg(crate::catalog::transmissions::get("6AU")?.mass_key)?,
        None => 0.0,
    };
    let curb_kg = glider_kg + machine.mass_kg + battery.mass_kg() + reduction_kg;
    let (chassis, wheel) = chassis_and_wheel(spec, class, &levels, glider_kg, curb_kg)?;
    let test_kg = chassis.mass_kg;
    // The reduction: the file's, or Table 57's single-gear final drive behind the one-speed gear
    // that puts the machine's maximum speed at REDUCTION_TOP_SPEED_MPH.
    let ratio = match b.final_drive {
        Some(r) => r,
        None => {
            let fd = match class {
                Some(c) => c.final_drive_ratio("single_gear", false)?,
                None => 3.5,
            };
            let overall =
                machine.max_speed_radps * wheel.radius_m / mph_to_mps(REDUCTION_TOP_SPEED_MPH);
            (overall * 100.0).round().max(fd * 100.0) / 100.0
        }
    };
    let mut reduction = FinalDrive::new(ratio)?;
    reduction.spin_in_road_load = chassis.road_load.is_coastdown();
    // A ratio that leaves the vehicle slower than 20 m/s at the machine's top speed is refused.
    let top = machine.max_speed_radps / (ratio / wheel.radius_m);
    if top.is_nan() || top <= 20.0 {
        return Err(Error::Spec {
            file: "vehicle".into(),
            field: "powertrain.final_drive".into(),
            reason: format!("a ratio of {ratio} leaves a top speed of {top:.1} m/s"),
        });
    }
    let accessories = accessories(spec, class, spec.powertrain.electrified())?;
    let name = spec.name.clone().unwrap_or_else(|| match class {
        Some(c) => format!("{}/{}/BEV{}", c.class, c.performance, b.range_mi),
        None => "vehicle".to_string(),
    });
    Ok(Vehicle {
        name,
        body: Body {
            chassis,
            wheel,
            accessories,
        },
        powertrain: Powertrain::Bev(Box::new(Bev {
            machine,
            battery,
            reduction,
            rating: BevRating {
                motor_power_kw: match &b.machine {
                    Some(m) => m.power_kw,
                    None => d.motor_power_kw,
                },
                battery_energy_kwh,
                battery_power_kw,
                range_mi: b.range_mi,
            },
            charge_efficiencies: b.charge_efficiencies(),
        })),
        driver: Driver::default(),
        turbo: false,
        cold_start: ColdStartRule::Table72,
        co2_per_kg_fuel: 0.0,
        masses: MassBreakdown {
            glider_kg,
            engine_kg: 0.0,
            transmission_kg: 0.0,
            final_drive_kg: reduction_kg,
            curb_kg,
            test_kg,
            gvwr_kg: gvwr_kg(curb_kg),
        },
        targets: targets(spec, class),
    })
}
