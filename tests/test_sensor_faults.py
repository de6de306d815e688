"""The EKF sensors and the sensor faults from Python: bad settings are ValueErrors naming
the field, and every fault leaves a finite observation and an ended or running episode."""

from __future__ import annotations

import numpy as np
import pytest

import zagi
from zagi import _core
from zagi.env import ZagiLandingEnv
from zagi.policies import LqrPolicy


def test_the_ekf_is_a_sensor_suite_and_faults_default_to_none():
    assert "ekf" in zagi.SENSOR_SUITES
    assert set(_core.TASK_DEFAULTS["sensor_faults"].values()) == {0.0}


@pytest.mark.parametrize(
    ("faults", "field"),
    [
        ({"gnss_outage": -1.0}, "sensor_faults.gnss_outage"),
        ({"range_spike_rate": 1.5}, "sensor_faults.range_spike_rate"),
        ({"range_dropout_rate": float("nan")}, "sensor_faults.range_dropout_rate"),
        ({"pitot_blok": 3.0}, "sensor_faults.pitot_blok"),
    ],
)
def test_bad_faults_name_the_field(faults, field):
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        ZagiLandingEnv(sensors="ekf", sensor_faults=faults)


def test_faults_without_sensors_are_refused():
    with pytest.raises(ValueError, match="sensor_faults"):
        ZagiLandingEnv(sensor_faults={"gnss_outage": 5.0})


@pytest.mark.parametrize("sensors", ["ekf", "typical"])
@pytest.mark.parametrize(
    "faults",
    [
        {"gnss_outage_start": 2.0, "gnss_outage": 10.0},
        {"range_spike_rate": 0.3, "range_dropout_rate": 0.3},
        {"pitot_block_start": 2.0, "pitot_block": 60.0},
    ],
)
def test_every_fault_leaves_a_finite_observation(sensors, faults):
    env = ZagiLandingEnv(sensors=sensors, sensor_faults=faults, turbulence="none")
    policy = LqrPolicy(env)
    obs, _ = env.reset(seed=900_000)
    policy.reset()
    for _ in range(zagi.MAX_EPISODE_STEPS):
        action, _ = policy.predict(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
        if terminated or truncated:
            assert isinstance(info["reason"], str)
            break
