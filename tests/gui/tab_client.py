"""A websocket client that viser takes for a browser tab: it connects with viser's protocol,
sends the first camera message (viser counts a client as connected from then on) and records
the size of every message the server sends. Cheap enough to open many of at once, where
headless Chromium (SwiftShader rendering on the CPU) fits two or three tabs on two cores."""

from __future__ import annotations

import threading
import time

import msgspec.msgpack
import viser
import zstandard
from websockets.sync.client import connect

CAMERA = {"type": "ViewerCameraMessage", "wxyz": (1.0, 0.0, 0.0, 0.0),
          "position": (1.2, -3.2, 1.6), "fov": 1.0, "near": 0.01, "far": 100.0,
          "image_height": 480, "image_width": 640, "look_at": (0.6, 0.0, 0.6),
          "up_direction": (0.0, 0.0, 1.0)}


ZSTD_MAGIC = b"\x28\xb5\x2f\xfd"

LOG_TYPES_OVER = 16 * 1024
"""Messages larger than this (bytes on the wire) are also logged with their message types."""


def payload(data: bytes | str) -> bytes:
    """A message's msgpack payload. viser 1.1 frames a compressed message as its inner size
    and compressed size (8 bytes little-endian each), then one zstd frame."""
    raw = data if isinstance(data, bytes) else data.encode()
    if raw[16:20] == ZSTD_MAGIC:
        inner = int.from_bytes(raw[:8], "little")
        return zstandard.ZstdDecompressor().decompress(raw[16:], max_output_size=inner)
    return raw


def _binary_indices(value) -> list[int]:
    """The binary-buffer indices a serialised message refers to (viser's placeholders)."""
    if isinstance(value, dict):
        if "__binary_index" in value:
            return [int(value["__binary_index"])]
        return [i for v in value.values() for i in _binary_indices(v)]
    if isinstance(value, (list, tuple)):
        return [i for v in value for i in _binary_indices(v)]
    return []


def message_parts(data: bytes | str) -> tuple[tuple[str, int], ...]:
    """The messages in one websocket message, in order, as (type, bytes): viser sends a window
    of them (``{"messages": [...], "binaryBufferLengths": [...]}`` in the compressed msgpack,
    the binary arrays after it); a message's bytes are its msgpack (uncompressed) and its
    arrays. A GUI update's type names the fields it sets (``GuiUpdateMessage:data``)."""
    raw = data if isinstance(data, bytes) else data.encode()
    if raw[16:20] != ZSTD_MAGIC:
        return ()
    inner, compressed = (int.from_bytes(raw[i:i + 8], "little") for i in (0, 8))
    decoded = msgspec.msgpack.decode(zstandard.ZstdDecompressor().decompress(
        raw[16:16 + compressed], max_output_size=inner))
    lengths = decoded.get("binaryBufferLengths", ())
    parts = []
    for message in decoded.get("messages", ()):
        kind = str(message.get("type", "?"))
        if isinstance(message.get("updates"), dict):
            kind += ":" + ",".join(message["updates"])
        size = len(msgspec.msgpack.encode(message)) + sum(
            lengths[i] for i in _binary_indices(message) if i < len(lengths))
        parts.append((kind, size))
    return tuple(parts)


class TabClient:
    """One pretend tab on ``url`` (``http://host:port``); ``close()`` disconnects it.
    ``open_timeout``: seconds the websocket handshake may take."""

    def __init__(self, url: str, *, open_timeout: float = 10.0) -> None:
        self.sizes: list[tuple[float, int]] = []
        self.largest: list[tuple[float, int, tuple[tuple[str, int], ...]]] = []
        """(time, size, ``message_parts``) of each message over ``LOG_TYPES_OVER`` bytes."""
        self.texts: list[bytes] = []
        """Payloads of the messages under 64 KiB on the wire (panel text, decompressed)."""
        self._stop = threading.Event()
        self._socket = connect(url.replace("http://", "ws://"),
                               subprotocols=[f"viser-v{viser.__version__}"], max_size=None,
                               open_timeout=open_timeout)
        self._socket.send(msgspec.msgpack.encode(CAMERA))
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                data = self._socket.recv(timeout=0.2)
            except TimeoutError:
                continue
            except Exception:  # closed from either side
                return
            self.sizes.append((time.monotonic(), len(data)))
            if len(data) < 65536:
                self.texts.append(payload(data))
            if len(data) > LOG_TYPES_OVER:
                self.largest.append((time.monotonic(), len(data), message_parts(data)))

    def saw(self, text: str) -> bool:
        """True once a small message holding ``text`` (UTF-8) arrived."""
        needle = text.encode()
        return any(needle in message for message in list(self.texts))

    def received_since(self, since: float) -> list[int]:
        """Sizes (bytes) of the messages received after monotonic time ``since``."""
        return [size for when, size in list(self.sizes) if when >= since]

    def send(self, message: dict) -> None:
        """Send ``message`` (a dict with the message's "type") as the browser would."""
        self._socket.send(msgspec.msgpack.encode(message))

    def close(self) -> None:
        self._stop.set()
        self._socket.close()
        self._thread.join(2.0)
