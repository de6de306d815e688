"""The TECS reference policy (total energy control with L1 lateral guidance): wired in beside
PID and LQR, refusing bad input by name, and landing calm approaches on both airframes."""

import json

import numpy as np
import pytest

import zagi
from zagi import _core, cli, evaluate
from zagi.policies import AUTOPILOTS, NAMES, TecsPolicy, make_policy, reference_policy
from zagi.rollout import run_episodes


def test_tecs_is_a_reference_policy_beside_pid_and_lqr():
    assert AUTOPILOTS == ("pid", "lqr", "tecs")
    assert "tecs" in NAMES and "tecs" in evaluate.POLICIES
    # The published grids keep their policies; TECS flies when asked for.
    assert "tecs" not in evaluate.DEFAULT_POLICIES
    assert isinstance(reference_policy("tecs", turbulence="none"), TecsPolicy)
    assert isinstance(make_policy("tecs", {"airframe": "x8"}), TecsPolicy)
    # The thesis' simulations keep their two autopilots.
    assert "tecs" not in _core.CONTROLLERS
    with pytest.raises(ValueError, match="controller.*pid, lqr or tecs"):
        _core.ReferencePolicy("energy", _core.LandingTaskConfig())


def _observation(seed=1):
    task = _core.LandingTask(_core.LandingTaskConfig())
    obs = np.zeros(len(_core.OBSERVATION_FIELDS), dtype=np.float32)
    task.reset(seed, obs)
    return obs


@pytest.mark.parametrize(("field", "index"), [("x", 0), ("vy", 5)])
def test_a_non_finite_observation_raises_value_error_naming_the_field(field, index):
    policy = TecsPolicy()
    single = _observation()
    single[index] = np.nan
    with pytest.raises(ValueError, match=rf"observation\.{field}\b"):
        policy.predict(single, episode_start=np.array([True]))
    batch = np.stack([_observation()] * 3)
    batch[1, index] = np.inf
    with pytest.raises(ValueError, match=rf"observation\.{field} \(row 1"):
        policy.predict(batch, episode_start=np.ones(3, dtype=bool))
    # Unharmed: a good observation still gives a finite action.
    action, _ = policy.predict(_observation(), episode_start=np.array([True]))
    assert np.isfinite(action).all()


def test_any_finite_observation_gives_a_finite_action_in_the_box():
    # Far outside the observation box: the core neither panics nor returns a non-finite action.
    policy = TecsPolicy(airframe="x8")
    rng = np.random.default_rng(0)
    for scale in (1.0, 1e3, 1e10, 1e30):
        batch = (rng.standard_normal((8, 23)) * scale).astype(np.float32)
        actions, _ = policy.predict(batch, episode_start=np.ones(8, dtype=bool))
        assert np.isfinite(actions).all() and (np.abs(actions) <= 1).all()


@pytest.mark.parametrize("airframe", zagi.AIRFRAMES)
def test_tecs_lands_calm_approaches_on_both_airframes(airframe):
    # Calm air (no turbulence, no wind), the default start dispersion: 50 episodes each,
    # seeds the other tests do not use; at least 98 % must succeed.
    kwargs = {"airframe": airframe, "turbulence": "none", "wind_speed": 0.0}
    episodes = run_episodes(TecsPolicy(**kwargs), list(range(900000, 900050)), kwargs)
    assert episodes.success_rate >= 0.98, dict(zip(*np.unique(episodes.end["reason"], return_counts=True)))
    # A calm landing is a soft one: the flare's sink-rate demand ends at the touchdown sink.
    assert np.median(episodes.end["sink_rate"]) < 0.5


def test_zagi_evaluate_scores_tecs_beside_pid_and_lqr(tmp_path):
    out = tmp_path / "ev"
    assert cli.main(["evaluate", "--airframe", "x8", "--policies", "pid,lqr,tecs", "--episodes", "2",
                     "--turbulence", "none", "--crosswind", "4", "--no-progress", "--out", str(out)]) == 0
    document = json.loads((out / "results.json").read_text())
    assert document["policies"] == ["pid", "lqr", "tecs"]
    assert document["cells"][0]["policies"]["tecs"]["episodes"] == 2
    assert "| tecs |" in (out / "results.md").read_text()
