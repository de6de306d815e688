//! The autopilot of a kind: [`ControllerKind`] names the family, [`AnyAutopilot`] holds
//! any designed autopilot behind one [`Autopilot`] interface.

use crate::analysis::trim::TrimTarget;
use crate::control::autopilot::Autopilot;
use crate::control::commands::Commands;
use crate::control::design::{operating_point, ClosedLoops};
use crate::control::lqr_autopilot::{LqrAutopilot, LqrDesign};
use crate::control::pid_autopilot::{PidAutopilot, PidDesign};
use crate::control::schedule::TrimSchedule;
use crate::control::tecs::{TecsAutopilot, TecsDesign};
use crate::control::Flight;
use crate::dynamics::models::six_dof::{Controls, SixDof};
use crate::error::{Error, Result};

/// Which inner-law family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// Successive loop closure with PID loops.
    #[default]
    Pid,
    /// LQR with integral action.
    Lqr,
    /// Total energy control with L1 lateral guidance, as ArduPlane and PX4 fly it.
    Tecs,
}

impl ControllerKind {
    /// Every family.
    pub const ALL: [ControllerKind; 3] = [ControllerKind::Pid, ControllerKind::Lqr, ControllerKind::Tecs];

    /// The thesis' two families, which fly its simulations (`zagi simulate`).
    pub const THESIS: [ControllerKind; 2] = [ControllerKind::Pid, ControllerKind::Lqr];

    /// The lower-case name that [`std::str::FromStr`] accepts.
    pub fn name(&self) -> &'static str {
        match self {
            ControllerKind::Pid => "pid",
            ControllerKind::Lqr => "lqr",
            ControllerKind::Tecs => "tecs",
        }
    }
}

impl std::str::FromStr for ControllerKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        let wanted = s.trim().to_ascii_lowercase();
        ControllerKind::ALL
            .into_iter()
            .find(|k| k.name() == wanted)
            .ok_or_else(|| {
                Error::invalid(
                    "controller",
                    format!("unknown controller '{s}'; expected pid, lqr or tecs"),
                )
            })
    }
}

/// Any autopilot, built by kind.
// The variants are about 1 kB; boxing would add an indirection to every step for nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum AnyAutopilot {
    /// PID.
    Pid(PidAutopilot),
    /// LQR.
    Lqr(LqrAutopilot),
    /// TECS with L1.
    Tecs(TecsAutopilot),
}

impl AnyAutopilot {
    /// Designs the autopilot of `kind` at `target` with default design choices.
    pub fn new(kind: ControllerKind, model: &SixDof, target: &TrimTarget, dt: f64) -> Result<AnyAutopilot> {
        Self::with_designs(kind, model, target, &PidDesign::default(), &LqrDesign::default(), dt)
    }

    /// Designs the autopilot of `kind` at `target` with the given design choices (the PID
    /// autopilot's lateral law uses `lqr`'s lateral weights; TECS takes its pitch loop and
    /// roll dynamics from `pid`'s design, its bank tracker's weights from `lqr`'s, and the
    /// default [`TecsDesign`]).
    pub fn with_designs(
        kind: ControllerKind,
        model: &SixDof,
        target: &TrimTarget,
        pid: &PidDesign,
        lqr: &LqrDesign,
        dt: f64,
    ) -> Result<AnyAutopilot> {
        Self::with_tecs(kind, model, target, pid, lqr, &TecsDesign::default(), dt)
    }

    /// As [`AnyAutopilot::with_designs`] with the TECS design choices `tecs`.
    pub fn with_tecs(
        kind: ControllerKind,
        model: &SixDof,
        target: &TrimTarget,
        pid: &PidDesign,
        lqr: &LqrDesign,
        tecs: &TecsDesign,
        dt: f64,
    ) -> Result<AnyAutopilot> {
        let lin = operating_point(model, target)?;
        Ok(match kind {
            ControllerKind::Pid => AnyAutopilot::Pid(PidAutopilot::with_lateral(&lin, *pid, lqr, dt)?),
            ControllerKind::Lqr => AnyAutopilot::Lqr(LqrAutopilot::from_linearization(&lin, *lqr, dt)?),
            ControllerKind::Tecs => AnyAutopilot::Tecs(TecsAutopilot::from_linearization(&lin, pid, lqr, *tecs, dt)?),
        })
    }

    fn inner(&mut self) -> &mut dyn Autopilot {
        match self {
            AnyAutopilot::Pid(a) => a,
            AnyAutopilot::Lqr(a) => a,
            AnyAutopilot::Tecs(a) => a,
        }
    }

    fn inner_ref(&self) -> &dyn Autopilot {
        match self {
            AnyAutopilot::Pid(a) => a,
            AnyAutopilot::Lqr(a) => a,
            AnyAutopilot::Tecs(a) => a,
        }
    }
}

impl Autopilot for AnyAutopilot {
    fn update(&mut self, flight: &Flight, commands: &Commands) -> Controls {
        self.inner().update(flight, commands)
    }
    fn reset(&mut self) {
        self.inner().reset()
    }
    fn closed_loops(&self) -> &ClosedLoops {
        self.inner_ref().closed_loops()
    }
    fn schedule(&self) -> &TrimSchedule {
        self.inner_ref().schedule()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::trim::trim_six_dof;
    use crate::control::pid_autopilot::PidGainSet;
    use crate::dynamics::params::Airframe;

    fn targets() -> Vec<TrimTarget> {
        vec![
            TrimTarget::straight(12.0, 0.0),
            TrimTarget::straight(13.0, -4f64.to_radians()),
            TrimTarget::straight(15.0, 0.0),
            TrimTarget {
                va: 15.0,
                gamma: 0.0,
                radius: 100.0,
            },
            TrimTarget {
                va: 15.0,
                gamma: 0.1,
                radius: 100.0,
            },
        ]
    }

    #[test]
    fn every_designed_closed_loop_is_stable() {
        let model = SixDof::new(Airframe::zagi());
        for target in targets() {
            let pid = PidAutopilot::new(&model, &target, PidDesign::default(), 0.01).unwrap();
            let lqr = LqrAutopilot::new(&model, &target, LqrDesign::default(), 0.01).unwrap();
            for (name, loops) in [("pid", pid.closed_loops()), ("lqr", lqr.closed_loops())] {
                assert_eq!(loops.lateral.len(), 6, "{name}");
                assert_eq!(loops.longitudinal.len(), 7, "{name}");
                assert!(
                    loops.max_real() < -1e-3,
                    "{name} at {target:?}: max Re = {}",
                    loops.max_real()
                );
            }
            for (name, law) in [("pid", &pid.lateral), ("lqr", &lqr.lateral)] {
                assert_eq!(law.path_eigenvalues.len(), 7, "{name}");
                let worst = law
                    .path_eigenvalues
                    .iter()
                    .map(|e| e.0)
                    .fold(f64::NEG_INFINITY, f64::max);
                assert!(worst < -1e-3, "{name} path law at {target:?}: max Re = {worst}");
            }
        }
    }

    #[test]
    fn the_books_lateral_loop_closure_is_unstable_on_the_zagi() {
        // The reason the PID autopilot flies the lateral LQR law (see `PidAutopilot`).
        let model = SixDof::new(Airframe::zagi());
        for target in targets() {
            let pid = PidAutopilot::new(&model, &target, PidDesign::default(), 0.01).unwrap();
            let worst = pid
                .book_lateral_eigenvalues
                .iter()
                .map(|e| e.0)
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(worst > 0.1, "{target:?}: {worst}");
        }
    }

    #[test]
    fn pid_gains_follow_the_book_formulas() {
        let model = SixDof::new(Airframe::zagi());
        let lin = operating_point(&model, &TrimTarget::straight(13.0, -4f64.to_radians())).unwrap();
        let tf = lin.transfer_functions();
        let d = PidDesign::default();
        let g = PidGainSet::design(&lin.airframe, &tf, &lin.trim, &d).unwrap();
        let wn_phi = (tf.a_phi2 * d.delta_a_max(&lin.airframe) / d.e_phi_max).sqrt();
        assert!((g.omega_phi - wn_phi).abs() < 1e-12);
        assert!((g.roll.kd - (2.0 * d.zeta_phi * wn_phi - tf.a_phi1) / tf.a_phi2).abs() < 1e-12);
        // Nose-up needs negative elevator: k_pθ and k_dθ are negative, K_θDC in (0, 1).
        assert!(g.pitch.kp < 0.0 && g.pitch.kd < 0.0);
        assert!(g.k_theta_dc > 0.0 && g.k_theta_dc < 1.0);
        assert!((g.omega_h - g.omega_theta / d.w_h).abs() < 1e-12);
        assert!((g.altitude.ki - g.omega_h.powi(2) / (g.k_theta_dc * 13.0)).abs() < 1e-12);
        assert!(g.airspeed_throttle.kp > 0.0 && g.airspeed_throttle.ki > 0.0);
        assert!(g.airspeed_pitch.kp < 0.0 && g.airspeed_pitch.ki < 0.0);
    }

    #[test]
    fn trim_schedule_reproduces_the_trim_and_moves_the_right_way() {
        let model = SixDof::new(Airframe::zagi());
        let lin = operating_point(&model, &TrimTarget::straight(13.0, 0.0)).unwrap();
        let s = TrimSchedule::new(&lin.airframe, &lin.trim);
        let (a, d) = s.at(13.0);
        assert!((a - lin.trim.alpha).abs() < 1e-12 && (d - lin.trim.controls.delta_e).abs() < 1e-12);
        // Against the 11 m/s trim: the schedule is within 0.02 rad of both.
        let t11 = trim_six_dof(&model, &TrimTarget::straight(11.0, 0.0)).unwrap();
        let (a, d) = s.at(11.0);
        assert!((a - t11.alpha).abs() < 0.02, "{a} vs {}", t11.alpha);
        assert!(
            (d - t11.controls.delta_e).abs() < 0.02,
            "{d} vs {}",
            t11.controls.delta_e
        );
        assert!((s.sigma_for_climb(0.0, 13.0) - s.sigma).abs() < 1e-12);
    }

    #[test]
    fn an_unflyable_operating_point_is_an_error() {
        let model = SixDof::new(Airframe::zagi());
        assert!(PidAutopilot::new(
            &model,
            &TrimTarget::straight(12.0, -6f64.to_radians()),
            PidDesign::default(),
            0.01
        )
        .is_err());
        assert!(LqrAutopilot::new(&model, &TrimTarget::straight(5.0, 0.0), LqrDesign::default(), 0.01).is_err());
        assert!(PidAutopilot::new(&model, &TrimTarget::straight(13.0, 0.0), PidDesign::default(), 0.0).is_err());
    }
}
