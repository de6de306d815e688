//! The EKF's covariance propagation: the error-state transition applied in place.

use nalgebra::{Matrix3, SMatrix, Vector3};

use super::{Cov, ACCEL_BIAS, GNSS_HEIGHT_ERROR, GYRO_BIAS, HEADING_ERROR, POS, STATES, THETA, VEL};

/// m ← F m for F = I + A Δt (module docs), using rows of the old m only: the position
/// rows first (from the velocity rows), then the velocity rows (from the attitude and
/// accelerometer-bias rows), then the attitude rows (from the gyro-bias rows).
pub(super) fn apply_transition(m: &mut Cov, rotation: &Matrix3<f64>, force: &Vector3<f64>, dt: f64, decay: (f64, f64)) {
    {
        let mut row = m.row_mut(GNSS_HEIGHT_ERROR);
        row *= decay.0;
    }
    {
        let mut row = m.row_mut(HEADING_ERROR);
        row *= decay.1;
    }
    for i in 0..3 {
        let row = m.row(VEL + i) * dt;
        let mut target = m.row_mut(POS + i);
        target += row;
    }
    // −[f]× δθ: row i of −[f]× is −(e_i × f)ᵀ.
    let skew = Matrix3::new(0.0, force.z, -force.y, -force.z, 0.0, force.x, force.y, -force.x, 0.0);
    for i in 0..3 {
        let mut add = SMatrix::<f64, 1, STATES>::zeros();
        for j in 0..3 {
            if skew[(i, j)] != 0.0 {
                add += m.row(THETA + j) * (skew[(i, j)] * dt);
            }
            add -= m.row(ACCEL_BIAS + j) * (rotation[(i, j)] * dt);
        }
        let mut target = m.row_mut(VEL + i);
        target += add;
    }
    for i in 0..3 {
        let mut add = SMatrix::<f64, 1, STATES>::zeros();
        for j in 0..3 {
            add -= m.row(GYRO_BIAS + j) * (rotation[(i, j)] * dt);
        }
        let mut target = m.row_mut(THETA + i);
        target += add;
    }
}
