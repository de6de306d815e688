"""``python -m zagi.ablation``: what each item of the realistic plant does to each policy.

The plant grows one item at a time (``STEPS``): the thesis' ideal plant, + actuators, +
rotational gusts, + drag that never helps (= the realistic plant), + typical sensors. Each
policy (PID, LQR and the PPO model trained on the ideal plant, ``zagi.policies.SHIPPED_IDEAL``,
not retrained) flies the same seeded episodes on each, in calm air and in light turbulence,
both with a 4 m/s crosswind from the right. The
autopilots are designed for each row's plant (``zagi.policies``: a plant with actuators gets
the PID design chosen on the linear model with them, one whose drag never falls gets the
slowing pre-flare); the learned policy is the same network throughout.

Reported per (row, condition, policy): success and good-landing rates with their 95 % Wilson
intervals, the share of touchdowns failed as hard (``hard`` or ``sink``), the lateral
touchdown spread (std, m), and the pumping signature (``zagi.metrics.DitherSignature``:
the commanded elevon rate's 95th percentile and the mean of p·q, from the observation: the
gyros with typical sensors).
"""

from __future__ import annotations

import argparse
import json
import math
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from zagi.metrics import DitherSignature, format_rate
from zagi.policies import SHIPPED_IDEAL, make_policy
from zagi.rollout import Cell, cell_kwargs, run_episodes

__all__ = ["CONDITIONS", "STEPS", "ablation", "markdown"]

#: The rows: a name and the env keywords that make its plant.
STEPS: tuple[tuple[str, dict[str, Any]], ...] = (
    ("ideal", {"plant": "ideal"}),
    ("+ actuators", {"plant": "ideal", "actuators": True}),
    ("+ rotational gusts", {"plant": "ideal", "actuators": True, "rotational_gusts": True}),
    ("+ drag that never helps (realistic)", {"plant": "realistic"}),
    ("+ typical sensors", {"plant": "realistic", "sensors": "typical"}),
)
#: The conditions: calm air and light turbulence, 4 m/s crosswind from the right.
CONDITIONS: tuple[Cell, ...] = (Cell("none", 4.0), Cell("light", 4.0))
POLICIES = ("pid", "lqr", "ppo")


def _row(policy: str, kwargs: dict[str, Any], seeds: list[int], ppo: Any) -> dict[str, Any]:
    pilot = ppo if policy == "ppo" else make_policy(policy, kwargs)
    signature = DitherSignature()
    e = run_episodes(pilot, seeds, kwargs, on_step=signature)
    n = len(seeds)
    reasons = Counter(str(r) for r in e.end["reason"])
    landed = np.asarray(e.end["touchdown"], dtype=bool)
    lateral = np.asarray(e.end["lateral"])[landed]
    return {
        "episodes": n,
        "success": int(np.sum(e.end["success"])),
        "good": int(np.sum(e.end["good_landing"])),
        "hard": reasons.get("hard", 0) + reasons.get("sink", 0),
        "lateral_std": float(np.std(lateral)) if lateral.size > 1 else None,
        "elevon_rate_p95": signature.elevon_rate_p95,
        "mean_pq": signature.mean_pq,
        "reasons": dict(sorted(reasons.items())),
    }


def ablation(episodes: int = 100, seed: int = 0) -> dict[str, Any]:
    """Every (row, condition, policy) of the table on seeds seed … seed + episodes − 1."""
    seeds = list(range(seed, seed + episodes))
    ppo = make_policy("ppo", {}, SHIPPED_IDEAL)
    rows = []
    for name, plant in STEPS:
        for cell in CONDITIONS:
            kwargs = cell_kwargs(cell, plant)
            rows.append({
                "plant": name,
                "keywords": plant,
                "condition": cell.label,
                "policies": {p: _row(p, kwargs, seeds, ppo) for p in POLICIES},
            })
    return {"episodes": episodes, "seeds": [seeds[0], seeds[-1]], "rows": rows}


def _fmt(value: float | None, digits: int) -> str:
    return "–" if value is None or not math.isfinite(value) else f"{value:.{digits}f}"


def markdown(document: dict[str, Any]) -> str:
    """The table: one line per (row, condition, policy)."""
    lines = [
        f"{document['episodes']} episodes per line (seeds {document['seeds'][0]}–{document['seeds'][1]}), 4 m/s crosswind; "
        "rates with 95 % Wilson intervals.",
        "",
        "| plant | condition | policy | success | good | hard | lateral σ (m) | elevon rate p95 (°/s) | mean p·q (rad²/s²) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for row in document["rows"]:
        for policy, r in row["policies"].items():
            n = r["episodes"]
            lines.append(
                f"| {row['plant']} | {row['condition']} | {policy} | {format_rate(r['success'], n)} | "
                f"{format_rate(r['good'], n)} | {r['hard'] / n:.0%} | {_fmt(r['lateral_std'], 2)} | "
                f"{_fmt(r['elevon_rate_p95'], 0)} | {_fmt(r['mean_pq'], 4)} |"
            )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m zagi.ablation", description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--out", default="docs/evaluation", help="folder for ablation.json and ablation.md")
    args = parser.parse_args(argv)
    if args.episodes < 1:
        raise SystemExit("--episodes: expected a positive integer")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    document = ablation(args.episodes)
    (out / "ablation.json").write_text(json.dumps(document, indent=1) + "\n")
    (out / "ablation.md").write_text(markdown(document))
    print(markdown(document))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
