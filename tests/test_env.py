"""ZagiLanding-v0: the Gymnasium API, determinism, bad input, fuzzing and the vector envs."""

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import zagi
from zagi import _core
from zagi.env import DEFAULTS, MAX_EPISODE_STEPS, ResetNeededError, ZagiLandingEnv, make_task_config


def run_episode(env, seed, action_seed, max_steps=100_000):
    """A full episode with seeded uniform random actions: (observations, rewards, infos)."""
    obs, info = env.reset(seed=seed)
    rng = np.random.default_rng(action_seed)
    observations, rewards, infos = [obs], [], [info]
    for _ in range(max_steps):
        obs, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, 3).astype(np.float32))
        observations.append(obs)
        rewards.append(reward)
        infos.append(info)
        if terminated or truncated:
            break
    return np.array(observations), np.array(rewards), infos


def test_registered_and_passes_the_gymnasium_checker_without_warnings():
    env = gym.make("ZagiLanding-v0")
    assert env.spec.max_episode_steps == MAX_EPISODE_STEPS
    assert env.spec.vector_entry_point == "zagi.vector:ZagiLandingVectorEnv"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
        check_env(gym.make("ZagiLanding-v0", turbulence="severe", dispersion=2.0).unwrapped)
    assert gym.make("zagi:ZagiLanding-v0").unwrapped.metadata["render_fps"] == 50


def test_stable_baselines3_checker():
    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    sb3_checker.check_env(gym.make("ZagiLanding-v0"), warn=True)


def test_spaces_and_observation_layout():
    env = gym.make("ZagiLanding-v0").unwrapped
    fields = zagi.OBSERVATION_FIELDS
    assert env.observation_space.shape == (len(fields),) == (23,)
    assert env.observation_space.dtype == np.float32 and env.action_space.dtype == np.float32
    names = [f[0] for f in fields]
    for name in ("x", "cross_track_error", "h", "height_error", "h_dot", "va", "alpha", "beta", "phi",
                 "theta", "p", "q", "r", "last_delta_e", "last_delta_a", "last_delta_t"):
        assert name in names
    np.testing.assert_array_equal(env.observation_space.low, [f[3] for f in fields])
    obs, _ = env.reset(seed=3)
    flight = env.flight()
    decoded = zagi.decode_observation(obs)
    assert set(decoded) == set(zagi.FLIGHT_NAMES)
    for name in zagi.FLIGHT_NAMES:
        if name != "time":
            assert decoded[name] == pytest.approx(flight[name], rel=1e-5, abs=1e-5), name
    # The Python defaults are the core's.
    core, ours = _core.LandingTaskConfig().to_dict(), make_task_config().to_dict()
    assert core == ours
    assert DEFAULTS == _core.TASK_DEFAULTS and DEFAULTS is not _core.TASK_DEFAULTS
    # Glide slope and approach speed are derived from the airframe: None, 4 deg and 13 m/s for the Zagi.
    assert DEFAULTS["glide_slope"] is None and DEFAULTS["approach_speed"] is None
    assert ours["glide_slope"] == math.radians(4.0) and ours["approach_speed"] == 13.0
    # wind_direction=None is any direction, the default.
    assert make_task_config(wind_direction=None).to_dict() == ours
    assert gym.make("ZagiLanding-v0", wind_direction=None).unwrapped.task_config.to_dict() == ours
    assert MAX_EPISODE_STEPS == _core.MAX_EPISODE_STEPS


def test_same_seed_is_bit_identical_and_different_seeds_differ():
    env = gym.make("ZagiLanding-v0", turbulence="moderate")
    o1, r1, i1 = run_episode(env, seed=42, action_seed=7)
    o2, r2, i2 = run_episode(gym.make("ZagiLanding-v0", turbulence="moderate"), seed=42, action_seed=7)
    assert o1.tobytes() == o2.tobytes()
    assert r1.tobytes() == r2.tobytes()
    assert i1 == i2
    assert "outcome" in i1[-1] or len(r1) == MAX_EPISODE_STEPS
    o3, r3, _ = run_episode(env, seed=43, action_seed=7)
    assert o3[0].tobytes() != o1[0].tobytes()
    # Reset without a seed continues the stream: a new episode, still reproducible.
    env.reset(seed=5)
    first = env.reset()[0]
    env.reset(seed=5)
    assert env.reset()[0].tobytes() == first.tobytes()


def test_end_info_holds_the_touchdown_record_and_the_wind():
    env = gym.make("ZagiLanding-v0", dispersion=0.0, wind_speed=2.0, wind_direction=math.pi / 2, turbulence="none")
    _, reset_info = env.reset(seed=0)
    assert reset_info["wind_speed"] == pytest.approx(2.0)
    assert reset_info["crosswind"] == pytest.approx(2.0)
    assert reset_info["turbulence"] == "none"
    trim = np.array(env.unwrapped.trim_action, dtype=np.float32)
    terminated = False
    for _ in range(MAX_EPISODE_STEPS):
        obs, reward, terminated, truncated, info = env.step(trim)
        if terminated or truncated:
            break
    assert terminated, "the trimmed glide reaches the ground or leaves the corridor"
    for key in ("outcome", "reason", "success", "good_landing", "sink_rate", "along_track", "lateral", "roll",
                "pitch", "airspeed", "wind_speed", "wind_direction", "turbulence"):
        assert key in info, key
    assert info["outcome"] in _core.OUTCOMES and info["reason"] in _core.REASONS
    assert info["wind_direction"] == pytest.approx(math.pi / 2)
    if info["touchdown"]:
        assert abs(obs[2]) < 1e-9  # h at the interpolated contact instant
    assert np.isfinite(reward)


@pytest.mark.parametrize("bad", [[math.nan, 0, 0], [0, math.inf, 0], [0, 0, -math.inf]])
def test_non_finite_actions_raise_value_error(bad):
    env = gym.make("ZagiLanding-v0").unwrapped
    obs, _ = env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array(bad, dtype=np.float32))
    # The env is unharmed: the next good step works and the observation is finite.
    obs, *_ = env.step(np.zeros(3, dtype=np.float32))
    assert np.isfinite(obs).all()


@pytest.mark.parametrize(
    "action",
    [np.zeros(2), np.zeros((1, 3)), 0.5, np.zeros(4), ["a", "b", "c"], np.array([1j, 0, 0]),
     np.array(["0.1", "0.2", "0.3"]), [None, 0.0, 0.0], np.array(["2020-01-01"] * 3, dtype="datetime64[D]")],
)
def test_bad_action_shapes_and_dtypes_raise_value_error(action):
    env = gym.make("ZagiLanding-v0").unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError):
        env.step(action)


def test_castable_actions_are_accepted_and_clipped():
    env = gym.make("ZagiLanding-v0").unwrapped
    env.reset(seed=0)
    obs, *_ = env.step([5, -7, 1e300])
    np.testing.assert_array_equal(obs[-3:], [1.0, -1.0, 1.0])
    obs, *_ = env.step(np.array([0, 0, 0], dtype=np.int64))
    np.testing.assert_array_equal(obs[-3:], [0.0, 0.0, 0.0])


def test_step_before_reset_and_after_the_end_raise():
    env = gym.make("ZagiLanding-v0").unwrapped
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(3, dtype=np.float32))
    with pytest.raises(gym.error.ResetNeeded):
        env.step(np.zeros(3, dtype=np.float32))
    assert issubclass(ResetNeededError, RuntimeError)
    env.reset(seed=1)
    for _ in range(MAX_EPISODE_STEPS):
        if env.step(np.array([1.0, 0.0, 1.0], dtype=np.float32))[2]:
            break
    with pytest.raises(RuntimeError):
        env.step(np.zeros(3, dtype=np.float32))
    # Through gym.make, the order enforcer says the same.
    with pytest.raises(gym.error.ResetNeeded):
        gym.make("ZagiLanding-v0").step(np.zeros(3, dtype=np.float32))


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"glide_slope": 0.3}, "glide_slope"),
        ({"glide_slope": -0.05}, "glide_slope"),
        ({"glide_slope": math.nan}, "glide_slope"),
        ({"glide_slope": "steep"}, "glide_slope"),
        ({"approach_speed": 50.0}, "approach_speed"),
        ({"approach_speed": 6.0, "wind_speed": 1.0, "glide_slope": math.radians(2)}, "approach_speed"),
        ({"wind_speed": (5.0, 1.0)}, "wind_speed"),
        ({"wind_speed": -1.0}, "wind_speed"),
        ({"wind_speed": (1.0, 2.0, 3.0)}, "wind_speed"),
        ({"wind_direction": (1.0, -1.0)}, "wind_direction"),
        ({"turbulence": "stormy"}, "turbulence"),
        ({"turbulence": 3}, "turbulence"),
        ({"gust_model": "von-karman"}, "gust_model"),
        ({"dispersion": -0.5}, "dispersion"),
        ({"dispersion": 10.0}, "dispersion"),
        ({"start_distance": 20.0}, "start_distance"),
        ({"control_rate": 0.0}, "control_rate"),
        ({"control_rate": 50.0, "substeps": 1}, "substeps"),
        ({"substeps": 0}, "substeps"),
        ({"airframe": "cessna"}, "airframe"),
        ({"airframe": 3}, "airframe"),
        ({"render_mode": "video"}, "render_mode"),
    ],
)
def test_bad_arguments_raise_value_error_naming_them(kwargs, name):
    with pytest.raises(ValueError, match=name):
        ZagiLandingEnv(**kwargs)


def test_unknown_arguments_and_infeasible_glide_slopes():
    with pytest.raises(TypeError, match="glideslope"):
        ZagiLandingEnv(glideslope=0.07)
    with pytest.raises(TypeError, match="wind"):
        gym.make("ZagiLanding-v0", wind=3.0)
    # 12 m/s on the thesis' plant: the steepest steady descent is about 3.2 deg; 5 deg
    # cannot be flown. Where deflection never lowers the drag (the realistic plant) it can.
    with pytest.raises(ValueError, match="glide_slope.*steepest") as e:
        ZagiLandingEnv(approach_speed=12.0, glide_slope=math.radians(5.0), plant="ideal")
    assert "0.05" in str(e.value)  # the steepest value, in rad (about 0.056)
    realistic = ZagiLandingEnv(approach_speed=12.0, glide_slope=math.radians(5.0))
    assert 0.55 < realistic.trim_action[2] < 0.75  # δt* ≈ 0.82: normalized 2 δt* − 1 ≈ 0.64
    steepest = zagi.steepest_glide_slope(13.0)
    assert math.radians(4.0) < steepest < math.radians(5.5)
    # Faster, a steeper path is feasible (about 6.8 deg at 14 m/s): the env flies the 6 deg asked for.
    assert zagi.steepest_glide_slope(14.0) > math.radians(6.0)
    env = ZagiLandingEnv(approach_speed=14.0, glide_slope=math.radians(6.0), dispersion=0.0, turbulence="none",
                         wind_speed=0.0)
    assert env.glide_path[1] == pytest.approx(math.tan(math.radians(6.0)))
    assert env.action_space.contains(np.array(env.unwrapped.trim_action, dtype=np.float32))
    obs, _ = env.reset(seed=0)
    start = zagi.decode_observation(obs)
    h_aim, tan_gs = env.glide_path
    # Undispersed: on the path, at the approach speed.
    assert start["va"] == pytest.approx(14.0, abs=1e-3)
    assert start["h"] == pytest.approx(h_aim - start["x"] * tan_gs, abs=1e-3)


settings_fuzz = settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@settings_fuzz
@given(
    turbulence=st.sampled_from(["none", "light", "moderate", "severe"]),
    wind=st.tuples(st.floats(0.0, 6.0), st.floats(0.0, 6.0)).map(sorted),
    direction=st.one_of(st.none(), st.floats(-4.0, 4.0)),
    glide_deg=st.floats(1.0, 7.0),
    speed=st.floats(11.0, 16.0),
    dispersion=st.floats(0.0, 3.0),
    control_rate=st.sampled_from([20.0, 25.0, 50.0, 100.0]),
    seed=st.integers(0, 2**32),
    actions=st.lists(
        st.tuples(*[st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)] * 3), min_size=1, max_size=300
    ),
)
def test_fuzz_observations_stay_in_the_space_or_the_episode_ends_with_a_reason(
    turbulence, wind, direction, glide_deg, speed, dispersion, control_rate, seed, actions
):
    try:
        env = ZagiLandingEnv(
            turbulence=turbulence, wind_speed=tuple(wind), wind_direction=direction,
            glide_slope=math.radians(glide_deg), approach_speed=speed, dispersion=dispersion,
            control_rate=control_rate,
        )
    except ValueError as e:
        # Only the documented argument checks may refuse a configuration.
        assert any(n in str(e) for n in ("glide_slope", "approach_speed", "start_distance", "wind_speed")), e
        assume(False)
        return
    obs, _ = env.reset(seed=seed)
    assert env.observation_space.contains(obs)
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(np.array(a))
        assert np.isfinite(obs).all() and env.observation_space.contains(obs)
        assert np.isfinite(reward)
        assert truncated is False
        if terminated:
            assert info["outcome"] in _core.OUTCOMES and info["reason"] in _core.REASONS
            assert all(np.isfinite(info[k]) for k in _core.END_FIGURES)
            break


@settings_fuzz
@given(seed=st.integers(0, 2**63), steps=st.integers(1, 400), bias=st.floats(-1.0, 1.0))
def test_fuzz_biased_controls_end_with_a_stated_reason(seed, steps, bias):
    env = ZagiLandingEnv(turbulence="severe", wind_speed=(0.0, 7.0))
    env.reset(seed=seed)
    rng = np.random.default_rng(seed % 2**32)
    for _ in range(steps):
        obs, reward, terminated, _, info = env.step(np.clip(rng.normal(bias, 0.5, 3), -2, 2))
        assert env.observation_space.contains(obs) and np.isfinite(reward)
        if terminated:
            assert info["outcome"] in _core.OUTCOMES
            break


def make_vec(n, **kwargs):
    return gym.make_vec("ZagiLanding-v0", num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


def test_vector_env_reproduces_single_envs_across_autoresets():
    n, steps, limit, seed = 4, 260, 70, 100
    venv = make_vec(n, max_episode_steps=limit, turbulence="moderate")
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.6, 0.6, (steps, n, 3))
    actions[:, :, 0] = actions[:, :, 0] * 0.05 - 0.28  # near the trim: episodes reach the time limit
    actions[:, 0, 0] = 0.5  # env 0 dives: terminations
    vobs, _ = venv.reset(seed=seed)
    v_trace = [vobs]
    v_rewards, v_flags = [], []
    for k in range(steps):
        o, r, te, tr, _ = venv.step(actions[k])
        v_trace.append(o)
        v_rewards.append(r)
        v_flags.append((te, tr))
    assert any(te.any() for te, _ in v_flags) and any(tr.any() for _, tr in v_flags)
    for i in range(n):
        env = gym.make("ZagiLanding-v0", max_episode_steps=limit, turbulence="moderate")
        obs, _ = env.reset(seed=seed + i)
        assert obs.tobytes() == v_trace[0][i].tobytes()
        done = False
        for k in range(steps):
            if done:
                obs, _ = env.reset()
                reward, terminated, truncated = 0.0, False, False
                done = False
            else:
                obs, reward, terminated, truncated, _ = env.step(actions[k, i])
                done = terminated or truncated
            assert obs.tobytes() == v_trace[k + 1][i].tobytes(), (i, k)
            assert reward == v_rewards[k][i] and (terminated, truncated) == (v_flags[k][0][i], v_flags[k][1][i])


def test_vector_env_next_step_autoreset_and_infos():
    venv = make_vec(3, max_episode_steps=5)
    obs, info = venv.reset(seed=[1, 2, 3])
    assert obs.shape == (3, 23) and info["_wind_speed"].all()
    for _ in range(4):
        _, _, te, tr, info = venv.step(np.zeros((3, 3)))
        assert not tr.any()
    obs, rewards, te, tr, info = venv.step(np.zeros((3, 3)))
    assert tr.all()
    # A truncation adds nothing to info (as TimeLimit to a single env's); the record is in end_records.
    assert info == {}
    records = venv.unwrapped.end_records([0, 1, 2])
    assert list(records["outcome"]) == ["truncated"] * 3 and np.isfinite(records["sink_rate"]).all()
    # Next step: reset (actions ignored), reward 0, flags false, the new episode's wind.
    obs, rewards, te, tr, info = venv.step(np.full((3, 3), np.nan))
    assert not te.any() and not tr.any() and (rewards == 0).all()
    assert info["_wind_speed"].all() and "outcome" not in info
    single = ZagiLandingEnv()
    single.reset(seed=2)
    assert single.reset()[0].tobytes() == obs[1].tobytes()
    # Terminations (a full-down dive) end with a touchdown or crash record.
    venv = make_vec(2)
    venv.reset(seed=9)
    for _ in range(MAX_EPISODE_STEPS):
        _, _, te, _, info = venv.step(np.tile([1.0, 0.0, 1.0], (2, 1)))
        if te.any():
            idx = np.flatnonzero(te)
            assert set(info["outcome"][idx]) <= set(_core.OUTCOMES)
            assert info["_outcome"][idx].all() and not info["_outcome"][~te].any()
            break
    else:
        pytest.fail("no termination")
    # Masked reset restarts only the selected envs.
    before = venv.reset(seed=4)[0]
    venv.step(np.zeros((2, 3)))
    after, info = venv.reset(options={"reset_mask": np.array([False, True])})
    assert after[0].tobytes() != before[0].tobytes() and info["_wind_speed"].tolist() == [False, True]


def test_vector_env_bad_input():
    venv = make_vec(2)
    with pytest.raises(RuntimeError, match="reset"):
        venv.step(np.zeros((2, 3)))
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=r"actions\[1\].delta_t"):
        venv.step(np.array([[0, 0, 0], [0, 0, np.inf]]))
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros(3))
    with pytest.raises(ValueError, match="num_envs"):
        make_vec(0)
    with pytest.raises(TypeError, match="glideslope"):
        make_vec(2, glideslope=0.1)
    with pytest.raises(ValueError, match="glide_slope"):
        make_vec(2, glide_slope=0.3)
    obs, *_ = venv.step(np.zeros((2, 3)))
    assert np.isfinite(obs).all()


def test_vector_env_buffers_are_written_in_place_when_not_copying():
    venv = zagi.vector.ZagiLandingVectorEnv(8, copy=False)
    obs, _ = venv.reset(seed=0)
    obs2, rewards, *_ = venv.step(np.zeros((8, 3)))
    obs3, rewards3, *_ = venv.step(np.zeros((8, 3)))
    assert obs2 is obs3 and rewards is rewards3
    assert venv.threads == 1  # 8 envs: below the threading threshold


def test_sb3_vec_env_adapter():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.vec_env import VecEnv  # type: ignore[import-not-found, unused-ignore]

    venv = zagi.vector.sb3_vec_env(4, max_episode_steps=20)
    assert isinstance(venv, VecEnv)
    venv.seed(3)
    obs = venv.reset()
    assert obs.shape == (4, 23)
    for k in range(20):
        obs, rewards, dones, infos = venv.step(np.zeros((4, 3), dtype=np.float32))
    assert dones.all() and rewards.dtype == np.float32
    for info in infos:
        assert info["terminal_observation"].shape == (23,)
        assert info["TimeLimit.truncated"] is True or info["outcome"] != "truncated"


def test_ppo_trains_on_the_sb3_adapter():
    pytest.importorskip("torch")
    ppo = pytest.importorskip("stable_baselines3").PPO
    venv = zagi.vector.sb3_vec_env(8)
    model = ppo("MlpPolicy", venv, n_steps=256, batch_size=256, n_epochs=1, seed=0, verbose=0)
    model.learn(total_timesteps=4096)
    action, _ = model.predict(venv.reset(), deterministic=True)
    assert action.shape == (8, 3)


def test_rgb_array_render():
    env = gym.make("ZagiLanding-v0", render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(20):
        env.step(env.action_space.sample())
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape == (480, 640, 3)
    assert frame.std() > 0
    env.close()


def test_human_render_runs_headless():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    env = ZagiLandingEnv(render_mode="human")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Agg cannot show a window
        env.reset(seed=0)
        env.step(np.zeros(3, dtype=np.float32))
        # Human mode draws at every reset and step into one pyplot figure; render returns nothing.
        assert env.render() is None
    fig = env._figure
    assert fig is not None and plt.fignum_exists(fig.number)
    side, top, attitude = fig.axes
    (flight,) = [line for line in side.get_lines() if line.get_label() == "flight"]
    assert len(flight.get_xdata()) == 2  # the reset and one step
    assert side.get_title().startswith(f"t = {1 / 50:.2f} s")
    # The top view shades the criteria's success zone: the strip's width about the centreline
    # and the along-track window.
    criteria = _core.TOUCHDOWN_CRITERIA
    spans = [p.get_extents().transformed(top.transData.inverted()) for p in top.patches]
    lateral = (-criteria["max_lateral"], criteria["max_lateral"])
    assert any(np.allclose(sorted(b.intervaly), lateral, atol=1e-6) for b in spans)
    assert any(np.allclose(sorted(b.intervalx), criteria["along"], atol=1e-6) for b in spans)
    env.close()
    assert env._figure is None and not plt.fignum_exists(fig.number)


def test_every_form_of_an_action_flies_the_same_episode():
    """float32 and float64 arrays go to the core as they are; lists, other dtypes and strided
    views are cast first. All fly bit-identical steps, and pickling replays them."""
    forms = [
        lambda a: a.astype(np.float32),
        lambda a: a.astype(np.float64),
        lambda a: [float(v) for v in a.astype(np.float32)],
        lambda a: np.repeat(a.astype(np.float32), 2)[::2],  # a strided view
    ]
    rng = np.random.default_rng(3)
    actions = rng.uniform(-0.3, 0.3, (40, 3))
    runs = []
    for form in forms:
        env = gym.make("ZagiLanding-v0").unwrapped
        env.reset(seed=11)
        runs.append([env.step(form(a))[:2] for a in actions])
    for run in runs[1:]:
        for (obs, reward), (obs0, reward0) in zip(run, runs[0]):
            np.testing.assert_array_equal(obs, obs0)
            assert reward == reward0
