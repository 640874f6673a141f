//! `:show`: a part of the session's state.

use std::fmt::Write as _;

use super::session::{Session, Status};
use super::SHOW;
use crate::engine::TraceRow;
use crate::report;

fn mm(v: f64) -> f64 {
    v * 1e3
}

impl Session {
    pub(super) fn show(&mut self, what: &str, out: &mut String) -> Status {
        match what {
            "metrics" => match &self.last_report {
                Some(r) => out.push_str(&report::table(&r.walks, true)),
                None => {
                    let _ = writeln!(out, "error: no walk has run yet");
                    return Status::Failed;
                }
            },
            "settings" => return self.show_settings(out),
            "phases" => return self.show_phases(out),
            "gaits" => self.show_gaits(out),
            "cog" | "polygon" | "contacts" | "joints" => return self.show_state(what, out),
            other => {
                let _ = writeln!(
                    out,
                    "error: `:show {other}`: show one of {}",
                    SHOW.join(", ")
                );
                return Status::Failed;
            }
        }
        Status::Ok
    }

    /// The state shown: the paused simulation's, else the last run's end.
    fn shown_row(&self) -> Option<TraceRow> {
        self.stepper
            .as_ref()
            .and_then(|s| s.row().copied())
            .or_else(|| {
                self.last_report
                    .as_ref()
                    .and_then(|r| r.trace.last().copied())
            })
    }

    fn show_settings(&mut self, out: &mut String) -> Status {
        let Some(a) = self.analyze(&self.last_walks.clone(), out) else {
            return Status::Failed;
        };
        let s = a
            .program
            .as_ref()
            .and_then(|p| p.walks().next().map(|w| w.settings.clone()))
            .unwrap_or_default();
        let _ = writeln!(
            out,
            "transition {} s, stride {} mm, heading {} deg, clearance {} mm, turn {} deg\n\
             balance {}, kx {}, ky {}, dt {} ms, control_period {} ms, iterations {}, erp {}, cfm {}, friction {}",
            s.transition, mm(s.stride), s.heading.to_degrees(), mm(s.clearance), s.turn.to_degrees(),
            if s.balance { "on" } else { "off" }, s.kx, s.ky, s.dt * 1e3, s.control_period * 1e3,
            s.iterations, s.erp, s.cfm, s.friction
        );
        for (k, v) in &self.overrides {
            let _ = writeln!(out, "  set here: {k} {v}");
        }
        Status::Ok
    }

    fn show_phases(&mut self, out: &mut String) -> Status {
        let Some(a) = self.analyze(&self.last_walks.clone(), out) else {
            return Status::Failed;
        };
        match &a.program {
            Some(p) if !p.steps.is_empty() => out.push_str(&p.to_string()),
            _ => {
                let _ = writeln!(out, "no walks yet; the gaits are listed by `:show gaits`");
            }
        }
        Status::Ok
    }

    /// The gaits typed here, then those of each loaded file (and of the
    /// files they use).
    fn show_gaits(&self, out: &mut String) {
        let list = |gaits: &[String]| {
            if gaits.is_empty() {
                "none".to_string()
            } else {
                gaits.join(", ")
            }
        };
        for (file, gaits) in self.gaits_by_file() {
            match file {
                None => {
                    let _ = writeln!(out, "gaits defined here: {}", list(&gaits));
                }
                Some(f) => {
                    let shown = f.strip_prefix(&self.dir).unwrap_or(&f);
                    let _ = writeln!(out, "gaits of {}: {}", shown.display(), list(&gaits));
                }
            }
        }
    }

    fn show_state(&self, what: &str, out: &mut String) -> Status {
        let Some(r) = self.shown_row() else {
            let _ = writeln!(out, "error: no simulation yet: run a walk or `:step`");
            return Status::Failed;
        };
        match what {
            "cog" => {
                let _ = writeln!(
                    out,
                    "t = {:.3} s: CoG ({:.1}, {:.1}) mm",
                    r.t,
                    mm(r.cog[0]),
                    mm(r.cog[1])
                );
            }
            "polygon" if !r.centroid[0].is_finite() || !r.d_euc.is_finite() => {
                let down = r.contacts.iter().filter(|&&c| c).count();
                let _ = writeln!(
                    out,
                    "t = {:.3} s: no support polygon yet ({down} feet down), so no CoG error",
                    r.t
                );
            }
            "polygon" => {
                let _ = writeln!(
                    out,
                    "t = {:.3} s: support centroid ({:.1}, {:.1}) mm, CoG error ({:.1}, {:.1}) mm, {}, margin {:.1} mm",
                    r.t, mm(r.centroid[0]), mm(r.centroid[1]), mm(r.d[0]), mm(r.d[1]), super::step::d_euc(&r), mm(r.margin)
                );
            }
            "contacts" => {
                let down: Vec<String> = (0..6)
                    .filter(|&i| r.contacts[i])
                    .map(|i| (i + 1).to_string())
                    .collect();
                let _ = writeln!(out, "t = {:.3} s: feet down: {}", r.t, down.join(", "));
            }
            _ => {
                let _ = writeln!(out, "t = {:.3} s: joints, target / angle in deg", r.t);
                for leg in 0..6 {
                    let _ = write!(out, "  leg {}:", leg + 1);
                    for (j, name) in ["coxa", "femur", "tibia"].iter().enumerate() {
                        let _ = write!(
                            out,
                            " {name} {:.1}/{:.1}",
                            r.targets[leg][j].to_degrees(),
                            r.angles[leg][j].to_degrees()
                        );
                    }
                    out.push('\n');
                }
            }
        }
        Status::Ok
    }
}
