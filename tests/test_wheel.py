"""The wheel works on its own: built with maturin, installed into a fresh virtual environment
and run from outside the checkout, it has the shipped model and config (package data) and
its console script evaluates and trains.

The build compiles the Rust core in the repository's ``target/`` (incremental, so a second
run is quick) and writes the wheel to a temporary folder; nothing else in the tree changes.
"""

import json
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytest.importorskip("maturin")
pytest.importorskip("stable_baselines3")
if shutil.which("cargo") is None:
    pytest.skip("no cargo to build the wheel", allow_module_level=True)

# Run in the fresh venv, from a folder outside the checkout.
SNIPPET = """
import json, sys
import gymnasium as gym
import numpy as np
import zagi, zagi.policies, zagi.train
env = gym.make("ZagiLanding-v0")
obs, _ = env.reset(seed=0)
obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
for folder in zagi.policies.SHIPPED_PPO.values():
    assert folder.is_dir(), folder
for folder in (*zagi.policies.SHIPPED_PPO.values(), zagi.policies.SHIPPED_RESIDUAL, zagi.policies.SHIPPED_IDEAL):
    policy = zagi.policies.load_learned(folder)
    action, _ = policy.predict(obs)
    assert action.shape == (3,) and np.isfinite(action).all()
shipped = (zagi.policies.SHIPPED_MODEL, zagi.policies.SHIPPED_RESIDUAL, zagi.policies.SHIPPED_IDEAL)
kinds = [[type(p).__name__, type(getattr(p, "reference", None)).__name__] for p in map(zagi.policies.load_learned, shipped)]
print(json.dumps({"file": zagi.__file__, "model": str(zagi.policies.SHIPPED_MODEL),
                  "residual": str(zagi.policies.SHIPPED_RESIDUAL), "kinds": kinds,
                  "config": str(zagi.train.DEFAULT_CONFIG), "path": sys.path}))
"""


def run(args, **kwargs):
    out = subprocess.run([str(a) for a in args], capture_output=True, text=True, **kwargs)
    assert out.returncode == 0, f"{args}\n{out.stdout[-3000:]}\n{out.stderr[-3000:]}"
    return out


@pytest.fixture(scope="module")
def venv(tmp_path_factory):
    """A fresh venv with the wheel installed; the test venv's dependencies visible behind it."""
    tmp = tmp_path_factory.mktemp("wheel")
    # This interpreter, as `maturin develop` and the Makefile's clippy use: the same PYO3_PYTHON
    # keeps cargo's cached pyo3 build valid for them.
    run([sys.executable, "-m", "maturin", "build", "--release", "--interpreter", sys.executable, "--out", tmp / "dist"],
        cwd=ROOT, timeout=1800)
    (wheel,) = (tmp / "dist").glob("zagi-*.whl")
    env = tmp / "venv"
    run([sys.executable, "-m", "venv", "--system-site-packages", env])
    python = env / "bin" / "python"
    site = Path(run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"]).stdout.strip())
    # --system-site-packages shows the base interpreter's packages, not this test venv's (numpy,
    # gymnasium, torch, SB3): a .pth line appends that folder after the new venv's own
    # site-packages. A folder named in a .pth has its own .pth files skipped, so the editable
    # install's path to python/ does not come along.
    (site / "test-deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    run([python, "-m", "pip", "install", "--no-deps", "--force-reinstall", "--no-index",
         "--disable-pip-version-check", "--quiet", wheel])
    return tmp, env


def test_the_installed_wheel_has_its_model_and_config(venv):
    tmp, env = venv
    out = run([env / "bin" / "python", "-c", SNIPPET], cwd=tmp)
    found = json.loads(out.stdout.strip().splitlines()[-1])
    # The wheel's copy, not the checkout's python/zagi.
    for key in ("file", "model", "residual", "config"):
        assert Path(found[key]).resolve().is_relative_to(env.resolve()), (key, found[key])
    assert str(ROOT / "python") not in found["path"]
    assert Path(found["model"], "model.zip").is_file() and Path(found["config"]).is_file()
    # The rate-limited PPO (on the previous action), the residual on the LQR, the ideal-plant PPO.
    assert found["kinds"] == [["ResidualPolicy", "HoldPolicy"], ["ResidualPolicy", "LqrPolicy"], ["PpoPolicy", "NoneType"]]


def test_the_console_script_evaluates_and_trains(venv):
    tmp, env = venv
    zagi = env / "bin" / "zagi"
    assert run([zagi, "--version"], cwd=tmp).stdout.strip() == "zagi 0.1.0"
    run([zagi, "evaluate", "--episodes", "2", "--policies", "pid,ppo", "--turbulence", "none", "--crosswind", "0",
         "--out", tmp / "ev", "--no-progress"], cwd=tmp)
    results = json.loads((tmp / "ev" / "results.json").read_text())
    assert results["model"]["path"] == "zagi/data/ppo_zagi_landing" and results["policies"] == ["pid", "ppo"]
    # The default config is the wheel's; one rollout of 4 envs x 256 steps.
    tiny = ["run.total_timesteps=1024", "vec.n_envs=4", "ppo.n_steps=256", "ppo.batch_size=256", "ppo.n_epochs=1",
            "eval.freq=1024", "eval.episodes=2", "checkpoint.freq=1024", "env.start_distance=150.0"]
    sets = [a for text in tiny for a in ("--set", text)]
    run([zagi, "train", *sets, "--out", tmp / "model", "--logs", tmp / "logs", "--no-progress", "--quiet"], cwd=tmp)
    assert json.loads((tmp / "model" / "training.json").read_text())["timesteps"] == 1024
