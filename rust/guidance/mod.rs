//! Guidance: what the autopilot should fly, from where the aircraft is.
//!
//! - [`path`]: straight-line and orbit following by vector fields (Beard & McLain ch. 10).
//! - [`landing`]: glide slope to the aim point, exponential flare with throttle cut, and the
//!   crosswind strategy (see that module for why the Zagi cannot decrab).
//! - [`touchdown`]: ground-contact detection at the interpolated instant and the touchdown
//!   verdict of `landing.md` (a pure function the RL environment reuses).
//!
//! Everything works in the runway frame of [`Runway`] (x along, y right, h up), on the
//! measured [`crate::control::Flight`], and returns [`crate::control::autopilot::Commands`].

pub mod landing;
pub mod path;
pub mod touchdown;

use crate::error::{require_finite, Result};

/// Wraps an angle to (−π, π].
#[inline]
pub fn wrap_angle(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let a = angle.rem_euclid(TAU);
    if a > PI {
        a - TAU
    } else {
        a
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
    use approx::assert_relative_eq;

    #[test]
    fn wrap_angle_range() {
        use std::f64::consts::PI;
        assert_relative_eq!(wrap_angle(3.0 * PI), PI, epsilon = 1e-12);
        assert_relative_eq!(wrap_angle(-PI), PI, epsilon = 1e-12);
        assert_relative_eq!(wrap_angle(0.5 - 4.0 * PI), 0.5, epsilon = 1e-12);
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
