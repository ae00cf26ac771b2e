//! A vehicle as a rigid body, its motion at the instant of impact, and the
//! normal relative velocity of two bodies at their contact point O.

use nalgebra::{Matrix3, Vector3};

use super::frame::{self, CollisionFrame};

/// Mass properties of a vehicle and, where known, its contact point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBody {
    /// Mass (kg), occupants and cargo included.
    pub mass: f64,
    /// Principal moments of inertia about the CG, `[roll, pitch, yaw]` (kg·m²), body axes.
    pub inertia: Vector3<f64>,
    /// Point of first contact O relative to the CG, body frame (m), where known.
    pub contact: Option<Vector3<f64>>,
}

impl RigidBody {
    /// Inverse body inertia `J⁻¹` (principal axes, so diagonal).
    pub fn inverse_inertia(&self) -> Matrix3<f64> {
        Matrix3::from_diagonal(&self.inertia.map(|i| 1.0 / i))
    }
}

/// The motion of a vehicle at one instant (just before or just after the impact).
#[derive(Debug, Clone, Copy, PartialEq)]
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
/// velocities are known.
pub fn closing_normal_velocity(
    bodies: &[RigidBody; 2],
    motions: &[Motion; 2],
    frame: &CollisionFrame,
) -> Option<f64> {
    let u1 = motions[0].point_velocity(&bodies[0].contact?)?;
    let u2 = motions[1].point_velocity(&bodies[1].contact?)?;
    Some((u2 - u1).dot(&frame.n()))
}
