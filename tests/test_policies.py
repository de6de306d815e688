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
def test_policies_land_in_steady_wind_from_the_observation(policy_cls):
    # Steady wind of random speed (0-4 m/s) and direction, the default start dispersion
    # (position, heading, airspeed, attitude), no turbulence.
    assert success_rate(policy_cls, 30, turbulence="none") >= 0.9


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
