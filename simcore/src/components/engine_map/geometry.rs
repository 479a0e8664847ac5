//! An engine of a catalog technology at the swept volume and cylinder count of the vehicle it is
//! in, generated from the physics again instead of scaled from the reference engine.
//!
//! Scaling a map by power ([`EngineMap::scaled_to_power`]) keeps BMEP and piston speed, so a 5.3 L
//! V8 becomes a 2.0 L four blown up: the bore, heat-loss, friction and pumping terms of the small
//! engine stay, and the displacement is whatever the power implies. Real engines of one technology
//! differ in specific power (a 5.3 L V8 makes 50 kW/L, a 1.5 L turbo four 80), so at the same
//! brake torque a large engine runs at a lower BMEP than its scaled stand-in, and its larger bore
//! loses less heat. [`at_geometry`] keeps every technology parameter of the design (compression
//! ratio, valvetrain, injection, boost level, friction constant and reductions, deactivation) and
//! sets the swept volume, the cylinder count and the rated power; the generator's breathing
//! calibration then finds the volumetric-efficiency scale that makes the rated power at that
//! displacement (docs/engine-map-generator.md, "Peak-power calibration").
//!
//! - **Vehicle input** (`[engine] displacement_l`, `cylinders`): the engine as built.
//! - **Rulemaking tree** ([`rulemaking_geometry`]): the report's rule "Determining the Relationship
//!   Between Engine Displacement and Number of Cylinders (LDV)", Figure 244 and Table 75: the engine
//!   size follows from the map's scaling (displacement in proportion to power from the reference
//!   engine of Table 64, so the specific power and the breathing stay the technology's), and Table
//!   75's thresholds for the aspiration give the number of cylinders for that displacement. At the
//!   reference power this is the catalog engine itself, bit for bit.
//! - **Out of range**: where the technology cannot make the rated power at that displacement within
//!   the generator's breathing range (a 9,000 rpm V12, a 2.0 L four at 300 kW), the engine is
//!   generated at the nearest power the breathing reaches and scaled by power from there, i.e. the
//!   displacement grows (or shrinks) by the remaining ratio, as before.

use super::{cylinders_for_displacement, EngineDesign, EngineMap};
use crate::error::Result;

/// The technology of `design` at `displacement_l` litres and `cylinders` cylinders, rated at
/// `peak_power_kw` (see the module documentation). Deactivation keeps its share of firing
/// cylinders (two of four becomes three of six).
pub fn at_geometry(
    design: &EngineDesign,
    peak_power_kw: f64,
    displacement_l: f64,
    cylinders: u32,
) -> Result<EngineMap> {
    let mut d = design.clone();
    let share = d
        .deac
        .as_ref()
        .map(|dd| f64::from(dd.active_cylinders) / f64::from(design.cylinders.max(1)));
    d.displacement_l = displacement_l;
    d.cylinders = cylinders;
    if let (Some(dd), Some(share)) = (d.deac.as_mut(), share) {
        dd.active_cylinders =
            ((share * f64::from(cylinders)).round() as u32).clamp(1, cylinders.max(2) - 1);
    }
    d.peak_power_kw = peak_power_kw;
    match EngineMap::generate(&d) {
        Ok(map) => Ok(map),
        Err(first) => {
            let (lo_kw, hi_kw) = super::generate::power_range_kw(&d)?;
            if !(lo_kw.is_finite() && hi_kw.is_finite() && lo_kw < hi_kw) {
                return Err(first);
            }
            // Just inside the range, so the calibration's own bounds do not refuse it.
            let reachable = peak_power_kw.clamp(lo_kw * (1.0 + 1e-6), hi_kw * (1.0 - 1e-6));
            d.peak_power_kw = reachable;
            let map = EngineMap::generate(&d)?;
            let mut scaled = map.scaled_to_power(peak_power_kw * 1e3)?;
            scaled.cylinders = cylinders;
            Ok(scaled)
        }
    }
}

/// Displacement (L) and cylinder count of the catalog engine `design` sized to `peak_power_kw`, by
/// the report's rule (Figure 244, Table 75): the displacement in proportion to power from the
/// design's own (its `peak_power_kw` is the Table 64 reference), up to the largest displacement
/// Table 75 lists for the aspiration, the cylinders from Table 75's thresholds for that
/// displacement and aspiration.
pub fn rulemaking_geometry(design: &EngineDesign, peak_power_kw: f64) -> (f64, u32) {
    // Table 75 lists no light-duty engine above 6.2 L (naturally aspirated) or 3.0 L (turbo):
    // the displacement stops there (or at the catalog engine's own, for the larger HD engines)
    // and more power comes from the breathing, then from scaling (`at_geometry`).
    let largest = cylinders_for_displacement(f64::MAX, design.is_turbo())
        .1
        .max(design.displacement_l);
    let displacement_l =
        (design.displacement_l * peak_power_kw / design.peak_power_kw).min(largest);
    let (cylinders, _, _) = cylinders_for_displacement(displacement_l, design.is_turbo());
    (displacement_l, cylinders)
}

/// Cylinder count Table 75 gives a displacement (L) of the design's aspiration.
pub fn table75_cylinders(design: &EngineDesign, displacement_l: f64) -> u32 {
    cylinders_for_displacement(displacement_l, design.is_turbo()).0
}

#[cfg(test)]
mod tests {
    use super::{at_geometry, rulemaking_geometry};
    use crate::components::engine_map::{EngineDesign, EngineMap};

    #[test]
    fn at_the_reference_power_the_rule_gives_the_catalog_engine_bit_for_bit() {
        for name in ["eng01", "eng12", "eng21", "eng45"] {
            let d = EngineDesign::preset(name).unwrap();
            let (disp, cyl) = rulemaking_geometry(&d, d.peak_power_kw);
            assert_eq!((disp, cyl), (d.displacement_l, d.cylinders), "{name}");
            let m = at_geometry(&d, d.peak_power_kw, disp, cyl).unwrap();
            assert_eq!(m, EngineMap::generate(&d).unwrap(), "{name}");
        }
    }

    #[test]
    fn a_vehicle_engine_has_its_own_displacement_cylinders_and_rated_power() {
        // A 5.3 L V8 of the eng21 technology (DOHC VVT SGDI DEAC) rated 265 kW.
        let d = EngineDesign::preset("eng21").unwrap();
        let m = at_geometry(&d, 265.0, 5.3, 8).unwrap();
        assert!((m.displacement_m3 - 5.3e-3).abs() < 1e-12);
        assert_eq!(m.cylinders, 8);
        assert!(
            (m.peak_power_w() / 265e3 - 1.0).abs() < 1e-3,
            "{}",
            m.peak_power_w()
        );
        // Deactivation keeps its share: two of four becomes four of eight.
        assert_eq!(m.deac.as_ref().unwrap().active_cylinders, 4);
        // The rule's geometry for the same power: displacement in proportion (2.0 L at 113 kW).
        let (disp, cyl) = rulemaking_geometry(&d, 265.0);
        assert!((disp - 2.0 * 265.0 / 113.0).abs() < 1e-12);
        assert_eq!(
            cyl, 6,
            "Table 75: 4.69 L naturally aspirated is a V6 (threshold 4.8 L)"
        );
    }

    #[test]
    fn beyond_the_breathing_range_the_engine_is_scaled_from_the_nearest_reachable_power() {
        // 2.0 L of eng01 cannot make 300 kW (breathing scale above 1.6): generated at the largest
        // power it reaches, then scaled by power.
        let d = EngineDesign::preset("eng01").unwrap();
        let mut too_much = d.clone();
        too_much.peak_power_kw = 300.0;
        assert!(EngineMap::generate(&too_much).is_err());
        let m = at_geometry(&d, 300.0, 2.0, 4).unwrap();
        assert!(
            (m.peak_power_w() / 300e3 - 1.0).abs() < 1e-3,
            "{}",
            m.peak_power_w()
        );
        assert_eq!(m.cylinders, 4);
        assert!(
            m.displacement_m3 > 2.0e-3,
            "the displacement grows by the remaining ratio"
        );
    }
}
