//! `validate` on planar protocols (`model = "planar"`, issue 11;
//! `docs/validate.md`, "Planar protocols"): the checks plan-view data can make.
//! Protocols are written by the forward job with Brach's law from known
//! (e, μ/μ₀), noise-free, so the restitution and μ/μ₀ the checks read back
//! are known exactly; an impulse whose friction reverses the slip fails.

use std::path::Path;

use precrash::case;
use precrash::protocol::validate::{self, Options, Report, Verdict};
use precrash::protocol::{self as proto};

fn parse(text: &str) -> case::Case {
    case::from_str(text, Path::new("planar-protocol.toml")).unwrap()
}

/// Van into saloon (the geometry of `cases/forward-planar.toml`) or a car into
/// a pole, with `law` the `[impact]` lines that set the impulse.
fn forward(pole: bool, law: &str) -> case::Case {
    let partner = if pole {
        "label = \"Pole\"\nkind = \"fixed\"\n".to_string()
    } else {
        "label = \"Saloon\"\nmass = 1300.0\ninertia = [450.0, 1900.0, 2100.0]\nspeed = 15.0\nheading = -60.0\ncontact = [0.4, 0.9, 0.0]\n".to_string()
    };
    parse(&format!(
        r#"name = "p"
model = "planar"
[impact]
normal = 10.0
{law}
[[vehicles]]
label = "Van"
mass = 1800.0
inertia = [600.0, 3000.0, 3300.0]
speed = 20.0
heading = 30.0
contact = [2.0, 0.7, 0.0]
length = 4.8
width = 1.9
[[vehicles]]
{partner}"#
    ))
}

/// The protocol the forward job writes from `c` (noise-free, σ 0.05), validated.
fn validate_forward(c: &case::Case) -> Report {
    let (col, _) = precrash::forward::collision(c).unwrap();
    let opts = case::synthetic::SyntheticOptions {
        noise: 0.0,
        sigma: 0.05,
        impulse_sigma: None,
        speed_bounds: (0.0, 60.0),
        free_headings: vec![],
        heading_window_deg: 90.0,
        seed: 0,
    };
    let raw = case::synthetic::synthetic_case(c, &col, &opts);
    let protocol = parse(&toml::to_string(&raw).unwrap());
    let run = proto::from_case(&protocol, None).unwrap();
    assert!(run.planar);
    validate::validate(&run, &Options::default())
}

fn check<'a>(r: &'a Report, name: &str) -> &'a validate::Check {
    r.checks
        .iter()
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("no check {name}: {:?}", r.checks))
}

#[test]
fn a_planar_protocol_makes_every_plan_view_check_and_reads_back_e_and_mu() {
    for pole in [false, true] {
        for (e, f) in [(0.2, 0.8), (0.1, 1.0), (0.4, 0.0), (0.0, 0.5)] {
            let c = forward(
                pole,
                &format!("restitution = {e}\nimpulse_ratio_of_critical = {f}"),
            );
            let r = validate_forward(&c);
            let what = format!("pole {pole}, e {e}, μ/μ₀ {f}");
            assert!(!r.physics_failed(), "{what}: {:?}", r.checks);
            // Nothing is left "not checked" but the protocol's |S|, which
            // the written case does not state.
            let unchecked: Vec<_> = r
                .checks
                .iter()
                .filter(|c| c.explanation.starts_with("not checked"))
                .map(|c| c.name.as_str())
                .collect();
            assert_eq!(unchecked, ["impulse magnitude (protocol)"], "{what}");
            let ratio = check(&r, "impulse ratio of critical (planar)");
            let v = ratio.value.expect("a value");
            // 1 and 0 are definitions (the slip at the impact centre ends at
            // zero; no tangential impulse); 0.8 and 0.5 are what forward used.
            assert!((v - f).abs() < 1e-8, "{what}: μ/μ₀ {v}");
            assert_eq!(ratio.verdict, Verdict::Pass, "{what}");
            let rest = check(&r, "restitution at O");
            assert!((rest.value.unwrap() - e).abs() < 1e-9, "{what}: {rest:?}");
            for name in ["momentum b", "ntb-ratio (13) S_b = θ S_t2"] {
                if let Some(c) = r.checks.iter().find(|c| c.name == name) {
                    assert!(c.explanation.starts_with("not applicable"), "{c:?}");
                }
            }
        }
    }
}

#[test]
fn friction_that_reverses_the_slip_fails_the_critical_ratio_check() {
    // The sticking impulse S* (μ/μ₀ = 1) with its tangential part raised by
    // half: the friction overshoots and reverses the slip, μ/μ₀ > 1.
    for pole in [false, true] {
        let sticking = forward(pole, "restitution = 0.2\nimpulse_ratio_of_critical = 1.0");
        let (col, _) = precrash::forward::collision(&sticking).unwrap();
        let s = col.impulse.ntb;
        let c = forward(
            pole,
            &format!("impulse_vector = [{}, {}, 0.0]", s.x, 1.5 * s.y),
        );
        let r = validate_forward(&c);
        let ratio = check(&r, "impulse ratio of critical (planar)");
        let (v, sd) = (ratio.value.unwrap(), ratio.sigma.unwrap());
        assert!(v > 1.0 + 5.0 * sd, "pole {pole}: μ/μ₀ {v} ± {sd}");
        assert_eq!(ratio.verdict, Verdict::Fail, "pole {pole}");
        assert!(r.physics_failed());
    }
}

#[test]
fn the_shipped_planar_cases_validate() {
    for (file, e, f) in [
        ("cases/planar-oblique.toml", 0.2, 0.8),
        ("cases/planar-pole.toml", 0.1, 0.8),
    ] {
        let c = case::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join(file)).unwrap();
        let run = proto::from_case(&c, None).unwrap();
        let r = validate::validate(&run, &Options::default());
        assert!(!r.physics_failed(), "{file}: {:?}", r.checks);
        // Noisy data: the truth within 3σ of what the checks read.
        let ratio = check(&r, "impulse ratio of critical (planar)");
        let rest = check(&r, "restitution at O");
        for (x, truth) in [(ratio, f), (rest, e)] {
            let (v, sd) = (x.value.unwrap(), x.sigma.unwrap());
            assert!(
                (v - truth).abs() < 3.0 * sd,
                "{file} {}: {v} ± {sd}",
                x.name
            );
        }
    }
}
