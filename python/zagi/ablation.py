"""``python -m zagi.ablation``: what each item of the realistic plant does to each policy;
``--robustness``: what the realistic plant's imperfections (a transport delay, typical
sensors) do to the shipped learned policies and the autopilots.

The plant grows one item at a time (``STEPS``): the thesis' ideal plant, + actuators, +
rotational gusts, + drag that never helps, + the sideslip limit (= the realistic plant), +
typical sensors. Each
policy (PID, LQR and the PPO model trained on the ideal plant, ``zagi.policies.SHIPPED_IDEAL``,
not retrained) flies the same seeded episodes on each, in calm air and in light turbulence,
both with a 4 m/s crosswind from the right. The
autopilots are designed for each row's plant (``zagi.policies``: a plant with actuators gets
the PID design chosen on the linear model with them, one whose drag never falls gets the
slowing pre-flare); the learned policy is the same network throughout.

The robustness table (``ROBUSTNESS``) flies the realistic plant, then with one and two
control steps of transport delay (20 and 40 ms), then behind typical sensors, then without
the sideslip limit (what a policy's landings owe to flying past it), with the
shipped PPO and residual models beside the autopilots (``--model name=folder`` adds or
replaces a learned policy, e.g. a training run's).

Reported per (row, condition, policy): success and good-landing rates with their 95 % Wilson
intervals, the share of touchdowns failed as hard (``hard`` or ``sink``), the lateral
touchdown spread (std, m), the pumping signature (``zagi.metrics.DitherSignature``:
the commanded elevon rate's 95th percentile and the mean of p·q, from the observation: the
gyros with typical sensors), and the sideslip flown (``zagi.metrics.SideslipSignature``:
the 95th percentile over the episodes of each one's largest |β|, and the share of the flown
steps past 25°, the realistic plant's limit).
"""

from __future__ import annotations

import argparse
import json
import math
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from zagi.env import make_task_config
from zagi.evaluate import model_record
from zagi.metrics import DitherSignature, SideslipSignature, format_rate, wilson_interval
from zagi.policies import (
    SHIPPED_IDEAL,
    SHIPPED_MODEL,
    SHIPPED_RESIDUAL,
    load_learned,
    make_policy,
    model_folder,
    shipped_models,
)
from zagi.results import parse_positive
from zagi.rollout import Cell, cell_kwargs, run_episodes

__all__ = ["CONDITIONS", "ROBUSTNESS", "STEPS", "ablation", "markdown"]

#: The rows: a name and the env keywords that make its plant.
STEPS: tuple[tuple[str, dict[str, Any]], ...] = (
    ("ideal", {"plant": "ideal"}),
    ("+ actuators", {"plant": "ideal", "actuators": True}),
    ("+ rotational gusts", {"plant": "ideal", "actuators": True, "rotational_gusts": True}),
    ("+ drag that never helps", {"plant": "realistic", "sideslip_limit": False}),
    ("+ sideslip limit (realistic)", {"plant": "realistic"}),
    ("+ typical sensors", {"plant": "realistic", "sensors": "typical"}),
)
#: The robustness table's rows: the realistic plant and its imperfections, one at a time.
ROBUSTNESS: tuple[tuple[str, dict[str, Any]], ...] = (
    ("realistic", {"plant": "realistic"}),
    ("action_delay=1 (20 ms)", {"plant": "realistic", "action_delay": 1}),
    ("action_delay=2 (40 ms)", {"plant": "realistic", "action_delay": 2}),
    ("sensors=typical", {"plant": "realistic", "sensors": "typical"}),
    ("sideslip_limit=False (none)", {"plant": "realistic", "sideslip_limit": False}),
)
#: The conditions: calm air and light turbulence, 4 m/s crosswind from the right.
CONDITIONS: tuple[Cell, ...] = (Cell("none", 4.0), Cell("light", 4.0))
AUTOPILOTS = ("pid", "lqr")


def _row(policy: str, kwargs: dict[str, Any], seeds: list[int], learned: dict[str, Path]) -> dict[str, Any]:
    pilot = load_learned(learned[policy], kwargs) if policy in learned else make_policy(policy, kwargs)
    signature, sideslip = DitherSignature(make_task_config(**kwargs).to_dict()), SideslipSignature()

    def on_step(actions: Any, obs: Any, live: Any) -> None:
        signature(actions, obs, live)
        sideslip(actions, obs, live)

    e = run_episodes(pilot, seeds, kwargs, on_step=on_step)
    n = len(seeds)
    reasons = Counter(str(r) for r in e.end["reason"])
    landed = np.asarray(e.end["touchdown"], dtype=bool)
    lateral = np.asarray(e.end["lateral"])[landed]
    counts = {"success": int(np.sum(e.end["success"])), "good": int(np.sum(e.end["good_landing"])),
              "hard": reasons.get("hard", 0) + reasons.get("sink", 0)}
    return {
        "episodes": n,
        **counts,
        # Each count's rate's 95 % Wilson interval over the n episodes.
        **{f"{name}_ci95": list(wilson_interval(k, n)) for name, k in counts.items()},
        "lateral_std": float(np.std(lateral)) if lateral.size > 1 else None,
        "elevon_rate_p95": signature.elevon_rate_p95,
        "mean_pq": signature.mean_pq,
        "sideslip_max_p95": float(np.percentile(sideslip.max_deg, 95)),
        "sideslip_past_25": sideslip.share_past(25.0),
        "reasons": dict(sorted(reasons.items())),
    }


def ablation(episodes: int = 100, seed: int = 0, steps: tuple[tuple[str, dict[str, Any]], ...] = STEPS,
             learned: dict[str, Path] | None = None) -> dict[str, Any]:
    """Every (row of ``steps``, condition, policy) on seeds seed … seed + episodes − 1; the
    policies are PID, LQR and the model folders of ``learned`` by name (default: ``ppo``,
    the ideal-plant model)."""
    seeds = list(range(seed, seed + episodes))
    models = {"ppo": SHIPPED_IDEAL} if learned is None else dict(learned)
    rows = []
    for name, plant in steps:
        for cell in CONDITIONS:
            kwargs = cell_kwargs(cell, plant)
            rows.append({
                "plant": name,
                "keywords": plant,
                "condition": cell.label,
                "policies": {p: _row(p, kwargs, seeds, models) for p in (*AUTOPILOTS, *models)},
            })
    return {"episodes": episodes, "seeds": [seeds[0], seeds[-1]], "rows": rows,
            "models": {name: model_record(Path(folder)) for name, folder in models.items()}}


def _fmt(value: float | None, digits: int) -> str:
    return "–" if value is None or not math.isfinite(value) else f"{value:.{digits}f}"


def markdown(document: dict[str, Any]) -> str:
    """The table: one line per (row, condition, policy)."""
    lines = [
        f"{document['episodes']} episodes per line (seeds {document['seeds'][0]}–{document['seeds'][1]}), 4 m/s crosswind; "
        "rates with 95 % Wilson intervals.",
        "",
        "| plant | condition | policy | success | good | hard | lateral σ (m) | elevon rate p95 (°/s) | mean p·q (rad²/s²) "
        "| max \\|β\\| p95 (°) | time past 25° β |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in document["rows"]:
        for policy, r in row["policies"].items():
            n = r["episodes"]
            lines.append(
                f"| {row['plant']} | {row['condition']} | {policy} | {format_rate(r['success'], n)} | "
                f"{format_rate(r['good'], n)} | {r['hard'] / n:.0%} | {_fmt(r['lateral_std'], 2)} | "
                f"{_fmt(r['elevon_rate_p95'], 0)} | {_fmt(r['mean_pq'], 4)} | {_fmt(r['sideslip_max_p95'], 0)} | "
                f"{r['sideslip_past_25']:.0%} |"
            )
    return "\n".join(lines) + "\n"


def _model(text: str) -> tuple[str, Path]:
    name, eq, folder = text.partition("=")
    if not eq or not name or name in AUTOPILOTS:
        raise argparse.ArgumentTypeError(f"expected name=folder (a name other than pid, lqr), got {text!r}")
    try:
        return name, model_folder(folder, f"--model {name}")
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def description() -> str:
    """The command's description: the module docstring's first paragraph, whole."""
    first = __doc__.split("\n\n")[0]
    return " ".join(first.replace("``", "").split())


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``python -m zagi.ablation``."""
    parser = argparse.ArgumentParser(prog="python -m zagi.ablation", description=description())
    parser.add_argument("--episodes", type=int, default=100,
                        help="episodes per line of the table, i.e. per (plant row, condition, policy), seeds 0 ... "
                             "episodes - 1 (default 100)")
    parser.add_argument("--robustness", action="store_true",
                        help="the robustness table (robustness.json, .md) instead of the ablation")
    parser.add_argument("--model", type=_model, action="append", default=[], metavar="NAME=MODEL",
                        help="a learned policy by name, its model a shipped model's name "
                             f"({', '.join(shipped_models())}) or a model folder (repeatable); the default: ppo, "
                             "the ideal-plant model, and with --robustness ppo and residual, the shipped ones")
    parser.add_argument("--out", default="docs/evaluation",
                        help="folder for ablation.json and ablation.md (robustness.json and .md with --robustness; "
                             "default docs/evaluation)")
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parse_positive(parser, argv, "episodes")
    shipped = {"ppo": SHIPPED_MODEL, "residual": SHIPPED_RESIDUAL} if args.robustness else {"ppo": SHIPPED_IDEAL}
    learned = {**shipped, **dict(args.model)}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    name = "robustness" if args.robustness else "ablation"
    document = ablation(args.episodes, steps=ROBUSTNESS if args.robustness else STEPS, learned=learned)
    (out / f"{name}.json").write_text(json.dumps(document, indent=1) + "\n")
    (out / f"{name}.md").write_text(markdown(document))
    print(markdown(document))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
