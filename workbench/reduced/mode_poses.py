"""Body poses of the linearised bicycle at a given roll, steer, yaw and lateral position.

The viewer animates a mode shape (``workbench.reduced.modes.mode_trajectory``) by placing
every rigid body of the model where the benchmark's kinematics put it (Meijaard,
Papadopoulos, Ruina & Schwab 2007, Proc. R. Soc. A 463:1955, §3, in world axes,
``workbench.core.frames``):

- the rear frame (and everything fixed to it: rear wheel, crank, rider) is turned by
  R_rear = Rz(yaw) Rx(roll) about the rear contact point, the yaw-roll-pitch sequence with
  the pitch left at its reference value (pitch is of second order in roll and steer, so it
  is zero in the linear model), and shifted sideways by ``lateral``;
- the front frame and front wheel are in addition turned by ``steer`` about the steer axis,
  the line through the ground point (w + c, 0, 0) along (-sin lam, 0, cos lam) in the
  reference configuration (positive world steer turns the front wheel to the left):
  p = lateral + R_rear (a + R_axis(steer) (p_ref - a)).

The wheels' spin angle is not a coordinate of the linear model and is not drawn.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
from numpy.typing import NDArray

from ..core.frames import steer_axis_world
from ..model.benchmark import BenchmarkParameters
from ..model.bodies import RigidBody

STEERED_GROUPS = ("front_frame", "front_wheel")
"""Body groups that turn with the handlebar (``workbench.model.bodies.GROUPS``)."""


def rotation_about(axis: NDArray[np.float64], angle: float) -> NDArray[np.float64]:
    """Rodrigues' formula: R = I + sin(angle) K + (1 - cos(angle)) K^2 for the unit ``axis``
    (K its cross-product matrix), a right-handed turn by ``angle`` rad."""
    x, y, z = (float(v) for v in axis / np.linalg.norm(axis))
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)


def rear_rotation(roll: float, yaw: float) -> NDArray[np.float64]:
    """R_rear = Rz(yaw) Rx(roll) (world axes: roll positive leaning right, yaw positive
    turning left; the benchmark's yaw-roll sequence at zero pitch, Meijaard 2007 §3)."""
    cy, sy, cr, sr = math.cos(yaw), math.sin(yaw), math.cos(roll), math.sin(roll)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return rz @ rx


def linear_poses(bodies: Iterable[RigidBody], parameters: BenchmarkParameters, *,
                 roll: float, steer: float, yaw: float = 0.0, lateral: float = 0.0
                 ) -> dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """Each body's (centre of mass position, rotation from the reference configuration) at
    world ``roll``, ``steer``, ``yaw`` (rad) and ``lateral`` (m, to the left), by the
    kinematics of the module docstring; ``bodies`` in the reference configuration (world
    axes, rear contact at the origin)."""
    rear = rear_rotation(roll, yaw)
    pivot = np.array([parameters.w + parameters.c, 0.0, 0.0])
    turn = rotation_about(steer_axis_world(parameters.lam), steer)
    offset = np.array([0.0, lateral, 0.0])
    poses = {}
    for body in bodies:
        com = np.asarray(body.com, dtype=float)
        if body.group in STEERED_GROUPS:
            poses[body.name] = (offset + rear @ (pivot + turn @ (com - pivot)), rear @ turn)
        else:
            poses[body.name] = (offset + rear @ com, rear)
    return poses


def linear_points(points: NDArray[np.float64], steered: NDArray[np.bool_],
                  parameters: BenchmarkParameters, *, roll: float, steer: float,
                  yaw: float = 0.0, lateral: float = 0.0) -> NDArray[np.float64]:
    """Points (n, 3, world axes, reference configuration) carried by the rear frame, or by
    the front assembly where ``steered``, moved by the kinematics of the module docstring:
    p = lateral + R_rear p_ref (rear), lateral + R_rear (a + R_axis(steer) (p_ref - a))
    (front). What a drawing of a point-mass bicycle (the two-mass skate) is posed with."""
    rear = rear_rotation(roll, yaw)
    pivot = np.array([parameters.w + parameters.c, 0.0, 0.0])
    turn = rotation_about(steer_axis_world(parameters.lam), steer)
    ref = np.asarray(points, dtype=float)
    front = pivot + (ref - pivot) @ turn.T
    moved = np.where(np.asarray(steered, dtype=bool)[:, None], front, ref) @ rear.T
    return moved + np.array([0.0, lateral, 0.0])


def roll_steer_of(rear: NDArray[np.float64], front: NDArray[np.float64],
                  lam: float) -> tuple[float, float]:
    """World (roll, steer) read back from the rear and front rotations of ``linear_poses``
    (roll = asin R_rear[2, 1]; steer the angle of R_rear^T R_front about the steer axis),
    to check what a viewer drew."""
    roll = math.asin(max(-1.0, min(1.0, float(rear[2, 1]))))
    relative = rear.T @ front
    axis = steer_axis_world(lam)
    sine = 0.5 * float(axis @ np.array([relative[2, 1] - relative[1, 2],
                                        relative[0, 2] - relative[2, 0],
                                        relative[1, 0] - relative[0, 1]]))
    cosine = 0.5 * (float(np.trace(relative)) - 1.0)
    return roll, math.atan2(sine, cosine)
