"""Small dense linear algebra on one BLAS thread (threadpoolctl), scoped to the work.

The integrator, the exact reference and the theorem campaigns multiply and factor matrices of size 2 to 24,
thousands of times.  OpenBLAS's default threads buy nothing at that size and cost a lot beside any other busy
process: a 3 x 3 ``scipy.linalg.expm`` waits about 12 ms for a second core that is taken, against 0.05 ms on
one thread (measured on this 2-core machine).  :data:`single_blas_thread` limits BLAS to one thread for the
duration of the work it wraps (a ``with`` block or a decorated function), reentrantly (a campaign that
simulates pays for the limit once) and per thread; outside it, the user's own settings are untouched (no
environment variable is set).
"""
from __future__ import annotations

import threading
from contextlib import ContextDecorator

__all__ = ["single_blas_thread", "SingleBlasThread"]


class SingleBlasThread(ContextDecorator):
    """The context (and decorator) that limits BLAS to one thread while it is active (module docstring)."""

    def __init__(self):
        self._local = threading.local()
        self._controller = None
        self._libraries = None

    def _limit(self):
        from threadpoolctl import ThreadpoolController

        if self._controller is None or self._libraries != _loaded():
            self._controller, self._libraries = ThreadpoolController(), _loaded()
        return self._controller.limit(limits=1, user_api="blas")

    def __enter__(self):
        depth = getattr(self._local, "depth", 0)
        if depth == 0:
            self._local.limit = self._limit()
        elif self._libraries != _loaded():   # a BLAS loaded inside the block (scipy brings its own): limit it too
            self._local.limit.restore_original_limits()
            self._local.limit = self._limit()
        self._local.depth = depth + 1
        return self

    def __exit__(self, *exc):
        self._local.depth -= 1
        if self._local.depth == 0:
            self._local.limit.restore_original_limits()
            self._local.limit = None
        return False


def _loaded() -> frozenset:
    import sys
    return frozenset(name for name in ("numpy", "scipy.linalg", "cvxpy", "scs", "clarabel") if name in sys.modules)


single_blas_thread = SingleBlasThread()
