//! The autopilot: guidance commands in, elevator/aileron/throttle out, with two inner-law
//! families designed from the same trim and linear model (book ch. 5–6; thesis ch. 4).
//!
//! ## Structure
//! Guidance ([`crate::guidance`]) fills [`Commands`]: course χ_c (with a course-rate
//! feed-forward χ̇_c for orbits), altitude h_c with the climb-rate feed-forward ḣ_c,
//! airspeed V_c, a throttle-cut flag (flare), and roll and pitch limits. The autopilot sees
//! the aircraft only through [`Flight`].
//!
//! The families live in [`crate::control::pid_autopilot`] and
//! [`crate::control::lqr_autopilot`], on the shared feed-forward of
//! [`crate::control::schedule`] and the design numerics of [`crate::control::design`].

use crate::control::commands::Commands;
use crate::control::design::ClosedLoops;
use crate::control::schedule::TrimSchedule;
use crate::control::Flight;
use crate::dynamics::models::six_dof::Controls;

/// A designed autopilot of either family: one `update` per sample.
pub trait Autopilot {
    /// Controls for one sample (unsaturated by the airframe; the laws keep their own
    /// limits). Allocation-free.
    fn update(&mut self, flight: &Flight, commands: &Commands) -> Controls;
    /// Clears integrators and filters.
    fn reset(&mut self);
    /// Eigenvalues of the designed closed loops.
    fn closed_loops(&self) -> &ClosedLoops;
    /// The trim the design is built on.
    fn schedule(&self) -> &TrimSchedule;
}

/// The [`Autopilot`] accessors of a design that keeps its closed loops in `closed` and its
/// trim in `schedule`.
macro_rules! design_accessors {
    () => {
        fn closed_loops(&self) -> &$crate::control::design::ClosedLoops {
            &self.closed
        }

        fn schedule(&self) -> &$crate::control::schedule::TrimSchedule {
            &self.schedule
        }
    };
}
pub(crate) use design_accessors;
