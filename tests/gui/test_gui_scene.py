"""The 3D scene on a hill: what ``workbench.gui.scene.Scene`` writes for the tyre-force lines,
the bodies and the camera's follow, checked on the server's scene handles (no browser).

The scene draws in the plant's world frame with the course start at the origin (the road
ribbon is the course's height less its first height, as ``workbench.plant.CourseRoad``).
A node's drawn position is the sum of its parents' positions (none of the bicycle's nodes
are rotated above the body frames).
"""

from __future__ import annotations

import socket

import numpy as np
import pytest

from workbench import load_model
from workbench.course.course import Course
from workbench.gui.simulation import TIME_TRIAL, Settings, Simulation

viser = pytest.importorskip("viser")


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@pytest.fixture(scope="module")
def climb():
    """4 s of the time trial up a straight 8 % climb starting 120 m up, and its snapshot."""
    course = Course.from_profile(np.array([0.0, 300.0]), np.array([120.0, 144.0]),
                                 name="climb")
    simulation = Simulation(load_model("road59"), course=course, dt=0.005,
                            settings=Settings(scenario=TIME_TRIAL, launch_speed=6.0,
                                              power=400.0))
    simulation.step(800)
    assert simulation.running
    return course, simulation, simulation.snapshot()


@pytest.fixture
def scene():
    from workbench.gui.scene import Scene

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    yield Scene(server)
    server.stop()


def drawn(scene, *handles) -> np.ndarray:
    """World position of the chain /world -> ... -> last handle (sum of positions)."""
    return np.asarray(scene.root.position, dtype=float) + sum(
        np.asarray(h.position, dtype=float) for h in handles)


def test_tyre_force_lines_start_at_the_contact_points_on_a_climb(climb, scene):
    course, simulation, snap = climb
    scene.set_course(course)
    scene.set_model(simulation.model, simulation.bodies)
    scene.update(snap)
    height = float(snap.position[2])
    assert height > 1.0  # well up the climb: the course road's height, not zero
    points = np.asarray(scene.forces.points, dtype=float)
    assert scene.forces.visible and points.shape == (2, 2, 3)
    starts = drawn(scene, scene.bicycle) + points[:, 0]
    root = np.asarray(scene.root.position, dtype=float)
    # the lines start at the plant's contact points, in the drawn frame
    assert starts == pytest.approx(snap.contact_points + root, abs=1e-4)
    # ... which lie on the drawn road: the course height there less the first height
    for start in starts - root:
        road = np.interp(start[0], course.x - course.x[0], course.z - course.z[0])
        assert start[2] == pytest.approx(road, abs=0.01)
    # ... a wheel radius below the drawn wheel centres
    p = simulation.model.benchmark
    for start, group, radius in zip(starts, ("rear_wheel", "front_wheel"), (p.rR, p.rF)):
        wheel = next(b.name for b in simulation.bodies if b.group == group)
        centre = drawn(scene, scene.bicycle, scene.body_frames[wheel])
        assert np.linalg.norm(centre - start) == pytest.approx(radius, abs=0.01)
        assert centre[2] - start[2] == pytest.approx(radius, abs=0.01)
    # every line runs upward from its wheel: the ground holds the bicycle up
    assert np.all(points[:, 1, 2] - points[:, 0, 2] > 0.5)


def test_the_bicycle_frame_rides_at_the_road_height_and_the_camera_follows_it(climb, scene):
    """The bicycle frame is at (x, y, road height), so its children (bodies, force lines) are
    written within a few metres of it, and following puts the bicycle at the camera's target
    on a hill too (a frame at z = 0 left the bicycle metres above the view on a climb)."""
    course, simulation, snap = climb
    scene.set_course(course)
    scene.set_model(simulation.model, simulation.bodies)
    scene.update(snap)
    assert np.asarray(scene.bicycle.position) == pytest.approx(snap.position, abs=1e-4)
    assert drawn(scene, scene.bicycle) == pytest.approx(np.zeros(3), abs=1e-4)
    for frame in scene.body_frames.values():
        assert np.linalg.norm(frame.position) < 2.5
    assert np.abs(np.asarray(scene.forces.points)).max() < 2.5
    # the ground grid stays level, just under the lowest point of the course
    assert scene.ground.position[2] == pytest.approx(-0.055, abs=1e-6)
    scene.follow = False
    scene.root.position = (0.0, 0.0, 0.0)
    scene.update(snap)
    assert drawn(scene, scene.bicycle) == pytest.approx(snap.position, abs=1e-4)


def test_a_geometry_change_resizes_the_ellipsoids_without_sending_the_mesh_again(scene):
    """The bodies are one batched mesh, an instance per body at its semi-axes
    (``principal_frame``); a new model with as many bodies (a geometry or mass change) keeps
    the mesh node and changes the instances' sizes only (the mesh, 6 KB, is sent once)."""
    from dataclasses import replace

    from workbench.gui.scene import principal_frame
    from workbench.gui.simulation import model_bodies

    model = load_model("benchmark")
    bodies = model_bodies(model)
    scene.set_model(model, bodies)
    mesh = scene.ellipsoids
    assert len(mesh.batched_positions) == len(bodies) == 4
    heavier = [replace(b, inertia=4.0 * np.asarray(b.inertia)) if b.name == "rear_frame"
               else b for b in bodies]
    scene.set_model(model, heavier)
    assert scene.ellipsoids is mesh
    expected = np.array([principal_frame(b)[0] for b in heavier])
    assert np.asarray(mesh.batched_scales) == pytest.approx(expected, rel=1e-6)
    rear = [b.name for b in heavier].index("rear_frame")
    assert np.asarray(mesh.batched_scales)[rear] == pytest.approx(
        2.0 * principal_frame(bodies[rear])[0], rel=1e-6)  # 4x the moments: 2x the axes
