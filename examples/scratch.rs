use zagi::analysis::trim::TrimTarget;
use zagi::control::actuated::least_damping;
use zagi::control::design::operating_point;
use zagi::control::pid_autopilot::{PidAutopilot, PidDesign, PidGainSet};
use zagi::dynamics::actuators::ActuatorConfig;
use zagi::dynamics::models::six_dof::SixDof;
use zagi::dynamics::params::{Airframe, DeflectionDrag};
fn main() {
    let af = Airframe { deflection_drag: DeflectionDrag::Absolute, ..Airframe::zagi() };
    let model = SixDof::new(af.clone());
    let target = TrimTarget::straight(13.0, -4f64.to_radians());
    let lin = operating_point(&model, &target).unwrap();
    let tf = lin.transfer_functions();
    let act = ActuatorConfig::pyfly();
    for e_theta in [10.0f64, 15.0, 20.0, 30.0] {
        for zeta_theta in [0.8, 1.0] {
            for w_h in [12.0, 25.0, 35.0, 50.0, 70.0] {
                for omega_v in [0.5, 0.8, 1.2, 1.6] {
                    let d = PidDesign { e_theta_max: e_theta.to_radians(), zeta_theta, w_h, omega_v, ..PidDesign::default() };
                    let g = PidGainSet::design(&af, &tf, &lin.trim, &d).unwrap();
                    let eig = PidAutopilot::longitudinal_through(&lin, &g, &act);
                    let worst = eig.iter().cloned().min_by(|a, b| (-a.0/a.0.hypot(a.1)).partial_cmp(&(-b.0/b.0.hypot(b.1))).unwrap()).unwrap();
                    println!("eth {e_theta:4} zt {zeta_theta} wh {w_h:4} wv {omega_v}: zeta_min {:.3} at {:.2}{:+.2}i  w_theta {:.1}", least_damping(&eig), worst.0, worst.1, g.omega_theta);
                }
            }
        }
    }
}
