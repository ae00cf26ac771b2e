//! What each wheel does after the impact: rolling, braked with a share of the
//! friction, or locked, and steered by an angle; piecewise constant in time
//! (`docs/trajectory.md`, "Wheels").

use super::{TrajectoryError, finite, in_range};

/// How a wheel turns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WheelMode {
    /// Free rolling: rolling resistance along the wheel, cornering force across it.
    Rolling,
    /// Braked with a `share` (0..1) of the friction `μ F_z` taken along the
    /// wheel; the rest of the friction circle is left for the cornering force.
    Braked {
        /// Share of `μ F_z` used by the brake, in `[0, 1]`.
        share: f64,
    },
    /// Locked (not turning): the tyre slides, the force opposes its slip velocity.
    Locked,
}

/// A wheel's mode and its steer angle (rad, about body `z`, positive turns the
/// wheel's heading to the left, ISO 8855). The steer angle of a locked wheel
/// does not matter: its force opposes the slip velocity whatever its heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelState {
    mode: WheelMode,
    steer: f64,
}

impl WheelState {
    /// A wheel in `mode`, steered by `steer` (rad, |δ| < π/2).
    pub fn new(mode: WheelMode, steer: f64) -> Result<Self, TrajectoryError> {
        if let WheelMode::Braked { share } = mode {
            in_range("braking share", share, 0.0, 1.0)?;
        }
        finite("steer angle", steer)?;
        if steer.abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(TrajectoryError::OutOfRange {
                what: "steer angle",
                value: steer,
                min: -std::f64::consts::FRAC_PI_2,
                max: std::f64::consts::FRAC_PI_2,
            });
        }
        Ok(Self { mode, steer })
    }

    /// A free-rolling wheel, straight ahead.
    pub fn rolling() -> Self {
        Self {
            mode: WheelMode::Rolling,
            steer: 0.0,
        }
    }

    /// A locked wheel.
    pub fn locked() -> Self {
        Self {
            mode: WheelMode::Locked,
            steer: 0.0,
        }
    }

    /// The wheel's mode.
    pub fn mode(&self) -> WheelMode {
        self.mode
    }

    /// The steer angle (rad).
    pub fn steer(&self) -> f64 {
        self.steer
    }
}

/// A wheel's states in time from separation (`t = 0`), piecewise constant:
/// entry `(t_k, s_k)` holds from `t_k` to the next entry's time.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelSchedule {
    steps: Vec<(f64, WheelState)>,
}

impl WheelSchedule {
    /// One state for the whole motion.
    pub fn constant(state: WheelState) -> Self {
        Self {
            steps: vec![(0.0, state)],
        }
    }

    /// A sequence `[(t_start, state), …]`: the first `t_start` is 0, the
    /// times finite and strictly increasing.
    pub fn new(steps: Vec<(f64, WheelState)>) -> Result<Self, TrajectoryError> {
        match steps.first() {
            None => return Err(TrajectoryError::Schedule("no state given")),
            Some((t, _)) if *t != 0.0 => {
                return Err(TrajectoryError::Schedule(
                    "the first state must start at t = 0 (separation)",
                ));
            }
            _ => {}
        }
        for w in steps.windows(2) {
            finite("wheel schedule time", w[1].0)?;
            if w[1].0 <= w[0].0 {
                return Err(TrajectoryError::Schedule(
                    "start times must increase strictly",
                ));
            }
        }
        Ok(Self { steps })
    }

    /// The state in force at time `t` (s).
    pub(crate) fn at(&self, t: f64) -> WheelState {
        let k = self.steps.partition_point(|(t0, _)| *t0 <= t);
        self.steps[k.saturating_sub(1)].1
    }

    /// The switch times after `t = 0`.
    pub(crate) fn switches(&self) -> impl Iterator<Item = f64> + '_ {
        self.steps.iter().skip(1).map(|(t, _)| *t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedule_lookup_and_validation() {
        let s = WheelSchedule::new(vec![
            (0.0, WheelState::rolling()),
            (0.5, WheelState::locked()),
        ])
        .unwrap();
        assert_eq!(s.at(0.0).mode(), WheelMode::Rolling);
        assert_eq!(s.at(0.49).mode(), WheelMode::Rolling);
        assert_eq!(s.at(0.5).mode(), WheelMode::Locked);
        assert_eq!(s.switches().collect::<Vec<_>>(), vec![0.5]);
        assert!(WheelSchedule::new(vec![]).is_err());
        assert!(WheelSchedule::new(vec![(0.1, WheelState::locked())]).is_err());
        assert!(
            WheelSchedule::new(vec![
                (0.0, WheelState::locked()),
                (0.0, WheelState::rolling())
            ])
            .is_err()
        );
        assert!(WheelState::new(WheelMode::Braked { share: 1.2 }, 0.0).is_err());
        assert!(WheelState::new(WheelMode::Rolling, 2.0).is_err());
    }
}
