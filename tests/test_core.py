"""The flight core through its Python binding: oracles, determinism and bad input."""

import math

import numpy as np
import pytest

import zagi

LEVEL_STATE = {
    "pn": 0.0, "pe": 0.0, "pd": -100.0, "u": 13.0, "v": 0.0, "w": 1.5,
    "phi": 0.0, "theta": 0.1, "psi": 0.0, "p": 0.0, "q": 0.0, "r": 0.0,
}
CONTROLS = {"delta_e": -0.3, "delta_a": 0.0, "delta_t": 0.5}


def test_airframe_defaults_are_table_e1():
    af = zagi.Airframe.zagi().to_dict()
    assert af["mass"] == 1.56
    assert af["c_n_beta"] == -0.0004
    assert af["c_d_delta_e"] == 0.3045
    assert af["deflection_drag"] == "linear"
    assert zagi.Airframe() == zagi.Airframe.zagi()


def test_airframe_toml_round_trip(tmp_path):
    af = zagi.Airframe(mass=1.8, deflection_drag="absolute")
    path = tmp_path / "zagi.toml"
    af.to_toml(path)
    assert zagi.Airframe.from_toml(path) == af
    # Every field is required: a file with one field names the first one it lacks.
    path.write_text("jz = 0.2\n")
    with pytest.raises(ValueError, match="airframe.name: missing field"):
        zagi.Airframe.from_toml(path)


@pytest.mark.parametrize(
    "fields, name",
    [
        ({"mass": 0.0}, "airframe.mass"),
        ({"jx": -0.1}, "airframe.jx"),
        ({"wing_area": math.nan}, "airframe.wing_area"),
        ({"c_l_alpha": math.inf}, "airframe.c_l_alpha"),
        ({"jxz": 0.3}, r"airframe\.jx/jz/jxz.*jxz = 0\.3"),
        ({"jx": 1e-12}, r"airframe\.jx/jz/jxz.*jx = 1e-12"),
        ({"span_typo": 1.0}, "airframe.span_typo"),
        ({"mass": "heavy"}, "airframe"),
    ],
)
def test_invalid_airframe_names_the_field(fields, name):
    with pytest.raises(ValueError, match=name):
        zagi.Airframe(**fields)


def test_bad_toml_file_names_the_field(tmp_path):
    path = tmp_path / "bad.toml"
    zagi.Airframe(mass=1.0).to_toml(path)
    path.write_text(path.read_text().replace("mass = 1.0", "mass = -2.0"))
    with pytest.raises(ValueError, match="airframe.mass"):
        zagi.Airframe.from_toml(path)
    with pytest.raises(OSError):
        zagi.Airframe.from_toml(tmp_path / "missing.toml")


@pytest.mark.parametrize("dt", [0.0, -0.01, math.nan, math.inf])
def test_bad_dt_is_a_value_error(dt):
    with pytest.raises(ValueError, match="dt"):
        zagi.Simulator(dt=dt)


def test_unknown_names_are_value_errors():
    with pytest.raises(ValueError, match="model"):
        zagi.Simulator(model="seven_dof")
    with pytest.raises(ValueError, match="turbulence"):
        zagi.Wind(turbulence="stormy")
    with pytest.raises(ValueError, match="model"):
        zagi.Wind(model="von-karman")
    with pytest.raises(ValueError, match="steady_ned"):
        zagi.Wind(steady_ned=(math.nan, 0.0, 0.0))
    with pytest.raises(ValueError, match="wind"):
        zagi.Simulator(model="point_mass_2d", wind=zagi.Wind(turbulence="light"))


def test_bad_controls_and_states_are_value_errors():
    sim = zagi.Simulator(seed=0)
    sim.reset(LEVEL_STATE)
    with pytest.raises(ValueError, match="controls.delta_t"):
        sim.step({"delta_e": 0.0, "delta_a": 0.0, "delta_t": math.nan})
    with pytest.raises(ValueError, match="controls.delta_a"):
        sim.step({"delta_e": 0.0, "delta_a": math.inf, "delta_t": 0.5})
    with pytest.raises(ValueError, match="controls.delta_t"):
        sim.step({"delta_e": 0.0, "delta_a": 0.0})
    with pytest.raises(ValueError, match="controls.rudder"):
        sim.step({**CONTROLS, "rudder": 0.1})
    with pytest.raises(ValueError, match="state.u"):
        sim.reset({**LEVEL_STATE, "u": math.nan})
    with pytest.raises(ValueError, match="state.e0"):
        sim.reset({**LEVEL_STATE, "e0": 1.0})
    with pytest.raises(TypeError):
        sim.step({"delta_e": "up", "delta_a": 0.0, "delta_t": 0.5})
    assert sim.time == 0.0  # nothing above advanced the clock


def test_divergence_is_a_zagi_error_not_a_nan():
    # An absurd airframe (tiny inertia, huge control power) blows up within a few steps.
    af = zagi.Airframe(jx=1e-9, jy=1e-9, jz=1e-9, jxz=0.0, c_m_delta_e=-1e6, c_ell_delta_a=1e6)
    sim = zagi.Simulator(airframe=af, dt=0.1, seed=0)
    sim.reset(LEVEL_STATE)
    with pytest.raises(zagi.ZagiError, match="non-finite"):
        for _ in range(10_000):
            sim.step({"delta_e": 0.4, "delta_a": 0.4, "delta_t": 1.0})
    assert all(math.isfinite(v) for v in sim.state.values())


def test_state_dict_is_named_and_quaternion_is_unit():
    sim = zagi.Simulator(seed=0, wind=zagi.Wind(turbulence="moderate"))
    sim.reset(LEVEL_STATE)
    for _ in range(500):
        sim.step(CONTROLS)
    s = sim.state
    assert list(s) == sim.state_names
    assert abs(s["e0"] ** 2 + s["e1"] ** 2 + s["e2"] ** 2 + s["e3"] ** 2 - 1.0) < 1e-12
    assert sim.time == pytest.approx(5.0)
    assert 5.0 < sim.outputs["va"] < 30.0


def test_point_mass_2d_straight_line_through_python():
    sim = zagi.Simulator(model="point_mass_2d", dt=0.01)
    sim.reset({"x": 0.0, "y": 100.0, "v": 20.0, "psi": math.pi / 4})
    for _ in range(18000):
        sim.step({"a_lon": 0.0, "a_lat": 0.0})
    d = 20.0 * 180.0 / math.sqrt(2.0)
    assert sim.state["x"] == pytest.approx(d, rel=1e-9)
    assert sim.state["y"] == pytest.approx(100.0 + d, rel=1e-9)


def _turbulent_run(seed):
    wind = zagi.Wind(steady_ned=(1.0, 4.0, 0.0), turbulence="light")
    sim = zagi.Simulator(wind=wind, seed=seed)
    sim.reset(LEVEL_STATE)
    rows = []
    for _ in range(300):
        sim.step(CONTROLS)
        rows.append(list(sim.state.values()))
    return np.array(rows)


def test_same_seed_is_bit_identical_and_new_seed_differs():
    a, b, c = _turbulent_run(4), _turbulent_run(4), _turbulent_run(5)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_reset_with_seed_replays_the_turbulence():
    sim = zagi.Simulator(wind=zagi.Wind(turbulence="light"), seed=9)
    runs = []
    for _ in range(2):
        sim.reset(LEVEL_STATE, seed=9)
        for _ in range(200):
            sim.step(CONTROLS)
        runs.append(sim.state)
    assert runs[0] == runs[1]


@pytest.mark.parametrize("model", ["mil-f-8785c", "beard"])
@pytest.mark.parametrize("level", ["light", "moderate", "severe"])
def test_dryden_sigma_matches_spec(model, level):
    # 2000 correlation times of the slowest channel: the sample sigma's standard error is
    # about sqrt(T / 2D) = 1.6 %, so the 5 % bound is a 3-sigma statement.
    va, altitude = 25.0, 20.0
    p = zagi.dryden_parameters(level, altitude, model=model)
    slowest = max(p["l_u"], p["l_v"], p["l_w"]) / va
    g = zagi.dryden_gusts(level, va, altitude, duration=2000 * slowest, dt=0.01, seed=1, model=model)
    sigma = g.std(axis=0)
    spec = np.array([p["sigma_u"], p["sigma_v"], p["sigma_w"]])
    np.testing.assert_allclose(sigma, spec, rtol=0.05)


def test_dryden_u_autocorrelation_decays_as_exp():
    va, altitude, dt = 20.0, 15.0, 0.01
    p = zagi.dryden_parameters("moderate", altitude)
    t_u = p["l_u"] / va
    u = zagi.dryden_gusts("moderate", va, altitude, duration=5000 * t_u, dt=dt, seed=2)[:, 0]
    u = u - u.mean()
    for lag_t in (0.5, 1.0, 2.0):
        k = int(round(lag_t * t_u / dt))
        rho = np.dot(u[:-k], u[k:]) / np.dot(u, u)
        assert rho == pytest.approx(math.exp(-va * k * dt / p["l_u"]), abs=0.03)


def test_dryden_series_shape_seed_and_validation():
    g = zagi.dryden_gusts("light", 12.0, 30.0, duration=10.0, dt=0.01, seed=3)
    assert g.shape == (1000, 3) and g.dtype == np.float64
    assert np.array_equal(g, zagi.dryden_gusts("light", 12.0, 30.0, 10.0, seed=3))
    assert not np.array_equal(g, zagi.dryden_gusts("light", 12.0, 30.0, 10.0, seed=4))
    assert not zagi.dryden_gusts("none", 12.0, 30.0, 1.0).any()
    for kwargs, name in [({"dt": 0.0}, "dt"), ({"dt": math.nan}, "dt"), ({"duration": -1.0}, "duration")]:
        args = {"turbulence": "light", "va": 12.0, "altitude": 30.0, "duration": 1.0, **kwargs}
        with pytest.raises(ValueError, match=name):
            zagi.dryden_gusts(**args)
    with pytest.raises(ValueError, match="va"):
        zagi.dryden_gusts("light", 0.0, 30.0, 1.0)


def test_stub_matches_the_built_module():
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "mypy.stubtest", "zagi._core"], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_reference_step_timer_reports_a_positive_time_that_grows_with_the_steps():
    """The benchmarks' reference physics (rust/dynamics/reference_step.rs) runs and is timed."""
    few, many = zagi._core.reference_step_seconds(100), zagi._core.reference_step_seconds(100_000)
    assert 0.0 < few < many and math.isfinite(many)
