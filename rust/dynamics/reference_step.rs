//! The physics an env step is measured against: one step of the thesis' 6-DoF simulator
//! (RK4 at 100 Hz) with MIL-F-8785C light turbulence and a 4 m/s crosswind, the Zagi in
//! cruise with fixed controls and no servos. `cargo bench` (`six_dof_step_with_dryden`) and
//! `benchmarks/env_throughput.py` (through `zagi._core.reference_step_seconds`) time this
//! same workload, so a speed figure can be given as a multiple of it measured in the same
//! run on the same machine.

use nalgebra::Vector3;

use crate::dynamics::models::six_dof::{Controls, EulerState, SixDof, State};
use crate::dynamics::simulator::Simulator;
use crate::dynamics::wind::{GustModel, Turbulence, Wind};
use crate::Airframe;

/// Steps after which the flight restarts, so that the open-loop flight stays in a
/// realistic envelope (10 s).
const RESTART_EVERY: u64 = 1000;

/// The reference flight's start: the Zagi at 13 m/s, 50 m up, slightly banked and pitched.
pub fn cruise() -> EulerState {
    EulerState {
        pn: 0.0,
        pe: 0.0,
        pd: -50.0,
        u: 12.8,
        v: 0.1,
        w: 2.4,
        phi: 0.05,
        theta: 0.12,
        psi: 0.3,
        p: 0.01,
        q: 0.02,
        r: -0.01,
    }
}

/// The reference simulator and its controls.
#[derive(Debug, Clone)]
pub struct ReferenceStep {
    sim: Simulator<SixDof>,
    start: State,
    controls: Controls,
    steps: u64,
}

impl Default for ReferenceStep {
    fn default() -> Self {
        Self::new()
    }
}

impl ReferenceStep {
    /// The Zagi at 13 m/s, 50 m up, elevator and throttle near its cruise trim.
    pub fn new() -> ReferenceStep {
        let start = cruise().to_quaternion();
        let wind =
            Wind::new(Vector3::new(0.0, 4.0, 0.0), Turbulence::Light, GustModel::MilF8785c).expect("a finite wind");
        let sim = Simulator::new(SixDof::new(Airframe::zagi()), start, wind, 0.01, 1).expect("a valid simulator");
        ReferenceStep {
            sim,
            start,
            controls: Controls {
                delta_e: -0.35,
                delta_a: 0.01,
                delta_t: 0.4,
            },
            steps: 0,
        }
    }

    /// One simulator step; returns the body-x velocity (for `black_box`).
    #[inline]
    pub fn step(&mut self) -> f64 {
        self.steps += 1;
        if self.steps % RESTART_EVERY == 0 {
            self.sim.reset(self.start, None).expect("a finite start");
        }
        match self.sim.step(&self.controls) {
            Ok(x) => x.u,
            Err(_) => {
                self.sim.reset(self.start, None).expect("a finite start");
                0.0
            }
        }
    }

    /// Seconds that `steps` steps take (wall clock, this thread).
    pub fn seconds(&mut self, steps: u64) -> f64 {
        let start = std::time::Instant::now();
        let mut sum = 0.0;
        for _ in 0..steps {
            sum += self.step();
        }
        std::hint::black_box(sum);
        start.elapsed().as_secs_f64()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_flight_stays_finite_and_airborne_between_restarts() {
        let mut r = ReferenceStep::new();
        for _ in 0..3 * RESTART_EVERY {
            let u = r.step();
            assert!(u.is_finite() && u > 5.0, "{u}");
            assert!(r.sim.state().pd < 0.0);
        }
    }
}
