//! The task's settings ([`TaskConfig`], the keyword arguments of `ZagiLanding-v0`: their
//! names and plain values are [`crate::task::keywords`]') and their validation; the
//! approach they derive from the airframe is [`crate::task::approach`], the reference
//! policies' tuning and the glide path [`crate::task::tuning`].
//!
//! The runway frame is the NED origin with heading north (x = north, y = east, h = −p_d;
//! see [`crate::control::flight`]). The glide path is the landing guidance's
//! ([`crate::guidance::landing::LandingConfig`] with this task's approach speed and glide
//! slope): h_gs(x) = h_aim − x tan γ_gs, with h_aim chosen so that the nominal flare from
//! 2 m lands 5 m past the aim point.

use crate::dynamics::actuators::ActuatorConfig;
use crate::dynamics::params::Airframe;
use crate::dynamics::params::DeflectionDrag;
use crate::dynamics::sensors::SensorFaults;
use crate::dynamics::wind::{GustModel, Turbulence};
use crate::error::{require_finite, require_positive, Error, Result};
use crate::task::approach::{derived_approach, derived_approach_speed, realistic_airframe};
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
    /// Sensor faults ([`SensorFaults`]; none by default), for the typical or EKF sensors.
    pub sensor_faults: SensorFaults,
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
    pub sensor_faults: Option<SensorFaults>,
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
        let (glide_slope, approach_speed) = match (self.glide_slope, self.approach_speed) {
            (Some(g), Some(v)) => (g, v),
            (None, given) => {
                let (g, v) = derived_approach(&airframe)?;
                (g, given.unwrap_or(v))
            }
            // A glide slope out of its range is left for `validate` to name.
            (Some(g), None) if (1f64.to_radians()..=10f64.to_radians()).contains(&g) => {
                (g, derived_approach_speed(&airframe, g)?)
            }
            (Some(g), None) => (g, d.approach_speed),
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
            sensor_faults: self.sensor_faults.unwrap_or_default(),
        };
        config.validate()?;
        Ok(config)
    }
}

/// The finest RK4 step the task accepts, s (integration at 100 Hz or finer).
pub const MAX_INTEGRATION_STEP: f64 = 0.01 + 1e-12;

impl Default for TaskConfig {
    /// The Zagi in light turbulence, wind 0–4 m/s from any direction, its derived 4° glide
    /// slope at its derived 13 m/s ([`derived_approach`]),
    /// dispersion 1, 300 m out,
    /// 50 Hz control with 2 RK4 sub-steps (100 Hz), the realistic plant, no randomization.
    fn default() -> Self {
        // The Zagi's derived approach, computed once (each takes a few dozen trims).
        static APPROACH: std::sync::OnceLock<(f64, f64)> = std::sync::OnceLock::new();
        let zagi = Airframe::zagi();
        let &(glide_slope, approach_speed) =
            APPROACH.get_or_init(|| derived_approach(&zagi).expect("the Zagi trims its approach"));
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
            sensor_faults: SensorFaults::default(),
        }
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

/// `value` finite and within `[lo, hi]` (`unit` after the range in the message), else an
/// error naming `field`.
fn in_range(field: &str, value: f64, (lo, hi): (f64, f64), unit: &str) -> Result<()> {
    require_finite(field, value)?;
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            format!("must lie in [{lo}, {hi}]{unit}, got {value}"),
        ))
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
        self.sensor_faults.validate()?;
        let sensors_drawn = self.randomize.as_ref().is_some_and(|r| r.sensors > 0.0);
        if self.sensor_faults.any() && self.plant.sensors == SensorSuite::Ideal && !sensors_drawn {
            return Err(Error::invalid(
                "sensor_faults",
                "act on the sensors: set sensors='typical' or 'ekf' (the ideal sensors have none)",
            ));
        }
        self.validate_wind()?;
        self.validate_approach()?;
        self.validate_rates()
    }

    /// The steady wind's speed and direction ranges.
    fn validate_wind(&self) -> Result<()> {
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
        in_range("approach_speed", self.approach_speed, (5.0, 30.0), " m/s")?;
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
        Ok(())
    }

    /// The glide slope, the start's dispersion and distance.
    fn validate_approach(&self) -> Result<()> {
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
        in_range("dispersion", self.dispersion, (0.0, 3.0), "")?;
        in_range("start_distance", self.start_distance, (100.0, 1000.0), " m")
    }

    /// The control rate and the RK4 sub-steps.
    fn validate_rates(&self) -> Result<()> {
        require_positive("control_rate", self.control_rate)?;
        in_range("control_rate", self.control_rate, (5.0, 500.0), " Hz")?;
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
}
