//! The autopilot's one input: a flat record of measured flight quantities in the runway
//! frame.
//!
//! Runway frame: origin at the aim point on the ground plane, x along the runway heading
//! ψ_rwy, y to the right of it, h up (h = −p_d; the ground plane is h = 0). Angles that
//! depend on the horizontal reference — course χ and heading ψ — are measured from the
//! runway heading and wrapped to (−π, π]. For flights that do not land (the straight,
//! turn and climbing-turn scenarios) the "runway" is any reference frame, e.g. the NED
//! origin with heading 0, so that x = north and y = east.
//!
//! [`Flight`] holds only what a sensor suite (GNSS position and velocity, air-data probe,
//! attitude and rate gyros) measures, and exactly what an observation vector can carry:
//! no knowledge of the wind beyond what airspeed and ground velocity together imply. A
//! reference policy rebuilds it from an observation with [`Flight::from_values`].

use crate::dynamics::models::six_dof::{AirData, SixDof, State};
use crate::dynamics::simulator::Simulator;
use crate::error::{require_finite, Result};
use crate::math::wrap_angle;

/// Measured flight quantities (SI, radians, runway frame).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Flight {
    /// Time, s.
    pub time: f64,
    /// Along-track position x from the aim point, m (negative before it).
    pub x: f64,
    /// Cross-track position y from the centreline, m (positive to the right).
    pub y: f64,
    /// Height above the ground plane h = −p_d, m.
    pub h: f64,
    /// Ground velocity along the runway, m/s.
    pub vx: f64,
    /// Ground velocity across the runway (to the right), m/s.
    pub vy: f64,
    /// Vertical speed ḣ = −ṗ_d, m/s (positive climbing).
    pub h_dot: f64,
    /// Horizontal ground speed V_g, m/s.
    pub ground_speed: f64,
    /// Course χ (direction of the horizontal ground velocity) from the runway heading, rad.
    pub course: f64,
    /// Airspeed V_a, m/s.
    pub va: f64,
    /// Angle of attack α, rad.
    pub alpha: f64,
    /// Sideslip β, rad.
    pub beta: f64,
    /// Roll φ, rad.
    pub phi: f64,
    /// Pitch θ, rad.
    pub theta: f64,
    /// Heading ψ from the runway heading, rad.
    pub psi: f64,
    /// Body roll rate p, rad/s.
    pub p: f64,
    /// Body pitch rate q, rad/s.
    pub q: f64,
    /// Body yaw rate r, rad/s.
    pub r: f64,
}

impl Flight {
    /// Measures the 6-DoF simulator's current state in the `runway` frame.
    pub fn measure(sim: &Simulator<SixDof>, runway: &Runway) -> Flight {
        let air = sim.model.air_data(sim.state(), sim.air());
        Flight::from_state(sim.state(), &air, runway, sim.time())
    }

    /// Measures a 6-DoF state: `air` is its air data (from the simulator's air mass),
    /// `runway` the frame, `time` the clock.
    pub fn from_state(state: &State, air: &AirData, runway: &Runway, time: f64) -> Flight {
        let (phi, theta, psi) = state.euler();
        let v_ned = state.rotation() * state.velocity_body();
        let (x, y) = runway.to_runway(state.pn, state.pe);
        let (vx, vy) = runway.rotate_to_runway(v_ned.x, v_ned.y);
        let ground_speed = vx.hypot(vy);
        Flight {
            time,
            x,
            y,
            h: -state.pd,
            vx,
            vy,
            h_dot: -v_ned.z,
            ground_speed,
            course: if ground_speed > 1e-9 {
                crate::math::atan2(vy, vx)
            } else {
                0.0
            },
            va: air.va,
            alpha: air.alpha,
            beta: air.beta,
            phi,
            theta,
            psi: wrap_angle(psi - runway.heading),
            p: state.p,
            q: state.q,
            r: state.r,
        }
    }

    /// Field names in [`Flight::to_values`] order.
    pub const NAMES: [&'static str; 18] = [
        "time",
        "x",
        "y",
        "h",
        "vx",
        "vy",
        "h_dot",
        "ground_speed",
        "course",
        "va",
        "alpha",
        "beta",
        "phi",
        "theta",
        "psi",
        "p",
        "q",
        "r",
    ];

    /// The fields as a flat array in [`Flight::NAMES`] order.
    pub fn to_values(&self) -> [f64; 18] {
        [
            self.time,
            self.x,
            self.y,
            self.h,
            self.vx,
            self.vy,
            self.h_dot,
            self.ground_speed,
            self.course,
            self.va,
            self.alpha,
            self.beta,
            self.phi,
            self.theta,
            self.psi,
            self.p,
            self.q,
            self.r,
        ]
    }

    /// The record from a flat array in [`Flight::NAMES`] order (the inverse of
    /// [`Flight::to_values`]).
    pub fn from_values(v: &[f64; 18]) -> Flight {
        Flight {
            time: v[0],
            x: v[1],
            y: v[2],
            h: v[3],
            vx: v[4],
            vy: v[5],
            h_dot: v[6],
            ground_speed: v[7],
            course: v[8],
            va: v[9],
            alpha: v[10],
            beta: v[11],
            phi: v[12],
            theta: v[13],
            psi: v[14],
            p: v[15],
            q: v[16],
            r: v[17],
        }
    }

    /// Linear interpolation between `self` (s = 0) and `next` (s = 1); angles are
    /// interpolated along the shorter arc.
    pub fn lerp(&self, next: &Flight, s: f64) -> Flight {
        let a = self.to_values();
        let b = next.to_values();
        let mut out = [0.0; 18];
        for i in 0..18 {
            out[i] = a[i] + s * (b[i] - a[i]);
        }
        let mut f = Flight::from_values(&out);
        f.course = wrap_angle(self.course + s * wrap_angle(next.course - self.course));
        f.psi = wrap_angle(self.psi + s * wrap_angle(next.psi - self.psi));
        f.phi = wrap_angle(self.phi + s * wrap_angle(next.phi - self.phi));
        f
    }
}

/// A runway on the ground plane: the aim point (NED north, east; h = 0) and the heading.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Runway {
    /// North coordinate of the aim point, m.
    pub north: f64,
    /// East coordinate of the aim point, m.
    pub east: f64,
    /// Runway heading ψ_rwy (direction of landing) from north, rad.
    pub heading: f64,
}

impl Runway {
    /// A runway at (`north`, `east`) with heading `heading` (rad); all must be finite.
    pub fn new(north: f64, east: f64, heading: f64) -> Result<Runway> {
        require_finite("runway.north", north)?;
        require_finite("runway.east", east)?;
        require_finite("runway.heading", heading)?;
        Ok(Runway {
            north,
            east,
            heading: wrap_angle(heading),
        })
    }

    /// The NED frame itself (aim point at the origin, heading north): x = north, y = east.
    pub fn ned() -> Runway {
        Runway {
            north: 0.0,
            east: 0.0,
            heading: 0.0,
        }
    }

    /// Rotates a horizontal NED vector into runway axes (along, right).
    #[inline]
    pub fn rotate_to_runway(&self, north: f64, east: f64) -> (f64, f64) {
        let (s, c) = self.heading.sin_cos();
        (c * north + s * east, -s * north + c * east)
    }

    /// Rotates a horizontal runway-axes vector (along, right) into NED (north, east).
    #[inline]
    pub fn rotate_to_ned(&self, along: f64, right: f64) -> (f64, f64) {
        let (s, c) = self.heading.sin_cos();
        (c * along - s * right, s * along + c * right)
    }

    /// Runway-frame position (x, y) of an NED position.
    #[inline]
    pub fn to_runway(&self, north: f64, east: f64) -> (f64, f64) {
        self.rotate_to_runway(north - self.north, east - self.east)
    }

    /// NED position (north, east) of a runway-frame position.
    #[inline]
    pub fn to_ned(&self, x: f64, y: f64) -> (f64, f64) {
        let (n, e) = self.rotate_to_ned(x, y);
        (self.north + n, self.east + e)
    }

    /// The steady wind (NED, m/s) of a crosswind of `speed` m/s blowing *from the right*
    /// of the runway (positive) towards its left.
    pub fn crosswind_ned(&self, speed: f64) -> nalgebra::Vector3<f64> {
        let (n, e) = self.rotate_to_ned(0.0, -speed);
        nalgebra::Vector3::new(n, e, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::models::six_dof::{quaternion_from_euler, AirData};
    use approx::assert_relative_eq;

    #[test]
    fn runway_frame_measurements() {
        // Runway heading east (90°), aim point at (100, 50) NED; aircraft 30 m before it,
        // 2 m right (south) of the centreline, flying east at 12 m/s, 1 m/s descent.
        let runway = Runway::new(100.0, 50.0, std::f64::consts::FRAC_PI_2).unwrap();
        let [e0, e1, e2, e3] = quaternion_from_euler(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let state = State {
            pn: 98.0,
            pe: 20.0,
            pd: -10.0,
            u: 12.0,
            v: 0.0,
            w: 1.0,
            e0,
            e1,
            e2,
            e3,
            p: 0.1,
            q: 0.2,
            r: 0.3,
        };
        let air = AirData {
            va: 12.0,
            alpha: 0.08,
            beta: 0.0,
        };
        let f = Flight::from_state(&state, &air, &runway, 1.5);
        assert_relative_eq!(f.x, -30.0, epsilon = 1e-12);
        assert_relative_eq!(f.y, 2.0, epsilon = 1e-12);
        assert_relative_eq!(f.h, 10.0);
        assert_relative_eq!(f.vx, 12.0, epsilon = 1e-12);
        assert_relative_eq!(f.vy, 0.0, epsilon = 1e-12);
        assert_relative_eq!(f.h_dot, -1.0, epsilon = 1e-12);
        assert_relative_eq!(f.course, 0.0, epsilon = 1e-12);
        assert_relative_eq!(f.psi, 0.0, epsilon = 1e-12);
        assert_eq!(Flight::from_values(&f.to_values()), f);
    }

    #[test]
    fn runway_round_trip_and_crosswind() {
        let rw = Runway::new(10.0, -5.0, 0.7).unwrap();
        let (x, y) = rw.to_runway(40.0, 30.0);
        let (n, e) = rw.to_ned(x, y);
        assert_relative_eq!(n, 40.0, epsilon = 1e-12);
        assert_relative_eq!(e, 30.0, epsilon = 1e-12);
        // North runway, wind from the right (east) blows west.
        let w = Runway::ned().crosswind_ned(4.0);
        assert_relative_eq!(w.x, 0.0, epsilon = 1e-12);
        assert_relative_eq!(w.y, -4.0, epsilon = 1e-12);
    }
}
