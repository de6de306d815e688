"""``zagi evaluate``: the grid, its outputs and identical episodes for every policy."""

import csv
import json
import math

import gymnasium as gym
import numpy as np
import pytest

import zagi
from zagi import cli
from zagi.env import ZagiLandingEnv
from zagi.metrics import wilson_interval
from zagi.policies import LqrPolicy, PidPolicy
from zagi.rollout import TOUCHDOWN_FIGURES, Cell, cell_kwargs, run_episodes

pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")


PNG = b"\x89PNG\r\n\x1a\n"
STAT_KEYS = {"n", "mean", "std", "p5", "p50", "p95", "abs_mean", "abs_p95"}
POLICY_KEYS = {"episodes", "success_rate", "good_rate", "touchdown_rate", "success_ci95", "good_ci95", "touchdown_ci95",
               "outcomes", "reasons", "touchdown", "control_effort", "control_variation", "return", "steps"}


class ConstantPolicy:
    """Holds one action: a known control effort and no control variation."""

    def __init__(self, action):
        self.action = np.asarray(action, dtype=np.float32)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return np.tile(self.action, (len(observation), 1)), None


@pytest.fixture(scope="module")
def grid(tiny_model, tiny_residual_model, tmp_path_factory):
    out = tmp_path_factory.mktemp("evaluate")
    argv = ["evaluate", "--policies", "pid,lqr,ppo,residual", "--episodes", "3", "--turbulence", "none,light", "--crosswind",
            "0,4", "--seed", "7", "--trajectories", "2", "--model", str(tiny_model), "--residual-model",
            str(tiny_residual_model), "--out", str(out), "--no-progress"]
    import torch

    torch.set_num_threads(1)
    rc = cli.main(argv)
    assert rc == 0
    return out


def test_evaluate_writes_the_table_json_csv_and_plots(grid, capsys):
    for name in ("touchdowns.png", "sink_rate.png", "success_rate.png", "trajectories.png"):
        assert (grid / name).read_bytes()[:8] == PNG, name
    table = (grid / "results.md").read_text()
    rows = [line for line in table.splitlines() if line.startswith("| ") and not line.startswith("| turbulence")]
    assert len(rows) == 2 * 2 * 4
    assert "success" in table.splitlines()[0] and "sink p95" in table.splitlines()[0]
    assert {r.split("|")[3].strip() for r in rows} == {"pid", "lqr", "ppo", "residual"}
    # Each rate with its 95 % Wilson interval: that of the JSON's rate of 3 episodes.
    doc = json.loads((grid / "results.json").read_text())
    first = doc["cells"][0]["policies"]["pid"]
    k = round(first["success_rate"] * 3)
    lo, hi = wilson_interval(k, 3)
    assert rows[0].split("|")[4].strip() == f"{k / 3:.0%} ({100 * lo:.0f}–{100 * hi:.0f})"


def test_the_json_schema(grid):
    doc = json.loads((grid / "results.json").read_text())
    assert doc["episodes_per_cell"] == 3 and doc["seeds"] == [7, 8, 9]
    assert doc["policies"] == ["pid", "lqr", "ppo", "residual"]
    assert doc["model"]["timesteps"] >= 2048 and doc["model"]["command"].startswith("zagi train")
    assert doc["residual_model"]["path"].endswith("tiny_residual/model")
    assert "run.policy=residual:lqr" in doc["residual_model"]["command"]
    assert doc["conditions"]["turbulence"] == ["none", "light"] and doc["conditions"]["crosswind"] == [0.0, 4.0]
    assert [(c["turbulence"], c["crosswind"]) for c in doc["cells"]] == [("none", 0.0), ("none", 4.0), ("light", 0.0), ("light", 4.0)]
    for cell in doc["cells"]:
        assert set(cell["policies"]) == {"pid", "lqr", "ppo", "residual"}
        for r in cell["policies"].values():
            assert set(r) == POLICY_KEYS
            assert r["episodes"] == 3 and sum(r["outcomes"].values()) == 3 and sum(r["reasons"].values()) == 3
            for key in ("success", "good", "touchdown"):
                assert 0.0 <= r[f"{key}_rate"] <= 1.0
                # Each rate's 95 % Wilson interval over the cell's episodes, as the table prints it.
                assert r[f"{key}_ci95"] == list(wilson_interval(round(r[f"{key}_rate"] * 3), 3))
                assert r[f"{key}_ci95"][0] <= r[f"{key}_rate"] <= r[f"{key}_ci95"][1]
            assert r["good_rate"] <= r["success_rate"] <= r["touchdown_rate"]
            assert set(r["touchdown"]) == set(TOUCHDOWN_FIGURES)
            landed = round(r["touchdown_rate"] * 3)
            for stats in r["touchdown"].values():
                assert set(stats) == STAT_KEYS and stats["n"] == landed
                assert (stats["mean"] is None) == (landed == 0)
            if landed:
                sink = r["touchdown"]["sink_rate"]
                assert sink["p5"] <= sink["p50"] <= sink["p95"] and sink["mean"] > 0
            for key in ("control_effort", "control_variation", "return", "steps"):
                assert set(r[key]) == STAT_KEYS and r[key]["n"] == 3 and math.isfinite(r[key]["mean"])


def test_every_policy_flies_the_same_episodes(grid):
    with open(grid / "episodes.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 3 * 4 * 4
    episode_keys = ["seed", "start_x", "start_y", "start_h", "start_va", "wind_speed", "wind_direction", "crosswind",
                    "headwind", "turbulence"]
    by_policy = {}
    for r in rows:
        by_policy.setdefault(r["policy"], {})[(r["cell_turbulence"], float(r["cell_crosswind"]), int(r["episode"]))] = r
    reference = by_policy["pid"]
    for name in ("lqr", "ppo", "residual"):
        assert by_policy[name].keys() == reference.keys()
        for key, r in by_policy[name].items():
            assert [r[k] for k in episode_keys] == [reference[key][k] for k in episode_keys], (name, key)
    # The episodes are those of single envs reset with the recorded seeds: the start of each.
    starts = {}
    for (turbulence, crosswind, k), r in reference.items():
        env = ZagiLandingEnv(**cell_kwargs(Cell(turbulence, crosswind)))
        obs, info = env.reset(seed=int(r["seed"]))
        decoded = zagi.decode_observation(obs)
        assert float(r["start_x"]) == pytest.approx(decoded["x"], abs=1e-6)
        assert float(r["start_h"]) == pytest.approx(decoded["h"], abs=1e-6)
        assert float(r["crosswind"]) == pytest.approx(info["crosswind"]) == pytest.approx(crosswind, abs=1e-9)
        assert r["turbulence"] == turbulence
        starts.setdefault((turbulence, crosswind), set()).add(r["start_x"])
    assert all(len(s) == 3 for s in starts.values())  # three seeds, three different starts


def test_run_episodes_matches_single_env_episodes():
    kwargs = cell_kwargs(Cell("light", 2.0))
    seeds = [3, 4]
    batch = run_episodes(PidPolicy(**kwargs), seeds, kwargs)
    for k, seed in enumerate(seeds):
        env = gym.make("ZagiLanding-v0", **kwargs)
        policy = PidPolicy(env)
        obs, _ = env.reset(seed=seed)
        start, done, total, steps = True, False, 0.0, 0
        while not done:
            action, _ = policy.predict(obs, episode_start=np.array([start]))
            start = False
            obs, reward, terminated, truncated, info = env.step(action)
            total += reward
            steps += 1
            done = terminated or truncated
        assert batch.end["outcome"][k] == info["outcome"] and batch.steps[k] == steps
        assert batch.end["sink_rate"][k] == info["sink_rate"] and batch.returns[k] == pytest.approx(total, abs=1e-9)


def test_control_effort_and_variation():
    kwargs = {"turbulence": "none", "start_distance": 150.0}
    e = run_episodes(ConstantPolicy([0.5, -0.5, 0.0]), [0, 1], kwargs)
    # Elevator 0.5, aileron -0.5, throttle (0 + 1) / 2 = 0.5: RMS 0.5; constant: no variation.
    np.testing.assert_allclose(e.effort, 0.5)
    np.testing.assert_array_equal(e.variation, 0.0)
    lqr = run_episodes(LqrPolicy(**kwargs), [0, 1], kwargs, tracks=1)
    assert (lqr.variation > 0).all() and len(lqr.tracks) == 1 and lqr.tracks[0].shape == (lqr.steps[0] + 1, 3)
    assert lqr.start.tolist() == e.start.tolist()


@pytest.mark.parametrize(
    "flags, field",
    [
        (["--policies", "pid,dqn"], "policies"),
        (["--policies", "pid,pid"], "policies"),
        (["--turbulence", "stormy"], "turbulence"),
        (["--crosswind", "fast"], "crosswind"),
        (["--crosswind", "-2"], "crosswind"),
        (["--episodes", "0"], "episodes"),
        (["--policies", "ppo", "--model", "/nonexistent/model"], "model"),
        (["--policies", "residual", "--residual-model", "/nonexistent/model"], "--residual-model"),
        (["--policies", "pid", "--randomize", "yes"], "randomize"),
        (["--policies", "pid", "--randomize", '{"airfram": 0.2}'], "randomize.airfram"),
        (["--policies", "pid", "--randomize", '{"actuators": 2.0}'], "randomize.actuators"),
        (["--policies", "pid", "--action-delay", "-1"], "action_delay"),
        (["--policies", "pid", "--action-delay", "99"], "action_delay"),
        (["--policies", "pid", "--sideslip-limit", "120"], "--sideslip-limit: 120 deg is outside 1 to 90 deg"),
        (["--policies", "pid", "--sideslip-limit", "-5"], "--sideslip-limit: -5 deg is outside 1 to 90 deg"),
    ],
)
def test_bad_flags_are_named(flags, field, tmp_path, capsys):
    rc = cli.main(["evaluate", *flags, "--out", str(tmp_path), "--no-progress"])
    assert rc == 2
    assert field in capsys.readouterr().err


def test_evaluate_flies_a_transport_delay(tmp_path):
    """--action-delay is recorded in the conditions and delays the commands: the LQR's
    commands chatter behind 20 ms of delay (their mean change per step rises)."""
    argv = ["evaluate", "--policies", "lqr", "--episodes", "3", "--turbulence", "none", "--crosswind", "4",
            "--no-progress", "--trajectories", "0"]
    rates = []
    for delay in (0, 1):
        assert cli.main([*argv, "--action-delay", str(delay), "--out", str(tmp_path / str(delay))]) == 0
        doc = json.loads((tmp_path / str(delay) / "results.json").read_text())
        assert doc["conditions"]["plant"]["action_delay"] == delay
        rates.append(doc["cells"][0]["policies"]["lqr"]["control_variation"]["mean"])
    assert rates[1] > 2 * rates[0], rates


def test_evaluate_flies_a_sideslip_limit(tmp_path):
    """--sideslip-limit (deg; 0 for none) is recorded in the conditions in rad, and a tight
    one ends light-turbulence approaches that the plant's 25 deg lets fly on."""
    argv = ["evaluate", "--policies", "lqr", "--episodes", "4", "--turbulence", "light", "--crosswind", "4",
            "--no-progress", "--trajectories", "0"]
    reasons = {}
    for degrees in ("0", "3"):
        assert cli.main([*argv, "--sideslip-limit", degrees, "--out", str(tmp_path / degrees)]) == 0
        doc = json.loads((tmp_path / degrees / "results.json").read_text())
        reasons[degrees] = doc["cells"][0]["policies"]["lqr"]["reasons"]
        limit = doc["conditions"]["plant"]["sideslip_limit"]
        assert limit is False if degrees == "0" else limit == pytest.approx(math.radians(3.0))
    assert "sideslip" not in reasons["0"] and reasons["3"].get("sideslip", 0) >= 3, reasons
    assert "episodes ended past 3° of sideslip" in (tmp_path / "3" / "results.md").read_text()
    # The preset's limit (True) is recorded as the angle it stands for.
    from zagi.evaluate import evaluate

    doc = evaluate(tmp_path / "preset", policies=["lqr"], turbulence=["none"], crosswinds=[0.0], episodes=1,
                   tracks=0, progress=False, sideslip_limit=True)
    assert doc["conditions"]["plant"]["sideslip_limit"] == pytest.approx(math.radians(25.0))


def test_evaluate_flies_plant_variations_with_randomize(tmp_path):
    """--randomize draws each episode's plant from its seed: recorded in the conditions, the
    same draws for every policy, and other outcomes than the nominal plant's."""
    argv = ["evaluate", "--policies", "pid,lqr", "--episodes", "4", "--turbulence", "none", "--crosswind", "4",
            "--no-progress", "--trajectories", "0"]
    assert cli.main([*argv, "--out", str(tmp_path / "nominal")]) == 0
    assert cli.main([*argv, "--randomize", '{"airframe": 0.3, "actuators": 0.5}', "--out", str(tmp_path / "varied")]) == 0
    doc = json.loads((tmp_path / "varied" / "results.json").read_text())
    assert doc["conditions"]["plant"]["randomize"] == {"airframe": 0.3, "actuators": 0.5}
    nominal = json.loads((tmp_path / "nominal" / "results.json").read_text())
    assert "randomize" not in nominal["conditions"]["plant"]
    sinks = [d["cells"][0]["policies"]["lqr"]["touchdown"]["sink_rate"]["mean"] for d in (doc, nominal)]
    assert sinks[0] != sinks[1]


def test_the_robustness_table_flies_each_imperfection_for_each_policy(tiny_model, tmp_path):
    """``python -m zagi.ablation --robustness``: the realistic plant, one and two steps of
    delay, typical sensors; the autopilots, the shipped models and a named one."""
    from zagi import ablation

    argv = ["--robustness", "--episodes", "2", "--out", str(tmp_path), "--model", f"tiny={tiny_model}"]
    assert ablation.main(argv) == 0
    doc = json.loads((tmp_path / "robustness.json").read_text())
    assert [r["keywords"].get("action_delay", 0) for r in doc["rows"]] == [0, 0, 1, 1, 2, 2, 0, 0, 0, 0]
    assert doc["rows"][-3]["keywords"]["sensors"] == "typical"
    assert doc["rows"][-1]["keywords"]["sideslip_limit"] is False
    assert all(0.0 <= p["sideslip_past_25"] <= 1.0 and p["sideslip_max_p95"] >= 0.0
               for r in doc["rows"] for p in r["policies"].values())
    assert all(list(r["policies"]) == ["pid", "lqr", "ppo", "residual", "tiny"] for r in doc["rows"])
    assert "| action_delay=1 (20 ms) | light, 4 m/s | tiny |" in (tmp_path / "robustness.md").read_text()
    with pytest.raises(SystemExit):
        ablation.main(["--robustness", "--model", "lqr=somewhere"])


def test_the_x8_robustness_table_flies_its_ppo_outside_its_training(tmp_path):
    """``--robustness --airframe x8``: behind the EKF, then a longer delay, slower servos,
    another approach speed and glide slope and a wider start, each past what the X8's PPO
    trained on; PID, LQR and TECS beside it; calm, light 4 and light 6 m/s."""
    from zagi import ablation

    assert ablation.main(["--robustness", "--airframe", "x8", "--episodes", "1", "--out", str(tmp_path)]) == 0
    doc = json.loads((tmp_path / "robustness_x8.json").read_text())
    assert len(doc["rows"]) == 6 * 3
    assert all(list(r["policies"]) == ["pid", "lqr", "tecs", "ppo"] for r in doc["rows"])
    assert all(r["keywords"]["airframe"] == "x8" and r["keywords"]["sensors"] == "ekf" for r in doc["rows"])
    assert [r["condition"] for r in doc["rows"][:3]] == ["none, 4 m/s", "light, 4 m/s", "light, 6 m/s"]
    slow = doc["rows"][6]["keywords"]["actuators"]["rate_limit"]
    assert slow == pytest.approx(0.6 * zagi.PLANT_PRESETS["realistic"]["actuators"]["rate_limit"])
    assert doc["models"]["ppo"]["path"] == "zagi/data/ppo_x8_landing"
    assert "the condition's crosswind from the right" in (tmp_path / "robustness_x8.md").read_text()
    with pytest.raises(SystemExit):
        ablation.main(["--airframe", "x8"])
