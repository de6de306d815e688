//! Cost of the flight core's hot path: the 6-DoF derivative, one RK4 step, and one
//! simulator step with Dryden turbulence (gust update + RK4 + normalization).
//! Figures only; nothing here passes or fails on time.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Vector3;
use zagi::dynamics::integrate::rk4_step;
use zagi::dynamics::models::six_dof::{Controls, EulerState, SixDof};
use zagi::dynamics::models::{AirMass, Model};
use zagi::dynamics::simulator::Simulator;
use zagi::dynamics::wind::{GustModel, Turbulence, Wind};
use zagi::Airframe;

fn cruise() -> EulerState {
    EulerState {
        pn: 0.0,
        pe: 0.0,
        pd: -50.0,
        u: 12.8,
        v: 0.1,
        w: 2.4,
        phi: 0.05,
        theta: 0.12,
        psi: 0.3,
        p: 0.01,
        q: 0.02,
        r: -0.01,
    }
}

fn bench(c: &mut Criterion) {
    let model = SixDof::new(Airframe::zagi());
    let x = cruise().to_quaternion();
    let u = Controls {
        delta_e: -0.35,
        delta_a: 0.01,
        delta_t: 0.4,
    };
    let air = AirMass {
        steady_ned: Vector3::new(0.0, 4.0, 0.0),
        gust_body: Vector3::new(0.3, -0.2, 0.1),
    };

    c.bench_function("six_dof_derivative", |b| {
        b.iter(|| model.derivative(black_box(&x), black_box(&u), black_box(&air)))
    });
    c.bench_function("six_dof_rk4_step", |b| {
        b.iter(|| rk4_step(black_box(&x), 0.01, |s| model.derivative(s, &u, &air)))
    });

    let wind = Wind::new(Vector3::new(0.0, 4.0, 0.0), Turbulence::Light, GustModel::MilF8785c).unwrap();
    let mut sim = Simulator::new(model.clone(), x, wind, 0.01, 1).unwrap();
    let mut steps = 0u32;
    c.bench_function("six_dof_step_with_dryden", |b| {
        b.iter(|| {
            // Restart every 1000 steps so the open-loop flight stays in a realistic envelope.
            steps += 1;
            if steps % 1000 == 0 {
                sim.reset(x, None).unwrap();
            }
            black_box(sim.step(black_box(&u)).unwrap().u)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
