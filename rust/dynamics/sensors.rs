//! The raw sensors of a small UAV: rate gyros, accelerometers, barometric height, pitot
//! airspeed, GPS, a downward rangefinder and the attitude reference (AHRS) output
//! (Beard & McLain, *Small Unmanned Aircraft* (2012), ch. 7; the figures of mavsim's
//! `mavsim_python/parameters/sensor_parameters.py`, randybeard/mavsim_public). The
//! figures, their sources and the choices made here are also in `docs/sensors.md`.
//!
//! [`Sensors::read`] samples a [`Simulator<SixDof>`] once per control period: every sensor
//! is read at every call except the GPS and the rangefinder, which take a new sample at
//! their own rate and hold it in between. Units are SI, angles in radians, frames as in
//! the crate docs (NED inertial, forward-right-down body).
//!
//! # Models (one N(0, 1) draw ξ per channel and sample)
//!
//! ```text
//! gyro        y = ω_body + b_gyro + σ_gyro ξ              b_gyro ~ N(0, σ_b²) per episode and axis
//! accel       y = f_body + σ_acc ξ                        f = specific force, see below
//! baro        y = h + b_baro + σ_p ξ / (ρ g)              b_baro ~ N(0, σ_bb²) per episode
//! pitot       Δp = ½ ρ V_a² + σ_Δp ξ,   y = √(2 max(Δp, 0) / ρ)
//! GPS         y = (p_n, p_e, h) + ν,    ν⁺ = e^{−T/τ} ν + σ √(1 − e^{−2T/τ}) ξ   per fix
//!             y_v = v_ned + σ_v ξ                         per fix and NED axis
//! range       y = h / (cos φ cos θ) + σ_r ξ               None above the maximum range
//! AHRS        y = (φ, θ, ψ) + e,        e⁺ = e^{−T/τ_a} e + σ_a √(1 − e^{−2T/τ_a}) ξ
//! ```
//!
//! ρ and g are the airframe's. The Gauss–Markov errors ν (GPS) and e (AHRS) are first-order
//! processes advanced by their exact transition over the time T since their last sample (the
//! same exact discretization as the Dryden u channel of [`crate::dynamics::wind`]), so their
//! statistics do not depend on the sample rate; they start from their stationary
//! distribution N(0, σ²) at every reset, as do the biases, so an episode's whole sensor
//! history is fixed by its seed.
//!
//! The specific force (what an accelerometer measures: the non-gravitational force over the
//! mass, aerodynamic plus propulsive) is f_body = Rᵀ(a_ned − g_ned) with g_ned = (0, 0, g):
//! in level unaccelerated flight it reads (0, 0, −g) in body axes. The simulator does not
//! expose the controls it applied, and the aerodynamic force needs them, so `a_ned` is the
//! mean inertial acceleration since the previous read, (v_ned − v_ned,prev) / Δt over the
//! simulator's clock — what an IMU's delta-velocity output gives for the sample interval,
//! and what a band-limited accelerometer read once per control period reports. At the first
//! read after a reset (of the sensors or of the simulator) there is no previous velocity and
//! the aircraft is taken as unaccelerated (f = −Rᵀ g_ned); if the simulator has not stepped
//! since the last read the last value is held.
//!
//! # Figures ([`SensorConfig::typical`])
//!
//! | sensor | figure | source |
//! |---|---|---|
//! | gyro noise | σ = 0.13 °/s | book §7.1; mavsim `gyro_sigma` |
//! | gyro bias | σ_b = 0.5 °/s, drawn per episode | chosen (see below); mavsim draws U(±5 °/s) |
//! | accelerometer | σ = 0.0025 g (g = 9.81 m/s²) | book §7.2; mavsim `accel_sigma` |
//! | static pressure | σ = 10 Pa (0.80 m at ρ g = 12.44 Pa/m) | book §7.3; mavsim `abs_pres_sigma` |
//! | barometer bias | σ = 0.5 m, drawn per episode | chosen (see below) |
//! | differential pressure | σ = 2 Pa (0.12 m/s at 13 m/s) | book §7.3; mavsim `diff_pres_sigma` |
//! | GPS position | σ_n = σ_e = 0.21 m, σ_h = 0.40 m, k = 1/τ = 1/1100 s⁻¹ | book §7.5, Table 7.2 (taken here as the stationary σ, see below) |
//! | GPS velocity | σ = 0.05 m/s per NED axis | book §7.5 (σ_Vg) |
//! | GPS rate | 5 Hz | mavsim 2017 `ts_gps = 0.2` (the book has 1 Hz) |
//! | rangefinder | 10 m maximum, σ = 0.02 m, 50 Hz | LIDAR-Lite v3 class, chosen (see below) |
//! | AHRS | σ = 0.5° roll and pitch, 2° heading, τ = 30 s | chosen (see below) |
//!
//! **Gyro bias.** mavsim draws a turn-on bias uniform in ±5 °/s, the spread of an
//! uncalibrated consumer MEMS gyro. Autopilots (ArduPilot, PX4) measure and remove the gyro
//! offsets at boot with the aircraft at rest, so what flies is the residual: drift with
//! temperature and run-to-run instability after that calibration, a fraction of a degree per
//! second. 0.5 °/s 1-σ per axis, constant over an episode, is that residual.
//!
//! **Barometer bias.** The barometer is zeroed on the field before take-off; what is left at
//! the landing is the pressure and temperature drift over the flight and the static-port
//! error. 0.5 m 1-σ stands for a short flight (weather drift of ~1 hPa/h is ~8 m/h, so a
//! long flight would need more).
//!
//! **GPS position σ.** The book (and mavsim) write ν⁺ = e^{−kT} ν + η with η ~ N(0, σ²),
//! σ = 0.21 m, T = 1 s, started at 0: there 0.21 m is the innovation per fix, and the
//! stationary σ is 0.21 / √(1 − e^{−2kT}) ≈ 4.9 m horizontal (9.4 m vertical for 0.40 m),
//! a standalone receiver's slowly wandering error. Here σ is the stationary σ of the exact
//! discretization, so the typical figures describe a receiver with 0.21 m / 0.40 m 1-σ
//! error (DGPS or RTK-float class); set `gps_horizontal_sigma = 4.93` and
//! `gps_vertical_sigma = 9.39` for the book's standalone receiver. The time constant
//! 1/k = 1100 s means the error is nearly constant over one landing.
//!
//! **Rangefinder.** A downward laser rangefinder of the Garmin LIDAR-Lite v3 class (its
//! data sheet quotes ±2.5 cm typical accuracy and a 40 m range on a 70 % reflective
//! target, with about 50 Hz default repetition): σ = 0.02 m and 50 Hz (every control
//! period of the landing env); the maximum range is held to 10 m because grass and
//! tarmac reflect far less than the data sheet's target and because the reading is needed
//! only for the flare. It reads the slant range h / (cos φ cos θ) along the body z axis
//! over a flat ground plane, and nothing (None) when that is beyond the maximum range or
//! the axis does not point at the ground.
//!
//! **AHRS.** No small UAV measures its attitude directly: it comes from the onboard
//! estimator that fuses the gyros, accelerometers and magnetometer or GPS course. Its error
//! is modelled at the output, as a slowly varying first-order process per angle: σ = 0.5°
//! in roll and pitch and 2° in heading, the static accuracy quoted for MEMS AHRS units of
//! the VectorNav VN-100 class (heading from a magnetometer is the weakest), with τ = 30 s,
//! the order of the estimator's accelerometer/magnetometer correction time, so within a
//! landing the error drifts rather than jitters. The AHRS error is independent of the gyro
//! noise drawn here (a simplification: in a real estimator they are correlated).
//!
//! Not modelled: GPS latency, scale-factor and misalignment errors, magnetometer readings
//! (the AHRS heading stands for them), quantization.
//!
//! # Faults ([`SensorFaults`], the env's `sensor_faults`)
//!
//! ```text
//! GNSS outage      no fresh fix for start < t ≤ start + duration: the last fix is held, its age grows
//! range dropout    each range sample is None with probability p_d
//! range spike      each range sample reads U(0, range_max) with probability p_s (an early or
//!                  false return), in range or not
//! blocked pitot    for start ≤ t < start + duration: Δp = σ_Δp ξ (ram port blocked, drain
//!                  hole open: the pressure leaks to static and the airspeed reads about zero,
//!                  as the FAA Pilot's Handbook of Aeronautical Knowledge, FAA-H-8083-25,
//!                  ch. 8, describes for a clogged pitot tube with a clear drain hole)
//! ```
//! t is the simulator's clock. The faults draw from their own stream (the seed mixed with
//! [`FAULT_STREAM`]), so configuring none leaves every reading as it was.
//!
//! The noise has its own random stream (the seed mixed with [`STREAM`]), so switching
//! sensors on leaves the gusts' random numbers as they were. The draws follow a fixed order
//! per read (gyros, accelerometers, barometer, pitot, AHRS, then the GPS fix and the range
//! sample when due), so the same seed, configuration and read sequence give bit-identical
//! readings.

use nalgebra::{Matrix3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::dynamics::models::six_dof::SixDof;
use crate::dynamics::simulator::Simulator;
use crate::error::{Error, Result};
use crate::math::wrap_angle;
use crate::names::named_fields;

/// Mixed into the episode seed for the sensor noise stream (SplitMix64's second
/// multiplier; the rotational gusts use the golden-ratio constant).
pub const STREAM: u64 = 0x94D0_49BB_1331_11EB;

/// Mixed into the episode seed for the fault stream (SplitMix64's first multiplier).
pub const FAULT_STREAM: u64 = 0xBF58_476D_1CE4_E5B9;

/// Radians per degree.
const DEG: f64 = std::f64::consts::PI / 180.0;

/// Relative tolerance on a sample period: accumulated read periods (e.g. ten 0.02 s steps)
/// fall short of the period by round-off, and must still count as a full period.
const PERIOD_TOLERANCE: f64 = 1e-9;

/// Noise figures and rates of the sensor suite (SI units, radians).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SensorConfig {
    /// Rate-gyro white noise σ, rad/s, every read and axis.
    pub gyro_sigma: f64,
    /// Rate-gyro bias σ, rad/s: one constant N(0, σ²) draw per episode and axis.
    pub gyro_bias_sigma: f64,
    /// Accelerometer white noise σ, m/s², every read and axis.
    pub accel_sigma: f64,
    /// Static-pressure white noise σ, Pa (the barometric height's noise is σ / (ρ g)).
    pub static_pressure_sigma: f64,
    /// Barometric-height bias σ, m: one constant draw per episode.
    pub baro_bias_sigma: f64,
    /// Differential-pressure white noise σ, Pa (the airspeed's noise is ≈ σ / (ρ V_a)).
    pub diff_pressure_sigma: f64,
    /// Stationary σ of the GPS north and east position errors, m.
    pub gps_horizontal_sigma: f64,
    /// Stationary σ of the GPS height error, m.
    pub gps_vertical_sigma: f64,
    /// Time constant 1/k of the GPS position errors, s.
    pub gps_time_constant: f64,
    /// GPS velocity white noise σ, m/s, every fix and NED axis.
    pub gps_velocity_sigma: f64,
    /// GPS fix rate, Hz (readings held between fixes).
    pub gps_rate: f64,
    /// Rangefinder maximum slant range, m (None beyond it).
    pub range_max: f64,
    /// Rangefinder white noise σ, m, every sample.
    pub range_sigma: f64,
    /// Rangefinder sample rate, Hz (readings held between samples).
    pub range_rate: f64,
    /// Stationary σ of the AHRS roll and pitch errors, rad.
    pub ahrs_tilt_sigma: f64,
    /// Stationary σ of the AHRS heading error, rad.
    pub ahrs_heading_sigma: f64,
    /// Time constant of the AHRS errors, s.
    pub ahrs_time_constant: f64,
}

impl SensorConfig {
    /// The figures of the module docs (Beard & McLain ch. 7, mavsim, and the documented
    /// choices for the gyro and barometer biases, the rangefinder and the AHRS).
    pub fn typical() -> SensorConfig {
        SensorConfig {
            gyro_sigma: 0.13 * DEG,
            gyro_bias_sigma: 0.5 * DEG,
            accel_sigma: 0.0025 * 9.81,
            static_pressure_sigma: 10.0,
            baro_bias_sigma: 0.5,
            diff_pressure_sigma: 2.0,
            gps_horizontal_sigma: 0.21,
            gps_vertical_sigma: 0.40,
            gps_time_constant: 1100.0,
            gps_velocity_sigma: 0.05,
            gps_rate: 5.0,
            range_max: 10.0,
            range_sigma: 0.02,
            range_rate: 50.0,
            ahrs_tilt_sigma: 0.5 * DEG,
            ahrs_heading_sigma: 2.0 * DEG,
            ahrs_time_constant: 30.0,
        }
    }

    /// [`SensorConfig::typical`] with every noise and bias σ zero (the sample rates kept):
    /// the sensors read the truth, for checking an estimator's equations.
    pub fn noise_free() -> SensorConfig {
        SensorConfig {
            gyro_sigma: 0.0,
            gyro_bias_sigma: 0.0,
            accel_sigma: 0.0,
            static_pressure_sigma: 0.0,
            baro_bias_sigma: 0.0,
            diff_pressure_sigma: 0.0,
            gps_horizontal_sigma: 0.0,
            gps_vertical_sigma: 0.0,
            gps_velocity_sigma: 0.0,
            range_sigma: 0.0,
            ahrs_tilt_sigma: 0.0,
            ahrs_heading_sigma: 0.0,
            ..SensorConfig::typical()
        }
    }

    /// Checks every field: the σ finite and ≥ 0, rates, time constants and the maximum
    /// range finite and > 0. Errors name the field as `sensors.<field>`.
    pub fn validate(&self) -> Result<()> {
        let check = |fields: &[(&str, f64)], what: &str, holds: fn(f64) -> bool| {
            for &(name, value) in fields {
                if !(value.is_finite() && holds(value)) {
                    return Err(Error::invalid(
                        format!("sensors.{name}"),
                        format!("must be finite and {what}, got {value}"),
                    ));
                }
            }
            Ok(())
        };
        let non_negative = named_fields!(self;
            gyro_sigma, gyro_bias_sigma, accel_sigma, static_pressure_sigma, baro_bias_sigma,
            diff_pressure_sigma, gps_horizontal_sigma, gps_vertical_sigma, gps_velocity_sigma,
            range_sigma, ahrs_tilt_sigma, ahrs_heading_sigma);
        check(&non_negative, "non-negative", |v| v >= 0.0)?;
        let positive = named_fields!(self;
            gps_time_constant, gps_rate, range_max, range_rate, ahrs_time_constant);
        check(&positive, "positive", |v| v > 0.0)
    }
}

impl Default for SensorConfig {
    fn default() -> Self {
        SensorConfig::typical()
    }
}

/// Sensor faults (module docs); all zero: none.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct SensorFaults {
    /// Time the GNSS outage starts, s.
    pub gnss_outage_start: f64,
    /// GNSS outage duration, s (0: none).
    pub gnss_outage: f64,
    /// Probability that a range sample is a spike, U(0, range_max).
    pub range_spike_rate: f64,
    /// Probability that a range sample is missing.
    pub range_dropout_rate: f64,
    /// Time the pitot becomes blocked, s.
    pub pitot_block_start: f64,
    /// Blocked-pitot duration, s (0: none).
    pub pitot_block: f64,
}

impl SensorFaults {
    /// The field names, in [`SensorFaults::values`] order.
    pub const NAMES: [&'static str; 6] = [
        "gnss_outage_start",
        "gnss_outage",
        "range_spike_rate",
        "range_dropout_rate",
        "pitot_block_start",
        "pitot_block",
    ];

    /// The fields by name.
    pub fn values(&self) -> [(&'static str, f64); 6] {
        let v = [
            self.gnss_outage_start,
            self.gnss_outage,
            self.range_spike_rate,
            self.range_dropout_rate,
            self.pitot_block_start,
            self.pitot_block,
        ];
        [0, 1, 2, 3, 4, 5].map(|i| (Self::NAMES[i], v[i]))
    }

    /// Sets field `name`; an unknown one is an error naming `sensor_faults.<name>`.
    pub fn set(&mut self, name: &str, value: f64) -> Result<()> {
        let field = match name {
            "gnss_outage_start" => &mut self.gnss_outage_start,
            "gnss_outage" => &mut self.gnss_outage,
            "range_spike_rate" => &mut self.range_spike_rate,
            "range_dropout_rate" => &mut self.range_dropout_rate,
            "pitot_block_start" => &mut self.pitot_block_start,
            "pitot_block" => &mut self.pitot_block,
            _ => {
                return Err(Error::invalid(
                    format!("sensor_faults.{name}"),
                    format!("unknown field; expected {}", Self::NAMES.join(", ")),
                ))
            }
        };
        *field = value;
        Ok(())
    }

    /// Whether any fault is configured.
    pub fn any(&self) -> bool {
        self.gnss_outage > 0.0 || self.range_spike_rate > 0.0 || self.range_dropout_rate > 0.0 || self.pitot_block > 0.0
    }

    /// Checks every field: times finite and ≥ 0, probabilities in [0, 1]. Errors name the
    /// field as `sensor_faults.<field>`.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in self.values() {
            let ok = match name {
                "range_spike_rate" | "range_dropout_rate" => (0.0..=1.0).contains(&value),
                _ => value.is_finite() && value >= 0.0,
            };
            if !ok {
                let expected = if name.ends_with("rate") {
                    "a probability in [0, 1]"
                } else {
                    "finite and non-negative, s"
                };
                return Err(Error::invalid(
                    format!("sensor_faults.{name}"),
                    format!("must be {expected}, got {value}"),
                ));
            }
        }
        Ok(())
    }

    fn gnss_out(&self, t: f64) -> bool {
        self.gnss_outage > 0.0 && t > self.gnss_outage_start && t <= self.gnss_outage_start + self.gnss_outage
    }

    fn pitot_blocked(&self, t: f64) -> bool {
        self.pitot_block > 0.0 && t >= self.pitot_block_start && t < self.pitot_block_start + self.pitot_block
    }
}

/// One read of every sensor (SI units, radians; NED and body axes).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct SensorReadings {
    /// Gyro roll rate p, rad/s (body x).
    pub gyro_p: f64,
    /// Gyro pitch rate q, rad/s (body y).
    pub gyro_q: f64,
    /// Gyro yaw rate r, rad/s (body z).
    pub gyro_r: f64,
    /// Specific force along body x, m/s².
    pub accel_x: f64,
    /// Specific force along body y, m/s².
    pub accel_y: f64,
    /// Specific force along body z, m/s² (≈ −g in level flight).
    pub accel_z: f64,
    /// Barometric height above the field, m.
    pub baro_height: f64,
    /// Pitot airspeed, m/s (≥ 0).
    pub airspeed: f64,
    /// GPS north position, m (held between fixes).
    pub gps_north: f64,
    /// GPS east position, m (held between fixes).
    pub gps_east: f64,
    /// GPS height, m (held between fixes).
    pub gps_height: f64,
    /// GPS north velocity, m/s (held between fixes).
    pub gps_v_north: f64,
    /// GPS east velocity, m/s (held between fixes).
    pub gps_v_east: f64,
    /// GPS down velocity, m/s (held between fixes).
    pub gps_v_down: f64,
    /// Time since the held GPS fix was taken, s (0 at a fresh fix): a receiver time-stamps
    /// its fixes, so an estimator can propagate them.
    pub gps_age: f64,
    /// Rangefinder slant range along body z, m; None beyond the maximum range (held between
    /// samples).
    pub range: Option<f64>,
    /// AHRS roll φ, rad, in (−π, π].
    pub ahrs_phi: f64,
    /// AHRS pitch θ, rad, in [−π/2, π/2].
    pub ahrs_theta: f64,
    /// AHRS heading ψ from north, rad, in (−π, π].
    pub ahrs_psi: f64,
}

/// The schedule of a sensor sampled at its own rate and held between samples.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SampleClock {
    /// Sample period, s.
    period: f64,
    /// Time since the last scheduled sample instant, s; None before the first sample.
    phase: Option<f64>,
    /// Time since the last sample was taken, s.
    age: f64,
}

impl SampleClock {
    fn new(rate: f64) -> SampleClock {
        SampleClock {
            period: 1.0 / rate,
            phase: None,
            age: 0.0,
        }
    }

    /// Advances the clock by `dt` s; when a sample is due now, returns the time since the
    /// previous one (0 for the first). At most one sample a read; the schedule keeps its
    /// phase, so the mean rate is the configured one even when `dt` does not divide the
    /// period.
    fn tick(&mut self, dt: f64) -> Option<f64> {
        let Some(phase) = self.phase else {
            self.phase = Some(0.0);
            self.age = 0.0;
            return Some(0.0);
        };
        let phase = phase + dt;
        let elapsed = self.age + dt;
        if phase >= self.period * (1.0 - PERIOD_TOLERANCE) {
            let rest = (phase - self.period).max(0.0);
            self.phase = Some(if rest >= self.period { rest % self.period } else { rest });
            self.age = 0.0;
            Some(elapsed)
        } else {
            self.phase = Some(phase);
            self.age = elapsed;
            None
        }
    }
}

/// The held GPS fix.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct GpsFix {
    /// North, east, height, m.
    position: Vector3<f64>,
    /// NED velocity, m/s.
    velocity: Vector3<f64>,
}

/// What the accelerometer remembers of the previous read.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Motion {
    /// Simulator time, s.
    time: f64,
    /// NED velocity, m/s.
    velocity_ned: Vector3<f64>,
    /// True specific force, body axes, m/s².
    specific_force: Vector3<f64>,
}

/// The sensor suite of one aircraft: configuration, noise stream, biases and the state of
/// the Gauss–Markov errors and the held samples (see the module docs).
#[derive(Debug, Clone)]
pub struct Sensors {
    config: SensorConfig,
    rng: ChaCha8Rng,
    /// Gyro bias, rad/s, body axes.
    gyro_bias: Vector3<f64>,
    /// Barometric height bias, m.
    baro_bias: f64,
    /// GPS position error (north, east, height), m.
    gps_error: Vector3<f64>,
    /// AHRS error (φ, θ, ψ), rad.
    ahrs_error: Vector3<f64>,
    gps_clock: SampleClock,
    gps_fix: GpsFix,
    range_clock: SampleClock,
    range: Option<f64>,
    motion: Option<Motion>,
    faults: SensorFaults,
    fault_rng: ChaCha8Rng,
}

impl Sensors {
    /// A sensor suite with `config` (validated), its noise drawn from `seed`.
    pub fn new(config: SensorConfig, seed: u64) -> Result<Sensors> {
        config.validate()?;
        let mut sensors = Sensors {
            config,
            rng: ChaCha8Rng::seed_from_u64(seed ^ STREAM),
            gyro_bias: Vector3::zeros(),
            baro_bias: 0.0,
            gps_error: Vector3::zeros(),
            ahrs_error: Vector3::zeros(),
            gps_clock: SampleClock::new(config.gps_rate),
            gps_fix: GpsFix::default(),
            range_clock: SampleClock::new(config.range_rate),
            range: None,
            motion: None,
            faults: SensorFaults::default(),
            fault_rng: ChaCha8Rng::seed_from_u64(seed ^ FAULT_STREAM),
        };
        sensors.reset(seed);
        Ok(sensors)
    }

    /// The same suite with `faults` (validated).
    pub fn with_faults(mut self, faults: SensorFaults) -> Result<Sensors> {
        faults.validate()?;
        self.faults = faults;
        Ok(self)
    }

    /// The configured faults.
    pub fn faults(&self) -> &SensorFaults {
        &self.faults
    }

    /// Starts an episode: reseeds the noise stream from `seed`, draws new biases, starts
    /// the Gauss–Markov errors from their stationary distributions and forgets the held
    /// samples (the next read takes a GPS fix and a range sample).
    pub fn reset(&mut self, seed: u64) {
        let c = self.config;
        self.rng = ChaCha8Rng::seed_from_u64(seed ^ STREAM);
        self.fault_rng = ChaCha8Rng::seed_from_u64(seed ^ FAULT_STREAM);
        self.gyro_bias = c.gyro_bias_sigma * self.normal3();
        self.baro_bias = c.baro_bias_sigma * self.normal();
        let gps = self.normal3();
        self.gps_error = Vector3::new(
            c.gps_horizontal_sigma * gps.x,
            c.gps_horizontal_sigma * gps.y,
            c.gps_vertical_sigma * gps.z,
        );
        let ahrs = self.normal3();
        self.ahrs_error = Vector3::new(
            c.ahrs_tilt_sigma * ahrs.x,
            c.ahrs_tilt_sigma * ahrs.y,
            c.ahrs_heading_sigma * ahrs.z,
        );
        self.gps_clock = SampleClock::new(c.gps_rate);
        self.range_clock = SampleClock::new(c.range_rate);
        self.gps_fix = GpsFix::default();
        self.range = None;
        self.motion = None;
    }

    /// The configuration.
    pub fn config(&self) -> &SensorConfig {
        &self.config
    }

    /// Reads every sensor at the simulator's current state; `dt` is the time since the
    /// previous read, s (the control period), which drives the GPS and rangefinder
    /// schedules and the AHRS error process (a negative or non-finite `dt` counts as 0, so
    /// it cannot poison the held state).
    pub fn read(&mut self, sim: &Simulator<SixDof>, dt: f64) -> SensorReadings {
        let dt = if dt.is_finite() { dt.max(0.0) } else { 0.0 };
        let c = self.config;
        let x = sim.state();
        let af = &sim.model.airframe;
        let rotation = x.rotation();
        let velocity_ned = rotation * x.velocity_body();
        let h = x.altitude();

        let gyro = Vector3::new(x.p, x.q, x.r) + self.gyro_bias + c.gyro_sigma * self.normal3();
        let accel =
            self.specific_force(sim.time(), &rotation, &velocity_ned, af.gravity) + c.accel_sigma * self.normal3();
        let baro_height = h + self.baro_bias + c.static_pressure_sigma * self.normal() / (af.rho * af.gravity);
        let va = sim.model.air_data(x, sim.air()).va;
        let dynamic = if self.faults.pitot_blocked(sim.time()) {
            0.0
        } else {
            0.5 * af.rho * va * va
        };
        let diff_pressure = dynamic + c.diff_pressure_sigma * self.normal();
        let airspeed = (2.0 * diff_pressure.max(0.0) / af.rho).sqrt();

        let (phi, theta, psi) = x.euler();
        let ahrs_noise = self.normal3();
        let sigma = Vector3::new(c.ahrs_tilt_sigma, c.ahrs_tilt_sigma, c.ahrs_heading_sigma);
        for i in 0..3 {
            self.ahrs_error[i] = gauss_markov(self.ahrs_error[i], sigma[i], c.ahrs_time_constant, dt, ahrs_noise[i]);
        }

        let gps_due = self.gps_clock.tick(dt);
        let outage = self.faults.gnss_out(sim.time());
        if let (Some(elapsed), true) = (gps_due, outage) {
            // No fix: the held one ages on (the clock keeps its schedule).
            self.gps_clock.age = elapsed;
        }
        if let Some(elapsed) = gps_due.filter(|_| !outage) {
            let noise = self.normal3();
            let sigma = Vector3::new(c.gps_horizontal_sigma, c.gps_horizontal_sigma, c.gps_vertical_sigma);
            for i in 0..3 {
                self.gps_error[i] = gauss_markov(self.gps_error[i], sigma[i], c.gps_time_constant, elapsed, noise[i]);
            }
            let velocity_noise = c.gps_velocity_sigma * self.normal3();
            self.gps_fix = GpsFix {
                position: Vector3::new(x.pn, x.pe, h) + self.gps_error,
                velocity: velocity_ned + velocity_noise,
            };
        }

        if self.range_clock.tick(dt).is_some() {
            let noise = c.range_sigma * self.normal();
            // cos φ cos θ is R₃₃, the down component of the body z axis.
            let tilt = rotation[(2, 2)];
            let slant = h.max(0.0) / tilt;
            self.range = (tilt > 0.0 && slant <= c.range_max).then(|| (slant + noise).max(0.0));
            if self.faults.range_dropout_rate > 0.0 || self.faults.range_spike_rate > 0.0 {
                let (dropout, spike, level) = (
                    self.fault_rng.random::<f64>(),
                    self.fault_rng.random::<f64>(),
                    self.fault_rng.random::<f64>(),
                );
                if dropout < self.faults.range_dropout_rate {
                    self.range = None;
                } else if spike < self.faults.range_spike_rate {
                    self.range = Some(level * c.range_max);
                }
            }
        }

        SensorReadings {
            gyro_p: gyro.x,
            gyro_q: gyro.y,
            gyro_r: gyro.z,
            accel_x: accel.x,
            accel_y: accel.y,
            accel_z: accel.z,
            baro_height,
            airspeed,
            gps_north: self.gps_fix.position.x,
            gps_east: self.gps_fix.position.y,
            gps_height: self.gps_fix.position.z,
            gps_v_north: self.gps_fix.velocity.x,
            gps_v_east: self.gps_fix.velocity.y,
            gps_v_down: self.gps_fix.velocity.z,
            gps_age: self.gps_clock.age,
            range: self.range,
            ahrs_phi: wrap_angle(phi + self.ahrs_error.x),
            ahrs_theta: (theta + self.ahrs_error.y).clamp(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2),
            ahrs_psi: wrap_angle(psi + self.ahrs_error.z),
        }
    }

    /// The true specific force in body axes, m/s², from the mean acceleration since the
    /// previous read (see the module docs).
    fn specific_force(
        &mut self,
        time: f64,
        rotation: &Matrix3<f64>,
        velocity_ned: &Vector3<f64>,
        gravity: f64,
    ) -> Vector3<f64> {
        let gravity_ned = Vector3::new(0.0, 0.0, gravity);
        let force = match self.motion {
            Some(m) if time > m.time => {
                rotation.tr_mul(&((velocity_ned - m.velocity_ned) / (time - m.time) - gravity_ned))
            }
            Some(m) if time == m.time => m.specific_force,
            // First read, or the simulator was reset: unaccelerated flight.
            _ => -rotation.tr_mul(&gravity_ned),
        };
        self.motion = Some(Motion {
            time,
            velocity_ned: *velocity_ned,
            specific_force: force,
        });
        force
    }

    fn normal(&mut self) -> f64 {
        self.rng.sample(StandardNormal)
    }

    fn normal3(&mut self) -> Vector3<f64> {
        let (a, b, c) = (self.normal(), self.normal(), self.normal());
        Vector3::new(a, b, c)
    }
}

/// One exact step of a first-order Gauss–Markov process of stationary σ `sigma` and time
/// constant `tau` over `t` s with the N(0, 1) draw `xi`: x⁺ = e^{−t/τ} x + σ √(1 − e^{−2t/τ}) ξ.
#[inline]
fn gauss_markov(x: f64, sigma: f64, tau: f64, t: f64, xi: f64) -> f64 {
    let decay = (-t / tau).exp();
    // −expm1 keeps 1 − e^{−2t/τ} accurate when t ≪ τ (the GPS: 0.2 s against 1100 s).
    decay * x + sigma * (-(-2.0 * t / tau).exp_m1()).max(0.0).sqrt() * xi
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::models::six_dof::{quaternion_from_euler, Controls, State};
    use crate::dynamics::params::Airframe;
    use crate::dynamics::wind::Wind;
    use approx::assert_relative_eq;

    const DT: f64 = 0.02;

    /// A simulator held at a 13 m/s state, banked and pitched, at height `h`.
    fn sim_at(h: f64) -> Simulator<SixDof> {
        let [e0, e1, e2, e3] = quaternion_from_euler(0.1, 0.05, 0.3);
        let x = State {
            pn: 5.0,
            pe: -3.0,
            pd: -h,
            u: 13.0,
            v: 0.2,
            w: 0.6,
            e0,
            e1,
            e2,
            e3,
            p: 0.01,
            q: -0.02,
            r: 0.03,
        };
        Simulator::new(SixDof::new(Airframe::zagi()), x, Wind::calm(), 0.01, 0).unwrap()
    }

    fn std_dev(xs: &[f64]) -> f64 {
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    }

    fn mean(xs: &[f64]) -> f64 {
        xs.iter().sum::<f64>() / xs.len() as f64
    }

    fn lag1(xs: &[f64]) -> f64 {
        let m = mean(xs);
        let num: f64 = xs.windows(2).map(|w| (w[0] - m) * (w[1] - m)).sum();
        let den: f64 = xs.iter().map(|x| (x - m).powi(2)).sum();
        num / den
    }

    #[test]
    fn white_noise_channels_have_the_configured_sigma() {
        let sim = sim_at(30.0);
        let c = SensorConfig::typical();
        let mut s = Sensors::new(c, 7).unwrap();
        let x = *sim.state();
        let af = &sim.model.airframe;
        let va = sim.model.air_data(&x, sim.air()).va;
        let (mut p, mut ax, mut baro, mut airspeed) = (vec![], vec![], vec![], vec![]);
        for _ in 0..20_000 {
            let r = s.read(&sim, DT);
            p.push(r.gyro_p - x.p);
            ax.push(r.accel_x);
            baro.push(r.baro_height - x.altitude());
            airspeed.push(r.airspeed);
        }
        assert_relative_eq!(std_dev(&p), c.gyro_sigma, max_relative = 0.05);
        assert_relative_eq!(std_dev(&ax), c.accel_sigma, max_relative = 0.05);
        assert_relative_eq!(
            std_dev(&baro),
            c.static_pressure_sigma / (af.rho * af.gravity),
            max_relative = 0.05
        );
        // σ_V ≈ σ_Δp / (ρ V): 0.12 m/s at 13 m/s.
        assert_relative_eq!(
            std_dev(&airspeed),
            c.diff_pressure_sigma / (af.rho * va),
            max_relative = 0.05
        );
        assert_relative_eq!(mean(&airspeed), va, epsilon = 0.01);
        // The simulator does not step: the accelerometer holds the unaccelerated −Rᵀ g.
        let f = -x.rotation().tr_mul(&Vector3::new(0.0, 0.0, af.gravity));
        assert_relative_eq!(mean(&ax), f.x, epsilon = 1e-3);
    }

    #[test]
    fn biases_are_constant_in_an_episode_and_drawn_per_seed() {
        let sim = sim_at(30.0);
        let c = SensorConfig::typical();
        let x = *sim.state();
        let mut s = Sensors::new(c, 0).unwrap();
        let (mut gyro, mut baro) = (vec![], vec![]);
        for seed in 0..2000 {
            s.reset(seed);
            let reads: Vec<SensorReadings> = (0..40).map(|_| s.read(&sim, DT)).collect();
            let half = |f: &dyn Fn(&SensorReadings) -> f64, range: std::ops::Range<usize>| {
                mean(&reads[range].iter().map(f).collect::<Vec<_>>())
            };
            // The same bias in both halves of the episode, to within the averaged noise.
            let q = |r: &SensorReadings| r.gyro_q - x.q;
            assert!((half(&q, 0..20) - half(&q, 20..40)).abs() < 6.0 * c.gyro_sigma / 10f64.sqrt());
            gyro.push(half(&q, 0..40));
            baro.push(half(&|r: &SensorReadings| r.baro_height - x.altitude(), 0..40));
        }
        // The 40-read mean carries σ²/40 of noise on top of the bias variance.
        let gyro_expected = (c.gyro_bias_sigma.powi(2) + c.gyro_sigma.powi(2) / 40.0).sqrt();
        assert_relative_eq!(std_dev(&gyro), gyro_expected, max_relative = 0.10);
        let noise_h = c.static_pressure_sigma / (sim.model.airframe.rho * sim.model.airframe.gravity);
        let baro_expected = (c.baro_bias_sigma.powi(2) + noise_h.powi(2) / 40.0).sqrt();
        assert_relative_eq!(std_dev(&baro), baro_expected, max_relative = 0.10);
    }

    #[test]
    fn gps_errors_are_gauss_markov_with_the_configured_statistics() {
        let sim = sim_at(30.0);
        let x = *sim.state();
        // Stationary σ across episodes with the typical figures (first fix of each seed).
        let c = SensorConfig::typical();
        let mut s = Sensors::new(c, 0).unwrap();
        let (mut north, mut height, mut step) = (vec![], vec![], vec![]);
        for seed in 0..4000 {
            s.reset(seed);
            let first = s.read(&sim, DT);
            north.push(first.gps_north - x.pn);
            height.push(first.gps_height - x.altitude());
            let next = (0..10).map(|_| s.read(&sim, DT)).last().unwrap();
            step.push(next.gps_north - first.gps_north);
        }
        assert_relative_eq!(std_dev(&north), c.gps_horizontal_sigma, max_relative = 0.05);
        assert_relative_eq!(std_dev(&height), c.gps_vertical_sigma, max_relative = 0.05);
        // One 0.2 s fix later: Var(ν⁺ − ν) = 2σ²(1 − e^{−kT}).
        let rho = (-0.2f64 / c.gps_time_constant).exp();
        assert_relative_eq!(
            std_dev(&step),
            c.gps_horizontal_sigma * (2.0 * (1.0 - rho)).sqrt(),
            max_relative = 0.05
        );

        // Lag-1 autocorrelation e^{−kT} over one long episode, with a short time constant so
        // that it is measurable.
        let fast = SensorConfig {
            gps_time_constant: 2.0,
            ..c
        };
        let mut s = Sensors::new(fast, 3).unwrap();
        let (mut fixes, mut velocity) = (vec![], vec![]);
        for i in 0..500_000 {
            let r = s.read(&sim, DT);
            if i % 10 == 0 {
                fixes.push(r.gps_east - x.pe);
                velocity.push(r.gps_v_down - (x.rotation() * x.velocity_body()).z);
            }
        }
        let rho = (-0.2f64 / 2.0).exp();
        assert!((lag1(&fixes) - rho).abs() < 0.01, "{} vs {rho}", lag1(&fixes));
        assert_relative_eq!(std_dev(&fixes), fast.gps_horizontal_sigma, max_relative = 0.05);
        assert_relative_eq!(std_dev(&velocity), fast.gps_velocity_sigma, max_relative = 0.05);
        assert!(lag1(&velocity).abs() < 0.02);
    }

    #[test]
    fn gps_and_rangefinder_hold_between_samples() {
        let sim = sim_at(5.0);
        let c = SensorConfig::typical();
        let mut s = Sensors::new(c, 1).unwrap();
        let reads: Vec<SensorReadings> = (0..200).map(|_| s.read(&sim, DT)).collect();
        // 5 Hz at 50 Hz reads: a new fix every 10th read, its age counting up in between.
        let changes: Vec<usize> = (1..reads.len())
            .filter(|&i| reads[i].gps_north != reads[i - 1].gps_north)
            .collect();
        assert_eq!(changes, (1..20).map(|k| 10 * k).collect::<Vec<_>>());
        for (i, r) in reads.iter().enumerate() {
            assert_relative_eq!(r.gps_age, (i % 10) as f64 * DT, epsilon = 1e-9);
        }
        // The rangefinder at 50 Hz: a new value every read; at 25 Hz every other one.
        assert!(reads.windows(2).all(|w| w[0].range != w[1].range));
        let mut s = Sensors::new(SensorConfig { range_rate: 25.0, ..c }, 1).unwrap();
        let ranges: Vec<Option<f64>> = (0..20).map(|_| s.read(&sim, DT).range).collect();
        for k in 0..10 {
            assert_eq!(ranges[2 * k], ranges[2 * k + 1]);
            assert!(k == 0 || ranges[2 * k] != ranges[2 * k - 1]);
        }
    }

    #[test]
    fn the_rangefinder_reads_the_slant_range_below_its_maximum() {
        let c = SensorConfig::typical();
        let sim = sim_at(5.0);
        let tilt = sim.state().rotation()[(2, 2)];
        let (phi, theta, _) = sim.state().euler();
        assert_relative_eq!(tilt, phi.cos() * theta.cos(), epsilon = 1e-12);
        let mut s = Sensors::new(c, 2).unwrap();
        let ranges: Vec<f64> = (0..5000).map(|_| s.read(&sim, DT).range.unwrap()).collect();
        assert_relative_eq!(mean(&ranges), 5.0 / tilt, epsilon = 2e-3);
        assert_relative_eq!(std_dev(&ranges), c.range_sigma, max_relative = 0.05);
        // Just below and above the maximum slant range, and far above it.
        for (h, valid) in [(9.9 * tilt, true), (10.1 * tilt, false), (100.0, false)] {
            let sim = sim_at(h);
            let mut s = Sensors::new(c, 2).unwrap();
            assert_eq!(s.read(&sim, DT).range.is_some(), valid, "h = {h}");
        }
    }

    #[test]
    fn ahrs_errors_have_the_configured_sigma_and_correlation() {
        let sim = sim_at(30.0);
        let (phi, _, psi) = sim.state().euler();
        let c = SensorConfig {
            ahrs_time_constant: 0.5,
            ..SensorConfig::typical()
        };
        let mut s = Sensors::new(c, 4).unwrap();
        let (mut roll, mut heading) = (vec![], vec![]);
        for _ in 0..200_000 {
            let r = s.read(&sim, DT);
            roll.push(r.ahrs_phi - phi);
            heading.push(wrap_angle(r.ahrs_psi - psi));
        }
        assert_relative_eq!(std_dev(&roll), c.ahrs_tilt_sigma, max_relative = 0.05);
        assert_relative_eq!(std_dev(&heading), c.ahrs_heading_sigma, max_relative = 0.05);
        let rho = (-DT / 0.5).exp();
        assert!((lag1(&roll) - rho).abs() < 0.005, "{}", lag1(&roll));
    }

    #[test]
    fn the_accelerometer_measures_the_aerodynamic_and_propulsive_force() {
        // Known controls: the specific force is (F − m g_body)/m of the model's wrench, and
        // the read gives its mean over the step, R_endᵀ (R₀ f₀ + R₁ f₁)/2 to O(dt²).
        let mut sim = sim_at(50.0);
        let noiseless = SensorConfig {
            accel_sigma: 0.0,
            ..SensorConfig::typical()
        };
        let mut s = Sensors::new(noiseless, 0).unwrap();
        let u = Controls {
            delta_e: -0.2,
            delta_a: 0.05,
            delta_t: 0.8,
        };
        let specific_force = |sim: &Simulator<SixDof>, x: &State| {
            let af = &sim.model.airframe;
            let rates = Vector3::new(x.p, x.q, x.r);
            let wrench = sim
                .model
                .wrench(&x.rotation(), &x.velocity_body(), &rates, &u, sim.air());
            let gravity = x.rotation().tr_mul(&Vector3::new(0.0, 0.0, af.mass * af.gravity));
            (wrench.force - gravity) / af.mass
        };
        s.read(&sim, sim.dt());
        for _ in 0..100 {
            let before = *sim.state();
            sim.step(&u).unwrap();
            let after = *sim.state();
            let r = s.read(&sim, sim.dt());
            let (f0, f1) = (specific_force(&sim, &before), specific_force(&sim, &after));
            let expected = after
                .rotation()
                .tr_mul(&(0.5 * (before.rotation() * f0 + after.rotation() * f1)));
            let measured = Vector3::new(r.accel_x, r.accel_y, r.accel_z);
            assert!((measured - expected).norm() < 2e-3, "{measured} vs {expected}");
            assert!(f1.z < -1.0, "lift points up, along body −z: {f1}");
        }
    }

    #[test]
    fn same_seed_same_readings() {
        let mut sim = sim_at(8.0);
        let u = Controls {
            delta_e: -0.2,
            delta_a: 0.0,
            delta_t: 0.7,
        };
        let run = |sim: &mut Simulator<SixDof>, seed: u64| {
            let start = *sim.state();
            sim.reset(start, None).unwrap();
            let mut s = Sensors::new(SensorConfig::typical(), seed).unwrap();
            let mut bits = Vec::new();
            for _ in 0..100 {
                sim.step(&u).unwrap();
                sim.step(&u).unwrap();
                let r = s.read(sim, DT);
                bits.extend(
                    [r.gyro_p, r.accel_z, r.baro_height, r.airspeed, r.gps_north, r.ahrs_psi].map(f64::to_bits),
                );
                bits.push(r.range.map_or(0, f64::to_bits));
            }
            sim.reset(start, None).unwrap();
            bits
        };
        let a = run(&mut sim, 11);
        assert_eq!(a, run(&mut sim, 11));
        assert_ne!(a, run(&mut sim, 12));
        // reset(seed) restarts the same episode.
        let mut s = Sensors::new(SensorConfig::typical(), 11).unwrap();
        let first: Vec<SensorReadings> = (0..30).map(|_| s.read(&sim, DT)).collect();
        s.reset(11);
        let again: Vec<SensorReadings> = (0..30).map(|_| s.read(&sim, DT)).collect();
        assert_eq!(first, again);
    }

    #[test]
    fn a_bad_config_is_rejected_with_the_field_named() {
        let field = |c: SensorConfig| match Sensors::new(c, 0).unwrap_err() {
            Error::InvalidInput { field, .. } => field,
            other => panic!("{other}"),
        };
        let t = SensorConfig::typical();
        assert_eq!(field(SensorConfig { gyro_sigma: -1.0, ..t }), "sensors.gyro_sigma");
        assert_eq!(
            field(SensorConfig {
                diff_pressure_sigma: f64::NAN,
                ..t
            }),
            "sensors.diff_pressure_sigma"
        );
        assert_eq!(field(SensorConfig { gps_rate: 0.0, ..t }), "sensors.gps_rate");
        assert_eq!(
            field(SensorConfig {
                gps_time_constant: f64::INFINITY,
                ..t
            }),
            "sensors.gps_time_constant"
        );
        assert_eq!(field(SensorConfig { range_max: -2.0, ..t }), "sensors.range_max");
        assert_eq!(
            field(SensorConfig {
                ahrs_heading_sigma: f64::NEG_INFINITY,
                ..t
            }),
            "sensors.ahrs_heading_sigma"
        );
        assert!(t.validate().is_ok());
    }

    /// Faults configured as none leave every reading as it was; each fault does what the
    /// module docs say, and the readings stay finite.
    #[test]
    fn faults_act_as_described_and_none_changes_nothing() {
        let c = SensorConfig::typical();
        let controls = crate::dynamics::models::six_dof::Controls::default();
        let run = |faults: SensorFaults| {
            let mut sim = sim_at(5.0);
            let mut s = Sensors::new(c, 3).unwrap().with_faults(faults).unwrap();
            (0..150)
                .map(|_| {
                    for _ in 0..2 {
                        let _ = sim.step(&controls);
                    }
                    (sim.time(), s.read(&sim, DT))
                })
                .collect::<Vec<_>>()
        };
        let clean = run(SensorFaults::default());
        let zero_windows = SensorFaults {
            gnss_outage_start: 1.0,
            pitot_block_start: 1.0,
            ..SensorFaults::default()
        };
        assert_eq!(run(zero_windows), clean);
        let outage = run(SensorFaults {
            gnss_outage_start: 1.0,
            gnss_outage: 1.0,
            ..SensorFaults::default()
        });
        for ((t, r), (_, c)) in outage.iter().zip(&clean) {
            if *t > 1.2 && *t <= 2.0 {
                assert!(
                    r.gps_age > t - 1.0 - 1e-9 && r.gps_north == outage[49].1.gps_north,
                    "t {t}: {r:?}"
                );
            } else if *t <= 1.0 {
                assert_eq!(r, c);
            }
        }
        assert!(outage.last().unwrap().1.gps_age < 0.2, "fixes resume");
        let blocked = run(SensorFaults {
            pitot_block_start: 0.5,
            pitot_block: 10.0,
            ..SensorFaults::default()
        });
        assert!(blocked.iter().filter(|(t, _)| *t >= 0.5).all(|(_, r)| r.airspeed < 3.0));
        assert!(blocked.iter().filter(|(t, _)| *t < 0.5).all(|(_, r)| r.airspeed > 10.0));
        let range = run(SensorFaults {
            range_spike_rate: 0.3,
            range_dropout_rate: 0.3,
            ..SensorFaults::default()
        });
        let missing = range.iter().filter(|(_, r)| r.range.is_none()).count();
        let spikes = range
            .iter()
            .zip(&clean)
            .filter(|((_, r), (_, c))| r.range.is_some() && r.range != c.range)
            .count();
        // 150 samples: 30 % missing (45 ± 6), 30 % of the rest spiked (31 ± 5).
        assert!(
            (25..65).contains(&missing) && (15..50).contains(&spikes),
            "{missing} {spikes}"
        );
        assert!(range
            .iter()
            .all(|(_, r)| r.range.is_none_or(|x| (0.0..=c.range_max).contains(&x))));
    }

    #[test]
    fn bad_faults_name_the_field() {
        for (name, value) in [
            ("gnss_outage", -1.0),
            ("range_spike_rate", 1.1),
            ("pitot_block_start", f64::NAN),
        ] {
            let mut f = SensorFaults::default();
            f.set(name, value).unwrap();
            let err = Sensors::new(SensorConfig::typical(), 0)
                .unwrap()
                .with_faults(f)
                .unwrap_err();
            assert!(
                matches!(err, Error::InvalidInput { ref field, .. } if field == &format!("sensor_faults.{name}")),
                "{err:?}"
            );
        }
        assert!(SensorFaults::default().set("gps", 1.0).is_err());
    }
}
