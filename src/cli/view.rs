//! `gait view TRACE.csv`: a trace as the page `gait run --view` writes.

use super::args::ViewCmd;
use crate::input::files::Overwrite;
use crate::report::{trace, view};
use crate::robot::Robot;
use crate::Error;

/// A trace whose feet are further than this from where the robot's legs put
/// them is another robot's, mm. The trace rounds angles to 0.001°, which
/// moves a foot 250 mm out by 4 µm; another robot's legs are off by
/// centimetres (a trace of the hexapod read as the PhantomX's: 42 mm; as
/// the Pexod's: 51 mm).
pub const OTHER_ROBOT_MM: f64 = 2.0;

/// A trace whose feet on the ground stand further than this above or
/// below the world's ground (at the 90th percentile) was walked elsewhere,
/// mm. Measured with the tripod: a trace against its own world, 0.6 to 1.0
/// mm (a debounced contact lags a lifting foot by a period); against
/// another (1 cm rough ground of another seed, or the flat floor), 3.5 mm
/// and up; the steps, the slopes, 23 to 40 mm.
pub const OTHER_WORLD_MM: f64 = 2.0;

pub(super) fn view(c: ViewCmd) -> Result<(), Error> {
    let bytes = crate::input::files::read_limited(&c.trace, crate::input::files::limit::DATA)
        .map_err(|e| Error::file(&c.trace, e))?;
    let robot = match &c.robot {
        Some(p) => crate::import::load_robot(p)?,
        None => Robot::default_hexapod(),
    };
    let world = world_of(&c)?;
    let (out, overwrite) = page_of(&c)?;
    let bad = |line: usize, problem: &str| {
        Error::Usage(format!("trace {}:{line}: {problem}", c.trace.display()))
    };
    if bytes.is_empty() {
        return Err(bad(1, "the file is empty: not a trace"));
    }
    let text = crate::input::files::text_of(bytes).map_err(|e| {
        bad(
            1,
            &format!("not a trace: not text (invalid UTF-8 at byte {})", e.at),
        )
    })?;
    let t = trace::read(&text).map_err(|e| bad(e.line, &e.problem))?;
    if t.rows.is_empty() {
        return Err(bad(2, "the trace has a header and no rows"));
    }
    walked_by(&c.trace, &t.rows, &robot, &world)?;
    let period = view::period(&t.rows);
    let title = match t.places.iter().flatten().find(|p| !p.is_empty()) {
        Some(p) => format!(
            "{} ({})",
            c.trace.display(),
            p.rsplit_once(':').map_or(p.as_str(), |(f, _)| f)
        ),
        None => c.trace.display().to_string(),
    };
    let frames = view::Frames::of(&t.rows);
    if let Some(w) = frames.dropped_warning() {
        crate::errln!("{w}");
    }
    let page = view::html(
        &frames,
        &view::Context {
            title: &title,
            robot: &robot,
            world: &world,
            places: &t.places,
            period,
            note: "",
        },
    );
    crate::input::files::write_atomic(&out, overwrite, |w| w.write_all(page.as_bytes())).map_err(
        |e| match e {
            crate::input::files::FileError::Exists => Error::Usage(format!(
                "{} already exists; -o {} replaces it",
                out.display(),
                out.display()
            )),
            e => Error::file(&out, e),
        },
    )?;
    super::common::print(&format!(
        "wrote {} ({} periods, {:.1} MB)\n",
        out.display(),
        frames.len(),
        page.len() as f64 / 1e6
    ))
}

/// The world of `--world`, at the seed of `--seed`.
fn world_of(c: &ViewCmd) -> Result<crate::world::World, Error> {
    let world = super::common::load_world(c.world.as_deref())?;
    match c.seed {
        Some(0) => Err(Error::Usage("--seed: seeds start at 1".into())),
        Some(s) if matches!(world.ground, crate::world::Ground::Rough { .. }) => {
            Ok(world.with_seed(s))
        }
        Some(_) => Err(Error::Usage(format!(
            "--seed is for rough ground; the world {} has none",
            world.name
        ))),
        None => Ok(world),
    }
}

/// Where the page goes (`-o`, else beside the trace, never replacing a
/// file not named), and never over the trace itself.
fn page_of(c: &ViewCmd) -> Result<(std::path::PathBuf, Overwrite), Error> {
    let (out, overwrite) = match &c.output {
        Some(o) => (o.clone(), Overwrite::Yes),
        None => (c.trace.with_extension("html"), Overwrite::No),
    };
    if crate::input::files::same_file(&out, &c.trace) {
        return Err(Error::Usage(match &c.output {
            Some(_) => format!(
                "-o {} is the trace itself; name another page",
                out.display()
            ),
            None => format!(
                "the page would be the trace itself ({}); name it with -o OUT.html",
                out.display()
            ),
        }));
    }
    Ok((out, overwrite))
}

/// Refuses a trace that `robot` did not walk in `world`: its feet are not
/// where the robot's legs put them, or not on the world's ground.
fn walked_by(
    trace: &std::path::Path,
    rows: &[crate::run::TraceRow],
    robot: &Robot,
    world: &crate::world::World,
) -> Result<(), Error> {
    let elsewhere = |what: String| Error::Usage(format!("trace {}: {what}", trace.display()));
    if let Some((off, leg, at)) = view::foot_mismatch(rows, robot) {
        if off.is_nan() || off > OTHER_ROBOT_MM {
            return Err(elsewhere(format!(
                "a trace of another robot: at t = {at:.2} s leg {leg}'s foot is {off:.1} mm \
                 from where {}'s legs put it at the trace's joint angles; pass the robot it was \
                 recorded with (--robot FILE)",
                robot.name
            )));
        }
    }
    if let Some(off) = view::ground_mismatch(rows, world, robot.foot.radius_m) {
        if off.is_nan() || off > OTHER_WORLD_MM {
            return Err(elsewhere(format!(
                "a trace of another world: a tenth of its feet on the ground stand {off:.1} mm or \
                 more off the ground of the world {}; pass the world it was walked in (--world FILE, \
                 and --seed N for rough ground walked with `seed N`; a run with a plant walks its \
                 model on the flat floor)",
                world.name
            )));
        }
    }
    Ok(())
}
