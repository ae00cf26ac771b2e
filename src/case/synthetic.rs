//! Synthetic cases: a forward collision written back as a reconstructable case
//! file, with noise on the measurements and the truth recorded.

use toml::Value;

use super::raw::{RawAfter, RawCase, RawImpact, RawTruth, RawVehicle};
use super::{Case, Measured, Quantity};
use crate::physics::Collision;
use crate::rng::SplitMix64;
use crate::units;

/// How to turn a forward collision into a case.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticOptions {
    /// σ of the Gaussian noise added to each velocity component (m/s) and each
    /// angular velocity component (rad/s); 0 for exact data.
    pub noise: f64,
    /// σ written into the case (m/s and rad/s); must be > 0.
    pub sigma: f64,
    /// Where given, |S| is written as a measurement with this σ (N·s) and noise.
    pub impulse_sigma: Option<f64>,
    /// Bounds written for both (unknown) speeds (m/s).
    pub speed_bounds: (f64, f64),
    /// Vehicles (0, 1) whose heading is written as unknown.
    pub free_headings: Vec<usize>,
    /// Half-width of the unknown-heading window around the truth (degrees).
    pub heading_window_deg: f64,
    /// Noise seed.
    pub seed: u64,
}

/// Degrees of an angle, rounded to 10⁻⁹° so a heading read in degrees comes
/// back as written (30, not 29.999999999999996, after deg → rad → deg).
fn tidy_deg(rad: f64) -> f64 {
    (units::deg(rad) * 1e9).round() / 1e9
}

fn table(pairs: &[(&str, f64)]) -> Value {
    Value::Table(
        pairs
            .iter()
            .map(|(k, v)| (k.to_string(), Value::Float(*v)))
            .collect(),
    )
}

/// The case file (raw form) for `collision`, built from the forward `case`.
pub fn synthetic_case(case: &Case, collision: &Collision, opts: &SyntheticOptions) -> RawCase {
    let mut rng = SplitMix64::new(opts.seed);
    let mut noisy = |x: f64, s: f64| x + s * rng.normal();
    let after = collision.after();
    let mut vehicles = Vec::new();
    for (i, v) in case.vehicles.iter().enumerate() {
        if v.body.fixed {
            // Immovable: its label and face only (`docs/case-format.md`, "Fixed objects").
            vehicles.push(RawVehicle {
                label: Some(v.label.clone()),
                kind: Some("fixed".into()),
                width: v.width.map(Value::Float),
                ..RawVehicle::default()
            });
            continue;
        }
        let h = collision.before[i].heading;
        let heading = if opts.free_headings.contains(&i) {
            let c = tidy_deg(h);
            table(&[
                ("min", c - opts.heading_window_deg),
                ("max", c + opts.heading_window_deg),
            ])
        } else {
            Value::Float(tidy_deg(h))
        };
        let vel = after[i].velocity_body();
        // The planar model's data: plan-view velocity and yaw rate only.
        let planar = case.model == super::ModelKind::Planar;
        let (n_velocity, axes) = if planar { (2, 2..3) } else { (3, 0..3) };
        let velocity = Value::Array(
            (0..n_velocity)
                .map(|k| Value::Float(noisy(vel[k], opts.noise)))
                .collect(),
        );
        let (angular_velocity, angular_velocity_sigma) = match after[i].angular_velocity {
            Some(w) => (
                Some(
                    axes.clone()
                        .map(|k| Value::Float(noisy(w[k], opts.noise)))
                        .collect(),
                ),
                Some(Value::Float(opts.sigma)),
            ),
            None => (None, None),
        };
        vehicles.push(RawVehicle {
            label: Some(v.label.clone()),
            mass: Some(Value::Float(v.body.mass)),
            inertia: Some(v.body.inertia.iter().map(|x| Value::Float(*x)).collect()),
            speed: Some(table(&[
                ("min", opts.speed_bounds.0),
                ("max", opts.speed_bounds.1),
            ])),
            heading: Some(heading),
            contact: v
                .body
                .contact
                .map(|c| Value::Array(c.iter().map(|x| Value::Float(*x)).collect())),
            after: Some(RawAfter {
                frame: Some("body".into()),
                velocity: Some(velocity),
                velocity_sigma: Some(Value::Float(opts.sigma)),
                angular_velocity,
                angular_velocity_sigma,
                ..RawAfter::default()
            }),
            length: v.length.map(Value::Float),
            width: v.width.map(Value::Float),
            ..RawVehicle::default()
        });
        if let (Some(c), Some(raw)) = (&v.chassis, vehicles.last_mut()) {
            write_chassis(raw, c);
        }
    }
    let impulse = opts.impulse_sigma.map(|s| {
        table(&[
            ("value", noisy(collision.impulse.magnitude(), s).abs()),
            ("sigma", s),
        ])
    });
    let speeds = collision
        .before
        .iter()
        .zip(&case.vehicles)
        .map(|(m, v)| match v.speed {
            Quantity::Known(s) => s,
            Quantity::Bounded { .. } => m.velocity.norm(),
        });
    RawCase {
        name: Some(format!("{}-synthetic", case.name)),
        description: Some(format!(
            "Made by `precrash forward` from {} (noise σ {} m/s and rad/s, seed {}).{}",
            case.source.display(),
            opts.noise,
            opts.seed,
            case.description
                .as_deref()
                .map(|d| format!(" Source description: {d}"))
                .unwrap_or_default()
        )),
        model: Some(case.model.name().into()),
        truth: Some(RawTruth {
            speeds: Some(speeds.map(Value::Float).collect()),
            headings: Some(
                collision
                    .before
                    .iter()
                    .map(|m| Value::Float(tidy_deg(m.heading)))
                    .collect(),
            ),
            impulse: Some(
                collision
                    .impulse
                    .ntb
                    .iter()
                    .map(|x| Value::Float(*x))
                    .collect(),
            ),
        }),
        protocol: None,
        priors: None,
        impact: Some(RawImpact {
            impulse,
            normal: case.impact.normal.map(|n| Value::Float(units::deg(n))),
            ..Default::default()
        }),
        vehicles: Some(vehicles),
        scene: write_scene(&case.scene),
    }
}

/// The trajectory keys of a vehicle, as read (`docs/case-format.md`,
/// "Trajectory to rest").
fn write_chassis(raw: &mut RawVehicle, c: &super::Chassis) {
    use crate::physics::trajectory::WheelMode;
    raw.wheelbase = Some(Value::Float(c.wheelbase));
    raw.track = Some(Value::Float(c.track));
    if !c.cg_defaulted {
        raw.cg_to_front_axle = Some(Value::Float(c.cg_to_front_axle));
    }
    raw.cg_height = c.cg_height.map(Value::Float);
    raw.wheels = c.wheels.map(|w| {
        let one = |s: &crate::physics::trajectory::WheelState| -> Value {
            let mut t = toml::Table::new();
            let state = match s.mode() {
                WheelMode::Rolling => "rolling",
                WheelMode::Locked => "locked",
                WheelMode::Braked { share } => {
                    t.insert("share".into(), Value::Float(share));
                    "braked"
                }
            };
            t.insert("state".into(), Value::String(state.into()));
            if s.steer() != 0.0 {
                t.insert("steer".into(), Value::Float(tidy_deg(s.steer())));
            }
            Value::Table(t)
        };
        if w.iter().all(|x| *x == w[0]) {
            one(&w[0])
        } else {
            Value::Array(w.iter().map(one).collect())
        }
    });
}

/// `[scene]` as read, where given.
fn write_scene(s: &super::Scene) -> Option<super::raw::RawScene> {
    if *s == super::Scene::default() {
        return None;
    }
    Some(super::raw::RawScene {
        grade: s.grade.map(|[x, y]| table(&[("x", x), ("y", y)])),
        zone_blend: s.zone_blend.map(Value::Float),
        zones: (!s.zones.is_empty()).then(|| {
            s.zones
                .iter()
                .map(|z| super::raw::RawZone {
                    polygon: Some(Value::Array(
                        z.polygon
                            .iter()
                            .map(|p| Value::Array(vec![Value::Float(p[0]), Value::Float(p[1])]))
                            .collect(),
                    )),
                    friction: Some(Value::Float(z.friction)),
                })
                .collect()
        }),
        point_of_impact: s
            .point_of_impact
            .map(|p| p.iter().map(|x| Value::Float(*x)).collect()),
        friction: s.friction.map(|f| {
            if f.sigma > 0.0 {
                table(&[("value", f.value), ("sigma", f.sigma)])
            } else {
                Value::Float(f.value)
            }
        }),
    })
}

/// A kind of scene or recorder evidence a synthetic case can carry
/// (`docs/evidence.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EvidenceKind {
    /// Run-out distance to rest (with the drag factor and grade).
    Runout,
    /// Rotation to rest (with the run-out).
    Rotation,
    /// Departure direction of the CG.
    Departure,
    /// Event data recorder Δv, longitudinal and lateral.
    Edr,
    /// Energy-equivalent speed of both vehicles (the dissipated energy split
    /// evenly; all of it to the vehicle where the other is fixed).
    Ees,
    /// Rest position and heading from the post-impact trajectory
    /// (`docs/trajectory.md`), written by [`add_rest`].
    Rest,
    /// Tyre marks of the two front wheels along the post-impact trajectory
    /// (`docs/trajectory.md`, "Tyre marks"), written by [`add_marks`] (with
    /// `Rest`).
    Marks,
}

impl EvidenceKind {
    /// The name used on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            EvidenceKind::Runout => "runout",
            EvidenceKind::Rotation => "rotation",
            EvidenceKind::Departure => "departure",
            EvidenceKind::Edr => "edr",
            EvidenceKind::Ees => "ees",
            EvidenceKind::Rest => "rest",
            EvidenceKind::Marks => "marks",
        }
    }

    /// Every kind, in command-line order.
    pub const ALL: [EvidenceKind; 7] = [
        EvidenceKind::Runout,
        EvidenceKind::Rotation,
        EvidenceKind::Departure,
        EvidenceKind::Edr,
        EvidenceKind::Ees,
        EvidenceKind::Rest,
        EvidenceKind::Marks,
    ];
}

/// Evidence written from a known collision; σ's are fixed, typical values
/// (run-out distance 3 % + 0.1 m, rotation 5°, departure 3°, EDR 0.3 m/s,
/// EES 15 %).
#[derive(Debug, Clone, PartialEq)]
pub struct EvidenceOptions {
    /// Which evidence to write, for both vehicles.
    pub kinds: Vec<EvidenceKind>,
    /// Keep the post-impact velocities (`[vehicles.after]`) as well.
    pub keep_after: bool,
    /// True drag factor of the run-out, and the σ written with it.
    pub drag: (f64, f64),
    /// Grade along both run-outs (rise over run, positive uphill), exact.
    pub grade: f64,
    /// Add Gaussian noise with the written σ to every value (else exact data).
    pub noise: bool,
    /// Noise seed.
    pub seed: u64,
}

/// Adds the evidence of `opts` computed from the true `collision` to a
/// synthetic case `raw` (from [`synthetic_case`]), by the formulas the fit
/// inverts (`docs/evidence.md`): `d = v²/(2a)`, `Δψ = ω v/(2a)`, the course
/// angle of the CG, Δv in the pre-impact body frame, `EES_i = √(E/m_i)` for an
/// even split of the dissipated energy `E` (`√(2E/m)` where the partner is
/// fixed and the vehicle takes all of it). A fixed object gets none.
pub fn add_evidence(raw: &mut RawCase, collision: &Collision, opts: &EvidenceOptions) {
    use super::raw::{RawEdr, RawRunout};
    use crate::physics::runout;
    let mut rng = SplitMix64::new(opts.seed ^ 0x5eed_e71d_e4ce_0001);
    let mut noisy = |x: f64, s: f64| if opts.noise { x + s * rng.normal() } else { x };
    let after = collision.after();
    let has = |k: EvidenceKind| opts.kinds.contains(&k);
    let decel =
        runout::deceleration(Measured::exact(opts.drag.0), Measured::exact(opts.grade)).value;
    let dissipated = collision.energy_dissipated().unwrap_or(f64::NAN);
    let vehicles = raw
        .vehicles
        .as_mut()
        .expect("a synthetic case has vehicles");
    let movable = collision.bodies.iter().filter(|b| !b.fixed).count() as f64;
    for (i, v) in vehicles.iter_mut().enumerate() {
        if collision.bodies[i].fixed {
            continue;
        }
        let m = &after[i];
        let speed = m.velocity.x.hypot(m.velocity.y);
        if !opts.keep_after {
            v.after = None;
        }
        if has(EvidenceKind::Runout) {
            let d = runout::distance(speed, decel);
            let sd = 0.03 * d + 0.1;
            let rotation = (has(EvidenceKind::Rotation))
                .then(|| {
                    m.angular_velocity
                        .map(|w| runout::rotation(speed, w.z, decel))
                })
                .flatten()
                .map(|r| {
                    let s = 5.0;
                    table(&[("value", noisy(units::deg(r), s)), ("sigma", s)])
                });
            // A distance is positive: its noisy reading is drawn from the
            // Gaussian truncated to d > 0 (redrawn; a vehicle that barely
            // moves, like a 10⁷ kg object, could otherwise read −0.04 m).
            let mut reading = noisy(d, sd);
            for _ in 0..1000 {
                if reading > 0.0 {
                    break;
                }
                reading = noisy(d, sd);
            }
            v.runout = Some(RawRunout {
                distance: Some(table(&[("value", reading), ("sigma", sd)])),
                drag: Some(table(&[
                    ("value", noisy(opts.drag.0, opts.drag.1)),
                    ("sigma", opts.drag.1),
                ])),
                grade: (opts.grade != 0.0).then_some(Value::Float(opts.grade)),
                rotation,
                ..Default::default()
            });
        }
        if has(EvidenceKind::Departure) {
            let s = 3.0;
            let course = units::deg(m.velocity.y.atan2(m.velocity.x));
            v.departure = Some(table(&[("value", noisy(course, s)), ("sigma", s)]));
        }
        if has(EvidenceKind::Edr) {
            let dv = crate::physics::frame::to_body(
                collision.before[i].heading,
                &(m.velocity - collision.before[i].velocity),
            );
            let s = 0.3;
            v.edr = Some(RawEdr {
                delta_v: Some(Value::Array(vec![
                    Value::Float(noisy(dv.x, s)),
                    Value::Float(noisy(dv.y, s)),
                ])),
                delta_v_sigma: Some(Value::Float(s)),
                ..RawEdr::default()
            });
        }
        if has(EvidenceKind::Ees) && dissipated > 0.0 {
            // The dissipated energy split evenly over the vehicles (all of
            // it to the vehicle where the other is fixed): ½ m EES² = E/n.
            let ees = (2.0 * dissipated / (movable * collision.bodies[i].mass)).sqrt();
            let s = 0.15 * ees;
            v.ees = Some(table(&[("value", noisy(ees, s).abs()), ("sigma", s)]));
        }
    }
    let names: Vec<&str> = opts.kinds.iter().map(|k| k.name()).collect();
    if let Some(d) = raw.description.as_mut() {
        let drag = if has(EvidenceKind::Runout) {
            format!(
                "drag {} ± {}, grade {}, ",
                opts.drag.0, opts.drag.1, opts.grade
            )
        } else {
            String::new()
        };
        d.push_str(&format!(
            " Evidence from the truth: {} ({drag}{}){}.",
            names.join(", "),
            if opts.noise { "with noise" } else { "exact" },
            if opts.keep_after {
                ""
            } else {
                "; post-impact velocities removed"
            }
        ));
    }
}

/// σ of a surveyed rest position written by [`add_rest`] (m): a total
/// station or drone survey of the CG's place, centimetres.
pub const REST_SURVEY_SIGMA: f64 = 0.05;
/// σ of a surveyed rest heading written by [`add_rest`] (degrees).
pub const REST_SURVEY_SIGMA_HEADING_DEG: f64 = 1.0;

/// Adds `[vehicles.rest]` to every vehicle of the synthetic case `raw`
/// whose forward `case` has the trajectory keys, from the trajectory to
/// rest simulated from the true post-impact state of `collision`
/// (`docs/trajectory.md`): CG at separation `O − R(h) r`, the post-impact
/// CG velocity and yaw rate, the wheels' states, `[scene] friction`'s
/// value and the scene's grade and zones (the fit's surface,
/// `estimation::Road`; rest positions in survey coordinates). The survey σ written is [`REST_SURVEY_SIGMA`] and
/// [`REST_SURVEY_SIGMA_HEADING_DEG`]; with noise, each value is drawn with
/// the σ the fit will use (survey and default model error in quadrature),
/// and the friction prior's value with its σ. Errors name what the forward
/// case lacks.
pub fn add_rest(
    raw: &mut RawCase,
    case: &Case,
    collision: &Collision,
    opts: &EvidenceOptions,
) -> Result<(), String> {
    use crate::estimation::rest_model;
    let mut rng = SplitMix64::new(opts.seed ^ 0x5eed_4e57_0000_0013);
    let mut noisy = |x: f64, s: f64| if opts.noise { x + s * rng.normal() } else { x };
    let Some(poi) = case.scene.point_of_impact else {
        return Err("--evidence rest needs [scene] point_of_impact in the forward case".into());
    };
    let Some(mu) = case.scene.friction else {
        return Err("--evidence rest needs [scene] friction in the forward case".into());
    };
    let after = collision.after();
    let sx = REST_SURVEY_SIGMA.hypot(super::REST_MODEL_SIGMA_POSITION);
    let sh = REST_SURVEY_SIGMA_HEADING_DEG.hypot(super::REST_MODEL_SIGMA_HEADING_DEG);
    let vehicles = raw
        .vehicles
        .as_mut()
        .expect("a synthetic case has vehicles");
    let mut written = 0;
    for (i, v) in vehicles.iter_mut().enumerate() {
        let body = &collision.bodies[i];
        if body.fixed {
            continue;
        }
        let source = &case.vehicles[i];
        let Some(chassis) = source.chassis.filter(|c| c.wheels.is_some()) else {
            return Err(format!(
                "--evidence rest needs vehicles[{i}].wheelbase, track and wheels in the forward case"
            ));
        };
        let Some(w) = after[i].angular_velocity else {
            return Err(format!(
                "--evidence rest needs vehicles[{i}].contact in the forward case (the post-impact yaw rate)"
            ));
        };
        let mut model = rest_model(chassis, poi);
        model.road = crate::estimation::Road::of(&case.scene);
        let h = collision.before[i].heading;
        let m = &after[i];
        let pose = model.pose(body, h, [m.velocity.x, m.velocity.y, w.z, mu.value]);
        if !pose.iter().all(|x| x.is_finite()) {
            return Err(format!(
                "vehicles[{i}]: the trajectory to rest did not end at rest within the model's time limit"
            ));
        }
        let heading = crate::units::normalize_deg(noisy(tidy_deg(pose[2]), sh));
        v.rest = Some(super::raw::RawRest {
            position: Some(vec![
                Value::Float(noisy(pose[0], sx)),
                Value::Float(noisy(pose[1], sx)),
            ]),
            position_sigma: Some(Value::Float(REST_SURVEY_SIGMA)),
            heading: Some(table(&[
                ("value", heading),
                ("sigma", REST_SURVEY_SIGMA_HEADING_DEG),
            ])),
            model_sigma: None,
        });
        v.runout = None;
        written += 1;
    }
    if mu.sigma > 0.0
        && let Some(scene) = raw.scene.as_mut()
    {
        scene.friction = Some(table(&[
            ("value", noisy(mu.value, mu.sigma)),
            ("sigma", mu.sigma),
        ]));
    }
    if let Some(d) = raw.description.as_mut() {
        d.push_str(&format!(
            " Rest positions of {written} vehicle(s) from the trajectory model (survey σ {REST_SURVEY_SIGMA} m, {REST_SURVEY_SIGMA_HEADING_DEG}°; {}).",
            if opts.noise {
                "with noise at the survey and model σ in quadrature"
            } else {
                "exact"
            }
        ));
    }
    Ok(())
}

/// σ of a surveyed tyre-mark point written by [`add_marks`] (m).
pub const MARK_SURVEY_SIGMA: f64 = 0.05;
/// Spacing along the path of the mark points written by [`add_marks`] (m).
pub const MARK_SPACING: f64 = 1.0;
/// The wheels whose marks [`add_marks`] writes: front left and front right.
pub const MARK_WHEELS: [usize; 2] = [0, 1];

/// Adds `[[vehicles.marks]]` of the two front wheels ([`MARK_WHEELS`]) to
/// every vehicle of `raw` that has a `[vehicles.rest]` (from [`add_rest`]):
/// points every [`MARK_SPACING`] m of arc along each wheel's contact path
/// (`docs/trajectory.md`, (T17)) on the trajectory to rest simulated from
/// the true post-impact state, the first half a spacing from separation,
/// in survey coordinates; the fit's own integration settings, so that exact
/// points lie on the path the fit predicts at the truth. The survey σ
/// written is [`MARK_SURVEY_SIGMA`]; with noise each point is moved across
/// the path (along its left normal) by a draw with the σ the fit will use
/// (survey and default model σ in quadrature), reproducible from the seed.
pub fn add_marks(
    raw: &mut RawCase,
    case: &Case,
    collision: &Collision,
    opts: &EvidenceOptions,
) -> Result<(), String> {
    use crate::estimation::rest_model;
    let mut rng = SplitMix64::new(opts.seed ^ 0x5eed_3a45_0000_0013);
    let mut noisy = |s: f64| if opts.noise { s * rng.normal() } else { 0.0 };
    let (Some(poi), Some(mu)) = (case.scene.point_of_impact, case.scene.friction) else {
        return Err(
            "--evidence marks needs [scene] point_of_impact and friction in the forward case"
                .into(),
        );
    };
    let after = collision.after();
    let sigma = MARK_SURVEY_SIGMA.hypot(super::REST_MODEL_SIGMA_POSITION);
    let vehicles = raw
        .vehicles
        .as_mut()
        .expect("a synthetic case has vehicles");
    let mut written = 0;
    for (i, v) in vehicles.iter_mut().enumerate() {
        let body = &collision.bodies[i];
        if body.fixed || v.rest.is_none() {
            continue;
        }
        let (Some(chassis), Some(w)) = (case.vehicles[i].chassis, after[i].angular_velocity) else {
            continue;
        };
        let mut model = rest_model(chassis, poi);
        model.road = crate::estimation::Road::of(&case.scene);
        let h = collision.before[i].heading;
        let m = &after[i];
        let options = crate::physics::trajectory::Options {
            keep_states: true,
            ..crate::estimation::fit_options()
        };
        let p0 = model.start_position(body, h);
        let t = model
            .simulate_with(
                body,
                p0,
                h,
                [m.velocity.x, m.velocity.y, w.z],
                mu.value,
                &options,
            )
            .map_err(|e| format!("vehicles[{i}]: the trajectory to rest failed: {e}"))?;
        let mut marks = Vec::new();
        for wheel in MARK_WHEELS {
            let path = model.wheel_path(&t, wheel);
            let mut points = Vec::new();
            let mut next = 0.5 * MARK_SPACING;
            let mut arc = 0.0;
            for seg in path.windows(2) {
                let d = [seg[1][0] - seg[0][0], seg[1][1] - seg[0][1]];
                let len = d[0].hypot(d[1]);
                if len <= 0.0 {
                    continue;
                }
                while next <= arc + len {
                    let f = (next - arc) / len;
                    let e = noisy(sigma);
                    // Left normal of the segment: (−d_y, d_x)/|d|.
                    let x = seg[0][0] + f * d[0] - e * d[1] / len;
                    let y = seg[0][1] + f * d[1] + e * d[0] / len;
                    points.push(Value::Array(vec![Value::Float(x), Value::Float(y)]));
                    next += MARK_SPACING;
                }
                arc += len;
            }
            if points.len() < 2 {
                continue;
            }
            marks.push(super::raw::RawMarks {
                wheel: Some(super::WHEEL_NAMES[wheel].to_string()),
                points: Some(points),
                sigma: Some(Value::Float(MARK_SURVEY_SIGMA)),
                model_sigma: None,
            });
        }
        if !marks.is_empty() {
            v.marks = Some(marks);
            written += 1;
        }
    }
    if let Some(d) = raw.description.as_mut() {
        d.push_str(&format!(
            " Tyre marks of the front wheels of {written} vehicle(s), a point every {MARK_SPACING} m (survey σ {MARK_SURVEY_SIGMA} m; {}).",
            if opts.noise {
                "with noise across the path at the survey and model σ in quadrature"
            } else {
                "exact"
            }
        ));
    }
    Ok(())
}
