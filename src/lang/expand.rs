//! The duty-factor form of a gait (`duty 5/6`, `offsets 3:0 2:1/6 ...`)
//! expanded into the phases the hand-written form would list.
//!
//! A swing takes three transitions, as in the shipped gaits: the leg lifts
//! and is carried for two (`phase 1-5-3 for 2 transitions`), then is put
//! down in one (`phase 1n-5n-3n`). With duty factor `β` a foot is down
//! `β` of the cycle, so a cycle is `3 / (1 - β)` transitions. A leg with
//! offset `φ` lifts `φ` of the way into the cycle, starts down two
//! transitions later and lands one after that: past the cycle's end, early
//! in the next cycle, for an offset above `β` (the swing crosses the end,
//! its `n` written before its lift, as `lang::sequence` reads it). Every
//! such time, within the cycle, starts a phase; a phase lasts until the
//! next. All of it is exact arithmetic in
//! transitions, and a phase's duration is its whole or fractional number of
//! transitions times `transition`, as `for 2 transitions` is.

use super::checked::LEGS;
use super::diagnostic::Diagnostic;
use super::ratio::Ratio;
use super::sequence::{Written, WrittenPhase};
use super::span::Span;

/// Transitions in a swing: lift and carry (two), put down (one).
pub const SWING: i128 = 3;
/// Transitions from a lift to the start of its put-down.
const TO_PLACE: i128 = 2;

/// One entry of `offsets`, checked: its legs (indices), its offset as a
/// fraction of the cycle, and where it was written.
#[derive(Debug, Clone)]
pub struct Entry {
    /// Leg indices with the span of each one's reference.
    pub legs: Vec<(usize, Span)>,
    pub at: Ratio,
    /// The whole entry (`2:1/6`) and its fraction (`1/6`).
    pub span: Span,
    pub at_span: Span,
}

/// The duty factor and the entries, every leg in exactly one.
pub struct Form<'e> {
    pub duty: Ratio,
    pub duty_span: Span,
    pub entries: &'e [Entry],
    /// `transition`, s.
    pub transition: f64,
}

/// The expanded cycle: phases as if written, and their durations, s.
pub type Phases = (Vec<WrittenPhase>, Vec<f64>);

/// What happens to a leg at an event time.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Event {
    Lift,
    Place,
    Land,
}

impl Event {
    /// What the legs of `e` do, agreeing with their number.
    fn verb(self, e: &Entry) -> &'static str {
        let one = e.legs.len() == 1;
        match (self, one) {
            (Event::Lift, true) => "lifts",
            (Event::Lift, false) => "lift",
            (Event::Place, true) => "starts down",
            (Event::Place, false) => "start down",
            (Event::Land, true) => "lands",
            (Event::Land, false) => "land",
        }
    }
}

impl Form<'_> {
    /// The cycle, transitions.
    pub fn cycle(&self) -> Ratio {
        Ratio::int(SWING) / (Ratio::ONE - self.duty)
    }

    /// When entry `e`'s legs lift, transitions from the cycle's start.
    fn lift(&self, e: &Entry) -> Ratio {
        e.at * self.cycle()
    }

    /// Entry `e`'s events: lift, start down, land.
    fn events(&self, e: &Entry) -> [(Event, Ratio); 3] {
        let lift = self.lift(e);
        [
            (Event::Lift, lift),
            (Event::Place, lift + Ratio::int(TO_PLACE)),
            (Event::Land, lift + Ratio::int(SWING)),
        ]
    }

    /// A time of the cycle's events as the time within a cycle: a swing's
    /// start down and landing past the cycle's end are early in the next.
    fn within(&self, t: Ratio) -> Ratio {
        if t >= self.cycle() {
            t - self.cycle()
        } else {
            t
        }
    }

    /// Whether `t` is strictly inside the time `from` to `from + length`
    /// of some cycle (the cycle repeats).
    fn inside(&self, t: Ratio, from: Ratio, length: Ratio) -> bool {
        let d = self.within(self.within(t) + self.cycle() - self.within(from));
        Ratio::ZERO < d && d < length
    }

    /// A time in transitions as seconds, for a message.
    fn seconds(&self, t: Ratio) -> String {
        format!("{:.3} s", t.to_f64() * self.transition)
    }

    /// The phases, or what keeps the offsets from making a cycle.
    pub fn expand(&self) -> Result<Phases, Vec<Diagnostic>> {
        let mut errors = self.split_placings();
        if errors.is_empty() {
            errors = self.too_few_feet();
        }
        if !errors.is_empty() {
            return Err(errors);
        }
        let times = self.times();
        let mut phases = Vec::with_capacity(times.len());
        let mut durations = Vec::with_capacity(times.len());
        for w in times.windows(2) {
            let (t, next) = (w[0], w[1]);
            let mut refs = Vec::new();
            // The phase is the offset that lifts in it, if one does (its
            // legs are what the phase is about), else the first with an
            // event there.
            let (mut lifting, mut span) = (None, None);
            for e in self.entries {
                let [lift, place, land] = self.events(e).map(|(_, t)| self.within(t));
                if t == lift || t == place {
                    refs.extend(e.legs.iter().map(|&(i, s)| (i, t == place, s)));
                }
                if lifting.is_none() && t == lift {
                    lifting = Some(e.span);
                }
                if span.is_none() && (t == lift || t == place || t == land) {
                    span = Some(e.span);
                }
            }
            refs.sort_by_key(|r| r.0);
            phases.push(WrittenPhase {
                span: lifting.or(span).unwrap_or(self.duty_span),
                legs: Written::Legs(refs),
            });
            durations.push((next - t).to_f64() * self.transition);
        }
        Ok((phases, durations))
    }

    /// Every event time and the cycle's ends, sorted, each once.
    fn times(&self) -> Vec<Ratio> {
        let mut times = vec![Ratio::ZERO, self.cycle()];
        for e in self.entries {
            times.extend(self.events(e).map(|(_, t)| self.within(t)));
        }
        times.sort();
        times.dedup();
        times
    }

    /// An error at each offset with an event while another leg is being put
    /// down: that would split the put-down over two phases, which no written
    /// gait can (`1n` puts a leg down in one phase). Each clash is reported
    /// once, at the leg that lifts or starts down inside the other's
    /// put-down: if a leg lands inside another's, that one starts down
    /// inside its put-down, so landings are not looked at. The cycle
    /// repeats: a put-down past its end is early in the next.
    fn split_placings(&self) -> Vec<Diagnostic> {
        let mut out = Vec::new();
        let down = Ratio::int(SWING - TO_PLACE);
        for e in self.entries {
            let conflict = self.events(e)[..2].iter().find_map(|&(ev, t)| {
                self.entries
                    .iter()
                    .filter(|o| !std::ptr::eq(*o, e))
                    .find(|o| self.inside(t, self.events(o)[1].1, down))
                    .map(|o| (ev, self.within(t), o))
            });
            let Some((ev, t, other)) = conflict else {
                continue;
            };
            let [_, (_, place), (_, land)] = self.events(other).map(|(v, t)| (v, self.within(t)));
            out.push(
                Diagnostic::error(
                    e.at_span,
                    format!(
                        "{} {} at {}, while {} {} coming down ({} to {})",
                        legs_named(e),
                        ev.verb(e),
                        self.seconds(t),
                        legs_named(other),
                        if other.legs.len() == 1 { "is" } else { "are" },
                        self.seconds(place),
                        self.seconds(land),
                    ),
                )
                .also(
                    other.span,
                    if other.legs.len() == 1 {
                        "the leg coming down"
                    } else {
                        "the legs coming down"
                    },
                )
                .note(format!(
                    "a leg is put down in one phase, from {TO_PLACE} to {SWING} transitions after it lifts: nothing else may start or end in it"
                ))
                .help("move this offset so that its legs lift, start down and land outside that time"),
            );
        }
        out
    }

    /// An error at each offset whose lift leaves fewer than three feet down.
    fn too_few_feet(&self) -> Vec<Diagnostic> {
        let mut out = Vec::new();
        let mut blamed = Vec::new();
        let times = self.times();
        for w in times.windows(2) {
            let t = w[0];
            // In the air at t: lifted at t, or less than a swing before
            // (in this cycle or the one before).
            let up: Vec<usize> = (0..self.entries.len())
                .filter(|&k| {
                    let lift = self.lift(&self.entries[k]);
                    lift == t || self.inside(t, lift, Ratio::int(SWING))
                })
                .collect();
            let mut air: Vec<usize> = up
                .iter()
                .flat_map(|&k| self.entries[k].legs.iter().map(|l| l.0 + 1))
                .collect();
            if LEGS - air.len() >= 3 {
                continue;
            }
            air.sort_unstable();
            // The last to lift (the last written of those lifting together),
            // the least time before t.
            let since = |k: usize| self.within(t + self.cycle() - self.lift(&self.entries[k]));
            let Some(&k) = up.iter().max_by_key(|&&k| std::cmp::Reverse(since(k))) else {
                continue;
            };
            if blamed.contains(&k) {
                continue;
            }
            blamed.push(k);
            let e = &self.entries[k];
            let down = LEGS - air.len();
            out.push(
                Diagnostic::error(
                    e.span,
                    format!(
                        "only {down} {} on the ground from {} to {}: legs {} are in the air",
                        if down == 1 { "foot" } else { "feet" },
                        self.seconds(t),
                        self.seconds(w[1]),
                        join(&air),
                    ),
                )
                .label(format!(
                    "{} {} here, at {}",
                    legs_named(e),
                    Event::Lift.verb(e),
                    self.seconds(self.lift(e))
                ))
                .note("a statically stable stance needs at least three feet down")
                .help("move this offset so that fewer legs are in the air at once"),
            );
        }
        out
    }
}

fn join(legs: &[usize]) -> String {
    legs.iter()
        .map(|l| l.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// `leg 2`, `legs 1, 5, 3`: an entry's legs, as written.
fn legs_named(e: &Entry) -> String {
    let numbers: Vec<usize> = e.legs.iter().map(|l| l.0 + 1).collect();
    format!(
        "leg{} {}",
        if numbers.len() == 1 { "" } else { "s" },
        join(&numbers)
    )
}
