//! The 6-DoF rigid-body model of the Zagi (thesis §2.5, eqs. 2.41–2.72; book ch. 3–4).
//!
//! Frames: inertial NED; body forward-right-down. State: NED position (m), body velocity
//! (u, v, w) (m/s, inertial velocity resolved in body axes), attitude quaternion
//! (e0, e1, e2, e3) rotating body to NED, body rates (p, q, r) (rad/s).
//!
//! The attitude is integrated as a quaternion (no gimbal lock); the thesis' Euler-angle
//! kinematics (eq. 2.48) are provided by [`SixDof::euler_derivative`] for linearization
//! and serve as the test oracle of the quaternion form. Both call the same force and
//! moment model ([`SixDof::body_dynamics`]), so there is one model.
//!
//! Forces (body axes): gravity Rᵀ[0, 0, mg] (eq. 2.58); lift and drag rotated from the
//! stability frame, F_x = −D cos α + L sin α, F_z = −D sin α − L cos α (eq. 2.72); side
//! force; thrust along x (eq. 2.60). Moments: rolling ℓ, pitching m, yawing n (eq. 2.62),
//! linear in β, p, q, r and the surfaces. Angular accelerations from eq. 2.57 through the
//! book's Γ constants, which equal the thesis' τ = J_x J_z − J_xz² forms.
//!
//! Dimensional rate terms are written as ½ρS·Va·(b/2)·C_p·p instead of
//! ½ρVa²S·C_p·p b/(2Va), which is the same number but stays finite at Va = 0.

use nalgebra::{Matrix3, Vector3};

use super::{AirMass, Model, Surfaces};
use crate::dynamics::actuators::Channels;
use crate::dynamics::aero;
use crate::dynamics::params::{AeroFrame, Airframe};
use crate::named_vector;

/// Quaternion-attitude state of the rigid body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// North position, m.
    pub pn: f64,
    /// East position, m.
    pub pe: f64,
    /// Down position, m (altitude h = −pd).
    pub pd: f64,
    /// Body x velocity, m/s.
    pub u: f64,
    /// Body y velocity, m/s.
    pub v: f64,
    /// Body z velocity, m/s.
    pub w: f64,
    /// Quaternion scalar part.
    pub e0: f64,
    /// Quaternion x part.
    pub e1: f64,
    /// Quaternion y part.
    pub e2: f64,
    /// Quaternion z part.
    pub e3: f64,
    /// Roll rate, rad/s.
    pub p: f64,
    /// Pitch rate, rad/s.
    pub q: f64,
    /// Yaw rate, rad/s.
    pub r: f64,
}
named_vector!(State {
    pn,
    pe,
    pd,
    u,
    v,
    w,
    e0,
    e1,
    e2,
    e3,
    p,
    q,
    r
});

/// Euler-angle state (thesis' 12 states): the form used for trim and linearization.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EulerState {
    /// North position, m.
    pub pn: f64,
    /// East position, m.
    pub pe: f64,
    /// Down position, m.
    pub pd: f64,
    /// Body x velocity, m/s.
    pub u: f64,
    /// Body y velocity, m/s.
    pub v: f64,
    /// Body z velocity, m/s.
    pub w: f64,
    /// Roll angle, rad.
    pub phi: f64,
    /// Pitch angle, rad.
    pub theta: f64,
    /// Yaw (heading) angle, rad.
    pub psi: f64,
    /// Roll rate, rad/s.
    pub p: f64,
    /// Pitch rate, rad/s.
    pub q: f64,
    /// Yaw rate, rad/s.
    pub r: f64,
}
named_vector!(EulerState {
    pn,
    pe,
    pd,
    u,
    v,
    w,
    phi,
    theta,
    psi,
    p,
    q,
    r
});

/// Virtual control surfaces and throttle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Controls {
    /// Elevator δe = δer + δel, rad (+ pitches nose down).
    pub delta_e: f64,
    /// Aileron δa = −δer + δel, rad (+ rolls right wing down).
    pub delta_a: f64,
    /// Throttle δt, 0…1.
    pub delta_t: f64,
}
named_vector!(Controls {
    delta_e,
    delta_a,
    delta_t
});

impl Controls {
    /// Controls of elevator `delta_e`, aileron `delta_a` (rad) and throttle `delta_t`.
    pub const fn new(delta_e: f64, delta_a: f64, delta_t: f64) -> Controls {
        Controls {
            delta_e,
            delta_a,
            delta_t,
        }
    }

    /// Physical elevon deflections (right, left), rad: δer = (δe − δa)/2, δel = (δe + δa)/2.
    pub fn elevons(&self) -> (f64, f64) {
        (0.5 * (self.delta_e - self.delta_a), 0.5 * (self.delta_e + self.delta_a))
    }
    /// Virtual surfaces from physical elevons (right, left).
    pub fn from_elevons(right: f64, left: f64, delta_t: f64) -> Self {
        Controls {
            delta_e: right + left,
            delta_a: left - right,
            delta_t,
        }
    }
}

/// Air-relative quantities at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirData {
    /// Airspeed, m/s.
    pub va: f64,
    /// Angle of attack, rad.
    pub alpha: f64,
    /// Sideslip angle, rad.
    pub beta: f64,
}

/// Air data from the body velocity, the body-to-NED rotation and the air mass
/// (thesis eqs. 2.77–2.78): v_a = v_body − Rᵀ w_steady − w_gust.
#[inline]
pub fn air_data(rotation: &Matrix3<f64>, velocity_body: &Vector3<f64>, air: &AirMass) -> AirData {
    air_data_with_trig(rotation, velocity_body, air).0
}

/// sin α, cos α, sin β and cos β of the air-relative velocity.
#[derive(Debug, Clone, Copy)]
struct AirTrig {
    sin_alpha: f64,
    cos_alpha: f64,
    sin_beta: f64,
    cos_beta: f64,
}

/// Air data plus its angles' sines and cosines, taken from the velocity components rather
/// than by trigonometry: the derivative is the simulator's hot path.
#[inline]
fn air_data_with_trig(rotation: &Matrix3<f64>, velocity_body: &Vector3<f64>, air: &AirMass) -> (AirData, AirTrig) {
    let rel = velocity_body - rotation.tr_mul(&air.steady_ned) - air.gust_body;
    let va = rel.norm();
    let alpha = crate::math::atan2(rel.z, rel.x);
    let beta = if va > 0.0 {
        (rel.y / va).clamp(-1.0, 1.0).asin()
    } else {
        0.0
    };
    // Plain sqrt, not hypot: components are O(10) m/s, far from overflow, and hypot is slow.
    let xz = (rel.x * rel.x + rel.z * rel.z).sqrt();
    let (sin_alpha, cos_alpha) = if xz > 0.0 { (rel.z / xz, rel.x / xz) } else { (0.0, 1.0) };
    let (sin_beta, cos_beta) = if va > 0.0 {
        ((rel.y / va).clamp(-1.0, 1.0), xz / va)
    } else {
        (0.0, 1.0)
    };
    let trig = AirTrig {
        sin_alpha,
        cos_alpha,
        sin_beta,
        cos_beta,
    };
    (AirData { va, alpha, beta }, trig)
}

/// Body-to-NED rotation of a unit quaternion (Beard & McLain, Appendix B; the thesis' R_bI).
#[inline]
pub fn rotation_from_quaternion(e0: f64, e1: f64, e2: f64, e3: f64) -> Matrix3<f64> {
    Matrix3::new(
        e0 * e0 + e1 * e1 - e2 * e2 - e3 * e3,
        2.0 * (e1 * e2 - e3 * e0),
        2.0 * (e1 * e3 + e2 * e0),
        2.0 * (e1 * e2 + e3 * e0),
        e0 * e0 - e1 * e1 + e2 * e2 - e3 * e3,
        2.0 * (e2 * e3 - e1 * e0),
        2.0 * (e1 * e3 - e2 * e0),
        2.0 * (e2 * e3 + e1 * e0),
        e0 * e0 - e1 * e1 - e2 * e2 + e3 * e3,
    )
}

/// Body-to-NED rotation for Euler angles applied yaw ψ, then pitch θ, then roll φ.
pub fn rotation_from_euler(phi: f64, theta: f64, psi: f64) -> Matrix3<f64> {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = psi.sin_cos();
    Matrix3::new(
        ct * cp,
        sf * st * cp - cf * sp,
        cf * st * cp + sf * sp,
        ct * sp,
        sf * st * sp + cf * cp,
        cf * st * sp - sf * cp,
        -st,
        sf * ct,
        cf * ct,
    )
}

/// Unit quaternion (e0, e1, e2, e3) of the Euler angles (φ, θ, ψ).
pub fn quaternion_from_euler(phi: f64, theta: f64, psi: f64) -> [f64; 4] {
    let (sf, cf) = (0.5 * phi).sin_cos();
    let (st, ct) = (0.5 * theta).sin_cos();
    let (sp, cp) = (0.5 * psi).sin_cos();
    [
        cp * ct * cf + sp * st * sf,
        cp * ct * sf - sp * st * cf,
        cp * st * cf + sp * ct * sf,
        sp * ct * cf - cp * st * sf,
    ]
}

/// Euler angles (φ, θ, ψ) of a unit quaternion; ψ in (−π, π].
pub fn euler_from_quaternion(e0: f64, e1: f64, e2: f64, e3: f64) -> (f64, f64, f64) {
    let phi = (2.0 * (e0 * e1 + e2 * e3)).atan2(e0 * e0 + e3 * e3 - e1 * e1 - e2 * e2);
    let theta = (2.0 * (e0 * e2 - e1 * e3)).clamp(-1.0, 1.0).asin();
    let psi = (2.0 * (e0 * e3 + e1 * e2)).atan2(e0 * e0 + e1 * e1 - e2 * e2 - e3 * e3);
    (phi, theta, psi)
}

impl State {
    /// Body-to-NED rotation of this state's quaternion.
    #[inline]
    pub fn rotation(&self) -> Matrix3<f64> {
        rotation_from_quaternion(self.e0, self.e1, self.e2, self.e3)
    }
    /// Body velocity (u, v, w).
    #[inline]
    pub fn velocity_body(&self) -> Vector3<f64> {
        Vector3::new(self.u, self.v, self.w)
    }
    /// Euler angles (φ, θ, ψ).
    pub fn euler(&self) -> (f64, f64, f64) {
        euler_from_quaternion(self.e0, self.e1, self.e2, self.e3)
    }
    /// The same state with Euler-angle attitude.
    pub fn to_euler(&self) -> EulerState {
        let (phi, theta, psi) = self.euler();
        EulerState {
            pn: self.pn,
            pe: self.pe,
            pd: self.pd,
            u: self.u,
            v: self.v,
            w: self.w,
            phi,
            theta,
            psi,
            p: self.p,
            q: self.q,
            r: self.r,
        }
    }
    /// Altitude h = −pd, m.
    pub fn altitude(&self) -> f64 {
        -self.pd
    }
}

impl EulerState {
    /// This state's body velocity taken as air-relative, moved into a steady wind
    /// `steady_ned` (NED, m/s): the body components of the wind added to (u, v, w).
    pub fn in_steady_wind(&self, steady_ned: &Vector3<f64>) -> EulerState {
        let wind_body = rotation_from_euler(self.phi, self.theta, self.psi).tr_mul(steady_ned);
        EulerState {
            u: self.u + wind_body.x,
            v: self.v + wind_body.y,
            w: self.w + wind_body.z,
            ..*self
        }
    }

    /// The same state with quaternion attitude.
    pub fn to_quaternion(&self) -> State {
        let [e0, e1, e2, e3] = quaternion_from_euler(self.phi, self.theta, self.psi);
        State {
            pn: self.pn,
            pe: self.pe,
            pd: self.pd,
            u: self.u,
            v: self.v,
            w: self.w,
            e0,
            e1,
            e2,
            e3,
            p: self.p,
            q: self.q,
            r: self.r,
        }
    }
}

/// Translational and rotational rates that both attitude forms share.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyRates {
    /// NED position rate, m/s.
    pub position_dot: Vector3<f64>,
    /// Body velocity rate (u̇, v̇, ẇ), m/s².
    pub velocity_dot: Vector3<f64>,
    /// Body angular acceleration (ṗ, q̇, ṙ), rad/s².
    pub rates_dot: Vector3<f64>,
}

/// Total force (N) and moment (N m) in body axes, with the air data they came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench {
    /// Force, body axes, N.
    pub force: Vector3<f64>,
    /// Moment about the centre of mass, body axes, N m.
    pub moment: Vector3<f64>,
    /// Air data at this state.
    pub air: AirData,
}

/// The 6-DoF model of one airframe; inertia constants are computed once here.
#[derive(Debug, Clone)]
pub struct SixDof {
    /// The airframe.
    pub airframe: Airframe,
    gamma: [f64; 9],
}

impl SixDof {
    /// Builds the model; the airframe is assumed validated ([`Airframe::validate`]).
    pub fn new(airframe: Airframe) -> Self {
        let (jx, jy, jz, jxz) = (airframe.jx, airframe.jy, airframe.jz, airframe.jxz);
        // Book eq. 3.13: Γ = J_x J_z − J_xz² (the thesis' τ).
        let g0 = jx * jz - jxz * jxz;
        let gamma = [
            g0,
            jxz * (jx - jy + jz) / g0,
            (jz * (jz - jy) + jxz * jxz) / g0,
            jz / g0,
            jxz / g0,
            (jz - jx) / jy,
            jxz / jy,
            ((jx - jy) * jx + jxz * jxz) / g0,
            jx / g0,
        ];
        SixDof { airframe, gamma }
    }

    /// Forces and moments in body axes (thesis eqs. 2.58–2.72), the rate terms on the
    /// air-relative rates `rates − air.gust_rates`.
    #[inline]
    pub fn wrench(
        &self,
        rotation: &Matrix3<f64>,
        velocity_body: &Vector3<f64>,
        rates: &Vector3<f64>,
        u: &Controls,
        air: &AirMass,
    ) -> Wrench {
        let af = &self.airframe;
        let (ad, trig) = air_data_with_trig(rotation, velocity_body, air);
        let (sa, ca) = (trig.sin_alpha, trig.cos_alpha);
        // The aerodynamic rate terms see the rates relative to the air (rotational gusts).
        let (p, q, r) = (
            rates.x - air.gust_rates.x,
            rates.y - air.gust_rates.y,
            rates.z - air.gust_rates.z,
        );
        let va2 = ad.va * ad.va;
        let half_rho_s = 0.5 * af.rho * af.wing_area;
        let half_c = 0.5 * af.chord;
        let half_b = 0.5 * af.span;

        let sigma = aero::stall_blend(af, ad.alpha);
        let lift = half_rho_s
            * (va2 * (aero::lift_coefficient_blended(af, ad.alpha, sigma, sa, ca) + af.c_l_delta_e * u.delta_e)
                + ad.va * half_c * af.c_l_q * q);
        let drag = half_rho_s
            * (va2 * (aero::drag_coefficient_beta(af, ad.alpha, ad.beta) + aero::deflection_drag(af, u.delta_e))
                + ad.va * half_c * af.c_d_q * q);
        let side = half_rho_s
            * (va2 * (af.c_y_0 + af.c_y_beta * ad.beta + af.c_y_delta_a * u.delta_a)
                + ad.va * half_b * (af.c_y_p * p + af.c_y_r * r));
        let thrust = aero::thrust(af, ad.va, u.delta_t);
        let gravity_body = rotation.tr_mul(&Vector3::new(0.0, 0.0, af.mass * af.gravity));
        // Aerodynamic force plus thrust along body x.
        let aero_force = match af.aero_frame {
            AeroFrame::Stability => Vector3::new(-drag * ca + lift * sa + thrust, side, -drag * sa - lift * ca),
            AeroFrame::Wind => {
                // R(α, β)ᵀ [−D, Y, −L]: the wind frame's axes in the body.
                let (sb, cb) = (trig.sin_beta, trig.cos_beta);
                let along = -drag * cb - side * sb;
                Vector3::new(
                    along * ca + lift * sa + thrust,
                    -drag * sb + side * cb,
                    along * sa - lift * ca,
                )
            }
        };
        let force = gravity_body + aero_force;

        let prop_torque = -af.k_t_p * (af.k_omega * u.delta_t).powi(2);
        let roll = half_rho_s
            * af.span
            * (va2 * (af.c_ell_0 + af.c_ell_beta * ad.beta + af.c_ell_delta_a * u.delta_a)
                + ad.va * half_b * (af.c_ell_p * p + af.c_ell_r * r))
            + prop_torque;
        let pitch = half_rho_s
            * af.chord
            * (va2 * (aero::pitching_moment_coefficient(af, ad.alpha, sigma, sa) + af.c_m_delta_e * u.delta_e)
                + ad.va * half_c * af.c_m_q * q);
        let yaw = half_rho_s
            * af.span
            * (va2 * (af.c_n_0 + af.c_n_beta * ad.beta + af.c_n_delta_a * u.delta_a)
                + ad.va * half_b * (af.c_n_p * p + af.c_n_r * r));
        Wrench {
            force,
            moment: Vector3::new(roll, pitch, yaw),
            air: ad,
        }
    }

    /// Newton–Euler equations (thesis eqs. 2.41, 2.52, 2.57) for a given attitude matrix.
    #[inline]
    pub fn body_dynamics(
        &self,
        rotation: &Matrix3<f64>,
        velocity_body: &Vector3<f64>,
        rates: &Vector3<f64>,
        u: &Controls,
        air: &AirMass,
    ) -> BodyRates {
        let wrench = self.wrench(rotation, velocity_body, rates, u, air);
        let (p, q, r) = (rates.x, rates.y, rates.z);
        let vel = velocity_body;
        let inv_m = 1.0 / self.airframe.mass;
        let velocity_dot = Vector3::new(
            r * vel.y - q * vel.z + wrench.force.x * inv_m,
            p * vel.z - r * vel.x + wrench.force.y * inv_m,
            q * vel.x - p * vel.y + wrench.force.z * inv_m,
        );
        let [_, g1, g2, g3, g4, g5, g6, g7, g8] = self.gamma;
        let (l, m, n) = (wrench.moment.x, wrench.moment.y, wrench.moment.z);
        let rates_dot = Vector3::new(
            g1 * p * q - g2 * q * r + g3 * l + g4 * n,
            g5 * p * r - g6 * (p * p - r * r) + m / self.airframe.jy,
            g7 * p * q - g1 * q * r + g4 * l + g8 * n,
        );
        BodyRates {
            position_dot: rotation * vel,
            velocity_dot,
            rates_dot,
        }
    }

    /// The thesis' 12-state Euler-angle derivative (eq. 2.48 for the attitude).
    pub fn euler_derivative(&self, x: &EulerState, u: &Controls, air: &AirMass) -> EulerState {
        let rotation = rotation_from_euler(x.phi, x.theta, x.psi);
        let rates = Vector3::new(x.p, x.q, x.r);
        let d = self.body_dynamics(&rotation, &Vector3::new(x.u, x.v, x.w), &rates, u, air);
        let (sf, cf) = x.phi.sin_cos();
        let (tt, ct) = (x.theta.tan(), x.theta.cos());
        EulerState {
            pn: d.position_dot.x,
            pe: d.position_dot.y,
            pd: d.position_dot.z,
            u: d.velocity_dot.x,
            v: d.velocity_dot.y,
            w: d.velocity_dot.z,
            phi: x.p + (x.q * sf + x.r * cf) * tt,
            theta: x.q * cf - x.r * sf,
            psi: (x.q * sf + x.r * cf) / ct,
            p: d.rates_dot.x,
            q: d.rates_dot.y,
            r: d.rates_dot.z,
        }
    }

    /// Air data of a state in an air mass.
    pub fn air_data(&self, x: &State, air: &AirMass) -> AirData {
        air_data(&x.rotation(), &x.velocity_body(), air)
    }
}

impl Model for SixDof {
    type State = State;
    type Controls = Controls;
    const USES_WIND: bool = true;
    fn span(&self) -> f64 {
        self.airframe.span
    }

    #[inline]
    fn derivative(&self, x: &State, u: &Controls, air: &AirMass) -> State {
        let rotation = x.rotation();
        let d = self.body_dynamics(&rotation, &x.velocity_body(), &Vector3::new(x.p, x.q, x.r), u, air);
        let (p, q, r) = (x.p, x.q, x.r);
        State {
            pn: d.position_dot.x,
            pe: d.position_dot.y,
            pd: d.position_dot.z,
            u: d.velocity_dot.x,
            v: d.velocity_dot.y,
            w: d.velocity_dot.z,
            e0: 0.5 * (-p * x.e1 - q * x.e2 - r * x.e3),
            e1: 0.5 * (p * x.e0 + r * x.e2 - q * x.e3),
            e2: 0.5 * (q * x.e0 - r * x.e1 + p * x.e3),
            e3: 0.5 * (r * x.e0 + q * x.e1 - p * x.e2),
            p: d.rates_dot.x,
            q: d.rates_dot.y,
            r: d.rates_dot.z,
        }
    }

    /// Saturates each physical elevon at ±`elevon_limit` and the throttle to [0, 1].
    /// Clipping the elevons (not δe and δa separately) is what the hardware does: a large
    /// aileron command eats into the elevator authority.
    fn apply_limits(&self, u: &Controls) -> Controls {
        let lim = self.airframe.elevon_limit;
        let (right, left) = u.elevons();
        let delta_t = u.delta_t.clamp(0.0, 1.0);
        if right.abs() <= lim && left.abs() <= lim {
            // Unsaturated surfaces pass through bit for bit (no mixing round-off).
            return Controls { delta_t, ..*u };
        }
        Controls::from_elevons(right.clamp(-lim, lim), left.clamp(-lim, lim), delta_t)
    }

    /// RK4 does not keep |e| = 1 exactly; renormalizing after each step does.
    fn normalize(&self, x: &State) -> State {
        let n = (x.e0 * x.e0 + x.e1 * x.e1 + x.e2 * x.e2 + x.e3 * x.e3).sqrt();
        State {
            e0: x.e0 / n,
            e1: x.e1 / n,
            e2: x.e2 / n,
            e3: x.e3 / n,
            ..*x
        }
    }

    fn altitude(&self, x: &State) -> f64 {
        -x.pd
    }

    fn airspeed(&self, x: &State, air: &AirMass) -> f64 {
        (x.velocity_body() - x.rotation().tr_mul(&air.steady_ned) - air.gust_body).norm()
    }
}

impl Surfaces for SixDof {
    fn to_channels(u: &Controls) -> Channels {
        let (right, left) = u.elevons();
        [right, left, u.delta_t]
    }
    fn from_channels(c: &Channels) -> Controls {
        Controls::from_elevons(c[0], c[1], c[2])
    }
    fn surface_limit(&self) -> f64 {
        self.airframe.elevon_limit
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::integrate::{rk4_step, StateVector};
    use approx::assert_relative_eq;
    use nalgebra::Matrix3;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The X8's aerodynamic force is R(α, β)ᵀ [−D, Y, −L] (wind frame), built here from the
    /// two elementary rotations and the coefficients written out; the Zagi's, in the
    /// stability frame, is the same at β = 0.
    #[test]
    fn wind_frame_force_matches_the_rotated_wind_axes() {
        let af = Airframe::x8();
        let model = SixDof::new(af.clone());
        let (alpha, beta, va) = (0.08_f64, 0.15_f64, 14.0_f64);
        let velocity = Vector3::new(
            va * alpha.cos() * beta.cos(),
            va * beta.sin(),
            va * alpha.sin() * beta.cos(),
        );
        let rotation = Matrix3::identity();
        let u = Controls {
            delta_e: -0.1,
            delta_a: 0.05,
            delta_t: 0.0,
        };
        let w = model.wrench(&rotation, &velocity, &Vector3::zeros(), &u, &AirMass::default());
        let qs = 0.5 * af.rho * va * va * af.wing_area;
        let lift = qs * (aero::lift_coefficient(&af, alpha) + af.c_l_delta_e * u.delta_e);
        let drag = qs * (aero::drag_coefficient_beta(&af, alpha, beta) + af.c_d_delta_e * u.delta_e * u.delta_e);
        let side = qs * (af.c_y_beta * beta + af.c_y_delta_a * u.delta_a);
        let (sa, ca, sb, cb) = (alpha.sin(), alpha.cos(), beta.sin(), beta.cos());
        let body_from_stability = Matrix3::new(ca, 0.0, -sa, 0.0, 1.0, 0.0, sa, 0.0, ca);
        let stability_from_wind = Matrix3::new(cb, -sb, 0.0, sb, cb, 0.0, 0.0, 0.0, 1.0);
        let thrust = aero::thrust(&af, va, 0.0);
        let expected = body_from_stability * stability_from_wind * Vector3::new(-drag, side, -lift)
            + Vector3::new(thrust, 0.0, af.mass * af.gravity);
        for i in 0..3 {
            assert_relative_eq!(w.force[i], expected[i], max_relative = 1e-12, epsilon = 1e-12);
        }
        let stability = SixDof::new(Airframe {
            aero_frame: crate::dynamics::params::AeroFrame::Stability,
            ..af
        });
        let level = Vector3::new(va * alpha.cos(), 0.0, va * alpha.sin());
        let (a, b) = (
            model.wrench(&rotation, &level, &Vector3::zeros(), &u, &AirMass::default()),
            stability.wrench(&rotation, &level, &Vector3::zeros(), &u, &AirMass::default()),
        );
        assert_relative_eq!(a.force, b.force, max_relative = 1e-12);
    }

    fn random_euler_state(rng: &mut ChaCha8Rng) -> EulerState {
        EulerState {
            pn: rng.random_range(-500.0..500.0),
            pe: rng.random_range(-500.0..500.0),
            pd: rng.random_range(-200.0..-1.0),
            u: rng.random_range(8.0..25.0),
            v: rng.random_range(-3.0..3.0),
            w: rng.random_range(-3.0..4.0),
            phi: rng.random_range(-1.0..1.0),
            theta: rng.random_range(-0.6..0.6),
            psi: rng.random_range(-3.0..3.0),
            p: rng.random_range(-1.5..1.5),
            q: rng.random_range(-1.0..1.0),
            r: rng.random_range(-1.0..1.0),
        }
    }

    fn random_controls(rng: &mut ChaCha8Rng) -> Controls {
        Controls {
            delta_e: rng.random_range(-0.5..0.5),
            delta_a: rng.random_range(-0.3..0.3),
            delta_t: rng.random_range(0.0..1.0),
        }
    }

    fn random_air(rng: &mut ChaCha8Rng) -> AirMass {
        AirMass {
            steady_ned: Vector3::new(
                rng.random_range(-5.0..5.0),
                rng.random_range(-5.0..5.0),
                rng.random_range(-1.0..1.0),
            ),
            gust_body: Vector3::new(
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
                rng.random_range(-1.0..1.0),
            ),
            gust_rates: Vector3::zeros(),
        }
    }

    /// The thesis' equations written out independently: Euler rotation (2.41), gravity in
    /// body axes (2.58), translational (2.52) and rotational (2.57, with τ = JxJz − Jxz²)
    /// dynamics, and the Euler kinematics (2.48). Only the aerodynamic coefficients are
    /// shared with the model (through `wrench` minus gravity).
    fn thesis_euler_derivative(model: &SixDof, x: &EulerState, u: &Controls, air: &AirMass) -> EulerState {
        let af = &model.airframe;
        let (sf, cf) = x.phi.sin_cos();
        let (st, ct) = x.theta.sin_cos();
        let (sp, cp) = x.psi.sin_cos();
        let r_bi = Matrix3::new(
            ct * cp,
            sf * st * cp - cf * sp,
            cf * st * cp + sf * sp,
            ct * sp,
            sf * st * sp + cf * cp,
            cf * st * sp - sf * cp,
            -st,
            sf * ct,
            cf * ct,
        );
        let vel = Vector3::new(x.u, x.v, x.w);
        let omega = Vector3::new(x.p, x.q, x.r);
        let wrench = model.wrench(&r_bi, &vel, &omega, u, air);
        let mg = af.mass * af.gravity;
        let gravity = Vector3::new(-mg * st, mg * ct * sf, mg * ct * cf);
        let aero_thrust = wrench.force - r_bi.transpose() * Vector3::new(0.0, 0.0, mg);
        let f = gravity + aero_thrust;
        let pos_dot = r_bi * vel;
        let vel_dot = Vector3::new(
            x.r * x.v - x.q * x.w + f.x / af.mass,
            x.p * x.w - x.r * x.u + f.y / af.mass,
            x.q * x.u - x.p * x.v + f.z / af.mass,
        );
        let (ix, iy, iz, ixz) = (af.jx, af.jy, af.jz, af.jxz);
        let tau = ix * iz - ixz * ixz;
        let (p, q, r) = (x.p, x.q, x.r);
        let (lr, mp, ny) = (wrench.moment.x, wrench.moment.y, wrench.moment.z);
        let p_dot = ixz * (ix - iy + iz) / tau * p * q - (iz * (iz - iy) + ixz * ixz) / tau * q * r
            + iz / tau * lr
            + ixz / tau * ny;
        let q_dot = (iz - ix) / iy * p * r - ixz / iy * (p * p - r * r) + mp / iy;
        let r_dot = ((ix - iy) * ix + ixz * ixz) / tau * p * q - ixz * (ix - iy + iz) / tau * q * r
            + ixz / tau * lr
            + ix / tau * ny;
        EulerState {
            pn: pos_dot.x,
            pe: pos_dot.y,
            pd: pos_dot.z,
            u: vel_dot.x,
            v: vel_dot.y,
            w: vel_dot.z,
            phi: p + sf * st / ct * q + cf * st / ct * r,
            theta: cf * q - sf * r,
            psi: sf / ct * q + cf / ct * r,
            p: p_dot,
            q: q_dot,
            r: r_dot,
        }
    }

    /// Euler-angle rates implied by a quaternion rate, by a fourth-order central difference
    /// of the quaternion → Euler map along ė (error ~h⁴).
    fn euler_rates_from_quaternion(x: &State, d: &State) -> [f64; 3] {
        let at = |h: f64| {
            let e = [x.e0 + h * d.e0, x.e1 + h * d.e1, x.e2 + h * d.e2, x.e3 + h * d.e3];
            let (a, b, c) = euler_from_quaternion(e[0], e[1], e[2], e[3]);
            [a, b, c]
        };
        let h = 1e-3;
        let (p2, p1, m1, m2) = (at(2.0 * h), at(h), at(-h), at(-2.0 * h));
        let mut out = [0.0; 3];
        for i in 0..3 {
            out[i] = (-p2[i] + 8.0 * p1[i] - 8.0 * m1[i] + m2[i]) / (12.0 * h);
        }
        out
    }

    #[test]
    fn quaternion_derivative_equals_thesis_euler_equations() {
        let model = SixDof::new(Airframe::zagi());
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..200 {
            let xe = random_euler_state(&mut rng);
            let u = random_controls(&mut rng);
            let air = random_air(&mut rng);
            let oracle = thesis_euler_derivative(&model, &xe, &u, &air);
            // The crate's own Euler form.
            let own = model.euler_derivative(&xe, &u, &air);
            for (a, b) in own.to_vec().iter().zip(oracle.to_vec()) {
                assert_relative_eq!(*a, b, max_relative = 1e-10, epsilon = 1e-12);
            }
            // The quaternion form: translational and rotational parts directly, attitude
            // through the Euler rates the quaternion rate implies.
            let xq = xe.to_quaternion();
            let dq = model.derivative(&xq, &u, &air);
            let pairs = [
                (dq.pn, oracle.pn),
                (dq.pe, oracle.pe),
                (dq.pd, oracle.pd),
                (dq.u, oracle.u),
                (dq.v, oracle.v),
                (dq.w, oracle.w),
                (dq.p, oracle.p),
                (dq.q, oracle.q),
                (dq.r, oracle.r),
            ];
            for (a, b) in pairs {
                assert_relative_eq!(a, b, max_relative = 1e-10, epsilon = 1e-12);
            }
            let rates = euler_rates_from_quaternion(&xq, &dq);
            for (a, b) in rates.iter().zip([oracle.phi, oracle.theta, oracle.psi]) {
                assert_relative_eq!(*a, b, max_relative = 1e-8, epsilon = 1e-9);
            }
        }
    }

    #[test]
    fn rotation_matrices_are_orthonormal_and_agree() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..500 {
            let (phi, theta, psi) = (
                rng.random_range(-3.1..3.1),
                rng.random_range(-1.5..1.5),
                rng.random_range(-3.1..3.1),
            );
            let [e0, e1, e2, e3] = quaternion_from_euler(phi, theta, psi);
            let rq = rotation_from_quaternion(e0, e1, e2, e3);
            let re = rotation_from_euler(phi, theta, psi);
            assert!((rq * rq.transpose() - Matrix3::identity()).norm() < 1e-13);
            assert!((rq.determinant() - 1.0).abs() < 1e-13);
            assert!((rq - re).norm() < 1e-13);
            let (a, b, c) = euler_from_quaternion(e0, e1, e2, e3);
            assert_relative_eq!(a, phi, epsilon = 1e-10);
            assert_relative_eq!(b, theta, epsilon = 1e-10);
            assert_relative_eq!(c, psi, epsilon = 1e-10);
        }
    }

    #[test]
    fn quaternion_rate_is_orthogonal_and_norm_survives_a_long_run_without_renormalizing() {
        let model = SixDof::new(Airframe::zagi());
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let air = AirMass::default();
        let xe = random_euler_state(&mut rng);
        let mut x = xe.to_quaternion();
        let d = model.derivative(
            &x,
            &Controls {
                delta_e: -0.2,
                delta_a: 0.05,
                delta_t: 0.5,
            },
            &air,
        );
        let dot = x.e0 * d.e0 + x.e1 * d.e1 + x.e2 * d.e2 + x.e3 * d.e3;
        assert!(dot.abs() < 1e-15, "e·ė = {dot}");
        // A tumbling body (no aero: vacuum), 60 s at 100 Hz, plain RK4 without renormalizing.
        let vacuum = SixDof::new(Airframe {
            rho: 0.0,
            ..Airframe::zagi()
        });
        x.p = 2.0;
        x.q = -1.0;
        x.r = 0.7;
        let u = Controls::default();
        for _ in 0..6000 {
            x = rk4_step(&x, 0.01, |s| vacuum.derivative(s, &u, &air));
        }
        let norm = (x.e0 * x.e0 + x.e1 * x.e1 + x.e2 * x.e2 + x.e3 * x.e3).sqrt();
        assert!((norm - 1.0).abs() < 1e-6, "|e| - 1 = {}", norm - 1.0);
    }

    #[test]
    fn without_air_the_body_falls_with_g_exactly() {
        // ρ = 0 switches off aerodynamics and thrust (both scale with ρ); the body tumbles.
        let model = SixDof::new(Airframe {
            rho: 0.0,
            ..Airframe::zagi()
        });
        let x0 = EulerState {
            pn: 0.0,
            pe: 0.0,
            pd: -1000.0,
            u: 3.0,
            v: -1.0,
            w: 0.5,
            phi: 0.3,
            theta: -0.2,
            psi: 1.0,
            p: 0.4,
            q: -0.3,
            r: 0.2,
        };
        let mut x = x0.to_quaternion();
        let v0_ned = x.rotation() * x.velocity_body();
        let u = Controls {
            delta_e: 0.1,
            delta_a: 0.1,
            delta_t: 1.0,
        };
        let (dt, n) = (0.01, 500);
        for _ in 0..n {
            x = model.normalize(&rk4_step(&x, dt, |s| model.derivative(s, &u, &AirMass::default())));
        }
        let t = dt * n as f64;
        let g = model.airframe.gravity;
        let v_ned = x.rotation() * x.velocity_body();
        let expected_v = v0_ned + Vector3::new(0.0, 0.0, g * t);
        assert!(
            (v_ned - expected_v).norm() < 1e-9,
            "velocity error {}",
            (v_ned - expected_v).norm()
        );
        let expected_pd = x0.pd + v0_ned.z * t + 0.5 * g * t * t;
        assert_relative_eq!(x.pd, expected_pd, max_relative = 1e-10);
        assert_relative_eq!(x.pn, v0_ned.x * t, max_relative = 1e-9);
    }

    #[test]
    fn symmetric_flight_in_calm_air_stays_symmetric() {
        let model = SixDof::new(Airframe::zagi());
        let x0 = EulerState {
            pn: 0.0,
            pe: 0.0,
            pd: -100.0,
            u: 14.0,
            v: 0.0,
            w: 1.5,
            phi: 0.0,
            theta: 0.05,
            psi: 0.3,
            p: 0.0,
            q: 0.1,
            r: 0.0,
        };
        let mut x = x0.to_quaternion();
        let u = Controls {
            delta_e: -0.25,
            delta_a: 0.0,
            delta_t: 0.6,
        };
        for _ in 0..3000 {
            x = model.normalize(&rk4_step(&x, 0.01, |s| model.derivative(s, &u, &AirMass::default())));
        }
        let (phi, _, psi) = x.euler();
        let ad = model.air_data(&x, &AirMass::default());
        for (name, value) in [
            ("v", x.v),
            ("p", x.p),
            ("r", x.r),
            ("phi", phi),
            ("beta", ad.beta),
            ("psi - psi0", psi - 0.3),
        ] {
            assert!(value.abs() < 1e-12, "{name} = {value}");
        }
        assert!(x.u.is_finite() && x.q.abs() < 10.0);
    }

    #[test]
    fn elevon_mixing_round_trips_and_saturates_per_elevon() {
        let model = SixDof::new(Airframe::zagi());
        let u = Controls {
            delta_e: -0.3,
            delta_a: 0.1,
            delta_t: 0.5,
        };
        let (r, l) = u.elevons();
        assert_relative_eq!(r, -0.2);
        assert_relative_eq!(l, -0.1);
        let back = Controls::from_elevons(r, l, 0.5);
        assert_relative_eq!(back.delta_e, u.delta_e);
        assert_relative_eq!(back.delta_a, u.delta_a);
        let lim = model.airframe.elevon_limit;
        let sat = model.apply_limits(&Controls {
            delta_e: -1.2,
            delta_a: 0.2,
            delta_t: 1.7,
        });
        let (r, l) = sat.elevons();
        assert_relative_eq!(r, -lim);
        assert_relative_eq!(l, -lim, epsilon = 1e-12);
        assert_eq!(sat.delta_t, 1.0);
        // Unsaturated commands pass through unchanged.
        assert_eq!(model.apply_limits(&u), u);
    }

    /// Rotational gusts act through the aerodynamic rate terms only: a gust rate equal to
    /// the body rate gives the wrench of a non-rotating body in the same air.
    #[test]
    fn rotational_gusts_enter_as_air_relative_rates() {
        let model = SixDof::new(Airframe::zagi());
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let x = random_euler_state(&mut rng).to_quaternion();
        let u = random_controls(&mut rng);
        let air = random_air(&mut rng);
        let rates = Vector3::new(x.p, x.q, x.r);
        let (rotation, velocity) = (x.rotation(), x.velocity_body());
        let spinning_air = AirMass {
            gust_rates: rates,
            ..air
        };
        let a = model.wrench(&rotation, &velocity, &rates, &u, &spinning_air);
        let b = model.wrench(&rotation, &velocity, &Vector3::zeros(), &u, &air);
        assert_eq!(a.force, b.force);
        assert_eq!(a.moment, b.moment);
        let still = model.wrench(&rotation, &velocity, &rates, &u, &air);
        assert!(
            (still.moment - a.moment).norm() > 1e-3,
            "the rate damping is felt without gusts"
        );
    }
}
