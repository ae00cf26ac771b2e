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

use crate::case::{Chassis, Marks, Rest, Scene, Zone};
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
    /// The point of impact O (m, ground frame, survey coordinates).
    pub point_of_impact: [f64; 2],
    /// The road besides its μ: grade and friction zones.
    pub road: Road,
    /// The tyre marks surveyed for this vehicle (`docs/trajectory.md`,
    /// "Tyre marks"): measurements of the same trajectory.
    pub marks: Vec<Marks>,
}

/// The road of `[scene]` besides its fitted μ (`docs/trajectory.md`,
/// "Road"): the grade, the friction zones (known μ) and their blend
/// width. Scene coordinates (point of impact, rest positions, zone
/// vertices) are horizontal survey coordinates; the trajectories run in the
/// road plane, reached by the unfolding [`Road::to_plane`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Road {
    /// `[G_X, G_Y]`, rise over run along the ground axes.
    pub grade: [f64; 2],
    /// The zones, in the order they are laid over the road.
    pub zones: Vec<Zone>,
    /// The zones' blend width (m), where not the physics' default.
    pub zone_blend: Option<f64>,
}

impl Road {
    /// The road of a case's `[scene]`.
    pub fn of(scene: &Scene) -> Self {
        Self {
            grade: scene.grade.unwrap_or_default(),
            zones: scene.zones.clone(),
            zone_blend: scene.zone_blend,
        }
    }

    /// The unit vector up the fall line `Ĝ = G/|G|` and the stretch
    /// `k = √(1 + |G|²) = 1/cos α` of a horizontal distance along it, or
    /// `None` on the level.
    fn fall_line(&self) -> Option<([f64; 2], f64)> {
        let [gx, gy] = self.grade;
        let g = gx.hypot(gy);
        (g > 0.0).then(|| ([gx / g, gy / g], g.hypot(1.0)))
    }

    /// Horizontal survey coordinates → road-plane coordinates (m): the
    /// plane `z = G · p` unfolded about the survey's origin,
    /// `q = p + (k − 1)(p · Ĝ) Ĝ`. A horizontal step `s` along the fall line
    /// is `k s` along the plane (the point rises by `|G| s`, and
    /// `√(s² + |G|² s²) = k s`); across it, along the contour line, the
    /// plane is level and nothing changes. The map is linear, so distances
    /// and the point of impact's offsets in the plane do not depend on the
    /// origin chosen.
    pub fn to_plane(&self, p: [f64; 2]) -> [f64; 2] {
        match self.fall_line() {
            None => p,
            Some((u, k)) => {
                let s = (k - 1.0) * (p[0] * u[0] + p[1] * u[1]);
                [p[0] + s * u[0], p[1] + s * u[1]]
            }
        }
    }

    /// Road-plane coordinates → horizontal survey coordinates: the inverse
    /// of [`Road::to_plane`], `p = q + (1/k − 1)(q · Ĝ) Ĝ`, in the scalar
    /// of the simulation (so the Jacobian carries it).
    pub fn to_survey<D: Scalar>(&self, q: [D; 2]) -> [D; 2] {
        match self.fall_line() {
            None => q,
            Some((u, k)) => {
                let s = (q[0] * u[0] + q[1] * u[1]) * (1.0 / k - 1.0);
                [q[0] + s * u[0], q[1] + s * u[1]]
            }
        }
    }

    /// The road of friction `mu` with this grade and these zones (their
    /// vertices mapped into the plane, their μ constants).
    pub fn surface<D: Scalar>(&self, mu: D) -> Result<Surface<D>, TrajectoryError> {
        let mut s = Surface::new(mu)?.with_grade(self.grade)?;
        if let Some(w) = self.zone_blend {
            s = s.with_zone_blend(w)?;
        }
        for z in &self.zones {
            let polygon = z.polygon.iter().map(|p| self.to_plane(*p)).collect();
            s = s.with_zone(polygon, D::from(z.friction))?;
        }
        Ok(s)
    }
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

    /// The CG at separation (m, ground frame, road-plane coordinates):
    /// `O − R(h) r`, O mapped into the road plane ([`Road::to_plane`]) and
    /// the contact point `r` (body frame) in plan view of the vehicle
    /// (`docs/conventions.md`; an instantaneous impulse moves nothing, so
    /// the CG at separation is the CG at impact). On the level the plane's
    /// coordinates are the survey's.
    pub fn start_position(&self, body: &RigidBody, heading: f64) -> [f64; 2] {
        let r = body.contact.unwrap_or_default();
        let g = frame::to_ground(heading, &nalgebra::Vector3::new(r.x, r.y, 0.0));
        let o = self.road.to_plane(self.point_of_impact);
        [o[0] - g.x, o[1] - g.y]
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
        let surface = self.road.surface(mu)?;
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

    /// The rest pose only (real numbers; position in survey coordinates,
    /// [`Road::to_survey`]), or the pose at `FIT_MAX_TIME` where the
    /// vehicle has not stopped by then; NaN where the run fails.
    pub fn pose(&self, body: &RigidBody, h: f64, input: [f64; 4]) -> [f64; 3] {
        match self.trajectory(body, h, input) {
            Ok(t) => {
                let [x, y] = self.road.to_survey([t.rest.x, t.rest.y]);
                [x, y, t.rest.heading]
            }
            _ => [f64::NAN; 3],
        }
    }

    /// The whole trajectory (real numbers, road-plane coordinates) from
    /// `(v'_x, v'_y, ω'_z, μ)`.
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
            let [x, y] = self.road.to_survey([t.rest.x, t.rest.y]);
            pose = [x.re, y.re, t.rest.heading.re];
            jac[0][k] = x.eps;
            jac[1][k] = y.eps;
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
        let mut jac = [
            [(vx * ux + v) / a2, vx * uy / a2, 0.0, -vx * k / mu],
            [vy * ux / a2, (vy * uy + v) / a2, 0.0, -vy * k / mu],
            [w * ux / a2, w * uy / a2, k, -w * k / mu],
        ];
        // Back to survey coordinates: a linear map of the position, applied
        // to its rows of the Jacobian alike.
        let [x, y] = self.road.to_survey([pose[0], pose[1]]);
        let columns: [[f64; 2]; 4] =
            std::array::from_fn(|c| self.road.to_survey([jac[0][c], jac[1][c]]));
        for (c, [dx, dy]) in columns.into_iter().enumerate() {
            jac[0][c] = dx;
            jac[1][c] = dy;
        }
        ([x, y, pose[2]], jac)
    }

    /// Start values from the straight-line run-out formula
    /// (`physics::runout`, `docs/evidence.md`): the post-impact CG velocity
    /// along the line from the CG at separation to the measured rest, of
    /// speed `√(2 μ g d)`, and the yaw rate `Δψ v / d` of a rotation
    /// decaying linearly over the same time, `Δψ` the measured rest heading
    /// less the heading at impact taken within half a turn (or 0 where the
    /// heading at rest is not measured). Returns `[v'_x, v'_y, ω'_z]`.
    pub fn runout_start(&self, body: &RigidBody, h: f64, mu: f64) -> [f64; 3] {
        self.runout_start_turns(body, h, mu, 0)
    }

    /// [`Self::runout_start`] with the rest heading `turns` whole turns
    /// further (counter-clockwise positive).
    pub fn runout_start_turns(&self, body: &RigidBody, h: f64, mu: f64, turns: i32) -> [f64; 3] {
        let p0 = self.start_position(body, h);
        let rest = self.road.to_plane([self.rest.x.value, self.rest.y.value]);
        let (dx, dy) = (rest[0] - p0[0], rest[1] - p0[1]);
        let d = dx.hypot(dy);
        if d <= 0.0 {
            return [0.0; 3];
        }
        let a = mu * crate::physics::runout::G;
        let v = (2.0 * a * d).sqrt();
        let turn = self.rest.heading.map_or(0.0, |m| {
            super::params::wrap(m.value - h) + std::f64::consts::TAU * f64::from(turns)
        });
        [
            v * dx / d,
            v * dy / d,
            // ω = 2Δψ/t with t = 2d/v (docs/evidence.md, Marquard's approximation).
            turn * v / d,
        ]
    }
}

impl RestModel {
    /// The rest pose (position in survey coordinates, [`Road::to_survey`])
    /// and its exact Jacobian over the post-impact state `(v'_x, v'_y, ω'_z)`
    /// alone, μ held: three `Dual64` runs.
    fn pose_and_state_jacobian(
        &self,
        body: &RigidBody,
        p0: [f64; 2],
        h: f64,
        state: [f64; 3],
        mu: f64,
    ) -> Option<([f64; 3], [[f64; 3]; 3])> {
        let mut pose = [0.0; 3];
        // Column k of the Jacobian from the run seeded along input k.
        let mut cols = [[0.0; 3]; 3];
        for (k, col) in cols.iter_mut().enumerate() {
            let d: [Dual64; 3] =
                std::array::from_fn(|j| Dual64::new(state[j], if j == k { 1.0 } else { 0.0 }));
            let t = self.simulate(body, p0, h, d, Dual64::from(mu)).ok()?;
            let [x, y] = self.road.to_survey([t.rest.x, t.rest.y]);
            pose = [x.re, y.re, t.rest.heading.re];
            *col = [x.eps, y.eps, t.rest.heading.eps];
        }
        let jac: [[f64; 3]; 3] = std::array::from_fn(|a| std::array::from_fn(|k| cols[k][a]));
        pose.iter()
            .chain(jac.iter().flatten())
            .all(|v| v.is_finite())
            .then_some((pose, jac))
    }

    /// The post-impact state `[v'_x, v'_y, ω'_z]` whose simulated trajectory
    /// ends nearest the measured rest pose at friction `mu`: this vehicle's
    /// trajectory inverted on its own, before the collision couples the two
    /// (`docs/trajectory.md`, "Starts from the inverted trajectories").
    ///
    /// Levenberg–Marquardt on the residuals of x, y and the heading (each
    /// over its σ, survey and model error in quadrature), the heading target
    /// `turns` whole turns beyond that of [`Self::runout_start`] (within half
    /// a turn of the heading at impact), from the run-out start on the same
    /// turn count, with the exact 3 × 3 Jacobian of three dual runs. Without
    /// a measured heading a weak row holds the yaw rate near the run-out
    /// start's. Returns the best point found, its cost (sum of squared
    /// scaled residuals) and the scaled Jacobian there (rows x, y, heading
    /// over their σ; columns `v'_x, v'_y, ω'_z`), or `None` where not even
    /// the start can be simulated.
    pub fn inverse_start(
        &self,
        body: &RigidBody,
        h: f64,
        mu: f64,
        turns: i32,
    ) -> Option<InverseStart> {
        let p0 = self.start_position(body, h);
        let start = self.runout_start_turns(body, h, mu, turns);
        let r = &self.rest;
        let sp = r.x.sigma.hypot(r.model_sigma_position);
        let sq = r.y.sigma.hypot(r.model_sigma_position);
        let (target_h, sh) = match r.heading {
            Some(m) => (
                h + super::params::wrap(m.value - h) + std::f64::consts::TAU * f64::from(turns),
                m.sigma.hypot(r.model_sigma_heading),
            ),
            None => (f64::NAN, f64::NAN),
        };
        // Without a heading: the yaw rate held within 1 rad/s of the start's.
        let weak = 1.0;
        let residuals = |pose: [f64; 3], s: [f64; 3]| -> [f64; 3] {
            [
                (pose[0] - r.x.value) / sp,
                (pose[1] - r.y.value) / sq,
                if r.heading.is_some() {
                    (pose[2] - target_h) / sh
                } else {
                    (s[2] - start[2]) / weak
                },
            ]
        };
        let cost = |e: [f64; 3]| e.iter().map(|v| v * v).sum::<f64>();
        let jacobian = |jac: [[f64; 3]; 3]| -> [[f64; 3]; 3] {
            let mut j = [
                jac[0].map(|v| v / sp),
                jac[1].map(|v| v / sq),
                [0.0, 0.0, 1.0 / weak],
            ];
            if r.heading.is_some() {
                j[2] = jac[2].map(|v| v / sh);
            }
            j
        };
        let (pose, jac) = self.pose_and_state_jacobian(body, p0, h, start, mu)?;
        let mut x = start;
        let mut e = residuals(pose, x);
        let mut c = cost(e);
        let mut j = jacobian(jac);
        let mut lambda = 1e-3;
        for _ in 0..INVERSE_ITERATIONS {
            if c <= INVERSE_COST {
                break;
            }
            // (JᵀJ + λ diag JᵀJ) δ = −Jᵀe.
            let jm = nalgebra::Matrix3::from_fn(|a, b| j[a][b]);
            let jtj = jm.transpose() * jm;
            let g = jm.transpose() * nalgebra::Vector3::from(e);
            let mut taken = false;
            for _ in 0..12 {
                let mut m = jtj;
                for d in 0..3 {
                    m[(d, d)] += lambda * jtj[(d, d)].max(1e-12);
                }
                let Some(step) = m.lu().solve(&(-g)) else {
                    lambda *= 10.0;
                    continue;
                };
                let trial = [x[0] + step[0], x[1] + step[1], x[2] + step[2]];
                if let Some((pose, jac)) = self.pose_and_state_jacobian(body, p0, h, trial, mu) {
                    let e2 = residuals(pose, trial);
                    let c2 = cost(e2);
                    if c2 < c {
                        let moved = (0..3)
                            .map(|d| step[d].abs() / (1.0 + trial[d].abs()))
                            .fold(0.0, f64::max);
                        x = trial;
                        e = e2;
                        c = c2;
                        j = jacobian(jac);
                        lambda = (lambda / 3.0).max(1e-9);
                        taken = moved > 1e-10;
                        break;
                    }
                }
                lambda *= 4.0;
            }
            if !taken {
                break;
            }
        }
        Some(InverseStart {
            state: x,
            cost: c,
            jacobian: j,
            turns,
        })
    }
}

/// The rest pose and the offsets of every surveyed mark point from the
/// simulated contact path of its wheel, with their exact Jacobians over
/// `(v'_x, v'_y, ω'_z, μ)` (`docs/trajectory.md`, "Tyre marks"): what one
/// set of runs of a vehicle's trajectory predicts.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// The rest pose (x, y in survey coordinates, heading not wrapped).
    pub pose: [f64; 3],
    /// Its Jacobian (rows x, y, heading).
    pub pose_jacobian: [[f64; 4]; 3],
    /// The signed offset (m, positive left of the direction of travel) of
    /// point `p` of mark `j` at `marks[j][p]`.
    pub marks: Vec<Vec<f64>>,
    /// Their Jacobians, in the same order.
    pub mark_jacobian: Vec<Vec<[f64; 4]>>,
}

/// A vehicle's rest pose and mark offsets, values only
/// ([`RestModel::prediction_value`]).
pub type Values = ([f64; 3], Vec<Vec<f64>>);

/// The signed offset of the point `p` from the polyline `path` (m;
/// `docs/trajectory.md`, (T18)–(T20)): the distance to the nearest point of
/// the polyline, positive where `p` lies to the left of the direction of
/// travel of the segment it is nearest to. Where the foot of the
/// perpendicular falls inside a segment `A → B` the offset is
/// `(B − A) × (p − A) / |B − A|` (T18); where the nearest point is a vertex
/// (either end of the path, or the outside of a bend) it is the distance to
/// that vertex with the sign of the cross product (T19), continuous with
/// (T18) where the foot reaches the vertex. The nearest segment is chosen
/// on the real parts; the offset is then evaluated in the scalar `D`, so a
/// `Dual64` path carries its derivative (exact wherever the choice does not
/// change). A path of one point is its own vertex; NaN for an empty one.
pub fn mark_offset<D: Scalar>(path: &[[D; 2]], p: [f64; 2]) -> D {
    let re = |q: &[D; 2]| [q[0].re(), q[1].re()];
    let Some(first) = path.first() else {
        return D::from(f64::NAN);
    };
    // (segment, t clamped, squared distance, direction); the first
    // nearest kept on ties.
    let mut best: Option<(usize, f64, f64, [f64; 2])> = None;
    for k in 0..path.len().saturating_sub(1) {
        let (a, b) = (re(&path[k]), re(&path[k + 1]));
        let d = [b[0] - a[0], b[1] - a[1]];
        let l2 = d[0] * d[0] + d[1] * d[1];
        if l2 <= 0.0 {
            continue;
        }
        let t = (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l2).clamp(0.0, 1.0);
        let e = [p[0] - a[0] - t * d[0], p[1] - a[1] - t * d[1]];
        let dist2 = e[0] * e[0] + e[1] * e[1];
        if best.is_none_or(|(_, _, b2, _)| dist2 < b2) {
            best = Some((k, t, dist2, d));
        }
    }
    let vertex = |q: &[D; 2], d: [f64; 2]| -> D {
        // (T19): |p − V| with the side of the segment's direction.
        let e = [D::from(p[0]) - q[0], D::from(p[1]) - q[1]];
        let dist = (e[0] * e[0] + e[1] * e[1]).sqrt();
        if dist.re() == 0.0 {
            return D::from(0.0);
        }
        let side = d[0] * e[1].re() - d[1] * e[0].re();
        if side < 0.0 { -dist } else { dist }
    };
    match best {
        None => vertex(first, [1.0, 0.0]),
        Some((k, t, _, d)) if t <= 0.0 => vertex(&path[k], d),
        Some((k, t, _, d)) if t >= 1.0 => vertex(&path[k + 1], d),
        Some((k, _, _, _)) => {
            // (T18).
            let (a, b) = (path[k], path[k + 1]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let e = [D::from(p[0]) - a[0], D::from(p[1]) - a[1]];
            (d[0] * e[1] - d[1] * e[0]) / (d[0] * d[0] + d[1] * d[1]).sqrt()
        }
    }
}

impl RestModel {
    /// The contact point (survey coordinates) of the wheel at body-frame
    /// position `r` of a vehicle whose CG is at `xy` (survey coordinates)
    /// with heading `heading`: (T17), `xy + S R(ψ) r`, `S` the linear map
    /// [`Road::to_survey`] (the body frame lies in the road plane).
    pub fn contact<D: Scalar>(&self, xy: [D; 2], heading: D, r: [f64; 2]) -> [D; 2] {
        let (c, s) = (heading.cos(), heading.sin());
        let g = self
            .road
            .to_survey([c * r[0] - s * r[1], s * r[0] + c * r[1]]);
        [xy[0] + g[0], xy[1] + g[1]]
    }

    /// The body-frame positions of the wheels (m): front left, front
    /// right, rear left, rear right (`TrajectoryVehicle::wheel_positions`).
    pub fn wheel_positions(&self) -> [[f64; 2]; 4] {
        let c = &self.chassis;
        let h = 0.5 * c.track;
        let (a, b) = (c.cg_to_front_axle, c.wheelbase - c.cg_to_front_axle);
        [[a, h], [a, -h], [-b, h], [-b, -h]]
    }

    /// The contact path (survey coordinates) of wheel `wheel` over the
    /// poses kept in `t` ([`Options::keep_states`]).
    pub fn wheel_path<D: Scalar>(&self, t: &Trajectory<D>, wheel: usize) -> Vec<[D; 2]> {
        let r = self.wheel_positions()[wheel];
        t.states
            .iter()
            .map(|s| self.contact(self.road.to_survey([s.x, s.y]), s.heading, r))
            .collect()
    }

    /// Every mark point's offset from its wheel's path in `t`.
    fn mark_offsets<D: Scalar>(&self, t: &Trajectory<D>) -> Vec<Vec<D>> {
        let mut paths: [Option<Vec<[D; 2]>>; 4] = Default::default();
        self.marks
            .iter()
            .map(|m| {
                let path = paths[m.wheel].get_or_insert_with(|| self.wheel_path(t, m.wheel));
                m.points.iter().map(|p| mark_offset(path, *p)).collect()
            })
            .collect()
    }

    /// [`fit_options`] keeping every pose where marks are measured.
    fn prediction_options(&self) -> Options {
        Options {
            keep_states: !self.marks.is_empty(),
            ..fit_options()
        }
    }

    /// NaN in the shape of this model's marks.
    fn nan_marks<T: Clone>(&self, nan: T) -> Vec<Vec<T>> {
        self.marks
            .iter()
            .map(|m| vec![nan.clone(); m.points.len()])
            .collect()
    }

    /// The rest pose and the mark offsets with their exact Jacobians over
    /// `(v'_x, v'_y, ω'_z, μ)`: four `Dual64` runs, shared by the rest rows
    /// and the mark rows (the pose is that of
    /// [`Self::pose_and_jacobian`], the same runs). NaN where a run fails.
    pub fn prediction(&self, body: &RigidBody, h: f64, input: [f64; 4]) -> Prediction {
        let p0 = self.start_position(body, h);
        let options = self.prediction_options();
        let failed = || Prediction {
            pose: [f64::NAN; 3],
            pose_jacobian: [[f64::NAN; 4]; 3],
            marks: self.nan_marks(f64::NAN),
            mark_jacobian: self.nan_marks([f64::NAN; 4]),
        };
        let mut out = failed();
        for k in 0..4 {
            let d: [Dual64; 4] =
                std::array::from_fn(|j| Dual64::new(input[j], if j == k { 1.0 } else { 0.0 }));
            let Ok(t) = self.simulate_with(body, p0, h, [d[0], d[1], d[2]], d[3], &options) else {
                // As `pose_and_jacobian`: all NaN where any run fails.
                return failed();
            };
            let [x, y] = self.road.to_survey([t.rest.x, t.rest.y]);
            out.pose = [x.re, y.re, t.rest.heading.re];
            out.pose_jacobian[0][k] = x.eps;
            out.pose_jacobian[1][k] = y.eps;
            out.pose_jacobian[2][k] = t.rest.heading.eps;
            for (j, offsets) in self.mark_offsets(&t).into_iter().enumerate() {
                for (q, o) in offsets.into_iter().enumerate() {
                    out.marks[j][q] = o.re;
                    out.mark_jacobian[j][q][k] = o.eps;
                }
            }
        }
        out
    }

    /// The values alone of [`Self::prediction`]: one real run (the rest
    /// pose is [`Self::pose`]'s). NaN where the run fails.
    pub fn prediction_value(&self, body: &RigidBody, h: f64, input: [f64; 4]) -> Values {
        let p0 = self.start_position(body, h);
        let run = self.simulate_with(
            body,
            p0,
            h,
            [input[0], input[1], input[2]],
            input[3],
            &self.prediction_options(),
        );
        match run {
            Ok(t) => {
                let [x, y] = self.road.to_survey([t.rest.x, t.rest.y]);
                ([x, y, t.rest.heading], self.mark_offsets(&t))
            }
            Err(_) => ([f64::NAN; 3], self.nan_marks(f64::NAN)),
        }
    }

    /// The straight-line stand-in of [`Self::prediction`], for the global
    /// scan: the rest pose of [`Self::straight_line`] and, for the marks,
    /// each wheel's path taken as the one segment from its contact point at
    /// separation to that at the stand-in's rest pose. A mark along a
    /// curved path is only roughly matched by it; the stand-in ranks the
    /// scan's grid, the local search and the answer use the trajectories.
    /// Its Jacobian carries that of the stand-in's pose through (T17) and
    /// (T18)–(T19) (one `Dual64` evaluation per input, no simulation).
    pub fn stand_in_prediction(&self, body: &RigidBody, h: f64, input: [f64; 4]) -> Prediction {
        let (pose, jac) = self.straight_line(body, h, input);
        let mut out = Prediction {
            pose,
            pose_jacobian: jac,
            marks: self.nan_marks(f64::NAN),
            mark_jacobian: self.nan_marks([f64::NAN; 4]),
        };
        if self.marks.is_empty() {
            return out;
        }
        let p0 = self.road.to_survey(self.start_position(body, h));
        let wheels = self.wheel_positions();
        let columns: [[f64; 3]; 4] = std::array::from_fn(|k| std::array::from_fn(|a| jac[a][k]));
        for (k, col) in columns.iter().enumerate() {
            let end: [Dual64; 3] = std::array::from_fn(|a| Dual64::new(pose[a], col[a]));
            let start = [Dual64::from(p0[0]), Dual64::from(p0[1])];
            for (j, m) in self.marks.iter().enumerate() {
                let r = wheels[m.wheel];
                let path = [
                    self.contact(start, Dual64::from(h), r),
                    self.contact([end[0], end[1]], end[2], r),
                ];
                for (q, p) in m.points.iter().enumerate() {
                    let o = mark_offset(&path, *p);
                    out.marks[j][q] = o.re;
                    out.mark_jacobian[j][q][k] = o.eps;
                }
            }
        }
        out
    }
}

/// [`RestModel::inverse_start`]'s answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseStart {
    /// Post-impact `[v'_x, v'_y, ω'_z]` (m/s, m/s, rad/s; ground frame).
    pub state: [f64; 3],
    /// Sum of the squared scaled residuals of the rest pose there.
    pub cost: f64,
    /// The scaled Jacobian of the rest pose over the state there.
    pub jacobian: [[f64; 3]; 3],
    /// The turn count it was fitted on.
    pub turns: i32,
}

/// Levenberg–Marquardt iterations of [`RestModel::inverse_start`].
const INVERSE_ITERATIONS: usize = 30;
/// [`RestModel::inverse_start`] stops below this cost (a thousandth of a σ
/// per row): it places a start, the fit does the rest.
const INVERSE_COST: f64 = 1e-6;

/// A trajectory model for forward use on a level road without zones (no
/// measurement: the rest in it is a placeholder that only
/// [`RestModel::runout_start`] reads); set [`RestModel::road`] for the
/// scene's grade and zones.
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
        road: Road::default(),
        marks: Vec::new(),
    }
}
