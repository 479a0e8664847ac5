//! A runnable vehicle: its body, powertrain and driver, built once from a [`spec::VehicleSpec`];
//! and the masses it was built from (for sizing and reporting).
//!
//! Layout: `spec` (the vehicle file), `powertrain_spec` (its tagged `[powertrain]` section), `build` (spec to vehicle), `epa_testcar` (rows of EPA's
//! Test Car List to vehicle files, by documented rules).

pub mod bev_spec;
pub mod build;
mod build_bev;
pub mod epa_testcar;
mod parts;
pub mod powertrain_spec;
pub mod spec;

use serde::Serialize;

use crate::control::driver::Driver;
use crate::powertrain::{Body, Powertrain};
use crate::procedures::cold_start::ColdStartRule;

pub use build::build;
pub use spec::VehicleSpec;

/// The mass build-up of a vehicle (kg).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct MassBreakdown {
    /// Glider (body, chassis, interior, safety, thermal, brakes, steering, electrical, other).
    pub glider_kg: f64,
    /// Engine.
    pub engine_kg: f64,
    /// Gearbox (with torque converter where there is one).
    pub transmission_kg: f64,
    /// Final drive.
    pub final_drive_kg: f64,
    /// Curb mass.
    pub curb_kg: f64,
    /// Test mass: curb plus test load, or the ETW for coastdown input.
    pub test_kg: f64,
    /// Gross vehicle weight rating: 1.224 × curb + 279.59 (report "Vehicle Technical Specifications").
    pub gvwr_kg: f64,
}

/// Sizing targets of the vehicle (Table 73 for catalog classes).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Targets {
    /// 0-60 mph (s).
    pub zero_to_sixty_s: f64,
    /// 50-80 mph (s).
    pub fifty_to_eighty_s: f64,
    /// Gradeability: sustained speed (m/s) on the grade at GVWR.
    pub grade_speed_mps: f64,
    /// Grade (fraction).
    pub grade: f64,
    /// Top speed on the level at test mass the vehicle must exceed (m/s): 100 mph for the catalog
    /// classes (Vehicle Technical Specifications), none for targets given without a class.
    pub min_top_speed_mps: Option<f64>,
    /// Payload the grade is climbed with (kg): 900 kg for pickups (Vehicle Technical
    /// Specifications); the grade mass is the larger of GVWR and curb + payload.
    pub payload_kg: f64,
}

/// A vehicle ready to simulate.
#[derive(Debug, Clone)]
pub struct Vehicle {
    /// Name.
    pub name: String,
    /// Body.
    pub body: Body,
    /// Powertrain.
    pub powertrain: Powertrain,
    /// Driver.
    pub driver: Driver,
    /// Turbocharged engine (selects the cold-start penalties of Table 72).
    pub turbo: bool,
    /// How the FTP's cold start is accounted for: Table 72's share, or per unit of displacement
    /// for a vehicle given by its coastdown curve (`procedures::cold_start`).
    pub cold_start: ColdStartRule,
    /// kg of CO2 per kg of fuel.
    pub co2_per_kg_fuel: f64,
    /// Mass build-up.
    pub masses: MassBreakdown,
    /// Sizing targets, when the class or the file gives them.
    pub targets: Option<Targets>,
}
