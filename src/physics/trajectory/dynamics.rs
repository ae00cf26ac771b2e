//! The equations of motion (`docs/trajectory.md`, "Equations of motion",
//! (T5)–(T9)): normal loads, tyre forces, and the derivative of the state.

use std::cell::Cell;

use super::Scalar;
use super::surface::Surface;
use super::tyre::{self, Smoothing, TyreForce};
use super::vehicle::{TrajectoryVehicle, WHEELS};
use super::wheel::WheelState;
use crate::physics::runout::G;

/// Length of the integrated vector: ground-frame `X, Y, ψ, V_X, V_Y, ω`, then
/// the friction, rolling-resistance and grade work (J).
pub(crate) const N: usize = 9;

/// The load transfer (T5) is a fixed point (the loads depend on the tyre
/// forces, which depend on the loads): passes until no load changes by more
/// than this share of the weight, at most [`TRANSFER_MAX_PASSES`].
const TRANSFER_TOLERANCE: f64 = 1e-10;
const TRANSFER_MAX_PASSES: usize = 40;

/// The vehicle on its road: everything the derivative needs but the state.
pub(crate) struct Model<'a, D> {
    pub vehicle: &'a TrajectoryVehicle,
    pub surface: &'a Surface<D>,
    pub eps: Smoothing,
    /// Gravity's in-plane acceleration (m/s², ground frame), (T6).
    g_plane: [f64; 2],
    /// Gravity's component normal to the road plane, `g cos α` (m/s²), (T6).
    g_normal: f64,
    r: [[f64; 2]; WHEELS],
    /// The converged loads of the last evaluation, where the next fixed
    /// point (T5) starts: the loads change little from one stage to the next.
    warm: Cell<Option<[D; WHEELS]>>,
}

impl<'a, D: Scalar> Model<'a, D> {
    pub fn new(vehicle: &'a TrajectoryVehicle, surface: &'a Surface<D>, eps: Smoothing) -> Self {
        // (T6): a plane z = G_X X + G_Y Y, |G| = tan α: in-plane gravity
        // −g sin α along the uphill direction G/|G| = −g G/√(1 + |G|²),
        // normal g cos α = g/√(1 + |G|²).
        let [gx, gy] = surface.grade();
        let k = 1.0 / (1.0 + gx * gx + gy * gy).sqrt();
        Self {
            vehicle,
            surface,
            eps,
            g_plane: [-G * gx * k, -G * gy * k],
            g_normal: G * k,
            r: vehicle.wheel_positions(),
            warm: Cell::new(None),
        }
    }

    /// The static normal loads (N): the weight's normal component split by
    /// the axle distances (T5, first part).
    fn static_loads(&self) -> [D; WHEELS] {
        let w = self.vehicle.mass() * self.g_normal;
        self.vehicle.static_shares().map(|s| D::from(w * s))
    }

    /// The quasi-static loads (N) under body-frame accelerations `ax`, `ay`
    /// (m/s²) from the tyre forces (T5), each held at ≥ 0 (a lifted wheel).
    fn transfer_loads(&self, ax: D, ay: D, h: f64) -> [D; WHEELS] {
        let v = self.vehicle;
        let (m, l, a, b) = (v.mass(), v.wheelbase(), v.a(), v.b());
        let front = (ax * (-h) + self.g_normal * b) * (m / l);
        let rear = (ax * h + self.g_normal * a) * (m / l);
        let lateral = ay * (m * h / v.track());
        let (df, dr) = (lateral * (b / l), lateral * (a / l));
        let f = [
            front * 0.5 - df,
            front * 0.5 + df,
            rear * 0.5 - dr,
            rear * 0.5 + dr,
        ];
        f.map(|x| if x.re() > 0.0 { x } else { D::from(0.0) })
    }

    /// The derivative of `y` with the wheels in `wheels`.
    pub fn derivative(&self, y: &[D; N], wheels: &[WheelState; WHEELS]) -> [D; N] {
        let v = self.vehicle;
        let (psi, vx, vy, w) = (y[2], y[3], y[4], y[5]);
        let (s, c) = psi.sin_cos();
        // Body-frame CG velocity, v_B = R(ψ)ᵀ v_G (docs/conventions.md).
        let u = c * vx + s * vy;
        let vb = -s * vx + c * vy;
        // (T7): contact point velocity v_i = v_B + ω × r_i, and the friction
        // coefficient where the wheel is, X_i = X + R(ψ) r_i (T15).
        let mut cv = [[D::from(0.0); 2]; WHEELS];
        let mut mu = [D::from(0.0); WHEELS];
        for i in 0..WHEELS {
            let [rx, ry] = self.r[i];
            cv[i] = [u - w * ry, vb + w * rx];
            mu[i] = self
                .surface
                .mu_at([y[0] + c * rx - s * ry, y[1] + s * rx + c * ry]);
        }
        let forces = |fz: &[D; WHEELS]| -> [TyreForce<D>; WHEELS] {
            std::array::from_fn(|i| {
                tyre::force(
                    wheels[i],
                    cv[i],
                    fz[i],
                    mu[i],
                    v.cornering_stiffness(),
                    v.rolling_resistance(),
                    self.eps,
                )
            })
        };
        let total = |f: &[TyreForce<D>; WHEELS]| -> [D; 2] {
            let mut t = [D::from(0.0); 2];
            for fi in f {
                t[0] += fi.friction[0] + fi.rolling[0];
                t[1] += fi.friction[1] + fi.rolling[1];
            }
            t
        };
        let mut fz = match (v.cg_height(), self.warm.get()) {
            (Some(_), Some(warm)) => warm,
            _ => self.static_loads(),
        };
        let mut f = forces(&fz);
        if let Some(h) = v.cg_height() {
            let tol = TRANSFER_TOLERANCE * v.mass() * self.g_normal;
            for _ in 0..TRANSFER_MAX_PASSES {
                let [fx, fy] = total(&f);
                let next = self.transfer_loads(fx / v.mass(), fy / v.mass(), h);
                let change = (0..WHEELS)
                    .map(|i| (next[i].re() - fz[i].re()).abs())
                    .fold(0.0, f64::max);
                fz = next;
                f = forces(&fz);
                if change <= tol {
                    break;
                }
            }
            self.warm.set(Some(fz));
        }
        // (T8): resultant and yaw moment M = Σ (r_x F_y − r_y F_x).
        let [fx, fy] = total(&f);
        let mut moment = D::from(0.0);
        let (mut p_fric, mut p_roll) = (D::from(0.0), D::from(0.0));
        for i in 0..WHEELS {
            let [rx, ry] = self.r[i];
            let fi = f[i];
            let (tx, ty) = (
                fi.friction[0] + fi.rolling[0],
                fi.friction[1] + fi.rolling[1],
            );
            moment += ty * rx - tx * ry;
            // (T9): power dissipated at the contact point, −F·v_i ≥ 0.
            p_fric -= fi.friction[0] * cv[i][0] + fi.friction[1] * cv[i][1];
            p_roll -= fi.rolling[0] * cv[i][0] + fi.rolling[1] * cv[i][1];
        }
        // Ground-frame acceleration: R(ψ) F_B / m plus in-plane gravity.
        let m = v.mass();
        let ax = (c * fx - s * fy) / m + self.g_plane[0];
        let ay = (s * fx + c * fy) / m + self.g_plane[1];
        let p_grade = (vx * self.g_plane[0] + vy * self.g_plane[1]) * m;
        [
            vx,
            vy,
            w,
            ax,
            ay,
            moment / v.yaw_inertia(),
            p_fric,
            p_roll,
            p_grade,
        ]
    }
}
