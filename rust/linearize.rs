//! Linear models about a trim (book §5.5; thesis ch. 3): A = ∂f/∂x, B = ∂f/∂u of the 6-DoF
//! Euler-angle model (thesis eq. 2.48 kinematics, the same force model the simulator uses),
//! inputs (δe, δa, δt), calm air.
//!
//! ## Jacobians
//! Central differences, column by column: ∂f/∂x_i ≈ (f(x + h_i e_i) − f(x − h_i e_i)) /
//! (2 h_i) with h_i = s · max(1, |x_i|). The default s = ε^{1/3} ≈ 6·10⁻⁶ balances the
//! truncation error (∝ h²) against round-off (∝ ε/h). The divisor is the step actually
//! represented, (x_i + h_i) − (x_i − h_i), not 2h_i, which removes the representation error
//! of the perturbed point.
//!
//! ## Subsystems (book §5.5)
//! Longitudinal states (u, w, q, θ, h), inputs (δe, δt), with h = −p_d: the p_d row and
//! column of A change sign together (the similarity transform diag(…, −1)), and the p_d row
//! of B changes sign. Lateral states (v, p, r, φ, ψ), input δa. In straight wings-level
//! flight (β = 0) the two subsystems decouple exactly; in a turn they do not, and the
//! subsystem matrices are the diagonal blocks only.
//!
//! ## Transfer functions (book §5.4)
//! [`TransferFunctions`] are the coefficients of the book's *simplified* models (e.g.
//! φ/δa = a_φ2 / (s (s + a_φ1))), computed from the airframe's derivatives at the trim by
//! the book's formulas, not from the Jacobian. In straight level flight a_φ1, a_φ2, a_θ1,
//! a_θ3 and a_V2 nevertheless equal −A[p,p], B[p,δa], −A[q,q], B[q,δe] and B[u,δt]
//! exactly, which the tests check.

use nalgebra::{DMatrix, Schur};

use crate::aero;
use crate::error::{Error, Result};
use crate::integrate::StateVector;
use crate::models::six_dof::{Controls, EulerState, SixDof};
use crate::models::AirMass;
use crate::params::Airframe;
use crate::trim::SixDofTrim;

/// The default relative step s of the central differences, ≈ ε^{1/3}.
pub const DEFAULT_STEP_SCALE: f64 = 6.0e-6;

/// The central-difference step for a variable of value `x`: `scale · max(1, |x|)`.
pub fn step_size(scale: f64, x: f64) -> f64 {
    scale * x.abs().max(1.0)
}

/// Jacobian of a flat-vector function by central differences (rows: outputs, columns:
/// inputs), steps from [`step_size`]. Errors when `scale` is not finite and positive, or
/// when `f` returns vectors of different lengths.
pub fn central_difference_jacobian(f: &dyn Fn(&[f64]) -> Vec<f64>, x: &[f64], scale: f64) -> Result<DMatrix<f64>> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(Error::invalid("scale", format!("must be finite and positive, got {scale}")));
    }
    let rows = f(x).len();
    let mut jac = DMatrix::zeros(rows, x.len());
    let mut xp = x.to_vec();
    for i in 0..x.len() {
        let h = step_size(scale, x[i]);
        let (plus, minus) = (x[i] + h, x[i] - h);
        xp[i] = plus;
        let fp = f(&xp);
        xp[i] = minus;
        let fm = f(&xp);
        xp[i] = x[i];
        if fp.len() != rows || fm.len() != rows {
            return Err(Error::invalid("f", "must return vectors of one length"));
        }
        let width = plus - minus;
        for r in 0..rows {
            jac[(r, i)] = (fp[r] - fm[r]) / width;
        }
    }
    Ok(jac)
}

/// Jacobian ∂f/∂x of a map between named vectors, by central differences (rows in
/// `Y::NAMES` order, columns in `X::NAMES` order); `scale` as in [`step_size`] and
/// assumed finite and positive.
pub fn jacobian<X: StateVector, Y: StateVector>(f: impl Fn(&X) -> Y, x: &X, scale: f64) -> DMatrix<f64> {
    let x0 = x.to_vec();
    let mut jac = DMatrix::zeros(Y::NAMES.len(), x0.len());
    let mut xp = x0.clone();
    for i in 0..x0.len() {
        let h = step_size(scale, x0[i]);
        let (plus, minus) = (x0[i] + h, x0[i] - h);
        xp[i] = plus;
        let fp = f(&X::from_slice(&xp)).to_vec();
        xp[i] = minus;
        let fm = f(&X::from_slice(&xp)).to_vec();
        xp[i] = x0[i];
        let width = plus - minus;
        for (r, (a, b)) in fp.iter().zip(&fm).enumerate() {
            jac[(r, i)] = (a - b) / width;
        }
    }
    jac
}

/// A linear model ẋ = A x + B u with named states and inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// State matrix.
    pub a: DMatrix<f64>,
    /// Input matrix.
    pub b: DMatrix<f64>,
    /// State names, in row order.
    pub state_names: Vec<&'static str>,
    /// Input names, in column order of `b`.
    pub input_names: Vec<&'static str>,
}

impl StateSpace {
    /// Eigenvalues of A as (real, imaginary) pairs, from a real Schur decomposition.
    pub fn eigenvalues(&self) -> Result<Vec<(f64, f64)>> {
        if self.a.iter().any(|v| !v.is_finite()) {
            return Err(Error::Numerical("state matrix has non-finite entries".into()));
        }
        let n = self.a.nrows();
        let schur = Schur::try_new(self.a.clone(), f64::EPSILON, 1000 * n.max(1))
            .ok_or_else(|| Error::Numerical("Schur decomposition did not converge".into()))?;
        Ok(schur.complex_eigenvalues().iter().map(|c| (c.re, c.im)).collect())
    }
}

/// The linearization of the 6-DoF model about a trim.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// A = ∂f/∂x, 12 × 12, rows and columns in [`EulerState`] order.
    pub a: DMatrix<f64>,
    /// B = ∂f/∂u, 12 × 3, columns (δe, δa, δt).
    pub b: DMatrix<f64>,
    /// `EulerState::NAMES`.
    pub state_names: Vec<&'static str>,
    /// `Controls::NAMES`.
    pub input_names: Vec<&'static str>,
    /// The trim it is taken about.
    pub trim: SixDofTrim,
    /// The airframe (for the transfer-function coefficients).
    pub airframe: Airframe,
}

/// Linearizes the 6-DoF model about `trim` with the default step ([`DEFAULT_STEP_SCALE`]).
pub fn linearize(model: &SixDof, trim: &SixDofTrim) -> Linearization {
    linearize_unchecked(model, trim, DEFAULT_STEP_SCALE)
}

/// Linearizes with the relative step `scale` (see [`step_size`]); errors unless `scale` is
/// finite and positive.
pub fn linearize_with_step(model: &SixDof, trim: &SixDofTrim, scale: f64) -> Result<Linearization> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(Error::invalid("scale", format!("must be finite and positive, got {scale}")));
    }
    Ok(linearize_unchecked(model, trim, scale))
}

fn linearize_unchecked(model: &SixDof, trim: &SixDofTrim, scale: f64) -> Linearization {
    let air = AirMass::default();
    let a = jacobian(|x: &EulerState| model.euler_derivative(x, &trim.controls, &air), &trim.state, scale);
    let b = jacobian(|u: &Controls| model.euler_derivative(&trim.state, u, &air), &trim.controls, scale);
    Linearization {
        a,
        b,
        state_names: EulerState::NAMES.to_vec(),
        input_names: Controls::NAMES.to_vec(),
        trim: *trim,
        airframe: model.airframe.clone(),
    }
}

/// Index of a field name (the names are the crate's own constants, so absence is a bug in
/// this file, caught by the tests).
fn index_of(names: &[&str], name: &str) -> usize {
    names.iter().position(|n| *n == name).unwrap_or(usize::MAX)
}

impl Linearization {
    /// A subsystem: states (name in the full model, sign) and inputs. A state taken with
    /// sign −1 is −x_i; the similarity transform flips its row and column of A and its row
    /// of B together.
    fn subsystem(&self, states: &[(&'static str, &'static str, f64)], inputs: &[&'static str]) -> StateSpace {
        let rows: Vec<(usize, f64)> = states.iter().map(|(_, full, s)| (index_of(&self.state_names, full), *s)).collect();
        let cols: Vec<usize> = inputs.iter().map(|n| index_of(&self.input_names, n)).collect();
        let n = rows.len();
        let a = DMatrix::from_fn(n, n, |i, j| rows[i].1 * rows[j].1 * self.a[(rows[i].0, rows[j].0)]);
        let b = DMatrix::from_fn(n, cols.len(), |i, k| rows[i].1 * self.b[(rows[i].0, cols[k])]);
        StateSpace {
            a,
            b,
            state_names: states.iter().map(|(name, _, _)| *name).collect(),
            input_names: inputs.to_vec(),
        }
    }

    /// Longitudinal subsystem: states (u, w, q, θ, h) with h = −p_d, inputs (δe, δt).
    pub fn longitudinal(&self) -> StateSpace {
        self.subsystem(
            &[("u", "u", 1.0), ("w", "w", 1.0), ("q", "q", 1.0), ("theta", "theta", 1.0), ("h", "pd", -1.0)],
            &["delta_e", "delta_t"],
        )
    }

    /// Lateral subsystem: states (v, p, r, φ, ψ), input δa.
    pub fn lateral(&self) -> StateSpace {
        self.subsystem(
            &[("v", "v", 1.0), ("p", "p", 1.0), ("r", "r", 1.0), ("phi", "phi", 1.0), ("psi", "psi", 1.0)],
            &["delta_a"],
        )
    }

    /// The book's transfer-function coefficients at this trim (see [`transfer_functions`]).
    pub fn transfer_functions(&self) -> TransferFunctions {
        transfer_functions(&self.airframe, &self.trim)
    }

    /// The dynamic modes of the longitudinal and lateral subsystems (eigenvalues of their
    /// 5 × 5 matrices), named as described in [`Mode`].
    pub fn modes(&self) -> Result<Vec<Mode>> {
        let mut modes = longitudinal_modes(&self.longitudinal().eigenvalues()?);
        modes.extend(lateral_modes(&self.lateral().eigenvalues()?));
        Ok(modes)
    }
}

/// Coefficients of the book's simplified transfer functions (book §5.4):
/// φ/δa = a_φ2 / (s (s + a_φ1)), θ/δe = a_θ3 / (s² + a_θ1 s + a_θ2),
/// Va/δt = a_V2 / (s + a_V1) (with the disturbance input a_V3 θ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransferFunctions {
    /// a_φ1 = −½ρVa²Sb C_p_p b/(2Va), 1/s.
    pub a_phi1: f64,
    /// a_φ2 = ½ρVa²Sb C_p_δa, 1/s².
    pub a_phi2: f64,
    /// a_θ1 = −(ρVa²cS/2J_y) C_m_q c/(2Va), 1/s.
    pub a_theta1: f64,
    /// a_θ2 = −(ρVa²cS/2J_y) C_m_α, 1/s².
    pub a_theta2: f64,
    /// a_θ3 = (ρVa²cS/2J_y) C_m_δe, 1/s².
    pub a_theta3: f64,
    /// a_V1 = (ρVa S/m)(C_D0 + C_Dα α* + C_Dδe δe*) − (1/m) ∂T/∂Va, 1/s.
    pub a_v1: f64,
    /// a_V2 = (1/m) ∂T/∂δt, m/s².
    pub a_v2: f64,
    /// a_V3 = g cos(θ* − α*), m/s² (the book prints θ* − χ*, a typo).
    pub a_v3: f64,
}

/// The book's transfer-function coefficients (book §5.4, autopilot.md) at a trim.
///
/// C_p_p = Γ3 C_ℓ_p + Γ4 C_n_p and C_p_δa = Γ3 C_ℓ_δa + Γ4 C_n_δa with Γ3 = J_z/Γ,
/// Γ4 = J_xz/Γ, Γ = J_x J_z − J_xz² (book eq. 3.13). a_V1 uses the book's linear drag
/// C_D0 + C_Dα α* plus the airframe's elevator-drag form at δe* (`C_Dδe δe*` or
/// `C_Dδe |δe*|`), not the quadratic polar the model flies. ∂T/∂Va and ∂T/∂δt are taken
/// from the model's propeller ([`aero::thrust`]) by central differences (exact: thrust is
/// quadratic in both).
pub fn transfer_functions(af: &Airframe, trim: &SixDofTrim) -> TransferFunctions {
    let va = trim.target.va;
    let (alpha, delta_e, delta_t) = (trim.alpha, trim.controls.delta_e, trim.controls.delta_t);
    let big_gamma = af.jx * af.jz - af.jxz * af.jxz;
    let (g3, g4) = (af.jz / big_gamma, af.jxz / big_gamma);
    let c_p_p = g3 * af.c_ell_p + g4 * af.c_n_p;
    let c_p_delta_a = g3 * af.c_ell_delta_a + g4 * af.c_n_delta_a;
    let qbar = 0.5 * af.rho * va * va;
    let pitch = qbar * af.chord * af.wing_area / af.jy;
    let h_v = 1e-3 * va.max(1.0);
    let dt_dva = (aero::thrust(af, va + h_v, delta_t) - aero::thrust(af, va - h_v, delta_t)) / (2.0 * h_v);
    let h_t = 1e-3;
    let dt_ddt = (aero::thrust(af, va, delta_t + h_t) - aero::thrust(af, va, delta_t - h_t)) / (2.0 * h_t);
    let c_d = af.c_d_0 + af.c_d_alpha * alpha + aero::deflection_drag(af, delta_e);
    TransferFunctions {
        a_phi1: -qbar * af.wing_area * af.span * c_p_p * af.span / (2.0 * va),
        a_phi2: qbar * af.wing_area * af.span * c_p_delta_a,
        a_theta1: -pitch * af.c_m_q * af.chord / (2.0 * va),
        a_theta2: -pitch * af.c_m_alpha,
        a_theta3: pitch * af.c_m_delta_e,
        a_v1: af.rho * va * af.wing_area / af.mass * c_d - dt_dva / af.mass,
        a_v2: dt_ddt / af.mass,
        a_v3: af.gravity * (trim.theta - alpha).cos(),
    }
}

/// One dynamic mode: a real root or a complex pair (listed once, with imag > 0).
///
/// Names. Longitudinal: the two fastest roots are `short_period`, the next two `phugoid`
/// (whether they form a pair or split into two real roots), the root nearest zero
/// `altitude`. Lateral: the root nearest zero is `heading`; a complex pair is
/// `dutch_roll`; of the real roots the fastest is `roll`, the slowest `spiral`, and any
/// others (a Dutch roll split into two real roots) `dutch_roll`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// Mode name (see above).
    pub name: &'static str,
    /// `"longitudinal"` or `"lateral"`.
    pub subsystem: &'static str,
    /// Real part of the eigenvalue, 1/s.
    pub real: f64,
    /// Imaginary part, rad/s (≥ 0).
    pub imag: f64,
    /// Natural frequency |λ|, rad/s.
    pub wn: f64,
    /// Damping ratio −Re λ / |λ| (±1 for real roots: + stable; 0 for a zero root).
    pub zeta: f64,
    /// −1/Re λ for a real root, s (negative: an unstable root's e-folding time); `None` for
    /// a complex pair or a zero root.
    pub time_constant: Option<f64>,
}

/// |λ| below which a root counts as zero (an integrator state), 1/s.
pub const ZERO_ROOT: f64 = 1e-6;

/// A root or a pair, before naming.
#[derive(Debug, Clone, Copy)]
struct Root {
    real: f64,
    imag: f64,
}

impl Root {
    fn modulus(&self) -> f64 {
        self.real.hypot(self.imag)
    }
    fn is_pair(&self) -> bool {
        self.imag > 0.0
    }
    fn slots(&self) -> usize {
        if self.is_pair() {
            2
        } else {
            1
        }
    }
    fn mode(&self, name: &'static str, subsystem: &'static str) -> Mode {
        let wn = self.modulus();
        let zero = wn <= ZERO_ROOT;
        Mode {
            name,
            subsystem,
            real: self.real,
            imag: self.imag,
            wn,
            zeta: if zero { 0.0 } else { -self.real / wn },
            time_constant: if self.is_pair() || zero { None } else { Some(-1.0 / self.real) },
        }
    }
}

/// Groups eigenvalues into real roots and pairs (one entry per pair, imag > 0), and splits
/// off the root nearest zero. Imaginary parts below a relative 1e-9 count as real.
fn group(eigenvalues: &[(f64, f64)]) -> (Option<Root>, Vec<Root>) {
    let scale = eigenvalues.iter().fold(1.0, |m: f64, (re, im)| m.max(re.hypot(*im)));
    let mut roots: Vec<Root> = eigenvalues
        .iter()
        .filter_map(|&(re, im)| {
            if im.abs() <= 1e-9 * scale {
                Some(Root { real: re, imag: 0.0 })
            } else if im > 0.0 {
                Some(Root { real: re, imag: im })
            } else {
                None
            }
        })
        .collect();
    roots.sort_by(|a, b| b.modulus().total_cmp(&a.modulus()));
    let zero = roots.iter().rposition(|r| !r.is_pair()).map(|i| roots.remove(i));
    (zero, roots)
}

fn longitudinal_modes(eigenvalues: &[(f64, f64)]) -> Vec<Mode> {
    let (zero, roots) = group(eigenvalues);
    let mut modes = Vec::new();
    let mut fast_slots = 0;
    for r in roots {
        // Fastest first: the first two slots are the short period.
        let name = if fast_slots + r.slots() <= 2 { "short_period" } else { "phugoid" };
        if name == "short_period" {
            fast_slots += r.slots();
        } else {
            fast_slots = 2;
        }
        modes.push(r.mode(name, "longitudinal"));
    }
    modes.extend(zero.map(|r| r.mode("altitude", "longitudinal")));
    modes
}

fn lateral_modes(eigenvalues: &[(f64, f64)]) -> Vec<Mode> {
    let (zero, roots) = group(eigenvalues);
    let reals: Vec<usize> = (0..roots.len()).filter(|&i| !roots[i].is_pair()).collect();
    let mut modes = Vec::new();
    for (i, r) in roots.iter().enumerate() {
        let name = if r.is_pair() {
            "dutch_roll"
        } else if reals.first() == Some(&i) {
            "roll"
        } else if reals.len() > 1 && reals.last() == Some(&i) {
            "spiral"
        } else {
            "dutch_roll"
        };
        modes.push(r.mode(name, "lateral"));
    }
    modes.extend(zero.map(|r| r.mode("heading", "lateral")));
    modes
}
