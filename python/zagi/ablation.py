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

``--robustness --airframe x8`` (``x8_robustness``) flies the X8 behind the EKF's estimate, its
shipped PPO (``zagi.policies.SHIPPED_X8``) beside PID, LQR and TECS, then one condition at
a time that its training never met: a longer delay, slower servos, another approach speed and
glide slope, a wider start; in calm air, light turbulence with a 4 and a 6 m/s crosswind
(``robustness_x8.json``, ``.md``).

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
    SHIPPED_X8,
    load_learned,
    make_policy,
    model_folder,
    shipped_models,
)
from zagi.pages import parse_positive
from zagi.rollout import Cell, cell_kwargs, run_episodes

__all__ = ["CONDITIONS", "ROBUSTNESS", "STEPS", "X8_CONDITIONS", "ablation", "markdown", "x8_robustness"]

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
#: The X8 table's conditions and autopilots: a 6 m/s crosswind too (its PPO trained on 0-4 m/s).
X8_CONDITIONS: tuple[Cell, ...] = (*CONDITIONS, Cell("light", 6.0))
X8_AUTOPILOTS = ("pid", "lqr", "tecs")
#: How far outside the X8 PPO's training each of its rows goes: servos at 0.6 of the
#: preset's natural frequency and rate (training drew them within +-30 %), one control step
#: of delay past its 0-2, 1 m/s over the approach speed, 1 deg steeper, twice the start's
#: dispersion.
SLOW_SERVOS = 0.6
EXTRA_SPEED = 1.0
STEEPER = math.radians(1.0)


def x8_robustness() -> tuple[tuple[str, dict[str, Any]], ...]:
    """The X8 table's rows: behind the EKF, then one condition at a time outside its PPO's
    training, each derived from the X8's own task (its servos, approach speed and glide
    slope as ``make_task_config`` derives them)."""
    base: dict[str, Any] = {"plant": "realistic", "airframe": "x8", "sensors": "ekf"}
    task: dict[str, Any] = make_task_config(**base).to_dict()
    servos = dict(task["actuators"])
    slow = {**servos, "natural_frequency": SLOW_SERVOS * servos["natural_frequency"],
            "rate_limit": SLOW_SERVOS * servos["rate_limit"],
            "throttle_time_constant": servos["throttle_time_constant"] / SLOW_SERVOS}
    speed, slope = task["approach_speed"] + EXTRA_SPEED, task["glide_slope"] + STEEPER
    return (
        ("ekf", base),
        ("action_delay=3 (60 ms)", {**base, "action_delay": 3}),
        (f"servos x{SLOW_SERVOS:g} ({math.degrees(slow['rate_limit']):.0f} deg/s)", {**base, "actuators": slow}),
        (f"approach_speed={speed:g} m/s", {**base, "approach_speed": speed}),
        (f"glide_slope={math.degrees(slope):g} deg", {**base, "glide_slope": slope}),
        ("dispersion=2", {**base, "dispersion": 2.0}),
    )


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
             learned: dict[str, Path] | None = None, conditions: tuple[Cell, ...] = CONDITIONS,
             autopilots: tuple[str, ...] = AUTOPILOTS) -> dict[str, Any]:
    """Every (row of ``steps``, condition, policy) on seeds seed … seed + episodes − 1; the
    policies are the ``autopilots`` and the model folders of ``learned`` by name (default:
    ``ppo``, the ideal-plant model)."""
    seeds = list(range(seed, seed + episodes))
    models = {"ppo": SHIPPED_IDEAL} if learned is None else dict(learned)
    rows = []
    for name, plant in steps:
        for cell in conditions:
            kwargs = cell_kwargs(cell, plant)
            rows.append({
                "plant": name,
                "keywords": plant,
                "condition": cell.label,
                "policies": {p: _row(p, kwargs, seeds, models) for p in (*autopilots, *models)},
            })
    return {"episodes": episodes, "seeds": [seeds[0], seeds[-1]], "rows": rows,
            "models": {name: model_record(Path(folder)) for name, folder in models.items()}}


def _fmt(value: float | None, digits: int) -> str:
    return "–" if value is None or not math.isfinite(value) else f"{value:.{digits}f}"


def markdown(document: dict[str, Any]) -> str:
    """The table: one line per (row, condition, policy)."""
    winds = sorted({row["condition"].partition(", ")[2] for row in document["rows"]})
    wind = f"{winds[0]} crosswind" if len(winds) == 1 else "the condition's crosswind from the right"
    lines = [
        f"{document['episodes']} episodes per line (seeds {document['seeds'][0]}–{document['seeds'][1]}), {wind}; "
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
    parser.add_argument("--airframe", choices=("zagi", "x8"), default="zagi",
                        help="with --robustness: x8 flies the X8's table (robustness_x8.json, .md: behind the EKF, "
                             "its shipped PPO beside PID, LQR and TECS; default zagi)")
    parser.add_argument("--out", default="docs/evaluation",
                        help="folder for ablation.json and ablation.md (robustness.json and .md with --robustness; "
                             "default docs/evaluation)")
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parse_positive(parser, argv, "episodes")
    x8 = args.airframe == "x8"
    if x8 and not args.robustness:
        parser.error("--airframe x8: only with --robustness (the ablation flies the Zagi)")
    if x8:
        shipped = {"ppo": SHIPPED_X8}
    elif args.robustness:
        shipped = {"ppo": SHIPPED_MODEL, "residual": SHIPPED_RESIDUAL}
    else:
        shipped = {"ppo": SHIPPED_IDEAL}
    learned = {**shipped, **dict(args.model)}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    name = "robustness_x8" if x8 else "robustness" if args.robustness else "ablation"
    if x8:
        document = ablation(args.episodes, steps=x8_robustness(), learned=learned, conditions=X8_CONDITIONS,
                            autopilots=X8_AUTOPILOTS)
    else:
        document = ablation(args.episodes, steps=ROBUSTNESS if args.robustness else STEPS, learned=learned)
    (out / f"{name}.json").write_text(json.dumps(document, indent=1) + "\n")
    (out / f"{name}.md").write_text(markdown(document))
    print(markdown(document))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
