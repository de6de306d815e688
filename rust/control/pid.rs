//! Discrete PID loop of Beard & McLain §6.5 (book eqs. 6.24–6.27 and the authors'
//! `PIDControl` class), in the form every autopilot loop here uses.
//!
//! With error e = r − y and sample time T_s:
//!
//! ```text
//! I_k   = I_{k−1} + (T_s/2)(e_k + e_{k−1})                       (Tustin integrator)
//! D_k   = (2τ − T_s)/(2τ + T_s) D_{k−1} + 2/(2τ + T_s)(e_k − e_{k−1})   (dirty derivative)
//! u_k   = u_ff + k_p e_k + k_i I_k + k_d D_k        (or − k_d ẏ with a measured rate)
//! u_sat = sat(u_k, [u_min, u_max])
//! ```
//!
//! The dirty derivative is the Tustin discretization of s/(τ s + 1): a derivative
//! band-limited to 1/τ rad/s, so sensor noise is not amplified without bound.
//!
//! Anti-windup (book §6.5, "integrator anti-windup"):
//! - [`AntiWindup::BackCalculation`]: after saturation, I_k += (u_sat − u_k)/k_i, so the
//!   unsaturated output sits exactly at the limit and the loop leaves saturation as soon as
//!   the error reverses. The book's code uses (T_s/k_i)(u_sat − u_k), a tracking time
//!   constant of 1 s; removing the excess within the sample is the limit of a fast tracking
//!   constant and needs no extra parameter. This is the default.
//! - [`AntiWindup::Clamp`]: conditional integration — the step that would push a saturated
//!   output further into saturation is undone.
//! - [`AntiWindup::None`]: plain integration (for tests that show windup).
//!
//! The integrator can also be frozen by the caller ([`Pid::update`]'s `integrate` flag),
//! e.g. while the error is too large for the linear design to be meaningful.

use crate::error::{require_finite, require_positive, Error, Result};
use crate::names::named_fields;

/// How the integrator is protected against windup during output saturation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AntiWindup {
    /// No protection: the integrator keeps integrating while the output is saturated.
    None,
    /// Conditional integration: a step that deepens saturation is undone.
    Clamp,
    /// Back-calculation (book §6.5, immediate form): I += (u_sat − u_unsat)/k_i.
    #[default]
    BackCalculation,
}

/// Gains, derivative filter and output limits of one loop.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PidGains {
    /// Proportional gain k_p.
    pub kp: f64,
    /// Integral gain k_i (0 disables the integrator).
    pub ki: f64,
    /// Derivative gain k_d.
    pub kd: f64,
    /// Dirty-derivative time constant τ, s (> 0).
    pub tau: f64,
    /// Lower output limit.
    pub u_min: f64,
    /// Upper output limit.
    pub u_max: f64,
}

impl PidGains {
    /// Checks that the gains are finite, τ > 0 and u_min ≤ u_max.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in named_fields!(self; kp, ki, kd) {
            require_finite(name, value)?;
        }
        require_positive("tau", self.tau)?;
        if self.u_min.is_nan() || self.u_max.is_nan() || self.u_min > self.u_max {
            return Err(Error::invalid(
                "u_min",
                format!(
                    "limits must satisfy u_min <= u_max, got [{}, {}]",
                    self.u_min, self.u_max
                ),
            ));
        }
        Ok(())
    }
}

/// A discrete PID loop with memory (integrator, differentiator, last error).
#[derive(Debug, Clone, PartialEq)]
pub struct Pid {
    /// Gains and limits.
    pub gains: PidGains,
    /// Anti-windup scheme.
    pub anti_windup: AntiWindup,
    dt: f64,
    integrator: f64,
    differentiator: f64,
    error_prev: f64,
    initialized: bool,
}

impl Pid {
    /// A loop sampled every `dt` s with back-calculation anti-windup.
    pub fn new(gains: PidGains, dt: f64) -> Result<Pid> {
        gains.validate()?;
        require_positive("dt", dt)?;
        Ok(Pid {
            gains,
            anti_windup: AntiWindup::default(),
            dt,
            integrator: 0.0,
            differentiator: 0.0,
            error_prev: 0.0,
            initialized: false,
        })
    }

    /// The same loop with another anti-windup scheme.
    pub fn with_anti_windup(mut self, anti_windup: AntiWindup) -> Pid {
        self.anti_windup = anti_windup;
        self
    }

    /// Clears the memory; the next update starts fresh (no derivative kick).
    pub fn reset(&mut self) {
        self.integrator = 0.0;
        self.differentiator = 0.0;
        self.error_prev = 0.0;
        self.initialized = false;
    }

    /// The integrator state I (the integral of the error), in error units × s.
    pub fn integrator(&self) -> f64 {
        self.integrator
    }

    /// Sets the integrator, e.g. for a bumpless transfer between modes.
    pub fn set_integrator(&mut self, value: f64) {
        self.integrator = value;
    }

    /// Sample time, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// One sample with the derivative of the error taken by the dirty derivative:
    /// returns the saturated output u_ff + k_p e + k_i I + k_d D.
    /// `integrate = false` freezes the integrator for this sample.
    pub fn update(&mut self, error: f64, feedforward: f64, integrate: bool) -> f64 {
        self.step(error, None, feedforward, integrate)
    }

    /// One sample with a measured rate ẏ of the controlled output in place of the
    /// error derivative (book eq. 6.1, e.g. δa = k_p(φ_c − φ) + k_i∫ − k_d p): returns
    /// the saturated u_ff + k_p e + k_i I − k_d ẏ. No derivative kick on reference steps.
    pub fn update_with_rate(&mut self, error: f64, rate: f64, feedforward: f64, integrate: bool) -> f64 {
        self.step(error, Some(rate), feedforward, integrate)
    }

    fn step(&mut self, error: f64, rate: Option<f64>, feedforward: f64, integrate: bool) -> f64 {
        let g = self.gains;
        let ts = self.dt;
        if !self.initialized {
            // First sample: no history, so no derivative and a one-sided integrator start.
            self.error_prev = error;
            self.differentiator = 0.0;
            self.initialized = true;
        }
        let integrator_before = self.integrator;
        if integrate && g.ki != 0.0 {
            self.integrator += 0.5 * ts * (error + self.error_prev);
        }
        self.differentiator = (2.0 * g.tau - ts) / (2.0 * g.tau + ts) * self.differentiator
            + 2.0 / (2.0 * g.tau + ts) * (error - self.error_prev);
        self.error_prev = error;
        let derivative = match rate {
            Some(r) => -g.kd * r,
            None => g.kd * self.differentiator,
        };
        let unsat = feedforward + g.kp * error + g.ki * self.integrator + derivative;
        let sat = unsat.clamp(g.u_min, g.u_max);
        if g.ki != 0.0 && integrate {
            match self.anti_windup {
                AntiWindup::None => {}
                AntiWindup::BackCalculation => self.integrator += (sat - unsat) / g.ki,
                AntiWindup::Clamp => {
                    // Undo the step when it drove the output further past the limit.
                    let step = self.integrator - integrator_before;
                    if sat != unsat && (step * g.ki) * (unsat - sat) > 0.0 {
                        self.integrator = integrator_before;
                    }
                }
            }
        }
        sat
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn gains(kp: f64, ki: f64, kd: f64) -> PidGains {
        PidGains {
            kp,
            ki,
            kd,
            tau: 0.05,
            u_min: -1e9,
            u_max: 1e9,
        }
    }

    #[test]
    fn tustin_integrator_of_a_constant_is_exact() {
        let mut pid = Pid::new(gains(0.0, 1.0, 0.0), 0.01).unwrap();
        let mut u = 0.0;
        for _ in 0..1000 {
            u = pid.update(2.0, 0.0, true);
        }
        // ∫0^10 2 dt = 20; the first sample starts the trapezoid with e_prev = e.
        assert_relative_eq!(u, 20.0, epsilon = 1e-9);
        assert_relative_eq!(pid.integrator(), 20.0, epsilon = 1e-9);
    }

    #[test]
    fn tustin_integrator_of_a_ramp_is_the_trapezoid_rule() {
        let dt = 0.1;
        let mut pid = Pid::new(gains(0.0, 1.0, 0.0), dt).unwrap();
        let mut u = 0.0;
        for k in 0..=100 {
            u = pid.update(k as f64 * dt, 0.0, true);
        }
        // Trapezoids integrate a ramp exactly: ∫0^10 t dt = 50.
        assert_relative_eq!(u, 50.0, epsilon = 1e-9);
    }

    #[test]
    fn dirty_derivative_of_a_ramp_converges_to_its_slope() {
        let dt = 0.01;
        let mut pid = Pid::new(gains(0.0, 0.0, 1.0), dt).unwrap();
        let slope = 3.0;
        let mut u = 0.0;
        let mut history = Vec::new();
        for k in 0..300 {
            u = pid.update(slope * k as f64 * dt, 0.0, true);
            history.push(u);
        }
        // After 3 s = 60 τ the filter has converged to the slope.
        assert_relative_eq!(u, slope, epsilon = 1e-9);
        // At t = τ the first-order filter reaches about 1 − e⁻¹ of the slope.
        let at_tau = history[5];
        assert!((at_tau / slope - (1.0 - (-1.0f64).exp())).abs() < 0.05, "{at_tau}");
    }

    #[test]
    fn measured_rate_replaces_the_derivative() {
        let mut pid = Pid::new(gains(2.0, 0.0, 0.5), 0.01).unwrap();
        assert_relative_eq!(pid.update_with_rate(1.0, 4.0, 0.3, true), 0.3 + 2.0 - 2.0);
    }

    #[test]
    fn output_saturates_and_back_calculation_limits_the_integrator() {
        let g = PidGains {
            kp: 1.0,
            ki: 2.0,
            kd: 0.0,
            tau: 0.05,
            u_min: -1.0,
            u_max: 1.0,
        };
        let dt = 0.01;
        let mut plain = Pid::new(g, dt).unwrap().with_anti_windup(AntiWindup::None);
        let mut back = Pid::new(g, dt).unwrap();
        let mut clamp = Pid::new(g, dt).unwrap().with_anti_windup(AntiWindup::Clamp);
        for _ in 0..1000 {
            for pid in [&mut plain, &mut back, &mut clamp] {
                let u = pid.update(5.0, 0.0, true);
                assert_eq!(u, 1.0);
            }
        }
        // Without protection: I = 5 · 10 s = 50. With back-calculation the unsaturated
        // output sits at the limit: k_p e + k_i I = 1 ⇒ I = (1 − 5)/2 = −2.
        assert_relative_eq!(plain.integrator(), 50.0, epsilon = 1e-9);
        assert_relative_eq!(back.integrator(), -2.0, epsilon = 1e-9);
        assert!(clamp.integrator().abs() < 1e-12);
        // When the error reverses, the protected loops leave saturation at once, the plain
        // one stays stuck at the upper limit for a long time.
        assert!(back.update(-0.5, 0.0, true) < 1.0);
        assert!(clamp.update(-0.5, 0.0, true) < 1.0);
        assert_eq!(plain.update(-0.5, 0.0, true), 1.0);
    }

    #[test]
    fn frozen_integrator_does_not_move_and_reset_clears() {
        let mut pid = Pid::new(gains(0.0, 1.0, 0.0), 0.01).unwrap();
        for _ in 0..10 {
            pid.update(1.0, 0.0, true);
        }
        let i = pid.integrator();
        for _ in 0..10 {
            pid.update(5.0, 0.0, false);
        }
        assert_eq!(pid.integrator(), i);
        pid.reset();
        assert_eq!(pid.integrator(), 0.0);
    }

    #[test]
    fn bad_gains_are_rejected() {
        assert!(Pid::new(
            PidGains {
                tau: 0.0,
                ..gains(1.0, 0.0, 0.0)
            },
            0.01
        )
        .is_err());
        assert!(Pid::new(
            PidGains {
                u_min: 1.0,
                u_max: -1.0,
                ..gains(1.0, 0.0, 0.0)
            },
            0.01
        )
        .is_err());
        assert!(Pid::new(gains(f64::NAN, 0.0, 0.0), 0.01).is_err());
        assert!(Pid::new(gains(1.0, 0.0, 0.0), 0.0).is_err());
    }
}
