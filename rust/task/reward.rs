//! The reward.
//!
//! r = (Φ(s′) − Φ(s)) − c_Δu ‖a − a_prev‖² + terminal, with the potential
//! Φ = −Σ w_i min(|e_i| / σ_i, 4) over the glide-path height error (σ 5 m), the
//! cross-track error (10 m), the airspeed error (3 m/s) and the course error (0.5 rad)
//! ([`RewardWeights`]). The shaping sums to Φ(end) − Φ(start) over an episode, so Φ(end)
//! also scores the state the episode ends in. At the default glide path a touchdown costs
//! 0.3 at the nominal point (the glide path's extension runs 1.6 m below the ground there)
//! and 0.7 at 30 m long, 0.2 more for 2 m off the centreline and 0.7 more at the stall
//! speed: it favours touching down at the approach speed. With Φ(end) = 0, the form that
//! leaves the best policy unchanged, the PPO config of the time (none/light/light/moderate
//! turbulence) learned sooner, 65 % at 2.1 M steps against 0 %, but then drifted to
//! touchdowns 18 m short with γ = 0.995, or long and off the centreline with γ = 0.999: its
//! best models landed 53 and 68 of 100 default approaches, against 72 with Φ(end) kept.
//! The terminal term is a
//! flat penalty for a crash, leaving the corridor or diverging, and for a touchdown a graded
//! score: a contact bonus, linear terms in sink rate, lateral and along-track offsets and
//! roll, and bonuses for a success and a good landing ([`touchdown_reward`]).

use crate::control::Flight;
use crate::error::{require_finite, Error, Result};
use crate::guidance::touchdown::{self, Criteria, Touchdown, Verdict};
use crate::math::wrap_angle;
use crate::task::config::GlidePath;
use crate::task::outcome::{EpisodeEnd, Outcome};

/// Weights of the reward (see the module docs and [`touchdown_reward`]).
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
            action_change: crate::task::config::ACTION_PENALTY,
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

impl RewardWeights {
    /// The names of the weights the env's `reward_weights` keyword sets, in
    /// [`RewardWeights::values`] order; `action_change` is the `action_penalty` keyword.
    pub const NAMES: [&'static str; 12] = [
        "height",
        "cross_track",
        "airspeed",
        "course",
        "crash",
        "contact",
        "sink",
        "lateral",
        "along",
        "roll",
        "success",
        "good",
    ];

    /// The weights of [`RewardWeights::NAMES`] by name.
    pub fn values(&self) -> [(&'static str, f64); 12] {
        let v = [
            self.height,
            self.cross_track,
            self.airspeed,
            self.course,
            self.crash,
            self.contact,
            self.sink,
            self.lateral,
            self.along,
            self.roll,
            self.success,
            self.good,
        ];
        std::array::from_fn(|i| (Self::NAMES[i], v[i]))
    }

    /// Sets the weight `name` (checked by [`RewardWeights::validate`], not here); an
    /// unknown name is an error naming `reward_weights.<name>`.
    pub fn set(&mut self, name: &str, value: f64) -> Result<()> {
        let field = match name {
            "height" => &mut self.height,
            "cross_track" => &mut self.cross_track,
            "airspeed" => &mut self.airspeed,
            "course" => &mut self.course,
            "crash" => &mut self.crash,
            "contact" => &mut self.contact,
            "sink" => &mut self.sink,
            "lateral" => &mut self.lateral,
            "along" => &mut self.along,
            "roll" => &mut self.roll,
            "success" => &mut self.success,
            "good" => &mut self.good,
            _ => {
                return Err(Error::invalid(
                    format!("reward_weights.{name}"),
                    format!("unknown weight; expected {}", Self::NAMES.join(", ")),
                ))
            }
        };
        *field = value;
        Ok(())
    }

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

/// The shaping potential Φ ≤ 0 of a flight state (see the module docs).
pub fn potential(f: &Flight, glide: &GlidePath, approach_speed: f64, w: &RewardWeights) -> f64 {
    let term = |error: f64, scale: f64| (error.abs() / scale).min(4.0);
    let phi = w.height * term(f.h - glide.height(f.x), 5.0)
        + w.cross_track * term(f.y, 10.0)
        + w.airspeed * term(f.va - approach_speed, 3.0)
        + w.course * term(wrap_angle(f.course), 0.5);
    if phi.is_finite() {
        -phi
    } else {
        -4.0 * (w.height + w.cross_track + w.airspeed + w.course)
    }
}

/// Terminal reward of a touchdown that is not a crash: contact bonus, linear terms in
/// sink rate, lateral offset, along-track offset from the middle of the acceptable window
/// and roll (each clipped to [−1, 1] before weighting), and the success and good bonuses.
pub fn touchdown_reward(t: &Touchdown, verdict: &Verdict, w: &RewardWeights) -> f64 {
    let unit = |v: f64| if v.is_finite() { v.clamp(-1.0, 1.0) } else { -1.0 };
    let mut r = w.contact
        + w.sink * unit(1.0 - t.sink_rate / 1.0)
        + w.lateral * unit(1.0 - t.lateral.abs() / 2.0)
        + w.along * unit(1.0 - (t.along_track - 10.0).abs() / 20.0)
        + w.roll * unit(1.0 - t.roll.abs() / 10f64.to_radians());
    if verdict.is_success() {
        r += w.success;
    }
    if verdict.is_good() {
        r += w.good;
    }
    r
}

/// The terminal reward of an episode end: the flat crash penalty, or the touchdown score.
pub fn terminal_reward(end: &EpisodeEnd, criteria: &Criteria, w: &RewardWeights) -> f64 {
    match end.outcome {
        Outcome::Crash | Outcome::OutOfCorridor | Outcome::Diverged => w.crash,
        Outcome::Good | Outcome::Success | Outcome::Fail => {
            touchdown_reward(&end.figures, &touchdown::judge(&end.figures, criteria), w)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn reward_terms() {
        let w = RewardWeights::default();
        let c = Criteria::new(8.4);
        let good = Touchdown {
            time: 0.0,
            sink_rate: 0.3,
            along_track: 5.0,
            lateral: 0.2,
            roll: 0.02,
            pitch: 0.1,
            airspeed: 10.0,
            ground_speed: 10.0,
            crab: 0.0,
            course: 0.0,
        };
        let v = touchdown::judge(&good, &c);
        assert!(v.is_good());
        let r_good = touchdown_reward(&good, &v, &w);
        let expect = 2.0 + 3.0 * 0.7 + (1.0 - 0.1) + (1.0 - 0.25) + (1.0 - 0.02 / 10f64.to_radians()) + 10.0;
        assert_relative_eq!(r_good, expect, epsilon = 1e-12);
        let hard = Touchdown { sink_rate: 1.8, ..good };
        let v = touchdown::judge(&hard, &c);
        assert!(!v.is_success());
        let r_hard = touchdown_reward(&hard, &v, &w);
        assert!(r_hard < r_good - 10.0 && r_hard > w.crash, "{r_hard}");
        // Potential: zero on the path at the approach speed, negative off it, bounded.
        let glide = GlidePath {
            h_aim: 0.0,
            tan_slope: 0.07,
        };
        let on = Flight {
            x: -100.0,
            h: 7.0,
            va: 13.0,
            ..Flight::default()
        };
        assert_relative_eq!(potential(&on, &glide, 13.0, &w), 0.0, epsilon = 1e-12);
        let off = Flight { h: 12.0, y: 10.0, ..on };
        assert_relative_eq!(potential(&off, &glide, 13.0, &w), -2.0, epsilon = 1e-12);
        // A NaN error saturates its term.
        let far = Flight { h: f64::NAN, ..on };
        assert_relative_eq!(potential(&far, &glide, 13.0, &w), -4.0);
    }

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
