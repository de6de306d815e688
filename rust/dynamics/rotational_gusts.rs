//! Rotational Dryden gusts (MIL-F-8785C §3.7.3, also MIL-HDBK-1797): the gust gradients
//! over the airframe, felt as angular rates of the air.
//!
//! # Forming filters
//! With b the wingspan, V the airspeed and the linear filters H_v, H_w of
//! [`crate::dynamics::wind`]:
//!
//! ```text
//! H_p(s) = σ_w √(0.8 / V) (π / (4 b))^(1/6) / L_w^(1/3) · 1 / (1 + T_p s),   T_p = 4b/(πV)
//! H_q(s) = −(s / V) / (1 + T_q s) · H_w(s),                                  T_q = 4b/(πV)
//! H_r(s) = +(s / V) / (1 + T_r s) · H_v(s),                                  T_r = 3b/(πV)
//! ```
//!
//! p_g is a first-order process of its own (the spanwise gradient ∂w_g/∂y, independent of
//! the gusts at the centre of gravity), with σ_p = σ_w π √(0.1/b) (π/(4b))^(1/6) / L_w^(1/3)
//! (the integral of |H_p|² over ω ≥ 0, the normalization that gives H_u its σ_u). For the
//! Zagi (b = 1.42 m) in light turbulence that is 0.40, 0.34 and 0.21 rad/s at 3, 5 and 20 m.
//! q_g and r_g are lagged time derivatives of the vertical and lateral gusts at the centre
//! of gravity (frozen turbulence: ∂/∂x = (1/V) d/dt).
//!
//! # Signs, in the body axes used here (x forward, y right, z down)
//! A body point at x ahead of the centre of gravity moves down at −q x when the aircraft
//! pitches at q; in a gust field whose downward component grows along x at ∂w_g/∂x, its
//! air-relative downward velocity changes by −(q + ∂w_g/∂x) x: the air acts on the wing as
//! a pitch rate q − q_g with q_g = −∂w_g/∂x. In the same way a point at y on the right wing
//! sees p − ∂w_g/∂y, so p_g = ∂w_g/∂y, and a point at x sees the sideslip velocity change by
//! (r − ∂v_g/∂x) x, so r_g = +∂v_g/∂x. The aerodynamic rate terms (C_ℓp, C_mq, C_nr, ...)
//! take these air-relative rates (p − p_g, q − q_g, r − r_g); the rigid-body kinematics and
//! the inertial coupling keep the body rates.
//!
//! # Discretization
//! p_g is a normalized Ornstein–Uhlenbeck state advanced exactly, as the translational u
//! channel: x⁺ = e^{−Δs} x + √(1 − e^{−2Δs}) n with Δs = Δt/T_p, output σ_p x. For q_g (and
//! r_g) the normalized vertical (lateral) gust ŵ = w_g/σ_w of the translational generator,
//! which is advanced exactly, is lagged by 1/(1 + T s) with the input linear between
//! samples (first-order hold, exact for such an input), and q_g = −σ_w (ŵ − y)/(V T_q), the
//! output of s/(1 + T s) applied to ŵ, scaled. The lag states start at the current ŵ and v̂
//! (q_g = r_g = 0), and reach the stationary statistics within a few T (≈ 0.1 s at
//! 13 m/s). p_g draws its noise from a generator of its own, seeded from the gust seed, so
//! switching the rotational gusts on leaves the translational gusts' random numbers as they
//! were.

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::dynamics::wind::DrydenGusts;

/// Mixed into the gust seed for the p_g noise stream (the golden-ratio constant).
const STREAM: u64 = 0x9E37_79B9_7F4A_7C15;

/// Airspeed floor for the filter time constants, m/s (as for the translational gusts).
const MIN_AIRSPEED: f64 = 1.0;

/// σ_p of the roll gust, rad/s, for vertical-gust intensity σ_w (m/s), scale length L_w (m)
/// and span b (m); it does not depend on the airspeed.
pub fn roll_gust_sigma(sigma_w: f64, l_w: f64, span: f64) -> f64 {
    RollGustScale::new(span).sigma(sigma_w, l_w)
}

/// The span's factors of σ_p, computed once per airframe: σ_p is needed at every step, and
/// `powf` and `cbrt` cost more than the rest of the step's rotational gusts.
#[derive(Debug, Clone, Copy)]
struct RollGustScale {
    /// √(0.1 / b).
    root: f64,
    /// (π / 4b)^(1/6).
    sixth_root: f64,
    /// The last L_w (NaN: none yet) and its cube root: L_w only changes with the clipped
    /// altitude (not at all near the ground).
    l_w: f64,
    l_w_cbrt: f64,
}

impl RollGustScale {
    fn new(span: f64) -> RollGustScale {
        RollGustScale {
            root: (0.1 / span).sqrt(),
            sixth_root: (std::f64::consts::PI / (4.0 * span)).powf(1.0 / 6.0),
            l_w: f64::NAN,
            l_w_cbrt: f64::NAN,
        }
    }

    /// σ_p (the same operations, in the same order, as the closed form).
    fn sigma(&mut self, sigma_w: f64, l_w: f64) -> f64 {
        if l_w.to_bits() != self.l_w.to_bits() {
            (self.l_w, self.l_w_cbrt) = (l_w, l_w.cbrt());
        }
        sigma_w * std::f64::consts::PI * self.root * self.sixth_root / self.l_w_cbrt
    }
}

/// The rotational gust generator of one airframe (see the module docs).
#[derive(Debug, Clone)]
pub struct RotationalGusts {
    span: f64,
    scale: RollGustScale,
    rng: ChaCha8Rng,
    /// p-channel state, unit stationary variance.
    x_p: f64,
    /// 1/(1 + T_q s) lag of ŵ.
    lag_w: f64,
    /// 1/(1 + T_r s) lag of v̂.
    lag_v: f64,
    /// ŵ and v̂ at the previous step (the first-order hold's start).
    last_w: f64,
    last_v: f64,
}

impl RotationalGusts {
    /// A generator for an airframe of span `span` (m, > 0), the p channel drawn from its
    /// stationary distribution with noise seeded by `seed` (the translational gusts' seed),
    /// the lags starting at `translational`'s current normalized gusts.
    pub fn new(span: f64, seed: u64, translational: &DrydenGusts) -> RotationalGusts {
        let mut gusts = RotationalGusts {
            span,
            scale: RollGustScale::new(span),
            rng: ChaCha8Rng::seed_from_u64(seed ^ STREAM),
            x_p: 0.0,
            lag_w: 0.0,
            lag_v: 0.0,
            last_w: 0.0,
            last_v: 0.0,
        };
        gusts.reseed(seed, translational);
        gusts
    }

    /// Restarts exactly as [`RotationalGusts::new`] with this `seed` would.
    pub fn reseed(&mut self, seed: u64, translational: &DrydenGusts) {
        self.rng = ChaCha8Rng::seed_from_u64(seed ^ STREAM);
        self.x_p = self.rng.sample(StandardNormal);
        let (v, w) = translational.normalized_lateral_vertical();
        (self.lag_v, self.lag_w, self.last_v, self.last_w) = (v, w, v, w);
    }

    /// Advances by `dt` s at airspeed `va` (m/s), after `translational` has stepped, and
    /// returns (p_g, q_g, r_g) in rad/s. Nothing is drawn or advanced without turbulence,
    /// or for a `dt` that is not positive and finite.
    pub fn step(&mut self, translational: &DrydenGusts, va: f64, dt: f64) -> Vector3<f64> {
        let p = translational.params();
        if p.sigma_w == 0.0 && p.sigma_v == 0.0 {
            return Vector3::zeros();
        }
        let v_air = va.max(MIN_AIRSPEED);
        let (v, w) = translational.normalized_lateral_vertical();
        let t_pq = 4.0 * self.span / (std::f64::consts::PI * v_air);
        let t_r = 3.0 * self.span / (std::f64::consts::PI * v_air);
        if dt > 0.0 && dt.is_finite() {
            // The p channel and the q lag share T_p = T_q, so their e^{−Δt/T} − 1 too.
            let em = (-dt / t_pq).exp_m1();
            let n: f64 = self.rng.sample(StandardNormal);
            self.x_p = (1.0 + em) * self.x_p + (-em * (2.0 + em)).sqrt() * n;
            self.lag_w = first_order_hold(self.lag_w, self.last_w, w, dt / t_pq, em);
            let d_r = dt / t_r;
            self.lag_v = first_order_hold(self.lag_v, self.last_v, v, d_r, (-d_r).exp_m1());
            (self.last_v, self.last_w) = (v, w);
        }
        Vector3::new(
            self.scale.sigma(p.sigma_w, p.l_w) * self.x_p,
            -p.sigma_w * (self.last_w - self.lag_w) / (v_air * t_pq),
            p.sigma_v * (self.last_v - self.lag_v) / (v_air * t_r),
        )
    }
}

/// The lag y' = (u − y)/T over one step of d = Δt/T with u linear from `from` to `to`;
/// `expm1_d` is e^{−d} − 1.
#[inline]
fn first_order_hold(y: f64, from: f64, to: f64, d: f64, expm1_d: f64) -> f64 {
    let decay = (-d).exp();
    // 1 − (1 − e^{−d})/d, by series where the closed form cancels.
    let ramp = if d < 1e-4 {
        d / 2.0 - d * d / 6.0
    } else {
        1.0 + expm1_d / d
    };
    decay * y + (1.0 - decay) * from + (to - from) * ramp
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::wind::{gust_params, GustModel, Turbulence};
    use approx::assert_relative_eq;

    const SPAN: f64 = 1.42;
    const VA: f64 = 13.0;

    /// σ of (p_g, q_g, r_g) over `seconds` of flight at constant airspeed and height.
    fn sigmas(altitude: f64, dt: f64, seconds: f64, seed: u64) -> [f64; 3] {
        let mut translational = DrydenGusts::new(Turbulence::Light, GustModel::MilF8785c, seed);
        translational.step(VA, altitude, dt);
        let mut rotational = RotationalGusts::new(SPAN, seed, &translational);
        let n = (seconds / dt) as usize;
        let warm_up = (2.0 / dt) as usize;
        let mut sum = [0.0; 3];
        for k in 0..n + warm_up {
            translational.step(VA, altitude, dt);
            let g = rotational.step(&translational, VA, dt);
            if k >= warm_up {
                for (s, v) in sum.iter_mut().zip(g.iter()) {
                    *s += v * v;
                }
            }
        }
        sum.map(|s| (s / n as f64).sqrt())
    }

    /// σ of the output of (s/V)/(1 + T s) · H(s), H a second-order Dryden filter with σ and
    /// L, by quadrature of the one-sided spectrum (the independent oracle for q_g, r_g).
    fn derivative_sigma(sigma: f64, l: f64, lag: f64) -> f64 {
        let t = l / VA;
        let spectrum = |w: f64| {
            let dryden = sigma * sigma * l / (std::f64::consts::PI * VA) * (1.0 + 3.0 * t * t * w * w)
                / (1.0 + t * t * w * w).powi(2);
            w * w / (VA * VA) / (1.0 + lag * lag * w * w) * dryden
        };
        // ω = e^x on a fine log grid from 1e-4 to 1e6 rad/s (the tail beyond falls as 1/ω²).
        let (a, b, n) = (-9.2f64, 13.8f64, 200_000);
        let h = (b - a) / n as f64;
        let mut integral = 0.0;
        for i in 0..=n {
            let x = a + i as f64 * h;
            let weight = if i == 0 || i == n { 0.5 } else { 1.0 };
            integral += weight * spectrum(x.exp()) * x.exp() * h;
        }
        integral += spectrum(b.exp()) * b.exp(); // the 1/ω² tail: ∫ c/ω² = c/ω_max
        integral.sqrt()
    }

    #[test]
    fn roll_gust_sigma_matches_the_specification_figures() {
        for (h, expected) in [(3.0, 0.40), (5.0, 0.34), (20.0, 0.21)] {
            let p = gust_params(Turbulence::Light, GustModel::MilF8785c, h);
            assert_relative_eq!(roll_gust_sigma(p.sigma_w, p.l_w, SPAN), expected, max_relative = 0.03);
        }
    }

    #[test]
    fn rotational_gust_sigmas_match_mil_f_8785c_at_three_heights_and_two_steps() {
        for altitude in [3.0, 5.0, 20.0] {
            let p = gust_params(Turbulence::Light, GustModel::MilF8785c, altitude);
            let t = 4.0 * SPAN / (std::f64::consts::PI * VA);
            let expected = [
                roll_gust_sigma(p.sigma_w, p.l_w, SPAN),
                derivative_sigma(p.sigma_w, p.l_w, t),
                derivative_sigma(p.sigma_v, p.l_v, 3.0 * SPAN / (std::f64::consts::PI * VA)),
            ];
            for dt in [0.01, 0.002] {
                let got = sigmas(altitude, dt, 1500.0, 7);
                for (axis, (g, e)) in ["p", "q", "r"].iter().zip(got.iter().zip(expected)) {
                    assert!(
                        (g / e - 1.0).abs() < 0.05,
                        "{axis}_g at {altitude} m, dt {dt}: sigma {g:.4} rad/s, MIL-F-8785C {e:.4}"
                    );
                }
            }
        }
    }

    #[test]
    fn no_turbulence_no_rotation_and_seeds_reproduce() {
        let calm = DrydenGusts::new(Turbulence::None, GustModel::MilF8785c, 1);
        let mut r = RotationalGusts::new(SPAN, 1, &calm);
        assert_eq!(r.step(&calm, VA, 0.01), Vector3::zeros());
        let run = |seed: u64| {
            let mut t = DrydenGusts::new(Turbulence::Moderate, GustModel::Beard, seed);
            let mut r = RotationalGusts::new(SPAN, seed, &t);
            (0..200)
                .map(|_| {
                    t.step(VA, 30.0, 0.01);
                    r.step(&t, VA, 0.01).x.to_bits()
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(run(3), run(3));
        assert_ne!(run(3), run(4));
    }

    #[test]
    fn the_hold_is_exact_for_a_ramp() {
        // y' = (u − y)/T with u = t (T = 1, y(0) = 0): y(t) = t − 1 + e^{−t}.
        let (mut y, dt) = (0.0, 0.05);
        for k in 0..40 {
            y = first_order_hold(y, k as f64 * dt, (k + 1) as f64 * dt, dt, (-dt).exp_m1());
        }
        assert_relative_eq!(y, 2.0 - 1.0 + (-2.0f64).exp(), epsilon = 1e-12);
        assert_relative_eq!(
            first_order_hold(0.3, 1.0, 1.0, 1e-6, (-1e-6f64).exp_m1()),
            0.3 + (1.0 - 0.3) * 1e-6,
            epsilon = 1e-12
        );
    }
}
