//! The TECS autopilot: Lambregts' total energy control on the longitudinal axis, as
//! ArduPlane (`AP_TECS`) and PX4 (`tecs.cpp`) fly it, with L1 lateral guidance
//! ([`crate::control::l1`]).
//!
//! **Lateral.** L1 with its bank tracker, where its path loop is damped on the airframe's
//! linear model ([`L1Lateral::is_damped`]). Where it is not (the Zagi, whose course and
//! roll responses to aileron have right-half-plane zeros), TECS flies the lateral LQR path
//! law instead, as the PID autopilot does for the same reason
//! ([`PidAutopilot`](crate::control::pid_autopilot::PidAutopilot)); [`TecsAutopilot::l1`]
//! keeps the L1 design either way.
//!
//! ## Energy laws
//! Specific energies in metres (energy per unit weight): the total E = h + V²/(2g) and the
//! balance B = w_P h − w_K V²/(2g), with ArduPlane's speed weight w_K (`TECS_SPDWEIGHT`,
//! 1 by default; w_P = 2 − w_K, each at most 1). Divided by the airspeed their rates are
//! angles: the total rate Ė/V = ḣ/V + V̇/g ≈ γ + V̇/g, which only thrust changes, and the
//! distribution Ḃ/V = w_P ḣ/V − w_K V̇/g, which pitch trades at constant total energy.
//! On a landing the speed weight falls with height to 0 at the ground (ArduPlane's
//! `TECS_LAND_SPDWGT = −1`, [`TecsDesign::speed_weight_height`]): high on the approach
//! the errors share the pitch; low down, with the throttle at idle on a slippery wing,
//! pitch holds the path and the excess energy stays in the speed rather than the height.
//! The height and speed errors h̃ = h_c − h, Ṽ = V_c − V close with one time constant τ
//! (ArduPlane's `TECS_TIME_CONST`) into rate demands,
//!
//! ```text
//! ḣ_d = ḣ_c + h̃/τ,   V̇_d = Ṽ/τ,   Ė_d = sat(ḣ_d/V + V̇_d/g),   Ḃ_d = w_P ḣ_d/V − w_K V̇_d/g,
//! ```
//!
//! and each rate error (ε_E = Ė_d − Ė/V, ε_B = Ḃ_d − Ḃ/V) goes through a PI law onto the
//! inverse of its channel's model:
//!
//! ```text
//! σ   = σ* + (Ė_d − sin γ*)/b_E + (ε_E + ∫ε_E/τ)/b_E                      (throttle)
//! θ_c = α_ff(V_c) + asin((Ḃ_d + w_K Ė_d)/(w_P + w_K)) + (ε_B + ∫ε_B/τ)/b_B  (pitch)
//! δe  = δe_ff(V_c) + k_pθ (θ_c − θ) − k_dθ q
//! ```
//!
//! The feed-forward terms are the point mass's: thrust changes the total rate by
//! b_E = (∂T/∂σ)/(m g) per unit σ (σ = δt² for the book's propeller,
//! [`TrimSchedule::thrust_per_sigma`]), and at constant total energy (V̇/g = Ė/V − γ) the
//! flight path that gives Ḃ_d has sin γ = (Ḃ_d + w_K Ė_d)/(w_P + w_K), flown at the trim
//! schedule's angle of attack α_ff and elevator δe_ff of the commanded speed V_c (not of
//! the measured one, which a gust moves: at a gust's 8 m/s the X8's schedule asks for an
//! α past the stall). A pitch command moves the balance rate by
//! b_B = (w_P + w_K) K_θDC per radian, the pitch loop's DC gain times the exchange. Each PI
//! takes out half a rate error at once (unit loop gain) and the rest with τ. At the trim
//! with no error every term but the trim vanishes: σ = σ*, θ_c = α* + γ* = θ*, δe = δe*.
//!
//! **Gains from the airframe.** The pitch loop is the PID autopilot's (the book's k_pθ,
//! k_dθ from a_θ2, a_θ3 and the elevator authority; ω_nθ, K_θDC). The energy loops replace
//! its altitude loop at the altitude loop's bandwidth: τ = W_h/ω_nθ with the separation
//! W_h that the PID design uses on the plant (the book's 5–15, chosen for the actuators by
//! [`PidDesign::for_actuators`]). The total-rate limits are the thrust's at the trim drag
//! (ArduPlane's `TECS_CLMB_MAX` and `TECS_SINK_MIN`): Ė ∈ [sin γ* − b_E σ*, sin γ* + b_E (1 − σ*)].
//! The pitch limits are the commands' (the task's, below the stall angle).
//!
//! **Measurements.** V̇ is the inertial acceleration along the air velocity, the ground
//! velocity differenced over one sample (ArduPlane takes it from the accelerometers), low-
//! passed with ArduPlane's 0.5 s energy-rate filter (`AP_TECS`, `filt_coef = 2 DT`). The
//! gust additive ΔV_g ([`TecsDesign::gust_additive`]) is added to every airspeed command.
//!
//! **Near the ground.** The descent a height error adds to the commanded one is at most
//! h/τ: the law never asks to reach the ground sooner than its own time constant. In the
//! flare ([`FlightMode::Flare`]) pitch controls height only (w_K = 0, ArduPlane's landing
//! speed weight at the land point) and follows the sink-rate demand the guidance gives
//! (the task's policy flies the flare on a sink-rate demand from the observed height,
//! `guidance::sink_flare`); the throttle is cut or holds the touchdown speed,
//! as the commands say. Integrators are kept in output units (radians of pitch, thrust
//! fraction) so that a change of weights is bumpless, and they stop while their output is
//! saturated the way they push.

use nalgebra::DMatrix;

use crate::analysis::linearize::Linearization;
use crate::analysis::trim::TrimTarget;
use crate::control::actuated::{closed_loop_through, InputDynamics};
use crate::control::autopilot::{design_accessors, Autopilot};
use crate::control::commands::{Commands, FlightMode};
use crate::control::design::{eigenvalues, longitudinal_tracking, operating_point, require_stable, ClosedLoops};
use crate::control::l1::L1Lateral;
use crate::control::lqr_autopilot::{LateralLqr, LqrDesign};
use crate::control::pid_autopilot::{Eigenvalues, PidDesign, PidGainSet};
use crate::control::schedule::{SurfaceLimits, TrimSchedule};
use crate::control::Flight;
use crate::dynamics::actuators::ActuatorConfig;
use crate::dynamics::models::six_dof::{rotation_from_euler, Controls, SixDof};
use crate::error::{require, require_finite, require_positive, Error, Result};

/// ArduPlane's `TECS_SPDWEIGHT` default: speed and height weighted alike.
pub const SPEED_WEIGHT: f64 = 1.0;

/// ArduPlane's first-order filter on the energy-rate error (`AP_TECS`: `filt_coef = 2 DT`,
/// a 0.5 s time constant), s.
pub const RATE_FILTER: f64 = 0.5;

/// Design choices of the TECS autopilot; the gains follow from the airframe (module docs).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TecsDesign {
    /// Speed weight w_K on the approach, 0 … 2 ([`SPEED_WEIGHT`]).
    pub speed_weight: f64,
    /// Time constant of the filter on the measured speed rate, s ([`RATE_FILTER`]).
    pub rate_filter: f64,
    /// Gust additive ΔV_g on every airspeed command, m/s (≥ 0).
    pub gust_additive: f64,
    /// The height h_w above which the speed weight is `speed_weight`, m; below it the
    /// weight falls linearly with height to 0 on the ground, ArduPlane's landing speed
    /// weight `TECS_LAND_SPDWGT = −1` (its default: from the speed weight at the approach's
    /// start to 0 at the land point). Infinite: the weight stays `speed_weight`.
    pub speed_weight_height: f64,
}

impl Default for TecsDesign {
    /// ArduPlane's speed weight and rate filter, no gust additive, a constant speed weight.
    fn default() -> Self {
        TecsDesign {
            speed_weight: SPEED_WEIGHT,
            rate_filter: RATE_FILTER,
            gust_additive: 0.0,
            speed_weight_height: f64::INFINITY,
        }
    }
}

impl TecsDesign {
    /// Checks the fields, naming the bad one.
    pub fn validate(&self) -> Result<()> {
        require_finite("tecs.speed_weight", self.speed_weight)?;
        require((0.0..=2.0).contains(&self.speed_weight), "tecs.speed_weight", || {
            format!("must lie in [0, 2], got {}", self.speed_weight)
        })?;
        require_positive("tecs.rate_filter", self.rate_filter)?;
        let height = self.speed_weight_height;
        require(!height.is_nan() && height > 0.0, "tecs.speed_weight_height", || {
            format!("must be positive (infinite: a constant weight), got {height}")
        })?;
        require_finite("tecs.gust_additive", self.gust_additive)?;
        require(self.gust_additive >= 0.0, "tecs.gust_additive", || {
            format!("must not be negative, got {}", self.gust_additive)
        })?;
        Ok(())
    }
}

/// The TECS gains derived from the airframe at one operating point (module docs).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TecsGains {
    /// Time constant τ = W_h/ω_nθ of the height and speed errors and of the integrators, s.
    pub time_constant: f64,
    /// b_E = (∂T/∂σ)/(m g): total rate per unit thrust fraction.
    pub energy_per_sigma: f64,
    /// K_θDC of the pitch loop (b_B = (w_P + w_K) K_θDC).
    pub k_theta_dc: f64,
    /// Pitch-loop gain k_pθ (rad of elevator per rad).
    pub pitch_kp: f64,
    /// Pitch-rate gain k_dθ (rad of elevator per rad/s).
    pub pitch_kd: f64,
    /// Least total rate Ė/V (throttle idle at the trim drag), rad.
    pub energy_rate_min: f64,
    /// Largest total rate Ė/V (full throttle at the trim drag), rad.
    pub energy_rate_max: f64,
}

impl TecsGains {
    /// The gains on the linearization `lin` with the PID pitch loop `pid` (designed with
    /// `design`).
    pub fn design(lin: &Linearization, pid: &PidGainSet, design: &PidDesign) -> Result<TecsGains> {
        let schedule = TrimSchedule::new(&lin.airframe, &lin.trim);
        let energy_per_sigma = schedule.thrust_per_sigma / lin.airframe.gravity;
        require_positive("thrust_per_sigma", energy_per_sigma)?;
        let sin_gamma = lin.trim.target.gamma.sin();
        let gains = TecsGains {
            time_constant: design.w_h / pid.omega_theta,
            energy_per_sigma,
            k_theta_dc: pid.k_theta_dc,
            pitch_kp: pid.pitch.kp,
            pitch_kd: pid.pitch.kd,
            energy_rate_min: sin_gamma - energy_per_sigma * schedule.sigma,
            energy_rate_max: sin_gamma + energy_per_sigma * (1.0 - schedule.sigma),
        };
        require_positive("tecs.time_constant", gains.time_constant)?;
        require_positive("tecs.k_theta_dc", gains.k_theta_dc)?;
        Ok(gains)
    }
}

/// The TECS autopilot with L1 lateral guidance (module docs).
#[derive(Debug, Clone)]
pub struct TecsAutopilot {
    /// Design choices.
    pub design: TecsDesign,
    /// Derived gains.
    pub gains: TecsGains,
    /// The L1 design.
    pub l1: L1Lateral,
    /// The lateral LQR path law, flown instead of L1 where L1's path loop is not damped.
    pub lqr_lateral: Option<LateralLqr>,
    schedule: TrimSchedule,
    limits: SurfaceLimits,
    closed: ClosedLoops,
    dt: f64,
    gravity: f64,
    /// Throttle integrator, thrust fraction.
    throttle_integrator: f64,
    /// Pitch integrator, rad.
    pitch_integrator: f64,
    /// Filtered speed rate, m/s².
    speed_rate: f64,
    /// Ground velocity (runway frame, z down) of the last sample.
    last_ground: Option<[f64; 3]>,
}

impl TecsAutopilot {
    /// Designs the TECS autopilot at `target` with the default design choices.
    pub fn new(model: &SixDof, target: &TrimTarget, dt: f64) -> Result<TecsAutopilot> {
        let lin = operating_point(model, target)?;
        Self::from_linearization(
            &lin,
            &PidDesign::default(),
            &LqrDesign::default(),
            TecsDesign::default(),
            dt,
        )
    }

    /// Designs from a linearization: the pitch loop and roll dynamics of `pid`'s design,
    /// the bank tracker's weights from `lqr`'s path maxima, and `design`.
    pub fn from_linearization(
        lin: &Linearization,
        pid: &PidDesign,
        lqr: &LqrDesign,
        design: TecsDesign,
        dt: f64,
    ) -> Result<TecsAutopilot> {
        require_positive("dt", dt)?;
        design.validate()?;
        if lin.trim.controls.delta_t < 0.02 {
            return Err(Error::invalid(
                "operating_point",
                "the trim throttle leaves no throttle authority",
            ));
        }
        let af = &lin.airframe;
        let pid_gains = PidGainSet::design(af, &lin.transfer_functions(), &lin.trim, pid)?;
        let gains = TecsGains::design(lin, &pid_gains, pid)?;
        let l1 = L1Lateral::design(lin, &pid_gains, pid, lqr, dt)?;
        let lqr_lateral = match l1.is_damped() {
            true => None,
            false => Some(LateralLqr::design(lin, lqr, dt)?),
        };
        let lateral = match &lqr_lateral {
            Some(law) => law.path_eigenvalues.clone(),
            None => l1.path_eigenvalues.clone(),
        };
        require_stable("TECS lateral", &lateral)?;
        let (aa, bb, k) = Self::longitudinal_loop(lin, &gains, &design);
        let longitudinal = eigenvalues(&(&aa - &bb * &k));
        require_stable("TECS longitudinal", &longitudinal)?;
        Ok(TecsAutopilot {
            design,
            gains,
            closed: ClosedLoops { lateral, longitudinal },
            l1,
            lqr_lateral,
            schedule: TrimSchedule::new(af, &lin.trim),
            limits: SurfaceLimits::new(af, pid.delta_a_max(af)),
            dt,
            gravity: af.gravity,
            throttle_integrator: 0.0,
            pitch_integrator: 0.0,
            speed_rate: 0.0,
            last_ground: None,
        })
    }

    /// The integrators (thrust fraction, pitch rad).
    pub fn integrators(&self) -> (f64, f64) {
        (self.throttle_integrator, self.pitch_integrator)
    }

    /// The energy laws on the linear model (approach weights), as (A, B, K) with u = −K x
    /// on x = (V, α, q, θ, h, V̇_f, I_σ, I_θ) and inputs (δe, σ): the speed-rate filter
    /// V̇_f' = (V̇ − V̇_f)/τ_f reads the model's V̇ row, so B has a row for it.
    fn longitudinal_loop(
        lin: &Linearization,
        g: &TecsGains,
        design: &TecsDesign,
    ) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let (a, b) = longitudinal_tracking(lin);
        let n = 8;
        let va = lin.trim.target.va;
        let grav = lin.airframe.gravity;
        let h_dot = va * lin.trim.target.gamma.sin();
        let tau = g.time_constant;
        let (w_k, w_p) = weights(design.speed_weight);
        let unit = |j: usize| {
            let mut r = DMatrix::<f64>::zeros(1, n);
            r[(0, j)] = 1.0;
            r
        };
        let (v, q, theta, h, vdot, i_sigma, i_theta) = (unit(0), unit(2), unit(3), unit(4), unit(5), unit(6), unit(7));
        let mut h_rate = DMatrix::<f64>::zeros(1, n);
        h_rate.view_mut((0, 0), (1, 5)).copy_from(&a.row(4));
        // Rates over V (ḣ/V moves with V as well), demands and errors as rows over x.
        let h_rate_over_v = &h_rate / va - &v * (h_dot / (va * va));
        let h_dem_over_v = &h * (-1.0 / (tau * va)) - &v * (h_dot / (va * va));
        let v_dem = &v * (-1.0 / tau);
        let e_dem = &h_dem_over_v + &v_dem / grav;
        let b_dem = &h_dem_over_v * w_p - &v_dem * (w_k / grav);
        let e_err = &e_dem - (&h_rate_over_v + &vdot / grav);
        let b_err = &b_dem - (&h_rate_over_v * w_p - &vdot * (w_k / grav));
        let b_e = g.energy_per_sigma;
        let b_b = (w_p + w_k) * g.k_theta_dc;
        let sigma = (&e_dem + &e_err) / b_e + &i_sigma;
        // γ_ff = asin((Ḃ_d + w_K Ė_d)/(w_P + w_K)): d asin(x)/dx = 1/cos γ* at the trim.
        let gamma_ff = (&b_dem + &e_dem * w_k) / ((w_p + w_k) * lin.trim.target.gamma.cos());
        let theta_c = gamma_ff + &b_err / b_b + &i_theta;
        let delta_e = (&theta_c - &theta) * g.pitch_kp - &q * g.pitch_kd;
        let mut aa = DMatrix::zeros(n, n);
        aa.view_mut((0, 0), (5, 5)).copy_from(&a);
        let mut bb = DMatrix::zeros(n, 2);
        bb.view_mut((0, 0), (5, 2)).copy_from(&b);
        // V̇_f' = (A₀ z + B₀ u − V̇_f)/τ_f.
        let tf = design.rate_filter;
        for j in 0..5 {
            aa[(5, j)] = a[(0, j)] / tf;
        }
        aa[(5, 5)] = -1.0 / tf;
        bb[(5, 0)] = b[(0, 0)] / tf;
        bb[(5, 1)] = b[(0, 1)] / tf;
        aa.row_mut(6).copy_from(&(&e_err / (b_e * tau)));
        aa.row_mut(7).copy_from(&(&b_err / (b_b * tau)));
        let mut k = DMatrix::zeros(2, n);
        k.row_mut(0).copy_from(&(-delta_e));
        k.row_mut(1).copy_from(&(-sigma));
        (aa, bb, k)
    }

    /// Eigenvalues of the energy laws flown through the servos and motor lag of
    /// `actuators` ([`crate::control::actuated`]).
    pub fn longitudinal_through(&self, lin: &Linearization, actuators: &ActuatorConfig) -> Eigenvalues {
        let (aa, bb, k) = Self::longitudinal_loop(lin, &self.gains, &self.design);
        let inputs = [InputDynamics::servo(actuators), InputDynamics::throttle(actuators)];
        eigenvalues(&closed_loop_through(&aa, &bb, &k, &inputs))
    }

    /// The speed rate V̇ along the air velocity from the ground velocity's change over one
    /// sample, low-passed (module docs), m/s².
    fn measure_speed_rate(&mut self, f: &Flight) -> f64 {
        let ground = [f.vx, f.vy, -f.h_dot];
        if let Some(last) = self.last_ground {
            let r = rotation_from_euler(f.phi, f.theta, f.psi);
            let (sa, ca) = f.alpha.sin_cos();
            let (sb, cb) = f.beta.sin_cos();
            let air = r * nalgebra::Vector3::new(ca * cb, sb, sa * cb);
            let rate = (0..3).map(|i| air[i] * (ground[i] - last[i])).sum::<f64>() / self.dt;
            if rate.is_finite() {
                self.speed_rate += self.dt / (self.design.rate_filter + self.dt) * (rate - self.speed_rate);
            }
        }
        self.last_ground = Some(ground);
        self.speed_rate
    }
}

/// (w_K, w_P) for speed weight `speed_weight`: w_P = 2 − w_K, each at most 1 (ArduPlane).
fn weights(speed_weight: f64) -> (f64, f64) {
    let w_k = speed_weight.clamp(0.0, 2.0);
    (w_k.min(1.0), (2.0 - w_k).min(1.0))
}

impl Autopilot for TecsAutopilot {
    fn update(&mut self, f: &Flight, c: &Commands) -> Controls {
        let delta_a = match self.lqr_lateral.as_mut() {
            Some(law) => law.update(f, c),
            None => self.l1.update(f, c),
        };
        let g = self.gains;
        let tau = g.time_constant;
        let grav = self.gravity;
        let va = f.va.max(1.0);
        let speed_rate = self.measure_speed_rate(f);
        let flare = c.mode == FlightMode::Flare;
        let h_w = self.design.speed_weight_height;
        let slide = if h_w.is_finite() {
            (f.h / h_w).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let (w_k, w_p) = weights(if flare { 0.0 } else { self.design.speed_weight * slide });
        // Demands (module docs); the descent added for a height error is at most h/τ.
        let h_dot_dem = (c.climb_rate + (c.altitude - f.h) / tau).max(c.climb_rate - f.h.max(0.0) / tau);
        let v_dot_dem = (c.airspeed + self.design.gust_additive - va) / tau;
        let e_dem = (h_dot_dem / va + v_dot_dem / grav).clamp(g.energy_rate_min, g.energy_rate_max);
        let b_dem = w_p * h_dot_dem / va - w_k * v_dot_dem / grav;
        let e_err = e_dem - (f.h_dot / va + speed_rate / grav);
        let b_err = b_dem - (w_p * f.h_dot / va - w_k * speed_rate / grav);
        // Pitch: the flight path of the demanded distribution, plus the PI on its error.
        let b_b = (w_p + w_k) * g.k_theta_dc;
        // The trim of the speed flown to, not of the measured one: a gust that slows the
        // wing for a moment must not ask for the angle of attack of that speed.
        let v_target = c.airspeed + self.design.gust_additive;
        let (alpha_ff, delta_e_ff) = self.schedule.at(v_target);
        let gamma_ff = ((b_dem + w_k * e_dem) / (w_p + w_k)).clamp(-1.0, 1.0).asin();
        let theta_raw = alpha_ff + gamma_ff + b_err / b_b + self.pitch_integrator;
        let theta_c = theta_raw.clamp(c.pitch_min, c.pitch_max.max(c.pitch_min));
        let pitch_step = self.dt * b_err / (b_b * tau);
        if theta_c == theta_raw || (theta_raw > theta_c) != (pitch_step > 0.0) {
            self.pitch_integrator += pitch_step;
        }
        let de_lim = self.limits.delta_e;
        let delta_e = (delta_e_ff + g.pitch_kp * (theta_c - f.theta) - g.pitch_kd * f.q).clamp(-de_lim, de_lim);
        // Throttle: the thrust of the demanded total rate, plus the PI on its error.
        let delta_t = if c.throttle_cut {
            0.0
        } else {
            let s = &self.schedule;
            let sigma_raw = s.sigma
                + (e_dem - s.gamma.sin()) / g.energy_per_sigma
                + e_err / g.energy_per_sigma
                + self.throttle_integrator;
            let sigma = sigma_raw.clamp(0.0, 1.0);
            let throttle_step = self.dt * e_err / (g.energy_per_sigma * tau);
            if sigma == sigma_raw || (sigma_raw > sigma) != (throttle_step > 0.0) {
                self.throttle_integrator += throttle_step;
            }
            s.throttle(sigma, va)
        };
        Controls::new(delta_e, delta_a, delta_t)
    }

    fn reset(&mut self) {
        self.l1.reset();
        if let Some(law) = self.lqr_lateral.as_mut() {
            law.reset();
        }
        self.throttle_integrator = 0.0;
        self.pitch_integrator = 0.0;
        self.speed_rate = 0.0;
        self.last_ground = None;
    }

    design_accessors!();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::design::{operating_point, trim_flight};
    use crate::dynamics::params::Airframe;
    use crate::task::approach::{derived_approach, realistic_airframe};

    /// The approach as the task's TECS policy designs for it: the airframe on the realistic
    /// plant at its derived approach, the PID design for the realistic plant's servos.
    fn approach(published: Airframe) -> (Linearization, PidDesign) {
        let (gamma, va) = derived_approach(&published).unwrap();
        let model = SixDof::new(realistic_airframe(published));
        let lin = operating_point(&model, &TrimTarget::straight(va, -gamma)).unwrap();
        let pid = PidDesign::for_actuators(&lin, &ActuatorConfig::pyfly()).unwrap();
        (lin, pid)
    }

    fn autopilot(lin: &Linearization, pid: &PidDesign, design: TecsDesign) -> TecsAutopilot {
        TecsAutopilot::from_linearization(lin, pid, &LqrDesign::default(), design, 0.02).unwrap()
    }

    fn fly(ap: &mut TecsAutopilot, f: &Flight, c: &Commands) -> Controls {
        ap.reset();
        // The first sample starts the speed-rate filter; the second sees an unchanged velocity.
        ap.update(f, c);
        ap.update(f, c)
    }

    /// On the approach trim with no error the commands are the trim's, and the
    /// integrators stay at zero.
    #[test]
    fn at_the_approach_trim_the_commands_are_the_trim() {
        for published in [Airframe::zagi(), Airframe::x8()] {
            let (lin, pid) = approach(published);
            let mut ap = autopilot(&lin, &pid, TecsDesign::default());
            let (f, c) = trim_flight(&lin);
            let u = fly(&mut ap, &f, &c);
            let trim = lin.trim.controls;
            assert!((u.delta_e - trim.delta_e).abs() < 1e-9, "{u:?} {trim:?}");
            assert!((u.delta_t - trim.delta_t).abs() < 1e-9, "{u:?} {trim:?}");
            assert!((u.delta_a - trim.delta_a).abs() < 1e-9, "{u:?} {trim:?}");
            assert_eq!(ap.integrators(), (0.0, 0.0));
        }
    }

    /// The energy laws' signs: a height or speed deficit opens the throttle; below the path
    /// the nose comes up, slow it goes down (speed bought with height); in the flare pitch
    /// holds the sink and hardly minds the speed; a cut throttle is idle; and below the path near
    /// the ground the descent asked is bounded by h/τ however far the path lies below.
    #[test]
    fn the_energy_laws_push_the_right_way() {
        let (lin, pid) = approach(Airframe::x8());
        let mut ap = autopilot(&lin, &pid, TecsDesign::default());
        let (f, c) = trim_flight(&lin);
        let trim = fly(&mut ap, &f, &c);
        let low = fly(&mut ap, &Flight { h: f.h - 2.0, ..f }, &c);
        assert!(low.delta_t > trim.delta_t, "{low:?}");
        assert!(low.delta_e < trim.delta_e, "nose up (δe < 0 pitches up): {low:?}");
        let slow = fly(
            &mut ap,
            &f,
            &Commands {
                airspeed: c.airspeed + 1.0,
                ..c
            },
        );
        assert!(slow.delta_t > trim.delta_t, "{slow:?}");
        assert!(slow.delta_e > trim.delta_e, "nose down: {slow:?}");
        let high_fast = fly(
            &mut ap,
            &Flight { h: f.h + 2.0, ..f },
            &Commands {
                airspeed: c.airspeed - 1.0,
                ..c
            },
        );
        assert!(high_fast.delta_t < trim.delta_t, "{high_fast:?}");
        let flare = Commands {
            mode: FlightMode::Flare,
            ..c
        };
        let slow_flight = Flight { va: f.va - 1.0, ..f };
        let flare_slow = fly(&mut ap, &slow_flight, &flare);
        assert!(flare_slow.delta_t > trim.delta_t, "{flare_slow:?}");
        let cruise_slow = fly(&mut ap, &slow_flight, &c);
        // In the flare only the path angle of the same sink at the lower speed moves the
        // pitch; on the approach the speed deficit itself lowers the nose.
        let (flare_pitch, cruise_pitch) = (flare_slow.delta_e - trim.delta_e, cruise_slow.delta_e - trim.delta_e);
        assert!(
            cruise_pitch > 1e-3 && flare_pitch.abs() < 0.2 * cruise_pitch,
            "{flare_pitch} {cruise_pitch}"
        );
        let cut = fly(
            &mut ap,
            &f,
            &Commands {
                throttle_cut: true,
                ..flare
            },
        );
        assert_eq!(cut.delta_t, 0.0);
        let near = Flight { h: 0.5, ..f };
        let mut below = |depth: f64| {
            fly(
                &mut ap,
                &near,
                &Commands {
                    altitude: near.h - depth,
                    ..c
                },
            )
            .delta_e
        };
        let (shallow, deep, deeper) = (below(0.1), below(2.0), below(20.0));
        assert_eq!(deep, deeper);
        assert!(shallow < deep, "{shallow} {deep}");
    }

    /// The gains come from each airframe's own models: finite and positive where they must
    /// be, τ = W_h/ω_nθ, the energy-rate limits around the trim, and different for the Zagi
    /// and the X8. The X8 flies L1; the Zagi, whose L1 loop is not damped, the LQR path law.
    /// Every loop is stable, the energy laws also through the servos and motor lag.
    #[test]
    fn the_gains_are_derived_from_each_airframe() {
        let designs: Vec<_> = [Airframe::zagi(), Airframe::x8()]
            .into_iter()
            .map(|published| {
                let (lin, pid) = approach(published);
                let ap = autopilot(&lin, &pid, TecsDesign::default());
                let g = ap.gains;
                let pid_gains = PidGainSet::design(&lin.airframe, &lin.transfer_functions(), &lin.trim, &pid).unwrap();
                assert!((g.time_constant - pid.w_h / pid_gains.omega_theta).abs() < 1e-12);
                for v in [
                    g.time_constant,
                    g.energy_per_sigma,
                    g.k_theta_dc,
                    ap.l1.period,
                    ap.l1.damping,
                ] {
                    assert!(v.is_finite() && v > 0.0, "{g:?}");
                }
                assert!(g.k_theta_dc < 1.0 && g.pitch_kp < 0.0, "{g:?}");
                let sin_gamma = lin.trim.target.gamma.sin();
                assert!(g.energy_rate_min < sin_gamma && sin_gamma < g.energy_rate_max, "{g:?}");
                let shortest = 2.0 * std::f64::consts::PI * pid.w_chi / pid_gains.omega_phi;
                assert!(ap.l1.period >= shortest && ap.l1.period <= pid.w_chi * shortest * 1.0001);
                assert!(ap.closed_loops().max_real() < 0.0);
                let through = ap.longitudinal_through(&lin, &ActuatorConfig::pyfly());
                assert!(through.iter().all(|e| e.0 < 0.0), "{through:?}");
                (lin.airframe.name.clone(), ap)
            })
            .collect();
        let (zagi, x8) = (&designs[0].1, &designs[1].1);
        assert!(
            zagi.lqr_lateral.is_some() && !zagi.l1.is_damped(),
            "{}",
            zagi.l1.path_damping
        );
        assert!(x8.lqr_lateral.is_none() && x8.l1.is_damped(), "{}", x8.l1.path_damping);
        let differ = |a: f64, b: f64| (a - b).abs() > 0.05 * a.abs().max(b.abs());
        assert!(differ(zagi.gains.time_constant, x8.gains.time_constant));
        assert!(differ(zagi.gains.energy_per_sigma, x8.gains.energy_per_sigma));
        assert!(differ(zagi.l1.period, x8.l1.period));
    }

    #[test]
    fn a_bad_design_names_its_field() {
        let (lin, pid) = approach(Airframe::zagi());
        let bad = |design: TecsDesign| match TecsAutopilot::from_linearization(
            &lin,
            &pid,
            &LqrDesign::default(),
            design,
            0.02,
        ) {
            Err(Error::InvalidInput { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        let d = TecsDesign::default();
        assert_eq!(bad(TecsDesign { speed_weight: 2.5, ..d }), "tecs.speed_weight");
        assert_eq!(
            bad(TecsDesign {
                gust_additive: -1.0,
                ..d
            }),
            "tecs.gust_additive"
        );
        assert_eq!(
            bad(TecsDesign {
                gust_additive: f64::NAN,
                ..d
            }),
            "tecs.gust_additive"
        );
        assert_eq!(bad(TecsDesign { rate_filter: 0.0, ..d }), "tecs.rate_filter");
        assert_eq!(
            bad(TecsDesign {
                speed_weight_height: 0.0,
                ..d
            }),
            "tecs.speed_weight_height"
        );
    }
}
