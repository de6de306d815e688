"""Type stubs for the native module ``zagi._core`` (the Rust flight core).

Frames: NED inertial (altitude h = -pd), body forward-right-down. Units: SI, radians.
"""

from os import PathLike
from typing import Any, Mapping, Sequence, TypedDict, final

import numpy as np
import numpy.typing as npt
from typing_extensions import Self

__all__ = [
    "PLANTS",
    "PLANT_PRESETS",
    "RANDOMIZATION_DEFAULTS",
    "SENSOR_SUITES",
    "AIRFRAMES",
    "Airframe",
    "Linearization",
    "Simulator",
    "StateSpace",
    "Trim",
    "Wind",
    "ResetNeeded",
    "ZagiError",
    "dryden_gusts",
    "dryden_parameters",
    "linearize",
    "reference_step_seconds",
    "ReferencePolicy",
    "run_scenario",
    "_provoke_panic",
    "CONTROLLERS",
    "AUTOPILOTS",
    "SCENARIOS",
    "solve_care",
    "solve_dare",
    "trim",
    # landing environment
    "ACTION_NAMES",
    "END_FIGURES",
    "FLIGHT_NAMES",
    "GUST_MODELS",
    "LandingBatch",
    "LandingTask",
    "LandingTaskConfig",
    "MAX_EPISODE_STEPS",
    "OBSERVATION_FIELDS",
    "OUTCOMES",
    "REASONS",
    "TASK_DEFAULTS",
    "TASK_KEYWORDS",
    "TOUCHDOWN_CRITERIA",
    "TRUNCATED_CODE",
    "TURBULENCE_LEVELS",
    "WIND_FIGURES",
    "action_to_controls",
    "controls_to_action",
    "decode_observation",
    "steepest_glide_slope",
]

class ZagiError(Exception):
    """A numerical failure in the core (e.g. a state that became non-finite)."""

class ResetNeeded(RuntimeError):
    """An episode was stepped before its first reset or after it ended."""

#: The thesis' simulations ``run_scenario`` flies, by name.
SCENARIOS: tuple[str, ...]
#: The autopilot families of the thesis' simulations, by name.
CONTROLLERS: tuple[str, ...]
#: Every autopilot family ``ReferencePolicy`` flies, by name (CONTROLLERS and "tecs").
AUTOPILOTS: tuple[str, ...]

#: The shipped airframes, by name (one TOML file each, every value with its source).
AIRFRAMES: tuple[str, ...]

@final
class Airframe:
    """Airframe parameters: a shipped airframe by ``name`` (``AIRFRAMES``; the Zagi of
    Beard & McLain Table E.1 by default, the Skywalker X8 of Gryte et al. 2018).

    Keyword arguments override single fields, e.g. ``Airframe(mass=2.0,
    deflection_drag="absolute")`` or ``Airframe("x8", jxz=0.09343)``; the drag and
    pitch-stall forms take dicts (``drag={"form": "polar", ...}``). An unknown name, field
    or invalid value raises ``ValueError`` naming it.
    """
    def __getnewargs_ex__(self) -> tuple[tuple[Any, ...], dict[str, Any]]:
        """Pickle and copy support: the constructor's arguments."""

    def __new__(cls, name: str = "zagi", **fields: Any) -> Self: ...
    @staticmethod
    def zagi() -> Airframe:
        """The Zagi flying wing."""
    @staticmethod
    def named(name: str) -> Airframe:
        """A shipped airframe by name; an unknown name raises ``ValueError`` listing them."""
    @staticmethod
    def from_toml(path: str | PathLike[str]) -> Airframe:
        """Reads a TOML file in which every field is given; a missing, unknown or
        non-finite field raises ``ValueError`` naming it."""
    @property
    def name(self) -> str:
        """The airframe's name."""
    def to_toml(self, path: str | PathLike[str]) -> None:
        """Writes every field as TOML."""
    def to_dict(self) -> dict[str, Any]:
        """Every field by name (SI units, radians; the forms as dicts)."""
    def __eq__(self, other: object, /) -> bool: ...

@final
class Wind:
    """Steady wind in NED (m/s, the air's velocity over the ground) plus Dryden gusts.

    ``turbulence``: "none", "light", "moderate" or "severe"; ``model``: "mil-f-8785c"
    (low-altitude MIL-F-8785C, sigma and L shrinking near the ground; the default) or
    "beard" (Beard & McLain Table 4.1).
    """
    def __getnewargs_ex__(self) -> tuple[tuple[Any, ...], dict[str, Any]]:
        """Pickle and copy support: the constructor's arguments."""

    def __new__(
        cls,
        steady_ned: tuple[float, float, float] = ...,
        turbulence: str = "none",
        model: str = "mil-f-8785c",
    ) -> Self: ...
    @property
    def steady_ned(self) -> tuple[float, float, float]: ...
    @property
    def turbulence(self) -> str: ...
    @property
    def model(self) -> str: ...

@final
class Simulator:
    """One flight model stepped with fixed-step RK4.

    Models and their named states (units) and controls:

    - ``six_dof``: pn, pe, pd (m, NED), u, v, w (m/s, body), e0..e3 (unit quaternion
      body -> NED), p, q, r (rad/s); controls delta_e, delta_a (rad, virtual elevator and
      aileron, each elevon saturated at the airframe's limit), delta_t (0..1, clipped).
      ``reset`` also accepts phi, theta, psi (rad) in place of e0..e3.
    - ``point_mass_2d``: x, y (m), v (m/s), psi (rad); controls a_lon, a_lat (m/s^2).
    - ``coordinated_2d``: x, y (m), phi, psi (rad), v (m/s); controls u1 (T/m, m/s^2),
      u2 (roll rate, rad/s).
    - ``point_mass_3d``: x, y, z (m, NED), phi, gamma, psi (rad), v (m/s); controls
      thrust (N), roll_rate (rad/s), c_l.

    The point-mass models assume calm air; giving them a wind raises ``ValueError``.
    ``seed`` drives the Dryden gusts (``None``: drawn from the OS).
    """

    def __new__(
        cls,
        model: str = "six_dof",
        airframe: Airframe | None = None,
        wind: Wind | None = None,
        dt: float = 0.01,
        seed: int | None = None,
    ) -> Self: ...
    def reset(self, state: Mapping[str, float], seed: int | None = None) -> None:
        """Sets the state (every field by name) and the clock to zero; with ``seed`` the
        gusts restart from it, otherwise their random stream continues."""
    def step(self, controls: Mapping[str, float]) -> None:
        """Advances one step of ``dt`` seconds with the named controls (all required).
        Raises ``ValueError`` for missing, unknown or non-finite controls and
        ``ZagiError`` if the state would become non-finite (it is then left unchanged)."""
    @property
    def state(self) -> dict[str, float]: ...
    @property
    def outputs(self) -> dict[str, float]:
        """six_dof only: va (m/s), alpha, beta, phi, theta, psi (rad), h (m), and the
        current gust gust_u, gust_v, gust_w (m/s, body axes)."""
    @property
    def time(self) -> float: ...
    @property
    def state_names(self) -> list[str]: ...
    @property
    def control_names(self) -> list[str]: ...

def dryden_gusts(
    turbulence: str,
    va: float,
    altitude: float,
    duration: float,
    dt: float = 0.01,
    seed: int = 0,
    model: str = "mil-f-8785c",
) -> npt.NDArray[np.float64]:
    """Body-axis gusts (u, v, w) in m/s at constant airspeed ``va`` (m/s) and
    ``altitude`` (m), shape (round(duration / dt), 3)."""

def dryden_parameters(turbulence: str, altitude: float, model: str = "mil-f-8785c") -> dict[str, float]:
    """sigma_u, sigma_v, sigma_w (m/s) and l_u, l_v, l_w (m) at an altitude (m)."""

def reference_step_seconds(steps: int) -> float:
    """Seconds that ``steps`` steps of the reference physics take on this thread (``cargo
    bench``'s ``six_dof_step_with_dryden``, ``rust/dynamics/reference_step.rs``)."""

@final
class Trim:
    """A trim of one model: the state and controls that fly a steady path."""

    @property
    def model(self) -> str: ...
    @property
    def state(self) -> dict[str, float]:
        """The model's named trim state (six_dof: Euler-angle form, pd = -100 m)."""
    @property
    def controls(self) -> dict[str, float]:
        """six_dof: delta_e, delta_a, delta_t and elevon_right, elevon_left (rad)."""
    @property
    def alpha(self) -> float | None: ...
    @property
    def beta(self) -> float | None: ...
    @property
    def phi(self) -> float | None: ...
    @property
    def theta(self) -> float | None: ...
    @property
    def residual(self) -> float:
        """||f(x*, u*) - xdot*||_2 on the model's own derivative."""
    @property
    def target(self) -> tuple[float, float, float]:
        """(va, gamma, radius) that was trimmed for."""

def trim(
    va: float,
    gamma: float = 0.0,
    radius: float = ...,
    model: str = "six_dof",
    airframe: Airframe | None = None,
) -> Trim:
    """Trim for airspeed ``va`` (m/s), flight-path angle ``gamma`` (rad, + climb) and turn
    radius (m; inf straight, + right, - left). Outside the envelope raises ``ValueError``
    naming the limit (delta_t, elevon_right/left, alpha_stall, c_l_max) and the value
    it would need."""

@final
class StateSpace:
    """A linear subsystem xdot = A x + B u about a trim (deviations from it)."""

    @property
    def a(self) -> npt.NDArray[np.float64]: ...
    @property
    def b(self) -> npt.NDArray[np.float64]: ...
    @property
    def state_names(self) -> list[str]: ...
    @property
    def input_names(self) -> list[str]: ...

@final
class Linearization:
    """The 6-DoF model linearized about a trim: 12 Euler-angle states, inputs delta_e,
    delta_a, delta_t."""

    @property
    def a(self) -> npt.NDArray[np.float64]: ...
    @property
    def b(self) -> npt.NDArray[np.float64]: ...
    @property
    def state_names(self) -> list[str]: ...
    @property
    def input_names(self) -> list[str]: ...
    def longitudinal(self) -> StateSpace:
        """States u, w, q, theta, h; inputs delta_e, delta_t."""
    def lateral(self) -> StateSpace:
        """States v, p, r, phi, psi; input delta_a."""
    def transfer_functions(self) -> dict[str, float]:
        """Beard & McLain's a_phi1, a_phi2, a_theta1..3, a_v1..3 at the trim."""
    def modes(self) -> list[dict[str, float | str | None]]:
        """Named flight modes: name, subsystem, real, imag, wn, zeta, time_constant."""

def linearize(trim: Trim) -> Linearization:
    """Linearizes the 6-DoF model about a six_dof trim."""

def solve_care(
    a: npt.ArrayLike, b: npt.ArrayLike, q: npt.ArrayLike, r: npt.ArrayLike
) -> npt.NDArray[np.float64]:
    """Stabilizing X of A'X + XA - XBR^-1B'X + Q = 0 (solved in Rust)."""

def solve_dare(
    a: npt.ArrayLike, b: npt.ArrayLike, q: npt.ArrayLike, r: npt.ArrayLike
) -> npt.NDArray[np.float64]:
    """Stabilizing X of X = A'XA - A'XB(R + B'XB)^-1 B'XA + Q (solved in Rust)."""

# ---- landing environment (rust/task/episode.rs, rust/task/batch.rs; wrapped by zagi.env, zagi.vector) ----

OBSERVATION_FIELDS: tuple[tuple[str, float, float, float, float, str], ...]
"""The observation layout: (name, offset, scale, low, high, description) per field; the
value is (quantity - offset) / scale as float32, clipped to [low, high]."""
ACTION_NAMES: tuple[str, str, str]
"""("delta_e", "delta_a", "delta_t"): the normalized action's components."""
FLIGHT_NAMES: tuple[str, ...]
"""The measured flight record's fields (``decode_observation`` and ``LandingTask.flight``)."""
OUTCOMES: tuple[str, ...]
"""Episode outcomes by code: good, success, fail, crash, out_of_corridor, diverged."""
REASONS: tuple[str, ...]
"""End reasons by code."""
END_FIGURES: tuple[str, ...]
"""Names of the end record's figures (touchdown, or the final instant)."""
WIND_FIGURES: tuple[str, ...]
"""Names of the episode's wind figures."""
TRUNCATED_CODE: int
"""Outcome and reason code of an episode truncated in the air (LandingBatch)."""
MAX_EPISODE_STEPS: int
"""Steps of the registered time limit of ZagiLanding-v0 (3000: 60 s at the default 50 Hz)."""
TURBULENCE_LEVELS: tuple[str, ...]
"""Dryden turbulence levels: ("none", "light", "moderate", "severe")."""
GUST_MODELS: tuple[str, ...]
"""Gust intensity models: ("mil-f-8785c", "beard")."""

class _TaskDefaults(TypedDict):
    turbulence: str
    gust_model: str
    wind_speed: tuple[float, float]
    wind_direction: tuple[float, float]
    glide_slope: float | None
    approach_speed: float | None
    dispersion: float
    start_distance: float
    control_rate: float
    substeps: int | None
    airframe: Airframe | None
    plant: str
    actuators: bool | dict[str, float] | None
    rotational_gusts: bool | None
    deflection_drag: str | None
    sensors: str | None
    action_delay: int | None
    sideslip_limit: bool | float | None
    randomize: bool | dict[str, float] | None
    action_penalty: float
    reward_weights: dict[str, float]
    sensor_faults: dict[str, float]

PLANTS: tuple[str, ...]
"""The plant presets: ("ideal", "realistic") (``docs/plant.md``)."""
SENSOR_SUITES: tuple[str, ...]
"""The sensors behind the observation: ("ideal", "typical", "ekf") (``docs/sensors.md``)."""
PLANT_PRESETS: dict[str, dict[str, object]]
"""Each preset's items: actuators (False for instant surfaces, else the servo and motor
figures natural_frequency rad/s, damping, rate_limit rad/s, throttle_time_constant s),
rotational_gusts, deflection_drag (the Zagi's: "linear" or "absolute"), sensors, action_delay
(control steps) and sideslip_limit (rad, or False for none)."""
RANDOMIZATION_DEFAULTS: dict[str, float]
"""What ``randomize=True`` draws (``docs/plant.md``): the relative half-widths airframe
(every aerodynamic coefficient), mass_inertia (mass, Jx, Jy, Jz, Jxz) and actuators (servo
omega0 and rate limit, throttle time constant), each multiplier U(1 - w, 1 + w), and
sensors, the probability of flying the typical sensors."""

TASK_DEFAULTS: _TaskDefaults
#: The landing task's keywords (``LandingTaskConfig``'s, the env's), declared once in the core.
TASK_KEYWORDS: tuple[str, ...]
"""The landing task's keyword arguments and their defaults (SI units, radians), as
``LandingTaskConfig()`` takes them: wind_speed (m/s) and wind_direction (rad) as (min, max)
ranges; substeps None (the fewest RK4 sub-steps at 100 Hz or finer) and airframe None (the
Zagi); plant "realistic" with its items None (the preset's, ``PLANT_PRESETS``); randomize
None (off)."""

class _TouchdownCriteria(TypedDict):
    stall_speed: float
    good_sink: float
    max_sink: float
    crash_sink: float
    good_lateral: float
    max_lateral: float
    good_roll: float
    max_roll: float
    good_speed_ratio: float
    good_along: tuple[float, float]
    along: tuple[float, float]
    good_pitch: tuple[float, float]
    pitch: tuple[float, float]

TOUCHDOWN_CRITERIA: _TouchdownCriteria
"""The touchdown criteria of the Zagi (``docs/landing.md``), SI units and radians: sink
rates good_sink, max_sink (success) and crash_sink (m/s); |lateral| limits good_lateral and
max_lateral (m); along-track ranges good_along and along (m, (lo, hi) from the aim point);
|roll| limits good_roll and max_roll (rad); pitch ranges good_pitch and pitch (rad, (lo,
hi)); good_speed_ratio (the top of the good airspeed band, a multiple of stall_speed) and
stall_speed (m/s). ``LandingTask.criteria`` gives them for a task's airframe."""

@final
class LandingTaskConfig:
    """The landing task's settings, one keyword of ``TASK_KEYWORDS`` each (None keeps the
    default): light turbulence, wind 0-4 m/s from anywhere, the airframe's derived glide
    slope and approach speed (4 deg and 13 m/s for the Zagi), dispersion 1, 300 m out,
    50 Hz with RK4 sub-steps at 100 Hz, the realistic plant: ``plant`` picks a preset of
    ``PLANT_PRESETS`` and the plant items override it; no randomization: ``randomize`` True
    or a dict over ``RANDOMIZATION_DEFAULTS`` draws the plant at every reset. ``airframe``
    takes a name of ``AIRFRAMES`` or an ``Airframe``. An unknown keyword or a bad value
    raises ``ValueError`` naming it (``randomize.<key>``)."""
    def __getnewargs_ex__(self) -> tuple[tuple[Any, ...], dict[str, Any]]:
        """Pickle and copy support: the constructor's arguments."""

    def __new__(
        cls,
        *,
        turbulence: str | None = None,
        gust_model: str | None = None,
        wind_speed: tuple[float, float] | None = None,
        wind_direction: tuple[float, float] | None = None,
        glide_slope: float | None = None,
        approach_speed: float | None = None,
        dispersion: float | None = None,
        start_distance: float | None = None,
        control_rate: float | None = None,
        substeps: int | None = None,
        airframe: Airframe | str | None = None,
        plant: str | None = None,
        actuators: bool | dict[str, float] | None = None,
        rotational_gusts: bool | None = None,
        deflection_drag: str | None = None,
        sensors: str | None = None,
        action_delay: int | None = None,
        sideslip_limit: bool | float | None = None,
        randomize: bool | Mapping[str, float] | None = None,
        action_penalty: float | None = None,
        reward_weights: Mapping[str, float] | None = None,
        sensor_faults: Mapping[str, float] | None = None,
    ) -> Self: ...
    def to_dict(self) -> dict[str, object]:
        """Every setting by name."""

@final
class LandingTask:
    """One landing; trims the approach on construction (``ValueError`` naming
    ``glide_slope`` or ``approach_speed`` when the airframe cannot fly it)."""

    def __new__(cls, config: LandingTaskConfig) -> Self: ...
    def reset(self, seed: int, observation: npt.NDArray[np.float32]) -> None:
        """Starts an episode from ``seed``; writes the observation (23 float32) in place."""
    def step(
        self, action: npt.NDArray[np.float32] | npt.NDArray[np.float64], observation: npt.NDArray[np.float32]
    ) -> tuple[float, bool]:
        """One control step with a (3,) float32 or float64 action; returns (reward, terminated).
        ``TypeError`` for another kind of action, ``ValueError`` for a non-finite one,
        ``RuntimeError`` before a reset or after the episode ended."""
    def episode_actions(self) -> npt.NDArray[np.float64]:
        """The actions stepped since the last reset, shape (steps, 3)."""
    def end_record(self) -> tuple[str, str, bool, bool, bool, list[float], list[float]] | None:
        """(outcome, reason, touched_down, success, good, END_FIGURES values, WIND_FIGURES
        values) once the episode has ended."""
    def wind_figures(self) -> list[float]:
        """The episode's wind (WIND_FIGURES)."""
    def plant_variation(self) -> dict[str, float | bool] | None:
        """The episode's draw with randomization (every multiplier by field name,
        typical_sensors and added_delay); None without it or before the first reset."""
    def flight(self) -> list[float]:
        """The measured flight (FLIGHT_NAMES)."""
    @property
    def glide_path(self) -> tuple[float, float]:
        """(h_aim, tan(glide_slope))."""
    @property
    def criteria(self) -> _TouchdownCriteria:
        """The touchdown criteria for the task's airframe (as ``TOUCHDOWN_CRITERIA``)."""
    @property
    def stall_speed(self) -> float: ...
    @property
    def trim_action(self) -> tuple[float, float, float]:
        """The normalized action of the approach trim (the configured airframe's)."""
    @property
    def config(self) -> LandingTaskConfig: ...

@final
class LandingBatch:
    """N landings stepped in one call into caller-provided buffers (GIL released).
    ``autoreset``: "next_step", "same_step" or "disabled"; ``threads`` 0: all cores."""

    def __new__(
        cls,
        config: LandingTaskConfig,
        num_envs: int,
        max_episode_steps: int | None = None,
        autoreset: str = "next_step",
        threads: int = 0,
    ) -> Self: ...
    def reset(
        self,
        seeds: npt.NDArray[np.uint64],
        observations: npt.NDArray[np.float32],
        wind: npt.NDArray[np.float64],
        mask: npt.NDArray[np.bool_] | None = None,
    ) -> None:
        """Resets the masked envs (all when None) from their seeds."""
    def step(
        self,
        actions: npt.NDArray[np.float64],
        seeds: npt.NDArray[np.uint64],
        observations: npt.NDArray[np.float32],
        rewards: npt.NDArray[np.float64],
        terminated: npt.NDArray[np.bool_],
        truncated: npt.NDArray[np.bool_],
        reset: npt.NDArray[np.bool_],
        final_observations: npt.NDArray[np.float32],
        codes: npt.NDArray[np.uint8],
        info: npt.NDArray[np.float64],
        reset_wind: npt.NDArray[np.float64],
    ) -> int:
        """One step of every env, writing every buffer in place (see rust/task/batch.rs);
        returns how many envs ended or were reset in it."""
    def end_record(self, index: int) -> tuple[str, str, bool, bool, bool, list[float], list[float]] | None: ...
    def plant_variation(self, index: int) -> dict[str, float | bool] | None:
        """Env ``index``'s draw, as ``LandingTask.plant_variation``."""
    @property
    def num_envs(self) -> int: ...
    @property
    def threads(self) -> int:
        """Threads a step uses."""

def decode_observation(observation: npt.NDArray[np.float32], time: float = 0.0) -> dict[str, float]:
    """The measured flight (FLIGHT_NAMES, SI units, radians) that an observation encodes."""

def action_to_controls(
    action: Sequence[float] | npt.NDArray[Any], airframe: Airframe | None = None
) -> tuple[float, float, float]:
    """(delta_e, delta_a, delta_t) of a normalized action: three finite values (else
    ``ValueError`` naming ``action.<name>``), clipped to [-1, 1]."""

def controls_to_action(
    controls: Sequence[float] | npt.NDArray[Any], airframe: Airframe | None = None
) -> tuple[float, float, float]:
    """The normalized action of (delta_e, delta_a, delta_t): three finite values (else
    ``ValueError`` naming ``controls.<name>``), clipped to [-1, 1]."""

def _provoke_panic(message: str) -> None:
    """Panics inside the boundary's guard: raises ``ZagiError`` (for the tests)."""

def steepest_glide_slope(va: float, airframe: Airframe | None = None) -> float | None:
    """The steepest glide slope (rad) with a steady trimmed descent at ``va`` m/s."""

def run_scenario(
    scenario: str,
    controller: str,
    turbulence: str = "none",
    crosswind: float = 0.0,
    seed: int = 1,
    plant: str | None = None,
    sensors: str | None = None,
    airframe: str | None = None,
) -> tuple[npt.NDArray[np.float64], list[str], list[str], str]:
    """Runs one of ``SCENARIOS`` with one of ``CONTROLLERS`` (``airframe``: a name of
    ``AIRFRAMES``, None the Zagi; the landing flies at its derived approach speed). Returns the samples (one row
    per step; SI, radians, runway frame), their column names, the flight mode per sample
    and a JSON summary: ``metrics`` (RMS tracking errors), ``landing`` (None, or
    ``touchdown`` figures and ``verdict``) and ``end`` (None, or the landing episode's
    ``outcome`` and ``reason``). The landing is a ``ZagiLanding-v0`` episode without
    dispersion flown by the reference policy; on the thesis' plant unless ``plant`` (one of
    ``PLANTS``) or ``sensors`` names another (the landing only; ValueError otherwise)."""

@final
class ReferencePolicy:
    """The "pid", "lqr" or "tecs" autopilot with the landing guidance, acting on one env's
    ZagiLanding-v0 observations (see zagi.policies); ``ValueError`` naming ``controller``
    for another name."""

    def __new__(cls, controller: str, config: LandingTaskConfig) -> Self: ...
    def reset(self) -> None:
        """Clears the controller state at an episode start."""
    def act(self, observation: npt.NDArray[np.float32]) -> npt.NDArray[np.float32]:
        """The normalized action (3,) for one observation (23,)."""
