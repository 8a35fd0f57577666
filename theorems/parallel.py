"""Campaigns past one process: the examples split into fixed chunks, run on local processes or on a
dask.distributed cluster, merged into one result that does not depend on where the chunks ran.

A campaign of E examples with seed s is the chunks c = 0, 1, ... of :data:`CHUNK` examples (the last one
shorter); chunk 0 has seed s itself (so a campaign of at most CHUNK examples is exactly the one-process
campaign), chunk c > 0 the seed :func:`chunk_seed` (s, c).  Each chunk is an independent hypothesis run;
the result is the merge of chunks 0..c*, where c* is the first chunk with a violation (or the last chunk):
sums of the counts, maxima of the worst ratios, the ratios in chunk order, chunk c*'s counterexample.
Whatever ran first or where, the merge is the same: ``--workers 1`` runs the chunks in order in this process
and stops after c*, ``--workers N`` and ``--scheduler`` run them concurrently, cancel what lies beyond c*
once every chunk up to it is in, and merge the same chunks.

A chunk that finds a violation shrinks it where it runs (hypothesis, as in one process) and writes the
counterexample's files into a scratch folder there; their text comes back with the result and is written
into the campaign's counterexample folder here, with the scratch folder's name replaced.  Results and files
come back as plain data (dataclasses of numbers, lists and strings, through the executor's own transport);
nothing read from a file is unpickled.

A campaign of 10^6 examples on a cluster (docs/theorems.md)::

    dask scheduler                                   # on one machine: prints tcp://HOST:8786
    dask worker tcp://HOST:8786 --nworkers 2 --nthreads 1   # on each machine (the project installed there)
    workbench theorem theorem4 --examples 1000000 --seed 1 --scheduler tcp://HOST:8786

SIGTERM, which batch schedulers (Slurm, PBS, a container's stop) send before they kill a job, is handled like
Ctrl-C by :func:`termination_as_interrupt` (the command line runs the campaign inside it): the finished chunks'
result is kept and reported, not lost with the process.  Once interrupted, the client kills its local workers
rather than wait for the chunks they run.  While it waits on them, SIGINT and SIGTERM are only noted and handled
at the wait loop's own point, at most SIGNAL_POLL_SECONDS later (:func:`_signals_noted`: raised inside
``concurrent.futures.wait`` the interrupt could deadlock the pool's shutdown).  A job-wide SIGTERM also ends the
workers (their default action); the client reports the interruption, not a broken pool: the loop looks for a
noted signal before it reads the chunks that came back, and the kernel signals every process of the group in one
pass (tests/theorems/test_termination.py).
"""
from __future__ import annotations

import hashlib
import os
import signal
import tempfile
import threading
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import Callable

from .campaigns import WORST_FIELDS, CampaignResult, raises_worst

__all__ = ["CHUNK", "chunk_seed", "chunk_sizes", "run_chunk", "run_chunk_on_dask", "merge", "run_parallel",
           "termination_as_interrupt"]

CHUNK = 100
BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _stop_workers(pool) -> None:
    """An interrupted campaign does not wait for the chunks still running (their examples are not in its
    result): the local workers are killed.  ProcessPoolExecutor has no public way to do it before Python 3.14."""
    kill = getattr(pool, "kill_workers", None)
    if kill is not None:
        kill()
        return
    for proc in list(getattr(pool, "_processes", {}).values()):
        proc.kill()


# how often the client waiting on its local workers looks for a noted signal (_signals_noted)
SIGNAL_POLL_SECONDS = 0.1


class _Noted(list):
    """The signals noted while the pool is waited on, and the previous handlers to run them with."""

    def __init__(self, previous: dict):
        super().__init__()
        self.previous = previous

    def deliver(self) -> None:
        """Handle the first noted signal now, as its previous handler would have (termination_as_interrupt's and
        Python's SIGINT handler raise KeyboardInterrupt; the default action ends the process; ignored: nothing)."""
        if not self:
            return
        signum = self[0]
        handler = self.previous.get(signum)
        self.clear()
        if callable(handler):
            handler(signum, None)
        elif handler == signal.SIG_DFL:
            signal.signal(signum, signal.SIG_DFL)
            signal.raise_signal(signum)


@contextmanager
def _signals_noted():
    """SIGINT and SIGTERM only noted while the client waits on its local workers; :meth:`_Noted.deliver` handles
    them at the loop's own point.  A KeyboardInterrupt raised by a handler inside ``concurrent.futures.wait`` can
    land while that function holds some of the futures' locks (it takes them one by one): the pool's manager
    thread then blocks on a lock nobody releases, and the ``with pool`` exit waits for that thread for ever.  This
    hung one ``kill PID`` of `workbench theorem theorem6 --examples 5000 --workers 2` in about ten on a loaded machine
    (tests/theorems/test_termination.py, "the client alone").  Outside the main thread nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        yield _Noted({})
        return
    previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    noted = _Noted(previous)
    for s in previous:
        signal.signal(s, lambda signum, frame: noted.append(signum))
    try:
        yield noted
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        noted.deliver()          # a signal noted after the loop's last look is not dropped


@contextmanager
def termination_as_interrupt():
    """SIGTERM handled like Ctrl-C (KeyboardInterrupt) for the duration; the previous handler restored after.

    A campaign already keeps the finished examples' result on Ctrl-C (``interrupted``); a batch scheduler stops
    a job with SIGTERM, whose default action would end the process and lose that result.  Outside the main
    thread (where Python cannot set handlers) nothing changes.

    Yields
    ------
    list
        Empty, or [signal.SIGTERM] once the signal has arrived.
    """
    received: list = []
    if threading.current_thread() is not threading.main_thread():
        yield received
        return

    def handler(signum, frame):
        received.append(signum)
        raise KeyboardInterrupt
    old = signal.signal(signal.SIGTERM, handler)
    try:
        yield received
    finally:
        signal.signal(signal.SIGTERM, old)


def chunk_seed(seed: int, c: int) -> int:
    """The seed of chunk ``c`` of a campaign with seed ``seed`` (chunk 0: ``seed`` itself).

    Parameters
    ----------
    seed : int
        The campaign's seed.
    c : int
        The chunk's index.

    Returns
    -------
    int
    """
    if c == 0:
        return seed
    return int.from_bytes(hashlib.sha256(f"passivity-workbench:{seed}:{c}".encode()).digest()[:8], "big")


def chunk_sizes(examples: int, chunk: int = CHUNK) -> list[int]:
    """The examples of each chunk.

    Parameters
    ----------
    examples : int
        The campaign's examples (>= 1).
    chunk : int
        The chunk size.

    Returns
    -------
    list of int
    """
    full, rest = divmod(examples, chunk)
    return [chunk] * full + ([rest] if rest else [])


def run_chunk(name: str, examples: int, seed: int, negative_control: bool, hypothesis_home: str | None = None,
              progress: Callable[[int], None] | None = None):
    """Run one chunk of campaign ``name`` where this function is called (a worker).

    Parameters
    ----------
    name : str
        The result (theorems.RESULTS).
    examples, seed : int
        The chunk's examples and seed.
    negative_control : bool
        Break the result's hypothesis.
    hypothesis_home : str, optional
        Hypothesis's storage folder on the worker (default: its own).
    progress : callable, optional
        Called with the chunk's examples done, after each one (in this process).

    Returns
    -------
    tuple
        (CampaignResult, {file name: text} of the counterexample or None, the scratch folder's name).
    """
    from . import module

    if hypothesis_home:
        from hypothesis.configuration import set_hypothesis_home_dir
        set_hypothesis_home_dir(hypothesis_home)
    with tempfile.TemporaryDirectory(prefix="workbench-chunk-") as tmp:
        where = Path(tmp) / "counterexample"
        res = module(name).campaign(examples=examples, seed=seed, negative_control=negative_control,
                                    counterexample_dir=where, progress=progress)
        files = {f.name: f.read_text() for f in sorted(where.iterdir())} if where.is_dir() else None
    return res, files, str(where)


# hypothesis compares the global ``random`` state before and after each draw and warns when it moved.  On a dask
# worker it moves under the draw without the draw touching it: the worker's event-loop thread sizes every outgoing
# message (distributed.comm.utils.to_frames -> dask.sizeof), and dask.sizeof samples lists of more than 10 items
# with the global ``random.sample``, heartbeats included, while the chunk's draws run in the executor thread.
# Traced on 2026-12-22 by wrapping the global random's functions in a worker preload: every call came from that
# path, on the worker's MainThread, none from the chunk's thread.  The in-process run keeps hypothesis's check
# (tests/theorems/test_campaigns.py runs every campaign with the warning as an error).
DASK_RANDOM_FALSE_ALARM = "Do not use the `random` module inside strategies"


def run_chunk_on_dask(*job):
    """:func:`run_chunk` on a dask worker, with hypothesis's global-random warning (a false alarm there, raised
    by dask's own thread: :data:`DASK_RANDOM_FALSE_ALARM`'s comment) filtered in the worker process.

    Parameters
    ----------
    *job
        :func:`run_chunk`'s positional arguments.

    Returns
    -------
    tuple
        What :func:`run_chunk` returns.
    """
    import warnings

    from hypothesis.errors import HypothesisDeprecationWarning

    warnings.filterwarnings("ignore", message=DASK_RANDOM_FALSE_ALARM, category=HypothesisDeprecationWarning)
    return run_chunk(*job)


def merge(parts: list[CampaignResult], seed: int, asked: int) -> CampaignResult:
    """One result from the chunks 0..c* in order (module docstring).

    Parameters
    ----------
    parts : list of CampaignResult
        The chunks' results, in chunk order, up to the first with a violation.
    seed : int
        The campaign's seed.
    asked : int
        The campaign's examples.

    Returns
    -------
    CampaignResult
    """
    first = parts[0]
    out = replace(first, examples=0, violations=0, worst_ratio=None, worst_continuous_ratio=None, seed=seed,
                  counterexample=None, hypothesis_failures=0, notes=[], worst_continuous_over_allowance=None,
                  asked=asked, shrink_calls=0, ratios=[], jumps_checked=0, jumps_changing_e=0, vacuous=0,
                  worst_accuracy=None,
                  worst_exact_bound=None, worst_scheme=None, accuracy_checked=0, interrupted=False, paths={},
                  worst_at={})
    for c, p in enumerate(parts):
        for key in ("examples", "violations", "hypothesis_failures", "shrink_calls", "jumps_checked",
                    "jumps_changing_e", "vacuous", "accuracy_checked"):
            setattr(out, key, getattr(out, key) + getattr(p, key))
        for key, _ in WORST_FIELDS:         # chunk order: of equal worsts the earlier chunk's is kept
            if raises_worst(getattr(out, key), getattr(p, key)):
                setattr(out, key, getattr(p, key))
                if key in p.worst_at:
                    out.worst_at[key] = dict(p.worst_at[key], chunk=c)
        out.ratios.extend(p.ratios)
        for label, count in p.paths.items():
            out.paths[label] = out.paths.get(label, 0) + count
        out.notes.extend(n for n in p.notes if n not in out.notes)
        if p.counterexample is not None and out.counterexample is None:
            out.counterexample = dict(p.counterexample)
    return out


def _write_files(files: dict, scratch: str, out_dir: Path) -> dict:
    out_dir.mkdir(parents=True, exist_ok=True)
    for fname, text in files.items():
        (out_dir / fname).write_text(text.replace(scratch, str(out_dir)))
    return {fname: str(out_dir / fname) for fname in files}


def run_parallel(name: str, *, examples: int, seed: int = 0, negative_control: bool = False, workers: int = 1,
                 scheduler: str | None = None, counterexample_dir=None, progress: Callable[[int], None] | None = None,
                 hypothesis_home: str | None = None, chunk: int = CHUNK) -> CampaignResult:
    """Run campaign ``name`` in chunks on ``workers`` local processes or on a dask scheduler (module docstring).

    Parameters
    ----------
    name : str
        The result.
    examples, seed : int
        The campaign.
    negative_control : bool
        Break the result's hypothesis.
    workers : int
        Local processes (1: in this process, chunk after chunk).
    scheduler : str, optional
        A dask.distributed scheduler's address (the ``dask`` extra); overrides ``workers``.
    counterexample_dir : path, optional
        Where a violation's files go.
    progress : callable, optional
        Called as ``progress(done, running)``: the examples done (after each example in this process, after each
        chunk on workers) and a note on the chunks running and the workers busy (None in this process).
    hypothesis_home : str, optional
        Hypothesis's storage folder for the workers.
    chunk : int
        Examples per chunk.

    Returns
    -------
    CampaignResult

    Raises
    ------
    ValueError
        For workers < 1 or examples < 1.
    """
    if workers < 1 or examples < 1:
        raise ValueError(f"workers={workers} and examples={examples} must be >= 1")
    sizes = chunk_sizes(examples, chunk)
    jobs = [(name, k, chunk_seed(seed, c), negative_control, hypothesis_home) for c, k in enumerate(sizes)]
    done: dict[int, tuple] = {}
    examples_done = [0]
    interrupted = False

    running = [0, workers]                     # chunks running, workers (or dask threads) available

    def note() -> str:
        return f"{running[0]} chunk(s) of {chunk} running on {running[1]} worker(s), {len(done)}/{len(jobs)} done"

    def record(c, value):
        done[c] = value
        examples_done[0] += value[0].examples
        if progress:
            progress(examples_done[0], None if scheduler is None and workers == 1 else note())

    def settled() -> int | None:
        """c* once every chunk up to the first violating one (or all chunks) is in; else None."""
        for c in range(len(jobs)):
            if c not in done:
                return None
            if done[c][0].violations:
                return c
        return len(jobs) - 1

    if scheduler is None and workers == 1:
        for c, job in enumerate(jobs):
            base = examples_done[0]
            each = (lambda k, base=base: progress(base + k, None)) if progress else None
            record(c, run_chunk(*job, progress=each))
            if done[c][0].violations or done[c][0].interrupted:
                break
    elif scheduler is None:
        import multiprocessing
        from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

        ctx = multiprocessing.get_context("forkserver")
        # the fork server imports the result's module once; every worker forked from it starts with it loaded
        ctx.set_forkserver_preload(["theorems.parallel", f"theorems.{name}"])
        # one BLAS thread per worker: the workers are the parallelism (OpenBLAS's own threads on the small
        # matrices of a campaign would oversubscribe the cores); read when the fork server imports numpy
        saved = {k: os.environ.get(k) for k in BLAS_THREADS}
        os.environ.update({k: "1" for k in BLAS_THREADS})
        try:
            pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx)
            pool.submit(int).result()          # the fork server starts now, with the environment above
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
        with pool, _signals_noted() as arrived:
            futures = {pool.submit(run_chunk, *job): c for c, job in enumerate(jobs)}
            pending = set(futures)
            finished = True                   # the progress is shown at the start and after each chunk, not per poll
            try:
                while pending and settled() is None:
                    if finished:
                        running[0] = min(workers, len(pending))
                        if progress:
                            progress(examples_done[0], note())
                    finished, pending = wait(pending, timeout=SIGNAL_POLL_SECONDS, return_when=FIRST_COMPLETED)
                    arrived.deliver()         # first: a job-wide SIGTERM has also failed the chunks of killed workers
                    for f in finished:
                        record(futures[f], f.result())
            except KeyboardInterrupt:
                interrupted = True
                _stop_workers(pool)           # the pool then fails what is pending: nothing to cancel
            if not interrupted:
                for f in pending:
                    f.cancel()
    else:
        from dask.distributed import Client, as_completed

        from workbench.errors import InputError
        try:
            client = Client(scheduler)
        except (OSError, ValueError, TypeError) as exc:     # not reachable (OSError, TimeoutError) or not an address
            raise InputError(f"cannot use the dask scheduler {scheduler!r}: {exc} (start one with `dask scheduler`, "
                             "its workers with `dask worker ADDRESS`)", key="--scheduler") from None
        with client:
            running[1] = sum(client.nthreads().values())
            futures = [client.submit(run_chunk_on_dask, *job, pure=False, key=f"{name}-{seed}-chunk{c}-{id(jobs)}")
                       for c, job in enumerate(jobs)]
            index = {f.key: c for c, f in enumerate(futures)}
            running[0] = min(running[1], len(futures))
            if progress:
                progress(0, note())
            try:
                for f in as_completed(futures):
                    record(index[f.key], f.result())
                    running[0] = min(running[1], len(futures) - len(done))
                    if settled() is not None:
                        break
            except KeyboardInterrupt:
                interrupted = True
            client.cancel([f for f in futures if index[f.key] not in done])
    c_star = settled()
    if c_star is None:           # interrupted: the chunks in order up to the first that did not finish
        c_star = next((c for c in range(len(jobs)) if c not in done), len(jobs)) - 1
        interrupted = True
    if c_star < 0:
        res = CampaignResult(name, 0, 0, None, None, seed, negative_control, asked=examples, interrupted=True)
        return res
    parts = [done[c] for c in range(c_star + 1)]
    res = merge([p[0] for p in parts], seed, examples)
    res.interrupted = interrupted or any(p[0].interrupted for p in parts)
    files, scratch = parts[-1][1], parts[-1][2]
    if res.counterexample is not None and files and counterexample_dir is not None:
        out_dir = Path(counterexample_dir)
        written = _write_files(files, scratch, out_dir)
        old = res.counterexample.get("files", {})
        res.counterexample["files"] = {k: (v.replace(scratch, str(out_dir)) if isinstance(v, str) else v)
                                       for k, v in old.items()} or written
    elif res.counterexample is not None:
        res.counterexample.pop("files", None)
    return res
