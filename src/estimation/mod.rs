//! The inverse: from a case's post-impact measurements back to the pre-impact
//! state, by constrained weighted least squares (`docs/inverse.md`).
//!
//! The front is [`reconstruct`] / [`reconstruct_with`] with their
//! [`Settings`] and [`Uncertainty`], returning a [`Reconstruction`] whose
//! [`Status`] says whether its numbers are an answer. Behind it, crate-internal
//! (reachable for precrash's own tests and benches through the hidden
//! `precrash::internals`, with no stability promise):
//!
//! - `problem`: the unknowns, the measurements and their predictions with
//!   exact Jacobians, assembled from a case;
//! - `inner`: with the outer parameters fixed every prediction is affine in
//!   the inner block (speeds, the impulse), solved exactly as a bounded QP
//!   (KKT active set; clarabel where a cone is active);
//! - `outer`, `lm`: the search over headings (and, in the angular form, the
//!   impulse direction): deterministic starts, a bounded Levenberg–Marquardt
//!   as an argmin `Solver`, a Nelder–Mead polish;
//! - `audit`: every constraint of an answer checked from the state alone;
//! - `uncertainty`, `profile`, `montecarlo`, `sensitivity`: linearised
//!   covariance and identifiability, χ² profiles, Monte Carlo refits and
//!   elasticities, reported in the [`Reconstruction`];
//! - [`result`]: the outcome with its [`Status`];
//! - [`rest_path`]: each vehicle's trajectory to rest at the answer, beside
//!   its measured rest pose (the report's scene figure).

pub(crate) mod audit;
pub(crate) mod evidence;
pub(crate) mod inner;
pub(crate) mod lm;
pub(crate) mod model;
pub(crate) mod momentum;
pub(crate) mod montecarlo;
pub(crate) mod outer;
pub(crate) mod params;
pub(crate) mod problem;
pub(crate) mod profile;
pub(crate) mod rest;
pub mod rest_path;
pub mod result;
pub(crate) mod sensitivity;
pub mod settings;
/// The statistics live in [`crate::stats`] (shared with `protocol`);
/// named here too for the estimator's files that reach them as `super::stats`.
pub(crate) use crate::stats;
pub(crate) mod uncertainty;

pub use montecarlo::{MonteCarlo, Percentiles, Sample};
pub use outer::Counters;
pub use problem::ParamKind;
use problem::Problem;
pub use profile::{Profile, Target};
pub use rest::{Prediction, RestModel, Road, fit_options, mark_offset, rest_model};
pub use result::{LineOfActionEstimate, Reconstruction, Status};
pub use sensitivity::{SensitivityRow, SensitivityTable};
pub use settings::Settings;

use crate::case::{Case, CaseError};
use rayon::prelude::*;

/// Reconstructs the pre-impact state of `case`, with linearised intervals.
///
/// Errors are for a case that cannot be posed as an inverse problem (bad
/// input); a fit that fails is a [`Status`] of the result, never an error.
pub fn reconstruct(case: &Case, settings: &Settings) -> Result<Reconstruction, CaseError> {
    reconstruct_with(case, settings, &Uncertainty::default())
}

/// Width ratio beyond which the linearised and profile intervals of a speed
/// are said to disagree; the ± is then withheld (`docs/uncertainty.md`).
pub const PROFILE_DISAGREEMENT: f64 = 2.0;

/// The factor by which `e`'s linear interval and the profile `iv` differ in
/// width, where it exceeds [`PROFILE_DISAGREEMENT`].
fn disagreement(e: &result::Estimate, iv: &result::Interval) -> Option<f64> {
    let sigma = e.sigma?;
    let (linear, prof) = (2.0 * 1.96 * sigma, iv.hi - iv.lo);
    if !(linear > 0.0 && prof > 0.0) {
        return None;
    }
    let w = (prof / linear).max(linear / prof);
    (w > PROFILE_DISAGREEMENT).then_some(w)
}

/// What uncertainty analysis to run beyond the linearised one.
#[derive(Default)]
pub struct Uncertainty<'a> {
    /// χ² profiles of θ and of each unknown speed.
    pub profiles: bool,
    /// Monte Carlo: `(samples, seed)`.
    pub monte_carlo: Option<(usize, u64)>,
    /// Called once per finished Monte Carlo sample (any thread).
    pub progress: Option<&'a (dyn Fn() + Sync)>,
}

/// Reconstructs `case` and runs the uncertainty analyses asked for.
pub fn reconstruct_with(
    case: &Case,
    settings: &Settings,
    u: &Uncertainty,
) -> Result<Reconstruction, CaseError> {
    reconstruct_parts(case, settings, u).map(|(r, _, _)| r)
}

/// [`reconstruct_with`], with the problem and the search's optimum it
/// assembled the answer from (the report goes on from them instead of
/// searching again).
pub(crate) fn reconstruct_parts(
    case: &Case,
    settings: &Settings,
    u: &Uncertainty,
) -> Result<(Reconstruction, Problem, outer::Search), CaseError> {
    let problem = Problem::from_case(case)?;
    let search = outer::search(&problem, settings);
    let r = analyse(case, &problem, &search, settings, u);
    Ok((r, problem, search))
}

/// The 95 % profile range of each unknown speed of an answer that is not
/// identifiable (`docs/uncertainty.md`, "Not identifiable: the range that
/// fits"): the profile refits everything else at each held speed, so along
/// the directions the data leave free it stays flat, and it ends where the
/// data (Δχ² = 3.84), a constraint or the speed's own bound end the set of
/// speeds that fit. Where the search found a second solution within Δχ² =
/// 3.84 at a speed outside that range, the profile is run from it as well
/// and the range is the hull of both (each against its own χ², so the second one's is the wider by at
/// most 3.84: conservative). The range is the headline interval (there is
/// no ±), its open ends named; the status stays "not identifiable" and its
/// detail gives the ranges in words.
fn partial_ranges(
    problem: &Problem,
    search: &outer::Search,
    settings: &Settings,
    r: &mut Reconstruction,
) {
    let points: Vec<outer::Search> = std::iter::once(search.clone())
        .chain(search.alternatives.iter().map(|(o, sol)| outer::Search {
            outer: o.clone(),
            inner: sol.clone(),
            alternatives: vec![(search.outer.clone(), search.inner.clone())],
            ..search.clone()
        }))
        .collect();
    // Each speed's range is independent of the other's: computed in
    // parallel (rayon), collected in the speeds' order.
    let speeds: Vec<(usize, &problem::Param)> = problem
        .inner
        .iter()
        .filter(|p| p.scan)
        .filter_map(|p| match p.kind {
            problem::ParamKind::Speed(i) => Some((i, p)),
            _ => None,
        })
        .collect();
    let ranges: Vec<(Option<result::Interval>, Vec<profile::Profile>)> = speeds
        .par_iter()
        .map(|(_, p)| {
            let mut hull: Option<result::Interval> = None;
            let mut profiles = Vec::new();
            for (k, point) in points.iter().enumerate() {
                // A second solution whose speed the range already holds adds
                // nothing: the profile at that speed is at most its χ².
                let v = problem
                    .state(&point.outer, point.inner.q.as_slice())
                    .get(p.kind);
                if k > 0 && hull.is_some_and(|h| h.lo <= v && v <= h.hi) {
                    continue;
                }
                let Some(prof) =
                    profile::range(problem, point, profile::Target::Param(p.kind), settings)
                else {
                    continue;
                };
                if let Some((lo, hi)) = prof.interval {
                    hull = Some(match hull {
                        None => result::Interval {
                            lo,
                            hi,
                            method: result::CiMethod::Profile,
                            open: prof.open,
                            through_infinity: false,
                        },
                        Some(h) => result::Interval {
                            lo: h.lo.min(lo),
                            hi: h.hi.max(hi),
                            open: (
                                if lo < h.lo { prof.open.0 } else { h.open.0 },
                                if hi > h.hi { prof.open.1 } else { h.open.1 },
                            ),
                            ..h
                        },
                    });
                }
                profiles.push(prof);
            }
            (hull, profiles)
        })
        .collect();
    let mut words = Vec::new();
    for ((i, p), (hull, profiles)) in speeds.into_iter().zip(ranges) {
        r.profiles.extend(profiles);
        let Some(iv) = hull else { continue };
        let e = &mut r.vehicles[i].speed;
        e.sigma = None;
        e.intervals.retain(|x| x.method != result::CiMethod::Linear);
        e.intervals.push(iv);
        // An open end is the speed's bound, or where the refits beyond the
        // last point inside found nothing admissible up to the bound (a
        // constraint ends the set there).
        let at = |end: f64, bound: f64| (end - bound).abs() <= 1e-9 * (1.0 + bound.abs());
        let end_words = |open: bool, end: f64, bound: f64, which: &str| -> Option<String> {
            open.then(|| {
                if at(end, bound) {
                    format!("the {which} end is its bound, not the data")
                } else {
                    format!("beyond the {which} end no admissible fit (a constraint ends it)")
                }
            })
        };
        let said: Vec<String> = [
            end_words(iv.open.0, iv.lo, p.lower, "lower"),
            end_words(iv.open.1, iv.hi, p.upper, "upper"),
        ]
        .into_iter()
        .flatten()
        .collect();
        let ends = if said.is_empty() {
            String::new()
        } else {
            format!("; {}", said.join(", "))
        };
        words.push(format!(
            "speed {} ({}) fits within [{:.3}, {:.3}] m/s = [{:.2}, {:.2}] km/h{ends}",
            i + 1,
            r.vehicles[i].label,
            iv.lo,
            iv.hi,
            crate::units::kmh(iv.lo),
            crate::units::kmh(iv.hi)
        ));
    }
    if !words.is_empty() {
        r.status_detail = format!(
            "{}; the 95 % profile ranges are the honest answer: {}",
            r.status_detail,
            words.join("; ")
        );
    }
}

/// The answer of `problem` at the optimum `search`, with the uncertainty
/// analyses `u` asks for.
fn analyse(
    case: &Case,
    problem: &Problem,
    search: &outer::Search,
    settings: &Settings,
    u: &Uncertainty,
) -> Reconstruction {
    let mut r = result::assemble(case, problem, search, settings);
    // No admissible answer: nothing to take an interval around.
    if r.status == Status::Infeasible {
        return r;
    }
    // Where the data do not determine the unknowns there is no ± and no
    // Monte Carlo spread, but the set of speeds that fit is still the
    // honest answer: its 95 % profile range.
    if r.status == Status::NotIdentifiable {
        // Not with rest poses: there every refit simulates the
        // trajectories, and the range's full searches would take minutes.
        if search.inner.ok && problem.rest_models.iter().all(Option::is_none) {
            partial_ranges(problem, search, settings, &mut r);
        }
        return r;
    }
    // A speed limited by a bound has no ± : its profile range is the answer,
    // so the profiles run whether asked for or not.
    // A rejected model's profile means little (a χ² difference where χ²
    // itself fails) and costs the most there: skipped, and said so.
    if u.profiles && r.status == Status::ModelRejected {
        r.warnings.push(
            "profiles not run: the model is rejected, and a χ² difference means little where χ² itself fails; the linearised intervals are shown for orientation only".to_string(),
        );
    }
    if (u.profiles && r.status != Status::ModelRejected) || r.status == Status::BoundLimited {
        let mut targets: Vec<(profile::Target, Option<f64>)> = problem
            .inner
            .iter()
            .filter(|p| p.scan && matches!(p.kind, problem::ParamKind::Speed(_)))
            .map(|p| {
                let i = match p.kind {
                    problem::ParamKind::Speed(i) => i,
                    _ => unreachable!("filtered to speeds"),
                };
                (profile::Target::Param(p.kind), r.vehicles[i].speed.sigma)
            })
            .collect();
        if problem.cartesian
            || problem
                .outer
                .iter()
                .any(|p| p.kind == problem::ParamKind::Azimuth)
        {
            targets.push((profile::Target::Theta, r.azimuth.sigma));
        }
        let mut open_speeds: Vec<(usize, result::Interval)> = Vec::new();
        // The targets' profiles are independent: computed in parallel
        // (rayon), collected in the targets' order, so the answer is the
        // same whatever the thread count.
        let profiles: Vec<Option<profile::Profile>> = targets
            .par_iter()
            .map(|(t, sigma)| profile::profile(problem, search, *t, *sigma, settings))
            .collect();
        for ((t, _), computed) in targets.into_iter().zip(profiles) {
            if let Some(p) = computed {
                if let Some((lo, hi)) = p.interval {
                    let iv = result::Interval {
                        lo,
                        hi,
                        method: result::CiMethod::Profile,
                        open: p.open,
                        through_infinity: p.through_infinity,
                    };
                    match t {
                        profile::Target::Param(problem::ParamKind::Speed(i)) => {
                            let e = &mut r.vehicles[i].speed;
                            if let Some(w) = disagreement(e, &iv) {
                                r.warnings.push(format!(
                                    "speed {} ({}): the linearised 95 % interval [{:.3}, {:.3}] m/s and the profile [{:.3}, {:.3}] m/s differ in width by a factor {w:.1} (more than {PROFILE_DISAGREEMENT}): the model is not linear over the interval or a bound is near; the profile is the answer and no ± is given",
                                    i + 1,
                                    r.vehicles[i].label,
                                    e.value - 1.96 * e.sigma.unwrap_or(0.0),
                                    e.value + 1.96 * e.sigma.unwrap_or(0.0),
                                    iv.lo,
                                    iv.hi
                                ));
                                e.sigma = None;
                                e.intervals.retain(|i| i.method != result::CiMethod::Linear);
                            }
                            if iv.open.0 || iv.open.1 {
                                open_speeds.push((i, iv));
                            }
                            e.intervals.push(iv)
                        }
                        profile::Target::Theta => r.theta.intervals.push(iv),
                        _ => {}
                    }
                }
                r.profiles.push(p);
            }
        }
        // A speed whose 95 % profile runs to a bound of the case is decided
        // there by the bound, not by the data: never "converged" with a ±
        // (issue 9: a converged answer with the profile [6.42, 100] m/s).
        if r.status == Status::Converged && !open_speeds.is_empty() {
            let what: Vec<String> = open_speeds
                .iter()
                .map(|(i, iv)| {
                    let ends = match iv.open {
                        (true, true) => "both its bounds",
                        (true, false) => "its lower bound",
                        _ => "its upper bound",
                    };
                    format!(
                        "speed {} ({}) is not decided by the data within [{:.3}, {:.3}] m/s: its 95 % profile runs to {ends}",
                        i + 1,
                        r.vehicles[*i].label,
                        iv.lo,
                        iv.hi
                    )
                })
                .collect();
            for (i, _) in &open_speeds {
                let e = &mut r.vehicles[*i].speed;
                e.sigma = None;
                e.intervals.retain(|i| i.method != result::CiMethod::Linear);
            }
            r.status = Status::BoundLimited;
            r.status_detail = if r.pins.is_empty() {
                format!("{}; the range, not a ± , is the answer", what.join("; "))
            } else {
                format!(
                    "{}; the range, not a ± , is the answer; one more measurement would pin it: {}",
                    what.join("; "),
                    r.pins.join(", or ")
                )
            };
        }
    }
    if let Some((n, seed)) = u.monte_carlo {
        let point = problem.state(&search.outer, search.inner.q.as_slice());
        let noop = || {};
        let progress: &(dyn Fn() + Sync) = u.progress.unwrap_or(&noop);
        let mc = montecarlo::run(problem, settings, &search.outer, &point, n, seed, progress);
        let put = |e: &mut result::Estimate, c: usize| {
            if let Some(q) = mc.percentiles[c] {
                e.intervals.push(result::Interval {
                    lo: q.p2_5,
                    hi: q.p97_5,
                    method: result::CiMethod::MonteCarlo,
                    open: (false, false),
                    through_infinity: false,
                });
            }
        };
        for i in 0..2 {
            put(&mut r.vehicles[i].speed, i);
            put(&mut r.vehicles[i].heading, 2 + i);
        }
        put(&mut r.magnitude, 4);
        put(&mut r.theta, 5);
        put(&mut r.theta_b, 6);
        r.monte_carlo = Some(mc);
    }
    r
}
