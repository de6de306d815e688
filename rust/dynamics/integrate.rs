//! Fixed-step fourth-order Runge–Kutta, shared by every model.
//!
//! States are named structs; [`StateVector`] gives them the vector-space operations RK4
//! needs and the one `to_vec`/`from_slice` pair that flat-vector code (linearization,
//! bindings) uses. The [`named_vector!`](crate::named_vector) macro implements it.

/// A struct of `f64` fields that can be combined linearly and flattened by name.
pub trait StateVector: Copy {
    /// Field names in flattening order.
    const NAMES: &'static [&'static str];
    /// `self + h · d`, field by field.
    fn add_scaled(&self, h: f64, d: &Self) -> Self;
    /// The fields in `NAMES` order.
    fn to_vec(&self) -> Vec<f64>;
    /// Builds the struct from values in `NAMES` order; `values.len()` must equal `NAMES.len()`.
    fn from_slice(values: &[f64]) -> Self;
    /// True when every field is finite.
    fn is_finite(&self) -> bool {
        self.to_vec().iter().all(|v| v.is_finite())
    }
}

/// Implements [`StateVector`] for a struct whose fields are all `f64`.
#[macro_export]
macro_rules! named_vector {
    ($name:ident { $($field:ident),+ $(,)? }) => {
        impl $crate::dynamics::integrate::StateVector for $name {
            const NAMES: &'static [&'static str] = &[$(stringify!($field)),+];
            #[inline]
            fn add_scaled(&self, h: f64, d: &Self) -> Self {
                $name { $($field: self.$field + h * d.$field),+ }
            }
            fn to_vec(&self) -> Vec<f64> {
                vec![$(self.$field),+]
            }
            fn from_slice(values: &[f64]) -> Self {
                let mut it = values.iter().copied();
                $name { $($field: it.next().expect("from_slice: too few values")),+ }
            }
            #[inline]
            fn is_finite(&self) -> bool {
                true $(&& self.$field.is_finite())+
            }
        }
    };
}

/// One classical RK4 step of `ẋ = f(x)` over `dt`.
#[inline]
pub fn rk4_step<S: StateVector>(x: &S, dt: f64, f: impl Fn(&S) -> S) -> S {
    let k1 = f(x);
    let k2 = f(&x.add_scaled(0.5 * dt, &k1));
    let k3 = f(&x.add_scaled(0.5 * dt, &k2));
    let k4 = f(&x.add_scaled(dt, &k3));
    x.add_scaled(dt / 6.0, &k1)
        .add_scaled(dt / 3.0, &k2)
        .add_scaled(dt / 3.0, &k3)
        .add_scaled(dt / 6.0, &k4)
}

/// One RK4 step of `ẋ = f(x, u(t))` over `dt` with the input known at the stage times:
/// `inputs` = [u(t), u(t + dt/2), u(t + dt)] (the moving surfaces of
/// [`crate::dynamics::actuators`]).
#[inline]
pub fn rk4_step_with_inputs<S: StateVector, U>(x: &S, dt: f64, inputs: [&U; 3], f: impl Fn(&S, &U) -> S) -> S {
    let [start, middle, end] = inputs;
    let k1 = f(x, start);
    let k2 = f(&x.add_scaled(0.5 * dt, &k1), middle);
    let k3 = f(&x.add_scaled(0.5 * dt, &k2), middle);
    let k4 = f(&x.add_scaled(dt, &k3), end);
    x.add_scaled(dt / 6.0, &k1)
        .add_scaled(dt / 3.0, &k2)
        .add_scaled(dt / 3.0, &k3)
        .add_scaled(dt / 6.0, &k4)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Clone, Copy, Debug)]
    struct Oscillator {
        x: f64,
        v: f64,
    }
    named_vector!(Oscillator { x, v });

    /// `start` integrated over 10 s in steps of `dt`, `step` given the state and the time.
    fn over_ten_seconds(start: Oscillator, dt: f64, step: impl Fn(&Oscillator, f64) -> Oscillator) -> Oscillator {
        let n = (10.0 / dt).round() as usize;
        (0..n).fold(start, |s, k| step(&s, k as f64 * dt))
    }

    /// `error(dt)`, the error at 10 s with step dt, falls 16-fold when dt halves.
    fn assert_fourth_order(error: impl Fn(f64) -> f64) {
        let ratio = error(0.02) / error(0.01);
        assert!((14.0..18.0).contains(&ratio), "error ratio {ratio}");
    }

    #[test]
    fn rk4_on_harmonic_oscillator_is_fourth_order() {
        assert_fourth_order(|dt| {
            let s = over_ten_seconds(Oscillator { x: 1.0, v: 0.0 }, dt, |s, _| {
                rk4_step(s, dt, |s| Oscillator { x: s.v, v: -s.x })
            });
            (s.x - 10f64.cos()).abs()
        });
    }

    #[test]
    fn rk4_with_inputs_integrates_a_known_forcing_to_fourth_order() {
        // ẋ = u(t) = cos t: x(10) = sin 10.
        assert_fourth_order(|dt| {
            let s = over_ten_seconds(Oscillator { x: 0.0, v: 0.0 }, dt, |s, t| {
                let u = [t.cos(), (t + 0.5 * dt).cos(), (t + dt).cos()];
                rk4_step_with_inputs(s, dt, [&u[0], &u[1], &u[2]], |_, u| Oscillator { x: *u, v: 0.0 })
            });
            (s.x - 10f64.sin()).abs()
        });
    }

    #[test]
    fn names_and_flattening_round_trip() {
        let s = Oscillator { x: 1.5, v: -2.0 };
        assert_eq!(Oscillator::NAMES, &["x", "v"]);
        let back = Oscillator::from_slice(&s.to_vec());
        assert_eq!((back.x, back.v), (1.5, -2.0));
    }
}
