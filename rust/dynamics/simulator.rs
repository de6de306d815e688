//! The one owner of mutable simulation state: a model, its state, the wind and the clock.
//!
//! Each step: update the Dryden gusts (and, when the wind has them, the rotational gusts)
//! with the current airspeed and altitude (they are then held over the step), saturate
//! the controls, take one RK4 step, restore the model's invariants, and refuse a
//! non-finite result (the state is left unchanged).
//!
//! With [`Simulator::with_actuators`] the saturated controls are commands to servos and a
//! motor ([`crate::dynamics::actuators`]) that move within the step; the RK4 stages see the
//! surfaces where they are at each stage's time. Without, the controls act at once and are
//! held over the step (the thesis' plant).

use std::collections::BTreeMap;
use std::str::FromStr;

use crate::dynamics::actuators::{ActuatorConfig, Actuators, Channels};
use crate::dynamics::integrate::{rk4_step, rk4_step_with_inputs, StateVector};
use crate::dynamics::models::coordinated_2d::{self, Coordinated2d};
use crate::dynamics::models::point_mass_2d::{self, PointMass2d};
use crate::dynamics::models::point_mass_3d::{self, PointMass3d};
use crate::dynamics::models::six_dof::{self, quaternion_from_euler, SixDof};
use crate::dynamics::models::{AirMass, Model, Surfaces};
use crate::dynamics::params::Airframe;
use crate::dynamics::rotational_gusts::RotationalGusts;
use crate::dynamics::wind::{DrydenGusts, Wind};
use crate::error::{require_positive, Error, Result};

/// A model stepped at a fixed rate in a given wind.
#[derive(Debug, Clone)]
pub struct Simulator<M: Model> {
    /// The model (parameters).
    pub model: M,
    state: M::State,
    wind: Wind,
    gusts: DrydenGusts,
    rotational: Option<RotationalGusts>,
    actuated: Option<Actuated<M>>,
    air: AirMass,
    dt: f64,
    time: f64,
}

/// Servos and motor with the model's mapping between controls and physical channels.
struct Actuated<M: Model> {
    actuators: Actuators,
    to_channels: fn(&M::Controls) -> Channels,
    from_channels: fn(&Channels) -> M::Controls,
}

impl<M: Model> Clone for Actuated<M> {
    fn clone(&self) -> Self {
        Actuated {
            actuators: self.actuators.clone(),
            to_channels: self.to_channels,
            from_channels: self.from_channels,
        }
    }
}

impl<M: Model> std::fmt::Debug for Actuated<M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Actuated").field("actuators", &self.actuators).finish()
    }
}

impl<M: Model> Simulator<M> {
    /// A simulator at `initial`; `dt` > 0 s; `seed` drives the gusts.
    pub fn new(model: M, initial: M::State, wind: Wind, dt: f64, seed: u64) -> Result<Self> {
        require_positive("dt", dt)?;
        if !M::USES_WIND && wind != Wind::calm() {
            return Err(Error::invalid(
                "wind",
                "this model assumes calm air (thesis §2.2–2.4); use the six_dof model for wind",
            ));
        }
        let gusts = DrydenGusts::new(wind.turbulence, wind.model, seed);
        let rotational = (M::USES_WIND && wind.rotational).then(|| RotationalGusts::new(model.span(), seed, &gusts));
        let air = AirMass {
            steady_ned: wind.steady_ned,
            ..AirMass::default()
        };
        let mut sim = Simulator {
            model,
            state: initial,
            wind,
            gusts,
            rotational,
            actuated: None,
            air,
            dt,
            time: 0.0,
        };
        sim.reset(initial, None)?;
        Ok(sim)
    }

    /// Restarts the clock at `state`; with `seed`, the gusts restart from that seed too,
    /// otherwise their random stream continues.
    pub fn reset(&mut self, state: M::State, seed: Option<u64>) -> Result<()> {
        if !state.is_finite() {
            return Err(Error::invalid("state", "every value must be finite"));
        }
        if let Some(seed) = seed {
            self.gusts.reseed(seed);
            if let Some(r) = self.rotational.as_mut() {
                r.reseed(seed, &self.gusts);
            }
        }
        self.state = self.model.normalize(&state);
        self.time = 0.0;
        self.air.gust_body = self.gusts.gust(self.model.altitude(&self.state));
        Ok(())
    }

    /// Advances one step with `controls` (saturated first) and returns the new state.
    pub fn step(&mut self, controls: &M::Controls) -> Result<&M::State> {
        if !controls.is_finite() {
            let names = M::Controls::NAMES;
            let bad = controls.to_vec().iter().position(|v| !v.is_finite()).unwrap_or(0);
            return Err(Error::invalid(format!("controls.{}", names[bad]), "must be finite"));
        }
        let u = self.model.apply_limits(controls);
        if M::USES_WIND {
            let va = self.model.airspeed(&self.state, &self.air);
            self.air.gust_body = self.gusts.step(va, self.model.altitude(&self.state), self.dt);
            if let Some(r) = self.rotational.as_mut() {
                self.air.gust_rates = r.step(&self.gusts, va, self.dt);
            }
        }
        let air = self.air;
        let model = &self.model;
        let (next, servos_before) = match self.actuated.as_mut() {
            None => (rk4_step(&self.state, self.dt, |x| model.derivative(x, &u, &air)), None),
            Some(a) => {
                let before = *a.actuators.state();
                let start = (a.from_channels)(&a.actuators.channels());
                let (middle, end) = a.actuators.advance(&(a.to_channels)(&u), self.dt);
                let stages = [&start, &(a.from_channels)(&middle), &(a.from_channels)(&end)];
                let next = rk4_step_with_inputs(&self.state, self.dt, stages, |x, u| model.derivative(x, u, &air));
                (next, Some(before))
            }
        };
        let next = model.normalize(&next);
        if !next.is_finite() {
            if let (Some(a), Some(before)) = (self.actuated.as_mut(), servos_before) {
                a.actuators.restore(before);
            }
            return Err(Error::Numerical(format!(
                "the state became non-finite at t = {:.3} s (state left at its last finite value)",
                self.time
            )));
        }
        self.state = next;
        self.time += self.dt;
        Ok(&self.state)
    }

    /// Puts the servos and the motor (if any) at rest at `controls` (saturated first), as
    /// after a long trimmed flight; the next step starts from there.
    pub fn settle_actuators(&mut self, controls: &M::Controls) {
        let u = self.model.apply_limits(controls);
        if let Some(a) = self.actuated.as_mut() {
            a.actuators.settle(&(a.to_channels)(&u));
        }
    }

    /// The servos and motor, when the simulator has them.
    pub fn actuators(&self) -> Option<&Actuators> {
        self.actuated.as_ref().map(|a| &a.actuators)
    }

    /// The controls the air sees now: the surfaces' positions and the delivered throttle
    /// with actuators, otherwise `None` (the commanded controls act at once).
    pub fn delivered_controls(&self) -> Option<M::Controls> {
        self.actuated
            .as_ref()
            .map(|a| (a.from_channels)(&a.actuators.channels()))
    }

    /// The current state.
    pub fn state(&self) -> &M::State {
        &self.state
    }
    /// Simulated time since the last reset, s.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Step length, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// The air mass used by the last step (steady wind and current gust).
    pub fn air(&self) -> &AirMass {
        &self.air
    }
    /// The wind configuration.
    pub fn wind(&self) -> &Wind {
        &self.wind
    }
}

impl<M: Surfaces> Simulator<M> {
    /// The same simulator with servos and a motor between the controls and the airframe
    /// (surface limit: the model's), at rest at zero until [`Simulator::settle_actuators`].
    pub fn with_actuators(mut self, config: ActuatorConfig) -> Result<Self> {
        let actuators = Actuators::new(config, self.model.surface_limit())?;
        self.actuated = Some(Actuated {
            actuators,
            to_channels: M::to_channels,
            from_channels: M::from_channels,
        });
        Ok(self)
    }
}

/// The four models, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelKind {
    /// 6-DoF rigid body (`six_dof`).
    SixDof,
    /// 2D point mass (`point_mass_2d`).
    PointMass2d,
    /// 2D coordinated flight (`coordinated_2d`).
    Coordinated2d,
    /// 3D point mass (`point_mass_3d`).
    PointMass3d,
}

impl ModelKind {
    /// Every model.
    pub const ALL: [ModelKind; 4] = [
        ModelKind::SixDof,
        ModelKind::PointMass2d,
        ModelKind::Coordinated2d,
        ModelKind::PointMass3d,
    ];

    /// The name that [`FromStr`] accepts.
    pub fn name(&self) -> &'static str {
        match self {
            ModelKind::SixDof => "six_dof",
            ModelKind::PointMass2d => "point_mass_2d",
            ModelKind::Coordinated2d => "coordinated_2d",
            ModelKind::PointMass3d => "point_mass_3d",
        }
    }
}

impl FromStr for ModelKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        crate::error::by_name("model", s, &ModelKind::ALL, ModelKind::name)
    }
}

/// Builds a struct from `name → value` pairs: every field required, no unknown names.
pub fn from_named<S: StateVector>(what: &str, values: &BTreeMap<String, f64>) -> Result<S> {
    if let Some(unknown) = values.keys().find(|k| !S::NAMES.contains(&k.as_str())) {
        return Err(Error::invalid(
            format!("{what}.{unknown}"),
            format!("unknown field; expected {}", S::NAMES.join(", ")),
        ));
    }
    let mut flat = Vec::with_capacity(S::NAMES.len());
    for name in S::NAMES {
        let v = *values
            .get(*name)
            .ok_or_else(|| Error::invalid(format!("{what}.{name}"), "missing"))?;
        if !v.is_finite() {
            return Err(Error::invalid(
                format!("{what}.{name}"),
                format!("must be finite, got {v}"),
            ));
        }
        flat.push(v);
    }
    Ok(S::from_slice(&flat))
}

/// Pairs a struct's field names with its values.
pub fn to_named<S: StateVector>(x: &S) -> Vec<(&'static str, f64)> {
    S::NAMES.iter().copied().zip(x.to_vec()).collect()
}

/// A simulator of any of the four models, driven by named values (the Python binding's
/// view). It must be [`AnySimulator::reset`] to a state before it steps.
#[derive(Debug, Clone)]
pub struct AnySimulator {
    model: ModelSimulator,
    started: bool,
}

/// The simulator of one model kind.
#[derive(Debug, Clone)]
enum ModelSimulator {
    /// 6-DoF.
    SixDof(Simulator<SixDof>),
    /// 2D point mass.
    PointMass2d(Simulator<PointMass2d>),
    /// 2D coordinated flight.
    Coordinated2d(Simulator<Coordinated2d>),
    /// 3D point mass.
    PointMass3d(Simulator<PointMass3d>),
}

/// Applies `$body` to the inner simulator whatever the model.
macro_rules! each {
    ($self:expr, $sim:ident => $body:expr) => {
        match $self {
            ModelSimulator::SixDof($sim) => $body,
            ModelSimulator::PointMass2d($sim) => $body,
            ModelSimulator::Coordinated2d($sim) => $body,
            ModelSimulator::PointMass3d($sim) => $body,
        }
    };
}

impl AnySimulator {
    /// A simulator of `kind` (holding a placeholder state — level, 12 m/s north at 100 m
    /// where altitude applies — until the first reset); the airframe is validated.
    pub fn new(kind: ModelKind, airframe: Airframe, wind: Wind, dt: f64, seed: u64) -> Result<Self> {
        airframe.validate()?;
        let v0 = 12.0;
        let model = match kind {
            ModelKind::SixDof => {
                let x0 = six_dof::State {
                    pn: 0.0,
                    pe: 0.0,
                    pd: -100.0,
                    u: v0,
                    v: 0.0,
                    w: 0.0,
                    e0: 1.0,
                    e1: 0.0,
                    e2: 0.0,
                    e3: 0.0,
                    p: 0.0,
                    q: 0.0,
                    r: 0.0,
                };
                ModelSimulator::SixDof(Simulator::new(SixDof::new(airframe), x0, wind, dt, seed)?)
            }
            ModelKind::PointMass2d => {
                let x0 = point_mass_2d::State {
                    x: 0.0,
                    y: 0.0,
                    v: v0,
                    psi: 0.0,
                };
                ModelSimulator::PointMass2d(Simulator::new(PointMass2d, x0, wind, dt, seed)?)
            }
            ModelKind::Coordinated2d => {
                let x0 = coordinated_2d::State {
                    x: 0.0,
                    y: 0.0,
                    phi: 0.0,
                    psi: 0.0,
                    v: v0,
                };
                let model = Coordinated2d {
                    gravity: airframe.gravity,
                };
                ModelSimulator::Coordinated2d(Simulator::new(model, x0, wind, dt, seed)?)
            }
            ModelKind::PointMass3d => {
                let x0 = point_mass_3d::State {
                    x: 0.0,
                    y: 0.0,
                    z: -100.0,
                    phi: 0.0,
                    gamma: 0.0,
                    psi: 0.0,
                    v: v0,
                };
                ModelSimulator::PointMass3d(Simulator::new(PointMass3d { airframe }, x0, wind, dt, seed)?)
            }
        };
        Ok(AnySimulator { model, started: false })
    }

    /// Names of the state fields.
    pub fn state_names(&self) -> &'static [&'static str] {
        fn names<M: Model>(_: &Simulator<M>) -> &'static [&'static str] {
            M::State::NAMES
        }
        each!(&self.model, s => names(s))
    }

    /// Names of the control fields.
    pub fn control_names(&self) -> &'static [&'static str] {
        fn names<M: Model>(_: &Simulator<M>) -> &'static [&'static str] {
            M::Controls::NAMES
        }
        each!(&self.model, s => names(s))
    }

    /// The state as `name → value` pairs.
    pub fn state(&self) -> Vec<(&'static str, f64)> {
        each!(&self.model, s => to_named(s.state()))
    }

    /// Resets to a named state. The 6-DoF model also accepts `phi`, `theta`, `psi` in
    /// place of the quaternion `e0`…`e3`.
    pub fn reset(&mut self, values: &BTreeMap<String, f64>, seed: Option<u64>) -> Result<()> {
        self.reset_model(values, seed)?;
        self.started = true;
        Ok(())
    }

    fn reset_model(&mut self, values: &BTreeMap<String, f64>, seed: Option<u64>) -> Result<()> {
        match &mut self.model {
            ModelSimulator::SixDof(s) => {
                let euler = ["phi", "theta", "psi"];
                let state = if euler.iter().any(|k| values.contains_key(*k)) {
                    let mut v = values.clone();
                    let mut angle = |k: &str| -> Result<f64> {
                        v.remove(k)
                            .ok_or_else(|| Error::invalid(format!("state.{k}"), "missing"))
                    };
                    let (phi, theta, psi) = (angle("phi")?, angle("theta")?, angle("psi")?);
                    let [e0, e1, e2, e3] = quaternion_from_euler(phi, theta, psi);
                    for (k, e) in [("e0", e0), ("e1", e1), ("e2", e2), ("e3", e3)] {
                        if v.insert(k.to_string(), e).is_some() {
                            return Err(Error::invalid(
                                format!("state.{k}"),
                                "give either the quaternion e0..e3 or the Euler angles phi, theta, psi, not both",
                            ));
                        }
                    }
                    from_named("state", &v)?
                } else {
                    from_named("state", values)?
                };
                s.reset(state, seed)
            }
            ModelSimulator::PointMass2d(s) => s.reset(from_named("state", values)?, seed),
            ModelSimulator::Coordinated2d(s) => s.reset(from_named("state", values)?, seed),
            ModelSimulator::PointMass3d(s) => s.reset(from_named("state", values)?, seed),
        }
    }

    /// One step with named controls (every control required).
    /// Errors with [`Error::ResetNeeded`] before the first [`AnySimulator::reset`].
    pub fn step(&mut self, controls: &BTreeMap<String, f64>) -> Result<()> {
        if !self.started {
            return Err(Error::ResetNeeded("call reset(state) before step()".into()));
        }
        each!(&mut self.model, s => { let u = from_named("controls", controls)?; s.step(&u).map(|_| ()) })
    }

    /// Simulated time since the last reset, s.
    pub fn time(&self) -> f64 {
        each!(&self.model, s => s.time())
    }

    /// Derived outputs of the 6-DoF state: airspeed, α, β, Euler angles, altitude, and the
    /// current gust (u, v, w) in body axes. Empty for the other models.
    pub fn outputs(&self) -> Vec<(&'static str, f64)> {
        match &self.model {
            ModelSimulator::SixDof(s) => {
                let x = s.state();
                let ad = s.model.air_data(x, s.air());
                let (phi, theta, psi) = x.euler();
                let g = s.air().gust_body;
                vec![
                    ("va", ad.va),
                    ("alpha", ad.alpha),
                    ("beta", ad.beta),
                    ("phi", phi),
                    ("theta", theta),
                    ("psi", psi),
                    ("h", x.altitude()),
                    ("gust_u", g.x),
                    ("gust_v", g.y),
                    ("gust_w", g.z),
                ]
            }
            _ => Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::wind::{GustModel, Turbulence};
    use approx::assert_relative_eq;
    use nalgebra::Vector3;

    fn named(pairs: &[(&str, f64)]) -> BTreeMap<String, f64> {
        pairs.iter().map(|(k, v)| (k.to_string(), *v)).collect()
    }

    #[test]
    fn point_mass_2d_straight_line_matches_the_thesis_run() {
        // Thesis §3.3: v = 20 m/s, ψ = 45°, from (0, 100), 180 s.
        let x0 = point_mass_2d::State {
            x: 0.0,
            y: 100.0,
            v: 20.0,
            psi: std::f64::consts::FRAC_PI_4,
        };
        let mut sim = Simulator::new(PointMass2d, x0, Wind::calm(), 0.01, 0).unwrap();
        let u = point_mass_2d::Controls { a_lon: 0.0, a_lat: 0.0 };
        for _ in 0..18000 {
            sim.step(&u).unwrap();
        }
        let d = 20.0 * 180.0 / 2f64.sqrt();
        assert_relative_eq!(sim.state().x, d, max_relative = 1e-9);
        assert_relative_eq!(sim.state().y, 100.0 + d, max_relative = 1e-9);
        assert_relative_eq!(sim.time(), 180.0, max_relative = 1e-9);
    }

    #[test]
    fn coordinated_turn_traces_a_circle_of_the_trim_radius() {
        // φ = atan(v²/(R g)), R = 100 m, v = 20 m/s, from (0, 100) heading 45°.
        let (v, radius, g): (f64, f64, f64) = (20.0, 100.0, 9.81);
        let phi = (v * v / (radius * g)).atan();
        let psi0 = std::f64::consts::FRAC_PI_4;
        let x0 = coordinated_2d::State {
            x: 0.0,
            y: 100.0,
            phi,
            psi: psi0,
            v,
        };
        let mut sim = Simulator::new(Coordinated2d { gravity: g }, x0, Wind::calm(), 0.01, 0).unwrap();
        // Right turn: the centre lies to the right of the velocity.
        let centre = (x0.x - radius * psi0.sin(), x0.y + radius * psi0.cos());
        let u = coordinated_2d::Controls { u1: 0.0, u2: 0.0 };
        let mut worst: f64 = 0.0;
        for _ in 0..18000 {
            let s = sim.step(&u).unwrap();
            let r = ((s.x - centre.0).powi(2) + (s.y - centre.1).powi(2)).sqrt();
            worst = worst.max((r - radius).abs() / radius);
        }
        assert!(worst < 1e-3, "radius error {worst}");
    }

    #[test]
    fn point_mass_3d_level_trim_holds_altitude_and_speed() {
        // Thesis §3.2 A: C_L = 2mg/(ρv²S), T = D.
        let af = Airframe::zagi();
        let v = 15.0;
        let model = PointMass3d { airframe: af.clone() };
        let c_l = 2.0 * af.mass * af.gravity / (af.rho * v * v * af.wing_area);
        let (_, drag) = model.lift_drag(v, c_l);
        let x0 = point_mass_3d::State {
            x: 0.0,
            y: 0.0,
            z: -100.0,
            phi: 0.0,
            gamma: 0.0,
            psi: 0.0,
            v,
        };
        let mut sim = Simulator::new(model, x0, Wind::calm(), 0.01, 0).unwrap();
        let u = point_mass_3d::Controls {
            thrust: drag,
            roll_rate: 0.0,
            c_l,
        };
        for _ in 0..6000 {
            sim.step(&u).unwrap();
        }
        assert_relative_eq!(sim.state().z, -100.0, epsilon = 1e-9);
        assert_relative_eq!(sim.state().v, v, epsilon = 1e-9);
        assert_relative_eq!(sim.state().x, v * 60.0, max_relative = 1e-9);
    }

    /// Final 6-DoF state after 4 s of a rolling, pitching manoeuvre at step `dt`.
    fn manoeuvre(dt: f64) -> six_dof::State {
        let mut sim = match AnySimulator::new(ModelKind::SixDof, Airframe::zagi(), Wind::calm(), dt, 0)
            .unwrap()
            .model
        {
            ModelSimulator::SixDof(s) => s,
            _ => unreachable!(),
        };
        let u = six_dof::Controls {
            delta_e: -0.35,
            delta_a: 0.08,
            delta_t: 0.7,
        };
        let n = (4.0 / dt).round() as usize;
        for _ in 0..n {
            sim.step(&u).unwrap();
        }
        *sim.state()
    }

    #[test]
    fn rk4_is_fourth_order_on_the_six_dof_model() {
        let reference = manoeuvre(0.00125);
        let error = |dt: f64| {
            let x = manoeuvre(dt);
            x.to_vec()
                .iter()
                .zip(reference.to_vec())
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        };
        let (e1, e2) = (error(0.04), error(0.02));
        let ratio = e1 / e2;
        assert!((12.0..20.0).contains(&ratio), "errors {e1:e} / {e2:e} = {ratio}");
    }

    /// The simulator's current (placeholder) state as named values.
    fn start_of(sim: &AnySimulator) -> BTreeMap<String, f64> {
        sim.state().into_iter().map(|(k, v)| (k.to_string(), v)).collect()
    }

    #[test]
    fn bad_input_is_rejected_with_the_field_named() {
        let field = crate::error::field_of;
        for dt in [0.0, -0.01, f64::NAN, f64::INFINITY] {
            let e = AnySimulator::new(ModelKind::SixDof, Airframe::zagi(), Wind::calm(), dt, 0).unwrap_err();
            assert_eq!(field(e), "dt");
        }
        assert_eq!(field("six_dofs".parse::<ModelKind>().unwrap_err()), "model");
        let windy = Wind::new(Vector3::new(3.0, 0.0, 0.0), Turbulence::Light, GustModel::MilF8785c).unwrap();
        let e = AnySimulator::new(ModelKind::PointMass2d, Airframe::zagi(), windy, 0.01, 0).unwrap_err();
        assert_eq!(field(e), "wind");

        let mut sim = AnySimulator::new(ModelKind::SixDof, Airframe::zagi(), Wind::calm(), 0.01, 0).unwrap();
        let trim = named(&[("delta_e", 0.0), ("delta_a", 0.0), ("delta_t", 0.5)]);
        assert!(matches!(sim.step(&trim), Err(Error::ResetNeeded(_))));
        let start = start_of(&sim);
        sim.reset(&start, None).unwrap();
        sim.step(&trim).unwrap();
        let e = sim
            .step(&named(&[("delta_e", f64::NAN), ("delta_a", 0.0), ("delta_t", 0.5)]))
            .unwrap_err();
        assert_eq!(field(e), "controls.delta_e");
        let e = sim.step(&named(&[("delta_e", 0.0), ("delta_a", 0.0)])).unwrap_err();
        assert_eq!(field(e), "controls.delta_t");
        let e = sim
            .step(&named(&[
                ("delta_e", 0.0),
                ("delta_a", 0.0),
                ("delta_t", 0.5),
                ("rudder", 0.0),
            ]))
            .unwrap_err();
        assert_eq!(field(e), "controls.rudder");
        let mut state: BTreeMap<String, f64> = sim.state().into_iter().map(|(k, v)| (k.to_string(), v)).collect();
        state.insert("u".into(), f64::INFINITY);
        assert_eq!(field(sim.reset(&state, None).unwrap_err()), "state.u");
    }

    #[test]
    fn six_dof_reset_accepts_euler_angles() {
        let mut sim = AnySimulator::new(ModelKind::SixDof, Airframe::zagi(), Wind::calm(), 0.01, 0).unwrap();
        let state = named(&[
            ("pn", 0.0),
            ("pe", 0.0),
            ("pd", -50.0),
            ("u", 12.0),
            ("v", 0.0),
            ("w", 1.0),
            ("phi", 0.2),
            ("theta", 0.1),
            ("psi", -0.5),
            ("p", 0.0),
            ("q", 0.0),
            ("r", 0.0),
        ]);
        sim.reset(&state, Some(3)).unwrap();
        let out: BTreeMap<_, _> = sim.outputs().into_iter().collect();
        assert_relative_eq!(out["phi"], 0.2, epsilon = 1e-12);
        assert_relative_eq!(out["theta"], 0.1, epsilon = 1e-12);
        assert_relative_eq!(out["psi"], -0.5, epsilon = 1e-12);
        assert_relative_eq!(out["h"], 50.0);
    }

    #[test]
    fn same_seed_same_turbulent_flight() {
        let wind = Wind::new(Vector3::new(2.0, -3.0, 0.0), Turbulence::Moderate, GustModel::MilF8785c).unwrap();
        let run = |seed: u64| {
            let mut sim = AnySimulator::new(ModelKind::SixDof, Airframe::zagi(), wind.clone(), 0.01, seed).unwrap();
            sim.reset(&start_of(&sim), Some(seed)).unwrap();
            let u = named(&[("delta_e", -0.3), ("delta_a", 0.0), ("delta_t", 0.6)]);
            for _ in 0..500 {
                sim.step(&u).unwrap();
            }
            sim.state().iter().map(|(_, v)| v.to_bits()).collect::<Vec<_>>()
        };
        assert_eq!(run(5), run(5));
        assert_ne!(run(5), run(6));
    }

    /// The rotational gusts draw from a stream of their own: switching them on leaves the
    /// translational gusts' random numbers as they were (the gusts then differ only through
    /// the flight, whose airspeed and height set their filters) and changes the flight; a
    /// seed reproduces it.
    #[test]
    fn rotational_gusts_keep_the_translational_stream() {
        let wind = Wind::new(Vector3::new(0.0, 3.0, 0.0), Turbulence::Light, GustModel::MilF8785c).unwrap();
        let fly = |wind: Wind| {
            let mut sim = AnySimulator::new(ModelKind::SixDof, Airframe::zagi(), wind, 0.01, 9).unwrap();
            sim.reset(&start_of(&sim), Some(9)).unwrap();
            let u = named(&[("delta_e", -0.3), ("delta_a", 0.0), ("delta_t", 0.6)]);
            let ModelSimulator::SixDof(_) = &sim.model else {
                unreachable!()
            };
            let mut gusts = Vec::new();
            for _ in 0..300 {
                sim.step(&u).unwrap();
                if let ModelSimulator::SixDof(s) = &sim.model {
                    gusts.push((s.air().gust_body, s.air().gust_rates));
                }
            }
            (gusts, sim.state().iter().map(|(_, v)| v.to_bits()).collect::<Vec<_>>())
        };
        let (plain, plain_end) = fly(wind.clone());
        let (rotating, rotating_end) = fly(wind.clone().with_rotational_gusts(true));
        assert_eq!(plain[0].0, rotating[0].0);
        assert!(plain.iter().all(|g| g.1 == Vector3::zeros()));
        assert!(rotating.iter().all(|g| g.1.iter().all(|v| v.is_finite())));
        assert!(rotating.iter().any(|g| g.1.x.abs() > 0.05));
        assert_ne!(plain_end, rotating_end);
        assert_eq!(fly(wind.with_rotational_gusts(true)).1, rotating_end);
    }

    fn six_dof_sim() -> Simulator<SixDof> {
        match AnySimulator::new(ModelKind::SixDof, Airframe::zagi(), Wind::calm(), 0.01, 0)
            .unwrap()
            .model
        {
            ModelSimulator::SixDof(s) => s,
            _ => unreachable!(),
        }
    }

    /// Servos at rest on a held command deliver exactly that command: the flight is the
    /// instant plant's to round-off; a step command reaches the airframe late.
    #[test]
    fn settled_actuators_fly_the_instant_plant_and_a_step_arrives_late() {
        let held = six_dof::Controls {
            delta_e: -0.35,
            delta_a: 0.08,
            delta_t: 0.7,
        };
        let mut instant = six_dof_sim();
        let mut servo = six_dof_sim().with_actuators(ActuatorConfig::pyfly()).unwrap();
        servo.settle_actuators(&held);
        assert!(instant.delivered_controls().is_none());
        for _ in 0..200 {
            instant.step(&held).unwrap();
            servo.step(&held).unwrap();
        }
        for (a, b) in instant.state().to_vec().iter().zip(servo.state().to_vec()) {
            assert_relative_eq!(*a, b, epsilon = 1e-9, max_relative = 1e-9);
        }
        let delivered = servo.delivered_controls().unwrap();
        assert_relative_eq!(delivered.delta_e, held.delta_e, epsilon = 1e-12);
        assert_relative_eq!(delivered.delta_t, held.delta_t, epsilon = 1e-12);
        // A nose-up step: after one 10 ms step the servo has delivered a small part of it,
        // and the pitch rate lags the instant plant's.
        let step = six_dof::Controls {
            delta_e: held.delta_e - 0.1,
            ..held
        };
        instant.step(&step).unwrap();
        servo.step(&step).unwrap();
        let moved = held.delta_e - servo.delivered_controls().unwrap().delta_e;
        assert!((0.0..0.05).contains(&moved), "delivered {moved} of 0.1 rad");
        assert!(
            servo.state().q < instant.state().q,
            "{} vs {}",
            servo.state().q,
            instant.state().q
        );
        assert!(servo.actuators().unwrap().state().right_rate < 0.0);
    }

    #[test]
    fn bad_actuators_are_refused_by_name() {
        let bad = ActuatorConfig {
            damping: -1.0,
            ..ActuatorConfig::pyfly()
        };
        match six_dof_sim().with_actuators(bad) {
            Err(Error::InvalidInput { field, .. }) => assert_eq!(field, "actuators.damping"),
            other => panic!("{other:?}"),
        }
    }
}
