"""The late fall of PPO on the ideal plant, measured: the shipped ideal-plant config
(`zagi/data/ppo_ideal_zagi_landing/config.toml`, seed 1000, 8 M steps, repeated bit for bit)
and one change at a time, each evaluated on 100 landings (seeds 2000-2099) every 250 000
steps. Trains the runs that are missing into out/late_fall/, then writes the table and the
curves (success, commanded elevon rate p95, mean p·q, policy std) to docs/evaluation/learned/.

    .venv/bin/python agents/archive/late_fall.py              # about 10 minutes per run on 2 cores
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

from zagi import plots
from zagi.policies import SHIPPED_IDEAL
from zagi.train import load_config, train

#: The runs: a name and the `zagi train --set` changes to the shipped ideal-plant config.
RUNS: dict[str, list[str]] = {
    "as shipped": [],
    "log-std floor -1.8": ["ppo.log_std_floor=-1.8"],
    "entropy bonus 0.005": ["ppo.ent_coef=0.005"],
    "action penalty 0.05": ["env.action_penalty=0.05"],
    "action penalty 0.15": ["env.action_penalty=0.15"],
}
EVAL = ["eval.freq=250000", "eval.episodes=100"]


def _rows(folder: Path) -> list[dict[str, float]]:
    with open(folder / "learning_curve.csv", newline="") as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def _line(name: str, rows: list[dict[str, float]]) -> str:
    best = max(rows, key=lambda r: r["success_rate"])
    last = rows[-1]

    def at(r: dict[str, float]) -> str:
        return (f"{r['success_rate']:.0%} at {r['timesteps'] / 1e6:.2f} M (elevon {r['elevon_rate_p95']:.0f} °/s, "
                f"p·q {r['mean_pq']:.3f}, std {r['action_std']:.3f})")

    return f"| {name} | {at(best)} | {at(last)} | {100 * (best['success_rate'] - last['success_rate']):.0f} |"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/late_fall", help="the runs' model folders")
    parser.add_argument("--docs", default="docs/evaluation/learned", help="where the table and the plot go")
    args = parser.parse_args()
    runs = {}
    for name, changes in RUNS.items():
        folder = Path(args.out) / name.replace(" ", "_")
        if not (folder / "training.json").is_file():
            config = load_config(SHIPPED_IDEAL / "config.toml", [*EVAL, *changes])
            train(config, folder, logs=folder / "logs", progress=False)
        runs[name] = _rows(folder)
    docs = Path(args.docs)
    docs.mkdir(parents=True, exist_ok=True)
    plots.plot_run_drifts(docs / "late_fall.png", runs)
    lines = ["| run | best evaluation | final evaluation (8 M steps) | fall (points) |", "|---|---|---|---|"]
    lines += [_line(name, rows) for name, rows in runs.items()]
    (docs / "late_fall.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
