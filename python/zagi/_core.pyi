"""Type stubs for the native module ``zagi._core`` (the Rust flight core).

Frames: NED inertial (altitude h = -pd), body forward-right-down. Units: SI, radians.
"""

from os import PathLike
from typing import Mapping, final

import numpy as np
import numpy.typing as npt
from typing_extensions import Self

__all__ = [
    "Airframe",
    "Linearization",
    "Simulator",
    "StateSpace",
    "Trim",
    "Wind",
    "ZagiError",
    "dryden_gusts",
    "dryden_parameters",
    "linearize",
    "solve_care",
    "solve_dare",
    "trim",
]

class ZagiError(Exception):
    """A numerical failure in the core (e.g. a state that became non-finite)."""

@final
class Airframe:
    """Airframe parameters; ``Airframe()`` is the Zagi (Beard & McLain Table E.1).

    Keyword arguments override single fields, e.g. ``Airframe(mass=2.0,
    deflection_drag="absolute")``; unknown names or invalid values raise ``ValueError``
    naming the field.
    """

    def __new__(cls, **fields: float | str) -> Self: ...
    @staticmethod
    def zagi() -> Airframe:
        """The Zagi flying wing."""
    @staticmethod
    def from_toml(path: str | PathLike[str]) -> Airframe:
        """Reads a TOML file; missing fields take the Zagi's values."""
    def to_toml(self, path: str | PathLike[str]) -> None:
        """Writes every field as TOML."""
    def to_dict(self) -> dict[str, float | str]:
        """Every field by name (SI units, radians)."""
    def __eq__(self, other: object, /) -> bool: ...

@final
class Wind:
    """Steady wind in NED (m/s, the air's velocity over the ground) plus Dryden gusts.

    ``turbulence``: "none", "light", "moderate" or "severe"; ``model``: "mil-f-8785c"
    (low-altitude MIL-F-8785C, sigma and L shrinking near the ground; the default) or
    "beard" (Beard & McLain Table 4.1).
    """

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
