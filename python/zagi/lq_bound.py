"""A full-information linear-quadratic bound on the longitudinal touchdown in Dryden
turbulence (``python -m zagi.lq_bound``; ``docs/gusts.md``).

The longitudinal twin of the lateral bound of ``tests/test_lateral_gust_limits.py``
(``docs/plant.md``): the same method (LQR on the decoupled linear model with the gusts
appended as known states, a grid of Bryson weights, the closed loop's stationary covariance
from the Lyapunov equation, Gaussian touchdown figures) on the other axis.

Design model, per airframe at its approach trim (``_core.trim`` of the env's approach speed
and glide slope on the task's airframe, the realistic plant's drag form;
``_core.linearize(...).longitudinal()``, states u, w, q, theta, h, inputs delta_e, delta_t):

- the height state is replaced by the height error from the glide path,
  e_h = dh + tan(gamma) dx (the path is fixed over the ground, so a height error at a
  given along-track position is what moves the touchdown point: e_h / tan(gamma) metres);
- the realistic plant's actuators (``PLANT_PRESETS``): the virtual elevator behind the
  second-order elevon servo (omega0, zeta) and the throttle behind its first-order lag; the
  inputs are their commands (the servo states are known to the law);
- the Dryden u gust (first order, T_u = L_u / V) and w gust (the second-order MIL-F-8785C
  filter, T_w = L_w / V), at the approach airspeed and the sigma and L of
  ``_core.dryden_parameters`` at a representative touchdown height (3 m by default; the
  MIL-F-8785C model clips below 10 ft), each filter scaled so that its stationary standard
  deviation is the table's sigma. The gusts enter the aerodynamic terms only: the u and w
  columns of the u, w and q rows (at a wings-level straight trim these are purely
  aerodynamic and propulsive; the kinematic height and position rows keep the inertial
  velocities). The pitch-rate gust q_g is left out, which can only help the bound.

The LQR (``scipy.linalg.solve_continuous_are``) weighs, by Bryson's rule, the sink-rate
deviation against the touchdown's sink margin (max_sink - target sink), the path error
against the along-track window mapped to height (tan(gamma) x half the window), the
airspeed deviation, and the two commands against the elevon limit and the throttle's range,
each scaled over a small grid; the best grid point (the largest Gaussian success fraction)
is reported. ``scipy.linalg.solve_continuous_lyapunov`` gives the stationary covariance X
of the closed loop driven by the two unit white noises.

Touchdown, assuming Gaussian errors: the sink rate is the flare's target sink (0.25 m/s,
the ArduPlane and PX4 default, ``docs/landing.md``) minus the h-dot deviation, and the
along-track error is e_h / tan(gamma), its mean placed at the centre of the window (the
best a bias could do). The success fraction is P(sink <= max_sink and along in the window)
of the joint Gaussian; the good fraction the same with the good limits. It counts the
longitudinal criteria only and ignores saturation, the flare's shallower slope (which maps
a height error to a longer along-track error than tan(gamma) does) and sensing: it is an
upper bound for linear laws, not a prediction.
"""

from __future__ import annotations

import argparse
import itertools
import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
import numpy.typing as npt
import scipy.linalg as sl  # type: ignore[import-untyped, unused-ignore]  # scipy: the dev extra (pyproject.toml)
from scipy import stats  # type: ignore[import-untyped, unused-ignore]

from . import _core

LEVELS: tuple[str, ...] = ("light", "moderate", "severe")
#: The flare's touchdown sink target (m/s): ArduPlane TECS_LAND_SINK, PX4 FW_LND_FL_SINK.
TARGET_SINK = 0.25
#: Representative touchdown height (m) for the gust's sigma and scale lengths.
TOUCHDOWN_HEIGHT = 3.0
SQRT3 = math.sqrt(3.0)
STATES: tuple[str, ...] = ("u", "w", "q", "theta", "e_h", "delta_e", "delta_e_dot", "delta_t", "u_g", "z1", "z2")
INPUTS: tuple[str, ...] = ("delta_e_cmd", "delta_t_cmd")

Array = npt.NDArray[np.float64]


def stationary_covariance(a: npt.ArrayLike, g: npt.ArrayLike) -> Array:
    """X of A X + X A' + G G' = 0: the stationary covariance of dx = A x dt + G dW."""
    a, g = np.atleast_2d(np.asarray(a, float)), np.atleast_2d(np.asarray(g, float))
    if np.linalg.eigvals(a).real.max() >= 0:
        raise ValueError("A must be Hurwitz for a stationary covariance")
    x = sl.solve_continuous_lyapunov(a, -g @ g.T)
    return np.asarray(0.5 * (x + x.T))


def discretize(a: Array, g: Array, dt: float) -> tuple[Array, Array]:
    """Exact discretization (Van Loan): x_{k+1} = Ad x_k + w_k, cov(w) = Qd."""
    n = len(a)
    m = np.zeros((2 * n, 2 * n))
    m[:n, :n], m[:n, n:], m[n:, n:] = -a, g @ g.T, a.T
    f = sl.expm(m * dt)
    ad = f[n:, n:].T
    qd = ad @ f[:n, n:]
    return ad, 0.5 * (qd + qd.T)


def simulate_covariance(a: Array, g: Array, dt: float, steps: int, runs: int, seed: int = 0) -> Array:
    """Sample covariance over ``runs`` simulations of the linear loop at the end of
    ``steps`` exact steps from rest (a Monte Carlo oracle of ``stationary_covariance``)."""
    ad, qd = discretize(a, g, dt)
    chol = np.linalg.cholesky(qd + 1e-14 * np.eye(len(a)))
    rng = np.random.default_rng(seed)
    x = np.zeros((runs, len(a)))
    for _ in range(steps):
        x = x @ ad.T + rng.standard_normal((runs, len(a))) @ chol.T
    return np.asarray(np.cov(x.T))


@dataclass
class Design:
    """The augmented longitudinal model of one airframe and turbulence level."""

    airframe: str
    level: str
    va: float
    gamma: float
    a: Array
    b: Array
    g: Array
    c_hdot: Array  # h-dot deviation = c_hdot @ x
    elevon_limit: float
    throttle_trim: float
    criteria: dict[str, Any]
    gust: dict[str, float]


def _task(airframe: str) -> tuple[dict[str, Any], Any]:
    config = _core.LandingTaskConfig(airframe=airframe)
    return config.to_dict(), _core.LandingTask(config)


def design_model(airframe: str, level: str, height: float = TOUCHDOWN_HEIGHT) -> Design:
    settings, task = _task(airframe)
    va, gamma, af = float(settings["approach_speed"]), float(settings["glide_slope"]), settings["airframe"]
    trim = _core.trim(va, gamma=-gamma, airframe=af)
    lon = _core.linearize(trim).longitudinal()
    assert lon.state_names == ["u", "w", "q", "theta", "h"] and lon.input_names == ["delta_e", "delta_t"]
    a5, b5 = np.asarray(lon.a), np.asarray(lon.b)
    u0, w0, th0 = trim.state["u"], trim.state["w"], trim.state["theta"]
    act = settings["actuators"] or {}
    omega = float(act.get("natural_frequency", 0.0)) or 1000.0
    zeta = float(act.get("damping", 1.0))
    tau_t = float(act.get("throttle_time_constant", 0.0)) or 1e-3
    gust = _core.dryden_parameters(level, height, settings["gust_model"])
    t_u, t_w = gust["l_u"] / va, gust["l_w"] / va
    n = len(STATES)
    a = np.zeros((n, n))
    i_u, i_w, i_q, i_th, i_e, i_de, i_ded, i_dt, i_ug, i_z1, i_z2 = range(n)
    a[:4, :4] = a5[:4, :4]
    # e_h = dh + tan(gamma) dx: h-dot row plus tan(gamma) times the x-dot row.
    xdot = np.array([math.cos(th0), math.sin(th0), 0.0, -u0 * math.sin(th0) + w0 * math.cos(th0)])
    c_hdot = np.zeros(n)
    c_hdot[:4] = a5[4, :4]
    a[i_e, :4] = a5[4, :4] + math.tan(gamma) * xdot
    # actuators: elevator servo (2nd order) and throttle lag
    a[:4, i_de], a[:4, i_dt] = b5[:4, 0], b5[:4, 1]
    a[i_de, i_ded] = 1.0
    a[i_ded, i_de], a[i_ded, i_ded] = -omega**2, -2.0 * zeta * omega
    a[i_dt, i_dt] = -1.0 / tau_t
    b = np.zeros((n, 2))
    b[i_ded, 0], b[i_dt, 1] = omega**2, 1.0 / tau_t
    # gusts: air-relative u - u_g, w - w_g in the aerodynamic (u, w, q) rows
    unit_w = _w_filter_unit_std(t_w)
    k_w = gust["sigma_w"] / unit_w
    c_w = np.zeros(n)
    c_w[i_z1], c_w[i_z2] = SQRT3 * k_w, (1.0 - SQRT3) * k_w
    a[:3, i_ug] += -a5[:3, 0]
    a[:3, :] += np.outer(-a5[:3, 1], c_w)
    a[i_ug, i_ug] = -1.0 / t_u
    a[i_z1, i_z1] = -1.0 / t_w
    a[i_z2, i_z1], a[i_z2, i_z2] = 1.0 / t_w, -1.0 / t_w
    g = np.zeros((n, 2))
    g[i_ug, 0] = gust["sigma_u"] * math.sqrt(2.0 / t_u)
    g[i_z1, 1] = 1.0 / t_w
    return Design(airframe, level, va, gamma, a, b, g, c_hdot, float(af.to_dict()["elevon_limit"]),
                  float(trim.controls["delta_t"]), dict(task.criteria), dict(gust))


def _w_filter_unit_std(t: float) -> float:
    """Stationary std of sqrt(3) z1 + (1 - sqrt(3)) z2 with z1' = (n - z1)/T, z2' = (z1 - z2)/T."""
    a = np.array([[-1.0 / t, 0.0], [1.0 / t, -1.0 / t]])
    p = stationary_covariance(a, [[1.0 / t], [0.0]])
    c = np.array([SQRT3, 1.0 - SQRT3])
    return float(math.sqrt(c @ p @ c))


def gust_w_index(d: Design) -> Array:
    """The row vector giving w_g from the state."""
    k = d.gust["sigma_w"] / _w_filter_unit_std(d.gust["l_w"] / d.va)
    c = np.zeros(len(STATES))
    c[STATES.index("z1")], c[STATES.index("z2")] = SQRT3 * k, (1.0 - SQRT3) * k
    return c


def touchdown(d: Design, x: Array, joint: bool = True) -> dict[str, float]:
    """Gaussian touchdown figures of a closed-loop covariance X (``joint``: the joint
    fractions too, else only the marginals and their product)."""
    tan_g = math.tan(d.gamma)
    e = np.zeros(len(STATES))
    e[STATES.index("e_h")] = 1.0 / tan_g
    m = np.vstack([d.c_hdot, e])
    cov = m @ x @ m.T  # (h-dot, along)
    crit = d.criteria

    def fraction(max_sink: float, window: tuple[float, float]) -> float:
        # sink = TARGET - hdot <= max_sink  <=>  hdot >= TARGET - max_sink; along within the
        # window, its mean at the centre: P = P(hdot >= lo_h, |along - c| <= half).
        half = 0.5 * (window[1] - window[0])
        mvn = stats.multivariate_normal(mean=[0.0, 0.0], cov=cov + 1e-12 * np.eye(2))
        lo_h = TARGET_SINK - max_sink
        big = 1e3 * (math.sqrt(cov[0, 0]) + math.sqrt(cov[1, 1]) + 1.0)

        def cdf(h: float, a: float) -> float:
            return float(mvn.cdf([h, a]))

        # P(lo_h <= hdot, -half <= along <= half) by inclusion-exclusion of the CDF
        p = cdf(big, half) - cdf(big, -half) - cdf(lo_h, half) + cdf(lo_h, -half)
        return max(0.0, min(1.0, p))

    out = {
        "sigma_sink": math.sqrt(cov[0, 0]),
        "sigma_along": math.sqrt(cov[1, 1]),
        "correlation": float(cov[0, 1] / math.sqrt(cov[0, 0] * cov[1, 1])),
        "p_sink": float(stats.norm.cdf((crit["max_sink"] - TARGET_SINK) / math.sqrt(cov[0, 0]))),
        "p_along": float(math.erf(0.5 * (crit["along"][1] - crit["along"][0]) / (math.sqrt(2 * cov[1, 1])))),
    }
    out["product"] = out["p_sink"] * out["p_along"]
    if joint:
        out["success"] = fraction(crit["max_sink"], crit["along"])
        out["good"] = fraction(crit["good_sink"], crit["good_along"])
    return out


def lqr(d: Design, sink_scale: float, path_scale: float, speed_tol: float, elevator_scale: float,
        throttle_scale: float, joint: bool = True) -> dict[str, Any]:
    """One Bryson design: its gain, closed loop, covariance and touchdown figures. The
    scales multiply the Bryson tolerances: sink margin, path error (the along-track window
    in height), airspeed (m/s, absolute), elevon limit and throttle range."""
    n = len(STATES)
    crit = d.criteria
    sink_tol = sink_scale * (crit["max_sink"] - TARGET_SINK)
    path_tol = path_scale * math.tan(d.gamma) * 0.5 * (crit["along"][1] - crit["along"][0])
    q = np.outer(d.c_hdot, d.c_hdot) / sink_tol**2
    q[STATES.index("e_h"), STATES.index("e_h")] += 1.0 / path_tol**2
    q[0, 0] += 1.0 / speed_tol**2
    q += 1e-8 * np.eye(n)
    r = np.diag([1.0 / (elevator_scale * d.elevon_limit) ** 2, 1.0 / throttle_scale**2])
    p = sl.solve_continuous_are(d.a, d.b, q, r)
    k = np.linalg.solve(r, d.b.T @ p)
    closed = d.a - d.b @ k
    x = stationary_covariance(closed, d.g)
    out: dict[str, Any] = dict(touchdown(d, x, joint))
    i_de, i_dt = STATES.index("delta_e"), STATES.index("delta_t")
    sig_dt = math.sqrt(x[i_dt, i_dt])
    out.update({
        "gain": k, "closed": closed, "covariance": x,
        "weights": {"sink_scale": sink_scale, "path_scale": path_scale, "speed_tol": speed_tol,
                    "elevator_scale": elevator_scale, "throttle_scale": throttle_scale},
        "sigma_delta_e_deg": math.degrees(math.sqrt(x[i_de, i_de])),
        "elevator_outside": float(2.0 * stats.norm.sf(d.elevon_limit / math.sqrt(x[i_de, i_de]))),
        "sigma_delta_t": sig_dt,
        # the share of time the linear throttle would leave [0, 1] around its trim
        "throttle_outside": float(stats.norm.cdf(-d.throttle_trim / sig_dt) + stats.norm.sf((1 - d.throttle_trim) / sig_dt)),
        "sigma_u": math.sqrt(x[0, 0]),
    })
    return out


GRID = {
    "sink_scale": (0.25, 0.5, 1.0, 2.0),
    "path_scale": (0.25, 1.0, 4.0),
    "speed_tol": (0.5, 2.0),
    "elevator_scale": (0.1, 0.25, 0.5, 1.0),
    "throttle_scale": (0.03, 0.1, 0.3, 1.0),
}
#: "Within the limits": at most this share of the time outside the elevon limit or the
#: throttle's [0, 1] (the linear commands' Gaussian spread about the trim).
LIMIT_SHARE = 0.05


def bound(airframe: str, level: str, height: float = TOUCHDOWN_HEIGHT, limited: bool = False) -> dict[str, Any]:
    """The grid's best design (largest Gaussian success fraction, chosen on the product of
    the marginals; the joint fractions are the chosen design's). ``limited``: only designs
    whose elevator and throttle commands stay inside their limits for all but
    ``LIMIT_SHARE`` of the time."""
    d = design_model(airframe, level, height)
    best: dict[str, Any] = {"product": -1.0}
    for combo in itertools.product(*GRID.values()):
        sink, path, speed, elevator, throttle = combo
        res = lqr(d, sink, path, speed, elevator, throttle, joint=False)
        if limited and (res["elevator_outside"] > LIMIT_SHARE or res["throttle_outside"] > LIMIT_SHARE):
            continue
        if res["product"] > best["product"]:
            best = res
    if "weights" not in best:
        raise ValueError(f"no design of the grid keeps {airframe}'s controls inside their limits")
    best = lqr(d, **best["weights"])
    best.update({"limited": limited,"airframe": airframe, "level": level, "va": d.va, "gamma_deg": math.degrees(d.gamma),
                 "height": height, "design": d, "throttle_trim": d.throttle_trim})
    return best


def markdown(rows: Sequence[dict[str, Any]]) -> str:
    lines = [
        "| airframe | turbulence | controls | V (m/s) | σ sink (m/s) | σ along (m) | ρ | P(sink ≤ 1) | P(along in −10…30) | best success | best good | σ δe (°) | δe past limit | σ δt | δt* | δt outside [0, 1] | weights (sink, path, V tol, δe, δt) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        w = r["weights"]
        lines.append(
            f"| {r['airframe']} | {r['level']} | {'within limits' if r['limited'] else 'unlimited'} | {r['va']:.1f} | {r['sigma_sink']:.2f} | {r['sigma_along']:.1f} "
            f"| {r['correlation']:+.2f} | {100 * r['p_sink']:.1f} % | {100 * r['p_along']:.1f} % "
            f"| {100 * r['success']:.1f} % | {100 * r['good']:.1f} % | {r['sigma_delta_e_deg']:.1f} | {100 * r['elevator_outside']:.0f} % | {r['sigma_delta_t']:.2f} "
            f"| {r['throttle_trim']:.2f} | {100 * r['throttle_outside']:.0f} % "
            f"| {', '.join(f'{v:g}' for v in w.values())} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m zagi.lq_bound", description=__doc__.split("\n\n")[0])
    parser.add_argument("--height", type=float, default=TOUCHDOWN_HEIGHT, help="gust height (m, default 3)")
    args = parser.parse_args(argv)
    rows = [bound(af, level, args.height, limited) for af in ("zagi", "x8") for level in LEVELS for limited in (False, True)]
    print(markdown(rows))


if __name__ == "__main__":
    main()
