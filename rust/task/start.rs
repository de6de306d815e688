//! The start of an episode: the steady wind, the turbulence seed and the dispersed
//! initial state, all drawn from one seed.
//!
//! The 6-DoF trim of a straight descent at the approach airspeed on the glide
//! slope (calm air; the steady wind does not change the air-relative trim) is dispersed,
//! each quantity uniformly within ± `dispersion` × its half-width ([`Dispersion`]):
//!
//! | quantity | nominal | half-width at dispersion = 1 |
//! |---|---|---|
//! | along-track x | −`start_distance` (300 m) | 30 m |
//! | cross-track y | 0 | 10 m |
//! | height h | h_gs(x) | 4 m |
//! | heading ψ | crab angle asin(V_cross / V_a) | 5° |
//! | airspeed V_a | approach speed | 1 m/s |
//! | roll φ | 0 | 5° |
//! | pitch θ | trim θ* | 2° |
//! | body rates p, q, r | 0 | 0.05 rad/s |
//!
//! The steady wind has a speed drawn uniformly from `wind_speed` and a direction (where it
//! blows *from*, clockwise from the runway heading: 0 headwind, +π/2 from the right) drawn
//! uniformly from `wind_direction`; Dryden turbulence of the chosen level is seeded from the
//! same RNG. Every random number of an episode comes from one `ChaCha8Rng` seeded by the
//! reset seed, in a fixed order, so a seed reproduces the episode bit for bit.
//!

use nalgebra::Vector3;
use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::analysis::trim::SixDofTrim;
use crate::control::flight::Runway;
use crate::dynamics::models::six_dof::{EulerState, State};
use crate::dynamics::wind::Wind;
use crate::error::Result;
use crate::math::wrap_angle;
use crate::task::config::{GlidePath, TaskConfig};

/// Half-widths of the uniform start dispersion at `dispersion = 1` (SI units, radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dispersion {
    /// Along-track position, m.
    pub x: f64,
    /// Cross-track position, m.
    pub y: f64,
    /// Height about the glide path, m.
    pub h: f64,
    /// Heading about the crab angle, rad.
    pub psi: f64,
    /// Airspeed, m/s.
    pub va: f64,
    /// Roll, rad.
    pub phi: f64,
    /// Pitch about the trim, rad.
    pub theta: f64,
    /// Each body rate, rad/s.
    pub rate: f64,
}

/// The half-widths of the module table.
pub const DISPERSION: Dispersion = Dispersion {
    x: 30.0,
    y: 10.0,
    h: 4.0,
    psi: 5.0 * std::f64::consts::PI / 180.0,
    va: 1.0,
    phi: 5.0 * std::f64::consts::PI / 180.0,
    theta: 2.0 * std::f64::consts::PI / 180.0,
    rate: 0.05,
};

/// The episode's wind.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EpisodeWind {
    /// Steady wind speed, m/s.
    pub speed: f64,
    /// Direction it blows from, clockwise from the runway heading, rad.
    pub direction: f64,
    /// Steady wind north component, m/s.
    pub north: f64,
    /// Steady wind east component, m/s.
    pub east: f64,
    /// Headwind component, m/s.
    pub headwind: f64,
    /// Crosswind component from the right, m/s.
    pub crosswind: f64,
    /// Seed of the Dryden gusts.
    pub gust_seed: u64,
}

/// Names of the wind record, in [`EpisodeWind::values`] order.
pub const WIND_FIGURES: [&str; 6] = [
    "wind_speed",
    "wind_direction",
    "wind_north",
    "wind_east",
    "headwind",
    "crosswind",
];

impl EpisodeWind {
    /// The record in [`WIND_FIGURES`] order.
    pub fn values(&self) -> [f64; WIND_FIGURES.len()] {
        [
            self.speed,
            self.direction,
            self.north,
            self.east,
            self.headwind,
            self.crosswind,
        ]
    }
}

/// An episode's drawn start.
#[derive(Debug, Clone)]
pub struct Start {
    /// The 6-DoF initial state (ground-relative velocity: the trim's is air-relative).
    pub state: State,
    /// The steady wind and the turbulence level and table.
    pub wind: Wind,
    /// The wind record, with the gust seed.
    pub record: EpisodeWind,
}

/// Draws an episode's start from `seed`, in a fixed order: wind speed, direction, the gust
/// seed, then the dispersion of x, y, h, ψ, V_a, φ, θ, p, q, r.
pub fn draw(seed: u64, c: &TaskConfig, trim: &SixDofTrim, glide: &GlidePath, runway: &Runway) -> Result<Start> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let uniform = |rng: &mut ChaCha8Rng, (lo, hi): (f64, f64)| lo + (hi - lo) * rng.random::<f64>();
    let speed = uniform(&mut rng, c.wind_speed);
    let direction = wrap_angle(uniform(&mut rng, c.wind_direction));
    let gust_seed = rng.next_u64();
    let mut spread = |half: f64| c.dispersion * half * (2.0 * rng.random::<f64>() - 1.0);
    let d = DISPERSION;
    let (dx, dy, dh, dpsi, dva, dphi, dtheta) = (
        spread(d.x),
        spread(d.y),
        spread(d.h),
        spread(d.psi),
        spread(d.va),
        spread(d.phi),
        spread(d.theta),
    );
    let (dp, dq, dr) = (spread(d.rate), spread(d.rate), spread(d.rate));

    // Wind from `direction` (clockwise from the runway heading): it blows towards the
    // opposite bearing.
    let (from_n, from_e) = runway.rotate_to_ned(direction.cos(), direction.sin());
    let steady = Vector3::new(-speed * from_n, -speed * from_e, 0.0);
    let (headwind, crosswind) = (speed * direction.cos(), speed * direction.sin());
    let record = EpisodeWind {
        speed,
        direction,
        north: steady.x,
        east: steady.y,
        headwind,
        crosswind,
        gust_seed,
    };
    let wind = Wind::new(steady, c.turbulence, c.gust_model)?;

    let va = c.approach_speed + dva;
    let crab = (crosswind / (va * c.glide_slope.cos())).clamp(-0.9, 0.9).asin();
    let x0 = -c.start_distance + dx;
    let h0 = glide.height(x0) + dh;
    let (north, east) = runway.to_ned(x0, dy);
    let t = &trim.state;
    let euler = EulerState {
        phi: t.phi + dphi,
        theta: t.theta + dtheta,
        psi: runway.heading + crab + dpsi,
        p: t.p + dp,
        q: t.q + dq,
        r: t.r + dr,
        ..trim.state_at(north, east, h0, va / c.approach_speed)
    };
    // The trim's velocity is air-relative.
    let state = euler.in_steady_wind(&steady).to_quaternion();
    Ok(Start { state, wind, record })
}
