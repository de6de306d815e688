"""Every seed of a finished sweep behind a transport delay: each trial's kept model flies
100 landings (seeds 0-99, 4 m/s crosswind from the right) in calm air and in light
turbulence with 0, 1 and 2 control steps (0, 20 and 40 ms) of delay from action to servo,
and each (delay, cell) is summarized across the seeds by the interquartile mean and its
95 % bootstrap interval, as `zagi sweep` summarizes its cells. Writes delay.json and
delay.md beside the sweep's summary; with ``--sensors typical`` the same behind the typical
sensors (docs/sensors.md), delay_typical_sensors.json and .md.

    .venv/bin/python agents/archive/delay_seeds.py out/sweep/realistic_robust   # about a minute on 2 cores
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from zagi.metrics import bootstrap_interval, iqm
from zagi.policies import load_learned
from zagi.rollout import Cell, cell_kwargs, run_episodes

DELAYS = (0, 1, 2)
CELLS = (Cell("none", 4.0), Cell("light", 4.0))
EPISODES = 100


def delay_table(sweep: Path, sensors: str = "ideal") -> dict[str, object]:
    """Success per trial, delay and cell behind ``sensors``, and the IQM across the trials."""
    import torch

    torch.set_num_threads(1)
    trials = sorted(p for p in (sweep / "trials").iterdir() if (p / "model.zip").exists())
    if not trials:
        raise SystemExit(f"{sweep}: no finished trial (trials/*/model.zip)")
    rows = []
    for delay in DELAYS:
        for cell in CELLS:
            kwargs = cell_kwargs(cell, {"plant": "realistic", "action_delay": delay, "sensors": sensors})
            rates = {t.name: run_episodes(load_learned(t, kwargs), list(range(EPISODES)), kwargs).success_rate
                     for t in trials}
            lo, hi = bootstrap_interval(list(rates.values()))
            rows.append({"action_delay": delay, "cell": cell.label, "per_seed": rates,
                         "iqm": float(iqm(list(rates.values()))), "ci95": [float(lo), float(hi)]})
    return {"sweep": str(sweep), "sensors": sensors, "episodes": EPISODES, "episode_seeds": [0, EPISODES - 1],
            "rows": rows}


def markdown(table: dict[str, object]) -> str:
    behind = " behind the typical sensors" if table.get("sensors") == "typical" else ""
    lines = [f"{table['episodes']} episodes per cell and seed (episode seeds 0–99), realistic plant{behind}, "
             "4 m/s crosswind from the right.", "",
             "| delay | cell | success IQM across seeds (95 % CI) | per seed |", "|---|---|---|---|"]
    for r in table["rows"]:  # type: ignore[attr-defined]
        seeds = ", ".join(f"{name.removeprefix('seed=')}: {100 * v:.0f}%" for name, v in r["per_seed"].items())
        lo, hi = r["ci95"]
        lines.append(f"| {20 * r['action_delay']} ms | {r['cell']} | {100 * r['iqm']:.0f}% ({100 * lo:.0f}–{100 * hi:.0f}) | {seeds} |")
    return "\n".join(lines) + "\n"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep", type=Path, help="a sweep's output folder (its trials/ hold the kept models)")
    parser.add_argument("--sensors", choices=("ideal", "typical"), default="ideal",
                        help="the sensors behind the observation (default ideal: the true state)")
    args = parser.parse_args()
    table = delay_table(args.sweep, args.sensors)
    name = "delay" if args.sensors == "ideal" else "delay_typical_sensors"
    (args.sweep / f"{name}.json").write_text(json.dumps(table, indent=1) + "\n")
    (args.sweep / f"{name}.md").write_text(markdown(table))
    print(markdown(table))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
