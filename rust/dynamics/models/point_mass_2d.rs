//! 2D point mass in the horizontal plane (thesis eq. 2.8):
//! ẋ = v cos ψ, ẏ = v sin ψ, v̇ = a_lon, ψ̇ = a_lat / v.

use super::{AirMass, Model};
use crate::named_vector;

/// State: north position x (m), east position y (m), speed v (m/s), heading ψ (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// North position, m.
    pub x: f64,
    /// East position, m.
    pub y: f64,
    /// Speed, m/s.
    pub v: f64,
    /// Heading from north, rad.
    pub psi: f64,
}
named_vector!(State { x, y, v, psi });

/// Controls: longitudinal and lateral acceleration, m/s².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controls {
    /// Acceleration along the velocity, m/s².
    pub a_lon: f64,
    /// Acceleration to the right of the velocity, m/s².
    pub a_lat: f64,
}
named_vector!(Controls { a_lon, a_lat });

/// The 2D point-mass model; it has no parameters.
#[derive(Debug, Clone, Copy, Default)]
pub struct PointMass2d;

impl Model for PointMass2d {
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
            v: u.a_lon,
            psi: u.a_lat / x.v,
        }
    }
    fn altitude(&self, _x: &State) -> f64 {
        0.0
    }
    fn airspeed(&self, x: &State, _air: &AirMass) -> f64 {
        x.v
    }
}
