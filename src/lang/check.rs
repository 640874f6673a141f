//! Static checks on the loaded files: names (gaits, groups, settings), units
//! and ranges, leg sequencing, feet on the ground, durations and walks.
//! Everything found is reported; nothing here panics on any input.
//! Geometry (support polygon, reach) needs the compiled times and the robot,
//! and is checked after compiling, in `verify.rs`.

use std::collections::HashMap;

use super::ast::{self, GaitItem, Item, LegTarget, PhaseKind as AstKind};
pub use super::checked::{Checked, CheckedGait, CheckedPhase, CheckedStep, LEGS};
use super::diagnostic::{did_you_mean, Diagnostic};
use super::load::Loaded;
use super::program::PhaseKind;
use super::sequence::{sequence, Fault, Written, WrittenPhase};
use super::settings::{quantity_si, Settings};
use super::span::{Sources, Span};
use super::steps::{GaitSource, Scope};
use super::units::{self, Dim};

mod duty;

/// Most cycles a walk may last (its trace and its checks stay bounded).
pub const MAX_CYCLES: u32 = 1_000_000;

/// Checks everything; returns the checked program only if there is no error.
/// `overrides` (`--set`, REPL `:set`) apply over every file and gait setting.
pub fn check(
    loaded: &Loaded,
    sources: &Sources,
    overrides: &[ast::Setting],
) -> (Option<Checked>, Vec<Diagnostic>) {
    let mut c = Checker {
        diags: Vec::new(),
        sources,
    };
    let checked = c.run(loaded, overrides);
    let ok = !c.diags.iter().any(Diagnostic::is_error);
    (checked.filter(|_| ok), c.diags)
}

pub(super) struct Checker<'a> {
    pub(super) diags: Vec<Diagnostic>,
    sources: &'a Sources,
}

pub(super) type Groups<'a> = HashMap<&'a str, (&'a ast::GroupDef, [bool; LEGS])>;

impl<'a> Checker<'a> {
    pub(super) fn error(&mut self, d: Diagnostic) {
        self.diags.push(d);
    }

    pub(super) fn here(&self, span: Span) -> String {
        let (l, c) = self.sources.line_col(span.file, span.start);
        format!("{}:{l}:{c}", self.sources.path(span.file).display())
    }

    fn run(&mut self, loaded: &'a Loaded, overrides: &[ast::Setting]) -> Option<Checked> {
        // File-level settings and groups of every module.
        let mut module_settings = Vec::new();
        let mut module_items: Vec<Vec<&'a ast::Setting>> = Vec::new();
        let mut module_groups: Vec<Groups<'a>> = Vec::new();
        let mut gait_defs: Vec<(usize, &'a ast::GaitDef)> = Vec::new();
        for (m, module) in loaded.modules.iter().enumerate() {
            let settings: Vec<&ast::Setting> = module
                .ast
                .items
                .iter()
                .filter_map(|i| {
                    if let Item::Setting(s) = i {
                        Some(s)
                    } else {
                        None
                    }
                })
                .collect();
            module_settings.push(self.settings(&Settings::default(), &settings, true, overrides));
            module_items.push(settings);
            let mut groups = Groups::new();
            for item in &module.ast.items {
                match item {
                    Item::Group(g) => self.define_group(&mut groups, g),
                    Item::Gait(g) => gait_defs.push((m, g)),
                    Item::StrayDuty(span) => self.error(
                        Diagnostic::error(
                            *span,
                            "`duty` and `offsets` must be inside a `gait NAME { ... }` block",
                        )
                        .help("they describe one gait: put them between its braces"),
                    ),
                    Item::StrayPhase(p) => self.error(
                        Diagnostic::error(
                            p.span,
                            "a phase must be inside a `gait NAME { ... }` block",
                        )
                        .help("put the phases of a gait between its braces"),
                    ),
                    _ => {}
                }
            }
            module_groups.push(groups);
        }

        // Gaits: unique names across all files.
        let mut gaits = Vec::new();
        let mut sources: Vec<GaitSource<'a>> = Vec::new();
        let mut by_name: HashMap<&str, usize> = HashMap::new();
        for &(m, def) in &gait_defs {
            if let Some(&first) = by_name.get(def.name.node.as_str()) {
                let first_span: Span = gaits
                    .get(first)
                    .map_or(def.name.span, |g: &CheckedGait| g.span);
                let note = format!("first defined at {}", self.here(first_span));
                self.error(
                    Diagnostic::error(
                        def.name.span,
                        format!("gait `{}` is defined twice", def.name.node),
                    )
                    .label("second definition")
                    .note(note),
                );
                continue;
            }
            let (base, stride_span) = file_level(&module_settings[m], &module_items, m);
            let src = GaitSource {
                module: m,
                def,
                base,
                stride: stride_span,
            };
            let gait = self.gait(&src, &module_groups[m], &[], overrides);
            by_name.insert(def.name.node.as_str(), gaits.len());
            gaits.push(gait);
            sources.push(src);
        }

        let scope = Scope {
            gaits: &gaits,
            by_name: &by_name,
            sources: &sources,
            groups: &module_groups,
            overrides,
        };
        let steps = self.steps(loaded, &scope);
        let file_settings = module_settings.into_iter().next().unwrap_or_default();
        Some(Checked {
            file_settings,
            gaits,
            steps,
        })
    }

    /// Applies settings over `base`, reporting unknown names, duplicates and
    /// bad values; then the overrides.
    pub(super) fn settings(
        &mut self,
        base: &Settings,
        items: &[&ast::Setting],
        file_level: bool,
        overrides: &[ast::Setting],
    ) -> Settings {
        let mut s = base.clone();
        let mut seen: HashMap<&str, Span> = HashMap::new();
        for item in items {
            if let Some(first) = seen.get(item.name.node.as_str()) {
                let note = format!("first set at {}", self.here(*first));
                self.error(
                    Diagnostic::error(
                        item.name.span,
                        format!("`{}` is set twice here", item.name.node),
                    )
                    .label("set again")
                    .note(note),
                );
                continue;
            }
            seen.insert(item.name.node.as_str(), item.name.span);
            if let Err(d) = s.apply(item, file_level) {
                self.error(d);
            }
        }
        for o in overrides {
            // Errors in overrides are reported once, by the caller that parsed them.
            let _ = s.apply(o, true);
        }
        // Report a dt / control_period mismatch where one of them is written:
        // in an override (once), or in these items.
        let is_timing = |i: &&ast::Setting| matches!(i.name.node.as_str(), "dt" | "control_period");
        let written = overrides
            .iter()
            .find(is_timing)
            .or_else(|| items.iter().copied().find(is_timing));
        if let Some(item) = written {
            if let Err(d) = s.check_consistency(item.span) {
                if !self
                    .diags
                    .iter()
                    .any(|e| e.span == d.span && e.message == d.message)
                {
                    self.error(d);
                }
            }
        }
        s
    }

    fn define_group(&mut self, groups: &mut Groups<'a>, g: &'a ast::GroupDef) {
        if let Some((first, _)) = groups.get(g.name.node.as_str()) {
            let note = format!("first defined at {}", self.here(first.name.span));
            self.error(
                Diagnostic::error(
                    g.name.span,
                    format!("group `{}` is defined twice", g.name.node),
                )
                .label("second definition")
                .note(note),
            );
            return;
        }
        let mut legs = [false; LEGS];
        for r in &g.legs {
            match &r.target {
                LegTarget::Number(n) => {
                    if let Some(i) = self.leg_index(*n, r.span) {
                        if legs[i] {
                            self.error(Diagnostic::error(
                                r.span,
                                format!("leg {n} is listed twice in group `{}`", g.name.node),
                            ));
                        }
                        legs[i] = true;
                    }
                    if r.place {
                        self.error(
                            Diagnostic::error(r.span, "a group lists legs, not what they do").help(
                                format!(
                                "drop the `n` here and write `phase {}.n` to put the group down",
                                g.name.node
                            ),
                            ),
                        );
                    }
                }
                LegTarget::Group(name) => self.error(Diagnostic::error(
                    r.span,
                    format!("a group lists leg numbers, not other groups (`{name}`)"),
                )),
            }
        }
        groups.insert(g.name.node.as_str(), (g, legs));
    }

    fn leg_index(&mut self, n: u64, span: Span) -> Option<usize> {
        if (1..=LEGS as u64).contains(&n) {
            Some(n as usize - 1)
        } else {
            let shown = if n == u64::MAX {
                "a very large number".to_string()
            } else {
                n.to_string()
            };
            self.error(
                Diagnostic::error(span, format!("unknown leg {shown}"))
                    .label("not a leg of this robot")
                    .help("this robot has legs 1 to 6, clockwise from the front right"),
            );
            None
        }
    }

    /// Checks one gait from where it was defined (`src`), with the groups
    /// of its file, a walk's own settings over its own, and `--set` over all.
    pub(super) fn gait(
        &mut self,
        src: &GaitSource<'a>,
        file_groups: &Groups<'a>,
        walk: &[&ast::Setting],
        overrides: &[ast::Setting],
    ) -> CheckedGait {
        let (def, module, file_settings, file_stride) =
            (src.def, src.module, &src.base, src.stride);
        let items: Vec<&ast::Setting> = def
            .items
            .iter()
            .filter_map(|i| {
                if let GaitItem::Setting(s) = i {
                    Some(s)
                } else {
                    None
                }
            })
            .collect();
        let mut settings = self.settings(file_settings, &items, false, overrides);
        if !walk.is_empty() {
            // The walk's own settings go over the gait's, and `--set` over both.
            settings = self.settings(&settings, walk, false, overrides);
        }
        let mut groups = file_groups.clone();
        for item in &def.items {
            if let GaitItem::Group(g) = item {
                self.define_group(&mut groups, g);
            }
        }

        let duty_form = def
            .items
            .iter()
            .any(|i| matches!(i, GaitItem::Duty(_) | GaitItem::Offsets(_)));
        let (written, durations) = if duty_form {
            self.duty_phases(def, &settings, &groups)
        } else {
            self.written_phases(def, &settings, &groups)
        };
        let (states, faults) = sequence(&written);
        for (fault, span) in faults {
            let d = self.sequence_diagnostic(fault, span, &def.name.node);
            self.error(d);
        }
        let phases: Vec<CheckedPhase> = states
            .into_iter()
            .zip(&written)
            .zip(durations)
            .map(|(((kind, legs), w), duration)| CheckedPhase {
                kind,
                legs,
                duration,
                span: w.span,
            })
            .collect();
        let moves = settings.stride != 0.0 || settings.turn != 0.0;
        let recovers = phases.iter().any(|p| p.kind == PhaseKind::Recovery);
        if !settings.balance && moves && !recovers && !phases.is_empty() {
            self.diags.push(
                Diagnostic::warning(
                    def.name.span,
                    format!(
                        "with `balance off` and no `recovery`, the trunk of `{}` never moves forward",
                        def.name.node
                    ),
                )
                .note("the legs step by the stride and the trunk stays where it started: the walk goes nowhere")
                .help("add a `recovery` phase (all feet down, it pulls the trunk by the stride), or turn balance on"),
            );
        }
        // A duty form that does not expand has said why.
        if phases.is_empty() && !duty_form {
            self.error(
                Diagnostic::error(
                    def.name.span,
                    format!("gait `{}` has no phases", def.name.node),
                )
                .help("add phases like `phase 1-5-3` and `phase 1n-5n-3n`"),
            );
        }
        CheckedGait {
            name: def.name.node.clone(),
            module,
            settings,
            phases,
            span: def.name.span,
            stride_span: stride_span(overrides.iter())
                .or_else(|| stride_span(walk.iter().copied()))
                .or_else(|| stride_span(items.iter().copied()))
                .or(file_stride),
        }
    }

    /// The phases of a gait as written, and their durations, s.
    fn written_phases(
        &mut self,
        def: &'a ast::GaitDef,
        settings: &Settings,
        groups: &Groups<'a>,
    ) -> (Vec<WrittenPhase>, Vec<f64>) {
        let mut written = Vec::new();
        let mut durations = Vec::new();
        for item in &def.items {
            let GaitItem::Phase(p) = item else { continue };
            durations.push(self.duration(p, settings));
            let legs = match &p.kind {
                AstKind::Recovery => Written::Recovery,
                AstKind::Legs(refs) => Written::Legs(
                    refs.iter()
                        .flat_map(|r| {
                            self.resolve(r, groups)
                                .into_iter()
                                .map(move |(i, place)| (i, place, r.span))
                        })
                        .collect(),
                ),
            };
            written.push(WrittenPhase { span: p.span, legs });
        }
        (written, durations)
    }

    /// A sequencing fault in words.
    fn sequence_diagnostic(&self, fault: Fault, span: Span, gait: &str) -> Diagnostic {
        match fault {
            Fault::TwiceInPhase { leg } => {
                Diagnostic::error(span, format!("leg {leg} appears twice in this phase"))
            }
            Fault::LiftedAgain { leg, lifted } => Diagnostic::error(
                span,
                format!("leg {leg} is lifted again while it is still in the air"),
            )
            .note(if lifted.start > span.start {
                format!(
                    "lifted at {}, in the cycle before: a leg still in the air at the cycle's end is carried into the next",
                    self.here(lifted)
                )
            } else {
                format!("lifted at {}", self.here(lifted))
            })
            .help(format!("put it down first with `{leg}n`")),
            Fault::PlacedUnlifted { leg } => {
                Diagnostic::error(span, format!("leg {leg} is put down but was never lifted"))
                    .help(format!("lift it in an earlier phase with `{leg}`, or in a later one to carry it across the cycle's end"))
            }
            Fault::RecoveryInAir { legs } => Diagnostic::error(
                span,
                format!(
                    "`recovery` needs every foot down, but leg{} {} still in the air",
                    if legs.len() == 1 { "" } else { "s" },
                    if legs.len() == 1 {
                        format!("{} is", legs[0])
                    } else {
                        format!("{} are", join(&legs, ", "))
                    }
                ),
            ),
            Fault::TooFewFeet { down } => Diagnostic::error(
                span,
                format!(
                    "only {} {} on the ground in this phase{}",
                    down.len(),
                    if down.len() == 1 { "foot" } else { "feet" },
                    if down.is_empty() {
                        String::new()
                    } else {
                        format!(
                            " (leg{} {})",
                            if down.len() == 1 { "" } else { "s" },
                            join(&down, ", ")
                        )
                    }
                ),
            )
            .note("a statically stable stance needs at least three feet down"),
            Fault::NeverPlaced { legs } => {
                let (what, verb, them) = if legs.len() == 1 {
                    ("leg", "is", "it")
                } else {
                    ("legs", "are", "them")
                };
                let places: Vec<String> = legs.iter().map(|l| format!("{l}n")).collect();
                Diagnostic::error(
                    span,
                    format!(
                        "{what} {} {verb} lifted but never put down",
                        join(&legs, ", ")
                    ),
                )
                .help(format!(
                    "add `{}` to a later phase of `{gait}`, or to an earlier one to put {them} down early in the next cycle",
                    places.join("-")
                ))
            }
        }
    }

    /// The legs a leg reference names, each with its `n`.
    fn resolve(&mut self, r: &ast::LegRef, groups: &Groups<'a>) -> Vec<(usize, bool)> {
        match &r.target {
            LegTarget::Number(n) => self
                .leg_index(*n, r.span)
                .map(|i| vec![(i, r.place)])
                .unwrap_or_default(),
            LegTarget::Group(name) => match groups.get(name.as_str()) {
                Some((_, legs)) => (0..LEGS)
                    .filter(|&i| legs[i])
                    .map(|i| (i, r.place))
                    .collect(),
                None => {
                    let mut d = Diagnostic::error(r.span, format!("unknown leg group `{name}`"))
                        .label("not a group");
                    if let Some(base) = name.strip_suffix('n').filter(|b| groups.contains_key(b)) {
                        d = d.help(format!("to put group `{base}` down, write `{base}.n`"));
                    } else if let Some(m) = did_you_mean(name, groups.keys().copied()) {
                        d = d.help(format!("did you mean `{m}`?"));
                    } else {
                        d = d.help(
                            "legs are numbers 1 to 6, or groups defined with `group NAME = 1-5-3`",
                        );
                    }
                    self.error(d);
                    Vec::new()
                }
            },
        }
    }

    fn duration(&mut self, p: &ast::Phase, settings: &Settings) -> f64 {
        let Some(q) = &p.duration else {
            return settings.transition;
        };
        let value = match &q.unit {
            Some(u) if units::is_transitions(&u.node) => Ok(q.value * settings.transition),
            _ => quantity_si(q, Dim::Time, "a phase duration"),
        };
        match value {
            Ok(t) if t > 0.0 && t.is_finite() => t,
            Ok(t) => {
                self.error(
                    Diagnostic::error(
                        q.span,
                        format!(
                            "a phase must last more than zero, got {} s",
                            crate::number::readable(t)
                        ),
                    )
                    .label("zero or negative duration"),
                );
                settings.transition
            }
            Err(d) => {
                self.error(d.help("a phase lasts a time (ms or s) or a number of transitions, like `for 2 transitions`"));
                settings.transition
            }
        }
    }
}

/// The file-level settings a gait of module `m` starts from: its own
/// file's, then, for a gait `use`d from another file, the main file's (the
/// file that walks it); the gait's own settings and `--set` go over these.
/// Also where its stride was set. Errors in the main file's settings were
/// reported with that file.
fn file_level(own: &Settings, items: &[Vec<&ast::Setting>], m: usize) -> (Settings, Option<Span>) {
    let mut s = own.clone();
    let mut stride = stride_span(items[m].iter().copied());
    if m != 0 {
        for item in &items[0] {
            let _ = s.apply(item, true);
        }
        stride = stride_span(items[0].iter().copied()).or(stride);
    }
    (s, stride)
}

/// The span of the last `stride` among `items`.
fn stride_span<'s>(items: impl Iterator<Item = &'s ast::Setting>) -> Option<Span> {
    items
        .filter(|i| i.name.node == "stride")
        .last()
        .map(|i| i.span)
}

fn join(legs: &[usize], sep: &str) -> String {
    legs.iter()
        .map(|l| l.to_string())
        .collect::<Vec<_>>()
        .join(sep)
}
