//! The LQR autopilots (lateral and longitudinal, integral action), designed from the
//! linear model.
//!
//! ## LQR with integral action (autopilot.md "LQR"; book §6 supplement)
//! The linear models are brought to tracking coordinates:
//! - lateral, course tracking: z = (v, p, r, φ, χ̃, ∫χ̃) with χ ≈ ψ + v/V_a* (calm-air
//!   course of the linear model), χ̃ = χ − χ_c, input δa (orbits, straight cruise);
//! - lateral, path tracking: z = (v, p, r, φ, χ̃, e_y, ∫e_y) with χ̃ = χ − χ_q from the
//!   path's course and ė_y = V_g* χ̃, used whenever guidance hands over a straight path
//!   ([`Commands::path`], the landing centreline). Regulating e_y itself lets the Riccati
//!   solution place the slow course and path dynamics together: with the vector field on
//!   top of the course law, the path loop (≈ 0.26 1/s) sat on a course loop of ≈ 0.46 1/s
//!   and captured the centreline in a lightly damped 16 s oscillation — 68–72 % of the
//!   dispersed calm-air approaches landed on the strip, against 100 % of 100 with this law;
//!   e_y is clamped to ±[`LqrDesign::path_capture`] so far from the path the law holds a
//!   bounded intercept;
//! - longitudinal z = (Ṽ_a, α̃, q, θ̃, h̃, ∫h̃, ∫Ṽ_a), with (V_a, α) from (u, w) by the linear
//!   map δV = cos α* δu + sin α* δw, δα = (−sin α* δu + cos α* δw)/V*, inputs (δe, σ).
//!
//! Q and R follow Bryson's rule ([`LqrDesign`] lists the maximum deviations), K from the
//! continuous Riccati equation ([`crate::control::lqr::lqr`]), and the law is the
//! perturbation u = u_ff − K (z − z_ref). To honour the pitch limits, the part of the
//! elevator row that acts through the altitude error is rewritten as an equivalent pitch
//! demand θ_dem = θ_ref − (K_h h̃ + K_Ih ∫h̃)/K_θ and δe = δe_ff − … − K_θ (θ − sat θ_dem),
//! which equals the LQR law while the demand is inside the limits. The lateral row's roll
//! feedback K_φ is weak and *positive* for the Zagi, so the roll limit is imposed instead by
//! a protection term: past the limit, a roll-attitude loop with the book's roll gains
//! pushes the wing back ([`LateralLqr::update`]). Integrators run only while their error is
//! small and the output is unsaturated (conditional integration). The lateral laws feed
//! back the sideslip velocity against a low-passed wind estimate
//! ([`crate::control::wind_estimate`]), not the raw air data, whose gust content drove the
//! aileron bang-bang (±14°, 0.5 Hz) in light turbulence.
//!
//! The longitudinal law's α̃ is, the same way, the angle of attack of the motion against
//! that wind, α_w = atan2(w, u) of the body velocity relative to Ŵ
//! ([`LqrDesign::alpha_against_wind`]), while Ṽ_a stays the pitot's. A vertical gust w_g
//! moves the measured α by w_g / V_a (0.06 rad RMS for light turbulence's σ_w = 0.77 m/s at
//! 12.5 m/s) though the aircraft has not moved; fed back through K_α it pitches the wing
//! into the gust and off the flare's path. On the X8 (true state, light turbulence, 4 m/s
//! crosswind, 300 episodes) the law with the measured α lands 44 %, 112 of them hard; with
//! α_w, 68 %, 55 hard (docs/gusts.md). The airspeed keeps its gust: lift answers to the air the wing is
//! in, and an airspeed against Ŵ instead landed 33 %.
//!

use nalgebra::{DMatrix, Vector3};

use crate::analysis::linearize::Linearization;
use crate::analysis::trim::TrimTarget;
use crate::control::autopilot::{design_accessors, Autopilot};
use crate::control::commands::Commands;
use crate::control::design::{
    augment, eigenvalues, lateral_tracking, longitudinal_tracking, operating_point, require_stable, ClosedLoops,
};
use crate::control::lqr::{bryson, lqr};
use crate::control::schedule::{SurfaceLimits, TrimSchedule, AILERON_AUTHORITY, ELEVATOR_AUTHORITY};
use crate::control::wind_estimate::WindEstimate;
use crate::control::Flight;
use crate::dynamics::integrate::StateVector;
use crate::dynamics::models::six_dof::{Controls, SixDof};
use crate::dynamics::params::Airframe;
use crate::error::{require_positive, Error, Result};
use crate::math::wrap_angle;

/// Values over the lateral course-tracking state z = (v, p, r, φ, χ̃, ∫χ̃): Bryson's maximum
/// deviations, or a gain row (SI units, radians).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct CourseStates {
    /// Sideslip velocity v, m/s.
    pub v: f64,
    /// Roll rate p, rad/s.
    pub p: f64,
    /// Yaw rate r, rad/s.
    pub r: f64,
    /// Roll φ, rad.
    pub phi: f64,
    /// Course error χ̃ = χ − χ_c, rad.
    pub course_error: f64,
    /// ∫χ̃, rad s.
    pub course_integral: f64,
}
crate::named_vector!(CourseStates {
    v,
    p,
    r,
    phi,
    course_error,
    course_integral
});

/// Values over the lateral path-tracking state z = (v, p, r, φ, χ̃, e_y, ∫e_y), χ̃ from the
/// path's course: Bryson's maximum deviations, or a gain row.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct PathStates {
    /// Sideslip velocity v, m/s.
    pub v: f64,
    /// Roll rate p, rad/s.
    pub p: f64,
    /// Yaw rate r, rad/s.
    pub r: f64,
    /// Roll φ, rad.
    pub phi: f64,
    /// Course error from the path's course, rad.
    pub course_error: f64,
    /// Cross-track error e_y, m.
    pub cross_track: f64,
    /// ∫e_y, m s.
    pub cross_track_integral: f64,
}
crate::named_vector!(PathStates {
    v,
    p,
    r,
    phi,
    course_error,
    cross_track,
    cross_track_integral
});

/// Values over the longitudinal state z = (Ṽ_a, α̃, q, θ̃, h̃, ∫h̃, ∫Ṽ_a): Bryson's maximum
/// deviations, or one input's gain row.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct LongitudinalStates {
    /// Airspeed error Ṽ_a, m/s.
    pub airspeed: f64,
    /// Angle-of-attack error α̃, rad.
    pub alpha: f64,
    /// Pitch rate q, rad/s.
    pub q: f64,
    /// Pitch error θ̃, rad.
    pub theta: f64,
    /// Altitude error h̃, m.
    pub altitude: f64,
    /// ∫h̃, m s.
    pub altitude_integral: f64,
    /// ∫Ṽ_a, m.
    pub airspeed_integral: f64,
}
crate::named_vector!(LongitudinalStates {
    airspeed,
    alpha,
    q,
    theta,
    altitude,
    altitude_integral,
    airspeed_integral
});

/// The longitudinal gain matrix K (2×7), one named row per input.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct LongitudinalGains {
    /// The elevator row (δe).
    pub elevator: LongitudinalStates,
    /// The throttle row (σ = δt²).
    pub throttle: LongitudinalStates,
}

/// Row `i` of a gain matrix as a named record.
fn gain_row<S: StateVector>(k: &DMatrix<f64>, i: usize) -> S {
    S::from_slice(&k.row(i).iter().copied().collect::<Vec<_>>())
}

/// Bryson's maximum deviations of the LQR designs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LqrDesign {
    /// Lateral, course tracking.
    pub lateral_max: CourseStates,
    /// Lateral, path tracking.
    pub path_max: PathStates,
    /// Cross-track error beyond which the path law holds an intercept (e_y is clamped), m.
    pub path_capture: f64,
    /// Cross-track error beyond which ∫e_y is frozen, m.
    pub path_integrate: f64,
    /// Aileron, as a fraction of the elevon limit (δa_max = `aileron_authority` × limit, rad).
    pub aileron_authority: f64,
    /// Longitudinal.
    pub longitudinal_max: LongitudinalStates,
    /// Elevator, as a fraction of the elevon limit, and thrust fraction σ.
    pub longitudinal_input_max: [f64; 2],
    /// Course error beyond which ∫χ̃ is frozen, rad.
    pub chi_integrate: f64,
    /// Altitude error beyond which ∫h̃ is frozen, m.
    pub h_integrate: f64,
    /// Airspeed error beyond which ∫Ṽ is frozen, m/s.
    pub v_integrate: f64,
    /// Whether integrators are frozen in saturation (false only to show windup in tests).
    pub anti_windup: bool,
    /// Time constant τ_w of the wind estimate, s: the laws feed back the motion relative
    /// to the wind low-passed with τ_w ([`WindEstimate`]); 0 feeds back the raw air data.
    pub wind_time_constant: f64,
    /// Whether the path law feeds back the course error as the design's cross-track rate
    /// ([`path_course_error`]): the path from the ground track scaled by V_g / V_a, so that
    /// a head- or tailwind does not change the loop gain; false feeds back χ − χ_q itself.
    pub path_rate_course: bool,
    /// Whether the longitudinal law's α̃ is the angle of attack of the motion against the
    /// low-passed wind (module docs; needs τ_w > 0), not the measured α with its vertical gust.
    pub alpha_against_wind: bool,
}

/// The course error that the path law feeds back (module docs). The design's path model
/// has ė_y = V_g* χ̃ with V_g* the trim airspeed: in calm air χ̃ = χ − χ_q is that rate over
/// the airspeed. In wind the ground speed V_g differs from the airspeed V_a, and the same
/// sideslip turns the ground track by V_a/V_g times more (a headwind) or less (a tailwind):
/// a 4 m/s headwind at the 10.8 m/s touchdown speed doubles the loop's gain on the lateral
/// motion. With `scaled`, the law feeds back atan2(V_g sin χ̃, V_a cos χ̃): (ė_y / V_a) for
/// small errors, as designed whatever the wind, and χ̃ itself at ±90° and ±180°.
pub fn path_course_error(f: &Flight, path_course: f64, scaled: bool) -> f64 {
    let error = wrap_angle(f.course - path_course);
    if !scaled {
        return error;
    }
    let (s, c) = error.sin_cos();
    (f.ground_speed * s).atan2(f.va.max(1.0) * c)
}

impl LqrDesign {
    /// δa_max on `af`, rad.
    pub fn delta_a_max(&self, af: &Airframe) -> f64 {
        self.aileron_authority * af.elevon_limit
    }
}

impl Default for LqrDesign {
    /// Lateral: v 3 m/s, p 1 rad/s, r 1 rad/s, φ 30°, χ̃ 3°, ∫χ̃ 100° s; δa 0.25 rad on the Zagi (a
    /// tighter course weight than 3° or a heavier integral weight than 100° s gave slow
    /// limit cycles in the orbit; looser ones a radius error of 4–9 m). Path: v 3 m/s,
    /// p 1 rad/s, r 1 rad/s, φ 30°, χ̃ 10°, e_y 10 m, ∫e_y 1000 m s, e_y clamped at 15 m,
    /// integrated within 5 m (on 30–100 dispersed calm-air approaches with wind up to
    /// 4 m/s, e_y weights of 1–5 m failed 23–93 % of them, mostly on roll — past 45° in the
    /// capture —, 7 m 5–7 %, 10–20 m 0–3 %). Wind estimate τ_w = 2 s. The surfaces'
    /// weights are fractions of the elevon limit ([`AILERON_AUTHORITY`],
    /// [`ELEVATOR_AUTHORITY`]: 0.25 and 0.2 rad on the Zagi).
    /// Longitudinal: Ṽ 1 m/s, α̃ 0.1 rad, q 1 rad/s, θ̃ 15°, h̃ 1.5 m, ∫h̃ 3 m s, ∫Ṽ 5 m;
    /// δe 0.2 rad on the Zagi, σ 0.3. Integrators run within 20°, 10 m and 5 m/s.
    fn default() -> Self {
        LqrDesign {
            lateral_max: CourseStates {
                v: 3.0,
                p: 1.0,
                r: 1.0,
                phi: 30f64.to_radians(),
                course_error: 3f64.to_radians(),
                course_integral: 100f64.to_radians(),
            },
            path_max: PathStates {
                v: 3.0,
                p: 1.0,
                r: 1.0,
                phi: 30f64.to_radians(),
                course_error: 10f64.to_radians(),
                cross_track: 10.0,
                cross_track_integral: 1000.0,
            },
            path_capture: 15.0,
            path_integrate: 5.0,
            aileron_authority: AILERON_AUTHORITY,
            longitudinal_max: LongitudinalStates {
                airspeed: 1.0,
                alpha: 0.1,
                q: 1.0,
                theta: 15f64.to_radians(),
                altitude: 1.5,
                altitude_integral: 3.0,
                airspeed_integral: 5.0,
            },
            longitudinal_input_max: [ELEVATOR_AUTHORITY, 0.3],
            chi_integrate: 20f64.to_radians(),
            h_integrate: 10.0,
            v_integrate: 5.0,
            anti_windup: true,
            wind_time_constant: 2.0,
            path_rate_course: false,
            alpha_against_wind: true,
        }
    }
}

/// The lateral LQR law with integral action on the course (module docs), shared by both
/// autopilots: the book's lateral successive loop closure is unstable on this airframe
/// (see [`PidAutopilot`](crate::control::pid_autopilot::PidAutopilot)).
#[derive(Debug, Clone)]
pub struct LateralLqr {
    /// Gain row K (1×6): course tracking.
    pub k: CourseStates,
    /// Gain row K (1×7): path tracking.
    pub k_path: PathStates,
    /// Closed-loop eigenvalues (re, im) of the course law.
    pub eigenvalues: Vec<(f64, f64)>,
    /// Closed-loop eigenvalues (re, im) of the path law.
    pub path_eigenvalues: Vec<(f64, f64)>,
    path_capture: f64,
    path_integrate: f64,
    path_rate_course: bool,
    path_integrator: f64,
    delta_a_max: f64,
    chi_integrate: f64,
    anti_windup: bool,
    gravity: f64,
    dt: f64,
    trim_v: f64,
    trim_p: f64,
    trim_r: f64,
    trim_phi: f64,
    trim_delta_a: f64,
    protect_kp: f64,
    protect_kd: f64,
    integrator: f64,
    wind: Option<WindEstimate>,
    /// The body velocity against the low-passed wind at the last update, m/s.
    relative_velocity: Option<Vector3<f64>>,
}

impl LateralLqr {
    /// Designs the law on the lateral model of `lin` (Bryson weights of `design`).
    pub fn design(lin: &Linearization, design: &LqrDesign, dt: f64) -> Result<LateralLqr> {
        require_positive("dt", dt)?;
        let (a, b) = lateral_tracking(lin);
        let mut c = DMatrix::zeros(1, 5);
        c[(0, 4)] = 1.0;
        let (aa, bb) = augment(&a, &b, &c);
        let q = bryson(&design.lateral_max.to_vec())?;
        let delta_a_max = design.delta_a_max(&lin.airframe);
        let r = bryson(&[delta_a_max])?;
        let sol = lqr(&aa, &bb, &q, &r)?;
        let course_eigenvalues = eigenvalues(&(&aa - &bb * &sol.k));
        require_stable("LQR lateral", &course_eigenvalues)?;
        let k: CourseStates = gain_row(&sol.k, 0);
        if k.phi.abs() < 1e-9 {
            return Err(Error::Numerical(
                "lateral LQR design has no roll feedback (K_phi = 0)".into(),
            ));
        }
        // Path tracking: ė_y = V_g* χ̃ (small angles from the path's course), İ_y = e_y.
        let vg = lin.trim.target.va * lin.trim.target.gamma.cos();
        let mut ap = DMatrix::zeros(6, 6);
        ap.view_mut((0, 0), (5, 5)).copy_from(&a);
        ap[(5, 4)] = vg;
        let mut bp = DMatrix::zeros(6, 1);
        bp.view_mut((0, 0), (5, 1)).copy_from(&b);
        let mut cp = DMatrix::zeros(1, 6);
        cp[(0, 5)] = 1.0;
        let (aap, bbp) = augment(&ap, &bp, &cp);
        let path = lqr(&aap, &bbp, &bryson(&design.path_max.to_vec())?, &r)?;
        let path_eigenvalues = eigenvalues(&(&aap - &bbp * &path.k));
        require_stable("LQR lateral path", &path_eigenvalues)?;
        let k_path: PathStates = gain_row(&path.k, 0);
        let x = &lin.trim.state;
        Ok(LateralLqr {
            k,
            k_path,
            eigenvalues: course_eigenvalues,
            path_eigenvalues,
            path_capture: design.path_capture,
            path_integrate: design.path_integrate,
            path_rate_course: design.path_rate_course,
            path_integrator: 0.0,
            delta_a_max: SurfaceLimits::new(&lin.airframe, delta_a_max).delta_a,
            chi_integrate: design.chi_integrate,
            anti_windup: design.anti_windup,
            gravity: lin.airframe.gravity,
            dt,
            trim_v: x.v,
            trim_p: x.p,
            trim_r: x.r,
            trim_phi: lin.trim.phi,
            trim_delta_a: lin.trim.controls.delta_a,
            protect_kp: delta_a_max / 15f64.to_radians(),
            protect_kd: 0.1 * delta_a_max / 15f64.to_radians(),
            integrator: 0.0,
            wind: (design.wind_time_constant > 0.0).then(|| WindEstimate::new(design.wind_time_constant, dt)),
            relative_velocity: None,
        })
    }

    /// The body velocity (u, v, w) against the low-passed wind from the last
    /// [`LateralLqr::update`], m/s; None without a wind estimate (τ_w = 0) or before it.
    pub fn relative_velocity(&self) -> Option<Vector3<f64>> {
        self.relative_velocity
    }

    /// The course integrator ∫χ̃, rad s.
    pub fn integrator(&self) -> f64 {
        self.integrator
    }

    /// Clears the integrators and the wind estimate.
    pub fn reset(&mut self) {
        self.integrator = 0.0;
        self.path_integrator = 0.0;
        self.relative_velocity = None;
        if let Some(w) = self.wind.as_mut() {
            w.reset();
        }
    }

    /// Aileron for one sample (allocation-free): the LQR law plus the roll-limit protection
    /// δa_prot = −k_pφ (φ − sat φ) − 0.1 k_pφ p (k_pφ = δa_max/15°) when |φ| exceeds the
    /// commanded roll limit.
    pub fn update(&mut self, f: &Flight, c: &Commands) -> f64 {
        let k = &self.k;
        let va = f.va.max(1.0);
        let e_chi = wrap_angle(f.course - c.course);
        let phi_ff = (f.ground_speed * c.course_rate / self.gravity).atan();
        // The design trim's rates and sideslip apply only when turning its way.
        let turning = c.course_rate != 0.0 && self.trim_phi != 0.0 && (c.course_rate > 0.0) == (self.trim_phi > 0.0);
        let (v_ref, p_ref, r_ref, da_ref) = if turning {
            (self.trim_v, self.trim_p, self.trim_r, self.trim_delta_a)
        } else {
            (0.0, 0.0, 0.0, 0.0)
        };
        // The sideslip velocity against the low-passed wind: the aircraft's own lateral
        // motion, without the gust that the air data also carry (see `WindEstimate`).
        self.relative_velocity = self.wind.as_mut().map(|w| w.update(f));
        let v_air = match self.relative_velocity {
            Some(relative) => relative.y,
            None => va * f.beta.sin(),
        };
        let da_lqr = match c.path {
            Some(track) => {
                let kp = &self.k_path;
                let e_y = track.cross_track.clamp(-self.path_capture, self.path_capture);
                -kp.v * v_air
                    - kp.p * f.p
                    - kp.r * f.r
                    - kp.phi * f.phi
                    - kp.course_error * path_course_error(f, track.course, self.path_rate_course)
                    - kp.cross_track * e_y
                    - kp.cross_track_integral * self.path_integrator
            }
            None => {
                da_ref
                    - k.v * (v_air - v_ref)
                    - k.p * (f.p - p_ref)
                    - k.r * (f.r - r_ref)
                    - k.phi * (f.phi - phi_ff)
                    - k.course_error * e_chi
                    - k.course_integral * self.integrator
            }
        };
        // Roll-limit protection: the LQR roll feedback K_φ is small and of either sign (for
        // the Zagi it is positive feedback, see `PidAutopilot`), so the limit cannot be
        // imposed as a clamped roll demand. Past the limit, a roll-attitude loop with the
        // book's roll gains (k_pφ = δa_max/15°, rate damping) pushes the wing back.
        let roll_limit = c.roll_limit.max(0.0);
        let excess = f.phi - f.phi.clamp(-roll_limit, roll_limit);
        let protect = if excess != 0.0 {
            -self.protect_kp * excess - self.protect_kd * f.p
        } else {
            0.0
        };
        let da_unsat = da_lqr + protect;
        let delta_a = da_unsat.clamp(-self.delta_a_max, self.delta_a_max);
        let free = !self.anti_windup || (excess == 0.0 && delta_a == da_unsat);
        match c.path {
            Some(track) => {
                if (!self.anti_windup || track.cross_track.abs() < self.path_integrate) && free {
                    self.path_integrator += self.dt * track.cross_track;
                }
            }
            None => {
                if (!self.anti_windup || e_chi.abs() < self.chi_integrate) && free {
                    self.integrator += self.dt * e_chi;
                }
            }
        }
        delta_a
    }
}

/// The LQR autopilot.
#[derive(Debug, Clone)]
pub struct LqrAutopilot {
    /// Design choices.
    pub design: LqrDesign,
    /// The lateral law.
    pub lateral: LateralLqr,
    /// Longitudinal gains K (2×7) on (Ṽ, α̃, q, θ̃, h̃, ∫h̃, ∫Ṽ): rows δe, σ.
    pub k_longitudinal: LongitudinalGains,
    schedule: TrimSchedule,
    limits: SurfaceLimits,
    closed: ClosedLoops,
    dt: f64,
    trim_q: f64,
    trim_phi: f64,
    int_h: f64,
    int_v: f64,
}

impl LqrAutopilot {
    /// Designs the LQR autopilot at `target` for the sample time `dt`.
    pub fn new(model: &SixDof, target: &TrimTarget, design: LqrDesign, dt: f64) -> Result<LqrAutopilot> {
        let lin = operating_point(model, target)?;
        Self::from_linearization(&lin, design, dt)
    }

    /// Designs from an existing trim and linearization.
    pub fn from_linearization(lin: &Linearization, design: LqrDesign, dt: f64) -> Result<LqrAutopilot> {
        require_positive("dt", dt)?;
        if lin.trim.controls.delta_t < 0.02 {
            return Err(Error::invalid(
                "operating_point",
                "the trim throttle leaves no throttle authority",
            ));
        }
        let lateral = LateralLqr::design(lin, &design, dt)?;
        // Longitudinal: İ_h = h̃, İ_V = Ṽ.
        let (a, b) = longitudinal_tracking(lin);
        let mut c = DMatrix::zeros(2, 5);
        c[(0, 4)] = 1.0;
        c[(1, 0)] = 1.0;
        let (aa, bb) = augment(&a, &b, &c);
        let q = bryson(&design.longitudinal_max.to_vec())?;
        let [elevator, sigma] = design.longitudinal_input_max;
        let r = bryson(&[elevator * lin.airframe.elevon_limit, sigma])?;
        let lon = lqr(&aa, &bb, &q, &r)?;
        let longitudinal = eigenvalues(&(&aa - &bb * &lon.k));
        require_stable("LQR longitudinal", &longitudinal)?;
        let k_longitudinal = LongitudinalGains {
            elevator: gain_row(&lon.k, 0),
            throttle: gain_row(&lon.k, 1),
        };
        if k_longitudinal.elevator.theta.abs() < 1e-9 {
            return Err(Error::Numerical(
                "LQR design has no pitch feedback (K_theta = 0)".into(),
            ));
        }
        let af = &lin.airframe;
        Ok(LqrAutopilot {
            design,
            closed: ClosedLoops {
                lateral: lateral.eigenvalues.clone(),
                longitudinal,
            },
            lateral,
            k_longitudinal,
            schedule: TrimSchedule::new(af, &lin.trim),
            limits: SurfaceLimits::new(af, design.delta_a_max(af)),
            dt,
            trim_q: lin.trim.state.q,
            trim_phi: lin.trim.phi,
            int_h: 0.0,
            int_v: 0.0,
        })
    }

    /// The integrator states (∫χ̃, ∫h̃, ∫Ṽ).
    pub fn integrators(&self) -> (f64, f64, f64) {
        (self.lateral.integrator(), self.int_h, self.int_v)
    }

    /// The angle of attack the longitudinal law feeds back, rad: that of the motion
    /// against the wind estimate the lateral law has just updated
    /// ([`LqrDesign::alpha_against_wind`]), the measured α otherwise or while it is not finite.
    fn alpha(&self, f: &Flight) -> f64 {
        match self.lateral.relative_velocity() {
            Some(r) if self.design.alpha_against_wind && r.x > 0.0 && r.z.is_finite() => r.z.atan2(r.x),
            _ => f.alpha,
        }
    }
}

impl Autopilot for LqrAutopilot {
    fn update(&mut self, f: &Flight, c: &Commands) -> Controls {
        let s = self.schedule;
        let d = &self.design;
        let va = f.va.max(1.0);
        let delta_a = self.lateral.update(f, c);
        let k = &self.k_longitudinal;
        let (alpha_ff, delta_e_ff) = s.at(va);
        let gamma_c = (c.climb_rate / va).clamp(-0.5, 0.5).asin();
        let theta_ref = alpha_ff + gamma_c;
        let e_h = f.h - c.altitude;
        // In the flare the throttle is cut: the airspeed is no longer regulated (its
        // error and integrator are dropped), the elevator alone holds the path.
        let e_v = if c.throttle_cut { 0.0 } else { f.va - c.airspeed };
        let e_alpha = self.alpha(f) - alpha_ff;
        let turning = c.course_rate != 0.0 && self.trim_phi != 0.0 && (c.course_rate > 0.0) == (self.trim_phi > 0.0);
        let q_ref = if turning { self.trim_q } else { 0.0 };
        let int_v = if c.throttle_cut { 0.0 } else { self.int_v };
        let row = &k.elevator;
        let theta_dem_raw = theta_ref - (row.altitude * e_h + row.altitude_integral * self.int_h) / row.theta;
        let theta_dem = theta_dem_raw.clamp(c.pitch_min, c.pitch_max);
        let de_unsat = delta_e_ff
            - row.airspeed * e_v
            - row.alpha * e_alpha
            - row.q * (f.q - q_ref)
            - row.theta * (f.theta - theta_dem)
            - row.airspeed_integral * int_v;
        let de_lim = self.limits.delta_e;
        let delta_e = de_unsat.clamp(-de_lim, de_lim);
        let row = &k.throttle;
        let (delta_t, thr_free) = if c.throttle_cut {
            (0.0, false)
        } else {
            let sigma_ff = s.sigma_for_climb(c.climb_rate, va);
            let sigma_unsat = sigma_ff
                - row.airspeed * e_v
                - row.alpha * e_alpha
                - row.q * (f.q - q_ref)
                - row.theta * (f.theta - theta_ref)
                - row.altitude * e_h.clamp(-d.h_integrate, d.h_integrate)
                - row.altitude_integral * self.int_h
                - row.airspeed_integral * self.int_v;
            let sigma = sigma_unsat.clamp(0.0, 1.0);
            (s.throttle(sigma, va), sigma == sigma_unsat)
        };
        let elev_free = !d.anti_windup || (theta_dem == theta_dem_raw && delta_e == de_unsat);
        if (!d.anti_windup || e_h.abs() < d.h_integrate) && elev_free {
            self.int_h += self.dt * e_h;
        }
        if !c.throttle_cut && (!d.anti_windup || (e_v.abs() < d.v_integrate && thr_free)) {
            self.int_v += self.dt * e_v;
        }
        Controls {
            delta_e,
            delta_a,
            delta_t,
        }
    }

    fn reset(&mut self) {
        self.lateral.reset();
        self.int_h = 0.0;
        self.int_v = 0.0;
    }

    design_accessors!();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::params::Airframe;
    use approx::assert_relative_eq;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn flight(course: f64, ground_speed: f64, va: f64) -> Flight {
        Flight {
            course,
            ground_speed,
            va,
            ..Flight::default()
        }
    }

    /// A vertical gust moves the measured α while the aircraft's own motion is unchanged:
    /// against the wind estimate the law's first answer is 1 % of it (one sample of the
    /// τ_w = 2 s filter); on the measured α it is K_α Δα at once. A lasting change of α
    /// (the wind estimate steady, the motion itself turned) is fed back in full either way.
    #[test]
    fn a_vertical_gust_is_not_fed_back_as_the_aircraft_s_angle_of_attack() {
        let model = SixDof::new(Airframe::x8());
        let target = TrimTarget::straight(12.5, -3f64.to_radians());
        let lin = operating_point(&model, &target).unwrap();
        let t = &lin.trim;
        let (va, gamma) = (t.target.va, t.target.gamma);
        let (trim, commands) = crate::control::design::trim_flight(&lin);
        let gust = Flight {
            alpha: t.alpha + 0.05,
            ..trim
        };
        let elevator_step = |alpha_against_wind: bool, after: &Flight| {
            let design = LqrDesign {
                alpha_against_wind,
                ..LqrDesign::default()
            };
            let mut ap = LqrAutopilot::from_linearization(&lin, design, 0.02).unwrap();
            let before = ap.update(&trim, &commands).delta_e;
            ap.update(after, &commands).delta_e - before
        };
        let k_alpha = LqrAutopilot::from_linearization(&lin, LqrDesign::default(), 0.02)
            .unwrap()
            .k_longitudinal
            .elevator
            .alpha;
        assert!(k_alpha.abs() > 0.05, "K_alpha = {k_alpha}");
        let measured = elevator_step(false, &gust);
        assert_relative_eq!(measured, -k_alpha * 0.05, max_relative = 1e-6);
        let against_wind = elevator_step(true, &gust);
        assert!(
            against_wind.abs() < 0.02 * measured.abs(),
            "{against_wind} against {measured}"
        );
        // The aircraft itself pitched down its path by 0.05 rad relative to the air: the
        // ground velocity turns with it and the wind estimate stays put.
        let (s, c) = (gamma - 0.05).sin_cos();
        let turned = Flight {
            alpha: t.alpha + 0.05,
            vx: va * c,
            h_dot: va * s,
            ground_speed: va * c,
            ..trim
        };
        assert_relative_eq!(elevator_step(true, &turned), measured, max_relative = 1e-6);
    }

    /// The scaled course error is the cross-track rate over the airspeed for small errors
    /// (half the angle when a headwind halves the ground speed), χ − χ_q in calm air, and
    /// keeps ±90° and 180° and the sign.
    #[test]
    fn the_path_course_error_is_the_cross_track_rate_over_the_airspeed() {
        let small = 0.05;
        assert_relative_eq!(
            path_course_error(&flight(small, 6.5, 13.0), 0.0, true),
            0.5 * small,
            max_relative = 1e-3
        );
        assert_relative_eq!(
            path_course_error(&flight(small, 13.0, 13.0), 0.0, true),
            small,
            epsilon = 1e-12
        );
        assert_relative_eq!(path_course_error(&flight(small, 6.5, 13.0), 0.0, false), small);
        for e in [FRAC_PI_2, -FRAC_PI_2, PI - 1e-9] {
            assert_relative_eq!(
                path_course_error(&flight(e + 0.3, 6.5, 13.0), 0.3, true),
                e,
                epsilon = 1e-6
            );
        }
        for e in [-2.5, -0.2, 0.2, 2.5] {
            assert_eq!(
                path_course_error(&flight(e, 20.0, 13.0), 0.0, true).signum(),
                e.signum()
            );
        }
    }
}
