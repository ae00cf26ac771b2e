//! The inner block: min ‖W (A q + c − y)‖² over the speeds and |S| with their
//! bounds, a convex QP.
//!
//! When the unconstrained least-squares minimiser lies within the bounds it is
//! the QP's solution (the problem is convex), and it is taken directly.
//! Otherwise clarabel solves the bounded QP; its active set is then *polished*:
//! the active bounds are fixed and the rest solved exactly by least squares,
//! because an interior-point solution sits off an active bound by up to ~1e-4
//! (see `../shared/notes/dependencies.md`), which would blur the outer search.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};
use nalgebra::{DMatrix, DVector};

use super::problem::{InnerConstraint, Param};

/// Outcome of one inner solve.
#[derive(Debug, Clone, PartialEq)]
pub struct InnerSolution {
    /// Inner parameters.
    pub q: DVector<f64>,
    /// χ² at `q`.
    pub chi2: f64,
    /// Which inner parameters sit on a bound.
    pub active: Vec<bool>,
    /// Which linear constraints hold with equality.
    pub active_constraints: Vec<bool>,
    /// Whether clarabel was needed (a bound or constraint active).
    pub used_qp: bool,
    /// `false` when clarabel reported infeasibility or failure.
    pub ok: bool,
    /// Why it failed, where `ok` is `false`.
    pub failure: Option<Failure>,
}

/// Why an inner solve gave no answer. Each of clarabel's outcomes keeps its
/// own name, so the status can say which it was (`docs/inverse.md`, "Statuses").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Failure {
    /// A matrix entry or measured value is not finite.
    NonFinite,
    /// No inner block satisfies the bounds and constraints here (clarabel:
    /// primal or dual infeasible, or no admissible point after the SQP).
    Infeasible,
    /// clarabel stopped without a solution: its status, by name.
    Solver(&'static str),
}

impl Failure {
    fn of(status: SolverStatus) -> Self {
        match status {
            SolverStatus::PrimalInfeasible
            | SolverStatus::DualInfeasible
            | SolverStatus::AlmostPrimalInfeasible
            | SolverStatus::AlmostDualInfeasible => Failure::Infeasible,
            SolverStatus::MaxIterations => Failure::Solver("clarabel: iteration limit"),
            SolverStatus::MaxTime => Failure::Solver("clarabel: time limit"),
            SolverStatus::NumericalError => Failure::Solver("clarabel: numerical error"),
            SolverStatus::InsufficientProgress => {
                Failure::Solver("clarabel: insufficient progress")
            }
            _ => Failure::Solver("clarabel: no solution"),
        }
    }
}

/// Least squares `min ‖M x − r‖` by SVD (minimum-norm where rank-deficient).
fn least_squares(m: &DMatrix<f64>, r: &DVector<f64>) -> DVector<f64> {
    if m.ncols() == 0 {
        return DVector::zeros(0);
    }
    let svd = m.clone().svd(true, true);
    let tol = svd.singular_values.max() * 1e-12 * (m.nrows().max(m.ncols()) as f64);
    svd.solve(r, tol)
        .unwrap_or_else(|_| DVector::zeros(m.ncols()))
}

/// `min ‖M x − r‖` subject to `E x = d`, by the KKT system; `None` if singular.
fn equality_least_squares(
    m: &DMatrix<f64>,
    r: &DVector<f64>,
    e: &DMatrix<f64>,
    d: &DVector<f64>,
) -> Option<DVector<f64>> {
    let (k, p) = (m.ncols(), e.nrows());
    let mut kkt = DMatrix::zeros(k + p, k + p);
    kkt.view_mut((0, 0), (k, k)).copy_from(&(m.transpose() * m));
    kkt.view_mut((0, k), (k, p)).copy_from(&e.transpose());
    kkt.view_mut((k, 0), (p, k)).copy_from(e);
    let mut rhs = DVector::zeros(k + p);
    rhs.rows_mut(0, k).copy_from(&(m.transpose() * r));
    rhs.rows_mut(k, p).copy_from(d);
    let sol = kkt.lu().solve(&rhs)?;
    let x = sol.rows(0, k).into_owned();
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Whether `q` lies within the bounds and satisfies every row (tolerance 1e-9 relative).
pub(crate) fn feasible(
    q: &DVector<f64>,
    bounds: &[Param],
    constraints: &[InnerConstraint],
) -> bool {
    let tol = |h: f64| 1e-9 * (1.0 + h.abs());
    q.iter()
        .zip(bounds)
        .all(|(x, p)| *x >= p.lower && *x <= p.upper)
        && constraints.iter().all(|c| c.g.dot(q) <= c.h + tol(c.h))
}

/// Solves the bounded, linearly constrained weighted least-squares problem.
/// `a`, `c`: the affine predictions; `y`, `sigma`: measurements; `bounds`:
/// box on each inner parameter; `constraints`: rows `g·q ≤ h`.
pub fn solve(
    a: &DMatrix<f64>,
    c: &DVector<f64>,
    y: &DVector<f64>,
    sigma: &DVector<f64>,
    bounds: &[Param],
    constraints: &[InnerConstraint],
) -> InnerSolution {
    let k = bounds.len();
    let nc = constraints.len();
    // Weighted, column-scaled: M = W A D, r = W (y − c), q = D x.
    let mut m = a.clone();
    for (mut row, s) in m.row_iter_mut().zip(sigma.iter()) {
        row /= *s;
    }
    let scale: Vec<f64> = (0..k)
        .map(|j| {
            let n = m.column(j).norm();
            if n > 0.0 && n.is_finite() {
                1.0 / n
            } else {
                1.0
            }
        })
        .collect();
    for (j, s) in scale.iter().enumerate() {
        m.column_mut(j).scale_mut(*s);
    }
    let r = (y - c).component_div(sigma);
    let chi2_of = |q: &DVector<f64>| ((a * q + c - y).component_div(sigma)).norm_squared();
    let unscale =
        |x: &DVector<f64>| DVector::from_iterator(k, x.iter().zip(&scale).map(|(x, s)| x * s));
    let failed = |q: DVector<f64>, why: Failure| InnerSolution {
        chi2: f64::INFINITY,
        q,
        active: vec![false; k],
        active_constraints: vec![false; nc],
        used_qp: true,
        ok: false,
        failure: Some(why),
    };
    if m.iter().chain(r.iter()).any(|v| !v.is_finite()) {
        return failed(DVector::zeros(k), Failure::NonFinite);
    }

    let q = unscale(&least_squares(&m, &r));
    if feasible(&q, bounds, constraints) {
        let chi2 = chi2_of(&q);
        return InnerSolution {
            q,
            chi2,
            active: vec![false; k],
            active_constraints: vec![false; nc],
            used_qp: false,
            ok: true,
            failure: None,
        };
    }

    // One violated constraint row alone: the minimiser with that row held as
    // an equality is the QP's solution when it satisfies every other bound and
    // row (convexity: the unconstrained minimiser violates the row, so its
    // multiplier is ≥ 0, and the KKT conditions hold). The common case of an
    // active restitution or energy row, without an interior-point solve.
    let tol = |h: f64| 1e-9 * (1.0 + h.abs());
    let violated: Vec<usize> = (0..nc)
        .filter(|&i| constraints[i].g.dot(&q) > constraints[i].h + tol(constraints[i].h))
        .collect();
    let in_bounds = q
        .iter()
        .zip(bounds)
        .all(|(x, p)| *x >= p.lower && *x <= p.upper);
    if let [i] = violated[..]
        && in_bounds
    {
        let con = &constraints[i];
        let row = DMatrix::from_row_slice(
            1,
            k,
            &(0..k).map(|j| con.g[j] * scale[j]).collect::<Vec<_>>(),
        );
        if let Some(x) = equality_least_squares(&m, &r, &row, &DVector::from_element(1, con.h)) {
            let qe = unscale(&x);
            let others_hold = constraints
                .iter()
                .enumerate()
                .all(|(j, c)| j == i || c.g.dot(&qe) <= c.h + tol(c.h));
            if others_hold
                && qe
                    .iter()
                    .zip(bounds)
                    .all(|(x, p)| *x >= p.lower && *x <= p.upper)
            {
                let chi2 = chi2_of(&qe);
                let mut active_constraints = vec![false; nc];
                active_constraints[i] = true;
                return InnerSolution {
                    q: qe,
                    chi2,
                    active: vec![false; k],
                    active_constraints,
                    used_qp: true,
                    ok: true,
                    failure: None,
                };
            }
        }
    }

    // The QP in the scaled variables x: ½ xᵀ P x + fᵀ x, P = MᵀM, f = −Mᵀ r;
    // rows: bounds x ≤ u/s, −x ≤ −l/s, and constraints (g ∘ s)·x ≤ h, all in
    // one nonnegative cone.
    let p = m.transpose() * &m;
    let f = -(m.transpose() * &r);
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut rhs = Vec::new();
    for (j, b) in bounds.iter().enumerate() {
        if b.upper.is_finite() {
            let mut row = vec![0.0; k];
            row[j] = 1.0;
            rows.push(row);
            rhs.push(b.upper / scale[j]);
        }
        if b.lower.is_finite() {
            let mut row = vec![0.0; k];
            row[j] = -1.0;
            rows.push(row);
            rhs.push(-b.lower / scale[j]);
        }
    }
    for con in constraints {
        let row: Vec<f64> = (0..k).map(|j| con.g[j] * scale[j]).collect();
        // Normalise the row so clarabel's tolerances mean the same for every constraint.
        let n = row.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
        rows.push(row.iter().map(|v| v / n).collect());
        rhs.push(con.h / n);
    }
    let p_dense: Vec<Vec<f64>> = (0..k)
        .map(|i| {
            (0..k)
                .map(|j| if j >= i { p[(i, j)] } else { 0.0 })
                .collect()
        })
        .collect();
    let p_csc = CscMatrix::from(&p_dense);
    let a_csc = CscMatrix::from(&rows);
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .tol_gap_abs(1e-12)
        .tol_gap_rel(1e-12)
        .tol_feas(1e-12)
        .build()
        .expect("static clarabel settings are valid");
    let cones = [NonnegativeConeT(rhs.len())];
    let f: Vec<f64> = f.iter().copied().collect();
    let Ok(mut solver) = DefaultSolver::new(&p_csc, &f, &a_csc, &rhs, &cones, settings) else {
        return failed(q, Failure::Solver("clarabel: setup failed"));
    };
    solver.solve();
    let status = solver.solution.status;
    if !matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        return failed(q, Failure::of(status));
    }
    let x = DVector::from_vec(solver.solution.x.clone());
    let mut q = unscale(&x);
    for (qj, b) in q.iter_mut().zip(bounds) {
        *qj = qj.clamp(b.lower, b.upper);
    }

    // Polish: hold the bounds and constraints clarabel found active with
    // equality, and solve the rest exactly (KKT).
    let near = |gap: f64, scale: f64| gap.abs() <= 1e-6 * (1.0 + scale);
    let active: Vec<bool> = q
        .iter()
        .zip(bounds)
        .map(|(x, b)| near(x - b.lower, x.abs()) || near(b.upper - x, x.abs()))
        .collect();
    let active_constraints: Vec<bool> = constraints
        .iter()
        .map(|con| {
            let gn = con
                .g
                .component_mul(&DVector::from_vec(scale.clone()))
                .norm()
                .max(1e-300);
            near((con.h - con.g.dot(&q)) / gn, x.norm())
        })
        .collect();
    let mut e_rows: Vec<DVector<f64>> = Vec::new();
    let mut d = Vec::new();
    for (j, b) in bounds.iter().enumerate() {
        if active[j] {
            let target = if (q[j] - b.lower).abs() <= (b.upper - q[j]).abs() {
                b.lower
            } else {
                b.upper
            };
            let mut row = DVector::zeros(k);
            row[j] = 1.0;
            e_rows.push(row);
            d.push(target / scale[j]);
        }
    }
    for (con, on) in constraints.iter().zip(&active_constraints) {
        if *on {
            e_rows.push(DVector::from_iterator(
                k,
                (0..k).map(|j| con.g[j] * scale[j]),
            ));
            d.push(con.h);
        }
    }
    let polished = if e_rows.is_empty() {
        None
    } else {
        let e = DMatrix::from_rows(&e_rows.iter().map(|r| r.transpose()).collect::<Vec<_>>());
        equality_least_squares(&m, &r, &e, &DVector::from_vec(d)).map(|x| {
            let mut q = unscale(&x);
            // Exactly on the bound, not a rounding away from it.
            for (j, b) in bounds.iter().enumerate() {
                if active[j] {
                    q[j] = if (q[j] - b.lower).abs() <= (b.upper - q[j]).abs() {
                        b.lower
                    } else {
                        b.upper
                    };
                }
            }
            q
        })
    };
    let q = match polished {
        Some(pq)
            if feasible(&pq, bounds, constraints)
                && chi2_of(&pq) <= chi2_of(&q) * (1.0 + 1e-9) + 1e-12 =>
        {
            pq
        }
        _ => q,
    };
    let chi2 = chi2_of(&q);
    InnerSolution {
        q,
        chi2,
        active,
        active_constraints,
        used_qp: true,
        ok: true,
        failure: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimation::problem::ParamKind;

    fn param(lower: f64, upper: f64) -> Param {
        Param {
            kind: ParamKind::Magnitude,
            lower,
            upper,
            scan: true,
        }
    }

    #[test]
    fn interior_solution_is_plain_least_squares() {
        // y = q1 + 2 q2 at three points; exact fit q = (1, 2).
        let a = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 1.0, 1.0, 2.0]);
        let c = DVector::zeros(3);
        let y = DVector::from_vec(vec![1.0, 2.0, 5.0]);
        let s = DVector::from_element(3, 0.1);
        let sol = solve(
            &a,
            &c,
            &y,
            &s,
            &[param(-10.0, 10.0), param(-10.0, 10.0)],
            &[],
        );
        assert!(!sol.used_qp);
        assert!((sol.q[0] - 1.0).abs() < 1e-12 && (sol.q[1] - 2.0).abs() < 1e-12);
        assert!(sol.chi2 < 1e-20);
    }

    #[test]
    fn active_bound_is_hit_exactly() {
        // min (q1 − 3)² + (q2 − 1)² with q1 ≤ 2: q = (2, 1), χ² = 1/σ² = 100.
        let a = DMatrix::identity(2, 2);
        let c = DVector::zeros(2);
        let y = DVector::from_vec(vec![3.0, 1.0]);
        let s = DVector::from_element(2, 0.1);
        let sol = solve(
            &a,
            &c,
            &y,
            &s,
            &[param(0.0, 2.0), param(0.0, f64::INFINITY)],
            &[],
        );
        assert!(sol.used_qp && sol.ok);
        assert_eq!(sol.q[0], 2.0);
        assert!((sol.q[1] - 1.0).abs() < 1e-12);
        assert_eq!(sol.active, vec![true, false]);
        assert!((sol.chi2 - 100.0).abs() < 1e-9);
    }

    #[test]
    fn coupled_bound_polishes_the_free_variable() {
        // y1 = q1 + q2 = 4, y2 = q1 − q2 = 0, y3 = q2 = 3 (σ = 1); q2 ≤ 1.
        // With q2 = 1: min (q1 + 1 − 4)² + (q1 − 1)² → q1 = 2, χ² = 1 + 1 + 4 = 6.
        let a = DMatrix::from_row_slice(3, 2, &[1.0, 1.0, 1.0, -1.0, 0.0, 1.0]);
        let c = DVector::zeros(3);
        let y = DVector::from_vec(vec![4.0, 0.0, 3.0]);
        let s = DVector::from_element(3, 1.0);
        let sol = solve(
            &a,
            &c,
            &y,
            &s,
            &[param(-10.0, 10.0), param(-10.0, 1.0)],
            &[],
        );
        assert!((sol.q[0] - 2.0).abs() < 1e-12, "{}", sol.q);
        assert_eq!(sol.q[1], 1.0);
        assert!((sol.chi2 - 6.0).abs() < 1e-10);
    }

    #[test]
    fn general_constraint_is_held_with_equality() {
        // min (q1 − 3)² + (q2 − 1)² with q1 + q2 ≤ 2 (σ = 1): the projection of
        // (3, 1) onto the line is (2, 0), χ² = 2.
        let a = DMatrix::identity(2, 2);
        let c = DVector::zeros(2);
        let y = DVector::from_vec(vec![3.0, 1.0]);
        let s = DVector::from_element(2, 1.0);
        let con = InnerConstraint {
            name: "sum".into(),
            g: DVector::from_vec(vec![1.0, 1.0]),
            h: 2.0,
        };
        let sol = solve(
            &a,
            &c,
            &y,
            &s,
            &[param(-10.0, 10.0), param(-10.0, 10.0)],
            &[con],
        );
        assert!(sol.ok && sol.used_qp);
        assert_eq!(sol.active_constraints, vec![true]);
        assert!(
            (sol.q[0] - 2.0).abs() < 1e-12 && sol.q[1].abs() < 1e-12,
            "{}",
            sol.q
        );
        assert!((sol.chi2 - 2.0).abs() < 1e-10);
    }
}
