"""PPO training (``zagi train``), its config, the learned-policy loader and the shipped model."""

import csv
import json
import math
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")

from zagi import cli  # noqa: E402
from zagi.policies import SHIPPED_IDEAL, SHIPPED_MODEL, SHIPPED_RESIDUAL, SHIPPED_X8, PpoPolicy, load_learned, make_policy  # noqa: E402
from zagi.rollout import run_episodes  # noqa: E402
from zagi.train import DEFAULT_CONFIG, load_config  # noqa: E402

from conftest import TINY, train_cli  # noqa: E402


def test_train_cli_writes_a_loadable_model_with_its_statistics(tiny_model):
    for name in ("model.zip", "vecnormalize.pkl", "config.toml", "training.json", "learning_curve.csv", "learning_curve.png"):
        assert (tiny_model / name).is_file(), name
    logs = tiny_model.parent / "logs"
    assert list((logs / "tb").rglob("events.out.tfevents.*")), "TensorBoard logs"
    checkpoints = sorted(p.name for p in (logs / "checkpoints").iterdir())
    assert any(n.endswith("_steps.zip") for n in checkpoints) and any("vecnormalize" in n for n in checkpoints)
    assert (logs / "best" / "model.zip").is_file()

    record = json.loads((tiny_model / "training.json").read_text())
    assert record["command"].startswith("zagi train --config")
    assert record["timesteps"] >= 2048 and record["wall_time_s"] > 0 and record["train_steps_per_s"] > 0
    assert 0.0 <= record["final_eval"]["success_rate"] <= 1.0
    # The saved config is the effective one (overrides applied) and loads back.
    saved = load_config(tiny_model / "config.toml")
    assert saved == load_config(DEFAULT_CONFIG, TINY)
    assert record["config"]["n_envs"] == saved.n_envs == 4

    policy = PpoPolicy.load(tiny_model)
    assert policy.normalizer is not None and policy.normalizer.obs_rms.mean.shape == (23,)
    episodes = run_episodes(policy, [0, 1], {"start_distance": 150.0})
    assert set(episodes.end["outcome"]) <= {"good", "success", "fail", "crash", "out_of_corridor", "diverged", "truncated"}
    obs = np.zeros((5, 23), dtype=np.float32)
    actions, state = policy.predict(obs)
    assert actions.shape == (5, 3) and actions.dtype == np.float32 and state is None
    assert np.all(np.abs(actions) <= 1.0)
    single, _ = policy.predict(obs[0])
    np.testing.assert_allclose(single, actions[0], atol=1e-6)  # a batch of one rounds differently
    # The saved normalization is applied: the same as normalizing by hand.
    raw, _ = policy.model.predict(policy.normalizer.normalize_obs(obs), deterministic=True)
    np.testing.assert_array_equal(actions, raw.astype(np.float32))


def test_learning_curve_has_an_evaluation_at_the_start_every_freq_and_the_end(tiny_model):
    with open(tiny_model / "learning_curve.csv") as f:
        rows = list(csv.DictReader(f))
    assert [float(r["timesteps"]) for r in rows] == [0.0, 1024.0, 2048.0]
    for r in rows:
        assert 0.0 <= float(r["success_rate"]) <= 1.0 and 0.0 <= float(r["good_rate"]) <= 1.0
        assert math.isfinite(float(r["return_mean"]))
    assert (tiny_model / "learning_curve.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_fixed_seed_repeats_the_run(tiny_model, tmp_path):
    import torch

    assert train_cli(tmp_path / "again", tmp_path / "logs") == 0
    first = PpoPolicy.load(tiny_model).model.policy.state_dict()
    second = PpoPolicy.load(tmp_path / "again").model.policy.state_dict()
    assert first.keys() == second.keys()
    for name in first:
        assert torch.equal(first[name], second[name]), name
    curve = [(tmp_path / "again" / "learning_curve.csv"), (tiny_model / "learning_curve.csv")]
    columns = ("success_rate", "return_mean", "train_return_mean")
    a, b = ([[r[c] for c in columns] for r in csv.DictReader(open(p))] for p in curve)
    assert a == b
    # Another seed trains another policy.
    assert train_cli(tmp_path / "other", tmp_path / "logs_other", ["run.seed=7"]) == 0
    third = PpoPolicy.load(tmp_path / "other").model.policy.state_dict()
    assert any(not torch.equal(first[n], third[n]) for n in first)


def test_the_linear_learning_rate_stops_at_zero():
    from zagi.train import _linear

    schedule = _linear(3e-4)
    assert schedule(1.0) == 3e-4 and schedule(0.5) == pytest.approx(1.5e-4)
    # The last rollout overshoots total_timesteps: the remaining fraction goes below 0.
    assert schedule(0.0) == 0.0 and schedule(-0.2) == 0.0


def fine_tune_cli(init: Path, out: Path, extra: list[str] = ()) -> int:
    """One rollout (4 envs x 256 steps) of the tiny config, started from the model folder ``init``."""
    args = ["train", "--config", str(DEFAULT_CONFIG), "--out", str(out), "--logs", str(out.parent / f"{out.name}_logs"),
            "--no-progress", "--quiet", "--init", str(init)]
    for text in [*TINY, "run.total_timesteps=1024", "run.keep='final'", "ppo.learning_rate_schedule='constant'", *extra]:
        args += ["--set", text]
    return cli.main(args)


def test_init_starts_from_a_trained_model_and_records_it(tiny_model, tmp_path):
    import torch

    out = tmp_path / "tuned"
    assert fine_tune_cli(tiny_model, out) == 0
    record = json.loads((out / "training.json").read_text())
    start_record = json.loads((tiny_model / "training.json").read_text())
    assert record["init"] == {"model": str(tiny_model), "training": start_record}
    # One rollout (eight Adam steps of at most ~lr each) moves the start's weights a little;
    # a fresh initialization would differ by O(0.1-1).
    start, tuned = (PpoPolicy.load(p) for p in (tiny_model, out))
    a, b = start.model.policy.state_dict(), tuned.model.policy.state_dict()
    assert all(torch.allclose(a[n], b[n], atol=0.01) for n in a)
    assert any(not torch.equal(a[n], b[n]) for n in a)
    # The normalization statistics go on from the start's (2048 steps): fresh ones would
    # have counted only this run's 1024.
    assert tuned.normalizer.obs_rms.count > start.normalizer.obs_rms.count


def test_init_refuses_a_missing_model_or_another_network(tiny_model, tmp_path, capsys):
    assert fine_tune_cli(tmp_path / "nothing", tmp_path / "a") == 2
    assert "init: no trained PPO model" in capsys.readouterr().err
    assert fine_tune_cli(tiny_model, tmp_path / "b", ["ppo.net_arch_pi=[8]"]) == 2
    assert "init: the model at" in capsys.readouterr().err


def test_the_trained_model_is_what_its_config_says(tiny_model):
    # The tiny run's effective config (zagi/data/ppo.toml with the TINY overrides) against the
    # model, its statistics and its record: each setting must reach the PPO it trains.
    import torch

    config = load_config(DEFAULT_CONFIG, TINY)
    policy = PpoPolicy.load(tiny_model)
    model, normalizer = policy.model, policy.normalizer
    assert model.n_envs == config.n_envs and model.n_steps == config.n_steps
    assert model.batch_size == config.batch_size and model.n_epochs == config.n_epochs
    for name in ("gamma", "gae_lambda", "ent_coef", "vf_coef", "max_grad_norm"):
        assert getattr(model, name) == getattr(config, name), name
    assert model.target_kl == (config.target_kl or None) and model.seed == config.seed
    activation = {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU}[config.activation]
    for net, widths in ((model.policy.mlp_extractor.policy_net, config.net_arch_pi),
                        (model.policy.mlp_extractor.value_net, config.net_arch_vf)):
        assert [m.out_features for m in net if isinstance(m, torch.nn.Linear)] == widths
        assert all(isinstance(m, (torch.nn.Linear, activation)) for m in net)
    assert normalizer is not None and config.normalize
    assert (normalizer.norm_obs, normalizer.norm_reward) == (config.norm_obs, config.norm_reward)
    assert (normalizer.clip_obs, normalizer.clip_reward, normalizer.gamma) == (config.clip_obs, config.clip_reward, config.gamma)
    record = json.loads((tiny_model / "training.json").read_text())
    assert record["device"] == config.device and record["timesteps"] >= config.total_timesteps
    assert record["final_eval"]["episodes"] == config.eval_episodes
    assert record["kept"]["model"] == ("best" if config.keep == "best" else "final")


@pytest.mark.parametrize(
    "override, field",
    [
        ("ppo.gamma=1.5", "ppo.gamma"),
        ("ppo.learning_rate=-1e-3", "ppo.learning_rate"),
        ("ppo.learning_rate=\"fast\"", "ppo.learning_rate"),
        ("ppo.batch_size=1000", "ppo.batch_size"),
        ("ppo.net_arch_pi=[64, 0]", "ppo.net_arch_pi"),
        ("ppo.target_kl=-0.01", "ppo.target_kl"),
        ("ppo.activation=\"elu\"", "ppo.activation"),
        ("ppo.momentum=0.9", "ppo.momentum"),
        ("vec.n_envs=0", "vec.n_envs"),
        ("vec.n_envs=true", "vec.n_envs"),
        ("run.device=\"tpu\"", "run.device"),
        ("normalize.enabled=1", "normalize.enabled"),
        ("eval.episodes=0", "eval.episodes"),
        ("schedule.lr=1", "schedule"),
        ("env.glide_slope=0.5", "glide_slope"),
        ("env.glideslope=0.05", "glideslope"),
        ("gamma=0.9", "set"),
    ],
)
def test_bad_config_fields_raise_value_error_naming_them(override, field):
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        load_config(DEFAULT_CONFIG, [override])


def test_missing_config_fields_are_named(tmp_path):
    text = DEFAULT_CONFIG.read_text().replace("gae_lambda = 0.95", "")
    (tmp_path / "c.toml").write_text(text)
    with pytest.raises(ValueError, match=r"ppo\.gae_lambda.*missing"):
        load_config(tmp_path / "c.toml")
    with pytest.raises(ValueError, match="config"):
        load_config(tmp_path / "absent.toml")


def test_train_cli_reports_config_errors(tmp_path, capsys):
    rc = cli.main(["train", "--config", str(DEFAULT_CONFIG), "--set", "ppo.gamma=2", "--out", str(tmp_path)])
    assert rc == 2
    assert "ppo.gamma" in capsys.readouterr().err


ROOT = Path(__file__).resolve().parents[1]
#: Each shipped learned model and the sweep whose median seed it is.
SHIPPED_SWEEPS = {"ppo": (SHIPPED_MODEL, "realistic_centreline10"), "residual": (SHIPPED_RESIDUAL, "realistic_residual"),
                  "ppo_x8": (SHIPPED_X8, "x8_ekf")}


@pytest.mark.parametrize("name", list(SHIPPED_SWEEPS))
def test_a_shipped_model_is_its_sweeps_median_seed(name):
    """The shipped models are trials of their realistic-plant sweeps (agents/), the seed the
    sweep's cells summary names as the median, trained on the realistic plant."""
    from zagi.sweep import load_sweep

    folder, sweep_name = SHIPPED_SWEEPS[name]
    sweep = load_sweep(ROOT / "agents" / f"{sweep_name}.toml")
    config = load_config(folder / "config.toml")
    assert config in [t.config for t in sweep.trials] and config.env["plant"] == "realistic"
    record = json.loads((folder / "training.json").read_text())
    assert record["command"].startswith("zagi train") and record["config"]["seed"] == config.seed
    assert record["timesteps"] >= config.total_timesteps and "/work/" not in record["command"]
    median = json.loads((ROOT / "docs" / "evaluation" / "learned" / f"{sweep_name}_cells.json").read_text())
    assert median["configs"][0]["median_seed"] == config.seed


def test_a_config_with_tables_and_lists_in_its_env_round_trips(tmp_path):
    """config.toml is written after training: every value [env] can hold must write and read
    back equal (a dict as an inline table, a pair as a list), or the run's model is lost."""
    from zagi.train import config_to_toml

    config = load_config(DEFAULT_CONFIG, [
        "env.randomize={airframe=0.0, action_delay=2}",
        "env.wind_speed=[2.0, 6.0]",
        "env.actuators={rate_limit=2.0}",
        "env.sensors=typical",
    ])
    (tmp_path / "config.toml").write_text(config_to_toml(config))
    assert load_config(tmp_path / "config.toml") == config


def test_the_default_config_trains_the_shipped_ppo_model():
    assert load_config(SHIPPED_MODEL / "config.toml") == load_config(DEFAULT_CONFIG)


def test_the_shipped_models_load_as_their_kinds():
    from zagi.policies import HoldPolicy, LqrPolicy, ResidualPolicy

    ppo = load_learned(SHIPPED_MODEL)  # rate-limited: increments of the previous action
    assert isinstance(ppo, ResidualPolicy) and isinstance(ppo.reference, HoldPolicy) and ppo.scale == 0.08
    residual = load_learned(SHIPPED_RESIDUAL)
    assert isinstance(residual, ResidualPolicy) and isinstance(residual.reference, LqrPolicy) and residual.scale == 0.3
    assert isinstance(load_learned(SHIPPED_IDEAL), PpoPolicy)


def _fly(name, turbulence, crosswind, episodes, **plant):
    import torch

    from zagi.rollout import Cell, cell_kwargs

    torch.set_num_threads(1)
    kwargs = cell_kwargs(Cell(turbulence, crosswind), {"plant": "realistic", **plant})
    return run_episodes(make_policy(name, kwargs), list(range(episodes)), kwargs)


def test_the_shipped_ppo_model_lands_on_the_realistic_plant_inside_the_sideslip_limit():
    """docs/evaluation/learned/realistic_seeds.md: the rate-limited PPO trained on randomized
    servos and delay with the 25 deg sideslip limit and ten times the cross-track potential
    lands 19 of these 30 default approaches (light turbulence, 0-4 m/s from any direction),
    18 of 30 light-turbulence landings with 4 m/s crosswind (9 end past the limit, where the
    LQR ends 29 and 30 of them), 14 of those behind 20 ms of transport delay, and 26 of 30
    calm ones with 4 m/s crosswind (the weight's gain: 0 of 30 before it); no good landing."""
    import torch

    torch.set_num_threads(1)
    default = run_episodes(make_policy("ppo", {}), list(range(30)), {})
    assert default.success_rate >= 0.5, Counter(str(o) for o in default.end["reason"])
    light = _fly("ppo", "light", 4.0, 30)
    assert light.success_rate >= 0.45 and light.good_rate == 0.0, Counter(str(o) for o in light.end["reason"])
    assert Counter(str(o) for o in light.end["reason"])["sideslip"] <= 12
    delayed = _fly("ppo", "light", 4.0, 30, action_delay=1)
    assert delayed.success_rate >= 0.35, Counter(str(o) for o in delayed.end["reason"])
    calm = _fly("ppo", "none", 4.0, 30)
    assert calm.success_rate >= 0.75, Counter(str(o) for o in calm.end["reason"])
    lateral = np.asarray(calm.end["lateral"])[np.asarray(calm.end["touchdown"], dtype=bool)]
    assert abs(lateral.mean()) < 1.5


def test_the_shipped_residual_model_lands_off_the_centreline_in_a_crosswind():
    """The residual policy's documented failure: its learned lateral correction grows with
    the crosswind and puts every calm landing with 6 m/s crosswind from the right about 4 m
    right of the centreline (off the strip), where the LQR it corrects lands 100 % within
    1 m; with 2 m/s it lands 84 % (docs/evaluation/learned/realistic_seeds.md)."""
    e = _fly("residual", "none", 6.0, 20)
    lateral = np.asarray(e.end["lateral"])[np.asarray(e.end["touchdown"], dtype=bool)]
    assert len(lateral) == 20 and 3.0 < lateral.mean() < 5.5
    assert Counter(str(r) for r in e.end["reason"])["off_strip"] == 20
    lqr = _fly("lqr", "none", 6.0, 20)
    assert lqr.success_rate == 1.0


def test_the_ideal_plant_model_lands_on_its_plant():
    """The earlier shipped model on the plant it was trained on (instant surfaces, no
    rotational gusts, the thesis' deflection drag): 28 of these 30 land, and 88 of seeds 0-99."""
    import torch

    torch.set_num_threads(1)
    record = json.loads((SHIPPED_IDEAL / "training.json").read_text())
    # Trained when the ideal plant was the env's only one (its recorded [env] is empty).
    assert record["kept"]["model"] == "best" and record["config"]["env"] == {}
    result = run_episodes(PpoPolicy.load(SHIPPED_IDEAL), list(range(30)), {"plant": "ideal"})
    assert result.success_rate >= 0.9, Counter(str(o) for o in result.end["reason"])


def test_a_turbulence_mix_trains_on_equal_shares_seeded_as_one_batch():
    from zagi.train import training_vec_env
    from zagi.vector import sb3_vec_env

    config = load_config(DEFAULT_CONFIG, [*TINY, "vec.turbulence_mix=['none', 'light']"])
    venv = training_vec_env(config)
    assert venv.num_envs == 4 and [p.num_envs for p in venv.parts] == [2, 2]
    assert [p._batch.turbulence for p in venv.parts] == ["none", "light"]
    venv.seed(5)
    obs = venv.reset()
    for part, (level, offset) in zip(venv.parts, [("none", 0), ("light", 2)]):
        alone = sb3_vec_env(2, turbulence=level, start_distance=150.0, plant="realistic")
        alone.seed(5 + offset)
        np.testing.assert_array_equal(obs[offset : offset + 2], alone.reset())
    obs, rewards, dones, infos = venv.step(np.zeros((4, 3), dtype=np.float32))
    assert obs.shape == (4, 23) and rewards.shape == (4,) and len(infos) == 4
    with pytest.raises(ValueError, match="vec.turbulence_mix"):
        load_config(DEFAULT_CONFIG, [*TINY, "vec.turbulence_mix=['none', 'light', 'moderate']"])
    with pytest.raises(ValueError, match="vec.turbulence_mix"):
        load_config(DEFAULT_CONFIG, [*TINY, "vec.turbulence_mix=['gale']"])


# -- seeds, the env table, the device and the steps trained --------------------------------
@pytest.mark.parametrize("value", [str(2**70), str(2**32), "-1", "2**70", "1.5"])
def test_run_seed_outside_numpys_range_is_named(value, tmp_path, capsys):
    # stable-baselines3 seeds numpy's legacy generator with run.seed: 0 ... 2**32 - 1.
    with pytest.raises(ValueError, match=r"run\.seed"):
        load_config(DEFAULT_CONFIG, [f"run.seed={value}"])
    rc = cli.main(["train", "--set", f"run.seed={value}", "--out", str(tmp_path / "m"), "--logs", str(tmp_path / "l")])
    err = capsys.readouterr().err
    assert rc == 2 and "run.seed" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_eval_seeds_must_stay_u64():
    assert load_config(DEFAULT_CONFIG, [f"run.seed={2**32 - 1}"]).seed == 2**32 - 1
    # [eval] flies seeds eval.seed ... eval.seed + eval.episodes - 1 (100 episodes).
    assert load_config(DEFAULT_CONFIG, [f"eval.seed={2**64 - 100}"]).eval_seed == 2**64 - 100
    with pytest.raises(ValueError, match=r"eval\.seed"):
        load_config(DEFAULT_CONFIG, [f"eval.seed={2**64 - 99}"])


def test_render_mode_is_not_a_training_env_setting():
    with pytest.raises(ValueError) as e:
        load_config(DEFAULT_CONFIG, ["env.render_mode='human'"])
    assert str(e.value).startswith("env.render_mode: render_mode is not a training env setting"), e.value
    with pytest.raises(ValueError) as e:
        load_config(DEFAULT_CONFIG, ["env.glideslope=0.05"])
    assert "env.glideslope" in str(e.value) and "render_mode" not in str(e.value)


def test_a_bare_word_override_is_a_string():
    assert load_config(DEFAULT_CONFIG, ["run.keep=final"]).keep == "final"
    with pytest.raises(ValueError, match=r"run\.keep"):
        load_config(DEFAULT_CONFIG, ["run.keep=latest"])


def _no_training(*args, **kwargs):
    raise AssertionError("training started")


@pytest.mark.skipif(__import__("torch").cuda.is_available(), reason="this machine has CUDA")
@pytest.mark.parametrize("value", ["'cuda'", "cuda"])
def test_cuda_without_a_gpu_is_an_error_naming_run_device(value, tmp_path, capsys, monkeypatch):
    import zagi.train

    monkeypatch.setattr(zagi.train, "_monitored_vec_env", _no_training)
    rc = cli.main(["train", "--set", f"run.device={value}", "--out", str(tmp_path / "m"), "--logs", str(tmp_path / "l"),
                   "--no-progress", "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2 and "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert "run.device" in err and "CUDA" in err


class RecordingBar:
    """Stands in for the progress bar's tqdm: its total and the steps it was advanced."""

    bars: list = []

    def __init__(self, total=None, **kwargs):
        self.total, self.n = total, 0
        RecordingBar.bars.append(self)

    def update(self, n=1):
        self.n += n

    def refresh(self):
        pass

    def close(self):
        pass


def test_total_timesteps_round_up_to_whole_rollouts_and_the_bar_agrees(tmp_path, capsys, monkeypatch):
    import torch
    from stable_baselines3.common import callbacks

    torch.set_num_threads(1)
    monkeypatch.setattr(callbacks, "tqdm", RecordingBar)
    monkeypatch.setattr(cli, "_is_terminal", lambda stream: True)  # the bar is drawn on a terminal only
    RecordingBar.bars = []
    out = tmp_path / "m"
    args = ["train", "--config", str(DEFAULT_CONFIG), "--out", str(out), "--logs", str(tmp_path / "l"), "--quiet"]
    # One rollout is 4 envs x 256 steps = 1024; "auto" trains on what the machine has.
    for text in [*TINY, "run.total_timesteps=1000", "run.device='auto'"]:
        args += ["--set", text]
    assert cli.main(args) == 0
    stdout = capsys.readouterr().out
    assert "run.total_timesteps = 1,000" in stdout and "1,024" in stdout
    assert [(bar.total, bar.n) for bar in RecordingBar.bars] == [(1024, 1024)]
    record = json.loads((out / "training.json").read_text())
    assert record["timesteps"] == 1024 and record["timesteps_requested"] == 1000
    assert record["device"] == ("cuda" if torch.cuda.is_available() else "cpu")


def test_the_log_std_floor_holds_the_exploration_std(tmp_path):
    """ppo.log_std_floor clamps the policy's log-std after every update: started below the
    floor, the std is the floor's from the first update on."""
    out = tmp_path / "model"
    assert train_cli(out, tmp_path / "logs", ["ppo.log_std_floor=-0.5", "run.keep=\"final\""]) == 0
    policy = PpoPolicy.load(out)
    assert float(policy.model.policy.log_std.min()) >= -0.5
    with open(out / "learning_curve.csv") as f:
        rows = list(csv.DictReader(f))
    assert float(rows[0]["action_std"]) == pytest.approx(math.exp(-1.0), rel=1e-6)  # log_std_init, before any update
    assert all(float(r["action_std"]) >= math.exp(-0.5) * (1 - 1e-6) for r in rows[1:])


def test_randomize_false_is_the_config_without_it():
    """The shipped config randomizes the servos; the sweeps of the nominal plant turn it off
    with randomize = false, which must be the config (and the record) without the keyword."""
    base = load_config(DEFAULT_CONFIG)
    assert base.env["randomize"]["action_delay"] == 2
    off = load_config(DEFAULT_CONFIG, ["env.randomize=false"])
    assert off.env == {k: v for k, v in base.env.items() if k != "randomize"}


def test_recurrent_ppo_trains_saves_and_flies_with_its_memory(tmp_path):
    """``run.algorithm = "recurrent_ppo"``: sb3-contrib's RecurrentPPO trains through the same
    path, its folder loads with its own class, and its LSTM state makes an action depend on
    the observations before it, reset at an episode start."""
    pytest.importorskip("sb3_contrib")
    from sb3_contrib import RecurrentPPO

    from zagi.policies import learned_algorithm

    out = tmp_path / "model"
    assert train_cli(out, tmp_path / "logs", ["run.algorithm=recurrent_ppo", "ppo.lstm_hidden_size=16"]) == 0
    assert learned_algorithm(out) == "recurrent_ppo"
    assert json.loads((out / "training.json").read_text())["config"]["algorithm"] == "recurrent_ppo"
    policy = load_learned(out)
    assert isinstance(policy.model, RecurrentPPO)
    assert policy.model.policy.lstm_actor.hidden_size == 16
    rng = np.random.default_rng(0)
    history = rng.normal(size=(20, 3, 23)).astype(np.float32)
    state, start = None, np.ones(3, dtype=bool)
    for obs in history:
        actions, state = policy.predict(obs, state=state, episode_start=start)
        start = np.zeros(3, dtype=bool)
    fresh, _ = policy.predict(history[-1], state=None, episode_start=np.ones(3, dtype=bool))
    assert actions.shape == (3, 3) and np.all(np.abs(actions) <= 1.0)
    assert not np.allclose(actions, fresh), "the LSTM state carries the earlier observations"
    again, _ = policy.predict(history[-1], state=state, episode_start=np.ones(3, dtype=bool))
    np.testing.assert_allclose(again, fresh, atol=1e-6)  # an episode start forgets them
    first = run_episodes(policy, [0, 1], {"start_distance": 150.0})
    second = run_episodes(policy, [0, 1], {"start_distance": 150.0})
    np.testing.assert_array_equal(first.returns, second.returns)


def test_an_unknown_algorithm_is_an_error_naming_it():
    with pytest.raises(ValueError, match=r"run\.algorithm must be one of ppo, recurrent_ppo, got 'sac'"):
        load_config(DEFAULT_CONFIG, ["run.algorithm=sac"])
    with pytest.raises(ValueError, match=r"ppo\.lstm_hidden_size must be an integer >= 1"):
        load_config(DEFAULT_CONFIG, ["ppo.lstm_hidden_size=0"])
