//! Numbers in messages, readable at any magnitude: `{}` writes 1e300 as
//! 301 digits, and `{:.1}` as 303.

use std::fmt;

/// A number for a message: as `{}` writes it from 1e-4 to 1e6 (and 0, NaN,
/// the infinities), in exponent form beyond (`1e300`, `2.5e-7`), the
/// shortest that reads back as the number. With a precision, `{:.1}`, as
/// `{:.1}` writes it below 1e6 (a tiny number is then 0.0, as intended by
/// the precision), and from 1e6 in exponent form to 4 significant digits,
/// trailing zeros dropped (`3.333e299`, `1e300`). Width and alignment are
/// not supported.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Readable(pub f64);

/// `v` as a [`Readable`], to format into a message.
pub fn readable(v: f64) -> Readable {
    Readable(v)
}

impl fmt::Display for Readable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = v.abs();
        if !v.is_finite() {
            return write!(f, "{v}");
        }
        match f.precision() {
            Some(p) if a < 1e6 => write!(f, "{v:.p$}"),
            Some(_) => {
                // Rounded to 4 significant digits; `{:e}` drops the zeros.
                let rounded: f64 = format!("{v:.3e}").parse().unwrap_or(v);
                write!(f, "{rounded:e}")
            }
            None if v == 0.0 || (1e-4..1e6).contains(&a) => write!(f, "{v}"),
            None => write!(f, "{v:e}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_in_the_middle_exponent_beyond() {
        let r = |v: f64| readable(v).to_string();
        assert_eq!(r(1e300), "1e300");
        assert_eq!(r(-1e300), "-1e300");
        assert_eq!(r(1.5e-300), "1.5e-300");
        assert_eq!(r(123456.5), "123456.5");
        assert_eq!(r(1e6), "1e6");
        assert_eq!(r(0.0001), "0.0001");
        assert_eq!(r(0.00009), "9e-5");
        assert_eq!(r(0.0), "0");
        assert_eq!(r(30.0), "30");
        assert_eq!(r(f64::INFINITY), "inf");
        assert_eq!(r(f64::NAN), "NaN");
        let p = |v: f64| format!("{:.1}", readable(v));
        assert_eq!(p(333.33), "333.3");
        assert_eq!(p(1e-9), "0.0");
        assert_eq!(p(999_999.94), "999999.9");
        assert_eq!(p(1e300), "1e300");
        assert_eq!(p(1e300 / 3.0), "3.333e299");
        assert_eq!(p(-1_234_567.0), "-1.235e6");
        assert_eq!(p(f64::NEG_INFINITY), "-inf");
    }
}
