//! `gait robot show` and `gait robot import`: a robot file (TOML, or a URDF
//! with its overlay) as a table, a drawing, or the TOML it makes.

use std::path::Path;

use super::common::print;
use crate::robot::Robot;
use crate::Error;

fn is_urdf(p: &Path) -> bool {
    p.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("urdf"))
}

/// A robot file, or a URDF imported (its overlay: the one given, else
/// NAME.overlay.toml beside it), and the notes of the import.
fn robot_of(file: &Path, overlay: Option<&Path>) -> Result<(Robot, String, Vec<String>), Error> {
    if !is_urdf(file) {
        if overlay.is_some() {
            return Err(Error::Usage("--overlay is for a URDF".into()));
        }
        return Ok((crate::import::load_robot(file)?, String::new(), Vec::new()));
    }
    let beside = file.with_extension("overlay.toml");
    let overlay = overlay
        .map(Path::to_path_buf)
        .or_else(|| beside.exists().then_some(beside));
    let (robot, text, mut notes) = crate::import::load_urdf(file, overlay.as_deref())?;
    if let Some(o) = &overlay {
        notes.insert(0, format!("the overlay {} is merged in", o.display()));
    }
    Ok((robot, text, notes))
}

/// A robot file (and a URDF's overlay, given or found beside it) as the
/// inputs of an [`Io`](crate::input::files::Io) check.
fn robot_io(file: &Path, overlay: Option<&Path>) -> crate::input::files::Io {
    let io = crate::input::files::Io::new()
        .input(format!("the robot file {}", file.display()), file)
        .input_if("the overlay", overlay);
    let beside = file.with_extension("overlay.toml");
    match overlay {
        None if is_urdf(file) && beside.exists() => io.input("the overlay beside it", beside),
        _ => io,
    }
}

/// `gait robot show`: the robot as a table.
pub(super) fn robot_show(
    file: &Path,
    overlay: Option<&Path>,
    svg: Option<&Path>,
) -> Result<(), Error> {
    robot_io(file, overlay)
        .output("--svg", svg)
        .check()
        .map_err(Error::Usage)?;
    let (r, _, notes) = robot_of(file, overlay)?;
    if let Some(out) = svg {
        write_svg(&r, out)?;
    }
    let mut s = format!(
        "{} ({}): {:.3} kg in all, trunk {:.3} kg, {:.0} x {:.0} x {:.0} mm (across, along, thick)\n",
        r.name,
        file.display(),
        r.total_mass(),
        r.trunk.mass_kg,
        r.trunk.size_m[0] * 1e3,
        r.trunk.size_m[1] * 1e3,
        r.trunk.size_m[2] * 1e3
    );
    for (name, l, j) in [
        ("coxa", &r.coxa, 0),
        ("femur", &r.femur, 1),
        ("tibia", &r.tibia, 2),
    ] {
        let [lo, hi] = r.limits_deg.get(j);
        s += &format!(
            "  {name:<6} {:>6.1} mm  {:>6.3} kg  limits {:>7.1} to {:>6.1} deg\n",
            l.length_m * 1e3,
            l.mass_kg,
            lo,
            hi
        );
    }
    s += &format!(
        "  foot radius {:.1} mm; stance: trunk {:.1} mm high, feet {:.1} mm out from the mounts\n",
        r.foot.radius_m * 1e3,
        r.stance.trunk_height_m * 1e3,
        r.stance.foot_reach_m * 1e3
    );
    s += &format!(
        "  servo {}: stall {} N·m, {} rpm, kp {}\n",
        r.servo.model, r.servo.stall_torque_nm, r.servo.no_load_speed_rpm, r.servo.kp
    );
    s += &servo_model_line(&r.servo);
    s += "\n leg  name          mount x mm  mount y mm  yaw deg  servos (id sign offset)\n";
    for leg in &r.legs {
        let ids: Vec<String> = r
            .servo
            .map
            .iter()
            .filter(|m| m.leg == leg.number)
            .map(|m| format!("{} {:+} {}", m.id, m.sign, m.offset_deg))
            .collect();
        s += &format!(
            " {:>3}  {:<12} {:>11.1} {:>11.1} {:>8.1}  {}\n",
            leg.number,
            leg.name,
            leg.mount_m[0] * 1e3,
            leg.mount_m[1] * 1e3,
            leg.yaw_deg,
            ids.join(", ")
        );
    }
    if r.per_leg() {
        s += "\n Each leg (some have links, limits or a mount of their own):\n leg  coxa mm  femur mm  tibia mm  mass kg  limits deg (coxa; femur; tibia)        mount z mm  roll  pitch\n";
        for leg in &r.legs {
            let n = leg.number;
            let lim: Vec<String> = (0..3)
                .map(|j| {
                    let [lo, hi] = r.limits_deg(n, j);
                    format!("{lo:.0} to {hi:.0}")
                })
                .collect();
            let mass: f64 = (0..3).map(|j| r.link(n, j).mass_kg).sum();
            s += &format!(
                " {:>3}  {:>7.1}  {:>8.1}  {:>8.1}  {:>7.3}  {:<38} {:>10.1}  {:>4.1}  {:>5.1}\n",
                n,
                r.link(n, 0).length_m * 1e3,
                r.link(n, 1).length_m * 1e3,
                r.link(n, 2).length_m * 1e3,
                mass,
                lim.join("; "),
                leg.mount().z * 1e3,
                leg.roll_deg,
                leg.pitch_deg
            );
        }
    }
    for n in notes {
        s += &format!("note: {n}\n");
    }
    print(&s)
}

/// `gait robot import`: the TOML of a URDF (with an overlay), checked.
pub(super) fn robot_import(
    file: &Path,
    overlay: Option<&Path>,
    output: Option<&Path>,
) -> Result<(), Error> {
    if !is_urdf(file) {
        return Err(Error::Usage(format!(
            "{}: gait robot import takes a .urdf",
            file.display()
        )));
    }
    robot_io(file, overlay)
        .output("-o", output)
        .check()
        .map_err(Error::Usage)?;
    let (_, text, notes) = robot_of(file, overlay)?;
    for n in &notes {
        crate::errln!("note: {n}");
    }
    match output {
        Some(p) => crate::input::files::write_atomic(p, crate::input::files::Overwrite::Yes, |w| {
            w.write_all(text.as_bytes())
        })
        .map_err(|e| Error::file(p, e)),
        None => print(&text),
    }
}

/// The servo model's line of `gait robot show`: its name, where its numbers
/// come from, and the numbers.
fn servo_model_line(servo: &crate::robot::description::Servo) -> String {
    use crate::robot::actuator::{source, Law};
    let name = &servo.actuator;
    let own = if servo.motor.is_some() {
        ", with the file's [servo.motor]"
    } else {
        ""
    };
    let numbers = match servo.law() {
        Law::TorqueSpeed { stall, damping } => {
            format!("{stall} N·m at rest, less {damping:.3} N·m per rad/s; no armature, no friction")
        }
        Law::Dc(dc) => format!(
            "kt {:.3} N·m/A, R {:.2} Ω, {} V, error gain {:.4}, max PWM {}; armature {:.4} kg·m², friction {:.4} N·m + {:.4} N·m·s/rad (stall {:.2} N·m, no-load {:.1} rpm)",
            dc.kt,
            dc.r,
            dc.vin,
            dc.error_gain,
            dc.max_pwm,
            dc.armature,
            dc.friction,
            dc.viscous,
            dc.stall_torque(),
            dc.no_load_speed() * 60.0 / std::f64::consts::TAU
        ),
    };
    format!(
        "  servo model {name}, {}{own}:\n    {numbers}\n",
        source(name)
    )
}

/// `robot show --svg`: the robot drawn from above and the side, to `out`.
fn write_svg(r: &crate::robot::Robot, out: &Path) -> Result<(), Error> {
    let drawing = crate::report::robot_svg::svg(r).map_err(Error::Usage)?;
    crate::input::files::write_atomic(out, crate::input::files::Overwrite::Yes, |w| {
        w.write_all(drawing.as_bytes())
    })
    .map_err(|e| Error::file(out, e))
}
