//! Trim: the states and inputs at which each model flies a commanded steady path
//! (thesis ch. 3; book §5.3).
//!
//! A trim target is an airspeed Va, a flight-path angle γ (+ climbing) and a turn radius R
//! (the radius of the ground track; `f64::INFINITY` for straight flight, R > 0 turns right,
//! R < 0 left). In calm air (Vg = Va) the desired derivative is (book eq. 5.21)
//!
//! ```text
//! ḣ* = Va sin γ,   ψ̇* = Va cos γ / R,   u̇ = v̇ = ẇ = ṗ = q̇ = ṙ = φ̇ = θ̇ = 0.
//! ```
//!
//! ## Closed forms (thesis §3.2)
//! - 2D coordinated flight (eq. 2.16): u1 = 0 and ψ̇ = g tan φ / v = v / R, so
//!   φ = atan(v² / (R g)) (signed with R; φ = 0 when straight).
//! - 2D point mass (eq. 2.8): a_lon = 0, a_lat = v² / R.
//! - 3D point mass (eq. 2.37), cases A–C (straight, level turn, climbing/descending turn):
//!   γ̇ = 0 gives L cos φ = m g cos γ; ψ̇ = L sin φ / (m v cos γ) = v cos γ / R gives
//!   L sin φ = m v² cos²γ / R; v̇ = 0 gives T = D + m g sin γ. Hence
//!
//!   ```text
//!   tan φ = v² cos γ / (R g),   C_L = 2 m g cos γ / (ρ v² S cos φ),
//!   T = ½ρv²S (C_D0 + k C_L²) + m g sin γ.
//!   ```
//!
//!   The thesis (eq. 3.9) writes v ψ̇ = v²/R, i.e. R = v/ψ̇ measured along the flight path,
//!   which gives tan φ = v²/(R g). With the book's R (the ground-track radius, the one the
//!   6-DoF trim and a guidance law use) the extra cos γ appears; both agree when γ = 0.
//!
//! ## 6-DoF (book §5.3, solved numerically)
//! Unknowns z = (α, β, φ, θ, δe, δa, σ) with σ = δt² (see below). The state is built from
//! them (book eqs. 5.22–5.23):
//!
//! ```text
//! (u, v, w) = Va (cos α cos β, sin β, sin α cos β),
//! (p, q, r) = ψ̇* (−sin θ, sin φ cos θ, cos φ cos θ),
//! ```
//!
//! which makes φ̇ = θ̇ = 0 and ψ̇ = ψ̇* hold identically (thesis eq. 2.48). The seven
//! equations u̇ = v̇ = ẇ = ṗ = q̇ = ṙ = 0 and ḣ = Va sin γ are solved for z with the same
//! model the simulator integrates ([`SixDof::euler_derivative`], calm air). The Zagi has no
//! rudder, so the book's 2×2 aileron/rudder inverse does not exist: β and δa both come out
//! of the solve (roll and yaw balance together), as autopilot.md describes.
//!
//! Thrust and propeller torque depend on the throttle only through δt² (thesis eq. 2.60,
//! book eq. 4.19), so the derivative is *affine* in σ = δt². Solving for σ instead of δt
//! removes the fold at δt = 0 (where ∂T/∂δt = 0) and lets the solve run on through σ < 0,
//! where the model is extended exactly by that affine form: a converged σ < 0 means the
//! trim needs more braking than a windmilling propeller gives, and is reported as an
//! infeasible `delta_t` with the signed value −√|σ|.
//!
//! The solver is Newton's method with a central-difference Jacobian, a capped step and a
//! backtracking line search, falling back to Levenberg–Marquardt steps when the Newton
//! step does not reduce ‖F‖. Residuals are scaled to be dimensionless: accelerations by g,
//! angular accelerations by (ℓ/2)/g (ℓ = b for roll and yaw, c for pitch: the tip or
//! leading-edge acceleration in g), and the climb-rate error by Va. Convergence means
//! ‖F‖∞ ≤ [`TOLERANCE`] within [`MAX_ITERATIONS`] iterations. The initial guess is the 3D
//! closed form: φ, α and δe from C_L and C_m = 0, θ from the flight-path equation, σ from
//! thrust = drag + m g sin γ.
//!
//! Controls in the solve are unsaturated; the envelope is checked afterwards, in the order
//! `alpha_stall` (nothing else can fix a wing that cannot lift), `elevon_right` /
//! `elevon_left` (|deflection| > `elevon_limit`), `delta_t` (outside [0, 1]).

use crate::aero;
use crate::error::{require_finite, require_positive, Error, Result};
use crate::integrate::StateVector;
use crate::linearize::central_difference_jacobian;
use crate::models::coordinated_2d;
use crate::models::point_mass_2d;
use crate::models::point_mass_3d::{self, PointMass3d};
use crate::models::six_dof::{rotation_from_euler, Controls, EulerState, SixDof};
use crate::models::{AirMass, Model};
use crate::params::Airframe;

/// The smallest turn radius a target may ask for, m. Tighter turns are outside every
/// model here (the 6-DoF additionally requires |R| to exceed the airframe's span).
pub const MIN_TURN_RADIUS: f64 = 2.0;

/// Convergence tolerance on the scaled residual, ‖F‖∞.
pub const TOLERANCE: f64 = 1e-12;

/// Newton iterations before a trim is declared non-convergent.
pub const MAX_ITERATIONS: usize = 100;

/// Down position of the returned 6-DoF and 3D trim states: 100 m above the ground plane,
/// a reference altitude (the dynamics do not depend on it; ρ is constant).
pub const REFERENCE_PD: f64 = -100.0;

/// A commanded steady flight condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrimTarget {
    /// Airspeed Va, m/s (> 0).
    pub va: f64,
    /// Flight-path angle γ, rad (+ climbing), |γ| < π/2.
    pub gamma: f64,
    /// Radius of the ground track, m: `f64::INFINITY` (either sign) for straight flight,
    /// positive for a right turn, negative for a left turn.
    pub radius: f64,
}

impl TrimTarget {
    /// Straight flight at airspeed `va` and flight-path angle `gamma`.
    pub fn straight(va: f64, gamma: f64) -> Self {
        TrimTarget { va, gamma, radius: f64::INFINITY }
    }

    /// Checks the fields; errors name `va`, `gamma` or `radius`.
    pub fn validate(&self) -> Result<()> {
        require_positive("va", self.va)?;
        require_finite("gamma", self.gamma)?;
        if self.gamma.abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(Error::invalid("gamma", format!("|gamma| must be below pi/2 rad, got {}", self.gamma)));
        }
        if self.radius.is_nan() {
            return Err(Error::invalid("radius", "must not be NaN (use inf for straight flight)"));
        }
        if self.radius.abs() <= MIN_TURN_RADIUS {
            return Err(Error::invalid(
                "radius",
                format!(
                    "|radius| must exceed {MIN_TURN_RADIUS} m (inf for straight flight), got {}",
                    self.radius
                ),
            ));
        }
        Ok(())
    }

    /// Whether the target is straight flight (infinite radius).
    pub fn is_straight(&self) -> bool {
        self.radius.is_infinite()
    }

    /// Desired heading rate ψ̇* = Va cos γ / R, rad/s (0 when straight).
    pub fn turn_rate(&self) -> f64 {
        if self.is_straight() {
            0.0
        } else {
            self.va * self.gamma.cos() / self.radius
        }
    }

    /// Desired climb rate ḣ* = Va sin γ, m/s.
    pub fn climb_rate(&self) -> f64 {
        self.va * self.gamma.sin()
    }
}

/// A 6-DoF trim: the Euler-angle state and inputs that fly the target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SixDofTrim {
    /// The target it flies.
    pub target: TrimTarget,
    /// The trim state: pn = pe = 0, pd = [`REFERENCE_PD`], ψ = 0.
    pub state: EulerState,
    /// The trim inputs (within the airframe's limits).
    pub controls: Controls,
    /// Angle of attack, rad.
    pub alpha: f64,
    /// Sideslip, rad (non-zero in turns: there is no rudder to remove it).
    pub beta: f64,
    /// Roll angle, rad.
    pub phi: f64,
    /// Pitch angle, rad.
    pub theta: f64,
    /// ‖f(x*, u*) − ẋ*‖₂ over every Euler-state derivative except ṗn, ṗe (which depend on
    /// the heading, not on the trim condition).
    pub residual: f64,
    /// Newton iterations used.
    pub iterations: usize,
}

impl SixDofTrim {
    /// Physical elevon deflections (right, left) at the trim, rad.
    pub fn elevons(&self) -> (f64, f64) {
        self.controls.elevons()
    }

    /// The desired derivative ẋ*: ṗd = −Va sin γ, ψ̇ = Va cos γ / R, zero velocity, attitude
    /// and rate derivatives. ṗn and ṗe are not part of the trim condition (they follow from
    /// ψ and the sideslip); they are filled with the trim's own ground velocity.
    pub fn desired_derivative(&self) -> EulerState {
        let x = &self.state;
        let ground = rotation_from_euler(x.phi, x.theta, x.psi) * nalgebra::Vector3::new(x.u, x.v, x.w);
        desired_six_dof(&self.target, ground.x, ground.y)
    }
}

/// ẋ* of the 6-DoF Euler state with the given north and east rates.
fn desired_six_dof(target: &TrimTarget, pn_dot: f64, pe_dot: f64) -> EulerState {
    EulerState {
        pn: pn_dot,
        pe: pe_dot,
        pd: -target.climb_rate(),
        u: 0.0,
        v: 0.0,
        w: 0.0,
        phi: 0.0,
        theta: 0.0,
        psi: target.turn_rate(),
        p: 0.0,
        q: 0.0,
        r: 0.0,
    }
}

/// ‖f − ẋ*‖₂ over every Euler-state field except pn and pe.
fn six_dof_residual(model: &SixDof, target: &TrimTarget, x: &EulerState, u: &Controls) -> f64 {
    let f = model.euler_derivative(x, u, &AirMass::default());
    let want = desired_six_dof(target, f.pn, f.pe);
    EulerState::NAMES
        .iter()
        .zip(f.to_vec().iter().zip(want.to_vec()))
        .filter(|(name, _)| !matches!(**name, "pn" | "pe"))
        .map(|(_, (a, b))| (a - b).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The throttle square σ = δt² that produces thrust `thrust` at airspeed `va`. Thrust is
/// affine in δt² (thesis eq. 2.60), so two evaluations of the model's thrust fix the line.
fn throttle_square_for_thrust(af: &Airframe, va: f64, thrust: f64) -> f64 {
    let t0 = aero::thrust(af, va, 0.0);
    let t1 = aero::thrust(af, va, 1.0);
    (thrust - t0) / (t1 - t0)
}

/// The throttle a throttle square implies, signed: −√|σ| when σ < 0 (no real throttle).
fn signed_throttle(sigma: f64) -> f64 {
    sigma.signum() * sigma.abs().sqrt()
}

/// Error when the throttle square is outside [0, 1].
fn throttle_envelope(sigma: f64) -> Result<()> {
    if sigma < 0.0 {
        Err(Error::TrimInfeasible { limit: "delta_t".into(), required: signed_throttle(sigma), bound: 0.0 })
    } else if sigma > 1.0 {
        Err(Error::TrimInfeasible { limit: "delta_t".into(), required: sigma.sqrt(), bound: 1.0 })
    } else {
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------
// 2D models
// ---------------------------------------------------------------------------------------

/// Trim of the 2D coordinated-flight model (thesis §3.2, cases A and B): u1 = 0, u2 = 0,
/// φ = atan(v² / (R g)) (0 when straight), at the origin heading north.
pub fn trim_coordinated_2d(gravity: f64, v: f64, radius: f64) -> Result<(coordinated_2d::State, coordinated_2d::Controls)> {
    require_positive("gravity", gravity)?;
    let target = TrimTarget { va: v, gamma: 0.0, radius };
    target.validate()?;
    // ψ̇ = g tan φ / v = v / R; v²/(R g) is 0 for R = ±∞, giving φ = 0 (case A).
    let phi = (v * v / (radius * gravity)).atan();
    Ok((
        coordinated_2d::State { x: 0.0, y: 0.0, phi, psi: 0.0, v },
        coordinated_2d::Controls { u1: 0.0, u2: 0.0 },
    ))
}

/// Trim of the 2D point-mass model: a_lon = 0, a_lat = v² / R (signed), at the origin
/// heading north.
pub fn trim_point_mass_2d(v: f64, radius: f64) -> Result<(point_mass_2d::State, point_mass_2d::Controls)> {
    let target = TrimTarget { va: v, gamma: 0.0, radius };
    target.validate()?;
    Ok((
        point_mass_2d::State { x: 0.0, y: 0.0, v, psi: 0.0 },
        point_mass_2d::Controls { a_lon: 0.0, a_lat: v * v / radius },
    ))
}

// ---------------------------------------------------------------------------------------
// 3D point mass
// ---------------------------------------------------------------------------------------

/// The 3D point mass's closed-form trim without the envelope check.
fn closed_form_3d(af: &Airframe, target: &TrimTarget) -> (f64, f64, f64) {
    let (v, g, m) = (target.va, af.gravity, af.mass);
    let (sg, cg) = target.gamma.sin_cos();
    // tan φ = v² cos γ / (R g); R = ±∞ gives φ = 0.
    let phi = (v * v * cg / (target.radius * g)).atan();
    let qs = 0.5 * af.rho * v * v * af.wing_area;
    let c_l = m * g * cg / (qs * phi.cos());
    let thrust = qs * (af.c_d_0 + af.k_induced() * c_l * c_l) + m * g * sg;
    (phi, c_l, thrust)
}

/// The 3D point-mass trim state at the origin, heading north.
fn state_3d(target: &TrimTarget, phi: f64) -> point_mass_3d::State {
    point_mass_3d::State { x: 0.0, y: 0.0, z: REFERENCE_PD, phi, gamma: target.gamma, psi: 0.0, v: target.va }
}

/// The 3D point-mass envelope: C_L up to the static C_L at the stall angle, and a thrust
/// that the propeller gives with δt ∈ [0, 1].
fn envelope_3d(af: &Airframe, va: f64, c_l: f64, thrust: f64) -> Result<()> {
    let c_l_max = aero::lift_coefficient(af, aero::alpha_stall(af));
    if c_l > c_l_max {
        return Err(Error::TrimInfeasible { limit: "c_l_max".into(), required: c_l, bound: c_l_max });
    }
    throttle_envelope(throttle_square_for_thrust(af, va, thrust))
}

/// Closed-form trim of the 3D point mass (thesis §3.2 A–C, with the ground-track radius; see
/// the module docs). Errors: `c_l_max` when C_L exceeds the static C_L at the stall angle;
/// `delta_t` when the thrust needs a throttle outside [0, 1] (reported signed, negative
/// when even a windmilling propeller does not brake enough).
pub fn trim_point_mass_3d(af: &Airframe, target: &TrimTarget) -> Result<(point_mass_3d::State, point_mass_3d::Controls)> {
    af.validate()?;
    target.validate()?;
    let (phi, c_l, thrust) = closed_form_3d(af, target);
    envelope_3d(af, target.va, c_l, thrust)?;
    Ok((state_3d(target, phi), point_mass_3d::Controls { thrust, roll_rate: 0.0, c_l }))
}

/// ẋ* of the 3D point mass at the trim state (heading north).
fn desired_3d(target: &TrimTarget) -> point_mass_3d::State {
    let (sg, cg) = target.gamma.sin_cos();
    point_mass_3d::State {
        x: target.va * cg,
        y: 0.0,
        z: -target.va * sg,
        phi: 0.0,
        gamma: 0.0,
        psi: target.turn_rate(),
        v: 0.0,
    }
}

/// Numeric trim of the 3D point mass: Newton on its derivative for (φ, C_L, T, φ̇) with
/// φ̇ = 0, γ̇ = 0, ψ̇ = ψ̇*, v̇ = 0, started from straight level flight (not from the closed
/// form, so that agreement with [`trim_point_mass_3d`] tests both). Same envelope.
pub fn trim_point_mass_3d_numeric(
    af: &Airframe,
    target: &TrimTarget,
) -> Result<(point_mass_3d::State, point_mass_3d::Controls)> {
    af.validate()?;
    target.validate()?;
    let model = PointMass3d { airframe: af.clone() };
    let (v, g) = (target.va, af.gravity);
    let want = desired_3d(target);
    let build = |z: &[f64]| {
        (state_3d(target, z[0]), point_mass_3d::Controls { c_l: z[1], thrust: z[2], roll_rate: z[3] })
    };
    let residual = |z: &[f64]| {
        let (x, u) = build(z);
        let d = model.derivative(&x, &u, &AirMass::default());
        // Angular rates times v/g are accelerations in g, like v̇/g: one scale for all four.
        vec![
            (d.phi - want.phi) * v / g,
            (d.gamma - want.gamma) * v / g,
            (d.psi - want.psi) * v / g,
            (d.v - want.v) / g,
        ]
    };
    let qs = 0.5 * af.rho * v * v * af.wing_area;
    let c_l0 = af.mass * g / qs;
    let z0 = [0.0, c_l0, qs * (af.c_d_0 + af.k_induced() * c_l0 * c_l0), 0.0];
    let max_step = [0.3, 0.5, 10.0, 1.0];
    let sol = newton(&residual, &z0, &max_step);
    if !sol.converged {
        return Err(not_converged("3D point-mass trim", &sol));
    }
    let (x, u) = build(&sol.x);
    envelope_3d(af, v, u.c_l, u.thrust)?;
    Ok((x, u))
}

// ---------------------------------------------------------------------------------------
// 6-DoF
// ---------------------------------------------------------------------------------------

/// Indices into the 6-DoF unknown vector z.
mod unknown {
    pub const ALPHA: usize = 0;
    pub const BETA: usize = 1;
    pub const PHI: usize = 2;
    pub const THETA: usize = 3;
    pub const DELTA_E: usize = 4;
    pub const DELTA_A: usize = 5;
    /// σ = δt².
    pub const THROTTLE_SQUARE: usize = 6;
    pub const COUNT: usize = 7;
}

/// State and (possibly σ < 0) inputs of the 6-DoF unknowns (book eqs. 5.22–5.23).
fn six_dof_point(target: &TrimTarget, z: &[f64]) -> (EulerState, f64, f64, f64) {
    use unknown::*;
    let (va, psi_dot) = (target.va, target.turn_rate());
    let (sa, ca) = z[ALPHA].sin_cos();
    let (sb, cb) = z[BETA].sin_cos();
    let (sf, cf) = z[PHI].sin_cos();
    let (st, ct) = z[THETA].sin_cos();
    let x = EulerState {
        pn: 0.0,
        pe: 0.0,
        pd: REFERENCE_PD,
        u: va * ca * cb,
        v: va * sb,
        w: va * sa * cb,
        phi: z[PHI],
        theta: z[THETA],
        psi: 0.0,
        p: -psi_dot * st,
        q: psi_dot * sf * ct,
        r: psi_dot * cf * ct,
    };
    (x, z[DELTA_E], z[DELTA_A], z[THROTTLE_SQUARE])
}

/// The model's derivative at throttle square σ: the model itself for σ ≥ 0, its exact affine
/// extension in δt² below (see the module docs).
fn derivative_at_throttle_square(model: &SixDof, x: &EulerState, delta_e: f64, delta_a: f64, sigma: f64) -> EulerState {
    let air = AirMass::default();
    if sigma >= 0.0 {
        return model.euler_derivative(x, &Controls { delta_e, delta_a, delta_t: sigma.sqrt() }, &air);
    }
    let f0 = model.euler_derivative(x, &Controls { delta_e, delta_a, delta_t: 0.0 }, &air);
    let f1 = model.euler_derivative(x, &Controls { delta_e, delta_a, delta_t: 1.0 }, &air);
    f0.add_scaled(sigma, &f1.add_scaled(-1.0, &f0))
}

/// Initial guess from the 3D closed form (see the module docs).
fn six_dof_guess(af: &Airframe, target: &TrimTarget) -> [f64; unknown::COUNT] {
    let (phi, c_l, _) = closed_form_3d(af, target);
    let va = target.va;
    // Lift C_Lα α + C_Lδe δe = C_L − C_L0 and pitch balance C_mα α + C_mδe δe = −C_m0
    // (rate terms neglected), solved by Cramer's rule.
    let det = af.c_l_alpha * af.c_m_delta_e - af.c_l_delta_e * af.c_m_alpha;
    let rhs_l = c_l - af.c_l_0;
    let (alpha, delta_e) = if det.abs() > 1e-9 {
        (
            (rhs_l * af.c_m_delta_e + af.c_l_delta_e * af.c_m_0) / det,
            (-af.c_l_alpha * af.c_m_0 - af.c_m_alpha * rhs_l) / det,
        )
    } else {
        (rhs_l / af.c_l_alpha, 0.0)
    };
    // Limit the guess to attached flow: the solve must start on the lift curve's rising side.
    let alpha = alpha.min(0.9 * aero::alpha_stall(af));
    // ḣ = Va sin γ with β = 0: sin γ = cos α sin θ − sin α cos φ cos θ.
    let (a, b) = (alpha.cos(), alpha.sin() * phi.cos());
    let theta = b.atan2(a) + (target.gamma.sin() / a.hypot(b)).clamp(-1.0, 1.0).asin();
    let qs = 0.5 * af.rho * va * va * af.wing_area;
    let drag = qs * (aero::drag_coefficient(af, alpha) + aero::deflection_drag(af, delta_e));
    let thrust = drag + af.mass * af.gravity * target.gamma.sin();
    let mut sigma = throttle_square_for_thrust(af, va, thrust);
    if !sigma.is_finite() {
        sigma = 0.5;
    }
    let mut z = [0.0; unknown::COUNT];
    z[unknown::ALPHA] = alpha;
    z[unknown::PHI] = phi;
    z[unknown::THETA] = theta;
    z[unknown::DELTA_E] = delta_e;
    z[unknown::THROTTLE_SQUARE] = sigma;
    z
}

/// The largest trimmed lift coefficient of the attached-flow lift curve, with δe from the
/// pitch balance (rate terms neglected): used only to explain a failed solve.
fn trimmed_c_l_max(af: &Airframe) -> f64 {
    let stall = aero::alpha_stall(af);
    (0..=200)
        .map(|i| {
            let alpha = stall * i as f64 / 200.0;
            let delta_e = -(af.c_m_0 + af.c_m_alpha * alpha) / af.c_m_delta_e;
            aero::lift_coefficient(af, alpha) + af.c_l_delta_e * delta_e
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// 6-DoF trim for any (Va, γ, R) (book §5.3; see the module docs for the method).
///
/// Errors: `InvalidInput` for a bad target or airframe (|R| must also exceed the span);
/// `TrimInfeasible` naming `alpha_stall`, `elevon_right`, `elevon_left` or `delta_t`;
/// `Numerical` when the solve does not converge for another reason.
pub fn trim_six_dof(model: &SixDof, target: &TrimTarget) -> Result<SixDofTrim> {
    let af = &model.airframe;
    af.validate()?;
    target.validate()?;
    if target.radius.abs() <= af.span {
        return Err(Error::invalid(
            "radius",
            format!("|radius| must exceed the span ({} m), got {}", af.span, target.radius),
        ));
    }
    let (g, va) = (af.gravity, target.va);
    let (half_b, half_c) = (0.5 * af.span, 0.5 * af.chord);
    let residual = |z: &[f64]| {
        let (x, de, da, sigma) = six_dof_point(target, z);
        let d = derivative_at_throttle_square(model, &x, de, da, sigma);
        vec![
            d.u / g,
            d.v / g,
            d.w / g,
            d.p * half_b / g,
            d.q * half_c / g,
            d.r * half_b / g,
            (-d.pd - target.climb_rate()) / va,
        ]
    };
    let z0 = six_dof_guess(af, target);
    // Per-iteration caps: 0.2 rad on angles and surfaces, 0.5 on σ.
    let max_step = [0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.5];
    let sol = newton(&residual, &z0, &max_step);
    let stall = aero::alpha_stall(af);
    if !sol.converged {
        // No trim on the attached-flow lift curve: explain it by the lift the wing can give.
        let (_, c_l, _) = closed_form_3d(af, target);
        if c_l > trimmed_c_l_max(af) || sol.x[unknown::ALPHA] > stall {
            return Err(Error::TrimInfeasible {
                limit: "alpha_stall".into(),
                required: (c_l - af.c_l_0) / af.c_l_alpha,
                bound: stall,
            });
        }
        return Err(not_converged("6-DoF trim", &sol));
    }
    let z = &sol.x;
    let (state, delta_e, delta_a, sigma) = six_dof_point(target, z);
    let alpha = z[unknown::ALPHA];
    if alpha.abs() > stall {
        return Err(Error::TrimInfeasible {
            limit: "alpha_stall".into(),
            required: alpha,
            bound: stall.copysign(alpha),
        });
    }
    let lim = af.elevon_limit;
    let unsaturated = Controls { delta_e, delta_a, delta_t: signed_throttle(sigma) };
    let (right, left) = unsaturated.elevons();
    if right.abs() > lim || left.abs() > lim {
        let (limit, required) = if right.abs() >= left.abs() { ("elevon_right", right) } else { ("elevon_left", left) };
        return Err(Error::TrimInfeasible { limit: limit.into(), required, bound: lim.copysign(required) });
    }
    throttle_envelope(sigma)?;
    let controls = Controls { delta_e, delta_a, delta_t: sigma.sqrt() };
    let residual = six_dof_residual(model, target, &state, &controls);
    Ok(SixDofTrim {
        target: *target,
        state,
        controls,
        alpha,
        beta: z[unknown::BETA],
        phi: z[unknown::PHI],
        theta: z[unknown::THETA],
        residual,
        iterations: sol.iterations,
    })
}

// ---------------------------------------------------------------------------------------
// Newton / Levenberg–Marquardt
// ---------------------------------------------------------------------------------------

/// Outcome of [`newton`]: the last (best) iterate, whether it converged, and how far.
#[derive(Debug, Clone)]
struct Solve {
    x: Vec<f64>,
    residual_inf: f64,
    iterations: usize,
    converged: bool,
}

fn not_converged(what: &str, sol: &Solve) -> Error {
    Error::Numerical(format!(
        "trim did not converge ({what}: scaled residual {:.3e} after {} iterations, tolerance {TOLERANCE:.0e})",
        sol.residual_inf, sol.iterations
    ))
}

fn norm_inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn norm2(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Scales `d` so that no component exceeds its cap (keeps a bad early step from leaving the
/// region where the guess is meaningful, e.g. jumping past the stall).
fn capped(d: &nalgebra::DVector<f64>, caps: &[f64]) -> Vec<f64> {
    let ratio = d.iter().zip(caps).map(|(di, c)| di.abs() / c).fold(1.0, f64::max);
    d.iter().map(|di| di / ratio).collect()
}

/// Solves F(x) = 0 by Newton's method with a central-difference Jacobian, step caps and
/// backtracking; when no Newton step along the line reduces ‖F‖₂, Levenberg–Marquardt steps
/// with growing damping are tried; when none does either, the solve stops (stagnation).
fn newton(f: &dyn Fn(&[f64]) -> Vec<f64>, x0: &[f64], caps: &[f64]) -> Solve {
    let mut x = x0.to_vec();
    let mut fx = f(&x);
    let fail = |x: Vec<f64>, r: f64, k: usize| Solve { x, residual_inf: r, iterations: k, converged: false };
    if !all_finite(&fx) {
        return fail(x, f64::INFINITY, 0);
    }
    for k in 0..MAX_ITERATIONS {
        let r_inf = norm_inf(&fx);
        if r_inf <= TOLERANCE {
            return Solve { x, residual_inf: r_inf, iterations: k, converged: true };
        }
        let Ok(jac) = central_difference_jacobian(f, &x, crate::linearize::DEFAULT_STEP_SCALE) else {
            return fail(x, r_inf, k);
        };
        if jac.iter().any(|v| !v.is_finite()) {
            return fail(x, r_inf, k);
        }
        let fvec = nalgebra::DVector::from_column_slice(&fx);
        let n0 = norm2(&fx);
        let try_step = |d: &[f64]| -> Option<(Vec<f64>, Vec<f64>)> {
            let xt: Vec<f64> = x.iter().zip(d).map(|(a, b)| a + b).collect();
            let ft = f(&xt);
            (all_finite(&ft) && norm2(&ft) < n0).then_some((xt, ft))
        };
        let mut next = None;
        if let Some(d) = jac.clone().lu().solve(&(-&fvec)).filter(|d| d.iter().all(|v| v.is_finite())) {
            let d = capped(&d, caps);
            let mut t = 1.0;
            for _ in 0..30 {
                let dt: Vec<f64> = d.iter().map(|v| v * t).collect();
                if let Some(s) = try_step(&dt) {
                    next = Some(s);
                    break;
                }
                t *= 0.5;
            }
        }
        if next.is_none() {
            let jtj = jac.transpose() * &jac;
            let grad = jac.transpose() * &fvec;
            let scale = jtj.diagonal().iter().fold(0.0, |m: f64, v| m.max(*v)).max(f64::MIN_POSITIVE);
            let mut mu = 1e-6 * scale;
            for _ in 0..24 {
                let mut damped = jtj.clone();
                for i in 0..damped.nrows() {
                    damped[(i, i)] += mu * jtj[(i, i)].max(1e-12 * scale);
                }
                if let Some(d) = damped.lu().solve(&(-&grad)).filter(|d| d.iter().all(|v| v.is_finite())) {
                    if let Some(s) = try_step(&capped(&d, caps)) {
                        next = Some(s);
                        break;
                    }
                }
                mu *= 10.0;
            }
        }
        match next {
            Some((xn, fnext)) => {
                x = xn;
                fx = fnext;
            }
            None => return fail(x, r_inf, k),
        }
    }
    let r_inf = norm_inf(&fx);
    Solve { converged: r_inf <= TOLERANCE, x, residual_inf: r_inf, iterations: MAX_ITERATIONS }
}

#[cfg(test)]
mod explore {
    use super::*;
    use crate::linearize::linearize;
    #[test]
    fn explore() {
        let model = SixDof::new(Airframe::zagi());
        for va in [8.0, 9.0, 9.5, 10.0, 12.0, 15.0, 20.0, 25.0] {
            for (gamma, radius) in [(0.0, f64::INFINITY), (0.0, 80.0), (-0.05, -80.0)] {
                let t = TrimTarget { va, gamma, radius };
                match trim_six_dof(&model, &t) {
                    Ok(tr) => {
                        println!("va {va} g {gamma} R {radius}: a {:.5} b {:.5} phi {:.4} th {:.4} de {:.5} da {:.6} dt {:.5} res {:.2e} it {}", tr.alpha, tr.beta, tr.phi, tr.theta, tr.controls.delta_e, tr.controls.delta_a, tr.controls.delta_t, tr.residual, tr.iterations);
                        if radius.is_infinite() && (va == 12.0 || va == 15.0) {
                            let lin = linearize(&model, &tr);
                            println!("lon eig {:?}", lin.longitudinal().eigenvalues().unwrap());
                            println!("lat eig {:?}", lin.lateral().eigenvalues().unwrap());
                            for m in lin.modes().unwrap() { println!("  {m:?}"); }
                        }
                    }
                    Err(e) => println!("va {va} g {gamma} R {radius}: {e}"),
                }
            }
        }
    }
}
