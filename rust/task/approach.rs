//! The approach an airframe flies, derived from its data: the glide slope
//! ([`derived_approach`]), the approach speed ([`derived_approach_speed`]), the steepest
//! steady descent at a speed, and the approach trim (docs/airframes.md).

use crate::analysis::trim::{trim_six_dof, SixDofTrim, TrimTarget};
use crate::dynamics::aero::stall_speed;
use crate::dynamics::models::six_dof::SixDof;
use crate::dynamics::params::Airframe;
use crate::error::{Error, Result};
use crate::task::plant::Plant;

/// The steepest glide slope the task gives an airframe, deg: a small UAV's usual 3–6°
/// approach path, at the steep end the Zagi's published model trims at its approach speed
/// (its steepest steady descent at 13 m/s is about 4.8°).
pub const GLIDE_SLOPE_DEG: f64 = 4.0;

/// The step, deg, by which [`derived_approach`] shallows the path.
pub const GLIDE_SLOPE_STEP_DEG: f64 = 0.5;

/// The tailwind, as a share of the approach speed, whose steepening of the air path the
/// glide slope leaves room for: on a path fixed over the ground a tailwind W steepens the
/// descent through the air from γ to about γ (1 + W/V).
pub const TAILWIND_ALLOWANCE: f64 = 0.5;

/// The airframe's approach: its glide slope (rad) and the approach speed (m/s,
/// [`derived_approach_speed`]) on it. The glide slope is the steepest multiple of [`GLIDE_SLOPE_STEP_DEG`] up
/// to [`GLIDE_SLOPE_DEG`] whose descent, steepened by a tailwind of [`TAILWIND_ALLOWANCE`]
/// × its approach speed ([`derived_approach_speed`]), the airframe still trims with a drag
/// that never helps (its own physical wing, whatever the plant). The Zagi gets 4° (its
/// steepest such descent at 13 m/s is past the 10° the search looks at); the slippery X8,
/// whose steepest descent at 12.5 m/s is 4.8°, gets 3° (on 4° its calm-air touchdowns in a 4–6 m/s tailwind
/// came in above 1.3 V_s: docs/airframes.md). An error names `glide_slope` when no slope
/// down to 1° qualifies.
pub fn derived_approach(airframe: &Airframe) -> Result<(f64, f64)> {
    let model = SixDof::new(realistic_airframe(airframe.clone()));
    let steps = ((GLIDE_SLOPE_DEG - 1.0) / GLIDE_SLOPE_STEP_DEG).round() as usize;
    for k in 0..=steps {
        let gamma = (GLIDE_SLOPE_DEG - k as f64 * GLIDE_SLOPE_STEP_DEG).to_radians();
        let Ok(va) = derived_approach_speed(airframe, gamma) else {
            continue;
        };
        let steepened = (gamma.tan() * (1.0 + TAILWIND_ALLOWANCE)).atan();
        if trim_six_dof(&model, &TrimTarget::straight(va, -steepened)).is_ok() {
            return Ok((gamma, va));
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

/// `airframe` with the deflection drag the realistic plant gives it.
pub fn realistic_airframe(airframe: Airframe) -> Airframe {
    Airframe {
        deflection_drag: Plant::Realistic.deflection_drag(airframe.deflection_drag),
        ..airframe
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

/// The trimmed descent at `approach_speed` on `glide_slope` (rad), with a trim failure
/// turned into an error that names the argument to change.
pub fn approach_trim(model: &SixDof, approach_speed: f64, glide_slope: f64) -> Result<SixDofTrim> {
    let target = TrimTarget::straight(approach_speed, -glide_slope);
    match trim_six_dof(model, &target) {
        Ok(t) => Ok(t),
        Err(Error::TrimInfeasible { limit, required, bound }) if limit == "alpha_stall" => Err(Error::invalid(
            "approach_speed",
            format!(
                "{} m/s is too slow to trim a {:.2} deg descent: alpha would be {required:.3} rad (stall {bound:.3} rad)",
                approach_speed,
                glide_slope.to_degrees()
            ),
        )),
        Err(Error::TrimInfeasible { limit, required, bound }) => {
            let steepest = steepest_glide_slope(model, approach_speed);
            let hint = match steepest {
                Some(g) => format!(
                    "; the steepest steady descent at {} m/s is about {g:.4} rad ({:.2} deg): use glide_slope <= {g:.4}",
                    approach_speed,
                    g.to_degrees()
                ),
                None => String::new(),
            };
            Err(Error::invalid(
                "glide_slope",
                format!(
                    "the airframe cannot fly a steady {:.4} rad ({:.2} deg) descent at {} m/s: the trim needs {limit} = {required:.4} (limit {bound:.4}){hint}",
                    glide_slope,
                    glide_slope.to_degrees(),
                    approach_speed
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
    use crate::task::config::{TaskConfig, TaskOptions};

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
            derived_approach(&Airframe::zagi()).unwrap().0,
            GLIDE_SLOPE_DEG.to_radians()
        );
        assert_eq!(TaskConfig::default().glide_slope, 4f64.to_radians());
        let x8 = Airframe::x8();
        let (gamma, va) = derived_approach(&x8).unwrap();
        assert_eq!(gamma, 3f64.to_radians());
        assert_eq!(va, derived_approach_speed(&x8, gamma).unwrap());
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
