"""The road rig's step as one compiled call: ``FusedRigStep`` steps a tyre plant whose loads
are all of the kinds ``rig_kernel`` knows (the tyre load, drag with a steady wind, a steady
power input, the gears, the steering, corner braking and the energy meter, on a flat road
or a course's) through ``BicyclePlant.step_driven``, one ``rig_kernel.rig_step`` call a
step, instead of each load's ``apply``. The steering is the turn follower, the upright
balance (``BalanceController``) or a step steer from that balance back to it
(``StepSteerLoad``: ``balance_kernel``), as the browser's Time trial, Free ride and Step
steer ride.

The loads stay the source of truth: their parameters and states are read into the kernel's
buffers (``RigData``) at the start of every ``step(n)`` and their readouts (forces, powers,
lag states, distances, the follower's track point and torque, the energy account) written
back at its end. ``FusedRigStep.for_loads`` returns None for any other rig (a user's
load, another controller, a wind or power that varies), which the run loop then steps load
by load; ``applies(n)`` tells whether the plant still carries exactly those loads with
steady wind and power (pushes idle in the next ``n`` steps aside: a push at work hands the
rig to the loads while it acts).

The physics is the per-load path's, operation for operation (``rig_kernel``). The gears
shift in the kernel (``components.gear_kernel``: ``GearShifting.shift_for``'s policy on the
shifter's state held as data) from their second step on (the first step's starting gear is
``shift_for``'s own); a shift is handed back to the shifter (its event, the plant's gear
ratio) on the step it happens. The follower's schedule brackets come from
``TurnFollower.blend_at`` when the ride enters a new one.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..components import gear_kernel as g
from ..components.drag import AerodynamicLoad
from ..components.drivetrain import GearShifting
from ..components.tyre_kernel import FORCE_FIELDS
from ..core.errors import ModelError
from ..loads.step_steer import PHASES, StepSteerLoad
from ..loads.timed import LateralPush
from ..loads.tyres import TyreContactLoad
from ..plant.contact_kernel import WIDTH
from ..plant.course_kernel import road_array
from ..plant.plant import SIN_FALL_ROLL, TYRE_PENETRATION_LIMIT
from ..plant.road_surface import CourseRoad, FlatRoad
from . import balance_kernel as bk
from . import rig_kernel as k
from .braking import FRONT_SHARE, CornerBraking
from .controllers import BalanceController, PowerInput
from .track import TrackPoint
from .turn_blend import index_array
from .turn_follower import TurnFollower

WHEELS = ("rear", "front")
READ_SLOTS = (k.W_POSES, k.W_JACOBIANS, k.W_TWISTS, k.W_CENTRE, k.W_CONTACTS)
"""The work slots of the kernel's read of the state, in ``chain_poses.state_reads``'
order."""


class RigData:
    """The kernel's buffers: float and int constants and the work buffer, each slot a
    view (``floats``, ``ints``, ``work`` by slot), and their ``layout`` (per slot: offset,
    shape padded to three)."""

    def __init__(self, floats: dict[int, NDArray[np.float64]],
                 ints: dict[int, NDArray[np.int64]], work: dict[int, tuple[int, ...]]) -> None:
        self.layout = np.zeros(4 * (k.W_SCALARS + 1), dtype=np.int64)
        self.fdata = self._pack(floats, np.float64)
        self.idata = self._pack(ints, np.int64)
        self.work = self._pack({slot: np.zeros(shape) for slot, shape in work.items()},
                               np.float64)
        self.views = {slot: self._view(slot) for slot in k.WORK_SLOTS}

    def _pack(self, arrays: dict[int, NDArray[Any]], dtype: Any) -> NDArray[Any]:
        offset = 0
        for slot, array in arrays.items():
            shape = tuple(array.shape) + (1,) * (3 - array.ndim)
            self.layout[4 * slot:4 * slot + 4] = (offset, *shape)
            offset += array.size
        buffer = np.zeros(offset, dtype=dtype)
        for slot, array in arrays.items():
            start = self.layout[4 * slot]
            buffer[start:start + array.size] = np.ravel(array)
        return buffer

    def _view(self, slot: int) -> NDArray[np.float64]:
        start, a, b, c = self.layout[4 * slot:4 * slot + 4].tolist()
        return self.work[start:start + a * b * c].reshape((a, b, c)).squeeze(
            axis=tuple(i for i, size in zip((1, 2), (b, c)) if size == 1))


class FusedRigStep:
    """The fused step of a road rig's loads (module docstring); build with ``for_loads``."""

    def __init__(self, plant: Any, tyres: TyreContactLoad, aero: AerodynamicLoad,
                 power: PowerInput, gears: GearShifting | None, steering: Any,
                 braking: CornerBraking | None, meter: Any) -> None:
        self.plant = plant
        self.tyres, self.aero, self.power, self.gears = tyres, aero, power, gears
        self.steering, self.braking, self.meter = steering, braking, meter
        self.follower = steering if type(steering) is TurnFollower else None
        self.step_steer = steering if type(steering) is StepSteerLoad else None
        self.balance: BalanceController = (
            steering.steering if self.step_steer is not None else
            steering.balance if self.follower is not None else steering)
        self.mode = (k.FOLLOWER if self.follower is not None else
                     bk.STEP_STEER if self.step_steer is not None else bk.BALANCE)
        self.loads = [load for load in (aero, gears, power, steering, braking, tyres, meter)
                      if load is not None]
        """The plant's loads, in their order, that this step stands for."""
        self._hub = plant.dof["rear_hub"]
        self._built_for: tuple[Any, ...] = ()
        self.data = self._build()
        self.stack = np.zeros((1, 1))
        self.blend = np.zeros((3, 4))
        self.bracket = np.zeros(k.BRACKET, dtype=np.int64)
        self.steps_taken = 0
        """Steps the kernel gave forces for in the last ``step``."""
        self._fed: Any = None  # the positions the gears were last fed at
        self.gear_state = g.no_gears()
        """The gears' buffer for the kernel (``gear_kernel``), from the shifter at every
        ``step`` once it has started."""

    @classmethod
    def for_loads(cls, plant: Any, *, tyres: Any, aero: Any, power: Any, gears: Any,
                  follower: Any, braking: Any = None, meter: Any,
                  steering: Any = None) -> FusedRigStep | None:
        """The fused step of these loads on ``plant``, or None where ``rig_kernel`` does not
        cover them (module docstring): a flat road or a course's, a tyre plant stepped by
        the fast stepper with no springs, no constraint but the crank's transmission
        (``BicyclePlant.step_driven``) and compiled poses, exactly these
        kinds (``braking`` a ``CornerBraking`` of the follower's track and this power, or
        None), the drag on a body whose node moves neither wheel's spin. The steering is
        the turn follower, or without one (``follower`` None) ``steering``: the upright
        balance (a ``BalanceController``) or a step steer handing the steer from a balance
        back to the same one (``StepSteerLoad``)."""
        integrator = getattr(plant, "integrator", None)
        if follower is not None:
            steering = follower
        balance = steering.steering if type(steering) is StepSteerLoad else steering
        if not (type(tyres) is TyreContactLoad and type(aero) is AerodynamicLoad
                and type(power) is PowerInput
                and (type(steering) is TurnFollower and steering.tyre_load is tyres
                     or type(balance) is BalanceController and braking is None
                     and (balance is steering or steering.release is balance))
                and (gears is None or type(gears) is GearShifting) and meter is not None
                and getattr(plant, "contact", None) == "tyre"
                and type(getattr(plant, "road", None)) in (FlatRoad, CourseRoad)
                and getattr(getattr(plant, "chain", None), "exact", False)
                and (braking is None or (type(braking) is CornerBraking
                                         and braking.track is follower.track
                                         and braking.power is power))
                and getattr(integrator, "name", None) == "fast"
                and all(c is plant.transmission for c in getattr(plant, "constraints", [0]))
                and not getattr(plant, "springs", True)):
            return None
        node = plant.built.body_node.get(aero.carrier(plant))
        spins = {plant.dof["rear_hub"], plant.dof["front_hub"]}
        if plant.built.has_crank:
            spins.add(plant.dof["crank"])
        if node is None or spins & set(_node_dofs(plant, node)):
            return None
        fused = cls(plant, tyres, aero, power, gears, steering, braking, meter)
        return fused if fused.applies() else None

    def applies(self, n: int = 1) -> bool:
        """Whether the plant carries exactly ``loads`` (in their order) with a steady wind
        and power, so that ``step(n)`` stands for them: besides them only pushes
        (``LateralPush``) idle in the next ``n`` steps, ended or starting more than ``n``
        steps ahead (a push at work hands the rig to the loads while it lasts)."""
        plant = self.plant
        loads = plant.loads
        if len(loads) != len(self.loads):
            time, dt = plant.time, plant.dt
            loads = [load for load in loads if not (
                type(load) is LateralPush
                and (time >= load.window.start_s + load.window.duration_s - 0.5 * dt
                     or time + (n + 1) * dt < load.window.start_s - 0.5 * dt))]
        wind = self.aero.wind
        return (len(loads) == len(self.loads)
                and all(a is b for a, b in zip(loads, self.loads))
                and not callable(self.power.power)
                and (wind.kind == "constant" or len(wind.points) == 1))

    # -- the buffers ---------------------------------------------------------------------
    def _build(self) -> RigData:
        plant, follower, tyres = self.plant, self.follower, self.tyres
        chain = plant.chain
        _, _, parameters, radii, slip_masses, static_loads, *_ = tyres.kernel_arrays(plant)
        self._built_for = self._parameters()
        nodes = {name: record.node.getIndexInSkeleton()
                 for name, record in plant.built.nodes.items()}
        wheels = np.array([nodes[f"{w}_wheel"] for w in WHEELS], dtype=np.int64)
        crank = plant.dof["crank"] if plant.built.has_crank else -1
        road = plant.road
        course = isinstance(road, CourseRoad)
        braking = self.braking
        brakes = [braking.lateral_limit, braking.deceleration, braking.max_deceleration,
                  braking.gain, braking.lead_time] if braking is not None else [0.0] * 5
        floats = {
            k.F_AXES: chain.axes, k.F_OFFSETS: chain.offsets,
            k.F_CHILD_INVERSES: chain.child_inverses, k.F_CHILDREN: chain.children,
            k.F_MASSES: chain.masses, k.F_CENTRES: chain.centres, k.F_RADII: radii,
            k.F_TYRE_PARAMETERS: parameters, k.F_SLIP_MASSES: slip_masses,
            k.F_STATIC_LOADS: static_loads, **self._follower_floats(),
            k.F_ROAD: road_array(road) if course else np.zeros((11, 1)),
            k.F_CONSTANTS: np.array([
                plant.dt, math.nan if course else road.elevation, self.aero.rho,
                self.aero.cda, self.aero.cop_height, self.power.min_rate,
                follower.integral_limit if follower is not None else 0.0,
                follower.gravity if follower is not None else 0.0, SIN_FALL_ROLL,
                TYRE_PENETRATION_LIMIT, 2.0, *brakes, plant.total_mass, FRONT_SHARE]),
            **self._balance_floats()}
        lin = follower.linearisation if follower is not None else None
        ints = {
            k.I_PARENTS: chain.parents, k.I_KINDS: chain.kinds,
            k.I_FIRST_DOFS: chain.first_dofs, k.I_OWNERS: chain.owners,
            k.I_NODE_DOFS: chain.dofs, k.I_COUNTS: chain.counts, k.I_WHEELS: wheels,
            k.I_POSITION_INDEX: index_array(plant.dof, lin.position_joints if lin else ()),
            k.I_RATE_INDEX: index_array(plant.dof, lin.rate_joints if lin else ()),
            k.I_LAGGED: np.array([WHEELS.index(w) for w in lin.lin.lagged] if lin else [],
                                 dtype=np.int64),
            k.I_INDICES: np.array([plant.dof["steer"], plant.dof["rear_hub"],
                                   plant.dof["front_hub"], crank,
                                   nodes[plant.built.body_node[self.aero.carrier(plant)]],
                                   nodes["rear_frame"], braking is not None, self.mode],
                                  dtype=np.int64)}
        count, width = chain.parents.size, chain.dofs.shape[1]
        work = {k.W_POSES: (count, 4, 4), k.W_JACOBIANS: (count, 6, width),
                k.W_TWISTS: (count, 6), k.W_CENTRE: (3,), k.W_CONTACTS: (2, WIDTH),
                k.W_LAGS: (2, 2), k.W_SPIN: (2,), k.W_FORCES: (2, len(FORCE_FIELDS)), k.W_WRENCHES: (2, 6),
                k.W_OUTPUTS: (2, 6), k.W_REDUCED: (lin.size if lin else 0,),
                k.W_FOLLOWER_LAGS: (2 * len(lin.lin.lagged) if lin else 0,),
                k.W_SCALARS: (k.SCALARS,)}
        return RigData(floats, ints, work)

    def _follower_floats(self) -> dict[int, NDArray[np.float64]]:
        """The follower's track, previews and schedule nodes (one zero each without it)."""
        follower = self.follower
        slots = (k.F_PREVIEW, k.F_TRACK_X, k.F_TRACK_Y, k.F_SEGMENT_X, k.F_SEGMENT_Y,
                 k.F_LENGTH2, k.F_TRACK_DISTANCE, k.F_TRACK_HEADING, k.F_TRACK_CURVATURE,
                 k.F_SPEED_NODES, k.F_ACCELERATION_NODES)
        if follower is None:
            return {slot: np.zeros(1) for slot in slots}
        track = follower.track
        return dict(zip(slots, (
            follower.preview_times, track.x, track.y, track.segment[:, 0],
            track.segment[:, 1], track.segment_length2, track.distance, track.heading,
            track.curvature, follower.speeds, follower.accelerations), strict=True))

    def _balance_floats(self) -> dict[int, NDArray[np.float64]]:
        """The balance's design speeds, gains (4, speeds) and linear model, the step's
        timing (``balance_kernel``; one zero each with the follower)."""
        if self.follower is not None:
            return {k.F_BALANCE_SPEEDS: np.zeros(1), k.F_BALANCE_GAINS: np.zeros((4, 1)),
                    k.F_STEERING: np.zeros(bk.END + 1)}
        speeds, gains, constants = bk.balance_arrays(self.balance, self.step_steer)
        return {k.F_BALANCE_SPEEDS: speeds, k.F_BALANCE_GAINS: gains,
                k.F_STEERING: constants}

    def _parameters(self) -> tuple[Any, ...]:
        """What the constant buffers are built from (the loads' parameters, the plant's
        road and step, the follower's track), to rebuild them when one changes."""
        aero, braking, follower = self.aero, self.braking, self.follower
        step = self.step_steer
        return (self.tyres.parameters["rear"], self.tyres.parameters["front"],
                self.plant.road, self.plant.dt, aero.rho, aero.cda, aero.cop_height,
                aero.body, self.power.min_rate,
                (follower.track, follower.integral_limit) if follower is not None else None,
                (step.servo.start, step.servo.angle, step.servo.rise, step.end)
                if step is not None else None,
                None if braking is None else (braking.lateral_limit, braking.deceleration,
                                              braking.max_deceleration, braking.gain,
                                              braking.lead_time))

    def _read_loads(self) -> None:
        """The loads' states into the work buffer (the constants rebuilt first if a
        parameter changed)."""
        tyres, aero, power = self.tyres, self.aero, self.power
        if self._parameters() != self._built_for:
            self.data = self._build()
        views = self.data.views
        s = views[k.W_SCALARS]
        lags = views[k.W_LAGS]
        for row, wheel in enumerate(WHEELS):
            state = tyres.states[wheel]
            lags[row] = (state.slip_force, state.slip_aligning_moment)
        follower, balance, step = self.follower, self.balance, self.step_steer
        if follower is not None:
            s[k.S_INTEGRAL] = follower.integral
            s[k.S_SEGMENT] = follower.track.last_segment
        else:
            s[k.S_ROLL_REFERENCE] = balance.roll_reference
            s[k.S_TORQUE] = balance.last_torque
        if step is not None:
            s[k.S_PHASE] = PHASES.index(step.step_phase)
            s[k.S_SERVO_TORQUE] = step.servo.torque
        s[k.S_AERO_DISTANCE] = aero.distance
        previous = aero.previous_point
        s[k.S_AERO_HAS_PREVIOUS] = previous is not None
        s[k.S_AERO_PREVIOUS:k.S_AERO_PREVIOUS + 3] = previous or (0.0, 0.0, 0.0)
        s[k.S_POWER_DISTANCE], s[k.S_WORK] = power.distance, power.work
        position = power.previous_position
        s[k.S_POWER_HAS_PREVIOUS] = position is not None
        s[k.S_POWER_PREVIOUS:k.S_POWER_PREVIOUS + 2] = position or (0.0, 0.0)
        s[k.S_POWER_NOW] = power.power_at(self.plant.time, power.distance)
        s[k.S_COASTING] = power.coasting
        road = self.plant.road
        if isinstance(road, CourseRoad):
            s[k.S_ROAD_SEGMENT] = road.last_segment
        s[k.S_WIND:k.S_WIND + 3] = aero.wind.vector(self.plant.time, aero.distance)
        gears = self.gears
        if gears is not None and gears.started:
            self.gear_state = gears.kernel_state(self.plant)
        e = self.meter.energy
        s[k.S_ENERGY:k.S_ENERGY + 7] = (e.work_in, e.control_work, e.aero_work, e.tyre_work,
                                        e.rolling_work, e.slip_work, e.vertical_work)

    def _write_loads(self) -> None:
        """The work buffer's states and readouts into the loads."""
        gears = self.gears
        if gears is not None and self.gear_state[g.COUNT] > 0.0:
            gears.set_kernel_state(self.plant, self.gear_state)
        views = self.data.views
        s = views[k.W_SCALARS].tolist()
        if not self.steps_taken:
            return
        rolling, slip, vertical = s[k.S_ROLLING_POWER:k.S_VERTICAL_POWER + 1]
        self.tyres.record_step(views[k.W_LAGS].tolist(), views[k.W_FORCES].tolist(),
                               views[k.W_OUTPUTS].tolist(), s[k.S_TYRE_POWER],
                               {"rolling": rolling, "slip": slip, "vertical": vertical})
        aero, power, follower = self.aero, self.power, self.follower
        aero.distance = s[k.S_AERO_DISTANCE]
        aero.previous_point = tuple(s[k.S_AERO_PREVIOUS:k.S_AERO_PREVIOUS + 3])
        aero.force = np.array(s[k.S_AERO_FORCE:k.S_AERO_FORCE + 3])
        aero.power, aero.apparent_speed = s[k.S_AERO_POWER], s[k.S_APPARENT_SPEED]
        power.distance, power.work = s[k.S_POWER_DISTANCE], s[k.S_WORK]
        power.previous_position = tuple(s[k.S_POWER_PREVIOUS:k.S_POWER_PREVIOUS + 2])
        power.last_power = s[k.S_LAST_POWER]
        if follower is not None:
            follower.integral = s[k.S_INTEGRAL]
            follower.track.last_segment = int(s[k.S_SEGMENT])
            follower.last = TrackPoint(*s[k.S_POINT:k.S_POINT + 4])
            follower.balance.roll_reference = s[k.S_ROLL_REFERENCE]
        self.balance.last_torque = s[k.S_TORQUE]
        step = self.step_steer
        if step is not None:
            step.step_phase = PHASES[int(s[k.S_PHASE])]
            step.servo.torque = s[k.S_SERVO_TORQUE]
        power.coasting = s[k.S_COASTING] != 0.0
        if self.braking is not None:
            self.braking.speed_limit = s[k.S_SPEED_LIMIT]
            self.braking.braking_force = s[k.S_BRAKING_FORCE]
        road = self.plant.road
        if isinstance(road, CourseRoad):
            road.last_segment = int(s[k.S_ROAD_SEGMENT])
        e = self.meter.energy
        (e.work_in, e.control_work, e.aero_work, e.tyre_work, e.rolling_work, e.slip_work,
         e.vertical_work) = s[k.S_ENERGY:k.S_ENERGY + 7]

    # -- stepping ------------------------------------------------------------------------
    def step(self, n: int = 1) -> None:
        """``plant.step(n)`` with the loads' forces from the kernel (module docstring)."""
        self._read_loads()
        self.steps_taken = 0
        self.plant.step_driven(n, self, self.reads)
        self._write_loads()

    def reads(self) -> tuple[NDArray[np.float64], ...]:
        """The kernel's last read of the state (its final check's, after a ``step``): poses,
        Jacobians, twists, mass centre and contact rows, copies (``BicyclePlant._reads``'
        form), for the plant's read cache."""
        views = self.data.views
        return tuple(views[slot].copy() for slot in READ_SLOTS)

    def __call__(self, q: NDArray[np.float64], qd: NDArray[np.float64],
                 tau: NDArray[np.float64], joint_power: float, check: bool | None) -> bool:
        """One step's forces into ``tau`` (``BicyclePlant.step_driven``'s ``drive``): the
        gears, then the kernel; False where the state needs the plant's status check."""
        data = self.data
        plant = self.plant
        gear_state = self.gear_state
        if check is None:
            return k.rig_step(q, qd, tau, data.fdata, data.idata, data.work, data.layout,
                              self.stack, self.blend, self.bracket, 0.0, 1.0, gear_state,
                              k.CHECK_ONLY) == k.OK
        if self.step_steer is not None:
            data.views[k.W_SCALARS][k.S_TIME] = plant.time
        flags = k.CHECK if check else 0
        gears = self.gears
        if gears is not None and q is not self._fed:
            self._fed = q
            if gears.started:
                flags |= k.GEARS
            else:  # the starting gear (``select_for_wheel_rate``) in Python
                gears.shift_for(plant, float(qd[self._hub]))
                gear_state = self.gear_state = gears.kernel_state(plant)
        for attempt in range(3):
            code = k.rig_step(q, qd, tau, data.fdata, data.idata, data.work, data.layout,
                              self.stack, self.blend, self.bracket, joint_power,
                              plant.gear_ratio, gear_state, flags)
            if flags & k.GEARS and gear_state[g.SHIFTED] != 0.0:
                gears.set_kernel_state(plant, gear_state)  # the event, the plant's ratio
            if code == k.OK:
                self.steps_taken += 1
                return True
            if code == k.BAD_STATE:
                return False
            if code == k.NOT_FINITE:
                raise ModelError("force and torque must be finite", field="force",
                                 value=math.nan)
            # A new bracket: held from now on, or (not kept, or not found again by the
            # kernel) its weights given for this step.
            flags = (self._new_blend() if attempt == 0 else k.GIVEN) | (
                flags & ~(k.CHECK | k.GEARS))
        raise AssertionError("unreachable: given weights always step")

    def _new_blend(self) -> int:
        """The follower's blend at the kernel's speed and curvature: held when kept
        (``rig_step`` then weighs it), else given for this step (``GIVEN``)."""
        s = self.data.views[k.W_SCALARS]
        weights, stack, constants, rolls, kept = self.follower.blend_at(
            float(s[k.S_SPEED]), float(s[k.S_POINT + 3]))
        rows = len(weights)
        self.stack = np.ascontiguousarray(stack)
        if self.blend.shape[1] < rows:
            self.blend = np.zeros((3, rows))
        self.blend[0, :rows], self.blend[1, :rows], self.blend[2, :rows] = (
            constants, rolls, weights)
        bracket = self.bracket
        bracket[:] = 0
        if kept is None:
            return k.GIVEN
        key, corners = kept
        bracket[0] = 1
        bracket[1:9] = key
        bracket[9] = len(corners)
        for d, (a, b) in enumerate(corners):
            bracket[10 + 2 * d], bracket[11 + 2 * d] = a, b
        return 0


def _node_dofs(plant: Any, node_name: str) -> list[int]:
    """The skeleton dofs a body node's pose depends on."""
    node = plant.built.nodes[node_name].node
    return [node.getDependentGenCoordIndex(i) for i in range(node.getNumDependentGenCoords())]
