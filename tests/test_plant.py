"""The plant keywords of ZagiLanding-v0 (docs/plant.md): presets, overrides, bad values,
determinism with everything on, and the autopilots' calm-air landings on the realistic plant."""

import math
import pickle

import gymnasium as gym
import numpy as np
import pytest

import zagi
from zagi import _core
from zagi.env import ZagiLandingEnv, make_task_config
from zagi.rollout import run_episodes
from zagi.policies import make_policy
from zagi.vector import ZagiLandingVectorEnv

from conftest import noisy_trim_action, noisy_trim_episode

EVERYTHING = dict(plant="realistic", sensors="typical", action_delay=2, turbulence="light")


def test_the_realistic_plant_is_the_default_and_each_item_overrides_its_preset():
    assert zagi.env.DEFAULTS["plant"] == "realistic"
    real = make_task_config().to_dict()
    assert real["actuators"] == {"natural_frequency": 100.0, "damping": 1.71,
                                 "rate_limit": pytest.approx(math.radians(200.0)), "throttle_time_constant": 0.2}
    assert (real["rotational_gusts"], real["deflection_drag"], real["sensors"], real["action_delay"]) == (
        True, "absolute", "ideal", 0)
    assert real["sideslip_limit"] == pytest.approx(math.radians(25.0))
    # The deflection drag is the airframe's too: one keyword decides it.
    assert real["airframe"].to_dict()["deflection_drag"] == "absolute"
    ideal = make_task_config(plant="ideal").to_dict()
    assert {k: ideal[k] for k in _core.PLANT_PRESETS["ideal"]} == _core.PLANT_PRESETS["ideal"]
    mixed = make_task_config(plant="ideal", actuators={"rate_limit": 2.0}, sensors="typical", action_delay=3).to_dict()
    assert mixed["actuators"]["rate_limit"] == 2.0 and mixed["actuators"]["damping"] == 1.71
    assert (mixed["rotational_gusts"], mixed["deflection_drag"], mixed["sensors"], mixed["action_delay"]) == (
        False, "linear", "typical", 3)
    assert mixed["sideslip_limit"] is False
    assert make_task_config(plant="ideal", sideslip_limit=True).to_dict()["sideslip_limit"] == real["sideslip_limit"]
    assert make_task_config(sideslip_limit=False).to_dict()["sideslip_limit"] is False
    assert make_task_config(sideslip_limit=np.float32(0.3)).to_dict()["sideslip_limit"] == pytest.approx(0.3)
    # The settings round-trip (pickling rebuilds the config from them).
    config = make_task_config(**{k: v for k, v in EVERYTHING.items()})
    assert pickle.loads(pickle.dumps(config)) == config
    assert _core.LandingTaskConfig(**config.to_dict()) == config


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"plant": "real"}, "plant"),
        ({"plant": None}, "plant"),
        ({"actuators": "yes"}, "actuators"),
        ({"actuators": {"rate_limit": -1.0}}, "actuators.rate_limit"),
        ({"actuators": {"damping": "high"}}, "actuators.damping"),
        ({"actuators": {"speed": 1.0}}, "actuators.speed"),
        ({"actuators": {"natural_frequency": math.nan}}, "actuators.natural_frequency"),
        ({"rotational_gusts": "yes"}, "rotational_gusts"),
        ({"deflection_drag": "cubic"}, "deflection_drag"),
        ({"deflection_drag": 1}, "deflection_drag"),
        ({"sensors": "noisy"}, "sensors"),
        ({"action_delay": -1}, "action_delay"),
        ({"action_delay": 1.5}, "action_delay"),
        ({"action_delay": 1000}, "action_delay"),
        ({"sideslip_limit": 0.0}, "sideslip_limit"),
        ({"sideslip_limit": 2.0}, "sideslip_limit"),
        ({"sideslip_limit": math.nan}, "sideslip_limit"),
        ({"sideslip_limit": "25 deg"}, "sideslip_limit"),
        ({"action_penalty": -0.1}, "action_penalty"),
        ({"action_penalty": math.inf}, "action_penalty"),
        ({"action_penalty": "high"}, "action_penalty"),
        ({"reward_weights": {"cross_track": -1.0}}, "reward_weights.cross_track"),
        ({"reward_weights": {"crash": 10.0}}, "reward_weights.crash"),
        ({"reward_weights": {"success": math.nan}}, "reward_weights.success"),
        ({"reward_weights": {"sink": "hard"}}, "reward_weights.sink"),
        ({"reward_weights": {"centreline": 4.0}}, "reward_weights.centreline"),
        ({"reward_weights": {"action_change": 0.1}}, "reward_weights.action_change"),
        ({"reward_weights": 4.0}, "reward_weights"),
    ],
)
def test_bad_plant_keywords_name_themselves(kwargs, field):
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        gym.make("ZagiLanding-v0", **kwargs)


@pytest.mark.parametrize("sensors", ["ideal", "typical"])
def test_the_sideslip_limit_ends_the_episode_where_the_unlimited_flight_first_passes_it(sensors):
    """The same seeded flight with and without the limit: identical up to the first step
    with the true |beta| past it (behind typical sensors too: the limit judges the truth,
    not the estimate), where the limited one ends as a crash, reason "sideslip". A held
    aileron slews the rudderless wing sideways in light turbulence."""
    limit = math.radians(10.0)
    unlimited = gym.make("ZagiLanding-v0", turbulence="light", sensors=sensors, sideslip_limit=False).unwrapped
    limited = gym.make("ZagiLanding-v0", turbulence="light", sensors=sensors, sideslip_limit=limit).unwrapped
    unlimited.reset(seed=3)
    limited.reset(seed=3)
    action = np.array([*unlimited.trim_action[:1], 0.15, unlimited.trim_action[2]], dtype=np.float32)
    for step in range(600):
        free = unlimited.step(action)
        held = limited.step(action)
        beta = unlimited.flight()["beta"]
        if abs(beta) > limit:
            assert held[2] and held[4]["outcome"] == "crash" and held[4]["reason"] == "sideslip"
            assert abs(held[4]["lateral"]) < 100.0 and not free[2]
            break
        assert not held[2] and np.array_equal(free[0], held[0])
        assert not free[2], f"the unlimited flight ended first ({free[4].get('reason')}) at step {step}"
    else:
        pytest.fail("the held aileron never passed 10 deg of sideslip")


def test_everything_on_is_deterministic_under_a_seed_single_and_vector():
    env = gym.make("ZagiLanding-v0", **EVERYTHING)
    a_obs, a_rew, _ = noisy_trim_episode(env, 3, steps=300)
    b_obs, b_rew, _ = noisy_trim_episode(env, 3, steps=300)
    assert a_obs.tobytes() == b_obs.tobytes() and a_rew.tobytes() == b_rew.tobytes()
    c_obs, _, _ = noisy_trim_episode(env, 4, steps=300)
    assert c_obs[1:20].tobytes() != a_obs[1:20].tobytes()
    # The native vector env flies the same episodes as the single envs.
    venv = ZagiLandingVectorEnv(2, **EVERYTHING)
    obs, _ = venv.reset(seed=[3, 4])
    np.testing.assert_array_equal(obs[0], a_obs[0])
    np.testing.assert_array_equal(obs[1], c_obs[0])
    trim = np.asarray(env.unwrapped.trim_action, dtype=np.float32)
    rngs = [np.random.default_rng(3), np.random.default_rng(4)]
    for k in range(1, 50):
        actions = np.stack([noisy_trim_action(trim, r) for r in rngs])
        obs, *_ = venv.step(actions)
        np.testing.assert_array_equal(obs[0], a_obs[k])
        np.testing.assert_array_equal(obs[1], c_obs[k])


def test_the_cross_track_weight_prices_the_centreline_potential_and_nothing_else():
    """Two envs apart only in ``reward_weights.cross_track`` (1 and 4) fly the same seeded
    episode, and each step's rewards differ by 3 x the change of min(|y|/10 m, 4); the
    other weights keep their defaults."""
    default = ZagiLandingEnv(turbulence="light")
    dear = ZagiLandingEnv(turbulence="light", reward_weights={"cross_track": 4.0})
    weights = dear.task_config.to_dict()["reward_weights"]
    assert weights == {**_core.TASK_DEFAULTS["reward_weights"], "cross_track": 4.0}
    term = lambda env: min(abs(env.flight()["y"]) / 10.0, 4.0)  # noqa: E731
    default.reset(seed=5)
    dear.reset(seed=5)
    # A held aileron: the flight leaves the centreline, so the term changes every step.
    action = np.array([default.trim_action[0], 0.05, default.trim_action[2]], dtype=np.float32)
    before = term(default)
    for _ in range(200):
        a = default.step(action)
        b = dear.step(action)
        assert np.array_equal(a[0], b[0]) and a[2] == b[2]
        after = term(default)
        assert b[1] - a[1] == pytest.approx(3.0 * (before - after), abs=1e-9)
        before = after
        if a[2]:
            break
    assert before > 0.1, "the flight never left the centreline"


def test_typical_sensors_feed_the_observation_and_the_truth_judges():
    env = ZagiLandingEnv(sensors="typical", turbulence="none", wind_speed=0.0)
    obs, _ = env.reset(seed=1)
    for _ in range(50):
        obs, *_ = env.step(np.asarray(env.trim_action, dtype=np.float32))
    seen, truth = zagi.decode_observation(obs), env.flight()
    assert seen["va"] != truth["va"] and abs(seen["va"] - truth["va"]) < 1.0
    assert abs(seen["h"] - truth["h"]) < 2.0 and abs(seen["x"] - truth["x"]) < 2.0


@pytest.mark.parametrize("policy", ["pid", "lqr"])
def test_the_autopilots_land_in_calm_air_on_the_realistic_plant(policy):
    # The plant issue's target: >= 98 % in calm air with a 0-6 m/s crosswind (100 seeds;
    # 300 of 300 and 299 of 300 measured, docs/plant.md).
    kwargs = dict(turbulence="none", wind_speed=(0.0, 6.0), wind_direction=math.pi / 2)
    episodes = run_episodes(make_policy(policy, kwargs), list(range(100)), kwargs)
    assert episodes.success_rate >= 0.98, dict(zip(*np.unique(episodes.end["reason"], return_counts=True)))
    # Slow, soft and on the centreline is possible: good landings (1.25 V_s aimed at); with
    # the path law's default weights 84-89 % of them were good.
    assert episodes.good_rate >= 0.95


@pytest.mark.parametrize("policy", ["pid", "lqr"])
def test_the_autopilots_land_in_calm_air_with_the_wind_from_anywhere(policy):
    # Head- and tailwinds too: with the course error itself in the path law and the flare
    # from the measured ground speed, 4-6 m/s headwinds failed (about 84 % of 200 such
    # approaches landed; 200 and 199 of 200 now, docs/plant.md).
    kwargs = dict(turbulence="none", wind_speed=(0.0, 6.0), wind_direction=(0.0, 2 * math.pi))
    episodes = run_episodes(make_policy(policy, kwargs), list(range(100)), kwargs)
    assert episodes.success_rate >= 0.98, dict(zip(*np.unique(episodes.end["reason"], return_counts=True)))
    assert episodes.good_rate >= 0.9
