"""The 3D scene: every rigid body as its inertia ellipsoid, wheel rings, the steer axis, the
ensemble centre of mass, tyre force arrows and the ground, written from snapshots.

Each body is drawn as the uniform solid ellipsoid with its mass and principal moments (paper
Fig. 1), at its centre of mass, aligned with its principal axes: one instance of the batched
mesh ``/world/bicycle/ellipsoids`` (viser draws the instances of one mesh in one call, and a
frame moves them all with two writes, their positions and orientations). Writing 30 bodies
as 30 nodes took 64 writes a frame, each compared with the old value by viser: about 13 ms
of the event loop a frame for road59, the most of a session's drawing. A body that carries a
drawing of its own (a wheel's ring, the steer axis) also has a scene frame
``/world/bicycle/NAME``, moved with it. ``drawn_rotation(name)`` reads back any body's drawn
rotation. Following the bicycle moves ``/world`` (the whole scene) under the camera instead
of moving the camera, so the user's orbit, zoom and pan are never overridden.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import trimesh
import viser
from numpy.typing import NDArray

from ..core.kernel_cache import njit
from ..model.bodies import RigidBody
from ..model.files import Model
from ..model.inertia import uniform_ellipsoid_semi_axes
from .polyline import VERTICAL_TOLERANCE, simplified_indices

GROUP_COLOURS: dict[str, tuple[int, int, int]] = {
    "rear_frame": (200, 60, 50),
    "front_frame": (50, 110, 200),
    "rear_wheel": (60, 60, 60),
    "front_wheel": (60, 60, 60),
    "crank": (150, 150, 150),
    "rider": (230, 160, 60),
}
"""Colour of each body group (``workbench.model.bodies.GROUPS``)."""

MIN_SEMI_AXIS = 0.004
"""Smallest drawn semi-axis (m), so a flat wheel ellipsoid stays visible edge-on."""

FORCE_SCALE = 1.0 / 400.0
"""Metres of arrow per newton of tyre force."""

MAX_FORCE_ARROW = 0.6
"""Longest drawn force arrow (m, 240 N at ``FORCE_SCALE``): a larger force (a fall, a blow-up)
is drawn at this length in its own direction instead of a line across the scene."""


def force_arrows(forces: NDArray[np.float64]) -> NDArray[np.float64]:
    """Arrow vectors (m) of ``forces`` (N, shape (k, 3)): ``FORCE_SCALE`` metres per newton,
    each capped at ``MAX_FORCE_ARROW`` metres; non-finite forces drawn as zero."""
    arrows = np.nan_to_num(np.asarray(forces, dtype=float), nan=0.0, posinf=0.0,
                           neginf=0.0) * FORCE_SCALE
    length = np.linalg.norm(arrows, axis=-1, keepdims=True)
    return arrows * np.minimum(1.0, MAX_FORCE_ARROW / np.maximum(length, 1e-300))

GRID_CELL = 1.0

ROAD_HALF_WIDTH = 1.5
"""Half the width (m) of the drawn course ribbon."""

COURSE_BELOW = VERTICAL_TOLERANCE
"""Depth (m) the course ribbon is drawn below the road: its simplified centre line is within
``VERTICAL_TOLERANCE`` of every course point, so the ribbon is 0-10 mm under the tyres."""


def ribbon_mesh(centre: NDArray[np.float64], heading: NDArray[np.float64],
                rgba: NDArray[np.uint8]) -> trimesh.Trimesh:
    """A ribbon ``ROAD_HALF_WIDTH`` either side of the centre line ``centre`` (N x 3, world
    axes) across the local ``heading`` (rad), each cross-section coloured ``rgba`` (N x 4)."""
    normal = np.stack([-np.sin(heading), np.cos(heading), np.zeros_like(heading)], axis=1)
    vertices = np.empty((2 * len(centre), 3))
    vertices[0::2] = centre + ROAD_HALF_WIDTH * normal
    vertices[1::2] = centre - ROAD_HALF_WIDTH * normal
    k = 2 * np.arange(len(centre) - 1)
    faces = np.concatenate([np.stack([k, k + 1, k + 2], axis=1),
                            np.stack([k + 1, k + 3, k + 2], axis=1)])
    return trimesh.Trimesh(vertices=vertices, faces=faces, process=False,
                           vertex_colors=np.repeat(rgba, 2, axis=0))


def principal_frame(body: RigidBody) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Semi-axes (3,) and rotation (3, 3) whose columns are the principal axes of ``body``.

    The ellipsoid is the uniform solid one with the same mass and principal moments:
    I1 = m (b^2 + c^2) / 5 and cyclically (``workbench.model.inertia.uniform_ellipsoid_semi_axes``).
    """
    moments, axes = np.linalg.eigh(np.asarray(body.inertia, dtype=float))
    if np.linalg.det(axes) < 0:
        axes[:, 2] = -axes[:, 2]
    semi_axes = uniform_ellipsoid_semi_axes(body.mass, moments)
    return np.maximum(semi_axes, MIN_SEMI_AXIS), axes


@njit(cache=True)
def _shepperd_into(m: NDArray[np.float64], out: NDArray[np.float64]) -> None:
    """Quaternions (w, x, y, z) of the rotation matrices ``m`` (n, 3, 3) into ``out`` (n, 4)."""
    for k in range(m.shape[0]):
        r = m[k]
        trace = r[0, 0] + r[1, 1] + r[2, 2]
        choice, largest = 0, trace
        for i in range(3):
            if r[i, i] > largest:
                choice, largest = i + 1, r[i, i]
        if choice == 0:
            s = 2.0 * math.sqrt(max(1.0 + trace, 1e-300))
            out[k, 0] = 0.25 * s
            out[k, 1] = (r[2, 1] - r[1, 2]) / s
            out[k, 2] = (r[0, 2] - r[2, 0]) / s
            out[k, 3] = (r[1, 0] - r[0, 1]) / s
        else:
            i = choice - 1
            j, l = (i + 1) % 3, (i + 2) % 3
            s = 2.0 * math.sqrt(max(1.0 + r[i, i] - r[j, j] - r[l, l], 1e-300))
            out[k, 0] = (r[l, j] - r[j, l]) / s
            out[k, 1 + i] = 0.25 * s
            out[k, 1 + j] = (r[j, i] + r[i, j]) / s
            out[k, 1 + l] = (r[l, i] + r[i, l]) / s
        norm = math.sqrt(out[k, 0] ** 2 + out[k, 1] ** 2 + out[k, 2] ** 2 + out[k, 3] ** 2)
        for c in range(4):
            out[k, c] /= norm


def quaternions_wxyz(rotations: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unit quaternions (w, x, y, z) of rotation matrices, shape (..., 3, 3) -> (..., 4).

    Shepperd's method (J. Guidance and Control 1(3), 1978): of 4 w^2 = 1 + trace and
    4 q_i^2 = 1 + 2 R_ii - trace take the largest, so no division is by a small number; the
    other three components follow from the off-diagonal sums and differences. Compiled: a
    frame of road59 is 30 matrices, 0.6 ms of the event loop as a Python loop.
    """
    r = np.asarray(rotations, dtype=float)
    m = np.ascontiguousarray(r.reshape(-1, 3, 3))
    out = np.empty((m.shape[0], 4))
    _shepperd_into(m, out)
    return out.reshape(r.shape[:-2] + (4,))


def quaternion_products(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Hamilton products a b of unit quaternions (w, x, y, z), shape (n, 4): the rotation b,
    then a (as rotation matrices, R(a b) = R(a) R(b))."""
    aw, ax, ay, az = a.T
    bw, bx, by, bz = b.T
    return np.stack([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw], axis=1)


ELLIPSOID = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
"""The unit sphere every body's ellipsoid instance scales to its semi-axes (320 faces, sent
once: a 6 KB message; 1280 faces took 25 KB)."""


def ring_points(radius: float, n: int = 48) -> NDArray[np.float64]:
    """Line segments (n, 2, 3) of a circle of ``radius`` in the x-z plane (a wheel's plane)."""
    angles = np.linspace(0.0, 2 * math.pi, n + 1)
    circle = np.stack([radius * np.cos(angles), np.zeros_like(angles),
                       radius * np.sin(angles)], axis=1)
    return np.stack([circle[:-1], circle[1:]], axis=1)


class Scene:
    """The scene nodes of one model; ``update(snapshot)`` moves them (call under atomic).

    ``target`` is a ``viser.ViserServer`` (every tab sees the scene: presenter mode) or one
    tab's ``viser.ClientHandle`` (a session's own scene)."""

    def __init__(self, target: viser.ViserServer | viser.ClientHandle) -> None:
        self.api = target.scene
        self.follow = True
        self.root = self.api.add_frame("/world", show_axes=False)
        self.ground = self.api.add_grid("/world/ground", width=60.0, height=60.0,
                                            cell_size=GRID_CELL, section_size=5.0,
                                            plane="xy")
        self.bicycle = self.api.add_frame("/world/bicycle", show_axes=False)
        self.com = self.api.add_icosphere("/world/bicycle/centre_of_mass", radius=0.04,
                                              color=(20, 20, 20))
        self.forces = self.api.add_line_segments(
            "/world/bicycle/tyre_forces", points=np.zeros((2, 2, 3)), colors=(220, 0, 180),
            thickness=0.02, visible=False)
        self.body_frames: dict[str, Any] = {}
        """Frames of the bodies that carry a drawing of their own (wheel rings, steer axis),
        and of the first rear-frame body (with the steer axis's, the page's roll and steer)."""
        self.bodies: list[RigidBody] = []
        self.ellipsoids: Any = None
        """The batched mesh: one ellipsoid instance per body of ``bodies``, in their order."""
        self._principal = np.zeros((0, 4))
        """Each body's principal axes as a quaternion (the instance's rotation in the body)."""
        self._drawn_wxyz = np.zeros((0, 4))
        """Each body's drawn rotation (w, x, y, z), in the order of ``bodies``."""
        self._drawn_position = np.zeros((0, 3))
        """Each body's drawn position (m, relative to ``/world/bicycle``)."""
        self.ground_height = 0.0
        """Height (m) of the ground grid: 0, or just below the lowest point of a course."""
        self.course: Any = None
        """The course drawn at ``/world/course`` (None: none yet)."""
        self.course_node: Any = None
        self.course_ground = 0.0
        """The ground grid's height under the drawn course."""
        self.held = False
        """True while ``show_poses`` holds the bodies (a mode animation): ``update`` waits."""

    def show_course(self, course: Any | None) -> None:
        """Show ``course`` as a road ribbon (``set_course``: drawn once per course, sent only
        when first shown), or hide the ribbon (None: a scenario that does not ride it), the
        ground grid back at zero."""
        if course is not None and course is not self.course:
            self.set_course(course)
        if self.course_node is not None:
            visible = course is not None
            if self.course_node.visible != visible:
                self.course_node.visible = visible
            self.ground_height = self.course_ground if visible else 0.0

    def set_course(self, course: Any) -> None:
        """The course as a 3 m wide road ribbon coloured by gradient (blue downhill, grey
        level, red uphill, full colour at 8 %), in the plant's world frame: the course start
        at the origin (``workbench.plant.CourseRoad``). Only the course points the drawing
        needs are sent (``polyline.simplified_indices``: every dropped point within 5 cm
        across and 5 mm in height of the drawn centre line; the default course's message
        46 -> 25 KB, a 10 km straight's 112 KB -> 2 points)."""
        full = np.stack([np.asarray(course.x, dtype=float) - course.x[0],
                         np.asarray(course.y, dtype=float) - course.y[0],
                         np.asarray(course.z, dtype=float) - course.z[0] - COURSE_BELOW],
                        axis=1)
        self.course_ground = self.ground_height = float(np.min(full[:, 2])) - 0.05
        kept = simplified_indices(full)
        gradient = np.clip(np.asarray(course.gradient, dtype=float)[kept] / 0.08, -1.0,
                           1.0)[:, None]
        grey = np.array([150.0, 150.0, 150.0])
        colours = np.where(gradient > 0, grey + gradient * (np.array([220.0, 30.0, 30.0]) - grey),
                           grey - gradient * (np.array([30.0, 80.0, 220.0]) - grey))
        rgba = np.concatenate([colours, np.full((len(kept), 1), 255.0)], axis=1).astype(np.uint8)
        mesh = ribbon_mesh(full[kept], np.asarray(course.heading, dtype=float)[kept], rgba)
        if self.course_node is not None:
            self.course_node.remove()
        self.course_node = self.api.add_mesh_trimesh("/world/course", mesh)
        self.course = course

    def set_model(self, model: Model, bodies: list[RigidBody]) -> None:
        """(Re)draw ``bodies`` of ``model`` (after a geometry change): one ellipsoid instance
        each (aligned with the principal axes, scaled to the semi-axes, coloured by group; the
        mesh is sent again only when the number of bodies changes),
        and frames ``/world/bicycle/NAME`` for the wheels (their ``ring``) and the first
        front-frame body (the ``steer_axis``)."""
        for frame in self.body_frames.values():
            frame.remove()
        same_count = self.ellipsoids is not None and len(bodies) == len(self.bodies)
        if self.ellipsoids is not None and not same_count:
            self.ellipsoids.remove()
            self.ellipsoids = None
        self.body_frames = {}
        self.bodies = list(bodies)
        p = model.benchmark
        principal = [principal_frame(body) for body in self.bodies]
        self._principal = quaternions_wxyz(np.array([axes for _, axes in principal])
                                           ).reshape(-1, 4)
        self._drawn_wxyz = np.tile([1.0, 0.0, 0.0, 0.0], (len(self.bodies), 1))
        self._drawn_position = np.array([body.com for body in self.bodies],
                                        dtype=float).reshape(-1, 3)
        scales = np.array([semi for semi, _ in principal], dtype=float)
        colours = np.array([GROUP_COLOURS.get(body.group, (128, 128, 128))
                            for body in self.bodies], dtype=np.uint8)
        if self.ellipsoids is None:
            self.ellipsoids = self.api.add_batched_meshes_simple(
                "/world/bicycle/ellipsoids", ELLIPSOID.vertices, ELLIPSOID.faces,
                batched_wxyzs=self._principal, batched_positions=self._drawn_position.copy(),
                batched_scales=scales, batched_colors=colours, opacity=0.85,
                cast_shadow=False, receive_shadow=False, lod="off")
        else:  # a geometry change: the same bodies, new sizes (no mesh sent again)
            self.ellipsoids.batched_scales = scales
            self.ellipsoids.batched_colors = colours
            self.ellipsoids.batched_positions = self._drawn_position.copy()
            self.ellipsoids.batched_wxyzs = self._principal.copy()
        steer_axis_drawn = rear_frame_drawn = False
        for body in self.bodies:
            wheel = body.group in ("rear_wheel", "front_wheel")
            steer_axis = body.group == "front_frame" and not steer_axis_drawn
            rear_frame = body.group == "rear_frame" and not rear_frame_drawn
            rear_frame_drawn = rear_frame_drawn or rear_frame
            if not (wheel or steer_axis or rear_frame):
                continue
            frame = self.api.add_frame(f"/world/bicycle/{body.name}", show_axes=False,
                                       position=tuple(body.com))
            if wheel:
                radius = p.rR if body.group == "rear_wheel" else p.rF
                self.api.add_line_segments(
                    f"/world/bicycle/{body.name}/ring", points=ring_points(radius),
                    colors=(30, 30, 30), thickness=0.012)
            elif steer_axis:
                axis = np.array([-math.sin(p.lam), 0.0, math.cos(p.lam)])
                bottom = np.array([p.w + p.c, 0.0, 0.0]) - 0.1 * axis
                top = bottom + 1.25 / math.cos(p.lam) * axis
                self.api.add_line_segments(
                    f"/world/bicycle/{body.name}/steer_axis",
                    points=np.array([[bottom - body.com, top - body.com]]),
                    colors=(0, 150, 0), thickness=0.008)
                steer_axis_drawn = True
            self.body_frames[body.name] = frame

    def drawn_rotation(self, name: str) -> NDArray[np.float64]:
        """The rotation matrix (3, 3) body ``name`` is drawn in (its frame's, as last
        written by ``update`` or ``show_poses``)."""
        k = next(k for k, body in enumerate(self.bodies) if body.name == name)
        w, x, y, z = self._drawn_wxyz[k]
        return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                         [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                         [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])

    def show_bodies(self, visible: bool) -> None:
        """Show or hide the bodies (ellipsoids, rings, steer axis) and the centre of mass."""
        if self.ellipsoids is not None:
            self.ellipsoids.visible = visible
        for frame in self.body_frames.values():
            frame.visible = visible
        self.com.visible = visible

    def _draw_bodies(self, names: Any, positions: NDArray[np.float64],
                     wxyzs: NDArray[np.float64]) -> None:
        """Put bodies ``names`` at ``positions`` (relative to ``/world/bicycle``) with
        rotations ``wxyzs``; the others stay where they are drawn."""
        index = {body.name: k for k, body in enumerate(self.bodies)}
        for name, position, wxyz in zip(names, positions, wxyzs):
            k = index.get(name)
            if k is not None:
                self._drawn_position[k] = position
                self._drawn_wxyz[k] = wxyz
            frame = self.body_frames.get(name)
            if frame is not None:
                frame.position = position
                frame.wxyz = wxyz
        self.ellipsoids.batched_positions = self._drawn_position.copy()
        self.ellipsoids.batched_wxyzs = quaternion_products(self._drawn_wxyz, self._principal)

    def show_poses(self, poses: dict[str, tuple[Any, Any]]) -> None:
        """Hold the bodies at ``poses`` (name -> (position relative to ``/world/bicycle``,
        rotation), e.g. ``workbench.reduced.mode_poses.linear_poses``) until ``release``."""
        self.held = True
        self.forces.visible = False
        if poses and self.ellipsoids is not None:
            names = list(poses)
            self._draw_bodies(names, np.array([poses[n][0] for n in names], dtype=float),
                              quaternions_wxyz(np.array([poses[n][1] for n in names],
                                                        dtype=float)).reshape(-1, 4))

    def release(self) -> None:
        """Let ``update`` draw the simulation's snapshots again."""
        self.held = False

    def update(self, snapshot: Any) -> None:
        """Move every node to ``snapshot`` (a ``workbench.gui.simulation.Snapshot``).

        The bicycle's nodes hang under ``/world/bicycle``, which is placed at the bicycle's
        position (x, y and the road height z under the rear contact, as the plant gives it),
        so every child, the tyre-force lines included, is written within a few metres of its
        parent (the client culls by bounds), and the drawn points are the plant's world points
        less that one origin. Following moves ``/world`` by minus the same point, so the
        camera's target rides up and down the course's hills with the bicycle. Nothing
        while ``held`` (a mode animation shows its own poses)."""
        if self.held:
            return
        position = np.asarray(snapshot.position, dtype=float)
        origin = np.array([position[0], position[1],
                           position[2] if position.size > 2 else 0.0])
        self.bicycle.position = origin
        if self.ellipsoids is not None:
            self._draw_bodies(snapshot.body_names,
                              np.asarray(snapshot.body_positions, dtype=float) - origin,
                              quaternions_wxyz(snapshot.body_rotations).reshape(-1, 4))
        self.com.position = snapshot.centre_of_mass - origin
        forces = snapshot.contact_forces
        if forces.size and np.any(np.abs(forces) > 1e-9):
            starts = snapshot.contact_points - origin
            self.forces.points = np.stack([starts, starts + force_arrows(forces)], axis=1)
            self.forces.visible = True
        elif self.forces.visible:
            self.forces.visible = False
        x, y, z = (float(v) for v in origin)
        if self.follow:
            self.root.position = (-x, -y, -z)
        self.ground.position = (round(x / 5.0) * 5.0, round(y / 5.0) * 5.0,
                                self.ground_height)
