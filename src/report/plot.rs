//! `--plot out.svg`: d_euc over each whole walk (the paper's Figures 5, 7
//! and 9) and over one cycle (Figures 6, 8 and 10), phase boundaries marked,
//! each above a footfall diagram of the same time span: a lane per leg, a bar
//! where its foot is on the ground (debounced contacts, as the balance
//! controller saw them), so a leg that lifts early, lands late or chatters
//! is seen beside the error it causes.

use plotters::prelude::*;

use crate::run::{Segment, TraceRow, TraceSink, WalkWindow};

const PANEL_W: u32 = 640;
const PANEL_H: u32 = 300;
/// The footfall diagram under each panel: six lanes, leg 1 on top.
const FEET_H: u32 = 160;
/// The colour of a foot on the ground.
pub const STANCE: RGBColor = RGBColor(60, 60, 60);

/// Points kept of a walk's whole span: past this many, every other point
/// goes and only every second row after it is kept (then every fourth, …),
/// so a plot of any walk holds at most this many, evenly spaced. The middle
/// cycle's panel keeps every row.
pub const MAX_POINTS: usize = 8192;

/// What a plot needs of a walk's trace row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotRow {
    pub t: f64,
    /// Walk number from 1.
    pub walk: u16,
    pub d_euc: f64,
    pub contacts: [bool; 6],
}

impl From<&TraceRow> for PlotRow {
    fn from(r: &TraceRow) -> PlotRow {
        PlotRow {
            t: r.t,
            walk: r.walk,
            d_euc: r.d_euc,
            contacts: r.contacts,
        }
    }
}

/// A plot's points, collected as a trace sink while the run goes: memory
/// stays bounded however long the walks are.
#[derive(Debug, Clone)]
pub struct Points {
    windows: Vec<WalkWindow>,
    walks: Vec<WalkPoints>,
}

#[derive(Debug, Clone, Default)]
struct WalkPoints {
    /// The whole walk, one row every `stride`.
    whole: Vec<PlotRow>,
    stride: u64,
    seen: u64,
    /// Every row of the middle cycle.
    middle: Vec<PlotRow>,
}

impl Points {
    pub fn new(windows: &[WalkWindow]) -> Points {
        Points {
            windows: windows.to_vec(),
            walks: vec![
                WalkPoints {
                    stride: 1,
                    ..WalkPoints::default()
                };
                windows.len()
            ],
        }
    }

    /// The points of a trace kept whole.
    pub fn of_trace(rows: &[TraceRow], windows: &[WalkWindow]) -> Points {
        let mut p = Points::new(windows);
        for r in rows {
            p.row(r);
        }
        p
    }

    /// The rows kept of walk `walk_no`'s whole span.
    pub fn whole(&self, walk_no: u16) -> &[PlotRow] {
        self.walks
            .get(usize::from(walk_no).wrapping_sub(1))
            .map_or(&[], |w| &w.whole)
    }
}

impl TraceSink for Points {
    fn row(&mut self, r: &TraceRow) {
        let i = usize::from(r.walk).wrapping_sub(1);
        let (Segment::Walk, Some(w), Some(p)) =
            (r.segment, self.windows.get(i), self.walks.get_mut(i))
        else {
            return;
        };
        let row = PlotRow::from(r);
        let (c0, c1) = middle_cycle(w);
        let t = r.t - w.start;
        if t >= c0 && t < c1 {
            p.middle.push(row);
        }
        if p.seen % p.stride == 0 {
            p.whole.push(row);
            if p.whole.len() > MAX_POINTS {
                let mut k = 0;
                p.whole.retain(|_| {
                    k += 1;
                    k % 2 == 1
                });
                p.stride *= 2;
            }
        }
        p.seen += 1;
    }
}

/// Most grey lines drawn across a whole walk's panel: a walk of more
/// cycles than this shows only the start of every n-th cycle, so a long
/// walk's plot is not mostly boundary lines.
pub const MAX_BOUNDARIES: u32 = 200;

/// The phase boundaries drawn across a whole walk, s from its start.
fn whole_boundaries(w: &WalkWindow) -> Vec<f64> {
    let per_cycle = w.boundaries.len() as u32;
    if w.cycles.saturating_mul(per_cycle) <= MAX_BOUNDARIES {
        return (0..w.cycles)
            .flat_map(|c| {
                w.boundaries
                    .iter()
                    .map(move |b| b + f64::from(c) * w.cycle_time)
            })
            .collect();
    }
    let every = w.cycles.div_ceil(MAX_BOUNDARIES);
    (0..=w.cycles)
        .step_by(every as usize)
        .map(|c| f64::from(c) * w.cycle_time)
        .collect()
}

/// The middle cycle of a walk, s from its start.
fn middle_cycle(w: &WalkWindow) -> (f64, f64) {
    let mid = w.cycles / 2;
    (
        f64::from(mid) * w.cycle_time,
        f64::from(mid + 1) * w.cycle_time,
    )
}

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
pub fn stances(rows: &[PlotRow], walk_no: u16, start: f64, t0: f64, t1: f64) -> Vec<Stance> {
    let mut out = Vec::new();
    let mut open: [Option<f64>; 6] = [None; 6];
    let mut last = 0.0;
    for r in rows.iter().filter(|r| r.walk == walk_no) {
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

/// Draws one row of two panels per walk into an SVG string, from a whole
/// trace.
pub fn svg(rows: &[TraceRow], windows: &[WalkWindow]) -> Result<String, String> {
    svg_of(&Points::of_trace(rows, windows))
}

/// Draws one row of two panels per walk into an SVG string.
pub fn svg_of(points: &Points) -> Result<String, String> {
    let windows = &points.windows;
    let mut text = String::new();
    {
        let height = (PANEL_H + FEET_H) * windows.len().max(1) as u32;
        let root = SVGBackend::with_string(&mut text, (2 * PANEL_W, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let rows_of = root.split_evenly((windows.len().max(1), 2));
        for (i, w) in windows.iter().enumerate() {
            let walk_no = (i + 1) as u16;
            let kept = &points.walks[i];
            let series = |rows: &[PlotRow], from: f64| -> Vec<(f64, f64)> {
                rows.iter()
                    .filter(|r| r.d_euc.is_finite())
                    .map(|r| (r.t - w.start - from, r.d_euc * 1e3))
                    .collect()
            };
            let pts = series(&kept.whole, 0.0);
            let total = w.cycle_time * f64::from(w.cycles);
            let whole = whole_boundaries(w);
            // The middle cycle, shown from its own start.
            let mid = w.cycles / 2;
            let (c0, c1) = middle_cycle(w);
            let one = series(&kept.middle, c0);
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
                &stances(&kept.whole, walk_no, w.start, 0.0, total),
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
                &stances(&kept.middle, walk_no, w.start, c0, c1),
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

/// `gait optimize --plot`: the objective of every feasible evaluation
/// (dots; `None` for an infeasible one) and the best so far (a line),
/// against the evaluation's number.
pub fn convergence_svg(objectives: &[Option<f64>], minimize: &str) -> Result<String, String> {
    let points: Vec<(f64, f64)> = objectives
        .iter()
        .enumerate()
        .filter_map(|(i, o)| o.map(|y| ((i + 1) as f64, y)))
        .collect();
    let mut best = Vec::new();
    let mut so_far = f64::INFINITY;
    for &(x, y) in &points {
        if y < so_far {
            if let Some(&(_, prev)) = best.last() {
                best.push((x, prev));
            }
            so_far = y;
        }
        best.push((x, so_far));
    }
    if let Some(&(_, y)) = best.last() {
        best.push((objectives.len().max(1) as f64, y));
    }
    let (lo, hi) = points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
    let (lo, hi) = if lo.is_finite() {
        (lo, hi.max(lo + 1e-9))
    } else {
        (0.0, 1.0)
    };
    let pad = (hi - lo) * 0.05;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (900, 500)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let infeasible = objectives.len() - points.len();
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{minimize} per evaluation ({infeasible} infeasible not drawn), and the best so far"),
                ("sans-serif", 16),
            )
            .margin(12)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..objectives.len().max(1) as f64 + 1.0, (lo - pad)..(hi + pad))
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("evaluation")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_desc(minimize)
            .draw()
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(
                points
                    .iter()
                    .map(|&p| Circle::new(p, 2, RGBColor(120, 120, 200).filled())),
            )
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(LineSeries::new(best, RGBColor(200, 40, 40).stroke_width(2)))
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(text)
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
            feet: [[0.0; 3]; 6],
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

    fn window(cycles: u32) -> WalkWindow {
        WalkWindow {
            gait: "g".into(),
            start: 10.0,
            cycle_time: 0.5,
            cycles,
            boundaries: vec![0.0, 0.25, 0.5],
        }
    }

    /// The walk rows of `trace()`, as the plot keeps them.
    fn walk_rows() -> Vec<PlotRow> {
        Points::of_trace(&trace(), &[window(1)]).whole(1).to_vec()
    }

    #[test]
    fn stances_run_from_touchdown_to_lift() {
        assert_eq!(walk_rows().len(), 5, "the settle row is not the walk's");
        let s = stances(&walk_rows(), 1, 10.0, 0.0, 1.0);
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
        let later = stances(&walk_rows(), 1, 10.0, 0.25, 1.0);
        let first = later.iter().find(|s| s.leg == 0).unwrap();
        assert!((first.from - 0.05).abs() < 1e-9, "{first:?}");
        assert!(
            stances(&walk_rows(), 2, 10.0, 0.0, 1.0).is_empty(),
            "no walk 2"
        );
    }

    /// Every stretch is drawn as one bar, in both spans of the walk.
    #[test]
    fn the_svg_draws_a_bar_per_stance() {
        let svg = svg(&trace(), &[window(1)]).unwrap();
        let bars = svg.matches("fill=\"#3C3C3C\"").count();
        // Whole walk (0–0.5 s) and its one cycle (the same span): 7 each.
        assert_eq!(bars, 2 * 7, "{svg}");
        assert!(svg.contains("g: d_euc over the walk"));
        assert!(
            svg.contains("\nleg 1\n") && svg.contains("\nleg 6\n"),
            "lane labels"
        );
    }

    /// Issue 10, bug 17: a plot of a long walk kept every row. A walk of
    /// 100,000 periods keeps at most MAX_POINTS of them, evenly spaced from
    /// its first, and every row of its middle cycle.
    #[test]
    fn a_long_walk_keeps_a_bounded_evenly_spaced_share_of_its_rows() {
        let period = 0.01;
        let cycles = 2000; // 0.5 s each: 100,000 periods
        let mut p = Points::new(&[window(cycles)]);
        for k in 0..100_000u32 {
            p.row(&row(10.0 + f64::from(k) * period, Segment::Walk, DOWN));
        }
        let whole = p.whole(1);
        assert!(
            whole.len() <= MAX_POINTS && whole.len() > MAX_POINTS / 2,
            "{}",
            whole.len()
        );
        let step = whole[1].t - whole[0].t;
        assert!((whole[0].t - 10.0).abs() < 1e-9);
        assert!(whole
            .windows(2)
            .all(|w| ((w[1].t - w[0].t) - step).abs() < 1e-6));
        // 100,000 / 16 = 6,250 points at a stride of 16 periods.
        assert!((step - 16.0 * period).abs() < 1e-6, "{step}");
        // The middle cycle (cycle 1001, 50 periods) whole.
        assert_eq!(p.walks[0].middle.len(), 50);
    }
}
