"""Steps per second of ZagiLanding-v0 beside Gymnasium's Pendulum-v1 and beside the physics it
integrates (figures, not assertions).

Run: .venv/bin/python benchmarks/env_throughput.py            # the tables
     .venv/bin/python benchmarks/env_throughput.py --soak     # 10 M steps (vector env), memory

**Actions.** By default each action is the approach trim's (``trim_action``) plus uniform
noise of ±0.02 of the action range, drawn before the timed loop: a flown approach, the
servos in their linear range, episodes of about 800 steps. ``--action-scale 1`` draws them
over the whole action space instead (the servos on their rate limits, crashes within a
second or so). Ended episodes are reset, so resets are part of every figure.

**The reference.** ``zagi._core.reference_step_seconds`` times the physics an env step
integrates: one step of the 6-DoF simulator with Dryden turbulence, RK4 at 100 Hz
(``rust/dynamics/reference_step.rs``, ``cargo bench``'s ``six_dof_step_with_dryden``). An
env step at 50 Hz integrates two of them (plus servos, rotational gusts and the task), so
``x 2 ref`` is a row's cost per env step per core over two reference steps.

**Rounds.** The machine is shared, and its load changes within seconds: so the rows take
turns, in ``--rounds`` short slices each, and each round also times the reference. A row's
multiple of Pendulum-v1 (or of the reference) is the median over the rounds of its rate
over Pendulum-v1's (of its cost over the reference's) in the same round.

Per row: env steps per second, its multiple of Pendulum-v1, the threads that step it (one for
a single env; the native batch's stepping threads), the cost of one env step per core,
threads x 1e6 / (steps per second) in microseconds, and that cost over two reference steps.
The last lines give the figures that summarize the tables: the realistic plant's cost over
the reference at N = 256 on one thread, two threads over one at N = 256, one env through
gym.make over Pendulum-v1, and the spread of the cost per env step from N = 64 to 4096.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

import zagi  # noqa: F401  (registers ZagiLanding-v0)
import zagi.vector
from zagi import _core

# The random actions' amplitude around their centre (``--action-scale``) and whether the
# centre is the approach trim (``--around-zero`` puts it at the middle of the action space).
ACTION_SCALE = 0.02
AROUND_TRIM = True

# The reference steps timed in each round.
REFERENCE_STEPS = 20_000

# A row's slice: runs that many env steps (continuing where the last slice stopped) and
# returns the env steps it ran.
Slice = Callable[[int], int]


def _actions(trim: Any, shape: tuple[int, ...], seed: int = 0) -> np.ndarray:
    centre = np.asarray(trim, dtype=np.float64) if AROUND_TRIM else np.zeros(3)
    noise = np.random.default_rng(seed).uniform(-1, 1, shape)
    return np.clip(centre + ACTION_SCALE * noise, -1, 1).astype(np.float32)


def single_env(env_id: str, **kwargs: Any) -> Slice:
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    if env_id.startswith("Pendulum"):
        env.action_space.seed(0)
        actions = [env.action_space.sample() for _ in range(1024)]
    else:
        actions = list(_actions(env.unwrapped.trim_action, (1024, 3)))
    count = 0

    def run(steps: int) -> int:
        nonlocal count
        for _ in range(steps):
            _, _, terminated, truncated, _ = env.step(actions[count & 1023])
            count += 1
            if terminated or truncated:
                env.reset()
        return steps

    return run


def batched(venv: Any, num_envs: int, trim: Any) -> Slice:
    """Steps a vector env (Gymnasium's or SB3's ``step``), at least one call per slice."""
    actions = _actions(trim, (16, num_envs, 3))
    count = 0

    def run(env_steps: int) -> int:
        nonlocal count
        calls = max(env_steps // num_envs, 1)
        for _ in range(calls):
            venv.step(actions[count & 15])
            count += 1
        return calls * num_envs

    return run


def vector_env(num_envs: int, **kwargs: Any) -> tuple[Slice, int]:
    """A slice of the native vector env, and the threads it steps on."""
    venv = gym.make_vec("ZagiLanding-v0", num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)
    venv.reset(seed=0)
    native = venv.unwrapped
    assert isinstance(native, zagi.vector.ZagiLandingVectorEnv)
    return batched(venv, num_envs, native.get_attr("trim_action")[0]), native.threads


def sb3_env(num_envs: int) -> tuple[Slice | None, int | None]:
    """A slice of the SB3 adapter (None without stable-baselines3), and its stepping threads."""
    try:
        venv = zagi.vector.sb3_vec_env(num_envs)
    except ImportError:
        return None, None
    venv.seed(0)
    venv.reset()
    trim = gym.make("ZagiLanding-v0").unwrapped.trim_action
    return batched(venv, num_envs, trim), _threads(venv)


def _threads(venv: Any) -> int | None:
    threads = getattr(venv, "threads", None)
    if threads is None:  # the adapter keeps its native batch privately
        threads = getattr(getattr(getattr(venv, "_batch", None), "core", None), "threads", None)
    return None if threads is None else int(threads)


def rss_mib() -> float:
    """Current resident set size, MiB (Linux /proc; elsewhere the peak from getrusage)."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    except OSError:
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


# A row: its name, its slice, the env steps it runs in all, the threads that step it (None:
# unknown) and a note.
Row = tuple[str, Slice | None, int, int | None, str]

#: The plants of the batch grid (``docs/plant.md``) and the airframes (``docs/airframes.md``).
PLANTS = ("ideal", "realistic")
#: The batch sizes and thread counts of the grid.
SIZES = (1, 64, 256, 1024, 4096)
THREADS = (1, 2)


def grid_name(plant: str, airframe: str, n: int, threads: int) -> str:
    return f"native {plant} {airframe}, N = {n} ({threads} thr.)"


def _rows(steps: int) -> list[Row]:
    rows: list[Row] = [
        ("Pendulum-v1, gym.make", single_env("Pendulum-v1"), steps, 1, ""),
        ("ZagiLanding-v0, gym.make (one env)", single_env("ZagiLanding-v0"), steps, 1, "realistic zagi"),
    ]
    for plant in PLANTS:
        for airframe in zagi.AIRFRAMES:
            if (plant, airframe) != ("realistic", "zagi"):
                rows.append((f"ZagiLanding-v0, gym.make, {plant} {airframe}",
                             single_env("ZagiLanding-v0", plant=plant, airframe=airframe), steps, 1, ""))
    for plant in PLANTS:
        for airframe in zagi.AIRFRAMES:
            for n in SIZES:
                for threads in THREADS:
                    vec, used = vector_env(n, threads=threads, plant=plant, airframe=airframe)
                    note = "" if used == threads else f"{threads} asked, {used} used"
                    rows.append((grid_name(plant, airframe, n, threads), vec, 4 * steps, used, note))
    for n in (16, 256):
        sb3, sb3_threads = sb3_env(n)
        note = "" if sb3 else "stable-baselines3 not installed"
        rows.append((f"SB3 VecEnv adapter, N = {n}", sb3, 4 * steps, sb3_threads, note))
    return rows


def _measure(rows: list[Row], rounds: int) -> tuple[list[list[float]], list[float]]:
    """Each row's rate (env steps/s) in each round, and each round's reference step (µs);
    the rows take turns within a round."""
    for _, run, total, _, _ in rows:
        if run is not None:
            run(max(total // 100, 1))  # warm-up: first calls, helper threads started
    rates: list[list[float]] = [[] for _ in rows]
    reference: list[float] = []
    for _ in range(rounds):
        reference.append(_core.reference_step_seconds(REFERENCE_STEPS) / REFERENCE_STEPS * 1e6)
        for k, (_, run, total, _, _) in enumerate(rows):
            if run is not None:
                start = time.perf_counter()
                done = run(max(total // rounds, 1))
                rates[k].append(done / (time.perf_counter() - start))
    return rates, reference


def throughput(steps: int, rounds: int) -> None:
    """The tables: ``steps`` env steps per single-env row (4x for the batched rows) over
    ``rounds`` rounds."""
    rows = _rows(steps)
    rates, reference = _measure(rows, rounds)
    pendulum = rates[0]
    header = (f"{'':48s} {'steps/s':>12s} {'x Pendulum-v1':>14s} {'(range)':>13s} {'threads':>8s} "
              f"{'µs/step/core':>13s} {'x 2 ref':>8s}")
    print(header)
    costs: dict[str, list[float]] = {}
    for (name, run, _, threads, note), row in zip(rows, rates):
        if run is None:
            print(f"{name:48s} {'-':>12s} {'-':>14s} {'':13s} {'-':>8s} {'-':>13s} {'-':>8s}  {note}")
            continue
        ratios = [r / p for r, p in zip(row, pendulum)]
        spread = f"{min(ratios):.1f}-{max(ratios):.1f}"
        rate = statistics.median(row)
        if threads is None:
            cost = over_reference = shown = "-"
        else:
            costs[name] = [threads * 1e6 / r for r in row]
            cost, shown = f"{threads * 1e6 / rate:.2f}", str(threads)
            over_reference = f"{statistics.median(c / (2 * f) for c, f in zip(costs[name], reference)):.2f}"
        print(f"{name:48s} {rate:12,.0f} {statistics.median(ratios):14.1f} {spread:>13s} {shown:>8s} "
              f"{cost:>13s} {over_reference:>8s}  {note}")
    print(f"reference step (6-DoF + Dryden, RK4 at 100 Hz): {statistics.median(reference):.3f} µs "
          f"(range {min(reference):.3f}-{max(reference):.3f})")
    print(f"(median of {rounds} rounds; cores: {os.cpu_count()}, load average {os.getloadavg()[0]:.2f}; actions "
          + (f"trim ± {ACTION_SCALE}" if AROUND_TRIM else f"uniform ± {ACTION_SCALE}") + ")")
    _summary(rows, rates, costs)


def _summary(rows: list[Row], rates: list[list[float]], costs: dict[str, list[float]]) -> None:
    """The summary figures, each a median over the rounds of a ratio within a round."""
    names = [r[0] for r in rows]
    rate = {name: rates[names.index(name)] for name in names}

    def median_ratio(a: list[float], b: list[float]) -> float:
        return statistics.median(x / y for x, y in zip(a, b))

    realistic = grid_name("realistic", "zagi", 256, 1)
    two = grid_name("realistic", "zagi", 256, 2)
    print(f"two threads over one, realistic zagi, N = 256: {median_ratio(rate[two], rate[realistic]):.2f}x")
    single = "ZagiLanding-v0, gym.make (one env)"
    print(f"one env through gym.make over Pendulum-v1: {median_ratio(rate[single], rate[names[0]]):.2f}x")
    for plant in PLANTS:
        for airframe in zagi.AIRFRAMES:
            for threads in THREADS:
                series = [statistics.median(costs[grid_name(plant, airframe, n, threads)]) for n in SIZES if n >= 64]
                print(f"cost per env step from N = 64 to 4096, {plant} {airframe}, {threads} thread(s): "
                      f"{min(series):.2f}-{max(series):.2f} µs (max/min {max(series) / min(series):.2f})")
    for airframe in zagi.AIRFRAMES[1:]:
        ratio = median_ratio(costs[grid_name("realistic", airframe, 256, 1)], costs[realistic])
        print(f"cost per env step, realistic {airframe} / realistic zagi, N = 256: {ratio:.2f}")
    ratio = median_ratio(costs[realistic], costs[grid_name("ideal", "zagi", 256, 1)])
    print(f"cost per env step, realistic / ideal plant, zagi, N = 256: {ratio:.2f}")


def soak(total_steps: int, num_envs: int) -> None:
    """Random actions for ``total_steps`` env steps; reports non-finite values and RSS."""
    venv = gym.make_vec("ZagiLanding-v0", num_envs=num_envs, vectorization_mode="vector_entry_point", copy=False)
    obs, _ = venv.reset(seed=0)
    rng = np.random.default_rng(0)
    rss_start = rss_mib()
    calls = total_steps // num_envs
    bad_obs = bad_rewards = episodes = 0
    outcomes: dict[str, int] = {}
    rss_samples: list[float] = []
    start = time.perf_counter()
    for k in range(calls):
        obs, rewards, terminated, truncated, info = venv.step(rng.uniform(-1, 1, (num_envs, 3)))
        if not np.isfinite(obs).all():
            bad_obs += 1
        if not np.isfinite(rewards).all():
            bad_rewards += 1
        if "outcome" in info:
            ended = info["outcome"][info["_outcome"]]
            episodes += len(ended)
            for o in ended:
                outcomes[o] = outcomes.get(o, 0) + 1
        if k % max(calls // 10, 1) == 0:
            rss_samples.append(rss_mib())
    elapsed = time.perf_counter() - start
    rss_end = rss_mib()
    print(f"soak: {calls * num_envs:,} steps in {elapsed:.0f} s ({calls * num_envs / elapsed:,.0f} steps/s), N = {num_envs}")
    print(f"  steps with a non-finite observation: {bad_obs}, with a non-finite reward: {bad_rewards}")
    print(f"  episodes ended: {episodes:,}: " + ", ".join(f"{k} {v:,}" for k, v in sorted(outcomes.items())))
    print(f"  RSS: start {rss_start:.1f} MiB, every tenth: " + ", ".join(f"{r:.1f}" for r in rss_samples)
          + f", end {rss_end:.1f} MiB")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200_000,
                        help="steps per single-env row and round set (vector rows: 4x; shorter slices are mostly the helper threads waking)")
    parser.add_argument("--rounds", type=int, default=5, help="turns the rows take (each runs 1/rounds of its steps)")
    parser.add_argument("--soak", action="store_true", help="run the soak test instead of the tables")
    parser.add_argument("--action-scale", type=float, default=0.02,
                        help="amplitude of the random actions around their centre (default 0.02: a flown approach)")
    parser.add_argument("--around-zero", action="store_true",
                        help="centre the random actions on the middle of the action space, not on the trim")
    parser.add_argument("--soak-steps", type=int, default=10_000_000, help="env steps of the soak")
    parser.add_argument("--soak-envs", type=int, default=256, help="envs of the soak's vector env")
    args = parser.parse_args()
    global ACTION_SCALE, AROUND_TRIM
    ACTION_SCALE, AROUND_TRIM = args.action_scale, not args.around_zero
    if args.soak:
        soak(args.soak_steps, args.soak_envs)
    else:
        throughput(args.steps, args.rounds)


if __name__ == "__main__":
    main()
