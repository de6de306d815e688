//! Controllers: PID loops, LQR designs and the autopilot that combines them.
//!
//! - [`pid`]: the discrete PID loop (Tustin integrator, dirty derivative, anti-windup).
//! - [`lqr`]: Riccati solvers and LQR gains.
//! - [`flight`]: [`Flight`], the autopilot's measurement record.
//! - [`autopilot`]: the mode logic and the two inner-law families (PID by successive loop
//!   closure, LQR with integral action), both designed from the airframe's trim and linear
//!   model at an operating point.

pub mod autopilot;
pub mod flight;
pub mod lqr;
pub mod pid;
pub mod wind_estimate;

pub use flight::Flight;
