"""``ZagiLanding-v0`` as a stable-baselines3 ``VecEnv`` over the native batch.

Imported only where it is asked for (``zagi.vector.sb3_vec_env``, ``zagi.vector.ZagiSB3VecEnv``,
unpickling): this module imports stable-baselines3, which ``import zagi`` does not.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from stable_baselines3.common.vec_env import VecEnv as Sb3VecEnv  # type: ignore[import-not-found, unused-ignore]

from zagi.batch import NativeBatch, check_settable
from zagi.env import MAX_EPISODE_STEPS, action_space, observation_space

__all__ = ["ZagiSB3VecEnv"]


class ZagiSB3VecEnv(Sb3VecEnv):  # type: ignore[misc, unused-ignore]
    """``ZagiLanding-v0`` as a stable-baselines3 ``VecEnv`` over the native batch.

    Same-step autoreset as SB3 expects: an env that ends is reset in the same step, its
    last observation goes to ``infos[i]["terminal_observation"]``, and
    ``infos[i]["TimeLimit.truncated"]`` tells a truncation from a termination; the end
    record of ``ZagiLandingEnv`` (outcome, figures, wind) is in ``infos[i]`` too, a
    truncation's as well (outcome ``"truncated"``: what ``end_records`` of the
    Gymnasium vector env gives). ``seed(s)`` seeds env i with ``s + i`` at the next
    ``reset()``. ``get_attr`` / ``set_attr`` / ``env_method`` take the names of
    ``ZagiLandingVectorEnv.get_attr``; ``env_is_wrapped`` is False (no wrappers).
    Picklable, as the Gymnasium vector env.
    """

    def __init__(
        self,
        num_envs: int = 8,
        *,
        max_episode_steps: int | None = MAX_EPISODE_STEPS,
        threads: int = 0,
        **env_kwargs: Any,
    ) -> None:
        self._batch = NativeBatch(num_envs, max_episode_steps, "same_step", threads, env_kwargs)
        self.render_mode = None
        super().__init__(self._batch.n, observation_space(), action_space())
        self._pending: Any = None

    def reset(self) -> npt.NDArray[np.float32]:
        b = self._batch
        b.reset(list(self._seeds), None)
        idx = np.arange(self.num_envs)
        columns = b.wind_columns(idx, b.wind)
        self.reset_infos = [{k: v[i] for k, v in columns.items()} for i in range(self.num_envs)]
        if b.randomized:
            for info, variation in zip(self.reset_infos, b.variations(idx)):
                info["plant_variation"] = variation
        self._reset_seeds()
        self._reset_options()
        return b.obs.copy()

    def step_async(self, actions: np.ndarray) -> None:
        self._pending = actions

    def step_wait(self) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32], npt.NDArray[np.bool_], list[dict[str, Any]]]:
        b = self._batch
        b.step(np.reshape(np.asarray(self._pending), b.actions.shape))
        dones = b.terminated | b.truncated
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if b.eventful:
            idx = np.flatnonzero(dones)
            columns = b.end_columns(idx)
            reset_columns = b.wind_columns(idx, b.reset_wind)
            # Row by row: each env's values, as numpy scalars like the columns' items.
            rows = zip(idx.tolist(), zip(*columns.values()), zip(*reset_columns.values()))
            for i, row, reset_row in rows:
                info = dict(zip(columns, row))
                info["terminal_observation"] = b.final_obs[i].copy()
                info["TimeLimit.truncated"] = bool(b.truncated[i] and not b.terminated[i])
                infos[i] = info
                self.reset_infos[i] = dict(zip(reset_columns, reset_row))
                if b.randomized:
                    self.reset_infos[i]["plant_variation"] = b.variations([i])[0]
        return b.obs.copy(), b.rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        pass

    # The envs' attributes as DummyVecEnv gives its envs' (one value per index), from
    # the batch: the names of ZagiLandingVectorEnv.get_attr.
    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        return [self._batch.env_attr(i, attr_name) for i in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        idx = list(self._get_indices(indices))
        check_settable(attr_name)
        for i in idx:
            self._batch.set_env_attr(i, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None, **method_kwargs: Any) -> list[Any]:
        methods = self.get_attr(method_name, indices)
        if methods and not callable(methods[0]):
            raise TypeError(f"{method_name!r} of the batch's envs is an attribute, not a method: use get_attr")
        return [method(*method_args, **method_kwargs) for method in methods]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: Any = None) -> list[bool]:
        # The batch's envs are no gym.Env objects and have no wrappers (its time limit
        # and autoreset are its own, and VecMonitor wraps the whole VecEnv).
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None for _ in range(self.num_envs)]

    def _get_indices(self, indices: Any) -> Iterable[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, (int, np.integer)):
            return [int(indices)]
        return [int(i) for i in indices]
