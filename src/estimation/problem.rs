//! The inverse problem assembled from a case: which quantities are unknown,
//! which measurements constrain them, and the forward predictions.
//!
//! Unknowns split in two blocks (`docs/inverse.md`):
//! - **outer**: unknown headings and the impulse direction (azimuth φ,
//!   elevation ψ), searched by [`super::outer`];
//! - **inner**: unknown speeds and |S|; for fixed outer parameters every
//!   prediction of the models is affine in them, so [`super::inner`] solves
//!   that block exactly, with the restitution bounds as linear constraints.

use std::f64::consts::FRAC_PI_2;

use nalgebra::{DMatrix, DVector};

use crate::case::{
    After, AngularVelocity, Case, CaseError, ImpulseMagnitude, InputKey, Measured, Quantity,
    RatioOfCritical, Restitution, Spread, VelocityFrame,
};
use crate::physics::{CollisionFrame, Impulse, RigidBody, energy, frame, runout};

use super::model::{self, Model, Outcome};
pub(crate) use super::params::wrap;
pub use super::params::{InnerConstraint, LineForm, Param, ParamKind, State};

/// A vehicle's fitted line of action at a state ([`Problem::fitted_line`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FittedLine {
    /// The form it was fitted in.
    pub form: LineForm,
    /// The impulse the vehicle receives, body frame (N·s).
    pub impulse_body: nalgebra::Vector3<f64>,
    /// `L = r × S` about the CG, body frame (N·m·s); only `z` with [`LineForm::Yaw`].
    pub angular_impulse: nalgebra::Vector3<f64>,
    /// Signed distance of the plan-view line from the CG (m), positive to
    /// the left of S; `None` for a vertical impulse.
    pub plan_offset: Option<f64>,
    /// The CG's foot on the 3-D line (m, body frame), with [`LineForm::Full`].
    pub foot: Option<nalgebra::Vector3<f64>>,
}

/// Where a fitted line of action may lie (body frame, from the CG).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LineRegion {
    /// `contact = { min, max }`: the line crosses this box.
    Box {
        /// Lower corner (m).
        min: nalgebra::Vector3<f64>,
        /// Upper corner (m).
        max: nalgebra::Vector3<f64>,
    },
    /// `length` and `width` without a contact point: the plan-view line
    /// crosses the outline, taken centred on the CG.
    Outline {
        /// Overall length (m).
        length: f64,
        /// Overall width (m).
        width: f64,
    },
}

impl LineRegion {
    /// The corners of the region; the outline's at the CG's height (its
    /// height is unbounded, so only its plan view bounds the line).
    pub fn corners(&self) -> Vec<nalgebra::Vector3<f64>> {
        match *self {
            LineRegion::Box { min, max } => (0..8)
                .map(|k| {
                    nalgebra::Vector3::new(
                        if k & 1 == 0 { min.x } else { max.x },
                        if k & 2 == 0 { min.y } else { max.y },
                        if k & 4 == 0 { min.z } else { max.z },
                    )
                })
                .collect(),
            LineRegion::Outline { length, width } => {
                [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
                    .iter()
                    .map(|(a, b)| nalgebra::Vector3::new(a * 0.5 * length, b * 0.5 * width, 0.0))
                    .collect()
            }
        }
    }
}

/// What a measurement observes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Observable {
    /// Post-impact CG velocity component `axis` (0 = x, 1 = y, 2 = z) of vehicle i.
    Velocity {
        /// Vehicle index.
        vehicle: usize,
        /// Frame of the component.
        frame: VelocityFrame,
        /// Axis index.
        axis: usize,
    },
    /// Post-impact angular velocity about body axis `axis` of vehicle i.
    AngularVelocity {
        /// Vehicle index.
        vehicle: usize,
        /// Axis index (0 roll, 1 pitch, 2 yaw).
        axis: usize,
    },
    /// Impulse magnitude |S|.
    ImpulseMagnitude,
    /// Restitution at O, `e = −w'/w`.
    Restitution,
    /// Planar model: Brach's impulse ratio as a fraction of its critical
    /// value, μ/μ₀ at the impact centre (`docs/planar.md`, (P8), (P9)).
    RatioOfCritical,
    /// θ = S_n/S_t on vehicle 2 (a prior).
    Theta,
    /// θ_b = S_b/S_t on vehicle 2 (a prior).
    ThetaB,
    /// An uncertain input's own value (its Gaussian prior).
    Prior(ParamKind),
    /// Run-out distance of vehicle i from separation to rest (m),
    /// `d = v²/(2a)` (`docs/evidence.md`).
    RunoutDistance {
        /// Vehicle index.
        vehicle: usize,
    },
    /// Rotation of vehicle i from separation to rest (rad), `Δψ = ω v/(2a)`.
    RotationToRest {
        /// Vehicle index.
        vehicle: usize,
    },
    /// Course angle of vehicle i's CG velocity after the impact (rad, ground
    /// frame); predicted on the branch nearest the measurement.
    Departure {
        /// Vehicle index.
        vehicle: usize,
    },
    /// Event data recorder Δv of vehicle i along body axis `axis` (0
    /// longitudinal, 1 lateral), in the pre-impact body frame (m/s): of the
    /// CG, or of the module's point where [`Problem::edr_positions`] gives
    /// it, `Δv_CG + Δω × p` (`docs/evidence.md`).
    DeltaV {
        /// Vehicle index.
        vehicle: usize,
        /// Axis index.
        axis: usize,
    },
    /// Kinetic energy dissipated in the impact, both vehicles (J): the sum of
    /// their deformation energies.
    EnergyDissipated,
    /// Horizontal speed of vehicle i's CG just after the impact (m/s),
    /// `√(v'_x² + v'_y²)` (ground frame; the same in the body frame of a
    /// level vehicle). Not affine: Gauss–Newton rows (`evidence::InnerMaps`).
    HorizontalSpeed {
        /// Vehicle index.
        vehicle: usize,
    },
    /// Vehicle i's rest pose from the post-impact trajectory
    /// (`docs/trajectory.md`): CG `x` (axis 0) or `y` (axis 1) in m, ground
    /// frame, or the heading (axis 2, rad), predicted on the branch (whole
    /// turns) nearest the measurement. Not affine: Gauss–Newton rows.
    Rest {
        /// Vehicle index.
        vehicle: usize,
        /// 0 x, 1 y, 2 heading.
        axis: usize,
    },
    /// A surveyed point on a tyre mark of vehicle i: its signed offset (m,
    /// positive to the left of the direction of travel) from the simulated
    /// contact path of the mark's wheel (`docs/trajectory.md`, "Tyre
    /// marks"), measured 0. Not affine: Gauss–Newton rows, from the same
    /// runs as the rest pose.
    Mark {
        /// Vehicle index.
        vehicle: usize,
        /// Index into the vehicle's marks (`[[vehicles.marks]]`).
        mark: usize,
        /// Index into the mark's points.
        point: usize,
    },
}

impl Observable {
    /// Whether the prediction is affine in the inner block (speeds, |S|,
    /// decelerations) for fixed outer parameters. The others are closed-form
    /// functions of affine quantities (`evidence::InnerMaps`, crate-internal),
    /// linearised by the Gauss–Newton inner solve (`docs/inverse.md`).
    pub fn is_affine(&self) -> bool {
        !matches!(
            self,
            Observable::RunoutDistance { .. }
                | Observable::RotationToRest { .. }
                | Observable::Departure { .. }
                | Observable::EnergyDissipated
                | Observable::Restitution
                | Observable::RatioOfCritical
                | Observable::HorizontalSpeed { .. }
                | Observable::Rest { .. }
                | Observable::Mark { .. }
        )
    }
    /// The SI unit of the measured value ("–" for a pure number).
    pub fn unit(&self) -> &'static str {
        match self {
            Observable::Velocity { .. }
            | Observable::DeltaV { .. }
            | Observable::HorizontalSpeed { .. } => "m/s",
            Observable::AngularVelocity { .. } => "rad/s",
            Observable::ImpulseMagnitude => "N·s",
            Observable::Restitution
            | Observable::RatioOfCritical
            | Observable::Theta
            | Observable::ThetaB => "–",
            Observable::RunoutDistance { .. } | Observable::Mark { .. } => "m",
            Observable::RotationToRest { .. } | Observable::Departure { .. } => "rad",
            Observable::EnergyDissipated => "J",
            Observable::Rest { axis, .. } => {
                if *axis < 2 {
                    "m"
                } else {
                    "rad"
                }
            }
            Observable::Prior(k) => match k.display_unit().1 {
                "deg" => "rad",
                u => u,
            },
        }
    }

    /// Factor and unit people read the value in: degrees for angles, SI otherwise.
    pub fn display(&self) -> (f64, &'static str) {
        match self.unit() {
            "rad" => (180.0 / std::f64::consts::PI, "deg"),
            u => (1.0, u),
        }
    }
}

/// A scalar measurement with its σ.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// What is observed.
    pub observable: Observable,
    /// Measured value (SI).
    pub value: f64,
    /// Standard deviation (SI).
    pub sigma: f64,
    /// Human name ("Truck velocity x (body)").
    pub label: String,
    /// Case-file key it came from.
    pub key: String,
}

/// A measurement the model cannot use, kept with the reason.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Unused {
    /// Human name.
    pub label: String,
    /// Case-file key.
    pub key: String,
    /// Measured value (SI).
    pub value: f64,
    /// Why it is not used.
    pub reason: String,
}

/// Which physical constraint an inner inequality row stands for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ConstraintKind {
    /// The contact points approach along n: `w ≤ 0`.
    Approach,
    /// `e ≥ min`.
    RestitutionMin(f64),
    /// `e ≤ max`.
    RestitutionMax(f64),
    /// Planar: `μ/μ₀ ≥ min` on the slip side σ (`docs/inverse.md`, "Planar model").
    CriticalMin(f64, f64),
    /// Planar: `μ/μ₀ ≤ max` on the slip side σ; an equality where
    /// `impulse_ratio_of_critical` is a number.
    CriticalMax(f64, f64),
    /// Planar: the frictionless slip at the impulse's own restitution lies
    /// on side σ, `σ w_t⁰ ≤ 0`, which keeps the two rows above exact.
    SlipSide(f64),
    /// The Cartesian impulse along the held azimuth φ
    /// ([`Problem::held_azimuth`]): `S_t cos φ − S_n sin φ = 0`.
    AzimuthHeld,
    /// The Cartesian impulse on the held azimuth's side, not the opposite
    /// one: `S_n cos φ + S_t sin φ ≥ 0`.
    AzimuthSide,
    /// Planar: the friction cap between the vehicles, `±S_t ≤ μ S_n`
    /// (`[impact] friction`; the cone of the 3-D models is two rows in the plane).
    FrictionCap(f64),
    /// Row `row` of [`Problem::line_region_rows`]: vehicle `vehicle`'s
    /// fitted line of action crosses its region (a box or the outline).
    LineRegion {
        /// Vehicle index.
        vehicle: usize,
        /// Row index.
        row: usize,
    },
}

/// The assembled inverse problem.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The forward model.
    pub model: Model,
    /// The two bodies.
    pub bodies: [RigidBody; 2],
    /// Vehicle labels.
    pub labels: [String; 2],
    /// `[impact] normal` (rad), or `None` for vehicle 2's heading + π.
    pub normal: Option<f64>,
    /// Known values; unknown entries hold their bounds' midpoint.
    pub fixed: State,
    /// Outer unknowns (headings, azimuth, elevation).
    pub outer: Vec<Param>,
    /// Inner unknowns (speeds, |S|).
    pub inner: Vec<Param>,
    /// Measurements used in the fit.
    pub measurements: Vec<Measurement>,
    /// Measurements kept but not used.
    pub unused: Vec<Unused>,
    /// Bounds on the restitution at O, where both contact points are known.
    pub restitution_bounds: Option<(f64, f64)>,
    /// Coulomb friction between the vehicles: √(S_t² + S_b²) ≤ μ S_n.
    pub friction: Option<f64>,
    /// Planar model: bounds on μ/μ₀ (`[impact] impulse_ratio_of_critical`,
    /// default `[0, 1]`); `None` for the other models or without contact points.
    pub critical_bounds: Option<(f64, f64)>,
    /// Where each vehicle's fitted line of action may lie (`contact = { min,
    /// max }`, or the outline), where its line of action is fitted.
    pub line_regions: [Option<LineRegion>; 2],
    /// Whether the impulse is unknown in Cartesian components
    /// ([`ParamKind::Impulse`], inner) rather than as |S| (inner) with the
    /// direction φ, ψ (outer): `rigid3d` and the separate-ratio variant
    /// with |S| not given exactly (`docs/inverse.md`, "Parameterisation").
    pub cartesian: bool,
    /// Remarks from the assembly, for the reader.
    pub notes: Vec<String>,
    /// Inputs known within a uniform range: held at the midpoint in the fit,
    /// their variance propagated; sampled by Monte Carlo.
    pub uniform: Vec<UniformInput>,
    /// Inputs with a Gaussian prior that are not fitted (friction): sampled by
    /// Monte Carlo, their variance propagated.
    pub normal_inputs: Vec<NormalInput>,
    /// Kinetic energy of the measured post-impact rotation the model does
    /// not predict (J): `Σ ½ J_a ω_a²` over the measured rates it leaves
    /// unused (no contact point). Real energy after the impact, so the
    /// energy balance counts it ([`Problem::energy_balance`]).
    pub unpredicted_rotation: f64,
    /// Where each vehicle's EDR module sits (m, body frame, from the CG;
    /// plan view for the planar model), where given and its Δv rows are used:
    /// the Δv is then predicted at that point (`docs/evidence.md`).
    pub edr_positions: [Option<nalgebra::Vector3<f64>>; 2],
    /// Each vehicle's trajectory to rest, where its rest pose is measured
    /// (`docs/trajectory.md`, "Rest positions in the fit").
    pub rest_models: [Option<super::rest::RestModel>; 2],
    /// The impulse azimuth φ held (rad) in the Cartesian form: two linear
    /// rows of the inner block, `S_t cos φ − S_n sin φ = 0` and `S_n cos φ +
    /// S_t sin φ ≥ 0` (a profile of θ = cot φ, [`Problem::with_fixed`]).
    pub held_azimuth: Option<f64>,
}

/// A uniform input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UniformInput {
    /// The state entry it sets; `None` for the friction coefficient.
    pub kind: Option<ParamKind>,
    /// Case-file key.
    pub key: InputKey,
    /// Range (SI).
    pub lo: f64,
    /// Range (SI).
    pub hi: f64,
}

/// A Gaussian input held at its value in the fit (the friction coefficient).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalInput {
    /// Case-file key.
    pub key: InputKey,
    /// Mean.
    pub value: f64,
    /// Standard deviation.
    pub sigma: f64,
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// Which rows [`Problem::predict_rows`] predicts, and how.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Rows {
    /// Every row, rest poses simulated.
    All,
    /// The rows affine in the inner block; the others at their measured
    /// values (what [`Problem::inner_affine`] needs: no trajectory run).
    Affine,
    /// Every row, rest poses from the straight-line stand-in.
    StandIn,
}

/// The prediction of rest axis `axis` from the simulated pose: x and y as
/// they are, the heading on the branch (whole turns) nearest the measured
/// value, `measured + wrap(ψ − measured)` (`docs/trajectory.md`, "Rest
/// heading and turns").
pub(crate) fn rest_prediction(pose: [f64; 3], axis: usize, measured: f64) -> f64 {
    if axis < 2 {
        pose[axis]
    } else {
        measured + wrap(pose[2] - measured)
    }
}

/// The impulse direction as outer unknowns: azimuth φ and, where the model
/// has one, elevation ψ, each in [−90°, 90°] (S_n ≥ 0).
fn angle_params(model: Model) -> Vec<Param> {
    let angle = |kind| Param {
        kind,
        lower: -FRAC_PI_2,
        upper: FRAC_PI_2,
        scan: true,
    };
    let mut v = vec![angle(ParamKind::Azimuth)];
    if model.has_elevation() {
        v.push(angle(ParamKind::Elevation));
    }
    v
}

/// |S| as an inner unknown, |S| ≥ 0.
fn magnitude_param() -> Param {
    Param {
        kind: ParamKind::Magnitude,
        lower: 0.0,
        upper: f64::INFINITY,
        scan: true,
    }
}

/// The impulse on vehicle 2 in n, t, b (n, t for the planar model) as inner
/// unknowns: S_n ≥ 0 is the bound of the first (the vehicles push, never pull).
fn impulse_params(model: Model) -> Vec<Param> {
    (0..model.impulse_axes())
        .map(|a| Param {
            kind: ParamKind::Impulse(a),
            lower: if a == 0 { 0.0 } else { f64::NEG_INFINITY },
            upper: f64::INFINITY,
            scan: true,
        })
        .collect()
}

/// Horizontal speed of a ground-frame velocity (m/s).
fn horizontal_speed(v: &nalgebra::Vector3<f64>) -> f64 {
    v.x.hypot(v.y)
}

/// The speed below which a course is taken as only partly defined (m/s):
/// under it the departure residual is scaled by `|v|/DEPARTURE_SPEED_FLOOR`
/// (`docs/evidence.md`, "Departure direction").
pub const DEPARTURE_SPEED_FLOOR: f64 = 1.0;

/// The prediction of a departure measured as `measured` (rad) from the
/// horizontal CG velocity `(vx, vy)`: `measured + Δ·min(1, |v|/v_f)`, Δ the
/// course minus the measurement wrapped into (−π, π] and `v_f`
/// [`DEPARTURE_SPEED_FLOOR`]. Above `v_f` the residual is the angle itself;
/// below, the course error as a velocity across the course, `|v|Δ`, against
/// the σ of a vehicle at `v_f`, so that it stays bounded and smooth as the
/// speed goes to zero, where a course is undefined (`docs/evidence.md`).
pub fn departure_prediction(vx: f64, vy: f64, measured: f64) -> f64 {
    let d = wrap(vy.atan2(vx) - measured);
    let v = vx.hypot(vy);
    measured + d * (v / DEPARTURE_SPEED_FLOOR).min(1.0)
}

/// The Δv of a point `p` (m, body frame, from the CG) of a vehicle whose CG
/// Δv is `dv_cg` and rates change by `dw` (both body frame):
/// `Δv_CG + Δω × p` (rigid body, heading unchanged over the impulse;
/// `docs/evidence.md`, "Event data recorder Δv").
pub fn point_delta_v(
    dv_cg: &nalgebra::Vector3<f64>,
    dw: &nalgebra::Vector3<f64>,
    p: &nalgebra::Vector3<f64>,
) -> nalgebra::Vector3<f64> {
    dv_cg + dw.cross(p)
}

/// The body rates `Δv_CG + Δω × p` needs on EDR axis `axis` (0 x, 1 y) for
/// a module at `p`: `(Δω × p)_x = Δω_y p_z − Δω_z p_y`,
/// `(Δω × p)_y = Δω_z p_x − Δω_x p_z`; a zero coordinate needs no rate.
fn rates_needed(axis: usize, p: &nalgebra::Vector3<f64>) -> Vec<usize> {
    let terms: [(usize, f64); 2] = if axis == 0 {
        [(1, p.z), (2, p.y)]
    } else {
        [(2, p.x), (0, p.z)]
    };
    terms
        .iter()
        .filter(|(_, c)| *c != 0.0)
        .map(|(a, _)| *a)
        .collect()
}

/// Kinetic energy before minus after, both vehicles (J), the post-impact
/// rotation counted where predicted.
fn energy_balance(o: &Outcome) -> f64 {
    (0..2)
        .map(|i| {
            let b = &o.bodies[i];
            let before = energy::total(b, &o.before[i]).unwrap_or(f64::NAN);
            let trans = energy::translational(b, &o.after[i].motion);
            let rot: f64 = (0..3)
                .map(|a| o.after[i].rates[a].map_or(0.0, |w| 0.5 * b.inertia[a] * w * w))
                .sum();
            before - trans - rot
        })
        .sum()
}

const ROT_AXES: [&str; 3] = ["roll rate", "pitch rate", "yaw rate"];

/// `c_P P + c_Q Q + c_S |S_i|` of a region row ([`Problem::line_region_rows`]).
fn line_row_value(p: &Problem, s: &State, i: usize, c: &[f64; 3]) -> f64 {
    let [a, b] = s.angular_impulses[i];
    c[0] * a + c[1] * b + c[2] * p.outcome(s).received[i].norm()
}

/// The convex hull of points in the plane, counter-clockwise, without
/// collinear points (Andrew's monotone chain).
fn convex_hull(mut pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// Whether vehicle `i`'s line of action is fitted from its rotations, and in
/// which form: without a contact point (a box of `contact = { min, max }`
/// at most), with measured rates or a rotation to rest the model can
/// predict from a point impulse; all three rates give [`LineForm::Full`],
/// the yaw rate alone (or the planar model) [`LineForm::Yaw`]. The seed's
/// printed `ntb-ratio` predicts its rates from the CG coordinates by eqs.
/// (10)–(11) and has none.
fn line_form(model: Model, v: &crate::case::Vehicle, i: usize) -> Option<LineForm> {
    if v.body.fixed || v.body.contact.is_some() || model == Model::NtbSame {
        return None;
    }
    let predicts = |axis: usize| model.unused_reason(i, true, axis, true).is_none();
    let rates = v.after.as_ref().map(|a| &a.angular_velocity);
    let rotation = v.evidence.runout.is_some_and(|r| r.rotation.is_some());
    match rates {
        Some(AngularVelocity::Full(_)) if (0..3).all(predicts) => Some(LineForm::Full),
        Some(AngularVelocity::Full(_) | AngularVelocity::Yaw(_)) if predicts(2) => {
            Some(LineForm::Yaw)
        }
        _ if rotation && predicts(2) => Some(LineForm::Yaw),
        _ => None,
    }
}

impl Problem {
    /// Assembles the inverse problem of `case`, in the parameterisation
    /// that suits it (`docs/inverse.md`, "Parameterisation").
    pub fn from_case(case: &Case) -> Result<Self, CaseError> {
        // The case file's own check (`case::validate`) cannot see a model
        // set afterwards by `--model` (found by fuzzing: `--model ntb-ratio`
        // on a barrier case ran the seed's two-vehicle model).
        if case.model == crate::case::ModelKind::NtbRatio
            && let Some(i) = (0..2).find(|&i| case.vehicles[i].body.fixed)
        {
            return Err(case.error(
                "model",
                format!(
                    "expected \"rigid3d\" with a fixed object (vehicles[{i}].kind = \"fixed\"): the seed's ntb-ratio model is stated for two vehicles; found \"ntb-ratio\" (from the case or --model)"
                ),
            ));
        }
        let problem = Self::assemble(case)?;
        // Scene evidence that is not convex in the impulse (run-out,
        // rotation, departure, crush energy, a measured restitution) stays
        // with the direction outer, where the global grid covers its
        // branches; in the inner block Gauss–Newton would find only the
        // local minimum nearest its start.
        // Rest poses are the exception, whatever else is measured: their
        // inner block is started from each vehicle's inverted trajectory on
        // every turn count (`docs/trajectory.md`, "Starts from the inverted
        // trajectories"), which covers their branches, so the impulse stays
        // Cartesian and with the headings known nothing is left outer (with
        // a restitution measured beside the rest poses the angular form's
        // grid, ranked by the straight-line stand-in, missed the turn counts:
        // "model rejected" at χ² 387 where the answer has 6.6).
        let rest = problem.measurements.iter().any(|m| {
            matches!(
                m.observable,
                Observable::Rest { .. } | Observable::Mark { .. }
            )
        });
        // With both headings known as well nothing is outer in the
        // Cartesian form: its inner block is started from the angular grid's
        // best directions (`outer::scene_search`), which covers the same
        // branches, and every refit (profile point, Monte Carlo sample) is
        // one inner solve from the optimum instead of an outer search
        // (`docs/inverse.md`, "Unknowns and their parameterisation"). Not for the planar
        // model's friction rows: their side of the slip is chosen once per
        // outer point from the affine measurements, which scene evidence
        // alone does not have (found by fuzzing: every start ended at zero
        // speeds, χ² 4564, where the angular form's grid fits at 0.71).
        let scene = !rest
            && (!problem.outer.is_empty() || problem.critical_bounds.is_some())
            && problem
                .measurements
                .iter()
                .any(|m| !m.observable.is_affine());
        Ok(if scene { problem.angular() } else { problem })
    }

    /// The problem with the impulse Cartesian wherever the model is linear
    /// in it, whatever the measurements.
    pub(crate) fn assemble(case: &Case) -> Result<Self, CaseError> {
        let model = Model::of(case.model, case.impact.ratio);
        // `--model planar` on a case with 3-D data: the same error as the file's own `model`.
        if let Some(e) = case.planar_data_error() {
            return Err(e);
        }
        let mut notes = Vec::new();
        if case.impact.ratio.is_some() && model == Model::Rigid3d {
            notes.push(
                "[impact] ratio applies to model \"ntb-ratio\" only; rigid3d ignores it"
                    .to_string(),
            );
        }
        let mut fixed = State {
            speeds: [0.0; 2],
            headings: [0.0; 2],
            azimuth: 0.0,
            elevation: 0.0,
            magnitude: 0.0,
            bodies: [case.vehicles[0].body, case.vehicles[1].body],
            normal: case.impact.normal,
            decelerations: [f64::NAN; 2],
            lines: [None; 2],
            angular_impulses: [[0.0; 2]; 2],
            road_friction: f64::NAN,
        };
        let mut outer = Vec::new();
        let mut inner = Vec::new();
        for (i, v) in case.vehicles.iter().enumerate() {
            match v.heading {
                Quantity::Known(h) => fixed.headings[i] = wrap(h),
                Quantity::Bounded { min, max } if min == max => fixed.headings[i] = min,
                Quantity::Bounded { min, max } => {
                    // Headings are angles: a window and the same window
                    // turned by whole turns are one problem. Shift it so its
                    // midpoint lies in (−π, π] (docs/conventions.md, "Heading").
                    let mid = 0.5 * (min + max);
                    let shift = wrap(mid) - mid;
                    let (min, max) = (min + shift, max + shift);
                    fixed.headings[i] = 0.5 * (min + max);
                    outer.push(Param {
                        kind: ParamKind::Heading(i),
                        lower: min,
                        upper: max,
                        scan: true,
                    });
                }
            }
        }
        // Without a contact point the measured rotations still fix the line
        // of action (`docs/inverse.md`, "Line of action from the rotations").
        fixed.lines = std::array::from_fn(|i| line_form(model, &case.vehicles[i], i));
        let line_regions: [Option<LineRegion>; 2] = std::array::from_fn(|i| {
            let v = &case.vehicles[i];
            fixed.lines[i]?;
            match (v.contact_bounds, v.length, v.width) {
                (Some(b), ..) => Some(LineRegion::Box {
                    min: b.min,
                    max: b.max,
                }),
                (None, Some(length), Some(width)) => Some(LineRegion::Outline { length, width }),
                _ => None,
            }
        });
        // Linear in the impulse components (rigid3d, the separate-ratio
        // variant) unless |S| is given exactly, which is a sphere, not a
        // convex set: then |S| is fixed and the direction searched. A fitted
        // line of action needs the direction outer: `L ⊥ S` is bilinear in
        // Cartesian components, linear in the frame that turns with S.
        let cartesian = model.linear_in_impulse()
            && !matches!(case.impact.impulse, Some(ImpulseMagnitude::Known(_)))
            && fixed.lines.iter().all(Option::is_none);
        if !cartesian {
            outer.extend(angle_params(model));
        }
        for (i, v) in case.vehicles.iter().enumerate() {
            match v.speed {
                Quantity::Known(s) => fixed.speeds[i] = s,
                Quantity::Bounded { min, max } if min == max => fixed.speeds[i] = min,
                Quantity::Bounded { min, max } => {
                    fixed.speeds[i] = 0.5 * (min + max);
                    inner.push(Param {
                        kind: ParamKind::Speed(i),
                        lower: min,
                        upper: max,
                        scan: true,
                    });
                }
            }
        }
        let mut measurements = Vec::new();
        let mut unused = Vec::new();
        // `speed = { min, max, value, sigma }`: the unknown within its bounds
        // and a Gaussian measurement of it (`docs/evidence.md`, "Recorded
        // pre-crash speed").
        for (i, v) in case.vehicles.iter().enumerate() {
            let Some(m) = v.evidence.recorded_speed else {
                continue;
            };
            let label = format!("{} pre-impact speed (recorded)", v.label);
            let key = format!("vehicles[{i}].speed");
            if inner.iter().any(|p| p.kind == ParamKind::Speed(i)) {
                measurements.push(Measurement {
                    observable: Observable::Prior(ParamKind::Speed(i)),
                    value: m.value,
                    sigma: m.sigma,
                    label,
                    key,
                });
            } else {
                unused.push(Unused {
                    label,
                    key,
                    value: m.value,
                    reason: "the speed is fixed by min = max".into(),
                });
            }
        }
        match (case.impact.impulse, model) {
            (Some(ImpulseMagnitude::Known(s)), _) => fixed.magnitude = s,
            // Eq. (12) takes S_1 = S_2 "known from the collision protocol": the
            // seed's model as printed is fitted with the impulse given, not fitted.
            (Some(ImpulseMagnitude::Measured(m)), Model::NtbSame) => {
                fixed.magnitude = m.value;
                notes.push(format!(
                    "ntb-ratio as printed takes S_1 = S_2 = {} N·s from the protocol (eq. 12); its σ is not propagated",
                    m.value
                ));
            }
            (other, _) => {
                if cartesian {
                    inner.extend(impulse_params(model));
                } else {
                    inner.push(magnitude_param());
                }
                if let Some(ImpulseMagnitude::Measured(m)) = other {
                    measurements.push(Measurement {
                        observable: Observable::ImpulseMagnitude,
                        value: m.value,
                        sigma: m.sigma,
                        label: "impulse magnitude |S|".into(),
                        key: "impact.impulse".into(),
                    });
                }
            }
        }
        for (i, form) in fixed.lines.iter().enumerate() {
            for k in 0..form.map_or(0, |f| f.unknowns()) {
                inner.push(Param {
                    kind: ParamKind::AngularImpulse(i, k),
                    lower: f64::NEG_INFINITY,
                    upper: f64::INFINITY,
                    scan: true,
                });
            }
        }
        // Which rates the model predicts for each vehicle (structural: the
        // same at every state), for the EDR module off the CG.
        let probe = model::evaluate(
            model,
            match fixed.normal {
                Some(n) => CollisionFrame::new(n),
                None => CollisionFrame::along_vehicle2(fixed.headings[1]),
            },
            &fixed,
        );
        let mut edr_positions = [None; 2];
        let mut rest_models: [Option<super::rest::RestModel>; 2] = [None, None];
        for (i, v) in case.vehicles.iter().enumerate() {
            let key = format!("vehicles[{i}].after");
            if v.body.fixed {
                // Immovable: nothing of it is measured or predicted.
                continue;
            }
            if v.after.is_none() && !v.evidence.any() && v.rest.is_none() {
                return Err(case.error(
                    &key,
                    "missing; expected the post-impact velocity ([vehicles.after]) or scene evidence (runout, rest, departure, edr, ees) for reconstruct",
                ));
            }
            // A fitted line of action predicts the rotation as a contact point does.
            let has_contact = v.body.contact.is_some() || fixed.lines[i].is_some();
            let mut add = |observable: Observable,
                           m: &Measured,
                           label: String,
                           key: String,
                           reason: Option<String>| match reason {
                Some(reason) => unused.push(Unused {
                    label,
                    key,
                    value: m.value,
                    reason,
                }),
                None => measurements.push(Measurement {
                    observable,
                    value: m.value,
                    sigma: m.sigma,
                    label,
                    key,
                }),
            };
            let no_after = After {
                frame: VelocityFrame::Ground,
                velocity: vec![],
                velocity_axes: vec![],
                speed: None,
                angular_velocity: AngularVelocity::None,
            };
            let after = v.after.as_ref().unwrap_or(&no_after);
            // The array forms name a component by index, the table form by axis.
            let array_form = after.velocity_axes.iter().enumerate().all(|(j, &a)| j == a)
                && after.velocity_axes.len() >= 2;
            for (axis, m) in after.velocity_components() {
                // A ground-frame vertical is the body vertical (level vehicles).
                let reason = model.unused_reason(i, false, axis, has_contact);
                add(
                    Observable::Velocity {
                        vehicle: i,
                        frame: after.frame,
                        axis,
                    },
                    &m,
                    format!(
                        "{} velocity {} ({})",
                        v.label,
                        AXES[axis],
                        after.frame.name()
                    ),
                    if array_form {
                        format!("{key}.velocity[{axis}]")
                    } else {
                        format!("{key}.velocity.{}", AXES[axis])
                    },
                    reason,
                );
            }
            if let Some(m) = &after.speed {
                add(
                    Observable::HorizontalSpeed { vehicle: i },
                    m,
                    format!("{} speed after the impact (horizontal)", v.label),
                    format!("{key}.speed"),
                    None,
                );
            }
            let rates: Vec<(usize, usize, Measured)> = match &after.angular_velocity {
                AngularVelocity::None => vec![],
                AngularVelocity::Yaw(m) => vec![(2, 0, *m)],
                AngularVelocity::Full(ms) => {
                    ms.iter().enumerate().map(|(a, m)| (a, a, *m)).collect()
                }
            };
            for (axis, index, m) in rates {
                let reason = model.unused_reason(i, true, axis, has_contact);
                add(
                    Observable::AngularVelocity { vehicle: i, axis },
                    &m,
                    format!("{} {}", v.label, ROT_AXES[axis]),
                    format!("{key}.angular_velocity[{index}]"),
                    reason,
                );
            }
            // Scene and recorder evidence (`docs/evidence.md`).
            let ev = &v.evidence;
            if let Some(r) = &ev.runout {
                let k = format!("vehicles[{i}].runout");
                add(
                    Observable::RunoutDistance { vehicle: i },
                    &r.distance,
                    format!("{} run-out distance", v.label),
                    format!("{k}.distance"),
                    None,
                );
                if let Some(rot) = &r.rotation {
                    add(
                        Observable::RotationToRest { vehicle: i },
                        rot,
                        format!("{} rotation to rest", v.label),
                        format!("{k}.rotation"),
                        model.unused_reason(i, true, 2, has_contact),
                    );
                }
                let a = r.deceleration;
                fixed.decelerations[i] = a.value;
                if a.sigma > 0.0 {
                    let kind = ParamKind::Deceleration(i);
                    inner.push(Param {
                        kind,
                        lower: (a.value - 8.0 * a.sigma).max(1e-3 * a.value),
                        upper: a.value + 8.0 * a.sigma,
                        scan: false,
                    });
                    add(
                        Observable::Prior(kind),
                        &Measured {
                            value: a.value,
                            sigma: a.sigma,
                        },
                        format!("prior on {} run-out deceleration", v.label),
                        format!("{k}.drag"),
                        None,
                    );
                }
            }
            if let Some(d) = &ev.departure {
                // A course is undefined at rest: say so where the measured
                // post-impact speed is not clearly above zero.
                let measured_speed = after.speed.map(|m| (m.value, m.sigma)).or_else(|| {
                    let (x, y) = (after.velocity_on(0)?, after.velocity_on(1)?);
                    Some((x.value.hypot(y.value), x.sigma.max(y.sigma)))
                });
                if let Some((speed, sigma)) = measured_speed
                    && (speed < 2.0 * sigma || speed < DEPARTURE_SPEED_FLOOR)
                {
                    notes.push(format!(
                        "vehicles[{i}].departure: the course is measured on a post-impact speed of {speed:.2} ± {sigma:.2} m/s, not clearly above zero; a course is undefined at rest, and below {DEPARTURE_SPEED_FLOOR} m/s its residual is scaled by |v|/{DEPARTURE_SPEED_FLOOR} m/s (docs/evidence.md, \"Near zero speed\")"
                    ));
                }
                add(
                    Observable::Departure { vehicle: i },
                    d,
                    format!("{} departure direction", v.label),
                    format!("vehicles[{i}].departure"),
                    None,
                );
            }
            if let Some(r) = &v.rest {
                // Survey σ and the model's own σ in quadrature
                // (`docs/trajectory.md`, "Rest positions in the fit").
                let k = format!("vehicles[{i}].rest");
                let yaw = model.unused_reason(i, true, 2, v.body.contact.is_some());
                let rows = [
                    (
                        0,
                        Some(r.x),
                        r.model_sigma_position,
                        "x",
                        format!("{k}.position[0]"),
                    ),
                    (
                        1,
                        Some(r.y),
                        r.model_sigma_position,
                        "y",
                        format!("{k}.position[1]"),
                    ),
                    (
                        2,
                        r.heading,
                        r.model_sigma_heading,
                        "heading",
                        format!("{k}.heading"),
                    ),
                ];
                for (axis, m, model_sigma, name, key) in rows {
                    let Some(m) = m else { continue };
                    add(
                        Observable::Rest { vehicle: i, axis },
                        &Measured {
                            value: m.value,
                            sigma: m.sigma.hypot(model_sigma),
                        },
                        format!("{} rest {name}", v.label),
                        key,
                        yaw.as_ref().map(|why| {
                            format!("the trajectory to rest starts from the post-impact yaw rate, which this model does not predict here: {why}")
                        }),
                    );
                }
                // Each surveyed mark point: its offset from the wheel's
                // simulated path, measured 0 (`docs/trajectory.md`, "Tyre
                // marks"), survey and model σ in quadrature.
                for (j, mark) in v.marks.iter().enumerate() {
                    let wheel = crate::case::WHEEL_NAMES[mark.wheel];
                    for q in 0..mark.points.len() {
                        add(
                            Observable::Mark {
                                vehicle: i,
                                mark: j,
                                point: q,
                            },
                            &Measured {
                                value: 0.0,
                                sigma: mark.sigma.hypot(mark.model_sigma),
                            },
                            format!("{} mark {wheel} point {q}", v.label),
                            format!("vehicles[{i}].marks[{j}].points[{q}]"),
                            yaw.as_ref().map(|why| {
                                format!("the trajectory to rest starts from the post-impact yaw rate, which this model does not predict here: {why}")
                            }),
                        );
                    }
                }
                if yaw.is_none() {
                    rest_models[i] = Some(super::rest::RestModel {
                        chassis: v.chassis.expect("validated with [vehicles.rest]"),
                        rest: *r,
                        point_of_impact: case
                            .scene
                            .point_of_impact
                            .expect("validated with [vehicles.rest]"),
                        road: super::rest::Road::of(&case.scene),
                        marks: v.marks.clone(),
                    });
                }
            }
            if let Some(edr) = &ev.edr {
                // The module's point: plan view for the planar model (its
                // contact height enters no formula either).
                let position = edr.position.map(|mut p| {
                    if model == Model::Planar {
                        p.z = 0.0;
                    }
                    p
                });
                let both = edr.delta_v.iter().all(Option::is_some);
                let mut used_at_position = false;
                for (axis, m) in edr.delta_v.iter().enumerate() {
                    let Some(m) = m else { continue };
                    // Off the CG the prediction needs the rotation the
                    // model predicts for this vehicle (`Post::rates`).
                    let missing: Vec<usize> = position
                        .map(|p| rates_needed(axis, &p))
                        .unwrap_or_default()
                        .into_iter()
                        .filter(|&a| probe.after[i].rates[a].is_none())
                        .collect();
                    let reason = (!missing.is_empty()).then(|| {
                        format!(
                            "vehicles[{i}].edr.position puts the recorder off the CG, where its Δv needs the post-impact {} the model does not predict for this vehicle: give vehicles[{i}].contact (the Δv is not taken at the CG instead)",
                            missing
                                .iter()
                                .map(|&a| ROT_AXES[a])
                                .collect::<Vec<_>>()
                                .join(" and ")
                        )
                    });
                    used_at_position |= reason.is_none() && position.is_some();
                    let at = if position.is_some() {
                        " at the module"
                    } else {
                        ""
                    };
                    add(
                        Observable::DeltaV { vehicle: i, axis },
                        m,
                        format!(
                            "{} EDR Δv {}{at}",
                            v.label,
                            ["longitudinal", "lateral"][axis]
                        ),
                        if both {
                            format!("vehicles[{i}].edr.delta_v[{axis}]")
                        } else {
                            format!("vehicles[{i}].edr.delta_v.{}", AXES[axis])
                        },
                        reason,
                    );
                }
                if used_at_position {
                    edr_positions[i] = position;
                }
            }
        }
        // The tyre–road friction of the trajectories to rest: a parameter
        // with its prior where uncertain, fixed where exact.
        if rest_models.iter().any(Option::is_some)
            && let Some(mu) = case.scene.friction
        {
            fixed.road_friction = mu.value;
            if mu.sigma > 0.0 {
                let kind = ParamKind::RoadFriction;
                inner.push(Param {
                    kind,
                    lower: (mu.value - 8.0 * mu.sigma).max(0.02 * mu.value),
                    upper: mu.value + 8.0 * mu.sigma,
                    scan: false,
                });
                measurements.push(Measurement {
                    observable: Observable::Prior(kind),
                    value: mu.value,
                    sigma: mu.sigma,
                    label: "prior on tyre–road friction μ".into(),
                    key: "scene.friction".into(),
                });
            }
        }
        // Deformation energy: the impact dissipates the sum of both vehicles'
        // (a fixed object is rigid: the vehicle's alone, `docs/evidence.md`).
        let movable = case.vehicles.iter().filter(|v| !v.body.fixed).count();
        let energies: Vec<Measured> = case
            .vehicles
            .iter()
            .filter_map(|v| v.evidence.deformation_energy)
            .collect();
        if !energies.is_empty() {
            let value = energies.iter().map(|e| e.value).sum();
            let sigma = energies
                .iter()
                .map(|e| e.sigma * e.sigma)
                .sum::<f64>()
                .sqrt();
            let key = case
                .vehicles
                .iter()
                .enumerate()
                .filter(|(_, v)| v.evidence.deformation_energy.is_some())
                .map(|(i, v)| {
                    if v.evidence.ees.is_some() {
                        format!("vehicles[{i}].ees")
                    } else {
                        format!("vehicles[{i}].deformation_energy")
                    }
                })
                .collect::<Vec<_>>()
                .join(" + ");
            let label = "energy dissipated (crush)".to_string();
            // The rotational energy after the impact: known contact points,
            // or lines of action that predict every rate the model has.
            let contacts = (0..2).all(|i| {
                case.vehicles[i].body.knows_contact()
                    || fixed.lines[i] == Some(LineForm::Full)
                    || (model == Model::Planar && fixed.lines[i].is_some())
            });
            let reason = if energies.len() < movable {
                Some("the energy dissipated is the sum of both vehicles' deformation energies: give ees or deformation_energy for both".to_string())
            } else if !contacts {
                Some(
                    "the rotational energy after the impact needs both vehicles' contact points, or all three rates of a vehicle without one"
                        .to_string(),
                )
            } else if !matches!(model, Model::Rigid3d | Model::Planar) {
                Some("energy is compared with rigid3d and planar only (the seed's ntb-ratio does not conserve momentum, so its energy balance has no meaning)".to_string())
            } else {
                None
            };
            match reason {
                Some(reason) => unused.push(Unused {
                    label,
                    key,
                    value,
                    reason,
                }),
                None => measurements.push(Measurement {
                    observable: Observable::EnergyDissipated,
                    value,
                    sigma,
                    label,
                    key,
                }),
            }
        }
        let contacts = case.vehicles.iter().all(|v| v.body.knows_contact());
        let restitution_bounds = match (case.impact.restitution, contacts) {
            (_, false) => {
                if let Some(r) = case.impact.restitution {
                    let value = match r {
                        Restitution::Known(e) => e,
                        Restitution::Bounds { min, .. } => min,
                        Restitution::Measured(m) => m.value,
                    };
                    unused.push(Unused {
                        label: "restitution at O".into(),
                        key: "impact.restitution".into(),
                        value,
                        reason: "restitution at O needs both vehicles' contact points".into(),
                    });
                }
                None
            }
            (Some(Restitution::Known(e)), true) => Some((e, e)),
            (Some(Restitution::Bounds { min, max }), true) => Some((min, max)),
            (Some(Restitution::Measured(m)), true) => {
                measurements.push(Measurement {
                    observable: Observable::Restitution,
                    value: m.value,
                    sigma: m.sigma,
                    label: "restitution at O".into(),
                    key: "impact.restitution".into(),
                });
                Some((0.0, 1.0))
            }
            // Physics: 0 ≤ e ≤ 1 whenever restitution is defined.
            (None, true) => Some((0.0, 1.0)),
        };
        let critical_bounds = match (model, restitution_bounds) {
            (Model::Planar, Some(_)) => {
                if let Some(RatioOfCritical::Measured(m)) = case.impact.impulse_ratio_of_critical {
                    measurements.push(Measurement {
                        observable: Observable::RatioOfCritical,
                        value: m.value,
                        sigma: m.sigma,
                        label: "μ/μ₀ at the impact centre".into(),
                        key: "impact.impulse_ratio_of_critical".into(),
                    });
                }
                Some(
                    case.impact
                        .impulse_ratio_of_critical
                        .map_or((0.0, 1.0), |r| r.bounds()),
                )
            }
            (Model::Planar, None) => {
                if let Some(r) = case.impact.impulse_ratio_of_critical {
                    unused.push(Unused {
                        label: "impulse ratio of critical μ/μ₀".into(),
                        key: "impact.impulse_ratio_of_critical".into(),
                        value: r.bounds().0,
                        reason: "μ/μ₀ at the impact centre needs both vehicles' contact points"
                            .into(),
                    });
                }
                None
            }
            _ => None,
        };
        // Known-but-uncertain inputs (`docs/uncertainty.md`): a Gaussian one is
        // a parameter with a prior (one more measurement); a uniform one is
        // held at its midpoint and its variance propagated.
        let mut uniform = Vec::new();
        let mut normal_inputs = Vec::new();
        for u in &case.uncertain {
            let kind = match u.key {
                InputKey::Mass(i) => Some(ParamKind::Mass(i)),
                InputKey::Inertia(i, a) => Some(ParamKind::Inertia(i, a)),
                InputKey::Contact(i, a) => Some(ParamKind::Contact(i, a)),
                InputKey::Speed(i) => Some(ParamKind::Speed(i)),
                InputKey::Heading(i) => Some(ParamKind::Heading(i)),
                InputKey::Normal => Some(ParamKind::Normal),
                InputKey::Friction => None,
            };
            match (u.spread, kind) {
                (Spread::Uniform { lo, hi }, kind) => uniform.push(UniformInput {
                    kind,
                    key: u.key,
                    lo,
                    hi,
                }),
                (Spread::Normal { sigma }, None) => normal_inputs.push(NormalInput {
                    key: u.key,
                    value: u.nominal,
                    sigma,
                }),
                (Spread::Normal { sigma }, Some(kind)) => {
                    let mut lower = u.nominal - 8.0 * sigma;
                    if matches!(kind, ParamKind::Mass(_) | ParamKind::Inertia(..)) {
                        lower = lower.max(1e-3 * u.nominal);
                    }
                    let param = Param {
                        kind,
                        lower,
                        upper: u.nominal + 8.0 * sigma,
                        scan: false,
                    };
                    // Speeds are inner (the predictions are linear in them); the rest outer.
                    if matches!(kind, ParamKind::Speed(_)) {
                        inner.insert(0, param);
                    } else {
                        outer.push(param);
                    }
                    measurements.push(Measurement {
                        observable: Observable::Prior(kind),
                        value: u.nominal,
                        sigma,
                        label: format!("prior on {}", u.key.key()),
                        key: u.key.key(),
                    });
                }
            }
        }
        let prior = |m: Option<Measured>, observable: Observable, label: &str, key: &str| {
            m.map(|m| Measurement {
                observable,
                value: m.value,
                sigma: m.sigma,
                label: label.into(),
                key: key.into(),
            })
        };
        measurements.extend(prior(
            case.priors.theta,
            Observable::Theta,
            "prior on θ = S_n/S_t",
            "priors.theta",
        ));
        measurements.extend(prior(
            case.priors.theta_b,
            Observable::ThetaB,
            "prior on θ_b = S_b/S_t",
            "priors.theta_b",
        ));
        if let Some(m) = case.priors.impulse {
            if cartesian || inner.iter().any(|p| p.kind == ParamKind::Magnitude) {
                measurements.extend(prior(
                    Some(m),
                    Observable::ImpulseMagnitude,
                    "prior on |S|",
                    "priors.impulse",
                ));
            } else {
                unused.push(Unused {
                    label: "prior on |S|".into(),
                    key: "priors.impulse".into(),
                    value: m.value,
                    reason: "|S| is fixed in this model".into(),
                });
            }
        }
        if let Some(m) = case.priors.restitution {
            if restitution_bounds.is_some() {
                measurements.extend(prior(
                    Some(m),
                    Observable::Restitution,
                    "prior on restitution at O",
                    "priors.restitution",
                ));
            } else {
                unused.push(Unused {
                    label: "prior on restitution at O".into(),
                    key: "priors.restitution".into(),
                    value: m.value,
                    reason: "restitution at O needs both vehicles' contact points".into(),
                });
            }
        }
        // Measured rates the model does not predict still carry energy.
        let mut unpredicted_rotation = 0.0;
        for (i, v) in case.vehicles.iter().enumerate() {
            let Some(after) = &v.after else { continue };
            let rates: Vec<(usize, f64)> = match &after.angular_velocity {
                AngularVelocity::None => vec![],
                AngularVelocity::Yaw(m) => vec![(2, m.value)],
                AngularVelocity::Full(ms) => ms.iter().map(|m| m.value).enumerate().collect(),
            };
            for (axis, w) in rates {
                if model
                    .unused_reason(
                        i,
                        true,
                        axis,
                        v.body.contact.is_some() || fixed.lines[i].is_some(),
                    )
                    .is_some()
                {
                    unpredicted_rotation += 0.5 * v.body.inertia[axis] * w * w;
                }
            }
        }
        if unpredicted_rotation > 0.0 && model != Model::NtbSame {
            notes.push(format!(
                "the measured post-impact rotation the model does not predict carries {:.1} kJ; the energy balance (no kinetic energy gained) counts it",
                unpredicted_rotation / 1e3
            ));
        }
        Ok(Self {
            model,
            bodies: [case.vehicles[0].body, case.vehicles[1].body],
            labels: [
                case.vehicles[0].label.clone(),
                case.vehicles[1].label.clone(),
            ],
            normal: case.impact.normal,
            fixed,
            outer,
            inner,
            measurements,
            unused,
            restitution_bounds,
            critical_bounds,
            friction: case.impact.friction,
            line_regions,
            cartesian,
            notes,
            uniform,
            normal_inputs,
            unpredicted_rotation,
            edr_positions,
            rest_models,
            held_azimuth: None,
        })
    }

    /// Whether the prediction of `o` is affine in the inner block for fixed
    /// outer parameters ([`Observable::is_affine`]); in the Cartesian
    /// parameterisation |S| = ‖S‖ and the ratios θ, θ_b are not.
    pub fn is_affine(&self, o: Observable) -> bool {
        o.is_affine()
            && !(self.cartesian
                && matches!(
                    o,
                    Observable::ImpulseMagnitude | Observable::Theta | Observable::ThetaB
                ))
    }

    /// Whether |S| is estimated (an inner unknown, or ‖S‖ of the Cartesian one).
    pub fn estimates_magnitude(&self) -> bool {
        self.cartesian || self.inner.iter().any(|p| p.kind == ParamKind::Magnitude)
    }

    /// The same problem with the impulse direction as outer unknowns φ, ψ
    /// and |S| inner, as in the angular parameterisation; itself where it
    /// is already so. For profiles of the direction (θ = cot φ), which hold
    /// an angle.
    pub fn angular(&self) -> Problem {
        if !self.cartesian {
            return self.clone();
        }
        if let Some(phi) = self.held_azimuth {
            let mut free = self.clone();
            free.held_azimuth = None;
            return free.angular().with_fixed(ParamKind::Azimuth, phi);
        }
        let mut p = self.clone();
        p.cartesian = false;
        match p
            .inner
            .iter()
            .position(|q| matches!(q.kind, ParamKind::Impulse(_)))
        {
            Some(at) => {
                p.inner.retain(|q| !matches!(q.kind, ParamKind::Impulse(_)));
                p.inner.insert(at, magnitude_param());
            }
            None => p.inner.push(magnitude_param()),
        }
        let at = p
            .outer
            .iter()
            .position(|q| !matches!(q.kind, ParamKind::Heading(_)))
            .unwrap_or(p.outer.len());
        for (j, a) in angle_params(self.model).into_iter().enumerate() {
            p.outer.insert(at + j, a);
        }
        p
    }

    /// The translational part of a problem whose lines of action are
    /// fitted, in the Cartesian form: the same unknowns and measurements
    /// without the fitted lines (their angular impulses and the rates that
    /// only they predict), the measured energy of those rates counted as
    /// rotation the model does not predict. Its momentum balance is linear
    /// in (speeds, S) at fixed headings, so it is solved with only the
    /// headings outer; its minima are the physics starts of the full
    /// search (`outer::physics_starts`, `docs/inverse.md`, "Starts from the
    /// momentum balance"). `None` where it does not apply: no fitted line,
    /// a model other than `rigid3d`, the direction or |S| held, rest poses,
    /// or a measurement the Cartesian form would have to search for
    /// (scene evidence, θ priors, crush energy), whose branches the angular
    /// grid covers.
    pub fn translational(&self) -> Option<Problem> {
        let has_line = self.fixed.lines.iter().any(Option::is_some);
        let direction_free = [ParamKind::Azimuth, ParamKind::Elevation]
            .iter()
            .all(|k| self.outer.iter().any(|p| p.kind == *k));
        if !has_line
            || self.cartesian
            || self.model != Model::Rigid3d
            || !direction_free
            || self.held_azimuth.is_some()
            || !self.inner.iter().any(|p| p.kind == ParamKind::Magnitude)
            || self.rest_models.iter().any(Option::is_some)
        {
            return None;
        }
        let lines = self.fixed.lines;
        let mut p = self.clone();
        let mut removed_energy = 0.0;
        p.measurements.retain(|m| match m.observable {
            Observable::AngularVelocity { vehicle, axis } if lines[vehicle].is_some() => {
                removed_energy += 0.5 * self.fixed.bodies[vehicle].inertia[axis] * m.value.powi(2);
                false
            }
            _ => true,
        });
        let allowed = p.measurements.iter().all(|m| {
            matches!(
                m.observable,
                Observable::Velocity { .. }
                    | Observable::AngularVelocity { .. }
                    | Observable::ImpulseMagnitude
                    | Observable::DeltaV { .. }
                    | Observable::Prior(_)
            )
        });
        if !allowed {
            return None;
        }
        p.unpredicted_rotation += removed_energy;
        p.fixed.lines = [None; 2];
        p.fixed.angular_impulses = [[0.0; 2]; 2];
        p.line_regions = [None; 2];
        for (i, line) in lines.iter().enumerate() {
            // The module's Δv off the CG needs the rotation the line predicts:
            // the twin takes the CG's (a start, refined on the full problem).
            if line.is_some() {
                p.edr_positions[i] = None;
            }
        }
        p.inner
            .retain(|q| !matches!(q.kind, ParamKind::AngularImpulse(..)));
        p.outer
            .retain(|q| !matches!(q.kind, ParamKind::Azimuth | ParamKind::Elevation));
        let at = p
            .inner
            .iter()
            .position(|q| q.kind == ParamKind::Magnitude)?;
        p.inner.remove(at);
        for (j, param) in impulse_params(self.model).into_iter().enumerate() {
            p.inner.insert(at + j, param);
        }
        p.cartesian = true;
        Some(p)
    }

    /// The outer and inner values of state `s` for this problem's unknowns.
    pub fn values(&self, s: &State) -> (Vec<f64>, Vec<f64>) {
        (
            self.outer.iter().map(|q| s.get(q.kind)).collect(),
            self.inner.iter().map(|q| s.get(q.kind)).collect(),
        )
    }

    /// The unknown of kind `kind` with its bounds, where it is one.
    pub fn param(&self, kind: ParamKind) -> Option<&Param> {
        self.outer
            .iter()
            .chain(&self.inner)
            .find(|p| p.kind == kind)
    }

    /// Whether the Cartesian form can hold the impulse azimuth by rows of
    /// its inner block ([`Problem::held_azimuth`]): S_n and S_t are inner
    /// unknowns. Elsewhere a profile of θ runs on [`Problem::angular`].
    pub fn can_hold_azimuth(&self) -> bool {
        self.cartesian
            && [0, 1]
                .iter()
                .all(|a| self.inner.iter().any(|q| q.kind == ParamKind::Impulse(*a)))
    }

    /// The same problem with parameter `kind` held at `value` (for profiles;
    /// the azimuth of a Cartesian problem only where
    /// [`Problem::can_hold_azimuth`]).
    pub fn with_fixed(&self, kind: ParamKind, value: f64) -> Problem {
        let mut p = self.clone();
        if self.cartesian && kind == ParamKind::Azimuth {
            // The direction is not an unknown of the Cartesian form: held
            // by two rows of the inner block.
            p.held_azimuth = Some(value);
            return p;
        }
        p.outer.retain(|q| q.kind != kind);
        p.inner.retain(|q| q.kind != kind);
        p.fixed.set(kind, value);
        p
    }

    /// The state with the outer and inner unknowns set.
    pub fn state(&self, outer: &[f64], inner: &[f64]) -> State {
        let mut s = self.fixed;
        // Cartesian impulse components are gathered and set once: each
        // `State::set` of one goes through |S|, φ, ψ (two atan2, a sincos),
        // which the search calls for every component of every evaluation.
        let mut ntb: Option<nalgebra::Vector3<f64>> = None;
        for (p, v) in self
            .outer
            .iter()
            .zip(outer)
            .chain(self.inner.iter().zip(inner))
        {
            match p.kind {
                ParamKind::Impulse(a) => ntb.get_or_insert_with(|| s.impulse().ntb)[a] = *v,
                kind => s.set(kind, *v),
            }
        }
        if let Some(ntb) = ntb {
            s.set_impulse(ntb);
        }
        s
    }

    /// The collision frame for a state (`docs/conventions.md`, "Collision frame").
    pub fn frame(&self, s: &State) -> CollisionFrame {
        match s.normal {
            Some(n) => CollisionFrame::new(n),
            None => CollisionFrame::along_vehicle2(s.headings[1]),
        }
    }

    /// The model's outcome at a state.
    pub fn outcome(&self, s: &State) -> Outcome {
        model::evaluate(self.model, self.frame(s), s)
    }

    /// The impulse on vehicle 2 in n/t/b (N·s) as the model applies it.
    pub fn impulse_on_vehicle2(&self, s: &State) -> nalgebra::Vector3<f64> {
        let o = self.outcome(s);
        o.frame.to_ntb(&o.received[1])
    }

    /// The impulse on vehicle 2 for |S| = 1, n/t/b.
    pub fn impulse_direction(&self, s: &State) -> nalgebra::Vector3<f64> {
        let mut unit = *s;
        unit.magnitude = 1.0;
        self.impulse_on_vehicle2(&unit)
    }

    /// Kinetic energy before minus after (J), the post-impact rotation
    /// counted where the model predicts it and, where it does not, as
    /// measured ([`Problem::unpredicted_rotation`]); rotation neither
    /// predicted nor measured is left out, so this bounds what is dissipated
    /// from above. A collision cannot gain energy, so the fit keeps it ≥ 0
    /// (`docs/inverse.md`, "Constraints"). `None` for the seed's printed
    /// `ntb-ratio`, which does not conserve momentum.
    pub fn energy_balance(&self, s: &State) -> Option<f64> {
        (self.model != Model::NtbSame)
            .then(|| energy_balance(&self.outcome(s)) - self.unpredicted_rotation)
    }

    /// Kinetic energy before the impact (J), both vehicles.
    pub fn energy_before(&self, s: &State) -> f64 {
        (0..2)
            .map(|i| 0.5 * s.bodies[i].mass * s.speeds[i] * s.speeds[i])
            .sum()
    }

    /// Vehicle `i`'s fitted line of action at state `s`, where it is
    /// fitted ([`State::lines`]): the impulse it receives and the angular
    /// impulse `L` about its CG (body frame), with the CG's foot on the 3-D
    /// line `S × L/|S|²` ([`LineForm::Full`]) and the plan-view line's
    /// signed distance from the CG `L_z/|S_h|`, positive to the left of S
    /// (as `validate` reports it, `docs/validate.md`).
    pub fn fitted_line(&self, s: &State, i: usize) -> Option<FittedLine> {
        let form = s.lines[i]?;
        let f = self.frame(s);
        let received = frame::to_body(s.headings[i], &self.outcome(s).received[i]);
        let [p, q] = s.angular_impulses[i];
        let l = match form {
            LineForm::Yaw => nalgebra::Vector3::new(f64::NAN, f64::NAN, p),
            LineForm::Full => {
                let u = model::received_direction(self.model, &f, s, i)?;
                let (e1, e2) = model::line_basis(&u);
                e1 * p + e2 * q
            }
        };
        let sh = received.x.hypot(received.y);
        let s2 = received.norm_squared();
        Some(FittedLine {
            form,
            impulse_body: received,
            angular_impulse: l,
            plan_offset: (sh > 0.0).then(|| l.z / sh),
            foot: (form == LineForm::Full && s2 > 0.0).then(|| received.cross(&l) / s2),
        })
    }

    /// Restitution at O, `e = −w'/w`, where defined.
    pub fn restitution(&self, s: &State) -> Option<f64> {
        let (w, w_after) = self.outcome(s).closing()?;
        Some(-w_after / w)
    }

    /// The prediction of every used measurement at state `s`.
    pub fn predict(&self, s: &State) -> DVector<f64> {
        self.predict_rows(s, Rows::All)
    }

    /// [`Self::residuals`] with the rest poses from the straight-line
    /// stand-in ([`super::rest::RestModel::straight_line`]) instead of the
    /// trajectories: what the outer search's stand-in stage minimises.
    pub fn residuals_stand_in(&self, s: &State) -> DVector<f64> {
        (self.predict_rows(s, Rows::StandIn) - self.measured()).component_div(&self.sigmas())
    }

    /// [`Self::predict`] with the rows chosen by `rows`. A vehicle's rest
    /// pose is simulated once for its x, y and heading rows.
    fn predict_rows(&self, s: &State, rows: Rows) -> DVector<f64> {
        let o = self.outcome(s);
        let closing = o.closing();
        // Ground to each vehicle's pre-impact body frame, once per vehicle
        // (`frame::to_body`), for its body-frame velocity and delta-v rows.
        let to_body = [0, 1].map(|i| frame::body_to_ground(o.before[i].heading).transpose());
        // Per vehicle: the rest pose and the mark offsets of one run.
        let poses: [std::cell::OnceCell<super::rest::Values>; 2] = Default::default();
        let simulated = |vehicle: usize| {
            poses[vehicle].get_or_init(|| {
                let v = o.after[vehicle].motion.velocity;
                let w = o.after[vehicle].rates[2].unwrap_or(f64::NAN);
                let input = [v.x, v.y, w, s.road_friction];
                let (body, h) = (&s.bodies[vehicle], s.headings[vehicle]);
                match (rows, &self.rest_models[vehicle]) {
                    (Rows::StandIn, Some(r)) => {
                        let p = r.stand_in_prediction(body, h, input);
                        (p.pose, p.marks)
                    }
                    (_, Some(r)) => r.prediction_value(body, h, input),
                    (_, None) => ([f64::NAN; 3], Vec::new()),
                }
            })
        };
        DVector::from_iterator(
            self.measurements.len(),
            self.measurements.iter().map(|m| match m.observable {
                o if rows == Rows::Affine && !self.is_affine(o) => m.value,
                Observable::Velocity {
                    vehicle,
                    frame: f,
                    axis,
                } => {
                    let v = o.after[vehicle].motion.velocity;
                    match f {
                        VelocityFrame::Ground => v[axis],
                        VelocityFrame::Body => (to_body[vehicle] * v)[axis],
                    }
                }
                Observable::AngularVelocity { vehicle, axis } => {
                    o.after[vehicle].rates[axis].unwrap_or(f64::NAN)
                }
                Observable::ImpulseMagnitude => s.magnitude,
                Observable::Restitution => closing.map_or(f64::NAN, |(w, wa)| -wa / w),
                Observable::RatioOfCritical => self
                    .planar_coefficients(s)
                    .and_then(|c| c.ratio_of_critical)
                    .unwrap_or(f64::NAN),
                // The ratios of a unit impulse: defined even where |S| = 0
                // (the inner block's affine map evaluates there).
                Observable::Theta => {
                    let v = self.impulse_direction(s);
                    v.x / v.y
                }
                Observable::ThetaB => {
                    let v = self.impulse_direction(s);
                    v.z / v.y
                }
                Observable::Prior(k) => s.get(k),
                Observable::RunoutDistance { vehicle } => runout::distance(
                    horizontal_speed(&o.after[vehicle].motion.velocity),
                    s.decelerations[vehicle],
                ),
                Observable::RotationToRest { vehicle } => runout::rotation(
                    horizontal_speed(&o.after[vehicle].motion.velocity),
                    o.after[vehicle].rates[2].unwrap_or(f64::NAN),
                    s.decelerations[vehicle],
                ),
                Observable::Departure { vehicle } => {
                    let v = o.after[vehicle].motion.velocity;
                    departure_prediction(v.x, v.y, m.value)
                }
                Observable::DeltaV { vehicle, axis } => {
                    let dv = o.after[vehicle].motion.velocity - o.before[vehicle].velocity;
                    let dv = to_body[vehicle] * dv;
                    match self.edr_positions[vehicle] {
                        None => dv[axis],
                        Some(p) => {
                            // Assembled only where the rates it needs are predicted.
                            let w0 = o.before[vehicle].angular_velocity.unwrap_or_default();
                            let needed = rates_needed(axis, &p);
                            let dw = nalgebra::Vector3::from_fn(|a, _| {
                                if needed.contains(&a) {
                                    o.after[vehicle].rates[a].unwrap_or(f64::NAN) - w0[a]
                                } else {
                                    0.0
                                }
                            });
                            point_delta_v(&dv, &dw, &p)[axis]
                        }
                    }
                }
                Observable::HorizontalSpeed { vehicle } => {
                    horizontal_speed(&o.after[vehicle].motion.velocity)
                }
                // Assembled only where every post-impact rate is predicted.
                Observable::EnergyDissipated => energy_balance(&o),
                Observable::Rest { vehicle, axis } => {
                    rest_prediction(simulated(vehicle).0, axis, m.value)
                }
                Observable::Mark {
                    vehicle,
                    mark,
                    point,
                } => simulated(vehicle)
                    .1
                    .get(mark)
                    .and_then(|p| p.get(point))
                    .copied()
                    .unwrap_or(f64::NAN),
            }),
        )
    }

    /// Measured values.
    pub fn measured(&self) -> DVector<f64> {
        DVector::from_iterator(
            self.measurements.len(),
            self.measurements.iter().map(|m| m.value),
        )
    }

    /// Standard deviations.
    pub fn sigmas(&self) -> DVector<f64> {
        DVector::from_iterator(
            self.measurements.len(),
            self.measurements.iter().map(|m| m.sigma),
        )
    }

    /// Normalised residuals `(predicted − measured) / σ` at state `s`.
    pub fn residuals(&self, s: &State) -> DVector<f64> {
        (self.predict(s) - self.measured()).component_div(&self.sigmas())
    }

    /// An affine map of the inner block, `f(q) = g·q + c`, found by evaluating
    /// `f` at `q = 0` and the unit vectors (exact for an affine `f`).
    pub(crate) fn affine_map<const N: usize>(
        &self,
        outer: &[f64],
        f: impl Fn(&State) -> [f64; N],
    ) -> [(DVector<f64>, f64); N] {
        let k = self.inner.len();
        let zero = vec![0.0; k];
        let c = f(&self.state(outer, &zero));
        let cols: Vec<[f64; N]> = (0..k)
            .map(|j| {
                let mut e = zero.clone();
                e[j] = 1.0;
                f(&self.state(outer, &e))
            })
            .collect();
        std::array::from_fn(|r| {
            (
                DVector::from_iterator(k, cols.iter().map(|col| col[r] - c[r])),
                c[r],
            )
        })
    }

    /// For fixed outer parameters, the predictions as an affine map of the
    /// inner block: `predict = A q + c`. Exact for the measurements that are
    /// affine in it ([`Observable::is_affine`]: the models are linear in the
    /// speeds and |S| once headings and impulse direction are fixed); the
    /// columns are found by evaluating the forward model, so the physics is
    /// written once. The other rows (restitution, run-out, rotation,
    /// departure, energy) are zero with `c` at the measured value, so they do
    /// not count here: the Gauss–Newton inner solve linearises them
    /// (`evidence::InnerMaps`, crate-internal, `docs/inverse.md`).
    pub fn inner_affine(&self, outer: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
        let k = self.inner.len();
        let zero = vec![0.0; k];
        let mut c = self.predict_rows(&self.state(outer, &zero), Rows::Affine);
        let mut a = DMatrix::zeros(self.measurements.len(), k);
        for j in 0..k {
            let mut e = zero.clone();
            e[j] = 1.0;
            let col = self.predict_rows(&self.state(outer, &e), Rows::Affine) - &c;
            a.set_column(j, &col);
        }
        for (r, m) in self.measurements.iter().enumerate() {
            if !self.is_affine(m.observable) {
                a.row_mut(r).fill(0.0);
                c[r] = m.value;
            }
        }
        (a, c)
    }

    /// The affine maps of `w` and `w'` over the inner block (NaN without contact points).
    pub fn closing_affine(&self, outer: &[f64]) -> [(DVector<f64>, f64); 2] {
        self.affine_map(outer, |s| match self.outcome(s).closing() {
            Some((w, wa)) => [w, wa],
            None => [f64::NAN; 2],
        })
    }

    /// Whether any measurement needs the Gauss–Newton linearisation of the inner block.
    pub fn has_nonlinear_inner(&self) -> bool {
        self.measurements
            .iter()
            .any(|m| !self.is_affine(m.observable))
    }

    /// The restitution constraints as inner rows `g·q ≤ h` (`docs/inverse.md`):
    /// `w ≤ 0`, `w' + e_min w ≥ 0`, `w' + e_max w ≤ 0`; for a restitution
    /// given as a number, `w ≤ 0` and the equality `w' + e w = 0`.
    pub fn inner_constraints(&self, outer: &[f64]) -> Vec<(ConstraintKind, InnerConstraint)> {
        let mut rows = self.restitution_rows(outer);
        if self.line_regions.iter().any(Option::is_some) {
            rows.extend(self.line_rows(outer));
        }
        if self.critical_bounds.is_some() {
            let planar = self.critical_rows(outer, &rows);
            rows.extend(planar);
        }
        if let Some(phi) = self.held_azimuth {
            rows.extend(self.held_azimuth_rows(phi));
        }
        if let (Model::Planar, Some(mu)) = (self.model, self.friction) {
            let [(g, c)] = self.affine_map(outer, |s| {
                let n = self.impulse_on_vehicle2(s);
                [n.y]
            });
            let [(gn, cn)] = self.affine_map(outer, |s| [self.impulse_on_vehicle2(s).x]);
            for side in [1.0, -1.0] {
                rows.push((
                    ConstraintKind::FrictionCap(side),
                    InnerConstraint {
                        name: format!(
                            "friction cap {}S_t ≤ {mu} S_n",
                            if side > 0.0 { "" } else { "−" }
                        ),
                        g: &g * side - &gn * mu,
                        h: -(side * c - mu * cn),
                        equality: false,
                    },
                ));
            }
        }
        rows
    }

    /// The rows holding the Cartesian impulse at azimuth `phi` (rad,
    /// φ = atan2(S_t, S_n), [`State::set_impulse`]): on the half-line of
    /// that direction in the n–t plane, S_b free.
    fn held_azimuth_rows(&self, phi: f64) -> Vec<(ConstraintKind, InnerConstraint)> {
        let k = self.inner.len();
        let at = |a: usize| {
            self.inner
                .iter()
                .position(|q| q.kind == ParamKind::Impulse(a))
        };
        let (Some(n), Some(t)) = (at(0), at(1)) else {
            return vec![];
        };
        let (sin, cos) = phi.sin_cos();
        let row = |gn: f64, gt: f64| {
            let mut g = DVector::zeros(k);
            g[n] = gn;
            g[t] = gt;
            g
        };
        vec![
            (
                ConstraintKind::AzimuthHeld,
                InnerConstraint {
                    name: format!("impulse azimuth φ = {:.4}°", phi.to_degrees()),
                    g: row(-sin, cos),
                    h: 0.0,
                    equality: true,
                },
            ),
            (
                ConstraintKind::AzimuthSide,
                InnerConstraint {
                    name: format!("impulse on the side of φ = {:.4}°", phi.to_degrees()),
                    g: row(-cos, -sin),
                    h: 0.0,
                    equality: false,
                },
            ),
        ]
    }

    /// The rows that keep vehicle `i`'s fitted line of action within its
    /// region ([`LineRegion`]), as coefficients `(c_P, c_Q, c_S)` of
    /// `c_P P + c_Q Q + c_S |S_i| ≤ 0` over its angular-impulse unknowns
    /// (P, Q; `L_z` and 0 for [`LineForm::Yaw`]) and the magnitude of the
    /// impulse it receives (`docs/inverse.md`, "Line of action from the
    /// rotations"). They depend on the impulse direction only, so for fixed
    /// outer parameters they are linear rows of the inner block.
    ///
    /// With `L = r × S`, `S = |S| u`, a point r lies on the line where its
    /// part across S, `(a, b) = (r·e₁, r·e₂)`, is `(−Q, P)/|S|`
    /// ([`super::model::line_basis`]). The line crosses the region where
    /// that point lies in the region's projection along u: a convex polygon
    /// for a box (the hull of its eight corners), a strip `a ∈ [a_min,
    /// a_max]` for the outline, whose height is unbounded. In plan view
    /// (yaw form) `L_z = |S| r·w` with `w = (u_y, −u_x, 0)`, so `L_z/|S|`
    /// lies between the corners' least and greatest `c·w`.
    pub fn line_region_rows(&self, s: &State, i: usize) -> Vec<[f64; 3]> {
        let (Some(form), Some(region)) = (s.lines[i], self.line_regions[i]) else {
            return vec![];
        };
        let f = self.frame(s);
        let Some(u) = model::received_direction(self.model, &f, s, i) else {
            return vec![];
        };
        let corners = match region {
            // A box thinner than 1 mm is widened to 1 mm, so that its
            // projection has an interior for every direction.
            LineRegion::Box { min, max } => {
                let pad = (nalgebra::Vector3::repeat(1e-3) - (max - min)).map(|d| 0.5 * d.max(0.0));
                LineRegion::Box {
                    min: min - pad,
                    max: max + pad,
                }
                .corners()
            }
            outline => outline.corners(),
        };
        let range = |w: &nalgebra::Vector3<f64>| {
            corners
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), c| {
                    let x = c.dot(w);
                    (lo.min(x), hi.max(x))
                })
        };
        match (form, region) {
            (LineForm::Yaw, _) => {
                let (lo, hi) = range(&nalgebra::Vector3::new(u.y, -u.x, 0.0));
                vec![[1.0, 0.0, -hi], [-1.0, 0.0, lo]]
            }
            (LineForm::Full, LineRegion::Outline { .. }) => {
                let (e1, _) = model::line_basis(&u);
                let (lo, hi) = range(&e1);
                // a = −Q/|S| ∈ [lo, hi].
                vec![[0.0, -1.0, -hi], [0.0, 1.0, lo]]
            }
            (LineForm::Full, LineRegion::Box { .. }) => {
                let (e1, e2) = model::line_basis(&u);
                let points: Vec<(f64, f64)> =
                    corners.iter().map(|c| (c.dot(&e1), c.dot(&e2))).collect();
                let hull = convex_hull(points);
                (0..hull.len())
                    .map(|j| {
                        let (p, q) = (hull[j], hull[(j + 1) % hull.len()]);
                        // Counter-clockwise: the outward normal is (dy, −dx).
                        let (na, nb) = (q.1 - p.1, p.0 - q.0);
                        // na a + nb b ≤ n·p with (a, b) = (−Q, P)/|S|.
                        [nb, -na, -(na * p.0 + nb * p.1)]
                    })
                    .collect()
            }
        }
    }

    /// The region rows of every fitted line of action as inner rows.
    fn line_rows(&self, outer: &[f64]) -> Vec<(ConstraintKind, InnerConstraint)> {
        let s0 = self.state(outer, &[]);
        let mut rows = Vec::new();
        for i in 0..2 {
            for (row, c) in self.line_region_rows(&s0, i).into_iter().enumerate() {
                let [(g, k)] = self.affine_map(outer, |s| [line_row_value(self, s, i, &c)]);
                rows.push((
                    ConstraintKind::LineRegion { vehicle: i, row },
                    InnerConstraint {
                        name: format!(
                            "line of action of {} within its {}",
                            self.labels[i],
                            match self.line_regions[i] {
                                Some(LineRegion::Box { .. }) => "contact box",
                                _ => "outline",
                            }
                        ),
                        g,
                        h: -k,
                        equality: false,
                    },
                ));
            }
        }
        rows
    }

    /// Restitution rows of [`Problem::inner_constraints`].
    fn restitution_rows(&self, outer: &[f64]) -> Vec<(ConstraintKind, InnerConstraint)> {
        let Some((emin, emax)) = self.restitution_bounds else {
            return vec![];
        };
        let [(gw, cw), (gwa, cwa)] = self.closing_affine(outer);
        let approach = (
            ConstraintKind::Approach,
            InnerConstraint {
                name: "contact points approach (w ≤ 0)".into(),
                g: gw.clone(),
                h: -cw,
                equality: false,
            },
        );
        if emin == emax {
            // A restitution given as a number: one equality row
            // `w' + e w = 0`, not two opposed inequalities (an empty
            // interior, which an interior-point solver cannot enter).
            return vec![
                approach,
                (
                    ConstraintKind::RestitutionMin(emin),
                    InnerConstraint {
                        name: format!("restitution = {emin}"),
                        g: &gwa + &gw * emin,
                        h: -(cwa + emin * cw),
                        equality: true,
                    },
                ),
            ];
        }
        vec![
            approach,
            (
                ConstraintKind::RestitutionMin(emin),
                InnerConstraint {
                    name: format!("restitution ≥ {emin}"),
                    g: -(&gwa + &gw * emin),
                    h: cwa + emin * cw,
                    equality: false,
                },
            ),
            (
                ConstraintKind::RestitutionMax(emax),
                InnerConstraint {
                    name: format!("restitution ≤ {emax}"),
                    g: &gwa + &gw * emax,
                    h: -(cwa + emax * cw),
                    equality: false,
                },
            ),
        ]
    }

    /// The value of an inner constraint as a function of the full state,
    /// zero on its boundary (for the covariance on the constraint surface).
    pub fn constraint_value(&self, kind: ConstraintKind, s: &State) -> f64 {
        let (w, wa) = self.outcome(s).closing().unwrap_or((f64::NAN, f64::NAN));
        let slip = || {
            let [wn, wt, wna, wta] = self.plan_view_slip(s).unwrap_or([f64::NAN; 4]);
            (wta, wt + self.compliance_ratio(s) * (wna - wn))
        };
        match kind {
            ConstraintKind::Approach => w,
            ConstraintKind::RestitutionMin(e) | ConstraintKind::RestitutionMax(e) => wa + e * w,
            ConstraintKind::CriticalMax(f, sigma) => {
                let (wta, w0) = slip();
                sigma * (wta - (1.0 - f) * w0)
            }
            ConstraintKind::CriticalMin(f, sigma) => {
                let (wta, w0) = slip();
                sigma * ((1.0 - f) * w0 - wta)
            }
            ConstraintKind::SlipSide(sigma) => sigma * slip().1,
            ConstraintKind::AzimuthHeld | ConstraintKind::AzimuthSide => {
                let v = self.impulse_on_vehicle2(s);
                let (sin, cos) = self.held_azimuth.unwrap_or(f64::NAN).sin_cos();
                if kind == ConstraintKind::AzimuthHeld {
                    v.y * cos - v.x * sin
                } else {
                    -(v.x * cos + v.y * sin)
                }
            }
            ConstraintKind::FrictionCap(side) => {
                let v = self.impulse_on_vehicle2(s);
                side * v.y - self.friction.unwrap_or(f64::INFINITY) * v.x
            }
            ConstraintKind::LineRegion { vehicle, row } => self
                .line_region_rows(s, vehicle)
                .get(row)
                .map_or(f64::NAN, |c| line_row_value(self, s, vehicle, c)),
        }
    }

    /// Whether an active constraint is data the user gave as a number (a
    /// restitution or μ/μ₀ given exactly), not a bound deciding the answer.
    pub fn is_given(&self, kind: ConstraintKind) -> bool {
        match kind {
            ConstraintKind::RestitutionMin(_) | ConstraintKind::RestitutionMax(_) => {
                self.restitution_bounds.is_some_and(|(a, b)| a == b)
            }
            ConstraintKind::CriticalMax(..) => self.critical_bounds.is_some_and(|(a, b)| a == b),
            _ => false,
        }
    }

    /// Planar model: the relative velocity at the impact centre (plan view,
    /// vehicle 2 relative to vehicle 1) on n and t, before and after:
    /// `[w_n, w_t, w_n', w_t']` (`docs/planar.md`, (P2)); `None` without
    /// both contact points.
    pub fn plan_view_slip(&self, s: &State) -> Option<[f64; 4]> {
        let o = self.outcome(s);
        let rel = |m: [&crate::physics::Motion; 2]| -> Option<(f64, f64)> {
            let u1 = o.bodies[0].contact_velocity(m[0])?;
            let u2 = o.bodies[1].contact_velocity(m[1])?;
            let d = u2 - u1;
            Some((d.dot(&o.frame.n()), d.dot(&o.frame.t())))
        };
        let (wn, wt) = rel([&o.before[0], &o.before[1]])?;
        let (wna, wta) = rel([&o.after[0].motion, &o.after[1].motion])?;
        Some([wn, wt, wna, wta])
    }

    /// Planar model: `K_tn / K_nn` of the plan-view compliance at the impact
    /// centre (`docs/planar.md`, (P4)), from the bodies, headings and normal
    /// of `s` (a fixed object's terms are zero).
    pub fn compliance_ratio(&self, s: &State) -> f64 {
        self.compliance(s)
            .map_or(f64::NAN, |[knn, knt, _]| knt / knn)
    }

    /// The plan-view compliance `(K_nn, K_nt, K_tt)` at the impact centre
    /// (`docs/planar.md`, (P4)) of the bodies, headings and normal of `s`; a
    /// fixed object's terms are zero (the limit 1/m, 1/I → 0). `None` where a
    /// vehicle's contact point is unknown.
    fn compliance(&self, s: &State) -> Option<[f64; 3]> {
        use crate::physics::planar::{PlanarBody, compliance};
        let f = self.frame(s);
        let mut bodies = [PlanarBody::fixed(); 2];
        for (i, pb) in bodies.iter_mut().enumerate() {
            let b = &s.bodies[i];
            if !b.fixed {
                let r = f.to_ntb(&frame::to_ground(s.headings[i], &b.contact?));
                *pb = PlanarBody::vehicle(b.mass, b.inertia.z, nalgebra::Vector2::new(r.x, r.y));
            }
        }
        let k = compliance(&bodies);
        Some([k[(0, 0)], k[(0, 1)], k[(1, 1)]])
    }

    /// Planar model: the plan-view compliance at outer parameters `outer`
    /// (it does not depend on the inner block); `None` for the other models.
    pub fn plan_view_compliance(&self, outer: &[f64]) -> Option<[f64; 3]> {
        if self.model != Model::Planar {
            return None;
        }
        self.compliance(&self.state(outer, &[]))
    }

    /// The rows `μ_min ≤ μ/μ₀ ≤ μ_max` of the planar model over the inner
    /// block (`docs/inverse.md`, "Planar model"): with w_t' the slip after
    /// the impact and `w_t⁰ = w_t + (K_tn/K_nn)(w_n' − w_n)` the slip a
    /// frictionless impulse of the same restitution would leave (P11), both
    /// affine in (speeds, S), `σ (w_t' − (1 − max) w_t⁰) ≤ 0`,
    /// `σ ((1 − min) w_t⁰ − w_t') ≤ 0` and `σ w_t⁰ ≤ 0`. σ, the side of the
    /// slip, is the wedge of lower χ² of the two (each a convex QP), the side
    /// a first solve with the restitution rows only points to kept on a tie;
    /// without a first solve, the nominal state's side.
    fn critical_rows(
        &self,
        outer: &[f64],
        restitution: &[(ConstraintKind, InnerConstraint)],
    ) -> Vec<(ConstraintKind, InnerConstraint)> {
        let Some((fmin, fmax)) = self.critical_bounds else {
            return vec![];
        };
        let kappa = self.compliance_ratio(&self.state(outer, &[]));
        let [(gwn, cwn), (gwt, cwt), (gwna, cwna), (gwta, cwta)] =
            self.affine_map(outer, |s| self.plan_view_slip(s).unwrap_or([f64::NAN; 4]));
        let g0 = &gwt + (&gwna - &gwn) * kappa;
        let c0 = cwt + kappa * (cwna - cwn);
        let (a, c) = self.inner_affine(outer);
        let solve = |cons: &[(ConstraintKind, InnerConstraint)]| {
            let cons: Vec<InnerConstraint> = cons.iter().map(|(_, c)| c.clone()).collect();
            let sol = super::inner::solve(
                &a,
                &c,
                &self.measured(),
                &self.sigmas(),
                &self.inner,
                &cons,
                None,
                None,
            );
            (sol.ok && sol.q.iter().all(|x| x.is_finite())).then_some((sol.q, sol.chi2))
        };
        let nominal = DVector::from_iterator(
            self.inner.len(),
            self.inner.iter().map(|p| self.fixed.get(p.kind)),
        );
        let first = solve(restitution).map(|(q, _)| q);
        let q0 = first.clone().unwrap_or_else(|| nominal.clone());
        let sigma0 = if g0.dot(&q0) + c0 > 0.0 { -1.0 } else { 1.0 };
        let row = |name: String, g: DVector<f64>, c: f64, equality: bool| InnerConstraint {
            name,
            g,
            h: -c,
            equality,
        };
        let build = |sigma: f64, bmin: f64, bmax: f64| {
            let max_g = (&gwta - &g0 * (1.0 - bmax)) * sigma;
            let max_c = sigma * (cwta - (1.0 - bmax) * c0);
            let mut rows = vec![(
                ConstraintKind::SlipSide(sigma),
                row(
                    "friction opposes the slip at the impact centre (slip side)".into(),
                    &g0 * sigma,
                    sigma * c0,
                    false,
                ),
            )];
            if fmin == fmax {
                rows.push((
                    ConstraintKind::CriticalMax(bmax, sigma),
                    row(format!("μ/μ₀ = {fmax}"), max_g, max_c, true),
                ));
                return rows;
            }
            if fmin > 0.0 {
                rows.push((
                    ConstraintKind::CriticalMin(bmin, sigma),
                    row(
                        format!("μ/μ₀ ≥ {fmin}"),
                        (&g0 * (1.0 - bmin) - &gwta) * sigma,
                        sigma * ((1.0 - bmin) * c0 - cwta),
                        false,
                    ),
                ));
            } else {
                // F ≥ 0 is `σ S_t ≥ 0`: the same row, written on w.
                rows.push((
                    ConstraintKind::CriticalMin(0.0, sigma),
                    row(
                        format!("μ/μ₀ ≥ {fmin} (friction opposes the slip)"),
                        (&g0 - &gwta) * sigma,
                        sigma * (c0 - cwta),
                        false,
                    ),
                ));
            }
            rows.push((
                ConstraintKind::CriticalMax(bmax, sigma),
                row(format!("μ/μ₀ ≤ {fmax}"), max_g, max_c, false),
            ));
            rows
        };
        // The rows bound F = 1 − w_t'/w_t⁰, the fraction of the sticking
        // impulse on the line of the impulse's restitution: exactly μ/μ₀ at
        // 0 and 1 (and in a central impact); for a bound inside (0, 1) the
        // F of μ/μ₀ = bound moves with the state, so it is found at the
        // solution by a fixed-point iteration (`docs/inverse.md`, "Planar model").
        // The admissible set is the union of two convex wedges, one per
        // side of the slip; the first solve points to one, and the other is
        // solved too where it exists: the lower χ² wins (the data's side
        // kept on a tie), so a first solve near w_t⁰ = 0 cannot hold the
        // answer in the wrong wedge.
        let sigma = match first {
            None => sigma0,
            Some(_) => {
                let chi2 = |sg: f64| {
                    solve(&[restitution, &build(sg, fmin, fmax)[..]].concat())
                        .map_or(f64::INFINITY, |(_, c)| c)
                };
                let (kept, other) = (chi2(sigma0), chi2(-sigma0));
                if other < kept - 1e-9 * (1.0 + kept.abs()) {
                    -sigma0
                } else {
                    sigma0
                }
            }
        };
        let interior = |f: f64| f > 0.0 && f < 1.0;
        if !(interior(fmin) || interior(fmax)) || first.is_none() {
            return build(sigma, fmin, fmax);
        }
        let (mut bmin, mut bmax) = (fmin, fmax);
        let mut q = q0;
        for _ in 0..6 {
            let st = self.state(outer, q.as_slice());
            let (nmin, nmax) = (
                self.fraction_of_sticking(&st, fmin),
                self.fraction_of_sticking(&st, fmax),
            );
            let moved = (nmin - bmin).abs().max((nmax - bmax).abs());
            (bmin, bmax) = (nmin, nmax);
            if moved < 1e-10 {
                break;
            }
            match solve(&[restitution, &build(sigma, bmin, bmax)[..]].concat()) {
                Some((next, _)) => q = next,
                None => break,
            }
        }
        build(sigma, bmin, bmax)
    }

    /// Planar model: Brach's coefficients (e, μ, μ₀, μ/μ₀) of the impulse at
    /// state `s` (`docs/planar.md`, (P9)); `None` for the other models, and
    /// where the plan view or the impulse leaves them undefined.
    pub fn planar_coefficients(&self, s: &State) -> Option<crate::physics::planar::Coefficients> {
        if self.model != Model::Planar {
            return None;
        }
        let o = self.outcome(s);
        let p = crate::physics::planar::PlanarImpact::from_rigid(&o.bodies, &o.before, &o.frame)?
            .ok()?;
        let ntb = o.frame.to_ntb(&o.received[1]);
        p.coefficients(&nalgebra::Vector2::new(ntb.x, ntb.y)).ok()
    }

    /// Planar model: F = 1 − w_t'/w_t⁰ of the impulse with μ/μ₀ = `f` at the
    /// restitution and pre-impact state of `s` (`docs/inverse.md`, "Planar
    /// model"); `f` itself at 0 and 1, or where the planar law has no answer.
    pub fn fraction_of_sticking(&self, s: &State, f: f64) -> f64 {
        if f <= 0.0 || f >= 1.0 {
            return f;
        }
        let o = self.outcome(s);
        let Some(Ok(p)) =
            crate::physics::planar::PlanarImpact::from_rigid(&o.bodies, &o.before, &o.frame)
        else {
            return f;
        };
        let ntb = o.frame.to_ntb(&o.received[1]);
        let sv = nalgebra::Vector2::new(ntb.x, ntb.y);
        let calc = || -> Result<f64, crate::physics::planar::PlanarError> {
            let e = p.coefficients(&sv)?.restitution;
            let sf = p.forward_of_critical(e, f)?.impulse;
            let k = p.compliance();
            let w = p.approach();
            let wta = w.y + k[(1, 0)] * sf.x + k[(1, 1)] * sf.y;
            let w0 = p.frictionless_slip(e)?;
            Ok(1.0 - wta / w0)
        };
        calc().ok().filter(|x| x.is_finite()).unwrap_or(f)
    }

    /// The friction cone as a constraint of the inner block: in the
    /// Cartesian parameterisation, where a friction coefficient is given.
    /// (In the angular one the outer search keeps the direction inside it,
    /// [`Problem::project_friction`].)
    pub fn inner_cone(&self) -> Option<super::inner::Cone> {
        let mu = self.friction?;
        if !self.cartesian {
            return None;
        }
        let at = |a: usize| {
            self.inner
                .iter()
                .position(|q| q.kind == ParamKind::Impulse(a))
        };
        Some(super::inner::Cone {
            ntb: [at(0)?, at(1)?, at(2)?],
            mu,
        })
    }

    /// Friction cone value `√(S_t² + S_b²) − μ S_n` on vehicle 2's impulse,
    /// per unit |S| (≤ 0 inside), where a friction coefficient is given.
    pub fn friction_excess(&self, s: &State) -> Option<f64> {
        let mu = self.friction?;
        let mut unit = *s;
        unit.magnitude = 1.0;
        let v = self.impulse_on_vehicle2(&unit);
        Some(v.y.hypot(v.z) - mu * v.x)
    }

    /// Moves the impulse direction of `s` onto the friction cone where it lies
    /// outside; returns how far it moved (rad).
    pub fn project_friction(&self, s: &mut State) -> f64 {
        let Some(mu) = self.friction else {
            return 0.0;
        };
        if self.cartesian {
            // The inner block's cone constraint keeps it inside.
            return 0.0;
        }
        let (phi, psi) = (s.azimuth, s.elevation);
        match self.model {
            Model::NtbSame => {
                // Vehicle 2's impulse ∝ (cos φ, sin φ, cos φ): inside iff cos φ ≥ 1/μ.
                let limit = if mu >= 1.0 { (1.0 / mu).acos() } else { 0.0 };
                s.azimuth = phi.clamp(-limit, limit);
            }
            _ => {
                let u = Impulse::direction(phi, psi);
                let tangential = u.y.hypot(u.z);
                if tangential > mu * u.x {
                    let beta = mu.atan();
                    let (ty, tz) = if tangential > 0.0 {
                        (u.y / tangential, u.z / tangential)
                    } else {
                        (1.0, 0.0)
                    };
                    let v = nalgebra::Vector3::new(beta.cos(), beta.sin() * ty, beta.sin() * tz);
                    s.azimuth = v.y.atan2(v.x);
                    s.elevation = v.z.asin();
                }
            }
        }
        (s.azimuth - phi).abs() + (s.elevation - psi).abs()
    }

    /// The vehicles whose simulated trajectory to rest at state `s` has not
    /// stopped by `rest::FIT_MAX_TIME` (30 s): their predicted "rest" pose
    /// is where the run was cut, not a rest position.
    pub fn rest_not_stopped(&self, s: &State) -> Vec<usize> {
        if self.rest_models.iter().all(Option::is_none) {
            return Vec::new();
        }
        let o = self.outcome(s);
        (0..2)
            .filter(|&i| {
                let Some(m) = &self.rest_models[i] else {
                    return false;
                };
                let v = o.after[i].motion.velocity;
                let w = o.after[i].rates[2].unwrap_or(f64::NAN);
                m.trajectory(&s.bodies[i], s.headings[i], [v.x, v.y, w, s.road_friction])
                    .is_ok_and(|t| !t.stopped)
            })
            .collect()
    }

    /// Vehicle `i`'s simulated rest pose (x, y, heading not wrapped) from
    /// the post-impact `(v'_x, v'_y, ω'_z, μ)` at state `s`; NaN without
    /// a trajectory or where it fails.
    pub fn rest_pose(&self, s: &State, i: usize, input: [f64; 4]) -> [f64; 3] {
        match &self.rest_models[i] {
            Some(m) => m.pose(&s.bodies[i], s.headings[i], input),
            None => [f64::NAN; 3],
        }
    }

    /// Human name of a parameter.
    pub fn param_name(&self, k: ParamKind) -> String {
        match k {
            ParamKind::Speed(i) => format!("speed {} ({})", i + 1, self.labels[i]),
            ParamKind::Heading(i) => format!("heading {} ({})", i + 1, self.labels[i]),
            ParamKind::Azimuth => "impulse azimuth φ".into(),
            ParamKind::Elevation => "impulse elevation ψ".into(),
            ParamKind::Magnitude => "impulse magnitude |S|".into(),
            ParamKind::Impulse(a) => format!("impulse S_{} on vehicle 2", ["n", "t", "b"][a]),
            ParamKind::Mass(i) => format!("mass {} ({})", i + 1, self.labels[i]),
            ParamKind::Inertia(i, a) => format!(
                "{} inertia {} ({})",
                ["roll", "pitch", "yaw"][a],
                i + 1,
                self.labels[i]
            ),
            ParamKind::Contact(i, a) => format!(
                "contact {} {} ({})",
                ["x", "y", "z"][a],
                i + 1,
                self.labels[i]
            ),
            ParamKind::Normal => "collision normal n".into(),
            ParamKind::Deceleration(i) => {
                format!("run-out deceleration {} ({})", i + 1, self.labels[i])
            }
            ParamKind::RoadFriction => "tyre–road friction μ".into(),
            ParamKind::AngularImpulse(i, k) => match self.fixed.lines[i] {
                Some(LineForm::Yaw) => format!(
                    "angular impulse L_z {} ({}), of the fitted line of action",
                    i + 1,
                    self.labels[i]
                ),
                _ => format!(
                    "angular impulse L·e{} {} ({}), of the fitted line of action",
                    ["₁", "₂"][k],
                    i + 1,
                    self.labels[i]
                ),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table1() -> Problem {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/seed-table1.toml");
        Problem::from_case(&crate::case::read(&path).unwrap()).unwrap()
    }

    /// Table 1's translational twin: the truck's heading alone outer, the
    /// speeds and the Cartesian impulse inner, the 6 velocities and |S|
    /// measured, and the energy of the 6 measured rates counted as rotation
    /// the model does not predict. By hand from the case: truck
    /// ½(2325·1.10² + 14636·0.69² + 18119·0.27²) = 5551.162 J, car
    /// ½(410·0.26² + 1654·1.82² + 1576·4.00²) = 15361.213 J, 20912.375 J in
    /// all (the issue's "about 21 kJ").
    #[test]
    fn table1_translational_twin() {
        let p = table1();
        assert!(!p.cartesian && p.fixed.lines.iter().all(Option::is_some));
        let t = p.translational().expect("lines of action are fitted");
        assert!(t.cartesian);
        assert_eq!(
            t.outer.iter().map(|q| q.kind).collect::<Vec<_>>(),
            vec![ParamKind::Heading(0)]
        );
        let mut inner: Vec<ParamKind> = t.inner.iter().map(|q| q.kind).collect();
        inner.sort_by_key(|k| format!("{k:?}"));
        assert_eq!(
            inner,
            vec![
                ParamKind::Impulse(0),
                ParamKind::Impulse(1),
                ParamKind::Impulse(2),
                ParamKind::Speed(0),
                ParamKind::Speed(1),
            ]
        );
        assert_eq!(t.measurements.len(), 7);
        assert!(
            t.measurements
                .iter()
                .all(|m| !matches!(m.observable, Observable::AngularVelocity { .. }))
        );
        assert!(t.fixed.lines.iter().all(Option::is_none));
        assert!(
            (t.unpredicted_rotation - 20912.375).abs() < 1e-3,
            "{}",
            t.unpredicted_rotation
        );
        assert_eq!(p.unpredicted_rotation, 0.0);
    }

    /// No twin where its search would not stand for the full one's grid:
    /// the direction held (a θ profile), |S| held, no fitted line.
    #[test]
    fn no_twin_where_the_direction_or_the_magnitude_is_held() {
        let p = table1();
        assert!(
            p.with_fixed(ParamKind::Azimuth, 0.1)
                .translational()
                .is_none()
        );
        assert!(
            p.with_fixed(ParamKind::Magnitude, 35_000.0)
                .translational()
                .is_none()
        );
        assert!(p.translational().unwrap().translational().is_none());
        // A held speed keeps the twin, with the speed held in it too.
        let t = p
            .with_fixed(ParamKind::Speed(0), 19.0)
            .translational()
            .unwrap();
        assert!(t.inner.iter().all(|q| q.kind != ParamKind::Speed(0)));
        assert_eq!(t.fixed.speeds[0], 19.0);
    }
}
