//! The keys of the post-impact trajectory to rest (`docs/case-format.md`,
//! "Trajectory to rest"): per vehicle `wheelbase`, `track`,
//! `cg_to_front_axle`, `cg_height`, `wheels` and `[vehicles.rest]`; the
//! case's `[scene]` (point of impact, tyre–road friction; the road's grade
//! and zones are read in `road.rs`).

use toml::Value;

use super::{Validator, describe};
use crate::case::diagnostics::clip;
use crate::case::raw::{RawMarks, RawRest, RawScene, RawVehicle};
use crate::case::{
    CaseError, Chassis, Marks, Measured, REST_MODEL_SIGMA_HEADING_DEG, REST_MODEL_SIGMA_POSITION,
    Rest, Scene, WHEEL_NAMES, ranges,
};
use crate::physics::trajectory::{WheelMode, WheelState};
use crate::units;

const WHEEL_FORMS: &str = "\"rolling\", \"locked\", or { state = \"rolling\" | \"locked\" | \"braked\", share = n (braked only, 0–1), steer = degrees (optional) }";

impl Validator<'_> {
    /// A length key in m (> 0) within `r`, where given.
    fn length_key(
        &self,
        v: Option<&Value>,
        key: &str,
        what: &str,
        r: &ranges::Range,
    ) -> Result<Option<f64>, CaseError> {
        v.map(|x| {
            let x = self
                .number_in(x, key, "m", &format!("{what} in m (> 0)"))?
                .0;
            let x = self.positive(x, key, &format!("{what} in m"))?;
            self.range(x, key, r)
        })
        .transpose()
    }

    /// `wheelbase`, `track`, `cg_to_front_axle`, `cg_height`, `wheels` of
    /// vehicle `i`; `None` where none is given. The CG's position defaults
    /// to midway between the axles, with a note.
    pub(super) fn chassis(&self, v: &RawVehicle, i: usize) -> Result<Option<Chassis>, CaseError> {
        let k = |s: &str| format!("vehicles[{i}].{s}");
        let any = v.wheelbase.is_some()
            || v.track.is_some()
            || v.cg_to_front_axle.is_some()
            || v.cg_height.is_some()
            || v.wheels.is_some();
        if !any {
            return Ok(None);
        }
        let wheelbase = self.length_key(
            v.wheelbase.as_ref(),
            &k("wheelbase"),
            "the wheelbase",
            &ranges::WHEELBASE,
        )?;
        let wheelbase = self.required(
            wheelbase,
            &k("wheelbase"),
            "the wheelbase in m (> 0) with the trajectory keys (track, cg_to_front_axle, cg_height, wheels)",
        )?;
        let track = self.length_key(
            v.track.as_ref(),
            &k("track"),
            "the track width",
            &ranges::TRACK,
        )?;
        let track = self.required(
            track,
            &k("track"),
            "the track width in m (> 0) with the trajectory keys",
        )?;
        let a = self.length_key(
            v.cg_to_front_axle.as_ref(),
            &k("cg_to_front_axle"),
            "the distance from the CG to the front axle",
            &ranges::CG_TO_FRONT,
        )?;
        if let Some(a) = a
            && a >= wheelbase
        {
            return Err(self.err(
                &k("cg_to_front_axle"),
                format!(
                    "expected the distance from the CG to the front axle within (0, wheelbase = {wheelbase}) m: the CG lies between the axles; found {a}"
                ),
            ));
        }
        let cg_defaulted = a.is_none();
        if cg_defaulted {
            self.warnings.borrow_mut().push((
                k("cg_to_front_axle"),
                format!(
                    "not given; the CG is taken midway between the axles ({:.3} m behind the front axle); give it from the axle loads, a = L · F_rear / (F_front + F_rear) (docs/case-format.md, \"Trajectory to rest\")",
                    0.5 * wheelbase
                ),
            ));
        }
        let cg_height = self.length_key(
            v.cg_height.as_ref(),
            &k("cg_height"),
            "the CG height",
            &ranges::CG_HEIGHT,
        )?;
        let wheels = v
            .wheels
            .as_ref()
            .map(|w| self.wheels(w, &k("wheels")))
            .transpose()?;
        Ok(Some(Chassis {
            wheelbase,
            track,
            cg_to_front_axle: a.unwrap_or(0.5 * wheelbase),
            cg_defaulted,
            cg_height,
            wheels,
        }))
    }

    /// `wheels`: one state for all four wheels, or four.
    fn wheels(&self, v: &Value, key: &str) -> Result<[WheelState; 4], CaseError> {
        match v {
            Value::Array(a) => {
                if a.len() != 4 {
                    return Err(self.err(
                        key,
                        format!(
                            "expected one wheel state for all wheels or four [front left, front right, rear left, rear right], each {WHEEL_FORMS}; found {} element(s)",
                            a.len()
                        ),
                    ));
                }
                let mut out = [WheelState::rolling(); 4];
                for (j, w) in a.iter().enumerate() {
                    out[j] = self.wheel(w, &format!("{key}[{j}]"))?;
                }
                Ok(out)
            }
            other => Ok([self.wheel(other, key)?; 4]),
        }
    }

    fn wheel(&self, v: &Value, key: &str) -> Result<WheelState, CaseError> {
        let mode_of = |name: &str, share: Option<f64>, key: &str| -> Result<WheelMode, CaseError> {
            match (name, share) {
                ("rolling", None) => Ok(WheelMode::Rolling),
                ("locked", None) => Ok(WheelMode::Locked),
                ("braked", Some(n)) => Ok(WheelMode::Braked { share: n }),
                ("braked", None) => Err(self.err(
                    &format!("{key}.share"),
                    "missing; expected the braked wheel's share of the available friction, 0–1",
                )),
                ("rolling" | "locked", Some(_)) => Err(self.err(
                    &format!("{key}.share"),
                    format!("given with state {name:?}; a share belongs to state \"braked\" only"),
                )),
                (other, _) => Err(self.err(
                    key,
                    format!(
                        "expected {WHEEL_FORMS}; found the state {:?}",
                        clip(other, 40)
                    ),
                )),
            }
        };
        let (mode, steer) = match v {
            Value::String(s) => (mode_of(s, None, key)?, 0.0),
            Value::Table(t) => {
                self.table_keys(t, key, &["state", "share", "steer"])?;
                let state = match t.get("state") {
                    Some(Value::String(s)) => s.clone(),
                    Some(other) => {
                        return Err(self.err(
                            &format!("{key}.state"),
                            format!(
                                "expected \"rolling\", \"locked\" or \"braked\", found {}",
                                describe(other)
                            ),
                        ));
                    }
                    None => {
                        return Err(self.err(
                            &format!("{key}.state"),
                            "missing; expected \"rolling\", \"locked\" or \"braked\"",
                        ));
                    }
                };
                let share = t
                    .get("share")
                    .map(|x| {
                        let k = format!("{key}.share");
                        let n = self.number(x, &k, "a share of the available friction, 0–1")?;
                        if (0.0..=1.0).contains(&n) {
                            Ok(n)
                        } else {
                            Err(self.err(
                                &k,
                                format!("expected a share of the available friction within [0, 1], found {n}"),
                            ))
                        }
                    })
                    .transpose()?;
                let steer = t
                    .get("steer")
                    .map(|x| {
                        let k = format!("{key}.steer");
                        let d = self
                            .number_in(x, &k, "degrees", "a steer angle in degrees")?
                            .0;
                        self.range(d, &k, &ranges::STEER)
                    })
                    .transpose()?
                    .unwrap_or(0.0);
                (mode_of(&state, share, key)?, steer)
            }
            other => {
                return Err(self.err(
                    key,
                    format!("expected {WHEEL_FORMS}; found {}", describe(other)),
                ));
            }
        };
        WheelState::new(mode, units::rad(steer)).map_err(|e| self.err(key, format!("{e}")))
    }

    /// `[vehicles.rest]` of vehicle `i`.
    pub(super) fn rest(&self, r: RawRest, key: &str) -> Result<Rest, CaseError> {
        let k = |s: &str| format!("{key}.{s}");
        let expected = "the CG's rest position [x, y] in m (ground frame)";
        let position = self.required(r.position.as_ref(), &k("position"), expected)?;
        let (xy, factors) = self.vector(position, &k("position"), &[2], expected, "m")?;
        for (j, x) in xy.iter().enumerate() {
            self.range(
                *x,
                &format!("{}[{j}]", k("position")),
                &ranges::SCENE_COORDINATE,
            )?;
        }
        let sig = self.sigmas(
            r.position_sigma,
            &k("position_sigma"),
            &factors,
            "m",
            &ranges::SCENE_COORDINATE,
        )?;
        let heading = r
            .heading
            .map(|v| {
                self.measured(&v, &k("heading"), "degrees")
                    .and_then(|m| self.range_measured(m, &k("heading"), &ranges::HEADING))
                    .map(|m| Measured {
                        value: units::rad(m.value),
                        sigma: units::rad(m.sigma),
                    })
            })
            .transpose()?;
        let (mut model_position, mut model_heading) =
            (REST_MODEL_SIGMA_POSITION, REST_MODEL_SIGMA_HEADING_DEG);
        if let Some(m) = r.model_sigma {
            let mk = k("model_sigma");
            let Value::Table(t) = &m else {
                return Err(self.err(
                    &mk,
                    format!(
                        "expected {{ position = m, heading = degrees }} (either or both), found {}",
                        describe(&m)
                    ),
                ));
            };
            self.table_keys(t, &mk, &["position", "heading"])?;
            if let Some(x) = t.get("position") {
                let kk = format!("{mk}.position");
                let s = self
                    .number_in(
                        x,
                        &kk,
                        "m",
                        "the model-error σ of a rest position in m (> 0)",
                    )?
                    .0;
                let s = self.positive(s, &kk, "the model-error σ of a rest position in m")?;
                model_position = self.range(s, &kk, &ranges::REST_MODEL_POSITION)?;
            }
            if let Some(x) = t.get("heading") {
                let kk = format!("{mk}.heading");
                let s = self
                    .number_in(
                        x,
                        &kk,
                        "degrees",
                        "the model-error σ of a rest heading in degrees (> 0)",
                    )?
                    .0;
                let s = self.positive(s, &kk, "the model-error σ of a rest heading in degrees")?;
                model_heading = self.range(s, &kk, &ranges::REST_MODEL_HEADING)?;
            }
        }
        Ok(Rest {
            x: Measured {
                value: xy[0],
                sigma: sig[0],
            },
            y: Measured {
                value: xy[1],
                sigma: sig[1],
            },
            heading,
            model_sigma_position: model_position,
            model_sigma_heading: units::rad(model_heading),
        })
    }

    /// One `[[vehicles.marks]]` table at `key` (`vehicles[i].marks[j]`):
    /// the wheel by name, at least two finite points `[x, y]` (m, survey
    /// coordinates), the survey σ (m, > 0) and the model's own σ (m, ≥ 0;
    /// default `model_default`, the vehicle's rest-position model σ).
    /// That a `[vehicles.rest]` goes with it is checked in
    /// [`Self::rest_rules`].
    pub(super) fn marks(
        &self,
        m: RawMarks,
        key: &str,
        model_default: f64,
    ) -> Result<Marks, CaseError> {
        let k = |s: &str| format!("{key}.{s}");
        let names = WHEEL_NAMES.map(|n| format!("\"{n}\"")).join(", ");
        let wheel = self.required(
            m.wheel.as_ref(),
            &k("wheel"),
            &format!("the wheel that left the mark, one of {names}"),
        )?;
        let wheel = WHEEL_NAMES.iter().position(|n| n == wheel).ok_or_else(|| {
            self.err(
                &k("wheel"),
                format!(
                    "expected the wheel that left the mark, one of {names}; found {:?}",
                    clip(wheel, 40)
                ),
            )
        })?;
        let expected =
            "at least two points [x, y] in m (ground frame, survey coordinates) on the mark";
        let raw = self.required(m.points.as_ref(), &k("points"), expected)?;
        if raw.len() < 2 {
            return Err(self.err(
                &k("points"),
                format!("expected {expected}, found {} point(s)", raw.len()),
            ));
        }
        let mut points = Vec::with_capacity(raw.len());
        for (j, p) in raw.iter().enumerate() {
            let pk = format!("{}[{j}]", k("points"));
            let Value::Array(a) = p else {
                return Err(self.err(
                    &pk,
                    format!("expected a point [x, y] in m, found {}", describe(p)),
                ));
            };
            let (xy, _) = self.vector(a, &pk, &[2], "a point [x, y] in m", "m")?;
            for (c, x) in xy.iter().enumerate() {
                self.range(*x, &format!("{pk}[{c}]"), &ranges::SCENE_COORDINATE)?;
            }
            points.push([xy[0], xy[1]]);
        }
        let what = "the survey σ of a mark point in m";
        let sigma = self.required(m.sigma.as_ref(), &k("sigma"), &format!("{what} (> 0)"))?;
        let sigma = self
            .number_in(sigma, &k("sigma"), "m", &format!("{what} (> 0)"))?
            .0;
        let sigma = self.positive(sigma, &k("sigma"), what)?;
        let model_sigma = match &m.model_sigma {
            None => model_default,
            Some(v) => {
                let what = "the model-error σ of a mark point in m (≥ 0)";
                let s = self.number_in(v, &k("model_sigma"), "m", what)?.0;
                if s < 0.0 {
                    return Err(self.err(&k("model_sigma"), format!("expected {what}, found {s}")));
                }
                s
            }
        };
        Ok(Marks {
            wheel,
            points,
            sigma,
            model_sigma,
        })
    }

    /// `[scene]`.
    pub(super) fn scene(&self, s: RawScene) -> Result<Scene, CaseError> {
        let point_of_impact = s
            .point_of_impact
            .as_ref()
            .map(|p| {
                let expected = "the point of impact [x, y] in m (ground frame)";
                let (xy, _) = self.vector(p, "scene.point_of_impact", &[2], expected, "m")?;
                for (j, x) in xy.iter().enumerate() {
                    self.range(
                        *x,
                        &format!("scene.point_of_impact[{j}]"),
                        &ranges::SCENE_COORDINATE,
                    )?;
                }
                Ok([xy[0], xy[1]])
            })
            .transpose()?;
        let friction = s
            .friction
            .map(|f| {
                let m = self.uncertain(
                    &f,
                    "scene.friction",
                    "the tyre–road friction coefficient μ",
                    "1",
                )?;
                if m.value <= 0.0 {
                    return Err(self.err(
                        "scene.friction",
                        format!(
                            "expected a tyre–road friction coefficient (> 0), found {}",
                            m.value
                        ),
                    ));
                }
                self.range_uncertain(m, "scene.friction", &ranges::ROAD_FRICTION)
            })
            .transpose()?;
        let grade = s.grade.as_ref().map(|g| self.scene_grade(g)).transpose()?;
        let zones = s
            .zones
            .iter()
            .flatten()
            .enumerate()
            .map(|(i, z)| self.zone(z, i))
            .collect::<Result<Vec<_>, _>>()?;
        let zone_blend = s
            .zone_blend
            .as_ref()
            .map(|w| self.zone_blend(w))
            .transpose()?;
        if zone_blend.is_some() && zones.is_empty() {
            self.warnings.borrow_mut().push((
                "scene.zone_blend".into(),
                "given without [[scene.zones]]: there is no zone edge to blend; not used".into(),
            ));
        }
        Ok(Scene {
            point_of_impact,
            friction,
            grade,
            zones,
            zone_blend,
        })
    }

    /// The case-level rules of `[vehicles.rest]` (`docs/case-format.md`,
    /// "Trajectory to rest"): the trajectory needs the vehicle's geometry
    /// and wheel states, its contact point (the CG at separation is placed
    /// from the point of impact through it), `[scene] point_of_impact` and
    /// `friction`; and a run-out of the same vehicle would count the same
    /// path to rest twice.
    pub(super) fn rest_rules(
        &self,
        vehicles: &[crate::case::Vehicle; 2],
        scene: &Scene,
    ) -> Result<(), CaseError> {
        if vehicles.iter().all(|v| v.rest.is_none()) {
            let unused = [
                ("scene.grade", scene.grade.is_some(), "the grade enters"),
                (
                    "scene.zones",
                    !scene.zones.is_empty(),
                    "the friction zones enter",
                ),
            ];
            for (key, given, what) in unused {
                if given {
                    self.warnings.borrow_mut().push((
                        key.into(),
                        format!(
                            "given without any [vehicles.rest]: {what} only the trajectories to rest (a [vehicles.runout] takes its own grade and drag); not used"
                        ),
                    ));
                }
            }
        }
        for (i, v) in vehicles.iter().enumerate() {
            if v.rest.is_none() && !v.marks.is_empty() {
                return Err(self.err(
                    &format!("vehicles[{i}].marks"),
                    format!(
                        "given without vehicles[{i}].rest: a tyre mark is predicted from the trajectory to rest, which is simulated only for a vehicle with a surveyed rest position; expected a [vehicles.rest] with the marks (docs/case-format.md, \"Tyre marks\")"
                    ),
                ));
            }
            if v.rest.is_none() {
                continue;
            }
            let k = |s: &str| format!("vehicles[{i}].{s}");
            if v.evidence.runout.is_some() {
                return Err(self.err(
                    &k("rest"),
                    format!(
                        "given together with {}: the rest position and the run-out (distance, rotation) describe the same path to rest, and the fit would count that evidence twice; expected one of them (docs/case-format.md, \"Trajectory to rest\")",
                        k("runout")
                    ),
                ));
            }
            let Some(c) = &v.chassis else {
                return Err(self.err(
                    &k("wheelbase"),
                    "missing; expected the wheelbase in m (> 0) with [vehicles.rest]: the trajectory to rest needs the wheels' positions (wheelbase, track, wheels)",
                ));
            };
            if c.wheels.is_none() {
                return Err(self.err(
                    &k("wheels"),
                    format!(
                        "missing; expected the wheels' states after the impact with [vehicles.rest]: one for all wheels or four [front left, front right, rear left, rear right], each {WHEEL_FORMS}"
                    ),
                ));
            }
            if v.body.contact.is_none() {
                return Err(self.err(
                    &k("contact"),
                    "missing; expected the contact point [x, y, z] (body frame, from the CG) with [vehicles.rest]: the CG at separation is placed from [scene] point_of_impact through it, and the post-impact yaw rate needs it",
                ));
            }
            if scene.point_of_impact.is_none() {
                return Err(self.err(
                    "scene.point_of_impact",
                    format!(
                        "missing; expected the point of impact [x, y] in m (ground frame) with {}: where the trajectory to rest starts",
                        k("rest")
                    ),
                ));
            }
            if scene.friction.is_none() {
                return Err(self.err(
                    "scene.friction",
                    format!(
                        "missing; expected the tyre–road friction coefficient μ (a number, or {{ value, sigma }}) with {}",
                        k("rest")
                    ),
                ));
            }
        }
        Ok(())
    }
}
