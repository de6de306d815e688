//! The operating-point feed-forward both autopilot families share: surface authority
//! split ([`SurfaceLimits`]) and the trim schedule on airspeed ([`TrimSchedule`]).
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

use crate::analysis::trim::SixDofTrim;
use crate::dynamics::models::six_dof::Controls;
use crate::dynamics::params::{Airframe, ThrustModel};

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

/// The aileron authority of both autopilots' designs, as a fraction of each elevon's limit:
/// 0.25 rad of the Zagi's 25° elevons, the throw their loops were tuned with (each elevon
/// keeps ≥ 0.25 rad for pitch at the Zagi's approach trim), 57 % of the limit on any airframe.
pub const AILERON_AUTHORITY: f64 = 0.25 / 25f64.to_radians();

/// The elevator authority of both autopilots' designs, as a fraction of each elevon's limit:
/// 0.2 rad of the Zagi's 25° elevons, 46 % of the limit on any airframe.
pub const ELEVATOR_AUTHORITY: f64 = 0.2 / 25f64.to_radians();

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
    /// Trim thrust fraction σ* ([`crate::dynamics::aero::thrust_fraction`]; δt*² for the
    /// book's thrust law).
    pub sigma: f64,
    /// The airframe's thrust law and k_motor, to turn a thrust fraction into a throttle.
    thrust_model: ThrustModel,
    k_motor: f64,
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
            sigma: crate::dynamics::aero::thrust_fraction(af, va, trim.controls.delta_t),
            thrust_model: af.thrust_model,
            k_motor: af.k_motor,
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

    /// The throttle of thrust fraction `sigma` at airspeed `va` (√σ for the book's law).
    #[inline]
    pub fn throttle(&self, sigma: f64, va: f64) -> f64 {
        self.thrust_model.throttle_for_fraction(self.k_motor, va, sigma)
    }

    /// Thrust-fraction feed-forward for climb rate `climb_rate` at airspeed `va`.
    #[inline]
    pub fn sigma_for_climb(&self, climb_rate: f64, va: f64) -> f64 {
        let sin_gamma = (climb_rate / va.max(1.0)).clamp(-0.5, 0.5);
        self.sigma + self.gravity * (sin_gamma - self.gamma.sin()) / self.thrust_per_sigma
    }
}
