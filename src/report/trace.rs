//! `--trace out.csv`: one row per control period (columns documented in the
//! README), streamed as the run goes, up to the moment it stopped.

use std::io::{self, Write};

use crate::run::{TraceRow, TraceSink};

/// A trace sink that writes CSV rows to `out` as they come. A write error
/// is kept (the first one) and the rows after it are dropped: the run goes
/// on, and the error is reported when it ends.
pub struct Csv<W: Write> {
    out: W,
    error: Option<io::Error>,
}

impl<W: Write> Csv<W> {
    /// Writes the header.
    pub fn new(mut out: W) -> Csv<W> {
        let error = out.write_all(header().as_bytes()).err();
        Csv { out, error }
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
            self.error = write_row(row, &mut self.out).err();
        }
    }
}

/// The CSV header.
pub fn header() -> String {
    let mut h = String::from(
        "t_s,segment,walk,phase,cog_x_mm,cog_y_mm,centroid_x_mm,centroid_y_mm,dx_mm,dy_mm,d_euc_mm,margin_mm,\
         trunk_x_mm,trunk_y_mm,trunk_z_mm,roll_deg,pitch_deg,yaw_deg",
    );
    for kind in ["target", "angle"] {
        for leg in 1..=6 {
            for joint in ["coxa", "femur", "tibia"] {
                h += &format!(",{kind}_{leg}_{joint}_deg");
            }
        }
    }
    h += ",contacts,servo_id,servo_angle_deg,servo_load_pct,servo_voltage_v,servo_temp_c\n";
    h
}

/// A whole trace at once (the REPL's `:trace`).
pub fn write(rows: &[TraceRow], out: &mut impl Write) -> io::Result<()> {
    out.write_all(header().as_bytes())?;
    for r in rows {
        write_row(r, out)?;
    }
    out.flush()
}

fn write_row(r: &TraceRow, out: &mut impl Write) -> io::Result<()> {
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
        Some(s) => writeln!(
            out,
            ",{},{:.2},{:.1},{:.1},{:.0}",
            s.id,
            s.angle.to_degrees(),
            s.load * 100.0,
            s.voltage,
            s.temperature
        )?,
        None => writeln!(out, ",,,,,")?,
    }
    Ok(())
}
