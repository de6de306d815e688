"""What bad input gets at the Rust–Python boundary: a clear exception, never a panic, a
silent NaN or a flight from a state nobody gave; and the core's value classes pickle."""

import copy
import math
import pickle

import numpy as np
import pytest

import zagi
from zagi import _core


def test_a_rust_panic_becomes_a_zagi_error():
    with pytest.raises(zagi.ZagiError, match="internal error.*boom"):
        _core._provoke_panic("boom")
    # An ordinary `except Exception` catches it (pyo3's PanicException would escape it).
    try:
        _core._provoke_panic("again")
    except Exception as e:  # noqa: BLE001
        assert isinstance(e, zagi.ZagiError)


def test_a_simulator_steps_only_after_a_reset():
    sim = zagi.Simulator(model="six_dof", seed=1)
    controls = {"delta_e": -0.1, "delta_a": 0.0, "delta_t": 0.5}
    with pytest.raises(_core.ResetNeeded, match="reset"):
        sim.step(controls)
    assert isinstance(_core.ResetNeeded("x"), RuntimeError)
    trim = zagi.trim(13.0)
    sim.reset(trim.state)
    sim.step({k: trim.controls[k] for k in ("delta_e", "delta_a", "delta_t")})
    assert sim.time == pytest.approx(0.01)


@pytest.mark.parametrize("bad, field", [((math.nan, 0.0, 0.0), "action.delta_e"), ((0.0, 0.0, math.inf), "action.delta_t")])
def test_action_to_controls_rejects_non_finite_actions(bad, field):
    with pytest.raises(ValueError, match=field):
        zagi.action_to_controls(bad)


def test_action_to_controls_clips_and_takes_any_sequence():
    limit = zagi.Airframe().to_dict()["elevon_limit"]
    de, da, dt = zagi.action_to_controls(np.array([3.0, -0.5, -7.0], dtype=np.float32))
    assert (de, da, dt) == pytest.approx((2 * limit, -limit, 0.0))
    assert zagi.action_to_controls([0.0, 0.0, 1.0])[2] == 1.0
    with pytest.raises(ValueError, match="action"):
        zagi.action_to_controls([0.0, 0.0])
    with pytest.raises(ValueError, match="controls.delta_a"):
        zagi.controls_to_action((0.0, math.nan, 0.5))


def test_a_non_finite_observation_is_rejected_by_name():
    obs = np.zeros(len(_core.OBSERVATION_FIELDS), dtype=np.float32)
    obs[_core.OBSERVATION_FIELDS.index(next(f for f in _core.OBSERVATION_FIELDS if f[0] == "va"))] = np.nan
    with pytest.raises(ValueError, match="observation.va"):
        _core.decode_observation(obs)
    policy = _core.ReferencePolicy("lqr", _core.LandingTaskConfig())
    with pytest.raises(ValueError, match="observation.va"):
        policy.act(obs)


@pytest.mark.parametrize(
    "value",
    [
        zagi.Airframe(mass=1.7, deflection_drag="absolute"),
        zagi.Wind(steady_ned=(1.0, -2.0, 0.0), turbulence="light", model="beard"),
        _core.LandingTaskConfig(turbulence="moderate", wind_speed=(1.0, 3.0), substeps=4, airframe=zagi.Airframe(mass=1.6)),
    ],
    ids=["airframe", "wind", "task_config"],
)
def test_value_classes_pickle_and_copy(value):
    for restored in (pickle.loads(pickle.dumps(value)), copy.deepcopy(value), copy.copy(value)):
        assert type(restored) is type(value)
        assert restored == value
        assert repr(restored) == repr(value)
