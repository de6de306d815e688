//! The reference policies of the landing task: the PID and LQR autopilots with the landing
//! guidance, seeing only the observation — exactly what a learned policy sees.
//!
//! Each step: observation → [`decode_observation`] → [`LandingGuidance`] commands →
//! autopilot controls → [`controls_to_action`] (normalized, as the env expects).

use crate::analysis::trim::TrimTarget;
use crate::control::autopilot::{AnyAutopilot, Autopilot, ControllerKind};
use crate::dynamics::models::six_dof::SixDof;
use crate::dynamics::params::Airframe;
use crate::error::Result;
use crate::guidance::landing::LandingGuidance;
use crate::task::landing::{controls_to_action, decode_observation, TaskConfig, ACTION_SIZE};

/// One autopilot flying one env; [`ReferencePolicy::reset`] at every episode start.
#[derive(Debug, Clone)]
pub struct ReferencePolicy {
    autopilot: AnyAutopilot,
    guidance: LandingGuidance,
    airframe: Airframe,
    dt: f64,
    steps: u64,
}

impl ReferencePolicy {
    /// Designs the `kind` autopilot for the task's approach (its airspeed and glide slope).
    pub fn new(kind: ControllerKind, config: &TaskConfig) -> Result<ReferencePolicy> {
        config.validate()?;
        let dt = 1.0 / config.control_rate;
        let model = SixDof::new(config.airframe.clone());
        let target = TrimTarget::straight(config.approach_speed, -config.glide_slope);
        Ok(ReferencePolicy {
            autopilot: AnyAutopilot::new(kind, &model, &target, dt)?,
            guidance: LandingGuidance::new(config.guidance())?,
            airframe: config.airframe.clone(),
            dt,
            steps: 0,
        })
    }

    /// Clears integrators, filters, the flare state and the clock.
    pub fn reset(&mut self) {
        self.autopilot.reset();
        self.guidance.reset();
        self.steps = 0;
    }

    /// The normalized action for one observation.
    pub fn act(&mut self, observation: &[f32]) -> Result<[f64; ACTION_SIZE]> {
        let flight = decode_observation(observation, self.steps as f64 * self.dt)?;
        let commands = self.guidance.update(&flight);
        let controls = self.autopilot.update(&flight, &commands);
        self.steps += 1;
        Ok(controls_to_action(&controls, &self.airframe))
    }
}
