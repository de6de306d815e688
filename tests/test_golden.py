"""Golden records: published figures that must not move unless a change means to move them.

The fixture in ``tests/golden/`` holds the full ``zagi evaluate`` grid on the ideal plant
(PID, LQR and the PPO model trained on that plant, ``zagi.policies.SHIPPED_IDEAL``; 100 episodes in each of the 12 cells: its ``results.json`` and its
per-episode ``episodes.csv``), one random-action ``ZagiLanding-v0`` episode per turbulence
level (every observation, reward and end record) and the metrics of the thesis' straight,
turn and climbing-turn scenarios. The test recomputes them and asks for bit identity,
except for the rows of the torch policies (``TORCH_POLICIES``: ``ppo``).

Those are not bit-reproducible across machines: torch picks its CPU kernels (MKL, oneDNN,
AVX2/AVX-512/NEON) by machine, which changes the float32 network's actions in the last
bits, and 1000-odd closed-loop steps amplify that. Seen on an AMD EPYC against the machine
that wrote the fixture (and with MKL's SSE4.2 code path there): every count and outcome
equal; per episode, all but 6 to 8 of the 1200 episodes within 1e-2 of their column's
RMS, the others with a moved touchdown and their roll, pitch or sink rate off by up to
their own size; in the aggregates, most figures within 1e-3 of their block's scale, the
touchdown pitch and sink rate within 1e-2, the return's p95 in the hardest cell 1e-2 and
the touchdown roll in calm air up to 4e-2 (its median; its mean 1.3e-2). So the torch rows
are held to:

* in ``results.json``: counts (episodes, outcomes, reasons, n) and the ``*_rate`` figures
  exactly; every other figure within ``FIGURE_TOL`` (0.1) of the largest absolute figure
  of its block (one quantity's mean, std, p5, p50, p95, abs_mean, abs_p95), so that a
  near-zero mean of a signed quantity is not held to a bound of its own size: about
  2.5 times the worst drift seen;
* in ``episodes.csv``: the keys (policy, cell, episode, seed, start state) exactly; all
  but ``OFF_EPISODES`` (2 %, 24 of the 1200) episodes with the same outcome, reason and
  flags and every number within ``EPISODE_TOL`` (1e-2) of its column's RMS over the
  fixture's torch rows (at most 8 episodes, 0.7 %, outside it). This is the tight check:
  a change that moves a figure of most episodes by 1 % of its column's RMS fails it.

A changed success rate or outcome count of a torch row fails, as does any bit of a PID or
LQR row (``test_grid_comparison_is_strict_where_it_must_be``).

Regenerate (only when a change is meant to move these figures, and say so in the commit):
``python tests/test_golden.py``.
"""

from __future__ import annotations

import copy
import csv
import gzip
import io
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

GOLDEN = Path(__file__).resolve().parent / "golden"
LEVELS = ("none", "light", "moderate", "severe")
SCENARIOS = ("straight", "turn", "climbing-turn")
# The policies whose actions come from torch, not bit-reproducible across machines (module docstring).
TORCH_POLICIES = frozenset({"ppo"})
FIGURE_TOL = 0.1
EPISODE_TOL = 1e-2
OFF_EPISODES = 0.02
# episodes.csv columns that do not depend on the policy's actions: equal for every policy.
KEY_COLUMNS = ("policy", "cell_turbulence", "cell_crosswind", "episode", "seed", "start_x", "start_y", "start_h", "start_va")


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


def split_results(document: dict[str, Any]) -> tuple[dict[str, Any], dict[tuple[Any, ...], Any]]:
    """The document without the torch policies' cell entries, and those by (turbulence, crosswind, policy)."""
    rest = copy.deepcopy(document)
    torch = {}
    for cell in rest["cells"]:
        for name in sorted(TORCH_POLICIES & set(cell["policies"])):
            torch[cell["turbulence"], cell["crosswind"], name] = cell["policies"].pop(name)
    return rest, torch


def torch_figure_problems(now: Any, expected: Any, where: str) -> list[str]:
    """Counts, rates and names equal; other floats within FIGURE_TOL of their block's largest |figure|."""
    if not isinstance(expected, dict):
        return [] if type(now) is type(expected) and now == expected else [f"{where}: {now!r} != {expected!r}"]
    if not isinstance(now, dict) or set(now) != set(expected):
        return [f"{where}: {now!r} != {expected!r}"]
    scale = max((abs(v) for v in expected.values() if isinstance(v, float)), default=0.0)
    problems = []
    for key, value in expected.items():
        if isinstance(value, float) and not key.endswith("_rate"):
            if not abs(now[key] - value) <= FIGURE_TOL * scale:
                problems.append(f"{where}/{key}: {now[key]!r} != {value!r} (tolerance {FIGURE_TOL * scale:.3g})")
        else:
            problems += torch_figure_problems(now[key], value, f"{where}/{key}")
    return problems


def as_float(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def torch_episode_problems(now: list[dict[str, str]], expected: list[dict[str, str]]) -> list[str]:
    """Keys equal; outcomes and numbers (within EPISODE_TOL of the column's RMS) for all but OFF_EPISODES."""
    if [[r[c] for c in KEY_COLUMNS] for r in now] != [[r[c] for c in KEY_COLUMNS] for r in expected]:
        return ["the torch rows' keys (policy, cell, episode, seed, start) differ"]
    if not expected:
        return []
    scale = {c: float(np.sqrt(np.mean([float(r[c]) ** 2 for r in expected])))
             for c in expected[0] if c not in KEY_COLUMNS and all(as_float(r[c]) is not None for r in expected)}

    def agrees(a: dict[str, str], b: dict[str, str]) -> bool:
        return all(abs(float(a[c]) - float(b[c])) <= EPISODE_TOL * scale[c] if c in scale else a[c] == b[c] for c in b)

    off = [",".join(b[c] for c in KEY_COLUMNS[:4]) for a, b in zip(now, expected) if not agrees(a, b)]
    if len(off) > OFF_EPISODES * len(expected):
        return [f"{len(off)} of {len(expected)} torch episodes differ (at most {OFF_EPISODES:.0%}): {off[:10]}"]
    return []


def split_episodes(text: str) -> tuple[list[str], list[list[str]], list[dict[str, str]]]:
    """episodes.csv's header, the Rust policies' rows and the torch policies' rows (as dicts)."""
    header, *rows = csv.reader(io.StringIO(text))
    torch = [dict(zip(header, r)) for r in rows if r[0] in TORCH_POLICIES]
    return header, [r for r in rows if r[0] not in TORCH_POLICIES], torch


def grid_problems(now: tuple[str, str], expected: tuple[str, str]) -> list[str]:
    """How a recomputed grid (results.json, episodes.csv texts) departs from the golden one: the Rust
    policies' rows bit for bit, the torch ones' within the tolerances of the module docstring."""
    (rest, figures), (rest_expected, figures_expected) = (split_results(json.loads(t[0])) for t in (now, expected))
    problems = []
    if json.dumps(rest, indent=1) != json.dumps(rest_expected, indent=1):  # float repr: bit for bit
        problems.append("results.json differs outside the torch policies' entries")
    if set(figures) != set(figures_expected):
        problems.append(f"torch entries {sorted(figures)} != {sorted(figures_expected)}")
    for key in sorted(set(figures) & set(figures_expected)):
        problems += torch_figure_problems(figures[key], figures_expected[key], "/".join(map(str, key)))

    (header, rust, torch), (header_expected, rust_expected, torch_expected) = (split_episodes(t[1]) for t in (now, expected))
    if header != header_expected:
        return [*problems, "episodes.csv: the header differs"]
    if rust != rust_expected:
        problems.append("episodes.csv: the Rust policies' rows differ")
    return problems + torch_episode_problems(torch, torch_expected)


def golden_grid() -> tuple[str, str]:
    episodes = gzip.decompress((GOLDEN / "evaluate_episodes.csv.gz").read_bytes()).decode()
    return (GOLDEN / "evaluate_results.json").read_text(), episodes


def test_evaluation_grid_matches(tmp_path):
    pytest.importorskip("stable_baselines3")
    assert grid_problems(evaluation(tmp_path), golden_grid()) == []


def test_grid_comparison_is_strict_where_it_must_be():
    """The comparator on edited copies of the fixture: the last bit of a Rust figure fails, so do
    a torch row's changed success rate or outcome count, an aggregate off by 20 %, every episode's
    return up 2 % and outcomes changed in more than OFF_EPISODES of the torch episodes; a 1e-6
    relative drift of every torch figure, with outcomes changed in half that share, passes."""
    golden = golden_grid()
    header, *rows = list(csv.reader(io.StringIO(golden[1])))
    assert header[: len(KEY_COLUMNS)] == list(KEY_COLUMNS)
    outcome = header.index("outcome")

    def problems(*edits: Any) -> list[str]:
        document, table, out = json.loads(golden[0]), copy.deepcopy(rows), io.StringIO()
        for edit in edits:
            edit(document, table)
        csv.writer(out).writerows([header, *table])
        return grid_problems((json.dumps(document, indent=1) + "\n", out.getvalue()), golden)

    def drifted(x: Any, key: str = "") -> Any:  # the rates are held exactly
        if isinstance(x, dict):
            return {k: drifted(v, k) for k, v in x.items()}
        return x * (1 + 1e-6) if isinstance(x, float) and not key.endswith("_rate") else x

    def ppo_drift(document: dict[str, Any], table: list[list[str]]) -> None:
        for cell in document["cells"]:
            cell["policies"]["ppo"] = drifted(cell["policies"]["ppo"])
        n = len(KEY_COLUMNS)
        for r in table:
            if r[0] == "ppo":
                r[n:] = [repr(float(v) * (1 + 1e-6)) if as_float(v) is not None else v for v in r[n:]]

    def cell(document: dict[str, Any], policy: str) -> dict[str, Any]:
        return document["cells"][0]["policies"][policy]

    def pid_last_bit(document: dict[str, Any], table: list[list[str]]) -> None:
        block = cell(document, "pid")["touchdown"]["sink_rate"]
        block["mean"] = float(np.nextafter(block["mean"], np.inf))

    def lqr_row_last_bit(document: dict[str, Any], table: list[list[str]]) -> None:
        r = next(r for r in table if r[0] == "lqr")
        r[-1] = repr(float(np.nextafter(float(r[-1]), np.inf)))

    def ppo_success_rate(document: dict[str, Any], table: list[list[str]]) -> None:
        cell(document, "ppo")["success_rate"] -= 0.01

    def ppo_outcome_count(document: dict[str, Any], table: list[list[str]]) -> None:
        cell(document, "ppo")["outcomes"]["success"] -= 1

    def ppo_return_mean_up_20pc(document: dict[str, Any], table: list[list[str]]) -> None:
        cell(document, "ppo")["return"]["mean"] *= 1.2

    def ppo_returns_up_2pc(document: dict[str, Any], table: list[list[str]]) -> None:
        for r in table:
            if r[0] == "ppo":
                r[header.index("return")] = repr(float(r[header.index("return")]) * 1.02)

    def ppo_crashes(share: float) -> Any:
        def ppo_outcomes(document: dict[str, Any], table: list[list[str]]) -> None:
            ppo = [r for r in table if r[0] == "ppo"]
            for r in ppo[: round(share * len(ppo))]:
                r[outcome] = "crash" if r[outcome] != "crash" else "fail"
        return ppo_outcomes

    assert problems() == []
    assert problems(ppo_drift) == []
    assert problems(ppo_drift, ppo_crashes(OFF_EPISODES / 2)) == []
    for edit in (pid_last_bit, lqr_row_last_bit, ppo_success_rate, ppo_outcome_count, ppo_return_mean_up_20pc,
                 ppo_returns_up_2pc, ppo_crashes(1.5 * OFF_EPISODES)):
        assert problems(ppo_drift, edit), edit.__name__


if __name__ == "__main__":
    import tempfile

    with tempfile.TemporaryDirectory() as work:
        write_golden(Path(work))
    sys.exit(0)
