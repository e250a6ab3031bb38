"""Sharing and export: the current settings as a link that reopens the same set-up, the run
as CSV, and a screenshot of the 3D view.

viser's page does not tell the server its own address: the client opens its websocket on the
page's address with the query string cut off (viser 1.1.1, ``getDefaultServerFromUrl``). It
does take the websocket address from a ``?websocket=`` parameter, query string and all, and
the server sees that address's path in the websocket handshake. So the link is

    http://HOST:PORT/?websocket=ws%3A%2F%2FHOST%3APORT%2F%3Ftrail%3D0.1%26...

and on connect the server reads the handshake path of the tab (``handshake_path``) and
applies its settings (``settings_events``) before the simulation's first step. The same
query, ``?model=road59&scenario=...&trail=0.1&head_angle_deg=72&...``, is what
``settings_query`` writes: the Model menu's entry first (chosen on the menu when it is not
the page's, ``ModelMenu.choose``), then every setting, applied after the model's own.

viser 1.1.1 has no public way to that path: a ``ClientHandle`` offers ``client_id``,
``scene``, ``gui``, ``camera`` and ``local_storage``, none of which carries the tab's address
or request. So the one private read, ``ViserServer._websock_server._live_connections[id]
.request.path``, is isolated in ``handshake_path``, which raises ``HandshakeUnreadable``
naming what is missing (tests/gui/test_gui_teaching_rest.py fails on it if viser changes);
at run time the tab then gets no settings from its link and the share folder says links
cannot be applied.

In presenter mode (``--shared``) one simulation is every tab's: the first tab that connects
(the presenter's) applies its link's settings to it; a later tab's link is not applied (it
would move the simulation under the presenter) and that tab is told so in its own panel.
"""

from __future__ import annotations

import io
from collections.abc import Callable
from typing import Any
from urllib.parse import parse_qsl, quote, urlencode, urlsplit

import viser
from matplotlib.image import imsave

from ..core.errors import ModelError
from .events import SetValue
from .run_record import RunRecord
from .simulation import LIMITS, Settings

SHARED_FIELDS = ("scenario",) + tuple(LIMITS)
"""The settings a link carries, in the order they are applied (the scenario first)."""

MODEL_FIELD = "model"
"""The link's Model menu entry (``workbench.gui.model_menu``), applied before the settings."""

SCREENSHOT_MAX = (1080, 1920)
"""Largest screenshot (height, width in px); otherwise the size of the tab's 3D view (viser
asks for no more than the browser shows)."""


def settings_query(settings: Settings, model: str | None = None) -> str:
    """``model=...&scenario=...&trail=0.08&...``: the Model menu's entry (when given) and
    every shared setting, numbers as ``%g`` (SI units, degrees in the ``_deg`` fields)."""
    pairs = [] if model is None else [(MODEL_FIELD, model)]
    pairs += [("scenario", settings.scenario)]
    pairs += [(name, f"{float(getattr(settings, name)):.10g}") for name in LIMITS]
    return urlencode(pairs)


def split_model(query: str) -> tuple[str | None, str]:
    """(the query's Model menu entry or None, the query without it)."""
    pairs = parse_qsl(query.lstrip("?"), keep_blank_values=True)
    models = [value for name, value in pairs if name == MODEL_FIELD]
    return (models[-1] if models else None,
            urlencode([(name, value) for name, value in pairs if name != MODEL_FIELD]))


def settings_events(query: str, settings: Settings, *, every: bool = False) -> list[SetValue]:
    """The ``SetValue`` events that turn ``settings`` into the query's (only the fields that
    differ, or ``every`` field the query names: after a model change, which sets the
    geometry sliders to the new model's), checked first: ModelError naming the field for an
    unknown one or a value outside its slider's range, and then nothing is applied."""
    values = dict(parse_qsl(query.lstrip("?"), keep_blank_values=True))
    unknown = sorted(set(values) - set(SHARED_FIELDS))
    if unknown:
        raise ModelError(f"not a setting a link can carry (known: {', '.join(SHARED_FIELDS)})",
                         field=unknown[0], value=values[unknown[0]], source="link")
    checked = settings
    for name in SHARED_FIELDS:
        if name in values:
            checked = checked.with_value(name, values[name])
    return [SetValue(name, getattr(checked, name)) for name in SHARED_FIELDS
            if name in values and (every or getattr(checked, name) != getattr(settings, name))]


def share_link(page_url: str, settings: Settings, model: str | None = None) -> str:
    """The link to ``page_url`` (``http://host:port``) that reopens ``settings`` on the Model
    menu's entry ``model`` (None: the server's own bicycle)."""
    base = page_url.rstrip("/")
    socket = base.replace("https://", "wss://").replace("http://", "ws://")
    query = settings_query(settings, model)
    return f"{base}/?websocket={quote(f'{socket}/?{query}', safe='')}"


def link_query(link: str) -> str:
    """The settings query of a link: the one inside its ``websocket`` parameter if it has
    one (a ``share_link``), else its own query string."""
    query = urlsplit(link.strip()).query
    inner = dict(parse_qsl(query)).get("websocket")
    return urlsplit(inner).query if inner else query


class HandshakeUnreadable(RuntimeError):
    """viser no longer keeps the tab's websocket request where 1.1.1 does."""


HANDSHAKE_ATTRIBUTES = ("_websock_server", "_live_connections")
"""The private path to a tab's websocket connection in viser 1.1.1."""


def handshake_path(server: viser.ViserServer, client_id: int) -> str:
    """The websocket handshake path (with its query) of tab ``client_id``.

    viser 1.1.1 keeps each tab's ``websockets`` connection (whose ``request.path`` is the
    handshake path) in ``server._websock_server._live_connections`` and has no public
    accessor (module docstring). Read here and nowhere else, never written;
    ``HandshakeUnreadable`` naming the missing piece if a viser moves it."""
    holder: Any = server
    for name in HANDSHAKE_ATTRIBUTES:
        if not hasattr(holder, name):
            raise HandshakeUnreadable(f"viser {viser.__version__} has no {name} on "
                                      f"{type(holder).__name__}: a link's settings cannot be "
                                      "read from the tab's websocket handshake")
        holder = getattr(holder, name)
    connection = holder.get(client_id) if isinstance(holder, dict) else None
    request = getattr(connection, "request", None)
    path = getattr(request, "path", None)
    if not isinstance(path, str):
        raise HandshakeUnreadable(f"viser {viser.__version__}: tab {client_id}'s connection "
                                  "has no request.path")
    return path


PRESENTER_REFUSED = ("**Link not applied:** this is presenter mode, one simulation for every "
                     "tab; only the first tab's (the presenter's) link sets it up.")
"""What a later tab of presenter mode that came with a link is told, in its own panel."""

UNREADABLE = ("**Links cannot be applied** by this viser version (it does not let the server "
              "read a tab's address); the link still shows the settings.")


def png_bytes(image: Any) -> bytes:
    """An (H, W, 3 or 4) uint8 image as PNG."""
    out = io.BytesIO()
    imsave(out, image, format="png")
    return out.getvalue()


class Sharing:
    """The "Share and export" folder: the link, Download CSV, Screenshot. ``settings()``
    returns the simulation's current settings; ``post`` queues an event for it."""

    def __init__(self, gui: viser.GuiApi, record: RunRecord, *,
                 settings: Callable[[], Settings], post: Callable[[SetValue], None],
                 on_error: Callable[[str], None], order: float | None = None,
                 model_label: Callable[[], str | None] = lambda: None,
                 choose_model: Callable[[str], object | None] = lambda label: None) -> None:
        self.record = record
        self.settings = settings
        self.post = post
        self.model_label = model_label
        self.choose_model = choose_model
        self.on_error = on_error
        self.page_url = "http://127.0.0.1:8080"
        self.shown_settings: tuple[Settings, str | None] | None = None
        """The settings and Model menu entry the link shows."""
        self.downloads = 0
        self.server: viser.ViserServer | None = None
        self.presenter_tabs = 0
        """Tabs connected so far in presenter mode (the first one's link applies)."""
        self.refused_links = 0
        """Later presenter-mode tabs whose link was not applied."""
        self.folder = gui.add_folder("Share and export", order=order)
        with self.folder:
            self.link = gui.add_text("Link", "", hint="copy this link to reopen this set-up")
            self.csv_button = gui.add_button("Download CSV")
            self.screenshot_button = gui.add_button("Screenshot")
        self.csv_button.on_click(lambda event: self.send_csv(event.client))
        self.screenshot_button.on_click(lambda event: self.send_screenshot(event.client))
        self.link.on_update(lambda _: self._link_edited())

    def open(self, page_url: str, server: viser.ViserServer,
             tab: viser.ClientHandle | None) -> None:
        """The page's address (for the link), and where a link's settings come from: a tab's
        own session (``tab``) applies that tab's handshake query now; presenter mode
        (``tab`` None) applies the first tab's when it connects (module docstring)."""
        self.page_url = page_url
        self.server = server
        if tab is not None:
            self.apply_query(self._query_of(tab))
        else:
            server.on_client_connect(self._presenter_tab)

    def _query_of(self, tab: viser.ClientHandle) -> str:
        """The tab's link query; "" and a note in its panel if viser hides it."""
        try:
            return handshake_path(self.server, tab.client_id).partition("?")[2]
        except HandshakeUnreadable:
            with self.folder:
                tab.gui.add_markdown(UNREADABLE)
            return ""

    async def _presenter_tab(self, client: viser.ClientHandle) -> None:
        """Presenter mode, on viser's event loop: the first tab's link applies; a later tab
        that brought one is told why not, in its own panel."""
        query = self._query_of(client)
        first, self.presenter_tabs = self.presenter_tabs == 0, self.presenter_tabs + 1
        if first:
            self.apply_query(query)
        elif query:
            with self.folder:
                client.gui.add_markdown(PRESENTER_REFUSED)
            self.refused_links += 1

    def apply_query(self, query: str) -> bool:
        """Choose the query's model on the Model menu (if it names another one), then post
        its settings (False and the error said if any is refused, and then nothing is
        applied)."""
        label, rest = split_model(query)
        change = label is not None and label != self.model_label()
        try:
            events = settings_events(rest, self.settings(), every=change)
        except ModelError as error:
            self.on_error(str(error))
            return False
        if change and self.choose_model(label) is None:  # refused: the menu said why
            return False
        for event in events:
            self.post(event)
        return True

    def _link_edited(self) -> None:
        """A link pasted into the field: apply its settings if it is not the one shown."""
        value = self.link.value
        if self.shown_settings is not None and value == share_link(self.page_url,
                                                                   *self.shown_settings):
            return
        self.apply_query(link_query(value))

    def frame(self, settings: Settings) -> None:
        """Keep the link up to date (on viser's event loop; sent only when it changes)."""
        shown = (settings, self.model_label())
        if self.shown_settings is None or shown[0] is not self.shown_settings[0] or \
                shown[1] != self.shown_settings[1]:
            self.shown_settings = shown
            link = share_link(self.page_url, *shown)
            if self.link.value != link:
                self.link.value = link

    def send_csv(self, client: viser.ClientHandle | None) -> bool:
        """Send the run's CSV to the tab that asked."""
        if client is None:
            return False
        client.send_file_download("workbench_run.csv", self.record.to_csv(),
                                  save_immediately=True)
        self.downloads += 1
        return True

    def send_screenshot(self, client: viser.ClientHandle | None) -> bool:
        """Ask the tab for a render of its 3D view and send it back as a PNG download."""
        if client is None:
            return False
        height = min(int(client.camera.image_height), SCREENSHOT_MAX[0])
        width = min(int(client.camera.image_width), SCREENSHOT_MAX[1])
        try:
            image = client.get_render(height, width, transport_format="png", timeout=60.0)
        except (RuntimeError, TimeoutError) as error:
            self.on_error(f"screenshot failed: {error}")
            return False
        client.send_file_download("workbench_view.png", png_bytes(image),
                                  save_immediately=True)
        return True

