"""From a ``Scenario`` to a plant with its loads: the one place a rig is assembled.

``build(scenario)`` loads and edits the model, builds the plant (``workbench.plant.build_plant``,
or an injected factory of the same signature) on the road's surface, places it in its initial
state and adds the loads the scenario names, in this order (the plant runs loads with
``runs_last``, the tyres and meters, after the others):

- disturbances: pushes (``workbench.loads.timed.LateralPush``), steer and crank torques
  (``JointTorque``);
- contact: tyres (``workbench.loads.tyres.TyreContactLoad``, paper §6);
- air: drag with wind at the centre of pressure (``workbench.components.drag.AerodynamicLoad``,
  paper §5.3-5.4), when a rider rides;
- the rider: gear shifting (``workbench.components.drivetrain.GearShifting``), the crank power
  P / omega (``workbench.control.controllers.PowerInput``, paper §4.2-4.4) or a pedalling rider
  (fused ``workbench.loads.pedalling_rider.PedallingRider`` or jointed
  ``workbench.loads.jointed_pedalling.JointedPedalling``);
- the steering: balance (``BalanceController``, paper §3.5) or a path follower
  (``TurnFollower`` / ``PathFollower``, paper §5.1), wrapped by a step steer
  (``workbench.loads.step_steer.StepSteerLoad``, paper §6.5) when there is one;
- the upper-body lean (paper §4.3), a speed hold (``SpeedHold``) and corner braking
  (``workbench.control.braking.CornerBraking``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from ..components.drag import PAPER_AIR_DENSITY, PAPER_CDA, AerodynamicLoad
from ..components.drivetrain import GearShifting
from ..components.tyre import tyres_from_model_sections
from ..control.braking import GRAVITY, CornerBraking
from ..control.controllers import BalanceController, PathFollower, PowerInput, SpeedHold, Track
from ..control.turn_follower import TurnFollower
from ..core.errors import ModelError
from ..core.paths import PROJECT_DIR
from ..course.builders import bends_course, straight_track
from ..course.course_files import read_course
from ..loads.jointed_pedalling import JointedPedalling, LeanJointController
from ..loads.pedalling_rider import PedallingRider, UpperBodyLean, rider_drag
from ..loads.step_steer import StepSteerLoad
from ..loads.timed import JointTorque, LateralPush
from ..loads.tyres import TyreContactLoad
from ..model.edits import rider_mass_of, with_rider_mass, with_total_mass
from ..model.files import Model, load_model
from ..model.geometry import adjust_geometry
from ..plant import build_plant
from ..plant.road_surface import CourseRoad, FlatRoad
from .parts import (
    BendsRoadSpec,
    CourseRoadSpec,
    ModelChoice,
    StraightRoadSpec,
    TurnFollowing,
    TyreContact,
    kind_name,
)
from .scenario import Scenario

PlantFactory = Callable[..., Any]


@dataclass
class Rig:
    """A plant with the loads of its scenario attached, and handles on them for the
    recordings (None where the scenario has none)."""

    plant: Any
    model: Model
    scenario: Scenario
    tyres: TyreContactLoad | None = None
    aero: AerodynamicLoad | None = None
    power: PowerInput | None = None
    gears: GearShifting | None = None
    balance: BalanceController | None = None
    follower: Any = None
    steering: Any = None
    step_steer: StepSteerLoad | None = None
    pedalling: Any = None
    lean: Any = None
    track: Track | None = None
    course: Any = None
    pushes: list[LateralPush] = field(default_factory=list)
    extra: list[Any] = field(default_factory=list)

    @property
    def steer_torque(self) -> float:
        """The steering's steer torque of the last step (N m, world sign)."""
        if self.step_steer is not None:
            return self.step_steer.torque
        return float(self.balance.last_torque) if self.balance is not None else math.nan


def scenario_model(choice: ModelChoice, directory: Any = None) -> Model:
    """The model a scenario names, with its edits (see ``ModelChoice``)."""
    model = choice.loaded
    if model is None:
        relative = directory / choice.name if directory is not None else None
        model = load_model(relative if relative is not None and relative.suffix == ".toml"
                           and relative.is_file() else choice.name)
    current = rider_mass_of(model)
    if choice.rider_mass_kg is not None and current is not None and \
            not math.isclose(choice.rider_mass_kg, current, abs_tol=1e-9):
        model = with_rider_mass(model, choice.rider_mass_kg)
    if choice.total_mass_kg is not None:
        model = with_total_mass(model, choice.total_mass_kg)
    if choice.trail_m is not None or choice.head_angle_deg is not None:
        p = model.benchmark
        trail = float(p.c) if choice.trail_m is None else choice.trail_m
        head = 90.0 - math.degrees(p.lam) if choice.head_angle_deg is None \
            else choice.head_angle_deg
        if not (math.isclose(trail, float(p.c), abs_tol=1e-12) and
                math.isclose(head, 90.0 - math.degrees(p.lam), abs_tol=1e-9)):
            model = adjust_geometry(model, trail=trail, head_angle_deg=head)
    return model


def road_course(scenario: Scenario) -> Any:
    """The ``Course`` of a course or bends road (None for other roads)."""
    road = scenario.road
    if isinstance(road, BendsRoadSpec):
        return bends_course()
    if not isinstance(road, CourseRoadSpec):
        return None
    if road.file is None:
        return road.inline_course(scenario.source)
    candidates = [scenario.directory / road.file, PROJECT_DIR / road.file]
    path = next((c for c in candidates if c.is_file()), None)
    if path is None:
        raise ModelError("no such course file", source=scenario.source or None,
                         field="road.file", value=road.file)
    return read_course(path)


def road_surface(scenario: Scenario, course: Any) -> Any:
    """The plant's road surface: a course's height profile (a level course on a flat road:
    the same surface without the polyline search), a flat road for bends and straight roads,
    else the scenario's own surface."""
    road = scenario.road
    if course is not None:
        level = float(np.ptp(np.asarray(course.z, dtype=float))) < 1e-9
        start = road.start_m if isinstance(road, CourseRoadSpec) else 0.0
        return FlatRoad() if level and start == 0.0 else CourseRoad(course, origin_distance=start)
    return FlatRoad() if isinstance(road, StraightRoadSpec) else road


def air_of(model: Model, cda: float | None, rho: float | None) -> tuple[float, float]:
    """(rho kg/m^3, CdA m^2) of a ride: the given ones, else the model's ``[aero]`` table,
    else the paper's 1.22 and 0.37 (§5.3)."""
    table = dict(model.sections.get("aero", {}) or {})
    return (float(table.get("rho", PAPER_AIR_DENSITY)) if rho is None else float(rho),
            float(table.get("cda", PAPER_CDA)) if cda is None else float(cda))


def tyres_of(model: Model, contact: TyreContact, crr: float | None) -> tuple[Any, Any]:
    """(rear, front) ``TyreParameters``: the contact's, else the model's ``[tyres]``, with
    the contact's changes (``TyreContact.tyres``) and then the rolling resistance ``crr``
    where given."""
    rear, front = contact.tyres(*tyres_from_model_sections(model.sections,
                                                           source=model.source))
    if crr is not None:
        if not (math.isfinite(crr) and crr >= 0):
            raise ModelError("rolling resistance must be a non-negative number", field="crr",
                             value=crr)
        rear = rear.with_changes(rolling_resistance=crr)
        front = front.with_changes(rolling_resistance=crr)
    return rear, front


def build(scenario: Scenario, *, plant_factory: PlantFactory | None = None) -> Rig:
    """The plant of ``scenario`` in its initial state with its loads (module docstring)."""
    model = scenario_model(scenario.model, scenario.directory if scenario.source else None)
    course = road_course(scenario)
    surface = road_surface(scenario, course)
    tyre_mode = isinstance(scenario.contact, TyreContact)
    rider = scenario.rider
    options: dict[str, Any] = {"rider_joints": True} if rider.pedalling == "jointed" else {}
    factory = plant_factory or build_plant
    plant = factory(model, contact=kind_name(scenario.contact),
                    stepper=kind_name(scenario.stepper), dt=scenario.dt, road=surface,
                    **options)
    rig = Rig(plant=plant, model=model, scenario=scenario, course=course)
    initial = scenario.initial
    heading = initial.heading
    if heading is None:  # a ride starts along its line, a released bicycle along its road
        following = scenario.controllers.follower is not None
        heading = float(course.heading[0]) if course is not None and following else \
            float(getattr(surface, "start_heading", 0.0))
    plant.reset(speed=initial.speed, roll=initial.roll, steer=initial.steer,
                roll_rate=initial.roll_rate, steer_rate=initial.steer_rate,
                position=(initial.x, initial.y), heading=heading)
    _add_disturbances(rig)
    if tyre_mode:
        rear, front = tyres_of(model, scenario.contact, rider.crr)
        rig.tyres = TyreContactLoad(model, rear=rear, front=front)
    _add_rider(rig, heading)
    _add_steering(rig, heading)
    for load in (rig.tyres, rig.aero, rig.gears, rig.power, rig.pedalling, rig.steering,
                 rig.lean, *rig.extra):
        if load is not None:
            plant.add_load(load)
    return rig


def _add_disturbances(rig: Rig) -> None:
    d = rig.scenario.disturbances
    for push in d.pushes:
        load = LateralPush(push.force_n, push.start_s, push.duration_s, push.body,
                           at=push.at)
        rig.pushes.append(load)
        rig.plant.add_load(load)
    for joint, torque in (("steer", d.steer_torque), ("crank", d.crank_torque)):
        if torque:
            rig.plant.add_load(JointTorque(joint, torque))


def _add_rider(rig: Rig, heading: float) -> None:
    """Drag, gears and the drive of a scenario with a rider."""
    scenario, model = rig.scenario, rig.model
    rider = scenario.rider
    if not scenario.has_rider:
        return
    if rider.pedalling != "none":
        rig.aero = rider_drag(model)
        if rider.pedalling == "fused":
            rig.pedalling = PedallingRider(model, rider.power or 0.0)
            rig.lean = UpperBodyLean(model, enabled=rider.lean)
        else:
            rig.pedalling = JointedPedalling(model, rider.power or 0.0)
            rig.lean = LeanJointController(enabled=rider.lean)
        return
    rho, cda = air_of(model, rider.cda, scenario.environment.rho)
    rig.aero = AerodynamicLoad(rho=rho, cda=cda, wind=scenario.environment.wind)
    rig.gears = GearShifting() if rider.gears else None
    rig.power = PowerInput(rider.power if rider.power is not None else 0.0)
    if rider.lean:
        rig.lean = UpperBodyLean(model)


def _add_steering(rig: Rig, heading: float) -> None:
    """Balance, a path follower along the course or a straight line, a step steer, a speed
    hold and corner braking."""
    scenario, model = rig.scenario, rig.model
    controllers = scenario.controllers
    follower = controllers.follower
    if not (controllers.balance or follower is not None):
        if scenario.disturbances.step_steer is not None:
            raise ModelError("a step steer hands the steer back to a balance controller: "
                             "set controllers.balance = true", field="step_steer")
        return
    rig.balance = BalanceController(model.benchmark)
    rig.steering = rig.balance
    if follower is not None:
        rig.track = _track(rig, heading)
        if isinstance(follower, TurnFollowing):
            if rig.tyres is None:
                raise ModelError("the turn follower rides on tyres (contact = \"tyre\")",
                                 field="controllers.follower", value="turn")
            rig.follower = TurnFollower(model, (rig.tyres.parameters["rear"],
                                                rig.tyres.parameters["front"]), rig.track,
                                        rig.tyres, rig.balance,
                                        track_start_speed=scenario.initial.speed)
        else:
            rig.follower = PathFollower(rig.balance, rig.track)
        rig.steering = rig.follower
    step = scenario.disturbances.step_steer
    if step is not None:
        release = rig.balance if rig.steering is rig.balance else \
            BalanceController(model.benchmark)
        rig.step_steer = StepSteerLoad(rig.steering, release, start=step.start_s,
                                       angle=-math.radians(step.angle_deg), rise=step.rise_s,
                                       hold=step.hold_s)
        rig.steering = rig.step_steer
    rider = scenario.rider
    if rider.target_speed is not None:
        rig.extra.append(SpeedHold(rider.target_speed))
    elif rider.cornering_limit_g is not None and rig.track is not None and \
            rig.power is not None:
        rig.extra.append(CornerBraking(rig.track, rig.power,
                                       lateral_limit=rider.cornering_limit_g * GRAVITY))


def _track(rig: Rig, heading: float) -> Track:
    """The line a follower follows: the course's, or a straight one along the heading."""
    course = rig.course
    if course is not None:
        return Track(course, origin=(course.x[0], course.y[0]))
    road = rig.scenario.road
    length = road.length_m if isinstance(road, StraightRoadSpec) else None
    if length is None:
        length = rig.scenario.initial.speed * rig.scenario.time_limit * 3 + 100.0
    return Track(straight_track(length, heading))
