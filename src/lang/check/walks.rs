//! A walk's amount: whole cycles, given or from a distance, a turn or a
//! time.

use super::{CheckedGait, Checker, MAX_CYCLES};
use crate::lang::ast::{self, Amount};
use crate::lang::diagnostic::{did_you_mean, Diagnostic};
use crate::lang::settings::quantity_si;
use crate::lang::span::Span;
use crate::lang::units::{self, Dim};

impl Checker<'_> {
    /// Whole cycles of a walk: given, or from a distance, a turn or a time.
    pub(super) fn cycles(&mut self, w: &ast::Walk, gait: &CheckedGait) -> Option<u32> {
        let s = &gait.settings;
        let span = w.amount.span;
        let q = match &w.amount.node {
            Amount::Cycles(n) => return self.whole_cycles(*n as f64, span),
            Amount::Quantity(q) => q,
        };
        let unit = q.unit.as_ref();
        let dim = unit.and_then(|u| units::lookup(&u.node)).map(|(d, _)| d);
        let (per_cycle, unit_name, scale) = match dim {
            Some(Dim::Length) => (s.stride, "mm", 1e3),
            Some(Dim::Angle) => (s.turn, "deg", 180.0 / std::f64::consts::PI),
            Some(Dim::Time) => (gait.phases.iter().map(|p| p.duration).sum(), "s", 1.0),
            _ => {
                self.not_an_amount(q, span);
                return None;
            }
        };
        let amount = quantity_si(q, dim.unwrap_or(Dim::Number), "the walk").ok()?;
        let cycles = amount / per_cycle;
        if per_cycle == 0.0 || per_cycle.is_nan() || !cycles.is_finite() || cycles <= 0.0 {
            let what = match unit_name {
                "mm" => "its stride is zero",
                "deg" => "it does not turn, or turns the other way",
                _ => "its cycle takes no time",
            };
            self.error(Diagnostic::error(
                span,
                format!("gait `{}` cannot cover this: {what}", gait.name),
            ));
            return None;
        }
        // 0.27 m / 0.03 m is 9.000000000000002: a ratio this close to a whole
        // number is that number. Each operand carries a relative rounding
        // error of about 1e-16 (parsing, the unit factor, the division), so
        // 1e-9 of the count is a million times that, and still far below a
        // fraction a user can mean: 1 mm over the 1e6 cycles of a 30 mm
        // stride is 3e-8 of the count.
        let nearest = cycles.round();
        let snapped = (cycles - nearest).abs() <= 1e-9 * nearest.max(1.0);
        let cycles = if snapped { nearest } else { cycles };
        let whole = cycles.ceil();
        if whole > f64::from(MAX_CYCLES) {
            self.error(
                Diagnostic::error(
                    span,
                    format!(
                        "this makes {} cycles of `{}`; a walk lasts at most {MAX_CYCLES}",
                        if whole < 1e15 {
                            format!("{whole:.0}")
                        } else {
                            "more than 10^15".to_string()
                        },
                        gait.name
                    ),
                )
                .note(format!(
                    "one cycle covers {:.3} {unit_name}",
                    crate::number::readable(per_cycle * scale)
                )),
            );
            return None;
        }
        if !snapped {
            self.diags.push(
                Diagnostic::warning(
                    span,
                    format!(
                        "this is {cycles:.2} cycles of `{}`; the walk makes {whole}",
                        gait.name
                    ),
                )
                .note(format!(
                    "one cycle covers {:.3} {unit_name}",
                    crate::number::readable(per_cycle * scale)
                )),
            );
        }
        Some(whole as u32)
    }

    /// `N cycles`: a whole number from 1 to [`MAX_CYCLES`].
    fn whole_cycles(&mut self, n: f64, span: Span) -> Option<u32> {
        if n.fract() == 0.0 && (1.0..=f64::from(MAX_CYCLES)).contains(&n) {
            return Some(n as u32);
        }
        let shown = if n >= 1e15 {
            "a very large number".to_string()
        } else {
            n.to_string()
        };
        self.error(Diagnostic::error(
            span,
            format!("a walk lasts a whole number of cycles, from 1 to {MAX_CYCLES}, got {shown}"),
        ));
        None
    }

    /// A walk's amount that is no amount: a part or too many cycles, a
    /// misspelt `cycles`, or a quantity of another kind.
    fn not_an_amount(&mut self, q: &ast::Quantity, span: Span) {
        let unit = q.unit.as_ref().map(|u| u.node.as_str());
        if matches!(unit, Some("cycles" | "cycle")) {
            self.whole_cycles(q.value, span);
            return;
        }
        if let (Some(u), Some(_)) = (
            &q.unit,
            unit.and_then(|u| did_you_mean(u, ["cycles", "cycle"])),
        ) {
            self.error(
                Diagnostic::error(u.span, format!("unknown unit `{}`", u.node))
                    .help("did you mean `cycles`?"),
            );
            return;
        }
        self.error(
            Diagnostic::error(span, "a walk lasts a number of cycles, a distance, a turn or a time")
                .help("write e.g. `walk tripod 5 cycles`, `walk tripod 150 mm`, `walk turn 90 deg` or `walk tripod 15 s`"),
        );
    }
}
