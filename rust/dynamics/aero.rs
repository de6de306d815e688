//! Aerodynamic coefficients and propeller thrust (thesis eqs. 2.60–2.72, book ch. 4).
//!
//! Longitudinal coefficients act in the stability frame (lift ⟂ to the air-relative
//! velocity in the body x–z plane, drag opposite to it); lateral ones in body axes.

use crate::dynamics::params::{Airframe, DeflectionDrag};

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
    let sigma = stall_blend(af, alpha);
    let flat_plate = 2.0 * alpha.signum() * sin_alpha * sin_alpha * cos_alpha;
    (1.0 - sigma) * (af.c_l_0 + af.c_l_alpha * alpha) + sigma * flat_plate
}

/// Static drag coefficient of the thesis' polar, C_D0 + k_D/L (C_L0 + C_Lα α)²
/// (thesis eq. 2.69).
#[inline]
pub fn drag_coefficient(af: &Airframe, alpha: f64) -> f64 {
    let cl_linear = af.c_l_0 + af.c_l_alpha * alpha;
    af.c_d_0 + af.k_induced() * cl_linear * cl_linear
}

/// The elevator drag increment in the form the airframe selects.
#[inline]
pub fn deflection_drag(af: &Airframe, delta_e: f64) -> f64 {
    match af.deflection_drag {
        DeflectionDrag::Linear => af.c_d_delta_e * delta_e,
        DeflectionDrag::Absolute => af.c_d_delta_e * delta_e.abs(),
    }
}

/// Propeller thrust along body x, N (thesis eq. 2.60):
/// T = ½ ρ S_prop C_prop [(k_motor δt)² − Va²]; negative (braking) when Va > k_motor δt.
#[inline]
pub fn thrust(af: &Airframe, va: f64, delta_t: f64) -> f64 {
    let exit = af.k_motor * delta_t;
    0.5 * af.rho * af.s_prop * af.c_prop * (exit * exit - va * va)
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
