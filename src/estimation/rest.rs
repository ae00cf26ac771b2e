//! Rest positions as measurements of the fit (`docs/trajectory.md`, "Rest
//! positions in the fit"): the predicted rest pose of a vehicle is the
//! post-impact motion model (`physics::trajectory`) run from the
//! post-impact state the collision model predicts, with exact derivatives
//! from one `num-dual` run per input direction.
//!
//! For fixed outer parameters (headings, contact points, masses) the start
//! of the run — the CG at separation, `O − R(h) r` in plan view, and the
//! heading h — is fixed; what the inner block moves is the post-impact CG
//! velocity `(v'_x, v'_y)` (ground frame), the yaw rate `ω'_z` and the
//! tyre–road friction μ. The rest pose is a smooth function of these four
//! (`docs/trajectory.md`, (T13)), and its Jacobian is four `Dual64` runs.

use num_dual::Dual64;

use crate::case::{Chassis, Rest};
use crate::physics::trajectory::{
    Options, PlanarState, Scalar, Surface, Trajectory, TrajectoryError, TrajectoryVehicle,
    WheelSchedule, simulate,
};
use crate::physics::{RigidBody, frame};

/// The integration settings of the trajectories to rest in the fit and in
/// `forward --evidence rest` (the same, so a round trip is exact): the
/// defaults of `docs/trajectory.md` with a 10 ms step, whose error against
/// 5 ms is at most 4.3·10⁻⁵ m and 3·10⁻⁶ rad on the cases measured there
/// ("Step and error", column "10 vs 5 ms"), four orders below a rest
/// position's model error, at half the cost; no path samples are kept
/// beyond one a second.
pub fn fit_options() -> Options {
    Options {
        step: 0.01,
        max_time: FIT_MAX_TIME,
        sample_every: 100,
        ..Options::default()
    }
}

/// The integration settings of a fitted trajectory drawn in the report's
/// scene figure: [`fit_options`] (the same step, so the same rest pose to
/// the last bit) with a path sample every [`DRAW_SAMPLE_EVERY`] steps
/// (50 ms) instead of one a second.
pub fn draw_options() -> Options {
    Options {
        sample_every: DRAW_SAMPLE_EVERY,
        ..fit_options()
    }
}

/// Steps between the path samples of [`draw_options`]: 5 steps of 10 ms,
/// 50 ms, so that at 30 m/s the samples are 1.5 m apart.
pub const DRAW_SAMPLE_EVERY: usize = 5;

/// The trajectories of the fit are cut at this time (s). A candidate state
/// far from the answer (a free-rolling vehicle at a high speed) would
/// otherwise roll for minutes of simulated time; the pose where it is cut
/// is still a continuous function of the start, far from the measured rest,
/// so the fit is pushed away from it rather than stopped by a NaN. A fitted
/// trajectory that is cut here is reported as a warning of the answer
/// (`Problem::rest_not_stopped`).
pub const FIT_MAX_TIME: f64 = 30.0;

/// What a vehicle's trajectory to rest needs besides the state.
#[derive(Debug, Clone, PartialEq)]
pub struct RestModel {
    /// Geometry and wheel states.
    pub chassis: Chassis,
    /// The measurement (for the start values).
    pub rest: Rest,
    /// The point of impact O (m, ground frame).
    pub point_of_impact: [f64; 2],
}

/// The rest pose (x, y, heading not wrapped) and its Jacobian with respect
/// to `(v'_x, v'_y, ω'_z, μ)`.
pub type RestJacobian = ([f64; 3], [[f64; 4]; 3]);

impl RestModel {
    /// The trajectory vehicle of `body` (mass, yaw inertia from the state).
    pub fn vehicle(&self, body: &RigidBody) -> Result<TrajectoryVehicle, TrajectoryError> {
        let c = &self.chassis;
        let v = TrajectoryVehicle::new(
            body.mass,
            body.inertia[2],
            c.cg_to_front_axle,
            c.wheelbase - c.cg_to_front_axle,
            c.track,
        )?;
        match c.cg_height {
            Some(h) => v.with_cg_height(h),
            None => Ok(v),
        }
    }

    /// The wheels' schedules (constant states).
    pub fn wheels(&self) -> [WheelSchedule; 4] {
        let w = self
            .chassis
            .wheels
            .expect("validated: [vehicles.rest] has wheels");
        w.map(WheelSchedule::constant)
    }

    /// The CG at separation (m, ground frame): `O − R(h) r`, the contact
    /// point `r` (body frame) in plan view (`docs/conventions.md`; an
    /// instantaneous impulse moves nothing, so the CG at separation is the
    /// CG at impact).
    pub fn start_position(&self, body: &RigidBody, heading: f64) -> [f64; 2] {
        let r = body.contact.unwrap_or_default();
        let g = frame::to_ground(heading, &nalgebra::Vector3::new(r.x, r.y, 0.0));
        [self.point_of_impact[0] - g.x, self.point_of_impact[1] - g.y]
    }

    /// Simulates from separation (position `p0`, heading `h`) with
    /// post-impact velocity `v`, yaw rate `w` and friction `mu`.
    pub fn simulate<D: Scalar>(
        &self,
        body: &RigidBody,
        p0: [f64; 2],
        h: f64,
        start: [D; 3],
        mu: D,
    ) -> Result<Trajectory<D>, TrajectoryError> {
        self.simulate_with(body, p0, h, start, mu, &fit_options())
    }

    /// [`RestModel::simulate`] with other integration settings (the
    /// report's `draw_options`).
    pub fn simulate_with<D: Scalar>(
        &self,
        body: &RigidBody,
        p0: [f64; 2],
        h: f64,
        start: [D; 3],
        mu: D,
        options: &Options,
    ) -> Result<Trajectory<D>, TrajectoryError> {
        let surface = Surface::new(mu)?;
        let state = PlanarState {
            x: D::from(p0[0]),
            y: D::from(p0[1]),
            heading: D::from(h),
            vx: start[0],
            vy: start[1],
            yaw_rate: start[2],
        };
        simulate(
            &self.vehicle(body)?,
            &self.wheels(),
            &surface,
            &state,
            options,
        )
    }

    /// The rest pose only (real numbers), or the pose at `FIT_MAX_TIME`
    /// where the vehicle has not stopped by then; NaN where the run fails.
    pub fn pose(&self, body: &RigidBody, h: f64, input: [f64; 4]) -> [f64; 3] {
        match self.trajectory(body, h, input) {
            Ok(t) => [t.rest.x, t.rest.y, t.rest.heading],
            _ => [f64::NAN; 3],
        }
    }

    /// The whole trajectory (real numbers) from `(v'_x, v'_y, ω'_z, μ)`.
    pub fn trajectory(
        &self,
        body: &RigidBody,
        h: f64,
        input: [f64; 4],
    ) -> Result<Trajectory<f64>, TrajectoryError> {
        let p0 = self.start_position(body, h);
        self.simulate(body, p0, h, [input[0], input[1], input[2]], input[3])
    }

    /// The rest pose and its exact Jacobian over `(v'_x, v'_y, ω'_z, μ)`:
    /// one `Dual64` run per input (the model is generic over the scalar,
    /// `docs/trajectory.md`, "Integration"). NaN where a run fails.
    pub fn pose_and_jacobian(&self, body: &RigidBody, h: f64, input: [f64; 4]) -> RestJacobian {
        let p0 = self.start_position(body, h);
        let mut pose = [f64::NAN; 3];
        let mut jac = [[f64::NAN; 4]; 3];
        for k in 0..4 {
            let d: [Dual64; 4] =
                std::array::from_fn(|j| Dual64::new(input[j], if j == k { 1.0 } else { 0.0 }));
            let Ok(t) = self.simulate(body, p0, h, [d[0], d[1], d[2]], d[3]) else {
                return ([f64::NAN; 3], jac);
            };
            pose = [t.rest.x.re, t.rest.y.re, t.rest.heading.re];
            jac[0][k] = t.rest.x.eps;
            jac[1][k] = t.rest.y.eps;
            jac[2][k] = t.rest.heading.eps;
        }
        (pose, jac)
    }

    /// The straight-line stand-in for the rest pose, with its exact
    /// Jacobian over `(v'_x, v'_y, ω'_z, μ)`: the CG slides along its
    /// post-impact velocity at the constant deceleration `a = μ g` for
    /// `d = v²/(2a)`, and turns by Marquard's `Δψ = ω v/(2a)`
    /// (`docs/evidence.md`, the run-out and rotation formulas), so
    /// `x = x₀ + v_x v/(2a)`, `y = y₀ + v_y v/(2a)`, `ψ = h + ω v/(2a)`.
    /// The global scan ranks its grid with it (no simulation); the local
    /// search and the answer use the trajectories (`docs/trajectory.md`,
    /// "Rest positions in the fit").
    pub fn straight_line(&self, body: &RigidBody, h: f64, input: [f64; 4]) -> RestJacobian {
        let p0 = self.start_position(body, h);
        let [vx, vy, w, mu] = input;
        let a2 = 2.0 * mu * crate::physics::runout::G;
        // |v| has no gradient at 0: there the run-out is 0 and the
        // direction of |v|'s subgradient is taken along x.
        let v = vx.hypot(vy);
        let (ux, uy) = if v > 0.0 {
            (vx / v, vy / v)
        } else {
            (1.0, 0.0)
        };
        let k = v / a2;
        let pose = [p0[0] + vx * k, p0[1] + vy * k, h + w * k];
        // ∂(c k)/∂v_j = (c ∂v/∂v_j + v ∂c/∂v_j)/a2, ∂k/∂μ = −k/μ.
        let jac = [
            [(vx * ux + v) / a2, vx * uy / a2, 0.0, -vx * k / mu],
            [vy * ux / a2, (vy * uy + v) / a2, 0.0, -vy * k / mu],
            [w * ux / a2, w * uy / a2, k, -w * k / mu],
        ];
        (pose, jac)
    }

    /// Start values from the straight-line run-out formula
    /// (`physics::runout`, `docs/evidence.md`): the post-impact CG velocity
    /// along the line from the CG at separation to the measured rest, of
    /// speed `√(2 μ g d)`, and the yaw rate `Δψ v / d` of a rotation
    /// decaying linearly over the same time, `Δψ` the measured rest heading
    /// less the heading at impact taken within half a turn (or 0 where the
    /// heading at rest is not measured). Returns `[v'_x, v'_y, ω'_z]`.
    pub fn runout_start(&self, body: &RigidBody, h: f64, mu: f64) -> [f64; 3] {
        let p0 = self.start_position(body, h);
        let (dx, dy) = (self.rest.x.value - p0[0], self.rest.y.value - p0[1]);
        let d = dx.hypot(dy);
        if d <= 0.0 {
            return [0.0; 3];
        }
        let a = mu * crate::physics::runout::G;
        let v = (2.0 * a * d).sqrt();
        let turn = self
            .rest
            .heading
            .map_or(0.0, |m| super::params::wrap(m.value - h));
        [
            v * dx / d,
            v * dy / d,
            // ω = 2Δψ/t with t = 2d/v (docs/evidence.md, Marquard's approximation).
            turn * v / d,
        ]
    }
}

/// A trajectory model for forward use (no measurement: the rest in it is a
/// placeholder that only [`RestModel::runout_start`] reads).
pub fn rest_model(chassis: Chassis, point_of_impact: [f64; 2]) -> RestModel {
    let zero = crate::case::Measured::exact(0.0);
    RestModel {
        chassis,
        rest: Rest {
            x: zero,
            y: zero,
            heading: None,
            model_sigma_position: crate::case::REST_MODEL_SIGMA_POSITION,
            model_sigma_heading: crate::units::rad(crate::case::REST_MODEL_SIGMA_HEADING_DEG),
        },
        point_of_impact,
    }
}
