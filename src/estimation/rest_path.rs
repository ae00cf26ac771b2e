//! Each vehicle's trajectory from separation to rest at the answer, beside
//! its measured rest pose: what the report's scene figure draws and what
//! `reconstruct --json` gives as `rest_trajectories` (`docs/report.md`,
//! "Scene from impact to rest"; `docs/output.md`).
//!
//! Built when the result is assembled, from the fitted post-impact state
//! (CG velocity, yaw rate) and the fitted tyre–road μ: the trajectory is
//! simulated once more with the fit's step (`rest::draw_options`),
//! so its rest pose is the fit's to the last bit, sampled every 50 ms for
//! drawing. SI units and radians throughout.

use super::params::wrap;
use super::problem::{Problem, State};
use super::rest::{RestModel, draw_options};
use crate::case::Case;

/// One point of a simulated path (ground frame).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PathPoint {
    /// Time since separation (s).
    pub t: f64,
    /// CG `X` (m).
    pub x: f64,
    /// CG `Y` (m).
    pub y: f64,
    /// Heading (rad, not wrapped: it carries the turns made).
    pub heading: f64,
}

/// The measured rest pose and the σ the fit compares it with.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MeasuredRest {
    /// CG `X` (m).
    pub x: f64,
    /// CG `Y` (m).
    pub y: f64,
    /// The survey's σ of `x` and `y` (m).
    pub sigma_survey: [f64; 2],
    /// The trajectory model's own σ of a rest position (m).
    pub sigma_model: f64,
    /// The σ of `x` and `y` in the fit (m): survey and model in quadrature,
    /// `√(σ_survey² + σ_model²)` (`docs/trajectory.md`, "Model error").
    pub sigma: [f64; 2],
    /// Heading at rest (rad), where measured.
    pub heading: Option<f64>,
    /// The survey's σ of the heading (rad), where measured.
    pub heading_sigma_survey: Option<f64>,
    /// The trajectory model's own σ of a rest heading (rad).
    pub heading_sigma_model: f64,
    /// The σ of the heading in the fit (rad), in quadrature as `sigma`.
    pub heading_sigma: Option<f64>,
}

/// The fitted trajectory of one vehicle.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SimulatedRest {
    /// The CG at separation (m, ground frame): `O − R(h) r`.
    pub start: [f64; 2],
    /// Heading at separation (rad), the fitted pre-impact heading.
    pub start_heading: f64,
    /// Post-impact CG velocity, ground frame (m/s).
    pub velocity: [f64; 2],
    /// Post-impact yaw rate (rad/s, counter-clockwise positive).
    pub yaw_rate: f64,
    /// Tyre–road friction μ at the answer.
    pub road_friction: f64,
    /// The path from separation to rest, every 50 ms and at rest.
    pub path: Vec<PathPoint>,
    /// The simulated rest pose: `x`, `y` (m), heading (rad, not wrapped).
    pub rest: [f64; 3],
    /// Time from separation to rest (s).
    pub time: f64,
    /// Whether the vehicle stopped before the fit's cut at
    /// `rest::FIT_MAX_TIME` (30 s); where not, `rest` is where the run
    /// was cut, not a rest position.
    pub stopped: bool,
    /// Distance of the simulated from the measured rest position (m).
    pub position_residual: f64,
    /// Simulated less measured heading, wrapped into (−π, π] (rad), where
    /// the heading is measured.
    pub heading_residual: Option<f64>,
}

/// A vehicle with a measured rest pose (`[vehicles.rest]`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RestTrajectory {
    /// Vehicle index.
    pub vehicle: usize,
    /// Vehicle label.
    pub label: String,
    /// The measurement.
    pub measured: MeasuredRest,
    /// The fitted trajectory; `None` where none was simulated (the rest
    /// pose is not used, or the run failed: `note` says why).
    pub simulated: Option<SimulatedRest>,
    /// Why there is no trajectory, or why it is no rest position; `None`
    /// where the trajectory stopped.
    pub note: Option<String>,
}

impl RestTrajectory {
    /// The path to draw: only a trajectory that stopped.
    pub fn drawable(&self) -> Option<&SimulatedRest> {
        self.simulated.as_ref().filter(|s| s.stopped)
    }
}

fn measured(rest: &crate::case::Rest) -> MeasuredRest {
    let q = |s: f64, m: f64| s.hypot(m);
    MeasuredRest {
        x: rest.x.value,
        y: rest.y.value,
        sigma_survey: [rest.x.sigma, rest.y.sigma],
        sigma_model: rest.model_sigma_position,
        sigma: [
            q(rest.x.sigma, rest.model_sigma_position),
            q(rest.y.sigma, rest.model_sigma_position),
        ],
        heading: rest.heading.map(|h| h.value),
        heading_sigma_survey: rest.heading.map(|h| h.sigma),
        heading_sigma_model: rest.model_sigma_heading,
        heading_sigma: rest.heading.map(|h| q(h.sigma, rest.model_sigma_heading)),
    }
}

/// The fitted trajectory of vehicle `i` with model `m` at state `s`.
fn simulate(
    problem: &Problem,
    s: &State,
    i: usize,
    m: &RestModel,
    meas: &MeasuredRest,
) -> Result<SimulatedRest, String> {
    let o = problem.outcome(s);
    let v = o.after[i].motion.velocity;
    let w = o.after[i].rates[2]
        .ok_or_else(|| "the model predicts no post-impact yaw rate for it".to_string())?;
    let (body, h) = (&s.bodies[i], s.headings[i]);
    let start = m.start_position(body, h);
    let t = m
        .simulate_with(
            body,
            start,
            h,
            [v.x, v.y, w],
            s.road_friction,
            &draw_options(),
        )
        .map_err(|e| format!("its trajectory could not be simulated: {e}"))?;
    // The run is in road-plane coordinates; what is drawn and compared is
    // in the survey's (`docs/trajectory.md`, "Road", (T16)).
    let survey = |x: f64, y: f64| m.road.to_survey([x, y]);
    let [rx, ry] = survey(t.rest.x, t.rest.y);
    let rest = [rx, ry, t.rest.heading];
    Ok(SimulatedRest {
        start: survey(start[0], start[1]),
        start_heading: h,
        velocity: [v.x, v.y],
        yaw_rate: w,
        road_friction: s.road_friction,
        path: t
            .path
            .iter()
            .map(|p| {
                let [x, y] = survey(p.x, p.y);
                PathPoint {
                    t: p.t,
                    x,
                    y,
                    heading: p.heading,
                }
            })
            .collect(),
        rest,
        time: t.time,
        stopped: t.stopped,
        position_residual: (rest[0] - meas.x).hypot(rest[1] - meas.y),
        heading_residual: meas.heading.map(|m| wrap(rest[2] - m)),
    })
}

/// Every vehicle of `case` with a measured rest pose, with its trajectory
/// at state `s` where the fit has a trajectory model for it.
pub fn at_answer(case: &Case, problem: &Problem, s: &State) -> Vec<RestTrajectory> {
    case.vehicles
        .iter()
        .enumerate()
        .filter_map(|(i, v)| {
            let rest = v.rest.as_ref()?;
            let meas = measured(rest);
            let (simulated, note) = match &problem.rest_models[i] {
                None => (
                    None,
                    Some(
                        problem
                            .unused
                            .iter()
                            .find(|u| u.key.contains(&format!("vehicles[{i}].rest")))
                            .map_or_else(
                                || "its rest pose is not used by the fit".to_string(),
                                |u| format!("its rest pose is not used by the fit: {}", u.reason),
                            ),
                    ),
                ),
                Some(m) => match simulate(problem, s, i, m, &meas) {
                    Ok(t) if t.stopped => (Some(t), None),
                    Ok(t) => (
                        Some(t),
                        Some(format!(
                            "its simulated trajectory has not stopped after {} s at the answer: no rest pose to draw",
                            super::rest::FIT_MAX_TIME
                        )),
                    ),
                    Err(why) => (None, Some(why)),
                },
            };
            Some(RestTrajectory {
                vehicle: i,
                label: v.label.clone(),
                measured: meas,
                simulated,
                note,
            })
        })
        .collect()
}
