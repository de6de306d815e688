//! The landing task behind `ZagiLanding-v0`, in pieces, and the thesis' scenarios flown on
//! the same episode loop.
//!
//! - [`landing`]: the task: configuration, observation, reward, outcome and the episode.
//! - [`batch`]: N tasks stepped in one call (the native vector env).
//! - [`policy`]: the PID and LQR reference policies that see only the observation.
//! - [`scenario`]: the thesis' four simulations.

pub mod batch;
pub mod landing;
pub mod policy;
pub mod scenario;
