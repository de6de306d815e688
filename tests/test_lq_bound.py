"""The longitudinal LQ bound (zagi.lq_bound): the covariance against closed forms and a
Monte Carlo of the linear closed loop, and the design's physics."""

import math

import numpy as np
import pytest

from zagi import lq_bound


def test_scalar_lyapunov_is_the_closed_form():
    # dx = -a x dt + s dW: X = s^2 / (2 a)
    a, s = 2.5, 0.7
    assert math.isclose(float(lq_bound.stationary_covariance([[-a]], [[s]])[0, 0]), s**2 / (2 * a), rel_tol=1e-12)
    with pytest.raises(ValueError):
        lq_bound.stationary_covariance([[0.1]], [[1.0]])


def test_dryden_w_filter_has_the_table_sigma():
    d = lq_bound.design_model("zagi", "light")
    x = lq_bound.stationary_covariance(d.a[8:, 8:], d.g[8:])
    c = lq_bound.gust_w_index(d)[8:]
    assert math.isclose(math.sqrt(c @ x @ c), d.gust["sigma_w"], rel_tol=1e-9)
    assert math.isclose(math.sqrt(x[0, 0]), d.gust["sigma_u"], rel_tol=1e-9)


@pytest.fixture(scope="module")
def design():
    d = lq_bound.design_model("x8", "light")
    return d, lq_bound.lqr(d, 0.5, 1.0, 2.0, 0.5, 0.3)


def test_covariance_is_symmetric_positive_definite(design):
    _, res = design
    x = res["covariance"]
    assert np.allclose(x, x.T)
    assert np.linalg.eigvalsh(x).min() > 0
    assert np.linalg.eigvals(res["closed"]).real.max() < 0


def test_covariance_matches_a_monte_carlo_of_the_closed_loop(design):
    d, res = design
    x = res["covariance"]
    # exact (Van Loan) steps from rest, 40 s: the slowest closed-loop pole has decayed
    slow = -np.linalg.eigvals(res["closed"]).real.min()
    assert slow > 0.2
    sample = lq_bound.simulate_covariance(res["closed"], d.g, 0.05, 800, runs=3000, seed=4)
    idx = [lq_bound.STATES.index(s) for s in ("u", "w", "theta", "e_h", "u_g")]
    for i in idx:
        # the sample variance of 3000 Gaussians: relative standard error sqrt(2 / 3000) = 2.6 %
        assert abs(sample[i, i] / x[i, i] - 1) < 0.12, (lq_bound.STATES[i], sample[i, i], x[i, i])
    hdot = d.c_hdot @ sample @ d.c_hdot
    assert abs(hdot / (d.c_hdot @ x @ d.c_hdot) - 1) < 0.12


def test_more_turbulence_widens_the_touchdown():
    light = lq_bound.lqr(lq_bound.design_model("zagi", "light"), 0.5, 1.0, 2.0, 0.5, 0.3)
    severe = lq_bound.lqr(lq_bound.design_model("zagi", "severe"), 0.5, 1.0, 2.0, 0.5, 0.3)
    assert severe["sigma_sink"] > 2 * light["sigma_sink"]
    assert severe["success"] < light["success"] <= 1.0
    # the joint fraction is at most each marginal
    assert light["success"] <= min(light["p_sink"], light["p_along"]) + 1e-9
