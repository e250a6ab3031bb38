"""The simulation facade the workbench loop drives: a plant, a scenario and the settings.

The GUI knows nothing of DART and keeps no physics of its own. It talks to ``Simulation``:
``apply(event)`` between steps, ``step(n)``, ``snapshot()`` for drawing. Each of its scenarios
is a library scenario (``workbench.scenario.library``: the step steer is the paper's
``PAPER_STEP_STEER``, the time trial the course ride) run by the one run loop
(``workbench.scenario.simulation.Simulation``, with ``workbench.plant.build_plant`` or an
injected factory of the same signature). ``Simulation`` rebuilds the run when a geometry
setting changes (keeping speed, position, heading, roll and steer), and turns the plant's
readouts into a ``Snapshot`` of plain arrays.

Scenarios are listed in ``SCENARIOS`` only when the physics they need is importable, so the
menu never offers something that is not modelled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Callable

import numpy as np
from numpy.typing import NDArray

from ..components.drag import Wind
from ..core.errors import ModelError
from ..core.frames import steer_axis_world
from ..loads.timed import LateralPush
from ..model.bodies import RigidBody, benchmark_bodies
from ..model.edits import geometry_of, rider_mass_of, with_rider_mass
from ..model.files import Model
from ..model.geometry import adjust_geometry
from ..reduced.martin_pointmass import RiderBike, SteadyWind
from ..reduced.martin_pointmass import simulate as pointmass_ride
from ..scenario import library
from ..scenario.library import COURSE_DT, LAUNCH_ROLL_RATE
from ..scenario.parts import InitialState
from ..scenario.scenario import Scenario
from ..scenario.simulation import Simulation as Session
from .events import Event, Push, Reset, SetValue
from .run_end import RunEnd
from .snapshot import Snapshot, format_duration

SELF_STABILITY = "Self-stability"

MODEL_FIELDS = ("trail", "head_angle_deg", "rider_mass")
"""Settings that change the model: the plant is rebuilt keeping its state."""


@dataclass(frozen=True)
class Limit:
    """The range, step and unit of one setting, as its slider shows it."""

    low: float
    high: float
    step: float
    unit: str
    label: str


LIMITS: dict[str, Limit] = {
    "trail": Limit(-0.10, 0.20, 0.005, "m", "Trail (m)"),
    "head_angle_deg": Limit(60.0, 85.0, 0.5, "deg", "Head angle (deg)"),
    "launch_speed": Limit(0.5, 12.0, 0.1, "m/s", "Launch speed (m/s)"),
    "wind_speed": Limit(0.0, 20.0, 0.5, "m/s", "Wind speed (m/s)"),
    "wind_from_deg": Limit(0.0, 360.0, 5.0, "deg", "Wind from (deg)"),
    "power": Limit(0.0, 700.0, 5.0, "W", "Power (W)"),
    "rider_mass": Limit(40.0, 120.0, 1.0, "kg", "Rider mass (kg)"),
    "cda": Limit(0.15, 0.60, 0.005, "m^2", "CdA (m^2)"),
}
"""Slider ranges. Wind direction is where the wind blows from, clockwise from north."""


@dataclass(frozen=True)
class Settings:
    """Everything the user can set, in SI units except the labelled degrees."""

    scenario: str = SELF_STABILITY
    trail: float = 0.08
    head_angle_deg: float = 72.0
    launch_speed: float = 5.0
    wind_speed: float = 0.0
    wind_from_deg: float = 0.0
    power: float = 200.0
    rider_mass: float = 70.0
    cda: float = 0.37
    launch_roll_rate: float = LAUNCH_ROLL_RATE

    def with_value(self, name: str, value: Any) -> "Settings":
        """A copy with ``name`` set to ``value``; ModelError for an unknown field or a value
        outside its slider range (or not a finite number)."""
        if name == "scenario":
            if value not in SCENARIOS:
                raise ModelError(f"unknown scenario (available: {', '.join(SCENARIOS)})",
                                 field="scenario", value=value)
            return replace(self, scenario=str(value))
        if name not in LIMITS:
            raise ModelError("not a setting", field=name, value=value)
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise ModelError("must be a number", field=name, value=value) from None
        limit = LIMITS[name]
        if not math.isfinite(number) or not limit.low - 1e-9 <= number <= limit.high + 1e-9:
            raise ModelError(f"must be between {limit.low} and {limit.high} {limit.unit}",
                             field=name, value=value)
        return replace(self, **{name: number})


def adjusted_model(model: Model, trail: float, head_angle_deg: float) -> Model:
    """``model`` with this trail and head angle (``workbench.model.geometry.adjust_geometry``)."""
    return adjust_geometry(model, trail=trail, head_angle_deg=head_angle_deg)


def model_bodies(model: Model) -> list[RigidBody]:
    """Every rigid body of the model in world axes: ``model.bodies`` where the model lists
    them, else the four benchmark bodies."""
    bodies = getattr(model, "bodies", None)
    return list(bodies) if bodies else benchmark_bodies(model.benchmark)


PlantFactory = Callable[..., Any]


def default_plant_factory() -> PlantFactory:
    """``workbench.plant.build_plant``; ModelError if the plant package is not there."""
    try:
        from ..plant import build_plant
    except ImportError as error:
        raise ModelError(f"the multibody plant is not available ({error})",
                         field="plant") from None
    return build_plant


FREE_RIDE = "Free ride"
STEP_STEER = "Step steer"
TIME_TRIAL = "Time trial"

SCENARIOS: tuple[str, ...] = (SELF_STABILITY, STEP_STEER, TIME_TRIAL, FREE_RIDE)
"""Scenario menu: only scenarios whose physics is modelled."""

LIVE_FIELDS: dict[str, tuple[str, ...]] = {
    SELF_STABILITY: ("trail", "head_angle_deg", "launch_speed"),
    FREE_RIDE: ("trail", "head_angle_deg", "launch_speed", "wind_speed", "wind_from_deg",
                "power", "cda"),
    STEP_STEER: ("trail", "head_angle_deg", "launch_speed", "wind_speed", "wind_from_deg",
                 "power", "cda"),
    TIME_TRIAL: ("trail", "head_angle_deg", "launch_speed", "wind_speed", "wind_from_deg",
                 "power", "cda"),
}
"""Settings each scenario models (the others are shown disabled)."""

TYRE_SCENARIOS = (FREE_RIDE, STEP_STEER, TIME_TRIAL)
"""Scenarios on the tyre plant (slip-based tyre forces, paper §6) rather than rolling."""

class RiderLoads:
    """The riding scenarios' tyres, rider and air, as the run built them
    (``workbench.scenario.build``): the slip-based tyre forces (paper §6), the balance or
    path-following steer torque (paper §3.5), constant crank power (torque P / omega), the
    gears, and drag with a steady wind at the centre of pressure (F = 1/2 rho CdA |v_a| v_a,
    paper §5.3); ``update`` carries the sliders' power, CdA and wind over to them."""

    def __init__(self, rig: Any, settings: Settings) -> None:
        self.tyres, self.balance, self.steering = rig.tyres, rig.balance, rig.steering
        self.power, self.air, self.gears = rig.power, rig.aero, rig.gears
        self.update(settings)

    def update(self, settings: Settings) -> None:
        """Take the power, CdA and wind of ``settings`` from the next step on."""
        self.power.power = float(settings.power)
        self.air.cda = float(settings.cda)
        self.air.wind = Wind.constant(settings.wind_speed, settings.wind_from_deg)

    def readouts(self) -> dict[str, str]:
        """Gear, power delivered, air speed and drag, for the readout table."""
        return {"Gear": self.gears.gear, "Power": f"{self.power.last_power:.0f} W",
                "Air speed": f"{self.air.apparent_speed:.2f} m/s",
                "Drag": f"{float(np.linalg.norm(self.air.force)):.1f} N"}


class Simulation:
    """A plant for the current scenario and settings, with events applied between steps."""

    def __init__(self, model: Model, *, settings: Settings | None = None, dt: float = 0.001,
                 plant_factory: PlantFactory | None = None,
                 on_model_change: Callable[[Model], None] = lambda model: None,
                 course: Any = None) -> None:
        self.base_model = model
        self.course = course
        self.prediction: tuple[tuple[float, ...], float] | None = None
        self.finished_time: float | None = None
        self.pending_model: Model | None = None
        self.pending_reset = False
        trail, head = geometry_of(model)
        self.settings = settings or Settings(
            trail=trail, head_angle_deg=head,
            rider_mass=rider_mass_of(model) or Settings.rider_mass)
        self.base_dt = dt
        self.plant_factory = plant_factory or default_plant_factory()
        self.on_model_change = on_model_change
        self.model = model
        self.pushes: list[LateralPush] = []
        self.session: Session | None = None
        self.rider: RiderLoads | None = None
        self.time_offset = 0.0
        self.distance = 0.0
        self.end = RunEnd()
        self.model = self._model_for(self.settings)
        self.plant: Any = None
        self.reset()

    # -- building -------------------------------------------------------------------------
    def _model_for(self, settings: Settings) -> Model:
        """The base model with the settings' rider mass, trail and head angle.

        A new rider mass scales the rider's segments (``with_rider_mass``); then the geometry
        is adjusted (``adjusted_model``)."""
        model = self.base_model
        rider_mass = rider_mass_of(model)
        if rider_mass is not None and not math.isclose(settings.rider_mass, rider_mass,
                                                       abs_tol=1e-9):
            model = with_rider_mass(model, settings.rider_mass)
        trail, head = geometry_of(model)
        if math.isclose(settings.trail, trail, abs_tol=1e-12) and \
                math.isclose(settings.head_angle_deg, head, abs_tol=1e-9):
            return model
        return adjusted_model(model, settings.trail, settings.head_angle_deg)

    @property
    def dt(self) -> float:
        """The plant's time step (s): ``dt``, or the course ride's own on a time trial."""
        return float(self.plant.dt) if self.plant is not None else self.base_dt

    def scenario_for(self, model: Model, initial: InitialState | None = None) -> Scenario:
        """The library scenario (``workbench.scenario.library``) of the current settings on
        ``model``, launched at the launch speed (and roll rate) or in ``initial``."""
        settings = self.settings
        name = settings.scenario
        wind = Wind.constant(settings.wind_speed, settings.wind_from_deg)
        if name == TIME_TRIAL:
            if self.course is None:
                raise ModelError("the time trial needs a course (--course FILE)",
                                 field="scenario", value=TIME_TRIAL)
            scenario = library.time_trial(model, self.course, speed=settings.launch_speed,
                                          power=settings.power, cda=settings.cda, wind=wind,
                                          dt=max(self.base_dt, COURSE_DT))
        elif name == SELF_STABILITY:
            scenario = library.self_stability(model, speed=settings.launch_speed,
                                              roll_rate=settings.launch_roll_rate,
                                              dt=self.base_dt)
        else:
            ride = library.step_steer if name == STEP_STEER else library.free_ride
            scenario = ride(model, speed=settings.launch_speed, power=settings.power,
                            cda=settings.cda, wind=wind, roll_rate=settings.launch_roll_rate,
                            dt=self.base_dt)
        return scenario if initial is None else replace(scenario, initial=initial)

    def _build(self, model: Model, initial: InitialState | None = None) -> Any:
        """A run of the current scenario on ``model`` (``workbench.scenario.simulation``)."""
        if self.settings.scenario == TIME_TRIAL:
            self.prediction = None
        self.session = Session(self.scenario_for(model, initial),
                               plant_factory=self.plant_factory)
        rig = self.session.rig
        self.rider = RiderLoads(rig, self.settings) if rig.tyres is not None else None
        return self.session.plant

    def predicted_finish(self) -> float | None:
        """Point-mass finish time (s) of the course at the current power, CdA, wind and mass
        (Martin 1998, ``workbench.reduced.martin_pointmass.simulate``), cached until they change."""
        if self.course is None or self.settings.scenario != TIME_TRIAL:
            return None
        settings = self.settings
        key = (settings.power, settings.cda, settings.wind_speed, settings.wind_from_deg,
               settings.launch_speed, self.model.benchmark.total_mass)
        if self.prediction is None or self.prediction[0] != key:
            rider = RiderBike(mass=self.model.benchmark.total_mass, cda=settings.cda,
                              crr=0.004, rho=1.22)
            result = pointmass_ride(self.course, rider, float(settings.power),
                                    start_speed=settings.launch_speed,
                                    wind=SteadyWind(settings.wind_speed, settings.wind_from_deg))
            self.prediction = (key, result.time_s if result.finished else math.nan)
        return self.prediction[1]

    @property
    def live_fields(self) -> tuple[str, ...]:
        """The settings the current scenario models (rider mass when there is a rider)."""
        rider = ("rider_mass",) if rider_mass_of(self.base_model) is not None else ()
        return LIVE_FIELDS[self.settings.scenario] + rider

    @property
    def time(self) -> float:
        """Simulated seconds since the last reset (continuous across geometry rebuilds)."""
        return self.time_offset + float(self.plant.time)

    @property
    def running(self) -> bool:
        """True until the plant reports a fall or a blow-up, the steer passes its stop
        (``STEER_STOP``), or the ride finishes."""
        return self.plant.status == "running" and self.finished_time is None and \
            self.end.stopped is None

    @property
    def status(self) -> str:
        """``running``, ``fallen``, ``diverged`` or ``finished``."""
        if self.end.stopped is not None:
            return self.end.stopped[0]
        return "finished" if self.finished_time is not None and self.plant.status == \
            "running" else str(self.plant.status)

    @property
    def stop_time(self) -> float | None:
        """When the run fell or blew up (s, the run's clock); None while running."""
        return self.end.stop_time

    @property
    def bodies(self) -> list[RigidBody]:
        """The current model's rigid bodies in the reference configuration."""
        return model_bodies(self.model)

    def reset(self) -> None:
        """Launch the scenario: upright at ``launch_speed`` with ``launch_roll_rate`` (the
        self-stability push), or at the course's start on a time trial."""
        self.pushes.clear()
        self.time_offset = 0.0
        self.distance = 0.0
        self.finished_time = None
        self.end.reset()
        self.plant = self._build(self.model)
        self.on_model_change(self.model)

    def rebuild_keeping_state(self, model: Model) -> None:
        """Replace the run by one of ``model`` in the same speed, pose and rates."""
        old = self.plant
        x, y = (float(v) for v in np.asarray(old.position)[:2])
        initial = InitialState(speed=float(old.speed), roll=float(old.roll),
                               steer=float(old.steer), roll_rate=float(old.roll_rate),
                               steer_rate=float(old.steer_rate), heading=float(old.yaw),
                               x=x, y=y)
        elapsed = float(old.time)
        new = self._build(model, initial)
        self.time_offset += elapsed
        self.pushes = [replace(push, start_s=max(push.start_s - elapsed, 0.0),
                               duration_s=min(push.duration_s, end - elapsed))
                       for push in self.pushes
                       if (end := push.start_s + push.duration_s) > elapsed]
        for push in self.pushes:
            new.add_load(push)
        self.plant = new
        self.model = model

    # -- events ---------------------------------------------------------------------------
    def apply(self, event: Event) -> None:
        """Apply one page event. A refused setting raises ModelError and changes nothing.

        A new model (geometry, rider mass) is made and checked at once, but the plant is
        rebuilt (or reset) only before the next step or snapshot (``flush``): a burst of
        slider moves costs one rebuild, not one each (a riding rebuild solves the balance
        controller's Riccati equations at every design speed)."""
        if isinstance(event, SetValue):
            settings = self.settings.with_value(event.field, event.value)
            if settings.scenario == TIME_TRIAL and self.course is None:
                raise ModelError("the time trial needs a course (--course FILE)",
                                 field="scenario", value=TIME_TRIAL)
            if event.field in MODEL_FIELDS:
                model = self._model_for(settings)
                self.on_model_change(model)
                self.pending_model = model
            self.settings = settings
            if event.field in ("scenario", "launch_speed"):
                self.pending_reset = True
            elif self.rider is not None:
                self.rider.update(settings)
        elif isinstance(event, Reset):
            self.pending_reset = True
        elif isinstance(event, Push):
            self.flush()
            rear = next((b.name for b in self.bodies if b.group == "rear_frame"), "rear_frame")
            push = LateralPush(event.force, float(self.plant.time), event.duration, rear,
                               at="system")
            time, dt = self.plant.time, self.dt
            self.pushes = [p for p in self.pushes if p.active(time, dt)]
            self.pushes.append(push)
            self.plant.add_load(push)

    def flush(self) -> None:
        """Carry out a pending reset or rebuild (see ``apply``).

        A new model always becomes ``self.model``, so the next reset launches it whatever the
        state: a stopped (fallen, blown-up, finished) bicycle keeps its last pose until then,
        and a running one that cannot carry its state into the new geometry (ModelError, e.g.
        a pose the new plant refuses) keeps running the old plant until the next reset, with
        that said in the ModelError raised."""
        model, self.pending_model = self.pending_model, None
        if self.pending_reset:
            self.pending_reset = False
            if model is not None:
                self.model = model
            self.reset()
        elif model is not None:
            if not self.running:
                self.model = model
                return
            try:
                self.rebuild_keeping_state(model)
            except ModelError as error:
                self.model = model
                raise ModelError(f"the new bicycle starts at the next Reset ({error.problem})",
                                 field=error.field, value=error.value) from None

    # -- stepping and drawing -------------------------------------------------------------
    def step(self, n: int = 1) -> None:
        """Advance ``n`` steps of ``dt`` (fewer if the plant falls) in the one run loop,
        tracking the distance; on a course the ride stops at the finish line."""
        self.flush()
        if not self.running:
            return
        before = np.asarray(self.plant.position, dtype=float)[:2].copy()
        start = self.time
        self.session.step(n)
        moved = np.asarray(self.plant.position, dtype=float)[:2] - before
        self.distance += float(np.hypot(*moved))
        self.end.after_step(self.plant, self.time, moved, self.time - start)
        if self.settings.scenario == TIME_TRIAL and self.session.status == "finished":
            self.finished_time = self.time

    @property
    def course_length(self) -> float:
        """Length of the course (m), 0 without one."""
        return 0.0 if self.course is None else float(self.course.distance[-1])

    def snapshot(self) -> Snapshot:
        """The state to draw, read from the plant (see ``Snapshot``)."""
        self.flush()
        plant = self.plant
        poses = plant.body_poses()
        names = tuple(poses)
        positions = np.array([poses[name][0] for name in names], dtype=float)
        rotations = np.array([poses[name][1] for name in names], dtype=float)
        contacts = plant.wheel_contacts()
        ground = plant.contact_forces()
        points = np.array([c.point for c in contacts], dtype=float).reshape(-1, 3)
        forces = np.array([ground.get(c.wheel, np.zeros(3)) for c in contacts],
                          dtype=float).reshape(-1, 3)
        lateral = {c.wheel: float(ground.get(c.wheel, np.zeros(3)) @ c.lateral)
                   for c in contacts}
        camber = {c.wheel: float(c.camber) for c in contacts}
        slip = {"front": 0.0, "rear": 0.0}
        tyre_forces = self.rider.tyres.forces if self.rider else {}
        if tyre_forces:
            for k, c in enumerate(contacts):
                f = tyre_forces.get(c.wheel)
                if f is not None:
                    forces[k] = (f.lateral_force * c.lateral + f.vertical_force * c.normal
                                 + f.longitudinal_force * c.forward)
                    lateral[c.wheel] = float(f.lateral_force)
                    camber[c.wheel] = float(f.camber)
                    slip[c.wheel] = float(f.slip_angle)
        return Snapshot(
            time=self.time, status=self.status,
            reason=str(plant.status_reason or "") if self.end.stopped is None else
            self.end.stopped[2],
            body_names=names, body_positions=positions, body_rotations=rotations,
            centre_of_mass=np.asarray(plant.centre_of_mass(), dtype=float),
            steer_axis=self._steer_axis(poses), contact_points=points, contact_forces=forces,
            roll=float(plant.roll), steer=float(plant.steer), speed=self.end.forward_speed(plant),
            yaw=float(plant.yaw), position=np.asarray(plant.position, dtype=float).copy(),
            distance=self.distance,
            cadence_rpm=float(getattr(plant, "crank_rate", 0.0)) * 60.0 / (2 * math.pi),
            pushing=any(p.active(plant.time, plant.dt) for p in self.pushes),
            readouts=self._readouts(),
            stop_time=math.nan if self.end.stop_time is None else self.end.stop_time,
            lateral_force=(lateral.get("front", 0.0), lateral.get("rear", 0.0)),
            camber=(camber.get("front", 0.0), camber.get("rear", 0.0)),
            slip=(slip["front"], slip["rear"]))

    def _readouts(self) -> dict[str, str]:
        """Scenario readouts: the rider's loads, and on a course its progress and the
        point-mass prediction."""
        readouts = self.rider.readouts() if self.rider else {}
        finish = self.predicted_finish()
        if finish is not None:
            readouts["Course"] = f"{self.distance:.0f} of {self.course_length:.0f} m"
            readouts["Predicted finish (point mass)"] = format_duration(finish)
        if self.finished_time is not None:
            readouts["Finished in"] = format_duration(self.finished_time)
        return readouts

    def _steer_axis(self, poses: dict[str, tuple[Any, Any]]) -> NDArray[np.float64]:
        """Two world points on the steer axis: through the ground point at the wheelbase plus
        trail in the reference configuration, moved with the front frame."""
        p = self.model.benchmark
        axis = steer_axis_world(p.lam)
        base = np.array([p.w + p.c, 0.0, 0.0])
        reference = [base, base + axis * (1.0 / math.cos(p.lam))]
        front = next((b for b in self.bodies if b.group == "front_frame"), None)
        if front is None or front.name not in poses:
            return np.array(reference)
        com, rotation = (np.asarray(v, dtype=float) for v in poses[front.name])
        return np.array([com + rotation @ (point - front.com) for point in reference])
