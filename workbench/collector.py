"""Python's cyclic garbage collector run less often, scoped to a command or a campaign.

A campaign allocates millions of small containers (hypothesis's choice sequences, Fractions, numpy arrays) and
keeps a large heap alive (sympy, numba, scipy, hypothesis's data tree).  With CPython's default thresholds
(700, 10, 10) the collector ran 1873 collections in ``workbench theorem theorem5`` at 1000 examples (seed 1,
hypothesis 6.177.3): 2.46 CPU s of the command's 37.8, 1.71 s of them full collections that walk the whole heap;
with the first generation's threshold at 10,000 allocations, 116 collections and 0.87 s, 0.07 s of them
full (gc.callbacks; benchmarks/test_campaign_speed_bench.py, docs/benchmarks.md).  Garbage cycles are still
collected, only in larger batches: the command's peak memory grew from 284 to 307 MB.  Nothing a campaign
computes depends on when the collector runs (its JSON is byte-identical).

The same holds of the other commands on a smaller scale: ``workbench repro section6`` (the main job) spent 0.68
of its 4.05 CPU s in 680 collections, mostly while importing sympy, numba, scipy and cvxpy, and 0.33 s in 56 with
the raised threshold.  So :func:`workbench.cli.main` runs every command inside it, and
:func:`theorems.campaigns.run_campaign` too (a campaign's chunks run it in their worker processes, and a
Python user calls it directly).

:data:`rare_collections` raises the first generation's threshold for the duration of the work it wraps (a
``with`` block or a decorated function) and restores the thresholds after, whatever happened inside; a
threshold already higher is kept, and a collector the user disabled (``gc.disable()`` or a threshold of 0)
stays so (``workbench simulate`` disables it for its own run: one simulation makes no garbage cycles to speak
of).
"""
from __future__ import annotations

import gc
import threading
from contextlib import ContextDecorator

__all__ = ["rare_collections", "RareCollections", "raised_thresholds", "FIRST_GENERATION"]

FIRST_GENERATION = 10_000     # allocations between two collections of the youngest generation (CPython: 700)


def raised_thresholds(thresholds: tuple) -> tuple:
    """The collector's thresholds with the first raised to :data:`FIRST_GENERATION`, unless it is 0 (the user
    disabled collection) or already higher.

    Parameters
    ----------
    thresholds : tuple of int
        As ``gc.get_threshold()`` gives them.

    Returns
    -------
    tuple of int
    """
    first, *rest = thresholds
    return (FIRST_GENERATION, *rest) if 0 < first < FIRST_GENERATION else tuple(thresholds)


class RareCollections(ContextDecorator):
    """The context (and decorator) that raises gc's first threshold while active (module docstring); reentrant:
    only the outermost entry changes and restores the thresholds."""

    def __init__(self):
        self._lock = threading.Lock()
        self._depth = 0
        self._saved = None

    def __enter__(self):
        with self._lock:
            if self._depth == 0:
                self._saved = gc.get_threshold()
                gc.set_threshold(*raised_thresholds(self._saved))
            self._depth += 1
        return self

    def __exit__(self, *exc):
        with self._lock:
            self._depth -= 1
            if self._depth == 0:
                gc.set_threshold(*self._saved)
                self._saved = None
        return False


rare_collections = RareCollections()
