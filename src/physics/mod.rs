//! The physics: frames, the impulse, vehicles and the forward collision models.
//!
//! Everything here is SI and radians, free of I/O and of fitting. Signs follow
//! `docs/conventions.md`.

pub mod energy;
pub mod frame;
pub mod impulse;
pub mod ntb_ratio;
pub mod planar;
pub mod restitution;
pub mod rigid3d;
pub mod runout;
pub mod trajectory;
pub mod vehicle;

pub use frame::CollisionFrame;
pub use impulse::Impulse;
pub use planar::PlanarImpact;
pub use rigid3d::{Collision, VehicleOutcome};
pub use vehicle::{Motion, RigidBody};
