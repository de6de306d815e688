"""Domain randomization (``randomize=``, docs/plant.md): off is the env as before, a seed
draws one plant and one episode (single and native vector env), the draws are uniform on
their stated ranges, zero widths fly the nominal episode, bad values name their field."""

import copy
import math
import re

import gymnasium as gym
import numpy as np
import pytest

import zagi
from zagi import _core
from zagi.env import ZagiLandingEnv, make_task_config
from zagi.vector import ZagiLandingVectorEnv

from conftest import noisy_trim_action, noisy_trim_episode

AIRFRAME = ("c_prop", "oswald", "c_l_0", "c_l_alpha", "c_l_q", "c_l_delta_e", "c_d_0", "c_d_q", "c_d_delta_e",
            "c_m_0", "c_m_alpha", "c_m_q", "c_m_delta_e", "c_y_0", "c_y_beta", "c_y_p", "c_y_r", "c_y_delta_a",
            "c_ell_0", "c_ell_beta", "c_ell_p", "c_ell_r", "c_ell_delta_a",
            "c_n_0", "c_n_beta", "c_n_p", "c_n_r", "c_n_delta_a")
MASS_INERTIA = ("mass", "jx", "jy", "jz", "jxz")
ACTUATORS = ("natural_frequency", "rate_limit", "throttle_time_constant")
ZERO = {"airframe": 0.0, "mass_inertia": 0.0, "actuators": 0.0, "sensors": 0.0}


def _same(a, b):
    return a[0].tobytes() == b[0].tobytes() and a[1].tobytes() == b[1].tobytes()


def test_the_defaults_are_exported_and_off_is_the_default():
    assert zagi.RANDOMIZATION_DEFAULTS == {"airframe": 0.1, "mass_inertia": 0.1, "actuators": 0.3, "sensors": 0.0, "action_delay": 0.0}
    assert zagi.env.DEFAULTS["randomize"] is None
    assert make_task_config().to_dict()["randomize"] is None
    assert make_task_config(randomize=False) == make_task_config() == make_task_config(randomize=None)
    assert make_task_config(randomize=True).to_dict()["randomize"] == zagi.RANDOMIZATION_DEFAULTS
    # A dict overrides the defaults it names; the settings round-trip.
    config = make_task_config(randomize={"sensors": 0.5, "actuators": np.float64(0.2)})
    assert config.to_dict()["randomize"] == {**zagi.RANDOMIZATION_DEFAULTS, "sensors": 0.5, "actuators": 0.2}
    assert _core.LandingTaskConfig(**config.to_dict()) == config
    assert make_task_config(randomize=np.bool_(True)) == make_task_config(randomize=True)


def test_off_is_bit_identical_to_no_keyword():
    env, off, none = (gym.make("ZagiLanding-v0", turbulence="moderate", **kw) for kw in ({}, {"randomize": False}, {"randomize": None}))
    for seed in (0, 1):
        a, b, c = noisy_trim_episode(env, seed), noisy_trim_episode(off, seed), noisy_trim_episode(none, seed)
        assert _same(a, b) and _same(a, c)
        assert "plant_variation" not in a[2] and a[2] == b[2] == c[2]


def test_zero_widths_fly_the_nominalnoisy_trim_episode():
    nominal = gym.make("ZagiLanding-v0", turbulence="moderate")
    zero = gym.make("ZagiLanding-v0", turbulence="moderate", randomize=ZERO)
    for seed in (2, 3):
        a, b = noisy_trim_episode(nominal, seed), noisy_trim_episode(zero, seed)
        assert _same(a, b)
        variation = b[2]["plant_variation"]
        assert set(variation) == {*AIRFRAME, *MASS_INERTIA, *ACTUATORS, "typical_sensors", "added_delay"}
        assert all(variation[k] == 1.0 for k in variation if k not in ("typical_sensors", "added_delay"))
        assert variation["typical_sensors"] is False and variation["added_delay"] == 0
        # Besides the draw, the reset info is the nominal one.
        assert {k: v for k, v in b[2].items() if k != "plant_variation"} == a[2]


def test_a_seed_draws_one_plant_and_one_episode_and_seeds_differ():
    env = gym.make("ZagiLanding-v0", randomize=True)
    a, b, c = noisy_trim_episode(env, 3), noisy_trim_episode(env, 3), noisy_trim_episode(env, 4)
    assert _same(a, b) and a[2] == b[2]
    assert a[2]["plant_variation"] != c[2]["plant_variation"]
    assert a[0][1:20].tobytes() != c[0][1:20].tobytes()
    # The wind and start are the seed's, as without randomization (the dispersion is about
    # the varied trim, so the observation differs but the position does not).
    nominal = noisy_trim_episode(gym.make("ZagiLanding-v0"), 3)
    assert {k: v for k, v in a[2].items() if k != "plant_variation"} == nominal[2]
    for name in ("x", "cross_track_error", "h"):
        i = zagi.env.OBSERVATION_NAMES.index(name)
        assert a[0][0, i] == nominal[0][0, i], name
    # A copy mid-episode continues bit-identically (it replays from the seed: the same plant).
    env.reset(seed=5)
    for _ in range(10):
        env.step(np.asarray(env.unwrapped.trim_action, dtype=np.float32))
    twin = copy.deepcopy(env)
    action = np.asarray(env.unwrapped.trim_action, dtype=np.float32)
    for _ in range(20):
        assert env.step(action)[0].tobytes() == twin.step(action)[0].tobytes()


def test_the_native_vector_env_flies_the_single_envs_plants():
    kwargs = dict(randomize={"sensors": 0.5}, turbulence="light")
    singles = [gym.make("ZagiLanding-v0", **kwargs) for _ in range(2)]
    episodes = [noisy_trim_episode(e, s, steps=30) for e, s in zip(singles, (3, 4))]
    venv = ZagiLandingVectorEnv(2, max_episode_steps=30, **kwargs)
    obs, info = venv.reset(seed=[3, 4])
    # The reset info nests the draws as SyncVectorEnv nests a single env's dict info.
    sync = gym.vector.SyncVectorEnv([lambda: gym.make("ZagiLanding-v0", **kwargs)] * 2)
    _, sync_info = sync.reset(seed=[3, 4])
    assert set(info["plant_variation"]) == set(sync_info["plant_variation"])
    for key, value in sync_info["plant_variation"].items():
        np.testing.assert_array_equal(info["plant_variation"][key], value, err_msg=key)
        assert info["plant_variation"][key].dtype == value.dtype, key
    np.testing.assert_array_equal(info["_plant_variation"], sync_info["_plant_variation"])
    for i, (observations, _, single_info) in enumerate(episodes):
        np.testing.assert_array_equal(obs[i], observations[0])
        for key, value in single_info["plant_variation"].items():
            assert info["plant_variation"][key][i] == value, key
    rngs = [np.random.default_rng(3), np.random.default_rng(4)]
    trim = np.asarray(singles[0].unwrapped.trim_action, dtype=np.float32)
    for k in range(1, 31):
        actions = np.stack([noisy_trim_action(trim, r) for r in rngs])
        obs, *_ = venv.step(actions)
        for i, (observations, _, _) in enumerate(episodes):
            if k < len(observations):
                np.testing.assert_array_equal(obs[i], observations[k])
    # Truncated at step 30, reset on the next: each env's second plant, the one a single
    # env's second reset draws, in the step's info.
    obs, _, _, _, info = venv.step(np.zeros((2, 3), dtype=np.float32))
    assert info["_plant_variation"].all()
    for i, single in enumerate(singles):
        first, again = single.reset()
        np.testing.assert_array_equal(obs[i], first)
        for key, value in again["plant_variation"].items():
            assert info["plant_variation"][key][i] == value, key


def test_the_sb3_adapter_has_the_draws_in_its_reset_infos():
    pytest.importorskip("stable_baselines3")
    from zagi.vector import sb3_vec_env

    venv = sb3_vec_env(2, randomize=True)
    venv.seed(3)
    venv.reset()
    _, info = gym.make("ZagiLanding-v0", randomize=True).reset(seed=3)
    assert venv.reset_infos[0]["plant_variation"] == info["plant_variation"]
    assert venv.reset_infos[1]["plant_variation"] != info["plant_variation"]


def test_the_draws_are_uniform_on_their_ranges_and_the_sensors_share_is_its_probability():
    """2000 resets: each multiplier's mean within 4 standard errors of 1, standard deviation
    w/sqrt(3) within 6 %, every draw in [1 - w, 1 + w] and the extremes within 2 % of w of
    the bounds; the typical sensors in a share within 4 standard errors of 0.3."""
    env = ZagiLandingEnv(randomize={"sensors": 0.3})
    env.reset(seed=0)
    n = 2000
    rows = [env.reset()[1]["plant_variation"] for _ in range(n)]
    widths = {**dict.fromkeys(AIRFRAME, 0.1), **dict.fromkeys(MASS_INERTIA, 0.1), **dict.fromkeys(ACTUATORS, 0.3)}
    for name, w in widths.items():
        x = np.array([r[name] for r in rows])
        assert len(np.unique(x)) == n, name
        assert abs(x.mean() - 1.0) < 4.0 * w / math.sqrt(3.0 * n), (name, x.mean())
        assert abs(x.std(ddof=1) / (w / math.sqrt(3.0)) - 1.0) < 0.06, (name, x.std())
        assert x.min() >= 1.0 - w and x.max() <= 1.0 + w, name
        assert x.min() < 1.0 - 0.98 * w and x.max() > 1.0 + 0.98 * w, (name, x.min(), x.max())
    share = np.mean([r["typical_sensors"] for r in rows])
    assert abs(share - 0.3) < 4.0 * math.sqrt(0.3 * 0.7 / n), share


def test_a_drawn_delay_is_reported_and_flies_as_the_configured_one():
    """randomize.action_delay = 2 adds 0, 1 or 2 control steps to the configured delay; the
    episode of a drawn d is the one of action_delay = d + 1 (the configured step kept)."""
    delays = {**ZERO, "action_delay": 2}
    env = gym.make("ZagiLanding-v0", turbulence="moderate", action_delay=1, randomize=delays)
    seen = set()
    for seed in range(8):
        a = noisy_trim_episode(env, seed)
        d = a[2]["plant_variation"]["added_delay"]
        seen.add(d)
        b = noisy_trim_episode(gym.make("ZagiLanding-v0", turbulence="moderate", action_delay=1 + d), seed)
        assert _same(a, b), (seed, d)
    assert seen == {0, 1, 2}


def test_without_actuators_theirs_are_not_varied_and_configured_typical_sensors_stay():
    _, info = gym.make("ZagiLanding-v0", plant="ideal", sensors="typical", randomize=True).reset(seed=1)
    variation = info["plant_variation"]
    assert all(variation[k] == 1.0 for k in ACTUATORS)
    assert variation["typical_sensors"] is True
    assert variation["c_l_alpha"] != 1.0


@pytest.mark.parametrize(
    ("value", "field"),
    [
        ("yes", "randomize"),
        (1, "randomize"),
        ([0.1], "randomize"),
        ({1: 0.1}, "randomize"),
        ({"wings": 0.1}, "randomize.wings"),
        ({"airframe": 0.6}, "randomize.airframe"),
        ({"airframe": -0.1}, "randomize.airframe"),
        ({"airframe": math.nan}, "randomize.airframe"),
        ({"airframe": "wide"}, "randomize.airframe"),
        ({"mass_inertia": 0.51}, "randomize.mass_inertia"),
        ({"mass_inertia": math.inf}, "randomize.mass_inertia"),
        ({"actuators": 0.61}, "randomize.actuators"),
        ({"actuators": None}, "randomize.actuators"),
        ({"sensors": 1.5}, "randomize.sensors"),
        ({"sensors": -0.01}, "randomize.sensors"),
        ({"action_delay": 1.5}, "randomize.action_delay"),
        ({"action_delay": 6}, "randomize.action_delay"),
    ],
)
def test_bad_values_name_their_field(value, field):
    with pytest.raises(ValueError, match="invalid " + re.escape(field) + ":"):
        gym.make("ZagiLanding-v0", randomize=value)


def test_draws_that_could_not_be_flown_are_refused_at_construction():
    # J_xz near sqrt(J_x J_z): valid, but not at the extremes of a +-30 % draw.
    marginal = zagi.Airframe(jxz=0.9 * math.sqrt(0.1147 * 0.1712))
    with pytest.raises(ValueError, match=r"randomize\.mass_inertia"):
        ZagiLandingEnv(airframe=marginal, randomize={"mass_inertia": 0.3})
    # A 700 rad/s servo drawn +60 % passes the actuators' 1000 rad/s bound.
    with pytest.raises(ValueError, match=r"randomize\.actuators"):
        ZagiLandingEnv(actuators={"natural_frequency": 700.0}, randomize={"actuators": 0.6})


def test_a_randomized_plant_flies_the_configured_ekf():
    """The EKF configured with a randomized plant is flown (its estimate, not the truth)
    unless the draw picks the typical sensors."""
    randomize = {"airframe": 0.0, "mass_inertia": 0.0, "actuators": 0.3, "action_delay": 2}

    def observations(**kwargs):
        env = ZagiLandingEnv(randomize=randomize, **kwargs)
        first, info = env.reset(seed=3)
        trim = np.asarray(env.trim_action, dtype=np.float32)
        return np.array([first] + [env.step(trim)[0] for _ in range(50)]), info

    ekf, info = observations(sensors="ekf")
    truth, _ = observations(sensors="ideal")
    assert not info["plant_variation"]["typical_sensors"]
    assert not np.array_equal(ekf, truth)
    # The estimate tracks the truth (the normalized observations within 1 of each other).
    assert np.abs(ekf - truth).max() < 1.0
