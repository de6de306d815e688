//! How an episode ends: the [`Outcome`] class, the [`Reason`] and the end record.
//!
//! - touchdown (h crosses 0): `good`, `success` or `fail` by the verdict of `docs/landing.md`,
//!   except that the verdicts `sink` (> 2.1 m/s) and `stall` (V_a < V_s at contact)
//!   end as a `crash`;
//! - `crash` in the air: |φ| > 60° or |θ| > 45°, or |β| past the plant's sideslip limit
//!   (`sideslip`; [`crate::task::plant::SIDESLIP_LIMIT`]), outside the aerodynamic model;
//! - `out_of_corridor`: x < −(start_distance + 200 m) (`behind`), x > 100 m airborne
//!   (`overshoot`), |y| > 30 m + 0.3 |x| (`lateral`), or h > h_gs(x) + 20 m + 0.1 |x|
//!   (`high`);
//! - `diverged`: the state became non-finite (the observation is then that of the last
//!   finite state).

use crate::control::Flight;
use crate::guidance::touchdown::{self, Criteria, FailReason, Touchdown};
use crate::task::config::{GlidePath, TaskConfig};

/// How an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Touchdown with every figure in the good band.
    Good,
    /// Acceptable touchdown.
    Success,
    /// Touchdown outside the acceptable limits (the reason names the first one).
    Fail,
    /// Crash: touchdown sink above 2.1 m/s or stalled, or an attitude or sideslip excursion
    /// in the air.
    Crash,
    /// Left the approach corridor.
    OutOfCorridor,
    /// The state became non-finite.
    Diverged,
}

impl Outcome {
    /// Every outcome, in code order.
    pub const ALL: [Outcome; 6] = [
        Outcome::Good,
        Outcome::Success,
        Outcome::Fail,
        Outcome::Crash,
        Outcome::OutOfCorridor,
        Outcome::Diverged,
    ];

    /// Lower-case name (`info["outcome"]`).
    pub fn name(&self) -> &'static str {
        match self {
            Outcome::Good => "good",
            Outcome::Success => "success",
            Outcome::Fail => "fail",
            Outcome::Crash => "crash",
            Outcome::OutOfCorridor => "out_of_corridor",
            Outcome::Diverged => "diverged",
        }
    }

    /// Small integer code (index in [`Outcome::ALL`]).
    pub fn code(&self) -> u8 {
        Outcome::ALL.iter().position(|o| o == self).unwrap_or(0) as u8
    }
}

/// Why an episode ended (`info["reason"]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reason {
    /// A good landing.
    Good,
    /// An acceptable landing.
    Success,
    /// A touchdown outside the acceptable limits: the first one violated.
    Touchdown(FailReason),
    /// |φ| > 60° in the air.
    Roll,
    /// |θ| > 45° in the air.
    Pitch,
    /// Too far behind the start.
    Behind,
    /// Past the aim point's corridor end, airborne.
    Overshoot,
    /// Too far off the centreline.
    Lateral,
    /// Too far above the glide path.
    High,
    /// The state became non-finite.
    NonFinite,
    /// |β| past the plant's sideslip limit in the air.
    Sideslip,
}

impl Reason {
    /// Every reason, in code order.
    pub const ALL: [Reason; 19] = [
        Reason::Good,
        Reason::Success,
        Reason::Touchdown(FailReason::Hard),
        Reason::Touchdown(FailReason::OffStrip),
        Reason::Touchdown(FailReason::Short),
        Reason::Touchdown(FailReason::Long),
        Reason::Touchdown(FailReason::WingtipStrike),
        Reason::Touchdown(FailReason::NoseFirst),
        Reason::Touchdown(FailReason::TailStrike),
        Reason::Touchdown(FailReason::Sink),
        Reason::Touchdown(FailReason::Stall),
        Reason::Roll,
        Reason::Pitch,
        Reason::Behind,
        Reason::Overshoot,
        Reason::Lateral,
        Reason::High,
        Reason::NonFinite,
        Reason::Sideslip,
    ];

    /// Lower-case name (a touchdown's is its [`FailReason::name`]).
    pub fn name(&self) -> &'static str {
        match self {
            Reason::Good => "good",
            Reason::Success => "success",
            Reason::Touchdown(r) => r.name(),
            Reason::Roll => "roll",
            Reason::Pitch => "pitch",
            Reason::Behind => "behind",
            Reason::Overshoot => "overshoot",
            Reason::Lateral => "lateral",
            Reason::High => "high",
            Reason::NonFinite => "non_finite",
            Reason::Sideslip => "sideslip",
        }
    }

    /// Small integer code (index in [`Reason::ALL`]).
    pub fn code(&self) -> u8 {
        Reason::ALL.iter().position(|r| r == self).unwrap_or(0) as u8
    }
}

/// The end of an episode: outcome, reason and the figures at touchdown (or, without a
/// touchdown, at the final instant).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeEnd {
    /// Outcome class.
    pub outcome: Outcome,
    /// Reason.
    pub reason: Reason,
    /// Whether the aircraft touched the ground.
    pub touched_down: bool,
    /// The figures (at the interpolated contact instant when `touched_down`).
    pub figures: Touchdown,
}

impl EpisodeEnd {
    /// An end in the air, its figures from the final flight.
    pub fn in_air(outcome: Outcome, reason: Reason, flight: &Flight) -> EpisodeEnd {
        EpisodeEnd {
            outcome,
            reason,
            touched_down: false,
            figures: Touchdown::from_flight(flight),
        }
    }

    /// The end of a touchdown, judged by the criteria; the verdicts `sink` and `stall` end
    /// as a crash.
    pub fn touchdown(figures: Touchdown, criteria: &Criteria) -> EpisodeEnd {
        let verdict = touchdown::judge(&figures, criteria);
        let (outcome, reason) = match verdict.reason {
            Some(r @ (FailReason::Sink | FailReason::Stall)) => (Outcome::Crash, Reason::Touchdown(r)),
            Some(r) => (Outcome::Fail, Reason::Touchdown(r)),
            None if verdict.is_good() => (Outcome::Good, Reason::Good),
            None => (Outcome::Success, Reason::Success),
        };
        EpisodeEnd {
            outcome,
            reason,
            touched_down: true,
            figures,
        }
    }

    /// Whether the landing is acceptable (good or success).
    pub fn is_success(&self) -> bool {
        matches!(self.outcome, Outcome::Good | Outcome::Success)
    }
    /// Whether the landing is good.
    pub fn is_good(&self) -> bool {
        self.outcome == Outcome::Good
    }
}

/// Names of [`EpisodeEnd`]'s numeric record ([`Touchdown::values`] order).
pub const END_FIGURES: [&str; 10] = Touchdown::NAMES;

/// Attitude, corridor and finiteness checks of a flight in the air (see the module docs).
pub fn in_flight_end(f: &Flight, glide: &GlidePath, config: &TaskConfig) -> Option<EpisodeEnd> {
    let finite = f.to_values().iter().all(|v| v.is_finite());
    let ended = |reason, outcome| Some(EpisodeEnd::in_air(outcome, reason, f));
    if !finite {
        return ended(Reason::NonFinite, Outcome::Diverged);
    }
    if f.phi.abs() > 60f64.to_radians() {
        return ended(Reason::Roll, Outcome::Crash);
    }
    if f.theta.abs() > 45f64.to_radians() {
        return ended(Reason::Pitch, Outcome::Crash);
    }
    if config.plant.sideslip_limit.is_some_and(|limit| f.beta.abs() > limit) {
        return ended(Reason::Sideslip, Outcome::Crash);
    }
    let reason = if f.x < -(config.start_distance + 200.0) {
        Reason::Behind
    } else if f.x > 100.0 {
        Reason::Overshoot
    } else if f.y.abs() > 30.0 + 0.3 * f.x.abs() {
        Reason::Lateral
    } else if f.h > glide.height(f.x) + 20.0 + 0.1 * f.x.abs() {
        Reason::High
    } else {
        return None;
    };
    ended(reason, Outcome::OutOfCorridor)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outcome_logic_of_touchdowns() {
        let c = Criteria::new(8.4);
        let base = Touchdown::nominal();
        let end = |t: Touchdown| {
            let e = EpisodeEnd::touchdown(t, &c);
            (e.outcome, e.reason.name())
        };
        assert_eq!(end(base), (Outcome::Good, "good"));
        assert_eq!(end(Touchdown { sink_rate: 0.8, ..base }), (Outcome::Success, "success"));
        assert_eq!(end(Touchdown { sink_rate: 1.2, ..base }), (Outcome::Fail, "hard"));
        assert_eq!(end(Touchdown { sink_rate: 2.5, ..base }), (Outcome::Crash, "sink"));
        assert_eq!(end(Touchdown { airspeed: 5.0, ..base }), (Outcome::Crash, "stall"));
        assert_eq!(
            end(Touchdown {
                along_track: 40.0,
                ..base
            }),
            (Outcome::Fail, "long")
        );
    }

    #[test]
    fn codes_round_trip_and_names_are_unique() {
        for o in Outcome::ALL {
            assert_eq!(Outcome::ALL[o.code() as usize], o);
        }
        let mut names: Vec<&str> = Reason::ALL.iter().map(|r| r.name()).collect();
        for r in Reason::ALL {
            assert_eq!(Reason::ALL[r.code() as usize], r);
        }
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), Reason::ALL.len());
    }

    #[test]
    fn corridor_and_attitude_limits() {
        let glide = GlidePath {
            h_aim: 0.0,
            tan_slope: 0.07,
        };
        let config = TaskConfig::default();
        let on = Flight {
            x: -100.0,
            h: 7.0,
            va: 13.0,
            ..Flight::default()
        };
        let reason = |f: Flight| in_flight_end(&f, &glide, &config).map(|e| (e.outcome, e.reason));
        assert_eq!(reason(on), None);
        assert_eq!(reason(Flight { phi: 1.1, ..on }), Some((Outcome::Crash, Reason::Roll)));
        assert_eq!(
            reason(Flight { theta: -0.8, ..on }),
            Some((Outcome::Crash, Reason::Pitch))
        );
        assert_eq!(
            reason(Flight { x: -600.0, ..on }),
            Some((Outcome::OutOfCorridor, Reason::Behind))
        );
        assert_eq!(
            reason(Flight { x: 101.0, ..on }),
            Some((Outcome::OutOfCorridor, Reason::Overshoot))
        );
        assert_eq!(
            reason(Flight { y: 61.0, ..on }),
            Some((Outcome::OutOfCorridor, Reason::Lateral))
        );
        assert_eq!(
            reason(Flight { h: 38.0, ..on }),
            Some((Outcome::OutOfCorridor, Reason::High))
        );
        let limit = config
            .plant
            .sideslip_limit
            .expect("the realistic plant limits the sideslip");
        assert_eq!(
            reason(Flight {
                beta: limit * 0.99,
                ..on
            }),
            None
        );
        assert_eq!(
            reason(Flight {
                beta: -limit * 1.01,
                ..on
            }),
            Some((Outcome::Crash, Reason::Sideslip))
        );
        let unlimited = TaskConfig {
            plant: crate::task::plant::Plant::Ideal.config(),
            ..TaskConfig::default()
        };
        assert_eq!(in_flight_end(&Flight { beta: 1.5, ..on }, &glide, &unlimited), None);
        assert_eq!(
            reason(Flight { va: f64::NAN, ..on }),
            Some((Outcome::Diverged, Reason::NonFinite))
        );
    }
}
