//! An extended Kalman filter for the onboard navigation, in the style of ArduPilot's EKF3
//! and PX4's EKF2 but sized for a landing: the [`Flight`] record estimated from the raw
//! sensors of [`crate::dynamics::sensors`] (the env's `sensors="ekf"`; the complementary
//! filter of [`crate::control::navigation`] is `sensors="typical"`).
//!
//! # States
//! An INS propagated with the gyros and accelerometers holds the nominal state: attitude
//! quaternion q (body to NED), NED velocity v and position p, gyro bias b_g, accelerometer
//! bias b_a, the NE wind w = (w_n, w_e) (no vertical wind; a random walk sized for light
//! turbulence at the estimated height, `wind_walk`), the barometer's bias b_baro,
//! the GNSS height error e_gps and the AHRS heading error e_ψ. The filter carries the
//! covariance of the 20-element error state
//! `δx = (δθ, δv, δp, δb_g, δb_a, δw, δb_baro, δe_gps, δe_ψ)`, δθ the attitude error as a small rotation in NED
//! axes (R = (I + \[δθ\]×) R̂), as EKF2's error-state formulation does. After each
//! correction the error is folded into the nominal state.
//!
//! # Propagation (once per read, Δt = the control period)
//! ```text
//! q ← q ⊗ exp(½ (ω_prev + ω) Δt − b_g Δt)            trapezoid on the gyro reads
//! v ← v + (R(q) (f − b_a) + g) Δt                      f: the mean specific force of the read
//! p ← p + ½ (v_prev + v) Δt
//! δθ̇ = −R δb_g,  δv̇ = −[R (f − b_a)]× δθ − R δb_a,  δṗ = δv
//! ```
//! The accelerometer of [`crate::dynamics::sensors`] reports the mean specific force over the
//! read period in the body axes of the read (an IMU's delta velocity), so the velocity step
//! uses the attitude after the rotation step: with exact sensors the INS is exact to the
//! trapezoid's error. The covariance step P ← F P Fᵀ + Q, F = I + A Δt, applies the sparse A
//! in place to the rows, then to the columns (11 lane updates each, not two 20 × 20
//! products; `transition.rs`).
//!
//! # Measurements (scalar, sequential, each gated)
//! | measurement | model | R | gate |
//! |---|---|---|---|
//! | GNSS position n, e (each fresh fix) | p_n, p_e | σ_gps,h² | 5 σ |
//! | GNSS height (each fresh fix) | −p_d + e_gps | σ_gps,v² (1 − e^{−2 T_fix/τ_gps}) | 5 σ |
//! | GNSS velocity n, e, d (each fresh fix) | v | σ_gps,v,vel² | 5 σ |
//! | barometer height | −p_d + b_baro | (σ_p / ρ g)² | 5 σ |
//! | rangefinder slant range (in range) | −p_d / R₃₃ | σ_r² | 5 σ |
//! | pitot airspeed | \|v − w\| | (σ_Δp / ρ V)² | 4 σ |
//! | AHRS heading (no magnetometer is modelled) | ψ(q) + e_ψ | σ_ψ² (1 − e^{−2 Δt/τ_ψ}) | 3 σ |
//! | sideslip: lateral specific force, or β = 0 | see below | see below | 5 σ |
//!
//! The gates are EKF3's defaults for a plane (`EK3_VEL_I_GATE`, `EK3_POS_I_GATE`,
//! `EK3_HGT_I_GATE`, `EK3_RNG_I_GATE` = 500 %, `EK3_EAS_I_GATE` = 400 %,
//! `EK3_MAG_I_GATE` = 300 %, `docs/sensors.md`): a measurement whose innovation ν has
//! ν² > k² S (S = H P Hᵀ + R) is rejected. Every R comes from the sensor figures of
//! [`SensorConfig`] (the derivations are in `docs/sensors.md`). The barometer's per-episode
//! bias (prior σ_baro,bias) and the GNSS height error (Gauss–Markov, σ_gps,v and τ_gps,
//! propagated by its exact transition) are states: both are nearly constant over a
//! landing, and fusing them as white noise made the filter claim a height σ of a few
//! centimetres above the rangefinder's reach and reject the range when it came (a 7 σ
//! innovation for a 0.35 m error). The horizontal GNSS error, which nothing else
//! observes, is fused as white with its stationary σ. The AHRS heading error (Gauss–Markov,
//! σ_ψ = 2°, τ_ψ = 30 s) is a state too: fused as white (R = σ_ψ² · 2 τ_ψ / Δt, its worth
//! per read) the yaw gyro bias went unobserved and ψ̂ drifted to 3° RMS in calm air.
//!
//! # Sideslip
//! [`SideslipFusion::SideForce`] fuses the lateral specific force through the airframe's
//! side-force model, f_y = ½ ρ V² S / m · (C_Y0 + C_Yβ β + b/(2V) (C_Yp p + C_Yr r)), with
//! β = v_b,y / V from the air-relative body velocity v_b = Rᵀ (v − w); R = σ_acc² plus the
//! aileron term the filter does not see, (½ ρ V² S / m · C_Yδa · δ_max / 3)².
//! [`SideslipFusion::Synthetic`] fuses β = 0 as EKF3 and EKF2 do (`FuseSideslip`,
//! R_β = 0.03 rad²). Either makes the wind observable with the pitot.
//!
//! # Resets and faults
//! - GNSS: if fresh fixes have been rejected for [`GNSS_RETRY_TIME`] (EKF3's
//!   `gpsRetryTimeUseTAS_ms`, 10 s with an airspeed sensor), position and velocity are reset
//!   to the fix; during an outage (no fresh fix) the INS dead-reckons with the air data.
//! - Rangefinder: spikes fail the gate; after [`RANGE_RESET_TIME`] of continuous rejection
//!   the height is reset to the range (the filter, not the sensor, was wrong).
//! - Pitot: after [`PITOT_FAIL_TIME`] of continuous rejection the pitot is declared failed
//!   for the episode and V_a comes from the states, |v − w|.
//! - A non-finite state or covariance re-initializes the filter from the next read.
//!
//! # Output
//! x, y, h, the ground velocity, course, α = atan2(v_b,z, v_b,x), β = asin(v_b,y / |v_b|),
//! φ, θ, ψ from q, and p, q, r the gyro reads less b̂_g. V_a is the pitot's reading
//! whenever the gate accepted it at this read, and |v_b| from the states otherwise (the
//! pitot rejected, failed or below [`MIN_AIRSPEED`]), as ArduPlane's TECS flies the
//! airspeed sensor's reading and falls back to the EKF's synthetic airspeed. The airspeed
//! is what the lift answers to, gusts included. With the wind walk sized for the height
//! (`wind_walk`) |v_b| follows the gusts nearly as well: on the X8 in light turbulence
//! with 4 m/s of crosswind (300 episodes, seeds 0–99 and 500–699) the two land within a
//! point of each other (LQR 72 % and 72 %, PID 55 % and 54 %, TECS 51 % and 51 %, the
//! shipped PPO 59 % and 58 %). With the 50 m walk at every height |v_b| missed the
//! near-ground gusts: LQR 58 %, PID 41 %, TECS 49 %, PPO 50 % (docs/sensors.md).

use nalgebra::{Matrix3, SMatrix, SVector, UnitQuaternion, Vector3};

use crate::control::flight::Runway;
use crate::control::navigation::wind_sample;
use crate::control::Flight;
use crate::dynamics::params::Airframe;
use crate::dynamics::sensors::{SensorConfig, SensorReadings};
use crate::dynamics::wind::{gust_params, GustModel, Turbulence};
use crate::math::{atan2, wrap_angle};

mod transition;
use transition::propagate;

/// Error-state size: δθ, δv, δp, δb_g, δb_a (3 each), the NE wind (2), the barometer's
/// bias, the GNSS height error and the AHRS heading error (1 each).
pub const STATES: usize = 20;
type Cov = SMatrix<f64, STATES, STATES>;
type Row = SVector<f64, STATES>;

const THETA: usize = 0;
const VEL: usize = 3;
const POS: usize = 6;
const GYRO_BIAS: usize = 9;
const ACCEL_BIAS: usize = 12;
const WIND: usize = 15;
const BARO_BIAS: usize = 17;
const GNSS_HEIGHT_ERROR: usize = 18;
const HEADING_ERROR: usize = 19;

/// GNSS position and velocity innovation gate, σ (EKF3 `EK3_POS_I_GATE`, `EK3_VEL_I_GATE`).
pub const GNSS_GATE: f64 = 5.0;
/// Barometer and rangefinder gate, σ (EKF3 `EK3_HGT_I_GATE`, `EK3_RNG_I_GATE`).
pub const HEIGHT_GATE: f64 = 5.0;
/// Airspeed gate, σ (EKF3 `EK3_EAS_I_GATE`).
pub const AIRSPEED_GATE: f64 = 4.0;
/// Heading gate, σ (EKF3 `EK3_MAG_I_GATE`).
pub const HEADING_GATE: f64 = 3.0;
/// Sideslip gate, σ (chosen as the GNSS one).
pub const SIDESLIP_GATE: f64 = 5.0;
/// Rejected GNSS fixes for this long reset position and velocity to the fix, s (EKF3
/// `gpsRetryTimeUseTAS_ms`).
pub const GNSS_RETRY_TIME: f64 = 10.0;
/// Continuous rangefinder rejection for this long resets the height to the range, s.
pub const RANGE_RESET_TIME: f64 = 1.0;
/// Continuous airspeed rejection for this long declares the pitot failed, s.
pub const PITOT_FAIL_TIME: f64 = 2.0;
/// Below this airspeed the air data are not fused, m/s.
pub const MIN_AIRSPEED: f64 = 3.0;
/// Synthetic-sideslip noise, rad² (EKF3 and EKF2 `FuseSideslip`: R_BETA = 0.03).
pub const SYNTHETIC_SIDESLIP_VARIANCE: f64 = 0.03;
/// Light-turbulence gust σ_u, m/s, and scale length L_u, m (Beard & McLain Table 4.1, at
/// 50 m): the wind states' first guess's error. Their random walk follows the height
/// (`wind_walk`).
pub const WIND_GUST_SIGMA: f64 = 1.06;
/// See [`WIND_GUST_SIGMA`].
pub const WIND_GUST_LENGTH: f64 = 200.0;
/// The time over which a bias state may wander by its own σ, s (the sensors' biases are
/// constant over an episode; the random walk keeps the covariance from collapsing).
pub const BIAS_WANDER_TIME: f64 = 3600.0;

/// How the filter observes the sideslip.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SideslipFusion {
    /// The lateral specific force through the airframe's side-force model.
    SideForce,
    /// The synthetic β = 0 pseudo-measurement (EKF3, EKF2).
    Synthetic,
}

impl SideslipFusion {
    /// The fusion this project flies on `airframe`: the side force on both shipped
    /// airframes (measured over the landing grid, `docs/sensors.md`: with β = 0 the Zagi,
    /// whose C_n_β ≈ 0 keeps the sideslip a gust gives it, had a β̂ error of 7.9° RMS
    /// against 1.1° and landed 0–2 % of calm approaches against 57–71 %; the X8's β̂ error
    /// was 2.2° against 0.8°, its landings the same).
    pub fn for_airframe(_airframe: &Airframe) -> SideslipFusion {
        SideslipFusion::SideForce
    }
}

/// The fused measurement channels, for the statistics of [`Ekf::stats`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    /// GNSS position, three scalars a fix.
    GnssPosition = 0,
    /// GNSS velocity, three scalars a fix.
    GnssVelocity,
    /// Barometric height.
    Baro,
    /// Rangefinder.
    Range,
    /// Pitot airspeed.
    Airspeed,
    /// AHRS heading.
    Heading,
    /// Lateral specific force or synthetic sideslip.
    Sideslip,
}

/// Number of [`Channel`]s.
pub const CHANNELS: usize = 7;

/// Innovation statistics of one channel.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ChannelStats {
    /// Sum of the accepted scalar innovations' ν² / S.
    pub nis: f64,
    /// Accepted scalar measurements.
    pub accepted: u64,
    /// Rejected scalar measurements.
    pub rejected: u64,
}

/// Measurement noise and model constants of the filter, derived from the sensor figures
/// and the airframe (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Tuning {
    gyro_var: f64,
    accel_var: f64,
    gyro_bias_var: f64,
    accel_bias_var: f64,
    gps_h_var: f64,
    gps_v_var: f64,
    gps_vel_var: f64,
    baro_var: f64,
    baro_bias_var: f64,
    gps_height_decay: f64,
    gps_height_q: f64,
    gps_height_white_var: f64,
    range_var: f64,
    diff_pressure_sigma: f64,
    heading_var: f64,
    heading_prior_var: f64,
    heading_decay: f64,
    heading_q: f64,
    wind_airspeed: f64,
    tilt_var: f64,
    // Side-force model: ρ S / (2 m), b / 2, C_Y0, C_Yβ, C_Yp, C_Yr, C_Yδa δ_max / 3.
    side_k: f64,
    half_span: f64,
    c_y: [f64; 4],
    c_y_unseen: f64,
    rho: f64,
    gravity: f64,
}

/// Status of the filter's fault logic.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Health {
    /// The pitot was declared failed (latched for the episode).
    pub pitot_failed: bool,
    /// Times position and velocity were reset to the GNSS fix.
    pub gnss_resets: u32,
    /// Times the height was reset to the rangefinder.
    pub range_resets: u32,
    /// Time since the last accepted GNSS position, s.
    pub since_gnss: f64,
}

/// The onboard EKF (module docs).
#[derive(Debug, Clone)]
pub struct Ekf {
    dt: f64,
    fusion: SideslipFusion,
    tuning: Tuning,
    initialized: bool,
    q: UnitQuaternion<f64>,
    v: Vector3<f64>,
    p: Vector3<f64>,
    gyro_bias: Vector3<f64>,
    accel_bias: Vector3<f64>,
    wind: [f64; 2],
    baro_bias: f64,
    gps_height_error: f64,
    heading_error: f64,
    cov: Cov,
    last_gyro: Vector3<f64>,
    stats: [ChannelStats; CHANNELS],
    health: Health,
    gnss_rejected_for: f64,
    range_rejected_for: f64,
    pitot_rejected_for: f64,
    /// The pitot reading the gate accepted at the last read (None: rejected, failed or
    /// not fused), the output's airspeed (module docs).
    accepted_airspeed: Option<f64>,
}

impl Ekf {
    /// A filter called every `dt` s for sensors of `sensors` on `airframe`, flying near
    /// `airspeed` m/s (the wind states' random walk, module docs).
    pub fn new(sensors: &SensorConfig, airframe: &Airframe, airspeed: f64, dt: f64, fusion: SideslipFusion) -> Ekf {
        let s = sensors;
        let rho_g = airframe.rho * airframe.gravity;
        let tuning = Tuning {
            gyro_var: s.gyro_sigma * s.gyro_sigma,
            accel_var: s.accel_sigma * s.accel_sigma,
            gyro_bias_var: s.gyro_bias_sigma * s.gyro_bias_sigma,
            // The sensors draw no accelerometer bias: its prior is the white σ.
            accel_bias_var: s.accel_sigma * s.accel_sigma,
            gps_h_var: s.gps_horizontal_sigma.powi(2),
            gps_v_var: s.gps_vertical_sigma.powi(2),
            gps_vel_var: s.gps_velocity_sigma.powi(2),
            baro_var: (s.static_pressure_sigma / rho_g).powi(2),
            baro_bias_var: s.baro_bias_sigma.powi(2),
            // The GNSS height error is Gauss–Markov (σ_v, τ): exact transition per read, and
            // its per-fix innovation σ_v² (1 − e^{−2 T/τ}) as the fix's own noise.
            gps_height_decay: (-dt / s.gps_time_constant).exp(),
            gps_height_q: s.gps_vertical_sigma.powi(2) * -(-2.0 * dt / s.gps_time_constant).exp_m1(),
            gps_height_white_var: s.gps_vertical_sigma.powi(2) * -(-2.0 / (s.gps_rate * s.gps_time_constant)).exp_m1(),
            range_var: s.range_sigma.powi(2),
            diff_pressure_sigma: s.diff_pressure_sigma,
            // The AHRS heading error is Gauss–Markov (σ_ψ, τ_ψ), a state with its exact
            // transition; the read's own noise is one step's innovation of that process.
            heading_var: s.ahrs_heading_sigma.powi(2) * -(-2.0 * dt / s.ahrs_time_constant).exp_m1(),
            heading_prior_var: s.ahrs_heading_sigma.powi(2),
            heading_decay: (-dt / s.ahrs_time_constant).exp(),
            heading_q: s.ahrs_heading_sigma.powi(2) * -(-2.0 * dt / s.ahrs_time_constant).exp_m1(),
            wind_airspeed: airspeed.max(MIN_AIRSPEED),
            tilt_var: s.ahrs_tilt_sigma.powi(2),
            side_k: airframe.rho * airframe.wing_area / (2.0 * airframe.mass),
            half_span: airframe.span / 2.0,
            c_y: [airframe.c_y_0, airframe.c_y_beta, airframe.c_y_p, airframe.c_y_r],
            c_y_unseen: airframe.c_y_delta_a.abs() * airframe.elevon_limit / 3.0,
            rho: airframe.rho,
            gravity: airframe.gravity,
        };
        Ekf {
            dt,
            fusion,
            tuning,
            initialized: false,
            q: UnitQuaternion::identity(),
            v: Vector3::zeros(),
            p: Vector3::zeros(),
            gyro_bias: Vector3::zeros(),
            accel_bias: Vector3::zeros(),
            wind: [0.0; 2],
            baro_bias: 0.0,
            gps_height_error: 0.0,
            heading_error: 0.0,
            cov: Cov::identity(),
            last_gyro: Vector3::zeros(),
            stats: [ChannelStats::default(); CHANNELS],
            health: Health::default(),
            gnss_rejected_for: 0.0,
            range_rejected_for: 0.0,
            pitot_rejected_for: 0.0,
            accepted_airspeed: None,
        }
    }

    /// Forgets everything: the next read initializes the filter.
    pub fn reset(&mut self) {
        self.initialized = false;
        self.stats = [ChannelStats::default(); CHANNELS];
        self.health = Health::default();
        self.gnss_rejected_for = 0.0;
        self.range_rejected_for = 0.0;
        self.pitot_rejected_for = 0.0;
        self.accepted_airspeed = None;
    }

    /// The covariance of the error state.
    pub fn covariance(&self) -> &SMatrix<f64, STATES, STATES> {
        &self.cov
    }

    /// The innovation statistics by [`Channel`].
    pub fn stats(&self) -> &[ChannelStats; CHANNELS] {
        &self.stats
    }

    /// The fault logic's status.
    pub fn health(&self) -> &Health {
        &self.health
    }

    /// The NE wind estimate, m/s.
    pub fn wind(&self) -> [f64; 2] {
        self.wind
    }

    /// The gyro bias estimate, rad/s.
    pub fn gyro_bias(&self) -> Vector3<f64> {
        self.gyro_bias
    }

    /// One read: propagates, fuses what the read holds, and returns the flight record in the
    /// `runway` frame stamped `time`.
    pub fn estimate(&mut self, r: &SensorReadings, runway: &Runway, time: f64) -> Flight {
        let gyro = Vector3::new(r.gyro_p, r.gyro_q, r.gyro_r);
        let accel = Vector3::new(r.accel_x, r.accel_y, r.accel_z);
        let finite_imu = gyro.iter().chain(accel.iter()).all(|x| x.is_finite());
        self.accepted_airspeed = None;
        if !self.initialized {
            self.initialize(r);
        } else if finite_imu {
            self.predict(&gyro, &accel);
            self.fuse_all(r, &gyro, &accel);
        }
        if finite_imu {
            self.last_gyro = gyro;
        }
        let healthy = self.q.coords.iter().all(|x| x.is_finite())
            && self.v.iter().chain(self.p.iter()).all(|x| x.is_finite())
            && self.wind.iter().all(|x| x.is_finite())
            && all_finite(self.cov.as_slice());
        if !healthy {
            self.initialize(r);
        }
        self.flight(&gyro, runway, time)
    }

    fn initialize(&mut self, r: &SensorReadings) {
        let t = self.tuning;
        let finite = |x: f64, or: f64| if x.is_finite() { x } else { or };
        self.q = UnitQuaternion::from_euler_angles(
            finite(r.ahrs_phi, 0.0),
            finite(r.ahrs_theta, 0.0),
            finite(r.ahrs_psi, 0.0),
        );
        let v = Vector3::new(
            finite(r.gps_v_north, 0.0),
            finite(r.gps_v_east, 0.0),
            finite(r.gps_v_down, 0.0),
        );
        let age = finite(r.gps_age, 0.0);
        let rotation = self.q.to_rotation_matrix().into_inner();
        let (height, height_var) = match r.range {
            Some(range) if range.is_finite() && rotation[(2, 2)] > 0.5 => (range * rotation[(2, 2)], t.range_var),
            _ => {
                let (gps, baro) = (finite(r.gps_height, 0.0), finite(r.baro_height, 0.0));
                let baro_var = t.baro_var + t.baro_bias_var;
                let w = t.gps_v_var / (t.gps_v_var + baro_var);
                (w * baro + (1.0 - w) * gps, 1.0 / (1.0 / t.gps_v_var + 1.0 / baro_var))
            }
        };
        self.p = Vector3::new(
            finite(r.gps_north, 0.0) + age * v.x,
            finite(r.gps_east, 0.0) + age * v.y,
            -(height - age * v.z),
        );
        self.v = v;
        self.gyro_bias = Vector3::zeros();
        self.accel_bias = Vector3::zeros();
        let w = wind_guess(finite(r.airspeed, 0.0), &rotation, &v);
        self.wind = [w.x, w.y];
        let mut diag = [0.0; STATES];
        diag[THETA..THETA + 2].fill(t.tilt_var);
        diag[THETA + 2] = t.heading_prior_var;
        diag[VEL..VEL + 3].fill(t.gps_vel_var);
        diag[POS..POS + 2].fill(t.gps_h_var);
        diag[POS + 2] = height_var;
        diag[GYRO_BIAS..GYRO_BIAS + 3].fill(t.gyro_bias_var);
        diag[ACCEL_BIAS..ACCEL_BIAS + 3].fill(t.accel_bias_var);
        diag[WIND..WIND + 2].fill(WIND_GUST_SIGMA * WIND_GUST_SIGMA);
        diag[BARO_BIAS] = t.baro_bias_var;
        diag[GNSS_HEIGHT_ERROR] = t.gps_v_var;
        diag[HEADING_ERROR] = t.heading_prior_var;
        self.cov = Cov::from_diagonal(&Row::from_row_slice(&diag));
        // The first height is a blend of the readings: its error is correlated with the
        // biases (ĥ − h = w e_baro + (1 − w) e_gps without the range; the range's otherwise).
        self.baro_bias = 0.0;
        self.gps_height_error = 0.0;
        self.heading_error = 0.0;
        // ψ̂ is the AHRS heading: its error is the AHRS error's negative (δψ = −e_ψ).
        self.cov[(THETA + 2, HEADING_ERROR)] = -t.heading_prior_var;
        self.cov[(HEADING_ERROR, THETA + 2)] = -t.heading_prior_var;
        if r.range.is_none() {
            let baro_var = t.baro_var + t.baro_bias_var;
            let w = t.gps_v_var / (t.gps_v_var + baro_var);
            // The error δp_d = p_d − p̂_d = ĥ − h = w (b_baro + noise) + (1 − w) e_gps: its
            // covariance with b_baro is w σ_bb², with e_gps (1 − w) σ_v².
            let (cb, cg) = (w * t.baro_bias_var, (1.0 - w) * t.gps_v_var);
            self.cov[(POS + 2, BARO_BIAS)] = cb;
            self.cov[(BARO_BIAS, POS + 2)] = cb;
            self.cov[(POS + 2, GNSS_HEIGHT_ERROR)] = cg;
            self.cov[(GNSS_HEIGHT_ERROR, POS + 2)] = cg;
        }
        self.initialized = true;
    }

    fn predict(&mut self, gyro: &Vector3<f64>, accel: &Vector3<f64>) {
        let dt = self.dt;
        let rate = 0.5 * (self.last_gyro + gyro) - self.gyro_bias;
        self.q *= UnitQuaternion::from_scaled_axis(rate * dt);
        let rotation = self.q.to_rotation_matrix().into_inner();
        let force = rotation * (accel - self.accel_bias);
        let v_next = self.v + (force + Vector3::new(0.0, 0.0, self.tuning.gravity)) * dt;
        self.p += 0.5 * (self.v + v_next) * dt;
        self.v = v_next;
        // P ← F P Fᵀ + Q with F = I + A Δt, in place.
        let t = self.tuning;
        self.gps_height_error *= t.gps_height_decay;
        self.heading_error *= t.heading_decay;
        let decay = (t.gps_height_decay, t.heading_decay);
        let m = &mut self.cov;
        propagate(m, &rotation, &force, dt, decay);
        // Round-off leaves F P Fᵀ a few ulps from symmetric.
        for j in 0..STATES {
            for i in j + 1..STATES {
                let value = 0.5 * (m[(i, j)] + m[(j, i)]);
                m[(i, j)] = value;
                m[(j, i)] = value;
            }
        }
        let q = [
            (THETA, 3, t.gyro_var * dt * dt),
            (VEL, 3, t.accel_var * dt * dt),
            (GYRO_BIAS, 3, t.gyro_bias_var * dt / BIAS_WANDER_TIME),
            (ACCEL_BIAS, 3, t.accel_bias_var * dt / BIAS_WANDER_TIME),
            (WIND, 2, wind_walk(-self.p.z, t.wind_airspeed) * dt),
            (GNSS_HEIGHT_ERROR, 1, t.gps_height_q),
            (HEADING_ERROR, 1, t.heading_q),
        ];
        for (start, n, value) in q {
            for i in start..start + n {
                m[(i, i)] += value;
            }
        }
    }

    fn fuse_all(&mut self, r: &SensorReadings, gyro: &Vector3<f64>, accel: &Vector3<f64>) {
        let t = self.tuning;
        let dt = self.dt;
        // Heading (AHRS), every read.
        if r.ahrs_psi.is_finite() {
            let rot = self.rotation();
            let (r00, r10, r20) = (rot[(0, 0)], rot[(1, 0)], rot[(2, 0)]);
            let n2 = r00 * r00 + r10 * r10;
            if n2 > 1e-6 {
                let mut h = Row::zeros();
                h[THETA] = -r20 * r00 / n2;
                h[THETA + 1] = -r20 * r10 / n2;
                h[THETA + 2] = 1.0;
                h[HEADING_ERROR] = 1.0;
                let nu = wrap_angle(r.ahrs_psi - atan2(r10, r00) - self.heading_error);
                self.fuse(Channel::Heading, nu, &h, t.heading_var, HEADING_GATE);
            }
        }
        // Barometer.
        if r.baro_height.is_finite() {
            let mut h = Row::zeros();
            h[POS + 2] = -1.0;
            h[BARO_BIAS] = 1.0;
            let nu = r.baro_height - (-self.p.z + self.baro_bias);
            self.fuse(Channel::Baro, nu, &h, t.baro_var, HEIGHT_GATE);
        }
        // Rangefinder.
        match r.range {
            Some(range) if range.is_finite() => {
                let rot = self.rotation();
                let r22 = rot[(2, 2)];
                if r22 > 0.5 {
                    let height = -self.p.z;
                    let mut h = Row::zeros();
                    h[POS + 2] = -1.0 / r22;
                    let k = -height / (r22 * r22);
                    h[THETA] = k * rot[(1, 2)];
                    h[THETA + 1] = -k * rot[(0, 2)];
                    let nu = range - height / r22;
                    if self.fuse(Channel::Range, nu, &h, t.range_var, HEIGHT_GATE) {
                        self.range_rejected_for = 0.0;
                    } else {
                        self.range_rejected_for += dt;
                        if self.range_rejected_for >= RANGE_RESET_TIME {
                            self.reset_height(range * r22);
                        }
                    }
                }
            }
            _ => self.range_rejected_for = 0.0,
        }
        // GNSS, at a fresh fix.
        self.health.since_gnss += dt;
        let position = Vector3::new(r.gps_north, r.gps_east, -r.gps_height);
        let velocity = Vector3::new(r.gps_v_north, r.gps_v_east, r.gps_v_down);
        let fresh = r.gps_age == 0.0 && position.iter().chain(velocity.iter()).all(|x| x.is_finite());
        if fresh {
            let mut accepted = false;
            for i in 0..2 {
                let mut h = Row::zeros();
                h[POS + i] = 1.0;
                accepted |= self.fuse(
                    Channel::GnssPosition,
                    position[i] - self.p[i],
                    &h,
                    t.gps_h_var,
                    GNSS_GATE,
                );
            }
            // Height: h + e_gps (the fix's down component is −(h + e_gps)).
            let mut h = Row::zeros();
            h[POS + 2] = -1.0;
            h[GNSS_HEIGHT_ERROR] = 1.0;
            let nu = r.gps_height - (-self.p.z + self.gps_height_error);
            accepted |= self.fuse(Channel::GnssPosition, nu, &h, t.gps_height_white_var, GNSS_GATE);
            for i in 0..3 {
                let mut h = Row::zeros();
                h[VEL + i] = 1.0;
                self.fuse(
                    Channel::GnssVelocity,
                    velocity[i] - self.v[i],
                    &h,
                    t.gps_vel_var,
                    GNSS_GATE,
                );
            }
            if accepted {
                self.health.since_gnss = 0.0;
                self.gnss_rejected_for = 0.0;
            } else {
                self.gnss_rejected_for = self.health.since_gnss;
                if self.gnss_rejected_for >= GNSS_RETRY_TIME {
                    self.reset_to_gnss(&position, &velocity);
                }
            }
        }
        // Pitot airspeed.
        let air = self.v - Vector3::new(self.wind[0], self.wind[1], 0.0);
        let speed = air.norm();
        if !self.health.pitot_failed && r.airspeed.is_finite() && speed > MIN_AIRSPEED {
            let mut h = Row::zeros();
            for i in 0..3 {
                h[VEL + i] = air[i] / speed;
            }
            h[WIND] = -air.x / speed;
            h[WIND + 1] = -air.y / speed;
            let sigma = t.diff_pressure_sigma / (t.rho * r.airspeed.max(speed));
            if self.fuse(Channel::Airspeed, r.airspeed - speed, &h, sigma * sigma, AIRSPEED_GATE) {
                self.pitot_rejected_for = 0.0;
                self.accepted_airspeed = Some(r.airspeed);
            } else {
                self.pitot_rejected_for += dt;
                if self.pitot_rejected_for >= PITOT_FAIL_TIME {
                    self.health.pitot_failed = true;
                }
            }
        }
        // Sideslip.
        let air = self.v - Vector3::new(self.wind[0], self.wind[1], 0.0);
        let rot = self.rotation();
        let body = rot.tr_mul(&air);
        let speed = body.norm();
        if speed > MIN_AIRSPEED && body.x > MIN_AIRSPEED {
            // ∂v_b,y/∂x: the body y axis (velocity), its negative (wind), r₁ × u (attitude).
            let y_axis: Vector3<f64> = rot.column(1).into();
            let cross = y_axis.cross(&air);
            let mut dv = Row::zeros();
            for i in 0..3 {
                dv[VEL + i] = y_axis[i];
                dv[THETA + i] = cross[i];
            }
            dv[WIND] = -y_axis.x;
            dv[WIND + 1] = -y_axis.y;
            match self.fusion {
                SideslipFusion::SideForce if accel.y.is_finite() => {
                    let [c0, cb, cp, cr] = t.c_y;
                    let rates = gyro - self.gyro_bias;
                    let q = t.side_k * speed * speed;
                    let model = q * (c0 + cb * body.y / speed + t.half_span / speed * (cp * rates.x + cr * rates.z))
                        - self.accel_bias.y;
                    let mut h = dv * (t.side_k * speed * cb);
                    h[ACCEL_BIAS + 1] = -1.0;
                    let var = t.accel_var + (q * t.c_y_unseen).powi(2);
                    self.fuse(Channel::Sideslip, accel.y - model, &h, var, SIDESLIP_GATE);
                }
                SideslipFusion::Synthetic => {
                    let h = dv / body.x;
                    let beta = body.y / body.x;
                    self.fuse(Channel::Sideslip, -beta, &h, SYNTHETIC_SIDESLIP_VARIANCE, SIDESLIP_GATE);
                }
                SideslipFusion::SideForce => {}
            }
        }
    }

    /// One scalar update with innovation `nu`, Jacobian `h` and noise `var`, gated at
    /// `gate` σ; returns whether it was accepted.
    fn fuse(&mut self, channel: Channel, nu: f64, h: &Row, var: f64, gate: f64) -> bool {
        // P h over h's non-zero entries only (at most 9 of 20), in the dense product's
        // column order: the terms left out are exact zeros, so the sums are the same.
        let mut ph = Row::zeros();
        for (k, &hk) in h.iter().enumerate() {
            if hk != 0.0 {
                ph.axpy(hk, &self.cov.column(k), 1.0);
            }
        }
        let s = h.dot(&ph) + var;
        let stats = &mut self.stats[channel as usize];
        if !(s.is_finite() && s > 0.0 && nu.is_finite()) || nu * nu > gate * gate * s {
            stats.rejected += 1;
            return false;
        }
        stats.accepted += 1;
        stats.nis += nu * nu / s;
        // P ← P − K S Kᵀ = P − (P h)(P h)ᵀ / S, on the lower triangle (column by column,
        // contiguous) and then mirrored, so it stays exactly symmetric; the diagonal is
        // kept positive against round-off.
        for j in 0..STATES {
            let pj = ph[j] / s;
            let column = &mut self.cov.as_mut_slice()[j * STATES..(j + 1) * STATES];
            for (value, &phi) in column[j..].iter_mut().zip(&ph.as_slice()[j..]) {
                *value -= phi * pj;
            }
            if column[j] < 1e-15 {
                column[j] = 1e-15;
            }
        }
        for j in 0..STATES {
            for i in j + 1..STATES {
                self.cov[(j, i)] = self.cov[(i, j)];
            }
        }
        self.correct(&(ph * (nu / s)));
        true
    }

    fn correct(&mut self, dx: &Row) {
        let theta = Vector3::new(dx[THETA], dx[THETA + 1], dx[THETA + 2]);
        self.q = UnitQuaternion::from_scaled_axis(theta) * self.q;
        for i in 0..3 {
            self.v[i] += dx[VEL + i];
            self.p[i] += dx[POS + i];
            self.gyro_bias[i] += dx[GYRO_BIAS + i];
            self.accel_bias[i] += dx[ACCEL_BIAS + i];
        }
        self.wind[0] += dx[WIND];
        self.wind[1] += dx[WIND + 1];
        self.baro_bias += dx[BARO_BIAS];
        self.gps_height_error += dx[GNSS_HEIGHT_ERROR];
        self.heading_error += dx[HEADING_ERROR];
    }

    /// Resets the horizontal position and the velocity to the fix (EKF3 resets the
    /// horizontal states; the height has its own sensors).
    fn reset_to_gnss(&mut self, position: &Vector3<f64>, velocity: &Vector3<f64>) {
        self.p.x = position.x;
        self.p.y = position.y;
        self.v = *velocity;
        let t = self.tuning;
        for k in (VEL..VEL + 3).chain(POS..POS + 2) {
            for j in 0..STATES {
                self.cov[(k, j)] = 0.0;
                self.cov[(j, k)] = 0.0;
            }
        }
        for i in 0..3 {
            self.cov[(VEL + i, VEL + i)] = t.gps_vel_var;
        }
        self.cov[(POS, POS)] = t.gps_h_var;
        self.cov[(POS + 1, POS + 1)] = t.gps_h_var;
        self.health.gnss_resets += 1;
        self.health.since_gnss = 0.0;
        self.gnss_rejected_for = 0.0;
    }

    fn reset_height(&mut self, height: f64) {
        self.p.z = -height;
        let k = POS + 2;
        for j in 0..STATES {
            self.cov[(k, j)] = 0.0;
            self.cov[(j, k)] = 0.0;
        }
        self.cov[(k, k)] = self.tuning.range_var;
        self.health.range_resets += 1;
        self.range_rejected_for = 0.0;
    }

    fn rotation(&self) -> Matrix3<f64> {
        self.q.to_rotation_matrix().into_inner()
    }

    fn flight(&self, gyro: &Vector3<f64>, runway: &Runway, time: f64) -> Flight {
        let rot = self.rotation();
        let (x, y) = runway.to_runway(self.p.x, self.p.y);
        let (vx, vy) = runway.rotate_to_runway(self.v.x, self.v.y);
        let ground_speed = vx.hypot(vy);
        let body = rot.tr_mul(&(self.v - Vector3::new(self.wind[0], self.wind[1], 0.0)));
        let speed = body.norm();
        let (alpha, beta) = if speed > 1e-6 {
            (atan2(body.z, body.x), (body.y / speed).clamp(-1.0, 1.0).asin())
        } else {
            (0.0, 0.0)
        };
        let va = self.accepted_airspeed.unwrap_or(speed);
        let phi = atan2(rot[(2, 1)], rot[(2, 2)]);
        let theta = (-rot[(2, 0)]).clamp(-1.0, 1.0).asin();
        let psi = atan2(rot[(1, 0)], rot[(0, 0)]);
        let rates = if gyro.iter().all(|x| x.is_finite()) {
            gyro - self.gyro_bias
        } else {
            self.last_gyro - self.gyro_bias
        };
        Flight {
            time,
            x,
            y,
            h: -self.p.z,
            vx,
            vy,
            h_dot: -self.v.z,
            ground_speed,
            course: if ground_speed > 1e-9 { atan2(vy, vx) } else { 0.0 },
            va,
            alpha,
            beta,
            phi,
            theta,
            psi: wrap_angle(psi - runway.heading),
            p: rates.x,
            q: rates.y,
            r: rates.z,
        }
    }
}

/// The wind states' random-walk intensity at height `h` (m) and airspeed `va` (m/s), m²/s³:
/// 2 σ_u² V / L_u, the driving noise of a first-order gust of MIL-F-8785C's light level at
/// that height (σ_u 1.5 m/s and L_u 23 m at 10 ft, 1.2 m/s and 200 m at 50 m). A fixed
/// 50 m intensity left the states ten times too stiff near the ground: in light turbulence
/// at 3 m the pitot's innovations failed the gate for 2 s on end and the pitot was declared
/// failed in flight. A non-finite height takes the 1000 ft values.
fn wind_walk(h: f64, va: f64) -> f64 {
    let h = if h.is_finite() { h } else { f64::INFINITY };
    let g = gust_params(Turbulence::Light, GustModel::MilF8785c, h);
    2.0 * g.sigma_u * g.sigma_u * va / g.l_u
}

/// Whether every value is finite: one pass without an early exit, which the compiler
/// vectorizes (the covariance is checked at every read; nalgebra's element iterator made
/// this a tenth of the filter's time).
fn all_finite(values: &[f64]) -> bool {
    values.iter().fold(true, |finite, x| finite & x.is_finite())
}

/// The wind that makes the pitot and the GNSS velocity agree with no sideslip and no
/// vertical wind (the first guess: [`crate::control::navigation`]'s wind sample), zero
/// below [`MIN_AIRSPEED`] or where the attitude leaves α undetermined.
fn wind_guess(airspeed: f64, rotation: &Matrix3<f64>, velocity: &Vector3<f64>) -> Vector3<f64> {
    if airspeed < MIN_AIRSPEED {
        return Vector3::zeros();
    }
    wind_sample(airspeed, rotation, velocity).unwrap_or_else(Vector3::zeros)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::kind::ControllerKind;
    use crate::dynamics::models::six_dof::rotation_from_euler;
    use crate::dynamics::wind::Turbulence;
    use crate::task::config::{TaskConfig, TaskOptions};
    use crate::task::episode::LandingTask;
    use crate::task::observation::OBSERVATION_SIZE;
    use crate::task::outcome::Outcome;
    use crate::task::plant::SensorSuite;
    use crate::task::policy::ReferencePolicy;

    /// The landing configuration of one grid cell.
    fn cell(airframe: &str, turbulence: Turbulence, crosswind: f64, sensors: SensorSuite) -> TaskConfig {
        let side = std::f64::consts::FRAC_PI_2;
        TaskOptions {
            airframe: Some(Airframe::named(airframe).unwrap()),
            turbulence: Some(turbulence),
            wind_speed: Some((crosswind, crosswind)),
            wind_direction: Some((side, side)),
            sensors: Some(sensors),
            ..TaskOptions::default()
        }
        .build()
        .unwrap()
    }

    /// The NE wind a flight record implies: ground velocity less the air velocity.
    fn record_wind(f: &Flight) -> [f64; 2] {
        let (sa, ca) = f.alpha.sin_cos();
        let (sb, cb) = f.beta.sin_cos();
        let air = rotation_from_euler(f.phi, f.theta, f.psi) * (f.va * Vector3::new(ca * cb, sb, sa * cb));
        [f.vx - air.x, f.vy - air.y]
    }

    /// Squared estimation errors of one step: φ, θ, ψ, h, h below 10 m (NaN above), V_a, α,
    /// β, wind n, wind e.
    fn errors(seen: &Flight, truth: &Flight) -> [f64; 10] {
        let (ws, wt) = (record_wind(seen), record_wind(truth));
        [
            wrap_angle(seen.phi - truth.phi),
            seen.theta - truth.theta,
            wrap_angle(seen.psi - truth.psi),
            seen.h - truth.h,
            if truth.h < 10.0 { seen.h - truth.h } else { f64::NAN },
            seen.va - truth.va,
            seen.alpha - truth.alpha,
            seen.beta - truth.beta,
            ws[0] - wt[0],
            ws[1] - wt[1],
        ]
    }

    /// Landed count and the per-step errors of `episodes` episodes from `first_seed`.
    fn fly(config: &TaskConfig, kind: ControllerKind, first_seed: u64, episodes: u64) -> (u64, Vec<[f64; 10]>) {
        let mut task = LandingTask::new(config.clone()).unwrap();
        let mut policy = ReferencePolicy::new(kind, config).unwrap();
        let mut landed = 0;
        let mut all = Vec::new();
        for seed in first_seed..first_seed + episodes {
            let mut obs = [0f32; OBSERVATION_SIZE];
            task.reset(seed, &mut obs).unwrap();
            policy.reset();
            for _ in 0..3000 {
                let action = policy.act(&obs).unwrap();
                let done = task.step(&action, &mut obs).unwrap().terminated;
                if done {
                    break;
                }
                all.push(errors(task.observed(), task.flight()));
                if let Ok(swap) = std::env::var("EKF_SWAP") {
                    let mut mixed = *task.observed();
                    let t = *task.flight();
                    for field in swap.split(',') {
                        match field {
                            "beta" => mixed.beta = t.beta,
                            "alpha" => mixed.alpha = t.alpha,
                            "psi" => mixed.psi = t.psi,
                            "rates" => (mixed.p, mixed.q, mixed.r) = (t.p, t.q, t.r),
                            "att" => (mixed.phi, mixed.theta) = (t.phi, t.theta),
                            "pos" => (mixed.x, mixed.y, mixed.h) = (t.x, t.y, t.h),
                            "vel" => {
                                (mixed.vx, mixed.vy, mixed.h_dot, mixed.course, mixed.ground_speed) =
                                    (t.vx, t.vy, t.h_dot, t.course, t.ground_speed)
                            }
                            "va" => mixed.va = t.va,
                            _ => {}
                        }
                    }
                    crate::task::observation::encode_observation(
                        &mixed,
                        task.last_action(),
                        task.glide_path(),
                        &mut obs,
                    );
                }
            }
            let end = task.end().copied();
            landed += u64::from(matches!(end.map(|e| e.outcome), Some(Outcome::Good | Outcome::Success)));
            if std::env::var("EKF_REASONS").is_ok() {
                println!(
                    "reason {} {seed} {}",
                    config.airframe.name,
                    end.map_or("none", |e| e.reason.name())
                );
            }
        }
        (landed, all)
    }

    fn rms_p95(errors: &[[f64; 10]], i: usize) -> (f64, f64) {
        let mut a: Vec<f64> = errors.iter().map(|e| e[i].abs()).filter(|x| !x.is_nan()).collect();
        if a.is_empty() {
            return (f64::NAN, f64::NAN);
        }
        a.sort_by(f64::total_cmp);
        let rms = (a.iter().map(|x| x * x).sum::<f64>() / a.len() as f64).sqrt();
        (rms, a[(0.95 * (a.len() - 1) as f64) as usize])
    }

    /// The landing grid behind the EKF, the complementary filter and the true state (run
    /// with `cargo test --release --lib ekf::tests::landing_grid -- --ignored --nocapture`;
    /// `EKF_EPISODES` episodes a cell, default 20; `EKF_SUITES` e.g. "ekf,ideal").
    #[test]
    #[ignore]
    fn landing_grid() {
        let episodes: u64 = std::env::var("EKF_EPISODES")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(20);
        let suites = std::env::var("EKF_SUITES").unwrap_or_else(|_| "ekf,ideal".into());
        let airframes = std::env::var("EKF_AIRFRAMES").unwrap_or_else(|_| "zagi,x8".into());
        let cells = [
            (Turbulence::None, 0.0),
            (Turbulence::None, 2.0),
            (Turbulence::None, 4.0),
            (Turbulence::None, 6.0),
            (Turbulence::Light, 4.0),
        ];
        let names = [
            "phi", "theta", "psi", "h", "h<10m", "va", "alpha", "beta", "wind_n", "wind_e",
        ];
        for airframe in airframes.split(',') {
            for suite in suites.split(',') {
                let suite: SensorSuite = suite.parse().unwrap();
                let mut grid_errors: Vec<[f64; 10]> = Vec::new();
                for kind in [ControllerKind::Pid, ControllerKind::Lqr] {
                    let mut row = format!("| {airframe} | {} | {kind:?} |", suite.name());
                    let results: Vec<(u64, Vec<[f64; 10]>)> = std::thread::scope(|s| {
                        let handles: Vec<_> = cells
                            .iter()
                            .map(|&(turbulence, crosswind)| {
                                let config = cell(airframe, turbulence, crosswind, suite);
                                s.spawn(move || fly(&config, kind, 900_000, episodes))
                            })
                            .collect();
                        handles.into_iter().map(|h| h.join().unwrap()).collect()
                    });
                    for (landed, errors) in results {
                        row += &format!(" {:.0} |", 100.0 * landed as f64 / episodes as f64);
                        grid_errors.extend(errors);
                    }
                    println!("{row}");
                }
                if suite != SensorSuite::Ideal {
                    let mut line = format!("errors {airframe} {}:", suite.name());
                    for (i, name) in names.iter().enumerate() {
                        let (rms, p95) = rms_p95(&grid_errors, i);
                        let scale = if i < 3 || (6..8).contains(&i) {
                            180.0 / std::f64::consts::PI
                        } else {
                            1.0
                        };
                        line += &format!(" {name} {:.3}/{:.3}", rms * scale, p95 * scale);
                    }
                    println!("{line}");
                }
            }
        }
    }

    use crate::analysis::trim::{trim_six_dof, TrimTarget};
    use crate::control::autopilot::Autopilot;
    use crate::control::commands::Commands;
    use crate::control::lqr_autopilot::{LqrAutopilot, LqrDesign};
    use crate::dynamics::models::six_dof::{EulerState, SixDof};
    use crate::dynamics::sensors::{SensorFaults, Sensors};
    use crate::dynamics::simulator::Simulator;
    use crate::dynamics::wind::{GustModel, Wind};

    const DT: f64 = 0.02;

    /// Sensors with every σ zero.
    fn exact_sensors() -> SensorConfig {
        SensorConfig::noise_free()
    }

    /// What one run of [`hold_level`] leaves: the filter, the per-step errors ([`errors`]
    /// order) and the horizontal position error |(x̂ − x, ŷ − y)|, m, with the step's time.
    struct Run {
        ekf: Ekf,
        errors: Vec<(f64, [f64; 10])>,
        horizontal: Vec<(f64, f64)>,
        finite: bool,
    }

    /// `seconds` of LQR-held level flight at 13 m/s and height `h` in `wind` (NED) and
    /// `turbulence`, read by `sensors` with `faults` into a filter tuned for the typical
    /// sensors. The autopilot flies the true record.
    #[allow(clippy::too_many_arguments)]
    fn hold_level(
        airframe: Airframe,
        h: f64,
        wind: Vector3<f64>,
        turbulence: Turbulence,
        sensors: SensorConfig,
        faults: SensorFaults,
        seconds: f64,
        seed: u64,
    ) -> Run {
        let model = SixDof::new(airframe.clone());
        let target = TrimTarget::straight(13.0, 0.0);
        let trim = trim_six_dof(&model, &target).unwrap();
        let state = EulerState { pd: -h, ..trim.state }
            .in_steady_wind(&wind)
            .to_quaternion();
        let wind = Wind::new(wind, turbulence, GustModel::default()).unwrap();
        let mut sim = Simulator::new(model.clone(), state, wind, DT / 2.0, seed).unwrap();
        let mut autopilot = LqrAutopilot::new(&model, &target, LqrDesign::default(), DT).unwrap();
        let commands = Commands::hold(0.0, h, 13.0);
        let mut sensors = Sensors::new(sensors, seed).unwrap().with_faults(faults).unwrap();
        let mut ekf = Ekf::new(&SensorConfig::typical(), &airframe, 13.0, DT, SideslipFusion::SideForce);
        let runway = Runway::ned();
        let mut run = Vec::new();
        let mut horizontal = Vec::new();
        let mut finite = true;
        for _ in 0..(seconds / DT) as usize {
            let truth = Flight::measure(&sim, &runway);
            let seen = ekf.estimate(&sensors.read(&sim, DT), &runway, sim.time());
            finite &= seen.to_values().iter().all(|v| v.is_finite());
            run.push((sim.time(), errors(&seen, &truth)));
            horizontal.push((sim.time(), (seen.x - truth.x).hypot(seen.y - truth.y)));
            let u = autopilot.update(&truth, &commands);
            sim.step(&u).unwrap();
            sim.step(&u).unwrap();
        }
        Run {
            ekf,
            errors: run,
            horizontal,
            finite,
        }
    }

    fn rms_after(run: &Run, from: f64, i: usize) -> f64 {
        let e: Vec<f64> = run
            .errors
            .iter()
            .filter(|(t, _)| *t >= from)
            .map(|(_, e)| e[i])
            .collect();
        (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()
    }

    fn is_spd(p: &Cov) -> bool {
        let asym = (p - p.transpose()).abs().max();
        asym <= 1e-12 * p.abs().max() && p.cholesky().is_some()
    }

    #[test]
    fn the_covariance_stays_symmetric_positive_definite() {
        for (airframe, h) in [(Airframe::zagi(), 30.0), (Airframe::x8(), 6.0)] {
            let faults = SensorFaults {
                range_spike_rate: 0.1,
                ..SensorFaults::default()
            };
            let wind = Vector3::new(0.0, -3.0, 0.0);
            let run = hold_level(
                airframe,
                h,
                wind,
                Turbulence::Light,
                SensorConfig::typical(),
                faults,
                30.0,
                3,
            );
            assert!(run.finite);
            assert!(is_spd(run.ekf.covariance()), "{}", run.ekf.covariance());
            // Every variance stays at or below its prior: the filter only learns.
            let p = run.ekf.covariance();
            assert!(p[(GYRO_BIAS, GYRO_BIAS)] < SensorConfig::typical().gyro_bias_sigma.powi(2));
        }
    }

    /// Noise-free sensors in steady wind, trimmed level flight: the estimate converges to
    /// the truth (the INS is exact to its trapezoid, the wind's first guess is refined).
    #[test]
    fn noise_free_sensors_converge_to_the_truth() {
        for airframe in [Airframe::zagi(), Airframe::x8()] {
            let wind = Vector3::new(-2.0, 3.0, 0.0);
            let run = hold_level(
                airframe,
                30.0,
                wind,
                Turbulence::None,
                exact_sensors(),
                SensorFaults::default(),
                40.0,
                1,
            );
            let last = run.errors.last().unwrap().1;
            let first = run.errors[50].1;
            let deg = 1f64.to_radians();
            // Attitude within 0.05° (tilt) and 0.25° (heading: the heading and the wind
            // share one weakly observed direction in straight flight), air data within
            // 1 cm/s and 0.3°, height 1 cm, wind 5 cm/s.
            let bounds = [
                0.05 * deg,
                0.05 * deg,
                0.25 * deg,
                0.01,
                f64::NAN,
                0.01,
                0.3 * deg,
                0.3 * deg,
                0.05,
                0.05,
            ];
            for (i, bound) in bounds.iter().enumerate().filter(|(_, b)| !b.is_nan()) {
                assert!(last[i].abs() < *bound, "error {i}: {} (bound {bound})", last[i]);
            }
            // The wind's first guess (β = 0 in a trim with β = 0) only improves.
            assert!(last[9].abs() <= first[9].abs() + 1e-3, "{} → {}", first[9], last[9]);
            assert!(run.ekf.gyro_bias().norm() < 1e-3, "{}", run.ekf.gyro_bias());
        }
    }

    /// With the typical noise in calm air the white-noise channels' normalized innovation
    /// squared averages near 1 per scalar (their dimension), and the errors are within the
    /// issue's figures.
    #[test]
    fn typical_noise_gives_consistent_innovations() {
        let (mut nis, mut n) = ([0.0; CHANNELS], [0u64; CHANNELS]);
        let mut errors = [0.0; 4];
        let seeds = 6;
        for seed in 0..seeds {
            let h = if seed % 2 == 0 { 30.0 } else { 6.0 };
            let wind = Vector3::new(1.0, -3.0, 0.0);
            let run = hold_level(
                Airframe::zagi(),
                h,
                wind,
                Turbulence::None,
                SensorConfig::typical(),
                SensorFaults::default(),
                40.0,
                seed,
            );
            for (c, stats) in run.ekf.stats().iter().enumerate() {
                nis[c] += stats.nis;
                n[c] += stats.accepted;
            }
            for (k, i) in [0, 2, 5, 7].into_iter().enumerate() {
                errors[k] += rms_after(&run, 10.0, i).powi(2) / seeds as f64;
            }
        }
        for channel in [
            Channel::GnssVelocity,
            Channel::Airspeed,
            Channel::Sideslip,
            Channel::Range,
            Channel::Baro,
        ] {
            let c = channel as usize;
            let mean = nis[c] / n[c] as f64;
            // The wind walk is sized for light turbulence (`wind_walk`): in calm air the
            // airspeed's innovations are smaller than the filter allows for.
            let low = if channel == Channel::Airspeed { 0.4 } else { 0.6 };
            assert!((low..1.4).contains(&mean), "{channel:?}: mean NIS {mean} over {}", n[c]);
        }
        let [phi, psi, va, beta] = errors.map(f64::sqrt);
        assert!(phi < 1f64.to_radians() && psi < 3f64.to_radians(), "φ {phi}, ψ {psi}");
        assert!(va < 0.5 && beta < 2f64.to_radians(), "V_a {va}, β {beta}");
    }

    /// A barometer 50 m off and a GNSS fix 100 m off are rejected and leave the estimate
    /// where it was.
    #[test]
    fn gating_rejects_an_injected_outlier() {
        let run = hold_level(
            Airframe::zagi(),
            30.0,
            Vector3::zeros(),
            Turbulence::None,
            SensorConfig::typical(),
            SensorFaults::default(),
            10.0,
            4,
        );
        let mut ekf = run.ekf;
        let runway = Runway::ned();
        let base = SensorReadings {
            gyro_p: 0.0,
            accel_z: -9.81,
            ..SensorReadings::default()
        };
        // Reads consistent with the filter's own state, but for the outliers.
        let f = ekf.flight(&Vector3::zeros(), &runway, 0.0);
        let clean = SensorReadings {
            baro_height: f.h + ekf.baro_bias,
            airspeed: f.va,
            gps_north: ekf.p.x,
            gps_east: ekf.p.y,
            gps_height: f.h + ekf.gps_height_error,
            gps_v_north: ekf.v.x,
            gps_v_east: ekf.v.y,
            gps_v_down: ekf.v.z,
            gps_age: 0.5,
            ahrs_phi: f.phi,
            ahrs_theta: f.theta,
            ahrs_psi: f.psi,
            ..base
        };
        let rot = ekf.rotation();
        let clean = SensorReadings {
            accel_x: (rot.transpose() * Vector3::new(0.0, 0.0, -9.81)).x,
            accel_y: (rot.transpose() * Vector3::new(0.0, 0.0, -9.81)).y,
            accel_z: (rot.transpose() * Vector3::new(0.0, 0.0, -9.81)).z,
            ..clean
        };
        // Each outlier, read after a clean sample: one more rejection on its channel, and
        // the figure it would move moves less than `tolerance`.
        let outliers = [
            (
                Channel::Baro,
                SensorReadings {
                    baro_height: clean.baro_height + 50.0,
                    ..clean
                },
                0.5,
            ),
            (
                Channel::GnssPosition,
                SensorReadings {
                    gps_north: clean.gps_north + 100.0,
                    gps_age: 0.0,
                    ..clean
                },
                1.0,
            ),
        ];
        for (channel, outlier, tolerance) in outliers {
            let before = ekf.stats()[channel as usize].rejected;
            let (h0, x0) = {
                let f = ekf.estimate(&clean, &runway, 0.0);
                (f.h, f.x)
            };
            let (h1, x1) = {
                let f = ekf.estimate(&outlier, &runway, 0.0);
                (f.h, f.x)
            };
            assert_eq!(ekf.stats()[channel as usize].rejected, before + 1, "{channel:?}");
            let moved = if channel == Channel::Baro { h1 - h0 } else { x1 - x0 };
            assert!(moved.abs() < tolerance, "{channel:?}: moved {moved}");
        }
    }

    /// A 20 s GNSS outage: the filter dead-reckons on the air data within 15 m horizontally
    /// and takes the fix back when it returns, with no NaN.
    #[test]
    fn a_gnss_outage_is_bridged_and_recovered() {
        let faults = SensorFaults {
            gnss_outage_start: 10.0,
            gnss_outage: 20.0,
            ..SensorFaults::default()
        };
        let wind = Vector3::new(0.0, 4.0, 0.0);
        let run = hold_level(
            Airframe::zagi(),
            30.0,
            wind,
            Turbulence::Light,
            SensorConfig::typical(),
            faults,
            45.0,
            5,
        );
        assert!(run.finite);
        let worst = |t0: f64, t1: f64| {
            run.horizontal
                .iter()
                .filter(|(t, _)| (t0..t1).contains(t))
                .map(|(_, e)| *e)
                .fold(0.0, f64::max)
        };
        let (before, outage, after) = (worst(5.0, 10.0), worst(10.0, 30.0), worst(35.0, 45.0));
        // 0.28 m, 9.6 m and 0.27 m when written: the fix is really gone (the error grows),
        // the air data bound the drift, and the first fixes after it pull the filter back.
        assert!(
            outage > 4.0 * before,
            "no drift without GNSS: {before} m before, {outage} m in the outage"
        );
        assert!(outage < 15.0, "horizontal error in the outage {outage} m");
        assert!(after < 1.0, "horizontal error after the outage {after} m");
        assert!(is_spd(run.ekf.covariance()));
        assert!(run.ekf.health().since_gnss < 1.0, "fixes fused again after the outage");
    }

    /// The record's airspeed is the pitot's reading while the gate accepts it, and in light
    /// turbulence the gate accepts it near the ground as high up: with the wind walk of
    /// 50 m at every height, 418 of 1500 reads at 3 m passed and the pitot was declared
    /// failed after 11 s of level flight.
    #[test]
    fn the_airspeed_is_the_accepted_pitot_reading_near_the_ground_too() {
        let airframe = Airframe::zagi();
        let model = SixDof::new(airframe.clone());
        let target = TrimTarget::straight(13.0, 0.0);
        let trim = trim_six_dof(&model, &target).unwrap();
        let steady = Vector3::new(0.0, 4.0, 0.0);
        let noise = SensorConfig::typical().diff_pressure_sigma / (airframe.rho * 13.0);
        for height in [3.0, 30.0] {
            let state = EulerState {
                pd: -height,
                ..trim.state
            }
            .in_steady_wind(&steady)
            .to_quaternion();
            let wind = Wind::new(steady, Turbulence::Light, GustModel::default()).unwrap();
            let mut sim = Simulator::new(model.clone(), state, wind, DT / 2.0, 8).unwrap();
            let mut autopilot = LqrAutopilot::new(&model, &target, LqrDesign::default(), DT).unwrap();
            let commands = Commands::hold(0.0, height, 13.0);
            let mut sensors = Sensors::new(SensorConfig::typical(), 8).unwrap();
            let mut ekf = Ekf::new(&SensorConfig::typical(), &airframe, 13.0, DT, SideslipFusion::SideForce);
            let runway = Runway::ned();
            let (mut accepted, mut n, mut error_sq) = (0, 0, 0.0);
            let steps = (30.0 / DT) as usize;
            for k in 0..steps {
                let truth = Flight::measure(&sim, &runway);
                let readings = sensors.read(&sim, DT);
                let seen = ekf.estimate(&readings, &runway, sim.time());
                if let Some(reading) = ekf.accepted_airspeed {
                    assert_eq!((seen.va, reading), (reading, readings.airspeed));
                    accepted += 1;
                }
                if k as f64 * DT >= 5.0 {
                    error_sq += (seen.va - truth.va).powi(2);
                    n += 1;
                }
                let u = autopilot.update(&truth, &commands);
                sim.step(&u).unwrap();
                sim.step(&u).unwrap();
            }
            let error = (error_sq / n as f64).sqrt();
            assert!(!ekf.health().pitot_failed, "{height} m");
            assert!(
                accepted as f64 > 0.95 * steps as f64,
                "{height} m: accepted {accepted} of {steps}"
            );
            assert!(
                error < 1.5 * noise,
                "{height} m: V_a RMS error {error} m/s, the pitot's noise {noise}"
            );
        }
    }

    /// A pitot blocked at 10 s reads ≈ 0: it is rejected, declared failed within
    /// [`PITOT_FAIL_TIME`] + 1 s, and V_a comes from the states within 1 m/s.
    #[test]
    fn a_blocked_pitot_is_detected_and_replaced() {
        let faults = SensorFaults {
            pitot_block_start: 10.0,
            pitot_block: 100.0,
            ..SensorFaults::default()
        };
        let wind = Vector3::new(0.0, -3.0, 0.0);
        let run = hold_level(
            Airframe::zagi(),
            30.0,
            wind,
            Turbulence::Light,
            SensorConfig::typical(),
            faults,
            40.0,
            6,
        );
        assert!(run.finite && run.ekf.health().pitot_failed);
        let va = rms_after(&run, 10.0 + PITOT_FAIL_TIME + 1.0, 5);
        assert!(va < 1.0, "V_a RMS error after the failure {va}");
    }

    /// Rangefinder spikes (20 % of the samples) and dropouts (30 %) near the ground: the
    /// spikes are rejected and the height stays within centimetres.
    #[test]
    fn rangefinder_spikes_and_dropouts_are_bounded() {
        let faults = SensorFaults {
            range_spike_rate: 0.2,
            range_dropout_rate: 0.3,
            ..SensorFaults::default()
        };
        let run = hold_level(
            Airframe::x8(),
            6.0,
            Vector3::zeros(),
            Turbulence::None,
            SensorConfig::typical(),
            faults,
            30.0,
            7,
        );
        assert!(run.finite);
        let h = rms_after(&run, 5.0, 4);
        assert!(h < 0.1, "height RMS error {h}");
        let range = run.ekf.stats()[Channel::Range as usize];
        assert!(range.rejected > 100 && range.accepted > 500, "{range:?}");
    }

    /// Non-finite reads never reach the record: the filter holds or re-initializes.
    #[test]
    fn non_finite_readings_give_a_finite_record() {
        let mut ekf = Ekf::new(
            &SensorConfig::typical(),
            &Airframe::zagi(),
            13.0,
            DT,
            SideslipFusion::SideForce,
        );
        let nan = SensorReadings {
            gyro_p: f64::NAN,
            accel_y: f64::INFINITY,
            baro_height: f64::NAN,
            airspeed: f64::NAN,
            gps_north: f64::NAN,
            range: Some(f64::NAN),
            ahrs_psi: f64::NAN,
            ..SensorReadings::default()
        };
        for r in [SensorReadings::default(), nan, nan, SensorReadings::default()] {
            let f = ekf.estimate(&r, &Runway::ned(), 0.0);
            assert!(f.to_values().iter().all(|v| v.is_finite()), "{f:?}");
        }
    }

    /// The filter's cost per env step: N = 256 tasks stepped on one thread with the trim's
    /// action behind each sensor suite, in alternating rounds (run with `--ignored
    /// --nocapture`; the figures go to `docs/sensors.md`).
    #[test]
    #[ignore]
    fn step_cost() {
        use crate::task::action::{clip_action, controls_to_action};
        let n = 256;
        let steps = 200;
        let suites = [SensorSuite::Ideal, SensorSuite::Typical, SensorSuite::Ekf];
        for airframe in ["zagi", "x8"] {
            let mut totals = [0.0; 3];
            for round in 0..6 {
                for (k, &suite) in suites.iter().enumerate() {
                    let config = cell(airframe, Turbulence::Light, 4.0, suite);
                    let mut tasks: Vec<LandingTask> =
                        (0..n).map(|_| LandingTask::new(config.clone()).unwrap()).collect();
                    let mut obs = [0f32; OBSERVATION_SIZE];
                    for (i, t) in tasks.iter_mut().enumerate() {
                        t.reset(900_000 + i as u64, &mut obs).unwrap();
                    }
                    let action = clip_action(&controls_to_action(&tasks[0].trim().controls, &config.airframe));
                    let start = std::time::Instant::now();
                    for _ in 0..steps {
                        for (i, t) in tasks.iter_mut().enumerate() {
                            if t.step(&action, &mut obs).unwrap().terminated {
                                t.reset(900_000 + i as u64, &mut obs).unwrap();
                            }
                        }
                    }
                    if round > 0 {
                        totals[k] += start.elapsed().as_secs_f64() / (n * steps) as f64;
                    }
                }
            }
            let [ideal, typical, ekf] = totals.map(|t| 1e6 * t / 5.0);
            println!(
                "step cost {airframe}: ideal {ideal:.2} us, typical {typical:.2} us, ekf {ekf:.2} us; the EKF's sensing {:.2} us = {:.0} % of the EKF env step",
                ekf - ideal,
                100.0 * (ekf - ideal) / ekf
            );
        }
    }
}
