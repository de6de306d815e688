"""Rendering ZagiLanding-v0: rgb_array frames and RecordVideo (the ``video`` extra).

Speed is measured by ``benchmarks/render_fps.py``, not here.
"""

import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import zagi  # noqa: F401  (registers the env)
from zagi.env import ZagiLandingEnv

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    tomllib = pytest.importorskip("tomli")


def fly(env, steps, render_every=0):
    """Steps the trim action; returns the frames rendered every ``render_every`` steps."""
    trim = np.array(env.unwrapped.trim_action, dtype=np.float32)
    frames = []
    for k in range(1, steps + 1):
        env.step(trim)
        if render_every and k % render_every == 0:
            frames.append(env.render())
    return frames


def test_rgb_array_frames_have_the_right_shape_and_follow_the_aircraft():
    env = gym.make("ZagiLanding-v0", render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    assert first.dtype == np.uint8 and first.shape == (480, 640, 3) and first.flags.c_contiguous
    frames = fly(env, 150, render_every=50)
    for a, b in zip([first, *frames], frames):
        assert a.shape == b.shape and (a != b).any()
    # A frame is a copy: the next render does not change it.
    kept = frames[-1].copy()
    fly(env, 5, render_every=1)
    np.testing.assert_array_equal(frames[-1], kept)


def test_a_frame_drawn_over_the_cached_background_is_a_full_redraw():
    # Rendering every step (the moving artists over the cached background, redrawn when
    # the axes limits change) gives the frame a new env draws from scratch.
    every = ZagiLandingEnv(render_mode="rgb_array")
    once = ZagiLandingEnv(render_mode="rgb_array")
    every.reset(seed=5)
    once.reset(seed=5)
    every.render()
    fly(every, 200, render_every=1)
    fly(once, 200)
    np.testing.assert_array_equal(every.render(), once.render())
    # A new episode starts a new trajectory.
    every.reset(seed=6)
    fresh = ZagiLandingEnv(render_mode="rgb_array")
    fresh.reset(seed=6)
    np.testing.assert_array_equal(every.render(), fresh.render())


def test_render_without_a_mode_warns_and_returns_none():
    env = ZagiLandingEnv()
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None


def test_the_video_extra_declares_moviepy():
    pyproject = tomllib.loads((Path(__file__).resolve().parents[1] / "pyproject.toml").read_text())
    video = pyproject["project"]["optional-dependencies"]["video"]
    assert any(req.replace(" ", "").startswith("moviepy>=1.0") for req in video)


def test_record_video_writes_an_mp4(tmp_path):
    pytest.importorskip("moviepy", reason="RecordVideo needs the video extra (pip install 'zagi[video]')")
    from gymnasium.wrappers import RecordVideo

    folder = tmp_path / "videos"
    env = RecordVideo(gym.make("ZagiLanding-v0", render_mode="rgb_array"), str(folder), episode_trigger=lambda e: e == 0)
    env.reset(seed=0)
    fly(env, 25)
    env.close()
    (video,) = folder.glob("*.mp4")
    assert video.stat().st_size > 0
