//! The thesis' four flight models, each a pure derivative over named state and control
//! structs (thesis ch. 2):
//!
//! | model | thesis | state | controls |
//! |---|---|---|---|
//! | [`point_mass_2d`] | eq. 2.8 | x, y, v, ψ | a_lon, a_lat |
//! | [`coordinated_2d`] | eq. 2.16 | x, y, φ, ψ, v | u1 = T/m, u2 = φ̇ |
//! | [`point_mass_3d`] | eq. 2.37 | x, y, z, φ, γ, ψ, v | T, φ̇, C_L |
//! | [`six_dof`] | eqs. 2.41–2.72 | NED position, body velocity, quaternion, body rates | δe, δa, δt |
//!
//! Positions are north (x), east (y), down (z) in metres; angles in radians.

pub mod coordinated_2d;
pub mod point_mass_2d;
pub mod point_mass_3d;
pub mod six_dof;

use nalgebra::Vector3;

use crate::dynamics::actuators::Channels;
use crate::dynamics::integrate::StateVector;

/// The air the vehicle flies through at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AirMass {
    /// Steady wind in NED, m/s (the velocity of the air over the ground).
    pub steady_ned: Vector3<f64>,
    /// Gust velocity in body axes (u, v, w), m/s.
    pub gust_body: Vector3<f64>,
    /// Rotational gusts (p_g, q_g, r_g) in body axes, rad/s: the aerodynamic rate terms see
    /// p − p_g, q − q_g, r − r_g ([`crate::dynamics::rotational_gusts`]).
    pub gust_rates: Vector3<f64>,
}

/// What the simulator needs from any model.
pub trait Model {
    /// The integrated state.
    type State: StateVector;
    /// The inputs, held constant over a step.
    type Controls: StateVector;
    /// ẋ = f(x, u) in the given air mass.
    fn derivative(&self, x: &Self::State, u: &Self::Controls, air: &AirMass) -> Self::State;
    /// Maps commanded inputs to applied ones (saturation, mixing); identity by default.
    fn apply_limits(&self, u: &Self::Controls) -> Self::Controls {
        *u
    }
    /// Restores invariants after a step (e.g. the quaternion's unit norm); identity by default.
    fn normalize(&self, x: &Self::State) -> Self::State {
        *x
    }
    /// Altitude above the ground plane, m (drives the Dryden parameters).
    fn altitude(&self, x: &Self::State) -> f64;
    /// Speed relative to the air mass, m/s (drives the Dryden filters).
    fn airspeed(&self, x: &Self::State, air: &AirMass) -> f64;
    /// Whether the model reacts to wind; the point-mass models of the thesis assume calm air.
    const USES_WIND: bool;
    /// The wingspan b, m, that scales the rotational gusts (models in calm air: unused).
    fn span(&self) -> f64;
}

/// A model driven through physical surfaces and a motor, which servos can move
/// ([`crate::dynamics::actuators`]).
pub trait Surfaces: Model {
    /// The physical channels (right elevon rad, left elevon rad, throttle) of `u`.
    fn to_channels(u: &Self::Controls) -> Channels;
    /// The controls that the physical channels `c` make.
    fn from_channels(c: &Channels) -> Self::Controls;
    /// Each surface's deflection limit, rad.
    fn surface_limit(&self) -> f64;
}
