//! A gait in the duty-factor form (`duty 1/2`, `offsets 1-5-3:0 6-2-4:1/2`):
//! its statements checked, then expanded into phases by `lang::expand`.

use super::{Checker, Groups, LEGS};
use crate::lang::ast::{self, GaitItem};
use crate::lang::diagnostic::Diagnostic;
use crate::lang::expand::{Entry, Form};
use crate::lang::ratio::{self, Ratio};
use crate::lang::sequence::WrittenPhase;
use crate::lang::settings::Settings;
use crate::lang::span::Span;

impl<'a> Checker<'a> {
    /// The phases a gait's `duty` and `offsets` expand to, and their
    /// durations, s; none, with the errors reported, if they do not.
    pub(super) fn duty_phases(
        &mut self,
        def: &'a ast::GaitDef,
        settings: &Settings,
        groups: &Groups<'a>,
    ) -> (Vec<WrittenPhase>, Vec<f64>) {
        let mut duties = Vec::new();
        let mut offsets = Vec::new();
        let mut phase = None;
        for item in &def.items {
            match item {
                GaitItem::Duty(d) => duties.push(d),
                GaitItem::Offsets(o) => offsets.push(o),
                GaitItem::Phase(p) => phase = phase.or(Some(p.span)),
                _ => {}
            }
        }
        let errors = self.error_count();
        if let [first, again, ..] = duties.as_slice() {
            let note = format!("first written at {}", self.here(first.span));
            self.error(
                Diagnostic::error(again.span, "`duty` is written twice in this gait")
                    .label("written again")
                    .note(note),
            );
        }
        let form = duties
            .first()
            .map(|d| d.span)
            .or(offsets.first().map(|o| o.keyword))
            .unwrap_or(def.name.span);
        if let Some(span) = phase {
            self.error(
                Diagnostic::error(
                    span,
                    format!(
                        "gait `{}` is written with `duty` and `offsets`, so it cannot also list phases",
                        def.name.node
                    ),
                )
                .also(form, "the duty-factor form")
                .help("write either its phases or its duty factor and offsets"),
            );
        }
        let duty = self.duty(duties.first().copied(), offsets.first().copied());
        let entries = self.entries(&offsets, groups);
        if self.error_count() > errors {
            return (Vec::new(), Vec::new());
        }
        let (Some((duty, duty_span)), Some(entries)) = (duty, entries) else {
            return (Vec::new(), Vec::new());
        };
        let form = Form {
            duty,
            duty_span,
            entries: &entries,
            transition: settings.transition,
        };
        match form.expand() {
            Ok(phases) => phases,
            Err(diags) => {
                self.diags.extend(diags);
                (Vec::new(), Vec::new())
            }
        }
    }

    fn error_count(&self) -> usize {
        self.diags.iter().filter(|d| d.is_error()).count()
    }

    /// The duty factor, checked to be in (0, 1), and its statement.
    fn duty(
        &mut self,
        duty: Option<&ast::Duty>,
        offsets: Option<&ast::Offsets>,
    ) -> Option<(Ratio, Span)> {
        let Some(d) = duty else {
            if let Some(o) = offsets {
                self.error(
                    Diagnostic::error(o.keyword, "`offsets` needs a `duty` in the same gait")
                        .help("add e.g. `duty 1/2`: the fraction of the cycle each foot is down"),
                );
            }
            return None;
        };
        if offsets.is_none() {
            self.error(
                Diagnostic::error(d.span, "`duty` needs `offsets` in the same gait")
                    .help("add e.g. `offsets 1-5-3:0 6-2-4:1/2`: when in the cycle each leg lifts"),
            );
        }
        let r = match ratio::parse(&d.value) {
            Ok(r) => r,
            Err(e) => {
                self.error(e);
                return None;
            }
        };
        if r <= Ratio::ZERO || r >= Ratio::ONE {
            self.error(
                Diagnostic::error(
                    d.value.span,
                    format!(
                        "the duty factor must be above 0 and below 1, got {}",
                        d.value.node
                    ),
                )
                .label("not a fraction of the cycle")
                .note("it is the fraction of the cycle each foot is on the ground: 1/2 for the tripod, 5/6 for the wave"),
            );
            return None;
        }
        Some((r, d.span))
    }

    /// Every entry of the `offsets`, its legs resolved and its fraction
    /// read; `None` if some leg is listed twice or not at all.
    fn entries(&mut self, offsets: &[&ast::Offsets], groups: &Groups<'a>) -> Option<Vec<Entry>> {
        let first = offsets.first()?;
        let mut seen: [Option<Span>; LEGS] = [None; LEGS];
        let mut out = Vec::new();
        let mut ok = true;
        for e in offsets.iter().flat_map(|o| &o.entries) {
            let mut legs = Vec::new();
            for r in &e.legs {
                if r.place {
                    self.error(
                        Diagnostic::error(r.span, "an offset names legs, not what they do")
                            .help("drop the `n`: an offset says when the legs lift, and they are put down by themselves"),
                    );
                    ok = false;
                }
                for (i, _) in self.resolve(r, groups) {
                    if let Some(at) = seen[i] {
                        let note = format!("its first offset is at {}", self.here(at));
                        self.error(
                            Diagnostic::error(r.span, format!("leg {} has two offsets", i + 1))
                                .label("given again")
                                .note(note)
                                .help("each leg lifts once a cycle: give it one offset"),
                        );
                        ok = false;
                    } else {
                        seen[i] = Some(r.span);
                        legs.push((i, r.span));
                    }
                }
            }
            match self.offset(&e.at) {
                Some(at) => out.push(Entry {
                    legs,
                    at,
                    span: e.span,
                    at_span: e.at.span,
                }),
                None => ok = false,
            }
        }
        let missing: Vec<String> = (0..LEGS)
            .filter(|&i| seen[i].is_none())
            .map(|i| (i + 1).to_string())
            .collect();
        if !missing.is_empty() {
            let (what, verb) = if missing.len() == 1 {
                ("leg", "has")
            } else {
                ("legs", "have")
            };
            self.error(
                Diagnostic::error(
                    first.keyword,
                    format!("{what} {} {verb} no offset", missing.join(", ")),
                )
                .label("every leg needs one")
                .help(format!(
                    "add `{}:FRACTION`: when in the cycle it lifts, from 0 to below 1",
                    missing.join("-")
                )),
            );
            ok = false;
        }
        ok.then_some(out)
    }

    /// An offset: a fraction of the cycle, from 0 to below 1.
    fn offset(&mut self, f: &ast::Fraction) -> Option<Ratio> {
        let r = match ratio::parse(f) {
            Ok(r) => r,
            Err(e) => {
                self.error(e);
                return None;
            }
        };
        if r < Ratio::ZERO || r >= Ratio::ONE {
            self.error(
                Diagnostic::error(
                    f.span,
                    format!(
                        "an offset must be from 0 to below 1 of the cycle, got {}",
                        f.node
                    ),
                )
                .label("not a fraction of the cycle")
                .help("an offset is when in the cycle the legs lift: 0 at its start, 1/2 halfway"),
            );
            return None;
        }
        Some(r)
    }
}
