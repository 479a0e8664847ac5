//! From a [`VehicleSpec`] to a runnable [`Vehicle`]: resolve catalog names and class defaults,
//! generate (or load) and scale the engine map, build the gearbox loss tables, the torque converter
//! and the shift maps, and add up the masses (report "Vehicle Component Weight Selection").
//!
//! Technology levels: mass reduction scales every glider system but the safety systems, drag
//! reduction scales Cd, rolling-resistance reduction scales both rolling coefficients.
//!
//! Engine mass follows the report's regressions on peak power (gasoline NA
//! `0.494526·P + 58.7248`, turbo `0.494828·P + 50.1853`, diesel `1.04559·P + 95.2388`, kg with P
//! in kW). Vehicles with a torque converter carry 12 kg for it (a typical automatic's converter;
//! Tables 62-63 list gearbox and final drive only). The gearbox loss rules are normalised to a rated
//! input torque of 1.5 × the engine's peak torque (a box is rated above the engine it serves).

use std::path::Path;

use super::powertrain_spec::{parallel_machine_context, parallel_machine_params, ParallelSpec};
use super::spec::{PowertrainSpec, VehicleSpec};
use super::{MassBreakdown, Targets, Vehicle};
use crate::catalog::accessory_loads::electrified_accessory_load_w;
use crate::catalog::batpac::{ClassGroup, MicroHevBattery, PackDesign};
use crate::catalog::classes::{lugging_speed_radps, ClassData, Performance, VehicleClass};
use crate::catalog::electrification::{ElectrifiedPowertrain, Motor};
use crate::catalog::levels::{Fleet, LevelEffect};
use crate::catalog::{engines, transmissions};
use crate::components::accessories::Accessories;
use crate::components::battery::Battery;
use crate::components::chassis::{Chassis, RoadLoad};
use crate::components::electric_machine::{CatalogContext, ElectricMachine};
use crate::components::engine_map::{geometry, EngineDesign, EngineMap, FuelKind};
use crate::components::final_drive::FinalDrive;
use crate::components::gearbox::{Gearbox, GearboxKind};
use crate::components::gearbox_loss::{AuLevel, CvtKind};
use crate::components::torque_converter::{ConverterFamily, TorqueConverter};
use crate::components::wheel::Wheel;
use crate::control::driver::Driver;
use crate::control::shift_controller::{ShiftController, ShiftControllerParams};
use crate::control::shift_map::{coastdown_light_load_w, Driveline};
use crate::error::{Error, Result};
use crate::powertrain::{Body, Conventional, Micro, MildBisg, Parallel, Powertrain};
use crate::procedures::cold_start::ColdStartRule;
use crate::units::{mph_to_mps, KG_PER_LB};

/// Mass of a torque converter (kg).
const TORQUE_CONVERTER_KG: f64 = 12.0;
/// The BISG mild hybrids' 48 V pack (report "Mild Hybrid BISG": 0.403 kWh total energy, 7.69 kW).
pub const BISG_PACK_ENERGY_KWH: f64 = 0.403;
/// Its power (kW).
pub const BISG_PACK_POWER_KW: f64 = 7.69;

/// EPA test load above curb: 300 lb.
const TEST_LOAD_KG: f64 = 300.0 * KG_PER_LB;

/// Engine mass (kg) from peak power by the report's regressions.
pub fn engine_mass_kg(peak_power_kw: f64, fuel: FuelKind, turbo: bool) -> f64 {
    match (fuel, turbo) {
        (FuelKind::Diesel, _) => 1.04559 * peak_power_kw + 95.2388,
        (FuelKind::Gasoline, true) => 0.494828 * peak_power_kw + 50.1853,
        (FuelKind::Gasoline, false) => 0.494526 * peak_power_kw + 58.7248,
    }
}

/// GVWR (kg) from curb mass (kg): 1.224 × curb + 279.59.
pub fn gvwr_kg(curb_kg: f64) -> f64 {
    1.224 * curb_kg + 279.59
}

/// The map of a catalog engine in a vehicle: the catalog map itself at its reference power and
/// geometry, otherwise the technology generated again at the vehicle's displacement and cylinders
/// (given, or by the report's Table 75 rule from the power), rated at `power_kw`
/// (`engine_map::geometry`).
fn catalog_engine_map(
    name: &str,
    power_kw: Option<f64>,
    displacement_l: Option<f64>,
    cylinders: Option<u32>,
) -> Result<EngineMap> {
    let Some(design) = EngineDesign::preset(name.trim()) else {
        return engines::map(name);
    };
    if power_kw.is_none() && displacement_l.is_none() {
        return engines::map(name);
    }
    let p_kw = power_kw.unwrap_or(design.peak_power_kw);
    let (d_l, cyl) = match displacement_l {
        Some(d) => (
            d,
            cylinders.unwrap_or_else(|| geometry::table75_cylinders(&design, d)),
        ),
        None => geometry::rulemaking_geometry(&design, p_kw),
    };
    geometry::at_geometry(&design, p_kw, d_l, cyl)
}

/// Builds a vehicle. `base_dir` resolves relative file names in the spec (the vehicle file's folder).
pub fn build(spec: &VehicleSpec, base_dir: &Path) -> Result<Vehicle> {
    let class = class_data(spec)?;
    if let PowertrainSpec::Bev(b) = &spec.powertrain {
        return super::build_bev::build_bev(spec, b, class.as_ref());
    }
    let field = |f: &str, reason: String| Error::Spec {
        file: "vehicle".into(),
        field: f.into(),
        reason,
    };

    // The components of the powertrain (conventional: engine, transmission, final drive).
    let Some((e, t)) = spec.powertrain.driveline() else {
        return Err(field(
            "powertrain",
            format!(
                "kind `{}` has no engine and transmission",
                spec.powertrain.kind()
            ),
        ));
    };

    // Engine.
    let map = if let Some(name) = &e.catalog {
        catalog_engine_map(name, e.power_kw, e.displacement_l, e.cylinders)?
    } else {
        let mut map = if let Some(d) = &e.design {
            EngineMap::generate(d)?
        } else if let Some(p) = &e.map_csv {
            EngineMap::from_csv_path(&base_dir.join(p))?
        } else {
            return Err(field("engine", "no engine source".into()));
        };
        if let Some(p) = e.power_kw {
            map = map.scaled_to_power(p * 1000.0)?;
        }
        map
    };
    let turbo = map.turbo;
    let fuel = map.fuel;
    let (engine, test_fuel, map_key) = super::parts::engine_on(map, spec.fuel)?;
    let engine_key = (map_key, spec.fuel);
    let engine_kg = e
        .mass_kg
        .unwrap_or_else(|| engine_mass_kg(engine.peak_power_w / 1000.0, fuel, turbo));

    // Transmission.
    let (tname, kind, ratios, fd_key, mass_key) = if let Some(name) = &t.catalog {
        let d = transmissions::get(name)?;
        let ratios = t.ratios.clone().unwrap_or(d.ratios);
        (
            d.name.to_string(),
            d.kind,
            ratios,
            Some(d.final_drive_key),
            Some(d.mass_key),
        )
    } else {
        let kind_s = t.kind.as_deref().unwrap_or("automatic");
        let level = t.level.as_deref();
        let kind = match kind_s {
            "automatic" => GearboxKind::Automatic(match level {
                Some("au+") => AuLevel::AuPlus,
                Some("au++") => AuLevel::AuPlusPlus,
                _ => AuLevel::Au,
            }),
            "dct" => GearboxKind::Dct,
            "manual" => GearboxKind::Manual,
            _ => GearboxKind::Cvt(if level == Some("cvt+") {
                CvtKind::CvtPlus
            } else {
                CvtKind::Cvt
            }),
        };
        (
            kind_s.to_string(),
            kind,
            t.ratios.clone().unwrap_or_default(),
            None,
            None,
        )
    };
    let final_drive_ratio = match (t.final_drive, &class, fd_key) {
        (Some(r), _, _) => r,
        (None, Some(c), Some(k)) => c.final_drive_ratio(k, turbo)?,
        _ => {
            return Err(field(
                "transmission.final_drive",
                "required for a custom transmission".into(),
            ))
        }
    };
    let rated = 1.5 * engine.peak_torque_nm;
    let gearbox = Gearbox::new(&tname, kind, ratios, rated, final_drive_ratio)?;
    let mut final_drive = FinalDrive::new(final_drive_ratio)?;
    let tc_kg = if kind.has_torque_converter() {
        TORQUE_CONVERTER_KG
    } else {
        0.0
    };
    let gearbox_kg = match (t.mass_kg, &class, mass_key) {
        (Some(m), _, _) => m,
        (None, Some(c), Some(k)) => c.gearbox_mass_kg(k)?,
        _ => 0.0,
    };
    let fd_kg = match (t.final_drive_mass_kg, &class, mass_key) {
        (Some(m), _, _) => m,
        (None, Some(c), Some(k)) => c.final_drive_mass_kg(k)?,
        _ => 0.0,
    };

    let levels = Levels::of(spec)?;
    let glider_kg = glider_kg(spec, class.as_ref(), levels.mass_reduction);
    // A micro-HEV's 12 V battery (Tables 23-24; the gasoline column unless the engine burns
    // diesel); without a class, the midsize base vehicle's.
    let micro_battery = if matches!(spec.powertrain, PowertrainSpec::Micro(_)) {
        let (c, p) = class.map_or((VehicleClass::Midsize, Performance::Base), |c| {
            (c.class, c.performance)
        });
        let b = MicroHevBattery::get(c, p)?;
        let kg = if fuel == FuelKind::Diesel {
            b.mass_diesel_kg
        } else {
            b.mass_gasoline_kg
        };
        Some((kg, b.cost_usd))
    } else {
        None
    };
    // A BISG mild hybrid's 48 V pack (by default the report's 0.403 kWh, 7.69 kW, Table 25
    // look-up) and its belt machine (by default Table 68 EM1 at 10 kW).
    let bisg = match &spec.powertrain {
        PowertrainSpec::Bisg(b) => {
            let battery = match &b.battery {
                Some(p) => Battery::new(p.clone())?,
                None => {
                    let group =
                        ClassGroup::of_class(class.map_or(VehicleClass::Midsize, |c| c.class));
                    Battery::from_catalog(
                        PackDesign::MildBisg,
                        group,
                        BISG_PACK_ENERGY_KWH * 3.6e6,
                        BISG_PACK_POWER_KW * 1000.0,
                    )?
                }
            };
            let context = CatalogContext {
                fleet: Fleet::LightDuty,
                powertrain: ElectrifiedPowertrain::MildBisg,
                motor: Motor::Motor1,
            };
            let machine = match &b.machine {
                Some(p) => ElectricMachine::from_params(p, Some(context))?,
                None => ElectricMachine::from_catalog(
                    context.fleet,
                    context.powertrain,
                    context.motor,
                    None,
                )?,
            };
            Some((battery, machine))
        }
        _ => None,
    };
    // A parallel hybrid's machine (Table 68's EM2 at its sized power, Table 69) and its BatPaC
    // pack: full HEV (Tables 17, 26-27), PHEV20 or PHEV50 (Tables 18-19, 28-31).
    let parallel = match &spec.powertrain {
        PowertrainSpec::ParallelHev(p) => Some(parallel_parts(p, false, class.as_ref())?),
        PowertrainSpec::ParallelPhev(p) => Some(parallel_parts(p, true, class.as_ref())?),
        _ => None,
    };
    let battery_kg = micro_battery.map_or(0.0, |b| b.0)
        + bisg.as_ref().map_or(0.0, |b| b.0.mass_kg())
        + parallel
            .as_ref()
            .map_or(0.0, |p| p.battery.mass_kg() + p.machine.mass_kg);
    let curb_kg = glider_kg + engine_kg + gearbox_kg + tc_kg + fd_kg + battery_kg;
    let (chassis, wheel) = chassis_and_wheel(spec, class.as_ref(), &levels, glider_kg, curb_kg)?;
    final_drive.spin_in_road_load = chassis.road_load.is_coastdown();
    let test_kg = chassis.mass_kg;
    let radius = wheel.radius_m;
    let accessories = accessories(spec, class.as_ref(), spec.powertrain.electrified())?;

    // Controls.
    let n = gearbox.n_gears();
    let lug = lugging_speed_radps(n, turbo)?;
    let shift_map = super::parts::shift_map(
        &engine,
        &engine_key,
        Driveline {
            ratios: if kind.is_cvt() {
                &[1.0]
            } else {
                &gearbox.ratios
            },
            final_drive: final_drive_ratio,
            wheel_radius_m: radius,
            lugging_radps: lug,
            light_load_power_w: match chassis.road_load {
                RoadLoad::Coastdown {
                    a_n,
                    b_n_per_mps,
                    c_n_per_mps2,
                } => Some(coastdown_light_load_w(a_n, b_n_per_mps, c_n_per_mps2)),
                RoadLoad::Physical { .. } => None,
            },
        },
    )?;
    let shift_map = if kind == GearboxKind::Manual {
        shift_map.with_recommended_upshifts()
    } else {
        shift_map
    };
    let shift = ShiftController {
        map: shift_map,
        ratios: gearbox.ratios.clone(),
        params: ShiftControllerParams::for_gears(n),
    };
    let converter = if kind.has_torque_converter() {
        Some(TorqueConverter::new(
            ConverterFamily::LightDuty,
            engine.peak_torque_nm,
        )?)
    } else {
        None
    };
    let conv = Conventional::new(engine, converter, gearbox, final_drive, shift)?;

    let targets = targets(spec, class.as_ref());

    // A vehicle given by its coastdown curve (a measured vehicle) takes the cold start per unit of
    // displacement; one built from its class keeps the report's Table 72 (`procedures::cold_start`).
    let cold_start = if chassis.road_load.is_coastdown() {
        ColdStartRule::PerDisplacement {
            displacement_m3: conv.engine.map.displacement_m3,
            lhv_j_per_kg: conv.engine.lhv_j_per_kg,
        }
    } else {
        ColdStartRule::Table72
    };
    let name = spec.name.clone().unwrap_or_else(|| match &class {
        Some(c) => format!(
            "{}/{}/{}/{}",
            c.class,
            c.performance,
            e.catalog.as_deref().unwrap_or("engine"),
            tname
        ),
        None => "vehicle".to_string(),
    });
    Ok(Vehicle {
        name,
        body: Body {
            chassis,
            wheel,
            accessories,
        },
        powertrain: match (micro_battery, bisg) {
            _ if parallel.is_some() => {
                let p = parallel.expect("checked");
                Powertrain::Parallel(Box::new(Parallel::new(
                    conv, p.machine, p.battery, p.rating, p.plug_in,
                )?))
            }
            (Some((kg, usd)), _) => {
                let starter = ElectricMachine::from_catalog(
                    Fleet::LightDuty,
                    ElectrifiedPowertrain::Micro,
                    Motor::Motor1,
                    None,
                )?;
                Powertrain::Micro(Box::new(Micro::new(conv, starter, kg, usd)?))
            }
            (None, Some((battery, machine))) => {
                Powertrain::MildBisg(Box::new(MildBisg::new(conv, machine, battery)?))
            }
            (None, None) => Powertrain::Conventional(Box::new(conv)),
        },
        driver: Driver::default(),
        cold_start,
        turbo,
        co2_per_kg_fuel: test_fuel.co2_per_kg(),
        masses: MassBreakdown {
            glider_kg,
            engine_kg,
            transmission_kg: gearbox_kg + tc_kg,
            final_drive_kg: fd_kg,
            curb_kg,
            test_kg,
            gvwr_kg: gvwr_kg(curb_kg),
        },
        targets,
    })
}

/// The class's catalog data, where the file names a class.
fn class_data(spec: &VehicleSpec) -> Result<Option<ClassData>> {
    match (spec.class, spec.performance) {
        (Some(c), p) => Ok(Some(ClassData::get(c, p.unwrap_or(Performance::Base))?)),
        (None, _) => Ok(None),
    }
}

/// The technology levels' reductions (fractions): mass, drag, rolling resistance.
pub(super) struct Levels {
    pub mass_reduction: f64,
    pub aero: f64,
    pub rolling: f64,
}

impl Levels {
    pub(super) fn of(spec: &VehicleSpec) -> Result<Self> {
        let level = |name: &Option<String>| -> Result<f64> {
            match name {
                Some(n) => Ok(LevelEffect::get(n.parse()?, Fleet::LightDuty)?.reduction),
                None => Ok(0.0),
            }
        };
        Ok(Self {
            mass_reduction: level(&spec.levels.mass_reduction)?,
            aero: level(&spec.levels.aero)?,
            rolling: level(&spec.levels.rolling)?,
        })
    }
}

/// The glider's mass (kg): the file's systems or the class's (Tables 47-54); mass reduction `mr`
/// lightens every glider system but the safety systems.
pub(super) fn glider_kg(spec: &VehicleSpec, class: Option<&ClassData>, mr: f64) -> f64 {
    let b = &spec.body;
    let g = class.map(|c| c.glider);
    let pick = |v: Option<f64>, d: Option<f64>| v.or(d).unwrap_or(0.0);
    let lightened = pick(b.body_kg, g.map(|g| g.body_kg))
        + pick(b.chassis_kg, g.map(|g| g.chassis_kg))
        + pick(b.interior_kg, g.map(|g| g.interior_kg))
        + pick(b.thermal_kg, g.map(|g| g.thermal_kg))
        + pick(b.brakes_kg, g.map(|g| g.brakes_kg))
        + pick(b.steering_kg, g.map(|g| g.steering_kg))
        + pick(b.electrical_kg, g.map(|g| g.electrical_kg))
        + b.other_kg.unwrap_or(0.0);
    lightened * (1.0 - mr) + pick(b.safety_kg, g.map(|g| g.safety_kg))
}

/// The chassis (road load and test mass: curb plus the test load, or the file's ETW with its
/// coastdown curve) and the wheel, with the drag and rolling levels applied.
pub(super) fn chassis_and_wheel(
    spec: &VehicleSpec,
    class: Option<&ClassData>,
    levels: &Levels,
    glider_kg: f64,
    curb_kg: f64,
) -> Result<(Chassis, Wheel)> {
    let field = |f: &str, reason: String| Error::Spec {
        file: "vehicle".into(),
        field: f.into(),
        reason,
    };
    let (aero, roll) = (levels.aero, levels.rolling);
    let b = &spec.body;
    let r = &spec.road_load;
    let (road_load, test_kg) = if let (Some(a), Some(bb), Some(c), Some(etw)) =
        (r.a_lbf, r.b_lbf_per_mph, r.c_lbf_per_mph2, r.etw_lb)
    {
        (RoadLoad::from_coastdown_lbf(a, bb, c), etw * KG_PER_LB)
    } else {
        if glider_kg <= 0.0 {
            return Err(field("body", "give the glider masses or a `class`".into()));
        }
        let cd = r.cd.or(class.map(|c| c.cd)).unwrap_or(0.3) * (1.0 - aero);
        let area = r
            .frontal_area_m2
            .or(class.map(|c| c.frontal_area_m2))
            .unwrap_or(2.3);
        (
            RoadLoad::Physical {
                cd,
                frontal_area_m2: area,
            },
            curb_kg + b.test_load_kg.unwrap_or(TEST_LOAD_KG),
        )
    };
    let chassis = Chassis {
        mass_kg: test_kg,
        road_load,
    };
    chassis.validate()?;
    let radius = spec
        .wheel
        .radius_m
        .or(class.map(|c| c.wheel_radius_m))
        .ok_or_else(|| {
            field(
                "wheel.radius_m",
                "required when no `class` gives a default".into(),
            )
        })?;
    let inertia = spec
        .wheel
        .inertia_kgm2
        .unwrap_or_else(|| Wheel::default_inertia_kgm2(radius));
    let wheel = Wheel {
        radius_m: radius,
        rr_c1: r.rr_c1.unwrap_or(Wheel::REPORT_RR_C1) * (1.0 - roll),
        rr_c2_s_per_m: r.rr_c2_s_per_m.unwrap_or(Wheel::REPORT_RR_C2) * (1.0 - roll),
        inertia_kgm2: inertia,
        driven_inertia_kgm2: 0.5 * inertia,
        max_brake_torque_nm: Wheel::MAX_BRAKE_TORQUE_NM,
        traction_coefficient: Wheel::TRACTION_COEFFICIENT,
    };
    wheel.validate()?;
    Ok((chassis, wheel))
}

/// The accessory load on the bus: the file's, or Table 71's column for the powertrain (the HEV
/// column for micro, mild and parallel hybrids, the PHEV column for plug-ins, the BEV column for
/// BEVs, the conventional column otherwise).
pub(super) fn accessories(
    spec: &VehicleSpec,
    class: Option<&ClassData>,
    electrified: Option<ElectrifiedPowertrain>,
) -> Result<Accessories> {
    let class_accessory_w = match (class, electrified) {
        (Some(c), Some(p)) => Some(electrified_accessory_load_w(c.class, c.performance, p)?),
        (Some(c), None) => Some(c.accessory_conventional_w),
        (None, _) => None,
    };
    let accessories = Accessories {
        power_w: spec
            .accessories
            .power_w
            .or(class_accessory_w)
            .unwrap_or(250.0),
    };
    accessories.validate()?;
    Ok(accessories)
}

/// The sizing targets: the file's, or the class's (Table 73), with the report's gradeability (6 %
/// at 65 mph), top speed and payload.
pub(super) fn targets(spec: &VehicleSpec, class: Option<&ClassData>) -> Option<Targets> {
    match (
        spec.targets.zero_to_sixty_s,
        spec.targets.fifty_to_eighty_s,
        class,
    ) {
        (a, b, Some(c)) => Some((a.unwrap_or(c.target_0_60_s), b.unwrap_or(c.target_50_80_s))),
        (Some(a), Some(b), None) => Some((a, b)),
        _ => None,
    }
    .map(|(a, b)| Targets {
        zero_to_sixty_s: a,
        fifty_to_eighty_s: b,
        grade_speed_mps: mph_to_mps(65.0),
        grade: 0.06,
        min_top_speed_mps: class.map(|c| mph_to_mps(c.min_top_speed_mph)),
        payload_kg: class.map_or(0.0, |c| c.payload_kg),
    })
}

/// A traction pack: the one given in full (its energy and its power at mid-window read back), or
/// the BatPaC pack of `design` for the class group at the sized energy (kWh) and power (kW), the
/// look-up's mass and cost replaced by the file's where it gives them. Returns the pack and its
/// rated energy and power.
pub(super) fn traction_pack(
    given: Option<&crate::components::battery::BatteryParams>,
    (design, group): (PackDesign, ClassGroup),
    (energy_kwh, power_kw): (f64, f64),
    (mass_kg, cost_usd): (Option<f64>, Option<f64>),
) -> Result<(Battery, f64, f64)> {
    if let Some(b) = given {
        let battery = Battery::new(b.clone())?;
        let (lo, hi) = battery.soc_window();
        let mid = crate::components::battery::BatteryState::at_rest(0.5 * (lo + hi));
        let power = battery.max_discharge_power_w(&mid);
        let energy = battery.total_energy_j();
        return Ok((battery, energy / 3.6e6, power / 1000.0));
    }
    let mut params = crate::components::battery::BatteryParams::from_catalog(
        design,
        group,
        energy_kwh * 3.6e6,
        power_kw * 1000.0,
    )?;
    if let Some(kg) = mass_kg {
        params.mass_kg = kg;
    }
    if let Some(usd) = cost_usd {
        params.cost_usd = usd;
    }
    Ok((Battery::new(params)?, energy_kwh, power_kw))
}

/// A parallel hybrid's machine and battery, built from its file.
struct ParallelParts {
    machine: std::sync::Arc<ElectricMachine>,
    battery: Battery,
    rating: crate::powertrain::Rating,
    plug_in: bool,
}

/// The machine and the BatPaC pack of a parallel hybrid (its class's group; the midsize's without
/// a class), the look-up's mass and cost replaced by the file's where it gives them.
fn parallel_parts(
    p: &ParallelSpec,
    plug_in: bool,
    class: Option<&ClassData>,
) -> Result<ParallelParts> {
    let d = p.defaults();
    let machine = ElectricMachine::from_params(
        &parallel_machine_params(p, plug_in, d.motor_power_kw)?,
        Some(parallel_machine_context(plug_in)),
    )?;
    let design = match p.aer_mi {
        None => PackDesign::FullHev,
        Some(20) => PackDesign::Phev20,
        Some(_) => PackDesign::Phev50,
    };
    let group = ClassGroup::of_class(class.map_or(VehicleClass::Midsize, |c| c.class));
    let (battery, battery_energy_kwh, battery_power_kw) = traction_pack(
        p.battery.as_ref(),
        (design, group),
        (d.battery_energy_kwh, d.battery_power_kw),
        (p.battery_mass_kg, p.battery_cost_usd),
    )?;
    Ok(ParallelParts {
        machine,
        rating: crate::powertrain::Rating {
            motor_power_kw: match &p.machine {
                Some(m) => m.power_kw,
                None => d.motor_power_kw,
            },
            battery_energy_kwh,
            battery_power_kw,
        },
        battery,
        plug_in,
    })
}
