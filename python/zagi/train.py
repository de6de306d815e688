"""``zagi train``: trains PPO on ``ZagiLanding-v0`` from a checked TOML config.

PPO (stable-baselines3) trains on the native vector env through the SB3 adapter
(``zagi.vector.sb3_vec_env``), wrapped in ``VecMonitor`` (episode returns for the logs) and,
if the config says so, ``VecNormalize`` (running observation and return statistics, saved
next to the model). Every hyperparameter is in a TOML file (the shipped ``zagi/data/ppo.toml``); nothing
here chooses one. The file's schema, checks and overrides are ``zagi.train_config``
(``TrainConfig``, ``load_config``), re-exported here.

Output folder (``--out``): ``model.zip``, ``vecnormalize.pkl`` (when normalizing),
``config.toml`` (the effective config, overrides applied), ``training.json`` (command,
steps, wall time, final evaluation, versions), ``learning_curve.csv`` and
``learning_curve.png``. Logs folder (``--logs``): TensorBoard event files (``tb/``),
checkpoints (``checkpoints/``) and the best evaluated model (``best/``).

Evaluation during training flies ``eval.episodes`` landings with the deterministic policy
on a separate vector env reset with seeds ``eval.seed + k``, the same episodes at every
evaluation, through ``zagi.rollout.run_episodes`` (the path ``zagi evaluate`` scores PPO
on); the success rate is the share of ``info["success"]`` at the episodes' ends
(``zagi.metrics``). Each row of the learning curve also records the policy's dither
signature (commanded elevon rate p95, mean p·q: ``zagi.metrics.DitherSignature``), its
exploration std (``action_std``) and VecNormalize's return scale (``return_scale``), the
drifts a late fall can come from. The learned policy's loader is
``zagi.policies.load_learned``.

What is trained (``run.policy``): ``"ppo"``, the network's action, or ``"residual:lqr"`` /
``"residual:pid"``, the network's correction (at most ``ppo.residual_scale`` of each action's
range) added to that autopilot's action (``zagi.residual``, ``zagi.policies.ResidualPolicy``);
the correction's last layer starts at zero, so training starts from the autopilot. With
``"residual:hold"`` the correction is added to the previous action
(``zagi.policies.HoldPolicy``): PPO commands increments of at most ``ppo.residual_scale``
per control step, a rate limit on its output, starting from the approach trim.

The algorithm (``run.algorithm``): ``"ppo"``, stable-baselines3's PPO on the MLPs of
``[ppo]``, or ``"recurrent_ppo"``, sb3-contrib's RecurrentPPO, whose actor and critic each
read the observations through an LSTM of ``ppo.lstm_hidden_size`` units before those MLPs
(its state is reset at every episode start), with the same ``[ppo]`` settings.

Steps: PPO trains whole rollouts, so ``run.total_timesteps`` is rounded up to a multiple of
``vec.n_envs x ppo.n_steps`` (a printed notice says so where it is not one); the progress
bar counts to that number and ``training.json`` records it (``timesteps``, the steps
trained) beside ``timesteps_requested``. The learning-rate schedule still runs over the
requested steps, as stable-baselines3 makes it, so an earlier run repeats.

Device: ``run.device = "cuda"`` on a machine where torch finds no CUDA device is an error
naming ``run.device``; ``"auto"`` takes the GPU where there is one, else the CPU.

Repeatability: ``run.seed`` seeds PPO (Python, numpy and torch generators, the action
space) and the training envs (env i gets ``seed + i``); with ``run.torch_threads = 1`` on
the CPU a run is repeated bit for bit. Evaluation draws from no generator that training
uses, so it does not change the run.
"""

from __future__ import annotations

import csv
import json
import math
import pickle
import platform
import shutil
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from zagi.env import make_task_config
from zagi.metrics import DitherSignature, count, format_rate
from zagi.plots import plot_learning_curve
from zagi.policies import (
    MODEL_FILE,
    NORMALIZE_FILE,
    PpoPolicy,
    ResidualPolicy,
    algorithm_class,
    check_model_dir,
    reference_of,
    reference_policy,
)
from zagi.rollout import run_episodes

# The config's schema, re-exported here where it was first defined (zagi.sweep, agents/ and
# the tests import it from zagi.train).
from zagi.train_config import (
    ADDED_FIELDS,
    DEFAULT_CONFIG,
    TrainConfig,
    config_from_dict,
    config_to_toml,
    load_config,
    parse_override,
    toml_value,
)

__all__ = [
    "ADDED_FIELDS",
    "DEFAULT_CONFIG",
    "TrainConfig",
    "config_from_dict",
    "check_device",
    "config_to_toml",
    "default_logs",
    "load_config",
    "parse_override",
    "toml_value",
    "learned_policy",
    "train",
    "whole_rollouts",
]

_CURVE_COLUMNS = ("timesteps", "wall_time_s", "success_rate", "good_rate", "return_mean", "return_std",
                  "steps_mean", "train_return_mean", "elevon_rate_p95", "mean_pq", "action_std", "return_scale")


def _make_eval_callback(config: TrainConfig, out: Path, best: Path, verbose: bool) -> Any:
    import torch
    from stable_baselines3.common.callbacks import BaseCallback

    class LandingEvalCallback(BaseCallback):  # type: ignore[misc, unused-ignore]
        """Evaluates at the start, every ``eval.freq`` steps and at the end; writes the
        learning curve as it goes and keeps the best model (by success, then return)."""

        def __init__(self) -> None:
            super().__init__()
            self.rows: list[dict[str, float]] = []
            self.eval_time = 0.0
            self._next = 0
            self._start = time.perf_counter()
            self._best: tuple[float, float] = (-1.0, -math.inf)
            self.best_row: dict[str, float] | None = None

        def _on_training_start(self) -> None:
            self._start = time.perf_counter()
            self._evaluate()

        def _on_rollout_start(self) -> None:
            # After each update: the exploration std is held at or above exp(ppo.log_std_floor).
            log_std: Any = self.model.policy.log_std
            with torch.no_grad():
                log_std.clamp_(min=config.log_std_floor)

        def _on_step(self) -> bool:
            if self.num_timesteps >= self._next:
                self._evaluate()
            return True

        def _on_training_end(self) -> None:
            if not self.rows or self.rows[-1]["timesteps"] != self.num_timesteps:
                self._evaluate()

        def _evaluate(self) -> None:
            t0 = time.perf_counter()
            row = _evaluation_row(config, self.model, self.num_timesteps, self._start)
            self.rows.append(row)
            for key in ("success_rate", "good_rate", "return_mean", "steps_mean"):
                self.logger.record(f"eval/{key}", row[key])
            _write_curve(out / "learning_curve.csv", self.rows)
            score = (row["success_rate"], row["return_mean"])
            if score > self._best:
                self._best = score
                self.best_row = row
                _save_best(self.model, best)
            if verbose:
                n = config.eval_episodes
                print(f"eval at {self.num_timesteps} steps: success {format_rate(count(row['success_rate'], n), n)}, good "
                      f"{row['good_rate']:.0%}, return {row['return_mean']:.2f}", flush=True)
            self._next = (self.num_timesteps // config.eval_freq + 1) * config.eval_freq
            self.eval_time += time.perf_counter() - t0

    return LandingEvalCallback()


def _evaluation_row(config: TrainConfig, model: Any, timesteps: int, start: float) -> dict[str, float]:
    """One evaluation of the model being trained: its learning-curve row (wall time since
    ``start``, a ``time.perf_counter`` reading)."""
    policy = learned_policy(config, model)
    seeds = range(config.eval_seed, config.eval_seed + config.eval_episodes)
    dither = DitherSignature(make_task_config(**config.env).to_dict())
    e = run_episodes(policy, list(seeds), config.env, max_episode_steps=config.max_episode_steps, on_step=dither)
    buffer = model.ep_info_buffer
    normalizer = model.get_vec_normalize_env()
    return {
        "timesteps": float(timesteps),
        "wall_time_s": time.perf_counter() - start,
        "success_rate": e.success_rate,
        "good_rate": e.good_rate,
        "return_mean": float(e.returns.mean()),
        "return_std": float(e.returns.std()),
        "steps_mean": float(e.steps.mean()),
        "train_return_mean": float(np.mean([ep["r"] for ep in buffer])) if buffer else math.nan,
        # The pumping signature (zagi.metrics.DitherSignature) of the deterministic policy.
        "elevon_rate_p95": dither.elevon_rate_p95,
        "mean_pq": dither.mean_pq,
        # The exploration noise (the policy's std, mean over the actions) and the scale
        # VecNormalize divides the rewards by: the two drifts a late fall can come from.
        "action_std": float(model.policy.log_std.detach().exp().mean()),
        "return_scale": float(np.sqrt(normalizer.ret_rms.var)) if normalizer is not None and config.norm_reward else math.nan,
    }


def learned_policy(config: TrainConfig, model: Any) -> PpoPolicy | ResidualPolicy:
    """The policy that ``model`` (being trained on ``config``) flies, as ``zagi evaluate``
    would load it: PPO with its normalization or, for ``run.policy = "residual:..."``, its
    correction on the autopilot designed for ``[env]``."""
    ppo = PpoPolicy(model, model.get_vec_normalize_env())
    reference = reference_of(config.policy)
    if reference is None:
        return ppo
    return ResidualPolicy(ppo, reference_policy(reference, **config.env), config.residual_scale)


def _save_best(model: Any, best: Path) -> None:
    """Saves the model and its normalization statistics to the folder ``best``."""
    best.mkdir(parents=True, exist_ok=True)
    model.save(best / MODEL_FILE)
    normalizer = model.get_vec_normalize_env()
    if normalizer is not None:
        normalizer.save(str(best / NORMALIZE_FILE))


def _write_curve(path: Path, rows: list[dict[str, float]]) -> None:
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=_CURVE_COLUMNS)
        writer.writeheader()
        writer.writerows(rows)


def _versions() -> dict[str, str]:
    import gymnasium
    import sb3_contrib
    import stable_baselines3
    import torch

    import zagi

    return {"python": platform.python_version(), "torch": torch.__version__, "stable_baselines3": stable_baselines3.__version__,
            "sb3_contrib": sb3_contrib.__version__, "gymnasium": gymnasium.__version__, "numpy": np.__version__,
            "zagi": zagi.__version__}


def default_logs(out: Path) -> Path:
    """The logs folder of a run whose model folder is ``out``: ``out/train/<out's name>``."""
    return Path("out") / "train" / Path(out).name


def check_device(device: str) -> None:
    """ValueError naming ``run.device`` when it asks for CUDA that torch cannot find; SB3
    would otherwise fall back to the CPU without a word."""
    if device == "cuda":
        import torch

        if not torch.cuda.is_available():
            raise ValueError('run.device: "cuda" asked for, but torch finds no CUDA device on this machine; '
                             'use "cpu", or "auto" (the GPU where there is one)')


def whole_rollouts(config: TrainConfig) -> int:
    """The steps PPO trains for ``run.total_timesteps``: rounded up to whole rollouts of
    ``vec.n_envs x ppo.n_steps`` steps (SB3 collects whole rollouts until it has enough)."""
    rollout = config.n_envs * config.n_steps
    return -(-config.total_timesteps // rollout) * rollout


def _progress_bar(total: int) -> Any:
    """SB3's progress bar counting to ``total`` (the steps trained), not to the steps
    requested that SB3 would show."""
    from stable_baselines3.common import callbacks

    class WholeRolloutsBar(callbacks.ProgressBarCallback):  # type: ignore[misc, unused-ignore]
        def _on_training_start(self) -> None:
            # Looked up at the call, as SB3 does, so the bar is the one SB3 would draw.
            self.pbar = callbacks.tqdm(total=total)

    return WholeRolloutsBar()


def train(
    config: TrainConfig,
    out: Path,
    *,
    logs: Path | None = None,
    progress: bool = True,
    verbose: bool = True,
    command: str | None = None,
    init: Path | None = None,
) -> dict[str, Any]:
    """Trains PPO as ``config`` says, writes the model folder ``out`` and returns the
    training record (also ``out/training.json``).

    It trains ``whole_rollouts(config)`` steps, ``run.total_timesteps`` rounded up to whole
    rollouts (printing a notice when that rounds), and the progress bar counts to them.
    ``run.device`` and ``init`` are checked (``check_device``, ``check_model_dir``) before
    anything is printed or made.
    ``init``: a model folder to start from (fine-tuning): its weights, optimizer state and
    normalization statistics replace the fresh ones; the network must match the config's.
    """
    import torch
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback

    check_device(config.device)
    if init is not None:  # before anything is printed or made
        check_model_dir(Path(init), "init")
    steps = whole_rollouts(config)
    if steps != config.total_timesteps:
        print(f"run.total_timesteps = {config.total_timesteps:,} is not a whole number of rollouts "
              f"(vec.n_envs x ppo.n_steps = {config.n_envs * config.n_steps:,} steps): training {steps:,} steps", flush=True)
    out = Path(out)
    logs = default_logs(out) if logs is None else Path(logs)
    out.mkdir(parents=True, exist_ok=True)
    logs.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(config.torch_threads)

    venv = _monitored_vec_env(config)
    model = _make_model(config, venv, logs)
    init_record = None if init is None else _start_from(model, venv, Path(init), config)
    evaluation = _make_eval_callback(config, out, logs / "best", verbose)
    checkpoints = CheckpointCallback(
        save_freq=max(config.checkpoint_freq // config.n_envs, 1),
        save_path=str(logs / "checkpoints"),
        name_prefix="ppo",
        save_vecnormalize=config.normalize,
    )
    callbacks = [evaluation, checkpoints, *([_progress_bar(steps)] if progress else [])]
    start = time.perf_counter()
    # The requested steps, not the rounded ones: SB3 rounds them up itself, and its learning-rate
    # schedule runs over them, so a run of an earlier version repeats bit for bit.
    model.learn(config.total_timesteps, callback=CallbackList(callbacks), progress_bar=False, tb_log_name="ppo")
    wall = time.perf_counter() - start

    kept = _save_model(config, model, venv, evaluation.best_row, out, logs / "best")
    (out / "config.toml").write_text(config_to_toml(config))
    plot_learning_curve(out / "learning_curve.png", evaluation.rows, config.eval_episodes)
    record = _training_record(config, model, evaluation, kept, wall, command, init_record)
    (out / "training.json").write_text(json.dumps(record, indent=1, allow_nan=False, default=str) + "\n")
    return record


def _monitored_vec_env(config: TrainConfig) -> Any:
    """The training VecEnv in ``VecMonitor`` (episode returns for the logs) and, if the
    config normalizes, ``VecNormalize``."""
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    venv: Any = VecMonitor(training_vec_env(config))
    if config.normalize:
        venv = VecNormalize(venv, norm_obs=config.norm_obs, norm_reward=config.norm_reward, clip_obs=config.clip_obs,
                            clip_reward=config.clip_reward, gamma=config.gamma)
    return venv


def _make_model(config: TrainConfig, venv: Any, logs: Path) -> Any:
    """A fresh model of ``run.algorithm`` with the config's settings on ``venv`` (seeded with
    ``run.seed``): SB3's PPO, or sb3-contrib's RecurrentPPO with an LSTM of
    ``ppo.lstm_hidden_size`` units before the actor's and the critic's MLPs."""
    import torch

    lr: Any = config.learning_rate
    if config.learning_rate_schedule == "linear":
        lr = _linear(config.learning_rate)
    network: dict[str, Any] = {
        "net_arch": {"pi": config.net_arch_pi, "vf": config.net_arch_vf},
        "activation_fn": {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU}[config.activation],
        "log_std_init": config.log_std_init,
    }
    algorithm, policy = algorithm_class(config.algorithm)
    if config.algorithm == "recurrent_ppo":
        network["lstm_hidden_size"] = config.lstm_hidden_size
    model = algorithm(
        policy,
        venv,
        learning_rate=lr,
        n_steps=config.n_steps,
        batch_size=config.batch_size,
        n_epochs=config.n_epochs,
        gamma=config.gamma,
        gae_lambda=config.gae_lambda,
        clip_range=config.clip_range,
        ent_coef=config.ent_coef,
        vf_coef=config.vf_coef,
        max_grad_norm=config.max_grad_norm,
        target_kl=config.target_kl or None,
        policy_kwargs=network,
        tensorboard_log=str(logs / "tb"),
        seed=config.seed,
        device=config.device,
        verbose=0,
    )
    if reference_of(config.policy) is not None:
        # A residual policy starts as its autopilot: the mean correction is exactly zero
        # (SB3 initializes the action layer with gain 0.01, which is not).
        action_net: Any = model.policy.action_net
        with torch.no_grad():
            action_net.weight.zero_()
            action_net.bias.zero_()
    return model


def _save_model(config: TrainConfig, model: Any, venv: Any, best_row: dict[str, float] | None, out: Path,
                best: Path) -> dict[str, float] | None:
    """Writes the kept model and its statistics to ``out``: the last one, or with
    ``run.keep = "best"`` the best evaluated one (saved in ``best``). Returns the best
    evaluation's row when that one is kept, else None."""
    kept = best_row if config.keep == "best" else None
    if kept is not None:
        shutil.copyfile(best / MODEL_FILE, out / MODEL_FILE)
    else:
        model.save(out / MODEL_FILE)
    if not config.normalize:
        # PpoPolicy.load applies any statistics it finds: none may survive from an earlier run.
        (out / NORMALIZE_FILE).unlink(missing_ok=True)
    elif kept is not None:
        shutil.copyfile(best / NORMALIZE_FILE, out / NORMALIZE_FILE)
    else:
        venv.save(str(out / NORMALIZE_FILE))
    return kept


def _training_record(config: TrainConfig, model: Any, evaluation: Any, kept: dict[str, float] | None, wall: float,
                     command: str | None, init_record: dict[str, Any] | None) -> dict[str, Any]:
    """The training record (``training.json``)."""
    final = evaluation.rows[-1]
    return {
        "command": command or f"{Path(sys.argv[0]).name} {' '.join(sys.argv[1:])}".strip(),
        "timesteps": int(model.num_timesteps),
        "timesteps_requested": config.total_timesteps,
        "wall_time_s": round(wall, 1),
        "eval_time_s": round(evaluation.eval_time, 1),
        "train_steps_per_s": round(model.num_timesteps / max(wall - evaluation.eval_time, 1e-9), 1),
        "final_eval": {"episodes": config.eval_episodes, "seeds": [config.eval_seed, config.eval_seed + config.eval_episodes - 1],
                       **{k: final[k] for k in ("success_rate", "good_rate", "return_mean", "return_std")}},
        "best_eval_success_rate": max(r["success_rate"] for r in evaluation.rows),
        "kept": {"model": "best" if kept is not None else "final",
                 **{k: (kept or final)[k] for k in ("timesteps", "success_rate", "good_rate", "return_mean")}},
        "init": init_record,
        "device": str(model.device),
        "versions": _versions(),
        "config": asdict(config),
    }


def _start_from(model: Any, venv: Any, init: Path, config: TrainConfig) -> dict[str, Any]:
    """Loads the weights, optimizer state and normalization statistics of the model folder
    ``init`` into ``model`` and ``venv``; returns what the training record says about it."""
    check_model_dir(init, "init")
    try:
        model.set_parameters(str(init / MODEL_FILE), exact_match=True, device=config.device)
    except (RuntimeError, ValueError, KeyError) as e:
        raise ValueError(f"init: the model at {init} does not match the config's network: {e}") from e
    if config.normalize:
        stats = init / NORMALIZE_FILE
        if not stats.is_file():
            raise ValueError(f"init: {init} has no {NORMALIZE_FILE}, but the config normalizes")
        with open(stats, "rb") as f:
            saved = pickle.load(f)
        venv.obs_rms = saved.obs_rms.copy()
        venv.ret_rms = saved.ret_rms.copy()
    record_file = init / "training.json"
    previous = json.loads(record_file.read_text()) if record_file.is_file() else None
    return {"model": str(init), "training": previous}


def training_vec_env(config: TrainConfig) -> Any:
    """The SB3 VecEnv that PPO trains on: one native batch of ``vec.n_envs`` landings of
    ``[env]``, or with ``vec.turbulence_mix`` equal shares of the envs at each listed level
    (the same ``[env]`` otherwise), side by side in one VecEnv; for a residual
    ``run.policy``, its actions corrections to the autopilot (``zagi.residual``)."""
    from zagi.residual import residual_vec_env
    from zagi.vector import sb3_vec_env

    levels: list[str | None] = [*config.turbulence_mix] or [None]
    share = config.n_envs // len(levels)
    parts = [
        sb3_vec_env(share, max_episode_steps=config.max_episode_steps, threads=config.threads,
                    **config.env, **({} if level is None else {"turbulence": level}))
        for level in levels
    ]
    venv = parts[0] if len(parts) == 1 else _concatenated(parts)
    reference = reference_of(config.policy)
    return venv if reference is None else residual_vec_env(venv, reference, config.residual_scale, config.env)


def _concatenated(parts: list[Any]) -> Any:
    """Several SB3 VecEnvs with the same spaces as one: env i of part k is env
    ``offset_k + i``; ``seed(s)`` seeds it with ``s + offset_k + i``, as one batch would."""
    from stable_baselines3.common.vec_env import VecEnv

    class ConcatenatedVecEnv(VecEnv):  # type: ignore[misc, valid-type]
        def __init__(self) -> None:
            self.parts = parts
            self.offsets = np.cumsum([0] + [p.num_envs for p in parts])
            super().__init__(int(self.offsets[-1]), parts[0].observation_space, parts[0].action_space)

        def seed(self, seed: int | None = None) -> list[int | None]:
            if seed is None:
                seed = int(np.random.randint(0, np.iinfo(np.uint32).max, dtype=np.uint32))
            out: list[int | None] = []
            for part, offset in zip(self.parts, self.offsets):
                out += part.seed(seed + int(offset))
            return out

        def reset(self) -> np.ndarray:
            obs = np.concatenate([p.reset() for p in self.parts])
            self.reset_infos = [info for p in self.parts for info in p.reset_infos]
            return obs

        def step_async(self, actions: np.ndarray) -> None:
            for part, lo, hi in zip(self.parts, self.offsets[:-1], self.offsets[1:]):
                part.step_async(actions[lo:hi])

        def step_wait(self) -> Any:
            results = [p.step_wait() for p in self.parts]
            self.reset_infos = [info for p in self.parts for info in p.reset_infos]
            obs, rewards, dones = (np.concatenate([r[j] for r in results]) for j in range(3))
            return obs, rewards, dones, [info for r in results for info in r[3]]

        def close(self) -> None:
            for p in self.parts:
                p.close()

        def _split(self, indices: Any) -> list[tuple[Any, list[int]]]:
            wanted = range(self.num_envs) if indices is None else ([indices] if isinstance(indices, int) else indices)
            return [(p, [i - int(lo) for i in wanted if lo <= i < hi])
                    for p, lo, hi in zip(self.parts, self.offsets[:-1], self.offsets[1:])]

        def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
            return [v for p, idx in self._split(indices) if idx for v in p.get_attr(attr_name, idx)]

        def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
            for p, idx in self._split(indices):
                if idx:
                    p.set_attr(attr_name, value, idx)

        def env_method(self, method_name: str, *args: Any, indices: Any = None, **kwargs: Any) -> list[Any]:
            return [v for p, idx in self._split(indices) if idx
                    for v in p.env_method(method_name, *args, indices=idx, **kwargs)]

        def env_is_wrapped(self, wrapper_class: Any, indices: Any = None) -> list[bool]:
            return [v for p, idx in self._split(indices) if idx for v in p.env_is_wrapped(wrapper_class, idx)]

        def get_images(self) -> Any:
            return [None] * self.num_envs

    return ConcatenatedVecEnv()


def _linear(initial: float) -> Any:
    def schedule(progress_remaining: float) -> float:
        # SB3 passes the remaining fraction of training, from 1 down to 0 and below it in
        # the last rollout when total_timesteps is not a whole number of rollouts (8 M
        # steps end at 8 011 776): a negative rate would climb the loss.
        return max(progress_remaining, 0.0) * initial

    return schedule
