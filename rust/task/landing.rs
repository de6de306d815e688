//! The landing task behind `ZagiLanding-v0`: initial conditions, observation, reward,
//! episode end and the end-of-episode record (pure Rust; `python.rs` only converts).
//!
//! # Episode
//! The runway frame is the NED origin with heading north (x = north, y = east, h = −p_d;
//! see [`crate::control::flight`]). The glide path is the landing guidance's
//! ([`crate::guidance::landing::LandingConfig`] with this task's approach speed and glide
//! slope, its other fields at their defaults): h_gs(x) = h_aim − x tan γ_gs, with h_aim
//! chosen so that the nominal flare from 2 m lands 5 m past the aim point.
//!
//! **Start.** The 6-DoF trim of a straight descent at the approach airspeed on the glide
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
//! **Step.** One action is held for `substeps` RK4 steps of 1/(`control_rate` ×
//! `substeps`) s (default 50 Hz × 2 = 100 Hz). Ground contact is looked for after every
//! sub-step and judged at the interpolated instant ([`touchdown::detect`],
//! [`touchdown::judge`]); the attitude, the corridor and finiteness are checked after the
//! control step.
//!
//! # Action
//! `[δe, δa, δt]` normalized to [−1, 1] and clipped there: δe = a₀ · 2 δ_max,
//! δa = a₁ · 2 δ_max (δ_max the per-elevon limit: ±1 puts both elevons, or the two in
//! opposition, at the limit), δt = (a₂ + 1)/2. A combined command saturates per elevon in
//! the model ([`crate::dynamics::models::Model::apply_limits`]).
//!
//! # Observation
//! [`OBSERVATION_FIELDS`]: each field is (quantity − offset)/scale as `f32`, clipped to
//! its [low, high]. It carries every [`Flight`] quantity except the time, so
//! [`decode_observation`] rebuilds the autopilot's input from it, plus the glide-path
//! height error and the last (clipped) action.
//!
//! # Reward
//! r = (Φ(s′) − Φ(s)) − c_Δu ‖a − a_prev‖² + terminal, with the potential
//! Φ = −Σ w_i min(|e_i| / σ_i, 4) over the glide-path height error (σ 5 m), the
//! cross-track error (10 m), the airspeed error (3 m/s) and the course error (0.5 rad)
//! ([`RewardWeights`]). The shaping sums to Φ(end) − Φ(start) over an episode, so Φ(end)
//! also scores the state the episode ends in. At the default glide path a touchdown costs
//! 0.3 at the nominal point (the glide path's extension runs 1.6 m below the ground there)
//! and 0.7 at 30 m long, 0.2 more for 2 m off the centreline and 0.7 more at the stall
//! speed: it favours touching down at the approach speed. With Φ(end) = 0, the form that
//! leaves the best policy unchanged, the PPO config of the time (none/light/light/moderate
//! turbulence) learned sooner, 65 % at 2.1 M steps against 0 %, but then drifted to
//! touchdowns 18 m short with γ = 0.995, or long and off the centreline with γ = 0.999: its
//! best models landed 53 and 68 of 100 default approaches, against 72 with Φ(end) kept.
//! The terminal term is a
//! flat penalty for a crash, leaving the corridor or diverging, and for a touchdown a graded
//! score: a contact bonus, linear terms in sink rate, lateral and along-track offsets and
//! roll, and bonuses for a success and a good landing ([`touchdown_reward`]).
//!
//! # Episode end ([`Outcome`])
//! - touchdown (h crosses 0): `good`, `success` or `fail` by the verdict of landing.md,
//!   except that the verdicts `crash` (sink > 2.1 m/s) and `stall` (V_a < V_s at contact)
//!   end as a `crash`;
//! - `crash` in the air: |φ| > 60° or |θ| > 45°;
//! - `out_of_corridor`: x < −(start_distance + 200 m) (`behind`), x > 100 m airborne
//!   (`overshoot`), |y| > 30 m + 0.3 |x| (`lateral`), or h > h_gs(x) + 20 m + 0.1 |x|
//!   (`high`);
//! - `diverged`: the state became non-finite (the observation is then that of the last
//!   finite state).
//!
//! The time limit is not the task's: the registry's `max_episode_steps` truncates.

use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::analysis::trim::{trim_six_dof, SixDofTrim, TrimTarget};
use crate::control::flight::Runway;
use crate::control::Flight;
use crate::dynamics::models::six_dof::{self, Controls, SixDof, State};
use crate::dynamics::params::Airframe;
use crate::dynamics::simulator::Simulator;
use crate::dynamics::wind::{GustModel, Turbulence, Wind};
use crate::error::{require_finite, require_positive, Error, Result};
use crate::guidance::landing::LandingConfig;
use crate::guidance::touchdown::{self, Criteria, FailReason, Touchdown, Verdict};
use crate::math::wrap_angle;

/// Number of action components (δe, δa, δt).
pub const ACTION_SIZE: usize = 3;

/// The action's components, in order.
pub const ACTION_NAMES: [&str; ACTION_SIZE] = ["delta_e", "delta_a", "delta_t"];

/// Control steps of the registered time limit: 60 s at the default 50 Hz control rate.
pub const MAX_EPISODE_STEPS: u64 = 3000;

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

/// The glide path h_gs(x) = h_aim − x tan γ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GlidePath {
    /// Height of the path over the aim point, m.
    pub h_aim: f64,
    /// tan γ_gs.
    pub tan_slope: f64,
}

impl GlidePath {
    /// Height of the path at along-track position `x`, m.
    #[inline]
    pub fn height(&self, x: f64) -> f64 {
        self.h_aim - x * self.tan_slope
    }
}

#[inline]
fn normalized(i: usize, value: f64) -> f32 {
    let f = &OBSERVATION_FIELDS[i];
    let v = ((value - f.offset) / f.scale) as f32;
    if v.is_nan() {
        0.0
    } else {
        v.clamp(f.low, f.high)
    }
}

/// Writes the observation of `flight` (with the previous clipped action) into `out`.
pub fn encode_observation(flight: &Flight, last_action: &[f64; ACTION_SIZE], glide: &GlidePath, out: &mut [f32]) {
    let f = flight;
    let (sc, cc) = f.course.sin_cos();
    let (sp, cp) = f.psi.sin_cos();
    let values = [
        f.x,
        f.y,
        f.h,
        f.h - glide.height(f.x),
        f.vx,
        f.vy,
        f.h_dot,
        f.ground_speed,
        sc,
        cc,
        f.va,
        f.alpha,
        f.beta,
        f.phi,
        f.theta,
        sp,
        cp,
        f.p,
        f.q,
        f.r,
        last_action[0],
        last_action[1],
        last_action[2],
    ];
    for (i, (o, v)) in out.iter_mut().zip(values).enumerate() {
        *o = normalized(i, v);
    }
}

/// Rebuilds the measured [`Flight`] from an observation (the inverse of
/// [`encode_observation`] up to `f32` rounding and clipping); `time` is not observed and is
/// taken from the caller. Fails when `observation` has the wrong length.
pub fn decode_observation(observation: &[f32], time: f64) -> Result<Flight> {
    if observation.len() != OBSERVATION_SIZE {
        return Err(Error::invalid(
            "observation",
            format!("expected {OBSERVATION_SIZE} values, got {}", observation.len()),
        ));
    }
    let q = |i: usize| {
        let f = &OBSERVATION_FIELDS[i];
        f64::from(observation[i]) * f.scale + f.offset
    };
    Ok(Flight {
        time,
        x: q(0),
        y: q(1),
        h: q(2),
        vx: q(4),
        vy: q(5),
        h_dot: q(6),
        ground_speed: q(7),
        course: q(8).atan2(q(9)),
        va: q(10),
        alpha: q(11),
        beta: q(12),
        phi: q(13),
        theta: q(14),
        psi: q(15).atan2(q(16)),
        p: q(17),
        q: q(18),
        r: q(19),
    })
}

/// Physical controls of a normalized action (clipped to [−1, 1] first; see the module docs).
pub fn action_to_controls(action: &[f64; ACTION_SIZE], airframe: &Airframe) -> Controls {
    let a = action.map(|v| v.clamp(-1.0, 1.0));
    let surface = 2.0 * airframe.elevon_limit;
    Controls {
        delta_e: a[0] * surface,
        delta_a: a[1] * surface,
        delta_t: 0.5 * (a[2] + 1.0),
    }
}

/// The normalized action of physical controls (the inverse of [`action_to_controls`]),
/// clipped to [−1, 1].
pub fn controls_to_action(controls: &Controls, airframe: &Airframe) -> [f64; ACTION_SIZE] {
    let surface = 2.0 * airframe.elevon_limit;
    [
        controls.delta_e / surface,
        controls.delta_a / surface,
        2.0 * controls.delta_t - 1.0,
    ]
    .map(|v| v.clamp(-1.0, 1.0))
}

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

/// Weights of the reward (see the module docs and [`touchdown_reward`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RewardWeights {
    /// Potential weight of the glide-path height error (scale 5 m).
    pub height: f64,
    /// Potential weight of the cross-track error (scale 10 m).
    pub cross_track: f64,
    /// Potential weight of the airspeed error (scale 3 m/s).
    pub airspeed: f64,
    /// Potential weight of the course error (scale 0.5 rad).
    pub course: f64,
    /// Per-step penalty on the squared change of the normalized action.
    pub action_change: f64,
    /// Terminal reward of a crash, leaving the corridor or diverging.
    pub crash: f64,
    /// Bonus for any touchdown that is not a crash.
    pub contact: f64,
    /// Weight of the sink-rate term 1 − sink/1 m/s, clipped to [−1, 1].
    pub sink: f64,
    /// Weight of the lateral term 1 − |y|/2 m, clipped to [−1, 1].
    pub lateral: f64,
    /// Weight of the along-track term 1 − |x − 10 m|/20 m, clipped to [−1, 1].
    pub along: f64,
    /// Weight of the roll term 1 − |φ|/10°, clipped to [−1, 1].
    pub roll: f64,
    /// Bonus for a successful (acceptable) landing.
    pub success: f64,
    /// Further bonus for a good landing.
    pub good: f64,
}

impl Default for RewardWeights {
    fn default() -> Self {
        RewardWeights {
            height: 1.0,
            cross_track: 1.0,
            airspeed: 0.5,
            course: 0.5,
            action_change: 0.0025,
            crash: -10.0,
            contact: 2.0,
            sink: 3.0,
            lateral: 1.0,
            along: 1.0,
            roll: 1.0,
            success: 5.0,
            good: 5.0,
        }
    }
}

/// The shaping potential Φ ≤ 0 of a flight state (see the module docs).
pub fn potential(f: &Flight, glide: &GlidePath, approach_speed: f64, w: &RewardWeights) -> f64 {
    let term = |error: f64, scale: f64| (error.abs() / scale).min(4.0);
    let phi = w.height * term(f.h - glide.height(f.x), 5.0)
        + w.cross_track * term(f.y, 10.0)
        + w.airspeed * term(f.va - approach_speed, 3.0)
        + w.course * term(wrap_angle(f.course), 0.5);
    if phi.is_finite() {
        -phi
    } else {
        -4.0 * (w.height + w.cross_track + w.airspeed + w.course)
    }
}

/// Terminal reward of a touchdown that is not a crash: contact bonus, linear terms in
/// sink rate, lateral offset, along-track offset from the middle of the acceptable window
/// and roll (each clipped to [−1, 1] before weighting), and the success and good bonuses.
pub fn touchdown_reward(t: &Touchdown, verdict: &Verdict, w: &RewardWeights) -> f64 {
    let unit = |v: f64| if v.is_finite() { v.clamp(-1.0, 1.0) } else { -1.0 };
    let mut r = w.contact
        + w.sink * unit(1.0 - t.sink_rate / 1.0)
        + w.lateral * unit(1.0 - t.lateral.abs() / 2.0)
        + w.along * unit(1.0 - (t.along_track - 10.0).abs() / 20.0)
        + w.roll * unit(1.0 - t.roll.abs() / 10f64.to_radians());
    if verdict.is_success() {
        r += w.success;
    }
    if verdict.is_good() {
        r += w.good;
    }
    r
}

/// How an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Touchdown with every figure in the good band.
    Good,
    /// Acceptable touchdown.
    Success,
    /// Touchdown outside the acceptable limits (the reason names the first one).
    Fail,
    /// Crash: touchdown sink above 2.1 m/s or stalled, or an attitude excursion in the air.
    Crash,
    /// Left the approach corridor.
    OutOfCorridor,
    /// The state became non-finite.
    Diverged,
}

impl Outcome {
    /// Every outcome, in code order.
    pub const ALL: [Outcome; 6] = [
        Outcome::Good,
        Outcome::Success,
        Outcome::Fail,
        Outcome::Crash,
        Outcome::OutOfCorridor,
        Outcome::Diverged,
    ];

    /// Lower-case name (`info["outcome"]`).
    pub fn name(&self) -> &'static str {
        match self {
            Outcome::Good => "good",
            Outcome::Success => "success",
            Outcome::Fail => "fail",
            Outcome::Crash => "crash",
            Outcome::OutOfCorridor => "out_of_corridor",
            Outcome::Diverged => "diverged",
        }
    }

    /// Small integer code (index in [`Outcome::ALL`]).
    pub fn code(&self) -> u8 {
        Outcome::ALL.iter().position(|o| o == self).unwrap_or(0) as u8
    }
}

/// Every end reason, in code order (`info["reason"]`).
pub const REASONS: [&str; 19] = [
    "good",
    "success",
    "hard",
    "off_strip",
    "short",
    "long",
    "wingtip_strike",
    "nose_first",
    "tail_strike",
    "sink",
    "stall",
    "roll",
    "pitch",
    "behind",
    "overshoot",
    "lateral",
    "high",
    "non_finite",
    "none",
];

fn reason_code(name: &str) -> u8 {
    REASONS.iter().position(|r| *r == name).unwrap_or(REASONS.len() - 1) as u8
}

/// The end of an episode: outcome, reason and the figures at touchdown (or, without a
/// touchdown, at the final instant).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeEnd {
    /// Outcome class.
    pub outcome: Outcome,
    /// Reason (one of [`REASONS`]).
    pub reason: &'static str,
    /// Whether the aircraft touched the ground.
    pub touched_down: bool,
    /// The figures (at the interpolated contact instant when `touched_down`).
    pub figures: Touchdown,
}

impl EpisodeEnd {
    /// Whether the landing is acceptable (good or success).
    pub fn is_success(&self) -> bool {
        matches!(self.outcome, Outcome::Good | Outcome::Success)
    }
    /// Whether the landing is good.
    pub fn is_good(&self) -> bool {
        self.outcome == Outcome::Good
    }
    /// Code of the reason (index in [`REASONS`]).
    pub fn reason_code(&self) -> u8 {
        reason_code(self.reason)
    }
}

/// The episode's wind.
#[derive(Debug, Clone, Copy, PartialEq)]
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

/// Names of [`EpisodeEnd`]'s numeric record, in [`LandingTask::end_figures`] order.
pub const END_FIGURES: [&str; 10] = Touchdown::NAMES;

/// Names of the wind record, in [`LandingTask::wind_figures`] order.
pub const WIND_FIGURES: [&str; 6] = [
    "wind_speed",
    "wind_direction",
    "wind_north",
    "wind_east",
    "headwind",
    "crosswind",
];

/// The task's settings (the keyword arguments of `ZagiLandingEnv`).
#[derive(Debug, Clone, PartialEq)]
pub struct TaskConfig {
    /// The airframe.
    pub airframe: Airframe,
    /// Dryden turbulence level.
    pub turbulence: Turbulence,
    /// Dryden intensity and scale-length table.
    pub gust_model: GustModel,
    /// Steady wind speed range (min, max), m/s, drawn uniformly.
    pub wind_speed: (f64, f64),
    /// Wind direction range (min, max), rad: where it blows from, clockwise from the runway
    /// heading, drawn uniformly.
    pub wind_direction: (f64, f64),
    /// Glide-slope angle γ_gs (positive), rad.
    pub glide_slope: f64,
    /// Approach airspeed, m/s.
    pub approach_speed: f64,
    /// Scale of the start dispersion ([`DISPERSION`]); 0 starts on the trim, on the path.
    pub dispersion: f64,
    /// Nominal start distance before the aim point, m.
    pub start_distance: f64,
    /// Control (action) rate, Hz.
    pub control_rate: f64,
    /// RK4 sub-steps per control step.
    pub substeps: usize,
}

/// The finest RK4 step the task accepts, s (integration at 100 Hz or finer).
pub const MAX_INTEGRATION_STEP: f64 = 0.01 + 1e-12;

impl Default for TaskConfig {
    /// Light turbulence, wind 0–4 m/s from any direction, 4° glide slope at 13 m/s (the
    /// Zagi's steepest steady descent at 13 m/s is about 4.8°), dispersion 1, 300 m out,
    /// 50 Hz control with 2 RK4 sub-steps (100 Hz).
    fn default() -> Self {
        TaskConfig {
            airframe: Airframe::zagi(),
            turbulence: Turbulence::Light,
            gust_model: GustModel::MilF8785c,
            wind_speed: (0.0, 4.0),
            wind_direction: (-std::f64::consts::PI, std::f64::consts::PI),
            glide_slope: 4f64.to_radians(),
            approach_speed: 13.0,
            dispersion: 1.0,
            start_distance: 300.0,
            control_rate: 50.0,
            substeps: 2,
        }
    }
}

/// The least number of sub-steps that integrates at 100 Hz or finer at `control_rate` Hz.
pub fn default_substeps(control_rate: f64) -> usize {
    if control_rate.is_finite() && control_rate > 0.0 {
        ((100.0 / control_rate) - 1e-9).ceil().max(1.0) as usize
    } else {
        1
    }
}

impl TaskConfig {
    /// Checks every field except the trim (see [`LandingTask::new`]); errors name the field.
    pub fn validate(&self) -> Result<()> {
        self.airframe.validate()?;
        let (lo, hi) = self.wind_speed;
        require_finite("wind_speed", lo)?;
        require_finite("wind_speed", hi)?;
        if lo < 0.0 || hi < lo {
            return Err(Error::invalid(
                "wind_speed",
                format!("need 0 <= min <= max, got ({lo}, {hi})"),
            ));
        }
        require_positive("approach_speed", self.approach_speed)?;
        if !(5.0..=30.0).contains(&self.approach_speed) {
            return Err(Error::invalid(
                "approach_speed",
                format!("must lie in [5, 30] m/s, got {}", self.approach_speed),
            ));
        }
        if hi > 0.6 * self.approach_speed {
            return Err(Error::invalid(
                "wind_speed",
                format!(
                    "the maximum {hi} m/s must not exceed 60 % of the approach speed ({} m/s)",
                    0.6 * self.approach_speed
                ),
            ));
        }
        let (dlo, dhi) = self.wind_direction;
        require_finite("wind_direction", dlo)?;
        require_finite("wind_direction", dhi)?;
        if dhi < dlo || dhi - dlo > 2.0 * std::f64::consts::PI + 1e-9 {
            return Err(Error::invalid(
                "wind_direction",
                format!("need min <= max within 2 pi rad, got ({dlo}, {dhi})"),
            ));
        }
        require_positive("glide_slope", self.glide_slope)?;
        let (gmin, gmax) = (1f64.to_radians(), 10f64.to_radians());
        if !(gmin..=gmax).contains(&self.glide_slope) {
            return Err(Error::invalid(
                "glide_slope",
                format!(
                    "must lie in [{gmin:.4}, {gmax:.4}] rad (1 to 10 deg), got {}",
                    self.glide_slope
                ),
            ));
        }
        require_finite("dispersion", self.dispersion)?;
        if !(0.0..=3.0).contains(&self.dispersion) {
            return Err(Error::invalid(
                "dispersion",
                format!("must lie in [0, 3], got {}", self.dispersion),
            ));
        }
        require_finite("start_distance", self.start_distance)?;
        if !(100.0..=1000.0).contains(&self.start_distance) {
            return Err(Error::invalid(
                "start_distance",
                format!("must lie in [100, 1000] m, got {}", self.start_distance),
            ));
        }
        require_positive("control_rate", self.control_rate)?;
        if !(5.0..=500.0).contains(&self.control_rate) {
            return Err(Error::invalid(
                "control_rate",
                format!("must lie in [5, 500] Hz, got {}", self.control_rate),
            ));
        }
        if self.substeps == 0 || self.substeps > 100 {
            return Err(Error::invalid(
                "substeps",
                format!("must lie in [1, 100], got {}", self.substeps),
            ));
        }
        if self.integration_step() > MAX_INTEGRATION_STEP {
            return Err(Error::invalid(
                "substeps",
                format!(
                    "RK4 must run at 100 Hz or finer: {} Hz x {} sub-steps is {:.1} Hz; use substeps >= {}",
                    self.control_rate,
                    self.substeps,
                    self.control_rate * self.substeps as f64,
                    default_substeps(self.control_rate)
                ),
            ));
        }
        Ok(())
    }

    /// The RK4 step, s.
    pub fn integration_step(&self) -> f64 {
        1.0 / (self.control_rate * self.substeps as f64)
    }

    /// The landing-guidance settings whose glide path the task uses.
    pub fn guidance(&self) -> LandingConfig {
        LandingConfig {
            approach_speed: self.approach_speed,
            glide_slope: self.glide_slope,
            ..LandingConfig::default()
        }
    }
}

/// The steepest glide slope (rad) with a steady trimmed descent at `va`, by bisection on
/// γ ∈ [0, 10°]; None when not even level flight trims.
pub fn steepest_glide_slope(model: &SixDof, va: f64) -> Option<f64> {
    let feasible = |g: f64| trim_six_dof(model, &TrimTarget::straight(va, -g)).is_ok();
    if !feasible(0.0) {
        return None;
    }
    let (mut lo, mut hi) = (0.0, 10f64.to_radians());
    if feasible(hi) {
        return Some(hi);
    }
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if feasible(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo)
}

/// The trimmed descent of a configuration, with a trim failure turned into an error that
/// names the argument to change.
fn approach_trim(model: &SixDof, config: &TaskConfig) -> Result<SixDofTrim> {
    let target = TrimTarget::straight(config.approach_speed, -config.glide_slope);
    match trim_six_dof(model, &target) {
        Ok(t) => Ok(t),
        Err(Error::TrimInfeasible { limit, required, bound }) if limit == "alpha_stall" => Err(Error::invalid(
            "approach_speed",
            format!(
                "{} m/s is too slow to trim a {:.2} deg descent: alpha would be {required:.3} rad (stall {bound:.3} rad)",
                config.approach_speed,
                config.glide_slope.to_degrees()
            ),
        )),
        Err(Error::TrimInfeasible { limit, required, bound }) => {
            let steepest = steepest_glide_slope(model, config.approach_speed);
            let hint = match steepest {
                Some(g) => format!(
                    "; the steepest steady descent at {} m/s is about {g:.4} rad ({:.2} deg): use glide_slope <= {g:.4}",
                    config.approach_speed,
                    g.to_degrees()
                ),
                None => String::new(),
            };
            Err(Error::invalid(
                "glide_slope",
                format!(
                    "the airframe cannot fly a steady {:.4} rad ({:.2} deg) descent at {} m/s: the trim needs {limit} = {required:.4} (limit {bound:.4}){hint}",
                    config.glide_slope,
                    config.glide_slope.to_degrees(),
                    config.approach_speed
                ),
            ))
        }
        Err(e) => Err(e),
    }
}

fn check_observation_buffer(obs: &[f32]) -> Result<()> {
    if obs.len() == OBSERVATION_SIZE {
        Ok(())
    } else {
        Err(Error::invalid(
            "observation",
            format!("the buffer must hold {OBSERVATION_SIZE} values, got {}", obs.len()),
        ))
    }
}

/// What happened inside a control step (a short-lived stack value: its size is no cost).
#[allow(clippy::large_enum_variant)]
enum Event {
    Diverged,
    Contact(Touchdown, Flight),
}

/// Result of one control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutcome {
    /// Reward of the step.
    pub reward: f64,
    /// Whether the episode ended (touchdown, crash, corridor, divergence).
    pub terminated: bool,
}

/// One landing: configuration, simulator and episode bookkeeping.
#[derive(Debug, Clone)]
pub struct LandingTask {
    config: TaskConfig,
    model: SixDof,
    trim: SixDofTrim,
    glide: GlidePath,
    criteria: Criteria,
    weights: RewardWeights,
    runway: Runway,
    sim: Option<Simulator<SixDof>>,
    flight: Flight,
    last_action: [f64; ACTION_SIZE],
    potential: f64,
    wind: EpisodeWind,
    end: Option<EpisodeEnd>,
}

impl LandingTask {
    /// A task for a configuration: validates it, trims the approach and checks that the
    /// dispersed start stays at least 3 m above the ground.
    pub fn new(config: TaskConfig) -> Result<LandingTask> {
        config.validate()?;
        let model = SixDof::new(config.airframe.clone());
        let trim = approach_trim(&model, &config)?;
        let guidance = config.guidance();
        guidance.validate().map_err(|e| match e {
            Error::InvalidInput { reason, .. } => Error::invalid("glide_slope", reason),
            other => other,
        })?;
        let glide = GlidePath {
            h_aim: guidance.glide_path_height(),
            tan_slope: config.glide_slope.tan(),
        };
        let s = config.dispersion;
        let lowest = glide.height(-config.start_distance + s * DISPERSION.x) - s * DISPERSION.h;
        if lowest < 3.0 {
            return Err(Error::invalid(
                "start_distance",
                format!(
                    "the dispersed start can be {lowest:.2} m above the ground (at least 3 m needed): start further out or reduce the dispersion"
                ),
            ));
        }
        let criteria = Criteria::for_airframe(&config.airframe);
        Ok(LandingTask {
            config,
            model,
            trim,
            glide,
            criteria,
            weights: RewardWeights::default(),
            runway: Runway::ned(),
            sim: None,
            flight: Flight::default(),
            last_action: [0.0; ACTION_SIZE],
            potential: 0.0,
            wind: EpisodeWind {
                speed: 0.0,
                direction: 0.0,
                north: 0.0,
                east: 0.0,
                headwind: 0.0,
                crosswind: 0.0,
                gust_seed: 0,
            },
            end: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &TaskConfig {
        &self.config
    }
    /// The approach trim.
    pub fn trim(&self) -> &SixDofTrim {
        &self.trim
    }
    /// The glide path.
    pub fn glide_path(&self) -> &GlidePath {
        &self.glide
    }
    /// The touchdown criteria.
    pub fn criteria(&self) -> &Criteria {
        &self.criteria
    }
    /// The reward weights.
    pub fn weights(&self) -> &RewardWeights {
        &self.weights
    }
    /// Whether [`LandingTask::reset`] has been called.
    pub fn is_ready(&self) -> bool {
        self.sim.is_some()
    }
    /// The current measured flight (at the contact instant after a touchdown).
    pub fn flight(&self) -> &Flight {
        &self.flight
    }
    /// The simulator's 6-DoF state (None before the first reset).
    pub fn state(&self) -> Option<&State> {
        self.sim.as_ref().map(|s| s.state())
    }
    /// The episode's wind.
    pub fn wind(&self) -> &EpisodeWind {
        &self.wind
    }
    /// How the episode ended (None while it runs).
    pub fn end(&self) -> Option<&EpisodeEnd> {
        self.end.as_ref()
    }
    /// The last clipped action.
    pub fn last_action(&self) -> &[f64; ACTION_SIZE] {
        &self.last_action
    }

    /// Starts an episode from `seed` (see the module docs for the draws) and writes the
    /// first observation into `obs`.
    pub fn reset(&mut self, seed: u64, obs: &mut [f32]) -> Result<()> {
        check_observation_buffer(obs)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let c = &self.config;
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
        let (from_n, from_e) = self.runway.rotate_to_ned(direction.cos(), direction.sin());
        let steady = nalgebra::Vector3::new(-speed * from_n, -speed * from_e, 0.0);
        let (headwind, crosswind) = (speed * direction.cos(), speed * direction.sin());
        self.wind = EpisodeWind {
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
        let h0 = self.glide.height(x0) + dh;
        let (north, east) = self.runway.to_ned(x0, dy);
        let t = &self.trim.state;
        let speed_scale = va / c.approach_speed;
        let euler = six_dof::EulerState {
            pn: north,
            pe: east,
            pd: -h0,
            u: t.u * speed_scale,
            v: t.v * speed_scale,
            w: t.w * speed_scale,
            phi: t.phi + dphi,
            theta: t.theta + dtheta,
            psi: self.runway.heading + crab + dpsi,
            p: t.p + dp,
            q: t.q + dq,
            r: t.r + dr,
        };
        // The trim's velocity is air-relative.
        let x = euler.in_steady_wind(&steady).to_quaternion();
        let dt = c.integration_step();
        // Rebuilt every episode: the steady wind is part of the simulator.
        self.sim = Some(Simulator::new(self.model.clone(), x, wind, dt, gust_seed)?);
        self.flight = self.measure();
        self.last_action = [0.0; ACTION_SIZE];
        self.potential = potential(&self.flight, &self.glide, c.approach_speed, &self.weights);
        self.end = None;
        encode_observation(&self.flight, &self.last_action, &self.glide, obs);
        Ok(())
    }

    fn measure(&self) -> Flight {
        let sim = self.sim.as_ref().expect("measure after reset");
        let air = sim.model.air_data(sim.state(), sim.air());
        Flight::from_state(sim.state(), &air, &self.runway, sim.time())
    }

    /// Checks an action: three finite values (any magnitude: they are clipped).
    pub fn check_action(action: &[f64]) -> Result<[f64; ACTION_SIZE]> {
        if action.len() != ACTION_SIZE {
            return Err(Error::invalid(
                "action",
                format!("expected {ACTION_SIZE} values, got {}", action.len()),
            ));
        }
        for (v, name) in action.iter().zip(ACTION_NAMES) {
            if !v.is_finite() {
                return Err(Error::invalid(
                    format!("action.{name}"),
                    format!("must be finite, got {v}"),
                ));
            }
        }
        Ok([action[0], action[1], action[2]])
    }

    /// One control step with a (finite) normalized `action` (clipped to [−1, 1], then
    /// rounded to `f32`); writes the observation into
    /// `obs`. Errors: `InvalidInput` for a non-finite action or a step before
    /// [`LandingTask::reset`] or after the episode ended.
    pub fn step(&mut self, action: &[f64; ACTION_SIZE], obs: &mut [f32]) -> Result<StepOutcome> {
        LandingTask::check_action(action)?;
        check_observation_buffer(obs)?;
        if self.sim.is_none() {
            return Err(Error::invalid("reset", "call reset() before step()"));
        }
        if self.end.is_some() {
            return Err(Error::invalid("reset", "the episode has ended: call reset()"));
        }
        // Clipped, then rounded to f32 (the action space's dtype), so that an action given
        // in either precision acts the same.
        let clipped = action.map(|v| v.clamp(-1.0, 1.0) as f32 as f64);
        let controls = action_to_controls(&clipped, &self.config.airframe);
        let change: f64 = clipped
            .iter()
            .zip(&self.last_action)
            .map(|(a, b)| (a - b) * (a - b))
            .sum();
        let mut previous = self.flight;
        let mut event = None;
        {
            let sim = self.sim.as_mut().expect("checked above");
            let runway = &self.runway;
            let measure = |sim: &Simulator<SixDof>| {
                let air = sim.model.air_data(sim.state(), sim.air());
                Flight::from_state(sim.state(), &air, runway, sim.time())
            };
            for k in 0..self.config.substeps {
                let h_before = -sim.state().pd;
                if sim.step(&controls).is_err() {
                    event = Some(Event::Diverged);
                    break;
                }
                let h_after = -sim.state().pd;
                if h_before > 0.0 && h_after <= 0.0 {
                    let next = measure(sim);
                    if let Some(at_contact) = touchdown::contact(&previous, &next) {
                        event = Some(Event::Contact(Touchdown::from_flight(&at_contact), at_contact));
                        break;
                    }
                }
                if k + 1 < self.config.substeps {
                    // The sample before a contact must be exact for the interpolation; far
                    // above the ground (no contact possible within one sub-step) only h is.
                    if h_after <= 5.0 {
                        previous = measure(sim);
                    } else {
                        previous.h = h_after;
                    }
                }
            }
        }
        let end = match event {
            Some(Event::Contact(td, at_contact)) => {
                self.flight = at_contact;
                Some(self.judged(td))
            }
            Some(Event::Diverged) => {
                self.flight = self.measure();
                Some(self.ended(Outcome::Diverged, "non_finite", false, None))
            }
            None => {
                self.flight = self.measure();
                self.in_flight_end()
            }
        };
        let new_potential = potential(&self.flight, &self.glide, self.config.approach_speed, &self.weights);
        let mut reward = new_potential - self.potential - self.weights.action_change * change;
        self.potential = new_potential;
        self.last_action = clipped;
        if let Some(mut e) = end {
            if !e.touched_down {
                e.figures = Touchdown::from_flight(&self.flight);
            }
            reward += self.terminal_reward(&e);
            self.end = Some(e);
        }
        encode_observation(&self.flight, &self.last_action, &self.glide, obs);
        if !reward.is_finite() {
            reward = self.weights.crash;
        }
        Ok(StepOutcome {
            reward,
            terminated: self.end.is_some(),
        })
    }

    fn ended(
        &self,
        outcome: Outcome,
        reason: &'static str,
        touched_down: bool,
        figures: Option<Touchdown>,
    ) -> EpisodeEnd {
        EpisodeEnd {
            outcome,
            reason,
            touched_down,
            figures: figures.unwrap_or_else(|| Touchdown::from_flight(&self.flight)),
        }
    }

    fn judged(&self, td: Touchdown) -> EpisodeEnd {
        let verdict = touchdown::judge(&td, &self.criteria);
        let (outcome, reason) = match verdict.reason {
            Some(FailReason::Crash) => (Outcome::Crash, "sink"),
            Some(FailReason::Stall) => (Outcome::Crash, "stall"),
            Some(r) => (Outcome::Fail, r.name()),
            None if verdict.is_good() => (Outcome::Good, "good"),
            None => (Outcome::Success, "success"),
        };
        EpisodeEnd {
            outcome,
            reason,
            touched_down: true,
            figures: td,
        }
    }

    /// Attitude, corridor and finiteness checks after a control step in the air.
    fn in_flight_end(&self) -> Option<EpisodeEnd> {
        let f = &self.flight;
        let finite = f.to_values().iter().all(|v| v.is_finite());
        if !finite {
            return Some(self.ended(Outcome::Diverged, "non_finite", false, None));
        }
        if f.phi.abs() > 60f64.to_radians() {
            return Some(self.ended(Outcome::Crash, "roll", false, None));
        }
        if f.theta.abs() > 45f64.to_radians() {
            return Some(self.ended(Outcome::Crash, "pitch", false, None));
        }
        let reason = if f.x < -(self.config.start_distance + 200.0) {
            Some("behind")
        } else if f.x > 100.0 {
            Some("overshoot")
        } else if f.y.abs() > 30.0 + 0.3 * f.x.abs() {
            Some("lateral")
        } else if f.h > self.glide.height(f.x) + 20.0 + 0.1 * f.x.abs() {
            Some("high")
        } else {
            None
        };
        reason.map(|r| self.ended(Outcome::OutOfCorridor, r, false, None))
    }

    fn terminal_reward(&self, e: &EpisodeEnd) -> f64 {
        match e.outcome {
            Outcome::Crash | Outcome::OutOfCorridor | Outcome::Diverged => self.weights.crash,
            Outcome::Good | Outcome::Success | Outcome::Fail => {
                let verdict = touchdown::judge(&e.figures, &self.criteria);
                touchdown_reward(&e.figures, &verdict, &self.weights)
            }
        }
    }

    /// The end record's numbers in [`END_FIGURES`] order (None while the episode runs).
    pub fn end_figures(&self) -> Option<[f64; END_FIGURES.len()]> {
        self.end.map(|e| e.figures.values())
    }

    /// The wind record in [`WIND_FIGURES`] order.
    pub fn wind_figures(&self) -> [f64; WIND_FIGURES.len()] {
        let w = &self.wind;
        [w.speed, w.direction, w.north, w.east, w.headwind, w.crosswind]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn task(config: TaskConfig) -> LandingTask {
        LandingTask::new(config).unwrap()
    }

    fn field_of(e: Error) -> String {
        match e {
            Error::InvalidInput { field, .. } => field,
            other => panic!("{other}"),
        }
    }

    #[test]
    fn observation_round_trips_to_flight() {
        let mut t = task(TaskConfig::default());
        let mut obs = [0f32; OBSERVATION_SIZE];
        t.reset(7, &mut obs).unwrap();
        let f = *t.flight();
        let back = decode_observation(&obs, f.time).unwrap();
        let (a, b) = (f.to_values(), back.to_values());
        for (i, name) in Flight::NAMES.iter().enumerate() {
            let tol = 1e-5 * (1.0 + a[i].abs());
            assert!((a[i] - b[i]).abs() <= tol, "{name}: {} vs {}", a[i], b[i]);
        }
        assert_eq!(OBSERVATION_FIELDS.len(), OBSERVATION_SIZE);
        assert!(decode_observation(&obs[1..], 0.0).is_err());
        for (o, f) in obs.iter().zip(OBSERVATION_FIELDS) {
            assert!(*o >= f.low && *o <= f.high, "{}", f.name);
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
        assert_eq!(obs[0], -10.0);
        assert!(obs[2].abs() < 1e-6);
        assert_eq!(obs[17], 10.0);
        assert_eq!(obs[10], 10.0);
        assert_eq!(&obs[20..], &[1.0, -1.0, 0.5]);
    }

    #[test]
    fn action_mapping_round_trips_and_clips() {
        let af = Airframe::zagi();
        let u = action_to_controls(&[0.5, -0.25, 0.0], &af);
        assert_relative_eq!(u.delta_e, 0.5 * 2.0 * af.elevon_limit);
        assert_relative_eq!(u.delta_a, -0.25 * 2.0 * af.elevon_limit);
        assert_relative_eq!(u.delta_t, 0.5);
        let a = controls_to_action(&u, &af);
        assert_relative_eq!(a[0], 0.5);
        assert_relative_eq!(a[1], -0.25);
        assert_relative_eq!(a[2], 0.0);
        let clipped = action_to_controls(&[3.0, -7.0, -2.0], &af);
        assert_eq!(clipped, action_to_controls(&[1.0, -1.0, -1.0], &af));
        assert_eq!(clipped.delta_t, 0.0);
    }

    #[test]
    fn initial_conditions_stay_within_the_stated_dispersion() {
        let config = TaskConfig {
            wind_speed: (1.0, 3.0),
            wind_direction: (0.2, 0.8),
            turbulence: Turbulence::None,
            ..TaskConfig::default()
        };
        let mut t = task(config.clone());
        let mut obs = [0f32; OBSERVATION_SIZE];
        let trim = *t.trim();
        let d = DISPERSION;
        for seed in 0..300 {
            t.reset(seed, &mut obs).unwrap();
            let f = *t.flight();
            let w = *t.wind();
            assert!((1.0..=3.0).contains(&w.speed), "{w:?}");
            assert!((0.2..=0.8).contains(&w.direction), "{w:?}");
            assert_relative_eq!(w.north.hypot(w.east), w.speed, epsilon = 1e-12);
            assert!((f.x + config.start_distance).abs() <= d.x, "x {}", f.x);
            assert!(f.y.abs() <= d.y);
            assert!((f.h - t.glide_path().height(f.x)).abs() <= d.h + 1e-9);
            assert!(f.phi.abs() <= d.phi + 1e-9);
            assert!((f.theta - trim.theta).abs() <= d.theta + 1e-9);
            let crab = (w.crosswind / (f.va * config.glide_slope.cos())).asin();
            // ψ dispersion about the crab (the crab uses the dispersed airspeed).
            assert!(
                wrap_angle(f.psi - crab).abs() <= d.psi + 1e-9,
                "psi {} crab {crab}",
                f.psi
            );
            assert!((f.va - config.approach_speed).abs() <= d.va + 1e-9, "va {}", f.va);
            for rate in [f.p, f.q, f.r] {
                assert!(rate.abs() <= d.rate + 1e-9);
            }
        }
        // No dispersion, calm: exactly the trim on the glide path, tracking the centreline.
        let calm = TaskConfig {
            dispersion: 0.0,
            wind_speed: (0.0, 0.0),
            turbulence: Turbulence::None,
            ..TaskConfig::default()
        };
        let mut t = task(calm.clone());
        t.reset(3, &mut obs).unwrap();
        let f = *t.flight();
        assert_relative_eq!(f.x, -calm.start_distance);
        assert_relative_eq!(f.y, 0.0);
        assert_relative_eq!(f.h, t.glide_path().height(f.x), epsilon = 1e-9);
        assert_relative_eq!(f.va, calm.approach_speed, epsilon = 1e-9);
        assert_relative_eq!(f.h_dot, -calm.approach_speed * calm.glide_slope.sin(), epsilon = 1e-6);
        assert!(f.course.abs() < 1e-9);
    }

    #[test]
    fn trimmed_start_holds_the_glide_path_open_loop() {
        let calm = TaskConfig {
            dispersion: 0.0,
            wind_speed: (0.0, 0.0),
            turbulence: Turbulence::None,
            ..TaskConfig::default()
        };
        let mut t = task(calm);
        let mut obs = [0f32; OBSERVATION_SIZE];
        t.reset(0, &mut obs).unwrap();
        let a = controls_to_action(&t.trim().controls, &t.config().airframe);
        for _ in 0..250 {
            let r = t.step(&a, &mut obs).unwrap();
            assert!(!r.terminated);
        }
        // 5 s on the trim: still on the path, still on the centreline.
        let f = *t.flight();
        assert!(
            (f.h - t.glide_path().height(f.x)).abs() < 0.05,
            "height error {}",
            f.h - t.glide_path().height(f.x)
        );
        assert!(f.y.abs() < 1e-6);
    }

    #[test]
    fn same_seed_same_episode_and_different_seeds_differ() {
        let run = |seed: u64| {
            let mut t = task(TaskConfig {
                turbulence: Turbulence::Moderate,
                ..TaskConfig::default()
            });
            let mut obs = [0f32; OBSERVATION_SIZE];
            t.reset(seed, &mut obs).unwrap();
            let mut rng = ChaCha8Rng::seed_from_u64(99);
            let mut trace = obs.iter().map(|v| v.to_bits() as u64).collect::<Vec<_>>();
            for _ in 0..200 {
                let a = [
                    rng.random_range(-0.3..0.1),
                    rng.random_range(-0.1..0.1),
                    rng.random_range(-1.0..1.0),
                ];
                let r = t.step(&a, &mut obs).unwrap();
                trace.extend(obs.iter().map(|v| v.to_bits() as u64));
                trace.push(r.reward.to_bits());
                if r.terminated {
                    break;
                }
            }
            trace
        };
        assert_eq!(run(11), run(11));
        assert_ne!(run(11), run(12));
    }

    #[test]
    fn bad_configurations_name_the_argument() {
        let cases: Vec<(TaskConfig, &str)> = vec![
            (
                TaskConfig {
                    wind_speed: (3.0, 1.0),
                    ..TaskConfig::default()
                },
                "wind_speed",
            ),
            (
                TaskConfig {
                    wind_speed: (-1.0, 1.0),
                    ..TaskConfig::default()
                },
                "wind_speed",
            ),
            (
                TaskConfig {
                    wind_speed: (0.0, 20.0),
                    ..TaskConfig::default()
                },
                "wind_speed",
            ),
            (
                TaskConfig {
                    wind_direction: (1.0, 0.0),
                    ..TaskConfig::default()
                },
                "wind_direction",
            ),
            (
                TaskConfig {
                    wind_direction: (f64::NAN, 0.0),
                    ..TaskConfig::default()
                },
                "wind_direction",
            ),
            (
                TaskConfig {
                    glide_slope: -0.1,
                    ..TaskConfig::default()
                },
                "glide_slope",
            ),
            (
                TaskConfig {
                    glide_slope: 0.5,
                    ..TaskConfig::default()
                },
                "glide_slope",
            ),
            (
                TaskConfig {
                    approach_speed: 0.0,
                    ..TaskConfig::default()
                },
                "approach_speed",
            ),
            (
                TaskConfig {
                    approach_speed: 50.0,
                    ..TaskConfig::default()
                },
                "approach_speed",
            ),
            (
                TaskConfig {
                    dispersion: -1.0,
                    ..TaskConfig::default()
                },
                "dispersion",
            ),
            (
                TaskConfig {
                    dispersion: 5.0,
                    ..TaskConfig::default()
                },
                "dispersion",
            ),
            (
                TaskConfig {
                    control_rate: 0.0,
                    ..TaskConfig::default()
                },
                "control_rate",
            ),
            (
                TaskConfig {
                    substeps: 0,
                    ..TaskConfig::default()
                },
                "substeps",
            ),
            (
                TaskConfig {
                    substeps: 1,
                    ..TaskConfig::default()
                },
                "substeps",
            ),
            (
                TaskConfig {
                    start_distance: 100.0,
                    dispersion: 3.0,
                    ..TaskConfig::default()
                },
                "start_distance",
            ),
            (
                TaskConfig {
                    start_distance: 5.0,
                    ..TaskConfig::default()
                },
                "start_distance",
            ),
        ];
        for (config, name) in cases {
            assert_eq!(
                field_of(LandingTask::new(config.clone()).unwrap_err()),
                name,
                "{config:?}"
            );
        }
        assert_eq!(default_substeps(50.0), 2);
        assert_eq!(default_substeps(100.0), 1);
        assert_eq!(default_substeps(30.0), 4);
    }

    #[test]
    fn infeasible_glide_slope_names_the_needed_value() {
        // 12 m/s: no steady descent steeper than about 3.2 deg exists.
        let config = TaskConfig {
            approach_speed: 12.0,
            glide_slope: 5f64.to_radians(),
            ..TaskConfig::default()
        };
        let e = LandingTask::new(config).unwrap_err();
        let text = e.to_string();
        assert!(text.contains("glide_slope"), "{text}");
        assert!(text.contains("steepest"), "{text}");
        let model = SixDof::new(Airframe::zagi());
        let g = steepest_glide_slope(&model, 12.0).unwrap().to_degrees();
        assert!((2.5..4.0).contains(&g), "steepest at 12 m/s: {g} deg");
        let g13 = steepest_glide_slope(&model, 13.0).unwrap().to_degrees();
        assert!(g13 > 4.0, "the default 4 deg at 13 m/s must trim ({g13})");
        let slow = TaskConfig {
            approach_speed: 6.0,
            glide_slope: 2f64.to_radians(),
            wind_speed: (0.0, 2.0),
            ..TaskConfig::default()
        };
        assert_eq!(field_of(LandingTask::new(slow).unwrap_err()), "approach_speed");
    }

    #[test]
    fn step_rules() {
        let mut t = task(TaskConfig::default());
        let mut obs = [0f32; OBSERVATION_SIZE];
        assert_eq!(field_of(t.step(&[0.0; 3], &mut obs).unwrap_err()), "reset");
        t.reset(1, &mut obs).unwrap();
        assert_eq!(
            field_of(t.step(&[f64::NAN, 0.0, 0.0], &mut obs).unwrap_err()),
            "action.delta_e"
        );
        assert_eq!(
            field_of(t.step(&[0.0, 0.0, f64::INFINITY], &mut obs).unwrap_err()),
            "action.delta_t"
        );
        assert_eq!(field_of(LandingTask::check_action(&[0.0; 2]).unwrap_err()), "action");
        // A nose-down dive ends the episode with a stated reason, and no more steps.
        let mut ended = None;
        for _ in 0..3000 {
            if t.step(&[1.0, 0.0, 1.0], &mut obs).unwrap().terminated {
                ended = t.end().copied();
                break;
            }
        }
        let e = ended.expect("a full-down dive ends");
        assert!(matches!(e.outcome, Outcome::Crash | Outcome::Fail), "{e:?}");
        assert!(obs.iter().all(|v| v.is_finite()));
        assert!(t.step(&[0.0; 3], &mut obs).is_err());
    }

    #[test]
    fn reward_terms() {
        let w = RewardWeights::default();
        let c = Criteria::new(8.4);
        let good = Touchdown {
            time: 0.0,
            sink_rate: 0.3,
            along_track: 5.0,
            lateral: 0.2,
            roll: 0.02,
            pitch: 0.1,
            airspeed: 10.0,
            ground_speed: 10.0,
            crab: 0.0,
            course: 0.0,
        };
        let v = touchdown::judge(&good, &c);
        assert!(v.is_good());
        let r_good = touchdown_reward(&good, &v, &w);
        let expect = 2.0 + 3.0 * 0.7 + (1.0 - 0.1) + (1.0 - 0.25) + (1.0 - 0.02 / 10f64.to_radians()) + 10.0;
        assert_relative_eq!(r_good, expect, epsilon = 1e-12);
        let hard = Touchdown { sink_rate: 1.8, ..good };
        let v = touchdown::judge(&hard, &c);
        assert!(!v.is_success());
        let r_hard = touchdown_reward(&hard, &v, &w);
        assert!(r_hard < r_good - 10.0 && r_hard > w.crash, "{r_hard}");
        // Potential: zero on the path at the approach speed, negative off it, bounded.
        let glide = GlidePath {
            h_aim: 0.0,
            tan_slope: 0.07,
        };
        let on = Flight {
            x: -100.0,
            h: 7.0,
            va: 13.0,
            ..Flight::default()
        };
        assert_relative_eq!(potential(&on, &glide, 13.0, &w), 0.0, epsilon = 1e-12);
        let off = Flight { h: 12.0, y: 10.0, ..on };
        assert_relative_eq!(potential(&off, &glide, 13.0, &w), -2.0, epsilon = 1e-12);
        // A NaN error saturates its term.
        let far = Flight { h: f64::NAN, ..on };
        assert_relative_eq!(potential(&far, &glide, 13.0, &w), -4.0);
    }

    #[test]
    fn outcome_logic_of_touchdowns() {
        let t = task(TaskConfig::default());
        let base = Touchdown {
            time: 0.0,
            sink_rate: 0.3,
            along_track: 5.0,
            lateral: 0.2,
            roll: 0.02,
            pitch: 0.1,
            airspeed: 10.0,
            ground_speed: 10.0,
            crab: 0.0,
            course: 0.0,
        };
        assert_eq!(t.judged(base).outcome, Outcome::Good);
        assert_eq!(t.judged(Touchdown { sink_rate: 0.8, ..base }).outcome, Outcome::Success);
        let hard = t.judged(Touchdown { sink_rate: 1.2, ..base });
        assert_eq!((hard.outcome, hard.reason), (Outcome::Fail, "hard"));
        let crash = t.judged(Touchdown { sink_rate: 2.5, ..base });
        assert_eq!((crash.outcome, crash.reason), (Outcome::Crash, "sink"));
        let stall = t.judged(Touchdown { airspeed: 5.0, ..base });
        assert_eq!((stall.outcome, stall.reason), (Outcome::Crash, "stall"));
        let long = t.judged(Touchdown {
            along_track: 40.0,
            ..base
        });
        assert_eq!((long.outcome, long.reason), (Outcome::Fail, "long"));
        for o in Outcome::ALL {
            assert_eq!(Outcome::ALL[o.code() as usize], o);
        }
        assert_eq!(REASONS[reason_code("stall") as usize], "stall");
    }

    #[test]
    fn touchdown_is_judged_at_the_interpolated_instant() {
        // Calm, no dispersion, throttle cut and a slightly nose-up elevator from the trim:
        // the aircraft glides into the ground; the record is at h = 0 exactly.
        let calm = TaskConfig {
            dispersion: 0.0,
            wind_speed: (0.0, 0.0),
            turbulence: Turbulence::None,
            ..TaskConfig::default()
        };
        let mut t = task(calm);
        let mut obs = [0f32; OBSERVATION_SIZE];
        t.reset(0, &mut obs).unwrap();
        let mut a = controls_to_action(&t.trim().controls, &t.config().airframe);
        a[0] += 0.01;
        let mut steps = 0;
        while !t.step(&a, &mut obs).unwrap().terminated {
            steps += 1;
            assert!(steps < 5000);
        }
        let e = *t.end().unwrap();
        assert!(e.touched_down, "{e:?}");
        assert_relative_eq!(t.flight().h, 0.0, epsilon = 1e-9);
        assert!(obs[2].abs() < 1e-6);
        assert_relative_eq!(e.figures.sink_rate, -t.flight().h_dot, epsilon = 1e-12);
        assert!(e.figures.time > 0.0 && e.figures.time < steps as f64 * 0.02 + 0.02);
    }

    /// Runs the reference autopilots on `config` from the observation alone (observation →
    /// [`decode_observation`] → landing guidance and autopilot → [`controls_to_action`]) and
    /// tallies the outcomes of `episodes` seeds per controller.
    fn autopilot_outcomes(
        config: &TaskConfig,
        episodes: u64,
    ) -> Vec<(String, std::collections::BTreeMap<String, usize>)> {
        use crate::control::autopilot::{AnyAutopilot, Autopilot, ControllerKind};
        use crate::guidance::landing::LandingGuidance;
        let dt = 1.0 / config.control_rate;
        let mut t = task(config.clone());
        let target = TrimTarget::straight(config.approach_speed, -config.glide_slope);
        let mut result = Vec::new();
        for kind in [ControllerKind::Pid, ControllerKind::Lqr] {
            let mut autopilot = AnyAutopilot::new(kind, &t.model, &target, dt).unwrap();
            let mut guidance = LandingGuidance::new(config.guidance()).unwrap();
            let mut tally = std::collections::BTreeMap::new();
            for seed in 0..episodes {
                let mut obs = [0f32; OBSERVATION_SIZE];
                t.reset(seed, &mut obs).unwrap();
                autopilot.reset();
                guidance.reset();
                for k in 0..3000 {
                    let f = decode_observation(&obs, k as f64 * dt).unwrap();
                    let u = autopilot.update(&f, &guidance.update(&f));
                    if t.step(&controls_to_action(&u, &config.airframe), &mut obs)
                        .unwrap()
                        .terminated
                    {
                        break;
                    }
                }
                let key = t
                    .end()
                    .map_or("flying".to_string(), |e| format!("{}/{}", e.outcome.name(), e.reason));
                *tally.entry(key).or_insert(0) += 1;
            }
            result.push((format!("{kind:?}"), tally));
        }
        result
    }

    /// The chain a reference policy uses works: in steady wind (no turbulence) from the
    /// trimmed start, both autopilots land every episode from the observation alone.
    #[test]
    fn reference_autopilots_land_from_the_observation() {
        let config = TaskConfig {
            dispersion: 0.0,
            turbulence: Turbulence::None,
            ..TaskConfig::default()
        };
        for (kind, tally) in autopilot_outcomes(&config, 6) {
            let ok = tally.get("success/success").copied().unwrap_or(0) + tally.get("good/good").copied().unwrap_or(0);
            assert_eq!(ok, 6, "{kind}: {tally:?}");
        }
    }

    /// Not a test: `cargo test --release --lib landing::tests::autopilot_outcomes_by_condition
    /// -- --ignored --nocapture` prints the outcomes of both autopilots under each source of
    /// difficulty (start dispersion, steady wind, turbulence), 20 seeds each.
    #[test]
    #[ignore]
    fn autopilot_outcomes_by_condition() {
        let quiet = TaskConfig {
            dispersion: 0.0,
            wind_speed: (0.0, 0.0),
            turbulence: Turbulence::None,
            ..TaskConfig::default()
        };
        let conditions = [
            ("calm", quiet.clone()),
            (
                "dispersion",
                TaskConfig {
                    dispersion: 1.0,
                    ..quiet.clone()
                },
            ),
            (
                "wind",
                TaskConfig {
                    wind_speed: (0.0, 4.0),
                    ..quiet.clone()
                },
            ),
            (
                "light turbulence",
                TaskConfig {
                    turbulence: Turbulence::Light,
                    ..quiet.clone()
                },
            ),
            ("default", TaskConfig::default()),
        ];
        for (name, config) in conditions {
            for (kind, tally) in autopilot_outcomes(&config, 20) {
                println!("{name:16} {kind}: {tally:?}");
            }
        }
    }
}
