//! The support polygon: convex hull of the feet on the ground, its centroid
//! (the paper's eq. 9–11) and the static stability margin. Fixed-size,
//! allocation-free: at most six points.

use nalgebra::Vector2;

/// Up to six points in the ground plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Polygon {
    pts: [Vector2<f64>; 6],
    n: usize,
}

impl Polygon {
    /// The convex hull of `points`, counter-clockwise (Andrew's monotone chain).
    pub fn hull(points: &[Vector2<f64>]) -> Polygon {
        let mut sorted = [Vector2::zeros(); 6];
        let n = points.len().min(6);
        sorted[..n].copy_from_slice(&points[..n]);
        let s = &mut sorted[..n];
        s.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
        if n < 3 {
            let mut pts = [Vector2::zeros(); 6];
            pts[..n].copy_from_slice(s);
            return Polygon { pts, n };
        }
        let cross = |o: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>| {
            (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
        };
        let mut hull = [Vector2::zeros(); 12];
        let mut k = 0;
        for &p in s.iter() {
            while k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0.0 {
                k -= 1;
            }
            hull[k] = p;
            k += 1;
        }
        let lower = k + 1;
        for &p in s.iter().rev().skip(1) {
            while k >= lower && cross(hull[k - 2], hull[k - 1], p) <= 0.0 {
                k -= 1;
            }
            hull[k] = p;
            k += 1;
        }
        let n = (k - 1).min(6);
        let mut pts = [Vector2::zeros(); 6];
        pts[..n].copy_from_slice(&hull[..n]);
        Polygon { pts, n }
    }

    pub fn vertices(&self) -> &[Vector2<f64>] {
        &self.pts[..self.n]
    }

    /// Signed area (eq. 9); positive for counter-clockwise vertices.
    pub fn area(&self) -> f64 {
        let v = self.vertices();
        (0..v.len())
            .map(|i| {
                let (a, b) = (v[i], v[(i + 1) % v.len()]);
                a.x * b.y - b.x * a.y
            })
            .sum::<f64>()
            / 2.0
    }

    /// Centroid of the polygon (eq. 10–11). Two points give their midpoint,
    /// one point itself; a degenerate (zero-area) hull the mean of its points.
    pub fn centroid(&self) -> Option<Vector2<f64>> {
        let v = self.vertices();
        match v.len() {
            0 => None,
            1 => Some(v[0]),
            2 => Some((v[0] + v[1]) / 2.0),
            n => {
                let a = self.area();
                if a.abs() < 1e-12 {
                    return Some(v.iter().sum::<Vector2<f64>>() / n as f64);
                }
                let (mut cx, mut cy) = (0.0, 0.0);
                for i in 0..n {
                    let (p, q) = (v[i], v[(i + 1) % n]);
                    let c = p.x * q.y - q.x * p.y;
                    cx += (p.x + q.x) * c;
                    cy += (p.y + q.y) * c;
                }
                Some(Vector2::new(cx / (6.0 * a), cy / (6.0 * a)))
            }
        }
    }

    /// Static stability margin of `p`: the distance to the nearest edge,
    /// positive inside the polygon, negative outside. Fewer than three
    /// vertices enclose nothing: minus the distance to the points or segment.
    pub fn margin(&self, p: Vector2<f64>) -> f64 {
        let v = self.vertices();
        match v.len() {
            0 => f64::NEG_INFINITY,
            1 => -(p - v[0]).norm(),
            2 => -segment_distance(p, v[0], v[1]),
            n => {
                let mut inside = true;
                let mut nearest = f64::INFINITY;
                for i in 0..n {
                    let (a, b) = (v[i], v[(i + 1) % n]);
                    let e = b - a;
                    if e.x * (p.y - a.y) - e.y * (p.x - a.x) < 0.0 {
                        inside = false;
                    }
                    nearest = nearest.min(segment_distance(p, a, b));
                }
                if inside {
                    nearest
                } else {
                    -nearest
                }
            }
        }
    }
}

fn segment_distance(p: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    let e = b - a;
    let len2 = e.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&e) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + e * t)).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vector2<f64> {
        Vector2::new(x, y)
    }

    #[test]
    fn square_centroid_area_and_margin_by_hand() {
        // Unit square given in a scrambled order with an interior point.
        let p = Polygon::hull(&[
            v(1.0, 1.0),
            v(0.0, 0.0),
            v(0.5, 0.5),
            v(1.0, 0.0),
            v(0.0, 1.0),
        ]);
        assert_eq!(p.vertices().len(), 4);
        assert!(
            (p.area() - 1.0).abs() < 1e-15,
            "counter-clockwise: positive area"
        );
        assert!((p.centroid().unwrap() - v(0.5, 0.5)).norm() < 1e-15);
        assert!((p.margin(v(0.5, 0.5)) - 0.5).abs() < 1e-15);
        assert!((p.margin(v(0.9, 0.5)) - 0.1).abs() < 1e-12);
        assert!((p.margin(v(2.0, 0.5)) + 1.0).abs() < 1e-12);
    }

    #[test]
    fn triangle_centroid_is_the_vertex_mean() {
        // For a triangle, eq. 10–11 give the mean of the vertices: (1, 1).
        let p = Polygon::hull(&[v(0.0, 0.0), v(3.0, 0.0), v(0.0, 3.0)]);
        assert!((p.centroid().unwrap() - v(1.0, 1.0)).norm() < 1e-15);
        // The inscribed distance of (1,1) to the hypotenuse x + y = 3: 1/√2.
        assert!((p.margin(v(1.0, 1.0)) - 1.0 / 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn l_shaped_hexagon_centroid_differs_from_vertex_mean() {
        // A non-convex set: the hull drops the inner corner (1,1); the area
        // centroid of the resulting pentagon is computed by hand:
        // pentagon (0,0) (2,0) (2,1) (1,2) (0,2): area 3.5.
        let p = Polygon::hull(&[
            v(0.0, 0.0),
            v(2.0, 0.0),
            v(2.0, 1.0),
            v(1.0, 1.0),
            v(1.0, 2.0),
            v(0.0, 2.0),
        ]);
        assert_eq!(p.vertices().len(), 5);
        assert!((p.area() - 3.5).abs() < 1e-12);
        // Square 2×2 (centroid (1,1), area 4) minus the corner triangle
        // (2,1)(2,2)(1,2) (centroid (5/3, 5/3), area 0.5).
        let c = (v(1.0, 1.0) * 4.0 - v(5.0 / 3.0, 5.0 / 3.0) * 0.5) / 3.5;
        assert!((p.centroid().unwrap() - c).norm() < 1e-12);
    }

    #[test]
    fn two_feet_give_the_midpoint_and_one_foot_the_point() {
        let p = Polygon::hull(&[v(0.0, 0.0), v(2.0, 2.0)]);
        assert_eq!(p.centroid(), Some(v(1.0, 1.0)));
        assert!(p.margin(v(1.0, 1.0)).abs() < 1e-15);
        let p = Polygon::hull(&[v(3.0, 4.0)]);
        assert_eq!(p.centroid(), Some(v(3.0, 4.0)));
        assert_eq!(p.margin(v(0.0, 0.0)), -5.0);
        assert_eq!(Polygon::hull(&[]).centroid(), None);
    }
}
