//! Human tables: m/s beside km/h, degrees, kN·s; with [`System::Us`](crate::units::System::Us)
//! (`--units us`) mph, ft, lb, lbf·s and ft·lbf beside them.

use std::fmt::Write;

use crate::estimation::result::{Estimate, Interval, Reconstruction};
use crate::forward::ImpulseSource;
use crate::physics::Collision;
use crate::units::{self, System, kmh};

pub use crate::units::chi2;

fn pm(value: f64, sigma: Option<f64>, prec: usize) -> String {
    match sigma {
        Some(s) => format!("{value:.prec$} ± {s:.prec$}"),
        None => format!("{value:.prec$}"),
    }
}

fn origin(e: &Estimate) -> &'static str {
    match (e.estimated, e.at_bound) {
        (false, _) => "given",
        (true, true) => "AT BOUND",
        (true, false) => "reconstructed",
    }
}

fn open_note(ci: &Interval) -> &'static str {
    match ci.open {
        (true, true) => "; both ends are bounds of the range",
        (true, false) => "; the lower end is the range's bound",
        (false, true) => "; the upper end is the range's bound",
        (false, false) => "",
    }
}

fn ratio(e: &Estimate) -> String {
    // |θ| beyond 10⁶ is S_t at the round-off of S_n: a central impact.
    if e.value.is_finite() && e.value.abs() <= 1e6 {
        pm(e.value, e.sigma, 3)
    } else {
        "∞ (central impact)".into()
    }
}

fn shorten(s: &str) -> String {
    shorten_to(s, 14)
}

fn shorten_to(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        s.chars().take(n - 1).collect::<String>() + "…"
    }
}

/// ` (55.92 mph)`: `x` (SI unit `si`) in US customary units with `prec`
/// decimals under `--units us`; empty otherwise.
fn us(sys: System, x: f64, si: &str, prec: usize) -> String {
    match units::us_customary(x, si) {
        Some((v, name)) if sys.us() => format!(" ({v:.prec$} {name})"),
        _ => String::new(),
    }
}

/// The human report of a reconstruction, metric.
pub fn reconstruction(r: &Reconstruction) -> String {
    reconstruction_in(r, System::Metric)
}

/// The human report of a reconstruction in the units `sys`.
pub fn reconstruction_in(r: &Reconstruction, sys: System) -> String {
    let mut o = String::new();
    let model = match r.ratio {
        Some(ratio) => format!("{}, ratio {ratio}", r.model),
        None => r.model.to_string(),
    };
    let _ = writeln!(o, "precrash reconstruct — {} (model {model})", r.name);
    let _ = writeln!(
        o,
        "Status: {} — {}",
        r.status.name().to_uppercase(),
        r.status_detail
    );
    if !r.status.trustworthy() {
        let _ = writeln!(
            o,
            "The numbers below are NOT a trustworthy answer: see the status."
        );
    }
    let _ = writeln!(o, "\nPre-impact state");
    let mph_head = if sys.us() {
        format!(" {:>18}", "(mph)")
    } else {
        String::new()
    };
    let _ = writeln!(
        o,
        "  {:<16} {:>20} {:>18}{mph_head} {:>18}",
        "vehicle", "speed (m/s)", "(km/h)", "heading (deg)"
    );
    for (i, v) in r.vehicles.iter().enumerate() {
        let s = &v.speed;
        let h = &v.heading;
        if v.fixed {
            let blank = if sys.us() {
                format!(" {:>18}", "")
            } else {
                String::new()
            };
            let _ = writeln!(
                o,
                "  {:<16} {:>20} {:>18}{blank} {:>18}  fixed object (face normal)",
                format!("{} {}", i + 1, v.label),
                "at rest",
                "",
                format!("{:.2}", units::normalize_deg(units::deg(h.value))),
            );
            continue;
        }
        let mph = if sys.us() {
            format!(
                " {:>18}",
                pm(units::mph(s.value), s.sigma.map(units::mph), 2)
            )
        } else {
            String::new()
        };
        let _ = writeln!(
            o,
            "  {:<16} {:>20} {:>18}{mph} {:>18}  speed {}, heading {}",
            format!("{} {}", i + 1, v.label),
            pm(s.value, s.sigma, 3),
            pm(kmh(s.value), s.sigma.map(kmh), 2),
            pm(
                units::normalize_deg(units::deg(h.value)),
                h.sigma.map(units::deg),
                2
            ),
            origin(s),
            origin(h),
        );
    }
    let _ = writeln!(o, "  95 % intervals:");
    for (i, v) in r.vehicles.iter().enumerate() {
        for (what, e, f, unit) in [
            ("speed", &v.speed, 1.0, "m/s"),
            ("heading", &v.heading, units::deg(1.0), "deg"),
        ] {
            if !e.estimated {
                continue;
            }
            match e.ci95() {
                Some(ci) => {
                    let mut line = format!(
                        "    {} {what}: [{:.3}, {:.3}] {unit}",
                        i + 1,
                        ci.lo * f,
                        ci.hi * f
                    );
                    if what == "speed" {
                        line += &format!(" = [{:.2}, {:.2}] km/h", kmh(ci.lo), kmh(ci.hi));
                        if sys.us() {
                            line += &format!(
                                " = [{:.2}, {:.2}] mph",
                                units::mph(ci.lo),
                                units::mph(ci.hi)
                            );
                        }
                    }
                    line += &format!(" ({}{})", ci.method.name(), open_note(ci));
                    let _ = writeln!(o, "{line}");
                }
                None => {
                    let _ = writeln!(o, "    {} {what}: none (not determined)", i + 1);
                }
            }
        }
    }
    if let Some(t) = r.truth_speeds {
        let _ = writeln!(
            o,
            "  truth (from the case): {:.3} and {:.3} m/s; estimate − truth: {:+.3} and {:+.3} m/s",
            t[0],
            t[1],
            r.vehicles[0].speed.value - t[0],
            r.vehicles[1].speed.value - t[1]
        );
    }
    let _ = writeln!(
        o,
        "\nImpulse on vehicle 2 (collision frame, n at {:.2}°)",
        units::normalize_deg(units::deg(r.normal_heading))
    );
    let _ = writeln!(
        o,
        "  S_n {:.3} kN·s   S_t {:.3} kN·s   S_b {:.3} kN·s   |S| {} kN·s{}",
        r.impulse.x / 1e3,
        r.impulse.y / 1e3,
        r.impulse.z / 1e3,
        pm(
            r.magnitude.value / 1e3,
            r.magnitude.sigma.map(|s| s / 1e3),
            3
        ),
        us(sys, r.magnitude.value, "N·s", 0)
    );
    let _ = writeln!(
        o,
        "  θ = S_n/S_t = {}   θ_b = S_b/S_t = {}",
        ratio(&r.theta),
        ratio(&r.theta_b)
    );
    if let Some(ci) = r.theta.ci95() {
        if ci.through_infinity {
            let _ = writeln!(
                o,
                // Through ±∞ the interval runs from `lo` up through ∞ to `hi`.
                "  θ 95 %: θ ≤ {:.3} or θ ≥ {:.3} (through a central impact, θ = ±∞; {})",
                ci.hi,
                ci.lo,
                ci.method.name()
            );
        } else {
            let _ = writeln!(
                o,
                "  θ 95 %: [{:.3}, {:.3}] ({}{})",
                ci.lo,
                ci.hi,
                ci.method.name(),
                open_note(ci)
            );
        }
    }
    let _ = writeln!(
        o,
        "  direction: azimuth φ {} deg, elevation ψ {} deg",
        pm(
            units::deg(r.azimuth.value),
            r.azimuth.sigma.map(units::deg),
            2
        ),
        pm(
            units::deg(r.elevation.value),
            r.elevation.sigma.map(units::deg),
            2
        )
    );
    for v in &r.vehicles {
        if v.fixed {
            let _ = writeln!(o, "  {}: fixed object (immovable, no Δv)", v.label);
            continue;
        }
        let _ = writeln!(
            o,
            "  {}: Δv {:.2} m/s ({:.1} km/h){}, principal direction of force {:.1}°",
            v.label,
            v.delta_v,
            kmh(v.delta_v),
            us(sys, v.delta_v, "m/s", 1),
            v.pdof_deg
        );
    }
    if r.momentum_imbalance > 1e-6 * r.magnitude.value.abs().max(1.0) {
        let [a, b] = [
            &r.vehicles[0].impulse_received,
            &r.vehicles[1].impulse_received,
        ];
        let _ = writeln!(
            o,
            "  impulses received (n, t, b kN·s): {} ({:.3}, {:.3}, {:.3}), {} ({:.3}, {:.3}, {:.3})",
            r.vehicles[0].label,
            a.x / 1e3,
            a.y / 1e3,
            a.z / 1e3,
            r.vehicles[1].label,
            b.x / 1e3,
            b.y / 1e3,
            b.z / 1e3
        );
        let d = a + b;
        let _ = writeln!(
            o,
            "  impulses not equal and opposite: they differ by {:.3} kN·s in n/t (Newton's third law) and {:.3} kN·s in b{}",
            d.x.hypot(d.y) / 1e3,
            d.z.abs() / 1e3,
            if r.ratio == Some("separate") {
                " (taken by the road: vehicle 1 is planar)"
            } else {
                ""
            }
        );
    }
    if let Some(e) = r.energy_dissipated {
        let _ = writeln!(
            o,
            "  kinetic energy dissipated {:.1} kJ{}",
            e / 1e3,
            us(sys, e, "J", 0)
        );
    }
    if let Some(e) = r.restitution {
        let _ = writeln!(o, "  restitution at O implied: {e:.3}");
    }
    for l in &r.lines_of_action {
        let pm = |e: &crate::estimation::result::Estimate| match e.sigma {
            Some(s) => format!("{:.3} ± {:.3}", e.value, s),
            None => format!("{:.3}", e.value),
        };
        let _ = write!(
            o,
            "  line of action on {} (fitted from its rotations): plan view {} m from the CG (left of S positive)",
            l.label,
            pm(&l.plan_offset)
        );
        if let Some(f) = &l.foot {
            let _ = write!(
                o,
                "; 3-D through ({}, {}, {}) m along ({:.3}, {:.3}, {:.3})",
                pm(&f[0]),
                pm(&f[1]),
                pm(&f[2]),
                l.direction_body.x,
                l.direction_body.y,
                l.direction_body.z
            );
        }
        if let Some(region) = &l.region {
            let _ = write!(o, "; {region}");
        }
        if l.plan_offset.at_bound {
            let range = l.plan_offset.ci95().map_or(String::new(), |c| {
                format!(": anywhere in [{:.3}, {:.3}] m", c.lo, c.hi)
            });
            let _ = write!(
                o,
                "; HELD AT THE EDGE of its region (the rotations would put it outside; the region, not the data, places it{range})"
            );
        }
        let _ = writeln!(o);
    }
    if let Some(c) = &r.planar {
        let crit = |x: Option<f64>, f: &dyn Fn(f64) -> String| x.map_or("undefined".into(), f);
        let _ = writeln!(
            o,
            "  planar (Brach) at the impact centre: e = {:.3}, μ = S_t/S_n = {:.4}, μ₀ = {}, μ/μ₀ = {}",
            c.restitution,
            c.impulse_ratio,
            crit(c.critical_ratio, &|x| format!("{x:.4}")),
            crit(c.ratio_of_critical, &|x| format!(
                "{:.1} % of critical",
                100.0 * x
            )),
        );
    }
    if !r.run_outs.is_empty() {
        let _ = writeln!(
            o,
            "\nRun-out to rest, read alone (docs/evidence.md: v = √(2ad), ω = Δψ√(2a/d)) and at the estimate"
        );
        for x in &r.run_outs {
            let _ = writeln!(
                o,
                "  {}: a = {:.3} ± {:.3} m/s²; v' = {:.3} ± {:.3} m/s ({:.2} ± {:.2} km/h){}, fit {:.3} m/s",
                x.label,
                x.deceleration.value,
                x.deceleration.sigma,
                x.speed.value,
                x.speed.sigma,
                units::kmh(x.speed.value),
                units::kmh(x.speed.sigma),
                us(sys, x.speed.value, "m/s", 2),
                x.fitted_speed
            );
            if let Some(w) = x.yaw_rate {
                let _ = writeln!(
                    o,
                    "  {}: yaw rate ω' = {:.3} ± {:.3} rad/s ({:.1} ± {:.1} deg/s){}",
                    x.label,
                    w.value,
                    w.sigma,
                    units::deg(w.value),
                    units::deg(w.sigma),
                    x.fitted_yaw_rate
                        .map_or(String::new(), |f| format!(", fit {f:.3} rad/s"))
                );
            }
        }
    }
    let _ = writeln!(
        o,
        "\nFit: χ² = {}, {} degrees of freedom, {}",
        chi2(r.chi2),
        r.dof,
        r.p_value.map_or("p = n/a".into(), units::p_equals)
    );
    let us_head = if sys.us() {
        format!(" {:>20}", "measured (US)")
    } else {
        String::new()
    };
    let _ = writeln!(
        o,
        "  {:<38} {:>12} {:>12} {:>10} {:<6} {:>9}{us_head}",
        "measurement", "measured", "predicted", "σ", "unit", "residual"
    );
    for x in &r.residuals {
        // Angles in degrees, as people read them; the rest SI.
        let (f, unit) = if x.unit == "rad" {
            (units::deg(1.0), "deg")
        } else {
            (1.0, x.unit)
        };
        let us_col = match units::us_customary(x.measured, x.unit) {
            Some((v, name)) if sys.us() => format!(" {:>20}", format!("{v:.4} {name}")),
            _ => String::new(),
        };
        let _ = writeln!(
            o,
            "  {:<38} {:>12.4} {:>12.4} {:>10.4} {:<6} {:>+8.2}σ{us_col}",
            shorten_to(&x.measurement, 38),
            x.measured * f,
            x.predicted * f,
            x.sigma * f,
            unit,
            x.normalized
        );
    }
    if !r.unused.is_empty() {
        let _ = writeln!(o, "\nNot used ({}):", r.unused.len());
        for u in &r.unused {
            let _ = writeln!(o, "  {:<34} {:>12.4}  {}", u.label, u.value, u.reason);
        }
    }
    let warnings: Vec<&String> = r
        .warnings
        .iter()
        .filter(|w| !w.contains(" is not used: "))
        .collect();
    if !warnings.is_empty() {
        let _ = writeln!(o, "\nWarnings:");
        for w in warnings {
            let _ = writeln!(o, "  - {w}");
        }
    }
    if let Some(mc) = &r.monte_carlo {
        let _ = writeln!(
            o,
            "\nMonte Carlo: {} samples (seed {}), {} failed refits excluded{}",
            mc.n,
            mc.seed,
            mc.failed,
            mc.speed_correlation.map_or(String::new(), |c| format!(
                "; correlation of the two speeds {c:+.3}"
            ))
        );
    }
    if !r.nuisance.is_empty() || !r.pins.is_empty() {
        let _ = writeln!(
            o,
            "\nIdentifiability (singular-value ratio {:.1e}):",
            r.singular_ratio
        );
        for n in &r.nuisance {
            let _ = writeln!(o, "  nuisance (speeds and headings unaffected): {n}");
        }
        if !r.pins.is_empty() {
            let _ = writeln!(
                o,
                "  one more measurement would pin it: {}",
                r.pins.join("; or ")
            );
        }
    }
    if let Some(t) = &r.sensitivity {
        let _ = writeln!(
            o,
            "\nSensitivity: elasticity (% change of the estimate per % change of the input)"
        );
        let mut header = format!("  {:<44}", "input");
        for e in &t.estimates {
            header += &format!(" {:>14}", shorten(e));
        }
        let _ = writeln!(o, "{header}");
        for row in &t.rows {
            let mut line = format!("  {:<44}", shorten_to(&row.label, 44));
            for e in &row.elasticities {
                line += &match e {
                    Some(x) => format!(" {x:>14.4}"),
                    None => format!(" {:>14}", "–"),
                };
            }
            let _ = writeln!(o, "{line}");
        }
    }
    let c = &r.counters;
    let _ = writeln!(
        o,
        "\nSolver: {} evaluations, {} bounded QP solves, {} local runs, {} iterations",
        c.evaluations, c.qp_solves, c.local_runs, c.iterations
    );
    o
}

/// The human report of a forward collision, metric.
pub fn forward(name: &str, collision: &Collision, source: ImpulseSource) -> String {
    forward_in(name, collision, source, System::Metric)
}

/// The human report of a forward collision in the units `sys`.
pub fn forward_in(name: &str, collision: &Collision, source: ImpulseSource, sys: System) -> String {
    let mut o = String::new();
    let s = collision.impulse;
    let model = if source == ImpulseSource::PlanarLaw {
        "planar"
    } else {
        "rigid3d"
    };
    let _ = writeln!(o, "precrash forward — {name} (model {model})");
    let how = match source {
        ImpulseSource::Vector => "given as a vector",
        ImpulseSource::Ratios => "from θ, θ_b and |S|",
        ImpulseSource::ImpactLaw => "from the impact law (restitution at O, θ, θ_b)",
        ImpulseSource::PlanarLaw => {
            "from Brach's planar law (restitution and μ/μ₀ at the impact centre)"
        }
    };
    let _ = writeln!(
        o,
        "Impulse on vehicle 2 ({how}), n at {:.2}°:",
        units::normalize_deg(units::deg(collision.frame.normal_heading()))
    );
    let _ = writeln!(
        o,
        "  S_n {:.3} kN·s   S_t {:.3} kN·s   S_b {:.3} kN·s   |S| {:.3} kN·s{}",
        s.ntb.x / 1e3,
        s.ntb.y / 1e3,
        s.ntb.z / 1e3,
        s.magnitude() / 1e3,
        us(sys, s.magnitude(), "N·s", 0)
    );
    // θ_b = S_b/S_t is undefined where S_t = 0 (a central push).
    let theta_b = if s.ntb.y == 0.0 && s.ntb.z == 0.0 {
        "undefined (S_t = S_b = 0)".to_string()
    } else {
        format!("{:.4}", s.theta_b())
    };
    let _ = writeln!(o, "  θ = {:.4}   θ_b = {theta_b}", s.theta());
    for (i, out) in collision.outcomes().iter().enumerate() {
        let b = &collision.before[i];
        if collision.bodies[i].fixed {
            let _ = writeln!(
                o,
                "\nVehicle {} — fixed object (immovable), face normal heading {:.2}°",
                i + 1,
                units::normalize_deg(units::deg(b.heading))
            );
            continue;
        }
        let v = out.after.velocity_body();
        let _ = writeln!(
            o,
            "\nVehicle {} — before: {:.3} m/s ({:.2} km/h){}, heading {:.2}°",
            i + 1,
            b.velocity.norm(),
            kmh(b.velocity.norm()),
            us(sys, b.velocity.norm(), "m/s", 2),
            units::normalize_deg(units::deg(b.heading))
        );
        let _ = writeln!(
            o,
            "  after, body frame: vx {:.3}  vy {:.3}  vz {:.3} m/s",
            v.x, v.y, v.z
        );
        if sys.us() {
            let _ = writeln!(
                o,
                "  after, body frame: vx {:.3}  vy {:.3}  vz {:.3} mph",
                units::mph(v.x),
                units::mph(v.y),
                units::mph(v.z)
            );
        }
        match out.after.angular_velocity {
            Some(w) => {
                let _ = writeln!(
                    o,
                    "  after, rates: roll {:.3}  pitch {:.3}  yaw {:.3} rad/s",
                    w.x, w.y, w.z
                );
            }
            None => {
                let _ = writeln!(o, "  after, rates: unknown (no contact point)");
            }
        }
        let _ = writeln!(
            o,
            "  Δv {:.3} m/s ({:.2} km/h){}, principal direction of force {:.1}°",
            out.delta_v,
            kmh(out.delta_v),
            us(sys, out.delta_v, "m/s", 2),
            out.pdof_deg
        );
    }
    let (p0, p1) = collision.momentum();
    let fixed = collision.bodies.iter().any(|b| b.fixed);
    let _ = writeln!(
        o,
        "\nMomentum before {:.1} {:.1} {:.1}, after {:.1} {:.1} {:.1} N·s{}",
        p0.x,
        p0.y,
        p0.z,
        p1.x,
        p1.y,
        p1.z,
        if fixed {
            " (not conserved: the fixed object takes the impulse)"
        } else {
            ""
        }
    );
    if fixed {
        for i in 0..2 {
            if let Some((h0, h1)) = collision.angular_momentum_about_contact(i) {
                let _ = writeln!(
                    o,
                    "Angular momentum of vehicle {} about O before {:.1} {:.1} {:.1}, after {:.1} {:.1} {:.1} kg·m²/s (conserved: the impulse acts at O)",
                    i + 1,
                    h0.x,
                    h0.y,
                    h0.z,
                    h1.x,
                    h1.y,
                    h1.z
                );
            }
        }
    }
    if let Some(e) = collision.energy_dissipated() {
        let _ = writeln!(
            o,
            "Kinetic energy dissipated {:.2} kJ{}",
            e / 1e3,
            us(sys, e, "J", 0)
        );
    }
    if let Some(e) = collision.restitution() {
        let _ = writeln!(o, "Restitution at O {e:.4}");
    }
    o
}

#[cfg(test)]
mod tests {
    use super::chi2;

    #[test]
    fn chi2_has_sensible_digits_at_any_size() {
        assert_eq!(chi2(12.34567), "12.346");
        assert_eq!(chi2(0.0), "0.000");
        assert_eq!(chi2(999_999.0), "999999.000");
        assert_eq!(chi2(1.0e300), "1.00e300");
        assert_eq!(chi2(1.677851141081192e-27), "1.68e-27");
        assert_eq!(chi2(f64::INFINITY), "∞");
        assert_eq!(chi2(f64::NAN), "undefined");
    }
}
