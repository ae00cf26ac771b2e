//! The χ² profile over θ section: local and global charts, refit tables.

use crate::estimation::result::Status;
use crate::report::charts;
use crate::report::profile::{Profile, ProfilePoint};

use super::doc::Doc;
use super::format::{interval_text, num};

pub(super) fn profile_rows(points: &[ProfilePoint]) -> Vec<Vec<String>> {
    points
        .iter()
        .map(|p| {
            vec![
                if p.theta.is_finite() {
                    format!("#{}", num(p.theta, 4))
                } else {
                    "#∞".into()
                },
                format!("#{}", num(p.azimuth.to_degrees(), 4)),
                format!("#{:.4}", p.chi2),
                format!("#{}", num(p.delta_chi2, 4)),
                format!("#{:.3}", p.speeds[0]),
                format!("#{:.3}", p.speeds[1]),
                match &p.excluded {
                    Some(why) => format!("!excluded: {why}"),
                    None if p.status == Status::IterationLimit => {
                        "!iteration limit: value uncertain".into()
                    }
                    None => p.status.name().into(),
                },
            ]
        })
        .collect()
}

pub(super) fn profile_section(d: &mut Doc, p: &Profile) {
    d.h2("profile", "χ² profile over θ");
    d.p(
        "",
        "Each point is a refit with the impulse azimuth fixed at φ = atan(1/θ) and every other unknown free: χ²(θ) is the best fit the data allow with that impulse ratio. Δχ² = χ²(θ) − χ²min ≤ 1 is a 68.3 % and ≤ 3.84 a 95 % profile-likelihood interval for θ (Wilks' theorem, one parameter); it needs no linearisation, which the dashed parabola of the linearised σ_θ is checked against.",
    );
    match charts::local_profile(p) {
        Some(svg) => {
            let intervals: Vec<String> = p
                .intervals
                .iter()
                .map(|i| format!("{:.1} %: θ in {}", 100.0 * i.coverage, interval_text(i)))
                .collect();
            d.figure(
                svg,
                &format!(
                    "Local profile over θ̂ ± {} σ_θ (θ̂ = {:.4}, linearised σ_θ = {:.4}), {} refits. Profile intervals: {}.",
                    p.settings.local_half_width_sigma,
                    p.theta_hat,
                    p.sigma_theta.unwrap_or(f64::NAN),
                    p.local.len(),
                    intervals.join("; ")
                ),
            );
        }
        None => d.absent(&format!(
            "No local profile: {}",
            p.local_note.as_deref().unwrap_or("no grid")
        )),
    }
    if let Some(svg) = charts::global_profile(p) {
        d.figure(
            svg,
            &format!(
                "Global profile over the whole range of the impulse azimuth, φ from −90° to 90° in steps of {}° ({} refits; θ = cot φ, so φ near 0 is a nearly central impact and ±90° a purely tangential one). The vertical line is the answer; a second valley below the dashed level would be a second answer the data cannot rule out.",
                p.settings.global_step_deg,
                p.global.len()
            ),
        );
    }
    if let Some(low) = &p.lower_minimum {
        d.p(
            "error",
            &format!(
                "A refit with θ = {:.4} gives χ² = {:.4}, below the reconstruction's χ²min = {:.4}: the search did not find the global minimum, and the results above are not the best fit.",
                low.theta, low.chi2, p.chi2_min
            ),
        );
    }
    d.p(
        "note",
        "Refit status: the status of the fit with θ fixed; “model rejected” there means the data reject that θ, “not identifiable” that some other unknown is then left undetermined.",
    );
    let head = [
        "#θ",
        "#φ (deg)",
        "#χ²",
        "#Δχ²",
        "#speed 1 (m/s)",
        "#speed 2 (m/s)",
        "refit status",
    ];
    if !p.local.is_empty() {
        d.h3("Local profile: the refits");
        d.table("profile-local", &head, &profile_rows(&p.local));
    }
    d.h3("Global profile: the refits");
    d.table("profile-global", &head, &profile_rows(&p.global));
}
