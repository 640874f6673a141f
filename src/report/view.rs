//! `gait run --view`, `gait view TRACE.csv`, `:view`: the walk as one
//! self-contained HTML page (docs/VIEW.md). The page's script and style are
//! in `view/`; the data go inline: a JSON header (the robot's legs, the
//! servo map, the phases' places, the ground's heights) and one row of
//! [`FIELDS`] float32s per control period, base64-encoded.

use serde_json::json;

use super::trace::Places;
use crate::robot::Robot;
use crate::run::{Segment, TraceRow, TraceSink};
use crate::world::World;

const PAGE: &str = include_str!("view/view.html");
const SCRIPT: &str = include_str!("view/view.js");

/// Float32s per frame, and where each quantity starts (the script reads the
/// same offsets from the header).
pub const FIELDS: usize = 76;
/// Where the trunk's position starts in a frame.
const TRUNK: usize = 10;
const OFF: [(&str, usize); 17] = [
    ("t", 0),
    ("seg", 1),
    ("walk", 2),
    ("phase", 3),
    ("cog", 4),
    ("cen", 6),
    ("deuc", 8),
    ("margin", 9),
    ("trunk", TRUNK),
    ("att", 13),
    ("ang", 16),
    ("tgt", 34),
    ("contacts", 52),
    ("sid", 53),
    ("sang", 54),
    ("feet", 55),
    ("sread", 73),
];

/// At most this many periods go into a view: 33 minutes of walking at
/// 10 ms, 61 MB of frames in memory and an 81 MB page (a 500-cycle tripod's
/// 53.6 MB page took 2.2 s to load; much larger would not load well).
pub const MAX_FRAMES: usize = 200_000;

/// The frames of a view, packed as the rows come (a trace sink), so a run
/// keeps 304 bytes per period and no more than [`MAX_FRAMES`].
#[derive(Debug, Default)]
pub struct Frames {
    data: Vec<f32>,
    /// Periods not kept, past [`MAX_FRAMES`].
    pub dropped: u64,
    robot_mode: bool,
}

impl Frames {
    pub fn new() -> Frames {
        Frames::default()
    }

    pub fn len(&self) -> usize {
        self.data.len() / FIELDS
    }

    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// What was not kept, past [`MAX_FRAMES`], as a warning.
    pub fn dropped_warning(&self) -> Option<String> {
        (self.dropped > 0).then(|| {
            format!(
                "warning: the view holds the first {} periods of the run ({} more not kept)",
                self.len(),
                self.dropped
            )
        })
    }

    fn push(&mut self, r: &TraceRow) {
        if self.len() >= MAX_FRAMES {
            self.dropped += 1;
            return;
        }
        let mm = |v: f64| (v * 1e3) as f32;
        let deg = |v: f64| v.to_degrees() as f32;
        let seg = match r.segment {
            Segment::Startup => 0.0,
            Segment::Walk => 1.0,
            Segment::Settle => 2.0,
            Segment::Stand => 3.0,
        };
        let d = &mut self.data;
        d.extend([r.t as f32, seg, f32::from(r.walk), f32::from(r.phase)]);
        d.extend(r.cog.iter().chain(&r.centroid).map(|v| mm(*v)));
        d.extend([mm(r.d_euc), mm(r.margin)]);
        d.extend(r.trunk[..3].iter().map(|v| mm(*v)));
        d.extend(r.trunk[3..].iter().map(|v| deg(*v)));
        d.extend(r.angles.iter().flatten().map(|v| deg(*v)));
        d.extend(r.targets.iter().flatten().map(|v| deg(*v)));
        let mask = r
            .contacts
            .iter()
            .enumerate()
            .fold(0u8, |m, (l, c)| m | (u8::from(*c) << l));
        d.push(f32::from(mask));
        match &r.servo {
            Some(s) => {
                self.robot_mode = true;
                d.extend([f32::from(s.id), deg(s.angle)]);
            }
            None => d.extend([0.0, f32::NAN]),
        }
        d.extend(r.feet.iter().flatten().map(|v| mm(*v)));
        // The servo read: its load (% of the stall torque), voltage, temperature.
        match &r.servo {
            Some(s) => d.extend([
                (s.load * 100.0) as f32,
                s.voltage as f32,
                s.temperature as f32,
            ]),
            None => d.extend([f32::NAN; 3]),
        }
    }

    /// The frames of rows already kept.
    pub fn of(rows: &[TraceRow]) -> Frames {
        let mut f = Frames::new();
        for r in rows {
            f.push(r);
        }
        f
    }

    /// Trunk position of frame `i`, mm.
    fn trunk(&self, i: usize) -> [f32; 3] {
        let o = i * FIELDS + TRUNK;
        [self.data[o], self.data[o + 1], self.data[o + 2]]
    }
}

impl TraceSink for Frames {
    fn row(&mut self, row: &TraceRow) {
        self.push(row);
    }
}

/// What the page says about itself, besides the frames.
pub struct Context<'a> {
    /// The title: the gait file, or the trace.
    pub title: &'a str,
    pub robot: &'a Robot,
    pub world: &'a World,
    pub places: &'a Places,
    /// The control period, s.
    pub period: f64,
    /// Where the walk was, if not simply in `world` (robot mode, a plant).
    pub note: &'a str,
}

/// The page.
pub fn html(frames: &Frames, cx: &Context) -> String {
    let r = cx.robot;
    let legs: Vec<_> = (1..=6u8)
        .map(|n| {
            let g = r.leg_geometry(n);
            json!({
                "mount": [g.mount.x * 1e3, g.mount.y * 1e3, g.mount.z * 1e3],
                "rest": g.rest_frame(),
                "coxa": g.coxa * 1e3, "femur": g.femur * 1e3, "tibia": g.tibia * 1e3,
            })
        })
        .collect();
    let mut servos: Vec<_> = r
        .servo
        .map
        .iter()
        .map(|m| (m.leg, m.joint.index(), m.id))
        .collect();
    servos.sort();
    let servos: Vec<_> = servos
        .iter()
        .map(|(leg, joint, id)| json!({"id": id, "leg": leg, "joint": joint}))
        .collect();
    // The view spans the robot's reach twice and a little more, mm.
    let reach = (1..=6u8)
        .map(|n| {
            let f = r.stance_foot(n);
            f.x.hypot(f.y)
        })
        .fold(r.trunk.size_m[1] / 2.0, f64::max);
    let span = 2.6 * reach * 1e3;
    let off: serde_json::Map<String, serde_json::Value> =
        OFF.iter().map(|(k, v)| (k.to_string(), json!(v))).collect();
    let meta = json!({
        "title": cx.title,
        "robot": r.name,
        "world": cx.world.name,
        "note": cx.note,
        "period": cx.period,
        "k": FIELDS,
        "off": off,
        "trunk": r.trunk.size_m.map(|v| v * 1e3),
        "foot": r.foot.radius_m * 1e3,
        "legs": legs,
        "servos": servos,
        "places": cx.places,
        "robotMode": frames.robot_mode,
        "span": span,
        "sideDrop": r.stance.trunk_height_m * 1e3 * 0.4,
        "grid": grid(frames, cx.world, span),
    });
    // `</` cannot end the JSON's script element early.
    let meta = meta.to_string().replace("</", "<\\/");
    let mut bytes = Vec::with_capacity(frames.data.len() * 4);
    for v in &frames.data {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    // Each placeholder once, in the template's order, so a title or a file
    // name that holds one is not filled in again.
    let parts = [
        ("__TITLE__", escape(cx.title)),
        ("__META__", meta),
        ("__FRAMES__", base64(&bytes)),
        ("__SCRIPT__", SCRIPT.to_string()),
    ];
    let mut page =
        String::with_capacity(PAGE.len() + parts.iter().map(|(_, v)| v.len()).sum::<usize>());
    let mut rest = PAGE;
    for (key, value) in &parts {
        let (before, after) = rest
            .split_once(key)
            .expect("view.html holds each placeholder once, in this order (tested)");
        page.push_str(before);
        page.push_str(value);
        rest = after;
    }
    page.push_str(rest);
    page
}

/// The control period of a trace's rows, s (0 with fewer than two).
pub fn period(rows: &[TraceRow]) -> f64 {
    match rows {
        [a, b, ..] => b.t - a.t,
        _ => 0.0,
    }
}

/// The ground's heights over the walk, for the views: a grid of 10 mm
/// cells (coarser when the walk is long: at most [`MAX_CELLS`]) over the
/// trunk's path and the view's half span around it, in 0.1 mm; `null` for
/// the flat floor.
fn grid(frames: &Frames, world: &World, span: f64) -> serde_json::Value {
    if matches!(world.ground, crate::world::Ground::Flat) || frames.is_empty() {
        return serde_json::Value::Null;
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for i in 0..frames.len() {
        let p = frames.trunk(i);
        for k in 0..2 {
            lo[k] = lo[k].min(f64::from(p[k]));
            hi[k] = hi[k].max(f64::from(p[k]));
        }
    }
    let reach = span / 2.0 + 50.0;
    let (x0, y0) = (lo[0] - reach, lo[1] - reach);
    let (w, h) = (hi[0] - lo[0] + 2.0 * reach, hi[1] - lo[1] + 2.0 * reach);
    let mut cell = 10.0;
    while (w / cell).ceil() * (h / cell).ceil() > MAX_CELLS {
        cell *= 2.0;
    }
    let (nx, ny) = (
        (w / cell).ceil() as usize + 1,
        (h / cell).ceil() as usize + 1,
    );
    let mut z = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let (x, y) = (x0 + cell * i as f64, y0 + cell * j as f64);
            z.push((world.height(x * 1e-3, y * 1e-3) * 1e4).round() as i64);
        }
    }
    json!({"x0": x0, "y0": y0, "cell": cell, "nx": nx, "ny": ny, "z": z})
}

/// The ground grid's most cells (about 1 MB of JSON).
const MAX_CELLS: f64 = 200_000.0;

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Standard base64 with padding (RFC 4648).
fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                s.push(char::from(A[(n >> (18 - 6 * k)) as usize & 63]));
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// How far the trace's feet are from where `robot`'s legs put them, mm: the
/// largest over the legs, at the trace's middle row. A trace recorded with
/// another robot is off by centimetres; this one's by its rounding.
pub fn foot_mismatch(rows: &[TraceRow], robot: &Robot) -> Option<(f64, usize, f64)> {
    let r = rows.get(rows.len() / 2)?;
    let [x, y, z, roll, pitch, yaw] = r.trunk;
    let rot = nalgebra::Rotation3::from_euler_angles(roll, pitch, yaw);
    let at = nalgebra::Vector3::new(x, y, z);
    let mut worst = (0.0, 0);
    for n in 1..=6u8 {
        let l = usize::from(n) - 1;
        let fk = at + rot * robot.leg_geometry(n).forward(r.angles[l]);
        let off = (fk - nalgebra::Vector3::from(r.feet[l])).norm() * 1e3;
        if off > worst.0 {
            worst = (off, usize::from(n));
        }
    }
    Some((worst.0, worst.1, r.t))
}

/// How far the feet on the ground stand off `world`'s ground, mm: the 90th
/// percentile over the walks' rows of a foot's centre less its radius `r`
/// less the ground's height under it, in size; `None` without a foot down
/// in a walk. (The median would miss the steps a walk reaches late.)
pub fn ground_mismatch(rows: &[TraceRow], world: &World, r: f64) -> Option<f64> {
    let mut off: Vec<f64> = rows
        .iter()
        .filter(|row| row.segment == Segment::Walk)
        .flat_map(|row| {
            row.feet
                .iter()
                .zip(row.contacts)
                .filter(|(_, down)| *down)
                .map(|(f, _)| ((f[2] - r - world.height(f[0], f[1])) * 1e3).abs())
        })
        .collect();
    if off.is_empty() {
        return None;
    }
    off.sort_by(f64::total_cmp);
    Some(off[off.len() * 9 / 10])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_is_rfc_4648() {
        // RFC 4648, section 10's test vectors.
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.as_bytes()), coded);
        }
    }

    #[test]
    fn a_frame_is_as_long_as_its_fields() {
        let r = TraceRow {
            t: 1.0,
            segment: Segment::Walk,
            walk: 1,
            phase: 2,
            cog: [0.001, 0.002],
            centroid: [0.0; 2],
            d: [0.0; 2],
            d_euc: 0.0,
            margin: 0.0,
            trunk: [0.0; 6],
            targets: [[0.0; 3]; 6],
            angles: [[0.0; 3]; 6],
            contacts: [true, false, true, false, true, false],
            servo: None,
            feet: [[0.5; 3]; 6],
        };
        let f = Frames::of(std::slice::from_ref(&r));
        assert_eq!(f.data.len(), FIELDS);
        assert_eq!(f.data[4], 1.0);
        assert_eq!(f.data[52], 21.0); // legs 1, 3, 5: bits 0, 2, 4
        assert_eq!(f.data[72], 500.0); // the last foot's z, mm
        assert!(f.data[FIELDS - 1].is_nan()); // no servo read
                                              // A title that holds a placeholder stays as it is.
        let robot = Robot::default_hexapod();
        let page = html(
            &f,
            &Context {
                title: "__FRAMES__",
                robot: &robot,
                world: &World::flat(),
                places: &Places::new(),
                period: 0.01,
                note: "",
            },
        );
        assert!(page.contains("<title>gaitscript view: __FRAMES__</title>"));
        assert_eq!(page.matches("__SCRIPT__").count(), 0);
    }
}
