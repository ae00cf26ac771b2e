//! What `validate` and `fit-theta` print: human tables (m/s beside km/h,
//! degrees, kN·s), JSON and CSV (SI, angles in degrees in keys ending `_deg`,
//! a number that is not finite as null or an empty field). Every key is in
//! `docs/validate.md` or `docs/fit-theta.md`.

use std::fmt::Write as _;

use serde::Serialize;
use serde_json::Value;

use super::batch::Fitted;
use super::pool::{AngleSummary, PoolSummary, Quantiles};
use super::theta::RunFit;
use super::validate::{Check, LineOfAction, Report};
use crate::csv_out;
use crate::units;
use crate::value::Measured;

/// The version of the `validate --json` and `fit-theta --json` documents,
/// their `schema_version` key: the one version of precrash's JSON
/// documents, [`crate::report::json::SCHEMA_VERSION`].
pub use crate::report::json::SCHEMA_VERSION;

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// `[x, y, z]`, a component that is not finite as null.
type V3 = [Option<f64>; 3];

fn vec3(v: &nalgebra::Vector3<f64>) -> V3 {
    [finite(v.x), finite(v.y), finite(v.z)]
}

/// `{ "sigma", "value" }`: a [`Measured`] in the documents' key order, a
/// σ that is not determined as null.
#[derive(Serialize)]
struct Vs {
    sigma: Option<f64>,
    value: f64,
}

impl Vs {
    /// `u` scaled (1 for SI, degrees for angles).
    fn of(u: &Measured, scale: f64) -> Self {
        let u = u.scaled(scale);
        Self {
            sigma: u.determined_sigma(),
            value: u.value,
        }
    }

    fn opt(u: Option<&Measured>, scale: f64) -> Option<Self> {
        u.map(|u| Self::of(u, scale))
    }
}

#[derive(Serialize)]
struct Components {
    n: Option<f64>,
    t: Option<f64>,
    b: Option<f64>,
    magnitude: Option<f64>,
}

#[derive(Serialize)]
struct ImpulseOut {
    n: Option<f64>,
    t: Option<f64>,
    b: Option<f64>,
    magnitude: Option<f64>,
    sigma: Components,
}

#[derive(Serialize)]
struct MomentumOut {
    chi2: Option<f64>,
    dof: usize,
    p_value: Option<f64>,
}

#[derive(Serialize)]
struct EnergyOut {
    before: Option<f64>,
    after: Option<f64>,
    dissipated: Option<f64>,
    sigma: Option<f64>,
    complete: bool,
}

#[derive(Serialize)]
struct TruthOut {
    theta: Option<f64>,
    theta_b: Option<f64>,
}

/// The per-run fields shared by `fit-theta` runs and `validate` (keys in
/// docs/fit-theta.md, "JSON").
#[derive(Serialize)]
struct RunOut<'a> {
    name: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    group: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    source: Option<&'a str>,
    theta: Measured,
    theta_b: Option<Measured>,
    impulse: ImpulseOut,
    impulse_azimuth_deg: Measured,
    impulse_elevation_deg: Option<Measured>,
    mu: Measured,
    momentum: MomentumOut,
    restitution: Option<Measured>,
    pdof_deg: [f64; 2],
    energy: EnergyOut,
    truth: Option<TruthOut>,
    warnings: &'a [String],
}

impl<'a> RunOut<'a> {
    fn of(f: &'a RunFit) -> Self {
        let s = &f.impulse.ntb;
        let c = &f.impulse.cov_ntb;
        let vertical = f.impulse.vertical;
        let e = &f.energy;
        let d = e.dissipated();
        Self {
            name: &f.name,
            group: None,
            source: None,
            theta: f.theta,
            theta_b: f.theta_b,
            impulse: ImpulseOut {
                n: finite(s.x),
                t: finite(s.y),
                b: if vertical { finite(s.z) } else { None },
                magnitude: finite(f.magnitude.value),
                sigma: Components {
                    n: finite(c[(0, 0)].sqrt()),
                    t: finite(c[(1, 1)].sqrt()),
                    b: if vertical {
                        finite(c[(2, 2)].sqrt())
                    } else {
                        None
                    },
                    magnitude: finite(f.magnitude.sigma),
                },
            },
            impulse_azimuth_deg: f.azimuth.scaled(DEG),
            impulse_elevation_deg: f.elevation.map(|u| u.scaled(DEG)),
            mu: f.mu,
            momentum: MomentumOut {
                // With a fixed object there is no balance to test.
                chi2: if f.impulse.fixed.is_some() {
                    None
                } else {
                    finite(f.impulse.chi2)
                },
                dof: f.impulse.dof,
                p_value: f.momentum_p_value,
            },
            restitution: f.restitution,
            pdof_deg: f.pdof_deg,
            energy: EnergyOut {
                before: finite(e.before),
                after: finite(e.after.value),
                dissipated: finite(d.value),
                sigma: finite(d.sigma),
                complete: e.complete,
            },
            truth: f.truth.map(|(t, tb)| TruthOut {
                theta: finite(t),
                theta_b: finite(tb),
            }),
            warnings: &f.warnings,
        }
    }
}

fn run_out(f: &Fitted) -> RunOut<'_> {
    RunOut {
        group: f.group.as_deref(),
        source: Some(&f.source),
        ..RunOut::of(&f.fit)
    }
}

/// One run of `fit-theta --json`, as a value.
pub fn run_json(f: &Fitted) -> Value {
    serde_json::to_value(run_out(f)).expect("a run serialises")
}

/// One run of `fit-theta --json`, as compact text (what the command writes).
pub fn run_json_text(f: &Fitted) -> String {
    serde_json::to_string(&run_out(f)).expect("a run serialises")
}

/// `{ max, min, p05, …, p95 }`, scaled.
#[derive(Serialize)]
struct QuantilesDoc {
    max: Option<f64>,
    min: Option<f64>,
    p05: Option<f64>,
    p25: Option<f64>,
    p50: Option<f64>,
    p75: Option<f64>,
    p95: Option<f64>,
}

impl QuantilesDoc {
    fn of(q: Option<&Quantiles>, scale: f64) -> Option<Self> {
        q.map(|q| Self {
            max: finite(q.max * scale),
            min: finite(q.min * scale),
            p05: finite(q.p05 * scale),
            p25: finite(q.p25 * scale),
            p50: finite(q.p50 * scale),
            p75: finite(q.p75 * scale),
            p95: finite(q.p95 * scale),
        })
    }
}

/// A pooled angle, in degrees.
#[derive(Serialize)]
struct AngleDoc {
    mean: Option<f64>,
    mean_sigma: Option<f64>,
    quantiles: Option<QuantilesDoc>,
    runs: usize,
    sd: Option<f64>,
    spread: Option<f64>,
}

impl AngleDoc {
    fn of(a: &AngleSummary) -> Self {
        Self {
            mean: finite(a.mean * DEG),
            mean_sigma: a.mean_sigma.map(|s| s * DEG),
            quantiles: QuantilesDoc::of(a.quantiles.as_ref(), DEG),
            runs: a.runs,
            sd: a.sd.map(|s| s * DEG),
            spread: a.spread.map(|s| s * DEG),
        }
    }
}

/// `theta` and `theta_b` of a pool: `{ quantiles, value }`.
#[derive(Serialize)]
struct ValueQuantilesDoc {
    quantiles: Option<QuantilesDoc>,
    value: Option<f64>,
}

impl ValueQuantilesDoc {
    fn of(value: f64, q: Option<&Quantiles>) -> Self {
        Self {
            quantiles: QuantilesDoc::of(q, 1.0),
            value: finite(value),
        }
    }
}

#[derive(Serialize)]
struct MuDoc {
    quantiles: Option<QuantilesDoc>,
}

#[derive(Serialize)]
struct RestitutionDoc {
    mean: Option<f64>,
    quantiles: Option<QuantilesDoc>,
    runs: usize,
    sd: Option<f64>,
}

#[derive(Serialize)]
struct CommonDoc {
    chi2: Option<f64>,
    dof: usize,
    impulse_azimuth_deg: Vs,
    impulse_elevation_deg: Option<Vs>,
    p_value: Option<f64>,
}

#[derive(Serialize)]
struct PriorDoc {
    correlation: Option<f64>,
    impulse_azimuth_deg: Vs,
    impulse_elevation_deg: Option<Vs>,
    theta: Vs,
    theta_b: Option<Vs>,
}

/// One pool of `fit-theta --json` (docs/fit-theta.md, "JSON"); the
/// overall pool has `groups`, a group has none. Members in alphabetical
/// order, the order of the sorted map the document was assembled as
/// before it was derived (as in `crate::report::json`).
#[derive(Serialize)]
struct PoolDoc<'a> {
    common: Option<CommonDoc>,
    exact_quantiles: bool,
    excluded: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    groups: Option<Vec<PoolDoc<'a>>>,
    impulse_azimuth_deg: AngleDoc,
    impulse_elevation_deg: Option<AngleDoc>,
    inconsistent: usize,
    mu: MuDoc,
    name: &'a str,
    prior: Option<PriorDoc>,
    restitution: Option<RestitutionDoc>,
    runs: usize,
    theta: ValueQuantilesDoc,
    theta_b: Option<ValueQuantilesDoc>,
    warnings: &'a [String],
}

impl<'a> PoolDoc<'a> {
    fn of(p: &'a PoolSummary) -> Self {
        Self {
            common: p.common.as_ref().map(|c| CommonDoc {
                chi2: finite(c.chi2),
                dof: c.dof,
                impulse_azimuth_deg: Vs::of(&c.azimuth, DEG),
                impulse_elevation_deg: Vs::opt(c.elevation.as_ref(), DEG),
                p_value: c.p_value,
            }),
            exact_quantiles: p.exact_quantiles,
            excluded: p.excluded,
            groups: None,
            impulse_azimuth_deg: AngleDoc::of(&p.azimuth),
            impulse_elevation_deg: p.elevation.as_ref().map(AngleDoc::of),
            inconsistent: p.inconsistent,
            mu: MuDoc {
                quantiles: QuantilesDoc::of(p.mu.as_ref(), 1.0),
            },
            name: &p.name,
            prior: p.prior.as_ref().map(|pr| PriorDoc {
                correlation: pr.correlation.and_then(finite),
                impulse_azimuth_deg: Vs::of(&pr.azimuth, DEG),
                impulse_elevation_deg: Vs::opt(pr.elevation.as_ref(), DEG),
                theta: Vs::of(&pr.theta, 1.0),
                theta_b: Vs::opt(pr.theta_b.as_ref(), 1.0),
            }),
            restitution: p
                .restitution
                .as_ref()
                .map(|(n, mean, sd, q)| RestitutionDoc {
                    mean: finite(*mean),
                    quantiles: QuantilesDoc::of(q.as_ref(), 1.0),
                    runs: *n,
                    sd: sd.and_then(finite),
                }),
            runs: p.runs,
            theta: ValueQuantilesDoc::of(p.theta.0, p.theta.1.as_ref()),
            theta_b: p
                .theta_b
                .as_ref()
                .map(|(v, q)| ValueQuantilesDoc::of(*v, q.as_ref())),
            warnings: &p.warnings,
        }
    }

    fn pooled(all: &'a PoolSummary, groups: &'a [PoolSummary]) -> Self {
        Self {
            groups: Some(groups.iter().map(Self::of).collect()),
            ..Self::of(all)
        }
    }
}

/// One pool of `fit-theta --json`.
pub fn pool_json(p: &PoolSummary) -> Value {
    serde_json::to_value(PoolDoc::of(p)).expect("a pool serialises")
}

/// The `pooled` object: overall and per group.
pub fn pooled_json(all: &PoolSummary, groups: &[PoolSummary]) -> Value {
    serde_json::to_value(PoolDoc::pooled(all, groups)).expect("a pool serialises")
}

/// The `pooled` object as `fit-theta --json` prints it (indented, no final
/// newline): the text of [`pooled_json`]'s value.
pub fn pooled_json_text(all: &PoolSummary, groups: &[PoolSummary]) -> String {
    serde_json::to_string_pretty(&PoolDoc::pooled(all, groups)).expect("a pool serialises")
}

/// Columns of `fit-theta --csv` (docs/fit-theta.md).
pub const CSV_COLUMNS: [&str; 30] = [
    "name",
    "group",
    "theta",
    "theta_sigma",
    "theta_b",
    "theta_b_sigma",
    "impulse_n",
    "impulse_t",
    "impulse_b",
    "impulse_n_sigma",
    "impulse_t_sigma",
    "impulse_b_sigma",
    "impulse_magnitude",
    "impulse_magnitude_sigma",
    "impulse_azimuth_deg",
    "impulse_azimuth_sigma_deg",
    "impulse_elevation_deg",
    "impulse_elevation_sigma_deg",
    "mu",
    "mu_sigma",
    "momentum_chi2",
    "momentum_dof",
    "momentum_p_value",
    "restitution",
    "restitution_sigma",
    "pdof1_deg",
    "pdof2_deg",
    "energy_dissipated",
    "energy_dissipated_sigma",
    "energy_complete",
];

/// The CSV header line, with its `\n` (through `crate::csv_out`,
/// the one CSV writer).
pub fn csv_header_line() -> String {
    csv_out::line(CSV_COLUMNS)
}

fn num(x: Option<f64>) -> String {
    csv_out::number(x)
}

/// One run as a CSV line of [`CSV_COLUMNS`], with its `\n`; text fields
/// are quoted (RFC 4180) where they need to be.
pub fn csv_line(f: &Fitted) -> String {
    let r = &f.fit;
    let s = &r.impulse.ntb;
    let c = &r.impulse.cov_ntb;
    let vb = r.impulse.vertical;
    let d = r.energy.dissipated();
    let fields = [
        r.name.clone(),
        f.group.clone().unwrap_or_default(),
        num(Some(r.theta.value)),
        num(r.theta.determined_sigma()),
        num(r.theta_b.map(|u| u.value)),
        num(r.theta_b.and_then(|u| u.determined_sigma())),
        num(Some(s.x)),
        num(Some(s.y)),
        num(vb.then_some(s.z)),
        num(Some(c[(0, 0)].sqrt())),
        num(Some(c[(1, 1)].sqrt())),
        num(vb.then(|| c[(2, 2)].sqrt())),
        num(Some(r.magnitude.value)),
        num(r.magnitude.determined_sigma()),
        num(Some(r.azimuth.value * DEG)),
        num(r.azimuth.determined_sigma().map(|x| x * DEG)),
        num(r.elevation.map(|u| u.value * DEG)),
        num(r
            .elevation
            .and_then(|u| u.determined_sigma())
            .map(|x| x * DEG)),
        num(Some(r.mu.value)),
        num(r.mu.determined_sigma()),
        num(r.impulse.fixed.is_none().then_some(r.impulse.chi2)),
        r.impulse.dof.to_string(),
        num(r.momentum_p_value),
        num(r.restitution.map(|u| u.value)),
        num(r.restitution.and_then(|u| u.determined_sigma())),
        num(Some(r.pdof_deg[0])),
        num(Some(r.pdof_deg[1])),
        num(Some(d.value)),
        num(d.determined_sigma()),
        r.energy.complete.to_string(),
    ];
    csv_out::line(fields)
}

/// `value ± sigma` with `digits` decimals, `–` where undefined.
fn pm(u: Option<&Measured>, scale: f64, digits: usize) -> String {
    match u {
        Some(u) if u.value.is_finite() => match u.determined_sigma() {
            Some(s) if s.is_finite() => {
                format!("{:.digits$} ± {:.digits$}", u.value * scale, s * scale)
            }
            _ => format!("{:.digits$}", u.value * scale),
        },
        Some(u) if u.value.is_infinite() => "∞ (central)".into(),
        _ => "–".into(),
    }
}

/// The human table's header.
pub fn text_header() -> String {
    format!(
        "{:<28} {:>20} {:>18} {:>10} {:>16} {:>14} {:>10} {:>8}\n",
        "run", "θ", "θ_b", "|S| kN·s", "φ (deg)", "e at O", "ΔE kJ", "p(mom.)"
    )
}

/// One run in the human table.
pub fn text_row(f: &Fitted) -> String {
    let r = &f.fit;
    let mut s = format!(
        "{:<28} {:>20} {:>18} {:>10.2} {:>16} {:>14} {:>10.1} {:>8}\n",
        r.name,
        pm(Some(&r.theta), 1.0, 3),
        pm(r.theta_b.as_ref(), 1.0, 3),
        r.magnitude.value / 1e3,
        pm(Some(&r.azimuth), DEG, 2),
        pm(r.restitution.as_ref(), 1.0, 3),
        r.energy.dissipated().value / 1e3,
        r.momentum_p_value
            .map_or("–".to_string(), crate::units::p_value),
    );
    for w in &r.warnings {
        let _ = writeln!(s, "    ! {w}");
    }
    s
}

fn quantile_line(label: &str, q: Option<&Quantiles>, scale: f64, digits: usize) -> String {
    match q {
        Some(q) => format!(
            "  {label:<22} 5 % {:.digits$}   25 % {:.digits$}   median {:.digits$}   75 % {:.digits$}   95 % {:.digits$}   (min {:.digits$}, max {:.digits$})\n",
            q.p05 * scale,
            q.p25 * scale,
            q.p50 * scale,
            q.p75 * scale,
            q.p95 * scale,
            q.min * scale,
            q.max * scale
        ),
        None => String::new(),
    }
}

/// A pool in words and numbers.
pub fn pool_text(p: &PoolSummary) -> String {
    let mut s = format!(
        "\nPooled ({}): {} run(s){}\n",
        p.name,
        p.runs,
        if p.excluded > 0 {
            format!(", {} left out", p.excluded)
        } else {
            String::new()
        }
    );
    let deg = |x: Option<f64>| x.map_or("–".into(), |x| format!("{:.3}°", x * DEG));
    let a = &p.azimuth;
    let _ = writeln!(
        s,
        "  impulse azimuth φ      mean {:.3}° ± {} (s.e.), between runs sd {}, spread {} (measurement noise removed)",
        a.mean * DEG,
        deg(a.mean_sigma),
        deg(a.sd),
        deg(a.spread)
    );
    if let Some(e) = &p.elevation {
        let _ = writeln!(
            s,
            "  impulse elevation ψ    mean {:.3}° ± {} (s.e.), between runs sd {}, spread {} ({} runs with a vertical)",
            e.mean * DEG,
            deg(e.mean_sigma),
            deg(e.sd),
            deg(e.spread),
            e.runs
        );
    }
    let _ = writeln!(s, "  θ = cot(mean φ)        {:.4}", p.theta.0);
    if let Some((tb, _)) = &p.theta_b {
        let _ = writeln!(s, "  θ_b                    {tb:.4}");
    }
    s += &quantile_line("θ", p.theta.1.as_ref(), 1.0, 3);
    if let Some((_, q)) = &p.theta_b {
        s += &quantile_line("θ_b", q.as_ref(), 1.0, 3);
    }
    s += &quantile_line("φ (deg)", a.quantiles.as_ref(), DEG, 2);
    s += &quantile_line("μ = S_t/S_n", p.mu.as_ref(), 1.0, 4);
    if let Some((n, mean, sd, q)) = &p.restitution {
        let _ = writeln!(
            s,
            "  restitution at O       mean {mean:.3}, sd {} over {n} run(s)",
            sd.map_or("–".into(), |x| format!("{x:.3}"))
        );
        s += &quantile_line("restitution", q.as_ref(), 1.0, 3);
    }
    if let Some(c) = &p.common {
        let _ = writeln!(
            s,
            "  one direction for all  φ {}°{}, χ² {} on {} dof (p = {})",
            pm(Some(&c.azimuth), DEG, 3),
            c.elevation
                .map_or(String::new(), |e| format!(", ψ {}°", pm(Some(&e), DEG, 3))),
            crate::units::chi2(c.chi2),
            c.dof,
            c.p_value.map_or("–".into(), crate::units::p_value)
        );
    }
    if let Some(pr) = &p.prior {
        let _ = writeln!(
            s,
            "  prior for a case       theta = {{ value = {}, sigma = {} }}{}",
            pr.theta.value,
            pr.theta
                .determined_sigma()
                .map_or("–".into(), |x| format!("{x}")),
            pr.theta_b.map_or(String::new(), |tb| format!(
                ", theta_b = {{ value = {}, sigma = {} }}",
                tb.value,
                tb.determined_sigma().map_or("–".into(), |x| format!("{x}"))
            ))
        );
        let _ = writeln!(
            s,
            "                         impulse azimuth {}°{}",
            pm(Some(&pr.azimuth), DEG, 3),
            pr.elevation.map_or(String::new(), |e| format!(
                ", elevation {}°",
                pm(Some(&e), DEG, 3)
            ))
        );
    }
    if !p.exact_quantiles {
        s += "  (quantiles from 0.01° bins: more runs than are kept exactly)\n";
    }
    for w in &p.warnings {
        let _ = writeln!(s, "  ! {w}");
    }
    s
}

#[derive(Serialize)]
struct CheckDoc<'a> {
    expected: String,
    explanation: &'a str,
    kind: &'static str,
    name: &'a str,
    sigma: Option<f64>,
    tolerance: Option<f64>,
    unit: &'static str,
    value: Option<f64>,
    verdict: &'static str,
}

impl<'a> CheckDoc<'a> {
    fn of(c: &'a Check) -> Self {
        Self {
            expected: c.expected.describe(),
            explanation: &c.explanation,
            kind: c.kind.name(),
            name: &c.name,
            sigma: c.sigma.and_then(finite),
            tolerance: c.tolerance.and_then(finite),
            unit: c.unit,
            value: c.value.and_then(finite),
            verdict: c.verdict.name(),
        }
    }
}

#[derive(Serialize)]
struct LineDoc<'a> {
    angle_deg: Option<f64>,
    angular_impulse_body: V3,
    contact_distance: Option<Vs>,
    crosses_outline: Option<bool>,
    direction_body: V3,
    foot_body: Option<V3>,
    impulse_body: V3,
    label: &'a str,
    outline_distance: Option<Vs>,
    pitch: Option<Vs>,
    plan_offset: Option<Vs>,
    vehicle: usize,
}

impl<'a> LineDoc<'a> {
    fn of(l: &LineOfAction, label: &'a str) -> Self {
        let dir = l.impulse_body / l.impulse_body.norm();
        Self {
            angle_deg: l.angle.map(|a| a * DEG),
            angular_impulse_body: vec3(&l.angular_impulse),
            contact_distance: Vs::opt(l.contact_distance.as_ref(), 1.0),
            crosses_outline: l.outline_distance.map(|d| d.value == 0.0),
            direction_body: vec3(&dir),
            foot_body: l.foot.as_ref().map(vec3),
            impulse_body: vec3(&l.impulse_body),
            label,
            outline_distance: Vs::opt(l.outline_distance.as_ref(), 1.0),
            pitch: Vs::opt(l.pitch.as_ref(), 1.0),
            plan_offset: Vs::opt(l.plan_offset.as_ref(), 1.0),
            vehicle: l.vehicle + 1,
        }
    }
}

#[derive(Serialize)]
struct FittedHeadingDoc<'a> {
    at_bound: bool,
    bounds_deg: [f64; 2],
    heading_deg: Vs,
    label: &'a str,
    shift_per_percent_deg: f64,
    vehicle: usize,
}

#[derive(Serialize)]
struct FixedObjectDoc<'a> {
    label: &'a str,
    vehicle: usize,
}

#[derive(Serialize)]
struct AngularMomentumDoc<'a> {
    after: V3,
    before: V3,
    change: V3,
    label: &'a str,
    sigma: V3,
    vehicle: usize,
}

/// `{ sigma: { b, magnitude, n, t }, … }` of the impulse, in the
/// documents' key order (`ImpulseOut` keeps the run lines' order).
#[derive(Serialize)]
struct SortedComponents {
    b: Option<f64>,
    magnitude: Option<f64>,
    n: Option<f64>,
    t: Option<f64>,
}

#[derive(Serialize)]
struct SortedImpulse {
    b: Option<f64>,
    magnitude: Option<f64>,
    n: Option<f64>,
    sigma: SortedComponents,
    t: Option<f64>,
}

#[derive(Serialize)]
struct SortedEnergy {
    after: Option<f64>,
    before: Option<f64>,
    complete: bool,
    dissipated: Option<f64>,
    sigma: Option<f64>,
}

/// The `validate --json` document (docs/validate.md, "JSON"): the run's
/// fields (those of a `fit-theta` run, without `group` and `source`) and
/// the checks. Members in alphabetical order, the order of the sorted map
/// the document was assembled as before it was derived (as in
/// `crate::report::json`); its nested objects likewise.
#[derive(Serialize)]
struct ValidateDoc<'a> {
    angular_momentum_about_contact: Option<AngularMomentumDoc<'a>>,
    checks: Vec<CheckDoc<'a>>,
    energy: SortedEnergy,
    fitted_headings: Vec<FittedHeadingDoc<'a>>,
    fixed_object: Option<FixedObjectDoc<'a>>,
    impulse: SortedImpulse,
    impulse_azimuth_deg: Vs,
    impulse_elevation_deg: Option<Vs>,
    lines_of_action: Vec<LineDoc<'a>>,
    momentum: MomentumOut,
    mu: Vs,
    name: &'a str,
    notes: &'a [String],
    pdof_deg: [f64; 2],
    physics_failed: bool,
    restitution: Option<Vs>,
    schema_version: u32,
    theta: Vs,
    theta_b: Option<Vs>,
    truth: Option<TruthOut>,
    warnings: &'a [String],
}

impl<'a> ValidateDoc<'a> {
    fn of(r: &'a Report) -> Self {
        let run = RunOut::of(&r.fit);
        let label = |k: usize| r.run.vehicles[k].label.as_str();
        Self {
            angular_momentum_about_contact: r.angular_momentum.as_ref().map(|h| {
                let sd = nalgebra::Vector3::from_fn(|k, _| h.cov[(k, k)].sqrt());
                let det = |x: &nalgebra::Vector3<f64>| {
                    [0, 1, 2].map(|k| h.determined[k].then(|| finite(x[k])).flatten())
                };
                AngularMomentumDoc {
                    after: det(&h.after),
                    before: vec3(&h.before),
                    change: det(&h.change()),
                    label: label(h.vehicle),
                    sigma: det(&sd),
                    vehicle: h.vehicle + 1,
                }
            }),
            checks: r.checks.iter().map(CheckDoc::of).collect(),
            energy: SortedEnergy {
                after: run.energy.after,
                before: run.energy.before,
                complete: run.energy.complete,
                dissipated: run.energy.dissipated,
                sigma: run.energy.sigma,
            },
            fitted_headings: r
                .fitted()
                .iter()
                .map(|f| FittedHeadingDoc {
                    at_bound: f.at_bound,
                    bounds_deg: [units::deg(f.bounds.0), units::deg(f.bounds.1)],
                    heading_deg: Vs {
                        sigma: f.sigma.map(units::deg),
                        value: units::normalize_deg(units::deg(f.value)),
                    },
                    label: &f.label,
                    shift_per_percent_deg: f.shift_per_percent_deg,
                    vehicle: f.vehicle + 1,
                })
                .collect(),
            fixed_object: r.run.fixed().map(|k| FixedObjectDoc {
                label: label(k),
                vehicle: k + 1,
            }),
            impulse: SortedImpulse {
                b: run.impulse.b,
                magnitude: run.impulse.magnitude,
                n: run.impulse.n,
                sigma: SortedComponents {
                    b: run.impulse.sigma.b,
                    magnitude: run.impulse.sigma.magnitude,
                    n: run.impulse.sigma.n,
                    t: run.impulse.sigma.t,
                },
                t: run.impulse.t,
            },
            impulse_azimuth_deg: Vs::of(&run.impulse_azimuth_deg, 1.0),
            impulse_elevation_deg: Vs::opt(run.impulse_elevation_deg.as_ref(), 1.0),
            lines_of_action: r
                .lines
                .iter()
                .map(|l| LineDoc::of(l, label(l.vehicle)))
                .collect(),
            momentum: run.momentum,
            mu: Vs::of(&run.mu, 1.0),
            name: run.name,
            notes: &r.run.notes,
            pdof_deg: run.pdof_deg,
            physics_failed: r.physics_failed(),
            restitution: Vs::opt(run.restitution.as_ref(), 1.0),
            schema_version: SCHEMA_VERSION,
            theta: Vs::of(&run.theta, 1.0),
            theta_b: Vs::opt(run.theta_b.as_ref(), 1.0),
            truth: run.truth,
            warnings: run.warnings,
        }
    }
}

/// `validate --json`, as a value.
pub fn validate_json(r: &Report) -> Value {
    serde_json::to_value(ValidateDoc::of(r)).expect("a report serialises")
}

/// `validate --json` as the command prints it (indented, with a final
/// newline): the text of [`validate_json`]'s value.
pub fn validate_json_text(r: &Report) -> String {
    serde_json::to_string_pretty(&ValidateDoc::of(r)).expect("a report serialises") + "\n"
}

/// `validate` as tables, metric.
pub fn validate_text(r: &Report) -> String {
    validate_text_in(r, units::System::Metric)
}

/// `validate` as tables in the units `sys` (`--units us`: lb, mph and
/// lbf·s beside SI).
pub fn validate_text_in(r: &Report, sys: units::System) -> String {
    let us = |x: f64, si: &str, prec: usize| match units::us_customary(x, si) {
        Some((v, name)) if sys.us() => format!(" ({v:.prec$} {name})"),
        _ => String::new(),
    };
    let f = &r.fit;
    let mut s = format!("Protocol {}\n", f.name);
    for v in &r.run.vehicles {
        if v.body.fixed {
            let _ = writeln!(
                s,
                "  {:<12} fixed (at rest before and after), face normal heading {:.2}°",
                v.label,
                units::normalize_deg(units::deg(v.before.heading))
            );
            continue;
        }
        let speed = crate::physics::frame::to_body(v.before.heading, &v.before.velocity).x;
        let _ = writeln!(
            s,
            "  {:<12} {:.0} kg{}, before {:.3} m/s ({:.2} km/h){}, heading {:.2}°",
            v.label,
            v.body.mass,
            us(v.body.mass, "kg", 0),
            speed,
            units::kmh(speed),
            us(speed, "m/s", 2),
            units::normalize_deg(units::deg(v.before.heading))
        );
    }
    for h in r.fitted() {
        let _ = writeln!(
            s,
            "  heading of {} fitted from the momentum balance: {:.3}°{}{}; it absorbs a horizontal momentum fault perpendicular to {}'s momentum change, {:.2}° per 1 % of |S|",
            h.label,
            units::normalize_deg(units::deg(h.value)),
            h.sigma
                .map_or(String::new(), |x| format!(" ± {:.3}°", units::deg(x))),
            if h.at_bound { " (on a bound)" } else { "" },
            h.label,
            h.shift_per_percent_deg
        );
    }
    let i = &f.impulse;
    let sd = |k: usize| i.cov_ntb[(k, k)].sqrt() / 1e3;
    let from = match r.run.fixed() {
        None => "the momentum changes".to_string(),
        Some(k) => format!(
            "{}'s momentum change ({} is fixed)",
            r.run.vehicles[1 - k].label,
            r.run.vehicles[k].label
        ),
    };
    let _ = writeln!(
        s,
        "\nImpulse on vehicle 2 from {from} (n, t, b): {:.3} ± {:.3}, {:.3} ± {:.3}, {} kN·s; |S| {} kN·s{}",
        i.ntb.x / 1e3,
        sd(0),
        i.ntb.y / 1e3,
        sd(1),
        if i.vertical {
            format!("{:.3} ± {:.3}", i.ntb.z / 1e3, sd(2))
        } else {
            "–".into()
        },
        pm(Some(&f.magnitude), 1e-3, 3),
        us(f.magnitude.value, "N·s", 0)
    );
    let _ = writeln!(
        s,
        "θ = S_n/S_t {}, θ_b = S_b/S_t {}, impulse azimuth {}°, elevation {}°",
        pm(Some(&f.theta), 1.0, 3),
        pm(f.theta_b.as_ref(), 1.0, 3),
        pm(Some(&f.azimuth), DEG, 3),
        pm(f.elevation.as_ref(), DEG, 3),
    );
    for l in &r.lines {
        let v = &r.run.vehicles[l.vehicle];
        if v.body.fixed {
            continue;
        }
        let mut line = format!("Line of action on {}:", v.label);
        if let Some(p) = &l.plan_offset {
            let _ = write!(
                line,
                " plan view {} m from the CG (left of S positive)",
                pm(Some(p), 1.0, 3)
            );
        }
        if let Some(foot) = &l.foot {
            let _ = write!(
                line,
                "; 3-D through ({:.3}, {:.3}, {:.3}) m along ({:.3}, {:.3}, {:.3})",
                foot.x,
                foot.y,
                foot.z,
                l.impulse_body.x / l.impulse_body.norm(),
                l.impulse_body.y / l.impulse_body.norm(),
                l.impulse_body.z / l.impulse_body.norm()
            );
        }
        if l.plan_offset.is_none() && l.foot.is_none() {
            line += " not determined (no angular velocity measured)";
        }
        s += &line;
        s.push('\n');
    }
    let _ = writeln!(
        s,
        "\n{:<48} {:>8} {:>12} {:>12}  {:<10}  explanation",
        "check", "verdict", "value", "tolerance", "unit"
    );
    for c in &r.checks {
        let _ = writeln!(
            s,
            "{:<48} {:>8} {:>12} {:>12}  {:<10}  {}{}",
            c.name,
            c.verdict.name(),
            c.value.map_or("–".into(), |v| format!("{v:.4}")),
            c.tolerance.map_or("–".into(), |v| format!("{v:.4}")),
            c.unit,
            if c.kind == super::validate::CheckKind::Physics {
                String::new()
            } else {
                format!("[{}] ", c.kind.name())
            },
            c.explanation
        );
    }
    if let Some(h) = &r.angular_momentum {
        let v = &r.run.vehicles[h.vehicle];
        let _ = writeln!(
            s,
            "Angular momentum of {} about O (ground X, Y, Z, kg·m²/s): before ({:.1}, {:.1}, {:.1}), after ({:.1}, {:.1}, {:.1})",
            v.label, h.before.x, h.before.y, h.before.z, h.after.x, h.after.y, h.after.z
        );
    }
    for n in &r.run.notes {
        let _ = writeln!(s, "note: {n}");
    }
    s
}

#[cfg(test)]
mod tests {
    fn csv_number(x: f64) -> String {
        crate::csv_out::number(Some(x))
    }

    #[test]
    fn csv_numbers_round_trip_without_runs_of_digits() {
        for x in [
            1.677851141081192e-27,
            1e-300,
            2.5e17,
            -3.0,
            0.2,
            0.0,
            12345.678,
        ] {
            let s = csv_number(x);
            assert!(s.len() <= 24, "{s}");
            assert_eq!(s.parse::<f64>().unwrap(), x, "{s}");
        }
        assert_eq!(csv_number(-3.0), "-3");
        assert_eq!(csv_number(1e-300), "1e-300");
        assert_eq!(csv_number(1.677851141081192e-27), "1.677851141081192e-27");
    }
}
