"""BLAS held to one thread for small matrices (numpy's and scipy's OpenBLAS).

OpenBLAS splits a 30 x 30 Riccati solve's triangular solves and products over its threads
and lets them spin between calls: on the shared 2-core machine a turn-follower node's
Riccati solve (``scipy.linalg.solve_continuous_are``, 31 states) cost 34 ms of CPU on two
threads against 12 ms on one, a whole node design 0.27 against 0.19 s, with the same
result to the bit (each entry is computed the same way at these sizes). A run's own
steps and samples wake no second thread (their 3 x 3 solves are below OpenBLAS's
threshold: measured, the other threads' CPU time over 6000 Edge 810 steps is nil).
"""

from __future__ import annotations

import functools
from contextlib import AbstractContextManager
from typing import Any

from threadpoolctl import ThreadpoolController


@functools.cache
def _controller() -> ThreadpoolController:
    """The BLAS libraries loaded at the first use (numpy's and, once ``scipy.linalg`` is
    imported, scipy's), found once (about 30 ms)."""
    return ThreadpoolController()


def one_blas_thread() -> AbstractContextManager[Any]:
    """A context holding the loaded BLAS libraries to one thread (restored on exit)."""
    return _controller().limit(limits=1, user_api="blas")
