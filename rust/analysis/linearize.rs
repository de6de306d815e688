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
//! a_θ3 and a_V2 nevertheless equal −∂ṗ/∂p, ∂ṗ/∂δa, −∂q̇/∂q, ∂q̇/∂δe and ∂u̇/∂δt of the
//! Jacobian exactly, which the tests check.

use nalgebra::{DMatrix, Schur};

use crate::analysis::numerics::{jacobian, DEFAULT_STEP_SCALE};
use crate::analysis::trim::SixDofTrim;
use crate::dynamics::aero;
use crate::dynamics::integrate::StateVector;
use crate::dynamics::models::six_dof::{Controls, EulerState, SixDof};
use crate::dynamics::models::AirMass;
use crate::dynamics::params::Airframe;
use crate::error::{Error, Result};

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

/// Linearizes with the relative step `scale` (see [`step_size`](crate::analysis::numerics::step_size)); errors unless `scale` is
/// finite and positive.
pub fn linearize_with_step(model: &SixDof, trim: &SixDofTrim, scale: f64) -> Result<Linearization> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(Error::invalid(
            "scale",
            format!("must be finite and positive, got {scale}"),
        ));
    }
    Ok(linearize_unchecked(model, trim, scale))
}

fn linearize_unchecked(model: &SixDof, trim: &SixDofTrim, scale: f64) -> Linearization {
    let air = AirMass::default();
    let a = jacobian(
        |x: &EulerState| model.euler_derivative(x, &trim.controls, &air),
        &trim.state,
        scale,
    );
    let b = jacobian(
        |u: &Controls| model.euler_derivative(&trim.state, u, &air),
        &trim.controls,
        scale,
    );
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
/// this file, caught by the tests; it then reads as NaN below, not as a panic).
fn index_of(names: &[&str], name: &str) -> usize {
    names.iter().position(|n| *n == name).unwrap_or(usize::MAX)
}

/// Entry (i, j) of `m`, NaN when out of range (a caller may have replaced the public
/// matrices with ones of another shape).
fn entry(m: &DMatrix<f64>, i: usize, j: usize) -> f64 {
    m.get((i, j)).copied().unwrap_or(f64::NAN)
}

impl Linearization {
    /// A subsystem: states (name, name in [`EulerState`], sign) and inputs. A state taken
    /// with sign −1 is −x_i; the similarity transform flips its row and column of A and its
    /// row of B together.
    fn subsystem(&self, states: &[(&'static str, &'static str, f64)], inputs: &[&'static str]) -> StateSpace {
        let rows: Vec<(usize, f64)> = states
            .iter()
            .map(|(_, full, s)| (index_of(EulerState::NAMES, full), *s))
            .collect();
        let cols: Vec<usize> = inputs.iter().map(|n| index_of(Controls::NAMES, n)).collect();
        let n = rows.len();
        let a = DMatrix::from_fn(n, n, |i, j| {
            rows[i].1 * rows[j].1 * entry(&self.a, rows[i].0, rows[j].0)
        });
        let b = DMatrix::from_fn(n, cols.len(), |i, k| rows[i].1 * entry(&self.b, rows[i].0, cols[k]));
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
            &[
                ("u", "u", 1.0),
                ("w", "w", 1.0),
                ("q", "q", 1.0),
                ("theta", "theta", 1.0),
                ("h", "pd", -1.0),
            ],
            &["delta_e", "delta_t"],
        )
    }

    /// Lateral subsystem: states (v, p, r, φ, ψ), input δa.
    pub fn lateral(&self) -> StateSpace {
        self.subsystem(
            &[
                ("v", "v", 1.0),
                ("p", "p", 1.0),
                ("r", "r", 1.0),
                ("phi", "phi", 1.0),
                ("psi", "psi", 1.0),
            ],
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
    let c_d = aero::transfer_function_drag(af, alpha) + aero::deflection_drag(af, delta_e);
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
///
/// For the Zagi the names are conventional more than descriptive: with C_n_β ≈ 0 there is
/// hardly any weathercock stiffness, and the lightly damped lateral pair (≈ 1.2 rad/s) is
/// mostly a bank–sideslip oscillation (bank makes sideslip through gravity, the dihedral
/// effect C_ℓ_β rolls back): with the roll rate quasi-steady, ω² ≈ g |∂ṗ/∂v| / |∂ṗ/∂p|
/// (1.11 rad/s at 12 m/s against the exact 1.17).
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
            time_constant: if self.is_pair() || zero {
                None
            } else {
                Some(-1.0 / self.real)
            },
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
        let name = if fast_slots + r.slots() <= 2 {
            "short_period"
        } else {
            "phugoid"
        };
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::trim::{trim_six_dof, TrimTarget};
    use crate::dynamics::models::six_dof;
    use crate::dynamics::simulator::Simulator;
    use crate::dynamics::wind::Wind;
    use approx::assert_relative_eq;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    const DEG: f64 = std::f64::consts::PI / 180.0;

    fn zagi() -> SixDof {
        SixDof::new(Airframe::zagi())
    }

    fn trim(va: f64, gamma: f64, radius: f64) -> SixDofTrim {
        trim_six_dof(&zagi(), &TrimTarget { va, gamma, radius }).unwrap()
    }

    fn idx(name: &str) -> usize {
        let i = index_of(EulerState::NAMES, name);
        assert!(i < EulerState::NAMES.len(), "{name}");
        i
    }

    fn input(name: &str) -> usize {
        let i = index_of(Controls::NAMES, name);
        assert!(i < Controls::NAMES.len(), "{name}");
        i
    }

    #[test]
    fn a_bad_step_scale_is_rejected() {
        let model = zagi();
        let t = trim(15.0, 0.0, f64::INFINITY);
        assert_eq!(field(linearize_with_step(&model, &t, -1.0).unwrap_err()), "scale");
    }

    use crate::error::field_of as field;

    /// Max over entries of |x − y|, relative to |y| where |y| is significant (above 1e-6 of
    /// the matrix's largest entry) and to that largest entry elsewhere.
    fn max_relative_difference(x: &DMatrix<f64>, y: &DMatrix<f64>) -> f64 {
        let scale = y.amax();
        x.iter()
            .zip(y.iter())
            .map(|(a, b)| {
                if b.abs() > 1e-6 * scale {
                    (a - b).abs() / b.abs()
                } else {
                    (a - b).abs() / scale
                }
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn jacobians_agree_at_two_step_sizes() {
        let model = zagi();
        for (va, gamma, radius) in [
            (12.0, 0.0, f64::INFINITY),
            (15.0, -3.0 * DEG, 80.0),
            (20.0, 3.0 * DEG, -150.0),
        ] {
            let t = trim(va, gamma, radius);
            let fine = linearize(&model, &t);
            let coarse = linearize_with_step(&model, &t, 1e-4).unwrap();
            let (da, db) = (
                max_relative_difference(&coarse.a, &fine.a),
                max_relative_difference(&coarse.b, &fine.b),
            );
            println!("Va {va}, gamma {gamma:.3}, R {radius}: A differs by {da:.2e}, B by {db:.2e}");
            assert!(da <= 1e-6 && db <= 1e-6, "{da:e} {db:e}");
            assert_eq!((fine.a.shape(), fine.b.shape()), ((12, 12), (12, 3)));
            assert_eq!(fine.state_names, EulerState::NAMES);
            assert_eq!(fine.input_names, Controls::NAMES);
        }
    }

    #[test]
    fn symmetric_flight_decouples_exactly() {
        let model = zagi();
        let lon = ["u", "w", "q", "theta", "pd"];
        let lat = ["v", "p", "r", "phi", "psi"];
        for (va, gamma) in [(12.0, 0.0), (15.0, 0.0), (15.0, 3.0 * DEG), (20.0, -5.0 * DEG)] {
            let lin = linearize(&model, &trim(va, gamma, f64::INFINITY));
            let mut worst: f64 = 0.0;
            for i in lon {
                for j in lat {
                    worst = worst
                        .max(lin.a[(idx(i), idx(j))].abs())
                        .max(lin.a[(idx(j), idx(i))].abs());
                }
                worst = worst.max(lin.b[(idx(i), input("delta_a"))].abs());
            }
            for j in lat {
                worst = worst
                    .max(lin.b[(idx(j), input("delta_e"))].abs())
                    .max(lin.b[(idx(j), input("delta_t"))].abs());
            }
            println!("Va {va}, gamma {gamma:.3}: largest cross term {worst:.1e}");
            assert!(worst <= 1e-9, "cross term {worst:e}");
            // ... while the coupled blocks are not empty.
            assert!(lin.a[(idx("p"), idx("v"))].abs() > 1e-3 && lin.a[(idx("q"), idx("w"))].abs() > 1e-1);
        }
        // In a turn they do couple.
        let lin = linearize(&model, &trim(15.0, 0.0, 80.0));
        assert!(lin.a[(idx("v"), idx("u"))].abs() > 1e-2);
    }

    #[test]
    fn kinematics_and_book_coefficients_match_the_jacobian() {
        let model = zagi();
        for va in [12.0, 15.0] {
            let t = trim(va, 0.0, f64::INFINITY);
            let lin = linearize(&model, &t);
            let (a, b) = (&lin.a, &lin.b);
            let th = t.theta;
            // Euler kinematics (thesis eq. 2.48) at φ = 0: θ̇ = q, φ̇ = p + r tan θ, ψ̇ = r/cos θ.
            assert_relative_eq!(a[(idx("theta"), idx("q"))], 1.0, epsilon = 1e-9);
            assert_relative_eq!(a[(idx("phi"), idx("p"))], 1.0, epsilon = 1e-9);
            assert_relative_eq!(a[(idx("phi"), idx("r"))], th.tan(), epsilon = 1e-9);
            assert_relative_eq!(a[(idx("psi"), idx("r"))], 1.0 / th.cos(), epsilon = 1e-9);
            // ṗd = −u sin θ + w cos θ at φ = ψ = 0.
            assert_relative_eq!(a[(idx("pd"), idx("u"))], -th.sin(), epsilon = 1e-9);
            assert_relative_eq!(a[(idx("pd"), idx("w"))], th.cos(), epsilon = 1e-9);
            // Nothing depends on position (constant ρ, calm air).
            for pos in ["pn", "pe", "pd"] {
                assert!(a.column(idx(pos)).iter().all(|v| *v == 0.0), "{pos}");
            }
            // h = −pd: ∂ḣ/∂θ = u cos θ + w sin θ = Va cos(θ − α) = Va in level flight.
            let long = lin.longitudinal();
            assert_relative_eq!(long.a[(4, 3)], va, max_relative = 1e-8);
            // The book's coefficients equal the Jacobian where its simplifications are exact.
            let tf = lin.transfer_functions();
            println!("Va {va}: {tf:?}");
            assert_relative_eq!(tf.a_phi1, -a[(idx("p"), idx("p"))], max_relative = 1e-7);
            assert_relative_eq!(tf.a_phi2, b[(idx("p"), input("delta_a"))], max_relative = 1e-7);
            assert_relative_eq!(tf.a_theta1, -a[(idx("q"), idx("q"))], max_relative = 1e-7);
            assert_relative_eq!(tf.a_theta3, b[(idx("q"), input("delta_e"))], max_relative = 1e-7);
            assert_relative_eq!(tf.a_v2, b[(idx("u"), input("delta_t"))], max_relative = 1e-7);
            assert_relative_eq!(tf.a_v3, model.airframe.gravity, max_relative = 1e-12);
            // a_θ2 = −(qS c/J_y) C_mα is q̇'s sensitivity to α: ∂q̇/∂w · Va at fixed u ≈ it.
            let dq_dalpha = a[(idx("q"), idx("w"))] * va / t.alpha.cos();
            assert_relative_eq!(tf.a_theta2, -dq_dalpha, max_relative = 0.05);
            // a_V1 > 0: the speed is stable to first order with the throttle held.
            assert!(tf.a_v1 > 0.0 && tf.a_phi1 > 0.0 && tf.a_theta2 > 0.0 && tf.a_theta3 < 0.0);
        }
    }

    #[test]
    fn subsystems_pick_and_flip_consistently() {
        // A random 12 × 12 / 12 × 3 pair exercises every index and sign.
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut lin = linearize(&zagi(), &trim(15.0, 0.0, f64::INFINITY));
        lin.a = DMatrix::from_fn(12, 12, |_, _| rng.random_range(-1.0..1.0));
        lin.b = DMatrix::from_fn(12, 3, |_, _| rng.random_range(-1.0..1.0));
        let long = lin.longitudinal();
        assert_eq!(long.state_names, ["u", "w", "q", "theta", "h"]);
        assert_eq!(long.input_names, ["delta_e", "delta_t"]);
        let full = ["u", "w", "q", "theta", "pd"];
        let sign = |n: &str| if n == "pd" { -1.0 } else { 1.0 };
        for (i, ni) in full.iter().enumerate() {
            for (j, nj) in full.iter().enumerate() {
                assert_eq!(long.a[(i, j)], sign(ni) * sign(nj) * lin.a[(idx(ni), idx(nj))]);
            }
            assert_eq!(long.b[(i, 0)], sign(ni) * lin.b[(idx(ni), input("delta_e"))]);
            assert_eq!(long.b[(i, 1)], sign(ni) * lin.b[(idx(ni), input("delta_t"))]);
        }
        let lat = lin.lateral();
        assert_eq!(lat.state_names, ["v", "p", "r", "phi", "psi"]);
        assert_eq!(lat.input_names, ["delta_a"]);
        for (i, ni) in lat.state_names.iter().enumerate() {
            for (j, nj) in lat.state_names.iter().enumerate() {
                assert_eq!(lat.a[(i, j)], lin.a[(idx(ni), idx(nj))]);
            }
            assert_eq!(lat.b[(i, 0)], lin.b[(idx(ni), input("delta_a"))]);
        }
        // The sign flip is a similarity transform: the eigenvalues do not change.
        let mut flipped = long.clone();
        flipped.a = DMatrix::from_fn(5, 5, |i, j| lin.a[(idx(full[i]), idx(full[j]))]);
        let mut e1 = long.eigenvalues().unwrap();
        let mut e2 = flipped.eigenvalues().unwrap();
        e1.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        e2.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        for (x, y) in e1.iter().zip(&e2) {
            assert!((x.0 - y.0).abs() < 1e-10 && (x.1 - y.1).abs() < 1e-10);
        }
    }

    #[test]
    fn linear_model_predicts_an_elevator_doublet() {
        let model = zagi();
        for va in [12.0, 15.0] {
            let t = trim(va, 0.0, f64::INFINITY);
            let lin = linearize(&model, &t);
            let doublet = |time: f64| {
                if time < 1.0 {
                    0.02
                } else if time < 2.0 {
                    -0.02
                } else {
                    0.0
                }
            };
            let dt = 0.01;
            let mut sim = Simulator::new(model.clone(), t.state.to_quaternion(), Wind::calm(), dt, 0).unwrap();
            // Linear model: δx as an EulerState so the crate's RK4 integrates it.
            let mut dx = EulerState::from_slice(&[0.0; 12]);
            let names = ["u", "w", "q", "theta", "pd"];
            let (mut peak, mut err) = ([0.0_f64; 5], [0.0_f64; 5]);
            for k in 0..300 {
                // Controls are held over each step, as in the simulator.
                let de = doublet(k as f64 * dt);
                let du = nalgebra::DVector::from_column_slice(&[de, 0.0, 0.0]);
                dx = crate::dynamics::integrate::rk4_step(&dx, dt, |x| {
                    let v = &lin.a * nalgebra::DVector::from_column_slice(&x.to_vec()) + &lin.b * &du;
                    EulerState::from_slice(v.as_slice())
                });
                let u = six_dof::Controls {
                    delta_e: t.controls.delta_e + de,
                    ..t.controls
                };
                let x = sim.step(&u).unwrap().to_euler();
                let (actual, predicted) = (x.to_vec(), dx.to_vec());
                let trim_vec = t.state.to_vec();
                for (n, name) in names.iter().enumerate() {
                    let i = idx(name);
                    let response = actual[i] - trim_vec[i];
                    peak[n] = peak[n].max(response.abs());
                    err[n] = err[n].max((response - predicted[i]).abs());
                }
            }
            for n in 0..5 {
                let ratio = err[n] / peak[n];
                println!(
                    "Va {va}: {:>5}: peak response {:.4e}, max linear error {:.3e} ({:.2} %)",
                    names[n],
                    peak[n],
                    err[n],
                    100.0 * ratio
                );
                assert!(peak[n] > 1e-2);
                assert!(ratio < 0.04, "{}: error {} of peak {}", names[n], err[n], peak[n]);
            }
        }
    }

    fn names(modes: &[Mode]) -> Vec<&'static str> {
        modes.iter().map(|m| m.name).collect()
    }

    #[test]
    fn modes_at_12_and_15_m_s() {
        let model = zagi();
        for va in [12.0, 15.0] {
            let lin = linearize(&model, &trim(va, 0.0, f64::INFINITY));
            let modes = lin.modes().unwrap();
            println!("modes at {va} m/s, straight and level:");
            for m in &modes {
                println!(
                    "  {:<13} {:<12} lambda = {:>9.5} ± {:>8.5}i  wn = {:>8.5}  zeta = {:>8.5}  tau = {}",
                    m.subsystem,
                    m.name,
                    m.real,
                    m.imag,
                    m.wn,
                    m.zeta,
                    m.time_constant.map_or("-".to_string(), |t| format!("{t:.4} s"))
                );
            }
            assert_eq!(
                names(&modes),
                [
                    "short_period",
                    "phugoid",
                    "altitude",
                    "roll",
                    "dutch_roll",
                    "spiral",
                    "heading"
                ]
            );
            let by = |n: &str| *modes.iter().find(|m| m.name == n).unwrap();
            let sp = by("short_period");
            assert!(
                sp.real < 0.0 && sp.imag > 0.0 && (0.2..0.8).contains(&sp.zeta),
                "{sp:?}"
            );
            assert!(sp.wn > 5.0 && sp.wn > 5.0 * by("phugoid").wn);
            // Phugoid near Lanchester's √2 g / Va.
            let lanchester = 2f64.sqrt() * model.airframe.gravity / va;
            assert_relative_eq!(by("phugoid").wn, lanchester, max_relative = 0.3);
            assert!(by("phugoid").real < 0.0);
            assert!(by("roll").real < -1.0 && by("roll").time_constant.unwrap() < 0.5);
            assert!(by("spiral").real.abs() < 0.1);
            // The lateral pair is the bank–sideslip oscillation of the `Mode` docs.
            let (a, g) = (&lin.a, model.airframe.gravity);
            let pendulum = (g * a[(idx("p"), idx("v"))].abs() / a[(idx("p"), idx("p"))].abs()).sqrt();
            assert_relative_eq!(by("dutch_roll").wn, pendulum, max_relative = 0.1);
            for zero in ["altitude", "heading"] {
                assert!(by(zero).wn < 1e-9 && by(zero).time_constant.is_none());
            }
            // Every root is accounted for: 5 per subsystem, pairs counting twice.
            for sub in ["longitudinal", "lateral"] {
                let roots: usize = modes
                    .iter()
                    .filter(|m| m.subsystem == sub)
                    .map(|m| if m.imag > 0.0 { 2 } else { 1 })
                    .sum();
                assert_eq!(roots, 5, "{sub}");
            }
        }
        // In a turn the subsystems couple, but the diagonal blocks still give named modes.
        let modes = linearize(&model, &trim(15.0, 0.0, 80.0)).modes().unwrap();
        assert_eq!(modes.iter().filter(|m| m.name == "short_period").count(), 1);
    }

    #[test]
    fn mode_names_survive_split_and_coalesced_roots() {
        let mode_names =
            |lon: bool, e: &[(f64, f64)]| names(&if lon { longitudinal_modes(e) } else { lateral_modes(e) });
        // Short period split into two real roots.
        let e = [(-5.0, 0.0), (-3.0, 0.0), (-0.01, 0.5), (-0.01, -0.5), (1e-16, 0.0)];
        assert_eq!(
            mode_names(true, &e),
            ["short_period", "short_period", "phugoid", "altitude"]
        );
        // Both split.
        let e = [(-0.05, 0.0), (-5.0, 0.0), (0.0, 0.0), (-3.0, 0.0), (0.02, 0.0)];
        assert_eq!(
            mode_names(true, &e),
            ["short_period", "short_period", "phugoid", "phugoid", "altitude"]
        );
        // Phugoid split, short period a pair.
        let e = [(-4.0, 9.0), (-4.0, -9.0), (-0.2, 0.0), (-0.03, 0.0), (0.0, 0.0)];
        assert_eq!(mode_names(true, &e), ["short_period", "phugoid", "phugoid", "altitude"]);
        // Lateral with a Dutch-roll pair.
        let e = [(-6.0, 0.0), (-0.1, 1.2), (-0.1, -1.2), (0.04, 0.0), (0.0, 0.0)];
        let modes = lateral_modes(&e);
        assert_eq!(names(&modes), ["roll", "dutch_roll", "spiral", "heading"]);
        assert_eq!(modes[2].time_constant, Some(-25.0));
        assert_eq!(modes[2].zeta, -1.0);
        // Dutch roll split into two real roots.
        let e = [(-6.0, 0.0), (-0.5, 0.0), (0.3, 0.0), (-0.02, 0.0), (-1e-15, 0.0)];
        assert_eq!(
            mode_names(false, &e),
            ["roll", "dutch_roll", "dutch_roll", "spiral", "heading"]
        );
        // Pair and damping bookkeeping.
        let m = Root { real: -3.0, imag: 4.0 }.mode("x", "longitudinal");
        assert_eq!((m.wn, m.zeta, m.time_constant), (5.0, 0.6, None));
    }
}
