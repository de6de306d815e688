//! Algebraic Riccati equations and linear–quadratic regulator (LQR) gains.
//!
//! nalgebra has no Riccati solver (and no ordered Schur form), so this module provides the
//! two stabilizing solvers an LQR autopilot design needs, plus Bryson's rule for the weights.
//!
//! # Equations
//!
//! For `A` (n×n), `B` (n×m), `Q = Qᵀ ⪰ 0` (n×n) and `R = Rᵀ ≻ 0` (m×m), with
//! `G = B R⁻¹ Bᵀ`:
//!
//! * **Continuous (CARE)**, [`solve_care`]: find `X = Xᵀ ⪰ 0` with
//!   `AᵀX + XA − XBR⁻¹BᵀX + Q = 0` such that `A − GX` is Hurwitz (all eigenvalues in the
//!   open left half-plane). [`lqr`] returns `K = R⁻¹BᵀX`, which minimises
//!   `∫ (xᵀQx + uᵀRu) dt` for `ẋ = Ax + Bu` under `u = −Kx`.
//! * **Discrete (DARE)**, [`solve_dare`]: find `X = Xᵀ ⪰ 0` with
//!   `X = AᵀXA − AᵀXB(R + BᵀXB)⁻¹BᵀXA + Q` such that `A − BK` is Schur-stable (all
//!   eigenvalues strictly inside the unit circle), `K = (R + BᵀXB)⁻¹BᵀXA`. [`dlqr`] returns
//!   that `K`, which minimises `Σ (xₖᵀQxₖ + uₖᵀRuₖ)` for `xₖ₊₁ = Axₖ + Buₖ` under
//!   `uₖ = −Kxₖ`.
//!
//! The stabilizing solution exists and is unique when `(A, B)` is stabilizable and the
//! Hamiltonian matrix (continuous) or symplectic pencil (discrete) has no eigenvalue on the
//! imaginary axis (unit circle); detectability of `(Q, A)` is sufficient for the latter.
//! When no stabilizing solution can be found the solvers return [`Error::Numerical`]; they
//! never return a non-stabilizing `X`.
//!
//! # Methods
//!
//! * **CARE.** The matrix sign function of the Hamiltonian
//!   `H = [[A, −G], [−Q, −Aᵀ]]` is computed by the Newton iteration
//!   `Z ← (Z/c + c Z⁻¹)/2` with determinant scaling `c = |det Z|^{1/2n}` (Roberts 1980;
//!   Byers 1987; Higham 2008, §5.5), switched off once the iteration is in its quadratic
//!   regime; it stops when the relative change reaches rounding level (or stagnates there)
//!   and fails after 100 iterations or on a singular iterate. With `W = sign(H)`, the stable
//!   invariant subspace `span[I; X]` is the null space of `W + I`, so `X` solves the
//!   overdetermined system `[W₁₂; W₂₂ + I] X = −[W₁₁ + I; W₂₁]`, solved in the least-squares
//!   sense by QR. `X` is then polished by up to three Newton–Kleinman steps (Kleinman 1968) in
//!   correction form, `A_cᵀΔ + ΔA_c = −ℛ(X)` with `A_c = A − GX` and `ℛ` the Riccati
//!   residual, each kept only if it lowers `‖ℛ‖`. The residual is evaluated in twice the
//!   working precision (compensated dot products, Ogita, Rump & Oishi 2005, without rounding
//!   `G`): its terms are of size `‖X‖²‖G‖`, and a plain evaluation is so dominated by
//!   cancellation on ill-conditioned problems that Newton steps driven by it lower the residual
//!   while raising the error. With it, the refined `X` is usually accurate to a few units of
//!   rounding even where the problem is ill-conditioned.
//! * **DARE.** The structure-preserving doubling algorithm (SDA; Chu, Fan, Lin & Wang 2004;
//!   Lin & Xu 2006): from `A₀ = A`, `G₀ = G`, `H₀ = Q`,
//!   `Wₖ = I + GₖHₖ`, `Aₖ₊₁ = AₖWₖ⁻¹Aₖ`, `Gₖ₊₁ = Gₖ + AₖWₖ⁻¹GₖAₖᵀ`,
//!   `Hₖ₊₁ = Hₖ + AₖᵀHₖWₖ⁻¹Aₖ`; `Hₖ → X` quadratically (the error falls like
//!   `ρ(A − BK)^{2ᵏ}`), and `A` need not be invertible. It stops when the relative change of
//!   `Hₖ` reaches rounding level (or stagnates there) and fails after 100 doublings or on
//!   overflow. The result is polished by up to three Newton–Hewer steps (Hewer 1971),
//!   `A_cᵀΔA_c − Δ = −ℛ(X)` with `A_c = A − BK`. SDA started from `H₀ = Q` converges to the
//!   stabilizing solution when `(Q, A)` is detectable; when the result is not stabilizing (e.g.
//!   `Q = 0` with an unstable `A`) the SDA is rerun on `Q + δI`,
//!   `δ = 10⁻⁸·(‖Q‖ + ‖A‖²/‖G‖)`, and up to 12 Newton–Hewer steps on the true `Q` take that
//!   stabilizing start to the stabilizing solution. They converge quadratically when it exists;
//!   unless the last step is below `10⁻¹⁰‖X‖` (they crawl when a closed-loop mode sits on the
//!   unit circle) the fallback is rejected.
//!
//! The linear correction equations of the Newton steps are solved as `n²×n²` Kronecker
//! (vectorized) systems by LU for `n ≤ 16`; for larger `n`, iteratively: the Lyapunov equation
//! by the matrix-sign iteration on `(A_c, ℛ)` (Roberts 1980) and the Stein equation by Smith's
//! doubling (Smith 1968). Inexact solves only slow the refinement, which is an iterative
//! refinement on an accurate (CARE) or plain (DARE) residual. All returned `X` are symmetrized.
//!
//! Before anything is returned, the closed-loop eigenvalues (real Schur form of `A − BK`) are
//! checked with a margin of `10³·n·ε·max(‖A − BK‖_F, 1)`: real parts below `−margin`
//! (continuous) or moduli below `1 − margin` (discrete), so a rounding-level boundary mode of a
//! non-stabilizing solution is not mistaken for a stable one.
//!
//! Inputs are validated: shapes, finiteness, `Q` symmetric (relative tolerance `10⁻⁹`) and
//! positive semidefinite (smallest eigenvalue `≥ −10⁻¹⁰·‖Q‖`), `R` symmetric and positive
//! definite (Cholesky). `Q` and `R` are symmetrized before use. Bad input yields
//! [`Error::InvalidInput`] naming `"a"`, `"b"`, `"q"` or `"r"`. Every iteration is capped; no
//! input makes these functions panic or hang.
//!
//! # References
//!
//! * J. D. Roberts, "Linear model reduction and solution of the algebraic Riccati equation
//!   by use of the sign function", *Int. J. Control* 32(4):677–687, 1980.
//! * R. Byers, "Solving the algebraic Riccati equation with the matrix sign function",
//!   *Linear Algebra Appl.* 85:267–279, 1987.
//! * N. J. Higham, *Functions of Matrices: Theory and Computation*, SIAM, 2008, ch. 5.
//! * D. L. Kleinman, "On an iterative technique for Riccati equation computations",
//!   *IEEE Trans. Autom. Control* 13(1):114–115, 1968.
//! * G. A. Hewer, "An iterative technique for the computation of the steady state gains for
//!   the discrete optimal regulator", *IEEE Trans. Autom. Control* 16(4):382–384, 1971.
//! * E. K.-W. Chu, H.-Y. Fan, W.-W. Lin, C.-S. Wang, "Structure-preserving algorithms for
//!   periodic discrete-time algebraic Riccati equations", *Int. J. Control* 77(8):767–788,
//!   2004.
//! * W.-W. Lin, S.-F. Xu, "Convergence analysis of structure-preserving doubling algorithms
//!   for Riccati-type matrix equations", *SIAM J. Matrix Anal. Appl.* 28(1):26–39, 2006.
//! * R. A. Smith, "Matrix equation XA + BX = C", *SIAM J. Appl. Math.* 16(1):198–201, 1968.
//! * T. Ogita, S. M. Rump, S. Oishi, "Accurate sum and dot product", *SIAM J. Sci. Comput.*
//!   26(6):1955–1988, 2005.
//! * A. E. Bryson, Y.-C. Ho, *Applied Optimal Control*, Hemisphere, 1975 (Bryson's rule).

use nalgebra::{Cholesky, Complex, DMatrix, DVector, Dyn, Schur, SymmetricEigen};

use crate::error::{Error, Result};

/// Relative tolerance on `|Mᵢⱼ − Mⱼᵢ|` (against the largest entry) for `Q` and `R`.
const SYMMETRY_TOL: f64 = 1e-9;
/// Relative tolerance on negative eigenvalues of `Q` (against its largest eigenvalue).
const PSD_TOL: f64 = 1e-10;
/// Iteration cap of the matrix-sign Newton iteration.
const MAX_SIGN_ITER: usize = 100;
/// Iteration cap (number of doublings) of the SDA.
const MAX_SDA_ITER: usize = 100;
/// Newton refinement steps applied to a converged solution.
const REFINE_STEPS: usize = 3;
/// Relative size `δ` of the regularization `Q + δI` of the DARE fallback.
const REGULARIZATION: f64 = 1e-8;
/// Newton steps allowed when starting from the regularized DARE solution.
const FALLBACK_STEPS: usize = 12;
/// Relative size of the last Newton step below which the DARE fallback has converged.
const FALLBACK_CONVERGED: f64 = 1e-10;
/// Largest state dimension for which the Newton correction equations are solved as `n²×n²`
/// Kronecker systems; above it they are solved iteratively (sign function / Smith doubling).
const MAX_KRONECKER_N: usize = 16;
/// Closed-loop stability margin, in units of `n·ε·max(‖A − BK‖_F, 1)`: eigenvalues closer to
/// the imaginary axis (unit circle) than this are rounding-level boundary modes, and the
/// solution is rejected as not stabilizing.
const STABILITY_MARGIN: f64 = 1e3;

/// A linear–quadratic regulator: the gain, the Riccati solution and the closed-loop spectrum.
#[derive(Debug, Clone)]
pub struct Lqr {
    /// State-feedback gain `K` (m×n); the control law is `u = −K x`.
    pub k: DMatrix<f64>,
    /// Stabilizing solution `X = Xᵀ ⪰ 0` (n×n) of the Riccati equation; `xᵀXx` is the
    /// optimal cost-to-go.
    pub x: DMatrix<f64>,
    /// Eigenvalues of the closed-loop matrix `A − BK` (n of them, in no particular order):
    /// real parts `< 0` for [`lqr`], moduli `< 1` for [`dlqr`].
    pub closed_loop_eigenvalues: Vec<Complex<f64>>,
}

/// Solves the continuous algebraic Riccati equation `AᵀX + XA − XBR⁻¹BᵀX + Q = 0` for its
/// stabilizing solution (`A − BR⁻¹BᵀX` Hurwitz).
///
/// `A` is n×n, `B` n×m, `Q` n×n symmetric positive semidefinite, `R` m×m symmetric positive
/// definite. Method: matrix sign function of the Hamiltonian plus Newton–Kleinman refinement
/// (see the [module documentation](self)).
///
/// # Errors
///
/// [`Error::InvalidInput`] naming `a`, `b`, `q` or `r` for a wrong shape, a non-finite entry,
/// a non-symmetric or indefinite `Q`, or an `R` that is not symmetric positive definite;
/// [`Error::Numerical`] when no stabilizing solution is found (e.g. `(A, B)` not
/// stabilizable, or an unobservable mode of `(Q, A)` on the imaginary axis).
pub fn solve_care(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    Ok(lqr(a, b, q, r)?.x)
}

/// Solves the discrete algebraic Riccati equation
/// `X = AᵀXA − AᵀXB(R + BᵀXB)⁻¹BᵀXA + Q` for its stabilizing solution (`A − BK` Schur-stable,
/// `K = (R + BᵀXB)⁻¹BᵀXA`).
///
/// `A` is n×n, `B` n×m, `Q` n×n symmetric positive semidefinite, `R` m×m symmetric positive
/// definite. Method: structure-preserving doubling plus Newton–Hewer refinement (see the
/// [module documentation](self)).
///
/// # Errors
///
/// [`Error::InvalidInput`] as for [`solve_care`]; [`Error::Numerical`] when no stabilizing
/// solution is found (e.g. `(A, B)` not stabilizable, or an unobservable mode of `(Q, A)` on
/// the unit circle).
pub fn solve_dare(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    Ok(dlqr(a, b, q, r)?.x)
}

/// Continuous-time LQR: solves the CARE ([`solve_care`]) and returns `K = R⁻¹BᵀX` with `X` and
/// the eigenvalues of `A − BK` (all with negative real part).
///
/// # Errors
///
/// As [`solve_care`].
pub fn lqr(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<Lqr> {
    let p = Problem::new(a, b, q, r)?;
    let x0 = care_sign(&p)?;
    let (x, _) = refine(&p, Kind::Continuous, x0, REFINE_STEPS);
    accept(&p, Kind::Continuous, x)
}

/// Discrete-time LQR: solves the DARE ([`solve_dare`]) and returns
/// `K = (R + BᵀXB)⁻¹BᵀXA` with `X` and the eigenvalues of `A − BK` (all of modulus < 1).
///
/// # Errors
///
/// As [`solve_dare`].
pub fn dlqr(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<Lqr> {
    let p = Problem::new(a, b, q, r)?;
    let first = sda(&p, &p.q).and_then(|x0| {
        let (x, _) = refine(&p, Kind::Discrete, x0, REFINE_STEPS);
        accept(&p, Kind::Discrete, x)
    });
    let first_err = match first {
        Ok(lqr) => return Ok(lqr),
        Err(e) => e,
    };
    // (Q, A) may be undetectable: the SDA then converges to a solution that is not
    // stabilizing. Start instead from the solution of the regularized problem Q + δI, which is
    // stabilizing, and take Newton–Hewer steps on the true Q. They converge quadratically to the
    // stabilizing solution if it exists; when it does not (a closed-loop mode on the unit
    // circle) they crawl, and the result is rejected.
    let g_norm = p.g.norm();
    if g_norm.is_nan() || g_norm <= 0.0 {
        return Err(first_err);
    }
    let delta = REGULARIZATION * (p.q.norm() + p.a.norm().powi(2) / g_norm);
    let q_reg = &p.q + DMatrix::identity(p.n, p.n) * delta;
    let Ok(x_reg) = sda(&p, &q_reg) else {
        return Err(first_err);
    };
    match refine(&p, Kind::Discrete, x_reg, FALLBACK_STEPS) {
        (x, last_step) if last_step <= FALLBACK_CONVERGED => accept(&p, Kind::Discrete, x).map_err(|_| first_err),
        _ => Err(first_err),
    }
}

/// Bryson's rule: the diagonal weight `diag(1/maxᵢ²)` that normalises each state (or input)
/// by the largest value it may acceptably take, for use as `Q` or `R`.
///
/// # Errors
///
/// [`Error::InvalidInput`] naming `max_values` if the slice is empty or any value is not
/// finite and strictly positive.
pub fn bryson(max_values: &[f64]) -> Result<DMatrix<f64>> {
    if max_values.is_empty() {
        return Err(Error::invalid("max_values", "must not be empty"));
    }
    if let Some((i, v)) = max_values
        .iter()
        .enumerate()
        .find(|(_, v)| !(v.is_finite() && **v > 0.0))
    {
        return Err(Error::invalid(
            "max_values",
            format!("entry {i} must be finite and positive, got {v}"),
        ));
    }
    let diag = DVector::from_iterator(max_values.len(), max_values.iter().map(|v| 1.0 / (v * v)));
    Ok(DMatrix::from_diagonal(&diag))
}

/// Continuous or discrete Riccati equation.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    Continuous,
    Discrete,
}

/// Validated, symmetrized problem data.
struct Problem {
    n: usize,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    q: DMatrix<f64>,
    r: DMatrix<f64>,
    r_chol: Cholesky<f64, Dyn>,
    /// `G = B R⁻¹ Bᵀ`, symmetric positive semidefinite.
    g: DMatrix<f64>,
}

impl Problem {
    fn new(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<Self> {
        let n = a.nrows();
        if n == 0 || a.ncols() != n {
            return Err(Error::invalid(
                "a",
                format!("must be square and non-empty, got {}×{}", a.nrows(), a.ncols()),
            ));
        }
        require_finite_entries("a", a)?;
        let m = b.ncols();
        if b.nrows() != n || m == 0 {
            return Err(Error::invalid(
                "b",
                format!("must be {n}×m with m ≥ 1, got {}×{}", b.nrows(), b.ncols()),
            ));
        }
        require_finite_entries("b", b)?;
        if q.shape() != (n, n) {
            return Err(Error::invalid(
                "q",
                format!("must be {n}×{n}, got {}×{}", q.nrows(), q.ncols()),
            ));
        }
        require_finite_entries("q", q)?;
        if r.shape() != (m, m) {
            return Err(Error::invalid(
                "r",
                format!("must be {m}×{m}, got {}×{}", r.nrows(), r.ncols()),
            ));
        }
        require_finite_entries("r", r)?;

        let q = symmetrized("q", q)?;
        let eig = SymmetricEigen::try_new(q.clone(), f64::EPSILON, 1000 * n.max(10))
            .ok_or_else(|| Error::Numerical("eigenvalues of q did not converge".into()))?;
        let largest = eig.eigenvalues.amax();
        let smallest = eig.eigenvalues.min();
        if smallest < -PSD_TOL * largest {
            return Err(Error::invalid(
                "q",
                format!("must be positive semidefinite, has eigenvalue {smallest:e}"),
            ));
        }

        let r = symmetrized("r", r)?;
        let r_chol = Cholesky::new(r.clone())
            .ok_or_else(|| Error::invalid("r", "must be positive definite (Cholesky failed)"))?;
        // G = B R⁻¹ Bᵀ = (L⁻¹Bᵀ)ᵀ(L⁻¹Bᵀ) with R = LLᵀ: symmetric PSD by construction.
        let y = r_chol
            .l_dirty()
            .lower_triangle()
            .solve_lower_triangular(&b.transpose())
            .ok_or_else(|| Error::invalid("r", "must be positive definite (singular factor)"))?;
        let g = y.transpose() * &y;
        require_finite_matrix(&g, "B R⁻¹ Bᵀ")?;
        Ok(Self {
            n,
            a: a.clone(),
            b: b.clone(),
            q,
            r,
            r_chol,
            g,
        })
    }
}

fn require_finite_entries(field: &str, m: &DMatrix<f64>) -> Result<()> {
    match m.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(k) => Err(Error::invalid(
            field,
            format!(
                "entry ({}, {}) must be finite, got {}",
                k % m.nrows(),
                k / m.nrows(),
                m[k]
            ),
        )),
    }
}

fn require_finite_matrix(m: &DMatrix<f64>, what: &str) -> Result<()> {
    if m.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Error::Numerical(format!("{what} is not finite")))
    }
}

/// Checks approximate symmetry and returns `(M + Mᵀ)/2`.
fn symmetrized(field: &str, m: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let asym = (m - m.transpose()).amax();
    if asym > SYMMETRY_TOL * m.amax() {
        return Err(Error::invalid(
            field,
            format!("must be symmetric, max |M - Mᵀ| = {asym:e}"),
        ));
    }
    Ok(sym(m))
}

fn sym(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

/// Matrix sign function of the Hamiltonian and the stable-subspace solve for the CARE.
fn care_sign(p: &Problem) -> Result<DMatrix<f64>> {
    let n = p.n;
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(&p.a);
    h.view_mut((0, n), (n, n)).copy_from(&(-&p.g));
    h.view_mut((n, 0), (n, n)).copy_from(&(-&p.q));
    h.view_mut((n, n), (n, n)).copy_from(&(-p.a.transpose()));
    let w = matrix_sign(h)?;

    let eye = DMatrix::<f64>::identity(n, n);
    let mut lhs = DMatrix::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n)).copy_from(&w.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n)).copy_from(&(w.view((n, n), (n, n)) + &eye));
    let mut rhs = DMatrix::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&(-(w.view((0, 0), (n, n)) + &eye)));
    rhs.view_mut((n, 0), (n, n)).copy_from(&(-w.view((n, 0), (n, n))));

    let qr = lhs.qr();
    let r_fac = qr.r();
    let diag = r_fac.diagonal().abs();
    let rank_tol = 4.0 * (2 * n) as f64 * f64::EPSILON * diag.max();
    if diag.min().is_nan() || diag.min() <= rank_tol {
        return Err(Error::Numerical(
            "CARE: the stable invariant subspace of the Hamiltonian is not a graph \
             (no stabilizing solution; check that (A, B) is stabilizable)"
                .into(),
        ));
    }
    let x = r_fac
        .solve_upper_triangular(&(qr.q().transpose() * rhs))
        .ok_or_else(|| Error::Numerical("CARE: singular subspace system".into()))?;
    require_finite_matrix(&x, "CARE solution")?;
    Ok(sym(&x))
}

/// Newton iteration for the matrix sign function with determinant scaling.
fn matrix_sign(mut z: DMatrix<f64>) -> Result<DMatrix<f64>> {
    let dim = z.nrows() as f64;
    let mut scaling = true;
    let mut prev_change = f64::INFINITY;
    let fail = || {
        Error::Numerical(
            "CARE: matrix sign iteration failed: the Hamiltonian has (nearly) imaginary \
             eigenvalues, so no stabilizing solution exists ((A, B) not stabilizable or (Q, A) \
             has an unobservable mode on the imaginary axis)"
                .into(),
        )
    };
    for _ in 0..MAX_SIGN_ITER {
        let lu = z.clone().lu();
        let log_det: f64 = lu.lu_internal().diagonal().iter().map(|u| u.abs().ln()).sum();
        if !log_det.is_finite() {
            return Err(fail());
        }
        let z_inv = lu.try_inverse().ok_or_else(fail)?;
        let c = if scaling { (log_det / dim).exp() } else { 1.0 };
        let z_next = (&z / c + z_inv * c) * 0.5;
        let norm = z_next.norm();
        if !norm.is_finite() {
            return Err(fail());
        }
        let change = (&z_next - &z).norm() / norm;
        z = z_next;
        if change < 1e-2 {
            scaling = false;
        }
        // Converged, or stagnating at rounding level in the quadratic regime.
        if change <= 1e-13 * dim || (change <= 1e-8 && change >= prev_change) {
            return Ok(z);
        }
        prev_change = change;
    }
    Err(fail())
}

/// Structure-preserving doubling for the DARE, started from `H₀ = h0`.
fn sda(p: &Problem, h0: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = p.n;
    let eye = DMatrix::<f64>::identity(n, n);
    let mut ak = p.a.clone();
    let mut gk = p.g.clone();
    let mut hk = h0.clone();
    let mut prev_change = f64::INFINITY;
    let diverged = || {
        Error::Numerical(
            "DARE: doubling iteration diverged (no stabilizing solution; check that (A, B) is \
             stabilizable)"
                .into(),
        )
    };
    for _ in 0..MAX_SDA_ITER {
        let lu = (&eye + &gk * &hk).lu();
        let wa = lu.solve(&ak).ok_or_else(diverged)?;
        let wg = lu.solve(&gk).ok_or_else(diverged)?;
        let h_next = sym(&(&hk + ak.transpose() * &hk * &wa));
        let g_next = sym(&(&gk + &ak * &wg * ak.transpose()));
        ak = &ak * &wa;
        let norm = h_next.norm();
        if !(norm.is_finite() && ak.iter().all(|v| v.is_finite()) && g_next.norm().is_finite()) {
            return Err(diverged());
        }
        let change = (&h_next - &hk).norm();
        hk = h_next;
        gk = g_next;
        if change <= 1e-14 * n as f64 * norm || (change <= 1e-8 * norm && change >= prev_change) {
            return Ok(hk);
        }
        prev_change = change;
    }
    Err(Error::Numerical(format!(
        "DARE: doubling iteration did not converge in {MAX_SDA_ITER} steps (closed loop on \
         the unit circle: (A, B) not stabilizable or (Q, A) has an unobservable mode on the \
         unit circle)"
    )))
}

/// Compensated accumulator for sums of products in twice the working precision ("Dot2",
/// Ogita, Rump & Oishi 2005): error-free `TwoSum` and `fma`-based `TwoProduct` transforms.
#[derive(Clone, Copy, Default)]
struct Acc {
    s: f64,
    c: f64,
}

impl Acc {
    fn add(&mut self, v: f64) {
        let s = self.s + v;
        let bb = s - self.s;
        self.c += (self.s - (s - bb)) + (v - bb);
        self.s = s;
    }

    fn add_prod(&mut self, a: f64, b: f64) {
        let p = a * b;
        self.c += a.mul_add(b, -p);
        self.add(p);
    }

    fn value(self) -> f64 {
        self.s + self.c
    }

    /// The sum as an unevaluated pair `hi + lo`.
    fn split(self) -> (f64, f64) {
        let hi = self.s + self.c;
        (hi, self.c - (hi - self.s))
    }
}

/// CARE residual `AᵀX + XA − XBR⁻¹BᵀX + Q`, evaluated in twice the working precision.
///
/// The terms are of size `‖X‖²‖G‖` while the residual of a good solution is far smaller, so a
/// plain evaluation is dominated by cancellation and Newton steps driven by it can lower the
/// residual while raising the error of ill-conditioned problems. `XB` is formed exactly (as a
/// `hi + lo` pair), `R⁻¹(XB)ᵀ` by one step of mixed-precision iterative refinement, and the
/// sum by [`Acc`], so `G = BR⁻¹Bᵀ` is never rounded.
fn care_residual(p: &Problem, x: &DMatrix<f64>) -> DMatrix<f64> {
    let (n, m) = (p.n, p.b.ncols());
    let mut xb_hi = DMatrix::zeros(n, m);
    let mut xb_lo = DMatrix::zeros(n, m);
    for i in 0..n {
        for j in 0..m {
            let mut acc = Acc::default();
            for k in 0..n {
                acc.add_prod(x[(i, k)], p.b[(k, j)]);
            }
            (xb_hi[(i, j)], xb_lo[(i, j)]) = acc.split();
        }
    }
    // Y = R⁻¹(XB)ᵀ ≈ Y₀ + Y₁.
    let y0 = p.r_chol.solve(&xb_hi.transpose());
    let mut e = DMatrix::zeros(m, n);
    for i in 0..m {
        for j in 0..n {
            let mut acc = Acc::default();
            acc.add(xb_hi[(j, i)]);
            acc.add(xb_lo[(j, i)]);
            for k in 0..m {
                acc.add_prod(-p.r[(i, k)], y0[(k, j)]);
            }
            e[(i, j)] = acc.value();
        }
    }
    let y1 = p.r_chol.solve(&e);
    let mut res = DMatrix::zeros(n, n);
    for j in 0..n {
        for i in 0..=j {
            let mut acc = Acc::default();
            acc.add(p.q[(i, j)]);
            for k in 0..n {
                acc.add_prod(x[(i, k)], p.a[(k, j)]);
                acc.add_prod(x[(j, k)], p.a[(k, i)]);
            }
            for l in 0..m {
                acc.add_prod(-xb_hi[(i, l)], y0[(l, j)]);
                acc.add(-xb_hi[(i, l)] * y1[(l, j)]);
                acc.add(-xb_lo[(i, l)] * y0[(l, j)]);
            }
            res[(i, j)] = acc.value();
            res[(j, i)] = res[(i, j)];
        }
    }
    res
}

/// Discrete gain `K = (R + BᵀXB)⁻¹BᵀXA`.
fn dare_gain(p: &Problem, x: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let btx = p.b.transpose() * x;
    let s = &p.r + &btx * &p.b;
    let k = sym(&s).lu().solve(&(btx * &p.a))?;
    k.iter().all(|v| v.is_finite()).then_some(k)
}

/// DARE residual `AᵀXA − AᵀXB K + Q − X`.
fn dare_residual(p: &Problem, x: &DMatrix<f64>, k: &DMatrix<f64>) -> DMatrix<f64> {
    let atx = p.a.transpose() * x;
    sym(&(&atx * &p.a - &atx * &p.b * k + &p.q - x))
}

/// Riccati residual of either kind (`None` if the discrete gain cannot be formed).
fn residual(p: &Problem, kind: Kind, x: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    match kind {
        Kind::Continuous => Some(care_residual(p, x)),
        Kind::Discrete => Some(dare_residual(p, x, &dare_gain(p, x)?)),
    }
}

/// Up to `steps` Newton (Kleinman / Hewer) steps in correction form, each kept only if it
/// lowers the Frobenius norm of the residual. Returns the refined `X` and the relative size
/// `‖Δ‖/‖X‖` of the last step computed (accepted or not; `0` for a zero residual, `∞` if no
/// step could be computed).
fn refine(p: &Problem, kind: Kind, x0: DMatrix<f64>, steps: usize) -> (DMatrix<f64>, f64) {
    let mut x = x0;
    let mut last_step = f64::INFINITY;
    let Some(mut res) = residual(p, kind, &x) else {
        return (x, last_step);
    };
    let mut res_norm = res.norm();
    for _ in 0..steps {
        if res_norm == 0.0 {
            last_step = 0.0;
            break;
        }
        if !res_norm.is_finite() {
            break;
        }
        let ac = match kind {
            Kind::Continuous => &p.a - &p.g * &x,
            Kind::Discrete => match dare_gain(p, &x) {
                Some(k) => &p.a - &p.b * k,
                None => break,
            },
        };
        let Some(delta) = solve_correction(kind, &ac, &res) else {
            break;
        };
        last_step = delta.norm() / x.norm().max(f64::MIN_POSITIVE);
        let x_next = sym(&(&x + delta));
        let Some(res_next) = residual(p, kind, &x_next) else {
            break;
        };
        let next_norm = res_next.norm();
        if next_norm.is_nan() || next_norm >= res_norm {
            break;
        }
        x = x_next;
        res = res_next;
        res_norm = next_norm;
    }
    (x, last_step)
}

/// Solves the Newton correction equation for `Δ` given the closed-loop matrix `Ac`:
/// `AcᵀΔ + ΔAc = −ℛ` (continuous) or `AcᵀΔAc − Δ = −ℛ` (discrete). `None` if it cannot be
/// solved (singular, non-finite, or `Ac` not stable for the iterative solvers).
fn solve_correction(kind: Kind, ac: &DMatrix<f64>, res: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = ac.nrows();
    let act = ac.transpose();
    let delta = if n <= MAX_KRONECKER_N {
        let nn = n * n;
        let eye = DMatrix::<f64>::identity(n, n);
        // vec(MΔN) = (Nᵀ ⊗ M) vec Δ, column-major vec.
        let m = match kind {
            // (I ⊗ Acᵀ + Acᵀ ⊗ I) vec Δ = −vec ℛ.
            Kind::Continuous => eye.kronecker(&act) + act.kronecker(&eye),
            // (Acᵀ ⊗ Acᵀ − I) vec Δ = −vec ℛ.
            Kind::Discrete => act.kronecker(&act) - DMatrix::identity(nn, nn),
        };
        let rhs = -DVector::from_column_slice(res.as_slice());
        let v = m.lu().solve(&rhs)?;
        DMatrix::from_column_slice(n, n, v.as_slice())
    } else {
        match kind {
            Kind::Continuous => lyapunov_sign(ac, res)?,
            Kind::Discrete => stein_smith(ac, res)?,
        }
    };
    delta.iter().all(|v| v.is_finite()).then(|| sym(&delta))
}

/// Solves `FᵀD + DF = −C` for Hurwitz `F` by the matrix-sign Newton iteration
/// `F ← (F/c + cF⁻¹)/2`, `C ← (C/c + cF⁻ᵀCF⁻¹)/2`, which keeps `FᵀD + DF = −C` invariant and
/// drives `F → −I`, so `D = C/2` (Roberts 1980).
fn lyapunov_sign(f: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = f.nrows() as f64;
    let mut f = f.clone();
    let mut c = c.clone();
    let mut scaling = true;
    let mut prev_change = f64::INFINITY;
    for _ in 0..MAX_SIGN_ITER {
        let lu = f.clone().lu();
        let log_det: f64 = lu.lu_internal().diagonal().iter().map(|u| u.abs().ln()).sum();
        let f_inv = lu.try_inverse()?;
        let s = if scaling && log_det.is_finite() {
            (log_det / n).exp()
        } else {
            1.0
        };
        let f_next = (&f / s + &f_inv * s) * 0.5;
        c = sym(&((&c / s + f_inv.transpose() * &c * &f_inv * s) * 0.5));
        let norm = f_next.norm();
        if !(norm.is_finite() && c.iter().all(|v| v.is_finite())) {
            return None;
        }
        let change = (&f_next - &f).norm() / norm;
        f = f_next;
        if change < 1e-2 {
            scaling = false;
        }
        if change <= 1e-13 * n || (change <= 1e-8 && change >= prev_change) {
            // F must have converged to −I: a non-Hurwitz F gives another sign.
            let eye = DMatrix::<f64>::identity(f.nrows(), f.nrows());
            return ((&f + eye).norm() <= 1e-6 * n.sqrt()).then(|| c * 0.5);
        }
        prev_change = change;
    }
    None
}

/// Solves `FᵀDF − D = −C` for Schur-stable `F` by Smith's doubling:
/// `D = Σₖ (Fᵀ)ᵏ C Fᵏ`, summed as `S ← S + PᵀSP`, `P ← P²`.
fn stein_smith(f: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let mut s = c.clone();
    let mut pk = f.clone();
    for _ in 0..MAX_SDA_ITER {
        let term = pk.transpose() * &s * &pk;
        s = sym(&(&s + &term));
        pk = &pk * &pk;
        let norm = s.norm();
        if !norm.is_finite() {
            return None;
        }
        if term.norm() <= f64::EPSILON * norm || pk.norm() <= f64::EPSILON {
            return Some(s);
        }
    }
    None
}

/// Gain, closed-loop eigenvalues and stability check of a candidate solution; builds the
/// [`Lqr`].
fn accept(p: &Problem, kind: Kind, x: DMatrix<f64>) -> Result<Lqr> {
    let (name, boundary) = match kind {
        Kind::Continuous => ("CARE", "imaginary axis"),
        Kind::Discrete => ("DARE", "unit circle"),
    };
    require_finite_matrix(&x, &format!("{name} solution"))?;
    let k = match kind {
        Kind::Continuous => p.r_chol.solve(&(p.b.transpose() * &x)),
        Kind::Discrete => dare_gain(p, &x).ok_or_else(|| Error::Numerical("DARE: R + BᵀXB is singular".into()))?,
    };
    let acl = &p.a - &p.b * &k;
    require_finite_matrix(&acl, "closed-loop matrix")?;
    let eigs = eigenvalues(&acl)?;
    let margin = STABILITY_MARGIN * p.n as f64 * f64::EPSILON * acl.norm().max(1.0);
    let unstable = |l: &&Complex<f64>| match kind {
        Kind::Continuous => l.re.is_nan() || l.re >= -margin,
        Kind::Discrete => l.norm().is_nan() || l.norm() >= 1.0 - margin,
    };
    if let Some(bad) = eigs.iter().find(unstable) {
        return Err(Error::Numerical(format!(
            "{name}: no stabilizing solution found (closed-loop eigenvalue {bad}); check that \
             (A, B) is stabilizable and that (Q, A) has no unobservable mode on the {boundary}"
        )));
    }
    Ok(Lqr {
        k,
        x,
        closed_loop_eigenvalues: eigs,
    })
}

/// Eigenvalues of a real matrix from its real Schur form (iteration-capped). Triangular input,
/// which nalgebra's Schur iteration can fail on (e.g. the zero matrix), is read off directly;
/// a failed Schur iteration is retried once on a shifted matrix.
fn eigenvalues(m: &DMatrix<f64>) -> Result<Vec<Complex<f64>>> {
    let n = m.nrows();
    if (0..n).all(|j| (j + 1..n).all(|i| m[(i, j)] == 0.0)) {
        return Ok(m.diagonal().iter().map(|&d| Complex::new(d, 0.0)).collect());
    }
    let max_iter = 1000 * n.max(10);
    if let Some(schur) = Schur::try_new(m.clone(), f64::EPSILON, max_iter) {
        return Ok(schur.complex_eigenvalues().iter().copied().collect());
    }
    let shift = m.norm();
    let shifted = m + DMatrix::identity(n, n) * shift;
    Schur::try_new(shifted, f64::EPSILON, max_iter)
        .map(|schur| schur.complex_eigenvalues().iter().map(|l| l - shift).collect())
        .ok_or_else(|| Error::Numerical("closed-loop eigenvalues did not converge".into()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::dmatrix;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn care_res(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>, x: &DMatrix<f64>) -> f64 {
        let rinv = r.clone().try_inverse().unwrap();
        (a.transpose() * x + x * a - x * b * rinv * b.transpose() * x + q).norm()
    }

    fn dare_res(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>, x: &DMatrix<f64>) -> f64 {
        let s = (r + b.transpose() * x * b).try_inverse().unwrap();
        let atxb = a.transpose() * x * b;
        (a.transpose() * x * a - &atxb * s * atxb.transpose() + q - x).norm()
    }

    fn random_system(seed: u64, n: usize, m: usize) -> (DMatrix<f64>, DMatrix<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let a = DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
        let b = DMatrix::from_fn(n, m, |_, _| rng.random_range(-1.0..1.0));
        (a, b)
    }

    fn assert_symmetric_psd(x: &DMatrix<f64>) {
        assert!((x - x.transpose()).amax() == 0.0, "not symmetric");
        let e = x.clone().symmetric_eigen().eigenvalues;
        assert!(e.min() >= -1e-10 * e.amax(), "not PSD: {e}");
    }

    fn assert_invalid<T: std::fmt::Debug>(r: Result<T>, name: &str) {
        match r {
            Err(Error::InvalidInput { field, .. }) => assert_eq!(field, name),
            other => panic!("expected InvalidInput({name}), got {other:?}"),
        }
    }

    /// The double integrator ẍ = u with Q = I and R = 1: (A, B, Q, R).
    fn double_integrator() -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        (
            dmatrix![0.0, 1.0; 0.0, 0.0],
            dmatrix![0.0; 1.0],
            DMatrix::identity(2, 2),
            dmatrix![1.0],
        )
    }

    #[test]
    fn care_double_integrator_analytic() {
        let (a, b, q, r) = double_integrator();
        let s3 = 3f64.sqrt();
        let res = lqr(&a, &b, &q, &r).unwrap();
        assert_relative_eq!(res.x, dmatrix![s3, 1.0; 1.0, s3], epsilon = 1e-13);
        assert_relative_eq!(res.k, dmatrix![1.0, s3], epsilon = 1e-13);
        assert!(care_res(&a, &b, &q, &r, &res.x) <= 1e-12 * res.x.norm());
        // Closed-loop poles: s² + √3 s + 1 = 0.
        for l in &res.closed_loop_eigenvalues {
            assert_relative_eq!(l.re, -s3 / 2.0, epsilon = 1e-12);
            assert_relative_eq!(l.im.abs(), 0.5, epsilon = 1e-12);
        }
        assert_relative_eq!(solve_care(&a, &b, &q, &r).unwrap(), res.x);
    }

    #[test]
    fn care_scalar_analytic() {
        // 2ax − x²b²/r + q = 0  ⇒  x = (a r + √(a²r² + b²q r)) / b².
        for &(a, b, q, r) in &[
            (1.0, 1.0, 1.0, 1.0),
            (-2.0, 0.5, 3.0, 0.1),
            (3.0, 2.0, 0.0, 4.0),
            (0.0, 1.0, 2.0, 5.0),
        ] {
            let x = solve_care(&dmatrix![a], &dmatrix![b], &dmatrix![q], &dmatrix![r]).unwrap()[0];
            let expected: f64 = (a * r + (a * a * r * r + b * b * q * r).sqrt()) / (b * b);
            assert_relative_eq!(x, expected, max_relative = 1e-13);
        }
    }

    #[test]
    fn dare_scalar_analytic() {
        // b²x² + (r − a²r − qb²)x − qr = 0, positive root.
        for &(a, b, q, r) in &[
            (1.0, 1.0, 1.0, 1.0),
            (0.5, 2.0, 3.0, 0.1),
            (1.5, 1.0, 0.0, 1.0),
            (2.0, 0.3, 1.0, 2.0),
            (0.0, 1.0, 1.0, 1.0),
        ] {
            let res = dlqr(&dmatrix![a], &dmatrix![b], &dmatrix![q], &dmatrix![r]).unwrap();
            let c: f64 = r - a * a * r - q * b * b;
            let expected = (-c + (c * c + 4.0 * b * b * q * r).sqrt()) / (2.0 * b * b);
            assert_relative_eq!(res.x[0], expected, max_relative = 1e-13, epsilon = 1e-14);
            let k = b * expected * a / (r + b * b * expected);
            assert_relative_eq!(res.k[0], k, max_relative = 1e-13, epsilon = 1e-14);
            assert!(res.closed_loop_eigenvalues[0].norm() < 1.0);
        }
    }

    #[test]
    fn dare_double_integrator() {
        let dt = 0.1;
        let a = dmatrix![1.0, dt; 0.0, 1.0];
        let b = dmatrix![0.5 * dt * dt; dt];
        let q = DMatrix::identity(2, 2);
        let r = dmatrix![1.0];
        let res = dlqr(&a, &b, &q, &r).unwrap();
        assert!(dare_res(&a, &b, &q, &r, &res.x) <= 1e-12 * res.x.norm());
        assert_symmetric_psd(&res.x);
        assert!(res.closed_loop_eigenvalues.iter().all(|l| l.norm() < 1.0));
        assert_relative_eq!(solve_dare(&a, &b, &q, &r).unwrap(), res.x);
    }

    #[test]
    fn random_systems_residuals() {
        for (seed, n, m) in [(1, 5, 1), (2, 5, 2), (3, 7, 1), (4, 7, 2)] {
            let (a, b) = random_system(seed, n, m);
            let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
            let c = DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
            let q = c.transpose() * c;
            let rr = DMatrix::from_fn(m, m, |_, _| rng.random_range(-1.0..1.0));
            let r = rr.transpose() * rr + DMatrix::identity(m, m);

            let c_res = lqr(&a, &b, &q, &r).unwrap();
            let cr = care_res(&a, &b, &q, &r, &c_res.x);
            assert!(cr <= 1e-9 * c_res.x.norm(), "CARE n={n} m={m}: residual {cr:e}");
            assert_symmetric_psd(&c_res.x);
            assert_eq!(c_res.closed_loop_eigenvalues.len(), n);
            assert!(c_res.closed_loop_eigenvalues.iter().all(|l| l.re < 0.0));
            assert_eq!(c_res.k.shape(), (m, n));
            let acl = &a - &b * &c_res.k;
            let tr: f64 = c_res.closed_loop_eigenvalues.iter().map(|l| l.re).sum();
            assert_relative_eq!(tr, acl.trace(), epsilon = 1e-9);

            // Scale A so the discrete system is open-loop unstable too.
            let ad = &a * 1.5;
            let d_res = dlqr(&ad, &b, &q, &r).unwrap();
            let dr = dare_res(&ad, &b, &q, &r, &d_res.x);
            assert!(dr <= 1e-9 * d_res.x.norm(), "DARE n={n} m={m}: residual {dr:e}");
            assert_symmetric_psd(&d_res.x);
            assert!(d_res.closed_loop_eigenvalues.iter().all(|l| l.norm() < 1.0));
        }
    }

    #[test]
    fn open_loop_unstable() {
        // Eigenvalues 1, 2, −3 (continuous) and 1.2, 0.5 ± 1.0i (discrete).
        let a = dmatrix![1.0, 1.0, 0.0; 0.0, 2.0, 1.0; 0.0, 0.0, -3.0];
        let b = dmatrix![0.0; 0.0; 1.0];
        let q = DMatrix::identity(3, 3);
        let r = dmatrix![0.5];
        let c = lqr(&a, &b, &q, &r).unwrap();
        assert!(care_res(&a, &b, &q, &r, &c.x) <= 1e-9 * c.x.norm());
        assert!(c.closed_loop_eigenvalues.iter().all(|l| l.re < 0.0));

        let ad = dmatrix![1.2, 0.3, 0.0; 0.0, 0.5, 1.0; 0.0, -1.0, 0.5];
        let d = dlqr(&ad, &b, &q, &r).unwrap();
        assert!(dare_res(&ad, &b, &q, &r, &d.x) <= 1e-9 * d.x.norm());
        assert!(d.closed_loop_eigenvalues.iter().all(|l| l.norm() < 1.0));
    }

    #[test]
    fn zero_q_unstable_a_gives_minimum_energy_solution() {
        // Q = 0: (Q, A) undetectable but the stabilizing solution exists; it mirrors the
        // unstable pole (continuous) or reflects it in the unit circle (discrete).
        let c = lqr(&dmatrix![2.0], &dmatrix![1.0], &dmatrix![0.0], &dmatrix![1.0]).unwrap();
        assert_relative_eq!(c.x[0], 4.0, max_relative = 1e-13);
        assert_relative_eq!(c.closed_loop_eigenvalues[0].re, -2.0, max_relative = 1e-13);
        let d = dlqr(&dmatrix![2.0], &dmatrix![1.0], &dmatrix![0.0], &dmatrix![1.0]).unwrap();
        // x = a²x r/(r + x) ⇒ x = a² − 1 = 3; closed loop a r/(r + x) = 0.5.
        assert_relative_eq!(d.x[0], 3.0, max_relative = 1e-12);
        assert_relative_eq!(d.closed_loop_eigenvalues[0].re, 0.5, max_relative = 1e-12);
    }

    #[test]
    fn unstabilizable_is_an_error() {
        // Mode 1 (continuous) / 1.5 (discrete) is unstable and uncontrollable.
        let b = dmatrix![0.0; 1.0];
        let q = DMatrix::identity(2, 2);
        let r = dmatrix![1.0];
        let a = dmatrix![1.0, 0.0; 0.0, -1.0];
        assert!(matches!(lqr(&a, &b, &q, &r), Err(Error::Numerical(_))));
        assert!(matches!(solve_care(&a, &b, &q, &r), Err(Error::Numerical(_))));
        let ad = dmatrix![1.5, 0.0; 0.0, 0.5];
        assert!(matches!(dlqr(&ad, &b, &q, &r), Err(Error::Numerical(_))));
        assert!(matches!(solve_dare(&ad, &b, &q, &r), Err(Error::Numerical(_))));
        // Marginal uncontrollable modes: on the imaginary axis / unit circle.
        let a0 = dmatrix![0.0, 0.0; 0.0, -1.0];
        assert!(matches!(lqr(&a0, &b, &q, &r), Err(Error::Numerical(_))));
        let ad1 = dmatrix![1.0, 0.0; 0.0, 0.5];
        assert!(matches!(dlqr(&ad1, &b, &q, &r), Err(Error::Numerical(_))));
        // B = 0 with an unstable A.
        let z = DMatrix::zeros(2, 1);
        assert!(lqr(&a, &z, &q, &r).is_err());
        assert!(dlqr(&ad, &z, &q, &r).is_err());
    }

    #[test]
    fn bad_input_names_the_argument() {
        let (a, b, q, r) = double_integrator();
        for solve in [lqr, dlqr] {
            assert_invalid(solve(&DMatrix::zeros(2, 3), &b, &q, &r), "a");
            assert_invalid(solve(&DMatrix::zeros(0, 0), &DMatrix::zeros(0, 1), &q, &r), "a");
            assert_invalid(solve(&a, &dmatrix![1.0; 2.0; 3.0], &q, &r), "b");
            assert_invalid(solve(&a, &DMatrix::zeros(2, 0), &q, &r), "b");
            assert_invalid(solve(&a, &b, &DMatrix::identity(3, 3), &r), "q");
            assert_invalid(solve(&a, &b, &q, &DMatrix::identity(2, 2)), "r");
            // Non-finite entries.
            assert_invalid(solve(&dmatrix![0.0, f64::NAN; 0.0, 0.0], &b, &q, &r), "a");
            assert_invalid(solve(&a, &dmatrix![f64::INFINITY; 1.0], &q, &r), "b");
            assert_invalid(solve(&a, &b, &dmatrix![1.0, 0.0; 0.0, f64::NAN], &r), "q");
            assert_invalid(solve(&a, &b, &q, &dmatrix![f64::NAN]), "r");
            // Q not symmetric, Q indefinite.
            assert_invalid(solve(&a, &b, &dmatrix![1.0, 0.5; 0.0, 1.0], &r), "q");
            assert_invalid(solve(&a, &b, &dmatrix![1.0, 0.0; 0.0, -1e-3], &r), "q");
            // R not positive definite.
            assert_invalid(solve(&a, &b, &q, &dmatrix![0.0]), "r");
            assert_invalid(solve(&a, &b, &q, &dmatrix![-1.0]), "r");
            let b2 = dmatrix![1.0, 0.0; 0.0, 1.0];
            assert_invalid(solve(&a, &b2, &q, &dmatrix![1.0, 2.0; 2.0, 1.0]), "r");
            assert_invalid(solve(&a, &b2, &q, &dmatrix![1.0, 0.1; 0.0, 1.0]), "r");
        }
        assert_invalid(solve_care(&a, &b, &q, &dmatrix![0.0]), "r");
        assert_invalid(solve_dare(&a, &b, &q, &dmatrix![0.0]), "r");
    }

    #[test]
    fn bryson_rule() {
        let q = bryson(&[2.0, 0.5, 10.0]).unwrap();
        assert_relative_eq!(q, DMatrix::from_diagonal(&DVector::from_vec(vec![0.25, 4.0, 0.01])));
        for bad in [&[1.0, 0.0][..], &[-1.0], &[f64::NAN], &[f64::INFINITY], &[]] {
            assert_invalid(bryson(bad), "max_values");
        }
    }

    #[test]
    fn ill_conditioned_matches_high_precision_reference() {
        // ‖X‖ ~ 10⁹: SciPy 1.17 is off by 7.6e-9 (CARE) and 2.4e-11 (DARE) relative here.
        // References: Newton's method in 50-digit arithmetic (mpmath), rounded to f64.
        let a = dmatrix![1.0, 1.0; 0.0, 1.0];
        let b = dmatrix![0.0; 1.0];
        let q = DMatrix::identity(2, 2);
        let r = dmatrix![1e8];
        let xc = solve_care(&a, &b, &q, &r).unwrap();
        let xc_ref = dmatrix![800000006.5, 400000001.75; 400000001.75, 400000000.75];
        assert_relative_eq!(xc, xc_ref, max_relative = 1e-14);
        let xd = solve_dare(&a, &b, &q, &r).unwrap();
        let xd_ref = dmatrix![
            142.42665954921654, 10070.963345399608;
            10070.963345399608, 1424302.7043824692
        ];
        assert_relative_eq!(xd, xd_ref, max_relative = 1e-13);
    }

    #[test]
    fn near_uncontrollable_matches_high_precision_reference() {
        // A seeded random 3-state single-input system whose third mode is barely controllable
        // (‖X‖ ≈ 3.3e9, Q of rank 1). Reference: Newton's method in 40-digit arithmetic
        // (mpmath) from SciPy's solution, rounded to f64; SciPy 1.17 itself is off by 3.4e-7.
        // Newton steps driven by a residual in plain f64 arithmetic degrade the sign-function
        // solution to ~1e-5 here; the compensated residual brings it to rounding level.
        let a = dmatrix![
            0.551801119871729, 0.5219998606074848, -0.015766450722828357;
            0.8508179978955538, 0.20421888358003992, -0.4292520386652256;
            0.4685165154689805, -0.22137942689159484, 0.3215332703665631
        ];
        let b = dmatrix![0.9544363294131731; 0.000997259663394144; -0.04947340921687367];
        let q = dmatrix![
            0.19585325455624183, -0.8674104119675076, 0.009095697776591215;
            -0.8674104119675076, 3.841655960705925, -0.04028374699925804;
            0.009095697776591215, -0.04028374699925804, 0.00042241686629378356
        ];
        let r = dmatrix![2.7262711395758994];
        let x_ref = dmatrix![
            6853050.5992562175, -71899324.32665779, 130666751.14061731;
            -71899324.32665779, 754338361.6028619, -1370902105.3863976;
            130666751.14061731, -1370902105.3863976, 2491418568.762437
        ];
        let x = solve_care(&a, &b, &q, &r).unwrap();
        let err = (&x - &x_ref).norm() / x_ref.norm();
        assert!(err <= 1e-10, "relative error {err:e}");
    }

    #[test]
    fn large_systems_use_iterative_correction_solvers() {
        let (n, m) = (20, 3);
        assert!(n > MAX_KRONECKER_N);
        let (a, b) = random_system(7, n, m);
        let a = a * (1.0 / (n as f64).sqrt());
        let q = DMatrix::identity(n, n);
        let r = DMatrix::identity(m, m);
        let c = lqr(&a, &b, &q, &r).unwrap();
        assert!(care_res(&a, &b, &q, &r, &c.x) <= 1e-9 * c.x.norm());
        assert!(c.closed_loop_eigenvalues.iter().all(|l| l.re < 0.0));
        let ad = &a * 1.3;
        let d = dlqr(&ad, &b, &q, &r).unwrap();
        assert!(dare_res(&ad, &b, &q, &r, &d.x) <= 1e-9 * d.x.norm());
        assert!(d.closed_loop_eigenvalues.iter().all(|l| l.norm() < 1.0));
    }

    #[test]
    fn iterative_lyapunov_and_stein_solvers() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let n = 6;
        let m = DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
        let c = m.transpose() * &m;
        // Hurwitz F: shift a random matrix left of its spectral abscissa.
        let f = &m - DMatrix::identity(n, n) * 4.0;
        let d = lyapunov_sign(&f, &c).unwrap();
        assert!((f.transpose() * &d + &d * &f + &c).norm() <= 1e-12 * c.norm());
        // Schur-stable F.
        let fs = &m * 0.25;
        let d = stein_smith(&fs, &c).unwrap();
        assert!((fs.transpose() * &d * &fs - &d + &c).norm() <= 1e-12 * c.norm());
        // Unstable F: no solution from either.
        assert!(lyapunov_sign(&(-&f), &c).is_none());
        assert!(stein_smith(&(&m * 4.0), &c).is_none());
    }

    #[test]
    fn compensated_accumulator() {
        let mut acc = Acc::default();
        acc.add(1e16);
        acc.add(1.0);
        acc.add(-1e16);
        assert_eq!(acc.value(), 1.0);
        // (1 + 2⁻³⁰)² − 1 − 2⁻²⁹ = 2⁻⁶⁰ exactly.
        let u = 1.0 + 2f64.powi(-30);
        let mut acc = Acc::default();
        acc.add_prod(u, u);
        acc.add(-1.0);
        acc.add(-(2f64.powi(-29)));
        assert_eq!(acc.value(), 2f64.powi(-60));
    }

    #[test]
    fn marginal_unobservable_mode_is_an_error() {
        // A mode on the boundary that Q does not see: no stabilizing solution exists (SciPy
        // returns the non-stabilizing limit).
        let b = dmatrix![1.0; 1.0];
        let q = dmatrix![0.0, 0.0; 0.0, 1.0];
        let r = dmatrix![1.0];
        let ad = dmatrix![-1.0, 0.0; 0.0, 2.0];
        assert!(matches!(dlqr(&ad, &b, &q, &r), Err(Error::Numerical(_))));
        let ac = dmatrix![0.0, 0.0; 0.0, 2.0];
        assert!(matches!(lqr(&ac, &b, &q, &r), Err(Error::Numerical(_))));
        // Q = 0 with a discrete mode at −1.
        let a0 = dmatrix![-1.0, 2.0; 0.0, -3.0];
        assert!(matches!(
            dlqr(&a0, &b, &DMatrix::zeros(2, 2), &r),
            Err(Error::Numerical(_))
        ));
    }

    #[test]
    fn dare_zero_dynamics() {
        // A = 0: X = Q, K = 0, closed loop = 0 (a matrix nalgebra's Schur iteration fails on).
        let a = DMatrix::zeros(3, 3);
        let b = DMatrix::identity(3, 3).columns(0, 2).into_owned();
        let q = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 2.0, 3.0]));
        let res = dlqr(&a, &b, &q, &DMatrix::identity(2, 2)).unwrap();
        assert_relative_eq!(res.x, q, epsilon = 1e-15);
        assert_eq!(res.k.amax(), 0.0);
        assert!(res.closed_loop_eigenvalues.iter().all(|l| l.norm() == 0.0));
        assert_eq!(eigenvalues(&DMatrix::zeros(5, 5)).unwrap().len(), 5);
    }

    #[test]
    fn extreme_magnitudes_do_not_panic() {
        let (a, b) = random_system(21, 4, 2);
        let q = DMatrix::identity(4, 4);
        let r = DMatrix::identity(2, 2);
        for scale in [1e-150, 1e150, 1e300] {
            let a_s = &a * scale;
            let results = [lqr(&a_s, &b, &q, &r), dlqr(&a_s, &b, &q, &r)];
            for l in results.into_iter().flatten() {
                assert!(l.x.iter().all(|v| v.is_finite()));
            }
            let _ = lqr(&a, &(&b * scale), &(&q * scale), &r);
            let _ = dlqr(&a, &b, &q, &(&r * scale));
        }
    }
}
