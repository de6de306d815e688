"""The ``zagi`` command line: bad input is a one-line usage error (exit code 2) naming the
argument, never a traceback; output folders are checked before any work; the commands'
names and the version."""

import math
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import zagi
from zagi import cli

ROOT = Path(__file__).resolve().parents[1]
U64_MAX = 2**64 - 1


def run_cli(args, capsys):
    """``cli.main(args)``: its exit status and stderr (argparse's SystemExit counts as one)."""
    try:
        rc = cli.main(list(args))
    except SystemExit as e:  # what main() must not let out, but a test should still see
        rc = e.code
    return rc, capsys.readouterr().err


def assert_usage_error(rc, err, name):
    """Exit code 2 and a last stderr line ``zagi ...: error: ...`` naming ``name``."""
    assert rc == 2, err
    assert "Traceback" not in err
    last = err.strip().splitlines()[-1]
    assert last.startswith("zagi") and ": error: " in last and name in last, err


# -- 1. the core's ValueErrors and non-finite floats ----------------------------------------
@pytest.mark.parametrize(
    "args, name",
    [
        (["simulate", "--scenario", "landing", "--controller", "pid", "--crosswind", "1e9"], "crosswind"),
        (["simulate", "--scenario", "landing", "--controller", "pid", "--crosswind", "-9"], "crosswind"),
        (["trim", "--va", "-5"], "va"),
        (["trim", "--va", "13", "--radius", "1"], "radius"),
        (["trim", "--va", "13", "--model", "point_mass_2d", "--modes"], "modes"),
    ],
)
def test_core_value_errors_are_one_line_usage_errors(args, name, tmp_path, capsys):
    if args[0] == "simulate":
        args = [*args, "--out", str(tmp_path)]
    rc, err = run_cli(args, capsys)
    assert_usage_error(rc, err, name)
    assert len(err.strip().splitlines()) == 1, err
    assert err.startswith(f"zagi {args[0]}: error: "), err


@pytest.mark.parametrize("value", ["nan", "inf", "-inf", "NaN", "1e999"])
@pytest.mark.parametrize(
    "args, option",
    [
        (["simulate", "--scenario", "landing", "--controller", "pid"], "--crosswind"),
        (["trim"], "--va"),
        (["trim", "--va", "13"], "--gamma"),
        (["trim", "--va", "13"], "--radius"),
    ],
)
def test_non_finite_floats_are_refused_by_the_parser(args, option, value, tmp_path, capsys):
    extra = ["--out", str(tmp_path)] if args[0] == "simulate" else []
    # --option=value: argparse reads a bare -inf as an option
    rc, err = run_cli([*args, f"{option}={value}", *extra], capsys)
    assert_usage_error(rc, err, f"argument {option}")
    assert "finite" in err


# -- 2. seeds ---------------------------------------------------------------------------------
SEED_COMMANDS = [
    ["simulate", "--scenario", "landing", "--controller", "pid"],
    ["fly"],
    ["demo", "--no-progress"],
    ["evaluate", "--no-progress"],
]


@pytest.mark.parametrize("seed", ["-1", str(2**64), str(2**70), "1.5", "one"])
@pytest.mark.parametrize("command", SEED_COMMANDS, ids=lambda c: c[0])
def test_seeds_outside_u64_are_usage_errors(command, seed, tmp_path, capsys):
    rc, err = run_cli([*command, "--seed", seed, "--out", str(tmp_path / "out")], capsys)
    assert_usage_error(rc, err, "argument --seed")
    assert "2**64 - 1" in err
    assert not (tmp_path / "out").exists()  # refused before any work


def test_seeds_that_run_past_u64_are_named(tmp_path, capsys):
    # The fly command's landing table flies seeds seed ... seed + 9; evaluate seed ... seed + n - 1.
    rc, err = run_cli(["fly", "--seed", str(U64_MAX), "--out", str(tmp_path)], capsys)
    assert_usage_error(rc, err, "seed")
    rc, err = run_cli(["evaluate", "--seed", str(U64_MAX), "--episodes", "2", "--policies", "pid",
                       "--out", str(tmp_path), "--no-progress"], capsys)
    assert_usage_error(rc, err, "seed")


def test_the_largest_seed_flies(tmp_path, capsys):
    rc, err = run_cli(["simulate", "--scenario", "straight", "--controller", "pid", "--seed", str(U64_MAX),
                       "--out", str(tmp_path)], capsys)
    assert rc == 0, err


# -- 3. output folders ------------------------------------------------------------------------
def _no_work(*args, **kwargs):
    raise AssertionError("the command started its work before checking its output folder")


@pytest.fixture
def no_work(monkeypatch):
    """Every command's work fails the test: the folder check must come before it."""
    import zagi.demo
    import zagi.evaluate
    import zagi.simulate
    import zagi.train

    monkeypatch.setattr(zagi.simulate, "run", _no_work)
    monkeypatch.setattr(zagi.demo, "fly", _no_work)
    monkeypatch.setattr(zagi.evaluate, "_run_grid", _no_work)
    monkeypatch.setattr(zagi.train, "train", _no_work)


OUT_COMMANDS = {
    "simulate": (["simulate", "--scenario", "landing", "--controller", "pid", "--out"], "--out"),
    "fly": (["fly", "--out"], "--out"),
    "demo": (["demo", "--no-progress", "--out"], "--out"),
    "evaluate": (["evaluate", "--no-progress", "--policies", "pid", "--episodes", "1", "--out"], "--out"),
    "train --out": (["train", "--out"], "--out"),
    "train --logs": (["train", "--logs"], "--logs"),
}


@pytest.mark.parametrize("command", OUT_COMMANDS)
@pytest.mark.parametrize("where", ["under a file", "a file"])
def test_an_unusable_output_folder_is_a_usage_error_before_any_work(command, where, tmp_path, capsys, no_work,
                                                                      monkeypatch):
    monkeypatch.chdir(tmp_path)  # the other folder of train (--logs or --out) lands here
    args, option = OUT_COMMANDS[command]
    (tmp_path / "file").write_text("")
    out = tmp_path / "file" / "sub" if where == "under a file" else tmp_path / "file"
    rc, err = run_cli([*args, str(out)], capsys)
    assert_usage_error(rc, err, option)
    assert len(err.strip().splitlines()) == 1, err


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
@pytest.mark.parametrize("command", OUT_COMMANDS)
def test_a_read_only_output_folder_is_a_usage_error_before_any_work(command, tmp_path, capsys, no_work, monkeypatch):
    monkeypatch.chdir(tmp_path)
    args, option = OUT_COMMANDS[command]
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        rc, err = run_cli([*args, str(locked / "out")], capsys)
        assert_usage_error(rc, err, option)
        rc, err = run_cli([*args, str(locked)], capsys)
        assert_usage_error(rc, err, option)
    finally:
        locked.chmod(0o700)


def test_the_folder_check_leaves_no_file_behind(tmp_path):
    cli.writable_folder(str(tmp_path / "a" / "b"), "--out")
    assert (tmp_path / "a" / "b").is_dir() and list((tmp_path / "a" / "b").iterdir()) == []


# -- 7. the version -------------------------------------------------------------------------
def test_version_is_the_package_version(capsys):
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert zagi.__version__ == pyproject["project"]["version"]
    rc = cli.main(["--version"])
    assert rc == 0
    assert capsys.readouterr().out.strip() == f"zagi {zagi.__version__}"


def test_version_without_metadata_falls_back_to_the_module(monkeypatch):
    import importlib.metadata

    def missing(name):
        raise importlib.metadata.PackageNotFoundError(name)

    monkeypatch.setattr(importlib.metadata, "version", missing)
    assert cli.package_version() == zagi.__version__


# -- 8. one meaning for demo ----------------------------------------------------------------
def test_demo_is_the_main_evaluation_and_fly_the_flight(tmp_path, monkeypatch, capsys):
    import zagi.evaluate

    monkeypatch.chdir(tmp_path)
    seen: dict[str, dict] = {}

    def fake_evaluate(out, **kwargs):
        seen[kwargs["airframe"]] = dict(out=out, **kwargs)
        record = {"episodes": kwargs["episodes"], "success_rate": 0.5}
        return {"policies": kwargs["policies"],
                "cells": [{"turbulence": t, "crosswind": w, "policies": {p: record for p in kwargs["policies"]}}
                          for t in kwargs["turbulence"] for w in kwargs["crosswinds"]]}

    monkeypatch.setattr(zagi.evaluate, "evaluate", fake_evaluate)
    monkeypatch.setattr(zagi.evaluate, "markdown_table", lambda doc: "every cell's table")
    assert cli.main(["demo", "--no-progress"]) == 0
    # It ends with the short headline (airframe x policy at 4 m/s, not every cell) and the
    # paths of its figures.
    out = capsys.readouterr().out
    assert "every cell's table" not in out
    head, figures = out.split("\nFigures:\n")
    rows = [line for line in head.splitlines() if line.startswith("| zagi") or line.startswith("| x8")]
    assert len(rows) == 7 and rows[0] == "| zagi | pid | 50 % (30–70) | 50 % (30–70) | 50 % (30–70) |"
    assert figures.split() == [str(Path("out/demo/evaluate") / name / figure)
                               for name in zagi.AIRFRAMES for figure in zagi.evaluate.FIGURES]
    # As `zagi evaluate --episodes 20 --out out/demo/evaluate/<airframe>` for each airframe,
    # the Makefile's `make demo`: on each airframe the autopilots and the models it ships
    # (the Zagi's PPO and residual, the X8's PPO).
    assert set(seen) == set(zagi.AIRFRAMES)
    for name, call in seen.items():
        assert call["out"] == Path("out/demo/evaluate") / name and call["episodes"] == 20 and call["seed"] == 0
        assert (tmp_path / "out" / "demo" / "evaluate" / name).is_dir()
    assert seen["zagi"]["policies"] == ["pid", "lqr", "ppo", "residual"]
    assert seen["x8"]["policies"] == ["pid", "lqr", "ppo"]
    seen.clear()
    assert cli.main(["evaluate", "--no-progress", "--episodes", "2"]) == 0
    assert list(seen) == ["zagi"] and seen["zagi"]["out"] == Path("out/evaluate")
    assert "every cell's table" in capsys.readouterr().out  # zagi evaluate prints every cell

    parser = cli.build_parser()
    top = parser.format_help()
    assert "fly" in top and "demo" in top
    helps = {action.dest: action.help for action in parser._subparsers._group_actions[0]._choices_actions}
    assert "PID, LQR, PPO and residual PPO" in helps["demo"] and "evaluate" in helps["demo"]
    assert "6-DoF" in helps["fly"]
    assert "zagi fly" in cli.__doc__ and "zagi demo" in cli.__doc__


def test_fly_writes_the_flight(tmp_path, capsys):
    assert cli.main(["fly", "--out", str(tmp_path), "--seed", "3"]) == 0
    assert (tmp_path / "flight.csv").is_file() and (tmp_path / "flight.png").is_file()
    assert "Autoland" in capsys.readouterr().out


def test_the_console_script_gives_no_traceback(tmp_path):
    out = subprocess.run([sys.executable, "-m", "zagi.cli", "simulate", "--scenario", "landing", "--controller", "pid",
                          "--seed", "-1", "--out", str(tmp_path)], capture_output=True, text=True)
    assert out.returncode == 2 and "Traceback" not in out.stderr and "argument --seed" in out.stderr


# -- 9. the throughput benchmark ------------------------------------------------------------
def test_env_throughput_prints_measured_figures_not_targets():
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "env_throughput.py"), "--steps", "2000",
                          "--rounds", "2"], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    text = out.stdout + (ROOT / "benchmarks" / "env_throughput.py").read_text()
    assert "target" not in text.lower() and "30x" not in text and "issue" not in text.lower()
    header = out.stdout.splitlines()[0]
    assert "steps/s" in header and "µs/step/core" in header
    rows = [line for line in out.stdout.splitlines() if line.startswith(("Pendulum", "ZagiLanding", "native", "SB3"))]
    assert len(rows) >= 8
    for line in rows:
        # steps/s, x Pendulum-v1, (range), threads, µs/step/core, x 2 ref, then a note
        figures = line[48:].split()
        if figures and figures[0] != "-":
            assert math.isfinite(float(figures[0].replace(",", ""))) and float(figures[4]) > 0
    assert "reference step" in out.stdout and "two threads over one" in out.stdout
