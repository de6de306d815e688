"""The two shipped airframes (the Zagi of Beard & McLain Table E.1, the Skywalker X8 of
Gryte et al. 2018) as physics: the X8's level trim against a closed-form force and moment
balance, both airframes' linearization against finite differences of the simulator's RK4
step, the X8's Dutch roll with its published and a reduced J_xz, the two landing envs, and
bad airframe input (docs/airframes.md)."""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from scipy.linalg import logm
from scipy.optimize import brentq

import zagi
from zagi.policies import PidPolicy

AIRFRAMES_DIR = Path(__file__).resolve().parents[1] / "rust" / "dynamics" / "airframes"
X8_TOML = AIRFRAMES_DIR / "x8.toml"
#: The linearization's state order; the simulator resets from these (Euler-angle form).
EULER_STATES = ["pn", "pe", "pd", "u", "v", "w", "phi", "theta", "psi", "p", "q", "r"]
CONTROLS = ("delta_e", "delta_a", "delta_t")


# -- a. the X8's level trim against a closed-form balance ------------------------------------
def _x8_level_trim(d: dict, va: float) -> tuple[float, float, float]:
    """(alpha, delta_e, delta_t) of the X8's straight level flight at ``va``, solved here from
    the published force model alone: beta = phi = q = 0 and theta = alpha, so in wind axes
    T cos(alpha) = D and L + T sin(alpha) = m g, and the pitch balance
    C_m(alpha) + C_m_delta_e delta_e = 0 gives delta_e(alpha)."""
    m_rate, a0 = d["stall_blend_rate"], d["alpha0"]

    def sigma(a: float) -> float:
        e_minus, e_plus = math.exp(-m_rate * (a - a0)), math.exp(m_rate * (a + a0))
        return (1 + e_minus + e_plus) / ((1 + e_minus) * (1 + e_plus))

    def c_m_wing(a: float) -> float:  # blended to the flat plate (pitch_stall.form = flat_plate)
        s = sigma(a)
        flat = d["pitch_stall"]["c_m_flat_plate"] * math.copysign(1.0, a) * math.sin(a) ** 2
        return (1 - s) * (d["c_m_0"] + d["c_m_alpha"] * a) + s * flat

    def elevator(a: float) -> float:
        return -c_m_wing(a) / d["c_m_delta_e"]

    def c_l(a: float, de: float) -> float:
        s = sigma(a)
        flat = 2 * math.copysign(1.0, a) * math.sin(a) ** 2 * math.cos(a)
        return (1 - s) * (d["c_l_0"] + d["c_l_alpha"] * a) + s * flat + d["c_l_delta_e"] * de

    def c_d(a: float, de: float) -> float:  # drag.form = polynomial, deflection_drag = quadratic
        p = d["drag"]
        return d["c_d_0"] + p["c_d_alpha1"] * a + p["c_d_alpha2"] * a * a + d["c_d_delta_e"] * de * de

    qs = 0.5 * d["rho"] * va * va * d["wing_area"]
    weight = d["mass"] * d["gravity"]
    # Eliminating T: L + D tan(alpha) = m g, one equation in alpha.
    alpha = brentq(lambda a: qs * (c_l(a, elevator(a)) + c_d(a, elevator(a)) * math.tan(a)) - weight,
                   -0.1, 0.25, xtol=1e-15, rtol=1e-15)
    de = elevator(alpha)
    thrust = qs * c_d(alpha, de) / math.cos(alpha)
    # Ducted fan: T = K V_d (V_d - Va), V_d - Va = x = dt (k_motor - Va): K x^2 + K Va x - T = 0.
    k = 0.5 * d["rho"] * d["s_prop"] * d["c_prop"]
    x = (-va + math.sqrt(va * va + 4 * thrust / k)) / 2
    return alpha, de, x / (d["k_motor"] - va)


@pytest.mark.parametrize("va", [12.0, 14.0, 16.0, 18.0, 20.0, 22.0])
def test_x8_level_trim_matches_the_closed_form_balance(va):
    d = zagi.Airframe.named("x8").to_dict()
    # The balance above holds for these forms only; a change of the data must change it too.
    assert (d["aero_frame"], d["drag"]["form"], d["deflection_drag"], d["pitch_stall"]["form"], d["thrust_model"]) == (
        "wind", "polynomial", "quadratic", "flat_plate", "ducted_fan")
    assert d["k_t_p"] == 0.0 and d["c_ell_0"] == 0.0 and d["c_n_0"] == 0.0 and d["c_y_0"] == 0.0
    alpha, de, dt = _x8_level_trim(d, va)
    # Every speed of this list trims within the throttle's and elevons' range; were one not
    # to, the test says so here rather than skipping it.
    assert 0.0 <= dt <= 1.0, f"{va} m/s needs delta_t = {dt:.3f}, outside [0, 1]"
    assert abs(de) / 2 <= d["elevon_limit"], f"{va} m/s needs delta_e = {de:.3f} rad, past the elevons"
    trim = zagi.trim(va, airframe=zagi.Airframe.named("x8"))
    # Both solve the same equations to round-off (measured agreement ~1e-13).
    assert trim.alpha == pytest.approx(alpha, abs=1e-9)
    assert trim.theta == pytest.approx(alpha, abs=1e-9)
    assert trim.controls["delta_e"] == pytest.approx(de, abs=1e-9)
    assert trim.controls["delta_t"] == pytest.approx(dt, abs=1e-9)
    assert abs(trim.controls["delta_a"]) < 1e-12


# -- b. linear modes against finite differences of the simulated step -------------------------
def _step_map(sim: zagi.Simulator, x: np.ndarray, controls: dict[str, float]) -> np.ndarray:
    """One RK4 step of the simulator from the Euler-angle state ``x``."""
    sim.reset(dict(zip(EULER_STATES, x)))
    sim.step(controls)
    s, o = sim.state, sim.outputs
    return np.array([s["pn"], s["pe"], s["pd"], s["u"], s["v"], s["w"], o["phi"], o["theta"], o["psi"],
                     s["p"], s["q"], s["r"]])


def _finite_difference_a(af: zagi.Airframe, trim: zagi.Trim, h: float = 1e-3, eps: float = 1e-6) -> np.ndarray:
    """The A matrix from central differences of one RK4 step of length ``h``: at a trim
    (where only the positions move, and nothing depends on them) the step's Jacobian is
    P(h A) = I + hA + (hA)^2/2 + (hA)^3/6 + (hA)^4/24, which equals exp(hA) to O(h^5),
    so A = logm(jacobian) / h."""
    sim = zagi.Simulator(airframe=af, dt=h)
    x0 = np.array([trim.state[n] for n in EULER_STATES])
    controls = {k: trim.controls[k] for k in CONTROLS}
    jac = np.empty((12, 12))
    for j in range(12):
        e = np.zeros(12)
        e[j] = eps
        jac[:, j] = (_step_map(sim, x0 + e, controls) - _step_map(sim, x0 - e, controls)) / (2 * eps)
    return np.real(logm(jac)) / h


CASES = [("x8", 18.0, 0.0), ("x8", 12.5, -4.0), ("zagi", 13.0, 0.0), ("zagi", 13.0, -4.0)]


@pytest.mark.parametrize("name, va, gamma_deg", CASES)
def test_linearization_matches_finite_differences_of_the_simulator(name, va, gamma_deg):
    af = zagi.Airframe.named(name)
    trim = zagi.trim(va, gamma=math.radians(gamma_deg), airframe=af)
    lin = zagi.linearize(trim)
    assert lin.state_names == EULER_STATES
    a_fd = _finite_difference_a(af, trim)
    # Measured: max |A_fd - A| ~ 1e-5 against entries up to ~30 (finite-difference noise); a
    # wrong derivative term (a sign, a b/2Va for c/2Va) moves entries by far more.
    assert np.abs(a_fd - lin.a).max() < 2e-4
    eig_fd = np.linalg.eigvals(a_fd)
    for mode in lin.modes():
        value = complex(float(mode["real"]), float(mode["imag"]))  # type: ignore[arg-type]
        assert np.min(np.abs(eig_fd - value)) < 1e-4 * max(1.0, abs(value)), mode["name"]


# -- c. the X8's Dutch roll and its J_xz -----------------------------------------------------
def _x8_modes(**fields: float | str) -> dict[str, dict]:
    af = zagi.Airframe("x8", **fields)
    trim = zagi.trim(18.0, airframe=af)
    assert trim.alpha == pytest.approx(0.0308, abs=1e-4)  # the reference note's trim
    return {str(m["name"]): m for m in zagi.linearize(trim).modes()}


def test_x8_dutch_roll_with_published_jxz_is_unstable():
    modes = _x8_modes()
    dutch, roll = modes["dutch_roll"], modes["roll"]
    # This project's 6-DoF with the published J_xz = 0.9343 at 18 m/s level: the Dutch roll
    # is unstable, sigma = +0.215 1/s, omega = 3.249 rad/s, zeta = -0.066; roll -34.67 1/s.
    # /work/shared/reference/x8.md says sigma = +0.24, omega 3.24, zeta -0.075: the same
    # roll mode, frequency within 0.3 %, but a larger growth rate. That figure is what the
    # model gives with stability-axis forces (the side force and drag not rotated by beta,
    # asserted below); the X8's data ask for the wind frame (aero_frame = "wind").
    assert dutch["real"] == pytest.approx(0.2146, abs=0.005)
    assert dutch["imag"] == pytest.approx(3.2486, abs=0.01)
    assert dutch["zeta"] == pytest.approx(-0.0659, abs=0.003)
    assert roll["real"] == pytest.approx(-34.67, abs=0.05)
    stability = _x8_modes(aero_frame="stability")["dutch_roll"]
    assert stability["real"] == pytest.approx(0.24, abs=0.005)
    assert stability["zeta"] == pytest.approx(-0.075, abs=0.002)


def test_x8_dutch_roll_with_a_tenth_of_jxz_is_damped():
    published, reduced = _x8_modes(), _x8_modes(jxz=0.1 * 0.9343)
    dutch = reduced["dutch_roll"]
    # Measured: sigma = -0.697 1/s, omega = 3.246 rad/s, zeta = 0.210; roll -6.50 1/s
    # (x8.md: zeta 0.20, roll -6.5).
    assert dutch["real"] < -0.5
    assert dutch["zeta"] == pytest.approx(0.21, abs=0.01)
    assert reduced["roll"]["real"] == pytest.approx(-6.50, abs=0.05)
    # J_xz couples roll and yaw only: the longitudinal modes are the same, the spiral nearly.
    for name in ("short_period", "phugoid"):
        assert reduced[name]["real"] == pytest.approx(published[name]["real"], abs=1e-9)
        assert reduced[name]["imag"] == pytest.approx(published[name]["imag"], abs=1e-9)
    assert reduced["spiral"]["real"] == pytest.approx(published["spiral"]["real"], rel=0.01)
    assert published["short_period"]["zeta"] == pytest.approx(0.535, abs=0.005)
    assert published["short_period"]["wn"] == pytest.approx(13.08, abs=0.05)


# -- d. the two landing envs -----------------------------------------------------------------
@pytest.mark.parametrize("env_id", ["ZagiLanding-v0", "X8Landing-v0"])
def test_envs_are_deterministic_under_a_seed(env_id):
    actions = np.random.default_rng(7).uniform(-0.3, 0.3, (20, 3)).astype(np.float32)

    def observations() -> np.ndarray:
        env = gym.make(env_id)
        obs, _ = env.reset(seed=123)
        rows = [obs]
        for action in actions:
            obs, *_ = env.step(action)
            rows.append(obs)
        return np.array(rows)

    first, second = observations(), observations()
    assert np.isfinite(first).all()
    np.testing.assert_array_equal(first, second)
    other = gym.make(env_id)
    assert not np.array_equal(other.reset(seed=124)[0], first[0])


def test_x8_env_flies_the_x8():
    env = gym.make("X8Landing-v0").unwrapped
    config = env.task_config.to_dict()
    assert config["approach_speed"] == 12.5
    assert env.stall_speed == pytest.approx(9.48, abs=0.01)
    assert gym.make("ZagiLanding-v0").unwrapped.task_config.to_dict()["approach_speed"] == 13.0
    same = gym.make("ZagiLanding-v0", airframe=zagi.Airframe.named("x8")).unwrapped
    assert same.task_config.to_dict()["approach_speed"] == 12.5


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_pid_lands_the_x8_in_calm_air(seed):
    env = gym.make("X8Landing-v0", turbulence="none", wind_speed=0.0)
    policy = PidPolicy(env)
    obs, _ = env.reset(seed=seed)
    start, done, info = True, False, {}
    while not done:
        action, _ = policy.predict(obs, episode_start=np.array([start]))
        start = False
        obs, _, terminated, truncated, info = env.step(action)
        done = terminated or truncated
    assert info.get("success"), info


# -- e. bad input ----------------------------------------------------------------------------
def test_unknown_airframe_name_lists_the_shipped_ones():
    assert zagi.AIRFRAMES == ("zagi", "x8")
    with pytest.raises(ValueError, match="cessna") as raised:
        zagi.Airframe.named("cessna")
    assert "zagi" in str(raised.value) and "x8" in str(raised.value)
    with pytest.raises(ValueError, match="cessna"):
        gym.make("ZagiLanding-v0", airframe="cessna")


def _edited_toml(tmp_path: Path, edit) -> Path:
    lines = X8_TOML.read_text().splitlines()
    path = tmp_path / "edited.toml"
    path.write_text("\n".join(edit(lines)) + "\n")
    return path


def test_shipped_toml_reads_back():
    assert zagi.Airframe.from_toml(X8_TOML) == zagi.Airframe.named("x8")
    assert zagi.Airframe.from_toml(AIRFRAMES_DIR / "zagi.toml") == zagi.Airframe.named("zagi")


def test_toml_missing_field_is_named(tmp_path):
    path = _edited_toml(tmp_path, lambda lines: [ln for ln in lines if not ln.startswith("mass ")])
    with pytest.raises(ValueError, match=r"\bmass\b.*missing"):
        zagi.Airframe.from_toml(path)


def test_toml_misspelled_field_suggests_the_right_one(tmp_path):
    path = _edited_toml(tmp_path, lambda lines: [ln.replace("mass =", "masss =") if ln.startswith("mass ") else ln
                                                 for ln in lines])
    with pytest.raises(ValueError, match=r"masss.*did you mean `mass`"):
        zagi.Airframe.from_toml(path)


def test_toml_non_finite_field_is_named(tmp_path):
    path = _edited_toml(tmp_path, lambda lines: ["jxz = nan" if ln.startswith("jxz ") else ln for ln in lines])
    with pytest.raises(ValueError, match=r"jxz.*finite"):
        zagi.Airframe.from_toml(path)


def test_the_report_replaces_only_the_generated_part():
    from zagi.airframe_report import END_MARK, replace_generated

    doc = f"intro\n<!-- generated by old -->\nold table\n{END_MARK}\n\nreading\n"
    new = replace_generated(doc, "<!-- generated by new -->\nnew table\n")
    assert new == f"intro\n<!-- generated by new -->\nnew table\n\n{END_MARK}\n\nreading\n"
    with pytest.raises(ValueError, match="generated part"):
        replace_generated("no marks", "x")
