"""``python -m zagi.results`` (``make results``): every results table and figure of README.md
and docs/ regenerated, in order: the evaluations first, then the pages built from their
files, the README's headline table last.

    python -m zagi.results                  run every step (several hours on 2 cores)
    python -m zagi.results --list           the steps: what each makes, its command, its files
    python -m zagi.results --only headline  some steps only (comma-separated names)
    python -m zagi.results --dry-run        print the commands without running them

Run from the checkout's root (the paths are the repository's). Each step is one command, run
with this Python; a step whose input no step makes (a trained model folder that is not
shipped) and that is missing is skipped with the command that makes it, and its files are
left as they are. Training is not part of it (``NOT_REGENERATED``): the shipped models, the
sweeps' summaries, cells, curves and delay tables of docs/evaluation/learned/ and the
late-fall runs come from ``zagi train`` and ``zagi sweep``, hours per sweep; nor are the
timings of docs/speed.md, which measure the machine (``make bench``).
"""

from __future__ import annotations

import argparse
import re
import shlex
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

__all__ = ["NOT_REGENERATED", "STEPS", "Step", "include", "included", "main"]

#: The files every ``zagi evaluate`` writes into its folder.
_EVALUATION = ("results.json", "results.md", "episodes.csv", "touchdowns.png", "success_rate.png", "sink_rate.png",
               "trajectories.png")


@dataclass(frozen=True)
class Step:
    """One command of the regeneration.

    ``command`` is written as it is typed: ``zagi ...`` (the command line, run as ``python
    -m zagi.cli``) or ``python -m ...``; ``writes`` the files it makes, ``reads`` the files it
    builds on that an earlier step makes, ``needs`` those no step makes (with the command
    that does), all as paths from the repository's root."""

    name: str
    what: str
    command: tuple[str, ...]
    writes: tuple[str, ...]
    reads: tuple[str, ...] = ()
    needs: tuple[tuple[str, str], ...] = ()

    def argv(self) -> list[str]:
        """The command as this Python runs it."""
        if self.command[0] == "zagi":
            return [sys.executable, "-m", "zagi.cli", *self.command[1:]]
        if self.command[0] == "python":
            return [sys.executable, *self.command[1:]]
        raise ValueError(f"step {self.name}: a command starts with zagi or python, got {self.command[0]!r}")

    def shell(self) -> str:
        return shlex.join(self.command)


def _evaluate(name: str, what: str, folder: str, *options: str) -> Step:
    """The step of one ``zagi evaluate`` grid with ``options``, 100 episodes a cell, into
    ``folder``: it writes the files every evaluation writes there."""
    command = ("zagi", "evaluate", *options, "--episodes", "100", "--no-progress", "--out", folder)
    return Step(name, what, command, tuple(f"{folder}/{file}" for file in _EVALUATION))


#: The steps, in the order they run.
STEPS: tuple[Step, ...] = (
    _evaluate("realistic", "PID, LQR, PPO and residual PPO on the Zagi, realistic plant, every cell (docs/results.md)",
              "docs/evaluation/realistic", "--airframe", "zagi"),
    _evaluate("x8", "PID, LQR and the X8's PPO on the X8, every cell (docs/evaluation/x8/results.md)",
              "docs/evaluation/x8", "--airframe", "x8"),
    _evaluate("x8-ekf", "PID, LQR, TECS and the X8's PPO on the X8 behind the EKF's estimate, calm, light and moderate "
                        "turbulence at 4 and 6 m/s (docs/learned.md)",
              "docs/evaluation/x8_ekf", "--airframe", "x8", "--sensors", "ekf", "--policies", "pid,lqr,tecs,ppo",
              "--turbulence", "none,light,moderate", "--crosswind", "4,6"),
    _evaluate("zagi-ekf", "PID, LQR and the shipped PPO on the Zagi behind the EKF's estimate, calm, light and moderate "
                          "turbulence at 4 m/s (docs/learned.md)",
              "docs/evaluation/zagi_ekf", "--airframe", "zagi", "--sensors", "ekf", "--policies", "pid,lqr,ppo",
              "--turbulence", "none,light,moderate", "--crosswind", "4"),
    _evaluate("ideal", "PID, LQR and the ideal-plant PPO on the thesis' plant (docs/evaluation/ideal/results.md)",
              "docs/evaluation/ideal", "--plant", "ideal", "--policies", "pid,lqr,ppo", "--model", "ppo_ideal_zagi_landing"),
    Step("ablation", "the plant built up one item at a time (docs/results.md)",
         ("python", "-m", "zagi.ablation", "--episodes", "100", "--out", "docs/evaluation"),
         ("docs/evaluation/ablation.json", "docs/evaluation/ablation.md")),
    Step("robustness", "the shipped models and the autopilots behind a delay and typical sensors "
                       "(docs/evaluation/learned/realistic_seeds.md)",
         ("python", "-m", "zagi.ablation", "--robustness", "--episodes", "100", "--out", "docs/evaluation/learned"),
         ("docs/evaluation/learned/robustness.json", "docs/evaluation/learned/robustness.md")),
    Step("robustness-x8", "the X8's PPO and the autopilots behind the EKF, in conditions its training never met "
                          "(docs/learned.md)",
         ("python", "-m", "zagi.ablation", "--robustness", "--airframe", "x8", "--episodes", "100",
          "--out", "docs/evaluation/learned"),
         ("docs/evaluation/learned/robustness_x8.json", "docs/evaluation/learned/robustness_x8.md")),
    Step("airframes", "the airframes' linear modes and landing grids (docs/airframes.md, between its markers)",
         ("python", "-m", "zagi.airframe_report", "--episodes", "100", "--seed", "20000",
          "--update", "docs/airframes.md"),
         ("docs/airframes.md",)),
    Step("envelope", "the gust field's sideslip envelope (docs/gusts.md section 1, between its markers, and its figure)",
         ("python", "-m", "zagi.envelope", "--runs", "2000", "--figure", "docs/figures/envelope.png",
          "--update", "docs/gusts.md"),
         ("docs/gusts.md", "docs/figures/envelope.png")),
    Step("lq-bound", "the linear-quadratic bound on the longitudinal touchdown (docs/gusts.md section 2, between "
                     "its markers)",
         ("python", "-m", "zagi.lq_bound", "--update", "docs/gusts.md"),
         ("docs/gusts.md",)),
    Step("anatomy", "the anatomy of the autopilots' light-turbulence failures (docs/gusts.md section 3, between "
                    "its markers, and its figures)",
         ("python", "-m", "zagi.anatomy", "--episodes", "100", "--figures", "docs/figures", "--update", "docs/gusts.md"),
         ("docs/gusts.md", *(f"docs/figures/anatomy_{airframe}_{policy}.png"
                             for airframe in ("x8", "zagi") for policy in ("pid", "lqr")))),
    Step("results-page", "docs/results.md's copies of the ablation and the realistic-plant tables",
         ("python", "-m", "zagi.results", "--include", "docs/results.md"),
         ("docs/results.md",),
         reads=("docs/evaluation/ablation.md", "docs/evaluation/realistic/results.md")),
    Step("headline", "the README's headline table",
         ("python", "-m", "zagi.headline", "--update", "README.md"),
         ("README.md",),
         reads=("docs/evaluation/realistic/results.json", "docs/evaluation/x8/results.json")),
)

#: The files under docs/evaluation/ that no step makes: glob pattern -> what makes them.
NOT_REGENERATED: dict[str, str] = {
    "docs/evaluation/learned/*_summary.*": "zagi sweep --config agents/[archive/]NAME.toml (OUT/summary.*, copied)",
    "docs/evaluation/learned/*_cells.*": "zagi sweep --config agents/[archive/]NAME.toml (OUT/cells.*, copied)",
    "docs/evaluation/learned/*_curves.png": "zagi sweep --config agents/[archive/]NAME.toml (OUT/curves.png, copied)",
    "docs/evaluation/learned/*_delay.*": "python agents/archive/delay_seeds.py out/sweep/NAME (delay.*, copied)",
    "docs/evaluation/learned/*_delay_typical_sensors.*":
        "python agents/archive/delay_seeds.py out/sweep/NAME --sensors typical (copied)",
    "docs/evaluation/learned/late_fall.*": "python agents/archive/late_fall.py (trains five ideal-plant runs)",
    "docs/evaluation/learned/realistic_seeds.md": "written: the sweeps read",
    "docs/evaluation/learned/late_fall_and_randomization.md": "written: the late fall and randomization read",
}

#: A block of a page that holds a copy of a generated file: ``<!-- include PATH (python -m
#: zagi.results) -->``, the file, ``<!-- end of PATH -->``.
INCLUDE = re.compile(r"(<!-- include (?P<path>\S+) \(python -m zagi\.results\) -->\n)(?P<body>.*?)"
                     r"(<!-- end of (?P=path) -->)", re.S)


def include(text: str, root: Path = Path(".")) -> str:
    """``text`` with each include block's body replaced by the file it names (a path from
    ``root``), a blank line on each side; a FileNotFoundError names a missing file."""
    def body(match: re.Match[str]) -> str:
        source = (root / match["path"]).read_text().strip("\n")
        return f"{match[1]}\n{source}\n\n{match[4]}"

    return INCLUDE.sub(body, text)


def included(text: str) -> list[str]:
    """The paths of ``text``'s include blocks, in order."""
    return [m["path"] for m in INCLUDE.finditer(text)]


def _missing(step: Step) -> list[tuple[str, str]]:
    return [(path, how) for path, how in step.needs if not Path(path).exists()]


def _select(names: str | None) -> list[Step]:
    if names is None:
        return list(STEPS)
    known = {s.name: s for s in STEPS}
    wanted = [n.strip() for n in names.split(",") if n.strip()]
    unknown = [n for n in wanted if n not in known]
    if unknown or not wanted:
        raise ValueError(f"--only: expected names of {', '.join(known)}, got {names!r}")
    return [s for s in STEPS if s.name in wanted]


def listing() -> str:
    """Every step (its name, what it makes, its command, its files) and what is not regenerated."""
    lines = []
    for i, step in enumerate(STEPS, 1):
        lines += [f"{i}. {step.name}: {step.what}", f"   {step.shell()}", f"   writes {', '.join(step.writes)}"]
        lines += [f"   needs {path} ({how})" for path, how in step.needs]
    lines += ["", "Not regenerated (training, or written by hand):"]
    lines += [f"   {pattern}: {how}" for pattern, how in NOT_REGENERATED.items()]
    lines += ["   docs/speed.md's timings: make bench (they measure the machine)"]
    return "\n".join(lines)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m zagi.results",
        description="make results: every results table and figure of README.md and docs/ regenerated in order (the "
                    "evaluations, then the pages built from their files, the README's headline table last); training "
                    "and the benchmarks' timings are not part of it.")
    parser.add_argument("--list", action="store_true", help="list the steps and what is not regenerated")
    parser.add_argument("--only", metavar="NAMES", default=None,
                        help=f"comma-separated steps to run, of {', '.join(s.name for s in STEPS)} (default: all)")
    parser.add_argument("--dry-run", action="store_true", help="print the commands instead of running them")
    parser.add_argument("--include", metavar="PAGE", type=Path, default=None,
                        help="only rewrite PAGE's include blocks with the files they name (the results-page step)")
    return parser


def run(steps: Sequence[Step], dry_run: bool = False) -> int:
    """Runs ``steps`` in order, each named before it starts; stops at the first that fails
    (its exit status). A step with a missing input no step makes is skipped and named at the end."""
    skipped = []
    for i, step in enumerate(steps, 1):
        header = f"[{i}/{len(steps)}] {step.name}: {step.what}"
        missing = _missing(step)
        if missing:
            skipped.append((step, missing))
            print(f"{header}\n  skipped: needs {', '.join(f'{p} ({how})' for p, how in missing)}", flush=True)
            continue
        print(f"{header}\n  $ {step.shell()}", flush=True)
        if dry_run:
            continue
        start = time.monotonic()
        status = subprocess.run(step.argv()).returncode
        if status != 0:
            print(f"python -m zagi.results: step {step.name} failed (exit status {status})", file=sys.stderr)
            return status
        print(f"  done in {time.monotonic() - start:.0f} s: {', '.join(step.writes)}", flush=True)
    if skipped:
        print("not regenerated, their files left as they are: "
              + "; ".join(f"{s.name} (needs {', '.join(p for p, _ in m)})" for s, m in skipped))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.include is not None:
        try:
            args.include.write_text(include(args.include.read_text()))
        except OSError as exc:
            parser.error(f"--include: {exc}")
        return 0
    if args.list:
        print(listing())
        return 0
    if not (Path("README.md").is_file() and Path("docs/evaluation").is_dir()):
        parser.error("run it from the checkout's root (README.md and docs/evaluation/ are not here)")
    try:
        steps = _select(args.only)
    except ValueError as exc:
        parser.error(str(exc))
    return run(steps, dry_run=args.dry_run)


if __name__ == "__main__":
    sys.exit(main())
