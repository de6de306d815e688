"""Steps per second of ZagiLanding-v0 beside Gymnasium's Pendulum-v1 (figures, not assertions).

Run: .venv/bin/python benchmarks/env_throughput.py            # throughput table
     .venv/bin/python benchmarks/env_throughput.py --soak     # 10 M random steps (vector env)

Every row uses uniform random actions (drawn before the timed loop) and resets ended
episodes, so resets are part of the cost; random actions crash within a second or so,
which makes resets far more frequent than in a flown approach. Pendulum-v1 is measured in
the same run, through ``gym.make`` (with its default wrappers, like the single Zagi row),
and every rate is also given as a multiple of Pendulum-v1's. Targets (issue 5): one env
>= 2x Pendulum-v1; the native vector env at N = 256 >= 30x.
"""

from __future__ import annotations

import argparse
import os
import resource
import time

import gymnasium as gym
import numpy as np

import zagi  # noqa: F401  (registers ZagiLanding-v0)
import zagi.vector


def single_env_rate(env_id: str, steps: int, **kwargs) -> float:
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(1024)]
    start = time.perf_counter()
    for i in range(steps):
        _, _, terminated, truncated, _ = env.step(actions[i & 1023])
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def vector_env_rate(num_envs: int, env_steps: int) -> tuple[float, int]:
    venv = gym.make_vec("ZagiLanding-v0", num_envs=num_envs, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (16, num_envs, 3)).astype(np.float32)
    calls = max(env_steps // num_envs, 20)
    start = time.perf_counter()
    for i in range(calls):
        venv.step(actions[i & 15])
    return calls * num_envs / (time.perf_counter() - start), venv.unwrapped.threads


def sb3_rate(num_envs: int, env_steps: int) -> float | None:
    try:
        venv = zagi.vector.sb3_vec_env(num_envs)
    except ImportError:
        return None
    venv.seed(0)
    venv.reset()
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (16, num_envs, 3)).astype(np.float32)
    calls = max(env_steps // num_envs, 20)
    start = time.perf_counter()
    for i in range(calls):
        venv.step(actions[i & 15])
    return calls * num_envs / (time.perf_counter() - start)


def rss_mib() -> float:
    """Current resident set size, MiB (Linux /proc; elsewhere the peak from getrusage)."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    except OSError:
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def throughput(steps: int) -> None:
    pendulum = single_env_rate("Pendulum-v1", steps)
    rows: list[tuple[str, float | None, str]] = [("Pendulum-v1, gym.make", pendulum, "")]
    rows.append(("ZagiLanding-v0, gym.make (one env)", single_env_rate("ZagiLanding-v0", steps), "target >= 2x"))
    for n in (1, 16, 256, 1024):
        rate, threads = vector_env_rate(n, 4 * steps)
        target = "target >= 30x" if n == 256 else ""
        rows.append((f"native vector env, N = {n} ({threads} thread{'s' if threads > 1 else ''})", rate, target))
    for n in (16, 256):
        rate = sb3_rate(n, 4 * steps)
        rows.append((f"SB3 VecEnv adapter, N = {n}", rate, "" if rate is not None else "stable-baselines3 not installed"))
    print(f"{'':48s} {'steps/s':>12s} {'x Pendulum-v1':>14s}")
    for name, rate, note in rows:
        if rate is None:
            print(f"{name:48s} {'-':>12s} {'-':>14s}  {note}")
        else:
            print(f"{name:48s} {rate:12,.0f} {rate / pendulum:14.1f}  {note}")
    print(f"(cores: {os.cpu_count()}, load average {os.getloadavg()[0]:.2f})")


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
    parser.add_argument("--soak", action="store_true", help="run the soak test instead of the table")
    parser.add_argument("--soak-steps", type=int, default=10_000_000)
    parser.add_argument("--soak-envs", type=int, default=256)
    args = parser.parse_args()
    if args.soak:
        soak(args.soak_steps, args.soak_envs)
    else:
        throughput(args.steps)


if __name__ == "__main__":
    main()
