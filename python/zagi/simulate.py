"""The thesis' four simulations (straight level flight, constant-altitude turn, turn with a
constant climb rate, landing) with the PID or LQR autopilot: CSV time series, PNG plots and
a metrics JSON. The flying happens in Rust (``zagi._core.run_scenario``, which also computes
the tracking metrics); the control effort and variation are ``zagi.metrics``' (the
evaluation's definitions); this module writes the files (the plot is
``zagi.plots.plot_scenario``).

Every scenario flies the thesis' plant (``ideal``) by default. The landing can fly another
(``plant``, ``sensors``: ``zagi.PLANTS``, ``zagi.SENSOR_SUITES``; ``docs/plant.md``): it is
then the landing task's episode flown by that plant's reference policy; ``zagi simulate``
lands on the realistic plant unless ``--plant`` says otherwise, as ``zagi evaluate`` and
``zagi fly`` do. The thesis' cruise scenarios (:data:`CRUISE`) fly only the thesis' plant.
The metrics JSON names the plant flown (``plant``, ``sensors``) and, for the landing, how the
episode ended (``end``: outcome and reason, also without a touchdown).
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from zagi import _core
from zagi.metrics import control_effort, control_variation
from zagi.plots import plot_scenario

#: The core's scenarios, spelled for the command line (``climbing-turn``).
SCENARIOS: tuple[str, ...] = tuple(s.replace("_", "-") for s in _core.SCENARIOS)
CONTROLLERS: tuple[str, ...] = _core.CONTROLLERS
#: The thesis' cruise scenarios (all but the landing): they fly the thesis' plant only.
CRUISE: tuple[str, ...] = tuple(s for s in SCENARIOS if s != "landing")


def plant_flown(scenario: str, plant: str | None = None) -> str:
    """The plant preset ``scenario`` flies for the ``plant`` asked: the landing's ``plant``
    (None: the thesis' plant, ``ideal``), ``ideal`` for the thesis' cruise scenarios."""
    return (plant or "ideal") if scenario == "landing" else "ideal"


def run(scenario: str, controller: str, *, turbulence: str = "none", crosswind: float = 0.0,
        seed: int = 1, plant: str | None = None, sensors: str | None = None, airframe: str = "zagi") -> dict[str, Any]:
    """Runs one scenario (``airframe``: a name of ``zagi.AIRFRAMES``; the landing flies at the
    airframe's derived approach speed); returns ``columns`` (name -> array), ``modes``, ``metrics`` and,
    for landings, ``landing`` (``touchdown`` figures and ``verdict``, None without a
    touchdown) and ``end`` (the episode's ``outcome`` and ``reason``)."""
    samples, names, modes, summary = _core.run_scenario(
        scenario.replace("-", "_"), controller, turbulence=turbulence, crosswind=crosswind, seed=seed,
        plant=plant, sensors=sensors, airframe=airframe)
    result: dict[str, Any] = json.loads(summary)
    result["columns"] = {name: samples[:, i] for i, name in enumerate(names)}
    result["modes"] = modes
    # Control effort and variation as the evaluation defines them (zagi.metrics), of the
    # commands as normalized actions, one per sample.
    c = result["columns"]
    actions = np.array([_core.controls_to_action(u) for u in zip(c["delta_e"], c["delta_a"], c["delta_t"])])
    result["metrics"]["control_effort"] = control_effort(actions)
    result["metrics"]["control_variation"] = control_variation(actions)
    return result


def write_csv(result: dict[str, Any], path: Path) -> None:
    columns = result["columns"]
    names = list(columns)
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow([*names, "mode"])
        for i, mode in enumerate(result["modes"]):
            writer.writerow([f"{columns[n][i]:.6g}" for n in names] + [mode])


def metrics_report(result: dict[str, Any], scenario: str, controller: str, turbulence: str,
                   crosswind: float, seed: int) -> dict[str, Any]:
    return {
        "scenario": scenario,
        "controller": controller,
        "turbulence": turbulence,
        "crosswind": crosswind,
        "seed": seed,
        "metrics": result["metrics"],
        "landing": result["landing"],
        "end": result.get("end"),
    }


def simulate_to(out: Path, scenario: str, controller: str, *, turbulence: str = "none",
                crosswind: float = 0.0, seed: int = 1, plant: str | None = None,
                sensors: str | None = None, airframe: str = "zagi") -> dict[str, Any]:
    """Runs a scenario and writes ``<scenario>_<controller>.{csv,png,json}`` under ``out``."""
    if scenario not in SCENARIOS:
        raise ValueError(f"scenario: unknown '{scenario}'; expected one of {', '.join(SCENARIOS)}")
    if controller not in CONTROLLERS:
        raise ValueError(f"controller: unknown '{controller}'; expected one of {', '.join(CONTROLLERS)}")
    if not math.isfinite(crosswind):
        raise ValueError("crosswind: must be finite")
    out.mkdir(parents=True, exist_ok=True)
    result = run(scenario, controller, turbulence=turbulence, crosswind=crosswind, seed=seed, plant=plant,
                 sensors=sensors, airframe=airframe)
    stem = out / f"{scenario}_{controller}" if airframe == "zagi" else out / f"{airframe}_{scenario}_{controller}"
    write_csv(result, stem.with_suffix(".csv"))
    report = {"airframe": airframe, "plant": plant_flown(scenario, plant),
              "sensors": (sensors or "ideal") if scenario == "landing" else "ideal",
              **metrics_report(result, scenario, controller, turbulence, crosswind, seed)}
    stem.with_suffix(".json").write_text(json.dumps(report, indent=2, allow_nan=False))
    title = (f"{airframe}, {report['plant']} plant: {scenario} with {controller.upper()}, turbulence {turbulence}, "
             f"crosswind {crosswind:g} m/s, seed {seed}")
    plot_scenario(result, title, stem.with_suffix(".png"))
    return report
