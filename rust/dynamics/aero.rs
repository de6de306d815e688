//! Aerodynamic coefficients and propeller thrust (thesis eqs. 2.60–2.72, book ch. 4), in
//! the forms the airframe's data selects (the Zagi's thesis forms, the X8's measured ones).
//!
//! Longitudinal coefficients act in the stability frame (lift ⟂ to the air-relative
//! velocity in the body x–z plane, drag opposite to it); lateral ones in body axes.

use std::f64::consts::PI;

use crate::dynamics::params::{Airframe, DeflectionDrag, DragModel, PitchStall, ThrustModel};

/// Stall blending function σ(α) (thesis eq. 2.67): ≈ 0 in attached flow, ≈ 1 past ±α0.
#[inline]
pub fn stall_blend(af: &Airframe, alpha: f64) -> f64 {
    let m = af.stall_blend_rate;
    // The two exponentials are e^{−M(α−α0)} and e^{M(α+α0)}; both overflow only past
    // |α| ≈ 14 rad, far outside atan2's range.
    let e_minus = (-m * (alpha - af.alpha0)).exp();
    let e_plus = (m * (alpha + af.alpha0)).exp();
    (1.0 + e_minus + e_plus) / ((1.0 + e_minus) * (1.0 + e_plus))
}

/// Static lift coefficient C_L(α), blended from the linear curve to a flat plate
/// (thesis eq. 2.66).
#[inline]
pub fn lift_coefficient(af: &Airframe, alpha: f64) -> f64 {
    let (s, c) = alpha.sin_cos();
    lift_coefficient_trig(af, alpha, s, c)
}

/// [`lift_coefficient`] with sin α and cos α supplied by the caller.
#[inline]
pub fn lift_coefficient_trig(af: &Airframe, alpha: f64, sin_alpha: f64, cos_alpha: f64) -> f64 {
    lift_coefficient_blended(af, alpha, stall_blend(af, alpha), sin_alpha, cos_alpha)
}

/// [`lift_coefficient`] with σ(α), sin α and cos α supplied by the caller.
#[inline]
pub fn lift_coefficient_blended(af: &Airframe, alpha: f64, sigma: f64, sin_alpha: f64, cos_alpha: f64) -> f64 {
    let flat_plate = 2.0 * alpha.signum() * sin_alpha * sin_alpha * cos_alpha;
    (1.0 - sigma) * (af.c_l_0 + af.c_l_alpha * alpha) + sigma * flat_plate
}

/// Static drag coefficient of the clean wing at zero sideslip: the airframe's drag law
/// ([`DragModel`]) at (α, β = 0).
#[inline]
pub fn drag_coefficient(af: &Airframe, alpha: f64) -> f64 {
    drag_coefficient_beta(af, alpha, 0.0)
}

/// Static drag coefficient of the clean wing at (α, β): the thesis' polar
/// C_D0 + (C_L0 + C_Lα α)²/(π e AR) (eq. 2.69; no β term), or the polynomial
/// C_D0 + C_Dα1 α + C_Dα2 α² + C_Dβ1 β + C_Dβ2 β².
#[inline]
pub fn drag_coefficient_beta(af: &Airframe, alpha: f64, beta: f64) -> f64 {
    match af.drag {
        DragModel::Polar { oswald, .. } => {
            let cl_linear = af.c_l_0 + af.c_l_alpha * alpha;
            af.c_d_0 + induced_drag_factor(af, oswald) * cl_linear * cl_linear
        }
        DragModel::Polynomial {
            c_d_alpha1,
            c_d_alpha2,
            c_d_beta1,
            c_d_beta2,
        } => af.c_d_0 + (c_d_alpha1 + c_d_alpha2 * alpha) * alpha + (c_d_beta1 + c_d_beta2 * beta) * beta,
    }
}

/// Induced-drag factor k_D/L = 1/(π e AR) of the polar (thesis eq. 2.70).
#[inline]
pub fn induced_drag_factor(af: &Airframe, oswald: f64) -> f64 {
    1.0 / (PI * oswald * af.aspect_ratio())
}

/// The clean wing's drag coefficient at lift coefficient `c_l` on the attached-flow lift
/// line (the point-mass models' polar): C_D0 + k C_L² for the polar, the polynomial at
/// α = (C_L − C_L0)/C_Lα and β = 0 otherwise.
pub fn drag_of_lift(af: &Airframe, c_l: f64) -> f64 {
    match af.drag {
        DragModel::Polar { oswald, .. } => af.c_d_0 + induced_drag_factor(af, oswald) * c_l * c_l,
        DragModel::Polynomial { .. } => drag_coefficient(af, (c_l - af.c_l_0) / af.c_l_alpha),
    }
}

/// The linear drag C_D0 + C_Dα α of the book's airspeed transfer function (§5.4) at the
/// trim α: the polar's published slope C_D_alpha, or the polynomial itself.
pub fn transfer_function_drag(af: &Airframe, alpha: f64) -> f64 {
    match af.drag {
        DragModel::Polar { c_d_alpha, .. } => af.c_d_0 + c_d_alpha * alpha,
        DragModel::Polynomial { .. } => drag_coefficient(af, alpha),
    }
}

/// The elevator drag increment in the form the airframe selects.
#[inline]
pub fn deflection_drag(af: &Airframe, delta_e: f64) -> f64 {
    match af.deflection_drag {
        DeflectionDrag::Linear => af.c_d_delta_e * delta_e,
        DeflectionDrag::Absolute => af.c_d_delta_e * delta_e.abs(),
        DeflectionDrag::Quadratic => af.c_d_delta_e * delta_e * delta_e,
    }
}

/// Static pitching-moment coefficient C_m(α) without the rate and elevator terms: linear,
/// or blended to a flat plate past the stall with the lift's σ(α) (`sigma`, PyFly).
#[inline]
pub fn pitching_moment_coefficient(af: &Airframe, alpha: f64, sigma: f64, sin_alpha: f64) -> f64 {
    match af.pitch_stall {
        PitchStall::None => af.c_m_0 + af.c_m_alpha * alpha,
        PitchStall::FlatPlate { c_m_flat_plate } => {
            (1.0 - sigma) * (af.c_m_0 + af.c_m_alpha * alpha)
                + sigma * c_m_flat_plate * alpha.signum() * sin_alpha * sin_alpha
        }
    }
}

/// Propeller thrust along body x, N, in the airframe's thrust law: the book's
/// T = ½ ρ S_prop C_prop [(k_motor δt)² − Va²] (thesis eq. 2.60; negative, braking, when
/// Va > k_motor δt), or the ducted fan's V_d = Va + δt (k_motor − Va),
/// T = ½ ρ S_prop C_prop V_d (V_d − Va).
#[inline]
pub fn thrust(af: &Airframe, va: f64, delta_t: f64) -> f64 {
    let k = 0.5 * af.rho * af.s_prop * af.c_prop;
    match af.thrust_model {
        ThrustModel::BeardMclain => {
            let exit = af.k_motor * delta_t;
            k * (exit * exit - va * va)
        }
        ThrustModel::DuctedFan => {
            let v_d = va + delta_t * (af.k_motor - va);
            k * v_d * (v_d - va)
        }
    }
}

/// The thrust fraction s = (T(δt) − T(0)) / (T(1) − T(0)) at airspeed `va`
/// ([`ThrustModel::fraction`]).
#[inline]
pub fn thrust_fraction(af: &Airframe, va: f64, delta_t: f64) -> f64 {
    af.thrust_model.fraction(af.k_motor, va, delta_t)
}

/// ds/dδt of [`thrust_fraction`] at (va, δt).
#[inline]
pub fn thrust_fraction_slope(af: &Airframe, va: f64, delta_t: f64) -> f64 {
    af.thrust_model.fraction_slope(af.k_motor, va, delta_t)
}

/// The throttle δt ≥ 0 of a thrust fraction s at airspeed `va` (s < 0 maps to 0).
#[inline]
pub fn throttle_for_fraction(af: &Airframe, va: f64, s: f64) -> f64 {
    af.thrust_model.throttle_for_fraction(af.k_motor, va, s)
}

/// Angle of attack at which the static lift curve peaks: the model's stall angle.
///
/// Found by golden-section search on (0, α0 + 0.3]; the blended curve has one maximum there.
pub fn alpha_stall(af: &Airframe) -> f64 {
    let (mut lo, mut hi) = (0.0_f64, af.alpha0 + 0.3);
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..200 {
        let a = hi - ratio * (hi - lo);
        let b = lo + ratio * (hi - lo);
        if lift_coefficient(af, a) < lift_coefficient(af, b) {
            lo = a;
        } else {
            hi = b;
        }
    }
    0.5 * (lo + hi)
}

/// Largest trimmed lift coefficient of the attached-flow lift curve with δe from the
/// pitch balance δe(α) = −(C_m0 + C_mα α)/C_mδe (rate terms neglected), the maximum over
/// 401 points of [0, α_stall].
pub fn trimmed_lift_max(af: &Airframe) -> f64 {
    let stall = alpha_stall(af);
    let n = 400;
    (0..=n)
        .map(|i| {
            let alpha = stall * i as f64 / n as f64;
            let delta_e = -(af.c_m_0 + af.c_m_alpha * alpha) / af.c_m_delta_e;
            lift_coefficient(af, alpha) + af.c_l_delta_e * delta_e
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Stall speed V_s = √(2 m g / (ρ S C_L,max)) of the airframe, m/s with δe from the
/// pitch balance δe(α) = −(C_m0 + C_mα α)/C_mδe (rate terms neglected), the maximum over
/// 401 points of [0, α_stall].
pub fn stall_speed(af: &Airframe) -> f64 {
    (2.0 * af.mass * af.gravity / (af.rho * af.wing_area * trimmed_lift_max(af))).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The |δe| form never lowers the drag below the clean wing's, over a grid of α and δe;
    /// the thesis' linear form does for every negative δe (Table E.1's C_Dδe > 0).
    #[test]
    fn absolute_deflection_drag_never_helps() {
        let absolute = Airframe {
            deflection_drag: DeflectionDrag::Absolute,
            ..Airframe::zagi()
        };
        let linear = Airframe::zagi();
        for i in 0..=40 {
            let alpha = -0.2 + 0.6 * i as f64 / 40.0;
            let clean = drag_coefficient(&absolute, alpha);
            for j in 0..=40 {
                let delta_e = -2.0 * absolute.elevon_limit + 4.0 * absolute.elevon_limit * j as f64 / 40.0;
                assert!(drag_coefficient(&absolute, alpha) + deflection_drag(&absolute, delta_e) >= clean);
                if delta_e < 0.0 {
                    assert!(drag_coefficient(&linear, alpha) + deflection_drag(&linear, delta_e) < clean);
                }
            }
        }
    }

    #[test]
    fn attached_flow_lift_is_linear_and_post_stall_is_flat_plate() {
        let af = Airframe::zagi();
        assert_relative_eq!(
            lift_coefficient(&af, 0.05),
            af.c_l_0 + af.c_l_alpha * 0.05,
            max_relative = 1e-6
        );
        let a: f64 = 1.0;
        assert_relative_eq!(
            lift_coefficient(&af, a),
            2.0 * a.sin().powi(2) * a.cos(),
            max_relative = 1e-6
        );
        assert!(stall_blend(&af, 0.0) < 1e-9);
    }

    #[test]
    fn stall_angle_is_the_lift_peak_near_alpha0() {
        let af = Airframe::zagi();
        let a = alpha_stall(&af);
        assert!((a - af.alpha0).abs() < 0.1, "alpha_stall = {a}");
        assert!(lift_coefficient(&af, a) > lift_coefficient(&af, a - 0.02));
        assert!(lift_coefficient(&af, a) > lift_coefficient(&af, a + 0.02));
    }

    #[test]
    fn thrust_brakes_above_the_exit_speed() {
        let af = Airframe::zagi();
        assert!(thrust(&af, 12.0, 0.5) < 0.0);
        assert!(thrust(&af, 12.0, 0.7) > 0.0);
        assert_eq!(thrust(&af, 10.0, 0.5), 0.0);
    }

    #[test]
    fn deflection_drag_forms_differ_only_in_sign_handling() {
        let mut af = Airframe::zagi();
        assert_relative_eq!(deflection_drag(&af, -0.2), -0.2 * af.c_d_delta_e);
        af.deflection_drag = DeflectionDrag::Absolute;
        assert_relative_eq!(deflection_drag(&af, -0.2), 0.2 * af.c_d_delta_e);
    }
}
