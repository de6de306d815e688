"""Pickling and deep-copying the envs: a restored env continues its episode bit for bit.

The envs keep no Rust state in the pickle: they keep each episode's seed and the actions
since its reset, and replay them (see ``ZagiLandingEnv.__setstate__`` and
``zagi.batch.NativeBatch``).
"""

import copy
import pickle

import gymnasium as gym
import numpy as np
import pytest

import zagi
from zagi.env import ResetNeededError, ZagiLandingEnv
from zagi.vector import ZagiLandingVectorEnv
from conftest import same_info

COPIES = {
    "pickle": lambda env: pickle.loads(pickle.dumps(env)),
    "deepcopy": copy.deepcopy,
}


def near_trim_actions(env, steps, seed):
    """Actions about the trim with a little noise: episodes last hundreds of steps."""
    trim = np.array(ZagiLandingEnv().trim_action, dtype=np.float32)
    rng = np.random.default_rng(seed)
    return (trim + rng.normal(0.0, 0.03, (steps, 3))).astype(np.float32)




def single_trace(env, actions):
    """Steps ``actions`` (resetting, unseeded, after an end): every step's results."""
    out = []
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        out.append((obs.tobytes(), reward, terminated, truncated, info))
        if terminated or truncated:
            obs, info = env.reset()
            out.append((obs.tobytes(), info))
    return out


@pytest.mark.parametrize("how", COPIES)
def test_a_restored_single_env_continues_bit_for_bit(how):
    env = gym.make("ZagiLanding-v0", turbulence="light")
    env.reset(seed=11)
    prefix, rest = np.split(near_trim_actions(env, 150, seed=1), [50])
    for a in prefix:
        assert not env.step(a)[2]
    twin = COPIES[how](env)
    assert type(twin.unwrapped) is ZagiLandingEnv and twin.unwrapped is not env.unwrapped
    # The original first, then the copy: had they shared any state, the copy would differ.
    expected = single_trace(env, rest)
    got = single_trace(twin, rest)
    assert len(got) == len(expected)
    for (e, g) in zip(expected, got):
        assert e[:-1] == g[:-1]
        same_info(e[-1], g[-1])
    # The TimeLimit counters were copied too.
    assert twin._elapsed_steps == env._elapsed_steps


def test_a_restored_env_that_ended_needs_a_reset_and_continues_the_seed_stream():
    env = ZagiLandingEnv()
    env.reset(seed=2)
    for _ in range(1000):
        if env.step(np.array([1.0, 0.0, 1.0], dtype=np.float32))[2]:
            break
    twin = pickle.loads(pickle.dumps(env))
    with pytest.raises(ResetNeededError):
        twin.step(np.zeros(3, dtype=np.float32))
    # The np_random generator came along: the next unseeded episodes are the same.
    assert twin.reset()[0].tobytes() == env.reset()[0].tobytes()
    assert twin.np_random_seed == env.np_random_seed == 2


@pytest.mark.parametrize("how", COPIES)
def test_an_env_copied_before_any_reset_works(how):
    env = gym.make("ZagiLanding-v0", turbulence="moderate", wind_speed=2.0)
    twin = COPIES[how](env)
    assert twin.unwrapped.task_config.to_dict() == env.unwrapped.task_config.to_dict()
    o1, i1 = env.reset(seed=4)
    o2, i2 = twin.reset(seed=4)
    assert o1.tobytes() == o2.tobytes() and i1 == i2
    vec = ZagiLandingVectorEnv(3)
    vec_twin = COPIES[how](vec)
    assert vec_twin.reset(seed=1)[0].tobytes() == vec.reset(seed=1)[0].tobytes()
    with pytest.raises(ResetNeededError):
        COPIES[how](ZagiLandingVectorEnv(2)).step(np.zeros((2, 3)))


def vector_trace(venv, actions):
    out = []
    for a in actions:
        obs, rewards, terminated, truncated, info = venv.step(a)
        out.append((obs.tobytes(), rewards.tobytes(), terminated.tobytes(), truncated.tobytes(), info))
    return out


@pytest.mark.parametrize("how", COPIES)
@pytest.mark.parametrize("limit", [zagi.MAX_EPISODE_STEPS, 35])
def test_a_restored_vector_env_continues_bit_for_bit(how, limit):
    # With limit 35 and env 0 diving, episodes end and restart at different steps: each
    # env's episode is replayed from its own start.
    venv = gym.make_vec("ZagiLanding-v0", num_envs=3, vectorization_mode="vector_entry_point",
                        turbulence="light", max_episode_steps=limit)
    venv.reset(seed=20)
    actions = np.stack([near_trim_actions(venv.unwrapped, 150, seed=i) for i in range(3)], axis=1)
    if limit < 100:
        actions[:, 0, 0] = 0.7
    ended = np.zeros(3, dtype=np.bool_)
    for a in actions[:50]:
        # An env being reset ignores its action: NaN there must not trouble the replay.
        a[ended] = np.nan
        _, _, terminated, truncated, _ = venv.step(a)
        ended = terminated | truncated
    if limit < 100:
        assert np.isnan(actions[:50, 0]).any() and np.isnan(actions[:50, 1]).any()
        assert len(set(venv.unwrapped._batch.starts.tolist())) > 1
    rest = actions[50:]
    twin = COPIES[how](venv)
    expected = vector_trace(venv, rest)
    got = vector_trace(twin, rest)
    for e, g in zip(expected, got):
        assert e[:-1] == g[:-1]
        same_info(e[-1], g[-1])
    # Seeded and unseeded resets after the copy agree too.
    assert twin.reset()[0].tobytes() == venv.reset()[0].tobytes()


def test_a_restored_vector_env_keeps_the_last_step_and_the_history_stays_short():
    venv = ZagiLandingVectorEnv(2, max_episode_steps=10)
    venv.reset(seed=0)
    for _ in range(10):
        venv.step(np.zeros((2, 3)))
    twin = copy.deepcopy(venv)
    for name in ("outcome", "sink_rate", "lateral"):
        assert venv.end_records([0, 1])[name].tolist() == twin.end_records([0, 1])[name].tolist()
    for _ in range(25):
        venv.step(np.zeros((2, 3)))
    # Only the actions of the episodes in progress are kept (here since the last autoreset).
    assert len(venv._batch.history) <= 10


@pytest.mark.parametrize("how", COPIES)
def test_a_restored_sb3_adapter_continues_bit_for_bit(how):
    pytest.importorskip("stable_baselines3")
    venv = zagi.vector.sb3_vec_env(3, max_episode_steps=40, turbulence="light")
    venv.seed(5)
    venv.reset()
    actions = np.zeros((120, 3, 3), dtype=np.float32)
    actions[:, 0, 0] = 0.7
    for a in actions[:50]:
        venv.step(a)
    twin = COPIES[how](venv)
    assert type(twin).__name__ == "ZagiSB3VecEnv"
    for a in actions[50:]:
        o1, r1, d1, i1 = venv.step(a)
        o2, r2, d2, i2 = twin.step(a)
        assert o1.tobytes() == o2.tobytes() and r1.tobytes() == r2.tobytes() and (d1 == d2).all()
        for x, y in zip(i1, i2):
            same_info(x, y)


def test_the_sb3_adapter_pickles_by_its_module_and_the_old_names_still_resolve():
    # The adapter is a plain class of zagi.sb3; pickles made when it (and the batch) lived
    # in zagi.vector name zagi.vector.ZagiSB3VecEnv and zagi.vector._NativeBatch, which
    # unpickling looks up there.
    pytest.importorskip("stable_baselines3")
    import zagi.batch
    import zagi.sb3

    venv = zagi.vector.sb3_vec_env(2, max_episode_steps=10)
    assert type(venv) is zagi.sb3.ZagiSB3VecEnv and type(venv).__module__ == "zagi.sb3"
    assert type(pickle.loads(pickle.dumps(venv))) is zagi.sb3.ZagiSB3VecEnv
    assert zagi.vector.ZagiSB3VecEnv is zagi.sb3.ZagiSB3VecEnv
    assert zagi.vector._NativeBatch is zagi.batch.NativeBatch


def test_the_rendered_frame_survives_a_copy():
    env = ZagiLandingEnv(render_mode="rgb_array")
    env.reset(seed=3)
    for _ in range(30):
        env.step(np.array(env.trim_action, dtype=np.float32))
    frame = env.render()
    twin = pickle.loads(pickle.dumps(env))
    assert twin.render_mode == "rgb_array"
    np.testing.assert_array_equal(twin.render(), frame)


def test_core_settings_pickle_and_deepcopy():
    config = zagi.env.make_task_config(turbulence="severe", wind_speed=(1.0, 2.0))
    airframe = zagi.Airframe(mass=1.4)
    wind = zagi.Wind((1.0, -2.0, 0.0), turbulence="light", model="beard")
    for how in COPIES.values():
        assert how(config).to_dict() == config.to_dict()
        assert how(airframe) == airframe
        w = how(wind)
        assert (w.steady_ned, w.turbulence, w.model) == (wind.steady_ned, wind.turbulence, wind.model)
    # An env with its own airframe copies too.
    env = ZagiLandingEnv(airframe=airframe, dispersion=0.0)
    env.reset(seed=1)
    env.step(np.zeros(3, dtype=np.float32))
    twin = copy.deepcopy(env)
    assert twin.step(np.zeros(3, dtype=np.float32))[0].tobytes() == env.step(np.zeros(3, dtype=np.float32))[0].tobytes()
