//! Cost of the flight core's hot path: the 6-DoF derivative (the Zagi's and the X8's force
//! model), one RK4 step, one simulator step with Dryden turbulence (gust update + RK4 +
//! normalization: the reference step, `rust/dynamics/reference_step.rs`), and one step of the
//! native batch of 256 landings on one and two threads, with random actions (resets included)
//! and with actions near the trim: the ratio of the thread counts is the batch's thread
//! scaling. Figures only; nothing here passes or fails on time.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Vector3;
use zagi::dynamics::integrate::rk4_step;
use zagi::dynamics::models::six_dof::{Controls, SixDof};
use zagi::dynamics::models::{AirMass, Model};
use zagi::dynamics::reference_step::{cruise, ReferenceStep};
use zagi::task::action::controls_to_action;
use zagi::task::batch::{AutoReset, Batch, StepBuffers, INFO_SIZE};
use zagi::task::config::TaskConfig;
use zagi::task::episode::LandingTask;
use zagi::task::observation::OBSERVATION_SIZE;
use zagi::task::start::WIND_FIGURES;
use zagi::Airframe;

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
        gust_rates: Vector3::zeros(),
    };

    c.bench_function("six_dof_derivative", |b| {
        b.iter(|| model.derivative(black_box(&x), black_box(&u), black_box(&air)))
    });
    // The X8's force model (wind-frame forces, polynomial drag, pitch stall blending,
    // ducted fan) at the same state: its cost against the Zagi's.
    let x8 = SixDof::new(Airframe::x8());
    c.bench_function("six_dof_derivative_x8", |b| {
        b.iter(|| x8.derivative(black_box(&x), black_box(&u), black_box(&air)))
    });
    c.bench_function("six_dof_rk4_step", |b| {
        b.iter(|| rk4_step(black_box(&x), 0.01, |s| model.derivative(s, &u, &air)))
    });

    // The reference an env step is measured against (rust/dynamics/reference_step.rs).
    let mut reference = ReferenceStep::new();
    c.bench_function("six_dof_step_with_dryden", |b| b.iter(|| black_box(reference.step())));
}

/// One step of N landings: the per-env cost is the time over N. Two action streams: uniform
/// random actions (the servos on their rate limits, frequent crashes and resets) and actions
/// within 0.02 of the approach trim (a flown approach: the servos in their linear range).
fn bench_batch(c: &mut Criterion) {
    const N: usize = 256;
    let trim = {
        let task = LandingTask::new(TaskConfig::default()).unwrap();
        controls_to_action(&task.trim().controls, &task.config().airframe)
    };
    for (actions_name, centre, scale) in [("", [0.0; 3], 1.0), ("_near_trim", trim, 0.02)] {
        for threads in [1usize, 2] {
            let mut batch = Batch::new(TaskConfig::default(), N, Some(3000), AutoReset::NextStep, threads).unwrap();
            let seeds: Vec<u64> = (0..N as u64).collect();
            let (mut obs, mut final_obs) = (vec![0f32; N * OBSERVATION_SIZE], vec![0f32; N * OBSERVATION_SIZE]);
            let (mut rewards, mut info) = (vec![0.0; N], vec![0.0; N * INFO_SIZE]);
            let (mut terminated, mut truncated, mut reset) = (vec![false; N], vec![false; N], vec![false; N]);
            let (mut codes, mut wind) = (vec![0u8; 2 * N], vec![0.0; N * WIND_FIGURES.len()]);
            batch.reset(&seeds, None, &mut obs, &mut wind).unwrap();
            // A fixed pseudo-random action sequence (an LCG: no RNG crate in the timed loop).
            let mut state = 1u64;
            let mut actions = vec![0.0; N * 3];
            let name = format!(
                "batch_step_256_envs{actions_name}_{threads}_thread{}",
                if threads > 1 { "s" } else { "" }
            );
            c.bench_function(&name, |b| {
                b.iter(|| {
                    for (k, a) in actions.iter_mut().enumerate() {
                        state = state
                            .wrapping_mul(6364136223846793005)
                            .wrapping_add(1442695040888963407);
                        let uniform = (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
                        *a = centre[k % 3] + scale * uniform;
                    }
                    batch
                        .step(StepBuffers {
                            actions: &actions,
                            seeds: &seeds,
                            observations: &mut obs,
                            rewards: &mut rewards,
                            terminated: &mut terminated,
                            truncated: &mut truncated,
                            reset: &mut reset,
                            final_observations: &mut final_obs,
                            codes: &mut codes,
                            info: &mut info,
                            reset_wind: &mut wind,
                        })
                        .unwrap();
                })
            });
        }
    }
}

criterion_group!(benches, bench, bench_batch);
criterion_main!(benches);
