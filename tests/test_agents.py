"""agents/: at its top level at most four configs (the sweeps whose median seeds are shipped,
and one example), each readable on its own; the sweeps explored on the way in
agents/archive/; every file named in agents/README.md, every agents/ path the docs and the
code name there, and every sweep file loading as the trials it says."""

import re
from dataclasses import replace
from pathlib import Path

from zagi import sweep
from zagi.policies import servo_residual_scale

ROOT = Path(__file__).resolve().parents[1]
AGENTS = ROOT / "agents"
ARCHIVE = AGENTS / "archive"
#: The top-level configs: the shipped models' sweeps and the example.
TOP_LEVEL = {"realistic_centreline10.toml", "realistic_residual.toml", "sweep.toml", "x8_ekf.toml"}
#: A path under agents/ as the docs and the code write it.
AGENTS_PATH = re.compile(r"agents/[A-Za-z0-9_./-]*[A-Za-z0-9_]\.(?:toml|py|md)")


def test_agents_keeps_the_shipped_sweeps_and_one_example_at_its_top_level():
    configs = {p.name for p in AGENTS.glob("*.toml")}
    assert len(configs) <= 4 and configs == TOP_LEVEL


def test_a_top_level_config_reads_on_its_own():
    """Its comments name no other config of agents/: it does not say "X with Y"."""
    for name in sorted(TOP_LEVEL):
        named = {Path(p).name for p in AGENTS_PATH.findall((AGENTS / name).read_text())} - {name}
        assert not named, f"agents/{name} names {sorted(named)}"


def test_the_readme_names_every_file_of_agents():
    readme = (AGENTS / "README.md").read_text()
    files = [p for p in [*AGENTS.iterdir(), *ARCHIVE.iterdir()] if p.is_file() and p.name != "README.md"]
    assert len(files) > len(TOP_LEVEL)
    missing = sorted(p.name for p in files if f"`{p.name}" not in readme and f"`archive/{p.name}" not in readme)
    assert not missing, f"agents/README.md does not name {missing}"


def test_every_agents_path_that_the_docs_and_the_code_name_exists():
    pages = [ROOT / "README.md", ROOT / "Makefile", ROOT / "pyproject.toml",
             *ROOT.glob("docs/**/*.md"), *ROOT.glob("python/zagi/**/*.py"), *ROOT.glob("python/zagi/data/*.toml"),
             *ROOT.glob("tests/*.py"), *ROOT.glob("agents/**/*.toml"), *ROOT.glob("agents/**/*.py"),
             *ROOT.glob("agents/**/*.md"), *ROOT.glob("benchmarks/*.py")]
    missing = sorted({(str(page.relative_to(ROOT)), path) for page in pages
                      for path in AGENTS_PATH.findall(page.read_text()) if not (ROOT / path).exists()})
    assert not missing, missing


def test_the_realistic_seed_sweeps_load():
    """Each sweep of agents/ (and agents/archive/) loads as five trials of its policy; those
    trained before the sideslip limit name it off, the sideslip-limited ones train and score
    with it."""
    sweeps = (("archive/realistic_ppo", "ppo", False, False), ("realistic_residual", "residual:lqr", False, False),
              ("archive/realistic_rate", "residual:hold", False, False),
              ("archive/realistic_robust", "residual:hold", True, False),
              ("archive/realistic_envelope", "residual:hold", True, True),
              ("archive/realistic_envelope_calm", "residual:hold", True, True),
              ("archive/realistic_envelope_wind6", "residual:hold", True, True),
              ("archive/realistic_centreline", "residual:hold", True, True),
              ("archive/realistic_centreline_lateral", "residual:hold", True, True),
              ("realistic_centreline10", "residual:hold", True, True),
              ("archive/realistic_centreline10_sensors", "residual:hold", True, True),
              ("archive/zagi_ekf", "residual:hold", True, True),
              ("archive/x8_ekf_wind6", "residual:hold", True, True))
    assert {f"{p.stem}" for p in ARCHIVE.glob("*.toml")} == {n.removeprefix("archive/") for n, *_ in sweeps
                                                              if n.startswith("archive/")}
    for path, policy, randomized, limited in sweeps:
        name = path.removeprefix("archive/")
        loaded = sweep.load_sweep(AGENTS / f"{path}.toml")
        assert loaded.train_config.name == "ppo.toml"
        assert len(loaded.trials) == 5 and {t.config.policy for t in loaded.trials} == {policy}
        assert {t.config.env["plant"] for t in loaded.trials} == {"realistic"}
        assert all(bool(t.config.env.get("randomize")) == randomized for t in loaded.trials)
        assert {t.config.env["sideslip_limit"] for t in loaded.trials} == {limited}, name
        assert loaded.cells is not None and loaded.cells.turbulence == ("none", "light", "moderate")
        assert loaded.cells.sideslip_limit is (True if limited else None), name
        # The reward weights it trained with: those it names over the base config's (ten times
        # the cross-track potential); the sweeps before that weight name the default.
        weights = WEIGHTED.get(name, {"cross_track": 1.0})
        assert all(t.config.env["reward_weights"] == weights for t in loaded.trials), name


#: The reward weights of the sweeps that changed them.
WEIGHTED = {"realistic_centreline": {"cross_track": 4.0}, "realistic_centreline10": {"cross_track": 10.0},
            "realistic_centreline10_sensors": {"cross_track": 10.0}, "zagi_ekf": {"cross_track": 10.0},
            "x8_ekf_wind6": {"cross_track": 10.0, "along": 3.0},
            "realistic_centreline_lateral": {"cross_track": 4.0, "lateral": 5.0}}


def test_the_x8_sweep_trains_and_scores_the_x8_behind_the_ekf_at_its_servos_rate():
    loaded = sweep.load_sweep(AGENTS / "x8_ekf.toml")
    assert len(loaded.trials) == 5 and {t.config.policy for t in loaded.trials} == {"residual:hold"}
    for t in loaded.trials:
        env = t.config.env
        assert (env["airframe"], env["sensors"], env["plant"], env["sideslip_limit"]) == ("x8", "ekf", "realistic", True)
        # The hold policy's increments move the elevons at the X8's servo rate, not the Zagi's.
        assert abs(t.config.residual_scale - servo_residual_scale(**env)) < 1e-4
        assert abs(servo_residual_scale(**env) - servo_residual_scale(airframe="zagi", plant="realistic")) > 0.01
    assert loaded.cells is not None and (loaded.cells.airframe, loaded.cells.sensors) == ("x8", "ekf")
    assert loaded.cells.crosswind == (4.0, 6.0)


def test_the_zagi_sweep_behind_the_estimate_is_the_shipped_recipe_behind_the_ekf():
    shipped = sweep.load_sweep(AGENTS / "realistic_centreline10.toml")
    loaded = sweep.load_sweep(ARCHIVE / "zagi_ekf.toml")
    for trial, base in zip(loaded.trials, shipped.trials, strict=True):
        assert trial.config.env == {**base.config.env, "sensors": "ekf"}
        assert replace(trial.config, env=base.config.env) == base.config
    assert loaded.cells is not None and (loaded.cells.airframe, loaded.cells.sensors) == ("zagi", "ekf")


def test_the_x8_wind_sweep_is_the_x8_sweep_in_stronger_winds_with_the_along_track_term_tripled():
    base = sweep.load_sweep(AGENTS / "x8_ekf.toml")
    loaded = sweep.load_sweep(ARCHIVE / "x8_ekf_wind6.toml")
    for trial, shipped in zip(loaded.trials, base.trials, strict=True):
        changed = {"wind_speed": (0.0, 6.0), "reward_weights": {"cross_track": 10.0, "along": 3.0}}
        assert {**trial.config.env, "wind_speed": tuple(trial.config.env["wind_speed"])} == {**shipped.config.env, **changed}
        assert replace(trial.config, env=shipped.config.env) == shipped.config
    assert loaded.cells == base.cells


def test_the_shipped_zagi_config_moves_the_elevons_at_the_servos_rate():
    loaded = sweep.load_sweep(AGENTS / "realistic_centreline10.toml")
    for t in loaded.trials:
        assert abs(t.config.residual_scale - servo_residual_scale(**t.config.env)) < 1e-4
