//! L1 lateral guidance (Park, Deyst and How 2004, as ArduPilot's `AP_L1_Control` flies it)
//! and the bank tracker that turns its bank command into aileron.
//!
//! ## L1
//! A reference point lies on the path at distance L1 ahead; η is the angle from the ground
//! velocity to it. The lateral acceleration that puts the aircraft on the circle through
//! that point, tangent to its velocity, is a = 2 V_g² sin η / L1 (Park et al.).
//! ArduPilot writes the gain with a damping ratio ζ and a period T:
//!
//! ```text
//! a = K_L1 V_g² sin η / L1,   K_L1 = 4ζ²,   L1 = ζ T V_g / π,   φ_c = atan(a / g),
//! ```
//!
//! which about a straight path linearizes to ë_y + 2ζω ė_y + ω² e_y = 0 with ω = 2π/T
//! (ė_y = V_g sin(χ − χ_q), ë_y ≈ a): T is the period of the path loop, ζ its damping, and
//! ζ = 1/√2 gives Park's K_L1 = 2. On a straight path (the runway centreline, through
//! [`Commands::path`]) ArduPilot's angle is η = η₁ + η₂: η₁ = −asin(sat(e_y/L1, ±1/√2)),
//! the bearing of the reference point (at most 45° of intercept), and η₂ = −(χ − χ_q), the
//! course error; η is held within ±90°. Without a path (an orbit of the cruise
//! scenarios) η = χ_c − χ towards the guidance's course and a = V_g χ̇_c + K_L1 V_g² sin η/L1.
//! The law works on the ground velocity, so a steady crosswind needs no sideslip
//! measurement: on the centreline with the track along it, η = 0 and the wing is level
//! whatever the crab angle.
//!
//! **Period and damping.** ζ is ArduPilot's `NAVL1_DAMPING` default, 0.75. The period is
//! derived from the airframe's lateral dynamics, as ArduPilot's tuning guide sets
//! `NAVL1_PERIOD` (shorten it until the aircraft weaves, then lengthen it), but on the
//! linear model: the shortest period T from the book's roll/course separation up, T₀ =
//! 2π W_χ / ω_nφ (the path loop [`PidDesign::w_chi`] times slower than the book's roll loop,
//! ω_nφ = √(|a_φ2| δa_max / e_φmax); Beard & McLain §6.2), in steps of 5 % up to W_χ T₀, at
//! which the L1 loop closed around the bank tracker keeps at least half its design damping,
//! least damping ≥ ζ/2 ([`L1Lateral::path_damping`]). A bank-to-turn cascade needs the
//! course to follow the bank; where it does not within that range (the Zagi of Table E.1:
//! its roll and course responses to aileron have zeros in the right half-plane, at +0.41
//! and +0.48 rad/s on the approach, so a path loop must stay far below them), the best
//! period of the range is kept and [`L1Lateral::is_damped`] is false.
//!
//! ## Bank tracker
//! The Zagi has no rudder and almost no weathercock stiffness (C_nβ = −0.0004): the book's
//! roll-attitude loop leaves its sideslip–yaw pair unstable (see
//! [`PidAutopilot`](crate::control::pid_autopilot::PidAutopilot)), so the commanded bank is
//! tracked by an LQR law on the lateral states (v, p, r, φ) of the linear model, the
//! steady turn of the commanded bank fed forward:
//!
//! ```text
//! δa = δa* + s_δa Δφ_c − K (x − x* − s Δφ_c),   Δφ_c = φ_c − φ*,
//! ```
//!
//! where (s_v, s_p, s_r, s_δa) is the linear model's steady turn per radian of bank
//! (v̇ = ṗ = ṙ = φ̇ = 0 at φ = 1) and K the Riccati gain with Bryson's weights: the default
//! path law's sideslip, roll-rate and yaw-rate maxima (3 m/s, 1 rad/s, 1 rad/s,
//! [`LqrDesign::path_max`]; the realistic plant's tighter roll-rate weight of the task's
//! `TaskConfig::lqr_design` answers the path law's large yaw-rate gain, which the tracker
//! does not have), the book roll loop's e_φmax on the bank
//! error and δa_max on the aileron. The sideslip velocity is fed back against the
//! low-passed wind estimate of `lqr`'s time constant, as in the lateral LQR laws
//! ([`crate::control::wind_estimate`]). The L1 loop closed around the tracker on the linear
//! model (with ė_y = V_g* χ̃) is kept with the design ([`L1Lateral::path_eigenvalues`]).

use nalgebra::DMatrix;

use crate::analysis::linearize::Linearization;
use crate::control::actuated::least_damping;
use crate::control::commands::Commands;
use crate::control::design::{eigenvalues, lateral_tracking, require_stable};
use crate::control::lqr::{bryson, lqr};
use crate::control::lqr_autopilot::LqrDesign;
use crate::control::pid_autopilot::{PidDesign, PidGainSet};
use crate::control::schedule::SurfaceLimits;
use crate::control::wind_estimate::WindEstimate;
use crate::control::Flight;
use crate::error::{require_positive, Error, Result};
use crate::math::wrap_angle;
use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, PI};

/// ArduPilot's `NAVL1_DAMPING` default (`AP_L1_Control`): the path loop's damping ratio ζ.
pub const L1_DAMPING: f64 = 0.75;

/// Values over the bank tracker's states (v, p, r, φ): a gain row, or the steady turn per
/// radian of bank (SI units, radians).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct BankStates {
    /// Sideslip velocity v, m/s.
    pub v: f64,
    /// Roll rate p, rad/s.
    pub p: f64,
    /// Yaw rate r, rad/s.
    pub r: f64,
    /// Roll φ, rad.
    pub phi: f64,
}
crate::named_vector!(BankStates { v, p, r, phi });

/// L1's gain K_L1 = 4ζ² for damping ratio `damping`.
#[inline]
pub fn l1_gain(damping: f64) -> f64 {
    4.0 * damping * damping
}

/// L1 = ζ T V_g / π for period `period` (s), damping `damping` and ground speed
/// `ground_speed` (m/s), m.
#[inline]
pub fn l1_distance(period: f64, damping: f64, ground_speed: f64) -> f64 {
    damping * period * ground_speed / PI
}

/// ArduPilot's L1 angle on a straight path: η = −asin(sat(e_y/L1, ±1/√2)) − (χ − χ_q),
/// held within ±90° (`cross_track` e_y positive right of the path, `course_error` χ − χ_q).
#[inline]
pub fn path_angle(cross_track: f64, l1: f64, course_error: f64) -> f64 {
    let eta1 = -(cross_track / l1).clamp(-FRAC_1_SQRT_2, FRAC_1_SQRT_2).asin();
    (eta1 - wrap_angle(course_error)).clamp(-FRAC_PI_2, FRAC_PI_2)
}

/// The lateral acceleration a = K_L1 V_g² sin η / L1, m/s² (positive to the right).
#[inline]
pub fn lateral_acceleration(eta: f64, ground_speed: f64, l1: f64, damping: f64) -> f64 {
    l1_gain(damping) * ground_speed * ground_speed * eta.sin() / l1
}

/// L1 guidance with the bank tracker that flies it (module docs).
#[derive(Debug, Clone)]
pub struct L1Lateral {
    /// Period T of the path loop, s.
    pub period: f64,
    /// Damping ratio ζ of the path loop.
    pub damping: f64,
    /// The bank tracker's Riccati gain on (v, p, r, φ).
    pub k: BankStates,
    /// The steady turn per radian of bank (v, p, r; φ = 1).
    pub steady: BankStates,
    /// The aileron of the steady turn per radian of bank, rad.
    pub steady_delta_a: f64,
    /// Eigenvalues (re, im) of the bank tracker's closed loop on (v, p, r, φ).
    pub eigenvalues: Vec<(f64, f64)>,
    /// Eigenvalues (re, im) of L1 on a straight path around the tracker: (v, p, r, φ, χ̃, e_y).
    pub path_eigenvalues: Vec<(f64, f64)>,
    /// The least damping ratio of [`L1Lateral::path_eigenvalues`].
    pub path_damping: f64,
    trim: BankStates,
    trim_delta_a: f64,
    delta_a_max: f64,
    gravity: f64,
    wind: Option<WindEstimate>,
}

impl L1Lateral {
    /// Designs the law on the lateral model of `lin`: the book's roll loop of `gains`
    /// (designed with `pid`) for the first period tried, `lqr_design`'s wind estimate
    /// (module docs).
    pub fn design(
        lin: &Linearization,
        gains: &PidGainSet,
        pid: &PidDesign,
        lqr_design: &LqrDesign,
        dt: f64,
    ) -> Result<L1Lateral> {
        require_positive("dt", dt)?;
        let (a, b) = lateral_tracking(lin);
        let a4 = a.view((0, 0), (4, 4)).clone_owned();
        let b4 = b.view((0, 0), (4, 1)).clone_owned();
        let max = LqrDesign::default().path_max;
        let q = bryson(&[max.v, max.p, max.r, pid.e_phi_max])?;
        let delta_a_max = pid.delta_a_max(&lin.airframe);
        let r = bryson(&[delta_a_max])?;
        let sol = lqr(&a4, &b4, &q, &r)?;
        let bank_eigenvalues = eigenvalues(&(&a4 - &b4 * &sol.k));
        require_stable("L1 bank tracker", &bank_eigenvalues)?;
        let k = BankStates {
            v: sol.k[(0, 0)],
            p: sol.k[(0, 1)],
            r: sol.k[(0, 2)],
            phi: sol.k[(0, 3)],
        };
        // Steady turn per radian of bank: [A(:, v p r) | B] (v, p, r, δa) = −A(:, φ).
        let mut m = DMatrix::zeros(4, 4);
        m.view_mut((0, 0), (4, 3)).copy_from(&a4.view((0, 0), (4, 3)));
        m.view_mut((0, 3), (4, 1)).copy_from(&b4);
        let rhs = -a4.column(3);
        let s = m
            .lu()
            .solve(&rhs)
            .filter(|s| s.iter().all(|v| v.is_finite()))
            .ok_or_else(|| Error::Numerical("the lateral model has no steady turn to feed forward".into()))?;
        let steady = BankStates {
            v: s[0],
            p: s[1],
            r: s[2],
            phi: 1.0,
        };
        let damping = L1_DAMPING;
        let shortest = 2.0 * PI * pid.w_chi / gains.omega_phi;
        require_positive("l1_period", shortest)?;
        let x = &lin.trim.state;
        let trim = BankStates {
            v: x.v,
            p: x.p,
            r: x.r,
            phi: lin.trim.phi,
        };
        let mut law = L1Lateral {
            period: shortest,
            damping,
            k,
            steady,
            steady_delta_a: s[3],
            eigenvalues: bank_eigenvalues,
            path_eigenvalues: Vec::new(),
            path_damping: f64::NEG_INFINITY,
            trim,
            trim_delta_a: lin.trim.controls.delta_a,
            delta_a_max: SurfaceLimits::new(&lin.airframe, delta_a_max).delta_a,
            gravity: lin.airframe.gravity,
            wind: (lqr_design.wind_time_constant > 0.0).then(|| WindEstimate::new(lqr_design.wind_time_constant, dt)),
        };
        let vg = lin.trim.target.va * lin.trim.target.gamma.cos();
        let mut best = (f64::NEG_INFINITY, shortest);
        let mut period = shortest;
        while period <= pid.w_chi * shortest {
            law.period = period;
            let damped = least_damping(&eigenvalues(&law.path_loop(&a, &b, vg)));
            if damped > best.0 {
                best = (damped, period);
            }
            if damped >= 0.5 * damping {
                break;
            }
            period *= 1.05;
        }
        law.period = best.1;
        law.path_eigenvalues = eigenvalues(&law.path_loop(&a, &b, vg));
        law.path_damping = least_damping(&law.path_eigenvalues);
        Ok(law)
    }

    /// Whether the path loop keeps at least half L1's design damping (module docs).
    pub fn is_damped(&self) -> bool {
        self.path_damping >= 0.5 * self.damping
    }

    /// L1 on a straight path around the tracker, linearized: (v, p, r, φ, χ̃, e_y) with
    /// ė_y = V_g χ̃ and φ_c = (K_L1 V_g² / (g L1)) (−e_y/L1 − χ̃).
    fn path_loop(&self, a: &DMatrix<f64>, b: &DMatrix<f64>, vg: f64) -> DMatrix<f64> {
        let mut aa = DMatrix::zeros(6, 6);
        aa.view_mut((0, 0), (5, 5)).copy_from(a);
        aa[(5, 4)] = vg;
        let l1 = l1_distance(self.period, self.damping, vg);
        let c = l1_gain(self.damping) * vg * vg / (self.gravity * l1);
        // δa = −K x₄ + (s_δa + K·s) φ_c, φ_c = c (−χ̃ − e_y/L1).
        let k = [self.k.v, self.k.p, self.k.r, self.k.phi];
        let s = [self.steady.v, self.steady.p, self.steady.r, self.steady.phi];
        let through: f64 = self.steady_delta_a + k.iter().zip(&s).map(|(k, s)| k * s).sum::<f64>();
        let mut row = DMatrix::zeros(1, 6);
        for (j, kj) in k.iter().enumerate() {
            row[(0, j)] = -kj;
        }
        row[(0, 4)] = -through * c;
        row[(0, 5)] = -through * c / l1;
        let mut bb = DMatrix::zeros(6, 1);
        bb.view_mut((0, 0), (5, 1)).copy_from(b);
        aa + bb * row
    }

    /// Clears the wind estimate.
    pub fn reset(&mut self) {
        if let Some(w) = self.wind.as_mut() {
            w.reset();
        }
    }

    /// The L1 bank command φ_c for the measured flight and the commands (module docs),
    /// within the commanded roll limit, rad.
    pub fn bank_command(&self, f: &Flight, c: &Commands) -> f64 {
        let vg = f.ground_speed.max(1.0);
        let l1 = l1_distance(self.period, self.damping, vg);
        let acceleration = match c.path {
            Some(track) => lateral_acceleration(
                path_angle(track.cross_track, l1, f.course - track.course),
                vg,
                l1,
                self.damping,
            ),
            None => {
                let eta = wrap_angle(c.course - f.course).clamp(-FRAC_PI_2, FRAC_PI_2);
                vg * c.course_rate + lateral_acceleration(eta, vg, l1, self.damping)
            }
        };
        let limit = c.roll_limit.max(0.0);
        (acceleration / self.gravity).atan().clamp(-limit, limit)
    }

    /// Aileron for one sample: L1's bank command tracked by the LQR law (module docs).
    pub fn update(&mut self, f: &Flight, c: &Commands) -> f64 {
        let bank = self.bank_command(f, c) - self.trim.phi;
        let v_air = match self.wind.as_mut() {
            Some(w) => w.update(f).y,
            None => f.va * f.beta.sin(),
        };
        let (k, s, t) = (&self.k, &self.steady, &self.trim);
        let delta_a = self.trim_delta_a + self.steady_delta_a * bank
            - k.v * (v_air - t.v - s.v * bank)
            - k.p * (f.p - t.p - s.p * bank)
            - k.r * (f.r - t.r - s.r * bank)
            - k.phi * (f.phi - t.phi - bank);
        delta_a.clamp(-self.delta_a_max, self.delta_a_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::trim::TrimTarget;
    use crate::control::commands::PathTrack;
    use crate::control::design::operating_point;
    use crate::dynamics::models::six_dof::SixDof;
    use crate::dynamics::params::Airframe;
    use approx::assert_relative_eq;
    use std::f64::consts::FRAC_PI_4;

    fn x8_law() -> L1Lateral {
        let model = SixDof::new(Airframe::x8());
        let lin = operating_point(&model, &TrimTarget::straight(12.5, -3f64.to_radians())).unwrap();
        let pid = PidDesign::default();
        let gains = PidGainSet::design(&lin.airframe, &lin.transfer_functions(), &lin.trim, &pid).unwrap();
        L1Lateral::design(&lin, &gains, &pid, &LqrDesign::default(), 0.02).unwrap()
    }

    /// The bank command of a known geometry is the closed form φ = atan(4ζ² V² sin η / (L1 g))
    /// with η = −asin(e_y/L1) − (χ − χ_q), L1 = ζ T V/π: right of the path and heading away
    /// it banks left; the capture angle saturates at 45°; the roll limit holds.
    #[test]
    fn the_bank_command_matches_the_closed_form() {
        let law = x8_law();
        let (vg, e_y, course) = (12.0, 5.0, 0.1);
        let l1 = law.damping * law.period * vg / PI;
        let c = Commands {
            path: Some(PathTrack {
                course: 0.0,
                cross_track: e_y,
            }),
            roll_limit: 1.5,
            ..Commands::hold(0.0, 10.0, 12.0)
        };
        let f = Flight {
            ground_speed: vg,
            course,
            ..Flight::default()
        };
        let eta = -(e_y / l1).asin() - course;
        let expected = (4.0 * law.damping.powi(2) * vg * vg * eta.sin() / (l1 * law.gravity)).atan();
        assert_relative_eq!(law.bank_command(&f, &c), expected, epsilon = 1e-12);
        assert!(expected < 0.0);
        let far = Commands {
            path: Some(PathTrack {
                course: 0.0,
                cross_track: 1e4,
            }),
            ..c
        };
        let on_course = Flight { course: 0.0, ..f };
        let saturated = (4.0 * law.damping.powi(2) * vg * vg * (-FRAC_PI_4).sin() / (l1 * law.gravity)).atan();
        assert_relative_eq!(law.bank_command(&on_course, &far), saturated, epsilon = 1e-12);
        let limited = Commands {
            roll_limit: 0.05,
            ..far
        };
        assert_relative_eq!(law.bank_command(&on_course, &limited), -0.05);
        // ζ = 1/√2 is Park, Deyst and How's a = 2 V² sin η / L1.
        assert_relative_eq!(
            lateral_acceleration(0.3, vg, l1, FRAC_1_SQRT_2),
            2.0 * vg * vg * 0.3f64.sin() / l1,
            max_relative = 1e-12
        );
    }
}
