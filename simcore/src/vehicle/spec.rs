//! The vehicle input file (TOML): physical attributes, or catalog names with the class defaults of
//! the process report, or the EPA coastdown road-load coefficients. Unknown fields are refused, and
//! every invalid value is reported with the dotted name of its field.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::catalog::classes::{Performance, VehicleClass};
use crate::catalog::levels::{Level, LevelKind};
use crate::catalog::test_fuel::TestFuel;
use crate::components::engine_map::EngineDesign;
use crate::error::{Error, Result};
use crate::record::Knob;

pub use super::powertrain_spec::{ConventionalSpec, Layout, PowertrainSpec};

/// A vehicle as the user describes it.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(try_from = "VehicleFile")]
pub struct VehicleSpec {
    /// Display name.
    #[serde(default)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Vehicle class: fills road load, wheel radius, glider masses, accessory load, final drive and
    /// sizing targets from the catalog where the file does not give them.
    #[serde(default)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub class: Option<VehicleClass>,
    /// Performance category (with `class`).
    #[serde(default)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub performance: Option<Performance>,
    /// Test fuel (`iav_gasoline`, `tier2_e0`, `tier3_e10`, `diesel`; default: the fuel the
    /// engine map was made on, the report's IAV gasoline or the SwRI diesel).
    #[serde(default)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fuel: Option<TestFuel>,
    /// The powertrain and its components (`[powertrain] kind = "..."`).
    pub powertrain: PowertrainSpec,
    /// Where the file put the powertrain's components (how errors name their fields).
    #[serde(skip)]
    pub layout: Layout,
    /// Glider and test load masses.
    #[serde(default, skip_serializing_if = "is_default")]
    pub body: BodySpec,
    /// Road load.
    #[serde(default, skip_serializing_if = "is_default")]
    pub road_load: RoadLoadSpec,
    /// Wheels.
    #[serde(default, skip_serializing_if = "is_default")]
    pub wheel: WheelSpec,
    /// Accessory load.
    #[serde(default, skip_serializing_if = "is_default")]
    pub accessories: AccessorySpec,
    /// Performance targets for sizing (default: the class's Table 73 row).
    #[serde(default, skip_serializing_if = "is_default")]
    pub targets: TargetSpec,
    /// Technology levels applied to the glider, drag and rolling resistance.
    #[serde(default, skip_serializing_if = "is_default")]
    pub levels: LevelSpec,
}

/// A vehicle file as written: the powertrain under `[powertrain]`, or a conventional one's
/// `[engine]` and `[transmission]` at the top level.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct VehicleFile {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    class: Option<VehicleClass>,
    #[serde(default)]
    performance: Option<Performance>,
    #[serde(default)]
    fuel: Option<TestFuel>,
    #[serde(default)]
    powertrain: Option<PowertrainSpec>,
    #[serde(default)]
    engine: Option<EngineSpec>,
    #[serde(default)]
    transmission: Option<TransmissionSpec>,
    #[serde(default)]
    body: BodySpec,
    #[serde(default)]
    road_load: RoadLoadSpec,
    #[serde(default)]
    wheel: WheelSpec,
    #[serde(default)]
    accessories: AccessorySpec,
    #[serde(default)]
    targets: TargetSpec,
    #[serde(default)]
    levels: LevelSpec,
}

impl TryFrom<VehicleFile> for VehicleSpec {
    type Error = String;

    fn try_from(f: VehicleFile) -> std::result::Result<Self, String> {
        let (powertrain, layout) = match (f.powertrain, f.engine, f.transmission) {
            (Some(p), None, None) => (p, Layout::Tagged),
            (Some(p), e, _) => {
                let top = if e.is_some() {
                    "engine"
                } else {
                    "transmission"
                };
                return Err(format!(
                    "`[{top}]` stands at the top level beside `[powertrain]` (kind `{}`): put it under `[powertrain.{top}]`",
                    p.kind()
                ));
            }
            (None, Some(e), Some(t)) => (PowertrainSpec::conventional(e, t), Layout::TopLevel),
            (None, e, _) => {
                let missing = if e.is_none() {
                    "engine"
                } else {
                    "transmission"
                };
                return Err(format!(
                    "no `[powertrain]` (with its `kind`), and no top-level `[{missing}]` of a conventional vehicle"
                ));
            }
        };
        Ok(VehicleSpec {
            name: f.name,
            class: f.class,
            performance: f.performance,
            fuel: f.fuel,
            powertrain,
            layout,
            body: f.body,
            road_load: f.road_load,
            wheel: f.wheel,
            accessories: f.accessories,
            targets: f.targets,
            levels: f.levels,
        })
    }
}

/// True for a section left at its default (not written back to a file).
fn is_default<T: Default + PartialEq>(t: &T) -> bool {
    *t == T::default()
}

/// Technology levels by name (report "Lightweighting", "Aerodynamic Drag Reduction" and "Rolling
/// Resistance Reduction Technologies").
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
pub struct LevelSpec {
    /// Mass reduction level (`MR0`..`MR5`): glider masses except safety systems.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_reduction: Option<String>,
    /// Drag reduction level (`AERO0`..`AERO4`): drag coefficient.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub aero: Option<String>,
    /// Rolling-resistance reduction level (`ROLL0`..`ROLL3`): both rolling coefficients.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rolling: Option<String>,
}

/// Engine: a catalog name, a full design, or a measured map file; optionally scaled to a power.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
pub struct EngineSpec {
    /// Catalog engine (`eng01`).
    #[serde(default)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub catalog: Option<String>,
    /// Full technology description for the map generator.
    #[serde(default)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub design: Option<EngineDesign>,
    /// Measured map (CSV: speed_rpm, torque_nm, fuel_gps), relative to the vehicle file.
    #[serde(default)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub map_csv: Option<String>,
    /// Peak power to scale the engine to (kW).
    #[serde(default)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub power_kw: Option<f64>,
    /// Engine mass (kg); default: the report's regression on power.
    #[serde(default)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    /// Displacement (L) of a catalog engine as built in this vehicle: its technology is generated
    /// again at this swept volume (default: in proportion to power from the catalog engine's).
    #[serde(default)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub displacement_l: Option<f64>,
    /// Cylinders of a catalog engine as built (with `displacement_l`; default: Table 75's count).
    #[serde(default)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cylinders: Option<u32>,
}

/// Transmission: a catalog name or a kind with ratios.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
pub struct TransmissionSpec {
    /// Catalog transmission (`6AU`, `10AU+`, `6DCT`, `CVT`, `6DM`...).
    #[serde(default)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub catalog: Option<String>,
    /// Kind when not from the catalog: `automatic`, `dct`, `manual` or `cvt`.
    #[serde(default)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    /// Automatic efficiency level: `au`, `au+` or `au++` (default `au`); CVT: `cvt` or `cvt+`.
    #[serde(default)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub level: Option<String>,
    /// Gear ratios, first gear first (CVT: `[ratio_max, ratio_min]`).
    #[serde(default)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ratios: Option<Vec<f64>>,
    /// Final drive ratio (default: Tables 57-58 for the class).
    #[serde(default)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub final_drive: Option<f64>,
    /// Gearbox mass (kg, default Table 63).
    #[serde(default)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    /// Final drive mass (kg, default Table 62).
    #[serde(default)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub final_drive_mass_kg: Option<f64>,
}

/// Glider masses (kg) of Tables 47-54 and the test load.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Body.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub body_kg: Option<f64>,
    /// Chassis.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub chassis_kg: Option<f64>,
    /// Interior.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub interior_kg: Option<f64>,
    /// Safety systems.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub safety_kg: Option<f64>,
    /// Thermal system.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thermal_kg: Option<f64>,
    /// Brake mechanism.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub brakes_kg: Option<f64>,
    /// Steering.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steering_kg: Option<f64>,
    /// Electrical accessories.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub electrical_kg: Option<f64>,
    /// Any other mass (kg), e.g. a measured difference to the curb weight.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub other_kg: Option<f64>,
    /// Test load above curb (kg; default 300 lb as in EPA test weights).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub test_load_kg: Option<f64>,
}

/// Road load: drag coefficient and frontal area (rolling in the wheel), or EPA coastdown targets.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RoadLoadSpec {
    /// Drag coefficient.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cd: Option<f64>,
    /// Frontal area (m²).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frontal_area_m2: Option<f64>,
    /// Rolling-resistance constant (default 0.009).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rr_c1: Option<f64>,
    /// Rolling-resistance speed term (s/m, default 0.00012).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rr_c2_s_per_m: Option<f64>,
    /// EPA coastdown target A (lbf).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub a_lbf: Option<f64>,
    /// EPA coastdown target B (lbf/mph); may be negative.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub b_lbf_per_mph: Option<f64>,
    /// EPA coastdown target C (lbf/mph²).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c_lbf_per_mph2: Option<f64>,
    /// Equivalent test weight (lb), required with the coastdown coefficients.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub etw_lb: Option<f64>,
}

/// Wheels.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
pub struct WheelSpec {
    /// Effective rolling radius (m; default Table 43).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius_m: Option<f64>,
    /// Inertia of all four wheels (kg·m²; default from the radius).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inertia_kgm2: Option<f64>,
}

/// Accessory load.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
pub struct AccessorySpec {
    /// Constant base load (W; default Table 71).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub power_w: Option<f64>,
}

/// Sizing targets.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    /// 0-60 mph time (s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zero_to_sixty_s: Option<f64>,
    /// 50-80 mph time (s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fifty_to_eighty_s: Option<f64>,
}

impl VehicleSpec {
    /// Parses TOML text; `file` names the source in errors.
    pub fn from_toml_str(file: &str, text: &str) -> Result<Self> {
        let spec: VehicleSpec = toml::from_str(text).map_err(|e| toml_error(file, text, &e))?;
        spec.validate(file)?;
        Ok(spec)
    }

    /// The vehicle of a catalog variant key (`class/performance/powertrain/engine/transmission/
    /// MRx/AEROx/ROLLx`, or the same without the powertrain), as [`crate::variant::VariantKey::parse`]
    /// reads it; the error names the segment.
    pub fn from_catalog_key(key: &str) -> Result<Self> {
        Self::from_variant(&crate::variant::VariantKey::parse(key)?)
    }

    /// The vehicle of a variant: the class, performance category, engine, transmission and
    /// levels it names, every other value from the catalog.
    pub fn from_variant(key: &crate::variant::VariantKey) -> Result<Self> {
        use crate::variant::Dim;
        let spec = VehicleSpec {
            name: Some(key.to_string()),
            class: Some(key.part(Dim::Class).parse()?),
            performance: Some(key.part(Dim::Performance).parse()?),
            fuel: None,
            powertrain: {
                let driveline = super::powertrain_spec::ConventionalSpec {
                    engine: EngineSpec {
                        catalog: Some(key.part(Dim::Engine).into()),
                        ..EngineSpec::default()
                    },
                    transmission: TransmissionSpec {
                        catalog: Some(key.part(Dim::Transmission).into()),
                        ..TransmissionSpec::default()
                    },
                };
                match key.part(Dim::Powertrain) {
                    "conv" => PowertrainSpec::Conventional(driveline),
                    "micro" => PowertrainSpec::Micro(driveline),
                    "bisg" => PowertrainSpec::Bisg(Box::new(super::powertrain_spec::BisgSpec {
                        engine: driveline.engine,
                        transmission: driveline.transmission,
                        machine: None,
                        battery: None,
                    })),
                    "par_hev" => PowertrainSpec::ParallelHev(Box::new(
                        super::powertrain_spec::ParallelSpec::of_driveline(
                            driveline.engine,
                            driveline.transmission,
                            None,
                        ),
                    )),
                    p @ ("par_phev20" | "par_phev50") => PowertrainSpec::ParallelPhev(Box::new(
                        super::powertrain_spec::ParallelSpec::of_driveline(
                            driveline.engine,
                            driveline.transmission,
                            Some(if p == "par_phev20" { 20 } else { 50 }),
                        ),
                    )),
                    p => match crate::variant::bev_range_mi(p) {
                        Some(range) => {
                            PowertrainSpec::Bev(Box::new(super::bev_spec::BevSpec::of_range(range)))
                        }
                        None => {
                            return Err(Error::Spec {
                                file: key.to_string(),
                                field: "powertrain".into(),
                                reason: format!("`{p}` is not modelled"),
                            })
                        }
                    },
                }
            },
            layout: Layout::Tagged,
            body: BodySpec::default(),
            road_load: RoadLoadSpec::default(),
            wheel: WheelSpec::default(),
            accessories: AccessorySpec::default(),
            targets: TargetSpec::default(),
            levels: LevelSpec {
                mass_reduction: Some(key.part(Dim::MassReduction).into()),
                aero: Some(key.part(Dim::Aero).into()),
                rolling: Some(key.part(Dim::Rolling).into()),
            },
        };
        spec.validate(key.as_str())?;
        Ok(spec)
    }

    /// The components of a parallel hybrid or plug-in, when it is one.
    pub fn parallel(&self) -> Option<&super::powertrain_spec::ParallelSpec> {
        match &self.powertrain {
            PowertrainSpec::ParallelHev(p) | PowertrainSpec::ParallelPhev(p) => Some(p),
            _ => None,
        }
    }

    /// The engine, where the powertrain has one.
    pub fn engine(&self) -> Option<&EngineSpec> {
        self.powertrain.engine()
    }

    /// The engine, to size or to give inherited values; an error naming `powertrain` when this
    /// kind has none.
    pub fn engine_mut(&mut self) -> Result<&mut EngineSpec> {
        let kind = self.powertrain.kind();
        let file = self.name.clone().unwrap_or_else(|| "vehicle".into());
        self.powertrain.engine_mut().ok_or_else(|| Error::Spec {
            file,
            field: "powertrain".into(),
            reason: format!("kind `{kind}` has no engine"),
        })
    }

    /// The vehicle whose sizing this one takes: itself, or for a micro or mild (BISG) hybrid its
    /// conventional twin, the same engine and transmission without stop-start or belt machine
    /// (report "Inheritance": micro and mild hybrids inherit from conventional vehicles).
    pub fn sizing_twin(&self) -> std::borrow::Cow<'_, VehicleSpec> {
        match &self.powertrain {
            PowertrainSpec::Conventional(_) => std::borrow::Cow::Borrowed(self),
            PowertrainSpec::Micro(c) => {
                let mut twin = self.clone();
                twin.powertrain = PowertrainSpec::Conventional(c.clone());
                std::borrow::Cow::Owned(twin)
            }
            PowertrainSpec::Bisg(b) => {
                let mut twin = self.clone();
                twin.powertrain =
                    PowertrainSpec::conventional(b.engine.clone(), b.transmission.clone());
                std::borrow::Cow::Owned(twin)
            }
            PowertrainSpec::ParallelHev(_)
            | PowertrainSpec::ParallelPhev(_)
            | PowertrainSpec::Bev(_) => std::borrow::Cow::Borrowed(self),
        }
    }

    /// Sets a sized value (a reference's sizing result, or what a dependent inherits) on the
    /// component that carries it. A value that is not a positive number, or a knob the powertrain
    /// has no component for, is refused naming the knob.
    pub fn set_knob(&mut self, knob: Knob, value: f64) -> Result<()> {
        let file = self.name.clone().unwrap_or_else(|| "vehicle".into());
        if !(value.is_finite() && value > 0.0) {
            return Err(Error::Spec {
                file,
                field: knob.name().into(),
                reason: format!("must be a positive number, got {value}"),
            });
        }
        if let PowertrainSpec::ParallelHev(p) | PowertrainSpec::ParallelPhev(p) =
            &mut self.powertrain
        {
            let slot = match knob {
                Knob::EnginePowerKw => &mut p.engine.power_kw,
                Knob::EngineMassKg => &mut p.engine.mass_kg,
                Knob::MotorPowerKw => match &mut p.machine {
                    Some(m) => {
                        m.power_kw = value;
                        return Ok(());
                    }
                    None => &mut p.motor_power_kw,
                },
                _ if p.battery.is_some() => {
                    return Err(Error::Spec {
                        file,
                        field: knob.name().into(),
                        reason: "the battery is given in full (`[powertrain.battery]`)".into(),
                    })
                }
                Knob::BatteryEnergyKwh => &mut p.battery_energy_kwh,
                Knob::BatteryPowerKw => &mut p.battery_power_kw,
                Knob::BatteryMassKg => &mut p.battery_mass_kg,
                Knob::BatteryCostUsd => &mut p.battery_cost_usd,
            };
            *slot = Some(value);
            return Ok(());
        }
        if let PowertrainSpec::Bev(b) = &mut self.powertrain {
            let slot = match knob {
                Knob::MotorPowerKw => match &mut b.machine {
                    Some(m) => {
                        m.power_kw = value;
                        return Ok(());
                    }
                    None => &mut b.motor_power_kw,
                },
                Knob::EnginePowerKw | Knob::EngineMassKg => {
                    return Err(Error::Spec {
                        file,
                        field: knob.name().into(),
                        reason: "a BEV has no engine".into(),
                    })
                }
                _ if b.battery.is_some() => {
                    return Err(Error::Spec {
                        file,
                        field: knob.name().into(),
                        reason: "the battery is given in full (`[powertrain.battery]`)".into(),
                    })
                }
                Knob::BatteryEnergyKwh => &mut b.battery_energy_kwh,
                Knob::BatteryPowerKw => &mut b.battery_power_kw,
                Knob::BatteryMassKg => &mut b.battery_mass_kg,
                Knob::BatteryCostUsd => &mut b.battery_cost_usd,
            };
            *slot = Some(value);
            return Ok(());
        }
        match knob {
            Knob::EnginePowerKw => self.engine_mut()?.power_kw = Some(value),
            Knob::EngineMassKg => self.engine_mut()?.mass_kg = Some(value),
            Knob::MotorPowerKw
            | Knob::BatteryEnergyKwh
            | Knob::BatteryPowerKw
            | Knob::BatteryMassKg
            | Knob::BatteryCostUsd => {
                return Err(Error::Spec {
                    file,
                    field: knob.name().into(),
                    reason: format!(
                        "powertrain kind `{}` has no component for it",
                        self.powertrain.kind()
                    ),
                })
            }
        }
        Ok(())
    }

    /// The transmission, where the powertrain has one.
    pub fn transmission(&self) -> Option<&TransmissionSpec> {
        self.powertrain.transmission()
    }

    /// Reads and parses a file.
    pub fn from_path(path: &Path) -> Result<Self> {
        let text = crate::input::read_text(path)?;
        Self::from_toml_str(&path.display().to_string(), &text)
    }

    /// Checks the values, naming the first bad field.
    pub fn validate(&self, file: &str) -> Result<()> {
        let bad = |field: &str, reason: String| {
            Err(Error::Spec {
                file: file.into(),
                field: field.into(),
                reason,
            })
        };
        let positive = |field: &str, v: Option<f64>, lo: f64, hi: f64| -> Result<()> {
            match v {
                Some(x) if !(x.is_finite() && x >= lo && x <= hi) => bad(
                    field,
                    format!("{x} is outside the valid range [{lo}, {hi}]"),
                ),
                _ => Ok(()),
            }
        };
        if self.performance.is_some() && self.class.is_none() {
            return bad("performance", "needs `class` as well".into());
        }
        self.powertrain.validate(file, self.layout)?;
        let b = &self.body;
        for (f, v) in [
            ("body.body_kg", b.body_kg),
            ("body.chassis_kg", b.chassis_kg),
            ("body.interior_kg", b.interior_kg),
            ("body.safety_kg", b.safety_kg),
            ("body.thermal_kg", b.thermal_kg),
            ("body.brakes_kg", b.brakes_kg),
            ("body.steering_kg", b.steering_kg),
            ("body.electrical_kg", b.electrical_kg),
            ("body.test_load_kg", b.test_load_kg),
        ] {
            positive(f, v, 0.0, 5000.0)?;
        }
        positive("body.other_kg", b.other_kg, -2000.0, 5000.0)?;
        let r = &self.road_load;
        positive("road_load.cd", r.cd, 0.05, 1.5)?;
        positive("road_load.frontal_area_m2", r.frontal_area_m2, 0.5, 10.0)?;
        positive("road_load.rr_c1", r.rr_c1, 0.0, 0.05)?;
        positive("road_load.rr_c2_s_per_m", r.rr_c2_s_per_m, 0.0, 0.01)?;
        let coast = [r.a_lbf, r.b_lbf_per_mph, r.c_lbf_per_mph2, r.etw_lb];
        let n_coast = coast.iter().filter(|c| c.is_some()).count();
        if n_coast != 0 {
            if n_coast != 4 {
                return bad(
                    "road_load",
                    "coastdown input needs all of a_lbf, b_lbf_per_mph, c_lbf_per_mph2, etw_lb"
                        .into(),
                );
            }
            if r.cd.is_some()
                || r.frontal_area_m2.is_some()
                || r.rr_c1.is_some()
                || r.rr_c2_s_per_m.is_some()
            {
                return bad(
                    "road_load",
                    "coastdown coefficients already hold drag and rolling resistance: do not give cd, frontal_area_m2 or rr_* with them".into(),
                );
            }
            positive("road_load.a_lbf", r.a_lbf, 1.0, 500.0)?;
            positive("road_load.b_lbf_per_mph", r.b_lbf_per_mph, -5.0, 10.0)?;
            positive("road_load.c_lbf_per_mph2", r.c_lbf_per_mph2, 0.001, 1.0)?;
            positive("road_load.etw_lb", r.etw_lb, 1000.0, 20000.0)?;
        } else if self.class.is_none() && (r.cd.is_none() || r.frontal_area_m2.is_none()) {
            return bad(
                "road_load",
                "give cd and frontal_area_m2, the coastdown coefficients, or a `class`".into(),
            );
        }
        for (f, v, kind) in [
            (
                "levels.mass_reduction",
                &self.levels.mass_reduction,
                LevelKind::MassReduction,
            ),
            ("levels.aero", &self.levels.aero, LevelKind::Aero),
            ("levels.rolling", &self.levels.rolling, LevelKind::Rolling),
        ] {
            if let Some(name) = v {
                let level: Level = name.parse().map_err(|e: Error| Error::Spec {
                    file: file.into(),
                    field: f.into(),
                    reason: e.to_string(),
                })?;
                if level.kind != kind {
                    return bad(f, format!("`{name}` is not a {} level", kind.prefix()));
                }
                if n_coast != 0 {
                    return bad(f, "technology levels apply to the glider, cd and rolling coefficients, not to coastdown coefficients and an ETW".into());
                }
            }
        }
        positive("wheel.radius_m", self.wheel.radius_m, 0.15, 0.8)?;
        positive("wheel.inertia_kgm2", self.wheel.inertia_kgm2, 0.0, 50.0)?;
        positive(
            "accessories.power_w",
            self.accessories.power_w,
            0.0,
            10000.0,
        )?;
        positive(
            "targets.zero_to_sixty_s",
            self.targets.zero_to_sixty_s,
            2.0,
            40.0,
        )?;
        positive(
            "targets.fifty_to_eighty_s",
            self.targets.fifty_to_eighty_s,
            2.0,
            40.0,
        )?;
        if self.class.is_none() {
            let final_drive = self.layout.field("transmission.final_drive");
            for (f, missing) in [
                ("wheel.radius_m", self.wheel.radius_m.is_none()),
                (
                    final_drive.as_str(),
                    self.powertrain
                        .transmission()
                        .is_some_and(|t| t.final_drive.is_none()),
                ),
            ] {
                if missing {
                    return bad(f, "required when no `class` gives a default".into());
                }
            }
        }
        Ok(())
    }
}

/// Turns a TOML error into a spec error naming the line and, where the parser says it, the field.
fn toml_error(file: &str, text: &str, e: &toml::de::Error) -> Error {
    let line = e
        .span()
        .map(|s| text[..s.start.min(text.len())].lines().count().max(1));
    let msg = e.message().to_string();
    // A value the parser refuses (an unknown variant such as `fuel = "e85"`): the key on its line.
    let key_at_span = || {
        let s = e.span()?;
        let start = text[..s.start.min(text.len())]
            .rfind('\n')
            .map_or(0, |i| i + 1);
        let (key, _) = text[start..].split_once('=')?;
        Some(key.trim())
            .filter(|k| !k.is_empty() && !k.contains('\n'))
            .map(|k| crate::input::excerpt(k, 40))
    };
    let field = msg
        .split('`')
        .nth(1)
        .filter(|_| msg.starts_with("unknown field") || msg.starts_with("missing field"))
        .map(str::to_string)
        .or_else(|| {
            msg.starts_with("unknown variant")
                .then(key_at_span)
                .flatten()
        })
        .unwrap_or_else(|| "(syntax)".to_string());
    Error::Spec {
        file: file.into(),
        field,
        reason: match line {
            Some(l) => format!("line {l}: {msg}"),
            None => msg,
        },
    }
}
