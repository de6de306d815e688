//! Wind estimation: the slowly varying wind from ground velocity and air data, so that
//! the feedback laws can tell the aircraft's own motion from a gust.
//!
//! The lateral LQR laws regulate the air-relative sideslip velocity v because in calm air
//! it *is* a state of the aircraft. In turbulence the measured value also carries the gust
//! itself — for the Zagi at 13 m/s in light MIL-F-8785C turbulence, σ_v = 1.39–1.51 m/s with
//! a length scale of 23 m at 3 m height to 116 m at 20 m (corner V/L of 0.1–0.6 rad/s) —
//! and the course law's gain on v (≈ 0.67 rad of aileron per m/s) turns that into a
//! bang-bang aileron. The wind that the aircraft moves in is
//!
//! ```text
//! W = V_ground − R(φ, θ, ψ) (u, v, w)_air,   (u, v, w)_air = V_a (cos α cos β, sin β, sin α cos β),
//! ```
//!
//! measured every sample from [`Flight`]; its first-order low-pass Ŵ (time constant τ_w)
//! is the steady wind plus the slow part of the gust. The lateral laws then feed back the
//! body y component of V_ground − Ŵ: the aircraft's motion relative to the slowly varying air,
//! equal to the air-relative velocity in steady wind and free of gusts faster than 1/τ_w.
//! The Flight record is all this uses: the estimator sees what a GNSS receiver, an air-data
//! probe and an attitude reference measure, as the reference policies do.

use nalgebra::Vector3;

use crate::control::Flight;
use crate::dynamics::models::six_dof::rotation_from_euler;

/// First-order low-pass wind estimate in the runway frame (x along, y right, z down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindEstimate {
    /// Time constant τ_w, s.
    pub tau: f64,
    dt: f64,
    wind: Option<Vector3<f64>>,
}

impl WindEstimate {
    /// An estimator with time constant `tau` for the sample time `dt` (both positive).
    pub fn new(tau: f64, dt: f64) -> WindEstimate {
        WindEstimate { tau, dt, wind: None }
    }

    /// Forgets the estimate (the next sample restarts it).
    pub fn reset(&mut self) {
        self.wind = None;
    }

    /// The current estimate Ŵ (runway frame, m/s), if any sample was seen.
    pub fn wind(&self) -> Option<Vector3<f64>> {
        self.wind
    }

    /// Takes one sample and returns the body velocity (u, v, w) relative to Ŵ, m/s.
    pub fn update(&mut self, f: &Flight) -> Vector3<f64> {
        let r = rotation_from_euler(f.phi, f.theta, f.psi);
        let (sa, ca) = f.alpha.sin_cos();
        let (sb, cb) = f.beta.sin_cos();
        let air_body = Vector3::new(f.va * ca * cb, f.va * sb, f.va * sa * cb);
        let ground = Vector3::new(f.vx, f.vy, -f.h_dot);
        let measured = ground - r * air_body;
        let gain = self.dt / (self.tau + self.dt);
        let wind = match self.wind {
            Some(w) if measured.iter().all(|c| c.is_finite()) => w + gain * (measured - w),
            Some(w) => w,
            None if measured.iter().all(|c| c.is_finite()) => measured,
            None => Vector3::zeros(),
        };
        self.wind = Some(wind);
        r.tr_mul(&(ground - wind))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flight(va: f64, alpha: f64, beta: f64, psi: f64, wind: Vector3<f64>) -> Flight {
        let (phi, theta) = (0.1, 0.05);
        let r = rotation_from_euler(phi, theta, psi);
        let air = r * Vector3::new(
            va * alpha.cos() * beta.cos(),
            va * beta.sin(),
            va * alpha.sin() * beta.cos(),
        );
        let g = air + wind;
        Flight {
            vx: g.x,
            vy: g.y,
            h_dot: -g.z,
            va,
            alpha,
            beta,
            phi,
            theta,
            psi,
            ..Flight::default()
        }
    }

    #[test]
    fn in_steady_wind_it_returns_the_air_data() {
        let wind = Vector3::new(-2.0, 3.0, 0.2);
        let mut e = WindEstimate::new(2.0, 0.02);
        for _ in 0..10 {
            let s = e.update(&flight(13.0, 0.15, 0.05, 0.3, wind));
            assert!((s.norm() - 13.0).abs() < 1e-9 && (s.z.atan2(s.x) - 0.15).abs() < 1e-9);
            assert!((s.y - 13.0 * 0.05f64.sin()).abs() < 1e-9);
        }
        assert!((e.wind().unwrap() - wind).norm() < 1e-9);
    }

    #[test]
    fn a_fast_gust_is_filtered_and_a_lasting_one_is_learned() {
        let steady = Vector3::new(0.0, 4.0, 0.0);
        let mut e = WindEstimate::new(2.0, 0.02);
        e.update(&flight(13.0, 0.15, 0.0, 0.0, steady));
        // A 1.5 m/s side gust shifts the measured sideslip; the smoothed v moves by
        // 1 − exp(−t/τ) of it: 1 % after one sample, 63 % after τ.
        let gust = Vector3::new(0.0, 1.5, 0.0);
        let beta = (-1.5f64 / 13.0).asin();
        let s = e.update(&flight(13.0, 0.15, beta, 0.0, steady + gust));
        assert!(s.y.abs() < 0.03 * 1.5, "{}", s.y);
        let mut last = s;
        for _ in 0..100 {
            last = e.update(&flight(13.0, 0.15, beta, 0.0, steady + gust));
        }
        let expected = -1.5 * (1.0 - (-101.0f64 * 0.02 / 2.02).exp());
        assert!((last.y - expected).abs() < 0.05, "{} vs {expected}", last.y);
    }

    #[test]
    fn a_non_finite_sample_does_not_poison_the_estimate() {
        let mut e = WindEstimate::new(2.0, 0.02);
        e.update(&flight(13.0, 0.15, 0.0, 0.0, Vector3::zeros()));
        let mut bad = flight(13.0, 0.15, 0.0, 0.0, Vector3::zeros());
        bad.vx = f64::NAN;
        e.update(&bad);
        assert!(e.wind().unwrap().iter().all(|c| c.is_finite()));
    }
}
