//! The case file as written: serde structures that mirror the TOML keys of
//! `docs/case-format.md`. Unknown keys are rejected here; meaning, units and
//! ranges are checked when a raw case is validated into a [`super::Case`].
//!
//! Keys that take several forms (`speed = 19.4` or `speed = { min, max }`) are
//! kept as TOML values and read by hand, so that errors can say which form
//! was expected.

use serde::{Deserialize, Serialize};
use toml::Value;

/// Top level of a case file.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCase {
    /// Case name.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Free text.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Model name.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    /// The truth, where known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub truth: Option<RawTruth>,
    /// Informational values from a simulator protocol (not used in the fit).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub protocol: Option<RawProtocol>,
    /// Impulse and collision frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub impact: Option<RawImpact>,
    /// Priors (pseudo-measurements) on derived quantities.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub priors: Option<RawPriors>,
    /// Exactly two vehicles.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vehicles: Option<Vec<RawVehicle>>,
    /// The scene in the ground frame: point of impact and tyre–road
    /// friction, for the post-impact trajectories (`docs/trajectory.md`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scene: Option<RawScene>,
}

/// `[scene]`: what the post-impact trajectories to rest need of the road.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScene {
    /// `[x, y]`, m, ground frame: the point of impact O (the contact point).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub point_of_impact: Option<Vec<Value>>,
    /// Tyre–road friction coefficient μ: a number or `{ value, sigma }`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<Value>,
    /// The road's grade, `{ x = G_X, y = G_Y }`: rise over run along the
    /// ground axes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grade: Option<Value>,
    /// m (≥ 0): the width over which the zones' edges are blended.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zone_blend: Option<Value>,
    /// `[[scene.zones]]`: friction zones.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zones: Option<Vec<RawZone>>,
}

/// `[[scene.zones]]`: a polygon of the road with its own friction.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawZone {
    /// `[[x, y], ...]`, m, ground frame: the vertices in order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub polygon: Option<Value>,
    /// The zone's friction coefficient: a number (known).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<Value>,
}

/// `[vehicles.rest]`: the surveyed rest position.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRest {
    /// `[x, y]`, m, ground frame: the CG at rest.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position: Option<Vec<Value>>,
    /// m: one σ for both coordinates or `[σx, σy]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position_sigma: Option<Value>,
    /// Degrees: `{ value, sigma }`, the heading at rest.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heading: Option<Value>,
    /// The trajectory model's own error, added in quadrature:
    /// `{ position = m, heading = deg }`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model_sigma: Option<Value>,
}

/// `[truth]`.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTruth {
    /// `[v1, v2]`, m/s (or strings with units, `docs/case-format.md`, "Units").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speeds: Option<Vec<Value>>,
    /// `[h1, h2]`, degrees (or strings with units).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub headings: Option<Vec<Value>>,
    /// `[n, t, b]`, N·s (or strings with units).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub impulse: Option<Vec<Value>>,
}

/// `[protocol]`: what a simulator's protocol states, recorded but not fitted.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawProtocol {
    /// Software that produced the protocol.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub software: Option<String>,
    /// Coefficient of restitution set in the simulator.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub restitution: Option<f64>,
    /// Tyre–road friction coefficient set in the simulator.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub road_friction: Option<f64>,
}

/// `[priors]`: each `{ value, sigma }`.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPriors {
    /// θ = S_n/S_t.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub theta: Option<Value>,
    /// θ_b = S_b/S_t.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub theta_b: Option<Value>,
    /// Restitution at O.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub restitution: Option<Value>,
    /// |S|, N·s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub impulse: Option<Value>,
}

/// `[impact]`.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawImpact {
    /// `|S|` in N·s: a number (known) or `{ value, sigma }` (measured).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub impulse: Option<Value>,
    /// Heading of n, degrees: a number or an uncertain input.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub normal: Option<Value>,
    /// `[S_n, S_t, S_b]`, N·s (or strings with units), for `forward`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub impulse_vector: Option<Vec<Value>>,
    /// θ = S_n/S_t, for `forward`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub theta: Option<f64>,
    /// θ_b = S_b/S_t, for `forward`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub theta_b: Option<f64>,
    /// Restitution at O: a number (known; `forward`'s impact law),
    /// `{ min, max }` (bounds in the inverse) or `{ value, sigma }` (a measurement).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub restitution: Option<Value>,
    /// `ntb-ratio` only: `"same"` (eq. 13 as printed) or `"separate"` (θ_b for the binormal).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ratio: Option<String>,
    /// Coulomb friction coefficient between the vehicles (not the road's):
    /// the impulse stays within √(S_t² + S_b²) ≤ μ S_n.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<Value>,
    /// `model = "planar"` only: the impulse ratio as a fraction of its
    /// critical value, μ/μ₀: a number (`forward`'s law; an equality in the
    /// inverse) or `{ min, max }` within [0, 1].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub impulse_ratio_of_critical: Option<Value>,
}

/// `[[vehicles]]`.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawVehicle {
    /// Label.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// `"vehicle"` (the default) or `"fixed"` (a wall, a pole, a barrier).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    /// kg: a number, `{ value, sigma }` or `{ uniform = [lo, hi] }`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass: Option<Value>,
    /// `[roll, pitch, yaw]`, kg·m²; each a number or an uncertain input.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inertia: Option<Vec<Value>>,
    /// m/s: a number or `{ min, max }`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed: Option<Value>,
    /// Degrees: a number or `{ min, max }`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heading: Option<Value>,
    /// `[x, y, z]`, m, body frame, relative to the CG; each a number or an
    /// uncertain input; or `{ min = [x, y, z], max = [x, y, z] }`, a box the
    /// contact point lies in (the line of action is then fitted from the
    /// rotations, `docs/inverse.md`, "Line of action from the rotations").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact: Option<Value>,
    /// The axes of the vehicle's body-frame inputs (`contact`): `"iso"`
    /// (ISO 8855, the default) or `"sae"` (SAE J211, `docs/conventions.md`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frame: Option<String>,
    /// Post-impact measurements.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub after: Option<RawAfter>,
    /// Run-out from separation to rest.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub runout: Option<RawRunout>,
    /// Course angle of the CG at separation, degrees (ground frame): `{ value, sigma }`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub departure: Option<Value>,
    /// Event data recorder.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub edr: Option<RawEdr>,
    /// Energy-equivalent speed, m/s: `{ value, sigma }`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ees: Option<Value>,
    /// Deformation energy, J: `{ value, sigma }`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deformation_energy: Option<Value>,
    /// Overall length, m (> 0) or a string with a unit, for the report's sketch.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length: Option<Value>,
    /// Overall width, m (> 0) or a string with a unit, for the report's sketch.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub width: Option<Value>,
    /// Wheelbase, m (> 0), for the post-impact trajectory.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wheelbase: Option<Value>,
    /// Track width, m (> 0), front and rear, for the post-impact trajectory.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub track: Option<Value>,
    /// Distance from the CG to the front axle, m (0 < a < wheelbase).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cg_to_front_axle: Option<Value>,
    /// CG height above the road, m (> 0): switches on load transfer.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cg_height: Option<Value>,
    /// The wheels' states after the impact: one for all wheels, or four
    /// (front left, front right, rear left, rear right).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wheels: Option<Value>,
    /// The surveyed rest position.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rest: Option<RawRest>,
    /// Tyre marks, each of one wheel, surveyed as points.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub marks: Option<Vec<RawMarks>>,
}

/// `[[vehicles.marks]]`: a tyre mark of one wheel, surveyed as points.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMarks {
    /// `"front-left"`, `"front-right"`, `"rear-left"` or `"rear-right"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wheel: Option<String>,
    /// `[[x, y], …]`, m, ground frame (survey coordinates): points on the mark.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<Value>>,
    /// m: the survey σ of each point.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sigma: Option<Value>,
    /// m: the trajectory model's own σ of a point, added in quadrature
    /// (default: the vehicle's rest-position model σ).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model_sigma: Option<Value>,
}

/// `[vehicles.after]`.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAfter {
    /// `"body"` (ISO 8855), `"sae"` (body, SAE J211 axes) or `"ground"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frame: Option<String>,
    /// m/s: `[vx, vy]`, `[vx, vy, vz]`, or a table of the components
    /// measured (`{ x = 7.6 }`, `{ x = 7.6, z = 0.4 }`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub velocity: Option<Value>,
    /// m/s: one number, one per component (array form) or a table with the
    /// keys of `velocity` (table form).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub velocity_sigma: Option<Value>,
    /// m/s: the horizontal speed of the CG, `{ value, sigma }`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed: Option<Value>,
    /// rad/s (or strings with units), body axes: 3 components, or 1 (yaw).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub angular_velocity: Option<Vec<Value>>,
    /// rad/s: one number or one per component.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub angular_velocity_sigma: Option<Value>,
    /// The axes of `angular_velocity`: `"iso"` or `"sae"`; default `"sae"`
    /// with `frame = "sae"`, else `"iso"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub angular_velocity_frame: Option<String>,
}

/// `[vehicles.runout]`.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRunout {
    /// m: `{ value, sigma }`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distance: Option<Value>,
    /// Drag factor (dimensionless): a number or `{ value, sigma }`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drag: Option<Value>,
    /// Tyre–road friction coefficient: a number or `{ value, sigma }`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<Value>,
    /// Share of the weight on braked wheels, 0–1: a number or `{ value, sigma }`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub braked: Option<Value>,
    /// Grade, rise over run, positive uphill: a number or `{ value, sigma }`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grade: Option<Value>,
    /// Degrees, counter-clockwise positive: `{ value, sigma }`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotation: Option<Value>,
}

/// `[vehicles.edr]`.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawEdr {
    /// The axes of `delta_v`: `"iso"` (the default) or `"sae"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frame: Option<String>,
    /// m/s, body frame: `[longitudinal, lateral]`, or a table of the
    /// components recorded (`{ x = -12.3 }`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delta_v: Option<Value>,
    /// m/s: one number, two (array form) or a table with the keys of `delta_v`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delta_v_sigma: Option<Value>,
    /// `[x, y, z]`, m, body frame, relative to the CG: where the module sits.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position: Option<Vec<Value>>,
}

/// The keys a table of the case file accepts at `path` (table names, no
/// indices: `["vehicles", "after"]`), read from the raw structure's derived
/// `Deserialize`, so that messages list exactly what serde accepts.
pub fn keys_at(path: &[&str]) -> Option<&'static [&'static str]> {
    Some(match path {
        [] => fields::<RawCase>(),
        ["truth"] => fields::<RawTruth>(),
        ["protocol"] => fields::<RawProtocol>(),
        ["impact"] => fields::<RawImpact>(),
        ["priors"] => fields::<RawPriors>(),
        ["vehicles"] => fields::<RawVehicle>(),
        ["vehicles", "after"] => fields::<RawAfter>(),
        ["vehicles", "runout"] => fields::<RawRunout>(),
        ["vehicles", "edr"] => fields::<RawEdr>(),
        ["vehicles", "rest"] => fields::<RawRest>(),
        ["vehicles", "marks"] => fields::<RawMarks>(),
        ["scene"] => fields::<RawScene>(),
        ["scene", "zones"] => fields::<RawZone>(),
        _ => return None,
    })
}

const STRING: &str = "a string";
const NUMBER: &str = "a number";
const NUMBERS: &str = "an array of numbers, or of strings with units";
const TABLE: &str = "a table";

/// What the key at `path` (table and key names, no indices) holds, or with
/// `element` each element of it, for a message about a value of the wrong
/// type. Keys read as a TOML value (several forms) are checked in validation
/// and are not listed.
pub fn expected_at(path: &[&str], element: bool) -> Option<&'static str> {
    let whole = match path {
        ["name" | "description" | "model"] => STRING,
        ["truth" | "protocol" | "impact" | "priors" | "scene"] => TABLE,
        ["vehicles"] if element => return Some("a [[vehicles]] table"),
        ["vehicles"] => "an array of [[vehicles]] tables",
        ["truth", "speeds" | "headings" | "impulse"] => NUMBERS,
        ["protocol", "software"] => STRING,
        ["protocol", "restitution" | "road_friction"] => NUMBER,
        ["impact", "impulse_vector"] => NUMBERS,
        ["impact", "theta" | "theta_b"] => NUMBER,
        ["impact", "ratio"] => STRING,
        ["vehicles", "label"] => STRING,
        ["vehicles", "inertia"] => "an array",
        ["vehicles", "after" | "runout" | "edr" | "rest"] => TABLE,
        ["vehicles", "frame"] => STRING,
        ["vehicles", "after", "frame" | "angular_velocity_frame"] => STRING,
        ["vehicles", "edr", "frame"] => STRING,
        ["vehicles", "after", "angular_velocity"] => NUMBERS,
        ["vehicles", "edr", "position"] => NUMBERS,
        ["vehicles", "rest", "position"] => NUMBERS,
        ["vehicles", "marks"] if element => return Some("a [[vehicles.marks]] table"),
        ["vehicles", "marks"] => "an array of [[vehicles.marks]] tables",
        ["vehicles", "marks", "wheel"] => STRING,
        ["vehicles", "marks", "points"] => "an array of points [x, y] in m",
        ["scene", "point_of_impact"] => NUMBERS,
        ["scene", "zones"] if element => return Some("a [[scene.zones]] table"),
        ["scene", "zones"] => "an array of [[scene.zones]] tables",
        _ => return None,
    };
    // The elements of an array of numbers may be strings with units: they
    // are read (and their errors given) in validation.
    match (element, whole) {
        (false, w) => Some(w),
        (true, _) => None,
    }
}

/// The field names `T`'s derived `Deserialize` passes to `deserialize_struct`.
fn fields<'de, T: Deserialize<'de>>() -> &'static [&'static str] {
    use serde::de::{Error, Visitor};
    struct Probe<'a>(&'a mut &'static [&'static str]);
    impl<'de> serde::Deserializer<'de> for Probe<'_> {
        type Error = serde::de::value::Error;
        fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Self::Error> {
            Err(Error::custom("not a struct"))
        }
        fn deserialize_struct<V: Visitor<'de>>(
            self,
            _: &'static str,
            fields: &'static [&'static str],
            _: V,
        ) -> Result<V::Value, Self::Error> {
            *self.0 = fields;
            Err(Error::custom("probed"))
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
            bytes byte_buf option unit unit_struct newtype_struct seq tuple
            tuple_struct map enum identifier ignored_any
        }
    }
    let mut fields: &'static [&'static str] = &[];
    let _ = T::deserialize(Probe(&mut fields));
    fields
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_read_from_the_structures() {
        assert_eq!(
            keys_at(&["truth"]),
            Some(&["speeds", "headings", "impulse"][..])
        );
        let vehicle = keys_at(&["vehicles"]).unwrap();
        assert!(vehicle.contains(&"mass") && vehicle.contains(&"runout"));
        assert!(vehicle.contains(&"marks"));
        assert_eq!(vehicle.len(), 23);
        assert_eq!(
            keys_at(&["vehicles", "marks"]),
            Some(&["wheel", "points", "sigma", "model_sigma"][..])
        );
        assert_eq!(keys_at(&["vehicles", "mass"]), None);
    }

    #[test]
    fn every_typed_key_says_what_it_holds() {
        assert_eq!(expected_at(&["model"], false), Some("a string"));
        assert_eq!(
            expected_at(&["vehicles", "after", "angular_velocity"], false),
            Some("an array of numbers, or of strings with units")
        );
        // Its elements may be strings with units: checked in validation.
        assert_eq!(
            expected_at(&["vehicles", "after", "angular_velocity"], true),
            None
        );
        assert_eq!(
            expected_at(&["vehicles", "edr", "frame"], false),
            Some("a string")
        );
        // A key of several forms is checked in validation, not here.
        assert_eq!(expected_at(&["vehicles", "mass"], false), None);
    }
}
