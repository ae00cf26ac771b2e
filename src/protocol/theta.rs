//! Per run: the impulse ratios θ = S_n/S_t and θ_b = S_b/S_t (seed eq. 13),
//! the direction angles φ, ψ and Brach's ratio μ = S_t/S_n, restitution at O,
//! principal directions of force and energy dissipated, each with a
//! linearised σ (`docs/fit-theta.md`, "Per run").
//!
//! All σ are first-order propagations of the velocity σ: through `cov Ŝ` for
//! the functions of the impulse (gradients below, from `docs/conventions.md`:
//! φ = atan2(S_t, S_n), ψ = atan2(S_b, √(S_n² + S_t²))), and through the
//! measured components directly for restitution and energy, which are linear
//! or quadratic in them.

use super::Run;
use super::momentum::{self, ImpulseEstimate};
use crate::case::VelocityFrame;
use crate::physics::{Collision, Impulse, Motion, energy, frame, restitution};
use crate::stats::chi2_p_value;
use crate::value::Measured;
use nalgebra::{Matrix3, Vector3};

/// A value with σ² = gᵀ C g, the first-order propagation of `cov` through
/// the gradient `g`; σ not determined ([`Measured::undetermined`]) where
/// gᵀ C g is not a finite number ≥ 0.
pub fn propagated(value: f64, g: &Vector3<f64>, cov: &Matrix3<f64>) -> Measured {
    let var = g.dot(&(cov * g));
    if var.is_finite() && var >= 0.0 {
        Measured::new(value, var.sqrt())
    } else {
        Measured::undetermined(value)
    }
}

/// Kinetic energy of the run (J).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct EnergyBalance {
    /// Before the impact (known exactly).
    pub before: f64,
    /// After the impact from the measured components, with σ.
    pub after: Measured,
    /// Whether every velocity and angular velocity component is measured;
    /// otherwise `after` counts the measured ones only (a lower bound).
    pub complete: bool,
}

impl EnergyBalance {
    /// Energy dissipated, before − after (J); an upper bound where incomplete.
    pub fn dissipated(&self) -> Measured {
        Measured::new(self.before - self.after.value, self.after.sigma)
    }
}

/// Everything one run gives.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RunFit {
    /// The run's name.
    pub name: String,
    /// The impulse (Ŝ, its covariance, the momentum χ²).
    pub impulse: ImpulseEstimate,
    /// |Ŝ| (N·s).
    pub magnitude: Measured,
    /// θ = S_n/S_t (±∞ for a central impact).
    pub theta: Measured,
    /// θ_b = S_b/S_t; `None` where no vertical velocity is measured.
    pub theta_b: Option<Measured>,
    /// φ = atan2(S_t, S_n) (rad).
    pub azimuth: Measured,
    /// ψ = atan2(S_b, √(S_n² + S_t²)) (rad); `None` without a vertical.
    pub elevation: Option<Measured>,
    /// cov(φ, ψ) (rad²), where ψ is determined.
    pub angle_cov: Option<f64>,
    /// Brach's μ = S_t/S_n.
    pub mu: Measured,
    /// P(χ² > observed) of the momentum balance.
    pub momentum_p_value: Option<f64>,
    /// Restitution at O implied by the measured velocities, where both contact
    /// points and all angular velocities are known.
    pub restitution: Option<Measured>,
    /// Principal direction of force on each vehicle (degrees, body frame).
    pub pdof_deg: [f64; 2],
    /// Kinetic energy before and after.
    pub energy: EnergyBalance,
    /// The true θ, θ_b where the run records its true impulse.
    pub truth: Option<(f64, f64)>,
    /// Remarks (tensile impulse, momentum not balanced, …).
    pub warnings: Vec<String>,
}

/// Gradients of the impulse functions with respect to (S_n, S_t, S_b).
mod grad {
    use nalgebra::Vector3;

    /// ∇θ, θ = n/t.
    pub fn theta(s: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(1.0 / s.y, -s.x / (s.y * s.y), 0.0)
    }
    /// ∇θ_b, θ_b = b/t.
    pub fn theta_b(s: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(0.0, -s.z / (s.y * s.y), 1.0 / s.y)
    }
    /// ∇φ, φ = atan2(t, n).
    pub fn azimuth(s: &Vector3<f64>) -> Vector3<f64> {
        let h2 = s.x * s.x + s.y * s.y;
        Vector3::new(-s.y / h2, s.x / h2, 0.0)
    }
    /// ∇ψ, ψ = atan2(b, h), h = √(n² + t²).
    pub fn elevation(s: &Vector3<f64>) -> Vector3<f64> {
        let h = s.x.hypot(s.y);
        let n2 = s.norm_squared();
        Vector3::new(-s.z * s.x / (h * n2), -s.z * s.y / (h * n2), h / n2)
    }
    /// ∇μ, μ = t/n.
    pub fn mu(s: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(-s.y / (s.x * s.x), 1.0 / s.x, 0.0)
    }
    /// ∇|S|.
    pub fn magnitude(s: &Vector3<f64>) -> Vector3<f64> {
        s / s.norm()
    }
}

pub use grad::azimuth as grad_azimuth;

/// The restitution at O from the measured velocities, `e = −w'/w`
/// (`docs/conventions.md`, "Restitution at O"). `w'` is linear in the
/// measured components, `w' = Σ g_k y_k + const`, so `σ_e = √(Σ (g_k σ_k)²)/|w|`:
/// a velocity component along the vehicle's axis k contributes
/// `g = s_i (Rᵀ n)_k` (body frame) or `s_i n_k` (ground frame), and an angular
/// velocity component `g = s_i (r × Rᵀ n)_k`, since `(R(ω × r))·n = ω·(r × Rᵀ n)`.
///
/// A fixed object's point O is at rest (`docs/conventions.md`, "Fixed
/// objects"): it needs no contact point and adds no variance, so the moving
/// vehicle's contact point and angular velocities are enough. In a planar
/// protocol (`Run::planar`) the yaw rates are enough: it is Brach's e at the
/// impact centre (`docs/planar.md`, (P9)).
pub fn restitution_at_contact(run: &Run) -> Option<Measured> {
    let bodies = run.bodies();
    // Planar protocols: Brach's e at the impact centre from the plan view,
    // the yaw rate alone (the contact heights are 0, `Run::planar`).
    let rotation_known = |v: &super::RunVehicle| {
        if run.planar {
            v.after.angular_velocity[2].is_some()
        } else {
            v.after.has_full_rotation()
        }
    };
    if !run
        .vehicles
        .iter()
        .all(|v| v.body.fixed || (v.body.contact.is_some() && rotation_known(v)))
    {
        return None;
    }
    let f = run.frame();
    let before = [run.vehicles[0].before, run.vehicles[1].before];
    let after = [
        run.vehicles[0].motion_after(),
        run.vehicles[1].motion_after(),
    ];
    let w = restitution::closing_normal_velocity(&bodies, &before, &f)?;
    let w_after = restitution::closing_normal_velocity(&bodies, &after, &f)?;
    let n = f.n();
    let mut var = 0.0;
    for (i, v) in run.vehicles.iter().enumerate() {
        if v.body.fixed {
            continue;
        }
        let s = if i == 0 { -1.0 } else { 1.0 };
        let n_body = frame::to_body(v.before.heading, &n);
        let gv = match v.after.frame {
            VelocityFrame::Body => n_body,
            VelocityFrame::Ground => n,
        };
        let gw = v.body.contact?.cross(&n_body);
        for k in 0..3 {
            if let Some(m) = v.after.velocity[k] {
                var += (s * gv[k] * m.sigma).powi(2);
            }
            if let Some(m) = v.after.angular_velocity[k] {
                var += (s * gw[k] * m.sigma).powi(2);
            }
        }
    }
    Some(Measured::new(-w_after / w, var.sqrt() / w.abs()))
}

/// Kinetic energy before and after (`physics::energy`), the σ of the
/// after-energy from `∂T'/∂v'_k = m v'_k` (a rotation of the frame keeps |v|)
/// and `∂T'/∂ω'_k = J_k ω'_k`. A fixed object has no kinetic energy before
/// or after and nothing to measure: it adds nothing.
pub fn energy_balance(run: &Run) -> EnergyBalance {
    let mut before = 0.0;
    let mut after = 0.0;
    let mut var = 0.0;
    let mut complete = true;
    for v in run.vehicles.iter().filter(|v| !v.body.fixed) {
        // A run's motions always carry ω (missing components as 0).
        let t = |m: &Motion| {
            energy::translational(&v.body, m) + energy::rotational(&v.body, m).unwrap_or(0.0)
        };
        before += t(&v.before);
        after += t(&v.motion_after());
        for k in 0..3 {
            // A planar protocol's state is whole without the vertical
            // velocity, roll and pitch: the model has none (`Run::planar`).
            match v.after.velocity[k] {
                Some(m) => var += (v.body.mass * m.value * m.sigma).powi(2),
                None => complete &= run.planar && k == 2,
            }
            match v.after.angular_velocity[k] {
                Some(m) => var += (v.body.inertia[k] * m.value * m.sigma).powi(2),
                None => complete &= run.planar && k < 2,
            }
        }
    }
    EnergyBalance {
        before,
        after: Measured::new(after, var.sqrt()),
        complete,
    }
}

/// Principal direction of force on each vehicle for the impulse Ŝ, by the
/// formula of `physics::rigid3d` (`docs/conventions.md`, "PDOF").
fn pdof(run: &Run, est: &ImpulseEstimate) -> [f64; 2] {
    let collision = Collision {
        bodies: run.bodies(),
        before: [run.vehicles[0].before, run.vehicles[1].before],
        frame: est.frame,
        impulse: Impulse { ntb: est.ntb },
    };
    let o = collision.outcomes();
    [o[0].pdof_deg, o[1].pdof_deg]
}

/// The fit of one run.
pub fn fit(run: &Run) -> RunFit {
    let mut est = momentum::estimate(run);
    // A heading fitted from the horizontal balance has used one of its degrees of freedom.
    est.dof = est.dof.saturating_sub(run.fitted.len());
    let s = est.ntb;
    let c = &est.cov_ntb;
    let imp = Impulse { ntb: s };
    let mut warnings = Vec::new();
    let p = chi2_p_value(est.chi2, est.dof);
    if p.is_some_and(|p| p < 1e-3) {
        warnings.push(format!(
            "the momentum changes of the two vehicles disagree (χ² {:.1} on {} dof, p = {:.1e}): check the protocol with `precrash validate`",
            est.chi2,
            est.dof,
            p.unwrap_or(0.0)
        ));
    }
    if s.x < 0.0 {
        warnings.push(format!(
            "the impulse is tensile (S_n = {:.0} N·s < 0): the vehicles pull on each other",
            s.x
        ));
    }
    if !est.vertical {
        warnings.push("no vertical velocity measured: θ_b and ψ are not determined".into());
    }
    let theta_b = est
        .vertical
        .then(|| propagated(imp.theta_b(), &grad::theta_b(&s), c));
    let elevation = est
        .vertical
        .then(|| propagated(imp.elevation(), &grad::elevation(&s), c));
    let angle_cov = est
        .vertical
        .then(|| grad::azimuth(&s).dot(&(c * grad::elevation(&s))));
    RunFit {
        name: run.name.clone(),
        magnitude: propagated(imp.magnitude(), &grad::magnitude(&s), c),
        theta: propagated(imp.theta(), &grad::theta(&s), c),
        theta_b,
        azimuth: propagated(imp.azimuth(), &grad::azimuth(&s), c),
        elevation,
        angle_cov,
        mu: propagated(s.y / s.x, &grad::mu(&s), c),
        momentum_p_value: p,
        restitution: restitution_at_contact(run),
        pdof_deg: pdof(run, &est),
        energy: energy_balance(run),
        truth: run.truth,
        warnings,
        impulse: est,
    }
}
