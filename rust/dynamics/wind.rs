//! Steady wind plus Dryden turbulence.
//!
//! The wind acting on the airframe is a steady part, given in NED axes, plus gusts given in
//! body axes (thesis eqs. 2.73–2.77). The air-relative velocity in body axes is
//! `v_a = v_body − R_bIᵀ w_steady − w_gust`; that subtraction is the caller's job, this
//! module only produces `w_steady` ([`Wind`]) and `w_gust` ([`DrydenGusts`]).
//!
//! # Forming filters
//!
//! The gusts are white noise of unit intensity passed through the MIL-F-8785C forming
//! filters (the form used by the MathWorks "Dryden Wind Turbulence Model" block and by
//! JSBSim), with `V` the airspeed and `T = L / V`:
//!
//! ```text
//! H_u(s) = σ_u √(2 L_u / (π V)) · 1 / (1 + T_u s)
//! H_v(s) = σ_v √(L_v / (π V))   · (1 + √3 T_v s) / (1 + T_v s)²
//! H_w(s) = σ_w √(L_w / (π V))   · (1 + √3 T_w s) / (1 + T_w s)²
//! ```
//!
//! Their outputs are stationary with standard deviations σ_u, σ_v, σ_w and autocorrelations
//!
//! ```text
//! R_u(τ) = σ_u² e^{−τ/T_u}
//! R_v(τ) = σ_v² (1 − τ/(2 T_v)) e^{−τ/T_v}      (and the same for w)
//! ```
//!
//! Beard & McLain (eq. 4.20) print the same filter shapes with another gain normalization;
//! [`GustModel::Beard`] here selects only their σ and L (Table 4.1), the filters are the
//! ones above. The statistics, not the printed gains, are what the tests check.
//!
//! # Exact discretization with normalized states
//!
//! Feeding one N(0,1) draw per step into a continuous filter without the `1/√Δt` scaling
//! is the classic bug that makes gusts ~10× too weak at Δt = 0.01 s. Instead each channel is
//! written in dimensionless time `s = t / T` with states of unit stationary variance, and
//! advanced by the exact transition of the linear SDE over `Δs = Δt / T`:
//!
//! * u (first order, Ornstein–Uhlenbeck): `x⁺ = e^{−Δs} x + √(1 − e^{−2Δs}) n`,
//!   output `σ_u x`.
//! * v and w (second order): `z'' + 2 z' + z = 2 ξ(s)` with unit-intensity white noise ξ,
//!   whose stationary covariance of `(z, z')` is the identity. The transition is
//!   `Φ(Δs) = e^{−Δs} [[1 + Δs, Δs], [−Δs, 1 − Δs]]` and the innovation covariance is
//!   `Q_d = I − Φ Φᵀ`:
//!
//!   ```text
//!   Q11 = 1 − e^{−2Δs} (1 + 2Δs + 2Δs²)
//!   Q12 = 2 Δs² e^{−2Δs}
//!   Q22 = 1 − e^{−2Δs} (1 − 2Δs + 2Δs²)
//!   ```
//!
//!   The innovation is the 2×2 Cholesky factor of `Q_d` times two N(0,1) draws, and the
//!   output is `(σ/2)(z + √3 z')`, which has variance σ² and the Dryden correlation above.
//!
//! Because the states are normalized, σ and L can change every step (the airspeed and the
//! altitude vary during a landing) without a start-up or switching transient: the states
//! keep unit variance whatever `Δs` is, and only the output gain and the correlation time
//! move. The discretization is exact, so the statistics do not depend on the step size.
//!
//! # Intensities and scale lengths
//!
//! MIL-F-8785C low-altitude model ([`GustModel::MilF8785c`], the default), with h in feet
//! clipped to [10, 1000] ft and W20 the wind speed at 20 ft (15/30/45 kt for
//! light/moderate/severe):
//!
//! ```text
//! σ_w = 0.1 W20,   σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4
//! L_w = h,         L_u = L_v = h / (0.177 + 0.000823 h)^1.2
//! ```
//!
//! Above 1000 ft the parameters stay at their 1000 ft values: the medium/high-altitude
//! model of the specification is out of scope for a landing task, and holding the values
//! keeps the parameters continuous.
//!
//! Beard & McLain, *Small Unmanned Aircraft* (2012), Table 4.1 ([`GustModel::Beard`]):
//! light turbulence at 50 m has `L_u = L_v = 200 m`, `L_w = 50 m`, `σ_u = σ_v = 1.06 m/s`,
//! `σ_w = 0.7 m/s`; at 600 m `L = 533 m` and `σ = 1.5 m/s` on all axes; moderate doubles
//! every σ. σ and L are interpolated linearly in altitude between 50 m and 600 m and held
//! outside. The table has no "severe" row; severe is defined here as 3× the light σ, the
//! 15 : 30 : 45 kt ratio of MIL-F-8785C.
//!
//! Sources: MIL-F-8785C §3.7 (1980); MIL-HDBK-1797; MathWorks, "Dryden Wind Turbulence
//! Model (Continuous)"; R. Beard and T. McLain, *Small Unmanned Aircraft: Theory and
//! Practice*, §4.4.

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::error::{require_finite, require_positive, Error, Result};
use crate::names::named_enum;

/// Metres per foot.
const FT: f64 = 0.3048;
/// Metres per second per knot.
const KT: f64 = 0.514444;
/// Airspeed floor for the filter time constants, m/s. The Dryden filters have `T = L / V`,
/// which is undefined at V = 0 (the frozen-turbulence hypothesis maps space to time through
/// V); on the ground or in a hover-like state the gusts simply evolve at 1 m/s.
const MIN_AIRSPEED: f64 = 1.0;
/// Below this `2Δs` the Q11 entry is summed as a series: its closed form loses digits to
/// cancellation because Q11 ≈ (4/3) Δs³. At the switch the closed form is still good to
/// ~1e-12 relative, and the series needs only ten terms for 1e-17.
const Q11_SERIES_LIMIT: f64 = 0.1;
/// `1/k!` for k = 3..=12, the Q11 series coefficients.
const INV_FACTORIALS_3: [f64; 10] = [
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5040.0,
    1.0 / 40320.0,
    1.0 / 362880.0,
    1.0 / 3628800.0,
    1.0 / 39916800.0,
    1.0 / 479001600.0,
];
/// Largest series [`gust_series`] builds (24 bytes a sample, ~1.2 GB), so a typo in
/// `duration` or `dt` fails cleanly instead of aborting on allocation.
const MAX_SERIES_SAMPLES: f64 = 5.0e7;

/// Turbulence intensity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Turbulence {
    /// No gusts: every σ is zero.
    #[default]
    None,
    /// Light (MIL-F-8785C W20 = 15 kt).
    Light,
    /// Moderate (W20 = 30 kt).
    Moderate,
    /// Severe (W20 = 45 kt).
    Severe,
}

named_enum! {
    /// Every level, calmest first.
    Turbulence, from_str: by_name_ignoring_case("turbulence", "level") {
        None => "none",
        Light => "light",
        Moderate => "moderate",
        Severe => "severe",
    }
}

impl Turbulence {
    /// σ multiplier relative to light turbulence (the 15 : 30 : 45 kt ratio).
    fn scale(self) -> f64 {
        match self {
            Turbulence::None => 0.0,
            Turbulence::Light => 1.0,
            Turbulence::Moderate => 2.0,
            Turbulence::Severe => 3.0,
        }
    }
}

/// Which table of intensities and scale lengths to use. The forming filters are the
/// MIL-F-8785C ones in both cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GustModel {
    /// MIL-F-8785C low-altitude model: σ and L shrink towards the ground.
    #[default]
    MilF8785c,
    /// Beard & McLain Table 4.1, interpolated between 50 m and 600 m.
    Beard,
}

named_enum! {
    /// Every table.
    GustModel, from_str: by_name_ignoring_case("model", "gust model") {
        MilF8785c => "mil-f-8785c",
        Beard => "beard",
    }
}

/// Gust intensities (m/s) and scale lengths (m) on the three body axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GustParams {
    /// Longitudinal gust standard deviation, m/s.
    pub sigma_u: f64,
    /// Lateral gust standard deviation, m/s.
    pub sigma_v: f64,
    /// Vertical gust standard deviation, m/s.
    pub sigma_w: f64,
    /// Longitudinal scale length, m.
    pub l_u: f64,
    /// Lateral scale length, m.
    pub l_v: f64,
    /// Vertical scale length, m.
    pub l_w: f64,
}

/// σ and L for `turbulence` under `model` at `altitude` (m above ground).
///
/// Altitudes below the model's floor (10 ft for MIL-F-8785C, 50 m for Beard) are clipped to
/// it, altitudes above its ceiling (1000 ft, 600 m) held at the ceiling's values. The scale
/// lengths do not depend on the intensity; [`Turbulence::None`] gives σ = 0 with the light
/// scale lengths. A NaN altitude gives NaN parameters.
pub fn gust_params(turbulence: Turbulence, model: GustModel, altitude: f64) -> GustParams {
    params_at_clipped(turbulence, model, clipped_altitude(model, altitude))
}

/// The altitude (m) after the model's clipping; the parameters depend on nothing else, which
/// lets [`DrydenGusts`] skip recomputing them while it is unchanged (e.g. below 10 ft).
#[inline]
fn clipped_altitude(model: GustModel, altitude: f64) -> f64 {
    match model {
        GustModel::MilF8785c => altitude.clamp(10.0 * FT, 1000.0 * FT),
        GustModel::Beard => altitude.clamp(50.0, 600.0),
    }
}

fn params_at_clipped(turbulence: Turbulence, model: GustModel, altitude: f64) -> GustParams {
    let k = turbulence.scale();
    match model {
        GustModel::MilF8785c => {
            let h = altitude / FT;
            // Light W20 = 15 kt; the intensity scales W20 by 1/2/3.
            let sigma_w = 0.1 * 15.0 * KT * k;
            let r = 0.177 + 0.000823 * h;
            let r04 = r.powf(0.4);
            let sigma_uv = sigma_w / r04;
            let l_uv = h / (r04 * r04 * r04) * FT;
            GustParams {
                sigma_u: sigma_uv,
                sigma_v: sigma_uv,
                sigma_w,
                l_u: l_uv,
                l_v: l_uv,
                l_w: h * FT,
            }
        }
        GustModel::Beard => {
            let f = (altitude - 50.0) / 550.0;
            let lerp = |low: f64, medium: f64| low + f * (medium - low);
            let sigma_uv = k * lerp(1.06, 1.5);
            let l_uv = lerp(200.0, 533.0);
            GustParams {
                sigma_u: sigma_uv,
                sigma_v: sigma_uv,
                sigma_w: k * lerp(0.7, 1.5),
                l_u: l_uv,
                l_v: l_uv,
                l_w: lerp(50.0, 533.0),
            }
        }
    }
}

/// The wind configuration: steady wind in NED axes plus the turbulence level and model.
#[derive(Debug, Clone, PartialEq)]
pub struct Wind {
    /// Steady wind velocity in NED axes (the velocity of the air mass), m/s.
    pub steady_ned: Vector3<f64>,
    /// Turbulence intensity.
    pub turbulence: Turbulence,
    /// Intensity and scale-length table.
    pub model: GustModel,
    /// Whether the turbulence also has its rotational part (p_g, q_g, r_g;
    /// [`crate::dynamics::rotational_gusts`]).
    pub rotational: bool,
}

impl Wind {
    /// A wind with the given steady part and turbulence; fails with
    /// [`Error::InvalidInput`] on `steady_ned` if any component is not finite.
    pub fn new(steady_ned: Vector3<f64>, turbulence: Turbulence, model: GustModel) -> Result<Wind> {
        for (axis, value) in ["north", "east", "down"].iter().zip(steady_ned.iter()) {
            if !value.is_finite() {
                return Err(Error::invalid(
                    "steady_ned",
                    format!("{axis} component must be finite, got {value}"),
                ));
            }
        }
        Ok(Wind {
            steady_ned,
            turbulence,
            model,
            rotational: false,
        })
    }

    /// The same wind with the rotational gusts on or off.
    pub fn with_rotational_gusts(self, rotational: bool) -> Wind {
        Wind { rotational, ..self }
    }

    /// No steady wind and no turbulence.
    pub fn calm() -> Wind {
        Wind {
            steady_ned: Vector3::zeros(),
            turbulence: Turbulence::None,
            model: GustModel::default(),
            rotational: false,
        }
    }

    /// A gust generator for this wind's turbulence level and model.
    pub fn gusts(&self, seed: u64) -> DrydenGusts {
        DrydenGusts::new(self.turbulence, self.model, seed)
    }
}

impl Default for Wind {
    fn default() -> Self {
        Wind::calm()
    }
}

/// Dryden gust generator: three forming filters in normalized, exactly discretized form
/// (see the module docs), driven by a seeded [`ChaCha8Rng`].
#[derive(Debug, Clone)]
pub struct DrydenGusts {
    turbulence: Turbulence,
    model: GustModel,
    rng: ChaCha8Rng,
    /// u-channel state, unit stationary variance.
    x_u: f64,
    /// v-channel state (z, dz/ds), identity stationary covariance.
    z_v: [f64; 2],
    /// w-channel state (z, dz/ds), identity stationary covariance.
    z_w: [f64; 2],
    /// Clipped altitude of `cached_params` (NaN: none yet). `powf` is the costliest part of a
    /// step, and near the ground the clipped altitude does not change.
    cached_altitude: f64,
    cached_params: GustParams,
}

impl DrydenGusts {
    /// A generator whose filter states are drawn from their stationary distribution (all
    /// states N(0, 1), independent), so the output is stationary from the first sample with
    /// no start-up transient. Every random number comes from a [`ChaCha8Rng`] seeded with
    /// `seed`.
    pub fn new(turbulence: Turbulence, model: GustModel, seed: u64) -> DrydenGusts {
        let mut gusts = DrydenGusts {
            turbulence,
            model,
            rng: ChaCha8Rng::seed_from_u64(seed),
            x_u: 0.0,
            z_v: [0.0; 2],
            z_w: [0.0; 2],
            cached_altitude: f64::NAN,
            cached_params: params_at_clipped(turbulence, model, f64::NAN),
        };
        gusts.draw_stationary();
        gusts
    }

    /// Restarts the generator exactly as [`DrydenGusts::new`] with the same levels and this
    /// `seed` would.
    pub fn reseed(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        self.draw_stationary();
    }

    /// The turbulence level.
    pub fn turbulence(&self) -> Turbulence {
        self.turbulence
    }

    /// The intensity and scale-length table.
    pub fn model(&self) -> GustModel {
        self.model
    }

    fn draw_stationary(&mut self) {
        self.x_u = self.normal();
        self.z_v = [self.normal(), self.normal()];
        self.z_w = [self.normal(), self.normal()];
    }

    #[inline]
    fn normal(&mut self) -> f64 {
        self.rng.sample(StandardNormal)
    }

    /// Advances the filters by `dt` seconds at airspeed `va` (m/s) and altitude `altitude`
    /// (m above ground) and returns the body-axis gust (u, v, w) in m/s.
    ///
    /// Airspeeds below 1 m/s (and NaN) are treated as 1 m/s for the time constants `L / V`,
    /// which are undefined at V = 0; altitudes are clipped as in [`gust_params`]. With
    /// [`Turbulence::None`] this returns zero and draws no random numbers. A `dt` that is not
    /// positive and finite leaves the state unchanged and returns the current output.
    /// No allocation: one `exp_m1` per distinct scale length (two for MIL-F-8785C, whose
    /// L_u = L_v), one `powf` (skipped while the clipped altitude is unchanged), at most five
    /// square roots and five normal draws.
    pub fn step(&mut self, va: f64, altitude: f64, dt: f64) -> Vector3<f64> {
        if self.turbulence == Turbulence::None {
            return Vector3::zeros();
        }
        let clipped = clipped_altitude(self.model, altitude);
        if clipped != self.cached_altitude {
            self.cached_params = params_at_clipped(self.turbulence, self.model, clipped);
            self.cached_altitude = clipped;
        }
        let p = self.cached_params;
        if !(dt > 0.0 && dt.is_finite()) {
            return self.output(&p);
        }
        // f64::max returns the non-NaN operand, so a NaN airspeed also lands on the floor.
        let rate = dt * va.max(MIN_AIRSPEED);

        let (n_u, n_v1, n_v2, n_w1, n_w2) = (
            self.normal(),
            self.normal(),
            self.normal(),
            self.normal(),
            self.normal(),
        );

        // Both tables have L_u = L_v (and Beard above 600 m L_w too): channels with the same
        // Δs share the exponential and the Cholesky factor.
        let step_v = SecondOrderStep::new(rate / p.l_v);
        let step_w = if p.l_w == p.l_v {
            step_v
        } else {
            SecondOrderStep::new(rate / p.l_w)
        };
        // u: exact Ornstein–Uhlenbeck step, x⁺ = e^{−Δs} x + √(1 − e^{−2Δs}) n.
        let (phi_u, q_u) = if p.l_u == p.l_v {
            (step_v.e, step_v.one_minus_e2)
        } else {
            // expm1 keeps 1 − e^{−2Δs} accurate at small Δs.
            let em = (-rate / p.l_u).exp_m1();
            (1.0 + em, -em * (2.0 + em))
        };
        self.x_u = phi_u * self.x_u + q_u.sqrt() * n_u;
        step_v.apply(&mut self.z_v, n_v1, n_v2);
        step_w.apply(&mut self.z_w, n_w1, n_w2);

        self.output(&p)
    }

    /// The current body-axis gust (u, v, w) in m/s at `altitude`, without advancing.
    ///
    /// The states are normalized, so the output depends on the altitude (through σ) but not
    /// on the airspeed (which only sets the filters' time constants in [`DrydenGusts::step`]).
    pub fn gust(&self, altitude: f64) -> Vector3<f64> {
        if self.turbulence == Turbulence::None {
            return Vector3::zeros();
        }
        let clipped = clipped_altitude(self.model, altitude);
        if clipped == self.cached_altitude {
            self.output(&self.cached_params)
        } else {
            self.output(&params_at_clipped(self.turbulence, self.model, clipped))
        }
    }

    /// The lateral and vertical gusts divided by their σ (unit stationary variance), at the
    /// last step: the input of the rotational gusts.
    pub fn normalized_lateral_vertical(&self) -> (f64, f64) {
        const SQRT3: f64 = 1.732_050_807_568_877_2;
        (
            0.5 * (self.z_v[0] + SQRT3 * self.z_v[1]),
            0.5 * (self.z_w[0] + SQRT3 * self.z_w[1]),
        )
    }

    /// σ and L of the last step (zero σ without turbulence; NaN before the first step).
    pub fn params(&self) -> GustParams {
        if self.turbulence == Turbulence::None {
            return params_at_clipped(Turbulence::None, self.model, 10.0 * FT);
        }
        self.cached_params
    }

    #[inline]
    fn output(&self, p: &GustParams) -> Vector3<f64> {
        const SQRT3: f64 = 1.732_050_807_568_877_2;
        Vector3::new(
            p.sigma_u * self.x_u,
            0.5 * p.sigma_v * (self.z_v[0] + SQRT3 * self.z_v[1]),
            0.5 * p.sigma_w * (self.z_w[0] + SQRT3 * self.z_w[1]),
        )
    }
}

/// Innovation covariance `Q_d = I − Φ Φᵀ` of the normalized second-order filter over a
/// dimensionless step `d = Δt / T`, with the exponentials it is built from.
#[derive(Debug, Clone, Copy)]
struct InnovationCov {
    q11: f64,
    q12: f64,
    q22: f64,
    /// `e^{−d}`.
    e: f64,
    /// `1 − e^{−2d}`, accurate at small d.
    one_minus_e2: f64,
}

#[inline]
fn second_order_qd(d: f64) -> InnovationCov {
    let em = (-d).exp_m1();
    let e = 1.0 + em;
    let e2 = e * e;
    // 1 − e^{−2d} without cancellation.
    let one_minus_e2 = -em * (2.0 + em);
    let a = 2.0 * d;
    let q11 = if a < Q11_SERIES_LIMIT {
        // Q11 = 1 − e^{−a}(1 + a + a²/2) = e^{−a} Σ_{k≥3} a^k/k!, by Estrin's scheme (short
        // dependency chains; plain multiply-add since `mul_add` is a libm call on x86-64
        // builds without FMA).
        let c = &INV_FACTORIALS_3;
        let a2 = a * a;
        let a4 = a2 * a2;
        let poly = (c[0] + c[1] * a)
            + a2 * (c[2] + c[3] * a)
            + a4 * ((c[4] + c[5] * a) + a2 * (c[6] + c[7] * a))
            + a4 * a4 * (c[8] + c[9] * a);
        e2 * a2 * a * poly
    } else {
        one_minus_e2 - e2 * (a + 0.5 * a * a)
    };
    // Q22 = 1 − e^{−a}(1 − a + a²/2) = (1 − e^{−a}) + e^{−a}(a − a²/2): the O(a) terms do not
    // cancel, so the closed form is accurate at every d.
    let q22 = one_minus_e2 + e2 * (a - 0.5 * a * a);
    InnovationCov {
        q11: q11.max(0.0),
        q12: 0.5 * a * a * e2,
        q22: q22.max(0.0),
        e,
        one_minus_e2: one_minus_e2.max(0.0),
    }
}

/// One exact step of `z'' + 2z' + z = 2ξ` over dimensionless time `d`: the transition
/// `Φ(d)` and the Cholesky factor of `Q_d`.
#[derive(Debug, Clone, Copy)]
struct SecondOrderStep {
    d: f64,
    e: f64,
    one_minus_e2: f64,
    l11: f64,
    l21: f64,
    l22: f64,
}

impl SecondOrderStep {
    #[inline]
    fn new(d: f64) -> Self {
        let q = second_order_qd(d);
        let l11 = q.q11.sqrt();
        // Q11 underflows to zero only for d below ~1e-100, where Q12 is zero too.
        let l21 = if l11 > 0.0 { q.q12 / l11 } else { 0.0 };
        let l22 = (q.q22 - l21 * l21).max(0.0).sqrt();
        SecondOrderStep {
            d,
            e: q.e,
            one_minus_e2: q.one_minus_e2,
            l11,
            l21,
            l22,
        }
    }

    /// `z⁺ = Φ z + chol(Q_d) (n1, n2)`.
    #[inline]
    fn apply(&self, z: &mut [f64; 2], n1: f64, n2: f64) {
        let (d, e) = (self.d, self.e);
        let (z0, z1) = (z[0], z[1]);
        z[0] = e * ((1.0 + d) * z0 + d * z1) + self.l11 * n1;
        z[1] = e * (-d * z0 + (1.0 - d) * z1) + self.l21 * n1 + self.l22 * n2;
    }
}

/// A gust time series at constant airspeed `va` and altitude: `round(duration / dt)`
/// samples of (u, v, w) in m/s, sample `k` being the gust at time `(k + 1) dt` (each sample
/// is one [`DrydenGusts::step`] from a stationary start).
///
/// Fails with [`Error::InvalidInput`] naming `va`, `altitude`, `duration` or `dt` when `va`,
/// `duration` or `dt` is not finite and positive, `altitude` is not finite, the series
/// would be empty, or it would exceed 5·10⁷ samples.
pub fn gust_series(
    turbulence: Turbulence,
    model: GustModel,
    va: f64,
    altitude: f64,
    duration: f64,
    dt: f64,
    seed: u64,
) -> Result<Vec<[f64; 3]>> {
    require_positive("va", va)?;
    require_finite("altitude", altitude)?;
    require_positive("duration", duration)?;
    require_positive("dt", dt)?;
    let n = (duration / dt).round();
    if n < 1.0 {
        return Err(Error::invalid(
            "duration",
            format!("{duration} s is shorter than half a step of dt = {dt} s"),
        ));
    }
    if n > MAX_SERIES_SAMPLES {
        return Err(Error::invalid(
            "duration",
            format!("duration / dt = {n} samples exceeds the limit of {MAX_SERIES_SAMPLES}"),
        ));
    }
    let mut gusts = DrydenGusts::new(turbulence, model, seed);
    // n ≤ 5e7, so the conversion is exact.
    let mut out = Vec::with_capacity(n as usize);
    for _ in 0..n as usize {
        let g = gusts.step(va, altitude, dt);
        out.push([g.x, g.y, g.z]);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const LEVELS: [Turbulence; 3] = [Turbulence::Light, Turbulence::Moderate, Turbulence::Severe];

    /// Sample standard deviations of (u, v, w) over `n` steps at constant conditions.
    fn sample_sigma(gusts: &mut DrydenGusts, va: f64, alt: f64, dt: f64, n: usize) -> [f64; 3] {
        let mut sum = [0.0; 3];
        let mut sum2 = [0.0; 3];
        for _ in 0..n {
            let g = gusts.step(va, alt, dt);
            for i in 0..3 {
                sum[i] += g[i];
                sum2[i] += g[i] * g[i];
            }
        }
        let nf = n as f64;
        let mut out = [0.0; 3];
        for i in 0..3 {
            let mean = sum[i] / nf;
            out[i] = (sum2[i] / nf - mean * mean).sqrt();
        }
        out
    }

    fn sigmas(p: &GustParams) -> [f64; 3] {
        [p.sigma_u, p.sigma_v, p.sigma_w]
    }

    use crate::error::field_of;

    /// Sample σ matches the spec for every level, both models and two step sizes.
    ///
    /// For a stationary Gaussian process sampled over a duration D, the relative standard
    /// error of the sample σ is √(∫ρ² dτ / (2D)), i.e. √(T / (2D)) for the first-order u channel
    /// (∫_{−∞}^{∞} e^{−2|τ|/T} dτ = T) and smaller for v and w (0.625 T). With
    /// D = 2500 T of the slowest channel that is ≤ 1.41 %, so the 5 % bound is a 3.5-sigma
    /// statement. Conditions are chosen to keep T short: MIL at 10 m (L_u ≈ 67 m) and Beard
    /// at 50 m (L_u = 200 m), both at 25 m/s.
    #[test]
    fn sample_sigma_matches_spec() {
        let va = 25.0;
        let mut worst: f64 = 0.0;
        for (model, alt) in [(GustModel::MilF8785c, 10.0), (GustModel::Beard, 50.0)] {
            for (li, &level) in LEVELS.iter().enumerate() {
                let p = gust_params(level, model, alt);
                let t_slow = p.l_u.max(p.l_v).max(p.l_w) / va;
                let duration = 2500.0 * t_slow;
                for (di, dt) in [0.01, 0.002].into_iter().enumerate() {
                    let seed = 1000 + 10 * li as u64 + di as u64;
                    let mut g = DrydenGusts::new(level, model, seed);
                    let n = (duration / dt).round() as usize;
                    let got = sample_sigma(&mut g, va, alt, dt, n);
                    let want = sigmas(&p);
                    for i in 0..3 {
                        let rel = got[i] / want[i] - 1.0;
                        worst = worst.max(rel.abs());
                        eprintln!(
                            "{model} {level} dt={dt} axis {i}: sigma {:.4} want {:.4} ({:+.2} %)",
                            got[i],
                            want[i],
                            100.0 * rel
                        );
                        assert!(
                            rel.abs() < 0.05,
                            "{model} {level} dt={dt} axis {i}: {} vs {}",
                            got[i],
                            want[i]
                        );
                    }
                }
            }
        }
        eprintln!("worst relative sigma error {:.2} %", 100.0 * worst);
    }

    fn autocorrelation(x: &[f64], lag: usize) -> f64 {
        let n = x.len();
        let mean = x.iter().sum::<f64>() / n as f64;
        let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n as f64;
        let cov = x[..n - lag]
            .iter()
            .zip(&x[lag..])
            .map(|(a, b)| (a - mean) * (b - mean))
            .sum::<f64>()
            / (n - lag) as f64;
        cov / var
    }

    /// u decays as exp(−Vτ/L_u), w as (1 − τ/(2T)) e^{−τ/T}.
    ///
    /// The standard error of a sample autocorrelation of an OU process at lag τ is at most
    /// √(T/D) (Bartlett); with D = 20000 T_u it is ≤ 0.7 %, so the 0.03 bound is > 4 sigma.
    /// The w channel's T_w is 6.7× shorter, so its error is smaller still.
    #[test]
    fn autocorrelation_matches_dryden() {
        let (va, alt, dt) = (25.0, 10.0, 0.02);
        let p = gust_params(Turbulence::Moderate, GustModel::MilF8785c, alt);
        let t_u = p.l_u / va;
        let t_w = p.l_w / va;
        let series = gust_series(
            Turbulence::Moderate,
            GustModel::MilF8785c,
            va,
            alt,
            20000.0 * t_u,
            dt,
            7,
        )
        .unwrap();
        let u: Vec<f64> = series.iter().map(|s| s[0]).collect();
        let w: Vec<f64> = series.iter().map(|s| s[2]).collect();
        for frac in [0.25, 0.5, 1.0, 2.0] {
            let lag_u = (frac * t_u / dt).round() as usize;
            let tau = lag_u as f64 * dt;
            let (got, want) = (autocorrelation(&u, lag_u), (-va * tau / p.l_u).exp());
            eprintln!("u lag {frac} T: rho {got:.4} want {want:.4}");
            assert!((got - want).abs() < 0.03, "u at {frac} T: {got} vs {want}");

            let lag_w = (frac * t_w / dt).round() as usize;
            let x = lag_w as f64 * dt / t_w;
            let (got, want) = (autocorrelation(&w, lag_w), (1.0 - 0.5 * x) * (-x).exp());
            eprintln!("w lag {frac} T: rho {got:.4} want {want:.4}");
            assert!((got - want).abs() < 0.03, "w at {frac} T: {got} vs {want}");
        }
    }

    #[test]
    fn seeds_are_reproducible() {
        let run = |seed| gust_series(Turbulence::Light, GustModel::MilF8785c, 15.0, 20.0, 10.0, 0.01, seed).unwrap();
        let bits = |s: &[[f64; 3]]| -> Vec<u64> { s.iter().flat_map(|g| g.iter().map(|v| v.to_bits())).collect() };
        let (a, b, c) = (run(42), run(42), run(43));
        assert_eq!(a.len(), 1000);
        assert_eq!(bits(&a), bits(&b));
        assert_ne!(bits(&a), bits(&c));

        // reseed restarts exactly like new.
        let mut g = DrydenGusts::new(Turbulence::Light, GustModel::MilF8785c, 1);
        for _ in 0..50 {
            g.step(15.0, 20.0, 0.01);
        }
        g.reseed(42);
        let again: Vec<[f64; 3]> = (0..1000)
            .map(|_| {
                let v = g.step(15.0, 20.0, 0.01);
                [v.x, v.y, v.z]
            })
            .collect();
        assert_eq!(bits(&a), bits(&again));
    }

    #[test]
    fn no_turbulence_is_exactly_zero() {
        for model in [GustModel::MilF8785c, GustModel::Beard] {
            let p = gust_params(Turbulence::None, model, 30.0);
            assert_eq!(sigmas(&p), [0.0; 3]);
            let mut g = DrydenGusts::new(Turbulence::None, model, 3);
            let before = g.rng.clone();
            for _ in 0..100 {
                assert_eq!(g.step(20.0, 30.0, 0.01), Vector3::zeros());
            }
            assert_eq!(g.gust(30.0), Vector3::zeros());
            // No random numbers were drawn.
            let mut after = g.rng.clone();
            let mut before = before;
            assert_eq!(before.random::<u64>(), after.random::<u64>());
            let s = gust_series(Turbulence::None, model, 20.0, 30.0, 1.0, 0.01, 3).unwrap();
            assert!(s.iter().all(|g| *g == [0.0; 3]));
        }
    }

    #[test]
    fn mil_near_ground_matches_reference() {
        // dryden.md check values near the ground (h = 3 m, clipped to 10 ft), light.
        let p = gust_params(Turbulence::Light, GustModel::MilF8785c, 3.0);
        for (got, want, name) in [
            (p.sigma_w, 0.77, "sigma_w"),
            (p.sigma_u, 1.5, "sigma_u"),
            (p.sigma_v, 1.5, "sigma_v"),
            (p.l_w, 3.0, "l_w"),
            (p.l_u, 23.0, "l_u"),
            (p.l_v, 23.0, "l_v"),
        ] {
            assert!((got / want - 1.0).abs() < 0.03, "{name}: {got} vs {want}");
        }
        // Below the floor is clipped, above 1000 ft held.
        assert_eq!(p, gust_params(Turbulence::Light, GustModel::MilF8785c, -5.0));
        let top = gust_params(Turbulence::Light, GustModel::MilF8785c, 1000.0 * FT);
        assert_eq!(top, gust_params(Turbulence::Light, GustModel::MilF8785c, 2000.0));
        // Intensity ratio 15 : 30 : 45 kt.
        let sev = gust_params(Turbulence::Severe, GustModel::MilF8785c, 3.0);
        assert!((sev.sigma_w / p.sigma_w - 3.0).abs() < 1e-12);
        assert_eq!(sev.l_u, p.l_u);
    }

    #[test]
    fn beard_table_values() {
        let low = gust_params(Turbulence::Light, GustModel::Beard, 50.0);
        let want_low = GustParams {
            sigma_u: 1.06,
            sigma_v: 1.06,
            sigma_w: 0.7,
            l_u: 200.0,
            l_v: 200.0,
            l_w: 50.0,
        };
        assert_eq!(low, want_low);
        assert_eq!(low, gust_params(Turbulence::Light, GustModel::Beard, 0.0));
        let med = gust_params(Turbulence::Moderate, GustModel::Beard, 600.0);
        assert_eq!(sigmas(&med), [3.0, 3.0, 3.0]);
        assert_eq!([med.l_u, med.l_v, med.l_w], [533.0; 3]);
        assert_eq!(med, gust_params(Turbulence::Moderate, GustModel::Beard, 5000.0));
        let mid = gust_params(Turbulence::Light, GustModel::Beard, 325.0);
        assert!((mid.sigma_w - 1.1).abs() < 1e-12 && (mid.l_u - 366.5).abs() < 1e-9);
        let sev = gust_params(Turbulence::Severe, GustModel::Beard, 50.0);
        assert!((sev.sigma_u - 3.18).abs() < 1e-12 && (sev.sigma_w - 2.1).abs() < 1e-12);
    }

    /// No jumps: on a 0.1 m grid the parameters move by no more than their largest
    /// derivative allows (dL_u/dh ≈ 7.5 at the 10 ft floor), including across the clips.
    #[test]
    fn params_are_continuous_in_altitude() {
        for model in [GustModel::MilF8785c, GustModel::Beard] {
            let mut prev = gust_params(Turbulence::Severe, model, -10.0);
            for i in 1..=12000 {
                let alt = -10.0 + 0.1 * f64::from(i);
                let p = gust_params(Turbulence::Severe, model, alt);
                for (a, b) in sigmas(&p).iter().zip(sigmas(&prev)) {
                    assert!((a - b).abs() < 0.01, "{model} sigma jumps at {alt} m");
                }
                for (a, b) in [(p.l_u, prev.l_u), (p.l_v, prev.l_v), (p.l_w, prev.l_w)] {
                    assert!((a - b).abs() < 1.0, "{model} L jumps at {alt} m");
                }
                prev = p;
            }
        }
        let below = gust_params(Turbulence::Light, GustModel::MilF8785c, 1000.0 * FT - 1e-9);
        let above = gust_params(Turbulence::Light, GustModel::MilF8785c, 1000.0 * FT + 1e-9);
        assert!((below.l_u - above.l_u).abs() < 1e-6);
        assert!((below.sigma_u - above.sigma_u).abs() < 1e-9);
    }

    #[test]
    fn parsing_and_validation() {
        for t in [
            Turbulence::None,
            Turbulence::Light,
            Turbulence::Moderate,
            Turbulence::Severe,
        ] {
            assert_eq!(t.name().parse::<Turbulence>().unwrap(), t);
        }
        for m in [GustModel::MilF8785c, GustModel::Beard] {
            assert_eq!(m.name().parse::<GustModel>().unwrap(), m);
        }
        assert_eq!(GustModel::default(), GustModel::MilF8785c);
        let err = "stormy".parse::<Turbulence>().unwrap_err();
        assert_eq!(
            err,
            Error::invalid(
                "turbulence",
                "unknown level 'stormy'; expected one of none, light, moderate, severe"
            )
        );
        assert_eq!(field_of("dryden".parse::<GustModel>().unwrap_err()), "model");

        let series = |va, alt, dur, dt| gust_series(Turbulence::Light, GustModel::MilF8785c, va, alt, dur, dt, 0);
        assert_eq!(field_of(series(20.0, 10.0, 1.0, 0.0).unwrap_err()), "dt");
        assert_eq!(field_of(series(20.0, 10.0, 1.0, -0.01).unwrap_err()), "dt");
        assert_eq!(field_of(series(20.0, 10.0, 1.0, f64::NAN).unwrap_err()), "dt");
        assert_eq!(field_of(series(20.0, 10.0, 0.0, 0.01).unwrap_err()), "duration");
        assert_eq!(field_of(series(20.0, 10.0, -1.0, 0.01).unwrap_err()), "duration");
        assert_eq!(field_of(series(20.0, 10.0, 1e12, 0.01).unwrap_err()), "duration");
        assert_eq!(field_of(series(0.0, 10.0, 1.0, 0.01).unwrap_err()), "va");
        assert_eq!(field_of(series(-5.0, 10.0, 1.0, 0.01).unwrap_err()), "va");
        assert_eq!(field_of(series(20.0, f64::NAN, 1.0, 0.01).unwrap_err()), "altitude");
        assert_eq!(series(20.0, 10.0, 1.0, 0.003).unwrap().len(), 333);

        let bad = Wind::new(
            Vector3::new(1.0, f64::INFINITY, 0.0),
            Turbulence::Light,
            GustModel::Beard,
        );
        assert_eq!(field_of(bad.unwrap_err()), "steady_ned");
        let ok = Wind::new(Vector3::new(0.0, 4.0, 0.0), Turbulence::Light, GustModel::Beard);
        assert_eq!(ok.unwrap().steady_ned.y, 4.0);
        assert_eq!(Wind::calm().turbulence, Turbulence::None);
    }

    /// Q_d = I − ΦΦᵀ holds, stays positive semi-definite and is continuous across the switch
    /// to the series at every scale of Δs.
    #[test]
    fn innovation_covariance_is_accurate() {
        for d in [
            1e-12, 1e-8, 1e-5, 1e-3, 0.0499999, 0.05, 0.0500001, 0.25, 0.7, 3.0, 50.0,
        ] {
            let InnovationCov { q11, q12, q22, e, .. } = second_order_qd(d);
            let (p11, p12, p21, p22) = (e * (1.0 + d), e * d, -e * d, e * (1.0 - d));
            let i11 = p11 * p11 + p12 * p12 + q11;
            let i12 = p11 * p21 + p12 * p22 + q12;
            let i22 = p21 * p21 + p22 * p22 + q22;
            assert!((i11 - 1.0).abs() < 1e-14 && i12.abs() < 1e-14 && (i22 - 1.0).abs() < 1e-14);
            assert!(q11 >= 0.0 && q22 >= 0.0 && q11 * q22 - q12 * q12 >= -1e-300, "d = {d}");
            if d < 1e-3 {
                // Leading terms: Q11 ≈ (4/3) d³ − 2 d⁴, relative accuracy kept at tiny d.
                let lead = 4.0 / 3.0 * d.powi(3) - 2.0 * d.powi(4);
                assert!((q11 / lead - 1.0).abs() < 1e-5, "d = {d}: {q11} vs {lead}");
            }
        }
        // The series branch (2d < 0.1) agrees with the closed form where the closed form
        // still has digits to spare, so the switch at d = 0.05 is seamless.
        for d in [0.01, 0.03, 0.049_999_999] {
            let series = second_order_qd(d).q11;
            let direct = 1.0 - (-2.0 * d).exp() * (1.0 + 2.0 * d + 2.0 * d * d);
            assert!((series - direct).abs() < 1e-15, "d = {d}: {series} vs {direct}");
        }
    }

    /// With normalized states a sudden change of airspeed and altitude has no transient:
    /// across an ensemble of 4000 independent runs, the gust one step after the change already
    /// has the new σ (relative standard error 1/√8000 ≈ 1.1 %, so 5 % is > 4 sigma). A
    /// filter whose states carry σ√(L/V) would be off by the ratio of old to new gain.
    #[test]
    fn airspeed_and_altitude_changes_have_no_transient() {
        let (level, model) = (Turbulence::Moderate, GustModel::MilF8785c);
        let (va0, alt0, va1, alt1, dt) = (12.0, 10.0, 30.0, 150.0, 0.01);
        let n_runs = 4000;
        let mut sum2 = [0.0; 3];
        for seed in 0..n_runs {
            let mut g = DrydenGusts::new(level, model, seed);
            for _ in 0..100 {
                g.step(va0, alt0, dt);
            }
            let v = g.step(va1, alt1, dt);
            for i in 0..3 {
                sum2[i] += v[i] * v[i];
            }
        }
        let want = sigmas(&gust_params(level, model, alt1));
        for i in 0..3 {
            let got = (sum2[i] / n_runs as f64).sqrt();
            eprintln!("ensemble after change axis {i}: {got:.4} want {:.4}", want[i]);
            assert!((got / want[i] - 1.0).abs() < 0.05, "axis {i}: {got} vs {}", want[i]);
        }

        // One long run: slow start (including V = 0, clamped to 1 m/s), then fast.
        let mut g = DrydenGusts::new(level, model, 99);
        for k in 0..20_000 {
            let v = g.step(if k % 2 == 0 { 0.0 } else { 5.0 }, 3.0, dt);
            assert!(v.iter().all(|x| x.is_finite()));
        }
        let p = gust_params(level, model, alt1);
        // 2500 T_u at the new conditions, as in `sample_sigma_matches_spec`.
        let n = (2500.0 * p.l_u / va1 / dt).round() as usize;
        let got = sample_sigma(&mut g, va1, alt1, dt, n);
        for i in 0..3 {
            eprintln!("long run after change axis {i}: {:.4} want {:.4}", got[i], want[i]);
            assert!(got[i].is_finite() && (got[i] / want[i] - 1.0).abs() < 0.05);
        }
    }
}
