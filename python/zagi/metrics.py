"""The figures that score landings, each defined once: success and good-landing rates with
their 95 % Wilson interval, control effort and control variation, and the distribution
figures of one quantity over episodes.

- rate: the share of true flags (``info["success"]``, ``info["good_landing"]``, ...) over
  the episodes; NaN for no episode.
- Wilson score interval of a rate (``wilson_interval``): the 95 % interval (z = 1.959964)
  of k successes in n episodes; it stays inside [0, 1] and is not empty at 0 or n of n.
- control effort: the RMS over an episode's steps and the three channels of the command in
  physical fractions (elevator and aileron in [-1, 1] of full throw, throttle in [0, 1]);
- control variation: the mean over steps (from the second: the first has no previous
  command of the policy's own) and channels of |u_k - u_{k-1}| in the same units;
- the dither signature (``DitherSignature``): the 95th percentile of the *commanded*
  elevon rate (deg/s, from consecutive actions; servos deliver at most their rate limit)
  and the mean of p·q (rad²/s², from the observation), the product that drives the
  inertial yaw coupling Γ7·p·q a pumping policy lives on;
- distribution figures (``distribution``): n, mean, std, 5th/50th/95th percentiles and the
  mean and 95th percentile of the magnitude; None where there is no value.
- across training seeds (``zagi sweep``), as Agarwal et al. 2021 ("Deep RL at the edge of
  the statistical precipice") recommend: the interquartile mean (``iqm``: the mean of the
  middle half of the runs, ``floor(n / 4)`` cut from each end, as ``scipy.stats.trim_mean``
  with 0.25 and rliable compute it) and its 95 % percentile-bootstrap interval
  (``bootstrap_interval``: the runs resampled with replacement, a seeded generator, so the
  interval repeats).

Only numpy and the core's action layout are needed here.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from zagi import _core

__all__ = [
    "BOOTSTRAP_REPS",
    "FALL_WINDOW",
    "Z95",
    "bootstrap_interval",
    "ControlTally",
    "DitherSignature",
    "SideslipSignature",
    "command_units",
    "control_effort",
    "control_variation",
    "count",
    "distribution",
    "format_rate",
    "rate_interval",
    "iqm",
    "rate",
    "smoothed_fall",
    "wilson_interval",
]

#: The two-sided 95 % quantile of the standard normal distribution.
Z95 = 1.959964

_THROTTLE = _core.ACTION_NAMES.index("delta_t")
_N_ACTIONS = len(_core.ACTION_NAMES)
_FIELDS = {f[0]: f for f in _core.OBSERVATION_FIELDS}
_OBS_INDEX = {name: i for i, name in enumerate(_FIELDS)}


def _observed(obs: npt.NDArray[np.float32], name: str) -> npt.NDArray[np.float64]:
    """One field of a batch of observations in its units (the observation's scaling undone)."""
    _, offset, scale = _FIELDS[name][:3]
    return obs[:, _OBS_INDEX[name]].astype(np.float64) * scale + offset


class DitherSignature:
    """Commanded elevon rates and p·q of a batch of episodes, step by step: pass it as
    ``zagi.rollout.run_episodes``' ``on_step``, then read ``elevon_rate_p95`` and
    ``mean_pq``."""

    def __init__(self, task: dict[str, Any]) -> None:
        """``task``: the episodes' task settings (``LandingTaskConfig.to_dict()``), whose
        airframe's elevon limit and control rate turn actions into elevon rates."""
        self.previous: npt.NDArray[np.float64] | None = None
        self.rates: list[npt.NDArray[np.float64]] = []
        self.pq: list[npt.NDArray[np.float64]] = []
        self.scale = 2.0 * float(task["airframe"].to_dict()["elevon_limit"])  # the action's full throw, rad
        self.dt = 1.0 / float(task["control_rate"])

    def __call__(self, actions: Any, obs: npt.NDArray[np.float32], live: npt.NDArray[np.bool_]) -> None:
        a = np.clip(np.asarray(actions, dtype=np.float64), -1.0, 1.0)
        de, da = a[:, 0] * self.scale, a[:, 1] * self.scale
        elevons = np.stack([0.5 * (de - da), 0.5 * (de + da)], axis=1)
        if self.previous is not None:
            rate = np.abs(elevons - self.previous)[live] / self.dt
            self.rates.append(np.degrees(rate).ravel())
        self.previous = elevons
        self.pq.append(_observed(obs, "p")[live] * _observed(obs, "q")[live])

    @property
    def elevon_rate_p95(self) -> float:
        """The 95th percentile of the commanded elevon rate, deg/s; NaN before two steps."""
        return float(np.percentile(np.concatenate(self.rates), 95)) if self.rates else math.nan

    @property
    def mean_pq(self) -> float:
        """The mean of p·q over the live steps, rad²/s²; NaN before a step."""
        return float(np.mean(np.concatenate(self.pq))) if self.pq else math.nan


class SideslipSignature:
    """|β| of a batch of episodes from the observation (the estimate behind typical
    sensors), step by step: pass it as ``zagi.rollout.run_episodes``' ``on_step``, then read
    each episode's largest |β| (``max_deg``) and the share of the flown steps past an angle
    (``share_past``)."""

    def __init__(self) -> None:
        self.largest: npt.NDArray[np.float64] | None = None
        self.steps: list[npt.NDArray[np.float64]] = []

    def __call__(self, actions: Any, obs: npt.NDArray[np.float32], live: npt.NDArray[np.bool_]) -> None:
        beta = np.abs(_observed(obs, "beta"))
        if self.largest is None:
            self.largest = np.zeros(len(beta))
        self.largest[live] = np.maximum(self.largest[live], beta[live])
        self.steps.append(beta[live])

    @property
    def max_deg(self) -> npt.NDArray[np.float64]:
        """Each episode's largest |β|, deg (empty before a step)."""
        return np.degrees(self.largest) if self.largest is not None else np.zeros(0)

    def share_past(self, degrees: float) -> float:
        """The share of the live steps with |β| past ``degrees``; NaN before a step."""
        flown = np.concatenate(self.steps) if self.steps else np.zeros(0)
        return float(np.mean(flown > math.radians(degrees))) if flown.size else math.nan


# -- rates ------------------------------------------------------------------------------------
def rate(flags: npt.ArrayLike) -> float:
    """The share of true ``flags`` (one per episode); NaN for none."""
    values = np.asarray(flags)
    return float(np.mean(values)) if values.size else math.nan


def count(share: float, n: int) -> int:
    """The count behind a rate ``share`` of ``n`` episodes (a rate is k / n)."""
    return int(round(share * n))


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval (lo, hi) of ``successes`` in ``n`` trials, 95 % by default.

    ``ValueError`` unless n >= 1, 0 <= successes <= n (integers) and z > 0.
    """
    for name, value in (("successes", successes), ("n", n)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise ValueError(f"{name} must be an integer, got {value!r}")
    if n < 1:
        raise ValueError(f"n must be at least 1, got {n}")
    if not 0 <= successes <= n:
        raise ValueError(f"successes must be in [0, n = {n}], got {successes}")
    if not (math.isfinite(z) and z > 0):
        raise ValueError(f"z must be a positive number, got {z!r}")
    p = successes / n
    z2 = z * z
    denominator = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / denominator
    half = z / denominator * math.sqrt(p * (1.0 - p) / n + z2 / (4 * n * n))
    lo = 0.0 if successes == 0 else max(centre - half, 0.0)
    hi = 1.0 if successes == n else min(centre + half, 1.0)
    return lo, hi


def rate_interval(share: float, n: int) -> list[float]:
    """``[lo, hi]``: the 95 % Wilson interval of a rate ``share`` of ``n`` episodes, as the
    JSON files carry it beside the rate."""
    return list(wilson_interval(count(share, n), n))


def format_rate(successes: int, n: int) -> str:
    """``"84% (76–90)"``: the rate and its 95 % Wilson interval in percent."""
    lo, hi = wilson_interval(successes, n)
    return f"{successes / n:.0%} ({100 * lo:.0f}–{100 * hi:.0f})"


# -- control effort and variation -------------------------------------------------------------
def command_units(actions: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Normalized actions (n, 3), clipped, as physical fractions: elevator and aileron in
    [-1, 1] of full throw, throttle (a + 1) / 2 in [0, 1]."""
    u = np.clip(actions, -1.0, 1.0)
    u[:, _THROTTLE] = (u[:, _THROTTLE] + 1.0) / 2.0
    return u


class ControlTally:
    """Control effort and variation of n episodes flown side by side, step by step.

    ``add(actions, live)`` after each step with the n actions sent and the mask of the
    episodes still running (the others' commands are not counted); ``effort(steps)`` and
    ``variation(steps)`` with each episode's step count once all have ended.
    """

    def __init__(self, n: int) -> None:
        self.n = n
        self._sum_sq = np.zeros(n)
        self._sum_delta = np.zeros(n)
        self._previous: npt.NDArray[np.float64] | None = None

    def add(self, actions: Any, live: npt.NDArray[np.bool_]) -> None:
        """Counts one step's actions (float32 as sent, n x 3) of the ``live`` episodes."""
        u = command_units(np.asarray(actions, dtype=np.float32).astype(np.float64).reshape(self.n, _N_ACTIONS))
        self._sum_sq[live] += (u[live] ** 2).mean(axis=1)
        if self._previous is not None:
            self._sum_delta[live] += np.abs(u[live] - self._previous[live]).mean(axis=1)
        self._previous = u

    def effort(self, steps: npt.NDArray[np.int64]) -> npt.NDArray[np.float64]:
        """RMS of the command over each episode's ``steps`` and the channels."""
        return np.sqrt(self._sum_sq / np.maximum(steps, 1))

    def variation(self, steps: npt.NDArray[np.int64]) -> npt.NDArray[np.float64]:
        """Mean |u_k - u_{k-1}| over each episode's steps from the second and the channels."""
        return self._sum_delta / np.maximum(steps - 1, 1)


def control_effort(actions: npt.ArrayLike) -> float:
    """Control effort of one episode's normalized actions (steps, 3): the same figure, bit
    for bit, as ``ControlTally`` (whose sums run step by step, as ``np.cumsum`` does)."""
    u = _episode_units(actions)
    total = np.cumsum((u**2).mean(axis=1))[-1] if len(u) else 0.0
    return float(np.sqrt(total / max(len(u), 1)))


def control_variation(actions: npt.ArrayLike) -> float:
    """Control variation of one episode's normalized actions (steps, 3), as ``ControlTally``."""
    u = _episode_units(actions)
    total = np.cumsum(np.abs(u[1:] - u[:-1]).mean(axis=1))[-1] if len(u) > 1 else 0.0
    return float(total / max(len(u) - 1, 1))


def _episode_units(actions: npt.ArrayLike) -> npt.NDArray[np.float64]:
    return command_units(np.asarray(actions, dtype=np.float32).astype(np.float64).reshape(-1, _N_ACTIONS))


# -- distributions ----------------------------------------------------------------------------
def distribution(values: npt.ArrayLike) -> dict[str, float | int | None]:
    """Distribution figures of one quantity over episodes; None where there is no value."""
    v = np.asarray(values, dtype=np.float64)
    if v.size == 0:
        return {"n": 0, "mean": None, "std": None, "p5": None, "p50": None, "p95": None, "abs_mean": None, "abs_p95": None}
    p5, p50, p95 = np.percentile(v, [5, 50, 95])
    return {
        "n": int(v.size),
        "mean": float(v.mean()),
        "std": float(v.std()),
        "p5": float(p5),
        "p50": float(p50),
        "p95": float(p95),
        "abs_mean": float(np.abs(v).mean()),
        "abs_p95": float(np.percentile(np.abs(v), 95)),
    }


# -- across training seeds --------------------------------------------------------------------
#: Bootstrap resamples of ``bootstrap_interval`` unless told otherwise.
BOOTSTRAP_REPS = 10_000


def iqm(values: npt.ArrayLike, axis: int = 0) -> Any:
    """The interquartile mean over ``axis`` (the runs): the mean of the sorted values with
    ``floor(n / 4)`` cut from each end (``scipy.stats.trim_mean(values, 0.25, axis)``); NaN
    for no run. A float for 1-D values, else an array."""
    v = np.sort(np.asarray(values, dtype=np.float64), axis=axis)
    n = v.shape[axis]
    if n == 0:
        shape = v.shape[:axis] + v.shape[axis + 1:]
        return math.nan if not shape else np.full(shape, math.nan)
    cut = n // 4
    mean = np.take(v, range(cut, n - cut), axis=axis).mean(axis=axis)
    return float(mean) if np.ndim(mean) == 0 else mean


#: Evaluations averaged by ``smoothed_fall``.
FALL_WINDOW = 5


def smoothed_fall(rates: npt.ArrayLike, window: int = FALL_WINDOW) -> float:
    """How far a learning curve ends below its best: the best mean of ``window`` consecutive
    evaluations minus the mean of the last ``window`` (0 for a curve that ends at its best;
    the whole curve when it is shorter; NaN for none).

    Why not the best evaluation minus the last: each evaluation is a sample (100 landings
    give a binomial σ of 5 points at 50 %), and the best of a run's 40 evaluations is its
    largest sample. For a policy that never changes, at 30-50 % success, the best of 40
    evaluations of 100 landings exceeds the last by about 10 points on average, so that
    figure reports a fall where none happened; this one gives about 4 points for it
    (the mean of 5 evaluations has σ = 2.2 points)."""
    v = np.asarray(rates, dtype=np.float64)
    if v.size == 0:
        return math.nan
    k = max(1, min(int(window), v.size))
    means = np.convolve(v, np.ones(k) / k, mode="valid")
    return float(means.max() - means[-1])


def bootstrap_interval(values: npt.ArrayLike, statistic: Any = iqm, *, confidence: float = 0.95,
                       reps: int = BOOTSTRAP_REPS, seed: int = 0) -> tuple[Any, Any]:
    """The percentile-bootstrap interval (lo, hi) of ``statistic`` over the runs (axis 0 of
    ``values``; further axes, such as the points of a learning curve, are kept): ``reps``
    resamples of the runs with replacement from ``numpy.random.default_rng(seed)``, the
    interval between the (1 - confidence) / 2 and (1 + confidence) / 2 quantiles of the
    statistic. One run gives its own value twice; no run NaN.

    ``statistic(samples, axis)`` reduces the runs' axis. ``ValueError`` unless
    0 < confidence < 1 and reps >= 1.
    """
    if not (math.isfinite(confidence) and 0 < confidence < 1):
        raise ValueError(f"confidence must be in (0, 1), got {confidence!r}")
    if isinstance(reps, bool) or not isinstance(reps, (int, np.integer)) or reps < 1:
        raise ValueError(f"reps must be a positive integer, got {reps!r}")
    v = np.asarray(values, dtype=np.float64)
    n = v.shape[0]
    if n == 0:
        nan = statistic(v, axis=0)
        return nan, nan
    rng = np.random.default_rng(seed)
    samples = v[rng.integers(0, n, size=(reps, n))]  # (reps, n, ...)
    stats = np.asarray(statistic(samples, axis=1))
    lo, hi = np.quantile(stats, [(1 - confidence) / 2, (1 + confidence) / 2], axis=0)
    return (float(lo), float(hi)) if np.ndim(lo) == 0 else (lo, hi)
