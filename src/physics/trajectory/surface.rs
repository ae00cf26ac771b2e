//! The road: a plane with a friction coefficient, an optional constant grade,
//! and friction zones (polygons with their own μ) whose edges are blended
//! over a band so that μ is continuous along a path (`docs/trajectory.md`,
//! "Road", (T15)).

use super::{Scalar, TrajectoryError, finite, in_range};

/// A polygon of the road plane (ground frame `X`, `Y`, m) with its own
/// friction coefficient.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionZone<D = f64> {
    polygon: Vec<[f64; 2]>,
    /// Whether the vertices run counter-clockwise (the interior on the left).
    ccw: bool,
    mu: D,
}

/// The road the vehicle moves on after the impact. `D` is the scalar of the
/// friction coefficients, so a fit can take derivatives with respect to them.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface<D = f64> {
    mu: D,
    grade: [f64; 2],
    zones: Vec<FrictionZone<D>>,
    blend: f64,
}

/// Default width (m) of the band over which a zone's edge is blended (T15).
pub const DEFAULT_ZONE_BLEND: f64 = 1.0;

impl<D: Scalar> Surface<D> {
    /// A level road of friction coefficient `mu` (≥ 0) everywhere.
    pub fn new(mu: D) -> Result<Self, TrajectoryError> {
        in_range("friction coefficient", mu.re(), 0.0, f64::MAX)?;
        Ok(Self {
            mu,
            grade: [0.0, 0.0],
            zones: Vec::new(),
            blend: DEFAULT_ZONE_BLEND,
        })
    }

    /// The same road on a constant grade: `grade = [∂z/∂X, ∂z/∂Y]`, the rise
    /// over run along the ground axes (0.05 = 5 % uphill towards `+X`);
    /// `docs/trajectory.md`, (T6).
    pub fn with_grade(mut self, grade: [f64; 2]) -> Result<Self, TrajectoryError> {
        finite("grade", grade[0])?;
        finite("grade", grade[1])?;
        self.grade = grade;
        Ok(self)
    }

    /// The same road with one more friction zone: a simple polygon (vertices
    /// in order, ground frame, m) of friction coefficient `mu`. Where zones
    /// overlap, the one added last holds.
    pub fn with_zone(mut self, polygon: Vec<[f64; 2]>, mu: D) -> Result<Self, TrajectoryError> {
        if polygon.len() < 3 {
            return Err(TrajectoryError::Polygon(self.zones.len()));
        }
        for p in &polygon {
            finite("zone vertex", p[0])?;
            finite("zone vertex", p[1])?;
        }
        in_range("zone friction coefficient", mu.re(), 0.0, f64::MAX)?;
        // Shoelace: twice the signed area, positive counter-clockwise.
        let n = polygon.len();
        let area2: f64 = (0..n)
            .map(|i| {
                let (a, b) = (polygon[i], polygon[(i + 1) % n]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum();
        if area2 == 0.0 || !area2.is_finite() {
            return Err(TrajectoryError::Polygon(self.zones.len()));
        }
        self.zones.push(FrictionZone {
            polygon,
            ccw: area2 > 0.0,
            mu,
        });
        Ok(self)
    }

    /// The same road with its zones' edges blended over a band of `width`
    /// (m, ≥ 0; default [`DEFAULT_ZONE_BLEND`]) centred on each edge (T15);
    /// 0 gives a sharp step, which the fixed-step integrator meets with a
    /// first-order error (`docs/trajectory.md`, "Road").
    pub fn with_zone_blend(mut self, width: f64) -> Result<Self, TrajectoryError> {
        self.blend = in_range("zone blend width", width, 0.0, f64::MAX)?;
        Ok(self)
    }

    /// The grade vector `[∂z/∂X, ∂z/∂Y]`.
    pub fn grade(&self) -> [f64; 2] {
        self.grade
    }

    /// The friction coefficient at a point of the road (ground frame) (T15):
    /// the road's own, overlaid by each zone in turn with its weight
    /// `S(d/w + ½)`, `d` the signed distance to the zone's edge (positive
    /// inside), `w` the blend width, `S(u) = 3u² − 2u³` on [0, 1]. Deep
    /// inside overlapping zones the one added last holds.
    pub(crate) fn mu_at(&self, p: [D; 2]) -> D {
        let mut mu = self.mu;
        for z in &self.zones {
            let s = self.weight(z, p);
            if s.re() >= 1.0 {
                mu = z.mu;
            } else if s.re() > 0.0 {
                mu += (z.mu - mu) * s;
            }
        }
        mu
    }

    fn weight(&self, z: &FrictionZone<D>, p: [D; 2]) -> D {
        let pr = [p[0].re(), p[1].re()];
        if self.blend == 0.0 {
            return D::from(if contains(&z.polygon, pr) { 1.0 } else { 0.0 });
        }
        let u = signed_distance(&z.polygon, z.ccw, p) / self.blend + 0.5;
        if u.re() <= 0.0 {
            D::from(0.0)
        } else if u.re() >= 1.0 {
            D::from(1.0)
        } else {
            u * u * (u * (-2.0) + 3.0)
        }
    }

    /// The same road with the real parts of its friction coefficients.
    pub(crate) fn real(&self) -> Surface<f64> {
        Surface {
            mu: self.mu.re(),
            grade: self.grade,
            zones: self
                .zones
                .iter()
                .map(|z| FrictionZone {
                    polygon: z.polygon.clone(),
                    ccw: z.ccw,
                    mu: z.mu.re(),
                })
                .collect(),
            blend: self.blend,
        }
    }
}

impl Surface<f64> {
    /// The same road in another scalar (friction coefficients with zero
    /// derivative parts).
    pub(crate) fn lift<E: Scalar>(&self) -> Surface<E> {
        Surface {
            mu: E::from(self.mu),
            grade: self.grade,
            zones: self
                .zones
                .iter()
                .map(|z| FrictionZone {
                    polygon: z.polygon.clone(),
                    ccw: z.ccw,
                    mu: E::from(z.mu),
                })
                .collect(),
            blend: self.blend,
        }
    }
}

/// The signed distance (m) from `p` to the polygon's boundary, positive
/// inside: to the nearest edge's line where the foot of the perpendicular lies
/// on the edge (smooth across the edge), else to the nearest vertex.
fn signed_distance<E: Scalar>(polygon: &[[f64; 2]], ccw: bool, p: [E; 2]) -> E {
    let pr = [p[0].re(), p[1].re()];
    let n = polygon.len();
    let mut best = (f64::INFINITY, 0, 0.0);
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[(i + 1) % n]);
        let e = [b[0] - a[0], b[1] - a[1]];
        let len2 = e[0] * e[0] + e[1] * e[1];
        if len2 == 0.0 {
            continue;
        }
        let t = (((pr[0] - a[0]) * e[0] + (pr[1] - a[1]) * e[1]) / len2).clamp(0.0, 1.0);
        let d2 = (pr[0] - a[0] - t * e[0]).powi(2) + (pr[1] - a[1] - t * e[1]).powi(2);
        if d2 < best.0 {
            best = (d2, i, t);
        }
    }
    let (d2, i, t) = best;
    let (a, b) = (polygon[i], polygon[(i + 1) % n]);
    if t > 0.0 && t < 1.0 {
        // cross(e, p − a)/|e|: positive on the edge's left, the interior of a
        // counter-clockwise polygon.
        let e = [b[0] - a[0], b[1] - a[1]];
        let cross = (p[1] - a[1]) * e[0] - (p[0] - a[0]) * e[1];
        let d = cross / e[0].hypot(e[1]);
        if ccw { d } else { -d }
    } else {
        let v = if t <= 0.0 { a } else { b };
        if d2 == 0.0 {
            return E::from(0.0);
        }
        let d = ((p[0] - v[0]) * (p[0] - v[0]) + (p[1] - v[1]) * (p[1] - v[1])).sqrt();
        if contains(polygon, pr) { d } else { -d }
    }
}

/// Whether `p` lies inside the polygon: the even–odd crossing test (a ray from
/// `p` towards `+X` crosses the boundary an odd number of times). A point on
/// an edge may fall on either side.
fn contains(polygon: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut inside = false;
    let mut j = polygon.len() - 1;
    for i in 0..polygon.len() {
        let (a, b) = (polygon[i], polygon[j]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if p[0] < x {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zones_by_point_in_polygon() {
        let square = vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        let s = Surface::<f64>::new(0.7)
            .unwrap()
            .with_zone_blend(0.0)
            .unwrap()
            .with_zone(square.clone(), 0.3)
            .unwrap()
            .with_zone(vec![[1.0, 1.0], [3.0, 1.0], [3.0, 3.0]], 0.1)
            .unwrap();
        assert_eq!(s.mu_at([0.5, 0.5]), 0.3);
        assert_eq!(s.mu_at([-0.5, 0.5]), 0.7);
        // In both zones: the later one holds.
        assert_eq!(s.mu_at([1.9, 1.5]), 0.1);
        assert_eq!(s.mu_at([2.5, 1.2]), 0.1);
        assert!(Surface::<f64>::new(-0.1).is_err());
        // Blended over 0.5 m: half way on an edge, whole 0.25 m inside, and
        // the integral of μ along a line across the edge as for the step:
        // ∫ from −1 to 1 of μ dx = 0.7 + 0.3.
        let s = Surface::<f64>::new(0.7)
            .unwrap()
            .with_zone_blend(0.5)
            .unwrap()
            .with_zone(square, 0.3)
            .unwrap();
        assert!((s.mu_at([0.0, 1.0]) - 0.5).abs() < 1e-12);
        assert_eq!(s.mu_at([0.25, 1.0]), 0.3);
        assert_eq!(s.mu_at([-0.25, 1.0]), 0.7);
        let n = 20_000;
        let integral: f64 = (0..n)
            .map(|k| s.mu_at([-1.0 + (k as f64 + 0.5) * 2.0 / n as f64, 1.0]) * 2.0 / n as f64)
            .sum();
        assert!((integral - 1.0).abs() < 1e-9, "{integral}");
        // Clockwise polygons too.
        let cw = vec![[0.0, 0.0], [0.0, 2.0], [2.0, 2.0], [2.0, 0.0]];
        let s = Surface::<f64>::new(0.7)
            .unwrap()
            .with_zone_blend(0.5)
            .unwrap()
            .with_zone(cw, 0.3)
            .unwrap();
        assert_eq!(s.mu_at([1.0, 1.0]), 0.3);
        assert!((s.mu_at([2.1, 1.0]) - 0.7 + 0.4 * (0.3f64.powi(2) * (3.0 - 0.6))).abs() < 1e-12);
        assert!(
            Surface::<f64>::new(0.7)
                .unwrap()
                .with_zone(vec![[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]], 0.3)
                .is_err()
        );
        assert!(
            Surface::<f64>::new(0.7)
                .unwrap()
                .with_zone(vec![[0.0, 0.0]], 0.3)
                .is_err()
        );
        assert!(
            Surface::<f64>::new(0.7)
                .unwrap()
                .with_grade([f64::NAN, 0.0])
                .is_err()
        );
    }
}
