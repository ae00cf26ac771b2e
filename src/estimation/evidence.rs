//! The evidence that is not affine in the inner block, as exact functions of
//! quantities that are (`docs/inverse.md`, "Evidence").
//!
//! For fixed outer parameters the post-impact CG velocities, the post-impact
//! angular velocities, the pre-impact velocities, the run-out decelerations
//! and the normal velocities at O are affine in the inner block (speeds, |S|,
//! decelerations). The run-out distance `d = v²/(2a)`, the rotation to rest
//! `Δψ = ω v/(2a)` (`docs/evidence.md`), the departure direction
//! `atan2(v_y, v_x)`, the dissipated energy (quadratic) and the restitution
//! `−w'/w` are closed-form functions of them, so their values and exact
//! gradients follow from [`InnerMaps`] without further forward evaluations:
//! what each Gauss–Newton step of the inner block needs.

use std::cell::RefCell;

use nalgebra::{DMatrix, DVector};

use super::inner::EnergyCone;

use super::problem::{DEPARTURE_SPEED_FLOOR, Observable, Problem, departure_prediction, wrap};

/// An affine function `g·q + c` of the inner block.
#[derive(Debug, Clone)]
pub struct Affine {
    /// Gradient.
    pub g: DVector<f64>,
    /// Value at `q = 0`.
    pub c: f64,
}

impl Affine {
    fn at(&self, q: &DVector<f64>) -> f64 {
        self.g.dot(q) + self.c
    }
}

/// A pseudo-measurement row of a start: gradient `g` and value at zero `c`
/// of its affine map, the value it is held at and its σ.
pub type StartRow = (DVector<f64>, f64, f64, f64);

/// Turn counts of a measured rest heading tried on either side of the
/// nearest ([`InnerMaps::rest_start_candidates`]): a vehicle spinning at
/// 10 rad/s turns about two whole turns before it stops.
pub const REST_TURNS: i32 = 2;

/// An inverted trajectory whose rest pose misses the survey by more than
/// this cost (sum of squared scaled residuals) gives no start.
const INVERTED_FIT: f64 = 1.0;

/// Inverted trajectories already computed in one search, by vehicle, turn
/// count and the bits of what they depend on (heading, μ, mass, yaw
/// inertia, contact point): they do not depend on the impulse direction,
/// so the cold starts at the outer points of one search share them.
pub type Inversions =
    RefCell<std::collections::HashMap<(usize, i32, [u64; 6]), Option<super::rest::InverseStart>>>;

/// A value with its gradient over the inner block.
type Valued = (f64, DVector<f64>);

/// One vehicle's affine quantities.
#[derive(Debug, Clone)]
struct VehicleMaps {
    /// Post-impact CG velocity, ground frame (m/s).
    post: [Affine; 3],
    /// Post-impact angular velocity, body axes (rad/s); NaN where not predicted.
    rates: [Affine; 3],
    /// Pre-impact CG velocity, ground frame (m/s).
    pre: [Affine; 3],
    /// Run-out deceleration (m/s²); NaN where no run-out.
    decel: Affine,
    /// Mass (kg) and principal inertia (kg·m²) at these outer parameters.
    mass: f64,
    inertia: [f64; 3],
}

impl VehicleMaps {
    /// The unit direction `u` of the horizontal CG velocity after the
    /// impact at `q`, so that `∇|v| = u_x ∇v_x + u_y ∇v_y`. At `v = 0` (a
    /// vehicle stopped by the impact) |v| has no gradient; every
    /// `Jᵀu` with `|u| = 1`, `J` the 2 × k Jacobian of `(v_x, v_y)`, is a
    /// subgradient (`|J d| ≥ uᵀ J d` for every step `d`), and the one taken
    /// is `u` the leading eigenvector of `J Jᵀ`: the direction the inner
    /// block moves the velocity fastest, so that Gauss–Newton can leave zero
    /// (`docs/evidence.md`, "Near zero speed").
    fn course_direction(&self, q: &DVector<f64>) -> (f64, f64) {
        let (vx, vy) = (self.post[0].at(q), self.post[1].at(q));
        let v = vx.hypot(vy);
        if v > 0.0 {
            return (vx / v, vy / v);
        }
        let (gx, gy) = (&self.post[0].g, &self.post[1].g);
        let (a, b, c) = (gx.dot(gx), gx.dot(gy), gy.dot(gy));
        // Leading eigenvector of [[a, b], [b, c]].
        let angle = 0.5 * (2.0 * b).atan2(a - c);
        (angle.cos(), angle.sin())
    }
}

/// The affine quantities of both vehicles for fixed outer parameters.
#[derive(Debug, Clone)]
pub struct InnerMaps {
    vehicles: [VehicleMaps; 2],
    /// Normal velocity at O before and after, `(w, w')`, where defined.
    closing: Option<[Affine; 2]>,
    /// The impulse on vehicle 2 in n, t, b, where it is Cartesian in the
    /// inner block (then |S|, θ and θ_b are not affine in it).
    impulse: Option<[Affine; 3]>,
    /// Measured rotation the model does not predict (J).
    unpredicted: f64,
    /// Planar model: the pre-impact tangential slip at the impact centre
    /// `w_t`, the impulse on vehicle 2 `(S_n, S_t)` (affine in both the
    /// Cartesian and the angular form) and the plan-view compliance
    /// `(K_nn, K_nt, K_tt)` at these outer parameters (`docs/planar.md`,
    /// (P2), (P4)), for μ/μ₀.
    planar: Option<PlanarMaps>,
    /// The tyre–road friction μ of the trajectories to rest (NaN where none).
    friction: Affine,
    /// Each vehicle's trajectory to rest with the body and heading at these
    /// outer parameters, and its last evaluation (the x, y and heading rows
    /// share one set of runs).
    rest: [Option<RestMaps>; 2],
}

/// [`InnerMaps::planar`].
#[derive(Debug, Clone)]
struct PlanarMaps {
    slip: Affine,
    impulse: [Affine; 2],
    compliance: [f64; 3],
}

/// One vehicle's trajectory to rest at fixed outer parameters.
#[derive(Debug, Clone)]
struct RestMaps {
    model: super::rest::RestModel,
    body: crate::physics::RigidBody,
    heading: f64,
    /// The last evaluation with Jacobians: the rest pose and the mark
    /// offsets of one set of runs, shared by all of the vehicle's rows.
    last: RefCell<Option<([f64; 4], super::rest::Prediction)>>,
    /// The last value-only evaluation (pose and mark offsets).
    last_value: RefCell<Option<([f64; 4], Values)>>,
    /// Whether the straight-line stand-in replaces the trajectory
    /// ([`InnerMaps::with_stand_in`]).
    stand_in: bool,
}

use super::rest::Values;

impl RestMaps {
    /// Pose, mark offsets and their Jacobians over `(v'_x, v'_y, ω'_z, μ)`
    /// at `input`, from the last evaluation where it is the same point: a
    /// vehicle's rest and mark rows share one set of runs. The stand-in
    /// predicts the marks from its own straight path
    /// ([`super::rest::RestModel::stand_in_prediction`]): the global scan
    /// stays free of simulations.
    fn at(&self, input: [f64; 4]) -> std::cell::Ref<'_, super::rest::Prediction> {
        let fresh = matches!(&*self.last.borrow(), Some((x, _)) if *x == input);
        if !fresh {
            let r = if self.stand_in {
                self.model
                    .stand_in_prediction(&self.body, self.heading, input)
            } else {
                self.model.prediction(&self.body, self.heading, input)
            };
            *self.last.borrow_mut() = Some((input, r));
        }
        std::cell::Ref::map(self.last.borrow(), |l| {
            &l.as_ref().expect("evaluated above").1
        })
    }

    /// The values alone at `input`: from either cache where it is the same
    /// point, else one real run (or the stand-in).
    fn value_at<T>(&self, input: [f64; 4], read: impl Fn(&[f64; 3], &[Vec<f64>]) -> T) -> T {
        if let Some((x, p)) = &*self.last.borrow()
            && *x == input
        {
            return read(&p.pose, &p.marks);
        }
        if let Some((x, (pose, marks))) = &*self.last_value.borrow()
            && *x == input
        {
            return read(pose, marks);
        }
        let v = if self.stand_in {
            let p = self
                .model
                .stand_in_prediction(&self.body, self.heading, input);
            (p.pose, p.marks)
        } else {
            self.model.prediction_value(&self.body, self.heading, input)
        };
        let out = read(&v.0, &v.1);
        *self.last_value.borrow_mut() = Some((input, v));
        out
    }
}

/// Point `point` of mark `mark` in a vehicle's mark offsets; NaN where
/// there is none.
fn mark_of<T: Copy>(marks: &[Vec<T>], mark: usize, point: usize, nan: T) -> T {
    marks
        .get(mark)
        .and_then(|p| p.get(point))
        .copied()
        .unwrap_or(nan)
}

const N: usize = 3 * 3 * 2 + 2 + 2 + 3 + 2;

impl InnerMaps {
    /// The maps at outer parameters `outer`, from `k + 1` forward evaluations.
    pub fn new(p: &Problem, outer: &[f64]) -> Self {
        let compliance = p.plan_view_compliance(outer);
        let planar = compliance.is_some();
        let rows = p.affine_map::<N>(outer, |s| {
            let o = p.outcome(s);
            let mut x = [f64::NAN; N];
            for i in 0..2 {
                let v = o.after[i].motion.velocity;
                let u = o.before[i].velocity;
                for a in 0..3 {
                    x[9 * i + a] = v[a];
                    x[9 * i + 3 + a] = o.after[i].rates[a].unwrap_or(f64::NAN);
                    x[9 * i + 6 + a] = u[a];
                }
                x[18 + i] = s.decelerations[i];
            }
            if let Some((w, wa)) = o.closing() {
                x[20] = w;
                x[21] = wa;
            }
            let s2 = o.frame.to_ntb(&o.received[1]);
            x[22..25].copy_from_slice(s2.as_slice());
            x[25] = s.road_friction;
            if planar {
                x[26] = p.plan_view_slip(s).map_or(f64::NAN, |w| w[1]);
            }
            x
        });
        let rows: Vec<Affine> = rows.into_iter().map(|(g, c)| Affine { g, c }).collect();
        let s = p.state(outer, &[]);
        let vehicle = |i: usize| VehicleMaps {
            post: std::array::from_fn(|a| rows[9 * i + a].clone()),
            rates: std::array::from_fn(|a| rows[9 * i + 3 + a].clone()),
            pre: std::array::from_fn(|a| rows[9 * i + 6 + a].clone()),
            decel: rows[18 + i].clone(),
            mass: s.bodies[i].mass,
            inertia: [0, 1, 2].map(|a| s.bodies[i].inertia[a]),
        };
        let closing = rows[20]
            .c
            .is_finite()
            .then(|| [rows[20].clone(), rows[21].clone()]);
        let impulse = p
            .cartesian
            .then(|| [rows[22].clone(), rows[23].clone(), rows[24].clone()]);
        let planar = compliance
            .filter(|_| rows[26].c.is_finite())
            .map(|k| PlanarMaps {
                slip: rows[26].clone(),
                impulse: [rows[22].clone(), rows[23].clone()],
                compliance: k,
            });
        let rest = std::array::from_fn(|i| {
            p.rest_models[i].as_ref().map(|m| RestMaps {
                model: m.clone(),
                body: s.bodies[i],
                heading: s.headings[i],
                last: RefCell::new(None),
                last_value: RefCell::new(None),
                stand_in: false,
            })
        });
        Self {
            vehicles: [vehicle(0), vehicle(1)],
            closing,
            impulse,
            unpredicted: p.unpredicted_rotation,
            planar,
            friction: rows[25].clone(),
            rest,
        }
    }

    /// The same maps with the rest poses predicted by the straight-line
    /// stand-in ([`super::rest::RestModel::straight_line`]) instead of the
    /// trajectories: what the global scan ranks its grid with.
    pub fn with_stand_in(mut self) -> Self {
        for r in self.rest.iter_mut().flatten() {
            r.stand_in = true;
        }
        self
    }

    /// Planar model: μ/μ₀ at the impact centre and its exact gradient, from
    /// `μ = S_t/S_n`, `e = −w_n'/w_n`, `r = w_t/w_n` and (P8)
    /// `μ₀ = (K_nn r − K_nt (1 + e)) / (K_tt (1 + e) − K_nt r)`: with
    /// `a = 1 + e`, `N` and `D` the numerator and denominator of μ₀ and
    /// `F = μ D/N`, `∂F/∂μ = D/N`, `∂F/∂a = μ (K_tt N + K_nt D)/N²`,
    /// `∂F/∂r = −μ (K_nt N + K_nn D)/N²` (`docs/inverse.md`, "Planar model").
    fn ratio_of_critical(&self, q: &DVector<f64>) -> Option<Valued> {
        let pm = self.planar.as_ref()?;
        let (wt, s, [knn, knt, ktt]) = (&pm.slip, &pm.impulse, pm.compliance);
        let [w, wa] = self.closing.as_ref()?;
        let (sn, st) = (s[0].at(q), s[1].at(q));
        let (wn, wna, wtv) = (w.at(q), wa.at(q), wt.at(q));
        let mu = st / sn;
        let a = 1.0 - wna / wn;
        let r = wtv / wn;
        let num = knn * r - knt * a;
        let den = ktt * a - knt * r;
        let f = mu * den / num;
        let (df_mu, df_a, df_r) = (
            den / num,
            mu * (ktt * num + knt * den) / (num * num),
            -mu * (knt * num + knn * den) / (num * num),
        );
        let mut g = DVector::zeros(q.len());
        g.axpy(-df_mu * st / (sn * sn), &s[0].g, 1.0);
        g.axpy(df_mu / sn, &s[1].g, 1.0);
        g.axpy(-df_a / wn, &wa.g, 1.0);
        g.axpy(df_a * wna / (wn * wn) - df_r * wtv / (wn * wn), &w.g, 1.0);
        g.axpy(df_r / wn, &wt.g, 1.0);
        Some((f, g))
    }

    /// The value alone of a measurement's prediction that is not affine in
    /// the inner block (the line search needs no gradient): for a rest
    /// pose one real run instead of the dual ones; `None` for an affine one.
    pub fn nonlinear_value(&self, o: Observable, measured: f64, q: &DVector<f64>) -> Option<f64> {
        let input = |vehicle: usize| {
            let m = &self.vehicles[vehicle];
            [&m.post[0], &m.post[1], &m.rates[2], &self.friction].map(|a| a.at(q))
        };
        match o {
            Observable::Rest { vehicle, axis } => {
                let r = self.rest[vehicle].as_ref()?;
                return Some(r.value_at(input(vehicle), |pose, _| {
                    super::problem::rest_prediction(*pose, axis, measured)
                }));
            }
            Observable::Mark {
                vehicle,
                mark,
                point,
            } => {
                let r = self.rest[vehicle].as_ref()?;
                return Some(r.value_at(input(vehicle), |_, marks| {
                    mark_of(marks, mark, point, f64::NAN)
                }));
            }
            _ => {}
        }
        self.nonlinear(o, measured, q).map(|v| v.0)
    }

    /// Start rows for the cold start of the inner block where rest poses
    /// are measured: the post-impact `(v'_x, v'_y, ω'_z)` of the
    /// straight-line run-out formula ([`super::rest::RestModel::runout_start`]),
    /// each as a loose pseudo-measurement `(g, c, value, σ)` of its affine
    /// map (σ half the speed plus 1 m/s, and 1 rad/s plus half the yaw
    /// rate): it only places the start, the Gauss–Newton steps that follow
    /// fit the simulated rest poses themselves.
    pub fn rest_start_rows(&self, q: &DVector<f64>) -> Vec<StartRow> {
        let mut rows = Vec::new();
        for (i, r) in self.rest.iter().enumerate() {
            let Some(r) = r else { continue };
            let mu = self.friction.at(q);
            let start = r.model.runout_start(&r.body, r.heading, mu);
            let speed = start[0].hypot(start[1]);
            let m = &self.vehicles[i];
            for (a, value, sigma) in [
                (&m.post[0], start[0], 0.5 * speed + 1.0),
                (&m.post[1], start[1], 0.5 * speed + 1.0),
                (&m.rates[2], start[2], 0.5 * start[2].abs() + 1.0),
            ] {
                if value.is_finite() && a.c.is_finite() {
                    rows.push((a.g.clone(), a.c, value, sigma));
                }
            }
        }
        rows
    }

    /// The cold starts of the inner block from each vehicle's trajectory
    /// inverted on its own (`docs/trajectory.md`, "Starts from the inverted
    /// trajectories"): for every turn count of the rest heading within
    /// [`REST_TURNS`] of the nearest, the post-impact state whose simulated
    /// rest pose meets the survey ([`super::rest::RestModel::inverse_start`]),
    /// as three rows `J (v'_x, v'_y, ω'_z)(q) = J x*` with σ 1, `J` the
    /// scaled Jacobian of the rest pose at that state `x*`: the rest rows
    /// linearised there. One set of rows per combination of the two
    /// vehicles' turn counts; empty where there are no rest poses or the
    /// stand-in replaces the trajectories (its own inverse is the run-out
    /// start of [`Self::rest_start_rows`]).
    pub fn rest_start_candidates(
        &self,
        q: &DVector<f64>,
        cache: &Inversions,
    ) -> Vec<Vec<StartRow>> {
        if self.rest.iter().all(Option::is_none) || self.rest.iter().flatten().any(|r| r.stand_in) {
            return Vec::new();
        }
        let mu = self.friction.at(q);
        let mut per_vehicle: Vec<Vec<Vec<StartRow>>> = Vec::new();
        for (i, r) in self.rest.iter().enumerate() {
            let Some(r) = r else { continue };
            let m = &self.vehicles[i];
            let maps = [&m.post[0], &m.post[1], &m.rates[2]];
            if maps.iter().any(|a| !a.c.is_finite()) {
                return Vec::new();
            }
            let turns = if r.model.rest.heading.is_some() {
                -REST_TURNS..=REST_TURNS
            } else {
                0..=0
            };
            let mut options = Vec::new();
            for k in turns {
                let c = r.body.contact.unwrap_or_default();
                let key = (
                    i,
                    k,
                    [r.heading, mu, r.body.mass, r.body.inertia[2], c.x, c.y].map(f64::to_bits),
                );
                let found = *cache
                    .borrow_mut()
                    .entry(key)
                    .or_insert_with(|| r.model.inverse_start(&r.body, r.heading, mu, k));
                let Some(inv) = found else {
                    continue;
                };
                if inv.cost > INVERTED_FIT {
                    continue;
                }
                let rows: Vec<StartRow> = (0..3)
                    .map(|a| {
                        let row = inv.jacobian[a];
                        let mut g = DVector::zeros(q.len());
                        let mut c = 0.0;
                        let mut value = 0.0;
                        for j in 0..3 {
                            g.axpy(row[j], &maps[j].g, 1.0);
                            c += row[j] * maps[j].c;
                            value += row[j] * inv.state[j];
                        }
                        (g, c, value, 1.0)
                    })
                    .collect();
                if rows.iter().all(|r| r.1.is_finite() && r.2.is_finite()) {
                    options.push(rows);
                }
            }
            if options.is_empty() {
                return Vec::new();
            }
            per_vehicle.push(options);
        }
        let mut combos: Vec<Vec<StartRow>> = vec![Vec::new()];
        for options in per_vehicle {
            combos = combos
                .iter()
                .flat_map(|c| {
                    options.iter().map(move |o| {
                        let mut c = c.clone();
                        c.extend(o.iter().cloned());
                        c
                    })
                })
                .collect();
        }
        combos
    }

    /// Kinetic energy before minus after (J) and its gradient, the
    /// post-impact rotation counted where predicted and, where not, as
    /// measured ([`Problem::energy_balance`]).
    pub fn energy_balance(&self, q: &DVector<f64>) -> Valued {
        let mut e = -self.unpredicted;
        let mut g = DVector::zeros(q.len());
        for m in &self.vehicles {
            for a in 0..3 {
                let (u, v) = (m.pre[a].at(q), m.post[a].at(q));
                e += 0.5 * m.mass * (u * u - v * v);
                // In place (no temporaries): this runs in every SQP step.
                g.axpy(m.mass * u, &m.pre[a].g, 1.0);
                g.axpy(-m.mass * v, &m.post[a].g, 1.0);
                let w = m.rates[a].at(q);
                if w.is_finite() {
                    e -= 0.5 * m.inertia[a] * w * w;
                    g.axpy(-m.inertia[a] * w, &m.rates[a].g, 1.0);
                }
            }
        }
        (e, g)
    }

    /// "No kinetic energy gained" as a convex restriction about `q_k`
    /// (`docs/inverse.md`, "The energy constraint"): the post-impact energy
    /// `½‖P q + p₀‖²` (translation and predicted rotation, both vehicles) kept
    /// exactly, the pre-impact energy (convex in the speeds) replaced by its
    /// tangent at `q_k`, which lies below it, so every point of the
    /// restriction keeps `E ≥ margin` ([`Self::energy_balance`]) and `q_k`
    /// is in it where it keeps that itself.
    pub fn energy_restriction(&self, q_k: &DVector<f64>, margin: f64) -> EnergyCone {
        let k = q_k.len();
        let mut rows: Vec<(DVector<f64>, f64)> = Vec::new();
        let mut before = 0.0;
        let mut g = DVector::zeros(k);
        for m in &self.vehicles {
            for a in 0..3 {
                let u = m.pre[a].at(q_k);
                before += 0.5 * m.mass * u * u;
                g.axpy(m.mass * u, &m.pre[a].g, 1.0);
                let w = m.mass.sqrt();
                rows.push((&m.post[a].g * w, m.post[a].c * w));
                let r = &m.rates[a];
                if r.c.is_finite() && r.g.iter().all(|v| v.is_finite()) {
                    let w = m.inertia[a].sqrt();
                    rows.push((&r.g * w, r.c * w));
                }
            }
        }
        let p = DMatrix::from_fn(rows.len(), k, |i, j| rows[i].0[j]);
        let p0 = DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1));
        let h = before - g.dot(q_k) - self.unpredicted - margin;
        EnergyCone {
            p,
            p0,
            g,
            h,
            scale: before.max(1.0),
        }
    }

    /// The value and exact gradient of a measurement's prediction that is not
    /// affine in the inner block; `None` for an affine one. `measured` picks
    /// the branch of an angle.
    pub fn nonlinear(&self, o: Observable, measured: f64, q: &DVector<f64>) -> Option<Valued> {
        let horizontal = |i: usize| -> Valued {
            let m = &self.vehicles[i];
            let (vx, vy) = (m.post[0].at(q), m.post[1].at(q));
            let (ux, uy) = self.vehicles[i].course_direction(q);
            (vx.hypot(vy), &m.post[0].g * ux + &m.post[1].g * uy)
        };
        Some(match o {
            Observable::RunoutDistance { vehicle } => {
                // d = v²/(2a) (docs/evidence.md).
                let (v, gv) = horizontal(vehicle);
                let m = &self.vehicles[vehicle];
                let a = m.decel.at(q);
                let d = v * v / (2.0 * a);
                (d, gv * (v / a) - &m.decel.g * (d / a))
            }
            Observable::RotationToRest { vehicle } => {
                // Δψ = ω v/(2a) (docs/evidence.md).
                let (v, gv) = horizontal(vehicle);
                let m = &self.vehicles[vehicle];
                let (a, w) = (m.decel.at(q), m.rates[2].at(q));
                let r = w * v / (2.0 * a);
                (
                    r,
                    (&m.rates[2].g * v + gv * w) / (2.0 * a) - &m.decel.g * (r / a),
                )
            }
            Observable::Departure { vehicle } => {
                // measured + Δ·min(1, |v|/v_f) (`problem::departure_prediction`,
                // docs/evidence.md): with u = v/|v|, ∇Δ = (u_x ∇v_y − u_y ∇v_x)/|v|
                // and ∇|v| = u_x ∇v_x + u_y ∇v_y.
                let m = &self.vehicles[vehicle];
                let (vx, vy) = (m.post[0].at(q), m.post[1].at(q));
                let value = departure_prediction(vx, vy, measured);
                let d = wrap(vy.atan2(vx) - measured);
                let v = vx.hypot(vy);
                let (ux, uy) = m.course_direction(q);
                // |v| ∇Δ, bounded as |v| → 0.
                let across = &m.post[1].g * ux - &m.post[0].g * uy;
                let g = if v >= DEPARTURE_SPEED_FLOOR {
                    across / v
                } else {
                    (across + (&m.post[0].g * ux + &m.post[1].g * uy) * d) / DEPARTURE_SPEED_FLOOR
                };
                (value, g)
            }
            Observable::HorizontalSpeed { vehicle } => horizontal(vehicle),
            // The simulated rest pose (`super::rest`): its Jacobian over
            // (v'_x, v'_y, ω'_z, μ) from the dual runs, chained with those
            // four affine maps; the heading on the branch nearest the
            // measurement (the wrap adds whole turns: same gradient).
            Observable::Rest { vehicle, axis } => {
                let r = self.rest[vehicle].as_ref()?;
                let m = &self.vehicles[vehicle];
                let maps = [&m.post[0], &m.post[1], &m.rates[2], &self.friction];
                let input = maps.map(|a| a.at(q));
                let p = r.at(input);
                let value = super::problem::rest_prediction(p.pose, axis, measured);
                let jac = p.pose_jacobian[axis];
                let mut g = DVector::zeros(q.len());
                for (k, a) in maps.iter().enumerate() {
                    if jac[k] != 0.0 {
                        g.axpy(jac[k], &a.g, 1.0);
                    }
                }
                (value, g)
            }
            // A mark point's offset from its wheel's simulated path, from
            // the same runs as the rest pose, chained alike.
            Observable::Mark {
                vehicle,
                mark,
                point,
            } => {
                let r = self.rest[vehicle].as_ref()?;
                let m = &self.vehicles[vehicle];
                let maps = [&m.post[0], &m.post[1], &m.rates[2], &self.friction];
                let input = maps.map(|a| a.at(q));
                let p = r.at(input);
                let value = mark_of(&p.marks, mark, point, f64::NAN);
                let jac = mark_of(&p.mark_jacobian, mark, point, [f64::NAN; 4]);
                let mut g = DVector::zeros(q.len());
                for (k, a) in maps.iter().enumerate() {
                    if jac[k] != 0.0 {
                        g.axpy(jac[k], &a.g, 1.0);
                    }
                }
                (value, g)
            }
            // Σ ½ m (|u|² − |v|²) − Σ ½ J ω², pre-impact rotation zero; used
            // only where every rate is predicted (both contact points).
            // (Assembled only where every rate is predicted: nothing unpredicted.)
            Observable::EnergyDissipated => {
                let (e, g) = self.energy_balance(q);
                (e + self.unpredicted, g)
            }
            // ‖S‖ and the ratios of the Cartesian impulse. At S = 0 the
            // gradient of ‖S‖ is taken along n (the direction of a push).
            Observable::ImpulseMagnitude => {
                let s = self.impulse.as_ref()?;
                let v = [0, 1, 2].map(|a| s[a].at(q));
                let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                if norm > 0.0 {
                    let g = (&s[0].g * v[0] + &s[1].g * v[1] + &s[2].g * v[2]) / norm;
                    (norm, g)
                } else {
                    (0.0, s[0].g.clone())
                }
            }
            Observable::Theta | Observable::ThetaB => {
                let s = self.impulse.as_ref()?;
                let num = if o == Observable::Theta { &s[0] } else { &s[2] };
                let (x, y) = (num.at(q), s[1].at(q));
                (x / y, (&num.g * (1.0 / y)) - &s[1].g * (x / (y * y)))
            }
            Observable::RatioOfCritical => self.ratio_of_critical(q)?,
            Observable::Restitution => {
                let [w, wa] = self.closing.as_ref()?;
                let (x, xa) = (w.at(q), wa.at(q));
                let e = -xa / x;
                (e, (&wa.g * (-1.0 / x)) + &w.g * (xa / (x * x)))
            }
            _ => return None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case;
    use std::path::Path;

    /// The maps' values and gradients against `Problem::predict` (written
    /// from the outcome directly) and its central differences.
    #[test]
    fn maps_agree_with_predict() {
        let text = r#"
name = "maps"
model = "rigid3d"
[impact]
restitution = { value = 0.2, sigma = 0.05 }
[[vehicles]]
label = "A"
mass = 1500.0
inertia = [500.0, 2400.0, 2600.0]
speed = { min = 0.0, max = 60.0 }
heading = 20.0
contact = [2.1, 0.5, 0.1]
departure = { value = 170.0, sigma = 3.0 }
ees = { value = 6.0, sigma = 1.0 }
[vehicles.runout]
distance = { value = 12.0, sigma = 0.5 }
drag = { value = 0.7, sigma = 0.05 }
grade = 0.03
rotation = { value = 80.0, sigma = 5.0 }
[[vehicles]]
label = "B"
mass = 1200.0
inertia = [400.0, 1800.0, 2000.0]
speed = { min = 0.0, max = 60.0 }
heading = -150.0
contact = [1.9, -0.4, 0.0]
departure = { value = -40.0, sigma = 3.0 }
ees = { value = 7.0, sigma = 1.0 }
[vehicles.runout]
distance = { value = 9.0, sigma = 0.5 }
friction = { value = 0.8, sigma = 0.05 }
braked = 0.6
rotation = { value = -60.0, sigma = 5.0 }
"#;
        // |S| measured and a prior on θ: nonlinear rows of the Cartesian form.
        let text = text
            .replace(
                "[impact]\n",
                "[impact]\nimpulse = { value = 16000.0, sigma = 300.0 }\n",
            )
            .replacen(
                "[[vehicles]]",
                "[priors]\ntheta = { value = 3.0, sigma = 0.5 }\n[[vehicles]]",
                1,
            );
        let case = case::from_str(&text, Path::new("maps.toml")).unwrap();
        let cartesian = Problem::assemble(&case).unwrap();
        assert!(cartesian.cartesian);
        // The angular form: (φ, ψ) outer; speeds, |S|, decelerations inner.
        let angular = cartesian.angular();
        let seen_angular = check(&angular, &[-0.3, 0.05], &[17.0, 12.0, 15_000.0, 6.5, 4.6]);
        // The Cartesian form: speeds, S_n, S_t, S_b, decelerations inner; |S|
        // and θ are nonlinear rows there.
        let seen_cartesian = check(
            &cartesian,
            &[],
            &[17.0, 12.0, 14_000.0, -4_300.0, 750.0, 6.5, 4.6],
        );
        // 2 distances, 2 rotations, 2 departures, the energy, the restitution;
        // and in the Cartesian form |S| and θ too.
        assert_eq!((seen_angular, seen_cartesian), (8, 10));
    }

    /// The energy restriction about q_k lies inside the energy constraint
    /// and touches it at q_k: its excess plus the energy balance less the
    /// margin is the pre-impact energy above its tangent, ½ Σ m |Δu|² with
    /// Δu the change of the pre-impact velocities from q_k (by hand: the
    /// tangent of a quadratic), at seeded points about q_k.
    #[test]
    fn the_energy_restriction_lies_inside_the_constraint() {
        let text = r#"
name = "energy"
model = "rigid3d"
[[vehicles]]
label = "A"
mass = 1500.0
inertia = [500.0, 2400.0, 2600.0]
speed = { min = 0.0, max = 60.0 }
heading = 20.0
contact = [2.1, 0.5, 0.1]
[vehicles.after]
speed = { value = 4.0, sigma = 0.1 }
[[vehicles]]
label = "B"
mass = 1200.0
inertia = [400.0, 1800.0, 2000.0]
speed = { min = 0.0, max = 60.0 }
heading = -150.0
contact = [1.9, -0.4, 0.0]
[vehicles.after]
speed = { value = 3.0, sigma = 0.1 }
"#;
        let case = case::from_str(text, Path::new("energy.toml")).unwrap();
        let p = Problem::assemble(&case).unwrap();
        assert!(p.cartesian);
        let maps = InnerMaps::new(&p, &[]);
        let q_k = DVector::from_vec(vec![17.0, 12.0, 14_000.0, -4_300.0, 750.0]);
        let margin = 10.0;
        let r = maps.energy_restriction(&q_k, margin);
        let (e_k, _) = maps.energy_balance(&q_k);
        // Both vehicles' three velocity components and three rates.
        assert_eq!(r.p.nrows(), 12);
        assert!((r.excess(&q_k) + e_k - margin).abs() <= 1e-9 * r.scale);
        let pre = |q: &DVector<f64>| -> Vec<f64> {
            let s = p.state(&[], q.as_slice());
            let o = p.outcome(&s);
            (0..2)
                .flat_map(|i| (0..3).map(move |a| (i, a)))
                .map(|(i, a)| o.before[i].velocity[a])
                .collect()
        };
        let (u_k, masses) = (pre(&q_k), [1500.0, 1200.0]);
        let mut g = crate::rng::SplitMix64::new(3);
        let mut inside = 0;
        for _ in 0..200 {
            let q = DVector::from_iterator(5, q_k.iter().map(|v| v * (1.0 + 0.3 * g.normal())));
            let (e, _) = maps.energy_balance(&q);
            let gap: f64 = pre(&q)
                .iter()
                .zip(&u_k)
                .enumerate()
                .map(|(j, (u, u0))| 0.5 * masses[j / 3] * (u - u0).powi(2))
                .sum();
            let lhs = r.excess(&q) + e - margin;
            assert!((lhs - gap).abs() <= 1e-7 * r.scale, "{lhs} vs {gap}");
            if r.excess(&q) <= 0.0 {
                inside += 1;
                assert!(e >= margin, "{e}");
            }
        }
        assert!(inside > 10, "{inside} points inside");
    }

    /// The post-impact speed magnitude, the departure below and above its
    /// speed floor, and the EDR Δv at a module off the CG (affine): values
    /// and gradients against `predict` and its differences.
    #[test]
    fn speed_magnitude_and_slow_departure_agree_with_predict() {
        let text = r#"
name = "speed"
model = "rigid3d"
[[vehicles]]
label = "A"
mass = 1500.0
inertia = [500.0, 2400.0, 2600.0]
speed = { min = 0.0, max = 60.0 }
heading = 20.0
contact = [2.1, 0.5, 0.1]
departure = { value = 170.0, sigma = 3.0 }
[vehicles.after]
speed = { value = 4.0, sigma = 0.1 }
[vehicles.edr]
delta_v = { x = -9.0 }
delta_v_sigma = 0.3
position = [-0.4, 0.3, 0.2]
[[vehicles]]
label = "B"
mass = 1200.0
inertia = [400.0, 1800.0, 2000.0]
speed = { min = 0.0, max = 60.0 }
heading = -150.0
contact = [1.9, -0.4, 0.0]
departure = { value = -40.0, sigma = 3.0 }
[vehicles.after]
speed = { value = 0.5, sigma = 0.1 }
"#;
        let case = case::from_str(text, Path::new("speed.toml")).unwrap();
        let p = Problem::assemble(&case).unwrap().angular();
        assert!(p.edr_positions[0].is_some());
        // Vehicle A leaves at several m/s; vehicle B at a few dm/s, below the
        // departure's speed floor (1 m/s), where its course residual is scaled.
        let outer = [-0.3, 0.05];
        // From a nominal point, move q along the gradients of B's (v'_x, v'_y)
        // until they are (0.3, −0.2) m/s (exact: the map is affine).
        let maps = InnerMaps::new(&p, &outer);
        let b = &maps.vehicles[1].post;
        let q0 = DVector::from_vec(vec![17.0, 12.0, 15_000.0]);
        let m = nalgebra::Matrix2::new(
            b[0].g.dot(&b[0].g),
            b[0].g.dot(&b[1].g),
            b[1].g.dot(&b[0].g),
            b[1].g.dot(&b[1].g),
        );
        let r = nalgebra::Vector2::new(0.3 - b[0].at(&q0), -0.2 - b[1].at(&q0));
        let ab = m.lu().solve(&r).unwrap();
        let q = &q0 + &b[0].g * ab.x + &b[1].g * ab.y;
        let q = [q[0], q[1], q[2]];
        let s = p.state(&outer, &q);
        let o = p.outcome(&s);
        let vb = o.after[1].motion.velocity;
        assert!(vb.x.hypot(vb.y) > 0.0 && vb.x.hypot(vb.y) < 1.0, "{vb}");
        // 2 speeds, 2 departures.
        assert_eq!(check(&p, &outer, &q), 4);
    }

    /// Planar model: a measured μ/μ₀ (`impact.impulse_ratio_of_critical =
    /// { value, sigma }`) and the restitution, against `predict` (Brach's
    /// inverse map, `PlanarImpact::coefficients`) and its differences; two
    /// vehicles, and a car into a fixed object.
    #[test]
    fn the_ratio_of_critical_agrees_with_predict() {
        let two = r#"
name = "planar"
model = "planar"
[impact]
normal = 10.0
restitution = { value = 0.2, sigma = 0.05 }
impulse_ratio_of_critical = { value = 0.8, sigma = 0.1 }
[[vehicles]]
label = "Van"
mass = 1800.0
inertia = [600.0, 3000.0, 3300.0]
speed = { min = 0.0, max = 60.0 }
heading = 30.0
contact = [2.0, 0.7, 0.0]
[vehicles.after]
frame = "body"
velocity = [12.4, -2.0]
velocity_sigma = 0.05
[[vehicles]]
label = "Saloon"
mass = 1300.0
inertia = [450.0, 1900.0, 2100.0]
speed = { min = 0.0, max = 60.0 }
heading = -60.0
contact = [0.4, 0.9, 0.0]
[vehicles.after]
frame = "body"
velocity = [12.1, 10.4]
velocity_sigma = 0.05
"#;
        let pole = r#"
name = "pole"
model = "planar"
[impact]
normal = 10.0
restitution = { value = 0.1, sigma = 0.05 }
impulse_ratio_of_critical = { value = 0.8, sigma = 0.1 }
[[vehicles]]
label = "Car"
mass = 1400.0
inertia = [500.0, 2200.0, 2400.0]
speed = { min = 0.0, max = 60.0 }
heading = 0.0
contact = [2.0, -0.7, 0.0]
[vehicles.after]
frame = "body"
velocity = [1.3, 2.2]
velocity_sigma = 0.1
[[vehicles]]
label = "Pole"
kind = "fixed"
"#;
        for (text, q) in [
            (two, vec![20.0, 15.0, 11_500.0, 8_100.0]),
            (pole, vec![15.0, 18_400.0, -6_400.0]),
        ] {
            let case = case::from_str(text, Path::new("planar.toml")).unwrap();
            let p = Problem::assemble(&case).unwrap();
            assert!(p.cartesian);
            assert!(
                p.measurements
                    .iter()
                    .any(|m| m.observable == Observable::RatioOfCritical)
            );
            // Restitution and μ/μ₀.
            assert_eq!(check(&p, &[], &q), 2, "{text}");
            // The angular form (what `Problem::from_case` picks for a measured
            // restitution where a heading is unknown): the impulse direction
            // φ outer, speeds and |S| inner.
            let angular = p.angular();
            assert!(!angular.cartesian);
            let s = q[q.len() - 2].hypot(q[q.len() - 1]);
            let mut qa = q[..q.len() - 2].to_vec();
            qa.push(s);
            let phi = q[q.len() - 1].atan2(q[q.len() - 2]);
            assert_eq!(check(&angular, &[phi], &qa), 2, "{text}");
        }
    }

    /// At a post-impact speed of exactly zero |v| has no gradient; the one
    /// taken is a subgradient of the largest norm, finite, and the course
    /// residual is zero there.
    #[test]
    fn the_speed_magnitude_at_rest_has_a_finite_subgradient() {
        let text = r#"
name = "stopped"
model = "rigid3d"
[impact]
normal = 0.0
[[vehicles]]
label = "Car"
mass = 1500.0
inertia = [500.0, 2400.0, 2600.0]
heading = 0.0
contact = [2.0, 0.0, 0.0]
speed = { min = 0.0, max = 60.0 }
departure = { value = 90.0, sigma = 10.0 }
[vehicles.after]
speed = { value = 0.1, sigma = 0.2 }
[vehicles.edr]
delta_v = { x = -15.0 }
delta_v_sigma = 0.3
[[vehicles]]
label = "Barrier"
kind = "fixed"
"#;
        let case = case::from_str(text, Path::new("stopped.toml")).unwrap();
        let p = Problem::assemble(&case).unwrap();
        assert!(p.cartesian);
        // 10 m/s into the barrier, S_n = m·10 on the barrier: v' = 0 exactly.
        let q = DVector::from_vec(vec![10.0, 15_000.0, 0.0, 0.0]);
        let maps = InnerMaps::new(&p, &[]);
        let mut seen = 0;
        for m in &p.measurements {
            let Some((v, g)) = maps.nonlinear(m.observable, m.value, &q) else {
                continue;
            };
            seen += 1;
            assert!(g.iter().all(|x| x.is_finite()), "{}: {g}", m.label);
            match m.observable {
                Observable::HorizontalSpeed { .. } => {
                    assert_eq!(v, 0.0);
                    // v'_x = v − S_n/m, v'_y = −S_t/m: J Jᵀ = diag(1 + 1/m², 1/m²),
                    // its leading direction x, so g = ∇v'_x = (1, −1/m, 0, 0).
                    let want = [1.0, -1.0 / 1500.0, 0.0, 0.0];
                    for j in 0..4 {
                        assert!((g[j] - want[j]).abs() < 1e-12, "{g}");
                    }
                }
                Observable::Departure { .. } => assert_eq!(v, m.value),
                _ => {}
            }
        }
        assert_eq!(seen, 2);
    }

    /// Checks every nonlinear row's value and gradient at `(outer, q)`;
    /// returns how many rows were nonlinear.
    fn check(p: &Problem, outer: &[f64], q: &[f64]) -> usize {
        assert_eq!(p.inner.len(), q.len(), "{:?}", p.inner);
        let maps = InnerMaps::new(p, outer);
        let q = DVector::from_vec(q.to_vec());
        let pred = p.predict(&p.state(outer, q.as_slice()));
        let mut seen = 0;
        for (r, m) in p.measurements.iter().enumerate() {
            let Some((v, g)) = maps.nonlinear(m.observable, m.value, &q) else {
                assert!(p.is_affine(m.observable), "{}", m.label);
                continue;
            };
            assert!(!p.is_affine(m.observable), "{}", m.label);
            seen += 1;
            assert!(
                (v - pred[r]).abs() <= 1e-9 * (1.0 + v.abs()),
                "{}: {v} vs {}",
                m.label,
                pred[r]
            );
            for j in 0..q.len() {
                let h = 1e-6 * (1.0 + q[j].abs());
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[j] += h;
                qm[j] -= h;
                let fp = p.predict(&p.state(outer, qp.as_slice()))[r];
                let fm = p.predict(&p.state(outer, qm.as_slice()))[r];
                let fd = (fp - fm) / (2.0 * h);
                assert!(
                    (g[j] - fd).abs() <= 1e-6 * (1.0 + fd.abs()),
                    "{} ∂/∂q{j}: {} vs {fd}",
                    m.label,
                    g[j]
                );
            }
        }
        seen
    }
}
