"""The seeds of a sweep scored on evaluation cells: each finished trial's kept model flies
``zagi evaluate``'s grid of the sweep file's ``[cells]`` table, and each cell's success is
summarized across the seeds of a configuration (interquartile mean and 95 % bootstrap
interval, ``zagi.metrics``), with the median seed named: the one to ship, not the luckiest.

``[cells]`` (optional; without it a sweep scores no cells):

- ``turbulence``: levels (default ``["none", "light", "moderate"]``);
- ``crosswind``: steady crosswinds from the right, m/s (default ``[4.0]``);
- ``episodes``: per cell and seed (default 100), seeds ``seed ... seed + episodes - 1``;
- ``seed``: the first episode seed (default 0: ``zagi evaluate``'s);
- ``plant``: the plant preset of every cell (default ``"realistic"``);
- ``sideslip_limit``: the env's ``sideslip_limit`` of every cell (true, false or rad;
  default: the preset's);
- ``airframe``: the airframe of every cell (a name of ``zagi.AIRFRAMES``; default
  ``"zagi"``): the one the sweep trained on (``env.airframe``);
- ``sensors``: the sensor suite every cell flies behind (a name of
  ``zagi.SENSOR_SUITES``; default: the preset's, the true state).

Each trial's grid goes to ``OUT/trials/<trial>/cells/`` (``zagi evaluate``'s files); the
summary to ``OUT/cells.json`` and ``OUT/cells.md``. The median seed of a configuration is
the one whose mean success over the cells is the median (the lower middle one for an even
count), the seeds sorted by that mean and, where it is equal, in the sweep's order.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from zagi import evaluate
from zagi.env import make_task_config
from zagi.metrics import BOOTSTRAP_REPS, bootstrap_interval, format_rate, iqm, rate_interval

__all__ = ["Cells", "cells_from_table", "markdown_cells", "score_cells"]

_KEYS = {"turbulence", "crosswind", "episodes", "seed", "plant", "sideslip_limit", "airframe", "sensors"}


@dataclass(frozen=True)
class Cells:
    """The grid every seed's model is scored on."""

    turbulence: tuple[str, ...] = ("none", "light", "moderate")
    crosswind: tuple[float, ...] = (4.0,)
    episodes: int = 100
    seed: int = 0
    plant: str = "realistic"
    sideslip_limit: bool | float | None = None
    airframe: str = "zagi"
    sensors: str | None = None

    def plant_keywords(self) -> dict[str, Any]:
        """The env keywords every cell flies (``zagi.evaluate.plant_keywords``)."""
        return evaluate.plant_keywords(self.plant, self.sensors, sideslip_limit=self.sideslip_limit,
                                       airframe=self.airframe)


def cells_from_table(table: Any) -> Cells:
    """The checked ``[cells]`` table; ValueError naming ``cells.<field>``."""
    if not isinstance(table, dict):
        raise ValueError(f"cells must be a table ([cells]), got {table!r}")
    bad = sorted(set(table) - _KEYS)
    if bad:
        raise ValueError(f"cells.{bad[0]}: unknown field; [cells] has {', '.join(sorted(_KEYS))}")
    d = Cells()
    cells = Cells(
        turbulence=tuple(table.get("turbulence", d.turbulence)),
        crosswind=tuple(float(w) if isinstance(w, (int, float)) and not isinstance(w, bool) else math.nan
                        for w in table.get("crosswind", d.crosswind)),
        episodes=table.get("episodes", d.episodes),
        seed=table.get("seed", d.seed),
        plant=table.get("plant", d.plant),
        sideslip_limit=table.get("sideslip_limit", d.sideslip_limit),
        airframe=table.get("airframe", d.airframe),
        sensors=table.get("sensors", d.sensors),
    )
    try:
        evaluate.check_grid(["pid"], cells.turbulence, cells.crosswind, cells.episodes, cells.seed, 0)
        cells.plant_keywords()
    except ValueError as e:
        raise ValueError(f"cells.{e}") from e
    if not cells.turbulence or not cells.crosswind:
        raise ValueError("cells: give at least one turbulence level and one crosswind")
    return cells


def _policy_name(policy: str) -> str:
    """``zagi evaluate``'s name of a trial's ``run.policy``."""
    return "ppo" if policy == "ppo" else "residual"


def score_cells(out: Path, cells: Cells, trials: list[dict[str, Any]], *, ray: str | None = None,
                progress: bool = False) -> dict[str, Any]:
    """Scores every finished trial (``{"name", "label", "seed", "folder", "policy"}``) on
    the cells, writes ``cells.json`` and ``cells.md`` to ``out`` and returns the summary.
    ``ray``: as ``zagi evaluate``'s (None: here)."""
    by_label: dict[str, list[dict[str, Any]]] = {}
    for t in trials:
        by_label.setdefault(t["label"], []).append(t)
    configs = []
    for label, group in by_label.items():
        per_seed: dict[int, dict[str, float]] = {}
        for t in group:
            name = _policy_name(t["policy"])
            folder = Path(t["folder"])
            document = evaluate.evaluate(folder / "cells", policies=[name], turbulence=cells.turbulence,
                                         crosswinds=cells.crosswind, episodes=cells.episodes, seed=cells.seed,
                                         tracks=0, progress=progress, ray=ray, plant=cells.plant,
                                         sideslip_limit=cells.sideslip_limit, airframe=cells.airframe,
                                         sensors=cells.sensors, model=folder if name == "ppo" else None,
                                         residual_model=folder if name == "residual" else None)
            per_seed[t["seed"]] = {f"{c['turbulence']} + {c['crosswind']:g} m/s": c["policies"][name]["success_rate"]
                                   for c in document["cells"]}
        names = list(next(iter(per_seed.values())))
        across = {}
        for cell in names:
            values = [per_seed[s][cell] for s in per_seed]
            lo, hi = bootstrap_interval(values)
            across[cell] = {"iqm": iqm(values), "ci95": [float(lo), float(hi)],
                            "per_seed": {str(s): per_seed[s][cell] for s in per_seed},
                            # Each seed's rate's 95 % Wilson interval over its episodes.
                            "per_seed_ci95": {str(s): rate_interval(per_seed[s][cell], cells.episodes) for s in per_seed}}
        order = list(per_seed)
        means = sorted(order, key=lambda s: (sum(per_seed[s].values()) / len(names), order.index(s)))
        median = means[(len(means) - 1) // 2]
        configs.append({"label": label, "policy": group[0]["policy"], "seeds": list(per_seed), "cells": across,
                        "median_seed": median,
                        "median_trial": next(t["name"] for t in group if t["seed"] == median)})
    summary = {
        "episodes_per_cell": cells.episodes,
        "episode_seeds": [cells.seed, cells.seed + cells.episodes - 1],
        "plant": cells.plant,
        "airframe": cells.airframe,
        "sensors": cells.sensors,
        # The limit the cells flew, in rad (False: none), as zagi evaluate records it.
        "sideslip_limit": make_task_config(**cells.plant_keywords()).to_dict()["sideslip_limit"],
        "statistic": ("success rate of each seed's kept model per cell, across seeds: interquartile mean and 95 % "
                      f"percentile-bootstrap interval over the seeds ({BOOTSTRAP_REPS} resamples); the median seed by "
                      "mean success over the cells"),
        "configs": configs,
    }
    out.mkdir(parents=True, exist_ok=True)
    (out / "cells.json").write_text(json.dumps(summary, indent=1, allow_nan=False) + "\n")
    (out / "cells.md").write_text(markdown_cells(summary))
    return summary


def markdown_cells(summary: dict[str, Any]) -> str:
    """One row per configuration and cell: IQM (95 % CI) across seeds, then each seed's rate
    with its Wilson interval."""
    n = summary["episodes_per_cell"]
    # Summaries scored before the plant had a sideslip limit record none.
    plant = evaluate.plant_text(summary["plant"], summary.get("sideslip_limit"))
    # Summaries scored before the cells named an airframe and sensors flew the Zagi on the true state.
    sensors = {None: "", "ideal": "", "typical": ", behind the typical sensors", "ekf": ", behind the EKF's estimate"}
    flown = f"the {summary.get('airframe', 'zagi').capitalize()}, {plant}{sensors[summary.get('sensors')]}"
    lines = [
        f"{n} episodes per cell and seed (episode seeds {summary['episode_seeds'][0]}–{summary['episode_seeds'][1]}), "
        f"{flown}.",
        "",
        "| config | cell | success IQM across seeds (95 % CI) | per seed (95 % Wilson interval) |",
        "|---|---|---|---|",
    ]
    for c in summary["configs"]:
        for cell, stats in c["cells"].items():
            lo, hi = stats["ci95"]
            seeds = ", ".join(f"{s}: {format_rate(round(v * n), n)}" for s, v in stats["per_seed"].items())
            lines.append(f"| {c['label'] or c['policy']} | {cell} | {100 * stats['iqm']:.0f}% ({100 * lo:.0f}–{100 * hi:.0f}) "
                         f"| {seeds} |")
    lines.append("")
    lines += [f"- {c['label'] or c['policy']}: median seed {c['median_seed']} ({c['median_trial']})" for c in summary["configs"]]
    return "\n".join(lines) + "\n\n" + summary["statistic"] + ".\n"
