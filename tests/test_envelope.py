"""The gust-only sideslip envelope (zagi.envelope): its generator against the core's Dryden
gusts and the MIL-F-8785C sigma, and the envelope's trends."""

import math

import numpy as np

import zagi
from zagi import envelope


def test_side_gust_at_a_fixed_height_has_the_core_sigma_and_correlation():
    va, height = 13.0, 10.0
    sigma = zagi.dryden_parameters("light", height)["sigma_v"]
    ours = envelope.side_gusts("light", va, np.full(3000, height), runs=200, seed=1)
    core = zagi.dryden_gusts("light", va, height, 600.0, seed=1)[:, 1]
    # 200 x 30 s and 600 s: both within a few per cent of sigma
    assert abs(ours.std() / sigma - 1) < 0.05, (ours.std(), sigma)
    assert abs(core.std() / sigma - 1) < 0.08, (core.std(), sigma)
    lag = 100  # 1 s
    ours_r = np.mean(ours[:, :-lag] * ours[:, lag:]) / np.mean(ours**2)
    core_r = np.corrcoef(core[:-lag], core[lag:])[0, 1]
    assert abs(ours_r - core_r) < 0.08, (ours_r, core_r)


def test_beta_rms_at_a_fixed_height_is_atan_of_sigma_over_v():
    va, height = 12.0, 5.0
    sigma = zagi.dryden_parameters("moderate", height)["sigma_v"]
    beta = envelope.sideslip(envelope.side_gusts("moderate", va, np.full(2000, height), runs=300, seed=2), va)
    rms = float(np.sqrt(np.mean(beta**2)))
    # about 300 x 20 s / (2 T) ~ 1000 independent samples: a few per cent; atan's curvature ~1 %
    assert abs(rms / math.atan(sigma / va) - 1) < 0.06, (math.degrees(rms), math.degrees(math.atan(sigma / va)))


def test_the_approach_is_read_from_the_env():
    a = envelope.approach_of("zagi")
    assert a.sideslip_limit == zagi.PLANT_PRESETS["realistic"]["sideslip_limit"]
    h_aim, tan_g = zagi._core.LandingTask(zagi._core.LandingTaskConfig()).glide_path
    assert math.isclose(a.start_height, h_aim + a.start_distance * tan_g, rel_tol=1e-3)
    heights = envelope.approach_heights(a, a.approach_speed)
    assert heights[0] > 10.0 and heights[-1] == 0.0 and np.all(np.diff(heights) < 0)


def test_the_probability_grows_with_turbulence_and_falls_with_airspeed():
    a = envelope.approach_of("x8")
    runs = 400
    light = envelope.cell(a, "light", a.approach_speed, runs, seed=3)
    moderate = envelope.cell(a, "moderate", a.approach_speed, runs, seed=3)
    severe = envelope.cell(a, "severe", a.approach_speed, runs, seed=3)
    fast = envelope.cell(a, "severe", a.approach_speed + 4.0, runs, seed=3)
    assert light["probability"] < moderate["probability"] < severe["probability"], (light, moderate, severe)
    assert fast["probability"] < severe["probability"] and fast["rms_beta_deg"] < severe["rms_beta_deg"]
    assert light["lo"] <= light["probability"] <= light["hi"]
    assert light["possible"] and not severe["possible"]
