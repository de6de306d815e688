//! The reward's weights: their defaults, setting them by name (the env's `reward_weights`
//! keyword) and their validation. Apart from the reward ([`crate::task::reward`]), so that
//! the task's settings ([`crate::task::config`]) hold them without the reward's inputs.

use crate::error::{require_finite, Error, Result};
use crate::names::settings;

/// The default weight of the reward's penalty on the squared change of the normalized
/// action per step ([`RewardWeights::action_change`], the env's `action_penalty`).
pub const ACTION_PENALTY: f64 = 0.0025;

/// Weights of the reward ([`crate::task::reward`]: the potential, the action-change penalty
/// and [`touchdown_reward`](crate::task::reward::touchdown_reward)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RewardWeights {
    /// Potential weight of the glide-path height error (scale 5 m).
    pub height: f64,
    /// Potential weight of the cross-track error (scale 10 m).
    pub cross_track: f64,
    /// Potential weight of the airspeed error (scale 3 m/s).
    pub airspeed: f64,
    /// Potential weight of the course error (scale 0.5 rad).
    pub course: f64,
    /// Per-step penalty on the squared change of the normalized action.
    pub action_change: f64,
    /// Terminal reward of a crash, leaving the corridor or diverging.
    pub crash: f64,
    /// Bonus for any touchdown that is not a crash.
    pub contact: f64,
    /// Weight of the sink-rate term 1 − sink/1 m/s, clipped to [−1, 1].
    pub sink: f64,
    /// Weight of the lateral term 1 − |y|/2 m, clipped to [−1, 1].
    pub lateral: f64,
    /// Weight of the along-track term 1 − |x − 10 m|/20 m, clipped to [−1, 1].
    pub along: f64,
    /// Weight of the roll term 1 − |φ|/10°, clipped to [−1, 1].
    pub roll: f64,
    /// Bonus for a successful (acceptable) landing.
    pub success: f64,
    /// Further bonus for a good landing.
    pub good: f64,
}

impl Default for RewardWeights {
    fn default() -> Self {
        RewardWeights {
            height: 1.0,
            cross_track: 1.0,
            airspeed: 0.5,
            course: 0.5,
            action_change: ACTION_PENALTY,
            crash: -10.0,
            contact: 2.0,
            sink: 3.0,
            lateral: 1.0,
            along: 1.0,
            roll: 1.0,
            success: 5.0,
            good: 5.0,
        }
    }
}

settings!(
    /// The names of the weights the env's `reward_weights` keyword sets, in
    /// [`RewardWeights::values`] order; `action_change` is the `action_penalty` keyword.
    RewardWeights, "reward_weights", "weight":
        height, cross_track, airspeed, course, crash, contact, sink, lateral, along, roll, success, good
);

impl RewardWeights {
    /// Every weight finite; the crash penalty ≤ 0 and every other weight ≥ 0, so that each
    /// term keeps the sign the module docs give it. Errors name `reward_weights.<name>`
    /// (`action_penalty` for `action_change`).
    pub fn validate(&self) -> Result<()> {
        let signed = self
            .values()
            .into_iter()
            .map(|(name, v)| (format!("reward_weights.{name}"), v, name == "crash"))
            .chain(std::iter::once((
                "action_penalty".to_string(),
                self.action_change,
                false,
            )));
        for (field, value, penalty) in signed {
            require_finite(&field, value)?;
            if penalty && value > 0.0 {
                return Err(Error::invalid(field, format!("must be <= 0 (a penalty), got {value}")));
            }
            if !penalty && value < 0.0 {
                return Err(Error::invalid(field, format!("must be >= 0, got {value}")));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_set_by_name_and_validate_their_signs() {
        let mut w = RewardWeights::default();
        for (i, name) in RewardWeights::NAMES.iter().enumerate() {
            w.set(name, -(i as f64) - 1.0).unwrap();
        }
        let values = w.values();
        for (i, (name, value)) in values.iter().enumerate() {
            assert_eq!((*name, *value), (RewardWeights::NAMES[i], -(i as f64) - 1.0));
        }
        let message = |w: RewardWeights| w.validate().unwrap_err().to_string();
        // The first weight < 0 that is not the crash penalty is named.
        assert!(message(w).contains("reward_weights.height"));
        let w = RewardWeights {
            crash: 1.0,
            ..RewardWeights::default()
        };
        assert!(message(w).contains("reward_weights.crash"));
        let w = RewardWeights {
            crash: 0.0,
            success: f64::INFINITY,
            ..RewardWeights::default()
        };
        assert!(message(w).contains("reward_weights.success"));
        let w = RewardWeights {
            action_change: -0.1,
            ..RewardWeights::default()
        };
        assert!(message(w).contains("action_penalty"));
        assert!(RewardWeights::default()
            .set("action_change", 1.0)
            .unwrap_err()
            .to_string()
            .contains("reward_weights.action_change"));
        RewardWeights::default().validate().unwrap();
    }
}
