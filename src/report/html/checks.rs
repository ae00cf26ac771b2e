//! The physical checks of the answer (a table of the results section).

use crate::estimation::result::{CiMethod, Reconstruction};
use crate::report::profile::{End, Profile};

pub(super) fn checks(r: &Reconstruction, profile: &Profile) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let s = r.magnitude.value.abs().max(1.0);
    let balanced = r.momentum_imbalance <= 1e-6 * s;
    rows.push(vec![
        "momentum: impulses received equal and opposite".into(),
        format!("|Σ| = {:.3} N·s", r.momentum_imbalance),
        if balanced {
            "conserved".into()
        } else {
            "!NOT conserved: the model breaks Newton's third law".into()
        },
    ]);
    rows.push(vec![
        "compression: S_n ≥ 0".into(),
        format!("S_n = {:.3} kN·s", r.impulse.x / 1e3),
        if r.impulse.x >= 0.0 {
            "holds".into()
        } else {
            "!VIOLATED".into()
        },
    ]);
    rows.push(vec![
        "energy: kinetic energy does not increase".into(),
        r.energy_dissipated
            .map_or("–".into(), |e| format!("{:.2} kJ dissipated", e / 1e3)),
        match r.energy_dissipated {
            None => "not checked: needs both contact points".into(),
            Some(e) if e >= -1e-6 * s => "holds".into(),
            Some(_) => "!VIOLATED: energy created".into(),
        },
    ]);
    rows.push(vec![
        "restitution within [0, 1]".into(),
        r.restitution.map_or("–".into(), |e| format!("e = {e:.4}")),
        match r.restitution {
            None => "not checked: needs both contact points".into(),
            Some(e) if (-1e-9..=1.0 + 1e-9).contains(&e) => "holds".into(),
            Some(_) => "!VIOLATED".into(),
        },
    ]);
    let bounds: Vec<&String> = r
        .warnings
        .iter()
        .filter(|w| w.contains("sits on its bound"))
        .collect();
    rows.push(vec![
        "unknowns on their bounds".into(),
        format!("{}", bounds.len()),
        if bounds.is_empty() {
            "none: the data decide every unknown".into()
        } else {
            "!the bounds, not the data, decide some unknowns (see the warnings)".into()
        },
    ]);
    rows.push(vec![
        "global minimum (refits over θ)".into(),
        match &profile.lower_minimum {
            Some(p) => format!("χ² = {:.4} at θ = {:.4}", p.chi2, p.theta),
            None => format!("no refit below χ²min = {:.4}", profile.chi2_min),
        },
        if profile.lower_minimum.is_some() {
            "!a refit with θ fixed fits better: the search missed the global minimum".into()
        } else {
            "no lower χ² found on the profile grids".into()
        },
    ]);
    let root_found = r
        .theta
        .intervals
        .iter()
        .find(|i| i.method == CiMethod::Profile && !i.through_infinity);
    if let (Some(i), Some(grid)) = (root_found, profile.intervals.get(1))
        && let (End::At(lo), End::At(hi)) = (grid.lower, grid.upper)
    {
        let width = (i.hi - i.lo).abs().max(1e-12);
        let off = (lo - i.lo).abs().max((hi - i.hi).abs()) / width;
        rows.push(vec![
            "95 % θ interval: grid profile against the root-found profile".into(),
            format!("[{lo:.3}, {hi:.3}] against [{:.3}, {:.3}]", i.lo, i.hi),
            if off <= 0.02 {
                "the two computations agree".into()
            } else {
                format!("!they differ by {:.1} % of the width", 100.0 * off)
            },
        ]);
    }
    if let (Some(sig), false) = (profile.sigma_theta, profile.local.is_empty()) {
        let at = |t: f64| profile.local_delta_at(t);
        if let (Some(lo), Some(hi)) = (at(profile.theta_hat - sig), at(profile.theta_hat + sig)) {
            let worst = (lo - 1.0).abs().max((hi - 1.0).abs());
            rows.push(vec![
                "linearisation: Δχ²(θ̂ ± σ_θ) = 1".into(),
                format!("Δχ² = {lo:.3} and {hi:.3}"),
                if worst <= 0.25 {
                    "linearised σ_θ agrees with the profile".into()
                } else {
                    "!the linearised σ_θ misrepresents the profile: use the profile interval".into()
                },
            ]);
        }
    }
    rows
}
