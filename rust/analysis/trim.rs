//! Trim: the states and inputs at which each model flies a commanded steady path
//! (thesis ch. 3; book §5.3).
//!
//! A trim target is an airspeed Va, a flight-path angle γ (+ climbing) and a turn radius R
//! (the radius of the ground track; `f64::INFINITY` for straight flight, R > 0 turns right,
//! R < 0 left). In calm air (Vg = Va) the desired derivative is (book §5.3)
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
//! Unknowns z = (α, β, φ, θ, δe, δa, σ) with σ the thrust fraction (see below). The state is
//! built from
//! them (book §5.3):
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
//! At the target's airspeed the thrust is affine in the thrust fraction
//! σ = (T(δt) − T(0)) / (T(1) − T(0)) ([`aero::thrust_fraction`]): σ = δt² for the book's
//! law (thesis eq. 2.60, book eq. 4.19, whose propeller torque is also a function of δt²),
//! and (Va δt + (k_motor − Va) δt²)/k_motor for the ducted fan. Solving for σ instead of δt
//! removes the book law's fold at δt = 0 (where ∂T/∂δt = 0) and lets the solve run on
//! through σ < 0, where the model is extended exactly by that affine form: a converged
//! σ < 0 means the trim needs more braking than a windmilling propeller gives, and is
//! reported as an infeasible `delta_t` with the signed value −√|σ| (the ducted fan's
//! mirror image likewise).
//!
//! The solver is Newton's method with a central-difference Jacobian, a capped step and a
//! backtracking line search, falling back to Levenberg–Marquardt steps when the Newton
//! step does not reduce ‖F‖. Residuals are scaled to be dimensionless: accelerations by g,
//! angular accelerations by (ℓ/2)/g (ℓ = b for roll and yaw, c for pitch: the tip or
//! leading-edge acceleration in g), and the climb-rate error by Va. Convergence means
//! ‖F‖∞ ≤ [`TOLERANCE`] within [`MAX_ITERATIONS`](crate::analysis::numerics::MAX_ITERATIONS) iterations. The initial guess is the 3D
//! closed form: φ, α and δe from C_L and C_m = 0, θ from the flight-path equation, σ from
//! thrust = drag + m g sin γ.
//!
//! Controls in the solve are unsaturated; the envelope is checked afterwards, in the order
//! `alpha_stall` (nothing else can fix a wing that cannot lift), `elevon_right` /
//! `elevon_left` (|deflection| > `elevon_limit`), `delta_t` (outside [0, 1]).

use crate::analysis::numerics::{newton, Solve, TOLERANCE};
use crate::dynamics::aero;
use crate::dynamics::integrate::StateVector;
use crate::dynamics::models::coordinated_2d;
use crate::dynamics::models::point_mass_2d;
use crate::dynamics::models::point_mass_3d::{self, PointMass3d};
use crate::dynamics::models::six_dof::{rotation_from_euler, Controls, EulerState, SixDof};
use crate::dynamics::models::{AirMass, Model};
use crate::dynamics::params::Airframe;
use crate::error::{require_finite, require_positive, Error, Result};

/// The smallest turn radius a target may ask for, m. Tighter turns are outside every
/// model here (the 6-DoF additionally requires |R| to exceed the airframe's span).
pub const MIN_TURN_RADIUS: f64 = 2.0;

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
        TrimTarget {
            va,
            gamma,
            radius: f64::INFINITY,
        }
    }

    /// Checks the fields; errors name `va`, `gamma` or `radius`.
    pub fn validate(&self) -> Result<()> {
        require_positive("va", self.va)?;
        require_finite("gamma", self.gamma)?;
        if self.gamma.abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(Error::invalid(
                "gamma",
                format!("|gamma| must be below pi/2 rad, got {}", self.gamma),
            ));
        }
        if self.radius.is_nan() {
            return Err(Error::invalid(
                "radius",
                "must not be NaN (use inf for straight flight)",
            ));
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
    /// The trim state at (`north`, `east`) and height `h`, its air-relative velocity scaled
    /// by `speed_scale` (a start off the trimmed airspeed); attitude and rates the trim's.
    pub fn state_at(&self, north: f64, east: f64, h: f64, speed_scale: f64) -> EulerState {
        let t = &self.state;
        EulerState {
            pn: north,
            pe: east,
            pd: -h,
            u: t.u * speed_scale,
            v: t.v * speed_scale,
            w: t.w * speed_scale,
            ..*t
        }
    }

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

/// The thrust fraction σ ([`aero::thrust_fraction`]; δt² for the book's law) that produces
/// thrust `thrust` at airspeed `va`. Thrust is affine in σ at a given airspeed, so two
/// evaluations of the model's thrust fix the line.
fn throttle_square_for_thrust(af: &Airframe, va: f64, thrust: f64) -> f64 {
    let t0 = aero::thrust(af, va, 0.0);
    let t1 = aero::thrust(af, va, 1.0);
    (thrust - t0) / (t1 - t0)
}

/// The throttle a thrust fraction implies at airspeed `va`, signed: the mirror image
/// (−√|σ| for the book's law) when σ < 0 (no real throttle).
fn signed_throttle(af: &Airframe, va: f64, sigma: f64) -> f64 {
    sigma.signum() * aero::throttle_for_fraction(af, va, sigma.abs())
}

/// Error when the thrust fraction is outside [0, 1] (δt outside [0, 1]).
fn throttle_envelope(af: &Airframe, va: f64, sigma: f64) -> Result<()> {
    if sigma < 0.0 {
        Err(Error::TrimInfeasible {
            limit: "delta_t".into(),
            required: signed_throttle(af, va, sigma),
            bound: 0.0,
        })
    } else if sigma > 1.0 {
        Err(Error::TrimInfeasible {
            limit: "delta_t".into(),
            required: aero::throttle_for_fraction(af, va, sigma),
            bound: 1.0,
        })
    } else {
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------
// 2D models
// ---------------------------------------------------------------------------------------

/// Checks the speed `v` and the radius of level flight in a 2D model (errors name `v`, or
/// `radius` as [`TrimTarget::validate`] does).
fn check_level_flight(v: f64, radius: f64) -> Result<()> {
    require_positive("v", v)?;
    TrimTarget {
        va: v,
        gamma: 0.0,
        radius,
    }
    .validate()
}

/// Trim of the 2D coordinated-flight model (thesis §3.2, cases A and B): u1 = 0, u2 = 0,
/// φ = atan(v² / (R g)) (0 when straight), at the origin heading north.
pub fn trim_coordinated_2d(
    gravity: f64,
    v: f64,
    radius: f64,
) -> Result<(coordinated_2d::State, coordinated_2d::Controls)> {
    require_positive("gravity", gravity)?;
    check_level_flight(v, radius)?;
    // ψ̇ = g tan φ / v = v / R; v²/(R g) is 0 for R = ±∞, giving φ = 0 (case A).
    let phi = (v * v / (radius * gravity)).atan();
    Ok((
        coordinated_2d::State {
            x: 0.0,
            y: 0.0,
            phi,
            psi: 0.0,
            v,
        },
        coordinated_2d::Controls { u1: 0.0, u2: 0.0 },
    ))
}

/// Trim of the 2D point-mass model: a_lon = 0, a_lat = v² / R (signed), at the origin
/// heading north.
pub fn trim_point_mass_2d(v: f64, radius: f64) -> Result<(point_mass_2d::State, point_mass_2d::Controls)> {
    check_level_flight(v, radius)?;
    Ok((
        point_mass_2d::State {
            x: 0.0,
            y: 0.0,
            v,
            psi: 0.0,
        },
        point_mass_2d::Controls {
            a_lon: 0.0,
            a_lat: v * v / radius,
        },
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
    let thrust = qs * aero::drag_of_lift(af, c_l) + m * g * sg;
    (phi, c_l, thrust)
}

/// The 3D point-mass trim state at the origin, heading north.
fn state_3d(target: &TrimTarget, phi: f64) -> point_mass_3d::State {
    point_mass_3d::State {
        x: 0.0,
        y: 0.0,
        z: REFERENCE_PD,
        phi,
        gamma: target.gamma,
        psi: 0.0,
        v: target.va,
    }
}

/// The 3D point-mass envelope: C_L up to the static C_L at the stall angle, and a thrust
/// that the propeller gives with δt ∈ [0, 1].
fn envelope_3d(af: &Airframe, va: f64, c_l: f64, thrust: f64) -> Result<()> {
    let c_l_max = aero::lift_coefficient(af, aero::alpha_stall(af));
    if c_l > c_l_max {
        return Err(Error::TrimInfeasible {
            limit: "c_l_max".into(),
            required: c_l,
            bound: c_l_max,
        });
    }
    throttle_envelope(af, va, throttle_square_for_thrust(af, va, thrust))
}

/// Closed-form trim of the 3D point mass (thesis §3.2 A–C, with the ground-track radius; see
/// the module docs). Errors: `c_l_max` when C_L exceeds the static C_L at the stall angle;
/// `delta_t` when the thrust needs a throttle outside [0, 1] (reported signed, negative
/// when even a windmilling propeller does not brake enough).
pub fn trim_point_mass_3d(
    af: &Airframe,
    target: &TrimTarget,
) -> Result<(point_mass_3d::State, point_mass_3d::Controls)> {
    af.validate()?;
    target.validate()?;
    let (phi, c_l, thrust) = closed_form_3d(af, target);
    envelope_3d(af, target.va, c_l, thrust)?;
    Ok((
        state_3d(target, phi),
        point_mass_3d::Controls {
            thrust,
            roll_rate: 0.0,
            c_l,
        },
    ))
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

/// The unknowns of the 3D point-mass solve.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Unknowns3d {
    phi: f64,
    c_l: f64,
    thrust: f64,
    roll_rate: f64,
}
crate::named_vector!(Unknowns3d {
    phi,
    c_l,
    thrust,
    roll_rate
});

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
        let z = Unknowns3d::from_slice(z);
        (
            state_3d(target, z.phi),
            point_mass_3d::Controls {
                c_l: z.c_l,
                thrust: z.thrust,
                roll_rate: z.roll_rate,
            },
        )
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
    let z0 = Unknowns3d {
        phi: 0.0,
        c_l: c_l0,
        thrust: qs * aero::drag_of_lift(af, c_l0),
        roll_rate: 0.0,
    };
    let max_step = Unknowns3d {
        phi: 0.3,
        c_l: 0.5,
        thrust: 10.0,
        roll_rate: 1.0,
    };
    let sol = newton(&residual, &z0.to_vec(), &max_step.to_vec());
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

/// The unknowns of the 6-DoF solve; `throttle_square` is the thrust fraction σ (δt² for
/// the book's thrust law).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Unknowns6 {
    alpha: f64,
    beta: f64,
    phi: f64,
    theta: f64,
    delta_e: f64,
    delta_a: f64,
    throttle_square: f64,
}
crate::named_vector!(Unknowns6 {
    alpha,
    beta,
    phi,
    theta,
    delta_e,
    delta_a,
    throttle_square
});

/// The trim state of the 6-DoF unknowns (book §5.3).
fn six_dof_state(target: &TrimTarget, z: &Unknowns6) -> EulerState {
    let (va, psi_dot) = (target.va, target.turn_rate());
    let (sa, ca) = z.alpha.sin_cos();
    let (sb, cb) = z.beta.sin_cos();
    let (sf, cf) = z.phi.sin_cos();
    let (st, ct) = z.theta.sin_cos();
    EulerState {
        pn: 0.0,
        pe: 0.0,
        pd: REFERENCE_PD,
        u: va * ca * cb,
        v: va * sb,
        w: va * sa * cb,
        phi: z.phi,
        theta: z.theta,
        psi: 0.0,
        p: -psi_dot * st,
        q: psi_dot * sf * ct,
        r: psi_dot * cf * ct,
    }
}

/// The model's derivative at thrust fraction σ and airspeed `va`: the model itself for
/// σ ≥ 0, its exact affine extension in σ below (see the module docs).
fn derivative_at_throttle_square(
    model: &SixDof,
    x: &EulerState,
    va: f64,
    delta_e: f64,
    delta_a: f64,
    sigma: f64,
) -> EulerState {
    let air = AirMass::default();
    if sigma >= 0.0 {
        return model.euler_derivative(
            x,
            &Controls {
                delta_e,
                delta_a,
                delta_t: aero::throttle_for_fraction(&model.airframe, va, sigma),
            },
            &air,
        );
    }
    let f0 = model.euler_derivative(
        x,
        &Controls {
            delta_e,
            delta_a,
            delta_t: 0.0,
        },
        &air,
    );
    let f1 = model.euler_derivative(
        x,
        &Controls {
            delta_e,
            delta_a,
            delta_t: 1.0,
        },
        &air,
    );
    f0.add_scaled(sigma, &f1.add_scaled(-1.0, &f0))
}

/// α and δe of the attached-flow lift line at lift coefficient `c_l`: lift
/// C_Lα α + C_Lδe δe = C_L − C_L0 and pitch balance C_mα α + C_mδe δe = −C_m0 (rate terms
/// neglected, no stall), solved by Cramer's rule.
fn attached_flow_alpha(af: &Airframe, c_l: f64) -> (f64, f64) {
    let det = af.c_l_alpha * af.c_m_delta_e - af.c_l_delta_e * af.c_m_alpha;
    let rhs_l = c_l - af.c_l_0;
    if det.abs() > 1e-9 {
        (
            (rhs_l * af.c_m_delta_e + af.c_l_delta_e * af.c_m_0) / det,
            (-af.c_l_alpha * af.c_m_0 - af.c_m_alpha * rhs_l) / det,
        )
    } else {
        (rhs_l / af.c_l_alpha, 0.0)
    }
}

/// Initial guess from the 3D closed form (see the module docs).
fn six_dof_guess(af: &Airframe, target: &TrimTarget) -> Unknowns6 {
    let (phi, c_l, _) = closed_form_3d(af, target);
    let va = target.va;
    let (alpha, delta_e) = attached_flow_alpha(af, c_l);
    // Limit the guess to attached flow: the solve must start on the lift curve's rising side.
    let alpha = alpha.min(0.9 * aero::alpha_stall(af));
    // ḣ = Va sin γ with β = 0: sin γ = cos α sin θ − sin α cos φ cos θ.
    let (a, b) = (alpha.cos(), alpha.sin() * phi.cos());
    let theta = b.atan2(a) + (target.gamma.sin() / a.hypot(b)).clamp(-1.0, 1.0).asin();
    let qs = 0.5 * af.rho * va * va * af.wing_area;
    let drag = qs * (aero::drag_coefficient(af, alpha) + aero::deflection_drag(af, delta_e));
    let thrust = drag + af.mass * af.gravity * target.gamma.sin();
    let sigma = throttle_square_for_thrust(af, va, thrust);
    Unknowns6 {
        alpha,
        phi,
        theta,
        delta_e,
        throttle_square: if sigma.is_finite() { sigma } else { 0.5 },
        ..Unknowns6::default()
    }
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
        let z = Unknowns6::from_slice(z);
        let x = six_dof_state(target, &z);
        let d = derivative_at_throttle_square(model, &x, va, z.delta_e, z.delta_a, z.throttle_square);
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
    let angle = 0.2;
    let max_step = Unknowns6 {
        alpha: angle,
        beta: angle,
        phi: angle,
        theta: angle,
        delta_e: angle,
        delta_a: angle,
        throttle_square: 0.5,
    };
    let sol = newton(&residual, &z0.to_vec(), &max_step.to_vec());
    let z = Unknowns6::from_slice(&sol.x);
    let stall = aero::alpha_stall(af);
    if !sol.converged {
        // No trim on the attached-flow lift curve: explain it by the lift the wing can give.
        // `required` is the α the attached-flow lift line (no stall, trim elevator) would
        // need; just past the boundary it can lie a little below the stall angle, because
        // the blended curve bends over before its peak and the nose-up elevator costs lift.
        let (_, c_l, _) = closed_form_3d(af, target);
        if c_l > aero::trimmed_lift_max(af) || z.alpha > stall {
            return Err(Error::TrimInfeasible {
                limit: "alpha_stall".into(),
                required: attached_flow_alpha(af, c_l).0,
                bound: stall,
            });
        }
        return Err(not_converged("6-DoF trim", &sol));
    }
    let state = six_dof_state(target, &z);
    let (alpha, delta_e, delta_a, sigma) = (z.alpha, z.delta_e, z.delta_a, z.throttle_square);
    if alpha.abs() > stall {
        return Err(Error::TrimInfeasible {
            limit: "alpha_stall".into(),
            required: alpha,
            bound: stall.copysign(alpha),
        });
    }
    let lim = af.elevon_limit;
    let unsaturated = Controls {
        delta_e,
        delta_a,
        delta_t: signed_throttle(af, va, sigma),
    };
    let (right, left) = unsaturated.elevons();
    if right.abs() > lim || left.abs() > lim {
        let (limit, required) = if right.abs() >= left.abs() {
            ("elevon_right", right)
        } else {
            ("elevon_left", left)
        };
        return Err(Error::TrimInfeasible {
            limit: limit.into(),
            required,
            bound: lim.copysign(required),
        });
    }
    throttle_envelope(af, va, sigma)?;
    let controls = Controls {
        delta_e,
        delta_a,
        delta_t: aero::throttle_for_fraction(af, va, sigma),
    };
    let residual = six_dof_residual(model, target, &state, &controls);
    Ok(SixDofTrim {
        target: *target,
        state,
        controls,
        alpha,
        beta: z.beta,
        phi: z.phi,
        theta: z.theta,
        residual,
        iterations: sol.iterations,
    })
}

fn not_converged(what: &str, sol: &Solve) -> Error {
    Error::Numerical(format!(
        "trim did not converge ({what}: scaled residual {:.3e} after {} iterations, tolerance {TOLERANCE:.0e})",
        sol.residual_inf, sol.iterations
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::params::DeflectionDrag;
    use crate::dynamics::simulator::Simulator;
    use crate::dynamics::wind::Wind;
    use approx::assert_relative_eq;

    const DEG: f64 = std::f64::consts::PI / 180.0;

    fn zagi() -> SixDof {
        SixDof::new(Airframe::zagi())
    }

    /// With drag that never helps (|δe|) the approach at 11–15 m/s still trims on 3–5°
    /// descents (throttle 0.78–0.98), while level flight runs out of throttle above about
    /// 14 m/s: the book's propeller has no thrust left at 15 m/s.
    #[test]
    fn the_approach_trims_with_drag_that_never_helps() {
        let model = SixDof::new(Airframe {
            deflection_drag: DeflectionDrag::Absolute,
            ..Airframe::zagi()
        });
        for va in [11.0, 12.0, 13.0, 14.0, 15.0] {
            for gamma_deg in [3.0f64, 4.0, 5.0] {
                let t = trim_six_dof(&model, &TrimTarget::straight(va, -gamma_deg.to_radians()));
                let t = t.unwrap_or_else(|e| panic!("{va} m/s, -{gamma_deg} deg: {e}"));
                assert!(t.controls.delta_t > 0.7 && t.controls.delta_t < 1.0, "{va} m/s: {t:?}");
            }
        }
        assert!(trim_six_dof(&model, &TrimTarget::straight(14.0, 0.0)).is_ok());
        let level = trim_six_dof(&model, &TrimTarget::straight(15.0, 0.0)).unwrap_err();
        assert!(
            matches!(level, Error::TrimInfeasible { ref limit, .. } if limit == "delta_t"),
            "{level}"
        );
    }

    fn limit_of(e: Error) -> (String, f64, f64) {
        match e {
            Error::TrimInfeasible { limit, required, bound } => (limit, required, bound),
            other => panic!("expected TrimInfeasible, got {other}"),
        }
    }

    use crate::error::field_of;

    /// The grid of the brief: Va × γ × R.
    fn grid() -> Vec<TrimTarget> {
        let mut out = Vec::new();
        for va in [10.0, 12.0, 15.0, 20.0] {
            for gamma in [0.0, 3.0 * DEG, -3.0 * DEG, -5.0 * DEG] {
                for radius in [f64::INFINITY, 80.0, -80.0, 150.0] {
                    out.push(TrimTarget { va, gamma, radius });
                }
            }
        }
        out
    }

    #[test]
    fn bad_targets_name_the_field() {
        let ok = TrimTarget::straight(15.0, 0.0);
        ok.validate().unwrap();
        for (target, field) in [
            (TrimTarget { va: 0.0, ..ok }, "va"),
            (TrimTarget { va: -3.0, ..ok }, "va"),
            (TrimTarget { va: f64::NAN, ..ok }, "va"),
            (
                TrimTarget {
                    va: f64::INFINITY,
                    ..ok
                },
                "va",
            ),
            (TrimTarget { gamma: f64::NAN, ..ok }, "gamma"),
            (
                TrimTarget {
                    gamma: std::f64::consts::FRAC_PI_2,
                    ..ok
                },
                "gamma",
            ),
            (TrimTarget { gamma: -2.0, ..ok }, "gamma"),
            (TrimTarget { radius: 0.0, ..ok }, "radius"),
            (TrimTarget { radius: f64::NAN, ..ok }, "radius"),
            (TrimTarget { radius: -1.0, ..ok }, "radius"),
        ] {
            assert_eq!(field_of(target.validate().unwrap_err()), field, "{target:?}");
            assert_eq!(field_of(trim_six_dof(&zagi(), &target).unwrap_err()), field);
            assert_eq!(
                field_of(trim_point_mass_3d(&Airframe::zagi(), &target).unwrap_err()),
                field
            );
            assert_eq!(
                field_of(trim_point_mass_3d_numeric(&Airframe::zagi(), &target).unwrap_err()),
                field
            );
        }
        TrimTarget {
            radius: f64::NEG_INFINITY,
            ..ok
        }
        .validate()
        .unwrap();
        // The 6-DoF also refuses a turn inside its own span.
        let wide = SixDof::new(Airframe {
            span: 3.0,
            ..Airframe::zagi()
        });
        assert_eq!(
            field_of(trim_six_dof(&wide, &TrimTarget { radius: 2.5, ..ok }).unwrap_err()),
            "radius"
        );
        assert_eq!(field_of(trim_coordinated_2d(0.0, 15.0, 100.0).unwrap_err()), "gravity");
        assert_eq!(field_of(trim_coordinated_2d(9.81, -1.0, 100.0).unwrap_err()), "v");
        assert_eq!(field_of(trim_point_mass_2d(f64::NAN, 100.0).unwrap_err()), "v");
        assert_eq!(field_of(trim_point_mass_2d(15.0, 0.0).unwrap_err()), "radius");
        let bad_airframe = SixDof::new(Airframe {
            mass: -1.0,
            ..Airframe::zagi()
        });
        assert_eq!(field_of(trim_six_dof(&bad_airframe, &ok).unwrap_err()), "airframe.mass");
    }

    #[test]
    fn six_dof_trims_meet_the_desired_derivative_over_the_grid() {
        let model = zagi();
        let stall = aero::alpha_stall(&model.airframe);
        let mut feasible = 0;
        for target in grid() {
            match trim_six_dof(&model, &target) {
                Ok(trim) => {
                    feasible += 1;
                    assert!(trim.residual <= 1e-9, "{target:?}: residual {:e}", trim.residual);
                    // Independent recomputation of the residual from the returned trim.
                    let f = model.euler_derivative(&trim.state, &trim.controls, &AirMass::default());
                    let want = trim.desired_derivative();
                    assert!((f.pd + target.va * target.gamma.sin()).abs() < 1e-9);
                    assert!((f.psi - target.turn_rate()).abs() < 1e-9);
                    for (a, b) in f.to_vec().iter().zip(want.to_vec()) {
                        assert!((a - b).abs() < 1e-9, "{target:?}: {f:?} vs {want:?}");
                    }
                    // The state's air data are the trim's α, β and Va.
                    let ad = model.air_data(&trim.state.to_quaternion(), &AirMass::default());
                    assert_relative_eq!(ad.va, target.va, max_relative = 1e-12);
                    assert_relative_eq!(ad.alpha, trim.alpha, epsilon = 1e-12);
                    assert_relative_eq!(ad.beta, trim.beta, epsilon = 1e-12);
                    assert!(trim.alpha < stall && (0.0..=1.0).contains(&trim.controls.delta_t));
                    let (r, l) = trim.elevons();
                    assert!(r.abs() <= model.airframe.elevon_limit && l.abs() <= model.airframe.elevon_limit);
                    assert!(trim.iterations <= 10, "{target:?}: {} iterations", trim.iterations);
                    if target.is_straight() {
                        for v in [trim.beta, trim.phi, trim.controls.delta_a, trim.state.p, trim.state.r] {
                            assert!(v.abs() < 1e-12, "{target:?}: asymmetric straight trim {trim:?}");
                        }
                    } else {
                        // Banked into the turn; β and δa come out of the solve, non-zero.
                        assert_eq!(trim.phi.signum(), target.radius.signum());
                        assert!(trim.beta.abs() > 1e-5 && trim.controls.delta_a.abs() > 1e-4, "{trim:?}");
                    }
                }
                // Where no trim exists it must be for a named limit, never a solver failure;
                // on this grid only slow descents (Linear elevator drag: the propeller cannot
                // brake enough) are infeasible.
                Err(e) => {
                    let (limit, required, bound) = limit_of(e);
                    assert_eq!(limit, "delta_t", "{target:?}");
                    assert!(required < 0.0 && bound == 0.0, "{target:?}: {required} {bound}");
                    assert!(target.gamma < 0.0 && target.va <= 12.0, "{target:?}");
                }
            }
        }
        println!("{feasible} of {} grid trims feasible", grid().len());
        assert!(feasible >= 50, "only {feasible} feasible");
    }

    #[test]
    fn left_and_right_turns_are_mirror_images() {
        let model = zagi();
        for (va, gamma) in [(12.0, 0.0), (15.0, -3.0 * DEG), (20.0, 3.0 * DEG)] {
            let right = trim_six_dof(
                &model,
                &TrimTarget {
                    va,
                    gamma,
                    radius: 80.0,
                },
            )
            .unwrap();
            let left = trim_six_dof(
                &model,
                &TrimTarget {
                    va,
                    gamma,
                    radius: -80.0,
                },
            )
            .unwrap();
            for (a, b) in [(right.alpha, left.alpha), (right.theta, left.theta)] {
                assert_relative_eq!(a, b, epsilon = 1e-10);
            }
            for (a, b) in [
                (right.controls.delta_e, left.controls.delta_e),
                (right.controls.delta_t, left.controls.delta_t),
            ] {
                assert_relative_eq!(a, b, epsilon = 1e-10);
            }
            for (a, b) in [
                (right.beta, left.beta),
                (right.phi, left.phi),
                (right.controls.delta_a, left.controls.delta_a),
            ] {
                assert_relative_eq!(a, -b, epsilon = 1e-10);
            }
            let (r, l) = right.elevons();
            let (r2, l2) = left.elevons();
            assert_relative_eq!(r, l2, epsilon = 1e-10);
            assert_relative_eq!(l, r2, epsilon = 1e-10);
        }
    }

    /// ‖a − b‖₂ over every field.
    fn distance<S: StateVector>(a: &S, b: &S) -> f64 {
        a.to_vec()
            .iter()
            .zip(b.to_vec())
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    /// ‖f − ẋ*‖₂ of the 3D point mass over all seven fields.
    fn residual_3d(af: &Airframe, target: &TrimTarget, x: &point_mass_3d::State, u: &point_mass_3d::Controls) -> f64 {
        let f = PointMass3d { airframe: af.clone() }.derivative(x, u, &AirMass::default());
        distance(&f, &desired_3d(target))
    }

    #[test]
    fn point_mass_3d_closed_form_equals_numeric_and_meets_the_derivative() {
        let af = Airframe::zagi();
        let mut compared = 0;
        for target in grid() {
            let closed = trim_point_mass_3d(&af, &target);
            let numeric = trim_point_mass_3d_numeric(&af, &target);
            match (closed, numeric) {
                (Ok((xc, uc)), Ok((xn, un))) => {
                    compared += 1;
                    assert!(residual_3d(&af, &target, &xc, &uc) <= 1e-9, "{target:?}");
                    assert!(residual_3d(&af, &target, &xn, &un) <= 1e-9, "{target:?}");
                    for (a, b) in xc
                        .to_vec()
                        .iter()
                        .zip(xn.to_vec())
                        .chain(uc.to_vec().iter().zip(un.to_vec()))
                    {
                        assert!(
                            (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                            "{target:?}: {xc:?} {uc:?} vs {xn:?} {un:?}"
                        );
                    }
                    // The textbook case A value (level, straight): C_L = 2mg/(ρv²S), T = D.
                    if target.is_straight() && target.gamma == 0.0 {
                        let c_l = 2.0 * af.mass * af.gravity / (af.rho * target.va.powi(2) * af.wing_area);
                        assert_relative_eq!(uc.c_l, c_l, max_relative = 1e-14);
                        assert_eq!(xc.phi, 0.0);
                    }
                }
                (Err(a), Err(b)) => {
                    assert_eq!(a, b, "{target:?}");
                    // The 3D polar has no elevator term, so its drag is higher than the
                    // 6-DoF's: at 20 m/s it needs more than full throttle.
                    let (limit, required, _) = limit_of(a);
                    assert!(limit == "delta_t" && required > 1.0 && target.va == 20.0, "{target:?}");
                }
                (a, b) => panic!("{target:?}: closed form {a:?} but numeric {b:?}"),
            }
        }
        assert_eq!(
            compared,
            grid().len() - 12,
            "all but the 20 m/s points are inside the 3D envelope"
        );
    }

    #[test]
    fn point_mass_3d_envelope() {
        let af = Airframe::zagi();
        // 6 m/s needs C_L ≈ 2.6, far above the static C_L max ≈ 1.1.
        let (limit, required, bound) = limit_of(trim_point_mass_3d(&af, &TrimTarget::straight(6.0, 0.0)).unwrap_err());
        assert_eq!(limit, "c_l_max");
        assert_relative_eq!(
            required,
            2.0 * af.mass * af.gravity / (af.rho * 36.0 * af.wing_area),
            max_relative = 1e-12
        );
        assert_relative_eq!(bound, aero::lift_coefficient(&af, aero::alpha_stall(&af)));
        // 25 m/s climbing at 10°: thrust D + mg sin γ needs δt > 1.
        let (limit, required, bound) =
            limit_of(trim_point_mass_3d(&af, &TrimTarget::straight(25.0, 10.0 * DEG)).unwrap_err());
        assert_eq!((limit.as_str(), bound), ("delta_t", 1.0));
        assert!(required > 1.0);
        // The implied δt reproduces the thrust through the propeller model.
        let (_, c_l, thrust) = closed_form_3d(&af, &TrimTarget::straight(25.0, 10.0 * DEG));
        assert!(c_l > 0.0);
        assert_relative_eq!(aero::thrust(&af, 25.0, required), thrust, max_relative = 1e-12);
        // A 45° dive at 20 m/s needs more braking than a windmilling propeller gives
        // (T = D − m g sin 45° ≈ −9.6 N against −½ρS_prop C_prop Va² ≈ −8.0 N at δt = 0).
        let (limit, required, bound) =
            limit_of(trim_point_mass_3d_numeric(&af, &TrimTarget::straight(20.0, -45.0 * DEG)).unwrap_err());
        assert_eq!((limit.as_str(), bound), ("delta_t", 0.0));
        assert!(required < 0.0);
    }

    #[test]
    fn two_d_trims_meet_the_desired_derivative() {
        let g = 9.81;
        for v in [10.0, 15.0, 20.0] {
            for radius in [f64::INFINITY, f64::NEG_INFINITY, 80.0, -80.0, 150.0] {
                let turn_rate = if radius.is_infinite() { 0.0 } else { v / radius };
                let (x, u) = trim_coordinated_2d(g, v, radius).unwrap();
                let f = coordinated_2d::Coordinated2d { gravity: g }.derivative(&x, &u, &AirMass::default());
                let want = coordinated_2d::State {
                    x: v,
                    y: 0.0,
                    phi: 0.0,
                    psi: turn_rate,
                    v: 0.0,
                };
                let err = distance(&f, &want);
                assert!(err <= 1e-9, "coordinated {v} {radius}: {f:?}");
                // Banked into the turn.
                assert!(
                    x.phi * radius.signum() >= 0.0 && (x.phi != 0.0) == radius.is_finite(),
                    "{x:?}"
                );
                if radius.is_infinite() {
                    assert_eq!(x.phi, 0.0);
                }
                let (x, u) = trim_point_mass_2d(v, radius).unwrap();
                let f = point_mass_2d::PointMass2d.derivative(&x, &u, &AirMass::default());
                let want = point_mass_2d::State {
                    x: v,
                    y: 0.0,
                    v: 0.0,
                    psi: turn_rate,
                };
                let err = distance(&f, &want);
                assert!(err <= 1e-9, "point mass {v} {radius}: {f:?}");
            }
        }
    }

    /// Runs the 6-DoF open loop from a trim for `seconds` in calm air at dt = 0.01 and calls
    /// `each` with every state.
    fn fly(trim: &SixDofTrim, seconds: f64, mut each: impl FnMut(&crate::dynamics::models::six_dof::State, f64)) {
        let model = zagi();
        let mut sim = Simulator::new(model.clone(), trim.state.to_quaternion(), Wind::calm(), 0.01, 0).unwrap();
        let steps = (seconds / 0.01).round() as usize;
        for _ in 0..steps {
            let x = *sim.step(&trim.controls).unwrap();
            each(&x, model.air_data(&x, &AirMass::default()).va);
        }
    }

    #[test]
    fn straight_level_trim_holds_for_60_s() {
        let trim = trim_six_dof(&zagi(), &TrimTarget::straight(15.0, 0.0)).unwrap();
        let (mut dh, mut dva, mut dpsi) = (0.0_f64, 0.0_f64, 0.0_f64);
        fly(&trim, 60.0, |x, va| {
            dh = dh.max((x.altitude() - 100.0).abs());
            dva = dva.max((va - 15.0).abs());
            dpsi = dpsi.max(x.euler().2.abs());
        });
        println!("straight level 15 m/s, 60 s: |dh| ≤ {dh:.3e} m, |dVa| ≤ {dva:.3e} m/s, |dpsi| ≤ {dpsi:.3e}");
        // Every mode at 15 m/s is stable (see the linearize tests), so only round-off and
        // RK4's error on a constant-velocity state remain.
        assert!(dh < 1e-6, "altitude drift {dh}");
        assert!(dva < 1e-8, "airspeed drift {dva}");
        assert!(dpsi < 1e-12, "heading drift {dpsi}");
    }

    #[test]
    fn level_turn_trim_flies_its_circle_for_60_s() {
        let radius = 100.0;
        let trim = trim_six_dof(
            &zagi(),
            &TrimTarget {
                va: 15.0,
                gamma: 0.0,
                radius,
            },
        )
        .unwrap();
        // Centre: R to the right of the initial ground velocity (course χ0, which differs
        // from ψ = 0 by the sideslip).
        let ground = trim.desired_derivative();
        let chi0 = ground.pe.atan2(ground.pn);
        let centre = (-radius * chi0.sin(), radius * chi0.cos());
        let (mut dr, mut dh, mut dva) = (0.0_f64, 0.0_f64, 0.0_f64);
        fly(&trim, 60.0, |x, va| {
            let r = (x.pn - centre.0).hypot(x.pe - centre.1);
            dr = dr.max((r - radius).abs() / radius);
            dh = dh.max((x.altitude() - 100.0).abs());
            dva = dva.max((va - 15.0).abs());
        });
        println!(
            "turn R = 100 m at 15 m/s, 60 s: radius error ≤ {:.3e} %, |dh| ≤ {dh:.3e} m, |dVa| ≤ {dva:.3e} m/s (chi0 = {chi0:.5})",
            100.0 * dr
        );
        assert!(dr < 1e-6, "relative radius error {dr}");
        assert!(dh < 1e-6 && dva < 1e-8);
    }

    #[test]
    fn six_dof_lift_coefficient_matches_the_point_mass() {
        let model = zagi();
        let af = &model.airframe;
        let (mut worst, mut worst_turn) = (0.0_f64, 0.0_f64);
        for target in grid() {
            let Ok(trim) = trim_six_dof(&model, &target) else {
                continue;
            };
            let (_, c_l_3d, _) = closed_form_3d(af, &target);
            let va = target.va;
            let c_l_6 = aero::lift_coefficient(af, trim.alpha)
                + af.c_l_q * af.chord * trim.state.q / (2.0 * va)
                + af.c_l_delta_e * trim.controls.delta_e;
            let qs = 0.5 * af.rho * va * va * af.wing_area;
            let thrust = aero::thrust(af, va, trim.controls.delta_t);
            // The thrust acts along the body x axis, so T sin α of it lifts: straight flight
            // balances L + T sin α = m g cos γ exactly, i.e. C_L,6 = C_L,3D − T sin α / (q S).
            let thrust_lift = thrust * trim.alpha.sin() / qs;
            if target.is_straight() {
                assert!(
                    (c_l_6 + thrust_lift - c_l_3d).abs() < 1e-9,
                    "{target:?}: {c_l_6} {thrust_lift} {c_l_3d}"
                );
            } else {
                // In a turn the sideslip tilts the force balance a little too: the side force
                // and the thrust's lateral component carry part of the centripetal force.
                // Measured on the grid: ≤ 3.4e-5 of C_L after the thrust correction.
                let corrected = (c_l_6 + thrust_lift - c_l_3d).abs() / c_l_3d;
                worst_turn = worst_turn.max(corrected);
                assert!(
                    corrected <= 2e-4,
                    "{target:?}: {c_l_6} vs {c_l_3d}, thrust part {thrust_lift}"
                );
            }
            // Overall the two models' lift coefficients differ by the thrust's share, up to
            // 4 % of C_L on this grid (slow descents with the most braking thrust).
            worst = worst.max((c_l_6 - c_l_3d).abs() / c_l_3d);
            assert!((c_l_6 - c_l_3d).abs() <= thrust_lift.abs() + 2e-4 * c_l_3d);
        }
        println!(
            "C_L: 6-DoF vs 3D differ by ≤ {:.2} %; in turns, after the T sin α term, ≤ {worst_turn:.2e}",
            100.0 * worst
        );
        assert!(worst < 0.04);
    }

    #[test]
    fn outside_the_envelope_the_binding_limit_is_named() {
        let model = zagi();
        let stall = aero::alpha_stall(&model.airframe);
        // Fast steep climb: even full throttle is short of thrust.
        let (limit, required, bound) =
            limit_of(trim_six_dof(&model, &TrimTarget::straight(25.0, 10.0 * DEG)).unwrap_err());
        assert_eq!((limit.as_str(), bound), ("delta_t", 1.0));
        assert!(required > 1.0, "{required}");
        // 6 m/s: the lift needed (C_L ≈ 2.6) exceeds what the wing gives at any angle, so no
        // trim exists even with unlimited elevons. Stall binds: the elevons never do on the
        // way down, since at the slowest trim (the trimmed-lift peak, α ≈ 0.39) each elevon
        // needs only about −22° of its ±25°.
        let (limit, required, bound) = limit_of(trim_six_dof(&model, &TrimTarget::straight(6.0, 0.0)).unwrap_err());
        assert_eq!(limit, "alpha_stall");
        assert_eq!(bound, stall);
        assert!(required > stall, "{required}");
        // A steep 15° climb at 20 m/s: full throttle is short (δt ≈ 1.12). At 15 m/s the
        // same climb trims at δt ≈ 0.90: the Linear elevator drag makes the 6-DoF's drag
        // small (see `deflection_drag_form_sets_the_trim_throttle`).
        let (limit, required, _) = limit_of(trim_six_dof(&model, &TrimTarget::straight(20.0, 15.0 * DEG)).unwrap_err());
        assert_eq!(limit, "delta_t");
        assert!(required > 1.1, "{required}");
        let steep = trim_six_dof(&model, &TrimTarget::straight(15.0, 15.0 * DEG)).unwrap();
        assert!(steep.controls.delta_t > 0.85);
        // A 30° dive at 20 m/s: the windmilling propeller cannot brake enough (δt² < 0).
        let (limit, required, bound) =
            limit_of(trim_six_dof(&model, &TrimTarget::straight(20.0, -30.0 * DEG)).unwrap_err());
        assert_eq!((limit.as_str(), bound), ("delta_t", 0.0));
        assert!(required < 0.0);
        // Tighter elevons bind at slow speed: at 10 m/s each elevon needs about −16.8°.
        let tight = SixDof::new(Airframe {
            elevon_limit: 15.0 * DEG,
            ..Airframe::zagi()
        });
        let (limit, required, bound) = limit_of(trim_six_dof(&tight, &TrimTarget::straight(10.0, 0.0)).unwrap_err());
        assert!(limit == "elevon_right" || limit == "elevon_left");
        assert!(required < -15.0 * DEG && bound == -15.0 * DEG, "{required} {bound}");
        // In a turn the elevon that deflects more is the one named.
        let (limit, _, _) = limit_of(
            trim_six_dof(
                &tight,
                &TrimTarget {
                    va: 10.0,
                    gamma: 0.0,
                    radius: 80.0,
                },
            )
            .unwrap_err(),
        );
        let free = trim_six_dof(
            &model,
            &TrimTarget {
                va: 10.0,
                gamma: 0.0,
                radius: 80.0,
            },
        )
        .unwrap();
        let (r, l) = free.elevons();
        assert_eq!(
            limit,
            if r.abs() >= l.abs() {
                "elevon_right"
            } else {
                "elevon_left"
            }
        );
    }

    #[test]
    fn the_model_is_affine_in_the_throttle_square() {
        // The σ = δt² unknown and its extension below zero rely on this (module docs).
        let model = zagi();
        let t = trim_six_dof(
            &model,
            &TrimTarget {
                va: 15.0,
                gamma: 0.0,
                radius: 80.0,
            },
        )
        .unwrap();
        let at = |sigma: f64| derivative_at_throttle_square(&model, &t.state, 15.0, -0.2, 0.03, sigma).to_vec();
        let (f_a, f_b, f_neg) = (at(0.25), at(0.64), at(-0.3));
        for ((a, b), n) in f_a.iter().zip(&f_b).zip(&f_neg) {
            // Extrapolate the line through σ = 0.25 and 0.64 to σ = −0.3.
            let line = a + (b - a) * (-0.3 - 0.25) / (0.64 - 0.25);
            assert!((line - n).abs() <= 1e-12 * a.abs().max(1.0), "{line} vs {n}");
        }
        let direct = model.euler_derivative(
            &t.state,
            &Controls {
                delta_e: -0.2,
                delta_a: 0.03,
                delta_t: 0.8,
            },
            &AirMass::default(),
        );
        assert_eq!(direct.to_vec(), f_b);
    }

    #[test]
    fn a_trim_that_cannot_exist_for_another_reason_is_a_numerical_error() {
        // No propeller authority (C_prop = 0): the thrust balance has no unknown left.
        let model = SixDof::new(Airframe {
            c_prop: 0.0,
            ..Airframe::zagi()
        });
        match trim_six_dof(&model, &TrimTarget::straight(15.0, 0.0)) {
            Err(Error::Numerical(message)) => assert!(message.contains("did not converge"), "{message}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn stall_speed_and_low_speed_limits() {
        // Scan down from 10 m/s in 0.1 m/s steps: which limit ends the level trims, and where.
        let model = zagi();
        let mut last_ok = None;
        let mut first_fail = None;
        for i in 0..=40 {
            let va = 10.0 - 0.1 * i as f64;
            match trim_six_dof(&model, &TrimTarget::straight(va, 0.0)) {
                Ok(t) if first_fail.is_none() => last_ok = Some((va, t)),
                Ok(_) => {}
                Err(e) => {
                    if first_fail.is_none() {
                        first_fail = Some((va, limit_of(e)));
                    }
                }
            }
        }
        let (va_ok, t) = last_ok.unwrap();
        let (va_fail, (limit, required, _)) = first_fail.unwrap();
        println!(
            "slowest level trim {va_ok:.1} m/s (alpha {:.4}, delta_e {:.4}, delta_t {:.4}); at {va_fail:.1} m/s: {limit} needs {required:.4}",
            t.alpha, t.controls.delta_e, t.controls.delta_t
        );
        // With the Linear elevator drag the slow trims' drag turns negative (δe ≈ −0.65), so
        // the throttle floor binds before the stall: the propeller cannot brake enough.
        assert_eq!(limit, "delta_t");
        assert!(required < 0.0);
        assert!((9.0..9.6).contains(&va_fail), "{va_fail}");
        // With the throttle free (Absolute drag: deflection always adds drag) the stall ends
        // the trims instead.
        let abs = SixDof::new(Airframe {
            deflection_drag: DeflectionDrag::Absolute,
            ..Airframe::zagi()
        });
        let mut seen = None;
        for i in 0..=40 {
            let va = 10.0 - 0.1 * i as f64;
            if let Err(e) = trim_six_dof(&abs, &TrimTarget::straight(va, 0.0)) {
                seen = Some((va, limit_of(e)));
                break;
            }
        }
        let (va_stall, (limit, _, _)) = seen.unwrap();
        println!("Absolute drag: level trims end at {va_stall:.1} m/s with {limit}");
        assert_eq!(limit, "alpha_stall");
    }

    #[test]
    fn deflection_drag_form_sets_the_trim_throttle() {
        let model = zagi();
        assert_eq!(model.airframe.deflection_drag, DeflectionDrag::Linear);
        let af = &model.airframe;
        let trim = trim_six_dof(&model, &TrimTarget::straight(15.0, 0.0)).unwrap();
        let thrust = aero::thrust(af, 15.0, trim.controls.delta_t);
        println!(
            "Linear, 15 m/s level: alpha {:.5}, delta_e {:.5}, delta_t {:.5} (exit speed {:.3} m/s), T = {thrust:.4} N",
            trim.alpha,
            trim.controls.delta_e,
            trim.controls.delta_t,
            af.k_motor * trim.controls.delta_t
        );
        // Braking thrust: δt < Va / k_motor = 0.75, T < 0.
        assert!(trim.controls.delta_t < 15.0 / af.k_motor);
        assert!(thrust < 0.0);
        assert_relative_eq!(trim.controls.delta_t, 0.55015, epsilon = 5e-5);
        assert_relative_eq!(trim.controls.delta_e, -0.27275, epsilon = 5e-5);
        assert_relative_eq!(trim.alpha, 0.11520, epsilon = 5e-5);
        assert_relative_eq!(thrust, -2.0694, epsilon = 5e-4);

        let abs = SixDof::new(Airframe {
            deflection_drag: DeflectionDrag::Absolute,
            ..Airframe::zagi()
        });
        let (limit, required, _) = limit_of(trim_six_dof(&abs, &TrimTarget::straight(15.0, 0.0)).unwrap_err());
        println!("Absolute, 15 m/s level: {limit} would need {required:.4}");
        assert_eq!(limit, "delta_t");
        assert!(required > 1.0);
        let slow = trim_six_dof(&abs, &TrimTarget::straight(12.0, 0.0)).unwrap();
        println!(
            "Absolute, 12 m/s level: alpha {:.5}, delta_e {:.5}, delta_t {:.5}",
            slow.alpha, slow.controls.delta_e, slow.controls.delta_t
        );
        assert!(slow.residual <= 1e-9);
        assert!(slow.controls.delta_t > 12.0 / abs.airframe.k_motor, "positive thrust");
    }

    #[test]
    fn level_trim_table() {
        let model = zagi();
        println!("va, alpha, theta, delta_e, delta_t, elevons (right, left)");
        let mut previous_alpha = f64::INFINITY;
        for va in [10.0, 12.0, 15.0, 20.0] {
            let t = trim_six_dof(&model, &TrimTarget::straight(va, 0.0)).unwrap();
            let (r, l) = t.elevons();
            println!(
                "{va:5.1} {:.5} {:.5} {:.5} {:.5} ({r:.5}, {l:.5}) iterations {} residual {:.1e}",
                t.alpha, t.theta, t.controls.delta_e, t.controls.delta_t, t.iterations, t.residual
            );
            assert!(t.alpha < previous_alpha, "α falls with speed");
            previous_alpha = t.alpha;
            assert_relative_eq!(t.theta, t.alpha, epsilon = 1e-12);
        }
        for (va, radius) in [(12.0, 80.0), (15.0, 80.0), (15.0, 100.0), (20.0, 80.0)] {
            let t = trim_six_dof(&model, &TrimTarget { va, gamma: 0.0, radius }).unwrap();
            println!(
                "turn {va} m/s R {radius}: alpha {:.5} beta {:.5} phi {:.5} theta {:.5} delta_e {:.5} delta_a {:.5} delta_t {:.5}",
                t.alpha, t.beta, t.phi, t.theta, t.controls.delta_e, t.controls.delta_a, t.controls.delta_t
            );
        }
    }
}
