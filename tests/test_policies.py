"""The PID and LQR reference policies on ZagiLanding-v0, through SB3's predict protocol."""

import gymnasium as gym
import numpy as np
import pytest

import zagi  # noqa: F401  (registers the env)
from zagi.policies import LqrPolicy, PidPolicy

POLICIES = [PidPolicy, LqrPolicy]


def success_rate(policy_cls, episodes, **env_kwargs):
    env = gym.make("ZagiLanding-v0", **env_kwargs)
    policy = policy_cls(env)
    successes = 0
    for seed in range(episodes):
        obs, _ = env.reset(seed=seed)
        start, done = True, False
        while not done:
            action, _ = policy.predict(obs, episode_start=np.array([start]))
            start = False
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        successes += bool(info.get("success"))
    return successes / episodes


@pytest.mark.parametrize("policy_cls", POLICIES)
def test_predict_protocol_single_and_batched(policy_cls):
    env = gym.make("ZagiLanding-v0")
    obs, _ = env.reset(seed=1)
    policy = policy_cls(env)
    action, state = policy.predict(obs, episode_start=np.array([True]))
    assert state is None
    assert action.shape == (3,) and action.dtype == np.float32
    assert env.action_space.contains(action)
    batch = np.stack([obs, obs, obs])
    actions, _ = policy.predict(batch, episode_start=np.array([True, True, True]))
    assert actions.shape == (3, 3)
    np.testing.assert_array_equal(actions[0], actions[2])
    with pytest.raises(ValueError, match="observation"):
        policy.predict(np.zeros((2, 2, 23), dtype=np.float32))
    with pytest.raises(ValueError, match="episode_start"):
        policy.predict(batch, episode_start=np.array([True]))


@pytest.mark.parametrize("policy_cls", POLICIES)
def test_episode_start_resets_the_controller(policy_cls):
    env = gym.make("ZagiLanding-v0")
    policy = policy_cls(env)
    first_obs, _ = env.reset(seed=3)
    first, _ = policy.predict(first_obs, episode_start=np.array([True]))
    obs = first_obs
    for _ in range(100):
        obs, *_ = env.step(policy.predict(obs)[0])
    again, _ = policy.predict(first_obs, episode_start=np.array([True]))
    np.testing.assert_array_equal(first, again)


@pytest.mark.parametrize("policy_cls", POLICIES)
@pytest.mark.parametrize(("plant", "least"), [("ideal", 0.9), ("realistic", 0.8)])
def test_policies_land_in_steady_wind_from_the_observation(policy_cls, plant, least):
    # Steady wind of random speed (0-4 m/s) and direction, the default start dispersion
    # (position, heading, airspeed, attitude), no turbulence. On the realistic plant the
    # slower touchdown speed leaves less time to take out the capture's cross-track error:
    # PID 28/30 and LQR 25/30 land on these seeds (off_strip), 30/30 and 29/30 on the ideal.
    assert success_rate(policy_cls, 30, turbulence="none", plant=plant) >= least


@pytest.mark.xfail(
    strict=True,
    reason="in light MIL-F-8785C turbulence the linear lateral laws cannot hold the centreline "
    "(test_lateral_gust_limits.py bounds their design family): 8 % (PID) and 6 % (LQR) of 50 land",
)
@pytest.mark.parametrize("policy_cls", POLICIES)
def test_policies_land_in_the_default_env(policy_cls):
    assert success_rate(policy_cls, 50) >= 0.9


@pytest.mark.parametrize("policy_cls", POLICIES)
def test_an_env_that_is_not_the_landing_task_is_refused(policy_cls):
    with pytest.raises(ValueError, match="ZagiLanding-v0"):
        policy_cls(gym.make("Pendulum-v1"))
    with pytest.raises(ValueError, match="either env or"):
        policy_cls(gym.make("ZagiLanding-v0"), turbulence="none")


def _observation(seed=1):
    obs, _ = gym.make("ZagiLanding-v0").reset(seed=seed)
    return obs


def _non_finite_cases():
    """(observation, field) pairs: NaN everywhere, +inf everywhere, one NaN field; single and batched."""
    obs = _observation()
    one = obs.copy()
    one[5] = np.nan  # vy
    batch_one = np.stack([obs] * 4)
    batch_one[2, 5] = np.nan
    return [
        (np.full(23, np.nan, dtype=np.float32), "x"),
        (np.full(23, np.inf, dtype=np.float32), "x"),
        (one, "vy"),
        (np.full((4, 23), np.nan, dtype=np.float32), "x"),
        (np.full((4, 23), np.inf, dtype=np.float32), "x"),
        (batch_one, "vy"),
    ]


@pytest.mark.parametrize("policy_cls", POLICIES)
@pytest.mark.parametrize("case", range(6))
def test_non_finite_observations_raise_value_error_naming_the_field(policy_cls, case):
    observation, field = _non_finite_cases()[case]
    policy = policy_cls()
    starts = np.ones(len(np.atleast_2d(observation)), dtype=bool)
    with pytest.raises(ValueError, match=rf"observation\.{field}\b"):
        policy.predict(observation, episode_start=starts)
    # The policy is unharmed: a good observation still gives a finite action.
    action, _ = policy.predict(np.atleast_2d(_observation())[0], episode_start=np.array([True]))
    assert np.isfinite(action).all()


@pytest.mark.parametrize("policy_cls", POLICIES)
def test_a_bad_batch_leaves_every_controller_as_it_was(policy_cls):
    obs = _observation()
    batch = np.stack([obs] * 4)
    bad = batch.copy()
    bad[3, 0] = np.nan
    policy, twin = policy_cls(), policy_cls()
    policy.predict(batch, episode_start=np.ones(4, dtype=bool))
    twin.predict(batch, episode_start=np.ones(4, dtype=bool))
    with pytest.raises(ValueError, match=r"observation\.x \(row 3"):
        policy.predict(bad)
    # Had rows 0-2 stepped their controllers before row 3 was refused, the two would differ.
    np.testing.assert_array_equal(policy.predict(batch)[0], twin.predict(batch)[0])


@pytest.mark.parametrize("policy_cls", POLICIES)
def test_wrong_observation_shapes_raise_value_error(policy_cls):
    policy = policy_cls()
    for shape in [(22,), (4, 22), (24,), (), (2, 2, 23)]:
        with pytest.raises(ValueError, match=r"observation must have shape \(23,\) or \(n, 23\)"):
            policy.predict(np.zeros(shape, dtype=np.float32))


@pytest.mark.parametrize("policy_cls", POLICIES)
def test_reference_policies_never_return_non_finite_actions(policy_cls):
    # Finite observations anywhere in float32's range (far outside the observation box).
    policy = policy_cls()
    rng = np.random.default_rng(0)
    for scale in (1.0, 10.0, 1e3, 1e10, 1e30):
        batch = (rng.standard_normal((8, 23)) * scale).astype(np.float32)
        actions, _ = policy.predict(batch, episode_start=np.ones(8, dtype=bool))
        assert np.isfinite(actions).all() and (np.abs(actions) <= 1).all()


@pytest.fixture(scope="module")
def shipped_ppo():
    pytest.importorskip("torch")
    pytest.importorskip("stable_baselines3")
    from zagi.policies import SHIPPED_MODEL, MODEL_FILE, load_learned

    if not (SHIPPED_MODEL / MODEL_FILE).is_file():
        pytest.skip("no shipped model")
    return load_learned(SHIPPED_MODEL)


def test_ppo_predict_checks_the_observation_shape(shipped_ppo):
    obs = _observation()
    assert shipped_ppo.predict(obs)[0].shape == (3,)
    assert shipped_ppo.predict(np.stack([obs, obs]))[0].shape == (2, 3)
    for shape in [(22,), (3, 22), (24,), (2, 2, 23)]:
        with pytest.raises(ValueError, match=r"observation must have shape \(23,\) or \(n, 23\)"):
            shipped_ppo.predict(np.zeros(shape, dtype=np.float32))
    with pytest.raises(ValueError, match=r"observation\.vy"):
        bad = obs.copy()
        bad[5] = np.inf
        shipped_ppo.predict(bad)
