//! The vehicle of the post-impact motion: mass, yaw inertia, wheelbase split,
//! track, optional CG height for load transfer, and its tyres' cornering
//! stiffness and rolling resistance (`docs/trajectory.md`, "Vehicle").

use super::{TrajectoryError, finite, in_range, positive};

/// Wheel order used throughout: front left, front right, rear left, rear right.
pub(crate) const WHEELS: usize = 4;

/// A four-wheeled vehicle for the planar post-impact motion (SI units, body
/// frame ISO 8855: `x` forward, `y` left).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryVehicle {
    mass: f64,
    yaw_inertia: f64,
    a: f64,
    b: f64,
    track: f64,
    cg_height: Option<f64>,
    cornering_stiffness: f64,
    rolling_resistance: f64,
}

impl TrajectoryVehicle {
    /// Default cornering stiffness of one tyre (N/rad): 60 kN/rad, the order
    /// of a passenger-car tyre at its rated load (`docs/trajectory.md`,
    /// "Tyre forces"); give the tyre's own value where known.
    pub const DEFAULT_CORNERING_STIFFNESS: f64 = 60_000.0;
    /// Default rolling-resistance coefficient: 0.015, a passenger-car tyre on
    /// asphalt (`docs/trajectory.md`, "Tyre forces").
    pub const DEFAULT_ROLLING_RESISTANCE: f64 = 0.015;

    /// A vehicle of `mass` (kg) and `yaw_inertia` (kg·m²) about its CG, with
    /// `a` the distance from the CG to the front axle and `b` to the rear
    /// axle (m), and `track` the distance between left and right wheels (m).
    /// Static loads, the default cornering stiffness and rolling resistance.
    pub fn new(
        mass: f64,
        yaw_inertia: f64,
        a: f64,
        b: f64,
        track: f64,
    ) -> Result<Self, TrajectoryError> {
        Ok(Self {
            mass: positive("mass", mass)?,
            yaw_inertia: positive("yaw inertia", yaw_inertia)?,
            a: positive("CG to front axle a", a)?,
            b: positive("CG to rear axle b", b)?,
            track: positive("track", track)?,
            cg_height: None,
            cornering_stiffness: Self::DEFAULT_CORNERING_STIFFNESS,
            rolling_resistance: Self::DEFAULT_ROLLING_RESISTANCE,
        })
    }

    /// The same vehicle with quasi-static load transfer from a CG `height`
    /// (m) above the road (`docs/trajectory.md`, (T5)).
    pub fn with_cg_height(mut self, height: f64) -> Result<Self, TrajectoryError> {
        finite("CG height", height)?;
        self.cg_height = Some(in_range("CG height", height, 0.0, f64::MAX)?);
        Ok(self)
    }

    /// The same vehicle with each tyre's cornering stiffness `c_alpha` (N/rad).
    pub fn with_cornering_stiffness(mut self, c_alpha: f64) -> Result<Self, TrajectoryError> {
        self.cornering_stiffness = positive("cornering stiffness", c_alpha)?;
        Ok(self)
    }

    /// The same vehicle with rolling-resistance coefficient `c_rr` (≥ 0) on
    /// every rolling or braked wheel.
    pub fn with_rolling_resistance(mut self, c_rr: f64) -> Result<Self, TrajectoryError> {
        self.rolling_resistance = in_range("rolling resistance", c_rr, 0.0, f64::MAX)?;
        Ok(self)
    }

    /// Mass (kg).
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Yaw inertia about the CG (kg·m²).
    pub fn yaw_inertia(&self) -> f64 {
        self.yaw_inertia
    }

    /// Wheelbase `L = a + b` (m).
    pub fn wheelbase(&self) -> f64 {
        self.a + self.b
    }

    /// Wheel contact points in the body frame (m), in the order front left,
    /// front right, rear left, rear right: `(a, ±t/2)`, `(−b, ±t/2)`.
    pub fn wheel_positions(&self) -> [[f64; 2]; WHEELS] {
        let h = 0.5 * self.track;
        [[self.a, h], [self.a, -h], [-self.b, h], [-self.b, -h]]
    }

    /// Static share of the weight on each wheel (sums to 1): `b/(2L)` on each
    /// front wheel, `a/(2L)` on each rear wheel (moments about the axles).
    pub fn static_shares(&self) -> [f64; WHEELS] {
        let l = self.wheelbase();
        let f = 0.5 * self.b / l;
        let r = 0.5 * self.a / l;
        [f, f, r, r]
    }

    pub(crate) fn a(&self) -> f64 {
        self.a
    }

    pub(crate) fn b(&self) -> f64 {
        self.b
    }

    pub(crate) fn track(&self) -> f64 {
        self.track
    }

    pub(crate) fn cg_height(&self) -> Option<f64> {
        self.cg_height
    }

    pub(crate) fn cornering_stiffness(&self) -> f64 {
        self.cornering_stiffness
    }

    pub(crate) fn rolling_resistance(&self) -> f64 {
        self.rolling_resistance
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validates_and_splits_the_weight() {
        let v = TrajectoryVehicle::new(1500.0, 2500.0, 1.2, 1.5, 1.5).unwrap();
        let s = v.static_shares();
        // b/(2L) = 1.5/5.4, a/(2L) = 1.2/5.4.
        assert!((s[0] - 1.5 / 5.4).abs() < 1e-15 && (s[3] - 1.2 / 5.4).abs() < 1e-15);
        assert!((s.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        assert_eq!(v.wheel_positions()[3], [-1.5, -0.75]);
        assert!(TrajectoryVehicle::new(0.0, 2500.0, 1.2, 1.5, 1.5).is_err());
        assert!(TrajectoryVehicle::new(1500.0, f64::NAN, 1.2, 1.5, 1.5).is_err());
        assert!(v.with_cg_height(-0.1).is_err());
        assert!(v.with_rolling_resistance(f64::INFINITY).is_err());
    }
}
