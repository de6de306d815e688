"""The native vector env of ``ZagiLanding-v0`` and a stable-baselines3 ``VecEnv`` adapter.

Both step all N landings in one call into the Rust core (``rust/task/batch.rs``), which writes
into numpy buffers allocated once here, with the GIL released and threads across envs
where N is large enough for them to pay.

- :class:`ZagiLandingVectorEnv`: a ``gymnasium.vector.VectorEnv`` with next-step
  autoreset (``metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP``), made by
  ``gym.make_vec("ZagiLanding-v0", num_envs=N, vectorization_mode="vector_entry_point")``.
- :func:`sb3_vec_env` / ``ZagiSB3VecEnv``: the same batch behind stable-baselines3's
  ``VecEnv`` API (same-step autoreset, ``terminal_observation`` and
  ``TimeLimit.truncated`` in the infos), so PPO trains on it. The adapter is
  ``zagi.sb3``'s, imported (with stable-baselines3) only when it is asked for.

The batch both share, its buffers and seed generators, is ``zagi.batch.NativeBatch``.

Seeding: env i has its own ``np.random.Generator`` (seeded with ``seed + i``, as
``SyncVectorEnv`` seeds its sub-envs) from which every episode's Rust seed is drawn, in the
same order as a single ``ZagiLandingEnv`` draws them: N single envs seeded s ... s+N-1 and
given the same actions produce bit-identical observations, rewards and flags.

Truncation: the Gymnasium vector env's ``info`` has nothing for an env truncated by the
time limit, as ``SyncVectorEnv`` over N ``gym.make`` envs (whose ``TimeLimit`` adds
nothing) and a single env; ``ZagiLandingVectorEnv.end_records`` gives its record (outcome
``"truncated"``, reason ``"time_limit"``, the final instant's figures). The SB3 adapter
puts that record in ``infos[i]`` beside ``TimeLimit.truncated``, as before.

Both are picklable and deep-copyable at any point: each env's episode is replayed from its
seed and the actions since its reset, so a copy continues bit-identically.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from zagi import _core
from zagi.batch import NativeBatch, check_settable, merge_info, merge_variations
from zagi.env import MAX_EPISODE_STEPS, action_space, observation_space

if TYPE_CHECKING:
    from zagi.sb3 import ZagiSB3VecEnv

__all__ = ["ZagiLandingVectorEnv", "ZagiSB3VecEnv", "sb3_vec_env"]

#: The batch's earlier name and place (``zagi.vector._NativeBatch``): pickles made before it
#: moved to ``zagi.batch`` still load.
_NativeBatch = NativeBatch


class ZagiLandingVectorEnv(VectorEnv[npt.NDArray[np.float32], npt.NDArray[np.float32], npt.NDArray[Any]]):
    """N ``ZagiLanding-v0`` landings stepped in one Rust call, with next-step autoreset.

    Keyword arguments: ``num_envs``; ``max_episode_steps`` (truncation, by default the
    registration's ``MAX_EPISODE_STEPS``, 3000; None for none); ``copy`` (True: return
    copies of the buffers; False: return the buffers themselves, overwritten by the next
    call); ``threads`` (0: as many as the machine has, used only when each gets at least 64
    envs); and every keyword argument of :class:`zagi.env.ZagiLandingEnv` except
    ``render_mode`` (None only).

    Autoreset (Gymnasium's next-step mode): after an env ends (terminated or truncated),
    the next ``step`` resets it, ignoring its action, and reports its reset observation,
    reward 0, both flags false. ``info`` holds, per key, an array over the envs and a mask
    ``info["_key"]``, exactly what ``SyncVectorEnv`` makes of N ``gym.make`` envs: the end
    record of ``ZagiLandingEnv`` (outcome, reason, touchdown, success, good_landing,
    figures, wind) for envs that terminated in this step; the wind of the new episode for
    envs reset in this step (and with ``randomize`` its ``plant_variation``, nested as
    ``SyncVectorEnv`` nests a dict); nothing for a truncation (Gymnasium's ``TimeLimit`` adds
    nothing to a single env's info). :meth:`end_records` has the record of every env that
    ended, a truncation's too (outcome ``"truncated"``, reason ``"time_limit"``, the
    figures of its final instant), for evaluation.

    ``reset(options={"reset_mask": mask})`` resets only the masked envs; the first reset
    must reset them all (a partial first reset raises ``zagi.env.ResetNeededError``, as
    stepping would: the envs left out have no episode). ``get_attr`` / ``set_attr`` /
    ``call`` give each env's attributes as a single env has them (one value per env):
    task_config, spec, render_mode, metadata, observation_space, action_space,
    glide_path, stall_speed, trim_action, np_random, np_random_seed; only np_random can
    be set.

    ``pickle`` and ``copy.deepcopy`` work at any point: the copy replays each env's
    episode from its seed and actions, and continues bit-identically to the original.
    """

    metadata: dict[str, Any] = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        *,
        max_episode_steps: int | None = MAX_EPISODE_STEPS,
        render_mode: str | None = None,
        copy: bool = True,
        threads: int = 0,
        **env_kwargs: Any,
    ) -> None:
        if render_mode is not None:
            raise ValueError(f"the vector env does not render; render_mode must be None, got {render_mode!r}")
        self._batch = NativeBatch(num_envs, max_episode_steps, "next_step", threads, env_kwargs)
        self.num_envs = self._batch.n
        self.render_mode = None
        self.copy = bool(copy)
        self.max_episode_steps = max_episode_steps
        self.single_observation_space = observation_space()
        self.single_action_space = action_space()
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)

    @property
    def task_config(self) -> _core.LandingTaskConfig:
        """The task's settings (a property: the core object is rebuilt, not pickled)."""
        return self._batch.config

    @property
    def threads(self) -> int:
        """Threads a step uses."""
        return int(self._batch.core.threads)

    def reset(
        self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[npt.NDArray[np.float32], dict[str, Any]]:
        b = self._batch
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if options:
            raise ValueError(f"unknown reset options {sorted(options)} (only reset_mask)")
        if mask is not None:
            mask = np.asarray(mask, dtype=np.bool_)
            if mask.shape != (self.num_envs,):
                raise ValueError(f"reset_mask must have shape ({self.num_envs},), got {mask.shape}")
        seeds = b.seed_list(seed)
        if seed is not None:
            self._np_random, self._np_random_seed = seeding.np_random(seeds[0] if isinstance(seeds[0], int) else None)
        b.reset(seeds, mask)
        idx = np.arange(self.num_envs) if mask is None else np.flatnonzero(mask)
        info: dict[str, Any] = {}
        merge_info(info, b.wind_columns(idx, b.wind), idx, self.num_envs)
        if b.randomized and len(idx):
            merge_variations(info, b.variations(idx), idx, self.num_envs)
        return (b.obs.copy() if self.copy else b.obs), info

    def step(
        self, actions: Any
    ) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float64], npt.NDArray[np.bool_], npt.NDArray[np.bool_], dict[str, Any]]:
        b = self._batch
        b.step(actions)
        info = b.step_info()
        if self.copy:
            # Indexing, not unpacking: unpacking iterates the array, a Python call per row.
            flags = b.flags[:2].copy()
            return b.obs.copy(), b.rewards.copy(), flags[0], flags[1], info
        return b.obs, b.rewards, b.terminated, b.truncated, info

    def end_records(self, indices: npt.ArrayLike) -> dict[str, npt.NDArray[Any]]:
        """The end records of envs ``indices``, which ended (terminated or truncated) in the
        last step, as columns (one value per index): a termination's as in ``info``; a
        truncation in the air's with outcome ``"truncated"``, reason ``"time_limit"``,
        touchdown, success and good_landing false and the figures of the final instant."""
        b = self._batch
        idx = np.asarray(indices, dtype=np.intp).reshape(-1)
        if len(idx) and (idx.min() < 0 or idx.max() >= self.num_envs):
            raise IndexError(f"indices must be in [0, {self.num_envs}), got {idx.tolist()}")
        ended = (b.terminated | b.truncated)[idx]
        if not ended.all():
            raise ValueError(f"indices: envs {idx[~ended].tolist()} did not end in the last step")
        return b.end_columns(idx)

    # -- Gymnasium's VectorEnv attribute API (SyncVectorEnv's semantics) ------------------
    def get_attr(self, name: str) -> tuple[Any, ...]:
        """Each env's attribute ``name`` (see the class docstring for the names)."""
        return tuple(self._batch.env_attr(i, name) for i in range(self.num_envs))

    def set_attr(self, name: str, values: list[Any] | tuple[Any, ...] | Any) -> None:
        """Sets ``name`` of each env: ``values`` a list or tuple of one value per env, or one
        value for all. Only ``np_random`` can be set."""
        if not isinstance(values, (list, tuple)):
            values = [values] * self.num_envs
        if len(values) != self.num_envs:
            raise ValueError(f"values must hold one value per env ({self.num_envs}), got {len(values)}")
        check_settable(name)
        for i, value in enumerate(values):
            self._batch.set_env_attr(i, name, value)

    def call(self, name: str, *args: Any, **kwargs: Any) -> tuple[Any, ...]:
        """Each env's ``name`` called with the arguments, or its value if not callable."""
        return tuple(v(*args, **kwargs) if callable(v) else v for v in self.get_attr(name))

    def close_extras(self, **kwargs: Any) -> None:
        pass


def sb3_vec_env(num_envs: int = 8, **kwargs: Any) -> ZagiSB3VecEnv:
    """A ``ZagiSB3VecEnv`` (stable-baselines3 ``VecEnv``, ``zagi.sb3``) of ``num_envs``
    landings; keyword arguments as for :class:`ZagiLandingVectorEnv` (less ``copy``).
    Raises ``ImportError`` when stable-baselines3 is not installed."""
    from zagi.sb3 import ZagiSB3VecEnv

    return ZagiSB3VecEnv(num_envs, **kwargs)


def __getattr__(name: str) -> Any:
    # zagi.vector.ZagiSB3VecEnv, imported on first use (and where pickles made before the
    # adapter moved to zagi.sb3 look for it).
    if name == "ZagiSB3VecEnv":
        from zagi.sb3 import ZagiSB3VecEnv

        return ZagiSB3VecEnv
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
