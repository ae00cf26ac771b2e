//! The forward job: from a case with a known pre-impact state and an impulse
//! (given as a vector, as θ, θ_b and |S|, or by an impact law) to the
//! post-impact state and its derived quantities.

use crate::case::{Case, CaseError, ImpulseMagnitude, ModelKind, Restitution};
use crate::physics::impulse::Impulse;
use crate::physics::restitution::impulse_for_restitution;
use crate::physics::{Collision, CollisionFrame, Motion};

/// How the case specified the impulse.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ImpulseSource {
    /// `[impact] impulse_vector`.
    Vector,
    /// `[impact] theta`, `theta_b` and `impulse`.
    Ratios,
    /// `[impact] restitution`, `theta` and `theta_b` with contact points.
    ImpactLaw,
    /// `model = "planar"`: `[impact] restitution` and
    /// `impulse_ratio_of_critical`, Brach's law (`docs/planar.md`, (P6)–(P8)).
    PlanarLaw,
}

/// The collision a forward case describes.
pub fn collision(case: &Case) -> Result<(Collision, ImpulseSource), CaseError> {
    if case.model == ModelKind::NtbRatio {
        return Err(case.error(
            "model",
            format!("forward computes with \"rigid3d\" or \"planar\", found {:?}: the seed's model is fitted, not simulated", case.model.name()),
        ));
    }
    let mut before = [Motion::translating(0.0, 0.0); 2];
    for (i, v) in case.vehicles.iter().enumerate() {
        let speed = v.speed.known().ok_or_else(|| {
            case.error(
                format!("vehicles[{i}].speed"),
                "forward needs a known speed (a number in m/s), found { min, max }",
            )
        })?;
        let heading = v.heading.known().ok_or_else(|| {
            case.error(
                format!("vehicles[{i}].heading"),
                "forward needs a known heading (a number in degrees), found { min, max }",
            )
        })?;
        before[i] = Motion::translating(speed, heading);
    }
    let frame = match case.impact.normal {
        Some(n) => CollisionFrame::new(n),
        None => CollisionFrame::along_vehicle2(before[1].heading),
    };
    let mut bodies = [case.vehicles[0].body, case.vehicles[1].body];
    let imp = &case.impact;
    if case.model == ModelKind::Planar {
        // The plan view: the contact height enters no formula.
        bodies = bodies.map(|b| crate::estimation::model::plan_view(&b));
        if imp.impulse_vector.is_none() {
            return planar_law(case, bodies, before, frame);
        }
    }
    let magnitude = imp.impulse.map(|m| match m {
        ImpulseMagnitude::Known(s) => s,
        ImpulseMagnitude::Measured(m) => m.value,
    });
    let need_ratios = |what: &str| -> Result<(f64, f64), CaseError> {
        let theta = imp.theta.ok_or_else(|| {
            case.error("impact.theta", format!("missing; {what} needs θ = S_n/S_t"))
        })?;
        let theta_b = imp.theta_b.ok_or_else(|| {
            case.error(
                "impact.theta_b",
                format!("missing; {what} needs θ_b = S_b/S_t"),
            )
        })?;
        Ok((theta, theta_b))
    };
    let (impulse, source) = if let Some(v) = imp.impulse_vector {
        if imp.theta.is_some() || imp.theta_b.is_some() || imp.restitution.is_some() {
            return Err(case.error(
                "impact.impulse_vector",
                "given together with theta/theta_b/restitution: give the impulse one way only",
            ));
        }
        (Impulse { ntb: v }, ImpulseSource::Vector)
    } else if let Some(law) = imp.restitution {
        let Restitution::Known(e) = law else {
            return Err(case.error(
                "impact.restitution",
                "forward's impact law needs a restitution number, found { min, max } or { value, sigma }",
            ));
        };
        if magnitude.is_some() {
            return Err(case.error(
                "impact.impulse",
                "given together with impact.restitution: the impact law sets |S|; give one of them",
            ));
        }
        let (theta, theta_b) = need_ratios("the impact law")?;
        let u = Impulse::direction_from_ratios(theta, theta_b);
        let s = impulse_for_restitution(&bodies, &before, &frame, e, &u).map_err(|err| {
            case.error(
                "impact.restitution",
                format!("the impact law gives no impulse: {err}"),
            )
        })?;
        (Impulse { ntb: u * s }, ImpulseSource::ImpactLaw)
    } else if imp.theta.is_some() || imp.theta_b.is_some() {
        let (theta, theta_b) = need_ratios("an impulse given by its ratios")?;
        let s = magnitude.ok_or_else(|| {
            case.error(
                "impact.impulse",
                "missing; an impulse given by θ and θ_b needs its magnitude |S| in N·s",
            )
        })?;
        (
            Impulse {
                ntb: Impulse::direction_from_ratios(theta, theta_b) * s,
            },
            ImpulseSource::Ratios,
        )
    } else {
        return Err(case.error(
            "impact",
            "forward needs the impulse: impulse_vector = [S_n, S_t, S_b], or theta, theta_b and impulse, or restitution, theta and theta_b (with contact points)",
        ));
    };
    Ok((
        Collision {
            bodies,
            before,
            frame,
            impulse,
        },
        source,
    ))
}

/// `forward` with Brach's planar law: the impulse of restitution `e` at the
/// impact centre and `μ = (μ/μ₀)·μ₀(e)` (`PlanarImpact::forward_of_critical`).
fn planar_law(
    case: &Case,
    bodies: [crate::physics::RigidBody; 2],
    before: [Motion; 2],
    frame: CollisionFrame,
) -> Result<(Collision, ImpulseSource), CaseError> {
    use crate::case::RatioOfCritical;
    use crate::physics::planar::PlanarImpact;
    let imp = &case.impact;
    for (key, given) in [
        ("impact.theta", imp.theta.is_some()),
        ("impact.impulse", imp.impulse.is_some()),
    ] {
        if given {
            return Err(case.error(
                key,
                "given with model \"planar\": Brach's law sets the impulse from restitution and impulse_ratio_of_critical; give those (or impulse_vector = [S_n, S_t, 0])",
            ));
        }
    }
    let Some(Restitution::Known(e)) = imp.restitution else {
        return Err(case.error(
            "impact.restitution",
            "missing or not a number; forward with model \"planar\" needs the restitution e at the impact centre (a number) and impulse_ratio_of_critical (a number), or impulse_vector",
        ));
    };
    let Some(RatioOfCritical::Known(f)) = imp.impulse_ratio_of_critical else {
        return Err(case.error(
            "impact.impulse_ratio_of_critical",
            "missing or not a number; forward with model \"planar\" needs μ/μ₀ (1 = sticking at the impact centre, 0 = frictionless)",
        ));
    };
    let planar = match PlanarImpact::from_rigid(&bodies, &before, &frame) {
        Some(Ok(p)) => p,
        Some(Err(err)) => {
            return Err(case.error(
                "vehicles",
                format!("the planar law cannot use these bodies: {err}"),
            ));
        }
        None => {
            return Err(case.error(
                "vehicles.contact",
                "forward with model \"planar\" needs the contact point of every vehicle (a fixed object needs none)",
            ));
        }
    };
    let out = planar.forward_of_critical(e, f).map_err(|err| {
        case.error(
            "impact.impulse_ratio_of_critical",
            format!("Brach's law gives no impulse: {err}"),
        )
    })?;
    let ntb = nalgebra::Vector3::new(out.impulse.x, out.impulse.y, 0.0);
    Ok((
        Collision {
            bodies,
            before,
            frame,
            impulse: Impulse { ntb },
        },
        ImpulseSource::PlanarLaw,
    ))
}
