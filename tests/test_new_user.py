"""What a new user hit, command by command: every command names its plant and airframe and
the defaults agree; the SB3 adapter's README line works; a failed landing says why; the
sideslip limit is checked in the degrees typed; shipped models go by name from anywhere;
the shipped PPO's class is said; every option has a help text; no noise before an error
and no progress bar in a piped log."""

from __future__ import annotations

import argparse
import inspect
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

import zagi
from zagi import cli, policies, simulate

ROOT = Path(__file__).resolve().parents[1]


def _no_work(*args, **kwargs):
    raise AssertionError("the command started its work before checking its arguments")


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    return dict(parser._subparsers._group_actions[0].choices)


# -- 1. the plant is named, and the defaults agree -----------------------------------------
def test_fly_takes_the_plant_and_names_it_and_the_airframe(tmp_path, capsys):
    assert cli.main(["fly", "--out", str(tmp_path / "realistic")]) == 0
    text = capsys.readouterr().out
    assert "The zagi on the realistic plant" in text and "Autoland of the zagi on the realistic plant" in text
    assert "absolute deflection drag" in text
    assert cli.main(["fly", "--plant", "ideal", "--out", str(tmp_path / "ideal")]) == 0
    text = capsys.readouterr().out
    assert "The zagi on the ideal plant" in text and "Autoland of the zagi on the ideal plant" in text
    # The plants fly differently: the open-loop flights differ.
    assert (tmp_path / "realistic" / "flight.csv").read_text() != (tmp_path / "ideal" / "flight.csv").read_text()


def test_fly_lands_on_the_plant_it_names(monkeypatch, tmp_path, capsys):
    import zagi.demo

    seen = []
    real = simulate.run

    def spy(*args, **kwargs):
        seen.append((kwargs.get("plant"), kwargs.get("airframe")))
        return real(*args, **kwargs)

    monkeypatch.setattr(simulate, "run", spy)
    monkeypatch.setattr(zagi.demo, "LANDING_SEEDS", 1)
    assert cli.main(["fly", "--out", str(tmp_path)]) == 0
    assert seen and set(seen) == {("realistic", "zagi")}


def test_the_landing_commands_default_to_the_same_plant():
    parser = cli.build_parser()
    commands = _subparsers(parser)
    defaults = {name: commands[name].get_default("plant") for name in ("fly", "evaluate", "demo")}
    assert set(defaults.values()) == {"realistic"}, defaults
    # zagi simulate resolves its landing's plant to the same (None: not given).
    assert commands["simulate"].get_default("plant") is None
    assert "default realistic" in commands["simulate"]._option_string_actions["--plant"].help


def test_simulate_names_the_plant_and_airframe_on_every_line(tmp_path, capsys):
    assert cli.main(["simulate", "--scenario", "landing", "--controller", "pid", "--out", str(tmp_path)]) == 0
    line = capsys.readouterr().out.splitlines()[0]
    assert line.startswith("zagi ") and " realistic plant " in line
    assert json.loads((tmp_path / "landing_pid.json").read_text())["plant"] == "realistic"

    assert cli.main(["simulate", "--scenario", "straight", "--controller", "pid", "--plant", "realistic",
                     "--airframe", "x8", "--out", str(tmp_path)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("x8 ") and " ideal plant " in lines[0]
    assert "always fly the thesis' plant, ideal" in lines[1] and "--plant realistic applies to the landing only" in lines[1]
    assert json.loads((tmp_path / "x8_straight_pid.json").read_text())["plant"] == "ideal"


# -- 2. the SB3 adapter in the README -------------------------------------------------------
def _use_section() -> str:
    readme = (ROOT / "README.md").read_text()
    return readme[readme.index("## Use"):readme.index("## PID vs LQR")]


def test_the_readme_names_the_sb3_adapter_and_its_line_works():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO

    from zagi.vector import sb3_vec_env

    use = _use_section()
    assert "Gymnasium `VectorEnv`, not a stable-baselines3 `VecEnv`" in use
    match = re.search(r"`(from zagi\.vector import sb3_vec_env; PPO\(\"MlpPolicy\", sb3_vec_env\(16\)\))`", use)
    assert match, "the adapter's line is not in the README's Use section"
    # The signature the README quotes is the function's.
    assert "sb3_vec_env(num_envs=8, **kwargs)" in use
    params = inspect.signature(sb3_vec_env).parameters
    assert list(params)[0] == "num_envs" and params["num_envs"].default == 8
    namespace: dict = {"PPO": PPO}
    exec(match.group(1).replace("; ", "\nmodel = "), namespace)
    model = namespace["model"]
    assert model.n_envs == 16
    model.env.close()


# -- 3. a failed landing says why ------------------------------------------------------------
def test_simulate_prints_the_reason_of_a_failed_landing(tmp_path, capsys):
    # The thesis' plant, light turbulence, 4 m/s crosswind, seed 1: the PID lands off the strip.
    assert cli.main(["simulate", "--scenario", "landing", "--controller", "pid", "--plant", "ideal", "--turbulence",
                     "light", "--crosswind", "4", "--seed", "1", "--out", str(tmp_path)]) == 0
    line = capsys.readouterr().out.splitlines()[0]
    verdict = json.loads((tmp_path / "landing_pid.json").read_text())["landing"]["verdict"]
    assert verdict["outcome"] == "fail" and verdict["reason"] == "off_strip"
    assert line.endswith("fail (off_strip)"), line


def test_simulate_says_how_a_landing_without_touchdown_ended(tmp_path, capsys):
    # The realistic plant in light turbulence: the episode ends past the sideslip limit.
    assert cli.main(["simulate", "--scenario", "landing", "--controller", "pid", "--turbulence", "light",
                     "--crosswind", "4", "--seed", "1", "--out", str(tmp_path)]) == 0
    line = capsys.readouterr().out.splitlines()[0]
    report = json.loads((tmp_path / "landing_pid.json").read_text())
    assert report["landing"] is None and report["end"] == {"outcome": "crash", "reason": "sideslip"}
    assert line.endswith("no touchdown: crash (sideslip)"), line


def test_a_success_prints_its_outcome_alone():
    report = {"airframe": "zagi", "plant": "realistic", "metrics": {"altitude_rms": 0.1, "airspeed_rms": 0.2, "path_rms": 0.3},
              "landing": {"touchdown": {"sink_rate": 0.3, "along_track": 1.0, "lateral": 0.1, "roll": 0.0},
                          "verdict": {"outcome": "good", "reason": "good"}}}
    assert cli._simulation_line("landing", "pid", report).endswith("roll +0.0 deg: good")


# -- 4. the sideslip limit in the degrees typed ------------------------------------------------
@pytest.mark.parametrize("command", ["evaluate", "demo"])
@pytest.mark.parametrize("value", ["200", "-5", "0.5", "90.5"])
def test_a_sideslip_limit_outside_1_to_90_deg_is_quoted_as_typed(command, value, tmp_path, capsys, monkeypatch):
    import zagi.evaluate

    monkeypatch.setattr(zagi.evaluate, "evaluate", _no_work)
    rc = cli.main([command, "--sideslip-limit", value, "--no-progress", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 2
    assert f"--sideslip-limit: {value} deg is outside 1 to 90 deg (0: none)" in err.strip().splitlines()[-1]
    assert "rad" not in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("value, limit", [("0", False), ("1", 0.017453292519943295), ("25", 0.4363323129985824),
                                          ("90", 1.5707963267948966)])
def test_a_sideslip_limit_inside_the_range_reaches_the_env(value, limit, tmp_path, monkeypatch):
    import zagi.evaluate

    seen = {}
    monkeypatch.setattr(zagi.evaluate, "evaluate", lambda out, **kw: seen.update(kw) or {})
    monkeypatch.setattr(zagi.evaluate, "markdown_table", lambda doc: "")
    assert cli.main(["evaluate", "--policies", "pid", "--sideslip-limit", value, "--no-progress",
                     "--out", str(tmp_path)]) == 0
    assert seen["sideslip_limit"] == pytest.approx(limit) if limit else seen["sideslip_limit"] is False


# -- 5. shipped models by name -----------------------------------------------------------------
def test_the_shipped_models_have_names():
    names = policies.shipped_models()
    assert list(names) == ["ppo_ideal_zagi_landing", "ppo_x8_landing", "ppo_zagi_landing", "residual_lqr_zagi_landing"]
    assert names["ppo_zagi_landing"] == policies.SHIPPED_MODEL
    assert names["ppo_x8_landing"] == policies.SHIPPED_X8
    assert names["ppo_ideal_zagi_landing"] == policies.SHIPPED_IDEAL
    assert names["residual_lqr_zagi_landing"] == policies.SHIPPED_RESIDUAL


def test_model_names_work_outside_the_checkout(tmp_path, monkeypatch, capsys):
    import zagi.evaluate
    import zagi.train

    monkeypatch.chdir(tmp_path)  # no python/zagi/data here
    seen = {}
    monkeypatch.setattr(zagi.evaluate, "evaluate", lambda out, **kw: seen.update(kw) or {})
    monkeypatch.setattr(zagi.evaluate, "markdown_table", lambda doc: "")
    assert cli.main(["evaluate", "--policies", "ppo,residual", "--model", "ppo_ideal_zagi_landing", "--residual-model",
                     "residual_lqr_zagi_landing", "--no-progress", "--out", "out"]) == 0
    assert seen["model"] == policies.SHIPPED_IDEAL and seen["residual_model"] == policies.SHIPPED_RESIDUAL
    # A path still works; ./NAME is a path.
    assert cli.main(["evaluate", "--policies", "ppo", "--model", str(policies.SHIPPED_MODEL), "--no-progress",
                     "--out", "out"]) == 0
    assert seen["model"] == policies.SHIPPED_MODEL
    with pytest.raises(ValueError, match="not a shipped model's name"):
        policies.model_folder("./ppo_zagi_landing")

    started = {}
    monkeypatch.setattr(zagi.train, "train", lambda config, out, **kw: started.update(kw) or _no_work())
    with pytest.raises(AssertionError):
        cli.main(["train", "--init", "ppo_zagi_landing", "--out", "t"])
    assert started["init"] == policies.SHIPPED_MODEL


@pytest.mark.parametrize("option", ["--model", "--residual-model"])
def test_an_unknown_model_name_lists_the_shipped_names(option, tmp_path, capsys):
    policy = "ppo" if option == "--model" else "residual"
    rc = cli.main(["evaluate", "--policies", policy, option, "ppo_zagi", "--no-progress", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1
    assert err.startswith(f"zagi evaluate: error: {option}: ") and "'ppo_zagi'" in err
    assert all(name in err for name in policies.shipped_models())


def test_the_help_lists_the_shipped_names():
    commands = _subparsers(cli.build_parser())
    for command, option in (("evaluate", "--model"), ("evaluate", "--residual-model"), ("demo", "--model"),
                            ("train", "--init")):
        text = commands[command]._option_string_actions[option].help
        assert all(name in text for name in policies.shipped_models()), (command, option, text)
    from zagi import ablation

    assert all(name in ablation.build_parser()._option_string_actions["--model"].help for name in policies.shipped_models())


def test_the_ablation_takes_a_shipped_name():
    from zagi import ablation

    args = ablation.build_parser().parse_args(["--model", "old=ppo_ideal_zagi_landing"])
    assert args.model == [("old", policies.SHIPPED_IDEAL)]
    with pytest.raises(SystemExit):
        ablation.build_parser().parse_args(["--model", "old=ppo_nothing"])


# -- 6. the shipped PPO's class ------------------------------------------------------------------
def test_the_shipped_ppo_is_said_to_load_as_a_residual_policy_on_hold():
    pytest.importorskip("stable_baselines3")
    policy = policies.load_learned(policies.SHIPPED_MODEL)
    assert isinstance(policy, policies.ResidualPolicy) and isinstance(policy.reference, policies.HoldPolicy)
    for doc in (policies.__doc__, policies.load_learned.__doc__):
        flat = " ".join(doc.split())
        assert "SHIPPED_MODEL" in flat and "ResidualPolicy" in flat and "HoldPolicy" in flat, flat
    assert "``load_learned(SHIPPED_MODEL)`` gives a :class:`ResidualPolicy`" in " ".join(policies.__doc__.split())
    # and the ideal-plant model is the one plain PpoPolicy
    assert isinstance(policies.load_learned(policies.SHIPPED_IDEAL), policies.PpoPolicy)


# -- 7. the help texts ---------------------------------------------------------------------------
def _parsers() -> dict[str, argparse.ArgumentParser]:
    from zagi import ablation, airframe_report, anatomy, envelope, headline, lq_bound, results

    found = {f"zagi {name}": sub for name, sub in _subparsers(cli.build_parser()).items()}
    for module in (ablation, airframe_report, anatomy, envelope, headline, lq_bound, results):
        found[f"python -m {module.__name__}"] = module.build_parser()
    return found


def test_every_option_has_a_help_text():
    missing = [(name, action.option_strings or action.dest)
               for name, parser in _parsers().items() for action in parser._actions
               if not (action.help and action.help.strip())]
    assert not missing, missing


def test_every_module_with_a_parser_is_checked():
    # The modules that run as ``python -m zagi.<module>`` with argparse: all in _parsers().
    package = ROOT / "python" / "zagi"
    runnable = {p.stem for p in package.glob("*.py") if "__main__" in p.read_text() and "argparse" in p.read_text()}
    assert {f"python -m zagi.{stem}" for stem in runnable - {"cli"}} == {name for name in _parsers() if name.startswith("python")}


def test_the_ablation_help_gives_its_whole_description():
    out = subprocess.run([sys.executable, "-m", "zagi.ablation", "--help"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    text = " ".join(out.stdout.split())
    assert ("python -m zagi.ablation: what each item of the realistic plant does to each policy; --robustness: what "
            "the realistic plant's imperfections (a transport delay, typical sensors) do to the shipped learned "
            "policies and the autopilots.") in text
    assert "--episodes EPISODES episodes per line" in text


# -- 8. no noise -------------------------------------------------------------------------------------
def test_train_checks_init_before_printing_anything(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    # 1000 steps are not whole rollouts of the shipped config: the rounding notice would print.
    rc = cli.main(["train", "--init", "/nonexistent", "--set", "run.total_timesteps=1000", "--out", "o"])
    captured = capsys.readouterr()
    assert rc == 2 and captured.out == ""
    assert captured.err.startswith("zagi train: error: --init: no trained PPO model at /nonexistent")
    assert not (tmp_path / "o").exists()


def test_the_train_function_checks_init_before_its_notice(tmp_path, capsys):
    pytest.importorskip("stable_baselines3")
    from zagi import train

    config = train.load_config(train.DEFAULT_CONFIG, ["run.total_timesteps=1000"])
    assert train.whole_rollouts(config) != config.total_timesteps
    with pytest.raises(ValueError, match="init: no trained PPO model"):
        train.train(config, tmp_path / "o", init=tmp_path / "nothing")
    assert capsys.readouterr().out == ""
    assert not (tmp_path / "o").exists()


def test_evaluate_draws_no_bar_into_a_piped_log(tmp_path, capsys):
    # capsys: stdout and stderr are not terminals, as in a piped log.
    assert cli.main(["evaluate", "--policies", "pid", "--episodes", "2", "--turbulence", "none", "--crosswind", "0",
                     "--trajectories", "0", "--out", str(tmp_path)]) == 0
    err = capsys.readouterr().err
    assert "evaluate:" not in err and "ep/s" not in err and "it/s" not in err, err


class _Terminal:
    """A stream that says it is a terminal."""

    def __init__(self, stream):
        self.stream = stream

    def isatty(self):
        return True

    def write(self, text):
        return self.stream.write(text)

    def flush(self):
        self.stream.flush()


def test_progress_only_on_a_terminal(monkeypatch):
    args = argparse.Namespace(no_progress=False)
    assert cli.show_progress(args) is False  # pytest's captured streams
    monkeypatch.setattr(sys, "stdout", _Terminal(sys.stdout))
    assert cli.show_progress(args) is False  # stderr, the bar's stream, is not a terminal
    monkeypatch.setattr(sys, "stderr", _Terminal(sys.stderr))
    assert cli.show_progress(args) is True
    assert cli.show_progress(argparse.Namespace(no_progress=True)) is False


@pytest.mark.parametrize("command", ["train", "sweep", "evaluate", "demo"])
def test_no_command_asks_for_a_bar_in_a_piped_log(command, tmp_path, monkeypatch):
    import zagi.evaluate
    import zagi.train

    seen = {}

    def record(*args, **kwargs):
        seen["progress"] = kwargs["progress"]
        raise KeyboardInterrupt  # stop there

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(zagi.train, "train", record)
    monkeypatch.setattr(zagi.evaluate, "evaluate", record)
    if command == "sweep":
        pytest.importorskip("ray")
        from zagi import sweep

        monkeypatch.setattr(sweep, "run_sweep", record)
        config = ROOT / "agents" / "sweep.toml"
        argv = ["sweep", "--config", str(config), "--out", "s"]
        from zagi import distributed

        monkeypatch.setattr(distributed, "check_ray", lambda *a: None)
    else:
        argv = {"train": ["train", "--out", "t"], "evaluate": ["evaluate", "--policies", "pid", "--out", "e"],
                "demo": ["demo", "--policies", "pid", "--airframe", "zagi", "--out", "d"]}[command]
    with pytest.raises(KeyboardInterrupt):
        cli.main(argv)
    assert seen["progress"] is False
