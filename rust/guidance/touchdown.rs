//! Ground contact and the touchdown verdict (`docs/landing.md`, "Touchdown criteria for
//! the Zagi").
//!
//! **Contact.** The ground plane is h = 0 (h of the centre of mass: the Zagi is a belly
//! lander without gear). Between two samples with h_k > 0 ≥ h_{k+1}, contact happens at
//! the fraction s = h_k / (h_k − h_{k+1}) of the step, and every touchdown figure is the
//! linear interpolation of the two samples at s ([`detect`]), so the verdict does not
//! depend on the step length.
//!
//! **Verdict** ([`judge`], a pure function):
//!
//! | quantity | good | success (acceptable) | otherwise: fail, with reason |
//! |---|---|---|---|
//! | sink rate | ≤ 0.5 m/s | ≤ 1.0 m/s | `hard` (> 1.0), `sink` (> 2.1, a crash) |
//! | lateral offset | ≤ 1 m | ≤ 2 m | `off_strip` |
//! | along-track from aim point | −5 … +15 m | −10 … +30 m | `short` / `long` |
//! | roll | ≤ 5° | ≤ 10° | `wingtip_strike` |
//! | pitch | 0 … 15° | −2 … +15° | `nose_first` / `tail_strike` |
//! | airspeed | V_s … 1.3 V_s | ≥ V_s | `stall` |
//!
//! Sink rates between 1.0 and 1.5 m/s are not a success (reason `hard`). Airspeed has no
//! separate "acceptable" band; a success only requires the wing still to fly (Va ≥ V_s).
//!
//! **Stall speed.** [`stall_speed`](crate::dynamics::aero::stall_speed): V_s = √(2 m g / (ρ S C_L,max)), with C_L,max the
//! largest *trimmed* lift coefficient of the model — the maximum over attached-flow α ∈
//! [0, α_stall] of C_L(α) + C_Lδe δe(α), where δe(α) = −(C_m0 + C_mα α)/C_mδe balances
//! the pitching moment (rate terms are zero in steady flight). For the Zagi of Table E.1:
//! α_stall = 0.415 rad (23.8°), C_L,max ≈ 1.26, V_s = 8.61 m/s, 1.3 V_s = 11.2 m/s. (The
//! level 6-DoF trim exists down to about 9.5 m/s, where the braking propeller, not the
//! wing, runs out: δt* → 0; trim_six_dof at 8.5 m/s reports `alpha_stall`.)
//!
//! Why the good pitch band reaches 15°: the Zagi flies at high α when slow (α* = 13.6° at
//! 11 m/s, 11.2° at 12 m/s, 9.4° at 13 m/s), so a touchdown at Va ≤ 1.3 V_s = 11.2 m/s
//! has θ ≈ α − 1° ≈ 12°. With the earlier band 0…10° (scaled from aircraft with a tail to
//! strike) a touchdown with θ ≤ 10° needed Va ≳ 12 m/s, outside the good airspeed band: the
//! good-landing rate was zero by construction.

use crate::control::Flight;
use crate::dynamics::params::Airframe;
use crate::math::wrap_angle;

/// The touchdown figures at the interpolated instant of ground contact.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Touchdown {
    /// Time of contact, s.
    pub time: f64,
    /// Sink rate −ḣ, m/s (positive descending).
    pub sink_rate: f64,
    /// Along-track position from the aim point, m (positive beyond it).
    pub along_track: f64,
    /// Lateral offset from the centreline, m (positive right).
    pub lateral: f64,
    /// Roll φ, rad.
    pub roll: f64,
    /// Pitch θ, rad.
    pub pitch: f64,
    /// Airspeed V_a, m/s.
    pub airspeed: f64,
    /// Ground speed, m/s.
    pub ground_speed: f64,
    /// Heading minus runway heading (crab angle), rad.
    pub crab: f64,
    /// Course minus runway heading (drift of the ground track), rad.
    pub course: f64,
}

impl Touchdown {
    /// The figures of one measured instant.
    pub fn from_flight(f: &Flight) -> Touchdown {
        Touchdown {
            time: f.time,
            sink_rate: -f.h_dot,
            along_track: f.x,
            lateral: f.y,
            roll: f.phi,
            pitch: f.theta,
            airspeed: f.va,
            ground_speed: f.ground_speed,
            crab: wrap_angle(f.psi),
            course: wrap_angle(f.course),
        }
    }

    /// Field names, in [`Touchdown::values`] order.
    pub const NAMES: [&'static str; 10] = [
        "time",
        "sink_rate",
        "along_track",
        "lateral",
        "roll",
        "pitch",
        "airspeed",
        "ground_speed",
        "crab",
        "course",
    ];

    /// The figures in [`Touchdown::NAMES`] order (SI units, radians).
    pub fn values(&self) -> [f64; 10] {
        [
            self.time,
            self.sink_rate,
            self.along_track,
            self.lateral,
            self.roll,
            self.pitch,
            self.airspeed,
            self.ground_speed,
            self.crab,
            self.course,
        ]
    }

    /// Name–value pairs (SI units, radians).
    pub fn to_pairs(&self) -> Vec<(&'static str, f64)> {
        Self::NAMES.into_iter().zip(self.values()).collect()
    }

    /// A good touchdown of the Zagi (V_s = 8.4 m/s) that the tests vary one figure of.
    #[cfg(test)]
    pub(crate) fn nominal() -> Touchdown {
        Touchdown {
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
        }
    }
}

/// The flight at the instant of ground contact between two consecutive samples: `Some`
/// when h crosses from above zero to zero or below, linearly interpolated at the crossing.
pub fn contact(previous: &Flight, current: &Flight) -> Option<Flight> {
    if previous.h > 0.0 && current.h <= 0.0 {
        let s = previous.h / (previous.h - current.h);
        Some(previous.lerp(current, s))
    } else {
        None
    }
}

/// The touchdown figures of a [`contact`] between two consecutive samples.
pub fn detect(previous: &Flight, current: &Flight) -> Option<Touchdown> {
    contact(previous, current).map(|f| Touchdown::from_flight(&f))
}

/// Why a touchdown failed (the first criterion violated, in the table's order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FailReason {
    /// Sink rate above 2.1 m/s: a crash.
    Sink,
    /// Sink rate above the acceptable 1.0 m/s.
    Hard,
    /// Lateral offset beyond the acceptable 2 m.
    OffStrip,
    /// Before the acceptable window (short of the threshold).
    Short,
    /// Past the acceptable window.
    Long,
    /// Roll beyond the acceptable 10°.
    WingtipStrike,
    /// Pitch below −2°.
    NoseFirst,
    /// Pitch above 15°.
    TailStrike,
    /// Airspeed below V_s before contact.
    Stall,
}

impl FailReason {
    /// Lower-case name.
    pub fn name(&self) -> &'static str {
        match self {
            FailReason::Sink => "sink",
            FailReason::Hard => "hard",
            FailReason::OffStrip => "off_strip",
            FailReason::Short => "short",
            FailReason::Long => "long",
            FailReason::WingtipStrike => "wingtip_strike",
            FailReason::NoseFirst => "nose_first",
            FailReason::TailStrike => "tail_strike",
            FailReason::Stall => "stall",
        }
    }
}

/// The verdict: for a fail, the first criterion violated; `not_good` names the first
/// figure outside the good band (None for a good landing).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Verdict {
    /// For a fail: the first criterion violated (None: acceptable).
    pub reason: Option<FailReason>,
    /// The first figure outside the good band, by name (None when good).
    pub not_good: Option<&'static str>,
}

impl Verdict {
    /// Whether the landing is acceptable (good or success).
    pub fn is_success(&self) -> bool {
        self.reason.is_none()
    }
    /// Whether the landing is good.
    pub fn is_good(&self) -> bool {
        self.reason.is_none() && self.not_good.is_none()
    }
}

/// The limits of the verdict (defaults: the table of `docs/landing.md`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Criteria {
    /// Stall speed V_s, m/s.
    pub stall_speed: f64,
    /// Good sink rate, m/s.
    pub good_sink: f64,
    /// Acceptable sink rate, m/s.
    pub max_sink: f64,
    /// Crash sink rate, m/s.
    pub crash_sink: f64,
    /// Good |lateral| offset, m.
    pub good_lateral: f64,
    /// Acceptable |lateral| offset, m.
    pub max_lateral: f64,
    /// Good along-track window (min, max), m.
    pub good_along: (f64, f64),
    /// Acceptable along-track window (min, max), m.
    pub along: (f64, f64),
    /// Good |roll|, rad.
    pub good_roll: f64,
    /// Acceptable |roll|, rad.
    pub max_roll: f64,
    /// Good pitch window, rad.
    pub good_pitch: (f64, f64),
    /// Acceptable pitch window, rad.
    pub pitch: (f64, f64),
    /// Upper bound of the good airspeed band as a multiple of V_s.
    pub good_speed_ratio: f64,
}

impl Criteria {
    /// The limits of `docs/landing.md` with the given stall speed.
    pub fn new(stall_speed: f64) -> Criteria {
        Criteria {
            stall_speed,
            good_sink: 0.5,
            max_sink: 1.0,
            crash_sink: 2.1,
            good_lateral: 1.0,
            max_lateral: 2.0,
            good_along: (-5.0, 15.0),
            along: (-10.0, 30.0),
            good_roll: 5f64.to_radians(),
            max_roll: 10f64.to_radians(),
            good_pitch: (0.0, 15f64.to_radians()),
            pitch: (-2f64.to_radians(), 15f64.to_radians()),
            good_speed_ratio: 1.3,
        }
    }

    /// The limits of `docs/landing.md` with the stall speed of `airframe` ([`stall_speed`](crate::dynamics::aero::stall_speed)).
    pub fn for_airframe(airframe: &Airframe) -> Criteria {
        Criteria::new(crate::dynamics::aero::stall_speed(airframe))
    }
}

/// Judges a touchdown against the criteria (pure; see the module table). A NaN figure
/// fails its criterion.
// Negated comparisons on purpose: `!(x <= limit)` is true for NaN.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
pub fn judge(t: &Touchdown, c: &Criteria) -> Verdict {
    let within = |v: f64, (lo, hi): (f64, f64)| v >= lo && v <= hi;
    // Each criterion in the module table's order, as (violated, what it names).
    let reason = first_violated(&[
        (!(t.sink_rate <= c.crash_sink), FailReason::Sink),
        (t.sink_rate > c.max_sink, FailReason::Hard),
        (!(t.lateral.abs() <= c.max_lateral), FailReason::OffStrip),
        (!(t.along_track >= c.along.0), FailReason::Short),
        (!(t.along_track <= c.along.1), FailReason::Long),
        (!(t.roll.abs() <= c.max_roll), FailReason::WingtipStrike),
        (!(t.pitch >= c.pitch.0), FailReason::NoseFirst),
        (!(t.pitch <= c.pitch.1), FailReason::TailStrike),
        (!(t.airspeed >= c.stall_speed), FailReason::Stall),
    ]);
    let good_speed = (c.stall_speed, c.good_speed_ratio * c.stall_speed);
    let not_good = first_violated(&[
        (t.sink_rate > c.good_sink, "sink_rate"),
        (t.lateral.abs() > c.good_lateral, "lateral"),
        (!within(t.along_track, c.good_along), "along_track"),
        (t.roll.abs() > c.good_roll, "roll"),
        (!within(t.pitch, c.good_pitch), "pitch"),
        (!within(t.airspeed, good_speed), "airspeed"),
    ]);
    Verdict { reason, not_good }
}

/// What the first violated criterion names, if any.
fn first_violated<T: Copy>(criteria: &[(bool, T)]) -> Option<T> {
    criteria.iter().find(|(violated, _)| *violated).map(|&(_, what)| what)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn stall_speed_of_the_zagi() {
        let af = Airframe::zagi();
        let vs = crate::dynamics::aero::stall_speed(&af);
        assert!(vs > 7.5 && vs < 9.5, "V_s = {vs}");
        // No level trim exists below V_s.
        let model = crate::dynamics::models::six_dof::SixDof::new(af);
        assert!(crate::analysis::trim::trim_six_dof(
            &model,
            &crate::analysis::trim::TrimTarget::straight(vs - 0.1, 0.0)
        )
        .is_err());
    }

    #[test]
    fn verdict_table() {
        let c = Criteria::new(8.4);
        assert!(judge(&Touchdown::nominal(), &c).is_good());
        let v = judge(
            &Touchdown {
                sink_rate: 0.8,
                ..Touchdown::nominal()
            },
            &c,
        );
        assert_eq!(
            (v.is_success(), v.is_good(), v.not_good),
            (true, false, Some("sink_rate"))
        );
        type Change = fn(&mut Touchdown);
        let cases: [(Change, FailReason); 10] = [
            (|t| t.sink_rate = 1.2, FailReason::Hard),
            (|t| t.sink_rate = 2.5, FailReason::Sink),
            (|t| t.sink_rate = f64::NAN, FailReason::Sink),
            (|t| t.lateral = -2.5, FailReason::OffStrip),
            (|t| t.along_track = -11.0, FailReason::Short),
            (|t| t.along_track = 31.0, FailReason::Long),
            (|t| t.roll = -0.2, FailReason::WingtipStrike),
            (|t| t.pitch = -0.05, FailReason::NoseFirst),
            (|t| t.pitch = 0.3, FailReason::TailStrike),
            (|t| t.airspeed = 8.0, FailReason::Stall),
        ];
        for (change, reason) in cases {
            let mut t = Touchdown::nominal();
            change(&mut t);
            let v = judge(&t, &c);
            assert!(!v.is_success(), "{t:?}");
            assert_eq!(v.reason, Some(reason));
        }
        // The slow touchdown of a belly lander, θ = 12° at 1.25 V_s, is good; a slightly
        // nose-down one is acceptable, not good.
        let slow = Touchdown {
            pitch: 12f64.to_radians(),
            airspeed: 1.25 * c.stall_speed,
            ..Touchdown::nominal()
        };
        assert!(judge(&slow, &c).is_good());
        let v = judge(
            &Touchdown {
                pitch: -1f64.to_radians(),
                ..Touchdown::nominal()
            },
            &c,
        );
        assert_eq!((v.is_success(), v.is_good(), v.not_good), (true, false, Some("pitch")));
    }

    #[test]
    fn contact_is_interpolated() {
        let a = Flight {
            time: 1.0,
            h: 0.1,
            h_dot: -0.4,
            x: 3.0,
            ..Flight::default()
        };
        let b = Flight {
            time: 1.1,
            h: -0.3,
            h_dot: -0.2,
            x: 4.0,
            ..Flight::default()
        };
        let t = detect(&a, &b).unwrap();
        assert_relative_eq!(t.time, 1.025, epsilon = 1e-12);
        assert_relative_eq!(t.sink_rate, 0.35, epsilon = 1e-12);
        assert_relative_eq!(t.along_track, 3.25, epsilon = 1e-12);
        assert!(detect(&b, &a).is_none());
    }
}
