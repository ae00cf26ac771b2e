//! The outer search over unknown headings and the impulse direction, with the
//! inner block solved exactly at every point (variable projection).
//!
//! 1. A deterministic grid over the outer box ranks the whole space (where
//!    rest poses are measured, on the straight-line stand-in of the
//!    trajectories); where lines of action are fitted, the minima of the
//!    problem's translational twin (the momentum balance, only the headings
//!    outer) are the starts instead, and the grid runs only where their
//!    answer does not explain the data ([`physics_starts`]);
//! 2. Levenberg–Marquardt on the projected residuals starts from the best
//!    few *distinct* grid cells (where it does not settle, Nelder–Mead; with
//!    rest poses, staged on the stand-in first and without Nelder–Mead,
//!    `rest_local`);
//! 3. the best result is polished by a short Nelder–Mead run, which says
//!    whether the search converged (with rest poses only where the best run
//!    did not settle, and then converged only where Levenberg–Marquardt from
//!    the polished point settles; `docs/trajectory.md`, "The search with rest
//!    poses").
//!
//! The search works in unit coordinates `u ∈ [0, 1]^d` mapped onto the bounds;
//! a point outside the box is evaluated at its projection onto the box plus a
//! quadratic penalty, so the simplex is pushed back but the cost stays smooth.

use std::cell::{Cell, RefCell};

use argmin::core::{CostFunction, Error, Executor, Jacobian, Operator, State as _};
use argmin::solver::neldermead::NelderMead;
use nalgebra::{DMatrix, DVector};

use super::evidence::{InnerMaps, Inversions, StartRow};
use super::inner::{self, InnerSolution};
use super::lm::{Exit, LevenbergMarquardt, LmSettings};
use super::momentum;
use super::problem::{ConstraintKind, InnerConstraint, ParamKind, Problem, State};
use super::settings::Settings;

/// Effort counters, reported in the JSON `solver` object.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct Counters {
    /// Outer cost evaluations (each one inner solve).
    pub evaluations: usize,
    /// Inner solves that needed clarabel (a bound active).
    pub qp_solves: usize,
    /// Local runs (Levenberg–Marquardt and Nelder–Mead, each through argmin's executor).
    pub local_runs: usize,
    /// Their iterations, all runs together (argmin's iteration counts).
    pub iterations: u64,
}

/// The outcome of the search.
#[derive(Debug, Clone)]
pub struct Search {
    /// Best outer parameters (SI, radians).
    pub outer: Vec<f64>,
    /// Inner solution at `outer`.
    pub inner: InnerSolution,
    /// Which outer parameters sit on a bound.
    pub outer_active: Vec<bool>,
    /// Inner constraints holding with equality at the optimum.
    pub active_constraints: Vec<(ConstraintKind, String)>,
    /// Whether the impulse sits on the friction cone.
    pub friction_active: bool,
    /// Whether the estimate sits on the energy constraint (no kinetic energy gained).
    pub energy_active: bool,
    /// `false` when the last refinement still moved the cost: the iteration limit decided.
    pub converged: bool,
    /// Effort.
    pub counters: Counters,
    /// The other local minima the search found from its distinct starts
    /// whose χ² lies within Δχ² = 3.84 of the best: outer values and their
    /// inner solution. Where one is a different answer, the data do not
    /// decide between them (`docs/inverse.md`, "Statuses").
    pub alternatives: Vec<(Vec<f64>, InnerSolution)>,
}

/// The χ² of the best inner block for outer parameters in unit coordinates.
struct OuterCost<'a> {
    problem: &'a Problem,
    y: DVector<f64>,
    sigma: DVector<f64>,
    /// Whether evidence that is not affine in the inner block is measured.
    nonlinear: bool,
    /// The friction cone on the Cartesian impulse, where there is one.
    cone: Option<inner::Cone>,
    /// The last Gauss–Newton solution and its outer parameters: the start
    /// for the next one where the outer parameters moved little.
    last: RefCell<Option<(Vec<f64>, DVector<f64>)>>,
    evaluations: Cell<usize>,
    qp_solves: Cell<usize>,
    /// The global scan only ranks the grid: there the energy constraint is
    /// a penalty instead of its SQP, and Gauss–Newton stops after
    /// `Settings::screen_inner_steps` steps. The local runs and the answer
    /// are exact.
    screening: Cell<bool>,
    /// The rest poses predicted by the straight-line stand-in instead of
    /// the trajectories, in the inner solves and the residuals: the first
    /// stage of each local run of a problem with rest poses
    /// (`rest_local`; the scan's `screening` uses the stand-in as well).
    /// Its χ² is not the problem's, so no answer is taken from it.
    stand_in: Cell<bool>,
    /// How an inner Gauss–Newton with rest poses restores a start that
    /// gains energy ([`Restoration`]).
    restoration: Cell<Restoration>,
    /// Gauss–Newton of the inner block stops when a step moves no inner
    /// parameter by more than this, relative to `1 + |q|`
    /// (`Settings::inner_step_tolerance`, or its rest variant where rest
    /// poses are measured).
    gn_moved: f64,
    /// The inner Gauss–Newton's limits (`Settings`): steps, steps while
    /// screening, the stall rule's χ² decrease, cold rest starts run.
    gn_steps: usize,
    screen_steps: usize,
    stall_decrease: f64,
    rest_starts: usize,
    /// The lowest exact χ² evaluated inside the box, with its inner
    /// solution: the inner block is warm-started, so where it has more than
    /// one local minimum a second solve at the same outer point can land in
    /// another; the answer keeps the best pair found (`finish`).
    best: RefCell<Option<(Vec<f64>, InnerSolution)>>,
    /// The inverted trajectories of the cold starts, shared by the outer
    /// points of this search.
    inversions: Inversions,
}

impl OuterCost<'_> {
    /// Outer parameters for unit coordinates `u`: clamped into the box and,
    /// with a friction coefficient, the impulse direction projected onto the
    /// friction cone. Also returns the squared distance moved (for the penalty).
    fn to_outer(&self, u: &[f64]) -> (Vec<f64>, f64) {
        let p = &self.problem;
        let mut excess: f64 = u.iter().map(|u| (u - u.clamp(0.0, 1.0)).powi(2)).sum();
        let mut outer: Vec<f64> = p
            .outer
            .iter()
            .zip(u)
            .map(|(b, u)| b.lower + u.clamp(0.0, 1.0) * (b.upper - b.lower))
            .collect();
        if p.friction.is_some() {
            let mut s = p.state(&outer, &[]);
            let moved = p.project_friction(&mut s);
            for (b, v) in p.outer.iter().zip(outer.iter_mut()) {
                *v = s.get(b.kind);
            }
            excess += moved * moved;
        }
        (outer, excess)
    }

    /// The exact inner solution for outer parameters `outer`: one bounded QP
    /// where every prediction is affine in the inner block, else Gauss–Newton.
    fn inner_for(&self, outer: &[f64]) -> InnerSolution {
        let p = &self.problem;
        let constraints: Vec<_> = p
            .inner_constraints(outer)
            .into_iter()
            .map(|(_, c)| c)
            .collect();
        let (a, c) = p.inner_affine(outer);
        let sol = if self.nonlinear {
            self.gauss_newton(outer, &a, &c, &constraints, false)
        } else {
            let sol = inner::solve(
                &a,
                &c,
                &self.y,
                &self.sigma,
                &p.inner,
                &constraints,
                self.cone.as_ref(),
                Some(&self.nominal(outer).0),
            );
            self.count(&sol);
            sol
        };
        // A collision cannot gain kinetic energy: where the unconstrained
        // answer does, solve again with that constraint (rare: where the data
        // leave a direction free, such as the binormal impulse without any
        // vertical measurement).
        if sol.ok && self.energy_gained(outer, &sol.q) {
            if self.screening.get() {
                // Ranking only: the energy gained, relative to the energy
                // before, as a penalty on χ².
                let s = p.state(outer, sol.q.as_slice());
                let gain = -p.energy_balance(&s).unwrap_or(0.0) / (1.0 + p.energy_before(&s));
                return InnerSolution {
                    chi2: sol.chi2 + (1.0 + sol.chi2) * 1e3 * gain,
                    ..sol
                };
            }
            return self.gauss_newton(outer, &a, &c, &constraints, true);
        }
        sol
    }

    /// Whether the state at `q` gains kinetic energy (beyond round-off).
    fn energy_gained(&self, outer: &[f64], q: &DVector<f64>) -> bool {
        let p = &self.problem;
        let s = p.state(outer, q.as_slice());
        p.energy_balance(&s)
            .is_some_and(|e| e < -1e-9 * (1.0 + p.energy_before(&s)))
    }

    /// The nominal inner block at outer parameters `outer`, and how weakly
    /// the start holds it: speeds at their bounds' midpoints, |S| (or S_n)
    /// at the reduced mass times the closing speed, S_t = S_b = 0.
    fn nominal(&self, outer: &[f64]) -> (DVector<f64>, DVector<f64>) {
        let p = &self.problem;
        let k = p.inner.len();
        let nominal = p.state(outer, &[]);
        let closing = {
            let v = [0, 1].map(|i| {
                crate::physics::Motion::translating(nominal.speeds[i], nominal.headings[i]).velocity
            });
            (v[0] - v[1]).norm()
        };
        let reduced = crate::physics::vehicle::reduced_mass(&nominal.bodies);
        let mut q_nom = DVector::zeros(k);
        let mut spread = DVector::zeros(k);
        for (j, b) in p.inner.iter().enumerate() {
            let (v, s) = match b.kind {
                ParamKind::Magnitude | ParamKind::Impulse(0) => {
                    let v = (reduced * closing).max(1.0);
                    (v, v)
                }
                // A central push: no tangential or binormal part, held as
                // weakly as the normal one.
                ParamKind::Impulse(_) => (0.0, (reduced * closing).max(1.0)),
                kind => {
                    let v = nominal.get(kind);
                    let s = if (b.upper - b.lower).is_finite() {
                        (b.upper - b.lower).max(1e-9)
                    } else {
                        v.abs().max(1.0)
                    };
                    (v.clamp(b.lower, b.upper), s)
                }
            };
            q_nom[j] = v;
            spread[j] = 1e3 * s;
        }
        (q_nom, spread)
    }

    fn count(&self, sol: &InnerSolution) {
        self.evaluations.set(self.evaluations.get() + 1);
        if sol.used_qp {
            self.qp_solves.set(self.qp_solves.get() + 1);
        }
    }

    /// The inner block with measurements that are not affine in it
    /// (restitution, run-out, rotation, departure, energy; `docs/inverse.md`,
    /// "The inner block with evidence"): Gauss–Newton, each step the bounded,
    /// constrained QP of [`inner::solve`] on the predictions linearised at the
    /// current point with their exact gradients ([`InnerMaps`]), and a
    /// backtracking line search on the exact χ² (the feasible set is convex,
    /// so the whole segment is feasible). It starts from the affine
    /// measurements alone, held weakly at a nominal point (speeds at their
    /// bounds' midpoints, |S| at the reduced mass times the closing speed) in
    /// the directions they leave free; or, where the outer parameters moved
    /// by less than 2 % of their ranges since the last solve (a local search
    /// step, a finite difference), from the last solution, which keeps the
    /// cost on one branch and saves iterations. The sequence of evaluations
    /// is deterministic, so the result is too.
    ///
    /// With `energy`, the kinetic energy may not rise: its linearisation at
    /// the current point is one more constraint row of each QP (sequential
    /// quadratic programming), and a step is taken while the point is
    /// infeasible if it gains less energy, once feasible if it stays so and
    /// lowers χ².
    fn gauss_newton(
        &self,
        outer: &[f64],
        a: &DMatrix<f64>,
        c: &DVector<f64>,
        constraints: &[InnerConstraint],
        energy: bool,
    ) -> InnerSolution {
        self.gauss_newton_from(outer, a, c, constraints, energy, None)
    }

    /// [`Self::gauss_newton`] from `start` where given (an admissible point).
    fn gauss_newton_from(
        &self,
        outer: &[f64],
        a: &DMatrix<f64>,
        c: &DVector<f64>,
        constraints: &[InnerConstraint],
        energy: bool,
        start: Option<DVector<f64>>,
    ) -> InnerSolution {
        let p = &self.problem;
        let k = p.inner.len();
        let maps = InnerMaps::new(p, outer);
        let maps = if self.screening.get() || self.stand_in.get() {
            maps.with_stand_in()
        } else {
            maps
        };
        // Predictions and, for the rows that are not affine, tangents at q.
        let linearise = |q: &DVector<f64>| -> (DVector<f64>, DMatrix<f64>, DVector<f64>) {
            let mut pred = a * q + c;
            let mut a_lin = a.clone();
            let mut c_lin = c.clone();
            for (r, m) in p.measurements.iter().enumerate() {
                if let Some((v, g)) = maps.nonlinear(m.observable, m.value, q) {
                    pred[r] = v;
                    c_lin[r] = v - g.dot(q);
                    a_lin.set_row(r, &g.transpose());
                }
            }
            (pred, a_lin, c_lin)
        };
        // Predictions alone, for the line search.
        let predict = |q: &DVector<f64>| -> DVector<f64> {
            let mut pred = a * q + c;
            for (r, m) in p.measurements.iter().enumerate() {
                if let Some(v) = maps.nonlinear_value(m.observable, m.value, q) {
                    pred[r] = v;
                }
            }
            pred
        };
        let chi2_of = |pred: &DVector<f64>| -> f64 {
            let chi2 = (pred - &self.y).component_div(&self.sigma).norm_squared();
            if chi2.is_finite() {
                chi2
            } else {
                f64::INFINITY
            }
        };
        // Start: the affine rows plus a weak pull to the nominal point.
        let (q_nom, spread) = self.nominal(outer);
        // The cold start's QP with the pseudo-measurement rows `rows`.
        let start_qp = |rows: &[StartRow]| -> InnerSolution {
            let n = a.nrows();
            let ns = rows.len();
            let mut a_aug = DMatrix::zeros(n + ns + k, k);
            a_aug.view_mut((0, 0), (n, k)).copy_from(a);
            a_aug.view_mut((n + ns, 0), (k, k)).fill_with_identity();
            let mut c_aug = DVector::zeros(n + ns + k);
            c_aug.rows_mut(0, n).copy_from(c);
            for (j, (g, c0, _, _)) in rows.iter().enumerate() {
                a_aug.set_row(n + j, &g.transpose());
                c_aug[n + j] = *c0;
            }
            let y_aug = DVector::from_iterator(
                n + ns + k,
                self.y
                    .iter()
                    .copied()
                    .chain(rows.iter().map(|r| r.2))
                    .chain(q_nom.iter().copied()),
            );
            let s_aug = DVector::from_iterator(
                n + ns + k,
                self.sigma
                    .iter()
                    .copied()
                    .chain(rows.iter().map(|r| r.3))
                    .chain(spread.iter().copied()),
            );
            let sol = inner::solve(
                &a_aug,
                &c_aug,
                &y_aug,
                &s_aug,
                &p.inner,
                constraints,
                self.cone.as_ref(),
                Some(&q_nom),
            );
            self.count(&sol);
            sol
        };
        let from_rest = start.is_some();
        let warm = start.or_else(|| {
            self.last.borrow().as_ref().and_then(|(o, q)| {
                let near = p.outer.iter().zip(o).zip(outer).all(|((b, x0), x)| {
                    let range = b.upper - b.lower;
                    range <= 0.0 || (x - x0).abs() <= 0.02 * range
                });
                near.then(|| q.clone())
            })
        });
        // A cold start where rest poses are measured: each vehicle's
        // trajectory inverted on its own, on every turn count of its rest
        // heading (`InnerMaps::rest_start_candidates`); the combinations
        // the collision fits best (the start QP's χ²) are each run to their
        // minimum and the best kept (`docs/trajectory.md`, "Starts from the
        // inverted trajectories").
        if warm.is_none() {
            let candidates = maps.rest_start_candidates(&q_nom, &self.inversions);
            if !candidates.is_empty() {
                let mut starts: Vec<InnerSolution> = candidates
                    .iter()
                    .map(|rows| start_qp(rows))
                    .filter(|s| s.ok && s.chi2.is_finite())
                    .collect();
                starts.sort_by(|x, y| x.chi2.total_cmp(&y.chi2));
                let mut best: Option<InnerSolution> = None;
                for s in starts.into_iter().take(self.rest_starts) {
                    let sol = self.gauss_newton_from(outer, a, c, constraints, energy, Some(s.q));
                    if sol.ok
                        && sol.chi2.is_finite()
                        && best.as_ref().is_none_or(|b| sol.chi2 < b.chi2)
                    {
                        best = Some(sol);
                    }
                }
                if let Some(best) = best {
                    *self.last.borrow_mut() = Some((outer.to_vec(), best.q.clone()));
                    return best;
                }
            }
        }
        let warm_started = warm.is_some() && !from_rest;
        let mut sol = match warm {
            Some(q) => InnerSolution {
                q,
                chi2: f64::INFINITY,
                active: vec![false; k],
                active_constraints: vec![false; constraints.len()],
                used_qp: false,
                ok: true,
                failure: None,
            },
            None => {
                // Where rest poses are measured, the straight-line run-out
                // formula places the start (`InnerMaps::rest_start_rows`).
                let sol = start_qp(&maps.rest_start_rows(&q_nom));
                if !sol.ok {
                    return sol;
                }
                sol
            }
        };
        let (pred, mut a_lin, mut c_lin) = linearise(&sol.q);
        let mut chi2 = chi2_of(&pred);
        // Energy balance E(q) (J) and its tolerance; +∞ where not constrained.
        let balance = |q: &DVector<f64>| -> f64 {
            if energy {
                maps.energy_balance(q).0
            } else {
                f64::INFINITY
            }
        };
        let tol = |q: &DVector<f64>| 1e-9 * (1.0 + p.energy_before(&p.state(outer, q.as_slice())));
        let convex_steps = energy && (rest_problem(p) || scene_cartesian(p));
        // A start that gains energy, with rest poses: both restorations, the
        // better admissible end kept ([`Restoration`]); where neither is
        // admissible, on as below (its fallbacks).
        if convex_steps
            && self.restoration.get() == Restoration::Both
            && balance(&sol.q) < -tol(&sol.q)
        {
            let mut best: Option<InnerSolution> = None;
            for mode in [Restoration::Linear, Restoration::Convex] {
                self.restoration.set(mode);
                let s =
                    self.gauss_newton_from(outer, a, c, constraints, energy, Some(sol.q.clone()));
                if s.ok && s.chi2.is_finite() && best.as_ref().is_none_or(|b| s.chi2 < b.chi2) {
                    best = Some(s);
                }
            }
            self.restoration.set(Restoration::Both);
            if let Some(best) = best {
                *self.last.borrow_mut() = Some((outer.to_vec(), best.q.clone()));
                return best;
            }
        }
        let linear_restoration = self.restoration.get() == Restoration::Linear;
        let mut rows = constraints.to_vec();
        let steps = if self.screening.get() {
            self.screen_steps
        } else {
            self.gn_steps
        };
        // Consecutive steps that lowered χ² by less than the stall rule's.
        let mut stalled = 0;
        for _ in 0..steps {
            let e0 = balance(&sol.q);
            let feasible = |e: f64, q: &DVector<f64>| e >= -tol(q);
            let admissible = feasible(e0, &sol.q);
            let qp = |rows: &[InnerConstraint], restriction: Option<&inner::EnergyCone>| {
                let step = inner::solve_within(
                    &a_lin,
                    &c_lin,
                    &self.y,
                    &self.sigma,
                    &p.inner,
                    rows,
                    self.cone.as_ref(),
                    restriction,
                    Some(&q_nom),
                );
                self.count(&step);
                step
            };
            // The energy linearised at the current point as one more row
            // (sequential quadratic programming), aimed a tolerance inside
            // so that the answer dissipates (E ≥ 0), not gains by round-off.
            let linear_step = |rows: &mut Vec<InnerConstraint>| {
                rows.truncate(constraints.len());
                if energy {
                    // E(q_k) + g·(q − q_k) ≥ ε  ⇔  −g·q ≤ E(q_k) − g·q_k − ε.
                    let (e, g) = maps.energy_balance(&sol.q);
                    rows.push(InnerConstraint {
                        name: "no kinetic energy gained".into(),
                        h: e - g.dot(&sol.q) - tol(&sol.q),
                        g: -g,
                        equality: false,
                    });
                }
                qp(rows, None)
            };
            // Backtracking along the step to `target`, at most `tries`
            // points: from an admissible point one that stays admissible and
            // lowers χ²; from a point that gains energy, the target itself
            // where it is admissible (`restored`), else one that gains less.
            let search = |target: &DVector<f64>, tries: usize, restored: bool| {
                let dq = target - &sol.q;
                let mut t = 1.0;
                for _ in 0..tries {
                    let q = &sol.q + &dq * t;
                    let c2 = chi2_of(&predict(&q));
                    let e2 = balance(&q);
                    let ok = if admissible {
                        feasible(e2, &q) && c2 <= chi2
                    } else if restored && t == 1.0 {
                        feasible(e2, &q) && c2.is_finite()
                    } else {
                        e2 > e0
                    };
                    if ok {
                        let lin = linearise(&q);
                        return Some((q, c2, lin));
                    }
                    t *= 0.5;
                }
                None
            };
            // The SQP step (exact KKT solves). Where rest poses are measured
            // and the energy constraint is active and curved, that step
            // leaves it for every t (E is concave along an impulse) and its
            // line search crawled (minutes on the profiles of
            // `evidence-rest-only` with a restitution given): there, after
            // `SQP_ENERGY_TRIES` points, and from a point that gains energy
            // at once, the convex restriction about the current point (the
            // post-impact energy exact, the pre-impact energy's tangent below
            // it; `docs/inverse.md`, "The energy constraint"), every point of
            // which keeps the constraint; where it is empty (a point gaining
            // energy with no room about it), the SQP step restores. Without
            // rest poses the SQP alone: an evaluation costs little there,
            // and the restriction's interior-point solves made `evidence-edr`'s
            // Monte Carlo 20× slower where a direction leaves only one ray of
            // admissible speeds.
            let mut found = None;
            if !convex_steps || admissible || linear_restoration {
                let s = linear_step(&mut rows);
                if s.ok {
                    let tries = if convex_steps && admissible {
                        SQP_ENERGY_TRIES
                    } else {
                        30
                    };
                    found = search(&s.q, tries, false).map(|a| (s, a));
                }
            }
            if convex_steps && found.is_none() && (admissible || !linear_restoration) {
                // Aimed a tolerance inside from a point that gains energy;
                // from an admissible one at its own balance (within the
                // tolerance), so that it lies on the restriction.
                let margin = if admissible {
                    e0.clamp(-tol(&sol.q), tol(&sol.q))
                } else {
                    tol(&sol.q)
                };
                let restriction = maps.energy_restriction(&sol.q, margin);
                let s = qp(constraints, Some(&restriction));
                if s.ok {
                    // The restricted model promises no decrease: converged
                    // (what is left is the interior-point method's noise).
                    if admissible && chi2 - s.chi2 <= 1e-10 * (1.0 + chi2) {
                        break;
                    }
                    found = search(&s.q, 30, true).map(|a| (s, a));
                } else if !admissible {
                    let s = linear_step(&mut rows);
                    if s.ok {
                        found = search(&s.q, 30, false).map(|a| (s, a));
                    }
                }
            }
            let Some((step, (q, c2, (_, a2, c2_lin)))) = found else {
                break;
            };
            let decrease = chi2 - c2;
            let moved = (&q - &sol.q)
                .iter()
                .zip(q.iter())
                .map(|(d, x)| d.abs() / (1.0 + x.abs()))
                .fold(0.0, f64::max);
            sol = InnerSolution {
                q,
                chi2: c2,
                ..step
            };
            chi2 = c2;
            a_lin = a2;
            c_lin = c2_lin;
            if moved <= self.gn_moved || (decrease <= 1e-15 * (1.0 + chi2) && moved <= 1e-11) {
                break;
            }
            // Without the energy row χ² is the only thing a step improves:
            // where it has stopped falling, the remaining steps of a
            // linearly converging run only polish digits nobody reads.
            stalled = if decrease <= self.stall_decrease * (1.0 + chi2) {
                stalled + 1
            } else {
                0
            };
            if !energy && stalled >= 2 {
                break;
            }
        }
        sol.chi2 = chi2;
        // The answer must keep every bound and linear row, and with `energy`
        // the energy balance: a warm start from another outer point, or a
        // step that failed, can leave a point that does not. Retry from the
        // cold start once; otherwise this outer point has no admissible inner
        // block (the search moves on).
        if !chi2.is_finite() {
            sol.ok = false;
            sol.failure = Some(inner::Failure::NonFinite);
            return sol;
        }
        let admissible = inner::feasible(&sol.q, &p.inner, constraints, self.cone.as_ref())
            && (!energy || balance(&sol.q) >= -tol(&sol.q));
        if !admissible {
            if warm_started {
                self.last.borrow_mut().take();
                return self.gauss_newton(outer, a, c, constraints, energy);
            }
            // The SQP can stall outside the energy constraint far from the
            // data (found on Table 1's θ profile at φ = 85°, with the lines
            // of action fitted). Without any impulse nothing changes and no
            // energy is gained: from there, where the rows allow it, every
            // step stays admissible.
            if !from_rest {
                let mut rest = sol.q.clone();
                for (j, q) in p.inner.iter().enumerate() {
                    if matches!(
                        q.kind,
                        ParamKind::Magnitude
                            | ParamKind::Impulse(_)
                            | ParamKind::AngularImpulse(..)
                    ) {
                        rest[j] = 0.0f64.clamp(q.lower, q.upper);
                    }
                }
                if inner::feasible(&rest, &p.inner, constraints, self.cone.as_ref())
                    && (!energy || balance(&rest) >= -tol(&rest))
                {
                    return self.gauss_newton_from(outer, a, c, constraints, energy, Some(rest));
                }
            }
            sol.ok = false;
            sol.failure = Some(inner::Failure::Infeasible);
            sol.chi2 = f64::INFINITY;
            return sol;
        }
        if sol.ok && chi2.is_finite() {
            // The flags of the point itself, not of the last step's QP.
            (sol.active, sol.active_constraints) = inner::activity(&sol.q, &p.inner, constraints);
            *self.last.borrow_mut() = Some((outer.to_vec(), sol.q.clone()));
        }
        sol
    }

    /// The residuals at state `s`, the rest poses from the stand-in while
    /// `stand_in` is set (so that the stand-in stage minimises one cost).
    fn residuals(&self, s: &State) -> DVector<f64> {
        if self.stand_in.get() {
            self.problem.residuals_stand_in(s)
        } else {
            self.problem.residuals(s)
        }
    }

    fn inner_at(&self, u: &[f64]) -> InnerSolution {
        self.inner_for(&self.to_outer(u).0)
    }

    /// The inner block solved from `q` where nothing is outer.
    fn inner_from(&self, q: DVector<f64>) -> InnerSolution {
        *self.last.borrow_mut() = Some((Vec::new(), q));
        self.inner_for(&[])
    }

    /// An inner solution of a problem with nothing outer, moved off a
    /// symmetric point where the data see an impulse component only to
    /// second order. At S_t = 0 or S_b = 0 exactly (the nominal start, a
    /// grid cell at φ = 0 or ψ = 0) a measurement that depends on the
    /// component only through |S| or an energy (crush energy) has no
    /// gradient along it, and Gauss–Newton cannot leave: found by fuzzing a
    /// car into a pole with crush energy and run-out, which ended at χ² 0.31
    /// with S_b = 0 where S_b = 2.9 kN·s fits exactly; and a barrier with
    /// crush energy and |S| alone, whose exact fits form a curve along which
    /// the speed moves, but which at S_t = S_b = 0 looked like a nuisance
    /// that leaves the speed determined ("converged" where the data do not
    /// decide). Each such component is held at a tenth of |S| and the rest
    /// refitted (a free solve from there falls back: its steps resolve a
    /// direction the data leave free towards the nominal point). Where the
    /// held fit is better, the block is solved freely from it and the lower
    /// end kept; where it fits as well and a speed moved, the held point is
    /// the answer (a point of the flat set, where the identifiability
    /// analysis sees that the speeds move with it). Where the component is a
    /// true nuisance, the held fit is as good with the speeds unmoved, and
    /// the symmetric point stays.
    fn off_symmetry(&self, sol: InnerSolution, settings: &Settings) -> InnerSolution {
        let p = self.problem;
        if !sol.ok || !sol.chi2.is_finite() {
            return sol;
        }
        let size = p
            .impulse_on_vehicle2(&p.state(&[], sol.q.as_slice()))
            .norm()
            .max(1.0);
        let speeds: Vec<usize> = (0..p.inner.len())
            .filter(|&j| matches!(p.inner[j].kind, ParamKind::Speed(_)))
            .collect();
        let constraints: Vec<InnerConstraint> = p
            .inner_constraints(&[])
            .into_iter()
            .map(|(_, c)| c)
            .collect();
        // The held point as a solution of the full problem, where it is one
        // (every bound, row, the friction cone and the energy balance).
        let whole = |q: DVector<f64>, fit: &InnerSolution| -> Option<InnerSolution> {
            (inner::feasible(&q, &p.inner, &constraints, self.cone.as_ref())
                && !self.energy_gained(&[], &q))
            .then(|| {
                let (active, active_constraints) = inner::activity(&q, &p.inner, &constraints);
                InnerSolution {
                    q,
                    chi2: fit.chi2,
                    active,
                    active_constraints,
                    ..fit.clone()
                }
            })
        };
        let mut best = sol;
        for (j, b) in p.inner.iter().enumerate() {
            if !matches!(b.kind, ParamKind::Impulse(1) | ParamKind::Impulse(2))
                || best.q[j].abs() > 1e-9 * size
            {
                continue;
            }
            let value = (0.1 * size).clamp(b.lower, b.upper);
            let held = p.with_fixed(b.kind, value);
            // A held problem without the rows that need every component in
            // the block (the friction cone; S_t of a held azimuth) would test
            // another problem.
            if (self.cone.is_some() && held.inner_cone().is_none())
                || (p.held_azimuth.is_some() && b.kind == ParamKind::Impulse(1))
            {
                continue;
            }
            let cost = OuterCost::new(&held, settings);
            let mut rest = best.q.clone().remove_row(j);
            *cost.last.borrow_mut() = Some((Vec::new(), rest.clone()));
            let fit = cost.inner_for(&[]);
            self.evaluations
                .set(self.evaluations.get() + cost.evaluations.get());
            self.qp_solves
                .set(self.qp_solves.get() + cost.qp_solves.get());
            if !fit.ok || !fit.chi2.is_finite() {
                continue;
            }
            rest.copy_from(&fit.q);
            let Some(at) = whole(rest.insert_row(j, value), &fit) else {
                continue;
            };
            if fit.chi2 < best.chi2 - 1e-9 * (1.0 + best.chi2) {
                // Freed from there; the held point where that ends higher.
                let end = self.inner_from(at.q.clone());
                best = if end.ok && end.chi2.is_finite() && end.chi2 < at.chi2 {
                    end
                } else {
                    at
                };
                continue;
            }
            // A speed moved by more than the inner block's convergence
            // leaves behind (10⁻⁴ relative: the flat sets found moved it by
            // tenths of m/s) at the same χ².
            let moved = speeds
                .iter()
                .any(|&i| (at.q[i] - best.q[i]).abs() > 1e-4 * (1.0 + best.q[i].abs()));
            if moved && at.chi2 <= best.chi2 + 1e-6 * (1.0 + best.chi2) {
                best = at;
            }
        }
        *self.last.borrow_mut() = Some((Vec::new(), best.q.clone()));
        best
    }

    fn chi2(&self, u: &[f64]) -> f64 {
        let (outer, excess) = self.to_outer(u);
        let sol = self.inner_for(&outer);
        let chi2 = if sol.ok && sol.chi2.is_finite() {
            sol.chi2
        } else {
            1e300
        };
        if chi2 < 1e300 && excess == 0.0 && !self.screening.get() && !self.stand_in.get() {
            let mut best = self.best.borrow_mut();
            if best.as_ref().is_none_or(|(_, b)| chi2 < b.chi2) {
                *best = Some((u.to_vec(), sol));
            }
        }
        chi2 + (1.0 + chi2) * 1e6 * excess
    }
}

/// How the inner Gauss–Newton with rest poses restores a start that gains
/// energy: the energy constraint is not convex, so the two restorations can
/// end on different local optima of its boundary (found by fuzzing rest poses
/// alone with a restitution given: χ² 3.238 by the convex restriction, 3.184
/// by the SQP step), and both are run and the better kept.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Restoration {
    /// Both, from the top-level call.
    Both,
    /// By the SQP step alone (the energy linearised).
    Linear,
    /// By the convex restriction, the SQP step where it is empty.
    Convex,
}

/// argmin's executor takes its problem by value; this lends it the shared cost.
struct Lent<'a, 'b>(&'a OuterCost<'b>);

impl CostFunction for Lent<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Self::Param) -> Result<f64, Error> {
        Ok(self.0.chi2(u))
    }
}

/// Runs Nelder–Mead from `start` with simplex edges `steps` (unit coordinates).
fn local(
    cost: &OuterCost,
    start: &[f64],
    steps: &[f64],
    settings: &Settings,
    counters: &mut Counters,
) -> (Vec<f64>, f64) {
    local_to(cost, start, steps, settings, counters, LOCAL_SD)
}

/// Nelder–Mead's stopping rule in [`local`]: the simplex's costs agree to
/// this fraction of the cost's scale `1 + χ²`. An absolute tolerance below
/// the rounding of χ² itself (χ² ≳ 1 has an ulp of 10⁻¹⁶ relative) is never
/// met and runs every local search to its iteration limit.
const LOCAL_SD: f64 = 1e-14;

/// The same in the polish of a Levenberg–Marquardt answer: a thousandth of
/// [`CONVERGED_IMPROVEMENT`], far below the improvement the verdict on
/// convergence tests (with `Settings::polish_iterations_per_dim`, and the
/// verdict of a capped run scaled, [`polish_capped`]).
const POLISH_SD: f64 = 1e-3 * CONVERGED_IMPROVEMENT;

/// [`local`] with the stopping rule's fraction `sd`.
fn local_to(
    cost: &OuterCost,
    start: &[f64],
    steps: &[f64],
    settings: &Settings,
    counters: &mut Counters,
    sd: f64,
) -> (Vec<f64>, f64) {
    let d = start.len();
    let per_dim = if cost.problem.rest_models.iter().any(Option::is_some) {
        settings.rest_iterations_per_dim
    } else {
        settings.iterations_per_dim
    };
    let max_iters = per_dim * d as u64;
    let mut simplex = vec![start.to_vec()];
    for j in 0..d {
        let mut v = start.to_vec();
        // Step inwards so the initial simplex lies in the box.
        v[j] += if start[j] + steps[j] <= 1.0 {
            steps[j]
        } else {
            -steps[j]
        };
        simplex.push(v);
    }
    let scale = 1.0 + cost.chi2(start).min(1e4);
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(sd * scale)
        .expect("a positive tolerance is valid");
    counters.local_runs += 1;
    match Executor::new(Lent(cost), solver)
        .configure(|s| s.max_iters(max_iters))
        .run()
    {
        Ok(res) => {
            let state = res.state();
            counters.iterations += state.get_iter();
            let best = state
                .get_best_param()
                .cloned()
                .unwrap_or_else(|| start.to_vec());
            (best, state.get_best_cost())
        }
        Err(_) => (start.to_vec(), cost.chi2(start)),
    }
}

/// Grid cell centres in unit coordinates, `n` per dimension, in row-major order.
fn grid(d: usize, n: usize) -> Vec<Vec<usize>> {
    let total = n.pow(d as u32);
    (0..total)
        .map(|mut k| {
            (0..d)
                .map(|_| {
                    let i = k % n;
                    k /= n;
                    i
                })
                .collect()
        })
        .collect()
}

impl<'a> OuterCost<'a> {
    fn new(problem: &'a Problem, settings: &Settings) -> Self {
        OuterCost {
            problem,
            y: problem.measured(),
            sigma: problem.sigmas(),
            nonlinear: problem.has_nonlinear_inner(),
            cone: problem.inner_cone(),
            last: RefCell::new(None),
            best: RefCell::new(None),
            inversions: Default::default(),
            evaluations: Cell::new(0),
            qp_solves: Cell::new(0),
            screening: Cell::new(false),
            stand_in: Cell::new(false),
            restoration: Cell::new(Restoration::Both),
            gn_moved: if problem.rest_models.iter().any(Option::is_some) {
                settings.rest_inner_step_tolerance
            } else {
                settings.inner_step_tolerance
            },
            gn_steps: settings.inner_steps,
            screen_steps: settings.screen_inner_steps,
            // Elsewhere the outer search differentiates the inner optimum,
            // which must then be converged to the step tolerance (the stall
            // rule there made Table 1 1.8x and evidence-edr's Monte Carlo
            // 3.6x slower: a noisier outer cost, more outer iterations).
            stall_decrease: if problem.rest_models.iter().any(Option::is_some) {
                settings.inner_stall_decrease
            } else {
                f64::NEG_INFINITY
            },
            rest_starts: settings.rest_starts,
        }
    }

    /// Unit coordinates of outer parameter values.
    fn to_unit(&self, outer: &[f64]) -> Vec<f64> {
        self.problem
            .outer
            .iter()
            .zip(outer)
            .map(|(p, x)| {
                if p.upper > p.lower {
                    ((x - p.lower) / (p.upper - p.lower)).clamp(0.0, 1.0)
                } else {
                    0.5
                }
            })
            .collect()
    }
}

/// How the local runs of [`search_with`] go.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Local {
    /// Levenberg–Marquardt on the projected residuals from each start, then
    /// one short Nelder–Mead polish of the best; Nelder–Mead where LM does
    /// not settle (the product path; with rest poses, see the module
    /// documentation).
    LevenbergMarquardt,
    /// Nelder–Mead from each start and two restarts (the earlier search,
    /// kept as a slow test oracle).
    NelderMead,
}

/// Searches the outer parameters of `problem`: global scan over the unknowns,
/// local runs from the best distinct cells, refinement.
pub fn search(problem: &Problem, settings: &Settings) -> Search {
    search_with(problem, settings, Local::LevenbergMarquardt)
}

/// [`search`] with the local method chosen.
///
/// In the Cartesian parameterisation the energy balance is bilinear in
/// (speeds, S) and not concave, so its SQP in the inner block can stall
/// where a direction the data leave free (a binormal impulse nothing
/// measures) runs into it. Where the answer holds the energy constraint, or
/// none is admissible, the angular form of the same problem (direction
/// outer, where that SQP is over speeds and |S| alone) is searched too and
/// the better admissible answer kept (`docs/inverse.md`, "Parameterisation").
pub fn search_with(problem: &Problem, settings: &Settings, method: Local) -> Search {
    let found = search_in(problem, settings, method);
    if !needs_angular(problem, &found) {
        return found;
    }
    let angular = problem.angular();
    // With rest poses every evaluation simulates trajectories and the
    // Cartesian inner block was started on every turn count: the angular
    // form is refined from the Cartesian answer's direction, not searched
    // over the whole sphere (`docs/trajectory.md`, "Starts from the
    // inverted trajectories").
    let other = if rest_problem(problem) && found.inner.ok {
        let state = problem.state(&found.outer, found.inner.q.as_slice());
        let (from, q) = angular.values(&state);
        refine_in(&angular, settings, &from, Some(DVector::from_vec(q)))
    } else {
        search_in(&angular, settings, method)
    };
    better(problem, &angular, found, other)
}

/// Whether a Cartesian answer must be checked in the angular form: where
/// none is admissible, or where it holds the energy constraint and the
/// angular form is searched over the whole sphere of directions. With rest
/// poses the angular form would only be refined from the Cartesian answer's
/// direction, and the Cartesian inner block's steps are convex restrictions
/// of the energy constraint that keep it and lower χ² (a convex–concave
/// procedure), so its end is already a local optimum of the same problem;
/// at a fixed direction the energy boundary can be degenerate (one ray of
/// speeds and |S|, as with a restitution given), where the angular form's
/// SQP crawls (`docs/inverse.md`, "The energy constraint").
fn needs_angular(problem: &Problem, found: &Search) -> bool {
    problem.cartesian
        && (!found.inner.ok
            || (found.energy_active && !rest_problem(problem) && !scene_cartesian(problem)))
}

/// The better admissible of a Cartesian answer and an angular one, as an
/// answer of the Cartesian problem.
fn better(problem: &Problem, angular: &Problem, cartesian: Search, other: Search) -> Search {
    let improves = other.inner.ok
        && (!cartesian.inner.ok || other.inner.chi2 < cartesian.inner.chi2 * (1.0 - 1e-12));
    if !improves {
        let mut c = cartesian;
        c.counters = add(c.counters, other.counters);
        return c;
    }
    let counters = add(cartesian.counters, other.counters);
    let convert = |outer: &[f64], sol: &InnerSolution| -> (Vec<f64>, InnerSolution) {
        let state = angular.state(outer, sol.q.as_slice());
        let (o, q) = problem.values(&state);
        let active = problem
            .inner
            .iter()
            .map(|p| match p.kind {
                ParamKind::Impulse(_) => {
                    let v = state.get(p.kind);
                    v <= p.lower || v >= p.upper
                }
                k => angular
                    .inner
                    .iter()
                    .position(|a| a.kind == k)
                    .is_some_and(|j| sol.active[j]),
            })
            .collect();
        (
            o,
            InnerSolution {
                q: DVector::from_vec(q),
                active,
                ..sol.clone()
            },
        )
    };
    let (outer, inner) = convert(&other.outer, &other.inner);
    let outer_active = problem
        .outer
        .iter()
        .map(|p| {
            angular
                .outer
                .iter()
                .position(|a| a.kind == p.kind)
                .is_some_and(|j| other.outer_active[j])
        })
        .collect();
    let alternatives = other
        .alternatives
        .iter()
        .map(|(o, sol)| convert(o, sol))
        .collect();
    Search {
        outer,
        inner,
        outer_active,
        alternatives,
        counters,
        ..other
    }
}

fn add(a: Counters, b: Counters) -> Counters {
    Counters {
        evaluations: a.evaluations + b.evaluations,
        qp_solves: a.qp_solves + b.qp_solves,
        local_runs: a.local_runs + b.local_runs,
        iterations: a.iterations + b.iterations,
    }
}

/// [`search_with`] in the problem's own parameterisation.
fn search_in(problem: &Problem, settings: &Settings, method: Local) -> Search {
    let cost = OuterCost::new(problem, settings);
    // Nothing outer (headings known, the impulse Cartesian): the inner
    // block alone is the problem, solved exactly; with scene evidence from
    // several starts.
    if problem.outer.is_empty() {
        if scene_cartesian(problem) {
            return scene_search(&cost, settings);
        }
        return finish(&cost, Vec::new(), true, Counters::default());
    }
    // Starts from the momentum balance where the problem has one
    // ([`physics_starts`]); the grid where their answer does not explain
    // the data, the better of both kept.
    let mut twin_effort = Counters::default();
    if method == Local::LevenbergMarquardt && settings.physics_starts {
        let (starts, effort) = physics_starts(&cost, settings);
        twin_effort = effort;
        if let Some(starts) = starts {
            let cell = scan_cell(problem, settings);
            let found = search_from(&cost, settings, method, &starts, cell, twin_effort);
            if explains(problem, settings, &found) {
                return found;
            }
            // The grid search as it runs without the physics starts, on a
            // cost of its own (no warm start or best pair carried over), and
            // its answer unless the physics one is converged and lower by
            // more than the polish's verdict can see.
            let grid_cost = OuterCost::new(problem, settings);
            let (starts, cell) = scan(&grid_cost, settings);
            let grid = search_from(
                &grid_cost,
                settings,
                method,
                &starts,
                cell,
                Counters::default(),
            );
            let counters = add(found.counters, grid.counters);
            let physics_better = found.inner.ok
                && found.converged
                && (!grid.inner.ok
                    || found.inner.chi2
                        < grid.inner.chi2 - CONVERGED_IMPROVEMENT * (1.0 + grid.inner.chi2));
            let (mut kept, other) = if physics_better {
                (found, grid)
            } else {
                (grid, found)
            };
            // Either search's other minima within Δχ² = 3.84 of the kept
            // answer are its alternatives.
            let best = kept.inner.chi2;
            let extra: Vec<(Vec<f64>, InnerSolution)> = std::iter::once((other.outer, other.inner))
                .chain(other.alternatives)
                .filter(|(o, sol)| {
                    sol.ok
                        && sol.chi2 <= best + super::stats::DELTA_CHI2_1_95
                        && *o != kept.outer
                        && kept.alternatives.iter().all(|(a, _)| a != o)
                })
                .collect();
            kept.alternatives.extend(extra);
            kept.counters = counters;
            return kept;
        }
    }
    let (starts, cell) = scan(&cost, settings);
    search_from(&cost, settings, method, &starts, cell, twin_effort)
}

/// Whether a search's answer explains the data: admissible, converged, and
/// with a χ² the model would not be rejected for (`Settings::reject_p_value`
/// on the degrees of freedom of its unknowns, at least one).
fn explains(problem: &Problem, settings: &Settings, found: &Search) -> bool {
    let unknowns = problem.outer.len() + problem.inner.len();
    let dof = problem.measurements.len().saturating_sub(unknowns).max(1);
    found.inner.ok
        && found.converged
        && super::stats::chi2_upper_quantile(settings.reject_p_value, dof)
            .is_some_and(|limit| found.inner.chi2 <= limit)
}

/// The width of a cell of [`scan`]'s grid in unit coordinates.
fn scan_cell(problem: &Problem, settings: &Settings) -> f64 {
    let d = problem.outer.iter().filter(|p| p.scan).count();
    1.0 / settings.grid_points[d.clamp(2, 4) - 2] as f64
}

/// Starts of the outer search from the momentum balance, where the problem
/// fits lines of action ([`Problem::translational`]): that twin, with only
/// the headings outer, is searched (its own scan over the headings, local
/// runs from the scan's grid-local minima, [`grid_minima`]), and each of its distinct local minima within Δχ² = 25 of
/// its best gives the headings and the impulse direction of one start, in
/// order of their χ². The closed forms (both speeds from the 2×2
/// momentum balance; with a heading unknown the two roots of the |S|
/// quadratic) are these minima where the data determine them exactly; the
/// twin finds them with noise, missing components and bounds alike
/// (`docs/inverse.md`, "Starts from the momentum balance"). `None` where
/// there is no twin, none of its minima is admissible, or the twin itself
/// does not determine its speeds and headings (a direction of its
/// unknowns the data leave free moves them: the full problem may then have
/// several minima along it, which the grid covers). With the twin's effort:
/// its evaluations and inner solves added to `cost`'s, its local runs and
/// iterations returned, whether or not it gave starts.
fn physics_starts(cost: &OuterCost, settings: &Settings) -> (Option<Vec<Vec<f64>>>, Counters) {
    let mut counters = Counters::default();
    let Some(twin) = cost.problem.translational() else {
        return (None, counters);
    };
    let tcost = OuterCost::new(&twin, settings);
    let starts = twin_starts(cost, &twin, &tcost, settings, &mut counters);
    // The search's own cost counts from here: the twin's effort on top.
    cost.evaluations
        .set(cost.evaluations.get() + tcost.evaluations.get());
    cost.qp_solves
        .set(cost.qp_solves.get() + tcost.qp_solves.get());
    (starts, counters)
}

/// [`physics_starts`]' search of the twin `twin` (its cost `tcost`) and the
/// starts of `cost`'s problem from its minima.
fn twin_starts(
    cost: &OuterCost,
    twin: &Problem,
    tcost: &OuterCost,
    settings: &Settings,
    counters: &mut Counters,
) -> Option<Vec<Vec<f64>>> {
    let problem = cost.problem;
    // The closed form where it applies ([`momentum::one_heading_roots`]):
    // every exact solution of the balance is a start, whatever its χ² in
    // the rows it leaves to the fit (at most four, each one cheap run).
    let roots = momentum::one_heading_roots(twin);
    let exact = roots.is_some();
    let ends: Vec<(Vec<f64>, InnerSolution)> = if twin.outer.is_empty() {
        vec![(Vec::new(), tcost.inner_for(&[]))]
    } else if let Some(roots) = roots {
        roots
            .iter()
            .map(|s| {
                let (outer, q) = twin.values(s);
                let sol = InnerSolution {
                    q: DVector::from_vec(q),
                    chi2: twin.residuals(s).norm_squared(),
                    active: vec![false; twin.inner.len()],
                    active_constraints: Vec::new(),
                    used_qp: false,
                    ok: true,
                    failure: None,
                };
                (outer, sol)
            })
            .collect()
    } else {
        let (starts, cell) = scan_with(tcost, settings, true);
        let (_, minima) = local_runs(
            tcost,
            settings,
            Local::LevenbergMarquardt,
            &starts,
            cell,
            counters,
        );
        minima
            .into_iter()
            .map(|(u, _)| {
                let (outer, _) = tcost.to_outer(&u);
                let sol = tcost.inner_for(&outer);
                (outer, sol)
            })
            .collect()
    };
    let mut ends: Vec<(Vec<f64>, InnerSolution)> = ends
        .into_iter()
        .filter(|(_, sol)| sol.ok && sol.chi2.is_finite())
        .collect();
    ends.sort_by(|a, b| a.1.chi2.total_cmp(&b.1.chi2));
    let (best_outer, best_sol) = ends.first()?;
    let best = best_sol.chi2;
    // The twin must determine its speeds and headings at its best minimum
    // (nuisance directions, such as S_b nothing measures, may stay free).
    let state = twin.state(best_outer, best_sol.q.as_slice());
    let free: Vec<ParamKind> = twin
        .outer
        .iter()
        .chain(&twin.inner)
        .map(|q| q.kind)
        .collect();
    let interest: Vec<ParamKind> = free
        .iter()
        .copied()
        .filter(|k| matches!(k, ParamKind::Speed(_) | ParamKind::Heading(_)))
        .collect();
    let lin = super::uncertainty::linearize(
        twin,
        &state,
        &free,
        &[],
        &interest,
        settings.identifiability_ratio,
    );
    if lin.null_direction.is_some() {
        return None;
    }
    let mut starts: Vec<Vec<f64>> = Vec::new();
    for (outer, sol) in &ends {
        if sol.chi2 > best + 25.0 && !exact {
            break;
        }
        let state = twin.state(outer, sol.q.as_slice());
        let (o, _) = problem.values(&state);
        let u = cost.to_unit(&o);
        let distinct = starts.iter().all(|s| {
            s.iter()
                .zip(&u)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
                > 1e-3
        });
        if distinct && o.iter().all(|x| x.is_finite()) {
            starts.push(u);
        }
        if starts.len() >= settings.starts {
            break;
        }
    }
    (!starts.is_empty()).then_some(starts)
}

/// The local runs of the search from `starts` (unit coordinates): each
/// start's end, the best of them (with whether its run settled) and every
/// end that counts as a local minimum, with their χ².
#[allow(clippy::type_complexity)]
fn local_runs(
    cost: &OuterCost,
    settings: &Settings,
    method: Local,
    starts: &[Vec<f64>],
    cell: f64,
    counters: &mut Counters,
) -> (Option<(Vec<f64>, f64, bool)>, Vec<(Vec<f64>, f64)>) {
    let problem = cost.problem;
    let steps = local_steps(problem, cell);
    let mut best: Option<(Vec<f64>, f64, bool)> = None;
    let mut minima: Vec<(Vec<f64>, f64)> = Vec::new();
    let has_rest = problem.rest_models.iter().any(Option::is_some);
    for start in starts {
        let (u, c, settled) = match method {
            Local::LevenbergMarquardt if has_rest => rest_local(cost, start, settings, counters),
            Local::LevenbergMarquardt => {
                match levenberg_marquardt(cost, start, settings.lm_iterations, counters) {
                    Some(u) => {
                        let c = cost.chi2(&u);
                        (u, c, true)
                    }
                    None => {
                        let (u, c) = local(cost, start, &steps, settings, counters);
                        (u, c, false)
                    }
                }
            }
            Local::NelderMead => {
                let (u, c) = local(cost, start, &steps, settings, counters);
                (u, c, false)
            }
        };
        // With rest poses an unsettled run ends where it stopped, not at a
        // minimum: it is no alternative answer.
        if settled || !has_rest {
            minima.push((u.clone(), c));
        }
        if best.as_ref().is_none_or(|(_, bc, _)| c < *bc) {
            best = Some((u, c, settled));
        }
    }
    (best, minima)
}

/// Nelder–Mead's initial steps in unit coordinates: half a grid cell for a
/// scanned unknown, 1/16 for one with a prior.
fn local_steps(problem: &Problem, cell: f64) -> Vec<f64> {
    (0..problem.outer.len())
        .map(|j| {
            if problem.outer[j].scan {
                0.5 * cell
            } else {
                1.0 / 16.0
            }
        })
        .collect()
}

/// The local runs from `starts` and the polish of the best: the search's
/// answer, its alternatives within Δχ² = 3.84; `counters` carried in.
fn search_from(
    cost: &OuterCost,
    settings: &Settings,
    method: Local,
    starts: &[Vec<f64>],
    cell: f64,
    counters: Counters,
) -> Search {
    let problem = cost.problem;
    let mut counters = counters;
    let steps = local_steps(problem, cell);
    let has_rest = problem.rest_models.iter().any(Option::is_some);
    let (best, minima) = local_runs(cost, settings, method, starts, cell, &mut counters);
    let (u, c, settled) = best.expect("the search has at least one start");
    let near: Vec<Vec<f64>> = minima
        .into_iter()
        .filter(|(v, cv)| *cv <= c + super::stats::DELTA_CHI2_1_95 && *v != u)
        .map(|(v, _)| v)
        .collect();
    let small: Vec<f64> = steps.iter().map(|s| 0.1 * s).collect();
    let mut found = match method {
        // With rest poses, a Levenberg–Marquardt answer that converged is
        // the answer: the polish costs as much as the search (each
        // evaluation simulates the trajectories), and the rest rows are
        // smooth (`docs/trajectory.md`, "Integration"). One that did not
        // is polished as below.
        Local::LevenbergMarquardt if has_rest && settled => finish(cost, u, true, counters),
        // One that did not settle is polished, and converged only where a
        // Levenberg–Marquardt run from the polished point settles: a tiny
        // simplex that barely moves certifies nothing.
        Local::LevenbergMarquardt if has_rest => {
            let restarts = Settings {
                restarts: 1,
                ..settings.clone()
            };
            let tiny: Vec<f64> = small.iter().map(|s| 0.1 * s).collect();
            let polished = polish(cost, u, c, &tiny, &restarts, counters);
            let mut counters = polished.counters;
            let from = cost.to_unit(&polished.outer);
            match levenberg_marquardt_run(cost, &from, settings.lm_iterations, &mut counters) {
                Some((v, true)) => finish(cost, v, true, counters),
                _ => Search {
                    converged: false,
                    counters,
                    ..polished
                },
            }
        }
        // A settled answer at a smooth interior minimum is certified by
        // its Gauss–Newton model ([`smooth_minimum`]): no polish.
        Local::LevenbergMarquardt
            if settled && settings.certify_smooth_minima && smooth_minimum(cost, &u) =>
        {
            finish(cost, u, true, counters)
        }
        // One Nelder–Mead polish with a small simplex certifies the LM
        // answer (a kink of the cost, a constraint switching on, where LM's
        // local model is wrong) and says whether the search converged.
        Local::LevenbergMarquardt => {
            let restarts = Settings {
                restarts: 1,
                ..settings.clone()
            };
            let tiny: Vec<f64> = small.iter().map(|s| 0.1 * s).collect();
            let restarts = Settings {
                iterations_per_dim: settings.polish_iterations_per_dim,
                ..restarts
            };
            polish_capped(
                cost,
                u,
                c,
                &tiny,
                &restarts,
                counters,
                POLISH_SD,
                Some(settings.iterations_per_dim),
            )
        }
        Local::NelderMead => polish(cost, u, c, &small, settings, counters),
    };
    let best_chi2 = found.inner.chi2;
    found.alternatives = near
        .iter()
        .filter_map(|v| {
            let (outer, _) = cost.to_outer(v);
            let sol = cost.inner_for(&outer);
            (sol.ok && sol.chi2 <= best_chi2 + super::stats::DELTA_CHI2_1_95)
                .then_some((outer, sol))
        })
        .collect();
    found
}

/// Whether the settled Levenberg–Marquardt answer `u` is a minimum that
/// the Nelder–Mead polish cannot improve by [`CONVERGED_IMPROVEMENT`], by
/// its Gauss–Newton model: every prediction affine in the inner block (one
/// least-squares solve per outer point, no Gauss–Newton of its own that
/// could end on another branch), no friction cone on the outer direction,
/// no outer parameter on its bound, and at `u` no inner bound, row or
/// energy balance holding with equality; so near `u` the inner solution is
/// a smooth function of the outer parameters and so is χ² (variable
/// projection, Golub & Pereyra 1973). There the projected Jacobian `J` at
/// the inner optimum gives the exact gradient (Kaufman's form, [`Projected`])
/// and the Gauss–Newton step `δ = (JᵀJ)⁻¹Jᵀr` the decrease its model
/// promises, `rᵀJδ`; `J` must have full rank (the outer parameters
/// determined), `δ` stay inside the box, and the promise be at most
/// [`CONVERGED_IMPROVEMENT`]`·(1 + χ²)`. The polish exists for the other
/// points: kinks where a constraint switches, bounds, flat valleys.
fn smooth_minimum(cost: &OuterCost, u: &[f64]) -> bool {
    let p = cost.problem;
    if cost.nonlinear
        || p.friction.is_some()
        || p.rest_models.iter().any(Option::is_some)
        || u.iter().any(|x| *x <= 1e-9 || *x >= 1.0 - 1e-9)
    {
        return false;
    }
    let projected = Projected::new(cost);
    let Some((r, sol)) = projected.solve(u) else {
        return false;
    };
    if sol.used_qp || sol.active.iter().any(|a| *a) || projected.constrained(u, &sol) {
        return false;
    }
    let Ok(j) = projected.jacobian(&u.to_vec()) else {
        return false;
    };
    let g = j.transpose() * &r;
    let Some(normal) = (j.transpose() * &j).cholesky() else {
        return false;
    };
    let step = normal.solve(&g);
    let promised = g.dot(&step);
    let inside = u
        .iter()
        .zip(step.iter())
        .all(|(x, d)| (0.0..=1.0).contains(&(x - d)));
    promised.is_finite() && inside && promised <= CONVERGED_IMPROVEMENT * (1.0 + r.norm_squared())
}

/// The global scan of `cost`'s problem: the grid over the scanned outer
/// unknowns, inputs with priors at their values, ranked by the screened χ²,
/// and the best cells at Chebyshev distance ≥ 2 from each other taken as
/// starts (`Settings::starts`, unit coordinates); with the cell width.
fn scan(cost: &OuterCost, settings: &Settings) -> (Vec<Vec<f64>>, f64) {
    scan_with(cost, settings, false)
}

/// [`scan`]; with `minima_only` the starts are only cells that are local
/// minima of the grid (no neighbour at Chebyshev distance 1 lower, ties
/// broken by the cells' index vectors, compared lexicographically as the
/// ranking below does): one start per valley the grid resolves, where
/// [`scan`] takes the best cells two apart, several of them on the slopes
/// of one valley.
fn scan_with(cost: &OuterCost, settings: &Settings, minima_only: bool) -> (Vec<Vec<f64>>, f64) {
    let problem = cost.problem;
    let nominal = cost.to_unit(
        &problem
            .outer
            .iter()
            .map(|p| problem.fixed.get(p.kind))
            .collect::<Vec<_>>(),
    );
    let scan: Vec<usize> = (0..problem.outer.len())
        .filter(|&j| problem.outer[j].scan)
        .collect();
    let d = scan.len();
    let n = settings.grid_points[d.clamp(2, 4) - 2];
    let cell = 1.0 / n as f64;
    let centre = |idx: &[usize]| -> Vec<f64> {
        let mut u = nominal.clone();
        for (&j, &i) in scan.iter().zip(idx) {
            u[j] = (i as f64 + 0.5) * cell;
        }
        u
    };

    // 1. Global scan over the unknowns; inputs with priors sit at their values.
    cost.screening.set(true);
    let mut table: Vec<(f64, Vec<usize>)> = grid(d, n)
        .into_iter()
        .map(|idx| (cost.chi2(&centre(&idx)), idx))
        .collect();
    cost.screening.set(false);
    // A screened Gauss–Newton solution is no warm start for an exact one.
    cost.last.borrow_mut().take();
    if minima_only {
        let keep = grid_minima(&table, d, n);
        table = table
            .into_iter()
            .zip(keep)
            .filter_map(|(cell, k)| k.then_some(cell))
            .collect();
    }
    // Stable order: cost, then index vector, so ties never depend on anything else.
    table.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.1.cmp(&b.1)));

    // 2. Distinct starts: Chebyshev distance ≥ 2 cells from every start taken.
    let mut starts: Vec<Vec<usize>> = Vec::new();
    for (_, idx) in &table {
        if starts.len() >= settings.starts {
            break;
        }
        let far = starts.iter().all(|s| {
            s.iter()
                .zip(idx)
                .map(|(a, b)| a.abs_diff(*b))
                .max()
                .unwrap_or(0)
                >= 2
        });
        if far {
            starts.push(idx.clone());
        }
    }

    let starts: Vec<Vec<f64>> = starts.iter().map(|s| centre(s)).collect();

    (starts, cell)
}

/// Which cells of a grid `table` (cost and index of every cell of the
/// `n`-point grid in `d` dimensions, in [`grid`]'s order) are local minima:
/// no neighbour at Chebyshev distance 1 comes first in the order cost, then
/// index vector (lexicographic, as [`scan`] ranks: a total order, so a flat
/// stretch has one minimum, its first cell, and every grid has one). Two
/// valleys inside one cell look like one: with a 179° heading window the
/// twin's 13 cells are 27.5° wide, and a review found a twin whose two
/// |S| roots shared a cell and lost its best minimum (the full problem's
/// run still reached it; where |S| and both velocities are measured the
/// closed form, `momentum`, replaces this scan).
fn grid_minima(table: &[(f64, Vec<usize>)], d: usize, n: usize) -> Vec<bool> {
    let linear = |idx: &[usize]| idx.iter().rev().fold(0, |k, &i| k * n + i);
    let first = |a: &(f64, Vec<usize>), b: &(f64, Vec<usize>)| {
        a.0.total_cmp(&b.0).then_with(|| a.1.cmp(&b.1)).is_lt()
    };
    let offsets = grid(d, 3);
    table
        .iter()
        .map(|cell| {
            offsets.iter().all(|off| {
                let mut nb = cell.1.clone();
                for (x, o) in nb.iter_mut().zip(off) {
                    match (*x + o).checked_sub(1) {
                        Some(v) if v < n => *x = v,
                        // Beyond the grid's edge: no neighbour there.
                        _ => return true,
                    }
                }
                nb == cell.1 || !first(&table[linear(&nb)], cell)
            })
        })
        .collect()
}

/// The search where nothing is outer and the inner block holds scene
/// evidence ([`scene_cartesian`]): Gauss–Newton of the inner block from its
/// nominal start and from the best directions of the angular form's global
/// scan (each cell's screened inner solution, the impulse turned into
/// Cartesian components), the best admissible end the answer. The angular
/// form's own search ran local outer runs from the same cells; here each
/// run moves the direction within the inner block, and the answer is one
/// inner solve that every refit can start from.
fn scene_search(cost: &OuterCost, settings: &Settings) -> Search {
    let problem = cost.problem;
    let angular = problem.angular();
    let screen = OuterCost::new(&angular, settings);
    let (cells, _) = scan(&screen, settings);
    screen.screening.set(true);
    let starts: Vec<DVector<f64>> = cells
        .iter()
        .filter_map(|u| {
            screen.last.borrow_mut().take();
            let (outer, _) = screen.to_outer(u);
            let sol = screen.inner_for(&outer);
            (sol.ok && sol.chi2.is_finite()).then(|| {
                let s = angular.state(&outer, sol.q.as_slice());
                DVector::from_vec(problem.values(&s).1)
            })
        })
        .collect();
    screen.screening.set(false);
    let mut ends = vec![cost.inner_for(&[])];
    for q in &starts {
        ends.push(cost.inner_from(q.clone()));
    }
    let counters = Counters {
        local_runs: ends.len(),
        ..Counters::default()
    };
    let admissible = |s: &InnerSolution| s.ok && s.chi2.is_finite();
    // The first end within round-off of the lowest χ² (the nominal start's
    // first): where a direction is a nuisance its ends differ by round-off
    // alone, and the choice must not depend on it.
    let lowest = ends
        .iter()
        .filter(|s| admissible(s))
        .map(|s| s.chi2)
        .fold(f64::INFINITY, f64::min);
    let best = ends
        .iter()
        .position(|s| admissible(s) && s.chi2 <= lowest + 1e-9 * (1.0 + lowest));
    let Some(best) = best else {
        return finish_with(cost, Vec::new(), ends.swap_remove(0), true, counters);
    };
    let chosen = cost.off_symmetry(ends[best].clone(), settings);
    let scale = 1.0 + chosen.q.amax();
    // Other minima within 3.84: neither the answer, nor the end it was
    // moved from (other starts stop at the same symmetric point), nor one
    // taken already.
    let mut taken = vec![chosen.q.clone(), ends[best].q.clone()];
    let mut alternatives = Vec::new();
    for s in &ends {
        if admissible(s)
            && s.chi2 <= chosen.chi2 + super::stats::DELTA_CHI2_1_95
            && taken.iter().all(|q| (&s.q - q).amax() > 1e-6 * scale)
        {
            taken.push(s.q.clone());
            alternatives.push((Vec::new(), s.clone()));
        }
    }
    let mut found = finish_with(cost, Vec::new(), chosen, true, counters);
    // `finish_with` counts this cost's solves; the scan's come on top.
    found.counters.evaluations += screen.evaluations.get();
    found.counters.qp_solves += screen.qp_solves.get();
    found.alternatives = alternatives;
    found
}

/// One local run where rest poses are measured (`docs/trajectory.md`, "The
/// search with rest poses"): Levenberg–Marquardt on the straight-line
/// stand-in (no trajectory simulated), then, from where it converged (else
/// from `start`), on the trajectories. Returns the last point, its exact χ²
/// and whether the second run converged; no Nelder–Mead run (one per start
/// cost ~10⁵ simulations): an unsettled run ends where it stopped.
fn rest_local(
    cost: &OuterCost,
    start: &[f64],
    settings: &Settings,
    counters: &mut Counters,
) -> (Vec<f64>, f64, bool) {
    cost.last.borrow_mut().take();
    cost.stand_in.set(true);
    let near = levenberg_marquardt(cost, start, settings.lm_iterations, counters);
    cost.stand_in.set(false);
    // A stand-in solution is no warm start for an exact one.
    cost.last.borrow_mut().take();
    let from = near.unwrap_or_else(|| start.to_vec());
    let (u, settled) = levenberg_marquardt_run(cost, &from, settings.lm_iterations, counters)
        .unwrap_or((from, false));
    let c = cost.chi2(&u);
    (u, c, settled)
}

/// Refines the outer parameters from `start` (outer values, SI), no global
/// scan: for Monte Carlo samples and profile points, whose optimum is near a
/// known one. Levenberg–Marquardt on the projected residuals first (a few
/// dozen evaluations from a warm start); where it does not settle, the
/// Nelder–Mead local run and restarts of [`search`].
pub fn refine(problem: &Problem, settings: &Settings, start: &[f64]) -> Search {
    refine_with(problem, settings, start, None)
}

/// [`refine`] with the known optimum `near` (a full state): where the
/// angular form must be searched too, its impulse direction is the start.
pub fn refine_near(problem: &Problem, settings: &Settings, start: &[f64], near: &State) -> Search {
    refine_with(problem, settings, start, Some(near))
}

fn refine_with(
    problem: &Problem,
    settings: &Settings,
    start: &[f64],
    near: Option<&State>,
) -> Search {
    // With rest poses a cold start inverts every trajectory on every turn
    // count (seconds): a profile point or Monte Carlo sample starts its
    // inner block from the known optimum instead.
    let warm = near
        .filter(|_| rest_problem(problem) || scene_cartesian(problem))
        .map(|s| {
            let mut s = *s;
            for (p, v) in problem.outer.iter().zip(start) {
                s.set(p.kind, *v);
            }
            DVector::from_vec(problem.values(&s).1)
        });
    let found = refine_in(problem, settings, start, warm);
    // Scene evidence with nothing outer: where the refit from the optimum
    // finds no admissible block, the search's own starts; a local refinement
    // in the angular form ran Nelder–Mead for seconds there (found by
    // fuzzing: a θ profile point next to where the held direction leaves
    // no fit, 3.2 s for the same inadmissible end).
    if scene_cartesian(problem) {
        if found.inner.ok {
            return found;
        }
        let again = search_in(problem, settings, Local::LevenbergMarquardt);
        return if again.inner.ok { again } else { found };
    }
    if !needs_angular(problem, &found) {
        return found;
    }
    // The angular start: the known optimum's impulse direction, else the
    // Cartesian attempt's.
    let angular = problem.angular();
    let state = match near {
        Some(s) => {
            let mut s = *s;
            for (p, v) in problem.outer.iter().zip(start) {
                s.set(p.kind, *v);
            }
            s
        }
        None => problem.state(&found.outer, found.inner.q.as_slice()),
    };
    let (from, q) = angular.values(&state);
    let warm = rest_problem(problem).then(|| DVector::from_vec(q));
    let other = refine_in(&angular, settings, &from, warm);
    better(problem, &angular, found, other)
}

/// Whether rest poses are measured: every evaluation then simulates
/// trajectories, and a cold inner start inverts them on every turn count.
fn rest_problem(problem: &Problem) -> bool {
    problem.rest_models.iter().any(Option::is_some)
}

/// Whether `problem` is in the Cartesian form with nothing outer (both
/// headings known), without rest poses, and with measurements that are not
/// affine in its inner block (scene evidence; also a measured |S| or a prior
/// on θ): its inner block is not convex, so the search starts it from the
/// angular form's grid ([`scene_search`]), a refit from the known optimum,
/// and its energy constraint is kept by convex restrictions, as with rest
/// poses: each solve ends at a local optimum of the whole problem, with no
/// outer search left to check it against.
pub(crate) fn scene_cartesian(problem: &Problem) -> bool {
    problem.cartesian
        && problem.outer.is_empty()
        && !rest_problem(problem)
        && problem.has_nonlinear_inner()
}

/// [`refine`] in the problem's own parameterisation.
fn refine_in(
    problem: &Problem,
    settings: &Settings,
    start: &[f64],
    warm: Option<DVector<f64>>,
) -> Search {
    let cost = OuterCost::new(problem, settings);
    if let Some(q) = warm.filter(|q| q.len() == problem.inner.len()) {
        *cost.last.borrow_mut() = Some((start.to_vec(), q));
    }
    if problem.outer.is_empty() {
        if scene_cartesian(problem) {
            let sol = cost.off_symmetry(cost.inner_for(&[]), settings);
            return finish_with(&cost, Vec::new(), sol, true, Counters::default());
        }
        return finish(&cost, Vec::new(), true, Counters::default());
    }
    let u = cost.to_unit(start);
    let mut counters = Counters::default();
    if let Some(u) = levenberg_marquardt(&cost, &u, settings.lm_iterations, &mut counters) {
        return finish(&cost, u, true, counters);
    }
    let steps: Vec<f64> = problem.outer.iter().map(|_| 0.02).collect();
    let (u, c) = local(&cost, &u, &steps, settings, &mut counters);
    let small: Vec<f64> = steps.iter().map(|s| 0.05 * s).collect();
    polish(&cost, u, c, &small, settings, counters)
}

/// The variable-projection residuals `r(u) = r(u, q*(u))` of the outer
/// parameters in unit coordinates, for argmin: [`Operator`] gives `r(u)`,
/// [`Jacobian`] its Jacobian at the inner solution `q*(u)` (below).
///
/// The last evaluation (unit coordinates, residuals, inner solution) is kept,
/// so the Jacobian at the point just evaluated costs no inner solve beyond
/// its own difference quotients: the sequence of inner solves, and with it
/// the warm starts of [`OuterCost::gauss_newton`], is the same as with the
/// Jacobian computed in line.
struct Projected<'a, 'b> {
    cost: &'a OuterCost<'b>,
    last: RefCell<Option<Evaluated>>,
}

/// An evaluation of [`Projected`]: unit coordinates, residuals, inner solution.
type Evaluated = (Vec<f64>, DVector<f64>, InnerSolution);

impl<'a, 'b> Projected<'a, 'b> {
    fn new(cost: &'a OuterCost<'b>) -> Self {
        Projected {
            cost,
            last: RefCell::new(None),
        }
    }

    /// Residuals and inner solution at `u`; `None` where the inner block has
    /// no admissible solution or a residual is not finite.
    fn solve(&self, u: &[f64]) -> Option<(DVector<f64>, InnerSolution)> {
        let p = self.cost.problem;
        let (outer, _) = self.cost.to_outer(u);
        let sol = self.cost.inner_for(&outer);
        if !sol.ok {
            return None;
        }
        let r = self.cost.residuals(&p.state(&outer, sol.q.as_slice()));
        r.iter().all(|x| x.is_finite()).then_some((r, sol))
    }

    /// Whether the inner solution `sol` at `u` holds an inner constraint with
    /// equality (an active row, or the energy balance).
    fn constrained(&self, u: &[f64], sol: &InnerSolution) -> bool {
        let p = self.cost.problem;
        sol.active_constraints.iter().any(|a| *a) || {
            let (outer, _) = self.cost.to_outer(u);
            let s = p.state(&outer, sol.q.as_slice());
            p.energy_balance(&s)
                .is_some_and(|e| e.abs() <= 1e-6 * (1.0 + p.energy_before(&s)))
        }
    }
}

impl Operator for Projected<'_, '_> {
    type Param = Vec<f64>;
    type Output = DVector<f64>;

    fn apply(&self, u: &Vec<f64>) -> Result<DVector<f64>, Error> {
        let solved = self.solve(u);
        let r = solved.as_ref().map(|(r, _)| r.clone());
        *self.last.borrow_mut() = solved.map(|(r, sol)| (u.clone(), r, sol));
        r.ok_or_else(|| Error::msg("no admissible inner block, or a residual is not finite"))
    }
}

impl Jacobian for Projected<'_, '_> {
    type Param = Vec<f64>;
    type Jacobian = DMatrix<f64>;

    /// Kaufman's variable-projection form `(I − J_q J_q⁺) J_u`, with `J_u`
    /// and `J_q` the forward-difference Jacobians of the residuals over the
    /// outer and the free inner parameters at the fixed inner solution: its
    /// gradient `Jᵀ r` is exact at the inner optimum, and no inner solve
    /// enters a difference quotient, so the inner solver's tolerance does not
    /// become noise in the Jacobian.
    ///
    /// Where an inner constraint holds with equality (a fixed restitution, an
    /// active bound row, the energy balance) the inner block moves along that
    /// constraint as the outer parameters move, which Kaufman's form (the
    /// inner block free in every direction) does not see: its steps then
    /// leave the impulse direction where it was and a profile point is not
    /// re-optimised. There the Jacobian is the central difference of the
    /// projected residuals themselves, each side an exact inner solve.
    fn jacobian(&self, u: &Vec<f64>) -> Result<DMatrix<f64>, Error> {
        let fail = || Error::msg("the projected Jacobian cannot be evaluated");
        let cached = self.last.borrow().as_ref().is_some_and(|(v, _, _)| v == u);
        if !cached {
            self.apply(u)?;
        }
        let last = self.last.borrow();
        let (_, r, sol) = last.as_ref().ok_or_else(fail)?;
        let d = u.len();
        let p = self.cost.problem;
        if self.constrained(u, sol) {
            let h = 1e-6;
            let mut j = DMatrix::zeros(r.len(), d);
            for c in 0..d {
                let (mut a, mut b) = (u.to_vec(), u.to_vec());
                a[c] = (u[c] + h).min(1.0);
                b[c] = (u[c] - h).max(0.0);
                let (ra, _) = self.solve(&a).ok_or_else(fail)?;
                let (rb, _) = self.solve(&b).ok_or_else(fail)?;
                j.set_column(c, &((ra - rb) / (a[c] - b[c])));
            }
            return Ok(j);
        }
        let h = 1e-7;
        let (outer, _) = self.cost.to_outer(u);
        let mut ju = DMatrix::zeros(r.len(), d);
        for c in 0..d {
            let mut v = u.to_vec();
            let step = if v[c] + h <= 1.0 { h } else { -h };
            v[c] += step;
            let (ov, _) = self.cost.to_outer(&v);
            let rv = self.cost.residuals(&p.state(&ov, sol.q.as_slice()));
            ju.set_column(c, &((rv - r) / step));
        }
        let free: Vec<usize> = (0..sol.q.len()).filter(|&j| !sol.active[j]).collect();
        let mut jq = DMatrix::zeros(r.len(), free.len());
        for (col, &j) in free.iter().enumerate() {
            let mut q = sol.q.clone();
            let hq = 1e-7 * (1.0 + q[j].abs());
            q[j] += hq;
            let rq = self.cost.residuals(&p.state(&outer, q.as_slice()));
            jq.set_column(col, &((rq - r) / hq));
        }
        if free.is_empty() {
            return Ok(ju);
        }
        let svd = jq.clone().svd(true, true);
        let tol = svd.singular_values.max() * 1e-10;
        let x = svd.solve(&ju, tol).map_err(|_| fail())?;
        Ok(&ju - &jq * x)
    }
}

/// Projected Levenberg–Marquardt in unit coordinates on the residuals of the
/// variable projection `r(u) = r(u, q*(u))` ([`Projected`]), steps clamped
/// into the box: the argmin [`LevenbergMarquardt`] solver run by argmin's
/// executor, at most `max_iters` iterations. `Some` when it converged
/// (relative decrease of χ² below 10⁻⁹, a gradient that vanishes, a crawl
/// along a flat valley, or no descent left where none is promised; [`Exit`]);
/// `None` when it did not settle.
fn levenberg_marquardt(
    cost: &OuterCost,
    u0: &[f64],
    max_iters: usize,
    counters: &mut Counters,
) -> Option<Vec<f64>> {
    match levenberg_marquardt_run(cost, u0, max_iters, counters)? {
        (u, true) => Some(u),
        _ => None,
    }
}

/// [`levenberg_marquardt`]'s last point and whether it converged; `None`
/// where it could not start or argmin's executor failed.
fn levenberg_marquardt_run(
    cost: &OuterCost,
    u0: &[f64],
    max_iters: usize,
    counters: &mut Counters,
) -> Option<(Vec<f64>, bool)> {
    let solver = LevenbergMarquardt::unit(u0.len(), LmSettings::default());
    let res = Executor::new(Projected::new(cost), solver)
        .configure(|s| s.param(u0.to_vec()).max_iters(max_iters as u64))
        .run()
        .ok()?;
    let state = res.state();
    let exit = state.get_termination_reason().and_then(Exit::of);
    if exit == Some(Exit::StartFailed) {
        return None;
    }
    counters.local_runs += 1;
    counters.iterations += state.get_iter();

    let u = state.get_param().cloned()?;
    Some((u, exit.is_some_and(Exit::converged)))
}

/// Points of the SQP step's line search tried with the energy row before
/// the convex restriction takes over (t = 1, ½, ¼): where the energy
/// constraint is active and curved the SQP step leaves it for every t by a
/// second-order amount, and halving on would crawl (`docs/inverse.md`, "The
/// energy constraint").
const SQP_ENERGY_TRIES: usize = 3;

/// The search has converged when its final polish improves χ² by at most
/// this fraction of (1 + χ²): Δχ² = 10⁻⁶ moves no estimate by more than
/// 10⁻³ of its σ, far below anything reported, while the cost's own
/// round-off (the inner Gauss–Newton solve's tolerance) sits near 10⁻¹³ and
/// keeps a Nelder–Mead polish from settling below it (found on Table 1 with
/// the truck's speed given: the polish gained 2·10⁻⁹ and the answer was
/// called an iteration limit).
pub const CONVERGED_IMPROVEMENT: f64 = 1e-6;

/// Refinement restarts with smaller simplices, then the outcome at the best point.
fn polish(
    cost: &OuterCost,
    u: Vec<f64>,
    c: f64,
    steps: &[f64],
    settings: &Settings,
    counters: Counters,
) -> Search {
    polish_capped(cost, u, c, steps, settings, counters, LOCAL_SD, None)
}

/// [`polish`] with Nelder–Mead's stopping fraction `sd` ([`local_to`]),
/// whose runs are capped at `settings.iterations_per_dim`
/// where the search's own budget is `full` per dimension
/// (`Settings::polish_iterations_per_dim` against the local runs'): a run
/// that reaches the cap is converged only where its improvement, scaled by
/// `full / cap` (as if it went on at the same rate, which a crawl along a
/// valley does not exceed), stays below [`CONVERGED_IMPROVEMENT`]. The cap
/// cannot then call converged what the full run would not.
#[allow(clippy::too_many_arguments)]
fn polish_capped(
    cost: &OuterCost,
    mut u: Vec<f64>,
    mut c: f64,
    steps: &[f64],
    settings: &Settings,
    mut counters: Counters,
    sd: f64,
    full: Option<u64>,
) -> Search {
    let mut converged = false;
    let mut steps = steps.to_vec();
    let cap = settings.iterations_per_dim.max(1) * u.len().max(1) as u64;
    for _ in 0..settings.restarts.max(1) {
        let before = counters.iterations;
        let (u2, c2) = local_to(cost, &clamp_unit(&u), &steps, settings, &mut counters, sd);
        let capped = counters.iterations - before >= cap;
        let improvement = c - c2;
        if c2 < c {
            u = u2;
            c = c2;
        }
        let scale = match full {
            Some(full) if capped => full as f64 / settings.iterations_per_dim.max(1) as f64,
            _ => 1.0,
        };
        converged = improvement * scale <= CONVERGED_IMPROVEMENT * (1.0 + c.abs());
        steps.iter_mut().for_each(|s| *s *= 0.01);
    }

    finish(cost, u, converged, counters)
}

/// The outcome at unit coordinates `u`.
fn finish(cost: &OuterCost, u: Vec<f64>, converged: bool, counters: Counters) -> Search {
    let u = clamp_unit(&u);
    let inner = cost.inner_at(&u);
    finish_with(cost, u, inner, converged, counters)
}

/// [`finish`] with the inner solution at `u` already solved.
fn finish_with(
    cost: &OuterCost,
    u: Vec<f64>,
    mut inner: InnerSolution,
    converged: bool,
    mut counters: Counters,
) -> Search {
    let problem = cost.problem;
    let mut u = u;
    // A solve at the same outer point from another warm start can end in a
    // worse inner minimum (found in Monte Carlo refits of `evidence-edr`:
    // χ² 8.1 in the local search, 3306 when solved again for the answer):
    // keep the best admissible pair the search evaluated.
    if let Some((bu, b)) = cost.best.borrow().as_ref()
        && (!inner.ok || !inner.chi2.is_finite() || b.chi2 < inner.chi2 - 1e-9 * (1.0 + b.chi2))
    {
        u = bu.clone();
        inner = b.clone();
    }
    let (outer, _) = cost.to_outer(&u);
    let outer_active = problem
        .outer
        .iter()
        .zip(&u)
        .map(|(p, u)| p.upper > p.lower && (*u <= 1e-9 || *u >= 1.0 - 1e-9))
        .collect();
    let kinds = problem.inner_constraints(&outer);
    let active_constraints = kinds
        .iter()
        .zip(&inner.active_constraints)
        .filter(|(_, on)| **on)
        .map(|((k, c), _)| (*k, c.name.clone()))
        .collect();
    let state = problem.state(&outer, inner.q.as_slice());
    let friction_active = problem.friction_excess(&state).is_some_and(|x| x > -1e-9);
    let energy_active = problem
        .energy_balance(&state)
        .is_some_and(|e| e.abs() <= 1e-6 * (1.0 + problem.energy_before(&state)));
    counters.evaluations = cost.evaluations.get();
    counters.qp_solves = cost.qp_solves.get();
    Search {
        outer,
        inner,
        outer_active,
        active_constraints,
        friction_active,
        energy_active,
        converged,
        counters,
        alternatives: Vec::new(),
    }
}

fn clamp_unit(u: &[f64]) -> Vec<f64> {
    u.iter().map(|u| u.clamp(0.0, 1.0)).collect()
}

#[cfg(test)]
mod tests {
    use super::{grid, grid_minima};

    /// The cells of `grid(d, n)` with costs `f`, and the indices of those
    /// [`grid_minima`] keeps.
    fn minima(d: usize, n: usize, f: impl Fn(&[usize]) -> f64) -> Vec<Vec<usize>> {
        let table: Vec<(f64, Vec<usize>)> =
            grid(d, n).into_iter().map(|idx| (f(&idx), idx)).collect();
        let keep = grid_minima(&table, d, n);
        table
            .into_iter()
            .zip(keep)
            .filter_map(|((_, idx), k)| k.then_some(idx))
            .collect()
    }

    #[test]
    fn one_dimension_two_valleys_an_edge_and_a_flat_stretch() {
        // Valleys at 2 and 9, the edge cell 12 falling off the grid, and a
        // flat stretch 5..=6 whose first cell is not a minimum (4 is lower).
        let c = [
            5.0, 3.0, 1.0, 2.0, 2.5, 2.6, 2.6, 4.0, 3.0, 0.5, 0.9, 0.8, 0.7,
        ];
        assert_eq!(minima(1, 13, |i| c[i[0]]), vec![vec![2], vec![9], vec![12]]);
        // Equal costs: the first cell of the tie alone.
        assert_eq!(minima(1, 4, |_| 1.0), vec![vec![0]]);
    }

    #[test]
    fn two_dimensions_diagonal_neighbours_count() {
        // Two bowls, at (1, 1) and (4, 3).
        let f = |i: &[usize]| {
            let (x, y) = (i[0] as f64, i[1] as f64);
            let a = (x - 1.0).powi(2) + (y - 1.0).powi(2);
            let b = 0.5 + (x - 4.0).powi(2) + (y - 3.0).powi(2);
            a.min(b)
        };
        assert_eq!(minima(2, 6, f), vec![vec![1, 1], vec![4, 3]]);
        // The centre lies below its four axis neighbours but above its
        // diagonal neighbour (2, 2): that corner is the one minimum.
        let c = [[3.0, 2.0, 3.0], [2.0, 1.0, 2.0], [3.0, 2.0, 0.5]];
        assert_eq!(minima(2, 3, |i| c[i[0]][i[1]]), vec![vec![2, 2]]);
    }
}
