"""The frames of ``ZagiLanding-v0`` (``render_mode`` "rgb_array" or "human"): side view on
top, top view and attitude below, drawn with matplotlib (imported when a figure is made).

``zagi.env.ZagiLandingEnv.render`` makes one :class:`Renderer` per env and feeds it the
episode's flight rows (``zagi.FLIGHT_NAMES``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

from zagi import _core

__all__ = ["Renderer"]

_F = {name: i for i, name in enumerate(_core.FLIGHT_NAMES)}
_XYH = [_F["x"], _F["y"], _F["h"]]


def _round_up(value: float, step: float) -> float:
    return step * math.ceil(value / step)


class Renderer:
    """The 640 x 480 frame: side view on top, top view and attitude below.

    The figure and its artists are made once; a frame moves them (``set_data``, ``set_text``)
    rather than replotting (clearing and replotting three axes cost ~130 ms a frame). In
    rgb_array mode a frame draws only the moving artists over a cached picture of the rest
    (axes, ticks, glide path, runway, zones), redrawn only when the axes limits change; the
    limits are rounded up to whole steps so that they rarely do.
    """

    def __init__(self, interactive: bool, glide_path: tuple[float, float], criteria: Mapping[str, Any]) -> None:
        self.figure = _make_figure(interactive)
        self.glide_path = glide_path
        side, top, attitude = self.figure.axes
        self.glide = side.plot([], [], "--", color="tab:green", lw=1, label="glide path")[0]
        side.axhline(0.0, color="saddlebrown", lw=2)
        self.side_track = side.plot([], [], color="tab:blue", lw=1.5, label="flight")[0]
        self.side_now = side.plot([], [], "o", color="tab:red")[0]
        side.set(xlabel="x (m)", ylabel="h (m)")
        side.legend(loc="upper right", fontsize=8)
        # The success zone of the touchdown criteria: the strip's width, the along-track window.
        top.axhspan(-criteria["max_lateral"], criteria["max_lateral"], xmin=0.0, xmax=1.0, color="0.85")
        top.axhline(0.0, color="0.4", lw=1, ls="--")
        top.axvspan(*criteria["along"], color="tab:green", alpha=0.15)
        self.top_track = top.plot([], [], color="tab:blue", lw=1.5)[0]
        self.top_now = top.plot([], [], "o", color="tab:red")[0]
        top.set(xlabel="x (m)", ylabel="y (m, right)")
        angle = np.linspace(0.0, 2.0 * np.pi, 100)
        attitude.plot(np.cos(angle), np.sin(angle), color="0.3")
        self.horizon = attitude.plot([], [], color="tab:blue", lw=2)[0]
        attitude.plot([-0.5, -0.1, 0.1, 0.5], [0, 0, 0, 0], color="tab:orange", lw=3)
        attitude.set(xlim=(-1.2, 1.2), ylim=(-1.2, 1.2), aspect="equal", xticks=[], yticks=[])
        # Titles as wide as they get, so that the layout made once leaves room for them.
        self.side_title = side.set_title("t = 00.00 s   Va = 00.0 m/s   h_dot = -0.00 m/s", fontsize=9)
        self.attitude_title = attitude.set_title("roll -00.0  pitch -00.0  yaw -000.0 deg", fontsize=8)
        self.moving = [self.side_track, self.side_now, self.side_title, self.top_track, self.top_now,
                       self.horizon, self.attitude_title]
        if not interactive:
            # Animated artists are left out of a full draw (the cached background).
            for artist in self.moving:
                artist.set_animated(True)
        self.limits: tuple[float, float, float] | None = None
        self.background: Any = None
        self.set_limits((-60.0, 8.0, 8.0))
        self.figure.tight_layout()
        # The trajectory seen so far (x, y, h), grown in place: rendering stays O(1) per step.
        self._source: list[list[float]] | None = None
        self._xyh = np.zeros((256, 3))
        self._count = 0

    def set_limits(self, limits: tuple[float, float, float]) -> None:
        if limits == self.limits:
            return
        side, top, _ = self.figure.axes
        x_lo, h_hi, y_span = limits
        h_aim, tan_gs = self.glide_path
        # Enough points that the path's meeting with the ground (h_aim / tan_gs) is drawn as a kink.
        xs = np.linspace(x_lo, 60.0, 200)
        self.glide.set_data(xs, np.maximum(h_aim - xs * tan_gs, 0.0))
        side.set(xlim=(x_lo, 60.0), ylim=(-1.0, h_hi))
        top.set(xlim=(x_lo, 60.0), ylim=(y_span, -y_span))
        self.limits = limits
        self.background = None

    def track(self, trajectory: list[list[float]]) -> npt.NDArray[np.float64]:
        """(x, y, h) of every flight row of ``trajectory`` (a new list each episode)."""
        if trajectory is not self._source or len(trajectory) < self._count:
            self._source, self._count = trajectory, 0
        n = len(trajectory)
        if n > len(self._xyh):
            self._xyh = np.concatenate([self._xyh, np.zeros((max(n, 2 * len(self._xyh)) - len(self._xyh), 3))])
        if n > self._count:
            self._xyh[self._count : n] = np.asarray(trajectory[self._count : n])[:, _XYH]
        self._count = n
        return self._xyh[:n]

    def update(self, trajectory: list[list[float]]) -> None:
        xyh = self.track(trajectory)
        if not len(xyh):
            for line in (self.side_track, self.side_now, self.top_track, self.top_now, self.horizon):
                line.set_data([], [])
            self.side_title.set_text("")
            self.attitude_title.set_text("")
            return
        x, y, h = xyh.T
        now = trajectory[-1]
        self.set_limits((
            10.0 * math.floor((min(float(x.min()), -50.0) - 10.0) / 10.0),
            _round_up(max(float(h.max()), 5.0) + 3.0, 5.0),
            _round_up(max(float(np.abs(y).max()), 5.0) + 3.0, 5.0),
        ))
        self.side_track.set_data(x, h)
        self.side_now.set_data([now[_F["x"]]], [now[_F["h"]]])
        self.side_title.set_text(
            f"t = {now[_F['time']]:.2f} s   Va = {now[_F['va']]:.1f} m/s   h_dot = {now[_F['h_dot']]:.2f} m/s"
        )
        self.top_track.set_data(x, y)
        self.top_now.set_data([now[_F["x"]]], [now[_F["y"]]])
        phi, theta, psi = now[_F["phi"]], now[_F["theta"]], now[_F["psi"]]
        # Artificial horizon: the horizon line tilts with roll and moves with pitch.
        offset = -math.degrees(theta) / 30.0
        c, s = math.cos(-phi), math.sin(-phi)
        self.horizon.set_data([-1.5 * c - offset * s, 1.5 * c - offset * s], [-1.5 * s + offset * c, 1.5 * s + offset * c])
        self.attitude_title.set_text(
            f"roll {math.degrees(phi):.1f}  pitch {math.degrees(theta):.1f}  yaw {math.degrees(psi):.1f} deg"
        )

    def frame(self) -> npt.NDArray[np.uint8]:
        """The RGB frame (rgb_array mode): the cached background, the moving artists over it."""
        canvas = self.figure.canvas
        if self.background is None:
            canvas.draw()
            self.background = canvas.copy_from_bbox(self.figure.bbox)
        else:
            canvas.restore_region(self.background)
        for artist in self.moving:
            artist.axes.draw_artist(artist)
        return np.array(np.asarray(canvas.buffer_rgba())[..., :3])

    def show(self, fps: float) -> None:
        """Draws the window (human mode) and waits one frame at ``fps``."""
        import matplotlib.pyplot as plt

        self.figure.canvas.draw_idle()
        plt.pause(1.0 / fps)

    def close(self) -> None:
        """Closes the window (human mode)."""
        import matplotlib.pyplot as plt

        plt.close(self.figure)


def _make_figure(interactive: bool) -> Any:
    """A 640 x 480 figure: side view on top, top view and attitude below."""
    if interactive:
        import matplotlib.pyplot as plt

        plt.ion()
        fig = plt.figure(figsize=(8, 6), dpi=80)
    else:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        fig = Figure(figsize=(8, 6), dpi=80)
        FigureCanvasAgg(fig)
    grid = fig.add_gridspec(2, 3, height_ratios=(1, 1))
    fig.add_subplot(grid[0, :])
    fig.add_subplot(grid[1, :2])
    fig.add_subplot(grid[1, 2])
    return fig
