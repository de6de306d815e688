"""The figures of zagi.metrics: rates and their Wilson interval, control effort and
variation, distribution figures."""

import math

import numpy as np
import pytest

import zagi

from zagi.metrics import (
    ControlTally,
    bootstrap_interval,
    command_units,
    control_effort,
    control_variation,
    count,
    distribution,
    format_rate,
    iqm,
    rate,
    smoothed_fall,
    wilson_interval,
)


def test_wilson_interval_known_values():
    # 8 of 10 at 95 %: the textbook (0.4902, 0.9433).
    lo, hi = wilson_interval(8, 10)
    assert lo == pytest.approx(0.4902, abs=5e-5) and hi == pytest.approx(0.9433, abs=5e-5)
    # 1 of 2: symmetric about 0.5.
    lo, hi = wilson_interval(1, 2)
    assert lo == pytest.approx(1 - hi) and lo == pytest.approx(0.0945, abs=5e-5)
    # A wider z widens it.
    lo99, hi99 = wilson_interval(8, 10, z=2.575829)
    assert lo99 < wilson_interval(8, 10)[0] and hi99 > wilson_interval(8, 10)[1]


def test_wilson_interval_edges():
    # 0 of n and n of n: not empty, closed at the bound (0 of 100: about 0 to 3.7 %).
    lo, hi = wilson_interval(0, 100)
    assert lo == 0.0 and hi == pytest.approx(0.0370, abs=5e-5)
    lo, hi = wilson_interval(100, 100)
    assert hi == 1.0 and lo == pytest.approx(0.9630, abs=5e-5)
    assert wilson_interval(0, 1) == (0.0, pytest.approx(0.7935, abs=5e-5))
    for k in range(11):
        lo, hi = wilson_interval(k, 10)
        assert 0.0 <= lo <= k / 10 <= hi <= 1.0


@pytest.mark.parametrize("successes, n", [(0, 0), (1, 0), (-1, 10), (11, 10), (1.5, 10), (True, 10), (1, 2.0)])
def test_wilson_interval_refuses_bad_counts(successes, n):
    with pytest.raises(ValueError):
        wilson_interval(successes, n)


@pytest.mark.parametrize("z", [0.0, -1.96, math.nan, math.inf])
def test_wilson_interval_refuses_bad_z(z):
    with pytest.raises(ValueError, match="z"):
        wilson_interval(1, 2, z=z)


def test_rates_and_their_text():
    assert rate([True, False, True, True]) == 0.75
    assert math.isnan(rate([]))
    assert count(0.75, 4) == 3 and count(0.29, 100) == 29 and count(rate([True] * 7 + [False] * 93), 100) == 7
    assert format_rate(8, 10) == "80% (49–94)"
    assert format_rate(0, 5) == "0% (0–43)"


def test_control_effort_and_variation():
    # Two episodes: one holds a command for 3 steps; one alternates elevator +-1 and stops
    # after 2 steps (its third action is not counted).
    tally = ControlTally(2)
    held = [0.5, -0.5, 0.0]  # throttle 0 is 0.5 of full
    for k in range(3):
        swing = [1.0 if k % 2 == 0 else -1.0, 0.0, -1.0]
        tally.add(np.array([held, swing], dtype=np.float32), np.array([True, k < 2]))
    steps = np.array([3, 2])
    effort, variation = tally.effort(steps), tally.variation(steps)
    assert effort[0] == pytest.approx(0.5) and variation[0] == 0.0
    # Elevator 1, aileron 0, throttle 0: RMS sqrt(1/3); from the second step |2 - 0| / 3 per channel.
    assert effort[1] == pytest.approx(math.sqrt(1 / 3)) and variation[1] == pytest.approx(2 / 3)
    # Clipped, throttle in [0, 1].
    np.testing.assert_array_equal(command_units(np.array([[2.0, -3.0, 1.0], [0.0, 0.0, -5.0]])),
                                  [[1.0, -1.0, 1.0], [0.0, 0.0, 0.0]])


def test_one_episode_figures_are_the_tallys_bit_for_bit():
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1.5, 1.5, (2, 500, 3)).astype(np.float32)
    tally = ControlTally(2)
    for k in range(500):
        tally.add(actions[:, k], np.array([True, k < 300]))
    steps = np.array([500, 300])
    for i, n in enumerate(steps):
        assert control_effort(actions[i, :n]) == tally.effort(steps)[i]
        assert control_variation(actions[i, :n]) == tally.variation(steps)[i]
    # One step: its effort, no variation; none: nothing.
    assert control_effort([[0.5, -0.5, 0.0]]) == pytest.approx(0.5) and control_variation([[0.5, -0.5, 0.0]]) == 0.0
    assert control_effort(np.zeros((0, 3))) == 0.0 and control_variation(np.zeros((0, 3))) == 0.0


def test_distribution():
    figures = distribution(np.array([-2.0, -1.0, 0.0, 1.0, 2.0]))
    assert figures["n"] == 5 and figures["mean"] == 0.0 and figures["p50"] == 0.0
    assert figures["std"] == pytest.approx(math.sqrt(2.0)) and figures["abs_mean"] == pytest.approx(1.2)
    assert figures["p5"] == pytest.approx(-1.8) and figures["p95"] == pytest.approx(1.8)
    assert figures["abs_p95"] == pytest.approx(2.0)
    empty = distribution(np.array([]))
    assert empty["n"] == 0 and all(v is None for k, v in empty.items() if k != "n")


def test_smoothed_fall_reports_a_fall_and_not_the_noise_of_the_best_evaluation():
    # A curve that ends at its best falls 0; one that drops from a plateau by 30 points
    # falls 30 once the drop fills the window.
    assert smoothed_fall([0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6]) == 0.0
    assert smoothed_fall([0.6] * 10 + [0.3] * 5) == pytest.approx(0.3)
    assert smoothed_fall([0.5, 0.2], window=5) == 0.0 and math.isnan(smoothed_fall([]))
    # A policy that never changes (50 % on 100 landings, 40 evaluations): the best evaluation
    # exceeds the last by about 10 points on average, the smoothed figure by about 4.
    rng = np.random.default_rng(0)
    runs = rng.binomial(100, 0.5, size=(2000, 40)) / 100
    raw = np.mean(runs.max(axis=1) - runs[:, -1])
    smooth = np.mean([smoothed_fall(r) for r in runs])
    assert 0.09 < raw < 0.12 and smooth < 0.05, (raw, smooth)


def test_the_sideslip_signature_keeps_each_episodes_largest_beta_over_its_live_steps():
    from zagi.metrics import SideslipSignature

    names = [f[0] for f in zagi.OBSERVATION_FIELDS]
    _, offset, scale = zagi.OBSERVATION_FIELDS[names.index("beta")][:3]

    def obs(*betas_deg):
        o = np.zeros((len(betas_deg), len(names)), dtype=np.float32)
        o[:, names.index("beta")] = (np.radians(betas_deg) - offset) / scale
        return o

    s = SideslipSignature()
    assert s.max_deg.size == 0 and math.isnan(s.share_past(25.0))
    s(None, obs(10.0, -30.0), np.array([True, True]))
    s(None, obs(-20.0, 80.0), np.array([True, False]))  # the second episode has ended
    np.testing.assert_allclose(s.max_deg, [20.0, 30.0], rtol=1e-5)
    assert s.share_past(25.0) == pytest.approx(1 / 3)
    assert s.share_past(5.0) == 1.0


def test_dither_signature_reads_the_episodes_airframe():
    """A full-throw elevator step is twice the elevon limit: 50 deg on the Zagi, 60 on the X8,
    over one 20 ms control step."""
    import numpy as np

    from zagi.env import make_task_config
    from zagi.metrics import DitherSignature

    obs = np.zeros((1, len(zagi.OBSERVATION_FIELDS)), dtype=np.float32)
    live = np.ones(1, dtype=bool)
    for airframe, limit in (("zagi", 25.0), ("x8", 30.0)):
        d = DitherSignature(make_task_config(airframe=airframe).to_dict())
        d(np.array([[0.0, 0.0, 0.0]]), obs, live)
        d(np.array([[0.5, 0.0, 0.0]]), obs, live)
        # delta_e = 0.5 * 2 * limit moves each elevon by limit / 2 in 0.02 s.
        assert d.elevon_rate_p95 == pytest.approx(limit / 2 / 0.02)


def test_iqm_and_its_bootstrap_interval_agree_with_rliable():
    """The sweeps' statistics are rliable's (Agarwal et al. 2021): the same interquartile
    mean, and a percentile-bootstrap interval within sampling noise of rliable's (the two draw
    different resamples)."""
    pytest.importorskip("rliable")
    from rliable import library
    from rliable import metrics as rl

    rng = np.random.default_rng(7)
    for n in (4, 5, 8, 20):
        scores = rng.uniform(size=n)
        assert iqm(scores) == pytest.approx(rl.aggregate_iqm(scores[:, None]), abs=1e-12)
    scores = rng.uniform(size=20)
    _, intervals = library.get_interval_estimates(
        {"runs": scores[:, None]}, lambda s: np.array([rl.aggregate_iqm(s)]), reps=20_000)
    np.testing.assert_allclose(bootstrap_interval(scores, reps=20_000), intervals["runs"][:, 0], atol=0.01)
