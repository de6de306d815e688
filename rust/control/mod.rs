//! Controllers: PID loops, LQR designs and the autopilot that combines them.

pub mod lqr;
