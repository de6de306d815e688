//! The thesis' four closed-loop simulations (thesis ch. 5) with either autopilot.
//!
//! | scenario | operating point (design trim) | start | guidance |
//! |---|---|---|---|
//! | `straight` | 15 m/s, level | level trim 5 m low, 1 m/s slow, 10 m right of the line | line along x at h = 100 m |
//! | `turn` | 15 m/s, level, R = 100 m right | on the circle in the turn trim | clockwise orbit, h = 100 m |
//! | `climbing_turn` | 15 m/s, ḣ = 1.5 m/s, R = 100 m | on the circle in the climbing-turn trim | orbit, h_ref = 100 m + 1.5 t |
//! | `landing` | 13 m/s, γ = −4° | a `ZagiLanding-v0` episode without dispersion, 300 m out | [`LandingGuidance`](crate::guidance::landing::LandingGuidance) in the reference policy |
//!
//! The runway (frame) is the NED origin heading north; the crosswind blows from the right
//! of that heading (from the east). The straight and turning runs step the 6-DoF
//! simulator at `dt` (RK4) with the Dryden gusts seeded by `seed`, and record a [`Sample`]
//! per step.
//!
//! The landing is the landing task's own episode ([`LandingTask`]), so the two cannot
//! drift: a [`TaskConfig`] with the scenario's approach speed and glide slope, no start
//! dispersion, a steady wind of `crosswind` from the right, the scenario's turbulence,
//! control at 1/`dt` Hz; reset with `seed` (which seeds the gusts through the task's RNG)
//! and flown by the [`ReferencePolicy`] of the chosen autopilot from the observation. It
//! ends where the episode ends (the interpolated touchdown, a crash or leaving the
//! corridor), and a touchdown is judged by [`crate::guidance::touchdown::judge`].
//!
//! [`Metrics`]: tracking RMS errors (altitude, airspeed, course, path — cross-track or
//! radius — and climb rate) over the samples from `metrics_start` on. Control effort and
//! variation are the evaluation's (`zagi.metrics`), computed from the samples' controls.

use std::str::FromStr;

use crate::analysis::trim::{trim_six_dof, SixDofTrim, TrimTarget};
use crate::control::autopilot::Autopilot;
use crate::control::commands::{Commands, FlightMode};
use crate::control::flight::Runway;
use crate::control::kind::{AnyAutopilot, ControllerKind};
use crate::control::lqr_autopilot::LqrDesign;
use crate::control::pid_autopilot::PidDesign;
use crate::control::Flight;
use crate::dynamics::models::six_dof::{self, Controls, SixDof};
use crate::dynamics::models::Model;
use crate::dynamics::params::Airframe;
use crate::dynamics::simulator::Simulator;
use crate::dynamics::wind::{GustModel, Turbulence, Wind};
use crate::error::{require_finite, require_positive, Error, Result};
use crate::guidance::landing::LandingConfig;
use crate::guidance::path::{Orbit, StraightLine};
use crate::guidance::touchdown::{self, FailReason, Touchdown};
use crate::math::wrap_angle;
use crate::task::action::{action_to_controls, clip_action};
use crate::task::config::{default_substeps, TaskConfig};
use crate::task::episode::LandingTask;
use crate::task::observation::OBSERVATION_SIZE;
use crate::task::plant::{Plant, PlantConfig};
use crate::task::policy::ReferencePolicy;

/// The four simulations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ScenarioKind {
    /// Straight level flight, settling from an offset.
    Straight,
    /// Constant-altitude orbit.
    Turn,
    /// Orbit with a constant climb rate.
    ClimbingTurn,
    /// Approach, flare and touchdown.
    Landing,
}

impl ScenarioKind {
    /// The four simulations, in the thesis' order.
    pub const ALL: [ScenarioKind; 4] = [
        ScenarioKind::Straight,
        ScenarioKind::Turn,
        ScenarioKind::ClimbingTurn,
        ScenarioKind::Landing,
    ];

    /// Lower-case name.
    pub fn name(&self) -> &'static str {
        match self {
            ScenarioKind::Straight => "straight",
            ScenarioKind::Turn => "turn",
            ScenarioKind::ClimbingTurn => "climbing_turn",
            ScenarioKind::Landing => "landing",
        }
    }
}

impl FromStr for ScenarioKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "straight" => Ok(ScenarioKind::Straight),
            "turn" => Ok(ScenarioKind::Turn),
            "climbing_turn" => Ok(ScenarioKind::ClimbingTurn),
            "landing" => Ok(ScenarioKind::Landing),
            _ => Err(Error::invalid(
                "scenario",
                format!("unknown scenario '{s}'; expected straight, turn, climbing_turn or landing"),
            )),
        }
    }
}

/// Cruise speed of the straight and turning scenarios, m/s.
pub const CRUISE_SPEED: f64 = 15.0;
/// Altitude of the straight and turning scenarios, m.
pub const CRUISE_ALTITUDE: f64 = 100.0;
/// Orbit radius of the turning scenarios, m.
pub const ORBIT_RADIUS: f64 = 100.0;
/// Climb rate of the climbing turn, m/s.
pub const CLIMB_RATE: f64 = 1.5;
/// Distance of the landing start before the aim point, m.
pub const LANDING_START: f64 = 300.0;

fn serialize_turbulence<S: serde::Serializer>(t: &Turbulence, s: S) -> std::result::Result<S::Ok, S::Error> {
    s.serialize_str(t.name())
}

/// One simulation's settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ScenarioConfig {
    /// Which simulation.
    pub scenario: ScenarioKind,
    /// Which autopilot.
    pub controller: ControllerKind,
    /// Dryden turbulence level.
    #[serde(serialize_with = "serialize_turbulence")]
    pub turbulence: Turbulence,
    /// Steady crosswind from the right of the runway heading, m/s.
    pub crosswind: f64,
    /// Gust seed.
    pub seed: u64,
    /// Step, s.
    pub dt: f64,
    /// Time limit, s.
    pub duration: f64,
    /// Metrics are taken over t ≥ metrics_start, s.
    pub metrics_start: f64,
    /// Landing guidance parameters (landing only).
    pub landing: LandingConfig,
    /// The airframe.
    pub airframe: Airframe,
    /// PID design choices.
    pub pid: PidDesign,
    /// LQR design choices (also the PID autopilot's lateral law).
    pub lqr: LqrDesign,
    /// The landing's plant (its deflection drag: the airframe's): `None` flies the thesis'
    /// plant with the design choices and guidance above; a plant flies the landing task's
    /// own reference policy for it ([`ReferencePolicy::new`]). The other scenarios always
    /// fly the thesis' plant.
    pub plant: Option<PlantConfig>,
}

impl ScenarioConfig {
    /// Defaults for a scenario: calm air, seed 0, dt = 0.01 s; durations 60 s (straight),
    /// 120 s (turns, metrics from 30 s), 60 s (landing; it ends at touchdown).
    pub fn new(scenario: ScenarioKind, controller: ControllerKind) -> ScenarioConfig {
        let (duration, metrics_start) = match scenario {
            ScenarioKind::Straight => (60.0, 0.0),
            ScenarioKind::Turn | ScenarioKind::ClimbingTurn => (120.0, 30.0),
            ScenarioKind::Landing => (60.0, 0.0),
        };
        ScenarioConfig {
            scenario,
            controller,
            turbulence: Turbulence::None,
            crosswind: 0.0,
            seed: 0,
            dt: 0.01,
            duration,
            metrics_start,
            landing: LandingConfig::default(),
            airframe: Airframe::zagi(),
            pid: PidDesign::default(),
            lqr: LqrDesign::default(),
            plant: None,
        }
    }

    /// The scenario flown by another airframe: the landing on the airframe's derived glide
    /// slope and approach speed ([`crate::task::approach::derived_approach`]); the thesis'
    /// cruise scenarios at their own speeds.
    pub fn with_airframe(mut self, airframe: Airframe) -> Result<ScenarioConfig> {
        (self.landing.glide_slope, self.landing.approach_speed) = crate::task::approach::derived_approach(&airframe)?;
        self.airframe = airframe;
        Ok(self)
    }

    /// Checks the fields.
    pub fn validate(&self) -> Result<()> {
        require_positive("dt", self.dt)?;
        require_positive("duration", self.duration)?;
        require_finite("crosswind", self.crosswind)?;
        let airspeed = self.operating_point().va;
        if self.crosswind.abs() > 0.6 * airspeed {
            return Err(Error::invalid(
                "crosswind",
                format!(
                    "|{}| m/s exceeds 60 % of the scenario's {airspeed} m/s airspeed",
                    self.crosswind
                ),
            ));
        }
        require_finite("metrics_start", self.metrics_start)?;
        if self.duration / self.dt > 1e7 {
            return Err(Error::invalid("duration", "more than 1e7 steps"));
        }
        self.airframe.validate()?;
        self.landing.validate()
    }

    /// The design operating point of the scenario.
    pub fn operating_point(&self) -> TrimTarget {
        match self.scenario {
            ScenarioKind::Straight => TrimTarget::straight(CRUISE_SPEED, 0.0),
            ScenarioKind::Turn => TrimTarget {
                va: CRUISE_SPEED,
                gamma: 0.0,
                radius: ORBIT_RADIUS,
            },
            ScenarioKind::ClimbingTurn => TrimTarget {
                va: CRUISE_SPEED,
                gamma: (CLIMB_RATE / CRUISE_SPEED).asin(),
                radius: ORBIT_RADIUS,
            },
            ScenarioKind::Landing => TrimTarget::straight(self.landing.approach_speed, -self.landing.glide_slope),
        }
    }
}

/// One recorded step (the state at the start of the step and the controls applied over it).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Along-track position, m.
    pub x: f64,
    /// Cross-track position, m.
    pub y: f64,
    /// Height, m.
    pub h: f64,
    /// Altitude command, m.
    pub h_ref: f64,
    /// Vertical speed, m/s.
    pub h_dot: f64,
    /// Climb-rate command, m/s.
    pub h_dot_ref: f64,
    /// Airspeed, m/s.
    pub va: f64,
    /// Airspeed command, m/s.
    pub va_ref: f64,
    /// Course, rad.
    pub course: f64,
    /// Course command, rad.
    pub course_ref: f64,
    /// Path error (cross-track, or distance minus radius for orbits), m.
    pub path_error: f64,
    /// Roll, rad.
    pub phi: f64,
    /// Pitch, rad.
    pub theta: f64,
    /// Heading, rad.
    pub psi: f64,
    /// Angle of attack, rad.
    pub alpha: f64,
    /// Sideslip, rad.
    pub beta: f64,
    /// Roll rate, rad/s.
    pub p: f64,
    /// Pitch rate, rad/s.
    pub q: f64,
    /// Yaw rate, rad/s.
    pub r: f64,
    /// Elevator (applied), rad.
    pub delta_e: f64,
    /// Aileron (applied), rad.
    pub delta_a: f64,
    /// Throttle (applied).
    pub delta_t: f64,
    /// Guidance phase.
    pub mode: FlightMode,
}

impl Sample {
    /// The sample of a measured flight, the commands it flies to, its path error and the
    /// controls applied over the step (after the model's limits).
    pub fn new(f: &Flight, commands: &Commands, path_error: f64, applied: &Controls) -> Sample {
        Sample {
            t: f.time,
            x: f.x,
            y: f.y,
            h: f.h,
            h_ref: commands.altitude,
            h_dot: f.h_dot,
            h_dot_ref: commands.climb_rate,
            va: f.va,
            va_ref: commands.airspeed,
            course: f.course,
            course_ref: commands.course,
            path_error,
            phi: f.phi,
            theta: f.theta,
            psi: f.psi,
            alpha: f.alpha,
            beta: f.beta,
            p: f.p,
            q: f.q,
            r: f.r,
            delta_e: applied.delta_e,
            delta_a: applied.delta_a,
            delta_t: applied.delta_t,
            mode: commands.mode,
        }
    }

    /// Names of the numeric fields, in [`Sample::values`] order (the mode is separate).
    pub const NAMES: [&'static str; 23] = [
        "t",
        "x",
        "y",
        "h",
        "h_ref",
        "h_dot",
        "h_dot_ref",
        "va",
        "va_ref",
        "course",
        "course_ref",
        "path_error",
        "phi",
        "theta",
        "psi",
        "alpha",
        "beta",
        "p",
        "q",
        "r",
        "delta_e",
        "delta_a",
        "delta_t",
    ];

    /// The numeric fields in [`Sample::NAMES`] order.
    pub fn values(&self) -> [f64; 23] {
        [
            self.t,
            self.x,
            self.y,
            self.h,
            self.h_ref,
            self.h_dot,
            self.h_dot_ref,
            self.va,
            self.va_ref,
            self.course,
            self.course_ref,
            self.path_error,
            self.phi,
            self.theta,
            self.psi,
            self.alpha,
            self.beta,
            self.p,
            self.q,
            self.r,
            self.delta_e,
            self.delta_a,
            self.delta_t,
        ]
    }
}

/// Tracking and control figures of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Metrics {
    /// RMS of h − h_ref, m.
    pub altitude_rms: f64,
    /// RMS of V_a − V_c, m/s (approach only for landings: the flare cuts the throttle).
    pub airspeed_rms: f64,
    /// RMS of the course error, rad.
    pub course_rms: f64,
    /// RMS of the path error (cross-track, or radius error for orbits), m.
    pub path_rms: f64,
    /// Largest |path error|, m.
    pub path_max: f64,
    /// RMS of ḣ − ḣ_ref, m/s.
    pub climb_rate_rms: f64,
    /// Mean climb rate (h_end − h_start)/(t_end − t_start), m/s.
    pub mean_climb_rate: f64,
    /// Mean |h − h_ref| over the last 5 s, m.
    pub final_altitude_error: f64,
    /// Mean |V_a − V_c| over the last 5 s, m/s.
    pub final_airspeed_error: f64,
    /// Mean |path error| over the last 5 s, m.
    pub final_path_error: f64,
    /// Samples the metrics cover.
    pub samples: usize,
}

impl Metrics {
    /// Name–value pairs.
    pub fn to_pairs(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("altitude_rms", self.altitude_rms),
            ("airspeed_rms", self.airspeed_rms),
            ("course_rms", self.course_rms),
            ("path_rms", self.path_rms),
            ("path_max", self.path_max),
            ("climb_rate_rms", self.climb_rate_rms),
            ("mean_climb_rate", self.mean_climb_rate),
            ("final_altitude_error", self.final_altitude_error),
            ("final_airspeed_error", self.final_airspeed_error),
            ("final_path_error", self.final_path_error),
            ("samples", self.samples as f64),
        ]
    }

    /// Metrics of samples from `start` on.
    pub fn from_samples(samples: &[Sample], start: f64) -> Metrics {
        let s: Vec<&Sample> = samples.iter().filter(|s| s.t >= start).collect();
        let n = s.len();
        if n == 0 {
            return Metrics::default();
        }
        let rms = |f: &dyn Fn(&Sample) -> f64, keep: &dyn Fn(&Sample) -> bool| {
            let (sum, count) = s
                .iter()
                .filter(|x| keep(x))
                .fold((0.0, 0usize), |(a, c), x| (a + f(x).powi(2), c + 1));
            if count == 0 {
                0.0
            } else {
                (sum / count as f64).sqrt()
            }
        };
        let all = |_: &Sample| true;
        let powered = |x: &Sample| x.mode != FlightMode::Flare;
        let t_end = s[n - 1].t;
        let last: Vec<&&Sample> = s.iter().filter(|x| x.t >= t_end - 5.0).collect();
        let mean_abs = |f: &dyn Fn(&Sample) -> f64| last.iter().map(|x| f(x).abs()).sum::<f64>() / last.len() as f64;
        let duration = t_end - s[0].t;
        Metrics {
            altitude_rms: rms(&|x| x.h - x.h_ref, &all),
            airspeed_rms: rms(&|x| x.va - x.va_ref, &powered),
            course_rms: rms(&|x| wrap_angle(x.course - x.course_ref), &all),
            path_rms: rms(&|x| x.path_error, &all),
            path_max: s.iter().map(|x| x.path_error.abs()).fold(0.0, f64::max),
            climb_rate_rms: rms(&|x| x.h_dot - x.h_dot_ref, &all),
            mean_climb_rate: if duration > 0.0 {
                (s[n - 1].h - s[0].h) / duration
            } else {
                0.0
            },
            final_altitude_error: mean_abs(&|x| x.h - x.h_ref),
            final_airspeed_error: mean_abs(&|x| x.va - x.va_ref),
            final_path_error: mean_abs(&|x| x.path_error),
            samples: n,
        }
    }
}

/// A landing's touchdown: the figures and the verdict.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Landing {
    /// Touchdown figures.
    pub touchdown: Touchdown,
    /// Verdict.
    pub verdict: LandingVerdict,
}

/// The verdict of a touchdown as the scenario reports it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LandingVerdict {
    /// The episode's outcome ([`crate::task::outcome::Outcome::name`]).
    pub outcome: &'static str,
    /// Acceptable (good or success).
    pub success: bool,
    /// Good.
    pub good: bool,
    /// For a fail: the first criterion violated.
    pub reason: Option<FailReason>,
    /// The first figure outside the good band (None when good).
    pub not_good: Option<&'static str>,
}

/// What a run reports besides its samples.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ScenarioSummary<'a> {
    /// Tracking figures.
    pub metrics: &'a Metrics,
    /// Touchdown and verdict (None without a touchdown).
    pub landing: Option<Landing>,
    /// How a landing episode ended.
    pub end: Option<ScenarioEnd>,
}

/// How a landing episode ended (the task's outcome and reason, by name).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct ScenarioEnd {
    /// [`crate::task::outcome::Outcome::name`].
    pub outcome: &'static str,
    /// [`crate::task::outcome::Reason::name`].
    pub reason: &'static str,
}

/// A finished run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ScenarioRun {
    /// The settings.
    pub config: ScenarioConfig,
    /// One sample per step.
    pub samples: Vec<Sample>,
    /// Tracking figures.
    pub metrics: Metrics,
    /// Touchdown and verdict (landing only; None without a touchdown).
    pub landing: Option<Landing>,
    /// How the landing episode ended (landing only; None if the time ran out in the air).
    pub end: Option<ScenarioEnd>,
}

impl ScenarioRun {
    /// The figures besides the samples.
    pub fn summary(&self) -> ScenarioSummary<'_> {
        ScenarioSummary {
            metrics: &self.metrics,
            landing: self.landing,
            end: self.end,
        }
    }
}

/// The guidance law of a scenario.
#[derive(Debug, Clone)]
enum Guidance {
    Line {
        line: StraightLine,
        altitude: f64,
        airspeed: f64,
    },
    Orbit {
        orbit: Orbit,
        altitude: f64,
        climb_rate: f64,
        airspeed: f64,
    },
}

impl Guidance {
    fn update(&mut self, f: &Flight) -> (Commands, f64) {
        match self {
            Guidance::Line {
                line,
                altitude,
                airspeed,
            } => {
                let c = line.command(f.x, f.y);
                (
                    Commands {
                        course: c.course,
                        ..Commands::hold(c.course, *altitude, *airspeed)
                    },
                    c.path_error,
                )
            }
            Guidance::Orbit {
                orbit,
                altitude,
                climb_rate,
                airspeed,
            } => {
                let c = orbit.command(f.x, f.y, f.ground_speed);
                let cmd = Commands {
                    course_rate: c.course_rate,
                    climb_rate: *climb_rate,
                    mode: FlightMode::Orbit,
                    ..Commands::hold(c.course, *altitude + *climb_rate * f.time, *airspeed)
                };
                (cmd, c.path_error)
            }
        }
    }
}

/// Initial 6-DoF state: the trim's air-relative velocity and attitude at heading `psi`,
/// position (north, east, h), the ground velocity including the steady wind.
fn initial_state(
    trim: &SixDofTrim,
    psi: f64,
    north: f64,
    east: f64,
    h: f64,
    wind: &Wind,
    speed_scale: f64,
) -> six_dof::State {
    let x = six_dof::EulerState {
        psi,
        ..trim.state_at(north, east, h, speed_scale)
    };
    x.in_steady_wind(&wind.steady_ned).to_quaternion()
}

/// Runs one scenario.
pub fn run(config: &ScenarioConfig) -> Result<ScenarioRun> {
    config.validate()?;
    if config.scenario == ScenarioKind::Landing {
        return run_landing(config);
    }
    let model = SixDof::new(config.airframe.clone());
    let target = config.operating_point();
    let trim = trim_six_dof(&model, &target)?;
    let runway = Runway::ned();
    let wind = Wind::new(
        runway.crosswind_ned(config.crosswind),
        config.turbulence,
        GustModel::default(),
    )?;
    let mut autopilot =
        AnyAutopilot::with_designs(config.controller, &model, &target, &config.pid, &config.lqr, config.dt)?;
    // Crab into the wind on a north track: ψ = asin(V_w,cross / V_a).
    let crab = (config.crosswind / target.va).clamp(-0.9, 0.9).asin();
    let (x0, mut guidance) = match config.scenario {
        ScenarioKind::Straight => {
            let line = StraightLine::new(0.0, 0.0, 0.0)?;
            let x0 = initial_state(
                &trim,
                crab,
                0.0,
                10.0,
                CRUISE_ALTITUDE - 5.0,
                &wind,
                (CRUISE_SPEED - 1.0) / CRUISE_SPEED,
            );
            (
                x0,
                Guidance::Line {
                    line,
                    altitude: CRUISE_ALTITUDE,
                    airspeed: CRUISE_SPEED,
                },
            )
        }
        ScenarioKind::Turn | ScenarioKind::ClimbingTurn => {
            let orbit = Orbit::new(0.0, ORBIT_RADIUS, ORBIT_RADIUS, true)?;
            let climb_rate = if config.scenario == ScenarioKind::Turn {
                0.0
            } else {
                CLIMB_RATE
            };
            let x0 = initial_state(&trim, crab, 0.0, 0.0, CRUISE_ALTITUDE, &wind, 1.0);
            (
                x0,
                Guidance::Orbit {
                    orbit,
                    altitude: CRUISE_ALTITUDE,
                    climb_rate,
                    airspeed: CRUISE_SPEED,
                },
            )
        }
        ScenarioKind::Landing => unreachable!("flown by run_landing"),
    };
    let mut sim = Simulator::new(model.clone(), x0, wind, config.dt, config.seed)?;
    let steps = (config.duration / config.dt).round() as usize;
    let mut samples = Vec::with_capacity(steps.min(1 << 20));
    autopilot.reset();
    for _ in 0..steps {
        let flight = Flight::measure(&sim, &runway);
        let (commands, path_error) = guidance.update(&flight);
        let u = autopilot.update(&flight, &commands);
        samples.push(Sample::new(&flight, &commands, path_error, &model.apply_limits(&u)));
        sim.step(&u)?;
    }
    let metrics = Metrics::from_samples(&samples, config.metrics_start);
    Ok(ScenarioRun {
        config: config.clone(),
        samples,
        metrics,
        landing: None,
        end: None,
    })
}

/// The landing task of a landing scenario (see the module docs).
pub fn landing_task(config: &ScenarioConfig) -> TaskConfig {
    let control_rate = 1.0 / config.dt;
    TaskConfig {
        airframe: config.airframe.clone(),
        turbulence: config.turbulence,
        gust_model: GustModel::default(),
        wind_speed: (config.crosswind.abs(), config.crosswind.abs()),
        wind_direction: (
            std::f64::consts::FRAC_PI_2.copysign(config.crosswind),
            std::f64::consts::FRAC_PI_2.copysign(config.crosswind),
        ),
        glide_slope: config.landing.glide_slope,
        approach_speed: config.landing.approach_speed,
        dispersion: 0.0,
        start_distance: LANDING_START,
        control_rate,
        substeps: default_substeps(control_rate),
        // The thesis' plant unless the scenario names another; the deflection drag is the
        // scenario airframe's.
        plant: config.plant.unwrap_or_else(|| Plant::Ideal.config()),
        randomize: None,
        reward_weights: crate::task::reward_weights::RewardWeights::default(),
        sensor_faults: Default::default(),
    }
}

/// The landing scenario: one task episode flown by the reference policy.
fn run_landing(config: &ScenarioConfig) -> Result<ScenarioRun> {
    let task_config = landing_task(config);
    let mut task = LandingTask::new(task_config.clone())?;
    let mut policy = match config.plant {
        None => ReferencePolicy::with_designs(
            config.controller,
            &task_config,
            config.landing,
            &config.pid,
            &config.lqr,
        )?,
        Some(_) => ReferencePolicy::new(config.controller, &task_config)?,
    };
    let model = SixDof::new(task_config.airframe.clone());
    let steps = (config.duration / config.dt).round() as usize;
    let mut samples = Vec::with_capacity(steps.min(1 << 20));
    let mut obs = [0f32; OBSERVATION_SIZE];
    task.reset(config.seed, &mut obs)?;
    for _ in 0..steps {
        let action = policy.act(&obs)?;
        let commands = *policy.last_commands().expect("set by act");
        let applied = model.apply_limits(&action_to_controls(&clip_action(&action), &task_config.airframe));
        let flight = *task.flight();
        samples.push(Sample::new(&flight, &commands, flight.y, &applied));
        if task.step(&action, &mut obs)?.terminated {
            break;
        }
    }
    let end = task.end().copied();
    let landing = end.filter(|e| e.touched_down).map(|e| {
        let verdict = touchdown::judge(&e.figures, task.criteria());
        Landing {
            touchdown: e.figures,
            verdict: LandingVerdict {
                outcome: e.outcome.name(),
                success: verdict.is_success(),
                good: verdict.is_good(),
                reason: verdict.reason,
                not_good: verdict.not_good,
            },
        }
    });
    Ok(ScenarioRun {
        config: config.clone(),
        metrics: Metrics::from_samples(&samples, config.metrics_start),
        samples,
        landing,
        end: end.map(|e| ScenarioEnd {
            outcome: e.outcome.name(),
            reason: e.reason.name(),
        }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::pid::AntiWindup;

    const BOTH: [ControllerKind; 2] = [ControllerKind::Pid, ControllerKind::Lqr];

    fn run_kind(kind: ScenarioKind, controller: ControllerKind) -> ScenarioRun {
        run(&ScenarioConfig::new(kind, controller)).unwrap()
    }

    /// Runs `kind` with both controllers and checks each run given its metrics and, for
    /// the messages, the controller and the metrics printed (also to stdout).
    fn check_both(kind: ScenarioKind, check: impl Fn(&ScenarioRun, &Metrics, &str)) {
        for c in BOTH {
            let r = run_kind(kind, c);
            let at = format!("{c:?} {}: {:?}", kind.name(), r.metrics);
            println!("{at}");
            check(&r, &r.metrics, &at);
        }
    }

    #[test]
    fn straight_flight_settles_from_an_offset() {
        check_both(ScenarioKind::Straight, |r, m, at| {
            assert!(m.final_altitude_error < 0.1, "{at}");
            assert!(m.final_airspeed_error < 0.05, "{at}");
            assert!(m.final_path_error < 0.5, "{at}");
            // The lateral LQR starts a turn by rolling the *other* way first (it steers
            // through sideslip and adverse yaw, see `PidAutopilot`): the 10 m offset gives a
            // brief wrong-way roll of about 45°, hence the loose roll bound.
            let max_roll = r.samples.iter().map(|s| s.phi.abs()).fold(0.0, f64::max);
            println!("{at}: max |roll| {:.1} deg", max_roll.to_degrees());
            for s in &r.samples {
                assert!(
                    s.phi.abs() < 60f64.to_radians() && s.theta.abs() < 25f64.to_radians(),
                    "{at} {s:?}"
                );
                assert!(
                    (s.h - CRUISE_ALTITUDE).abs() < 8.0 && (s.va - CRUISE_SPEED).abs() < 3.0,
                    "{at} {s:?}"
                );
            }
        });
    }

    #[test]
    fn the_turn_holds_its_radius_within_two_percent() {
        check_both(ScenarioKind::Turn, |_, m, at| {
            assert!(m.path_max < 0.02 * ORBIT_RADIUS, "{at}");
            assert!(m.final_altitude_error < 0.5, "{at}");
        });
    }

    #[test]
    fn the_climbing_turn_holds_its_climb_rate_within_two_percent() {
        check_both(ScenarioKind::ClimbingTurn, |_, m, at| {
            assert!((m.mean_climb_rate - CLIMB_RATE).abs() < 0.02 * CLIMB_RATE, "{at}");
            assert!(m.path_max < 0.02 * ORBIT_RADIUS, "{at}");
        });
    }

    #[test]
    fn calm_air_landing_meets_the_good_touchdown_figures() {
        for c in BOTH {
            let r = run_kind(ScenarioKind::Landing, c);
            let l = r.landing.expect("touchdown");
            let t = l.touchdown;
            assert!(t.sink_rate > 0.0 && t.sink_rate <= 0.5, "{c:?} {t:?}");
            assert!(t.lateral.abs() <= 1.0, "{c:?} {t:?}");
            assert!(t.along_track >= -5.0 && t.along_track <= 15.0, "{c:?} {t:?}");
            assert!(t.roll.abs() <= 5f64.to_radians(), "{c:?} {t:?}");
            assert!(l.verdict.success, "{c:?} {:?}", l.verdict);
        }
    }

    #[test]
    fn steady_crosswind_landing_crabs_and_succeeds() {
        for c in BOTH {
            let cfg = ScenarioConfig {
                crosswind: 4.0,
                ..ScenarioConfig::new(ScenarioKind::Landing, c)
            };
            let l = run(&cfg).unwrap().landing.expect("touchdown");
            let t = l.touchdown;
            assert!(l.verdict.success, "{c:?} {:?}", l.verdict);
            // Crabbed into the wind from the right: nose right of the runway by ≈ asin(4/13).
            assert!(t.crab > 0.2 && t.crab < 0.45, "{c:?} {t:?}");
        }
    }

    /// A 20 m climb with the pitch command limited to 8°: the altitude loop saturates for
    /// many seconds. Anti-windup keeps the overshoot below 0.5 m; without it (plain
    /// integration, no error gating) the integrator winds up and the overshoot exceeds 2 m.
    #[test]
    fn anti_windup_prevents_overshoot_after_a_long_saturation() {
        let model = SixDof::new(Airframe::zagi());
        let target = TrimTarget::straight(CRUISE_SPEED, 0.0);
        let trim = trim_six_dof(&model, &target).unwrap();
        let overshoot = |controller: ControllerKind, protected: bool| -> f64 {
            let pid = PidDesign {
                anti_windup: if protected {
                    AntiWindup::BackCalculation
                } else {
                    AntiWindup::None
                },
                ..PidDesign::default()
            };
            let lqr = LqrDesign {
                anti_windup: protected,
                ..LqrDesign::default()
            };
            let mut ap = AnyAutopilot::with_designs(controller, &model, &target, &pid, &lqr, 0.01).unwrap();
            let x0 = initial_state(&trim, 0.0, 0.0, 0.0, CRUISE_ALTITUDE, &Wind::calm(), 1.0);
            let mut sim = Simulator::new(model.clone(), x0, Wind::calm(), 0.01, 0).unwrap();
            let goal = CRUISE_ALTITUDE + 20.0;
            let commands = Commands {
                pitch_max: 8f64.to_radians(),
                ..Commands::hold(0.0, goal, CRUISE_SPEED)
            };
            let mut peak = f64::NEG_INFINITY;
            for _ in 0..6000 {
                let air = model.air_data(sim.state(), sim.air());
                let f = Flight::from_state(sim.state(), &air, &Runway::ned(), sim.time());
                peak = peak.max(f.h);
                let u = ap.update(&f, &commands);
                sim.step(&u).unwrap();
            }
            peak - goal
        };
        for c in BOTH {
            let with = overshoot(c, true);
            let without = overshoot(c, false);
            println!("{c:?}: overshoot with anti-windup {with:.3} m, without {without:.3} m");
            assert!(with < 0.5, "{c:?}: {with}");
            assert!(without > 2.0 && without > 4.0 * with.max(0.0), "{c:?}: {without}");
        }
    }

    #[test]
    fn names_and_bad_settings() {
        assert_eq!(
            "climbing_turn".parse::<ScenarioKind>().unwrap(),
            ScenarioKind::ClimbingTurn
        );
        assert!("loop".parse::<ScenarioKind>().is_err());
        let field = |config: ScenarioConfig| match run(&config).unwrap_err() {
            Error::InvalidInput { field, .. } => field,
            other => panic!("{other}"),
        };
        let turn = ScenarioConfig::new(ScenarioKind::Turn, ControllerKind::Lqr);
        assert_eq!(
            field(ScenarioConfig {
                dt: 0.0,
                ..turn.clone()
            }),
            "dt"
        );
        assert_eq!(
            field(ScenarioConfig {
                crosswind: 1e9,
                ..turn.clone()
            }),
            "crosswind"
        );
        let landing = ScenarioConfig::new(ScenarioKind::Landing, ControllerKind::Pid);
        assert_eq!(
            field(ScenarioConfig {
                crosswind: f64::NAN,
                ..landing.clone()
            }),
            "crosswind"
        );
        assert_eq!(
            field(ScenarioConfig {
                crosswind: 8.0,
                ..landing
            }),
            "crosswind"
        );
    }

    /// The landing scenario is the task's episode: the same seed and settings give the same
    /// touchdown as a `LandingTask` flown by the same reference policy.
    #[test]
    fn the_landing_is_the_task_episode() {
        let config = ScenarioConfig {
            crosswind: 3.0,
            turbulence: Turbulence::Light,
            seed: 5,
            ..ScenarioConfig::new(ScenarioKind::Landing, ControllerKind::Lqr)
        };
        let run = run(&config).unwrap();
        let task_config = landing_task(&config);
        let mut task = LandingTask::new(task_config.clone()).unwrap();
        let mut policy = ReferencePolicy::new(ControllerKind::Lqr, &task_config).unwrap();
        let mut obs = [0f32; OBSERVATION_SIZE];
        task.reset(5, &mut obs).unwrap();
        let mut steps = 0;
        while !task.step(&policy.act(&obs).unwrap(), &mut obs).unwrap().terminated {
            steps += 1;
        }
        assert_eq!(run.samples.len(), steps + 1);
        let end = task.end().unwrap();
        assert_eq!(run.end.unwrap().reason, end.reason.name());
        if let Some(l) = run.landing {
            assert_eq!(l.touchdown, end.figures);
        }
        assert_eq!(task.wind().crosswind, 3.0);
    }
}
