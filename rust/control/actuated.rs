//! Linear models with the actuators in them, for designs that must live with real servos.
//!
//! A design on the bare airframe's (A, B) assumes that a command moves the surface at once.
//! With the servos of [`crate::dynamics::actuators`] (elevons: ω0 = 100 rad/s, ζ = 1.71; the
//! motor: τ = 0.2 s) each input reaches the airframe through its own dynamics; appended to
//! the state they make
//!
//! ```text
//! d/dt [x; δ; δ̇] = [A  B 0; 0 0 I; 0 −ω0² −2ζω0] [x; δ; δ̇] + [0; 0; ω0²] δ_c    (a servo)
//! d/dt [x; u]    = [A  B;   0 −1/τ]    [x; u]    + [0; 1/τ] u_c                   (a lag)
//! ```
//!
//! The virtual surfaces δe = δer + δel and δa = δel − δer are sums of two identical linear
//! servos, so they have the servo's dynamics themselves. The throttle square σ = δt² used
//! by the designs lags like δt to first order (σ − σ* ≈ 2δt* (δt − δt*)). The rate and
//! position limits are not linear and are left to simulation.

use nalgebra::DMatrix;

use crate::dynamics::actuators::ActuatorConfig;

/// The dynamics between one input's command and the airframe.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InputDynamics {
    /// The command acts at once.
    Instant,
    /// A second-order servo, ω0 rad/s and ζ.
    Servo {
        /// Natural frequency ω0, rad/s.
        natural_frequency: f64,
        /// Damping ratio ζ.
        damping: f64,
    },
    /// A first-order lag of time constant τ, s.
    Lag {
        /// Time constant τ, s.
        time_constant: f64,
    },
}

impl InputDynamics {
    /// The surfaces' servo of an actuator configuration.
    pub fn servo(a: &ActuatorConfig) -> InputDynamics {
        InputDynamics::Servo {
            natural_frequency: a.natural_frequency,
            damping: a.damping,
        }
    }

    /// The throttle's lag of an actuator configuration.
    pub fn throttle(a: &ActuatorConfig) -> InputDynamics {
        InputDynamics::Lag {
            time_constant: a.throttle_time_constant,
        }
    }

    fn states(&self) -> usize {
        match self {
            InputDynamics::Instant => 0,
            InputDynamics::Servo { .. } => 2,
            InputDynamics::Lag { .. } => 1,
        }
    }
}

/// (A, B) with each input column j behind `inputs[j]` (see the module docs): the airframe's
/// states first, then each input's states in input order; the new inputs are the commands.
pub fn with_input_dynamics(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    inputs: &[InputDynamics],
) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, m) = (a.nrows(), b.ncols());
    assert_eq!(inputs.len(), m, "one input dynamics per column of B");
    let extra: usize = inputs.iter().map(InputDynamics::states).sum();
    let mut aa = DMatrix::zeros(n + extra, n + extra);
    let mut bb = DMatrix::zeros(n + extra, m);
    aa.view_mut((0, 0), (n, n)).copy_from(a);
    let mut row = n;
    for (j, input) in inputs.iter().enumerate() {
        let column = b.column(j);
        match *input {
            InputDynamics::Instant => bb.column_mut(j).rows_mut(0, n).copy_from(&column),
            InputDynamics::Servo {
                natural_frequency: w,
                damping: z,
            } => {
                // The surface angle drives the airframe; the rate state integrates to it.
                aa.view_mut((0, row), (n, 1)).copy_from(&column);
                aa[(row, row + 1)] = 1.0;
                aa[(row + 1, row)] = -w * w;
                aa[(row + 1, row + 1)] = -2.0 * z * w;
                bb[(row + 1, j)] = w * w;
            }
            InputDynamics::Lag { time_constant: tau } => {
                aa.view_mut((0, row), (n, 1)).copy_from(&column);
                aa[(row, row)] = -1.0 / tau;
                bb[(row, j)] = 1.0 / tau;
            }
        }
        row += input.states();
    }
    (aa, bb)
}

/// The closed loop of a state feedback u_c = −K x designed on the airframe's states alone
/// (K has `a.nrows()` columns), flown through the input dynamics: the actuator states are
/// not fed back.
pub fn closed_loop_through(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    inputs: &[InputDynamics],
) -> DMatrix<f64> {
    let (aa, bb) = with_input_dynamics(a, b, inputs);
    let mut kk = DMatrix::zeros(k.nrows(), aa.ncols());
    kk.view_mut((0, 0), (k.nrows(), k.ncols())).copy_from(k);
    &aa - &bb * &kk
}

/// The smallest damping ratio −Re λ / |λ| over `eigenvalues` (re, im); 1 for none, negative
/// when one is unstable.
pub fn least_damping(eigenvalues: &[(f64, f64)]) -> f64 {
    eigenvalues
        .iter()
        .map(|(re, im)| {
            let magnitude = re.hypot(*im);
            if magnitude > 0.0 {
                -re / magnitude
            } else {
                0.0
            }
        })
        .fold(1.0, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::design::eigenvalues;
    use approx::assert_relative_eq;

    #[test]
    fn a_servo_behind_an_integrator_has_the_servo_poles_and_the_right_gain() {
        // ẋ = δ: poles 0 and the servo's −ω0 (ζ ∓ √(ζ² − 1)); DC gain of δ from δ_c is 1.
        let a = DMatrix::from_row_slice(1, 1, &[0.0]);
        let b = DMatrix::from_row_slice(1, 1, &[1.0]);
        let servo = InputDynamics::Servo {
            natural_frequency: 100.0,
            damping: 1.71,
        };
        let (aa, bb) = with_input_dynamics(&a, &b, &[servo]);
        let mut eig: Vec<f64> = eigenvalues(&aa).iter().map(|e| e.0).collect();
        eig.sort_by(|x, y| x.partial_cmp(y).unwrap());
        let root = (1.71f64 * 1.71 - 1.0).sqrt();
        assert_relative_eq!(eig[0], -100.0 * (1.71 + root), epsilon = 1e-6);
        assert_relative_eq!(eig[1], -100.0 * (1.71 - root), epsilon = 1e-6);
        assert_relative_eq!(eig[2], 0.0, epsilon = 1e-9);
        // Steady state of the servo sub-system: δ = δ_c.
        let sub = aa.view((1, 1), (2, 2)).clone_owned();
        let steady = -sub.try_inverse().unwrap() * bb.view((1, 0), (2, 1));
        assert_relative_eq!(steady[(0, 0)], 1.0, epsilon = 1e-12);
    }

    #[test]
    fn instant_inputs_leave_the_model_alone_and_a_lag_adds_its_pole() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -2.0, -0.5]);
        let b = DMatrix::from_row_slice(2, 2, &[0.0, 0.3, 1.0, 0.0]);
        let (aa, bb) = with_input_dynamics(&a, &b, &[InputDynamics::Instant, InputDynamics::Instant]);
        assert_eq!((aa.clone(), bb.clone()), (a.clone(), b.clone()));
        let (aa, _) = with_input_dynamics(
            &a,
            &b,
            &[InputDynamics::Instant, InputDynamics::Lag { time_constant: 0.2 }],
        );
        assert!(eigenvalues(&aa).iter().any(|e| (e.0 + 5.0).abs() < 1e-9 && e.1 == 0.0));
    }

    #[test]
    fn least_damping_reads_the_worst_pole() {
        assert_relative_eq!(least_damping(&[(-1.0, 0.0), (-0.1, 1.0)]), 0.1 / 1.01f64.sqrt());
        assert!(least_damping(&[(0.2, 1.0)]) < 0.0);
    }
}
