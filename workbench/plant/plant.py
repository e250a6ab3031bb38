"""The bicycle plant: a DART skeleton rolling without slip (or on tyre loads), stepped in time.

The plant is assembled from its parts:

- ``skeleton``: the DART skeleton of the model (``build_skeleton``);
- ``constraints``: the rolling contacts and the transmission (``constraints.py``) and the
  jointed rider's loop closures (``rider_loops.py``), one interface iterated by both steppers;
  ``contact="tyre"`` has none (the tyre model's loads give the ground forces). DART's own
  contact (route 3, ``shared/notes/dartpy.md``) needs a mesh per road and lets wheels slip;
- ``dynamics.py``: the acceleration-level constraint system (route 1) with M, h and the rows;
- ``steppers.py``: ``FastStepper`` (semi-implicit Euler, velocity-level constraints, the live
  workbench) and ``AccurateStepper`` (DOP853, validation runs);
- ``initial_state.py``: placement (pitch solved) and consistent velocities;
- ``state.py``: ``PlantState``, the named snapshot of ``state()`` / ``set_state``.

Loads are objects with ``apply(plant) -> None``, called before every step in the order of
their ``phase`` ("forces", then "contact", then "meters"; within a phase the order added). A
load reads the plant's public state and adds forces through ``apply_body_force``,
``apply_body_wrench``, ``apply_joint_torque`` and ``apply_generalized_force`` (``forces.py``)
for the coming step only (held constant over it). The state changes only through ``reset``,
``set_state``, ``set_configuration`` and ``step`` (poses and contacts are cached per step).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any, Callable, Mapping, Protocol

import dartpy as dart
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.errors import ModelError
from ..model.files import Model, load_model
from .body_forces import PendingWrenches
from .body_reads import BodyReads
from .chain_poses import ChainPoses
from .constraints import BAUMGARTE_RATE, WHEELS, Constraint, RollingContacts, Transmission
from .contact_kernel import PENETRATION, VELOCITY
from .dynamics import PlantDynamics
from .forces import PlantForces
from .flex import gear_ratio_of
from .initial_state import FLEX_DOFS, consistent_velocities, flex_values, place
from .options import CONTACTS, STEPPERS, PlantOptions
from .quiet import silenced_stderr
from .readouts import PlantReadouts
from .rider_loops import RiderConstraints, RiderLoops
from .road_surface import FlatRoad, RoadSurface
from .rotations import (euler_rate_matrix, rotation_vector_rate, rotation_vector_sin_roll,
                        rotation_yaw_roll_pitch, yaw_roll_pitch)
from .skeleton import PlantSkeleton, build_skeleton
from .state import PlantState
from .steppers import AccurateStepper, FastStepper, build_stepper

__all__ = ["BAUMGARTE_RATE", "CONTACTS", "DRIFT_LIMIT", "FALL_ROLL", "FLEX_DOFS", "LOAD_PHASES",
           "STEPPERS", "TYRE_PENETRATION_LIMIT", "WHEELS", "BicyclePlant", "Load",
           "PlantOptions", "build_plant", "euler_rate_matrix", "rotation_vector_rate",
           "rotation_yaw_roll_pitch", "silenced_stderr", "yaw_roll_pitch"]

FALL_ROLL = math.radians(60.0)
"""|roll| past which the bicycle has fallen (the knife-edge model has no meaning beyond)."""
SIN_FALL_ROLL = math.sin(FALL_ROLL)
DRIFT_LIMIT = 0.01
"""Contact drift (m, or m/s of material contact-point velocity) past which a rolling run has
diverged numerically."""
TYRE_PENETRATION_LIMIT = 0.25
"""Penetration (m) past which a tyre run has gone through the road."""
LOAD_PHASES = ("forces", "contact", "meters")
"""The order loads run in before each step: applied forces (drive, brakes, controllers,
pushes, drag), then the contact loads that read them (the tyres: their slip reads the step's
``wheel_spin_torque``), then meters that read what the others set."""


Drive = Callable[[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], float,
                  "bool | None"], bool]
"""The forces of a step of ``BicyclePlant.step_driven``."""


class Load(Protocol):
    """Anything that applies forces to the plant before each step (``phase``: one of
    ``LOAD_PHASES``, "forces" when absent)."""

    def apply(self, plant: "BicyclePlant") -> None: ...


def load_phase(load: Load) -> str:
    """The load's ``phase`` ("forces" by default; a legacy ``runs_last = True`` is
    "contact", the tyres' place)."""
    phase = getattr(load, "phase", None)
    if phase is None:
        phase = "contact" if getattr(load, "runs_last", False) else "forces"
    if phase not in LOAD_PHASES:
        raise ModelError(f"unknown load phase (expected one of {', '.join(LOAD_PHASES)})",
                         field="phase", value=phase)
    return phase


class BicyclePlant(PlantForces, PlantReadouts):
    """A bicycle (and rider) in DART, rolling without slip or on tyre loads.

    Build with ``build_plant``. Angles in world axes: roll positive leans right, steer positive
    turns left, yaw positive turns left, pitch positive noses down. ``options`` (a
    ``PlantOptions``) or the same names as keyword arguments choose contact, stepper, dt and
    the skeleton's joints.
    """

    def __init__(self, model: Model, options: PlantOptions | None = None, *,
                 road: RoadSurface | None = None, **choices: Any) -> None:
        options = replace(options or PlantOptions(), **choices) if choices else (
            options or PlantOptions())
        self.options = options
        self.model = model
        self.contact = options.contact
        self.stepper = options.stepper
        self.dt = options.dt
        self.road: RoadSurface = road if road is not None else FlatRoad()
        self.built: PlantSkeleton = build_skeleton(
            model, crank_joint=options.crank_joint, lean_joint=options.lean_joint,
            rider_joints=options.rider_joints, hands_on_bar=options.hands_on_bar)
        self.skeleton = self.built.skeleton
        self.gravity = model.benchmark.g
        self.skeleton.setGravity(np.array([0.0, 0.0, -self.gravity]))
        self.world = dart.simulation.World()
        self.world.setGravity(np.array([0.0, 0.0, -self.gravity]))
        self.world.setTimeStep(self.dt)
        self.world.addSkeleton(self.skeleton)
        self.n = self.skeleton.getNumDofs()
        self.dof = dict(self.built.dof)
        self.gear_ratio = gear_ratio_of(model)
        self.springs = [(self.dof[name], k, d) for name, (k, d)
                        in self.built.flex.springs().items()]
        self.wheel_nodes = {"rear": self.built.nodes["rear_wheel"].node,
                            "front": self.built.nodes["front_wheel"].node}
        self.wheel_radius = {"rear": self.built.geometry.rear_radius,
                             "front": self.built.geometry.front_radius}
        self.rear_frame_node = self.built.nodes["rear_frame"].node
        self.loads: list[Load] = []
        self.time = 0.0
        self.status = "running"
        self.status_reason = ""
        self._version = 0
        self._pose_cache: dict[Any, Any] = {}
        self._pose_version = -1
        self.chain = ChainPoses(self.skeleton)
        """Every body node's pose and world Jacobian from q in compiled calls
        (``chain_poses``; they stand in for DART's reads when ``chain.exact``)."""
        self._node_index = {name: record.node.getIndexInSkeleton()
                            for name, record in self.built.nodes.items()}
        self._wheel_rows = np.array([self._node_index[f"{w}_wheel"] for w in WHEELS],
                                    dtype=np.int64)
        self._wheel_radii = np.array([self.wheel_radius[w] for w in WHEELS])
        compiled_reads = (lambda: self._reads()[:2]) if self.chain.exact else None
        # The rolling rows need only the wheels' Jacobians: the whole compiled read pays
        # for itself where the jointed rider's body reads make it anyway.
        self.rolling = RollingContacts(self.skeleton, self.wheel_nodes, self.wheel_radius,
                                       self.road,
                                       compiled_reads if options.rider_joints else None)
        """The rolling contacts (in the constraints with ``contact="rolling"``; their rows
        also give a tyre plant's initial velocities)."""
        self.transmission: Transmission | None = None
        if self.built.has_crank:
            self.transmission = Transmission(self.n, self.dof["rear_hub"], self.dof["crank"],
                                             lambda: self.gear_ratio)
        self.body_reads: BodyReads | None = None
        """Every body node's pose and Jacobian read once a state, with the mass matrix from
        them (``body_reads``): for the jointed rider, whose rows read most nodes anyway."""
        self.rider: RiderConstraints | None = None
        if options.rider_joints:
            self.body_reads = BodyReads(self.skeleton, lambda: self._version,
                                        compiled_reads)
            self.rider = RiderConstraints(self, hold_lean=options.hold_lean)
        self.constraints: list[Constraint] = [c for c in (
            self.rolling if self.contact == "rolling" else None, self.transmission,
            RiderLoops(self.rider) if self.rider is not None else None) if c is not None]
        """The constraints both steppers solve, in their acceleration-level order."""
        self.dynamics = PlantDynamics(self.skeleton, self.springs, self.built.ball_dofs,
                                      self.constraints,
                                      RollingContacts.n_rows if self.contact == "rolling"
                                      else 0, self.body_reads)
        self.dynamics.positions, self.dynamics.velocities = self.positions, self.velocities
        self.integrator: FastStepper | AccurateStepper = build_stepper(
            self.stepper, self.dynamics, self.dt, self.rolling, self.rider, self.transmission)
        """The stepper object (``steppers.py``) named by ``stepper``."""
        self._tau = self.dynamics.tau
        self._wrenches = PendingWrenches(self._tau)
        """Body forces and wrenches of the coming step, summed per node (``forces``)."""
        self._joint_power = 0.0  # of this step's joint torques, at the step's start
        self._crank_angle = 0.0
        self._node_dofs: dict[str, NDArray[np.int64]] = {}
        self._world = dart.dynamics.Frame.World()
        self._contacts_cache: tuple[int, list[Any]] = (-1, [])
        self._values_cache: tuple[int, list[Any]] = (-1, [])
        self._road_rows: tuple[Any, Any] = (None, None)  # a course road and its polyline
        self.reset(speed=0.0)

    # ------------------------------------------------------------------ set-up
    @property
    def total_mass(self) -> float:
        """Mass of everything in the skeleton (kg)."""
        return float(self.skeleton.getMass())

    def set_gear_ratio(self, ratio: float) -> None:
        """Change the gear (rear-wheel per crank revolutions) from the next step on."""
        if not (math.isfinite(ratio) and ratio > 0.0):
            raise ModelError("gear ratio must be a positive number", field="gear_ratio",
                             value=ratio)
        self.gear_ratio = float(ratio)
        self.integrator.restart()

    def velocity_constraints(self) -> list[Constraint]:
        """The constraints that fix the initial velocities: the rolling contacts (also for a
        tyre plant: zero contact-point velocity) and the plant's others."""
        if self.contact == "rolling":
            return list(self.constraints)
        return [self.rolling] + list(self.constraints)

    def reset(self, *, speed: float, roll: float = 0.0, steer: float = 0.0,
              roll_rate: float = 0.0, steer_rate: float = 0.0,
              position: ArrayLike = (0.0, 0.0), heading: float = 0.0,
              flex: Mapping[str, float] | None = None,
              flex_rates: Mapping[str, float] | None = None) -> None:
        """Place the bicycle on the road and set a consistent state (``set_state``).

        The rear contact point goes to ``position`` (x, y) with the rear frame yawed to
        ``heading``, rolled by ``roll`` and the front frame steered by ``steer`` (rad, world
        sense); the pitch is solved so that the front wheel touches the road (the benchmark's
        dependent coordinate). The velocities solve the rolling constraints with the given
        roll and steer rates and forward ``speed`` (m/s) of the rear hub along the heading.
        ``flex`` and ``flex_rates`` give initial flex angles and rates by dof name
        (``frame_flex``, ``rear_wheel_flex``, ``front_wheel_flex``; default zero).
        """
        self.set_state(yaw=heading, roll=roll, steer=steer, roll_rate=roll_rate,
                       steer_rate=steer_rate, speed=speed, position=position, flex=flex,
                       flex_rates=flex_rates)

    def set_state(self, state: PlantState | None = None, *, yaw: float = 0.0,
                  roll: float = 0.0, steer: float = 0.0, roll_rate: float = 0.0,
                  steer_rate: float = 0.0, speed: float | None = None,
                  rear_wheel_rate: float | None = None, position: ArrayLike = (0.0, 0.0),
                  flex: Mapping[str, float] | None = None,
                  flex_rates: Mapping[str, float] | None = None) -> None:
        """Put the plant in a general state and start a run there (time 0, status running,
        no pending forces; the loads stay).

        With a ``PlantState`` (from ``state()``) the skeleton's positions and velocities and
        the time are restored exactly. Otherwise: the rear contact point at ``position``
        (x, y) on the road, the rear frame at ``yaw`` (heading), ``roll``, the ``steer`` angle
        (rad, world sense), and the dependent pitch solved so that the front wheel touches the
        road; the rates from ``roll_rate``, ``steer_rate`` and one of ``speed`` (m/s, the rear
        hub along the heading) or ``rear_wheel_rate`` (rad/s) with the non-holonomic rates
        (yaw, pitch, wheels, crank, hub velocity) solved (``initial_state``); ``flex`` and
        ``flex_rates`` by flex dof name (default zero). The jointed rider's loops are closed.
        """
        if state is not None:
            self._start(float(state.time))
            self.skeleton.setPositions(np.array(state.positions, dtype=float))
            self.skeleton.setVelocities(np.array(state.velocities, dtype=float))
            if not self.built.has_crank:
                self._crank_angle = float(state.coordinates["crank"])
            self._finish_placement()
            return
        if speed is None and rear_wheel_rate is None:
            raise ModelError("give the speed or the rear wheel rate", field="speed",
                             value=None)
        if speed is not None and rear_wheel_rate is not None:
            raise ModelError("give the speed or the rear wheel rate, not both", field="speed",
                             value=(speed, rear_wheel_rate))
        values = dict(speed=speed, rear_wheel_rate=rear_wheel_rate, roll=roll, steer=steer,
                      roll_rate=roll_rate, steer_rate=steer_rate, heading=yaw)
        for key, value in values.items():
            if value is None and key in ("speed", "rear_wheel_rate"):
                continue
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ModelError("initial value must be a finite number", field=key,
                                 value=value)
        if abs(roll) >= FALL_ROLL:
            raise ModelError(f"initial roll must be within +-{math.degrees(FALL_ROLL):.0f} deg",
                             field="roll", value=roll)
        x0, y0 = (float(v) for v in position)
        flex_angles = flex_values(self.dof, flex, "flex")
        rates = flex_values(self.dof, flex_rates, "flex_rates")
        self._start(0.0)
        place(self, x0, y0, float(yaw), float(roll), float(steer), flex_angles)
        if self.rider is not None:
            self.rider.close_loops()
        self.skeleton.setVelocities(consistent_velocities(
            self, roll_rate=float(roll_rate), steer_rate=float(steer_rate),
            speed=None if speed is None else float(speed),
            rear_wheel_rate=None if rear_wheel_rate is None else float(rear_wheel_rate),
            flex_rates=rates))
        self._finish_placement()

    def _start(self, time: float) -> None:
        self.time = time
        self.status = "running"
        self.status_reason = ""
        self._wrenches.clear()
        self._tau[:] = 0.0
        self._joint_power = 0.0
        self._crank_angle = 0.0
        self.integrator.reset()
        self._version += 1

    def _finish_placement(self) -> None:
        self._version += 1
        if self.contact == "rolling":
            self.dynamics.accelerations()

    def set_configuration(self, positions: ArrayLike, velocities: ArrayLike) -> None:
        """Set the skeleton's raw positions and velocities (DART's order, no consistency
        enforced: for linearisation about states the constraints do not hold); the time and
        status stay, the stepper restarts."""
        self.skeleton.setPositions(np.asarray(positions, dtype=float))
        self.skeleton.setVelocities(np.asarray(velocities, dtype=float))
        self.integrator.reset()
        self._version += 1

    # ------------------------------------------------------------------ loads and forces
    def add_load(self, load: Load) -> None:
        """Add a load (an object with ``apply(plant)``), called before every step.

        ``loads`` keeps the order they run in: by ``phase`` (``LOAD_PHASES``: forces, then
        contact, then meters), within a phase the order added."""
        if not callable(getattr(load, "apply", None)):
            raise ModelError("a load needs an apply(plant) method", field="load",
                             value=type(load).__name__)
        rank = LOAD_PHASES.index(load_phase(load))
        position = next((i for i, other in enumerate(self.loads)
                         if LOAD_PHASES.index(load_phase(other)) > rank), len(self.loads))
        self.loads.insert(position, load)

    def remove_load(self, load: Load) -> None:
        """Remove a load added with ``add_load`` (no error if it is not there)."""
        if load in self.loads:
            self.loads.remove(load)

    def remove_loads(self) -> None:
        """Remove every load, freed at once for a plant being replaced (freed with the
        self-referring plant by the cyclic collector they left ~0.6 MB a time-trial Reset)."""
        self.loads.clear()

    # ------------------------------------------------------------------ stepping
    def _diverge(self, reason: str) -> None:
        self.status = "diverged"
        self.status_reason = reason

    def _check_status(self) -> None:
        if not math.isfinite(sum(self.velocities().tolist())):
            self._diverge(f"the state became NaN or infinite at t = {self.time:.4f} s")
            return
        sin_roll = self._sin_roll()
        if abs(sin_roll) > SIN_FALL_ROLL:
            self.status = "fallen"
            self.status_reason = (f"|roll| passed {math.degrees(FALL_ROLL):.0f} deg at "
                                  f"t = {self.time:.3f} s")
            return
        if self.stepper == "fast" and self.contact == "rolling":
            drift = self.integrator.drift
            if drift > DRIFT_LIMIT:
                self._diverge(f"a wheel contact drifted by {drift:.3g} m at "
                              f"t = {self.time:.4f} s")
            return
        rolling = self.contact == "rolling"
        for wheel, row in zip(WHEELS, self.wheel_contact_array().tolist()):
            penetration = row[PENETRATION]
            if rolling:
                vx, vy, vz = row[VELOCITY:VELOCITY + 3]
                drift = max(abs(penetration), abs(vx), abs(vy), abs(vz))
                if drift > DRIFT_LIMIT:
                    self._diverge(f"{wheel} wheel contact drifted by {drift:.3g} "
                                  f"at t = {self.time:.4f} s")
                    return
            elif penetration > TYRE_PENETRATION_LIMIT:
                self._diverge(f"{wheel} wheel sank {penetration:.3f} m into "
                              f"the road at t = {self.time:.3f} s")
                return

    def _sin_roll(self) -> float:
        """sin(roll) from the positions alone (cheaper than DART's transform)."""
        x, y, z = self.positions()[0:3].tolist()
        return rotation_vector_sin_roll(x, y, z)

    def step(self, n: int = 1) -> None:
        """Advance ``n`` steps of ``dt`` (fewer if the bicycle falls or the run diverges).

        Before every step each load's ``apply(plant)`` runs, in the order of ``loads`` (see
        ``add_load``); its forces act for that step."""
        if self.status != "running":
            return
        crank_body = self.built.has_crank
        integrator = self.integrator
        with silenced_stderr(), np.errstate(all="ignore"):
            for _ in range(int(n)):
                for load in self.loads:
                    load.apply(self)
                crank_rate = 0.0 if crank_body else self.crank_rate
                self._wrenches.flush()
                try:
                    failure = integrator.step(self.time)
                    if failure is not None:
                        self._diverge(failure)
                except np.linalg.LinAlgError as error:
                    self._diverge(f"singular constraint system at t = {self.time:.4f} s "
                                  f"({error})")
                self._tau.fill(0.0)
                self._joint_power = 0.0
                self.time += self.dt
                self._version += 1
                if not crank_body:
                    self._crank_angle += 0.5 * self.dt * (crank_rate + self.crank_rate)
                if self.status == "running":
                    self._check_status()
                if self.status != "running":
                    break

    def step_driven(self, n: int, drive: Drive, reads: Callable[[], tuple] | None = None) -> None:
        """``step(n)`` with the generalised forces of every step from ``drive`` instead of
        the loads (a run loop's fused step of loads it knows: ``control.rig_step``), for a
        tyre plant without springs whose one constraint, if any, is the crank's transmission
        (stepped by the fast stepper's own solve, as ``step`` does): before each step
        ``drive(q, q', tau, joint_power, check)`` adds them to the pending ``tau`` and
        returns True, or returns False (with ``check``) when the state needs the status
        check (the plant's own ``_check_status`` then rules); after the last step ``drive(...,
        None)`` only tells whether the state needs it (if not, ``reads()`` seeds ``_reads``)."""
        if self.status != "running":
            return
        crank_body = self.built.has_crank
        skel, dt, tau = self.skeleton, self.dt, self._tau
        hub = self.dof["rear_hub"]
        integrator = self.integrator
        constrained = integrator.m != 0
        self._wrenches.flush()
        check = False
        crank_rate = 0.0
        with silenced_stderr(), np.errstate(all="ignore"):
            for _ in range(int(n)):
                q, qd = skel.getPositions(), skel.getVelocities()
                if check and not crank_body:
                    rate = float(qd[hub]) / self.gear_ratio
                    self._crank_angle += 0.5 * dt * (crank_rate + rate)
                if not drive(q, qd, tau, self._joint_power, check):
                    self._check_status()
                    if self.status != "running":
                        return
                    drive(q, qd, tau, self._joint_power, False)
                crank_rate = 0.0 if crank_body else float(qd[hub]) / self.gear_ratio
                if constrained:  # the transmission's row: the stepper's own solve
                    try:
                        integrator.step(self.time)
                    except np.linalg.LinAlgError as error:
                        self._diverge(f"singular constraint system at t = {self.time:.4f} s "
                                      f"({error})")
                else:
                    skel.setForces(tau)
                    skel.computeForwardDynamics()
                    skel.integrateVelocities(dt)
                    skel.integratePositions(dt)
                tau.fill(0.0)
                self._joint_power = 0.0
                self.time += dt
                self._version += 1
                if self.status != "running":
                    return
                check = True
            if not check:
                return
            q, qd = skel.getPositions(), skel.getVelocities()
            if not crank_body:
                rate = float(qd[hub]) / self.gear_ratio
                self._crank_angle += 0.5 * dt * (crank_rate + rate)
            if not drive(q, qd, tau, 0.0, None):
                self._check_status()
            elif reads is not None and self.chain.exact:
                self._step_cache().update(positions=q, velocities=qd, reads=reads())

    def contact_forces(self) -> dict[str, NDArray[np.float64]]:
        """Ground force on each wheel (N, world axes) from the rolling constraints (zero in tyre
        mode, where the tyre load applies them)."""
        self.integrator.update_contact_forces()
        return {wheel: np.array(force) for wheel, force in self.dynamics.contact_force.items()}


def build_plant(model: Model | str, options: PlantOptions | None = None, *,
                road: RoadSurface | None = None, **choices: Any) -> BicyclePlant:
    """A ``BicyclePlant`` for a model (or model name), at rest upright on the road.

    ``options`` (``PlantOptions``) or its names as keywords: ``contact``, ``stepper``, ``dt``;
    ``crank_joint=False`` fuses the crank into the rear frame (no transmission dof);
    ``lean_joint=True`` puts the rider's upper body on a ``lean`` joint (``build_skeleton``);
    ``rider_joints=True`` builds the jointed rider (legs on hip, knee and ankle joints closed
    on the pedals, upper body on the lean joint; ``workbench.plant.rider_loops``), and
    ``hold_lean=True`` then holds the lean at zero by a constraint row; with the rider jointed,
    ``hands_on_bar`` (default True) puts the arms on shoulder and elbow joints with the hands
    held on the handlebar (False: the arms welded to the trunk, leaning with it)."""
    if isinstance(model, str):
        model = load_model(model)
    return BicyclePlant(model, options, road=road, **choices)
