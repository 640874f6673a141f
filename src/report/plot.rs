//! `--plot out.svg`: d_euc over each whole walk (the paper's Figures 5, 7
//! and 9) and over one cycle (Figures 6, 8 and 10), phase boundaries marked,
//! each above a footfall diagram of the same time span: a lane per leg, a bar
//! where its foot is on the ground (debounced contacts, as the balance
//! controller saw them), so a leg that lifts early, lands late or chatters
//! is seen beside the error it causes.

use plotters::prelude::*;

use crate::run::{Segment, TraceRow, WalkWindow};

const PANEL_W: u32 = 640;
const PANEL_H: u32 = 300;
/// The footfall diagram under each panel: six lanes, leg 1 on top.
const FEET_H: u32 = 160;
/// The colour of a foot on the ground.
pub const STANCE: RGBColor = RGBColor(60, 60, 60);

/// One stretch of time a foot spent on the ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stance {
    /// 0 for leg 1.
    pub leg: usize,
    /// From and to, s from the start of the span.
    pub from: f64,
    pub to: f64,
}

/// Each foot's stretches on the ground during walk `walk_no` (its walk
/// segment, not the settle hold), between `t0` and `t1` s after the walk's
/// `start`, with times from `t0`. A stretch runs from the first period its
/// foot is down to the first it is up (or the span's last period).
pub fn stances(rows: &[TraceRow], walk_no: u16, start: f64, t0: f64, t1: f64) -> Vec<Stance> {
    let mut out = Vec::new();
    let mut open: [Option<f64>; 6] = [None; 6];
    let mut last = 0.0;
    for r in rows
        .iter()
        .filter(|r| r.walk == walk_no && r.segment == Segment::Walk)
    {
        let t = r.t - start;
        if t < t0 || t >= t1 {
            continue;
        }
        let t = t - t0;
        last = t;
        for (leg, &down) in r.contacts.iter().enumerate() {
            match (open[leg], down) {
                (None, true) => open[leg] = Some(t),
                (Some(from), false) => {
                    out.push(Stance { leg, from, to: t });
                    open[leg] = None;
                }
                _ => {}
            }
        }
    }
    for (leg, from) in open.iter().enumerate() {
        if let Some(from) = *from {
            out.push(Stance {
                leg,
                from,
                to: last,
            });
        }
    }
    out
}

/// Draws one row of two panels per walk into an SVG string.
pub fn svg(rows: &[TraceRow], windows: &[WalkWindow]) -> Result<String, String> {
    let mut text = String::new();
    {
        let height = (PANEL_H + FEET_H) * windows.len().max(1) as u32;
        let root = SVGBackend::with_string(&mut text, (2 * PANEL_W, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let rows_of = root.split_evenly((windows.len().max(1), 2));
        for (i, w) in windows.iter().enumerate() {
            let walk_no = (i + 1) as u16;
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.walk == walk_no && r.segment == Segment::Walk && r.d_euc.is_finite())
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
            let (top, bottom) = rows_of[2 * i].split_vertically(PANEL_H);
            panel(
                &top,
                &format!("{}: d_euc over the walk", w.gait),
                &pts,
                total,
                &whole,
            )?;
            feet(
                &bottom,
                &stances(rows, walk_no, w.start, 0.0, total),
                total,
                &whole,
            )?;
            let (top, bottom) = rows_of[2 * i + 1].split_vertically(PANEL_H);
            panel(
                &top,
                &format!("{}: d_euc over cycle {}", w.gait, mid + 1),
                &one,
                w.cycle_time,
                &w.boundaries,
            )?;
            feet(
                &bottom,
                &stances(rows, walk_no, w.start, c0, c1),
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

/// The footfall diagram: leg k's lane is centred at 6 − k, so leg 1 is on top.
fn feet<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    stances: &[Stance],
    t_max: f64,
    boundaries: &[f64],
) -> Result<(), String> {
    let mut chart = ChartBuilder::on(area)
        .margin_left(10)
        .margin_right(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..t_max.max(1e-3), -0.5..5.5)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("time (s): feet on the ground")
        .y_labels(6)
        .y_label_formatter(&|y: &f64| {
            let lane = y.round();
            if (0.0..6.0).contains(&lane) && (y - lane).abs() < 1e-9 {
                format!("leg {}", 6 - lane as usize)
            } else {
                String::new()
            }
        })
        .disable_mesh()
        .draw()
        .map_err(|e| e.to_string())?;
    for &b in boundaries {
        chart
            .draw_series(LineSeries::new(
                [(b, -0.5), (b, 5.5)],
                RGBColor(200, 200, 200),
            ))
            .map_err(|e| e.to_string())?;
    }
    chart
        .draw_series(stances.iter().map(|s| {
            let lane = (5 - s.leg) as f64;
            Rectangle::new([(s.from, lane - 0.3), (s.to, lane + 0.3)], STANCE.filled())
        }))
        .map_err(|e| e.to_string())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A trace row of walk 1 at `t` (segment 1) with feet `down`.
    fn row(t: f64, segment: Segment, down: [bool; 6]) -> TraceRow {
        TraceRow {
            t,
            segment,
            walk: 1,
            phase: 1,
            cog: [0.0; 2],
            centroid: [0.0; 2],
            d: [0.0; 2],
            d_euc: 0.001,
            margin: 0.05,
            trunk: [0.0; 6],
            targets: [[0.0; 3]; 6],
            angles: [[0.0; 3]; 6],
            contacts: down,
            servo: None,
        }
    }

    const UP: [bool; 6] = [false, true, true, true, true, true];
    const DOWN: [bool; 6] = [true; 6];

    /// Leg 1 down, up, down again: two stretches, the second closed by the
    /// walk's last period; the settle hold after it and the time before the
    /// span are not drawn.
    fn trace() -> Vec<TraceRow> {
        vec![
            row(10.0, Segment::Walk, DOWN),
            row(10.1, Segment::Walk, DOWN),
            row(10.2, Segment::Walk, UP),
            row(10.3, Segment::Walk, DOWN),
            row(10.4, Segment::Walk, DOWN),
            row(10.5, Segment::Settle, UP),
        ]
    }

    #[test]
    fn stances_run_from_touchdown_to_lift() {
        let s = stances(&trace(), 1, 10.0, 0.0, 1.0);
        let leg1: Vec<(f64, f64)> = s
            .iter()
            .filter(|s| s.leg == 0)
            .map(|s| (s.from, s.to))
            .collect();
        assert_eq!(leg1.len(), 2);
        assert!((leg1[0].0 - 0.0).abs() < 1e-9 && (leg1[0].1 - 0.2).abs() < 1e-9);
        assert!((leg1[1].0 - 0.3).abs() < 1e-9 && (leg1[1].1 - 0.4).abs() < 1e-9);
        // The other five legs stood throughout: one stretch each.
        assert_eq!(s.len(), 2 + 5);
        // A window from 0.25 s: leg 1's second stretch only, from its start.
        let later = stances(&trace(), 1, 10.0, 0.25, 1.0);
        let first = later.iter().find(|s| s.leg == 0).unwrap();
        assert!((first.from - 0.05).abs() < 1e-9, "{first:?}");
        assert!(stances(&trace(), 2, 10.0, 0.0, 1.0).is_empty(), "no walk 2");
    }

    /// Every stretch is drawn as one bar, in both spans of the walk.
    #[test]
    fn the_svg_draws_a_bar_per_stance() {
        let window = WalkWindow {
            gait: "g".into(),
            start: 10.0,
            cycle_time: 0.5,
            cycles: 1,
            boundaries: vec![0.0, 0.25, 0.5],
        };
        let svg = svg(&trace(), &[window]).unwrap();
        let bars = svg.matches("fill=\"#3C3C3C\"").count();
        // Whole walk (0–0.5 s) and its one cycle (the same span): 7 each.
        assert_eq!(bars, 2 * 7, "{svg}");
        assert!(svg.contains("g: d_euc over the walk"));
        assert!(
            svg.contains("\nleg 1\n") && svg.contains("\nleg 6\n"),
            "lane labels"
        );
    }
}
