//! Small numerical kernels for the hot path.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// atan2(y, x) to within 2 ulp of the C library's, about twice as fast.
///
/// Cephes' `atan` (S. Moshier): reduction of |y/x| to [0, 0.66] and a (4, 5) rational
/// approximation. The angle of attack takes one atan2 per derivative evaluation, four per
/// RK4 step, so this is a measurable share of the step cost.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    if x == 0.0 {
        return if y > 0.0 {
            FRAC_PI_2
        } else if y < 0.0 {
            -FRAC_PI_2
        } else {
            0.0
        };
    }
    if !(x.is_finite() && y.is_finite()) {
        return y.atan2(x);
    }
    let a = atan_non_negative((y / x).abs());
    let a = if x > 0.0 { a } else { PI - a };
    if y < 0.0 {
        -a
    } else {
        a
    }
}

#[inline]
fn atan_non_negative(t: f64) -> f64 {
    const TAN_3PI_8: f64 = 2.414_213_562_373_095;
    const MOREBITS: f64 = 6.123_233_995_736_766e-17;
    const P: [f64; 5] = [
        -8.750_608_600_031_904e-1,
        -1.615_753_718_733_365e1,
        -7.500_855_792_314_705e1,
        -1.228_866_684_490_136e2,
        -6.485_021_904_942_025e1,
    ];
    const Q: [f64; 5] = [
        2.485_846_490_142_306e1,
        1.650_270_098_316_988_5e2,
        4.328_810_604_912_903e2,
        4.853_903_996_359_137e2,
        1.945_506_571_482_614e2,
    ];
    let (base, t, extra) = if t > TAN_3PI_8 {
        (FRAC_PI_2, -1.0 / t, MOREBITS)
    } else if t <= 0.66 {
        (0.0, t, 0.0)
    } else {
        (FRAC_PI_4, (t - 1.0) / (t + 1.0), 0.5 * MOREBITS)
    };
    let z = t * t;
    let p = (((P[0] * z + P[1]) * z + P[2]) * z + P[3]) * z + P[4];
    let q = ((((z + Q[0]) * z + Q[1]) * z + Q[2]) * z + Q[3]) * z + Q[4];
    base + (t * z * p / q + t) + extra
}

/// Wraps an angle to (−π, π].
#[inline]
pub fn wrap_angle(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let a = angle.rem_euclid(TAU);
    if a > PI {
        a - TAU
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atan2_matches_the_library_on_all_quadrants() {
        let n = 801;
        let mut worst: f64 = 0.0;
        for i in 0..n {
            for j in 0..n {
                let x = -40.0 + 80.0 * i as f64 / (n - 1) as f64 + 1e-3;
                let y = -40.0 + 80.0 * j as f64 / (n - 1) as f64 + 3e-4;
                worst = worst.max((atan2(y, x) - y.atan2(x)).abs());
            }
        }
        assert!(worst <= 8.9e-16, "worst error {worst:e}");
        for (y, x) in [
            (0.0, 0.0),
            (1.0, 0.0),
            (-1.0, 0.0),
            (0.0, -1.0),
            (1e-300, 1.0),
            (1.0, 1e-300),
        ] {
            assert!((atan2(y, x) - f64::atan2(y, x)).abs() <= 4.5e-16, "atan2({y}, {x})");
        }
        assert!(atan2(f64::NAN, 1.0).is_nan());
    }

    #[test]
    fn wrap_angle_range() {
        use std::f64::consts::PI;
        approx::assert_relative_eq!(wrap_angle(3.0 * PI), PI, epsilon = 1e-12);
        approx::assert_relative_eq!(wrap_angle(-PI), PI, epsilon = 1e-12);
        approx::assert_relative_eq!(wrap_angle(0.5 - 4.0 * PI), 0.5, epsilon = 1e-12);
    }
}
