//! Machine output (`docs/output.md`): SI units, angles in degrees in keys
//! ending `_deg`. Non-finite numbers (θ of a central impact) are written as null.
//!
//! Each document is a set of `Serialize` structs built from the result and
//! written as they stand. Their members are declared in alphabetical order:
//! the documents' key order since version 1 (when they were assembled as
//! `serde_json` maps, which sort their keys), kept so that the text of an
//! output compares line by line across versions. Maps keyed by a name
//! (`intervals`, `percentiles`) are `BTreeMap`s for the same reason.

use std::collections::BTreeMap;

use serde::Serialize;
use serde_json::Value;

use crate::estimation::montecarlo::{COLUMNS, MonteCarlo};
use crate::estimation::problem::ParamKind;
use crate::estimation::profile::{DELTA_CHI2_95, Profile, Target};
use crate::estimation::rest_path::RestTrajectory;
use crate::estimation::result::{
    Estimate, Interval, LineOfActionEstimate, Reconstruction, Residual, RunoutReading,
    VehicleEstimate,
};
use crate::estimation::sensitivity::{SensitivityRow, SensitivityTable};
use crate::forward::ImpulseSource;
use crate::physics::{Collision, Motion, VehicleOutcome};
use crate::units;

/// The version of precrash's JSON documents (`reconstruct --json`,
/// `forward --json`, `validate --json` and `fit-theta --json`), their
/// `schema_version` key: raised when a key is removed or changes meaning
/// in any of them (new keys may be added within a version).
pub const SCHEMA_VERSION: u32 = 1;

/// The `reconstruct --json` document of `r`, as a JSON value.
pub fn reconstruction(r: &Reconstruction) -> Value {
    serde_json::to_value(ReconstructionDoc::of(r)).expect("a document of numbers and strings")
}

/// The `reconstruct --json` document of `r`, as the command prints it
/// (indented, with a final newline).
pub fn reconstruction_text(r: &Reconstruction) -> String {
    pretty(&ReconstructionDoc::of(r))
}

/// The `forward --json` document, as a JSON value.
pub fn forward(name: &str, collision: &Collision, source: ImpulseSource) -> Value {
    serde_json::to_value(ForwardDoc::of(name, collision, source))
        .expect("a document of numbers and strings")
}

/// The `forward --json` document, as the command prints it (indented,
/// with a final newline).
pub fn forward_text(name: &str, collision: &Collision, source: ImpulseSource) -> String {
    pretty(&ForwardDoc::of(name, collision, source))
}

fn pretty(doc: &impl Serialize) -> String {
    // Plain structs of numbers, strings and string-keyed maps: serde_json
    // has no error to give for them (a non-finite float is written null).
    serde_json::to_string_pretty(doc).expect("a document of numbers and strings") + "\n"
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// `[lo, hi]` of an interval, scaled; an end that is not finite is null.
type Ends = [Option<f64>; 2];

fn ends(i: &Interval, scale: f64) -> Ends {
    [finite(i.lo * scale), finite(i.hi * scale)]
}

/// An [`Estimate`]: `{ value, sigma, ci95, ci_method, intervals, … }`,
/// optionally scaled (radians → degrees).
#[derive(Serialize)]
struct EstimateDoc {
    at_bound: bool,
    ci95: Option<Ends>,
    ci_method: Option<&'static str>,
    ci_open_ends: Option<[bool; 2]>,
    ci_through_infinity: Option<bool>,
    estimated: bool,
    intervals: BTreeMap<&'static str, Ends>,
    sigma: Option<f64>,
    value: Option<f64>,
}

impl EstimateDoc {
    fn of(e: &Estimate, scale: f64) -> Self {
        let ci = e.ci95();
        Self {
            at_bound: e.at_bound,
            ci95: ci.map(|i| ends(i, scale)),
            ci_method: ci.map(|i| i.method.name()),
            ci_open_ends: ci.map(|i| [i.open.0, i.open.1]),
            ci_through_infinity: ci.map(|i| i.through_infinity),
            estimated: e.estimated,
            intervals: e
                .intervals
                .iter()
                .map(|i| (i.method.name(), ends(i, scale)))
                .collect(),
            sigma: e.sigma.map(|s| s * scale).and_then(finite),
            value: finite(e.value * scale),
        }
    }

    /// A heading in degrees, its value normalised to (−180, 180]; the
    /// intervals move with it, so they stay around it.
    fn heading(e: &Estimate) -> Self {
        let mut doc = Self::of(e, units::deg(1.0));
        let value = units::normalize_deg(units::deg(e.value));
        let shift = value - units::deg(e.value);
        if shift != 0.0 {
            let moved = |x: &mut Ends| {
                for y in x.iter_mut() {
                    *y = y.map(|y| y + shift);
                }
            };
            doc.ci95.iter_mut().for_each(moved);
            doc.intervals.values_mut().for_each(moved);
        }
        doc.value = finite(value);
        doc
    }
}

/// `{ n, t, b }` of a vector in the collision frame.
#[derive(Serialize)]
struct Ntb {
    b: f64,
    n: f64,
    t: f64,
}

impl Ntb {
    fn of(v: &nalgebra::Vector3<f64>) -> Self {
        Self {
            b: v.z,
            n: v.x,
            t: v.y,
        }
    }
}

/// The `reconstruct --json` document (`docs/output.md`).
#[derive(Serialize)]
struct ReconstructionDoc<'a> {
    active_constraints: &'a [String],
    chi2: f64,
    dof: i64,
    energy_dissipated: Option<f64>,
    identifiability: Identifiability<'a>,
    impulse: ImpulseDoc,
    impulse_azimuth_deg: EstimateDoc,
    impulse_elevation_deg: EstimateDoc,
    /// Only where a vehicle without a contact point has its line of action
    /// fitted from its rotations.
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    lines_of_action: Vec<LineOfActionDoc<'a>>,
    model: &'a str,
    momentum_imbalance: f64,
    monte_carlo: Option<MonteCarloDoc>,
    name: &'a str,
    normal_deg: f64,
    p_value: Option<f64>,
    /// The planar model only: Brach's coefficients at the impact centre, so
    /// the other models' key sets stay as they were.
    #[serde(skip_serializing_if = "Option::is_none")]
    planar: Option<PlanarDoc>,
    profiles: Vec<ProfileDoc>,
    ratio: Option<&'a str>,
    residuals: Vec<ResidualDoc<'a>>,
    /// Only where a vehicle has a measured rest pose, so the other cases'
    /// key sets stay as they were.
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    rest_trajectories: Vec<RestTrajectoryDoc<'a>>,
    restitution: Option<f64>,
    run_outs: Vec<RunOutDoc<'a>>,
    schema_version: u32,
    sensitivity: Option<SensitivityDoc<'a>>,
    solver: Solver,
    status: &'static str,
    status_detail: &'a str,
    theta: EstimateDoc,
    theta_b: EstimateDoc,
    trustworthy: bool,
    truth: Option<TruthDoc>,
    unused: Vec<UnusedDoc<'a>>,
    vehicles: Vec<VehicleDoc<'a>>,
    warnings: &'a [String],
}

impl<'a> ReconstructionDoc<'a> {
    fn of(r: &'a Reconstruction) -> Self {
        let c = &r.counters;
        Self {
            active_constraints: &r.active_constraints,
            chi2: r.chi2,
            dof: r.dof,
            energy_dissipated: r.energy_dissipated,
            identifiability: Identifiability {
                nuisance: &r.nuisance,
                singular_value_ratio: r.singular_ratio,
                undetermined: r.undetermined.as_deref(),
                would_pin: &r.pins,
            },
            impulse: ImpulseDoc {
                b: r.impulse.z,
                magnitude: r.magnitude.value,
                magnitude_sigma: r.magnitude.sigma,
                n: r.impulse.x,
                t: r.impulse.y,
            },
            impulse_azimuth_deg: EstimateDoc::of(&r.azimuth, units::deg(1.0)),
            impulse_elevation_deg: EstimateDoc::of(&r.elevation, units::deg(1.0)),
            lines_of_action: r.lines_of_action.iter().map(LineOfActionDoc::of).collect(),
            model: r.model,
            momentum_imbalance: r.momentum_imbalance,
            monte_carlo: r.monte_carlo.as_ref().map(MonteCarloDoc::of),
            name: &r.name,
            normal_deg: units::normalize_deg(units::deg(r.normal_heading)),
            p_value: r.p_value,
            planar: (r.model == "planar").then(|| {
                let c = r.planar.as_ref();
                PlanarDoc {
                    critical_ratio: c.and_then(|c| c.critical_ratio),
                    impulse_ratio: c.map(|c| c.impulse_ratio),
                    impulse_ratio_of_critical: c.and_then(|c| c.ratio_of_critical),
                    restitution: c.map(|c| c.restitution),
                }
            }),
            profiles: r.profiles.iter().map(ProfileDoc::of).collect(),
            ratio: r.ratio,
            residuals: r.residuals.iter().map(ResidualDoc::of).collect(),
            rest_trajectories: r
                .rest_trajectories
                .iter()
                .map(RestTrajectoryDoc::of)
                .collect(),
            restitution: r.restitution,
            run_outs: r.run_outs.iter().map(RunOutDoc::of).collect(),
            schema_version: SCHEMA_VERSION,
            sensitivity: r.sensitivity.as_ref().map(SensitivityDoc::of),
            solver: Solver {
                evaluations: c.evaluations,
                iterations: c.iterations,
                local_runs: c.local_runs,
                qp_solves: c.qp_solves,
            },
            status: r.status.name(),
            status_detail: &r.status_detail,
            theta: EstimateDoc::of(&r.theta, 1.0),
            theta_b: EstimateDoc::of(&r.theta_b, 1.0),
            trustworthy: r.status.trustworthy(),
            truth: r.truth_speeds.map(|speeds| TruthDoc { speeds }),
            unused: r
                .unused
                .iter()
                .map(|u| UnusedDoc {
                    key: &u.key,
                    measured: u.value,
                    measurement: &u.label,
                    reason: &u.reason,
                })
                .collect(),
            vehicles: r.vehicles.iter().map(VehicleDoc::of).collect(),
            warnings: &r.warnings,
        }
    }
}

#[derive(Serialize)]
struct VehicleDoc<'a> {
    delta_v: f64,
    heading_deg: EstimateDoc,
    impulse_received: Ntb,
    kind: &'static str,
    label: &'a str,
    pdof_deg: f64,
    speed: EstimateDoc,
}

impl<'a> VehicleDoc<'a> {
    fn of(v: &'a VehicleEstimate) -> Self {
        Self {
            delta_v: v.delta_v,
            heading_deg: EstimateDoc::heading(&v.heading),
            impulse_received: Ntb::of(&v.impulse_received),
            kind: if v.fixed { "fixed" } else { "vehicle" },
            label: &v.label,
            pdof_deg: v.pdof_deg,
            speed: EstimateDoc::of(&v.speed, 1.0),
        }
    }
}

#[derive(Serialize)]
struct ImpulseDoc {
    b: f64,
    magnitude: f64,
    magnitude_sigma: Option<f64>,
    n: f64,
    t: f64,
}

#[derive(Serialize)]
struct Identifiability<'a> {
    nuisance: &'a [String],
    singular_value_ratio: f64,
    undetermined: Option<&'a str>,
    would_pin: &'a [String],
}

/// A residual: angles in degrees (unit "deg"), everything else SI, the unit per row.
#[derive(Serialize)]
struct ResidualDoc<'a> {
    key: &'a str,
    measured: f64,
    measurement: &'a str,
    normalized: f64,
    predicted: f64,
    sigma: f64,
    unit: &'static str,
}

impl<'a> ResidualDoc<'a> {
    fn of(x: &'a Residual) -> Self {
        let (f, unit) = if x.unit == "rad" {
            (units::deg(1.0), "deg")
        } else {
            (1.0, x.unit)
        };
        Self {
            key: &x.key,
            measured: x.measured * f,
            measurement: &x.measurement,
            normalized: x.normalized,
            predicted: x.predicted * f,
            sigma: x.sigma * f,
            unit,
        }
    }
}

#[derive(Serialize)]
struct UnusedDoc<'a> {
    key: &'a str,
    measured: f64,
    measurement: &'a str,
    reason: &'a str,
}

#[derive(Serialize)]
struct SensitivityDoc<'a> {
    estimates: &'a [String],
    inputs: Vec<SensitivityInput<'a>>,
}

impl<'a> SensitivityDoc<'a> {
    fn of(t: &'a SensitivityTable) -> Self {
        Self {
            estimates: &t.estimates,
            inputs: t.rows.iter().map(SensitivityInput::of).collect(),
        }
    }
}

#[derive(Serialize)]
struct SensitivityInput<'a> {
    derivatives: Vec<Option<f64>>,
    elasticities: Vec<Option<f64>>,
    input: &'a str,
    key: &'a str,
    value: Option<f64>,
}

impl<'a> SensitivityInput<'a> {
    fn of(r: &'a SensitivityRow) -> Self {
        Self {
            derivatives: r.derivatives.iter().map(|d| finite(*d)).collect(),
            elasticities: r.elasticities.iter().map(|e| e.and_then(finite)).collect(),
            input: &r.label,
            key: &r.key,
            value: finite(r.value),
        }
    }
}

#[derive(Serialize)]
struct MonteCarloDoc {
    failed: usize,
    percentiles: BTreeMap<&'static str, PercentilesDoc>,
    samples: usize,
    seed: u64,
    speed_correlation: Option<f64>,
}

#[derive(Serialize)]
struct PercentilesDoc {
    p2_5: f64,
    p50: f64,
    p97_5: f64,
}

impl MonteCarloDoc {
    fn of(mc: &MonteCarlo) -> Self {
        let percentiles = COLUMNS
            .iter()
            .zip(&mc.percentiles)
            .filter_map(|(c, q)| {
                let q = q.as_ref()?;
                let f = if c.ends_with("_deg") {
                    units::deg(1.0)
                } else {
                    1.0
                };
                Some((
                    *c,
                    PercentilesDoc {
                        p2_5: q.p2_5 * f,
                        p50: q.p50 * f,
                        p97_5: q.p97_5 * f,
                    },
                ))
            })
            .collect();
        Self {
            failed: mc.failed,
            percentiles,
            samples: mc.n,
            seed: mc.seed,
            speed_correlation: mc.speed_correlation,
        }
    }
}

#[derive(Serialize)]
struct ProfileDoc {
    curve: Vec<[Option<f64>; 2]>,
    delta_chi2_95: f64,
    interval: Option<[Option<f64>; 2]>,
    open_ends: [bool; 2],
    parameter: String,
    through_infinity: bool,
    unit_factor_to_display: f64,
}

impl ProfileDoc {
    fn of(p: &Profile) -> Self {
        Self {
            curve: p
                .curve
                .iter()
                .map(|(v, d)| [finite(*v), finite(*d)])
                .collect(),
            delta_chi2_95: DELTA_CHI2_95,
            interval: p.interval.map(|(lo, hi)| [finite(lo), finite(hi)]),
            open_ends: [p.open.0, p.open.1],
            parameter: match p.target {
                Target::Theta => "theta".to_string(),
                Target::Param(ParamKind::Speed(i)) => format!("speed_{}", i + 1),
                Target::Param(k) => format!("{k:?}"),
            },
            through_infinity: p.through_infinity,
            unit_factor_to_display: match p.target {
                Target::Param(k) => k.display_unit().0,
                Target::Theta => 1.0,
            },
        }
    }
}

/// The run-out read by its formulas alone (SI; `docs/evidence.md`).
#[derive(Serialize)]
struct RunOutDoc<'a> {
    deceleration: f64,
    deceleration_sigma: f64,
    fitted_speed: f64,
    fitted_yaw_rate: Option<f64>,
    label: &'a str,
    speed: f64,
    speed_sigma: f64,
    vehicle: usize,
    yaw_rate: Option<f64>,
    yaw_rate_sigma: Option<f64>,
}

impl<'a> RunOutDoc<'a> {
    fn of(x: &'a RunoutReading) -> Self {
        Self {
            deceleration: x.deceleration.value,
            deceleration_sigma: x.deceleration.sigma,
            fitted_speed: x.fitted_speed,
            fitted_yaw_rate: x.fitted_yaw_rate,
            label: &x.label,
            speed: x.speed.value,
            speed_sigma: x.speed.sigma,
            vehicle: x.vehicle + 1,
            yaw_rate: x.yaw_rate.map(|w| w.value),
            yaw_rate_sigma: x.yaw_rate.map(|w| w.sigma),
        }
    }
}

/// A vehicle's measured rest pose and its trajectory at the answer
/// (`docs/output.md`, `rest_trajectories`): SI, angles in degrees.
#[derive(Serialize)]
struct RestTrajectoryDoc<'a> {
    label: &'a str,
    measured: MeasuredRestDoc,
    note: Option<&'a str>,
    simulated: Option<SimulatedRestDoc>,
    vehicle: usize,
}

#[derive(Serialize)]
struct MeasuredRestDoc {
    heading_deg: Option<f64>,
    heading_sigma_deg: Option<f64>,
    heading_sigma_model_deg: f64,
    heading_sigma_survey_deg: Option<f64>,
    sigma: [f64; 2],
    sigma_model: f64,
    sigma_survey: [f64; 2],
    x: f64,
    y: f64,
}

#[derive(Serialize)]
struct PathPointDoc {
    heading_deg: f64,
    t: f64,
    x: f64,
    y: f64,
}

#[derive(Serialize)]
struct SimulatedRestDoc {
    heading_residual_deg: Option<f64>,
    path: Vec<PathPointDoc>,
    position_residual: f64,
    rest: PathPointDoc,
    road_friction: f64,
    start: PathPointDoc,
    stopped: bool,
    velocity: [f64; 2],
    yaw_rate: f64,
}

impl<'a> RestTrajectoryDoc<'a> {
    fn of(x: &'a RestTrajectory) -> Self {
        let deg = units::deg;
        let m = &x.measured;
        Self {
            label: &x.label,
            measured: MeasuredRestDoc {
                heading_deg: m.heading.map(|h| units::normalize_deg(deg(h))),
                heading_sigma_deg: m.heading_sigma.map(deg),
                heading_sigma_model_deg: deg(m.heading_sigma_model),
                heading_sigma_survey_deg: m.heading_sigma_survey.map(deg),
                sigma: m.sigma,
                sigma_model: m.sigma_model,
                sigma_survey: m.sigma_survey,
                x: m.x,
                y: m.y,
            },
            note: x.note.as_deref(),
            simulated: x.simulated.as_ref().map(|s| SimulatedRestDoc {
                heading_residual_deg: s.heading_residual.map(deg),
                path: s
                    .path
                    .iter()
                    .map(|p| PathPointDoc {
                        heading_deg: deg(p.heading),
                        t: p.t,
                        x: p.x,
                        y: p.y,
                    })
                    .collect(),
                position_residual: s.position_residual,
                rest: PathPointDoc {
                    heading_deg: deg(s.rest[2]),
                    t: s.time,
                    x: s.rest[0],
                    y: s.rest[1],
                },
                road_friction: s.road_friction,
                start: PathPointDoc {
                    heading_deg: deg(s.start_heading),
                    t: 0.0,
                    x: s.start[0],
                    y: s.start[1],
                },
                stopped: s.stopped,
                velocity: s.velocity,
                yaw_rate: s.yaw_rate,
            }),
            vehicle: x.vehicle + 1,
        }
    }
}

/// A line of action fitted from the rotations (`docs/output.md`).
#[derive(Serialize)]
struct LineOfActionDoc<'a> {
    direction_body: [f64; 3],
    foot: Option<Vec<EstimateDoc>>,
    form: &'static str,
    label: &'a str,
    plan_offset: EstimateDoc,
    region: Option<&'a str>,
    vehicle: usize,
}

impl<'a> LineOfActionDoc<'a> {
    fn of(l: &'a LineOfActionEstimate) -> Self {
        let d = &l.direction_body;
        Self {
            direction_body: [d.x, d.y, d.z],
            foot: l
                .foot
                .as_ref()
                .map(|f| f.iter().map(|e| EstimateDoc::of(e, 1.0)).collect()),
            form: l.form,
            label: &l.label,
            plan_offset: EstimateDoc::of(&l.plan_offset, 1.0),
            region: l.region.as_deref(),
            vehicle: l.vehicle + 1,
        }
    }
}

/// Brach's coefficients of the estimate at the impact centre (planar model).
#[derive(Serialize)]
struct PlanarDoc {
    critical_ratio: Option<f64>,
    impulse_ratio: Option<f64>,
    impulse_ratio_of_critical: Option<f64>,
    restitution: Option<f64>,
}

#[derive(Serialize)]
struct TruthDoc {
    speeds: [f64; 2],
}

#[derive(Serialize)]
struct Solver {
    evaluations: usize,
    iterations: u64,
    local_runs: usize,
    qp_solves: usize,
}

/// The `forward --json` document (`docs/output.md`).
#[derive(Serialize)]
struct ForwardDoc<'a> {
    energy_dissipated: Option<f64>,
    impulse: ForwardImpulse,
    impulse_ground: [f64; 3],
    impulse_source: &'static str,
    model: &'static str,
    momentum_after: [f64; 3],
    momentum_before: [f64; 3],
    name: &'a str,
    normal_deg: f64,
    restitution: Option<f64>,
    schema_version: u32,
    theta: Option<f64>,
    theta_b: Option<f64>,
    vehicles: Vec<ForwardVehicle>,
}

#[derive(Serialize)]
struct ForwardImpulse {
    b: f64,
    magnitude: f64,
    n: f64,
    t: f64,
}

#[derive(Serialize)]
struct ForwardVehicle {
    angular_velocity_after: Option<[f64; 3]>,
    delta_v: f64,
    heading_deg: f64,
    kinetic_energy_after: Option<f64>,
    kinetic_energy_before: Option<f64>,
    pdof_deg: f64,
    speed_before: f64,
    velocity_after_body: [f64; 3],
    velocity_after_ground: [f64; 3],
}

fn xyz(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl<'a> ForwardDoc<'a> {
    fn of(name: &'a str, collision: &Collision, source: ImpulseSource) -> Self {
        let s = collision.impulse;
        let (p0, p1) = collision.momentum();
        let vehicle = |(o, b): (&VehicleOutcome, &Motion)| ForwardVehicle {
            angular_velocity_after: o.after.angular_velocity.as_ref().map(xyz),
            delta_v: o.delta_v,
            heading_deg: units::normalize_deg(units::deg(b.heading)),
            kinetic_energy_after: o.energy_after,
            kinetic_energy_before: o.energy_before,
            pdof_deg: o.pdof_deg,
            speed_before: b.velocity.norm(),
            velocity_after_body: xyz(&o.after.velocity_body()),
            velocity_after_ground: xyz(&o.after.velocity),
        };
        Self {
            energy_dissipated: collision.energy_dissipated(),
            impulse: ForwardImpulse {
                b: s.ntb.z,
                magnitude: s.magnitude(),
                n: s.ntb.x,
                t: s.ntb.y,
            },
            impulse_ground: xyz(&collision.impulse_ground()),
            impulse_source: match source {
                ImpulseSource::Vector => "impulse_vector",
                ImpulseSource::Ratios => "ratios",
                ImpulseSource::ImpactLaw => "impact law",
                ImpulseSource::PlanarLaw => "planar law",
            },
            model: "rigid3d",
            momentum_after: xyz(&p1),
            momentum_before: xyz(&p0),
            name,
            normal_deg: units::normalize_deg(units::deg(collision.frame.normal_heading())),
            restitution: collision.restitution(),
            schema_version: SCHEMA_VERSION,
            theta: finite(s.theta()),
            theta_b: finite(s.theta_b()),
            vehicles: collision
                .outcomes()
                .iter()
                .zip(&collision.before)
                .map(vehicle)
                .collect(),
        }
    }
}
