"""Fixtures shared across test files: one tiny PPO training run per session."""

from pathlib import Path

import numpy as np

import pytest

# A few thousand steps of the shipped config as plain PPO (the network's action; the shipped
# model's rate limit is tested with its own kind), on short approaches (150 m) so episodes end soon.
TINY = [
    'run.policy="ppo"',
    "run.total_timesteps=2048",
    "vec.n_envs=4",
    "ppo.n_steps=256",
    "ppo.batch_size=256",
    "ppo.n_epochs=2",
    "eval.freq=1024",
    "eval.episodes=4",
    "checkpoint.freq=1024",
    "env.start_distance=150.0",
]


def train_cli(out: Path, logs: Path, extra: list[str] = ()) -> int:
    from zagi import cli
    from zagi.train import DEFAULT_CONFIG

    args = ["train", "--config", str(DEFAULT_CONFIG), "--out", str(out), "--logs", str(logs), "--no-progress", "--quiet"]
    for text in [*TINY, *extra]:
        args += ["--set", text]
    return cli.main(args)


@pytest.fixture(scope="session")
def tiny_model(tmp_path_factory):
    """One tiny training run through ``zagi train``, shared by every test of the session
    (test_train, test_evaluate): the model folder."""
    base = tmp_path_factory.getbasetemp() / "tiny_ppo"
    out = base / "model"
    pytest.importorskip("torch")
    pytest.importorskip("stable_baselines3")
    if not (out / "model.zip").is_file():
        import torch

        torch.set_num_threads(1)
        assert train_cli(out, base / "logs") == 0
    return out


@pytest.fixture(scope="session")
def tiny_residual_model(tmp_path_factory):
    """The tiny run as a residual policy on the LQR autopilot (``run.policy = "residual:lqr"``,
    ``ppo.residual_scale = 0.2``): the model folder."""
    base = tmp_path_factory.getbasetemp() / "tiny_residual"
    out = base / "model"
    pytest.importorskip("torch")
    pytest.importorskip("stable_baselines3")
    if not (out / "model.zip").is_file():
        assert train_cli(out, base / "logs", ["run.policy=residual:lqr", "ppo.residual_scale=0.2"]) == 0
    return out


def same_info(a, b):
    """Equal info dicts, values compared exactly (arrays by bytes and dtype)."""
    assert a.keys() == b.keys()
    for key in a:
        va, vb = np.asarray(a[key]), np.asarray(b[key])
        assert va.dtype == vb.dtype, key
        if va.dtype == object:
            assert va.tolist() == vb.tolist(), key
        else:
            assert va.tobytes() == vb.tobytes(), key


def noisy_trim_action(trim, rng):
    """The trim action plus N(0, 0.05) noise, clipped to [-1, 1], as float32."""
    return np.clip(trim + rng.normal(0.0, 0.05, 3), -1, 1).astype(np.float32)


def noisy_trim_episode(env, seed, steps=200):
    """Observations, rewards and the reset info of one episode of noisy trim actions, the
    noise drawn from the seed."""
    obs, info = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    trim = np.asarray(env.unwrapped.trim_action, dtype=np.float32)
    observations, rewards = [obs], []
    for _ in range(steps):
        obs, reward, terminated, truncated, _ = env.step(noisy_trim_action(trim, rng))
        observations.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            break
    return np.array(observations), np.array(rewards), info
