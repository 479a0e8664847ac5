//! Technology description of an engine (the generator's input), its validation and the calibrated
//! presets of the report's Table 64.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

use super::FuelKind;

const COMPONENT: &str = "engine_design";

/// How fuel is injected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Injection {
    /// Port fuel injection (PFI).
    #[default]
    Port,
    /// Direct injection (GDI, SGDI; every diesel).
    Direct,
}

/// Camshaft layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Valvetrain {
    /// Dual overhead camshafts: intake and exhaust cams phase independently.
    #[default]
    Dohc,
    /// Single overhead camshaft: one phaser moves both cams, so the valve overlap is fixed
    /// (report, eng5b). Its friction benefit is given separately by `friction_reduction_bar`.
    Sohc,
    /// Cam-in-block pushrod valvetrain with one cam phaser (the two-valve Ford 7.3 L of
    /// eng4a-eng4c): fixed overlap as with SOHC.
    Ohv,
}

/// When the intake valve closes, which sets the effective compression and the expansion ratio.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntakeClosing {
    /// Conventional closing: compression and expansion ratio equal the geometric ratio.
    #[default]
    Otto,
    /// Very late intake closing (NA Atkinson, eng22b/26/32-34): expansion over the full
    /// geometric ratio, compression over a shorter stroke.
    Atkinson,
    /// Early or late intake closing on a boosted engine (Miller, eng23b/23c).
    Miller,
}

/// Turbocharger (or supercharger) description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TurboDesign {
    /// Maximum intake pressure ratio at full load (Table 64 "max boost level", e.g. 1.53).
    pub max_boost_ratio: f64,
    /// Electrically driven compressor assist (eng23c): full boost from a lower engine speed and,
    /// with Miller timing, an earlier intake closing (the e-boost restores the charge).
    #[serde(default)]
    pub e_charger: bool,
}

/// Cylinder deactivation description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeacDesign {
    /// Cylinders that keep firing when deactivated (2 of 4 for eng04/eng19, 4 of 8 for eng4c,
    /// 3 of 6 for the diesels eng46/eng3c/eng1c).
    pub active_cylinders: u32,
    /// Advanced deactivation (eng39/eng40): any number of cylinders from 1 to n-1 may fire and
    /// the deactivated map is the best of them at each point.
    #[serde(default)]
    pub advanced: bool,
    /// Highest BMEP (bar, over the whole displacement) at which deactivation is used, where the
    /// supplier set one (eng4c: 4 bar). Without it the limit is the firing cylinders' full load.
    #[serde(default)]
    pub max_bmep_bar: Option<f64>,
    /// Smallest air-fuel ratio of the firing cylinders of a deactivated diesel (20 for the
    /// SwRI diesels: "minimum air fuel ratio was limited to 20:1").
    #[serde(default)]
    pub min_air_fuel_ratio: Option<f64>,
}

/// Everything the map generator needs to know about an engine. Units are named in the field
/// names where they are not SI; the generator converts to SI.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineDesign {
    /// Name given to the generated map (e.g. `eng01`).
    pub name: String,
    /// Fuel burned.
    pub fuel: FuelKind,
    /// Peak brake power the full-load curve is scaled to (kW).
    pub peak_power_kw: f64,
    /// Swept volume of all cylinders (L).
    pub displacement_l: f64,
    /// Number of cylinders.
    pub cylinders: u32,
    /// Stroke divided by bore; with displacement and cylinder count it sets the bore and the
    /// mean piston speed used by the friction model. Default 1.0 (square engine).
    #[serde(default = "default_stroke_to_bore")]
    pub stroke_to_bore: f64,
    /// Geometric compression ratio (the low ratio of a variable-compression engine).
    pub compression_ratio: f64,
    /// Variable compression ratio (eng26a): the high ratio. The map is the best of the two.
    #[serde(default)]
    pub compression_ratio_high: Option<f64>,
    /// Port or direct injection.
    #[serde(default)]
    pub injection: Injection,
    /// DOHC, SOHC or pushrod (OHV).
    #[serde(default)]
    pub valvetrain: Valvetrain,
    /// Variable valve timing (cam phasing).
    #[serde(default)]
    pub vvt: bool,
    /// Variable intake valve lift.
    #[serde(default)]
    pub vvl: bool,
    /// Otto, Atkinson or Miller valve timing.
    #[serde(default)]
    pub intake_closing: IntakeClosing,
    /// Cooled external exhaust gas recirculation (eng14, eng23b, eng23c, eng26, eng26a, eng33,
    /// eng37).
    #[serde(default)]
    pub cooled_egr: bool,
    /// Turbocharger; `None` for a naturally aspirated engine.
    #[serde(default)]
    pub turbo: Option<TurboDesign>,
    /// Cylinder deactivation; `None` when the engine has none.
    #[serde(default)]
    pub deac: Option<DeacDesign>,
    /// Friction reduction subtracted from FMEP everywhere (bar); 0.1 is the report's level 1.
    #[serde(default)]
    pub friction_reduction_bar: f64,
    /// Further friction reduction at low speed (bar at idle), fading smoothly to zero between
    /// 500 and 3,000 rpm: the valvetrain share of a friction reduction, since cam-follower
    /// contacts in boundary lubrication lose most at low speed (Table 66's "valvetrain
    /// friction reduction" is worth 11-12% at idle, more than 0.1 bar alone gives).
    #[serde(default)]
    pub friction_reduction_low_speed_bar: f64,
    /// Rated design: the calibration's full-load BMEP limit (bar), e.g. a peak-cylinder-pressure
    /// limit (eng45: 26 bar at 180 bar). Full load is then the least of the breathing limit,
    /// this BMEP and the constant-power line of `peak_power_kw`, and breathing keeps its
    /// nominal scale (1.0) instead of being scaled to the power.
    #[serde(default)]
    pub max_bmep_bar: Option<f64>,
    /// Constant term of the Chen-Flynn friction correlation (bar), before any reduction. The
    /// presets calibrate it so that the warm-idle fuel matches Table 66.
    #[serde(default = "default_fmep_constant_bar")]
    pub fmep_constant_bar: f64,
    /// Warm idle speed (rpm); the IAV maps define idle at 650 rpm.
    pub idle_speed_rpm: f64,
    /// Highest speed of the map (rpm).
    pub max_speed_rpm: f64,
}

fn default_stroke_to_bore() -> f64 {
    1.0
}

fn default_fmep_constant_bar() -> f64 {
    0.40
}

/// Names of the built-in presets: the light-duty engines in the order of Table 64, then the
/// heavy-duty pickup and van engines in the order of Table 67.
pub const PRESET_NAMES: [&str; 40] = [
    "eng01",
    "eng02",
    "eng03",
    "eng04",
    "eng5b",
    "eng6a",
    "eng7a",
    "eng8a",
    "eng12",
    "eng13",
    "eng14",
    "eng17",
    "eng18",
    "eng19",
    "eng20",
    "eng21",
    "eng26",
    "eng12Deac",
    "eng22b",
    "eng23b",
    "eng23c",
    "eng26a",
    "eng32",
    "eng33",
    "eng34",
    "eng36",
    "eng37",
    "eng38",
    "eng39",
    "eng40",
    "eng45",
    "eng46",
    "eng4a",
    "eng4b",
    "eng4c",
    "eng4d",
    "eng3a",
    "eng3c",
    "eng1a",
    "eng1c",
];

impl EngineDesign {
    /// A naturally aspirated, port-injected DOHC dual-VVT gasoline engine with the generator's
    /// default constants (square bore and stroke, CR 10, friction constant 0.40 bar, 650-6500 rpm):
    /// the common base of the presets, adjusted with struct update syntax.
    pub(crate) fn na_pfi_gasoline(
        name: &str,
        peak_power_kw: f64,
        displacement_l: f64,
        cylinders: u32,
    ) -> Self {
        EngineDesign {
            name: name.into(),
            fuel: FuelKind::Gasoline,
            peak_power_kw,
            displacement_l,
            cylinders,
            stroke_to_bore: 1.0,
            compression_ratio: 10.0,
            compression_ratio_high: None,
            injection: Injection::Port,
            valvetrain: Valvetrain::Dohc,
            vvt: true,
            vvl: false,
            intake_closing: IntakeClosing::Otto,
            cooled_egr: false,
            turbo: None,
            deac: None,
            friction_reduction_bar: 0.0,
            friction_reduction_low_speed_bar: 0.0,
            max_bmep_bar: None,
            fmep_constant_bar: 0.40,
            idle_speed_rpm: 650.0,
            max_speed_rpm: 6500.0,
        }
    }

    /// A calibrated design of the report's Table 64, or `None` for an unknown name (see
    /// [`PRESET_NAMES`]). Where each value comes from is in `docs/engine-map-generator.md`.
    pub fn preset(name: &str) -> Option<EngineDesign> {
        super::presets::light_duty(name).or_else(|| super::presets_hd::heavy_duty(name))
    }

    /// A copy whose `fmep_constant_bar` is set so that the warm-idle fuel (idle speed, zero brake
    /// torque) equals `idle_fuel_kg_per_h`, e.g. a Table 66 figure. Bisection over 0.02..1.5 bar.
    pub fn calibrated_to_idle_fuel(&self, idle_fuel_kg_per_h: f64) -> Result<EngineDesign> {
        check_range("idle_fuel_kg_per_h", idle_fuel_kg_per_h, 0.01, 50.0)?;
        let target = idle_fuel_kg_per_h / 3600.0;
        let at = |c: f64| -> Result<f64> {
            let d = EngineDesign {
                fmep_constant_bar: c,
                ..self.clone()
            };
            super::generate::idle_fuel_kgps(&d)
        };
        let reduction = self.friction_reduction_bar + self.friction_reduction_low_speed_bar;
        let (mut lo, mut hi) = (reduction + 0.02, 1.5);
        if at(lo)? > target || at(hi)? < target {
            return Err(Error::param(
                COMPONENT,
                "fmep_constant_bar",
                format!("no friction constant in {lo:.2}..{hi} bar gives {idle_fuel_kg_per_h} kg/h at idle"),
            ));
        }
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if at(mid)? < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(EngineDesign {
            fmep_constant_bar: 0.5 * (lo + hi),
            ..self.clone()
        })
    }

    /// The factor on volumetric efficiency that the generator needs for the full-load curve to
    /// reach `peak_power_kw` (1.0 = the technology's nominal breathing, and always 1.0 for a
    /// rated design, see `max_bmep_bar`). A value far from 1 says that power, displacement and
    /// boost do not fit together; `generate` refuses anything outside 0.6..1.6.
    pub fn breathing_scale(&self) -> Result<f64> {
        super::generate::breathing_scale(self)
    }

    /// True for a turbocharged design.
    pub fn is_turbo(&self) -> bool {
        self.turbo.is_some()
    }

    /// Checks every field against its physical range.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, reason: String| Err(Error::param(COMPONENT, field, reason));
        if self.name.trim().is_empty() {
            return bad("name", "must not be empty".into());
        }
        check_range("peak_power_kw", self.peak_power_kw, 1.0, 2000.0)?;
        check_range("displacement_l", self.displacement_l, 0.05, 20.0)?;
        if !(1..=16).contains(&self.cylinders) {
            return bad("cylinders", format!("{} is not in 1..=16", self.cylinders));
        }
        check_range("stroke_to_bore", self.stroke_to_bore, 0.6, 1.6)?;
        let (cr_lo, cr_hi) = match self.fuel {
            FuelKind::Gasoline => (6.0, 16.0),
            FuelKind::Diesel => (12.0, 25.0),
        };
        check_range("compression_ratio", self.compression_ratio, cr_lo, cr_hi)?;
        if let Some(hi) = self.compression_ratio_high {
            check_range("compression_ratio_high", hi, cr_lo, cr_hi)?;
            if hi <= self.compression_ratio {
                return bad(
                    "compression_ratio_high",
                    format!(
                        "{hi} must exceed compression_ratio {}",
                        self.compression_ratio
                    ),
                );
            }
        }
        if let Some(t) = &self.turbo {
            check_range("turbo.max_boost_ratio", t.max_boost_ratio, 1.0, 4.0)?;
        }
        if let Some(d) = &self.deac {
            if d.active_cylinders == 0 || d.active_cylinders >= self.cylinders {
                return bad(
                    "deac.active_cylinders",
                    format!("{} must be in 1..{}", d.active_cylinders, self.cylinders),
                );
            }
            if let Some(b) = d.max_bmep_bar {
                check_range("deac.max_bmep_bar", b, 0.5, 15.0)?;
            }
            if let Some(afr) = d.min_air_fuel_ratio {
                if self.fuel != FuelKind::Diesel {
                    return bad(
                        "deac.min_air_fuel_ratio",
                        "is a diesel limit; a gasoline engine runs stoichiometric".into(),
                    );
                }
                check_range("deac.min_air_fuel_ratio", afr, 14.5, 60.0)?;
            }
        }
        if let Some(b) = self.max_bmep_bar {
            check_range("max_bmep_bar", b, 5.0, 35.0)?;
        }
        check_range("fmep_constant_bar", self.fmep_constant_bar, 0.0, 2.0)?;
        check_range(
            "friction_reduction_bar",
            self.friction_reduction_bar,
            0.0,
            0.5,
        )?;
        check_range(
            "friction_reduction_low_speed_bar",
            self.friction_reduction_low_speed_bar,
            0.0,
            0.5,
        )?;
        let reduction = self.friction_reduction_bar + self.friction_reduction_low_speed_bar;
        if reduction >= self.fmep_constant_bar {
            return bad(
                "friction_reduction_bar",
                format!(
                    "{reduction} (with the low-speed part) must be below fmep_constant_bar {}",
                    self.fmep_constant_bar
                ),
            );
        }
        check_range("idle_speed_rpm", self.idle_speed_rpm, 400.0, 1500.0)?;
        check_range("max_speed_rpm", self.max_speed_rpm, 2500.0, 10000.0)?;
        if self.max_speed_rpm < self.idle_speed_rpm + 1500.0 {
            return bad(
                "max_speed_rpm",
                format!("{} must be at least idle + 1500 rpm", self.max_speed_rpm),
            );
        }
        if self.fuel == FuelKind::Diesel {
            if self.intake_closing != IntakeClosing::Otto {
                return bad(
                    "intake_closing",
                    "Atkinson/Miller timing is for gasoline".into(),
                );
            }
            if self.injection != Injection::Direct {
                return bad("injection", "a diesel is direct injected".into());
            }
            if self.compression_ratio_high.is_some() {
                return bad(
                    "compression_ratio_high",
                    "VCR is modelled for gasoline".into(),
                );
            }
        }
        Ok(())
    }
}

fn check_range(field: &str, v: f64, lo: f64, hi: f64) -> Result<()> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(Error::param(
            COMPONENT,
            field,
            format!("{v} is not in [{lo}, {hi}]"),
        ))
    }
}
