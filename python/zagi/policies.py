"""The policies that fly ``ZagiLanding-v0``: the PID, LQR and TECS reference autopilots, the
learned PPO policy and the residual policy (a learned, bounded correction added to an
autopilot's action), all with stable-baselines3's ``predict`` protocol (:class:`Policy`),
so one evaluation path scores them alike.

The reference policies see only the observation (as PPO does): the Rust core decodes it,
runs the landing guidance and the autopilot, and returns the normalized action. Controller
state (integrators, filters, flare) lives in Rust, one instance per env of a batch, and is
reset where ``episode_start`` is true.

:class:`PpoPolicy` loads a trained model folder (``model.zip`` and, if present,
``vecnormalize.pkl``); stable-baselines3 (and torch) are imported only when one is loaded,
so this module imports without them. :func:`load_learned` reads the folder's
``config.toml`` too: a model trained with ``run.policy = "residual:lqr"`` (or
``"residual:pid"``) flies as a :class:`ResidualPolicy` on that autopilot, and one trained
with ``"residual:hold"`` on :class:`HoldPolicy` (the previous action): PPO then commands
bounded increments of the action, a rate limit on its output. **The shipped PPO**
(:data:`SHIPPED_MODEL`) is such a model: ``load_learned(SHIPPED_MODEL)`` gives a
:class:`ResidualPolicy` whose reference is a :class:`HoldPolicy`, not a :class:`PpoPolicy`
(its network, the increments, is the residual policy's ``correction``). The shipped
residual PPO (:data:`SHIPPED_RESIDUAL`) is a :class:`ResidualPolicy` on the LQR autopilot,
and only the ideal-plant model (:data:`SHIPPED_IDEAL`) loads as a plain :class:`PpoPolicy`.

The shipped models are package data (``zagi/data/<name>``), known by name
(:func:`shipped_models`); :func:`model_folder` takes a name or a folder's path, as the
command line's ``--model`` does.
"""

from __future__ import annotations

import math
import pickle
from importlib import resources
from pathlib import Path
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
import numpy.typing as npt

from zagi import _core
from zagi.env import make_task_config

__all__ = [
    "ALGORITHMS",
    "LEARNED",
    "LEARNED_ARGUMENTS",
    "HoldPolicy",
    "MODEL_FILE",
    "NAMES",
    "NORMALIZE_FILE",
    "SHIPPED_IDEAL",
    "SHIPPED_MODEL",
    "SHIPPED_PPO",
    "SHIPPED_RESIDUAL",
    "SHIPPED_X8",
    "AUTOPILOTS",
    "LqrPolicy",
    "PidPolicy",
    "Policy",
    "PpoPolicy",
    "ResidualPolicy",
    "TecsPolicy",
    "algorithm_class",
    "check_model_dir",
    "learned_algorithm",
    "learned_kind",
    "load_learned",
    "make_policy",
    "model_folder",
    "reference_of",
    "reference_policy",
    "residual_action",
    "servo_residual_scale",
    "shipped_folders",
    "shipped_models",
]

#: The shipped model's folder (model.zip, vecnormalize.pkl, config.toml, training.json, its
#: learning curve): package data (zagi/data/ppo_zagi_landing), so an installed wheel loads
#: its own copy. importlib.resources gives a real folder: the package is never zipped.
#: Trained with ``run.policy = "residual:hold"``, it loads as a :class:`ResidualPolicy` on
#: :class:`HoldPolicy` (PPO's bounded increments of the previous action), not a PpoPolicy.
SHIPPED_MODEL = Path(str(resources.files("zagi") / "data" / "ppo_zagi_landing"))
#: The earlier shipped model, trained on the ideal plant (instant surfaces; docs/plant.md),
#: kept for the ablation of what the realistic plant does to it and its golden record.
SHIPPED_IDEAL = Path(str(resources.files("zagi") / "data" / "ppo_ideal_zagi_landing"))
#: The shipped residual model's folder: PPO's correction to the LQR autopilot.
SHIPPED_RESIDUAL = Path(str(resources.files("zagi") / "data" / "residual_lqr_zagi_landing"))
#: The shipped X8 model's folder: a ``"residual:hold"`` PPO trained on the Skywalker X8
#: behind the EKF (agents/x8_ekf.toml, its median seed; docs/learned.md).
SHIPPED_X8 = Path(str(resources.files("zagi") / "data" / "ppo_x8_landing"))
#: The shipped PPO model of each airframe: the one ``zagi evaluate --airframe A`` flies as
#: ``ppo`` unless ``--model`` names another.
SHIPPED_PPO: dict[str, Path] = {"zagi": SHIPPED_MODEL, "x8": SHIPPED_X8}


def shipped_folders(airframe: str = "zagi") -> dict[str, Path]:
    """The shipped model folder of each learned policy on ``airframe``: its PPO
    (:data:`SHIPPED_PPO`) and, on the Zagi, the residual on the LQR (:data:`SHIPPED_RESIDUAL`);
    none for an airframe without a shipped model."""
    shipped = {"ppo": SHIPPED_PPO[airframe]} if airframe in SHIPPED_PPO else {}
    return shipped | ({"residual": SHIPPED_RESIDUAL} if airframe == "zagi" else {})


#: The arguments (as the command line calls them) that name each learned policy's model folder.
LEARNED_ARGUMENTS: dict[str, str] = {"ppo": "model", "residual": "residual_model"}
#: A model folder's files: the SB3 model and its VecNormalize statistics.
MODEL_FILE = "model.zip"
NORMALIZE_FILE = "vecnormalize.pkl"
#: The reference autopilots by name (the core's, ``ReferencePolicy``'s controllers).
AUTOPILOTS: tuple[str, ...] = _core.AUTOPILOTS
#: The policies by name, as ``zagi evaluate --policies`` takes them.
NAMES: tuple[str, ...] = (*AUTOPILOTS, "ppo", "residual")
#: What a training config's ``run.policy`` can train: plain PPO, or PPO's bounded correction
#: added to the action of the reference after the colon (:class:`ResidualPolicy`): an
#: autopilot, or ``hold``, the previous action (:class:`HoldPolicy`), which makes PPO's
#: output a rate command.
LEARNED: tuple[str, ...] = ("ppo", "residual:lqr", "residual:pid", "residual:hold")
#: What ``run.algorithm`` trains: stable-baselines3's PPO on the MLPs of ``[ppo]``, or
#: sb3-contrib's RecurrentPPO (an LSTM of ``ppo.lstm_hidden_size`` before those MLPs in the
#: actor and in the critic), with the same ``[ppo]`` settings (:func:`algorithm_class`).
ALGORITHMS: tuple[str, ...] = ("ppo", "recurrent_ppo")
_CONFIG_FILE = "config.toml"


def shipped_models() -> dict[str, Path]:
    """The shipped model folders by name: every folder of the package data (``zagi/data``,
    found through importlib.resources) that holds a ``model.zip``, sorted by name
    (``ppo_ideal_zagi_landing``, ``ppo_zagi_landing``, ``residual_lqr_zagi_landing``)."""
    data = Path(str(resources.files("zagi") / "data"))
    return {p.name: p for p in sorted(data.iterdir()) if (p / MODEL_FILE).is_file()}


def model_folder(text: str | Path, name: str = "model") -> Path:
    """The model folder ``text`` names: a shipped model's name (:func:`shipped_models`; from
    any working directory) or the path of a folder holding a trained model (``./NAME`` for a
    folder that has a shipped model's name). Otherwise a ValueError naming the argument
    ``name`` and listing the shipped names."""
    shipped = shipped_models()
    if isinstance(text, str) and text in shipped:
        return shipped[text]
    path = Path(text)
    if (path / MODEL_FILE).is_file():
        return path
    raise ValueError(f"{name}: no trained PPO model at {path} ({MODEL_FILE} missing), and {str(text)!r} is not a "
                     f"shipped model's name; the shipped models: {', '.join(shipped)}")

_OBS_SIZE = len(_core.OBSERVATION_FIELDS)
_ACTION_SIZE = len(_core.ACTION_NAMES)
_OBS_NAMES = tuple(f[0] for f in _core.OBSERVATION_FIELDS)
# The observation's previous action (offset 0, scale 1: the normalized action itself).
_LAST_ACTION = [_OBS_NAMES.index(f"last_{name}") for name in _core.ACTION_NAMES]


def _observations(observation: Any) -> tuple[npt.NDArray[np.float32], bool]:
    """(the observations as an (n, 23) float32 batch, whether one (23,) was given); a
    ValueError naming ``observation`` for any other shape."""
    obs = np.asarray(observation, dtype=np.float32)
    if obs.ndim not in (1, 2) or obs.shape[-1] != _OBS_SIZE:
        raise ValueError(f"observation must have shape ({_OBS_SIZE},) or (n, {_OBS_SIZE}), got {obs.shape}")
    return (obs[None, :], True) if obs.ndim == 1 else (obs, False)


def _check_finite(batch: npt.NDArray[np.float32], single: bool) -> None:
    """ValueError naming the first non-finite field (``observation.<name>``, and its row
    in a batch), as the core names it for one observation."""
    bad = ~np.isfinite(batch)
    if not bad.any():
        return
    row, column = (int(k) for k in np.argwhere(bad)[0])
    value = float(batch[row, column])
    where = "" if single else f" (row {row} of the batch)"
    raise ValueError(
        f"invalid observation.{_OBS_NAMES[column]}{where}: must be finite, got {'NaN' if math.isnan(value) else value}"
    )


class Policy(Protocol):
    """stable-baselines3's ``predict`` protocol (PidPolicy, LqrPolicy, PpoPolicy, a PPO model):
    actions for one observation or a batch, and the recurrent state (None here)."""

    def predict(
        self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = False
    ) -> tuple[np.ndarray, Any]: ...


def _task_config(env: gym.Env | None, task_kwargs: dict[str, Any]) -> _core.LandingTaskConfig:
    """The task of ``env`` (single or vector) or, without an env, of ``task_kwargs`` (the
    env's keyword arguments); ValueError for both or for another env."""
    if env is not None and task_kwargs:
        raise ValueError("give either env or the task's keyword arguments, not both")
    if env is None:
        return make_task_config(**task_kwargs)
    config = getattr(env.unwrapped, "task_config", None)
    if not isinstance(config, _core.LandingTaskConfig):
        raise ValueError(f"env must be a ZagiLanding-v0 env (single or vector), got {env!r}")
    return config


def _episode_starts(episode_start: Any, n: int) -> npt.NDArray[np.bool_]:
    """``episode_start`` as one bool per observation (all False for None); ValueError for
    another count."""
    if episode_start is None:
        return np.zeros(n, dtype=bool)
    starts = np.asarray(episode_start, dtype=bool).reshape(-1)
    if starts.shape != (n,):
        raise ValueError(f"episode_start must have one entry per observation, got {starts.shape}")
    return starts


class _ReferencePolicy:
    controller: str

    def __init__(self, env: gym.Env | None = None, **task_kwargs: Any) -> None:
        """Designs the autopilot for ``env``'s task (its approach speed, glide slope,
        airframe and control rate) or, without an env, for ``task_kwargs`` (the env's
        keyword arguments)."""
        self._config = _task_config(env, task_kwargs)
        self._policies: list[_core.ReferencePolicy] = []

    def _policy(self, i: int) -> _core.ReferencePolicy:
        while len(self._policies) <= i:
            self._policies.append(_core.ReferencePolicy(self.controller, self._config))
        return self._policies[i]

    def reset(self) -> None:
        """Forgets every env's controller state."""
        self._policies.clear()

    def predict(
        self,
        observation: npt.ArrayLike,
        state: Any = None,
        episode_start: npt.ArrayLike | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, None]:
        """Actions for one observation (shape (23,)) or a batch (shape (n, 23)), float32 (3,)
        or (n, 3).

        ``episode_start`` (bool per env) resets those envs' controllers; a single
        observation with no ``episode_start`` continues the current episode. The policy is
        deterministic, so ``deterministic`` changes nothing; ``state`` is unused (the
        controller state is kept here, per env index).
        """
        batch, single = _observations(observation)
        if not single:
            # A batch is refused whole, before any env's controller steps (one observation
            # is checked by the core, which names the field the same way).
            _check_finite(batch, single)
        starts = _episode_starts(episode_start, len(batch))
        actions = np.empty((len(batch), _ACTION_SIZE), dtype=np.float32)
        for i, row in enumerate(batch):
            policy = self._policy(i)
            if starts[i]:
                policy.reset()
            actions[i] = policy.act(np.ascontiguousarray(row))
        if not np.isfinite(actions).all():
            # Never hand a non-finite action on silently (the env would refuse it anyway).
            raise _core.ZagiError(f"the {self.controller} autopilot gave a non-finite action {actions.tolist()}")
        return (actions[0] if single else actions), None


class PidPolicy(_ReferencePolicy):
    """Successive-loop-closure PID autopilot (gains computed from the linear model at the
    approach trim) with the landing guidance."""

    controller = "pid"


class LqrPolicy(_ReferencePolicy):
    """LQR autopilot with integral action (Riccati solved in Rust) with the landing
    guidance."""

    controller = "lqr"


class TecsPolicy(_ReferencePolicy):
    """Total energy control (throttle on the energy rate, pitch on its distribution) with L1
    lateral guidance, as ArduPlane and PX4 fly a landing: the landing guidance's glide path,
    a flare on a sink-rate demand from the measured height and a gust additive on the
    airspeed from the task's turbulence; gains derived from the airframe's linear model
    (``rust/control/tecs.rs``). On the Zagi, whose lateral dynamics do not let a bank-to-turn
    L1 loop settle, the lateral law is the LQR path law, as for PidPolicy."""

    controller = "tecs"


def check_model_dir(path: Path, name: str = "model") -> None:
    """ValueError naming the argument ``name`` unless ``path`` holds a trained model."""
    if not (Path(path) / MODEL_FILE).is_file():
        raise ValueError(f"{name}: no trained PPO model at {path} ({MODEL_FILE} missing); train one with `zagi train`")


class PpoPolicy:
    """A trained PPO policy with stable-baselines3's ``predict`` protocol, applying the
    observation normalization it was trained with; so ``zagi evaluate`` scores it on the
    path it scores PidPolicy and LqrPolicy on."""

    def __init__(self, model: Any, normalizer: Any = None) -> None:
        """``model``: an SB3 PPO model; ``normalizer``: its ``VecNormalize`` (or None)."""
        self.model = model
        self.normalizer = normalizer

    @classmethod
    def load(cls, path: Path = SHIPPED_IDEAL, device: str = "cpu") -> PpoPolicy:
        """Loads ``model.zip`` and, if present, ``vecnormalize.pkl`` from the folder ``path``
        (default: the ideal-plant model, whose network is its policy). A residual model's
        network is a correction, not a policy: its folder raises ValueError naming
        :func:`load_learned`, which flies it on its reference."""
        kind, _ = learned_kind(Path(path))
        if reference_of(kind) is not None:
            raise ValueError(f"{path} holds a {kind} model (its network is a correction): load it with zagi.policies.load_learned")
        return cls._network(path, device)

    @classmethod
    def _network(cls, path: Path, device: str = "cpu") -> PpoPolicy:
        """The network of the model folder ``path``, whatever its kind, loaded by the class
        of its ``run.algorithm`` (``learned_algorithm``)."""
        check_model_dir(path)
        algorithm, _ = algorithm_class(learned_algorithm(Path(path)))
        # The schedules are only for training; replacing them avoids unpickling closures
        # that may not load across Python versions.
        custom = {"learning_rate": 0.0, "lr_schedule": lambda _: 0.0, "clip_range": lambda _: 0.0}
        model = algorithm.load(Path(path) / MODEL_FILE, device=device, custom_objects=custom)
        normalizer = None
        stats = Path(path) / NORMALIZE_FILE
        if stats.is_file():
            with open(stats, "rb") as f:
                normalizer = pickle.load(f)
        return cls(model, normalizer)

    def predict(
        self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True
    ) -> tuple[np.ndarray, Any]:
        """Actions for one observation (23,) or a batch (n, 23); deterministic by default.
        ValueError naming ``observation`` for another shape or a non-finite field."""
        batch, single = _observations(observation)
        _check_finite(batch, single)
        obs = batch[0] if single else batch
        if self.normalizer is not None:
            obs = self.normalizer.normalize_obs(obs)
        action, state = self.model.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)
        return action.astype(np.float32), state


class HoldPolicy:
    """The previous action, read from the observation's ``last_delta_*`` fields (the action
    the env applied, clipped), and the approach trim's action at an episode start (the env
    reports a zero previous action there). As the reference of a residual policy it turns
    PPO's output into increments of at most ``ppo.residual_scale`` per control step: a rate
    limit on the learned policy's commands, which the servos' own limit is not (a policy
    may still command faster than the surfaces move)."""

    controller = "hold"

    def __init__(self, env: gym.Env | None = None, **task_kwargs: Any) -> None:
        """The trim action of ``env``'s task or, without an env, of ``task_kwargs``."""
        config = _task_config(env, task_kwargs)
        self.trim_action = np.asarray(_core.LandingTask(config).trim_action, dtype=np.float32)

    def predict(
        self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True
    ) -> tuple[np.ndarray, None]:
        """The previous actions of one observation (23,) or a batch (n, 23); the trim action
        where ``episode_start`` is true."""
        batch, single = _observations(observation)
        _check_finite(batch, single)
        actions = batch[:, _LAST_ACTION].astype(np.float32)
        actions[_episode_starts(episode_start, len(batch))] = self.trim_action
        return (actions[0] if single else actions), None


def servo_residual_scale(**task_kwargs: Any) -> float:
    """The ``ppo.residual_scale`` at which a ``"residual:hold"`` policy's elevon commands
    move at the servos' rate limit: the rate over the control rate, as a share of the
    action's [-1, 1] range (twice the airframe's elevon limit, ``rust/task/action.rs``):
    ``rate_limit / control_rate / (2 elevon_limit)``, for the task of ``task_kwargs``
    (without servos, those of the realistic preset). 0.08 for the Zagi, 0.0667 for the X8."""
    config: dict[str, Any] = make_task_config(**task_kwargs).to_dict()
    servos: Any = config["actuators"] or _core.PLANT_PRESETS["realistic"]["actuators"]
    elevon_limit = float(config["airframe"].to_dict()["elevon_limit"])
    return float(servos["rate_limit"]) / float(config["control_rate"]) / (2.0 * elevon_limit)


def reference_of(kind: str) -> str | None:
    """The reference a learned policy kind (one of :data:`LEARNED`) corrects: ``"lqr"`` for
    ``"residual:lqr"``, ``"hold"`` for ``"residual:hold"``, None for plain ``"ppo"``;
    ValueError naming ``run.policy`` otherwise."""
    if kind not in LEARNED:
        raise ValueError(f"run.policy must be one of {', '.join(LEARNED)}, got {kind!r}")
    return kind.partition(":")[2] or None


def residual_action(reference: npt.NDArray[np.float32], correction: npt.NDArray[np.float32],
                    scale: float) -> npt.NDArray[np.float32]:
    """The residual policy's action: the autopilot's plus ``scale`` times the correction
    clipped to [-1, 1], clipped to the action box. A zero correction gives the autopilot's
    action bit for bit (its actions are already in the box)."""
    correction = np.clip(np.asarray(correction, dtype=np.float32), -1.0, 1.0)
    return np.clip(reference + np.float32(scale) * correction, -1.0, 1.0).astype(np.float32)


_AUTOPILOT_CLASSES: dict[str, type[_ReferencePolicy]] = {"pid": PidPolicy, "lqr": LqrPolicy, "tecs": TecsPolicy}


def reference_policy(name: str, **task_kwargs: Any) -> _ReferencePolicy | HoldPolicy:
    """The reference ``name`` (one of :data:`AUTOPILOTS`: the autopilot designed for the task
    of ``task_kwargs``; "hold": the previous action, :class:`HoldPolicy`)."""
    if name in _AUTOPILOT_CLASSES:
        return _AUTOPILOT_CLASSES[name](**task_kwargs)
    if name == "hold":
        return HoldPolicy(**task_kwargs)
    raise ValueError(f"unknown reference policy {name!r}; expected one of {', '.join(AUTOPILOTS)}, hold")


class ResidualPolicy:
    """A learned correction on a reference: on each observation the reference (the PID or LQR
    autopilot designed for the task flown, or :class:`HoldPolicy`, the previous action) gives
    its action, PPO its correction c in [-1, 1]^3, and the action is
    ``clip(reference + scale * c, -1, 1)`` (:func:`residual_action`). The correction's
    network starts at zero (``zagi train``), so an untrained residual policy flies its
    reference exactly (on ``hold``: the approach trim's action)."""

    def __init__(self, correction: PpoPolicy, reference: _ReferencePolicy | HoldPolicy, scale: float) -> None:
        if not (isinstance(scale, (int, float)) and math.isfinite(scale) and 0 < scale <= 1):
            raise ValueError(f"ppo.residual_scale must be a number in (0, 1], got {scale!r}")
        self.correction = correction
        self.reference = reference
        self.scale = float(scale)

    def predict(
        self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True
    ) -> tuple[np.ndarray, Any]:
        """Actions for one observation (23,) or a batch (n, 23); ``episode_start`` resets the
        autopilot of those envs (as for :class:`LqrPolicy`)."""
        reference, _ = self.reference.predict(observation, episode_start=episode_start)
        correction, state = self.correction.predict(observation, state, episode_start, deterministic)
        return residual_action(reference, correction, self.scale), state


def _saved_config(path: Path) -> dict[str, Any]:
    """The TOML tables of the model folder ``path``'s ``config.toml``; none without one."""
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib  # type: ignore[no-redef, import-not-found, unused-ignore]

    file = Path(path) / _CONFIG_FILE
    return tomllib.loads(file.read_text()) if file.is_file() else {}


def algorithm_class(algorithm: str) -> tuple[Any, str]:
    """The model class of a ``run.algorithm`` (``zagi.train_config.ALGORITHMS``) and the
    name of its policy: (PPO, "MlpPolicy"), or sb3-contrib's (RecurrentPPO, "MlpLstmPolicy")."""
    if algorithm == "recurrent_ppo":
        from sb3_contrib import RecurrentPPO

        return RecurrentPPO, "MlpLstmPolicy"
    if algorithm not in ALGORITHMS:
        raise ValueError(f"run.algorithm must be one of {', '.join(ALGORITHMS)}, got {algorithm!r}")
    from stable_baselines3 import PPO

    return PPO, "MlpPolicy"


def learned_algorithm(path: Path) -> str:
    """The ``run.algorithm`` that trained the model folder ``path``, from its
    ``config.toml``; "ppo" for a folder without one or a config from before the field."""
    return str(_saved_config(path).get("run", {}).get("algorithm", "ppo"))


def learned_kind(path: Path) -> tuple[str, float]:
    """(``run.policy``, ``ppo.residual_scale``) of the model folder ``path``, from its
    ``config.toml``; ("ppo", 0.0) for a folder without one or a config from before residual
    policies."""
    data = _saved_config(path)
    kind = data.get("run", {}).get("policy", "ppo")
    reference_of(kind)
    return kind, float(data.get("ppo", {}).get("residual_scale", 0.0))


# The networks loaded, by folder and the model file's modification time and size (a model
# trained again into the same folder is loaded again).
_LOADED: dict[tuple[Path, int, int], PpoPolicy] = {}


def load_learned(path: Path, env_kwargs: dict[str, Any] | None = None) -> PpoPolicy | ResidualPolicy:
    """The learned policy of the model folder ``path``: a :class:`PpoPolicy`, or for a
    residual model a :class:`ResidualPolicy` on its reference: the autopilot designed for
    the task of ``env_kwargs`` (the env's keyword arguments), or for ``"residual:hold"``
    a :class:`HoldPolicy`. The shipped PPO (:data:`SHIPPED_MODEL`) is a ``"residual:hold"``
    model, so it loads as a :class:`ResidualPolicy` on :class:`HoldPolicy`. The network is loaded once per folder and
    shared (its ``predict`` keeps no state); each call gets its own autopilot state."""
    check_model_dir(path)
    folder = Path(path).resolve()
    stat = (folder / MODEL_FILE).stat()
    key = (folder, stat.st_mtime_ns, stat.st_size)
    if key not in _LOADED:
        _LOADED[key] = PpoPolicy._network(folder)
    kind, scale = learned_kind(folder)
    reference = reference_of(kind)
    if reference is None:
        return _LOADED[key]
    return ResidualPolicy(_LOADED[key], reference_policy(reference, **(env_kwargs or {})), scale)


def make_policy(name: str, env_kwargs: dict[str, Any], model: Path | None = None) -> Policy:
    """The autopilots (:data:`AUTOPILOTS`) designed for the task of ``env_kwargs``; ``ppo`` and
    ``residual`` loaded from the model folder ``model`` (default: the airframe's shipped one,
    :func:`shipped_folders`; a ValueError naming the argument where none ships), a residual
    one on its autopilot designed for that task."""
    if name in AUTOPILOTS:
        return reference_policy(name, **env_kwargs)
    if name in LEARNED_ARGUMENTS:
        if model is None:
            airframe = env_kwargs.get("airframe", "zagi")  # a name, or an Airframe
            airframe = airframe if isinstance(airframe, str) else airframe.name
            shipped = shipped_folders(airframe)
            if name not in shipped:
                raise ValueError(f"{LEARNED_ARGUMENTS[name]}: no {name} model ships for the {airframe}; name a trained one")
            model = shipped[name]
        return load_learned(model, env_kwargs)
    raise ValueError(f"policies: unknown policy {name!r}; expected one of {', '.join(NAMES)}")
