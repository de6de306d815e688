//! Operating points and linear models of the dynamics.
//!
//! - [`numerics`]: the shared numerics: central-difference Jacobians and a damped Newton
//!   solve.
//! - [`trim`]: the thesis' trim conditions for every model (closed form for the point-mass
//!   models, Newton for the 6-DoF model).
//! - [`model_trim`]: one entry point that trims any of the four models by name.
//! - [`linearize`]: Jacobians at a trim, longitudinal and lateral state-space models, the
//!   book's transfer-function coefficients and the named flight modes.

pub mod linearize;
pub mod model_trim;
pub mod numerics;
pub mod trim;
