//! The landing task behind `ZagiLanding-v0`, in pieces (the thesis' scenarios, flown on
//! the same episode loop, are [`crate::scenario`]).
//!
//! - [`config`]: the settings and their validation.
//! - [`approach`]: the approach an airframe flies (glide slope, speed, trim), derived from its data.
//! - [`tuning`]: the reference policies' tuning (their guidance, glide path, LQR weights).
//! - [`keywords`]: the settings' keyword arguments, declared once, read and written as plain values.
//! - [`start`]: the seeded draw of an episode's wind and dispersed initial state.
//! - [`action`]: the normalized action and its physical controls.
//! - [`observation`]: the normalized observation vector.
//! - [`reward`]: shaping potential, action-change penalty and terminal score.
//! - [`reward_weights`]: the reward's weights, set by name and validated.
//! - [`outcome`]: how an episode ends, and why.
//! - [`plant`]: actuators, rotational gusts, deflection drag, sensors and delay: the two presets.
//! - [`randomize`]: domain randomization, the plant drawn anew at every reset.
//! - [`episode`]: [`episode::LandingTask`], one landing, composed of the above.
//! - [`batch`]: N tasks stepped in one call (the native vector env).
//! - `prefetch`: the cache hint of the batch's inner loop.
//! - [`policy`]: the PID and LQR reference policies that see only the observation.

pub mod action;
pub mod approach;
pub mod batch;
pub mod config;
pub mod episode;
pub mod keywords;
pub mod observation;
pub mod outcome;
pub mod plant;
pub mod policy;
mod prefetch;
pub mod randomize;
pub mod reward;
pub mod reward_weights;
pub mod start;
pub mod tuning;
