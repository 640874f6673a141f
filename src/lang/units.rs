//! Units of the language and the dimension each belongs to.

use std::fmt;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dim {
    Length,
    Angle,
    Time,
    Force,
    /// A plain number (gains, ERP, CFM, counts).
    Number,
}

impl Dim {
    /// The units of this dimension, as a user writes them.
    pub fn units(self) -> &'static str {
        match self {
            Dim::Length => "mm, cm or m",
            Dim::Angle => "deg or rad",
            Dim::Time => "ms or s",
            Dim::Force => "N",
            Dim::Number => "no unit",
        }
    }
}

impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Dim::Length => "a length",
            Dim::Angle => "an angle",
            Dim::Time => "a time",
            Dim::Force => "a force",
            Dim::Number => "a plain number",
        })
    }
}

/// Every unit: its name, dimension and SI factor (m, rad, s).
pub const UNITS: [(&str, Dim, f64); 8] = [
    ("mm", Dim::Length, 1e-3),
    ("cm", Dim::Length, 1e-2),
    ("m", Dim::Length, 1.0),
    ("deg", Dim::Angle, std::f64::consts::PI / 180.0),
    ("rad", Dim::Angle, 1.0),
    ("ms", Dim::Time, 1e-3),
    ("s", Dim::Time, 1.0),
    ("N", Dim::Force, 1.0),
];

/// The dimension and SI factor of a unit word.
pub fn lookup(unit: &str) -> Option<(Dim, f64)> {
    UNITS
        .iter()
        .find(|(n, _, _)| *n == unit)
        .map(|&(_, d, f)| (d, f))
}

/// The word for multiples of the gait's transition time, allowed in durations.
pub fn is_transitions(unit: &str) -> bool {
    unit == "transition" || unit == "transitions"
}
