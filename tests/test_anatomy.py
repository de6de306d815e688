"""The failure anatomy (zagi.anatomy) on two episodes: it flies, records and plots."""

import math

import numpy as np

from zagi import anatomy


def test_anatomy_flies_two_episodes_and_writes_its_figure(tmp_path):
    records = anatomy.fly("x8", "pid", 2)
    assert len(records) == 2
    for r in records:
        assert len(r["h"]) <= 151 and r["to_end"][-1] == 0.0 and r["to_end"][0] >= -anatomy.WINDOW - 0.05
        assert np.all(np.abs(r["a_e"]) <= 1.0)
        assert r["reason"] != "truncated"
    rows = anatomy.summarize(records)
    assert sum(row["n"] for row in rows) == 2
    for row in rows:
        assert 0.0 <= row["elevon_saturated"] <= 1.0 and 0.0 <= row["throttle_limit"] <= 1.0
    path = tmp_path / "anatomy_x8_pid.png"
    anatomy.plot(records, "test", path)
    assert path.stat().st_size > 10_000
    assert "| x8 | pid |" in anatomy.markdown({("x8", "pid"): rows})


def test_saturation_is_measured_from_the_actions():
    rec = {"a_e": np.array([0.5, 0.9, 0.0, 0.0]), "a_a": np.array([0.5, 0.0, 0.0, 0.0]),
           "a_t": np.array([-1.0, -1.0, 0.0, 1.0])}
    sat = anatomy.saturation(rec)
    assert sat["elevon"] == 0.25 and sat["throttle"] == 0.75 and sat["throttle_idle"] == 0.5
    assert math.isclose(sat["aileron_part"], 0.5)
    assert anatomy.limiting_factor("hard", {**sat, "elevon": 0.5}, 0.0).startswith("saturation")
    assert anatomy.limiting_factor("success", sat, 0.0) == "–"
    assert anatomy.limiting_factor("short", {**sat, "throttle": 0.0}, 0.2) == "guidance geometry"
