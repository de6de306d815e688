"""Simulation, trim, autopilots and RL for the automatic landing of the Zagi flying wing.

Frames and units: NED inertial frame, forward-right-down body frame, SI units, radians.
The physics lives in the Rust core ``zagi._core``; this package re-exports it.
"""

from zagi._core import (
    Airframe,
    Linearization,
    Simulator,
    StateSpace,
    Trim,
    Wind,
    ZagiError,
    dryden_gusts,
    dryden_parameters,
    linearize,
    solve_care,
    solve_dare,
    trim,
)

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
__version__ = "0.1.0"
