"""The sideslip envelope of the gust field: how often the lateral Dryden gust alone, with no
aircraft response at all, takes the sideslip past the realistic plant's limit over an
approach (``python -m zagi.envelope``; ``docs/gusts.md``).

Model. An aircraft flying at airspeed V through a side gust v_g (the air's velocity along
the body y axis) sees the sideslip beta = atan(v_g / V) before it has turned or rolled at
all. The gust is the MIL-F-8785C low-altitude Dryden v component (``_core.dryden_parameters``:
sigma_v and L_v at each height), generated along the approach's height profile: the env's
glide path (``glide_path``: h_aim and tan gamma) from its start ``start_distance`` out
to the ground, flown at V cos(gamma) over the ground (no steady wind), so the height falls
linearly from the start height to 0 over the approach's duration. The forming filter of
the v gust, H_v(s) proportional to (1 + sqrt(3) T s) / (1 + T s)^2 with T = L_v / V, is
realized as two first-order lags (z1 = n / (1 + T s), z2 = z1 / (1 + T s), v_g proportional
to sqrt(3) z1 + (1 - sqrt(3)) z2), discretized exactly at each step with the step's T, and
scaled so that its stationary standard deviation is sigma_v at the step's height (the output
statistics are the check, ``docs/gusts.md``). The start is drawn from the stationary
distribution at the start height.

Per cell (airframe, turbulence level, airspeed) it reports, over N Monte Carlo approaches,
the share of approaches whose |beta| passes the limit at least once (with its 95 % Wilson
interval, ``zagi.metrics.wilson_interval``) and the RMS of beta over all steps and
approaches. A cell is inside the envelope when that share's upper 95 % bound is below 5 %.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import numpy.typing as npt
import scipy.linalg as sl  # type: ignore[import-untyped, unused-ignore]  # scipy: the dev extra (pyproject.toml)

from . import _core
from .metrics import wilson_interval

#: Turbulence levels of the analysis.
LEVELS: tuple[str, ...] = ("light", "moderate", "severe")
#: Airspeeds flown: the airframe's approach speed plus these offsets (m/s).
SPEED_OFFSETS: tuple[float, ...] = (-2.0, 0.0, 2.0, 4.0)
#: The envelope's threshold on the per-approach probability of passing the limit.
POSSIBLE_BELOW = 0.05
SQRT3 = math.sqrt(3.0)
_C = np.array([SQRT3, 1.0 - SQRT3])


@dataclass(frozen=True)
class Approach:
    """An airframe's approach as the env flies it (everything read from the env)."""

    airframe: str
    approach_speed: float  # m/s
    glide_slope: float  # rad
    start_distance: float  # m before the aim point
    h_aim: float  # m, the glide path's height at the aim point
    sideslip_limit: float  # rad

    @property
    def start_height(self) -> float:
        return self.h_aim + self.start_distance * math.tan(self.glide_slope)

    def ground_distance(self) -> float:
        """Along-track distance from the start to where the glide path meets the ground."""
        return self.start_height / math.tan(self.glide_slope)

    def duration(self, va: float) -> float:
        return self.ground_distance() / (va * math.cos(self.glide_slope))


def approach_of(airframe: str) -> Approach:
    """The env's approach for ``airframe`` (realistic plant, the task's defaults)."""
    import gymnasium as gym

    import zagi  # noqa: F401  (registers ZagiLanding-v0)

    env: Any = gym.make("ZagiLanding-v0", airframe=airframe).unwrapped
    settings = env.task_config.to_dict()
    h_aim, _ = env.glide_path
    limit = settings["sideslip_limit"]
    env.close()
    return Approach(
        airframe=airframe,
        approach_speed=float(settings["approach_speed"]),
        glide_slope=float(settings["glide_slope"]),
        start_distance=float(settings["start_distance"]),
        h_aim=float(h_aim),
        sideslip_limit=float(limit) if limit else math.radians(25.0),
    )


#: The stationary covariance of z with T = 1 (it scales as 1 / T): A1 P + P A1' + B1 B1' = 0.
_A1 = np.array([[-1.0, 0.0], [1.0, -1.0]])
_P1 = sl.solve_continuous_lyapunov(_A1, -np.array([[1.0, 0.0], [0.0, 0.0]]))


def _shape_filters(t: npt.NDArray[np.float64], dt: float) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64],
                                                                     npt.NDArray[np.float64]]:
    """Exact discretization of z1' = (n - z1)/T, z2' = (z1 - z2)/T driven by unit white
    noise, for each T of ``t``: (Ad, the Cholesky factor of the step's noise covariance,
    the stationary covariance), stacked along the first axis. expm(A dt) =
    e^(-dt/T) [[1, 0], [dt/T, 1]]; the noise covariance is P - Ad P Ad'."""
    r = dt / t
    ad = np.zeros((len(t), 2, 2))
    decay = np.exp(-r)
    ad[:, 0, 0], ad[:, 1, 0], ad[:, 1, 1] = decay, r * decay, decay
    p = _P1[None, :, :] / t[:, None, None]
    qd = p - ad @ p @ np.transpose(ad, (0, 2, 1))
    qd = 0.5 * (qd + np.transpose(qd, (0, 2, 1))) + 1e-15 * np.eye(2)
    return ad, np.linalg.cholesky(qd), p


def side_gusts(level: str, va: float, heights: npt.ArrayLike, runs: int, dt: float = 0.01,
               seed: int = 0, model: str = "mil-f-8785c") -> npt.NDArray[np.float64]:
    """Lateral Dryden gusts v_g (m/s), shape (runs, len(heights)), at airspeed ``va`` along
    the height profile ``heights`` (m, one per step of ``dt`` s)."""
    h = np.asarray(heights, dtype=float)
    rng = np.random.default_rng(seed)
    cache: dict[float, tuple[float, float]] = {}
    for key in np.unique(np.round(np.maximum(h, 0.0), 2)):  # one parameter set per centimetre
        par = _core.dryden_parameters(level, float(key), model)
        cache[float(key)] = (par["l_v"], par["sigma_v"])
    params = np.array([cache[float(k)] for k in np.round(np.maximum(h, 0.0), 2)])
    t, sigma = params[:, 0] / va, params[:, 1]
    ad, chol, p = _shape_filters(t, dt)
    scale = sigma / np.sqrt(np.einsum("i,kij,j->k", _C, p, _C))
    out = np.empty((runs, len(h)))
    z = rng.standard_normal((runs, 2)) @ np.linalg.cholesky(p[0]).T
    noise = rng.standard_normal((len(h), runs, 2))
    for k in range(len(h)):
        if k:
            z = z @ ad[k].T + noise[k] @ chol[k].T
        out[:, k] = (z @ _C) * scale[k]
    return out


def approach_heights(approach: Approach, va: float, dt: float = 0.01) -> npt.NDArray[np.float64]:
    """Heights along the glide path, start to ground, one per step at airspeed ``va``."""
    steps = int(round(approach.duration(va) / dt))
    return np.linspace(approach.start_height, 0.0, steps)


def sideslip(gust: npt.NDArray[np.float64], va: float) -> npt.NDArray[np.float64]:
    """beta = atan(v_g / V), rad."""
    return np.arctan2(gust, va)


def cell(approach: Approach, level: str, va: float, runs: int = 1000, seed: int = 0,
         dt: float = 0.01) -> dict[str, Any]:
    """One cell: the share of approaches past the limit (Wilson 95 %) and the RMS of beta."""
    beta = sideslip(side_gusts(level, va, approach_heights(approach, va, dt), runs, dt, seed), va)
    past = int(np.sum(np.abs(beta).max(axis=1) > approach.sideslip_limit))
    lo, hi = wilson_interval(past, runs)
    return {
        "airframe": approach.airframe, "turbulence": level, "va": va, "runs": runs, "past": past,
        "probability": past / runs, "lo": lo, "hi": hi,
        "rms_beta_deg": math.degrees(float(np.sqrt(np.mean(beta**2)))),
        "max_beta_p95_deg": math.degrees(float(np.percentile(np.abs(beta).max(axis=1), 95))),
        "duration": approach.duration(va), "possible": hi < POSSIBLE_BELOW,
    }


def grid(airframes: Sequence[str] = ("zagi", "x8"), levels: Sequence[str] = LEVELS,
         offsets: Sequence[float] = SPEED_OFFSETS, runs: int = 1000, seed: int = 0) -> list[dict[str, Any]]:
    rows = []
    for i, name in enumerate(airframes):
        approach = approach_of(name)
        for j, level in enumerate(levels):
            for k, off in enumerate(offsets):
                rows.append(cell(approach, level, approach.approach_speed + off, runs, seed + 1000 * (9 * i + 3 * j) + k))
    return rows


def markdown(rows: list[dict[str, Any]]) -> str:
    lines = [
        "| airframe | turbulence | airspeed (m/s) | approach (s) | P(\\|β\\| > 25° once) (95 % CI) | β RMS (°) | max \\|β\\| p95 (°) | envelope |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['airframe']} | {r['turbulence']} | {r['va']:.1f} | {r['duration']:.1f} "
            f"| {100 * r['probability']:.1f} % ({100 * r['lo']:.1f}–{100 * r['hi']:.1f}) "
            f"| {r['rms_beta_deg']:.1f} | {r['max_beta_p95_deg']:.1f} "
            f"| {'inside' if r['possible'] else '**outside**'} |"
        )
    return "\n".join(lines) + "\n"


def plot(rows: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    airframes = list(dict.fromkeys(r["airframe"] for r in rows))
    fig, axes = plt.subplots(1, len(airframes), figsize=(5 * len(airframes), 3.8), sharey=True, squeeze=False)
    for ax, name in zip(axes[0], airframes):
        for level in LEVELS:
            sel = [r for r in rows if r["airframe"] == name and r["turbulence"] == level]
            if not sel:
                continue
            v = [r["va"] for r in sel]
            p = [100 * r["probability"] for r in sel]
            err = [[100 * (r["probability"] - r["lo"]) for r in sel], [100 * (r["hi"] - r["probability"]) for r in sel]]
            ax.errorbar(v, p, yerr=err, marker="o", capsize=3, label=level)
        ax.axhline(100 * POSSIBLE_BELOW, color="k", ls="--", lw=0.8, label="5 %")
        ax.set_title(f"{name}: gust-only |β| > 25° per approach")
        ax.set_xlabel("airspeed (m/s)")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("approaches past the limit (%)")
    axes[0][0].legend()
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m zagi.envelope", description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=2000, help="approaches per cell (default 2000)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--figure", type=Path, default=None, help="write the figure here (e.g. docs/figures/envelope.png)")
    args = parser.parse_args(argv)
    rows = grid(runs=args.runs, seed=args.seed)
    print(markdown(rows))
    if args.figure is not None:
        plot(rows, args.figure)


if __name__ == "__main__":
    main()
