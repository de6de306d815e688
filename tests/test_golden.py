"""Golden records: published figures that must not move unless a change means to move them.

The fixture in ``tests/golden/`` holds the full ``zagi evaluate`` grid on the ideal plant
(PID, LQR and the PPO model trained on that plant, ``zagi.policies.SHIPPED_IDEAL``; 100 episodes in each of the 12 cells: its ``results.json`` and its
per-episode ``episodes.csv``), one random-action ``ZagiLanding-v0`` episode per turbulence
level (every observation, reward and end record) and the metrics of the thesis' straight,
turn and climbing-turn scenarios. The test recomputes them and asks for bit identity.

Regenerate (only when a change is meant to move these figures, and say so in the commit):
``python tests/test_golden.py``.
"""

from __future__ import annotations

import gzip
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

GOLDEN = Path(__file__).resolve().parent / "golden"
LEVELS = ("none", "light", "moderate", "severe")
SCENARIOS = ("straight", "turn", "climbing-turn")


def random_episode(level: str, seed: int) -> dict[str, np.ndarray]:
    """One episode of uniformly random actions (the action space seeded with ``seed``)."""
    import gymnasium as gym

    import zagi  # noqa: F401  (registers the env)

    env = gym.make("ZagiLanding-v0", turbulence=level, plant="ideal")
    env.action_space.seed(seed)
    obs, _ = env.reset(seed=seed)
    observations, rewards, flags = [obs], [], []
    info: dict[str, Any] = {}
    terminated = truncated = False
    while not (terminated or truncated):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        observations.append(obs)
        rewards.append(reward)
        flags.append((terminated, truncated))
    end = {k: v for k, v in info.items() if isinstance(v, (int, float, bool, np.floating, np.bool_))}
    return {
        "observations": np.array(observations, dtype=np.float32),
        "rewards": np.array(rewards, dtype=np.float64),
        "flags": np.array(flags, dtype=np.bool_),
        "end_names": np.array(sorted(end), dtype=np.str_),
        "end_values": np.array([float(end[k]) for k in sorted(end)], dtype=np.float64),
        "outcome": np.array([str(info.get("outcome")), str(info.get("reason"))], dtype=np.str_),
    }


def scenario_metrics() -> dict[str, Any]:
    from zagi import simulate

    return {
        f"{s}/{c}": simulate.run(s, c)["metrics"] for s in SCENARIOS for c in simulate.CONTROLLERS
    }


def evaluation(out: Path) -> tuple[str, str]:
    """The grid's results.json and episodes.csv, as text."""
    from zagi.evaluate import evaluate
    from zagi.policies import SHIPPED_IDEAL

    evaluate(out, progress=False, plant="ideal", policies=("pid", "lqr", "ppo"), model=SHIPPED_IDEAL)
    return (out / "results.json").read_text(), (out / "episodes.csv").read_text()


def write_golden(work: Path) -> None:
    GOLDEN.mkdir(exist_ok=True)
    results, episodes = evaluation(work)
    (GOLDEN / "evaluate_results.json").write_text(results)
    (GOLDEN / "evaluate_episodes.csv.gz").write_bytes(gzip.compress(episodes.encode(), mtime=0))
    arrays = {f"{level}/{k}": v for level in LEVELS for k, v in random_episode(level, 7).items()}
    np.savez_compressed(GOLDEN / "random_episodes.npz", **arrays)
    (GOLDEN / "scenarios.json").write_text(json.dumps(scenario_metrics(), indent=1, sort_keys=True) + "\n")


def test_random_action_episodes_are_bit_identical():
    golden = np.load(GOLDEN / "random_episodes.npz")
    for level in LEVELS:
        now = random_episode(level, 7)
        for key, value in now.items():
            expected = golden[f"{level}/{key}"]
            assert value.shape == expected.shape, f"{level}/{key}: {value.shape} != {expected.shape}"
            assert np.array_equal(value, expected), f"{level}/{key} differs"


# The scenarios' control effort and variation are no longer the core's (RMS of u and of
# its per-step change, in rad): they are zagi.metrics', the evaluation's one definition.
MOVED_TO_METRICS = {f"delta_{c}_{k}" for c in "eat" for k in ("rms", "variation")}


def test_thesis_scenarios_are_bit_identical():
    expected = json.loads((GOLDEN / "scenarios.json").read_text())
    now = scenario_metrics()
    assert set(now) == set(expected)
    for name, metrics in now.items():
        assert set(expected[name]) - set(metrics) <= MOVED_TO_METRICS, name
        for key, value in metrics.items():
            if key in expected[name]:
                assert value == expected[name][key], f"{name}: {key}"


def test_evaluation_grid_is_bit_identical(tmp_path):
    pytest.importorskip("stable_baselines3")
    results, episodes = evaluation(tmp_path)
    assert results == (GOLDEN / "evaluate_results.json").read_text()
    expected = gzip.decompress((GOLDEN / "evaluate_episodes.csv.gz").read_bytes()).decode()
    assert episodes.splitlines() == expected.splitlines()


if __name__ == "__main__":
    import tempfile

    with tempfile.TemporaryDirectory() as work:
        write_golden(Path(work))
    sys.exit(0)
