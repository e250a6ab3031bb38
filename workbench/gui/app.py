"""The browser workbench: a viser server whose tabs each get their own session (simulation,
scene, panel and plots: ``workbench.gui.session``), up to ``max_sessions`` at once
(``workbench.gui.sessions``); or, with ``shared``, one session every tab follows (presenter
mode). The model and course are loaded once; every write to a scene or panel runs on viser's
event loop through ``LoopWriter``.
"""

from __future__ import annotations

import base64
from dataclasses import dataclass

import viser
from viser.theme import TitlebarConfig, TitlebarImage

from ..core.paths import COURSES_DIR, STATIC_DIR
from ..course.course_files import read_course
from ..model.edits import geometry_of, rider_mass_of
from ..model.files import Model, load_model
from ..reduced.martin_pointmass import RiderBike
from ..reduced.martin_pointmass import simulate as pointmass_ride
from ..scenario.build import scenario_model
from ..scenario.library import LAUNCH_ROLL_RATE
from ..scenario.scenario import Scenario
from .binding import check_host, check_port
from .events import EventQueue
from .loop import SimulationLoop
from .loop_writer import LoopWriter
from .pacing_ride import PacedSimulation
from .scenario_choice import check_viewable, user_settings
from .scenario_menu import SCENARIOS, SELF_STABILITY, USER_SCENARIO
from .session import TITLE, Session, help_markdown
from .sessions import SessionManager, default_max_sessions
from .settings import Settings
from .simulation import PlantFactory, Simulation

DEFAULT_COURSE = COURSES_DIR / \
    "undulating_2_5_mile.csv"
"""The time trial's course: 2.5 undulating miles like the paper's field test (synthetic)."""

__all__ = ["DEFAULT_COURSE", "TITLE", "Workbench", "WorkbenchOptions", "help_markdown",
           "logo_data_url"]


def logo_data_url() -> str | None:
    """``static/logo.svg`` as a data URL, so the page fetches nothing from any other host."""
    path = STATIC_DIR / "logo.svg"
    if not path.is_file():
        return None
    return "data:image/svg+xml;base64," + base64.b64encode(path.read_bytes()).decode("ascii")


@dataclass(frozen=True)
class WorkbenchOptions:
    """How to start the workbench (``workbench serve`` flags)."""

    host: str = "127.0.0.1"
    port: int = 8080
    model: str = "road59"
    course: str | None = str(DEFAULT_COURSE)
    scenario: str = SELF_STABILITY
    publish_rate: float = 30.0
    speed_factor: float = 1.0
    paused: bool = False
    launch_roll_rate: float = LAUNCH_ROLL_RATE
    shared: bool = False
    max_sessions: int | None = None
    """Concurrent simulations (None: ``default_max_sessions()``, from the core count)."""


class Workbench:
    """A running workbench: ``start()``, ``url``, ``stop()``. The host and port are checked
    (``workbench.gui.binding``) and the model and course loaded before the server starts, so
    that a bad one is a ``ModelError``, not a server thread that never comes up."""

    def __init__(self, options: WorkbenchOptions = WorkbenchOptions(), *,
                 model: Model | None = None, plant_factory: PlantFactory | None = None,
                 scenario: Scenario | None = None) -> None:
        self.options = options
        self.host = check_host(options.host, field="host")
        check_port(options.port, field="port")
        self.user_scenario = None if scenario is None else check_viewable(scenario)
        """The user's own scenario (``workbench.serve(scenario)``): "Your scenario" on the
        menu, on its own model."""
        if scenario is not None:
            model = scenario_model(scenario.model, scenario.directory if scenario.source
                                   else None)
        base_model = model or load_model(options.model)
        course = None
        if options.course:
            course = read_course(options.course)
        trail, head = geometry_of(base_model)
        settings = Settings(trail=trail, head_angle_deg=head,
                            rider_mass=rider_mass_of(base_model) or Settings.rider_mass,
                            launch_roll_rate=options.launch_roll_rate)
        menu = SCENARIOS
        if scenario is not None:
            settings = user_settings(scenario, settings)
            menu = (USER_SCENARIO,) + SCENARIOS
        settings = settings.with_value("scenario", options.scenario, menu)
        self.base_model = base_model
        self.course = course
        self.settings = settings
        self.plant_factory = plant_factory
        self._pointmass_loaded = False
        self.server = viser.ViserServer(host=self.host, port=options.port, label=TITLE,
                                        verbose=False)
        self.write = LoopWriter(self.server)
        self._configure_theme()
        self.server.initial_camera.position = (1.2, -3.2, 1.6)
        self.server.initial_camera.look_at = (0.6, 0.0, 0.6)
        self.max_sessions = options.max_sessions or default_max_sessions()
        self.shared: Session | None = None
        self.sessions: SessionManager | None = None
        if options.shared:
            self.shared = self._session(self.server, self.make_simulation())
        else:
            self.sessions = SessionManager(self.server, self.make_simulation, self._session,
                                           max_sessions=self.max_sessions)

    def make_simulation(self) -> Simulation:
        """A fresh simulation of the loaded model, course and starting settings, with the time
        trial's pacing choice (``workbench.gui.pacing_ride``).

        The first one (the spare ``SessionManager`` builds before any tab connects) also
        rides the course once on the point-mass model: its first ride in a process imports
        numba and compiles the kernel (about 100 MB and 1 s), which belongs to the start, not
        to a visitor's first time trial (the soak counted it as 100 MB of growth)."""
        simulation = PacedSimulation(self.base_model, settings=self.settings,
                                     plant_factory=self.plant_factory, course=self.course,
                                     user_scenario=self.user_scenario)
        if self.course is not None and not self._pointmass_loaded:
            pointmass_ride(self.course, RiderBike(mass=self.base_model.benchmark.total_mass,
                                                  cda=Settings.cda, crr=0.004), Settings.power)
            self._pointmass_loaded = True
        return simulation

    def _session(self, target: viser.ViserServer | viser.ClientHandle,
                 simulation: Simulation) -> Session:
        """A session drawn into ``target``: a tab's with its plots deferred (the manager
        builds them once the panel and the bicycle are sent), presenter mode's whole."""
        options = self.options
        tab = target if isinstance(target, viser.ClientHandle) else None
        return Session(target, simulation,
                       write=self.write if tab is None else self.write.for_client(tab),
                       publish_rate=options.publish_rate, speed_factor=options.speed_factor,
                       paused=options.paused, load_note=self._load_note,
                       defer_plots=tab is not None,
                       on_built=lambda session: session.views.sharing.open(self.url, self.server,
                                                                           tab))

    def _load_note(self) -> str:
        return "presenter mode" if self.sessions is None else self.sessions.load_note()

    # -- presenter mode: the one shared session -------------------------------------------
    def _the_shared(self) -> Session:
        if self.shared is None:
            raise AttributeError("one simulation per tab: see Workbench.sessions")
        return self.shared

    @property
    def simulation(self) -> Simulation:
        """The shared simulation (presenter mode only)."""
        return self._the_shared().simulation

    @property
    def loop(self) -> SimulationLoop:
        """The shared session's loop (presenter mode only)."""
        return self._the_shared().loop

    @property
    def events(self) -> EventQueue:
        """The shared session's event queue (presenter mode only)."""
        return self._the_shared().events

    # -- life cycle -----------------------------------------------------------------------
    @property
    def port(self) -> int:
        """The port actually bound (viser moves on if the asked one is busy)."""
        return int(self.server.get_port())

    @property
    def url(self) -> str:
        """Where to open the workbench."""
        return f"http://{self.host}:{self.port}"

    def start(self) -> "Workbench":
        """Start the shared session's loop (tabs' sessions start when they connect)."""
        if self.shared is not None:
            self.shared.start()
        return self

    def stop(self) -> None:
        """Stop every session and the server (frees the port)."""
        if self.shared is not None:
            self.shared.stop()
        if self.sessions is not None:
            self.sessions.stop()
        self.server.stop()

    # -- the page -----------------------------------------------------------------------
    def _configure_theme(self) -> None:
        logo = logo_data_url()
        titlebar = TitlebarConfig(buttons=None, image=None if logo is None else TitlebarImage(
            image_url_light=logo, image_url_dark=None, image_alt=TITLE, href=None))
        self.server.gui.configure_theme(titlebar_content=titlebar, control_width="large",
                                        show_share_button=False, brand_color=(200, 60, 50))
