"""PID, LQR and PPO on identical seeded landings over a grid of turbulence and crosswind.

Every policy flies exactly the same episodes: in each cell of the grid the env has the same
keyword arguments and episode k is reset with seed ``seed + k`` for every policy (and, as
common random numbers, in every cell), so the start, the wind and the turbulence of
episode k are the same whoever flies it. One cell is one native vector env of N landings
(``zagi.vector.ZagiLandingVectorEnv``) stepped until each has ended once; what an env does
after its first end is ignored.

A cell's crosswind is a steady wind of that speed from the right (``wind_direction`` =
90 deg), on top of the cell's Dryden turbulence; the other env arguments are the defaults.

Statistics come from the env's end-of-episode ``info`` (outcome, success, good_landing and
the touchdown figures) and from the actions the policy sent:
- success and good-landing rates over all episodes (``reference/landing.md`` criteria);
- touchdown figures (sink rate, along-track and lateral position, roll, pitch, airspeed)
  over the episodes that touched down: mean, std, 5th/50th/95th percentiles and the mean
  and 95th percentile of the magnitude;
- control effort: the RMS over the episode's steps and the three channels of the command
  in physical fractions (elevator and aileron in [-1, 1] of full throw, throttle in [0, 1]);
- control variation: the mean over steps (from the second) and channels of |u_k - u_{k-1}|
  in the same units.

Outputs in ``out``: ``results.json`` (per policy and cell), ``results.md`` (the table),
``episodes.csv`` (one row per policy, cell and episode) and the plots
``touchdowns.png`` (touchdown points on the runway), ``sink_rate.png`` (sink-rate
histograms), ``success_rate.png`` (success and good rates against crosswind) and
``trajectories.png`` (the first few episodes of the grid's first and last cells, side and
top view).
"""

from __future__ import annotations

import csv
import json
import math
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from zagi import _core
from zagi.env import MAX_EPISODE_STEPS, OBSERVATION_NAMES
from zagi.vector import ZagiLandingVectorEnv

__all__ = [
    "CROSSWINDS",
    "POLICIES",
    "TURBULENCE",
    "Cell",
    "Episodes",
    "Policy",
    "cell_kwargs",
    "evaluate",
    "make_policy",
    "run_episodes",
    "summarize",
]

TURBULENCE: tuple[str, ...] = ("none", "light", "moderate")
CROSSWINDS: tuple[float, ...] = (0.0, 2.0, 4.0, 6.0)
POLICIES: tuple[str, ...] = ("pid", "lqr", "ppo")

#: Touchdown figures summarized per cell (roll and pitch in degrees).
TOUCHDOWN_FIGURES: tuple[str, ...] = ("sink_rate", "along_track", "lateral", "roll_deg", "pitch_deg", "airspeed")

_OBS = {name: i for i, name in enumerate(OBSERVATION_NAMES)}
_SCALE = np.array([f[2] for f in _core.OBSERVATION_FIELDS], dtype=np.float64)
_OFFSET = np.array([f[1] for f in _core.OBSERVATION_FIELDS], dtype=np.float64)
_LAST_ACTION = [_OBS["last_delta_e"], _OBS["last_delta_a"], _OBS["last_delta_t"]]


class Policy(Protocol):
    """stable-baselines3's ``predict`` protocol (PidPolicy, LqrPolicy, PpoPolicy, a PPO model)."""

    def predict(
        self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = False
    ) -> tuple[np.ndarray, Any]: ...


@dataclass(frozen=True)
class Cell:
    """One condition of the grid."""

    turbulence: str
    crosswind: float

    @property
    def label(self) -> str:
        return f"{self.turbulence}, {self.crosswind:g} m/s"


@dataclass
class Episodes:
    """Per-episode results of one policy in one cell (arrays over the episodes)."""

    seeds: list[int]
    end: dict[str, npt.NDArray[Any]]  # the env's end info: outcome, reason, success, ... figures, wind
    start: npt.NDArray[np.float64]  # (n, 4): x, y, h, va of the first observation
    returns: npt.NDArray[np.float64]
    steps: npt.NDArray[np.int64]
    effort: npt.NDArray[np.float64]
    variation: npt.NDArray[np.float64]
    tracks: list[npt.NDArray[np.float64]] = field(default_factory=list)  # (steps + 1, 3): x, y, h

    @property
    def success_rate(self) -> float:
        return float(np.mean(self.end["success"])) if self.seeds else math.nan

    @property
    def good_rate(self) -> float:
        return float(np.mean(self.end["good_landing"])) if self.seeds else math.nan


def cell_kwargs(cell: Cell, base: dict[str, Any] | None = None) -> dict[str, Any]:
    """The env keyword arguments of a cell: steady crosswind from the right, its turbulence."""
    return {**(base or {}), "turbulence": cell.turbulence, "wind_speed": float(cell.crosswind), "wind_direction": math.pi / 2}


def _decode(obs: npt.NDArray[np.float32], names: Sequence[str]) -> npt.NDArray[np.float64]:
    idx = [_OBS[n] for n in names]
    return obs[:, idx].astype(np.float64) * _SCALE[idx] + _OFFSET[idx]


def _command_units(actions: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Clipped normalized actions as physical fractions: throttle (a + 1) / 2 in [0, 1]."""
    u = np.clip(actions, -1.0, 1.0)
    u[:, 2] = (u[:, 2] + 1.0) / 2.0
    return u


def run_episodes(
    policy: Policy,
    seeds: Sequence[int],
    env_kwargs: dict[str, Any] | None = None,
    *,
    tracks: int = 0,
    max_episode_steps: int = MAX_EPISODE_STEPS,
    deterministic: bool = True,
    on_episode_end: Callable[[int], None] | None = None,
) -> Episodes:
    """Flies one episode per seed (env k reset with ``seeds[k]``), all in one vector env.

    ``tracks``: how many of the first episodes keep their (x, y, h) track.
    ``on_episode_end(n)`` is called after each step in which n episodes ended.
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
    sum_sq = np.zeros(n)
    sum_delta = np.zeros(n)
    previous: npt.NDArray[np.float64] | None = None
    end: dict[str, npt.NDArray[Any]] = {}
    state: Any = None
    while not done.all():
        actions, state = policy.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)
        episode_start[:] = False
        u = _command_units(np.asarray(actions, dtype=np.float32).astype(np.float64).reshape(n, 3))
        live = ~done
        sum_sq[live] += (u[live] ** 2).mean(axis=1)
        if previous is not None:
            sum_delta[live] += np.abs(u[live] - previous[live]).mean(axis=1)
        previous = u
        obs, rewards, terminated, truncated, info = venv.step(actions)
        returns[live] += rewards[live]
        steps[live] += 1
        for i in range(kept):
            if live[i]:
                track_rows[i].append(_decode(obs[i : i + 1], ("x", "cross_track_error", "h"))[0])
        ended = (terminated | truncated) & live
        if ended.any():
            idx = np.flatnonzero(ended)
            for name, values in info.items():
                if name.startswith("_"):
                    continue
                if name not in end:
                    end[name] = np.empty(n, dtype=np.asarray(values).dtype)
                end[name][idx] = np.asarray(values)[idx]
            done |= ended
            if on_episode_end is not None:
                on_episode_end(len(idx))
    # The first step has no previous command of the policy's own: variation from the second.
    variation = sum_delta / np.maximum(steps - 1, 1)
    return Episodes(
        seeds=[int(s) for s in seeds],
        end=end,
        start=start,
        returns=returns,
        steps=steps,
        effort=np.sqrt(sum_sq / np.maximum(steps, 1)),
        variation=variation,
        tracks=[np.array(rows) for rows in track_rows],
    )


def _stats(values: npt.NDArray[np.float64]) -> dict[str, float | int | None]:
    """Distribution figures of one quantity; None where there is no value."""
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


def _touchdown_values(e: Episodes) -> dict[str, npt.NDArray[np.float64]]:
    landed = np.asarray(e.end["touchdown"], dtype=np.bool_)
    return {
        "sink_rate": e.end["sink_rate"][landed],
        "along_track": e.end["along_track"][landed],
        "lateral": e.end["lateral"][landed],
        "roll_deg": np.degrees(e.end["roll"][landed]),
        "pitch_deg": np.degrees(e.end["pitch"][landed]),
        "airspeed": e.end["airspeed"][landed],
    }


def summarize(e: Episodes) -> dict[str, Any]:
    """The JSON record of one policy in one cell."""
    touchdown = _touchdown_values(e)
    return {
        "episodes": len(e.seeds),
        "success_rate": e.success_rate,
        "good_rate": e.good_rate,
        "touchdown_rate": float(np.mean(e.end["touchdown"])),
        "outcomes": dict(sorted(Counter(str(o) for o in e.end["outcome"]).items())),
        "reasons": dict(sorted(Counter(str(r) for r in e.end["reason"]).items())),
        "touchdown": {name: _stats(values) for name, values in touchdown.items()},
        "control_effort": _stats(e.effort),
        "control_variation": _stats(e.variation),
        "return": _stats(e.returns),
        "steps": _stats(e.steps.astype(np.float64)),
    }


def make_policy(name: str, env_kwargs: dict[str, Any], model: Path | None = None) -> Policy:
    """``pid`` and ``lqr`` designed for the cell's task; ``ppo`` loaded from ``model``."""
    from zagi.policies import LqrPolicy, PidPolicy

    if name == "pid":
        return PidPolicy(**env_kwargs)
    if name == "lqr":
        return LqrPolicy(**env_kwargs)
    if name == "ppo":
        from zagi.train import SHIPPED_MODEL, PpoPolicy

        return PpoPolicy.load(SHIPPED_MODEL if model is None else model)
    raise ValueError(f"policies: unknown policy {name!r}; expected one of {', '.join(POLICIES)}")


def evaluate(
    out: Path,
    *,
    policies: Sequence[str] = POLICIES,
    turbulence: Sequence[str] = TURBULENCE,
    crosswinds: Sequence[float] = CROSSWINDS,
    episodes: int = 100,
    seed: int = 0,
    model: Path | None = None,
    tracks: int = 3,
    progress: bool = True,
) -> dict[str, Any]:
    """Runs the grid, writes the JSON, Markdown table, CSV and plots to ``out`` and returns
    the JSON document."""
    policies = list(policies)
    if not policies:
        raise ValueError("policies: give at least one of " + ", ".join(POLICIES))
    for name in policies:
        if name not in POLICIES:
            raise ValueError(f"policies: unknown policy {name!r}; expected one of {', '.join(POLICIES)}")
    if len(set(policies)) != len(policies):
        raise ValueError(f"policies: each policy once, got {','.join(policies)}")
    for level in turbulence:
        if level not in ("none", "light", "moderate", "severe"):
            raise ValueError(f"turbulence: expected none, light, moderate or severe, got {level!r}")
    for w in crosswinds:
        if not math.isfinite(w) or w < 0:
            raise ValueError(f"crosswind: expected a speed >= 0 m/s, got {w!r}")
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"episodes: expected a positive integer, got {episodes!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed: expected a non-negative integer, got {seed!r}")
    if isinstance(tracks, bool) or not isinstance(tracks, int) or tracks < 0:
        raise ValueError(f"trajectories: expected a non-negative integer, got {tracks!r}")
    if "ppo" in policies:
        from zagi.train import SHIPPED_MODEL, check_model_dir

        check_model_dir(SHIPPED_MODEL if model is None else model)

    cells = [Cell(t, float(w)) for t in turbulence for w in crosswinds]
    seeds = list(range(seed, seed + episodes))
    results: dict[str, dict[Cell, Episodes]] = {p: {} for p in policies}
    from tqdm import tqdm  # type: ignore[import-untyped, unused-ignore]

    # The autopilots are designed for each cell's task; the learned policy is loaded once.
    ppo = make_policy("ppo", {}, model) if "ppo" in policies else None
    with tqdm(total=len(policies) * len(cells) * episodes, unit="ep", desc="evaluate", disable=not progress) as bar:
        for cell in cells:
            kwargs = cell_kwargs(cell)
            for name in policies:
                bar.set_postfix_str(f"{name}: {cell.label}")
                policy = ppo if name == "ppo" and ppo is not None else make_policy(name, kwargs, model)
                results[name][cell] = run_episodes(policy, seeds, kwargs, tracks=tracks, on_episode_end=bar.update)

    document = _document(results, cells, seeds, policies, model)
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(json.dumps(document, indent=1, allow_nan=False) + "\n")
    (out / "results.md").write_text(markdown_table(document))
    _write_episodes_csv(out / "episodes.csv", results, cells)
    plot_touchdowns(out / "touchdowns.png", results)
    plot_sink_rates(out / "sink_rate.png", results, cells)
    plot_success_rates(out / "success_rate.png", document)
    # The calmest and the hardest condition of the grid (its first and last cells).
    plot_trajectories(out / "trajectories.png", results, list(dict.fromkeys([cells[0], cells[-1]])))
    return document


def _document(
    results: dict[str, dict[Cell, Episodes]], cells: list[Cell], seeds: list[int], policies: list[str], model: Path | None
) -> dict[str, Any]:
    def clean(value: Any) -> Any:
        # JSON has no NaN: a figure that cannot be computed is null.
        if isinstance(value, float) and not math.isfinite(value):
            return None
        if isinstance(value, dict):
            return {k: clean(v) for k, v in value.items()}
        return value

    return {
        "episodes_per_cell": len(seeds),
        "seeds": seeds,
        "policies": policies,
        "model": _model_record(model) if "ppo" in policies else None,
        "conditions": {
            "turbulence": list(dict.fromkeys(c.turbulence for c in cells)),
            "crosswind": list(dict.fromkeys(c.crosswind for c in cells)),
            "wind_direction_deg": 90.0,
        },
        "units": {
            "sink_rate": "m/s",
            "along_track": "m",
            "lateral": "m",
            "roll_deg": "deg",
            "pitch_deg": "deg",
            "airspeed": "m/s",
            "control_effort": "RMS of the command (elevator, aileron in [-1, 1]; throttle in [0, 1])",
            "control_variation": "mean |u_k - u_(k-1)| per control step, same units",
        },
        "cells": [
            {
                "turbulence": c.turbulence,
                "crosswind": c.crosswind,
                "policies": {p: clean(summarize(results[p][c])) for p in policies},
            }
            for c in cells
        ],
    }


def _model_record(model: Path | None) -> dict[str, Any]:
    """Where the PPO model came from and, if recorded, how long it trained."""
    from zagi.train import SHIPPED_MODEL

    path = SHIPPED_MODEL if model is None else Path(model)
    # Relative to the repository for the shipped model, so that results do not name a machine.
    shown = "agents/ppo_zagi_landing" if model is None else str(path)
    record: dict[str, Any] = {"path": shown}
    training = path / "training.json"
    if training.is_file():
        data = json.loads(training.read_text())
        record.update({k: data.get(k) for k in ("timesteps", "wall_time_s", "command")})
        # The steps the kept model (the best evaluated, or the last) had trained for.
        record["kept"] = data.get("kept")
    return record


def _fmt(value: float | None, digits: int = 2) -> str:
    return "–" if value is None else f"{value:.{digits}f}"


def markdown_table(document: dict[str, Any]) -> str:
    """The results table: one row per cell and policy."""
    header = (
        "| turbulence | crosswind (m/s) | policy | success | good | sink mean (m/s) | sink p95 (m/s) "
        "| along-track mean ± std (m) | lateral mean ± std (m) | \\|roll\\| p95 (deg) | pitch p5…p95 (deg) "
        "| effort | variation |"
    )
    lines = [header, "|" + "---|" * 13]
    for cell in document["cells"]:
        for name, r in cell["policies"].items():
            td = r["touchdown"]
            along, lateral, roll, pitch = td["along_track"], td["lateral"], td["roll_deg"], td["pitch_deg"]
            lines.append(
                f"| {cell['turbulence']} | {cell['crosswind']:g} | {name} | {r['success_rate']:.0%} | {r['good_rate']:.0%} "
                f"| {_fmt(td['sink_rate']['mean'])} | {_fmt(td['sink_rate']['p95'])} "
                f"| {_fmt(along['mean'], 1)} ± {_fmt(along['std'], 1)} | {_fmt(lateral['mean'])} ± {_fmt(lateral['std'])} "
                f"| {_fmt(roll['abs_p95'], 1)} | {_fmt(pitch['p5'], 1)}…{_fmt(pitch['p95'], 1)} "
                f"| {_fmt(r['control_effort']['mean'], 3)} | {_fmt(r['control_variation']['mean'], 4)} |"
            )
    n = document["episodes_per_cell"]
    seeds = document["seeds"]
    note = (
        f"\n{n} episodes per cell and policy (seeds {seeds[0]}…{seeds[-1]}, the same for every policy and cell); "
        "crosswind steady from the right; touchdown figures over the episodes that touched down; "
        "success and good per reference/landing.md.\n"
    )
    return "\n".join(lines) + "\n" + note


def _write_episodes_csv(path: Path, results: dict[str, dict[Cell, Episodes]], cells: list[Cell]) -> None:
    end_names = ["outcome", "reason", "touchdown", "success", "good_landing", *_core.END_FIGURES, *_core.WIND_FIGURES, "turbulence"]
    # The cell's conditions are cell_*: the wind figures (crosswind ...) are the episode's own.
    header = ["policy", "cell_turbulence", "cell_crosswind", "episode", "seed", "start_x", "start_y", "start_h", "start_va",
              *end_names, "return", "steps", "control_effort", "control_variation"]
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(header)
        for name, by_cell in results.items():
            for cell in cells:
                e = by_cell[cell]
                for k, s in enumerate(e.seeds):
                    writer.writerow([
                        name, cell.turbulence, cell.crosswind, k, s, *(repr(float(v)) for v in e.start[k]),
                        *(_csv_value(e.end[n][k]) for n in end_names),
                        repr(float(e.returns[k])), int(e.steps[k]), repr(float(e.effort[k])), repr(float(e.variation[k])),
                    ])


def _csv_value(value: Any) -> str:
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    return str(value)


# -- plots (matplotlib's Agg canvas, without pyplot's global state) -------------------------
_OUTCOME_COLORS = {"good": "tab:green", "success": "tab:blue", "fail": "tab:orange", "crash": "tab:red"}
_POLICY_COLORS = {"pid": "tab:blue", "lqr": "tab:orange", "ppo": "tab:green"}


def _figure(width: float, height: float) -> Any:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _zones(ax: Any) -> None:
    """The touchdown zones of reference/landing.md: success and good boxes, centreline."""
    from matplotlib.patches import Rectangle

    ax.add_patch(Rectangle((-10.0, -2.0), 40.0, 4.0, color="tab:blue", alpha=0.08, label="success zone"))
    ax.add_patch(Rectangle((-5.0, -1.0), 20.0, 2.0, color="tab:green", alpha=0.15, label="good zone"))
    ax.axhline(0.0, color="0.5", lw=0.8, ls="--")
    ax.axvline(0.0, color="0.5", lw=0.8, ls=":")


def plot_touchdowns(path: Path, results: dict[str, dict[Cell, Episodes]]) -> None:
    """Touchdown points on the runway, one panel per policy, all cells, coloured by outcome."""
    fig = _figure(5.0 * len(results), 4.0)
    axes = fig.subplots(1, len(results), sharex=True, sharey=True, squeeze=False)[0]
    for ax, (name, by_cell) in zip(axes, results.items()):
        _zones(ax)
        landed = 0
        for outcome, color in _OUTCOME_COLORS.items():
            xs, ys = [], []
            for e in by_cell.values():
                mask = np.asarray(e.end["touchdown"], dtype=np.bool_) & (e.end["outcome"] == outcome)
                xs.append(e.end["along_track"][mask])
                ys.append(e.end["lateral"][mask])
            x, y = np.concatenate(xs), np.concatenate(ys)
            landed += len(x)
            ax.scatter(x, y, s=8, color=color, alpha=0.6, label=f"{outcome} ({len(x)})")
        total = sum(len(e.seeds) for e in by_cell.values())
        ax.set(title=f"{name.upper()}: {landed} of {total} touched down", xlabel="along-track x (m)", ylabel="lateral y (m, right)")
        ax.yaxis.set_inverted(True)  # y to the right: the view from above, runway heading to the right
        ax.legend(fontsize=7, loc="lower right")
    fig.savefig(path, dpi=110)


def plot_sink_rates(path: Path, results: dict[str, dict[Cell, Episodes]], cells: list[Cell]) -> None:
    """Touchdown sink-rate histograms, one panel per turbulence level (crosswinds pooled)."""
    levels = list(dict.fromkeys(c.turbulence for c in cells))
    fig = _figure(4.5 * len(levels), 3.6)
    axes = fig.subplots(1, len(levels), sharey=True, squeeze=False)[0]
    bins = np.arange(0.0, 2.6, 0.1)
    for ax, level in zip(axes, levels):
        for name, by_cell in results.items():
            sink = [_touchdown_values(e)["sink_rate"] for c, e in by_cell.items() if c.turbulence == level]
            values = np.clip(np.concatenate(sink), 0.0, bins[-1] - 1e-9)
            ax.hist(values, bins=bins, histtype="step", lw=1.5, color=_POLICY_COLORS[name], label=name.upper())
        for limit, text in ((0.5, "good"), (1.0, "success"), (2.1, "crash")):
            ax.axvline(limit, color="0.4", lw=0.8, ls="--")
            ax.text(limit, 1.0, f" {text}", transform=ax.get_xaxis_transform(), fontsize=7, va="top")
        ax.set(title=f"turbulence: {level}", xlabel="touchdown sink rate (m/s; last bin: 2.4 and above)", ylabel="touchdowns")
        ax.legend(fontsize=8)
    fig.savefig(path, dpi=110)


def plot_success_rates(path: Path, document: dict[str, Any]) -> None:
    """Success (solid) and good-landing (dashed) rates against crosswind, per turbulence level."""
    levels = document["conditions"]["turbulence"]
    fig = _figure(4.5 * len(levels), 3.6)
    axes = fig.subplots(1, len(levels), sharey=True, squeeze=False)[0]
    for ax, level in zip(axes, levels):
        cells = [c for c in document["cells"] if c["turbulence"] == level]
        winds = [c["crosswind"] for c in cells]
        for name in document["policies"]:
            color = _POLICY_COLORS[name]
            ax.plot(winds, [100 * c["policies"][name]["success_rate"] for c in cells], "o-", color=color, label=f"{name.upper()} success")
            ax.plot(winds, [100 * c["policies"][name]["good_rate"] for c in cells], "s--", color=color, alpha=0.6, label=f"{name.upper()} good")
        ax.set(title=f"turbulence: {level}", xlabel="crosswind (m/s)", ylabel="% of episodes", ylim=(-3, 103))
        ax.legend(fontsize=7)
    fig.savefig(path, dpi=110)


def plot_trajectories(path: Path, results: dict[str, dict[Cell, Episodes]], cells: list[Cell]) -> None:
    """The kept tracks in ``cells``: side view (h against x) and top view (y against x), one
    row per cell and policy."""
    from zagi.env import ZagiLandingEnv

    rows = [(cell, name) for cell in cells for name in results]
    fig = _figure(11.0, 2.6 * len(rows))
    axes = fig.subplots(len(rows), 2, squeeze=False)
    for (side, top), (cell, name) in zip(axes, rows):
        h_aim, tan_gs = ZagiLandingEnv(**cell_kwargs(cell)).glide_path
        e = results[name][cell]
        x_lo = min([-50.0] + [float(t[:, 0].min()) for t in e.tracks]) - 10.0
        # Enough points that the kink where the path meets the ground (x = h_aim / tan) is drawn.
        xs = np.linspace(x_lo, 60.0, 200)
        side.plot(xs, np.maximum(h_aim - xs * tan_gs, 0.0), "--", color="0.5", lw=1, label="glide path")
        side.axhline(0.0, color="saddlebrown", lw=1.5)
        _zones(top)
        for k, t in enumerate(e.tracks):
            side.plot(t[:, 0], t[:, 2], lw=1.2, label=f"seed {e.seeds[k]}: {e.end['outcome'][k]}")
            top.plot(t[:, 0], t[:, 1], lw=1.2)
        side.set(title=f"{name.upper()}, turbulence {cell.turbulence}, crosswind {cell.crosswind:g} m/s: side view",
                 xlabel="x (m)", ylabel="h (m)", xlim=(x_lo, 60.0))
        top.set(title="top view", xlabel="x (m)", ylabel="y (m, right)", xlim=(x_lo, 60.0))
        top.yaxis.set_inverted(True)
        side.legend(fontsize=7)
    fig.savefig(path, dpi=110)
