//! The outcome of a reconstruction, with its status.

use nalgebra::Vector3;

use super::audit;
use super::montecarlo::MonteCarlo;
use super::outer::{Counters, Search};
use super::problem::{
    ConstraintKind, LineForm, LineRegion, Observable, ParamKind, Problem, State, Unused,
};
use super::profile::Profile;
use super::sensitivity::{self, SensitivityTable};
use super::settings::Settings;
use super::uncertainty::{self, Linearization};
use crate::case::Case;
use crate::physics::runout::{self, Uncertain};
use crate::physics::{Motion, energy, frame};
use crate::stats;
use crate::units;

/// Whether the answer can be trusted, and if not, why.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Status {
    /// The fit converged, the unknowns are determined and the model fits.
    Converged,
    /// Some combination of unknowns is not fixed by the data.
    NotIdentifiable,
    /// χ² p-value below the rejection level: the model does not fit the data.
    ModelRejected,
    /// No parameters satisfy the bounds.
    Infeasible,
    /// The search stopped on its iteration limit while still improving.
    IterationLimit,
    /// The answer breaks a constraint of the problem (a bound, restitution,
    /// energy, friction): found by the final audit, which checks the answer
    /// independently of the solver's path (`docs/inverse.md`, "Audit").
    ConstraintViolated,
    /// A number of the answer (χ², its p-value, an estimate, a σ) is not
    /// finite, or the convex solver failed numerically.
    NumericalFailure,
    /// A bound or inequality constraint, not the data, decides a speed or
    /// heading: the data leave it free across the constraint, so the answer
    /// is the range the constraint allows, not a point ± σ
    /// (`docs/uncertainty.md`, "At a bound").
    BoundLimited,
}

impl Status {
    /// Name used in output (`"converged"`, `"not identifiable"`, …).
    pub fn name(&self) -> &'static str {
        match self {
            Status::Converged => "converged",
            Status::NotIdentifiable => "not identifiable",
            Status::ModelRejected => "model rejected",
            Status::Infeasible => "infeasible",
            Status::IterationLimit => "iteration limit",
            Status::ConstraintViolated => "constraint violated",
            Status::NumericalFailure => "numerical failure",
            Status::BoundLimited => "limited by a bound",
        }
    }

    /// Whether the numbers are a trustworthy answer.
    pub fn trustworthy(&self) -> bool {
        matches!(self, Status::Converged)
    }
}

/// Serialised by its [`Status::name`].
impl serde::Serialize for Status {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

/// Serialised by its [`CiMethod::name`].
impl serde::Serialize for CiMethod {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

/// A vector as `[x, y, z]`.
fn vector3<S: serde::Serializer>(v: &Vector3<f64>, s: S) -> Result<S::Ok, S::Error> {
    serde::Serialize::serialize(v.as_slice(), s)
}

/// How a 95 % interval was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum CiMethod {
    /// value ± 1.96 σ (linearised).
    Linear,
    /// 2.5 and 97.5 percentiles of Monte Carlo refits.
    MonteCarlo,
    /// Δχ² = 3.84 of the χ² profile.
    Profile,
    /// The range a bound region allows: a line of action held at the edge
    /// of its contact box or outline lies somewhere in the region's range
    /// (`docs/inverse.md`, "Line of action from the rotations").
    Region,
}

impl CiMethod {
    /// Name in output.
    pub fn name(&self) -> &'static str {
        match self {
            CiMethod::Linear => "linear",
            CiMethod::MonteCarlo => "monte-carlo",
            CiMethod::Profile => "profile",
            CiMethod::Region => "region",
        }
    }
}

/// A 95 % interval (SI, radians).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// How it was obtained.
    pub method: CiMethod,
    /// For a profile: an end that is a bound of the parameter, not a crossing.
    pub open: (bool, bool),
    /// For θ: the interval runs through ±∞ (a central impact), i.e. it is
    /// θ ≤ lo or θ ≥ hi.
    pub through_infinity: bool,
}

/// An estimated scalar (SI; headings in radians).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Estimate {
    /// Value.
    pub value: f64,
    /// Linearised standard deviation; `None` where the value is known, sits on
    /// a bound, or is not determined.
    pub sigma: Option<f64>,
    /// Whether the value was reconstructed (not given).
    pub estimated: bool,
    /// Whether it sits on a bound of its range.
    pub at_bound: bool,
    /// The 95 % intervals available, linear first; see [`Estimate::ci95`].
    pub intervals: Vec<Interval>,
}

impl Estimate {
    /// The interval to report: Monte Carlo where it ran, else the profile,
    /// else the linearised one; but the profile first where the estimate has
    /// no ± (limited by a bound, or linear and profile disagree: refits of
    /// Monte Carlo samples land on the same bound and understate the range,
    /// `docs/uncertainty.md`, "Which interval is the headline").
    pub fn ci95(&self) -> Option<&Interval> {
        let order = if self.sigma.is_none() && self.estimated {
            [
                CiMethod::Profile,
                CiMethod::MonteCarlo,
                CiMethod::Linear,
                CiMethod::Region,
            ]
        } else {
            [
                CiMethod::MonteCarlo,
                CiMethod::Profile,
                CiMethod::Linear,
                CiMethod::Region,
            ]
        };
        order
            .iter()
            .find_map(|m| self.intervals.iter().find(|i| i.method == *m))
    }
}

fn linear(value: f64, sigma: Option<f64>) -> Vec<Interval> {
    sigma
        .filter(|s| s.is_finite())
        .map(|s| Interval {
            lo: value - 1.96 * s,
            hi: value + 1.96 * s,
            method: CiMethod::Linear,
            open: (false, false),
            through_infinity: false,
        })
        .into_iter()
        .collect()
}

/// Per-vehicle estimates and derived quantities.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct VehicleEstimate {
    /// Label.
    pub label: String,
    /// A fixed object (`kind = "fixed"`): at rest, no Δv of its own.
    pub fixed: bool,
    /// Pre-impact speed (m/s).
    pub speed: Estimate,
    /// Heading (rad).
    pub heading: Estimate,
    /// |Δv| (m/s).
    pub delta_v: f64,
    /// Principal direction of force (deg, body frame).
    pub pdof_deg: f64,
    /// Impulse this vehicle receives, (n, t, b) in N·s.
    #[serde(serialize_with = "vector3")]
    pub impulse_received: Vector3<f64>,
}

/// A line of action fitted from a vehicle's rotations, where its contact
/// point is not given (`docs/inverse.md`, "Line of action from the rotations").
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LineOfActionEstimate {
    /// Vehicle index.
    pub vehicle: usize,
    /// Vehicle label.
    pub label: String,
    /// `"yaw"` (plan view from the yaw rate) or `"full"` (3-D, from all three rates).
    pub form: &'static str,
    /// Signed distance of the plan-view line from the CG (m), positive to
    /// the left of the impulse the vehicle receives.
    pub plan_offset: Estimate,
    /// The CG's foot on the 3-D line, body frame (m); `"full"` only.
    pub foot: Option<[Estimate; 3]>,
    /// Direction of the impulse the vehicle receives, body frame (unit).
    #[serde(serialize_with = "vector3")]
    pub direction_body: Vector3<f64>,
    /// Where the line was bounded to lie (`contact = { min, max }` or the
    /// outline), in words; `None` where unbounded.
    pub region: Option<String>,
}

/// One measurement's fit.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Residual {
    /// Human name.
    pub measurement: String,
    /// Case-file key.
    pub key: String,
    /// Measured (SI).
    pub measured: f64,
    /// Predicted at the estimate (SI).
    pub predicted: f64,
    /// Standard deviation (SI).
    pub sigma: f64,
    /// (predicted − measured)/σ.
    pub normalized: f64,
    /// SI unit of `measured`, `predicted` and `sigma` ("–" for a pure number).
    pub unit: &'static str,
}

/// A vehicle's run-out as the formulas of `docs/evidence.md` read it from the
/// evidence alone (σ propagated from every input), beside what the fit gives.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RunoutReading {
    /// Vehicle index.
    pub vehicle: usize,
    /// Vehicle label.
    pub label: String,
    /// Deceleration `a = g (f cos α + sin α)` (m/s²).
    pub deceleration: Uncertain,
    /// Post-impact speed `v = √(2 a d)` (m/s).
    pub speed: Uncertain,
    /// Post-impact yaw rate `ω = Δψ √(2a/d)` (rad/s), where the rotation is given.
    pub yaw_rate: Option<Uncertain>,
    /// Post-impact horizontal speed at the estimate (m/s).
    pub fitted_speed: f64,
    /// Post-impact yaw rate at the estimate (rad/s), where the model predicts it.
    pub fitted_yaw_rate: Option<f64>,
}

/// A reconstruction.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Reconstruction {
    /// Case name.
    pub name: String,
    /// Model name.
    pub model: &'static str,
    /// `ntb-ratio`'s ratio hypothesis, `"same"` or `"separate"`.
    pub ratio: Option<&'static str>,
    /// Status.
    pub status: Status,
    /// One sentence on why the status is what it is.
    pub status_detail: String,
    /// Vehicle 1 and 2.
    pub vehicles: [VehicleEstimate; 2],
    /// Impulse on vehicle 2, (n, t, b) in N·s.
    #[serde(serialize_with = "vector3")]
    pub impulse: Vector3<f64>,
    /// |S| (N·s).
    pub magnitude: Estimate,
    /// θ = S_n/S_t.
    pub theta: Estimate,
    /// θ_b = S_b/S_t.
    pub theta_b: Estimate,
    /// Impulse azimuth φ (rad).
    pub azimuth: Estimate,
    /// Impulse elevation ψ (rad).
    pub elevation: Estimate,
    /// Heading of n (rad).
    pub normal_heading: f64,
    /// χ².
    pub chi2: f64,
    /// Degrees of freedom (measurements − unknowns), negative when underdetermined.
    pub dof: i64,
    /// P(χ²_dof > χ²); `None` for dof ≤ 0.
    pub p_value: Option<f64>,
    /// Residuals of the used measurements.
    pub residuals: Vec<Residual>,
    /// Measurements kept but not used.
    pub unused: Vec<Unused>,
    /// Smallest/largest singular value of the scaled Jacobian.
    pub singular_ratio: f64,
    /// The undetermined direction, in words, where there is one.
    pub undetermined: Option<String>,
    /// Undetermined directions that do not move the speeds or headings.
    pub nuisance: Vec<String>,
    /// ∂estimate/∂input for every input; `None` where the covariance is not defined.
    pub sensitivity: Option<SensitivityTable>,
    /// Measurements that would pin the undetermined direction, cheapest first.
    pub pins: Vec<String>,
    /// Warnings for the reader.
    pub warnings: Vec<String>,
    /// Effort.
    pub counters: Counters,
    /// Each vehicle's run-out read by the standard formulas alone, beside the fit.
    pub run_outs: Vec<RunoutReading>,
    /// Kinetic energy dissipated (J), where both contact points are known.
    pub energy_dissipated: Option<f64>,
    /// Restitution at O implied by the estimate, where both contact points are known.
    pub restitution: Option<f64>,
    /// Lines of action fitted from the rotations of vehicles without a
    /// contact point.
    pub lines_of_action: Vec<LineOfActionEstimate>,
    /// Planar model: Brach's coefficients of the estimate at the impact
    /// centre, (e, μ = S_t/S_n, μ₀, μ/μ₀) (`docs/planar.md`, (P9)); `None`
    /// for the other models or where undefined.
    pub planar: Option<crate::physics::planar::Coefficients>,
    /// |Σ impulses received| (N·s): zero under Newton's third law; the
    /// seed's eq. (13) as printed breaks it.
    pub momentum_imbalance: f64,
    /// Constraints holding with equality at the answer.
    pub active_constraints: Vec<String>,
    /// Truth speeds from the case, for comparison.
    pub truth_speeds: Option<[f64; 2]>,
    /// χ² profiles computed (θ and the speeds, where asked for).
    pub profiles: Vec<Profile>,
    /// The Monte Carlo run, where asked for.
    pub monte_carlo: Option<MonteCarlo>,
    /// Each vehicle with a measured rest pose, with its simulated
    /// trajectory from separation to rest at the answer.
    pub rest_trajectories: Vec<super::rest_path::RestTrajectory>,
}

fn param_unit_scale(k: ParamKind) -> (f64, &'static str) {
    k.display_unit()
}

fn describe_direction(problem: &Problem, dir: &[(ParamKind, f64)]) -> String {
    let mut terms: Vec<(ParamKind, f64)> = dir
        .iter()
        .map(|(k, x)| (*k, x * param_unit_scale(*k).0))
        .filter(|(_, x)| x.abs() > 1e-6)
        .collect();
    let big = terms
        .iter()
        .fold(0.0f64, |a, (_, x)| if x.abs() > a.abs() { *x } else { a });
    for t in &mut terms {
        t.1 /= big;
    }
    let parts: Vec<String> = terms
        .iter()
        .map(|(k, x)| {
            format!(
                "{:+.3} {} of {}",
                x,
                param_unit_scale(*k).1,
                problem.param_name(*k)
            )
        })
        .collect();
    format!(
        "the data do not fix the combination moving {} together",
        parts.join(", ")
    )
}

/// A scalar function of the state (a constraint, zero on its boundary).
type StateFn<'a> = Box<dyn Fn(&State) -> f64 + 'a>;

/// Builds the reconstruction from the search outcome.
pub fn assemble(
    case: &Case,
    problem: &Problem,
    search: &Search,
    settings: &Settings,
) -> Reconstruction {
    let state: State = problem.state(&search.outer, search.inner.q.as_slice());
    let mut free = Vec::new();
    let mut at_bound = Vec::new();
    for (p, active) in problem.outer.iter().zip(&search.outer_active) {
        if *active {
            at_bound.push(p.kind)
        } else {
            free.push(p.kind)
        }
    }
    for (p, active) in problem.inner.iter().zip(&search.inner.active) {
        if *active {
            at_bound.push(p.kind)
        } else {
            free.push(p.kind)
        }
    }
    // Active constraints: the covariance lives on their surface.
    let kinds: Vec<ConstraintKind> = search.active_constraints.iter().map(|(k, _)| *k).collect();
    let constraint_fns: Vec<StateFn<'_>> = kinds
        .iter()
        .map(|k| {
            Box::new(move |st: &State| problem.constraint_value(*k, st))
                as Box<dyn Fn(&State) -> f64>
        })
        .chain(search.friction_active.then(|| {
            Box::new(|st: &State| problem.friction_excess(st).unwrap_or(0.0))
                as Box<dyn Fn(&State) -> f64>
        }))
        .chain(search.energy_active.then(|| {
            Box::new(|st: &State| problem.energy_balance(st).unwrap_or(0.0))
                as Box<dyn Fn(&State) -> f64>
        }))
        .collect();
    let constraint_refs: Vec<&dyn Fn(&State) -> f64> =
        constraint_fns.iter().map(|f| f.as_ref()).collect();
    // A line of action whose region (contact box or outline) is active: the
    // rotations would put it outside, so the region, not the data, places it.
    let held: [bool; 2] = [0, 1].map(|i| {
        kinds
            .iter()
            .any(|k| matches!(k, ConstraintKind::LineRegion { vehicle, .. } if *vehicle == i))
    });
    // What the tool reconstructs: the pre-impact speeds and unknown headings.
    // An undetermined direction elsewhere (impulse split, inputs) is nuisance.
    let interest: Vec<ParamKind> = problem
        .inner
        .iter()
        .chain(&problem.outer)
        .filter(|p| p.scan && matches!(p.kind, ParamKind::Speed(_) | ParamKind::Heading(_)))
        .map(|p| p.kind)
        .collect();
    let lin: Linearization = uncertainty::linearize(
        problem,
        &state,
        &free,
        &constraint_refs,
        &interest,
        settings.identifiability_ratio,
    );

    // Honest at bounds (docs/uncertainty.md, "At a bound"): the covariance
    // on the constraint surface treats an active inequality as an equality.
    // Where the data, without the active bounds and inequalities (those the
    // user did not set as data, like `restitution = 0`), leave a speed or
    // heading undetermined, the bound decides it, not the data.
    let mut deciding: Vec<String> = search
        .active_constraints
        .iter()
        .filter(|(k, _)| !problem.is_given(*k))
        .map(|(_, name)| name.clone())
        .collect();
    if search.friction_active {
        deciding.push("the friction cone".into());
    }
    if search.energy_active {
        deciding.push("no kinetic energy gained".into());
    }
    deciding.extend(at_bound.iter().map(|k| {
        let p = problem.param(*k).expect("listed");
        let (f, u) = param_unit_scale(*k);
        let side = if (state.get(*k) - p.lower).abs() <= (p.upper - state.get(*k)).abs() {
            p.lower
        } else {
            p.upper
        };
        format!(
            "the bound {:.4} {u} of {}",
            side * f,
            problem.param_name(*k)
        )
    }));
    // The linearisation without the deciding constraints, where it leaves a
    // speed or heading free: what one more measurement would pin.
    let mut unconstrained: Option<uncertainty::Linearization> = None;
    let bound_limited: Option<String> = if lin.null_direction.is_none() && !deciding.is_empty() {
        let all: Vec<ParamKind> = free.iter().chain(&at_bound).copied().collect();
        let kept: Vec<StateFn<'_>> = kinds
            .iter()
            .filter(|k| problem.is_given(**k))
            .map(|k| Box::new(move |st: &State| problem.constraint_value(*k, st)) as StateFn<'_>)
            .collect();
        let kept_refs: Vec<&dyn Fn(&State) -> f64> = kept.iter().map(|f| f.as_ref()).collect();
        let relaxed = uncertainty::linearize(
            problem,
            &state,
            &all,
            &kept_refs,
            &interest,
            settings.identifiability_ratio,
        );
        let (verb, pronoun) = if deciding.len() == 1 {
            ("holds", "it")
        } else {
            ("hold", "them")
        };
        // Determined without it too: the constraint still decides where
        // holding it narrows a speed or heading (σ on its surface below 0.9
        // of σ without it: the constraint carries information the data do
        // not), because the ± on its surface holds only if it holds exactly
        // (found by fuzzing: e pushed to 1 while the truth was e = 0 at
        // Δχ² 0.6, a heading 14 σ off). A constraint that only stops a
        // nuisance (a binormal impulse nothing measures) leaves them be.
        let mut narrowed: Vec<String> = interest
            .iter()
            .filter(|k| match (lin.sigma_param(**k), relaxed.sigma_param(**k)) {
                (Some(on), Some(off)) => on < 0.9 * off,
                (None, Some(_)) => true,
                _ => false,
            })
            .map(|k| problem.param_name(*k))
            .collect();
        // An active line region pins the line's offset by construction (found
        // by fuzzing: boxes that miss the true line gave CONVERGED with the
        // line at the box's edge, ± 5 mm, 75 σ from the truth, and speeds
        // that missed their intervals).
        narrowed.extend(
            (0..2)
                .filter(|i| held[*i])
                .map(|i| format!("the line of action of {}", problem.labels[i])),
        );
        match relaxed.null_direction.clone() {
            Some(d) => {
                unconstrained = Some(relaxed);
                Some(format!(
                    "{} {verb} at the answer, and without {pronoun} {}: the speed is limited by the bound, not by the data; its 95 % profile range is the answer, no ± is given",
                    deciding.join(" and "),
                    describe_direction(problem, &d).replacen("do not fix", "would not fix", 1)
                ))
            }
            None if !narrowed.is_empty() => Some(format!(
                "{} {verb} at the answer and narrows {}: the data push the answer onto {pronoun}, so it is limited by {pronoun}, not by the data alone; the ± on the constraint would hold only if it held exactly, so the 95 % profile range is the answer and no ± is given",
                deciding.join(" and "),
                narrowed.join(", ")
            )),
            None => None,
        }
    } else {
        None
    };

    // Two separate minima within Δχ² = 3.84 that give different speeds or
    // headings (by more than 4 σ, or 10⁻³ of the range where there is no σ):
    // the data do not decide between them (found by fuzzing: a truck–car
    // side impact whose second minimum, 54° away in heading, held the truth).
    let ambiguous: Option<String> = search.alternatives.iter().find_map(|(o, sol)| {
        let alt = problem.state(o, sol.q.as_slice());
        if !audit::check(problem, o, sol.q.as_slice(), &alt).is_empty() {
            return None;
        }
        let differs: Vec<String> = interest
            .iter()
            .filter_map(|k| {
                let p = problem.param(*k)?;
                let (a, b) = (state.get(*k), alt.get(*k));
                let d = match k {
                    ParamKind::Heading(_) => super::problem::wrap(b - a).abs(),
                    _ => (b - a).abs(),
                };
                let limit = lin
                    .sigma_param(*k)
                    .map_or(1e-3 * (p.upper - p.lower), |s| 4.0 * s);
                let (f, u) = param_unit_scale(*k);
                let show = |x: f64| match k {
                    ParamKind::Heading(_) => units::normalize_deg(x * f),
                    _ => x * f,
                };
                (d > limit).then(|| {
                    format!(
                        "{} {:.3} or {:.3} {u}",
                        problem.param_name(*k),
                        show(a),
                        show(b)
                    )
                })
            })
            .collect();
        (!differs.is_empty()).then(|| {
            format!(
                "two separate solutions fit the data (χ² {} and {}, less than 3.84 apart): {}; the data do not decide between them",
                units::chi2(search.inner.chi2),
                units::chi2(sol.chi2),
                differs.join(", ")
            )
        })
    });

    // A speed or heading whose linearised 95 % interval is wider than its
    // whole range is not narrowed by the data at all: the range decides it.
    let bound_limited = bound_limited.or_else(|| {
        let wide: Vec<String> = interest
            .iter()
            .filter_map(|k| {
                let p = problem.param(*k)?;
                let sigma = lin.sigma_param(*k)?;
                let (f, u) = param_unit_scale(*k);
                (2.0 * 1.96 * sigma >= p.upper - p.lower).then(|| {
                    format!(
                        "{} (σ {:.3} {u} against its range [{:.3}, {:.3}] {u})",
                        problem.param_name(*k),
                        sigma * f,
                        p.lower * f,
                        p.upper * f
                    )
                })
            })
            .collect();
        (!wide.is_empty()).then(|| {
            format!(
                "the data do not narrow {} within the range given: the linearised 95 % interval is wider than the range, so its bounds, not the data, limit it; the 95 % profile range is the answer, no ± is given",
                wide.join(" or ")
            )
        })
    });

    let outcome = problem.outcome(&state);
    let run_outs = case
        .vehicles
        .iter()
        .enumerate()
        .filter_map(|(i, v)| {
            let r = v.evidence.runout?;
            let d = Uncertain::new(r.distance.value, r.distance.sigma);
            let post = outcome.after[i];
            Some(RunoutReading {
                vehicle: i,
                label: v.label.clone(),
                deceleration: r.deceleration,
                speed: runout::speed(d, r.deceleration),
                yaw_rate: r.rotation.map(|rot| {
                    runout::yaw_rate(Uncertain::new(rot.value, rot.sigma), d, r.deceleration)
                }),
                fitted_speed: post.motion.velocity.x.hypot(post.motion.velocity.y),
                fitted_yaw_rate: post.rates[2],
            })
        })
        .collect();
    let predicted = problem.predict(&state);
    let residuals: Vec<Residual> = problem
        .measurements
        .iter()
        .zip(predicted.iter())
        .map(|(m, p)| Residual {
            measurement: m.label.clone(),
            key: m.key.clone(),
            measured: m.value,
            predicted: *p,
            sigma: m.sigma,
            normalized: (p - m.value) / m.sigma,
            unit: m.observable.unit(),
        })
        .collect();
    // Roll and pitch also carry the road's and the suspension's impulses,
    // which a point impulse does not model (`docs/inverse.md`, "Line of
    // action from the rotations", "Roll and pitch").
    let mut line_warnings = Vec::new();
    for (m, r) in problem.measurements.iter().zip(&residuals) {
        if let Observable::AngularVelocity { vehicle, axis } = m.observable
            && axis < 2
            && state.lines[vehicle] == Some(LineForm::Full)
            && r.normalized.abs() > 3.0
        {
            line_warnings.push(format!(
                "{} is {:+.1} σ off the fitted line of action: roll and pitch also carry the road's and the suspension's impulses; widen their σ (angular_velocity_sigma) or give the yaw rate alone if the vehicle was on its wheels",
                m.label, r.normalized
            ));
        }
    }
    let chi2: f64 = residuals.iter().map(|r| r.normalized * r.normalized).sum();
    let n_unknown = problem.outer.len() + problem.inner.len();
    let dof = residuals.len() as i64 - n_unknown as i64;
    // Nuisance directions are not determined by the data: they do not count
    // as fitted parameters (they cannot absorb a residual).
    let dof = dof + lin.nuisance.len() as i64;
    // An equality constraint (a restitution given as a number) fixes one
    // combination of the unknowns, as a measurement without error would.
    let equalities = problem
        .inner_constraints(&search.outer)
        .iter()
        .filter(|(_, c)| c.equality)
        .count();
    let dof = dof + equalities as i64;
    // An "exact" fit (dof 0) whose χ² is not zero: active inequalities hold
    // the fit off the data (found by fuzzing: χ² 16.9 on 0 degrees of
    // freedom, an outline excluding the true line, reported converged). Under
    // the model the constrained χ² follows a chi-bar-square law, a mixture of
    // χ²_j for j = dof … dof + k with k active inequalities (Silvapulle & Sen,
    // "Constrained Statistical Inference", Wiley 2005, ch. 3); χ²_{dof+k}
    // dominates every term, so its tail is an upper bound on the p-value and
    // a rejection on it is safe (`docs/uncertainty.md`, "Goodness of fit").
    let tested_on = if dof > 0 {
        dof as usize
    } else if dof == 0 && chi2 > 0.0 {
        deciding.len()
    } else {
        0
    };
    let p_value = if tested_on > 0 {
        stats::chi2_p_value(chi2, tested_on)
    } else {
        None
    };

    let estimated = |k: ParamKind| {
        problem
            .outer
            .iter()
            .chain(&problem.inner)
            .any(|p| p.kind == k)
    };
    // Linearised σ: the fit's covariance plus what the uniform inputs add.
    let with_uniform = |sigma: Option<f64>, f: &dyn Fn(&State) -> f64| {
        sigma
            .map(|s| (s * s + sensitivity::uniform_variance(problem, &state, &lin, &[f])[0]).sqrt())
    };
    let est = |k: ParamKind| {
        // Limited by a bound: the ± on the constraint surface would be
        // contradicted by the profile, so none is given; nor where a second
        // solution fits as well.
        // The impulse's |S|, φ, ψ are functions of the Cartesian unknowns.
        let of_cartesian = problem.cartesian
            && matches!(
                k,
                ParamKind::Magnitude | ParamKind::Azimuth | ParamKind::Elevation
            )
            && problem.estimates_magnitude();
        let sigma = if (bound_limited.is_some() || ambiguous.is_some()) && interest.contains(&k) {
            None
        } else if of_cartesian {
            with_uniform(lin.sigma_of(&state, |s: &State| s.get(k)), &|s: &State| {
                s.get(k)
            })
        } else {
            with_uniform(lin.sigma_param(k), &|s: &State| s.get(k))
        };
        // The linear interval never runs past the unknown's own range.
        let mut intervals = linear(state.get(k), sigma);
        if let Some(p) = problem.param(k) {
            for iv in &mut intervals {
                iv.open = (iv.lo < p.lower, iv.hi > p.upper);
                iv.lo = iv.lo.max(p.lower);
                iv.hi = iv.hi.min(p.upper);
            }
        }
        Estimate {
            value: state.get(k),
            sigma,
            estimated: estimated(k) || of_cartesian,
            at_bound: at_bound.contains(&k),
            intervals,
        }
    };
    let derived = |value: f64, f: &dyn Fn(&State) -> f64| {
        let sigma = with_uniform(lin.sigma_of(&state, f), f);
        Estimate {
            value,
            sigma,
            estimated: true,
            at_bound: false,
            intervals: linear(value, sigma),
        }
    };
    let lines_of_action: Vec<LineOfActionEstimate> = (0..2)
        .filter_map(|i| {
            let line = problem.fitted_line(&state, i)?;
            let offset = |s: &State| {
                problem
                    .fitted_line(s, i)
                    .and_then(|l| l.plan_offset)
                    .unwrap_or(f64::NAN)
            };
            let foot = line.foot.map(|f| {
                [0, 1, 2].map(|a| {
                    derived(f[a], &|s: &State| {
                        problem
                            .fitted_line(s, i)
                            .and_then(|l| l.foot)
                            .map_or(f64::NAN, |f| f[a])
                    })
                })
            });
            let region = problem.line_regions[i].map(|r| match r {
                LineRegion::Box { min, max } => format!(
                    "crossing the box [{:.2}, {:.2}] × [{:.2}, {:.2}] × [{:.2}, {:.2}] m (contact = {{ min, max }})",
                    min.x, max.x, min.y, max.y, min.z, max.z
                ),
                LineRegion::Outline { length, width } => format!(
                    "crossing the {length:.2} m × {width:.2} m outline, taken centred on the CG"
                ),
            });
            let n = line.impulse_body.norm();
            let mut plan_offset = derived(line.plan_offset.unwrap_or(f64::NAN), &offset);
            let mut foot = foot;
            if let (true, Some(r)) = (held[i], problem.line_regions[i]) {
                // Held at its region's edge: no ± (it holds only if the
                // region held exactly); the honest range is every plan-view
                // offset of a line along S that crosses the region.
                let sv = line.impulse_body;
                let sh = sv.x.hypot(sv.y);
                let offsets: Vec<f64> = r
                    .corners()
                    .iter()
                    .map(|c| (c.x * sv.y - c.y * sv.x) / sh)
                    .collect();
                let lo = offsets.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = offsets.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                plan_offset.sigma = None;
                plan_offset.at_bound = true;
                plan_offset.intervals = if sh > 0.0 && lo.is_finite() && hi.is_finite() {
                    vec![Interval {
                        lo,
                        hi,
                        method: CiMethod::Region,
                        open: (true, true),
                        through_infinity: false,
                    }]
                } else {
                    Vec::new()
                };
                if let Some(f) = foot.as_mut() {
                    for e in f.iter_mut() {
                        e.sigma = None;
                        e.at_bound = true;
                        e.intervals.clear();
                    }
                }
            }
            Some(LineOfActionEstimate {
                vehicle: i,
                label: problem.labels[i].clone(),
                form: line.form.name(),
                plan_offset,
                foot,
                direction_body: if n > 0.0 {
                    line.impulse_body / n
                } else {
                    line.impulse_body
                },
                region,
            })
        })
        .collect();
    let outcome = problem.outcome(&state);
    let vehicles = [0, 1].map(|i| {
        let received = outcome.received[i];
        let body = frame::to_body(state.headings[i], &received);
        VehicleEstimate {
            label: problem.labels[i].clone(),
            fixed: state.bodies[i].fixed,
            speed: est(ParamKind::Speed(i)),
            heading: est(ParamKind::Heading(i)),
            delta_v: received.norm() * state.bodies[i].inverse_mass(),
            pdof_deg: units::normalize_deg(units::deg(body.y.atan2(body.x))),
            impulse_received: outcome.frame.to_ntb(&received),
        }
    });
    let energy = |m: [Motion; 2]| -> Option<f64> {
        Some(energy::total(&state.bodies[0], &m[0])? + energy::total(&state.bodies[1], &m[1])?)
    };
    let energy_dissipated = energy(outcome.before)
        .zip(energy([outcome.after[0].motion, outcome.after[1].motion]))
        .map(|(b, a)| b - a);
    let momentum_imbalance = (outcome.received[0] + outcome.received[1]).norm();

    let mut warnings = Vec::new();
    for i in problem.rest_not_stopped(&state) {
        warnings.push(format!(
            "the simulated trajectory of vehicle {} ({}) has not stopped after {} s at the answer: its predicted rest pose is where the run was cut, not a rest position, so its rest residuals do not test the model",
            i + 1,
            problem.labels[i],
            super::rest::FIT_MAX_TIME
        ));
    }
    for k in &at_bound {
        let p = problem.param(*k).expect("listed");
        let (f, u) = param_unit_scale(*k);
        warnings.push(format!(
            "{} sits on its bound ({:.4} {u} within [{:.4}, {:.4}]): the bound, not the data, decides it",
            problem.param_name(*k),
            state.get(*k) * f,
            p.lower * f,
            p.upper * f
        ));
    }
    for (kind, name) in &search.active_constraints {
        // A restitution given as a number is data, not a bound: no warning.
        if problem.is_given(*kind) {
            continue;
        }
        warnings.push(format!("constraint active: {name} (the constraint, not the data alone, decides the answer there)"));
    }
    if search.friction_active {
        warnings.push(format!(
            "constraint active: the impulse lies on the friction cone √(S_t² + S_b²) = {} S_n",
            problem.friction.unwrap_or_default()
        ));
    }
    if search.energy_active {
        warnings.push(
            "constraint active: the impact dissipates no kinetic energy at the estimate (a collision cannot gain it); the data pull towards an energy gain, so check the evidence".to_string(),
        );
    }
    warnings.extend(problem.notes.iter().cloned());
    // A course measured on a vehicle the fit leaves nearly at rest: its
    // residual is scaled down there (`docs/evidence.md`, "Near zero speed").
    for m in &problem.measurements {
        if let super::problem::Observable::Departure { vehicle } = m.observable {
            let v = outcome.after[vehicle].motion.velocity;
            let speed = v.x.hypot(v.y);
            if speed < super::problem::DEPARTURE_SPEED_FLOOR {
                warnings.push(format!(
                    "{} ({}): the estimate leaves {} at {speed:.2} m/s after the impact, below {} m/s, where a course is only partly defined: the course residual is scaled by |v|/{} m/s there, so the measured direction decides little (docs/evidence.md, \"Near zero speed\")",
                    m.label,
                    m.key,
                    problem.labels[vehicle],
                    super::problem::DEPARTURE_SPEED_FLOOR,
                    super::problem::DEPARTURE_SPEED_FLOOR
                ));
            }
        }
    }
    for u in &problem.unused {
        warnings.push(format!("{} ({}) is not used: {}", u.label, u.key, u.reason));
    }

    // Cheapest first: a protocol's or crush-energy impulse, one heading, the
    // restitution, an event-data-recorder speed.
    let pin_lin = if lin.null_direction.is_some() {
        Some(&lin)
    } else {
        unconstrained.as_ref()
    };
    let pins = if let Some(pin_lin) = pin_lin {
        let mag = state.magnitude.abs().max(1.0);
        let mut candidates: Vec<(String, StateFn<'_>, f64)> = Vec::new();
        if problem.estimates_magnitude()
            && !problem
                .measurements
                .iter()
                .any(|m| m.observable == super::problem::Observable::ImpulseMagnitude)
        {
            candidates.push((
                "impulse magnitude |S| (σ 1 %)".into(),
                Box::new(|s: &State| s.magnitude),
                0.01 * mag,
            ));
        }
        for p in problem
            .outer
            .iter()
            .filter(|p| matches!(p.kind, ParamKind::Heading(_)))
        {
            let k = p.kind;
            candidates.push((
                format!("{} (σ 1°)", problem.param_name(k)),
                Box::new(move |s: &State| s.get(k)),
                1f64.to_radians(),
            ));
        }
        if problem.restitution_bounds.is_some() {
            candidates.push((
                "restitution at O (σ 0.05)".into(),
                Box::new(|s: &State| problem.restitution(s).unwrap_or(f64::NAN)),
                0.05,
            ));
        }
        for p in problem
            .inner
            .iter()
            .filter(|p| matches!(p.kind, ParamKind::Speed(_)))
        {
            let k = p.kind;
            candidates.push((
                format!(
                    "{} (σ 0.5 m/s, e.g. from an event data recorder)",
                    problem.param_name(k)
                ),
                Box::new(move |s: &State| s.get(k)),
                0.5,
            ));
        }
        // A post-impact velocity along n where none is measured (a rebound
        // from a barrier, from video or the rest position).
        for (i, v) in case.vehicles.iter().enumerate() {
            let translation_measured = v
                .after
                .as_ref()
                .is_some_and(|a| !a.velocity.is_empty() || a.speed.is_some());
            if v.body.fixed || translation_measured {
                continue;
            }
            candidates.push((
                format!(
                    "the post-impact velocity of vehicle {} ({}) along n (σ 0.5 m/s)",
                    i + 1,
                    v.label
                ),
                Box::new(move |s: &State| {
                    let o = problem.outcome(s);
                    o.after[i].motion.velocity.dot(&o.frame.n())
                }),
                0.5,
            ));
        }
        // The binormal impulse where it is an unknown of the block: seen by
        // nothing in plan view, it moves the speed of a crush-energy fit at
        // second order (S_b² adds to the post-impact energy; found by
        // fuzzing a barrier with EDR and crush alone).
        if problem
            .inner
            .iter()
            .any(|p| p.kind == ParamKind::Impulse(2))
        {
            candidates.push((
                "the binormal impulse S_b (σ 5 % of |S|, e.g. from roll and pitch rates with the contact points)".into(),
                Box::new(|s: &State| s.impulse().ntb.z),
                0.05 * mag,
            ));
        }
        let refs: Vec<uncertainty::Candidate> = candidates
            .iter()
            .map(|(n, f, s)| (n.clone(), f.as_ref(), *s))
            .collect();
        uncertainty::pins(
            &state,
            pin_lin,
            &refs,
            &interest,
            settings.identifiability_ratio,
        )
    } else {
        Vec::new()
    };
    let worst = residuals
        .iter()
        .max_by(|a, b| a.normalized.abs().total_cmp(&b.normalized.abs()));
    let undetermined = lin
        .null_direction
        .as_ref()
        .map(|d| describe_direction(problem, d));
    let (mut status, mut status_detail) = if !search.inner.ok {
        match search.inner.failure {
            Some(super::inner::Failure::NonFinite) => (
                Status::NumericalFailure,
                "the fit's χ² or predictions are not finite numbers anywhere the search looked: an input or measurement is out of the range the model can evaluate".to_string(),
            ),
            Some(super::inner::Failure::Solver(why)) => (
                Status::NumericalFailure,
                format!("the convex solver gave no solution at the best point the search found ({why})"),
            ),
            _ => (
                Status::Infeasible,
                "no point the search visited satisfies the bounds and constraints together (speeds, impulse, restitution, no energy gained)".to_string(),
            ),
        }
    } else if dof < 0 && bound_limited.is_none() {
        // Fewer measurements than unknowns, unless a constraint decides
        // what the data leave free (a car into a wall from its Δv with e in
        // [0, 1]): then the answer is the range the constraint allows.
        (
            Status::NotIdentifiable,
            format!(
                "{} measurements for {} unknowns: add measurements (an impulse magnitude, angular velocities with contact points) or fix unknowns",
                residuals.len(),
                n_unknown
            ),
        )
    } else if let Some(d) = &undetermined {
        (
            Status::NotIdentifiable,
            format!(
                "{d} (singular-value ratio {:.1e}){}",
                lin.singular_ratio,
                if pins.is_empty() {
                    String::new()
                } else {
                    format!(
                        "; one more measurement would pin it: {}",
                        pins.join(", or ")
                    )
                }
            ),
        )
    } else if let Some(d) = &ambiguous {
        (Status::NotIdentifiable, d.clone())
    } else if !search.converged {
        (
            Status::IterationLimit,
            "the outer search was still improving when it reached its iteration limit".to_string(),
        )
    } else if let Some(detail) = bound_limited
        .as_ref()
        .filter(|_| p_value.is_none_or(|p| p >= settings.reject_p_value))
    {
        (
            Status::BoundLimited,
            if pins.is_empty() || unconstrained.is_none() {
                detail.clone()
            } else {
                format!(
                    "{detail}; one more measurement would pin it: {}",
                    pins.join(", or ")
                )
            },
        )
    } else if let (Some(p), Some(w)) = (p_value, worst) {
        let on = if dof == 0 {
            format!(
                "0 degrees of freedom, held off an exact fit by {tested_on} active bound{} or constraint{} (tested on {tested_on})",
                if tested_on == 1 { "" } else { "s" },
                if tested_on == 1 { "" } else { "s" }
            )
        } else {
            format!("{dof} degrees of freedom")
        };
        if p < settings.reject_p_value {
            (
                Status::ModelRejected,
                format!(
                    "χ² = {} on {on} ({} < {}); worst residual: {} ({:+.2} σ)",
                    units::chi2(chi2),
                    units::p_equals(p),
                    settings.reject_p_value,
                    w.measurement,
                    w.normalized
                ),
            )
        } else if let Some(q) = stats::largest_residual_p_value(w.normalized, residuals.len())
            .filter(|q| *q < settings.reject_p_value)
        {
            // χ² spreads one large deviation over all its degrees of
            // freedom; the largest residual is tested on its own, at the
            // same level (found by fuzzing: restitution bounds excluding the
            // truth, χ² 30.6 on 11 (p = 0.0013) with an EDR Δv at 4.2 σ and
            // a speed 10 σ off, reported converged).
            (
                Status::ModelRejected,
                format!(
                    "χ² = {} on {on} ({}), but the largest residual, {} ({:+.2} σ), is too large for noise among {} measurements ({} < {}, Šidák-corrected)",
                    units::chi2(chi2),
                    units::p_equals(p),
                    w.measurement,
                    w.normalized,
                    residuals.len(),
                    units::p_equals(q),
                    settings.reject_p_value
                ),
            )
        } else {
            (
                Status::Converged,
                format!(
                    "χ² = {} on {on} ({})",
                    units::chi2(chi2),
                    units::p_equals(p)
                ),
            )
        }
    } else {
        (
            Status::Converged,
            format!(
                "χ² = {chi2:.3e} with {dof} degrees of freedom: an exact fit, not a test of the model"
            ),
        )
    };

    let ratio = |f: fn(&Vector3<f64>) -> f64| {
        let value = f(&problem.impulse_on_vehicle2(&state));
        derived(value, &|s: &State| f(&problem.impulse_on_vehicle2(s)))
    };
    // The sensitivity table's columns: every reconstructed quantity.
    let theta_fn = |s: &State| {
        let v = problem.impulse_on_vehicle2(s);
        v.x / v.y
    };
    let mut names = Vec::new();
    let mut fns: Vec<StateFn<'_>> = Vec::new();
    for p in problem
        .inner
        .iter()
        .chain(&problem.outer)
        .filter(|p| p.scan)
    {
        if matches!(
            p.kind,
            ParamKind::Speed(_) | ParamKind::Heading(_) | ParamKind::Magnitude
        ) {
            let k = p.kind;
            names.push(problem.param_name(k));
            fns.push(Box::new(move |s: &State| s.get(k)));
        }
    }
    if problem.cartesian && problem.estimates_magnitude() {
        names.push(problem.param_name(ParamKind::Magnitude));
        fns.push(Box::new(|s: &State| s.magnitude));
    }
    names.push("θ".into());
    fns.push(Box::new(theta_fn));
    // A quantity a nuisance moves (|S| where the binormal impulse is free)
    // has no sensitivity either: its column would show the determined
    // part's derivatives as if they were the whole.
    let (names, fns): (Vec<String>, Vec<StateFn<'_>>) = names
        .into_iter()
        .zip(fns)
        .filter(|(_, f)| lin.covariance.is_none() || lin.sigma_of(&state, f.as_ref()).is_some())
        .unzip();
    let fn_refs: Vec<&dyn Fn(&State) -> f64> = fns.iter().map(|f| f.as_ref()).collect();
    let sensitivity = sensitivity::table(problem, &state, &lin, &names, &fn_refs);
    // Condition number above 50 of the column-scaled Jacobian: some
    // combination is determined far less well than the rest.
    // (A ratio below the identifiability limit without a null direction is
    // a nuisance, reported below; its condition number is infinite.)
    if lin.null_direction.is_none()
        && lin.singular_ratio < 0.02
        && lin.singular_ratio >= settings.identifiability_ratio
    {
        warnings.push(format!(
            "weakly determined: the smallest singular value is {:.1e} of the largest (condition number {:.0}); intervals are wide and the linear ones approximate: prefer the profile or Monte Carlo ones",
            lin.singular_ratio,
            1.0 / lin.singular_ratio
        ));
    }
    let nuisance: Vec<String> = lin
        .nuisance
        .iter()
        .map(|d| describe_direction(problem, d))
        .collect();
    warnings.extend(line_warnings);
    for n in &nuisance {
        warnings.push(format!(
            "nuisance: {n}; it does not move the speeds or headings, which stay determined"
        ));
    }
    // A free impulse direction moves what is derived from the impulse: the
    // energy dissipated, |S|, the elevation ψ and θ_b are then one point of
    // a flat valley, not determined values (found on cases/evidence-edr.toml:
    // 22.4 kJ or 105 kJ dissipated, by round-off along the valley).
    let impulse_free = lin.nuisance.iter().any(|d| {
        d.iter().any(|(k, x)| {
            x.abs() > 1e-3
                && matches!(
                    k,
                    ParamKind::Impulse(_) | ParamKind::Elevation | ParamKind::Magnitude
                )
        })
    });
    if impulse_free {
        warnings.push(
            "the impulse is not fully determined (a nuisance above moves it): the energy dissipated, |S|, the elevation ψ, θ_b and the implied restitution shown are one point of that flat direction, not determined values; the speeds and headings are".to_string(),
        );
    }
    let magnitude = est(ParamKind::Magnitude);
    let theta = ratio(|v| v.x / v.y);
    let theta_b = ratio(|v| v.z / v.y);
    let azimuth = est(ParamKind::Azimuth);
    let elevation = est(ParamKind::Elevation);
    // The final audit, independent of the solver's path: a broken
    // constraint or a number that is not finite never leaves as an answer.
    if search.inner.ok {
        let violations = audit::check(problem, &search.outer, search.inner.q.as_slice(), &state);
        let estimates = vehicles
            .iter()
            .flat_map(|v| [&v.speed, &v.heading])
            .chain([&magnitude, &azimuth, &elevation]);
        let not_finite = !chi2.is_finite()
            || p_value.is_some_and(|p| !p.is_finite())
            || estimates
                .into_iter()
                .any(|e| !e.value.is_finite() || e.sigma.is_some_and(|s| !s.is_finite()));
        if !violations.is_empty() {
            status = Status::ConstraintViolated;
            status_detail = format!(
                "the best point found breaks a constraint of the problem, so it is no answer: {}",
                violations
                    .iter()
                    .map(|v| v.to_string())
                    .collect::<Vec<_>>()
                    .join("; ")
            );
        } else if not_finite {
            status = Status::NumericalFailure;
            status_detail = format!(
                "a number of the answer is not finite (χ² = {}, p = {}); the data or inputs reach values the model cannot evaluate",
                units::chi2(chi2),
                p_value.map_or("–".to_string(), |p| format!("{p:.3e}"))
            );
        }
    }
    Reconstruction {
        name: case.name.clone(),
        model: problem.model.name(),
        ratio: problem.model.ratio_name(),
        status,
        status_detail,
        vehicles,
        impulse: problem.impulse_on_vehicle2(&state),
        magnitude,
        theta,
        theta_b,
        azimuth,
        elevation,
        normal_heading: problem.frame(&state).normal_heading(),
        chi2,
        dof,
        p_value,
        residuals,
        unused: problem.unused.clone(),
        singular_ratio: lin.singular_ratio,
        undetermined,
        nuisance,
        sensitivity,
        pins,
        warnings,
        counters: search.counters,
        run_outs,
        energy_dissipated,
        restitution: problem.restitution(&state),
        lines_of_action,
        planar: problem.planar_coefficients(&state),
        momentum_imbalance,
        active_constraints: search
            .active_constraints
            .iter()
            .map(|(_, n)| n.clone())
            .chain(search.friction_active.then(|| "friction cone".to_string()))
            .chain(
                search
                    .energy_active
                    .then(|| "no kinetic energy gained".to_string()),
            )
            .collect(),
        truth_speeds: case.truth.speeds,
        profiles: Vec::new(),
        monte_carlo: None,
        rest_trajectories: super::rest_path::at_answer(case, problem, &state),
    }
}
