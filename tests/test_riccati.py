"""The Rust Riccati solvers against SciPy (a test dependency only)."""

import numpy as np
import pytest
import scipy.linalg

import zagi


def _zagi_models():
    """Longitudinal (inputs delta_e, delta_t) and lateral (delta_a) models at two trims,
    without the neutral altitude/heading states (they make the pair undetectable with a
    zero weight and are what the integrators of the designs handle)."""
    out = []
    for va in (12.0, 15.0):
        lin = zagi.linearize(zagi.trim(va))
        lon, lat = lin.longitudinal(), lin.lateral()
        out.append((f"lon{va:g}", lon.a[:4, :4], lon.b[:4, :]))
        out.append((f"lat{va:g}", lat.a[:4, :4], lat.b[:4, :]))
    return out


def _random_stabilizable(seed, n, m):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(n, n))
    b = rng.normal(size=(n, m))
    return a, b


def _relerr(x, ref):
    return np.linalg.norm(x - ref) / np.linalg.norm(ref)


@pytest.mark.parametrize("name, a, b", _zagi_models())
def test_care_and_dare_match_scipy_on_the_zagi(name, a, b):
    n, m = b.shape
    q, r = np.eye(n), np.eye(m) * 0.5
    np.testing.assert_array_less(_relerr(zagi.solve_care(a, b, q, r), scipy.linalg.solve_continuous_are(a, b, q, r)), 1e-8)
    ad = scipy.linalg.expm(a * 0.02)
    bd = np.linalg.solve(a, (ad - np.eye(n)) @ b)
    np.testing.assert_array_less(_relerr(zagi.solve_dare(ad, bd, q, r), scipy.linalg.solve_discrete_are(ad, bd, q, r)), 1e-8)


@pytest.mark.parametrize("seed", range(20))
def test_care_and_dare_match_scipy_on_random_systems(seed):
    n, m = 2 + seed % 7, 1 + seed % 3
    a, b = _random_stabilizable(seed, n, m)
    rng = np.random.default_rng(100 + seed)
    c = rng.normal(size=(n, n))
    q = c @ c.T + 0.1 * np.eye(n)
    r = np.diag(rng.uniform(0.5, 2.0, size=m))
    x = zagi.solve_care(a, b, q, r)
    assert _relerr(x, scipy.linalg.solve_continuous_are(a, b, q, r)) <= 1e-8
    k = np.linalg.solve(r, b.T @ x)
    assert np.linalg.eigvals(a - b @ k).real.max() < 0.0
    ad = a / (1.2 * np.abs(np.linalg.eigvals(a)).max())  # some modes stable, none on the circle
    xd = zagi.solve_dare(ad, b, q, r)
    assert _relerr(xd, scipy.linalg.solve_discrete_are(ad, b, q, r)) <= 1e-8


def test_bad_riccati_input_names_the_argument():
    a, b = np.eye(2), np.ones((2, 1))
    with pytest.raises(ValueError, match="r"):
        zagi.solve_care(a, b, np.eye(2), -np.eye(1))
    with pytest.raises(ValueError, match="b"):
        zagi.solve_care(a, np.ones((3, 1)), np.eye(2), np.eye(1))
    with pytest.raises(ValueError, match="a"):
        zagi.solve_care(np.full((2, 2), np.nan), b, np.eye(2), np.eye(1))
    with pytest.raises(zagi.ZagiError):
        zagi.solve_care(np.eye(2), np.array([[1.0], [0.0]]), np.eye(2), np.eye(1))  # unstabilizable
