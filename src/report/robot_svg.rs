//! `gait robot show --svg`: the robot in its stance, from above and from the
//! side, as SVG: the trunk, each leg's coxa, femur and tibia from forward
//! kinematics of the stance's joint angles, the feet, the ground.

use plotters::prelude::*;

use crate::robot::Robot;

type V3 = nalgebra::Vector3<f64>;
type Panel<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// One panel's trunk (a rectangle between two corners, mm) and legs (mount,
/// hip, knee, foot, projected by `at`), the feet `foot_px` across.
fn draw_robot(
    c: &mut Panel,
    trunk: [(f64, f64); 2],
    legs: &[[V3; 4]],
    at: impl Fn(&V3) -> (f64, f64),
    width: u32,
    foot_px: i32,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<_>| e.to_string();
    c.draw_series(std::iter::once(Rectangle::new(
        trunk,
        RGBColor(220, 200, 120).filled(),
    )))
    .map_err(err)?;
    for l in legs {
        c.draw_series(LineSeries::new(
            l.iter().map(&at),
            RGBColor(40, 90, 200).stroke_width(width),
        ))
        .map_err(err)?;
        c.draw_series(std::iter::once(Circle::new(
            at(&l[3]),
            foot_px,
            BLACK.filled(),
        )))
        .map_err(err)?;
    }
    Ok(())
}

/// The drawing, or why plotters could not make it.
pub fn svg(robot: &Robot) -> Result<String, String> {
    let legs: Vec<[V3; 4]> = (1..=6u8)
        .map(|n| {
            let g = robot.leg_geometry(n);
            let q = g
                .inverse(robot.stance_foot(n))
                .unwrap_or_else(|u| u.clamped);
            let [hip, knee, tip] = g.joints(q);
            [g.mount, hip, knee, tip]
        })
        .collect();
    let mm = |v: f64| v * 1e3;
    let span = legs
        .iter()
        .flatten()
        .map(|p| p.x.abs().max(p.y.abs()))
        .fold(robot.trunk.size_m[1] / 2.0, f64::max)
        * 1.15;
    let (hx, hy) = (robot.trunk.size_m[0] / 2.0, robot.trunk.size_m[1] / 2.0);
    let ground = -robot.stance.trunk_height_m;
    // The feet at their size: a panel's plot area is about 455 px wide
    // (520 less the label area and margins) for 2 · span.
    let foot_px = ((455.0 / (2.0 * mm(span))) * mm(robot.foot.radius_m))
        .round()
        .max(2.0) as i32;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (1000, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (top, side) = root.split_horizontally(520);
        let draw_err = |e: DrawingAreaErrorKind<_>| e.to_string();
        // From above: x right, y forward.
        let mut c = ChartBuilder::on(&top)
            .caption(
                format!("{}: from above (mm)", robot.name),
                ("sans-serif", 16),
            )
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(45)
            .build_cartesian_2d(-mm(span)..mm(span), -mm(span)..mm(span))
            .map_err(draw_err)?;
        c.configure_mesh()
            .x_desc("x (right)")
            .y_desc("y (forward)")
            .draw()
            .map_err(draw_err)?;
        let top_of = |p: &V3| (mm(p.x), mm(p.y));
        draw_robot(
            &mut c,
            [(-mm(hx), -mm(hy)), (mm(hx), mm(hy))],
            &legs,
            top_of,
            3,
            foot_px,
        )?;
        for (i, l) in legs.iter().enumerate() {
            c.draw_series(std::iter::once(Text::new(
                format!("{}", i + 1),
                (mm(l[3].x * 1.2), mm(l[3].y * 1.2)),
                ("sans-serif", 14),
            )))
            .map_err(draw_err)?;
        }
        // From the side: y forward, z up; the ground under the feet.
        // The same mm per pixel as across (the plot area is about 440 px
        // high for 455 wide), so that the feet are round and touch the ground.
        let zmin = ground - 0.02;
        let zmax = zmin + 2.0 * span * 440.0 / 455.0;
        let mut s = ChartBuilder::on(&side)
            .caption("from the right (mm)", ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(45)
            .build_cartesian_2d(-mm(span)..mm(span), mm(zmin)..mm(zmax))
            .map_err(draw_err)?;
        s.configure_mesh()
            .x_desc("y (forward)")
            .y_desc("z (up)")
            .draw()
            .map_err(draw_err)?;
        s.draw_series(LineSeries::new(
            [(-mm(span), mm(ground)), (mm(span), mm(ground))],
            BLACK.stroke_width(2),
        ))
        .map_err(draw_err)?;
        let hz = robot.trunk.size_m[2] / 2.0;
        let side_of = |p: &V3| (mm(p.y), mm(p.z));
        draw_robot(
            &mut s,
            [(-mm(hy), -mm(hz)), (mm(hy), mm(hz))],
            &legs,
            side_of,
            2,
            foot_px,
        )?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(text)
}
