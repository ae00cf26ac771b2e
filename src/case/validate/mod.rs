//! Validation of a [`RawCase`] into a [`Case`]: units, shapes, and the range
//! of every number ([`super::ranges`]). The input forms are in `forms`, the
//! sections in `vehicle` and `impact`.

mod forms;
mod impact;
mod road;
mod trajectory;
mod vehicle;

use std::cell::RefCell;
use std::path::Path;

use toml::Value;

use super::diagnostics::clip;
use super::ranges::{self, Range, num};
use super::raw::{RawCase, RawProtocol, RawVehicle};
use super::units::{self, Kind};
use super::{Case, CaseError, CaseText, Measured, ModelKind, Protocol};

pub(crate) use forms::Input;

/// Validates `raw`, read from `file`; also returns the warnings, each as
/// (key, message).
pub(crate) fn case(
    raw: RawCase,
    file: &Path,
    text: CaseText,
) -> Result<(Case, Vec<(String, String)>), CaseError> {
    let v = Validator {
        file,
        warnings: RefCell::new(Vec::new()),
    };
    let case = v.case(raw, text)?;
    Ok((case, v.warnings.into_inner()))
}

pub(crate) struct Validator<'a> {
    file: &'a Path,
    /// Implausible but possible values: (key, message).
    warnings: RefCell<Vec<(String, String)>>,
}

/// A TOML value as found, for messages.
fn describe(v: &Value) -> String {
    match v {
        Value::String(s) => format!("the string {:?}", clip(s, 60)),
        Value::Integer(i) => format!("{i}"),
        Value::Float(f) => num(*f),
        Value::Boolean(b) => format!("{b}"),
        Value::Datetime(d) => format!("the date {d}"),
        Value::Array(a) => format!("an array of {} elements", a.len()),
        Value::Table(t) => {
            let keys: Vec<String> = t.keys().map(|k| clip(k, 40)).collect();
            format!("a table with keys {}", clip(&format!("{keys:?}"), 120))
        }
    }
}

impl Validator<'_> {
    fn err(&self, key: &str, expected: impl Into<String>) -> CaseError {
        CaseError::invalid(self.file, key, expected)
    }

    fn required<T>(&self, v: Option<T>, key: &str, expected: &str) -> Result<T, CaseError> {
        v.ok_or_else(|| self.err(key, format!("missing; expected {expected}")))
    }

    fn finite(&self, x: f64, key: &str, expected: &str) -> Result<f64, CaseError> {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.err(key, format!("expected {expected}, found {x}")))
        }
    }

    fn positive(&self, x: f64, key: &str, expected: &str) -> Result<f64, CaseError> {
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            Err(self.err(key, format!("expected {expected} (> 0), found {x}")))
        }
    }

    fn number(&self, v: &Value, key: &str, expected: &str) -> Result<f64, CaseError> {
        let x = match v {
            Value::Float(f) => *f,
            Value::Integer(i) => *i as f64,
            other => {
                return Err(self.err(
                    key,
                    format!("expected {expected}, found {}", describe(other)),
                ));
            }
        };
        self.finite(x, key, expected)
    }

    /// A number in `unit`, the case unit of its key ("kg", "m/s",
    /// "degrees"; `docs/case-format.md`, "Units"): a bare number, or, where
    /// `unit` is that of a physical kind, a string `"<number> <unit>"`
    /// converted into it ([`super::units`]). Also returns the factor of the
    /// string's unit (`None` for a bare number), the unit of a σ that follows.
    fn number_in(
        &self,
        v: &Value,
        key: &str,
        unit: &str,
        expected: &str,
    ) -> Result<(f64, Option<f64>), CaseError> {
        let Some(kind) = Kind::of_case_unit(unit) else {
            return Ok((self.number(v, key, expected)?, None));
        };
        match v {
            Value::String(s) => match units::parse(s, kind) {
                Ok((x, factor)) => Ok((x, Some(factor))),
                Err(why) => Err(self.err(
                    key,
                    format!("expected {expected}, or a string \"<number> <unit>\" with a unit of {}; {why}", kind.name()),
                )),
            },
            Value::Float(_) | Value::Integer(_) => Ok((self.number(v, key, expected)?, None)),
            other => Err(self.err(
                key,
                format!(
                    "expected {expected}, or a string \"<number> <unit>\" (units of {}: {}), found {}",
                    kind.name(),
                    kind.accepted(),
                    describe(other)
                ),
            )),
        }
    }

    /// A standard deviation in `unit`: a string with its own unit, or a
    /// bare number in the unit of its value (`factor`, from
    /// [`Self::number_in`]; the case unit where the value was bare).
    fn sigma_in(
        &self,
        v: &Value,
        key: &str,
        unit: &str,
        factor: Option<f64>,
        expected: &str,
    ) -> Result<f64, CaseError> {
        let (s, own) = self.number_in(v, key, unit, expected)?;
        Ok(match (own, factor) {
            (None, Some(f)) => s * f,
            _ => s,
        })
    }

    /// The numbers of one array or table (`items`, each with its key) are
    /// all strings with units or all bare numbers, never mixed: the first
    /// number sets the form, the first of the other form is the error (tables
    /// and other values are judged by their own readers). `key` is the
    /// array's or table's.
    fn same_form(
        &self,
        items: &[(String, &Value)],
        key: &str,
        unit: &str,
    ) -> Result<(), CaseError> {
        let numeric = |v: &Value| match v {
            Value::String(_) => Some(true),
            Value::Float(_) | Value::Integer(_) => Some(false),
            _ => None,
        };
        let mut forms = items.iter().filter_map(|(k, v)| Some((k, *v, numeric(v)?)));
        let Some((first, _, with_unit)) = forms.next() else {
            return Ok(());
        };
        if let Some((k, v, _)) = forms.find(|(_, _, u)| *u != with_unit) {
            let form = if with_unit {
                "a string with a unit".to_string()
            } else {
                format!("a bare number in {unit}")
            };
            return Err(self.err(
                k,
                format!(
                    "expected {form}, as `{first}`: the numbers of `{key}` are all strings with units or all bare numbers, never mixed; found {}",
                    describe(v)
                ),
            ));
        }
        Ok(())
    }

    /// A vector `key` of one of the lengths `lens`, each component a number
    /// in `unit` or, all of them, strings with units (never mixed). Returns
    /// the components in `unit` and each one's factor (for its σ).
    fn vector(
        &self,
        v: &[Value],
        key: &str,
        lens: &[usize],
        expected: &str,
        unit: &str,
    ) -> Result<(Vec<f64>, Vec<Option<f64>>), CaseError> {
        if !lens.contains(&v.len()) {
            return Err(self.err(
                key,
                format!("expected {expected}, found {} component(s)", v.len()),
            ));
        }
        let items: Vec<(String, &Value)> = v
            .iter()
            .enumerate()
            .map(|(i, x)| (format!("{key}[{i}]"), x))
            .collect();
        self.same_form(&items, key, unit)?;
        let mut values = Vec::with_capacity(v.len());
        let mut factors = Vec::with_capacity(v.len());
        for (k, x) in &items {
            let (x, f) = self.number_in(x, k, unit, &format!("a finite number ({unit})"))?;
            values.push(x);
            factors.push(f);
        }
        Ok((values, factors))
    }

    fn table_keys(&self, t: &toml::Table, key: &str, allowed: &[&str]) -> Result<(), CaseError> {
        for k in t.keys() {
            if !allowed.contains(&k.as_str()) {
                return Err(self.err(
                    &format!("{key}.{k}"),
                    format!("unknown key; expected one of {allowed:?}"),
                ));
            }
        }
        Ok(())
    }

    /// `x` within `r`: an error naming the accepted range outside it, a
    /// warning outside the plausible range.
    fn range(&self, x: f64, key: &str, r: &Range) -> Result<f64, CaseError> {
        if !r.accepts(x) {
            return Err(self.err(
                key,
                format!(
                    "expected {} within {} (docs/case-format.md, \"Ranges\"), found {}",
                    r.what,
                    r.accepted(),
                    num(x)
                ),
            ));
        }
        if !r.plausible(x) {
            self.warnings.borrow_mut().push((
                key.to_string(),
                format!(
                    "{} is outside the usual {} for {}; accepted, check it",
                    num(x),
                    r.usual_range(),
                    r.what
                ),
            ));
        }
        Ok(x)
    }

    /// A standard deviation no wider than `r`'s accepted range.
    fn range_sigma(&self, s: f64, key: &str, r: &Range) -> Result<f64, CaseError> {
        if s > r.max_sigma() {
            return Err(self.err(
                key,
                format!(
                    "expected a standard deviation of {} no larger than {} (the width of its accepted range {}), found {}",
                    r.what,
                    num(r.max_sigma()),
                    r.accepted(),
                    num(s)
                ),
            ));
        }
        Ok(s)
    }

    /// Each number of an input form within `r`. Bounds `{ min, max }` mark
    /// a search range, not a value: they are checked but never warned about.
    fn range_input(&self, input: &Input, key: &str, r: &Range) -> Result<(), CaseError> {
        match *input {
            Input::Exact(x) => {
                self.range(x, key, r)?;
            }
            Input::Bounds { min, max } => {
                for (x, k) in [(min, "min"), (max, "max")] {
                    if !r.accepts(x) {
                        self.range(x, &format!("{key}.{k}"), r)?;
                    }
                }
            }
            Input::Normal { value, sigma } => {
                self.range(value, &format!("{key}.value"), r)?;
                self.range_sigma(sigma, &format!("{key}.sigma"), r)?;
            }
            Input::Uniform { lo, hi } => {
                self.range(lo, &format!("{key}.uniform[0]"), r)?;
                self.range(hi, &format!("{key}.uniform[1]"), r)?;
            }
        }
        Ok(())
    }

    /// A measurement `{ value, sigma }` within `r`.
    fn range_measured(&self, m: Measured, key: &str, r: &Range) -> Result<Measured, CaseError> {
        self.range(m.value, &format!("{key}.value"), r)?;
        self.range_sigma(m.sigma, &format!("{key}.sigma"), r)?;
        Ok(m)
    }

    /// A number (σ 0) or `{ value, sigma }` within `r`.
    fn range_uncertain(&self, u: Measured, key: &str, r: &Range) -> Result<Measured, CaseError> {
        if u.sigma == 0.0 {
            self.range(u.value, key, r)?;
        } else {
            self.range_measured(u, key, r)?;
        }
        Ok(u)
    }

    /// Each component `key[j]` within `r`.
    fn range_all(&self, v: &[f64], key: &str, r: &Range) -> Result<(), CaseError> {
        for (j, x) in v.iter().enumerate() {
            self.range(*x, &format!("{key}[{j}]"), r)?;
        }
        Ok(())
    }

    fn case(&self, raw: RawCase, text: CaseText) -> Result<Case, CaseError> {
        let name = self.required(raw.name, "name", "a string naming the case")?;
        if name.trim().is_empty() {
            return Err(self.err("name", "expected a non-empty string"));
        }
        let model = self.required(
            raw.model,
            "model",
            "\"rigid3d\", \"ntb-ratio\" or \"planar\"",
        )?;
        let model = ModelKind::from_name(&model).ok_or_else(|| {
            self.err(
                "model",
                format!(
                    "expected \"rigid3d\", \"ntb-ratio\" or \"planar\", found {:?}",
                    clip(&model, 60)
                ),
            )
        })?;
        let vehicles =
            self.required(raw.vehicles, "vehicles", "exactly two [[vehicles]] tables")?;
        let n = vehicles.len();
        let Ok([v1, v2]) = <[RawVehicle; 2]>::try_from(vehicles) else {
            return Err(self.err(
                "vehicles",
                format!("expected exactly two [[vehicles]] tables, found {n}"),
            ));
        };
        let mut uncertain = Vec::new();
        let vehicles = [
            self.vehicle(v1, 0, &mut uncertain)?,
            self.vehicle(v2, 1, &mut uncertain)?,
        ];
        let impact = self.impact(raw.impact.unwrap_or_default(), &mut uncertain)?;
        if impact.impulse_ratio_of_critical.is_some() && model != ModelKind::Planar {
            return Err(self.err(
                "impact.impulse_ratio_of_critical",
                format!("given with model {:?}: μ/μ₀ is Brach's planar impact law, expected model = \"planar\"", model.name()),
            ));
        }
        let mut vehicles = vehicles;
        self.fixed_partner(&mut vehicles, model, &impact)?;
        let priors = self.priors(raw.priors.unwrap_or_default(), &impact)?;
        let truth = self.truth(raw.truth.unwrap_or_default())?;
        let protocol = self.protocol(raw.protocol.unwrap_or_default())?;
        let scene = self.scene(raw.scene.unwrap_or_default())?;
        self.rest_rules(&vehicles, &scene)?;
        let case = Case {
            source: self.file.to_path_buf(),
            name,
            description: raw.description,
            model,
            vehicles,
            impact,
            truth,
            uncertain,
            priors,
            protocol,
            scene,
            warnings: Vec::new(),
            text,
        };
        match case.planar_data_error() {
            Some(e) => Err(e),
            None => Ok(case),
        }
    }

    /// The case-level rules of a fixed object (`docs/case-format.md`,
    /// "Fixed objects"): at most one, with `rigid3d`, `[impact] normal`
    /// given; its heading is that of its face's outward normal (−n for
    /// vehicle 2, +n for vehicle 1), which enters no formula.
    fn fixed_partner(
        &self,
        vehicles: &mut [super::Vehicle; 2],
        model: ModelKind,
        impact: &super::ImpactSpec,
    ) -> Result<(), CaseError> {
        let fixed: Vec<usize> = (0..2).filter(|&i| vehicles[i].body.fixed).collect();
        let Some(&i) = fixed.first() else {
            return Ok(());
        };
        if fixed.len() == 2 {
            return Err(self.err(
                "vehicles[1].kind",
                "expected at most one fixed object: two immovable partners cannot collide",
            ));
        }
        if model == ModelKind::NtbRatio {
            return Err(self.err(
                "model",
                format!(
                    "expected \"rigid3d\" or \"planar\" with a fixed object (vehicles[{i}].kind = \"fixed\"): the seed's ntb-ratio model is stated for two vehicles; found {:?}",
                    model.name()
                ),
            ));
        }
        let Some(normal) = impact.normal else {
            return Err(self.err(
                "impact.normal",
                format!(
                    "missing; expected the heading of n in degrees with a fixed object (vehicles[{i}]): the normal of its face, from vehicle 1 into vehicle 2 (for a pole, the vehicle's direction of approach at the contact)"
                ),
            ));
        };
        let outward = if i == 1 {
            normal + std::f64::consts::PI
        } else {
            normal
        };
        vehicles[i].heading = super::Quantity::Known(crate::units::rad(
            crate::units::normalize_deg(crate::units::deg(outward)),
        ));
        Ok(())
    }

    fn protocol(&self, p: RawProtocol) -> Result<Protocol, CaseError> {
        let number = |x: Option<f64>, key: &str, r: &Range| -> Result<Option<f64>, CaseError> {
            x.map(|x| {
                self.finite(x, key, &format!("{} (a finite number)", r.what))?;
                self.range(x, key, r)
            })
            .transpose()
        };
        Ok(Protocol {
            software: p.software,
            restitution: number(p.restitution, "protocol.restitution", &ranges::RESTITUTION)?,
            road_friction: number(
                p.road_friction,
                "protocol.road_friction",
                &ranges::ROAD_FRICTION,
            )?,
        })
    }
}
