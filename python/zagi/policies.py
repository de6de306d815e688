"""PID and LQR reference policies for ``ZagiLanding-v0`` with stable-baselines3's
``predict`` protocol, so one evaluation path scores them and a learned policy alike.

They see only the observation (as PPO does): the Rust core decodes it, runs the landing
guidance and the autopilot, and returns the normalized action. Controller state
(integrators, filters, flare) lives in Rust, one instance per env of a batch, and is reset
where ``episode_start`` is true.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import numpy.typing as npt

from zagi import _core
from zagi.env import make_task_config


class _ReferencePolicy:
    controller: str

    def __init__(self, env: gym.Env | None = None, **task_kwargs: Any) -> None:
        """Designs the autopilot for ``env``'s task (its approach speed, glide slope,
        airframe and control rate) or, without an env, for ``task_kwargs`` (the env's
        keyword arguments)."""
        if env is not None and task_kwargs:
            raise ValueError("give either env or the task's keyword arguments, not both")
        if env is not None:
            config = getattr(env.unwrapped, "task_config", None)
            if not isinstance(config, _core.LandingTaskConfig):
                raise ValueError(f"env must be a ZagiLanding-v0 env (single or vector), got {env!r}")
            self._config = config
        else:
            self._config = make_task_config(**task_kwargs)
        self._policies: list[_core.ReferencePolicy] = []

    def _policy(self, i: int) -> _core.ReferencePolicy:
        while len(self._policies) <= i:
            self._policies.append(_core.ReferencePolicy(self.controller, self._config))
        return self._policies[i]

    def reset(self) -> None:
        """Forgets every env's controller state."""
        self._policies.clear()

    def predict(
        self,
        observation: npt.ArrayLike,
        state: Any = None,
        episode_start: npt.ArrayLike | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, None]:
        """Actions for one observation (shape (23,)) or a batch (shape (n, 23)).

        ``episode_start`` (bool per env) resets those envs' controllers; a single
        observation with no ``episode_start`` continues the current episode. The policy is
        deterministic, so ``deterministic`` changes nothing; ``state`` is unused (the
        controller state is kept here, per env index).
        """
        obs = np.asarray(observation, dtype=np.float32)
        single = obs.ndim == 1
        batch = obs[None, :] if single else obs
        if batch.ndim != 2:
            raise ValueError(f"observation must have shape (23,) or (n, 23), got {obs.shape}")
        starts = np.zeros(len(batch), dtype=bool) if episode_start is None else np.asarray(episode_start, dtype=bool).reshape(-1)
        if starts.shape != (len(batch),):
            raise ValueError(f"episode_start must have one entry per observation, got {starts.shape}")
        actions = np.empty((len(batch), 3), dtype=np.float32)
        for i, row in enumerate(batch):
            policy = self._policy(i)
            if starts[i]:
                policy.reset()
            actions[i] = policy.act(np.ascontiguousarray(row))
        return (actions[0] if single else actions), None


class PidPolicy(_ReferencePolicy):
    """Successive-loop-closure PID autopilot (gains computed from the linear model at the
    approach trim) with the landing guidance."""

    controller = "pid"


class LqrPolicy(_ReferencePolicy):
    """LQR autopilot with integral action (Riccati solved in Rust) with the landing
    guidance."""

    controller = "lqr"
