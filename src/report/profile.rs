//! The χ² profile over the impulse ratio θ = S_n/S_t (`docs/report.md`).
//!
//! For each θ on a grid the impulse azimuth is fixed at φ = atan(1/θ)
//! (θ = cot φ, `docs/conventions.md`) and every other unknown is refitted by
//! the library's own search ([`outer::search`](crate::estimation::outer::search),
//! [`result::assemble`](crate::estimation::result::assemble)), so
//! the profile value is `χ²_p(θ) = min χ²` over the rest. By Wilks' theorem
//! `Δχ² = χ²_p(θ) − χ²_min` is distributed as χ² with one degree of freedom
//! at the true θ, so `{θ : Δχ² ≤ 1}` is a 68.27 % and `{θ : Δχ² ≤ 3.84}` a
//! 95 % profile-likelihood interval; where the model is linear over the
//! interval, `Δχ²(θ̂ ± σ_θ) = 1` with the linearised σ_θ.
//!
//! Deterministic: every grid point is an independent fit with the same
//! settings, computed in parallel and collected in grid order, so the
//! profile is the same whatever the thread count.

use rayon::prelude::*;

use crate::estimation::audit;
use crate::estimation::outer;
use crate::estimation::problem::{ParamKind, Problem, State};
use crate::estimation::result::{Reconstruction, Status};
use crate::estimation::settings::Settings;

/// Δχ² of the 68.27 % interval: the 0.6827 quantile of χ²₁ (one σ).
pub const DELTA_68: f64 = 1.0;
/// Δχ² of the 95 % interval: the 0.95 quantile of χ²₁ (1.95996²).
pub const DELTA_95: f64 = crate::stats::DELTA_CHI2_1_95;

/// The profile's grids.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileSettings {
    /// Half-width of the local θ window, in linearised σ_θ (default 4).
    pub local_half_width_sigma: f64,
    /// Points of the local θ grid, odd so that θ̂ is on it (default 33).
    pub local_points: usize,
    /// Step of the global azimuth grid over [−90°, 90°], degrees (default 5).
    pub global_step_deg: f64,
}

impl Default for ProfileSettings {
    fn default() -> Self {
        Self {
            local_half_width_sigma: 4.0,
            local_points: 33,
            global_step_deg: 5.0,
        }
    }
}

/// One refit with the azimuth fixed.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfilePoint {
    /// θ = cot φ (±∞ for φ = 0, a central impact).
    pub theta: f64,
    /// The fixed impulse azimuth φ (rad).
    pub azimuth: f64,
    /// min χ² over the other unknowns.
    pub chi2: f64,
    /// χ² − χ²_min of the reconstruction.
    pub delta_chi2: f64,
    /// The refit's status.
    pub status: Status,
    /// Why the point is not a valid profile value, where it is not.
    pub excluded: Option<String>,
    /// The refitted pre-impact speeds (m/s).
    pub speeds: [f64; 2],
}

/// One end of a profile interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum End {
    /// Where Δχ² crosses the level (θ, linear interpolation between grid points).
    At(f64),
    /// Δχ² stays below the level up to the edge of the grid.
    BeyondGrid,
    /// An excluded point stops the walk before Δχ² reaches the level.
    Excluded,
}

/// A profile-likelihood interval for θ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Coverage (0.6827, 0.95).
    pub coverage: f64,
    /// Its Δχ² level.
    pub delta: f64,
    /// Lower end.
    pub lower: End,
    /// Upper end.
    pub upper: End,
}

/// The χ² profile over θ.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// The grids used.
    pub settings: ProfileSettings,
    /// χ² of the reconstruction.
    pub chi2_min: f64,
    /// θ̂ of the reconstruction.
    pub theta_hat: f64,
    /// Linearised σ_θ of the reconstruction, where it has one.
    pub sigma_theta: Option<f64>,
    /// The local profile, θ̂ ± `local_half_width_sigma` σ_θ, ascending in θ;
    /// empty where θ̂ or σ_θ is not finite (`local_note` says why).
    pub local: Vec<ProfilePoint>,
    /// Why there is no local profile.
    pub local_note: Option<String>,
    /// The global profile over φ ∈ [−90°, 90°], ascending in φ.
    pub global: Vec<ProfilePoint>,
    /// The 68.27 % and 95 % intervals from the local profile.
    pub intervals: Vec<Interval>,
    /// The valid point with the lowest χ² where it lies below the
    /// reconstruction's (the search then missed the global minimum).
    pub lower_minimum: Option<ProfilePoint>,
}

impl Profile {
    /// Δχ² interpolated at `theta` on the local profile, where `theta` lies
    /// between two valid points.
    pub fn local_delta_at(&self, theta: f64) -> Option<f64> {
        self.local.windows(2).find_map(|w| {
            let (a, b) = (&w[0], &w[1]);
            let inside = (a.theta <= theta && theta <= b.theta) && b.theta > a.theta;
            (inside && a.excluded.is_none() && b.excluded.is_none()).then(|| {
                let f = (theta - a.theta) / (b.theta - a.theta);
                a.delta_chi2 + f * (b.delta_chi2 - a.delta_chi2)
            })
        })
    }
}

/// A copy of `problem` with the impulse azimuth fixed at `phi` (rad). In
/// the Cartesian form two linear rows of the inner block hold it
/// ([`Problem::with_fixed`], `docs/inverse.md`); in the angular form the
/// azimuth leaves the outer unknowns and takes the value `phi`, and where it
/// is the only outer unknown it stays one, with both bounds at `phi`, so the
/// search keeps a dimension to work in.
pub fn with_azimuth(problem: &Problem, phi: f64) -> Problem {
    if problem.can_hold_azimuth() {
        return problem.with_fixed(ParamKind::Azimuth, phi);
    }
    let mut p = problem.clone();
    p.fixed.set(ParamKind::Azimuth, phi);
    if let Some(i) = p.outer.iter().position(|q| q.kind == ParamKind::Azimuth) {
        if p.outer.len() > 1 {
            p.outer.remove(i);
        } else {
            p.outer[i].lower = phi;
            p.outer[i].upper = phi;
        }
    }
    p
}

/// Where a local refit starts: the reconstruction's outer values by kind
/// and its full state (the inner block's warm start where trajectories are
/// simulated, the direction of an angular cross-check).
pub struct Start<'a> {
    /// The reconstruction's outer values, by kind.
    pub outer: &'a [(ParamKind, f64)],
    /// The reconstruction's state.
    pub state: &'a State,
}

/// The refit with the azimuth fixed at `phi` (rad): the library's search
/// over every other unknown, its answer audited like a reconstruction's
/// (`estimation::audit`). Only χ² and the speeds are needed, so no
/// covariance or sensitivity is assembled.
///
/// With `start`, the refit is a local refinement from the reconstruction
/// (the local window, near θ̂); without, a global search on a coarser grid
/// (the global profile over φ).
pub fn point(
    problem: &Problem,
    settings: &Settings,
    phi: f64,
    chi2_min: f64,
    start: Option<&Start>,
) -> ProfilePoint {
    let p = with_azimuth(problem, phi);
    let search = match start {
        Some(start) => {
            let at: Vec<f64> = p
                .outer
                .iter()
                .map(|q| {
                    start
                        .outer
                        .iter()
                        .find(|(k, _)| *k == q.kind)
                        .map_or(p.fixed.get(q.kind), |(_, v)| *v)
                        .clamp(q.lower, q.upper)
                })
                .collect();
            let mut near = *start.state;
            near.set(ParamKind::Azimuth, phi);
            outer::refine_near(&p, settings, &at, &near)
        }
        None => {
            // The global view needs the shape of the curve, not digits: a
            // coarser grid, two starts and shorter Nelder–Mead fallbacks.
            let coarse = Settings {
                grid_points: [7, 5, 4],
                starts: 2,
                iterations_per_dim: 150,
                ..settings.clone()
            };
            outer::search(&p, &coarse)
        }
    };
    let q = search.inner.q.as_slice();
    let state = p.state(&search.outer, q);
    let broken = if search.inner.ok {
        audit::check(&p, &search.outer, q, &state)
    } else {
        vec![]
    };
    let chi2 = if search.inner.ok {
        p.residuals(&state).norm_squared()
    } else {
        f64::INFINITY
    };
    let (status, excluded) = if !search.inner.ok {
        (
            Status::Infeasible,
            Some("no speeds and impulse satisfy the bounds and constraints at this θ".to_string()),
        )
    } else if let Some(v) = broken.first() {
        (Status::ConstraintViolated, Some(v.to_string()))
    } else if !chi2.is_finite() {
        (
            Status::NumericalFailure,
            Some("χ² is not finite".to_string()),
        )
    } else if !search.converged {
        (Status::IterationLimit, None)
    } else {
        (Status::Converged, None)
    };
    ProfilePoint {
        theta: phi.cos() / phi.sin(),
        azimuth: phi,
        chi2,
        delta_chi2: chi2 - chi2_min,
        status,
        excluded,
        speeds: state.speeds,
    }
}

/// φ = atan(1/θ) within (−90°, 90°]: the azimuth of a compressive impulse
/// with ratio θ (θ = cot φ; θ = 0 is a purely tangential impulse, φ = 90°).
pub fn azimuth_of_theta(theta: f64) -> f64 {
    (1.0 / theta).atan()
}

fn walk(points: &[ProfilePoint], from: usize, step: isize, delta: f64) -> End {
    let mut k = from;
    loop {
        let next = k as isize + step;
        if next < 0 || next as usize >= points.len() {
            return End::BeyondGrid;
        }
        let (a, b) = (&points[k], &points[next as usize]);
        if b.excluded.is_some() {
            return End::Excluded;
        }
        if b.delta_chi2 >= delta {
            let f = (delta - a.delta_chi2) / (b.delta_chi2 - a.delta_chi2);
            return End::At(a.theta + f.clamp(0.0, 1.0) * (b.theta - a.theta));
        }
        k = next as usize;
    }
}

/// The profile of `problem` around its reconstruction `r`, whose optimum
/// is `search`.
pub fn theta_profile(
    problem: &Problem,
    r: &Reconstruction,
    search: &outer::Search,
    settings: &Settings,
    ps: &ProfileSettings,
) -> Profile {
    // The profile holds φ ([`with_azimuth`]): by two rows of the inner
    // block in the Cartesian form, out of the outer unknowns in the angular
    // one.
    // The reconstruction's optimum: the local points refine from there.
    let state = problem.state(&search.outer, search.inner.q.as_slice());
    let angular;
    let problem = if problem.cartesian && !problem.can_hold_azimuth() {
        angular = problem.angular();
        &angular
    } else {
        problem
    };
    let chi2_min = r.chi2;
    let theta_hat = r.theta.value;
    let sigma_theta = r.theta.sigma.filter(|s| s.is_finite() && *s > 0.0);
    let outer_values: Vec<(ParamKind, f64)> = problem
        .outer
        .iter()
        .map(|q| (q.kind, state.get(q.kind)))
        .collect();
    let start = Start {
        outer: &outer_values,
        state: &state,
    };
    let fit = |phi: f64| point(problem, settings, phi, chi2_min, Some(&start));

    let (local_thetas, local_note) = match sigma_theta {
        _ if !theta_hat.is_finite() => (
            vec![],
            Some("θ̂ is infinite (a central impact, S_t = 0): the global profile over φ shows the neighbourhood of φ = 0".to_string()),
        ),
        None => (
            vec![],
            Some("θ has no linearised σ (not determined, on a bound or given): no local window".to_string()),
        ),
        Some(s) => {
            let n = ps.local_points.max(3) | 1;
            let half = (n / 2) as f64;
            let thetas = (0..n)
                .map(|k| theta_hat + s * ps.local_half_width_sigma * (k as f64 - half) / half)
                .collect();
            (thetas, None)
        }
    };
    let local: Vec<ProfilePoint> = local_thetas
        .par_iter()
        .map(|&t| {
            let mut p = fit(azimuth_of_theta(t));
            // Keep the grid's θ exactly (cot(atan(1/θ)) rounds).
            p.theta = t;
            p
        })
        .collect();

    let steps = (180.0 / ps.global_step_deg.max(0.1)).round() as usize;
    let global: Vec<ProfilePoint> = (0..=steps)
        .into_par_iter()
        .map(|k| {
            let phi = (-90.0 + 180.0 * k as f64 / steps as f64).to_radians();
            point(problem, settings, phi, chi2_min, None)
        })
        .collect();

    let intervals = if local.is_empty() {
        vec![]
    } else {
        let mid = local.len() / 2;
        [(0.6827, DELTA_68), (0.95, DELTA_95)]
            .into_iter()
            .map(|(coverage, delta)| Interval {
                coverage,
                delta,
                lower: walk(&local, mid, -1, delta),
                upper: walk(&local, mid, 1, delta),
            })
            .collect()
    };
    let tolerance = 1e-6 * (1.0 + chi2_min.abs());
    let lower_minimum = local
        .iter()
        .chain(&global)
        .filter(|p| p.excluded.is_none() && p.chi2 < chi2_min - tolerance)
        .min_by(|a, b| a.chi2.total_cmp(&b.chi2))
        .cloned();
    Profile {
        settings: ps.clone(),
        chi2_min,
        theta_hat,
        sigma_theta,
        local,
        local_note,
        global,
        intervals,
        lower_minimum,
    }
}
