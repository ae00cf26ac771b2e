//! Units in case files (issue 12): numbers written as strings with a unit
//! (`"35 mph"`, `"3451 lb"`) in every form (scalar, `{ value, sigma }`,
//! `{ min, max }`, `{ uniform }`, arrays, σ lists), each against a value
//! converted by hand from the exact factors of NIST SP 811
//! (ft = 0.3048 m, lb = 0.45359237 kg, lbf = lb × 9.80665 m/s²); the SAE
//! J211 frame against its ISO 8855 twin; and the errors of bad units.

use std::path::Path;

use precrash::case::{self, AngularVelocity, Case, InputKey, Quantity, Spread};
use precrash::estimation::{self, Settings};

const SEED: &str = include_str!("../cases/seed-table1.toml");
const EDR: &str = include_str!("../cases/evidence-edr.toml");
const US_SAE: &str = include_str!("../cases/us-units-sae.toml");

/// The seed text with the first occurrence of each `from` replaced by `to`.
fn edit(base: &str, replacements: &[(&str, &str)]) -> String {
    let mut text = base.to_string();
    for (from, to) in replacements {
        assert!(
            text.contains(from),
            "the base case no longer contains {from:?}"
        );
        text = text.replacen(from, to, 1);
    }
    text
}

fn read(text: &str) -> Case {
    case::from_str(text, Path::new("u.toml")).unwrap_or_else(|e| panic!("{e}"))
}

/// The error message of a case that must be refused; it names the file.
fn refused(text: &str) -> String {
    let e = case::from_str(text, Path::new("u.toml"))
        .expect_err("the case must be refused")
        .to_string();
    assert!(e.starts_with("u.toml: "), "{e}");
    e
}

fn assert_has(message: &str, needles: &[&str]) {
    for n in needles {
        assert!(message.contains(n), "{n:?} not in: {message}");
    }
}

/// |a − b| ≤ tol·|b| (absolute where b = 0).
fn close(a: f64, b: f64, tol: f64) {
    assert!(
        (a - b).abs() <= tol * b.abs().max(1e-300) || (b == 0.0 && a.abs() <= tol),
        "{a} vs {b} (tolerance {tol} relative)"
    );
}

fn uncertain(case: &Case, key: InputKey) -> (f64, Spread) {
    let u = case
        .uncertain
        .iter()
        .find(|u| u.key == key)
        .unwrap_or_else(|| panic!("{key:?} not uncertain"));
    (u.nominal, u.spread)
}

#[test]
fn scalar_strings_are_converted_by_hand_factors() {
    let text = edit(
        SEED,
        &[
            // 3451 lb × 0.45359237 = 1565.34726887 kg.
            ("mass = 2895.0", "mass = \"3451 lb\""),
            // 35 mph × 0.44704 = 15.6464 m/s.
            (
                "speed = { min = 0.0, max = 60.0 }\nheading = 180.0",
                "speed = \"35 mph\"\nheading = \"3.141592653589793 rad\"",
            ),
            // 7900 lbf s × 4.4482216152605 = 35140.95076055795 N·s.
            (
                "impulse = { value = 35300.0, sigma = 50.0 }",
                "impulse = \"7900 lbf s\"",
            ),
        ],
    );
    let c = read(&text);
    close(c.vehicles[0].body.mass, 1565.34726887, 1e-14);
    assert_eq!(
        c.vehicles[1]
            .speed
            .known()
            .map(|v| (v - 15.6464).abs() < 1e-12),
        Some(true)
    );
    // π rad = 180°, read as the heading 180° (π inside the code).
    close(
        c.vehicles[1].heading.known().unwrap(),
        std::f64::consts::PI,
        1e-15,
    );
    match c.impact.impulse {
        Some(case::ImpulseMagnitude::Known(s)) => close(s, 35140.95076055795, 1e-14),
        other => panic!("{other:?}"),
    }
}

#[test]
fn value_with_a_unit_and_a_bare_sigma_in_the_same_unit() {
    // σ 20 (lb, the value's unit) = 9.0718474 kg.
    let c = read(&edit(
        SEED,
        &[(
            "mass = 2895.0",
            "mass = { value = \"3451 lb\", sigma = 20 }",
        )],
    ));
    let (nominal, spread) = uncertain(&c, InputKey::Mass(0));
    close(nominal, 1565.34726887, 1e-14);
    match spread {
        Spread::Normal { sigma } => close(sigma, 9.0718474, 1e-14),
        other => panic!("{other:?}"),
    }
}

#[test]
fn sigma_with_its_own_unit() {
    // A bare value (kg) with σ "20 lb" = 9.0718474 kg; a value in lb with σ "9 kg".
    let c = read(&edit(
        SEED,
        &[(
            "mass = 2895.0",
            "mass = { value = 2895, sigma = \"20 lb\" }",
        )],
    ));
    let (nominal, spread) = uncertain(&c, InputKey::Mass(0));
    close(nominal, 2895.0, 1e-15);
    assert!(matches!(spread, Spread::Normal { sigma } if (sigma - 9.0718474).abs() < 1e-12));
    let c = read(&edit(
        SEED,
        &[(
            "mass = 2895.0",
            "mass = { value = \"3451 lb\", sigma = \"9 kg\" }",
        )],
    ));
    let (_, spread) = uncertain(&c, InputKey::Mass(0));
    assert!(matches!(spread, Spread::Normal { sigma } if sigma == 9.0));
}

#[test]
fn bounds_and_uniform_ranges_with_units() {
    let c = read(&edit(
        SEED,
        &[
            // 20 and 60 mph = 8.9408 and 26.8224 m/s.
            (
                "speed = { min = 0.0, max = 60.0 }",
                "speed = { min = \"20 mph\", max = \"60 mph\" }",
            ),
            // 3400 and 3500 lb = 1542.214058 and 1587.573295 kg.
            (
                "mass = 2895.0",
                "mass = { uniform = [\"3400 lb\", \"3500 lb\"] }",
            ),
            // −90 … 90 degrees written in radians: ±π/2 rad.
            (
                "heading = { min = -90.0, max = 90.0 }",
                "heading = { min = \"-1.5707963267948966 rad\", max = \"90 deg\" }",
            ),
        ],
    ));
    match c.vehicles[0].speed {
        Quantity::Bounded { min, max } => {
            close(min, 8.9408, 1e-14);
            close(max, 26.8224, 1e-14);
        }
        other => panic!("{other:?}"),
    }
    match c.vehicles[0].heading {
        Quantity::Bounded { min, max } => {
            close(min, -std::f64::consts::FRAC_PI_2, 1e-14);
            close(max, std::f64::consts::FRAC_PI_2, 1e-14);
        }
        other => panic!("{other:?}"),
    }
    let (nominal, spread) = uncertain(&c, InputKey::Mass(0));
    close(nominal, 1564.8936765, 1e-14);
    match spread {
        Spread::Uniform { lo, hi } => {
            close(lo, 1542.214058, 1e-14);
            close(hi, 1587.573295, 1e-14);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn arrays_and_sigma_lists_with_units() {
    let c = read(&edit(
        SEED,
        &[
            // slug ft² = 1.3558179483314004 kg·m²: 1715 → 2325.227781388352,
            // 10795 → 14636.054752237468, 13364 → 18119.151061500834.
            (
                "inertia = [2325.0, 14636.0, 18119.0]",
                "inertia = [\"1715 slug ft^2\", \"10795 slug ft^2\", \"13364 slug·ft²\"]",
            ),
            // ft/s × 0.3048: 25 → 7.62, −10 → −3.048, 1.5 → 0.4572 m/s; σ 0.1 ft/s = 0.03048.
            (
                "velocity = [7.64, -3.13, 0.40]",
                "velocity = [\"25 ft/s\", \"-10 ft/s\", \"1.5 ft/s\"]",
            ),
            (
                "velocity_sigma = 0.01\nangular_velocity = [-1.10",
                "velocity_sigma = 0.1\nangular_velocity = [-1.10",
            ),
            // deg/s × π/180: −63 → −1.0995574287564276, 40 → 0.6981317007977318,
            // 15 → 0.2617993877991494 rad/s; σ list in rad/s and deg/s.
            (
                "angular_velocity = [-1.10, 0.69, 0.27]",
                "angular_velocity = [\"-63 deg/s\", \"40 deg/s\", \"15 deg/s\"]",
            ),
            (
                "angular_velocity_sigma = 0.01",
                "angular_velocity_sigma = [\"0.01 rad/s\", \"0.5 deg/s\", \"0.01 rad/s\"]",
            ),
            // mph × 0.44704: 43.5 → 19.44624 and 55.9 → 24.989536 m/s.
            (
                "speeds = [19.44, 25.0]",
                "speeds = [\"43.5 mph\", \"55.9 mph\"]",
            ),
        ],
    ));
    let v = &c.vehicles[0];
    close(v.body.inertia.x, 2325.227781388352, 1e-13);
    close(v.body.inertia.y, 14636.054752237468, 1e-13);
    close(v.body.inertia.z, 18119.151061500834, 1e-13);
    let after = v.after.as_ref().unwrap();
    for (m, (value, sigma)) in
        after
            .velocity
            .iter()
            .zip([(7.62, 0.03048), (-3.048, 0.03048), (0.4572, 0.03048)])
    {
        close(m.value, value, 1e-14);
        close(m.sigma, sigma, 1e-14);
    }
    let AngularVelocity::Full(w) = &after.angular_velocity else {
        panic!("{:?}", after.angular_velocity)
    };
    close(w[0].value, -1.0995574287564276, 1e-14);
    close(w[1].value, 0.6981317007977318, 1e-14);
    close(w[2].value, 0.2617993877991494, 1e-14);
    close(w[0].sigma, 0.01, 1e-15);
    close(w[1].sigma, 0.008726646259971648, 1e-14);
    let t = c.truth.speeds.unwrap();
    close(t[0], 19.44624, 1e-14);
    close(t[1], 24.989536, 1e-14);
}

#[test]
fn mixed_forms_in_one_case_and_the_evidence_keys() {
    // Bare SI beside strings with units, in every evidence key.
    let text = edit(
        EDR,
        &[
            // 2.0 m stays; "2.3 ft" = 0.70104 m; { value = "8 in", sigma = 1 } = 0.2032 ± 0.0254 m.
            (
                "contact = [2.0, 0.7, 0.2]",
                "contact = [2.0, \"2.3 ft\", { value = \"8 in\", sigma = 1 }]",
            ),
            // Δv in km/h: −27.5 → −7.638888…, 20 → 5.555555… m/s; σ 1 km/h = 0.277777… m/s.
            (
                "delta_v = [-7.65875148899039, 5.5564049015599695]\ndelta_v_sigma = 0.3",
                "delta_v = [\"-27.5 km/h\", \"20 km/h\"]\ndelta_v_sigma = 1",
            ),
            (
                "[vehicles.departure]\nsigma = 3.0\nvalue = 55.87162949225318",
                "[vehicles.departure]\nsigma = \"3 deg\"\nvalue = \"0.975 rad\"",
            ),
            (
                "label = \"Saloon\"",
                "label = \"Saloon\"\nees = { value = \"20 mph\", sigma = \"1 mph\" }\nlength = \"15.1 ft\"\nwidth = \"71 in\"",
            ),
            (
                "label = \"Van\"",
                "label = \"Van\"\ndeformation_energy = { value = \"120000 ft lbf\", sigma = \"5 kJ\" }",
            ),
        ],
    );
    let c = read(&text);
    let van = &c.vehicles[0];
    let r = van.body.contact.unwrap();
    close(r.x, 2.0, 1e-15);
    close(r.y, 0.70104, 1e-14);
    close(r.z, 0.2032, 1e-14);
    let (_, spread) = uncertain(&c, InputKey::Contact(0, 2));
    assert!(matches!(spread, Spread::Normal { sigma } if (sigma - 0.0254).abs() < 1e-15));
    let dv = van.evidence.edr.unwrap().delta_v.map(Option::unwrap);
    close(dv[0].value, -27.5 / 3.6, 1e-14);
    close(dv[1].value, 20.0 / 3.6, 1e-14);
    close(dv[0].sigma, 1.0 / 3.6, 1e-14);
    // 0.975 rad in degrees and back: 0.975 rad; σ 3° = 0.05235987755982988 rad.
    let d = van.evidence.departure.unwrap();
    close(d.value, 0.975, 1e-14);
    close(d.sigma, 0.05235987755982988, 1e-14);
    // 120000 ft lbf = 162698.15379976805 J, σ 5 kJ.
    let e = van.evidence.deformation_energy.unwrap();
    close(e.value, 162698.15379976805, 1e-14);
    close(e.sigma, 5000.0, 1e-15);
    let saloon = &c.vehicles[1];
    // EES 20 mph = 8.9408 m/s, σ 1 mph = 0.44704 m/s.
    let ees = saloon.evidence.ees.unwrap();
    close(ees.value, 8.9408, 1e-14);
    close(ees.sigma, 0.44704, 1e-14);
    close(saloon.length.unwrap(), 4.60248, 1e-14);
    close(saloon.width.unwrap(), 1.8034, 1e-14);
    // Run-out distance and rotation.
    let text = edit(
        SEED,
        &[(
            "angular_velocity_sigma = 0.01\n",
            "angular_velocity_sigma = 0.01\n\n[vehicles.runout]\ndistance = { value = \"65 ft\", sigma = \"2 ft\" }\ndrag = 0.7\nrotation = { value = \"0.5 rad\", sigma = 5 }\n",
        )],
    );
    let c = read(&text);
    let ro = c.vehicles[0].evidence.runout.unwrap();
    // 65 ft = 19.812 m, σ 0.6096 m; 0.5 rad, σ 5 rad (the value's unit).
    close(ro.distance.value, 19.812, 1e-14);
    close(ro.distance.sigma, 0.6096, 1e-14);
    let rot = ro.rotation.unwrap();
    close(rot.value, 0.5, 1e-14);
    close(rot.sigma, 5.0, 1e-14);
}

#[test]
fn an_unknown_unit_is_refused_with_the_accepted_ones() {
    let e = refused(&edit(SEED, &[("mass = 2895.0", "mass = \"3451 stone\"")]));
    assert_has(
        &e,
        &[
            "`vehicles[0].mass`",
            "unknown unit \"stone\"",
            "accepted units of mass: kg, lb, slug",
        ],
    );
    let e = refused(&edit(
        SEED,
        &[(
            "velocity = [7.64, -3.13, 0.40]",
            "velocity = [\"7.64 knots\", \"-3.13 knots\", \"0.40 knots\"]",
        )],
    ));
    assert_has(
        &e,
        &[
            "`vehicles[0].after.velocity[0]`",
            "unknown unit \"knots\"",
            "m/s, km/h, mph, ft/s",
        ],
    );
}

#[test]
fn a_unit_of_the_wrong_kind_is_refused() {
    let e = refused(&edit(SEED, &[("mass = 2895.0", "mass = \"35 mph\"")]));
    assert_has(
        &e,
        &[
            "`vehicles[0].mass`",
            "\"mph\" is a unit of speed, not of mass",
            "accepted units of mass: kg, lb, slug",
        ],
    );
    // lb is a mass, never a force: an impulse in "lb s" is refused, pointing at lbf.
    let e = refused(&edit(
        SEED,
        &[(
            "impulse = { value = 35300.0, sigma = 50.0 }",
            "impulse = { value = \"7900 lb s\", sigma = 10 }",
        )],
    ));
    assert_has(
        &e,
        &[
            "`impact.impulse.value`",
            "lbf",
            "accepted units of impulse: N s, kN s, lbf s",
        ],
    );
    let e = refused(&edit(
        SEED,
        &[(
            "angular_velocity = [-1.10, 0.69, 0.27]",
            "angular_velocity = [\"-1.1 rad\", \"0.69 rad\", \"0.27 rad\"]",
        )],
    ));
    assert_has(
        &e,
        &[
            "`vehicles[0].after.angular_velocity[0]`",
            "unit of angle, not of angular rate",
            "rad/s, deg/s, rpm",
        ],
    );
}

#[test]
fn a_mixed_array_is_refused_naming_the_key() {
    let e = refused(&edit(
        SEED,
        &[(
            "velocity = [7.64, -3.13, 0.40]",
            "velocity = [\"25 ft/s\", -3.13, 0.40]",
        )],
    ));
    assert_has(
        &e,
        &[
            "`vehicles[0].after.velocity[1]`",
            "expected a string with a unit, as `vehicles[0].after.velocity[0]`",
            "the numbers of `vehicles[0].after.velocity` are all strings with units or all bare numbers, never mixed",
            "found -3.13",
        ],
    );
    let e = refused(&edit(
        SEED,
        &[(
            "velocity_sigma = 0.01",
            "velocity_sigma = [\"0.1 mph\", 0.01, 0.01]",
        )],
    ));
    assert_has(
        &e,
        &[
            "`vehicles[0].after.velocity_sigma[1]`",
            "never mixed",
            "found 0.01",
        ],
    );
    let e = refused(&edit(
        SEED,
        &[(
            "speed = { min = 0.0, max = 60.0 }",
            "speed = { min = 0, max = \"60 mph\" }",
        )],
    ));
    assert_has(
        &e,
        &[
            "`vehicles[0].speed.max`",
            "expected a bare number in m/s, as `vehicles[0].speed.min`",
            "never mixed",
        ],
    );
    let e = refused(&edit(
        SEED,
        &[("mass = 2895.0", "mass = { uniform = [\"3400 lb\", 1600] }")],
    ));
    assert_has(&e, &["`vehicles[0].mass.uniform[1]`", "never mixed"]);
}

#[test]
fn a_malformed_string_is_refused() {
    for (bad, needle) in [
        ("\"35mph\"", "\"<number> <unit>\""),
        ("\"thirty mph\"", "\"thirty\" is not a number"),
        ("\"inf mph\"", "not finite"),
        ("\"nan mph\"", "not finite"),
        ("\"\"", "\"<number> <unit>\""),
    ] {
        let e = refused(&edit(
            SEED,
            &[(
                "speed = { min = 0.0, max = 60.0 }\nheading = 180.0",
                &format!("speed = {bad}\nheading = 180.0"),
            )],
        ));
        assert_has(
            &e,
            &[
                "`vehicles[1].speed`",
                needle,
                "accepted units of speed: m/s, km/h, mph, ft/s",
            ],
        );
    }
    // A value of another type where a number with a unit may stand.
    let e = refused(&edit(SEED, &[("mass = 2895.0", "mass = true")]));
    assert_has(&e, &["`vehicles[0].mass`", "found true"]);
    // A string is no number where no unit is accepted (dimensionless keys).
    let e = refused(&edit(
        SEED,
        &[("restitution = 0.04", "restitution = \"0.04 mph\"")],
    ));
    assert_has(&e, &["`protocol.restitution`", "expected a number"]);
}

#[test]
fn sigma_lists_of_the_wrong_length_are_refused() {
    let e = refused(&edit(
        SEED,
        &[(
            "velocity_sigma = 0.01",
            "velocity_sigma = [\"0.1 mph\", \"0.1 mph\"]",
        )],
    ));
    assert_has(
        &e,
        &[
            "`vehicles[0].after.velocity_sigma`",
            "a list of 3",
            "found 2 value(s)",
        ],
    );
    let e = refused(&edit(
        EDR,
        &[(
            "delta_v_sigma = 0.3",
            "delta_v_sigma = [\"0.7 mph\", \"0.7 mph\", \"0.7 mph\"]",
        )],
    ));
    assert_has(
        &e,
        &[
            "`vehicles[0].edr.delta_v_sigma`",
            "a list of 2",
            "found 3 value(s)",
        ],
    );
}

#[test]
fn range_checks_apply_to_the_converted_value() {
    // 1000 mph = 447.04 m/s, beyond the accepted ±350 m/s.
    let e = refused(&edit(
        SEED,
        &[(
            "speed = { min = 0.0, max = 60.0 }\nheading = 180.0",
            "speed = \"1000 mph\"\nheading = 180.0",
        )],
    ));
    assert_has(
        &e,
        &["`vehicles[1].speed`", "within [-350, 350] m/s", "447.04"],
    );
    // 20 lb σ on 30 lb: 3σ below the value is negative.
    let e = refused(&edit(
        SEED,
        &[("mass = 2895.0", "mass = { value = \"30 lb\", sigma = 20 }")],
    ));
    assert_has(&e, &["`vehicles[0].mass`", "3σ below"]);
}

/// The seed with contact points, its body data in ISO 8855 (`iso`) or
/// SAE J211 (`sae`): y and z of vectors, pitch and yaw rates flipped.
fn seed_with_contacts(sae: bool) -> String {
    let (frame, truck_contact, car_contact, v1, w1, v2, w2) = if sae {
        (
            "\nframe = \"sae\"",
            "contact = [2.5, { uniform = [-0.4, -0.2] }, -0.1]",
            "contact = [1.9, 0.5, { value = 0.1, sigma = 0.05 }]",
            "velocity = [7.64, 3.13, -0.40]",
            "angular_velocity = [-1.10, -0.69, -0.27]",
            "velocity = [-6.33, -1.09, 1.04]",
            "angular_velocity = [-0.26, -1.82, -4.00]",
        )
    } else {
        (
            "",
            "contact = [2.5, { uniform = [0.2, 0.4] }, 0.1]",
            "contact = [1.9, -0.5, { value = -0.1, sigma = 0.05 }]",
            "velocity = [7.64, -3.13, 0.40]",
            "angular_velocity = [-1.10, 0.69, 0.27]",
            "velocity = [-6.33, 1.09, -1.04]",
            "angular_velocity = [-0.26, 1.82, 4.00]",
        )
    };
    let after = if sae {
        "frame = \"sae\""
    } else {
        "frame = \"body\""
    };
    let mut text = edit(
        SEED,
        &[
            (
                "label = \"Truck\"",
                &format!("label = \"Truck\"{frame}\n{truck_contact}"),
            ),
            (
                "label = \"Car\"",
                &format!("label = \"Car\"{frame}\n{car_contact}"),
            ),
            ("velocity = [7.64, -3.13, 0.40]", v1),
            ("angular_velocity = [-1.10, 0.69, 0.27]", w1),
            ("velocity = [-6.33, 1.09, -1.04]", v2),
            ("angular_velocity = [-0.26, 1.82, 4.00]", w2),
        ],
    );
    text = text.replace("frame = \"body\"", after);
    text
}

#[test]
fn sae_body_data_are_their_iso_twin() {
    let iso = read(&seed_with_contacts(false));
    let sae = read(&seed_with_contacts(true));
    assert!(iso.vehicles[0].body.contact.is_some());
    // The sign flips are exact: the validated cases are equal.
    assert_eq!(iso.vehicles, sae.vehicles);
    assert_eq!(iso.uncertain, sae.uncertain);
    let (_, spread) = uncertain(&sae, InputKey::Contact(0, 1));
    assert_eq!(spread, Spread::Uniform { lo: 0.2, hi: 0.4 });
    let (nominal, _) = uncertain(&sae, InputKey::Contact(1, 2));
    assert_eq!(nominal, -0.1);
    // The rates are used (contact points given): the answers agree.
    let a = estimation::reconstruct(&iso, &Settings::default()).unwrap();
    let b = estimation::reconstruct(&sae, &Settings::default()).unwrap();
    for i in 0..2 {
        close(b.vehicles[i].speed.value, a.vehicles[i].speed.value, 1e-9);
        close(
            b.vehicles[i].heading.value,
            a.vehicles[i].heading.value,
            1e-9,
        );
    }
    close(b.chi2, a.chi2, 1e-9);
}

#[test]
fn ground_velocities_keep_iso_rates_unless_told() {
    let ground = edit(SEED, &[("frame = \"body\"", "frame = \"ground\"")]);
    let flipped = edit(
        &ground,
        &[(
            "angular_velocity = [-1.10, 0.69, 0.27]",
            "angular_velocity = [-1.10, -0.69, -0.27]\nangular_velocity_frame = \"sae\"",
        )],
    );
    let (a, b) = (read(&ground), read(&flipped));
    assert_eq!(a.vehicles, b.vehicles);
    // A yaw rate alone flips too.
    let yaw = edit(
        &ground,
        &[(
            "angular_velocity = [-1.10, 0.69, 0.27]",
            "angular_velocity = [0.27]",
        )],
    );
    let yaw_sae = edit(
        &ground,
        &[(
            "angular_velocity = [-1.10, 0.69, 0.27]",
            "angular_velocity = [\"-15.47 deg/s\"]\nangular_velocity_frame = \"sae\"",
        )],
    );
    let (a, b) = (read(&yaw), read(&yaw_sae));
    let (&AngularVelocity::Yaw(wa), &AngularVelocity::Yaw(wb)) = (
        &a.vehicles[0].after.as_ref().unwrap().angular_velocity,
        &b.vehicles[0].after.as_ref().unwrap().angular_velocity,
    ) else {
        panic!("yaw only")
    };
    // −15.47 deg/s SAE = +0.27000244 rad/s ISO (15.47 π/180).
    close(wb.value, 0.2700024352835228, 1e-12);
    close(wa.value, 0.27, 1e-15);
    // angular_velocity_frame = "iso" with frame = "sae": the rates stay as written.
    let mixed = edit(
        SEED,
        &[(
            "frame = \"body\"",
            "frame = \"sae\"\nangular_velocity_frame = \"iso\"",
        )],
    );
    let c = read(&mixed);
    let after = c.vehicles[0].after.as_ref().unwrap();
    assert_eq!(after.velocity[1].value, 3.13);
    assert!(matches!(&after.angular_velocity, AngularVelocity::Full(w) if w[2].value == 0.27));
}

#[test]
fn edr_delta_v_in_sae_axes() {
    let sae = edit(
        EDR,
        &[(
            "delta_v = [-7.65875148899039, 5.5564049015599695]",
            "frame = \"sae\"\ndelta_v = [-7.65875148899039, -5.5564049015599695]",
        )],
    );
    assert_eq!(read(EDR).vehicles, read(&sae).vehicles);
}

#[test]
fn bad_frames_are_refused() {
    let e = refused(&edit(SEED, &[("frame = \"body\"", "frame = \"SAE J211\"")]));
    assert_has(
        &e,
        &[
            "`vehicles[0].after.frame`",
            "\"body\" (ISO 8855), \"sae\"",
            "\"ground\"",
        ],
    );
    let e = refused(&edit(
        SEED,
        &[("label = \"Car\"", "label = \"Car\"\nframe = \"body\"")],
    ));
    assert_has(&e, &["`vehicles[1].frame`", "\"iso\"", "\"sae\""]);
    let e = refused(&edit(
        EDR,
        &[(
            "delta_v_sigma = 0.3",
            "delta_v_sigma = 0.3\nframe = \"north\"",
        )],
    ));
    assert_has(&e, &["`vehicles[0].edr.frame`", "\"iso\"", "\"sae\""]);
    let no_rates = edit(
        SEED,
        &[(
            "angular_velocity = [-1.10, 0.69, 0.27] # rad/s, roll / pitch / yaw\nangular_velocity_sigma = 0.01",
            "angular_velocity_frame = \"sae\"",
        )],
    );
    let e = refused(&no_rates);
    assert_has(
        &e,
        &[
            "`vehicles[0].after.angular_velocity_frame`",
            "without angular_velocity",
        ],
    );
}

/// `cases/us-units-sae.toml` with every number converted to SI by hand
/// and its SAE vectors turned into ISO 8855 (y and z, the lateral Δv flipped).
const US_SAE_TWIN: &str = r#"
name = "oblique-offset-us-sae-twin"
model = "rigid3d"

[truth]
speeds = [20.0005696, 14.998192]
headings = [30.0, -150.0]

[impact]
normal = 10.0

[[vehicles]]
label = "Van"
mass = 1799.85452416
inertia = [599.949442136644677, 3000.4251196573890852, 3300.0608862386285736]
speed = { min = 0.0, max = 98.3488 }
heading = 30.0
contact = [1.999488, 0.70104, 0.201168]
length = 4.78536
width = 1.88976

[vehicles.departure]
value = 55.9
sigma = 3.0

[vehicles.edr]
delta_v = [-7.644384, 5.543296]
delta_v_sigma = 0.312928

[[vehicles]]
label = "Saloon"
mass = { value = 1299.99573242, sigma = 9.0718474 }
inertia = [450.0185740169973161, 1899.9528849284024272, 2100.0490171363116029]
speed = { min = 0.0, max = 98.3488 }
heading = -150.0
contact = [1.89992, -0.59944, -0.09906]
length = 4.60248
width = 1.79832

[vehicles.departure]
value = -88.1
sigma = 3.0

[vehicles.edr]
delta_v = [-11.131296, 8.27024]
delta_v_sigma = [0.312928, 0.312928]
"#;

#[test]
fn the_shipped_us_sae_case_reconstructs_as_its_si_iso_twin() {
    let us = case::read(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/cases/us-units-sae.toml"
    )))
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(us.warnings.is_empty(), "{:?}", us.warnings);
    let si = read(US_SAE_TWIN);
    // The validated inputs agree to round-off.
    for (u, s) in us.vehicles.iter().zip(&si.vehicles) {
        close(u.body.mass, s.body.mass, 1e-14);
        for j in 0..3 {
            close(u.body.inertia[j], s.body.inertia[j], 1e-14);
            close(
                u.body.contact.unwrap()[j],
                s.body.contact.unwrap()[j],
                1e-14,
            );
        }
        let (du, ds) = (
            u.evidence.edr.unwrap().delta_v.map(Option::unwrap),
            s.evidence.edr.unwrap().delta_v.map(Option::unwrap),
        );
        for j in 0..2 {
            close(du[j].value, ds[j].value, 1e-14);
            close(du[j].sigma, ds[j].sigma, 1e-14);
        }
        close(u.length.unwrap(), s.length.unwrap(), 1e-14);
    }
    let a = estimation::reconstruct(&us, &Settings::default()).unwrap();
    let b = estimation::reconstruct(&si, &Settings::default()).unwrap();
    for i in 0..2 {
        close(a.vehicles[i].speed.value, b.vehicles[i].speed.value, 1e-9);
        close(
            a.vehicles[i].heading.value,
            b.vehicles[i].heading.value,
            1e-9,
        );
    }
    assert_eq!(a.status, b.status);
    close(a.chi2, b.chi2, 1e-9);
    // Recorder Δv and departures leave the binormal impulse open (as in
    // cases/evidence-edr.toml): |S| and ψ move together along a nuisance
    // direction the data do not fix, so |S| is no part of the answer and
    // lands anywhere along it; the speeds and headings do not move with it.
    assert_eq!(a.nuisance.len(), 1, "{:?}", a.nuisance);
    assert_eq!(b.nuisance.len(), 1, "{:?}", b.nuisance);
    // The data are those of cases/evidence-edr.toml (speeds 20 and 15 m/s), rounded.
    assert!(
        a.status.trustworthy(),
        "{:?}: {}",
        a.status,
        a.status_detail
    );
    assert!(
        (a.vehicles[0].speed.value - 20.0).abs() < 2.0,
        "{}",
        a.vehicles[0].speed.value
    );
    assert!(
        (a.vehicles[1].speed.value - 15.0).abs() < 2.0,
        "{}",
        a.vehicles[1].speed.value
    );
    assert_eq!(US_SAE.matches("frame = \"sae\"").count(), 4);
}

// ---- `--units us`: US customary figures beside SI in the tables ----

fn precrash(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_precrash"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("run precrash")
}

fn stdout(args: &[&str]) -> String {
    let out = precrash(args);
    assert!(
        out.status.code().is_some_and(|c| c <= 1),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn validate_tables_show_hand_converted_us_figures() {
    let us = stdout(&["validate", "cases/seed-table1.toml", "--units", "us"]);
    // The car: 1125 kg / 0.45359237 = 2480.20 lb; 25 m/s / 0.44704 = 55.923 mph.
    assert_has(
        &us,
        &["1125 kg (2480 lb)", "25.000 m/s (90.00 km/h) (55.92 mph)"],
    );
    // The truck: 2895 kg = 6382.47 lb; 19.44 m/s = 43.486 mph.
    assert_has(&us, &["2895 kg (6382 lb)", "(43.49 mph)"]);
    let metric = stdout(&["validate", "cases/seed-table1.toml"]);
    assert!(
        !metric.contains("mph") && !metric.contains(" lb"),
        "{metric}"
    );
    assert_has(&metric, &["25.000 m/s (90.00 km/h)"]);
}

#[test]
fn forward_tables_show_hand_converted_us_figures() {
    let us = stdout(&["forward", "cases/forward-example.toml", "--units", "us"]);
    // 20 m/s = 44.739 mph and 15 m/s = 33.554 mph.
    assert_has(
        &us,
        &[
            "20.000 m/s (72.00 km/h) (44.74 mph)",
            "15.000 m/s (54.00 km/h) (33.55 mph)",
            "lbf·s)",
            "mph",
        ],
    );
    let metric = stdout(&["forward", "cases/forward-example.toml"]);
    assert!(
        !metric.contains("mph") && !metric.contains("lbf"),
        "{metric}"
    );
}

#[test]
fn reconstruct_tables_show_us_figures_and_json_stays_si() {
    let c = read(SEED);
    let r = estimation::reconstruct(&c, &Settings::default()).unwrap();
    let us = precrash::report::text::reconstruction_in(&r, precrash::units::System::Us);
    // Each speed in mph by hand: v / 0.44704; |S| in lbf·s: |S| / 4.4482216152605.
    for v in &r.vehicles {
        assert_has(&us, &[&format!("{:.2}", v.speed.value / 0.44704)]);
    }
    assert_has(
        &us,
        &[
            "(mph)",
            &format!("({:.0} lbf·s)", r.magnitude.value / 4.4482216152605),
        ],
    );
    let metric = precrash::report::text::reconstruction(&r);
    assert!(
        !metric.contains("mph") && !metric.contains("lbf"),
        "{metric}"
    );
    // Through the binary: the column is there, and JSON is the same with or without --units us.
    let text = stdout(&[
        "reconstruct",
        "cases/seed-table1.toml",
        "--no-profile",
        "--units",
        "us",
    ]);
    assert_has(&text, &["(mph)", "lbf·s"]);
    let a = stdout(&[
        "reconstruct",
        "cases/seed-table1.toml",
        "--no-profile",
        "--json",
    ]);
    let b = stdout(&[
        "reconstruct",
        "cases/seed-table1.toml",
        "--no-profile",
        "--json",
        "--units",
        "us",
    ]);
    assert_eq!(a, b);
    assert!(!b.contains("mph"));
    // An unknown system is refused by the command line, exit 2.
    let out = precrash(&[
        "reconstruct",
        "cases/seed-table1.toml",
        "--units",
        "imperial",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert_has(
        &String::from_utf8_lossy(&out.stderr),
        &["imperial", "metric", "us"],
    );
}

#[test]
fn the_html_report_shows_us_figures_under_units_us() {
    let dir = std::env::temp_dir().join(format!("precrash-units-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (us, metric) = (dir.join("us.html"), dir.join("metric.html"));
    for (path, extra) in [(&us, vec!["--units", "us"]), (&metric, vec![])] {
        let mut args = vec![
            "report",
            "cases/seed-table1.toml",
            "-o",
            path.to_str().unwrap(),
            "--force",
        ];
        args.extend(extra);
        let out = precrash(&args);
        assert!(
            out.status.code().is_some_and(|c| c <= 1),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let us = std::fs::read_to_string(&us).unwrap();
    let metric = std::fs::read_to_string(&metric).unwrap();
    // Speed bounds 0–60 m/s = 0–134.22 mph; the truck's vx 7.64 m/s = 17.0902 mph.
    assert_has(&us, &["[0.0, 134.2] mph)", "value (US)", "17.090 mph"]);
    // Masses 1125 and 2895 kg = 2480 and 6382 lb.
    assert_has(
        &us,
        &["(2480 lb)", "(6382 lb)", " mph)", "lbf·s", "--units us"],
    );
    assert!(!metric.contains("mph") && !metric.contains("lbf"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn range_messages_name_the_numbers_as_written_in_sae_axes() {
    // 120 m/s lateral in SAE axes is −120 m/s in ISO: the warning quotes 120, as written.
    let text = edit(
        SEED,
        &[
            ("frame = \"body\"", "frame = \"sae\""),
            (
                "velocity = [7.64, -3.13, 0.40]",
                "velocity = [7.64, 120, 0.40]",
            ),
        ],
    );
    let c = read(&text);
    assert_eq!(
        c.vehicles[0].after.as_ref().unwrap().velocity[1].value,
        -120.0
    );
    assert_eq!(c.warnings.len(), 1, "{:?}", c.warnings);
    assert_has(
        &c.warnings[0],
        &[
            "`vehicles[0].after.velocity[1]`",
            "120 is outside the usual",
        ],
    );
    assert!(!c.warnings[0].contains("-120"), "{}", c.warnings[0]);
}
