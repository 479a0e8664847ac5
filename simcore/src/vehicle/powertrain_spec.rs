//! The powertrain of a vehicle file: a tagged section, `[powertrain] kind = "..."`, holding the
//! components that kind needs, so that each powertrain brings its own components (a battery-electric
//! vehicle has no engine) and the rest of the file stays the same for all.
//!
//! ```toml
//! [powertrain]
//! kind = "conventional"
//!
//! [powertrain.engine]
//! catalog = "eng01"
//!
//! [powertrain.transmission]
//! catalog = "6AU"
//! ```
//!
//! A file without `[powertrain]` whose `[engine]` and `[transmission]` stand at the top level is a
//! conventional vehicle, read as if they were under `[powertrain]`; its errors name the fields as
//! that file writes them (`engine.power_kw` there, `powertrain.engine.power_kw` in the tagged form).

use serde::{Deserialize, Serialize};

use super::bev_spec::{check_bev, BevSpec};
use super::spec::{EngineSpec, TransmissionSpec};
use crate::catalog::electrification::{ElectrifiedPowertrain, Fleet, Motor};
use crate::components::battery::BatteryParams;
use crate::components::electric_machine::{CatalogContext, ElectricMachineParams};
use crate::error::{Error, Result};

/// The powertrain and its components.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PowertrainSpec {
    /// Engine, (automatic, dual-clutch, manual or continuously variable) transmission and final
    /// drive.
    Conventional(ConventionalSpec),
    /// A conventional powertrain with 12 V stop-start: the same components; the 5 kW starter
    /// machine and the 12 V battery come from the catalog (Tables 23-24, 68-70).
    Micro(ConventionalSpec),
    /// A conventional powertrain with a 48 V belt starter generator: the same components, and
    /// the belt machine and the 48 V battery (by default the catalog's: Tables 16, 25, 68-70).
    Bisg(Box<BisgSpec>),
    /// A pre-transmission parallel hybrid: the conventional components, one machine between the
    /// engine clutch and the start-up device, a full-HEV battery (report "Parallel HEV"; Tables
    /// 17, 26-27, 68-69).
    ParallelHev(Box<ParallelSpec>),
    /// A parallel plug-in hybrid, PHEV20 or PHEV50 (`aer_mi`; Tables 18-19, 28-31).
    ParallelPhev(Box<ParallelSpec>),
    /// A battery-electric vehicle, BEV150-400 (`range_mi`): one machine, a single reduction, a
    /// BatPaC BEV pack, no engine (Tables 20-22, 32-37, 57-58, 68-69).
    Bev(Box<BevSpec>),
}

/// The components of a parallel hybrid or plug-in hybrid. The machine and the battery are the
/// catalog's at the sized values (`motor_power_kw`, `battery_energy_kwh`, `battery_power_kw`, by
/// default [`ParallelSpec::defaults`]), or given in full (`[powertrain.machine]`,
/// `[powertrain.battery]`).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ParallelSpec {
    /// Engine.
    pub engine: EngineSpec,
    /// Transmission and final drive.
    pub transmission: TransmissionSpec,
    /// A plug-in's all-electric range design (mi): 20 or 50.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aer_mi: Option<u32>,
    /// Machine peak power (kW).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor_power_kw: Option<f64>,
    /// Battery total energy (kWh).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub battery_energy_kwh: Option<f64>,
    /// Battery rated power (kW).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub battery_power_kw: Option<f64>,
    /// Battery pack mass (kg) instead of the BatPaC look-up's (what a dependent inherits).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub battery_mass_kg: Option<f64>,
    /// Battery pack cost (USD) instead of the BatPaC look-up's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub battery_cost_usd: Option<f64>,
    /// The machine in full, instead of the catalog's EM2 at `motor_power_kw`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub machine: Option<ElectricMachineParams>,
    /// The battery in full, instead of the BatPaC pack.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub battery: Option<BatteryParams>,
}

/// A parallel powertrain's machine and battery before sizing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParallelDefaults {
    /// Machine peak power (kW).
    pub motor_power_kw: f64,
    /// Battery total energy (kWh).
    pub battery_energy_kwh: f64,
    /// Battery rated power (kW).
    pub battery_power_kw: f64,
}

impl ParallelSpec {
    /// The components of a catalog variant: this engine and transmission, every other value the
    /// catalog's (sized later).
    pub fn of_driveline(
        engine: EngineSpec,
        transmission: TransmissionSpec,
        aer_mi: Option<u32>,
    ) -> Self {
        Self {
            engine,
            transmission,
            aer_mi,
            motor_power_kw: None,
            battery_energy_kwh: None,
            battery_power_kw: None,
            battery_mass_kg: None,
            battery_cost_usd: None,
            machine: None,
            battery: None,
        }
    }

    /// The values of a file that gives none, where the sizing search starts: a hybrid's 30 kW
    /// machine (the Sonata EM2 of Table 68 at its own power; the report's range is 19-45 kW) on a
    /// 1.5 kWh, 35 kW pack; a PHEV20's 60 kW machine on an 8 kWh, 70 kW pack; a PHEV50's 90 kW
    /// machine on a 20 kWh, 100 kW pack (inside the BatPaC grids of Tables 26-31).
    pub fn defaults(&self) -> ParallelDefaults {
        let (m, e, p) = match self.aer_mi {
            None => (30.0, 1.5, 35.0),
            Some(20) => (60.0, 8.0, 70.0),
            Some(_) => (90.0, 20.0, 100.0),
        };
        ParallelDefaults {
            motor_power_kw: self.motor_power_kw.unwrap_or(m),
            battery_energy_kwh: self.battery_energy_kwh.unwrap_or(e),
            battery_power_kw: self.battery_power_kw.unwrap_or(p),
        }
    }
}

/// The components of a BISG mild hybrid.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BisgSpec {
    /// Engine.
    pub engine: EngineSpec,
    /// Transmission and final drive.
    pub transmission: TransmissionSpec,
    /// The belt machine; default the catalog's (Table 68 EM1 at the report's 10 kW).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub machine: Option<ElectricMachineParams>,
    /// The 48 V pack; default the report's (0.403 kWh, 7.69 kW, Tables 16 and 25).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub battery: Option<BatteryParams>,
}

/// The components of a conventional powertrain.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ConventionalSpec {
    /// Engine.
    pub engine: EngineSpec,
    /// Transmission and final drive.
    pub transmission: TransmissionSpec,
}

/// Where a file put its powertrain's components: the prefix of their fields in errors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Layout {
    /// Under `[powertrain]` (what cafesim writes).
    #[default]
    Tagged,
    /// `[engine]` and `[transmission]` at the top level (a conventional vehicle).
    TopLevel,
}

impl Layout {
    /// The dotted name of a powertrain field as the file writes it (`engine.power_kw` or
    /// `powertrain.engine.power_kw`).
    pub fn field(self, name: &str) -> String {
        match self {
            Layout::Tagged => format!("powertrain.{name}"),
            Layout::TopLevel => name.to_string(),
        }
    }
}

impl PowertrainSpec {
    /// A conventional powertrain of these components.
    pub fn conventional(engine: EngineSpec, transmission: TransmissionSpec) -> Self {
        PowertrainSpec::Conventional(ConventionalSpec {
            engine,
            transmission,
        })
    }

    /// The engine and transmission of a powertrain built on a conventional driveline.
    pub fn driveline(&self) -> Option<(&EngineSpec, &TransmissionSpec)> {
        self.engine().zip(self.transmission())
    }

    /// The kind, as the file names it.
    pub fn kind(&self) -> &'static str {
        match self {
            PowertrainSpec::Conventional(_) => "conventional",
            PowertrainSpec::Micro(_) => "micro",
            PowertrainSpec::Bisg(_) => "bisg",
            PowertrainSpec::ParallelHev(_) => "parallel_hev",
            PowertrainSpec::ParallelPhev(_) => "parallel_phev",
            PowertrainSpec::Bev(_) => "bev",
        }
    }

    /// The catalog's name of an electrified powertrain (its Table 71 column, its machine maps);
    /// `None` for a conventional one.
    pub fn electrified(&self) -> Option<ElectrifiedPowertrain> {
        match self {
            PowertrainSpec::Conventional(_) => None,
            PowertrainSpec::Micro(_) => Some(ElectrifiedPowertrain::Micro),
            PowertrainSpec::Bisg(_) => Some(ElectrifiedPowertrain::MildBisg),
            PowertrainSpec::ParallelHev(_) => Some(ElectrifiedPowertrain::ParallelHev),
            PowertrainSpec::ParallelPhev(_) => Some(ElectrifiedPowertrain::ParallelPhev),
            PowertrainSpec::Bev(_) => Some(ElectrifiedPowertrain::Bev),
        }
    }

    /// The engine, where the powertrain has one.
    pub fn engine(&self) -> Option<&EngineSpec> {
        match self {
            PowertrainSpec::Conventional(c) | PowertrainSpec::Micro(c) => Some(&c.engine),
            PowertrainSpec::Bisg(b) => Some(&b.engine),
            PowertrainSpec::ParallelHev(p) | PowertrainSpec::ParallelPhev(p) => Some(&p.engine),
            PowertrainSpec::Bev(_) => None,
        }
    }

    /// The engine, where the powertrain has one, to change (sizing, inheritance).
    pub fn engine_mut(&mut self) -> Option<&mut EngineSpec> {
        match self {
            PowertrainSpec::Conventional(c) | PowertrainSpec::Micro(c) => Some(&mut c.engine),
            PowertrainSpec::Bisg(b) => Some(&mut b.engine),
            PowertrainSpec::ParallelHev(p) | PowertrainSpec::ParallelPhev(p) => Some(&mut p.engine),
            PowertrainSpec::Bev(_) => None,
        }
    }

    /// The transmission, where the powertrain has one.
    pub fn transmission(&self) -> Option<&TransmissionSpec> {
        match self {
            PowertrainSpec::Conventional(c) | PowertrainSpec::Micro(c) => Some(&c.transmission),
            PowertrainSpec::Bisg(b) => Some(&b.transmission),
            PowertrainSpec::ParallelHev(p) | PowertrainSpec::ParallelPhev(p) => {
                Some(&p.transmission)
            }
            PowertrainSpec::Bev(_) => None,
        }
    }

    /// Checks the components, naming the first bad field as `layout` writes it.
    pub fn validate(&self, file: &str, layout: Layout) -> Result<()> {
        let f = Fields { file, layout };
        if let Some((e, t)) = self.driveline() {
            check_engine(e, f)?;
            check_transmission(t, f)?;
        }
        if let PowertrainSpec::Bisg(b) = self {
            if let Some(m) = &b.machine {
                let context = CatalogContext {
                    fleet: Fleet::LightDuty,
                    powertrain: ElectrifiedPowertrain::MildBisg,
                    motor: Motor::Motor1,
                };
                m.resolve(Some(context))
                    .and_then(|r| r.validate())
                    .map_err(|e| f.component("machine", e))?;
            }
            if let Some(p) = &b.battery {
                p.validate().map_err(|e| f.component("battery", e))?;
            }
        }
        match self {
            PowertrainSpec::ParallelHev(p) => check_parallel(p, false, f)?,
            PowertrainSpec::ParallelPhev(p) => check_parallel(p, true, f)?,
            PowertrainSpec::Bev(b) => check_bev(b, &|field, reason| f.bad(field, reason))?,
            _ => {}
        }
        Ok(())
    }
}

/// The file whose powertrain fields are checked, and how it names them.
#[derive(Clone, Copy)]
struct Fields<'a> {
    file: &'a str,
    layout: Layout,
}

impl Fields<'_> {
    /// A component's own parameter error, its field named as the file writes it
    /// (`powertrain.battery.cell_capacity_ah`).
    fn component(self, section: &str, e: Error) -> Error {
        match e {
            Error::Param { field, reason, .. } => self.bad(&format!("{section}.{field}"), reason),
            other => self.bad(section, other.to_string()),
        }
    }

    /// The error of a bad field.
    fn bad(self, field: &str, reason: impl Into<String>) -> Error {
        Error::Spec {
            file: self.file.into(),
            field: self.layout.field(field),
            reason: reason.into(),
        }
    }

    /// A value, when given, within `[lo, hi]`.
    fn within(self, field: &str, v: Option<f64>, lo: f64, hi: f64) -> Result<()> {
        match v {
            Some(x) if !(x.is_finite() && x >= lo && x <= hi) => Err(self.bad(
                field,
                format!("{x} is outside the valid range [{lo}, {hi}]"),
            )),
            _ => Ok(()),
        }
    }
}

fn check_parallel(p: &ParallelSpec, plug_in: bool, f: Fields<'_>) -> Result<()> {
    match (plug_in, p.aer_mi) {
        (true, None) => {
            return Err(f.bad(
                "aer_mi",
                "a parallel plug-in names its all-electric range design: 20 or 50",
            ))
        }
        (true, Some(r)) if r != 20 && r != 50 => {
            return Err(f.bad(
                "aer_mi",
                format!("{r} is not a design of the report's tree (20 or 50)"),
            ))
        }
        (false, Some(_)) => {
            return Err(f.bad(
                "aer_mi",
                "applies to a plug-in (`kind = \"parallel_phev\"`)",
            ))
        }
        _ => {}
    }
    f.within("motor_power_kw", p.motor_power_kw, 5.0, 500.0)?;
    f.within("battery_energy_kwh", p.battery_energy_kwh, 0.1, 200.0)?;
    f.within("battery_power_kw", p.battery_power_kw, 1.0, 1000.0)?;
    f.within("battery_mass_kg", p.battery_mass_kg, 1.0, 2000.0)?;
    f.within("battery_cost_usd", p.battery_cost_usd, 1.0, 1e6)?;
    if let Some(m) = &p.machine {
        if p.motor_power_kw.is_some() {
            return Err(f.bad(
                "motor_power_kw",
                "give it or `[powertrain.machine]` (with its own `power_kw`), not both",
            ));
        }
        parallel_machine_params(p, plug_in, m.power_kw)
            .and_then(|m| m.resolve(Some(parallel_machine_context(plug_in))))
            .and_then(|r| r.validate())
            .map_err(|e| f.component("machine", e))?;
    }
    if let Some(b) = &p.battery {
        for (name, given) in [
            ("battery_energy_kwh", p.battery_energy_kwh.is_some()),
            ("battery_power_kw", p.battery_power_kw.is_some()),
            ("battery_mass_kg", p.battery_mass_kg.is_some()),
            ("battery_cost_usd", p.battery_cost_usd.is_some()),
        ] {
            if given {
                return Err(f.bad(
                    name,
                    "sizes the BatPaC pack: it does not apply with `[powertrain.battery]` given in full",
                ));
            }
        }
        b.validate().map_err(|e| f.component("battery", e))?;
    }
    Ok(())
}

/// The machine of a parallel powertrain: the one given in full, or the catalog's (Table 68's
/// parallel-HEV map, EM2) at `power_kw`, with the peak-to-continuous torque ratio the report gives
/// parallel machines when the file gives none, 2: the light-duty list after Table 69 names none for
/// them, the HDPUV list after Table 70 gives parallel HEVs and PHEVs 2. Resolve it in
/// [`parallel_machine_context`].
pub fn parallel_machine_params(
    p: &ParallelSpec,
    plug_in: bool,
    power_kw: f64,
) -> Result<ElectricMachineParams> {
    let ctx = parallel_machine_context(plug_in);
    let mut m = match &p.machine {
        Some(m) => m.clone(),
        None => ElectricMachineParams {
            map: crate::catalog::electrification::em_map_source(
                Fleet::LightDuty,
                ElectrifiedPowertrain::ParallelHev,
            )?
            .motor1
            .id,
            power_kw,
            peak_efficiency_pct: None,
            peak_to_continuous_torque_ratio: None,
            heat_time_constant_s: None,
            inertia_kgm2: None,
            regen: None,
        },
    };
    if m.peak_to_continuous_torque_ratio.is_none() {
        m.peak_to_continuous_torque_ratio = Some(
            crate::catalog::electrification::peak_to_continuous_torque_ratio(
                Fleet::Hdpuv,
                ctx.powertrain,
                ctx.motor,
            )?,
        );
    }
    Ok(m)
}

/// The catalog context of a parallel powertrain's machine (its peak efficiency from Table 69:
/// 96 %).
pub fn parallel_machine_context(plug_in: bool) -> CatalogContext {
    CatalogContext {
        fleet: Fleet::LightDuty,
        powertrain: if plug_in {
            ElectrifiedPowertrain::ParallelPhev
        } else {
            ElectrifiedPowertrain::ParallelHev
        },
        motor: Motor::Motor1,
    }
}

fn check_engine(e: &EngineSpec, f: Fields<'_>) -> Result<()> {
    let sources = [e.catalog.is_some(), e.design.is_some(), e.map_csv.is_some()];
    if sources.iter().filter(|s| **s).count() != 1 {
        return Err(f.bad(
            "engine",
            "give exactly one of `catalog`, `design` or `map_csv`",
        ));
    }
    f.within("engine.power_kw", e.power_kw, 10.0, 1500.0)?;
    f.within("engine.mass_kg", e.mass_kg, 20.0, 2000.0)?;
    f.within("engine.displacement_l", e.displacement_l, 0.5, 10.0)?;
    if let Some(c) = e.cylinders {
        if !(2..=16).contains(&c) {
            return Err(f.bad("engine.cylinders", format!("{c} must be between 2 and 16")));
        }
        if e.displacement_l.is_none() {
            let needed = f.layout.field("engine.displacement_l");
            return Err(f.bad("engine.cylinders", format!("needs `{needed}`")));
        }
    }
    if e.displacement_l.is_some() && e.catalog.is_none() {
        return Err(f.bad(
            "engine.displacement_l",
            "applies to a catalog engine (a design or a measured map carries its own geometry)",
        ));
    }
    if let Some(d) = &e.design {
        d.validate()
            .map_err(|err| f.bad("engine.design", err.to_string()))?;
    }
    Ok(())
}

fn check_transmission(t: &TransmissionSpec, f: Fields<'_>) -> Result<()> {
    if t.catalog.is_some() == t.kind.is_some() {
        return Err(f.bad(
            "transmission",
            "give either `catalog` or `kind` (with `ratios`)",
        ));
    }
    if let Some(k) = &t.kind {
        if !["automatic", "dct", "manual", "cvt"].contains(&k.as_str()) {
            return Err(f.bad(
                "transmission.kind",
                format!("`{k}` is not one of automatic, dct, manual, cvt"),
            ));
        }
        if t.ratios.is_none() {
            return Err(f.bad("transmission.ratios", "required with `kind`"));
        }
    }
    if let Some(l) = &t.level {
        if !["au", "au+", "au++", "cvt", "cvt+"].contains(&l.as_str()) {
            return Err(f.bad(
                "transmission.level",
                format!("`{l}` is not one of au, au+, au++, cvt, cvt+"),
            ));
        }
    }
    if let Some(r) = &t.ratios {
        if let Some((i, x)) = r
            .iter()
            .enumerate()
            .find(|(_, x)| !(x.is_finite() && **x > 0.1 && **x < 20.0))
        {
            return Err(f.bad(
                &format!("transmission.ratios[{i}]"),
                format!("{x} is outside (0.1, 20)"),
            ));
        }
    }
    f.within("transmission.final_drive", t.final_drive, 1.0, 10.0)?;
    f.within("transmission.mass_kg", t.mass_kg, 0.0, 1000.0)?;
    f.within(
        "transmission.final_drive_mass_kg",
        t.final_drive_mass_kg,
        0.0,
        500.0,
    )
}

#[cfg(test)]
mod tests {
    use super::{Layout, PowertrainSpec};
    use crate::procedures::epa_two_cycle::run_two_cycle;
    use crate::vehicle::{build, VehicleSpec};

    const HEAD: &str = "class = \"midsize\"\nperformance = \"base\"\n";

    fn parse(text: &str) -> crate::Result<VehicleSpec> {
        VehicleSpec::from_toml_str("v.toml", text)
    }

    #[test]
    fn the_top_level_engine_and_transmission_are_the_conventional_powertrain() {
        let top = parse(&format!(
            "{HEAD}[engine]\ncatalog = \"eng01\"\npower_kw = 108.0\n[transmission]\ncatalog = \"6AU\"\n"
        ))
        .unwrap();
        let tagged = parse(&format!(
            "{HEAD}[powertrain]\nkind = \"conventional\"\n[powertrain.engine]\ncatalog = \"eng01\"\npower_kw = 108.0\n[powertrain.transmission]\ncatalog = \"6AU\"\n"
        ))
        .unwrap();
        assert_eq!(top.layout, Layout::TopLevel);
        assert_eq!(tagged.layout, Layout::Tagged);
        assert_eq!(top.powertrain, tagged.powertrain);
        assert_eq!(top.powertrain.kind(), "conventional");
        // The same vehicle, to the bit.
        let dir = std::path::Path::new(".");
        let a = run_two_cycle(&build(&top, dir).unwrap(), 0.1).unwrap();
        let b = run_two_cycle(&build(&tagged, dir).unwrap(), 0.1).unwrap();
        assert_eq!(
            a.combined_gal_per_100mi.to_bits(),
            b.combined_gal_per_100mi.to_bits()
        );
    }

    #[test]
    fn a_written_vehicle_reads_back_the_same_in_the_tagged_layout() {
        let spec = VehicleSpec::from_catalog_key("pickup/premium/conv/eng26/10AUp/MR2/AERO1/ROLL3")
            .unwrap();
        let text = toml::to_string(&spec).unwrap();
        assert!(
            text.contains("[powertrain]") && text.contains("kind = \"conventional\""),
            "{text}"
        );
        assert!(text.contains("[powertrain.engine]"), "{text}");
        let back = parse(&text).unwrap();
        assert_eq!(back, spec);
    }

    #[test]
    fn a_powertrain_given_twice_or_not_at_all_or_of_an_unknown_kind_is_refused() {
        let both = parse(&format!(
            "{HEAD}[engine]\ncatalog = \"eng01\"\n[powertrain]\nkind = \"conventional\"\n[powertrain.engine]\ncatalog = \"eng01\"\n[powertrain.transmission]\ncatalog = \"6AU\"\n"
        ))
        .unwrap_err()
        .to_string();
        assert!(
            both.contains("`[engine]` stands at the top level beside `[powertrain]`"),
            "{both}"
        );
        let none = parse(HEAD).unwrap_err().to_string();
        assert!(none.contains("no `[powertrain]`"), "{none}");
        let half = parse(&format!("{HEAD}[engine]\ncatalog = \"eng01\"\n"))
            .unwrap_err()
            .to_string();
        assert!(half.contains("top-level `[transmission]`"), "{half}");
        let unknown = parse(&format!(
            "{HEAD}[powertrain]\nkind = \"fusion\"\n[powertrain.engine]\ncatalog = \"eng01\"\n"
        ))
        .unwrap_err()
        .to_string();
        assert!(
            unknown.contains("unknown variant `fusion`") && unknown.contains("conventional"),
            "{unknown}"
        );
        let stray = parse(&format!(
            "{HEAD}[powertrain]\nkind = \"conventional\"\nbattery_kwh = 1.0\n[powertrain.engine]\ncatalog = \"eng01\"\n[powertrain.transmission]\ncatalog = \"6AU\"\n"
        ))
        .unwrap_err()
        .to_string();
        assert!(stray.contains("battery_kwh"), "{stray}");
    }

    #[test]
    fn errors_name_the_field_as_the_file_writes_it() {
        let top = parse(&format!(
            "{HEAD}[engine]\ncatalog = \"eng01\"\npower_kw = 5.0\n[transmission]\ncatalog = \"6AU\"\n"
        ))
        .unwrap_err()
        .to_string();
        assert!(top.contains("field `engine.power_kw`"), "{top}");
        let tagged = parse(&format!(
            "{HEAD}[powertrain]\nkind = \"conventional\"\n[powertrain.engine]\ncatalog = \"eng01\"\npower_kw = 5.0\n[powertrain.transmission]\ncatalog = \"6AU\"\n"
        ))
        .unwrap_err()
        .to_string();
        assert!(
            tagged.contains("field `powertrain.engine.power_kw`"),
            "{tagged}"
        );
        assert!(
            PowertrainSpec::conventional(Default::default(), Default::default())
                .validate("v", Layout::Tagged)
                .unwrap_err()
                .to_string()
                .contains("field `powertrain.engine`")
        );
    }
}
