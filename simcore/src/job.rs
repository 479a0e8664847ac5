//! Jobs as a worker runs them: size a reference vehicle, or simulate a variant with the sized values
//! it inherits, and return one result record. A job carries everything it needs (the variant's
//! catalog key, the inherited values and their digest), so any worker gives bitwise-identical
//! results for it.

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::procedures::{run_builtin_cycle_with, run_two_cycle_with, Procedure};
use crate::record::{Knob, ProcedureRecord, RecordKind, SizedValues, Split};
use crate::sim::SimOptions;
use crate::sizing::{size_vehicle, Constraint};
use crate::vehicle::spec::PowertrainSpec;
use crate::vehicle::{build, VehicleSpec};

/// What a reference's sizing achieved (report "Vehicle Technical Specifications": the figures the
/// engine was sized to), recorded on the reference's result and carried to each dependent's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SizedFigures {
    /// 0-30 mph from initial vehicle movement (s).
    pub zero_to_thirty_s: f64,
    /// 0-60 mph from initial vehicle movement (s).
    pub zero_to_sixty_s: f64,
    /// 50-80 mph (s).
    pub fifty_to_eighty_s: f64,
    /// Sustained speed on the 6 % grade at the grade mass (mph).
    pub grade_speed_mph: f64,
    /// Top speed on the level at test mass (mph), at most 156.6 mph (the end of the search).
    pub top_speed_mph: f64,
    /// The specification that set the engine size.
    pub binding: Constraint,
}

impl SizedFigures {
    /// The figures of a sizing result.
    pub fn of(s: &crate::sizing::SizingResult) -> Self {
        Self {
            zero_to_thirty_s: s.zero_to_thirty_s,
            zero_to_sixty_s: s.zero_to_sixty_s,
            fifty_to_eighty_s: s.fifty_to_eighty_s,
            grade_speed_mph: s.grade_speed_mph,
            top_speed_mph: s.top_speed_mph,
            binding: s.binding,
        }
    }
}

/// Sized values a dependent inherits from its reference (report "Inheritance": for the
/// conventional tree the engine power and mass; every [`Knob`] the reference's powertrain has),
/// with the reference's achieved figures, which the dependent's result carries.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Inherited {
    /// The reference's sized values.
    pub values: SizedValues,
    /// The reference's achieved figures.
    #[serde(default)]
    pub sizing: Option<SizedFigures>,
}

impl Inherited {
    /// What the dependents of a reference inherit from its result.
    pub fn from_result(r: &JobResult) -> Self {
        Self {
            values: r.sized,
            sizing: r.sizing,
        }
    }

    /// Digest of the values (FNV-1a over their bits), so a result records exactly what it used:
    /// the values present in [`Knob`] order (for a conventional vehicle the engine power's and
    /// mass's), then, when present, the figures in declaration order and the binding constraint's
    /// index.
    pub fn digest(&self) -> u64 {
        let mut words = self.values.digest_words();
        if let Some(f) = &self.sizing {
            words.extend(
                [
                    f.zero_to_thirty_s,
                    f.zero_to_sixty_s,
                    f.fifty_to_eighty_s,
                    f.grade_speed_mph,
                    f.top_speed_mph,
                ]
                .map(f64::to_bits),
            );
            words.push(f.binding as u64);
        }
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in words.iter().flat_map(|w| w.to_le_bytes()) {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        h
    }
}

/// What a job does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum JobKind {
    /// Size the engine of a reference vehicle, then run its procedures.
    SizeReference,
    /// Run the procedures with the reference's sized values.
    Dependent {
        /// The reference's key.
        reference: String,
        /// The values inherited.
        inherited: Inherited,
    },
}

/// One job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobSpec {
    /// The variant's catalog key (`midsize/base/conv/eng01/6AU/MR0/AERO0/ROLL0`).
    pub key: String,
    /// Reference or dependent.
    pub kind: JobKind,
    /// Procedures to run.
    pub procedures: Vec<Procedure>,
    /// Simulation step (s).
    pub step_s: f64,
}

/// The statistics of one simulated cycle (report "Test Procedure and Energy Consumption
/// Calculations": the per-cycle figures Autonomie reports).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CycleStats {
    /// Cycle (`udds`, `hwfet`, `us06`).
    pub cycle: String,
    /// Distance driven (m).
    pub distance_m: f64,
    /// Fuel burned, hot (kg).
    pub fuel_kg: f64,
    /// Average engine efficiency while fuelled (brake work / fuel energy).
    pub engine_efficiency: f64,
    /// Upshift events.
    pub upshifts: u32,
    /// Downshift events.
    pub downshifts: u32,
    /// Share of the moving time with the torque converter locked.
    pub lockup_share: f64,
    /// Time in each gear, first gear first (s).
    pub time_in_gear_s: Vec<f64>,
    /// Time outside the ±2 mph band (s).
    pub trace_miss_s: f64,
}

impl CycleStats {
    fn of(c: &crate::sim::CycleResult) -> Self {
        Self {
            cycle: c.cycle.clone(),
            distance_m: c.distance_m,
            fuel_kg: c.fuel_kg,
            engine_efficiency: c.engine_efficiency,
            upshifts: c.shifts.up,
            downshifts: c.shifts.down,
            lockup_share: c.lockup_share,
            time_in_gear_s: c.time_in_gear_s.clone(),
            trace_miss_s: c.trace_miss_s,
        }
    }
}

/// The result record of a job: what the export and the compliance model read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobResult {
    /// Variant key.
    pub key: String,
    /// Sized (reference) or inherited, and from which reference.
    pub inherited_from: Option<String>,
    /// Digest of the inherited values (0 for a reference).
    pub inherited_digest: u64,
    /// Powertrain kind (`conventional`...).
    pub powertrain: String,
    /// The sized component values: a reference's own, a dependent's inherited, and those the
    /// build derives from them (the engine mass of a reference).
    pub sized: SizedValues,
    /// Curb mass (kg).
    pub curb_mass_kg: f64,
    /// Test mass (kg).
    pub test_mass_kg: f64,
    /// The binding sizing constraint (references only).
    pub binding: Option<Constraint>,
    /// The achieved sizing figures: a reference's own, a dependent's carried from its reference.
    pub sizing: Option<SizedFigures>,
    /// One record per procedure run, in the order run.
    pub procedures: Vec<ProcedureRecord>,
    /// Statistics of each cycle run (UDDS and HWFET for the two-cycle procedure, US06).
    pub cycles: Vec<CycleStats>,
    /// Time outside the ±2 mph band, summed over the cycles run (s).
    pub trace_miss_s: f64,
    /// Simulator version.
    pub simulator: String,
}

impl JobResult {
    /// The record of a procedure, when it ran.
    pub fn record(&self, kind: RecordKind) -> Option<&ProcedureRecord> {
        self.procedures.iter().find(|p| p.procedure == kind)
    }

    /// The label figures of the vehicle: the two-cycle record, or the charge-sustaining one of a
    /// hybrid.
    pub fn two_cycle(&self) -> Option<&ProcedureRecord> {
        self.record(RecordKind::TwoCycle)
            .or_else(|| self.record(RecordKind::ChargeSustaining))
    }

    /// The first figure that is not a finite number, named as `field` or
    /// `procedure.quantity.part` (`two_cycle.mpg.combined`), when there is one: a record a head
    /// must refuse.
    pub fn non_finite(&self) -> Option<String> {
        for (k, v) in self.sized.iter() {
            if !v.is_finite() {
                return Some(k.name().to_string());
            }
        }
        for (name, v) in [
            ("curb_mass_kg", self.curb_mass_kg),
            ("test_mass_kg", self.test_mass_kg),
            ("trace_miss_s", self.trace_miss_s),
        ] {
            if !v.is_finite() {
                return Some(name.to_string());
            }
        }
        for p in &self.procedures {
            let splits = [
                ("fuel_gal_per_100mi", &p.fuel_gal_per_100mi),
                ("mpg", &p.mpg),
                ("co2_g_per_mi", &p.co2_g_per_mi),
                ("battery_wh_per_mi", &p.battery_wh_per_mi),
                ("wall_wh_per_mi", &p.wall_wh_per_mi),
            ];
            for (q, s) in splits {
                for (part, v) in s.parts() {
                    if v.is_some_and(|x| !x.is_finite()) {
                        return Some(format!("{}.{q}.{part}", p.procedure));
                    }
                }
            }
            for (q, v) in [
                ("soc_start", p.soc_start),
                ("soc_end", p.soc_end),
                ("aer_mi", p.aer_mi),
                ("utility_factor", p.utility_factor),
            ] {
                if v.is_some_and(|x| !x.is_finite()) {
                    return Some(format!("{}.{q}", p.procedure));
                }
            }
        }
        None
    }

    /// Combined fuel economy (mpg) of [`Self::two_cycle`].
    pub fn combined_mpg(&self) -> Option<f64> {
        self.two_cycle().and_then(|r| r.mpg.combined)
    }

    /// Combined fuel consumption (gal/100 mi) of [`Self::two_cycle`].
    pub fn combined_gal_per_100mi(&self) -> Option<f64> {
        self.two_cycle().and_then(|r| r.fuel_gal_per_100mi.combined)
    }
}

/// Builds what the first jobs of a process build before their own work, so that a worker can do
/// it while it connects: the catalog tables (through one catalog vehicle, whose engine map at its
/// reference power the sizing of that engine starts from) and the two-cycle procedure's cycles at
/// `step_s`. Nothing is returned: a part that fails to build fails again, with its error, in the
/// job that needs it.
pub fn warm_up(step_s: f64) {
    if let Ok(spec) = VehicleSpec::from_catalog_key("midsize/base/conv/eng01/6AU/MR0/AERO0/ROLL0") {
        let _ = build(&spec, std::path::Path::new("."));
    }
    for c in [
        crate::cycle::BuiltinCycle::Udds,
        crate::cycle::BuiltinCycle::Hwfet,
    ] {
        let _ = c.sampled(step_s);
    }
}

/// Runs a job.
pub fn run_job(job: &JobSpec) -> Result<JobResult> {
    crate::sim::check_step(job.step_s)?;
    let mut spec = VehicleSpec::from_catalog_key(&job.key)?;
    let dir = std::path::Path::new(".");
    let (inherited_from, digest, binding, figures) = match &job.kind {
        JobKind::SizeReference if matches!(spec.powertrain, PowertrainSpec::Bev(_)) => {
            let s = crate::sizing::bev::size_bev(&spec, dir)?;
            spec.set_knob(Knob::MotorPowerKw, s.motor_power_kw)?;
            spec.set_knob(Knob::BatteryPowerKw, s.battery_power_kw)?;
            spec.set_knob(Knob::BatteryEnergyKwh, s.battery_energy_kwh)?;
            let figures = SizedFigures {
                zero_to_thirty_s: s.zero_to_thirty_s,
                zero_to_sixty_s: s.zero_to_sixty_s,
                fifty_to_eighty_s: s.fifty_to_eighty_s,
                grade_speed_mph: s.grade_speed_mph,
                top_speed_mph: s.top_speed_mph,
                binding: s.binding,
            };
            (None, 0, Some(s.binding), Some(figures))
        }
        JobKind::SizeReference => {
            let (s, electric) = size_vehicle(&spec, dir)?;
            if let Some(e) = electric {
                spec.set_knob(Knob::MotorPowerKw, e.motor_power_kw)?;
                spec.set_knob(Knob::BatteryPowerKw, e.battery_power_kw)?;
                spec.set_knob(Knob::BatteryEnergyKwh, e.battery_energy_kwh)?;
            }
            spec.set_knob(Knob::EnginePowerKw, s.engine_power_kw)?;
            (None, 0, Some(s.binding), Some(SizedFigures::of(&s)))
        }
        JobKind::Dependent {
            reference,
            inherited,
        } => {
            for (k, v) in inherited.values.iter() {
                spec.set_knob(k, v)?;
            }
            (
                Some(reference.clone()),
                inherited.digest(),
                None,
                inherited.sizing,
            )
        }
    };
    let veh = build(&spec, dir)?;
    let mut sized = SizedValues::default();
    // The sized (or inherited) value itself, so dependents carry their reference's bits.
    if veh.powertrain.driveline().is_some() {
        sized.set(
            Knob::EnginePowerKw,
            spec.engine()
                .and_then(|e| e.power_kw)
                .unwrap_or_else(|| veh.powertrain_peak_power_kw()),
        );
        sized.set(Knob::EngineMassKg, veh.masses.engine_kg);
    }
    match &veh.powertrain {
        crate::powertrain::Powertrain::Micro(m) => {
            sized.set(Knob::BatteryMassKg, m.battery_mass_kg);
            sized.set(Knob::BatteryCostUsd, m.battery_cost_usd);
        }
        crate::powertrain::Powertrain::MildBisg(m) => {
            sized.set(Knob::MotorPowerKw, m.machine.peak_power_w / 1000.0);
            sized.set(Knob::BatteryEnergyKwh, m.battery.total_energy_j() / 3.6e6);
            sized.set(
                Knob::BatteryPowerKw,
                crate::vehicle::build::BISG_PACK_POWER_KW,
            );
            sized.set(Knob::BatteryMassKg, m.battery.mass_kg());
            sized.set(Knob::BatteryCostUsd, m.battery.cost_usd());
        }
        crate::powertrain::Powertrain::Parallel(p) => {
            sized.set(Knob::MotorPowerKw, p.rating.motor_power_kw);
            sized.set(Knob::BatteryEnergyKwh, p.rating.battery_energy_kwh);
            sized.set(Knob::BatteryPowerKw, p.rating.battery_power_kw);
            sized.set(Knob::BatteryMassKg, p.battery.mass_kg());
            sized.set(Knob::BatteryCostUsd, p.battery.cost_usd());
        }
        crate::powertrain::Powertrain::Bev(b) => {
            sized.set(Knob::MotorPowerKw, b.rating.motor_power_kw);
            sized.set(Knob::BatteryEnergyKwh, b.rating.battery_energy_kwh);
            sized.set(Knob::BatteryPowerKw, b.rating.battery_power_kw);
            sized.set(Knob::BatteryMassKg, b.battery.mass_kg());
            sized.set(Knob::BatteryCostUsd, b.battery.cost_usd());
        }
        crate::powertrain::Powertrain::Conventional(_) => {}
    }
    let has_battery = !matches!(
        veh.powertrain,
        crate::powertrain::Powertrain::Conventional(_)
    );
    let mut r = JobResult {
        key: job.key.clone(),
        inherited_from,
        inherited_digest: digest,
        powertrain: spec.powertrain.kind().to_string(),
        sized,
        curb_mass_kg: veh.masses.curb_kg,
        test_mass_kg: veh.masses.test_kg,
        binding,
        sizing: figures,
        procedures: Vec::new(),
        cycles: Vec::new(),
        trace_miss_s: 0.0,
        simulator: crate::SIMULATOR_VERSION.to_string(),
    };
    for p in &job.procedures {
        match p {
            Procedure::Epa2Cycle
                if matches!(veh.powertrain, crate::powertrain::Powertrain::Bev(_)) =>
            {
                r.procedures.push(multi_cycle_record(&veh, job.step_s)?);
                for c in [
                    crate::cycle::BuiltinCycle::Udds,
                    crate::cycle::BuiltinCycle::Hwfet,
                ] {
                    let (c_r, _) =
                        run_builtin_cycle_with(&veh, c, job.step_s, &SimOptions::default())?;
                    r.trace_miss_s += c_r.trace_miss_s;
                    r.cycles.push(CycleStats::of(&c_r));
                }
            }
            Procedure::Epa2Cycle => {
                let phev = if veh.powertrain.is_plug_in() {
                    Some(crate::procedures::phev_test::run_phev_test(
                        &veh,
                        job.step_s,
                        &SimOptions::default(),
                    )?)
                } else {
                    None
                };
                let t = match &phev {
                    Some(p) => p.cs.clone(),
                    None => run_two_cycle_with(&veh, job.step_s, &SimOptions::default())?.0,
                };
                let kind = if t.charge_sustaining.is_some() {
                    RecordKind::ChargeSustaining
                } else {
                    RecordKind::TwoCycle
                };
                r.procedures.push(ProcedureRecord::fuel_only(
                    kind,
                    Split::of(
                        t.ftp.gal_per_100mi,
                        t.hwfet.gal_per_100mi,
                        t.combined_gal_per_100mi,
                    ),
                    Split::of(t.ftp.mpg, t.hwfet.mpg, t.combined_mpg),
                    Split::of(
                        t.ftp.co2_g_per_mi,
                        t.hwfet.co2_g_per_mi,
                        t.combined_co2_g_per_mi,
                    ),
                ));
                if has_battery {
                    // Net battery energy per distance of the hot cycles, combined 55/45 (Eq 3).
                    let wh_mi = |c: &crate::sim::CycleResult| {
                        c.battery_j / 3600.0 / (c.distance_m / crate::units::M_PER_MILE)
                    };
                    let (c, h) = (wh_mi(&t.udds), wh_mi(&t.hwfet));
                    let rec = r.procedures.last_mut().expect("just pushed");
                    rec.battery_wh_per_mi = Split::of(c, h, 0.55 * c + 0.45 * h);
                    if let Some(cs) = &t.charge_sustaining {
                        rec.soc_start = Some(cs.udds_soc.0);
                        rec.soc_end = Some(cs.udds_soc.1);
                    }
                }
                if let Some(p) = &phev {
                    r.procedures
                        .push(charge_depleting_record(p, &veh, veh.co2_per_kg_fuel));
                }
                r.cycles.push(CycleStats::of(&t.udds));
                r.cycles.push(CycleStats::of(&t.hwfet));
                r.trace_miss_s += t.udds.trace_miss_s + t.hwfet.trace_miss_s;
            }
            single => {
                let (c, kind) = match single {
                    Procedure::Udds => (crate::cycle::BuiltinCycle::Udds, RecordKind::Udds),
                    Procedure::Hwfet => (crate::cycle::BuiltinCycle::Hwfet, RecordKind::Hwfet),
                    _ => (crate::cycle::BuiltinCycle::Us06, RecordKind::Us06),
                };
                let (c_r, _) = run_builtin_cycle_with(&veh, c, job.step_s, &SimOptions::default())?;
                r.procedures.push(ProcedureRecord::fuel_only(
                    kind,
                    Split::single(c_r.gal_per_100mi),
                    Split::single(c_r.mpg),
                    Split::single(c_r.co2_g_per_mi),
                ));
                r.cycles.push(CycleStats::of(&c_r));
                r.trace_miss_s += c_r.trace_miss_s;
            }
        }
    }
    Ok(r)
}

/// The multi-cycle record of a BEV (SAE J1634 from a full charge): battery and wall consumption
/// of the UDDS, the HWFET and combined 55/45, the combined range as `aer_mi`, the SOC over the
/// test; no fuel.
fn multi_cycle_record(veh: &crate::vehicle::Vehicle, step_s: f64) -> Result<ProcedureRecord> {
    let t = crate::procedures::bev_test::run_bev_test(veh, step_s)?;
    let wh = crate::procedures::phev::j_per_m_to_wh_per_mi;
    // No fuel: zero gallons and grams, no mpg.
    let zero = Split::of(0.0, 0.0, 0.0);
    let mut rec = ProcedureRecord::fuel_only(RecordKind::MultiCycle, zero, Split::default(), zero);
    rec.battery_wh_per_mi = Split::of(wh(t.dc_j_per_m.0), wh(t.dc_j_per_m.1), wh(t.dc_j_per_m.2));
    rec.wall_wh_per_mi = Split::of(wh(t.ac_j_per_m.0), wh(t.ac_j_per_m.1), wh(t.ac_j_per_m.2));
    rec.soc_start = Some(t.soc.0);
    rec.soc_end = Some(t.soc.1);
    rec.aer_mi = Some(t.range_m.2 / crate::units::M_PER_MILE);
    Ok(rec)
}

/// The charge-depleting record of a PHEV test: utility-factor weighted fuel and electricity (Eq
/// 17-18), the SOC over the city part's CD cycles, the all-electric range and the utility factor
/// of the CD range, each combined 55/45.
fn charge_depleting_record(
    p: &crate::procedures::phev_test::PhevTest,
    veh: &crate::vehicle::Vehicle,
    co2_per_kg: f64,
) -> ProcedureRecord {
    let (_, density) = veh.powertrain.fuel_properties();
    let (c, h, m) = p.fuel_gal_per_100mi(density);
    let kg_mi = |kg_per_m: f64| kg_per_m * crate::units::M_PER_MILE;
    let co2 = |kg_per_m: f64| kg_mi(kg_per_m) * co2_per_kg * 1000.0;
    let wh = crate::procedures::phev::j_per_m_to_wh_per_mi;
    let mut rec = ProcedureRecord::fuel_only(
        RecordKind::ChargeDepleting,
        Split::of(c, h, m),
        Split::of(100.0 / c, 100.0 / h, 100.0 / m),
        Split::of(
            co2(p.city.part.fuel_kg_per_m),
            co2(p.highway.part.fuel_kg_per_m),
            co2(p.combined.fuel_kg_per_m),
        ),
    );
    rec.battery_wh_per_mi = Split::of(
        wh(p.city.part.electricity_dc_j_per_m),
        wh(p.highway.part.electricity_dc_j_per_m),
        wh(p.combined.electricity_dc_j_per_m),
    );
    rec.wall_wh_per_mi = Split::of(
        wh(p.city.part.electricity_ac_j_per_m),
        wh(p.highway.part.electricity_ac_j_per_m),
        wh(p.combined.electricity_ac_j_per_m),
    );
    rec.soc_start = Some(p.city.soc.0);
    rec.soc_end = Some(p.city.soc.1);
    rec.aer_mi = Some(
        (crate::procedures::phev::CITY_WEIGHT * p.city.aer_m
            + crate::procedures::phev::HIGHWAY_WEIGHT * p.highway.aer_m)
            / crate::units::M_PER_MILE,
    );
    rec.utility_factor = Some(p.utility_factor());
    rec
}

#[cfg(test)]
mod tests {
    use super::{run_job, Inherited, JobKind, JobSpec};
    use crate::procedures::Procedure;
    use crate::record::{Knob, RecordKind, SizedValues};

    #[test]
    fn a_dependent_reproduces_its_reference_when_nothing_differs_but_the_rule() {
        let reference = JobSpec {
            key: "midsize/base/conv/eng01/6AU/MR0/AERO0/ROLL0".into(),
            kind: JobKind::SizeReference,
            procedures: vec![Procedure::Epa2Cycle, Procedure::Us06],
            step_s: 0.1,
        };
        let r = run_job(&reference).unwrap();
        let kinds: Vec<_> = r.procedures.iter().map(|p| p.procedure).collect();
        assert_eq!(kinds, [RecordKind::TwoCycle, RecordKind::Us06]);
        assert_eq!(r.powertrain, "conventional");
        let inherited = Inherited::from_result(&r);
        // A dependent with the same technologies as its reference gives the same figures bit for bit.
        let same = JobSpec {
            kind: JobKind::Dependent {
                reference: reference.key.clone(),
                inherited,
            },
            ..reference.clone()
        };
        let d = run_job(&same).unwrap();
        assert_eq!(d.procedures, r.procedures);
        assert_eq!(d.inherited_digest, inherited.digest());
        // An 8AU dependent inherits the power and the engine mass, not the sizing.
        let eight = JobSpec {
            key: "midsize/base/conv/eng01/8AU/MR0/AERO0/ROLL0".into(),
            kind: JobKind::Dependent {
                reference: reference.key.clone(),
                inherited,
            },
            ..reference
        };
        let e = run_job(&eight).unwrap();
        assert_eq!(e.sized, r.sized);
        assert_eq!(
            r.sized.iter().map(|(k, _)| k).collect::<Vec<_>>(),
            [Knob::EnginePowerKw, Knob::EngineMassKg]
        );
        assert!(e.binding.is_none() && r.binding.is_some());
        // The reference's achieved figures travel to the dependent unchanged.
        let figures = r.sizing.expect("a reference records its figures");
        assert_eq!(Some(figures.binding), r.binding);
        assert_eq!(e.sizing, r.sizing);
        assert_eq!(d.sizing, r.sizing);
        assert!(
            e.combined_gal_per_100mi().unwrap() < r.combined_gal_per_100mi().unwrap(),
            "8AU beats 6AU"
        );
        // The two-cycle record's combined figure is Eq 3 of its city and highway parts.
        let t = r.two_cycle().unwrap();
        let (c, h) = (
            t.fuel_gal_per_100mi.city.unwrap(),
            t.fuel_gal_per_100mi.highway.unwrap(),
        );
        assert_eq!(
            t.fuel_gal_per_100mi.combined.unwrap().to_bits(),
            (0.55 * c + 0.45 * h).to_bits()
        );
        assert_eq!(r.combined_mpg(), Some(100.0 / (0.55 * c + 0.45 * h)));
    }

    /// The digest of a conventional inheritance is FNV-1a over the engine power's and mass's bits,
    /// and covers the figures when they travel.
    #[test]
    fn the_digest_covers_the_values_in_knob_order_then_the_figures() {
        let mut values = SizedValues::default();
        values.set(Knob::EnginePowerKw, 101.5);
        values.set(Knob::EngineMassKg, 109.0);
        let inherited = Inherited {
            values,
            sizing: None,
        };
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in 101.5_f64
            .to_bits()
            .to_le_bytes()
            .iter()
            .chain(&109.0_f64.to_bits().to_le_bytes())
        {
            h ^= *b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        assert_eq!(inherited.digest(), h);
        let with = Inherited {
            sizing: Some(super::SizedFigures {
                zero_to_thirty_s: 3.0,
                zero_to_sixty_s: 9.0,
                fifty_to_eighty_s: 8.9,
                grade_speed_mph: 90.0,
                top_speed_mph: 120.0,
                binding: crate::sizing::Constraint::ZeroToSixty,
            }),
            ..inherited
        };
        assert_ne!(with.digest(), h);
        // A job round-trips through its JSON payload unchanged.
        let job = JobSpec {
            key: "k".into(),
            kind: JobKind::Dependent {
                reference: "r".into(),
                inherited: with,
            },
            procedures: vec![Procedure::Epa2Cycle],
            step_s: 0.1,
        };
        let text = serde_json::to_string(&job).unwrap();
        assert_eq!(serde_json::from_str::<JobSpec>(&text).unwrap(), job);
    }

    /// A conventional vehicle has no motor or battery: inheriting one is refused naming the knob.
    #[test]
    fn a_knob_the_powertrain_lacks_is_refused_by_name() {
        let mut values = SizedValues::default();
        values.set(Knob::EnginePowerKw, 120.0);
        values.set(Knob::BatteryEnergyKwh, 1.5);
        let job = JobSpec {
            key: "midsize/base/conv/eng01/6AU/MR0/AERO0/ROLL0".into(),
            kind: JobKind::Dependent {
                reference: "r".into(),
                inherited: Inherited {
                    values,
                    sizing: None,
                },
            },
            procedures: vec![Procedure::Epa2Cycle],
            step_s: 0.1,
        };
        let e = run_job(&job).unwrap_err().to_string();
        assert!(
            e.contains("battery_energy_kwh") && e.contains("conventional"),
            "{e}"
        );
        let mut bad = values;
        bad.battery_energy_kwh = None;
        bad.set(Knob::EnginePowerKw, f64::NAN);
        let job = JobSpec {
            kind: JobKind::Dependent {
                reference: "r".into(),
                inherited: Inherited {
                    values: bad,
                    sizing: None,
                },
            },
            ..job
        };
        let e = run_job(&job).unwrap_err().to_string();
        assert!(e.contains("engine_power_kw"), "{e}");
    }
}
