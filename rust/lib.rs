//! # zagi — flight dynamics, trim, autopilots and an RL landing task for small flying wings (the Zagi, the Skywalker X8)
//!
//! The models and methods follow a master's thesis on automatic landing of UAVs and its
//! main reference, Beard & McLain, *Small Unmanned Aircraft: Theory and Practice* (2012).
//! Equation numbers in the docs refer to the thesis unless they say "book".
//!
//! ## Conventions
//! - Inertial frame: north-east-down (NED), origin on the ground; altitude h = −p_d.
//! - Body frame: forward-right-down; attitude as a unit quaternion rotating body → NED,
//!   Euler angles applied yaw ψ, pitch θ, roll φ.
//! - SI units throughout (m, s, kg, N), angles in radians.
//! - Controls: virtual elevator δe = δer + δel (+ nose down) and aileron δa = −δer + δel
//!   (+ right wing down) of the Zagi's two elevons; throttle δt ∈ [0, 1].
//! - Wind: steady part in NED plus Dryden gusts in body axes; the air-relative velocity is
//!   v_body − Rᵀ w_ned − w_gust.
//! - Everything random takes an explicit seed.
#![deny(missing_docs)]

pub mod analysis;
pub mod control;
pub mod dynamics;
pub mod error;
pub mod guidance;
pub mod math;
mod names;
pub mod scenario;
pub mod task;

#[cfg(feature = "python")]
mod python;

pub use dynamics::params::Airframe;
pub use error::{Error, Result};
