//! What stands between the policy and the airframe: the task's plant.
//!
//! Two presets ([`Plant`]), each item overridable on its own:
//!
//! | item | `ideal` (the thesis' plant) | `realistic` (the default) |
//! |---|---|---|
//! | `actuators` | none: commands act at once | PyFly's servos and motor lag ([`ActuatorConfig::pyfly`]) |
//! | `rotational_gusts` | off | MIL-F-8785C p_g, q_g, r_g ([`crate::dynamics::rotational_gusts`]) |
//! | `deflection_drag` | linear C_D,δe δe (thesis eq. 2.58) | \|δe\|: deflection never lowers drag |
//! | `sensors` | ideal: the true state | ideal (`typical` adds noise, bias, GPS error; `ekf` the same sensors behind an EKF) |
//! | `action_delay` | 0 control steps | 0 control steps |
//! | `sideslip_limit` | none | 25°: the episode ends past it ([`SIDESLIP_LIMIT`]) |
//!
//! `docs/plant.md` gives the figures and their sources. The deflection drag is the
//! airframe's own field ([`crate::dynamics::params::Airframe::deflection_drag`]): the
//! preset ([`Plant::deflection_drag`]) or the `deflection_drag` keyword sets it, and it is
//! kept there alone.

use crate::dynamics::actuators::ActuatorConfig;
use crate::dynamics::params::DeflectionDrag;
use crate::error::{Error, Result};
use crate::names::named_enum;

/// The longest transport delay the task accepts, control steps.
pub const MAX_ACTION_DELAY: usize = 50;

/// The realistic plant's sideslip limit, rad (25°): past it the episode ends (reason
/// `sideslip`). The airframe's side force, rolling and yawing moments are linear in β and
/// its lift, drag and pitching moment do not depend on β at all (Beard & McLain's model,
/// thesis eqs. 2.62–2.63): slopes taken at small angles, with nothing to say how a swept
/// wing with winglets flies sideways. The rudderless, weathercock-neutral Zagi
/// (C_n_β = −0.0004) keeps whatever sideslip it is given, so a policy can fly far outside
/// that range (`docs/plant.md`); the limit keeps the episodes where the model is credible.
pub const SIDESLIP_LIMIT: f64 = 25.0 * std::f64::consts::PI / 180.0;

/// The plant presets, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plant {
    /// The thesis' plant: instant surfaces, no rotational gusts, the published deflection drag.
    Ideal,
    /// Servos, rotational gusts and drag that never helps, with ideal sensors.
    Realistic,
}

named_enum! {
    /// Every preset.
    Plant, from_str: by_name("plant") {
        Ideal => "ideal",
        Realistic => "realistic",
    }
}

impl Plant {
    /// The preset's items, but the deflection drag ([`Plant::deflection_drag`]).
    pub fn config(&self) -> PlantConfig {
        match self {
            Plant::Ideal => PlantConfig {
                actuators: None,
                rotational_gusts: false,
                sensors: SensorSuite::Ideal,
                action_delay: 0,
                sideslip_limit: None,
            },
            Plant::Realistic => PlantConfig {
                actuators: Some(ActuatorConfig::pyfly()),
                rotational_gusts: true,
                sensors: SensorSuite::Ideal,
                action_delay: 0,
                sideslip_limit: Some(SIDESLIP_LIMIT),
            },
        }
    }

    /// The deflection-drag form the task's airframe takes under this preset, given the
    /// airframe's published form: the thesis' plant flies the published form; the
    /// realistic plant keeps it where it never lowers the drag (the X8's δe²) and
    /// replaces one that can (the Zagi's linear term) with the absolute value.
    pub fn deflection_drag(&self, published: DeflectionDrag) -> DeflectionDrag {
        match self {
            Plant::Ideal => published,
            Plant::Realistic if published.never_lowers_drag() => published,
            Plant::Realistic => DeflectionDrag::Absolute,
        }
    }
}

/// Which sensors the observation is built from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SensorSuite {
    /// The true state.
    Ideal,
    /// Noise, bias and sample rates of a small UAV's sensors, α and β estimated by the
    /// complementary filter ([`crate::control::navigation`]).
    Typical,
    /// The same sensors behind the extended Kalman filter ([`crate::control::ekf`]).
    Ekf,
}

named_enum! {
    /// Every suite.
    SensorSuite, from_str: by_name("sensors") {
        Ideal => "ideal",
        Typical => "typical",
        Ekf => "ekf",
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
    /// |β| past which the episode ends in the air, rad; `None`: no limit.
    pub sideslip_limit: Option<f64>,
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
        if let Some(limit) = self.sideslip_limit {
            if !(limit.is_finite() && (MIN_SIDESLIP_LIMIT..=std::f64::consts::FRAC_PI_2).contains(&limit)) {
                return Err(Error::invalid(
                    "sideslip_limit",
                    format!("must lie in [{MIN_SIDESLIP_LIMIT:.4}, pi/2] rad (1 to 90 deg), got {limit}"),
                ));
            }
        }
        Ok(())
    }
}

/// The smallest sideslip limit the task accepts, rad (1°).
pub const MIN_SIDESLIP_LIMIT: f64 = std::f64::consts::PI / 180.0;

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
        use DeflectionDrag::*;
        assert_eq!(Plant::Ideal.deflection_drag(Linear), Linear);
        assert_eq!(Plant::Realistic.deflection_drag(Linear), Absolute);
        // A published form that never lowers the drag is what both plants fly.
        for form in [Absolute, Quadratic] {
            assert_eq!(Plant::Ideal.deflection_drag(form), form);
            assert_eq!(Plant::Realistic.deflection_drag(form), form);
        }
        assert_eq!((ideal.sensors, real.sensors), (SensorSuite::Ideal, SensorSuite::Ideal));
        assert_eq!(
            (ideal.sideslip_limit, real.sideslip_limit),
            (None, Some(SIDESLIP_LIMIT))
        );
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
        c.actuators = None;
        for bad in [0.0, -0.3, 2.0, f64::NAN, f64::INFINITY] {
            c.sideslip_limit = Some(bad);
            assert!(
                matches!(c.validate(), Err(Error::InvalidInput { field, .. }) if field == "sideslip_limit"),
                "{bad}"
            );
        }
        c.sideslip_limit = Some(std::f64::consts::FRAC_PI_2);
        assert!(c.validate().is_ok());
    }
}
