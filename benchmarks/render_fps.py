"""Frames per second of ``ZagiLanding-v0``'s ``render_mode="rgb_array"`` (a figure, not an assertion).

Run: .venv/bin/python benchmarks/render_fps.py [--frames 300] [--rounds 3]

One env, reset with seed 0, flies the trim action (a full approach, so the trajectory grows as
it does in a recorded episode); every step is followed by ``render()``. The timed part is
``render()`` alone (the step costs microseconds). The machine is shared and its load
changes within seconds, so the run is repeated ``--rounds`` times and the best and median
rounds are printed. Target (issue 5): >= 25 frames/s on the 2-core machine.
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import zagi  # noqa: F401  (registers ZagiLanding-v0)


def frames_per_second(frames: int) -> float:
    env = gym.make("ZagiLanding-v0", render_mode="rgb_array", turbulence="light")
    env.reset(seed=0)
    trim = np.array(env.unwrapped.trim_action, dtype=np.float32)
    env.render()  # the first frame builds the figure: not timed
    elapsed = 0.0
    for _ in range(frames):
        _, _, terminated, truncated, _ = env.step(trim)
        if terminated or truncated:
            env.reset()
        start = time.perf_counter()
        frame = env.render()
        elapsed += time.perf_counter() - start
        assert frame is not None and frame.shape == (480, 640, 3)
    env.close()
    return frames / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=300)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    rates = [frames_per_second(args.frames) for _ in range(args.rounds)]
    print(f"rgb_array render: {statistics.median(rates):.1f} frames/s median, {max(rates):.1f} best "
          f"({args.rounds} rounds of {args.frames} frames; 640 x 480)")


if __name__ == "__main__":
    main()
