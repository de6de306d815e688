//! The reference policies' tuning for the landing task: the landing guidance they fly
//! (glide path, flare throttle, pitch ceilings), the LQR design weights, and the constants
//! behind them, each with its reason.

use crate::analysis::trim::TrimTarget;
use crate::control::design::operating_point;
use crate::control::lqr_autopilot::{LateralLqr, LqrDesign};
use crate::control::tecs::TecsDesign;
use crate::dynamics::aero::stall_speed;
use crate::dynamics::models::six_dof::SixDof;
use crate::dynamics::wind::gust_params;
use crate::error::{Error, Result};
use crate::guidance::landing::{FlareThrottle, LandingConfig};
use crate::guidance::sink_flare::TouchdownZone;
use crate::guidance::touchdown::Criteria;
use crate::task::config::{GlidePath, TaskConfig};
use crate::task::plant::SensorSuite;
use crate::task::start::DISPERSION;

/// The margin, deg, that the reference policies' pitch commands keep below the airframe's
/// stall angle ([`TaskConfig::guidance`]).
pub const STALL_MARGIN_DEG: f64 = 2.0;

/// The touchdown airspeed the reference policies aim at, in stall speeds: inside
/// the good band V_s … 1.3 V_s (`docs/landing.md`) with room for gusts either way.
pub const TOUCHDOWN_SPEED_RATIO: f64 = 1.25;

/// Where the reference policies' slowing to the touchdown speed begins, m (about 110 m of
/// track before the 2 m flare on the 4° glide path).
pub const PRE_FLARE_HEIGHT: f64 = 14.0;
/// Where the reference policies fly the touchdown speed from, m (about 60 m of steady
/// approach before the flare).
pub const SLOWED_HEIGHT: f64 = 6.0;

/// Bryson's maximum roll rate of the reference policies' lateral path law where the drag
/// is real, rad/s ([`TaskConfig::lqr_design`]; the default design's is 1 rad/s).
pub const LANDING_PATH_ROLL_RATE: f64 = 0.3;
/// Bryson's maximum course error of that law, deg (the default design's is 10°).
pub const LANDING_PATH_COURSE_ERROR: f64 = 30.0;

/// The gust factor (peak gust less the steady wind) that the TECS reference policy's gust
/// additive is half of, in standard deviations σ_u of the along-track gust: the Dryden gust
/// is Gaussian, and a 2σ_u gust is one that the wing meets 2.3 % of the time.
pub const GUST_FACTOR_SIGMAS: f64 = 2.0;

impl TaskConfig {
    /// The TECS design of the task's reference policy: ArduPlane's speed weight and rate
    /// filter ([`TecsDesign::default`]) with the gust additive of manned practice, the normal
    /// approach speed plus one half of the gust factor (FAA Airplane Flying Handbook,
    /// FAA-H-8083-3, "Turbulent air approach and landing"), the gust factor
    /// [`GUST_FACTOR_SIGMAS`] × σ_u of the task's
    /// turbulence at the ground (MIL-F-8785C's σ_u at its 10 ft floor; 1.5 m/s in light
    /// turbulence, 0 in calm air). The speed weight slides to 0 from the glide path's height
    /// at the start ([`TecsDesign::speed_weight_height`]).
    pub fn tecs_design(&self) -> TecsDesign {
        let sigma_u = gust_params(self.turbulence, self.gust_model, 0.0).sigma_u;
        let guidance = self.guidance();
        let start_height = guidance.glide_path_height() + self.start_distance * self.glide_slope.tan();
        TecsDesign {
            speed_weight_height: start_height,
            gust_additive: 0.5 * GUST_FACTOR_SIGMAS * sigma_u,
            ..TecsDesign::default()
        }
    }

    /// The touchdown zone of the TECS policy's sink-rate flare
    /// ([`crate::guidance::sink_flare`]): it ends at the far edge of the good along-track band
    /// (+15 m), and the sink it may demand is the acceptable touchdown sink (1 m/s;
    /// `docs/landing.md`).
    pub fn touchdown_zone(&self) -> TouchdownZone {
        let criteria = Criteria::for_airframe(&self.airframe);
        TouchdownZone {
            end: criteria.good_along.1,
            sink: criteria.max_sink,
        }
    }

    /// The glide path of the landing guidance (h_aim from [`LandingConfig::glide_path_height`]);
    /// a guidance setting that does not validate is blamed on `glide_slope`.
    pub fn glide_path(&self) -> Result<GlidePath> {
        let guidance = self.guidance();
        guidance.validate().map_err(|e| match e {
            Error::InvalidInput { reason, .. } => Error::invalid("glide_slope", reason),
            other => other,
        })?;
        Ok(GlidePath {
            h_aim: guidance.glide_path_height(),
            tan_slope: self.glide_slope.tan(),
        })
    }

    /// The LQR design choices of the task's reference policies (both autopilots fly its
    /// lateral path law). Where deflection never lowers the drag (the realistic plant) and
    /// the default path law's yaw-rate feedback would turn the start's body-rate dispersion
    /// into more than the aileron's authority ([`TaskConfig::yaw_rate_saturates`]), the
    /// path law weighs the roll rate more (Bryson 0.3 rad/s, not 1) and the course error
    /// less (30°, not 10°). On the Zagi the default yaw-rate gain (K_r ≈ −9.7 rad of aileron
    /// per rad/s) turned the ±0.05 rad/s of the start into a full aileron and a 35–48° bank
    /// in the first second, and the slow recapture left 4–12 of 300 calm approaches in a
    /// 0–6 m/s crosswind off the strip, 1–5 m downwind; with these weights 0–1 of 300
    /// (docs/plant.md). The X8's default K_r is −0.04: it keeps the default weights, which
    /// in light turbulence with 4 m/s of crosswind on the true state landed LQR 68 % and PID
    /// 58 % of 300 (off the strip 10 and 6) against 61 % and 54 % (28 and 26) re-weighted,
    /// and every one of 300 calm approaches in 0–6 m/s from any direction either way.
    /// Behind typical sensors the looser course weight
    /// costs calm landings (7–11 % against 21–23 % with the default weights), so that plant,
    /// and the thesis' plant, keep the default weights. On the realistic plant, behind either
    /// sensor suite, the path law feeds back the course error scaled to the design's
    /// cross-track rate ([`LqrDesign::path_rate_course`]): with χ − χ_q itself a calm 4 m/s
    /// headwind doubled the loop's gain at the touchdown speed and every such approach rolled
    /// into the ground or sank (0 of 30; 30 of 30 with it).
    pub fn lqr_design(&self) -> Result<LqrDesign> {
        let mut design = LqrDesign::default();
        if self.airframe.deflection_drag.never_lowers_drag() {
            design.path_rate_course = true;
        }
        if self.airframe.deflection_drag.never_lowers_drag()
            && self.plant.sensors == SensorSuite::Ideal
            && self.yaw_rate_saturates(&design)?
        {
            design.path_max.p = LANDING_PATH_ROLL_RATE;
            design.path_max.course_error = LANDING_PATH_COURSE_ERROR.to_radians();
        }
        Ok(design)
    }

    /// Whether the path law of `design`, at the approach trim, answers the start's body-rate
    /// dispersion ([`DISPERSION`]`.rate`) through its yaw-rate gain alone with more than the
    /// aileron's authority: |K_r| · 0.05 rad/s > δa_max (the Zagi: 0.48 against 0.25 rad;
    /// the X8: 0.002 against 0.3).
    pub fn yaw_rate_saturates(&self, design: &LqrDesign) -> Result<bool> {
        let model = SixDof::new(self.airframe.clone());
        let target = TrimTarget::straight(self.approach_speed, -self.glide_slope);
        let law = LateralLqr::design(&operating_point(&model, &target)?, design, 1.0 / self.control_rate)?;
        Ok(law.k_path.r.abs() * DISPERSION.rate > design.delta_a_max(&self.airframe))
    }

    /// The landing-guidance settings whose glide path the task uses, the pitch ceilings
    /// held [`STALL_MARGIN_DEG`] below the airframe's stall angle. The flare throttle
    /// follows the plant's drag: cut where deflection drag falls as the elevons rise (the
    /// thesis' plant), bled on the airspeed loop to [`TOUCHDOWN_SPEED_RATIO`] × V_s where
    /// deflection never lowers the drag ([`crate::guidance::landing`]); there the flare's
    /// path over the ground is fixed by that speed in still air
    /// ([`LandingConfig::flare_ground_speed`]), so a head- or tailwind does not move the
    /// touchdown.
    pub fn guidance(&self) -> LandingConfig {
        let flare_throttle = match self.airframe.deflection_drag.never_lowers_drag() {
            false => FlareThrottle::Cut,
            true => FlareThrottle::Bleed {
                touchdown_speed: (TOUCHDOWN_SPEED_RATIO * stall_speed(&self.airframe)).min(self.approach_speed),
                pre_flare_height: PRE_FLARE_HEIGHT,
                slowed_height: SLOWED_HEIGHT,
            },
        };
        let flare_ground_speed = match flare_throttle {
            FlareThrottle::Cut => None,
            FlareThrottle::Bleed { touchdown_speed, .. } => Some(touchdown_speed * self.glide_slope.cos()),
        };
        // The pitch commands stay a margin below the stall angle: a pitch-up the wing cannot
        // follow ends in a trimmed deep stall where the flat plate's C_m balances the nose-up
        // elevons (2 of 40 calm X8 approaches of the LQR autopilot, θ 24°, α 27°, before this
        // ceiling). The default ceilings (20° and 15°) bind first on the Zagi (stall 27°); on
        // the X8 (stall 12.7°) both are 10.7°.
        let d = LandingConfig::default();
        let stall = crate::dynamics::aero::alpha_stall(&self.airframe) - STALL_MARGIN_DEG.to_radians();
        LandingConfig {
            approach_speed: self.approach_speed,
            glide_slope: self.glide_slope,
            flare_throttle,
            flare_ground_speed,
            approach_pitch: (d.approach_pitch.0, d.approach_pitch.1.min(stall)),
            flare_pitch: (d.flare_pitch.0, d.flare_pitch.1.min(stall)),
            ..d
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::params::Airframe;
    use crate::task::config::TaskOptions;

    /// The pitch ceilings follow the stall angle where it is low (the X8) and keep the
    /// guidance's own where it is not (the Zagi).
    #[test]
    fn the_pitch_ceilings_stay_below_the_stall() {
        let d = LandingConfig::default();
        let zagi = TaskConfig::default().guidance();
        assert_eq!(
            (zagi.approach_pitch, zagi.flare_pitch),
            (d.approach_pitch, d.flare_pitch)
        );
        let x8 = TaskOptions {
            airframe: Some(Airframe::x8()),
            ..TaskOptions::default()
        }
        .build()
        .unwrap();
        let ceiling = crate::dynamics::aero::alpha_stall(&x8.airframe) - STALL_MARGIN_DEG.to_radians();
        let g = x8.guidance();
        assert_eq!((g.approach_pitch.1, g.flare_pitch.1), (ceiling, ceiling));
        assert!(ceiling < d.flare_pitch.1 && ceiling > 8f64.to_radians(), "{ceiling}");
    }
}
