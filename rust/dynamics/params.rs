//! Airframe parameters, read from data: one TOML file per airframe in `airframes/` (the
//! Zagi of Beard & McLain Table E.1, the default, and the Skywalker X8 of Gryte et al.
//! 2018), every field required and every value with its source.
//!
//! Units are SI (kg, m, kg m², rad). Aerodynamic derivatives are per radian; rate
//! derivatives are with respect to the non-dimensional rates `p b / 2Va`, `q c / 2Va`,
//! `r b / 2Va`. Control derivatives are with respect to the *virtual* surfaces
//! δe = δer + δel and δa = −δer + δel (book §4.2.1). Roll-moment coefficients are spelled
//! `c_ell_*` so they cannot be confused with the lift coefficients `c_l_*`.

use std::f64::consts::PI;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::names::named_enum;

/// How elevon deflection adds drag: the one place that says which form serves what.
///
/// Table E.1's C_Dδe > 0 with the Zagi's negative trim elevator makes the published linear
/// term negative: at the approach trim (13 m/s, 4° descent) the total C_D is −0.073, the
/// propeller brakes at about −3.1 N, and a flare that raises the elevons lowers the drag.
/// The thesis' scenarios and trims keep the published form (level flight at 15–20 m/s
/// needs it); a plant meant to be real (the landing task's `realistic` plant) replaces a
/// form that can lower the drag with [`DeflectionDrag::Absolute`], with which the Zagi's
/// approach at 11–15 m/s still trims on 3–5° descents (tests in `aero` and `trim`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeflectionDrag {
    /// `C_D_delta_e δe`, as printed in the thesis (eq. 2.69) and the book (eq. 4.11): the
    /// Zagi's published form, which leaves level trims up to 20 m/s and beyond, at the
    /// price of a drag that falls below C_D0 when δe < 0, so the level trim needs a braking
    /// (windmilling) propeller.
    Linear,
    /// `C_D_delta_e |δe|`: deflection always adds drag, but with the Zagi's k_motor = 20 no
    /// level trim exists above about 14 m/s.
    Absolute,
    /// `C_D_delta_e δe²`: the X8's measured form (Gryte et al. 2018); it never lowers the
    /// drag either.
    Quadratic,
}

named_enum! {
    /// Every form.
    DeflectionDrag, from_str: by_name("deflection_drag") {
        Linear => "linear",
        Absolute => "absolute",
        Quadratic => "quadratic",
    }
}

impl DeflectionDrag {
    /// Whether deflecting a surface can never lower the drag (what a real wing does).
    pub fn never_lowers_drag(&self) -> bool {
        !matches!(self, DeflectionDrag::Linear)
    }
}

/// The propeller's thrust law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ThrustModel {
    /// T = ½ ρ S_prop C_prop [(k_motor δt)² − Va²] (thesis eq. 2.60, book eq. 4.19): thrust
    /// is affine in δt².
    BeardMclain,
    /// Fossen's ducted-fan form (the X8's forces.m): V_d = Va + δt (k_motor − Va),
    /// T = ½ ρ S_prop C_prop V_d (V_d − Va).
    DuctedFan,
}

impl ThrustModel {
    /// The thrust fraction s = (T(δt) − T(0)) / (T(1) − T(0)) at airspeed `va`: the variable
    /// in which thrust is affine at a given airspeed, the trim's and the autopilots'
    /// throttle unknown. It is δt² for the book's law (at any airspeed) and
    /// (Va δt + (k_motor − Va) δt²) / k_motor for the ducted fan.
    #[inline]
    pub fn fraction(&self, k_motor: f64, va: f64, delta_t: f64) -> f64 {
        match self {
            ThrustModel::BeardMclain => delta_t * delta_t,
            ThrustModel::DuctedFan => (va * delta_t + (k_motor - va) * delta_t * delta_t) / k_motor,
        }
    }

    /// ds/dδt of [`ThrustModel::fraction`] at (va, δt).
    #[inline]
    pub fn fraction_slope(&self, k_motor: f64, va: f64, delta_t: f64) -> f64 {
        match self {
            ThrustModel::BeardMclain => 2.0 * delta_t,
            ThrustModel::DuctedFan => (va + 2.0 * (k_motor - va) * delta_t) / k_motor,
        }
    }

    /// The throttle δt ≥ 0 of a thrust fraction s at airspeed `va` (the inverse of
    /// [`ThrustModel::fraction`]); s < 0, which no throttle gives, maps to 0.
    #[inline]
    pub fn throttle_for_fraction(&self, k_motor: f64, va: f64, s: f64) -> f64 {
        match self {
            ThrustModel::BeardMclain => s.max(0.0).sqrt(),
            ThrustModel::DuctedFan => {
                // (k − Va) δt² + Va δt − k s = 0, in the form that stays exact as k → Va.
                let s = s.max(0.0);
                2.0 * k_motor * s / (va + (va * va + 4.0 * (k_motor - va) * k_motor * s).max(0.0).sqrt())
            }
        }
    }
}

/// The frame the lift, drag and side force act in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AeroFrame {
    /// Lift and drag rotated by α only, side force along body y (thesis eq. 2.72).
    Stability,
    /// Lift, drag and side force in the wind frame, rotated to the body by R(α, β)ᵀ
    /// (Gryte et al. 2018, forces.m).
    Wind,
}

/// The static drag law of the clean wing (the rate and deflection terms come on top).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "form", rename_all = "snake_case", deny_unknown_fields)]
pub enum DragModel {
    /// The thesis' polar C_D0 + (C_L0 + C_Lα α)² / (π e AR) (eq. 2.69).
    Polar {
        /// Oswald efficiency factor e.
        oswald: f64,
        /// Linearized drag slope C_D_alpha, 1/rad: the airspeed transfer function's (book
        /// §5.4); the model flies the polar.
        c_d_alpha: f64,
        /// Parasitic drag C_D_p of the book's eq. 4.11, kept for the record (unused).
        c_d_p: f64,
    },
    /// A polynomial in α and β: C_D0 + C_Dα1 α + C_Dα2 α² + C_Dβ1 β + C_Dβ2 β².
    Polynomial {
        /// C_D_alpha1, 1/rad.
        c_d_alpha1: f64,
        /// C_D_alpha2, 1/rad².
        c_d_alpha2: f64,
        /// C_D_beta1, 1/rad.
        c_d_beta1: f64,
        /// C_D_beta2, 1/rad².
        c_d_beta2: f64,
    },
}

/// What the pitching moment does past the stall angle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "form", rename_all = "snake_case", deny_unknown_fields)]
pub enum PitchStall {
    /// C_m0 + C_mα α at every α (the thesis blends the lift only).
    None,
    /// (1 − σ)(C_m0 + C_mα α) + σ C_m_fp sign(α) sin²α, with the lift's σ(α) (PyFly).
    FlatPlate {
        /// The flat plate's pitching-moment coefficient C_m_fp.
        c_m_flat_plate: f64,
    },
}

/// The airframes shipped with the package, by name: one TOML file each in
/// `rust/dynamics/airframes/`, every field required, every value with its source.
pub const AIRFRAMES: [(&str, &str); 2] = [
    ("zagi", include_str!("airframes/zagi.toml")),
    ("x8", include_str!("airframes/x8.toml")),
];

/// The names of [`AIRFRAMES`].
pub fn airframe_names() -> Vec<&'static str> {
    AIRFRAMES.iter().map(|(name, _)| *name).collect()
}

/// Rigid-body, aerodynamic, propulsion and control-limit parameters of one airframe.
/// Every field is required in a file; the forms (`thrust_model`, `aero_frame`, `drag`,
/// `deflection_drag`, `pitch_stall`) select the force model, never the name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Airframe {
    /// The airframe's name (shown in outputs; nothing in the model reads it).
    pub name: String,
    /// Mass m, kg.
    pub mass: f64,
    /// Moment of inertia about the body x axis, kg m².
    pub jx: f64,
    /// Moment of inertia about the body y axis, kg m².
    pub jy: f64,
    /// Moment of inertia about the body z axis, kg m².
    pub jz: f64,
    /// Product of inertia J_xz, kg m² (the tensor's off-diagonal entry is −J_xz).
    pub jxz: f64,
    /// Wing planform area S, m².
    pub wing_area: f64,
    /// Wing span b, m.
    pub span: f64,
    /// Mean aerodynamic chord c, m.
    pub chord: f64,
    /// Air density ρ, kg/m³.
    pub rho: f64,
    /// Gravitational acceleration g, m/s².
    pub gravity: f64,
    /// The thrust law.
    pub thrust_model: ThrustModel,
    /// Propeller disc area S_prop, m².
    pub s_prop: f64,
    /// Motor constant k_motor: the exit speed at full throttle, m/s.
    pub k_motor: f64,
    /// Propeller efficiency coefficient C_prop.
    pub c_prop: f64,
    /// Propeller torque constant k_T_p (torque −k_T_p (k_Ω δt)² about body x).
    pub k_t_p: f64,
    /// Propeller speed constant k_Ω.
    pub k_omega: f64,
    /// The frame of lift, drag and side force.
    pub aero_frame: AeroFrame,
    /// Lift coefficient at α = 0.
    pub c_l_0: f64,
    /// Lift-curve slope, 1/rad.
    pub c_l_alpha: f64,
    /// Lift due to pitch rate.
    pub c_l_q: f64,
    /// Lift due to elevator, 1/rad.
    pub c_l_delta_e: f64,
    /// Stall blending rate M of the sigmoid σ(α).
    pub stall_blend_rate: f64,
    /// Stall blending angle α0, rad.
    pub alpha0: f64,
    /// Zero-lift drag coefficient C_D0 (both drag forms).
    pub c_d_0: f64,
    /// Drag due to pitch rate.
    pub c_d_q: f64,
    /// The clean wing's drag law.
    pub drag: DragModel,
    /// Drag due to elevator; its form is chosen by `deflection_drag`.
    pub c_d_delta_e: f64,
    /// Form of the elevator drag term.
    pub deflection_drag: DeflectionDrag,
    /// Pitching moment at α = 0.
    pub c_m_0: f64,
    /// Pitch stiffness, 1/rad.
    pub c_m_alpha: f64,
    /// Pitch damping.
    pub c_m_q: f64,
    /// Pitch control power, 1/rad (negative: +δe pitches nose down).
    pub c_m_delta_e: f64,
    /// The pitching moment past the stall.
    pub pitch_stall: PitchStall,
    /// Side force at β = 0.
    pub c_y_0: f64,
    /// Side force due to sideslip, 1/rad.
    pub c_y_beta: f64,
    /// Side force due to roll rate.
    pub c_y_p: f64,
    /// Side force due to yaw rate.
    pub c_y_r: f64,
    /// Side force due to aileron, 1/rad.
    pub c_y_delta_a: f64,
    /// Rolling moment at β = 0.
    pub c_ell_0: f64,
    /// Dihedral effect, 1/rad.
    pub c_ell_beta: f64,
    /// Roll damping.
    pub c_ell_p: f64,
    /// Roll due to yaw rate.
    pub c_ell_r: f64,
    /// Roll control power, 1/rad (positive: +δa rolls right wing down).
    pub c_ell_delta_a: f64,
    /// Yawing moment at β = 0.
    pub c_n_0: f64,
    /// Weathercock stability, 1/rad.
    pub c_n_beta: f64,
    /// Yaw due to roll rate.
    pub c_n_p: f64,
    /// Yaw damping.
    pub c_n_r: f64,
    /// Adverse yaw, 1/rad.
    pub c_n_delta_a: f64,
    /// Deflection limit of each physical elevon, ±rad.
    pub elevon_limit: f64,
}

impl Default for Airframe {
    fn default() -> Self {
        Airframe::zagi()
    }
}

/// The shipped airframes, parsed once.
fn shipped() -> &'static [Airframe] {
    static SHIPPED: std::sync::OnceLock<Vec<Airframe>> = std::sync::OnceLock::new();
    SHIPPED.get_or_init(|| {
        AIRFRAMES
            .iter()
            .map(|(name, text)| {
                Airframe::from_toml_str(text).unwrap_or_else(|e| panic!("the shipped airframe {name} is invalid: {e}"))
            })
            .collect()
    })
}

impl Airframe {
    /// The Zagi flying wing, Beard & McLain Table E.1 (`airframes/zagi.toml`).
    pub fn zagi() -> Self {
        shipped()[0].clone()
    }

    /// The Skywalker X8, Gryte et al. 2018 (`airframes/x8.toml`).
    pub fn x8() -> Self {
        shipped()[1].clone()
    }

    /// A shipped airframe by name; an unknown name is an error listing the known ones.
    pub fn named(name: &str) -> Result<Self> {
        AIRFRAMES
            .iter()
            .position(|(n, _)| *n == name)
            .map(|i| shipped()[i].clone())
            .ok_or_else(|| {
                Error::invalid(
                    "airframe",
                    format!(
                        "unknown airframe '{name}'; expected one of {}",
                        airframe_names().join(", ")
                    ),
                )
            })
    }

    /// Aspect ratio b²/S.
    pub fn aspect_ratio(&self) -> f64 {
        self.span * self.span / self.wing_area
    }

    /// Every numeric field with its name (`drag.*` and `pitch_stall.*` for the forms'
    /// coefficients), in declaration order.
    pub fn numeric_fields(&self) -> Vec<(String, f64)> {
        let table = toml::Table::try_from(self).expect("an Airframe always converts to a table");
        let mut out = Vec::new();
        for (key, value) in &table {
            match value {
                toml::Value::Float(v) => out.push((key.clone(), *v)),
                toml::Value::Table(inner) => {
                    for (k, v) in inner {
                        if let toml::Value::Float(v) = v {
                            out.push((format!("{key}.{k}"), *v));
                        }
                    }
                }
                _ => {}
            }
        }
        out
    }

    /// Checks every field; the error names the first bad one as `airframe.<field>`.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in self.numeric_fields() {
            if !value.is_finite() {
                return Err(Error::invalid(
                    format!("airframe.{name}"),
                    format!("must be finite, got {value}"),
                ));
            }
        }
        let mut positive = vec![
            ("mass", self.mass),
            ("jx", self.jx),
            ("jy", self.jy),
            ("jz", self.jz),
            ("wing_area", self.wing_area),
            ("span", self.span),
            ("chord", self.chord),
            ("s_prop", self.s_prop),
            ("rho", self.rho),
            ("gravity", self.gravity),
            ("k_motor", self.k_motor),
            ("stall_blend_rate", self.stall_blend_rate),
            ("alpha0", self.alpha0),
            ("elevon_limit", self.elevon_limit),
        ];
        if let DragModel::Polar { oswald, .. } = self.drag {
            positive.push(("drag.oswald", oswald));
        }
        for (name, value) in positive {
            if value <= 0.0 {
                return Err(Error::invalid(
                    format!("airframe.{name}"),
                    format!("must be positive, got {value}"),
                ));
            }
        }
        // The inertia tensor [[jx, 0, -jxz], [0, jy, 0], [-jxz, 0, jz]] is positive
        // definite iff its diagonal is positive (checked above) and jx jz > jxz².
        if self.jx * self.jz - self.jxz * self.jxz <= 0.0 {
            // Any of the three can be the culprit: name them all, with their values.
            return Err(Error::invalid(
                "airframe.jx/jz/jxz",
                format!(
                    "the inertia tensor is not positive definite: jx*jz = {:e} must exceed jxz^2 = {:e} (jx = {:?}, jz = {:?}, jxz = {:?})",
                    self.jx * self.jz,
                    self.jxz * self.jxz,
                    self.jx,
                    self.jz,
                    self.jxz
                ),
            ));
        }
        if self.elevon_limit >= PI / 2.0 {
            return Err(Error::invalid(
                "airframe.elevon_limit",
                format!("must be below pi/2 rad, got {}", self.elevon_limit),
            ));
        }
        Ok(())
    }

    /// Parses TOML text: every field is required, unknown fields are errors, and the
    /// error names the field (with a "did you mean" for a misspelling) or the line and
    /// column of a syntax error.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let airframe: Airframe = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
        airframe.validate()?;
        Ok(airframe)
    }

    /// Serializes every field to TOML.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("an Airframe of plain numbers always serializes")
    }

    /// The airframe with some fields replaced (`name → value`; `drag` and `pitch_stall`
    /// take tables), validated; unknown names and values of the wrong type are errors
    /// naming the field.
    pub fn with_overrides(&self, overrides: Vec<(String, toml::Value)>) -> Result<Self> {
        let mut table = toml::Table::try_from(self).expect("an Airframe always converts to a table");
        for (name, value) in overrides {
            if !table.contains_key(&name) {
                let known: Vec<&str> = table.keys().map(String::as_str).collect();
                return Err(Error::invalid(
                    format!("airframe.{name}"),
                    format!("unknown airframe field{}", did_you_mean(&name, &known)),
                ));
            }
            table.insert(name, value);
        }
        let text = toml::to_string(&table).expect("a table always serializes");
        Self::from_toml_str(&text)
    }

    /// Reads and validates a TOML file.
    pub fn from_toml_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        Self::from_toml_str(&text).map_err(|e| match e {
            Error::InvalidInput { field, reason } => Error::InvalidInput {
                field,
                reason: format!("{reason} (in {})", path.display()),
            },
            other => other,
        })
    }

    /// Writes the airframe as TOML.
    pub fn to_toml_file(&self, path: &Path) -> Result<()> {
        std::fs::write(path, self.to_toml_string()).map_err(|e| Error::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        })
    }
}

/// A TOML parse error as an [`Error::InvalidInput`] naming the field: a missing or
/// unknown field by name (with the nearest known name), anything else by line and column.
fn toml_error(text: &str, e: &toml::de::Error) -> Error {
    let message = e.message();
    let quoted = message.split('`').nth(1).unwrap_or("").to_string();
    if message.starts_with("missing field") {
        return Error::invalid(format!("airframe.{quoted}"), "missing field (every field is required)");
    }
    if message.starts_with("unknown field") {
        let expected: Vec<&str> = message.split('`').skip(3).step_by(2).collect();
        return Error::invalid(
            format!("airframe.{quoted}"),
            format!("unknown field{}", did_you_mean(&quoted, &expected)),
        );
    }
    let at = e
        .span()
        .map(|span| {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            format!(" at line {line}, column {column}")
        })
        .unwrap_or_default();
    Error::invalid("airframe", format!("{}{at}", message.trim_end()))
}

/// "; did you mean `x`?" for the known name nearest `name` (edit distance ≤ 3), else "".
fn did_you_mean(name: &str, known: &[&str]) -> String {
    known
        .iter()
        .map(|k| (edit_distance(name, k), *k))
        .filter(|(d, _)| *d <= 3)
        .min()
        .map(|(_, k)| format!("; did you mean `{k}`?"))
        .unwrap_or_default()
}

/// Levenshtein distance between two strings.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut previous = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let substitute = previous + usize::from(ca != *cb);
            previous = row[j + 1];
            row[j + 1] = substitute.min(row[j] + 1).min(previous + 1);
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::field_of;

    #[test]
    fn shipped_airframes_are_valid_and_round_trip_through_toml() {
        for name in airframe_names() {
            let af = Airframe::named(name).unwrap();
            assert_eq!(af.name, name);
            af.validate().unwrap();
            assert_eq!(Airframe::from_toml_str(&af.to_toml_string()).unwrap(), af);
        }
    }

    /// The files hold what the sources print (spot checks of each block), and the forms
    /// select the force model.
    #[test]
    fn files_hold_the_published_values() {
        let zagi = Airframe::zagi();
        assert_eq!((zagi.mass, zagi.c_n_beta, zagi.c_d_delta_e), (1.56, -0.00040, 0.3045));
        assert_eq!(zagi.elevon_limit, 25f64.to_radians());
        assert_eq!(zagi.thrust_model, ThrustModel::BeardMclain);
        assert_eq!(zagi.aero_frame, AeroFrame::Stability);
        assert_eq!(zagi.deflection_drag, DeflectionDrag::Linear);
        assert_eq!(zagi.pitch_stall, PitchStall::None);
        assert!(matches!(zagi.drag, DragModel::Polar { oswald, .. } if oswald == 0.9));
        let x8 = Airframe::x8();
        assert_eq!(
            (x8.mass, x8.jxz, x8.c_n_beta, x8.c_n_r),
            (3.364, 0.9343, 0.0283, -0.072)
        );
        assert_eq!(x8.elevon_limit, 30f64.to_radians());
        assert_eq!(x8.thrust_model, ThrustModel::DuctedFan);
        assert_eq!(x8.aero_frame, AeroFrame::Wind);
        assert_eq!(x8.deflection_drag, DeflectionDrag::Quadratic);
        assert!(matches!(x8.drag, DragModel::Polynomial { c_d_alpha2, .. } if c_d_alpha2 == 1.055470));
        assert!(matches!(x8.pitch_stall, PitchStall::FlatPlate { c_m_flat_plate } if c_m_flat_plate == -0.2168));
    }

    #[test]
    fn unknown_name_lists_the_known_ones() {
        let err = Airframe::named("cessna").unwrap_err();
        let text = err.to_string();
        assert!(text.contains("zagi") && text.contains("x8"), "{text}");
        assert_eq!(field_of(err), "airframe");
    }

    /// Every field is required: a file without one names it.
    #[test]
    fn a_missing_field_is_named() {
        let table = toml::Table::try_from(Airframe::x8()).unwrap();
        for dropped in ["mass", "c_n_r", "drag", "thrust_model", "elevon_limit"] {
            let mut partial = table.clone();
            partial.remove(dropped);
            let err = Airframe::from_toml_str(&toml::to_string(&partial).unwrap()).unwrap_err();
            assert_eq!(field_of(err), format!("airframe.{dropped}"));
        }
        let mut partial = table.clone();
        partial["drag"].as_table_mut().unwrap().remove("c_d_beta2");
        let err = Airframe::from_toml_str(&toml::to_string(&partial).unwrap()).unwrap_err();
        assert_eq!(field_of(err), "airframe.c_d_beta2");
    }

    #[test]
    fn a_misspelled_field_is_named_with_the_nearest_one() {
        let text = Airframe::zagi().to_toml_string().replace("mass =", "masss =");
        let err = Airframe::from_toml_str(&text).unwrap_err();
        let message = err.to_string();
        assert!(message.contains("did you mean `mass`"), "{message}");
        assert_eq!(field_of(err), "airframe.masss");
    }

    #[test]
    fn a_syntax_error_gives_line_and_column() {
        let text = "name = \"x\"\nmass = = 2\n";
        let message = Airframe::from_toml_str(text).unwrap_err().to_string();
        assert!(message.contains("line 2, column"), "{message}");
    }

    #[test]
    fn overrides_replace_fields_and_are_validated() {
        let af = Airframe::zagi()
            .with_overrides(vec![("mass".into(), toml::Value::Float(2.5))])
            .unwrap();
        assert_eq!(af.mass, 2.5);
        let err = Airframe::zagi()
            .with_overrides(vec![("mass".into(), toml::Value::Float(-1.0))])
            .unwrap_err();
        assert_eq!(field_of(err), "airframe.mass");
        let err = Airframe::zagi()
            .with_overrides(vec![("wingspan".into(), toml::Value::Float(1.0))])
            .unwrap_err();
        assert_eq!(field_of(err), "airframe.wingspan");
        let err = Airframe::x8()
            .with_overrides(vec![("jxz".into(), toml::Value::Float(f64::NAN))])
            .unwrap_err();
        assert_eq!(field_of(err), "airframe.jxz");
    }

    #[test]
    fn invalid_values_name_the_field() {
        let bad = Airframe {
            mass: 0.0,
            ..Airframe::zagi()
        };
        assert_eq!(field_of(bad.validate().unwrap_err()), "airframe.mass");
        let bad = Airframe {
            jy: -1.0,
            ..Airframe::zagi()
        };
        assert_eq!(field_of(bad.validate().unwrap_err()), "airframe.jy");
        let bad = Airframe {
            wing_area: f64::NAN,
            ..Airframe::zagi()
        };
        assert_eq!(field_of(bad.validate().unwrap_err()), "airframe.wing_area");
        let bad = Airframe {
            c_m_alpha: f64::INFINITY,
            ..Airframe::zagi()
        };
        assert_eq!(field_of(bad.validate().unwrap_err()), "airframe.c_m_alpha");
        let bad = Airframe {
            jxz: 0.2,
            ..Airframe::zagi()
        };
        assert_eq!(field_of(bad.validate().unwrap_err()), "airframe.jx/jz/jxz");
        let bad = Airframe {
            pitch_stall: PitchStall::FlatPlate {
                c_m_flat_plate: f64::NAN,
            },
            ..Airframe::x8()
        };
        assert_eq!(
            field_of(bad.validate().unwrap_err()),
            "airframe.pitch_stall.c_m_flat_plate"
        );
    }

    #[test]
    fn thrust_fraction_inverts_for_both_laws() {
        for model in [ThrustModel::BeardMclain, ThrustModel::DuctedFan] {
            for va in [8.0, 15.0, 25.0] {
                assert_eq!(model.fraction(30.0, va, 0.0), 0.0);
                approx::assert_relative_eq!(model.fraction(30.0, va, 1.0), 1.0, max_relative = 1e-14);
                for dt in [0.05, 0.3, 0.8] {
                    let s = model.fraction(30.0, va, dt);
                    approx::assert_relative_eq!(model.throttle_for_fraction(30.0, va, s), dt, max_relative = 1e-12);
                    let h = 1e-6;
                    let slope = (model.fraction(30.0, va, dt + h) - model.fraction(30.0, va, dt - h)) / (2.0 * h);
                    approx::assert_relative_eq!(model.fraction_slope(30.0, va, dt), slope, max_relative = 1e-7);
                }
            }
        }
    }

    #[test]
    fn induced_drag_factor_matches_hand_value() {
        // AR = 1.4224² / 0.2589 = 7.8147, k = 1 / (π 0.9 AR) = 0.045258.
        let k = crate::dynamics::aero::induced_drag_factor(&Airframe::zagi(), 0.9);
        approx::assert_relative_eq!(k, 0.045258, max_relative = 1e-4);
    }
}
