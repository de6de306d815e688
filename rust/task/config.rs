//! The task's settings ([`TaskConfig`], the keyword arguments of `ZagiLanding-v0`), their
//! validation, the approach trim and the glide path.
//!
//! The runway frame is the NED origin with heading north (x = north, y = east, h = −p_d;
//! see [`crate::control::flight`]). The glide path is the landing guidance's
//! ([`crate::guidance::landing::LandingConfig`] with this task's approach speed and glide
//! slope, its other fields at their defaults): h_gs(x) = h_aim − x tan γ_gs, with h_aim
//! chosen so that the nominal flare from 2 m lands 5 m past the aim point.

use crate::analysis::trim::{trim_six_dof, SixDofTrim, TrimTarget};
use crate::control::lqr_autopilot::LqrDesign;
use crate::dynamics::actuators::ActuatorConfig;
use crate::dynamics::aero::stall_speed;
use crate::dynamics::models::six_dof::SixDof;
use crate::dynamics::params::Airframe;
use crate::dynamics::params::DeflectionDrag;
use crate::dynamics::wind::{GustModel, Turbulence};
use crate::error::{require_finite, require_positive, Error, Result};
use crate::guidance::landing::{FlareThrottle, LandingConfig};
use crate::task::plant::{Plant, PlantConfig, SensorSuite};
use crate::task::randomize::Randomization;
use crate::task::reward_weights::{RewardWeights, ACTION_PENALTY};

/// Control steps of the registered time limit: 60 s at the default 50 Hz control rate.
/// The time limit is not the task's: the registry's `max_episode_steps` truncates.
pub const MAX_EPISODE_STEPS: u64 = 3000;

/// The glide path h_gs(x) = h_aim − x tan γ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GlidePath {
    /// Height of the path over the aim point, m.
    pub h_aim: f64,
    /// tan γ_gs.
    pub tan_slope: f64,
}

impl GlidePath {
    /// Height of the path at along-track position `x`, m.
    #[inline]
    pub fn height(&self, x: f64) -> f64 {
        self.h_aim - x * self.tan_slope
    }
}

/// The task's settings (the keyword arguments of `ZagiLandingEnv`).
#[derive(Debug, Clone, PartialEq)]
pub struct TaskConfig {
    /// The airframe.
    pub airframe: Airframe,
    /// Dryden turbulence level.
    pub turbulence: Turbulence,
    /// Dryden intensity and scale-length table.
    pub gust_model: GustModel,
    /// Steady wind speed range (min, max), m/s, drawn uniformly.
    pub wind_speed: (f64, f64),
    /// Wind direction range (min, max), rad: where it blows from, clockwise from the runway
    /// heading, drawn uniformly.
    pub wind_direction: (f64, f64),
    /// Glide-slope angle γ_gs (positive), rad.
    pub glide_slope: f64,
    /// Approach airspeed, m/s.
    pub approach_speed: f64,
    /// Scale of the start dispersion ([`DISPERSION`](crate::task::start::DISPERSION)); 0 starts on the trim, on the path.
    pub dispersion: f64,
    /// Nominal start distance before the aim point, m.
    pub start_distance: f64,
    /// Control (action) rate, Hz.
    pub control_rate: f64,
    /// RK4 sub-steps per control step.
    pub substeps: usize,
    /// Actuators, rotational gusts, sensors and delay ([`crate::task::plant`]); the
    /// plant's deflection drag is the airframe's field.
    pub plant: PlantConfig,
    /// Domain randomization: the plant drawn anew at every reset around `airframe` and
    /// `plant` ([`crate::task::randomize`]); None (the default) flies them as they are.
    pub randomize: Option<Randomization>,
    /// The reward's weights ([`RewardWeights`]); their `action_change`, the per-step price
    /// of the squared change of the normalized action (dithering), is the env's
    /// `action_penalty` keyword ([`ACTION_PENALTY`] by default).
    pub reward_weights: RewardWeights,
}

/// Settings over the defaults: the env's keyword arguments, `None` keeping the default
/// (`substeps`: the fewest that integrate at 100 Hz or finer, [`default_substeps`]).
#[derive(Debug, Clone, Default, PartialEq)]
#[allow(missing_docs)] // the fields are those of TaskConfig
pub struct TaskOptions {
    pub airframe: Option<Airframe>,
    pub turbulence: Option<Turbulence>,
    pub gust_model: Option<GustModel>,
    pub wind_speed: Option<(f64, f64)>,
    pub wind_direction: Option<(f64, f64)>,
    pub glide_slope: Option<f64>,
    pub approach_speed: Option<f64>,
    pub dispersion: Option<f64>,
    pub start_distance: Option<f64>,
    pub control_rate: Option<f64>,
    pub substeps: Option<usize>,
    /// The preset the plant items below override (default realistic).
    pub plant: Option<Plant>,
    /// `Some(None)`: commands act at once.
    pub actuators: Option<Option<ActuatorConfig>>,
    pub rotational_gusts: Option<bool>,
    pub deflection_drag: Option<DeflectionDrag>,
    pub sensors: Option<SensorSuite>,
    pub action_delay: Option<usize>,
    /// `Some(None)`: no sideslip limit.
    pub sideslip_limit: Option<Option<f64>>,
    /// Domain randomization ([`TaskConfig::randomize`]); None: off, the default.
    pub randomize: Option<Randomization>,
    pub action_penalty: Option<f64>,
    /// The weights over the defaults but `action_change` (`action_penalty` above).
    pub reward_weights: Option<RewardWeights>,
}

impl TaskOptions {
    /// The validated configuration.
    pub fn build(self) -> Result<TaskConfig> {
        let d = TaskConfig::default();
        let control_rate = self.control_rate.unwrap_or(d.control_rate);
        let kind = self.plant.unwrap_or(Plant::Realistic);
        let preset = kind.config();
        let plant = PlantConfig {
            actuators: self.actuators.unwrap_or(preset.actuators),
            rotational_gusts: self.rotational_gusts.unwrap_or(preset.rotational_gusts),
            sensors: self.sensors.unwrap_or(preset.sensors),
            action_delay: self.action_delay.unwrap_or(preset.action_delay),
            sideslip_limit: self.sideslip_limit.unwrap_or(preset.sideslip_limit),
        };
        let mut airframe = self.airframe.unwrap_or_else(Airframe::zagi);
        // Derived on the airframe as published (before the plant's deflection drag).
        let glide_slope = match self.glide_slope {
            Some(g) => g,
            None => derived_glide_slope(&airframe)?,
        };
        let approach_speed = match self.approach_speed {
            Some(v) => v,
            // A glide slope out of its range is left for `validate` to name.
            None if (1f64.to_radians()..=10f64.to_radians()).contains(&glide_slope) => {
                derived_approach_speed(&airframe, glide_slope)?
            }
            None => d.approach_speed,
        };
        airframe.deflection_drag = self
            .deflection_drag
            .unwrap_or(kind.deflection_drag(airframe.deflection_drag));
        let config = TaskConfig {
            airframe,
            turbulence: self.turbulence.unwrap_or(d.turbulence),
            gust_model: self.gust_model.unwrap_or(d.gust_model),
            wind_speed: self.wind_speed.unwrap_or(d.wind_speed),
            wind_direction: self.wind_direction.unwrap_or(d.wind_direction),
            glide_slope,
            approach_speed,
            dispersion: self.dispersion.unwrap_or(d.dispersion),
            start_distance: self.start_distance.unwrap_or(d.start_distance),
            control_rate,
            substeps: self.substeps.unwrap_or_else(|| default_substeps(control_rate)),
            plant,
            randomize: self.randomize,
            reward_weights: RewardWeights {
                action_change: self.action_penalty.unwrap_or(ACTION_PENALTY),
                ..self.reward_weights.unwrap_or(d.reward_weights)
            },
        };
        config.validate()?;
        Ok(config)
    }
}

/// The steepest glide slope the task gives an airframe, deg: a small UAV's usual 3–6°
/// approach path, at the steep end the Zagi's published model trims at its approach speed
/// (its steepest steady descent at 13 m/s is about 4.8°).
pub const GLIDE_SLOPE_DEG: f64 = 4.0;

/// The step, deg, by which [`derived_glide_slope`] shallows the path.
pub const GLIDE_SLOPE_STEP_DEG: f64 = 0.5;

/// The tailwind, as a share of the approach speed, whose steepening of the air path the
/// glide slope leaves room for: on a path fixed over the ground a tailwind W steepens the
/// descent through the air from γ to about γ (1 + W/V).
pub const TAILWIND_ALLOWANCE: f64 = 0.5;

/// The airframe's glide slope (rad): the steepest multiple of [`GLIDE_SLOPE_STEP_DEG`] up
/// to [`GLIDE_SLOPE_DEG`] whose descent, steepened by a tailwind of [`TAILWIND_ALLOWANCE`]
/// × its approach speed ([`derived_approach_speed`]), the airframe still trims with a drag
/// that never helps (its own physical wing, whatever the plant). The Zagi gets 4° (its
/// steepest such descent at 13 m/s is beyond 6°); the slippery X8, whose steepest descent
/// at 12.5 m/s is about 4.9°, gets 3° (on 4° its calm-air touchdowns in a 4–6 m/s tailwind
/// came in above 1.3 V_s: docs/airframes.md). An error names `glide_slope` when no slope
/// down to 1° qualifies.
pub fn derived_glide_slope(airframe: &Airframe) -> Result<f64> {
    let model = SixDof::new(realistic_airframe(airframe.clone()));
    let steps = ((GLIDE_SLOPE_DEG - 1.0) / GLIDE_SLOPE_STEP_DEG).round() as usize;
    for k in 0..=steps {
        let gamma = (GLIDE_SLOPE_DEG - k as f64 * GLIDE_SLOPE_STEP_DEG).to_radians();
        let Ok(va) = derived_approach_speed(airframe, gamma) else {
            continue;
        };
        let steepened = (gamma.tan() * (1.0 + TAILWIND_ALLOWANCE)).atan();
        if trim_six_dof(&model, &TrimTarget::straight(va, -steepened)).is_ok() {
            return Ok(gamma);
        }
    }
    Err(Error::invalid(
        "glide_slope",
        format!(
            "the airframe '{}' trims no glide slope from {GLIDE_SLOPE_DEG} down to 1 deg with room for a tailwind: give glide_slope",
            airframe.name
        ),
    ))
}

/// The least approach speed, in stall speeds (V_ref = 1.3 V_s, the usual reference speed of
/// a landing approach).
pub const APPROACH_SPEED_RATIO: f64 = 1.3;

/// The descent-angle margin, deg, that the approach trim's throttle must be able to take
/// away: throttle to idle steepens the path by at least this much, so the energy loop can
/// still slow and steepen in a gust.
pub const THROTTLE_MARGIN_DEG: f64 = 0.5;

/// The step on which the derived approach speed is rounded up, m/s.
pub const APPROACH_SPEED_STEP: f64 = 0.5;

/// The airframe's approach speed on `glide_slope` (rad): the least multiple of
/// [`APPROACH_SPEED_STEP`] at or above [`APPROACH_SPEED_RATIO`] × V_s at which the airframe
/// (as published) trims the descent with the throttle able to steepen it by
/// [`THROTTLE_MARGIN_DEG`], i.e. T(δt*) − T(0) ≥ m g sin(margin). The Zagi gets 13 m/s
/// (1.3 V_s = 11.2 m/s; at 12.5 m/s its 4° descent needs δt* = 0.02, nearly idle), the X8
/// its own (docs/airframes.md). An error names `approach_speed` when no speed up to 30 m/s
/// qualifies.
pub fn derived_approach_speed(airframe: &Airframe, glide_slope: f64) -> Result<f64> {
    let model = SixDof::new(airframe.clone());
    let least = APPROACH_SPEED_RATIO * stall_speed(airframe);
    let margin = airframe.mass * airframe.gravity * THROTTLE_MARGIN_DEG.to_radians().sin();
    let first = (least / APPROACH_SPEED_STEP).ceil() as usize;
    let last = (30.0 / APPROACH_SPEED_STEP).floor() as usize;
    for i in first..=last {
        let va = i as f64 * APPROACH_SPEED_STEP;
        if let Ok(trim) = trim_six_dof(&model, &TrimTarget::straight(va, -glide_slope)) {
            let braking = crate::dynamics::aero::thrust(airframe, va, trim.controls.delta_t)
                - crate::dynamics::aero::thrust(airframe, va, 0.0);
            if braking >= margin {
                return Ok(va);
            }
        }
    }
    Err(Error::invalid(
        "approach_speed",
        format!(
            "the airframe '{}' trims no {:.2} deg descent between {least:.1} and 30 m/s with the throttle margin: give approach_speed or glide_slope",
            airframe.name,
            glide_slope.to_degrees()
        ),
    ))
}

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

/// The finest RK4 step the task accepts, s (integration at 100 Hz or finer).
pub const MAX_INTEGRATION_STEP: f64 = 0.01 + 1e-12;

impl Default for TaskConfig {
    /// The Zagi in light turbulence, wind 0–4 m/s from any direction, its derived 4° glide
    /// slope at its derived 13 m/s ([`derived_glide_slope`], [`derived_approach_speed`]),
    /// dispersion 1, 300 m out,
    /// 50 Hz control with 2 RK4 sub-steps (100 Hz), the realistic plant, no randomization.
    fn default() -> Self {
        let zagi = Airframe::zagi();
        let glide_slope = derived_glide_slope(&zagi).expect("the Zagi has a glide slope");
        let approach_speed = derived_approach_speed(&zagi, glide_slope).expect("the Zagi trims its approach");
        TaskConfig {
            airframe: realistic_airframe(zagi),
            turbulence: Turbulence::Light,
            gust_model: GustModel::MilF8785c,
            wind_speed: (0.0, 4.0),
            wind_direction: (-std::f64::consts::PI, std::f64::consts::PI),
            glide_slope,
            approach_speed,
            dispersion: 1.0,
            start_distance: 300.0,
            control_rate: 50.0,
            substeps: 2,
            plant: PlantConfig::default(),
            randomize: None,
            reward_weights: RewardWeights::default(),
        }
    }
}

/// `airframe` with the deflection drag the realistic plant gives it.
pub fn realistic_airframe(airframe: Airframe) -> Airframe {
    Airframe {
        deflection_drag: Plant::Realistic.deflection_drag(airframe.deflection_drag),
        ..airframe
    }
}

/// The least number of sub-steps that integrates at 100 Hz or finer at `control_rate` Hz.
pub fn default_substeps(control_rate: f64) -> usize {
    if control_rate.is_finite() && control_rate > 0.0 {
        ((100.0 / control_rate) - 1e-9).ceil().max(1.0) as usize
    } else {
        1
    }
}

impl TaskConfig {
    /// Checks every field except the trim (see [`LandingTask::new`](crate::task::episode::LandingTask::new)); errors name the field.
    pub fn validate(&self) -> Result<()> {
        self.airframe.validate()?;
        self.plant.validate()?;
        if let Some(r) = &self.randomize {
            r.validate_for(&self.airframe, self.plant.actuators.as_ref())?;
        }
        self.reward_weights.validate()?;
        let (lo, hi) = self.wind_speed;
        require_finite("wind_speed", lo)?;
        require_finite("wind_speed", hi)?;
        if lo < 0.0 || hi < lo {
            return Err(Error::invalid(
                "wind_speed",
                format!("need 0 <= min <= max, got ({lo}, {hi})"),
            ));
        }
        require_positive("approach_speed", self.approach_speed)?;
        if !(5.0..=30.0).contains(&self.approach_speed) {
            return Err(Error::invalid(
                "approach_speed",
                format!("must lie in [5, 30] m/s, got {}", self.approach_speed),
            ));
        }
        if hi > 0.6 * self.approach_speed {
            return Err(Error::invalid(
                "wind_speed",
                format!(
                    "the maximum {hi} m/s must not exceed 60 % of the approach speed ({} m/s)",
                    0.6 * self.approach_speed
                ),
            ));
        }
        let (dlo, dhi) = self.wind_direction;
        require_finite("wind_direction", dlo)?;
        require_finite("wind_direction", dhi)?;
        if dhi < dlo || dhi - dlo > 2.0 * std::f64::consts::PI + 1e-9 {
            return Err(Error::invalid(
                "wind_direction",
                format!("need min <= max within 2 pi rad, got ({dlo}, {dhi})"),
            ));
        }
        require_positive("glide_slope", self.glide_slope)?;
        let (gmin, gmax) = (1f64.to_radians(), 10f64.to_radians());
        if !(gmin..=gmax).contains(&self.glide_slope) {
            return Err(Error::invalid(
                "glide_slope",
                format!(
                    "must lie in [{gmin:.4}, {gmax:.4}] rad (1 to 10 deg), got {}",
                    self.glide_slope
                ),
            ));
        }
        require_finite("dispersion", self.dispersion)?;
        if !(0.0..=3.0).contains(&self.dispersion) {
            return Err(Error::invalid(
                "dispersion",
                format!("must lie in [0, 3], got {}", self.dispersion),
            ));
        }
        require_finite("start_distance", self.start_distance)?;
        if !(100.0..=1000.0).contains(&self.start_distance) {
            return Err(Error::invalid(
                "start_distance",
                format!("must lie in [100, 1000] m, got {}", self.start_distance),
            ));
        }
        require_positive("control_rate", self.control_rate)?;
        if !(5.0..=500.0).contains(&self.control_rate) {
            return Err(Error::invalid(
                "control_rate",
                format!("must lie in [5, 500] Hz, got {}", self.control_rate),
            ));
        }
        if self.substeps == 0 || self.substeps > 100 {
            return Err(Error::invalid(
                "substeps",
                format!("must lie in [1, 100], got {}", self.substeps),
            ));
        }
        if self.integration_step() > MAX_INTEGRATION_STEP {
            return Err(Error::invalid(
                "substeps",
                format!(
                    "RK4 must run at 100 Hz or finer: {} Hz x {} sub-steps is {:.1} Hz; use substeps >= {}",
                    self.control_rate,
                    self.substeps,
                    self.control_rate * self.substeps as f64,
                    default_substeps(self.control_rate)
                ),
            ));
        }
        Ok(())
    }

    /// The RK4 step, s.
    pub fn integration_step(&self) -> f64 {
        1.0 / (self.control_rate * self.substeps as f64)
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
    /// lateral path law). Where deflection never lowers the drag (the realistic plant) the
    /// path law weighs the roll rate more (Bryson 0.3 rad/s, not 1) and the course error
    /// less (30°, not 10°). With the default weights the yaw-rate gain (K_r ≈ −9.7 rad of
    /// aileron per rad/s) turned the start's body-rate dispersion (±0.05 rad/s) into a full
    /// aileron and a 35–48° bank in the first second, and the slow recapture left 4–12 of
    /// 300 calm approaches in a 0–6 m/s crosswind off the strip, 1–5 m downwind; with these
    /// weights 0–1 of 300 (docs/plant.md). Behind typical sensors the looser course weight
    /// costs calm landings (7–11 % against 21–23 % with the default weights), so that plant,
    /// and the thesis' plant, keep the default weights. On the realistic plant, behind either
    /// sensor suite, the path law feeds back the course error scaled to the design's
    /// cross-track rate ([`LqrDesign::path_rate_course`]): with χ − χ_q itself a calm 4 m/s
    /// headwind doubled the loop's gain at the touchdown speed and every such approach rolled
    /// into the ground or sank (0 of 30; 30 of 30 with it).
    pub fn lqr_design(&self) -> LqrDesign {
        let mut design = LqrDesign::default();
        if self.airframe.deflection_drag.never_lowers_drag() && self.plant.sensors == SensorSuite::Ideal {
            design.path_max.p = LANDING_PATH_ROLL_RATE;
            design.path_max.course_error = LANDING_PATH_COURSE_ERROR.to_radians();
        }
        if self.airframe.deflection_drag.never_lowers_drag() {
            design.path_rate_course = true;
        }
        design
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

/// The steepest glide slope (rad) with a steady trimmed descent at `va`, by bisection on
/// γ ∈ [0, 10°]; None when not even level flight trims.
pub fn steepest_glide_slope(model: &SixDof, va: f64) -> Option<f64> {
    let feasible = |g: f64| trim_six_dof(model, &TrimTarget::straight(va, -g)).is_ok();
    if !feasible(0.0) {
        return None;
    }
    let (mut lo, mut hi) = (0.0, 10f64.to_radians());
    if feasible(hi) {
        return Some(hi);
    }
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if feasible(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo)
}

/// The trimmed descent of a configuration, with a trim failure turned into an error that
/// names the argument to change.
pub fn approach_trim(model: &SixDof, config: &TaskConfig) -> Result<SixDofTrim> {
    let target = TrimTarget::straight(config.approach_speed, -config.glide_slope);
    match trim_six_dof(model, &target) {
        Ok(t) => Ok(t),
        Err(Error::TrimInfeasible { limit, required, bound }) if limit == "alpha_stall" => Err(Error::invalid(
            "approach_speed",
            format!(
                "{} m/s is too slow to trim a {:.2} deg descent: alpha would be {required:.3} rad (stall {bound:.3} rad)",
                config.approach_speed,
                config.glide_slope.to_degrees()
            ),
        )),
        Err(Error::TrimInfeasible { limit, required, bound }) => {
            let steepest = steepest_glide_slope(model, config.approach_speed);
            let hint = match steepest {
                Some(g) => format!(
                    "; the steepest steady descent at {} m/s is about {g:.4} rad ({:.2} deg): use glide_slope <= {g:.4}",
                    config.approach_speed,
                    g.to_degrees()
                ),
                None => String::new(),
            };
            Err(Error::invalid(
                "glide_slope",
                format!(
                    "the airframe cannot fly a steady {:.4} rad ({:.2} deg) descent at {} m/s: the trim needs {limit} = {required:.4} (limit {bound:.4}){hint}",
                    config.glide_slope,
                    config.glide_slope.to_degrees(),
                    config.approach_speed
                ),
            ))
        }
        Err(e) => Err(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::field_of;

    /// The rule gives the Zagi the 13 m/s it has always flown, and the X8 its own speed,
    /// each the least step above 1.3 V_s at which the descent keeps its throttle margin.
    #[test]
    fn the_approach_speed_is_derived_from_the_airframe() {
        let slope = GLIDE_SLOPE_DEG.to_radians();
        assert_eq!(derived_approach_speed(&Airframe::zagi(), slope).unwrap(), 13.0);
        assert_eq!(TaskConfig::default().approach_speed, 13.0);
        let x8 = Airframe::x8();
        let v = derived_approach_speed(&x8, slope).unwrap();
        assert!(v >= APPROACH_SPEED_RATIO * stall_speed(&x8), "{v}");
        let below = v - APPROACH_SPEED_STEP;
        let model = SixDof::new(x8.clone());
        let margin = x8.mass * x8.gravity * THROTTLE_MARGIN_DEG.to_radians().sin();
        let braking = |va: f64| {
            trim_six_dof(&model, &TrimTarget::straight(va, -slope)).map(|t| {
                crate::dynamics::aero::thrust(&x8, va, t.controls.delta_t) - crate::dynamics::aero::thrust(&x8, va, 0.0)
            })
        };
        assert!(braking(v).unwrap() >= margin);
        assert!(below < APPROACH_SPEED_RATIO * stall_speed(&x8) || braking(below).map_or(true, |b| b < margin));
        let built = TaskOptions {
            airframe: Some(x8),
            ..TaskOptions::default()
        }
        .build()
        .unwrap();
        assert_eq!(built.approach_speed, v);
    }

    /// The Zagi keeps its 4° path; the slippery X8 gets the steepest slope whose descent a
    /// tailwind of half its approach speed does not steepen past its steepest trim.
    #[test]
    fn the_glide_slope_is_derived_from_the_airframe() {
        assert_eq!(
            derived_glide_slope(&Airframe::zagi()).unwrap(),
            GLIDE_SLOPE_DEG.to_radians()
        );
        assert_eq!(TaskConfig::default().glide_slope, 4f64.to_radians());
        let x8 = Airframe::x8();
        let gamma = derived_glide_slope(&x8).unwrap();
        assert_eq!(gamma, 3f64.to_radians());
        let va = derived_approach_speed(&x8, gamma).unwrap();
        let steepest = steepest_glide_slope(&SixDof::new(x8.clone()), va).unwrap();
        let steeper = gamma + GLIDE_SLOPE_STEP_DEG.to_radians();
        assert!((gamma.tan() * (1.0 + TAILWIND_ALLOWANCE)).atan() <= steepest);
        assert!(
            (steeper.tan() * (1.0 + TAILWIND_ALLOWANCE)).atan() > steepest,
            "{steepest}"
        );
        let given = TaskOptions {
            airframe: Some(x8),
            glide_slope: Some(4f64.to_radians()),
            ..TaskOptions::default()
        }
        .build()
        .unwrap();
        assert_eq!(given.glide_slope, 4f64.to_radians());
    }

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

    #[test]
    fn a_wing_too_heavy_for_the_task_names_approach_speed() {
        // A wing loading whose 1.3 V_s lies above the 30 m/s the task accepts.
        let heavy = Airframe {
            mass: 40.0,
            ..Airframe::zagi()
        };
        assert!(APPROACH_SPEED_RATIO * stall_speed(&heavy) > 30.0);
        let err = derived_approach_speed(&heavy, 4f64.to_radians()).unwrap_err();
        assert_eq!(field_of(err), "approach_speed");
    }
}
