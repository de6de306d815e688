//! The reference policies of the landing task: the PID, LQR and TECS autopilots with the
//! landing guidance, seeing only the observation — exactly what a learned policy sees.
//!
//! Each step: observation → [`decode_observation`] → [`LandingGuidance`] commands (TECS
//! flies the flare on a sink-rate demand, [`sink_flare`]) → autopilot controls →
//! [`controls_to_action`] (normalized, as the env expects).

use crate::analysis::trim::TrimTarget;
use crate::control::autopilot::Autopilot;
use crate::control::commands::Commands;
use crate::control::design::operating_point;
use crate::control::kind::{AnyAutopilot, ControllerKind};
use crate::control::lqr_autopilot::LqrDesign;
use crate::control::pid_autopilot::PidDesign;
use crate::dynamics::models::six_dof::SixDof;
use crate::dynamics::params::Airframe;
use crate::error::Result;
use crate::guidance::landing::{LandingConfig, LandingGuidance};
use crate::guidance::sink_flare::{self, TouchdownZone};
use crate::task::action::{controls_to_action, ACTION_SIZE};
use crate::task::config::TaskConfig;
use crate::task::observation::decode_observation;

/// One autopilot flying one env; [`ReferencePolicy::reset`] at every episode start.
#[derive(Debug, Clone)]
pub struct ReferencePolicy {
    autopilot: AnyAutopilot,
    guidance: LandingGuidance,
    /// The touchdown zone where the flare is flown on a sink-rate demand (TECS), None where
    /// it follows the guidance's path.
    sink_rate_flare: Option<TouchdownZone>,
    airframe: Airframe,
    dt: f64,
    steps: u64,
    commands: Option<Commands>,
}

impl ReferencePolicy {
    /// Designs the `kind` autopilot for the task's approach (its airspeed and glide slope)
    /// with the default design choices and the task's landing guidance.
    ///
    /// On a plant with actuators the PID design is tuned on the linear model with the
    /// actuators in it ([`PidDesign::for_actuators`]); the lateral path law's weights are
    /// the task's ([`TaskConfig::lqr_design`]).
    pub fn new(kind: ControllerKind, config: &TaskConfig) -> Result<ReferencePolicy> {
        let pid = match &config.plant.actuators {
            Some(actuators) => {
                let model = SixDof::new(config.airframe.clone());
                let target = TrimTarget::straight(config.approach_speed, -config.glide_slope);
                PidDesign::for_actuators(&operating_point(&model, &target)?, actuators)?
            }
            None => PidDesign::default(),
        };
        Self::with_designs(kind, config, config.guidance(), &pid, &config.lqr_design()?)
    }

    /// As [`ReferencePolicy::new`] with the given guidance settings and design choices (TECS
    /// with the task's own, [`TaskConfig::tecs_design`]).
    pub fn with_designs(
        kind: ControllerKind,
        config: &TaskConfig,
        guidance: LandingConfig,
        pid: &PidDesign,
        lqr: &LqrDesign,
    ) -> Result<ReferencePolicy> {
        config.validate()?;
        let dt = 1.0 / config.control_rate;
        let model = SixDof::new(config.airframe.clone());
        let target = TrimTarget::straight(config.approach_speed, -config.glide_slope);
        Ok(ReferencePolicy {
            autopilot: AnyAutopilot::with_tecs(kind, &model, &target, pid, lqr, &config.tecs_design(), dt)?,
            guidance: LandingGuidance::new(guidance)?,
            sink_rate_flare: (kind == ControllerKind::Tecs).then(|| config.touchdown_zone()),
            airframe: config.airframe.clone(),
            dt,
            steps: 0,
            commands: None,
        })
    }

    /// Clears integrators, filters, the flare state and the clock.
    pub fn reset(&mut self) {
        self.autopilot.reset();
        self.guidance.reset();
        self.steps = 0;
        self.commands = None;
    }

    /// The normalized action for one observation.
    pub fn act(&mut self, observation: &[f32]) -> Result<[f64; ACTION_SIZE]> {
        let flight = decode_observation(observation, self.steps as f64 * self.dt)?;
        let mut commands = self.guidance.update(&flight);
        if let Some(zone) = &self.sink_rate_flare {
            commands = sink_flare::on_sink_rate(commands, self.guidance.flare(), &flight, zone);
        }
        let controls = self.autopilot.update(&flight, &commands);
        self.steps += 1;
        self.commands = Some(commands);
        Ok(controls_to_action(&controls, &self.airframe))
    }

    /// What the guidance commanded at the last [`ReferencePolicy::act`] (None before it).
    pub fn last_commands(&self) -> Option<&Commands> {
        self.commands.as_ref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::wind::Turbulence;
    use crate::task::episode::LandingTask;
    use crate::task::observation::OBSERVATION_SIZE;
    use crate::task::outcome::Outcome;

    /// Flies both reference policies over `episodes` seeds of `config`; the outcome counts
    /// (good + success, all) per controller.
    fn landings(config: &TaskConfig, episodes: u64) -> Vec<(ControllerKind, usize)> {
        let mut task = LandingTask::new(config.clone()).unwrap();
        [ControllerKind::Pid, ControllerKind::Lqr]
            .into_iter()
            .map(|kind| {
                let mut policy = ReferencePolicy::new(kind, config).unwrap();
                let mut landed = 0;
                for seed in 0..episodes {
                    let mut obs = [0f32; OBSERVATION_SIZE];
                    task.reset(seed, &mut obs).unwrap();
                    policy.reset();
                    for _ in 0..3000 {
                        let action = policy.act(&obs).unwrap();
                        if task.step(&action, &mut obs).unwrap().terminated {
                            break;
                        }
                    }
                    let end = task.end().copied();
                    landed += usize::from(matches!(end.map(|e| e.outcome), Some(Outcome::Good | Outcome::Success)));
                }
                (kind, landed)
            })
            .collect()
    }

    /// The chain a reference policy uses works: in calm air, in the start dispersion and in
    /// steady wind up to 4 m/s from any direction, both autopilots land every episode from
    /// the observation alone.
    #[test]
    fn reference_autopilots_land_from_the_observation() {
        let calm = TaskConfig {
            dispersion: 0.0,
            wind_speed: (0.0, 0.0),
            turbulence: Turbulence::None,
            ..TaskConfig::default()
        };
        let conditions = [
            ("calm", calm.clone(), 4),
            (
                "dispersion",
                TaskConfig {
                    dispersion: 1.0,
                    ..calm.clone()
                },
                8,
            ),
            (
                "wind",
                TaskConfig {
                    wind_speed: (0.0, 4.0),
                    ..calm.clone()
                },
                8,
            ),
        ];
        for (name, config, episodes) in conditions {
            for (kind, landed) in landings(&config, episodes) {
                assert_eq!(landed as u64, episodes, "{name}, {kind:?}: {landed} of {episodes}");
            }
        }
    }

    /// The realistic plant's path law (its own weights on the Zagi, [`TaskConfig::lqr_design`])
    /// lands every calm approach in a 6 m/s crosswind; the X8, the thesis' plant and the
    /// typical sensors keep the default weights.
    #[test]
    fn the_realistic_path_law_holds_a_strong_crosswind() {
        let config = TaskConfig {
            wind_speed: (6.0, 6.0),
            wind_direction: (std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2),
            turbulence: Turbulence::None,
            ..TaskConfig::default()
        };
        let design = config.lqr_design().unwrap();
        assert_eq!(design.path_max.p, crate::task::tuning::LANDING_PATH_ROLL_RATE);
        // The X8's default path law barely feeds back the yaw rate: it keeps the default weights.
        let x8 = TaskConfig {
            airframe: crate::task::approach::realistic_airframe(Airframe::x8()),
            ..config.clone()
        };
        assert!(!x8.yaw_rate_saturates(&LqrDesign::default()).unwrap());
        assert_eq!(
            x8.lqr_design().unwrap(),
            LqrDesign {
                path_rate_course: true,
                ..LqrDesign::default()
            }
        );
        let ideal = TaskConfig {
            airframe: Airframe::zagi(),
            plant: crate::task::plant::Plant::Ideal.config(),
            ..config.clone()
        };
        assert_eq!(ideal.lqr_design().unwrap(), LqrDesign::default());
        let mut typical = config.clone();
        typical.plant.sensors = crate::task::plant::SensorSuite::Typical;
        assert_eq!(
            typical.lqr_design().unwrap(),
            LqrDesign {
                path_rate_course: true,
                ..LqrDesign::default()
            }
        );
        for (kind, landed) in landings(&config, 30) {
            assert_eq!(landed, 30, "{kind:?}: {landed} of 30");
        }
    }

    /// On the realistic plant a calm 6 m/s head- or tailwind lands like a crosswind: the
    /// path law's course error scaled to the cross-track rate and the flare fixed over the
    /// ground (with the course error itself and the flare from the measured ground speed, no
    /// approach of either autopilot landed in the headwind: rolls into the ground at 6 m/s,
    /// short at 6 m/s once the course was scaled).
    #[test]
    fn the_realistic_autopilots_land_in_a_strong_head_and_tailwind() {
        for (name, direction) in [("headwind", 0.0), ("tailwind", std::f64::consts::PI)] {
            let config = TaskConfig {
                wind_speed: (6.0, 6.0),
                wind_direction: (direction, direction),
                turbulence: Turbulence::None,
                ..TaskConfig::default()
            };
            assert!(config.lqr_design().unwrap().path_rate_course && config.guidance().flare_ground_speed.is_some());
            for (kind, landed) in landings(&config, 20) {
                assert!(landed >= 19, "{name}, {kind:?}: {landed} of 20");
            }
        }
    }

    #[test]
    fn commands_are_recorded_and_cleared() {
        let config = TaskConfig::default();
        let mut task = LandingTask::new(config.clone()).unwrap();
        let mut policy = ReferencePolicy::new(ControllerKind::Lqr, &config).unwrap();
        let mut obs = [0f32; OBSERVATION_SIZE];
        task.reset(3, &mut obs).unwrap();
        assert!(policy.last_commands().is_none());
        policy.act(&obs).unwrap();
        let c = *policy.last_commands().unwrap();
        assert_eq!(c.airspeed, config.approach_speed);
        policy.reset();
        assert!(policy.last_commands().is_none());
    }
}
