//! The `simulate` and `size` commands: read a vehicle file, run simcore, format the result as a
//! table or as one JSON object. Units are converted here, at the edge (mpg, mph, kW).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde_json::{json, Value};
use simcore::cycle::{BuiltinCycle, DriveCycle};
use simcore::procedures::{run_cycle, run_drive_cycle, run_two_cycle_traced, Procedure};
use simcore::sim::{CycleResult, SimOptions, Trace};
use simcore::sizing;
use simcore::units::{mps_to_mph, M_PER_MILE};
use simcore::vehicle::{build, Vehicle, VehicleSpec};

/// Arguments of `cafesim simulate`.
#[derive(Debug, Clone, clap::Args)]
pub struct SimulateArgs {
    /// Vehicle file (TOML).
    pub vehicle: PathBuf,
    /// Procedure: epa2cycle, udds, hwfet or us06.
    #[arg(long, default_value = "epa2cycle")]
    pub procedure: String,
    /// Simulation step (s), in (0, 1].
    #[arg(long, default_value_t = 0.1, value_parser = step_arg)]
    pub step: f64,
    /// Drive this trace (CSV: time_s, speed_mps|speed_mph|speed_kmh, optional grade) instead of
    /// the procedure's cycles.
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Write the time series of every simulated cycle to this CSV file.
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Parses `--step`: a number of seconds simcore accepts as a simulation step.
pub fn step_arg(text: &str) -> std::result::Result<f64, String> {
    let dt: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a number of seconds"))?;
    simcore::sim::check_step(dt).map_err(|e| e.to_string())?;
    Ok(dt)
}

fn load(path: &Path) -> Result<(VehicleSpec, Vehicle)> {
    let spec = VehicleSpec::from_path(path)?;
    let base = path.parent().unwrap_or_else(|| Path::new("."));
    let veh = build(&spec, base)
        .with_context(|| format!("building the vehicle of {}", path.display()))?;
    Ok((spec, veh))
}

fn cycle_json(r: &CycleResult) -> Value {
    json!({
        "cycle": r.cycle,
        "distance_mi": r.distance_m / M_PER_MILE,
        "fuel_kg": r.fuel_kg,
        "fuel_l": r.fuel_l,
        "mpg": r.mpg,
        "gal_per_100mi": r.gal_per_100mi,
        "l_per_100km": r.l_per_100km,
        "co2_g_per_mi": r.co2_g_per_mi,
        "engine_efficiency": r.engine_efficiency,
        "shifts": r.shifts,
        "time_in_gear_s": r.time_in_gear_s,
        "lockup_share": r.lockup_share,
        "fuel_cut_s": r.fuel_cut_s,
        "deac_s": r.deac_s,
        "idle_s": r.idle_s,
        "engine_off_s": r.engine_off_s,
        "battery_j": r.battery_j,
        "soc_start": r.soc_start,
        "soc_end": r.soc_end,
        "trace_miss_s": r.trace_miss_s,
        "trace_miss_distance_m": r.trace_miss_distance_m,
        "max_speed_error_mph": mps_to_mph(r.max_speed_error_mps),
        "energy_j": r.energy,
    })
}

fn cycle_line(out: &mut String, r: &CycleResult) {
    if let (0.0, Some(soc_end)) = (r.fuel_kg, r.soc_end.filter(|_| r.mpg.is_infinite())) {
        // Electric only (a BEV): the battery's energy instead of fuel.
        let _ = writeln!(
            out,
            "{:<8} {:>7.3} mi {:>7.1} Wh/mi (battery, DC)  eff {:>4.1} %  SOC {:.4} -> {:.4}  trace miss {:>5.1} s",
            r.cycle,
            r.distance_m / M_PER_MILE,
            r.battery_j / 3600.0 / (r.distance_m / M_PER_MILE),
            r.energy.map_or(f64::NAN, |e| e.machine_work_j / e.battery_internal_j) * 100.0,
            r.soc_start.unwrap_or(f64::NAN),
            soc_end,
            r.trace_miss_s
        );
        return;
    }
    let _ = writeln!(
        out,
        "{:<8} {:>7.3} mi {:>7.2} mpg {:>6.2} L/100km {:>6.1} gCO2/mi  eff {:>4.1} %  shifts {:>3} (up {:>3})  lock-up {:>5.1} %  fuel cut {:>6.1} s  deac {:>6.1} s  trace miss {:>5.1} s",
        r.cycle,
        r.distance_m / M_PER_MILE,
        r.mpg,
        r.l_per_100km,
        r.co2_g_per_mi,
        r.engine_efficiency * 100.0,
        r.shifts.total,
        r.shifts.up,
        r.lockup_share * 100.0,
        r.fuel_cut_s,
        r.deac_s,
        r.trace_miss_s
    );
}

fn write_traces(path: &Path, traces: &[(String, Trace)]) -> Result<()> {
    let mut text = String::from("cycle,");
    let mut first = true;
    for (name, t) in traces {
        let csv = t.to_csv();
        let mut lines = csv.lines();
        let header = lines.next().unwrap_or_default();
        if first {
            text.push_str(header);
            text.push('\n');
            first = false;
        }
        for l in lines {
            text.push_str(name);
            text.push(',');
            text.push_str(l);
            text.push('\n');
        }
    }
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

/// `cafesim simulate`: returns the text to print.
pub fn simulate(a: &SimulateArgs) -> Result<String> {
    let (_, veh) = load(&a.vehicle)?;
    let record = a.record.is_some();
    let mut traces = Vec::new();
    let mut out = String::new();
    let mut obj =
        json!({ "vehicle": veh.name, "step_s": a.step, "simulator": simcore::SIMULATOR_VERSION });
    if let Some(tpath) = &a.trace {
        let cyc = DriveCycle::from_csv_path(tpath)?;
        let (r, t) = run_drive_cycle(&veh, &cyc, a.step, record)?;
        cycle_line(&mut out, &r);
        obj["cycles"] = json!([cycle_json(&r)]);
        obj["shifts"] = json!({ r.cycle.clone(): r.shifts });
        obj["trace_miss_s"] = json!({ r.cycle.clone(): r.trace_miss_s });
        obj["mpg"] = json!(r.mpg);
        if let Some(t) = t {
            traces.push((r.cycle.clone(), t));
        }
    } else {
        let procedure: Procedure = a.procedure.parse()?;
        let mut cycles: Vec<CycleResult> = Vec::new();
        match procedure {
            Procedure::Epa2Cycle
                if matches!(veh.powertrain, simcore::powertrain::Powertrain::Bev(_)) =>
            {
                let _ = writeln!(out, "{}", veh.name);
                bev_lines(&mut out, &mut obj, &veh, a.step)?;
                for c in [BuiltinCycle::Udds, BuiltinCycle::Hwfet] {
                    let (r, t) = run_cycle(&veh, c, a.step, record)?;
                    if let Some(t) = t {
                        traces.push((c.to_string(), t));
                    }
                    cycles.push(r);
                }
            }
            Procedure::Epa2Cycle => {
                let (r, two_traces) = run_two_cycle_traced(&veh, a.step, record)?;
                let _ = writeln!(
                    out,
                    "{}\nFTP (cold-corrected, Eq 1) {:.2} mpg  {:.3} gal/100mi  {:.2} L/100km  {:.1} gCO2/mi\nHWFET {:.2} mpg\ncombined (55/45) {:.2} mpg  {:.3} gal/100mi  {:.2} L/100km  {:.1} gCO2/mi",
                    veh.name,
                    r.ftp.mpg,
                    r.ftp.gal_per_100mi,
                    r.ftp.l_per_100km,
                    r.ftp.co2_g_per_mi,
                    r.hwfet.mpg,
                    r.combined_mpg,
                    r.combined_gal_per_100mi,
                    r.combined_l_per_100km,
                    r.combined_co2_g_per_mi
                );
                obj["ftp_mpg"] = json!(r.ftp.mpg);
                obj["ftp_gal_per_100mi"] = json!(r.ftp.gal_per_100mi);
                obj["ftp_l_per_100km"] = json!(r.ftp.l_per_100km);
                obj["ftp_co2_g_per_mi"] = json!(r.ftp.co2_g_per_mi);
                obj["ftp_bag_fuel_l"] = json!(r.ftp.bag_fuel_l);
                obj["hwfet_mpg"] = json!(r.hwfet.mpg);
                obj["combined_mpg"] = json!(r.combined_mpg);
                obj["combined_gal_per_100mi"] = json!(r.combined_gal_per_100mi);
                obj["combined_l_per_100km"] = json!(r.combined_l_per_100km);
                obj["combined_co2_g_per_mi"] = json!(r.combined_co2_g_per_mi);
                if let Some(cs) = &r.charge_sustaining {
                    obj["charge_sustaining"] = json!(cs);
                    let _ = writeln!(
                        out,
                        "charge-sustaining (SAE J1711): UDDS SOC {:.4} -> {:.4} after {} run(s), HWFET {:.4} -> {:.4} after {} run(s){}",
                        cs.udds_soc.0,
                        cs.udds_soc.1,
                        cs.udds_runs,
                        cs.hwfet_soc.0,
                        cs.hwfet_soc.1,
                        cs.hwfet_runs,
                        if cs.balanced { "" } else { " (NOT balanced within 0.5 %)" }
                    );
                }
                if veh.powertrain.is_plug_in() {
                    phev_lines(&mut out, &mut obj, &veh, a.step)?;
                }
                cycles.push(r.udds);
                cycles.push(r.hwfet);
                if let Some((u, h)) = two_traces {
                    traces.push((BuiltinCycle::Udds.to_string(), u));
                    traces.push((BuiltinCycle::Hwfet.to_string(), h));
                }
            }
            single => {
                let c = match single {
                    Procedure::Udds => BuiltinCycle::Udds,
                    Procedure::Hwfet => BuiltinCycle::Hwfet,
                    _ => BuiltinCycle::Us06,
                };
                let (r, t) = run_cycle(&veh, c, a.step, record)?;
                obj[format!("{c}_mpg")] = json!(r.mpg);
                if let Some(t) = t {
                    traces.push((c.to_string(), t));
                }
                cycles.push(r);
            }
        }
        for r in &cycles {
            cycle_line(&mut out, r);
        }
        obj["shifts"] = Value::Object(
            cycles
                .iter()
                .map(|r| (r.cycle.clone(), json!(r.shifts)))
                .collect(),
        );
        obj["trace_miss_s"] = Value::Object(
            cycles
                .iter()
                .map(|r| (r.cycle.clone(), json!(r.trace_miss_s)))
                .collect(),
        );
        obj["cycles"] = Value::Array(cycles.iter().map(cycle_json).collect());
    }
    if let Some(p) = &a.record {
        write_traces(p, &traces)?;
    }
    if a.json {
        return Ok(format!("{}\n", serde_json::to_string_pretty(&obj)?));
    }
    Ok(out)
}

/// The plug-in test's lines and JSON (report "Plug-In HEVs": charge-depleting from a full charge,
/// utility-factor weighted with the charge-sustaining figures).
fn phev_lines(out: &mut String, obj: &mut Value, veh: &Vehicle, step: f64) -> Result<()> {
    let p = simcore::procedures::phev_test::run_phev_test(veh, step, &SimOptions::default())?;
    let (_, density) = veh.powertrain.fuel_properties();
    let (c, h, m) = p.fuel_gal_per_100mi(density);
    let wh = simcore::procedures::phev::j_per_m_to_wh_per_mi;
    let mi = |m: f64| m / simcore::units::M_PER_MILE;
    let _ = writeln!(
        out,
        "charge-depleting (UF-weighted, SAE J2841 fleet city/highway): city {:.2} mpg + {:.1} Wh/mi (wall {:.1}), highway {:.2} mpg + {:.1} Wh/mi (wall {:.1}), combined {:.2} mpg + {:.1} Wh/mi (wall {:.1})",
        100.0 / c,
        wh(p.city.part.electricity_dc_j_per_m),
        wh(p.city.part.electricity_ac_j_per_m),
        100.0 / h,
        wh(p.highway.part.electricity_dc_j_per_m),
        wh(p.highway.part.electricity_ac_j_per_m),
        100.0 / m,
        wh(p.combined.electricity_dc_j_per_m),
        wh(p.combined.electricity_ac_j_per_m),
    );
    let _ = writeln!(
        out,
        "  CD range: UDDS {:.1} mi ({} cycles, SOC {:.3} -> {:.3}, AER {:.1} mi, EAER {:.1} mi, UF {:.3}), HWFET {:.1} mi ({} cycles, AER {:.1} mi, EAER {:.1} mi, UF {:.3})",
        p.city.part.range.r_cdc_mi(),
        p.city.cycles.len(),
        p.city.soc.0,
        p.city.soc.1,
        mi(p.city.aer_m),
        mi(p.city.eaer_m),
        p.city.part.uf_cd,
        p.highway.part.range.r_cdc_mi(),
        p.highway.cycles.len(),
        mi(p.highway.aer_m),
        mi(p.highway.eaer_m),
        p.highway.part.uf_cd,
    );
    obj["charge_depleting"] = json!({
        "fuel_gal_per_100mi": { "city": c, "highway": h, "combined": m },
        "battery_wh_per_mi": {
            "city": wh(p.city.part.electricity_dc_j_per_m),
            "highway": wh(p.highway.part.electricity_dc_j_per_m),
            "combined": wh(p.combined.electricity_dc_j_per_m),
        },
        "wall_wh_per_mi": {
            "city": wh(p.city.part.electricity_ac_j_per_m),
            "highway": wh(p.highway.part.electricity_ac_j_per_m),
            "combined": wh(p.combined.electricity_ac_j_per_m),
        },
        "aer_mi": { "city": mi(p.city.aer_m), "highway": mi(p.highway.aer_m) },
        "eaer_mi": { "city": mi(p.city.eaer_m), "highway": mi(p.highway.eaer_m) },
        "utility_factor": { "city": p.city.part.uf_cd, "highway": p.highway.part.uf_cd },
        "cd_cycles": { "udds": p.city.cycles.len(), "hwfet": p.highway.cycles.len() },
        "cd_range_mi": { "udds": p.city.part.range.r_cdc_mi(), "hwfet": p.highway.part.range.r_cdc_mi() },
    });
    Ok(())
}

/// The BEV test's lines and JSON (SAE J1634 multi-cycle test from a full charge).
fn bev_lines(out: &mut String, obj: &mut Value, veh: &Vehicle, step: f64) -> Result<()> {
    let t = simcore::procedures::bev_test::run_bev_test(veh, step)?;
    let wh = simcore::procedures::phev::j_per_m_to_wh_per_mi;
    let mi = |m: f64| m / M_PER_MILE;
    let _ = writeln!(
        out,
        "SAE J1634 multi-cycle test: usable battery energy {:.2} kWh (SOC {:.3} -> {:.3}), recharge {:.2} kWh from the wall, {} segments, {:.1} mi driven",
        t.usable_battery_j / 3.6e6,
        t.soc.0,
        t.soc.1,
        t.recharge_ac_j / 3.6e6,
        t.segments.len(),
        mi(t.test_distance_m)
    );
    let _ = writeln!(
        out,
        "range: UDDS {:.1} mi, HWFET {:.1} mi, combined (55/45) {:.1} mi",
        mi(t.range_m.0),
        mi(t.range_m.1),
        mi(t.range_m.2)
    );
    let _ = writeln!(
        out,
        "consumption: UDDS {:.1} Wh/mi (wall {:.1}), HWFET {:.1} Wh/mi (wall {:.1}), combined {:.1} Wh/mi (wall {:.1})",
        wh(t.dc_j_per_m.0),
        wh(t.ac_j_per_m.0),
        wh(t.dc_j_per_m.1),
        wh(t.ac_j_per_m.1),
        wh(t.dc_j_per_m.2),
        wh(t.ac_j_per_m.2)
    );
    obj["bev_test"] = json!({
        "usable_battery_kwh": t.usable_battery_j / 3.6e6,
        "recharge_wall_kwh": t.recharge_ac_j / 3.6e6,
        "range_mi": { "udds": mi(t.range_m.0), "hwfet": mi(t.range_m.1), "combined": mi(t.range_m.2) },
        "battery_wh_per_mi": { "udds": wh(t.dc_j_per_m.0), "hwfet": wh(t.dc_j_per_m.1), "combined": wh(t.dc_j_per_m.2) },
        "wall_wh_per_mi": { "udds": wh(t.ac_j_per_m.0), "hwfet": wh(t.ac_j_per_m.1), "combined": wh(t.ac_j_per_m.2) },
        "test_distance_mi": mi(t.test_distance_m),
        "soc": [t.soc.0, t.soc.1],
        "segments": t.segments,
    });
    Ok(())
}

/// `cafesim size` of a BEV.
fn size_bev_text(spec: &VehicleSpec, base: &Path, json_out: bool) -> Result<String> {
    let r = sizing::bev::size_bev(spec, base)?;
    if json_out {
        return Ok(format!("{}\n", serde_json::to_string_pretty(&r)?));
    }
    let mut out = String::new();
    let _ = writeln!(
        out,
        "machine             {:.1} kW (US06 at the wheels {:.1} kW over 0.9; acceleration targets {:.1} kW)",
        r.motor_power_kw, r.us06_power_kw, r.acceleration_power_kw
    );
    let _ = writeln!(
        out,
        "battery             {:.2} kWh, {:.1} kW, {:.1} kg, ${:.0} (range on {:.1} Wh/mi adjusted, combined)",
        r.battery_energy_kwh, r.battery_power_kw, r.battery_mass_kg, r.battery_cost_usd, r.adjusted_wh_per_mi
    );
    let _ = writeln!(
        out,
        "curb / test / GVWR  {:.0} / {:.0} / {:.0} kg",
        r.curb_mass_kg, r.test_mass_kg, r.gvwr_kg
    );
    let _ = writeln!(
        out,
        "0-60 mph            {:.2} s (target {:.1})",
        r.zero_to_sixty_s, r.targets.zero_to_sixty_s
    );
    let _ = writeln!(
        out,
        "50-80 mph           {:.2} s (target {:.1})",
        r.fifty_to_eighty_s, r.targets.fifty_to_eighty_s
    );
    let _ = writeln!(
        out,
        "6 % grade           {:.1} mph (target {:.0})",
        r.grade_speed_mph,
        simcore::units::mps_to_mph(r.targets.grade_speed_mps)
    );
    let _ = writeln!(out, "top speed           {:.1} mph", r.top_speed_mph);
    let _ = writeln!(out, "binding constraint  {:?}", r.binding);
    let _ = writeln!(out, "passes:");
    for (i, p) in r.passes.iter().enumerate() {
        let _ = writeln!(
            out,
            "  {:>2}: machine {:>6.1} kW  battery {:>6.2} kWh {:>6.1} kW  test mass {:>5.0} kg",
            i + 1,
            p.motor_power_kw,
            p.battery_energy_kwh,
            p.battery_power_kw,
            p.test_mass_kg
        );
    }
    Ok(out)
}

/// `cafesim size`: returns the text to print.
pub fn size(path: &Path, json_out: bool) -> Result<String> {
    let spec = VehicleSpec::from_path(path)?;
    let base = path.parent().unwrap_or_else(|| Path::new("."));
    if matches!(
        spec.powertrain,
        simcore::vehicle::spec::PowertrainSpec::Bev(_)
    ) {
        return size_bev_text(&spec, base, json_out);
    }
    let (r, electric) = match spec.parallel() {
        Some(_) => {
            let (r, e) = sizing::parallel::size_parallel(&spec, base)?;
            (r, Some(e))
        }
        None => (sizing::size(&spec, base)?, None),
    };
    if json_out {
        let mut v = serde_json::to_value(&r)?;
        if let Some(e) = &electric {
            v["electric"] = serde_json::to_value(e)?;
        }
        return Ok(format!("{}\n", serde_json::to_string_pretty(&v)?));
    }
    let mut out = String::new();
    if let Some(e) = &electric {
        let _ = writeln!(
            out,
            "machine             {:.1} kW (sized to {:.1} kW at the wheels: {})",
            e.motor_power_kw,
            e.sizing_power_kw,
            if spec.powertrain.kind() == "parallel_phev" {
                "the US06's traction power"
            } else {
                "the UDDS's and HWFET's largest braking power"
            }
        );
        let _ = writeln!(
            out,
            "battery             {:.2} kWh, {:.1} kW{}",
            e.battery_energy_kwh,
            e.battery_power_kw,
            e.adjusted_wh_per_mi.map_or(String::new(), |w| format!(
                " (AER at {w:.1} Wh/mi adjusted, combined)"
            ))
        );
        let _ = writeln!(
            out,
            "engine floor        {:.1} kW (70 % of the {:.1} kW the conventional twin needs); {} pass(es)",
            0.7 * e.conventional_engine_kw,
            e.conventional_engine_kw,
            e.passes
        );
    } else if spec.powertrain.kind() != "conventional" {
        let _ = writeln!(
            out,
            "a {} vehicle is sized as its conventional twin (report \"Inheritance\"); the figures below are the twin's",
            spec.powertrain.kind()
        );
    }
    // What the grade and the top speed alone need, where the search worked them out (a hybrid's
    // search with its machine does not).
    let alone: Vec<String> = [
        ("grade alone needs", r.grade_power_kw),
        ("top speed", r.top_speed_power_kw),
    ]
    .into_iter()
    .filter_map(|(what, p)| p.map(|p| format!("{what} {p:.1} kW")))
    .collect();
    let _ = writeln!(
        out,
        "sized engine power  {:.1} kW{}",
        r.engine_power_kw,
        if alone.is_empty() {
            String::new()
        } else {
            format!(" ({})", alone.join(", "))
        }
    );
    let _ = writeln!(out, "engine mass         {:.1} kg", r.engine_mass_kg);
    let _ = writeln!(
        out,
        "curb / test / GVWR  {:.0} / {:.0} / {:.0} kg",
        r.curb_mass_kg, r.test_mass_kg, r.gvwr_kg
    );
    let _ = writeln!(out, "0-30 mph            {:.2} s", r.zero_to_thirty_s);
    let _ = writeln!(
        out,
        "0-60 mph            {:.2} s (target {:.1})",
        r.zero_to_sixty_s, r.targets.zero_to_sixty_s
    );
    let _ = writeln!(
        out,
        "50-80 mph           {:.2} s (target {:.1})",
        r.fifty_to_eighty_s, r.targets.fifty_to_eighty_s
    );
    let _ = writeln!(
        out,
        "6 % grade           {:.1} mph at {:.0} kg (target {:.0})",
        r.grade_speed_mph,
        r.grade_mass_kg,
        mps_to_mph(r.targets.grade_speed_mps)
    );
    let _ = writeln!(
        out,
        "top speed           {:.1} mph{}",
        r.top_speed_mph,
        r.targets
            .min_top_speed_mps
            .map_or(String::new(), |v| format!(
                " (more than {:.0})",
                mps_to_mph(v)
            ))
    );
    let _ = writeln!(out, "binding constraint  {:?}", r.binding);
    let _ = writeln!(out, "iterations:");
    for (i, it) in r.iterations.iter().enumerate() {
        let _ = writeln!(
            out,
            "  {:>2}: {:>6.1} kW  {:>6.0} kg  0-60 {:>5.2} s  50-80 {:>5.2} s",
            i + 1,
            it.engine_power_kw,
            it.test_mass_kg,
            it.zero_to_sixty_s,
            it.fifty_to_eighty_s
        );
    }
    Ok(out)
}

/// `cafesim plan`: validates and expands a study and prints its counts.
pub fn plan(path: &Path, json_out: bool) -> Result<String> {
    let t0 = std::time::Instant::now();
    let study = crate::study::load(path)?;
    let variants = study.variants.len();
    let references = study.references();
    let cycles = variants * study.cycles_per_variant();
    let jobs = references + variants;
    // Variants and references per powertrain, in the study's order.
    let pt = crate::study::Dim::Powertrain as usize;
    let per_powertrain: Vec<(String, usize, usize)> = study.names[pt]
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let of = study.variants.iter().filter(|v| v.dims[pt] as usize == i);
            let n = of.clone().count();
            let refs = of.filter(|v| v.reference.is_none()).count();
            (name.clone(), n, refs)
        })
        .collect();
    if json_out {
        return Ok(format!(
            "{}\n",
            serde_json::to_string_pretty(&json!({
                "study": study.name,
                "study_hash": format!("{:016x}", study.hash),
                "variants": variants,
                "references": references,
                "dependents": variants - references,
                "jobs": { "sizing": references, "simulation": variants, "total": jobs },
                "cycles": cycles,
                "procedures": study.procedures.iter().map(|p| p.to_string()).collect::<Vec<_>>(),
                "powertrains": per_powertrain.iter().map(|(name, n, refs)| json!({
                    "powertrain": name, "variants": n, "references": refs,
                })).collect::<Vec<_>>(),
            }))?
        ));
    }
    let mut out = String::new();
    let _ = writeln!(out, "study        {} ({:016x})", study.name, study.hash);
    let _ = writeln!(out, "variants     {variants}");
    let _ = writeln!(out, "references   {references} (sized)");
    let _ = writeln!(
        out,
        "dependents   {} (inherit their reference's sized values)",
        variants - references
    );
    for (name, n, refs) in &per_powertrain {
        let _ = writeln!(out, "  {name:<10} {n} variants, {refs} sized");
    }
    let _ = writeln!(
        out,
        "jobs         {jobs} ({references} sizing + {variants} simulation)"
    );
    // A hybrid's charge-sustaining procedure drives each cycle until its SOC balances (SAE J1711),
    // and a plug-in's test drives charge-depleting cycles from a full charge: the count is a floor.
    let hybrids = per_powertrain
        .iter()
        .any(|(name, n, _)| *n > 0 && simcore::variant::is_charge_sustaining(name));
    let _ = writeln!(
        out,
        "cycles       {}{cycles} ({} per variant{})",
        if hybrids { "at least " } else { "" },
        study.cycles_per_variant(),
        if hybrids {
            "; charge-sustaining hybrids drive each cycle again until their SOC balances, plug-ins drive charge-depleting cycles from a full charge"
        } else {
            ""
        }
    );
    let _ = writeln!(out, "planned in   {:.2} s", t0.elapsed().as_secs_f64());
    Ok(out)
}

/// `cafesim run`: runs a study in this process, storing results in `DATA/store`, then writes
/// `DATA/results.csv`. A stopped run resumes: stored results are not run again.
pub fn run(path: &Path, data: &Path, workers: Option<usize>, step: f64) -> Result<String> {
    let text = simcore::input::read_text(path)?;
    let study = crate::study::expand(&path.display().to_string(), &text)?;
    let threads =
        workers.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    std::fs::create_dir_all(data).with_context(|| format!("creating {}", data.display()))?;
    let store = crate::store::Store::open(
        data,
        &study.name,
        study.hash,
        &text,
        crate::store::Access::Create,
    )?;
    let t0 = std::time::Instant::now();
    let (summary, store) = crate::local::run_study(&study, store, threads, step)?;
    let secs = t0.elapsed().as_secs_f64();
    let out = data.join("results.csv");
    crate::local::write_csv(&study, store, &out)?;
    let cycles = summary.ran * study.cycles_per_variant();
    Ok(format!(
        "{}: {} variants ({} sized); ran {} jobs on {threads} threads in {secs:.1} s ({:.0} jobs/s, {:.0} cycles/s), {} already stored, {} conflicting results quarantined; results in {}\n",
        study.name,
        study.variants.len(),
        study.references(),
        summary.ran,
        summary.ran as f64 / secs.max(1e-9),
        cycles as f64 / secs.max(1e-9),
        summary.resumed,
        summary.conflicts,
        out.display()
    ))
}

/// Opens the store of `data` for reading, with the study it was created for.
fn open_store(data: &Path) -> Result<(crate::study::Study, crate::store::Store)> {
    let (text, store) = crate::store::Store::open_stored(data, crate::store::Access::Read)?;
    let study = crate::study::expand("(the study stored with the run)", &text)?;
    Ok((study, store))
}

/// `cafesim status`: how far the run of `data` is.
pub fn status(data: &Path) -> Result<String> {
    let (study, store) = open_store(data)?;
    let (mut stored, mut refs_done) = (0usize, 0usize);
    let store = store.scan(|i, _| -> Result<()> {
        stored += 1;
        if study
            .variants
            .get(i as usize)
            .is_some_and(|v| v.reference.is_none())
        {
            refs_done += 1;
        }
        Ok(())
    })?;
    let (blocked, failures): (Vec<_>, Vec<_>) = store
        .failures()?
        .into_iter()
        .partition(|(_, why)| why.starts_with(crate::server::event_loop::BLOCKED));
    let mut s = format!(
        "study {} ({:016x}): {} of {} variants stored ({} of {} references), {} quarantined; in the last run {} failed, {} blocked by a failed reference\n",
        study.name,
        study.hash,
        stored,
        study.variants.len(),
        refs_done,
        study.references(),
        store.quarantined()?,
        failures.len(),
        blocked.len()
    );
    for (idx, why) in failures.iter().chain(&blocked).take(40) {
        let key = study
            .variants
            .get(*idx as usize)
            .map_or_else(|| format!("#{idx}"), |v| study.key(v).to_string());
        s.push_str(&format!("  failed {key}: {why}\n"));
    }
    Ok(s)
}

/// `cafesim export`: writes the stored results of `data` as CSV.
pub fn export(data: &Path, format: &str, out: &Path) -> Result<String> {
    if format != "csv" {
        anyhow::bail!("--format `{format}`: only csv is written");
    }
    let (study, store) = open_store(data)?;
    let rows = crate::local::write_csv(&study, store, out)?;
    Ok(format!(
        "{} rows written to {} ({} of {} variants stored)\n",
        rows,
        out.display(),
        rows,
        study.variants.len()
    ))
}
