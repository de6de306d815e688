//! The EKF's covariance propagation: the error-state transition applied in place.
//!
//! P ← F P Fᵀ is two passes over the covariance: F applied to its rows (m ← F m), then Fᵀ
//! to the columns of the result (m ← m Fᵀ). The column pass does, element for element, what
//! the row pass would do on the transpose, so the result is the transpose of F (F P)ᵀ bit for
//! bit, without the transposition: and its columns are contiguous in nalgebra's
//! column-major storage.

use nalgebra::{Matrix3, SVector, Vector3};

use super::{Cov, ACCEL_BIAS, GNSS_HEIGHT_ERROR, GYRO_BIAS, HEADING_ERROR, POS, STATES, THETA, VEL};

/// What the non-zero blocks of A (F = I + A Δt, the EKF's module docs) are made of.
struct Transition {
    /// −[f]×: the velocity error's dependence on the attitude error.
    skew: Matrix3<f64>,
    /// R: the velocity error's dependence (−R) on the accelerometer bias and the attitude
    /// error's on the gyro bias.
    rotation: Matrix3<f64>,
    dt: f64,
    /// The one-step decays of the GNSS height error and the heading error.
    decay: (f64, f64),
}

impl Transition {
    fn new(rotation: &Matrix3<f64>, force: &Vector3<f64>, dt: f64, decay: (f64, f64)) -> Transition {
        // −[f]× δθ: row i of −[f]× is −(e_i × f)ᵀ.
        let skew = Matrix3::new(0.0, force.z, -force.y, -force.z, 0.0, force.x, force.y, -force.x, 0.0);
        Transition {
            skew,
            rotation: *rotation,
            dt,
            decay,
        }
    }

    /// The update of lane `VEL + i` from the attitude and accelerometer-bias lanes given by
    /// `lane` (rows or columns of the old m), in one fixed order.
    fn velocity<L: Fn(usize) -> SVector<f64, STATES>>(&self, i: usize, lane: &L) -> SVector<f64, STATES> {
        let mut add = SVector::<f64, STATES>::zeros();
        for j in 0..3 {
            if self.skew[(i, j)] != 0.0 {
                add += lane(THETA + j) * (self.skew[(i, j)] * self.dt);
            }
            add -= lane(ACCEL_BIAS + j) * (self.rotation[(i, j)] * self.dt);
        }
        add
    }

    /// The update of lane `THETA + i` from the gyro-bias lanes.
    fn attitude<L: Fn(usize) -> SVector<f64, STATES>>(&self, i: usize, lane: &L) -> SVector<f64, STATES> {
        let mut add = SVector::<f64, STATES>::zeros();
        for j in 0..3 {
            add -= lane(GYRO_BIAS + j) * (self.rotation[(i, j)] * self.dt);
        }
        add
    }
}

/// P ← F P Fᵀ in place (Q is added by the caller), for F = I + A Δt: the rows first, then
/// the columns.
pub(super) fn propagate(m: &mut Cov, rotation: &Matrix3<f64>, force: &Vector3<f64>, dt: f64, decay: (f64, f64)) {
    let f = Transition::new(rotation, force, dt, decay);
    row_pass(m, &f);
    column_pass(m, &f);
}

/// m ← F m. Each pass reads lanes of the matrix as it was before that pass: the position
/// lanes first (from the velocity lanes), then the velocity lanes (from the attitude and
/// accelerometer-bias lanes), then the attitude lanes (from the gyro-bias lanes).
fn row_pass(m: &mut Cov, f: &Transition) {
    m.row_mut(GNSS_HEIGHT_ERROR).scale_mut(f.decay.0);
    m.row_mut(HEADING_ERROR).scale_mut(f.decay.1);
    for i in 0..3 {
        let row = m.row(VEL + i) * f.dt;
        let mut target = m.row_mut(POS + i);
        target += row;
    }
    for i in 0..3 {
        let add = f.velocity(i, &|k| m.row(k).transpose());
        let mut target = m.row_mut(VEL + i);
        target += add.transpose();
    }
    for i in 0..3 {
        let add = f.attitude(i, &|k| m.row(k).transpose());
        let mut target = m.row_mut(THETA + i);
        target += add.transpose();
    }
}

/// m ← m Fᵀ: [`row_pass`] on the columns, element for element what it does on the transpose.
fn column_pass(m: &mut Cov, f: &Transition) {
    m.column_mut(GNSS_HEIGHT_ERROR).scale_mut(f.decay.0);
    m.column_mut(HEADING_ERROR).scale_mut(f.decay.1);
    for i in 0..3 {
        let column = m.column(VEL + i) * f.dt;
        let mut target = m.column_mut(POS + i);
        target += column;
    }
    for i in 0..3 {
        let add = f.velocity(i, &|k| m.column(k).into_owned());
        let mut target = m.column_mut(VEL + i);
        target += add;
    }
    for i in 0..3 {
        let add = f.attitude(i, &|k| m.column(k).into_owned());
        let mut target = m.column_mut(THETA + i);
        target += add;
    }
}

/// The transition as F (F P)ᵀ, the row pass twice with a transposition between, as it was
/// first written: the oracle of the tests.
#[cfg(test)]
fn propagate_by_transposition(m: &mut Cov, rotation: &Matrix3<f64>, force: &Vector3<f64>, dt: f64, decay: (f64, f64)) {
    let f = Transition::new(rotation, force, dt, decay);
    row_pass(m, &f);
    m.transpose_mut();
    row_pass(m, &f);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_column_pass_is_the_transposed_row_pass_bit_for_bit() {
        // A dense, non-symmetric matrix and an arbitrary attitude and force: the two forms
        // must agree exactly (after the transpose that the symmetrization makes moot).
        let p = Cov::from_fn(|i, j| ((i * 31 + j * 17) as f64 * 0.37).sin() + if i == j { 3.0 } else { 0.0 });
        let rotation = *nalgebra::Rotation3::from_euler_angles(0.3, -0.2, 1.1).matrix();
        let force = Vector3::new(0.4, -1.3, -9.6);
        let (mut a, mut b) = (p, p);
        propagate(&mut a, &rotation, &force, 0.02, (0.99, 0.995));
        propagate_by_transposition(&mut b, &rotation, &force, 0.02, (0.99, 0.995));
        for i in 0..STATES {
            for j in 0..STATES {
                assert_eq!(a[(i, j)].to_bits(), b[(j, i)].to_bits(), "entry ({i}, {j})");
            }
        }
        // And it is F P Fᵀ.
        let mut a_dt = Cov::zeros();
        for i in 0..3 {
            a_dt[(POS + i, VEL + i)] = 0.02;
            for j in 0..3 {
                a_dt[(VEL + i, ACCEL_BIAS + j)] = -rotation[(i, j)] * 0.02;
                a_dt[(THETA + i, GYRO_BIAS + j)] = -rotation[(i, j)] * 0.02;
            }
        }
        let skew = Matrix3::new(0.0, force.z, -force.y, -force.z, 0.0, force.x, force.y, -force.x, 0.0);
        for i in 0..3 {
            for j in 0..3 {
                a_dt[(VEL + i, THETA + j)] = skew[(i, j)] * 0.02;
            }
        }
        let mut f = Cov::identity() + a_dt;
        f[(GNSS_HEIGHT_ERROR, GNSS_HEIGHT_ERROR)] = 0.99;
        f[(HEADING_ERROR, HEADING_ERROR)] = 0.995;
        let want = f * p * f.transpose();
        assert!((a - want).abs().max() < 1e-12, "{}", (a - want).abs().max());
    }
}
