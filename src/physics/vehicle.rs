//! A vehicle as a rigid body, its motion at the instant of impact, and the
//! normal relative velocity of two bodies at their contact point O.

use nalgebra::{Matrix3, Vector3};

use super::frame::{self, CollisionFrame};

/// Mass properties of a vehicle and, where known, its contact point; or an
/// immovable collision partner (a wall, a pole, a barrier).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RigidBody {
    /// Mass (kg), occupants and cargo included; 0 for a fixed object, whose
    /// infinite mass enters every formula as its limit through
    /// [`RigidBody::inverse_mass`] = 0 (never as `f64::INFINITY`:
    /// ½·∞·0² is NaN), so this field is never a mass there.
    pub mass: f64,
    /// Principal moments of inertia about the CG, `[roll, pitch, yaw]`
    /// (kg·m²), body axes; zeros for a fixed object (see `mass`).
    pub inertia: Vector3<f64>,
    /// Point of first contact O relative to the CG, body frame (m), where
    /// known; `None` for a fixed object (it does not move, so its contact
    /// point has velocity zero wherever it is: `docs/conventions.md`,
    /// "Fixed objects").
    pub contact: Option<Vector3<f64>>,
    /// An immovable collision partner: the limit m → ∞, J → ∞ with its
    /// velocity held at zero.
    pub fixed: bool,
}

impl RigidBody {
    /// A vehicle of `mass` (kg), principal `inertia` (kg·m²) and, where
    /// known, its contact point (body frame, m).
    pub fn vehicle(mass: f64, inertia: Vector3<f64>, contact: Option<Vector3<f64>>) -> Self {
        Self {
            mass,
            inertia,
            contact,
            fixed: false,
        }
    }

    /// A fixed object: immovable, with no mass, inertia or contact point to give.
    pub fn fixed() -> Self {
        Self {
            mass: 0.0,
            inertia: Vector3::zeros(),
            contact: None,
            fixed: true,
        }
    }

    /// `1/m` (1/kg); 0 for a fixed object (the limit m → ∞).
    pub fn inverse_mass(&self) -> f64 {
        if self.fixed { 0.0 } else { 1.0 / self.mass }
    }

    /// Inverse body inertia `J⁻¹` (principal axes, so diagonal); zero for a
    /// fixed object (the limit J → ∞).
    pub fn inverse_inertia(&self) -> Matrix3<f64> {
        if self.fixed {
            return Matrix3::zeros();
        }
        Matrix3::from_diagonal(&self.inertia.map(|i| 1.0 / i))
    }

    /// The plan view of the body: its contact point at the CG's height (the
    /// planar model ignores the contact height, `docs/planar.md`).
    pub fn plan_view(&self) -> Self {
        let mut b = *self;
        if let Some(c) = b.contact.as_mut() {
            c.z = 0.0;
        }
        b
    }

    /// Whether the velocity of the contact point O is known for a motion
    /// with known angular velocity: the contact point is given, or the body
    /// is fixed (its every point is at rest).
    pub fn knows_contact(&self) -> bool {
        self.fixed || self.contact.is_some()
    }

    /// Angular momentum about the contact point O in `motion` (ground frame,
    /// kg·m²/s): `H_O = R J ω − ρ × m v`, `ρ = R(h) r` from the CG to O
    /// (`docs/conventions.md`, "Fixed objects"). An impulse at O leaves it
    /// unchanged. `None` for a fixed object, without the contact point or ω.
    pub fn angular_momentum_about_contact(&self, motion: &Motion) -> Option<Vector3<f64>> {
        if self.fixed {
            return None;
        }
        let w = motion.angular_velocity?;
        let spin = frame::to_ground(motion.heading, &self.inertia.component_mul(&w));
        let rho = frame::to_ground(motion.heading, &self.contact?);
        Some(spin - rho.cross(&(motion.velocity * self.mass)))
    }

    /// Velocity of the material point at O (ground frame, m/s) in `motion`:
    /// zero for a fixed object, else `Motion::point_velocity` at the contact
    /// point; `None` where the contact point or ω is unknown.
    pub fn contact_velocity(&self, motion: &Motion) -> Option<Vector3<f64>> {
        if self.fixed {
            return Some(Vector3::zeros());
        }
        motion.point_velocity(&self.contact?)
    }
}

/// The reduced mass `1 / (1/m_1 + 1/m_2)` (kg) of a collision pair: the
/// vehicle's own mass where the other is fixed (the limit m_2 → ∞).
pub fn reduced_mass(bodies: &[RigidBody; 2]) -> f64 {
    1.0 / (bodies[0].inverse_mass() + bodies[1].inverse_mass())
}

/// The motion of a vehicle at one instant (just before or just after the impact).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Motion {
    /// Heading (rad); unchanged by an instantaneous impulse.
    pub heading: f64,
    /// Velocity of the CG, ground frame (m/s).
    pub velocity: Vector3<f64>,
    /// Angular velocity, body axes (rad/s); `None` where the model cannot tell
    /// (an eccentric impulse on a body whose contact point is unknown).
    pub angular_velocity: Option<Vector3<f64>>,
}

impl Motion {
    /// At rest: no velocity, no rotation (a fixed object's motion).
    pub fn at_rest(heading: f64) -> Self {
        Self {
            heading,
            velocity: Vector3::zeros(),
            angular_velocity: Some(Vector3::zeros()),
        }
    }

    /// Pre-impact motion of `docs/conventions.md`: translation along the body
    /// x-axis at `speed` (m/s), no side slip, no rotation.
    pub fn translating(speed: f64, heading: f64) -> Self {
        Self {
            heading,
            velocity: frame::to_ground(heading, &Vector3::new(speed, 0.0, 0.0)),
            angular_velocity: Some(Vector3::zeros()),
        }
    }

    /// Velocity of the CG in the vehicle's body frame (m/s).
    pub fn velocity_body(&self) -> Vector3<f64> {
        frame::to_body(self.heading, &self.velocity)
    }

    /// Velocity of the body's material point at `r` (body frame, relative to the
    /// CG): `u = v + ω × R(h) r` (`docs/conventions.md`, "Restitution at O").
    pub fn point_velocity(&self, r: &Vector3<f64>) -> Option<Vector3<f64>> {
        let w = frame::to_ground(self.heading, &self.angular_velocity?);
        Some(self.velocity + w.cross(&frame::to_ground(self.heading, r)))
    }
}

/// Normal relative velocity at O, `w = (u_2 − u_1)·n` (m/s); negative while
/// the vehicles approach. `None` unless both contact points and angular
/// velocities are known (a fixed object's point O is at rest).
pub fn closing_normal_velocity(
    bodies: &[RigidBody; 2],
    motions: &[Motion; 2],
    frame: &CollisionFrame,
) -> Option<f64> {
    let u1 = bodies[0].contact_velocity(&motions[0])?;
    let u2 = bodies[1].contact_velocity(&motions[1])?;
    Some((u2 - u1).dot(&frame.n()))
}
