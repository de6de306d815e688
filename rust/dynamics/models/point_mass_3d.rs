//! 3D point mass in coordinated flight (thesis eq. 2.37), calm air, z down:
//! ẋ = v cos ψ cos γ, ẏ = v sin ψ cos γ, ż = −v sin γ, φ̇ = u2,
//! γ̇ = (L cos φ / m − g cos γ) / v, ψ̇ = L sin φ / (m v cos γ), v̇ = (T − D)/m − g sin γ,
//! with L = ½ρv²S C_L, D = ½ρv²S (C_D0 + k_D/L C_L²).

use super::{AirMass, Model};
use crate::dynamics::params::Airframe;
use crate::named_vector;

/// State: position (m, NED), roll φ, flight-path angle γ, heading ψ (rad), speed v (m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// North position, m.
    pub x: f64,
    /// East position, m.
    pub y: f64,
    /// Down position, m (altitude is −z).
    pub z: f64,
    /// Roll angle, rad.
    pub phi: f64,
    /// Flight-path angle, rad (positive climbing).
    pub gamma: f64,
    /// Heading from north, rad.
    pub psi: f64,
    /// Speed, m/s.
    pub v: f64,
}
named_vector!(State {
    x,
    y,
    z,
    phi,
    gamma,
    psi,
    v
});

/// Controls: thrust T (N), roll rate φ̇ (rad/s) and lift coefficient C_L.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controls {
    /// Thrust, N.
    pub thrust: f64,
    /// Roll rate, rad/s.
    pub roll_rate: f64,
    /// Lift coefficient.
    pub c_l: f64,
}
named_vector!(Controls { thrust, roll_rate, c_l });

/// The 3D point-mass model of one airframe (mass, S, ρ, g and the drag polar).
#[derive(Debug, Clone)]
pub struct PointMass3d {
    /// The airframe whose mass, area and polar are used.
    pub airframe: Airframe,
}

impl PointMass3d {
    /// Lift and drag, N, at speed v and lift coefficient C_L.
    pub fn lift_drag(&self, v: f64, c_l: f64) -> (f64, f64) {
        let af = &self.airframe;
        let qs = 0.5 * af.rho * v * v * af.wing_area;
        (qs * c_l, qs * crate::dynamics::aero::drag_of_lift(af, c_l))
    }
}

impl Model for PointMass3d {
    type State = State;
    type Controls = Controls;
    const USES_WIND: bool = false;
    fn span(&self) -> f64 {
        self.airframe.span
    }

    fn derivative(&self, x: &State, u: &Controls, _air: &AirMass) -> State {
        let g = self.airframe.gravity;
        let m = self.airframe.mass;
        let (lift, drag) = self.lift_drag(x.v, u.c_l);
        let (s_psi, c_psi) = x.psi.sin_cos();
        let (s_gam, c_gam) = x.gamma.sin_cos();
        let (s_phi, c_phi) = x.phi.sin_cos();
        State {
            x: x.v * c_psi * c_gam,
            y: x.v * s_psi * c_gam,
            z: -x.v * s_gam,
            phi: u.roll_rate,
            gamma: (lift * c_phi / m - g * c_gam) / x.v,
            psi: lift * s_phi / (m * x.v * c_gam),
            v: (u.thrust - drag) / m - g * s_gam,
        }
    }
    fn altitude(&self, x: &State) -> f64 {
        -x.z
    }
    fn airspeed(&self, x: &State, _air: &AirMass) -> f64 {
        x.v
    }
}
