"""Flying a policy on seeded landings: one episode per seed, all in one native vector env,
and their per-episode results (:class:`Episodes`).

Episode k is reset with ``seeds[k]``, so the start, the wind and the turbulence of an
episode are the same whoever flies it; what an env does after its first end is ignored.
Per episode this keeps the env's end-of-episode ``info`` (outcome, success, good_landing,
the touchdown figures, the wind), the start, the return, the steps and the control effort
and variation (``zagi.metrics``) of the actions the policy sent.

A grid condition (:class:`Cell`) is a turbulence level and a steady crosswind from the right
(``cell_kwargs`` gives its env keyword arguments).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from zagi import _core
from zagi.env import MAX_EPISODE_STEPS, OBSERVATION_NAMES
from zagi.metrics import ControlTally, rate
from zagi.policies import Policy
from zagi.vector import ZagiLandingVectorEnv

__all__ = ["TOUCHDOWN_FIGURES", "Cell", "Episodes", "cell_kwargs", "run_episodes", "touchdown_values"]

#: Touchdown figures of the episodes that touched down (roll and pitch in degrees).
TOUCHDOWN_FIGURES: tuple[str, ...] = ("sink_rate", "along_track", "lateral", "roll_deg", "pitch_deg", "airspeed")

_OBS = {name: i for i, name in enumerate(OBSERVATION_NAMES)}
_SCALE = np.array([f[2] for f in _core.OBSERVATION_FIELDS], dtype=np.float64)
_OFFSET = np.array([f[1] for f in _core.OBSERVATION_FIELDS], dtype=np.float64)


@dataclass(frozen=True)
class Cell:
    """One condition of a grid: a turbulence level and a steady crosswind (m/s)."""

    turbulence: str
    crosswind: float

    @property
    def label(self) -> str:
        return f"{self.turbulence}, {self.crosswind:g} m/s"


def cell_kwargs(cell: Cell, base: dict[str, Any] | None = None) -> dict[str, Any]:
    """The env keyword arguments of a cell: steady crosswind from the right, its turbulence."""
    return {**(base or {}), "turbulence": cell.turbulence, "wind_speed": float(cell.crosswind), "wind_direction": math.pi / 2}


@dataclass
class Episodes:
    """Per-episode results of one policy on a list of seeds (arrays over the episodes)."""

    seeds: list[int]
    end: dict[str, npt.NDArray[Any]]  # the env's end info: outcome, reason, success, ... figures, wind
    start: npt.NDArray[np.float64]  # (n, 4): x, y, h, va of the first observation
    returns: npt.NDArray[np.float64]
    steps: npt.NDArray[np.int64]
    effort: npt.NDArray[np.float64]
    variation: npt.NDArray[np.float64]
    tracks: list[npt.NDArray[np.float64]] = field(default_factory=list)  # (steps + 1, 3): x, y, h

    def _rate(self, name: str) -> float:
        return rate(self.end[name]) if self.seeds else math.nan

    @property
    def success_rate(self) -> float:
        return self._rate("success")

    @property
    def good_rate(self) -> float:
        return self._rate("good_landing")

    @property
    def touchdown_rate(self) -> float:
        return self._rate("touchdown")


def touchdown_values(e: Episodes) -> dict[str, npt.NDArray[np.float64]]:
    """The ``TOUCHDOWN_FIGURES`` of the episodes that touched down."""
    landed = np.asarray(e.end["touchdown"], dtype=np.bool_)
    return {
        "sink_rate": e.end["sink_rate"][landed],
        "along_track": e.end["along_track"][landed],
        "lateral": e.end["lateral"][landed],
        "roll_deg": np.degrees(e.end["roll"][landed]),
        "pitch_deg": np.degrees(e.end["pitch"][landed]),
        "airspeed": e.end["airspeed"][landed],
    }


def _decode(obs: npt.NDArray[np.float32], names: Sequence[str]) -> npt.NDArray[np.float64]:
    idx = [_OBS[n] for n in names]
    return obs[:, idx].astype(np.float64) * _SCALE[idx] + _OFFSET[idx]


def _record_ends(end: dict[str, npt.NDArray[Any]], records: dict[str, npt.NDArray[Any]], idx: npt.NDArray[np.intp], n: int) -> None:
    """Copies the end records of the envs ``idx`` (one value per env of ``idx``) into the columns ``end``."""
    for name, values in records.items():
        if name not in end:
            end[name] = np.empty(n, dtype=values.dtype)
        end[name][idx] = values


def run_episodes(
    policy: Policy,
    seeds: Sequence[int],
    env_kwargs: dict[str, Any] | None = None,
    *,
    tracks: int = 0,
    max_episode_steps: int = MAX_EPISODE_STEPS,
    deterministic: bool = True,
    on_episode_end: Callable[[int], None] | None = None,
    on_step: Callable[[npt.NDArray[Any], npt.NDArray[np.float32], npt.NDArray[np.bool_]], None] | None = None,
) -> Episodes:
    """Flies one episode per seed (env k reset with ``seeds[k]``), all in one vector env.

    ``tracks``: how many of the first episodes keep their (x, y, h) track.
    ``on_episode_end(n)`` is called after each step in which n episodes ended;
    ``on_step(actions, observations, live)`` after every step with the actions sent, the
    observations they led to and the mask of the episodes that were still running.
    """
    n = len(seeds)
    venv = ZagiLandingVectorEnv(n, max_episode_steps=max_episode_steps, **(env_kwargs or {}))
    obs, _ = venv.reset(seed=[int(s) for s in seeds])
    start = _decode(obs, ("x", "cross_track_error", "h", "va"))
    kept = min(tracks, n)
    track_rows: list[list[npt.NDArray[np.float64]]] = [[row] for row in start[:kept, :3]]
    done = np.zeros(n, dtype=np.bool_)
    episode_start = np.ones(n, dtype=np.bool_)
    returns = np.zeros(n)
    steps = np.zeros(n, dtype=np.int64)
    control = ControlTally(n)
    end: dict[str, npt.NDArray[Any]] = {}
    state: Any = None
    while not done.all():
        actions, state = policy.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)
        episode_start[:] = False
        live = ~done
        control.add(actions, live)
        obs, rewards, terminated, truncated, _ = venv.step(actions)
        if on_step is not None:
            on_step(actions, obs, live)
        returns[live] += rewards[live]
        steps[live] += 1
        for i in range(kept):
            if live[i]:
                track_rows[i].append(_decode(obs[i : i + 1], ("x", "cross_track_error", "h"))[0])
        ended = (terminated | truncated) & live
        if ended.any():
            idx = np.flatnonzero(ended)
            # The records, not info: info has none for a truncation (as a single env's).
            _record_ends(end, venv.end_records(idx), idx, n)
            done |= ended
            if on_episode_end is not None:
                on_episode_end(len(idx))
    return Episodes(
        seeds=[int(s) for s in seeds],
        end=end,
        start=start,
        returns=returns,
        steps=steps,
        effort=control.effort(steps),
        variation=control.variation(steps),
        tracks=[np.array(rows) for rows in track_rows],
    )
