//! The final audit: every constraint of an answer checked from the state
//! alone, independent of the path the solver took (`docs/inverse.md`,
//! "Audit").
//!
//! The search keeps its constraints by construction (linear rows of the inner
//! QP, the energy SQP, the friction projection), but a warm start, a failed
//! step or a fallback could leave a point that breaks one. The audit
//! recomputes each constraint through the forward model and names the one
//! that fails, so such an answer can never leave as converged. The same
//! check screens Monte Carlo samples and profile points.

use super::problem::{Param, Problem, State};

/// Relative tolerance of the audit: constraint values are compared with
/// their natural scale (a speed, an energy, an impulse) times this.
pub const TOLERANCE: f64 = 1e-6;

/// One broken constraint, in words.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// What is broken ("restitution ≤ 1").
    pub constraint: String,
    /// By how much, in words with the unit ("e = 1.020").
    pub detail: String,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} broken: {}", self.constraint, self.detail)
    }
}

fn bound_violation(p: &Problem, param: &Param, value: f64) -> Option<Violation> {
    let (scale, unit) = param.kind.display_unit();
    let range = if (param.upper - param.lower).is_finite() {
        param.upper - param.lower
    } else {
        1.0 + value.abs()
    };
    let tol = TOLERANCE * range.max(1e-12);
    if !value.is_finite() {
        return Some(Violation {
            constraint: format!("{} finite", p.param_name(param.kind)),
            detail: format!("value {value}"),
        });
    }
    (value < param.lower - tol || value > param.upper + tol).then(|| Violation {
        constraint: format!(
            "{} within [{:.6}, {:.6}] {unit}",
            p.param_name(param.kind),
            param.lower * scale,
            param.upper * scale
        ),
        detail: format!("{:.6} {unit}", value * scale),
    })
}

/// Checks every constraint of `problem` at `state`: the bounds of each
/// unknown, compression `S_n ≥ 0`, the restitution bounds at O in the form
/// `w' + e·w` (well conditioned as the closing speed `w → 0`), no kinetic
/// energy gained and the friction cone between the vehicles. Empty when the
/// state is admissible. (Finite χ², p-value and σ are checked where the
/// result is assembled.)
pub fn check(problem: &Problem, outer: &[f64], inner: &[f64], state: &State) -> Vec<Violation> {
    let mut out = Vec::new();
    for (param, v) in problem.outer.iter().zip(outer) {
        out.extend(bound_violation(problem, param, *v));
    }
    for (param, v) in problem.inner.iter().zip(inner) {
        out.extend(bound_violation(problem, param, *v));
    }
    let o = problem.outcome(state);
    let ntb = o.frame.to_ntb(&o.received[1]);
    let size = ntb.norm();
    if !size.is_finite() {
        out.push(Violation {
            constraint: "impulse finite".into(),
            detail: format!("|S| = {size}"),
        });
        return out;
    }
    // Compression: S_n ≥ 0 on vehicle 2 (docs/conventions.md, "The impulse S").
    if ntb.x < -TOLERANCE * size.max(1.0) {
        out.push(Violation {
            constraint: "compression S_n ≥ 0".into(),
            detail: format!("S_n = {:.1} N·s", ntb.x),
        });
    }
    // Restitution at O, e = −w'/w (docs/conventions.md, "Restitution at O"),
    // checked as w ≤ 0, w' + e_min w ≥ 0, w' + e_max w ≤ 0: no division by w.
    if let (Some((emin, emax)), Some((w, wa))) = (problem.restitution_bounds, o.closing()) {
        let speed_scale = 1.0 + state.speeds[0].abs() + state.speeds[1].abs();
        let tol = TOLERANCE * speed_scale;
        let e = -wa / w;
        if w > tol {
            out.push(Violation {
                constraint: "contact points approach (w ≤ 0)".into(),
                detail: format!("w = {w:.4} m/s"),
            });
        }
        if wa + emin * w < -tol {
            out.push(Violation {
                constraint: format!("restitution ≥ {emin}"),
                detail: format!("e = {e:.4} (w' + e_min w = {:.2e} m/s)", wa + emin * w),
            });
        }
        if wa + emax * w > tol {
            out.push(Violation {
                constraint: format!("restitution ≤ {emax}"),
                detail: format!("e = {e:.4} (w' + e_max w = {:.2e} m/s)", wa + emax * w),
            });
        }
    }
    // No kinetic energy gained (docs/inverse.md, "Constraints").
    if let Some(balance) = problem.energy_balance(state) {
        let before = problem.energy_before(state);
        if !balance.is_finite() || balance < -TOLERANCE * (1.0 + before) {
            out.push(Violation {
                constraint: "no kinetic energy gained".into(),
                detail: format!(
                    "{:.1} kJ gained of {:.1} kJ before",
                    -balance / 1e3,
                    before / 1e3
                ),
            });
        }
    }
    // Coulomb friction between the vehicles: √(S_t² + S_b²) ≤ μ S_n.
    if let Some(mu) = problem.friction {
        let excess = ntb.y.hypot(ntb.z) - mu * ntb.x;
        if excess > TOLERANCE * size.max(1.0) {
            out.push(Violation {
                constraint: format!("friction cone √(S_t² + S_b²) ≤ {mu} S_n"),
                detail: format!("{excess:.1} N·s outside"),
            });
        }
    }
    out
}
