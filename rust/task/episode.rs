//! One landing: [`LandingTask`] owns the simulator and the episode's bookkeeping, and
//! composes the task's pieces ([`crate::task::config`], [`crate::task::start`],
//! [`crate::task::action`], [`crate::task::observation`], [`crate::task::reward`],
//! [`crate::task::outcome`]).
//!
//! One action is held for `substeps` RK4 steps of 1/(`control_rate` ×
//! `substeps`) s (default 50 Hz × 2 = 100 Hz). Ground contact is looked for after every
//! sub-step and judged at the interpolated instant ([`touchdown::detect`],
//! [`touchdown::judge`]); the attitude, the corridor and finiteness are checked after the
//! control step.
//!
//! The plant ([`crate::task::plant`]): with actuators the simulator's servos start at rest
//! on the trim and move within the sub-steps; with an action delay of n control steps the
//! servos are commanded with the action of n steps earlier (the first n steps: the trim's).
//!
//! With domain randomization ([`crate::task::randomize`]) every reset draws the episode's
//! airframe, actuators and sensors from its seed, re-trims the approach for that airframe
//! and starts on that trim; the start dispersion and the wind are the seed's, as without
//! it. The touchdown criteria and the reward stay the nominal airframe's (its stall speed):
//! they are the task's specification, which a policy must meet on whatever plant it flies,
//! and a judge that moved with an unobservable draw would score the same touchdown
//! differently from one episode to the next. The reset's cost grows by the trim; the step
//! is unchanged.
//!

use std::collections::VecDeque;

use crate::analysis::trim::{SixDofTrim, TrimTarget};
use crate::control::ekf::{Ekf, SideslipFusion};
use crate::control::flight::Runway;
use crate::control::navigation::Navigator;
use crate::control::Flight;
use crate::dynamics::models::six_dof::{Controls, SixDof, State};
use crate::dynamics::sensors::{SensorConfig, Sensors};
use crate::dynamics::simulator::Simulator;
use crate::error::{Error, Result};
use crate::guidance::touchdown::{self, Criteria, Touchdown};
use crate::task::action::{action_to_controls, check_action, clip_action, controls_to_action, ACTION_SIZE};
use crate::task::approach::approach_trim;
use crate::task::config::{GlidePath, TaskConfig};
use crate::task::observation::{check_observation_buffer, encode_observation};
use crate::task::outcome::{in_flight_end, EpisodeEnd, Outcome, Reason, END_FIGURES};
use crate::task::plant::SensorSuite;
use crate::task::prefetch::prefetch;
use crate::task::randomize::{self, PlantVariation};
use crate::task::reward::{potential, terminal_reward};
use crate::task::reward_weights::RewardWeights;
use crate::task::start::{self, EpisodeWind, DISPERSION, WIND_FIGURES};

/// What happened inside a control step (a short-lived stack value: its size is no cost).
#[allow(clippy::large_enum_variant)]
enum Event {
    Diverged,
    Contact(Touchdown, Flight),
}

/// Result of one control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutcome {
    /// Reward of the step.
    pub reward: f64,
    /// Whether the episode ended (touchdown, crash, corridor, divergence).
    pub terminated: bool,
}

/// The sensors and the onboard estimate the observation is built from (typical sensors).
#[derive(Debug, Clone)]
struct Sensing {
    sensors: Sensors,
    estimator: Estimator,
}

/// The onboard estimator behind the sensors.
#[derive(Debug, Clone)]
enum Estimator {
    Complementary(Navigator),
    Ekf(Box<Ekf>),
}

/// One landing: configuration, simulator and episode bookkeeping.
#[derive(Debug, Clone)]
pub struct LandingTask {
    config: TaskConfig,
    model: SixDof,
    trim: SixDofTrim,
    glide: GlidePath,
    criteria: Criteria,
    runway: Runway,
    sim: Option<Simulator<SixDof>>,
    flight: Flight,
    /// Boxed: most tasks fly on the true state, and a batch steps its tasks from memory
    /// one after the other, so a smaller task is a faster one.
    sensing: Option<Box<Sensing>>,
    observed: Flight,
    last_action: [f64; ACTION_SIZE],
    pending: VecDeque<[f64; ACTION_SIZE]>,
    potential: f64,
    wind: EpisodeWind,
    end: Option<EpisodeEnd>,
    /// The trim the episode started on: `trim`, or the varied airframe's.
    episode_trim: SixDofTrim,
    /// The episode's draw (None without randomization).
    variation: Option<PlantVariation>,
}

impl LandingTask {
    /// A task for a configuration: validates it, trims the approach and checks that the
    /// dispersed start stays at least 3 m above the ground.
    pub fn new(config: TaskConfig) -> Result<LandingTask> {
        config.validate()?;
        let model = SixDof::new(config.airframe.clone());
        let trim = approach_trim(&model, config.approach_speed, config.glide_slope)?;
        let glide = config.glide_path()?;
        let s = config.dispersion;
        let lowest = glide.height(-config.start_distance + s * DISPERSION.x) - s * DISPERSION.h;
        if lowest < 3.0 {
            return Err(Error::invalid(
                "start_distance",
                format!(
                    "the dispersed start can be {lowest:.2} m above the ground (at least 3 m needed): start further out or reduce the dispersion"
                ),
            ));
        }
        let criteria = Criteria::for_airframe(&config.airframe);
        Ok(LandingTask {
            config,
            model,
            trim,
            glide,
            criteria,
            runway: Runway::ned(),
            sim: None,
            flight: Flight::default(),
            sensing: None,
            observed: Flight::default(),
            last_action: [0.0; ACTION_SIZE],
            pending: VecDeque::new(),
            potential: 0.0,
            wind: EpisodeWind::default(),
            end: None,
            episode_trim: trim,
            variation: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &TaskConfig {
        &self.config
    }
    /// The approach trim of the configured (nominal) airframe.
    pub fn trim(&self) -> &SixDofTrim {
        &self.trim
    }
    /// The trim the current episode started on: the varied airframe's with randomization,
    /// [`LandingTask::trim`] otherwise (and before the first reset).
    pub fn episode_trim(&self) -> &SixDofTrim {
        &self.episode_trim
    }
    /// The current episode's plant variation (None without randomization or before the
    /// first reset).
    pub fn plant_variation(&self) -> Option<&PlantVariation> {
        self.variation.as_ref()
    }
    /// The glide path.
    pub fn glide_path(&self) -> &GlidePath {
        &self.glide
    }
    /// The touchdown criteria.
    pub fn criteria(&self) -> &Criteria {
        &self.criteria
    }
    /// The reward weights.
    pub fn weights(&self) -> &RewardWeights {
        &self.config.reward_weights
    }
    /// Whether [`LandingTask::reset`] has been called.
    pub fn is_ready(&self) -> bool {
        self.sim.is_some()
    }
    /// The true flight (at the contact instant after a touchdown): what the outcome and
    /// the reward are judged on.
    pub fn flight(&self) -> &Flight {
        &self.flight
    }
    /// The flight as the observation has it: the true flight with ideal sensors, the
    /// onboard estimate from the sensors otherwise.
    pub fn observed(&self) -> &Flight {
        &self.observed
    }
    /// The simulator's 6-DoF state (None before the first reset).
    pub fn state(&self) -> Option<&State> {
        self.sim.as_ref().map(|s| s.state())
    }
    /// The episode's wind.
    pub fn wind(&self) -> &EpisodeWind {
        &self.wind
    }
    /// How the episode ended (None while it runs).
    pub fn end(&self) -> Option<&EpisodeEnd> {
        self.end.as_ref()
    }
    /// Asks the CPU to bring the task's state into the cache (its sensors and estimator
    /// too): a hint for the batch, which steps tasks one after the other from memory.
    pub fn prefetch(&self) {
        prefetch(self);
        if let Some(sensing) = &self.sensing {
            prefetch(&**sensing);
            if let Estimator::Ekf(ekf) = &sensing.estimator {
                prefetch(&**ekf);
            }
        }
    }

    /// The last clipped action.
    pub fn last_action(&self) -> &[f64; ACTION_SIZE] {
        &self.last_action
    }

    /// Starts an episode from `seed` ([`start::draw`]; with randomization its plant too,
    /// [`randomize::vary`], whose error leaves the task as it was) and writes the first
    /// observation into `obs`.
    pub fn reset(&mut self, seed: u64, obs: &mut [f32]) -> Result<()> {
        check_observation_buffer(obs)?;
        let plant = &self.config.plant;
        // The episode's plant: the configured one, or a draw around it (checked and trimmed
        // before anything of the task changes, so a failed draw leaves it as it was).
        let varied = match &self.config.randomize {
            None => None,
            Some(r) => {
                let approach = TrimTarget::straight(self.config.approach_speed, -self.config.glide_slope);
                Some(randomize::vary(r, seed, &self.config.airframe, plant, &approach)?)
            }
        };
        let (model, trim, actuators, sensors) = match &varied {
            None => (&self.model, &self.trim, plant.actuators, plant.sensors),
            Some(v) => (&v.model, &v.trim, v.actuators, v.sensors),
        };
        let start = start::draw(seed, &self.config, trim, &self.glide, &self.runway)?;
        let dt = self.config.integration_step();
        // Rebuilt every episode: the steady wind is part of the simulator.
        let wind = start.wind.with_rotational_gusts(plant.rotational_gusts);
        let mut sim = Simulator::new(model.clone(), start.state, wind, dt, start.record.gust_seed)?;
        if let Some(actuators) = actuators {
            sim = sim.with_actuators(actuators)?;
            sim.settle_actuators(&trim.controls);
        }
        // The elevon limit (all the action's scaling uses) is never varied.
        let trim_action = clip_action(&controls_to_action(&trim.controls, &self.config.airframe));
        let delay = plant.action_delay + varied.as_ref().map_or(0, |v| v.variation.added_delay);
        self.pending = std::iter::repeat_n(trim_action, delay).collect();
        self.episode_trim = *trim;
        self.variation = varied.map(|v| v.variation);
        self.wind = start.record;
        self.flight = Flight::measure(&sim, &self.runway);
        let dt_control = 1.0 / self.config.control_rate;
        let estimator = match sensors {
            SensorSuite::Ideal => None,
            SensorSuite::Typical => Some(Estimator::Complementary(Navigator::new(dt_control))),
            SensorSuite::Ekf => Some(Estimator::Ekf(Box::new(Ekf::new(
                &SensorConfig::typical(),
                &self.config.airframe,
                self.config.approach_speed,
                dt_control,
                SideslipFusion::for_airframe(&self.config.airframe),
            )))),
        };
        self.sensing = match estimator {
            None => None,
            Some(estimator) => Some(Box::new(Sensing {
                sensors: Sensors::new(SensorConfig::typical(), start.record.gust_seed)?
                    .with_faults(self.config.sensor_faults)?,
                estimator,
            })),
        };
        self.sim = Some(sim);
        self.observe();
        self.last_action = [0.0; ACTION_SIZE];
        self.potential = potential(
            &self.flight,
            &self.glide,
            self.config.approach_speed,
            &self.config.reward_weights,
        );
        self.end = None;
        encode_observation(&self.observed, &self.last_action, &self.glide, obs);
        Ok(())
    }

    /// One control step with a (finite) normalized `action` ([`clip_action`]); writes the
    /// observation into `obs`. Errors: `InvalidInput` for a non-finite action,
    /// `ResetNeeded` for a step before [`LandingTask::reset`] or after the episode ended.
    pub fn step(&mut self, action: &[f64; ACTION_SIZE], obs: &mut [f32]) -> Result<StepOutcome> {
        check_action(action)?;
        check_observation_buffer(obs)?;
        if self.sim.is_none() {
            return Err(Error::ResetNeeded("call reset() before step()".into()));
        }
        if self.end.is_some() {
            return Err(Error::ResetNeeded("the episode has ended: call reset()".into()));
        }
        let clipped = clip_action(action);
        let applied = match self.pending.pop_front() {
            Some(earlier) => {
                self.pending.push_back(clipped);
                earlier
            }
            None => clipped,
        };
        let controls = action_to_controls(&applied, &self.config.airframe);
        let change: f64 = clipped
            .iter()
            .zip(&self.last_action)
            .map(|(a, b)| (a - b) * (a - b))
            .sum();
        let end = match self.integrate(&controls) {
            Some(Event::Contact(td, at_contact)) => {
                self.flight = at_contact;
                Some(EpisodeEnd::touchdown(td, &self.criteria))
            }
            Some(Event::Diverged) => {
                self.flight = self.measure();
                Some(EpisodeEnd::in_air(Outcome::Diverged, Reason::NonFinite, &self.flight))
            }
            None => {
                self.flight = self.measure();
                in_flight_end(&self.flight, &self.glide, &self.config)
            }
        };
        let new_potential = potential(
            &self.flight,
            &self.glide,
            self.config.approach_speed,
            &self.config.reward_weights,
        );
        let mut reward = new_potential - self.potential - self.config.reward_weights.action_change * change;
        self.potential = new_potential;
        self.last_action = clipped;
        if let Some(e) = end {
            reward += terminal_reward(&e, &self.criteria, &self.config.reward_weights);
            self.end = Some(e);
        }
        self.observe();
        encode_observation(&self.observed, &self.last_action, &self.glide, obs);
        if !reward.is_finite() {
            reward = self.config.reward_weights.crash;
        }
        Ok(StepOutcome {
            reward,
            terminated: self.end.is_some(),
        })
    }

    /// Reads the sensors (one control period after the last read) into `observed`.
    fn observe(&mut self) {
        let (Some(sensing), Some(sim)) = (self.sensing.as_mut(), self.sim.as_ref()) else {
            self.observed = self.flight;
            return;
        };
        let readings = sensing.sensors.read(sim, 1.0 / self.config.control_rate);
        self.observed = match &mut sensing.estimator {
            Estimator::Complementary(navigator) => navigator.estimate(&readings, &self.runway, sim.time()),
            Estimator::Ekf(ekf) => ekf.estimate(&readings, &self.runway, sim.time()),
        };
    }

    fn measure(&self) -> Flight {
        Flight::measure(self.sim.as_ref().expect("measure after reset"), &self.runway)
    }

    /// The RK4 sub-steps of one control step, looking for ground contact after each.
    fn integrate(&mut self, controls: &Controls) -> Option<Event> {
        let sim = self.sim.as_mut().expect("checked by step");
        let mut previous = self.flight;
        for k in 0..self.config.substeps {
            let h_before = -sim.state().pd;
            if sim.step(controls).is_err() {
                return Some(Event::Diverged);
            }
            let h_after = -sim.state().pd;
            if h_before > 0.0 && h_after <= 0.0 {
                let next = Flight::measure(sim, &self.runway);
                if let Some(at_contact) = touchdown::contact(&previous, &next) {
                    return Some(Event::Contact(Touchdown::from_flight(&at_contact), at_contact));
                }
            }
            if k + 1 < self.config.substeps {
                // The sample before a contact must be exact for the interpolation; far
                // above the ground (no contact possible within one sub-step) only h is.
                if h_after <= 5.0 {
                    previous = Flight::measure(sim, &self.runway);
                } else {
                    previous.h = h_after;
                }
            }
        }
        None
    }

    /// The end record's numbers in [`END_FIGURES`] order (None while the episode runs).
    pub fn end_figures(&self) -> Option<[f64; END_FIGURES.len()]> {
        self.end.map(|e| e.figures.values())
    }

    /// The wind record in [`WIND_FIGURES`] order.
    pub fn wind_figures(&self) -> [f64; WIND_FIGURES.len()] {
        self.wind.values()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::integrate::StateVector;
    use crate::dynamics::params::Airframe;
    use crate::dynamics::wind::Turbulence;
    use crate::math::wrap_angle;
    use crate::task::action::controls_to_action;
    use crate::task::approach::steepest_glide_slope;
    use crate::task::config::default_substeps;
    use crate::task::observation::{decode_observation, Observed, OBSERVATION_FIELDS, OBSERVATION_SIZE};
    use crate::task::plant::{PlantConfig, SensorSuite};
    use crate::task::randomize::Randomization;
    use approx::assert_relative_eq;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn task(config: TaskConfig) -> LandingTask {
        LandingTask::new(config).unwrap()
    }

    /// Calm air and no dispersion: every episode starts exactly on the trim, on the path.
    fn calm() -> TaskConfig {
        TaskConfig {
            dispersion: 0.0,
            wind_speed: (0.0, 0.0),
            turbulence: Turbulence::None,
            ..TaskConfig::default()
        }
    }

    use crate::error::field_of;

    #[test]
    fn observation_round_trips_to_flight() {
        let mut t = task(TaskConfig::default());
        let mut obs = [0f32; OBSERVATION_SIZE];
        t.reset(7, &mut obs).unwrap();
        let f = *t.flight();
        let back = decode_observation(&obs, f.time).unwrap();
        let (a, b) = (f.to_values(), back.to_values());
        for (i, name) in Flight::NAMES.iter().enumerate() {
            let tol = 1e-5 * (1.0 + a[i].abs());
            assert!((a[i] - b[i]).abs() <= tol, "{name}: {} vs {}", a[i], b[i]);
        }
        for (o, f) in obs.iter().zip(OBSERVATION_FIELDS) {
            assert!(*o >= f.low && *o <= f.high, "{}", f.name);
        }
    }

    /// The action penalty prices ||a - a_prev||^2 per step and nothing else: two tasks that
    /// differ only in it fly the same episode, their rewards apart by the weights' difference
    /// times the squared action change.
    #[test]
    fn the_action_penalty_prices_the_squared_action_change() {
        let priced = |action_change| TaskConfig {
            reward_weights: RewardWeights {
                action_change,
                ..RewardWeights::default()
            },
            ..TaskConfig::default()
        };
        let mut cheap = task(priced(0.0));
        let mut dear = task(priced(0.5));
        let (mut o1, mut o2) = ([0f32; OBSERVATION_SIZE], [0f32; OBSERVATION_SIZE]);
        cheap.reset(3, &mut o1).unwrap();
        dear.reset(3, &mut o2).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..50 {
            let before = *cheap.last_action();
            let a = [
                rng.random_range(-0.3..0.3),
                rng.random_range(-0.3..0.3),
                rng.random_range(0.5..0.9),
            ];
            let (r1, r2) = (cheap.step(&a, &mut o1).unwrap(), dear.step(&a, &mut o2).unwrap());
            assert_eq!(o1, o2);
            let change: f64 = clip_action(&a)
                .iter()
                .zip(before.iter())
                .map(|(x, y)| (x - y).powi(2))
                .sum();
            assert_relative_eq!(r1.reward - r2.reward, 0.5 * change, epsilon = 1e-12);
        }
        assert!(priced(-0.1)
            .validate()
            .unwrap_err()
            .to_string()
            .contains("action_penalty"));
    }

    #[test]
    fn initial_conditions_stay_within_the_stated_dispersion() {
        let config = TaskConfig {
            wind_speed: (1.0, 3.0),
            wind_direction: (0.2, 0.8),
            turbulence: Turbulence::None,
            ..TaskConfig::default()
        };
        let mut t = task(config.clone());
        let mut obs = [0f32; OBSERVATION_SIZE];
        let trim = *t.trim();
        let d = DISPERSION;
        for seed in 0..300 {
            t.reset(seed, &mut obs).unwrap();
            let f = *t.flight();
            let w = *t.wind();
            assert!((1.0..=3.0).contains(&w.speed), "{w:?}");
            assert!((0.2..=0.8).contains(&w.direction), "{w:?}");
            assert_relative_eq!(w.north.hypot(w.east), w.speed, epsilon = 1e-12);
            assert!((f.x + config.start_distance).abs() <= d.x, "x {}", f.x);
            assert!(f.y.abs() <= d.y);
            assert!((f.h - t.glide_path().height(f.x)).abs() <= d.h + 1e-9);
            assert!(f.phi.abs() <= d.phi + 1e-9);
            assert!((f.theta - trim.theta).abs() <= d.theta + 1e-9);
            let crab = (w.crosswind / (f.va * config.glide_slope.cos())).asin();
            // ψ dispersion about the crab (the crab uses the dispersed airspeed).
            assert!(
                wrap_angle(f.psi - crab).abs() <= d.psi + 1e-9,
                "psi {} crab {crab}",
                f.psi
            );
            assert!((f.va - config.approach_speed).abs() <= d.va + 1e-9, "va {}", f.va);
            for rate in [f.p, f.q, f.r] {
                assert!(rate.abs() <= d.rate + 1e-9);
            }
        }
        // No dispersion, calm: exactly the trim on the glide path, tracking the centreline.
        let config = calm();
        let mut t = task(config.clone());
        t.reset(3, &mut obs).unwrap();
        let f = *t.flight();
        assert_relative_eq!(f.x, -config.start_distance);
        assert_relative_eq!(f.y, 0.0);
        assert_relative_eq!(f.h, t.glide_path().height(f.x), epsilon = 1e-9);
        assert_relative_eq!(f.va, config.approach_speed, epsilon = 1e-9);
        assert_relative_eq!(
            f.h_dot,
            -config.approach_speed * config.glide_slope.sin(),
            epsilon = 1e-6
        );
        assert!(f.course.abs() < 1e-9);
    }

    #[test]
    fn trimmed_start_holds_the_glide_path_open_loop() {
        let mut t = task(calm());
        let mut obs = [0f32; OBSERVATION_SIZE];
        t.reset(0, &mut obs).unwrap();
        let a = controls_to_action(&t.trim().controls, &t.config().airframe);
        for _ in 0..250 {
            let r = t.step(&a, &mut obs).unwrap();
            assert!(!r.terminated);
        }
        // 5 s on the trim: still on the path, still on the centreline.
        let f = *t.flight();
        assert!(
            (f.h - t.glide_path().height(f.x)).abs() < 0.05,
            "height error {}",
            f.h - t.glide_path().height(f.x)
        );
        assert!(f.y.abs() < 1e-6);
    }

    #[test]
    fn same_seed_same_episode_and_different_seeds_differ() {
        let run = |seed: u64| {
            let mut t = task(TaskConfig {
                turbulence: Turbulence::Moderate,
                ..TaskConfig::default()
            });
            let mut obs = [0f32; OBSERVATION_SIZE];
            t.reset(seed, &mut obs).unwrap();
            let mut rng = ChaCha8Rng::seed_from_u64(99);
            let mut trace = obs.iter().map(|v| v.to_bits() as u64).collect::<Vec<_>>();
            for _ in 0..200 {
                let a = [
                    rng.random_range(-0.3..0.1),
                    rng.random_range(-0.1..0.1),
                    rng.random_range(-1.0..1.0),
                ];
                let r = t.step(&a, &mut obs).unwrap();
                trace.extend(obs.iter().map(|v| v.to_bits() as u64));
                trace.push(r.reward.to_bits());
                if r.terminated {
                    break;
                }
            }
            trace
        };
        assert_eq!(run(11), run(11));
        assert_ne!(run(11), run(12));
    }

    #[test]
    fn bad_configurations_name_the_argument() {
        type Change = fn(&mut TaskConfig);
        let cases: [(Change, &str); 16] = [
            (|c| c.wind_speed = (3.0, 1.0), "wind_speed"),
            (|c| c.wind_speed = (-1.0, 1.0), "wind_speed"),
            (|c| c.wind_speed = (0.0, 20.0), "wind_speed"),
            (|c| c.wind_direction = (1.0, 0.0), "wind_direction"),
            (|c| c.wind_direction = (f64::NAN, 0.0), "wind_direction"),
            (|c| c.glide_slope = -0.1, "glide_slope"),
            (|c| c.glide_slope = 0.5, "glide_slope"),
            (|c| c.approach_speed = 0.0, "approach_speed"),
            (|c| c.approach_speed = 50.0, "approach_speed"),
            (|c| c.dispersion = -1.0, "dispersion"),
            (|c| c.dispersion = 5.0, "dispersion"),
            (|c| c.control_rate = 0.0, "control_rate"),
            (|c| c.substeps = 0, "substeps"),
            (|c| c.substeps = 1, "substeps"),
            (|c| (c.start_distance, c.dispersion) = (100.0, 3.0), "start_distance"),
            (|c| c.start_distance = 5.0, "start_distance"),
        ];
        for (change, name) in cases {
            let mut config = TaskConfig::default();
            change(&mut config);
            assert_eq!(
                field_of(LandingTask::new(config.clone()).unwrap_err()),
                name,
                "{config:?}"
            );
        }
        assert_eq!(default_substeps(50.0), 2);
        assert_eq!(default_substeps(100.0), 1);
        assert_eq!(default_substeps(30.0), 4);
    }

    #[test]
    fn infeasible_glide_slope_names_the_needed_value() {
        // 12 m/s on the thesis' plant: no steady descent steeper than about 3.2 deg exists
        // (with the linear deflection drag the wing is slippery).
        use crate::task::config::TaskOptions;
        use crate::task::plant::Plant;
        let config = TaskOptions {
            approach_speed: Some(12.0),
            glide_slope: Some(5f64.to_radians()),
            plant: Some(Plant::Ideal),
            ..TaskOptions::default()
        }
        .build()
        .unwrap();
        let e = LandingTask::new(config).unwrap_err();
        let text = e.to_string();
        assert!(text.contains("glide_slope"), "{text}");
        assert!(text.contains("steepest"), "{text}");
        let model = SixDof::new(Airframe::zagi());
        let g = steepest_glide_slope(&model, 12.0).unwrap().to_degrees();
        assert!((2.5..4.0).contains(&g), "steepest at 12 m/s: {g} deg");
        let g13 = steepest_glide_slope(&model, 13.0).unwrap().to_degrees();
        assert!(g13 > 4.0, "the default 4 deg at 13 m/s must trim ({g13})");
        let slow = TaskConfig {
            approach_speed: 6.0,
            glide_slope: 2f64.to_radians(),
            wind_speed: (0.0, 2.0),
            ..TaskConfig::default()
        };
        assert_eq!(field_of(LandingTask::new(slow).unwrap_err()), "approach_speed");
    }

    /// On the realistic plant the servos start at rest on the trim: the trim action holds
    /// the trimmed descent as on the instant plant.
    #[test]
    fn realistic_plant_starts_on_the_trim() {
        let config = calm();
        assert!(config.plant.actuators.is_some());
        let mut t = task(config.clone());
        let mut obs = [0f32; OBSERVATION_SIZE];
        t.reset(3, &mut obs).unwrap();
        let trim_action = controls_to_action(&t.trim().controls, &config.airframe);
        let h0 = t.flight().h - t.glide_path().height(t.flight().x);
        for _ in 0..250 {
            t.step(&trim_action, &mut obs).unwrap();
        }
        let f = *t.flight();
        assert!((f.h - t.glide_path().height(f.x) - h0).abs() < 0.05, "{f:?}");
        assert!((f.va - config.approach_speed).abs() < 0.02, "{}", f.va);
        assert!(f.q.abs() < 1e-3 && f.phi.abs() < 1e-3);
    }

    /// An action delay of n steps flies the actions n steps late, the trim's first: the
    /// same flight as the undelayed task given the shifted actions.
    #[test]
    fn action_delay_shifts_the_actions() {
        let base = TaskConfig::default();
        let delayed = TaskConfig {
            plant: PlantConfig {
                action_delay: 3,
                ..base.plant
            },
            ..base.clone()
        };
        let (mut late, mut plain) = (task(delayed), task(base.clone()));
        let (mut o1, mut o2) = ([0f32; OBSERVATION_SIZE], [0f32; OBSERVATION_SIZE]);
        late.reset(11, &mut o1).unwrap();
        plain.reset(11, &mut o2).unwrap();
        assert_eq!(late.state().unwrap().to_vec(), plain.state().unwrap().to_vec(), "reset");
        let trim_action = controls_to_action(&plain.trim().controls, &base.airframe);
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let actions: Vec<[f64; ACTION_SIZE]> = (0..60)
            .map(|_| {
                let mut a = trim_action;
                a[0] += rng.random_range(-0.1..0.1);
                a[1] += rng.random_range(-0.05..0.05);
                a
            })
            .collect();
        for k in 0..actions.len() {
            late.step(&actions[k], &mut o1).unwrap();
            plain
                .step(if k < 3 { &trim_action } else { &actions[k - 3] }, &mut o2)
                .unwrap();
            assert_eq!(
                late.state().unwrap().to_vec(),
                plain.state().unwrap().to_vec(),
                "step {k}"
            );
        }
        assert_eq!(
            late.last_action(),
            &clip_action(actions.last().unwrap()),
            "the observation shows what was sent"
        );
    }

    /// With typical sensors the observation is the onboard estimate: close to the truth,
    /// never equal to it, the same under a seed; the truth (`flight`) judges the episode.
    #[test]
    fn typical_sensors_observe_an_estimate() {
        let config = TaskConfig {
            plant: PlantConfig {
                sensors: SensorSuite::Typical,
                ..PlantConfig::default()
            },
            ..TaskConfig::default()
        };
        let run = |seed: u64| {
            let mut t = task(config.clone());
            let mut obs = [0f32; OBSERVATION_SIZE];
            t.reset(seed, &mut obs).unwrap();
            let trim_action = controls_to_action(&t.trim().controls, &config.airframe);
            let mut observations = vec![obs.to_vec()];
            for _ in 0..100 {
                t.step(&trim_action, &mut obs).unwrap();
                let (seen, truth) = (*t.observed(), *t.flight());
                assert!(seen.x != truth.x && seen.va != truth.va && seen.beta != truth.beta);
                assert!(
                    (seen.x - truth.x).abs() < 2.0 && (seen.h - truth.h).abs() < 3.0,
                    "{seen:?} {truth:?}"
                );
                assert!((seen.va - truth.va).abs() < 1.0 && (seen.phi - truth.phi).abs() < 0.05);
                observations.push(obs.to_vec());
            }
            observations
        };
        assert_eq!(run(5), run(5));
        assert_ne!(run(5), run(6));
        let mut ideal = task(TaskConfig::default());
        let mut obs = [0f32; OBSERVATION_SIZE];
        ideal.reset(5, &mut obs).unwrap();
        assert_eq!(ideal.observed(), ideal.flight());
    }

    /// A bitwise trace of an episode: observations, rewards and the state, under a fixed
    /// stream of actions about the episode's trim.
    fn trace(t: &mut LandingTask, seed: u64, steps: usize) -> Vec<u64> {
        let mut obs = [0f32; OBSERVATION_SIZE];
        t.reset(seed, &mut obs).unwrap();
        let trim_action = controls_to_action(&t.episode_trim().controls, &t.config().airframe);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut out: Vec<u64> = obs.iter().map(|v| v.to_bits() as u64).collect();
        for _ in 0..steps {
            let a = [
                trim_action[0] + rng.random_range(-0.05..0.05),
                trim_action[1] + rng.random_range(-0.05..0.05),
                trim_action[2] + rng.random_range(-0.2..0.2),
            ];
            let r = t.step(&a, &mut obs).unwrap();
            out.extend(obs.iter().map(|v| v.to_bits() as u64));
            out.extend(t.state().unwrap().to_vec().iter().map(|v| v.to_bits()));
            out.push(r.reward.to_bits());
            if r.terminated {
                break;
            }
        }
        out
    }

    fn randomized(r: Randomization) -> TaskConfig {
        TaskConfig {
            turbulence: Turbulence::Moderate,
            randomize: Some(r),
            ..TaskConfig::default()
        }
    }

    /// Zero half-widths draw the configured plant exactly: the episode is the one without
    /// randomization, bit for bit (and so is the trim it starts on).
    #[test]
    fn zero_width_randomization_flies_the_nominal_episode() {
        let (mut off, mut on) = (
            task(TaskConfig {
                turbulence: Turbulence::Moderate,
                ..TaskConfig::default()
            }),
            task(randomized(Randomization::NONE)),
        );
        for seed in [3, 4] {
            assert_eq!(trace(&mut on, seed, 300), trace(&mut off, seed, 300), "seed {seed}");
            assert_eq!(on.episode_trim(), off.trim());
            assert!(on.plant_variation().unwrap().multipliers().all(|(_, k)| k == 1.0));
            assert!(off.plant_variation().is_none());
        }
    }

    /// A drawn delay of d steps flies the episode of the configured plant with
    /// `action_delay = d`, bit for bit.
    #[test]
    fn a_drawn_delay_flies_as_the_configured_one() {
        let delays = Randomization {
            action_delay: 3.0,
            ..Randomization::NONE
        };
        let mut on = task(randomized(delays));
        let mut drawn = std::collections::BTreeSet::new();
        for seed in 0..12 {
            let mut obs = [0f32; OBSERVATION_SIZE];
            on.reset(seed, &mut obs).unwrap();
            let d = on.plant_variation().unwrap().added_delay;
            drawn.insert(d);
            let mut fixed = TaskConfig {
                turbulence: Turbulence::Moderate,
                ..TaskConfig::default()
            };
            fixed.plant.action_delay = d;
            assert_eq!(
                trace(&mut on, seed, 200),
                trace(&mut task(fixed), seed, 200),
                "seed {seed}, delay {d}"
            );
        }
        assert!(drawn.len() >= 3, "{drawn:?}");
    }

    /// With randomization a seed gives one plant and one episode; another seed another
    /// plant; the wind and the start dispersion are the seed's, as without randomization.
    #[test]
    fn randomized_episodes_are_seeded_and_keep_the_seeds_wind_and_start() {
        let config = randomized(Randomization::default());
        let (mut a, mut b) = (task(config.clone()), task(config));
        assert_eq!(trace(&mut a, 11, 200), trace(&mut b, 11, 200));
        assert_eq!(a.plant_variation(), b.plant_variation());
        let first = *a.plant_variation().unwrap();
        trace(&mut b, 12, 0);
        assert_ne!(b.plant_variation().unwrap(), &first);
        assert_ne!(
            trace(&mut a, 12, 50),
            trace(
                &mut task(TaskConfig {
                    turbulence: Turbulence::Moderate,
                    ..TaskConfig::default()
                }),
                12,
                50
            )
        );
        let mut nominal = task(TaskConfig {
            turbulence: Turbulence::Moderate,
            ..TaskConfig::default()
        });
        let mut obs = [0f32; OBSERVATION_SIZE];
        for seed in 0..20 {
            a.reset(seed, &mut obs).unwrap();
            nominal.reset(seed, &mut obs).unwrap();
            assert_eq!(a.wind(), nominal.wind());
            let (s, n) = (a.state().unwrap(), nominal.state().unwrap());
            assert_eq!((s.pn, s.pe, s.pd), (n.pn, n.pe, n.pd), "seed {seed}");
            // Another trim attitude: the varied airframe's.
            assert_ne!(a.episode_trim().theta, nominal.trim().theta);
            // The nominal trim and criteria stay the task's.
            assert_eq!(a.trim(), nominal.trim());
            assert_eq!(a.criteria(), nominal.criteria());
        }
    }

    /// A varied episode starts trimmed: in calm air, without dispersion, the varied
    /// airframe's trim action holds the glide path, the airspeed and the wings level.
    #[test]
    fn a_varied_episode_starts_on_its_trim() {
        let config = TaskConfig {
            randomize: Some(Randomization::default()),
            ..calm()
        };
        let mut t = task(config.clone());
        let mut obs = [0f32; OBSERVATION_SIZE];
        let nominal_action = controls_to_action(&t.trim().controls, &config.airframe);
        for seed in 0..5 {
            t.reset(seed, &mut obs).unwrap();
            let a = controls_to_action(&t.episode_trim().controls, &config.airframe);
            assert!(
                (a[0] - nominal_action[0]).abs() > 1e-4,
                "the varied trim is another: {a:?}"
            );
            let h0 = t.flight().h - t.glide_path().height(t.flight().x);
            for _ in 0..250 {
                assert!(!t.step(&a, &mut obs).unwrap().terminated);
            }
            let f = *t.flight();
            assert!(
                (f.h - t.glide_path().height(f.x) - h0).abs() < 0.05,
                "seed {seed}: {f:?}"
            );
            assert!((f.va - config.approach_speed).abs() < 0.02, "seed {seed}: {}", f.va);
            assert!(
                f.q.abs() < 1e-3 && f.phi.abs() < 1e-3 && f.y.abs() < 1e-6,
                "seed {seed}: {f:?}"
            );
        }
    }

    /// `sensors = 1`: every episode observes through the typical sensors, though the
    /// configured suite is ideal.
    #[test]
    fn randomized_sensors_switch_the_observation_to_the_estimate() {
        let mut t = task(TaskConfig {
            randomize: Some(Randomization {
                sensors: 1.0,
                ..Randomization::default()
            }),
            ..TaskConfig::default()
        });
        let mut obs = [0f32; OBSERVATION_SIZE];
        t.reset(2, &mut obs).unwrap();
        assert!(t.plant_variation().unwrap().typical_sensors);
        let a = controls_to_action(&t.episode_trim().controls, &t.config().airframe);
        t.step(&a, &mut obs).unwrap();
        assert_ne!(t.observed(), t.flight());
    }

    #[test]
    fn step_rules() {
        let mut t = task(TaskConfig::default());
        let mut obs = [0f32; OBSERVATION_SIZE];
        assert!(matches!(t.step(&[0.0; 3], &mut obs), Err(Error::ResetNeeded(_))));
        t.reset(1, &mut obs).unwrap();
        assert_eq!(
            field_of(t.step(&[f64::NAN, 0.0, 0.0], &mut obs).unwrap_err()),
            "action.delta_e"
        );
        // A nose-down dive ends the episode with a stated reason, and no more steps.
        let mut ended = None;
        for _ in 0..3000 {
            if t.step(&[1.0, 0.0, 1.0], &mut obs).unwrap().terminated {
                ended = t.end().copied();
                break;
            }
        }
        let e = ended.expect("a full-down dive ends");
        assert!(matches!(e.outcome, Outcome::Crash | Outcome::Fail), "{e:?}");
        assert!(obs.iter().all(|v| v.is_finite()));
        assert!(matches!(t.step(&[0.0; 3], &mut obs), Err(Error::ResetNeeded(_))));
    }

    #[test]
    fn touchdown_is_judged_at_the_interpolated_instant() {
        // Calm, no dispersion, throttle cut and a slightly nose-up elevator from the trim:
        // the aircraft glides into the ground; the record is at h = 0 exactly.
        let mut t = task(calm());
        let mut obs = [0f32; OBSERVATION_SIZE];
        t.reset(0, &mut obs).unwrap();
        let mut a = controls_to_action(&t.trim().controls, &t.config().airframe);
        a[0] += 0.01;
        let mut steps = 0;
        while !t.step(&a, &mut obs).unwrap().terminated {
            steps += 1;
            assert!(steps < 5000);
        }
        let e = *t.end().unwrap();
        assert!(e.touched_down, "{e:?}");
        assert_relative_eq!(t.flight().h, 0.0, epsilon = 1e-9);
        assert!(Observed::decode(&obs).unwrap().h.abs() < 1e-6);
        assert_relative_eq!(e.figures.sink_rate, -t.flight().h_dot, epsilon = 1e-12);
        assert!(e.figures.time > 0.0 && e.figures.time < steps as f64 * 0.02 + 0.02);
    }
}
