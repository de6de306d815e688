"""Every command that flies takes ``--airframe``, and flies both airframes."""

from __future__ import annotations

import json

import pytest

import zagi
from zagi import cli


@pytest.mark.parametrize("airframe", zagi.AIRFRAMES)
def test_trim_flies_the_named_airframe(airframe, capsys):
    assert cli.main(["trim", "--va", "14", "--gamma", "-3", "--airframe", airframe, "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["airframe"] == airframe
    expected = zagi.trim(14.0, gamma=-0.05235987755982988, airframe=zagi.Airframe.named(airframe))
    assert report["alpha"] == pytest.approx(expected.alpha, rel=1e-12)


def test_the_airframes_trim_differently(capsys):
    alphas = {}
    for airframe in zagi.AIRFRAMES:
        cli.main(["trim", "--va", "14", "--airframe", airframe, "--json"])
        alphas[airframe] = json.loads(capsys.readouterr().out)["alpha"]
    assert len(set(alphas.values())) == len(alphas)


@pytest.mark.parametrize("airframe", zagi.AIRFRAMES)
def test_simulate_lands_the_named_airframe(airframe, tmp_path, capsys):
    assert cli.main(["simulate", "--scenario", "landing", "--controller", "pid", "--plant", "realistic",
                     "--airframe", airframe, "--out", str(tmp_path)]) == 0
    line = capsys.readouterr().out.splitlines()[0]
    assert line.startswith(airframe) and line.endswith(("success", "good"))
    stem = "landing_pid" if airframe == "zagi" else f"{airframe}_landing_pid"
    assert json.loads((tmp_path / f"{stem}.json").read_text())["airframe"] == airframe


@pytest.mark.parametrize("airframe", zagi.AIRFRAMES)
def test_evaluate_flies_and_records_the_named_airframe(airframe, tmp_path):
    out = tmp_path / "ev"
    assert cli.main(["evaluate", "--airframe", airframe, "--policies", "pid,lqr", "--episodes", "3",
                     "--turbulence", "none", "--crosswind", "0", "--no-progress", "--out", str(out)]) == 0
    document = json.loads((out / "results.json").read_text())
    assert document["conditions"]["airframe"] == airframe
    from zagi.env import make_task_config

    expected_drag = make_task_config(airframe=airframe).to_dict()["deflection_drag"]
    assert document["conditions"]["plant"]["deflection_drag"] == expected_drag


def test_unknown_airframe_is_refused_by_every_command(capsys):
    for argv in (["trim", "--va", "14"], ["simulate", "--scenario", "landing", "--controller", "pid", "--out", "x"],
                 ["evaluate"], ["demo"], ["train"], ["sweep", "--config", "x.toml"]):
        assert cli.main([*argv, "--airframe", "cessna"]) == 2
        assert "cessna" in capsys.readouterr().err


def test_train_and_sweep_take_the_airframe_as_an_env_override():
    from zagi import train

    parser = cli.build_parser()
    args = parser.parse_args(["train", "--airframe", "x8"])
    config = train.load_config(train.DEFAULT_CONFIG, cli._airframe_override(args))
    assert config.env["airframe"] == "x8"
    assert cli._airframe_override(parser.parse_args(["train"])) == []
    with pytest.raises(ValueError, match="env.airframe"):
        train.load_config(train.DEFAULT_CONFIG, ['env.airframe="cessna"'])


def test_evaluate_refuses_a_learned_policy_that_ships_for_no_airframe_given(tmp_path):
    """The residual ships for the Zagi alone: on the X8 it needs its model named, and the
    error says which argument."""
    with pytest.raises(ValueError, match="residual_model: no residual model ships for the x8"):
        zagi.evaluate.check_grid(["pid", "residual"], ["none"], [0.0], 1, 0, 0, airframe="x8")
    assert set(zagi.policies.shipped_folders("zagi")) == {"ppo", "residual"}
    assert zagi.policies.shipped_folders("x8") == {"ppo": zagi.policies.SHIPPED_X8}
    # make_policy, the loader beneath the grid, refuses it too rather than fly the Zagi's.
    with pytest.raises(ValueError, match="residual_model: no residual model ships for the x8"):
        zagi.policies.make_policy("residual", {"airframe": "x8"})


def test_the_ppo_of_each_airframe_is_its_own_shipped_model():
    """``ppo`` on the X8 is the X8's model (trained on it behind the EKF), holding the X8's
    trim at an episode start; on the Zagi the Zagi's."""
    pytest.importorskip("stable_baselines3")
    from zagi.policies import SHIPPED_PPO, learned_kind, make_policy
    from zagi.train import load_config

    for airframe in zagi.AIRFRAMES:
        config = load_config(SHIPPED_PPO[airframe] / "config.toml")
        assert config.env.get("airframe", "zagi") == airframe
        assert learned_kind(SHIPPED_PPO[airframe])[0] == "residual:hold"
    x8, default = make_policy("ppo", {"airframe": "x8"}), make_policy("ppo", {})
    assert x8.correction is not default.correction
    assert not (x8.reference.trim_action == default.reference.trim_action).all()
    assert load_config(SHIPPED_PPO["x8"] / "config.toml").env["sensors"] == "ekf"
