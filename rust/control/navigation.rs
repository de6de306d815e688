//! The onboard navigation: the [`Flight`] record estimated from the raw sensor readings of
//! [`crate::dynamics::sensors`], so that an observation or an autopilot built on it sees
//! what the aircraft's own sensors give, never the true state.
//!
//! One [`Navigator::estimate`] per control period (dt). Frames as in [`Flight`] (runway
//! frame, h up); the GPS and AHRS readings are NED.
//!
//! # Position and velocity
//! The GPS fix is held between fixes (5 Hz against a 50 Hz control rate) and time-stamped;
//! its position is propagated over the fix's age with the fix's own velocity,
//! p = p_fix + age · v_fix (13 m/s over a 0.2 s old fix is 2.6 m), then moved to the
//! runway frame ([`Runway::to_runway`]). vx, vy, ground speed and course come from the GPS
//! velocity rotated into runway axes ([`Runway::rotate_to_runway`]); ḣ = −v_down of the
//! GPS (σ 0.05 m/s), not a derivative of the height estimate, which would differentiate
//! the barometer's or rangefinder's noise.
//!
//! # Height: a complementary filter
//! ```text
//! ĥ⁺ = ĥ_pred + K (h_meas − ĥ_pred),   ĥ_pred = ĥ + dt · ḣ_gps,   K = dt / (τ + dt)
//! ```
//! The GPS vertical velocity carries the fast part, a height measurement the slow part:
//! - with a rangefinder reading, h_meas = range · cos φ̂ cos θ̂ (flat ground, AHRS
//!   attitude) and τ = [`RANGE_TIME_CONSTANT`] (0.1 s: it is the best height there is, and
//!   the short lag only smooths the switch when it comes into range);
//! - otherwise h_meas = ½ (h_baro + h_gps), τ = [`HEIGHT_TIME_CONSTANT`] (2 s). The
//!   barometer's slow error is its per-episode bias (0.5 m 1-σ in the typical sensors) and
//!   the GPS height's its Gauss–Markov error (0.40 m): about equal, hence equal weights.
//!   The 2 s filter takes the barometer's 0.8 m white noise down to a few centimetres.
//!
//! With exact sensors in steady flight (ḣ constant) the prediction is exact, so the
//! estimate equals the true height.
//!
//! # Attitude and rates
//! φ, θ and ψ are the AHRS output (ψ relative to the runway heading, wrapped); p, q, r are
//! the gyro readings with their bias left in: the calibrated bias (0.5 °/s 1-σ) enters only
//! the rate-damping terms of the laws, whose integrators take out the small surface offset
//! it makes. The airspeed is the pitot's.
//!
//! # Angle of attack and sideslip
//! No small UAV measures α or β; they are estimated from the air-relative body velocity
//! Rᵀ(V_gps − Ŵ), with R = R(φ̂, θ̂, ψ̂) and Ŵ an NED wind estimate:
//! α̂ = atan2(w_b, u_b), β̂ = asin(v_b / |v|), each clamped to ±[`MAX_AIR_ANGLE`].
//!
//! The wind has three components and the pitot gives one equation, |Rᵀ(V_g − W)| = V_a, so
//! in straight flight it is not observable without assumptions. Two are made for each wind
//! sample: no vertical wind (W_d = 0; gusts average out) and no sideslip (β = 0: a wing
//! without rudder flies straight with β = 0 and near it in turns). The air velocity is
//! then V_a (cos α_s x_b + sin α_s z_b) (x_b, z_b the body axes in NED), and its down
//! component must equal the GPS one:
//! ```text
//! a cos α_s + b sin α_s = v_down,   a = V_a R₃₁ = −V_a sin θ,   b = V_a R₃₃ = V_a cos φ cos θ
//! α_s = atan2(b, a) − acos(v_down / √(a² + b²))      (wings level: α_s = θ − γ)
//! ```
//! The sample W_s = V_g − V_a (cos α_s x_b + sin α_s z_b) (its down part set to 0) is
//! low-passed as in [`crate::control::wind_estimate`], Ŵ⁺ = Ŵ + K (W_s − Ŵ) with
//! τ = [`WIND_TIME_CONSTANT`] (2 s, the LQR laws' wind time constant). The first sample is
//! taken as it is: the wind that makes the estimate consistent with the pitot. So Ŵ is
//! the steady wind plus the slow part of the gusts, and α̂, β̂ are the angles of the
//! aircraft's motion through that slowly varying air: exact in steady wind and straight
//! flight; in turbulence they miss the gusts faster than 1/τ, above all the vertical gust
//! (w_g / V_a in α) and the side gust (v_g / V_a in β), which nothing on board measures.
//!
//! Below [`MIN_AIRSPEED`] the air data mean nothing (a pitot on the ground): α̂ = β̂ = 0
//! and the wind estimate is left as it is. Finite readings give a finite record.

use nalgebra::{Matrix3, Vector3};

use crate::control::flight::Runway;
use crate::control::Flight;
use crate::dynamics::models::six_dof::rotation_from_euler;
use crate::dynamics::sensors::SensorReadings;
use crate::math::{atan2, wrap_angle};

/// Time constant of the wind estimate Ŵ, s.
pub const WIND_TIME_CONSTANT: f64 = 2.0;
/// Time constant of the height filter on the barometer/GPS blend, s.
pub const HEIGHT_TIME_CONSTANT: f64 = 2.0;
/// Time constant of the height filter on the rangefinder, s.
pub const RANGE_TIME_CONSTANT: f64 = 0.1;
/// Weight of the barometer in the barometer/GPS height blend (the GPS has the rest).
pub const BARO_WEIGHT: f64 = 0.5;
/// Airspeed below which α̂ and β̂ are 0 and the wind estimate is not updated, m/s.
pub const MIN_AIRSPEED: f64 = 1.0;
/// Bound on |α̂| and |β̂|, rad (45°): far beyond the Zagi's stall, so a larger value can
/// only come from a bad wind estimate.
pub const MAX_AIR_ANGLE: f64 = std::f64::consts::FRAC_PI_4;

/// The onboard estimator of the [`Flight`] record (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Navigator {
    /// Estimate period, s.
    dt: f64,
    /// Wind estimate Ŵ, NED, m/s; None before the first air-data sample.
    wind: Option<Vector3<f64>>,
    /// Height estimate ĥ, m; None before the first estimate.
    height: Option<f64>,
}

impl Navigator {
    /// A navigator called every `dt` s (positive; the control period).
    pub fn new(dt: f64) -> Navigator {
        Navigator {
            dt,
            wind: None,
            height: None,
        }
    }

    /// Forgets the wind and height estimates (the next call restarts them).
    pub fn reset(&mut self) {
        self.wind = None;
        self.height = None;
    }

    /// The current wind estimate Ŵ (NED, m/s), if an air-data sample was seen.
    pub fn wind(&self) -> Option<Vector3<f64>> {
        self.wind
    }

    /// The flight record estimated from one sensor read, in the `runway` frame, stamped
    /// `time` (s).
    pub fn estimate(&mut self, readings: &SensorReadings, runway: &Runway, time: f64) -> Flight {
        let r = readings;
        let age = r.gps_age;
        let velocity_ned = Vector3::new(r.gps_v_north, r.gps_v_east, r.gps_v_down);
        let (x, y) = runway.to_runway(r.gps_north + age * r.gps_v_north, r.gps_east + age * r.gps_v_east);
        let (vx, vy) = runway.rotate_to_runway(r.gps_v_north, r.gps_v_east);
        let ground_speed = vx.hypot(vy);
        let h_dot = -r.gps_v_down;
        let h = self.update_height(r, r.gps_height + age * h_dot, h_dot);
        let rotation = rotation_from_euler(r.ahrs_phi, r.ahrs_theta, r.ahrs_psi);
        let (alpha, beta) = self.air_angles(r.airspeed, &rotation, &velocity_ned);
        Flight {
            time,
            x,
            y,
            h,
            vx,
            vy,
            h_dot,
            ground_speed,
            course: if ground_speed > 1e-9 { atan2(vy, vx) } else { 0.0 },
            va: r.airspeed,
            alpha,
            beta,
            phi: r.ahrs_phi,
            theta: r.ahrs_theta,
            psi: wrap_angle(r.ahrs_psi - runway.heading),
            p: r.gyro_p,
            q: r.gyro_q,
            r: r.gyro_r,
        }
    }

    /// One step of the height filter (module docs); `gps_height` is propagated to now.
    fn update_height(&mut self, r: &SensorReadings, gps_height: f64, h_dot: f64) -> f64 {
        let tilt = r.ahrs_phi.cos() * r.ahrs_theta.cos();
        let (measured, tau) = match r.range {
            Some(range) if tilt > 0.0 => (range * tilt, RANGE_TIME_CONSTANT),
            _ => (
                BARO_WEIGHT * r.baro_height + (1.0 - BARO_WEIGHT) * gps_height,
                HEIGHT_TIME_CONSTANT,
            ),
        };
        let h = match self.height {
            Some(h) => {
                let predicted = if h_dot.is_finite() { h + self.dt * h_dot } else { h };
                if measured.is_finite() {
                    predicted + self.dt / (tau + self.dt) * (measured - predicted)
                } else {
                    predicted
                }
            }
            None if measured.is_finite() => measured,
            None => 0.0,
        };
        self.height = Some(h);
        h
    }

    /// α̂ and β̂ after one wind-estimate update (module docs).
    fn air_angles(&mut self, airspeed: f64, rotation: &Matrix3<f64>, velocity_ned: &Vector3<f64>) -> (f64, f64) {
        if airspeed.is_nan() || airspeed < MIN_AIRSPEED || !velocity_ned.iter().all(|v| v.is_finite()) {
            return (0.0, 0.0);
        }
        if let Some(sample) = wind_sample(airspeed, rotation, velocity_ned) {
            let gain = self.dt / (WIND_TIME_CONSTANT + self.dt);
            self.wind = Some(match self.wind {
                Some(w) => w + gain * (sample - w),
                None => sample,
            });
        }
        let Some(wind) = self.wind else {
            return (0.0, 0.0);
        };
        let air = rotation.tr_mul(&(velocity_ned - wind));
        let speed = air.norm();
        if speed.is_nan() || speed <= 1e-6 {
            return (0.0, 0.0);
        }
        let alpha = atan2(air.z, air.x).clamp(-MAX_AIR_ANGLE, MAX_AIR_ANGLE);
        let beta = (air.y / speed)
            .clamp(-1.0, 1.0)
            .asin()
            .clamp(-MAX_AIR_ANGLE, MAX_AIR_ANGLE);
        (alpha, beta)
    }
}

/// One wind sample from the pitot, the GPS velocity and the attitude, assuming no vertical
/// wind and no sideslip (module docs); None where the attitude leaves α undetermined.
pub(crate) fn wind_sample(airspeed: f64, rotation: &Matrix3<f64>, velocity_ned: &Vector3<f64>) -> Option<Vector3<f64>> {
    let (body_x, body_z) = (rotation.column(0), rotation.column(2));
    let (a, b) = (airspeed * body_x.z, airspeed * body_z.z);
    let norm = a.hypot(b);
    if norm.is_nan() || norm <= 1e-9 {
        return None;
    }
    let alpha =
        wrap_angle(atan2(b, a) - (velocity_ned.z / norm).clamp(-1.0, 1.0).acos()).clamp(-MAX_AIR_ANGLE, MAX_AIR_ANGLE);
    let air = airspeed * (alpha.cos() * body_x + alpha.sin() * body_z);
    let mut wind = velocity_ned - air;
    wind.z = 0.0;
    wind.iter().all(|w| w.is_finite()).then_some(wind)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::trim::{trim_six_dof, TrimTarget};
    use crate::control::autopilot::Autopilot;
    use crate::control::commands::Commands;
    use crate::control::lqr_autopilot::{LqrAutopilot, LqrDesign};
    use crate::dynamics::models::six_dof::{Controls, SixDof};
    use crate::dynamics::params::Airframe;
    use crate::dynamics::sensors::{SensorConfig, Sensors};
    use crate::dynamics::simulator::Simulator;
    use crate::dynamics::wind::{GustModel, Turbulence, Wind};

    /// Control period and simulator step (the landing env's 50 Hz with 2 RK4 sub-steps).
    const DT: f64 = 0.02;
    const SUBSTEPS: usize = 2;

    /// Sensors with every σ zero, sampled at every read.
    fn exact_sensors() -> SensorConfig {
        SensorConfig {
            gps_rate: 1.0 / DT,
            range_rate: 1.0 / DT,
            ..SensorConfig::noise_free()
        }
    }

    /// A simulator at the trim of (`va`, `gamma`) at height `h`, heading `psi`, moved into
    /// the steady `wind` (NED), and the trim controls.
    fn trimmed(va: f64, gamma: f64, h: f64, psi: f64, wind: Wind, seed: u64) -> (Simulator<SixDof>, Controls) {
        let model = SixDof::new(Airframe::zagi());
        let trim = trim_six_dof(&model, &TrimTarget::straight(va, gamma)).unwrap();
        let state = crate::dynamics::models::six_dof::EulerState {
            pd: -h,
            psi,
            ..trim.state
        }
        .in_steady_wind(&wind.steady_ned)
        .to_quaternion();
        (
            Simulator::new(model, state, wind, DT / SUBSTEPS as f64, seed).unwrap(),
            trim.controls,
        )
    }

    fn step(sim: &mut Simulator<SixDof>, u: &Controls) {
        for _ in 0..SUBSTEPS {
            sim.step(u).unwrap();
        }
    }

    #[test]
    fn exact_sensors_give_the_true_flight_in_steady_wind() {
        let runway = Runway::new(40.0, -25.0, 0.4).unwrap();
        let steady = Wind::new(Vector3::new(-2.0, 3.0, 0.0), Turbulence::None, GustModel::default()).unwrap();
        // Level above the rangefinder's reach, a 4° descent through it, level within it.
        for (gamma, h0) in [(0.0, 30.0), (-4f64.to_radians(), 12.0), (0.0, 6.0)] {
            let (mut sim, u) = trimmed(13.0, gamma, h0, 0.3, steady.clone(), 0);
            let mut sensors = Sensors::new(exact_sensors(), 5).unwrap();
            let mut nav = Navigator::new(DT);
            for k in 0..500 {
                let readings = sensors.read(&sim, DT);
                let estimate = nav.estimate(&readings, &runway, sim.time());
                let truth = Flight::measure(&sim, &runway);
                for ((name, e), t) in Flight::NAMES.iter().zip(estimate.to_values()).zip(truth.to_values()) {
                    let tolerance = match *name {
                        "alpha" | "beta" => 1e-6,
                        _ => 1e-6 * (1.0 + t.abs()),
                    };
                    assert!((e - t).abs() < tolerance, "γ = {gamma}, step {k}: {name} {e} vs {t}");
                }
                step(&mut sim, &u);
            }
            assert!((nav.wind().unwrap() - steady.steady_ned).norm() < 1e-6);
        }
    }

    /// RMS errors of (α̂, β̂, ĥ, ŷ) over a minute of LQR-held level flight at 13 m/s and
    /// height `h` in light turbulence with a 3 m/s crosswind, read by `config`. The autopilot
    /// flies on the true record, so the flight is the same whatever the sensors.
    fn errors_in_turbulence(h: f64, seed: u64, config: SensorConfig) -> [f64; 4] {
        let runway = Runway::ned();
        let wind = Wind::new(Vector3::new(0.0, -3.0, 0.0), Turbulence::Light, GustModel::default()).unwrap();
        let (mut sim, _) = trimmed(13.0, 0.0, h, 0.0, wind, seed);
        let model = SixDof::new(Airframe::zagi());
        let mut autopilot =
            LqrAutopilot::new(&model, &TrimTarget::straight(13.0, 0.0), LqrDesign::default(), DT).unwrap();
        let commands = Commands::hold(0.0, h, 13.0);
        let mut sensors = Sensors::new(config, seed).unwrap();
        let mut nav = Navigator::new(DT);
        let mut sums = [0.0; 4];
        let (settle, n) = (250, 3000);
        for k in 0..settle + n {
            let truth = Flight::measure(&sim, &runway);
            let estimate = nav.estimate(&sensors.read(&sim, DT), &runway, sim.time());
            assert!(estimate.to_values().iter().all(|v| v.is_finite()));
            // Count after 5 s, when the wind estimate has settled.
            if k >= settle {
                let errors = [
                    estimate.alpha - truth.alpha,
                    estimate.beta - truth.beta,
                    estimate.h - truth.h,
                    estimate.y - truth.y,
                ];
                for (s, e) in sums.iter_mut().zip(errors) {
                    *s += e * e;
                }
            }
            let u = autopilot.update(&truth, &commands);
            step(&mut sim, &u);
        }
        sums.map(|s| (s / n as f64).sqrt())
    }

    /// In light turbulence α̂ and β̂ miss the gusts (≈ 0.06 rad RMS in α, the vertical gust
    /// over V_a; 0.05–0.1 rad in β, the side gust) even with exact sensors: nothing on board
    /// measures them. The typical sensors' noise adds little to that.
    #[test]
    fn typical_sensors_keep_the_estimate_close_in_light_turbulence() {
        for (h, seed) in [(30.0, 1), (6.0, 2)] {
            let [alpha, beta, height, cross] = errors_in_turbulence(h, seed, SensorConfig::typical());
            let [alpha_exact, beta_exact, _, _] = errors_in_turbulence(h, seed, exact_sensors());
            assert!(
                alpha < 0.1 && alpha < alpha_exact + 0.01,
                "h = {h}: α̂ RMS error {alpha} ({alpha_exact} exact)"
            );
            assert!(
                beta < 0.15 && beta < beta_exact + 0.01,
                "h = {h}: β̂ RMS error {beta} ({beta_exact} exact)"
            );
            // Within the rangefinder's reach its 2 cm; above it the barometer's bias and the
            // GPS height error, half each.
            let height_bound = if h < 10.0 { 0.05 } else { 1.5 };
            assert!(height < height_bound, "h = {h}: ĥ RMS error {height}");
            assert!(cross < 1.0, "h = {h}: ŷ RMS error {cross}");
        }
    }

    #[test]
    fn degenerate_readings_give_a_finite_record() {
        let runway = Runway::new(10.0, 5.0, 1.0).unwrap();
        let mut nav = Navigator::new(DT);
        let at_rest = SensorReadings::default();
        let moving = SensorReadings {
            gps_v_north: 12.0,
            gps_v_down: 0.5,
            airspeed: 0.0,
            ..at_rest
        };
        let blown = SensorReadings {
            airspeed: 12.0,
            ..at_rest
        };
        let vertical = SensorReadings {
            airspeed: 12.0,
            ahrs_theta: std::f64::consts::FRAC_PI_2,
            gps_v_down: 30.0,
            range: Some(0.0),
            ..at_rest
        };
        for readings in [at_rest, moving, blown, vertical, at_rest, blown] {
            let f = nav.estimate(&readings, &runway, 0.0);
            assert!(f.to_values().iter().all(|v| v.is_finite()), "{readings:?} → {f:?}");
            assert!(f.alpha.abs() <= MAX_AIR_ANGLE && f.beta.abs() <= MAX_AIR_ANGLE);
        }
        let f = Navigator::new(DT).estimate(&moving, &runway, 0.0);
        assert_eq!((f.alpha, f.beta), (0.0, 0.0));
        assert!(Navigator::new(DT).wind().is_none());
    }

    #[test]
    fn reset_forgets_the_estimates() {
        let steady = Wind::new(Vector3::new(0.0, 4.0, 0.0), Turbulence::None, GustModel::default()).unwrap();
        let (sim, _) = trimmed(13.0, 0.0, 30.0, 0.0, steady, 0);
        let mut sensors = Sensors::new(exact_sensors(), 0).unwrap();
        let mut nav = Navigator::new(DT);
        let first = nav.estimate(&sensors.read(&sim, DT), &Runway::ned(), 0.0);
        nav.reset();
        assert!(nav.wind().is_none());
        assert_eq!(nav.estimate(&sensors.read(&sim, DT), &Runway::ned(), 0.0), first);
    }
}
