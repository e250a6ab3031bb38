"""The turn follower's node designs kept on disk between runs (``TurnFollower.design``).

A node's design (trim, linearisation, Riccati and preview: 0.1-0.3 s) depends only on the
bicycle, its tyres, the LQR weights, the preview times and the node grid (the follower's
design key) and on the code and libraries that compute it; a ride of a long course designs
about 55 nodes, the same every ride. They are kept one file a node,
``<cache>/turn_designs/<key>/<i>-<j>.npz`` (numpy's own format, no pickle), where the key
is the SHA-256 of the design key, every ``.py`` file of the ``workbench`` package and the
versions of Python, numpy, scipy and dartpy: any change to any of them is another folder.
``<cache>`` is ``$WORKBENCH_CACHE_DIR``, else ``$XDG_CACHE_HOME/workbench``, else
``~/.cache/workbench``; ``WORKBENCH_CACHE_DIR=off`` keeps nothing. The folder is safe to
delete at any time: a missing, partial or unreadable file is designed again (files are
written to a temporary name and renamed, so a reader never sees half of one).
"""

from __future__ import annotations

import functools
import hashlib
import os
import platform
import tempfile
import zipfile
from pathlib import Path
from typing import Any

import dartpy
import numpy as np
import scipy

from ..core.paths import user_cache_dir
from ..linearisation.steady_turn import SteadyTurn

PACKAGE_DIR = Path(__file__).resolve().parents[1]
"""The ``workbench`` package, whose sources are part of every key."""
TURN_FIELDS = ("speed", "curvature", "steer_torque", "hub_torque", "yaw_rate",
               "heading_error")
"""``SteadyTurn``'s float fields (its ``state`` is an array of its own)."""
MISSING = object()
"""What ``load`` returns for a node not on disk."""


@functools.cache
def code_fingerprint() -> str:
    """SHA-256 of every ``.py`` file of the package (by path and content) and the library
    versions the designs are computed with (read once a process, about 20 ms)."""
    digest = hashlib.sha256()
    for path in sorted(PACKAGE_DIR.rglob("*.py")):
        digest.update(str(path.relative_to(PACKAGE_DIR)).encode())
        digest.update(path.read_bytes())
    versions = (platform.python_version(), np.__version__, scipy.__version__,
                getattr(dartpy, "__version__", "?"))
    digest.update(repr(versions).encode())
    return digest.hexdigest()


class DesignStore:
    """The node designs of one design key on disk (module docstring); ``folder`` None
    keeps nothing."""

    def __init__(self, design_key: str | None) -> None:
        root = user_cache_dir()
        self.folder: Path | None = None
        if design_key is not None and root is not None:
            key = hashlib.sha256(f"{design_key}:{code_fingerprint()}".encode()).hexdigest()
            self.folder = root / "turn_designs" / key

    def _path(self, i: int, j: int) -> Path | None:
        return None if self.folder is None else self.folder / f"{i}-{j}.npz"

    def load(self, i: int, j: int) -> Any:
        """The stored design of node (i, j) as the fields of a ``TurnDesign`` (a dict), None
        for a node stored as having no design, or ``MISSING``."""
        path = self._path(i, j)
        if path is None or not path.is_file():
            return MISSING
        try:
            with np.load(path, allow_pickle=False) as data:
                if bool(data["none"]):
                    return None
                values = data["turn"].tolist()
                turn = SteadyTurn(state=data["state"].copy(),
                                  **dict(zip(TURN_FIELDS, values)))
                return {"gain": data["gain"].copy(), "trim": data["trim"].copy(),
                        "torque": float(data["torque"]), "preview": data["preview"].copy(),
                        "turn": turn}
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
            return MISSING  # partial or unreadable: designed again

    def save(self, i: int, j: int, design: Any) -> None:
        """Store node (i, j)'s design (a ``TurnDesign`` or None); nothing if the folder
        cannot be written."""
        path = self._path(i, j)
        if path is None:
            return
        if design is None:
            arrays: dict[str, Any] = {"none": np.array(True)}
        else:
            turn = design.turn
            arrays = {"none": np.array(False), "gain": design.gain, "trim": design.trim,
                      "torque": np.array(design.torque), "preview": design.preview,
                      "state": turn.state,
                      "turn": np.array([float(getattr(turn, f)) for f in TURN_FIELDS])}
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            handle, temporary = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        except OSError:
            return  # a read-only disk: the design is kept in the process only
        try:
            with os.fdopen(handle, "wb") as file:
                np.savez(file, **arrays)
            os.replace(temporary, path)
        except OSError:  # a full disk: no half file left behind
            Path(temporary).unlink(missing_ok=True)
