//! Linearised uncertainty and identifiability at the optimum.
//!
//! `J` is the Jacobian of the normalised residuals `(predicted − measured)/σ`
//! with respect to the free parameters (those not on a bound), by central
//! differences of the forward model. With `J D` column-scaled to unit columns
//! and its SVD `U S Vᵀ`, the covariance is `C = D V S⁻² Vᵀ D`, the standard
//! Gauss–Newton covariance `(JᵀJ)⁻¹` computed stably. A singular value below
//! `identifiability_ratio × largest` is a direction the data do not determine
//! (`docs/inverse.md`, "Identifiability").

use nalgebra::{DMatrix, DVector};

use super::params::NEGLIGIBLE_COLUMN;
use super::problem::{ParamKind, Problem, State};

/// The linearisation at the optimum.
#[derive(Debug, Clone)]
pub struct Linearization {
    /// Free parameters, in the order of the covariance's rows.
    pub free: Vec<ParamKind>,
    /// Covariance of the free parameters (SI, radians); `None` when not identifiable.
    pub covariance: Option<DMatrix<f64>>,
    /// Smallest over largest singular value of the column-scaled Jacobian.
    pub singular_ratio: f64,
    /// The least-determined direction (SI, radians), scaled so its largest
    /// component is 1, where not identifiable.
    pub null_direction: Option<Vec<(ParamKind, f64)>>,
    /// Undetermined directions that do not move the speeds (nuisance).
    pub nuisance: Vec<Vec<(ParamKind, f64)>>,
    /// The nuisance directions as unit vectors in column-scaled coordinates,
    /// with the column scale (physical = scaled ∘ scale).
    nuisance_scaled: Vec<DVector<f64>>,
    scale: Vec<f64>,
    /// Jacobian of the normalised residuals over `free` (unscaled).
    pub jacobian: DMatrix<f64>,
}

/// The size over which a parameter's influence on the residuals is judged
/// ([`ParamKind::typical_size`]) at state `s`.
fn typical_size(kind: ParamKind, s: &State) -> f64 {
    kind.typical_size(s.get(kind), s.magnitude)
}

/// Finite-difference step for a parameter.
fn step(kind: ParamKind, x: f64) -> f64 {
    match kind {
        ParamKind::Heading(_) | ParamKind::Azimuth | ParamKind::Elevation => 1e-6,
        ParamKind::Contact(..) => 1e-6,
        _ => 1e-6 * x.abs().max(1.0),
    }
}

/// Central-difference gradient of `f` with respect to `params` at `s`.
pub fn gradient(
    s: &State,
    params: &[ParamKind],
    f: impl Fn(&State) -> DVector<f64>,
) -> DMatrix<f64> {
    let f0 = f(s);
    let mut j = DMatrix::zeros(f0.len(), params.len());
    for (col, &k) in params.iter().enumerate() {
        let h = step(k, s.get(k));
        let (mut p, mut m) = (*s, *s);
        p.set(k, s.get(k) + h);
        m.set(k, s.get(k) - h);
        j.set_column(col, &((f(&p) - f(&m)) / (2.0 * h)));
    }
    j
}

/// An orthonormal basis of the null space of `a` (rows: constraint
/// gradients), by the symmetric eigen-decomposition of `aᵀa`.
fn null_space(a: &DMatrix<f64>, n: usize) -> DMatrix<f64> {
    if a.nrows() == 0 {
        return DMatrix::identity(n, n);
    }
    let eig = (a.transpose() * a).symmetric_eigen();
    let big = eig.eigenvalues.amax().max(1e-300);
    let keep: Vec<usize> = (0..n)
        .filter(|&i| eig.eigenvalues[i] <= 1e-12 * big)
        .collect();
    if keep.is_empty() {
        return DMatrix::zeros(n, 0);
    }
    DMatrix::from_columns(
        &keep
            .iter()
            .map(|&i| eig.eigenvectors.column(i).into_owned())
            .collect::<Vec<_>>(),
    )
}

/// Linearises `problem` at `s` over the parameters `free`, on the surface
/// where the `active` constraints (functions of the state, zero on their
/// boundary) hold with equality: the covariance is `Z (Zᵀ JᵀJ Z)⁻¹ Zᵀ`, `Z`
/// a basis of the directions that keep them (`docs/inverse.md`, "Uncertainty").
///
/// Directions whose singular value is below `ratio_limit` of the largest are
/// undetermined. Where none of them moves a parameter of `interest` (the
/// speeds), they are *nuisance* directions: reported, projected out of the
/// covariance (pseudo-inverse), and the answer stays usable.
pub fn linearize(
    problem: &Problem,
    s: &State,
    free: &[ParamKind],
    active: &[&dyn Fn(&State) -> f64],
    interest: &[ParamKind],
    ratio_limit: f64,
) -> Linearization {
    let nf = free.len();
    let j = gradient(s, free, |st| problem.residuals(st));
    let empty = |ratio: f64| Linearization {
        free: free.to_vec(),
        covariance: Some(DMatrix::zeros(nf, nf)),
        singular_ratio: ratio,
        null_direction: None,
        nuisance: vec![],
        nuisance_scaled: vec![],
        scale: vec![1.0; nf],
        jacobian: j.clone(),
    };
    if nf == 0 {
        return empty(1.0);
    }
    // Unit columns, except a column that is negligible at the parameters'
    // typical sizes: scaled to unit it would be round-off (of a trajectory
    // run, a frame rotation) blown up into a direction the data seem to
    // fix. It keeps its physical size relative to the largest column, so
    // its singular value stays small and it is named as undetermined
    // (`docs/inverse.md`, "Identifiability"; found on rest poses alone,
    // where nothing in plan view sees the binormal impulse: σ(|S|) of
    // 6·10¹⁰ N·s with "converged" and no warning).
    let norms: Vec<f64> = (0..nf).map(|c| j.column(c).norm()).collect();
    let typical: Vec<f64> = free.iter().map(|k| typical_size(*k, s)).collect();
    let widest = norms
        .iter()
        .zip(&typical)
        .map(|(n, a)| n * a)
        .filter(|w| w.is_finite())
        .fold(0.0, f64::max);
    let scale: Vec<f64> = (0..nf)
        .map(|c| {
            let n = norms[c];
            if !(n > 0.0 && n.is_finite()) {
                1.0
            } else if n * typical[c] < NEGLIGIBLE_COLUMN * widest {
                typical[c] / widest
            } else {
                1.0 / n
            }
        })
        .collect();
    let d = DMatrix::from_diagonal(&DVector::from_vec(scale.clone()));
    let js = &j * &d;
    let a = if active.is_empty() {
        DMatrix::zeros(0, nf)
    } else {
        gradient(s, free, |st| {
            DVector::from_iterator(active.len(), active.iter().map(|f| f(st)))
        }) * &d
    };
    let z = null_space(&a, nf);
    if z.ncols() == 0 {
        // The active constraints fix every free parameter.
        return empty(1.0);
    }
    // Eigen-decomposition of the reduced normal matrix: its eigenvalues are the
    // squared singular values, with a full set of directions even where there
    // are fewer residuals than parameters.
    let jz = &js * &z;
    let eig = (jz.transpose() * &jz).symmetric_eigen();
    let lmax = eig.eigenvalues.amax().max(0.0);
    let sv: Vec<f64> = eig.eigenvalues.iter().map(|l| l.max(0.0).sqrt()).collect();
    let smax = lmax.sqrt();
    let weak: Vec<usize> = (0..sv.len())
        .filter(|&i| smax == 0.0 || sv[i] < ratio_limit * smax)
        .collect();
    let ratio = if smax > 0.0 {
        sv.iter().cloned().fold(f64::INFINITY, f64::min) / smax
    } else {
        0.0
    };
    // A direction in physical units, scaled so its largest component is ±1.
    let physical = |col: usize| -> Vec<(ParamKind, f64)> {
        let dir = &z * eig.eigenvectors.column(col);
        let phys: Vec<f64> = dir.iter().zip(&scale).map(|(x, s)| x * s).collect();
        let big = phys
            .iter()
            .fold(0.0f64, |a, x| if x.abs() > a.abs() { *x } else { a });
        free.iter().zip(&phys).map(|(k, x)| (*k, x / big)).collect()
    };
    let touches_interest = |col: usize| -> bool {
        let dir = &z * eig.eigenvectors.column(col);
        free.iter()
            .zip(dir.iter())
            .any(|(k, x)| interest.contains(k) && x.abs() > 1e-4)
    };
    if let Some(&w) = weak.iter().find(|&&i| touches_interest(i)) {
        return Linearization {
            free: free.to_vec(),
            covariance: None,
            singular_ratio: ratio,
            null_direction: Some(physical(w)),
            nuisance: vec![],
            nuisance_scaled: vec![],
            scale,
            jacobian: j,
        };
    }
    // Pseudo-inverse over the determined directions.
    let mut cz = DMatrix::zeros(z.ncols(), z.ncols());
    for i in (0..sv.len()).filter(|i| !weak.contains(i)) {
        let v = eig.eigenvectors.column(i);
        cz += (v * v.transpose()) / eig.eigenvalues[i];
    }
    let cov = &d * &z * cz * z.transpose() * &d;
    Linearization {
        free: free.to_vec(),
        covariance: Some(cov),
        singular_ratio: ratio,
        null_direction: None,
        nuisance: weak.iter().map(|&i| physical(i)).collect(),
        nuisance_scaled: weak
            .iter()
            .map(|&i| &z * eig.eigenvectors.column(i))
            .collect(),
        scale,
        jacobian: j,
    }
}

impl Linearization {
    /// Linearised σ of a derived scalar `f` (delta method, `σ² = gᵀ C g`).
    pub fn sigma_of(&self, s: &State, f: impl Fn(&State) -> f64) -> Option<f64> {
        let c = self.covariance.as_ref()?;
        if self.free.is_empty() {
            return Some(0.0);
        }
        let g = gradient(s, &self.free, |st| DVector::from_element(1, f(st)));
        if self.moved_by_nuisance(&g.row(0).transpose()) {
            return None;
        }
        let var = (&g * c * g.transpose())[(0, 0)];
        let sigma = var.is_finite().then(|| var.max(0.0).sqrt())?;
        (!self.moved_along_nuisance(s, &f, sigma)).then_some(sigma)
    }

    /// Whether moving along a nuisance direction by its largest
    /// parameter's typical size ([`typical_size`]; the data do not bound the
    /// move) changes `f` by more than `sigma`: a quantity flat to first order
    /// there but not beyond, like |S| where the free binormal impulse is
    /// zero (`|S| = √(S_plan² + S_b²)`; found on rest poses alone, where
    /// |S| was shown ± 729 N·s though any S_b fits).
    fn moved_along_nuisance(&self, s: &State, f: &dyn Fn(&State) -> f64, sigma: f64) -> bool {
        let f0 = f(s);
        self.nuisance.iter().any(|dir| {
            let Some(&(lead, _)) = dir.iter().max_by(|a, b| a.1.abs().total_cmp(&b.1.abs())) else {
                return false;
            };
            let t = typical_size(lead, s);
            [t, -t].iter().any(|t| {
                let mut moved = *s;
                for (k, x) in dir {
                    moved.set(*k, s.get(*k) + t * x);
                }
                let d = (f(&moved) - f0).abs();
                d.is_finite() && d > sigma.max(1e-9 * f0.abs())
            })
        })
    }

    /// σ of a free parameter; `None` where a nuisance direction moves it
    /// (the data do not determine it, though they determine the speeds).
    pub fn sigma_param(&self, k: ParamKind) -> Option<f64> {
        let c = self.covariance.as_ref()?;
        let i = self.free.iter().position(|f| *f == k)?;
        let mut g = DVector::zeros(self.free.len());
        g[i] = 1.0;
        if self.moved_by_nuisance(&g) {
            return None;
        }
        Some(c[(i, i)].max(0.0).sqrt())
    }

    /// Whether a quantity with gradient `g` (physical, over the free
    /// parameters) changes along a nuisance direction: by more than 10⁻⁴ of
    /// its gradient's length in scaled coordinates, the threshold that decides
    /// whether a direction touches the speeds.
    fn moved_by_nuisance(&self, g: &DVector<f64>) -> bool {
        let gs = DVector::from_iterator(g.len(), g.iter().zip(&self.scale).map(|(g, s)| g * s));
        let n = gs.norm();
        n > 0.0
            && self
                .nuisance_scaled
                .iter()
                .any(|v| gs.dot(v).abs() > 1e-4 * n)
    }

    /// Gradient of a scalar of the state over the free parameters.
    pub fn grad(&self, s: &State, f: &dyn Fn(&State) -> f64) -> DVector<f64> {
        gradient(s, &self.free, |st| DVector::from_element(1, f(st)))
            .row(0)
            .transpose()
    }

    /// How the estimate moves with a change of the residuals: `dp = −C Jᵀ dr`.
    pub fn response(&self, dr: &DVector<f64>) -> Option<DVector<f64>> {
        let c = self.covariance.as_ref()?;
        Some(-(c * self.jacobian.transpose() * dr))
    }
}

/// A candidate measurement: its name, its prediction, its σ.
pub type Candidate<'a> = (String, &'a dyn Fn(&State) -> f64, f64);

/// Which of the candidate measurements (name, function of the state, σ)
/// would, added to the data, leave no undetermined direction that moves a
/// quantity of `interest` (a speed, a heading; a nuisance may stay free): each is tried
/// alone as one more row of the Jacobian (`docs/uncertainty.md`,
/// "Identifiability").
pub fn pins(
    s: &State,
    lin: &Linearization,
    candidates: &[Candidate],
    interest: &[ParamKind],
    ratio_limit: f64,
) -> Vec<String> {
    let nf = lin.free.len();
    candidates
        .iter()
        .filter(|(_, f, sigma)| {
            let row = gradient(s, &lin.free, |st| DVector::from_element(1, f(st))) / *sigma;
            let mut j = lin
                .jacobian
                .clone()
                .resize_vertically(lin.jacobian.nrows() + 1, 0.0);
            j.row_mut(lin.jacobian.nrows()).copy_from(&row.row(0));
            for c in 0..nf {
                let n = j.column(c).norm();
                if n > 0.0 && n.is_finite() {
                    j.column_mut(c).scale_mut(1.0 / n);
                }
            }
            let eig = (j.transpose() * &j).symmetric_eigen();
            let lmax = eig.eigenvalues.amax();
            // Pinned: no direction left undetermined moves a quantity of
            // interest (a nuisance nothing measures may stay free).
            lmax > 0.0
                && (0..nf).all(|c| {
                    eig.eigenvalues[c].max(0.0).sqrt() >= ratio_limit * lmax.sqrt()
                        || lin
                            .free
                            .iter()
                            .zip(eig.eigenvectors.column(c).iter())
                            .all(|(k, x)| !interest.contains(k) || x.abs() <= 1e-4)
                })
        })
        .map(|(name, ..)| name.clone())
        .collect()
}
