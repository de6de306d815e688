//! The action: `[δe, δa, δt]` normalized to [−1, 1] and clipped there, mapped to the
//! physical controls: δe = a₀ · 2 δ_max, δa = a₁ · 2 δ_max (δ_max the per-elevon limit: ±1
//! puts both elevons, or the two in opposition, at the limit), δt = (a₂ + 1)/2. A combined
//! command saturates per elevon in the model
//! ([`crate::dynamics::models::Model::apply_limits`]).

use crate::dynamics::models::six_dof::Controls;
use crate::dynamics::params::Airframe;
use crate::error::{Error, Result};

/// Number of action components (δe, δa, δt).
pub const ACTION_SIZE: usize = 3;

/// The action's components, in order.
pub const ACTION_NAMES: [&str; ACTION_SIZE] = ["delta_e", "delta_a", "delta_t"];

/// Checks an action: three finite values (any magnitude: they are clipped); errors name
/// the component (`action.delta_e`, ...).
pub fn check_action(action: &[f64]) -> Result<[f64; ACTION_SIZE]> {
    three_finite("action", action)
}

/// Checks physical controls `[δe, δa, δt]` (rad, rad, throttle): three finite values;
/// errors name the component (`controls.delta_e`, ...).
pub fn check_controls(controls: &[f64]) -> Result<Controls> {
    let [delta_e, delta_a, delta_t] = three_finite("controls", controls)?;
    Ok(Controls {
        delta_e,
        delta_a,
        delta_t,
    })
}

/// `given` as three finite numbers; errors name `what` or `what.<component>`.
fn three_finite(what: &str, given: &[f64]) -> Result<[f64; ACTION_SIZE]> {
    let values: [f64; ACTION_SIZE] = given
        .try_into()
        .map_err(|_| Error::invalid(what, format!("expected {ACTION_SIZE} values, got {}", given.len())))?;
    for (v, name) in values.iter().zip(ACTION_NAMES) {
        if !v.is_finite() {
            return Err(Error::invalid(
                format!("{what}.{name}"),
                format!("must be finite, got {v}"),
            ));
        }
    }
    Ok(values)
}

/// The action as the task applies it: clipped to [−1, 1], then rounded to `f32` (the
/// action space's dtype), so that an action given in either precision acts the same.
pub fn clip_action(action: &[f64; ACTION_SIZE]) -> [f64; ACTION_SIZE] {
    action.map(|v| v.clamp(-1.0, 1.0) as f32 as f64)
}

/// Physical controls of a normalized action (clipped to [−1, 1] first; see the module docs).
pub fn action_to_controls(action: &[f64; ACTION_SIZE], airframe: &Airframe) -> Controls {
    let a = action.map(|v| v.clamp(-1.0, 1.0));
    let surface = 2.0 * airframe.elevon_limit;
    Controls {
        delta_e: a[0] * surface,
        delta_a: a[1] * surface,
        delta_t: 0.5 * (a[2] + 1.0),
    }
}

/// The normalized action of physical controls (the inverse of [`action_to_controls`]),
/// clipped to [−1, 1].
pub fn controls_to_action(controls: &Controls, airframe: &Airframe) -> [f64; ACTION_SIZE] {
    let surface = 2.0 * airframe.elevon_limit;
    [
        controls.delta_e / surface,
        controls.delta_a / surface,
        2.0 * controls.delta_t - 1.0,
    ]
    .map(|v| v.clamp(-1.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn action_mapping_round_trips_and_clips() {
        let af = Airframe::zagi();
        let u = action_to_controls(&[0.5, -0.25, 0.0], &af);
        assert_relative_eq!(u.delta_e, 0.5 * 2.0 * af.elevon_limit);
        assert_relative_eq!(u.delta_a, -0.25 * 2.0 * af.elevon_limit);
        assert_relative_eq!(u.delta_t, 0.5);
        let a = controls_to_action(&u, &af);
        assert_relative_eq!(a[0], 0.5);
        assert_relative_eq!(a[1], -0.25);
        assert_relative_eq!(a[2], 0.0);
        let clipped = action_to_controls(&[3.0, -7.0, -2.0], &af);
        assert_eq!(clipped, action_to_controls(&[1.0, -1.0, -1.0], &af));
        assert_eq!(clipped.delta_t, 0.0);
        assert_eq!(clip_action(&[0.1, -3.0, 2.0]), [0.1f32 as f64, -1.0, 1.0]);
    }

    #[test]
    fn bad_actions_name_the_component() {
        let field = crate::error::field_of;
        assert_eq!(
            field(check_action(&[f64::NAN, 0.0, 0.0]).unwrap_err()),
            "action.delta_e"
        );
        assert_eq!(
            field(check_action(&[0.0, 0.0, f64::INFINITY]).unwrap_err()),
            "action.delta_t"
        );
        assert_eq!(field(check_action(&[0.0; 2]).unwrap_err()), "action");
        assert_eq!(check_action(&[5.0, -5.0, 0.0]).unwrap(), [5.0, -5.0, 0.0]);
    }
}
