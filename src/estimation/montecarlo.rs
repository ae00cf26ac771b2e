//! Monte Carlo intervals: resample the measurements and the uncertain inputs,
//! refit every sample, and read percentiles off the refitted estimates
//! (`docs/uncertainty.md`, "Monte Carlo").
//!
//! Each sample `k` draws from its own generator, seeded from `(seed, k)`, and
//! the samples are collected in index order: the output is the same whatever
//! the number of threads. Each refit starts from the point estimate
//! (`outer::refine`): a sample's optimum lies near it.

use rayon::prelude::*;

use super::audit;
use super::outer;
use super::problem::{ParamKind, Problem, State};
use super::settings::Settings;
use crate::rng::SplitMix64;

/// What is recorded of each sample (SI, radians), in this order.
pub const COLUMNS: [&str; 8] = [
    "speed_1",
    "speed_2",
    "heading_1_deg",
    "heading_2_deg",
    "impulse_magnitude",
    "theta",
    "theta_b",
    "restitution",
];

/// One refitted sample.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Sample {
    /// Sample index.
    pub index: usize,
    /// Whether the refit is usable (inner solve succeeded, search converged).
    pub ok: bool,
    /// χ² of the refit.
    pub chi2: f64,
    /// Values in [`COLUMNS`] order (headings in radians here).
    pub values: [f64; 8],
}

/// Percentile summary of one quantity.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Percentiles {
    /// 2.5 %.
    pub p2_5: f64,
    /// 50 %.
    pub p50: f64,
    /// 97.5 %.
    pub p97_5: f64,
}

/// The Monte Carlo outcome.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MonteCarlo {
    /// Samples drawn.
    pub n: usize,
    /// The seed.
    pub seed: u64,
    /// Samples whose refit failed (excluded from the percentiles).
    pub failed: usize,
    /// All samples, in index order.
    pub samples: Vec<Sample>,
    /// Percentiles per column of [`COLUMNS`]; `None` where not defined (a
    /// known quantity, or no finite samples).
    pub percentiles: [Option<Percentiles>; 8],
    /// Pearson correlation of the two speeds over the usable samples.
    pub speed_correlation: Option<f64>,
}

fn values(problem: &Problem, s: &State, reference: &[f64; 2]) -> [f64; 8] {
    let v = problem.impulse_on_vehicle2(s);
    // Headings near the point estimate, not across the ±180° seam.
    let near = |h: f64, r: f64| {
        r + (h - r + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
    };
    [
        s.speeds[0],
        s.speeds[1],
        near(s.headings[0], reference[0]),
        near(s.headings[1], reference[1]),
        s.magnitude,
        v.x / v.y,
        v.z / v.y,
        problem.restitution(s).unwrap_or(f64::NAN),
    ]
}

/// The sample problem: measurements and prior means resampled, uniform and
/// unfitted Gaussian inputs drawn.
fn perturbed(problem: &Problem, rng: &mut SplitMix64) -> Problem {
    let mut p = problem.clone();
    for m in &mut p.measurements {
        m.value += m.sigma * rng.normal();
    }
    for u in &problem.uniform {
        let x = u.lo + (u.hi - u.lo) * rng.uniform();
        match u.kind {
            Some(k) => p.fixed.set(k, x),
            None => p.friction = Some(x),
        }
    }
    for g in &problem.normal_inputs {
        // The friction coefficient: a draw below zero has no meaning; redraw.
        let mut x = g.value + g.sigma * rng.normal();
        while x <= 0.0 {
            x = g.value + g.sigma * rng.normal();
        }
        p.friction = Some(x);
    }
    p
}

/// Type-7 percentile (linear interpolation between order statistics, as R's
/// default): `h = (n − 1) q`, `x[⌊h⌋] + (h − ⌊h⌋)(x[⌊h⌋+1] − x[⌊h⌋])`.
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// Runs `n` samples around the point estimate `point_outer` (outer values).
/// `progress` is called once per finished sample (from any thread).
pub fn run(
    problem: &Problem,
    settings: &Settings,
    point_outer: &[f64],
    point: &State,
    n: usize,
    seed: u64,
    progress: &(dyn Fn() + Sync),
) -> MonteCarlo {
    let reference = point.headings;
    let samples: Vec<Sample> = (0..n)
        .into_par_iter()
        .map(|k| {
            // A generator per sample: SplitMix64 of (seed, k) mixed once.
            let mut rng = SplitMix64::new(seed ^ (k as u64).wrapping_mul(0xD1B5_4A32_D192_ED03));
            rng.next_u64();
            let p = perturbed(problem, &mut rng);
            let search = outer::refine_near(&p, settings, point_outer, point);
            let s = p.state(&search.outer, search.inner.q.as_slice());
            progress();
            Sample {
                index: k,
                // A refit that breaks a constraint is no sample of the answer.
                ok: search.inner.ok
                    && search.inner.chi2.is_finite()
                    && audit::check(&p, &search.outer, search.inner.q.as_slice(), &s).is_empty(),
                chi2: search.inner.chi2,
                values: values(&p, &s, &reference),
            }
        })
        .collect();
    let usable: Vec<&Sample> = samples.iter().filter(|s| s.ok).collect();
    let estimated = |c: usize| -> bool {
        let kind = match c {
            0 => Some(ParamKind::Speed(0)),
            1 => Some(ParamKind::Speed(1)),
            2 => Some(ParamKind::Heading(0)),
            3 => Some(ParamKind::Heading(1)),
            4 => Some(ParamKind::Magnitude),
            _ => None,
        };
        match kind {
            Some(ParamKind::Magnitude) if problem.estimates_magnitude() => true,
            Some(k) => {
                problem
                    .outer
                    .iter()
                    .chain(&problem.inner)
                    .any(|p| p.kind == k)
                    || problem.uniform.iter().any(|u| u.kind == Some(k))
            }
            None => true,
        }
    };
    let percentiles = std::array::from_fn(|c| {
        if !estimated(c) {
            return None;
        }
        let mut xs: Vec<f64> = usable
            .iter()
            .map(|s| s.values[c])
            .filter(|x| x.is_finite())
            .collect();
        if xs.len() < 2 {
            return None;
        }
        xs.sort_by(f64::total_cmp);
        Some(Percentiles {
            p2_5: percentile(&xs, 0.025),
            p50: percentile(&xs, 0.5),
            p97_5: percentile(&xs, 0.975),
        })
    });
    let speed_correlation = (estimated(0) && estimated(1) && usable.len() > 2)
        .then(|| {
            let m = usable.len() as f64;
            let (ma, mb) = (
                usable.iter().map(|s| s.values[0]).sum::<f64>() / m,
                usable.iter().map(|s| s.values[1]).sum::<f64>() / m,
            );
            let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
            for s in &usable {
                let (a, b) = (s.values[0] - ma, s.values[1] - mb);
                sab += a * b;
                saa += a * a;
                sbb += b * b;
            }
            sab / (saa * sbb).sqrt()
        })
        .filter(|r| r.is_finite());
    MonteCarlo {
        n,
        seed,
        failed: samples.len() - usable.len(),
        samples,
        percentiles,
        speed_correlation,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type_7_percentiles_by_hand() {
        // 1..=5: h = 4q; q = 0.025 → h = 0.1 → 1.1; median 3; q = 0.975 → h = 3.9 → 4.9.
        let xs = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert!((percentile(&xs, 0.025) - 1.1).abs() < 1e-12);
        assert_eq!(percentile(&xs, 0.5), 3.0);
        assert!((percentile(&xs, 0.975) - 4.9).abs() < 1e-12);
        assert_eq!(percentile(&[7.0], 0.5), 7.0);
    }
}
