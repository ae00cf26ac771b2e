//! Case files: the TOML a user writes (`docs/case-format.md`), read into a
//! validated [`Case`]. Every error names the file, the key and what was
//! expected, and where the key is.
//!
//! `parse` reads (bytes → text → raw → case); `diagnostics` turns reader
//! errors into located messages; `raw` mirrors the keys; `validate` checks
//! meaning, units and shapes by section; `ranges` holds the accepted and
//! plausible range of each kind of number; `units` the units a number may
//! be written in (`"35 mph"`); `builder` assembles the same keys in code
//! ([`CaseBuilder`]) and validates them as a file's.

mod builder;
mod diagnostics;
mod error;
mod parse;
pub(crate) mod ranges;
pub mod raw;
pub mod synthetic;
mod units;
mod validate;

use std::path::{Path, PathBuf};

use nalgebra::Vector3;

pub use builder::{BUILT_IN_CODE, CaseBuilder};
pub use error::{CaseError, Location};
pub use parse::{from_str, read, read_text};

use crate::physics::RigidBody;
pub use crate::value::Measured;
/// A TOML value, for the keys of several forms that a [`CaseBuilder`]'s
/// sections hold as in a file (`speed = 19.4` or `{ min, max }`).
pub use toml::Value as TomlValue;

/// The collision model a case asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelKind {
    /// One impulse vector at O, Newton's third law, 3-D rigid bodies.
    Rigid3d,
    /// The seed paper's n/t/b impulse-ratio model, eqs. (1)–(13) (`docs/seed.md`).
    NtbRatio,
    /// Brach's planar impact mechanics: plan-view velocities and yaw rates,
    /// an impulse in the road plane (`docs/planar.md`).
    Planar,
}

impl ModelKind {
    /// The name used in case files and output.
    pub fn name(&self) -> &'static str {
        match self {
            ModelKind::Rigid3d => "rigid3d",
            ModelKind::NtbRatio => "ntb-ratio",
            ModelKind::Planar => "planar",
        }
    }

    /// The model of a name, as in case files and `--model`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "rigid3d" => Some(ModelKind::Rigid3d),
            "ntb-ratio" => Some(ModelKind::NtbRatio),
            "planar" => Some(ModelKind::Planar),
            _ => None,
        }
    }
}

/// `ntb-ratio`'s impulse-ratio hypothesis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RatioMode {
    /// Eq. (13) as printed: one θ for S_n1/S_t1, S_n2/S_t2 and S_b/S_t2, with (12) S_1 = S_2.
    Same,
    /// Newton's third law in n and t and a separate binormal ratio θ_b.
    Separate,
}

/// `[impact] restitution`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum Restitution {
    /// Known exactly (forward's impact law; a constraint e = value in the inverse).
    Known(f64),
    /// Bounds on the restitution at O, a constraint in the inverse.
    Bounds {
        /// Lower bound (≥ 0).
        min: f64,
        /// Upper bound (≤ 1).
        max: f64,
    },
    /// A measurement of the restitution at O.
    Measured(Measured),
}

/// A scalar that is either known or unknown within bounds (to be reconstructed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Quantity {
    /// Known value.
    Known(f64),
    /// Unknown, to be reconstructed within `[min, max]`.
    Bounded {
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
}

impl Quantity {
    /// The known value, if any.
    pub fn known(&self) -> Option<f64> {
        match self {
            Quantity::Known(v) => Some(*v),
            Quantity::Bounded { .. } => None,
        }
    }
}

/// How a known-but-uncertain input is spread around its nominal value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spread {
    /// `{ value, sigma }`: normal; in the fit a parameter with a Gaussian prior.
    Normal {
        /// Standard deviation (SI).
        sigma: f64,
    },
    /// `{ uniform = [lo, hi] }`: uniform; the fit holds it at the midpoint and
    /// propagates its variance (hi − lo)²/12; Monte Carlo samples it.
    Uniform {
        /// Lower end (SI).
        lo: f64,
        /// Upper end (SI).
        hi: f64,
    },
}

/// Which input number is uncertain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputKey {
    /// `vehicles[i].mass`.
    Mass(usize),
    /// `vehicles[i].inertia[a]`.
    Inertia(usize, usize),
    /// `vehicles[i].contact[a]`.
    Contact(usize, usize),
    /// `vehicles[i].speed`.
    Speed(usize),
    /// `vehicles[i].heading`.
    Heading(usize),
    /// `impact.normal`.
    Normal,
    /// `impact.friction`.
    Friction,
}

impl InputKey {
    /// The case-file key.
    pub fn key(&self) -> String {
        match self {
            InputKey::Mass(i) => format!("vehicles[{i}].mass"),
            InputKey::Inertia(i, a) => format!("vehicles[{i}].inertia[{a}]"),
            InputKey::Contact(i, a) => format!("vehicles[{i}].contact[{a}]"),
            InputKey::Speed(i) => format!("vehicles[{i}].speed"),
            InputKey::Heading(i) => format!("vehicles[{i}].heading"),
            InputKey::Normal => "impact.normal".into(),
            InputKey::Friction => "impact.friction".into(),
        }
    }
}

/// A known-but-uncertain input: its nominal value sits in the case's usual
/// place (SI, radians); this records the spread.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UncertainInput {
    /// Which input.
    pub key: InputKey,
    /// Nominal value (SI, radians): the normal's mean or the uniform's midpoint.
    pub nominal: f64,
    /// The spread.
    pub spread: Spread,
}

/// `[priors]`: pseudo-measurements on derived quantities.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Priors {
    /// θ = S_n/S_t.
    pub theta: Option<Measured>,
    /// θ_b = S_b/S_t.
    pub theta_b: Option<Measured>,
    /// Restitution at O (with `[impact] restitution` as bounds, or absent).
    pub restitution: Option<Measured>,
    /// |S| (N·s), where `[impact] impulse` is not measured already.
    pub impulse: Option<Measured>,
}

/// Which frame a post-impact velocity was measured in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum VelocityFrame {
    /// The vehicle's body frame (ISO 8855).
    Body,
    /// The ground frame.
    Ground,
}

impl VelocityFrame {
    /// Name used in case files and output.
    pub fn name(&self) -> &'static str {
        match self {
            VelocityFrame::Body => "body",
            VelocityFrame::Ground => "ground",
        }
    }
}

/// The state measured just after separation: any subset of its components
/// (`docs/case-format.md`, "`[vehicles.after]`"), at least one.
#[derive(Debug, Clone, PartialEq)]
pub struct After {
    /// Frame of `velocity` (`Ground` where no velocity component is given:
    /// then it enters nothing).
    pub frame: VelocityFrame,
    /// The velocity components measured (m/s): `velocity[j]` is the
    /// component on axis `velocity_axes[j]` (0 = x, 1 = y, 2 = z) of `frame`.
    pub velocity: Vec<Measured>,
    /// The axis of each entry of `velocity`, increasing: `[0, 1]` or
    /// `[0, 1, 2]` for the array forms, any subset for the table form.
    pub velocity_axes: Vec<usize>,
    /// Horizontal speed of the CG (m/s, ≥ 0), where measured.
    pub speed: Option<Measured>,
    /// Angular velocity about body x, y, z (rad/s), or yaw only.
    pub angular_velocity: AngularVelocity,
}

impl After {
    /// The measured velocity components with their axes.
    pub fn velocity_components(&self) -> impl Iterator<Item = (usize, Measured)> + '_ {
        self.velocity_axes
            .iter()
            .copied()
            .zip(self.velocity.iter().copied())
    }

    /// The measured velocity component on `axis`, where measured.
    pub fn velocity_on(&self, axis: usize) -> Option<Measured> {
        self.velocity_components()
            .find(|(a, _)| *a == axis)
            .map(|(_, m)| m)
    }
}

/// Measured post-impact angular velocity (body axes).
#[derive(Debug, Clone, PartialEq)]
pub enum AngularVelocity {
    /// Not measured.
    None,
    /// Yaw rate only (about body z).
    Yaw(Measured),
    /// Roll, pitch and yaw rates.
    Full([Measured; 3]),
}

/// One vehicle of a case.
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    /// The user's label ("Truck").
    pub label: String,
    /// Mass, inertia and contact point.
    pub body: RigidBody,
    /// Pre-impact forward speed (m/s).
    pub speed: Quantity,
    /// Pre-impact heading (rad).
    pub heading: Quantity,
    /// Post-impact measurements, where given.
    pub after: Option<After>,
    /// Scene, recorder and crush evidence (`docs/evidence.md`).
    pub evidence: Evidence,
    /// A box the contact point lies in (body frame, from the CG), where
    /// `contact = { min, max }`; `body.contact` is then `None` and the line
    /// of action is fitted from the rotations.
    pub contact_bounds: Option<ContactBounds>,
    /// Overall length of the outline (m), where given; for the report's
    /// sketch, and, without a contact point, a bound on the line of action
    /// (the outline taken centred on the CG).
    pub length: Option<f64>,
    /// Overall width of the outline (m), where given; as `length`.
    pub width: Option<f64>,
    /// Wheelbase, track, CG position and wheel states, where given: what
    /// the post-impact trajectory needs (`docs/trajectory.md`).
    pub chassis: Option<Chassis>,
    /// The surveyed rest position, where given (`[vehicles.rest]`).
    pub rest: Option<Rest>,
    /// Tyre marks, each of one wheel (`[[vehicles.marks]]`).
    pub marks: Vec<Marks>,
}

/// `[[vehicles.marks]]`: points surveyed on the tyre mark of one wheel
/// (`docs/trajectory.md`, "Tyre marks").
#[derive(Debug, Clone, PartialEq)]
pub struct Marks {
    /// The wheel, in the order of `wheels`: 0 front left, 1 front right,
    /// 2 rear left, 3 rear right.
    pub wheel: usize,
    /// Points on the mark (m, ground frame, survey coordinates).
    pub points: Vec<[f64; 2]>,
    /// The survey σ of each point (m).
    pub sigma: f64,
    /// The trajectory model's own σ of a point (m), added in quadrature.
    pub model_sigma: f64,
}

/// The wheel names of `[[vehicles.marks]] wheel`, in the order of `wheels`.
pub const WHEEL_NAMES: [&str; 4] = ["front-left", "front-right", "rear-left", "rear-right"];

/// The geometry and post-impact wheel states of a vehicle for its
/// trajectory to rest (`docs/case-format.md`, "Trajectory to rest").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chassis {
    /// Wheelbase L (m).
    pub wheelbase: f64,
    /// Track t (m), front and rear.
    pub track: f64,
    /// Distance a from the CG to the front axle (m), `0 < a < L`.
    pub cg_to_front_axle: f64,
    /// Whether `cg_to_front_axle` was defaulted to L/2 (a note says so).
    pub cg_defaulted: bool,
    /// CG height (m), where given: load transfer on.
    pub cg_height: Option<f64>,
    /// Each wheel's state after the impact (front left, front right, rear
    /// left, rear right), where given.
    pub wheels: Option<[crate::physics::trajectory::WheelState; 4]>,
}

/// `[vehicles.rest]`: where the vehicle came to rest (ground frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rest {
    /// CG x (m) with the survey's σ.
    pub x: Measured,
    /// CG y (m) with the survey's σ.
    pub y: Measured,
    /// Heading at rest (rad, as written; compared modulo 2π) with its σ, where given.
    pub heading: Option<Measured>,
    /// The trajectory model's own σ of a rest position (m), added in quadrature.
    pub model_sigma_position: f64,
    /// The trajectory model's own σ of a rest heading (rad), added in quadrature.
    pub model_sigma_heading: f64,
}

/// Default model-error σ of a rest position (m): `docs/trajectory.md`,
/// "Rest positions in the fit".
pub const REST_MODEL_SIGMA_POSITION: f64 = 0.5;
/// Default model-error σ of a rest heading (degrees).
pub const REST_MODEL_SIGMA_HEADING_DEG: f64 = 5.0;

/// `[scene]`: the point of impact, the tyre–road friction, the grade and the
/// friction zones (`docs/case-format.md`, "Trajectory to rest").
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scene {
    /// The point of impact O (m, ground frame, horizontal survey
    /// coordinates), where given.
    pub point_of_impact: Option<[f64; 2]>,
    /// Tyre–road friction μ (σ 0 where exact), where given.
    pub friction: Option<Measured>,
    /// The road's constant grade `[G_X, G_Y]`, rise over run along the
    /// ground axes, where given.
    pub grade: Option<[f64; 2]>,
    /// `[[scene.zones]]`: polygons with their own, known μ, in file order
    /// (where they overlap the later one holds).
    pub zones: Vec<Zone>,
    /// The width (m) over which the zones' edges are blended, where given
    /// (else the physics' default, 1 m).
    pub zone_blend: Option<f64>,
}

/// `[[scene.zones]]`: a simple polygon of the road (vertices in order, m,
/// horizontal survey coordinates) with its own friction coefficient, a
/// known number (not fitted).
#[derive(Debug, Clone, PartialEq)]
pub struct Zone {
    /// The vertices `[x, y]` (m), at least three, a simple polygon of
    /// non-zero area.
    pub polygon: Vec<[f64; 2]>,
    /// The zone's tyre–road friction coefficient.
    pub friction: f64,
}

/// `contact = { min = [x, y, z], max = [x, y, z] }`: a box in the body frame
/// (m, from the CG) that holds the contact point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactBounds {
    /// Lower corner.
    pub min: Vector3<f64>,
    /// Upper corner.
    pub max: Vector3<f64>,
}

/// Scene, event-data-recorder and crush evidence of one vehicle
/// (`docs/evidence.md`). Every entry is a measurement in the fit.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Evidence {
    /// Run-out from separation to rest.
    pub runout: Option<Runout>,
    /// Course angle of the CG velocity at separation (rad, ground frame).
    pub departure: Option<Measured>,
    /// Event data recorder Δv (`[vehicles.edr]`).
    pub edr: Option<Edr>,
    /// A measurement of the pre-impact speed (m/s) inside the bounds of
    /// `speed = { min, max, value, sigma }` (an EDR pre-crash speed).
    pub recorded_speed: Option<Measured>,
    /// Deformation energy (J): `deformation_energy`, or `½ m EES²` from `ees`.
    pub deformation_energy: Option<Measured>,
    /// The energy-equivalent speed as given (m/s), where given.
    pub ees: Option<Measured>,
}

impl Evidence {
    /// Whether any evidence is given.
    pub fn any(&self) -> bool {
        self.runout.is_some()
            || self.departure.is_some()
            || self.edr.is_some()
            || self.deformation_energy.is_some()
    }
}

/// `[vehicles.edr]`: the recorder's Δv, in the pre-impact body frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edr {
    /// Δv along body x (longitudinal) and y (lateral) (m/s), each where recorded.
    pub delta_v: [Option<Measured>; 2],
    /// The module's position (m, body frame, relative to the CG); `None`:
    /// at the CG.
    pub position: Option<Vector3<f64>>,
}

/// `[vehicles.runout]`: from separation to rest at constant deceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Runout {
    /// Path length of the CG from separation to rest (m).
    pub distance: Measured,
    /// Drag factor f = a/g on the level (given, or μ n from friction and braked share).
    pub drag: Measured,
    /// Tyre–road friction coefficient and braked share, where the drag factor came from them.
    pub friction_braked: Option<(Measured, Measured)>,
    /// Grade along the run-out (rise over run, positive uphill); 0 where not given.
    pub grade: Measured,
    /// Deceleration `a = g (f cos α + sin α)` (m/s²) with its propagated σ.
    pub deceleration: Measured,
    /// Rotation from separation to rest (rad, counter-clockwise positive), where measured.
    pub rotation: Option<Measured>,
}

/// How the impulse is given to the forward model, or measured for the inverse.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ImpactSpec {
    /// Impulse magnitude |S| (N·s): known (`sigma` absent) or measured.
    pub impulse: Option<ImpulseMagnitude>,
    /// Heading of the n axis (rad); `None`: vehicle 2's heading + π (seed §3).
    pub normal: Option<f64>,
    /// Impulse vector (S_n, S_t, S_b) on vehicle 2 (N·s), for `forward`.
    pub impulse_vector: Option<Vector3<f64>>,
    /// θ = S_n/S_t, for `forward`.
    pub theta: Option<f64>,
    /// θ_b = S_b/S_t, for `forward`.
    pub theta_b: Option<f64>,
    /// Restitution at O.
    pub restitution: Option<Restitution>,
    /// `ntb-ratio`'s ratio hypothesis; `None`: as printed (`Same`).
    pub ratio: Option<RatioMode>,
    /// Coulomb friction between the vehicles, bounding the impulse direction.
    pub friction: Option<f64>,
    /// `model = "planar"`: μ/μ₀, the impulse ratio as a fraction of its
    /// critical value (`docs/planar.md`); `None`: `{ min = 0, max = 1 }`.
    pub impulse_ratio_of_critical: Option<RatioOfCritical>,
}

/// `[impact] impulse_ratio_of_critical` (planar): μ/μ₀ within [0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RatioOfCritical {
    /// A number: `forward`'s law, an equality row in the inverse.
    Known(f64),
    /// Bounds `{ min, max }`.
    Bounds {
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// `{ value, sigma }`: a measurement (or a prior from the literature) of
    /// the inverse, within the physical bounds [0, 1].
    Measured(Measured),
}

impl RatioOfCritical {
    /// The bounds `(min, max)` (equal for a number; [0, 1] for a measurement).
    pub fn bounds(&self) -> (f64, f64) {
        match *self {
            RatioOfCritical::Known(f) => (f, f),
            RatioOfCritical::Bounds { min, max } => (min, max),
            RatioOfCritical::Measured(_) => (0.0, 1.0),
        }
    }
}

/// The impulse magnitude of `[impact] impulse`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ImpulseMagnitude {
    /// Known exactly (a bare number).
    Known(f64),
    /// Measured with a standard deviation.
    Measured(Measured),
}

/// The true pre-impact state, where the case was made from a known truth.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Truth {
    /// Speeds (m/s).
    pub speeds: Option<[f64; 2]>,
    /// Headings (rad).
    pub headings: Option<[f64; 2]>,
    /// Impulse (S_n, S_t, S_b) on vehicle 2 (N·s).
    pub impulse: Option<Vector3<f64>>,
}

/// A validated case: read from a file ([`read`]), from text ([`from_str`])
/// or built in code ([`CaseBuilder`]), each through the same validation.
/// It cannot be written as a struct literal outside this crate
/// (`#[non_exhaustive]`), so that no case skips it; its fields stay public
/// to read.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Case {
    /// Where it was read from (for messages).
    pub source: PathBuf,
    /// Case name.
    pub name: String,
    /// Free text.
    pub description: Option<String>,
    /// Collision model.
    pub model: ModelKind,
    /// Vehicle 1 and vehicle 2.
    pub vehicles: [Vehicle; 2],
    /// Impulse measurement or forward specification.
    pub impact: ImpactSpec,
    /// The truth, where known.
    pub truth: Truth,
    /// Known-but-uncertain inputs.
    pub uncertain: Vec<UncertainInput>,
    /// Priors on derived quantities.
    pub priors: Priors,
    /// `[protocol]`: what a simulator states, recorded but not fitted.
    pub protocol: Protocol,
    /// `[scene]`: point of impact and tyre–road friction.
    pub scene: Scene,
    /// Values that are possible but unusual (outside the plausible ranges
    /// of `docs/case-format.md`), each naming the file and the key; shown
    /// when the case is loaded.
    pub warnings: Vec<String>,
    /// The text the case comes from: a file's exact text, or the TOML of
    /// the keys of a case built in code. The HTML report shows it and
    /// hashes it in its audit record.
    pub text: CaseText,
}

/// The text a [`Case`] comes from, as the HTML report's audit record shows
/// it (`docs/report.md`, "Audit record").
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum CaseText {
    /// Read from a file or a string ([`read`], [`from_str`]): the exact text.
    Read(String),
    /// Built in code ([`CaseBuilder`]): no file exists. `Ok`: the builder's
    /// keys written as TOML, a case file that reads back as the same case;
    /// `Err`: why the keys could not be written as TOML.
    Built(Result<String, String>),
}

/// `[protocol]`: what a simulator's protocol states; recorded, not fitted.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Protocol {
    /// The simulator and version.
    pub software: Option<String>,
    /// The restitution coefficient set in the simulator.
    pub restitution: Option<f64>,
    /// The tyre–road friction coefficient set in the simulator.
    pub road_friction: Option<f64>,
}

impl Case {
    /// An error about `key` of this case.
    pub fn error(&self, key: impl Into<String>, expected: impl Into<String>) -> CaseError {
        CaseError::invalid(&self.source, key, expected)
    }

    /// The source path.
    pub fn path(&self) -> &Path {
        &self.source
    }

    /// For `model = "planar"` (or `--model planar`): the first input that
    /// only a 3-D model can use — a vertical velocity, roll or pitch rates,
    /// a binormal impulse or its ratio — as an error naming its key
    /// (`docs/planar.md`, "In the case format"); `None` where every input is
    /// planar or the model is another.
    pub fn planar_data_error(&self) -> Option<CaseError> {
        if self.model != ModelKind::Planar {
            return None;
        }
        let why = "model \"planar\" predicts plan-view velocities and yaw rates only, with no binormal impulse";
        for (i, v) in self.vehicles.iter().enumerate() {
            let Some(after) = &v.after else { continue };
            if after.velocity_on(2).is_some() {
                let at = if after.velocity_axes == [0, 1, 2] {
                    "[2]"
                } else {
                    ".z"
                };
                return Some(self.error(
                    format!("vehicles[{i}].after.velocity{at}"),
                    format!(
                        "expected [vx, vy] (2 components): {why}; a vertical velocity is outside it"
                    ),
                ));
            }
            if matches!(after.angular_velocity, AngularVelocity::Full(_)) {
                return Some(self.error(
                    format!("vehicles[{i}].after.angular_velocity"),
                    format!(
                        "expected [yaw] (1 component): {why}; roll and pitch rates are outside it"
                    ),
                ));
            }
        }
        if self.impact.theta_b.is_some_and(|t| t != 0.0) {
            return Some(self.error(
                "impact.theta_b",
                format!("expected no theta_b (or 0): {why}"),
            ));
        }
        if let Some(v) = self.impact.impulse_vector
            && v.z != 0.0
        {
            return Some(self.error(
                "impact.impulse_vector[2]",
                format!("expected S_b = 0, found {}: {why}", v.z),
            ));
        }
        if self.priors.theta_b.is_some() {
            return Some(self.error(
                "priors.theta_b",
                format!("expected no prior on θ_b: {why} (θ_b = 0)"),
            ));
        }
        if let Some(s) = self.truth.impulse
            && s.z != 0.0
        {
            return Some(self.error(
                "truth.impulse[2]",
                format!("expected S_b = 0, found {}: {why}", s.z),
            ));
        }
        None
    }
}
