//! The PID autopilot (successive loop closure), designed from the linear model.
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

use nalgebra::DMatrix;

use crate::analysis::linearize::{Linearization, TransferFunctions};
use crate::analysis::trim::{SixDofTrim, TrimTarget};
use crate::control::actuated::{closed_loop_through, least_damping, InputDynamics};
use crate::control::autopilot::{design_accessors, Autopilot};
use crate::control::commands::Commands;
use crate::control::design::{
    augment, eigenvalues, lateral_tracking, longitudinal_tracking, operating_point, require_stable, ClosedLoops,
};
use crate::control::lqr_autopilot::{LateralLqr, LqrDesign};
use crate::control::pid::{AntiWindup, Pid, PidGains};
use crate::control::schedule::{SurfaceLimits, TrimSchedule, AILERON_AUTHORITY, ELEVATOR_AUTHORITY};
use crate::control::Flight;
use crate::dynamics::actuators::ActuatorConfig;
use crate::dynamics::models::six_dof::{Controls, SixDof};
use crate::dynamics::params::Airframe;
use crate::error::{require_positive, Error, Result};

/// Design choices of the PID autopilot (autopilot.md table; the gains follow from them
/// through the book's formulas).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PidDesign {
    /// Aileron authority used by the roll loop, as a fraction of the elevon limit
    /// (δa_max = `aileron_authority` × elevon limit, rad).
    pub aileron_authority: f64,
    /// Roll error that commands δa_max, rad.
    pub e_phi_max: f64,
    /// Roll-loop damping ζ_φ.
    pub zeta_phi: f64,
    /// Bandwidth separation roll/course W_χ (> 5 in the book).
    pub w_chi: f64,
    /// Course-loop damping ζ_χ.
    pub zeta_chi: f64,
    /// Elevator authority used by the pitch loop, as a fraction of the elevon limit
    /// (δe_max = `elevator_authority` × elevon limit, rad).
    pub elevator_authority: f64,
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

impl PidDesign {
    /// δa_max on `af`, rad.
    pub fn delta_a_max(&self, af: &Airframe) -> f64 {
        self.aileron_authority * af.elevon_limit
    }

    /// δe_max on `af`, rad.
    pub fn delta_e_max(&self, af: &Airframe) -> f64 {
        self.elevator_authority * af.elevon_limit
    }
}

impl Default for PidDesign {
    /// δa_max = [`AILERON_AUTHORITY`] of the elevon limit (0.25 rad, 14°, on the Zagi; each
    /// elevon keeps ≥ 0.25 rad for pitch at its approach trim),
    /// e_φmax = 15°, ζ_φ = 0.9; W_χ = 8, ζ_χ = 1; δe_max = [`ELEVATOR_AUTHORITY`] of the
    /// elevon limit (0.2 rad on the Zagi), e_θmax = 10°,
    /// ζ_θ = 0.8; W_h = 12, ζ_h = 1; ω_nV = 0.8 rad/s, ζ_V = 1; W_V2 = 2, ζ_V2 = 1;
    /// τ = 0.05 s; back-calculation.
    fn default() -> Self {
        PidDesign {
            aileron_authority: AILERON_AUTHORITY,
            e_phi_max: 15f64.to_radians(),
            zeta_phi: 0.9,
            w_chi: 8.0,
            zeta_chi: 1.0,
            elevator_authority: ELEVATOR_AUTHORITY,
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

/// The altitude-loop separations W_h that [`PidDesign::for_actuators`] tries: from the
/// book's 5–15 to 40 (an altitude bandwidth no slower than ω_θ/40 ≈ 0.3 rad/s here).
pub const ALTITUDE_SEPARATIONS: [f64; 8] = [8.0, 12.0, 16.0, 20.0, 25.0, 30.0, 35.0, 40.0];
/// The airspeed-throttle bandwidths ω_nV (rad/s) that [`PidDesign::for_actuators`] tries.
pub const AIRSPEED_BANDWIDTHS: [f64; 4] = [0.5, 0.8, 1.2, 1.6];

impl PidDesign {
    /// The default design with W_h and ω_nV chosen for the best-damped longitudinal loops
    /// on the linear model flown through `actuators`: the largest least damping ratio
    /// ([`least_damping`]) over [`ALTITUDE_SEPARATIONS`] × [`AIRSPEED_BANDWIDTHS`].
    ///
    /// The book's successive loop closure assumes each outer loop much slower than the
    /// inner one; on the Zagi's approach the default W_h = 12 leaves an altitude–phugoid
    /// pair at ζ ≈ 0.07 (−0.16 ± 2.46i 1/s with the default servos), which servo lag and
    /// gusts excite. The choice here is the design's own: no simulation is involved.
    pub fn for_actuators(lin: &Linearization, actuators: &ActuatorConfig) -> Result<PidDesign> {
        let tf = lin.transfer_functions();
        let mut best: Option<(f64, PidDesign)> = None;
        for w_h in ALTITUDE_SEPARATIONS {
            for omega_v in AIRSPEED_BANDWIDTHS {
                let design = PidDesign {
                    w_h,
                    omega_v,
                    ..PidDesign::default()
                };
                let gains = PidGainSet::design(&lin.airframe, &tf, &lin.trim, &design)?;
                let damping = least_damping(&PidAutopilot::longitudinal_through(lin, &gains, actuators));
                if best.is_none_or(|(b, _)| damping > b) {
                    best = Some((damping, design));
                }
            }
        }
        let (damping, design) = best.expect("the grids are not empty");
        if damping <= 0.0 {
            return Err(Error::Numerical(format!(
                "no PID design of the grid is stable with these actuators (least damping {damping:.3})"
            )));
        }
        Ok(design)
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
        require_positive("aileron_authority", d.aileron_authority)?;
        require_positive("e_phi_max", d.e_phi_max)?;
        require_positive("elevator_authority", d.elevator_authority)?;
        let (delta_a_max, delta_e_max) = (d.delta_a_max(af), d.delta_e_max(af));
        require_positive("e_theta_max", d.e_theta_max)?;
        require_positive("w_chi", d.w_chi)?;
        require_positive("w_h", d.w_h)?;
        require_positive("w_v2", d.w_v2)?;
        require_positive("omega_v", d.omega_v)?;
        let g = af.gravity;
        let va = trim.target.va;
        let vg = va * trim.target.gamma.cos();
        let limits = SurfaceLimits::new(af, delta_a_max);
        let big = 1e9;
        // Roll.
        let kp_phi = delta_a_max / d.e_phi_max * tf.a_phi2.signum();
        let omega_phi = (tf.a_phi2.abs() * delta_a_max / d.e_phi_max).sqrt();
        let kd_phi = (2.0 * d.zeta_phi * omega_phi - tf.a_phi1) / tf.a_phi2;
        // Course.
        let omega_chi = omega_phi / d.w_chi;
        let kp_chi = 2.0 * d.zeta_chi * omega_chi * vg / g;
        let ki_chi = omega_chi * omega_chi * vg / g;
        // Pitch.
        let kp_theta = delta_e_max / d.e_theta_max * tf.a_theta3.signum();
        let omega_theta = (tf.a_theta2 + delta_e_max / d.e_theta_max * tf.a_theta3.abs()).sqrt();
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
        let a_v_sigma = tf.a_v2 / crate::dynamics::aero::thrust_fraction_slope(af, va, dt);
        let ki_v = d.omega_v * d.omega_v / a_v_sigma;
        let kp_v = (2.0 * d.zeta_v * d.omega_v - tf.a_v1) / a_v_sigma;
        // Airspeed with pitch.
        let omega_v2 = omega_h / d.w_v2;
        let ki_v2 = -omega_v2 * omega_v2 / (k_theta_dc * g);
        let kp_v2 = (tf.a_v1 - 2.0 * d.zeta_v2 * omega_v2) / (k_theta_dc * g);
        let sigma = crate::dynamics::aero::thrust_fraction(af, va, dt);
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
            limits: SurfaceLimits::new(af, design.delta_a_max(af)),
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
        let (aa, bb, k) = Self::longitudinal_loop(lin, g);
        let longitudinal = eigenvalues(&(&aa - &bb * &k));
        require_stable("PID longitudinal", &longitudinal)?;
        Ok((lateral, longitudinal))
    }

    /// The longitudinal loops as a state feedback on the linear model in (V, α, q, θ, h)
    /// with the integrators (∫h̃, ∫Ṽ) appended: (A, B, K), inputs (δe, σ).
    /// θ_c = k_ph(−h) + k_ih I_h, δe = k_pθ(θ_c − θ) − k_dθ q, σ = k_pV(−V) + k_iV I_V;
    /// İ_h = −h, İ_V = −V.
    fn longitudinal_loop(lin: &Linearization, g: &PidGainSet) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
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
        (aa, bb, k)
    }

    /// Eigenvalues of the longitudinal loops flown through the servos and motor lag of
    /// `actuators` ([`crate::control::actuated`]).
    pub fn longitudinal_through(lin: &Linearization, g: &PidGainSet, actuators: &ActuatorConfig) -> Eigenvalues {
        let (aa, bb, k) = Self::longitudinal_loop(lin, g);
        let inputs = [InputDynamics::servo(actuators), InputDynamics::throttle(actuators)];
        eigenvalues(&closed_loop_through(&aa, &bb, &k, &inputs))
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
            s.throttle(sigma.clamp(0.0, 1.0), va)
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

    design_accessors!();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::params::DeflectionDrag;

    /// With the servos and motor lag in the model, the book's separations leave a barely
    /// damped altitude–phugoid pair on the approach; the design chosen for the actuators
    /// damps it (least damping ratio 0.066 → 0.51 with the |δe| drag).
    #[test]
    fn the_design_for_actuators_damps_the_altitude_phugoid_pair() {
        let actuators = ActuatorConfig::pyfly();
        for drag in [DeflectionDrag::Linear, DeflectionDrag::Absolute] {
            let model = SixDof::new(Airframe {
                deflection_drag: drag,
                ..Airframe::zagi()
            });
            let lin = operating_point(&model, &TrimTarget::straight(13.0, -4f64.to_radians())).unwrap();
            let tf = lin.transfer_functions();
            let damping = |d: &PidDesign| {
                let g = PidGainSet::design(&lin.airframe, &tf, &lin.trim, d).unwrap();
                let eig = PidAutopilot::longitudinal_through(&lin, &g, &actuators);
                // Airframe, integrators, servo (2) and motor (1) states.
                assert_eq!(eig.len(), 10);
                least_damping(&eig)
            };
            let book = damping(&PidDesign::default());
            let chosen = PidDesign::for_actuators(&lin, &actuators).unwrap();
            let tuned = damping(&chosen);
            assert!(book < 0.1, "{drag:?}: book design {book}");
            assert!(tuned > 0.45, "{drag:?}: chosen design {tuned} ({chosen:?})");
            assert!(ALTITUDE_SEPARATIONS.contains(&chosen.w_h) && AIRSPEED_BANDWIDTHS.contains(&chosen.omega_v));
        }
    }
}
