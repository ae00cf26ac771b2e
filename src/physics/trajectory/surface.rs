//! The road: a plane with a friction coefficient, an optional constant grade,
//! and friction zones (polygons with their own μ) (`docs/trajectory.md`,
//! "Road").

use super::{Scalar, TrajectoryError, finite, in_range};

/// A polygon of the road plane (ground frame `X`, `Y`, m) with its own
/// friction coefficient.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionZone<D = f64> {
    polygon: Vec<[f64; 2]>,
    mu: D,
}

/// The road the vehicle moves on after the impact. `D` is the scalar of the
/// friction coefficients, so a fit can take derivatives with respect to them.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface<D = f64> {
    mu: D,
    grade: [f64; 2],
    zones: Vec<FrictionZone<D>>,
}

impl<D: Scalar> Surface<D> {
    /// A level road of friction coefficient `mu` (≥ 0) everywhere.
    pub fn new(mu: D) -> Result<Self, TrajectoryError> {
        in_range("friction coefficient", mu.re(), 0.0, f64::MAX)?;
        Ok(Self {
            mu,
            grade: [0.0, 0.0],
            zones: Vec::new(),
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
        self.zones.push(FrictionZone { polygon, mu });
        Ok(self)
    }

    /// The grade vector `[∂z/∂X, ∂z/∂Y]`.
    pub fn grade(&self) -> [f64; 2] {
        self.grade
    }

    /// The friction coefficient at a point of the road (ground frame): the
    /// last zone that contains it, else the road's own.
    pub(crate) fn mu_at(&self, p: [f64; 2]) -> D {
        self.zones
            .iter()
            .rev()
            .find(|z| contains(&z.polygon, p))
            .map_or(self.mu, |z| z.mu)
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
                    mu: z.mu.re(),
                })
                .collect(),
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
                    mu: E::from(z.mu),
                })
                .collect(),
        }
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
        let s = Surface::new(0.7)
            .unwrap()
            .with_zone(square, 0.3)
            .unwrap()
            .with_zone(vec![[1.0, 1.0], [3.0, 1.0], [3.0, 3.0]], 0.1)
            .unwrap();
        assert_eq!(s.mu_at([0.5, 0.5]), 0.3);
        assert_eq!(s.mu_at([-0.5, 0.5]), 0.7);
        // In both zones: the later one holds.
        assert_eq!(s.mu_at([1.9, 1.5]), 0.1);
        assert_eq!(s.mu_at([2.5, 1.2]), 0.1);
        assert!(Surface::new(-0.1).is_err());
        assert!(
            Surface::new(0.7)
                .unwrap()
                .with_zone(vec![[0.0, 0.0]], 0.3)
                .is_err()
        );
        assert!(
            Surface::new(0.7)
                .unwrap()
                .with_grade([f64::NAN, 0.0])
                .is_err()
        );
    }
}
