"""A side view of the bicycle's geometry (wheelbase, trail, head angle, fork offset) that
follows the sliders: a small matplotlib drawing (Agg, off the event loop) shown as an image.

Every value comes from the model's geometry (``workbench.model.geometry.geometry_from_benchmark``:
wheelbase w, trail c, steer tilt lam, head angle 90 deg - lam, fork offset
d = rF sin(lam) - c cos(lam)); the drawing is in world axes (x forward, z up) with the rear
contact at the origin, as Meijaard et al. (2007) Fig. 1 draws it.
"""

from __future__ import annotations

import concurrent.futures
import math

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle
from numpy.typing import NDArray

from ..model.files import Model
from ..model.geometry import Geometry, geometry_from_benchmark

SIZE_INCHES = (4.2, 2.4)
DPI = 100

DRAWER = concurrent.futures.ThreadPoolExecutor(1, "side-view")
"""The one thread every session's side view is drawn on: matplotlib caches its fonts per
thread (``font_manager._get_font`` keys on the thread id), so drawing on each session's own
eigen-worker thread kept a new set of fonts for every tab ever opened (about 0.4 MB a tab)."""


def geometry_caption(geometry: Geometry) -> str:
    """The values as one markdown line."""
    return (f"Wheelbase **{geometry.wheelbase:.3f} m**, trail **{geometry.trail:.3f} m**, "
            f"head angle **{geometry.head_angle_deg:.1f} deg**, fork offset "
            f"**{geometry.fork_offset:.3f} m**")


def side_view(model: Model) -> NDArray[np.uint8]:
    """The side-view drawing of ``model`` as an RGB image (H, W, 3), drawn on ``DRAWER``."""
    return DRAWER.submit(draw_side_view, model).result()


def draw_side_view(model: Model) -> NDArray[np.uint8]:
    """The side-view drawing of ``model`` (on the calling thread)."""
    g = geometry_from_benchmark(model.benchmark)
    figure = Figure(figsize=SIZE_INCHES, dpi=DPI)
    canvas = FigureCanvasAgg(figure)
    ax = figure.add_axes((0.02, 0.02, 0.96, 0.96))
    ax.set_aspect("equal")
    ax.axis("off")
    w, c, lam, r_r, r_f = g.wheelbase, g.trail, g.steer_tilt, g.rear_wheel_radius, \
        g.front_wheel_radius
    ax.plot([-r_r - 0.1, w + r_f + 0.15], [0.0, 0.0], color="0.4", lw=1)
    for x, r in ((0.0, r_r), (w, r_f)):
        ax.add_patch(Circle((x, r), r, fill=False, color="0.25", lw=1.5))
        ax.plot([x], [r], "o", color="0.25", ms=3)
    axis = np.array([-math.sin(lam), math.cos(lam)])  # up the steer axis (x, z)
    ground = np.array([w + c, 0.0])
    top = ground + axis * (r_f * 2.6 / math.cos(lam))
    ax.plot([ground[0], top[0]], [ground[1], top[1]], color="tab:green", lw=1.5)
    # fork offset: from the steer axis, perpendicular, to the front axle
    axle = np.array([w, r_f])
    foot = ground + axis * float((axle - ground) @ axis)
    ax.plot([foot[0], axle[0]], [foot[1], axle[1]], color="tab:purple", lw=2)
    ax.annotate(f"offset {g.fork_offset * 1000:.0f} mm", axle, xytext=(6, 10),
                textcoords="offset points", color="tab:purple", fontsize=8)
    # trail along the ground: from the front contact to where the steer axis meets it
    ax.plot([w, w + c], [-0.03, -0.03], color="tab:red", lw=3)
    ax.annotate(f"trail {c * 1000:.0f} mm", (w + c / 2, -0.03), xytext=(0, -12),
                textcoords="offset points", ha="center", color="tab:red", fontsize=8)
    ax.annotate("", (0.0, -0.12), (w, -0.12),
                arrowprops={"arrowstyle": "<->", "color": "0.2", "lw": 1})
    ax.text(w / 2, -0.16, f"wheelbase {w:.3f} m", ha="center", va="top", fontsize=8)
    ax.text(top[0] + 0.03, top[1], f"head angle {g.head_angle_deg:.1f} deg", fontsize=8,
            color="tab:green", va="top")
    ax.set_xlim(-r_r - 0.12, w + r_f + 0.35)
    ax.set_ylim(-0.28, max(top[1], 2 * r_f) + 0.05)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()
