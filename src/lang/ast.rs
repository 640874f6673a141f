//! The syntax tree of one gait file, as written: nothing resolved, every
//! node with its span.

use super::span::{Span, Spanned};

pub type Ident = Spanned<String>;

#[derive(Debug, Clone, PartialEq)]
pub struct File {
    pub items: Vec<Item>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    Use(Spanned<String>),
    Gait(GaitDef),
    Group(GroupDef),
    Setting(Setting),
    Walk(Walk),
    Stand(Stand),
    Pose(Pose),
    Repeat(Repeat),
    /// A phase or recovery outside any gait block (an error for the checker).
    StrayPhase(Phase),
    /// A `duty` or `offsets` outside any gait block (an error too): its span.
    StrayDuty(Span),
}

#[derive(Debug, Clone, PartialEq)]
pub struct GaitDef {
    pub name: Ident,
    pub items: Vec<GaitItem>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum GaitItem {
    Phase(Phase),
    Group(GroupDef),
    Setting(Setting),
    /// `duty 1/2`: the fraction of the cycle each foot is down.
    Duty(Duty),
    /// `offsets 1-5-3:0 6-2-4:1/2`: when in the cycle each leg lifts.
    Offsets(Offsets),
}

/// A fraction as written (`1/6`, `0.25`): the checker reads it exactly.
pub type Fraction = Spanned<String>;

#[derive(Debug, Clone, PartialEq)]
pub struct Duty {
    pub value: Fraction,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Offsets {
    /// The `offsets` keyword.
    pub keyword: Span,
    pub entries: Vec<Offset>,
    pub span: Span,
}

/// One entry of `offsets`: `2:1/6`, `1-5-3:0` or `front:1/2`.
#[derive(Debug, Clone, PartialEq)]
pub struct Offset {
    pub legs: Vec<LegRef>,
    /// The fraction of the cycle at which these legs lift.
    pub at: Fraction,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct GroupDef {
    pub name: Ident,
    pub legs: Vec<LegRef>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum PhaseKind {
    /// `phase 1-5-3`, `phase 1n-5n-3n`, `phase front.n-2`.
    Legs(Vec<LegRef>),
    /// `recovery`: all feet down, the trunk pulled forward by the stride.
    Recovery,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Phase {
    pub kind: PhaseKind,
    pub duration: Option<Quantity>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum LegTarget {
    /// A leg number as written (checked against the robot later).
    Number(u64),
    Group(String),
}

/// One entry of a leg list: `5`, `5n`, `front` or `front.n`.
#[derive(Debug, Clone, PartialEq)]
pub struct LegRef {
    pub target: LegTarget,
    /// The `n` (new foothold): put the leg down.
    pub place: bool,
    pub span: Span,
}

/// A number and its unit word, if any, as written.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    pub value: f64,
    pub unit: Option<Spanned<String>>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Quantity(Quantity),
    Switch(bool),
    Text(String),
    /// A bare word: one of a setting's choices (`solver exact`).
    Word(String),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    pub name: Ident,
    pub value: Spanned<Value>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Amount {
    Cycles(u64),
    /// A distance (with a length unit) or a turn (with an angle unit).
    Quantity(Quantity),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Walk {
    pub gait: Ident,
    pub amount: Spanned<Amount>,
    /// Settings for this walk alone (`walk tripod 5 cycles heading 45 deg`).
    pub settings: Vec<Setting>,
    /// Names after the amount with no value (an error for the checker).
    pub bare: Vec<Ident>,
    pub span: Span,
}

/// `pose height 110 mm, roll 5 deg for 1 s`: the body's new pose (each
/// item a name and its value, as written) and the time to move there.
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    pub items: Vec<Setting>,
    pub duration: Option<Quantity>,
    pub span: Span,
}

/// `repeat N { ... }`: walks, stands and repeats, N times.
#[derive(Debug, Clone, PartialEq)]
pub struct Repeat {
    /// As written; `None` when it does not fit a u64.
    pub count: Spanned<Option<u64>>,
    pub items: Vec<Item>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Stand {
    pub duration: Quantity,
    pub span: Span,
}
