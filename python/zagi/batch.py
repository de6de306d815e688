"""The native batch behind both vector envs of ``ZagiLanding-v0`` (``zagi.vector``'s
Gymnasium ``ZagiLandingVectorEnv`` and ``zagi.sb3``'s stable-baselines3 ``ZagiSB3VecEnv``).

:class:`NativeBatch` holds the Rust batch (``rust/task/batch.rs``), the numpy buffers it
writes into (allocated once), each env's seed generator and what pickling replays: each
env's episode seed and the actions since. It also builds the infos and end records of the
envs that ended or reset, and gives each env's attributes as a single ``ZagiLandingEnv``
has them. The seeding, truncation and pickling rules are ``zagi.vector``'s docstring.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium.utils import seeding

from zagi import _core
from zagi.env import (
    ResetNeededError,
    action_space,
    as_actions,
    core_calls,
    draw_seed,
    make_task_config,
    observation_space,
    reset_needed,
)

__all__ = ["NativeBatch", "check_settable", "merge_info", "merge_variations"]


def _name_table(names: Sequence[str], beyond: str) -> npt.NDArray[np.object_]:
    """Name of every u8 code: ``names[code]``, and ``beyond`` for the codes past them (255:
    truncated in the air), so that a lookup is one indexing."""
    return np.array(list(names) + [beyond] * (256 - len(names)), dtype=object)


_OUTCOMES = _name_table(_core.OUTCOMES, "truncated")
_REASONS = _name_table(_core.REASONS, "time_limit")
_GOOD_CODE, _SUCCESS_CODE, _FAIL_CODE = (_core.OUTCOMES.index(o) for o in ("good", "success", "fail"))
# Crashes judged at a touchdown (the others happen in the air).
_SINK_CODE, _STALL_CODE = (_core.REASONS.index(r) for r in ("sink", "stall"))
_N_END = len(_core.END_FIGURES)
_N_ACTIONS = len(_core.ACTION_NAMES)
# Gymnasium info keys of an env that ended, and their masks.
_END_KEYS = ("outcome", "reason", "touchdown", "success", "good_landing", *_core.END_FIGURES)
_END_MASKS = tuple(f"_{k}" for k in _END_KEYS)


# Per u8 code: whether an outcome is a touchdown, a success, a good landing, and whether a
# reason is a touchdown (a crash by sink rate or stall is one too): a lookup per column.
_CODES = np.arange(256)
_TOUCHDOWN_OUTCOME = _CODES <= _FAIL_CODE
_TOUCHDOWN_REASON = (_CODES == _SINK_CODE) | (_CODES == _STALL_CODE)
_SUCCESS_OUTCOME = _CODES <= _SUCCESS_CODE
_GOOD_OUTCOME = _CODES == _GOOD_CODE


def _end_flags(codes: npt.NDArray[np.uint8]) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
    """(touchdown, success, good_landing) of ended envs from their (outcome, reason) codes."""
    outcome, reason = codes[:, 0], codes[:, 1]
    return _TOUCHDOWN_OUTCOME[outcome] | _TOUCHDOWN_REASON[reason], _SUCCESS_OUTCOME[outcome], _GOOD_OUTCOME[outcome]


class NativeBatch:
    """The Rust batch, its buffers (allocated once) and each env's seed generator.

    Pickling keeps no Rust state: each env's episode is deterministic given the seed it was
    reset with and the actions since, so the state holds those (one row of actions per
    step since the oldest episode in progress began) and unpickling replays them.
    """

    def __init__(self, num_envs: int, max_episode_steps: int | None, autoreset: str, threads: int, env_kwargs: dict[str, Any]):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        if max_episode_steps is not None and (
            isinstance(max_episode_steps, bool) or not isinstance(max_episode_steps, (int, np.integer)) or max_episode_steps < 1
        ):
            raise ValueError(f"max_episode_steps must be a positive integer or None, got {max_episode_steps!r}")
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 0:
            raise ValueError(f"threads must be a non-negative integer (0: all cores), got {threads!r}")
        self.config = make_task_config(**env_kwargs)
        self.args = (num_envs, max_episode_steps, autoreset, threads, dict(env_kwargs))
        settings: dict[str, Any] = self.config.to_dict()
        self.turbulence = str(settings["turbulence"])
        self.control_rate = float(settings["control_rate"])
        # With domain randomization each reset's info also carries the env's plant draw.
        self.randomized = settings["randomize"] is not None
        n = int(num_envs)
        self.n = n
        self.max_episode_steps = None if max_episode_steps is None else int(max_episode_steps)
        self.core = _core.LandingBatch(self.config, n, self.max_episode_steps, autoreset, int(threads))
        d, w = len(_core.OBSERVATION_FIELDS), len(_core.WIND_FIGURES)
        self.actions = np.zeros((n, _N_ACTIONS), dtype=np.float64)
        self.seeds = np.zeros(n, dtype=np.uint64)
        self.obs = np.zeros((n, d), dtype=np.float32)
        self.rewards = np.zeros(n, dtype=np.float64)
        # terminated, truncated and reset as rows of one array: one count tells whether
        # anything ended or reset (on most steps nothing did, and there is nothing to do).
        self.flags = np.zeros((3, n), dtype=np.bool_)
        self.terminated, self.truncated, self.reset_mask = self.flags
        self.eventful = False
        self.final_obs = np.zeros((n, d), dtype=np.float32)
        self.codes = np.zeros((n, 2), dtype=np.uint8)
        self.info = np.zeros((n, len(_core.END_FIGURES) + w), dtype=np.float64)
        self.wind = np.zeros((n, w), dtype=np.float64)
        self.reset_wind = np.zeros((n, w), dtype=np.float64)
        self.generators: list[np.random.Generator | None] = [None] * n
        self.np_seeds: list[int | None] = [None] * n
        self.started = False
        # Each env's current episode: its seed, and its actions are history[starts[i]:, i].
        self.episode_seeds = np.zeros(n, dtype=np.uint64)
        self.history: list[npt.NDArray[np.float64]] = []
        self.starts = np.zeros(n, dtype=np.int64)
        self._single: _core.LandingTask | None = None

    def seed_list(self, seed: int | Sequence[int | None] | None) -> list[int | None]:
        if seed is None:
            return [None] * self.n
        if isinstance(seed, (int, np.integer)):
            return [int(seed) + i for i in range(self.n)]
        seeds = [None if s is None else int(s) for s in seed]
        if len(seeds) != self.n:
            raise ValueError(f"expected {self.n} seeds, got {len(seeds)}")
        return seeds

    def reset(self, seeds: list[int | None], mask: npt.NDArray[np.bool_] | None) -> None:
        """Resets the envs in ``mask`` (all when None); a None seed continues the env's stream.

        The first reset must reset every env: a partial one raises ``ResetNeededError`` (and
        changes nothing), as the envs left out could not be stepped."""
        if mask is not None and not self.started and not mask.all():
            never = np.flatnonzero(~mask).tolist()
            raise ResetNeededError(
                f"reset_mask leaves envs {never} that were never reset: the first reset must reset every env"
            )
        idx = self._indices(mask)
        for i in idx:
            if seeds[i] is not None or self.generators[i] is None:
                self.generators[i], self.np_seeds[i] = seeding.np_random(seeds[i])
            self.seeds[i] = draw_seed(self._generator(i))
        with core_calls:
            self.core.reset(self.seeds, self.obs, self.wind, mask)
        self.episode_seeds[idx] = self.seeds[idx]
        self.starts[idx] = len(self.history)
        self._trim()
        # The reset envs did not end in the last step (for end_columns).
        self.flags[:, idx] = False
        # Pre-draw the seed of each env's next (automatic) reset.
        for i in idx:
            self.seeds[i] = draw_seed(self._generator(i))
        self.started = True

    def _indices(self, mask: npt.NDArray[np.bool_] | None) -> list[int]:
        return list(range(self.n)) if mask is None else [int(i) for i in np.flatnonzero(mask)]

    def _generator(self, i: int) -> np.random.Generator:
        g = self.generators[i]
        if g is None:
            # As Env.np_random: seeded from the OS on first use (a later unseeded reset continues it).
            g, self.np_seeds[i] = seeding.np_random()
            self.generators[i] = g
        return g

    def _trim(self) -> None:
        """Drops the history rows older than every env's current episode."""
        base = int(self.starts.min())
        if base:
            del self.history[:base]
            self.starts -= base

    def step(self, actions: Any) -> None:
        as_actions(actions, self.actions.shape, self.actions)
        # Before the first reset, the core raises ResetNeeded.
        try:
            events = self._core_step(self.actions)
        except _core.ResetNeeded as e:
            raise reset_needed(e) from e
        self.history.append(self.actions.copy())
        self.eventful = events > 0
        if self.eventful:
            # Env by env: a step resets few of them.
            reset = self.reset_mask.nonzero()[0].tolist()
            for i in reset:
                self.episode_seeds[i] = self.seeds[i]
                self.starts[i] = len(self.history)
                self.seeds[i] = draw_seed(self._generator(i))
            if reset:
                self._trim()

    def _core_step(self, actions: npt.NDArray[np.float64]) -> int:
        return self.core.step(
            actions,
            self.seeds,
            self.obs,
            self.rewards,
            self.terminated,
            self.truncated,
            self.reset_mask,
            self.final_obs,
            self.codes,
            self.info,
            self.reset_wind,
        )

    # -- pickling ------------------------------------------------------------------------
    _BUFFERS = ("actions", "seeds", "obs", "rewards", "flags", "final_obs", "codes", "info", "wind", "reset_wind")
    _REBUILT = ("core", "config", "_single", "terminated", "truncated", "reset_mask", "history", *_BUFFERS)

    def __getstate__(self) -> dict[str, Any]:
        state = {k: v for k, v in self.__dict__.items() if k not in self._REBUILT}
        state["buffers"] = {k: getattr(self, k) for k in self._BUFFERS}
        state["history"] = np.array(self.history, dtype=np.float64).reshape(-1, self.n, _N_ACTIONS)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(*state["args"])  # type: ignore[misc]
        buffers, history = state.pop("buffers"), state.pop("history")
        self.__dict__.update(state)
        if self.started:
            self._replay(history)
        # What the last step returned (and the pre-drawn seeds), as the original had them.
        for name, value in buffers.items():
            getattr(self, name)[...] = value
        self.history = list(history)

    def _replay(self, history: npt.NDArray[np.float64]) -> None:
        """Rebuilds every env's episode in the core: all envs reset with their episodes'
        seeds, then ``history`` stepped row by row; an env whose episode began later
        steps zeros until then (where that leads does not matter: it is reset with its
        seed at its start). Bit-identical to the original: each env's last reset and the
        actions since are the same, and an env's step depends on nothing else."""
        with core_calls:
            self.core.reset(self.episode_seeds, self.obs, self.wind, None)
            for t, row in enumerate(history):
                if t:
                    self._reset_starting(t)
                self._core_step(np.where((self.starts <= t)[:, None], row, 0.0))
            if len(history):
                self._reset_starting(len(history))

    def _reset_starting(self, t: int) -> None:
        mask = self.starts == t
        if mask.any():
            self.core.reset(self.episode_seeds, self.obs, self.wind, mask)

    # -- the envs' attributes (get_attr / set_attr) ----------------------------------------
    def env_attr(self, i: int, name: str) -> Any:
        """Attribute ``name`` of env ``i`` as a single ``ZagiLandingEnv`` would have it."""
        self._check_index(i)
        if name == "np_random":
            return self._generator(i)
        if name == "np_random_seed":
            self._generator(i)
            return self.np_seeds[i]
        getter = _ENV_ATTRS.get(name)
        if getter is None:
            raise AttributeError(
                f"the native batch's envs have no attribute {name!r}; they have "
                f"{', '.join(sorted([*_ENV_ATTRS, 'np_random', 'np_random_seed']))}"
            )
        return getter(self)

    def set_env_attr(self, i: int, name: str, value: Any) -> None:
        """Sets env ``i``'s ``np_random``, the only attribute of the batch's envs that can
        change (their task is the batch's)."""
        self._check_index(i)
        check_settable(name)
        if not isinstance(value, np.random.Generator):
            raise ValueError(f"np_random must be a numpy Generator, got {type(value).__name__}")
        self.generators[i], self.np_seeds[i] = value, -1  # as Env.np_random's setter

    def _check_index(self, i: int) -> None:
        if not 0 <= i < self.n:
            raise IndexError(f"env index {i} out of range for {self.n} envs")

    def single_task(self) -> _core.LandingTask:
        """A single task of the batch's settings (for glide_path, stall_speed, trim_action)."""
        if self._single is None:
            self._single = _core.LandingTask(self.config)
        return self._single

    def step_info(self) -> dict[str, Any]:
        """Gymnasium's dict-of-arrays info of the last step, as N single envs' infos batched:
        the end record for envs that terminated, the new episode's wind for envs that were
        reset (masks ``_name``); nothing for a truncation (a single env's ``TimeLimit`` adds
        nothing: ``end_columns`` has its record); empty when nothing terminated or reset.

        Built env by env from the few that terminated or reset (a step of 256 envs near the
        trim has about one): a handful of scalar writes each, where whole-array indexing
        cost a fixed ~40 µs a step, 8 % of a step of 256 envs on one thread."""
        if not self.eventful:
            return {}
        ended_envs = self.terminated.nonzero()[0].tolist()
        reset_envs = self.reset_mask.nonzero()[0].tolist()
        if not ended_envs and not reset_envs:
            return {}
        n = self.n
        # An env either terminated or was reset in one step: its wind is its episode's.
        has_wind = self.terminated | self.reset_mask
        # One row per figure, END_FIGURES then WIND_FIGURES, one column per env (zero where
        # there is no record); the rows are the info's arrays, each contiguous.
        figures = np.zeros((self.info.shape[1], n))
        for i in reset_envs:
            figures[_N_END:, i] = self.reset_wind[i]
        info: dict[str, Any] = {}
        if ended_envs:
            # Empty object arrays hold None.
            outcome, reason = np.empty(n, dtype=object), np.empty(n, dtype=object)
            touchdown, success, good = (np.zeros(n, dtype=np.bool_) for _ in range(3))
            for i in ended_envs:
                figures[:, i] = self.info[i]
                o, r = self.codes[i].tolist()
                outcome[i], reason[i] = _OUTCOMES[o], _REASONS[r]
                touchdown[i] = _TOUCHDOWN_OUTCOME[o] or _TOUCHDOWN_REASON[r]
                success[i], good[i] = _SUCCESS_OUTCOME[o], _GOOD_OUTCOME[o]
            info.update(outcome=outcome, reason=reason, touchdown=touchdown, success=success, good_landing=good)
            info.update(zip(_core.END_FIGURES, figures[:_N_END]))
            info.update(dict.fromkeys(_END_MASKS, self.terminated.copy()))
        for name, values in zip(_core.WIND_FIGURES, figures[_N_END:]):
            info[name] = values
            info[f"_{name}"] = has_wind
        turbulence = np.empty(n, dtype=object)
        turbulence[has_wind] = self.turbulence
        info["turbulence"] = turbulence
        info["_turbulence"] = has_wind
        if self.randomized and reset_envs:
            merge_variations(info, self.variations(reset_envs), np.asarray(reset_envs, dtype=np.intp), n)
        return info

    def end_columns(self, idx: npt.NDArray[np.intp]) -> dict[str, npt.NDArray[Any]]:
        """The end records of envs ``idx`` as columns (one value per env in ``idx``)."""
        codes = self.codes[idx]
        touchdown, success, good = _end_flags(codes)
        columns: dict[str, npt.NDArray[Any]] = {
            "outcome": _OUTCOMES[codes[:, 0]],
            "reason": _REASONS[codes[:, 1]],
            "touchdown": touchdown,
            "success": success,
            "good_landing": good,
        }
        names = list(_core.END_FIGURES) + list(_core.WIND_FIGURES)
        for k, name in enumerate(names):
            columns[name] = self.info[idx, k]
        columns["turbulence"] = np.full(len(idx), self.turbulence, dtype=object)
        return columns

    def variations(self, idx: Iterable[int]) -> list[dict[str, Any]]:
        """The plant draws of envs ``idx`` (with ``randomize``), one dict per env, as a
        single env's ``info["plant_variation"]``."""
        return [self.core.plant_variation(int(i)) or {} for i in idx]

    def wind_columns(self, idx: npt.NDArray[np.intp], wind: npt.NDArray[np.float64]) -> dict[str, npt.NDArray[Any]]:
        columns: dict[str, npt.NDArray[Any]] = {name: wind[idx, k] for k, name in enumerate(_core.WIND_FIGURES)}
        columns["turbulence"] = np.full(len(idx), self.turbulence, dtype=object)
        return columns


def _env_spec(b: NativeBatch) -> Any:
    """A batch env's spec: the registration's, with the batch's keyword arguments and time limit."""
    return dataclasses.replace(gym.spec("ZagiLanding-v0"), kwargs=dict(b.args[4]), max_episode_steps=b.max_episode_steps)


#: The attributes that every env of a batch has, as a single ZagiLandingEnv has them (the
#: batch's envs share one task; ``np_random`` and ``np_random_seed`` are each env's own).
_ENV_ATTRS: dict[str, Callable[[NativeBatch], Any]] = {
    "task_config": lambda b: b.config,
    "render_mode": lambda b: None,
    "spec": _env_spec,
    # The batch's envs do not render.
    "metadata": lambda b: {"render_modes": [], "render_fps": b.control_rate},
    "observation_space": lambda b: observation_space(),
    "action_space": lambda b: action_space(),
    "glide_path": lambda b: b.single_task().glide_path,
    "stall_speed": lambda b: b.single_task().stall_speed,
    "trim_action": lambda b: b.single_task().trim_action,
}


def check_settable(name: str) -> None:
    """AttributeError unless ``name`` is ``np_random``: the rest is the batch's task, which
    setting one env's attribute could not change (silently ignoring it would mislead)."""
    if name != "np_random":
        raise AttributeError(
            f"cannot set {name!r} on the native batch's envs: only np_random can be set "
            "(the task's settings are the batch's: make a new env to change them)"
        )


def merge_info(info: dict[str, Any], columns: dict[str, npt.NDArray[Any]], idx: npt.NDArray[np.intp], n: int) -> None:
    """Adds per-env columns for envs ``idx`` in Gymnasium's dict-of-arrays form (with the
    ``_name`` masks)."""
    for name, values in columns.items():
        if name not in info:
            dtype = values.dtype if values.dtype != object else object
            info[name] = np.full(n, None, dtype=object) if dtype is object else np.zeros(n, dtype=dtype)
            info[f"_{name}"] = np.zeros(n, dtype=np.bool_)
        info[name][idx] = values
        info[f"_{name}"][idx] = True


def merge_variations(info: dict[str, Any], rows: list[dict[str, Any]], idx: npt.NDArray[np.intp], n: int) -> None:
    """Adds the plant draws of envs ``idx`` as ``SyncVectorEnv`` nests a dict-valued info:
    ``info["plant_variation"]`` a dict of per-env arrays with their masks, and its own mask
    ``info["_plant_variation"]``."""
    nested = info.setdefault("plant_variation", {})
    merge_info(nested, {name: np.array([row[name] for row in rows]) for name in rows[0]}, idx, n)
    mask = info.setdefault("_plant_variation", np.zeros(n, dtype=np.bool_))
    mask[idx] = True
