"""A stand-in plant for the workbench's unit tests: the linearised benchmark bicycle.

It has the ``workbench.plant.BicyclePlant`` interface the GUI uses (reset, step, loads,
body_poses, wheel_contacts, readouts) but integrates the linear equations of Meijaard 2007,
M q'' + v C1 q' + (g K0 + v^2 K2) q = f, at constant speed, so the GUI's tests run fast and
without DART. Its bodies are the four benchmark bodies, rolled and steered rigidly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from workbench.core.frames import steer_axis_world
from workbench.model.bodies import benchmark_bodies
from workbench.reduced.whipple import linear_matrices

FALL_ROLL = math.radians(60.0)


def rotation_about(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' rotation matrix about a unit axis."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


@dataclass
class Contact:
    wheel: str
    point: np.ndarray
    lateral: np.ndarray
    camber: float


class LinearStandInPlant:
    def __init__(self, model, *, contact="rolling", dt=0.001, **_):
        self.model = model
        self.dt = dt
        self.contact = contact
        self.p = model.benchmark
        self.m = linear_matrices(self.p)
        self.bodies = benchmark_bodies(self.p)
        self.loads = []
        self.forces = np.zeros(2)
        self.reset(speed=5.0)

    def reset(self, *, speed, roll=0.0, steer=0.0, roll_rate=0.0, steer_rate=0.0,
              position=(0.0, 0.0), heading=0.0):
        self.time = 0.0
        self.speed = float(speed)
        self.q = np.array([roll, -steer], dtype=float)  # benchmark roll, steer
        self.qd = np.array([roll_rate, -steer_rate], dtype=float)
        self.xy = np.array(position, dtype=float)
        self.yaw = float(heading)
        self.status, self.status_reason = "running", ""

    def add_load(self, load):
        self.loads.append(load)

    def remove_load(self, load):
        self.loads.remove(load)

    def remove_loads(self):
        self.loads.clear()

    def apply_body_force(self, body_name, force_world, point_world):
        height = float(point_world[2])
        self.forces[0] += -height * float(force_world[1])

    def step(self, n=1):
        m, v = self.m, self.speed
        for _ in range(n):
            if self.status != "running":
                return
            self.forces[:] = 0.0
            for load in self.loads:
                load.apply(self)
            qdd = np.linalg.solve(m.M, self.forces - v * m.C1 @ self.qd
                                  - (m.g * m.K0 + v * v * m.K2) @ self.q)
            self.qd = self.qd + self.dt * qdd
            self.q = self.q + self.dt * self.qd
            yaw_rate = -(v * self.q[1] + self.p.c * self.qd[1]) * math.cos(self.p.lam) / self.p.w
            self.yaw += self.dt * yaw_rate
            self.xy = self.xy + self.dt * v * np.array([math.cos(self.yaw), math.sin(self.yaw)])
            self.time += self.dt
            if abs(self.q[0]) > FALL_ROLL:
                self.status, self.status_reason = "fallen", "roll beyond 60 deg"

    @property
    def roll(self):
        return float(self.q[0])

    @property
    def steer(self):
        return float(-self.q[1])

    @property
    def roll_rate(self):
        return float(self.qd[0])

    @property
    def steer_rate(self):
        return float(-self.qd[1])

    @property
    def position(self):
        return np.array([self.xy[0], self.xy[1], 0.0])

    def _placement(self):
        yaw = rotation_about(np.array([0.0, 0.0, 1.0]), self.yaw)
        roll = rotation_about(np.array([1.0, 0.0, 0.0]), self.roll)
        return yaw @ roll, self.position

    def body_poses(self):
        rotation, origin = self._placement()
        axis = steer_axis_world(self.p.lam)
        pivot = np.array([self.p.w + self.p.c, 0.0, 0.0])
        steer = rotation_about(axis, self.steer)
        poses = {}
        for body in self.bodies:
            local, com = np.eye(3), body.com
            if body.group in ("front_frame", "front_wheel"):
                local, com = steer, pivot + steer @ (body.com - pivot)
            poses[body.name] = (origin + rotation @ com, rotation @ local)
        return poses

    def centre_of_mass(self):
        poses = self.body_poses()
        total = sum(b.mass for b in self.bodies)
        return sum(b.mass * poses[b.name][0] for b in self.bodies) / total

    def wheel_contacts(self):
        rotation, origin = self._placement()
        left = rotation @ np.array([0.0, 1.0, 0.0])
        return [Contact("rear", origin.copy(), left, self.roll),
                Contact("front", origin + rotation @ np.array([self.p.w, 0.0, 0.0]), left,
                        self.roll)]

    def contact_forces(self):
        return {"rear": np.zeros(3), "front": np.zeros(3)}
