"""PPO from RLlib (new API stack) on ZagiLanding-v0, sampled by several env runners.

    .venv/bin/python agents/rllib_ppo.py --iterations 20 --env-runners 2
    .venv/bin/python agents/rllib_ppo.py --ray HOST:6379 --env-runners 16   # on a Ray cluster

``zagi.distributed.register_rllib_env()`` registers ZagiLanding-v0 with Ray Tune's registry
under its Gymnasium id, so every env runner, on any node, builds it by name with the env
config as its keyword arguments (``gym.make("ZagiLanding-v0", **env_config)``). The
hyperparameters follow the shipped SB3 config (zagi/data/ppo.toml) where RLlib has the same
knob; this is an example of the integration, not a tuned baseline (``zagi train`` is that).
Needs the ray extra: ``pip install 'zagi[ray]'``.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path
from typing import Any

from zagi.distributed import connect, register_rllib_env


def ppo_config(*, env_runners: int = 2, envs_per_runner: int = 1, batch: int = 4096, minibatch: int = 512,
               epochs: int = 10, env_config: dict[str, Any] | None = None, hidden: tuple[int, ...] = (128, 128),
               fragment: int | str = "auto", cpus_per_runner: float = 1) -> Any:
    """The RLlib PPO config: ``env_runners`` env runners of ``envs_per_runner`` envs each,
    ``batch`` env steps per iteration trained ``epochs`` times in minibatches of ``minibatch``."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    name = register_rllib_env()
    return (
        PPOConfig()
        .environment(name, env_config=env_config or {})
        .env_runners(num_env_runners=env_runners, num_envs_per_env_runner=envs_per_runner,
                     num_cpus_per_env_runner=cpus_per_runner, rollout_fragment_length=fragment)
        .learners(num_learners=0)  # the learner in the driver process
        .training(train_batch_size_per_learner=batch, minibatch_size=minibatch, num_epochs=epochs, lr=3e-4,
                  gamma=0.995, lambda_=0.95, clip_param=0.2, vf_loss_coeff=0.5, entropy_coeff=0.0, grad_clip=0.5)
        .rl_module(model_config=DefaultModelConfig(fcnet_hiddens=list(hidden), fcnet_activation="tanh",
                                                   vf_share_layers=False))
    )


def train(iterations: int, *, address: str | None = None, out: Path | None = None, verbose: bool = True,
          **config: Any) -> list[dict[str, Any]]:
    """Builds PPO (``ppo_config(**config)``) on Ray at ``address`` and runs ``iterations``
    training iterations; returns one row per iteration (steps sampled, episodes, mean return,
    wall time). ``out``: a folder for the final checkpoint."""
    started = connect(address)
    algo = None
    try:
        start = time.perf_counter()
        algo = ppo_config(**config).build_algo()
        rows = []
        for _ in range(iterations):
            result = algo.train()
            runners = result.get("env_runners", {})
            row = {
                "iteration": int(result["training_iteration"]),
                "env_steps": int(result.get("num_env_steps_sampled_lifetime", runners.get("num_env_steps_sampled_lifetime", 0))),
                "episodes": int(runners.get("num_episodes_lifetime", 0)),
                "episode_return_mean": float(runners.get("episode_return_mean", math.nan)),
                "wall_time_s": round(time.perf_counter() - start, 2),
            }
            rows.append(row)
            if verbose:
                print(json.dumps(row), flush=True)
        if out is not None:
            algo.save_to_path(str(Path(out).resolve()))
        return rows
    finally:
        if algo is not None:
            algo.stop()
        if started:
            import ray

            ray.shutdown()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ray", default=None, metavar="ADDRESS", help="Ray address as ray.init takes it (default: a local Ray)")
    parser.add_argument("--iterations", type=int, default=10)
    parser.add_argument("--env-runners", type=int, default=2)
    parser.add_argument("--envs-per-runner", type=int, default=1)
    parser.add_argument("--batch", type=int, default=4096, help="env steps per iteration")
    parser.add_argument("--minibatch", type=int, default=512)
    parser.add_argument("--epochs", type=int, default=10)
    parser.add_argument("--start-distance", type=float, default=None, help="env start_distance, m (default: the env's)")
    parser.add_argument("--out", default=None, help="folder for the final checkpoint")
    args = parser.parse_args(argv)
    env_config = {} if args.start_distance is None else {"start_distance": args.start_distance}
    train(args.iterations, address=args.ray, out=None if args.out is None else Path(args.out),
          env_runners=args.env_runners, envs_per_runner=args.envs_per_runner, batch=args.batch, minibatch=args.minibatch,
          epochs=args.epochs, env_config=env_config)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
