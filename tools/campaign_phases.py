"""Where a theorem campaign's time goes (issue 20): the campaign run as ``workbench theorem NAME --examples N
--seed S`` in this process, with a wall-clock timer around each of its parts, printed as seconds and
milliseconds per example.

The parts are the functions that make an observer campaign's example (theorem4, theorem5, lemma6, remark5 and the
other observer results): drawing the matrix entries, the kernel's certificate of the drawn witness, the runs at h
and at the finer levels, the exact reference, its states at the rows, the scheme check and the discrete bound.
Timers nest (the exact reference's event location is inside the exact reference), so the column does not add up
to the total; the rest of the total is hypothesis's bookkeeping, building the instance and start-up.  Each timer
costs about a microsecond per call (0.96 us measured with timeit), far below the parts it times.

Usage::

    python tools/campaign_phases.py theorem4 --examples 300 --seed 1
"""
from __future__ import annotations

import argparse
import contextlib
import functools
import io
import json
import sys
import time
from collections import Counter


def _timed(owner, name: str, label: str, seconds: Counter, calls: Counter) -> None:
    """Replace ``owner.name`` by the same function under a timer that adds to ``seconds[label]``."""
    f = getattr(owner, name)

    @functools.wraps(f)
    def timed(*args, **kwargs):
        t = time.perf_counter()
        try:
            return f(*args, **kwargs)
        finally:
            seconds[label] += time.perf_counter() - t
            calls[label] += 1
    setattr(owner, name, timed)


def phases(name: str, examples: int, seed: int) -> tuple[float, int, list[tuple[str, float, int]]]:
    """Run the campaign under the timers.

    Parameters
    ----------
    name : str
        The result (``workbench theorem --list``).
    examples, seed : int
        As on the command line.

    Returns
    -------
    tuple
        The total seconds, the examples run and (part, seconds, calls) for every part that ran.
    """
    import theorems.instances as instances
    import theorems.integrator_checks as checks
    import theorems.conclusions as conclusions
    import workbench.oracle.eventdriven as eventdriven
    import workbench.strategies._internal as strategies
    from workbench.cli import main

    seconds, calls = Counter(), Counter()
    parts = [
        (strategies, "integer_rows", "drawing the matrix entries (hypothesis)"),
        (instances, "observer_certificate", "the kernel's certificate of the drawn witness"),
        (instances.ObserverInstance, "simulate_with", "the runs at h and at the finer levels"),
        (checks, "exact_trajectory", "the exact reference"),
        (eventdriven, "_crossing", "  of which: the events bracketed and located"),
        (eventdriven, "_choose_mode", "  of which: the modes chosen"),
        (eventdriven.ExactTrajectory, "on_rows", "the exact states at the rows"),
        (checks, "scheme_check", "the scheme check"),
        (conclusions, "decay_conclusion", "the discrete bound"),
        (checks, "observer_integrator_check",
         "the integrator checks (the finer runs, the exact reference and its states at the rows, the scheme check)"),
    ]
    for owner, attr, label in parts:
        _timed(owner, attr, label, seconds, calls)
    out = io.StringIO()
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(out), contextlib.suppress(SystemExit):
        main(["theorem", name, "--examples", str(examples), "--seed", str(seed), "--json"])
    total = time.perf_counter() - t0
    run = json.loads(out.getvalue())["examples"]
    return total, run, [(label, seconds[label], calls[label]) for _, _, label in parts if calls[label]]


def main(argv=None) -> int:
    """The command line (module docstring).

    Parameters
    ----------
    argv : list of str, optional
        The arguments.

    Returns
    -------
    int
        The exit code.
    """
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("name")
    ap.add_argument("--examples", type=int, default=100)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    total, run, rows = phases(args.name, args.examples, args.seed)
    print(f"{args.name}: {run} examples in {total:.2f} s ({1000 * total / max(run, 1):.1f} ms per example)")
    for label, s, n in rows:
        print(f"  {s:8.2f} s  {1000 * s / max(run, 1):7.2f} ms/example  {n:7d} calls  {label}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
