"""Ray: ``zagi evaluate --ray`` gives the local run's files, ``zagi sweep`` runs Tune trials of
``zagi train`` (failures reported, finished trials skipped on resume), RLlib trains PPO on
ZagiLanding-v0, and bad addresses or sweep entries are errors naming them.

One local Ray for the module (two CPUs, no dashboard, on 127.0.0.1), stopped at its end: the
in-process calls use it as it is, the command-line run in a subprocess connects to it by
address as to a cluster.
"""

import importlib.util
import json
import math
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

# Ray on the loopback address only: it otherwise resolves 127.0.0.1 to the machine's network
# address for every node address it hands out (set before Ray is imported; the subprocess
# driver inherits it).
os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"
os.environ["RAY_USAGE_STATS_ENABLED"] = "0"  # no report to Ray's makers

pytest.importorskip("ray")
pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")

from zagi import cli, evaluate, sweep  # noqa: E402
from zagi.distributed import blocks, check_address, merge_episodes  # noqa: E402

from conftest import TINY  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
OUTPUTS = ("results.json", "results.md", "episodes.csv", "touchdowns.png", "sink_rate.png", "success_rate.png",
           "trajectories.png")


@pytest.fixture(scope="module")
def ray_address():
    """A local Ray of two CPUs for the module's tests: its GCS address."""
    import ray

    ray.init(num_cpus=2, include_dashboard=False, _node_ip_address="127.0.0.1", logging_level="WARNING",
             log_to_driver=False)
    try:
        yield ray.get_runtime_context().gcs_address
    finally:
        ray.shutdown()


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


# -- zagi evaluate --ray ----------------------------------------------------------------------
GRID = ["--policies", "pid,lqr", "--turbulence", "light", "--crosswind", "0,4", "--episodes", "6", "--seed", "3",
        "--trajectories", "3", "--no-progress"]


def test_distributed_evaluation_writes_the_local_files(ray_address, tmp_path):
    local, distributed = tmp_path / "local", tmp_path / "ray"
    assert cli.main(["evaluate", *GRID, "--out", str(local)]) == 0
    # A separate driver that connects by address, as to a cluster: blocks of 2 episodes, so
    # each (cell, policy) is 3 tasks and the 3 kept trajectories span two of them.
    run = subprocess.run([sys.executable, "-m", "zagi.cli", "evaluate", *GRID, "--ray", ray_address, "--block", "2",
                          "--out", str(distributed)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    for name in OUTPUTS:
        assert (distributed / name).read_bytes() == (local / name).read_bytes(), name


def test_ppo_blocks_give_the_local_episodes(ray_address, tiny_model, tmp_path):
    # In-process (the module's Ray as it is), PPO too: its blocks act on batches padded to the grid's.
    kwargs = dict(policies=["ppo"], turbulence=["none"], crosswinds=[4.0], episodes=5, seed=11, model=tiny_model,
                  tracks=2, progress=False)
    local = evaluate.evaluate(tmp_path / "local", **kwargs)
    distributed = evaluate.evaluate(tmp_path / "ray", **kwargs, ray="", block=2)
    assert distributed == local
    for name in ("results.json", "episodes.csv"):
        assert (tmp_path / "ray" / name).read_bytes() == (tmp_path / "local" / name).read_bytes(), name


def test_blocks_and_their_merge():
    assert blocks(6, 4) == [(0, 4), (4, 6)] and blocks(3, 5) == [(0, 3)] and blocks(4, 1) == [(0, 1), (1, 2), (2, 3), (3, 4)]
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="block"):
            blocks(4, bad)
    from zagi.policies import PidPolicy
    from zagi.rollout import Cell, cell_kwargs, run_episodes

    kw = cell_kwargs(Cell("light", 2.0))
    whole = run_episodes(PidPolicy(**kw), [5, 6, 7], kw, tracks=2)
    parts = merge_episodes([run_episodes(PidPolicy(**kw), [5], kw, tracks=1),
                            run_episodes(PidPolicy(**kw), [6, 7], kw, tracks=1)])
    assert parts.seeds == whole.seeds and parts.steps.tolist() == whole.steps.tolist()
    assert parts.returns.tobytes() == whole.returns.tobytes() and parts.end["outcome"].tolist() == whole.end["outcome"].tolist()
    assert len(parts.tracks) == 2 and all((a == b).all() for a, b in zip(parts.tracks, whole.tracks))


@pytest.mark.parametrize("address", ["127.0.0.1:{port}", "ray://127.0.0.1:{port}"])
def test_an_unreachable_address_fails_fast_naming_ray(address, tmp_path, capsys):
    address = address.format(port=free_port())
    start = time.perf_counter()
    rc = cli.main(["evaluate", *GRID, "--ray", address, "--out", str(tmp_path / "out")])
    assert rc == 2 and time.perf_counter() - start < 10
    err = capsys.readouterr().err.strip()
    assert err.startswith("zagi evaluate: error: ray: cannot reach") and address in err, err
    assert not (tmp_path / "out").exists()  # refused before any work


@pytest.mark.parametrize("flags, name", [(["--ray", "nohost"], "ray"), (["--ray", "host:99999"], "ray"),
                                         (["--block", "2"], "block"), (["--ray", "", "--block", "0"], "block")])
def test_bad_ray_options_are_named(flags, name, tmp_path, capsys):
    rc = cli.main(["evaluate", *GRID, *flags, "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 2 and f"error: {name}:" in err, err


def test_check_address_passes_a_listening_port_and_what_ray_resolves():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        check_address(f"127.0.0.1:{s.getsockname()[1]}")
    for address in (None, "", "auto", "local"):
        check_address(address)


# -- zagi sweep -------------------------------------------------------------------------------
def write_sweep(path: Path, out: Path, grid: str = '"ppo.n_epochs" = [2]', extra: str = "") -> Path:
    entries = dict(t.split("=", 1) for t in TINY)
    entries["run.total_timesteps"] = "3072"  # three rollouts of 4 envs x 256 steps
    del entries["ppo.n_epochs"]
    fixed = "\n".join(f'"{k}" = {v}' for k, v in entries.items())
    path.write_text(f'[sweep]\nout = "{out}"\nseeds = [1, 2]\n{extra}\n[set]\n{fixed}\n\n[grid]\n{grid}\n')
    return path


def test_a_sweep_reports_its_failures_and_resumes(ray_address, tmp_path, capsys):
    out = tmp_path / "sweep"
    config = write_sweep(tmp_path / "tiny.toml", out)
    loaded = sweep.load_sweep(config)
    names = [t.name for t in loaded.trials]
    assert names == ["ppo.n_epochs=2_seed=1", "ppo.n_epochs=2_seed=2"]
    # The second trial cannot make its folder: a file is in the way.
    (out / "trials").mkdir(parents=True)
    (out / "trials" / names[1]).write_text("in the way")
    assert cli.main(["sweep", "--config", str(config), "--no-progress"]) == 1
    err = capsys.readouterr().err
    assert "1 of 2 trials failed" in err and names[1] in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["finished"] == 1 and summary["ran"] == names and summary["skipped"] == []
    [failed] = summary["failed"]
    assert failed["trial"] == names[1] and failed["seed"] == 2 and failed["error"], failed
    assert names[1] in (out / "summary.md").read_text()
    first = out / "trials" / names[0]
    record = json.loads((first / "training.json").read_text())
    assert record["timesteps"] == 3072 and record["config"]["seed"] == 1 and record["config"]["n_epochs"] == 2
    # The recorded command is a plain `zagi train` that repeats the trial.
    assert record["command"].startswith("zagi train --config") and "--set run.seed=1" in record["command"]
    finished_at = (first / "training.json").stat().st_mtime_ns

    # Resumed: the finished trial is skipped, the failed one runs again.
    (out / "trials" / names[1]).unlink()
    assert cli.main(["sweep", "--config", str(config), "--no-progress"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["skipped"] == [names[0]] and summary["ran"] == [names[1]] and summary["failed"] == []
    assert (first / "training.json").stat().st_mtime_ns == finished_at
    [c] = summary["configs"]
    assert c["finished"] == 2 and c["grid"] == {"ppo.n_epochs": 2}
    finals = {}
    for name, seed in zip(names, (1, 2)):
        folder = out / "trials" / name
        assert (folder / "learning_curve.csv").is_file() and (folder / "model.zip").is_file()
        finals[str(seed)] = json.loads((folder / "training.json").read_text())["final_eval"]["success_rate"]
    assert c["final_success"]["per_seed"] == finals
    # Two seeds: the IQM is their mean, the bootstrap interval within their range.
    assert c["final_success"]["iqm"] == pytest.approx(sum(finals.values()) / 2)
    lo, hi = c["final_success"]["ci95"]
    assert min(finals.values()) <= lo <= c["final_success"]["iqm"] <= hi <= max(finals.values())
    assert c["curve"]["timesteps"] == [0.0, 1024.0, 2048.0, 3072.0]
    assert (out / "curves.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    table = (out / "summary.md").read_text()
    assert "ppo.n_epochs=2" in table and "IQM" in table and "Failed" not in table

    # Resumed once more: nothing to run, so no Ray is needed; the summary is the same.
    before = (out / "summary.md").read_text()
    assert sweep.run_sweep(sweep.load_sweep(config), address="127.0.0.1:1")["ran"] == []
    assert (out / "summary.md").read_text() == before
    # A changed sweep into the same folder is refused, not mixed with the old trials.
    assert cli.main(["sweep", "--config", str(config), "--set", "run.total_timesteps=4096"]) == 2
    err = capsys.readouterr().err
    assert "error: out:" in err and "total_timesteps" in err and names[0] in err


@pytest.mark.parametrize(
    "grid, extra, name",
    [
        ('"ppo.learnin_rate" = [1e-4]', "", "ppo.learnin_rate"),
        ("[grid.ppo]\nlearnin_rate = [1e-4]", "", "ppo.learnin_rate"),
        ('"tune.learning_rate" = [1e-4]', "", "tune"),
        ('"ppo.learning_rate" = [-1.0]', "", "ppo.learning_rate"),
        ('"ppo.learning_rate" = 1e-4', "", "ppo.learning_rate"),
        ('"run.seed" = [1, 2]', "", "run.seed"),
        ('"learning_rate" = [1e-4]', "", "learning_rate"),
        ("", "cpus = 2", "sweep.cpus"),
        ("", "cpus_per_trial = -1", "sweep.cpus_per_trial"),
    ],
)
def test_a_bad_sweep_entry_is_a_value_error_naming_it(grid, extra, name, tmp_path):
    config = write_sweep(tmp_path / "bad.toml", tmp_path / "out", grid=grid, extra=extra)
    with pytest.raises(ValueError, match=name.replace(".", r"\.")):
        sweep.load_sweep(config)


def test_the_sweep_command_names_a_bad_entry(tmp_path, capsys):
    config = write_sweep(tmp_path / "bad.toml", tmp_path / "out", grid='"ppo.learnin_rate" = [1e-4]')
    assert cli.main(["sweep", "--config", str(config)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("zagi sweep: error: ") and "ppo.learnin_rate" in err
    assert cli.main(["sweep", "--config", str(config), "--set", "ppo.learnin_rate=1"]) == 2
    assert "ppo.learnin_rate" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_the_shipped_sweep_loads():
    loaded = sweep.load_sweep(ROOT / "agents" / "sweep.toml")
    assert len(loaded.trials) == len(loaded.seeds) * 2 and loaded.train_config.name == "ppo.toml"
    assert {t.config.learning_rate for t in loaded.trials} == {1e-4, 3e-4}
    assert {t.config.seed for t in loaded.trials} == set(loaded.seeds)


# -- RLlib ------------------------------------------------------------------------------------
def test_the_rllib_example_trains_two_iterations(ray_address, tmp_path, monkeypatch):
    import ray.tune.trainable.trainable as trainable

    # An algorithm outside Tune keeps its logs in ~/ray_results; here, in the test's folder.
    monkeypatch.setattr(trainable, "DEFAULT_STORAGE_PATH", str(tmp_path))
    spec = importlib.util.spec_from_file_location("rllib_ppo", ROOT / "agents" / "rllib_ppo.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    # Two env runners build ZagiLanding-v0 by name; tiny batches (short approaches).
    rows = example.train(2, env_runners=2, batch=128, minibatch=64, epochs=1, fragment=64, hidden=(32, 32),
                         env_config={"start_distance": 150.0}, verbose=False)
    assert [r["iteration"] for r in rows] == [1, 2]
    assert rows[-1]["env_steps"] >= 256
    assert list(tmp_path.iterdir())  # its logs went here


def test_a_sweep_scores_each_seed_on_the_cells_and_names_the_median(ray_address, tmp_path):
    """Plain and residual PPO, two seeds each: every kept model flies the [cells] grid; each
    cell's IQM across seeds lies within the seeds' rates, and the median seed is one of them."""
    out = tmp_path / "sweep"
    cells = '[cells]\nturbulence = ["none"]\ncrosswind = [4.0]\nepisodes = 3\n'
    config = write_sweep(tmp_path / "cells.toml", out, grid='"run.policy" = ["ppo", "residual:lqr"]')
    config.write_text(config.read_text() + "\n" + cells)
    assert cli.main(["sweep", "--config", str(config), "--no-progress"]) == 0
    summary = json.loads((out / "cells.json").read_text())
    assert summary["episodes_per_cell"] == 3 and [c["policy"] for c in summary["configs"]] == ["ppo", "residual:lqr"]
    for c in summary["configs"]:
        [(cell, stats)] = c["cells"].items()
        assert cell == "none + 4 m/s" and set(stats["per_seed"]) == {"1", "2"}
        rates = list(stats["per_seed"].values())
        assert min(rates) <= stats["iqm"] <= max(rates)
        assert c["median_seed"] in (1, 2)
        trial = out / "trials" / c["median_trial"]
        grid = json.loads((trial / "cells" / "results.json").read_text())
        assert grid["policies"] == ["ppo" if c["policy"] == "ppo" else "residual"]
        assert grid["cells"][0]["policies"][grid["policies"][0]]["success_rate"] == stats["per_seed"][str(c["median_seed"])]
    assert "median seed" in (out / "cells.md").read_text()
    # The cells flew the realistic preset's limit, recorded as its angle as zagi evaluate does.
    assert summary["sideslip_limit"] == pytest.approx(math.radians(25.0))
    assert grid["conditions"]["plant"]["sideslip_limit"] == summary["sideslip_limit"]
    assert "episodes ended past 25° of sideslip" in (out / "cells.md").read_text()


@pytest.mark.parametrize("cells, name", [
    ('turbulence = ["stormy"]', "cells.turbulence"),
    ("crosswind = [-1.0]", "cells.crosswind"),
    ("episodes = 0", "cells.episodes"),
    ('plant = "paper"', "cells.plant"),
    ("runs = 3", "cells.runs"),
])
def test_a_bad_cells_entry_is_named(cells, name, tmp_path):
    config = write_sweep(tmp_path / "bad.toml", tmp_path / "out")
    config.write_text(config.read_text() + f"\n[cells]\n{cells}\n")
    with pytest.raises(ValueError, match=name.replace(".", r"\.")):
        sweep.load_sweep(config)


def test_a_trial_trained_before_a_field_was_added_is_still_finished(tmp_path):
    """A finished trial's record without a field added to the config since
    (zagi.train.ADDED_FIELDS) matches at that field's old value, and only there."""
    from dataclasses import asdict

    from zagi.train import ADDED_FIELDS

    loaded = sweep.load_sweep(write_sweep(tmp_path / "old.toml", tmp_path / "out"))
    trial = loaded.trials[0]
    folder = loaded.folder(trial)
    folder.mkdir(parents=True)
    record = json.loads(json.dumps(asdict(trial.config)))
    for name in ADDED_FIELDS:
        del record[name]
    (folder / "training.json").write_text(json.dumps({"config": record}))
    assert loaded.finished(trial)
    # The same trial asked for with the field at another value: trained differently.
    changed = sweep.load_sweep(tmp_path / "old.toml", overrides=["ppo.log_std_floor=-1.0"])
    assert changed.trials[0].name == trial.name
    with pytest.raises(ValueError, match="log_std_floor"):
        changed.finished(changed.trials[0])
