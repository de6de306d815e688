"""The ``zagi`` command line: the project's main jobs.

    zagi demo      the main job: PID, LQR, PPO and residual PPO on identical seeded landings
                   (``zagi evaluate`` with 20 episodes per cell, into out/demo/evaluate)
    zagi fly       a 6-DoF flight from trim in light turbulence, then PID and LQR autolands
                   (--plant, default realistic)
    zagi trim      trim (and optionally the flight modes) of any model
    zagi simulate  the thesis' simulations with the PID or LQR autopilot (the landing on
                   --plant, default realistic; the cruise scenarios on the thesis' plant)
    zagi train     PPO on ZagiLanding-v0 from a config (default: the shipped one)
    zagi evaluate  PID, LQR, PPO and residual PPO on identical seeded landings over
                   turbulence x crosswind (--randomize: on plant variations)
                   (--ray [ADDRESS]: as Ray tasks, on a local Ray or a cluster; same results)
    zagi sweep     zagi train over seeds x a config grid as Ray Tune trials, summarized
                   across seeds (interquartile mean, bootstrap interval), each seed scored
                   on evaluation cells with the median seed named ([cells])

The commands that land default to the realistic plant (``--plant``, docs/plant.md) and
the Zagi (``--airframe``), and their output names both. ``--model`` (and
``--residual-model``, ``zagi train --init``) takes a shipped model's name
(``zagi.policies.shipped_models()``, from any working directory) or a model folder's path.
Progress bars are drawn only where stdout and stderr are terminals (a piped log gets none).

Bad input is a usage error, exit status 2: argparse refuses malformed options (a seed
outside 0 ... 2**64 - 1, a non-finite number, a sideslip limit outside 1 to 90 deg), and a
ValueError of the core or of a config is one line ``zagi <command>: error: ...`` naming the
argument. Output folders are created and checked writable before any work, so a run never
fails at its end for them.
``zagi sweep`` exits with status 1 when trials failed (listed in its summary), having run the
others.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import json
import math
import shlex
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import zagi
from zagi import evaluate, simulate
from zagi.evaluate import MAX_SEED
from zagi.metrics import count, format_rate
from zagi.policies import AUTOPILOTS, model_folder, shipped_folders, shipped_models

T = TypeVar("T")

#: ``zagi demo``: the evaluation the README calls the main job (``make demo`` runs it).
DEMO_EPISODES = 20
DEMO_OUT = "out/demo/evaluate"


def package_version() -> str:
    """The installed distribution's version; ``zagi.__version__`` where there is no
    metadata (the package imported from a source tree that was never installed)."""
    try:
        return importlib.metadata.version("zagi")
    except importlib.metadata.PackageNotFoundError:
        return zagi.__version__


def finite_float(text: str) -> float:
    """argparse type: a finite number (argparse names the option in its error)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def seed_value(text: str) -> int:
    """argparse type: a seed, an integer in 0 ... 2**64 - 1 (the core's seeds are u64)."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 0 <= value <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"expected an integer from 0 to 2**64 - 1, got {text!r}")
    return value


def sideslip_degrees(text: str) -> float:
    """argparse type: ``--sideslip-limit`` in degrees, 1 to 90, or 0 for none; an error
    quotes the value as typed, in degrees."""
    value = finite_float(text)
    if value != 0 and not 1 <= value <= 90:
        raise argparse.ArgumentTypeError(f"{text.strip()} deg is outside 1 to 90 deg (0: none)")
    return value


def show_progress(args: argparse.Namespace) -> bool:
    """Whether a command draws its progress bar: not with ``--no-progress``, and only where
    stdout and stderr (the bar's stream) are terminals, so a piped or redirected log gets
    no bar."""
    return not args.no_progress and _is_terminal(sys.stdout) and _is_terminal(sys.stderr)


def _is_terminal(stream: Any) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # no isatty, or a closed stream
        return False


def _model_names() -> str:
    """The shipped models' names, for the help texts."""
    return ", ".join(shipped_models())


def writable_folder(path: str | Path, option: str) -> Path:
    """The folder ``path``, created if missing and checked writable by creating and
    removing a temporary file in it; ValueError naming ``option`` where it cannot be."""
    folder = Path(path)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        what = "it is a file" if folder.is_file() else e.strerror or str(e)
        raise ValueError(f"{option}: cannot create the folder {folder} ({what})") from e
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as e:
        raise ValueError(f"{option}: cannot write to the folder {folder} ({e.strerror or e})") from e
    return folder


def _trim_report(args: argparse.Namespace) -> dict:
    radius = math.inf if args.radius is None else args.radius
    airframe = zagi.Airframe.named(args.airframe)
    trim = zagi.trim(args.va, gamma=math.radians(args.gamma), radius=radius, model=args.model, airframe=airframe)
    report = {
        "airframe": args.airframe,
        "model": args.model,
        "va": args.va,
        "gamma_deg": args.gamma,
        "radius": None if math.isinf(radius) else radius,
        "state": trim.state,
        "controls": trim.controls,
        "alpha": trim.alpha,
        "beta": trim.beta,
        "phi": trim.phi,
        "theta": trim.theta,
        "residual": trim.residual,
    }
    if args.modes:
        if args.model != "six_dof":
            raise ValueError("modes: only the six_dof model has flight modes")
        report["modes"] = zagi.linearize(trim).modes()
    return report


def _print_trim(report: dict) -> None:
    radius = "straight" if report["radius"] is None else f"R = {report['radius']:g} m"
    print(f"trim of the {report['airframe']} {report['model']}: Va = {report['va']:g} m/s, gamma = {report['gamma_deg']:g} deg, {radius}")
    for key in ("alpha", "beta", "phi", "theta"):
        if report[key] is not None:
            print(f"  {key:<8} {report[key]:+.6f} rad  ({math.degrees(report[key]):+8.3f} deg)")
    print("  state:")
    for name, value in report["state"].items():
        print(f"    {name:<8} {value:+.6f}")
    print("  controls:")
    for name, value in report["controls"].items():
        unit = "" if name in ("delta_t", "thrust", "c_l", "u1", "a_lon", "a_lat") else f"  ({math.degrees(value):+8.3f} deg)"
        print(f"    {name:<12} {value:+.6f}{unit}")
    print(f"  residual {report['residual']:.3e}")
    if "modes" in report:
        print(f"\n  {'subsystem':<13}{'mode':<14}{'eigenvalue':>26}{'wn':>10}{'zeta':>9}{'tau [s]':>10}")
        for m in report["modes"]:
            eig = f"{m['real']:+.4f} {'+' if m['imag'] >= 0 else '-'} {abs(m['imag']):.4f}j"
            tau = "" if m["time_constant"] is None else f"{m['time_constant']:.3f}"
            print(f"  {m['subsystem']:<13}{m['name']:<14}{eig:>26}{m['wn']:>10.4f}{m['zeta']:>9.4f}{tau:>10}")


def cmd_trim(args: argparse.Namespace) -> int:
    report = _trim_report(args)
    if args.json:
        print(json.dumps(report, indent=2, allow_nan=False))
    else:
        _print_trim(report)
    return 0


def _outcome(outcome: str, reason: str | None) -> str:
    """``fail (off_strip)``: an outcome with its reason, where the reason says more."""
    return outcome if reason in (None, "", outcome) else f"{outcome} ({reason})"


def _simulation_line(scenario: str, controller: str, report: dict) -> str:
    """One scenario's line: its airframe and plant, then the metrics and, for the landing,
    the touchdown and its outcome with the reason (or how the episode ended without one)."""
    m = report["metrics"]
    plant = f"{report.get('plant', 'ideal')} plant"
    if report.get("sensors") not in (None, "ideal"):
        plant += f", {report['sensors']} sensors"
    line = (f"{report.get('airframe', 'zagi'):<5} {plant:<15} {scenario:<14} {controller:<4} "
            f"altitude RMS {m['altitude_rms']:.3f} m, airspeed RMS {m['airspeed_rms']:.3f} m/s, "
            f"path RMS {m['path_rms']:.3f} m")
    landing, end = report["landing"], report.get("end")
    if landing is not None:
        td, verdict = landing["touchdown"], landing["verdict"]
        line += (f"; touchdown sink {td['sink_rate']:.2f} m/s, x {td['along_track']:+.1f} m, "
                 f"y {td['lateral']:+.2f} m, roll {math.degrees(td['roll']):+.1f} deg: "
                 f"{_outcome(verdict['outcome'], verdict.get('reason'))}")
    elif end is not None:
        line += f"; no touchdown: {_outcome(end['outcome'], end.get('reason'))}"
    return line


def cmd_simulate(args: argparse.Namespace) -> int:
    scenarios = simulate.SCENARIOS if args.scenario == "all" else (args.scenario,)
    controllers = simulate.CONTROLLERS if args.controller == "all" else (args.controller,)
    out = writable_folder(args.out, "--out")
    for scenario in scenarios:
        for controller in controllers:
            # The plant options are the landing's (the realistic plant by default, as zagi
            # evaluate and zagi fly); the cruise scenarios are the thesis' own, on its plant.
            plant = {"plant": args.plant or "realistic", "sensors": args.sensors} if scenario == "landing" else {}
            report = simulate.simulate_to(out, scenario, controller, turbulence=args.turbulence,
                                          crosswind=args.crosswind, seed=args.seed, airframe=args.airframe, **plant)
            print(_simulation_line(scenario, controller, report))
    if any(s in simulate.CRUISE for s in scenarios):
        ignored = [f"--{n} {v}" for n, v in (("plant", args.plant), ("sensors", args.sensors)) if v not in (None, "ideal")]
        print(f"the thesis' cruise scenarios ({', '.join(simulate.CRUISE)}) always fly the thesis' plant, ideal"
              + (f" ({' and '.join(ignored)} applies to the landing only)" if ignored else ""))
    print(f"wrote CSV, PNG and JSON files to {out}")
    return 0


def cmd_fly(args: argparse.Namespace) -> int:
    from zagi.demo import run_demo

    run_demo(writable_folder(args.out, "--out"), seed=args.seed, plant=args.plant)
    return 0


def cmd_train(args: argparse.Namespace) -> int:
    from zagi import train

    # The model to start from is checked first: nothing is printed before a bad --init.
    init = None if args.init is None else model_folder(args.init, "--init")
    config = train.load_config(train.DEFAULT_CONFIG if args.config is None else Path(args.config),
                               [*args.set, *_airframe_override(args)])
    out = writable_folder(args.out, "--out")
    logs = writable_folder(train.default_logs(out) if args.logs is None else args.logs, "--logs")
    command = "zagi " + " ".join(shlex.quote(a) for a in (args.argv or []))
    record = train.train(config, out, logs=logs, progress=show_progress(args), verbose=not args.quiet,
                         command=command, init=init)
    final = record["final_eval"]
    n = final["episodes"]
    print(f"trained {record['timesteps']} steps in {record['wall_time_s']:.0f} s "
          f"({record['train_steps_per_s']:.0f} steps/s); final evaluation on {n} episodes: "
          f"success {format_rate(count(final['success_rate'], n), n)} (95 % interval), good {final['good_rate']:.0%}, "
          f"return {final['return_mean']:.2f}")
    print(f"wrote the model, its normalization statistics, config and learning curve to {out}")
    return 0


def _list(text: str, convert: Callable[[str], T], name: str) -> list[T]:
    try:
        return [convert(v.strip()) for v in text.split(",") if v.strip()]
    except ValueError as e:
        raise ValueError(f"{name}: cannot read {text!r} ({e})") from e


def cmd_evaluate(args: argparse.Namespace) -> int:
    """``zagi evaluate``, and ``zagi demo`` (the same with the demo's defaults; without
    ``--airframe`` it flies every airframe, each into a folder of its name)."""
    airframes = zagi.AIRFRAMES if args.airframe is None else (args.airframe,)
    runs = []
    for airframe in airframes:
        grid = {
            "policies": _list(_default_policies(args, airframe) if args.policies is None else args.policies, str,
                              "policies"),
            "turbulence": _list(args.turbulence, str, "turbulence"),
            "crosswinds": _list(args.crosswind, float, "crosswind"),
            "episodes": args.episodes,
            "seed": args.seed,
            "tracks": args.trajectories,
            "model": None if args.model is None else model_folder(args.model, "--model"),
            "residual_model": None if args.residual_model is None else model_folder(args.residual_model,
                                                                                      "--residual-model"),
        }
        plant = {"plant": args.plant, "sensors": args.sensors, "randomize": _randomize(args.randomize),
                 "action_delay": args.action_delay, "sideslip_limit": _sideslip_limit(args.sideslip_limit),
                 "airframe": airframe}
        evaluate.plant_keywords(**plant)
        # The grid's arguments are checked before the folder is made, the folder before any flying.
        evaluate.check_grid(**grid, airframe=airframe)
        runs.append((airframe, grid, plant))
    evaluate.check_ray(args.ray, args.block)
    out = writable_folder(args.out, "--out")
    demo = args.command == "demo"
    documents, folders = {}, {}
    for airframe, grid, plant in runs:
        folder = out if len(runs) == 1 else writable_folder(str(out / airframe), "--out")
        document = evaluate.evaluate(folder, **grid, **plant, progress=show_progress(args), ray=args.ray,
                                     block=args.block)
        documents[airframe], folders[airframe] = document, folder
        if demo:  # every cell is in results.md; the demo ends with the headline instead
            print(f"wrote results.json, results.md (every cell), episodes.csv and the plots to {folder}")
            continue
        print(f"\n## {airframe}\n")
        print(evaluate.markdown_table(document))
        print(f"wrote results.json, results.md, episodes.csv and the plots to {folder}")
    if demo:
        print(demo_summary(documents, folders, args.episodes))
    return 0


def demo_summary(documents: dict[str, dict[str, Any]], folders: dict[str, Path], episodes: int) -> str:
    """The end of ``zagi demo``: the README's headline table of the demo's own evaluations
    (each airframe x policy over calm, light and moderate turbulence at 4 m/s crosswind) and
    the paths of the figures it wrote."""
    from zagi import headline

    lines = [f"\nSuccess with a {headline.CROSSWIND:g} m/s crosswind, {episodes} episodes per cell (95 % Wilson "
             "intervals; every cell in each folder's results.md):", "", headline.table_of(documents).rstrip("\n"),
             "", "Figures:"]
    lines += [f"  {folders[airframe] / name}" for airframe in documents for name in evaluate.FIGURES]
    return "\n".join(lines)


def _default_policies(args: argparse.Namespace, airframe: str) -> str:
    """The default policies: on each airframe the autopilots (designed for any airframe) and
    the learned policies whose model ships for it (``zagi.policies.shipped_folders``: on the Zagi
    its PPO and residual, on the X8 its PPO) or is given."""
    shipped = shipped_folders(airframe)
    flown = {*AUTOPILOTS, *shipped, *(name for name, given in (("ppo", args.model), ("residual", args.residual_model))
                                      if given is not None)}
    return ",".join(name for name in evaluate.DEFAULT_POLICIES if name in flown)


def _sideslip_limit(degrees: float | None) -> bool | float | None:
    """``--sideslip-limit DEG``: the env's ``sideslip_limit`` in rad; 0 for none."""
    if degrees is None:
        return None
    return False if degrees == 0 else math.radians(degrees)


def _randomize(text: str | None) -> Any:
    """``--randomize``: "true" (the default widths) or a JSON object of widths."""
    if text is None:
        return None
    try:
        value = json.loads(text)
    except json.JSONDecodeError as e:
        raise ValueError(f"randomize: expected true or a JSON object such as '{{\"airframe\": 0.2}}', got {text!r}") from e
    if not (value is True or isinstance(value, dict)):
        raise ValueError(f"randomize: expected true or a JSON object of widths, got {text!r}")
    return value


def _add_evaluate_arguments(ev: argparse.ArgumentParser, episodes: int, out: str, airframe: str | None) -> None:
    """The options of ``zagi evaluate`` (and ``zagi demo``, with its own defaults)."""
    ev.add_argument("--policies", default=None,
                    help=f"comma-separated: {', '.join(evaluate.POLICIES)} (default: {','.join(evaluate.DEFAULT_POLICIES)} on "
                         "the Zagi, whose learned models ship; pid,lqr and any learned policy whose model is given on "
                         "another airframe)")
    ev.add_argument("--episodes", type=int, default=episodes, help=f"episodes per cell and policy (default {episodes})")
    ev.add_argument("--turbulence", default=",".join(evaluate.TURBULENCE),
                    help=f"level(s), comma-separated: {', '.join(zagi.TURBULENCE_LEVELS)}")
    ev.add_argument("--crosswind", default=",".join(f"{w:g}" for w in evaluate.CROSSWINDS),
                    help="steady crosswind(s) from the right, m/s, comma-separated")
    ev.add_argument("--seed", type=seed_value, default=0, help="episode k of every cell is reset with seed + k")
    ev.add_argument("--model", default=None, metavar="NAME_OR_FOLDER",
                    help=f"the PPO model: a shipped model's name ({_model_names()}) or a model folder "
                         "(default: ppo_zagi_landing, the shipped PPO)")
    ev.add_argument("--residual-model", default=None, metavar="NAME_OR_FOLDER",
                    help=f"the residual PPO model: a shipped model's name ({_model_names()}) or a model folder "
                         "(default: residual_lqr_zagi_landing, the shipped one)")
    ev.add_argument("--trajectories", type=int, default=3, help="episodes per policy drawn in trajectories.png")
    ev.add_argument("--out", default=out, help=f"folder for results.json, results.md, episodes.csv and plots (default {out})")
    ev.add_argument("--plant", default="realistic", choices=zagi.PLANTS,
                    help="the plant preset (docs/plant.md; default realistic)")
    ev.add_argument("--airframe", default=airframe, choices=zagi.AIRFRAMES,
                    help=f"the airframe flown (docs/airframes.md; default {airframe or 'each in turn'})")
    ev.add_argument("--sensors", default=None, choices=zagi.SENSOR_SUITES,
                    help="the sensors behind the observation (default: the plant's, ideal)")
    ev.add_argument("--randomize", default=None, metavar="JSON",
                    help="fly every episode on a plant drawn from its seed: true (the default widths) or a JSON "
                         "object of widths, e.g. '{\"airframe\": 0.2, \"actuators\": 0.5}' (docs/plant.md)")
    ev.add_argument("--action-delay", type=int, default=None, metavar="STEPS",
                    help="control steps (20 ms each) of transport delay from action to servo (default: the plant's, 0)")
    ev.add_argument("--sideslip-limit", type=sideslip_degrees, default=None, metavar="DEG",
                    help="|sideslip| past which an episode ends in the air, deg, 1 to 90; 0 for none (default: the "
                         "plant's, 25 for realistic, none for ideal; docs/plant.md)")
    ev.add_argument("--no-progress", action="store_true", help="no progress bar (none either where the output is not a terminal)")
    _add_ray_argument(ev, "fly the grid as Ray tasks of --block episodes (the same results as without)")
    ev.add_argument("--block", type=int, default=None,
                    help="episodes per Ray task with --ray (default 25): smaller blocks spread a small grid wider")
    ev.set_defaults(func=cmd_evaluate)


def _add_airframe_argument(parser: argparse.ArgumentParser, default: str | None = "zagi") -> None:
    what = "default zagi" if default else "default: the config's, else zagi"
    parser.add_argument("--airframe", default=default, choices=zagi.AIRFRAMES,
                        help=f"the airframe flown (docs/airframes.md; {what})")


def _airframe_override(args: argparse.Namespace) -> list[str]:
    """``--airframe`` of train and sweep as the config override ``env.airframe``."""
    return [] if args.airframe is None else [f'env.airframe="{args.airframe}"']


def _add_ray_argument(parser: argparse.ArgumentParser, what: str) -> None:
    parser.add_argument("--ray", nargs="?", const="", default=None, metavar="ADDRESS",
                        help=f"{what}; ADDRESS as ray.init takes it: HOST:PORT of a cluster's head, ray://HOST:10001, "
                             "auto or local; none: RAY_ADDRESS, a Ray started on this machine, else a new local Ray")


def _add_simulate(sub: argparse._SubParsersAction) -> None:
    sim = sub.add_parser("simulate", help="the thesis' simulations with the PID or LQR autopilot")
    sim.add_argument("--scenario", required=True, choices=[*simulate.SCENARIOS, "all"],
                     help="the simulation: the thesis' cruise scenarios (straight, turn, climbing-turn), the landing, "
                          "or all four")
    sim.add_argument("--controller", required=True, choices=[*simulate.CONTROLLERS, "all"],
                     help="the autopilot: pid, lqr, or all (each in turn)")
    sim.add_argument("--turbulence", default="none", choices=zagi.TURBULENCE_LEVELS,
                     help="the Dryden turbulence level (MIL-F-8785C; default none)")
    sim.add_argument("--crosswind", type=finite_float, default=0.0, help="steady crosswind from the right, m/s")
    sim.add_argument("--seed", type=seed_value, default=1, help="seed of the Dryden gusts, 0 ... 2**64 - 1")
    sim.add_argument("--plant", default=None, choices=zagi.PLANTS,
                     help="the landing's plant (docs/plant.md; default realistic, as zagi evaluate and zagi fly); "
                          "the cruise scenarios always fly the thesis' plant, ideal")
    sim.add_argument("--sensors", default=None, choices=zagi.SENSOR_SUITES,
                     help="the landing's sensors (default: the plant's, ideal)")
    _add_airframe_argument(sim)
    sim.add_argument("--out", required=True, help="folder for the CSV, PNG and JSON files")
    sim.set_defaults(func=cmd_simulate)


def _add_trim(sub: argparse._SubParsersAction) -> None:
    trim = sub.add_parser("trim", help="trim a model and optionally list its flight modes")
    trim.add_argument("--va", type=finite_float, required=True, help="airspeed, m/s")
    trim.add_argument("--gamma", type=finite_float, default=0.0, help="flight-path angle, degrees (+ climb)")
    trim.add_argument("--radius", type=finite_float, default=None,
                      help="turn radius, m (+ right, - left; omit for straight)")
    trim.add_argument("--model", default="six_dof", choices=["six_dof", "point_mass_3d", "coordinated_2d", "point_mass_2d"],
                      help="the flight model trimmed (default six_dof)")
    trim.add_argument("--modes", action="store_true", help="also print the flight modes (six_dof)")
    _add_airframe_argument(trim)
    trim.add_argument("--json", action="store_true", help="print JSON for scripts")
    trim.set_defaults(func=cmd_trim)


def _add_train(sub: argparse._SubParsersAction) -> None:
    tr = sub.add_parser("train", help="PPO on ZagiLanding-v0 from a config file")
    tr.add_argument("--config", default=None, help="the TOML hyperparameter file (default: the shipped zagi/data/ppo.toml)")
    tr.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                    help="override one config entry (TOML value), e.g. --set run.total_timesteps=200_000")
    tr.add_argument("--out", default="out/train/ppo", help="folder for the model, its statistics and learning curve")
    tr.add_argument("--logs", default=None, help="folder for TensorBoard logs and checkpoints (default out/train/<out name>)")
    tr.add_argument("--init", default=None, metavar="NAME_OR_FOLDER",
                    help=f"start from a trained model (weights, optimizer and normalization statistics): a shipped "
                         f"model's name ({_model_names()}) or a model folder")
    _add_airframe_argument(tr, default=None)
    tr.add_argument("--no-progress", action="store_true", help="no progress bar (none either where the output is not a terminal)")
    tr.add_argument("--quiet", action="store_true", help="no line per evaluation")
    tr.set_defaults(func=cmd_train)


def cmd_sweep(args: argparse.Namespace) -> int:
    from zagi import sweep

    config = sweep.load_sweep(Path(args.config), out=None if args.out is None else Path(args.out),
                              overrides=[*args.set, *_airframe_override(args)])
    if any(not config.finished(t) for t in config.trials):
        from zagi import distributed

        distributed.check_ray(args.ray or None)
    writable_folder(config.out, "--out")
    summary = sweep.run_sweep(config, address=args.ray or None, progress=show_progress(args))
    print(sweep.markdown_summary(summary))
    if "cells" in summary:
        from zagi.sweep_cells import markdown_cells

        print(markdown_cells(summary["cells"]))
    print(f"{len(summary['ran'])} trial(s) run, {len(summary['skipped'])} finished before and skipped; "
          f"wrote the trials, summary.json, summary.md and curves.png to {config.out}")
    if summary["failed"]:
        names = ", ".join(f["trial"] for f in summary["failed"])
        print(f"zagi sweep: {len(summary['failed'])} of {summary['trials']} trials failed: {names} (see summary.md); "
              "rerun the same command to run them again", file=sys.stderr)
        return 1
    return 0


def _add_sweep(sub: argparse._SubParsersAction) -> None:
    sw = sub.add_parser("sweep", help="zagi train over seeds x a config grid as Ray Tune trials, summarized across seeds")
    sw.add_argument("--config", required=True, help="the sweep file (TOML), e.g. agents/sweep.toml")
    sw.add_argument("--out", default=None, help="output folder (default: the sweep file's sweep.out)")
    sw.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                    help="override one training config entry in every trial (TOML value), e.g. --set run.total_timesteps=100_000")
    _add_airframe_argument(sw, default=None)
    _add_ray_argument(sw, "the Ray cluster the trials run on")
    sw.add_argument("--no-progress", action="store_true",
                    help="no Tune progress output (none either where the output is not a terminal)")
    sw.set_defaults(func=cmd_sweep)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="zagi", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"zagi {package_version()}")
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser("demo", help=f"the main job: PID, LQR, PPO and residual PPO on identical seeded landings "
                                       f"(zagi evaluate, {DEMO_EPISODES} episodes per cell, into {DEMO_OUT})")
    _add_evaluate_arguments(demo, DEMO_EPISODES, DEMO_OUT, None)

    fly = sub.add_parser("fly", help="a 6-DoF flight from trim in light turbulence, then PID and LQR autolands")
    fly.add_argument("--out", default="out/fly", help="folder for the plot and CSV (default out/fly)")
    fly.add_argument("--seed", type=seed_value, default=1,
                     help="seed of the flight's gusts; the autolands fly seeds seed ... seed + 9")
    fly.add_argument("--plant", default="realistic", choices=zagi.PLANTS,
                     help="the plant preset flown (docs/plant.md; default realistic, as zagi evaluate)")
    fly.set_defaults(func=cmd_fly)

    _add_simulate(sub)
    _add_trim(sub)
    _add_train(sub)
    _add_sweep(sub)
    ev = sub.add_parser("evaluate", help="PID, LQR, PPO and residual PPO on identical seeded landings over a condition grid")
    _add_evaluate_arguments(ev, 100, "out/evaluate", "zagi")
    return parser


def _error(command: str, err: BaseException) -> None:
    """One line ``zagi <command>: error: ...`` on stderr, as argparse words its own errors."""
    print(f"zagi {command}: error: {' '.join(str(err).split())}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Runs one command; returns the exit status (2: bad input; 1: an I/O failure while
    working, or failed sweep trials), having written any error as one line on stderr."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as e:  # argparse has printed its usage error (or the help, the version)
        return 0 if e.code is None else e.code if isinstance(e.code, int) else 2
    args.argv = argv
    try:
        return int(args.func(args))
    except (ValueError, zagi.ZagiError) as err:
        _error(args.command, err)
        return 2
    except OSError as err:
        _error(args.command, err)
        return 1


if __name__ == "__main__":
    sys.exit(main())
