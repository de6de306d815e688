//! Many landings stepped in one call: the native vector environment.
//!
//! A [`Batch`] owns N [`LandingTask`]s. [`Batch::step`] advances all of them with one
//! action each, writing observations, rewards, flags and end records into caller-provided
//! buffers (numpy arrays allocated once on the Python side): nothing is allocated per step.
//! When N is large enough, helper threads that live as long as the batch step it with the
//! calling thread, each claiming a few envs at a time until none are left; each env's
//! result does not depend on which thread stepped it.
//!
//! **Time limit.** With `max_steps`, an episode is truncated after that many steps (the
//! flag is set whatever the termination flag says, as Gymnasium's `TimeLimit` does).
//!
//! **Autoreset** ([`AutoReset`], Gymnasium 1.x modes):
//! - `NextStep`: an env that ended (terminated or truncated) is reset by the *next* call
//!   to [`Batch::step`], whose action for it is ignored; that step reports the reset
//!   observation, reward 0, both flags false and `reset[i] = true`.
//! - `SameStep` (stable-baselines3): an env that ended is reset in the same call; the
//!   observation it ended with goes to `final_observations`, the reset one to
//!   `observations`.
//! - `Disabled`: ended envs stay ended until [`Batch::reset`] with a mask.
//!
//! Every reset draws its episode from `seeds[i]`, so the caller decides the seed stream
//! (the Python side draws each env's seeds from its own generator, exactly as N single envs
//! would); with domain randomization the episode's plant is drawn from it too, so every env
//! flies its own plant, the one a single task reset with that seed flies.

use std::panic::AssertUnwindSafe;
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};

use crate::error::{Error, Result};
use crate::task::action::{check_action, ACTION_SIZE};
use crate::task::config::TaskConfig;
use crate::task::episode::LandingTask;
use crate::task::observation::OBSERVATION_SIZE;
use crate::task::outcome::END_FIGURES;
use crate::task::start::WIND_FIGURES;

/// Values per env in the `info` buffer: [`END_FIGURES`] then [`WIND_FIGURES`].
pub const INFO_SIZE: usize = END_FIGURES.len() + WIND_FIGURES.len();

/// Fewest envs per thread. A step of N envs takes N × ~3 µs (random actions, resets
/// included); waking a helper costs the caller a few µs, and the helper takes 10–50 µs to
/// join when a core is free (longer when not: the caller does not wait for it). Chosen with
/// a throughput sweep of 16–1024 envs on one and two threads on the
/// shared 2-core machine (with per-step spawned threads, 32 envs per thread gained 0–13 %,
/// 128 on 15–55 %); with another job on one core, two threads now match one from 128 envs
/// on, where a fixed split with spawned threads lost 40–50 %.
pub const MIN_ENVS_PER_THREAD: usize = 64;

/// When ended envs are reset (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AutoReset {
    /// Reset on the next step (Gymnasium's default).
    NextStep,
    /// Reset on the same step, keeping the final observation (stable-baselines3).
    SameStep,
    /// Never reset automatically.
    Disabled,
}

impl std::str::FromStr for AutoReset {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "next_step" => Ok(AutoReset::NextStep),
            "same_step" => Ok(AutoReset::SameStep),
            "disabled" => Ok(AutoReset::Disabled),
            other => Err(Error::invalid(
                "autoreset",
                format!("unknown mode '{other}'; expected next_step, same_step or disabled"),
            )),
        }
    }
}

/// The per-step buffers, each with N rows (row length in brackets).
#[derive(Debug, Default)]
pub struct StepBuffers<'a> {
    /// Normalized actions \[3\] (clipped, then rounded to `f32`, by the task).
    pub actions: &'a [f64],
    /// Seeds for envs reset during this step \[1\].
    pub seeds: &'a [u64],
    /// Observations [`OBSERVATION_SIZE`].
    pub observations: &'a mut [f32],
    /// Rewards \[1\].
    pub rewards: &'a mut [f64],
    /// Terminated flags \[1\].
    pub terminated: &'a mut [bool],
    /// Truncated flags \[1\].
    pub truncated: &'a mut [bool],
    /// Whether the env was reset during this step \[1\].
    pub reset: &'a mut [bool],
    /// Same-step mode: the observation an env ended with [`OBSERVATION_SIZE`].
    pub final_observations: &'a mut [f32],
    /// For envs that ended: outcome code and reason code \[2\]
    /// ([`crate::task::outcome::Outcome::code`], [`crate::task::outcome::Reason::code`];
    /// a truncation in the air has outcome 255).
    pub codes: &'a mut [u8],
    /// For envs that ended: [`END_FIGURES`] then the episode's [`WIND_FIGURES`] [`INFO_SIZE`].
    pub info: &'a mut [f64],
    /// For envs reset during this step: the new episode's [`WIND_FIGURES`] \[6\].
    pub reset_wind: &'a mut [f64],
}

/// Outcome code of an episode truncated in the air.
pub const TRUNCATED_CODE: u8 = 255;

impl<'a> StepBuffers<'a> {
    fn check(&self, n: usize) -> Result<()> {
        let rows = [
            ("actions", self.actions.len(), ACTION_SIZE),
            ("seeds", self.seeds.len(), 1),
            ("observations", self.observations.len(), OBSERVATION_SIZE),
            ("rewards", self.rewards.len(), 1),
            ("terminated", self.terminated.len(), 1),
            ("truncated", self.truncated.len(), 1),
            ("reset", self.reset.len(), 1),
            ("final_observations", self.final_observations.len(), OBSERVATION_SIZE),
            ("codes", self.codes.len(), 2),
            ("info", self.info.len(), INFO_SIZE),
            ("reset_wind", self.reset_wind.len(), WIND_FIGURES.len()),
        ];
        for (name, len, width) in rows {
            if len != n * width {
                return Err(Error::invalid(
                    name,
                    format!("expected {n} x {width} values, got {len}"),
                ));
            }
        }
        Ok(())
    }

    /// Splits every buffer after `k` envs.
    fn split_at(self, k: usize) -> (StepBuffers<'a>, StepBuffers<'a>) {
        let (a0, a1) = self.actions.split_at(k * ACTION_SIZE);
        let (s0, s1) = self.seeds.split_at(k);
        let (o0, o1) = self.observations.split_at_mut(k * OBSERVATION_SIZE);
        let (r0, r1) = self.rewards.split_at_mut(k);
        let (t0, t1) = self.terminated.split_at_mut(k);
        let (u0, u1) = self.truncated.split_at_mut(k);
        let (z0, z1) = self.reset.split_at_mut(k);
        let (f0, f1) = self.final_observations.split_at_mut(k * OBSERVATION_SIZE);
        let (c0, c1) = self.codes.split_at_mut(k * 2);
        let (i0, i1) = self.info.split_at_mut(k * INFO_SIZE);
        let (w0, w1) = self.reset_wind.split_at_mut(k * WIND_FIGURES.len());
        (
            StepBuffers {
                actions: a0,
                seeds: s0,
                observations: o0,
                rewards: r0,
                terminated: t0,
                truncated: u0,
                reset: z0,
                final_observations: f0,
                codes: c0,
                info: i0,
                reset_wind: w0,
            },
            StepBuffers {
                actions: a1,
                seeds: s1,
                observations: o1,
                rewards: r1,
                terminated: t1,
                truncated: u1,
                reset: z1,
                final_observations: f1,
                codes: c1,
                info: i1,
                reset_wind: w1,
            },
        )
    }
}

/// One env's bookkeeping besides its task.
#[derive(Debug, Clone, Copy, Default)]
struct Lane {
    steps: u64,
    /// Ended (terminated or truncated) and not yet reset.
    done: bool,
}

/// N landings with shared settings.
#[derive(Debug, Clone)]
pub struct Batch {
    tasks: Vec<LandingTask>,
    lanes: Vec<Lane>,
    max_steps: Option<u64>,
    autoreset: AutoReset,
    threads: usize,
    helpers: Helpers,
}

impl Batch {
    /// `n` ≥ 1 landings of `config`; `max_steps` (≥ 1) truncates; `threads` = 0 picks the
    /// machine's parallelism (still only used when each thread gets
    /// [`MIN_ENVS_PER_THREAD`] envs).
    pub fn new(
        config: TaskConfig,
        n: usize,
        max_steps: Option<u64>,
        autoreset: AutoReset,
        threads: usize,
    ) -> Result<Batch> {
        if n == 0 {
            return Err(Error::invalid("num_envs", "must be at least 1"));
        }
        if max_steps == Some(0) {
            return Err(Error::invalid("max_episode_steps", "must be at least 1 (or None)"));
        }
        let task = LandingTask::new(config)?;
        let threads = if threads == 0 {
            std::thread::available_parallelism().map_or(1, |p| p.get())
        } else {
            threads
        };
        Ok(Batch {
            tasks: vec![task; n],
            lanes: vec![Lane::default(); n],
            max_steps,
            autoreset,
            threads,
            helpers: Helpers::default(),
        })
    }

    /// Number of envs.
    pub fn len(&self) -> usize {
        self.tasks.len()
    }
    /// Always false (a batch has at least one env).
    pub fn is_empty(&self) -> bool {
        self.tasks.is_empty()
    }
    /// The tasks.
    pub fn tasks(&self) -> &[LandingTask] {
        &self.tasks
    }
    /// The autoreset mode.
    pub fn autoreset(&self) -> AutoReset {
        self.autoreset
    }
    /// Steps taken in each env's current episode.
    pub fn episode_steps(&self) -> impl Iterator<Item = u64> + '_ {
        self.lanes.iter().map(|l| l.steps)
    }

    /// Threads a step of this batch uses.
    pub fn threads_used(&self) -> usize {
        (self.len() / MIN_ENVS_PER_THREAD).clamp(1, self.threads.max(1))
    }

    /// Resets the envs selected by `mask` (all when None) from `seeds[i]`, writing their
    /// observations and winds.
    pub fn reset(
        &mut self,
        seeds: &[u64],
        mask: Option<&[bool]>,
        observations: &mut [f32],
        wind: &mut [f64],
    ) -> Result<()> {
        let n = self.len();
        let w = WIND_FIGURES.len();
        if seeds.len() != n || observations.len() != n * OBSERVATION_SIZE || wind.len() != n * w {
            return Err(Error::invalid(
                "observations",
                format!("reset buffers must hold {n} envs"),
            ));
        }
        if mask.is_some_and(|m| m.len() != n) {
            return Err(Error::invalid("reset_mask", format!("expected {n} flags")));
        }
        for i in 0..n {
            if mask.is_none_or(|m| m[i]) {
                self.tasks[i].reset(
                    seeds[i],
                    &mut observations[i * OBSERVATION_SIZE..(i + 1) * OBSERVATION_SIZE],
                )?;
                wind[i * w..(i + 1) * w].copy_from_slice(&self.tasks[i].wind_figures());
                self.lanes[i] = Lane::default();
            }
        }
        Ok(())
    }

    /// One step of every env (see the module docs); actions are checked first, so a bad
    /// one leaves every env untouched.
    pub fn step(&mut self, buffers: StepBuffers<'_>) -> Result<()> {
        let n = self.len();
        buffers.check(n)?;
        for (i, (task, lane)) in self.tasks.iter().zip(&self.lanes).enumerate() {
            let resets_now = lane.done && self.autoreset == AutoReset::NextStep;
            if resets_now {
                continue;
            }
            if !task.is_ready() {
                return Err(Error::ResetNeeded(format!("env {i}: call reset() before step()")));
            }
            if lane.done {
                return Err(Error::ResetNeeded(format!(
                    "env {i} has ended: reset it (autoreset is disabled)"
                )));
            }
            let a = &buffers.actions[i * ACTION_SIZE..(i + 1) * ACTION_SIZE];
            check_action(a).map_err(|e| match e {
                Error::InvalidInput { field, reason } => {
                    Error::invalid(format!("actions[{i}].{}", field.trim_start_matches("action.")), reason)
                }
                other => other,
            })?;
        }
        let (max_steps, autoreset) = (self.max_steps, self.autoreset);
        let threads = self.threads_used();
        if threads <= 1 {
            let (tasks, lanes) = (&mut self.tasks, &mut self.lanes);
            return guarded(|| step_chunk(tasks, lanes, buffers, max_steps, autoreset));
        }
        let pending = Mutex::new(Pending {
            tasks: &mut self.tasks,
            lanes: &mut self.lanes,
            buffers,
            failure: None,
        });
        self.helpers
            .run(threads - 1, &|| step_blocks(&pending, max_steps, autoreset));
        match pending.into_inner().unwrap_or_else(PoisonError::into_inner).failure {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// Envs a thread claims at a time: small enough that the threads finish together (a block
/// is ~25 µs of work), large enough that the lock is rarely contended.
const BLOCK: usize = 8;

/// The envs not yet claimed in a threaded step, and the first error met.
struct Pending<'a> {
    tasks: &'a mut [LandingTask],
    lanes: &'a mut [Lane],
    buffers: StepBuffers<'a>,
    failure: Option<Error>,
}

/// One thread's share of a step: claims [`BLOCK`] envs at a time until none are left (or an
/// error was met). Claiming rather than a fixed split keeps both cores busy when one of
/// them is also running something else (a fixed split waits for the slower half).
fn step_blocks(pending: &Mutex<Pending<'_>>, max_steps: Option<u64>, autoreset: AutoReset) {
    let lock = || pending.lock().unwrap_or_else(PoisonError::into_inner);
    loop {
        let (tasks, lanes, buffers) = {
            let mut p = lock();
            if p.tasks.is_empty() || p.failure.is_some() {
                return;
            }
            let k = BLOCK.min(p.tasks.len());
            let (tasks, rest) = std::mem::take(&mut p.tasks).split_at_mut(k);
            p.tasks = rest;
            let (lanes, rest) = std::mem::take(&mut p.lanes).split_at_mut(k);
            p.lanes = rest;
            let (buffers, rest) = std::mem::take(&mut p.buffers).split_at(k);
            p.buffers = rest;
            (tasks, lanes, buffers)
        };
        if let Err(e) = guarded(|| step_chunk(tasks, lanes, buffers, max_steps, autoreset)) {
            lock().failure.get_or_insert(e);
        }
    }
}

/// `step`, with a panic (a bug) turned into an error: it must not unwind into Python, nor
/// end a helper thread.
fn guarded(step: impl FnOnce() -> Result<()>) -> Result<()> {
    std::panic::catch_unwind(AssertUnwindSafe(step))
        .unwrap_or_else(|_| Err(Error::Numerical("an env step panicked (a bug)".into())))
}

/// Steps a contiguous chunk of envs with its slices of the buffers.
fn step_chunk(
    tasks: &mut [LandingTask],
    lanes: &mut [Lane],
    b: StepBuffers<'_>,
    max_steps: Option<u64>,
    autoreset: AutoReset,
) -> Result<()> {
    const D: usize = OBSERVATION_SIZE;
    const W: usize = WIND_FIGURES.len();
    for (i, lane) in lanes.iter_mut().enumerate() {
        // A task is stepped from memory once per call: with thousands of them (4.5 kB
        // each, more with sensors) they do not stay in the caches between calls. Fetched
        // while its predecessor steps (~2 µs), the next one is there when its turn comes.
        if let Some(next) = tasks.get(i + 1) {
            next.prefetch();
        }
        let task = &mut tasks[i];
        let obs = &mut b.observations[i * D..(i + 1) * D];
        b.reset[i] = false;
        if lane.done && autoreset == AutoReset::NextStep {
            task.reset(b.seeds[i], obs)?;
            b.reset_wind[i * W..(i + 1) * W].copy_from_slice(&task.wind_figures());
            *lane = Lane::default();
            b.rewards[i] = 0.0;
            b.terminated[i] = false;
            b.truncated[i] = false;
            b.reset[i] = true;
            continue;
        }
        let a = &b.actions[i * ACTION_SIZE..(i + 1) * ACTION_SIZE];
        let step = task.step(&[a[0], a[1], a[2]], obs)?;
        lane.steps += 1;
        let truncated = max_steps.is_some_and(|m| lane.steps >= m);
        b.rewards[i] = step.reward;
        b.terminated[i] = step.terminated;
        b.truncated[i] = truncated;
        if !(step.terminated || truncated) {
            continue;
        }
        lane.done = true;
        let info = &mut b.info[i * INFO_SIZE..(i + 1) * INFO_SIZE];
        match (task.end(), task.end_figures()) {
            (Some(end), Some(figures)) => {
                b.codes[2 * i] = end.outcome.code();
                b.codes[2 * i + 1] = end.reason.code();
                info[..END_FIGURES.len()].copy_from_slice(&figures);
            }
            _ => {
                // Truncated in the air: the figures of the final instant.
                b.codes[2 * i] = TRUNCATED_CODE;
                b.codes[2 * i + 1] = TRUNCATED_CODE;
                let figures = crate::guidance::touchdown::Touchdown::from_flight(task.flight()).values();
                info[..END_FIGURES.len()].copy_from_slice(&figures);
            }
        }
        info[END_FIGURES.len()..].copy_from_slice(&task.wind_figures());
        if autoreset == AutoReset::SameStep {
            b.final_observations[i * D..(i + 1) * D].copy_from_slice(obs);
            task.reset(b.seeds[i], obs)?;
            b.reset_wind[i * W..(i + 1) * W].copy_from_slice(&task.wind_figures());
            *lane = Lane::default();
            b.reset[i] = true;
        }
    }
    Ok(())
}

/// Helper threads that live as long as their batch and join each threaded step.
///
/// Why not spawn threads per step ([`std::thread::scope`]): a spawn and join costs ~20 µs
/// on an idle core, but took 200–500 µs on the shared 2-core machine under load, because
/// the join waits for the new thread to be scheduled even when the caller has done all the
/// work. Here the
/// caller starts on the step at once, a helper joins whenever it wakes, and the caller
/// waits only for helpers already inside the step (each finishes its block of envs), never
/// for one that has not woken yet. Idle helpers sleep on a condition variable.
///
/// A clone of a batch starts its own helpers when it first needs them.
#[derive(Default)]
struct Helpers {
    pool: Option<Pool>,
}

/// The helpers' shared state; the threads are detached (they end at shutdown by
/// themselves, so dropping a batch never blocks, nor joins threads that a `fork` left
/// behind).
struct Pool {
    shared: Arc<Shared>,
    threads: usize,
}

struct Shared {
    state: Mutex<State>,
    /// Signalled when a job is posted or on shutdown.
    posted: Condvar,
    /// Signalled when a helper leaves a job.
    left: Condvar,
}

#[derive(Default)]
struct State {
    /// The job helpers may join; None once the caller has finished it.
    job: Option<Job>,
    /// Counts posted jobs, so that a helper joins each job at most once.
    generation: u64,
    /// Helpers inside the job.
    inside: usize,
    shutdown: bool,
}

/// A borrowed job with its lifetime erased. Sound because [`Helpers::run`] withdraws it
/// and waits until `inside == 0` before the borrow ends (on unwinding too), and helpers
/// only call it while counted in `inside`.
#[derive(Clone, Copy)]
struct Job(*const (dyn Fn() + Sync + 'static));

// SAFETY: the pointee is `Sync`, and is only reached while the caller keeps it alive (see
// `Job`).
unsafe impl Send for Job {}

impl Shared {
    fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

impl Helpers {
    /// Runs `job` on this thread while the helpers (`count` of them, started on first use)
    /// may join it; returns once every helper that joined has left it. `job` shares its
    /// work out itself.
    fn run(&mut self, count: usize, job: &(dyn Fn() + Sync)) {
        let pool = self.pool.get_or_insert_with(|| Pool::start(count));
        // SAFETY: only the lifetime changes; `Withdraw` below ends every use of the
        // pointer before `job`'s borrow ends (see `Job`).
        let erased = Job(unsafe {
            std::mem::transmute::<*const (dyn Fn() + Sync + '_), *const (dyn Fn() + Sync + 'static)>(job)
        });
        {
            let mut state = pool.shared.lock();
            state.job = Some(erased);
            state.generation += 1;
        }
        pool.shared.posted.notify_all();
        let _withdraw = Withdraw(&pool.shared);
        job();
    }
}

/// Withdraws the posted job and waits for the helpers inside it; a guard, so that it also
/// happens if the job unwinds on this thread.
struct Withdraw<'a>(&'a Shared);

impl Drop for Withdraw<'_> {
    fn drop(&mut self) {
        let mut state = self.0.lock();
        state.job = None;
        while state.inside > 0 {
            state = self.0.left.wait(state).unwrap_or_else(PoisonError::into_inner);
        }
    }
}

impl Pool {
    fn start(count: usize) -> Pool {
        let shared = Arc::new(Shared {
            state: Mutex::new(State::default()),
            posted: Condvar::new(),
            left: Condvar::new(),
        });
        // A helper that cannot be started is simply missing: the caller does its share.
        let threads = (0..count)
            .filter(|k| {
                let shared = Arc::clone(&shared);
                std::thread::Builder::new()
                    .name(format!("zagi-batch-{k}"))
                    .spawn(move || helper(&shared))
                    .is_ok()
            })
            .count();
        Pool { shared, threads }
    }
}

/// A helper's life: wait for a job it has not joined yet, join it, leave it, repeat.
fn helper(shared: &Shared) {
    let mut joined = 0;
    loop {
        let job = {
            let mut state = shared.lock();
            loop {
                if state.shutdown {
                    return;
                }
                if state.generation != joined {
                    joined = state.generation;
                    if let Some(job) = state.job {
                        state.inside += 1;
                        break job;
                    }
                }
                state = shared.posted.wait(state).unwrap_or_else(PoisonError::into_inner);
            }
        };
        let _leave = Leave(shared);
        // SAFETY: counted in `inside` until `_leave` drops, so the caller keeps the job
        // alive (see `Job`).
        unsafe { (*job.0)() };
    }
}

/// Leaves the job a helper is inside; a guard, so that a panicking job (a bug: the batch's
/// job catches its own) cannot leave the caller waiting for ever.
struct Leave<'a>(&'a Shared);

impl Drop for Leave<'_> {
    fn drop(&mut self) {
        self.0.lock().inside -= 1;
        self.0.left.notify_all();
    }
}

impl Drop for Pool {
    fn drop(&mut self) {
        self.shared.lock().shutdown = true;
        self.shared.posted.notify_all();
    }
}

impl Clone for Helpers {
    fn clone(&self) -> Helpers {
        Helpers::default()
    }
}

impl std::fmt::Debug for Helpers {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let threads = self.pool.as_ref().map_or(0, |p| p.threads);
        f.debug_struct("Helpers").field("threads", &threads).finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::observation::OBSERVATION_SIZE as D;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Owned buffers for `n` envs.
    struct Owned {
        actions: Vec<f64>,
        seeds: Vec<u64>,
        obs: Vec<f32>,
        rewards: Vec<f64>,
        terminated: Vec<bool>,
        truncated: Vec<bool>,
        reset: Vec<bool>,
        final_obs: Vec<f32>,
        codes: Vec<u8>,
        info: Vec<f64>,
        reset_wind: Vec<f64>,
    }

    impl Owned {
        fn new(n: usize) -> Owned {
            Owned {
                actions: vec![0.0; n * ACTION_SIZE],
                seeds: vec![0; n],
                obs: vec![0.0; n * D],
                rewards: vec![0.0; n],
                terminated: vec![false; n],
                truncated: vec![false; n],
                reset: vec![false; n],
                final_obs: vec![0.0; n * D],
                codes: vec![0; 2 * n],
                info: vec![0.0; n * INFO_SIZE],
                reset_wind: vec![0.0; n * WIND_FIGURES.len()],
            }
        }
        fn buffers(&mut self) -> StepBuffers<'_> {
            StepBuffers {
                actions: &self.actions,
                seeds: &self.seeds,
                observations: &mut self.obs,
                rewards: &mut self.rewards,
                terminated: &mut self.terminated,
                truncated: &mut self.truncated,
                reset: &mut self.reset,
                final_observations: &mut self.final_obs,
                codes: &mut self.codes,
                info: &mut self.info,
                reset_wind: &mut self.reset_wind,
            }
        }
    }

    fn action(rng: &mut ChaCha8Rng) -> [f64; 3] {
        [
            rng.random_range(-0.4..0.0),
            rng.random_range(-0.2..0.2),
            rng.random_range(-1.0..1.0),
        ]
    }

    /// Runs `n` envs for `steps` steps with per-env action streams; returns a bitwise trace
    /// per env of (obs, reward, terminated) and the episode boundaries.
    fn batch_trace(n: usize, steps: usize, threads: usize) -> Vec<Vec<u64>> {
        let mut batch = Batch::new(TaskConfig::default(), n, Some(400), AutoReset::NextStep, threads).unwrap();
        let mut b = Owned::new(n);
        b.seeds = (0..n as u64).map(|i| 1000 + i).collect();
        let mut wind = vec![0.0; n * WIND_FIGURES.len()];
        batch.reset(&b.seeds.clone(), None, &mut b.obs, &mut wind).unwrap();
        let mut rngs: Vec<ChaCha8Rng> = (0..n as u64).map(ChaCha8Rng::seed_from_u64).collect();
        let mut traces: Vec<Vec<u64>> = (0..n)
            .map(|i| b.obs[i * D..(i + 1) * D].iter().map(|v| v.to_bits() as u64).collect())
            .collect();
        for _ in 0..steps {
            for (i, rng) in rngs.iter_mut().enumerate() {
                b.actions[i * 3..(i + 1) * 3].copy_from_slice(&action(rng));
                b.seeds[i] = 5000 + i as u64;
            }
            batch.step(b.buffers()).unwrap();
            for (i, trace) in traces.iter_mut().enumerate() {
                trace.extend(b.obs[i * D..(i + 1) * D].iter().map(|v| v.to_bits() as u64));
                trace.extend([
                    b.rewards[i].to_bits(),
                    b.terminated[i] as u64,
                    b.truncated[i] as u64,
                    b.reset[i] as u64,
                ]);
            }
        }
        traces
    }

    #[test]
    fn batch_equals_single_tasks_and_threads_do_not_matter() {
        let n = 3;
        let steps = 700;
        let traces = batch_trace(n, steps, 1);
        for (i, trace) in traces.iter().enumerate() {
            // The same env stepped alone, with next-step autoreset done by hand.
            let mut task = LandingTask::new(TaskConfig::default()).unwrap();
            let mut obs = [0f32; D];
            task.reset(1000 + i as u64, &mut obs).unwrap();
            let mut rng = ChaCha8Rng::seed_from_u64(i as u64);
            let mut single: Vec<u64> = obs.iter().map(|v| v.to_bits() as u64).collect();
            let (mut done, mut k) = (false, 0u64);
            for _ in 0..steps {
                let a = action(&mut rng);
                if done {
                    task.reset(5000 + i as u64, &mut obs).unwrap();
                    single.extend(obs.iter().map(|v| v.to_bits() as u64));
                    single.extend([0f64.to_bits(), 0, 0, 1]);
                    done = false;
                    k = 0;
                    continue;
                }
                let r = task.step(&a, &mut obs).unwrap();
                k += 1;
                let truncated = k >= 400;
                single.extend(obs.iter().map(|v| v.to_bits() as u64));
                single.extend([r.reward.to_bits(), r.terminated as u64, truncated as u64, 0]);
                done = r.terminated || truncated;
            }
            assert_eq!(trace, &single, "env {i}");
        }
        // Threads (the caller and helpers claiming blocks of envs) give the same results.
        let n = 2 * MIN_ENVS_PER_THREAD + 5;
        assert_eq!(batch_trace(n, 60, 1), batch_trace(n, 60, 3));
    }

    /// With domain randomization each env draws its own plant from its seed: the batch's
    /// envs fly what single tasks reset with the same seeds fly, plants included.
    #[test]
    fn randomized_envs_fly_their_own_plants_as_single_tasks_do() {
        let config = TaskConfig {
            randomize: Some(crate::task::randomize::Randomization::default()),
            ..TaskConfig::default()
        };
        let n = 3;
        let mut batch = Batch::new(config.clone(), n, Some(40), AutoReset::NextStep, 1).unwrap();
        let mut b = Owned::new(n);
        let mut wind = vec![0.0; n * WIND_FIGURES.len()];
        batch.reset(&[1, 2, 3], None, &mut b.obs, &mut wind).unwrap();
        let mut singles: Vec<LandingTask> = (0..n).map(|_| LandingTask::new(config.clone()).unwrap()).collect();
        let mut obs = [0f32; D];
        for (i, t) in singles.iter_mut().enumerate() {
            t.reset(1 + i as u64, &mut obs).unwrap();
            assert_eq!(&b.obs[i * D..(i + 1) * D], &obs);
            assert_eq!(batch.tasks()[i].plant_variation(), t.plant_variation());
        }
        assert_ne!(batch.tasks()[0].plant_variation(), batch.tasks()[1].plant_variation());
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..41 {
            for i in 0..n {
                b.actions[i * 3..(i + 1) * 3].copy_from_slice(&action(&mut rng));
                b.seeds[i] = 100 + i as u64;
            }
            batch.step(b.buffers()).unwrap();
            for (i, t) in singles.iter_mut().enumerate() {
                if b.reset[i] {
                    t.reset(100 + i as u64, &mut obs).unwrap();
                } else {
                    let a = &b.actions[i * 3..(i + 1) * 3];
                    t.step(&[a[0], a[1], a[2]], &mut obs).unwrap();
                }
                assert_eq!(&b.obs[i * D..(i + 1) * D], &obs, "env {i}");
                assert_eq!(batch.tasks()[i].plant_variation(), t.plant_variation());
            }
        }
        // The truncation at step 40 reset every env on step 41, each with a new plant.
        assert!(b.reset.iter().all(|r| *r));
    }

    #[test]
    fn a_clone_steps_alike_on_its_own_helpers() {
        let n = 2 * MIN_ENVS_PER_THREAD;
        let mut batch = Batch::new(TaskConfig::default(), n, Some(50), AutoReset::NextStep, 2).unwrap();
        assert_eq!(batch.threads_used(), 2);
        let (mut a, mut b) = (Owned::new(n), Owned::new(n));
        let mut wind = vec![0.0; n * WIND_FIGURES.len()];
        batch.reset(&a.seeds.clone(), None, &mut a.obs, &mut wind).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let step = |batch: &mut Batch, o: &mut Owned, actions: &[f64]| {
            o.actions.copy_from_slice(actions);
            batch.step(o.buffers()).unwrap();
        };
        let actions: Vec<Vec<f64>> = (0..80)
            .map(|_| (0..n).flat_map(|_| action(&mut rng)).collect())
            .collect();
        for act in &actions[..10] {
            step(&mut batch, &mut a, act);
        }
        let mut clone = batch.clone();
        for act in &actions[10..] {
            step(&mut batch, &mut a, act);
            step(&mut clone, &mut b, act);
            assert_eq!(a.obs, b.obs);
            assert_eq!((&a.rewards, &a.reset), (&b.rewards, &b.reset));
        }
    }

    #[test]
    fn same_step_autoreset_keeps_the_final_observation() {
        let n = 2;
        let mut batch = Batch::new(TaskConfig::default(), n, Some(5), AutoReset::SameStep, 1).unwrap();
        let mut b = Owned::new(n);
        let mut wind = vec![0.0; n * WIND_FIGURES.len()];
        batch.reset(&[1, 2], None, &mut b.obs, &mut wind).unwrap();
        for k in 1..=5 {
            b.seeds = vec![10 + k, 20 + k];
            batch.step(b.buffers()).unwrap();
        }
        // Both truncated at step 5 and reset at once from the seeds of that step.
        assert!(b.truncated.iter().all(|t| *t) && b.reset.iter().all(|r| *r));
        assert_eq!(&b.codes[..2], &[TRUNCATED_CODE, TRUNCATED_CODE]);
        let mut task = LandingTask::new(TaskConfig::default()).unwrap();
        let mut obs = [0f32; D];
        task.reset(15, &mut obs).unwrap();
        assert_eq!(&b.obs[..D], &obs);
        assert_ne!(&b.final_obs[..D], &obs);
        assert_eq!(&b.reset_wind[..WIND_FIGURES.len()], &task.wind_figures());
        assert!(batch.episode_steps().all(|s| s == 0));
    }

    #[test]
    fn bad_input_leaves_the_batch_untouched() {
        let n = 2;
        let mut batch = Batch::new(TaskConfig::default(), n, None, AutoReset::Disabled, 1).unwrap();
        let mut b = Owned::new(n);
        assert!(matches!(batch.step(b.buffers()), Err(Error::ResetNeeded(_))));
        let mut wind = vec![0.0; n * WIND_FIGURES.len()];
        batch.reset(&[1, 2], None, &mut b.obs, &mut wind).unwrap();
        let before = batch.tasks()[0].flight().to_values();
        b.actions[4] = f64::NAN;
        let e = batch.step(b.buffers()).unwrap_err();
        assert!(e.to_string().contains("actions[1].delta_a"), "{e}");
        assert_eq!(batch.tasks()[0].flight().to_values(), before);
        let mut short = Owned::new(n);
        short.rewards.pop();
        assert!(batch.step(short.buffers()).unwrap_err().to_string().contains("rewards"));
        assert!(Batch::new(TaskConfig::default(), 0, None, AutoReset::NextStep, 1).is_err());
        assert!(Batch::new(TaskConfig::default(), 1, Some(0), AutoReset::NextStep, 1).is_err());
        assert!("sometimes".parse::<AutoReset>().is_err());
        // Masked reset: only env 1 restarts.
        b.actions[4] = 0.0;
        batch.step(b.buffers()).unwrap();
        batch
            .reset(&[7, 8], Some(&[false, true]), &mut b.obs, &mut wind)
            .unwrap();
        let steps: Vec<u64> = batch.episode_steps().collect();
        assert_eq!(steps, vec![1, 0]);
    }
}
