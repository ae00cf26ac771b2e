//! χ² profiles: a parameter held at a value on a grid while everything else
//! is refitted, the curve `Δχ²(value)`, and the interval where `Δχ² ≤ 3.84`
//! (95 % for one parameter, Wilks). Honest where the linearised interval is
//! not: near bounds and where the model bends within ±σ
//! (`docs/uncertainty.md`, "Profiles").

use argmin::core::{CostFunction, Error, Executor};
use argmin::solver::brent::BrentRoot;

use super::audit;
use super::outer::{self, Search};
use super::problem::{ParamKind, Problem, State};
use super::settings::Settings;

/// Δχ² of a 95 % interval for one parameter: the 0.95 quantile of χ²₁.
pub const DELTA_CHI2_95: f64 = super::stats::DELTA_CHI2_1_95;

/// What is profiled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Target {
    /// A parameter of the fit.
    Param(ParamKind),
    /// θ = S_n/S_t = cot φ (profiled through the azimuth φ).
    Theta,
}

/// A profile.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Profile {
    /// What was profiled.
    pub target: Target,
    /// `(value, Δχ²)` points, sorted by value (SI, radians; θ for `Theta`).
    pub curve: Vec<(f64, f64)>,
    /// The Δχ² = 3.84 interval; an end that reached its bound before Δχ²
    /// reached 3.84 is the bound, flagged in `open`.
    pub interval: Option<(f64, f64)>,
    /// Whether the lower and upper ends are bounds rather than crossings.
    pub open: (bool, bool),
    /// For θ: whether the interval passes through a central impact (θ = ±∞),
    /// so that it is the outside of `interval` rather than the inside.
    pub through_infinity: bool,
}

/// Δχ² at a held value of the parameter (SI), refitting the rest from `start`.
struct Held<'a> {
    problem: &'a Problem,
    kind: ParamKind,
    settings: &'a Settings,
    start: Vec<f64>,
    /// The optimum, a full state (the start of an angular refit).
    point: State,
    chi2_min: f64,
}

impl Held<'_> {
    fn delta(&self, value: f64) -> (f64, Search) {
        let p = self.problem.with_fixed(self.kind, value);
        let start: Vec<f64> = p
            .outer
            .iter()
            .map(|q| {
                let j = self
                    .problem
                    .outer
                    .iter()
                    .position(|o| o.kind == q.kind)
                    .expect("same parameters");
                self.start[j]
            })
            .collect();
        let mut near = self.point;
        near.set(self.kind, value);
        let s = outer::refine_near(&p, self.settings, &start, &near);
        let admissible = s.inner.ok
            && audit::check(
                &p,
                &s.outer,
                s.inner.q.as_slice(),
                &p.state(&s.outer, s.inner.q.as_slice()),
            )
            .is_empty();
        let chi2 = if admissible {
            s.inner.chi2
        } else {
            f64::INFINITY
        };
        (chi2 - self.chi2_min, s)
    }
}

impl CostFunction for Held<'_> {
    type Param = f64;
    type Output = f64;

    fn cost(&self, v: &f64) -> Result<f64, Error> {
        Ok(self.delta(*v).0 - DELTA_CHI2_95)
    }
}

/// Profiles `target` around the optimum `point` of `problem`. `sigma`: the
/// linearised σ of the parameter (SI), which sets the step; `None` uses 1 %
/// of its range.
pub fn profile(
    problem: &Problem,
    point: &Search,
    target: Target,
    sigma: Option<f64>,
    settings: &Settings,
) -> Option<Profile> {
    if target == Target::Theta && problem.cartesian {
        // θ = cot φ holds an angle: profile it in the angular
        // parameterisation of the same problem, from the same optimum.
        let angular = problem.angular();
        let state = problem.state(&point.outer, point.inner.q.as_slice());
        let (outer, inner) = angular.values(&state);
        let mut at = point.clone();
        at.outer = outer;
        at.inner.q = nalgebra::DVector::from_vec(inner);
        return profile(&angular, &at, target, sigma, settings);
    }
    let kind = match target {
        Target::Param(k) => k,
        Target::Theta => ParamKind::Azimuth,
    };
    let param = *problem
        .outer
        .iter()
        .chain(&problem.inner)
        .find(|p| p.kind == kind)?;
    let state = problem.state(&point.outer, point.inner.q.as_slice());
    let v0 = state.get(kind);
    let range = (param.upper - param.lower).min(1e6 * (1.0 + v0.abs()));
    let held = Held {
        problem,
        kind,
        settings,
        start: point.outer.clone(),
        point: state,
        chi2_min: point.inner.chi2,
    };
    let step = sigma
        .filter(|s| s.is_finite() && *s > 0.0)
        .unwrap_or(0.01 * range)
        .min(0.1 * range)
        .max(1e-9);
    let mut curve = vec![(v0, 0.0)];
    let mut ends = [(v0, false), (v0, false)];
    for (side, dir) in [(0usize, -1.0f64), (1, 1.0)] {
        let mut last_inside = v0;
        let mut crossed = None;
        for k in 1..=60 {
            // Steps of σ/2 out to 3σ, then doubling: the curve near the
            // optimum in detail, the tails cheaply.
            let offset = if k <= 6 {
                0.5 * k as f64
            } else {
                3.0 * 2f64.powi(k - 6)
            };
            let v = v0 + dir * offset * step;
            let at_bound = v <= param.lower || v >= param.upper;
            let v = v.clamp(param.lower, param.upper);
            let (d, _) = held.delta(v);
            curve.push((v, d));
            if d >= DELTA_CHI2_95 {
                crossed = Some(v);
                break;
            }
            last_inside = v;
            if at_bound {
                break;
            }
        }
        ends[side] = match crossed {
            Some(out) => {
                let (a, b) = if out < last_inside {
                    (out, last_inside)
                } else {
                    (last_inside, out)
                };
                let root = Executor::new(
                    Held {
                        problem,
                        kind,
                        settings,
                        start: point.outer.clone(),
                        point: state,
                        chi2_min: point.inner.chi2,
                    },
                    BrentRoot::new(a, b, 1e-6 * step.max(1e-12)),
                )
                .configure(|s| s.param(0.5 * (a + b)).max_iters(40))
                .run()
                .ok()
                .and_then(|r| r.state.best_param)
                .unwrap_or(0.5 * (a + b));
                (root, false)
            }
            None => (last_inside, true),
        };
    }
    curve.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (lo, hi) = (ends[0], ends[1]);
    let to_theta = |phi: f64| phi.cos() / phi.sin();
    Some(match target {
        Target::Param(_) => Profile {
            target,
            curve,
            interval: Some((lo.0, hi.0)),
            open: (lo.1, hi.1),
            through_infinity: false,
        },
        Target::Theta => {
            // θ = cot φ falls as φ rises on each side of φ = 0 (θ = ±∞).
            let through = lo.0 < 0.0 && hi.0 > 0.0;
            let mut curve: Vec<(f64, f64)> =
                curve.iter().map(|(phi, d)| (to_theta(*phi), *d)).collect();
            curve.sort_by(|a, b| a.0.total_cmp(&b.0));
            Profile {
                target,
                curve,
                interval: Some((to_theta(hi.0), to_theta(lo.0))),
                open: (hi.1, lo.1),
                through_infinity: through,
            }
        }
    })
}
