//! `[impact]`, `[priors]` and `[truth]`.

use nalgebra::Vector3;
use toml::Value;

use super::{Input, Validator};
use crate::case::diagnostics::clip;
use crate::case::ranges::{self, Range};
use crate::case::raw::{RawImpact, RawPriors, RawTruth};
use crate::case::{
    CaseError, ImpactSpec, ImpulseMagnitude, InputKey, Measured, Priors, Quantity, RatioMode,
    RatioOfCritical, Restitution, Truth, UncertainInput,
};
use crate::units;

impl Validator<'_> {
    pub(super) fn priors(&self, p: RawPriors, impact: &ImpactSpec) -> Result<Priors, CaseError> {
        let measured =
            |v: Option<Value>,
             key: &str,
             unit: &str,
             range: &Range|
             -> Result<Option<Measured>, CaseError> {
                match v {
                    None => Ok(None),
                    Some(v) => {
                        match self.input(
                            &v,
                            key,
                            &format!("{{ value, sigma }} ({unit})"),
                            unit,
                            false,
                        )? {
                            Input::Normal { value, sigma } => Ok(Some(self.range_measured(
                                Measured { value, sigma },
                                key,
                                range,
                            )?)),
                            _ => Err(self
                                .err(key, format!("expected a prior {{ value, sigma }} ({unit})"))),
                        }
                    }
                }
            };
        let restitution = measured(
            p.restitution,
            "priors.restitution",
            "–",
            &ranges::RESTITUTION,
        )?;
        if restitution.is_some()
            && matches!(
                impact.restitution,
                Some(Restitution::Measured(_) | Restitution::Known(_))
            )
        {
            return Err(self.err("priors.restitution", "ambiguous: [impact] restitution already gives a value; give the restitution once (as bounds there and a prior here is fine)"));
        }
        let impulse = measured(p.impulse, "priors.impulse", "N·s", &ranges::IMPULSE)?;
        if impulse.is_some() && impact.impulse.is_some() {
            return Err(self.err(
                "priors.impulse",
                "ambiguous: [impact] impulse already gives |S|; give it once",
            ));
        }
        Ok(Priors {
            theta: measured(p.theta, "priors.theta", "–", &ranges::RATIO)?,
            theta_b: measured(p.theta_b, "priors.theta_b", "–", &ranges::RATIO)?,
            restitution,
            impulse,
        })
    }

    pub(super) fn impact(
        &self,
        r: RawImpact,
        uncertain: &mut Vec<UncertainInput>,
    ) -> Result<ImpactSpec, CaseError> {
        let impulse = match r.impulse {
            None => None,
            Some(Value::Table(t)) => {
                let key = "impact.impulse";
                self.table_keys(&t, key, &["value", "sigma"])?;
                let get = |k: &str| -> Result<(String, &Value), CaseError> {
                    let key = format!("{key}.{k}");
                    let x = t.get(k).ok_or_else(|| {
                        self.err(&key, "missing; expected { value, sigma } in N·s")
                    })?;
                    Ok((key, x))
                };
                let (vk, vv) = get("value")?;
                let (value, factor) = self.number_in(vv, &vk, "N·s", "a number in N·s")?;
                let value = self.positive(value, &vk, "an impulse magnitude in N·s")?;
                let (sk, sv) = get("sigma")?;
                let sigma = self.sigma_in(sv, &sk, "N·s", factor, "a number in N·s")?;
                let sigma = self.positive(sigma, &sk, "a standard deviation in N·s")?;
                let m = Measured { value, sigma };
                let m = self.range_measured(m, "impact.impulse", &ranges::IMPULSE)?;
                Some(ImpulseMagnitude::Measured(m))
            }
            Some(other) => {
                let expected = "a number in N·s (known) or { value, sigma } (measured)";
                let v = self.number_in(&other, "impact.impulse", "N·s", expected)?.0;
                let v = self.positive(v, "impact.impulse", "an impulse magnitude in N·s")?;
                let v = self.range(v, "impact.impulse", &ranges::IMPULSE)?;
                Some(ImpulseMagnitude::Known(v))
            }
        };
        let normal = match r.normal {
            Some(n) => {
                let input = self.input(
                    &n,
                    "impact.normal",
                    "the heading of n in degrees",
                    "degrees",
                    false,
                )?;
                self.range_input(&input, "impact.normal", &ranges::HEADING)?;
                self.nominal(input, InputKey::Normal, units::rad(1.0), uncertain)
            }
            None => None,
        };
        let impulse_vector = match r.impulse_vector {
            Some(v) => {
                let (v, _) = self.vector(
                    &v,
                    "impact.impulse_vector",
                    &[3],
                    "[S_n, S_t, S_b] in N·s",
                    "N·s",
                )?;
                if v[0] < 0.0 {
                    return Err(self.err(
                        "impact.impulse_vector[0]",
                        format!("expected S_n ≥ 0 (compression), found {}", v[0]),
                    ));
                }
                self.range_all(&v, "impact.impulse_vector", &ranges::IMPULSE_COMPONENT)?;
                Some(Vector3::new(v[0], v[1], v[2]))
            }
            None => None,
        };
        let opt = |x: Option<f64>, key: &str| -> Result<Option<f64>, CaseError> {
            x.map(|x| {
                self.finite(x, key, "a finite number")?;
                self.range(x, key, &ranges::RATIO)
            })
            .transpose()
        };
        let theta = match r.theta {
            // θ = ±∞ is a central impact; TOML can write `inf`.
            Some(t) if t.is_infinite() => Some(t),
            t => opt(t, "impact.theta")?,
        };
        let restitution = match r.restitution {
            None => None,
            Some(v) => Some(self.restitution(&v)?),
        };
        let ratio = match r.ratio.as_deref() {
            None => None,
            Some("same") => Some(RatioMode::Same),
            Some("separate") => Some(RatioMode::Separate),
            Some(other) => {
                return Err(self.err(
                    "impact.ratio",
                    format!(
                        "expected \"same\" (the seed's eq. 13) or \"separate\", found {:?}",
                        clip(other, 60)
                    ),
                ));
            }
        };
        let friction = match r.friction {
            None => None,
            Some(mu) => {
                let input = self.input(
                    &mu,
                    "impact.friction",
                    "a Coulomb friction coefficient between the vehicles (> 0)",
                    "–",
                    false,
                )?;
                let nominal = self
                    .nominal(input, InputKey::Friction, 1.0, uncertain)
                    .expect("not bounds");
                let low = match input {
                    Input::Normal { value, sigma } => value - 3.0 * sigma,
                    Input::Uniform { lo, .. } => lo,
                    _ => nominal,
                };
                if !(nominal > 0.0 && low > 0.0) {
                    return Err(self.err("impact.friction", format!("expected a Coulomb friction coefficient between the vehicles (> 0, also 3σ below its value), found {input:?}")));
                }
                self.range_input(&input, "impact.friction", &ranges::VEHICLE_FRICTION)?;
                Some(nominal)
            }
        };
        let impulse_ratio_of_critical = match r.impulse_ratio_of_critical {
            None => None,
            Some(v) => Some(self.ratio_of_critical(&v)?),
        };
        Ok(ImpactSpec {
            impulse_ratio_of_critical,
            impulse,
            normal,
            impulse_vector,
            theta,
            theta_b: opt(r.theta_b, "impact.theta_b")?,
            restitution,
            ratio,
            friction,
        })
    }

    /// `restitution`: a number (known), `{ min, max }` (bounds) or `{ value, sigma }` (measured).
    pub(super) fn restitution(&self, v: &Value) -> Result<Restitution, CaseError> {
        Ok(
            match self.unit_interval(
                v,
                "impact.restitution",
                "a restitution",
                &ranges::RESTITUTION,
            )? {
                UnitInterval::Known(e) => Restitution::Known(e),
                UnitInterval::Bounds(min, max) => Restitution::Bounds { min, max },
                UnitInterval::Measured(m) => Restitution::Measured(m),
            },
        )
    }

    /// `[impact] impulse_ratio_of_critical` (planar): μ/μ₀ as a number, bounds
    /// or a measurement (a prior), within [0, 1].
    fn ratio_of_critical(&self, v: &Value) -> Result<RatioOfCritical, CaseError> {
        let what =
            "μ/μ₀ (friction opposes the slip at the impact centre, never drives or reverses it)";
        Ok(
            match self.unit_interval(
                v,
                "impact.impulse_ratio_of_critical",
                what,
                &ranges::RATIO_OF_CRITICAL,
            )? {
                UnitInterval::Known(f) => RatioOfCritical::Known(f),
                UnitInterval::Bounds(min, max) => RatioOfCritical::Bounds { min, max },
                UnitInterval::Measured(m) => RatioOfCritical::Measured(m),
            },
        )
    }

    /// A number (known), `{ min, max }` (bounds) or `{ value, sigma }`
    /// (measured) of a quantity that lies in [0, 1], each value checked.
    fn unit_interval(
        &self,
        v: &Value,
        key: &str,
        what: &str,
        range: &Range,
    ) -> Result<UnitInterval, CaseError> {
        let expected =
            "a number (known), { min, max } (bounds) or { value, sigma } (measured), within [0, 1]";
        let in_unit = |x: f64, key: &str| -> Result<f64, CaseError> {
            if (0.0..=1.0).contains(&x) {
                Ok(x)
            } else {
                Err(self.err(key, format!("expected {what} within [0, 1], found {x}")))
            }
        };
        match v {
            Value::Table(t) if t.contains_key("value") || t.contains_key("sigma") => {
                self.table_keys(t, key, &["value", "sigma"])?;
                let get = |k: &str| -> Result<f64, CaseError> {
                    let key = format!("{key}.{k}");
                    let x = t
                        .get(k)
                        .ok_or_else(|| self.err(&key, format!("missing; expected {expected}")))?;
                    self.number(x, &key, "a finite number")
                };
                let value = in_unit(get("value")?, &format!("{key}.value"))?;
                let sigma_key = format!("{key}.sigma");
                let sigma = self.positive(get("sigma")?, &sigma_key, "a standard deviation")?;
                let sigma = self.range_sigma(sigma, &sigma_key, range)?;
                Ok(UnitInterval::Measured(Measured { value, sigma }))
            }
            Value::Table(_) => match self.quantity(v, key, what)? {
                Quantity::Bounded { min, max } => Ok(UnitInterval::Bounds(
                    in_unit(min, &format!("{key}.min"))?,
                    in_unit(max, &format!("{key}.max"))?,
                )),
                Quantity::Known(e) => Ok(UnitInterval::Known(in_unit(e, key)?)),
            },
            other => Ok(UnitInterval::Known(in_unit(
                self.number(other, key, expected)?,
                key,
            )?)),
        }
    }

    pub(super) fn truth(&self, t: RawTruth) -> Result<Truth, CaseError> {
        let pair = |v: Option<Vec<Value>>,
                    key: &str,
                    what: &str,
                    unit: &str,
                    range: &Range|
         -> Result<Option<[f64; 2]>, CaseError> {
            v.map(|v| {
                let (v, _) = self.vector(&v, key, &[2], what, unit)?;
                self.range_all(&v, key, range)?;
                Ok([v[0], v[1]])
            })
            .transpose()
        };
        let headings = pair(
            t.headings,
            "truth.headings",
            "[h1, h2] in degrees",
            "degrees",
            &ranges::HEADING,
        )?
        .map(|h| h.map(units::rad));
        let impulse = t
            .impulse
            .map(|v| {
                let (v, _) = self.vector(&v, "truth.impulse", &[3], "[n, t, b] in N·s", "N·s")?;
                self.range_all(&v, "truth.impulse", &ranges::IMPULSE_COMPONENT)?;
                Ok(Vector3::new(v[0], v[1], v[2]))
            })
            .transpose()?;
        Ok(Truth {
            speeds: pair(
                t.speeds,
                "truth.speeds",
                "[v1, v2] in m/s",
                "m/s",
                &ranges::SPEED,
            )?,
            headings,
            impulse,
        })
    }
}

/// A quantity within [0, 1] as the case gives it.
enum UnitInterval {
    Known(f64),
    Bounds(f64, f64),
    Measured(Measured),
}
