//! Vector-field path following (Beard & McLain ch. 10, §10.2–10.3).
//!
//! **Straight line** through r with course χ_q (book eqs. 10.1–10.8): the cross-track error
//! e_y = −sin χ_q (x − r_x) + cos χ_q (y − r_y) and the course command
//!
//! ```text
//! χ_c = χ_q − χ_∞ (2/π) atan(k_path e_y),
//! ```
//!
//! which turns towards the line at up to χ_∞ when far from it and along it when on it.
//! Linearized, ė_y = V_g sin(χ − χ_q) ≈ −V_g χ_∞ (2/π) k_path e_y: the line is approached
//! with the time constant 1/(V_g χ_∞ (2/π) k_path), which must be several times slower than
//! the course loop.
//!
//! **Orbit** of centre c, radius ρ, direction λ = +1 clockwise (right turn), −1
//! counter-clockwise (book eq. 10.13): with d = ‖p − c‖ and ϕ = atan2(y − c_y, x − c_x),
//!
//! ```text
//! χ_c = ϕ + λ (π/2 + atan(k_orbit (d − ρ)/ρ)),
//! ```
//!
//! plus the course-rate feed-forward χ̇_c = λ V_g/ρ of the steady turn, which the autopilot
//! turns into the coordinated roll φ_ff = atan(V_g χ̇_c / g) (book eq. 9.11 / §10.3).
//!
//! Coordinates are the runway frame's (x along, y right): both it and NED are right-handed
//! with z down, so "clockwise seen from above" means the same in both.

use crate::error::{require_finite, require_positive, Error, Result};
use crate::math::wrap_angle;
use std::f64::consts::FRAC_PI_2;

/// Course command of a path follower with its feed-forward and errors.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CourseCommand {
    /// Commanded course χ_c, rad (wrapped to (−π, π]).
    pub course: f64,
    /// Course-rate feed-forward χ̇_c, rad/s (zero on straight lines).
    pub course_rate: f64,
    /// Signed path error: the cross-track error e_y for lines (positive right of the
    /// line), d − ρ for orbits (positive outside), m.
    pub path_error: f64,
}

/// A straight line through (x, y) with course χ_q.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StraightLine {
    /// A point on the line, along-track coordinate, m.
    pub x: f64,
    /// A point on the line, cross-track coordinate, m.
    pub y: f64,
    /// Course of the line χ_q, rad.
    pub course: f64,
    /// Approach angle far from the line χ_∞, rad (0 < χ_∞ ≤ π/2).
    pub chi_inf: f64,
    /// Vector-field gain k_path, 1/m.
    pub k_path: f64,
}

impl StraightLine {
    /// Default χ_∞ = 60°: steep enough to capture, shallow enough not to overshoot.
    pub const CHI_INF: f64 = std::f64::consts::FRAC_PI_3;
    /// Default k_path = 0.03 1/m: at 13–15 m/s the line is approached with a time constant
    /// of about 3.5 s, about three times slower than the course loop (ω_nχ ≈ 0.9 rad/s).
    pub const K_PATH: f64 = 0.03;

    /// A line with the default field; errors name the bad field.
    pub fn new(x: f64, y: f64, course: f64) -> Result<StraightLine> {
        StraightLine {
            x,
            y,
            course,
            chi_inf: Self::CHI_INF,
            k_path: Self::K_PATH,
        }
        .validated()
    }

    /// Checks the fields.
    pub fn validated(self) -> Result<StraightLine> {
        require_finite("line.x", self.x)?;
        require_finite("line.y", self.y)?;
        require_finite("line.course", self.course)?;
        require_positive("line.k_path", self.k_path)?;
        if !(self.chi_inf > 0.0 && self.chi_inf <= FRAC_PI_2) {
            return Err(Error::invalid(
                "line.chi_inf",
                format!("must be in (0, pi/2], got {}", self.chi_inf),
            ));
        }
        Ok(self)
    }

    /// Cross-track error e_y of a position, m (positive right of the line).
    #[inline]
    pub fn cross_track(&self, x: f64, y: f64) -> f64 {
        let (s, c) = self.course.sin_cos();
        -s * (x - self.x) + c * (y - self.y)
    }

    /// Course command at a position.
    #[inline]
    pub fn command(&self, x: f64, y: f64) -> CourseCommand {
        let e_y = self.cross_track(x, y);
        let course = self.course - self.chi_inf * (2.0 / std::f64::consts::PI) * (self.k_path * e_y).atan();
        CourseCommand {
            course: wrap_angle(course),
            course_rate: 0.0,
            path_error: e_y,
        }
    }
}

/// A circular orbit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orbit {
    /// Centre, along-track coordinate, m.
    pub center_x: f64,
    /// Centre, cross-track coordinate, m.
    pub center_y: f64,
    /// Radius ρ, m (> 0).
    pub radius: f64,
    /// Direction λ: +1 clockwise (right turn), −1 counter-clockwise.
    pub direction: f64,
    /// Vector-field gain k_orbit (dimensionless).
    pub k_orbit: f64,
}

impl Orbit {
    /// Default k_orbit = 2: the radius error decays with V_g k_orbit/ρ = 0.3 rad/s at 15 m/s
    /// on a 100 m orbit, three times slower than the course loop.
    pub const K_ORBIT: f64 = 2.0;

    /// An orbit with the default field; `radius` > 0, `clockwise` picks λ.
    pub fn new(center_x: f64, center_y: f64, radius: f64, clockwise: bool) -> Result<Orbit> {
        require_finite("orbit.center_x", center_x)?;
        require_finite("orbit.center_y", center_y)?;
        require_positive("orbit.radius", radius)?;
        Ok(Orbit {
            center_x,
            center_y,
            radius,
            direction: if clockwise { 1.0 } else { -1.0 },
            k_orbit: Self::K_ORBIT,
        })
    }

    /// Distance from the centre, m.
    #[inline]
    pub fn distance(&self, x: f64, y: f64) -> f64 {
        (x - self.center_x).hypot(y - self.center_y)
    }

    /// Course command at a position, with ground speed `ground_speed` for the feed-forward.
    #[inline]
    pub fn command(&self, x: f64, y: f64, ground_speed: f64) -> CourseCommand {
        let d = self.distance(x, y);
        let phase = crate::math::atan2(y - self.center_y, x - self.center_x);
        let lambda = self.direction;
        let course = phase + lambda * (FRAC_PI_2 + (self.k_orbit * (d - self.radius) / self.radius).atan());
        CourseCommand {
            course: wrap_angle(course),
            course_rate: lambda * ground_speed / self.radius,
            path_error: d - self.radius,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn straight_line_field() {
        let line = StraightLine::new(0.0, 0.0, 0.0).unwrap();
        // On the line: fly along it.
        assert_relative_eq!(line.command(50.0, 0.0).course, 0.0);
        // Right of the line: turn left, towards it, never beyond χ_∞.
        let c = line.command(0.0, 20.0);
        assert!(c.course < 0.0 && c.course > -line.chi_inf);
        assert_relative_eq!(c.path_error, 20.0);
        assert_relative_eq!(line.command(0.0, 1e9).course, -line.chi_inf, epsilon = 1e-6);
    }

    #[test]
    fn orbit_field() {
        let orbit = Orbit::new(0.0, 100.0, 100.0, true).unwrap();
        // At the origin (on the circle, west of... i.e. at phase −π/2): clockwise travel is
        // along +x (north), course 0.
        let c = orbit.command(0.0, 0.0, 15.0);
        assert_relative_eq!(c.course, 0.0, epsilon = 1e-12);
        assert_relative_eq!(c.course_rate, 0.15);
        // Outside the circle the course turns inwards (towards +y).
        assert!(orbit.command(0.0, -20.0, 15.0).course > 0.0);
        assert!(orbit.command(0.0, 20.0, 15.0).course < 0.0);
        assert!(Orbit::new(0.0, 0.0, -1.0, true).is_err());
    }
}
