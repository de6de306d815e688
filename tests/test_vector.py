"""The native vector env and the SB3 adapter: attribute access, partial resets before the
first reset, and truncation and landing infos that agree with single envs and
``SyncVectorEnv``."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import SyncVectorEnv

import zagi
from zagi import _core
from zagi.env import ResetNeededError, ZagiLandingEnv, make_task_config
from zagi.vector import ZagiLandingVectorEnv
from conftest import same_info


def make_native(n, **kwargs):
    return gym.make_vec("ZagiLanding-v0", num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


def make_sync(n, max_episode_steps, **kwargs):
    return SyncVectorEnv([lambda: gym.make("ZagiLanding-v0", max_episode_steps=max_episode_steps, **kwargs)] * n)




# -- get_attr / set_attr / call ---------------------------------------------------------
def test_get_attr_gives_each_envs_attribute_as_a_single_env_has_it():
    venv = make_native(3, turbulence="none", max_episode_steps=500)
    sync = make_sync(3, 500, turbulence="none")
    single = ZagiLandingEnv(turbulence="none")
    configs = venv.get_attr("task_config")
    assert len(configs) == 3 and all(c.to_dict() == make_task_config(turbulence="none").to_dict() for c in configs)
    assert venv.get_attr("render_mode") == (None,) * 3
    for name in ("trim_action", "glide_path", "stall_speed"):
        assert venv.get_attr(name) == sync.get_attr(name) == (getattr(single, name),) * 3
    assert venv.get_attr("observation_space") == sync.get_attr("observation_space")
    assert venv.get_attr("action_space") == sync.get_attr("action_space")
    spec, sync_spec = venv.get_attr("spec")[0], sync.get_attr("spec")[0]
    assert (spec.id, spec.max_episode_steps, spec.kwargs) == (sync_spec.id, sync_spec.max_episode_steps, {"turbulence": "none"})
    assert venv.get_attr("metadata")[0]["render_fps"] == 50.0
    venv.reset(seed=7)
    sync.reset(seed=7)
    assert venv.get_attr("np_random_seed") == sync.get_attr("np_random_seed") == (7, 8, 9)
    assert venv.call("trim_action") == venv.get_attr("trim_action")
    with pytest.raises(AttributeError, match="no attribute 'wind'.*task_config"):
        venv.get_attr("wind")


def test_set_attr_sets_each_envs_generator_and_refuses_the_task_settings():
    venv = ZagiLandingVectorEnv(3)
    venv.reset(seed=0)
    # The same generator state in every env: the next (unseeded) episodes are the same.
    venv.set_attr("np_random", [np.random.default_rng(5) for _ in range(3)])
    obs, _ = venv.reset()
    assert obs[0].tobytes() == obs[1].tobytes() == obs[2].tobytes()
    single = ZagiLandingEnv()
    single.np_random = np.random.default_rng(5)
    assert single.reset()[0].tobytes() == obs[0].tobytes()
    assert venv.get_attr("np_random_seed") == (-1,) * 3  # as Env.np_random's setter
    with pytest.raises(ValueError, match="one value per env"):
        venv.set_attr("np_random", [np.random.default_rng(0)])
    with pytest.raises(AttributeError, match="only np_random"):
        venv.set_attr("turbulence", "severe")
    with pytest.raises(ValueError, match="Generator"):
        venv.set_attr("np_random", 3)


def test_sb3_adapter_attributes_methods_and_wrappers():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import VecMonitor

    venv = zagi.vector.sb3_vec_env(4, turbulence="none")
    assert venv.get_attr("render_mode") == [None] * 4
    assert venv.get_attr("task_config", indices=2)[0].to_dict() == make_task_config(turbulence="none").to_dict()
    assert venv.get_attr("trim_action", indices=[0, 3]) == [ZagiLandingEnv().trim_action] * 2
    assert venv.get_attr("metadata")[0]["render_fps"] == 50.0
    assert venv.has_attr("glide_path") and not venv.has_attr("wind")
    assert venv.env_is_wrapped(Monitor) == [False] * 4 and venv.env_is_wrapped(Monitor, indices=[1]) == [False]
    with pytest.raises(TypeError, match="not a method"):
        venv.env_method("trim_action")
    with pytest.raises(AttributeError):
        venv.env_method("reset_everything")
    with pytest.raises(AttributeError, match="only np_random"):
        venv.set_attr("turbulence", "severe")
    with pytest.raises(IndexError):
        venv.get_attr("render_mode", indices=[4])
    # One env's generator: seeding it alike with env 0 gives env 2 env 0's next episode.
    venv.reset()
    venv.set_attr("np_random", np.random.default_rng(1), indices=[0])
    venv.set_attr("np_random", np.random.default_rng(1), indices=2)
    obs = venv.reset()
    assert obs[0].tobytes() == obs[2].tobytes() != obs[1].tobytes()
    # VecMonitor, as training and SB3's evaluate_policy use it.
    from stable_baselines3.common.evaluation import evaluate_policy

    monitored = VecMonitor(zagi.vector.sb3_vec_env(2, turbulence="none", start_distance=150.0))
    mean, _ = evaluate_policy(zagi.policies.PidPolicy(turbulence="none", start_distance=150.0), monitored, n_eval_episodes=2)
    assert np.isfinite(mean)


# -- partial resets before the first reset --------------------------------------------------
def test_a_partial_first_reset_raises_reset_needed_and_changes_nothing():
    venv = make_native(3)
    with pytest.raises(ResetNeededError, match=r"never reset.*\[1, 2\]|\[1, 2\].*never reset"):
        venv.reset(options={"reset_mask": [True, False, False]})
    assert issubclass(ResetNeededError, gym.error.ResetNeeded) and issubclass(ResetNeededError, _core.ResetNeeded)
    with pytest.raises(ResetNeededError, match="reset"):
        venv.step(np.zeros((3, 3)))
    # A mask that resets every env is a full reset; afterwards partial resets are fine.
    obs, _ = venv.reset(seed=3, options={"reset_mask": [True, True, True]})
    assert obs.tobytes() == make_native(3).reset(seed=3)[0].tobytes()
    venv.step(np.zeros((3, 3)))
    _, info = venv.reset(options={"reset_mask": [False, True, False]})
    assert info["_wind_speed"].tolist() == [False, True, False]
    obs, *_ = venv.step(np.zeros((3, 3)))
    assert np.abs(obs).sum(axis=1).min() > 0  # no row of zeros


def test_stepping_before_reset_raises_reset_needed_everywhere():
    # The core's ResetNeeded becomes Gymnasium's, wherever the envs call the core.
    with pytest.raises(ResetNeededError):
        ZagiLandingEnv().step(np.zeros(3))
    with pytest.raises(ResetNeededError):
        ZagiLandingVectorEnv(2).step(np.zeros((2, 3)))
    pytest.importorskip("stable_baselines3")
    with pytest.raises(ResetNeededError):
        zagi.vector.sb3_vec_env(2).step(np.zeros((2, 3), dtype=np.float32))


# -- truncation ------------------------------------------------------------------------------
def test_truncation_infos_agree_with_sync_vector_env_and_single_envs():
    n, limit, steps = 3, 30, 75
    kwargs = {"turbulence": "light"}
    native, sync = make_native(n, max_episode_steps=limit, **kwargs), make_sync(n, limit, **kwargs)
    trim = np.array(ZagiLandingEnv().trim_action)
    actions = np.tile(trim, (steps, n, 1))
    actions[:, 0, 0] = 0.8  # env 0 dives: terminations beside the truncations
    o1, i1 = native.reset(seed=40)
    o2, i2 = sync.reset(seed=40)
    assert o1.tobytes() == o2.tobytes()
    same_info(i1, i2)
    terminations = truncations = 0
    for a in actions:
        o1, r1, te1, tr1, i1 = native.step(a)
        o2, r2, te2, tr2, i2 = sync.step(a)
        assert o1.tobytes() == o2.tobytes() and r1.tobytes() == r2.tobytes()
        assert (te1 == te2).all() and (tr1 == tr2).all()
        same_info(i1, i2)
        terminations += int(te1.sum())
        truncations += int((tr1 & ~te1).sum())
        if (tr1 & ~te1).any():
            assert "_outcome" not in i1 or not i1["_outcome"][tr1 & ~te1].any()
            # The records of the truncated envs, for evaluation.
            records = native.unwrapped.end_records(np.flatnonzero(tr1))
            assert set(records["outcome"]) == {"truncated"} and set(records["reason"]) == {"time_limit"}
            assert not records["success"].any() and np.isfinite(records["sink_rate"]).all()
    assert terminations and truncations
    # A single env, truncated by its TimeLimit, says nothing either.
    single = gym.make("ZagiLanding-v0", max_episode_steps=5, **kwargs)
    single.reset(seed=1)
    for _ in range(5):
        *_, truncated, info = single.step(trim.astype(np.float32))
    assert truncated and info == {}


def test_landing_infos_agree_with_sync_vector_env():
    """Touchdowns (success and good flags set, the record's figures) and crashes in the air
    and at touchdown, ending on different steps, and the next step's resets: the same info
    as SyncVectorEnv's, key by key, dtype and bytes."""
    from zagi.policies import PidPolicy

    n, kwargs = 4, {"turbulence": "none"}
    native, sync = make_native(n, **kwargs), make_sync(n, None, **kwargs)
    pid = PidPolicy(native)
    o1, i1 = native.reset(seed=7)
    o2, i2 = sync.reset(seed=7)
    same_info(i1, i2)
    seen = {"success": 0, "good_landing": 0, "crash in the air": 0, "crash at touchdown": 0}
    for _ in range(20_000):
        actions, _ = pid.predict(o1)
        actions[2] = [0.8, 0.0, 1.0]  # env 2 dives: crashes by pitch, in the air
        actions[3] = [-0.3, 0.0, 0.0]  # env 3 sinks onto the ground: crashes by sink rate
        o1, r1, te1, tr1, i1 = native.step(actions)
        o2, r2, te2, tr2, i2 = sync.step(actions)
        assert o1.tobytes() == o2.tobytes() and r1.tobytes() == r2.tobytes() and (te1 == te2).all()
        same_info(i1, i2)
        if te1.any():
            seen["success"] += int(i1["success"].sum())
            seen["good_landing"] += int(i1["good_landing"].sum())
            crash = te1 & (i1["outcome"] == "crash")
            seen["crash in the air"] += int((crash & ~i1["touchdown"]).sum())
            seen["crash at touchdown"] += int((crash & i1["touchdown"]).sum())
        if seen["success"] > seen["good_landing"] > 0 and seen["crash in the air"] and seen["crash at touchdown"]:
            break
    # Every flag takes both values somewhere, so each one is checked.
    assert seen["success"] > seen["good_landing"] > 0 and seen["crash in the air"] and seen["crash at touchdown"], seen


def test_end_records_refuse_envs_that_did_not_end():
    venv = ZagiLandingVectorEnv(2, max_episode_steps=3)
    venv.reset(seed=0)
    venv.step(np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"envs \[0, 1\] did not end"):
        venv.end_records([0, 1])
    for _ in range(2):
        venv.step(np.zeros((2, 3)))
    assert venv.end_records([1])["outcome"].tolist() == ["truncated"]
    with pytest.raises(IndexError):
        venv.end_records([2])
    # A reset env has not ended.
    venv.reset(options={"reset_mask": [True, False]})
    with pytest.raises(ValueError, match=r"envs \[0\]"):
        venv.end_records([0, 1])


def test_rollout_records_truncated_episodes():
    from zagi.policies import PidPolicy
    from zagi.rollout import run_episodes

    episodes = run_episodes(PidPolicy(turbulence="none"), [1, 2, 3], {"turbulence": "none"}, max_episode_steps=20)
    assert episodes.end["outcome"].tolist() == ["truncated"] * 3
    assert episodes.end["reason"].tolist() == ["time_limit"] * 3
    assert not episodes.end["success"].any() and (episodes.steps == 20).all()
    assert np.isfinite(episodes.end["along_track"]).all() and (episodes.end["turbulence"] == "none").all()
