//! Leg sequencing within one gait cycle: the lift / carry / place state
//! machine. A leg listed in a phase lifts (`1`) or comes down (`1n`); in
//! between it is carried; `recovery` needs every foot down; every phase
//! keeps three feet on the ground; every leg lifted is put down again.
//!
//! The cycle repeats, so a leg may be lifted late in it and put down early
//! in the next: a leg whose last reference in the cycle lifts it (`1` after
//! its `1n`) is in the air at the cycle's end, and so at its start: it is
//! carried from the first phase until its `1n`.

use super::checked::LEGS;
use super::program::{LegState, PhaseKind};
use super::span::Span;

/// One phase as written, its leg references resolved to leg indices.
#[derive(Debug, Clone, PartialEq)]
pub enum Written {
    Recovery,
    /// (leg index, put down, the reference's span), in the order written.
    Legs(Vec<(usize, bool, Span)>),
}

#[derive(Debug, Clone, PartialEq)]
pub struct WrittenPhase {
    pub span: Span,
    pub legs: Written,
}

/// What is wrong with a gait's sequence. Legs are numbers from 1.
#[derive(Debug, Clone, PartialEq)]
pub enum Fault {
    /// At the reference: the leg is listed twice in one phase.
    TwiceInPhase { leg: usize },
    /// At the reference: lifted while in the air (lifted at `lifted`).
    LiftedAgain { leg: usize, lifted: Span },
    /// At the reference: put down but never lifted.
    PlacedUnlifted { leg: usize },
    /// At the `recovery`: these legs are in the air.
    RecoveryInAir { legs: Vec<usize> },
    /// At the phase: fewer than three feet on the ground (these are).
    TooFewFeet { down: Vec<usize> },
    /// At the phase that lifted them: never put down, in this cycle or
    /// early in the next.
    NeverPlaced { legs: Vec<usize> },
}

/// Each phase's kind and what every leg does in it.
pub type States = Vec<(PhaseKind, [LegState; LEGS])>;

/// For each leg in the air at the cycle's end, and so carried into the
/// next cycle: the span of the phase that lifts it last. Those are the legs
/// whose last reference lifts them and that are put down somewhere in the
/// cycle (one never put down is a fault, not a swing across the end).
pub fn carried(phases: &[WrittenPhase]) -> [Option<Span>; LEGS] {
    let mut last: [Option<(bool, Span)>; LEGS] = [None; LEGS];
    let mut placed = [false; LEGS];
    for p in phases {
        if let Written::Legs(refs) = &p.legs {
            for &(i, place, _) in refs {
                last[i] = Some((place, p.span));
                placed[i] |= place;
            }
        }
    }
    std::array::from_fn(|i| match last[i] {
        Some((false, span)) if placed[i] => Some(span),
        _ => None,
    })
}

/// Runs the state machine over one cycle, each leg starting as the cycle
/// ends ([`carried`]): each phase's kind and legs, and every fault with its
/// span, in the order found.
pub fn sequence(phases: &[WrittenPhase]) -> (States, Vec<(Fault, Span)>) {
    let mut out = Vec::with_capacity(phases.len());
    let mut faults = Vec::new();
    // For each leg: the span of the phase that lifted it, while in the air.
    let carried = carried(phases);
    let mut up: [Option<Span>; LEGS] = carried;
    for p in phases {
        let mut legs = up.map(|u| {
            if u.is_some() {
                LegState::Carry
            } else {
                LegState::Stance
            }
        });
        let kind = match &p.legs {
            Written::Recovery => {
                let airborne = numbers(|i| up[i].is_some());
                if !airborne.is_empty() {
                    faults.push((Fault::RecoveryInAir { legs: airborne }, p.span));
                }
                PhaseKind::Recovery
            }
            Written::Legs(refs) => {
                let mut listed = [false; LEGS];
                for &(i, place, span) in refs {
                    if listed[i] {
                        faults.push((Fault::TwiceInPhase { leg: i + 1 }, span));
                        continue;
                    }
                    listed[i] = true;
                    match (place, up[i]) {
                        (false, None) => {
                            legs[i] = LegState::Lift;
                            up[i] = Some(p.span);
                        }
                        (false, Some(lifted)) => {
                            faults.push((Fault::LiftedAgain { leg: i + 1, lifted }, span))
                        }
                        (true, Some(_)) => {
                            legs[i] = LegState::Place;
                            up[i] = None;
                        }
                        (true, None) => faults.push((Fault::PlacedUnlifted { leg: i + 1 }, span)),
                    }
                }
                PhaseKind::Legs
            }
        };
        let down = numbers(|i| legs[i].on_ground());
        if down.len() < 3 {
            faults.push((Fault::TooFewFeet { down }, p.span));
        }
        out.push((kind, legs));
    }
    // Legs still in the air at the end and not carried into the next
    // cycle: one fault per lifting phase.
    for (u, c) in up.iter_mut().zip(carried) {
        if c.is_some() {
            *u = None;
        }
    }
    let mut spans: Vec<Span> = up.iter().flatten().copied().collect();
    spans.sort_by_key(|s| s.start);
    spans.dedup();
    for span in spans {
        let legs = numbers(|i| up[i] == Some(span));
        faults.push((Fault::NeverPlaced { legs }, span));
    }
    (out, faults)
}

/// The numbers (from 1) of the legs for which `f(index)` holds.
fn numbers(f: impl Fn(usize) -> bool) -> Vec<usize> {
    (0..LEGS).filter(|&i| f(i)).map(|i| i + 1).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lang::ast::{GaitItem, Item, LegTarget, PhaseKind as AstKind};
    use crate::lang::parse::parse;
    use crate::lang::span::FileId;

    /// The faults of the first gait in `src` (legs by number only).
    fn faults(src: &str) -> Vec<(Fault, Span)> {
        sequence(&written(src)).1
    }

    /// The phases of the first gait in `src` (legs by number only).
    fn written(src: &str) -> Vec<WrittenPhase> {
        let file = parse(FileId(0), src).expect("the snippet parses");
        let Some(Item::Gait(g)) = file.items.first() else {
            panic!("the snippet starts with a gait")
        };
        let phases: Vec<WrittenPhase> = g
            .items
            .iter()
            .filter_map(|i| match i {
                GaitItem::Phase(p) => Some(p),
                _ => None,
            })
            .map(|p| WrittenPhase {
                span: p.span,
                legs: match &p.kind {
                    AstKind::Recovery => Written::Recovery,
                    AstKind::Legs(refs) => Written::Legs(
                        refs.iter()
                            .map(|r| match r.target {
                                LegTarget::Number(n) => (n as usize - 1, r.place, r.span),
                                LegTarget::Group(_) => panic!("numbers only here"),
                            })
                            .collect(),
                    ),
                },
            })
            .collect();
        phases
    }

    /// The span of the `nth` (from 0) occurrence of `what` in `src`.
    fn span_of(src: &str, what: &str, nth: usize) -> Span {
        let start = src
            .match_indices(what)
            .nth(nth)
            .unwrap_or_else(|| panic!("`{what}` occurs {} times", nth + 1))
            .0;
        Span::new(FileId(0), start, start + what.len())
    }

    /// just's `analysis_error!`: the snippet has exactly one fault, of the
    /// given kind, at the span of the `nth` occurrence of `offending`.
    macro_rules! sequence_fault {
        (name: $name:ident, input: $input:expr, offending: $what:expr, $(nth: $nth:expr,)? kind: $kind:pat $(,)?) => {
            #[test]
            fn $name() {
                let src = $input;
                let found = faults(src);
                #[allow(unused_mut, unused_assignments)]
                let mut nth = 0;
                $(nth = $nth;)?
                let at = span_of(src, $what, nth);
                assert_eq!(found.len(), 1, "{found:?}");
                assert!(matches!(found[0].0, $kind), "{:?}", found[0].0);
                assert_eq!(found[0].1, at, "span of {:?}", found[0].0);
            }
        };
    }

    sequence_fault! {
        name: a_leg_listed_twice_is_reported_at_its_second_reference,
        input: "gait g { phase 1-5-1; phase 1n-5n }",
        offending: "1",
        nth: 1,
        kind: Fault::TwiceInPhase { leg: 1 },
    }

    sequence_fault! {
        name: a_leg_lifted_in_the_air_is_reported_where_it_is_lifted_again,
        input: "gait g { phase 1-5; phase 1; phase 1n-5n }",
        offending: "1",
        nth: 1,
        kind: Fault::LiftedAgain { leg: 1, .. },
    }

    sequence_fault! {
        name: a_leg_put_down_unlifted_is_reported_at_its_reference,
        input: "gait g { phase 1; phase 1n-2n }",
        offending: "2n",
        kind: Fault::PlacedUnlifted { leg: 2 },
    }

    sequence_fault! {
        name: a_recovery_with_a_leg_up_is_reported_at_the_recovery,
        input: "gait g { phase 4; recovery; phase 4n }",
        offending: "recovery",
        kind: Fault::RecoveryInAir { .. },
    }

    #[test]
    fn four_legs_up_leaves_two_feet_down_in_the_lift_and_the_place_phase() {
        // A leg coming down is not yet on the ground, so both phases fault.
        let src = "gait g { phase 1-2-3-4; phase 1n-2n-3n-4n}";
        assert_eq!(
            faults(src),
            vec![
                (
                    Fault::TooFewFeet { down: vec![5, 6] },
                    span_of(src, "phase 1-2-3-4", 0)
                ),
                (
                    Fault::TooFewFeet { down: vec![5, 6] },
                    span_of(src, "phase 1n-2n-3n-4n", 0)
                ),
            ]
        );
    }

    sequence_fault! {
        name: a_leg_never_put_down_is_reported_at_the_phase_that_lifted_it,
        input: "gait g { phase 1-5-3; phase 1n-5n; phase 6 ; phase 6n }",
        offending: "phase 1-5-3",
        kind: Fault::NeverPlaced { .. },
    }

    #[test]
    fn a_lifted_leg_is_carried_until_it_is_placed() {
        let (states, f) = sequence(&[
            WrittenPhase {
                span: Span::default(),
                legs: Written::Legs(vec![(0, false, Span::default())]),
            },
            WrittenPhase {
                span: Span::default(),
                legs: Written::Legs(vec![]),
            },
            WrittenPhase {
                span: Span::default(),
                legs: Written::Legs(vec![(0, true, Span::default())]),
            },
        ]);
        assert!(f.is_empty(), "{f:?}");
        let leg1: Vec<LegState> = states.iter().map(|(_, l)| l[0]).collect();
        assert_eq!(leg1, [LegState::Lift, LegState::Carry, LegState::Place]);
        assert!(states.iter().all(|(k, _)| *k == PhaseKind::Legs));
    }

    #[test]
    fn legs_lifted_in_one_phase_and_never_put_down_are_one_fault() {
        let src = "gait g { phase 1-5; phase 2 ; phase 2n }";
        let f = faults(src);
        assert_eq!(
            f,
            vec![(
                Fault::NeverPlaced { legs: vec![1, 5] },
                span_of(src, "phase 1-5", 0)
            )]
        );
    }

    #[test]
    fn a_leg_lifted_last_and_put_down_first_is_carried_across_the_cycles_end() {
        let src = "gait g { phase 1; phase 5n; phase 1n; phase 5 }";
        let (states, f) = sequence(&written(src));
        assert!(f.is_empty(), "{f:?}");
        let leg5: Vec<LegState> = states.iter().map(|(_, l)| l[4]).collect();
        assert_eq!(
            leg5,
            [
                LegState::Carry,
                LegState::Place,
                LegState::Stance,
                LegState::Lift
            ]
        );
        // Leg 1 swings within the cycle, as before.
        let leg1: Vec<LegState> = states.iter().map(|(_, l)| l[0]).collect();
        assert_eq!(
            leg1,
            [
                LegState::Lift,
                LegState::Carry,
                LegState::Place,
                LegState::Stance
            ]
        );
    }

    #[test]
    fn a_carried_leg_counts_as_in_the_air_at_the_cycles_start() {
        // Legs 1, 2, 3 swing across the end: with legs 4 and 5 lifted in the
        // first phase, one foot is down in it and in the next, where all
        // five come down; the last phase has three.
        let src = "gait g { phase 4-5; phase 4n-5n-1n-2n-3n; phase 1-2-3 }";
        let down = |what| (Fault::TooFewFeet { down: vec![6] }, span_of(src, what, 0));
        assert_eq!(
            faults(src),
            vec![down("phase 4-5"), down("phase 4n-5n-1n-2n-3n")]
        );
    }

    sequence_fault! {
        name: a_leg_carried_in_and_lifted_before_it_is_put_down_is_lifted_again,
        input: "gait g { phase 1; phase 1n; phase 1 }",
        offending: "1",
        kind: Fault::LiftedAgain { leg: 1, .. },
    }

    sequence_fault! {
        name: a_recovery_before_a_carried_leg_is_put_down_has_it_in_the_air,
        input: "gait g { recovery; phase 2n; phase 2 }",
        offending: "recovery",
        kind: Fault::RecoveryInAir { .. },
    }
}
