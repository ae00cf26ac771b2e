//! Collision protocols: runs whose pre- and post-impact states are both given
//! (a simulator's protocol, a synthetic run), checked for physical consistency
//! and reduced to the impulse and the impulse ratios θ, θ_b.
//!
//! - [`momentum`]: each vehicle's momentum change with its covariance, and the
//!   impulse as the weighted least-squares combination of the two;
//! - [`heading`]: an unknown heading fitted from the momentum balance first;
//! - [`theta`]: per run, θ, θ_b, the direction angles, restitution, PDOF and
//!   energy, with linearised σ;
//! - [`validate`]: the checks of `precrash validate` (`docs/validate.md`);
//! - [`csv`]: a streamed CSV of runs, one per row (`docs/fit-theta.md`);
//! - [`pool`]: θ and θ_b pooled over runs in bounded form;
//! - [`batch`]: chunked, parallel, order-preserving processing of many runs;
//! - [`output`]: tables, JSON and CSV of both commands.
//!
//! Frames and signs: `docs/conventions.md`. A protocol's pre-impact state is
//! known exactly; its post-impact measurements carry the σ the input states.

pub mod batch;
pub mod csv;
pub mod heading;
pub mod momentum;
pub mod output;
pub mod pool;
pub mod theta;
pub mod validate;

use std::path::Path;

use nalgebra::{Vector2, Vector3};

use crate::case::{
    self, AngularVelocity, Case, CaseError, ImpulseMagnitude, Measured, Quantity, Restitution,
    VelocityFrame,
};
use crate::physics::{CollisionFrame, Impulse, Motion, RigidBody, frame};

pub use heading::FittedHeading;

/// The restitution a protocol states.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum StatedRestitution {
    /// `[impact] restitution`: Newton's restitution at O, our definition
    /// (`docs/conventions.md`), so a mismatch is a physics failure.
    AtContact(Restitution),
    /// `[protocol] restitution` or the CSV's `restitution`: the simulator's
    /// coefficient, whose definition is not stated; compared, never failed.
    Simulator(f64),
}

/// The post-impact state of one vehicle as measured: missing components are `None`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PostMeasurement {
    /// Frame of `velocity` (angular velocities are always body axes).
    pub frame: VelocityFrame,
    /// CG velocity x, y, z (m/s).
    pub velocity: [Option<Measured>; 3],
    /// Angular velocity about body x, y, z (rad/s).
    pub angular_velocity: [Option<Measured>; 3],
}

impl PostMeasurement {
    /// A fixed object's: nothing measured, since it does not move (it is at
    /// rest: [`RunVehicle::velocity_after_ground`] is 0).
    pub fn at_rest() -> Self {
        Self {
            frame: VelocityFrame::Ground,
            velocity: [None; 3],
            angular_velocity: [None; 3],
        }
    }

    /// Whether the vertical velocity is measured.
    pub fn has_vertical(&self) -> bool {
        self.velocity[2].is_some()
    }

    /// Whether all three angular velocity components are measured.
    pub fn has_full_rotation(&self) -> bool {
        self.angular_velocity.iter().all(Option::is_some)
    }

    /// The measured angular velocity, missing components as 0.
    pub fn angular_velocity_or_zero(&self) -> Vector3<f64> {
        Vector3::from_fn(|k, _| self.angular_velocity[k].map_or(0.0, |m| m.value))
    }
}

/// A vehicle's plan-view outline, distances from the CG along its body axes (m).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Outline {
    /// To the front (body +x).
    pub front: f64,
    /// To the rear (body −x).
    pub rear: f64,
    /// To the left side (body +y).
    pub left: f64,
    /// To the right side (body −y).
    pub right: f64,
}

impl Outline {
    /// The four corners (x, y), body frame.
    pub fn corners(&self) -> [Vector2<f64>; 4] {
        [
            Vector2::new(self.front, self.left),
            Vector2::new(self.front, -self.right),
            Vector2::new(-self.rear, -self.right),
            Vector2::new(-self.rear, self.left),
        ]
    }
}

impl Outline {
    /// A `length × width` outline centred on the CG (the case format's
    /// reading of `length` and `width`, docs/case-format.md).
    pub fn centred(length: f64, width: f64) -> Self {
        Self {
            front: 0.5 * length,
            rear: 0.5 * length,
            left: 0.5 * width,
            right: 0.5 * width,
        }
    }
}

/// One vehicle of a run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RunVehicle {
    /// The label ("Truck").
    pub label: String,
    /// Mass, inertia and, where given, the contact point.
    pub body: RigidBody,
    /// The pre-impact motion (known exactly); its angular velocity is `Some`.
    pub before: Motion,
    /// The post-impact measurements.
    pub after: PostMeasurement,
    /// The plan-view outline, where known.
    pub outline: Option<Outline>,
}

impl RunVehicle {
    /// Post-impact CG velocity in the ground frame (m/s), a missing vertical as 0.
    pub fn velocity_after_ground(&self) -> Vector3<f64> {
        let v = Vector3::from_fn(|k, _| self.after.velocity[k].map_or(0.0, |m| m.value));
        match self.after.frame {
            VelocityFrame::Ground => v,
            VelocityFrame::Body => frame::to_ground(self.before.heading, &v),
        }
    }

    /// The measured post-impact motion, missing components as 0.
    pub fn motion_after(&self) -> Motion {
        Motion {
            heading: self.before.heading,
            velocity: self.velocity_after_ground(),
            angular_velocity: Some(self.after.angular_velocity_or_zero()),
        }
    }

    /// Angular impulse about the CG, body frame: `J (ω' − ω)` (kg·m²/s),
    /// missing components of ω' as 0.
    pub fn angular_impulse(&self) -> Vector3<f64> {
        let w0 = self.before.angular_velocity.unwrap_or_default();
        (self.after.angular_velocity_or_zero() - w0).component_mul(&self.body.inertia)
    }
}

/// A protocol run: two vehicles with known pre-impact and measured
/// post-impact states, and what the protocol states about the impact.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Run {
    /// The case's `name` or the CSV's run id.
    pub name: String,
    /// Vehicle 1 and vehicle 2.
    pub vehicles: [RunVehicle; 2],
    /// Heading of `n` (rad); `None`: vehicle 2's heading + π (conventions.md).
    pub normal: Option<f64>,
    /// The protocol's impulse magnitude |S| (N·s), σ 0 where stated as exact.
    pub impulse: Option<Measured>,
    /// The protocol's restitution.
    pub restitution: Option<StatedRestitution>,
    /// Headings that were unknown and fitted from the momentum balance.
    pub fitted: Vec<FittedHeading>,
    /// The true (θ, θ_b), where the run was made from a known impulse.
    pub truth: Option<(f64, f64)>,
    /// Remarks for the reader (truth values used, …).
    pub notes: Vec<String>,
    /// `model = "planar"` (Brach's planar impact mechanics, `docs/planar.md`):
    /// the checks are those plan-view data can make (`docs/validate.md`,
    /// "Planar protocols"); the bodies' contact heights are 0.
    pub planar: bool,
}

impl Run {
    /// The collision frame (`docs/conventions.md`, "Collision frame").
    pub fn frame(&self) -> CollisionFrame {
        match self.normal {
            Some(n) => CollisionFrame::new(n),
            None => CollisionFrame::along_vehicle2(self.vehicles[1].before.heading),
        }
    }

    /// The two bodies.
    pub fn bodies(&self) -> [RigidBody; 2] {
        [self.vehicles[0].body, self.vehicles[1].body]
    }

    /// The index (0 or 1) of a fixed object (`kind = "fixed"`), where the
    /// run has one: the impulse is then the moving vehicle's momentum change
    /// alone (`docs/validate.md`, "Fixed objects").
    pub fn fixed(&self) -> Option<usize> {
        (0..2).find(|&i| self.vehicles[i].body.fixed)
    }
}

/// A protocol read from a case file, with what grouping can use.
#[derive(Debug, Clone)]
pub struct CaseRun {
    /// The run.
    pub run: Run,
    /// The case's model name.
    pub model: &'static str,
    /// `[protocol] software`, where given.
    pub software: Option<String>,
    /// The case's warnings (unusual values), each naming the file and key.
    pub warnings: Vec<String>,
}

/// Reads a case file as a protocol ([`from_case`]).
pub fn read_case(path: &Path) -> Result<CaseRun, CaseError> {
    let case = case::read(path)?;
    let run = from_case(&case, case.protocol.restitution)?;
    Ok(CaseRun {
        run,
        model: case.model.name(),
        software: case.protocol.software,
        warnings: case.warnings,
    })
}

/// A case as a protocol: speeds known (a number, or `[truth] speeds` where
/// given as bounds), headings known (a number, or `[truth] headings`) or else
/// fitted from the momentum balance (at most one), both post-impact states
/// given. A fixed object (`kind = "fixed"`) has no post-impact state: it is
/// at rest before and after, and the vehicle's heading must then be known.
/// `simulator_restitution` is `[protocol] restitution`.
pub fn from_case(case: &Case, simulator_restitution: Option<f64>) -> Result<Run, CaseError> {
    let mut notes = Vec::new();
    let mut speeds = [0.0; 2];
    let mut headings: [Option<f64>; 2] = [None; 2];
    let mut heading_bounds = [(0.0, 0.0); 2];
    for (i, v) in case.vehicles.iter().enumerate() {
        speeds[i] = match (v.speed, case.truth.speeds) {
            (Quantity::Known(s), _) => s,
            (Quantity::Bounded { min, max }, _) if min == max => min,
            (Quantity::Bounded { min, max }, Some(t)) => {
                notes.push(format!("speed of {} from [truth]: {} m/s", v.label, t[i]));
                if !(min..=max).contains(&t[i]) {
                    notes.push(format!(
                        "the [truth] speed of {} ({} m/s) lies outside its bounds {min}..{max} m/s",
                        v.label, t[i]
                    ));
                }
                t[i]
            }
            (Quantity::Bounded { .. }, None) => {
                return Err(case.error(
                    format!("vehicles[{i}].speed"),
                    "a protocol needs the pre-impact speed: a number in m/s, or [truth] speeds when it is given as { min, max }",
                ));
            }
        };
        match (v.heading, case.truth.headings) {
            (Quantity::Known(h), _) => headings[i] = Some(h),
            (Quantity::Bounded { min, max }, _) if min == max => headings[i] = Some(min),
            (Quantity::Bounded { .. }, Some(t)) => {
                notes.push(format!(
                    "heading of {} from [truth]: {:.3}°",
                    v.label,
                    t[i].to_degrees()
                ));
                headings[i] = Some(t[i]);
            }
            (Quantity::Bounded { min, max }, None) => heading_bounds[i] = (min, max),
        }
    }
    let planar = case.model == crate::case::ModelKind::Planar;
    let mut vehicles = Vec::with_capacity(2);
    for (i, v) in case.vehicles.iter().enumerate() {
        if v.body.fixed {
            // At rest before and after (the case format allows no
            // [vehicles.after] for it); its heading is its face's normal.
            vehicles.push(RunVehicle {
                label: v.label.clone(),
                body: v.body,
                before: Motion::at_rest(headings[i].unwrap_or(0.0)),
                after: PostMeasurement::at_rest(),
                outline: None,
            });
            continue;
        }
        let after = v.after.as_ref().ok_or_else(|| {
            case.error(
                format!("vehicles[{i}].after"),
                "missing; a protocol needs the post-impact state ([vehicles.after])",
            )
        })?;
        let mut velocity = [None; 3];
        for (k, m) in after.velocity_components() {
            velocity[k] = Some(m);
        }
        // The checks take the post-impact state as a whole: both horizontal
        // components (the vertical one is optional).
        if let Some(k) = (0..2).find(|&k| velocity[k].is_none()) {
            return Err(case.error(
                format!("vehicles[{i}].after.velocity"),
                format!(
                    "expected both horizontal components for a protocol (the post-impact state as a whole); `{}` is not given",
                    ["x", "y"][k]
                ),
            ));
        }
        if after.speed.is_some() {
            return Err(case.error(
                format!("vehicles[{i}].after.speed"),
                "expected the velocity components for a protocol: a speed magnitude is for reconstruct",
            ));
        }
        let mut angular_velocity = [None; 3];
        match &after.angular_velocity {
            AngularVelocity::None => {}
            AngularVelocity::Yaw(m) => angular_velocity[2] = Some(*m),
            AngularVelocity::Full(ms) => {
                for (k, m) in ms.iter().enumerate() {
                    angular_velocity[k] = Some(*m);
                }
            }
        }
        vehicles.push(RunVehicle {
            label: v.label.clone(),
            // The plan view: the contact height enters no planar formula.
            body: if planar { v.body.plan_view() } else { v.body },
            before: Motion::translating(speeds[i], headings[i].unwrap_or(0.0)),
            after: PostMeasurement {
                frame: after.frame,
                velocity,
                angular_velocity,
            },
            outline: v.length.zip(v.width).map(|(l, w)| Outline::centred(l, w)),
        });
    }
    let vehicles: [RunVehicle; 2] = vehicles.try_into().expect("two vehicles");
    let impulse = case.impact.impulse.map(|m| match m {
        ImpulseMagnitude::Known(s) => Measured::exact(s),
        ImpulseMagnitude::Measured(m) => m,
    });
    let restitution = match (case.impact.restitution, simulator_restitution) {
        (Some(r), _) => Some(StatedRestitution::AtContact(r)),
        (None, Some(e)) => Some(StatedRestitution::Simulator(e)),
        (None, None) => None,
    };
    let mut run = Run {
        name: case.name.clone(),
        vehicles,
        normal: case.impact.normal,
        impulse,
        restitution,
        fitted: Vec::new(),
        truth: case.truth.impulse.map(|t| {
            let t = Impulse { ntb: t };
            (t.theta(), t.theta_b())
        }),
        notes,
        planar,
    };
    match headings {
        [Some(_), Some(_)] => {}
        [None, None] => {
            return Err(case.error(
                "vehicles[1].heading",
                "a protocol may leave one heading unknown (fitted from the momentum balance), found both given as { min, max }: the balance fixes their difference only",
            ));
        }
        [None, Some(_)] | [Some(_), None] if run.fixed().is_some() => {
            let i = usize::from(headings[0].is_some());
            return Err(case.error(
                format!("vehicles[{i}].heading"),
                "a protocol with a fixed object needs the vehicle's heading (a number in degrees, or [truth] headings): the momentum balance that would fit it does not hold, the ground takes the impulse through the fixed object",
            ));
        }
        [None, Some(_)] | [Some(_), None] => {
            let i = usize::from(headings[0].is_some());
            let (min, max) = heading_bounds[i];
            let fitted = heading::fit(&mut run, i, min, max);
            run.fitted.push(fitted);
        }
    }
    Ok(run)
}
