//! The observation: one normalized vector that holds what an autopilot needs.
//!
//! [`OBSERVATION_FIELDS`]: each field is (quantity − offset)/scale as `f32`, clipped to
//! its [low, high]. It carries every [`Flight`] quantity except the time, so
//! [`decode_observation`] rebuilds the autopilot's input from it, plus the glide-path
//! height error and the last (clipped) action. The quantities themselves, in physical
//! units, are the named fields of [`Observed`].

use crate::control::Flight;
use crate::error::{Error, Result};
use crate::task::action::ACTION_SIZE;
use crate::task::config::GlidePath;

/// One observation component: value = (quantity − offset) / scale, clipped to [low, high].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObservationField {
    /// Field name.
    pub name: &'static str,
    /// Subtracted before scaling (SI units).
    pub offset: f64,
    /// Divisor (SI units).
    pub scale: f64,
    /// Lower bound of the normalized value.
    pub low: f32,
    /// Upper bound of the normalized value.
    pub high: f32,
    /// What the quantity is, with its unit.
    pub description: &'static str,
}

const fn field(name: &'static str, offset: f64, scale: f64, bound: f32, description: &'static str) -> ObservationField {
    ObservationField {
        name,
        offset,
        scale,
        low: -bound,
        high: bound,
        description,
    }
}

/// Length of the observation vector.
pub const OBSERVATION_SIZE: usize = 23;

/// The observation layout, in order (see the module docs).
pub const OBSERVATION_FIELDS: [ObservationField; OBSERVATION_SIZE] = [
    field(
        "x",
        0.0,
        100.0,
        10.0,
        "along-track position from the aim point, m (negative before it)",
    ),
    field(
        "cross_track_error",
        0.0,
        10.0,
        10.0,
        "cross-track position y from the centreline, m (positive right)",
    ),
    field("h", 0.0, 10.0, 10.0, "height above the ground plane, m"),
    field(
        "height_error",
        0.0,
        5.0,
        10.0,
        "height above the glide path h - h_gs(x), m",
    ),
    field("vx", 12.0, 5.0, 10.0, "ground velocity along the runway, m/s"),
    field(
        "vy",
        0.0,
        5.0,
        10.0,
        "ground velocity across the runway (to the right), m/s",
    ),
    field("h_dot", 0.0, 2.0, 10.0, "vertical speed, m/s (positive climbing)"),
    field("ground_speed", 12.0, 5.0, 10.0, "horizontal ground speed, m/s"),
    field(
        "sin_course",
        0.0,
        1.0,
        1.0,
        "sine of the course from the runway heading",
    ),
    field(
        "cos_course",
        0.0,
        1.0,
        1.0,
        "cosine of the course from the runway heading",
    ),
    field("va", 12.0, 5.0, 10.0, "airspeed, m/s"),
    field("alpha", 0.0, 0.2, 10.0, "angle of attack, rad"),
    field("beta", 0.0, 0.2, 10.0, "sideslip, rad"),
    field("phi", 0.0, 1.0, 4.0, "roll, rad, in (-pi, pi]"),
    field("theta", 0.0, 1.0, 4.0, "pitch, rad, in [-pi/2, pi/2]"),
    field("sin_psi", 0.0, 1.0, 1.0, "sine of the heading from the runway heading"),
    field(
        "cos_psi",
        0.0,
        1.0,
        1.0,
        "cosine of the heading from the runway heading",
    ),
    field("p", 0.0, 1.0, 10.0, "body roll rate, rad/s"),
    field("q", 0.0, 1.0, 10.0, "body pitch rate, rad/s"),
    field("r", 0.0, 1.0, 10.0, "body yaw rate, rad/s"),
    field(
        "last_delta_e",
        0.0,
        1.0,
        1.0,
        "previous action's normalized elevator (clipped)",
    ),
    field(
        "last_delta_a",
        0.0,
        1.0,
        1.0,
        "previous action's normalized aileron (clipped)",
    ),
    field(
        "last_delta_t",
        0.0,
        1.0,
        1.0,
        "previous action's normalized throttle (clipped)",
    ),
];

/// Lower bounds of the observation space.
pub fn observation_low() -> [f32; OBSERVATION_SIZE] {
    OBSERVATION_FIELDS.map(|f| f.low)
}

/// Upper bounds of the observation space.
pub fn observation_high() -> [f32; OBSERVATION_SIZE] {
    OBSERVATION_FIELDS.map(|f| f.high)
}

/// The observed quantities in physical units (SI, radians), one named field per entry of
/// [`OBSERVATION_FIELDS`], in that order.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[allow(missing_docs)] // each field is documented by its OBSERVATION_FIELDS entry
pub struct Observed {
    pub x: f64,
    pub cross_track_error: f64,
    pub h: f64,
    pub height_error: f64,
    pub vx: f64,
    pub vy: f64,
    pub h_dot: f64,
    pub ground_speed: f64,
    pub sin_course: f64,
    pub cos_course: f64,
    pub va: f64,
    pub alpha: f64,
    pub beta: f64,
    pub phi: f64,
    pub theta: f64,
    pub sin_psi: f64,
    pub cos_psi: f64,
    pub p: f64,
    pub q: f64,
    pub r: f64,
    pub last_delta_e: f64,
    pub last_delta_a: f64,
    pub last_delta_t: f64,
}

impl Observed {
    /// What a flight and the previous clipped action show.
    pub fn of(f: &Flight, last_action: &[f64; ACTION_SIZE], glide: &GlidePath) -> Observed {
        let (sin_course, cos_course) = f.course.sin_cos();
        let (sin_psi, cos_psi) = f.psi.sin_cos();
        Observed {
            x: f.x,
            cross_track_error: f.y,
            h: f.h,
            height_error: f.h - glide.height(f.x),
            vx: f.vx,
            vy: f.vy,
            h_dot: f.h_dot,
            ground_speed: f.ground_speed,
            sin_course,
            cos_course,
            va: f.va,
            alpha: f.alpha,
            beta: f.beta,
            phi: f.phi,
            theta: f.theta,
            sin_psi,
            cos_psi,
            p: f.p,
            q: f.q,
            r: f.r,
            last_delta_e: last_action[0],
            last_delta_a: last_action[1],
            last_delta_t: last_action[2],
        }
    }

    /// The measured flight these quantities carry, at `time` (which is not observed).
    pub fn flight(&self, time: f64) -> Flight {
        Flight {
            time,
            x: self.x,
            y: self.cross_track_error,
            h: self.h,
            vx: self.vx,
            vy: self.vy,
            h_dot: self.h_dot,
            ground_speed: self.ground_speed,
            course: self.sin_course.atan2(self.cos_course),
            va: self.va,
            alpha: self.alpha,
            beta: self.beta,
            phi: self.phi,
            theta: self.theta,
            psi: self.sin_psi.atan2(self.cos_psi),
            p: self.p,
            q: self.q,
            r: self.r,
        }
    }

    /// The quantities in [`OBSERVATION_FIELDS`] order.
    pub fn values(&self) -> [f64; OBSERVATION_SIZE] {
        [
            self.x,
            self.cross_track_error,
            self.h,
            self.height_error,
            self.vx,
            self.vy,
            self.h_dot,
            self.ground_speed,
            self.sin_course,
            self.cos_course,
            self.va,
            self.alpha,
            self.beta,
            self.phi,
            self.theta,
            self.sin_psi,
            self.cos_psi,
            self.p,
            self.q,
            self.r,
            self.last_delta_e,
            self.last_delta_a,
            self.last_delta_t,
        ]
    }

    /// The quantities from values in [`OBSERVATION_FIELDS`] order.
    pub fn from_values(v: [f64; OBSERVATION_SIZE]) -> Observed {
        Observed {
            x: v[0],
            cross_track_error: v[1],
            h: v[2],
            height_error: v[3],
            vx: v[4],
            vy: v[5],
            h_dot: v[6],
            ground_speed: v[7],
            sin_course: v[8],
            cos_course: v[9],
            va: v[10],
            alpha: v[11],
            beta: v[12],
            phi: v[13],
            theta: v[14],
            sin_psi: v[15],
            cos_psi: v[16],
            p: v[17],
            q: v[18],
            r: v[19],
            last_delta_e: v[20],
            last_delta_a: v[21],
            last_delta_t: v[22],
        }
    }

    /// Writes the normalized, clipped observation into `out` (NaN becomes 0).
    pub fn encode(&self, out: &mut [f32]) {
        for ((o, v), f) in out.iter_mut().zip(self.values()).zip(&OBSERVATION_FIELDS) {
            let n = ((v - f.offset) / f.scale) as f32;
            *o = if n.is_nan() { 0.0 } else { n.clamp(f.low, f.high) };
        }
    }

    /// The quantities of a normalized observation (the inverse of [`Observed::encode`] up to
    /// `f32` rounding and clipping). Fails when `observation` has the wrong length or a
    /// non-finite value (naming it: `observation.<field>`); an encoded observation never has
    /// one.
    pub fn decode(observation: &[f32]) -> Result<Observed> {
        check_observation_buffer(observation)?;
        let mut v = [0.0; OBSERVATION_SIZE];
        for ((x, o), f) in v.iter_mut().zip(observation).zip(&OBSERVATION_FIELDS) {
            if !o.is_finite() {
                return Err(Error::invalid(
                    format!("observation.{}", f.name),
                    format!("must be finite, got {o}"),
                ));
            }
            *x = f64::from(*o) * f.scale + f.offset;
        }
        Ok(Observed::from_values(v))
    }
}

/// Writes the observation of `flight` (with the previous clipped action) into `out`.
pub fn encode_observation(flight: &Flight, last_action: &[f64; ACTION_SIZE], glide: &GlidePath, out: &mut [f32]) {
    Observed::of(flight, last_action, glide).encode(out);
}

/// Rebuilds the measured [`Flight`] from an observation (the inverse of
/// [`encode_observation`] up to `f32` rounding and clipping); `time` is not observed and is
/// taken from the caller. Fails when `observation` has the wrong length.
pub fn decode_observation(observation: &[f32], time: f64) -> Result<Flight> {
    Ok(Observed::decode(observation)?.flight(time))
}

/// Checks the length of an observation buffer.
pub fn check_observation_buffer(obs: &[f32]) -> Result<()> {
    if obs.len() == OBSERVATION_SIZE {
        Ok(())
    } else {
        Err(Error::invalid(
            "observation",
            format!("expected {OBSERVATION_SIZE} values, got {}", obs.len()),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn named_quantities_follow_the_field_table() {
        let names: Vec<&str> = OBSERVATION_FIELDS.iter().map(|f| f.name).collect();
        let probe = Observed::from_values(std::array::from_fn(|i| i as f64));
        assert_eq!(
            probe.values().to_vec(),
            (0..OBSERVATION_SIZE).map(|i| i as f64).collect::<Vec<_>>()
        );
        // Each named field sits at the index of its table entry.
        let at = |name: &str| names.iter().position(|n| *n == name).unwrap() as f64;
        assert_eq!(probe.x, at("x"));
        assert_eq!(probe.cross_track_error, at("cross_track_error"));
        assert_eq!(probe.height_error, at("height_error"));
        assert_eq!(probe.ground_speed, at("ground_speed"));
        assert_eq!(probe.va, at("va"));
        assert_eq!(probe.sin_psi, at("sin_psi"));
        assert_eq!(probe.r, at("r"));
        assert_eq!(probe.last_delta_t, at("last_delta_t"));
        for f in OBSERVATION_FIELDS {
            assert!(f.scale > 0.0 && f.low < f.high, "{}", f.name);
        }
    }

    #[test]
    fn observations_are_clipped_to_their_bounds() {
        let f = Flight {
            x: -5000.0,
            h: f64::NAN,
            p: 1e9,
            va: f64::INFINITY,
            ..Flight::default()
        };
        let glide = GlidePath {
            h_aim: 0.0,
            tan_slope: 0.07,
        };
        let mut obs = [0f32; OBSERVATION_SIZE];
        encode_observation(&f, &[2.0, -3.0, 0.5], &glide, &mut obs);
        let o = Observed::decode(&obs).unwrap();
        let bound = |name: &str| OBSERVATION_FIELDS.iter().find(|f| f.name == name).unwrap();
        assert_eq!(o.x, f64::from(bound("x").low) * bound("x").scale);
        assert!(o.h.abs() < 1e-6, "a NaN is observed as the offset");
        assert_eq!(o.p, f64::from(bound("p").high) * bound("p").scale);
        assert_eq!(
            o.va,
            f64::from(bound("va").high) * bound("va").scale + bound("va").offset
        );
        assert_eq!([o.last_delta_e, o.last_delta_a, o.last_delta_t], [1.0, -1.0, 0.5]);
        assert!(decode_observation(&obs[1..], 0.0).is_err());
    }

    #[test]
    fn a_non_finite_observation_is_rejected_by_name() {
        let field = |obs: &[f32]| match Observed::decode(obs).unwrap_err() {
            Error::InvalidInput { field, .. } => field,
            other => panic!("{other}"),
        };
        let mut obs = [0f32; OBSERVATION_SIZE];
        obs[0] = f32::NAN;
        assert_eq!(field(&obs), "observation.x");
        obs[0] = 0.0;
        obs[OBSERVATION_SIZE - 1] = f32::INFINITY;
        assert_eq!(field(&obs), "observation.last_delta_t");
    }
}
