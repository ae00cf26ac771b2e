//! The checks of `precrash validate` (`docs/validate.md`): is a protocol's
//! post-impact state what one point impulse between two rigid bodies can do?
//! With a fixed object (`kind = "fixed"`) linear momentum is not conserved
//! (the ground takes −S): its checks are not applicable, and the moving
//! vehicle's angular momentum about its contact point O is checked instead.
//!
//! Every check has a value, the set it is expected in, its σ propagated from
//! the stated measurement σ, and a verdict from the distance of the value to
//! that set: within 3σ pass, within 5σ warn, beyond fail. The tolerance
//! reported is 3σ. Physics checks set the exit code; the seed's hypotheses
//! (eqs. 12, 13) test the model, not the protocol, and a simulator's
//! restitution (definition unstated) is compared, never failed.

use nalgebra::{Matrix3, Vector2, Vector3};

pub use super::Outline;
use super::momentum::cov_to_ntb;
use super::theta::{self, RunFit};
use super::{FittedHeading, Run, StatedRestitution};
use crate::case::{Restitution, VelocityFrame};
use crate::physics::{Motion, frame, rigid3d::impulse_sign};
use crate::stats::{chi2_p_value, chi2_upper_quantile};
use crate::value::Measured;

/// Within this many σ of the expected set: pass.
pub const PASS_SIGMAS: f64 = 3.0;
/// Beyond this many σ: fail (between the two: warn).
pub const FAIL_SIGMAS: f64 = 5.0;
/// Two-sided Gaussian tail beyond 3σ, the pass limit of a χ² check.
const P_PASS: f64 = 2.699_796_063_260_2e-3;
/// Two-sided Gaussian tail beyond 5σ, the fail limit of a χ² check.
const P_FAIL: f64 = 5.733_031_437_583_9e-7;

/// A check's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[non_exhaustive]
pub enum Verdict {
    /// Within 3σ of the expected set.
    Pass,
    /// Between 3σ and 5σ, or not checkable.
    Warn,
    /// Beyond 5σ.
    Fail,
}

impl Verdict {
    /// `"pass"`, `"warn"`, `"fail"`.
    pub fn name(&self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Warn => "warn",
            Verdict::Fail => "fail",
        }
    }
}

/// What a check tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[non_exhaustive]
pub enum CheckKind {
    /// Mechanics every protocol must obey: sets the exit code.
    Physics,
    /// A value the protocol states, whose definition is not ours: at most a warning.
    Comparison,
    /// One of the seed paper's hypotheses (eqs. 12, 13): a verdict on the
    /// model, not on the protocol.
    Hypothesis,
}

impl CheckKind {
    /// `"physics"`, `"comparison"`, `"hypothesis"`.
    pub fn name(&self) -> &'static str {
        match self {
            CheckKind::Physics => "physics",
            CheckKind::Comparison => "comparison",
            CheckKind::Hypothesis => "hypothesis",
        }
    }
}

/// The set a check's value is expected in.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum Expected {
    /// `= 0`.
    Zero,
    /// `≤ x`.
    AtMost(f64),
    /// Within `[a, b]`.
    Within(f64, f64),
}

impl Expected {
    fn excess(&self, x: f64) -> f64 {
        match *self {
            Expected::Zero => x.abs(),
            Expected::AtMost(a) => (x - a).max(0.0),
            Expected::Within(a, b) => (a - x).max(x - b).max(0.0),
        }
    }

    /// In words, for output (`"= 0"`, `"≤ 0"`, `"within [0, 1]"`).
    pub fn describe(&self) -> String {
        match *self {
            Expected::Zero => "= 0".into(),
            Expected::AtMost(a) => format!("≤ {a}"),
            Expected::Within(a, b) => format!("within [{a}, {b}]"),
        }
    }
}

/// One check.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Check {
    /// Name; starts with one of `momentum`, `angular momentum about O`,
    /// `impulse magnitude`, `point impulse`, `energy`, `restitution`,
    /// `ntb-ratio (12)`, `ntb-ratio (13)`.
    pub name: String,
    /// Physics, comparison or hypothesis.
    pub kind: CheckKind,
    /// The value (unit in `unit`); `None` where it cannot be checked.
    pub value: Option<f64>,
    /// Its σ.
    pub sigma: Option<f64>,
    /// Unit of value, σ and tolerance.
    pub unit: &'static str,
    /// The set the value is expected in.
    pub expected: Expected,
    /// How far from the expected set the value may lie and pass (3σ).
    pub tolerance: Option<f64>,
    /// The verdict.
    pub verdict: Verdict,
    /// One line on what was found.
    pub explanation: String,
}

impl Check {
    /// A check judged by the distance of `value` to `expected` in units of `sigma`.
    fn judged(
        name: impl Into<String>,
        kind: CheckKind,
        value: f64,
        sigma: f64,
        expected: Expected,
        unit: &'static str,
        explanation: String,
    ) -> Self {
        let excess = expected.excess(value);
        // A σ of exactly 0 cannot come from a measurement (σ > 0 is
        // enforced); the floor only keeps the ratio finite.
        let sigma = sigma.max(1e-12 * value.abs().max(1e-300));
        let z = excess / sigma;
        let mut verdict = if z <= PASS_SIGMAS {
            Verdict::Pass
        } else if z <= FAIL_SIGMAS {
            Verdict::Warn
        } else {
            Verdict::Fail
        };
        if kind == CheckKind::Comparison && verdict == Verdict::Fail {
            verdict = Verdict::Warn;
        }
        let explanation = if excess > 0.0 {
            format!("{explanation}; {z:.1} σ off")
        } else {
            explanation
        };
        Self {
            name: name.into(),
            kind,
            value: Some(value),
            sigma: Some(sigma),
            unit,
            expected,
            tolerance: Some(PASS_SIGMAS * sigma),
            verdict,
            explanation,
        }
    }

    /// A check of a vector by its χ² on `dof` degrees of freedom, with the
    /// verdict at the p-values of 3σ and 5σ (two-sided Gaussian): pass for
    /// p ≥ 2.7·10⁻³, fail for p < 5.7·10⁻⁷. `value` is the vector's length
    /// (relative), the tolerance the length along its direction at which χ²
    /// reaches the pass limit.
    fn by_chi2(
        name: impl Into<String>,
        value: f64,
        chi2: f64,
        dof: usize,
        unit: &'static str,
        explanation: String,
    ) -> Self {
        // No p-value: nothing to test (dof 0, a pass as before), or a χ²
        // that is not finite, which is not checkable (a warning, never a pass).
        let p = chi2_p_value(chi2, dof).or((dof == 0).then_some(1.0));
        let verdict = match p {
            Some(p) if p >= P_PASS => Verdict::Pass,
            Some(p) if p >= P_FAIL => Verdict::Warn,
            Some(_) => Verdict::Fail,
            None => Verdict::Warn,
        };
        let p = p.unwrap_or(f64::NAN);
        let limit = chi2_upper_quantile(P_PASS, dof).unwrap_or(0.0);
        let tolerance = if chi2 > 0.0 {
            value * (limit / chi2).sqrt()
        } else {
            f64::INFINITY
        };
        Self {
            name: name.into(),
            kind: CheckKind::Physics,
            value: Some(value),
            sigma: None,
            unit,
            expected: Expected::Zero,
            tolerance: tolerance.is_finite().then_some(tolerance),
            verdict,
            explanation: format!(
                "{explanation}; χ² {chi2:.1} on {dof} dof ({})",
                crate::units::p_equals(p)
            ),
        }
    }

    /// A check without a value: its verdict and why, in words.
    fn without_value(
        name: impl Into<String>,
        kind: CheckKind,
        expected: Expected,
        unit: &'static str,
        verdict: Verdict,
        explanation: String,
    ) -> Self {
        Self {
            name: name.into(),
            kind,
            value: None,
            sigma: None,
            unit,
            expected,
            tolerance: None,
            verdict,
            explanation,
        }
    }

    /// A check the data cannot make: a warning that says why.
    fn not_checked(
        name: impl Into<String>,
        kind: CheckKind,
        expected: Expected,
        unit: &'static str,
        why: &str,
    ) -> Self {
        let explanation = format!("not checked: {why}");
        Self::without_value(name, kind, expected, unit, Verdict::Warn, explanation)
    }

    /// A check that does not exist for this protocol (linear momentum where
    /// the ground takes the impulse through a fixed object): a pass with no
    /// value, whose explanation starts `not applicable:` and says what
    /// replaces it.
    fn not_applicable(
        name: impl Into<String>,
        kind: CheckKind,
        expected: Expected,
        unit: &'static str,
        why: &str,
    ) -> Self {
        let explanation = format!("not applicable: {why}");
        Self::without_value(name, kind, expected, unit, Verdict::Pass, explanation)
    }
}

/// What validate is told beyond the protocol.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Options {
    /// Each vehicle's outline (`--outline`); where given it replaces the run's.
    pub outlines: [Option<Outline>; 2],
}

/// The line of action of S implied by one vehicle's rotation.
///
/// A point impulse S at r gives the angular impulse `L = J Δω = r × S` about
/// the CG (body frame; `docs/conventions.md`, "Post-impact state"), so
/// `L ⊥ S` and the points r lie on the line `S × L / |S|² + λ S` (the CG's
/// foot on it, then any position along S). The *pitch* `(L·S)/|S|²` (m) is
/// the screw pitch of the impulse; a point impulse has pitch 0. In plan view
/// the line is `x S_y − y S_x = L_z`, at the signed distance `L_z / |S_h|`
/// from the CG; it needs the yaw rate only.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LineOfAction {
    /// Vehicle index (0 or 1).
    pub vehicle: usize,
    /// The impulse this vehicle receives, body frame (N·s).
    pub impulse_body: Vector3<f64>,
    /// `J Δω`, body frame (kg·m²/s); components not measured are 0.
    pub angular_impulse: Vector3<f64>,
    /// Angle between `J Δω` and S (rad), where all three rates are measured
    /// and the vehicle rotates.
    pub angle: Option<f64>,
    /// Screw pitch `(L·S)/|S|²` (m), where all three rates are measured.
    pub pitch: Option<Measured>,
    /// Foot of the CG on the 3-D line, body frame (m), where all three rates are measured.
    pub foot: Option<Vector3<f64>>,
    /// Signed distance of the plan-view line from the CG (m), positive to
    /// the left of S; where the yaw rate is measured.
    pub plan_offset: Option<Measured>,
    /// Distance from the outline to the plan-view line (m), 0 where it
    /// crosses the outline; where an outline and the yaw rate are given.
    pub outline_distance: Option<Measured>,
    /// Distance from the given contact point to the line (m).
    pub contact_distance: Option<Measured>,
}

/// The validation of one protocol.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Report {
    /// The run as checked (fitted headings set).
    pub run: Run,
    /// Impulse, ratios, restitution, energy.
    pub fit: RunFit,
    /// Lines of action, per vehicle.
    pub lines: [LineOfAction; 2],
    /// With a fixed object: the moving vehicle's angular momentum about O,
    /// where its contact point is given.
    pub angular_momentum: Option<AngularMomentum>,
    /// The checks.
    pub checks: Vec<Check>,
}

impl Report {
    /// Headings fitted before the checks.
    pub fn fitted(&self) -> &[FittedHeading] {
        &self.run.fitted
    }

    /// Whether a physics check fails (exit code 1).
    pub fn physics_failed(&self) -> bool {
        self.checks
            .iter()
            .any(|c| c.kind == CheckKind::Physics && c.verdict == Verdict::Fail)
    }

    /// The first check whose name starts with `prefix`.
    pub fn check(&self, prefix: &str) -> Option<&Check> {
        self.checks.iter().find(|c| c.name.starts_with(prefix))
    }
}

/// `[a]×`, the cross-product matrix: `[a]× b = a × b`.
fn cross_matrix(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Percent, for explanations.
fn pct(x: f64) -> String {
    format!("{:+.2} %", 100.0 * x)
}

/// Validates a protocol.
pub fn validate(run: &Run, options: &Options) -> Report {
    let fit = theta::fit(run);
    let s_mag = fit.impulse.ground.norm();
    let outline = |i: usize| options.outlines[i].or(run.vehicles[i].outline);
    let lines = [0, 1].map(|i| line_of_action(run, &fit, i, outline(i)));
    let mut checks = Vec::new();
    let angular_momentum = run
        .fixed()
        .and_then(|k| angular_momentum_about_contact(run, 1 - k));
    match run.fixed() {
        None => momentum_checks(run, &fit, &mut checks),
        Some(k) => fixed_object_checks(run, &fit, k, angular_momentum.as_ref(), &mut checks),
    }
    match run.impulse {
        Some(p) => {
            let sm = fit.magnitude.determined_sigma().unwrap_or(0.0);
            let from = match run.fixed() {
                None => "the momentum changes".to_string(),
                Some(k) => format!("{}'s momentum change", run.vehicles[1 - k].label),
            };
            checks.push(Check::judged(
                "impulse magnitude (protocol)",
                CheckKind::Physics,
                (s_mag - p.value) / p.value,
                sm.hypot(p.sigma) / p.value,
                Expected::Zero,
                "1",
                format!(
                    "|S| from {from} {s_mag:.0} ± {sm:.0} N·s, the protocol's {:.0} ± {:.0} N·s: {}",
                    p.value,
                    p.sigma,
                    pct((s_mag - p.value) / p.value)
                ),
            ));
        }
        None => checks.push(Check::not_checked(
            "impulse magnitude (protocol)",
            CheckKind::Physics,
            Expected::Zero,
            "1",
            "the protocol states no impulse ([impact] impulse)",
        )),
    }

    // Point impulse, per vehicle (a fixed object does not move).
    for (i, line) in lines.iter().enumerate() {
        if run.vehicles[i].body.fixed {
            checks.push(Check::not_applicable(
                format!("point impulse ({} {})", i + 1, run.vehicles[i].label),
                CheckKind::Physics,
                Expected::Zero,
                "m",
                &format!(
                    "vehicle {} ({}) is fixed: it takes the impulse without moving, so it has no rotation to test",
                    i + 1,
                    run.vehicles[i].label
                ),
            ));
            continue;
        }
        let from_case = options.outlines[i].is_none() && run.vehicles[i].outline.is_some();
        point_impulse_checks(run, line, &mut checks, i, from_case);
    }

    // Energy: T' ≤ T (a fixed object has none).
    let e = &fit.energy;
    let gain = e.after.value - e.before;
    let se = e.after.determined_sigma().unwrap_or(0.0);
    let lower = if e.complete {
        String::new()
    } else {
        " (T' counts the measured components only, a lower bound: a gain still fails)".into()
    };
    let whose = match run.fixed() {
        None => String::new(),
        Some(k) => format!(
            " ({}'s; the fixed {} has none)",
            run.vehicles[1 - k].label,
            run.vehicles[k].label
        ),
    };
    checks.push(Check::judged(
        "energy (kinetic, after ≤ before)",
        CheckKind::Physics,
        gain,
        se,
        Expected::AtMost(0.0),
        "J",
        format!(
            "T = {:.1} kJ before, T' = {:.1} ± {:.1} kJ after{whose}: {:.1} kJ dissipated ({}){lower}",
            e.before / 1e3,
            e.after.value / 1e3,
            se / 1e3,
            -gain / 1e3,
            if e.before > 0.0 {
                format!("{:.1} %", -100.0 * gain / e.before)
            } else {
                "of none before".to_string()
            }
        ),
    ));

    restitution_checks(run, &fit, &mut checks);
    if run.planar {
        checks.push(critical_ratio_check(run, &fit));
    }
    hypothesis_checks(run, &fit, &mut checks);
    Report {
        run: run.clone(),
        fit,
        lines,
        angular_momentum,
        checks,
    }
}

/// A vehicle's angular momentum about its contact point O, before and after
/// (ground frame, kg·m²/s): `H_O = R J ω − ρ × m v`, `ρ = R(h) r` from the
/// CG to O (`docs/conventions.md`, "Fixed objects"). An impulse at O leaves
/// it unchanged, whatever the partner: with a fixed object it is the
/// momentum law that still holds.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AngularMomentum {
    /// Vehicle index (0 or 1).
    pub vehicle: usize,
    /// `H_O` before the impact (exact: the pre-impact state is known).
    pub before: Vector3<f64>,
    /// `H_O` after, from the measured components (missing ones as 0).
    pub after: Vector3<f64>,
    /// Covariance of `after` (and of the change) from the post-impact σ:
    /// `A_ω C_ω A_ωᵀ + A_v C_v A_vᵀ` with `A_ω = R diag(J)` and
    /// `A_v = −m [ρ]×` (ground-frame velocities) or `−m [ρ]× R` (body frame).
    pub cov: Matrix3<f64>,
    /// Which components the measurements determine: X, Y need the roll and
    /// pitch rates and the vertical velocity, Z the yaw rate.
    pub determined: [bool; 3],
}

impl AngularMomentum {
    /// `H_O' − H_O`.
    pub fn change(&self) -> Vector3<f64> {
        self.after - self.before
    }
}

/// Vehicle i's angular momentum about its contact point, where the contact
/// point is given.
pub fn angular_momentum_about_contact(run: &Run, i: usize) -> Option<AngularMomentum> {
    let v = &run.vehicles[i];
    if v.body.fixed {
        return None;
    }
    let r = v.body.contact?;
    let rot = frame::body_to_ground(v.before.heading);
    let rho = rot * r;
    let m = v.body.mass;
    // The formula is the physics' (`RigidBody::angular_momentum_about_contact`);
    // missing rates count as 0, as everywhere in a protocol.
    let h_o = |velocity: Vector3<f64>, w: Vector3<f64>| {
        v.body.angular_momentum_about_contact(&Motion {
            heading: v.before.heading,
            velocity,
            angular_velocity: Some(w),
        })
    };
    let before = h_o(
        v.before.velocity,
        v.before.angular_velocity.unwrap_or_default(),
    )?;
    let after = h_o(
        v.velocity_after_ground(),
        v.after.angular_velocity_or_zero(),
    )?;
    let var = |ms: &[Option<crate::case::Measured>; 3]| {
        Matrix3::from_diagonal(&Vector3::from_fn(|k, _| {
            ms[k].map_or(0.0, |x| x.sigma * x.sigma)
        }))
    };
    let a_w = rot * Matrix3::from_diagonal(&v.body.inertia);
    let a_v = match v.after.frame {
        VelocityFrame::Ground => -cross_matrix(&rho) * m,
        VelocityFrame::Body => -cross_matrix(&rho) * rot * m,
    };
    let cov = a_w * var(&v.after.angular_velocity) * a_w.transpose()
        + a_v * var(&v.after.velocity) * a_v.transpose();
    let w = &v.after.angular_velocity;
    let horizontal = w[0].is_some() && w[1].is_some() && v.after.has_vertical();
    Some(AngularMomentum {
        vehicle: i,
        before,
        after,
        cov,
        determined: [horizontal, horizontal, w[2].is_some()],
    })
}

/// With a fixed object at `k`: linear momentum is not conserved (the ground
/// takes −S through the object), so the momentum checks are not applicable;
/// the moving vehicle's angular momentum about O is checked instead, per
/// ground axis and, where all three are determined, by its χ².
fn fixed_object_checks(
    run: &Run,
    fit: &RunFit,
    k: usize,
    angular: Option<&AngularMomentum>,
    checks: &mut Vec<Check>,
) {
    let j = 1 - k;
    let (fixed, moving) = (&run.vehicles[k].label, &run.vehicles[j].label);
    let why = format!(
        "vehicle {} ({fixed}) is fixed: the ground takes −S through it, so linear momentum is not conserved; the impulse is {moving}'s momentum change alone, and its angular momentum about O is checked instead",
        k + 1
    );
    for name in [
        "momentum n",
        "momentum t",
        "momentum b",
        "momentum (all components)",
        "impulse magnitude (vehicles)",
    ] {
        checks.push(Check::not_applicable(
            name,
            CheckKind::Physics,
            Expected::Zero,
            "1",
            &why,
        ));
    }
    let who = format!("{} {moving}", j + 1);
    let base = format!("angular momentum about O ({who})");
    let unit = "kg·m²/s";
    let Some(h) = angular else {
        checks.push(Check::not_checked(
            base,
            CheckKind::Physics,
            Expected::Zero,
            unit,
            &format!("needs {moving}'s contact point O (vehicles[{j}].contact)"),
        ));
        return;
    };
    let d = h.change();
    // The scale of the angular impulse the impulse at O exerts about the CG.
    let scale = fit.impulse.ground.norm() * run.vehicles[j].body.contact.map_or(0.0, |r| r.norm());
    let of_scale = |x: f64| {
        if scale > 0.0 {
            format!(", {} of |S| |r| = {scale:.0} {unit}", pct(x / scale))
        } else {
            String::new()
        }
    };
    let needs = [
        "needs the roll and pitch rates and the vertical velocity",
        "needs the roll and pitch rates and the vertical velocity",
        "needs the yaw rate",
    ];
    for (c, axis) in ["X", "Y", "Z"].iter().enumerate() {
        let name = format!("{base} {axis}");
        if run.planar && c < 2 {
            checks.push(Check::not_applicable(
                name,
                CheckKind::Physics,
                Expected::Zero,
                unit,
                "planar model: plan-view motion has angular momentum about the vertical (Z) only",
            ));
            continue;
        }
        if !h.determined[c] {
            checks.push(Check::not_checked(
                name,
                CheckKind::Physics,
                Expected::Zero,
                unit,
                needs[c],
            ));
            continue;
        }
        let sigma = h.cov[(c, c)].sqrt();
        checks.push(Check::judged(
            name,
            CheckKind::Physics,
            d[c],
            sigma,
            Expected::Zero,
            unit,
            format!(
                "H_O along {axis} (ground): {:.1} before, {:.1} ± {sigma:.1} after; change {:+.1} ± {sigma:.1}{}",
                h.before[c],
                h.after[c],
                d[c],
                of_scale(d[c])
            ),
        ));
    }
    if h.determined.iter().all(|x| *x) {
        let chi2 = h.cov.try_inverse().map_or(f64::NAN, |w| d.dot(&(w * d)));
        checks.push(Check::by_chi2(
            format!("{base} (all components)"),
            d.norm(),
            chi2,
            3,
            unit,
            format!("|H_O' − H_O| = {:.1}{}", d.norm(), of_scale(d.norm())),
        ));
    }
}

/// The checks of linear momentum between two vehicles: `Δp₁ + Δp₂ = 0`
/// on n, t, b and as a whole, and the two momentum changes' magnitudes.
fn momentum_checks(run: &Run, fit: &RunFit, checks: &mut Vec<Check>) {
    let est = &fit.impulse;
    let s_mag = est.ground.norm();
    let fitted_note = match run.fitted.first() {
        Some(f) => format!(
            " (after fitting {}'s heading, which absorbs any horizontal fault perpendicular to its momentum change)",
            f.label
        ),
        None => String::new(),
    };
    // Momentum: Δp₁ + Δp₂ = S⁽²⁾ − S⁽¹⁾, on n, t, b.
    let [m1, m2] = est.measured;
    let imbalance = est.frame.to_ntb(&(m2.value - m1.value));
    let both_vertical = m1.var_vertical.is_some() && m2.var_vertical.is_some();
    let cov = cov_to_ntb(&est.frame, &(m1.cov() + m2.cov()));
    for (k, axis) in ["n", "t", "b"].iter().enumerate() {
        let name = format!("momentum {axis}");
        if k == 2 && run.planar {
            checks.push(Check::not_applicable(
                name,
                CheckKind::Physics,
                Expected::Zero,
                "1",
                PLANAR_NO_VERTICAL,
            ));
            continue;
        }
        if k == 2 && !both_vertical {
            checks.push(Check::not_checked(
                name,
                CheckKind::Physics,
                Expected::Zero,
                "1",
                "the vertical velocity of both vehicles is needed",
            ));
            continue;
        }
        let sigma = cov[(k, k)].sqrt();
        checks.push(Check::judged(
            name,
            CheckKind::Physics,
            imbalance[k] / s_mag,
            sigma / s_mag,
            Expected::Zero,
            "1",
            format!(
                "Δp₁ + Δp₂ along {axis}: {:+.0} ± {:.0} N·s, {} of |S| = {:.0} N·s{fitted_note}",
                imbalance[k],
                sigma,
                pct(imbalance[k] / s_mag),
                s_mag
            ),
        ));
    }

    // The whole imbalance at once: χ² of S⁽¹⁾ = S⁽²⁾ (momentum.rs), which
    // catches a fault spread over the components that each stays below 5σ.
    let measured_imbalance = if both_vertical {
        imbalance
    } else {
        Vector3::new(imbalance.x, imbalance.y, 0.0)
    };
    // `est.dof` already counts a fitted heading (theta::fit).
    checks.push(Check::by_chi2(
        "momentum (all components)",
        measured_imbalance.norm() / s_mag,
        est.chi2,
        est.dof,
        "1",
        format!(
            "|Δp₁ + Δp₂| = {:.0} N·s, {} of |S|{}",
            measured_imbalance.norm(),
            pct(measured_imbalance.norm() / s_mag),
            if both_vertical { "" } else { " (horizontal)" }
        ),
    ));

    // Impulse magnitude: the two vehicles, and the protocol's.
    let (a1, s1) = m1.magnitude(both_vertical);
    let (a2, s2) = m2.magnitude(both_vertical);
    let plane = if both_vertical || run.planar {
        ""
    } else {
        " (horizontal parts: a vertical velocity is not measured)"
    };
    checks.push(Check::judged(
        "impulse magnitude (vehicles)",
        CheckKind::Physics,
        (a1 - a2) / s_mag,
        s1.hypot(s2) / s_mag,
        Expected::Zero,
        "1",
        format!(
            "|m₁Δv₁| = {a1:.0} ± {s1:.0} N·s, |m₂Δv₂| = {a2:.0} ± {s2:.0} N·s: {} of |S|{plane}",
            pct((a1 - a2) / s_mag)
        ),
    ));
}

/// The line of action of vehicle i.
fn line_of_action(run: &Run, fit: &RunFit, i: usize, outline: Option<Outline>) -> LineOfAction {
    let v = &run.vehicles[i];
    let est = &fit.impulse;
    let h = v.before.heading;
    let s = frame::to_body(h, &(est.ground * impulse_sign(i)));
    let rot = frame::body_to_ground(h);
    let cs = rot.transpose() * est.cov * rot;
    let l = v.angular_impulse();
    let var_l = Vector3::from_fn(|k, _| {
        v.after.angular_velocity[k].map(|m| (v.body.inertia[k] * m.sigma).powi(2))
    });
    let cl = Matrix3::from_diagonal(&var_l.map(|x| x.unwrap_or(0.0)));
    let full = v.after.has_full_rotation();
    let s2 = s.norm_squared();
    let (angle, pitch, foot) = if full {
        let p = l.dot(&s) / s2;
        let gl = s / s2;
        let gs = l / s2 - s * (2.0 * l.dot(&s) / (s2 * s2));
        let var = gl.dot(&(cl * gl)) + gs.dot(&(cs * gs));
        let angle =
            (l.norm() > 0.0).then(|| (l.dot(&s) / (l.norm() * s.norm())).clamp(-1.0, 1.0).acos());
        (
            angle,
            Some(Measured::new(p, var.sqrt())),
            Some(s.cross(&l) / s2),
        )
    } else {
        (None, None, None)
    };
    let sh = s.xy().norm();
    let yaw = v.after.angular_velocity[2].is_some();
    let plan_offset = (yaw && sh > 0.0).then(|| {
        // d = L_z/|S_h|: ∂d/∂L_z = 1/|S_h|, ∂d/∂S_{x,y} = −L_z S_{x,y}/|S_h|³.
        let g = Vector3::new(-l.z * s.x / sh.powi(3), -l.z * s.y / sh.powi(3), 0.0);
        let var = cl[(2, 2)] / (sh * sh) + g.dot(&(cs * g));
        Measured::new(l.z / sh, var.sqrt())
    });
    let outline_distance = match (outline, yaw && sh > 0.0) {
        (Some(o), true) => Some(outline_distance(&o, &s, &l, &cs, cl[(2, 2)])),
        _ => None,
    };
    let contact_distance = v.body.contact.and_then(|c| {
        // ΔL = L − c × S: zero for a point impulse at the contact point.
        let cx = cross_matrix(&c);
        // c × S = −[S]× c, so ∂(c × S)/∂S = [c]×.
        let dl = l - c.cross(&s);
        let cov = cl + cx * cs * cx.transpose();
        if full {
            Some(Measured::new(
                dl.norm() / s.norm(),
                cov.trace().sqrt() / s.norm(),
            ))
        } else if yaw && sh > 0.0 {
            Some(Measured::new(dl.z.abs() / sh, cov[(2, 2)].sqrt() / sh))
        } else {
            None
        }
    });
    LineOfAction {
        vehicle: i,
        impulse_body: s,
        angular_impulse: l,
        angle,
        pitch,
        foot,
        plan_offset,
        outline_distance,
        contact_distance,
    }
}

/// Distance (m) from the outline to the plan-view line, 0 where it crosses,
/// with σ from the nearest corner: `f = c_x S_y − c_y S_x − L_z`,
/// distance `|f|/|S_h|`.
fn outline_distance(
    o: &Outline,
    s: &Vector3<f64>,
    l: &Vector3<f64>,
    cs: &Matrix3<f64>,
    var_lz: f64,
) -> Measured {
    let sh = s.xy().norm();
    let f = |c: &Vector2<f64>| c.x * s.y - c.y * s.x - l.z;
    let corners = o.corners();
    let values: Vec<f64> = corners.iter().map(f).collect();
    let crosses = values.iter().any(|x| *x <= 0.0) && values.iter().any(|x| *x >= 0.0);
    let (k, _) = values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .expect("four corners");
    let c = corners[k];
    let g = Vector3::new(-c.y, c.x, 0.0);
    let sigma = (g.dot(&(cs * g)) + var_lz).sqrt() / sh;
    Measured::new(if crosses { 0.0 } else { values[k].abs() / sh }, sigma)
}

fn point_impulse_checks(
    run: &Run,
    line: &LineOfAction,
    checks: &mut Vec<Check>,
    i: usize,
    from_case: bool,
) {
    let v = &run.vehicles[i];
    let who = format!("{} {}", i + 1, v.label);
    let name = format!("point impulse ({who})");
    match (line.pitch, line.angle) {
        (Some(p), angle) => {
            let angle = angle.map_or("undefined (no rotation)".to_string(), |a| {
                format!("{:.2}°", a.to_degrees())
            });
            let foot = line.foot.expect("with the pitch");
            checks.push(Check::judged(
                name,
                CheckKind::Physics,
                p.value,
                p.determined_sigma().unwrap_or(0.0),
                Expected::Zero,
                "m",
                format!(
                    "J Δω makes {angle} with S (90° for a point impulse): screw pitch {:+.3} ± {:.3} m; line of action through ({:.2}, {:.2}, {:.2}) m from the CG along S",
                    p.value,
                    p.determined_sigma().unwrap_or(0.0),
                    foot.x,
                    foot.y,
                    foot.z
                ),
            ));
        }
        (None, _) if run.planar => checks.push(Check::not_applicable(
            name,
            CheckKind::Physics,
            Expected::Zero,
            "m",
            "planar model: a plan-view impulse and the yaw change have no screw to test; the contact point and the outline checks test the yaw change against the moment arm",
        )),
        (None, _) => checks.push(Check::not_checked(
            name,
            CheckKind::Physics,
            Expected::Zero,
            "m",
            "needs all three angular velocities (roll, pitch, yaw)",
        )),
    }
    if let Some(d) = line.contact_distance {
        let plan = if line.pitch.is_some() {
            ""
        } else {
            " (plan view, yaw only)"
        };
        let c = v.body.contact.expect("with a contact distance");
        checks.push(Check::judged(
            format!("point impulse ({who}) contact point"),
            CheckKind::Physics,
            d.value,
            d.determined_sigma().unwrap_or(0.0),
            Expected::Zero,
            "m",
            format!(
                "the line of action passes {:.3} ± {:.3} m from the contact point ({:.2}, {:.2}, {:.2}) m{plan}",
                d.value,
                d.determined_sigma().unwrap_or(0.0),
                c.x,
                c.y,
                c.z
            ),
        ));
    }
    if let Some(d) = line.outline_distance {
        let source = if from_case {
            " (outline: the case's length × width, centred on the CG; --outline gives the CG's real place)"
        } else {
            ""
        };
        let what = if d.value == 0.0 {
            "the plan-view line of action crosses the outline".to_string()
        } else {
            format!(
                "the plan-view line of action misses the outline by {:.3} ± {:.3} m: no point of the vehicle can take this impulse",
                d.value,
                d.determined_sigma().unwrap_or(0.0)
            )
        };
        checks.push(Check::judged(
            format!("point impulse ({who}) outline"),
            CheckKind::Physics,
            d.value,
            d.determined_sigma().unwrap_or(0.0),
            Expected::Zero,
            "m",
            format!("{what}{source}"),
        ));
    }
}

fn restitution_checks(run: &Run, fit: &RunFit, checks: &mut Vec<Check>) {
    let why = match (run.fixed(), run.planar) {
        (None, false) => {
            "needs both contact points and all three angular velocities of both vehicles"
        }
        (Some(_), false) => {
            "needs the vehicle's contact point and all three of its angular velocities (the fixed object's point O is at rest)"
        }
        (None, true) => "needs both contact points and both yaw rates (planar model)",
        (Some(_), true) => {
            "needs the vehicle's contact point and its yaw rate (planar model; the fixed object's point is at rest)"
        }
    };
    let at = match run.fixed() {
        None => "the contact points".to_string(),
        Some(k) => format!(
            "{}'s contact point ({} is fixed: its point O is at rest)",
            run.vehicles[1 - k].label,
            run.vehicles[k].label
        ),
    };
    let plan = if run.planar {
        " (plan view: Brach's e at the impact centre)"
    } else {
        ""
    };
    match fit.restitution {
        Some(e) => checks.push(Check::judged(
            "restitution at O",
            CheckKind::Physics,
            e.value,
            e.determined_sigma().unwrap_or(0.0),
            Expected::Within(0.0, 1.0),
            "1",
            format!(
                "e = −w'/w = {:.3} ± {:.3} from the measured velocities at {at}{plan}",
                e.value,
                e.determined_sigma().unwrap_or(0.0)
            ),
        )),
        None => checks.push(Check::not_checked(
            "restitution at O",
            CheckKind::Physics,
            Expected::Within(0.0, 1.0),
            "1",
            why,
        )),
    }
    let Some(stated) = run.restitution else {
        return;
    };
    let name = "restitution (protocol)";
    let Some(e) = fit.restitution else {
        let kind = match stated {
            StatedRestitution::AtContact(_) => CheckKind::Physics,
            StatedRestitution::Simulator(_) => CheckKind::Comparison,
        };
        checks.push(Check::not_checked(name, kind, Expected::Zero, "1", why));
        return;
    };
    let se = e.determined_sigma().unwrap_or(0.0);
    let c = match stated {
        StatedRestitution::AtContact(Restitution::Known(p)) => Check::judged(
            name,
            CheckKind::Physics,
            e.value - p,
            se,
            Expected::Zero,
            "1",
            format!(
                "e = {:.3} ± {se:.3} against the protocol's {p} ([impact] restitution)",
                e.value
            ),
        ),
        StatedRestitution::AtContact(Restitution::Measured(m)) => Check::judged(
            name,
            CheckKind::Physics,
            e.value - m.value,
            se.hypot(m.sigma),
            Expected::Zero,
            "1",
            format!(
                "e = {:.3} ± {se:.3} against the protocol's {} ± {}",
                e.value, m.value, m.sigma
            ),
        ),
        StatedRestitution::AtContact(Restitution::Bounds { min, max }) => Check::judged(
            name,
            CheckKind::Physics,
            e.value,
            se,
            Expected::Within(min, max),
            "1",
            format!("e = {:.3} ± {se:.3} against the protocol's bounds", e.value),
        ),
        StatedRestitution::Simulator(p) => Check::judged(
            name,
            CheckKind::Comparison,
            e.value - p,
            se,
            Expected::Zero,
            "1",
            format!(
                "e = {:.3} ± {se:.3} at O against the simulator's {p} ([protocol] restitution; its definition is not stated, so a mismatch only warns)",
                e.value
            ),
        ),
    };
    checks.push(c);
}

fn hypothesis_checks(run: &Run, fit: &RunFit, checks: &mut Vec<Check>) {
    if let Some(k) = run.fixed() {
        let why = format!(
            "the seed's ntb-ratio model is stated for two vehicles; vehicle {} ({}) is fixed",
            k + 1,
            run.vehicles[k].label
        );
        for name in ["ntb-ratio (12)", "ntb-ratio (13)"] {
            checks.push(Check::not_applicable(
                name,
                CheckKind::Hypothesis,
                Expected::Zero,
                "1",
                &why,
            ));
        }
        return;
    }
    let est = &fit.impulse;
    let f = &est.frame;
    let [m1, m2] = est.measured;
    let hyp = CheckKind::Hypothesis;
    // (12): S_1 = √(S_n1² + S_t1²) (vehicle 1, planar), S_2 = √(S_n2² + S_t2² + S_b²).
    let (s1, sd1) = m1.magnitude(false);
    let (s2, sd2) = m2.magnitude(true);
    let (v1, v2) = (sd1 * sd1, sd2 * sd2);
    let v2_vertical = m2.var_vertical.is_some();
    let s2_note = if v2_vertical {
        ""
    } else {
        " (horizontal only: vehicle 2's vertical velocity is not measured)"
    };
    match run.impulse {
        Some(p) => {
            for (which, s, var, note) in [("S_1", s1, v1, ""), ("S_2", s2, v2, s2_note)] {
                checks.push(Check::judged(
                    format!("ntb-ratio (12) {which} = protocol impulse"),
                    hyp,
                    (s - p.value) / p.value,
                    (var + p.sigma * p.sigma).sqrt() / p.value,
                    Expected::Zero,
                    "1",
                    format!(
                        "{which} = {s:.0} ± {:.0} N·s against the protocol's {:.0} N·s: {}{note}",
                        var.sqrt(),
                        p.value,
                        pct((s - p.value) / p.value)
                    ),
                ));
            }
        }
        None => checks.push(Check::judged(
            "ntb-ratio (12) S_1 = S_2",
            hyp,
            (s1 - s2) / s2,
            (v1 + v2).sqrt() / s2,
            Expected::Zero,
            "1",
            format!(
                "S_1 = {s1:.0} N·s (vehicle 1, n and t), S_2 = {s2:.0} N·s (vehicle 2): {}{s2_note}",
                pct((s1 - s2) / s2)
            ),
        )),
    }
    // (13), first part: S_n1/S_t1 = S_n2/S_t2, compared as azimuths φ1, φ2.
    let n1 = f.to_ntb(&m1.value);
    let n2 = f.to_ntb(&m2.value);
    let c1 = cov_to_ntb(f, &m1.cov());
    let c2 = cov_to_ntb(f, &m2.cov());
    let (g1, g2) = (theta::grad_azimuth(&n1), theta::grad_azimuth(&n2));
    let (phi1, phi2) = (n1.y.atan2(n1.x), n2.y.atan2(n2.x));
    let sd = (g1.dot(&(c1 * g1)) + g2.dot(&(c2 * g2))).sqrt();
    checks.push(Check::judged(
        "ntb-ratio (13) S_n1/S_t1 = S_n2/S_t2",
        hyp,
        (phi1 - phi2).to_degrees(),
        sd.to_degrees(),
        Expected::Zero,
        "deg",
        format!(
            "θ₁ = {:.3} (vehicle 1), θ₂ = {:.3} (vehicle 2); impulse azimuths {:.3}° and {:.3}°{}",
            n1.x / n1.y,
            n2.x / n2.y,
            phi1.to_degrees(),
            phi2.to_degrees(),
            if run.fitted.is_empty() {
                ""
            } else {
                " (equal by construction: the fitted heading turned one momentum change onto the other)"
            }
        ),
    ));
    // (13), second part: S_b = θ S_t2 = S_n2, as (S_b − S_n2)/|S⁽²⁾|.
    let name = "ntb-ratio (13) S_b = θ S_t2";
    if run.planar {
        checks.push(Check::not_applicable(
            name,
            hyp,
            Expected::Zero,
            "1",
            PLANAR_NO_VERTICAL,
        ));
        return;
    }
    if !v2_vertical {
        checks.push(Check::not_checked(
            name,
            hyp,
            Expected::Zero,
            "1",
            "needs vehicle 2's vertical velocity",
        ));
        return;
    }
    let norm = n2.norm();
    let q = (n2.z - n2.x) / norm;
    // ∇q for q = (b − n)/|S|.
    let g = Vector3::new(
        -1.0 / norm - q * n2.x / (norm * norm),
        -q * n2.y / (norm * norm),
        1.0 / norm - q * n2.z / (norm * norm),
    );
    let implied = |u: Option<Measured>| {
        u.map_or("undetermined".to_string(), |u| {
            format!("{:.3} ± {:.3}", u.value, u.sigma)
        })
    };
    checks.push(Check::judged(
        name,
        hyp,
        q,
        g.dot(&(c2 * g)).sqrt(),
        Expected::Zero,
        "1",
        format!(
            "eq. 13 needs S_b = S_n2 = {:.2} kN·s; vehicle 2 has S_b = {:.2} kN·s: the data imply θ = {} and θ_b = {} instead",
            n2.x / 1e3,
            n2.z / 1e3,
            implied(Some(fit.theta)),
            implied(fit.theta_b)
        ),
    ));
}

/// Why a vertical check does not exist for a planar protocol.
const PLANAR_NO_VERTICAL: &str =
    "planar model: plan-view impulse and motion, no vertical component to balance";

/// Planar protocols (`docs/validate.md`, "Planar protocols"): Brach's impulse
/// ratio as a fraction of its critical value, `μ/μ₀` of the impulse Ŝ from the
/// momentum changes at the restitution Ŝ implies (`docs/planar.md`, (P8),
/// (P9)), expected within [0, 1]: friction that opposes the slip at the
/// impact centre and does not reverse it. The pre-impact state is exact, so
/// μ/μ₀ is a function of (Ŝ_n, Ŝ_t) alone; its σ is the delta method on the
/// 2 × 2 covariance of Ŝ, the gradient by central differences (step 10⁻⁶ |Ŝ|;
/// μ/μ₀ is smooth where μ₀ ≠ 0).
fn critical_ratio_check(run: &Run, fit: &RunFit) -> Check {
    use crate::physics::planar::PlanarImpact;
    use nalgebra::{Matrix2, Vector2};
    let name = "impulse ratio of critical (planar)";
    let not_checked = |why: &str| {
        Check::not_checked(
            name,
            CheckKind::Physics,
            Expected::Within(0.0, 1.0),
            "1",
            why,
        )
    };
    let before = [run.vehicles[0].before, run.vehicles[1].before];
    let p = match PlanarImpact::from_rigid(&run.bodies(), &before, &run.frame()) {
        Some(Ok(p)) => p,
        Some(Err(e)) => return not_checked(&format!("the plan view has no impact law: {e}")),
        None => return not_checked("needs the contact point of every vehicle"),
    };
    let est = &fit.impulse;
    let s = Vector2::new(est.ntb.x, est.ntb.y);
    let ratio = |s: &Vector2<f64>| {
        p.coefficients(s)
            .ok()
            .and_then(|c| c.ratio_of_critical.map(|f| (f, c)))
    };
    let Some((f, c)) = ratio(&s) else {
        return not_checked(
            "μ₀ is undefined here (no slip at the impact centre to oppose, or sticking would need a pulling impulse)",
        );
    };
    let h = 1e-6 * s.norm();
    let mut g = Vector2::zeros();
    for k in 0..2 {
        let mut d = Vector2::zeros();
        d[k] = h;
        match (ratio(&(s + d)), ratio(&(s - d))) {
            (Some((a, _)), Some((b, _))) => g[k] = (a - b) / (2.0 * h),
            _ => return not_checked("μ/μ₀ is not smooth at this impulse (μ₀ changes sign)"),
        }
    }
    let cov = Matrix2::new(
        est.cov_ntb[(0, 0)],
        est.cov_ntb[(0, 1)],
        est.cov_ntb[(1, 0)],
        est.cov_ntb[(1, 1)],
    );
    let sigma = g.dot(&(cov * g)).max(0.0).sqrt();
    Check::judged(
        name,
        CheckKind::Physics,
        f,
        sigma,
        Expected::Within(0.0, 1.0),
        "1",
        format!(
            "μ = S_t/S_n = {:.4}, μ₀ = {:.4} at the e = {:.3} the impulse implies: μ/μ₀ = {:.3} ± {sigma:.3} (0: frictionless, 1: the slip at the impact centre ends at zero; beyond 1 the friction reverses the slip, below 0 it drives it)",
            c.impulse_ratio,
            c.critical_ratio.unwrap_or(f64::NAN),
            c.restitution,
            f
        ),
    )
}
