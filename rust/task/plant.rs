//! What stands between the policy and the airframe: the task's plant.
//!
//! Two presets ([`Plant`]), each item overridable on its own:
//!
//! | item | `ideal` (the thesis' plant) | `realistic` (the default) |
//! |---|---|---|
//! | `actuators` | none: commands act at once | PyFly's servos and motor lag ([`ActuatorConfig::pyfly`]) |
//! | `rotational_gusts` | off | MIL-F-8785C p_g, q_g, r_g ([`crate::dynamics::rotational_gusts`]) |
//! | `deflection_drag` | linear C_D,δe δe (thesis eq. 2.58) | \|δe\|: deflection never lowers drag |
//! | `sensors` | ideal: the true state | ideal (`typical` adds noise, bias, GPS error) |
//! | `action_delay` | 0 control steps | 0 control steps |
//!
//! `docs/plant.md` gives the figures and their sources. The deflection drag is the
//! airframe's own field ([`crate::dynamics::params::Airframe::deflection_drag`]): the
//! preset ([`Plant::deflection_drag`]) or the `deflection_drag` keyword sets it, and it is
//! kept there alone.

use std::str::FromStr;

use crate::dynamics::actuators::ActuatorConfig;
use crate::dynamics::params::DeflectionDrag;
use crate::error::{by_name, Error, Result};

/// The longest transport delay the task accepts, control steps.
pub const MAX_ACTION_DELAY: usize = 50;

/// The plant presets, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plant {
    /// The thesis' plant: instant surfaces, no rotational gusts, linear deflection drag.
    Ideal,
    /// Servos, rotational gusts and drag that never helps, with ideal sensors.
    Realistic,
}

impl Plant {
    /// Every preset.
    pub const ALL: [Plant; 2] = [Plant::Ideal, Plant::Realistic];

    /// The name that [`FromStr`] accepts.
    pub fn name(&self) -> &'static str {
        match self {
            Plant::Ideal => "ideal",
            Plant::Realistic => "realistic",
        }
    }

    /// The preset's items, but the deflection drag ([`Plant::deflection_drag`]).
    pub fn config(&self) -> PlantConfig {
        match self {
            Plant::Ideal => PlantConfig {
                actuators: None,
                rotational_gusts: false,
                sensors: SensorSuite::Ideal,
                action_delay: 0,
            },
            Plant::Realistic => PlantConfig {
                actuators: Some(ActuatorConfig::pyfly()),
                rotational_gusts: true,
                sensors: SensorSuite::Ideal,
                action_delay: 0,
            },
        }
    }

    /// The preset's deflection-drag form, which the task's airframe takes.
    pub fn deflection_drag(&self) -> DeflectionDrag {
        match self {
            Plant::Ideal => DeflectionDrag::Linear,
            Plant::Realistic => DeflectionDrag::Absolute,
        }
    }
}

impl FromStr for Plant {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        by_name("plant", s, &Plant::ALL, Plant::name)
    }
}

/// Which sensors the observation is built from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SensorSuite {
    /// The true state.
    Ideal,
    /// Noise, bias and sample rates of a small UAV's sensors, α and β estimated.
    Typical,
}

impl SensorSuite {
    /// Every suite.
    pub const ALL: [SensorSuite; 2] = [SensorSuite::Ideal, SensorSuite::Typical];

    /// The name that [`FromStr`] accepts.
    pub fn name(&self) -> &'static str {
        match self {
            SensorSuite::Ideal => "ideal",
            SensorSuite::Typical => "typical",
        }
    }
}

impl FromStr for SensorSuite {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        by_name("sensors", s, &SensorSuite::ALL, SensorSuite::name)
    }
}

/// The plant's items (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PlantConfig {
    /// Servos and motor lag; `None`: commands act at once.
    pub actuators: Option<ActuatorConfig>,
    /// Whether the turbulence has rotational gusts.
    pub rotational_gusts: bool,
    /// The sensors behind the observation.
    pub sensors: SensorSuite,
    /// Transport delay from action to servo command, whole control steps.
    pub action_delay: usize,
}

impl PlantConfig {
    /// Checks every item; errors name the keyword.
    pub fn validate(&self) -> Result<()> {
        if let Some(a) = &self.actuators {
            a.validate()?;
        }
        if self.action_delay > MAX_ACTION_DELAY {
            return Err(Error::invalid(
                "action_delay",
                format!(
                    "must lie in [0, {MAX_ACTION_DELAY}] control steps, got {}",
                    self.action_delay
                ),
            ));
        }
        Ok(())
    }
}

impl Default for PlantConfig {
    fn default() -> Self {
        Plant::Realistic.config()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_name_the_keyword() {
        for p in Plant::ALL {
            assert_eq!(p.name().parse::<Plant>().unwrap(), p);
        }
        for s in SensorSuite::ALL {
            assert_eq!(s.name().parse::<SensorSuite>().unwrap(), s);
        }
        match "real".parse::<Plant>() {
            Err(Error::InvalidInput { field, reason }) => {
                assert_eq!(field, "plant");
                assert!(reason.contains("ideal, realistic"), "{reason}");
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!("noisy".parse::<SensorSuite>(), Err(Error::InvalidInput { field, .. }) if field == "sensors"));
    }

    #[test]
    fn the_realistic_preset_is_the_default_and_differs_from_the_ideal_in_every_plant_item() {
        let (ideal, real) = (Plant::Ideal.config(), Plant::Realistic.config());
        assert_eq!(PlantConfig::default(), real);
        assert!(ideal.actuators.is_none() && real.actuators.is_some());
        assert!(!ideal.rotational_gusts && real.rotational_gusts);
        assert_eq!(Plant::Ideal.deflection_drag(), DeflectionDrag::Linear);
        assert_eq!(Plant::Realistic.deflection_drag(), DeflectionDrag::Absolute);
        assert_eq!((ideal.sensors, real.sensors), (SensorSuite::Ideal, SensorSuite::Ideal));
    }

    #[test]
    fn bad_items_name_their_keyword() {
        let mut c = PlantConfig {
            action_delay: MAX_ACTION_DELAY + 1,
            ..PlantConfig::default()
        };
        assert!(matches!(c.validate(), Err(Error::InvalidInput { field, .. }) if field == "action_delay"));
        c.action_delay = 0;
        c.actuators = Some(ActuatorConfig {
            rate_limit: 0.0,
            ..ActuatorConfig::pyfly()
        });
        assert!(matches!(c.validate(), Err(Error::InvalidInput { field, .. }) if field == "actuators.rate_limit"));
    }
}
