//! The main file's statements: walks (with settings of their own), stands
//! and `repeat` blocks, in order, each walk's cycles from its amount.

use std::collections::HashMap;

use super::ast::{self, Amount, Item};
use super::check::{Checker, Groups, MAX_CYCLES};
use super::checked::{CheckedGait, CheckedStep, Repetition};
use super::diagnostic::{did_you_mean, Diagnostic};
use super::load::Loaded;
use super::settings::{quantity_si, spec, BodyPose, Settings};
use super::span::Span;
use super::units::{self, Dim};

/// Most walks and stands a program may have, `repeat` blocks unrolled:
/// each is a row of the report.
pub const MAX_STEPS: usize = 10_000;

/// Where a gait was defined and what it starts from: enough to check it
/// again with a walk's own settings.
pub(super) struct GaitSource<'a> {
    pub module: usize,
    pub def: &'a ast::GaitDef,
    pub base: Settings,
    pub stride: Option<Span>,
}

/// What the statements are checked against.
pub(super) struct Scope<'s, 'a> {
    pub gaits: &'s [CheckedGait],
    pub by_name: &'s HashMap<&'a str, usize>,
    pub sources: &'s [GaitSource<'a>],
    pub groups: &'s [Groups<'a>],
    pub overrides: &'s [ast::Setting],
}

impl<'a> Checker<'a> {
    /// The main module's statements, in order, `repeat` blocks unrolled.
    pub(super) fn steps(&mut self, loaded: &'a Loaded, scope: &Scope<'_, 'a>) -> Vec<CheckedStep> {
        let items = loaded
            .modules
            .first()
            .map(|m| m.ast.items.as_slice())
            .unwrap_or(&[]);
        let mut steps = Vec::new();
        self.block(items, scope, &mut steps);
        steps
    }

    /// Appends the steps of `items` to `out`, keeping `out` within
    /// [`MAX_STEPS`] (a `repeat` past it is an error at its count).
    fn block(&mut self, items: &'a [Item], scope: &Scope<'_, 'a>, out: &mut Vec<CheckedStep>) {
        for item in items {
            match item {
                Item::Walk(w) => {
                    if let Some(step) = self.walk(w, scope) {
                        self.push_step(out, step, w.span);
                    }
                }
                Item::Stand(s) => match quantity_si(&s.duration, Dim::Time, "`stand`") {
                    Ok(t) if t > 0.0 => self.push_step(
                        out,
                        CheckedStep::Stand {
                            seconds: t,
                            span: s.span,
                            repetition: Vec::new(),
                        },
                        s.span,
                    ),
                    Ok(t) => self.error(Diagnostic::error(
                        s.duration.span,
                        format!(
                            "`stand` must last more than zero, got {} s",
                            crate::number::readable(t)
                        ),
                    )),
                    Err(d) => self.error(d),
                },
                Item::Repeat(r) => self.repeat(r, scope, out),
                Item::Pose(p) => {
                    if let Some(step) = self.pose(p) {
                        self.push_step(out, step, p.span);
                    }
                }
                _ => {}
            }
        }
    }

    /// Appends `step`, or, for the first one past [`MAX_STEPS`], says so at
    /// `span` (the steps after it are dropped: the program does not run).
    fn push_step(&mut self, out: &mut Vec<CheckedStep>, step: CheckedStep, span: Span) {
        if out.len() < MAX_STEPS {
            out.push(step);
        } else if out.len() == MAX_STEPS {
            out.push(step);
            self.error(Diagnostic::error(
                span,
                format!("this makes more than {MAX_STEPS} walks and stands in the program, the most it may have"),
            )
            .note("each is a row of the report; `repeat` blocks count every time round"));
        }
    }

    fn repeat(&mut self, r: &'a ast::Repeat, scope: &Scope<'_, 'a>, out: &mut Vec<CheckedStep>) {
        let times = match r.count.node {
            Some(n @ 1..) if n as usize <= MAX_STEPS => n as u32,
            n => {
                let got = n.map_or("a number too large".to_string(), |n| n.to_string());
                self.error(Diagnostic::error(
                    r.count.span,
                    format!("`repeat` runs its block a whole number of times, from 1 to {MAX_STEPS}, got {got}"),
                ));
                return;
            }
        };
        let mut body = Vec::new();
        self.block(&r.items, scope, &mut body);
        if r.items.is_empty() {
            self.diags.push(
                Diagnostic::warning(r.span, "this `repeat` block is empty: it does nothing")
                    .help("put walks, stands or poses between its braces"),
            );
        }
        if body.is_empty() {
            return;
        }
        let total = body.len().saturating_mul(times as usize);
        if out.len().saturating_add(total) > MAX_STEPS {
            self.error(
                Diagnostic::error(
                    r.count.span,
                    format!(
                        "`repeat {times}` of {} makes {total} walks and stands, and the program may have at most {MAX_STEPS}",
                        plural(body.len(), "walk or stand", "walks and stands"),
                    ),
                )
                .label("too many times")
                .note("each is a row of the report; nested blocks multiply"),
            );
            return;
        }
        for i in 1..=times {
            for step in &body {
                let mut step = step.clone();
                step.repetition_mut().insert(
                    0,
                    Repetition {
                        index: i,
                        of: times,
                    },
                );
                out.push(step);
            }
        }
    }

    /// A `walk`: its gait (checked again with the walk's own settings, if
    /// it has any) and its cycles.
    fn walk(&mut self, w: &'a ast::Walk, scope: &Scope<'_, 'a>) -> Option<CheckedStep> {
        let Some(&g) = scope.by_name.get(w.gait.node.as_str()) else {
            let by_name = scope.by_name;
            let mut d = Diagnostic::error(w.gait.span, format!("unknown gait `{}`", w.gait.node))
                .label("no gait of this name");
            d = match did_you_mean(&w.gait.node, by_name.keys().copied()) {
                Some(m) => d.help(format!("did you mean `{m}`?")),
                None if by_name.is_empty() => {
                    d.help("define it with `gait NAME { ... }` or `use` a file that does")
                }
                None => d.note(format!("the gaits are: {}", sorted_names(by_name))),
            };
            self.error(d);
            return None;
        };
        for b in &w.bare {
            self.bare_word(b);
        }
        let variant = if w.settings.is_empty() {
            None
        } else {
            let src = &scope.sources[g];
            let own: Vec<&ast::Setting> = w.settings.iter().collect();
            Some(Box::new(self.gait(
                src,
                &scope.groups[src.module],
                &own,
                scope.overrides,
            )))
        };
        let cycles = self.cycles(w, variant.as_deref().unwrap_or(&scope.gaits[g]))?;
        // What the walk used of its own: `--set` goes over it.
        let overridden =
            |s: &&ast::Setting| scope.overrides.iter().any(|o| o.name.node == s.name.node);
        let with = w
            .settings
            .iter()
            .filter(|s| !overridden(s))
            .map(setting_text)
            .collect::<Vec<_>>()
            .join(", ");
        Some(CheckedStep::Walk {
            gait: g,
            cycles,
            span: w.span,
            variant,
            with,
            repetition: Vec::new(),
        })
    }

    /// A `pose` statement: each item a part of the pose, once, in range.
    fn pose(&mut self, p: &ast::Pose) -> Option<CheckedStep> {
        let mut s = Settings::default();
        let mut seen: Vec<&str> = Vec::new();
        let errors = self.diags.len();
        for item in &p.items {
            let short = item
                .name
                .node
                .strip_prefix("body_")
                .unwrap_or(&item.name.node);
            let Some(name) = BodyPose::NAMES.iter().find(|n| n[5..] == *short) else {
                let mut d = Diagnostic::error(
                    item.name.span,
                    format!("`{}` is not part of a pose", item.name.node),
                )
                .note("a pose takes `height`, `roll`, `pitch`, `yaw`, `x` and `y`");
                if let Some(m) = did_you_mean(short, ["height", "roll", "pitch", "yaw", "x", "y"]) {
                    d = d.help(format!("did you mean `{m}`?"));
                }
                self.error(d);
                continue;
            };
            if seen.contains(name) {
                self.error(Diagnostic::error(
                    item.name.span,
                    format!("the body's {short} is given twice in this pose"),
                ));
                continue;
            }
            seen.push(name);
            let mut named = item.clone();
            named.name.node = name.to_string();
            if let Err(d) = s.apply(&named, false) {
                self.error(d);
            }
        }
        let seconds = match &p.duration {
            None => None,
            Some(q) => match quantity_si(q, Dim::Time, "a pose's `for`") {
                Ok(t) if t > 0.0 => Some(t),
                Ok(_) => {
                    self.error(Diagnostic::error(
                        q.span,
                        "a pose takes more than zero time",
                    ));
                    None
                }
                Err(d) => {
                    self.error(d);
                    None
                }
            },
        };
        (self.diags.len() == errors).then_some(CheckedStep::Pose {
            pose: s.body,
            seconds,
            span: p.span,
            repetition: Vec::new(),
        })
    }

    /// A name after a walk's amount with no value: a setting missing its
    /// value, or a word that has no place there.
    fn bare_word(&mut self, b: &ast::Ident) {
        let d = if let Some(spec) = spec(&b.node) {
            Diagnostic::error(b.span, format!("`{}` needs a value here", b.node)).help(format!(
                "write it with its value, like `{} {}`",
                spec.name, spec.default
            ))
        } else {
            Diagnostic::error(
                b.span,
                format!("unexpected `{}` after the end of the statement", b.node),
            )
            .help("write one statement per line, or separate them with `;`")
        };
        self.error(d);
    }

    /// Whole cycles of a walk: given, or from a distance, a turn or a time.
    fn cycles(&mut self, w: &ast::Walk, gait: &CheckedGait) -> Option<u32> {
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

/// A walk's setting as the walk's row shows it: `heading 45 deg`.
fn setting_text(s: &ast::Setting) -> String {
    let value = match &s.value.node {
        ast::Value::Quantity(q) => match &q.unit {
            Some(u) => format!("{} {}", crate::number::readable(q.value), u.node),
            None => crate::number::readable(q.value).to_string(),
        },
        ast::Value::Switch(on) => if *on { "on" } else { "off" }.to_string(),
        ast::Value::Text(t) => format!("\"{t}\""),
        ast::Value::Word(w) => w.clone(),
    };
    format!("{} {value}", s.name.node)
}

fn plural(n: usize, one: &str, many: &str) -> String {
    if n == 1 {
        format!("1 {one}")
    } else {
        format!("{n} {many}")
    }
}

fn sorted_names(names: &HashMap<&str, usize>) -> String {
    let mut v: Vec<&str> = names.keys().copied().collect();
    v.sort_unstable();
    v.iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}
