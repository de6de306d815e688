"""``python -m zagi.airframe_report``: the Markdown tables of ``docs/airframes.md``.

Three parts, each generated from the shipped airframes (``zagi.AIRFRAMES``):

- mode tables: the named linear modes (short period, phugoid, roll, spiral, Dutch roll:
  eigenvalue, natural frequency, damping ratio, time constant) of the Zagi at 13 m/s level
  and on the 4 deg approach, and of the X8 on its approach and at 18 m/s level, each with
  the published J_xz and with J_xz x 0.1;
- propulsion: the X8's approach speed and trim throttle with the published ducted fan and
  with PyFly's measured propulsion fit (a documented variant);
- the attribution grid: PID and LQR flown on the Zagi, on the Zagi with the X8's C_n_beta
  and C_n_r, on the X8 and on the X8 with J_xz x 0.1 (realistic plant), over turbulence none/light/moderate and a
  steady crosswind of 0 and 4 m/s from the right; N episodes per row, episode k reset with
  seed ``seed + k`` in every row; success and good-landing rates with their 95 % Wilson
  intervals and the count of each end reason.

``main`` prints the Markdown and returns it (``--out`` also writes it to a file).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from zagi import _core
from zagi.env import make_task_config
from zagi.metrics import format_rate
from zagi.policies import make_policy
from zagi.pages import replace_marked
from zagi.rollout import Cell, cell_kwargs, run_episodes

__all__ = [
    "ATTRIBUTION",
    "CROSSWINDS",
    "MODE_NAMES",
    "POLICIES",
    "PYFLY_PROPULSION",
    "TURBULENCE",
    "FlightCondition",
    "GridRow",
    "attribution_grid",
    "grid_table",
    "main",
    "mode_conditions",
    "mode_table",
    "propulsion_table",
    "report",
]

#: The modes tabulated, in this order (``zagi.Linearization.modes`` names).
MODE_NAMES: tuple[str, ...] = ("short_period", "phugoid", "roll", "spiral", "dutch_roll")
#: The grid's conditions and policies.
TURBULENCE: tuple[str, ...] = ("none", "light", "moderate")
CROSSWINDS: tuple[float, ...] = (0.0, 4.0)
POLICIES: tuple[str, ...] = ("pid", "lqr")
#: The X8's directional derivatives (Gryte et al. 2018; C_n_r winglet-corrected).
X8_YAW = {"c_n_beta": 0.0283, "c_n_r": -0.072}
#: PyFly's measured propulsion fit for the X8 (eivindeb/pyfly, x8_param.mat variant).
PYFLY_PROPULSION = {"c_prop": 0.248, "k_motor": 37.42, "k_t_p": 1.1871e-6, "k_omega": 797.1268}
#: The factor on the X8's J_xz of the sensitivity rows.
JXZ_FACTOR = 0.1


def _x8(jxz_factor: float = 1.0, **fields: Any) -> _core.Airframe:
    """The X8, its J_xz scaled by ``jxz_factor``, with further field overrides."""
    published = _core.Airframe.named("x8").to_dict()["jxz"]
    if jxz_factor == 1.0:
        return _core.Airframe("x8", **fields)
    return _core.Airframe("x8", jxz=jxz_factor * published, **fields)


#: The attribution grid's airframes: (label, airframe).
ATTRIBUTION: tuple[tuple[str, _core.Airframe], ...] = (
    ("Zagi", _core.Airframe.named("zagi")),
    ("Zagi + X8 C_n_beta, C_n_r", _core.Airframe("zagi", **X8_YAW)),
    ("X8", _core.Airframe.named("x8")),
    # Not an attribution step: how far the X8's rows rest on its "very rough" J_xz.
    (f"X8, J_xz × {JXZ_FACTOR:g}", _x8(JXZ_FACTOR)),
)


def approach(airframe: _core.Airframe) -> tuple[float, float]:
    """(approach speed m/s, glide slope rad) the landing task derives for ``airframe``."""
    config = make_task_config(airframe=airframe).to_dict()
    return float(config["approach_speed"]), float(config["glide_slope"])  # type: ignore[arg-type]


def stall_speed(airframe: _core.Airframe) -> float:
    """The airframe's stall speed (m/s) as the landing task computes it."""
    return float(_core.LandingTask(make_task_config(airframe=airframe)).stall_speed)


# -- modes -----------------------------------------------------------------------------------
@dataclass(frozen=True)
class FlightCondition:
    """A straight trim of one airframe: airspeed (m/s) and flight-path angle (rad)."""

    label: str
    airframe: _core.Airframe
    va: float
    gamma: float


def mode_conditions() -> list[FlightCondition]:
    """The mode tables' trims: the Zagi at 13 m/s level and on its approach, the X8 on its
    approach and at 18 m/s level, each X8 case with the published J_xz and with x 0.1."""
    zagi = _core.Airframe.named("zagi")
    va_z, slope = approach(zagi)
    conditions = [
        FlightCondition("Zagi, 13 m/s level", zagi, 13.0, 0.0),
        FlightCondition(f"Zagi, {va_z:g} m/s on the {math.degrees(slope):g}° approach", zagi, va_z, -slope),
    ]
    for factor, jxz in ((1.0, "published J_xz"), (JXZ_FACTOR, f"J_xz × {JXZ_FACTOR:g}")):
        x8 = _x8(factor)
        va_x, slope_x = approach(x8)
        conditions.append(FlightCondition(f"X8 ({jxz}), {va_x:g} m/s on the {math.degrees(slope_x):g}° approach",
                                          x8, va_x, -slope_x))
        conditions.append(FlightCondition(f"X8 ({jxz}), 18 m/s level", x8, 18.0, 0.0))
    return conditions


def _fmt(value: Any, digits: int = 3) -> str:
    """A figure, or a dash for None."""
    return "–" if value is None else f"{float(value):.{digits}f}"


def _eigenvalue(mode: dict[str, Any]) -> str:
    """``-7.003 ± 11.053j`` or ``-34.669``."""
    real, imag = float(mode["real"]), float(mode["imag"])
    return f"{real:.3f}" if imag == 0.0 else f"{real:.3f} ± {abs(imag):.3f}j"


def mode_rows(condition: FlightCondition) -> list[str]:
    """The Markdown rows of one condition's modes (``MODE_NAMES``)."""
    trim = _core.trim(condition.va, gamma=condition.gamma, airframe=condition.airframe)
    modes = {str(m["name"]): m for m in _core.linearize(trim).modes()}
    rows = []
    for name in MODE_NAMES:
        m = modes[name]
        rows.append(f"| {condition.label} | {name} | {_eigenvalue(m)} | {_fmt(m['wn'])} | {_fmt(m['zeta'])} "
                    f"| {_fmt(m['time_constant'])} |")
    return rows


def mode_table(conditions: Sequence[FlightCondition]) -> str:
    """The modes of every condition: eigenvalue (1/s), wn (rad/s), zeta, time constant (s)."""
    lines = ["| trim | mode | eigenvalue (1/s) | ω_n (rad/s) | ζ | τ (s) |", "|---|---|---|---|---|---|"]
    for condition in conditions:
        lines += mode_rows(condition)
    note = ("\nω_n = |λ|, ζ = −Re λ / |λ| (negative: unstable), τ = −1/λ for the real modes "
            "(`zagi.linearize(trim).modes()`; trims of `zagi.trim`, calm air, as published).\n")
    return "\n".join(lines) + "\n" + note


# -- propulsion --------------------------------------------------------------------------------
def propulsion_table() -> str:
    """The X8's approach speed and trim throttle with the published propulsion and with PyFly's fit."""
    lines = ["| X8 propulsion | approach speed (m/s) | δt on the approach | δt level at the approach speed "
             "| δt level at 18 m/s | δa on the approach (rad) |", "|---|---|---|---|---|---|"]
    for label, airframe in (("published (ducted fan, C_prop 1, k_motor 40)", _x8()),
                            ("PyFly fit (C_prop 0.248, k_motor 37.42, k_T_P 1.1871e-6, k_Ω 797.1268)",
                             _x8(**PYFLY_PROPULSION))):
        va, slope = approach(airframe)
        on_slope = _core.trim(va, gamma=-slope, airframe=airframe).controls
        level = _core.trim(va, airframe=airframe).controls["delta_t"]
        cruise = _core.trim(18.0, airframe=airframe).controls["delta_t"]
        lines.append(f"| {label} | {va:g} | {on_slope['delta_t']:.3f} | {level:.3f} | {cruise:.3f} "
                     f"| {on_slope['delta_a']:.5f} |")
    return "\n".join(lines) + "\n"


# -- the attribution grid ----------------------------------------------------------------------
@dataclass
class GridRow:
    """One airframe, cell and policy of the attribution grid."""

    airframe: str
    cell: Cell
    policy: str
    episodes: int
    successes: int
    good: int
    reasons: Counter[str] = field(default_factory=Counter)


def fly_row(label: str, airframe: _core.Airframe, cell: Cell, policy: str, seeds: list[int],
            wind_direction: Any = math.pi / 2) -> GridRow:
    """Flies one row: ``policy`` designed for the cell's task on ``airframe``, one episode per
    seed, the steady wind from ``wind_direction`` (the env's keyword: from the right by
    default; None draws it from any direction per episode)."""
    kwargs = {**cell_kwargs(cell, {"plant": "realistic", "airframe": airframe}), "wind_direction": wind_direction}
    episodes = run_episodes(make_policy(policy, kwargs), seeds, kwargs)
    success = [bool(s) for s in episodes.end["success"]]
    good = [bool(g) for g in episodes.end["good_landing"]]
    return GridRow(label, cell, policy, len(seeds), sum(success), sum(good),
                   Counter(str(r) for r in episodes.end["reason"]))


def attribution_grid(episodes: int, seed: int, progress: bool = False) -> list[GridRow]:
    """Every row of the grid (``ATTRIBUTION`` x ``TURBULENCE`` x ``CROSSWINDS`` x ``POLICIES``),
    each on the seeds ``seed`` ... ``seed + episodes - 1``."""
    seeds = list(range(seed, seed + episodes))
    rows = []
    for label, airframe in ATTRIBUTION:
        for turbulence in TURBULENCE:
            for crosswind in CROSSWINDS:
                for policy in POLICIES:
                    row = fly_row(label, airframe, Cell(turbulence, crosswind), policy, seeds)
                    if progress:
                        print(f"{label}, {row.cell.label}, {policy}: {row.successes}/{row.episodes}", file=sys.stderr, flush=True)
                    rows.append(row)
    return rows


#: The X8's calm-air acceptance: steady winds of these speeds (m/s) from any direction.
ANY_DIRECTION_WINDS = (0.0, 2.0, 4.0, 6.0)


def any_direction_grid(episodes: int, seed: int) -> list[GridRow]:
    """PID and LQR on the X8 in calm air, each wind speed of ``ANY_DIRECTION_WINDS`` drawn
    from any direction per episode, on the seeds ``seed`` ... ``seed + episodes - 1``."""
    seeds = list(range(seed, seed + episodes))
    x8 = _core.Airframe.named("x8")
    return [fly_row("X8", x8, Cell("none", w), policy, seeds, wind_direction=None)
            for w in ANY_DIRECTION_WINDS for policy in POLICIES]


def _reasons(counts: Counter[str]) -> str:
    """``sideslip 11, sink 5`` in the core's order of ``REASONS``."""
    return ", ".join(f"{r} {counts[r]}" for r in _core.REASONS if counts.get(r))


def grid_table(rows: Sequence[GridRow]) -> str:
    """The grid as Markdown: one row per airframe, cell and policy."""
    lines = ["| airframe | turbulence | crosswind (m/s) | policy | success (95 % CI) | good (95 % CI) | end reasons |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r.airframe} | {r.cell.turbulence} | {r.cell.crosswind:g} | {r.policy} "
                     f"| {format_rate(r.successes, r.episodes)} | {format_rate(r.good, r.episodes)} "
                     f"| {_reasons(r.reasons)} |")
    return "\n".join(lines) + "\n"


def summary_table(rows: Sequence[GridRow]) -> str:
    """Success rates (%) per airframe and policy (rows) and cell (columns)."""
    cells = list(dict.fromkeys(r.cell for r in rows))
    keys = list(dict.fromkeys((r.airframe, r.policy) for r in rows))
    rate = {(r.airframe, r.policy, r.cell): 100 * r.successes / r.episodes for r in rows}
    lines = ["| airframe | policy | " + " | ".join(c.label for c in cells) + " |", "|---|---|" + "---|" * len(cells)]
    for airframe, policy in keys:
        lines.append(f"| {airframe} | {policy} | " + " | ".join(f"{rate[(airframe, policy, c)]:.0f}" for c in cells) + " |")
    return "\n".join(lines) + "\n"


def _airframe_note() -> str:
    """Each grid airframe's stall and approach speed."""
    parts = []
    for label, airframe in ATTRIBUTION:
        va, slope = approach(airframe)
        parts.append(f"{label}: V_s {stall_speed(airframe):.2f} m/s, approach {va:g} m/s on {math.degrees(slope):g}°")
    return "; ".join(parts) + "."


# -- the report --------------------------------------------------------------------------------
def report(episodes: int, seed: int, progress: bool = False) -> str:
    """The whole Markdown report (modes, propulsion, attribution grid)."""
    rows = attribution_grid(episodes, seed, progress)
    winds = any_direction_grid(episodes, seed + episodes)
    return "\n".join([
        f"<!-- generated by `python -m zagi.airframe_report --episodes {episodes} --seed {seed}` -->",
        "### Linear modes", "", mode_table(mode_conditions()),
        "### X8 propulsion variants", "", propulsion_table(),
        "### Attribution grid", "",
        f"PID and LQR, realistic plant, {episodes} episodes per row (seeds {seed}…{seed + episodes - 1}, the same "
        f"in every row), steady crosswind from the right. {_airframe_note()}", "",
        "Success rate (%):", "", summary_table(rows),
        "Every row, with 95 % Wilson intervals and the episodes' end reasons (`good` and `success` "
        "are the landings; the rest name what ended the episode):", "", grid_table(rows),
        "### The X8 in calm air, wind from any direction", "",
        f"PID and LQR, realistic plant, calm air, a steady wind of the given speed from a direction drawn per "
        f"episode, {episodes} episodes per row (seeds {seed + episodes}…{seed + 2 * episodes - 1}); the "
        "crosswind column is the wind speed:", "", grid_table(winds),
    ])


def main(argv: Sequence[str] | None = None) -> str:
    """Command line: computes the report, prints it and returns it (``--out`` also writes it)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error("--episodes: expected a positive integer")
    if args.seed < 0:
        parser.error("--seed: expected a non-negative integer")
    text = report(args.episodes, args.seed, args.progress)
    print(text)
    if args.out is not None:
        args.out.write_text(text)
    if args.update is not None:
        args.update.write_text(replace_generated(args.update.read_text(), text))
    return text


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``python -m zagi.airframe_report``."""
    parser = argparse.ArgumentParser(prog="python -m zagi.airframe_report", description="The Markdown tables of docs/airframes.md.")
    parser.add_argument("--episodes", type=int, default=100, help="episodes per grid row (default 100)")
    parser.add_argument("--seed", type=int, default=20000, help="first episode seed (default 20000)")
    parser.add_argument("--out", type=Path, default=None, help="also write the Markdown to this file")
    parser.add_argument("--update", type=Path, default=None, metavar="DOC",
                        help="replace the generated part of DOC (e.g. docs/airframes.md) with the Markdown")
    parser.add_argument("--progress", action="store_true", help="print each grid row as it is flown (stderr)")
    return parser


#: Where the generated part of a document ends (it starts at the report's own first line).
END_MARK = "<!-- end of the generated tables -->"


def replace_generated(document: str, text: str) -> str:
    """``document`` with its generated part (from ``<!-- generated by`` to ``END_MARK``)
    replaced by ``text``; ValueError when the document has no such part."""
    return replace_marked(document, "<!-- generated by", END_MARK, text)


if __name__ == "__main__":
    main()
