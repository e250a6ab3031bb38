"""The package's one entry to numba: ``njit``, with the compiled kernels
(``@njit(cache=True)``) kept in a folder named by the code that compiles them.

numba checks a cached kernel only against its own source file: a kernel that calls one of
another module keeps its old machine code after that module changes (a stale jointed-rider
kernel read an old buffer layout and the plant diverged). So every kernel module imports
``njit`` from here, and the first import points numba (``numba.config.CACHE_DIR``, read
when a cached kernel is decorated) at ``<user cache>/numba/<fingerprint>``, the
fingerprint being the SHA-256 of every package module that compiles kernels (``njit`` in
its text): edit any of them and every kernel compiles afresh once (about a minute), edit
any other module and none does. A ``NUMBA_CACHE_DIR`` of the user's own is kept; the folders
are safe to delete; ``WORKBENCH_CACHE_DIR=off`` leaves numba's own default (the
``__pycache__`` folders beside the sources).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba
from numba import njit

from .paths import user_cache_dir

__all__ = ["kernel_fingerprint", "njit", "use_kernel_cache"]

PACKAGE_DIR = Path(__file__).resolve().parents[1]
"""The ``workbench`` package."""


def kernel_fingerprint(package: Path = PACKAGE_DIR) -> str:
    """SHA-256 (16 hex digits) of the path and text of every module of ``package`` that
    compiles numba kernels."""
    digest = hashlib.sha256()
    for path in sorted(package.rglob("*.py")):
        text = path.read_bytes()
        if b"njit" in text:
            digest.update(str(path.relative_to(package)).encode())
            digest.update(text)
    return digest.hexdigest()[:16]


def use_kernel_cache() -> Path | None:
    """Point numba's cache at this code's folder (module docstring); the folder, or None
    where numba's own setting stays (``NUMBA_CACHE_DIR`` given, the cache off or its folder
    not writable)."""
    root = user_cache_dir()
    if root is None or os.environ.get("NUMBA_CACHE_DIR"):
        return None
    folder = root / "numba" / kernel_fingerprint()
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    numba.config.CACHE_DIR = str(folder)
    return folder


use_kernel_cache()
