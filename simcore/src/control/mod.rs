//! Controllers, kept apart from the plant physics: the driver, the shift initializer and shift
//! controller, torque-converter lock-up, and the engine's low-level control (fuel cut-off,
//! cylinder deactivation).

pub mod driver;
pub mod engine_ctrl;
pub mod lockup;
pub mod shift_controller;
pub mod shift_map;
