//! The balance controller (paper §2.2, steps 3–6): the trunk target moves
//! against the error between the centre of gravity and the centroid of the
//! support polygon, with separate P gains across (x) and along (y).

use nalgebra::Vector2;

use crate::geometry::Polygon;

/// P-type stabilisation: `trunk target -= (kx·dx, ky·dy)` every control
/// period. The gains are fractions of the error per period, so they depend
/// on the control period (see docs/LANGUAGE.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Balance {
    pub kx: f64,
    pub ky: f64,
}

/// The error of one control period (eq. 9–17).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BalanceError {
    /// CoG minus support centroid, world x and y, m (eq. 15–16).
    pub d: Vector2<f64>,
    /// |d|, m (eq. 17).
    pub d_euc: f64,
    pub centroid: Vector2<f64>,
    /// Static stability margin of the CoG, m (negative: outside).
    pub margin: f64,
}

impl Balance {
    /// The error of `cog` against the polygon of `feet` (those in contact).
    /// `None` without any foot on the ground.
    pub fn error(cog: Vector2<f64>, feet: &[Vector2<f64>]) -> Option<BalanceError> {
        let poly = Polygon::hull(feet);
        let centroid = poly.centroid()?;
        let d = cog - centroid;
        Some(BalanceError {
            d,
            d_euc: d.norm(),
            centroid,
            margin: poly.margin(cog),
        })
    }

    /// The correction to add to the trunk target.
    pub fn correction(&self, e: &BalanceError) -> Vector2<f64> {
        -Vector2::new(self.kx * e.d.x, self.ky * e.d.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moves_the_trunk_towards_the_centroid_by_the_gains() {
        let feet = [
            Vector2::new(0.0, 0.0),
            Vector2::new(0.3, 0.0),
            Vector2::new(0.0, 0.3),
        ];
        // Centroid (0.1, 0.1); CoG at (0.2, 0.0): d = (0.1, -0.1).
        let e = Balance::error(Vector2::new(0.2, 0.0), &feet).unwrap();
        assert!((e.d - Vector2::new(0.1, -0.1)).norm() < 1e-12);
        assert!((e.d_euc - 0.1 * 2f64.sqrt()).abs() < 1e-12);
        let c = Balance { kx: 0.5, ky: 0.1 }.correction(&e);
        assert!((c - Vector2::new(-0.05, 0.01)).norm() < 1e-12);
        assert!(Balance::error(Vector2::zeros(), &[]).is_none());
    }
}
