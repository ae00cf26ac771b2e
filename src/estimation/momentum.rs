//! Closed forms of the momentum balance: the exact solutions that start the
//! search of a translational twin where one heading is unknown
//! (`docs/inverse.md`, "Closed form with one heading unknown").
//!
//! With no angular impulse in the balance, each vehicle's CG velocity
//! changes by its share of the impulse alone ([`rigid3d::impulse_sign`],
//! `docs/conventions.md`, "Post-impact state"):
//!
//! ```text
//! v_k' = v_k d(h_k) + s_k S / m_k,   d(h) = (cos h, sin h, 0),  s_1 = −1, s_2 = +1.
//! ```
//!
//! Vehicle `j` (heading known) gives the impulse for each of its speeds,
//! `S(v_j) = s_j m_j (v_j' − v_j d_j)`, and a measured |S| fixes `v_j` by
//! `|v_j' − v_j d_j| = |S| / m_j`, a quadratic with two roots. Vehicle `i`
//! (heading unknown) then moves by `c = v_i' − s_i S / m_i = v_i d(h_i)`: with
//! its post-impact velocity in the ground frame, `v_i` and `h_i` are the plan
//! view length and direction of `c`; in its own (pre-impact) body frame `b_i`
//! the rotation keeps lengths, `R(h_i)(v_i e_x − b_i) = −s_i S / m_i = w`, so
//! `(v_i − b_x)² + b_y² = |w_h|²` (two roots) and `h_i` turns
//! `(v_i − b_x, −b_y)` onto `w_h`. Up to four exact solutions of the six
//! plan-view and |S| equations; the vertical rows and the noise are left to
//! the fit that starts from them.

use nalgebra::Vector3;

use crate::case::VelocityFrame;
use crate::physics::{frame, rigid3d::impulse_sign};

use super::problem::{Observable, ParamKind, Problem, State};

/// The exact solutions of the momentum balance of `twin` (a problem with
/// the Cartesian impulse and no angular impulse: [`Problem::translational`])
/// where its one outer unknown is a heading: both vehicles' three
/// post-impact velocity components measured, each vehicle's in one frame,
/// and |S| measured unless the known-heading vehicle's speed is given.
/// Each state has the heading inside its window (modulo 360°) and the
/// speeds inside their bounds; `None` where the structure does not match
/// or no root is admissible.
pub fn one_heading_roots(twin: &Problem) -> Option<Vec<State>> {
    let [heading] = twin.outer.as_slice() else {
        return None;
    };
    let ParamKind::Heading(i) = heading.kind else {
        return None;
    };
    let j = 1 - i;
    let only_translation = twin
        .inner
        .iter()
        .all(|q| matches!(q.kind, ParamKind::Speed(_) | ParamKind::Impulse(_)));
    // A held direction (a θ profile's rows) is not the balance solved here.
    if !only_translation || !twin.cartesian || twin.held_azimuth.is_some() {
        return None;
    }
    let velocity = |k: usize| -> Option<(VelocityFrame, Vector3<f64>)> {
        let mut v = [None; 3];
        let mut in_frame = None;
        for m in &twin.measurements {
            if let Observable::Velocity {
                vehicle,
                frame: f,
                axis,
            } = m.observable
                && vehicle == k
            {
                if in_frame.is_some_and(|g| g != f) {
                    return None;
                }
                in_frame = Some(f);
                v[axis] = Some(m.value);
            }
        }
        Some((in_frame?, Vector3::new(v[0]?, v[1]?, v[2]?)))
    };
    let (frame_i, b_i) = velocity(i)?;
    let (frame_j, b_j) = velocity(j)?;
    let magnitude = twin
        .measurements
        .iter()
        .find_map(|m| matches!(m.observable, Observable::ImpulseMagnitude).then_some(m.value));
    let base = twin.state(&[heading.lower], &vec![0.0; twin.inner.len()]);
    let (m_i, m_j) = (base.bodies[i].mass, base.bodies[j].mass);
    let h_j = base.headings[j];
    let d_j = Vector3::new(h_j.cos(), h_j.sin(), 0.0);
    let g_j = match frame_j {
        VelocityFrame::Ground => b_j,
        VelocityFrame::Body => frame::to_ground(h_j, &b_j),
    };
    let speed = |k: usize| twin.inner.iter().find(|q| q.kind == ParamKind::Speed(k));
    // Vehicle j's speeds: given, or the roots of the |S| quadratic.
    let speeds_j: Vec<f64> = match speed(j) {
        None => vec![base.speeds[j]],
        Some(_) => {
            let along = g_j.dot(&d_j);
            let disc = along * along - g_j.norm_squared() + (magnitude? / m_j).powi(2);
            roots(along, disc)
        }
    };
    let within = |k: usize, v: f64| {
        v.is_finite()
            && v >= 0.0
            && speed(k).is_none_or(|q| v >= q.lower - 1e-9 && v <= q.upper + 1e-9)
    };
    let mut states = Vec::new();
    for v_j in speeds_j.into_iter().filter(|v| within(j, *v)) {
        let impulse = (g_j - d_j * v_j) * (impulse_sign(j) * m_j);
        let moved = impulse * (impulse_sign(i) / m_i);
        // Vehicle i's (speed, heading) pairs.
        let pairs: Vec<(f64, f64)> = match frame_i {
            VelocityFrame::Ground => {
                let c = b_i - moved;
                // A given speed keeps its value; the heading is c's.
                let v_i = match speed(i) {
                    None => base.speeds[i],
                    Some(_) => c.x.hypot(c.y),
                };
                vec![(v_i, c.y.atan2(c.x))]
            }
            VelocityFrame::Body => {
                let w = -moved;
                let w_h = w.x.hypot(w.y);
                let speeds_i = match speed(i) {
                    None => vec![base.speeds[i]],
                    Some(_) => roots(b_i.x, w_h * w_h - b_i.y * b_i.y),
                };
                speeds_i
                    .into_iter()
                    .map(|v_i| {
                        let turn = w.y.atan2(w.x) - (-b_i.y).atan2(v_i - b_i.x);
                        (v_i, turn)
                    })
                    .collect()
            }
        };
        for (v_i, h_i) in pairs {
            let turns = ((heading.lower - h_i) / std::f64::consts::TAU).ceil();
            let h_i = h_i + turns * std::f64::consts::TAU;
            if !within(i, v_i) || h_i > heading.upper + 1e-12 {
                continue;
            }
            let mut s = twin.state(&[h_i], &vec![0.0; twin.inner.len()]);
            s.speeds[i] = v_i;
            s.speeds[j] = v_j;
            s.set_impulse(twin.frame(&s).to_ntb(&impulse));
            states.push(s);
        }
    }
    (!states.is_empty()).then_some(states)
}

/// The roots `centre ± √disc` of a quadratic, the vertex `centre` alone
/// where `disc < 0` (no exact solution: the nearest).
fn roots(centre: f64, disc: f64) -> Vec<f64> {
    if disc > 0.0 {
        let r = disc.sqrt();
        vec![centre - r, centre + r]
    } else {
        vec![centre]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case;
    use std::path::Path;

    /// Table 1 (the truck's heading unknown, both velocities in the body
    /// frames, |S| measured): one root reproduces the published pre-impact
    /// state to the table's rounding (truck 19.4 m/s at −16.87°, car
    /// 25.0 m/s; docs/inverse.md, "Table 1"), and every root satisfies the
    /// plan-view momentum balance and |S| exactly.
    #[test]
    fn table1_roots_hold_the_balance_and_one_is_the_published_state() {
        let c = case::read(Path::new("cases/seed-table1.toml")).unwrap();
        let p = Problem::from_case(&c).unwrap();
        let twin = p.translational().expect("Table 1 has a twin");
        let roots = one_heading_roots(&twin).expect("roots");
        assert!(!roots.is_empty() && roots.len() <= 4);
        let measured = |o: Observable| {
            twin.measurements
                .iter()
                .find(|m| m.observable == o)
                .unwrap()
                .value
        };
        for s in &roots {
            let pred = twin.predict(s);
            for (r, m) in twin.measurements.iter().enumerate() {
                let exact = match m.observable {
                    Observable::Velocity { axis, .. } => axis < 2,
                    Observable::ImpulseMagnitude => true,
                    _ => false,
                };
                if exact {
                    assert!(
                        (pred[r] - m.value).abs() <= 1e-9 * (1.0 + m.value.abs()),
                        "{:?}: {} vs {}",
                        m.observable,
                        pred[r],
                        m.value
                    );
                }
            }
            assert!((s.impulse().ntb.norm() - measured(Observable::ImpulseMagnitude)).abs() < 1e-6);
        }
        let published = roots.iter().any(|s| {
            (s.speeds[0] - 19.42).abs() < 0.05
                && (s.speeds[1] - 25.01).abs() < 0.05
                && (s.headings[0].to_degrees() + 16.87).abs() < 0.1
        });
        assert!(
            published,
            "{:?}",
            roots
                .iter()
                .map(|s| (s.speeds, s.headings[0].to_degrees()))
                .collect::<Vec<_>>()
        );
    }

    /// The collision of `cases/forward-example.toml` computed forward
    /// (`rigid3d`), its exact post-impact velocities written in the ground
    /// frame with the saloon's heading unknown (window ±90°), |S| measured,
    /// the yaw rates measured and no contact points (lines of action
    /// fitted): one root is the true pre-impact state, and the search
    /// (started from the roots) returns it with χ² ≈ 0.
    #[test]
    fn ground_frame_roots_hold_the_true_state() {
        let fwd = case::read(Path::new("cases/forward-example.toml")).unwrap();
        let (collision, _) = crate::forward::collision(&fwd).unwrap();
        let after = collision.after();
        let magnitude = collision.impulse_ground().norm();
        let vehicle = |k: usize, label: &str, mass: f64, inertia: &str, heading: &str| {
            let v = after[k].velocity;
            let yaw = after[k].angular_velocity.unwrap().z;
            format!(
                "[[vehicles]]\nlabel = \"{label}\"\nmass = {mass}\ninertia = {inertia}\n\
                 speed = {{ min = 0.0, max = 60.0 }}\nheading = {heading}\n\
                 [vehicles.after]\nframe = \"ground\"\n\
                 velocity = [{:.12}, {:.12}, {:.12}]\nvelocity_sigma = 0.01\n\
                 angular_velocity = [{yaw:.12}]\nangular_velocity_sigma = 0.01\n",
                v.x, v.y, v.z
            )
        };
        let text = format!(
            "name = \"ground\"\nmodel = \"rigid3d\"\n[impact]\nnormal = 10.0\n\
             impulse = {{ value = {magnitude:.9}, sigma = 10.0 }}\n{}{}",
            vehicle(0, "Van", 1800.0, "[600.0, 3000.0, 3300.0]", "30.0"),
            vehicle(
                1,
                "Saloon",
                1300.0,
                "[450.0, 1900.0, 2100.0]",
                "{ min = -240.0, max = -60.0 }"
            ),
        );
        let c = case::from_str(&text, Path::new("ground.toml")).unwrap();
        let p = Problem::from_case(&c).unwrap();
        let twin = p.translational().expect("lines fitted: a twin");
        let roots = one_heading_roots(&twin).expect("roots");
        let truth = |s: &State| {
            (s.speeds[0] - 20.0).abs() < 1e-6
                && (s.speeds[1] - 15.0).abs() < 1e-6
                && (s.headings[1].to_degrees() + 150.0).abs() < 1e-6
        };
        assert!(
            roots.iter().any(truth),
            "{:?}",
            roots
                .iter()
                .map(|s| (s.speeds, s.headings[1].to_degrees()))
                .collect::<Vec<_>>()
        );
        let found = super::super::outer::search(&p, &crate::estimation::Settings::default());
        let s = p.state(&found.outer, found.inner.q.as_slice());
        assert!(
            found.converged && found.inner.chi2 < 1e-6,
            "χ² {}",
            found.inner.chi2
        );
        assert!((s.speeds[0] - 20.0).abs() < 1e-4, "{:?}", s.speeds);
        assert!((s.speeds[1] - 15.0).abs() < 1e-4, "{:?}", s.speeds);
    }

    #[test]
    fn a_quadratic_without_real_roots_gives_its_vertex() {
        assert_eq!(roots(3.0, -1.0), vec![3.0]);
        assert_eq!(roots(3.0, 4.0), vec![1.0, 5.0]);
    }
}
