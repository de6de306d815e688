//! The autopilot: guidance commands in, elevator/aileron/throttle out, with two inner-law
//! families designed from the same trim and linear model (book ch. 5–6; thesis ch. 4).
//!
//! ## Structure
//! Guidance ([`crate::guidance`]) fills [`Commands`]: course χ_c (with a course-rate
//! feed-forward χ̇_c for orbits), altitude h_c with the climb-rate feed-forward ḣ_c,
//! airspeed V_c, a throttle-cut flag (flare), and roll and pitch limits. The autopilot sees
//! the aircraft only through [`Flight`].
//!
//! ## Operating point and feed-forward (both families)
//! Each autopilot is designed at one trim x*, u* = `trim_six_dof(Va*, γ*, R*)` and its
//! linearization. Two feed-forward terms keep the linear laws near their design point
//! when the commands move away from it:
//! - **Elevator and α on airspeed.** Steady flight needs C_L = 2mg cos γ/(ρV²S cos φ) and
//!   C_m = 0. With the attached-flow lines C_L = C_L0 + C_Lα α + C_Lδe δe and
//!   C_m = C_m0 + C_mα α + C_mδe δe this is a 2 × 2 linear system for (α, δe) at any V;
//!   its solution, shifted to agree exactly with the trim at V*, is the scheduled
//!   feed-forward δe_ff(V_a), α_ff(V_a) ([`TrimSchedule`]). It matters in the flare, where
//!   the airspeed falls from 13 to about 11 m/s and the trim elevator moves by ~0.1 rad.
//! - **Throttle on climb rate.** Thrust is affine in σ = δt² (thesis eq. 2.60), so both
//!   families command σ and apply δt = √σ: the throttle's gain ∂T/∂σ does not depend on
//!   the operating point (∂T/∂δt = 2δt ∂T/∂σ vanishes at idle). The climb-rate change
//!   needs Δσ = m g (sin γ_c − sin γ*) / (∂T/∂σ).
//!
//! ## PID: successive loop closure (book ch. 6, autopilot.md table)
//! ```text
//! pitch    δe = δe_ff(V_a) + k_pθ (θ_c − θ) − k_dθ q
//! altitude θ_c = θ_ff + k_ph (h_c − h) + k_ih ∫(h_c − h),  θ_ff = α_ff(V_a) + asin(ḣ_c/V_a)
//! airspeed σ = σ_ff + k_pV (V_c − V_a) + k_iV ∫(V_c − V_a)            (throttle)
//! airspeed θ_c = θ* + k_pV2 (V_c − V_a) + k_iV2 ∫(V_c − V_a)          (pitch; designed,
//!          [`PidGainSet::airspeed_pitch`], not used by the scenarios)
//! roll     δa = δa* + k_pφ (φ_c − φ) − k_dφ p                          (designed only)
//! course   φ_c = φ_ff + k_pχ (χ_c − χ) + k_iχ ∫(χ_c − χ)               (designed only)
//! ```
//! with the book's formulas evaluated on `transfer_functions()` at the trim:
//! k_pφ = (δa_max/e_φmax) sgn a_φ2, ω_nφ = √(|a_φ2| δa_max/e_φmax),
//! k_dφ = (2ζ_φω_nφ − a_φ1)/a_φ2; ω_nχ = ω_nφ/W_χ, k_pχ = 2ζ_χω_nχV_g/g, k_iχ = ω_nχ²V_g/g;
//! k_pθ = (δe_max/e_θmax) sgn a_θ3, ω_nθ = √(a_θ2 + (δe_max/e_θmax)|a_θ3|),
//! k_dθ = (2ζ_θω_nθ − a_θ1)/a_θ3, K_θDC = k_pθa_θ3/(a_θ2 + k_pθa_θ3);
//! ω_nh = ω_nθ/W_h, k_ih = ω_nh²/(K_θDC V_a), k_ph = 2ζ_hω_nh/(K_θDC V_a);
//! k_iV = ω_nV²/a_Vσ, k_pV = (2ζ_Vω_nV − a_V1)/a_Vσ with a_Vσ = a_V2/(2δt*) (the same
//! a_V2 of the book, per unit σ instead of δt); k_iV2 = −ω_nV2²/(K_θDC g),
//! k_pV2 = (a_V1 − 2ζ_V2ω_nV2)/(K_θDC g). The design choices are [`PidDesign`].
//!
//! **Lateral axis.** The book's roll + course loops are *unstable* on this airframe (a real
//! closed-loop eigenvalue ≈ +0.44…+0.54 1/s at 12–15 m/s; see [`PidAutopilot`] for why),
//! so the PID autopilot flies the lateral LQR law [`LateralLqr`] and the two families
//! differ only in the longitudinal axis.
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
//! Every designed closed loop (the PID loops closed on the 5-state linear models with
//! their integrators, and both LQR loops) is checked for stability at construction
//! ([`Error::Numerical`] otherwise); the eigenvalues are kept in [`ClosedLoops`].

use nalgebra::DMatrix;

use crate::analysis::linearize::{linearize, Linearization, TransferFunctions};
use crate::analysis::trim::{trim_six_dof, SixDofTrim, TrimTarget};
use crate::control::lqr::{bryson, lqr};
use crate::control::pid::{AntiWindup, Pid, PidGains};
use crate::control::wind_estimate::WindEstimate;
use crate::control::Flight;
use crate::dynamics::models::six_dof::{Controls, SixDof};
use crate::dynamics::params::Airframe;
use crate::error::{require_positive, Error, Result};
use crate::math::wrap_angle;

/// Flight phase named by the guidance (recorded in time series).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FlightMode {
    /// Straight path following at constant altitude.
    #[default]
    Cruise,
    /// Orbit following.
    Orbit,
    /// Glide-slope approach.
    Approach,
    /// Flare (throttle cut).
    Flare,
}

impl FlightMode {
    /// Lower-case name.
    pub fn name(&self) -> &'static str {
        match self {
            FlightMode::Cruise => "cruise",
            FlightMode::Orbit => "orbit",
            FlightMode::Approach => "approach",
            FlightMode::Flare => "flare",
        }
    }
}

/// What guidance asks the autopilot to fly.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Commands {
    /// Course χ_c (runway frame), rad.
    pub course: f64,
    /// Course-rate feed-forward χ̇_c, rad/s.
    pub course_rate: f64,
    /// Altitude h_c, m.
    pub altitude: f64,
    /// Climb-rate feed-forward ḣ_c, m/s (the rate of change of h_c).
    pub climb_rate: f64,
    /// Airspeed V_c, m/s.
    pub airspeed: f64,
    /// Throttle cut (flare): δt = 0 and the airspeed loop is idle.
    pub throttle_cut: bool,
    /// Roll limit |φ_c| ≤ roll_limit, rad.
    pub roll_limit: f64,
    /// Lower pitch-command limit, rad.
    pub pitch_min: f64,
    /// Upper pitch-command limit, rad.
    pub pitch_max: f64,
    /// Flight phase.
    pub mode: FlightMode,
    /// A straight path to hold by its cross-track error (the lateral law then regulates
    /// the error itself; without it, the law tracks `course`).
    pub path: Option<PathTrack>,
}

/// A straight path as the lateral law sees it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PathTrack {
    /// Course of the path χ_q (runway frame), rad.
    pub course: f64,
    /// Cross-track error e_y (positive right of the path), m.
    pub cross_track: f64,
}

impl Commands {
    /// Straight and level on course `course` at `altitude` and `airspeed`, with the default
    /// limits (±30° roll, −15…+20° pitch).
    pub fn hold(course: f64, altitude: f64, airspeed: f64) -> Commands {
        Commands {
            course,
            course_rate: 0.0,
            altitude,
            climb_rate: 0.0,
            airspeed,
            throttle_cut: false,
            roll_limit: 30f64.to_radians(),
            pitch_min: -15f64.to_radians(),
            pitch_max: 20f64.to_radians(),
            mode: FlightMode::Cruise,
            path: None,
        }
    }
}

/// Which inner-law family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// Successive loop closure with PID loops.
    #[default]
    Pid,
    /// LQR with integral action.
    Lqr,
}

impl std::str::FromStr for ControllerKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "pid" => Ok(ControllerKind::Pid),
            "lqr" => Ok(ControllerKind::Lqr),
            _ => Err(Error::invalid(
                "controller",
                format!("unknown controller '{s}'; expected pid or lqr"),
            )),
        }
    }
}

/// Limits on the virtual surfaces that keep both elevons inside their throw: with
/// |δa| ≤ δa_max, |δe| ≤ 2·limit − δa_max never saturates an elevon (δer,l = (δe ∓ δa)/2).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SurfaceLimits {
    /// |δa| limit, rad.
    pub delta_a: f64,
    /// |δe| limit, rad.
    pub delta_e: f64,
}

impl SurfaceLimits {
    /// Limits for an airframe and an aileron authority `delta_a_max`.
    pub fn new(af: &Airframe, delta_a_max: f64) -> SurfaceLimits {
        SurfaceLimits {
            delta_a: delta_a_max,
            delta_e: (2.0 * af.elevon_limit - delta_a_max).max(0.0),
        }
    }
}

/// The trim feed-forward scheduled on airspeed (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrimSchedule {
    /// The design trim.
    pub va: f64,
    /// Trim α*, rad.
    pub alpha: f64,
    /// Trim θ*, rad.
    pub theta: f64,
    /// Trim γ*, rad.
    pub gamma: f64,
    /// Trim roll φ*, rad.
    pub phi: f64,
    /// Trim controls (δe*, δa*, δt*).
    pub controls: Controls,
    /// Trim throttle square σ* = δt*².
    pub sigma: f64,
    /// ∂T/∂σ / m at V* (thrust per unit throttle square per unit mass), m/s².
    pub thrust_per_sigma: f64,
    alpha_offset: f64,
    delta_e_offset: f64,
    gravity: f64,
    c_l_per_q: f64,
    lift_rows: [f64; 6],
}

impl TrimSchedule {
    /// The schedule through a trim.
    pub fn new(af: &Airframe, trim: &SixDofTrim) -> TrimSchedule {
        let va = trim.target.va;
        let thrust_per_sigma =
            (crate::dynamics::aero::thrust(af, va, 1.0) - crate::dynamics::aero::thrust(af, va, 0.0)) / af.mass;
        let c_l_per_q = 2.0 * af.mass * af.gravity / (af.rho * af.wing_area);
        let mut s = TrimSchedule {
            va,
            alpha: trim.alpha,
            theta: trim.theta,
            gamma: trim.target.gamma,
            phi: trim.phi,
            controls: trim.controls,
            sigma: trim.controls.delta_t * trim.controls.delta_t,
            thrust_per_sigma,
            alpha_offset: 0.0,
            delta_e_offset: 0.0,
            gravity: af.gravity,
            c_l_per_q,
            lift_rows: [
                af.c_l_0,
                af.c_l_alpha,
                af.c_l_delta_e,
                af.c_m_0,
                af.c_m_alpha,
                af.c_m_delta_e,
            ],
        };
        let (a, d) = s.closed_form(va);
        s.alpha_offset = trim.alpha - a;
        s.delta_e_offset = trim.controls.delta_e - d;
        s
    }

    /// (α, δe) of the attached-flow lift and moment balance at airspeed `va`.
    fn closed_form(&self, va: f64) -> (f64, f64) {
        let [cl0, cla, cld, cm0, cma, cmd] = self.lift_rows;
        let va = va.max(0.5 * self.va);
        let c_l = self.c_l_per_q * self.gamma.cos() / (va * va * self.phi.cos());
        let det = cla * cmd - cld * cma;
        let alpha = ((c_l - cl0) * cmd + cld * cm0) / det;
        let delta_e = (-cm0 * cla - cma * (c_l - cl0)) / det;
        (alpha, delta_e)
    }

    /// Scheduled (α_ff, δe_ff) at airspeed `va`; equal to the trim at V*.
    #[inline]
    pub fn at(&self, va: f64) -> (f64, f64) {
        let (a, d) = self.closed_form(va);
        (a + self.alpha_offset, d + self.delta_e_offset)
    }

    /// Throttle-square feed-forward for climb rate `climb_rate` at airspeed `va`.
    #[inline]
    pub fn sigma_for_climb(&self, climb_rate: f64, va: f64) -> f64 {
        let sin_gamma = (climb_rate / va.max(1.0)).clamp(-0.5, 0.5);
        self.sigma + self.gravity * (sin_gamma - self.gamma.sin()) / self.thrust_per_sigma
    }
}

/// Design choices of the PID autopilot (autopilot.md table; the gains follow from them
/// through the book's formulas).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PidDesign {
    /// Aileron authority δa_max used by the roll loop, rad.
    pub delta_a_max: f64,
    /// Roll error that commands δa_max, rad.
    pub e_phi_max: f64,
    /// Roll-loop damping ζ_φ.
    pub zeta_phi: f64,
    /// Bandwidth separation roll/course W_χ (> 5 in the book).
    pub w_chi: f64,
    /// Course-loop damping ζ_χ.
    pub zeta_chi: f64,
    /// Elevator authority δe_max used by the pitch loop, rad.
    pub delta_e_max: f64,
    /// Pitch error that commands δe_max, rad.
    pub e_theta_max: f64,
    /// Pitch-loop damping ζ_θ.
    pub zeta_theta: f64,
    /// Bandwidth separation pitch/altitude W_h (5–15 in the book).
    pub w_h: f64,
    /// Altitude-loop damping ζ_h.
    pub zeta_h: f64,
    /// Airspeed-throttle natural frequency ω_nV, rad/s.
    pub omega_v: f64,
    /// Airspeed-throttle damping ζ_V.
    pub zeta_v: f64,
    /// Bandwidth separation altitude/airspeed-pitch W_V2 (ω_nV2 = ω_nh / W_V2).
    pub w_v2: f64,
    /// Airspeed-pitch damping ζ_V2.
    pub zeta_v2: f64,
    /// Dirty-derivative time constant τ of every loop, s.
    pub tau: f64,
    /// Anti-windup scheme of every integrator.
    pub anti_windup: AntiWindup,
}

impl Default for PidDesign {
    /// δa_max = 0.25 rad (14°; each elevon keeps ≥ 0.25 rad for pitch at the approach trim),
    /// e_φmax = 15°, ζ_φ = 0.9; W_χ = 8, ζ_χ = 1; δe_max = 0.2 rad, e_θmax = 10°,
    /// ζ_θ = 0.8; W_h = 12, ζ_h = 1; ω_nV = 0.8 rad/s, ζ_V = 1; W_V2 = 2, ζ_V2 = 1;
    /// τ = 0.05 s; back-calculation.
    fn default() -> Self {
        PidDesign {
            delta_a_max: 0.25,
            e_phi_max: 15f64.to_radians(),
            zeta_phi: 0.9,
            w_chi: 8.0,
            zeta_chi: 1.0,
            delta_e_max: 0.2,
            e_theta_max: 10f64.to_radians(),
            zeta_theta: 0.8,
            w_h: 12.0,
            zeta_h: 1.0,
            omega_v: 0.8,
            zeta_v: 1.0,
            w_v2: 2.0,
            zeta_v2: 1.0,
            tau: 0.05,
            anti_windup: AntiWindup::BackCalculation,
        }
    }
}

/// The PID gains computed by the book's formulas at one operating point.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PidGainSet {
    /// Roll → aileron (δa = k_p e_φ − k_d p; output is the deviation from δa*).
    pub roll: PidGains,
    /// Course → roll command (output φ_c − φ_ff).
    pub course: PidGains,
    /// Pitch → elevator (output δe − δe_ff).
    pub pitch: PidGains,
    /// Altitude → pitch command (output θ_c − θ_ff).
    pub altitude: PidGains,
    /// Airspeed → throttle square σ (output σ − σ_ff).
    pub airspeed_throttle: PidGains,
    /// Airspeed → pitch command (output θ_c − θ*).
    pub airspeed_pitch: PidGains,
    /// Roll natural frequency ω_nφ, rad/s.
    pub omega_phi: f64,
    /// Course natural frequency ω_nχ, rad/s.
    pub omega_chi: f64,
    /// Pitch natural frequency ω_nθ, rad/s.
    pub omega_theta: f64,
    /// Pitch-loop DC gain K_θDC.
    pub k_theta_dc: f64,
    /// Altitude natural frequency ω_nh, rad/s.
    pub omega_h: f64,
    /// Airspeed-throttle natural frequency ω_nV, rad/s.
    pub omega_v: f64,
    /// Airspeed-pitch natural frequency ω_nV2, rad/s.
    pub omega_v2: f64,
    /// a_Vσ = a_V2/(2δt*), m/s² per unit σ.
    pub a_v_sigma: f64,
}

impl PidGainSet {
    /// The book's formulas (module docs) on the transfer functions at a trim.
    pub fn design(af: &Airframe, tf: &TransferFunctions, trim: &SixDofTrim, d: &PidDesign) -> Result<PidGainSet> {
        require_positive("delta_a_max", d.delta_a_max)?;
        require_positive("e_phi_max", d.e_phi_max)?;
        require_positive("delta_e_max", d.delta_e_max)?;
        require_positive("e_theta_max", d.e_theta_max)?;
        require_positive("w_chi", d.w_chi)?;
        require_positive("w_h", d.w_h)?;
        require_positive("w_v2", d.w_v2)?;
        require_positive("omega_v", d.omega_v)?;
        let g = af.gravity;
        let va = trim.target.va;
        let vg = va * trim.target.gamma.cos();
        let limits = SurfaceLimits::new(af, d.delta_a_max);
        let big = 1e9;
        // Roll.
        let kp_phi = d.delta_a_max / d.e_phi_max * tf.a_phi2.signum();
        let omega_phi = (tf.a_phi2.abs() * d.delta_a_max / d.e_phi_max).sqrt();
        let kd_phi = (2.0 * d.zeta_phi * omega_phi - tf.a_phi1) / tf.a_phi2;
        // Course.
        let omega_chi = omega_phi / d.w_chi;
        let kp_chi = 2.0 * d.zeta_chi * omega_chi * vg / g;
        let ki_chi = omega_chi * omega_chi * vg / g;
        // Pitch.
        let kp_theta = d.delta_e_max / d.e_theta_max * tf.a_theta3.signum();
        let omega_theta = (tf.a_theta2 + d.delta_e_max / d.e_theta_max * tf.a_theta3.abs()).sqrt();
        let kd_theta = (2.0 * d.zeta_theta * omega_theta - tf.a_theta1) / tf.a_theta3;
        let k_theta_dc = kp_theta * tf.a_theta3 / (tf.a_theta2 + kp_theta * tf.a_theta3);
        // Altitude.
        let omega_h = omega_theta / d.w_h;
        let ki_h = omega_h * omega_h / (k_theta_dc * va);
        let kp_h = 2.0 * d.zeta_h * omega_h / (k_theta_dc * va);
        // Airspeed with throttle (per unit σ).
        let dt = trim.controls.delta_t;
        if dt < 0.02 {
            return Err(Error::invalid(
                "operating_point",
                format!("the trim throttle {dt:.3} leaves no throttle authority (a_V2 ≈ 0)"),
            ));
        }
        let a_v_sigma = tf.a_v2 / (2.0 * dt);
        let ki_v = d.omega_v * d.omega_v / a_v_sigma;
        let kp_v = (2.0 * d.zeta_v * d.omega_v - tf.a_v1) / a_v_sigma;
        // Airspeed with pitch.
        let omega_v2 = omega_h / d.w_v2;
        let ki_v2 = -omega_v2 * omega_v2 / (k_theta_dc * g);
        let kp_v2 = (tf.a_v1 - 2.0 * d.zeta_v2 * omega_v2) / (k_theta_dc * g);
        let sigma = dt * dt;
        let set = PidGainSet {
            roll: PidGains {
                kp: kp_phi,
                ki: 0.0,
                kd: kd_phi,
                tau: d.tau,
                u_min: -limits.delta_a,
                u_max: limits.delta_a,
            },
            course: PidGains {
                kp: kp_chi,
                ki: ki_chi,
                kd: 0.0,
                tau: d.tau,
                u_min: -big,
                u_max: big,
            },
            pitch: PidGains {
                kp: kp_theta,
                ki: 0.0,
                kd: kd_theta,
                tau: d.tau,
                u_min: -big,
                u_max: big,
            },
            altitude: PidGains {
                kp: kp_h,
                ki: ki_h,
                kd: 0.0,
                tau: d.tau,
                u_min: -big,
                u_max: big,
            },
            airspeed_throttle: PidGains {
                kp: kp_v,
                ki: ki_v,
                kd: 0.0,
                tau: d.tau,
                u_min: -sigma,
                u_max: 1.0 - sigma,
            },
            airspeed_pitch: PidGains {
                kp: kp_v2,
                ki: ki_v2,
                kd: 0.0,
                tau: d.tau,
                u_min: -big,
                u_max: big,
            },
            omega_phi,
            omega_chi,
            omega_theta,
            k_theta_dc,
            omega_h,
            omega_v: d.omega_v,
            omega_v2,
            a_v_sigma,
        };
        for (name, gains) in [
            ("roll", &set.roll),
            ("course", &set.course),
            ("pitch", &set.pitch),
            ("altitude", &set.altitude),
            ("airspeed_throttle", &set.airspeed_throttle),
            ("airspeed_pitch", &set.airspeed_pitch),
        ] {
            gains
                .validate()
                .map_err(|e| Error::Numerical(format!("PID design gave bad {name} gains: {e}")))?;
        }
        Ok(set)
    }
}

/// A list of eigenvalues (re, im).
pub type Eigenvalues = Vec<(f64, f64)>;

/// Eigenvalues (re, im) of the designed closed loops on the linear models.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct ClosedLoops {
    /// Lateral loop (5 states + integrators).
    pub lateral: Vec<(f64, f64)>,
    /// Longitudinal loop (5 states + integrators).
    pub longitudinal: Vec<(f64, f64)>,
}

impl ClosedLoops {
    /// Largest real part over both loops.
    pub fn max_real(&self) -> f64 {
        self.lateral
            .iter()
            .chain(&self.longitudinal)
            .map(|e| e.0)
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

fn eigenvalues(m: &DMatrix<f64>) -> Vec<(f64, f64)> {
    m.complex_eigenvalues().iter().map(|c| (c.re, c.im)).collect()
}

// `!(re < 0)` on purpose: a NaN eigenvalue must count as unstable.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn require_stable(what: &str, eig: &[(f64, f64)]) -> Result<()> {
    match eig.iter().find(|e| !(e.0 < 0.0)) {
        Some(e) => Err(Error::Numerical(format!(
            "the {what} closed loop is not stable: eigenvalue {:.4} {:+.4}i",
            e.0, e.1
        ))),
        None => Ok(()),
    }
}

/// Appends integrator states ẋ_I = C x to (A, B): returns ([A 0; C 0], [B; 0]).
fn augment(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, m, k) = (a.nrows(), b.ncols(), c.nrows());
    let mut aa = DMatrix::zeros(n + k, n + k);
    aa.view_mut((0, 0), (n, n)).copy_from(a);
    aa.view_mut((n, 0), (k, n)).copy_from(c);
    let mut bb = DMatrix::zeros(n + k, m);
    bb.view_mut((0, 0), (n, m)).copy_from(b);
    (aa, bb)
}

/// Lateral model in tracking coordinates (v, p, r, φ, χ): the similarity transform z = T x
/// whose last row is the linearized course of the full model,
/// δχ = (ṗn* δṗe − ṗe* δṗn)/V_g*² with δṗn, δṗe the position-rate rows of the 12-state
/// Jacobian. It is ψ + v/V* − (w*/V*) φ at a level trim: with α* ≠ 0, banking tilts the
/// body z axis and with it the w component of the velocity sideways.
fn lateral_tracking(lin: &Linearization) -> (DMatrix<f64>, DMatrix<f64>) {
    let ss = lin.lateral();
    let idx = |name: &str| lin.state_names.iter().position(|n| *n == name);
    let x = &lin.trim.state;
    let ground = crate::dynamics::models::six_dof::rotation_from_euler(x.phi, x.theta, x.psi)
        * nalgebra::Vector3::new(x.u, x.v, x.w);
    let (vn, ve) = (ground.x, ground.y);
    let vg2 = (vn * vn + ve * ve).max(1e-6);
    let mut t = DMatrix::<f64>::identity(5, 5);
    if let (Some(i_n), Some(i_e)) = (idx("pn"), idx("pe")) {
        for (j, name) in ["v", "p", "r", "phi", "psi"].iter().enumerate() {
            if let Some(col) = idx(name) {
                t[(4, j)] = (vn * lin.a[(i_e, col)] - ve * lin.a[(i_n, col)]) / vg2;
            }
        }
    }
    let t_inv = t.clone().try_inverse().unwrap_or_else(|| DMatrix::identity(5, 5));
    (&t * &ss.a * &t_inv, &t * &ss.b)
}

/// Longitudinal model in coordinates (V_a, α, q, θ, h) with the throttle-square input σ:
/// z = T x, B_σ = B_δt / (2δt*).
fn longitudinal_tracking(lin: &Linearization) -> (DMatrix<f64>, DMatrix<f64>) {
    let ss = lin.longitudinal();
    let va = lin.trim.target.va;
    let (s, c) = lin.trim.alpha.sin_cos();
    let mut t = DMatrix::<f64>::identity(5, 5);
    t[(0, 0)] = c;
    t[(0, 1)] = s;
    t[(1, 0)] = -s / va;
    t[(1, 1)] = c / va;
    let t_inv = t.clone().try_inverse().unwrap_or_else(|| DMatrix::identity(5, 5));
    let mut b = ss.b.clone();
    let dt = lin.trim.controls.delta_t.max(1e-6);
    for i in 0..5 {
        b[(i, 1)] /= 2.0 * dt;
    }
    (&t * &ss.a * &t_inv, &t * &b)
}

/// A designed autopilot of either family: one `update` per sample.
pub trait Autopilot {
    /// Controls for one sample (unsaturated by the airframe; the laws keep their own
    /// limits). Allocation-free.
    fn update(&mut self, flight: &Flight, commands: &Commands) -> Controls;
    /// Clears integrators and filters.
    fn reset(&mut self);
    /// Eigenvalues of the designed closed loops.
    fn closed_loops(&self) -> &ClosedLoops;
    /// The trim the design is built on.
    fn schedule(&self) -> &TrimSchedule;
}

/// The PID autopilot: successive loop closure on the longitudinal axis (pitch, altitude,
/// airspeed-throttle loops with the book's gains), and the lateral LQR law.
///
/// **Why not the book's lateral loops.** The Zagi of Table E.1 is directionally unstable
/// (C_nβ = −0.0004 < 0) and has no rudder; the bare airframe is stable only through the
/// roll–sideslip coupling (dihedral C_ℓβ), which lets the wing drop and turn the flight
/// path after the nose. A stiff roll-attitude loop (the book's inner loop) removes that
/// coupling: with φ held, the (v, r) pair diverges with λ ≈ +0.40 1/s at 15 m/s. The course
/// loop on top does not recover it for any design tried (W_χ 2–40, e_φmax 15–360°, with
/// sideslip-to-roll or yaw-rate feedback added): the book design's lateral loop keeps a
/// real eigenvalue ≈ +0.46 1/s ([`PidAutopilot::book_lateral_eigenvalues`]). The LQR
/// solution stabilizes it with a structure no successive-loop design has: a yaw damper
/// through the adverse aileron yaw (δa ≈ +7.8 r) with a weak, *positive* roll feedback. The
/// book's roll and course gains are still computed ([`PidGainSet::roll`],
/// [`PidGainSet::course`]) for reference.
#[derive(Debug, Clone)]
pub struct PidAutopilot {
    /// Design choices.
    pub design: PidDesign,
    /// Computed gains.
    pub gains: PidGainSet,
    /// The lateral law (LQR; see above).
    pub lateral: LateralLqr,
    /// Eigenvalues of the book's lateral successive-loop design (roll + course PI) on the
    /// linear model: at least one is unstable for the Zagi.
    pub book_lateral_eigenvalues: Vec<(f64, f64)>,
    schedule: TrimSchedule,
    limits: SurfaceLimits,
    closed: ClosedLoops,
    pitch: Pid,
    altitude: Pid,
    airspeed: Pid,
}

/// Trim and linearize an airframe at an operating point.
pub fn operating_point(model: &SixDof, target: &TrimTarget) -> Result<Linearization> {
    let trim = trim_six_dof(model, target)?;
    Ok(linearize(model, &trim))
}

impl PidAutopilot {
    /// Designs the PID autopilot at `target` for the sample time `dt`.
    pub fn new(model: &SixDof, target: &TrimTarget, design: PidDesign, dt: f64) -> Result<PidAutopilot> {
        let lin = operating_point(model, target)?;
        Self::from_linearization(&lin, design, dt)
    }

    /// Designs from an existing trim and linearization (default lateral weights).
    pub fn from_linearization(lin: &Linearization, design: PidDesign, dt: f64) -> Result<PidAutopilot> {
        Self::with_lateral(lin, design, &LqrDesign::default(), dt)
    }

    /// Designs with the lateral law's weights taken from `lateral`.
    pub fn with_lateral(lin: &Linearization, design: PidDesign, lateral: &LqrDesign, dt: f64) -> Result<PidAutopilot> {
        let af = &lin.airframe;
        let tf = lin.transfer_functions();
        let gains = PidGainSet::design(af, &tf, &lin.trim, &design)?;
        let lateral = LateralLqr::design(lin, lateral, dt)?;
        let (book_lateral_eigenvalues, longitudinal) = Self::closed_loops_of(lin, &gains)?;
        let closed = ClosedLoops {
            lateral: lateral.eigenvalues.clone(),
            longitudinal,
        };
        let mk = |g: PidGains| Pid::new(g, dt).map(|p| p.with_anti_windup(design.anti_windup));
        Ok(PidAutopilot {
            design,
            gains,
            lateral,
            book_lateral_eigenvalues,
            schedule: TrimSchedule::new(af, &lin.trim),
            limits: SurfaceLimits::new(af, design.delta_a_max),
            closed,
            pitch: mk(gains.pitch)?,
            altitude: mk(gains.altitude)?,
            airspeed: mk(gains.airspeed_throttle)?,
        })
    }

    /// The PID loops closed on the 5-state linear models (derivative from the measured
    /// rates, continuous-time integrators): the book's lateral design (v, p, r, φ, χ, ∫χ̃)
    /// with the roll and course loops (returned, not required stable: it is not flown), and
    /// the longitudinal loop (V, α, q, θ, h, ∫h̃, ∫Ṽ) with the pitch, altitude and
    /// airspeed-throttle loops (required stable).
    fn closed_loops_of(lin: &Linearization, g: &PidGainSet) -> Result<(Eigenvalues, Eigenvalues)> {
        // Lateral: χ = ψ + v/V. δa = k_pφ(k_pχ(−χ) + k_iχ I − φ) − k_dφ p; İ = −χ.
        let (a, b) = lateral_tracking(lin);
        let mut c = DMatrix::zeros(1, 5);
        c[(0, 4)] = -1.0;
        let (aa, bb) = augment(&a, &b, &c);
        let (kp_phi, kd_phi) = (g.roll.kp, g.roll.kd);
        let mut k = DMatrix::zeros(1, 6);
        k[(0, 1)] = kd_phi;
        k[(0, 3)] = kp_phi;
        k[(0, 4)] = kp_phi * g.course.kp;
        k[(0, 5)] = -kp_phi * g.course.ki;
        let lateral = eigenvalues(&(&aa - &bb * &k));
        // Longitudinal in (V, α, q, θ, h): θ_c = k_ph(−h) + k_ih I_h, δe = k_pθ(θ_c − θ) − k_dθ q,
        // σ = k_pV(−V) + k_iV I_V; İ_h = −h, İ_V = −V.
        let (a, b) = longitudinal_tracking(lin);
        let mut c = DMatrix::zeros(2, 5);
        c[(0, 4)] = -1.0;
        c[(1, 0)] = -1.0;
        let (aa, bb) = augment(&a, &b, &c);
        let mut k = DMatrix::zeros(2, 7);
        let kpt = g.pitch.kp;
        k[(0, 2)] = g.pitch.kd;
        k[(0, 3)] = kpt;
        k[(0, 4)] = kpt * g.altitude.kp;
        k[(0, 5)] = -kpt * g.altitude.ki;
        k[(1, 0)] = g.airspeed_throttle.kp;
        k[(1, 6)] = -g.airspeed_throttle.ki;
        let longitudinal = eigenvalues(&(&aa - &bb * &k));
        require_stable("PID longitudinal", &longitudinal)?;
        Ok((lateral, longitudinal))
    }
}

impl Autopilot for PidAutopilot {
    fn update(&mut self, f: &Flight, c: &Commands) -> Controls {
        let s = &self.schedule;
        let delta_a = self.lateral.update(f, c);
        // Longitudinal: altitude → pitch → elevator; airspeed → throttle.
        let va = f.va.max(1.0);
        let (alpha_ff, delta_e_ff) = s.at(va);
        let gamma_c = (c.climb_rate / va).clamp(-0.5, 0.5).asin();
        let theta_ff = alpha_ff + gamma_c;
        let e_h = c.altitude - f.h;
        self.altitude.gains.u_min = c.pitch_min - theta_ff;
        self.altitude.gains.u_max = c.pitch_max - theta_ff;
        let gate = self.design.anti_windup == AntiWindup::None;
        let theta_c = theta_ff + self.altitude.update(e_h, 0.0, gate || e_h.abs() < 10.0);
        let de_lim = self.limits.delta_e;
        self.pitch.gains.u_min = -de_lim - delta_e_ff;
        self.pitch.gains.u_max = de_lim - delta_e_ff;
        let delta_e = delta_e_ff + self.pitch.update_with_rate(theta_c - f.theta, f.q, 0.0, false);
        let delta_t = if c.throttle_cut {
            // Flare: throttle at idle, integrator held for a later go-around.
            self.airspeed.update(0.0, 0.0, false);
            0.0
        } else {
            let sigma_ff = s.sigma_for_climb(c.climb_rate, va).clamp(0.0, 1.0);
            self.airspeed.gains.u_min = -sigma_ff;
            self.airspeed.gains.u_max = 1.0 - sigma_ff;
            let e_v = c.airspeed - f.va;
            let sigma = sigma_ff + self.airspeed.update(e_v, 0.0, gate || e_v.abs() < 5.0);
            sigma.clamp(0.0, 1.0).sqrt()
        };
        Controls {
            delta_e,
            delta_a,
            delta_t,
        }
    }

    fn reset(&mut self) {
        for pid in [&mut self.pitch, &mut self.altitude, &mut self.airspeed] {
            pid.reset();
        }
        self.lateral.reset();
    }

    fn closed_loops(&self) -> &ClosedLoops {
        &self.closed
    }

    fn schedule(&self) -> &TrimSchedule {
        &self.schedule
    }
}

/// Bryson's maximum deviations of the LQR designs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LqrDesign {
    /// Lateral, course tracking: v (m/s), p (rad/s), r (rad/s), φ (rad), χ̃ (rad), ∫χ̃ (rad s).
    pub lateral_max: [f64; 6],
    /// Lateral, path tracking: v (m/s), p (rad/s), r (rad/s), φ (rad), χ̃ (rad) from the
    /// path's course, e_y (m), ∫e_y (m s).
    pub path_max: [f64; 7],
    /// Cross-track error beyond which the path law holds an intercept (e_y is clamped), m.
    pub path_capture: f64,
    /// Cross-track error beyond which ∫e_y is frozen, m.
    pub path_integrate: f64,
    /// Aileron δa, rad.
    pub delta_a_max: f64,
    /// Longitudinal: Ṽ (m/s), α̃ (rad), q (rad/s), θ̃ (rad), h̃ (m), ∫h̃ (m s), ∫Ṽ (m).
    pub longitudinal_max: [f64; 7],
    /// Elevator δe (rad) and throttle square σ.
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
}

impl Default for LqrDesign {
    /// Lateral: v 3 m/s, p 1 rad/s, r 1 rad/s, φ 30°, χ̃ 3°, ∫χ̃ 100° s; δa 0.25 rad (a
    /// tighter course weight than 3° or a heavier integral weight than 100° s gave slow
    /// limit cycles in the orbit; looser ones a radius error of 4–9 m). Path: v 3 m/s,
    /// p 1 rad/s, r 1 rad/s, φ 30°, χ̃ 10°, e_y 10 m, ∫e_y 1000 m s, e_y clamped at 15 m,
    /// integrated within 5 m (on 30–100 dispersed calm-air approaches with wind up to
    /// 4 m/s, e_y weights of 1–5 m failed 23–93 % of them, mostly on roll — past 45° in the
    /// capture —, 7 m 5–7 %, 10–20 m 0–3 %). Wind estimate τ_w = 2 s.
    /// Longitudinal: Ṽ 1 m/s, α̃ 0.1 rad, q 1 rad/s, θ̃ 15°, h̃ 1.5 m, ∫h̃ 3 m s, ∫Ṽ 5 m;
    /// δe 0.2 rad, σ 0.3. Integrators run within 20°, 10 m and 5 m/s.
    fn default() -> Self {
        LqrDesign {
            lateral_max: [
                3.0,
                1.0,
                1.0,
                30f64.to_radians(),
                3f64.to_radians(),
                100f64.to_radians(),
            ],
            path_max: [3.0, 1.0, 1.0, 30f64.to_radians(), 10f64.to_radians(), 10.0, 1000.0],
            path_capture: 15.0,
            path_integrate: 5.0,
            delta_a_max: 0.25,
            longitudinal_max: [1.0, 0.1, 1.0, 15f64.to_radians(), 1.5, 3.0, 5.0],
            longitudinal_input_max: [0.2, 0.3],
            chi_integrate: 20f64.to_radians(),
            h_integrate: 10.0,
            v_integrate: 5.0,
            anti_windup: true,
            wind_time_constant: 2.0,
        }
    }
}

/// The lateral LQR law with integral action on the course (module docs), shared by both
/// autopilots: the book's lateral successive loop closure is unstable on this airframe
/// (see [`PidAutopilot`]).
#[derive(Debug, Clone)]
pub struct LateralLqr {
    /// Gain row K (1×6) on (v, p, r, φ, χ̃, ∫χ̃): course tracking.
    pub k: [f64; 6],
    /// Gain row K (1×7) on (v, p, r, φ, χ̃, e_y, ∫e_y): path tracking.
    pub k_path: [f64; 7],
    /// Closed-loop eigenvalues (re, im) of the course law.
    pub eigenvalues: Vec<(f64, f64)>,
    /// Closed-loop eigenvalues (re, im) of the path law.
    pub path_eigenvalues: Vec<(f64, f64)>,
    path_capture: f64,
    path_integrate: f64,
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
}

impl LateralLqr {
    /// Designs the law on the lateral model of `lin` (Bryson weights of `design`).
    pub fn design(lin: &Linearization, design: &LqrDesign, dt: f64) -> Result<LateralLqr> {
        require_positive("dt", dt)?;
        let (a, b) = lateral_tracking(lin);
        let mut c = DMatrix::zeros(1, 5);
        c[(0, 4)] = 1.0;
        let (aa, bb) = augment(&a, &b, &c);
        let q = bryson(&design.lateral_max)?;
        let r = bryson(&[design.delta_a_max])?;
        let sol = lqr(&aa, &bb, &q, &r)?;
        let course_eigenvalues = eigenvalues(&(&aa - &bb * &sol.k));
        require_stable("LQR lateral", &course_eigenvalues)?;
        let mut k = [0.0; 6];
        for (j, kj) in k.iter_mut().enumerate() {
            *kj = sol.k[(0, j)];
        }
        if k[3].abs() < 1e-9 {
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
        let path = lqr(&aap, &bbp, &bryson(&design.path_max)?, &r)?;
        let path_eigenvalues = eigenvalues(&(&aap - &bbp * &path.k));
        require_stable("LQR lateral path", &path_eigenvalues)?;
        let mut k_path = [0.0; 7];
        for (j, kj) in k_path.iter_mut().enumerate() {
            *kj = path.k[(0, j)];
        }
        let x = &lin.trim.state;
        Ok(LateralLqr {
            k,
            k_path,
            eigenvalues: course_eigenvalues,
            path_eigenvalues,
            path_capture: design.path_capture,
            path_integrate: design.path_integrate,
            path_integrator: 0.0,
            delta_a_max: SurfaceLimits::new(&lin.airframe, design.delta_a_max).delta_a,
            chi_integrate: design.chi_integrate,
            anti_windup: design.anti_windup,
            gravity: lin.airframe.gravity,
            dt,
            trim_v: x.v,
            trim_p: x.p,
            trim_r: x.r,
            trim_phi: lin.trim.phi,
            trim_delta_a: lin.trim.controls.delta_a,
            protect_kp: design.delta_a_max / 15f64.to_radians(),
            protect_kd: 0.1 * design.delta_a_max / 15f64.to_radians(),
            integrator: 0.0,
            wind: (design.wind_time_constant > 0.0).then(|| WindEstimate::new(design.wind_time_constant, dt)),
        })
    }

    /// The course integrator ∫χ̃, rad s.
    pub fn integrator(&self) -> f64 {
        self.integrator
    }

    /// Clears the integrators and the wind estimate.
    pub fn reset(&mut self) {
        self.integrator = 0.0;
        self.path_integrator = 0.0;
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
        let v_air = match self.wind.as_mut() {
            Some(w) => w.update(f).y,
            None => va * f.beta.sin(),
        };
        let da_lqr = match c.path {
            Some(track) => {
                let kp = &self.k_path;
                let e_y = track.cross_track.clamp(-self.path_capture, self.path_capture);
                -kp[0] * v_air
                    - kp[1] * f.p
                    - kp[2] * f.r
                    - kp[3] * f.phi
                    - kp[4] * wrap_angle(f.course - track.course)
                    - kp[5] * e_y
                    - kp[6] * self.path_integrator
            }
            None => {
                da_ref
                    - k[0] * (v_air - v_ref)
                    - k[1] * (f.p - p_ref)
                    - k[2] * (f.r - r_ref)
                    - k[3] * (f.phi - phi_ff)
                    - k[4] * e_chi
                    - k[5] * self.integrator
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
    pub k_longitudinal: [[f64; 7]; 2],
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
        let q = bryson(&design.longitudinal_max)?;
        let r = bryson(&design.longitudinal_input_max)?;
        let lon = lqr(&aa, &bb, &q, &r)?;
        let longitudinal = eigenvalues(&(&aa - &bb * &lon.k));
        require_stable("LQR longitudinal", &longitudinal)?;
        let mut k_longitudinal = [[0.0; 7]; 2];
        for (i, row) in k_longitudinal.iter_mut().enumerate() {
            for (j, k) in row.iter_mut().enumerate() {
                *k = lon.k[(i, j)];
            }
        }
        if k_longitudinal[0][3].abs() < 1e-9 {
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
            limits: SurfaceLimits::new(af, design.delta_a_max),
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
        let e_alpha = f.alpha - alpha_ff;
        let turning = c.course_rate != 0.0 && self.trim_phi != 0.0 && (c.course_rate > 0.0) == (self.trim_phi > 0.0);
        let q_ref = if turning { self.trim_q } else { 0.0 };
        let int_v = if c.throttle_cut { 0.0 } else { self.int_v };
        let row = &k[0];
        let theta_dem_raw = theta_ref - (row[4] * e_h + row[5] * self.int_h) / row[3];
        let theta_dem = theta_dem_raw.clamp(c.pitch_min, c.pitch_max);
        let de_unsat = delta_e_ff
            - row[0] * e_v
            - row[1] * e_alpha
            - row[2] * (f.q - q_ref)
            - row[3] * (f.theta - theta_dem)
            - row[6] * int_v;
        let de_lim = self.limits.delta_e;
        let delta_e = de_unsat.clamp(-de_lim, de_lim);
        let row = &k[1];
        let (delta_t, thr_free) = if c.throttle_cut {
            (0.0, false)
        } else {
            let sigma_ff = s.sigma_for_climb(c.climb_rate, va);
            let sigma_unsat = sigma_ff
                - row[0] * e_v
                - row[1] * e_alpha
                - row[2] * (f.q - q_ref)
                - row[3] * (f.theta - theta_ref)
                - row[4] * e_h.clamp(-d.h_integrate, d.h_integrate)
                - row[5] * self.int_h
                - row[6] * self.int_v;
            let sigma = sigma_unsat.clamp(0.0, 1.0);
            (sigma.sqrt(), sigma == sigma_unsat)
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

    fn closed_loops(&self) -> &ClosedLoops {
        &self.closed
    }

    fn schedule(&self) -> &TrimSchedule {
        &self.schedule
    }
}

/// Either autopilot, built by kind.
// Both variants are about 1 kB; boxing would add an indirection to every step for nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum AnyAutopilot {
    /// PID.
    Pid(PidAutopilot),
    /// LQR.
    Lqr(LqrAutopilot),
}

impl AnyAutopilot {
    /// Designs the autopilot of `kind` at `target` with default design choices.
    pub fn new(kind: ControllerKind, model: &SixDof, target: &TrimTarget, dt: f64) -> Result<AnyAutopilot> {
        Self::with_designs(kind, model, target, &PidDesign::default(), &LqrDesign::default(), dt)
    }

    /// Designs the autopilot of `kind` at `target` with the given design choices (the PID
    /// autopilot's lateral law uses `lqr`'s lateral weights).
    pub fn with_designs(
        kind: ControllerKind,
        model: &SixDof,
        target: &TrimTarget,
        pid: &PidDesign,
        lqr: &LqrDesign,
        dt: f64,
    ) -> Result<AnyAutopilot> {
        let lin = operating_point(model, target)?;
        Ok(match kind {
            ControllerKind::Pid => AnyAutopilot::Pid(PidAutopilot::with_lateral(&lin, *pid, lqr, dt)?),
            ControllerKind::Lqr => AnyAutopilot::Lqr(LqrAutopilot::from_linearization(&lin, *lqr, dt)?),
        })
    }

    fn inner(&mut self) -> &mut dyn Autopilot {
        match self {
            AnyAutopilot::Pid(a) => a,
            AnyAutopilot::Lqr(a) => a,
        }
    }

    fn inner_ref(&self) -> &dyn Autopilot {
        match self {
            AnyAutopilot::Pid(a) => a,
            AnyAutopilot::Lqr(a) => a,
        }
    }
}

impl Autopilot for AnyAutopilot {
    fn update(&mut self, flight: &Flight, commands: &Commands) -> Controls {
        self.inner().update(flight, commands)
    }
    fn reset(&mut self) {
        self.inner().reset()
    }
    fn closed_loops(&self) -> &ClosedLoops {
        self.inner_ref().closed_loops()
    }
    fn schedule(&self) -> &TrimSchedule {
        self.inner_ref().schedule()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn targets() -> Vec<TrimTarget> {
        vec![
            TrimTarget::straight(12.0, 0.0),
            TrimTarget::straight(13.0, -4f64.to_radians()),
            TrimTarget::straight(15.0, 0.0),
            TrimTarget {
                va: 15.0,
                gamma: 0.0,
                radius: 100.0,
            },
            TrimTarget {
                va: 15.0,
                gamma: 0.1,
                radius: 100.0,
            },
        ]
    }

    #[test]
    fn every_designed_closed_loop_is_stable() {
        let model = SixDof::new(Airframe::zagi());
        for target in targets() {
            let pid = PidAutopilot::new(&model, &target, PidDesign::default(), 0.01).unwrap();
            let lqr = LqrAutopilot::new(&model, &target, LqrDesign::default(), 0.01).unwrap();
            for (name, loops) in [("pid", pid.closed_loops()), ("lqr", lqr.closed_loops())] {
                assert_eq!(loops.lateral.len(), 6, "{name}");
                assert_eq!(loops.longitudinal.len(), 7, "{name}");
                assert!(
                    loops.max_real() < -1e-3,
                    "{name} at {target:?}: max Re = {}",
                    loops.max_real()
                );
            }
            for (name, law) in [("pid", &pid.lateral), ("lqr", &lqr.lateral)] {
                assert_eq!(law.path_eigenvalues.len(), 7, "{name}");
                let worst = law
                    .path_eigenvalues
                    .iter()
                    .map(|e| e.0)
                    .fold(f64::NEG_INFINITY, f64::max);
                assert!(worst < -1e-3, "{name} path law at {target:?}: max Re = {worst}");
            }
        }
    }

    #[test]
    fn the_books_lateral_loop_closure_is_unstable_on_the_zagi() {
        // The reason the PID autopilot flies the lateral LQR law (see `PidAutopilot`).
        let model = SixDof::new(Airframe::zagi());
        for target in targets() {
            let pid = PidAutopilot::new(&model, &target, PidDesign::default(), 0.01).unwrap();
            let worst = pid
                .book_lateral_eigenvalues
                .iter()
                .map(|e| e.0)
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(worst > 0.1, "{target:?}: {worst}");
        }
    }

    #[test]
    fn pid_gains_follow_the_book_formulas() {
        let model = SixDof::new(Airframe::zagi());
        let lin = operating_point(&model, &TrimTarget::straight(13.0, -4f64.to_radians())).unwrap();
        let tf = lin.transfer_functions();
        let d = PidDesign::default();
        let g = PidGainSet::design(&lin.airframe, &tf, &lin.trim, &d).unwrap();
        let wn_phi = (tf.a_phi2 * d.delta_a_max / d.e_phi_max).sqrt();
        assert!((g.omega_phi - wn_phi).abs() < 1e-12);
        assert!((g.roll.kd - (2.0 * d.zeta_phi * wn_phi - tf.a_phi1) / tf.a_phi2).abs() < 1e-12);
        // Nose-up needs negative elevator: k_pθ and k_dθ are negative, K_θDC in (0, 1).
        assert!(g.pitch.kp < 0.0 && g.pitch.kd < 0.0);
        assert!(g.k_theta_dc > 0.0 && g.k_theta_dc < 1.0);
        assert!((g.omega_h - g.omega_theta / d.w_h).abs() < 1e-12);
        assert!((g.altitude.ki - g.omega_h.powi(2) / (g.k_theta_dc * 13.0)).abs() < 1e-12);
        assert!(g.airspeed_throttle.kp > 0.0 && g.airspeed_throttle.ki > 0.0);
        assert!(g.airspeed_pitch.kp < 0.0 && g.airspeed_pitch.ki < 0.0);
    }

    #[test]
    fn trim_schedule_reproduces_the_trim_and_moves_the_right_way() {
        let model = SixDof::new(Airframe::zagi());
        let lin = operating_point(&model, &TrimTarget::straight(13.0, 0.0)).unwrap();
        let s = TrimSchedule::new(&lin.airframe, &lin.trim);
        let (a, d) = s.at(13.0);
        assert!((a - lin.trim.alpha).abs() < 1e-12 && (d - lin.trim.controls.delta_e).abs() < 1e-12);
        // Against the 11 m/s trim: the schedule is within 0.02 rad of both.
        let t11 = trim_six_dof(&model, &TrimTarget::straight(11.0, 0.0)).unwrap();
        let (a, d) = s.at(11.0);
        assert!((a - t11.alpha).abs() < 0.02, "{a} vs {}", t11.alpha);
        assert!(
            (d - t11.controls.delta_e).abs() < 0.02,
            "{d} vs {}",
            t11.controls.delta_e
        );
        assert!((s.sigma_for_climb(0.0, 13.0) - s.sigma).abs() < 1e-12);
    }

    #[test]
    fn an_unflyable_operating_point_is_an_error() {
        let model = SixDof::new(Airframe::zagi());
        assert!(PidAutopilot::new(
            &model,
            &TrimTarget::straight(12.0, -6f64.to_radians()),
            PidDesign::default(),
            0.01
        )
        .is_err());
        assert!(LqrAutopilot::new(&model, &TrimTarget::straight(5.0, 0.0), LqrDesign::default(), 0.01).is_err());
        assert!(PidAutopilot::new(&model, &TrimTarget::straight(13.0, 0.0), PidDesign::default(), 0.0).is_err());
    }
}
