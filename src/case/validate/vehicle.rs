//! `[[vehicles]]`: mass, inertia, speed, heading, contact, the outline,
//! `[vehicles.after]` and the evidence (run-out, departure, EDR, crush).

use nalgebra::Vector3;

use toml::Value;

use super::forms::ComponentForms;
use super::{Input, Validator, describe};
use crate::case::diagnostics::clip;
use crate::case::ranges;
use crate::case::raw::{RawAfter, RawEdr, RawRunout, RawVehicle};
use crate::case::{
    After, AngularVelocity, CaseError, ContactBounds, Edr, Evidence, InputKey, Measured, Quantity,
    Runout, UncertainInput, Vehicle, VelocityFrame,
};
use crate::physics::RigidBody;
use crate::physics::runout;
use crate::units;

impl Validator<'_> {
    /// `kind = "fixed"`: an immovable partner with a label and, for the
    /// sketch, a face width; nothing of a vehicle's state may be given
    /// (`docs/case-format.md`, "Fixed objects"). Its heading is set from the
    /// normal once the impact is read ([`Validator::case`]).
    fn fixed_object(&self, v: RawVehicle, i: usize) -> Result<Vehicle, CaseError> {
        let k = |s: &str| format!("vehicles[{i}].{s}");
        let label = self.required(v.label, &k("label"), "a string naming the fixed object")?;
        let given = [
            ("mass", v.mass.is_some()),
            ("inertia", v.inertia.is_some()),
            ("speed", v.speed.is_some()),
            ("heading", v.heading.is_some()),
            ("contact", v.contact.is_some()),
            ("frame", v.frame.is_some()),
            ("after", v.after.is_some()),
            ("runout", v.runout.is_some()),
            ("departure", v.departure.is_some()),
            ("edr", v.edr.is_some()),
            ("ees", v.ees.is_some()),
            ("deformation_energy", v.deformation_energy.is_some()),
            ("length", v.length.is_some()),
            ("wheelbase", v.wheelbase.is_some()),
            ("track", v.track.is_some()),
            ("cg_to_front_axle", v.cg_to_front_axle.is_some()),
            ("cg_height", v.cg_height.is_some()),
            ("wheels", v.wheels.is_some()),
            ("rest", v.rest.is_some()),
            ("marks", v.marks.is_some()),
        ];
        if let Some((key, _)) = given.iter().find(|(_, g)| *g) {
            let why = match *key {
                "contact" | "frame" => {
                    "the contact point of a fixed object is on the vehicle only (give it there)"
                }
                "heading" => "a fixed object's orientation is its face's normal, [impact] normal",
                "after" | "runout" | "departure" | "edr" | "ees" | "deformation_energy"
                | "rest" | "marks" => {
                    "a fixed object does not move; give the evidence on the vehicle"
                }
                _ => "a fixed object is immovable: it has no mass, inertia or speed to give",
            };
            return Err(self.err(
                &k(key),
                format!(
                    "not allowed with kind = \"fixed\": {why}; expected only label, kind and width"
                ),
            ));
        }
        Ok(Vehicle {
            label,
            body: RigidBody::fixed(),
            speed: Quantity::Known(0.0),
            heading: Quantity::Known(0.0),
            after: None,
            evidence: Evidence::default(),
            contact_bounds: None,
            chassis: None,
            rest: None,
            marks: Vec::new(),
            length: None,
            width: v
                .width
                .map(|x| {
                    let x = self
                        .number_in(&x, &k("width"), "m", "the width of the face in m (> 0)")?
                        .0;
                    let x = self.positive(x, &k("width"), "the width of the face in m")?;
                    self.range(x, &k("width"), &ranges::FACE_WIDTH)
                })
                .transpose()?,
        })
    }

    /// A frame key of body-frame data: `"iso"` (ISO 8855) or `"sae"` (SAE
    /// J211: y right, z down); `default` where absent. `true` for SAE.
    fn sae(&self, v: Option<&str>, key: &str, default: bool) -> Result<bool, CaseError> {
        match v {
            None => Ok(default),
            Some("iso") => Ok(false),
            Some("sae") => Ok(true),
            Some(other) => Err(self.err(
                key,
                format!(
                    "expected \"iso\" (ISO 8855: x forward, y left, z up) or \"sae\" (SAE J211: x forward, y right, z down), found {:?}",
                    clip(other, 60)
                ),
            )),
        }
    }

    pub(super) fn vehicle(
        &self,
        v: RawVehicle,
        i: usize,
        uncertain: &mut Vec<UncertainInput>,
    ) -> Result<Vehicle, CaseError> {
        let k = |s: &str| format!("vehicles[{i}].{s}");
        match v.kind.as_deref() {
            None | Some("vehicle") => {}
            Some("fixed") => return self.fixed_object(v, i),
            Some(other) => {
                return Err(self.err(
                    &k("kind"),
                    format!(
                        "expected \"vehicle\" or \"fixed\", found {:?}",
                        clip(other, 60)
                    ),
                ));
            }
        }
        let chassis = self.chassis(&v, i)?;
        let label = self.required(v.label, &k("label"), "a string naming the vehicle")?;
        let positive_input = |x: Option<f64>,
                              input: &Input,
                              key: &str,
                              what: &str|
         -> Result<f64, CaseError> {
            let x = x.expect("not a bounds form");
            let low = match *input {
                Input::Normal { value, sigma } => value - 3.0 * sigma,
                Input::Uniform { lo, .. } => lo,
                _ => x,
            };
            match *input {
                _ if x > 0.0 && low > 0.0 => Ok(x),
                Input::Exact(x) => Err(self.err(key, format!("expected {what} (> 0), found {x}"))),
                _ => Err(self.err(key, format!("expected {what} (> 0) also 3σ below its value and over its whole uniform range, found {input:?}"))),
            }
        };
        let mass = self.required(v.mass, &k("mass"), "the mass in kg")?;
        let mass_input = self.input(&mass, &k("mass"), "the mass in kg (> 0)", "kg", false)?;
        let mass = self.nominal(mass_input, InputKey::Mass(i), 1.0, uncertain);
        let mass = positive_input(mass, &mass_input, &k("mass"), "the mass in kg")?;
        self.range_input(&mass_input, &k("mass"), &ranges::MASS)?;
        let inertia = self.required(v.inertia, &k("inertia"), "[roll, pitch, yaw] in kg·m²")?;
        if inertia.len() != 3 {
            return Err(self.err(
                &k("inertia"),
                format!(
                    "expected [roll, pitch, yaw] in kg·m², found {} component(s)",
                    inertia.len()
                ),
            ));
        }
        let mut inertia_v = Vector3::zeros();
        for (j, x) in inertia.iter().enumerate() {
            let key = format!("{}[{j}]", k("inertia"));
            let input = self.input(
                x,
                &key,
                "a moment of inertia in kg·m² (> 0)",
                "kg·m²",
                false,
            )?;
            let nominal = self.nominal(input, InputKey::Inertia(i, j), 1.0, uncertain);
            inertia_v[j] = positive_input(nominal, &input, &key, "a moment of inertia in kg·m²")?;
            self.range_input(&input, &key, &ranges::INERTIA)?;
        }
        let speed = self.required(v.speed, &k("speed"), "a number (m/s) or { min, max }")?;
        let (speed, recorded_speed) = match self.speed_window(&speed, &k("speed"))? {
            Some((bounds, recorded)) => (bounds, Some(recorded)),
            None => (
                self.input(&speed, &k("speed"), "a number (m/s)", "m/s", true)?,
                None,
            ),
        };
        self.range_input(&speed, &k("speed"), &ranges::SPEED)?;
        let speed = match speed {
            Input::Bounds { min, max } => Quantity::Bounded { min, max },
            other => Quantity::Known(
                self.nominal(other, InputKey::Speed(i), 1.0, uncertain)
                    .expect("known"),
            ),
        };
        let heading = self.required(
            v.heading,
            &k("heading"),
            "a number (degrees) or { min, max }",
        )?;
        let heading = self.input(
            &heading,
            &k("heading"),
            "a number (degrees)",
            "degrees",
            true,
        )?;
        self.range_input(&heading, &k("heading"), &ranges::HEADING)?;
        let heading = match heading {
            Input::Bounds { min, max } => {
                if max - min > 360.0 {
                    return Err(self.err(
                        &k("heading"),
                        format!("expected bounds spanning at most 360°, found {min}..{max}"),
                    ));
                }
                Quantity::Bounded {
                    min: units::rad(min),
                    max: units::rad(max),
                }
            }
            other => Quantity::Known(
                self.nominal(other, InputKey::Heading(i), units::rad(1.0), uncertain)
                    .expect("known"),
            ),
        };
        // SAE J211 body axes to ISO 8855: y and z change sign
        // (docs/conventions.md, "SAE J211 vehicle frame").
        let sae = self.sae(v.frame.as_deref(), &k("frame"), false)?;
        let (contact, contact_bounds) = match v.contact {
            Some(Value::Table(t)) => (None, Some(self.contact_bounds(&t, &k("contact"), sae)?)),
            Some(Value::Array(c)) => {
                if c.len() != 3 {
                    return Err(self.err(&k("contact"), format!("expected [x, y, z] in m (body frame, from the CG), found {} component(s)", c.len())));
                }
                let mut r = Vector3::zeros();
                for (j, x) in c.iter().enumerate() {
                    let key = format!("{}[{j}]", k("contact"));
                    let input = self.input(
                        x,
                        &key,
                        "a coordinate in m (body frame, from the CG)",
                        "m",
                        false,
                    )?;
                    self.range_input(&input, &key, &ranges::CONTACT)?;
                    let input = if sae && j > 0 { input.negated() } else { input };
                    r[j] = self
                        .nominal(input, InputKey::Contact(i, j), 1.0, uncertain)
                        .expect("not bounds");
                }
                (Some(r), None)
            }
            Some(other) => {
                return Err(self.err(
                    &k("contact"),
                    format!(
                        "expected [x, y, z] in m (body frame, from the CG), or {{ min = [x, y, z], max = [x, y, z] }} where only a box is known; found {}",
                        describe(&other)
                    ),
                ));
            }
            None => (None, None),
        };
        let rest = match v.rest {
            Some(r) => Some(self.rest(r, &k("rest"))?),
            None => None,
        };
        let marks = v
            .marks
            .into_iter()
            .flatten()
            .enumerate()
            .map(|(j, m)| {
                let model = rest.map_or(crate::case::REST_MODEL_SIGMA_POSITION, |r| {
                    r.model_sigma_position
                });
                self.marks(m, &format!("{}[{j}]", k("marks")), model)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let after = match v.after {
            Some(a) => Some(self.after(a, &k("after"))?),
            None => None,
        };
        let runout = match v.runout {
            Some(r) => Some(self.runout(r, &k("runout"))?),
            None => None,
        };
        let departure = v
            .departure
            .map(|d| {
                self.measured(&d, &k("departure"), "degrees")
                    .and_then(|m| self.range_measured(m, &k("departure"), &ranges::HEADING))
                    .map(|m| Measured {
                        value: units::rad(m.value),
                        sigma: units::rad(m.sigma),
                    })
            })
            .transpose()?;
        let edr = match v.edr {
            Some(e) => Some(self.edr(e, &k("edr"))?),
            None => None,
        };
        let ees = v
            .ees
            .map(|e| self.measured(&e, &k("ees"), "m/s"))
            .transpose()?;
        if let Some(e) = ees
            && e.value <= 0.0
        {
            return Err(self.err(
                &format!("{}.value", k("ees")),
                format!(
                    "expected an energy-equivalent speed in m/s (> 0), found {}",
                    e.value
                ),
            ));
        }
        if let Some(e) = ees {
            self.range_measured(e, &k("ees"), &ranges::EES)?;
        }
        let energy = v
            .deformation_energy
            .map(|e| self.measured(&e, &k("deformation_energy"), "J"))
            .transpose()?;
        if let Some(e) = energy
            && e.value < 0.0
        {
            return Err(self.err(
                &format!("{}.value", k("deformation_energy")),
                format!(
                    "expected a deformation energy in J (≥ 0), found {}",
                    e.value
                ),
            ));
        }
        if let Some(e) = energy {
            self.range_measured(e, &k("deformation_energy"), &ranges::ENERGY)?;
        }
        // EES (`docs/evidence.md`): E = ½ m EES², σ_E = m EES σ_EES (mass nominal).
        let deformation_energy = match (ees, energy) {
            (Some(_), Some(_)) => {
                return Err(self.err(
                    &k("deformation_energy"),
                    "given together with ees; expected one of them (ees in m/s or deformation_energy in J)",
                ));
            }
            (Some(e), None) => Some(Measured {
                value: 0.5 * mass * e.value * e.value,
                sigma: mass * e.value * e.sigma,
            }),
            (None, e) => e,
        };
        let evidence = Evidence {
            runout,
            departure,
            edr,
            recorded_speed,
            deformation_energy,
            ees,
        };
        Ok(Vehicle {
            label,
            body: RigidBody::vehicle(mass, inertia_v, contact),
            speed,
            heading,
            after,
            evidence,
            contact_bounds,
            chassis,
            rest,
            marks,
            length: v
                .length
                .map(|x| {
                    let x = self
                        .number_in(&x, &k("length"), "m", "the overall length in m (> 0)")?
                        .0;
                    let x = self.positive(x, &k("length"), "the overall length in m")?;
                    self.range(x, &k("length"), &ranges::LENGTH)
                })
                .transpose()?,
            width: v
                .width
                .map(|x| {
                    let x = self
                        .number_in(&x, &k("width"), "m", "the overall width in m (> 0)")?
                        .0;
                    let x = self.positive(x, &k("width"), "the overall width in m")?;
                    self.range(x, &k("width"), &ranges::WIDTH)
                })
                .transpose()?,
        })
    }

    /// `speed = { min, max, value, sigma }` (`docs/case-format.md`): an
    /// unknown within `[min, max]` measured with σ (a recorder's pre-crash
    /// speed). `None` for any other form (read by [`Validator::input`]);
    /// a table mixing bounds and a measurement must have all four keys, and
    /// the value must lie within the bounds.
    fn speed_window(
        &self,
        v: &toml::Value,
        key: &str,
    ) -> Result<Option<(Input, Measured)>, CaseError> {
        let toml::Value::Table(t) = v else {
            return Ok(None);
        };
        let has = |k: &str| t.contains_key(k);
        if !((has("min") || has("max")) && (has("value") || has("sigma"))) {
            return Ok(None);
        }
        let forms = "{ min, max, value, sigma } in m/s: an unknown speed within [min, max] measured as value ± sigma";
        self.table_keys(t, key, &["min", "max", "value", "sigma"])?;
        for k in ["min", "max", "value", "sigma"] {
            if !has(k) {
                return Err(self.err(&format!("{key}.{k}"), format!("missing; expected {forms}")));
            }
        }
        let pick = |keys: [&str; 2]| -> toml::Value {
            toml::Value::Table(
                keys.iter()
                    .map(|k| (k.to_string(), t[*k].clone()))
                    .collect(),
            )
        };
        let bounds = self.input(&pick(["min", "max"]), key, "a number (m/s)", "m/s", true)?;
        let Input::Bounds { min, max } = bounds else {
            unreachable!("a {{ min, max }} table read with bounds allowed is bounds")
        };
        let table = pick(["value", "sigma"]);
        let toml::Value::Table(vs) = &table else {
            unreachable!("picked as a table")
        };
        let (value, sigma) = self.value_sigma(vs, key, "m/s", forms)?;
        let m = self.range_measured(Measured { value, sigma }, key, &ranges::SPEED)?;
        if !(min..=max).contains(&value) {
            return Err(self.err(
                &format!("{key}.value"),
                format!(
                    "expected the measured speed within [min, max] = [{min}, {max}] m/s, found {value}: bounds that exclude the measurement contradict it (to state a recorder that reads low, put the reading at min; docs/evidence.md, \"Recorded pre-crash speed\")"
                ),
            ));
        }
        Ok(Some((bounds, m)))
    }

    pub(super) fn runout(&self, r: RawRunout, key: &str) -> Result<Runout, CaseError> {
        let k = |s: &str| format!("{key}.{s}");
        let distance = self.required(
            r.distance.as_ref(),
            &k("distance"),
            "the CG's path from separation to rest as { value, sigma } in m",
        )?;
        let distance = self.measured(distance, &k("distance"), "m")?;
        if distance.value <= 0.0 {
            return Err(self.err(
                &k("distance.value"),
                format!(
                    "expected a run-out distance in m (> 0), found {}",
                    distance.value
                ),
            ));
        }
        let distance = self.range_measured(distance, &k("distance"), &ranges::DISTANCE)?;
        let positive = |u: Measured, key: &str, what: &str| -> Result<Measured, CaseError> {
            if u.value > 0.0 {
                Ok(u)
            } else {
                Err(self.err(key, format!("expected {what} (> 0), found {}", u.value)))
            }
        };
        let (drag, friction_braked) = match (r.drag, r.friction, r.braked) {
            (Some(d), None, None) => {
                let d = self.uncertain(&d, &k("drag"), "a drag factor f = a/g", "1")?;
                let d = positive(d, &k("drag"), "a drag factor")?;
                (self.range_uncertain(d, &k("drag"), &ranges::DRAG)?, None)
            }
            (None, Some(f), Some(b)) => {
                let f =
                    self.uncertain(&f, &k("friction"), "a tyre–road friction coefficient", "1")?;
                let f = positive(f, &k("friction"), "a friction coefficient")?;
                let f = self.range_uncertain(f, &k("friction"), &ranges::ROAD_FRICTION)?;
                let b = self.uncertain(
                    &b,
                    &k("braked"),
                    "the share of the weight on braked wheels, 0–1",
                    "1",
                )?;
                if !(b.value > 0.0 && b.value <= 1.0) {
                    return Err(self.err(
                        &k("braked"),
                        format!(
                            "expected the share of the weight on braked wheels in (0, 1], found {}",
                            b.value
                        ),
                    ));
                }
                let b = self.range_uncertain(b, &k("braked"), &ranges::BRAKED)?;
                (runout::drag_factor(f, b), Some((f, b)))
            }
            (None, Some(_), None) => {
                return Err(self.err(&k("braked"), "missing; expected the share of the weight on braked wheels (0–1) with friction (drag = friction × braked)"));
            }
            (None, None, Some(_)) => {
                return Err(self.err(&k("friction"), "missing; expected the tyre–road friction coefficient with braked (drag = friction × braked)"));
            }
            (None, None, None) => {
                return Err(self.err(&k("drag"), "missing; expected a drag factor (a number or { value, sigma }), or friction and braked"));
            }
            (Some(_), _, _) => {
                return Err(self.err(&k("drag"), "given together with friction or braked; expected either drag, or friction and braked"));
            }
        };
        let grade = match r.grade {
            Some(g) => {
                let g = self.uncertain(
                    &g,
                    &k("grade"),
                    "a grade (rise over run, positive uphill)",
                    "1",
                )?;
                if g.value.abs() >= 1.0 {
                    return Err(self.err(&k("grade"), format!("expected a grade as rise over run with |grade| < 1 (0.05 for 5 %), found {}", g.value)));
                }
                self.range_uncertain(g, &k("grade"), &ranges::GRADE)?
            }
            None => Measured::exact(0.0),
        };
        let deceleration = runout::deceleration(drag, grade);
        if deceleration.value <= 0.0 {
            return Err(self.err(
                &k("grade"),
                format!("expected a grade the vehicle can stop on: drag {} on grade {} gives a deceleration of {:.3} m/s² (≤ 0)", drag.value, grade.value, deceleration.value),
            ));
        }
        let rotation = r
            .rotation
            .map(|v| {
                self.measured(&v, &k("rotation"), "degrees")
                    .and_then(|m| self.range_measured(m, &k("rotation"), &ranges::ROTATION))
                    .map(|m| Measured {
                        value: units::rad(m.value),
                        sigma: units::rad(m.sigma),
                    })
            })
            .transpose()?;
        Ok(Runout {
            distance,
            drag,
            friction_braked,
            grade,
            deceleration,
            rotation,
        })
    }

    /// `contact = { min = [x, y, z], max = [x, y, z] }`: a box (m, body
    /// frame, from the CG) with min ≤ max in every component.
    /// With `sae`, the box is given in SAE J211 axes (y and z flipped).
    fn contact_bounds(
        &self,
        t: &toml::Table,
        key: &str,
        sae: bool,
    ) -> Result<ContactBounds, CaseError> {
        self.table_keys(t, key, &["min", "max"])?;
        let expected = "[x, y, z] in m (body frame, from the CG)";
        let corner = |name: &str| -> Result<Vector3<f64>, CaseError> {
            let k = format!("{key}.{name}");
            let v = self.required(t.get(name), &k, expected)?;
            let Value::Array(a) = v else {
                return Err(self.err(&k, format!("expected {expected}, found {}", describe(v))));
            };
            if a.len() != 3 {
                return Err(self.err(
                    &k,
                    format!("expected {expected}, found {} component(s)", a.len()),
                ));
            }
            let (x, _) = self.vector(a, &k, &[3], expected, "m")?;
            for (j, x) in x.iter().enumerate() {
                self.range(*x, &format!("{k}[{j}]"), &ranges::CONTACT)?;
            }
            Ok(Vector3::new(x[0], x[1], x[2]))
        };
        let (min, max) = (corner("min")?, corner("max")?);
        if let Some(j) = (0..3).find(|&j| min[j] > max[j]) {
            return Err(self.err(
                key,
                format!(
                    "expected min ≤ max in every component, found min[{j}] = {} > max[{j}] = {}",
                    min[j], max[j]
                ),
            ));
        }
        if sae {
            // y and z change sign, so each pair of bounds swaps.
            let flip = |v: Vector3<f64>| Vector3::new(v.x, -v.y, -v.z);
            let (a, b) = (flip(max), flip(min));
            return Ok(ContactBounds {
                min: Vector3::new(min.x, a.y, a.z),
                max: Vector3::new(max.x, b.y, b.z),
            });
        }
        Ok(ContactBounds { min, max })
    }

    pub(super) fn edr(&self, e: RawEdr, key: &str) -> Result<Edr, CaseError> {
        let k = |s: &str| format!("{key}.{s}");
        let dv = self.required(
            e.delta_v.as_ref(),
            &k("delta_v"),
            "[longitudinal, lateral] in m/s (body frame), or the components recorded as { x = … } / { x = …, y = … }",
        )?;
        let components = self.components(
            dv,
            e.delta_v_sigma,
            &k("delta_v"),
            &k("delta_v_sigma"),
            &ComponentForms {
                names: &["x", "y"],
                lens: &[2],
                array: "2 components [longitudinal, lateral]",
                what: "the recorder's Δv (body frame: x longitudinal, y lateral)",
            },
            "m/s",
            &ranges::DELTA_V,
        )?;
        // SAE J211: the lateral component (and the module's y, z) are
        // positive to the right (down); ranges were checked as written.
        let sae = self.sae(e.frame.as_deref(), &k("frame"), false)?;
        let flip = |axis: usize, x: f64| if sae && axis > 0 { -x } else { x };
        let mut delta_v = [None; 2];
        for (axis, m) in components {
            delta_v[axis] = Some(Measured {
                value: flip(axis, m.value),
                sigma: m.sigma,
            });
        }
        let position = match e.position {
            Some(p) => {
                let (p, _) = self.vector(
                    &p,
                    &k("position"),
                    &[3],
                    "[x, y, z] in m (body frame, from the CG): where the recorder module sits",
                    "m",
                )?;
                self.range_all(&p, &k("position"), &ranges::CONTACT)?;
                Some(Vector3::new(p[0], flip(1, p[1]), flip(2, p[2])))
            }
            None => None,
        };
        Ok(Edr { delta_v, position })
    }

    pub(super) fn after(&self, a: RawAfter, key: &str) -> Result<After, CaseError> {
        let k = |s: &str| format!("{key}.{s}");
        if a.velocity.is_none() && a.speed.is_none() && a.angular_velocity.is_none() {
            return Err(self.err(
                key,
                "empty: expected at least one measured component: velocity (with velocity_sigma), speed = { value, sigma } or angular_velocity (with angular_velocity_sigma)",
            ));
        }
        let frames = "\"body\" (ISO 8855), \"sae\" (body, SAE J211 axes) or \"ground\"";
        // `"sae"`: body-frame values in SAE J211 axes, turned into ISO 8855
        // here (docs/conventions.md, "SAE J211 vehicle frame").
        let (frame, sae) = match a.frame.as_deref() {
            Some("body") => (VelocityFrame::Body, false),
            Some("sae") => (VelocityFrame::Body, true),
            Some("ground") => (VelocityFrame::Ground, false),
            Some(other) => {
                return Err(self.err(
                    &k("frame"),
                    format!("expected {frames}, found {:?}", clip(other, 60)),
                ));
            }
            None if a.velocity.is_some() => {
                return Err(self.err(
                    &k("frame"),
                    format!("missing; expected {frames}: the frame of velocity"),
                ));
            }
            // No velocity: the frame enters nothing (rates say their own
            // axes in angular_velocity_frame).
            None => (VelocityFrame::Ground, false),
        };
        let components = match &a.velocity {
            Some(v) => self.components(
                v,
                a.velocity_sigma,
                &k("velocity"),
                &k("velocity_sigma"),
                &ComponentForms {
                    names: &["x", "y", "z"],
                    lens: &[2, 3],
                    array: "2 or 3 components [vx, vy(, vz)]",
                    what: "the post-impact velocity of the CG",
                },
                "m/s",
                &ranges::SPEED,
            )?,
            None => {
                if a.velocity_sigma.is_some() {
                    return Err(self.err(&k("velocity_sigma"), "given without velocity"));
                }
                if a.frame.is_some() {
                    return Err(self.err(
                        &k("frame"),
                        "given without velocity: it names the frame of the velocity components (a speed is horizontal and the rates are about body axes in any case)",
                    ));
                }
                vec![]
            }
        };
        let speed = match &a.speed {
            Some(v) => {
                let m = self.measured(v, &k("speed"), "m/s")?;
                if m.value < 0.0 {
                    return Err(self.err(
                        &k("speed.value"),
                        format!(
                            "expected the horizontal speed of the CG in m/s (≥ 0, a magnitude; a direction is `departure`), found {}",
                            m.value
                        ),
                    ));
                }
                Some(self.range_measured(m, &k("speed"), &ranges::SPEED)?)
            }
            None => None,
        };
        // SAE J211: y and z of a body-frame velocity change sign (ranges
        // were checked on the numbers as written).
        let components: Vec<(usize, Measured)> = components
            .into_iter()
            .map(|(axis, m)| {
                if sae && axis > 0 {
                    (
                        axis,
                        Measured {
                            value: -m.value,
                            sigma: m.sigma,
                        },
                    )
                } else {
                    (axis, m)
                }
            })
            .collect();
        let (velocity_axes, velocity) = components.into_iter().unzip();
        if a.angular_velocity_frame.is_some() && a.angular_velocity.is_none() {
            return Err(self.err(
                &k("angular_velocity_frame"),
                "given without angular_velocity",
            ));
        }
        let rates_sae = self.sae(
            a.angular_velocity_frame.as_deref(),
            &k("angular_velocity_frame"),
            sae,
        )?;
        let angular_velocity = match a.angular_velocity {
            None => {
                if a.angular_velocity_sigma.is_some() {
                    return Err(self.err(
                        &k("angular_velocity_sigma"),
                        "given without angular_velocity",
                    ));
                }
                AngularVelocity::None
            }
            Some(w) => {
                let (mut w, factors) = self.vector(
                    &w,
                    &k("angular_velocity"),
                    &[1, 3],
                    "3 components [roll, pitch, yaw] or 1 [yaw] in rad/s",
                    "rad/s",
                )?;
                self.range_all(&w, &k("angular_velocity"), &ranges::RATE)?;
                // SAE J211: pitch and yaw rates change sign, roll does not
                // (y and z flip; x stays).
                if rates_sae {
                    let n = w.len();
                    for (j, x) in w.iter_mut().enumerate() {
                        if n == 1 || j > 0 {
                            *x = -*x;
                        }
                    }
                }
                let ws = self.sigmas(
                    a.angular_velocity_sigma,
                    &k("angular_velocity_sigma"),
                    &factors,
                    "rad/s",
                    &ranges::RATE,
                )?;
                let m = |j: usize| Measured {
                    value: w[j],
                    sigma: ws[j],
                };
                if w.len() == 1 {
                    AngularVelocity::Yaw(m(0))
                } else {
                    AngularVelocity::Full([m(0), m(1), m(2)])
                }
            }
        };
        Ok(After {
            frame,
            velocity,
            velocity_axes,
            speed,
            angular_velocity,
        })
    }
}
