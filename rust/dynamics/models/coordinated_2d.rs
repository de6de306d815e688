//! 2D coordinated flight (thesis eq. 2.16): the roll angle sets the turn rate through
//! the lateral force balance, ψ̇ = g tan φ / v; zero sideslip, constant altitude.
//! ẋ = v cos ψ, ẏ = v sin ψ, v̇ = u1, ψ̇ = g tan φ / v, φ̇ = u2.

use super::{AirMass, Model};
use crate::named_vector;

/// State: x, y (m, north/east), roll φ (rad), heading ψ (rad), speed v (m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// North position, m.
    pub x: f64,
    /// East position, m.
    pub y: f64,
    /// Roll angle, rad.
    pub phi: f64,
    /// Heading from north, rad.
    pub psi: f64,
    /// Speed, m/s.
    pub v: f64,
}
named_vector!(State { x, y, phi, psi, v });

/// Controls: u1 = T/m (m/s², drag neglected as in the thesis) and u2 = φ̇ (rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controls {
    /// Specific thrust T/m, m/s².
    pub u1: f64,
    /// Roll rate, rad/s.
    pub u2: f64,
}
named_vector!(Controls { u1, u2 });

/// The coordinated-flight model: only gravity is a parameter.
#[derive(Debug, Clone, Copy)]
pub struct Coordinated2d {
    /// Gravitational acceleration, m/s².
    pub gravity: f64,
}

impl Model for Coordinated2d {
    type State = State;
    type Controls = Controls;
    const USES_WIND: bool = false;
    fn span(&self) -> f64 {
        0.0
    }

    fn derivative(&self, x: &State, u: &Controls, _air: &AirMass) -> State {
        let (s, c) = x.psi.sin_cos();
        State {
            x: x.v * c,
            y: x.v * s,
            phi: u.u2,
            psi: self.gravity * x.phi.tan() / x.v,
            v: u.u1,
        }
    }
    fn altitude(&self, _x: &State) -> f64 {
        0.0
    }
    fn airspeed(&self, x: &State, _air: &AirMass) -> f64 {
        x.v
    }
}
