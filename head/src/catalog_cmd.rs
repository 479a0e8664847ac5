//! `cafesim catalog`: prints the technology catalog as tables or JSON, and writes an engine's
//! generated map.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{bail, Context, Result};
use serde_json::{json, Value};
use simcore::catalog::classes::{ClassData, Performance, VehicleClass};
use simcore::catalog::levels::{Fleet, LevelEffect};
use simcore::catalog::{engines, transmissions};
use simcore::components::gearbox::GearboxKind;
use simcore::units::{radps_to_rpm, PA_PER_BAR};

/// What `cafesim catalog` lists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Listing {
    /// Engines of Tables 64 and 67.
    Engines,
    /// Transmissions of Table 56.
    Transmissions,
    /// Vehicle classes.
    Classes,
    /// Technology levels.
    Levels,
}

fn kind_name(k: GearboxKind) -> String {
    match k {
        GearboxKind::Automatic(l) => format!("automatic ({l:?})"),
        GearboxKind::Dct => "dual clutch".into(),
        GearboxKind::Manual => "manual".into(),
        GearboxKind::Cvt(c) => format!("CVT ({c:?})"),
    }
}

fn engines_json() -> Result<Vec<Value>> {
    let mut rows = Vec::new();
    for name in engines::names()? {
        let e = engines::get(&name)?;
        let mut row = json!({
            "name": e.name,
            "fleet": e.fleet,
            "technology": e.technology,
            "ref_peak_power_kw": e.ref_peak_power_kw,
            "ref_displacement_l": e.ref_displacement_l,
            "turbo_max_boost": e.boost,
            "idle_fuel_kg_per_h": e.idle_fuel_kg_per_h,
        });
        if let Ok(map) = engines::map(&name) {
            let (eff, w, t) = map.peak_efficiency();
            row["map"] = json!({
                "peak_power_kw": map.peak_power_w() / 1000.0,
                "peak_torque_nm": map.peak_torque_nm(),
                "peak_efficiency": eff,
                "peak_efficiency_rpm": radps_to_rpm(w),
                "peak_efficiency_bmep_bar": 4.0 * std::f64::consts::PI * t / map.displacement_m3 / PA_PER_BAR,
                "idle_fuel_kg_per_h": map.idle_fuel_kgps * 3600.0,
            });
        }
        rows.push(row);
    }
    Ok(rows)
}

fn transmissions_json() -> Result<Vec<Value>> {
    transmissions::names()
        .into_iter()
        .map(|n| {
            let t = transmissions::get(n)?;
            let span = t.ratios.iter().cloned().fold(0.0, f64::max)
                / t.ratios.iter().cloned().fold(f64::INFINITY, f64::min);
            Ok(json!({
                "name": t.name,
                "kind": kind_name(t.kind),
                "gears": if t.kind.is_cvt() { 0 } else { t.ratios.len() },
                "ratios": t.ratios,
                "span": span,
            }))
        })
        .collect()
}

fn classes_json() -> Result<Vec<Value>> {
    let mut rows = Vec::new();
    for c in VehicleClass::ALL {
        for p in [Performance::Base, Performance::Premium] {
            let d = ClassData::get(c, p)?;
            rows.push(json!({
                "class": c.key(),
                "performance": p.table_label(),
                "cd": d.cd,
                "frontal_area_m2": d.frontal_area_m2,
                "wheel_radius_m": d.wheel_radius_m,
                "glider_kg": d.glider.total_kg(),
                "glider": d.glider,
                "accessory_w": d.accessory_conventional_w,
                "target_0_60_s": d.target_0_60_s,
                "target_50_80_s": d.target_50_80_s,
            }));
        }
    }
    Ok(rows)
}

fn levels_json() -> Result<Vec<Value>> {
    let mut rows = Vec::new();
    for fleet in [Fleet::LightDuty, Fleet::Hdpuv] {
        for e in LevelEffect::all(fleet)? {
            rows.push(json!({
                "level": e.level.to_string(),
                "fleet": fleet,
                "reduction_pct": e.reduction * 100.0,
                "inherits_sizing": e.inherits_sizing,
            }));
        }
    }
    Ok(rows)
}

/// Prints a plain table of the rows' scalar fields.
fn table(rows: &[Value], columns: &[&str]) -> String {
    let cell = |v: &Value| match v {
        Value::Null => "-".to_string(),
        Value::Number(n) => n.as_f64().map_or_else(
            || n.to_string(),
            |f| format!("{}", (f * 1000.0).round() / 1000.0),
        ),
        Value::String(s) => s.clone(),
        Value::Array(a) => a
            .iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(" "),
        other => other.to_string(),
    };
    let grid: Vec<Vec<String>> = rows
        .iter()
        .map(|r| columns.iter().map(|c| cell(&r[*c])).collect())
        .collect();
    let widths: Vec<usize> = (0..columns.len())
        .map(|i| {
            grid.iter()
                .map(|r| r[i].chars().count())
                .chain([columns[i].len()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut out = String::new();
    let line = |out: &mut String, cells: &[String]| {
        let s: Vec<String> = cells
            .iter()
            .zip(&widths)
            .map(|(c, w)| format!("{c:<w$}"))
            .collect();
        let _ = writeln!(out, "{}", s.join("  ").trim_end());
    };
    line(
        &mut out,
        &columns.iter().map(|c| c.to_string()).collect::<Vec<_>>(),
    );
    for r in &grid {
        line(&mut out, r);
    }
    out
}

/// `cafesim catalog engines|transmissions|classes|levels [--json]`.
pub fn list(what: Listing, json_out: bool) -> Result<String> {
    let (rows, columns): (Vec<Value>, &[&str]) = match what {
        Listing::Engines => (
            engines_json()?,
            &[
                "name",
                "ref_peak_power_kw",
                "ref_displacement_l",
                "turbo_max_boost",
                "idle_fuel_kg_per_h",
                "technology",
            ],
        ),
        Listing::Transmissions => (
            transmissions_json()?,
            &["name", "kind", "gears", "span", "ratios"],
        ),
        Listing::Classes => (
            classes_json()?,
            &[
                "class",
                "performance",
                "cd",
                "frontal_area_m2",
                "wheel_radius_m",
                "glider_kg",
                "accessory_w",
                "target_0_60_s",
                "target_50_80_s",
            ],
        ),
        Listing::Levels => (
            levels_json()?,
            &["level", "fleet", "reduction_pct", "inherits_sizing"],
        ),
    };
    if json_out {
        return Ok(format!("{}\n", serde_json::to_string_pretty(&rows)?));
    }
    Ok(table(&rows, columns))
}

/// `cafesim catalog engine NAME [--map FILE.csv] [--plot FILE.png]`: writes the generated map (long
/// CSV: speed_rpm, torque_nm, fuel_gps with the full-load and closed-throttle curves) and/or a PNG
/// of its BSFC map with the full-load curve.
pub fn engine(name: &str, map_out: Option<&Path>, plot_out: Option<&Path>) -> Result<String> {
    let map = engines::map(name)?;
    if map_out.is_none() && plot_out.is_none() {
        bail!("say what to write: --map FILE.csv and/or --plot FILE.png");
    }
    let (eff, w, _) = map.peak_efficiency();
    let mut out = format!(
        "{name}: {:.1} kW, {:.1} N·m, peak efficiency {:.1} % at {:.0} rpm\n",
        map.peak_power_w() / 1000.0,
        map.peak_torque_nm(),
        eff * 100.0,
        radps_to_rpm(w),
    );
    if let Some(path) = map_out {
        std::fs::write(path, map.to_csv_string())
            .with_context(|| format!("writing {}", path.display()))?;
        let _ = writeln!(out, "map written to {}", path.display());
    }
    if let Some(path) = plot_out {
        crate::plot::bsfc_png(&map, path)?;
        let _ = writeln!(out, "plot written to {}", path.display());
    }
    Ok(out)
}
