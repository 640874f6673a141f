//! `--plot out.svg`: d_euc over each whole walk (the paper's Figures 5, 7
//! and 9) and over one cycle (Figures 6, 8 and 10), phase boundaries marked.

use plotters::prelude::*;

use crate::engine::{TraceRow, WalkWindow};

const PANEL_W: u32 = 640;
const PANEL_H: u32 = 300;

/// Draws one row of two panels per walk into an SVG string.
pub fn svg(rows: &[TraceRow], windows: &[WalkWindow]) -> Result<String, String> {
    let mut text = String::new();
    {
        let height = PANEL_H * windows.len().max(1) as u32;
        let root = SVGBackend::with_string(&mut text, (2 * PANEL_W, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let rows_of = root.split_evenly((windows.len().max(1), 2));
        for (i, w) in windows.iter().enumerate() {
            let walk_no = (i + 1) as u16;
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.walk == walk_no && r.segment == 1 && r.d_euc.is_finite())
                .map(|r| (r.t - w.start, r.d_euc * 1e3))
                .collect();
            let total = w.cycle_time * f64::from(w.cycles);
            let whole: Vec<f64> = (0..w.cycles)
                .flat_map(|c| {
                    w.boundaries
                        .iter()
                        .map(move |b| b + f64::from(c) * w.cycle_time)
                })
                .collect();
            // The middle cycle, shown from its own start.
            let mid = w.cycles / 2;
            let (c0, c1) = (
                f64::from(mid) * w.cycle_time,
                f64::from(mid + 1) * w.cycle_time,
            );
            let one: Vec<(f64, f64)> = pts
                .iter()
                .filter(|(t, _)| *t >= c0 && *t < c1)
                .map(|(t, d)| (t - c0, *d))
                .collect();
            panel(
                &rows_of[2 * i],
                &format!("{}: d_euc over the walk", w.gait),
                &pts,
                total,
                &whole,
            )?;
            panel(
                &rows_of[2 * i + 1],
                &format!("{}: d_euc over cycle {}", w.gait, mid + 1),
                &one,
                w.cycle_time,
                &w.boundaries,
            )?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(text)
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    pts: &[(f64, f64)],
    t_max: f64,
    boundaries: &[f64],
) -> Result<(), String> {
    let y_max = pts.iter().map(|p| p.1).fold(1.0, f64::max) * 1.1;
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..t_max.max(1e-3), 0.0..y_max)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc("d_euc (mm)")
        .disable_x_mesh()
        .draw()
        .map_err(|e| e.to_string())?;
    for &b in boundaries {
        chart
            .draw_series(LineSeries::new(
                [(b, 0.0), (b, y_max)],
                RGBColor(200, 200, 200),
            ))
            .map_err(|e| e.to_string())?;
    }
    chart
        .draw_series(LineSeries::new(pts.iter().copied(), &BLUE))
        .map_err(|e| e.to_string())?;
    Ok(())
}
