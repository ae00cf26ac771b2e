//! A `Case` built in code goes through the validation of a case file
//! (issue 10): `CaseBuilder::build` gives the same case, the same errors
//! (without a line: there is no text) and the same warnings as the file
//! that holds the same keys.

use std::path::Path;

use precrash::case::raw::{RawCase, RawVehicle};
use precrash::case::{self, BUILT_IN_CODE, CaseBuilder, CaseError, CaseText, ModelKind, TomlValue};

const SEED: &str = include_str!("../cases/seed-table1.toml");

fn raw(text: &str) -> RawCase {
    toml::from_str(text).expect("the test's case text is TOML of the case format")
}

/// The seed case with its first vehicle replaced by `edit` of it, built in code.
fn with_vehicle0(edit: impl FnOnce(&mut RawVehicle)) -> Result<case::Case, CaseError> {
    let mut raw = raw(SEED);
    let mut vehicles = raw.vehicles.take().unwrap();
    edit(&mut vehicles[0]);
    let mut builder = CaseBuilder::new(raw.name.clone().unwrap())
        .model(ModelKind::Rigid3d)
        .impact(raw.impact.take().unwrap())
        .truth(raw.truth.take().unwrap())
        .protocol(raw.protocol.take().unwrap());
    for v in vehicles {
        builder = builder.vehicle(v);
    }
    builder.build()
}

#[test]
fn a_case_built_in_code_is_the_case_of_the_same_keys() {
    let from_file = case::from_str(SEED, Path::new("seed.toml")).unwrap();
    let mut built = CaseBuilder::from_raw(raw(SEED))
        .source("seed.toml")
        .build()
        .unwrap();
    // The text differs: the file's own, and the keys written as TOML, which
    // read back as the same case.
    assert_eq!(from_file.text, CaseText::Read(SEED.to_string()));
    let CaseText::Built(Ok(toml)) = &built.text else {
        panic!(
            "a case built in code has its keys as TOML: {:?}",
            built.text
        );
    };
    let mut back = case::from_str(toml, Path::new("seed.toml")).unwrap();
    back.text = from_file.text.clone();
    assert_eq!(back, from_file);
    built.text = from_file.text.clone();
    assert_eq!(built, from_file);
    let unnamed = CaseBuilder::from(raw(SEED)).build().unwrap();
    assert_eq!(unnamed.source, Path::new(BUILT_IN_CODE));
}

#[test]
fn an_invalid_vehicle_built_in_code_is_refused_with_its_key() {
    let e = with_vehicle0(|v| v.mass = Some(TomlValue::Float(-2895.0))).unwrap_err();
    match &e {
        CaseError::Invalid { key, at, file, .. } => {
            assert_eq!(key, "vehicles[0].mass");
            assert_eq!(*at, None, "no text, no line");
            assert_eq!(file, Path::new(BUILT_IN_CODE));
        }
        other => panic!("expected an invalid key, got {other:?}"),
    }
    // The file with the same keys gives the same message, with its line.
    let text = SEED.replacen("mass = 2895.0", "mass = -2895.0", 1);
    let from_file = case::from_str(&text, Path::new(BUILT_IN_CODE))
        .unwrap_err()
        .to_string();
    assert_eq!(format!("{e} (line 25, column 1)"), from_file);
    assert!(from_file.contains("expected the mass in kg (> 0), found -2895"));
}

#[test]
fn a_missing_or_impossible_key_built_in_code_is_refused() {
    let e = with_vehicle0(|v| v.inertia = None).unwrap_err().to_string();
    assert!(e.contains("key `vehicles[0].inertia`: missing"), "{e}");
    let e = with_vehicle0(|v| {
        v.after.as_mut().unwrap().velocity_sigma = Some(TomlValue::Float(0.0));
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("vehicles[0].after.velocity_sigma"), "{e}");
    // A case built without its model is refused as a file without it is.
    let e = CaseBuilder::from_raw(RawCase {
        model: None,
        ..raw(SEED)
    })
    .build()
    .unwrap_err()
    .to_string();
    assert!(e.contains("key `model`: missing"), "{e}");
    // One vehicle is not a case.
    let e = CaseBuilder::new("one")
        .model(ModelKind::Rigid3d)
        .vehicle(raw(SEED).vehicles.unwrap().remove(0))
        .build()
        .unwrap_err()
        .to_string();
    assert!(e.contains("key `vehicles`"), "{e}");
}

#[test]
fn an_implausible_value_built_in_code_is_a_warning_naming_the_key() {
    let case = with_vehicle0(|v| v.mass = Some(TomlValue::Float(1e7))).unwrap();
    assert_eq!(
        case.warnings,
        [format!(
            "{BUILT_IN_CODE}: key `vehicles[0].mass`: 1e7 is outside the usual 50–60000 kg \
             for a mass; accepted, check it"
        )]
    );
}
