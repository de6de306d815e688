"""Steps per second of ZagiLanding-v0 beside Gymnasium's Pendulum-v1 (figures, not assertions).

Run: .venv/bin/python benchmarks/env_throughput.py            # throughput table
     .venv/bin/python benchmarks/env_throughput.py --soak     # 10 M random steps (vector env)

Every row uses uniform random actions (drawn before the timed loop) and resets ended
episodes, so resets are part of the cost; random actions crash within a second or so,
which makes resets far more frequent than in a flown approach. Pendulum-v1 is measured in
the same run, through ``gym.make`` (with its default wrappers, like the single Zagi row),
and every rate is also given as a multiple of Pendulum-v1's. Every figure is measured in
this run; none is compared with a fixed goal.

The indented rows compare the plants (``docs/plant.md``): the ideal one, the realistic one
(servos inside the RK4 step, rotational gusts) and the realistic one with typical sensors,
and the airframes on the realistic plant (``docs/airframes.md``); the last lines give each
plant's cost per env step over the ideal plant's and each airframe's over the Zagi's, as the
median over the rounds of the ratio in each round.

Per row: env steps per second, its multiple of Pendulum-v1, the threads that step it (one
for a single env; the native batch's stepping threads) and the cost of one env step per
core, threads x 1e6 / (steps per second) in microseconds: what a core spends on a step.

The machine is shared, and its load changes within seconds: so the rows take turns, in
``--rounds`` short slices each, and a row's multiple of Pendulum-v1 is the median over the
rounds of its rate over Pendulum-v1's rate in the same round (the range shows the spread).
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

# The random actions' amplitude (``--action-scale``): 1 spans the action space; small values
# keep the surfaces off their rate limits and the episodes long, as a flown approach does.
ACTION_SCALE = 1.0

# A row's slice: runs that many env steps (continuing where the last slice stopped) and
# returns the env steps it ran.
Slice = Callable[[int], int]


def single_env(env_id: str, **kwargs: Any) -> Slice:
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    env.action_space.seed(0)
    actions = [ACTION_SCALE * env.action_space.sample() for _ in range(1024)]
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


def batched(venv: Any, num_envs: int) -> Slice:
    """Steps a vector env (Gymnasium's or SB3's ``step``), at least one call per slice."""
    rng = np.random.default_rng(0)
    actions = (ACTION_SCALE * rng.uniform(-1, 1, (16, num_envs, 3))).astype(np.float32)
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
    return batched(venv, num_envs), native.threads


def sb3_env(num_envs: int) -> tuple[Slice | None, int | None]:
    """A slice of the SB3 adapter (None without stable-baselines3), and its stepping threads
    (None where the adapter does not say)."""
    try:
        venv = zagi.vector.sb3_vec_env(num_envs)
    except ImportError:
        return None, None
    venv.seed(0)
    venv.reset()
    return batched(venv, num_envs), _threads(venv)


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


#: The plants compared (``docs/plant.md``): each gets a single-env and a one-thread batch row.
PLANTS: tuple[tuple[str, dict[str, Any]], ...] = (
    ("ideal", {"plant": "ideal"}),
    ("realistic", {"plant": "realistic"}),
    ("realistic + typical sensors", {"plant": "realistic", "sensors": "typical"}),
)


def _rows(steps: int) -> list[Row]:
    rows: list[Row] = [
        ("Pendulum-v1, gym.make", single_env("Pendulum-v1"), steps, 1, ""),
        ("ZagiLanding-v0, gym.make (one env)", single_env("ZagiLanding-v0"), steps, 1, ""),
    ]
    for plant, kwargs in PLANTS:
        rows.append((f"  {plant}, gym.make (one env)", single_env("ZagiLanding-v0", **kwargs), steps, 1, ""))
        vec, used = vector_env(256, threads=1, **kwargs)
        rows.append((f"  {plant}, native N = 256 (1 thread)", vec, 4 * steps, used, ""))
    # The other airframes on the realistic plant (docs/airframes.md), against its Zagi rows.
    for airframe in zagi.AIRFRAMES[1:]:
        kwargs = {"plant": "realistic", "airframe": airframe}
        rows.append((f"  realistic {airframe}, gym.make (one env)", single_env("ZagiLanding-v0", **kwargs), steps, 1, ""))
        vec, used = vector_env(256, threads=1, **kwargs)
        rows.append((f"  realistic {airframe}, native N = 256 (1 thread)", vec, 4 * steps, used, ""))
    # With threads=1 beside the default: what the other cores add at N = 256.
    for n, threads in ((1, 0), (16, 0), (256, 0), (256, 1), (1024, 0)):
        vec, used = vector_env(n, threads=threads)
        rows.append((f"native vector env, N = {n} ({used} thread{'s' if used > 1 else ''})", vec, 4 * steps, used, ""))
    for n in (16, 256):
        sb3, sb3_threads = sb3_env(n)
        note = "" if sb3 else "stable-baselines3 not installed"
        rows.append((f"SB3 VecEnv adapter, N = {n}", sb3, 4 * steps, sb3_threads, note))
    return rows


def _measure(rows: list[Row], rounds: int) -> list[list[float]]:
    """Each row's rate (env steps/s) in each round; the rows take turns within a round."""
    for _, run, total, _, _ in rows:
        if run is not None:
            run(max(total // 100, 1))  # warm-up: first calls, helper threads started
    rates: list[list[float]] = [[] for _ in rows]
    for _ in range(rounds):
        for k, (_, run, total, _, _) in enumerate(rows):
            if run is not None:
                start = time.perf_counter()
                done = run(max(total // rounds, 1))
                rates[k].append(done / (time.perf_counter() - start))
    return rates


def throughput(steps: int, rounds: int) -> None:
    """The table: ``steps`` env steps per single-env row (4x for the batched rows) over
    ``rounds`` rounds."""
    rows = _rows(steps)
    rates = _measure(rows, rounds)
    pendulum = rates[0]
    print(f"{'':48s} {'steps/s':>12s} {'x Pendulum-v1':>14s} {'(range)':>13s} {'threads':>8s} {'µs/step/core':>13s}")
    for (name, run, _, threads, note), row in zip(rows, rates):
        if run is None:
            print(f"{name:48s} {'-':>12s} {'-':>14s} {'':13s} {'-':>8s} {'-':>13s}  {note}")
            continue
        ratios = [r / p for r, p in zip(row, pendulum)]
        spread = f"{min(ratios):.1f}-{max(ratios):.1f}"
        rate = statistics.median(row)
        cost = "-" if threads is None else f"{threads * 1e6 / rate:.2f}"
        shown = "-" if threads is None else str(threads)
        print(f"{name:48s} {rate:12,.0f} {statistics.median(ratios):14.1f} {spread:>13s} {shown:>8s} {cost:>13s}  {note}")
    print(f"(median of {rounds} rounds; cores: {os.cpu_count()}, load average {os.getloadavg()[0]:.2f})")
    # The cost of each plant per env step against the ideal plant's, round by round.
    names = [r[0] for r in rows]
    for kind in ("gym.make (one env)", "native N = 256 (1 thread)"):
        ideal = rates[names.index(f"  ideal, {kind}")]
        for plant, _ in PLANTS[1:]:
            other = rates[names.index(f"  {plant}, {kind}")]
            ratio = statistics.median(i / o for i, o in zip(ideal, other))
            print(f"cost per env step, {plant} / ideal, {kind}: {ratio:.2f}")
        zagi_rows = rates[names.index(f"  realistic, {kind}")]
        for airframe in zagi.AIRFRAMES[1:]:
            other = rates[names.index(f"  realistic {airframe}, {kind}")]
            ratio = statistics.median(z / o for z, o in zip(zagi_rows, other))
            print(f"cost per env step, realistic {airframe} / realistic zagi, {kind}: {ratio:.2f}")


def soak(total_steps: int, num_envs: int) -> None:
    """Random actions for ``total_steps`` env steps; reports non-finite values and RSS."""
    venv = gym.make_vec("ZagiLanding-v0", num_envs=num_envs, vectorization_mode="vector_entry_point", copy=False)
    obs, _ = venv.reset(seed=0)
    rng = np.random.default_rng(0)
    rss_start = rss_mib()
    calls = total_steps // num_envs
    bad_obs = bad_rewards = episodes = 0
    outcomes: dict[str, int] = {}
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
        if k == calls // 10:
            rss_warm = rss_mib()
    elapsed = time.perf_counter() - start
    rss_end = rss_mib()
    print(f"soak: {calls * num_envs:,} steps in {elapsed:.0f} s ({calls * num_envs / elapsed:,.0f} steps/s), N = {num_envs}")
    print(f"  steps with a non-finite observation: {bad_obs}, with a non-finite reward: {bad_rewards}")
    print(f"  episodes ended: {episodes:,}: " + ", ".join(f"{k} {v:,}" for k, v in sorted(outcomes.items())))
    print(f"  RSS: start {rss_start:.1f} MiB, after 10 % {rss_warm:.1f} MiB, end {rss_end:.1f} MiB")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100_000, help="steps per single-env row (vector rows: 4x)")
    parser.add_argument("--rounds", type=int, default=5, help="turns the rows take (each runs 1/rounds of its steps)")
    parser.add_argument("--soak", action="store_true", help="run the soak test instead of the table")
    parser.add_argument("--action-scale", type=float, default=1.0,
                        help="amplitude of the random actions (1: the whole action space; e.g. 0.02: near the trim, "
                             "the servos off their rate limits)")
    parser.add_argument("--soak-steps", type=int, default=10_000_000)
    parser.add_argument("--soak-envs", type=int, default=256)
    args = parser.parse_args()
    global ACTION_SCALE
    ACTION_SCALE = args.action_scale
    if args.soak:
        soak(args.soak_steps, args.soak_envs)
    else:
        throughput(args.steps, args.rounds)


if __name__ == "__main__":
    main()
