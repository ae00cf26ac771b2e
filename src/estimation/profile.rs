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
pub const DELTA_CHI2_95: f64 = crate::stats::DELTA_CHI2_1_95;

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
    /// The optimum and the search's other minima within Δχ² = 3.84, full
    /// states: the starts of the check where nothing is outer.
    minima: Vec<State>,
    chi2_min: f64,
    /// The check beyond Δχ² = 3.84 always runs the full search as well
    /// ([`range`]: where the data leave a set of exact fits, the refits
    /// from the search's minima need not reach it).
    thorough: bool,
}

impl Held<'_> {
    /// The outer values of the full problem for a refit `s` of the problem
    /// with the parameter held at `value` (the start of the next point).
    fn outer_of(&self, value: f64, s: &Search) -> Vec<f64> {
        let mut rest = s.outer.iter();
        self.problem
            .outer
            .iter()
            .map(|o| {
                if o.kind == self.kind {
                    value
                } else {
                    *rest.next().expect("the refit's outer parameters")
                }
            })
            .collect()
    }

    /// Δχ² of an admissible refit, ∞ where the refit is not admissible.
    fn score(&self, p: &Problem, s: &Search) -> f64 {
        let admissible = s.inner.ok
            && audit::check(
                p,
                &s.outer,
                s.inner.q.as_slice(),
                &p.state(&s.outer, s.inner.q.as_slice()),
            )
            .is_empty();
        if admissible {
            s.inner.chi2 - self.chi2_min
        } else {
            f64::INFINITY
        }
    }

    /// [`Held::delta`], and where that refit lands beyond Δχ² = 3.84 (or
    /// fails), a full search at the held value as well, the better kept: a
    /// local refit that misses the held problem's optimum (another valley
    /// of the outer search, an inner block that does not settle) would
    /// otherwise end the interval too early, confident and wrong.
    ///
    /// Where nothing is outer and the inner block holds scene evidence
    /// ([`outer::scene_cartesian`]), the check refits from the optimum and
    /// from each of the search's other minima within Δχ² = 3.84 instead: a
    /// held point with Δχ² < 3.84 lies in the region {Δχ² < 3.84} of the
    /// whole problem, each part of which holds one of those minima, and a
    /// valley whose minimum lies higher cannot reach below 3.84 (as far as
    /// the search found every minimum). A refit that finds nothing
    /// admissible runs the scene search itself (`outer::refine_near`); the
    /// full search (which also tries the angular form) only where none of
    /// them is admissible.
    fn delta_checked(&self, value: f64) -> (f64, Search) {
        let (d, s) = self.delta(value);
        if d < DELTA_CHI2_95 {
            return (d, s);
        }
        let p = self.problem.with_fixed(self.kind, value);
        let mut best = (d, s);
        if outer::scene_cartesian(&p) {
            for m in &self.minima {
                let mut near = *m;
                near.set(self.kind, value);
                let r = outer::refine_near(&p, self.settings, &[], &near);
                let dr = self.score(&p, &r);
                if dr < best.0 {
                    best = (dr, r);
                }
            }
            if best.0.is_finite() && !self.thorough {
                return best;
            }
        }
        let g = outer::search(&p, self.settings);
        let dg = self.score(&p, &g);
        if dg < best.0 {
            best = (dg, g);
        }
        best
    }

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
        (self.score(&p, &s), s)
    }
}

impl CostFunction for Held<'_> {
    type Param = f64;
    type Output = f64;

    /// Δχ² − 3.84 at `v`, for the root of an interval's end: the refit
    /// from the last point inside, checked as [`Held::delta_checked`] does
    /// where the profile is [`range`]'s and nothing but inputs with priors
    /// is outer (the end itself, not only the steps that bracket it, must
    /// not be a refit stuck in its valley).
    fn cost(&self, v: &f64) -> Result<f64, Error> {
        // Elsewhere than [`outer::scene_cartesian`] the check is the full
        // search already, which the steps ran where they crossed.
        let d = if self.thorough && outer::scene_cartesian(self.problem) {
            self.delta_checked(*v).0
        } else {
            self.delta(*v).0
        };
        Ok(d - DELTA_CHI2_95)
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
    profile_with(problem, point, target, sigma, settings, false)
}

/// The profile of `target` for an answer that is not identifiable: the set
/// of values that fit, where the data leave a whole set of exact fits.
/// Every held value beyond Δχ² = 3.84 is checked by the full search as
/// well: the refits from the search's minima, enough where the minima are
/// isolated, stay in their valley along a set that reaches further (found
/// by fuzzing: two run-out distances alone gave a car's speed [51.4, 53.9]
/// m/s where its true 20 m/s fits exactly; `docs/uncertainty.md`, "Not
/// identifiable: the range that fits").
pub fn range(
    problem: &Problem,
    point: &Search,
    target: Target,
    settings: &Settings,
) -> Option<Profile> {
    profile_with(problem, point, target, None, settings, true)
}

fn profile_with(
    problem: &Problem,
    point: &Search,
    target: Target,
    sigma: Option<f64>,
    settings: &Settings,
    thorough: bool,
) -> Option<Profile> {
    if target == Target::Theta && problem.cartesian && !problem.can_hold_azimuth() {
        // No S_n and S_t to hold by rows (every Cartesian problem has both
        // today): no profile rather than a flat one that holds nothing.
        return None;
    }
    let kind = match target {
        Target::Param(k) => k,
        Target::Theta => ParamKind::Azimuth,
    };
    // θ = cot φ holds the azimuth, which the Cartesian form does not have
    // as an unknown: there it is held by two rows of the inner block
    // ([`Problem::with_fixed`]), so each point stays one exact inner solve
    // (the angular form would make the direction an outer search); its
    // range is the angular form's.
    let param = if kind == ParamKind::Azimuth && problem.cartesian {
        *problem.angular().param(kind)?
    } else {
        *problem.param(kind)?
    };
    let state = problem.state(&point.outer, point.inner.q.as_slice());
    let v0 = state.get(kind);
    let range = (param.upper - param.lower).min(1e6 * (1.0 + v0.abs()));
    let step = sigma
        .filter(|s| s.is_finite() && *s > 0.0)
        .unwrap_or(0.01 * range)
        .min(0.1 * range)
        .max(1e-9);
    let minima: Vec<State> = std::iter::once(state)
        .chain(
            point
                .alternatives
                .iter()
                .map(|(o, sol)| problem.state(o, sol.q.as_slice())),
        )
        .collect();
    // The two sides are independent walks from the optimum: run side by
    // side (rayon), each deterministic, so the profile is the same whatever
    // the thread count.
    let walk = |dir: f64| -> (Vec<(f64, f64)>, (f64, bool)) {
        let mut curve = Vec::new();
        let mut last_inside = v0;
        let mut crossed = None;
        // Continuation: each point is refitted from the last one inside,
        // not from the optimum, so a long flat profile (a range a bound
        // decides) follows its valley.
        let mut from = Held {
            problem,
            kind,
            settings,
            start: point.outer.clone(),
            point: state,
            minima: minima.clone(),
            chi2_min: point.inner.chi2,
            thorough,
        };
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
            let (d, s) = from.delta_checked(v);
            curve.push((v, d));
            if d.is_infinite() {
                // No admissible refit here, even by a full search: a gap
                // (a constraint the held value breaks, or a refit that
                // fails) does not end the interval; the points beyond it
                // decide (found by fuzzing: a car into a barrier whose
                // profile stopped at 4.889 m/s on one inadmissible point
                // while 5.216 m/s, the truth, fits at Δχ² 0.5).
                if at_bound {
                    break;
                }
                continue;
            }
            if d >= DELTA_CHI2_95 {
                crossed = Some(v);
                break;
            }
            let p = problem.with_fixed(kind, v);
            from.start = from.outer_of(v, &s);
            from.point = p.state(&s.outer, s.inner.q.as_slice());
            last_inside = v;
            if at_bound {
                break;
            }
        }
        let end = match crossed {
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
                        start: from.start.clone(),
                        point: from.point,
                        minima: Vec::new(),
                        chi2_min: point.inner.chi2,
                        thorough,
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
        (curve, end)
    };
    let ((lower, lo), (upper, hi)) = rayon::join(|| walk(-1.0), || walk(1.0));
    let mut curve = vec![(v0, 0.0)];
    curve.extend(lower);
    curve.extend(upper);
    curve.sort_by(|a, b| a.0.total_cmp(&b.0));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case;
    use crate::estimation::Settings;
    use std::path::Path;

    /// θ profiled in the Cartesian form (the azimuth held by two rows of the
    /// inner block) against the same profile in the angular form (the
    /// azimuth an outer unknown held out of the search, the way the profile
    /// was computed before): two parameterisations of one problem give the
    /// same interval, on shipped cases of both Cartesian models, one of them
    /// through θ = ±∞.
    #[test]
    fn theta_held_by_rows_matches_the_angular_profile() {
        let settings = Settings::default();
        for name in [
            "fixed-pole",
            "fixed-barrier-edr",
            "planar-oblique",
            "planar-pole",
        ] {
            let path = format!("{}/cases/{name}.toml", env!("CARGO_MANIFEST_DIR"));
            let text = std::fs::read_to_string(&path).unwrap();
            let case = case::from_str(&text, Path::new(&path)).unwrap();
            let problem = Problem::from_case(&case).unwrap();
            assert!(problem.cartesian, "{name}");
            let point = outer::search(&problem, &settings);
            let rows = profile(&problem, &point, Target::Theta, None, &settings).unwrap();
            let angular = problem.angular();
            let state = problem.state(&point.outer, point.inner.q.as_slice());
            let (outer, inner) = angular.values(&state);
            let mut at = point.clone();
            at.outer = outer;
            at.inner.q = nalgebra::DVector::from_vec(inner);
            let outer_form = profile(&angular, &at, Target::Theta, None, &settings).unwrap();
            let (a, b) = (rows.interval.unwrap(), outer_form.interval.unwrap());
            let close = |x: f64, y: f64| (x - y).abs() <= 1e-4 * (1.0 + x.abs().max(y.abs()));
            assert!(close(a.0, b.0) && close(a.1, b.1), "{name}: {a:?} vs {b:?}");
            assert_eq!(rows.through_infinity, outer_form.through_infinity, "{name}");
            assert_eq!(rows.open, outer_form.open, "{name}");
        }
    }

    /// A Cartesian problem without S_t among its unknowns cannot hold the
    /// azimuth by rows: no θ profile, rather than a flat one that holds
    /// nothing (Δχ² = 0 everywhere, an interval over the whole range).
    #[test]
    fn theta_without_both_plan_components_has_no_profile() {
        let settings = Settings::default();
        let path = format!("{}/cases/fixed-pole.toml", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap();
        let case = case::from_str(&text, Path::new(&path)).unwrap();
        let mut problem = Problem::from_case(&case).unwrap();
        assert!(problem.can_hold_azimuth());
        problem.inner.retain(|q| q.kind != ParamKind::Impulse(1));
        assert!(problem.cartesian && !problem.can_hold_azimuth());
        let point = outer::search(&problem, &settings);
        assert!(point.inner.ok);
        assert!(profile(&problem, &point, Target::Theta, None, &settings).is_none());
        // The speed's profile still runs.
        let speed = Target::Param(ParamKind::Speed(0));
        assert!(profile(&problem, &point, speed, None, &settings).is_some());
    }
}
