//! Landing guidance: centreline, glide slope, exponential flare (`docs/landing.md`, "Guidance
//! laws"; book ch. 10 for the lateral field).
//!
//! **Lateral.** The centreline is a straight line of course 0 through the aim point, flown
//! with the vector field of [`crate::guidance::path::StraightLine`]: e_y = y,
//! χ_c = −χ_∞ (2/π) atan(k_path y). Tracking a *course* in a crosswind makes the aircraft
//! crab into the wind by itself (ψ − χ = asin(V_w,cross/V_a)).
//!
//! **Decrab.** A good autoland aligns the heading with the runway just before touchdown.
//! The Zagi has no rudder: the only yawing moments are adverse aileron yaw
//! (C_nδa = −0.0033, fifty times weaker than the roll power C_ℓδa = 0.168) and the
//! weathercock term, which is almost zero (C_nβ = −0.0004). Turning the nose without
//! turning the flight path would need a sustained sideslip, i.e. a sustained yawing
//! moment, that the airframe cannot make; banking to hold the track in a slip would need
//! φ ≈ atan(V_w/V_a …) far beyond the ±5° allowed near the ground. So this guidance does
//! *not* decrab: it keeps tracking the centreline course (crabbed) through the flare with
//! the roll limited to ±5° (`docs/landing.md`, "roll near ground"), and the touchdown record
//! reports the crab angle ψ − ψ_rwy (≈ asin(4/13) ≈ 18° in a 4 m/s crosswind at 13 m/s).
//! A belly-landing flying wing slides on touchdown, so the crab costs no gear.
//!
//! **Vertical.** A glide path of angle γ_gs through the point (0, h_aim) of the runway
//! frame:
//!
//! ```text
//! h_ref = h_aim − x tan γ_gs,   ḣ_ref = −V_x tan γ_gs   (V_x: along-track ground speed),
//! ```
//!
//! with ḣ_ref fed forward. From the height h_f (measured), the flare follows the
//! exponential of `docs/landing.md`, ḣ = −(h + h0)/τ, with τ = h_f / (V sin γ − ḣ_TD) and
//! h0 = τ ḣ_TD, so that the sink is continuous at flare entry and equals ḣ_TD at h = 0. The
//! flare is written as a path over the ground (x), not over time, so that it stays
//! consistent with the glide path when the ground speed drifts: with x_e, h_e, V_e the
//! along-track position, height and along-track speed at entry,
//!
//! ```text
//! h_ref(x) = (h_e + h0) exp(−(x − x_e)/(τ V_e)) − h0,   ḣ_ref = −V_x (h_ref + h0)/(τ V_e).
//! ```
//!
//! The throttle in the flare ([`FlareThrottle`]) is either cut (ArduPlane and PX4 do so;
//! the thesis' plant, whose deflection drag falls as the elevons rise, lands that way) or
//! kept on the airspeed loop. On a plant where deflection never lowers the drag, the
//! raised elevons of the flare add drag and a cut throttle turns the propeller into a brake
//! (the book's propeller gives T ∝ (k δt)² − V², strongly negative at δt = 0): the wing
//! sinks through the flare and lands hard. There the guidance slows to the touchdown speed
//! V_td *before* the flare, as ArduPlane's pre-flare airspeed does (LAND_PF_ALT,
//! LAND_PF_ARSPD), with the airspeed command falling linearly with height from the
//! pre-flare height h_pf to a height h_s ≥ h_f and held at V_td from there to touchdown:
//!
//! ```text
//! V_c = V_td + (V_app − V_td) clamp((h − h_s) / (h_pf − h_s), 0, 1).
//! ```
//!
//! Slowing on the approach, not in the flare, matters in a crosswind: the crab angle
//! asin(V_w / V_a) grows as the wing slows (17.9° → 21.3° from 13 to 11 m/s in 4 m/s), and
//! the heading can follow while the roll limit is the approach's 25°, not the flare's 5°;
//! the steady stretch below h_s gives the lateral law time to take out the drift that the
//! slowing left. The flare covers
//! L = τ V_e ln((h_f + h0)/h0) of ground; h_aim is chosen so that the nominal touchdown
//! (at the approach speed, calm air) lands [`LandingConfig::touchdown_target`] metres past
//! the aim point: h_aim = h_f + (x_td − L) tan γ_gs, the glide path then meets the ground
//! L − x_td before the aim point (it "aims" at the flare, as a pilot does).

use crate::control::commands::{Commands, FlightMode, PathTrack};
use crate::control::Flight;
use crate::error::{require_positive, Error, Result};
use crate::guidance::path::StraightLine;
use crate::names::named_fields;

/// The throttle in the flare (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum FlareThrottle {
    /// δt = 0 from flare entry; the airspeed loop is idle.
    Cut,
    /// The airspeed loop stays closed; its command falls to `touchdown_speed` from
    /// `pre_flare_height` down to `slowed_height` and holds it from there to touchdown.
    Bleed {
        /// Airspeed commanded at touchdown, m/s.
        touchdown_speed: f64,
        /// Height where the slowing begins, m (above `slowed_height`).
        pre_flare_height: f64,
        /// Height where the touchdown speed is commanded, m (at or above the flare height).
        slowed_height: f64,
    },
}

/// Parameters of the landing guidance.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LandingConfig {
    /// Approach airspeed, m/s.
    pub approach_speed: f64,
    /// Glide-slope angle γ_gs (positive, descending), rad.
    pub glide_slope: f64,
    /// Flare height h_f, m.
    pub flare_height: f64,
    /// Touchdown sink rate ḣ_TD (positive), m/s.
    pub touchdown_sink: f64,
    /// Nominal touchdown point past the aim point, m.
    pub touchdown_target: f64,
    /// Roll limit on the approach, rad.
    pub approach_roll_limit: f64,
    /// Roll limit in the flare, rad (`docs/landing.md`: ±5° near the ground).
    pub flare_roll_limit: f64,
    /// Pitch-command limits on the approach (min, max), rad.
    pub approach_pitch: (f64, f64),
    /// Pitch-command limits in the flare (min, max), rad.
    pub flare_pitch: (f64, f64),
    /// χ_∞ of the centreline field, rad.
    pub chi_inf: f64,
    /// k_path of the centreline field, 1/m.
    pub k_path: f64,
    /// The throttle in the flare.
    pub flare_throttle: FlareThrottle,
    /// The along-track ground speed (m/s) that fixes the flare's path over the ground; None
    /// takes the speed measured at flare entry. A path fixed in ground terms touches down at
    /// the same point in any head- or tailwind, its sink scaling with the ground speed
    /// (ḣ = V_x dh/dx); from the measured speed, a 6 m/s headwind at 10.8 m/s stretched τ to
    /// 23 s, the flare hardly bent the glide path, and every approach touched down short
    /// where the path meets the ground.
    pub flare_ground_speed: Option<f64>,
}

impl Default for LandingConfig {
    /// 13 m/s on a 4° glide slope, flare from 2 m to 0.25 m/s, nominal touchdown 5 m past
    /// the aim point. 13 m/s and 4° are the slowest and steepest pair in the brief's range
    /// that the Zagi trims with throttle to spare (δt* = 0.17): the airframe's deflection
    /// drag is negative at the nose-up trim elevator, so it is slippery, and at 12 m/s no
    /// steady descent steeper than 3° exists (δt* would be negative); at 13 m/s, 5° fails
    /// the same way.
    fn default() -> Self {
        LandingConfig {
            approach_speed: 13.0,
            glide_slope: 4f64.to_radians(),
            flare_height: 2.0,
            touchdown_sink: 0.25,
            touchdown_target: 5.0,
            approach_roll_limit: 25f64.to_radians(),
            flare_roll_limit: 5f64.to_radians(),
            approach_pitch: (-15f64.to_radians(), 20f64.to_radians()),
            flare_pitch: (0.0, 15f64.to_radians()),
            chi_inf: StraightLine::CHI_INF,
            k_path: StraightLine::K_PATH,
            flare_throttle: FlareThrottle::Cut,
            flare_ground_speed: None,
        }
    }
}

impl LandingConfig {
    /// Checks the fields.
    pub fn validate(&self) -> Result<()> {
        let positive = named_fields!(self;
            approach_speed, glide_slope, flare_height, touchdown_sink, flare_roll_limit, approach_roll_limit);
        for (name, value) in positive {
            require_positive(&format!("landing.{name}"), value)?;
        }
        crate::error::require_finite("landing.touchdown_target", self.touchdown_target)?;
        if let Some(v) = self.flare_ground_speed {
            require_positive("landing.flare_ground_speed", v)?;
        }
        if let FlareThrottle::Bleed {
            touchdown_speed,
            pre_flare_height,
            slowed_height,
        } = self.flare_throttle
        {
            require_positive("landing.touchdown_speed", touchdown_speed)?;
            crate::error::require_finite("landing.slowed_height", slowed_height)?;
            crate::error::require_finite("landing.pre_flare_height", pre_flare_height)?;
            if slowed_height < self.flare_height {
                return Err(Error::invalid(
                    "landing.slowed_height",
                    format!(
                        "must not lie below the flare height {} m, got {slowed_height}",
                        self.flare_height
                    ),
                ));
            }
            if pre_flare_height <= slowed_height {
                return Err(Error::invalid(
                    "landing.pre_flare_height",
                    format!("must lie above the slowed height {slowed_height} m, got {pre_flare_height}"),
                ));
            }
            if touchdown_speed > self.approach_speed {
                return Err(Error::invalid(
                    "landing.touchdown_speed",
                    format!(
                        "must not exceed the approach speed {} m/s, got {touchdown_speed}",
                        self.approach_speed
                    ),
                ));
            }
        }
        if self.glide_slope >= 0.5 {
            return Err(Error::invalid("landing.glide_slope", "must be below 0.5 rad"));
        }
        let v = self.approach_speed * self.glide_slope.sin();
        if v <= self.touchdown_sink {
            return Err(Error::invalid(
                "landing.touchdown_sink",
                format!("must be below the glide-slope sink rate {v:.3} m/s"),
            ));
        }
        StraightLine {
            x: 0.0,
            y: 0.0,
            course: 0.0,
            chi_inf: self.chi_inf,
            k_path: self.k_path,
        }
        .validated()?;
        Ok(())
    }

    /// Flare time constant τ = h_f / (V tan γ − ḣ_TD) for along-track ground speed `v`, s.
    pub fn flare_tau(&self, v: f64) -> f64 {
        self.flare_height / (v * self.glide_slope.tan() - self.touchdown_sink).max(0.05)
    }

    /// Ground length of the flare at along-track speed `v`, m.
    pub fn flare_length(&self, v: f64) -> f64 {
        let tau = self.flare_tau(v);
        let h0 = tau * self.touchdown_sink;
        tau * v * ((self.flare_height + h0) / h0).ln()
    }

    /// The airspeed commanded at height `h` before the flare (and, being the touchdown
    /// speed there, in it): the approach speed with a cut flare throttle; with the bleed,
    /// falling linearly from the approach speed at the pre-flare height to the touchdown
    /// speed at the slowed height (see the module docs).
    pub fn airspeed_command(&self, h: f64) -> f64 {
        match self.flare_throttle {
            FlareThrottle::Cut => self.approach_speed,
            FlareThrottle::Bleed {
                touchdown_speed,
                pre_flare_height,
                slowed_height,
            } => {
                let share = ((h - slowed_height) / (pre_flare_height - slowed_height)).clamp(0.0, 1.0);
                touchdown_speed + (self.approach_speed - touchdown_speed) * share
            }
        }
    }

    /// Height of the glide path over the aim point, h_aim, m (see the module docs).
    pub fn glide_path_height(&self) -> f64 {
        let v = self.approach_speed * self.glide_slope.cos();
        self.flare_height + (self.touchdown_target - self.flare_length(v)) * self.glide_slope.tan()
    }
}

/// The flare's path, fixed at entry.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Flare {
    /// Along-track position at entry, m.
    pub x_entry: f64,
    /// Height at entry, m.
    pub h_entry: f64,
    /// Along-track ground speed at entry, m/s.
    pub v_entry: f64,
    /// Time constant τ, s.
    pub tau: f64,
    /// Offset h0 = τ ḣ_TD, m.
    pub h0: f64,
}

/// Landing guidance with its phase memory.
#[derive(Debug, Clone, PartialEq)]
pub struct LandingGuidance {
    /// Parameters.
    pub config: LandingConfig,
    line: StraightLine,
    h_aim: f64,
    flare: Option<Flare>,
}

impl LandingGuidance {
    /// Guidance for a validated configuration.
    pub fn new(config: LandingConfig) -> Result<LandingGuidance> {
        config.validate()?;
        let line = StraightLine {
            x: 0.0,
            y: 0.0,
            course: 0.0,
            chi_inf: config.chi_inf,
            k_path: config.k_path,
        };
        Ok(LandingGuidance {
            config,
            line,
            h_aim: config.glide_path_height(),
            flare: None,
        })
    }

    /// Back to the approach phase.
    pub fn reset(&mut self) {
        self.flare = None;
    }

    /// Height of the glide path over the aim point, m.
    pub fn glide_path_height(&self) -> f64 {
        self.h_aim
    }

    /// Glide-path height at along-track position `x`, m.
    pub fn glide_path(&self, x: f64) -> f64 {
        self.h_aim - x * self.config.glide_slope.tan()
    }

    /// The flare, once entered.
    pub fn flare(&self) -> Option<&Flare> {
        self.flare.as_ref()
    }

    /// Commands for the measured flight (enters the flare when h ≤ h_f).
    pub fn update(&mut self, f: &Flight) -> Commands {
        let c = &self.config;
        let lateral = self.line.command(f.x, f.y);
        let track = PathTrack {
            course: self.line.course,
            cross_track: lateral.path_error,
        };
        if self.flare.is_none() && f.h <= c.flare_height {
            let v = c.flare_ground_speed.unwrap_or(f.vx).max(1.0);
            let tau = c.flare_tau(v) * (f.h.max(0.05) / c.flare_height);
            self.flare = Some(Flare {
                x_entry: f.x,
                h_entry: f.h,
                v_entry: v,
                tau,
                h0: tau * c.touchdown_sink,
            });
        }
        let tan_gs = c.glide_slope.tan();
        match self.flare {
            None => Commands {
                course: lateral.course,
                course_rate: 0.0,
                altitude: self.glide_path(f.x),
                climb_rate: -f.vx * tan_gs,
                airspeed: c.airspeed_command(f.h),
                throttle_cut: false,
                roll_limit: c.approach_roll_limit,
                pitch_min: c.approach_pitch.0,
                pitch_max: c.approach_pitch.1,
                mode: FlightMode::Approach,
                path: Some(track),
            },
            Some(fl) => {
                let s = (f.x - fl.x_entry).max(0.0) / (fl.tau * fl.v_entry);
                let h_ref = (fl.h_entry + fl.h0) * (-s).exp() - fl.h0;
                let (airspeed, throttle_cut) = match c.flare_throttle {
                    FlareThrottle::Cut => (c.approach_speed, true),
                    FlareThrottle::Bleed { touchdown_speed, .. } => (touchdown_speed, false),
                };
                Commands {
                    course: lateral.course,
                    course_rate: 0.0,
                    altitude: h_ref,
                    climb_rate: -f.vx * (h_ref + fl.h0) / (fl.tau * fl.v_entry),
                    airspeed,
                    throttle_cut,
                    roll_limit: c.flare_roll_limit,
                    pitch_min: c.flare_pitch.0,
                    pitch_max: c.flare_pitch.1,
                    mode: FlightMode::Flare,
                    path: Some(track),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// With `flare_ground_speed` the flare's path over the ground is the same whatever the
    /// ground speed at entry (a head- or tailwind), so the touchdown point does not move; from
    /// the measured speed a slow entry (τ = 23 s at 4.8 m/s) hardly bends the glide path and
    /// meets the ground early.
    #[test]
    fn a_flare_fixed_over_the_ground_ignores_the_entry_speed() {
        let fixed = LandingConfig {
            flare_ground_speed: Some(10.8),
            ..LandingConfig::default()
        };
        let measured = LandingConfig::default();
        let path = |config: LandingConfig, vx: f64| {
            let mut g = LandingGuidance::new(config).unwrap();
            let entry = Flight {
                x: -30.0,
                h: 1.99,
                vx,
                ..Flight::default()
            };
            g.update(&entry);
            [5.0, 15.0, 30.0].map(|dx| {
                g.update(&Flight {
                    x: -30.0 + dx,
                    h: 1.0,
                    vx,
                    ..Flight::default()
                })
                .altitude
            })
        };
        let (head, tail) = (path(fixed, 4.8), path(fixed, 16.8));
        for (a, b) in head.iter().zip(tail) {
            assert_relative_eq!(*a, b, epsilon = 1e-12);
        }
        let (head, tail) = (path(measured, 4.8), path(measured, 16.8));
        assert!(head[2] < tail[2] - 0.3, "{head:?} {tail:?}");
        let bad = LandingConfig {
            flare_ground_speed: Some(0.0),
            ..LandingConfig::default()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("landing.flare_ground_speed"));
    }

    #[test]
    fn the_airspeed_command_bleeds_between_the_pre_flare_and_slowed_heights() {
        let cut = LandingConfig::default();
        for h in [0.0, 5.0, 30.0] {
            assert_eq!(cut.airspeed_command(h), cut.approach_speed);
        }
        let bleed = LandingConfig {
            flare_throttle: FlareThrottle::Bleed {
                touchdown_speed: 10.8,
                pre_flare_height: 14.0,
                slowed_height: 6.0,
            },
            ..LandingConfig::default()
        };
        for (h, v) in [(30.0, 13.0), (14.0, 13.0), (10.0, 11.9), (6.0, 10.8), (0.5, 10.8)] {
            assert_relative_eq!(bleed.airspeed_command(h), v, epsilon = 1e-12);
        }
        let mut g = LandingGuidance::new(bleed).unwrap();
        let c = g.update(&Flight {
            x: -120.0,
            h: 10.0,
            vx: 12.0,
            ..Flight::default()
        });
        assert_relative_eq!(c.airspeed, 11.9, epsilon = 1e-12);
    }

    #[test]
    fn flare_matches_landing_md_example() {
        // docs/landing.md: 12 m/s, 5°, h_f = 2 m, 0.25 m/s: τ ≈ 2.5 s, ≈ 3.6 s and ≈ 43 m.
        let c = LandingConfig {
            approach_speed: 12.0,
            glide_slope: 5f64.to_radians(),
            ..LandingConfig::default()
        };
        let v = 12.0 * c.glide_slope.cos();
        let tau = c.flare_tau(v);
        assert!((tau - 2.5).abs() < 0.1, "tau {tau}");
        let len = c.flare_length(v);
        assert!((len - 43.0).abs() < 2.0, "length {len}");
    }

    #[test]
    fn glide_path_then_continuous_flare() {
        let mut g = LandingGuidance::new(LandingConfig::default()).unwrap();
        let c = g.config;
        let v = c.approach_speed * c.glide_slope.cos();
        let x_f = (g.glide_path_height() - c.flare_height) / c.glide_slope.tan();
        let before = Flight {
            x: x_f - 0.01,
            h: c.flare_height + 0.001,
            vx: v,
            ..Flight::default()
        };
        let a = g.update(&before);
        assert_eq!(a.mode, FlightMode::Approach);
        assert_relative_eq!(a.climb_rate, -v * c.glide_slope.tan());
        let at = Flight {
            x: x_f,
            h: c.flare_height,
            vx: v,
            ..Flight::default()
        };
        let b = g.update(&at);
        assert_eq!(b.mode, FlightMode::Flare);
        assert!(b.throttle_cut);
        assert_relative_eq!(b.altitude, c.flare_height, epsilon = 1e-12);
        assert_relative_eq!(b.climb_rate, a.climb_rate, epsilon = 1e-9);
        // Following the reference path down, it reaches h = 0 at the target point with ḣ_TD.
        let fl = *g.flare().unwrap();
        let s_end = ((fl.h_entry + fl.h0) / fl.h0).ln();
        let x_end = fl.x_entry + s_end * fl.tau * fl.v_entry;
        assert_relative_eq!(x_end, c.touchdown_target, epsilon = 1e-6);
        let end = g.update(&Flight {
            x: x_end,
            h: 0.01,
            vx: v,
            ..Flight::default()
        });
        assert_relative_eq!(end.altitude, 0.0, epsilon = 1e-9);
        assert_relative_eq!(end.climb_rate, -c.touchdown_sink, epsilon = 1e-9);
    }
}
