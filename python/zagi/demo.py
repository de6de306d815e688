"""``zagi fly``: the Zagi released from its level trim into light Dryden turbulence, then
the PID and LQR autolands compared on the same seeds. (``zagi demo`` is the main job, the
PID vs LQR vs PPO evaluation of ``zagi.evaluate``; this module keeps its historical name.)

The first part is open loop (trim controls held), 60 s at 100 Hz, so the summary shows how
much the gusts alone disturb the airframe. The second lands with each autopilot in calm
air and in light turbulence with a 4 m/s crosswind and prints the touchdown figures.

Both fly ``plant`` (a preset of ``zagi.PLANTS``; ``docs/plant.md``), the realistic plant by
default as in ``zagi evaluate``, and the output names it and the airframe. The autolands are
landing episodes on that plant (``zagi.simulate.run``). The open-loop flight is the bare
6-DoF simulator (``zagi.Simulator``) with the plant's deflection drag (for the realistic
plant ``absolute``, whose trim needs more throttle); with the controls held the servos and
delay of the realistic plant change nothing, and the simulator has translational gusts only
(the landings fly the plant's rotational gusts too).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

import zagi
from zagi.metrics import distribution, format_rate
from zagi.plots import plot_flight

VA, DURATION, DT = 13.0, 60.0, 0.01
#: The autoland table flies seeds seed ... seed + LANDING_SEEDS - 1.
LANDING_SEEDS = 10


#: The airframe ``zagi fly`` flies.
AIRFRAME = "zagi"


def deflection_drag(plant: str) -> str:
    """The deflection drag form of ``plant`` on the flown airframe (the landing task's)."""
    from zagi.env import make_task_config

    return str(make_task_config(plant=plant, airframe=AIRFRAME).to_dict()["deflection_drag"])


def fly(seed: int, plant: str = "realistic") -> tuple[dict, np.ndarray, list[str]]:
    airframe = zagi.Airframe(AIRFRAME, deflection_drag=deflection_drag(plant))
    trim = zagi.trim(VA, airframe=airframe)
    wind = zagi.Wind(steady_ned=(0.0, 0.0, 0.0), turbulence="light")
    sim = zagi.Simulator(model="six_dof", airframe=airframe, wind=wind, dt=DT, seed=seed)
    sim.reset(trim.state)
    controls = {k: trim.controls[k] for k in ("delta_e", "delta_a", "delta_t")}
    names = ["t", "pn", "pe", "h", "va", "alpha", "beta", "phi", "theta", "psi", "gust_u", "gust_v", "gust_w"]
    rows = []
    for _ in range(int(round(DURATION / DT))):
        sim.step(controls)
        s, o = sim.state, sim.outputs
        rows.append([sim.time, s["pn"], s["pe"], o["h"], o["va"], o["alpha"], o["beta"], o["phi"], o["theta"],
                     o["psi"], o["gust_u"], o["gust_v"], o["gust_w"]])
    return {"trim": trim}, np.array(rows), names


def summarize(data: np.ndarray, names: list[str]) -> dict[str, float]:
    col = {n: data[:, i] for i, n in enumerate(names)}
    return {
        "altitude change [m]": col["h"][-1] - col["h"][0],
        "airspeed mean [m/s]": col["va"].mean(),
        "airspeed std [m/s]": col["va"].std(),
        "alpha range [deg]": math.degrees(np.ptp(col["alpha"])),
        "roll max |phi| [deg]": math.degrees(np.abs(col["phi"]).max()),
        "pitch range [deg]": math.degrees(np.ptp(col["theta"])),
        "gust sigma u, v, w [m/s]": (col["gust_u"].std(), col["gust_v"].std(), col["gust_w"].std()),
    }


def landing_table(seeds: range, plant: str = "realistic") -> None:
    from zagi import simulate

    print(f"\nAutoland of the {AIRFRAME} on the {plant} plant, {len(seeds)} seeds per row (success per docs/landing.md "
          "with its 95 % interval; touchdown means):")
    print(f"  {'controller':<10} {'conditions':<30} {'success':>13} {'sink m/s':>9} {'x m':>7} {'|y| m':>7} {'|roll| deg':>11}")
    for controller in simulate.CONTROLLERS:
        for turbulence, crosswind in (("none", 0.0), ("light", 4.0)):
            tds, success = [], []
            for s in seeds:
                landing = simulate.run("landing", controller, turbulence=turbulence, crosswind=crosswind, seed=s,
                                       plant=plant, airframe=AIRFRAME)["landing"]
                success.append(landing is not None and bool(landing["verdict"]["success"]))
                if landing is not None:
                    tds.append(landing["touchdown"])

            def mean(key: str, f: Callable[[float], float] = lambda v: v) -> float:
                value = distribution([f(t[key]) for t in tds])["mean"]
                return math.nan if value is None else float(value)

            cond = f"turbulence {turbulence}, crosswind {crosswind:g}"
            print(f"  {controller:<10} {cond:<30} {format_rate(sum(success), len(success)):>13} {mean('sink_rate'):>9.2f} "
                  f"{mean('along_track'):>7.1f} {mean('lateral', abs):>7.2f} {mean('roll', lambda v: abs(math.degrees(v))):>11.1f}")


def check_seed(seed: int) -> None:
    """ValueError naming ``seed`` unless it and the landing table's seeds are u64 seeds."""
    from zagi.evaluate import MAX_SEED

    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED - LANDING_SEEDS + 1:
        raise ValueError(f"seed: the autolands fly seeds seed ... seed + {LANDING_SEEDS - 1}, so seed must be an "
                         f"integer from 0 to 2**64 - {LANDING_SEEDS}, got {seed!r}")


def check_plant(plant: str) -> None:
    """ValueError naming ``plant`` unless it is a preset of ``zagi.PLANTS``."""
    if plant not in zagi.PLANTS:
        raise ValueError(f"plant: expected one of {', '.join(zagi.PLANTS)}, got {plant!r}")


def run_demo(out: Path, seed: int = 1, plant: str = "realistic") -> None:
    """The flight and the autoland table on ``plant`` (default realistic, as ``zagi
    evaluate``); writes ``flight.csv`` and ``flight.png`` to ``out``. The seed and plant are
    checked and the folder made before anything flies."""
    check_seed(seed)
    check_plant(plant)
    out.mkdir(parents=True, exist_ok=True)
    meta, data, names = fly(seed, plant)
    trim = meta["trim"]
    print(f"The {AIRFRAME} on the {plant} plant (docs/plant.md; zagi fly --plant)")
    print(f"Level trim at {VA:g} m/s ({deflection_drag(plant)} deflection drag): alpha = {math.degrees(trim.alpha):.2f} deg, "
          f"delta_e = {math.degrees(trim.controls['delta_e']):.2f} deg, delta_t = {trim.controls['delta_t']:.3f}")
    print(f"{DURATION:g} s open loop in light turbulence (seed {seed}; the bare simulator: the {plant} plant's drag, "
          "translational gusts):")
    for key, value in summarize(data, names).items():
        text = ", ".join(f"{v:.3f}" for v in value) if isinstance(value, tuple) else f"{value:.3f}"
        print(f"  {key:<28} {text}")
    with open(out / "flight.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(names)
        writer.writerows(data.tolist())
    title = f"Zagi ({plant} plant) from level trim at {VA:g} m/s, open loop, light MIL-F-8785C turbulence"
    plot_flight(data, names, title, out / "flight.png")
    print(f"wrote {out / 'flight.csv'} and {out / 'flight.png'}")
    landing_table(range(seed, seed + LANDING_SEEDS), plant)
