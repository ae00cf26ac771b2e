//! Restitution at the point of first contact O, and the impact law that sets
//! the impulse magnitude from a restitution and the impulse ratios.
//!
//! `w = (u_2 − u_1)·n`, `u_i` the velocity of vehicle i's material point at O;
//! `e = −w'/w` (`docs/conventions.md`, "Restitution at O").

use nalgebra::Vector3;

use super::frame::CollisionFrame;
use super::impulse::Impulse;
use super::rigid3d;
use super::vehicle::{Motion, RigidBody};

/// Kinematics of two bodies at O; it lives in `vehicle` so that `rigid3d` can
/// use it without depending on this module (which applies `rigid3d`).
pub use super::vehicle::closing_normal_velocity;

/// Why an impact law gives no impulse.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ImpactLawError {
    /// A contact point is missing: restitution at O is undefined.
    #[error("the impact law needs both vehicles' contact points")]
    NoContactPoints,
    /// The vehicles are not approaching at O along n.
    #[error(
        "the vehicles are not approaching at the contact point (normal relative velocity {0:.3} m/s ≥ 0)"
    )]
    NotApproaching(f64),
    /// The impulse direction does not push the contact points apart along n.
    #[error(
        "an impulse in this direction does not separate the contact points along n (effective compliance {0:.3e} ≤ 0)"
    )]
    NotCompressive(f64),
}

/// The impulse magnitude that gives restitution `e` at O for an impulse along
/// the unit direction `u` (n/t/b components).
///
/// The normal relative velocity at O is affine in |S| for a fixed direction,
/// `w(|S|) = w₀ + c·|S|`, with `c` the change of `w` under a unit impulse (found
/// by applying one, so the mechanics of `rigid3d` is not written twice).
/// `w(|S|) = −e·w₀` gives `|S| = −(1 + e)·w₀ / c`.
pub fn impulse_for_restitution(
    bodies: &[RigidBody; 2],
    before: &[Motion; 2],
    frame: &CollisionFrame,
    e: f64,
    u: &Vector3<f64>,
) -> Result<f64, ImpactLawError> {
    let w0 =
        closing_normal_velocity(bodies, before, frame).ok_or(ImpactLawError::NoContactPoints)?;
    if w0 >= 0.0 {
        return Err(ImpactLawError::NotApproaching(w0));
    }
    let unit = rigid3d::Collision {
        bodies: *bodies,
        before: *before,
        frame: *frame,
        impulse: Impulse { ntb: *u },
    };
    let w1 = closing_normal_velocity(bodies, &unit.after(), frame)
        .ok_or(ImpactLawError::NoContactPoints)?;
    let c = w1 - w0;
    if c <= 0.0 {
        return Err(ImpactLawError::NotCompressive(c));
    }
    Ok(-(1.0 + e) * w0 / c)
}
