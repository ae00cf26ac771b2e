//! The forward model a fit uses, behind one interface: from a [`State`] to
//! the post-impact predictions. `rigid3d` (`physics::rigid3d`), the seed's
//! `ntb-ratio` as printed (`physics::ntb_ratio`, eqs. 7–13) and its repaired
//! variant with a separate binormal ratio (rigid3d with a planar vehicle 1,
//! `docs/seed.md`), and Brach's planar impact mechanics (`physics::planar`,
//! `docs/planar.md`).

use nalgebra::Vector3;

use super::params::{LineForm, State};
use crate::case::{ModelKind, RatioMode};
use crate::physics::ntb_ratio::{self, NtbImpulse};
use crate::physics::rigid3d::{self, impulse_sign};
use crate::physics::{CollisionFrame, Impulse, Motion, RigidBody, frame};

/// The forward model of a fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Model {
    /// One impulse, Newton's third law, 3-D rigid bodies.
    Rigid3d,
    /// The seed's eqs. (7)–(13) as printed: one ratio θ, S_1 = S_2.
    NtbSame,
    /// The seed's model with Newton's third law in n, t and a separate θ_b;
    /// vehicle 1 planar.
    NtbSeparate,
    /// Brach's planar impact mechanics (`docs/planar.md`, (P3)): three
    /// degrees of freedom per vehicle, the impulse `(S_n, S_t)` in the road
    /// plane at the plan view of the contact point.
    Planar,
}

impl Model {
    /// The model of a case's `model` and `[impact] ratio`.
    pub fn of(kind: ModelKind, ratio: Option<RatioMode>) -> Self {
        match (kind, ratio) {
            (ModelKind::Rigid3d, _) => Model::Rigid3d,
            (ModelKind::NtbRatio, None | Some(RatioMode::Same)) => Model::NtbSame,
            (ModelKind::NtbRatio, Some(RatioMode::Separate)) => Model::NtbSeparate,
            (ModelKind::Planar, _) => Model::Planar,
        }
    }

    /// Name for output.
    pub fn name(&self) -> &'static str {
        match self {
            Model::Rigid3d => "rigid3d",
            Model::NtbSame | Model::NtbSeparate => "ntb-ratio",
            Model::Planar => "planar",
        }
    }

    /// `ntb-ratio`'s ratio hypothesis (`"same"`, `"separate"`); `None` for rigid3d.
    pub fn ratio_name(&self) -> Option<&'static str> {
        match self {
            Model::Rigid3d | Model::Planar => None,
            Model::NtbSame => Some("same"),
            Model::NtbSeparate => Some("separate"),
        }
    }

    /// Whether the impulse direction has an elevation of its own (ψ); the
    /// seed's eq. (13) ties the binormal to θ instead, and the planar model
    /// has none (S_b = 0).
    pub fn has_elevation(&self) -> bool {
        !matches!(self, Model::NtbSame | Model::Planar)
    }

    /// Whether the model is linear in the impulse components, so that they
    /// can be inner unknowns (`docs/inverse.md`, "Parameterisation"): all but
    /// the seed's printed `ntb-ratio`.
    pub fn linear_in_impulse(&self) -> bool {
        !matches!(self, Model::NtbSame)
    }

    /// The impulse components on vehicle 2 the model has (n, t, b): the
    /// planar model has no binormal one.
    pub fn impulse_axes(&self) -> usize {
        if *self == Model::Planar { 2 } else { 3 }
    }

    /// Why the model cannot predict a measurement of vehicle `i`, if it cannot:
    /// `axis` 0–2 of the velocity (`rate = false`) or of the angular velocity.
    pub fn unused_reason(
        &self,
        i: usize,
        rate: bool,
        axis: usize,
        has_contact: bool,
    ) -> Option<String> {
        let no_contact = || {
            Some(format!(
                "vehicles[{i}].contact is not given: without the contact point the model cannot predict the rotation"
            ))
        };
        match self {
            Model::Rigid3d => (rate && !has_contact).then(no_contact).flatten(),
            Model::NtbSame => {
                // Eq. (10) (yaw of both) and (11) (pitch of vehicle 2) need the CG
                // coordinates; what the model leaves out it predicts unchanged.
                let needs_contact = rate && (axis == 2 || (i == 1 && axis == 1));
                (needs_contact && !has_contact)
                    .then(|| format!("vehicles[{i}].contact is not given: eqs. (10)–(11) need the CG coordinates n, t relative to O"))
            }
            Model::Planar => {
                if axis < 2 && rate || axis == 2 && !rate {
                    Some("the planar model predicts plan-view velocities and yaw rates only".into())
                } else {
                    (rate && !has_contact).then(no_contact).flatten()
                }
            }
            Model::NtbSeparate => {
                if i == 0 && (axis < 2 && rate || axis == 2 && !rate) {
                    Some("the separate-ratio variant treats vehicle 1 as planar (the road takes the binormal reaction): its vertical velocity, roll and pitch are outside the model".into())
                } else {
                    (rate && !has_contact).then(no_contact).flatten()
                }
            }
        }
    }
}

/// A vehicle's predicted post-impact state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Post {
    /// The full motion; its angular velocity is `None` where any rate is unknown.
    pub motion: Motion,
    /// Angular velocity components (body axes) the model predicts.
    pub rates: [Option<f64>; 3],
}

impl Post {
    fn of_motion(motion: Motion) -> Self {
        let rates = match motion.angular_velocity {
            Some(w) => [Some(w.x), Some(w.y), Some(w.z)],
            None => [None; 3],
        };
        Self { motion, rates }
    }
}

/// Everything a model says about one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// Pre-impact motions.
    pub before: [Motion; 2],
    /// Post-impact predictions.
    pub after: [Post; 2],
    /// Impulse *received* by each vehicle, ground frame (N·s).
    pub received: [Vector3<f64>; 2],
    /// The collision frame.
    pub frame: CollisionFrame,
    /// The bodies the outcome was computed with.
    pub bodies: [RigidBody; 2],
}

impl Outcome {
    /// Normal relative velocity at O before and after, `(w, w')`
    /// (`docs/conventions.md`, "Restitution at O"); `None` without both
    /// contact points and angular velocities.
    pub fn closing(&self) -> Option<(f64, f64)> {
        let bodies = &self.bodies;
        let w = |m: &[Motion; 2]| -> Option<f64> {
            let u1 = bodies[0].contact_velocity(&m[0])?;
            let u2 = bodies[1].contact_velocity(&m[1])?;
            Some((u2 - u1).dot(&self.frame.n()))
        };
        let after = [self.after[0].motion, self.after[1].motion];
        Some((w(&self.before)?, w(&after)?))
    }
}

/// The plan view of a body: its contact point at the CG's height (the
/// planar model ignores the contact height, `docs/planar.md`).
pub fn plan_view(b: &RigidBody) -> RigidBody {
    b.plan_view()
}

/// Brach's planar impulse–momentum equations (P3) for vehicle `i` under the
/// in-plane impulse `s_ground` on vehicle 2 (ground frame, `z` ignored):
/// `m Δv = s_i S`, `I_z ΔΩ = s_i (r × S)_z` with `r` the contact point
/// turned into the ground frame; a fixed object keeps its (zero) motion
/// (inverse mass and inertia 0). The yaw rate is `None` without the contact point.
pub fn planar_apply(
    body: &RigidBody,
    before: &Motion,
    i: usize,
    s_ground: &Vector3<f64>,
) -> Motion {
    if body.fixed {
        return *before;
    }
    let s_i = Vector3::new(s_ground.x, s_ground.y, 0.0) * impulse_sign(i);
    let velocity = before.velocity + s_i * body.inverse_mass();
    let angular_velocity = match (before.angular_velocity, body.contact) {
        (Some(w), Some(c)) => {
            let r = frame::to_ground(before.heading, &c);
            let moment = r.x * s_i.y - r.y * s_i.x;
            Some(Vector3::new(w.x, w.y, w.z + moment / body.inertia.z))
        }
        _ => None,
    };
    Motion {
        heading: before.heading,
        velocity,
        angular_velocity,
    }
}

/// The frame that turns with the impulse for a fitted line of action
/// (`docs/inverse.md`, "Line of action from the rotations"): for the unit
/// direction `u` of the impulse a vehicle receives (body frame), `e₁` is
/// horizontal and perpendicular to `u` (`ẑ × u`, normalised; body x where
/// `u` is vertical) and `e₂ = u × e₁`, so that `(e₁, e₂, u)` is
/// right-handed. `L = P e₁ + Q e₂` is then every angular impulse `r × S`
/// of a point impulse, and the CG's foot on the line is
/// `(P e₂ − Q e₁)/|S|`.
pub fn line_basis(u: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let h = u.x.hypot(u.y);
    let e1 = if h > 1e-12 {
        Vector3::new(-u.y / h, u.x / h, 0.0)
    } else {
        Vector3::x()
    };
    (e1, u.cross(&e1))
}

/// The unit direction of the impulse vehicle `i` receives at state `s`,
/// body frame, as `model` applies it (the separate-ratio variant gives
/// vehicle 1 the planar part only; the planar model has no binormal); from
/// the direction angles alone, so it is defined at |S| = 0 too. `None`
/// where that direction vanishes.
pub fn received_direction(
    model: Model,
    f: &CollisionFrame,
    s: &State,
    i: usize,
) -> Option<Vector3<f64>> {
    let mut ntb = Impulse::from_angles(1.0, s.azimuth, s.elevation).ntb;
    if model == Model::Planar {
        ntb.z = 0.0;
    }
    let mut g = f.to_ground(&ntb) * impulse_sign(i);
    if model == Model::NtbSeparate && i == 0 {
        g.z = 0.0;
    }
    let n = g.norm();
    (n > 1e-12).then(|| frame::to_body(s.headings[i], &(g / n)))
}

/// The rotation of each vehicle whose line of action is fitted
/// ([`State::lines`]): `ω' = ω + J⁻¹ L` with `L` from the angular-impulse
/// unknowns, yaw alone for [`LineForm::Yaw`] (`docs/inverse.md`, "Line of
/// action from the rotations").
fn apply_lines(model: Model, f: &CollisionFrame, s: &State, o: &mut Outcome) {
    for i in 0..2 {
        let Some(form) = s.lines[i] else { continue };
        let b = &s.bodies[i];
        if b.fixed || b.contact.is_some() {
            continue;
        }
        let w0 = o.before[i].angular_velocity.unwrap_or_default();
        let [p, q] = s.angular_impulses[i];
        match form {
            LineForm::Yaw => {
                o.after[i].rates = [None, None, Some(w0.z + p / b.inertia.z)];
            }
            LineForm::Full => {
                let Some(u) = received_direction(model, f, s, i) else {
                    continue;
                };
                let (e1, e2) = line_basis(&u);
                let l = e1 * p + e2 * q;
                let w = w0 + l.component_div(&b.inertia);
                o.after[i].motion.angular_velocity = Some(w);
                o.after[i].rates = [Some(w.x), Some(w.y), Some(w.z)];
            }
        }
    }
}

/// Evaluates `model` at state `s`.
pub fn evaluate(model: Model, f: CollisionFrame, s: &State) -> Outcome {
    let mut o = evaluate_points(model, f, s);
    if s.lines.iter().any(Option::is_some) {
        apply_lines(model, &f, s, &mut o);
    }
    o
}

/// [`evaluate`] with the rotations of known contact points only.
fn evaluate_points(model: Model, f: CollisionFrame, s: &State) -> Outcome {
    let bodies = &s.bodies;
    let before = [0, 1].map(|i| Motion::translating(s.speeds[i], s.headings[i]));
    match model {
        Model::Planar => {
            let mut ntb = s.impulse().ntb;
            ntb.z = 0.0;
            let sg = f.to_ground(&ntb);
            let received = [sg * impulse_sign(0), sg * impulse_sign(1)];
            let flat = bodies.map(|b| plan_view(&b));
            let after = [0, 1].map(|i| {
                let motion = planar_apply(&flat[i], &before[i], i, &sg);
                let yaw = motion.angular_velocity.map(|w| w.z);
                Post {
                    motion,
                    rates: [None, None, yaw],
                }
            });
            Outcome {
                before,
                after,
                received,
                frame: f,
                bodies: flat,
            }
        }
        Model::Rigid3d | Model::NtbSeparate => {
            let sg = f.to_ground(&s.impulse().ntb);
            let mut received = [sg * impulse_sign(0), sg * impulse_sign(1)];
            if model == Model::NtbSeparate {
                // Vehicle 1 receives the planar part only: −(S_n n + S_t t).
                received[0].z = 0.0;
            }
            // `apply` takes the impulse on vehicle 2 and applies it with the vehicle's sign.
            let after = [0, 1].map(|i| {
                Post::of_motion(rigid3d::apply(
                    &bodies[i],
                    &before[i],
                    i,
                    &(received[i] * impulse_sign(i)),
                ))
            });
            Outcome {
                before,
                after,
                received,
                frame: f,
                bodies: *bodies,
            }
        }
        Model::NtbSame => {
            let k = NtbImpulse::same_ratio(s.magnitude, s.azimuth);
            let after = ntb_ratio::apply(bodies, &before, &f, &k);
            let received = [
                -(f.n() * k.n1 + f.t() * k.t1),
                f.n() * k.n2 + f.t() * k.t2 + f.b() * k.b,
            ];
            // Eq. (10) needs vehicle i's own contact point only; roll and pitch of
            // vehicle 1, and roll of vehicle 2, are unchanged by the model.
            let rates = |i: usize, m: &Motion| -> [Option<f64>; 3] {
                let w0 = before[i].angular_velocity.unwrap_or_default();
                match m.angular_velocity {
                    Some(w) => [Some(w.x), Some(w.y), Some(w.z)],
                    None if i == 0 => [Some(w0.x), Some(w0.y), None],
                    None => [Some(w0.x), None, None],
                }
            };
            let posts = [0, 1].map(|i| Post {
                motion: after[i],
                rates: rates(i, &after[i]),
            });
            Outcome {
                before,
                after: posts,
                received,
                frame: f,
                bodies: *bodies,
            }
        }
    }
}

/// A body-frame component of a ground-frame vector for a vehicle at `heading`.
pub fn body_component(heading: f64, v: &Vector3<f64>, axis: usize) -> f64 {
    frame::to_body(heading, v)[axis]
}
