//! Design numerics the autopilot families share: the operating point, tracking
//! coordinates of the linear models, integral augmentation and the stability check.
//!
//! Every designed closed loop (the PID loops closed on the 5-state linear models with
//! their integrators, and both LQR loops) is checked for stability at construction
//! ([`Error::Numerical`] otherwise); the eigenvalues are kept in [`ClosedLoops`].

use nalgebra::DMatrix;

use crate::analysis::linearize::{linearize, Linearization};
use crate::analysis::trim::{trim_six_dof, TrimTarget};
use crate::dynamics::models::six_dof::SixDof;
use crate::error::{Error, Result};

/// Trim and linearize an airframe at an operating point.
pub fn operating_point(model: &SixDof, target: &TrimTarget) -> Result<Linearization> {
    let trim = trim_six_dof(model, target)?;
    Ok(linearize(model, &trim))
}

/// The trim flight of `lin` (calm air, wings level, on course 0, 100 m up) and the
/// approach commands that ask for exactly it: the autopilots' tests start from it.
#[cfg(test)]
pub(crate) fn trim_flight(lin: &Linearization) -> (crate::control::Flight, crate::control::commands::Commands) {
    use crate::control::commands::{Commands, FlightMode, PathTrack};
    let t = &lin.trim;
    let (va, gamma) = (t.target.va, t.target.gamma);
    let flight = crate::control::Flight {
        h: 100.0,
        vx: va * gamma.cos(),
        h_dot: va * gamma.sin(),
        ground_speed: va * gamma.cos(),
        va,
        alpha: t.alpha,
        theta: t.theta,
        ..Default::default()
    };
    let commands = Commands {
        climb_rate: va * gamma.sin(),
        mode: FlightMode::Approach,
        path: Some(PathTrack {
            course: 0.0,
            cross_track: 0.0,
        }),
        ..Commands::hold(0.0, flight.h, va)
    };
    (flight, commands)
}

/// Eigenvalues (re, im) of the designed closed loops on the linear models.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct ClosedLoops {
    /// Lateral loop (5 states + integrators).
    pub lateral: Vec<(f64, f64)>,
    /// Longitudinal loop (5 states + integrators).
    pub longitudinal: Vec<(f64, f64)>,
}

impl ClosedLoops {
    /// Largest real part over both loops.
    pub fn max_real(&self) -> f64 {
        self.lateral
            .iter()
            .chain(&self.longitudinal)
            .map(|e| e.0)
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

pub(crate) fn eigenvalues(m: &DMatrix<f64>) -> Vec<(f64, f64)> {
    m.complex_eigenvalues().iter().map(|c| (c.re, c.im)).collect()
}

// `!(re < 0)` on purpose: a NaN eigenvalue must count as unstable.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
pub(crate) fn require_stable(what: &str, eig: &[(f64, f64)]) -> Result<()> {
    match eig.iter().find(|e| !(e.0 < 0.0)) {
        Some(e) => Err(Error::Numerical(format!(
            "the {what} closed loop is not stable: eigenvalue {:.4} {:+.4}i",
            e.0, e.1
        ))),
        None => Ok(()),
    }
}

/// Appends integrator states ẋ_I = C x to (A, B): returns ([A 0; C 0], [B; 0]).
pub(crate) fn augment(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, m, k) = (a.nrows(), b.ncols(), c.nrows());
    let mut aa = DMatrix::zeros(n + k, n + k);
    aa.view_mut((0, 0), (n, n)).copy_from(a);
    aa.view_mut((n, 0), (k, n)).copy_from(c);
    let mut bb = DMatrix::zeros(n + k, m);
    bb.view_mut((0, 0), (n, m)).copy_from(b);
    (aa, bb)
}

/// Lateral model in tracking coordinates (v, p, r, φ, χ): the similarity transform z = T x
/// whose last row is the linearized course of the full model,
/// δχ = (ṗn* δṗe − ṗe* δṗn)/V_g*² with δṗn, δṗe the position-rate rows of the 12-state
/// Jacobian. It is ψ + v/V* − (w*/V*) φ at a level trim: with α* ≠ 0, banking tilts the
/// body z axis and with it the w component of the velocity sideways.
pub(crate) fn lateral_tracking(lin: &Linearization) -> (DMatrix<f64>, DMatrix<f64>) {
    let ss = lin.lateral();
    let idx = |name: &str| lin.state_names.iter().position(|n| *n == name);
    let x = &lin.trim.state;
    let ground = crate::dynamics::models::six_dof::rotation_from_euler(x.phi, x.theta, x.psi)
        * nalgebra::Vector3::new(x.u, x.v, x.w);
    let (vn, ve) = (ground.x, ground.y);
    let vg2 = (vn * vn + ve * ve).max(1e-6);
    let mut t = DMatrix::<f64>::identity(5, 5);
    if let (Some(i_n), Some(i_e)) = (idx("pn"), idx("pe")) {
        for (j, name) in ["v", "p", "r", "phi", "psi"].iter().enumerate() {
            if let Some(col) = idx(name) {
                t[(4, j)] = (vn * lin.a[(i_e, col)] - ve * lin.a[(i_n, col)]) / vg2;
            }
        }
    }
    let t_inv = t.clone().try_inverse().unwrap_or_else(|| DMatrix::identity(5, 5));
    (&t * &ss.a * &t_inv, &t * &ss.b)
}

/// Longitudinal model in coordinates (V_a, α, q, θ, h) with the throttle-square input σ:
/// z = T x, B_σ = B_δt / (2δt*).
pub(crate) fn longitudinal_tracking(lin: &Linearization) -> (DMatrix<f64>, DMatrix<f64>) {
    let ss = lin.longitudinal();
    let va = lin.trim.target.va;
    let (s, c) = lin.trim.alpha.sin_cos();
    let mut t = DMatrix::<f64>::identity(5, 5);
    t[(0, 0)] = c;
    t[(0, 1)] = s;
    t[(1, 0)] = -s / va;
    t[(1, 1)] = c / va;
    let t_inv = t.clone().try_inverse().unwrap_or_else(|| DMatrix::identity(5, 5));
    let mut b = ss.b.clone();
    let dt = lin.trim.controls.delta_t.max(1e-6);
    for i in 0..5 {
        b[(i, 1)] /= 2.0 * dt;
    }
    (&t * &ss.a * &t_inv, &t * &b)
}
