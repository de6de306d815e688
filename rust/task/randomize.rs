//! Domain randomization: a seeded variation of the plant drawn at every reset, for training
//! policies that tolerate the airframe they were not designed on and for evaluating them on
//! held-out plants.
//!
//! Each item is multiplied by its own independent draw U(1 − w, 1 + w), w the item's
//! relative half-width ([`Randomization`]):
//!
//! | item (`w` field, default) | what is multiplied |
//! |---|---|
//! | `airframe` (0.10) | every aerodynamic coefficient of the model's forces and moments ([`AERODYNAMIC_COEFFICIENTS`]) |
//! | `mass_inertia` (0.10) | m, J_x, J_y, J_z, J_xz ([`MASS_INERTIA`]) |
//! | `actuators` (0.30) | servo ω0, servo rate limit, throttle τ_t ([`ACTUATOR_ITEMS`]; only with actuators) |
//!
//! and `sensors` (default 0) is the probability that the episode flies the typical sensor
//! suite instead of the configured one; `action_delay` (default 0, a whole number ≤ 5)
//! adds 0 … that many control steps of transport delay, uniformly. The aerodynamic
//! coefficients are the C_* fields that enter the forces and moments (lift, drag, pitch, side force, roll, yaw: their
//! values at zero and their α, β, rate and control derivatives), the propeller's C_prop and
//! the Oswald factor e (the induced part of the drag polar, k = 1/(π e AR); for a
//! polynomial drag law its α² term, by the inverse factor); C_Dα and C_Dp
//! are left out because the model's forces do not use them (the quadratic polar replaces
//! them), as are the geometry, ρ, g, the motor constants, the stall blending and the elevon
//! limit. A coefficient that is zero stays zero, and since every multiplier is positive
//! (w ≤ 0.5) no derivative changes sign.
//!
//! **Stream.** The draw comes from the episode's seed on its own ChaCha8 stream
//! ([`RANDOMIZE_STREAM`]; [`crate::task::start`] draws on stream 0), in a fixed order
//! (coefficients, mass and inertia, actuators, sensors, then the added delay, drawn only
//! when its bound is above zero), every other item drawn whatever its width: a seed gives
//! the same wind, gusts and start dispersion with randomization on as off, and the same
//! multiplier draws whatever the other items' widths.
//!
//! **Redraws.** The episode starts on the trim of its airframe, and not every draw trims
//! the approach: the book's propeller is near the top of its throttle on the realistic
//! plant's descent, and near zero (braking) on the ideal plant's, so a draw with more drag
//! or less thrust can need δt > 1 or < 0. Such a draw is replaced by the next one of the
//! same stream, up to [`MAX_DRAWS`] draws ([`vary`]); the plants flown are then the uniform
//! draws given that they trim. With the default widths on the default approach (13 m/s,
//! 4°) 0.04 % of the first draws are redrawn on the realistic plant and about 31 % on the
//! ideal one (a few % on the realistic plant at ±20 %).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::analysis::trim::{trim_six_dof, SixDofTrim, TrimTarget};
use crate::dynamics::actuators::ActuatorConfig;
use crate::dynamics::models::six_dof::SixDof;
use crate::dynamics::params::{Airframe, DragModel};
use crate::error::{require_finite, Error, Result};
use crate::names::settings;
use crate::task::plant::{PlantConfig, SensorSuite};

/// The ChaCha8 stream of the reset seed that the plant variation is drawn from.
pub const RANDOMIZE_STREAM: u64 = 1;

/// The most draws [`vary`] makes for a plant that trims the approach before it gives up:
/// on the ideal plant, where about 31 % of the default draws do not trim, 32 draws all fail
/// with a probability of about 1e-16.
pub const MAX_DRAWS: usize = 32;

/// The largest relative half-width of the airframe and mass/inertia draws: every multiplier
/// stays at or above 0.5, so no coefficient changes sign and no mass or inertia vanishes.
pub const MAX_AIRFRAME_WIDTH: f64 = 0.5;
/// The largest relative half-width of the actuator draw: the servos and the motor stay at
/// or above 0.4 of their nominal speed.
pub const MAX_ACTUATOR_WIDTH: f64 = 0.6;
/// The most control steps of transport delay the `action_delay` draw may add (100 ms at
/// the default 50 Hz).
pub const MAX_ACTION_DELAY_DRAW: f64 = 5.0;

/// The airframe fields the `airframe` width multiplies, in draw order (see the module docs).
pub const AERODYNAMIC_COEFFICIENTS: [&str; 28] = [
    "c_prop",
    "oswald",
    "c_l_0",
    "c_l_alpha",
    "c_l_q",
    "c_l_delta_e",
    "c_d_0",
    "c_d_q",
    "c_d_delta_e",
    "c_m_0",
    "c_m_alpha",
    "c_m_q",
    "c_m_delta_e",
    "c_y_0",
    "c_y_beta",
    "c_y_p",
    "c_y_r",
    "c_y_delta_a",
    "c_ell_0",
    "c_ell_beta",
    "c_ell_p",
    "c_ell_r",
    "c_ell_delta_a",
    "c_n_0",
    "c_n_beta",
    "c_n_p",
    "c_n_r",
    "c_n_delta_a",
];

/// The airframe fields the `mass_inertia` width multiplies, in draw order.
pub const MASS_INERTIA: [&str; 5] = ["mass", "jx", "jy", "jz", "jxz"];

/// The actuator fields the `actuators` width multiplies, in draw order
/// ([`ActuatorConfig`] names).
pub const ACTUATOR_ITEMS: [&str; 3] = ["natural_frequency", "rate_limit", "throttle_time_constant"];

/// The relative half-widths of the draw and the typical-sensor probability.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Randomization {
    /// Half-width of the aerodynamic-coefficient multipliers, in [0, 0.5].
    pub airframe: f64,
    /// Half-width of the mass and inertia multipliers, in [0, 0.5].
    pub mass_inertia: f64,
    /// Half-width of the servo ω0, rate-limit and throttle-lag multipliers, in [0, 0.6].
    pub actuators: f64,
    /// Probability of flying the typical sensors instead of the configured ones, in [0, 1].
    pub sensors: f64,
    /// The most control steps of transport delay added to the configured `action_delay`,
    /// a whole number in [0, 5]: each episode adds 0 … this many, uniformly.
    pub action_delay: f64,
}

impl Default for Randomization {
    /// ±10 % on the derivatives and on mass and inertia (a usual identification
    /// uncertainty), ±30 % on the servos and motor (the spread between hobby servos), the
    /// configured sensors and transport delay always (`docs/plant.md`).
    fn default() -> Self {
        Randomization {
            airframe: 0.10,
            mass_inertia: 0.10,
            actuators: 0.30,
            sensors: 0.0,
            action_delay: 0.0,
        }
    }
}

settings!(
    /// The field names, in [`Randomization::values`] order.
    Randomization, "randomize", "field": airframe, mass_inertia, actuators, sensors, action_delay
);

impl Randomization {
    /// No variation: every width and the sensors' probability zero, so every draw is the
    /// configured plant exactly.
    pub const NONE: Randomization = Randomization {
        airframe: 0.0,
        mass_inertia: 0.0,
        actuators: 0.0,
        sensors: 0.0,
        action_delay: 0.0,
    };

    /// Every field finite and in its range; errors name `randomize.<field>`.
    pub fn validate(&self) -> Result<()> {
        let limits = [
            MAX_AIRFRAME_WIDTH,
            MAX_AIRFRAME_WIDTH,
            MAX_ACTUATOR_WIDTH,
            1.0, // a probability
            MAX_ACTION_DELAY_DRAW,
        ];
        for ((name, value), hi) in self.values().into_iter().zip(limits) {
            let field = format!("randomize.{name}");
            require_finite(&field, value)?;
            if !(0.0..=hi).contains(&value) {
                return Err(Error::invalid(field, format!("must lie in [0, {hi}], got {value}")));
            }
        }
        if self.action_delay.fract() != 0.0 {
            return Err(Error::invalid(
                "randomize.action_delay",
                format!("must be a whole number of control steps, got {}", self.action_delay),
            ));
        }
        Ok(())
    }

    /// [`Randomization::validate`], and that the extreme draws of this `airframe` and
    /// `actuators` stay valid: the inertia tensor positive definite with J_x, J_z at their
    /// lowest and J_xz at its highest, and the servo ω0 at its highest within the
    /// actuators' bound. A reset then never draws a plant that fails validation.
    pub fn validate_for(&self, airframe: &Airframe, actuators: Option<&ActuatorConfig>) -> Result<()> {
        self.validate()?;
        let (lo, hi) = (1.0 - self.mass_inertia, 1.0 + self.mass_inertia);
        let (jx_jz, jxz2) = (
            lo * lo * airframe.jx * airframe.jz,
            hi * hi * airframe.jxz * airframe.jxz,
        );
        if jx_jz <= jxz2 {
            return Err(Error::invalid(
                "randomize.mass_inertia",
                format!(
                    "±{} can make the inertia tensor of this airframe indefinite: jx*jz can fall to {jx_jz:e}, jxz^2 rise to {jxz2:e}",
                    self.mass_inertia
                ),
            ));
        }
        if let Some(a) = actuators {
            let fastest = ActuatorConfig {
                natural_frequency: a.natural_frequency * (1.0 + self.actuators),
                ..*a
            };
            fastest
                .validate()
                .map_err(|e| Error::invalid("randomize.actuators", e.to_string()))?;
        }
        Ok(())
    }

    /// The first variation drawn for reset `seed` ([`Randomization::stream`]).
    pub fn draw(&self, seed: u64, plant: &PlantConfig) -> PlantVariation {
        self.draw_from(&mut Self::stream(seed), plant)
    }

    /// The RNG the variations of reset `seed` are drawn from: the seed's ChaCha8 on
    /// [`RANDOMIZE_STREAM`].
    pub fn stream(seed: u64) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(RANDOMIZE_STREAM);
        rng
    }

    /// The next variation of `rng`, in the module's order; the actuator multipliers are
    /// drawn but recorded as 1 when `plant` has no actuators, and the sensors are the
    /// typical ones when drawn or configured. The added delay is drawn last and only when
    /// `action_delay` is above zero, so the other draws of a seed do not depend on it.
    pub fn draw_from(&self, rng: &mut ChaCha8Rng, plant: &PlantConfig) -> PlantVariation {
        let mut factor = |w: f64| 1.0 + w * (2.0 * rng.random::<f64>() - 1.0);
        let aerodynamics = [(); AERODYNAMIC_COEFFICIENTS.len()].map(|_| factor(self.airframe));
        let mass_inertia = [(); MASS_INERTIA.len()].map(|_| factor(self.mass_inertia));
        let drawn = [(); ACTUATOR_ITEMS.len()].map(|_| factor(self.actuators));
        let typical = rng.random::<f64>() < self.sensors;
        let added_delay = if self.action_delay > 0.0 {
            rng.random_range(0..=self.action_delay as usize)
        } else {
            0
        };
        PlantVariation {
            aerodynamics,
            mass_inertia,
            actuators: if plant.actuators.is_some() {
                drawn
            } else {
                [1.0; ACTUATOR_ITEMS.len()]
            },
            typical_sensors: typical || plant.sensors == SensorSuite::Typical,
            added_delay,
        }
    }
}

/// The multipliers of one episode's plant and the sensors it flies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantVariation {
    /// One multiplier per [`AERODYNAMIC_COEFFICIENTS`] entry, in its order.
    pub aerodynamics: [f64; AERODYNAMIC_COEFFICIENTS.len()],
    /// The multipliers of [`MASS_INERTIA`], in its order.
    pub mass_inertia: [f64; MASS_INERTIA.len()],
    /// The multipliers of [`ACTUATOR_ITEMS`], in its order (1 without actuators).
    pub actuators: [f64; ACTUATOR_ITEMS.len()],
    /// Whether the episode flies the typical sensor suite (drawn, or configured).
    pub typical_sensors: bool,
    /// Control steps of transport delay drawn on top of the configured `action_delay`.
    pub added_delay: usize,
}

impl PlantVariation {
    /// Every multiplier with its field name: [`AERODYNAMIC_COEFFICIENTS`], [`MASS_INERTIA`],
    /// [`ACTUATOR_ITEMS`].
    pub fn multipliers(&self) -> impl Iterator<Item = (&'static str, f64)> + '_ {
        let names = AERODYNAMIC_COEFFICIENTS
            .iter()
            .chain(&MASS_INERTIA)
            .chain(&ACTUATOR_ITEMS);
        let values = self
            .aerodynamics
            .iter()
            .chain(&self.mass_inertia)
            .chain(&self.actuators);
        names.copied().zip(values.copied())
    }

    /// `nominal` with every drawn field multiplied.
    pub fn airframe(&self, nominal: &Airframe) -> Airframe {
        let mut af = nominal.clone();
        let others = self.aerodynamics.iter().take(1).chain(self.aerodynamics.iter().skip(2));
        for (field, k) in coefficients_mut(&mut af).into_iter().zip(others) {
            *field *= k;
        }
        // The `oswald` draw scales the induced drag by 1/k: the polar's e by k, or the
        // polynomial's α² term (its induced-drag part) by 1/k.
        let k_induced = self.aerodynamics[1];
        match &mut af.drag {
            DragModel::Polar { oswald, .. } => *oswald *= k_induced,
            DragModel::Polynomial { c_d_alpha2, .. } => *c_d_alpha2 /= k_induced,
        }
        let inertia = [&mut af.mass, &mut af.jx, &mut af.jy, &mut af.jz, &mut af.jxz];
        for (field, k) in inertia.into_iter().zip(self.mass_inertia) {
            *field *= k;
        }
        af
    }

    /// `nominal` with ω0, the rate limit and τ_t multiplied (damping ζ kept).
    pub fn actuators(&self, nominal: &ActuatorConfig) -> ActuatorConfig {
        let [w0, rate, tau] = self.actuators;
        ActuatorConfig {
            natural_frequency: nominal.natural_frequency * w0,
            rate_limit: nominal.rate_limit * rate,
            throttle_time_constant: nominal.throttle_time_constant * tau,
            ..*nominal
        }
    }

    /// The sensor suite the episode flies: the typical sensors when drawn (or configured:
    /// `typical_sensors` counts those too), the `configured` suite otherwise. (The EKF
    /// configured with a randomized plant was once replaced by the true state here.)
    pub fn sensors(&self, configured: SensorSuite) -> SensorSuite {
        if self.typical_sensors {
            SensorSuite::Typical
        } else {
            configured
        }
    }
}

/// The airframe's [`AERODYNAMIC_COEFFICIENTS`] but `oswald` (the drag form's, applied in
/// [`PlantVariation::airframe`]), in order, to multiply in place.
fn coefficients_mut(af: &mut Airframe) -> [&mut f64; AERODYNAMIC_COEFFICIENTS.len() - 1] {
    [
        &mut af.c_prop,
        &mut af.c_l_0,
        &mut af.c_l_alpha,
        &mut af.c_l_q,
        &mut af.c_l_delta_e,
        &mut af.c_d_0,
        &mut af.c_d_q,
        &mut af.c_d_delta_e,
        &mut af.c_m_0,
        &mut af.c_m_alpha,
        &mut af.c_m_q,
        &mut af.c_m_delta_e,
        &mut af.c_y_0,
        &mut af.c_y_beta,
        &mut af.c_y_p,
        &mut af.c_y_r,
        &mut af.c_y_delta_a,
        &mut af.c_ell_0,
        &mut af.c_ell_beta,
        &mut af.c_ell_p,
        &mut af.c_ell_r,
        &mut af.c_ell_delta_a,
        &mut af.c_n_0,
        &mut af.c_n_beta,
        &mut af.c_n_p,
        &mut af.c_n_r,
        &mut af.c_n_delta_a,
    ]
}

/// One episode's plant: the variation, the model of the varied airframe trimmed on the
/// approach, and the actuators and sensors it flies.
#[derive(Debug, Clone)]
pub struct VariedPlant {
    /// The draw.
    pub variation: PlantVariation,
    /// The 6-DoF model of the varied airframe.
    pub model: SixDof,
    /// The approach trim of the varied airframe.
    pub trim: SixDofTrim,
    /// The varied actuators (None: commands act at once).
    pub actuators: Option<ActuatorConfig>,
    /// The sensors the episode flies.
    pub sensors: SensorSuite,
}

/// Draws the plant of the episode with reset `seed` around `airframe` and `plant`, and
/// trims the varied airframe for `approach` (the task's straight descent). A draw that does
/// not trim (or not validate, which [`Randomization::validate_for`] rules out) is replaced
/// by the stream's next, up to [`MAX_DRAWS`] draws; then it is an error naming `randomize`.
pub fn vary(
    randomization: &Randomization,
    seed: u64,
    airframe: &Airframe,
    plant: &PlantConfig,
    approach: &TrimTarget,
) -> Result<VariedPlant> {
    let mut rng = Randomization::stream(seed);
    let mut last = None;
    for _ in 0..MAX_DRAWS {
        let variation = randomization.draw_from(&mut rng, plant);
        match fly(variation, airframe, plant, approach) {
            Ok(varied) => return Ok(varied),
            Err(e) => last = Some(e),
        }
    }
    let reason = last.map_or_else(String::new, |e| e.to_string());
    Err(Error::invalid(
        "randomize",
        format!(
            "none of {MAX_DRAWS} plants drawn for seed {seed} trims the {:.2} deg approach at {} m/s (the last: {reason}): narrow randomize.airframe or randomize.mass_inertia",
            -approach.gamma.to_degrees(),
            approach.va
        ),
    ))
}

/// The plant of one draw, validated and trimmed for `approach`.
fn fly(
    variation: PlantVariation,
    airframe: &Airframe,
    plant: &PlantConfig,
    approach: &TrimTarget,
) -> Result<VariedPlant> {
    let varied = variation.airframe(airframe);
    varied.validate()?;
    let actuators = plant.actuators.map(|a| variation.actuators(&a));
    if let Some(a) = &actuators {
        a.validate()?;
    }
    let model = SixDof::new(varied);
    let trim = trim_six_dof(&model, approach)?;
    Ok(VariedPlant {
        variation,
        model,
        trim,
        actuators,
        sensors: variation.sensors(plant.sensors),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::plant::Plant;

    use crate::error::field_of;

    fn realistic() -> PlantConfig {
        Plant::Realistic.config()
    }

    /// The added delay takes every whole value 0 … action_delay over the seeds, and is
    /// drawn after everything else: a seed's multipliers and sensors do not depend on it.
    #[test]
    fn the_added_delay_is_uniform_and_drawn_last() {
        let plain = Randomization::default();
        let delayed = Randomization {
            action_delay: 2.0,
            ..plain
        };
        let mut seen = [0usize; 3];
        for seed in 0..300 {
            let (a, b) = (plain.draw(seed, &realistic()), delayed.draw(seed, &realistic()));
            assert_eq!(a.added_delay, 0);
            assert_eq!(
                (a.aerodynamics, a.mass_inertia, a.actuators),
                (b.aerodynamics, b.mass_inertia, b.actuators)
            );
            assert_eq!(a.typical_sensors, b.typical_sensors);
            seen[b.added_delay] += 1;
        }
        // 100 expected each; 3 sigma of a binomial(300, 1/3) is about 25.
        assert!(seen.iter().all(|&n| (75..=125).contains(&n)), "{seen:?}");
    }

    #[test]
    fn bad_widths_name_their_field() {
        let d = Randomization::default();
        d.validate().unwrap();
        let cases = [
            ("airframe", -0.01),
            ("airframe", 0.51),
            ("airframe", f64::NAN),
            ("mass_inertia", 0.6),
            ("mass_inertia", f64::INFINITY),
            ("actuators", 0.61),
            ("actuators", -1.0),
            ("sensors", 1.01),
            ("sensors", -0.5),
            ("action_delay", 1.5),
            ("action_delay", 6.0),
            ("action_delay", -1.0),
        ];
        for (name, value) in cases {
            let mut r = d;
            r.set(name, value).unwrap();
            assert_eq!(
                field_of(r.validate().unwrap_err()),
                format!("randomize.{name}"),
                "{value}"
            );
        }
        // The bounds themselves are accepted.
        for (name, value) in [
            ("airframe", 0.5),
            ("mass_inertia", 0.0),
            ("actuators", 0.6),
            ("sensors", 1.0),
            ("action_delay", 5.0),
        ] {
            let mut r = d;
            r.set(name, value).unwrap();
            r.validate().unwrap();
        }
        assert_eq!(field_of(d.clone().set("wings", 0.1).unwrap_err()), "randomize.wings");
    }

    #[test]
    fn extreme_draws_of_a_marginal_plant_are_refused_at_construction() {
        // J_xz close to √(J_x J_z): the nominal tensor is valid, its ±30 % extremes are not.
        let af = Airframe {
            jxz: 0.9 * (0.1147f64 * 0.1712).sqrt(),
            ..Airframe::zagi()
        };
        af.validate().unwrap();
        let r = Randomization {
            mass_inertia: 0.3,
            ..Randomization::default()
        };
        assert_eq!(
            field_of(r.validate_for(&af, None).unwrap_err()),
            "randomize.mass_inertia"
        );
        // A servo at 700 rad/s can be drawn past the 1000 rad/s bound at ±60 %.
        let fast = ActuatorConfig {
            natural_frequency: 700.0,
            ..ActuatorConfig::pyfly()
        };
        let r = Randomization {
            actuators: 0.6,
            ..Randomization::default()
        };
        assert_eq!(
            field_of(r.validate_for(&Airframe::zagi(), Some(&fast)).unwrap_err()),
            "randomize.actuators"
        );
        // The Zagi's extremes at the widest setting are fine.
        let widest = Randomization {
            airframe: 0.5,
            mass_inertia: 0.5,
            actuators: 0.6,
            sensors: 1.0,
            action_delay: MAX_ACTION_DELAY_DRAW,
        };
        widest
            .validate_for(&Airframe::zagi(), Some(&ActuatorConfig::pyfly()))
            .unwrap();
    }

    #[test]
    fn draws_are_deterministic_differ_between_seeds_and_keep_their_stream_order() {
        let r = Randomization::default();
        let plant = realistic();
        assert_eq!(r.draw(5, &plant), r.draw(5, &plant));
        assert_ne!(r.draw(5, &plant), r.draw(6, &plant));
        // Each item's draw does not depend on the other items' widths.
        let narrow = Randomization {
            airframe: 0.0,
            actuators: 0.0,
            ..r
        };
        assert_eq!(narrow.draw(5, &plant).mass_inertia, r.draw(5, &plant).mass_inertia);
        // Not the start's stream: the first multiplier is not the start's first number.
        let mut start = ChaCha8Rng::seed_from_u64(5);
        let first = 1.0 + r.airframe * (2.0 * start.random::<f64>() - 1.0);
        assert_ne!(r.draw(5, &plant).aerodynamics[0], first);
    }

    #[test]
    fn zero_widths_draw_exactly_the_nominal_plant() {
        let plant = realistic();
        for seed in 0..50 {
            let v = Randomization::NONE.draw(seed, &plant);
            assert!(v.multipliers().all(|(_, k)| k == 1.0), "{v:?}");
            assert!(!v.typical_sensors);
            assert_eq!(v.airframe(&Airframe::zagi()), Airframe::zagi());
            assert_eq!(v.actuators(&ActuatorConfig::pyfly()), ActuatorConfig::pyfly());
        }
    }

    /// Over 2000 draws each multiplier is U(1 − w, 1 + w): mean within 4 standard errors
    /// of 1, standard deviation w/√3 within 5 %, every draw inside the bounds and the
    /// extremes near them; the sensors' share within 4 standard errors of its probability.
    #[test]
    fn multipliers_are_uniform_and_the_sensors_share_matches_its_probability() {
        let r = Randomization {
            sensors: 0.3,
            ..Randomization::default()
        };
        let plant = realistic();
        let n = 2000;
        let draws: Vec<PlantVariation> = (0..n).map(|s| r.draw(s, &plant)).collect();
        let names: Vec<&str> = draws[0].multipliers().map(|(name, _)| name).collect();
        for (i, name) in names.iter().enumerate() {
            let w = if i < AERODYNAMIC_COEFFICIENTS.len() {
                r.airframe
            } else if i < AERODYNAMIC_COEFFICIENTS.len() + MASS_INERTIA.len() {
                r.mass_inertia
            } else {
                r.actuators
            };
            let x: Vec<f64> = draws.iter().map(|d| d.multipliers().nth(i).unwrap().1).collect();
            let mean = x.iter().sum::<f64>() / n as f64;
            let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
            let expected_sd = w / 3f64.sqrt();
            assert!(
                (mean - 1.0).abs() < 4.0 * expected_sd / (n as f64).sqrt(),
                "{name}: mean {mean}"
            );
            assert!(
                (sd / expected_sd - 1.0).abs() < 0.05,
                "{name}: sd {sd} vs {expected_sd}"
            );
            let (lo, hi) = x
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
            assert!(lo >= 1.0 - w && hi <= 1.0 + w, "{name}: [{lo}, {hi}]");
            assert!(lo < 1.0 - 0.99 * w && hi > 1.0 + 0.99 * w, "{name}: [{lo}, {hi}]");
        }
        let share = draws.iter().filter(|d| d.typical_sensors).count() as f64 / n as f64;
        assert!((share - 0.3).abs() < 4.0 * (0.3f64 * 0.7 / n as f64).sqrt(), "{share}");
    }

    #[test]
    fn the_varied_airframe_multiplies_the_listed_fields_only() {
        let r = Randomization::default();
        let nominal = Airframe::zagi();
        let v = r.draw(3, &realistic());
        let varied = v.airframe(&nominal);
        varied.validate().unwrap();
        let (before, after) = (nominal.numeric_fields(), varied.numeric_fields());
        let multipliers: Vec<(&str, f64)> = v.multipliers().collect();
        for ((name, x0), (_, x1)) in before.into_iter().zip(after) {
            // The polar's e is the `oswald` draw.
            let drawn = name.strip_prefix("drag.").unwrap_or(&name);
            match multipliers.iter().find(|(n, _)| *n == drawn) {
                Some((_, k)) => assert_eq!(x1, x0 * k, "{name}"),
                None => assert_eq!(x1, x0, "{name} is not drawn"),
            }
        }
        assert_eq!(varied.deflection_drag, nominal.deflection_drag);
        // On a polynomial drag law the `oswald` draw divides the α² term.
        let x8 = v.airframe(&Airframe::x8());
        let (DragModel::Polynomial { c_d_alpha2: a0, .. }, DragModel::Polynomial { c_d_alpha2: a1, .. }) =
            (Airframe::x8().drag, x8.drag)
        else {
            panic!("the X8's drag is a polynomial")
        };
        assert_eq!(a1, a0 / v.aerodynamics[1]);
        let a = v.actuators(&ActuatorConfig::pyfly());
        assert_eq!(a.damping, ActuatorConfig::pyfly().damping);
        assert_eq!(a.rate_limit, ActuatorConfig::pyfly().rate_limit * v.actuators[1]);
        // Without actuators nothing of theirs is varied; typical sensors configured are flown.
        let ideal = PlantConfig {
            sensors: SensorSuite::Typical,
            ..Plant::Ideal.config()
        };
        let v = r.draw(3, &ideal);
        assert_eq!(v.actuators, [1.0; 3]);
        assert_eq!(v.sensors(ideal.sensors), SensorSuite::Typical);
        // The EKF configured is flown unless the typical sensors are drawn.
        let ekf = PlantConfig {
            sensors: SensorSuite::Ekf,
            ..Plant::Realistic.config()
        };
        let none_drawn = Randomization { sensors: 0.0, ..r };
        assert_eq!(none_drawn.draw(3, &ekf).sensors(ekf.sensors), SensorSuite::Ekf);
        let always_drawn = Randomization { sensors: 1.0, ..r };
        assert_eq!(always_drawn.draw(3, &ekf).sensors(ekf.sensors), SensorSuite::Typical);
    }

    /// Every plant flown trims the approach: a first draw that does not (seed 239's needs
    /// δt > 1 on the realistic plant) is replaced by the stream's next, deterministically;
    /// an approach that no draw trims is an error naming `randomize`.
    #[test]
    fn a_draw_that_does_not_trim_is_redrawn() {
        let r = Randomization::default();
        let approach = TrimTarget::straight(13.0, -4f64.to_radians());
        let nominal = crate::task::approach::realistic_airframe(Airframe::zagi());
        let plant = realistic();
        for seed in 0..100 {
            let p = vary(&r, seed, &nominal, &plant, &approach).unwrap();
            assert!(p.trim.residual < 1e-6, "seed {seed}: {}", p.trim.residual);
            assert_eq!(p.variation, r.draw(seed, &plant), "seed {seed}: the first draw trims");
        }
        let first = r.draw(239, &plant);
        let e = trim_six_dof(&SixDof::new(first.airframe(&nominal)), &approach).unwrap_err();
        assert!(
            matches!(&e, Error::TrimInfeasible { limit, .. } if limit == "delta_t"),
            "{e}"
        );
        let p = vary(&r, 239, &nominal, &plant, &approach).unwrap();
        assert_ne!(p.variation, first);
        let mut stream = Randomization::stream(239);
        r.draw_from(&mut stream, &plant);
        assert_eq!(
            p.variation,
            r.draw_from(&mut stream, &plant),
            "the stream's second draw"
        );
        assert_eq!(
            vary(&r, 239, &nominal, &plant, &approach).unwrap().variation,
            p.variation
        );
        // An approach below every drawn airframe's stall is an error naming randomize.
        let slow = TrimTarget::straight(6.0, -4f64.to_radians());
        let e = vary(&r, 0, &nominal, &plant, &slow).unwrap_err();
        assert_eq!(field_of(e.clone()), "randomize");
        assert!(e.to_string().contains("alpha_stall"), "{e}");
    }
}
