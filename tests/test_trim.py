"""Trim and linearization through the Python API and the ``zagi trim`` CLI."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import zagi


def test_six_dof_level_trim_fields():
    trim = zagi.trim(15.0)
    assert trim.residual <= 1e-9
    assert set(trim.controls) >= {"delta_e", "delta_a", "delta_t", "elevon_right", "elevon_left"}
    assert 0.0 <= trim.controls["delta_t"] <= 1.0
    assert trim.controls["delta_e"] == pytest.approx(trim.controls["elevon_right"] + trim.controls["elevon_left"])
    assert trim.alpha == pytest.approx(trim.theta, abs=1e-12)  # level: gamma = theta - alpha = 0
    assert trim.phi == 0.0 or abs(trim.phi) < 1e-12
    assert set(trim.state) == {"pn", "pe", "pd", "u", "v", "w", "phi", "theta", "psi", "p", "q", "r"}


@pytest.mark.parametrize("va, gamma_deg, radius", [(12.0, 0.0, math.inf), (13.0, -4.0, math.inf),
                                                   (15.0, 0.0, 80.0), (13.0, 2.0, -120.0), (14.0, -3.0, 100.0)])
@pytest.mark.parametrize("model", ["six_dof", "point_mass_3d"])
def test_trim_residual_is_tiny(model, va, gamma_deg, radius):
    trim = zagi.trim(va, gamma=math.radians(gamma_deg), radius=radius, model=model)
    assert trim.residual <= 1e-9


@pytest.mark.parametrize("model", ["coordinated_2d", "point_mass_2d"])
def test_planar_trims(model):
    trim = zagi.trim(20.0, radius=100.0, model=model)
    assert trim.residual <= 1e-9
    if model == "coordinated_2d":
        assert trim.state["phi"] == pytest.approx(math.atan(20.0**2 / (100.0 * 9.81)))
    else:
        assert trim.controls["a_lat"] == pytest.approx(4.0)


def test_trim_flies_in_the_simulator():
    trim = zagi.trim(15.0, radius=100.0)
    sim = zagi.Simulator(dt=0.01, seed=0)
    sim.reset(trim.state)
    controls = {k: trim.controls[k] for k in ("delta_e", "delta_a", "delta_t")}
    h0 = sim.outputs["h"]
    for _ in range(1000):
        sim.step(controls)
    assert sim.outputs["va"] == pytest.approx(15.0, abs=1e-3)
    assert sim.outputs["h"] == pytest.approx(h0, abs=0.05)


def test_infeasible_trim_names_the_limit():
    with pytest.raises(ValueError, match="delta_t"):
        zagi.trim(25.0, gamma=math.radians(10.0))
    with pytest.raises(ValueError, match="va"):
        zagi.trim(-1.0)
    with pytest.raises(ValueError, match="model"):
        zagi.trim(12.0, model="jet")


def test_linearization_shapes_and_symmetry():
    lin = zagi.linearize(zagi.trim(15.0))
    assert lin.a.shape == (12, 12) and lin.b.shape == (12, 3)
    assert lin.state_names == ["pn", "pe", "pd", "u", "v", "w", "phi", "theta", "psi", "p", "q", "r"]
    assert lin.input_names == ["delta_e", "delta_a", "delta_t"]
    lon, lat = lin.longitudinal(), lin.lateral()
    assert lon.state_names == ["u", "w", "q", "theta", "h"] and lon.input_names == ["delta_e", "delta_t"]
    assert lat.state_names == ["v", "p", "r", "phi", "psi"] and lat.input_names == ["delta_a"]
    idx = {n: i for i, n in enumerate(lin.state_names)}
    lon_i = [idx[n] for n in ("u", "w", "q", "theta")]
    lat_i = [idx[n] for n in ("v", "p", "r", "phi")]
    assert np.abs(lin.a[np.ix_(lon_i, lat_i)]).max() < 1e-9
    assert np.abs(lin.a[np.ix_(lat_i, lon_i)]).max() < 1e-9


def test_modes_are_named_and_consistent_with_eigenvalues():
    lin = zagi.linearize(zagi.trim(12.0))
    modes = lin.modes()
    names = {m["name"] for m in modes}
    assert {"short_period", "phugoid", "roll", "spiral"} <= names
    eig = np.concatenate([np.linalg.eigvals(lin.longitudinal().a), np.linalg.eigvals(lin.lateral().a)])
    for m in modes:
        assert np.min(np.abs(eig - complex(m["real"], m["imag"]))) < 1e-6
    short = next(m for m in modes if m["name"] == "short_period")
    assert short["real"] < 0.0


def test_transfer_functions_follow_the_book_formulas():
    trim = zagi.trim(15.0)
    tf = zagi.linearize(trim).transfer_functions()
    af = zagi.Airframe().to_dict()
    qbar_c = 0.5 * af["rho"] * 15.0**2 * af["wing_area"] * af["chord"] / af["jy"]
    assert tf["a_theta2"] == pytest.approx(-qbar_c * af["c_m_alpha"])
    assert tf["a_theta3"] == pytest.approx(qbar_c * af["c_m_delta_e"])
    assert tf["a_phi2"] > 0.0 and tf["a_phi1"] > 0.0


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "zagi.cli", *args], capture_output=True, text=True, check=False)


def test_cli_trim_json_and_table():
    out = _cli("trim", "--va", "13", "--gamma", "-4", "--radius", "80", "--modes", "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["residual"] <= 1e-9
    assert {"name", "real", "imag", "wn", "zeta", "time_constant"} <= set(report["modes"][0])
    table = _cli("trim", "--va", "12", "--modes")
    assert table.returncode == 0 and "short_period" in table.stdout
    bad = _cli("trim", "--va", "30", "--gamma", "12")
    assert bad.returncode == 2 and "delta_t" in bad.stderr


def test_linear_deflection_drag_limits_the_descent_angle():
    # With the published linear C_D_delta_e * delta_e term the trim elevator (negative)
    # lowers the drag, so even a windmilling propeller (delta_t = 0) cannot hold a 4 deg
    # descent at 12 m/s; at 13 m/s it can. The |delta_e| form descends steeply.
    with pytest.raises(ValueError, match="delta_t"):
        zagi.trim(12.0, gamma=math.radians(-4.0))
    assert zagi.trim(13.0, gamma=math.radians(-4.0)).controls["delta_t"] < 0.2
    steep = zagi.trim(12.0, gamma=math.radians(-4.0), airframe=zagi.Airframe(deflection_drag="absolute"))
    assert 0.3 < steep.controls["delta_t"] < 1.0
