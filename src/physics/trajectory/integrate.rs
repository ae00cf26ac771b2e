//! The fixed-step integrator and the stop (`docs/trajectory.md`,
//! "Integration", (T10)–(T14)): classical RK4 generic over the scalar, steps
//! cut at the wheels' switch times, and the stop located inside its step so
//! that the rest pose is a smooth function of the inputs.

use num_dual::Dual64;

use super::dynamics::{Model, N};
use super::surface::Surface;
use super::tyre::Smoothing;
use super::vehicle::{TrajectoryVehicle, WHEELS};
use super::wheel::{WheelSchedule, WheelState};
use super::{Scalar, TrajectoryError, finite, positive};

/// Integration settings. The defaults are those the errors in
/// `docs/trajectory.md` ("Step and error") were measured with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// RK4 step (s); default 5 ms.
    pub step: f64,
    /// The motion is cut here if it has not stopped (s); default 120 s (a
    /// free-rolling car at c_rr = 0.015 takes 68 s from 10 m/s).
    pub max_time: f64,
    /// Stop speed `v_s` (m/s) of the stop criterion (T12); default 0.1 m/s.
    pub stop_speed: f64,
    /// Smoothing speed `ε` of the sliding direction and rolling sign (T1),
    /// (T3) (m/s); default 0.05 m/s.
    pub slide_smoothing: f64,
    /// Smoothing speed `v_α` of the slip angle (T2) (m/s); default 1 m/s.
    pub slip_smoothing: f64,
    /// A path sample every this many steps; default 10 (every 50 ms).
    pub sample_every: usize,
    /// Keep the pose after every step in the scalar of the run
    /// ([`Trajectory::states`]): what a tyre mark's offset and its
    /// derivatives are taken from (`docs/trajectory.md`, "Tyre marks");
    /// default off.
    pub keep_states: bool,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            step: 0.005,
            max_time: 120.0,
            stop_speed: 0.1,
            slide_smoothing: 0.05,
            slip_smoothing: 1.0,
            sample_every: 10,
            keep_states: false,
        }
    }
}

impl Options {
    fn validate(&self) -> Result<(), TrajectoryError> {
        positive("step", self.step)?;
        positive("max_time", self.max_time)?;
        positive("stop_speed", self.stop_speed)?;
        positive("slide_smoothing", self.slide_smoothing)?;
        positive("slip_smoothing", self.slip_smoothing)?;
        if self.sample_every == 0 {
            return Err(TrajectoryError::NotPositive {
                what: "sample_every",
                value: 0.0,
            });
        }
        let steps = self.max_time / self.step;
        if steps > 1e7 {
            return Err(TrajectoryError::TooManySteps(steps));
        }
        Ok(())
    }
}

/// The planar state of a vehicle: CG position `x`, `y` (m) and velocity `vx`,
/// `vy` (m/s) in the ground frame, heading (rad, not wrapped) and yaw rate
/// (rad/s, counter-clockwise positive).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarState<D = f64> {
    /// CG `X` (m).
    pub x: D,
    /// CG `Y` (m).
    pub y: D,
    /// Heading ψ (rad), counter-clockwise from `+X`.
    pub heading: D,
    /// CG velocity along `X` (m/s).
    pub vx: D,
    /// CG velocity along `Y` (m/s).
    pub vy: D,
    /// Yaw rate ω (rad/s).
    pub yaw_rate: D,
}

/// Where a vehicle is: CG `x`, `y` (m, ground frame) and heading (rad). The
/// heading is not wrapped: it carries the turns made on the way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose<D = f64> {
    /// CG `X` (m).
    pub x: D,
    /// CG `Y` (m).
    pub y: D,
    /// Heading (rad), the integrated value (not wrapped).
    pub heading: D,
}

/// One point of the simulated path (real parts), for drawing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathSample {
    /// Time since separation (s).
    pub t: f64,
    /// CG `X` (m).
    pub x: f64,
    /// CG `Y` (m).
    pub y: f64,
    /// Heading (rad, not wrapped).
    pub heading: f64,
}

/// Work done on the vehicle's way to rest (J), (T9).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Work<D = f64> {
    /// Dissipated by the friction-limited tyre forces: sliding, braking and
    /// cornering slip (≥ 0).
    pub friction: D,
    /// Dissipated by rolling resistance (≥ 0).
    pub rolling: D,
    /// Done by gravity along the grade (negative uphill).
    pub grade: D,
}

/// The simulated motion from separation to rest.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory<D = f64> {
    /// The rest pose (or the pose at `max_time` if the vehicle had not stopped).
    pub rest: Pose<D>,
    /// Time from separation to rest (s).
    pub time: D,
    /// Whether the stop criterion (T12) was met before `max_time`.
    pub stopped: bool,
    /// The path, sampled every [`Options::sample_every`] steps, from the
    /// separation to the rest pose.
    pub path: Vec<PathSample>,
    /// Work done on the way: `½ m v₀² + ½ I ω₀² + grade = friction + rolling`
    /// at rest (T9).
    pub work: Work<D>,
    /// With [`Options::keep_states`]: the pose at separation, after every
    /// step and at rest (the last one is [`Trajectory::rest`]), in the
    /// scalar of the run, so that their derivatives are carried; empty
    /// otherwise.
    pub states: Vec<Pose<D>>,
}

/// Simulate the motion of `vehicle` on `surface` from the separation state
/// `start` to rest, each wheel following its schedule (front left, front
/// right, rear left, rear right). Generic over the scalar: `f64`, or a
/// `num-dual` number seeded in `start` or in the friction coefficients for
/// exact derivatives of the rest pose, time and work.
pub fn simulate<D: Scalar>(
    vehicle: &TrajectoryVehicle,
    wheels: &[WheelSchedule; WHEELS],
    surface: &Surface<D>,
    start: &PlanarState<D>,
    options: &Options,
) -> Result<Trajectory<D>, TrajectoryError> {
    options.validate()?;
    for (what, v) in [
        ("initial x", start.x),
        ("initial y", start.y),
        ("initial heading", start.heading),
        ("initial vx", start.vx),
        ("initial vy", start.vy),
        ("initial yaw rate", start.yaw_rate),
    ] {
        finite(what, v.re())?;
    }
    let eps = Smoothing {
        slide: options.slide_smoothing,
        slip: options.slip_smoothing,
    };
    let model = Model::new(vehicle, surface, eps);
    let real_surface = surface.real();
    let model_re = Model::new(vehicle, &real_surface, eps);
    let lifted: Surface<Dual64> = real_surface.lift();
    let model_dual = Model::new(vehicle, &lifted, eps);
    let stop = Stop {
        half_wheelbase: 0.5 * vehicle.wheelbase(),
        speed: options.stop_speed,
    };

    let zero = D::from(0.0);
    let mut y: [D; N] = [
        start.x,
        start.y,
        start.heading,
        start.vx,
        start.vy,
        start.yaw_rate,
        zero,
        zero,
        zero,
    ];
    let mut path = vec![sample(0.0, &y)];
    let pose = |y: &[D; N]| Pose {
        x: y[0],
        y: y[1],
        heading: y[2],
    };
    let mut states = Vec::new();
    if options.keep_states {
        states.push(pose(&y));
    }
    let finish = |y: &[D; N],
                  time: D,
                  stopped: bool,
                  mut path: Vec<PathSample>,
                  mut states: Vec<Pose<D>>| {
        path.push(PathSample {
            t: time.re(),
            x: y[0].re(),
            y: y[1].re(),
            heading: y[2].re(),
        });
        if options.keep_states {
            states.push(pose(y));
        }
        Trajectory {
            rest: Pose {
                x: y[0],
                y: y[1],
                heading: y[2],
            },
            time,
            stopped,
            path,
            work: Work {
                friction: y[6],
                rolling: y[7],
                grade: y[8],
            },
            states,
        }
    };
    if !stop.q2(&y).re().is_finite() {
        // |V|² or (ω L/2)² overflows: no force law is meaningful there.
        return Err(TrajectoryError::NotFinite("initial speed squared"));
    }
    if stop.g(&y).re() <= 0.0 {
        // (T12): already below the stop speed at separation: at rest there.
        return Ok(finish(&y, zero, true, path, states));
    }

    let mut switches: Vec<f64> = wheels
        .iter()
        .flat_map(|s| s.switches())
        .filter(|&t| t > 0.0 && t < options.max_time)
        .collect();
    switches.sort_by(f64::total_cmp);
    switches.dedup();
    let mut next_switch = switches.into_iter().peekable();

    let mut t = 0.0_f64;
    let mut n = 0_usize;
    while t < options.max_time {
        let now: [WheelState; WHEELS] = std::array::from_fn(|i| wheels[i].at(t));
        while next_switch.peek().is_some_and(|&s| s <= t) {
            next_switch.next();
        }
        // (T11): a step ends at a switch time, so no step straddles one.
        let mut t1 = (t + options.step).min(options.max_time);
        if let Some(&s) = next_switch.peek() {
            t1 = t1.min(s);
        }
        let h = t1 - t;
        let y1 = rk4(&model, &y, D::from(h), &now);
        if stop.g(&y1).re() <= 0.0 {
            let y_re = y.map(|v| v.re());
            let theta = stop.locate(&model_re, &model_dual, &y_re, h, &now);
            // (T13): one Newton step in D at the located θ carries the
            // derivative of the stop time, dθ = −(∂g/∂p)/(∂g/∂θ).
            let at = rk4(&model, &y, D::from(theta * h), &now);
            let slope = stop.slope(&model_dual, &y_re, theta, h, &now);
            let theta_d = D::from(theta) - stop.g(&at) / slope;
            let ys = rk4(&model, &y, theta_d * h, &now);
            // (T14): the last v_s at the deceleration of the stop instant.
            let f = model.derivative(&ys, &now);
            let q2 = stop.q2(&ys);
            let q_dq = ys[3] * f[3] + ys[4] * f[4] + ys[5] * f[5] * stop.half_wheelbase.powi(2);
            let tail = if q_dq.re() < 0.0 { -q2 / q_dq } else { zero };
            let mut rest = ys;
            for k in [0, 1, 2] {
                rest[k] = ys[k] + ys[k + 3] * tail * 0.5;
            }
            for k in 6..N {
                rest[k] = ys[k] + f[k] * tail * 0.5;
            }
            return Ok(finish(&rest, theta_d * h + t + tail, true, path, states));
        }
        if y1.iter().any(|v| !v.re().is_finite()) {
            return Err(TrajectoryError::Diverged(t1));
        }
        y = y1;
        t = t1;
        n += 1;
        if options.keep_states {
            states.push(pose(&y));
        }
        if n.is_multiple_of(options.sample_every) {
            path.push(sample(t, &y));
        }
    }
    // The last step's pose is already kept: the end is pushed again by
    // `finish`, a zero-length last segment of the wheels' paths.
    Ok(finish(&y, D::from(t), false, path, states))
}

fn sample<D: Scalar>(t: f64, y: &[D; N]) -> PathSample {
    PathSample {
        t,
        x: y[0].re(),
        y: y[1].re(),
        heading: y[2].re(),
    }
}

/// One classical Runge–Kutta step of size `h` (T10).
fn rk4<D: Scalar>(model: &Model<'_, D>, y: &[D; N], h: D, wheels: &[WheelState; WHEELS]) -> [D; N] {
    let along = |k: &[D; N], f: D| -> [D; N] { std::array::from_fn(|i| y[i] + k[i] * f) };
    let half = h * 0.5;
    let k1 = model.derivative(y, wheels);
    let k2 = model.derivative(&along(&k1, half), wheels);
    let k3 = model.derivative(&along(&k2, half), wheels);
    let k4 = model.derivative(&along(&k3, h), wheels);
    std::array::from_fn(|i| y[i] + (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * (h / 6.0))
}

/// The stop criterion (T12): `g = |v|² + (ω L/2)² − v_s² ≤ 0`.
struct Stop {
    half_wheelbase: f64,
    speed: f64,
}

impl Stop {
    fn q2<D: Scalar>(&self, y: &[D; N]) -> D {
        let lw = y[5] * self.half_wheelbase;
        y[3] * y[3] + y[4] * y[4] + lw * lw
    }

    fn g<D: Scalar>(&self, y: &[D; N]) -> D {
        self.q2(y) - self.speed * self.speed
    }

    /// The fraction θ ∈ (0, 1] of the step `h` from `y` at which `g = 0`:
    /// Newton steps on the exact slope of the RK4 map, kept inside the
    /// bracket (bisection when a step leaves it).
    fn locate(
        &self,
        model: &Model<'_, f64>,
        dual: &Model<'_, Dual64>,
        y: &[f64; N],
        h: f64,
        wheels: &[WheelState; WHEELS],
    ) -> f64 {
        let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
        let mut theta = {
            let g0 = self.g(y);
            let g1 = self.g(&rk4(model, y, h, wheels));
            (g0 / (g0 - g1)).clamp(0.0, 1.0)
        };
        for _ in 0..60 {
            let gy = rk4(
                dual,
                &y.map(Dual64::from),
                Dual64::new(theta * h, h),
                wheels,
            );
            let g = self.g(&gy);
            if g.re == 0.0 {
                break;
            }
            if g.re > 0.0 {
                lo = theta;
            } else {
                hi = theta;
            }
            let next = theta - g.re / g.eps;
            let next = if next.is_finite() && next > lo && next < hi {
                next
            } else {
                0.5 * (lo + hi)
            };
            if (next - theta).abs() <= 1e-14 {
                theta = next;
                break;
            }
            theta = next;
        }
        theta
    }

    /// `∂g/∂θ` of the RK4 map at `θ` (exact, one dual evaluation).
    fn slope(
        &self,
        dual: &Model<'_, Dual64>,
        y: &[f64; N],
        theta: f64,
        h: f64,
        wheels: &[WheelState; WHEELS],
    ) -> f64 {
        let gy = rk4(
            dual,
            &y.map(Dual64::from),
            Dual64::new(theta * h, h),
            wheels,
        );
        self.g(&gy).eps
    }
}
