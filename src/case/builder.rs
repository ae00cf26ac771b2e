//! A [`Case`] assembled in code, validated exactly as a case file is: the
//! builder holds the file's keys ([`super::raw`]) and [`CaseBuilder::build`]
//! runs the same validation, so a case made in code is refused, or warned
//! about, with the same messages as the file that holds the same keys.

use std::path::PathBuf;

use super::raw::{RawCase, RawImpact, RawPriors, RawProtocol, RawTruth, RawVehicle};
use super::{Case, CaseError, CaseText, ModelKind};

/// The name a case built in code goes by in messages, unless
/// [`CaseBuilder::source`] names another.
pub const BUILT_IN_CODE: &str = "<case built in code>";

/// Builds a validated [`Case`] from the keys of a case file
/// (`docs/case-format.md`), section by section.
///
/// A number of several forms (`speed = 19.4`, `speed = { min, max }`, a
/// string with a unit) is a [`toml::Value`], re-exported as
/// [`super::TomlValue`].
///
/// ```
/// use precrash::case::raw::{RawAfter, RawImpact, RawVehicle};
/// use precrash::case::{CaseBuilder, CaseError, ModelKind, TomlValue};
///
/// // `{ min = 0.0, max = 60.0 }`
/// fn bounds(min: f64, max: f64) -> TomlValue {
///     TomlValue::Table([("min".into(), min.into()), ("max".into(), max.into())].into_iter().collect())
/// }
/// let vehicle = |label: &str, mass: f64, heading: TomlValue, velocity: [f64; 3]| RawVehicle {
///     label: Some(label.into()),
///     mass: Some(mass.into()),
///     inertia: Some(vec![500.0.into(), 2000.0.into(), 2200.0.into()]),
///     speed: Some(bounds(0.0, 60.0)),
///     heading: Some(heading),
///     after: Some(RawAfter {
///         frame: Some("ground".into()),
///         velocity: Some(velocity.to_vec().into()),
///         velocity_sigma: Some(0.05.into()),
///         ..RawAfter::default()
///     }),
///     ..RawVehicle::default()
/// };
/// let impact = RawImpact {
///     impulse: Some(TomlValue::Table(
///         [("value".into(), 20000.0.into()), ("sigma".into(), 200.0.into())].into_iter().collect(),
///     )),
///     ..RawImpact::default()
/// };
///
/// let case = CaseBuilder::new("built in code")
///     .model(ModelKind::Rigid3d)
///     .vehicle(vehicle("Car 1", 1500.0, bounds(-30.0, 30.0), [8.0, 3.0, 0.0]))
///     .vehicle(vehicle("Car 2", 1200.0, 90.0.into(), [6.0, 9.0, 0.0]))
///     .impact(impact.clone())
///     .build()?;
/// assert_eq!(case.vehicles[1].body.mass, 1200.0);
///
/// // The same checks as a file: a negative mass is refused, naming the key.
/// let err = CaseBuilder::new("bad")
///     .model(ModelKind::Rigid3d)
///     .vehicle(vehicle("Car 1", -1500.0, bounds(-30.0, 30.0), [8.0, 3.0, 0.0]))
///     .vehicle(vehicle("Car 2", 1200.0, 90.0.into(), [6.0, 9.0, 0.0]))
///     .impact(impact)
///     .build()
///     .unwrap_err();
/// assert!(matches!(&err, CaseError::Invalid { key, .. } if key == "vehicles[0].mass"), "{err}");
/// # Ok::<(), CaseError>(())
/// ```
#[derive(Debug, Clone)]
pub struct CaseBuilder {
    raw: RawCase,
    source: PathBuf,
}

impl CaseBuilder {
    /// A case named `name`, with no sections yet.
    pub fn new(name: impl Into<String>) -> Self {
        Self::from_raw(RawCase {
            name: Some(name.into()),
            ..RawCase::default()
        })
    }

    /// A case from all its keys at once (as read from a file, or as
    /// [`super::synthetic::synthetic_case`] writes them).
    pub fn from_raw(raw: RawCase) -> Self {
        Self {
            raw,
            source: PathBuf::from(BUILT_IN_CODE),
        }
    }

    /// The name the case goes by in messages and [`Case::source`]
    /// (default [`BUILT_IN_CODE`]).
    pub fn source(mut self, path: impl Into<PathBuf>) -> Self {
        self.source = path.into();
        self
    }

    /// `description`.
    pub fn description(mut self, text: impl Into<String>) -> Self {
        self.raw.description = Some(text.into());
        self
    }

    /// `model`: required, as in a file.
    pub fn model(mut self, model: ModelKind) -> Self {
        self.raw.model = Some(model.name().into());
        self
    }

    /// One `[[vehicles]]` table, after those already added (a case needs two).
    pub fn vehicle(mut self, vehicle: RawVehicle) -> Self {
        self.raw.vehicles.get_or_insert_with(Vec::new).push(vehicle);
        self
    }

    /// `[impact]`.
    pub fn impact(mut self, impact: RawImpact) -> Self {
        self.raw.impact = Some(impact);
        self
    }

    /// `[priors]`.
    pub fn priors(mut self, priors: RawPriors) -> Self {
        self.raw.priors = Some(priors);
        self
    }

    /// `[truth]`.
    pub fn truth(mut self, truth: RawTruth) -> Self {
        self.raw.truth = Some(truth);
        self
    }

    /// `[protocol]`.
    pub fn protocol(mut self, protocol: RawProtocol) -> Self {
        self.raw.protocol = Some(protocol);
        self
    }

    /// Validates the keys as [`super::from_str`] validates a file's: the
    /// same [`CaseError`]s (without a line, as there is no text), and the
    /// same warnings in [`Case::warnings`]. The case's [`Case::text`] is
    /// [`CaseText::Built`]: the keys written as TOML, for the report.
    pub fn build(self) -> Result<Case, CaseError> {
        let text = CaseText::Built(toml::to_string(&self.raw).map_err(|e| e.to_string()));
        super::parse::from_raw(self.raw, &self.source, text)
    }
}

impl From<RawCase> for CaseBuilder {
    fn from(raw: RawCase) -> Self {
        Self::from_raw(raw)
    }
}
