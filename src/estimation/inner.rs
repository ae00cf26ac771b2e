//! The inner block: min ‖W (A q + c − y)‖² over the speeds and |S| with their
//! bounds, a convex QP.
//!
//! When the unconstrained least-squares minimiser lies within the bounds it is
//! the QP's solution (the problem is convex), and it is taken directly.
//! Otherwise an active-set method (exact KKT solves) looks for a point that
//! is feasible with multipliers ≥ 0; clarabel solves the QP only where it
//! does not settle or the friction cone (a second-order cone) is active, and its active set is then *polished*: the
//! active rows held with equality and the rest solved exactly, because an
//! interior-point solution sits off an active bound by up to ~1e-4 (see
//! `../shared/notes/dependencies.md`), which would blur the outer search.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT,
    SolverStatus, ZeroConeT,
};
use nalgebra::{DMatrix, DVector};

use super::params::{InnerConstraint, NEGLIGIBLE_COLUMN, Param, ParamKind};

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

/// Coulomb friction on the Cartesian impulse, `√(S_t² + S_b²) ≤ μ S_n`: a
/// second-order cone over three inner unknowns, which clarabel takes as it
/// is (`docs/inverse.md`, "Parameterisation").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cone {
    /// Indices of S_n, S_t, S_b in the inner block.
    pub ntb: [usize; 3],
    /// Friction coefficient μ.
    pub mu: f64,
}

impl Cone {
    /// `√(S_t² + S_b²) − μ S_n` at `q` (≤ 0 inside).
    pub fn excess(&self, q: &DVector<f64>) -> f64 {
        let [n, t, b] = self.ntb;
        q[t].hypot(q[b]) - self.mu * q[n]
    }

    /// Moves `q` onto the cone where it lies (by round-off) outside: the
    /// tangential part scaled to μ S_n, S_n ≥ 0.
    fn project(&self, q: &mut DVector<f64>) {
        let [n, t, b] = self.ntb;
        q[n] = q[n].max(0.0);
        let tangential = q[t].hypot(q[b]);
        let limit = self.mu * q[n];
        if tangential > limit {
            let f = if tangential > 0.0 {
                limit / tangential
            } else {
                0.0
            };
            q[t] *= f;
            q[b] *= f;
        }
    }

    fn holds(&self, q: &DVector<f64>) -> bool {
        let [n, t, b] = self.ntb;
        self.excess(q) <= 1e-9 * (1.0 + q[n].abs() + q[t].abs() + q[b].abs())
    }
}

/// No kinetic energy gained, as the convex restriction
/// `½‖P q + p₀‖² ≤ g·q + h` of one step (`docs/inverse.md`, "The energy
/// constraint"): the post-impact energy exactly (a convex quadratic of the
/// inner block), the pre-impact energy by its tangent, which lies below it
/// (see `InnerMaps::energy_restriction`). A second-order cone, which clarabel
/// takes as it is; every point inside it dissipates energy.
#[derive(Debug, Clone, PartialEq)]
pub struct EnergyCone {
    /// √m and √J times the post-impact velocities' and rates' gradients.
    pub p: DMatrix<f64>,
    /// Their values at q = 0, likewise weighted.
    pub p0: DVector<f64>,
    /// Gradient of the tangent of the pre-impact energy, less the margin (J).
    pub g: DVector<f64>,
    /// Its value at q = 0 (J).
    pub h: f64,
    /// The energies' size (J), which scales the cone for clarabel.
    pub scale: f64,
}

impl EnergyCone {
    /// `½‖P q + p₀‖² − (g·q + h)` at `q` (J, ≤ 0 inside).
    pub fn excess(&self, q: &DVector<f64>) -> f64 {
        0.5 * (&self.p * q + &self.p0).norm_squared() - (self.g.dot(q) + self.h)
    }

    fn holds(&self, q: &DVector<f64>) -> bool {
        self.excess(q) <= 1e-9 * self.scale
    }
}

/// Smallest ratio of a triangular factor's diagonal entries (the QR's `R`,
/// the LU's `U`, by magnitude, smallest over largest) at which a factorised
/// solve is trusted; below it the system is treated as rank-deficient and
/// solved by SVD (minimum norm). 10⁻⁸ keeps the factorised solve's error
/// (≈ 10⁻¹⁶ / ratio, relative) far below anything reported.
const WELL_CONDITIONED: f64 = 1e-8;

/// Whether the diagonal of a triangular factor is well conditioned
/// ([`WELL_CONDITIONED`]).
fn well_conditioned(diag: impl Iterator<Item = f64>) -> bool {
    let (lo, hi) = diag.fold((f64::INFINITY, 0.0f64), |(lo, hi), d| {
        (lo.min(d.abs()), hi.max(d.abs()))
    });
    hi > 0.0 && lo.is_finite() && lo >= WELL_CONDITIONED * hi
}

/// The columns of the weighted design matrix (norms `norms`) that carry no
/// information at their parameters' typical sizes ([`NEGLIGIBLE_COLUMN`],
/// the rule of the uncertainty's identifiability, `docs/inverse.md`), each
/// with the scale its unknown gets: the data leave such a direction free,
/// so the QP takes it as free (its column zero) and the reference, the
/// bounds and the rows place it, instead of fitting round-off (on rest poses
/// alone, where nothing in plan view sees the binormal impulse, the
/// "fitted" S_b was −113 kN·s; the energy SQP then crawled back for 40
/// steps). A column is judged against the unknowns of its own kind only
/// (impulse components against each other, speeds against speeds): the
/// reference's impulse can be far from the answer's (a nominal closing speed
/// near zero), so an impulse is never judged against a speed. Typical sizes
/// come from `reference`; without one no column is judged.
fn negligible_columns(
    norms: &[f64],
    bounds: &[Param],
    reference: Option<&DVector<f64>>,
) -> Vec<Option<f64>> {
    let k = norms.len();
    let Some(reference) = reference.filter(|r| r.len() == k && r.iter().all(|v| v.is_finite()))
    else {
        return vec![None; k];
    };
    let impulse = bounds
        .iter()
        .zip(reference.iter())
        .filter(|(b, _)| matches!(b.kind, ParamKind::Impulse(_) | ParamKind::Magnitude))
        .map(|(_, v)| v * v)
        .sum::<f64>()
        .sqrt();
    // The family a column is judged within: impulses, speeds, or none.
    let family = |kind: ParamKind| -> Option<usize> {
        match kind {
            ParamKind::Impulse(_) | ParamKind::Magnitude => Some(0),
            ParamKind::Speed(_) => Some(1),
            _ => None,
        }
    };
    let typical: Vec<f64> = bounds
        .iter()
        .zip(reference.iter())
        .map(|(b, v)| b.kind.typical_size(*v, impulse))
        .collect();
    let weight: Vec<f64> = norms.iter().zip(&typical).map(|(n, t)| n * t).collect();
    let finite = |w: &&f64| w.is_finite();
    // A free unknown's scaled value at its typical size is the largest
    // column's effect at its own (the metric of the minimiser nearest the
    // reference).
    let largest = weight.iter().filter(finite).fold(0.0f64, |a, w| a.max(*w));
    let mut widest = [0.0f64; 2];
    for (b, w) in bounds.iter().zip(&weight) {
        if let (Some(f), true) = (family(b.kind), w.is_finite()) {
            widest[f] = widest[f].max(*w);
        }
    }
    (0..k)
        .map(|j| {
            let widest = widest[family(bounds[j].kind)?];
            (widest > 0.0 && weight[j].is_finite() && weight[j] < NEGLIGIBLE_COLUMN * widest)
                .then(|| typical[j] / largest)
        })
        .collect()
}

/// Least squares `min ‖M x − r‖`: by Householder QR where `M` has full
/// column rank and is well conditioned (the usual case, several times
/// cheaper), else by SVD, minimum-norm where rank-deficient (Golub & Van
/// Loan, "Matrix Computations", 4th ed., §5.3). Both give the same unique
/// minimiser where it exists; the SVD alone picks one where it does not.
fn least_squares(m: &DMatrix<f64>, r: &DVector<f64>) -> DVector<f64> {
    if m.ncols() == 0 {
        return DVector::zeros(0);
    }
    if m.nrows() >= m.ncols() {
        let qr = m.clone().qr();
        let rf = qr.r();
        if well_conditioned(rf.diagonal().iter().copied()) {
            let qtr = qr.q().transpose() * r;
            if let Some(x) = rf.solve_upper_triangular(&qtr)
                && x.iter().all(|v| v.is_finite())
            {
                return x;
            }
        }
    }
    let svd = m.clone().svd(true, true);
    let tol = svd.singular_values.max() * 1e-12 * (m.nrows().max(m.ncols()) as f64);
    svd.solve(r, tol)
        .unwrap_or_else(|_| DVector::zeros(m.ncols()))
}

/// A row `e·x ≤ d` (or `= d`) in the scaled variables, unit norm.
#[derive(Debug, Clone)]
struct Row {
    e: DVector<f64>,
    d: f64,
    /// What it is: bound `Lower(j)`/`Upper(j)` of unknown j, or constraint i.
    origin: Origin,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Origin {
    Lower(usize),
    Upper(usize),
    Constraint(usize),
}

/// `min ½‖M x − r‖²` subject to `E x = d` by the KKT system
/// `[MᵀM Eᵀ; E 0] (x, λ) = (Mᵀr, d)`, solved by SVD so that a face on which
/// the data leave a direction free, or rows that depend on each other, still
/// give a minimiser (the minimum-norm one). `None` where the rows
/// contradict each other. `λ` are the multipliers: for a row held as an
/// inequality `e·x ≤ d`, `λ ≥ 0` at the optimum (Nocedal & Wright,
/// "Numerical Optimization", 2nd ed., Thm. 16.4 and §16.5). Of the
/// minimisers, the one nearest `x_ref` (the nominal point), so that where
/// the data leave a direction free the answer sits at a physical place, not
/// wherever the origin of the scaled unknowns puts it.
fn kkt(
    m: &DMatrix<f64>,
    r: &DVector<f64>,
    rows: &[&Row],
    x_ref: &DVector<f64>,
) -> Option<(DVector<f64>, DVector<f64>)> {
    let (k, p) = (m.ncols(), rows.len());
    let r = &(r - m * x_ref);
    if p == 0 {
        return Some((x_ref + least_squares(m, r), DVector::zeros(0)));
    }
    let mut kkt = DMatrix::zeros(k + p, k + p);
    kkt.view_mut((0, 0), (k, k)).copy_from(&(m.transpose() * m));
    for (i, row) in rows.iter().enumerate() {
        for j in 0..k {
            kkt[(k + i, j)] = row.e[j];
            kkt[(j, k + i)] = row.e[j];
        }
    }
    let mut rhs = DVector::zeros(k + p);
    rhs.rows_mut(0, k).copy_from(&(m.transpose() * r));
    for (i, row) in rows.iter().enumerate() {
        rhs[k + i] = row.d - row.e.dot(x_ref);
    }
    // A regular KKT matrix (rows independent, the data determine every
    // direction on the face) has one solution: LU with full pivoting finds
    // it several times cheaper than the SVD, which stays for the singular
    // case (free directions: the minimiser nearest x_ref, minimum norm).
    let lu = kkt.clone().full_piv_lu();
    let z = match lu.solve(&rhs) {
        Some(z)
            if well_conditioned(lu.u().diagonal().iter().copied())
                && z.iter().all(|v| v.is_finite()) =>
        {
            z
        }
        _ => {
            let svd = kkt.clone().svd(true, true);
            let tol = svd.singular_values.max() * 1e-12 * ((k + p) as f64);
            svd.solve(&rhs, tol).ok()?
        }
    };
    let residual = (&kkt * &z - &rhs).amax();
    if residual.is_nan() || residual > 1e-8 * (1.0 + rhs.amax()) || z.iter().any(|v| !v.is_finite())
    {
        return None;
    }
    Some((x_ref + z.rows(0, k), z.rows(k, p).into_owned()))
}

/// Whether `q` lies within the bounds and satisfies every row and the
/// friction cone (tolerance 1e-9 relative).
pub(crate) fn feasible(
    q: &DVector<f64>,
    bounds: &[Param],
    constraints: &[InnerConstraint],
    cone: Option<&Cone>,
) -> bool {
    let tol = |h: f64| 1e-9 * (1.0 + h.abs());
    q.iter()
        .zip(bounds)
        .all(|(x, p)| *x >= p.lower && *x <= p.upper)
        && constraints.iter().all(|c| {
            let v = c.g.dot(q);
            v <= c.h + tol(c.h) && (!c.equality || v >= c.h - tol(c.h))
        })
        && cone.is_none_or(|c| c.holds(q))
}

/// Which bounds and rows hold with equality at `q` (within 10⁻⁷ relative):
/// the active set of a point that no QP returned as it stands (a
/// Gauss–Newton step shortened by its line search ends between the QP's
/// point and the last one, where the QP's own flags do not apply).
pub(crate) fn activity(
    q: &DVector<f64>,
    bounds: &[Param],
    constraints: &[InnerConstraint],
) -> (Vec<bool>, Vec<bool>) {
    let near = |gap: f64, scale: f64| gap <= 1e-9 * (1.0 + scale);
    let active = q
        .iter()
        .zip(bounds)
        .map(|(x, p)| {
            (p.lower.is_finite() && near(x - p.lower, p.lower.abs()))
                || (p.upper.is_finite() && near(p.upper - x, p.upper.abs()))
        })
        .collect();
    let rows = constraints
        .iter()
        .map(|c| {
            let v = c.g.dot(q);
            let scale = c.h.abs()
                + c.g
                    .iter()
                    .zip(q.iter())
                    .map(|(g, x)| (g * x).abs())
                    .sum::<f64>();
            c.equality || near(c.h - v, scale)
        })
        .collect();
    (active, rows)
}

/// Steps of the active-set method before clarabel is asked (each one KKT
/// solve of at most a dozen unknowns). Where it cycles, does not settle
/// within these steps, or the friction cone is active, clarabel's
/// interior-point method decides.
pub const ACTIVE_SET_BUDGET: usize = 40;

/// Solves the bounded, linearly constrained weighted least-squares problem.
#[allow(clippy::too_many_arguments)] // the QP's data, each a different thing
/// `a`, `c`: the affine predictions; `y`, `sigma`: measurements; `bounds`:
/// box on each inner parameter; `constraints`: rows `g·q ≤ h` (or `= h`);
/// `cone`: the friction cone on the Cartesian impulse, where there is one;
/// `reference`: where the data leave a direction free, the minimiser
/// nearest this point (in the unknowns' column-scaled metric) is returned.
///
/// The QP is convex, so a point that is feasible and satisfies the KKT
/// conditions on some active set (multipliers ≥ 0) is its solution. The
/// unconstrained minimiser first (equalities held), then an active-set
/// method (most violated row in, negative multiplier out), each step an
/// exact KKT solve; clarabel only where it does not settle within
/// [`ACTIVE_SET_BUDGET`] steps or the friction cone is active
/// (`docs/inverse.md`, "Inner problem").
pub fn solve(
    a: &DMatrix<f64>,
    c: &DVector<f64>,
    y: &DVector<f64>,
    sigma: &DVector<f64>,
    bounds: &[Param],
    constraints: &[InnerConstraint],
    cone: Option<&Cone>,
    reference: Option<&DVector<f64>>,
) -> InnerSolution {
    solve_within(a, c, y, sigma, bounds, constraints, cone, None, reference)
}

/// [`solve`] with, where given, the energy restriction `energy` as one more
/// second-order cone.
#[allow(clippy::too_many_arguments)] // the QP's data, each a different thing
pub fn solve_within(
    a: &DMatrix<f64>,
    c: &DVector<f64>,
    y: &DVector<f64>,
    sigma: &DVector<f64>,
    bounds: &[Param],
    constraints: &[InnerConstraint],
    cone: Option<&Cone>,
    energy: Option<&EnergyCone>,
    reference: Option<&DVector<f64>>,
) -> InnerSolution {
    let k = bounds.len();
    let nc = constraints.len();
    // Weighted, column-scaled: M = W A D, r = W (y − c), q = D x.
    let mut m = a.clone();
    for (mut row, s) in m.row_iter_mut().zip(sigma.iter()) {
        row /= *s;
    }
    let norms: Vec<f64> = (0..k).map(|j| m.column(j).norm()).collect();
    let negligible = negligible_columns(&norms, bounds, reference);
    let scale: Vec<f64> = (0..k)
        .map(|j| match negligible[j] {
            Some(s) => s,
            None if norms[j] > 0.0 && norms[j].is_finite() => 1.0 / norms[j],
            None => 1.0,
        })
        .collect();
    for (j, s) in scale.iter().enumerate() {
        if negligible[j].is_some() {
            m.column_mut(j).fill(0.0);
        } else {
            m.column_mut(j).scale_mut(*s);
        }
    }
    let r = (y - c).component_div(sigma);
    let x_ref = match reference {
        Some(q) if q.len() == k && q.iter().all(|v| v.is_finite()) => {
            DVector::from_iterator(k, q.iter().zip(&scale).map(|(q, s)| q / s))
        }
        _ => DVector::zeros(k),
    };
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
    if m.iter().chain(r.iter()).any(|v| !v.is_finite())
        || constraints
            .iter()
            .any(|c| !c.h.is_finite() || c.g.iter().any(|v| !v.is_finite()))
    {
        return failed(DVector::zeros(k), Failure::NonFinite);
    }

    // Every row in the scaled variables, normalised to unit length.
    let unit = |e: DVector<f64>, d: f64, origin: Origin| -> Row {
        let n = e.norm().max(1e-300);
        Row {
            e: e / n,
            d: d / n,
            origin,
        }
    };
    let mut equalities: Vec<Row> = Vec::new();
    let mut candidates: Vec<Row> = Vec::new();
    for (j, b) in bounds.iter().enumerate() {
        let ej = DVector::from_fn(k, |i, _| if i == j { 1.0 } else { 0.0 });
        if b.lower == b.upper {
            equalities.push(unit(ej, b.lower / scale[j], Origin::Lower(j)));
            continue;
        }
        if b.lower.is_finite() {
            candidates.push(unit(-&ej, -b.lower / scale[j], Origin::Lower(j)));
        }
        if b.upper.is_finite() {
            candidates.push(unit(ej, b.upper / scale[j], Origin::Upper(j)));
        }
    }
    for (i, con) in constraints.iter().enumerate() {
        let e = DVector::from_iterator(k, (0..k).map(|j| con.g[j] * scale[j]));
        let row = unit(e, con.h, Origin::Constraint(i));
        if con.equality {
            equalities.push(row);
        } else {
            candidates.push(row);
        }
    }

    // A solution on active set `held`: bounds put exactly on their value.
    let settle = |x: &DVector<f64>, held: &[&Row]| -> (DVector<f64>, Vec<bool>, Vec<bool>) {
        let mut q = unscale(x);
        let mut active = vec![false; k];
        let mut active_constraints = vec![false; nc];
        for row in held {
            match row.origin {
                Origin::Lower(j) => {
                    q[j] = bounds[j].lower;
                    active[j] = true;
                }
                Origin::Upper(j) => {
                    q[j] = bounds[j].upper;
                    active[j] = true;
                }
                Origin::Constraint(i) => active_constraints[i] = true,
            }
        }
        (q, active, active_constraints)
    };
    let solution = |q: DVector<f64>, active, active_constraints, used_qp| {
        let chi2 = chi2_of(&q);
        InnerSolution {
            q,
            chi2,
            active,
            active_constraints,
            used_qp,
            ok: true,
            failure: None,
        }
    };

    // 1. The minimiser with the equalities held; 2. an active-set method:
    // add the most violated row, drop a row whose multiplier is negative,
    // each step an exact KKT solve (Nocedal & Wright §16.5); a point that
    // is feasible with every multiplier ≥ 0 is the optimum (convexity).
    let mut held: Vec<usize> = Vec::new();
    let mut seen: Vec<Vec<usize>> = Vec::new();
    for _ in 0..ACTIVE_SET_BUDGET {
        let rows: Vec<&Row> = equalities
            .iter()
            .chain(held.iter().map(|&i| &candidates[i]))
            .collect();
        let Some((x, lambda)) = kkt(&m, &r, &rows, &x_ref) else {
            break;
        };
        // A held row pulling the wrong way: let it go (the most negative).
        let lmax = lambda.amax();
        let worst = held
            .iter()
            .enumerate()
            .map(|(h, _)| (h, lambda[equalities.len() + h]))
            .filter(|(_, l)| *l < -1e-9 * (1.0 + lmax))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((h, _)) = worst {
            held.remove(h);
            continue;
        }
        // The most violated row not held (scaled rows: violations compare).
        let violated = candidates
            .iter()
            .enumerate()
            .filter(|(i, _)| !held.contains(i))
            .map(|(i, row)| (i, row.e.dot(&x) - row.d))
            .filter(|(_, v)| *v > 1e-10 * (1.0 + x.amax()))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        let (q, active, active_constraints) = settle(&x, &rows);
        match violated {
            Some((i, _)) => {
                let mut next = held.clone();
                next.push(i);
                next.sort_unstable();
                if seen.contains(&next) {
                    // A cycle: leave it to the interior-point method.
                    break;
                }
                seen.push(next.clone());
                held = next;
            }
            None if feasible(&q, bounds, constraints, None) => {
                if cone.is_none_or(|c| c.holds(&q)) && energy.is_none_or(|e| e.holds(&q)) {
                    return solution(q, active, active_constraints, !rows.is_empty());
                }
                // The optimum without the cones lies outside one: it is
                // active, clarabel decides.
                break;
            }
            // Feasible by the scaled rows but not within tolerance in the
            // unknowns' own units: clarabel decides.
            None => break,
        }
    }

    // 3. clarabel: ½ xᵀ P x + fᵀ x, P = MᵀM, f = −Mᵀ r; equalities in the
    // zero cone, bounds and rows in the nonnegative cone, friction in a
    // second-order cone.
    let p = m.transpose() * &m;
    let f = -(m.transpose() * &r);
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut rhs = Vec::new();
    for row in equalities.iter().chain(&candidates) {
        rows.push(row.e.iter().copied().collect());
        rhs.push(row.d);
    }
    let mut cones = Vec::new();
    if !equalities.is_empty() {
        cones.push(ZeroConeT(equalities.len()));
    }
    if !candidates.is_empty() {
        cones.push(NonnegativeConeT(candidates.len()));
    }
    if let Some(cone) = cone {
        // s = b − A x ∈ SOC with s = (μ S_n, S_t, S_b), S = D x.
        for (row_of, factor) in cone.ntb.iter().zip([cone.mu, 1.0, 1.0]) {
            let mut row = vec![0.0; k];
            row[*row_of] = -factor * scale[*row_of];
            rows.push(row);
            rhs.push(0.0);
        }
        cones.push(SecondOrderConeT(3));
    }
    if let Some(e) = energy {
        // ½‖z‖² ≤ t with z = P q + p₀, t = g·q + h, scaled by the energy
        // size E: s = (t/E + ½, t/E − ½, z/√E) ∈ SOC, since
        // (t/E + ½)² − (t/E − ½)² = 2t/E ≥ ‖z‖²/E. s = b − A x, q = D x.
        let (big, root) = (e.scale, e.scale.sqrt());
        let tangent: Vec<f64> = (0..k).map(|j| -e.g[j] * scale[j] / big).collect();
        rows.push(tangent.clone());
        rhs.push(e.h / big + 0.5);
        rows.push(tangent);
        rhs.push(e.h / big - 0.5);
        for i in 0..e.p.nrows() {
            rows.push((0..k).map(|j| -e.p[(i, j)] * scale[j] / root).collect());
            rhs.push(e.p0[i] / root);
        }
        cones.push(SecondOrderConeT(2 + e.p.nrows()));
    }
    let fallback = |why: Failure| failed(unscale(&least_squares(&m, &r)), why);
    if rows.is_empty() {
        return fallback(Failure::Solver("clarabel: nothing to solve"));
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
    let f: Vec<f64> = f.iter().copied().collect();
    let Ok(mut solver) = DefaultSolver::new(&p_csc, &f, &a_csc, &rhs, &cones, settings) else {
        return fallback(Failure::Solver("clarabel: setup failed"));
    };
    solver.solve();
    let status = solver.solution.status;
    if !matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        return fallback(Failure::of(status));
    }
    let x = DVector::from_vec(solver.solution.x.clone());
    let mut q = unscale(&x);
    for (qj, b) in q.iter_mut().zip(bounds) {
        *qj = qj.clamp(b.lower, b.upper);
    }
    if let Some(cone) = cone {
        cone.project(&mut q);
    }

    // Polish: hold the rows clarabel found active with equality and solve
    // exactly (KKT), because an interior-point answer sits off an active
    // bound by up to ~1e-4 (`../shared/notes/dependencies.md`). On the cone
    // (not a row) the interior-point answer, at tolerance 1e-12 and
    // projected onto the cone, is the answer.
    let on_cone = cone.is_some_and(|c| c.excess(&q) >= -1e-7 * (1.0 + q.norm()))
        || energy.is_some_and(|e| e.excess(&q) >= -1e-7 * e.scale);
    let xs = DVector::from_iterator(k, q.iter().zip(&scale).map(|(q, s)| q / s));
    let held: Vec<&Row> = equalities
        .iter()
        .chain(
            candidates
                .iter()
                .filter(|row| (row.d - row.e.dot(&xs)).abs() <= 1e-6 * (1.0 + xs.norm())),
        )
        .collect();
    let (_, active, active_constraints) = settle(&xs, &held);
    let polished = if on_cone {
        None
    } else {
        kkt(&m, &r, &held, &x_ref).map(|(x, _)| settle(&x, &held).0)
    };
    let q = match polished {
        Some(pq)
            if feasible(&pq, bounds, constraints, cone)
                && energy.is_none_or(|e| e.holds(&pq))
                && chi2_of(&pq) <= chi2_of(&q) * (1.0 + 1e-9) + 1e-12 =>
        {
            pq
        }
        _ => q,
    };
    solution(q, active, active_constraints, true)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimation::params::ParamKind;

    fn param(lower: f64, upper: f64) -> Param {
        Param {
            kind: ParamKind::Magnitude,
            lower,
            upper,
            scan: true,
        }
    }

    /// The SVD path alone: the reference the factorised solves must match.
    fn svd_least_squares(m: &DMatrix<f64>, r: &DVector<f64>) -> DVector<f64> {
        let svd = m.clone().svd(true, true);
        let tol = svd.singular_values.max() * 1e-12 * (m.nrows().max(m.ncols()) as f64);
        svd.solve(r, tol).unwrap()
    }

    /// QR where `M` has full rank, SVD (minimum norm) where it does not:
    /// the same minimiser as the SVD alone, to round-off, on seeded random
    /// systems of the inner block's sizes, full-rank and rank-deficient.
    #[test]
    fn factorised_least_squares_matches_the_svd() {
        let mut g = crate::rng::SplitMix64::new(11);
        for case in 0..200 {
            let (n, k) = (3 + case % 10, 1 + case % 5);
            let mut m = DMatrix::from_fn(n, k, |_, _| g.normal());
            if case % 4 == 0 && k >= 2 {
                // A column repeated: rank-deficient, a free direction.
                let c = m.column(0).into_owned();
                m.set_column(k - 1, &c);
            }
            let r = DVector::from_fn(n, |_, _| g.normal());
            let (x, x_svd) = (least_squares(&m, &r), svd_least_squares(&m, &r));
            let scale = 1.0 + x_svd.amax();
            assert!(
                (&x - &x_svd).amax() <= 1e-9 * scale,
                "case {case} ({n}×{k}): {x} vs {x_svd}"
            );
        }
    }

    /// A column that moves the residuals by less than a millionth of the
    /// largest (both at their typical sizes) is no information: its unknown
    /// stays at the reference instead of fitting the residual it cannot
    /// explain (the exact least-squares value would be 0.3 / 1e-9 = 3e8);
    /// just above the threshold it is fitted as before.
    #[test]
    fn a_negligible_column_leaves_its_unknown_at_the_reference() {
        let speed = |i| Param {
            kind: ParamKind::Speed(i),
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            scan: true,
        };
        let bounds = [speed(0), speed(1)];
        let reference = DVector::from_vec(vec![10.0, 12.0]);
        let y = DVector::from_vec(vec![9.0, 0.3]);
        let s = DVector::from_element(2, 1.0);
        let c = DVector::zeros(2);
        // Typical sizes 10 and 12: column 2 at 1e-9 × 12 against 10.
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1e-9]);
        let sol = solve(&a, &c, &y, &s, &bounds, &[], None, Some(&reference));
        assert!(sol.ok);
        assert!((sol.q[0] - 9.0).abs() < 1e-12, "{}", sol.q);
        assert!((sol.q[1] - 12.0).abs() < 1e-9, "{}", sol.q);
        // 1e-5 × 12 against 10: informative, fitted exactly (q = 0.3 / 1e-5).
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1e-5]);
        let sol = solve(&a, &c, &y, &s, &bounds, &[], None, Some(&reference));
        assert!((sol.q[1] - 3e4).abs() < 1e-6 * 3e4, "{}", sol.q);
        // Without a reference no column is judged: the exact fit.
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1e-9]);
        let sol = solve(&a, &c, &y, &s, &bounds, &[], None, None);
        assert!((sol.q[1] - 3e8).abs() < 1e-3 * 3e8, "{}", sol.q);
        // An impulse is judged against impulses only: heavy vehicles with
        // precise velocities make a speed's column 10⁹ times an impulse
        // component's (at a nominal |S| of 1 N·s), and the impulse is still
        // fitted (q = 0.3 / 1e-9); its binormal part, 10⁻⁹ of the normal
        // one, is not (it stays at the reference 0).
        let impulse = |a| Param {
            kind: ParamKind::Impulse(a),
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            scan: true,
        };
        let bounds = [speed(0), impulse(0), impulse(2)];
        let reference = DVector::from_vec(vec![10.0, 1.0, 0.0]);
        let a = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.0, 1e-9, 0.0, 0.0, 1e-9, 1e-18]);
        let y = DVector::from_vec(vec![9.0, 0.3, 0.3]);
        let s = DVector::from_element(3, 1.0);
        let c = DVector::zeros(3);
        let sol = solve(&a, &c, &y, &s, &bounds, &[], None, Some(&reference));
        assert!((sol.q[1] - 3e8).abs() < 1e-6 * 3e8, "{}", sol.q);
        assert!(sol.q[2].abs() < 1e-6, "{}", sol.q);
    }

    /// The KKT solve by LU (regular) or SVD (singular: a free direction on
    /// the face) gives the SVD's minimiser nearest the reference point.
    #[test]
    fn factorised_kkt_matches_the_svd() {
        let mut g = crate::rng::SplitMix64::new(12);
        for case in 0..200 {
            let (n, k) = (4 + case % 8, 2 + case % 4);
            let mut m = DMatrix::from_fn(n, k, |_, _| g.normal());
            if case % 3 == 0 {
                m.column_mut(k - 1).fill(0.0);
            }
            let r = DVector::from_fn(n, |_, _| g.normal());
            let e = DVector::from_fn(k, |_, _| g.normal()).normalize();
            let row = Row {
                e,
                d: g.normal(),
                origin: Origin::Constraint(0),
            };
            let x_ref = DVector::from_fn(k, |_, _| g.normal());
            let (x, lambda) = kkt(&m, &r, &[&row], &x_ref).expect("solvable");
            // The SVD of the same KKT system, by hand.
            let rr = &r - &m * &x_ref;
            let mut a = DMatrix::zeros(k + 1, k + 1);
            a.view_mut((0, 0), (k, k)).copy_from(&(m.transpose() * &m));
            for j in 0..k {
                a[(k, j)] = row.e[j];
                a[(j, k)] = row.e[j];
            }
            let mut rhs = DVector::zeros(k + 1);
            rhs.rows_mut(0, k).copy_from(&(m.transpose() * &rr));
            rhs[k] = row.d - row.e.dot(&x_ref);
            let z = svd_least_squares(&a, &rhs);
            let x_svd = &x_ref + z.rows(0, k);
            let scale = 1.0 + x_svd.amax();
            assert!(
                (&x - &x_svd).amax() <= 1e-8 * scale,
                "case {case}: {x} vs {x_svd}"
            );
            assert!(
                (lambda[0] - z[k]).abs() <= 1e-8 * (1.0 + z[k].abs()),
                "case {case}"
            );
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
            None,
            None,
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
            None,
            None,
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
            None,
            None,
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
            equality: false,
        };
        let sol = solve(
            &a,
            &c,
            &y,
            &s,
            &[param(-10.0, 10.0), param(-10.0, 10.0)],
            &[con],
            None,
            None,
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

    #[test]
    fn an_equality_row_with_an_active_bound() {
        // min (q1 − 3)² + (q2 − 1)² with q1 + q2 = 2 and q2 ≥ 0.5 (σ = 1):
        // on the line the minimiser (2, 0) breaks q2 ≥ 0.5, so q = (1.5, 0.5),
        // χ² = 1.5² + 0.5² = 2.5 (by hand).
        let a = DMatrix::identity(2, 2);
        let c = DVector::zeros(2);
        let y = DVector::from_vec(vec![3.0, 1.0]);
        let s = DVector::from_element(2, 1.0);
        let con = InnerConstraint {
            name: "sum".into(),
            g: DVector::from_vec(vec![1.0, 1.0]),
            h: 2.0,
            equality: true,
        };
        let sol = solve(
            &a,
            &c,
            &y,
            &s,
            &[param(-10.0, 10.0), param(0.5, 10.0)],
            &[con],
            None,
            None,
        );
        assert!(sol.ok);
        assert_eq!(sol.q[1], 0.5);
        assert!((sol.q[0] - 1.5).abs() < 1e-12, "{}", sol.q);
        assert!((sol.chi2 - 2.5).abs() < 1e-10);
        assert_eq!(sol.active, vec![false, true]);
        assert_eq!(sol.active_constraints, vec![true]);
    }

    #[test]
    fn a_free_direction_on_a_face_still_gives_a_minimiser() {
        // One measurement y = q1 + q2 = 4 for two unknowns, q1 ∈ [0, 1],
        // q2 ∈ [0, 10], and a row q1 − q2 ≤ −3.5: a whole segment fits
        // exactly (χ² = 0); the solver must return a point of it, not fail.
        let a = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
        let c = DVector::zeros(1);
        let y = DVector::from_element(1, 4.0);
        let s = DVector::from_element(1, 0.1);
        let con = InnerConstraint {
            name: "difference".into(),
            g: DVector::from_vec(vec![1.0, -1.0]),
            h: -3.5,
            equality: false,
        };
        let bounds = [param(0.0, 1.0), param(0.0, 10.0)];
        let sol = solve(
            &a,
            &c,
            &y,
            &s,
            &bounds,
            std::slice::from_ref(&con),
            None,
            None,
        );
        assert!(sol.ok, "{sol:?}");
        assert!(sol.chi2 < 1e-18, "{}", sol.chi2);
        assert!(feasible(&sol.q, &bounds, &[con], None), "{}", sol.q);
    }

    #[test]
    fn the_friction_cone_projects_the_impulse() {
        // min (S_n − 1)² + (S_t − 2)² + S_b² (σ = 1) inside √(S_t² + S_b²) ≤
        // 0.5 S_n: the projection of (1, 2, 0) onto the cone of half-angle
        // atan 0.5 is (1.6, 0.8, 0) (by hand: distance along the edge
        // 2/√1.25), χ² = 0.6² + 1.2² = 1.8.
        let a = DMatrix::identity(3, 3);
        let c = DVector::zeros(3);
        let y = DVector::from_vec(vec![1.0, 2.0, 0.0]);
        let s = DVector::from_element(3, 1.0);
        let cone = Cone {
            ntb: [0, 1, 2],
            mu: 0.5,
        };
        let bounds = [
            param(0.0, f64::INFINITY),
            param(f64::NEG_INFINITY, f64::INFINITY),
            param(f64::NEG_INFINITY, f64::INFINITY),
        ];
        let sol = solve(&a, &c, &y, &s, &bounds, &[], Some(&cone), None);
        assert!(sol.ok && sol.used_qp, "{sol:?}");
        assert!((sol.q[0] - 1.6).abs() < 1e-6, "{}", sol.q);
        assert!((sol.q[1] - 0.8).abs() < 1e-6, "{}", sol.q);
        assert!(sol.q[2].abs() < 1e-6, "{}", sol.q);
        assert!((sol.chi2 - 1.8).abs() < 1e-6, "{}", sol.chi2);
        assert!(cone.excess(&sol.q) <= 1e-9, "{}", cone.excess(&sol.q));
        // Inside the cone already: the plain least-squares answer.
        let inside = DVector::from_vec(vec![2.0, 0.5, 0.2]);
        let sol = solve(&a, &c, &inside, &s, &bounds, &[], Some(&cone), None);
        assert!(!sol.used_qp && (sol.q - inside).norm() < 1e-12);
    }

    /// The energy restriction as a cone: min (q₁ − 3)² + q₂² (σ = 1) within
    /// ½ (q₁² + q₂²) ≤ q₁, i.e. the disc (q₁ − 1)² + q₂² ≤ 1 (P = I, p₀ = 0,
    /// g = (1, 0), h = 0): by hand the nearest point of the disc to (3, 0)
    /// is (2, 0), χ² = 1, on the boundary. With the disc shifted to hold
    /// (3, 0) the plain least-squares answer, no clarabel.
    #[test]
    fn the_energy_restriction_is_held_as_a_cone() {
        let a = DMatrix::identity(2, 2);
        let c = DVector::zeros(2);
        let y = DVector::from_vec(vec![3.0, 0.0]);
        let s = DVector::from_element(2, 1.0);
        let bounds = [param(-10.0, 10.0), param(-10.0, 10.0)];
        let mut energy = EnergyCone {
            p: DMatrix::identity(2, 2),
            p0: DVector::zeros(2),
            g: DVector::from_vec(vec![1.0, 0.0]),
            h: 0.0,
            scale: 1.0,
        };
        let sol = solve_within(&a, &c, &y, &s, &bounds, &[], None, Some(&energy), None);
        assert!(sol.ok && sol.used_qp, "{sol:?}");
        assert!((sol.q[0] - 2.0).abs() < 1e-6, "{}", sol.q);
        assert!(sol.q[1].abs() < 1e-6, "{}", sol.q);
        assert!((sol.chi2 - 1.0).abs() < 1e-6, "{}", sol.chi2);
        assert!(energy.excess(&sol.q) <= 1e-9, "{}", energy.excess(&sol.q));
        assert!(energy.excess(&sol.q) >= -1e-6, "{}", energy.excess(&sol.q));
        // ½‖q‖² ≤ q₁ + 2: (3, 0) gives 4.5 ≤ 5, inside.
        energy.h = 2.0;
        let sol = solve_within(&a, &c, &y, &s, &bounds, &[], None, Some(&energy), None);
        assert!(!sol.used_qp && (&sol.q - &y).norm() < 1e-12, "{sol:?}");
    }
}
