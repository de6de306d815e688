//! Servo and motor dynamics between a command and the surfaces the air sees.
//!
//! Each physical elevon is a second-order servo with a rate limit and a position limit; the
//! throttle is a first-order lag (the motor and propeller spinning up):
//!
//! ```text
//! δ̈ = ω0² (δ_c − δ) − 2 ζ ω0 δ̇,   |δ̇| ≤ δ̇_max,   |δ| ≤ δ_max
//! τ_t ṫ = t_c − t
//! ```
//!
//! Defaults ([`ActuatorConfig::pyfly`]) are PyFly's Skywalker X8 elevons (ω0 = 100 rad/s,
//! ζ = 1.71: poles at −32 and −310 rad/s, a dominant lag of about 31 ms; 200 °/s) and its
//! throttle lag (τ = 0.2 s); `docs/plant.md` gives the sources. The position limit is the
//! airframe's `elevon_limit`, and the limits act on each physical elevon after mixing, as
//! the hardware's do.
//!
//! The limits are part of the vector field: a surface at its position limit does not move
//! further out, and its rate does not grow past the rate limit; after every sub-step the
//! state is clamped onto the limits, so a saturated surface sits exactly on them.
//!
//! **Integration.** The servos do not feel the airframe (no hinge moments), so they are
//! advanced on their own inside each airframe RK4 step ([`Actuators::advance`]), and the
//! airframe's RK4 stages see the surfaces where they are at the stage times t, t + h/2 and
//! t + h: the surfaces move within a step, as they would on the aircraft. Away from the
//! limits the servo and the motor are linear, and each half step is their exact transition
//! (x − x_c)⁺ = e^{A h/2} (x − x_c), checked at the quarter and the half step; where a limit
//! would be touched the half step is integrated with the limits in the vector field, by RK4
//! sub-steps of at most [`MAX_SUBSTEP`] (the fast servo pole, −310 rad/s, is outside RK4's
//! stability region at the task's 10 ms step).

use nalgebra::{Matrix2, Vector2};

use crate::dynamics::integrate::rk4_step;
use crate::error::{require_positive, Error, Result};
use crate::named_vector;
use crate::names::settings;

/// The longest actuator RK4 sub-step near the limits, s: |λ h| ≤ 0.78 for the default
/// servo's fast pole, inside RK4's stability region (2.78).
pub const MAX_SUBSTEP: f64 = 0.0025;

/// Servo and motor parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ActuatorConfig {
    /// Servo natural frequency ω0, rad/s.
    pub natural_frequency: f64,
    /// Servo damping ratio ζ.
    pub damping: f64,
    /// Servo rate limit δ̇_max, rad/s.
    pub rate_limit: f64,
    /// Throttle time constant τ_t, s.
    pub throttle_time_constant: f64,
}

settings!(
    /// The field names, in [`ActuatorConfig::values`] order.
    ActuatorConfig, "actuators", "field": natural_frequency, damping, rate_limit, throttle_time_constant
);

impl ActuatorConfig {
    /// PyFly's X8 servos and motor: ω0 = 100 rad/s, ζ = 1.71, 3.49 rad/s (200 °/s), τ_t = 0.2 s.
    pub fn pyfly() -> ActuatorConfig {
        ActuatorConfig {
            natural_frequency: 100.0,
            damping: 1.71,
            rate_limit: 200f64.to_radians(),
            throttle_time_constant: 0.2,
        }
    }

    /// Every field finite and positive; errors name `actuators.<field>`.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in self.values() {
            require_positive(&format!("actuators.{name}"), value)?;
        }
        if self.natural_frequency > 1000.0 {
            return Err(Error::invalid(
                "actuators.natural_frequency",
                format!(
                    "at most 1000 rad/s (a servo, not an ideal surface), got {}",
                    self.natural_frequency
                ),
            ));
        }
        Ok(())
    }
}

impl Default for ActuatorConfig {
    fn default() -> Self {
        ActuatorConfig::pyfly()
    }
}

/// The surfaces' and motor's state: physical elevon angles (rad) and rates (rad/s), and the
/// throttle the motor delivers (0…1).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorState {
    /// Right elevon δer, rad.
    pub right: f64,
    /// Right elevon rate, rad/s.
    pub right_rate: f64,
    /// Left elevon δel, rad.
    pub left: f64,
    /// Left elevon rate, rad/s.
    pub left_rate: f64,
    /// Delivered throttle, 0…1.
    pub throttle: f64,
}
named_vector!(ActuatorState {
    right,
    right_rate,
    left,
    left_rate,
    throttle
});

/// The commands of the physical channels: (right elevon rad, left elevon rad, throttle 0…1).
pub type Channels = [f64; 3];

/// The exact linear transitions over a quarter and a half of a step of length `dt`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Transition {
    dt: f64,
    quarter: Matrix2<f64>,
    half: Matrix2<f64>,
    throttle_half: f64,
}

/// The servos and the motor of one aircraft.
#[derive(Debug, Clone, PartialEq)]
pub struct Actuators {
    config: ActuatorConfig,
    position_limit: f64,
    state: ActuatorState,
    transition: Option<Transition>,
}

impl Actuators {
    /// Actuators with `config`, each elevon limited to ±`position_limit` rad, at rest at zero.
    pub fn new(config: ActuatorConfig, position_limit: f64) -> Result<Actuators> {
        config.validate()?;
        require_positive("airframe.elevon_limit", position_limit)?;
        Ok(Actuators {
            config,
            position_limit,
            state: ActuatorState::default(),
            transition: None,
        })
    }

    /// The parameters.
    pub fn config(&self) -> &ActuatorConfig {
        &self.config
    }

    /// The current state.
    pub fn state(&self) -> &ActuatorState {
        &self.state
    }

    /// Puts back a state taken from [`Actuators::state`] (the simulator's undo of a step
    /// that diverged).
    pub(crate) fn restore(&mut self, state: ActuatorState) {
        self.state = state;
    }

    /// The delivered channels (right, left, throttle) of the current state.
    pub fn channels(&self) -> Channels {
        [self.state.right, self.state.left, self.state.throttle]
    }

    /// Puts the surfaces and the motor at rest at `channels` (clamped onto the limits).
    pub fn settle(&mut self, channels: &Channels) {
        let lim = self.position_limit;
        self.state = ActuatorState {
            right: channels[0].clamp(-lim, lim),
            right_rate: 0.0,
            left: channels[1].clamp(-lim, lim),
            left_rate: 0.0,
            throttle: channels[2].clamp(0.0, 1.0),
        };
    }

    /// Advances the state over `dt` s toward `command` (held), and returns the delivered
    /// channels at t + dt/2 and at t + dt (the airframe RK4's stage times).
    pub fn advance(&mut self, command: &Channels, dt: f64) -> (Channels, Channels) {
        let transition = match self.transition {
            Some(t) if t.dt == dt => t,
            _ => {
                let t = self.transition_for(dt);
                self.transition = Some(t);
                t
            }
        };
        self.half_step(command, &transition);
        let middle = self.channels();
        self.half_step(command, &transition);
        (middle, self.channels())
    }

    fn transition_for(&self, dt: f64) -> Transition {
        let (w, z) = (self.config.natural_frequency, self.config.damping);
        let a = Matrix2::new(0.0, 1.0, -w * w, -2.0 * z * w);
        Transition {
            dt,
            quarter: (a * (0.25 * dt)).exp(),
            half: (a * (0.5 * dt)).exp(),
            throttle_half: (-0.5 * dt / self.config.throttle_time_constant).exp(),
        }
    }

    /// Half a step: the exact linear transition where no limit is touched, otherwise RK4
    /// sub-steps with the limits.
    fn half_step(&mut self, command: &Channels, t: &Transition) {
        match self.linear_half_step(command, t) {
            Some(next) => self.state = next,
            None => self.limited(command, 0.5 * t.dt),
        }
    }

    /// `duration` s with the limits in the vector field: RK4 sub-steps of at most
    /// [`MAX_SUBSTEP`], each clamped onto the limits.
    fn limited(&mut self, command: &Channels, duration: f64) {
        let n = ((duration / MAX_SUBSTEP) - 1e-9).ceil().max(1.0) as usize;
        let h = duration / n as f64;
        for _ in 0..n {
            let next = rk4_step(&self.state, h, |x| self.derivative(x, command));
            self.state = self.onto_limits(&next);
        }
    }

    /// The exact half step of the linear servos and motor, or `None` where a surface would
    /// reach its stop or its rate limit (at the start, the quarter or the half step).
    fn linear_half_step(&self, command: &Channels, t: &Transition) -> Option<ActuatorState> {
        let (lim, rate_lim) = (self.position_limit, self.config.rate_limit);
        let servo = |position: f64, rate: f64, c: f64| -> Option<(f64, f64)> {
            let e = Vector2::new(position - c, rate);
            let (q, h) = (t.quarter * e, t.half * e);
            let inside = |p: f64, r: f64| p.abs() < lim && r.abs() < rate_lim;
            (inside(position, rate) && inside(c + q.x, q.y) && inside(c + h.x, h.y)).then_some((c + h.x, h.y))
        };
        let (right, right_rate) = servo(self.state.right, self.state.right_rate, command[0])?;
        let (left, left_rate) = servo(self.state.left, self.state.left_rate, command[1])?;
        let throttle_command = command[2].clamp(0.0, 1.0);
        Some(ActuatorState {
            right,
            right_rate,
            left,
            left_rate,
            throttle: throttle_command + (self.state.throttle - throttle_command) * t.throttle_half,
        })
    }

    /// The vector field with the limits in it.
    pub fn derivative(&self, x: &ActuatorState, command: &Channels) -> ActuatorState {
        let (right, right_rate) = self.servo(x.right, x.right_rate, command[0]);
        let (left, left_rate) = self.servo(x.left, x.left_rate, command[1]);
        ActuatorState {
            right,
            right_rate,
            left,
            left_rate,
            throttle: (command[2].clamp(0.0, 1.0) - x.throttle) / self.config.throttle_time_constant,
        }
    }

    /// (δ̇, δ̈) of one servo: a surface at a limit stops there, its rate stops growing at the
    /// rate limit.
    fn servo(&self, position: f64, rate: f64, command: f64) -> (f64, f64) {
        let (w, z) = (self.config.natural_frequency, self.config.damping);
        let (lim, rate_lim) = (self.position_limit, self.config.rate_limit);
        let moving = rate.clamp(-rate_lim, rate_lim);
        let velocity = if (position >= lim && moving > 0.0) || (position <= -lim && moving < 0.0) {
            0.0
        } else {
            moving
        };
        let acceleration = w * w * (command - position) - 2.0 * z * w * rate;
        let acceleration = if (rate >= rate_lim && acceleration > 0.0) || (rate <= -rate_lim && acceleration < 0.0) {
            0.0
        } else {
            acceleration
        };
        (velocity, acceleration)
    }

    /// The state clamped onto the limits (a surface on its stop has no outward rate).
    fn onto_limits(&self, x: &ActuatorState) -> ActuatorState {
        let lim = self.position_limit;
        let rate_lim = self.config.rate_limit;
        let one = |position: f64, rate: f64| {
            let p = position.clamp(-lim, lim);
            let mut r = rate.clamp(-rate_lim, rate_lim);
            if (p >= lim && r > 0.0) || (p <= -lim && r < 0.0) {
                r = 0.0;
            }
            (p, r)
        };
        let (right, right_rate) = one(x.right, x.right_rate);
        let (left, left_rate) = one(x.left, x.left_rate);
        ActuatorState {
            right,
            right_rate,
            left,
            left_rate,
            throttle: x.throttle.clamp(0.0, 1.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const LIMIT: f64 = 0.4363; // 25 deg, the Zagi's

    fn servo() -> Actuators {
        Actuators::new(ActuatorConfig::pyfly(), LIMIT).unwrap()
    }

    /// The analytic unit-step response of the overdamped servo from rest: poles
    /// λ1,2 = −ω0 (ζ ∓ √(ζ² − 1)), δ(t) = 1 − (λ2 e^{λ1 t} − λ1 e^{λ2 t}) / (λ2 − λ1).
    fn step_response(t: f64) -> (f64, f64) {
        let (w, z) = (100.0, 1.71f64);
        let root = (z * z - 1.0).sqrt();
        let (l1, l2) = (-w * (z - root), -w * (z + root));
        let pos = 1.0 - (l2 * (l1 * t).exp() - l1 * (l2 * t).exp()) / (l2 - l1);
        let rate = -(l2 * l1 * (l1 * t).exp() - l1 * l2 * (l2 * t).exp()) / (l2 - l1);
        (pos, rate)
    }

    #[test]
    fn small_step_follows_the_analytic_second_order_response() {
        // 0.01 rad: peak rate about 0.25 rad/s, far below the rate limit.
        let mut a = servo();
        let amplitude = 0.01;
        let mut t = 0.0;
        let dt = 0.01;
        for _ in 0..30 {
            let (middle, end) = a.advance(&[amplitude, -amplitude, 0.0], dt);
            let (p_mid, _) = step_response(t + 0.5 * dt);
            t += dt;
            let (p, r) = step_response(t);
            // Away from the limits each half step is the exact transition.
            assert_relative_eq!(middle[0], amplitude * p_mid, epsilon = 1e-9 * amplitude);
            assert_relative_eq!(end[0], amplitude * p, epsilon = 1e-9 * amplitude);
            assert_relative_eq!(end[1], -amplitude * p, epsilon = 1e-9 * amplitude);
            assert_relative_eq!(a.state().right_rate, amplitude * r, epsilon = 1e-9 * 25.0 * amplitude);
        }
        // The dominant lag: 63 % of the step after about 1/32 s plus the fast pole's delay.
        let (p, _) = step_response(0.035);
        assert!((0.55..0.70).contains(&p), "{p}");
    }

    #[test]
    fn large_step_rides_the_rate_limit_exactly_then_stops_on_the_position_limit() {
        let mut a = servo();
        let rate_limit = ActuatorConfig::pyfly().rate_limit;
        let mut peak: f64 = 0.0;
        let mut on_limit_steps = 0;
        let (mut previous, mut previous_rate) = (0.0, 0.0);
        for _ in 0..50 {
            a.advance(&[1.0, 0.0, 1.0], 0.01); // commanded past the 25 deg stop
            peak = peak.max(a.state().right_rate);
            if a.state().right_rate == rate_limit && previous_rate == rate_limit {
                on_limit_steps += 1;
                // Riding the limit over a whole step, the surface moves exactly rate × time.
                assert_relative_eq!(a.state().right - previous, rate_limit * 0.01, epsilon = 1e-12);
            }
            previous = a.state().right;
            previous_rate = a.state().right_rate;
        }
        assert_eq!(peak, rate_limit, "the rate reaches its limit and never exceeds it");
        // 0.436 rad at 3.49 rad/s: about 12 whole steps on the limit.
        assert!(on_limit_steps >= 8, "{on_limit_steps} steps on the rate limit");
        assert_eq!(a.state().right, LIMIT, "the surface ends on its stop");
        assert_eq!(a.state().left, 0.0);
    }

    /// A step that meets the rate limit is integrated with the limit in the vector field;
    /// the RK4 sub-steps then follow the linear servo wherever the limit is not reached: a
    /// step just below the limit agrees with the exact response to 0.1 %.
    #[test]
    fn the_limited_integration_agrees_with_the_exact_one_below_the_limits() {
        let config = ActuatorConfig {
            rate_limit: 100.0,
            ..ActuatorConfig::pyfly()
        };
        let mut a = Actuators::new(config, LIMIT).unwrap();
        let mut t = 0.0;
        for _ in 0..10 {
            // Forced through the limited path, which `half_step` takes near a limit.
            a.limited(&[0.2, 0.0, 0.0], 0.01);
            t += 0.01;
            let (p, _) = step_response(t);
            assert_relative_eq!(a.state().right, 0.2 * p, epsilon = 1e-3 * 0.2);
        }
    }

    /// A ramp command (held over each 10 ms step) is followed with the second-order
    /// system's velocity lag 2ζ/ω0 = 34.2 ms plus the hold's half step; a ramp faster than
    /// the rate limit is followed at exactly the limit.
    #[test]
    fn ramps_lag_by_two_zeta_over_omega_and_fast_ramps_ride_the_rate_limit() {
        let dt = 0.01;
        let lag = 2.0 * 1.71 / 100.0 + 0.5 * dt;
        let mut a = servo();
        let slope = 0.5; // rad/s, well below 3.49
        let mut before = 0.0;
        for k in 0..40 {
            before = a.state().right;
            a.advance(&[slope * k as f64 * dt, 0.0, 0.0], dt);
        }
        // The command of the last step was issued at t = 0.39 s; the surface is at 0.40 s.
        let t = 40.0 * dt;
        assert_relative_eq!(a.state().right, slope * (t - lag), epsilon = 2e-4);
        // Over a step the surface moves as fast as the ramp.
        assert_relative_eq!((a.state().right - before) / dt, slope, epsilon = 1e-3);
        let mut fast = servo();
        let slope = 10.0; // rad/s, past the limit
        for k in 0..4 {
            fast.advance(&[slope * k as f64 * dt, 0.0, 0.0], dt);
        }
        assert_eq!(fast.state().right_rate, ActuatorConfig::pyfly().rate_limit);
    }

    #[test]
    fn a_surface_on_its_stop_stays_there_under_an_outward_command() {
        let mut a = servo();
        a.settle(&[LIMIT, -LIMIT, 0.5]);
        for _ in 0..10 {
            a.advance(&[2.0, -2.0, 0.5], 0.01);
            assert_eq!(a.state().right, LIMIT);
            assert_eq!(a.state().left, -LIMIT);
            assert_eq!(a.state().right_rate, 0.0);
        }
    }

    #[test]
    fn throttle_is_a_first_order_lag() {
        let mut a = servo();
        for k in 1..=40 {
            a.advance(&[0.0, 0.0, 1.0], 0.01);
            let exact = 1.0 - (-(k as f64) * 0.01 / 0.2).exp();
            assert_relative_eq!(a.state().throttle, exact, epsilon = 1e-9);
        }
    }

    #[test]
    fn settle_is_rest_and_holds_without_drift() {
        let mut a = servo();
        a.settle(&[0.1, -0.05, 0.7]);
        for _ in 0..20 {
            let (middle, end) = a.advance(&[0.1, -0.05, 0.7], 0.01);
            assert_eq!(middle, [0.1, -0.05, 0.7]);
            assert_eq!(end, [0.1, -0.05, 0.7]);
        }
    }

    #[test]
    fn bad_parameters_name_the_field() {
        type Change = fn(&mut ActuatorConfig);
        let cases: [(&str, Change); 5] = [
            ("actuators.natural_frequency", |c| c.natural_frequency = 0.0),
            ("actuators.damping", |c| c.damping = f64::NAN),
            ("actuators.rate_limit", |c| c.rate_limit = -1.0),
            ("actuators.throttle_time_constant", |c| c.throttle_time_constant = 0.0),
            ("actuators.natural_frequency", |c| c.natural_frequency = 5000.0),
        ];
        for (field, change) in cases {
            let mut config = ActuatorConfig::pyfly();
            change(&mut config);
            match Actuators::new(config, LIMIT) {
                Err(Error::InvalidInput { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: {other:?}"),
            }
        }
    }
}
