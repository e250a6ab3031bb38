"""The simulation facade the workbench loop drives: a plant, a scenario and the settings.

The GUI knows nothing of DART and keeps no physics of its own. It talks to ``Simulation``:
``apply(event)`` between steps, ``step(n)``, ``snapshot()`` for drawing. Each of its scenarios
is a library scenario (``workbench.scenario.library``: the step steer is the paper's
``PAPER_STEP_STEER``, the time trial the course ride) or the user's own (handed to
``workbench.serve``, ``workbench.gui.scenario_choice``), run by the one run loop
(``workbench.scenario.simulation.Simulation``, with ``workbench.plant.build_plant`` or an
injected factory of the same signature). ``Simulation`` rebuilds the run when a geometry
setting changes (keeping speed, position, heading, roll and steer; the user's scenario, a
script in time, re-runs from its start instead), and turns the plant's readouts into a
``Snapshot`` of plain arrays.

The settings (``workbench.gui.settings``), their sliders (``workbench.gui.slider_limits``) and
the menu (``workbench.gui.scenario_menu``) live in their own modules; the names other modules
import from here are listed in ``__all__``.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any, Callable

import numpy as np
from numpy.typing import NDArray

from ..core.errors import ModelError
from ..core.frames import steer_axis_world
from ..loads.timed import LateralPush
from ..model.bodies import RigidBody, benchmark_bodies
from ..model.edits import geometry_of, rider_mass_of, with_rider_mass
from ..model.files import Model
from ..model.geometry import adjust_geometry
from ..plant import build_plant
from ..reduced.martin_pointmass import RiderBike, SteadyWind
from ..reduced.martin_pointmass import simulate as pointmass_ride
from ..scenario.build import road_surface
from ..scenario.library import LAUNCH_ROLL_RATE
from ..scenario.parts import InitialState
from ..scenario.scenario import Scenario
from ..scenario.simulation import Simulation as Session
from .events import Event, Push, Reset, SetValue
from .rider_loads import RiderLoads
from .run_end import RunEnd
from .scenario_choice import (
    check_viewable,
    library_scenario,
    user_live_fields,
    user_run,
    user_settings,
)
from .scenario_menu import (
    AIR_AND_POWER_FIELDS,
    FREE_RIDE,
    LIVE_FIELDS,
    SCENARIOS,
    SELF_STABILITY,
    STEP_STEER,
    TIME_TRIAL,
    TYRE_SCENARIOS,
    USER_SCENARIO,
)
from .settings import MODEL_FIELDS, Settings
from .slider_limits import LIMITS, Limit
from .snapshot import Snapshot, format_duration

__all__ = ["FREE_RIDE", "LAUNCH_ROLL_RATE", "LIMITS", "LIVE_FIELDS", "MODEL_FIELDS",
           "SCENARIOS", "SELF_STABILITY", "STEP_STEER", "TIME_TRIAL", "TYRE_SCENARIOS",
           "USER_SCENARIO", "Limit", "PlantFactory", "RiderLoads", "Settings", "Simulation",
           "Snapshot", "adjusted_model", "format_duration", "model_bodies"]


def adjusted_model(model: Model, trail: float, head_angle_deg: float) -> Model:
    """``model`` with this trail and head angle (``workbench.model.geometry.adjust_geometry``)."""
    return adjust_geometry(model, trail=trail, head_angle_deg=head_angle_deg)


def model_bodies(model: Model) -> list[RigidBody]:
    """Every rigid body of the model in world axes: ``model.bodies`` where the model lists
    them, else the four benchmark bodies."""
    bodies = getattr(model, "bodies", None)
    return list(bodies) if bodies else benchmark_bodies(model.benchmark)


PlantFactory = Callable[..., Any]


class Simulation:
    """A plant for the current scenario and settings, with events applied between steps.

    ``user_scenario`` (a ``Scenario`` on ``model``, its own model resolved) adds "Your
    scenario" to the menu, selected at the start unless ``settings`` say otherwise; ModelError
    (naming the field) for one the page cannot run (``check_viewable``)."""

    def __init__(self, model: Model, *, settings: Settings | None = None, dt: float = 0.001,
                 plant_factory: PlantFactory | None = None,
                 on_model_change: Callable[[Model], None] = lambda model: None,
                 course: Any = None, user_scenario: Scenario | None = None) -> None:
        self.base_model = model
        self.course = course
        self.user_scenario = None if user_scenario is None else check_viewable(user_scenario)
        self.edited: set[str] = set()
        """The settings moved on the user's scenario (``scenario_choice.user_run``)."""
        self.prediction: tuple[tuple[float, ...], float] | None = None
        self.finished_time: float | None = None
        self.pending_model: Model | None = None
        self.pending_reset = False
        trail, head = geometry_of(model)
        self.settings = settings or Settings(
            trail=trail, head_angle_deg=head,
            rider_mass=rider_mass_of(model) or Settings.rider_mass)
        if settings is None and self.user_scenario is not None:
            self.settings = replace(user_settings(self.user_scenario, self.settings),
                                    scenario=USER_SCENARIO)
        self.base_dt = dt
        self.plant_factory = plant_factory or build_plant
        self.on_model_change = on_model_change
        self.model = model
        self.pushes: list[LateralPush] = []
        self.session: Session | None = None
        self.rider: RiderLoads | None = None
        self.road: Any = None
        """The run's road surface (``workbench.scenario.build.road_surface``)."""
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

    @property
    def scenarios(self) -> tuple[str, ...]:
        """The menu: "Your scenario" first when there is one, then the library's."""
        return SCENARIOS if self.user_scenario is None else (USER_SCENARIO,) + SCENARIOS

    @property
    def on_user_scenario(self) -> bool:
        """True while the user's own scenario is selected."""
        return self.settings.scenario == USER_SCENARIO and self.user_scenario is not None

    def scenario_for(self, model: Model, initial: InitialState | None = None) -> Scenario:
        """The scenario of the current settings on ``model``: the library's
        (``workbench.gui.scenario_choice.library_scenario``) or the user's with the moved
        sliders (``user_run``), launched as it says or in ``initial``."""
        if self.on_user_scenario:
            scenario = user_run(self.user_scenario, self.settings, model, self.edited)
            return scenario if initial is None else replace(scenario, initial=initial)
        scenario = library_scenario(self.settings, model, course=self.course,
                                    dt=self.base_dt)
        return scenario if initial is None else replace(scenario, initial=initial)

    def _build(self, model: Model, initial: InitialState | None = None) -> Any:
        """A run of the current scenario on ``model`` (``workbench.scenario.simulation``)."""
        if self.settings.scenario == TIME_TRIAL:
            self.prediction = None
        self.session = Session(self.scenario_for(model, initial),
                               plant_factory=self.plant_factory)
        rig = self.session.rig
        self.road = road_surface(rig.scenario, rig.course)
        riding = rig.tyres is not None or rig.power is not None
        self.rider = RiderLoads(rig, self.settings, self._carried_fields()) if riding else None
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

    def _carried_fields(self) -> tuple[str, ...]:
        """The air and power settings a run takes from the sliders: all of them on a library
        scenario, only the moved ones on the user's."""
        if self.on_user_scenario:
            return tuple(f for f in AIR_AND_POWER_FIELDS if f in self.edited)
        return AIR_AND_POWER_FIELDS

    @property
    def live_fields(self) -> tuple[str, ...]:
        """The settings the current scenario models (rider mass when there is a rider)."""
        rider = ("rider_mass",) if rider_mass_of(self.base_model) is not None else ()
        if self.on_user_scenario:
            return user_live_fields(self.user_scenario) + rider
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
        self-stability push), or at the course's start on a time trial.

        The new plant is built first and replaces the old one before the old run's end
        (fall, finish) is cleared: another thread reading ``running`` meanwhile sees the
        stopped old run or the new one, never the old plant as running again (a test read
        the fallen bicycle's trail as the new run's)."""
        self.pushes.clear()
        self.time_offset = 0.0
        self.distance = 0.0  # before the build: a planned power counts from it
        old, self.plant = self.plant, self._build(self.model)
        if old is not None:
            old.remove_loads()
        self.finished_time = None
        self.end.reset()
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
        old.remove_loads()
        self.model = model

    # -- events ---------------------------------------------------------------------------
    def apply(self, event: Event) -> None:
        """Apply one page event. A refused setting raises ModelError and changes nothing.

        A new model (geometry, rider mass) is made and checked at once, but the plant is
        rebuilt (or reset) only before the next step or snapshot (``flush``): a burst of
        slider moves costs one rebuild, not one each (a riding rebuild solves the balance
        controller's Riccati equations at every design speed)."""
        if isinstance(event, SetValue):
            settings = self.settings.with_value(event.field, event.value, self.scenarios)
            if settings.scenario == TIME_TRIAL and self.course is None:
                raise ModelError("the time trial needs a course (--course FILE)",
                                 field="scenario", value=TIME_TRIAL)
            if self.on_user_scenario and event.field != "scenario":
                self._edit_user_scenario(event)
            if event.field in MODEL_FIELDS:
                model = self._model_for(settings)
                self.on_model_change(model)
                self.pending_model = model
            self.settings = settings
            if event.field in ("scenario", "launch_speed"):
                self.pending_reset = True
            elif self.rider is not None:
                self.rider.update(settings, self._carried_fields())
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

    def _edit_user_scenario(self, event: SetValue) -> None:
        """Note a slider moved on the user's scenario; ModelError for one that does not apply
        to it. A new model re-runs it from its start (its pushes, power trace and wind
        profile are timed from there)."""
        if event.field not in self.live_fields:
            raise ModelError("does not apply to your scenario (its rider does not ride the "
                             "crank power against drag)" if event.field in
                             AIR_AND_POWER_FIELDS else "does not apply to your scenario",
                             field=event.field, value=event.value)
        self.edited.add(event.field)
        if event.field in MODEL_FIELDS:
            self.pending_reset = True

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
        if self.settings.scenario == TIME_TRIAL and self.session.status == "finished" or \
                self.on_user_scenario and not self.session.running and \
                self.plant.status == "running":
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
        pushes = [p for p in self.pushes + self.session.rig.pushes
                  if p.active(plant.time, plant.dt)]
        tyre_forces = self.rider.tyres.forces if self.rider and self.rider.tyres else {}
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
            pushing=bool(pushes), push_force=sum(p.force_n for p in pushes),
            road_height=float(self.road.height(*np.asarray(plant.position, dtype=float)[:2])),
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
