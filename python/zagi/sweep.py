"""``zagi sweep``: ``zagi train`` over training seeds x a grid of config entries, as Ray
Tune trials, summarized across seeds.

The sweep file (TOML; ``agents/sweep.toml`` is the example) has three tables:

- ``[sweep]``: ``seeds`` (the ``run.seed`` values, required), ``train_config`` (the base
  training config, relative to the sweep file; default the shipped ``zagi/data/ppo.toml``,
  ``zagi.train.DEFAULT_CONFIG``), ``out`` (the output folder, relative to the working
  directory; default ``out/sweep/<sweep file name>``), ``cpus_per_trial`` (default 1),
  ``gpus_per_trial`` (default 0) and ``max_concurrent_trials`` (0, the default: as many as
  the cluster's resources allow);
- ``[set]``: training config entries every trial gets (``"section.key" = value``);
- ``[grid]``: a list of values per training config entry (``"ppo.learning_rate" = [1e-4,
  3e-4]``, or ``[grid.ppo]`` with ``learning_rate = [...]``); the configurations are the
  product of the lists, and each is trained once per seed.

The entries are ``zagi train --set`` names (``section.key``): every trial's config is read
with ``zagi.train.load_config`` before anything runs, so an entry the config does not have,
or a bad value, is a ValueError naming it. ``run.seed`` comes from ``sweep.seeds`` only.

Each trial is one Ray Tune trial (``cpus_per_trial`` CPUs, ``gpus_per_trial`` GPUs) that
calls ``zagi.train.train`` into ``OUT/trials/<trial name>/`` (the model folder that
``zagi train`` writes, with ``learning_curve.csv``, the kept model and ``training.json``;
TensorBoard logs and checkpoints in its ``logs/``); its ``training.json`` records the plain
``zagi train`` command that repeats it. A trial is finished when its folder holds
``training.json`` (written last): rerunning the same sweep into the same folder (resuming)
skips the finished trials and runs the others again from the start (a finished trial whose
recorded config is not the sweep's is a ValueError naming ``out``). A trial that fails is
listed, with its error, in the summary (Tune's ``error.txt`` under ``OUT/tune/`` has the
traceback); ``run_sweep`` does not raise for it.

With a ``[cells]`` table every finished trial's kept model is then scored on those
evaluation cells and the median seed named (``zagi.sweep_cells``: ``OUT/cells.json``,
``OUT/cells.md``).

Summary (``OUT/summary.json``, ``OUT/summary.md``, ``OUT/curves.png``): per configuration,
the final and the best evaluation success rate of each seed's run (``final_eval`` and
``best_eval_success_rate`` of its ``training.json``), and across seeds their interquartile
mean with a 95 % percentile-bootstrap interval over the seeds (``zagi.metrics.iqm``,
``bootstrap_interval``; Agarwal et al. 2021): an across-seed figure, not the best run. The
curves are the evaluation success against steps, their IQM across seeds and its band.

On a cluster of several machines ``OUT`` must be a folder every node sees at the same path
(a shared file system), as Tune's own storage must be; ``zagi`` must be installed on every
node.
"""

from __future__ import annotations

import csv
import itertools
import json
import math
import re
import shlex
import shutil
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from zagi import plots
from zagi.metrics import BOOTSTRAP_REPS, FALL_WINDOW, bootstrap_interval, iqm, smoothed_fall
from zagi.sweep_cells import Cells, cells_from_table, score_cells
from zagi.train import ADDED_FIELDS, DEFAULT_CONFIG, TrainConfig, load_config, parse_override, toml_value

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef, import-not-found, unused-ignore]

__all__ = ["Sweep", "Trial", "load_sweep", "run_sweep", "summarize_sweep"]

_SWEEP_KEYS = {"seeds", "train_config", "out", "cpus_per_trial", "gpus_per_trial", "max_concurrent_trials"}
_TABLES = {"sweep", "set", "grid", "cells"}
_UNSAFE = re.compile(r"[^A-Za-z0-9._=,+-]")
#: The file whose presence marks a finished trial (``zagi.train.train`` writes it last).
FINISHED = "training.json"


@dataclass(frozen=True)
class Trial:
    """One training run of the sweep: a configuration of the grid and a seed."""

    name: str
    seed: int
    point: dict[str, Any]  # the grid's entries of its configuration
    overrides: list[str]  # the ``zagi train --set`` texts, in order
    config: TrainConfig

    @property
    def label(self) -> str:
        """The configuration (without the seed)."""
        return _label(self.point)


@dataclass(frozen=True)
class Sweep:
    """A checked sweep: its settings and every trial."""

    path: Path
    train_config: Path
    out: Path
    seeds: list[int]
    fixed: list[str]
    grid: dict[str, list[Any]]
    cpus_per_trial: float
    gpus_per_trial: float
    max_concurrent_trials: int
    trials: list[Trial] = field(default_factory=list)
    cells: Cells | None = None  # the evaluation cells every seed's model is scored on

    def folder(self, trial: Trial) -> Path:
        return self.out / "trials" / trial.name

    def finished(self, trial: Trial) -> bool:
        """Whether the trial's folder holds its complete result; ValueError naming ``out``
        where that result was trained with another config (a changed sweep into the same
        folder)."""
        record = self.folder(trial) / FINISHED
        if not record.is_file():
            return False
        trained = json.loads(record.read_text()).get("config")
        if isinstance(trained, dict):
            # A field the config gained after the trial trained was, then, at the value
            # that trains as before (zagi.train.ADDED_FIELDS).
            trained = {**{k: v for k, v in ADDED_FIELDS.items() if k not in trained}, **trained}
        wanted = json.loads(json.dumps(asdict(trial.config)))
        if trained != wanted:
            keys = sorted(k for k in wanted if not isinstance(trained, dict) or trained.get(k) != wanted[k])
            raise ValueError(f"out: the finished trial {trial.name} in {self.out} was trained with another config "
                             f"(it differs in {', '.join(keys) or 'its fields'}); give the sweep another out folder, "
                             "or remove that trial's folder to train it again")
        return True


def _short(value: Any) -> str:
    return json.dumps(value, separators=(",", ":")) if isinstance(value, (list, str)) else toml_value(value, "")


def _label(point: dict[str, Any]) -> str:
    return ",".join(f"{k}={_short(v)}" for k, v in point.items()) or "base"


def _entries(table: Any, where: str) -> dict[str, Any]:
    """``{"section.key": value}`` of a ``[set]`` or ``[grid]`` table, quoted dotted keys
    or sub-tables; ValueError naming ``where`` for anything else. The value of a quoted
    dotted key may itself be a table (``"env.randomize" = {action_delay = 2}``)."""
    if not isinstance(table, dict):
        raise ValueError(f"{where} must be a table ([{where}]), got {table!r}")
    out: dict[str, Any] = {}
    for key, value in table.items():
        if isinstance(value, dict) and "." not in key:
            for sub, v in value.items():
                if isinstance(v, dict):
                    raise ValueError(f"{where}: {key}.{sub}: expected section.key = value, got a table")
                out[f"{key}.{sub}"] = v
        else:
            section, dot, name = key.partition(".")
            if not dot or not section or not name:
                raise ValueError(f"{where}: {key}: expected a section.key name (e.g. ppo.learning_rate)")
            out[key] = value
    for key in out:
        if key == "run.seed":
            raise ValueError(f"{where}: run.seed: the seeds are sweep.seeds")
    return out


def _number(sweep: dict[str, Any], key: str, default: float, integer: bool = False, positive: bool = False) -> Any:
    value = sweep.get(key, default)
    ok = (isinstance(value, int) or (isinstance(value, float) and not integer)) and not isinstance(value, bool)
    if not ok or not math.isfinite(value) or value < 0 or (positive and value == 0):
        kind = "an integer" if integer else "a number"
        raise ValueError(f"sweep.{key}: expected {kind} {'>' if positive else '>='} 0, got {value!r}")
    return value


def load_sweep(path: Path, *, out: Path | None = None, overrides: list[str] | tuple[str, ...] = ()) -> Sweep:
    """Reads and checks a sweep file and every trial's training config. ``out`` replaces
    ``sweep.out``; ``overrides`` (``section.key=value`` texts, as ``zagi train --set``) are
    applied to every trial after ``[set]``. ValueError naming the entry that is wrong."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError as e:
        raise ValueError(f"config: no file {path}") from e
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"config: {path} is not valid TOML ({e})") from e
    unknown = sorted(set(data) - _TABLES)
    if unknown:
        raise ValueError(f"{unknown[0]}: unknown table; a sweep file has [sweep], [set], [grid] and [cells]")
    sweep = data.get("sweep", {})
    if not isinstance(sweep, dict):
        raise ValueError(f"sweep must be a table ([sweep]), got {sweep!r}")
    bad = sorted(set(sweep) - _SWEEP_KEYS)
    if bad:
        raise ValueError(f"sweep.{bad[0]}: unknown field; [sweep] has {', '.join(sorted(_SWEEP_KEYS))}")

    seeds = sweep.get("seeds")
    if (not isinstance(seeds, list) or not seeds
            or any(isinstance(s, bool) or not isinstance(s, int) for s in seeds) or len(set(seeds)) != len(seeds)):
        raise ValueError(f"sweep.seeds: expected a non-empty list of distinct integers (run.seed values), got {seeds!r}")
    base_text = sweep.get("train_config")
    if base_text is not None and (not isinstance(base_text, str) or not base_text):
        raise ValueError(f"sweep.train_config: expected a path, got {base_text!r}")
    base = DEFAULT_CONFIG if base_text is None else (path.parent / base_text).resolve()
    out_text = sweep.get("out", str(Path("out") / "sweep" / path.stem))
    if not isinstance(out_text, str) or not out_text:
        raise ValueError(f"sweep.out: expected a folder, got {out_text!r}")
    folder = Path(out_text) if out is None else Path(out)

    fixed = [f"{k}={toml_value(v, f'set: {k}')}" for k, v in _entries(data.get("set", {}), "set").items()]
    for text in overrides:
        section, key, _ = parse_override(text)
        if f"{section}.{key}" == "run.seed":
            raise ValueError("set: run.seed: the seeds are sweep.seeds")
    grid = _entries(data.get("grid", {}), "grid")
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            raise ValueError(f"grid: {key}: expected a non-empty list of values, got {values!r}")
    clash = sorted({parse_override(t)[0] + "." + parse_override(t)[1] for t in overrides} & set(grid))
    if clash:
        raise ValueError(f"set: {clash[0]}: the entry is a grid entry of the sweep")

    # Checked entry by entry first, so that an error names the table of the entry it is about.
    common = [*fixed, *overrides]
    _load(base, common, "set")
    for key, values in grid.items():
        for value in values:
            _load(base, [*common, f"{key}={toml_value(value, f'grid: {key}')}"], "grid")
    trials: list[Trial] = []
    names: set[str] = set()
    for combo in itertools.product(*grid.values()):
        point = dict(zip(grid, combo))
        for seed in seeds:
            texts = [*common, *(f"{k}={toml_value(v, f'grid: {k}')}" for k, v in point.items()), f"run.seed={seed}"]
            config = _load(base, texts, f"grid: {_label(point)}, seed {seed}" if point else f"sweep.seeds: {seed}")
            name = _UNSAFE.sub("_", f"{_label(point) + '_' if point else ''}seed={seed}")
            if name in names:
                raise ValueError(f"grid: two trials would share the folder trials/{name}; give values that differ in "
                                 "their printed form")
            names.add(name)
            trials.append(Trial(name, seed, point, texts, config))
    return Sweep(
        path=path,
        train_config=Path(base),
        out=folder,
        seeds=list(seeds),
        fixed=[*fixed, *overrides],
        grid=grid,
        cpus_per_trial=float(_number(sweep, "cpus_per_trial", 1, positive=True)),
        gpus_per_trial=float(_number(sweep, "gpus_per_trial", 0)),
        max_concurrent_trials=int(_number(sweep, "max_concurrent_trials", 0, integer=True)),
        trials=trials,
        cells=cells_from_table(data["cells"]) if "cells" in data else None,
    )


def _load(base: Path, texts: list[str], where: str) -> TrainConfig:
    try:
        return load_config(base, texts)
    except ValueError as e:
        raise ValueError(f"{where}: {e}") from e


def _train_command(base: Path, overrides: list[str], out: Path) -> str:
    """The ``zagi train`` command that repeats a trial."""
    words = ["zagi", "train", "--config", str(base)]
    for text in overrides:
        words += ["--set", text]
    words += ["--out", str(out), "--logs", str(out / "logs")]
    return " ".join(shlex.quote(w) for w in words)


def _run_trial(config: dict[str, Any], specs: dict[str, dict[str, Any]]) -> None:
    """Tune's function trainable: the ``zagi.train.train`` of the trial ``config["trial"]``
    (a name of ``specs``)."""
    from ray import tune

    from zagi import train

    trial = specs[config["trial"]]
    folder = Path(trial["folder"])
    if folder.is_dir():  # an unfinished earlier try: start afresh
        shutil.rmtree(folder)
    record = train.train(load_config(Path(trial["base"]), trial["overrides"]), folder, logs=folder / "logs",
                         progress=False, verbose=False, command=trial["command"])
    tune.report({"final_success_rate": record["final_eval"]["success_rate"],
                 "best_success_rate": record["best_eval_success_rate"], "timesteps": record["timesteps"]})


def _error_line(error: BaseException) -> str:
    """The last line of an error's text: the exception that ended the trial."""
    lines = [line.strip() for line in str(error).strip().splitlines() if line.strip()]
    return lines[-1] if lines else type(error).__name__


def _tune(sweep: Sweep, todo: list[Trial], address: str | None, progress: bool) -> dict[str, dict[str, Any]]:
    """Runs ``todo`` as Tune trials; the failed ones' errors by trial name."""
    from zagi.distributed import connect

    started = connect(address)
    try:
        from ray import tune

        out = sweep.out.resolve()
        specs = {t.name: {"folder": str(out / "trials" / t.name), "base": str(sweep.train_config), "overrides": t.overrides,
                          "command": _train_command(sweep.train_config, t.overrides, out / "trials" / t.name)}
                 for t in todo}
        resources = {"cpu": sweep.cpus_per_trial, "gpu": sweep.gpus_per_trial}
        tuner = tune.Tuner(
            tune.with_resources(tune.with_parameters(_run_trial, specs=specs), resources),
            param_space={"trial": tune.grid_search(list(specs))},
            tune_config=tune.TuneConfig(
                max_concurrent_trials=sweep.max_concurrent_trials or None,
                trial_name_creator=lambda t: str(t.config["trial"]),
                trial_dirname_creator=lambda t: str(t.config["trial"]),
                # One process per concurrent trial, kept for the next: torch and SB3 load once.
                reuse_actors=True,
            ),
            run_config=tune.RunConfig(
                name=time.strftime("run-%Y%m%d-%H%M%S"),
                storage_path=str(out / "tune"),
                failure_config=tune.FailureConfig(max_failures=0),
                verbose=1 if progress else 0,
            ),
        )
        grid = tuner.fit()
        errors: dict[str, dict[str, Any]] = {}
        for i in range(len(grid)):
            result = grid[i]
            if result.error is not None:
                name = str(result.config["trial"]) if result.config else "?"
                errors[name] = {"error": _error_line(result.error), "error_file": str(Path(result.path) / "error.txt")}
        return errors
    finally:
        if started:
            import ray

            ray.shutdown()


def run_sweep(sweep: Sweep, *, address: str | None = None, progress: bool = True) -> dict[str, Any]:
    """Runs the sweep's unfinished trials on Ray (``address`` as ``ray.init`` takes it; a
    process that already called ``ray.init`` keeps its Ray), then writes and returns the
    summary (``summarize_sweep``). Finished trials are skipped; when all are, Ray is not
    started."""
    sweep.out.mkdir(parents=True, exist_ok=True)
    todo = [t for t in sweep.trials if not sweep.finished(t)]
    skipped = [t.name for t in sweep.trials if sweep.finished(t)]
    errors = _tune(sweep, todo, address, progress) if todo else {}
    summary = summarize_sweep(sweep, errors, ran=[t.name for t in todo], skipped=skipped)
    if sweep.cells is not None:
        finished = [{"name": t.name, "label": t.label, "seed": t.seed, "folder": sweep.folder(t), "policy": t.config.policy}
                    for t in sweep.trials if sweep.finished(t)]
        summary["cells"] = score_cells(sweep.out, sweep.cells, finished, ray=address, progress=progress)
    return summary


def _curve(folder: Path) -> tuple[list[float], list[float]]:
    with open(folder / "learning_curve.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return [float(r["timesteps"]) for r in rows], [float(r["success_rate"]) for r in rows]


def _across(values: dict[int, float]) -> dict[str, Any]:
    """IQM across seeds, its bootstrap interval and the per-seed values."""
    v = list(values.values())
    lo, hi = bootstrap_interval(v)
    clean = (lambda x: None if not math.isfinite(x) else x)
    return {"iqm": clean(iqm(v)), "ci95": [clean(lo), clean(hi)], "per_seed": {str(s): x for s, x in values.items()}}


def summarize_sweep(sweep: Sweep, errors: dict[str, dict[str, Any]] | None = None, *, ran: list[str] | None = None,
                    skipped: list[str] | None = None) -> dict[str, Any]:
    """Writes ``summary.json``, ``summary.md`` and ``curves.png`` from the trial folders
    (``errors``: the failed trials' errors by name) and returns the summary."""
    errors = errors or {}
    configs: list[dict[str, Any]] = []
    curves: list[dict[str, Any]] = []
    by_label: dict[str, list[Trial]] = {}
    for t in sweep.trials:
        by_label.setdefault(t.label, []).append(t)
    for label, trials in by_label.items():
        final: dict[int, float] = {}
        best: dict[int, float] = {}
        fall: dict[int, float] = {}
        seeds_curve: dict[int, tuple[list[float], list[float]]] = {}
        failed, missing = [], []
        for t in trials:
            folder = sweep.folder(t)
            if sweep.finished(t):
                record = json.loads((folder / FINISHED).read_text())
                final[t.seed] = float(record["final_eval"]["success_rate"])
                best[t.seed] = float(record["best_eval_success_rate"])
                seeds_curve[t.seed] = _curve(folder)
                fall[t.seed] = smoothed_fall(seeds_curve[t.seed][1])
            elif t.name in errors:
                failed.append({"trial": t.name, "seed": t.seed, **errors[t.name]})
            else:
                missing.append(t.name)
        entry = {
            "label": label,
            "grid": trials[0].point,
            "trials": [t.name for t in trials],
            "seeds": [t.seed for t in trials],
            "finished": len(final),
            "final_success": _across(final),
            "best_success": _across(best),
            "smoothed_fall": _across(fall),
            "failed": failed,
            "not_run": missing,
        }
        if seeds_curve:
            # The evaluation steps every finished seed has (the same for one config).
            common = sorted(set.intersection(*(set(s) for s, _ in seeds_curve.values())))
            rates = {seed: [dict(zip(s, r))[x] for x in common] for seed, (s, r) in seeds_curve.items()}
            matrix = list(rates.values())
            lo, hi = bootstrap_interval(matrix)
            mid = iqm(matrix)
            entry["curve"] = {"timesteps": common, "iqm": list(map(float, mid)), "ci95_lo": list(map(float, lo)),
                              "ci95_hi": list(map(float, hi))}
            curves.append({"label": label, "timesteps": common, "iqm": mid, "lo": lo, "hi": hi, "seeds": rates})
        configs.append(entry)
    summary = {
        "sweep": str(sweep.path),
        "train_config": str(sweep.train_config),
        "seeds": sweep.seeds,
        "set": sweep.fixed,
        "grid": sweep.grid,
        "trials": len(sweep.trials),
        "finished": sum(c["finished"] for c in configs),
        "failed": [f for c in configs for f in c["failed"]],
        "ran": ran or [],
        "skipped": skipped or [],
        "statistic": ("evaluation success rate of each seed's run (final: the last evaluation; best: the best "
                      f"evaluation; fall: the best mean of {FALL_WINDOW} consecutive evaluations minus the mean of the "
                      f"last {FALL_WINDOW}, zagi.metrics.smoothed_fall), across seeds: interquartile mean and 95 % "
                      f"percentile-bootstrap interval over the seeds ({BOOTSTRAP_REPS} resamples; Agarwal et al. 2021)"),
        "configs": configs,
    }
    out = sweep.out
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(summary, indent=1, allow_nan=False) + "\n")
    (out / "summary.md").write_text(markdown_summary(summary))
    plots.plot_sweep_curves(out / "curves.png", curves)
    return summary


def _pct(x: float | None) -> str:
    return "–" if x is None else f"{100 * x:.0f}%"


def _figure(stats: dict[str, Any]) -> str:
    lo, hi = stats["ci95"]
    if stats["iqm"] is None:
        return "–"
    return f"{_pct(stats['iqm'])} ({100 * lo:.0f}–{100 * hi:.0f})"


def markdown_summary(summary: dict[str, Any]) -> str:
    """The summary table: one row per configuration, then the failed trials."""
    lines = [
        "| config | seeds finished | final success IQM (95 % CI) | best success IQM (95 % CI) | final per seed "
        f"| best per seed | fall of the {FALL_WINDOW}-evaluation mean, per seed (points) |",
        "|---|---|---|---|---|---|---|",
    ]
    for c in summary["configs"]:
        per = {k: ", ".join(f"{s}: {_pct(v)}" for s, v in c[k]["per_seed"].items()) or "–"
               for k in ("final_success", "best_success")}
        falls = c.get("smoothed_fall", {"per_seed": {}})["per_seed"]
        fall = ", ".join(f"{s}: {100 * v:.0f}" for s, v in falls.items()) or "–"
        lines.append(f"| {c['label']} | {c['finished']}/{len(c['seeds'])} | {_figure(c['final_success'])} "
                     f"| {_figure(c['best_success'])} | {per['final_success']} | {per['best_success']} | {fall} |")
    text = "\n".join(lines) + "\n\n" + summary["statistic"] + ".\n"
    if summary["failed"]:
        text += "\nFailed trials:\n" + "".join(f"- {f['trial']} (seed {f['seed']}): {f['error']} ({f['error_file']})\n"
                                               for f in summary["failed"])
    missing = [n for c in summary["configs"] for n in c["not_run"]]
    if missing:
        text += "\nNot run: " + ", ".join(missing) + "\n"
    return text
