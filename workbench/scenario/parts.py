"""The parts of a ``Scenario``: frozen dataclasses, one per thing a run needs.

A scenario is data: which model (and its edits), where it starts, on which road, in which air,
what the rider does, which controllers steer, what disturbs it, how the ground pushes back,
how it is stepped and for how long. ``workbench.scenario.scenario.Scenario`` composes them and
is the same thing as a TOML file (``docs/scenarios.md``). Kinds are classes, not string flags:
a ``RollingContact`` or a ``TyreContact``, a ``FastStepping`` or an ``AccurateStepping``, a
``TurnFollowing``, an ``UprightFollowing`` or no follower; ``KIND_NAMES`` maps them onto the
TOML strings. SI units and radians inside; degrees only where a name says so.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field, fields
from typing import Any, Callable, Iterable, Mapping

from ..components.drag import Wind
from ..components.tyre import TyreParameters, tyre_parameters_from_mapping
from ..core.errors import ModelError
from ..course.course import DEFAULT_SMOOTHING_M, DEFAULT_SPACING_M, Course
from ..model.files import Model
from ..plant.road_surface import FlatRoad, SineRoad
from .series import check_same_length, checked_series

# -- model ------------------------------------------------------------------------------


@dataclass(frozen=True)
class ModelChoice:
    """The model by name or path (``workbench.model.files.load_model``), or a loaded
    ``Model``, with its edits: ``trail_m`` and ``head_angle_deg``
    (``workbench.model.geometry.adjust_geometry``), ``rider_mass_kg`` (the rider's segments
    scaled, ``workbench.model.edits.with_rider_mass``) and ``total_mass_kg`` (rear frame and
    rider scaled, ``workbench.model.edits.with_total_mass``), applied in that order: rider
    mass, total mass, geometry."""

    name: str = "benchmark"
    trail_m: float | None = None
    head_angle_deg: float | None = None
    rider_mass_kg: float | None = None
    total_mass_kg: float | None = None
    loaded: Model | None = field(default=None, compare=False, repr=False)


# -- initial state -----------------------------------------------------------------------


@dataclass(frozen=True)
class InitialState:
    """Where and how the run starts: forward speed of the rear hub (m/s), roll (rad,
    positive leaning right), steer (rad, positive turning left), their rates (rad/s), the
    heading (rad from +x; None: the road's or course's own start heading, else 0) and the
    rear contact's ground position ``x``, ``y`` (m)."""

    speed: float = 5.0
    roll: float = 0.0
    steer: float = 0.0
    roll_rate: float = 0.0
    steer_rate: float = 0.0
    heading: float | None = None
    x: float = 0.0
    y: float = 0.0


# -- road --------------------------------------------------------------------------------


@dataclass(frozen=True)
class CourseRoadSpec:
    """A course as the road: its height profile as the surface (a level course rides on a
    flat road), its line the path a follower follows; ``start_m`` is the course distance
    placed at the world origin. The course is one of:

    - ``file``: a course file (relative to the scenario file or the project;
      ``workbench.course.course_files.read_course``);
    - inline points: ``x_m``, ``y_m`` (east, north) with optional ``z_m`` (up; missing: flat)
      and optional ``distance_m`` (the track's own distance; missing: the horizontal length
      between the points), ``Course.from_track`` / ``Course.from_points``; or ``distance_m``
      with ``elevation_m`` alone, a straight course heading east (``Course.from_profile``);
      ``smoothing_m`` (elevation smoothing, None: the course default 15 m) and ``spacing_m``
      (resampling, None: 5 m);
    - ``course``: a ``workbench.course.course.Course`` in memory, whose resampled points
      become the inline points (``distance_m``, ``x_m``, ``y_m``, ``z_m``, ``smoothing_m`` 0,
      its ``spacing_m``), so that its scenario file rebuilds the same course.
    """

    file: str | None = None
    start_m: float = 0.0
    course: Any = field(default=None, compare=False, repr=False)
    distance_m: tuple[float, ...] | None = None
    x_m: tuple[float, ...] | None = None
    y_m: tuple[float, ...] | None = None
    z_m: tuple[float, ...] | None = None
    elevation_m: tuple[float, ...] | None = None
    smoothing_m: float | None = None
    spacing_m: float | None = None

    def __post_init__(self) -> None:
        given = [name for name in POINT_KEYS if getattr(self, name) is not None]
        if self.course is not None and not given:
            c = self.course
            for name, values in (("distance_m", c.distance), ("x_m", c.x), ("y_m", c.y),
                                 ("z_m", c.z)):
                object.__setattr__(self, name, tuple(float(v) for v in values))
            object.__setattr__(self, "smoothing_m", 0.0)
            object.__setattr__(self, "spacing_m", float(c.spacing))
            given = ["distance_m", "x_m", "y_m", "z_m"]
        if self.file is not None and given:
            raise ModelError("a course road is a file or inline points, not both",
                             field="road.file", value=self.file)
        if self.file is None and not given:
            raise ModelError("a course road needs file = PATH, inline points (x_m, y_m) or "
                             "a profile (distance_m, elevation_m)", field="road.file")
        if given:
            for name in given:
                object.__setattr__(self, name, tuple(float(v) for v in getattr(self, name)))
            track = self.x_m is not None or self.y_m is not None
            if track and (self.x_m is None or self.y_m is None or self.elevation_m is not None):
                raise ModelError("inline course points are x_m and y_m (with z_m and "
                                 "distance_m if wanted), or distance_m and elevation_m",
                                 field="road.x_m" if self.x_m is None else "road.y_m")
            if not track and (self.distance_m is None or self.elevation_m is None
                              or self.z_m is not None):
                raise ModelError("a course profile is distance_m and elevation_m",
                                 field="road.elevation_m" if self.distance_m is not None
                                 else "road.distance_m")
            check_same_length({f"road.{name}": getattr(self, name) for name in given})

    def inline_course(self, source: str = "") -> Course | None:
        """The ``Course`` of the inline points (the in-memory one if given; None for a
        file), resampled every ``spacing_m`` with elevation smoothing ``smoothing_m``."""
        if self.course is not None or self.file is not None:
            return self.course
        options = {"spacing": DEFAULT_SPACING_M if self.spacing_m is None else self.spacing_m,
                   "smoothing_m": DEFAULT_SMOOTHING_M if self.smoothing_m is None
                   else self.smoothing_m, "source": source, "name": "inline course"}
        if self.x_m is None:
            return Course.from_profile(self.distance_m, self.elevation_m, **options)
        z = self.z_m if self.z_m is not None else [0.0] * len(self.x_m)
        if self.distance_m is None:
            return Course.from_points(self.x_m, self.y_m, z, **options)
        return Course.from_track(self.distance_m, self.x_m, self.y_m, z, **options)


POINT_KEYS = ("distance_m", "x_m", "y_m", "z_m", "elevation_m")
"""The inline point arrays of a ``CourseRoadSpec``."""


@dataclass(frozen=True)
class BendsRoadSpec:
    """The flat 2 km test course of 30 m radius bends
    (``workbench.course.builders.bends_course``)."""


@dataclass(frozen=True)
class StraightRoadSpec:
    """A flat road with a straight line along the start heading for a follower to hold,
    ``length_m`` long (None: three times the distance the start speed covers in the run,
    plus 100 m)."""

    length_m: float | None = None


@dataclass(frozen=True)
class GradeRoad:
    """A constant gradient along +x: z = G x (``gradient`` G, rise over run)."""

    gradient: float = 0.0

    def height(self, x: float, y: float) -> float:
        """z = G x (m)."""
        return self.gradient * x

    def slope(self, x: float, y: float) -> tuple[float, float]:
        """(dz/dx, dz/dy) = (G, 0)."""
        return self.gradient, 0.0


Road = FlatRoad | SineRoad | GradeRoad | CourseRoadSpec | BendsRoadSpec | StraightRoadSpec
"""A scenario's road: the plant's ``FlatRoad`` and ``SineRoad`` surfaces and ``GradeRoad`` are
data and surface at once."""


# -- environment -------------------------------------------------------------------------


@dataclass(frozen=True)
class Environment:
    """The air: density ``rho`` (kg/m^3; None: the model's ``[aero]`` table or the paper's
    1.22) and the wind (``workbench.components.drag.Wind``: constant, or a profile in time or
    distance)."""

    rho: float | None = None
    wind: Wind = field(default_factory=Wind.constant)


# -- rider -------------------------------------------------------------------------------

PEDALLING = ("none", "fused", "jointed")
"""How the rider pedals: not at all (the crank torque of ``power``), the fused rider
(``workbench.loads.pedalling_rider.PedallingRider``) or the jointed one
(``workbench.plant.rider_joints.JointedPedalling``)."""


@dataclass(frozen=True)
class RiderPowerTrace:
    """The rider's power (W) against time from the start of the run (s): ``power_w`` at
    ``t_s``, linear between samples and held at the first and last value beyond the ends.
    ``file`` (with ``time_column`` and ``power_column`` for a CSV) is where the samples were
    read from (``workbench.scenario.trace_files``); a scenario file names the file rather than
    repeating its samples."""

    t_s: tuple[float, ...]
    power_w: tuple[float, ...]
    file: str | None = None
    time_column: str | None = None
    power_column: str | None = None

    def __post_init__(self) -> None:
        t = checked_series(self.t_s, key="power_trace.t_s", quantity="start_time_s",
                           increasing=True)
        p = checked_series(self.power_w, key="power_trace.power_w", quantity="power_w")
        check_same_length({"power_trace.t_s": t, "power_trace.power_w": p})
        object.__setattr__(self, "t_s", t)
        object.__setattr__(self, "power_w", p)

    def __call__(self, time: float, distance: float = 0.0) -> float:
        """P(t) in W (the crank power's and the pedalling rider's power of time; the
        distance is not used): linear interpolation between the samples."""
        t, p = self.t_s, self.power_w
        if time <= t[0]:
            return p[0]
        if time >= t[-1]:
            return p[-1]
        i = bisect.bisect_right(t, time) - 1
        return p[i] + (time - t[i]) / (t[i + 1] - t[i]) * (p[i + 1] - p[i])


@dataclass(frozen=True)
class RiderInputs:
    """What the rider does: ``power`` (W, constant, a ``RiderPowerTrace`` or any function of
    (time s, distance m); None for no drive), ``target_speed`` (m/s: a speed hold on top of
    the power),
    ``pedalling`` (one of ``PEDALLING``), ``lean`` (the upper-body lean of paper §4.3),
    ``cda`` (m^2; None: the model's or the paper's 0.37, or the rider's by posture when
    pedalling), ``crr`` (both tyres' rolling resistance; None: the model's), ``gears``
    (shift to keep the cadence in 85-95 rpm) and ``cornering_limit_g`` (brake before bends
    faster than this lateral acceleration; None: never)."""

    power: float | RiderPowerTrace | Callable[[float, float], float] | None = None
    target_speed: float | None = None
    pedalling: str = "none"
    lean: bool = False
    cda: float | None = None
    crr: float | None = None
    gears: bool = True
    cornering_limit_g: float | None = None


# -- controllers ---------------------------------------------------------------------------


@dataclass(frozen=True)
class TurnFollowing:
    """Follow the road's line with ``workbench.control.turn_follower.TurnFollower`` (LQR
    designs on the tyre plant about its steady turns, with curvature preview)."""


@dataclass(frozen=True)
class UprightFollowing:
    """Follow the road's line with ``workbench.control.controllers.PathFollower`` (designed
    on the upright Whipple model)."""


Follower = TurnFollowing | UprightFollowing | None


@dataclass(frozen=True)
class Controllers:
    """The rider's steering: the gain-scheduled LQR ``balance`` (paper §3.5) and a path
    ``follower`` (which balances too)."""

    balance: bool = False
    follower: Follower = None


# -- disturbances --------------------------------------------------------------------------


@dataclass(frozen=True)
class Push:
    """A horizontal push of ``force_n`` N perpendicular to the heading (positive to the
    left) at the centre of mass of ``body`` (or of the whole system with ``at =
    "system"``), for ``duration_s`` from ``start_s`` (``workbench.loads.timed.LateralPush``;
    paper §7.2: 10 N for 0.1 s at the rear frame)."""

    force_n: float
    start_s: float = 0.0
    duration_s: float = 0.1
    body: str = "rear_frame"
    at: str = "body"


@dataclass(frozen=True)
class StepSteer:
    """A step of the steer angle (``workbench.loads.step_steer``): from ``start_s`` the
    rider's arms take the steer to ``angle_deg`` to the right in ``rise_s``, hold it
    ``hold_s``, then a balance controller takes over."""

    start_s: float
    angle_deg: float
    rise_s: float
    hold_s: float


PAPER_STEP_STEER = StepSteer(start_s=1.0, angle_deg=4.0, rise_s=0.1, hold_s=0.0)
"""The step steer of the paper's §6.5, defined once (the steer-step experiment, the GUI):
4 deg to the right, reached in 0.1 s (the servo's rise that makes the front wheel's yaw
velocity peak at the paper's 112 deg/s) and not held (a held 4 deg steer capsizes the bicycle
outwards), 1 s after the start (the paper's 7.9 s on its own clock)."""


@dataclass(frozen=True)
class Disturbances:
    """What acts on the bicycle besides the rider: ``pushes``, a ``step_steer`` and steer and
    crank torques (N m) for the whole run."""

    pushes: tuple[Push, ...] = ()
    step_steer: StepSteer | None = None
    steer_torque: float = 0.0
    crank_torque: float = 0.0


# -- contact and stepping ------------------------------------------------------------------


@dataclass(frozen=True)
class RollingContact:
    """Wheels rolling without slip (holonomic and non-holonomic constraints)."""


TyreChanges = tuple[tuple[str, float | bool], ...]
"""Named ``TyreParameters`` fields and their values, sorted by name."""


@dataclass(frozen=True)
class TyreContact:
    """Tyres (``workbench.loads.tyres.TyreContactLoad``, paper §6): the model's ``[tyres]``,
    or the given (``rear``, ``front``) ``TyreParameters``, with ``changes`` to named fields
    of both and then ``rear_changes`` / ``front_changes`` of one (a mapping or (name, value)
    pairs; an unknown name is a ModelError listing the valid ones). Changes to a given tyre
    are folded into it."""

    rear: TyreParameters | None = None
    front: TyreParameters | None = None
    changes: TyreChanges = ()
    rear_changes: TyreChanges = ()
    front_changes: TyreChanges = ()

    def __post_init__(self) -> None:
        for name in ("changes", "rear_changes", "front_changes"):
            object.__setattr__(self, name, tyre_changes(getattr(self, name),
                                                        f"contact.{TYRE_TABLES[name]}"))
        for wheel in ("rear", "front"):
            given, own = getattr(self, wheel), getattr(self, f"{wheel}_changes")
            if given is not None and own:
                object.__setattr__(self, wheel, given.with_changes(**dict(own)))
                object.__setattr__(self, f"{wheel}_changes", ())

    def tyres(self, model_rear: TyreParameters, model_front: TyreParameters
              ) -> tuple[TyreParameters, TyreParameters]:
        """(rear, front): the given tyres (else the model's) with the changes applied."""
        rear = (self.rear or model_rear).with_changes(**dict(self.changes),
                                                      **dict(self.rear_changes))
        front = (self.front or model_front).with_changes(**dict(self.changes),
                                                         **dict(self.front_changes))
        return rear, front


TYRE_TABLES = {"changes": "tyre", "rear_changes": "rear", "front_changes": "front"}
"""The scenario file's ``[contact.*]`` table of each ``TyreContact`` change field."""

TYRE_FIELDS = tuple(f.name for f in fields(TyreParameters))
"""The names a tyre change may name."""


def tyre_changes(changes: Mapping[str, Any] | Iterable[tuple[str, Any]], key: str, *,
                 source: str | None = None) -> TyreChanges:
    """Checked tyre changes, sorted by name: each name a ``TyreParameters`` field, each value
    in its range (``workbench.components.tyre.tyre_parameters_from_mapping``)."""
    table = dict(changes.items() if isinstance(changes, Mapping) else changes)
    checked = tyre_parameters_from_mapping(table, source=source, prefix=key)
    return tuple(sorted((name, getattr(checked, name)) for name in table))


Contact = RollingContact | TyreContact


@dataclass(frozen=True)
class FastStepping:
    """The fast semi-implicit stepper of the plant."""


@dataclass(frozen=True)
class AccurateStepping:
    """The accurate (Runge-Kutta, constraint-projected) stepper of the plant."""


Stepping = FastStepping | AccurateStepping

KIND_NAMES: dict[type, str] = {
    RollingContact: "rolling", TyreContact: "tyre", FastStepping: "fast",
    AccurateStepping: "accurate", TurnFollowing: "turn", UprightFollowing: "upright",
    FlatRoad: "flat", SineRoad: "sine", CourseRoadSpec: "course", BendsRoadSpec: "bends",
    StraightRoadSpec: "straight", GradeRoad: "grade",
}
"""The TOML string of each kind."""

CONTACTS = {"rolling": RollingContact, "tyre": TyreContact}
STEPPERS = {"fast": FastStepping, "accurate": AccurateStepping}
FOLLOWERS = {"turn": TurnFollowing, "upright": UprightFollowing}


def kind_name(kind: Any) -> str:
    """The TOML string of a kind (``KIND_NAMES``)."""
    return KIND_NAMES[type(kind)]

