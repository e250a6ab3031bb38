"""Where the project's data folders are: ``models/``, ``courses/``, ``scenarios/``, ``static/``,
and the user's cache folder.

They sit beside the package (the design fixes them at the repository's top level); every module
that reads a shipped model, course, scenario or web asset finds it through here.
"""

from __future__ import annotations

import os
from pathlib import Path

PROJECT_DIR = Path(__file__).resolve().parents[2]
"""The repository's top folder (the one holding ``workbench/``)."""
MODELS_DIR = PROJECT_DIR / "models"
"""Where named parameter sets live."""
COURSES_DIR = PROJECT_DIR / "courses"
"""The repository's shipped courses."""
SCENARIOS_DIR = PROJECT_DIR / "scenarios"
"""The shipped scenario files."""
STATIC_DIR = PROJECT_DIR / "static"
"""Page title, logo, help text and lessons of the browser workbench."""


def user_cache_dir() -> Path | None:
    """The workbench's cache folder: ``$WORKBENCH_CACHE_DIR``, else
    ``$XDG_CACHE_HOME/workbench``, else ``~/.cache/workbench``; None when
    ``WORKBENCH_CACHE_DIR=off`` (keep nothing). Everything in it is safe to delete."""
    chosen = os.environ.get("WORKBENCH_CACHE_DIR")
    if chosen:
        return None if chosen.lower() == "off" else Path(chosen)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "workbench"
