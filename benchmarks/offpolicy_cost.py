"""What the off-policy methods cost per env step on this machine (figures, not assertions).

Run: .venv/bin/python benchmarks/offpolicy_cost.py [--steps 4096] [--envs 4,32] [--set section.key=value ...]

Trains SB3's SAC and sb3-contrib's TQC and CrossQ, each with its library's default network
and batch of 256, on the training env of the shipped config (``zagi/data/ppo.toml``, with
``--set``'s overrides as ``zagi train`` takes them: the residual hold policy's rate limit,
the randomized servos and delay, the turbulence mix over ``--envs`` envs), for ``--steps``
env steps after a warm-up of 1024, and prints the wall time per env step. Two replay
ratios (gradient steps per env step): 1, the libraries' default for one env (SB3's
``gradient_steps = -1``: one step per transition collected), and 1/n_envs, one gradient
step per vector step. PPO's figure for comparison is ``benchmarks/ppo_time_split.py``.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import torch

from zagi.train import training_vec_env
from zagi.train_config import DEFAULT_CONFIG, load_config

WARM_UP = 1024


def algorithms() -> dict[str, Any]:
    """The off-policy classes timed: SB3's SAC and sb3-contrib's TQC and CrossQ."""
    from sb3_contrib import TQC, CrossQ
    from stable_baselines3 import SAC

    return {"sac": SAC, "tqc": TQC, "crossq": CrossQ}


def time_per_step(algorithm: Any, venv: Any, steps: int, gradient_steps: int, seed: int) -> float:
    """Seconds of wall time per env step of ``steps`` steps trained after the warm-up."""
    from stable_baselines3.common.vec_env import VecMonitor

    model = algorithm("MlpPolicy", VecMonitor(venv), learning_starts=WARM_UP, train_freq=1,
                      gradient_steps=gradient_steps, seed=seed, device="cpu", verbose=0)
    model.learn(WARM_UP + venv.num_envs, progress_bar=False)  # the buffer filled, the first update made
    start = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False, progress_bar=False)
    return (time.perf_counter() - start) / max(model.num_timesteps - WARM_UP - venv.num_envs, 1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=4096, help="env steps timed per run (after the warm-up)")
    parser.add_argument("--envs", default="4,32", help="numbers of training envs, comma-separated (multiples of 4)")
    parser.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                        help="a config override, as zagi train --set takes it (repeatable)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    print(f"off-policy methods on the shipped config's env{' with ' + ', '.join(args.set) if args.set else ''}, "
          f"{args.steps:,} steps per run, one torch thread")
    print(f"{'method':8s} {'envs':>5s} {'replay ratio':>13s} {'µs/step':>9s} {'steps/s':>8s} {'10 M steps':>11s}")
    for n_envs in (int(n) for n in args.envs.split(",")):
        # PPO's batch must divide its rollout; off-policy training reads neither.
        config = load_config(DEFAULT_CONFIG, [*args.set, f"vec.n_envs={n_envs}", f"ppo.batch_size={n_envs}"])
        for name, algorithm in algorithms().items():
            for gradient_steps, ratio in ((-1, "1"), (1, f"1/{n_envs}")):
                seconds = time_per_step(algorithm, training_vec_env(config), args.steps, gradient_steps, config.seed)
                print(f"{name:8s} {n_envs:5d} {ratio:>13s} {seconds * 1e6:9.0f} {1 / seconds:8.0f} "
                      f"{1e7 * seconds / 3600:9.1f} h", flush=True)


if __name__ == "__main__":
    main()
