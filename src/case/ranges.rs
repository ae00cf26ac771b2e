//! The range of each kind of input number, in the file's units
//! (`docs/case-format.md`, "Ranges"). Outside the accepted range a value is
//! impossible and refused; outside the plausible range it is unusual and
//! accepted with a warning, so that real inputs are never refused. A key is
//! checked by naming its kind here where it is read.

/// An accepted range `lo … hi` (each end open or closed) and the plausible
/// range `[plausible[0], plausible[1]]` within it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Range {
    /// What the number is, with its article ("a mass").
    pub what: &'static str,
    /// Unit as written in the file ("kg", "degrees"; "" when dimensionless).
    pub unit: &'static str,
    lo: f64,
    lo_open: bool,
    hi: f64,
    hi_open: bool,
    plausible: [f64; 2],
}

impl Range {
    /// `[lo, hi]`, every accepted value plausible until [`Self::usual`] says otherwise.
    const fn closed(what: &'static str, unit: &'static str, lo: f64, hi: f64) -> Self {
        Range {
            what,
            unit,
            lo,
            lo_open: false,
            hi,
            hi_open: false,
            plausible: [lo, hi],
        }
    }

    /// `(lo, hi]`.
    const fn above(what: &'static str, unit: &'static str, lo: f64, hi: f64) -> Self {
        let mut r = Self::closed(what, unit, lo, hi);
        r.lo_open = true;
        r
    }

    /// `(lo, hi)`.
    const fn open(what: &'static str, unit: &'static str, lo: f64, hi: f64) -> Self {
        let mut r = Self::above(what, unit, lo, hi);
        r.hi_open = true;
        r
    }

    /// The same accepted range with the plausible range `[lo, hi]`.
    const fn usual(mut self, lo: f64, hi: f64) -> Self {
        self.plausible = [lo, hi];
        self
    }

    /// Whether `x` is possible.
    pub fn accepts(&self, x: f64) -> bool {
        let above = if self.lo_open {
            x > self.lo
        } else {
            x >= self.lo
        };
        let below = if self.hi_open {
            x < self.hi
        } else {
            x <= self.hi
        };
        above && below
    }

    /// Whether `x` is within the usual range.
    pub fn plausible(&self, x: f64) -> bool {
        (self.plausible[0]..=self.plausible[1]).contains(&x)
    }

    /// The largest standard deviation accepted: the width of the accepted range.
    pub fn max_sigma(&self) -> f64 {
        self.hi - self.lo
    }

    /// The accepted range as written in messages: `(0, 1e10] kg`.
    pub fn accepted(&self) -> String {
        let (l, r) = (
            if self.lo_open { '(' } else { '[' },
            if self.hi_open { ')' } else { ']' },
        );
        with_unit(
            format!("{l}{}, {}{r}", num(self.lo), num(self.hi)),
            self.unit,
        )
    }

    /// The plausible range as written in messages: `50–60000 kg`.
    pub fn usual_range(&self) -> String {
        with_unit(
            format!("{}–{}", num(self.plausible[0]), num(self.plausible[1])),
            self.unit,
        )
    }
}

fn with_unit(s: String, unit: &str) -> String {
    if unit.is_empty() {
        s
    } else {
        format!("{s} {unit}")
    }
}

/// A number as written in messages: plain where short, with an exponent
/// where very large or very small (`1e308`, not 309 digits).
pub(crate) fn num(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e7).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

// One line per kind of number. Why these limits: docs/case-format.md, "Ranges".

/// Vehicle mass: a bicycle with rider to a heavy truck; a fixed barrier is
/// modelled as a huge mass, so only the absurd is refused.
pub(crate) const MASS: Range = Range::above("a mass", "kg", 0.0, 1e10).usual(50.0, 60_000.0);
/// Principal moment of inertia about the CG.
pub(crate) const INERTIA: Range =
    Range::above("a moment of inertia", "kg·m²", 0.0, 1e14).usual(1.0, 2e6);
/// Contact point coordinate, body frame, from the CG.
pub(crate) const CONTACT: Range =
    Range::closed("a contact coordinate from the CG", "m", -100.0, 100.0).usual(-15.0, 15.0);
/// Pre- or post-impact speed or velocity component.
pub(crate) const SPEED: Range = Range::closed("a speed", "m/s", -350.0, 350.0).usual(-100.0, 100.0);
/// Heading, course or normal direction.
pub(crate) const HEADING: Range =
    Range::closed("a direction", "degrees", -720.0, 720.0).usual(-360.0, 360.0);
/// Post-impact angular velocity component.
pub(crate) const RATE: Range =
    Range::closed("an angular velocity", "rad/s", -1000.0, 1000.0).usual(-30.0, 30.0);
/// Yaw from separation to rest.
pub(crate) const ROTATION: Range =
    Range::closed("a run-out rotation", "degrees", -7200.0, 7200.0).usual(-1080.0, 1080.0);
/// Run-out distance of the CG.
pub(crate) const DISTANCE: Range =
    Range::above("a run-out distance", "m", 0.0, 1e5).usual(0.0, 500.0);
/// Drag factor f = a/g on the level.
pub(crate) const DRAG: Range = Range::above("a drag factor", "", 0.0, 5.0).usual(0.01, 1.5);
/// Tyre–road friction coefficient (run-out, `[protocol]`).
pub(crate) const ROAD_FRICTION: Range =
    Range::above("a tyre–road friction coefficient", "", 0.0, 5.0).usual(0.05, 1.5);
/// Share of the weight on braked wheels.
pub(crate) const BRAKED: Range = Range::above("a braked share", "", 0.0, 1.0);
/// Grade, rise over run.
pub(crate) const GRADE: Range = Range::open("a grade", "", -1.0, 1.0).usual(-0.3, 0.3);
/// Magnitude of a road's grade `|G| = tan α` (`[scene] grade`): roads
/// rarely exceed 30 %; a vertical wall (|G| → ∞) is no road.
pub(crate) const GRADE_MAGNITUDE: Range =
    Range::closed("the magnitude of a grade", "", 0.0, 1.0).usual(0.0, 0.3);
/// Width of the band over which a friction zone's edge is blended.
pub(crate) const ZONE_BLEND: Range =
    Range::closed("a zone blend width", "m", 0.0, 100.0).usual(0.0, 5.0);
/// Coefficient of restitution.
pub(crate) const RESTITUTION: Range = Range::closed("a restitution", "", 0.0, 1.0);
/// Brach's impulse ratio as a fraction of critical, μ/μ₀ (planar).
pub(crate) const RATIO_OF_CRITICAL: Range = Range::closed("μ/μ₀", "", 0.0, 1.0);
/// Coulomb friction between the vehicles.
pub(crate) const VEHICLE_FRICTION: Range =
    Range::above("a friction coefficient between the vehicles", "", 0.0, 10.0).usual(0.05, 1.5);
/// Impulse magnitude |S|.
pub(crate) const IMPULSE: Range = Range::above("an impulse", "N·s", 0.0, 1e13).usual(0.0, 2e6);
/// Impulse component.
pub(crate) const IMPULSE_COMPONENT: Range =
    Range::closed("an impulse component", "N·s", -1e13, 1e13).usual(-2e6, 2e6);
/// Impulse ratio θ or θ_b.
pub(crate) const RATIO: Range = Range::closed("an impulse ratio", "", -1e6, 1e6);
/// Event data recorder Δv component.
pub(crate) const DELTA_V: Range = Range::closed("a Δv", "m/s", -350.0, 350.0).usual(-50.0, 50.0);
/// Energy-equivalent speed.
pub(crate) const EES: Range =
    Range::above("an energy-equivalent speed", "m/s", 0.0, 350.0).usual(0.0, 30.0);
/// Deformation energy.
pub(crate) const ENERGY: Range =
    Range::closed("a deformation energy", "J", 0.0, 1e15).usual(0.0, 1e7);
/// Overall length of the outline.
pub(crate) const LENGTH: Range = Range::above("a length", "m", 0.0, 100.0).usual(1.0, 30.0);
/// Overall width of the outline.
pub(crate) const WIDTH: Range = Range::above("a width", "m", 0.0, 20.0).usual(0.5, 3.5);
/// The face of a fixed object, for the sketch: a pole of 0.1 m to a wall.
pub(crate) const FACE_WIDTH: Range =
    Range::above("the width of a fixed object's face", "m", 0.0, 1000.0).usual(0.05, 100.0);
/// Wheelbase: a small city car (~2 m) to a long rigid truck (~7 m).
pub(crate) const WHEELBASE: Range = Range::above("a wheelbase", "m", 0.0, 30.0).usual(1.0, 8.0);
/// Track width, front and rear.
pub(crate) const TRACK: Range = Range::above("a track width", "m", 0.0, 5.0).usual(0.5, 2.6);
/// CG to front axle, along the wheelbase.
pub(crate) const CG_TO_FRONT: Range =
    Range::above("a distance from the CG to the front axle", "m", 0.0, 30.0).usual(0.3, 6.0);
/// CG height above the road.
pub(crate) const CG_HEIGHT: Range = Range::above("a CG height", "m", 0.0, 5.0).usual(0.2, 2.5);
/// Steer angle of a wheel (|δ| < 90°).
pub(crate) const STEER: Range =
    Range::open("a steer angle", "degrees", -90.0, 90.0).usual(-45.0, 45.0);
/// Ground-frame coordinate of a scene point (rest position, point of impact).
pub(crate) const SCENE_COORDINATE: Range =
    Range::closed("a scene coordinate", "m", -1e5, 1e5).usual(-2000.0, 2000.0);
/// Model-error σ of a rest position.
pub(crate) const REST_MODEL_POSITION: Range =
    Range::above("a model-error σ of a rest position", "m", 0.0, 100.0).usual(0.05, 5.0);
/// Model-error σ of a rest heading.
pub(crate) const REST_MODEL_HEADING: Range =
    Range::above("a model-error σ of a rest heading", "degrees", 0.0, 180.0).usual(0.5, 45.0);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_are_open_or_closed_as_written() {
        assert!(!MASS.accepts(0.0));
        assert!(MASS.accepts(1e10));
        assert!(!MASS.accepts(1.000_001e10));
        assert!(!GRADE.accepts(1.0) && !GRADE.accepts(-1.0) && GRADE.accepts(0.999));
        assert!(RESTITUTION.accepts(0.0) && RESTITUTION.accepts(1.0));
        assert!(!MASS.accepts(f64::NAN) && !MASS.plausible(f64::NAN));
    }

    #[test]
    fn the_brief_s_examples() {
        // A 44 t truck and ice are plausible; 10⁶ t and a barrier of 1e7 kg are
        // accepted with a warning; friction 1e18 and the other absurd values are refused.
        assert!(MASS.plausible(44_000.0));
        assert!(MASS.accepts(1e9) && !MASS.plausible(1e9));
        assert!(MASS.accepts(1e7) && !MASS.plausible(1e7));
        assert!(ROAD_FRICTION.plausible(0.05));
        assert!(!ROAD_FRICTION.accepts(1e18) && !ROAD_FRICTION.accepts(-5.0));
        assert!(!ROTATION.accepts(1e160) && !DRAG.accepts(1e308) && !DISTANCE.accepts(1e308));
        assert!(SPEED.accepts(120.0) && !SPEED.plausible(120.0));
    }

    #[test]
    fn ranges_are_written_readably() {
        assert_eq!(MASS.accepted(), "(0, 1e10] kg");
        assert_eq!(MASS.usual_range(), "50–60000 kg");
        assert_eq!(GRADE.accepted(), "(-1, 1)");
        assert_eq!(num(1e308), "1e308");
        assert_eq!(num(9_223_372_036_854_775_808.0), "9.223372036854776e18");
        assert_eq!(num(-2895.0), "-2895");
        assert_eq!(num(0.04), "0.04");
    }
}
