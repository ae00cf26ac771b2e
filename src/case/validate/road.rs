//! The road keys of `[scene]` (`docs/case-format.md`, "Trajectory to
//! rest"): the grade `{ x, y }` (rise over run along the ground axes), the
//! friction zones `[[scene.zones]]` (a simple polygon with its own, known μ)
//! and the width `zone_blend` over which their edges are blended.

use toml::Value;

use super::{Validator, describe};
use crate::case::raw::RawZone;
use crate::case::{CaseError, Zone, ranges};

const GRADE_FORM: &str = "{ x = G_X, y = G_Y }, the rise over run along the ground axes X and Y (0.05 = 5 % uphill towards +X; docs/case-format.md, \"Trajectory to rest\")";

impl Validator<'_> {
    /// `[scene] grade`: `{ x, y }`, both given, each within the grade's
    /// range, the magnitude `|G|` at most 1 (45°) and usually ≤ 0.3.
    pub(super) fn scene_grade(&self, v: &Value) -> Result<[f64; 2], CaseError> {
        let key = "scene.grade";
        let Value::Table(t) = v else {
            let why = match v {
                Value::Float(_) | Value::Integer(_) => {
                    "; a single number has no direction (a percentage with a fall-line direction is not a form of this key)"
                }
                Value::String(_) => {
                    "; a percentage or a string with a unit is not a form of this key"
                }
                _ => "",
            };
            return Err(self.err(
                key,
                format!("expected {GRADE_FORM}{why}; found {}", describe(v)),
            ));
        };
        self.table_keys(t, key, &["x", "y"])?;
        let mut g = [0.0; 2];
        for (j, axis) in ["x", "y"].iter().enumerate() {
            let k = format!("{key}.{axis}");
            let x = self.required(
                t.get(*axis),
                &k,
                &format!(
                    "the rise over run along {} (0 where level that way), as {GRADE_FORM}",
                    axis.to_uppercase()
                ),
            )?;
            let x = self.number(x, &k, "a grade, rise over run (a number, 0.05 = 5 %)")?;
            g[j] = self.range(x, &k, &ranges::GRADE)?;
        }
        self.range(g[0].hypot(g[1]), key, &ranges::GRADE_MAGNITUDE)?;
        Ok(g)
    }

    /// `[scene] zone_blend`: m, ≥ 0.
    pub(super) fn zone_blend(&self, v: &Value) -> Result<f64, CaseError> {
        let key = "scene.zone_blend";
        let w = self
            .number_in(
                v,
                key,
                "m",
                "the width in m (≥ 0) over which the zones' edges are blended",
            )?
            .0;
        self.range(w, key, &ranges::ZONE_BLEND)
    }

    /// `[[scene.zones]]` number `i`.
    pub(super) fn zone(&self, z: &RawZone, i: usize) -> Result<Zone, CaseError> {
        let key = format!("scene.zones[{i}]");
        let pk = format!("{key}.polygon");
        let expected = "the zone's vertices in order, [[x, y], ...] in m (ground frame), at least three, a simple polygon of non-zero area";
        let p = self.required(z.polygon.as_ref(), &pk, expected)?;
        let Value::Array(vertices) = p else {
            return Err(self.err(&pk, format!("expected {expected}; found {}", describe(p))));
        };
        if vertices.len() < 3 {
            return Err(self.err(
                &pk,
                format!("expected {expected}; found {} vertex(es)", vertices.len()),
            ));
        }
        let mut polygon = Vec::with_capacity(vertices.len());
        for (j, v) in vertices.iter().enumerate() {
            let vk = format!("{pk}[{j}]");
            let Value::Array(xy) = v else {
                return Err(self.err(
                    &vk,
                    format!("expected a vertex [x, y] in m; found {}", describe(v)),
                ));
            };
            let (xy, _) = self.vector(xy, &vk, &[2], "a vertex [x, y] in m", "m")?;
            for (c, x) in xy.iter().enumerate() {
                self.range(*x, &format!("{vk}[{c}]"), &ranges::SCENE_COORDINATE)?;
            }
            polygon.push([xy[0], xy[1]]);
        }
        self.simple_polygon(&polygon, &pk, expected)?;
        let fk = format!("{key}.friction");
        let f = self.required(
            z.friction.as_ref(),
            &fk,
            "the zone's tyre–road friction coefficient μ, a number",
        )?;
        let friction = match f {
            Value::Table(t) if t.contains_key("sigma") => {
                return Err(self.err(
                    &fk,
                    "expected a known friction coefficient μ (a number): a zone's friction is not fitted yet, so { value, sigma } has nothing to enter; give the value, and the road's μ ([scene] friction) carries the fit's uncertainty (docs/case-format.md, \"Trajectory to rest\")",
                ));
            }
            other => self.number(
                other,
                &fk,
                "the zone's tyre–road friction coefficient μ, a number (> 0)",
            )?,
        };
        if friction <= 0.0 {
            return Err(self.err(
                &fk,
                format!("expected a tyre–road friction coefficient (> 0), found {friction}"),
            ));
        }
        let friction = self.range(friction, &fk, &ranges::ROAD_FRICTION)?;
        Ok(Zone { polygon, friction })
    }

    /// A polygon of non-zero area whose edges meet only where adjacent
    /// ones share a vertex (no repeated vertex, no crossing): the zones'
    /// signed distance to the edge (`docs/trajectory.md`, (T15)) is that of
    /// a simple polygon.
    fn simple_polygon(&self, p: &[[f64; 2]], key: &str, expected: &str) -> Result<(), CaseError> {
        let n = p.len();
        // Shoelace: twice the signed area.
        let area2: f64 = (0..n)
            .map(|i| {
                let (a, b) = (p[i], p[(i + 1) % n]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum();
        let extent = p
            .iter()
            .flat_map(|v| v.iter())
            .fold(0.0f64, |m, x| m.max(x.abs()))
            .max(1.0);
        if area2.abs() <= 1e-12 * extent * extent {
            return Err(self.err(
                key,
                format!(
                    "expected {expected}; found an area of {} m²",
                    0.5 * area2.abs()
                ),
            ));
        }
        for i in 0..n {
            for j in i + 1..n {
                let adjacent = j == i + 1 || (i == 0 && j == n - 1);
                let (a, b) = (p[i], p[(i + 1) % n]);
                let (c, d) = (p[j], p[(j + 1) % n]);
                let meet = if adjacent {
                    // Adjacent edges share one vertex; they must not fold
                    // back over each other (or repeat a vertex).
                    a == b || c == d || overlap_collinear(a, b, c, d)
                } else {
                    segments_meet(a, b, c, d)
                };
                if meet {
                    return Err(self.err(
                        key,
                        format!(
                            "expected {expected}; found edges {i} ({:?} → {:?}) and {j} ({:?} → {:?}) meeting or crossing",
                            a, b, c, d
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The orientation of `c` about the line `a → b`: the sign of the cross
/// product `(b − a) × (c − a)`.
fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Whether `c` lies within the bounding box of `a`, `b` (for collinear points).
fn on_segment(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> bool {
    c[0] >= a[0].min(b[0])
        && c[0] <= a[0].max(b[0])
        && c[1] >= a[1].min(b[1])
        && c[1] <= a[1].max(b[1])
}

/// Whether the closed segments `ab` and `cd` have a point in common.
fn segments_meet(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let (o1, o2) = (orient(a, b, c), orient(a, b, d));
    let (o3, o4) = (orient(c, d, a), orient(c, d, b));
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    (o1 == 0.0 && on_segment(a, b, c))
        || (o2 == 0.0 && on_segment(a, b, d))
        || (o3 == 0.0 && on_segment(c, d, a))
        || (o4 == 0.0 && on_segment(c, d, b))
}

/// Whether two edges that share a vertex (`b == c`, or `d == a` for the
/// closing pair) lie on one line and overlap beyond it (the polygon folds
/// back on itself).
fn overlap_collinear(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    if orient(a, b, c) != 0.0 || orient(a, b, d) != 0.0 {
        return false;
    }
    // Collinear: the edges overlap if the far vertex of one lies on the other.
    let (shared, p, q) = if b == c { (b, a, d) } else { (a, b, c) };
    let dot = (p[0] - shared[0]) * (q[0] - shared[0]) + (p[1] - shared[1]) * (q[1] - shared[1]);
    dot > 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_and_touching_segments() {
        assert!(segments_meet(
            [0.0, 0.0],
            [2.0, 2.0],
            [0.0, 2.0],
            [2.0, 0.0]
        ));
        assert!(!segments_meet(
            [0.0, 0.0],
            [1.0, 0.0],
            [0.0, 1.0],
            [1.0, 1.0]
        ));
        // One endpoint on the other segment.
        assert!(segments_meet(
            [0.0, 0.0],
            [2.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0]
        ));
        // Collinear and apart.
        assert!(!segments_meet(
            [0.0, 0.0],
            [1.0, 0.0],
            [2.0, 0.0],
            [3.0, 0.0]
        ));
        // Adjacent edges folding back: a → b → back towards a.
        assert!(overlap_collinear(
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 0.0],
            [1.0, 0.0]
        ));
        assert!(!overlap_collinear(
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 0.0],
            [3.0, 0.0]
        ));
    }
}
