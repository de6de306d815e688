"""Training a residual policy: the SB3 ``VecEnv`` whose actions are corrections to an
autopilot's.

PPO trained with ``run.policy = "residual:lqr"`` (or ``"residual:pid"``, or ``"residual:hold"``
whose reference is the previous action) acts on
:func:`residual_vec_env`: it takes PPO's action c (SB3 clips it to [-1, 1]^3), asks the
autopilot for its action on the observation PPO saw, and steps the wrapped envs with
``zagi.policies.residual_action`` of the two, the action :class:`zagi.policies.ResidualPolicy`
flies at evaluation. The autopilot (one per env, its integrators and flare state reset at
each episode start) sees the raw observation; PPO, above ``VecNormalize``, the normalized
one. Rewards, observations and infos pass through unchanged.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from zagi.policies import reference_policy, residual_action

__all__ = ["residual_vec_env"]


def residual_vec_env(venv: Any, reference: str, scale: float, env_kwargs: dict[str, Any]) -> Any:
    """``venv`` (an SB3 VecEnv of ZagiLanding-v0 landings of ``env_kwargs``) flown as
    corrections of ``scale`` to the ``reference`` ("pid" or "lqr": the autopilot designed
    for the task of ``env_kwargs``; "hold": the previous action)."""
    from stable_baselines3.common.vec_env import VecEnvWrapper

    autopilot = reference_policy(reference, **env_kwargs)

    class ResidualVecEnv(VecEnvWrapper):  # type: ignore[misc, valid-type]
        def __init__(self) -> None:
            super().__init__(venv)
            self.autopilot = autopilot
            self.scale = scale
            self._obs: Any = np.zeros((venv.num_envs, *venv.observation_space.shape), dtype=np.float32)
            self._starts = np.ones(venv.num_envs, dtype=bool)

        def reset(self) -> np.ndarray:
            self._obs = self.venv.reset()
            self._starts[:] = True
            return self._obs

        def step_async(self, actions: np.ndarray) -> None:
            reference, _ = self.autopilot.predict(self._obs, episode_start=self._starts)
            self._starts[:] = False
            self.venv.step_async(residual_action(reference, actions, self.scale))

        def step_wait(self) -> Any:
            obs, rewards, dones, infos = self.venv.step_wait()
            # An env that ended was reset: obs is its next episode's first observation.
            self._obs = obs
            self._starts = np.asarray(dones, dtype=bool).copy()
            return obs, rewards, dones, infos

    return ResidualVecEnv()
