//! The numerics that trim and linearization share: central-difference Jacobians and a
//! damped Newton solve.
//!
//! Central differences with the relative step s·max(1, |x|), s ≈ ε^{1/3}, balance the
//! truncation error O(h²) against the rounding error O(ε/h). The Newton solve caps each
//! step per unknown, backtracks along the Newton direction, and falls back to
//! Levenberg–Marquardt steps of growing damping when no Newton step lowers ‖F‖₂.

use nalgebra::DMatrix;

use crate::dynamics::integrate::StateVector;
use crate::error::{Error, Result};

/// Convergence tolerance on the scaled residual, ‖F‖∞.
pub const TOLERANCE: f64 = 1e-12;

/// Newton iterations before a trim is declared non-convergent.
pub const MAX_ITERATIONS: usize = 100;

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
        return Err(Error::invalid(
            "scale",
            format!("must be finite and positive, got {scale}"),
        ));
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
    let flat = |v: &[f64]| f(&X::from_slice(v)).to_vec();
    central_difference_jacobian(&flat, &x.to_vec(), scale).expect("named vectors have fixed lengths")
}

/// Outcome of [`newton`]: the last (best) iterate, whether it converged, and how far.
#[derive(Debug, Clone)]
pub struct Solve {
    /// The last (best) iterate.
    pub x: Vec<f64>,
    /// ‖F(x)‖∞ there.
    pub residual_inf: f64,
    /// Iterations used.
    pub iterations: usize,
    /// Whether ‖F(x)‖∞ ≤ [`TOLERANCE`].
    pub converged: bool,
}

fn norm_inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn norm2(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Scales `d` so that no component exceeds its cap (keeps a bad early step from leaving the
/// region where the guess is meaningful, e.g. jumping past the stall).
fn capped(d: &nalgebra::DVector<f64>, caps: &[f64]) -> Vec<f64> {
    let ratio = d.iter().zip(caps).map(|(di, c)| di.abs() / c).fold(1.0, f64::max);
    d.iter().map(|di| di / ratio).collect()
}

/// Solves F(x) = 0 by Newton's method with a central-difference Jacobian, step caps and
/// backtracking; when no Newton step along the line reduces ‖F‖₂, Levenberg–Marquardt steps
/// with growing damping are tried; when none does either, the solve stops (stagnation).
pub fn newton(f: &dyn Fn(&[f64]) -> Vec<f64>, x0: &[f64], caps: &[f64]) -> Solve {
    let mut x = x0.to_vec();
    let mut fx = f(&x);
    let fail = |x: Vec<f64>, r: f64, k: usize| Solve {
        x,
        residual_inf: r,
        iterations: k,
        converged: false,
    };
    if !all_finite(&fx) {
        return fail(x, f64::INFINITY, 0);
    }
    for k in 0..MAX_ITERATIONS {
        let r_inf = norm_inf(&fx);
        if r_inf <= TOLERANCE {
            return Solve {
                x,
                residual_inf: r_inf,
                iterations: k,
                converged: true,
            };
        }
        let Ok(jac) = central_difference_jacobian(f, &x, DEFAULT_STEP_SCALE) else {
            return fail(x, r_inf, k);
        };
        if jac.iter().any(|v| !v.is_finite()) {
            return fail(x, r_inf, k);
        }
        let fvec = nalgebra::DVector::from_column_slice(&fx);
        let n0 = norm2(&fx);
        let try_step = |d: &[f64]| -> Option<(Vec<f64>, Vec<f64>)> {
            let xt: Vec<f64> = x.iter().zip(d).map(|(a, b)| a + b).collect();
            let ft = f(&xt);
            (all_finite(&ft) && norm2(&ft) < n0).then_some((xt, ft))
        };
        let mut next = None;
        if let Some(d) = jac
            .clone()
            .lu()
            .solve(&(-&fvec))
            .filter(|d| d.iter().all(|v| v.is_finite()))
        {
            let d = capped(&d, caps);
            let mut t = 1.0;
            for _ in 0..30 {
                let dt: Vec<f64> = d.iter().map(|v| v * t).collect();
                if let Some(s) = try_step(&dt) {
                    next = Some(s);
                    break;
                }
                t *= 0.5;
            }
        }
        if next.is_none() {
            let jtj = jac.transpose() * &jac;
            let grad = jac.transpose() * &fvec;
            let scale = jtj
                .diagonal()
                .iter()
                .fold(0.0, |m: f64, v| m.max(*v))
                .max(f64::MIN_POSITIVE);
            let mut mu = 1e-6 * scale;
            for _ in 0..24 {
                let mut damped = jtj.clone();
                for i in 0..damped.nrows() {
                    damped[(i, i)] += mu * jtj[(i, i)].max(1e-12 * scale);
                }
                if let Some(d) = damped.lu().solve(&(-&grad)).filter(|d| d.iter().all(|v| v.is_finite())) {
                    if let Some(s) = try_step(&capped(&d, caps)) {
                        next = Some(s);
                        break;
                    }
                }
                mu *= 10.0;
            }
        }
        match next {
            Some((xn, fnext)) => {
                x = xn;
                fx = fnext;
            }
            None => return fail(x, r_inf, k),
        }
    }
    let r_inf = norm_inf(&fx);
    Solve {
        converged: r_inf <= TOLERANCE,
        x,
        residual_inf: r_inf,
        iterations: MAX_ITERATIONS,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    use crate::error::field_of as field;

    #[test]
    fn central_differences_are_exact_on_smooth_functions() {
        let f = |x: &[f64]| -> Vec<f64> { vec![x[0] * x[0] * x[1], x[1].sin() + x[2].powi(3), 3.0 * x[0] - x[2]] };
        let x = [1.3, -0.4, 2.5];
        let j = central_difference_jacobian(&f, &x, DEFAULT_STEP_SCALE).unwrap();
        let exact: [[f64; 3]; 3] = [
            [2.0 * x[0] * x[1], x[0] * x[0], 0.0],
            [0.0, x[1].cos(), 3.0 * x[2] * x[2]],
            [3.0, 0.0, -1.0],
        ];
        for (r, row) in exact.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                assert_relative_eq!(j[(r, c)], *v, max_relative = 1e-8, epsilon = 1e-9);
            }
        }
        assert_eq!(field(central_difference_jacobian(&f, &x, 0.0).unwrap_err()), "scale");
        assert_eq!(
            field(central_difference_jacobian(&f, &x, f64::NAN).unwrap_err()),
            "scale"
        );
        let ragged = |x: &[f64]| if x[0] > 1.3 { vec![1.0] } else { vec![1.0, 2.0] };
        assert_eq!(field(central_difference_jacobian(&ragged, &x, 1e-6).unwrap_err()), "f");
    }

    #[test]
    fn newton_solves_a_coupled_system_and_reports_failure() {
        // x² + y² = 4, x = y: the root (√2, √2) from (1, 0.5).
        let f = |z: &[f64]| vec![z[0] * z[0] + z[1] * z[1] - 4.0, z[0] - z[1]];
        let sol = newton(&f, &[1.0, 0.5], &[1.0, 1.0]);
        assert!(sol.converged, "{sol:?}");
        assert_relative_eq!(sol.x[0], 2f64.sqrt(), epsilon = 1e-10);
        assert_relative_eq!(sol.x[1], 2f64.sqrt(), epsilon = 1e-10);
        // x² + 1 = 0 has no real root: the solve stops without claiming convergence.
        let none = newton(&|z: &[f64]| vec![z[0] * z[0] + 1.0], &[0.5], &[1.0]);
        assert!(!none.converged);
        assert!(none.residual_inf >= 1.0 - 1e-12);
    }
}
