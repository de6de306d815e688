"""The thesis' simulations through ``zagi simulate``: files, schema and calm-air behaviour."""

import json
import math
import subprocess
import sys

import pytest

import zagi
from zagi import metrics, simulate


@pytest.mark.parametrize("controller", ["pid", "lqr"])
def test_calm_landing_meets_the_touchdown_criteria(controller):
    result = simulate.run("landing", controller)
    td = result["landing"]["touchdown"]
    assert td["sink_rate"] <= 0.5
    assert abs(td["lateral"]) <= 1.0
    assert -5.0 <= td["along_track"] <= 15.0
    assert abs(math.degrees(td["roll"])) <= 5.0
    assert result["landing"]["verdict"]["success"]


def test_control_effort_and_variation_are_the_evaluations():
    # The commands as normalized actions, through zagi.metrics: the figures zagi evaluate gives.
    result = simulate.run("landing", "lqr", turbulence="light", seed=2)
    c = result["columns"]
    actions = [zagi.controls_to_action(u) for u in zip(c["delta_e"], c["delta_a"], c["delta_t"])]
    assert result["metrics"]["control_effort"] == metrics.control_effort(actions)
    assert result["metrics"]["control_variation"] == metrics.control_variation(actions)
    assert 0.0 < result["metrics"]["control_variation"] < result["metrics"]["control_effort"] <= 1.0


@pytest.mark.parametrize("controller", ["pid", "lqr"])
def test_climbing_turn_holds_its_climb_rate(controller):
    result = simulate.run("climbing-turn", controller)
    assert result["metrics"]["mean_climb_rate"] == pytest.approx(1.5, rel=0.02)


def test_cli_writes_csv_png_and_metrics_json(tmp_path):
    out = subprocess.run(
        [sys.executable, "-m", "zagi.cli", "simulate", "--scenario", "landing", "--controller", "lqr", "--plant", "ideal",
         "--turbulence", "light", "--crosswind", "4", "--seed", "3", "--out", str(tmp_path)],
        capture_output=True, text=True, check=False,
    )
    assert out.returncode == 0, out.stderr
    report = json.loads((tmp_path / "landing_lqr.json").read_text())
    assert {"scenario", "controller", "turbulence", "crosswind", "seed", "metrics", "landing", "plant", "end"} <= set(report)
    assert report["plant"] == "ideal" and report["end"]["outcome"] == report["landing"]["verdict"]["outcome"]
    assert {"altitude_rms", "airspeed_rms", "control_effort", "control_variation"} <= set(report["metrics"])
    assert {"sink_rate", "along_track", "lateral", "roll", "pitch", "airspeed"} <= set(report["landing"]["touchdown"])
    assert report["landing"]["verdict"]["outcome"] in ("good", "success", "fail")
    header = (tmp_path / "landing_lqr.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "t" and header[-1] == "mode" and "h_ref" in header
    assert (tmp_path / "landing_lqr.png").stat().st_size > 10_000


def test_bad_scenario_arguments_are_value_errors(tmp_path):
    with pytest.raises(ValueError, match="scenario"):
        simulate.simulate_to(tmp_path, "loop", "pid")
    with pytest.raises(ValueError, match="controller"):
        simulate.simulate_to(tmp_path, "turn", "mpc")
    with pytest.raises(ValueError, match="crosswind"):
        simulate.simulate_to(tmp_path, "turn", "pid", crosswind=math.nan)
    with pytest.raises(ValueError, match="turbulence"):
        simulate.run("turn", "pid", turbulence="hurricane")
