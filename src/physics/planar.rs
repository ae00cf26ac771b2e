//! Planar impact mechanics (Brach): two rigid bodies with three degrees of
//! freedom each (plan-view CG velocity, yaw rate), an impulse `S = S_n n + S_t t`
//! at the impact centre C, the restitution `e = −w_n'/w_n` at C and the impulse
//! ratio `μ = S_t/S_n`, usually stated as a fraction of its critical value μ₀.
//!
//! Sources: R. M. Brach, *Mechanical Impact Dynamics: Rigid Body Collisions*
//! (Wiley, 1991); R. M. Brach & R. M. Brach, *Vehicle Accident Analysis and
//! Reconstruction Methods* (SAE, 2nd ed. 2011), planar impact mechanics. The
//! equations are derived in `docs/planar.md` (numbers (P1)–(P14) below refer to
//! it) in precrash's signs (`docs/conventions.md`): `n` from vehicle 1 into
//! vehicle 2, `t = b × n` (n turned 90° counter-clockwise), `b` up, `S` on
//! vehicle 2 and `−S` on vehicle 1, yaw counter-clockwise positive.
//!
//! All vectors here are plan-view components on `(n, t)`.

use nalgebra::{Matrix2, Vector2, Vector3};

use super::frame::{self, CollisionFrame};
use super::rigid3d::impulse_sign;
use super::vehicle::{Motion, RigidBody};

/// Why a planar quantity is undefined.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanarError {
    /// A mass or yaw inertia is not positive and finite, or a vector is not
    /// finite; the vehicle's index (0 for vehicle 1).
    #[error(
        "vehicle {}: mass, yaw inertia, contact point and velocities must be finite, mass and inertia positive",
        .0 + 1
    )]
    InvalidBody(usize),
    /// The vehicles do not approach at C: `w_n ≥ 0`, no compression, no `e`.
    #[error(
        "the vehicles are not approaching at the impact centre (normal relative velocity {0:.3} m/s ≥ 0)"
    )]
    NotApproaching(f64),
    /// The impulse ratio gives no separating normal impulse (`K_nn + μ K_nt ≤ 0`, (P6)).
    #[error("impulse ratio {0:.3}: the normal impulse it needs is not positive")]
    NotCompressive(f64),
    /// `S_n ≤ 0`: the impulse ratio `S_t/S_n` is undefined.
    #[error("normal impulse {0:.3} N·s ≤ 0: the impulse ratio is undefined")]
    NoNormalImpulse(f64),
    /// Sticking at C needs a normal impulse ≤ 0 (`K_tt(1+e) − K_nt r ≤ 0`, (P8)):
    /// μ₀ is infinite or of the wrong sign.
    #[error(
        "restitution {0:.3}: sticking at the impact centre needs a normal impulse ≤ 0, so μ₀ is undefined"
    )]
    NoCriticalRatio(f64),
    /// The direction of the slip that friction opposes (P11) reverses at
    /// restitution `e_switch` inside `[e_min, e_max]`: the feasible set is the
    /// union of two convex pieces; ask for `[e_min, e_switch]` and
    /// `[e_switch, e_max]` separately.
    #[error(
        "the frictionless slip at the impact centre reverses at e = {e_switch:.4}, inside the restitution bounds"
    )]
    SlipReversesWithin {
        /// The restitution at which the frictionless slip is zero.
        e_switch: f64,
    },
    /// `e_min > e_max`, or a bound is not finite or below −1.
    #[error("restitution bounds [{0}, {1}] are not an interval within [−1, ∞)")]
    BadBounds(f64, f64),
    /// A restitution, impulse ratio, friction cap or impulse is not finite.
    #[error("a restitution, impulse ratio, friction or impulse is not finite")]
    NotFinite,
}

/// One vehicle's plan-view mass properties and the impact centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarBody {
    /// Mass m_i (kg); unused for a fixed object.
    pub mass: f64,
    /// Yaw moment of inertia I_i = m_i k_i² about the CG (kg·m²); unused for
    /// a fixed object.
    pub yaw_inertia: f64,
    /// Impact centre C relative to the CG, components `(r_n, r_t)` on `(n, t)`
    /// (m); zero for a fixed object (its motion is zero at every point).
    pub contact: Vector2<f64>,
    /// An immovable partner (`docs/conventions.md`, "Fixed objects"): the
    /// limit m, I → ∞, taken in the formulas through [`Self::inverse_mass`]
    /// and [`Self::inverse_yaw_inertia`], never as an infinite number.
    pub fixed: bool,
}

impl PlanarBody {
    /// A vehicle of mass `mass`, yaw inertia `yaw_inertia` and impact centre
    /// `contact` = `(r_n, r_t)`.
    pub fn vehicle(mass: f64, yaw_inertia: f64, contact: Vector2<f64>) -> Self {
        Self {
            mass,
            yaw_inertia,
            contact,
            fixed: false,
        }
    }

    /// A fixed object: no mass, inertia or impact-centre offset to give.
    pub fn fixed() -> Self {
        Self {
            mass: 0.0,
            yaw_inertia: 0.0,
            contact: Vector2::zeros(),
            fixed: true,
        }
    }

    /// `1/m` (1/kg); 0 for a fixed object.
    pub fn inverse_mass(&self) -> f64 {
        if self.fixed { 0.0 } else { 1.0 / self.mass }
    }

    /// `1/I` (1/(kg·m²)); 0 for a fixed object.
    pub fn inverse_yaw_inertia(&self) -> f64 {
        if self.fixed {
            0.0
        } else {
            1.0 / self.yaw_inertia
        }
    }
}

/// One vehicle's plan-view motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarState {
    /// CG velocity, components on `(n, t)` (m/s).
    pub velocity: Vector2<f64>,
    /// Yaw rate Ω, counter-clockwise seen from above (rad/s).
    pub yaw_rate: f64,
}

/// The impulse and the post-impact states of an impact law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarOutcome {
    /// Impulse on vehicle 2, `(S_n, S_t)` (N·s).
    pub impulse: Vector2<f64>,
    /// Post-impact states of vehicles 1 and 2.
    pub after: [PlanarState; 2],
}

/// What an impulse implies, given the pre-impact state (inverse map, (P9)).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Coefficients {
    /// Restitution at C, `e = −w_n'/w_n`.
    pub restitution: f64,
    /// Impulse ratio `μ = S_t/S_n`.
    pub impulse_ratio: f64,
    /// μ₀ at this restitution; `None` where undefined ([`PlanarError::NoCriticalRatio`]).
    pub critical_ratio: Option<f64>,
    /// μ/μ₀; `None` where μ₀ is undefined or zero (no slip left to oppose).
    pub ratio_of_critical: Option<f64>,
}

/// One linear inequality `a · (S_n, S_t) ≤ b`, and the same row with the
/// pre-impact relative velocity w at C as unknowns too:
/// `a · S + c · w ≤ 0`, `b = −c · w` (w is linear in the pre-impact
/// velocities, so with unknown speeds the row is linear in (speeds, S) jointly).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearRow {
    /// Coefficients on `(S_n, S_t)`.
    pub a: Vector2<f64>,
    /// Right-hand side at this pre-impact state, in the units of `a · S`: m/s
    /// for the restitution and slip rows, N·s for the sign rows.
    pub b: f64,
    /// Coefficients `c` on `(w_n, w_t)`: `b = −c · w`.
    pub c: Vector2<f64>,
}

impl LinearRow {
    /// `a · s − b`: ≤ 0 where the row holds.
    pub fn violation(&self, s: &Vector2<f64>) -> f64 {
        self.a.dot(s) - self.b
    }
}

/// The constraints `e_min ≤ e ≤ e_max`, `0 ≤ μ/μ₀ ≤ 1` and `S_n ≥ 0` as linear
/// rows in `(S_n, S_t)` for a known pre-impact state ((P10)–(P12)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstraintRows {
    /// `e ≥ e_min`: `−K_n·S ≤ −(1 + e_min)|w_n|`.
    pub restitution_min: LinearRow,
    /// `e ≤ e_max`: `K_n·S ≤ (1 + e_max)|w_n|`.
    pub restitution_max: LinearRow,
    /// `μ/μ₀ ≥ 0`, friction opposes the slip: `−σ S_t ≤ 0`.
    pub friction_opposes: LinearRow,
    /// `μ/μ₀ ≤ 1`, the slip is not reversed: `σ K_t·S ≤ −σ w_t`.
    pub slip_not_reversed: LinearRow,
    /// `S_n ≥ 0`: `−S_n ≤ 0`.
    pub compression: LinearRow,
    /// σ is right for the pre-impact state: `σ w_t⁰(e) ≤ 0` at `e_min` and
    /// `e_max` (P11), rows in w alone (`a = 0`). With w unknown, these two keep
    /// the other rows valid: (speeds, S) then solve one convex problem per σ.
    pub slip_side: [LinearRow; 2],
    /// σ = ±1, the sign of the tangential impulse that opposes the slip (P11);
    /// +1 where there is no slip at any e in the bounds (the rows then force
    /// `S_t = 0`).
    pub sigma: f64,
}

impl ConstraintRows {
    /// The five rows on S in the order of the fields (`slip_side`, rows on w
    /// alone, apart).
    pub fn rows(&self) -> [LinearRow; 5] {
        [
            self.restitution_min,
            self.restitution_max,
            self.friction_opposes,
            self.slip_not_reversed,
            self.compression,
        ]
    }
}

/// Two vehicles in the plane just before the impact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarImpact {
    /// Vehicles 1 and 2.
    pub bodies: [PlanarBody; 2],
    /// Pre-impact states of vehicles 1 and 2.
    pub before: [PlanarState; 2],
}

/// The plan-view compliance K (P4) of two bodies at their impact centres:
/// `K = Σ_i [[1/m_i + r_it²/I_i, −r_in r_it/I_i], [−r_in r_it/I_i, 1/m_i +
/// r_in²/I_i]]`, a fixed object's terms zero (the limit 1/m, 1/I → 0).
pub fn compliance(bodies: &[PlanarBody; 2]) -> Matrix2<f64> {
    bodies.iter().fold(Matrix2::zeros(), |k, b| {
        let (rn, rt) = (b.contact.x, b.contact.y);
        let (im, ii) = (b.inverse_mass(), b.inverse_yaw_inertia());
        k + Matrix2::new(
            im + rt * rt * ii,
            -rn * rt * ii,
            -rn * rt * ii,
            im + rn * rn * ii,
        )
    })
}

fn finite2(v: &Vector2<f64>) -> bool {
    v.x.is_finite() && v.y.is_finite()
}

impl PlanarImpact {
    /// The impact, after checking that masses and inertias are positive and
    /// every value finite.
    pub fn new(bodies: [PlanarBody; 2], before: [PlanarState; 2]) -> Result<Self, PlanarError> {
        for i in 0..2 {
            let (b, s) = (&bodies[i], &before[i]);
            let ok = if b.fixed {
                // At rest at every point: nothing else to check.
                s.velocity == Vector2::zeros() && s.yaw_rate == 0.0
            } else {
                b.mass.is_finite()
                    && b.mass > 0.0
                    && b.yaw_inertia.is_finite()
                    && b.yaw_inertia > 0.0
                    && finite2(&b.contact)
                    && finite2(&s.velocity)
                    && s.yaw_rate.is_finite()
            };
            if !ok {
                return Err(PlanarError::InvalidBody(i));
            }
        }
        if bodies[0].fixed && bodies[1].fixed {
            return Err(PlanarError::InvalidBody(1));
        }
        Ok(Self { bodies, before })
    }

    /// The plan view of precrash's 3-D description: yaw inertia `inertia.z`,
    /// contact point turned into the ground by the heading and projected on
    /// `(n, t)` (its height drops out of every yaw moment), CG velocity on
    /// `(n, t)`, yaw rate `ω_z` (level vehicles, `docs/conventions.md`).
    /// Roll and pitch rates are left out of the plan view (they are zero before
    /// the impact, `docs/conventions.md`). `None` where a contact point or an
    /// angular velocity is unknown. A fixed object becomes
    /// [`PlanarBody::fixed`] at rest.
    pub fn from_rigid(
        bodies: &[RigidBody; 2],
        before: &[Motion; 2],
        frame: &CollisionFrame,
    ) -> Option<Result<Self, PlanarError>> {
        let mut pb = [PlanarBody::fixed(); 2];
        let mut ps = [PlanarState {
            velocity: Vector2::zeros(),
            yaw_rate: 0.0,
        }; 2];
        for i in 0..2 {
            if bodies[i].fixed {
                pb[i] = PlanarBody::fixed();
                continue;
            }
            let r = frame.to_ntb(&frame::to_ground(before[i].heading, &bodies[i].contact?));
            let v = frame.to_ntb(&before[i].velocity);
            pb[i] =
                PlanarBody::vehicle(bodies[i].mass, bodies[i].inertia.z, Vector2::new(r.x, r.y));
            ps[i] = PlanarState {
                velocity: Vector2::new(v.x, v.y),
                yaw_rate: before[i].angular_velocity?.z,
            };
        }
        Some(Self::new(pb, ps))
    }

    /// Plan-view states back in precrash's 3-D description: the ground-frame
    /// CG velocity from its `(n, t)` components, the yaw rate as `ω_z`; the
    /// heading, vertical velocity, roll and pitch rates are those of `before`:
    /// the planar model does not predict them (`rigid3d` would turn the
    /// vehicles in roll and pitch about a contact point above or below the CG).
    /// The inverse of
    /// [`PlanarImpact::from_rigid`] for the states.
    pub fn to_rigid(
        states: &[PlanarState; 2],
        before: &[Motion; 2],
        frame: &CollisionFrame,
    ) -> [Motion; 2] {
        [0, 1].map(|i| {
            let (s, b) = (&states[i], &before[i]);
            let v = frame.to_ground(&Vector3::new(s.velocity.x, s.velocity.y, 0.0));
            Motion {
                heading: b.heading,
                velocity: Vector3::new(v.x, v.y, b.velocity.z),
                angular_velocity: b
                    .angular_velocity
                    .map(|w| Vector3::new(w.x, w.y, s.yaw_rate)),
            }
        })
    }

    /// Velocity of vehicle `i`'s material point at C, `u = v + Ω ẑ × r =
    /// (v_n − Ω r_t, v_t + Ω r_n)` (P1).
    pub fn point_velocity(&self, i: usize, state: &PlanarState) -> Vector2<f64> {
        let r = self.bodies[i].contact;
        state.velocity + state.yaw_rate * Vector2::new(-r.y, r.x)
    }

    /// Relative velocity at C, `w = u_2 − u_1 = (w_n, w_t)` (P2), of the given states.
    pub fn relative_velocity(&self, states: &[PlanarState; 2]) -> Vector2<f64> {
        self.point_velocity(1, &states[1]) - self.point_velocity(0, &states[0])
    }

    /// Relative velocity at C before the impact; `w_n < 0` while approaching.
    pub fn approach(&self) -> Vector2<f64> {
        self.relative_velocity(&self.before)
    }

    /// The plan-view compliance K (P4): `w' = w + K S` (P5), symmetric positive
    /// definite, `K = Σ_i [[1/m_i + r_it²/I_i, −r_in r_it/I_i],
    /// [−r_in r_it/I_i, 1/m_i + r_in²/I_i]]`; a fixed object's terms are
    /// zero (the limit 1/m, 1/I → 0), so K is the vehicle's own.
    pub fn compliance(&self) -> Matrix2<f64> {
        compliance(&self.bodies)
    }

    /// Post-impact states under the impulse `s = (S_n, S_t)` on vehicle 2 (P3):
    /// `v_i' = v_i + s_i S/m_i`, `Ω_i' = Ω_i + s_i (r_in S_t − r_it S_n)/I_i`,
    /// `s_1 = −1`, `s_2 = +1`.
    pub fn apply(&self, s: &Vector2<f64>) -> [PlanarState; 2] {
        [0, 1].map(|i| {
            let b = &self.bodies[i];
            let si = impulse_sign(i);
            let moment = b.contact.x * s.y - b.contact.y * s.x;
            PlanarState {
                velocity: self.before[i].velocity + s * (si * b.inverse_mass()),
                yaw_rate: self.before[i].yaw_rate + si * moment * b.inverse_yaw_inertia(),
            }
        })
    }

    fn finite(values: &[f64]) -> Result<(), PlanarError> {
        if values.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(PlanarError::NotFinite)
        }
    }

    fn approaching(&self) -> Result<Vector2<f64>, PlanarError> {
        let w = self.approach();
        if w.x < 0.0 {
            Ok(w)
        } else {
            Err(PlanarError::NotApproaching(w.x))
        }
    }

    /// The impulse of Brach's law (P6): `S_n = −(1 + e) w_n / (K_nn + μ K_nt)`,
    /// `S_t = μ S_n`.
    pub fn impulse(&self, e: f64, mu: f64) -> Result<Vector2<f64>, PlanarError> {
        Self::finite(&[e, mu])?;
        let w = self.approaching()?;
        let k = self.compliance();
        let d = k[(0, 0)] + mu * k[(0, 1)];
        if d.is_nan() || d <= 0.0 {
            return Err(PlanarError::NotCompressive(mu));
        }
        let sn = -(1.0 + e) * w.x / d;
        Ok(Vector2::new(sn, mu * sn))
    }

    /// The forward law: the impulse for restitution `e` at C and impulse ratio
    /// `μ = S_t/S_n` (P6), and the post-impact states (P3).
    pub fn forward(&self, e: f64, mu: f64) -> Result<PlanarOutcome, PlanarError> {
        let impulse = self.impulse(e, mu)?;
        Ok(PlanarOutcome {
            impulse,
            after: self.apply(&impulse),
        })
    }

    /// The forward law with μ stated as a fraction of its critical value,
    /// `μ = fraction · μ₀(e)` ("100 % of critical": `fraction = 1`).
    pub fn forward_of_critical(&self, e: f64, fraction: f64) -> Result<PlanarOutcome, PlanarError> {
        self.forward(e, fraction * self.critical_ratio(e)?)
    }

    /// The sticking impulse (P7): `S* = K⁻¹ (−(1 + e) w_n, −w_t)`, the impulse
    /// with restitution `e` whose relative tangential velocity at C ends at zero.
    pub fn sticking_impulse(&self, e: f64) -> Result<Vector2<f64>, PlanarError> {
        Self::finite(&[e])?;
        let w = self.approaching()?;
        let k = self.compliance();
        let det = k.determinant();
        let b = Vector2::new(-(1.0 + e) * w.x, -w.y);
        Ok(Vector2::new(
            (k[(1, 1)] * b.x - k[(0, 1)] * b.y) / det,
            (k[(0, 0)] * b.y - k[(1, 0)] * b.x) / det,
        ))
    }

    /// μ₀, the critical impulse ratio (P8): with `r = w_t/w_n`,
    /// `μ₀ = (K_nn r − K_nt (1 + e)) / (K_tt (1 + e) − K_nt r)`.
    /// Err where the vehicles do not approach or the denominator (the sign of
    /// the sticking normal impulse) is not positive. μ₀ = 0 where a frictionless
    /// impact leaves no slip at C (in a central impact, `K_nt = 0`: `w_t = 0`).
    pub fn critical_ratio(&self, e: f64) -> Result<f64, PlanarError> {
        Self::finite(&[e])?;
        let w = self.approaching()?;
        let k = self.compliance();
        let r = w.y / w.x;
        let den = k[(1, 1)] * (1.0 + e) - k[(0, 1)] * r;
        if den.is_nan() || den <= 0.0 {
            return Err(PlanarError::NoCriticalRatio(e));
        }
        Ok((k[(0, 0)] * r - k[(0, 1)] * (1.0 + e)) / den)
    }

    /// The inverse map (P9): restitution, impulse ratio, μ₀ and μ/μ₀ implied by
    /// the impulse `s = (S_n, S_t)` on vehicle 2.
    pub fn coefficients(&self, s: &Vector2<f64>) -> Result<Coefficients, PlanarError> {
        Self::finite(&[s.x, s.y])?;
        let w = self.approaching()?;
        if s.x.is_nan() || s.x <= 0.0 {
            return Err(PlanarError::NoNormalImpulse(s.x));
        }
        let w_after = w + self.compliance() * s;
        let restitution = -w_after.x / w.x;
        let impulse_ratio = s.y / s.x;
        let critical_ratio = self.critical_ratio(restitution).ok();
        let ratio_of_critical = critical_ratio
            .filter(|m0| *m0 != 0.0)
            .map(|m0| impulse_ratio / m0);
        Ok(Coefficients {
            restitution,
            impulse_ratio,
            critical_ratio,
            ratio_of_critical,
        })
    }

    /// μ/μ₀ of the impulse `s`; `None` where it is undefined (see [`Coefficients`]).
    pub fn impulse_ratio_of_critical(&self, s: &Vector2<f64>) -> Option<f64> {
        self.coefficients(s).ok()?.ratio_of_critical
    }

    /// Relative tangential velocity at C after a frictionless impact (`S_t = 0`)
    /// of restitution `e`: `w_t + K_tn (1 + e)|w_n|/K_nn` (P11). Friction
    /// opposes this slip.
    pub fn frictionless_slip(&self, e: f64) -> Result<f64, PlanarError> {
        Self::finite(&[e])?;
        let w = self.approaching()?;
        let k = self.compliance();
        Ok(w.y + k[(1, 0)] * (1.0 + e) * (-w.x) / k[(0, 0)])
    }

    /// The constraints `e_min ≤ e ≤ e_max`, `0 ≤ μ/μ₀ ≤ 1` (friction opposes
    /// the slip, never drives or reverses it) and `S_n ≥ 0` as linear rows in
    /// `(S_n, S_t)` ((P10)–(P12)). They are linear because, for a known
    /// pre-impact state, `e` is affine in S, and on each line of constant `e`
    /// the impulses with `0 ≤ μ/μ₀ ≤ 1` are the segment between the line
    /// `S_t = 0` and the sticking line `w_t + K_t·S = 0`, both fixed. Err
    /// [`PlanarError::SlipReversesWithin`] where the side (σ) changes inside
    /// the bounds; each sub-interval is then linear on its own.
    pub fn constraint_rows(&self, e_min: f64, e_max: f64) -> Result<ConstraintRows, PlanarError> {
        if !(e_min.is_finite() && e_max.is_finite() && e_min <= e_max && e_min >= -1.0) {
            return Err(PlanarError::BadBounds(e_min, e_max));
        }
        let w = self.approaching()?;
        let k = self.compliance();
        let (mut lo, mut hi) = (
            self.frictionless_slip(e_min)?,
            self.frictionless_slip(e_max)?,
        );
        // Round-off zero: a slip within 1e-12 of its terms' size is no slip,
        // so that bounds ending at e_switch are one-signed.
        let eps = 1e-12 * (w.y.abs() + k[(1, 0)].abs() * (1.0 + e_max) * (-w.x) / k[(0, 0)]);
        for x in [&mut lo, &mut hi] {
            if x.abs() <= eps {
                *x = 0.0;
            }
        }
        // σ = −sign(frictionless slip); a zero at one end leaves the other's sign.
        let sigma = if lo * hi < 0.0 {
            // Affine in e: zero at e_switch.
            let e_switch = e_min + (e_max - e_min) * lo / (lo - hi);
            return Err(PlanarError::SlipReversesWithin { e_switch });
        } else if lo + hi > 0.0 {
            -1.0
        } else {
            1.0
        };
        let row = |a: Vector2<f64>, c: Vector2<f64>| LinearRow {
            a,
            b: -c.dot(&w),
            c,
        };
        let kn = Vector2::new(k[(0, 0)], k[(0, 1)]);
        let kt = Vector2::new(k[(1, 0)], k[(1, 1)]);
        Ok(ConstraintRows {
            restitution_min: row(-kn, Vector2::new(-(1.0 + e_min), 0.0)),
            restitution_max: row(kn, Vector2::new(1.0 + e_max, 0.0)),
            friction_opposes: row(Vector2::new(0.0, -sigma), Vector2::zeros()),
            slip_not_reversed: row(kt * sigma, Vector2::new(0.0, sigma)),
            compression: row(Vector2::new(-1.0, 0.0), Vector2::zeros()),
            slip_side: [e_min, e_max].map(|e| {
                row(
                    Vector2::zeros(),
                    Vector2::new(-k[(1, 0)] * (1.0 + e) / k[(0, 0)], 1.0) * sigma,
                )
            }),
            sigma,
        })
    }

    /// Kinetic energy (translational + yaw) of both vehicles in the given
    /// states (J); a fixed object has none (it never moves).
    pub fn kinetic_energy(&self, states: &[PlanarState; 2]) -> f64 {
        (0..2)
            .filter(|&i| !self.bodies[i].fixed)
            .map(|i| {
                let (b, s) = (&self.bodies[i], &states[i]);
                0.5 * b.mass * s.velocity.norm_squared()
                    + 0.5 * b.yaw_inertia * s.yaw_rate * s.yaw_rate
            })
            .sum()
    }

    /// Energy lost to the impulse `s` (J), before minus after (P13):
    /// `T_L = −S·(w + w')/2 = −S·w − ½ Sᵀ K S`. Negative means energy gained
    /// (Kane's paradox, `docs/planar.md`).
    pub fn energy_loss(&self, s: &Vector2<f64>) -> f64 {
        let w = self.approach();
        -s.dot(&w) - 0.5 * s.dot(&(self.compliance() * s))
    }

    /// The Carpenter–Welcher law of the open pycrash tool (P14), which is also
    /// the planar form of the Kudlich–Slibar law of PC-Crash with `k = e`:
    /// `S = (1 + e) K⁻¹(−w)`, both components of the impulse that stops all
    /// relative motion at C scaled by (1 + e); with a friction cap `friction`,
    /// where `|S_t/S_n|` exceeds it, sliding: Brach's (P6) with
    /// `μ = ±friction`, the sign of the uncapped `S_t`.
    pub fn carpenter_welcher(
        &self,
        e: f64,
        friction: Option<f64>,
    ) -> Result<Vector2<f64>, PlanarError> {
        Self::finite(&[e, friction.unwrap_or(0.0)])?;
        let stop = self.sticking_impulse(0.0)?;
        let s = stop * (1.0 + e);
        match friction {
            Some(f) if (s.y / s.x).abs() > f => self.impulse(e, f.copysign(s.y)),
            _ => Ok(s),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn sample() -> PlanarImpact {
        PlanarImpact::new(
            [
                PlanarBody::vehicle(1500.0, 2500.0, Vector2::new(1.2, 0.6)),
                PlanarBody::vehicle(1200.0, 1800.0, Vector2::new(-0.4, -0.9)),
            ],
            [
                PlanarState {
                    velocity: Vector2::new(15.0, 2.0),
                    yaw_rate: 0.1,
                },
                PlanarState {
                    velocity: Vector2::new(-3.0, 4.0),
                    yaw_rate: -0.2,
                },
            ],
        )
        .unwrap()
    }

    #[test]
    fn compliance_predicts_the_change_of_relative_velocity() {
        let p = sample();
        let s = Vector2::new(9000.0, -2500.0);
        let dw = p.relative_velocity(&p.apply(&s)) - p.approach();
        assert_relative_eq!(dw, p.compliance() * s, max_relative = 1e-12);
        let k = p.compliance();
        assert_eq!(k[(0, 1)], k[(1, 0)]);
        assert!(k.determinant() > 0.0 && k[(0, 0)] > 0.0);
    }

    #[test]
    fn forward_restitution_and_ratio() {
        let p = sample();
        let o = p.forward(0.3, -0.2).unwrap();
        let w = p.approach();
        let w1 = p.relative_velocity(&o.after);
        assert_relative_eq!(w1.x, -0.3 * w.x, max_relative = 1e-12);
        assert_relative_eq!(o.impulse.y / o.impulse.x, -0.2, max_relative = 1e-12);
    }

    #[test]
    fn critical_ratio_sticks() {
        let p = sample();
        let o = p.forward_of_critical(0.2, 1.0).unwrap();
        let w1 = p.relative_velocity(&o.after);
        assert!(w1.y.abs() < 1e-12 * p.approach().norm(), "{w1}");
        assert_relative_eq!(
            o.impulse,
            p.sticking_impulse(0.2).unwrap(),
            max_relative = 1e-12
        );
    }

    #[test]
    fn degenerate_cases_are_errors() {
        let mut p = sample();
        p.before[0].velocity.x = -20.0;
        assert!(matches!(
            p.forward(0.1, 0.0),
            Err(PlanarError::NotApproaching(_))
        ));
        assert!(matches!(
            p.critical_ratio(0.1),
            Err(PlanarError::NotApproaching(_))
        ));
        let q = sample();
        assert!(matches!(
            q.coefficients(&Vector2::new(0.0, 10.0)),
            Err(PlanarError::NoNormalImpulse(_))
        ));
        assert_eq!(q.forward(f64::NAN, 0.0), Err(PlanarError::NotFinite));
        assert_eq!(q.critical_ratio(f64::INFINITY), Err(PlanarError::NotFinite));
        assert_eq!(
            q.coefficients(&Vector2::new(1.0, f64::NAN)),
            Err(PlanarError::NotFinite)
        );
        assert_eq!(
            q.carpenter_welcher(0.1, Some(f64::NAN)),
            Err(PlanarError::NotFinite)
        );
        let mut bad = q.bodies;
        bad[1].mass = 0.0;
        assert_eq!(
            PlanarImpact::new(bad, q.before),
            Err(PlanarError::InvalidBody(1))
        );
    }

    #[test]
    fn plan_view_of_rigid3d() {
        use crate::physics::rigid3d;
        let bodies = [
            RigidBody::vehicle(
                1500.0,
                Vector3::new(500.0, 2200.0, 2500.0),
                Some(Vector3::new(2.0, 0.5, 0.3)),
            ),
            RigidBody::vehicle(
                1100.0,
                Vector3::new(400.0, 1600.0, 1700.0),
                Some(Vector3::new(-0.3, 0.8, 0.4)),
            ),
        ];
        let before = [
            Motion::translating(14.0, 0.4),
            Motion::translating(9.0, 2.2),
        ];
        let frame = CollisionFrame::new(0.9);
        let p = PlanarImpact::from_rigid(&bodies, &before, &frame)
            .unwrap()
            .unwrap();
        let s = Vector2::new(8000.0, 1500.0);
        let after3 = rigid3d::Collision {
            bodies,
            before,
            frame,
            impulse: crate::physics::Impulse {
                ntb: Vector3::new(s.x, s.y, 0.0),
            },
        }
        .after();
        let after2 = p.apply(&s);
        for i in 0..2 {
            let v = frame.to_ntb(&after3[i].velocity);
            assert_relative_eq!(
                after2[i].velocity,
                Vector2::new(v.x, v.y),
                max_relative = 1e-12
            );
            assert_relative_eq!(
                after2[i].yaw_rate,
                after3[i].angular_velocity.unwrap().z,
                max_relative = 1e-12
            );
        }
        let back = PlanarImpact::to_rigid(&after2, &before, &frame);
        for i in 0..2 {
            assert_relative_eq!(back[i].velocity, after3[i].velocity, max_relative = 1e-12);
            assert_relative_eq!(
                back[i].angular_velocity.unwrap().z,
                after3[i].angular_velocity.unwrap().z,
                max_relative = 1e-12
            );
        }
        let wn =
            crate::physics::vehicle::closing_normal_velocity(&bodies, &before, &frame).unwrap();
        assert_relative_eq!(p.approach().x, wn, max_relative = 1e-12);
    }
}
