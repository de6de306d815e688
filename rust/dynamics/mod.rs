//! The plant: the airframe, the air around it and the equations of motion, integrated.
//!
//! - [`actuators`]: servo and motor dynamics between a command and the surfaces.
//! - [`params`]: the airframe's parameters ([`params::Airframe`], validated).
//! - [`aero`]: aerodynamic coefficients with stall blending, propeller thrust.
//! - [`models`]: the thesis' four models, each a pure derivative.
//! - [`wind`]: steady wind and Dryden gusts.
//! - [`rotational_gusts`]: the Dryden gust gradients felt as rates (p_g, q_g, r_g).
//! - [`sensors`]: the raw sensors of a small UAV (gyros, accelerometers, air data, GPS,
//!   rangefinder, AHRS output), seeded.
//! - [`integrate`]: the fixed-step RK4 and the flat-vector view of a state.
//! - [`simulator`]: the one owner of a flight's mutable state (model, wind, clock).
//! - [`reference_step`]: the simulator step that speed figures are given as multiples of.
//!
//! Nothing here knows about trims, controllers or the landing task.

pub mod actuators;
pub mod aero;
pub mod integrate;
pub mod models;
pub mod params;
pub mod reference_step;
pub mod rotational_gusts;
pub mod sensors;
pub mod simulator;
pub mod wind;
