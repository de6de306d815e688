"""``zagi evaluate``: runs PID, LQR, PPO and residual PPO (a learned correction on the LQR
autopilot, ``zagi.policies.ResidualPolicy``), and on request TECS, on identical seeded
landings over a grid of turbulence and crosswind and writes the results (JSON, Markdown
table, CSV, plots).

Every policy flies exactly the same episodes: in each cell of the grid the env has the same
keyword arguments and episode k is reset with seed ``seed + k`` for every policy (and, as
common random numbers, in every cell), so the start, the wind and the turbulence of
episode k are the same whoever flies it. One cell is one native vector env of N landings
(``zagi.rollout.run_episodes``) stepped until each has ended once; what an env does after
its first end is ignored.

A cell's crosswind is a steady wind of that speed from the right (``wind_direction`` =
90 deg), on top of the cell's Dryden turbulence; the other env arguments are the defaults.

Statistics (defined in ``zagi.metrics``) come from the env's end-of-episode ``info``
(outcome, success, good_landing and the touchdown figures) and from the actions the policy
sent:
- success and good-landing rates over all episodes (``docs/landing.md`` criteria);
- touchdown figures (sink rate, along-track and lateral position, roll, pitch, airspeed)
  over the episodes that touched down: mean, std, 5th/50th/95th percentiles and the mean
  and 95th percentile of the magnitude;
- control effort: the RMS over the episode's steps and the three channels of the command
  in physical fractions (elevator and aileron in [-1, 1] of full throw, throttle in [0, 1]);
- control variation: the mean over steps (from the second) and channels of |u_k - u_{k-1}|
  in the same units.

Outputs in ``out``: ``results.json`` (per policy and cell), ``results.md`` (the table, the
rates with their 95 % Wilson intervals), ``episodes.csv`` (one row per policy, cell and
episode) and the plots (``zagi.plots``) ``touchdowns.png`` (touchdown points on the runway),
``sink_rate.png`` (sink-rate histograms), ``success_rate.png`` (success and good rates
against crosswind) and ``trajectories.png`` (the first few episodes of the grid's first and
last cells, side and top view).

With ``ray`` (``zagi evaluate --ray [ADDRESS]``) the episodes are flown as Ray tasks of
``block`` episodes each, on a local Ray or a cluster (``zagi.distributed``), and the outputs
are the same files, byte for byte.
"""

from __future__ import annotations

import csv
import json
import math
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from zagi import _core, plots
from zagi.env import make_task_config
from zagi.metrics import count, distribution, format_rate, rate_interval
from zagi.policies import LEARNED_ARGUMENTS, NAMES, SHIPPED_MODEL, check_model_dir, make_policy, shipped_folders
from zagi.rollout import Cell, Episodes, cell_kwargs, run_episodes, touchdown_values

__all__ = [
    "CROSSWINDS",
    "MAX_SEED",
    "DEFAULT_POLICIES",
    "POLICIES",
    "TURBULENCE",
    "check_grid",
    "check_ray",
    "evaluate",
    "markdown_table",
    "model_record",
    "plant_keywords",
    "plant_text",
    "summarize",
]

#: The grid's default conditions: the turbulence levels up to moderate (severe left out) and
#: four crosswinds (m/s).
TURBULENCE: tuple[str, ...] = _core.TURBULENCE_LEVELS[: _core.TURBULENCE_LEVELS.index("moderate") + 1]
CROSSWINDS: tuple[float, ...] = (0.0, 2.0, 4.0, 6.0)
#: The policies a grid can score: ``zagi.policies.NAMES``.
POLICIES: tuple[str, ...] = NAMES
#: The policies a grid scores by default: every one but TECS, which the published tables
#: (README, docs/results.md) do not carry yet.
DEFAULT_POLICIES: tuple[str, ...] = tuple(name for name in POLICIES if name != "tecs")
#: The largest seed: the core's episode seeds are u64.
MAX_SEED = 2**64 - 1
#: The figures ``evaluate`` writes beside results.json, results.md and episodes.csv.
FIGURES: tuple[str, ...] = ("touchdowns.png", "success_rate.png", "sink_rate.png", "trajectories.png")


def summarize(e: Episodes) -> dict[str, Any]:
    """The JSON record of one policy in one cell."""
    touchdown = touchdown_values(e)
    n = len(e.seeds)
    return {
        "episodes": n,
        "success_rate": e.success_rate,
        "good_rate": e.good_rate,
        "touchdown_rate": e.touchdown_rate,
        # Each rate's 95 % Wilson interval over the n episodes, as the tables print it.
        "success_ci95": rate_interval(e.success_rate, n),
        "good_ci95": rate_interval(e.good_rate, n),
        "touchdown_ci95": rate_interval(e.touchdown_rate, n),
        "outcomes": dict(sorted(Counter(str(o) for o in e.end["outcome"]).items())),
        "reasons": dict(sorted(Counter(str(r) for r in e.end["reason"]).items())),
        "touchdown": {name: distribution(values) for name, values in touchdown.items()},
        "control_effort": distribution(e.effort),
        "control_variation": distribution(e.variation),
        "return": distribution(e.returns),
        "steps": distribution(e.steps.astype(np.float64)),
    }


def _either(names: Sequence[str]) -> str:
    """``"a, b or c"``."""
    return ", ".join(names[:-1]) + " or " + names[-1]


def model_folders(model: Path | None = None, residual_model: Path | None = None,
                  airframe: str = "zagi") -> dict[str, Path]:
    """The model folder of each learned policy: the one given, else the airframe's shipped
    one (none where it ships none)."""
    given = {"ppo": model, "residual": residual_model}
    return shipped_folders(airframe) | {name: Path(folder) for name, folder in given.items() if folder is not None}


def check_grid(policies: Sequence[str], turbulence: Sequence[str], crosswinds: Sequence[float], episodes: int, seed: int,
               tracks: int, model: Path | None = None, residual_model: Path | None = None,
               airframe: str = "zagi") -> None:
    """ValueError naming the argument (as the command line calls it) of a bad grid; flies nothing."""
    _check_policies(policies)
    for level in turbulence:
        if level not in _core.TURBULENCE_LEVELS:
            raise ValueError(f"turbulence: expected {_either(_core.TURBULENCE_LEVELS)}, got {level!r}")
    for w in crosswinds:
        if not math.isfinite(w) or w < 0:
            raise ValueError(f"crosswind: expected a speed >= 0 m/s, got {w!r}")
    for name, value, least in (("episodes", episodes, 1), ("seed", seed, 0), ("trajectories", tracks, 0)):
        if isinstance(value, bool) or not isinstance(value, int) or value < least:
            kind = "a positive" if least else "a non-negative"
            raise ValueError(f"{name}: expected {kind} integer, got {value!r}")
    if seed + episodes - 1 > MAX_SEED:
        raise ValueError(f"seed: the episodes fly seeds seed ... seed + episodes - 1, at most 2**64 - 1; "
                         f"got seed {seed} with {episodes} episodes")
    folders = model_folders(model, residual_model, airframe)
    for name, argument in LEARNED_ARGUMENTS.items():
        if name in policies and name not in folders:
            raise ValueError(f"{argument}: no {name} model ships for the {airframe}; name a trained one")
        if name in policies:
            check_model_dir(folders[name], argument)


def check_ray(ray: str | None, block: int | None) -> None:
    """ValueError naming ``block`` or ``ray`` where the Ray options do not go together, the
    address is malformed or unreachable (a TCP check of a few seconds) or Ray is missing;
    without ``ray`` it imports nothing."""
    if ray is None:
        if block is not None:
            raise ValueError("block: the episodes per Ray work unit, only with ray (--ray)")
        return
    from zagi import distributed

    if block is not None:
        distributed.blocks(1, block)
    distributed.check_ray(ray)


def plant_keywords(plant: str, sensors: str | None, randomize: Any = None,
                   action_delay: int | None = None, sideslip_limit: bool | float | None = None,
                   airframe: str = "zagi") -> dict[str, Any]:
    """The env keywords of a plant preset, sensor suite, domain randomization (the env's
    ``randomize``: None, a bool or a dict of widths), transport delay (whole control
    steps; None: the preset's), sideslip limit (the env's ``sideslip_limit``: None, a
    bool or rad) and airframe (a name of ``zagi.AIRFRAMES``); ValueError naming a bad one."""
    if airframe not in _core.AIRFRAMES:
        raise ValueError(f"airframe: expected {_either(_core.AIRFRAMES)}, got {airframe!r}")
    if plant not in _core.PLANTS:
        raise ValueError(f"plant: expected {_either(_core.PLANTS)}, got {plant!r}")
    if sensors is not None and sensors not in _core.SENSOR_SUITES:
        raise ValueError(f"sensors: expected {_either(_core.SENSOR_SUITES)}, got {sensors!r}")
    keywords: dict[str, Any] = {"plant": plant}
    if airframe != "zagi":
        keywords["airframe"] = airframe
    if sensors is not None:
        keywords["sensors"] = sensors
    if randomize is not None:
        keywords["randomize"] = randomize
    if action_delay is not None:
        keywords["action_delay"] = action_delay
    if sideslip_limit is not None:
        keywords["sideslip_limit"] = sideslip_limit
    if len(keywords) > 1:
        make_task_config(**keywords)  # ValueError naming randomize.<field>, action_delay or sideslip_limit
    return keywords


def _check_policies(policies: Sequence[str]) -> None:
    if not policies:
        raise ValueError("policies: give at least one of " + ", ".join(POLICIES))
    for name in policies:
        if name not in POLICIES:
            raise ValueError(f"policies: unknown policy {name!r}; expected one of {', '.join(POLICIES)}")
    if len(set(policies)) != len(policies):
        raise ValueError(f"policies: each policy once, got {','.join(policies)}")


def _run_grid(policies: list[str], cells: list[Cell], seeds: list[int], folders: dict[str, Path], tracks: int,
              progress: bool, plant: dict[str, Any] | None = None) -> dict[str, dict[Cell, Episodes]]:
    """Every policy's episodes in every cell (``folders``: the learned policies' model
    folders; ``plant``: the plant keywords of every env)."""
    from tqdm import tqdm  # type: ignore[import-untyped, unused-ignore]

    results: dict[str, dict[Cell, Episodes]] = {p: {} for p in policies}
    with tqdm(total=len(policies) * len(cells) * len(seeds), unit="ep", desc="evaluate", disable=not progress) as bar:
        for cell in cells:
            kwargs = cell_kwargs(cell, plant)
            for name in policies:
                bar.set_postfix_str(f"{name}: {cell.label}")
                # The autopilots (a residual policy's too) are designed for each cell's task;
                # a network is loaded once (zagi.policies.load_learned).
                policy = make_policy(name, kwargs, folders.get(name))
                results[name][cell] = run_episodes(policy, seeds, kwargs, tracks=tracks, on_episode_end=bar.update)
    return results


def evaluate(
    out: Path,
    *,
    policies: Sequence[str] = DEFAULT_POLICIES,
    turbulence: Sequence[str] = TURBULENCE,
    crosswinds: Sequence[float] = CROSSWINDS,
    episodes: int = 100,
    seed: int = 0,
    model: Path | None = None,
    residual_model: Path | None = None,
    tracks: int = 3,
    progress: bool = True,
    ray: str | None = None,
    block: int | None = None,
    plant: str = "realistic",
    sensors: str | None = None,
    randomize: Any = None,
    action_delay: int | None = None,
    sideslip_limit: bool | float | None = None,
    airframe: str = "zagi",
) -> dict[str, Any]:
    """Runs the grid, writes the JSON, Markdown table, CSV and plots to ``out`` and returns
    the JSON document. The arguments are checked (``check_grid``, ``check_ray``) and the
    folder ``out`` is created before any episode is flown.

    ``ray``: None flies the grid here; otherwise the Ray address (as ``ray.init`` takes it;
    "" for Ray's default, a local Ray) whose tasks fly it, ``block`` episodes per task
    (default ``zagi.distributed.DEFAULT_BLOCK``), with the same results (``zagi.distributed``).

    ``model`` and ``residual_model``: the model folders of ``ppo`` and ``residual`` (default:
    the airframe's shipped ones, ``shipped_folders``).

    ``plant`` (a preset of ``zagi.PLANTS``) and ``sensors`` (None: the preset's; one of
    ``zagi.SENSOR_SUITES``) are the plant keywords of every env (``docs/plant.md``);
    ``randomize`` (the env's keyword: None, True or a dict of widths) flies every episode on
    a plant drawn from its seed, for scoring on plant variations (``docs/plant.md``);
    ``action_delay`` (None: the preset's, 0) adds that many control steps of transport delay;
    ``sideslip_limit`` (None: the preset's) is the env's: True, False or rad; ``airframe``
    (a name of ``zagi.AIRFRAMES``) is every env's airframe.
    """
    policies = list(policies)
    check_grid(policies, turbulence, crosswinds, episodes, seed, tracks, model, residual_model, airframe)
    folders = model_folders(model, residual_model, airframe)
    plant_kwargs = plant_keywords(plant, sensors, randomize, action_delay, sideslip_limit, airframe)
    check_ray(ray, block)
    out.mkdir(parents=True, exist_ok=True)
    cells = [Cell(t, float(w)) for t in turbulence for w in crosswinds]
    seeds = list(range(seed, seed + episodes))
    if ray is None:
        results = _run_grid(policies, cells, seeds, folders, tracks, progress, plant_kwargs)
    else:
        from zagi import distributed

        results = distributed.run_grid(policies, cells, seeds, folders, tracks, progress, ray,
                                       distributed.DEFAULT_BLOCK if block is None else block, plant_kwargs)

    document = _document(results, cells, seeds, policies, folders)
    flown = make_task_config(**plant_kwargs).to_dict()
    document["conditions"]["airframe"] = airframe
    document["conditions"]["plant"] = {**_core.PLANT_PRESETS[plant], **plant_kwargs}
    document["conditions"]["plant"].pop("airframe", None)
    # The airframe's own deflection drag under the preset, and the angle True stands for.
    for item in ("deflection_drag", "sideslip_limit"):
        document["conditions"]["plant"][item] = flown[item]
    (out / "results.json").write_text(json.dumps(document, indent=1, allow_nan=False) + "\n")
    (out / "results.md").write_text(markdown_table(document))
    _write_episodes_csv(out / "episodes.csv", results, cells)
    touchdowns, success_rate, sink_rate, trajectories = (out / name for name in FIGURES)
    plots.plot_touchdowns(touchdowns, results)
    plots.plot_sink_rates(sink_rate, results, cells)
    plots.plot_success_rates(success_rate, document)
    # The calmest and the hardest condition of the grid (its first and last cells).
    plots.plot_trajectories(trajectories, results, list(dict.fromkeys([cells[0], cells[-1]])))
    return document


def _document(
    results: dict[str, dict[Cell, Episodes]], cells: list[Cell], seeds: list[int], policies: list[str],
    folders: dict[str, Path],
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
        "model": model_record(folders["ppo"]) if "ppo" in policies else None,
        "residual_model": model_record(folders["residual"]) if "residual" in policies else None,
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


def model_record(path: Path) -> dict[str, Any]:
    """Where a learned policy's model folder ``path`` is and, if recorded, how long it
    trained."""
    # Relative to the package for a shipped model, so that results do not name a machine.
    shipped = Path(path).resolve().parent == SHIPPED_MODEL.resolve().parent
    shown = f"zagi/data/{path.name}" if shipped else str(path)
    record: dict[str, Any] = {"path": shown}
    training = path / "training.json"
    if training.is_file():
        data = json.loads(training.read_text())
        record.update({k: data.get(k) for k in ("timesteps", "wall_time_s", "command")})
        if isinstance(record["command"], str):  # a run's folders, relative to here where they were
            record["command"] = record["command"].replace(f"{Path.cwd()}/", "")
        # The steps the kept model (the best evaluated, or the last) had trained for.
        record["kept"] = data.get("kept")
    return record


def _fmt(value: float | None, digits: int = 2) -> str:
    return "–" if value is None else f"{value:.{digits}f}"


def _rate(record: dict[str, Any], key: str) -> str:
    """A rate of a policy's JSON record with its 95 % Wilson interval, in percent."""
    n = record["episodes"]
    return format_rate(count(record[key], n), n)


def plant_text(plant: str, sideslip_limit: float | bool | None) -> str:
    """A plant preset and its sideslip limit (rad; False or None: none) in words."""
    if sideslip_limit is None or sideslip_limit is False:
        return f"{plant} plant, no sideslip limit"
    return f"{plant} plant, episodes ended past {math.degrees(sideslip_limit):g}° of sideslip"


def markdown_table(document: dict[str, Any]) -> str:
    """The results table: one row per cell and policy."""
    header = (
        "| turbulence | crosswind (m/s) | policy | success (95 % CI) | good (95 % CI) | sink mean (m/s) | sink p95 (m/s) "
        "| along-track mean ± std (m) | lateral mean ± std (m) | \\|roll\\| p95 (deg) | pitch p5…p95 (deg) "
        "| effort | variation |"
    )
    lines = [header, "|" + "---|" * 13]
    for cell in document["cells"]:
        for name, r in cell["policies"].items():
            td = r["touchdown"]
            along, lateral, roll, pitch = td["along_track"], td["lateral"], td["roll_deg"], td["pitch_deg"]
            lines.append(
                f"| {cell['turbulence']} | {cell['crosswind']:g} | {name} | {_rate(r, 'success_rate')} | {_rate(r, 'good_rate')} "
                f"| {_fmt(td['sink_rate']['mean'])} | {_fmt(td['sink_rate']['p95'])} "
                f"| {_fmt(along['mean'], 1)} ± {_fmt(along['std'], 1)} | {_fmt(lateral['mean'])} ± {_fmt(lateral['std'])} "
                f"| {_fmt(roll['abs_p95'], 1)} | {_fmt(pitch['p5'], 1)}…{_fmt(pitch['p95'], 1)} "
                f"| {_fmt(r['control_effort']['mean'], 3)} | {_fmt(r['control_variation']['mean'], 4)} |"
            )
    n = document["episodes_per_cell"]
    seeds = document["seeds"]
    plant = document["conditions"]["plant"]
    note = (
        f"\n{n} episodes per cell and policy (seeds {seeds[0]}…{seeds[-1]}, the same for every policy and cell); "
        f"{plant_text(plant['plant'], plant.get('sideslip_limit'))}; "
        "crosswind steady from the right; touchdown figures over the episodes that touched down; "
        "success and good per docs/landing.md, with their 95 % Wilson intervals in percent.\n"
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
