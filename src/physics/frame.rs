//! Ground, body and collision frames (`docs/conventions.md`).

use nalgebra::{Matrix3, Vector3};

/// Rotation from body to ground for a level vehicle at heading `h` (rad):
/// `v_G = R(h) v_B` (`docs/conventions.md`, "Heading").
pub fn body_to_ground(heading: f64) -> Matrix3<f64> {
    let (s, c) = heading.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// A body-frame vector expressed in the ground frame.
pub fn to_ground(heading: f64, v_body: &Vector3<f64>) -> Vector3<f64> {
    body_to_ground(heading) * v_body
}

/// A ground-frame vector expressed in the body frame of a vehicle at `heading`.
pub fn to_body(heading: f64, v_ground: &Vector3<f64>) -> Vector3<f64> {
    body_to_ground(heading).transpose() * v_ground
}

/// The collision frame n/t/b: `n` horizontal from vehicle 1 into vehicle 2,
/// `b` up, `t = b × n` (`docs/conventions.md`, "Collision frame").
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CollisionFrame {
    /// Heading of the `n` axis (rad, counter-clockwise from ground `+X`).
    normal_heading: f64,
    /// `(sin, cos)` of `normal_heading`, computed once.
    #[serde(skip)]
    sin_cos: (f64, f64),
}

impl CollisionFrame {
    /// The frame whose `n` axis has the given heading (rad).
    pub fn new(normal_heading: f64) -> Self {
        Self {
            normal_heading,
            sin_cos: normal_heading.sin_cos(),
        }
    }

    /// Heading of the `n` axis (rad, counter-clockwise from ground `+X`).
    pub fn normal_heading(&self) -> f64 {
        self.normal_heading
    }

    /// The seed's default (§3): `n` along vehicle 2's axis into its front,
    /// i.e. vehicle 2's heading + π.
    pub fn along_vehicle2(heading2: f64) -> Self {
        Self::new(heading2 + std::f64::consts::PI)
    }

    /// Unit vector `n` in the ground frame.
    pub fn n(&self) -> Vector3<f64> {
        let (s, c) = self.sin_cos;
        Vector3::new(c, s, 0.0)
    }

    /// Unit vector `t = b × n` in the ground frame.
    pub fn t(&self) -> Vector3<f64> {
        let (s, c) = self.sin_cos;
        Vector3::new(-s, c, 0.0)
    }

    /// Unit vector `b` (up).
    pub fn b(&self) -> Vector3<f64> {
        Vector3::z()
    }

    /// Components `(n, t, b)` expressed as a ground-frame vector.
    pub fn to_ground(&self, ntb: &Vector3<f64>) -> Vector3<f64> {
        self.n() * ntb.x + self.t() * ntb.y + self.b() * ntb.z
    }

    /// A ground-frame vector's components on `(n, t, b)`.
    pub fn to_ntb(&self, ground: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(ground.dot(&self.n()), ground.dot(&self.t()), ground.z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn heading_90_turns_forward_into_plus_y() {
        let v = to_ground(FRAC_PI_2, &Vector3::new(1.0, 0.0, 0.0));
        assert_relative_eq!(v, Vector3::new(0.0, 1.0, 0.0), epsilon = 1e-15);
        // Body left (+y) of a vehicle heading +Y points to −X.
        let l = to_ground(FRAC_PI_2, &Vector3::new(0.0, 1.0, 0.0));
        assert_relative_eq!(l, Vector3::new(-1.0, 0.0, 0.0), epsilon = 1e-15);
    }

    #[test]
    fn frame_is_right_handed_and_t_is_b_cross_n() {
        let f = CollisionFrame::new(0.3);
        assert_relative_eq!(f.b().cross(&f.n()), f.t(), epsilon = 1e-15);
        assert_relative_eq!(f.n().cross(&f.t()), f.b(), epsilon = 1e-15);
        let v = Vector3::new(1.5, -2.0, 0.25);
        assert_relative_eq!(f.to_ground(&f.to_ntb(&v)), v, epsilon = 1e-14);
    }

    #[test]
    fn seed_default_normal_for_a_car_heading_180_is_plus_x() {
        let f = CollisionFrame::along_vehicle2(std::f64::consts::PI);
        assert_relative_eq!(f.n(), Vector3::new(1.0, 0.0, 0.0), epsilon = 1e-15);
        assert_relative_eq!(f.t(), Vector3::new(0.0, 1.0, 0.0), epsilon = 1e-15);
    }
}
