"""numba's compiled kernels cached in a folder named by the kernel modules' text
(``workbench.core.kernel_cache``): numba checks a cached kernel only against its own file,
so a kernel calling an edited module elsewhere kept its old machine code."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from workbench.core.kernel_cache import kernel_fingerprint

REPO = Path(__file__).resolve().parents[2]


def test_the_fingerprint_follows_the_kernel_modules_only(tmp_path: Path) -> None:
    kernels = tmp_path / "kernels.py"
    other = tmp_path / "other.py"
    kernels.write_text("from numba import njit\n\n@njit(cache=True)\ndef f(x):\n    return x\n")
    other.write_text("VALUE = 1\n")
    first = kernel_fingerprint(tmp_path)
    other.write_text("VALUE = 2\n")
    assert kernel_fingerprint(tmp_path) == first
    kernels.write_text(kernels.read_text().replace("return x", "return x + 1"))
    assert kernel_fingerprint(tmp_path) != first


def run_python(code: str, **env: str) -> str:
    environment = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    environment.update(env, PYTHONPATH=str(REPO))
    return subprocess.run([sys.executable, "-c", code], env=environment, check=True,
                          capture_output=True, text=True, timeout=120).stdout.strip()


def test_the_compiled_kernels_go_to_the_fingerprinted_folder(tmp_path: Path) -> None:
    code = ("import numba, numpy as np\n"
            "from workbench.control.track_search import nearest_segment\n"
            "xs = np.array([0.0, 1.0]); ys = np.zeros(2)\n"
            "nearest_segment(0.5, 1.0, xs, ys, np.diff(xs), np.diff(ys), np.ones(1), 0, 0)\n"
            "print(numba.config.CACHE_DIR)")
    folder = Path(run_python(code, WORKBENCH_CACHE_DIR=str(tmp_path)))
    assert folder == tmp_path / "numba" / kernel_fingerprint()
    assert any(folder.rglob("*nearest_segment*.nbi"))


def test_a_given_numba_cache_folder_or_the_cache_off_is_left_alone(tmp_path: Path) -> None:
    given = str(tmp_path / "mine")
    code = ("import numba, workbench.core.kernel_cache\n"
            "print(numba.config.CACHE_DIR or 'numba default')")
    assert run_python(code, NUMBA_CACHE_DIR=given) == given
    assert run_python(code, WORKBENCH_CACHE_DIR="off") == "numba default"


def test_every_kernel_module_takes_njit_from_the_kernel_cache() -> None:
    """No module imports numba's njit itself (its kernels would miss the cache folder)."""
    package = REPO / "workbench"
    offenders = [str(path.relative_to(package)) for path in package.rglob("*.py")
                 if "from numba import njit" in path.read_text()
                 and path.name != "kernel_cache.py"]
    assert offenders == []
