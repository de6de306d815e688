"""``ZagiLanding-v0``: land the Zagi flying wing on a runway in wind and turbulence.

The numerics (initial conditions, observation, reward, touchdown and episode end) live in
the Rust core (``rust/task/``); this module is the Gymnasium face of it: the task's
keyword arguments and their defaults (the core's ``TASK_DEFAULTS``), the observation and
action spaces (shared with ``zagi.vector``) and the single env; its frames are drawn by
``zagi.render``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium import spaces

from zagi import _core
from zagi.render import Renderer

__all__ = [
    "DEFAULTS",
    "MAX_EPISODE_STEPS",
    "OBSERVATION_NAMES",
    "ResetNeededError",
    "ZagiLandingEnv",
    "action_space",
    "as_actions",
    "draw_seed",
    "make_task_config",
    "observation_space",
]

#: Steps of the registered time limit: 60 s at the default 50 Hz control rate (the core's).
MAX_EPISODE_STEPS: int = _core.MAX_EPISODE_STEPS

#: The keyword arguments of the task and their defaults (SI units, radians): the core's
#: ``TASK_DEFAULTS``. ``wind_direction`` (-pi, pi) is any direction, which ``None`` also means.
DEFAULTS: dict[str, Any] = dict(_core.TASK_DEFAULTS)

#: Observation field names, in order (see ``zagi._core.OBSERVATION_FIELDS`` for scales).
OBSERVATION_NAMES: tuple[str, ...] = tuple(f[0] for f in _core.OBSERVATION_FIELDS)


def observation_space() -> spaces.Box[np.float32]:
    """The observation box of one env: each field's (low, high) of ``OBSERVATION_FIELDS``."""
    fields = _core.OBSERVATION_FIELDS
    return spaces.Box(
        low=np.array([f[3] for f in fields], dtype=np.float32),
        high=np.array([f[4] for f in fields], dtype=np.float32),
        dtype=np.float32,
    )


def action_space() -> spaces.Box[np.float32]:
    """The action box of one env: the normalized ``ACTION_NAMES`` in [-1, 1]."""
    return spaces.Box(-1.0, 1.0, shape=(len(_core.ACTION_NAMES),), dtype=np.float32)


class ResetNeededError(gym.error.ResetNeeded, _core.ResetNeeded):
    """``step`` was called before ``reset`` or after the episode ended (a vector env: or a
    first ``reset`` was partial). Gymnasium's kind, and the core's (a ``RuntimeError``)."""


class _CoreCalls:
    """``with core_calls:`` around the envs' calls into the core that can raise the core's
    ``ResetNeeded``: it becomes :class:`ResetNeededError`, the kind Gymnasium code catches.
    A class rather than ``contextlib.contextmanager``: it is entered at every step."""

    def __enter__(self) -> None:
        return None

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None, _tb: Any) -> None:
        if kind is not None and issubclass(kind, _core.ResetNeeded) and not issubclass(kind, ResetNeededError):
            raise reset_needed(error) from error


core_calls = _CoreCalls()


def reset_needed(error: BaseException | None) -> ResetNeededError:
    """The core's ``ResetNeeded`` as :class:`ResetNeededError`. The step methods catch it
    with ``try`` rather than ``with core_calls:``, which costs a call at every step."""
    return ResetNeededError(str(error))


def _range(name: str, value: Any, full: tuple[float, float] | None = None) -> tuple[float, float]:
    """A number (fixed value) or a (min, max) pair as floats; ``None`` gives ``full``."""
    if value is None and full is not None:
        return full
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be a number or a (min, max) pair, got {value!r}")
    if isinstance(value, (int, float, np.integer, np.floating)):
        return float(value), float(value)
    if isinstance(value, (Sequence, np.ndarray)) and not isinstance(value, str) and len(value) == 2:
        try:
            return float(value[0]), float(value[1])
        except (TypeError, ValueError) as e:
            raise ValueError(f"{name} must hold two numbers, got {value!r}") from e
    raise ValueError(f"{name} must be a number or a (min, max) pair, got {value!r}")


def _number(name: str, value: Any) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} must be a number, got {value!r}")
    return float(value)


def make_task_config(**kwargs: Any) -> _core.LandingTaskConfig:
    """The core's task settings from the env's keyword arguments (see ``DEFAULTS``).

    Unknown names raise ``TypeError`` naming them; bad values raise ``ValueError`` naming
    the argument (ranges are checked in the core, which also trims the approach).
    """
    unknown = sorted(set(kwargs) - set(DEFAULTS))
    if unknown:
        raise TypeError(
            f"ZagiLanding-v0 got unexpected keyword argument(s) {', '.join(map(repr, unknown))}; "
            f"expected {', '.join(sorted(DEFAULTS))} (and render_mode)"
        )
    a = {**DEFAULTS, **kwargs}
    for name in ("turbulence", "gust_model"):
        if not isinstance(a[name], str):
            raise ValueError(f"{name} must be a string, got {a[name]!r}")
    substeps = a["substeps"]
    if substeps is not None and (isinstance(substeps, (bool, np.bool_)) or not isinstance(substeps, (int, np.integer)) or substeps < 1):
        raise ValueError(f"substeps must be a positive integer or None, got {substeps!r}")
    airframe = a["airframe"]
    if isinstance(airframe, str):
        airframe = _core.Airframe.named(airframe)
    elif airframe is not None and not isinstance(airframe, _core.Airframe):
        raise ValueError(
            f"airframe must be a name ({', '.join(_core.AIRFRAMES)}), a zagi.Airframe or None, got {type(airframe).__name__}"
        )
    _check_plant(a)
    # The Python niceties before the core reads the keywords (TASK_KEYWORDS): a scalar wind
    # as a range, numbers checked as numbers, numpy scalars as Python ones.
    a["airframe"] = airframe
    a["wind_speed"] = _range("wind_speed", a["wind_speed"])
    a["wind_direction"] = _range("wind_direction", a["wind_direction"], _core.TASK_DEFAULTS["wind_direction"])
    for name in ("glide_slope", "approach_speed", "dispersion", "start_distance", "control_rate", "action_penalty"):
        if a[name] is not None:
            a[name] = _number(name, a[name])
    for name in ("substeps", "action_delay"):
        if a[name] is not None:
            a[name] = int(a[name])
    for name in ("rotational_gusts", "sideslip_limit", "randomize"):
        if isinstance(a[name], np.bool_):
            a[name] = bool(a[name])
    return _core.LandingTaskConfig(**a)


def _check_plant(a: dict[str, Any]) -> None:
    """Types of the plant keywords (their values are checked in the core, which names them)."""
    if not isinstance(a["plant"], str):
        raise ValueError(f"plant must be one of {', '.join(_core.PLANTS)}, got {a['plant']!r}")
    for name in ("deflection_drag", "sensors"):
        if a[name] is not None and not isinstance(a[name], str):
            raise ValueError(f"{name} must be a string or None, got {a[name]!r}")
    if a["rotational_gusts"] is not None and not isinstance(a["rotational_gusts"], (bool, np.bool_)):
        raise ValueError(f"rotational_gusts must be True, False or None, got {a['rotational_gusts']!r}")
    delay = a["action_delay"]
    if delay is not None and (isinstance(delay, (bool, np.bool_)) or not isinstance(delay, (int, np.integer)) or delay < 0):
        raise ValueError(f"action_delay must be a non-negative integer (control steps) or None, got {delay!r}")


def draw_seed(generator: np.random.Generator) -> int:
    """The u64 seed of the Rust RNG for one episode: the next 64 raw bits of Gymnasium's
    ``np_random`` (its bit generator's output, a few times cheaper than ``integers``)."""
    return int(generator.bit_generator.random_raw())


def as_actions(actions: Any, shape: tuple[int, ...], out: npt.NDArray[np.float64]) -> None:
    """Checks shape and dtype of ``actions`` and casts them into ``out`` (float64).

    Raises ``ValueError`` for a wrong shape or a dtype that cannot be cast to float
    (strings, complex, dates, objects that are not numbers). Finiteness is checked in the
    core, which names the component.
    """
    arr = np.asarray(actions)
    if arr.shape != shape:
        raise ValueError(f"action must have shape {shape}, got {arr.shape}")
    kind = arr.dtype.kind
    if kind not in "fiub":
        if kind != "O":
            raise ValueError(f"action of dtype {arr.dtype} cannot be cast to float32")
        try:
            arr = arr.astype(np.float64)
        except (TypeError, ValueError) as e:
            raise ValueError(f"action cannot be cast to float32: {e}") from e
    out[...] = arr


def wind_info(figures: Sequence[float], turbulence: str) -> dict[str, Any]:
    info: dict[str, Any] = dict(zip(_core.WIND_FIGURES, figures))
    info["turbulence"] = turbulence
    return info


class ZagiLandingEnv(gym.Env[npt.NDArray[np.float32], npt.NDArray[np.float32]]):
    """Land the Zagi flying wing on the runway's aim point from a dispersed approach.

    ## Description
    The Zagi (Beard & McLain, Table E.1: a 1.56 kg, 1.42 m flying wing with two elevons and a
    propeller) starts on approach a few hundred metres before the aim point, near a glide
    slope, in a steady wind of random speed and direction plus Dryden turbulence. The agent
    moves the virtual elevator, aileron and throttle at 50 Hz to follow the glide path and
    centreline, flare and touch down softly inside the touchdown zone. The dynamics are the
    6-DoF rigid-body model of the Rust core, integrated with RK4 at 100 Hz (two sub-steps
    per action). The runway frame has its origin at the aim point, x along the runway, y to
    the right, h up. The glide path is the reference landing guidance's:
    ``h_gs(x) = h_aim - x tan(glide_slope)``, with ``h_aim`` (about -1.2 m by default) such
    that a flare from 2 m lands 5 m past the aim point (``env.unwrapped.glide_path``).
    With ``randomize`` every reset flies a plant of its own, drawn from the episode's seed
    around the configured one (domain randomization, ``docs/plant.md``).

    ## Action Space
    ``Box(-1, 1, (3,), float32)``: normalized ``[delta_e, delta_a, delta_t]``.
    ``delta_e = a[0] * 2 * elevon_limit`` (+ nose down), ``delta_a = a[1] * 2 *
    elevon_limit`` (+ right wing down), ``delta_t = (a[2] + 1) / 2``; elevon_limit is the
    per-elevon throw (25 deg), so +-1 puts both elevons (elevator) or the two in opposition
    (aileron) at the limit, and a combined command saturates each elevon. Values outside
    [-1, 1] are clipped, then rounded to float32. NaN or infinite values raise
    ``ValueError``, as do a shape other than (3,) and dtypes that cannot be cast to float.
    ``env.unwrapped.trim_action`` is the action that flies the nominal descent.

    ## Observation Space
    ``Box(low, high, (23,), float32)``. Field i is ``(quantity - offset) / scale``, clipped
    to [low, high] (the observation never leaves the box; a clipped field saturates):

    | # | name | quantity | offset | scale | bound |
    |---|---|---|---|---|---|
    | 0 | x | along-track position from the aim point (m, < 0 before it) | 0 | 100 | +-10 |
    | 1 | cross_track_error | y from the centreline (m, + right) | 0 | 10 | +-10 |
    | 2 | h | height above the ground (m) | 0 | 10 | +-10 |
    | 3 | height_error | h - h_gs(x), above the glide path (m) | 0 | 5 | +-10 |
    | 4 | vx | ground velocity along the runway (m/s) | 12 | 5 | +-10 |
    | 5 | vy | ground velocity to the right (m/s) | 0 | 5 | +-10 |
    | 6 | h_dot | vertical speed (m/s, + up) | 0 | 2 | +-10 |
    | 7 | ground_speed | horizontal ground speed (m/s) | 12 | 5 | +-10 |
    | 8, 9 | sin_course, cos_course | course from the runway heading | 0 | 1 | +-1 |
    | 10 | va | airspeed (m/s) | 12 | 5 | +-10 |
    | 11 | alpha | angle of attack (rad) | 0 | 0.2 | +-10 |
    | 12 | beta | sideslip (rad) | 0 | 0.2 | +-10 |
    | 13 | phi | roll (rad) | 0 | 1 | +-4 |
    | 14 | theta | pitch (rad) | 0 | 1 | +-4 |
    | 15, 16 | sin_psi, cos_psi | heading from the runway heading | 0 | 1 | +-1 |
    | 17-19 | p, q, r | body rates (rad/s) | 0 | 1 | +-10 |
    | 20-22 | last_delta_e, last_delta_a, last_delta_t | previous clipped action | 0 | 1 | +-1 |

    It holds every quantity the autopilots measure (``zagi.decode_observation`` rebuilds
    them) and nothing about the wind beyond what airspeed and ground velocity imply. The
    layout is ``zagi.OBSERVATION_FIELDS`` (name, offset, scale, low, high, description).

    ## Rewards
    ``r = (Phi(s') - Phi(s)) - action_penalty * ||a - a_prev||^2 + terminal`` (``action_penalty``
    0.0025 by default). The potential
    ``Phi = -(min(|h - h_gs|/5 m, 4) + min(|y|/10 m, 4) + 0.5 min(|Va - V_app|/3 m/s, 4)
    + 0.5 min(|course|/0.5 rad, 4))`` shapes towards the glide path, centreline, approach
    speed and runway track (per-step values of order 0.01; summed over an episode it is
    Phi(end) - Phi(start), so Phi(end) also scores the touchdown state: by default -0.3 at the
    nominal point, -0.7 at 30 m long, 0.2 more for 2 m off the centreline, 0.7 more at the
    stall speed). Terminal:
    -10 for a crash, leaving the corridor or diverging; for a touchdown
    ``2 + 3 u(1 - sink/1 m/s) + u(1 - |y|/2 m) + u(1 - |x - 10 m|/20 m) + u(1 - |roll|/10 deg)``
    with u clipping to [-1, 1], plus 5 for a success and 5 more for a good landing (from -4
    for a poor touchdown to 18 for a perfect one). These are the default weights;
    ``reward_weights`` sets others.

    ## Starting State
    The 6-DoF trim of the straight descent at ``approach_speed`` on ``glide_slope``
    (crabbed into the crosswind so the track follows the centreline), dispersed uniformly
    within +- ``dispersion`` times: along-track 30 m about ``-start_distance``, cross-track
    10 m, height 4 m about the glide path, heading 5 deg, airspeed 1 m/s, roll 5 deg, pitch
    2 deg, body rates 0.05 rad/s. Wind: speed uniform in ``wind_speed``, from a direction
    uniform in ``wind_direction``; turbulence of level ``turbulence``. With ``randomize`` the
    trim is the episode's varied airframe's (the same dispersion and wind as the seed gives
    without it); ``trim_action`` and ``stall_speed`` stay the configured airframe's.

    ## Episode End
    Terminated (``info["outcome"]``, with ``info["reason"]``):
    - touchdown, judged at the interpolated instant of ground contact against
      ``docs/landing.md``: ``good``, ``success`` or ``fail`` (reason: hard,
      off_strip, short, long, wingtip_strike, nose_first, tail_strike);
    - ``crash``: touchdown sink above 2.1 m/s (reason sink) or below the stall speed
      (stall), or |roll| > 60 deg (roll), |pitch| > 45 deg (pitch) or |sideslip| past
      ``sideslip_limit`` (sideslip; 25 deg on the realistic plant) in the air;
    - ``out_of_corridor``: x < -(start_distance + 200 m) (behind), x > 100 m airborne
      (overshoot), |y| > 30 m + 0.3 |x| (lateral), h > h_gs(x) + 20 m + 0.1 |x| (high);
    - ``diverged``: the state became non-finite (the observation is the last finite one).
    Truncated: only by the time limit of the registration (``max_episode_steps=3000``,
    60 s at 50 Hz); ``step`` itself always returns ``truncated=False``.

    ``info`` at a termination: outcome, reason, touchdown (bool), success, good_landing,
    time, sink_rate, along_track, lateral, roll, pitch, airspeed, ground_speed, crab,
    course (at touchdown, or at the final instant), and the episode's wind: wind_speed,
    wind_direction (rad, from, clockwise from the runway heading), wind_north, wind_east,
    headwind, crosswind (from the right), turbulence. ``reset`` returns the wind part, and
    with ``randomize`` ``plant_variation``: the episode's multiplier of every drawn field by
    name (``c_l_alpha``, ..., ``mass``, ``jx``, ..., ``natural_frequency``, ``rate_limit``,
    ``throttle_time_constant``; 1.0 for the actuators' without actuators),
    ``typical_sensors`` (whether it flies the typical sensors) and ``added_delay`` (the
    control steps of delay drawn on top of ``action_delay``).
    Every other step's ``info`` is empty, the one of a truncation too: the env cannot see
    ``TimeLimit``, which adds nothing. The native vector env agrees (``info`` as
    ``SyncVectorEnv`` of these envs gives it); its ``end_records`` has a truncation's
    record for evaluation (outcome ``"truncated"``, reason ``"time_limit"``, the figures
    of the final instant), which ``zagi.rollout`` and ``zagi evaluate`` report.

    Stepping before ``reset`` or after a termination raises
    ``zagi.env.ResetNeededError`` (a ``gymnasium.error.ResetNeeded`` and the core's
    ``zagi._core.ResetNeeded``, both ``RuntimeError``).

    ## Arguments
    ``gym.make("ZagiLanding-v0", **kwargs)`` (SI units, radians; the defaults are
    ``zagi.env.DEFAULTS``, the core's ``TASK_DEFAULTS``):
    - ``render_mode``: None, "rgb_array" (side view, top view and attitude as a
      (480, 640, 3) uint8 array; ``gymnasium.wrappers.RecordVideo`` needs the ``video``
      extra, moviepy) or "human" (a matplotlib window).
    - ``turbulence="light"``: "none", "light", "moderate" or "severe" (Dryden, MIL-F-8785C).
    - ``gust_model="mil-f-8785c"``: or "beard" (Beard & McLain Table 4.1 intensities).
    - ``wind_speed=(0.0, 4.0)``: a speed or a (min, max) range, m/s, at most 60 % of
      the approach speed.
    - ``wind_direction=(-pi, pi)``: any direction (so is None), a direction or a (min,
      max) range, rad, where the wind blows from, clockwise from the runway heading (0
      headwind).
    - ``glide_slope=None``: the glide-slope angle, rad, 1 to 10 deg, and one that the
      airframe can fly in a steady descent at the approach speed (the Zagi's steepest is
      about 3.2 deg at 12 m/s, 4.8 at 13, 6.8 at 14); otherwise ``ValueError`` naming
      glide_slope and the steepest feasible value. None derives it from the airframe
      (``docs/airframes.md``): the steepest multiple of 0.5 deg up to 4 deg whose descent a
      tailwind of half the approach speed leaves trimmable (4 deg for the Zagi, 3 for the X8).
    - ``approach_speed=None``: m/s, 5 to 30, above the stall; None derives it from the
      airframe (``docs/airframes.md``): the least multiple of 0.5 m/s at or above 1.3 V_s
      at which the glide slope trims with throttle to steepen it by 0.5 deg (13 m/s for
      the Zagi).
    - ``dispersion=1.0``: scale of the start dispersion, 0 to 3 (0: on the trim, on the path).
    - ``start_distance=300.0``: m before the aim point, 100 to 1000; with the full
      dispersion the lowest start must stay above the ground, which needs about 140 m on
      the default 4° glide slope (shorter distances raise ``ValueError`` saying so).
    - ``control_rate=50.0``: Hz, 5 to 500.
    - ``substeps=None``: RK4 sub-steps per action; None picks the fewest that integrate
      at 100 Hz or finer (finer than 100 Hz is required).
    - ``airframe=None``: a shipped airframe's name (``zagi.AIRFRAMES``: "zagi", "x8") or a
      ``zagi.Airframe`` (``zagi.Airframe.from_toml(path)`` reads a user's file); None is
      the Zagi. ``X8Landing-v0`` is this env with ``airframe="x8"``.
    - ``plant="realistic"``: the plant preset (``docs/plant.md``), "realistic" (servos,
      rotational gusts, drag that never helps, ideal sensors) or "ideal" (the thesis'
      plant: instant surfaces, no rotational gusts, the linear deflection drag). The steepest
      glide slopes above are the ideal plant's; the realistic one trims 3-6 deg at 11-14 m/s.
    - ``actuators=None``: the preset's; False (commands act at once), True (PyFly's servos,
      omega0 100 rad/s, zeta 1.71, 200 deg/s, and a 0.2 s throttle lag) or a dict over
      those figures (natural_frequency, damping, rate_limit, throttle_time_constant).
    - ``rotational_gusts=None``: the preset's; True adds MIL-F-8785C p_g, q_g, r_g.
    - ``deflection_drag=None``: the preset's; "linear" or "absolute" (replaces the airframe's).
    - ``sensors=None``: the preset's; "ideal" (the observation is the true state),
      "typical" (gyros, accelerometers, pitot, barometer, GPS, rangefinder, AHRS with noise,
      bias and rates, behind a complementary filter; alpha and beta estimated;
      ``docs/sensors.md``) or "ekf" (the same sensors behind an extended Kalman filter with
      innovation gating and resets). The outcome, the reward and ``flight()`` are the truth.
    - ``action_delay=None``: the preset's (0); whole control steps from action to servo.
    - ``sideslip_limit=None``: the preset's; |beta| (rad, 1 to 90 deg) past which the
      episode ends in the air (outcome "crash", reason "sideslip"): the realistic plant's is
      25 deg (True), where the airframe's small-angle aerodynamics stop being credible
      (``docs/plant.md``); False (the ideal plant's) sets none.
    - ``randomize=None``: domain randomization, off (None or False); True draws at every
      reset each aerodynamic coefficient and each of mass, Jx, Jy, Jz, Jxz times U(1 - w,
      1 + w) with w = 0.1, the servo omega0 and rate limit and the throttle lag with w = 0.3,
      and the typical sensors with probability 0, and adds no delay; a dict over those
      (airframe, mass_inertia: 0 to 0.5; actuators: 0 to 0.6; sensors: a probability;
      action_delay: the most control steps added to ``action_delay``, a whole number 0 to 5,
      each episode adding 0 ... that many uniformly) changes them
      (``zagi.RANDOMIZATION_DEFAULTS``). The touchdown criteria and the reward stay the
      configured airframe's; the draw is ``reset``'s ``info["plant_variation"]``.
    - ``action_penalty=0.0025``: the reward's weight on the squared change of the
      normalized action per step (>= 0), the price of dithering the surfaces.
    - ``reward_weights=None``: the reward's other weights (see Rewards), a dict over the
      defaults ``zagi.TASK_DEFAULTS["reward_weights"]``: the potential's height,
      cross_track, airspeed and course (1, 1, 0.5, 0.5), and the terminal crash (-10, <= 0),
      contact (2), sink (3), lateral, along, roll (1 each), success and good (5 each); each
      >= 0 but crash.
    - ``sensor_faults=None``: none; a dict over ``zagi.TASK_DEFAULTS["sensor_faults"]`` (all
      0) for the typical or EKF sensors: gnss_outage_start and gnss_outage (s; no fresh fix
      in that window), range_spike_rate and range_dropout_rate (probabilities per sample),
      pitot_block_start and pitot_block (s; the pitot reads about zero). The estimate gates
      and bounds them and the episode carries on (``docs/sensors.md``); with ideal sensors
      any fault is a ``ValueError``.
    Unknown names raise ``TypeError``; bad values raise ``ValueError`` naming the argument.

    ## Seeding
    ``reset(seed=s)`` seeds ``self.np_random`` and draws from it the u64 seed of the Rust
    RNG that draws everything random in the episode (start, wind, turbulence, and the plant
    with ``randomize``, on a stream of its own): the same seed and actions give
    bit-identical observations, rewards and infos.

    ## Copying
    ``pickle`` and ``copy.deepcopy`` work at any point (before a reset too), with or
    without the ``gym.make`` wrappers: the copy keeps the keyword arguments, the episode's
    Rust seed and the actions since its reset, ``np_random`` and the render settings, and
    rebuilds the core task by replaying the episode, so it continues bit-identically to
    the original and independently of it. The figure is not copied (it is redrawn).

    ## Version History
    - v0: initial version.
    """

    metadata: dict[str, Any] = {"render_modes": ["human", "rgb_array"], "render_fps": 50}

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.render_mode = render_mode
        # The keyword arguments rebuild the core task when the env is unpickled.
        self._kwargs = dict(kwargs)
        self.task_config = make_task_config(**kwargs)
        self._task = _core.LandingTask(self.task_config)
        settings: dict[str, Any] = self.task_config.to_dict()
        self._turbulence = str(settings["turbulence"])
        self.metadata = {**self.metadata, "render_fps": float(settings["control_rate"])}
        self.observation_space = observation_space()
        self.action_space = action_space()
        self._obs = np.zeros(len(_core.OBSERVATION_FIELDS), dtype=np.float32)
        self._action = np.zeros(len(_core.ACTION_NAMES), dtype=np.float64)
        # The current episode as the core replays it: its seed and the actions since.
        self._episode_seed: int | None = None
        self._trajectory: list[list[float]] = []
        self._renderer: Renderer | None = None

    # -- properties for policies and plots -------------------------------------------------
    @property
    def glide_path(self) -> tuple[float, float]:
        """(h_aim, tan(glide_slope)): h_gs(x) = h_aim - x tan(glide_slope), m."""
        return self._task.glide_path

    @property
    def stall_speed(self) -> float:
        """V_s of the airframe, m/s (the touchdown criteria's)."""
        return self._task.stall_speed

    @property
    def trim_action(self) -> tuple[float, float, float]:
        """The normalized action of the trimmed approach descent."""
        return self._task.trim_action

    def flight(self) -> dict[str, float]:
        """The current measured flight (``zagi.FLIGHT_NAMES``, SI units, radians)."""
        return dict(zip(_core.FLIGHT_NAMES, self._task.flight()))

    # -- the Gymnasium API ------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[npt.NDArray[np.float32], dict[str, Any]]:
        super().reset(seed=seed)
        if options:
            raise ValueError(f"ZagiLanding-v0 takes no reset options, got {sorted(options)}")
        self._episode_seed = draw_seed(self.np_random)
        self._task.reset(self._episode_seed, self._obs)
        # A new list: the renderer tells a new episode by it.
        self._trajectory = []
        if self.render_mode is not None:
            self._trajectory.append(self._task.flight())
        if self.render_mode == "human":
            self.render()
        info = wind_info(self._task.wind_figures(), self._turbulence)
        variation = self._task.plant_variation()
        if variation is not None:
            info["plant_variation"] = variation
        return self._obs.copy(), info

    def step(
        self, action: Any
    ) -> tuple[npt.NDArray[np.float32], SupportsFloat, bool, bool, dict[str, Any]]:
        # Before a reset or after the end, the core raises ResetNeeded.
        try:
            try:
                reward, terminated = self._task.step(action, self._obs)
            except TypeError:
                # Not a float32 or float64 vector of 3: as_actions casts it or names the problem.
                as_actions(action, self._action.shape, self._action)
                reward, terminated = self._task.step(self._action, self._obs)
        except _core.ResetNeeded as e:
            raise reset_needed(e) from e
        info = self._end_info() if terminated else {}
        if self.render_mode is not None:
            self._trajectory.append(self._task.flight())
        if self.render_mode == "human":
            self.render()
        # truncated is always False: the time limit is not part of the task but of the
        # registration (register(max_episode_steps=...) adds gymnasium's TimeLimit).
        return self._obs.copy(), reward, terminated, False, info

    def _end_info(self) -> dict[str, Any]:
        record = self._task.end_record()
        assert record is not None
        outcome, reason, touched_down, success, good, figures, wind = record
        info: dict[str, Any] = {
            "outcome": outcome,
            "reason": reason,
            "touchdown": touched_down,
            "success": success,
            "good_landing": good,
        }
        info.update(zip(_core.END_FIGURES, figures))
        info.update(wind_info(wind, self._turbulence))
        return info

    # -- pickling and copying ---------------------------------------------------------------
    def __getstate__(self) -> dict[str, Any]:
        """Everything but the core task (Rust state is not serialized) and the figure: the
        keyword arguments, the episode's seed and actions, ``np_random`` and the rest."""
        state = {k: v for k, v in self.__dict__.items() if k not in ("_task", "task_config", "_renderer")}
        state["_episode_actions"] = self._task.episode_actions()
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        """Rebuilds the core task and replays the episode (deterministic given its seed and
        actions), so that the next step is bit-identical to the original's."""
        actions = state.pop("_episode_actions")
        self.__dict__.update(state)
        self.task_config = make_task_config(**self._kwargs)
        self._task = _core.LandingTask(self.task_config)
        self._renderer = None
        if self._episode_seed is not None:
            obs = np.empty_like(self._obs)
            self._task.reset(self._episode_seed, obs)
            for a in actions:
                self._task.step(a, obs)

    # -- rendering --------------------------------------------------------------------------
    @property
    def _figure(self) -> Any:
        """The matplotlib figure, once rendered (None before and after ``close``)."""
        return None if self._renderer is None else self._renderer.figure

    def render(self) -> npt.NDArray[np.uint8] | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        if self._renderer is None:
            self._renderer = Renderer(self.render_mode == "human", self.glide_path, self._task.criteria)
        self._renderer.update(self._trajectory)
        if self.render_mode == "human":
            self._renderer.show(float(self.metadata["render_fps"]))
            return None
        return self._renderer.frame()

    def close(self) -> None:
        if self._renderer is not None and self.render_mode == "human":
            self._renderer.close()
        self._renderer = None
