"""Rotations of the rear frame: the benchmark's yaw-roll-pitch angles, their rates and the
rotation-vector rate of DART's free and ball joints (world axes, ``workbench.core.frames``)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .contact import cross


def rotation_yaw_roll_pitch(yaw: float, roll: float, pitch: float) -> NDArray[np.float64]:
    """R = Rz(yaw) Rx(roll) Ry(pitch): the benchmark's yaw-roll-pitch sequence (Meijaard 2007
    §3), in world axes (roll positive leaning right, yaw positive turning left)."""
    cy, sy = math.cos(yaw), math.sin(yaw)
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    return rz @ rx @ ry


def yaw_roll_pitch(rotation: NDArray[np.float64]) -> tuple[float, float, float]:
    """Inverse of ``rotation_yaw_roll_pitch``: roll = asin R32, pitch = atan2(-R31, R33),
    yaw = atan2(-R12, R22)."""
    roll = math.asin(max(-1.0, min(1.0, float(rotation[2, 1]))))
    pitch = math.atan2(-float(rotation[2, 0]), float(rotation[2, 2]))
    yaw = math.atan2(-float(rotation[0, 1]), float(rotation[1, 1]))
    return yaw, roll, pitch


def euler_rate_matrix(yaw: float, roll: float) -> NDArray[np.float64]:
    """E with omega = E (yaw', roll', pitch'): columns e_z, Rz e_x, Rz Rx e_y (world axes)."""
    cy, sy = math.cos(yaw), math.sin(yaw)
    cr, sr = math.cos(roll), math.sin(roll)
    return np.array([[0.0, cy, -sy * cr], [0.0, sy, cy * cr], [1.0, 0.0, sr]])


def euler_rate_matrix_rate(yaw: float, roll: float, yaw_rate: float, roll_rate: float
                           ) -> NDArray[np.float64]:
    """E' = dE/dt of ``euler_rate_matrix`` (for omega' = E e'' + E' e', e the yaw-roll-pitch
    angles): the derivative of each entry along (yaw', roll')."""
    cy, sy = math.cos(yaw), math.sin(yaw)
    cr, sr = math.cos(roll), math.sin(roll)
    return np.array([
        [0.0, -sy * yaw_rate, -cy * cr * yaw_rate + sy * sr * roll_rate],
        [0.0, cy * yaw_rate, -sy * cr * yaw_rate - cy * sr * roll_rate],
        [0.0, 0.0, cr * roll_rate]])


def rotation_vector_rate(r: NDArray[np.float64], omega: NDArray[np.float64]
                         ) -> NDArray[np.float64]:
    """r' for R = exp([r]) turning at world angular velocity omega: r' = J_l(r)^-1 omega,
    J_l^-1 = E - [r]/2 + (1/t^2 - (1 + cos t) / (2 t sin t)) [r]^2, t = |r| (the inverse left
    Jacobian of SO(3), e.g. Chirikjian 2011, Stochastic Models, Information Theory, and Lie
    Groups, vol. 2, ch. 10)."""
    t = math.sqrt(float(r @ r))
    half = 0.5 * cross(r, omega)
    if t < 1e-6:
        return omega - half + cross(r, cross(r, omega)) / 12.0
    coefficient = 1.0 / t**2 - (1.0 + math.cos(t)) / (2.0 * t * math.sin(t))
    return omega - half + coefficient * cross(r, cross(r, omega))


def rotation_vector_sin_roll(x: float, y: float, z: float) -> float:
    """sin(roll) = R[2, 1] of R = exp([r]x), r = (x, y, z) a rotation vector (the plant's free
    joint), by Rodrigues' formula: R[2, 1] = k_x sin t + k_y k_z (1 - cos t), k = r / t,
    t = |r| (the roll of ``yaw_roll_pitch`` is asin R[2, 1])."""
    angle_sq = x * x + y * y + z * z
    if angle_sq < 1e-8:
        # Series to O(t^4), exact to rounding below t = 1e-4.
        return x * (1.0 - angle_sq / 6.0) + y * z * (0.5 - angle_sq / 24.0)
    angle = math.sqrt(angle_sq)
    return x * math.sin(angle) / angle + y * z * (1.0 - math.cos(angle)) / angle_sq
