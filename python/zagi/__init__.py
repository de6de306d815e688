"""Simulation, trim, autopilots and RL for the automatic landing of the Zagi flying wing.

Frames and units: NED inertial frame, forward-right-down body frame, SI units, radians.
The physics lives in the Rust core ``zagi._core``; this package re-exports it.
"""

import gymnasium as _gymnasium

from zagi._core import (
    ACTION_NAMES,
    FLIGHT_NAMES,
    GUST_MODELS,
    MAX_EPISODE_STEPS,
    OBSERVATION_FIELDS,
    PLANT_PRESETS,
    PLANTS,
    RANDOMIZATION_DEFAULTS,
    SENSOR_SUITES,
    TASK_DEFAULTS,
    TOUCHDOWN_CRITERIA,
    TURBULENCE_LEVELS,
    AIRFRAMES,
    Airframe,
    Linearization,
    Simulator,
    StateSpace,
    Trim,
    Wind,
    ZagiError,
    action_to_controls,
    controls_to_action,
    decode_observation,
    dryden_gusts,
    dryden_parameters,
    linearize,
    solve_care,
    solve_dare,
    steepest_glide_slope,
    trim,
)

__all__ = [
    "AIRFRAMES",
    "ENV_IDS",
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
    # the task's spec
    "GUST_MODELS",
    "MAX_EPISODE_STEPS",
    "TASK_DEFAULTS",
    "TOUCHDOWN_CRITERIA",
    "TURBULENCE_LEVELS",
    "PLANTS",
    "PLANT_PRESETS",
    "RANDOMIZATION_DEFAULTS",
    "SENSOR_SUITES",
    # landing environment
    "ACTION_NAMES",
    "FLIGHT_NAMES",
    "OBSERVATION_FIELDS",
    "action_to_controls",
    "controls_to_action",
    "decode_observation",
    "steepest_glide_slope",
]
__version__ = "0.1.0"

# ---- landing environments: ZagiLanding-v0 and one per further airframe (zagi.env, zagi.vector) ----
# One id per shipped airframe: the same env with ``airframe=<name>`` (ENV_IDS).
ENV_IDS = {name: ("ZagiLanding-v0" if name == "zagi" else f"{name.upper()}Landing-v0") for name in AIRFRAMES}
for _airframe, _env_id in ENV_IDS.items():
    if _env_id not in _gymnasium.registry:
        # The core's time limit: 3000 steps, 60 s at the default 50 Hz.
        _gymnasium.register(
            id=_env_id,
            entry_point="zagi.env:ZagiLandingEnv",
            vector_entry_point="zagi.vector:ZagiLandingVectorEnv",
            max_episode_steps=MAX_EPISODE_STEPS,
            kwargs={} if _airframe == "zagi" else {"airframe": _airframe},
        )

# The policies (zagi.policies.PidPolicy, LqrPolicy and PpoPolicy).
from zagi import policies  # noqa: E402
