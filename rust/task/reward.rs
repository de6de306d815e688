//! The reward.
//!
//! r = (Φ(s′) − Φ(s)) − c_Δu ‖a − a_prev‖² + terminal, with the potential
//! Φ = −Σ w_i min(|e_i| / σ_i, 4) over the glide-path height error (σ 5 m), the
//! cross-track error (10 m), the airspeed error (3 m/s) and the course error (0.5 rad)
//! ([`RewardWeights`], in [`crate::task::reward_weights`]). The shaping sums to
//! Φ(end) − Φ(start) over an episode, so Φ(end) also scores the state the episode ends in. At the default glide path a touchdown costs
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
use crate::guidance::touchdown::{self, Criteria, Touchdown, Verdict};
use crate::math::wrap_angle;
use crate::task::config::GlidePath;
use crate::task::outcome::{EpisodeEnd, Outcome};
use crate::task::reward_weights::RewardWeights;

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
        let good = Touchdown::nominal();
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
}
