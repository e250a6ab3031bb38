"""The road rig's step in one compiled call (numba): the plant's reads, the turn follower,
drag, the power input, the tyres, the energy meter and the generalised forces, for
``rig_step.FusedRigStep``.

Each part is the per-load path's arithmetic, operation for operation and in the loads'
order (``BicyclePlant.LOAD_PHASES``: drag, power input, follower, then the tyres, then the
meter), so the forces are those loads' to the bit:

- the reads: ``plant.chain_poses.state_reads`` (poses, Jacobians, twists, mass centre and
  the wheels' flat-road contact rows);
- the track projection of the rear contact point: ``Track.project``'s window search
  (``control.track_search.nearest_segment`` over the 60 segments about the last answer,
  the whole track when the nearest lies on the window's edge) and ``track.interp_floats``
  for the heading and curvature;
- the speed v . h of the rear hub along the heading (``PlantReadouts.speed``), the
  follower's bilinear schedule weights (``TurnFollower.blend_at``) within the bracket the
  caller holds (a new bracket, or weights that underflow, return ``NEED_BLEND`` before any
  state moves: the caller asks the follower and calls again with the weights given);
- drag F = -1/2 rho CdA |V_a| V_a at the centre of pressure (``AerodynamicLoad``, paper
  §5.3), crank torque P / max(omega, omega_min) (``PowerInput``, paper §4.4), the
  follower's torque (``turn_blend.follower_torque``) or, without the follower, the
  upright balance's or the step steer's (``balance_kernel``: no track, no schedule), the
  corner braking (``braking_kernel``), the tyres (``loads.tyre_kernel.
  tyre_pair``, paper §6) and the wrenches' generalised forces J_w^T M + J_v^T F summed per
  body node in the order the loads pushed (``plant.body_forces``);
- with ``CHECK``, first the plant's status check of the state (``BicyclePlant.
  _check_status``: NaN rates, |sin roll| past the fall, a tyre sunk past
  ``TYRE_PENETRATION_LIMIT``), returning ``BAD_STATE`` without stepping.

All data come in four flat buffers (``RigData``): constants (float, int), the work buffer
(reads, states, readouts) and their ``layout`` (offset and shape of each slot): numba's
dispatch costs about 0.35 us an argument, so the step takes 13 instead of about 60.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..components.gear_kernel import COUNT, INDEX, RATIOS, shift_for
from ..core.kernel_cache import njit
from ..loads.tyre_kernel import (
    COUPLE_POWER,
    ROLLING_POWER,
    SLIP_POWER,
    TOUCHING,
    VERTICAL_POWER,
    tyre_pair,
)
from ..plant.chain_poses import state_reads
from ..plant.course_kernel import course_contact, course_height, course_slope
from .balance_kernel import SERVO, steering_torque
from .braking_kernel import corner_braking
from .track_search import interp_nodes, project_window
from .turn_blend import follower_torque

(F_AXES, F_OFFSETS, F_CHILD_INVERSES, F_CHILDREN, F_MASSES, F_CENTRES, F_RADII,
 F_TYRE_PARAMETERS, F_SLIP_MASSES, F_STATIC_LOADS, F_PREVIEW, F_TRACK_X, F_TRACK_Y,
 F_SEGMENT_X, F_SEGMENT_Y, F_LENGTH2, F_TRACK_DISTANCE, F_TRACK_HEADING, F_TRACK_CURVATURE,
 F_SPEED_NODES, F_ACCELERATION_NODES, F_ROAD, F_CONSTANTS, F_BALANCE_SPEEDS,
 F_BALANCE_GAINS, F_STEERING,
 I_PARENTS, I_KINDS, I_FIRST_DOFS, I_OWNERS, I_NODE_DOFS, I_COUNTS, I_WHEELS,
 I_POSITION_INDEX, I_RATE_INDEX, I_LAGGED, I_INDICES,
 W_POSES, W_JACOBIANS, W_TWISTS, W_CENTRE, W_CONTACTS, W_LAGS, W_SPIN, W_FORCES,
 W_WRENCHES, W_OUTPUTS, W_REDUCED, W_FOLLOWER_LAGS, W_SCALARS) = range(50)
"""Slots of the layout: F_ in the float constants, I_ in the int constants, W_ in the
work buffer. F_BALANCE_SPEEDS, F_BALANCE_GAINS (4, speeds) and F_STEERING
(``balance_kernel``'s constants) are the balance's and the step steer's."""
WORK_SLOTS = range(W_POSES, W_SCALARS + 1)

(DT, ELEVATION, RHO, CDA, COP_HEIGHT, MIN_RATE, INTEGRAL_LIMIT, GRAVITY, SIN_FALL_ROLL,
 PENETRATION_LIMIT, TWO, LATERAL_LIMIT, DECELERATION, MAX_DECELERATION, BRAKE_GAIN,
 LEAD_TIME, TOTAL_MASS, FRONT_SHARE) = range(18)
"""Entries of the F_CONSTANTS slot. TWO is 2.0 as data: Python's ``v**2`` is the C
library's pow(v, 2.0), which differs from v * v in the last bit for about one speed in a
thousand; numba makes v * v of a constant exponent, the library's pow of a variable one.
ELEVATION is NaN on a course (``plant.course_kernel``); LATERAL_LIMIT to FRONT_SHARE are
the corner braking's (``CornerBraking``)."""
STEER, REAR_HUB, FRONT_HUB, CRANK, DRAG_NODE, REAR_FRAME, BRAKING, STEERING = range(8)
"""Entries of the I_INDICES slot (CRANK -1 without a crank body, BRAKING 1 with corner
braking, STEERING ``FOLLOWER`` or ``balance_kernel.BALANCE`` or ``STEP_STEER``)."""
FOLLOWER = 0
"""The turn follower's steering mode."""
(S_INTEGRAL, S_AERO_DISTANCE, S_AERO_PREVIOUS, S_AERO_HAS_PREVIOUS, S_POWER_DISTANCE,
 S_POWER_PREVIOUS, S_POWER_HAS_PREVIOUS, S_WORK, S_LAST_POWER, S_AERO_FORCE, S_AERO_POWER,
 S_APPARENT_SPEED, S_TYRE_POWER, S_ROLLING_POWER, S_SLIP_POWER, S_VERTICAL_POWER, S_ENERGY,
 S_POINT, S_TORQUE, S_ROLL_REFERENCE, S_SPEED, S_SEGMENT, S_POWER_NOW, S_WIND,
 S_ROAD_SEGMENT, S_COASTING, S_SPEED_LIMIT, S_BRAKING_FORCE, S_TIME, S_PHASE,
 S_SERVO_TORQUE, SCALARS) = (
    0, 1, 2, 5, 6, 7, 9, 10, 11, 12, 15, 16, 17, 18, 19, 20, 21, 28, 32, 33, 34, 35, 36, 37,
    40, 41, 42, 43, 44, 45, 46, 47)
"""Entries of the W_SCALARS slot: S_AERO_PREVIOUS (x, y, z), S_POWER_PREVIOUS (x, y),
S_AERO_FORCE (3), S_ENERGY (7: ``EnergyAccount``'s work_in, control_work, aero_work,
tyre_work, rolling_work, slip_work, vertical_work), S_POINT (4: the track point's distance,
lateral offset, heading, curvature), S_WIND (3), S_ROAD_SEGMENT (the course road's search
start), S_COASTING (1.0 while braking: no drive), S_TORQUE the steering's (the
balance's with a step steer), S_ROLL_REFERENCE the balance's (an input without the
follower), S_TIME the plant's at the step's start, S_PHASE the step steer's phase,
S_SERVO_TORQUE its servo's torque; SCALARS entries in all."""
CHECK, GIVEN, CHECK_ONLY, GEARS = 1, 2, 4, 8
"""Flags of ``rig_step``: check the state first; use the weights of ``blend`` row 2
instead of the held bracket's; only check (no step); feed the gears first
(``gear_kernel.shift_for``, once a step)."""
OK, BAD_STATE, NEED_BLEND, NOT_FINITE = 0, 1, 2, 3
"""Returns of ``rig_step``."""
BRACKET = 18
"""Entries of the bracket array: held (0 or 1), i0, i1, j0, j1, the four weight-is-zero
or -one flags of the key, the number of corners and their (a, b) pairs."""


@njit(cache=True)
def _view1(buffer: NDArray, layout: NDArray[np.int64], slot: int) -> NDArray:
    start = layout[4 * slot]
    return buffer[start:start + layout[4 * slot + 1]]


@njit(cache=True)
def _view2(buffer: NDArray, layout: NDArray[np.int64], slot: int) -> NDArray:
    start, a, b = layout[4 * slot], layout[4 * slot + 1], layout[4 * slot + 2]
    return buffer[start:start + a * b].reshape((a, b))


@njit(cache=True)
def _view3(buffer: NDArray, layout: NDArray[np.int64], slot: int) -> NDArray:
    start, a = layout[4 * slot], layout[4 * slot + 1]
    b, c = layout[4 * slot + 2], layout[4 * slot + 3]
    return buffer[start:start + a * b * c].reshape((a, b, c))


@njit(cache=True)
def _bracket(nodes: NDArray[np.float64], value: float) -> tuple[int, int, float]:
    """``TurnFollower._bracket``: the nodes about ``value`` (clamped) and the upper's
    weight (``bisect_left``)."""
    n = nodes.shape[0]
    value = min(max(value, nodes[0]), nodes[n - 1])
    upper = 0
    while upper < n and nodes[upper] < value:
        upper += 1
    upper = min(max(upper, 1), n - 1)
    lower = upper - 1
    return lower, upper, (value - nodes[lower]) / (nodes[upper] - nodes[lower])


@njit(cache=True)
def _state_is_bad(q: NDArray[np.float64], qd: NDArray[np.float64],
                  contacts: NDArray[np.float64], constants: NDArray[np.float64]) -> bool:
    """``BicyclePlant._check_status``'s tests of a tyre plant: NaN or infinite rates,
    |sin roll| past the fall (``rotations.rotation_vector_sin_roll``), a wheel sunk past
    the limit."""
    total = 0.0
    for k in range(qd.shape[0]):
        total += qd[k]
    if not math.isfinite(total):
        return True
    x, y, z = q[0], q[1], q[2]
    angle_sq = x * x + y * y + z * z
    if angle_sq < 1e-8:
        sin_roll = x * (1.0 - angle_sq / 6.0) + y * z * (0.5 - angle_sq / 24.0)
    else:
        angle = math.sqrt(angle_sq)
        sin_roll = x * math.sin(angle) / angle + y * z * (1.0 - math.cos(angle)) / angle_sq
    if abs(sin_roll) > constants[SIN_FALL_ROLL]:
        return True
    return contacts[0, 17] > constants[PENETRATION_LIMIT] or \
        contacts[1, 17] > constants[PENETRATION_LIMIT]


@njit(cache=True)
def _add_wrench(tau: NDArray[np.float64], jacobian: NDArray[np.float64],
                dofs: NDArray[np.int64], count: int, w: NDArray[np.float64]) -> None:
    """tau += J_w^T M + J_v^T F (``body_forces.add_body_wrenches`` for one node)."""
    mx, my, mz, fx, fy, fz = w[0], w[1], w[2], w[3], w[4], w[5]
    for c in range(count):
        tau[dofs[c]] += (mx * jacobian[0, c] + my * jacobian[1, c] + mz * jacobian[2, c]
                         + fx * jacobian[3, c] + fy * jacobian[4, c] + fz * jacobian[5, c])


@njit(cache=True)
def rig_step(q: NDArray[np.float64], qd: NDArray[np.float64], tau: NDArray[np.float64],
             fdata: NDArray[np.float64], idata: NDArray[np.int64],
             work: NDArray[np.float64], layout: NDArray[np.int64],
             stack: NDArray[np.float64], blend: NDArray[np.float64],
             bracket: NDArray[np.int64], joint_power: float, gear_ratio: float,
             gears: NDArray[np.float64], flags: int) -> int:
    """One step's forces of the road rig into ``tau`` (module docstring); returns ``OK``,
    ``BAD_STATE``, ``NEED_BLEND`` (speed and curvature in the scalars) or ``NOT_FINITE``.
    ``blend`` rows: the designs' constants, trim rolls, and (``GIVEN``) weights. With
    gears (``gears``, the buffer of ``gear_kernel``; ``COUNT`` 0 without) the ratio is the
    gear's, not ``gear_ratio``."""
    constants = _view1(fdata, layout, F_CONSTANTS)
    indices = _view1(idata, layout, I_INDICES)
    if flags & GEARS:
        shift_for(gears, qd[indices[REAR_HUB]])
    if gears[COUNT] > 0.0:
        gear_ratio = gears[RATIOS + int(gears[INDEX])]
    poses = _view3(work, layout, W_POSES)
    jacobians = _view3(work, layout, W_JACOBIANS)
    twists = _view2(work, layout, W_TWISTS)
    centre = _view1(work, layout, W_CENTRE)
    contacts = _view2(work, layout, W_CONTACTS)
    node_dofs = _view2(idata, layout, I_NODE_DOFS)
    counts = _view1(idata, layout, I_COUNTS)
    radii = _view1(fdata, layout, F_RADII)
    state_reads(q, qd, _view1(idata, layout, I_PARENTS), _view1(idata, layout, I_KINDS),
                _view1(idata, layout, I_FIRST_DOFS), _view3(fdata, layout, F_AXES),
                _view3(fdata, layout, F_OFFSETS), _view3(fdata, layout, F_CHILD_INVERSES),
                _view3(fdata, layout, F_CHILDREN), _view1(idata, layout, I_OWNERS),
                node_dofs, counts, _view1(fdata, layout, F_MASSES),
                _view2(fdata, layout, F_CENTRES), _view1(idata, layout, I_WHEELS), radii,
                constants[ELEVATION], poses, jacobians, twists, centre, contacts)
    s = _view1(work, layout, W_SCALARS)
    road = _view2(fdata, layout, F_ROAD)
    road_state = s[S_ROAD_SEGMENT:S_ROAD_SEGMENT + 1]
    road_start = road_state[0]
    course = math.isnan(constants[ELEVATION])
    if course:
        wheels = _view1(idata, layout, I_WHEELS)
        for w in range(2):
            course_contact(poses[wheels[w]], twists[wheels[w]], radii[w], road, road_state,
                           contacts[w])
    if flags & (CHECK | CHECK_ONLY) and _state_is_bad(q, qd, contacts, constants):
        return BAD_STATE
    if flags & CHECK_ONLY:
        return OK
    dt = constants[DT]
    x, y = contacts[0, 0], contacts[0, 1]
    frame = indices[REAR_FRAME]
    fx, fy = poses[frame, 0, 0], poses[frame, 1, 0]
    norm = math.sqrt(fx * fx + fy * fy)
    speed = qd[3] * (fx / norm) + qd[4] * (fy / norm)
    s[S_SPEED] = speed
    mode = indices[STEERING]
    xs, distances = _view1(fdata, layout, F_TRACK_X), _view1(fdata, layout, F_TRACK_DISTANCE)
    length2 = _view1(fdata, layout, F_LENGTH2)
    i, lateral, distance, heading = 0, 0.0, 0.0, 0.0
    rows = stack.shape[0]
    weights = np.empty(rows)
    if mode == FOLLOWER:  # its track point and schedule (nothing moves before the bracket)
        i, fraction, rel_x, rel_y = project_window(
            x, y, int(s[S_SEGMENT]), xs, _view1(fdata, layout, F_TRACK_Y),
            _view1(fdata, layout, F_SEGMENT_X), _view1(fdata, layout, F_SEGMENT_Y), length2)
        seg_x = _view1(fdata, layout, F_SEGMENT_X)[i]
        seg_y = _view1(fdata, layout, F_SEGMENT_Y)[i]
        lateral = (seg_x * rel_y - seg_y * rel_x) / math.sqrt(length2[i])
        distance = distances[i] + fraction * (distances[i + 1] - distances[i])
        heading = interp_nodes(distances, _view1(fdata, layout, F_TRACK_HEADING), distance)
        curvature = interp_nodes(distances, _view1(fdata, layout, F_TRACK_CURVATURE), distance)
        s[S_POINT + 3] = curvature
        if flags & GIVEN:
            weights[:] = blend[2, :rows]
        else:
            i0, i1, wi = _bracket(_view1(fdata, layout, F_SPEED_NODES), speed)
            j0, j1, wj = _bracket(_view1(fdata, layout, F_ACCELERATION_NODES),
                                  speed ** constants[TWO] * curvature / constants[GRAVITY])
            if not (bracket[0] == 1 and bracket[1] == i0 and bracket[2] == i1
                    and bracket[3] == j0 and bracket[4] == j1
                    and bracket[5] == (wi == 0.0) and bracket[6] == (wi == 1.0)
                    and bracket[7] == (wj == 0.0) and bracket[8] == (wj == 1.0)):
                road_state[0] = road_start
                return NEED_BLEND
            total = 0.0
            for d in range(rows):
                a, b = bracket[10 + 2 * d], bracket[11 + 2 * d]
                raw = (1.0 - wi if a == 0 else wi) * (1.0 - wj if b == 0 else wj)
                if raw == 0.0:
                    road_state[0] = road_start
                    return NEED_BLEND
                weights[d] = raw
                total += raw
            for d in range(rows):
                weights[d] = weights[d] / total
    # Drag at the centre of pressure, on the drag node (``AerodynamicLoad.apply``).
    node = indices[DRAG_NODE]
    cx, cy, cz = centre[0], centre[1], centre[2] + constants[COP_HEIGHT]
    if s[S_AERO_HAS_PREVIOUS] != 0.0:
        s[S_AERO_DISTANCE] += math.hypot(centre[0] - s[S_AERO_PREVIOUS],
                                         centre[1] - s[S_AERO_PREVIOUS + 1])
    s[S_AERO_PREVIOUS], s[S_AERO_PREVIOUS + 1], s[S_AERO_PREVIOUS + 2] = cx, cy, cz
    s[S_AERO_HAS_PREVIOUS] = 1.0
    rx, ry, rz = cx - poses[node, 0, 3], cy - poses[node, 1, 3], cz - poses[node, 2, 3]
    wx, wy, wz = twists[node, 0], twists[node, 1], twists[node, 2]
    vx = twists[node, 3] + wy * rz - wz * ry
    vy = twists[node, 4] + wz * rx - wx * rz
    vz = twists[node, 5] + wx * ry - wy * rx
    ax, ay, az = vx - s[S_WIND], vy - s[S_WIND + 1], vz - s[S_WIND + 2]
    apparent = math.sqrt(ax * ax + ay * ay + az * az)
    scale = -0.5 * constants[RHO] * constants[CDA] * apparent
    gx, gy, gz = scale * ax, scale * ay, scale * az
    if not math.isfinite(gx * gx + gy * gy + gz * gz + cx * cx + cy * cy + cz * cz):
        return NOT_FINITE
    s[S_AERO_FORCE], s[S_AERO_FORCE + 1], s[S_AERO_FORCE + 2] = gx, gy, gz
    s[S_APPARENT_SPEED] = apparent
    s[S_AERO_POWER] = gx * vx + gy * vy + gz * vz
    drag = np.empty(6)
    drag[0] = 0.0 + (ry * gz - rz * gy + 0.0)
    drag[1] = 0.0 + (rz * gx - rx * gz + 0.0)
    drag[2] = 0.0 + (rx * gy - ry * gx + 0.0)
    drag[3], drag[4], drag[5] = 0.0 + gx, 0.0 + gy, 0.0 + gz
    # Crank torque P / omega (``PowerInput.apply``), on the crank or through the gear.
    px, py = contacts[0, 0], contacts[0, 1]
    if s[S_POWER_HAS_PREVIOUS] != 0.0:
        s[S_POWER_DISTANCE] += math.hypot(px - s[S_POWER_PREVIOUS],
                                          py - s[S_POWER_PREVIOUS + 1])
    s[S_POWER_PREVIOUS], s[S_POWER_PREVIOUS + 1] = px, py
    s[S_POWER_HAS_PREVIOUS] = 1.0
    crank, hub = indices[CRANK], indices[REAR_HUB]
    rate = qd[crank] if crank >= 0 else qd[hub] / gear_ratio
    floor = constants[MIN_RATE]
    drive = (0.0 if s[S_COASTING] != 0.0 else s[S_POWER_NOW]) / (
        floor if floor > rate else rate)
    if not math.isfinite(drive):
        return NOT_FINITE
    if crank >= 0:
        tau[crank] += drive
        joint_power += drive * qd[crank]
    else:
        tau[hub] += drive / gear_ratio
        joint_power += drive / gear_ratio * qd[hub]
    last_power = drive * rate
    s[S_LAST_POWER] = last_power
    s[S_WORK] += last_power * dt
    # The steering: the turn follower (``TurnFollower.apply``, on the lags of the last
    # step), or the balance and the step steer (``balance_kernel``).
    lags = _view2(work, layout, W_LAGS)
    if mode == FOLLOWER:
        limit = constants[INTEGRAL_LIMIT]
        integral = s[S_INTEGRAL] + lateral * dt
        integral = -limit if -limit > integral else integral
        integral = limit if limit < integral else integral
        s[S_INTEGRAL] = integral
        s[S_POINT], s[S_POINT + 1], s[S_POINT + 2] = distance, lateral, heading
        s[S_SEGMENT] = i
        follower_lags = _view1(work, layout, W_FOLLOWER_LAGS)
        lagged = _view1(idata, layout, I_LAGGED)
        for k in range(lagged.shape[0]):
            follower_lags[2 * k] = lags[lagged[k], 0]
            follower_lags[2 * k + 1] = lags[lagged[k], 1]
        height, grade = constants[ELEVATION], 0.0
        if course:
            slope_x, slope_y = course_slope(x, y, road, road_state)
            if not (slope_x == 0.0 and slope_y == 0.0):
                yaw = math.atan2(-poses[frame, 0, 1], poses[frame, 1, 1])
                grade = slope_x * math.cos(yaw) + slope_y * math.sin(yaw)
            height = course_height(x, y, road, road_state)
        steer, roll_reference = follower_torque(
            q, qd, _view1(idata, layout, I_POSITION_INDEX), _view1(idata, layout, I_RATE_INDEX),
            follower_lags, height, grade, heading, lateral, integral, distance,
            speed, _view1(fdata, layout, F_PREVIEW), distances,
            _view1(fdata, layout, F_TRACK_CURVATURE), stack, blend[0, :rows], weights,
            blend[1, :rows], _view1(work, layout, W_REDUCED))
        if not math.isfinite(steer):
            return NOT_FINITE
        s[S_TORQUE], s[S_ROLL_REFERENCE] = steer, roll_reference
    else:
        steer, phase = steering_torque(
            mode, s[S_TIME], poses[frame], qd[0:3], speed, q[indices[STEER]],
            qd[indices[STEER]], s[S_ROLL_REFERENCE], _view1(fdata, layout, F_BALANCE_SPEEDS),
            _view2(fdata, layout, F_BALANCE_GAINS), _view1(fdata, layout, F_STEERING))
        if not math.isfinite(steer):
            return NOT_FINITE
        s[S_SERVO_TORQUE if phase == SERVO else S_TORQUE] = steer
        s[S_PHASE] = phase
    tau[indices[STEER]] += steer
    joint_power += steer * qd[indices[STEER]]
    if indices[BRAKING]:
        joint_power, i, s[S_SPEED_LIMIT], s[S_BRAKING_FORCE], s[S_COASTING] = corner_braking(
            x, y, speed, i, qd, tau, joint_power, xs, _view1(fdata, layout, F_TRACK_Y),
            _view1(fdata, layout, F_SEGMENT_X), _view1(fdata, layout, F_SEGMENT_Y), length2,
            distances, _view1(fdata, layout, F_TRACK_CURVATURE), radii, constants[TWO:],
            indices[FRONT_HUB], hub)
        s[S_SEGMENT] = i
    # The tyres (``TyreContactLoad.apply_for``) on this step's hub torques.
    spin = _view1(work, layout, W_SPIN)
    spin[0] = tau[hub]
    if crank >= 0:
        spin[0] += tau[crank] / gear_ratio
    spin[1] = tau[indices[FRONT_HUB]]
    forces = _view2(work, layout, W_FORCES)
    wrenches = _view2(work, layout, W_WRENCHES)
    outputs = _view2(work, layout, W_OUTPUTS)
    tyre_pair(contacts, radii, _view2(fdata, layout, F_TYRE_PARAMETERS), lags,
              _view1(fdata, layout, F_SLIP_MASSES), spin,
              _view1(fdata, layout, F_STATIC_LOADS), dt, forces, wrenches, outputs)
    total_power = rolling_power = slip_power = vertical_power = 0.0
    for w in range(2):
        out = outputs[w]
        if out[TOUCHING] == 0.0:
            continue
        wrench = wrenches[w]
        if not math.isfinite(wrench[0] * wrench[0] + wrench[1] * wrench[1]
                             + wrench[2] * wrench[2] + wrench[3] * wrench[3]
                             + wrench[4] * wrench[4] + wrench[5] * wrench[5]):
            return NOT_FINITE
        rolling, slip, vertical, couple = (out[ROLLING_POWER], out[SLIP_POWER],
                                           out[VERTICAL_POWER], out[COUPLE_POWER])
        rolling_power += rolling
        slip_power += slip + couple
        vertical_power += vertical
        total_power += rolling + slip + vertical + couple
    s[S_TYRE_POWER], s[S_ROLLING_POWER] = total_power, rolling_power
    s[S_SLIP_POWER], s[S_VERTICAL_POWER] = slip_power, vertical_power
    # The energy meter (``EnergyMeter.apply``).
    s[S_ENERGY] += last_power * dt
    s[S_ENERGY + 1] += (joint_power - last_power) * dt
    s[S_ENERGY + 2] += s[S_AERO_POWER] * dt
    s[S_ENERGY + 3] += total_power * dt
    s[S_ENERGY + 4] += rolling_power * dt
    s[S_ENERGY + 5] += slip_power * dt
    s[S_ENERGY + 6] += vertical_power * dt
    # The pending wrenches, node by node in the order pushed (``PendingWrenches.flush``).
    _add_wrench(tau, jacobians[node], node_dofs[node], counts[node], drag)
    wheels = _view1(idata, layout, I_WHEELS)
    for w in range(2):
        if outputs[w, TOUCHING] != 0.0:
            k = wheels[w]
            wrench = np.empty(6)
            for c in range(6):
                wrench[c] = 0.0 + wrenches[w, c]
            _add_wrench(tau, jacobians[k], node_dofs[k], counts[k], wrench)
    return OK
