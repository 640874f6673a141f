//! `--trace out.csv`: one row per control period (columns documented in the
//! README), streamed as the run goes, up to the moment it stopped.

use std::io::{self, Write};

use crate::run::{Segment, ServoReading, TraceRow, TraceSink};

/// Each walk's phases' `file:line` (walk `w`'s phase `p` at `[w - 1][p - 1]`),
/// for the trace's `phase_at` column and the view.
pub type Places = Vec<Vec<String>>;

/// The places of a program's walks' phases.
pub fn places(program: &crate::lang::Program) -> Places {
    program
        .walks()
        .map(|w| {
            w.phases
                .iter()
                .map(|p| format!("{}:{}", w.file.display(), p.line))
                .collect()
        })
        .collect()
}

/// Row `r`'s phase's place, or "" outside a walk.
pub fn place_of<'a>(places: &'a Places, r: &TraceRow) -> &'a str {
    let (w, p) = (usize::from(r.walk), usize::from(r.phase));
    if w == 0 || p == 0 {
        return "";
    }
    places
        .get(w - 1)
        .and_then(|ps| ps.get(p - 1))
        .map_or("", String::as_str)
}

/// A trace sink that writes CSV rows to `out` as they come. A write error
/// is kept (the first one) and the rows after it are dropped: the run goes
/// on, and the error is reported when it ends.
pub struct Csv<W: Write> {
    out: W,
    error: Option<io::Error>,
    places: Places,
}

impl<W: Write> Csv<W> {
    /// Writes the header; `phase_at` stays empty.
    pub fn new(out: W) -> Csv<W> {
        Csv::with_places(out, Places::new())
    }

    /// Writes the header; `phase_at` from `places`.
    pub fn with_places(mut out: W, places: Places) -> Csv<W> {
        let error = out.write_all(header().as_bytes()).err();
        Csv { out, error, places }
    }

    /// The writer back, flushed, or the first error.
    pub fn finish(mut self) -> io::Result<W> {
        match self.error.take() {
            Some(e) => Err(e),
            None => self.out.flush().map(|()| self.out),
        }
    }
}

impl<W: Write> TraceSink for Csv<W> {
    fn row(&mut self, row: &TraceRow) {
        if self.error.is_none() {
            self.error = write_row(row, place_of(&self.places, row), &mut self.out).err();
        }
    }
}

/// The columns before the joints'.
const LEAD: &str = "t_s,segment,walk,phase,cog_x_mm,cog_y_mm,centroid_x_mm,centroid_y_mm,dx_mm,dy_mm,d_euc_mm,margin_mm,\
     trunk_x_mm,trunk_y_mm,trunk_z_mm,roll_deg,pitch_deg,yaw_deg";

/// The CSV header.
pub fn header() -> String {
    let mut h = String::from(LEAD);
    for kind in ["target", "angle"] {
        for leg in 1..=6 {
            for joint in ["coxa", "femur", "tibia"] {
                h += &format!(",{kind}_{leg}_{joint}_deg");
            }
        }
    }
    h += ",contacts,servo_id,servo_angle_deg,servo_load_pct,servo_voltage_v,servo_temp_c";
    for leg in 1..=6 {
        for axis in ["x", "y", "z"] {
            h += &format!(",foot_{leg}_{axis}_mm");
        }
    }
    h += ",phase_at\n";
    h
}

/// A whole trace at once (the REPL's `:trace`).
pub fn write(rows: &[TraceRow], places: &Places, out: &mut impl Write) -> io::Result<()> {
    out.write_all(header().as_bytes())?;
    for r in rows {
        write_row(r, place_of(places, r), out)?;
    }
    out.flush()
}

fn write_row(r: &TraceRow, at: &str, out: &mut impl Write) -> io::Result<()> {
    let mm = |v: f64| v * 1e3;
    write!(
        out,
        "{:.3},{},{},{},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.4},{:.4},{:.4}",
        r.t,
        r.segment.csv(),
        r.walk,
        r.phase,
        mm(r.cog[0]),
        mm(r.cog[1]),
        mm(r.centroid[0]),
        mm(r.centroid[1]),
        mm(r.d[0]),
        mm(r.d[1]),
        mm(r.d_euc),
        mm(r.margin),
        mm(r.trunk[0]),
        mm(r.trunk[1]),
        mm(r.trunk[2]),
        r.trunk[3].to_degrees(),
        r.trunk[4].to_degrees(),
        r.trunk[5].to_degrees(),
    )?;
    for q in r.targets.iter().chain(&r.angles).flatten() {
        write!(out, ",{:.3}", q.to_degrees())?;
    }
    let contacts = r.contacts.map(|c| if c { b'1' } else { b'0' });
    out.write_all(b",")?;
    out.write_all(&contacts)?;
    match &r.servo {
        Some(s) => write!(
            out,
            ",{},{:.2},{:.1},{:.1},{:.0}",
            s.id,
            s.angle.to_degrees(),
            s.load * 100.0,
            s.voltage,
            s.temperature
        )?,
        None => write!(out, ",,,,,")?,
    }
    for c in r.feet.iter().flatten() {
        write!(out, ",{:.3}", mm(*c))?;
    }
    // A place is a path and a line; a path with a comma or quote is quoted.
    if at.contains([',', '"', '\n']) {
        writeln!(out, ",\"{}\"", at.replace('"', "\"\""))
    } else {
        writeln!(out, ",{at}")
    }
}

/// Why a file is not a trace that can be read back: its line (1 for the
/// header) and the problem.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceError {
    pub line: usize,
    pub problem: String,
}

/// A trace read back: its rows and their phases' places.
#[derive(Debug, Default)]
pub struct Trace {
    pub rows: Vec<TraceRow>,
    pub places: Places,
}

/// The room for places a trace's rows make, per row read: places are kept
/// densely (walk `w`'s phase `p` at `[w - 1][p - 1]`), so one row of walk
/// 65535, phase 65535 would make room for 131,070 of them, and a row for
/// each walk 4e9. A real trace has about a row or more for each phase of
/// each walk (a phase of a control period or longer): 64 is room to spare.
const PLACES_PER_ROW: usize = 64;

/// Reads a trace that `--trace` (or `:trace`) wrote. A file with another
/// header, a row cut short or a field that is not a number is refused,
/// naming the line. A place that would need room for more than
/// [`PLACES_PER_ROW`] places per row read is not kept (its row is).
pub fn read(text: &str) -> Result<Trace, TraceError> {
    let err = |line: usize, problem: String| TraceError { line, problem };
    let mut lines = text.split_inclusive('\n');
    let head = lines.next().unwrap_or("");
    let want = header();
    if head.trim_end() != want.trim_end() {
        let problem = if !head.ends_with('\n') && want.starts_with(head) {
            "the trace is cut short in its header".to_string()
        } else if head.starts_with("t_s,segment,walk,phase,") {
            "a trace of another version of gaitscript: its columns differ from this one's \
             (run the walk again with --trace)"
                .to_string()
        } else {
            format!(
                "not a gaitscript trace: its first line should be the header `{}...`",
                &want[..40]
            )
        };
        return Err(err(1, problem));
    }
    let columns = want.trim_end().split(',').count();
    let mut trace = Trace::default();
    // The places' room taken: walks plus their phases (see PLACES_PER_ROW).
    let mut room = 0;
    for (i, line) in lines.enumerate() {
        let n = i + 2;
        if !line.ends_with('\n') {
            return Err(err(
                n,
                "the last row is cut short (no line end): the trace is truncated".into(),
            ));
        }
        let line = line.trim_end_matches(['\n', '\r']);
        if line.is_empty() {
            continue;
        }
        let (fields, at) = split_row(line);
        if fields.len() + 1 != columns {
            return Err(err(
                n,
                format!("{} fields, a trace row has {columns}", fields.len() + 1),
            ));
        }
        let row = parse_row(&fields).map_err(|(col, problem)| {
            let name = want.trim_end().split(',').nth(col).unwrap_or("?");
            match problem.strip_prefix("is ") {
                Some(rest) => err(n, format!("column `{name}` is {rest}")),
                None => err(n, format!("column `{name}`: {problem}")),
            }
        })?;
        if let Some(last) = trace.rows.last() {
            if row.t < last.t {
                return Err(err(
                    n,
                    format!("time goes back, from {} to {} s", last.t, row.t),
                ));
            }
        }
        let (w, p) = (usize::from(row.walk), usize::from(row.phase));
        if w > 0 && p > 0 && !at.is_empty() {
            // Room for this place: the walks up to `w`, walk `w`'s phases up
            // to `p`, within the room the rows read so far allow.
            let walks = w.saturating_sub(trace.places.len());
            let phases = p.saturating_sub(trace.places.get(w - 1).map_or(0, Vec::len));
            if room + walks + phases <= PLACES_PER_ROW * (trace.rows.len() + 1) {
                room += walks + phases;
                if trace.places.len() < w {
                    trace.places.resize(w, Vec::new());
                }
                let ps = &mut trace.places[w - 1];
                if ps.len() < p {
                    ps.resize(p, String::new());
                }
                if ps[p - 1].is_empty() {
                    ps[p - 1] = at;
                }
            }
        }
        trace.rows.push(row);
    }
    Ok(trace)
}

/// A row's fields before `phase_at`, and `phase_at` (unquoted).
fn split_row(line: &str) -> (Vec<&str>, String) {
    // Only the last column may be quoted; a quoted one ends with a quote
    // of its own, after the opening one.
    let quoted = line
        .find(",\"")
        .and_then(|q| Some((q, line[q + 2..].strip_suffix('"')?)));
    let (head, at) = match quoted {
        Some((q, inner)) => (&line[..q], inner.replace("\"\"", "\"")),
        None => match line.rfind(',') {
            Some(c) => (&line[..c], line[c + 1..].to_string()),
            None => (line, String::new()),
        },
    };
    (head.split(',').collect(), at)
}

/// The balance columns, `centroid_x_mm` to `margin_mm`: NaN, all six, in
/// a period with no foot on the ground (no support polygon); the only
/// numbers of a trace that are not finite.
const BALANCE: std::ops::RangeInclusive<usize> = 6..=11;

/// Column `i` of a row as a number: finite, or NaN in a balance column.
fn number(f: &[&str], i: usize) -> Result<f64, (usize, String)> {
    let v = f[i]
        .parse::<f64>()
        .map_err(|_| (i, format!("`{}` is not a number", f[i])))?;
    if v.is_nan() && !BALANCE.contains(&i) {
        Err((
            i,
            "is NaN: a trace holds finite numbers (NaN only from centroid_x_mm to \
             margin_mm, all six, when no foot is on the ground)"
                .into(),
        ))
    } else if v.is_infinite() {
        Err((
            i,
            format!(
                "is `{}`, not a finite number: a trace holds finite numbers",
                f[i]
            ),
        ))
    } else {
        Ok(v)
    }
}

fn parse_row(f: &[&str]) -> Result<TraceRow, (usize, String)> {
    let num = |i: usize| number(f, i);
    let small = |i: usize| -> Result<u16, (usize, String)> {
        f[i].parse::<u16>()
            .map_err(|_| (i, format!("`{}` is not a whole number", f[i])))
    };
    // No support polygon leaves every balance column NaN, or none.
    if let (Some(a), Some(b)) = (
        BALANCE.clone().find(|&i| num(i).is_ok_and(f64::is_nan)),
        BALANCE.clone().find(|&i| num(i).is_ok_and(|v| !v.is_nan())),
    ) {
        return Err((
            a,
            format!(
                "is NaN and `{}` is not: the balance columns, centroid_x_mm to margin_mm, \
                 are NaN all six (no foot on the ground) or none",
                LEAD.split(',').nth(b).unwrap_or("?")
            ),
        ));
    }
    let segment = segment_of(f[1]).map_err(|e| (1, e))?;
    let m = |i: usize| num(i).map(|v| v * 1e-3);
    let r = |i: usize| num(i).map(f64::to_radians);
    let mut targets = [[0.0; 3]; 6];
    let mut angles = [[0.0; 3]; 6];
    for k in 0..18 {
        targets[k / 3][k % 3] = r(18 + k)?;
        angles[k / 3][k % 3] = r(36 + k)?;
    }
    let c = f[54].as_bytes();
    if c.len() != 6 || !c.iter().all(|b| *b == b'0' || *b == b'1') {
        return Err((54, format!("`{}` is not six 0/1 digits", f[54])));
    }
    let servo = servo_of(f)?;
    let mut feet = [[0.0; 3]; 6];
    for k in 0..18 {
        feet[k / 3][k % 3] = m(60 + k)?;
    }
    Ok(TraceRow {
        t: num(0)?,
        segment,
        walk: small(2)?,
        phase: small(3)?,
        cog: [m(4)?, m(5)?],
        centroid: [m(6)?, m(7)?],
        d: [m(8)?, m(9)?],
        d_euc: m(10)?,
        margin: m(11)?,
        trunk: [m(12)?, m(13)?, m(14)?, r(15)?, r(16)?, r(17)?],
        targets,
        angles,
        contacts: std::array::from_fn(|i| c[i] == b'1'),
        servo,
        feet,
    })
}

/// The segment column's word.
fn segment_of(word: &str) -> Result<Segment, String> {
    match word {
        "startup" => Ok(Segment::Startup),
        "walk" => Ok(Segment::Walk),
        "settle" => Ok(Segment::Settle),
        "stand" => Ok(Segment::Stand),
        other => Err(format!("`{other}` is not startup, walk, settle or stand")),
    }
}

/// The servo reading of columns 55 to 59, if the row has one.
fn servo_of(f: &[&str]) -> Result<Option<ServoReading>, (usize, String)> {
    if f[55].is_empty() {
        return Ok(None);
    }
    let id = f[55]
        .parse::<u8>()
        .map_err(|_| (55, format!("`{}` is not a servo id", f[55])))?;
    Ok(Some(ServoReading {
        id,
        angle: number(f, 56)?.to_radians(),
        load: number(f, 57)? / 100.0,
        voltage: number(f, 58)?,
        temperature: number(f, 59)?,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(t: f64, walk: u16, phase: u16) -> TraceRow {
        TraceRow {
            t,
            segment: if walk > 0 {
                Segment::Walk
            } else {
                Segment::Startup
            },
            walk,
            phase,
            cog: [0.0123, -0.004],
            centroid: [0.0; 2],
            d: [0.0; 2],
            d_euc: 0.004,
            margin: 0.05,
            trunk: [0.001, 0.2, 0.09, 0.01, -0.02, 1.5],
            targets: [[0.1, 0.2, -1.0]; 6],
            angles: [[0.1, 0.25, -1.1]; 6],
            contacts: [true, false, true, true, false, true],
            servo: (walk > 0).then_some(ServoReading {
                id: 7,
                angle: 0.5,
                load: -0.25,
                voltage: 11.9,
                temperature: 41.0,
            }),
            feet: [[0.135, 0.2218, 0.0095]; 6],
        }
    }

    /// A period with no foot on the ground: no support polygon, so no
    /// centroid, error or margin.
    fn airborne(mut r: TraceRow) -> TraceRow {
        (r.centroid, r.d, r.d_euc, r.margin) = ([f64::NAN; 2], [f64::NAN; 2], f64::NAN, f64::NAN);
        r.contacts = [false; 6];
        r
    }

    /// What `write` writes, `read` reads back: every column to its
    /// printed precision (0.001 mm, 0.001 deg: 8.7e-6 rad at most off, and
    /// 0.0001 deg for the attitude), an airborne period's NaNs as NaN, and
    /// a place with a comma in its path.
    #[test]
    fn a_trace_reads_back_what_was_written() {
        let rows = [row(0.0, 0, 0), airborne(row(0.01, 1, 2))];
        let places = vec![vec![
            "a.gait:3".to_string(),
            "dir, with comma/b.gait:9".to_string(),
        ]];
        let mut out = Vec::new();
        write(&rows, &places, &mut out).unwrap();
        let t = read(std::str::from_utf8(&out).unwrap()).unwrap();
        assert_eq!(t.rows.len(), 2);
        assert_eq!(
            t.places,
            vec![vec![String::new(), "dir, with comma/b.gait:9".to_string()]]
        );
        for (a, b) in rows.iter().zip(&t.rows) {
            assert_eq!(
                (a.segment, a.walk, a.phase, a.contacts),
                (b.segment, b.walk, b.phase, b.contacts)
            );
            assert!((a.cog[1] - b.cog[1]).abs() < 1e-9);
            assert_eq!(a.margin.is_nan(), b.margin.is_nan());
            assert_eq!(a.centroid[1].is_nan(), b.centroid[1].is_nan());
            assert!((a.feet[3][1] - b.feet[3][1]).abs() < 1e-9);
            assert!((a.angles[5][2] - b.angles[5][2]).abs() < 1e-5);
            assert!((a.trunk[5] - b.trunk[5]).abs() < 1e-6);
            assert_eq!(a.servo.map(|s| s.id), b.servo.map(|s| s.id));
        }
    }

    #[test]
    fn a_row_with_a_field_missing_or_not_a_number_is_named() {
        let mut out = Vec::new();
        write(&[row(0.0, 0, 0)], &Places::new(), &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let short = text.replacen(",startup,0,", ",0,", 1);
        assert!(read(&short)
            .unwrap_err()
            .problem
            .contains("fields, a trace row has"));
        let bad = text.replacen(",startup,", ",strolling,", 1);
        let e = read(&bad).unwrap_err();
        assert_eq!(e.line, 2);
        assert!(e.problem.contains("column `segment`"), "{}", e.problem);
    }

    /// Issue bug 24: NaN and inf were read as numbers, and a time of 1e999
    /// was "time goes back, from inf". Now a number that is not finite is
    /// refused where it is, before the times are compared; the balance
    /// columns may be NaN, but all six together.
    #[test]
    fn a_number_that_is_not_finite_is_refused() {
        let mut out = Vec::new();
        let rows = [row(0.0, 0, 0), row(0.01, 1, 1), row(0.02, 1, 1)];
        write(&rows, &Places::new(), &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        // Field `col` of line `line` (1 the header) set to `to`.
        let with = |line: usize, col: usize, to: &str| -> String {
            let mut lines: Vec<String> = text.lines().map(String::from).collect();
            let mut fields: Vec<&str> = lines[line - 1].split(',').collect();
            fields[col] = to;
            lines[line - 1] = fields.join(",");
            lines.join("\n") + "\n"
        };
        let cases = [
            (with(4, 0, "1e999"), 4, "column `t_s` is `1e999`, not a finite number: a trace holds finite numbers"),
            (with(3, 40, "-inf"), 3, "column `angle_2_femur_deg` is `-inf`, not a finite number: a trace holds finite numbers"),
            (
                with(2, 4, "NaN"),
                2,
                "column `cog_x_mm` is NaN: a trace holds finite numbers (NaN only from \
                 centroid_x_mm to margin_mm, all six, when no foot is on the ground)",
            ),
            (
                with(3, 10, "NaN"),
                3,
                "column `d_euc_mm` is NaN and `centroid_x_mm` is not: the balance columns, \
                 centroid_x_mm to margin_mm, are NaN all six (no foot on the ground) or none",
            ),
        ];
        for (bad, line, want) in cases {
            let e = read(&bad).unwrap_err();
            assert_eq!((e.line, e.problem.as_str()), (line, want));
        }
        let airborne = write_rows(&[row(0.0, 0, 0), airborne(row(0.01, 1, 1))]);
        assert_eq!(read(&airborne).unwrap().rows.len(), 2);
    }

    /// Found by the `trace` fuzz target (an out-of-memory): places are kept
    /// densely, walk `w`'s phase `p` at `[w - 1][p - 1]`, so a row of walk
    /// 65535, phase 65535 made room for 65,535 walks and that walk's
    /// 65,535 phases (3 MB), and a row for each walk 6 GB. A 1.6 MB trace of
    /// such rows went past 2 GB. Now room is made for a few places per row
    /// read; a place past that is not kept (the row is).
    #[test]
    fn a_trace_with_huge_walk_and_phase_numbers_makes_room_for_few_places() {
        let mut bomb = write_rows(&[row(0.0, 1, 1)]);
        let line = bomb.lines().nth(1).unwrap().to_string();
        for w in 1..=50u16 {
            let r = line.replacen(",walk,1,1,", &format!(",walk,{w},65535,"), 1);
            bomb += &format!("{r}x.gait:{w}\n");
        }
        let t = read(&bomb).unwrap();
        assert_eq!(t.rows.len(), 51);
        let room = t.places.len() + t.places.iter().map(Vec::len).sum::<usize>();
        assert!(room <= 64 * 51, "room for {room} places");
        // The walks and phases a real trace has keep theirs.
        let mut rows = write_rows(&[row(0.0, 1, 1)]);
        for (w, p) in [(1, 1), (1, 2), (2, 1), (2, 3)] {
            let r = line.replacen(",walk,1,1,", &format!(",walk,{w},{p},"), 1);
            rows += &format!("{r}g.gait:{w}{p}\n");
        }
        let t = read(&rows).unwrap();
        let s = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert_eq!(
            t.places,
            vec![
                s(&["g.gait:11", "g.gait:12"]),
                s(&["g.gait:21", "", "g.gait:23"])
            ]
        );
    }

    /// Found by the `trace` fuzz target: a row ending `,"` was taken for a
    /// quoted place whose quotes are one character, and sliced from after
    /// the opening quote to before it (a panic). Now the place is quoted
    /// only with a quote of its own at the end; else it is the text after
    /// the last comma.
    #[test]
    fn a_row_ending_in_a_lone_quote_is_read_not_a_panic() {
        let text = write_rows(&[row(0.0, 1, 1)]);
        let lone = text.trim_end().to_string() + "\"\n";
        let t = read(&lone).unwrap();
        assert_eq!(t.rows.len(), 1);
        assert_eq!(t.places, vec![vec!["\"".to_string()]]);
        let quoted = text.trim_end().to_string() + "\"a,\"\"b\"\"\"\n";
        assert_eq!(
            read(&quoted).unwrap().places,
            vec![vec!["a,\"b\"".to_string()]]
        );
    }

    fn write_rows(rows: &[TraceRow]) -> String {
        let mut out = Vec::new();
        write(rows, &Places::new(), &mut out).unwrap();
        String::from_utf8(out).unwrap()
    }
}
