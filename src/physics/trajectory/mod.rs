//! Post-impact motion from separation to rest: a planar rigid body on four
//! tyres, integrated with a fixed-step RK4 that is generic over the scalar, so
//! the same code runs in `f64` and in `num-dual` dual numbers (exact
//! derivatives of the rest position for the later fit).
//!
//! The model, its equations and sources, and the decisions taken (lateral
//! force law, static loads or load transfer, wheels rolling backwards, stop
//! criterion, heading wrap) are in `docs/trajectory.md`; numbers (T1)–(T15)
//! below refer to it. Frames and signs are those of `docs/conventions.md`:
//! ground frame `X`, `Y` in the road plane, body frame ISO 8855 (`x` forward,
//! `y` left, `z` up), heading counter-clockwise from `+X`.
//!
//! Public API: [`TrajectoryVehicle`], [`WheelState`] / [`WheelMode`] /
//! [`WheelSchedule`], [`Surface`] / [`FrictionZone`], [`PlanarState`],
//! [`Options`] and [`simulate`], which returns a [`Trajectory`].

mod dynamics;
mod integrate;
mod surface;
mod tyre;
mod vehicle;
mod wheel;

pub use integrate::{Options, PathSample, PlanarState, Pose, Trajectory, Work, simulate};
pub use surface::{DEFAULT_ZONE_BLEND, FrictionZone, Surface};
pub use vehicle::TrajectoryVehicle;
pub use wheel::{WheelMode, WheelSchedule, WheelState};

use num_dual::DualNum;

/// A scalar the model runs in: `f64`, or a `num-dual` dual number over `f64`
/// (`Dual64`, `HyperDual64`, …) for exact derivatives.
pub trait Scalar: DualNum<Primitive = f64> + Copy {}

impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}

/// Why a trajectory cannot be simulated: an input out of its range. Nothing
/// in this module panics on bad input; every constructor and [`simulate`]
/// check their numbers and return one of these.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrajectoryError {
    /// A number is NaN or infinite.
    #[error("{0} must be a finite number")]
    NotFinite(&'static str),
    /// A number that must be positive is not.
    #[error("{what} must be positive (got {value})")]
    NotPositive {
        /// Which input.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A number is outside its closed range.
    #[error("{what} must lie in [{min}, {max}] (got {value})")]
    OutOfRange {
        /// Which input.
        what: &'static str,
        /// Its value.
        value: f64,
        /// Lower end of the range.
        min: f64,
        /// Upper end of the range.
        max: f64,
    },
    /// A wheel's braking/steering sequence is malformed.
    #[error("wheel schedule: {0}")]
    Schedule(&'static str),
    /// A friction zone's polygon has fewer than three vertices.
    #[error("friction zone {0}: a polygon needs at least three vertices")]
    Polygon(usize),
    /// The options ask for more steps than the integrator allows.
    #[error("max_time / step = {0:.0} steps exceeds the limit of 10⁷")]
    TooManySteps(f64),
    /// The state left the finite numbers during the integration (inputs far
    /// outside a vehicle's range, e.g. a speed of 10²⁰⁰ m/s).
    #[error("the motion diverged at t = {0} s (a state became NaN or infinite)")]
    Diverged(f64),
}

/// `Ok(v)` if `v` is finite, else [`TrajectoryError::NotFinite`].
pub(crate) fn finite(what: &'static str, v: f64) -> Result<f64, TrajectoryError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(TrajectoryError::NotFinite(what))
    }
}

/// `Ok(v)` if `v` is finite and positive.
pub(crate) fn positive(what: &'static str, v: f64) -> Result<f64, TrajectoryError> {
    finite(what, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(TrajectoryError::NotPositive { what, value: v })
    }
}

/// `Ok(v)` if `v` is finite and in `[min, max]`.
pub(crate) fn in_range(
    what: &'static str,
    v: f64,
    min: f64,
    max: f64,
) -> Result<f64, TrajectoryError> {
    finite(what, v)?;
    if (min..=max).contains(&v) {
        Ok(v)
    } else {
        Err(TrajectoryError::OutOfRange {
            what,
            value: v,
            min,
            max,
        })
    }
}
