//! PNG plot of an engine map: brake specific fuel consumption over speed and BMEP as coloured cells,
//! the full-load and closed-throttle curves, and the peak-efficiency point.

use std::path::Path;
use std::sync::Once;

use anyhow::{anyhow, Result};
use plotters::prelude::*;
use simcore::components::engine_map::EngineMap;
use simcore::units::{radps_to_rpm, PA_PER_BAR};

/// BSFC range of the colour scale (g/kWh): from a very good to a poor operating point.
const BSFC_RANGE: (f64, f64) = (200.0, 450.0);

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font ships inside a crate, so no system font is needed.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

fn colour(bsfc: f64) -> RGBColor {
    let f = ((bsfc - BSFC_RANGE.0) / (BSFC_RANGE.1 - BSFC_RANGE.0)).clamp(0.0, 1.0);
    // Blue (good) through green and yellow to red (poor).
    let (r, g, b) = if f < 0.5 {
        let t = f / 0.5;
        (0.0, 0.3 + 0.7 * t, 1.0 - t)
    } else {
        let t = (f - 0.5) / 0.5;
        (t, 1.0 - 0.7 * t, 0.0)
    };
    RGBColor((r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8)
}

/// Draws the BSFC map of `map` into `path` (PNG, 900 × 600).
pub fn bsfc_png(map: &EngineMap, path: &Path) -> Result<()> {
    register_font();
    let err = |e: String| anyhow!("plotting {}: {e}", path.display());
    let bmep = |t: f64| 4.0 * std::f64::consts::PI * t / map.displacement_m3 / PA_PER_BAR;
    let rpm_max = radps_to_rpm(map.max_speed_radps);
    let bmep_max = map.wot_torque_nm.iter().cloned().fold(0.0, f64::max);
    let bmep_top = (bmep(bmep_max) * 1.1).ceil();
    let bmep_bottom = map.ctt_torque_nm.iter().cloned().fold(0.0, f64::min);
    let bmep_bottom = bmep(bmep_bottom).floor();
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let (chart_area, legend_area) = root.split_horizontally(800);
    let (eff, w_best, t_best) = map.peak_efficiency();
    let title = format!(
        "{}: BSFC (g/kWh), {:.0} kW, {:.2} L, peak efficiency {:.1} %",
        map.name,
        map.peak_power_w() / 1000.0,
        map.displacement_m3 * 1000.0,
        eff * 100.0
    );
    let mut chart = ChartBuilder::on(&chart_area)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..rpm_max, bmep_bottom..bmep_top)
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("engine speed (rpm)")
        .y_desc("BMEP (bar)")
        .draw()
        .map_err(|e| err(e.to_string()))?;
    // Coloured cells below the full-load curve.
    let (nx, ny) = (120, 80);
    let mut cells = Vec::with_capacity(nx * ny);
    for i in 0..nx {
        let n0 = rpm_max * i as f64 / nx as f64;
        let n1 = rpm_max * (i + 1) as f64 / nx as f64;
        let w = simcore::units::rpm_to_radps(0.5 * (n0 + n1));
        if w < map.idle_speed_radps {
            continue;
        }
        let wot = map.wot_torque_at(w);
        for j in 0..ny {
            let b0 = bmep_top * j as f64 / ny as f64;
            let b1 = bmep_top * (j + 1) as f64 / ny as f64;
            let t =
                0.5 * (b0 + b1) * PA_PER_BAR * map.displacement_m3 / (4.0 * std::f64::consts::PI);
            if t > wot || t <= 0.0 {
                continue;
            }
            cells.push(Rectangle::new(
                [(n0, b0), (n1, b1)],
                colour(map.bsfc_g_per_kwh(w, t)).filled(),
            ));
        }
    }
    chart.draw_series(cells).map_err(|e| err(e.to_string()))?;
    let curve = |v: &[f64]| -> Vec<(f64, f64)> {
        map.speed_radps
            .iter()
            .zip(v)
            .map(|(w, t)| (radps_to_rpm(*w), bmep(*t)))
            .collect()
    };
    chart
        .draw_series(LineSeries::new(
            curve(&map.wot_torque_nm),
            BLACK.stroke_width(3),
        ))
        .map_err(|e| err(e.to_string()))?
        .label("full load")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(3)));
    if map.turbo {
        chart
            .draw_series(LineSeries::new(
                curve(&map.na_torque_nm),
                BLACK.stroke_width(1),
            ))
            .map_err(|e| err(e.to_string()))?
            .label("naturally aspirated line")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    }
    chart
        .draw_series(LineSeries::new(
            curve(&map.ctt_torque_nm),
            BLUE.stroke_width(2),
        ))
        .map_err(|e| err(e.to_string()))?
        .label("closed throttle")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
    chart
        .draw_series([
            Circle::new((radps_to_rpm(w_best), bmep(t_best)), 7, BLACK.filled()),
            Circle::new((radps_to_rpm(w_best), bmep(t_best)), 4, WHITE.filled()),
        ])
        .map_err(|e| err(e.to_string()))?
        .label("peak efficiency")
        .legend(|(x, y)| Circle::new((x + 10, y), 5, BLACK.filled()));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(|e| err(e.to_string()))?;
    // Colour scale.
    let mut bar = ChartBuilder::on(&legend_area)
        .margin_top(40)
        .margin_bottom(50)
        .y_label_area_size(45)
        .build_cartesian_2d(0.0..1.0, BSFC_RANGE.0..BSFC_RANGE.1)
        .map_err(|e| err(e.to_string()))?;
    bar.configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .y_desc("g/kWh")
        .draw()
        .map_err(|e| err(e.to_string()))?;
    let steps = 50;
    bar.draw_series((0..steps).map(|k| {
        let b0 = BSFC_RANGE.0 + (BSFC_RANGE.1 - BSFC_RANGE.0) * k as f64 / steps as f64;
        let b1 = BSFC_RANGE.0 + (BSFC_RANGE.1 - BSFC_RANGE.0) * (k + 1) as f64 / steps as f64;
        Rectangle::new([(0.0, b0), (1.0, b1)], colour(0.5 * (b0 + b1)).filled())
    }))
    .map_err(|e| err(e.to_string()))?;
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}
