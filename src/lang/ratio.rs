//! Exact fractions for the duty-factor form (`duty 5/6`, `offsets 2:1/6`):
//! read from their text as ratios of whole numbers, so `1/6` of an 18
//! transition cycle is exactly 3 transitions and phases meet where they
//! should, with no rounding.

use std::cmp::Ordering;
use std::fmt;

use super::ast::Fraction;
use super::diagnostic::Diagnostic;

/// The largest denominator a fraction may have once reduced. With it every
/// product and comparison of the expansion stays far inside `i128`.
pub const MAX_DENOMINATOR: i128 = 1_000_000;

/// A reduced fraction `num / den`, `den > 0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Ratio {
    num: i128,
    den: i128,
}

fn gcd(a: i128, b: i128) -> i128 {
    let (mut a, mut b) = (a.abs(), b.abs());
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

impl Ratio {
    pub const ZERO: Ratio = Ratio { num: 0, den: 1 };
    pub const ONE: Ratio = Ratio { num: 1, den: 1 };

    /// `num / den`, reduced; `den` must not be zero.
    pub fn new(num: i128, den: i128) -> Ratio {
        debug_assert!(den != 0);
        let g = gcd(num, den).max(1);
        let s = if den < 0 { -1 } else { 1 };
        Ratio {
            num: s * num / g,
            den: s * den / g,
        }
    }

    pub fn int(n: i128) -> Ratio {
        Ratio { num: n, den: 1 }
    }

    pub fn denominator(self) -> i128 {
        self.den
    }

    pub fn to_f64(self) -> f64 {
        self.num as f64 / self.den as f64
    }
}

impl std::ops::Div for Ratio {
    type Output = Ratio;
    /// `self / o`; `o` must not be zero.
    fn div(self, o: Ratio) -> Ratio {
        Ratio::new(self.num * o.den, self.den * o.num)
    }
}

impl std::ops::Add for Ratio {
    type Output = Ratio;
    fn add(self, o: Ratio) -> Ratio {
        Ratio::new(self.num * o.den + o.num * self.den, self.den * o.den)
    }
}

impl std::ops::Sub for Ratio {
    type Output = Ratio;
    fn sub(self, o: Ratio) -> Ratio {
        Ratio::new(self.num * o.den - o.num * self.den, self.den * o.den)
    }
}

impl std::ops::Mul for Ratio {
    type Output = Ratio;
    fn mul(self, o: Ratio) -> Ratio {
        Ratio::new(self.num * o.num, self.den * o.den)
    }
}

impl Ord for Ratio {
    fn cmp(&self, o: &Ratio) -> Ordering {
        (self.num * o.den).cmp(&(o.num * self.den))
    }
}

impl PartialOrd for Ratio {
    fn partial_cmp(&self, o: &Ratio) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

impl fmt::Display for Ratio {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.den == 1 {
            write!(f, "{}", self.num)
        } else {
            write!(f, "{}/{}", self.num, self.den)
        }
    }
}

/// Reads a fraction as written (`1/6`, `0.25`, `-1`, `.5`) exactly. The
/// grammar admits only an optional sign, digits with an optional point,
/// and an optional `/` and digits.
pub fn parse(f: &Fraction) -> Result<Ratio, Diagnostic> {
    let text = f.node.as_str();
    let too_fine = || {
        Diagnostic::error(
            f.span,
            format!("`{text}` has too many digits to be read exactly"),
        )
        .help(format!(
            "write at most 6 digits after the point, or a fraction like `5/6` whose denominator is at most {MAX_DENOMINATOR}"
        ))
    };
    let (negative, unsigned) = match text.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, text.strip_prefix('+').unwrap_or(text)),
    };
    let (decimal, over) = match unsigned.split_once('/') {
        Some((d, o)) => (d, Some(o)),
        None => (unsigned, None),
    };
    let (whole, point) = decimal.split_once('.').unwrap_or((decimal, ""));
    if whole.len() > 12 || point.len() > 6 || over.is_some_and(|o| o.len() > 12) {
        return Err(too_fine());
    }
    let digits = |s: &str| -> i128 { s.parse().unwrap_or(0) };
    let scale = 10i128.pow(point.len() as u32);
    let num = digits(whole) * scale + digits(point);
    let den = over.map_or(1, digits);
    if den == 0 {
        return Err(
            Diagnostic::error(f.span, format!("`{text}` divides by zero"))
                .label("the denominator is 0"),
        );
    }
    let r = Ratio::new(if negative { -num } else { num }, den * scale);
    if r.den > MAX_DENOMINATOR {
        return Err(too_fine());
    }
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lang::span::{FileId, Span, Spanned};

    fn read(s: &str) -> Result<Ratio, String> {
        parse(&Spanned::new(
            s.to_string(),
            Span::new(FileId(0), 0, s.len()),
        ))
        .map_err(|d| d.message)
    }

    #[test]
    fn fractions_and_decimals_read_exactly() {
        assert_eq!(read("1/6"), Ok(Ratio::new(1, 6)));
        assert_eq!(read("2/6"), Ok(Ratio::new(1, 3)));
        assert_eq!(read("0.25"), Ok(Ratio::new(1, 4)));
        assert_eq!(read(".5"), Ok(Ratio::new(1, 2)));
        assert_eq!(read("-1"), Ok(Ratio::int(-1)));
        assert_eq!(read("+0.5/3"), Ok(Ratio::new(1, 6)));
        assert_eq!(read("0"), Ok(Ratio::ZERO));
        assert_eq!(read("1/0"), Err("`1/0` divides by zero".to_string()));
        assert!(read("0.1234567").is_err());
        assert!(read("1/1000001").is_err());
        assert_eq!(read("2/2000000"), Ok(Ratio::new(1, 1_000_000)));
    }

    #[test]
    fn arithmetic_is_exact() {
        let sixth = Ratio::new(1, 6);
        assert_eq!(sixth + sixth + sixth, Ratio::new(1, 2));
        assert_eq!(Ratio::ONE - sixth, Ratio::new(5, 6));
        assert_eq!(
            Ratio::int(3) / (Ratio::ONE - Ratio::new(5, 6)),
            Ratio::int(18)
        );
        assert_eq!(sixth * Ratio::int(18), Ratio::int(3));
        assert!(Ratio::new(1, 3) < Ratio::new(1, 2));
        assert_eq!(Ratio::new(4, -6).to_string(), "-2/3");
        assert_eq!(Ratio::int(2).to_f64(), 2.0);
    }
}
