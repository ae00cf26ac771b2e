//! The forms an input number takes (a number, `{ value, sigma }`,
//! `{ uniform = [lo, hi] }`, `{ min, max }`, a list of σ) and their checks.

use toml::Value;

use super::{Validator, describe};
use crate::case::ranges::Range;
use crate::case::units::Kind;
use crate::case::{CaseError, InputKey, Measured, Quantity, Spread, UncertainInput};

/// The forms an input number can take.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Input {
    Exact(f64),
    Bounds { min: f64, max: f64 },
    Normal { value: f64, sigma: f64 },
    Uniform { lo: f64, hi: f64 },
}

impl Input {
    /// The same input with the opposite sign (a component read in axes of
    /// the opposite direction): bounds and a uniform range swap their ends.
    pub(crate) fn negated(self) -> Input {
        match self {
            Input::Exact(x) => Input::Exact(-x),
            Input::Bounds { min, max } => Input::Bounds {
                min: -max,
                max: -min,
            },
            Input::Normal { value, sigma } => Input::Normal {
                value: -value,
                sigma,
            },
            Input::Uniform { lo, hi } => Input::Uniform { lo: -hi, hi: -lo },
        }
    }
}

impl Validator<'_> {
    /// An input number: a number, `{ value, sigma }` (normal) or
    /// `{ uniform = [lo, hi] }`; with `bounds`, also `{ min, max }` (unknown).
    /// Any other mix of keys is ambiguous and an error.
    pub(super) fn input(
        &self,
        v: &Value,
        key: &str,
        what: &str,
        unit: &str,
        bounds: bool,
    ) -> Result<Input, CaseError> {
        let forms = if bounds {
            format!(
                "{what} when known, {{ min, max }} ({unit}) when unknown, or {{ value, sigma }} / {{ uniform = [lo, hi] }} when known but uncertain"
            )
        } else {
            format!("{what}, or {{ value, sigma }} / {{ uniform = [lo, hi] }} when uncertain")
        };
        let t = match v {
            Value::Table(t) => t,
            Value::Float(_) | Value::Integer(_) => {
                return Ok(Input::Exact(self.number(v, key, &forms)?));
            }
            Value::String(_) if Kind::of_case_unit(unit).is_some() => {
                return Ok(Input::Exact(self.number_in(v, key, unit, &forms)?.0));
            }
            other => {
                let lead = if forms.starts_with("a number") {
                    ""
                } else {
                    "a number: "
                };
                return Err(self.err(
                    key,
                    format!("expected {lead}{forms}, found {}", describe(other)),
                ));
            }
        };
        let keys: Vec<&str> = t.keys().map(String::as_str).collect();
        let entry = |k: &str| -> Result<(String, &Value), CaseError> {
            let key = format!("{key}.{k}");
            let x = t
                .get(k)
                .ok_or_else(|| self.err(&key, format!("missing; expected {forms}")))?;
            Ok((key, x))
        };
        let get = |k: &str| -> Result<(f64, Option<f64>), CaseError> {
            let (key, x) = entry(k)?;
            self.number_in(x, &key, unit, &format!("a finite number ({unit})"))
        };
        let mut sorted = keys.clone();
        sorted.sort_unstable();
        match sorted[..] {
            ["max", "min"] if bounds => {
                self.same_form(&[entry("min")?, entry("max")?], key, unit)?;
                let (min, max) = (get("min")?.0, get("max")?.0);
                if min > max {
                    return Err(self.err(
                        key,
                        format!("expected min ≤ max, found min {min} > max {max}"),
                    ));
                }
                Ok(Input::Bounds { min, max })
            }
            ["sigma", "value"] => {
                let (value, factor) = get("value")?;
                let (sk, sv) = entry("sigma")?;
                let sigma =
                    self.sigma_in(sv, &sk, unit, factor, &format!("a finite number ({unit})"))?;
                if sigma <= 0.0 {
                    return Err(self.err(
                        &format!("{key}.sigma"),
                        format!("expected a standard deviation in {unit} > 0, found {sigma}"),
                    ));
                }
                Ok(Input::Normal { value, sigma })
            }
            ["uniform"] => {
                let k = format!("{key}.uniform");
                let Some(Value::Array(a)) = t.get("uniform") else {
                    return Err(self.err(&k, format!("expected [lo, hi] in {unit}")));
                };
                if a.len() != 2 {
                    return Err(self.err(
                        &k,
                        format!("expected [lo, hi] in {unit}, found {} value(s)", a.len()),
                    ));
                }
                let (k0, k1) = (format!("{k}[0]"), format!("{k}[1]"));
                self.same_form(&[(k0.clone(), &a[0]), (k1.clone(), &a[1])], &k, unit)?;
                let expected = format!("a finite number ({unit})");
                let lo = self.number_in(&a[0], &k0, unit, &expected)?.0;
                let hi = self.number_in(&a[1], &k1, unit, &expected)?.0;
                if lo >= hi {
                    return Err(self.err(&k, format!("expected lo < hi, found [{lo}, {hi}]")));
                }
                Ok(Input::Uniform { lo, hi })
            }
            _ => {
                let allowed: &[&str] = if bounds {
                    &["min", "max", "value", "sigma", "uniform"]
                } else {
                    &["value", "sigma", "uniform"]
                };
                if let Some(bad) = keys.iter().find(|k| !allowed.contains(k)) {
                    return Err(self.err(
                        &format!("{key}.{bad}"),
                        format!("unknown key; expected one of {allowed:?}: {forms}"),
                    ));
                }
                // One key of a pair alone names the missing one.
                for (a, b) in [
                    ("min", "max"),
                    ("max", "min"),
                    ("value", "sigma"),
                    ("sigma", "value"),
                ] {
                    if sorted == [a] && (bounds || !a.starts_with('m')) {
                        return Err(
                            self.err(&format!("{key}.{b}"), format!("missing; expected {forms}"))
                        );
                    }
                }
                Err(self.err(key, format!("ambiguous table with keys {keys:?}: {{ min, max }} marks an unknown, {{ value, sigma }} and {{ uniform }} a known but uncertain input; expected {forms}")))
            }
        }
    }

    /// Records an uncertain input; returns its nominal value.
    pub(super) fn nominal(
        &self,
        input: Input,
        key: InputKey,
        to_si: f64,
        uncertain: &mut Vec<UncertainInput>,
    ) -> Option<f64> {
        match input {
            Input::Exact(x) => Some(x * to_si),
            Input::Bounds { .. } => None,
            Input::Normal { value, sigma } => {
                uncertain.push(UncertainInput {
                    key,
                    nominal: value * to_si,
                    spread: Spread::Normal {
                        sigma: sigma * to_si,
                    },
                });
                Some(value * to_si)
            }
            Input::Uniform { lo, hi } => {
                let (lo, hi) = (lo * to_si, hi * to_si);
                uncertain.push(UncertainInput {
                    key,
                    nominal: 0.5 * (lo + hi),
                    spread: Spread::Uniform { lo, hi },
                });
                Some(0.5 * (lo + hi))
            }
        }
    }

    /// A number (known) or `{ min, max }` (unknown within bounds).
    pub(super) fn quantity(&self, v: &Value, key: &str, unit: &str) -> Result<Quantity, CaseError> {
        let expected =
            format!("a number ({unit}) when known, or {{ min, max }} ({unit}) when unknown");
        match v {
            Value::Table(t) => {
                self.table_keys(t, key, &["min", "max"])?;
                let get = |k: &str| -> Result<f64, CaseError> {
                    let key = format!("{key}.{k}");
                    let x = t
                        .get(k)
                        .ok_or_else(|| self.err(&key, format!("missing; expected {expected}")))?;
                    self.number(x, &key, &format!("a finite number ({unit})"))
                };
                let (min, max) = (get("min")?, get("max")?);
                if min > max {
                    return Err(self.err(
                        key,
                        format!("expected min ≤ max, found min {min} > max {max}"),
                    ));
                }
                Ok(Quantity::Bounded { min, max })
            }
            other => Ok(Quantity::Known(self.number(other, key, &expected)?)),
        }
    }

    /// σ: one number for all components or one per component, each > 0
    /// and no wider than `range`. `factors` holds each component's unit
    /// (from [`Validator::vector`]): a bare σ is in the unit of its
    /// component, a string carries its own; a list is all strings or all
    /// bare numbers.
    pub(super) fn sigmas(
        &self,
        v: Option<Value>,
        key: &str,
        factors: &[Option<f64>],
        unit: &str,
        range: &Range,
    ) -> Result<Vec<f64>, CaseError> {
        let n = factors.len();
        let expected = format!("a standard deviation in {unit} (> 0), or a list of {n}");
        let v = self.required(v, key, &expected)?;
        let list = match &v {
            Value::Array(a) => {
                if a.len() != n {
                    return Err(self.err(
                        key,
                        format!("expected {expected}, found {} value(s)", a.len()),
                    ));
                }
                let items: Vec<(String, &Value)> = a
                    .iter()
                    .enumerate()
                    .map(|(j, x)| (format!("{key}[{j}]"), x))
                    .collect();
                self.same_form(&items, key, unit)?;
                items
                    .iter()
                    .zip(factors)
                    .map(|((k, x), f)| self.sigma_in(x, k, unit, *f, &expected))
                    .collect::<Result<Vec<_>, _>>()?
            }
            other => factors
                .iter()
                .map(|f| self.sigma_in(other, key, unit, *f, &expected))
                .collect::<Result<Vec<_>, _>>()?,
        };
        for (j, s) in list.iter().enumerate() {
            let key = if matches!(v, Value::Array(_)) {
                format!("{key}[{j}]")
            } else {
                key.to_string()
            };
            self.range_sigma(*s, &key, range)?;
            if *s <= 0.0 {
                return Err(self.err(
                    &key,
                    format!("expected a standard deviation in {unit} > 0, found {s}"),
                ));
            }
        }
        Ok(list)
    }

    /// A measurement: `{ value, sigma }` with σ > 0. A bare number (no σ)
    /// or a range (`{ uniform }`, `{ min, max }`) is an error saying so.
    pub(super) fn measured(&self, v: &Value, key: &str, unit: &str) -> Result<Measured, CaseError> {
        let expected = format!("a measurement {{ value, sigma }} in {unit}");
        match v {
            Value::Table(t) => {
                let (value, sigma) = self.value_sigma(t, key, unit, &expected)?;
                Ok(Measured { value, sigma })
            }
            Value::Float(_) | Value::Integer(_) => Err(self.err(
                key,
                format!(
                    "expected {expected}, found the bare number {}: evidence needs its standard deviation",
                    describe(v)
                ),
            )),
            Value::String(s) if Kind::of_case_unit(unit).is_some() => Err(self.err(
                key,
                format!(
                    "expected {expected}, found {}: evidence needs its standard deviation, {{ value = {s:?}, sigma = … }}",
                    describe(v)
                ),
            )),
            other => Err(self.err(
                key,
                format!("expected {expected}, found {}", describe(other)),
            )),
        }
    }

    /// A number (exact) or `{ value, sigma }`; `unit` "1" is dimensionless.
    pub(super) fn uncertain(
        &self,
        v: &Value,
        key: &str,
        what: &str,
        unit: &str,
    ) -> Result<Measured, CaseError> {
        let expected = format!("{what}: a number, or {{ value, sigma }} when uncertain");
        match v {
            Value::Table(t) => {
                let (value, sigma) = self.value_sigma(t, key, unit, &expected)?;
                Ok(Measured::new(value, sigma))
            }
            Value::Float(_) | Value::Integer(_) => {
                Ok(Measured::exact(self.number(v, key, &expected)?))
            }
            other => Err(self.err(
                key,
                format!("expected {expected}, found {}", describe(other)),
            )),
        }
    }

    /// The `{ value, sigma }` table of [`Self::measured`] and
    /// [`Self::uncertain`]: exactly these two keys, finite numbers, σ > 0.
    /// `expected` describes the whole key; `unit` "1" is dimensionless.
    pub(super) fn value_sigma(
        &self,
        t: &toml::Table,
        key: &str,
        unit: &str,
        expected: &str,
    ) -> Result<(f64, f64), CaseError> {
        let in_unit = if unit == "1" {
            String::new()
        } else {
            format!(" in {unit}")
        };
        let range = if t.contains_key("uniform") {
            Some("a uniform range { uniform = [lo, hi] }")
        } else if t.contains_key("min") || t.contains_key("max") {
            Some("bounds { min, max }")
        } else {
            None
        };
        if let Some(range) = range {
            return Err(self.err(
                key,
                format!(
                    "expected {expected}, found {range}: a range is not accepted here; give the value with its standard deviation"
                ),
            ));
        }
        if let Some(bad) = t.keys().find(|k| !matches!(k.as_str(), "value" | "sigma")) {
            return Err(self.err(
                &format!("{key}.{bad}"),
                format!("unknown key; expected {expected}"),
            ));
        }
        let entry = |k: &str| -> Result<(String, &Value), CaseError> {
            let key = format!("{key}.{k}");
            let x = t
                .get(k)
                .ok_or_else(|| self.err(&key, format!("missing; expected {expected}")))?;
            Ok((key, x))
        };
        let number = format!("a finite number{in_unit}");
        let (vk, vv) = entry("value")?;
        let (value, factor) = self.number_in(vv, &vk, unit, &number)?;
        let (sk, sv) = entry("sigma")?;
        let sigma = self.sigma_in(sv, &sk, unit, factor, &number)?;
        if sigma <= 0.0 {
            return Err(self.err(
                &format!("{key}.sigma"),
                format!("expected a standard deviation{in_unit} > 0, found {sigma}"),
            ));
        }
        Ok((value, sigma))
    }
}

/// How a vector of measured components may be written
/// ([`Validator::components`]).
pub(super) struct ComponentForms<'a> {
    /// The component names of the table form, by axis (`["x", "y", "z"]`).
    pub names: &'a [&'a str],
    /// The lengths the array form may have (its entries are axes 0, 1, …).
    pub lens: &'a [usize],
    /// What the array form holds, for messages ("2 or 3 components [vx, vy(, vz)]").
    pub array: &'a str,
    /// What the value is, for messages ("the post-impact velocity of the CG").
    pub what: &'a str,
}

impl Validator<'_> {
    /// A vector measured in any subset of its components with its σ
    /// (`docs/case-format.md`): an array of `forms.lens` numbers (axes 0, 1,
    /// …) with σ one number or one per component, or a table of named
    /// components `{ x = 7.6, z = 0.4 }` with σ one number or a table with
    /// the same keys. Returns (axis, measurement), axes increasing.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn components(
        &self,
        v: &Value,
        sigma: Option<Value>,
        key: &str,
        sigma_key: &str,
        forms: &ComponentForms,
        unit: &str,
        range: &Range,
    ) -> Result<Vec<(usize, Measured)>, CaseError> {
        let names = forms.names;
        let table_form = format!(
            "a table of the components measured {{ {} }} (any of them)",
            names.join(", ")
        );
        match v {
            Value::Array(a) => {
                let (x, factors) = self.vector(
                    a,
                    key,
                    forms.lens,
                    &format!("{} in {unit}, or {table_form}", forms.array),
                    unit,
                )?;
                self.range_all(&x, key, range)?;
                if let Some(Value::Table(_)) = &sigma {
                    return Err(self.err(
                        sigma_key,
                        format!(
                            "expected a standard deviation in {unit} (> 0) or a list of {} for the array form of {}; a table of σ goes with a table of components",
                            x.len(),
                            key.rsplit('.').next().unwrap_or(key)
                        ),
                    ));
                }
                let s = self.sigmas(sigma, sigma_key, &factors, unit, range)?;
                Ok(x.iter()
                    .zip(&s)
                    .enumerate()
                    .map(|(axis, (&value, &sigma))| (axis, Measured { value, sigma }))
                    .collect())
            }
            Value::Table(t) => {
                if t.is_empty() {
                    return Err(self.err(
                        key,
                        format!(
                            "expected {} as {table_form}, found an empty table",
                            forms.what
                        ),
                    ));
                }
                self.table_keys(t, key, names)?;
                let items: Vec<(String, &Value)> = names
                    .iter()
                    .filter_map(|n| t.get(*n).map(|x| (format!("{key}.{n}"), x)))
                    .collect();
                self.same_form(&items, key, unit)?;
                let mut values = Vec::new();
                for (axis, name) in names.iter().enumerate() {
                    if let Some(x) = t.get(*name) {
                        let k = format!("{key}.{name}");
                        let (x, f) =
                            self.number_in(x, &k, unit, &format!("a finite number ({unit})"))?;
                        self.range(x, &k, range)?;
                        values.push((axis, *name, x, f));
                    }
                }
                let factor_of = |name: &str| {
                    values
                        .iter()
                        .find(|(_, n, _, _)| *n == name)
                        .and_then(|(_, _, _, f)| *f)
                };
                let given: Vec<&str> = values.iter().map(|(_, n, _, _)| *n).collect();
                let expected = format!(
                    "a standard deviation in {unit} (> 0) for every component, or a table with the keys of {} ({})",
                    key.rsplit('.').next().unwrap_or(key),
                    given.join(", ")
                );
                let sigma = self.required(sigma, sigma_key, &expected)?;
                let sigmas: Vec<(String, f64)> = match &sigma {
                    Value::Table(st) => {
                        if let Some(bad) = st.keys().find(|k| !given.contains(&k.as_str())) {
                            return Err(self.err(
                                &format!("{sigma_key}.{bad}"),
                                format!(
                                    "unknown key: `{bad}` is not a component given in {key}; expected {expected}"
                                ),
                            ));
                        }
                        let mut out = Vec::new();
                        for name in &given {
                            let k = format!("{sigma_key}.{name}");
                            let s = st.get(*name).ok_or_else(|| {
                                self.err(&k, format!("missing; expected {expected}"))
                            })?;
                            out.push((
                                k.clone(),
                                self.sigma_in(s, &k, unit, factor_of(name), &expected)?,
                            ));
                        }
                        out
                    }
                    Value::Array(_) => {
                        return Err(self.err(
                            sigma_key,
                            format!(
                                "expected {expected}, found a list: with a table of components the σ are one number or a table with the same keys"
                            ),
                        ));
                    }
                    other => given
                        .iter()
                        .map(|name| {
                            self.sigma_in(other, sigma_key, unit, factor_of(name), &expected)
                                .map(|s| (sigma_key.to_string(), s))
                        })
                        .collect::<Result<Vec<_>, _>>()?,
                };
                let mut out = Vec::with_capacity(values.len());
                for ((axis, _, value, _), (k, s)) in values.into_iter().zip(sigmas) {
                    self.range_sigma(s, &k, range)?;
                    if s <= 0.0 {
                        return Err(self.err(
                            &k,
                            format!("expected a standard deviation in {unit} > 0, found {s}"),
                        ));
                    }
                    out.push((axis, Measured { value, sigma: s }));
                }
                Ok(out)
            }
            other => Err(self.err(
                key,
                format!(
                    "expected an array of {} in {unit}, or {table_form}, found {}",
                    forms.array,
                    describe(other)
                ),
            )),
        }
    }
}
