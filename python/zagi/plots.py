"""Every figure the package writes, as PNG files, drawn on matplotlib's Agg canvas without
pyplot's global state (matplotlib is imported only when a figure is drawn):

- ``zagi evaluate``: touchdown points on the runway, sink-rate histograms, success and good
  rates (with their 95 % Wilson intervals) against crosswind, and trajectories;
- ``zagi train``: the learning curve of the periodic evaluation, and several runs' curves
  beside their drifts (the dither signature and the exploration std);
- ``zagi sweep``: the learning curves of each configuration across training seeds (their
  interquartile mean with its bootstrap interval);
- ``zagi simulate``: the time series of one of the thesis' scenarios;
- ``zagi demo``: the open-loop flight.

The touchdown zones and sink-rate limits drawn are the core's ``TOUCHDOWN_CRITERIA``. (The
env's own ``render`` drawing lives in ``zagi.env``.)
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

import numpy as np

from zagi import _core
from zagi.env import ZagiLandingEnv
from zagi.metrics import count, wilson_interval
from zagi.rollout import Cell, Episodes, cell_kwargs, touchdown_values

__all__ = [
    "plot_flight",
    "plot_learning_curve",
    "plot_run_drifts",
    "plot_scenario",
    "plot_sink_rates",
    "plot_success_rates",
    "plot_sweep_curves",
    "plot_touchdowns",
    "plot_trajectories",
]

_OUTCOME_COLORS = {"good": "tab:green", "success": "tab:blue", "fail": "tab:orange", "crash": "tab:red"}
_POLICY_COLORS = {"pid": "tab:blue", "lqr": "tab:orange", "tecs": "tab:red", "ppo": "tab:green", "residual": "tab:purple"}


def _figure(width: float, height: float, layout: Literal["constrained"] | None = "constrained") -> Any:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout=layout)
    FigureCanvasAgg(fig)
    return fig


def _interval_bars(successes: list[int], n: list[int]) -> np.ndarray:
    """Error-bar lengths (2, k) in percent below and above each rate: its Wilson interval."""
    bars = np.zeros((2, len(n)))
    for j, (k, m) in enumerate(zip(successes, n)):
        lo, hi = wilson_interval(k, m)
        bars[:, j] = 100 * (k / m - lo), 100 * (hi - k / m)
    return bars


# -- zagi evaluate ----------------------------------------------------------------------------
def _zones(ax: Any) -> None:
    """The touchdown zones of the criteria (success and good boxes) and the centreline."""
    from matplotlib.patches import Rectangle

    c = _core.TOUCHDOWN_CRITERIA
    for along, lateral, color, alpha, label in (
        (c["along"], c["max_lateral"], "tab:blue", 0.08, "success zone"),
        (c["good_along"], c["good_lateral"], "tab:green", 0.15, "good zone"),
    ):
        lo, hi = along
        ax.add_patch(Rectangle((lo, -lateral), hi - lo, 2 * lateral, color=color, alpha=alpha, label=label))
    ax.axhline(0.0, color="0.5", lw=0.8, ls="--")
    ax.axvline(0.0, color="0.5", lw=0.8, ls=":")


def plot_touchdowns(path: Path, results: dict[str, dict[Cell, Episodes]]) -> None:
    """Touchdown points on the runway, one panel per policy, all cells, coloured by outcome."""
    fig = _figure(5.0 * len(results), 4.0)
    axes = fig.subplots(1, len(results), sharex=True, sharey=True, squeeze=False)[0]
    for ax, (name, by_cell) in zip(axes, results.items()):
        _zones(ax)
        landed = 0
        for outcome, color in _OUTCOME_COLORS.items():
            xs, ys = [], []
            for e in by_cell.values():
                mask = np.asarray(e.end["touchdown"], dtype=np.bool_) & (e.end["outcome"] == outcome)
                xs.append(e.end["along_track"][mask])
                ys.append(e.end["lateral"][mask])
            x, y = np.concatenate(xs), np.concatenate(ys)
            landed += len(x)
            ax.scatter(x, y, s=8, color=color, alpha=0.6, label=f"{outcome} ({len(x)})")
        total = sum(len(e.seeds) for e in by_cell.values())
        ax.set(title=f"{name.upper()}: {landed} of {total} touched down", xlabel="along-track x (m)", ylabel="lateral y (m, right)")
        ax.yaxis.set_inverted(True)  # y to the right: the view from above, runway heading to the right
        ax.legend(fontsize=7, loc="lower right")
    fig.savefig(path, dpi=110)


def plot_sink_rates(path: Path, results: dict[str, dict[Cell, Episodes]], cells: list[Cell]) -> None:
    """Touchdown sink-rate histograms, one panel per turbulence level (crosswinds pooled),
    with the criteria's good, success and crash limits."""
    c = _core.TOUCHDOWN_CRITERIA
    levels = list(dict.fromkeys(cell.turbulence for cell in cells))
    fig = _figure(4.5 * len(levels), 3.6)
    axes = fig.subplots(1, len(levels), sharey=True, squeeze=False)[0]
    bins = np.arange(0.0, 2.6, 0.1)
    for ax, level in zip(axes, levels):
        for name, by_cell in results.items():
            sink = [touchdown_values(e)["sink_rate"] for cell, e in by_cell.items() if cell.turbulence == level]
            values = np.clip(np.concatenate(sink), 0.0, bins[-1] - 1e-9)
            ax.hist(values, bins=bins, histtype="step", lw=1.5, color=_POLICY_COLORS[name], label=name.upper())
        for limit, text in ((c["good_sink"], "good"), (c["max_sink"], "success"), (c["crash_sink"], "crash")):
            ax.axvline(limit, color="0.4", lw=0.8, ls="--")
            ax.text(limit, 1.0, f" {text}", transform=ax.get_xaxis_transform(), fontsize=7, va="top")
        ax.set(title=f"turbulence: {level}", xlabel=f"touchdown sink rate (m/s; last bin: {bins[-2]:.1f} and above)",
               ylabel="touchdowns")
        ax.legend(fontsize=8)
    fig.savefig(path, dpi=110)


def plot_success_rates(path: Path, document: dict[str, Any]) -> None:
    """Success (solid, with its 95 % Wilson interval) and good-landing (dashed) rates
    against crosswind, per turbulence level, from the ``zagi evaluate`` JSON document."""
    levels = document["conditions"]["turbulence"]
    fig = _figure(4.5 * len(levels), 3.6)
    axes = fig.subplots(1, len(levels), sharey=True, squeeze=False)[0]
    policies = document["policies"]
    for ax, level in zip(axes, levels):
        cells = [c for c in document["cells"] if c["turbulence"] == level]
        winds = np.array([c["crosswind"] for c in cells], dtype=np.float64)
        # The policies side by side at each crosswind, so that their intervals do not overlap.
        dodge = 0.02 * (float(np.ptp(winds)) or 1.0)
        for j, name in enumerate(policies):
            color = _POLICY_COLORS[name]
            x = winds + dodge * (j - (len(policies) - 1) / 2)
            records = [c["policies"][name] for c in cells]
            n = [r["episodes"] for r in records]
            success = [count(r["success_rate"], m) for r, m in zip(records, n)]
            ax.errorbar(x, [100 * r["success_rate"] for r in records], yerr=_interval_bars(success, n), fmt="o-",
                        color=color, capsize=3, label=f"{name.upper()} success (95 % CI)")
            ax.plot(x, [100 * r["good_rate"] for r in records], "s--", color=color, alpha=0.6, label=f"{name.upper()} good")
        ax.set(title=f"turbulence: {level}", xlabel="crosswind (m/s)", ylabel="% of episodes", ylim=(-3, 103))
        ax.legend(fontsize=7)
    fig.savefig(path, dpi=110)


def plot_trajectories(path: Path, results: dict[str, dict[Cell, Episodes]], cells: list[Cell]) -> None:
    """The kept tracks in ``cells``: side view (h against x) and top view (y against x), one
    row per cell and policy."""
    rows = [(cell, name) for cell in cells for name in results]
    fig = _figure(11.0, 2.6 * len(rows))
    axes = fig.subplots(len(rows), 2, squeeze=False)
    for (side, top), (cell, name) in zip(axes, rows):
        h_aim, tan_gs = ZagiLandingEnv(**cell_kwargs(cell)).glide_path
        e = results[name][cell]
        x_lo = min([-50.0] + [float(t[:, 0].min()) for t in e.tracks]) - 10.0
        # Enough points that the kink where the path meets the ground (x = h_aim / tan) is drawn.
        xs = np.linspace(x_lo, 60.0, 200)
        side.plot(xs, np.maximum(h_aim - xs * tan_gs, 0.0), "--", color="0.5", lw=1, label="glide path")
        side.axhline(0.0, color="saddlebrown", lw=1.5)
        _zones(top)
        for k, t in enumerate(e.tracks):
            side.plot(t[:, 0], t[:, 2], lw=1.2, label=f"seed {e.seeds[k]}: {e.end['outcome'][k]}")
            top.plot(t[:, 0], t[:, 1], lw=1.2)
        side.set(title=f"{name.upper()}, turbulence {cell.turbulence}, crosswind {cell.crosswind:g} m/s: side view",
                 xlabel="x (m)", ylabel="h (m)", xlim=(x_lo, 60.0))
        top.set(title="top view", xlabel="x (m)", ylabel="y (m, right)", xlim=(x_lo, 60.0))
        top.yaxis.set_inverted(True)
        side.legend(fontsize=7)
    fig.savefig(path, dpi=110)


# -- zagi train -------------------------------------------------------------------------------
def plot_learning_curve(path: Path, rows: list[dict[str, float]], episodes: int | None = None) -> None:
    """Success and good-landing rates, and the evaluation return, against training steps;
    with ``episodes`` (per evaluation) the success rate's 95 % Wilson interval as a band."""
    fig = _figure(10, 3.8)
    rate, ret = fig.subplots(1, 2)
    steps = np.array([r["timesteps"] for r in rows]) / 1e6
    rate.plot(steps, [100 * r["success_rate"] for r in rows], "o-", label="success")
    if episodes:
        bounds = np.array([wilson_interval(count(r["success_rate"], episodes), episodes) for r in rows]).reshape(-1, 2)
        rate.fill_between(steps, 100 * bounds[:, 0], 100 * bounds[:, 1], alpha=0.2, label="success, 95 % CI")
    rate.plot(steps, [100 * r["good_rate"] for r in rows], "s--", label="good landing")
    rate.set(xlabel="training steps (millions)", ylabel="% of evaluation episodes", ylim=(-3, 103), title="evaluation rates")
    rate.legend()
    mean = np.array([r["return_mean"] for r in rows])
    std = np.array([r["return_std"] for r in rows])
    ret.plot(steps, mean, "o-", label="evaluation (deterministic)")
    ret.fill_between(steps, mean - std, mean + std, alpha=0.2)
    ret.plot(steps, [r["train_return_mean"] for r in rows], "--", label="training episodes")
    ret.set(xlabel="training steps (millions)", ylabel="episode return", title="return")
    ret.legend()
    fig.savefig(path, dpi=110)


def plot_run_drifts(path: Path, runs: dict[str, list[dict[str, float]]]) -> None:
    """Several training runs (name -> learning-curve rows): evaluation success, commanded
    elevon rate p95, mean p·q and the exploration std against training steps, side by side,
    to see which drift goes with a fall in success."""
    fig = _figure(14, 3.6)
    axes = fig.subplots(1, 4)
    panels = (("success_rate", 100.0, "success (%)"), ("elevon_rate_p95", 1.0, "elevon rate p95 (deg/s)"),
              ("mean_pq", 1.0, "mean p·q (rad²/s²)"), ("action_std", 1.0, "policy std"))
    for name, rows in runs.items():
        steps = np.array([r["timesteps"] for r in rows]) / 1e6
        for ax, (key, scale, _) in zip(axes, panels):
            ax.plot(steps, [scale * r[key] for r in rows], ".-", label=name)
    for ax, (_, _, label) in zip(axes, panels):
        ax.set(xlabel="training steps (millions)", title=label)
    axes[0].legend(fontsize=7)
    fig.savefig(path, dpi=110)


def plot_sweep_curves(path: Path, curves: list[dict[str, Any]], interval: str = "95 % bootstrap interval") -> None:
    """A sweep's evaluation success against training steps, one colour per configuration:
    each seed's curve (thin), their interquartile mean (``iqm``) and the ``lo``...``hi``
    band. ``curves``: dicts of ``label``, ``timesteps``, ``iqm``, ``lo``, ``hi`` (rates in
    [0, 1]) and ``seeds`` ({seed: rates at the same timesteps})."""
    fig = _figure(8, 4.5)
    ax = fig.subplots()
    for j, c in enumerate(curves):
        color = f"C{j % 10}"
        steps = np.asarray(c["timesteps"], dtype=np.float64) / 1e6
        for rates in c["seeds"].values():
            ax.plot(steps, 100 * np.asarray(rates, dtype=np.float64), color=color, lw=0.6, alpha=0.35)
        n = len(c["seeds"])
        ax.plot(steps, 100 * np.asarray(c["iqm"], dtype=np.float64), "o-", color=color, ms=3,
                label=f"{c['label']} (IQM of {n} seed{'s' if n != 1 else ''})")
        ax.fill_between(steps, 100 * np.asarray(c["lo"], dtype=np.float64), 100 * np.asarray(c["hi"], dtype=np.float64),
                        color=color, alpha=0.2)
    ax.set(xlabel="training steps (millions)", ylabel="evaluation success (%)", ylim=(-3, 103),
           title=f"evaluation success across seeds: IQM, {interval}; thin: each seed")
    if curves:
        ax.legend(fontsize=7)
    fig.savefig(path, dpi=110)


# -- zagi simulate ----------------------------------------------------------------------------
def plot_scenario(result: dict[str, Any], title: str, path: Path) -> None:
    """One scenario's time series (``zagi.simulate.run``): ground track, altitude, attitude,
    airspeed, surfaces and throttle."""
    c = result["columns"]
    t = c["t"]
    fig = _figure(12, 10, layout=None)
    ax = fig.subplots(3, 2)
    ax[0, 0].plot(c["y"], c["x"])
    ax[0, 0].set(xlabel="cross-track y [m]", ylabel="along-track x [m]", title="ground track")
    ax[0, 0].axis("equal")
    if result["landing"] is not None:
        ax[0, 0].plot([0.0], [0.0], "k+", markersize=12, label="aim point")
        ax[0, 0].legend()
    # Each panel: its title, y label, whether in degrees, and its (column, label, line style)s.
    panels = {
        (0, 1): ("altitude", "h [m]", False, [("h", "h", "-"), ("h_ref", "reference", "--")]),
        (1, 0): ("attitude", "[deg]", True, [("phi", "roll", "-"), ("theta", "pitch", "-"), ("alpha", "alpha", "-")]),
        (1, 1): ("airspeed", "[m/s]", False, [("va", "Va", "-"), ("va_ref", "reference", "--")]),
        (2, 0): ("surfaces", "[deg]", True, [("delta_e", "delta_e", "-"), ("delta_a", "delta_a", "-")]),
    }
    for (i, j), (panel, ylabel, degrees, lines) in panels.items():
        for key, label, style in lines:
            ax[i, j].plot(t, np.degrees(c[key]) if degrees else c[key], style, label=label)
        ax[i, j].set(xlabel="t [s]", ylabel=ylabel, title=panel)
        ax[i, j].legend()
    ax[2, 1].plot(t, c["delta_t"])
    ax[2, 1].set(xlabel="t [s]", ylabel="delta_t", title="throttle", ylim=(-0.05, 1.05))
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)


# -- zagi demo --------------------------------------------------------------------------------
def plot_flight(data: np.ndarray, names: list[str], title: str, path: Path) -> None:
    """An open-loop flight (columns ``names`` of ``data``: t, pn, pe, h, va, alpha, phi,
    theta, ...): ground track, altitude, airspeed and attitude."""
    col = {n: data[:, i] for i, n in enumerate(names)}
    fig = _figure(11, 7, layout=None)
    ax = fig.subplots(2, 2)
    ax[0, 0].plot(col["pe"], col["pn"])
    ax[0, 0].set(xlabel="east [m]", ylabel="north [m]", title="ground track")
    ax[0, 0].axis("equal")
    ax[0, 1].plot(col["t"], col["h"])
    ax[0, 1].set(xlabel="t [s]", ylabel="h [m]", title="altitude")
    ax[1, 0].plot(col["t"], col["va"])
    ax[1, 0].set(xlabel="t [s]", ylabel="Va [m/s]", title="airspeed")
    for key in ("alpha", "phi", "theta"):
        ax[1, 1].plot(col["t"], np.degrees(col[key]), label=key)
    ax[1, 1].set(xlabel="t [s]", ylabel="[deg]", title="attitude")
    ax[1, 1].legend()
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
