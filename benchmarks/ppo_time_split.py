"""Where PPO training's time goes: the env against torch (figures, not assertions).

Run: .venv/bin/python benchmarks/ppo_time_split.py [--steps 163840] [--set section.key=value ...]

Trains the shipped config (``zagi/data/ppo.toml``: 128 envs in four native batches, the
residual hold policy, VecNormalize, PPO with four epochs per rollout), with ``--set``'s
overrides as ``zagi train`` takes them (``--set run.algorithm=recurrent_ppo``: sb3-contrib's
RecurrentPPO; ``--set env.airframe=x8 --set env.sensors=ekf``: the X8's sweep's env), for
``--steps`` steps, without its evaluations and checkpoints, and splits the wall time into:

- **env**: inside the training VecEnv's ``step`` and ``reset`` (the native batches, the
  residual policy's wrapper, VecMonitor; VecNormalize's arithmetic is outside);
- **rollout, torch**: the rest of collecting the rollouts (the policy's forward pass,
  VecNormalize, SB3's buffer);
- **update, torch**: the gradient epochs over each rollout.

Each part is given as a share of the wall time and per env step.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import torch
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnvWrapper

from zagi.train import _make_model, training_vec_env, whole_rollouts
from zagi.train_config import DEFAULT_CONFIG, load_config


class TimedVecEnv(VecEnvWrapper):  # type: ignore[misc]
    """A VecEnv that adds up the wall time spent in the env it wraps."""

    def __init__(self, venv: Any) -> None:
        super().__init__(venv)
        self.seconds = 0.0

    def reset(self) -> Any:
        start = time.perf_counter()
        obs = self.venv.reset()
        self.seconds += time.perf_counter() - start
        return obs

    def step_async(self, actions: Any) -> None:
        start = time.perf_counter()
        self.venv.step_async(actions)
        self.seconds += time.perf_counter() - start

    def step_wait(self) -> Any:
        start = time.perf_counter()
        out = self.venv.step_wait()
        self.seconds += time.perf_counter() - start
        return out


class RolloutClock(BaseCallback):  # type: ignore[misc]
    """The wall time of the rollouts (collection) against the whole run."""

    def __init__(self) -> None:
        super().__init__()
        self.rollouts = 0.0
        self._start = 0.0

    def _on_rollout_start(self) -> None:
        self._start = time.perf_counter()

    def _on_rollout_end(self) -> None:
        self.rollouts += time.perf_counter() - self._start

    def _on_step(self) -> bool:
        return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10 * 16_384, help="training steps (whole rollouts)")
    parser.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                        help="a config override, as zagi train --set takes it (repeatable)")
    args = parser.parse_args()
    config = load_config(DEFAULT_CONFIG, [*args.set, f"run.total_timesteps={args.steps}"])
    torch.set_num_threads(config.torch_threads)
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    timed = TimedVecEnv(VecMonitor(training_vec_env(config)))
    venv: Any = timed
    if config.normalize:
        venv = VecNormalize(timed, norm_obs=config.norm_obs, norm_reward=config.norm_reward, clip_obs=config.clip_obs,
                            clip_reward=config.clip_reward, gamma=config.gamma)
    model = _make_model(config, venv, Path("out/bench/ppo_time_split"))
    clock = RolloutClock()
    start = time.perf_counter()
    model.learn(config.total_timesteps, callback=clock, progress_bar=False)
    wall = time.perf_counter() - start
    steps = whole_rollouts(config)
    parts = {
        "env (native batches, residual wrapper, VecMonitor)": timed.seconds,
        "rollout, torch (policy forward, VecNormalize, buffer)": clock.rollouts - timed.seconds,
        "update, torch (gradient epochs)": wall - clock.rollouts,
    }
    print(f"{config.algorithm}, the shipped config{' with ' + ', '.join(args.set) if args.set else ''}: "
          f"{steps:,} steps in {wall:.1f} s ({steps / wall:,.0f} steps/s), "
          f"torch threads {config.torch_threads}, {config.n_envs} envs, {config.n_epochs} epochs per rollout")
    for name, seconds in parts.items():
        print(f"  {name:56s} {seconds:7.1f} s  {100 * seconds / wall:5.1f} %  {seconds / steps * 1e6:6.2f} µs/step")


if __name__ == "__main__":
    main()
