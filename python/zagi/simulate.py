"""The thesis' four simulations (straight level flight, constant-altitude turn, turn with a
constant climb rate, landing) with the PID or LQR autopilot: CSV time series, PNG plots and
a metrics JSON. The flying happens in Rust (``zagi._core.run_scenario``); this module
writes the files.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from zagi import _core

SCENARIOS = ("straight", "turn", "climbing-turn", "landing")
CONTROLLERS = ("pid", "lqr")


def run(scenario: str, controller: str, *, turbulence: str = "none", crosswind: float = 0.0,
        seed: int = 1) -> dict[str, Any]:
    """Runs one scenario; returns ``columns`` (name -> array), ``modes``, ``metrics`` and,
    for landings, ``landing`` (``touchdown`` figures and ``verdict``)."""
    return _core.run_scenario(scenario.replace("-", "_"), controller, turbulence=turbulence,
                              crosswind=crosswind, seed=seed)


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
    }


def plot(result: dict[str, Any], title: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    c = result["columns"]
    t = c["t"]
    fig, ax = plt.subplots(3, 2, figsize=(12, 10))
    ax[0, 0].plot(c["y"], c["x"])
    ax[0, 0].set(xlabel="cross-track y [m]", ylabel="along-track x [m]", title="ground track")
    ax[0, 0].axis("equal")
    if result["landing"] is not None:
        ax[0, 0].plot([0.0], [0.0], "k+", markersize=12, label="aim point")
        ax[0, 0].legend()
    ax[0, 1].plot(t, c["h"], label="h")
    ax[0, 1].plot(t, c["h_ref"], "--", label="reference")
    ax[0, 1].set(xlabel="t [s]", ylabel="h [m]", title="altitude")
    ax[0, 1].legend()
    ax[1, 0].plot(t, np.degrees(c["phi"]), label="roll")
    ax[1, 0].plot(t, np.degrees(c["theta"]), label="pitch")
    ax[1, 0].plot(t, np.degrees(c["alpha"]), label="alpha")
    ax[1, 0].set(xlabel="t [s]", ylabel="[deg]", title="attitude")
    ax[1, 0].legend()
    ax[1, 1].plot(t, c["va"], label="Va")
    ax[1, 1].plot(t, c["va_ref"], "--", label="reference")
    ax[1, 1].set(xlabel="t [s]", ylabel="[m/s]", title="airspeed")
    ax[1, 1].legend()
    ax[2, 0].plot(t, np.degrees(c["delta_e"]), label="delta_e")
    ax[2, 0].plot(t, np.degrees(c["delta_a"]), label="delta_a")
    ax[2, 0].set(xlabel="t [s]", ylabel="[deg]", title="surfaces")
    ax[2, 0].legend()
    ax[2, 1].plot(t, c["delta_t"])
    ax[2, 1].set(xlabel="t [s]", ylabel="delta_t", title="throttle", ylim=(-0.05, 1.05))
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def simulate_to(out: Path, scenario: str, controller: str, *, turbulence: str = "none",
                crosswind: float = 0.0, seed: int = 1) -> dict[str, Any]:
    """Runs a scenario and writes ``<scenario>_<controller>.{csv,png,json}`` under ``out``."""
    if scenario not in SCENARIOS:
        raise ValueError(f"scenario: unknown '{scenario}'; expected one of {', '.join(SCENARIOS)}")
    if controller not in CONTROLLERS:
        raise ValueError(f"controller: unknown '{controller}'; expected one of {', '.join(CONTROLLERS)}")
    if not math.isfinite(crosswind):
        raise ValueError("crosswind: must be finite")
    out.mkdir(parents=True, exist_ok=True)
    result = run(scenario, controller, turbulence=turbulence, crosswind=crosswind, seed=seed)
    stem = out / f"{scenario}_{controller}"
    write_csv(result, stem.with_suffix(".csv"))
    report = metrics_report(result, scenario, controller, turbulence, crosswind, seed)
    stem.with_suffix(".json").write_text(json.dumps(report, indent=2, allow_nan=False))
    title = f"{scenario} with {controller.upper()}, turbulence {turbulence}, crosswind {crosswind:g} m/s, seed {seed}"
    plot(result, title, stem.with_suffix(".png"))
    return report
