//! Machine output (`docs/output.md`): SI units, angles in degrees in keys
//! ending `_deg`. Non-finite numbers (θ of a central impact) are written as null.

use serde::Serialize;
use serde_json::{Value, json};

use crate::estimation::montecarlo::{COLUMNS, MonteCarlo};
use crate::estimation::problem::ParamKind;
use crate::estimation::profile::{DELTA_CHI2_95, Profile, Target};
use crate::estimation::result::{Estimate, Interval, Reconstruction};
use crate::estimation::sensitivity::SensitivityTable;
use crate::forward::ImpulseSource;
use crate::physics::Collision;
use crate::units;

fn interval(i: &Interval, scale: f64) -> Value {
    json!([finite(i.lo * scale), finite(i.hi * scale)])
}

/// `{ "value", "sigma", "ci95", "ci_method", "intervals", … }`, optionally
/// scaled (radians → degrees).
fn est(e: &Estimate, scale: f64) -> Value {
    let ci = e.ci95();
    let mut intervals = serde_json::Map::new();
    for i in &e.intervals {
        intervals.insert(i.method.name().into(), interval(i, scale));
    }
    json!({
        "value": finite(e.value * scale),
        "sigma": e.sigma.map(|s| s * scale).and_then(finite),
        "estimated": e.estimated,
        "at_bound": e.at_bound,
        "ci95": ci.map(|i| interval(i, scale)),
        "ci_method": ci.map(|i| i.method.name()),
        "ci_open_ends": ci.map(|i| [i.open.0, i.open.1]),
        "ci_through_infinity": ci.map(|i| i.through_infinity),
        "intervals": intervals,
    })
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

fn heading(e: &Estimate) -> Value {
    let mut v = est(e, units::deg(1.0));
    let value = units::normalize_deg(units::deg(e.value));
    // Intervals move with the normalised value, so they stay around it.
    let shift = value - units::deg(e.value);
    if shift != 0.0 {
        let moved = |x: &Value| {
            json!(x.as_array().map(|a| {
                a.iter()
                    .map(|y| y.as_f64().map(|y| y + shift))
                    .collect::<Vec<_>>()
            }))
        };
        v["ci95"] = moved(&v["ci95"]);
        if let Some(map) = v["intervals"].as_object_mut() {
            for x in map.values_mut() {
                *x = moved(x);
            }
        }
    }
    v["value"] = json!(value);
    v
}

fn sensitivity(t: &SensitivityTable) -> Value {
    json!({
        "estimates": t.estimates,
        "inputs": t.rows.iter().map(|r| json!({
            "key": r.key,
            "input": r.label,
            "value": finite(r.value),
            "derivatives": r.derivatives.iter().map(|d| finite(*d)).collect::<Vec<_>>(),
            "elasticities": r.elasticities.iter().map(|e| e.and_then(finite)).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
    })
}

fn monte_carlo(mc: &MonteCarlo) -> Value {
    let mut pct = serde_json::Map::new();
    for (c, q) in COLUMNS.iter().zip(&mc.percentiles) {
        if let Some(q) = q {
            let f = if c.ends_with("_deg") {
                units::deg(1.0)
            } else {
                1.0
            };
            pct.insert(
                (*c).into(),
                json!({ "p2_5": q.p2_5 * f, "p50": q.p50 * f, "p97_5": q.p97_5 * f }),
            );
        }
    }
    json!({
        "samples": mc.n,
        "seed": mc.seed,
        "failed": mc.failed,
        "speed_correlation": mc.speed_correlation,
        "percentiles": pct,
    })
}

fn profile(p: &Profile, problem_names: &dyn Fn(&Target) -> String) -> Value {
    let f = match p.target {
        Target::Param(k) => k.display_unit().0,
        Target::Theta => 1.0,
    };
    json!({
        "parameter": problem_names(&p.target),
        "unit_factor_to_display": f,
        "curve": p.curve.iter().map(|(v, d)| json!([finite(*v), finite(*d)])).collect::<Vec<_>>(),
        "delta_chi2_95": DELTA_CHI2_95,
        "interval": p.interval.map(|(lo, hi)| json!([finite(lo), finite(hi)])),
        "open_ends": [p.open.0, p.open.1],
        "through_infinity": p.through_infinity,
    })
}

#[derive(Serialize)]
struct Solver {
    evaluations: usize,
    qp_solves: usize,
    local_runs: usize,
    iterations: u64,
}

/// The version of the `reconstruct --json` document, its `schema_version`
/// key: raised when a key is removed or changes meaning (new keys may be
/// added within a version).
pub const SCHEMA_VERSION: u32 = 1;

/// The JSON document of a reconstruction.
pub fn reconstruction(r: &Reconstruction) -> Value {
    let mut doc = reconstruction_keys(r);
    // Planar model only (`docs/output.md`): Brach's coefficients at the
    // impact centre, so the other models' key sets stay as they were.
    if r.model == "planar"
        && let Value::Object(m) = &mut doc
    {
        let c = r.planar.as_ref();
        m.insert(
            "planar".into(),
            json!({
                "restitution": c.map(|c| c.restitution),
                "impulse_ratio": c.map(|c| c.impulse_ratio),
                "critical_ratio": c.and_then(|c| c.critical_ratio),
                "impulse_ratio_of_critical": c.and_then(|c| c.ratio_of_critical),
            }),
        );
    }
    // Lines of action fitted from the rotations (`docs/output.md`), only
    // where a vehicle without a contact point has them.
    if !r.lines_of_action.is_empty()
        && let Value::Object(m) = &mut doc
    {
        m.insert(
            "lines_of_action".into(),
            r.lines_of_action
                .iter()
                .map(|l| {
                    json!({
                        "vehicle": l.vehicle + 1,
                        "label": l.label,
                        "form": l.form,
                        "plan_offset": est(&l.plan_offset, 1.0),
                        "foot": l.foot.as_ref().map(|f| f.iter().map(|e| est(e, 1.0)).collect::<Vec<_>>()),
                        "direction_body": [l.direction_body.x, l.direction_body.y, l.direction_body.z],
                        "region": l.region,
                    })
                })
                .collect::<Vec<_>>()
                .into(),
        );
    }
    doc
}

fn reconstruction_keys(r: &Reconstruction) -> Value {
    let c = &r.counters;
    json!({
        "schema_version": SCHEMA_VERSION,
        "name": r.name,
        "model": r.model,
        "ratio": r.ratio,
        "status": r.status.name(),
        "status_detail": r.status_detail,
        "trustworthy": r.status.trustworthy(),
        "vehicles": r.vehicles.iter().map(|v| json!({
            "label": v.label,
            "kind": if v.fixed { "fixed" } else { "vehicle" },
            "speed": est(&v.speed, 1.0),
            "heading_deg": heading(&v.heading),
            "delta_v": v.delta_v,
            "pdof_deg": v.pdof_deg,
            "impulse_received": {
                "n": v.impulse_received.x, "t": v.impulse_received.y, "b": v.impulse_received.z,
            },
        })).collect::<Vec<_>>(),
        "momentum_imbalance": r.momentum_imbalance,
        "active_constraints": r.active_constraints,
        "impulse": {
            "n": r.impulse.x, "t": r.impulse.y, "b": r.impulse.z,
            "magnitude": r.magnitude.value,
            "magnitude_sigma": r.magnitude.sigma,
        },
        "theta": est(&r.theta, 1.0),
        "theta_b": est(&r.theta_b, 1.0),
        "impulse_azimuth_deg": est(&r.azimuth, units::deg(1.0)),
        "impulse_elevation_deg": est(&r.elevation, units::deg(1.0)),
        "normal_deg": units::normalize_deg(units::deg(r.normal_heading)),
        "chi2": r.chi2,
        "dof": r.dof,
        "p_value": r.p_value,
        // Angles in degrees (unit "deg"), everything else SI; the unit per row.
        "residuals": r.residuals.iter().map(|x| {
            let (f, unit) = if x.unit == "rad" { (units::deg(1.0), "deg") } else { (1.0, x.unit) };
            json!({
                "measurement": x.measurement,
                "key": x.key,
                "measured": x.measured * f,
                "predicted": x.predicted * f,
                "sigma": x.sigma * f,
                "unit": unit,
                "normalized": x.normalized,
            })
        }).collect::<Vec<_>>(),
        "unused": r.unused.iter().map(|u| json!({
            "measurement": u.label, "key": u.key, "measured": u.value, "reason": u.reason,
        })).collect::<Vec<_>>(),
        "identifiability": {
            "singular_value_ratio": r.singular_ratio,
            "undetermined": r.undetermined,
            "nuisance": r.nuisance,
            "would_pin": r.pins,
        },
        "sensitivity": r.sensitivity.as_ref().map(sensitivity),
        "monte_carlo": r.monte_carlo.as_ref().map(monte_carlo),
        "profiles": r.profiles.iter().map(|p| profile(p, &|t| match t {
            Target::Theta => "theta".to_string(),
            Target::Param(ParamKind::Speed(i)) => format!("speed_{}", i + 1),
            Target::Param(k) => format!("{k:?}"),
        })).collect::<Vec<_>>(),
        "energy_dissipated": r.energy_dissipated,
        "restitution": r.restitution,
        // docs/evidence.md: the run-out read by its formulas alone (SI).
        "run_outs": r.run_outs.iter().map(|x| json!({
            "vehicle": x.vehicle + 1,
            "label": x.label,
            "deceleration": x.deceleration.value,
            "deceleration_sigma": x.deceleration.sigma,
            "speed": x.speed.value,
            "speed_sigma": x.speed.sigma,
            "yaw_rate": x.yaw_rate.map(|w| w.value),
            "yaw_rate_sigma": x.yaw_rate.map(|w| w.sigma),
            "fitted_speed": x.fitted_speed,
            "fitted_yaw_rate": x.fitted_yaw_rate,
        })).collect::<Vec<_>>(),
        "warnings": r.warnings,
        "truth": r.truth_speeds.map(|s| json!({ "speeds": s })),
        "solver": Solver {
            evaluations: c.evaluations,
            qp_solves: c.qp_solves,
            local_runs: c.local_runs,
            iterations: c.iterations,
        },
    })
}

/// The JSON document of a forward collision.
pub fn forward(name: &str, collision: &Collision, source: ImpulseSource) -> Value {
    let s = collision.impulse;
    let g = collision.impulse_ground();
    let (p0, p1) = collision.momentum();
    let outcomes = collision.outcomes();
    json!({
        "name": name,
        "model": "rigid3d",
        "impulse_source": match source {
            ImpulseSource::Vector => "impulse_vector",
            ImpulseSource::Ratios => "ratios",
            ImpulseSource::ImpactLaw => "impact law",
            ImpulseSource::PlanarLaw => "planar law",
        },
        "normal_deg": units::normalize_deg(units::deg(collision.frame.normal_heading)),
        "impulse": { "n": s.ntb.x, "t": s.ntb.y, "b": s.ntb.z, "magnitude": s.magnitude() },
        "impulse_ground": [g.x, g.y, g.z],
        "theta": finite(s.theta()),
        "theta_b": finite(s.theta_b()),
        "vehicles": outcomes.iter().zip(&collision.before).map(|(o, b)| json!({
            "heading_deg": units::normalize_deg(units::deg(b.heading)),
            "speed_before": b.velocity.norm(),
            "velocity_after_body": o.after.velocity_body().as_slice(),
            "velocity_after_ground": o.after.velocity.as_slice(),
            "angular_velocity_after": o.after.angular_velocity.map(|w| w.as_slice().to_vec()),
            "delta_v": o.delta_v,
            "pdof_deg": o.pdof_deg,
            "kinetic_energy_before": o.energy_before,
            "kinetic_energy_after": o.energy_after,
        })).collect::<Vec<_>>(),
        "momentum_before": p0.as_slice(),
        "momentum_after": p1.as_slice(),
        "energy_dissipated": collision.energy_dissipated(),
        "restitution": collision.restitution(),
    })
}
