"""The anatomy of the reference autopilots' failures in light turbulence
(``python -m zagi.anatomy``; ``docs/gusts.md``).

PID and LQR (``zagi.policies``) fly the Zagi and the X8 on the realistic plant in light
MIL-F-8785C turbulence with a steady 4 m/s crosswind from the right (``wind_direction``
90 deg, as ``zagi evaluate``'s cells), one env per episode reset with seed 910000 + k. Each
step records the env's measured flight (``ZagiLandingEnv.flight()``: the realistic plant's
sensors are ideal, so it is the true state) and the action; the last 3 s of each episode are
kept. The gust itself is not in the flight record (``FLIGHT_NAMES``), so the air data stand
for it: alpha, airspeed and beta. The reference policies expose no internal commands
(``_core.ReferencePolicy`` has ``reset`` and ``act`` only), so the flare's sink command is
not plotted; the glide path's height (``glide_path``) is the reference shown.

Episodes are grouped by their end (``info["reason"]``: good, success, hard, sink, short,
long, off_strip, sideslip, ...). Per class: the mean and the 10-90 % band of each signal
against time to the end, and in the summary table the share of the last 3 s spent at a
control limit, measured from the actions (clipped to [-1, 1]): an elevon at its limit when
|a_e| + |a_a| >= 0.98 (each elevon is L (a_e +/- a_a) with L its limit), the aileron share of
that (|a_a| / (|a_e| + |a_a|)), and the throttle at idle or full (|a_t| >= 0.98).

The limiting factor is named by rules on those measurements (``limiting_factor``):
saturation when an elevon is at its limit for at least 30 % of the last 3 s (its main user
named: roll or pitch); sensing is excluded because the sensors are ideal; the guidance
geometry for short and long ends whose height 3 s before the end is within 1 m of the
glide path (the law followed the path it was given); bandwidth otherwise (the surfaces were
free and the state still left the criteria: the loop did not follow fast enough).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any, Sequence

import gymnasium as gym
import numpy as np
import numpy.typing as npt

from .policies import LqrPolicy, PidPolicy

SEED = 910000
WINDOW = 3.0  # s before the end
SIGNALS: tuple[tuple[str, str, float], ...] = (
    ("alpha", "α (°)", 180 / math.pi),
    ("va", "airspeed (m/s)", 1.0),
    ("beta", "β (°)", 180 / math.pi),
    ("h", "height (m)", 1.0),
    ("h_dot", "ḣ (m/s)", 1.0),
    ("phi", "roll φ (°)", 180 / math.pi),
    ("a_e", "elevator action", 1.0),
    ("a_t", "throttle action", 1.0),
)
SATURATED = 0.98
SATURATION_SHARE = 0.3


def fly(airframe: str, controller: str, episodes: int, seed: int = SEED, crosswind: float = 4.0,
        turbulence: str = "light") -> list[dict[str, Any]]:
    """Flies ``episodes`` landings; each record: reason, success, the last ``WINDOW`` s of
    the flight (arrays by name, plus the actions a_e, a_a, a_t and time to the end)."""
    import zagi  # noqa: F401  (registers ZagiLanding-v0)

    env: Any = gym.make("ZagiLanding-v0", airframe=airframe, turbulence=turbulence,
                        wind_speed=float(crosswind), wind_direction=math.pi / 2).unwrapped
    policy = (PidPolicy if controller == "pid" else LqrPolicy)(env)
    rate = float(env.task_config.to_dict()["control_rate"])
    keep = int(round(WINDOW * rate))
    h_aim, tan_g = env.glide_path
    from zagi import _core

    out = []
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        policy.reset()
        rows: list[list[float]] = []
        info: dict[str, Any] = {}
        for _step in range(_core.MAX_EPISODE_STEPS):
            action, _ = policy.predict(obs)
            f = env.flight()
            a = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
            rows.append([f["time"], f["x"], f["alpha"], f["va"], f["beta"], f["h"], f["h_dot"], f["phi"], *a])
            obs, _, terminated, _, info = env.step(action)
            if terminated:
                f = env.flight()  # the state that ended it, with the last action
                rows.append([f["time"], f["x"], f["alpha"], f["va"], f["beta"], f["h"], f["h_dot"], f["phi"], *a])
                break
        arr = np.asarray(rows[-keep:])
        names = ("time", "x", "alpha", "va", "beta", "h", "h_dot", "phi", "a_e", "a_a", "a_t")
        rec: dict[str, Any] = {n: arr[:, i] for i, n in enumerate(names)}
        rec["to_end"] = arr[:, 0] - arr[-1, 0]
        rec["h_path"] = h_aim - arr[:, 1] * tan_g
        rec["reason"] = str(info.get("reason", "truncated"))
        rec["success"] = bool(info.get("success", False))
        rec["sink_rate"] = float(info.get("sink_rate", math.nan))
        rec["seed"] = seed + k
        out.append(rec)
    env.close()
    return out


def saturation(rec: dict[str, Any]) -> dict[str, float]:
    """Shares of the kept window at a control limit (module docstring)."""
    e, a, t = np.abs(rec["a_e"]), np.abs(rec["a_a"]), np.abs(rec["a_t"])
    at = (e + a) >= SATURATED
    roll_share = float(np.mean(a[at] / np.maximum(e[at] + a[at], 1e-9))) if at.any() else math.nan
    return {"elevon": float(np.mean(at)), "aileron_part": roll_share, "throttle": float(np.mean(t >= SATURATED)),
            "throttle_idle": float(np.mean(rec["a_t"] <= -SATURATED))}


def limiting_factor(reason: str, sat: dict[str, float], height_error: float,
                    success_throttle: float = math.nan) -> str:
    """The rule of the module docstring (none for a landing that met the criteria).
    ``success_throttle``: the successful landings' share of the window at a throttle limit;
    a throttle at its limit counts as the cause only where it is there at least 10 points
    more often than in the landings that succeeded."""
    if reason in ("good", "success"):
        return "–"
    if sat["elevon"] >= SATURATION_SHARE:
        user = "roll" if sat["aileron_part"] >= 0.5 else "pitch"
        return f"saturation (elevons, mostly {user})"
    if sat["throttle"] >= SATURATION_SHARE and not sat["throttle"] - 0.1 < success_throttle:
        return "saturation (throttle)"
    if reason == "sideslip":
        return "yaw authority (surfaces free; no yawing control of β)"
    if reason in ("short", "long") and abs(height_error) <= 1.0:
        return "guidance geometry"
    return "bandwidth"


def summarize(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per end reason: counts, end figures, saturation shares, the limiting factor."""
    rows = []
    n = len(records)
    won = [saturation(r)["throttle"] for r in records if r["reason"] in ("good", "success")]
    success_throttle = float(np.mean(won)) if won else math.nan
    for reason in sorted({r["reason"] for r in records}, key=lambda s: -sum(r["reason"] == s for r in records)):
        group = [r for r in records if r["reason"] == reason]
        sats = [saturation(r) for r in group]
        sat = {k: float(np.nanmean([s[k] for s in sats])) if any(not math.isnan(s[k]) for s in sats) else math.nan
               for k in sats[0]}
        herr = float(np.mean([r["h"][0] - r["h_path"][0] for r in group]))
        rows.append({
            "reason": reason, "n": len(group), "share": len(group) / n,
            "alpha_end_deg": float(np.mean([math.degrees(r["alpha"][-1]) for r in group])),
            "va_end": float(np.mean([r["va"][-1] for r in group])),
            "beta_max_deg": float(np.mean([math.degrees(np.abs(r["beta"]).max()) for r in group])),
            "sink_end": float(np.mean([-r["h_dot"][-1] for r in group])),
            "h_end": float(np.mean([r["h"][-1] for r in group])),
            "height_error_3s": herr,
            "elevon_saturated": sat["elevon"], "aileron_part": sat["aileron_part"],
            "throttle_limit": sat["throttle"], "throttle_idle": sat["throttle_idle"],
            "factor": limiting_factor(reason, sat, herr, success_throttle),
        })
    return rows


def markdown(tables: dict[tuple[str, str], list[dict[str, Any]]]) -> str:
    lines = [
        "| airframe | policy | end | n | α end (°) | V end (m/s) | sink end (m/s) | h end (m) | max \\|β\\| (°) | h − path at −3 s (m) "
        "| elevon at limit | of it roll | throttle at limit (idle) | limiting factor |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for (airframe, policy), rows in tables.items():
        for r in rows:
            roll = "–" if math.isnan(r["aileron_part"]) else f"{100 * r['aileron_part']:.0f} %"
            lines.append(
                f"| {airframe} | {policy} | {r['reason']} | {r['n']} | {r['alpha_end_deg']:.1f} | {r['va_end']:.1f} "
                f"| {r['sink_end']:.2f} | {r['h_end']:.1f} | {r['beta_max_deg']:.0f} | {r['height_error_3s']:+.1f} "
                f"| {100 * r['elevon_saturated']:.0f} % | {roll} | {100 * r['throttle_limit']:.0f} % ({100 * r['throttle_idle']:.0f} %) "
                f"| {r['factor']} |"
            )
    return "\n".join(lines) + "\n"


def _stack(group: list[dict[str, Any]], name: str, scale: float) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Signals aligned on the end (the shorter padded with NaN at the start)."""
    length = max(len(r[name]) for r in group)
    data = np.full((len(group), length), np.nan)
    for i, r in enumerate(group):
        data[i, length - len(r[name]):] = np.asarray(r[name]) * scale
    longest = max(group, key=lambda r: len(r[name]))
    return longest["to_end"], data


def plot(records: list[dict[str, Any]], title: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    reasons = sorted({r["reason"] for r in records}, key=lambda s: -sum(r["reason"] == s for r in records))
    fig, axes = plt.subplots(2, 4, figsize=(15, 6.5), sharex=True)
    for ax, (name, label, scale) in zip(axes.flat, SIGNALS):
        for j, reason in enumerate(reasons):
            group = [r for r in records if r["reason"] == reason]
            t, data = _stack(group, name, scale)
            color = f"C{j}"
            with np.errstate(all="ignore"):
                mean = np.nanmean(data, axis=0)
                lo, hi = np.nanpercentile(data, 10, axis=0), np.nanpercentile(data, 90, axis=0)
            ax.plot(t, mean, color=color, label=f"{reason} ({len(group)})")
            ax.fill_between(t, lo, hi, color=color, alpha=0.15)
            if name == "h" and j == 0:
                tp, path_h = _stack(group, "h_path", 1.0)
                ax.plot(tp, np.nanmean(path_h, axis=0), color="k", ls=":", lw=1, label="glide path")
        ax.set_title(label)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time to the end (s)")
    axes[0][0].legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def run(episodes: int, figures: Path | None, airframes: Sequence[str] = ("x8", "zagi"),
        policies: Sequence[str] = ("pid", "lqr"), seed: int = SEED) -> dict[tuple[str, str], list[dict[str, Any]]]:
    tables = {}
    for airframe in airframes:
        for policy in policies:
            records = fly(airframe, policy, episodes, seed)
            tables[(airframe, policy)] = summarize(records)
            if figures is not None:
                plot(records, f"{policy.upper()} on the {airframe}: light turbulence, 4 m/s crosswind, last {WINDOW:g} s "
                     f"({episodes} episodes, seeds {seed}–{seed + episodes - 1}; mean and 10–90 %)",
                     figures / f"anatomy_{airframe}_{policy}.png")
    return tables


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m zagi.anatomy", description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=60)
    parser.add_argument("--seed", type=int, default=SEED)
    parser.add_argument("--figures", type=Path, default=None, help="folder for anatomy_*.png (e.g. docs/figures)")
    args = parser.parse_args(argv)
    print(markdown(run(args.episodes, args.figures, seed=args.seed)))


if __name__ == "__main__":
    main()
