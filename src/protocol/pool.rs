//! θ and θ_b pooled over runs (`docs/fit-theta.md`, "Pooled").
//!
//! θ = S_n/S_t runs to ±∞ for a central impact, so runs are pooled in the
//! bounded direction angles of the impulse, φ = atan2(S_t, S_n) ∈ [−90°, 90°]
//! (θ = cot φ, Brach's μ = tan φ) and ψ = atan2(S_b, √(S_n² + S_t²)), and θ,
//! θ_b are reported from them. Everything is accumulated in one pass in run
//! order, in memory that does not grow with the number of runs:
//!
//! - between-run moments (Welford) of φ and ψ and the mean of each run's
//!   measurement covariance: the spread τ² = s² − mean σ² (Hedges' moment
//!   estimator), clipped at 0;
//! - the *common-direction* weighted least squares (all runs share one φ, ψ):
//!   each run adds its rows `L⁻¹ [I | (φ, ψ)]`, `L Lᵀ` its covariance of
//!   (φ, ψ), to a tall system whose R factor is kept by a streamed QR (faer),
//!   giving the estimate, its σ and χ² (Cochran's Q);
//! - quantiles of φ, ψ and atan θ_b (all bounded): exact up to
//!   [`EXACT_CAP`] values, then a histogram of 0.01° bins. θ = cot φ is
//!   decreasing on each side of φ = 0, so θ's quantiles are the images of φ's
//!   (in reverse order) when every run's φ has one sign; when the runs
//!   straddle a central impact they are not reported (θ jumps from −∞ to +∞
//!   there), nor are θ_b's (also a ratio to S_t).

use std::collections::HashMap;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::qr::no_pivoting::factor::{
    qr_in_place, qr_in_place_scratch, recommended_block_size,
};
use faer::{Mat, Par};
use nalgebra::Matrix2;

use super::theta::RunFit;
use crate::stats::chi2_p_value;
use crate::value::Measured;

/// Values kept exactly for the quantiles before switching to a histogram.
pub const EXACT_CAP: usize = 20_000;
/// Histogram bins over [−90°, 90°]: 0.01° each.
pub const BINS: usize = 18_000;
/// Rows buffered before they are folded into the streamed QR.
const QR_BLOCK: usize = 1024;

/// Running mean and variance (Welford 1962), with a cross moment.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Moments {
    n: usize,
    mean: [f64; 2],
    m2: [f64; 3],
}

impl Moments {
    fn add(&mut self, x: [f64; 2]) {
        self.n += 1;
        let n = self.n as f64;
        let d = [x[0] - self.mean[0], x[1] - self.mean[1]];
        self.mean[0] += d[0] / n;
        self.mean[1] += d[1] / n;
        let e = [x[0] - self.mean[0], x[1] - self.mean[1]];
        self.m2[0] += d[0] * e[0];
        self.m2[1] += d[1] * e[1];
        self.m2[2] += d[0] * e[1];
    }

    /// Sample covariance (n − 1), `None` below two values.
    fn cov(&self) -> Option<Matrix2<f64>> {
        (self.n >= 2).then(|| {
            let k = (self.n - 1) as f64;
            Matrix2::new(self.m2[0], self.m2[2], self.m2[2], self.m2[1]) / k
        })
    }
}

/// Quantiles of values within [lo, hi]: exact, then binned.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BoundedQuantiles {
    lo: f64,
    hi: f64,
    exact: Vec<f64>,
    bins: Option<Vec<u32>>,
    n: usize,
    min: f64,
    max: f64,
}

/// The quantiles reported.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Quantiles {
    /// Smallest value.
    pub min: f64,
    /// 5 %.
    pub p05: f64,
    /// 25 %.
    pub p25: f64,
    /// Median.
    pub p50: f64,
    /// 75 %.
    pub p75: f64,
    /// 95 %.
    pub p95: f64,
    /// Largest value.
    pub max: f64,
}

impl Quantiles {
    /// Each quantile mapped by a non-increasing function (the order reverses).
    pub fn map_reversed(&self, f: impl Fn(f64) -> f64) -> Self {
        Self {
            min: f(self.max),
            p05: f(self.p95),
            p25: f(self.p75),
            p50: f(self.p50),
            p75: f(self.p25),
            p95: f(self.p05),
            max: f(self.min),
        }
    }

    /// Each quantile mapped by a non-decreasing function.
    pub fn map(&self, f: impl Fn(f64) -> f64) -> Self {
        Self {
            min: f(self.min),
            p05: f(self.p05),
            p25: f(self.p25),
            p50: f(self.p50),
            p75: f(self.p75),
            p95: f(self.p95),
            max: f(self.max),
        }
    }
}

impl BoundedQuantiles {
    /// For values within `[lo, hi]` (values outside fall in the edge bins).
    pub fn new(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            exact: Vec::new(),
            bins: None,
            n: 0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        }
    }

    fn bin(&self, x: f64) -> usize {
        let k = ((x - self.lo) / (self.hi - self.lo) * BINS as f64).floor();
        (k.max(0.0) as usize).min(BINS - 1)
    }

    /// Adds a value.
    pub fn add(&mut self, x: f64) {
        self.n += 1;
        self.min = self.min.min(x);
        self.max = self.max.max(x);
        let k = self.bin(x);
        if let Some(bins) = &mut self.bins {
            bins[k] += 1;
            return;
        }
        self.exact.push(x);
        if self.exact.len() > EXACT_CAP {
            let mut bins = vec![0u32; BINS];
            for &v in &self.exact {
                bins[self.bin(v)] += 1;
            }
            self.exact = Vec::new();
            self.bins = Some(bins);
        }
    }

    /// Number of values.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether no value was added.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Whether the quantiles are exact (not binned).
    pub fn is_exact(&self) -> bool {
        self.bins.is_none()
    }

    /// The q-quantile, linear between order statistics (type 7 of Hyndman &
    /// Fan 1996); from the histogram, linear within the bin.
    pub fn quantile(&self, q: f64) -> Option<f64> {
        if self.n == 0 {
            return None;
        }
        let rank = q * (self.n - 1) as f64;
        match &self.bins {
            None => {
                let mut v = self.exact.clone();
                v.sort_by(f64::total_cmp);
                Some(type7(&v, q))
            }
            Some(bins) => {
                let width = (self.hi - self.lo) / BINS as f64;
                let mut below = 0.0;
                for (k, &c) in bins.iter().enumerate() {
                    let c = c as f64;
                    if c > 0.0 && below + c > rank {
                        let x = self.lo + width * (k as f64 + (rank - below + 0.5) / c);
                        return Some(x.clamp(self.min, self.max));
                    }
                    below += c;
                }
                Some(self.max)
            }
        }
    }

    /// The reported quantiles (the exact values sorted once).
    pub fn summary(&self) -> Option<Quantiles> {
        let sorted = self.bins.is_none().then(|| {
            let mut v = self.exact.clone();
            v.sort_by(f64::total_cmp);
            v
        });
        let q = |p| match &sorted {
            Some(v) if !v.is_empty() => Some(type7(v, p)),
            _ => self.quantile(p),
        };
        Some(Quantiles {
            min: self.min,
            p05: q(0.05)?,
            p25: q(0.25)?,
            p50: q(0.5)?,
            p75: q(0.75)?,
            p95: q(0.95)?,
            max: self.max,
        })
    }
}

/// The q-quantile of sorted values, linear between order statistics (type 7).
fn type7(v: &[f64], q: f64) -> f64 {
    let rank = q * (v.len() - 1) as f64;
    let (k, frac) = (rank.floor() as usize, rank.fract());
    let next = v[(k + 1).min(v.len() - 1)];
    v[k] + frac * (next - v[k])
}

/// The R factor of a tall least-squares system `[A | y]` with two unknowns,
/// updated block by block (a streamed QR: stacking R on the new rows and
/// factoring again keeps `RᵀR = [A | y]ᵀ[A | y]` without forming it).
#[derive(Debug, Clone)]
struct StreamedQr {
    r: Mat<f64>,
    block: Mat<f64>,
    filled: usize,
    rows: usize,
}

impl StreamedQr {
    fn new() -> Self {
        Self {
            r: Mat::zeros(3, 3),
            block: Mat::zeros(QR_BLOCK, 3),
            filled: 0,
            rows: 0,
        }
    }

    fn push(&mut self, row: [f64; 3]) {
        if self.filled == QR_BLOCK {
            self.fold();
        }
        for (j, x) in row.iter().enumerate() {
            self.block[(self.filled, j)] = *x;
        }
        self.filled += 1;
        self.rows += 1;
    }

    fn fold(&mut self) {
        let m = 3 + self.filled;
        let mut a = Mat::from_fn(m, 3, |i, j| {
            if i < 3 {
                self.r[(i, j)]
            } else {
                self.block[(i - 3, j)]
            }
        });
        let bs = recommended_block_size::<f64>(m, 3);
        let mut coeff = Mat::<f64>::zeros(bs, 3);
        let mut mem = MemBuffer::new(qr_in_place_scratch::<f64>(
            m,
            3,
            bs,
            Par::Seq,
            Default::default(),
        ));
        qr_in_place(
            a.as_mut(),
            coeff.as_mut(),
            Par::Seq,
            MemStack::new(&mut mem),
            Default::default(),
        );
        self.r = Mat::from_fn(3, 3, |i, j| if j >= i { a[(i, j)] } else { 0.0 });
        self.filled = 0;
    }

    /// The weighted least-squares estimate of (φ, ψ), its covariance and χ²;
    /// ψ is `None` where no row informs it.
    fn solve(mut self) -> Option<CommonDirection> {
        self.fold();
        let r = &self.r;
        let (r00, r01, r02, r11, r12, r22) = (
            r[(0, 0)],
            r[(0, 1)],
            r[(0, 2)],
            r[(1, 1)],
            r[(1, 2)],
            r[(2, 2)],
        );
        if self.rows == 0 || r00.abs() == 0.0 {
            return None;
        }
        // No ψ information: its column is 0 and r11 vanishes (to round-off).
        if r11.abs() <= 1e-12 * r00.abs() {
            let phi = r02 / r00;
            let chi2 = r12 * r12 + r22 * r22;
            let dof = self.rows - 1;
            return Some(CommonDirection {
                azimuth: Measured::new(phi, 1.0 / r00.abs()),
                elevation: None,
                chi2,
                dof,
                p_value: chi2_p_value(chi2, dof),
            });
        }
        let psi = r12 / r11;
        let phi = (r02 - r01 * psi) / r00;
        // cov = R⁻¹ R⁻ᵀ, R⁻¹ = [[1/r00, −r01/(r00 r11)], [0, 1/r11]].
        let (a, b, c) = (1.0 / r00, -r01 / (r00 * r11), 1.0 / r11);
        let chi2 = r22 * r22;
        let dof = self.rows - 2;
        Some(CommonDirection {
            azimuth: Measured::new(phi, (a * a + b * b).sqrt()),
            elevation: Some(Measured::new(psi, c.abs())),
            chi2,
            dof,
            p_value: chi2_p_value(chi2, dof),
        })
    }
}

/// The common-direction fit: one φ, ψ for all runs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CommonDirection {
    /// φ (rad).
    pub azimuth: Measured,
    /// ψ (rad), where some run measures a vertical.
    pub elevation: Option<Measured>,
    /// χ² of the runs about it (Cochran's Q).
    pub chi2: f64,
    /// Degrees of freedom.
    pub dof: usize,
    /// P(χ² > observed): small when the runs do not share one direction.
    pub p_value: Option<f64>,
}

/// Between-run statistics of one angle (radians).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct AngleSummary {
    /// Runs.
    pub runs: usize,
    /// Mean over runs (each run once).
    pub mean: f64,
    /// Standard error of the mean, s/√n.
    pub mean_sigma: Option<f64>,
    /// Sample standard deviation over runs.
    pub sd: Option<f64>,
    /// Between-run spread with the measurement noise removed, √max(0, s² − mean σ²).
    pub spread: Option<f64>,
    /// Quantiles.
    pub quantiles: Option<Quantiles>,
}

/// A prior to paste into a real case: the between-run spread plus the
/// uncertainty of the mean.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Prior {
    /// φ (rad).
    pub azimuth: Measured,
    /// ψ (rad).
    pub elevation: Option<Measured>,
    /// θ = cot φ, σ by the delta method.
    pub theta: Measured,
    /// θ_b = tan ψ / sin φ, σ by the delta method.
    pub theta_b: Option<Measured>,
    /// Correlation of φ and ψ in the prior.
    pub correlation: Option<f64>,
}

/// What a pool gives.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PoolSummary {
    /// `all`, or the group's label.
    pub name: String,
    /// Runs pooled.
    pub runs: usize,
    /// Runs left out (tensile or undetermined impulse).
    pub excluded: usize,
    /// Runs pooled whose momentum balance fails (p < 0.001).
    pub inconsistent: usize,
    /// φ.
    pub azimuth: AngleSummary,
    /// ψ, over the runs with a vertical.
    pub elevation: Option<AngleSummary>,
    /// θ = cot(mean φ) and its quantiles (images of atan θ's).
    pub theta: (f64, Option<Quantiles>),
    /// θ_b = tan(mean ψ)/sin(mean φ) and its quantiles.
    pub theta_b: Option<(f64, Option<Quantiles>)>,
    /// μ = tan φ quantiles.
    pub mu: Option<Quantiles>,
    /// Restitution at O over the runs that give it: (runs, mean, sd, quantiles).
    pub restitution: Option<(usize, f64, Option<f64>, Option<Quantiles>)>,
    /// The common-direction fit.
    pub common: Option<CommonDirection>,
    /// The prior.
    pub prior: Option<Prior>,
    /// Whether the quantiles are exact (else 0.01° bins).
    pub exact_quantiles: bool,
    /// Remarks.
    pub warnings: Vec<String>,
}

/// The accumulator of one pool.
#[derive(Debug, Clone)]
pub struct Pool {
    name: String,
    runs: usize,
    excluded: usize,
    inconsistent: usize,
    phi: Moments,
    phi_var: f64,
    joint: Moments,
    joint_var: [f64; 3],
    q_phi: BoundedQuantiles,
    q_psi: BoundedQuantiles,
    q_theta_b: BoundedQuantiles,
    restitution: Moments,
    q_e: BoundedQuantiles,
    qr: StreamedQr,
}

const HALF_PI: f64 = std::f64::consts::FRAC_PI_2;

impl Pool {
    /// An empty pool.
    pub fn new(name: impl Into<String>) -> Self {
        let q = || BoundedQuantiles::new(-HALF_PI, HALF_PI);
        Self {
            name: name.into(),
            runs: 0,
            excluded: 0,
            inconsistent: 0,
            phi: Moments::default(),
            phi_var: 0.0,
            joint: Moments::default(),
            joint_var: [0.0; 3],
            q_phi: q(),
            q_psi: q(),
            q_theta_b: q(),
            restitution: Moments::default(),
            q_e: BoundedQuantiles::new(-1.0, 2.0),
            qr: StreamedQr::new(),
        }
    }

    /// Adds a run. Tensile impulses (S_n < 0, φ outside ±90°) and impulses
    /// whose direction has no finite σ are left out and counted.
    pub fn add(&mut self, fit: &RunFit) {
        let phi = fit.azimuth.value;
        let Some(sp) = fit.azimuth.determined_sigma().filter(|s| *s > 0.0) else {
            self.excluded += 1;
            return;
        };
        if !(-HALF_PI..=HALF_PI).contains(&phi) {
            self.excluded += 1;
            return;
        }
        self.runs += 1;
        if fit.momentum_p_value.is_some_and(|p| p < 1e-3) {
            self.inconsistent += 1;
        }
        self.phi.add([phi, 0.0]);
        self.phi_var += sp * sp;
        self.q_phi.add(phi);
        let elevation = fit
            .elevation
            .filter(|e| e.determined_sigma().is_some_and(|s| s > 0.0));
        match (elevation, fit.angle_cov) {
            (Some(e), Some(vae)) => {
                // Covariance of (φ, ψ), from cov Ŝ (theta.rs).
                let (vaa, vee) = (sp * sp, e.sigma.powi(2));
                self.joint.add([phi, e.value]);
                self.joint_var[0] += vaa;
                self.joint_var[1] += vee;
                self.joint_var[2] += vae;
                self.q_psi.add(e.value);
                // Whitened rows L⁻¹ [I | y], L the Cholesky factor of cov(φ, ψ).
                let l00 = vaa.sqrt();
                let l10 = vae / l00;
                let l11 = (vee - l10 * l10).max(0.0).sqrt();
                if l11 > 0.0 {
                    self.qr.push([1.0 / l00, 0.0, phi / l00]);
                    // Second row of L⁻¹: (−l10/(l00 l11), 1/l11).
                    let a = -l10 / (l00 * l11);
                    let b = 1.0 / l11;
                    self.qr.push([a, b, a * phi + b * e.value]);
                } else {
                    self.qr.push([1.0 / sp, 0.0, phi / sp]);
                }
            }
            _ => self.qr.push([1.0 / sp, 0.0, phi / sp]),
        }
        if let Some(tb) = fit.theta_b.filter(|t| t.value.is_finite()) {
            self.q_theta_b.add(tb.value.atan());
        }
        if let Some(e) = fit.restitution {
            self.restitution.add([e.value, 0.0]);
            self.q_e.add(e.value);
        }
    }

    /// The pool's summary.
    pub fn finish(self) -> PoolSummary {
        let mut warnings = Vec::new();
        let angle = |m: &Moments, k: usize, mean_var: f64, q: &BoundedQuantiles| -> AngleSummary {
            let cov = m.cov();
            let var = cov.map(|c| c[(k, k)]);
            AngleSummary {
                runs: m.n,
                mean: m.mean[k],
                mean_sigma: var.map(|v| (v / m.n as f64).sqrt()),
                sd: var.map(f64::sqrt),
                spread: var.map(|v| (v - mean_var / m.n as f64).max(0.0).sqrt()),
                quantiles: q.summary(),
            }
        };
        let azimuth = angle(&self.phi, 0, self.phi_var, &self.q_phi);
        let elevation =
            (self.joint.n > 0).then(|| angle(&self.joint, 1, self.joint_var[1], &self.q_psi));
        if self.runs == 1 {
            warnings.push("one run: no between-run spread, the prior is not defined".into());
        }
        // θ's quantiles from φ's where all φ share a sign (cot φ decreasing there).
        let one_sign = self.q_phi.min > 0.0 || self.q_phi.max < 0.0;
        if !one_sign && self.runs > 0 {
            warnings.push(format!(
                "the runs' φ straddle 0° (from {:.2}° to {:.2}°), a central impact, where θ = cot φ jumps from −∞ to +∞: θ's and θ_b's quantiles are not reported; read φ's and μ's",
                self.q_phi.min.to_degrees(),
                self.q_phi.max.to_degrees()
            ));
        }
        let theta = (
            1.0 / self.phi.mean[0].tan(),
            azimuth
                .quantiles
                .filter(|_| one_sign)
                .map(|q| q.map_reversed(|phi| 1.0 / phi.tan())),
        );
        let theta_b = elevation.map(|e| {
            (
                e.mean.tan() / azimuth.mean.sin(),
                self.q_theta_b
                    .summary()
                    .filter(|_| one_sign)
                    .map(|q| q.map(f64::tan)),
            )
        });
        let prior = self.prior(&azimuth, elevation.as_ref());
        if let Some(p) = &prior
            && let Some(s) = p.azimuth.determined_sigma()
            && p.azimuth.value.abs() < 2.0 * s
        {
            warnings.push(format!(
                "the prior's φ = {:.2}° ± {:.2}° comes within 2σ of 0°, where θ = cot φ passes through ±∞: use the angle form (impulse_azimuth_deg) rather than θ's σ",
                p.azimuth.value.to_degrees(),
                s.to_degrees()
            ));
        }
        if self.inconsistent > 0 {
            warnings.push(format!(
                "{} run(s) whose two momentum changes disagree (p < 0.001) are pooled: check them with `precrash validate`",
                self.inconsistent
            ));
        }
        if self.excluded > 0 {
            warnings.push(format!(
                "{} run(s) left out: tensile impulse (S_n < 0) or no determined direction",
                self.excluded
            ));
        }
        let restitution = (self.restitution.n > 0).then(|| {
            (
                self.restitution.n,
                self.restitution.mean[0],
                self.restitution.cov().map(|c| c[(0, 0)].sqrt()),
                self.q_e.summary(),
            )
        });
        let exact_quantiles = self.q_phi.is_exact() && self.q_psi.is_exact();
        PoolSummary {
            name: self.name,
            runs: self.runs,
            excluded: self.excluded,
            inconsistent: self.inconsistent,
            mu: azimuth.quantiles.map(|q| q.map(f64::tan)),
            azimuth,
            elevation,
            theta,
            theta_b,
            restitution,
            common: self.qr.solve(),
            prior,
            exact_quantiles,
            warnings,
        }
    }

    /// Prior covariance of (φ, ψ): the between-run part T = S − mean Σ
    /// (clipped to be positive semi-definite) plus S/n for the mean.
    fn prior(&self, azimuth: &AngleSummary, elevation: Option<&AngleSummary>) -> Option<Prior> {
        let var_phi = azimuth.spread?.powi(2) + azimuth.mean_sigma?.powi(2);
        let phi = azimuth.mean;
        let (sp, cp) = phi.sin_cos();
        let theta = Measured::new(cp / sp, var_phi.sqrt() / (sp * sp));
        let joint = elevation.and_then(|e| {
            let s = self.joint.cov()?;
            let n = self.joint.n as f64;
            let t = |x: f64, m: f64| (x - m / n).max(0.0);
            let (taa, tee) = (
                t(s[(0, 0)], self.joint_var[0]),
                t(s[(1, 1)], self.joint_var[1]),
            );
            let tae =
                (s[(0, 1)] - self.joint_var[2] / n).clamp(-(taa * tee).sqrt(), (taa * tee).sqrt());
            let p = Matrix2::new(taa, tae, tae, tee) + s / n;
            Some((e.mean, p))
        });
        let (elevation, theta_b, correlation) = match joint {
            Some((psi, p)) => {
                let var_psi = p[(1, 1)];
                // θ_b = tan ψ / sin φ: ∂/∂φ = −tan ψ cos φ / sin²φ, ∂/∂ψ = 1/(cos²ψ sin φ).
                let g = [-psi.tan() * cp / (sp * sp), 1.0 / (psi.cos().powi(2) * sp)];
                let var =
                    g[0] * g[0] * var_phi + 2.0 * g[0] * g[1] * p[(0, 1)] + g[1] * g[1] * var_psi;
                (
                    Some(Measured::new(psi, var_psi.sqrt())),
                    Some(Measured::new(psi.tan() / sp, var.max(0.0).sqrt())),
                    Some(p[(0, 1)] / (p[(0, 0)] * p[(1, 1)]).sqrt()),
                )
            }
            None => (None, None, None),
        };
        Some(Prior {
            azimuth: Measured::new(phi, var_phi.sqrt()),
            elevation,
            theta,
            theta_b,
            correlation,
        })
    }
}

/// The overall pool and, with `--group-by`, one per group in order of first appearance.
#[derive(Debug, Clone)]
pub struct Pools {
    all: Pool,
    groups: Vec<Pool>,
    index: HashMap<String, usize>,
}

impl Default for Pools {
    fn default() -> Self {
        Self {
            all: Pool::new("all"),
            groups: Vec::new(),
            index: HashMap::new(),
        }
    }
}

impl Pools {
    /// Adds a run to the overall pool and to its group's.
    pub fn add(&mut self, fit: &RunFit, group: Option<&str>) {
        self.all.add(fit);
        if let Some(g) = group {
            let k = match self.index.get(g) {
                Some(&k) => k,
                None => {
                    self.groups.push(Pool::new(g));
                    self.index.insert(g.to_string(), self.groups.len() - 1);
                    self.groups.len() - 1
                }
            };
            self.groups[k].add(fit);
        }
    }

    /// Runs added to the overall pool.
    pub fn runs(&self) -> usize {
        self.all.runs
    }

    /// The summaries: overall, then the groups.
    pub fn finish(self) -> (PoolSummary, Vec<PoolSummary>) {
        (
            self.all.finish(),
            self.groups.into_iter().map(Pool::finish).collect(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type_7_quantiles_by_hand() {
        let mut q = BoundedQuantiles::new(-1.0, 1.0);
        for x in [0.4, -0.2, 0.1, 0.3, 0.0] {
            q.add(x);
        }
        // Sorted −0.2, 0, 0.1, 0.3, 0.4: median 0.1; 25 % at rank 1 → 0;
        // 5 % at rank 0.2 → −0.2 + 0.2·0.2 = −0.16.
        assert_eq!(q.quantile(0.5), Some(0.1));
        assert_eq!(q.quantile(0.25), Some(0.0));
        assert!((q.quantile(0.05).unwrap() + 0.16).abs() < 1e-15);
    }

    #[test]
    fn binned_quantiles_agree_with_exact_ones_to_a_bin() {
        let mut q = BoundedQuantiles::new(-HALF_PI, HALF_PI);
        let n = EXACT_CAP + 5_001;
        let values: Vec<f64> = (0..n)
            .map(|k| -1.2 + 2.0 * (k as f64 * 0.618_033_988_75).fract())
            .collect();
        for &x in &values {
            q.add(x);
        }
        assert!(!q.is_exact());
        let mut sorted = values.clone();
        sorted.sort_by(f64::total_cmp);
        let width = std::f64::consts::PI / BINS as f64;
        for p in [0.05, 0.25, 0.5, 0.75, 0.95] {
            let exact = sorted[(p * (n - 1) as f64).round() as usize];
            let binned = q.quantile(p).unwrap();
            assert!(
                (binned - exact).abs() <= width,
                "p {p}: {binned} vs {exact}"
            );
        }
    }

    #[test]
    fn streamed_qr_matches_the_weighted_mean() {
        // Rows (1/σ, 0 | φ/σ): the common φ is the inverse-variance mean.
        let mut qr = StreamedQr::new();
        let data: Vec<(f64, f64)> = (0..3000)
            .map(|k| {
                (
                    0.3 + 0.01 * ((k * 7) % 13) as f64,
                    0.01 + 0.001 * (k % 5) as f64,
                )
            })
            .collect();
        let (mut sw, mut swx) = (0.0, 0.0);
        for &(x, s) in &data {
            qr.push([1.0 / s, 0.0, x / s]);
            sw += 1.0 / (s * s);
            swx += x / (s * s);
        }
        let c = qr.solve().unwrap();
        assert!((c.azimuth.value - swx / sw).abs() < 1e-12);
        assert!((c.azimuth.sigma - (1.0 / sw).sqrt()).abs() < 1e-12);
        let chi2: f64 = data
            .iter()
            .map(|&(x, s)| ((x - swx / sw) / s).powi(2))
            .sum();
        assert!((c.chi2 - chi2).abs() < 1e-8 * chi2);
        assert_eq!(c.dof, 2999);
        assert!(c.elevation.is_none());
    }
}
