"""The training config of ``zagi train``: its schema, checks, overrides and TOML text.

A config is a TOML file (the shipped ``zagi/data/ppo.toml``, ``DEFAULT_CONFIG``) of the
tables ``[run]``, ``[vec]``, ``[ppo]``, ``[normalize]``, ``[eval]``, ``[checkpoint]`` and
``[env]`` (``ZagiLanding-v0``'s keyword arguments); every field must be given.
``load_config`` reads and checks one, with ``section.key=value`` overrides
(``parse_override``, ``zagi train --set``), into a frozen :class:`TrainConfig`;
``config_to_toml`` writes it back (``toml_value`` for one value). A bad entry is a
``ValueError`` naming it. The training itself is ``zagi.train``.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import asdict, dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from zagi import _core
from zagi.env import DEFAULTS as ENV_DEFAULTS
from zagi.env import make_task_config
from zagi.evaluate import MAX_SEED
from zagi.policies import ALGORITHMS, LEARNED

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef, import-not-found, unused-ignore]

__all__ = [
    "ADDED_FIELDS",
    "DEFAULT_CONFIG",
    "TrainConfig",
    "config_from_dict",
    "config_to_toml",
    "load_config",
    "parse_override",
    "toml_value",
]

#: The config of the shipped model (``zagi.policies.SHIPPED_MODEL``): package data
#: (zagi/data/ppo.toml), so ``zagi train`` finds it in an installed wheel too.
DEFAULT_CONFIG = Path(str(resources.files("zagi") / "data" / "ppo.toml"))


@dataclass(frozen=True)
class TrainConfig:
    """The training settings, one field per TOML entry (``section.key``)."""

    # [run]
    seed: int
    total_timesteps: int
    torch_threads: int
    device: str
    keep: str
    policy: str
    algorithm: str
    # [vec]
    n_envs: int
    max_episode_steps: int
    threads: int
    turbulence_mix: list[str]
    # [ppo]
    n_steps: int
    batch_size: int
    n_epochs: int
    learning_rate: float
    learning_rate_schedule: str
    gamma: float
    gae_lambda: float
    clip_range: float
    ent_coef: float
    vf_coef: float
    max_grad_norm: float
    target_kl: float
    net_arch_pi: list[int]
    net_arch_vf: list[int]
    activation: str
    log_std_init: float
    log_std_floor: float
    residual_scale: float
    lstm_hidden_size: int
    # [normalize]
    normalize: bool
    norm_obs: bool
    norm_reward: bool
    clip_obs: float
    clip_reward: float
    # [eval]
    eval_freq: int
    eval_episodes: int
    eval_seed: int
    # [checkpoint]
    checkpoint_freq: int
    # [env]: ZagiLanding-v0's keyword arguments
    env: dict[str, Any] = field(default_factory=dict)


# (section, key) -> (dataclass field, kind); kinds are checked in _check.
_FIELDS: dict[tuple[str, str], tuple[str, str]] = {
    ("run", "seed"): ("seed", "seed32"),
    ("run", "total_timesteps"): ("total_timesteps", "int>0"),
    ("run", "torch_threads"): ("torch_threads", "int>0"),
    ("run", "device"): ("device", "device"),
    ("run", "keep"): ("keep", "keep"),
    ("run", "policy"): ("policy", "policy"),
    ("run", "algorithm"): ("algorithm", "algorithm"),
    ("vec", "n_envs"): ("n_envs", "int>0"),
    ("vec", "max_episode_steps"): ("max_episode_steps", "int>0"),
    ("vec", "threads"): ("threads", "int>=0"),
    ("vec", "turbulence_mix"): ("turbulence_mix", "levels"),
    ("ppo", "n_steps"): ("n_steps", "int>0"),
    ("ppo", "batch_size"): ("batch_size", "int>1"),
    ("ppo", "n_epochs"): ("n_epochs", "int>0"),
    ("ppo", "learning_rate"): ("learning_rate", "float>0"),
    ("ppo", "learning_rate_schedule"): ("learning_rate_schedule", "schedule"),
    ("ppo", "gamma"): ("gamma", "fraction>0"),
    ("ppo", "gae_lambda"): ("gae_lambda", "fraction"),
    ("ppo", "clip_range"): ("clip_range", "float>0"),
    ("ppo", "ent_coef"): ("ent_coef", "float>=0"),
    ("ppo", "vf_coef"): ("vf_coef", "float>=0"),
    ("ppo", "max_grad_norm"): ("max_grad_norm", "float>0"),
    ("ppo", "target_kl"): ("target_kl", "float>=0"),
    ("ppo", "net_arch_pi"): ("net_arch_pi", "layers"),
    ("ppo", "net_arch_vf"): ("net_arch_vf", "layers"),
    ("ppo", "activation"): ("activation", "activation"),
    ("ppo", "log_std_init"): ("log_std_init", "float"),
    ("ppo", "log_std_floor"): ("log_std_floor", "float"),
    ("ppo", "residual_scale"): ("residual_scale", "fraction>0"),
    ("ppo", "lstm_hidden_size"): ("lstm_hidden_size", "int>0"),
    ("normalize", "enabled"): ("normalize", "bool"),
    ("normalize", "observations"): ("norm_obs", "bool"),
    ("normalize", "rewards"): ("norm_reward", "bool"),
    ("normalize", "clip_obs"): ("clip_obs", "float>0"),
    ("normalize", "clip_reward"): ("clip_reward", "float>0"),
    ("eval", "freq"): ("eval_freq", "int>0"),
    ("eval", "episodes"): ("eval_episodes", "int>0"),
    ("eval", "seed"): ("eval_seed", "seed64"),
    ("checkpoint", "freq"): ("checkpoint_freq", "int>0"),
}
_SECTIONS = {s for s, _ in _FIELDS} | {"env"}
#: Fields added to the config after runs were trained without them, with the value that
#: trains as those runs did: a finished sweep trial's record without one still matches
#: (``zagi.sweep``). A config file must still give every field.
ADDED_FIELDS: dict[str, Any] = {"log_std_floor": -20.0, "algorithm": "ppo", "lstm_hidden_size": 64}
_ACTIVATIONS = ("tanh", "relu")
_SCHEDULES = ("constant", "linear")


_NUMBER_RULES: dict[str, tuple[Any, str]] = {
    "float": (lambda v: True, "a finite number"),
    "float>0": (lambda v: v > 0, "a number > 0"),
    "float>=0": (lambda v: v >= 0, "a number >= 0"),
    "fraction": (lambda v: 0 <= v <= 1, "a number in [0, 1]"),
    "fraction>0": (lambda v: 0 < v <= 1, "a number in (0, 1]"),
}
_INT_BOUNDS = {"int>=0": 0, "int>0": 1, "int>1": 2}
# stable-baselines3 seeds numpy's legacy generator with run.seed, which takes 32 bits; the
# episodes' seeds (eval.seed + k) go to the core, which takes 64.
_SEED_LIMITS = {"seed32": (2**32 - 1, "2**32 - 1"), "seed64": (MAX_SEED, "2**64 - 1")}
_CHOICES = {"activation": _ACTIVATIONS, "schedule": _SCHEDULES, "device": ("cpu", "cuda", "auto"), "keep": ("best", "final"),
            "policy": LEARNED, "algorithm": ALGORITHMS}


def _check(name: str, kind: str, value: Any) -> Any:
    """The value of TOML entry ``name`` if it is of ``kind``; otherwise ValueError naming it."""
    is_int = isinstance(value, int) and not isinstance(value, bool)
    if kind in _INT_BOUNDS:
        bound = _INT_BOUNDS[kind]
        if not is_int or value < bound:
            raise ValueError(f"{name} must be an integer >= {bound}, got {value!r}")
        return int(value)
    if kind in _SEED_LIMITS:
        top, shown = _SEED_LIMITS[kind]
        if not is_int or not 0 <= value <= top:
            raise ValueError(f"{name} must be an integer from 0 to {shown}, got {value!r}")
        return int(value)
    if kind in _NUMBER_RULES:
        test, rule = _NUMBER_RULES[kind]
        if not ((is_int or isinstance(value, float)) and math.isfinite(value) and test(value)):
            raise ValueError(f"{name} must be {rule}, got {value!r}")
        return float(value)
    if kind == "bool":
        if not isinstance(value, bool):
            raise ValueError(f"{name} must be true or false, got {value!r}")
        return value
    if kind == "levels":
        levels = _core.TURBULENCE_LEVELS
        if not isinstance(value, list) or any(v not in levels for v in value):
            raise ValueError(f"{name} must be a list of turbulence levels ({', '.join(levels)}), got {value!r}")
        return list(value)
    if kind == "layers":
        if not isinstance(value, list) or not value or any(isinstance(v, bool) or not isinstance(v, int) or v < 1 for v in value):
            raise ValueError(f"{name} must be a non-empty list of positive layer widths, got {value!r}")
        return [int(v) for v in value]
    if value not in _CHOICES[kind]:
        raise ValueError(f"{name} must be one of {', '.join(_CHOICES[kind])}, got {value!r}")
    return value


def config_from_dict(data: dict[str, Any]) -> TrainConfig:
    """A checked config from the TOML document's tables; every field must be given."""
    values: dict[str, Any] = {}
    for section, table in data.items():
        if section not in _SECTIONS:
            raise ValueError(f"{section}: unknown section; expected {', '.join(sorted(_SECTIONS))}")
        if not isinstance(table, dict):
            raise ValueError(f"{section} must be a table ([{section}]), got {table!r}")
        if section == "env":
            continue
        for key, value in table.items():
            if (section, key) not in _FIELDS:
                known = ", ".join(k for s, k in _FIELDS if s == section)
                raise ValueError(f"{section}.{key}: unknown field; [{section}] has {known}")
            attr, kind = _FIELDS[(section, key)]
            values[attr] = _check(f"{section}.{key}", kind, value)
    missing = [f"{s}.{k}" for (s, k), (attr, _) in _FIELDS.items() if attr not in values]
    if missing:
        raise ValueError(f"{', '.join(missing)}: missing field(s)")
    env = dict(data.get("env", {}))
    # randomize = false is the env without the keyword (bit for bit): one config, one record,
    # so that a sweep that turns off the base config's randomization matches its trials.
    if env.get("randomize") is False:
        del env["randomize"]
    _check_env(env)
    config = TrainConfig(**values, env=env)
    _check_together(config)
    return config


def _check_together(config: TrainConfig) -> None:
    """ValueError naming the first of the fields that do not go together."""
    if config.turbulence_mix and (config.n_envs % len(config.turbulence_mix) != 0 or "turbulence" in config.env):
        raise ValueError(
            "vec.turbulence_mix: vec.n_envs must be a multiple of its length, and env.turbulence must not be set beside it"
        )
    rollout = config.n_steps * config.n_envs
    if rollout % config.batch_size != 0 or config.batch_size > rollout:
        raise ValueError(
            f"ppo.batch_size must divide the rollout (ppo.n_steps x vec.n_envs = {rollout}), got {config.batch_size}"
        )
    if config.eval_seed + config.eval_episodes - 1 > MAX_SEED:
        raise ValueError(f"eval.seed: the evaluation flies seeds eval.seed ... eval.seed + eval.episodes - 1, at most "
                         f"2**64 - 1; got {config.eval_seed} with {config.eval_episodes} episodes")


def _check_env(env: dict[str, Any]) -> None:
    """ValueError naming the first bad ``[env]`` entry (ZagiLanding-v0's keyword arguments)."""
    if "render_mode" in env:
        raise ValueError("env.render_mode: render_mode is not a training env setting (training envs are never rendered)")
    if "airframe" in env and env["airframe"] not in _core.AIRFRAMES:
        raise ValueError(f"env.airframe: a shipped airframe's name ({', '.join(_core.AIRFRAMES)}), got {env['airframe']!r}")
    unknown = sorted(set(env) - set(ENV_DEFAULTS))
    if unknown:
        known = ", ".join(sorted(ENV_DEFAULTS))
        raise ValueError(f"env.{unknown[0]}: unknown field; [env] has {known}")
    try:
        make_task_config(**env)
    except (TypeError, ValueError) as e:
        raise ValueError(f"env: {e}") from e


_BARE_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_:-]*")


def parse_override(text: str) -> tuple[str, str, Any]:
    """``section.key=value`` (value in TOML syntax) as (section, key, value); a bare word
    that is not TOML (``run.device=cuda``) is the string it spells, as a shell user means it."""
    name, sep, raw = text.partition("=")
    section, dot, key = name.strip().partition(".")
    if not sep or not dot or not section or not key:
        raise ValueError(f"set: expected section.key=value, got {text!r}")
    raw = raw.strip()
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError as e:
        if _BARE_WORD.fullmatch(raw):
            return section, key, raw
        raise ValueError(f"set: {name.strip()}: the value {raw!r} is not a TOML value ({e})") from e
    return section, key, value


def load_config(path: Path, overrides: list[str] | tuple[str, ...] = ()) -> TrainConfig:
    """Reads and checks a training config; ``overrides`` are ``section.key=value`` texts."""
    try:
        data = tomllib.loads(Path(path).read_text())
    except FileNotFoundError as e:
        raise ValueError(f"config: no file {path}") from e
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"config: {path} is not valid TOML ({e})") from e
    for text in overrides:
        section, key, value = parse_override(text)
        data.setdefault(section, {})
        if not isinstance(data[section], dict):
            raise ValueError(f"{section} must be a table, got {data[section]!r}")
        data[section][key] = value
    return config_from_dict(data)


def toml_value(value: Any, name: str = "value") -> str:
    """A value's TOML text, which ``load_config`` and ``parse_override`` read back: a
    boolean, a finite number, a string, a list (or tuple) or a table (an inline table, e.g.
    ``{airframe = 0.2, action_delay = 2}``) of those; ValueError naming ``name`` for
    anything else."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"{name}: expected a finite number, got {value!r}")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v, name) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{json.dumps(str(k))} = {toml_value(v, name)}" for k, v in value.items()) + "}"
    raise ValueError(f"{name}: expected a number, string, boolean, list or table, got {value!r}")


def config_to_toml(config: TrainConfig) -> str:
    """The config as a TOML document that ``load_config`` reads back."""
    values = asdict(config)
    lines: list[str] = []
    for section in ("run", "vec", "ppo", "normalize", "eval", "checkpoint"):
        lines.append(f"[{section}]")
        lines += [f"{key} = {toml_value(values[attr], f'{section}.{key}')}" for (s, key), (attr, _) in _FIELDS.items() if s == section]
        lines.append("")
    lines.append("[env]")
    lines += [f"{key} = {toml_value(value, f'env.{key}')}" for key, value in config.env.items() if value is not None]
    return "\n".join(lines) + "\n"
