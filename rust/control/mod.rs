//! Controllers: PID loops, LQR designs and the autopilot that combines them.
//!
//! - [`pid`]: the discrete PID loop (Tustin integrator, dirty derivative, anti-windup).
//! - [`lqr`]: Riccati solvers and LQR gains.
//! - [`flight`]: [`Flight`], the autopilot's measurement record.
//! - [`commands`]: what guidance asks for ([`commands::Commands`]).
//! - [`schedule`]: the trim feed-forward both families share.
//! - [`design`]: operating point, tracking coordinates and stability checks of the designs.
//! - [`actuated`]: linear models with the servos and motor lag appended.
//! - [`pid_autopilot`], [`lqr_autopilot`]: the two inner-law families (PID by successive
//!   loop closure, LQR with integral action), both designed from the airframe's trim and
//!   linear model at an operating point.
//! - [`tecs`]: the TECS autopilot (total energy control, as ArduPlane and PX4 fly it) with
//!   [`l1`] lateral guidance, its gains derived from the same trim and linear model.
//! - [`autopilot`]: the [`autopilot::Autopilot`] interface the families implement.
//! - [`kind`]: [`kind::ControllerKind`] and [`kind::AnyAutopilot`], any family by name.
//! - [`navigation`]: [`navigation::Navigator`], the [`Flight`] record estimated from the raw
//!   sensors of [`crate::dynamics::sensors`] (α and β included).
//! - [`ekf`]: [`ekf::Ekf`], the same record from an extended Kalman filter (INS, GNSS, air
//!   data, rangefinder, gating and resets).

pub mod actuated;
pub mod autopilot;
pub mod commands;
pub mod design;
pub mod ekf;
pub mod flight;
pub mod kind;
pub mod l1;
pub mod lqr;
pub mod lqr_autopilot;
pub mod navigation;
pub mod pid;
pub mod pid_autopilot;
pub mod schedule;
pub mod tecs;
pub mod wind_estimate;

pub use flight::Flight;
