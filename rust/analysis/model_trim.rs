//! Trim of any of the four models behind one type, with its residual
//! ‖f(x*, u*) − ẋ*‖₂ measured on the model's own derivative (horizontal position rates
//! excluded: they depend on the heading, not on the trim).

use crate::analysis::trim::{self, SixDofTrim, TrimTarget};
use crate::dynamics::integrate::StateVector;
use crate::dynamics::models::coordinated_2d::{self, Coordinated2d};
use crate::dynamics::models::point_mass_2d::{self, PointMass2d};
use crate::dynamics::models::point_mass_3d::{self, PointMass3d};
use crate::dynamics::models::six_dof::SixDof;
use crate::dynamics::models::{AirMass, Model};
use crate::dynamics::params::Airframe;
use crate::dynamics::simulator::{to_named, ModelKind};
use crate::error::Result;

/// The attitude and aerodynamic angles of a trim, where its model has them (rad).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrimAngles {
    /// Angle of attack α.
    pub alpha: Option<f64>,
    /// Sideslip β.
    pub beta: Option<f64>,
    /// Roll φ.
    pub phi: Option<f64>,
    /// Pitch θ.
    pub theta: Option<f64>,
}

/// A trim of one model.
#[derive(Debug, Clone)]
pub enum ModelTrim {
    /// 6-DoF numeric trim.
    SixDof(SixDofTrim),
    /// 3D point mass, closed form (thesis §3.2).
    PointMass3d(point_mass_3d::State, point_mass_3d::Controls),
    /// 2D coordinated flight, closed form.
    Coordinated2d(coordinated_2d::State, coordinated_2d::Controls),
    /// 2D point mass, closed form.
    PointMass2d(point_mass_2d::State, point_mass_2d::Controls),
}

/// Trims `kind` for `target`; the planar models ignore γ (they have no climb).
pub fn trim_model(kind: ModelKind, airframe: &Airframe, target: &TrimTarget) -> Result<ModelTrim> {
    airframe.validate()?;
    target.validate()?;
    Ok(match kind {
        ModelKind::SixDof => ModelTrim::SixDof(trim::trim_six_dof(&SixDof::new(airframe.clone()), target)?),
        ModelKind::PointMass3d => {
            let (x, u) = trim::trim_point_mass_3d(airframe, target)?;
            ModelTrim::PointMass3d(x, u)
        }
        ModelKind::Coordinated2d => {
            let (x, u) = trim::trim_coordinated_2d(airframe.gravity, target.va, target.radius)?;
            ModelTrim::Coordinated2d(x, u)
        }
        ModelKind::PointMass2d => {
            let (x, u) = trim::trim_point_mass_2d(target.va, target.radius)?;
            ModelTrim::PointMass2d(x, u)
        }
    })
}

fn norm_without<S: StateVector>(d: &S, skip: &[&str]) -> f64 {
    S::NAMES
        .iter()
        .zip(d.to_vec())
        .filter(|(n, _)| !skip.contains(n))
        .map(|(_, v)| v * v)
        .sum::<f64>()
        .sqrt()
}

impl ModelTrim {
    /// The trim state by field name.
    pub fn state(&self) -> Vec<(&'static str, f64)> {
        match self {
            ModelTrim::SixDof(t) => to_named(&t.state),
            ModelTrim::PointMass3d(x, _) => to_named(x),
            ModelTrim::Coordinated2d(x, _) => to_named(x),
            ModelTrim::PointMass2d(x, _) => to_named(x),
        }
    }

    /// The trim controls by name; the 6-DoF adds the physical elevons.
    pub fn controls(&self) -> Vec<(&'static str, f64)> {
        match self {
            ModelTrim::SixDof(t) => {
                let (right, left) = t.elevons();
                let mut pairs = to_named(&t.controls);
                pairs.extend([("elevon_right", right), ("elevon_left", left)]);
                pairs
            }
            ModelTrim::PointMass3d(_, u) => to_named(u),
            ModelTrim::Coordinated2d(_, u) => to_named(u),
            ModelTrim::PointMass2d(_, u) => to_named(u),
        }
    }

    /// (α, β, φ, θ) where the model has them (α and β only in the 6-DoF).
    pub fn angles(&self) -> TrimAngles {
        let none = TrimAngles::default();
        match self {
            ModelTrim::SixDof(t) => TrimAngles {
                alpha: Some(t.alpha),
                beta: Some(t.beta),
                phi: Some(t.phi),
                theta: Some(t.theta),
            },
            ModelTrim::PointMass3d(x, _) => TrimAngles {
                phi: Some(x.phi),
                ..none
            },
            ModelTrim::Coordinated2d(x, _) => TrimAngles {
                phi: Some(x.phi),
                ..none
            },
            ModelTrim::PointMass2d(..) => none,
        }
    }

    /// ‖f(x*, u*) − ẋ*‖₂ on the model's own derivative.
    pub fn residual(&self, airframe: &Airframe, target: &TrimTarget) -> f64 {
        let calm = AirMass::default();
        let turn_rate = |v: f64| {
            if target.radius.is_finite() {
                v / target.radius
            } else {
                0.0
            }
        };
        match self {
            ModelTrim::SixDof(t) => t.residual,
            ModelTrim::PointMass3d(x, u) => {
                let mut d = PointMass3d {
                    airframe: airframe.clone(),
                }
                .derivative(x, u, &calm);
                d.z += x.v * x.gamma.sin();
                d.psi -= turn_rate(x.v) * x.gamma.cos();
                norm_without(&d, &["x", "y"])
            }
            ModelTrim::Coordinated2d(x, u) => {
                let mut d = Coordinated2d {
                    gravity: airframe.gravity,
                }
                .derivative(x, u, &calm);
                d.psi -= turn_rate(x.v);
                norm_without(&d, &["x", "y"])
            }
            ModelTrim::PointMass2d(x, u) => {
                let mut d = PointMass2d.derivative(x, u, &calm);
                d.psi -= turn_rate(x.v);
                norm_without(&d, &["x", "y"])
            }
        }
    }
}
