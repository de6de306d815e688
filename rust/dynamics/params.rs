//! Airframe parameters: the Zagi flying wing of Beard & McLain, Table E.1, by default.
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

/// How elevon deflection adds drag: the one place that says which form serves what.
///
/// Table E.1's C_Dδe > 0 with the Zagi's negative trim elevator makes the published linear
/// term negative: at the approach trim (13 m/s, 4° descent) the total C_D is −0.073, the
/// propeller brakes at about −3.1 N, and a flare that raises the elevons lowers the drag.
/// The thesis' scenarios and trims keep the published form (level flight at 15–20 m/s
/// needs it); a plant meant to be real (the landing task's `realistic` plant) uses
/// [`DeflectionDrag::Absolute`], with which the approach at 11–15 m/s still trims on 3–5°
/// descents (tests in `aero` and `trim`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum DeflectionDrag {
    /// `C_D_delta_e δe`, as printed in the thesis (eq. 2.69) and the book (eq. 4.11).
    /// The default: it is the published model, and it leaves level trims up to 20 m/s and
    /// beyond, at the price of a drag that falls below C_D0 when δe < 0, so the level trim
    /// needs a braking (windmilling) propeller.
    #[default]
    Linear,
    /// `C_D_delta_e |δe|`: deflection always adds drag, but with k_motor = 20 no level trim
    /// exists above about 14 m/s.
    Absolute,
}

impl std::str::FromStr for DeflectionDrag {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        crate::error::by_name("deflection_drag", s, &DeflectionDrag::ALL, DeflectionDrag::name)
    }
}

impl DeflectionDrag {
    /// Both forms.
    pub const ALL: [DeflectionDrag; 2] = [DeflectionDrag::Linear, DeflectionDrag::Absolute];

    /// The name used in TOML files and by the bindings.
    pub fn name(&self) -> &'static str {
        match self {
            DeflectionDrag::Linear => "linear",
            DeflectionDrag::Absolute => "absolute",
        }
    }
}

/// Rigid-body, aerodynamic, propulsion and control-limit parameters of one airframe.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Airframe {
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
    /// Propeller disc area S_prop, m².
    pub s_prop: f64,
    /// Air density ρ, kg/m³.
    pub rho: f64,
    /// Gravitational acceleration g, m/s².
    pub gravity: f64,
    /// Motor constant k_motor: the exit speed at full throttle, m/s.
    pub k_motor: f64,
    /// Propeller torque constant k_T_p (zero for the Zagi; kept for completeness).
    pub k_t_p: f64,
    /// Propeller speed constant k_Ω (zero for the Zagi).
    pub k_omega: f64,
    /// Propeller efficiency coefficient C_prop.
    pub c_prop: f64,
    /// Oswald efficiency factor e.
    pub oswald: f64,
    /// Lift coefficient at α = 0.
    pub c_l_0: f64,
    /// Lift-curve slope, 1/rad.
    pub c_l_alpha: f64,
    /// Lift due to pitch rate.
    pub c_l_q: f64,
    /// Lift due to elevator, 1/rad.
    pub c_l_delta_e: f64,
    /// Zero-lift drag coefficient C_D0 (used in the thesis' polar, eq. 2.69).
    pub c_d_0: f64,
    /// Linearized drag slope C_D_alpha, 1/rad (used in the airspeed transfer function only;
    /// the model's drag is the quadratic polar).
    pub c_d_alpha: f64,
    /// Parasitic drag C_D_p (the book's eq. 4.11 uses it in place of C_D0; unused by the
    /// thesis' polar, kept so the file round-trips Table E.1).
    pub c_d_p: f64,
    /// Drag due to pitch rate.
    pub c_d_q: f64,
    /// Drag due to elevator, 1/rad; its form is chosen by `deflection_drag`.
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
    /// Stall blending rate M of the sigmoid σ(α).
    pub stall_blend_rate: f64,
    /// Stall blending angle α0, rad.
    pub alpha0: f64,
    /// Zero-lift angle ε of Table E.1, rad (unused by the thesis' model).
    pub epsilon: f64,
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

impl Airframe {
    /// The Zagi flying wing, Beard & McLain Table E.1 (C_n_beta = −0.00040 and
    /// C_D_delta_e = 0.3045 as in the book), g = 9.81 m/s².
    ///
    /// Elevon limit: ±25° per elevon. The 10 m/s level trim needs about −16° on both
    /// elevons, so ±25° keeps about ±9° of differential (aileron) authority at the slowest
    /// trim and far more on approach; hobby Zagi builds are set up with similar throws.
    pub fn zagi() -> Self {
        Airframe {
            mass: 1.56,
            jx: 0.1147,
            jy: 0.0576,
            jz: 0.1712,
            jxz: 0.0015,
            wing_area: 0.2589,
            span: 1.4224,
            chord: 0.3302,
            s_prop: 0.0314,
            rho: 1.2682,
            gravity: 9.81,
            k_motor: 20.0,
            k_t_p: 0.0,
            k_omega: 0.0,
            c_prop: 1.0,
            oswald: 0.9,
            c_l_0: 0.09167,
            c_l_alpha: 3.5016,
            c_l_q: 2.8932,
            c_l_delta_e: 0.2724,
            c_d_0: 0.01631,
            c_d_alpha: 0.2108,
            c_d_p: 0.0254,
            c_d_q: 0.0,
            c_d_delta_e: 0.3045,
            deflection_drag: DeflectionDrag::Linear,
            c_m_0: -0.02338,
            c_m_alpha: -0.5675,
            c_m_q: -1.3990,
            c_m_delta_e: -0.3254,
            stall_blend_rate: 50.0,
            alpha0: 0.4712,
            epsilon: 0.1592,
            c_y_0: 0.0,
            c_y_beta: -0.07359,
            c_y_p: 0.0,
            c_y_r: 0.0,
            c_y_delta_a: 0.0,
            c_ell_0: 0.0,
            c_ell_beta: -0.02854,
            c_ell_p: -0.3209,
            c_ell_r: 0.03066,
            c_ell_delta_a: 0.1682,
            c_n_0: 0.0,
            c_n_beta: -0.00040,
            c_n_p: -0.01297,
            c_n_r: -0.00434,
            c_n_delta_a: -0.00328,
            elevon_limit: 25f64.to_radians(),
        }
    }

    /// Aspect ratio b²/S.
    pub fn aspect_ratio(&self) -> f64 {
        self.span * self.span / self.wing_area
    }

    /// Induced-drag factor k_D/L = 1/(π e AR) (thesis eq. 2.70).
    pub fn k_induced(&self) -> f64 {
        1.0 / (PI * self.oswald * self.aspect_ratio())
    }

    /// Every numeric field with its name, in declaration order.
    pub fn numeric_fields(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("mass", self.mass),
            ("jx", self.jx),
            ("jy", self.jy),
            ("jz", self.jz),
            ("jxz", self.jxz),
            ("wing_area", self.wing_area),
            ("span", self.span),
            ("chord", self.chord),
            ("s_prop", self.s_prop),
            ("rho", self.rho),
            ("gravity", self.gravity),
            ("k_motor", self.k_motor),
            ("k_t_p", self.k_t_p),
            ("k_omega", self.k_omega),
            ("c_prop", self.c_prop),
            ("oswald", self.oswald),
            ("c_l_0", self.c_l_0),
            ("c_l_alpha", self.c_l_alpha),
            ("c_l_q", self.c_l_q),
            ("c_l_delta_e", self.c_l_delta_e),
            ("c_d_0", self.c_d_0),
            ("c_d_alpha", self.c_d_alpha),
            ("c_d_p", self.c_d_p),
            ("c_d_q", self.c_d_q),
            ("c_d_delta_e", self.c_d_delta_e),
            ("c_m_0", self.c_m_0),
            ("c_m_alpha", self.c_m_alpha),
            ("c_m_q", self.c_m_q),
            ("c_m_delta_e", self.c_m_delta_e),
            ("stall_blend_rate", self.stall_blend_rate),
            ("alpha0", self.alpha0),
            ("epsilon", self.epsilon),
            ("c_y_0", self.c_y_0),
            ("c_y_beta", self.c_y_beta),
            ("c_y_p", self.c_y_p),
            ("c_y_r", self.c_y_r),
            ("c_y_delta_a", self.c_y_delta_a),
            ("c_ell_0", self.c_ell_0),
            ("c_ell_beta", self.c_ell_beta),
            ("c_ell_p", self.c_ell_p),
            ("c_ell_r", self.c_ell_r),
            ("c_ell_delta_a", self.c_ell_delta_a),
            ("c_n_0", self.c_n_0),
            ("c_n_beta", self.c_n_beta),
            ("c_n_p", self.c_n_p),
            ("c_n_r", self.c_n_r),
            ("c_n_delta_a", self.c_n_delta_a),
            ("elevon_limit", self.elevon_limit),
        ]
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
        let positive = [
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
            ("oswald", self.oswald),
            ("stall_blend_rate", self.stall_blend_rate),
            ("alpha0", self.alpha0),
            ("elevon_limit", self.elevon_limit),
        ];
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

    /// Parses TOML text; missing fields take the Zagi's values, unknown fields are errors.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let airframe: Airframe =
            toml::from_str(text).map_err(|e| Error::invalid("airframe", e.message().to_string()))?;
        airframe.validate()?;
        Ok(airframe)
    }

    /// Serializes every field to TOML.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("an Airframe of plain numbers always serializes")
    }

    /// The airframe with some fields replaced (`name → value`), validated; unknown names
    /// and values of the wrong type are errors naming the field.
    pub fn with_overrides(&self, overrides: Vec<(String, toml::Value)>) -> Result<Self> {
        let mut table = toml::Table::try_from(self).expect("an Airframe always converts to a table");
        for (name, value) in overrides {
            if !table.contains_key(&name) {
                return Err(Error::invalid(format!("airframe.{name}"), "unknown airframe field"));
            }
            table.insert(name, value);
        }
        let airframe: Airframe = table
            .try_into()
            .map_err(|e: toml::de::Error| Error::invalid("airframe", e.message().to_string()))?;
        airframe.validate()?;
        Ok(airframe)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zagi_is_valid_and_round_trips_through_toml() {
        let zagi = Airframe::zagi();
        zagi.validate().unwrap();
        let back = Airframe::from_toml_str(&zagi.to_toml_string()).unwrap();
        assert_eq!(back, zagi);
    }

    #[test]
    fn partial_toml_overrides_the_zagi() {
        let af = Airframe::from_toml_str("mass = 2.0\ndeflection_drag = \"absolute\"\n").unwrap();
        assert_eq!(af.mass, 2.0);
        assert_eq!(af.deflection_drag, DeflectionDrag::Absolute);
        assert_eq!(af.jx, Airframe::zagi().jx);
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
    }

    #[test]
    fn unknown_toml_field_is_rejected() {
        let err = Airframe::from_toml_str("masss = 2.0").unwrap_err();
        assert!(
            matches!(err, Error::InvalidInput { ref reason, .. } if reason.contains("masss")),
            "{err}"
        );
    }

    use crate::error::field_of;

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
    }

    #[test]
    fn induced_drag_factor_matches_hand_value() {
        // AR = 1.4224² / 0.2589 = 7.8147, k = 1 / (π 0.9 AR) = 0.045258.
        approx::assert_relative_eq!(Airframe::zagi().k_induced(), 0.045258, max_relative = 1e-4);
    }
}
