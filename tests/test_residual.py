"""The residual policy: PPO's bounded correction added to an autopilot's action
(``run.policy = "residual:lqr"`` / ``"residual:pid"``) or to the previous action
(``"residual:hold"``, a rate-limited PPO), in training and at evaluation."""

import numpy as np
import pytest

pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")

import gymnasium as gym  # noqa: E402

from zagi import _core  # noqa: E402
from zagi.policies import (  # noqa: E402
    HoldPolicy,
    LqrPolicy,
    PidPolicy,
    PpoPolicy,
    ResidualPolicy,
    load_learned,
    reference_of,
    reference_policy,
    residual_action,
)
from zagi.rollout import run_episodes  # noqa: E402
from zagi.train import DEFAULT_CONFIG, _make_model, learned_policy, load_config, training_vec_env  # noqa: E402

from conftest import TINY  # noqa: E402

SHORT = {"start_distance": 150.0}
SEEDS = [0, 1, 2, 3]


def _config(policy, *extra):
    return load_config(DEFAULT_CONFIG, [*TINY, f'run.policy="{policy}"', *extra])


def _actions(policy, kwargs):
    """Every action of a few seeded episodes, in order, and the episodes."""
    sent = []
    episodes = run_episodes(policy, SEEDS, kwargs, on_step=lambda a, o, live: sent.append(a[live].copy()))
    return np.concatenate(sent), episodes


@pytest.mark.parametrize("kind, autopilot", [("residual:lqr", LqrPolicy), ("residual:pid", PidPolicy)])
def test_an_untrained_residual_policy_flies_its_autopilot_exactly(tmp_path, kind, autopilot):
    config = _config(kind)
    venv = training_vec_env(config)
    model = _make_model(config, venv, tmp_path)
    policy = learned_policy(config, model)
    assert isinstance(policy, ResidualPolicy) and policy.scale == config.residual_scale
    kwargs = {**config.env, **SHORT}
    ours, ours_episodes = _actions(policy, kwargs)
    theirs, their_episodes = _actions(autopilot(**kwargs), kwargs)
    np.testing.assert_array_equal(ours, theirs)
    assert list(ours_episodes.end["outcome"]) == list(their_episodes.end["outcome"])
    np.testing.assert_array_equal(ours_episodes.returns, their_episodes.returns)


def test_the_residual_training_env_steps_with_the_autopilot_plus_the_correction():
    """Zero corrections fly the autopilot; a correction c moves the action by scale x c."""
    config = _config("residual:lqr", "vec.turbulence_mix=[]")
    venv = training_vec_env(config)
    venv.seed(7)
    obs = venv.reset()
    autopilot = LqrPolicy(**config.env)
    starts = np.ones(venv.num_envs, dtype=bool)
    correction = np.zeros((venv.num_envs, 3), dtype=np.float32)
    correction[1] = [0.5, -1.0, 2.0]  # clipped to 1
    for _ in range(5):
        reference, _ = autopilot.predict(obs, episode_start=starts)
        starts[:] = False
        expected = residual_action(reference, correction, config.residual_scale)
        obs, _, dones, _ = venv.step(correction)
        assert not dones.any()
        last = obs[:, -3:]  # the observation's previous action, the one the env applied
        np.testing.assert_allclose(last, expected, atol=1e-6)
    assert not np.allclose(expected[1], reference[1])


def test_residual_action_clips_the_correction_and_the_sum():
    reference = np.array([[0.9, 0.0, -0.5]], dtype=np.float32)
    out = residual_action(reference, np.array([[1.0, 3.0, -0.5]], dtype=np.float32), 0.3)
    np.testing.assert_allclose(out, [[1.0, 0.3, -0.65]], atol=1e-7)
    assert out.dtype == np.float32
    np.testing.assert_array_equal(residual_action(reference, np.zeros((1, 3), np.float32), 0.3), reference)


def test_bad_policy_kinds_and_scales_are_named():
    with pytest.raises(ValueError, match="run.policy"):
        _config("residual:mpc")
    with pytest.raises(ValueError, match="run.policy"):
        reference_of("lqr")
    with pytest.raises(ValueError, match="ppo.residual_scale"):
        _config("residual:lqr", "ppo.residual_scale=0.0")
    with pytest.raises(ValueError, match="ppo.residual_scale"):
        _config("residual:lqr", "ppo.residual_scale=1.5")
    assert reference_of("residual:pid") == "pid" and reference_of("ppo") is None


def test_a_trained_residual_model_loads_as_a_residual_policy(tiny_residual_model):
    policy = load_learned(tiny_residual_model, SHORT)
    assert isinstance(policy, ResidualPolicy) and policy.scale == 0.2
    # Its network is a correction, not a policy: loading it as one is refused.
    with pytest.raises(ValueError, match="load_learned"):
        PpoPolicy.load(tiny_residual_model)
    assert isinstance(policy.reference, LqrPolicy)
    episodes = run_episodes(policy, [0, 1], SHORT)
    assert len(episodes.returns) == 2
    # Bare words with a colon are strings on the command line, as a shell user means them.
    assert load_config(DEFAULT_CONFIG, ["run.policy=residual:pid"]).policy == "residual:pid"


def test_an_untrained_rate_limited_policy_holds_the_trim_action(tmp_path):
    """With the zero-initialized correction, "residual:hold" flies the approach trim's action
    from the first step on, exactly, as the env's previous-action fields report it."""
    config = _config("residual:hold", "ppo.residual_scale=0.08")
    policy = learned_policy(config, _make_model(config, training_vec_env(config), tmp_path))
    assert isinstance(policy, ResidualPolicy) and isinstance(policy.reference, HoldPolicy)
    kwargs = {**config.env, **SHORT}
    trim = np.asarray(_core.LandingTask(_core.LandingTaskConfig()).trim_action, dtype=np.float32)
    sent, _ = _actions(policy, kwargs)
    np.testing.assert_array_equal(sent, np.broadcast_to(trim, sent.shape))


def test_the_rate_limited_policy_moves_each_action_at_most_its_scale_per_step():
    """Full corrections every step: every action differs from the one before by at most
    scale (and by exactly scale while inside the box), so its elevon rate is bounded."""
    scale = 0.08
    env = gym.make("ZagiLanding-v0", **SHORT)
    hold = HoldPolicy(env)
    obs, _ = env.reset(seed=3)
    rng = np.random.default_rng(0)
    previous, start = hold.trim_action, True
    for _ in range(200):
        reference, _ = hold.predict(obs, episode_start=[start])
        start = False
        np.testing.assert_array_equal(reference, previous)
        full = np.sign(rng.normal(size=3)).astype(np.float32)
        action = residual_action(reference, full, scale)
        step = np.abs(action - previous)
        assert (step <= scale + 1e-6).all()
        inside = np.abs(previous + full * scale) <= 1.0
        np.testing.assert_allclose(step[inside], scale, atol=1e-6)
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            break
        previous = action
    # 0.08 of the normalized range per 20 ms step: 4 deg of virtual elevon, 200 deg/s.
    surface = 2.0 * np.degrees(_core.Airframe().to_dict()["elevon_limit"])
    assert scale * surface * env.unwrapped.task_config.to_dict()["control_rate"] == pytest.approx(200.0)


def test_the_hold_reference_checks_its_input():
    hold = HoldPolicy(**SHORT)
    obs = np.zeros((2, len(_core.OBSERVATION_FIELDS)), dtype=np.float32)
    obs[:, -3:] = [[0.1, 0.2, 0.3], [-0.4, 0.5, -0.6]]
    actions, _ = hold.predict(obs, episode_start=[False, True])
    np.testing.assert_array_equal(actions[0], obs[0, -3:])
    np.testing.assert_array_equal(actions[1], hold.trim_action)
    with pytest.raises(ValueError, match="episode_start"):
        hold.predict(obs, episode_start=[True])
    obs[0, 3] = np.nan
    with pytest.raises(ValueError, match="height_error"):
        hold.predict(obs)
    with pytest.raises(ValueError, match="unknown reference"):
        reference_policy("mpc")
