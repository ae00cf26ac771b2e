//! The unknowns and the state every part of the estimator shares: what a
//! parameter is ([`ParamKind`], [`Param`]), the full state the forward
//! models read ([`State`]), a line of action's form ([`LineForm`]), a
//! linear row on the inner block ([`InnerConstraint`]) and the angle wrap.
//! It imports nothing from the rest of `estimation`, so the problem, the
//! models, the inner solver and the trajectories all depend on it and not on
//! each other.

use nalgebra::DVector;

use crate::physics::{Impulse, RigidBody};

/// A Jacobian column below this fraction of the largest, both at their
/// parameters' typical sizes ([`ParamKind::typical_size`]), is no
/// information: moving the parameter by its own size changes the residuals
/// by less than a millionth of what the most telling parameter's does
/// (`docs/inverse.md`, "Identifiability").
pub const NEGLIGIBLE_COLUMN: f64 = 1e-6;

/// One scalar unknown of the fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum ParamKind {
    /// Pre-impact speed of vehicle i (m/s).
    Speed(usize),
    /// Heading of vehicle i (rad).
    Heading(usize),
    /// Impulse azimuth φ (rad).
    Azimuth,
    /// Impulse elevation ψ (rad).
    Elevation,
    /// Impulse magnitude |S| (N·s).
    Magnitude,
    /// Component a (0 = n, 1 = t, 2 = b) of the impulse on vehicle 2 (N·s):
    /// the inner unknowns of the Cartesian parameterisation
    /// (`docs/inverse.md`, "Parameterisation").
    Impulse(usize),
    /// Mass of vehicle i (kg), an uncertain input.
    Mass(usize),
    /// Principal inertia of vehicle i about body axis a (kg·m²), an uncertain input.
    Inertia(usize, usize),
    /// Component a of vehicle i's contact point (m, body frame), an uncertain input.
    Contact(usize, usize),
    /// Heading of the collision normal n (rad), an uncertain input.
    Normal,
    /// Run-out deceleration of vehicle i (m/s²), an uncertain input
    /// (`docs/evidence.md`).
    Deceleration(usize),
    /// Component k of vehicle i's angular impulse `L = r × S` about its CG
    /// (N·m·s, body frame), where the contact point is not given and the
    /// line of action is fitted from the rotations (`docs/inverse.md`,
    /// "Line of action from the rotations"): with [`LineForm::Full`], k = 0
    /// and 1 are the components on `e₁`, `e₂` of the frame that turns with
    /// S ([`super::model::line_basis`]); with [`LineForm::Yaw`], k = 0 is
    /// `L_z`.
    AngularImpulse(usize, usize),
    /// The tyre–road friction coefficient μ of the trajectories to rest
    /// (`[scene] friction`), an uncertain input with its prior
    /// (`docs/trajectory.md`, "Rest positions in the fit").
    RoadFriction,
}

impl ParamKind {
    /// The size over which this parameter's influence on the residuals is
    /// judged (SI), given its own value `own` and the impulse magnitude
    /// `impulse`: a speed, mass or other value its own magnitude (at least
    /// 1), an angle a radian, a contact coordinate a metre, an impulse
    /// component or |S| the impulse magnitude (a component near zero is
    /// still a part of |S|), an angular impulse |S| over a metre.
    pub fn typical_size(self, own: f64, impulse: f64) -> f64 {
        let own = own.abs().max(1.0);
        let impulse = impulse.abs().max(1.0);
        match self {
            ParamKind::Heading(_)
            | ParamKind::Azimuth
            | ParamKind::Elevation
            | ParamKind::Normal
            | ParamKind::Contact(..) => 1.0,
            ParamKind::Magnitude | ParamKind::Impulse(_) => impulse,
            ParamKind::AngularImpulse(..) => own.max(impulse),
            _ => own,
        }
    }

    /// Factor from SI/radians to the unit people read, and that unit's name.
    pub fn display_unit(&self) -> (f64, &'static str) {
        match self {
            ParamKind::Speed(_) => (1.0, "m/s"),
            ParamKind::Heading(_) | ParamKind::Azimuth | ParamKind::Elevation => {
                (180.0 / std::f64::consts::PI, "deg")
            }
            ParamKind::Magnitude | ParamKind::Impulse(_) => (1.0, "N·s"),
            ParamKind::Mass(_) => (1.0, "kg"),
            ParamKind::Inertia(..) => (1.0, "kg·m²"),
            ParamKind::Contact(..) => (1.0, "m"),
            ParamKind::Normal => (180.0 / std::f64::consts::PI, "deg"),
            ParamKind::Deceleration(_) => (1.0, "m/s²"),
            ParamKind::AngularImpulse(..) => (1.0, "N·m·s"),
            ParamKind::RoadFriction => (1.0, "–"),
        }
    }
}

/// An unknown with its bounds (SI, radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Param {
    /// What it is.
    pub kind: ParamKind,
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
    /// Whether the global grid scans it (unknowns); inputs with a prior start
    /// at their value and are only refined locally.
    pub scan: bool,
}

/// A full pre-impact state plus impulse: every quantity the forward model needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Speeds (m/s).
    pub speeds: [f64; 2],
    /// Headings (rad).
    pub headings: [f64; 2],
    /// Impulse azimuth φ (rad).
    pub azimuth: f64,
    /// Impulse elevation ψ (rad).
    pub elevation: f64,
    /// |S| (N·s).
    pub magnitude: f64,
    /// Mass properties and contact points.
    pub bodies: [RigidBody; 2],
    /// Heading of n (rad); `None`: vehicle 2's heading + π.
    pub normal: Option<f64>,
    /// Run-out deceleration of each vehicle (m/s²); NaN where no run-out is given.
    pub decelerations: [f64; 2],
    /// How each vehicle's rotation is predicted without its contact point:
    /// the line of action fitted from the rotations, or `None`.
    pub lines: [Option<LineForm>; 2],
    /// The angular-impulse unknowns of each vehicle's line of action
    /// ([`ParamKind::AngularImpulse`]; N·m·s); 0 where unused.
    pub angular_impulses: [[f64; 2]; 2],
    /// Tyre–road friction μ of the trajectories to rest; NaN where none.
    pub road_friction: f64,
}

/// How a vehicle's rotation is predicted where its contact point is not
/// given: a point impulse changes `J ω` by `L = r × S`, `L ⊥ S`, which fixes
/// the line of action (`docs/inverse.md`, "Line of action from the rotations").
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum LineForm {
    /// The yaw rate alone (or the planar model): `L_z` is one unknown, the
    /// plan-view line at `L_z/|S_h|` from the CG.
    Yaw,
    /// Roll, pitch and yaw: `L` in the plane perpendicular to S, two
    /// unknowns; the third rate tests the point impulse and turns S.
    Full,
}

impl LineForm {
    /// Number of angular-impulse unknowns.
    pub fn unknowns(&self) -> usize {
        match self {
            LineForm::Yaw => 1,
            LineForm::Full => 2,
        }
    }

    /// Name for output.
    pub fn name(&self) -> &'static str {
        match self {
            LineForm::Yaw => "yaw",
            LineForm::Full => "full",
        }
    }
}

impl State {
    /// The value of one parameter.
    pub fn get(&self, k: ParamKind) -> f64 {
        match k {
            ParamKind::Speed(i) => self.speeds[i],
            ParamKind::Heading(i) => self.headings[i],
            ParamKind::Azimuth => self.azimuth,
            ParamKind::Elevation => self.elevation,
            ParamKind::Magnitude => self.magnitude,
            ParamKind::Impulse(a) => self.impulse().ntb[a],
            ParamKind::Mass(i) => self.bodies[i].mass,
            ParamKind::Inertia(i, a) => self.bodies[i].inertia[a],
            ParamKind::Contact(i, a) => self.bodies[i].contact.map_or(f64::NAN, |c| c[a]),
            ParamKind::Normal => self.normal.unwrap_or(f64::NAN),
            ParamKind::Deceleration(i) => self.decelerations[i],
            ParamKind::AngularImpulse(i, k) => self.angular_impulses[i][k],
            ParamKind::RoadFriction => self.road_friction,
        }
    }

    /// Sets one parameter.
    pub fn set(&mut self, k: ParamKind, v: f64) {
        match k {
            ParamKind::Speed(i) => self.speeds[i] = v,
            ParamKind::Heading(i) => self.headings[i] = v,
            ParamKind::Azimuth => self.azimuth = v,
            ParamKind::Elevation => self.elevation = v,
            ParamKind::Magnitude => self.magnitude = v,
            ParamKind::Impulse(a) => {
                // The state keeps the impulse as |S|, φ, ψ; a component is set
                // through the Cartesian vector, which round-trips to 1 ulp of |S|.
                let mut ntb = self.impulse().ntb;
                ntb[a] = v;
                self.set_impulse(ntb);
            }
            ParamKind::Mass(i) => self.bodies[i].mass = v,
            ParamKind::Inertia(i, a) => self.bodies[i].inertia[a] = v,
            ParamKind::Contact(i, a) => {
                if let Some(c) = self.bodies[i].contact.as_mut() {
                    c[a] = v;
                }
            }
            ParamKind::Normal => {
                if self.normal.is_some() {
                    self.normal = Some(v);
                }
            }
            ParamKind::Deceleration(i) => self.decelerations[i] = v,
            ParamKind::AngularImpulse(i, k) => self.angular_impulses[i][k] = v,
            ParamKind::RoadFriction => self.road_friction = v,
        }
    }

    /// The impulse on vehicle 2.
    pub fn impulse(&self) -> Impulse {
        Impulse::from_angles(self.magnitude, self.azimuth, self.elevation)
    }

    /// Sets the impulse on vehicle 2 from its n, t, b components (N·s);
    /// a zero impulse keeps φ = ψ = 0.
    pub fn set_impulse(&mut self, ntb: nalgebra::Vector3<f64>) {
        self.magnitude = ntb.norm();
        if self.magnitude > 0.0 {
            self.azimuth = ntb.y.atan2(ntb.x);
            self.elevation = ntb.z.atan2(ntb.x.hypot(ntb.y));
        } else {
            self.azimuth = 0.0;
            self.elevation = 0.0;
        }
    }
}

/// A linear row on the inner block, `g·q ≤ h` (or `g·q = h`), for fixed
/// outer parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct InnerConstraint {
    /// What it says ("restitution ≥ 0").
    pub name: String,
    /// Row `g`.
    pub g: DVector<f64>,
    /// Right-hand side `h`.
    pub h: f64,
    /// Whether the row holds with equality (a restitution given as a number).
    pub equality: bool,
}

/// An angle difference wrapped into (−π, π].
pub fn wrap(d: f64) -> f64 {
    let w = d.rem_euclid(std::f64::consts::TAU);
    if w > std::f64::consts::PI {
        w - std::f64::consts::TAU
    } else {
        w
    }
}
