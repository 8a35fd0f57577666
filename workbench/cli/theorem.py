"""``workbench theorem NAME [--examples N] [--seed S] [--negative-control] [--workers N] [--scheduler ADDRESS]
[--json] [--plot FILE]`` (contract; chunks and workers: :mod:`theorems.parallel`).

Prints the examples run (asked, and the re-runs spent shrinking a failure, which are not examples), the worst
ratio over allowance (<= 1: the bound held on every step; "n/a" for results without a bound), the jumps
checked, and PASS/FAIL.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

from ..errors import InputError
from .common import Verbosity, common_flags

__all__ = ["register", "results_help"]


def results_help() -> str:
    """One line per result: its name and the first line of its module docstring.

    Returns
    -------
    str
    """
    import ast
    import importlib.util

    from theorems import RESULTS
    lines = []
    for name in RESULTS:       # the docstrings read from the sources: importing the modules would load the numerics
        source = importlib.util.find_spec(f"theorems.{name}").origin
        with open(source, encoding="utf-8") as fh:
            text = ast.get_docstring(ast.parse(fh.read())) or ""
        doc = " ".join(text.strip().split("\n\n")[0].split())
        first = doc.split(". ")[0].rstrip(".")              # the first sentence, whole (it may span lines)
        lines.append(f"  {name:<12} {first}")
    return "results:\n" + "\n".join(lines)


def _stderr_console():
    from rich.console import Console
    return Console(stderr=True)


class _RateColumn:
    """Examples per second, as rich measures it from the updates (blank until it can)."""

    def __new__(cls):
        from rich.progress import ProgressColumn
        from rich.text import Text

        class Rate(ProgressColumn):
            def render(self, task):
                return Text("" if task.speed is None else f"{task.speed:.1f} ex/s")
        return Rate()


# without a terminal (a batch job's log, ``nohup``) the bar is off; a plain line goes to stderr at most this often
PLAIN_PROGRESS_SECONDS = 60.0


class _PlainProgress:
    """One line on stderr per PLAIN_PROGRESS_SECONDS of a long campaign, for a log file: examples done of asked,
    examples per second, the time left at that rate and what the runner reports (which workers are busy)."""

    def __init__(self, label: str, total: int):
        import time
        self.label, self.total, self.clock = label, total, time.monotonic
        self.start = self.last = self.clock()
        self.said_start = False

    def update(self, done: int, note: str | None = None) -> None:
        if not done:         # once, at the start, what the runner reports (a cluster without workers waits)
            if note and not self.said_start:
                self.said_start = True
                print(f"{self.label}: 0/{self.total} examples; {note}", file=sys.stderr, flush=True)
            return
        now = self.clock()
        if now - self.last < PLAIN_PROGRESS_SECONDS:
            return
        self.last = now
        rate = done / max(now - self.start, 1e-9)
        left = int((self.total - min(done, self.total)) / rate)
        print(f"{self.label}: {min(done, self.total)}/{self.total} examples, {rate:.1f} ex/s, eta "
              f"{left // 3600}:{left // 60 % 60:02d}:{left % 60:02d}{'; ' + note if note else ''}", file=sys.stderr,
              flush=True)


def _paths_line(paths: dict, examples: int) -> str:
    """The share of examples on each path, grouped (n, theta, maps, l > 10, inputs), as one line."""
    groups: dict = {}
    for label, count in paths.items():
        key = label.split("=")[0].split(":")[0]
        groups.setdefault(key, []).append((label, count))
    order = lambda lab: (len(lab), lab) if lab.startswith("n=") else (0, lab)
    parts = []
    for key in sorted(groups):
        items = sorted(groups[key], key=lambda lc: order(lc[0]))
        parts.append(", ".join(f"{lab} {100 * c / examples:.0f}%" for lab, c in items))
    return "; ".join(parts)


def _ratio(v) -> str:
    return "n/a" if v is None else f"{v:.9g}"


def _hypothesis_home() -> str | None:
    """Keep hypothesis's files (its cache of source constants) out of the user's folder: a per-user cache
    directory ($XDG_CACHE_HOME or ~/.cache), unless HYPOTHESIS_STORAGE_DIRECTORY says otherwise; the folder
    chosen (None: the environment's) is passed on to the workers."""
    import os

    if os.environ.get("HYPOTHESIS_STORAGE_DIRECTORY"):
        return None
    from hypothesis.configuration import set_hypothesis_home_dir
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    home = str(base / "passivity-workbench" / "hypothesis")
    set_hypothesis_home_dir(home)
    return home


def cmd_theorem(args) -> int:
    from theorems import RESULTS, module
    from theorems.parallel import run_parallel, termination_as_interrupt

    if args.name not in RESULTS:
        raise InputError(f"{args.name!r} is not one of {', '.join(RESULTS)}", key="NAME")
    mod = module(args.name)
    if args.examples < 1:
        raise InputError(f"--examples={args.examples} must be >= 1", key="--examples")
    if args.workers < 1:
        raise InputError(f"--workers={args.workers} must be >= 1", key="--workers")
    if args.scheduler is not None:
        try:
            import dask.distributed  # noqa: F401
        except ImportError:
            raise InputError("--scheduler needs dask.distributed: pip install '.[dask]' in the checkout (the dask extra)",
                             key="--scheduler") from None
    if args.counterexample_dir:
        out_dir = Path(args.counterexample_dir)
    else:       # the default folder in the working directory: never into an existing one
        base = Path(f"counterexample-{args.name}-seed{args.seed}{'-negative' if args.negative_control else ''}")
        out_dir = base
        k = 1
        while out_dir.exists():
            out_dir, k = base.with_name(f"{base.name}-{k}"), k + 1
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn,
                               TimeRemainingColumn)

    label = f"{args.name}{' (negative control: ' + mod.NEGATIVE + ')' if args.negative_control else ''}"
    quiet = args.json or Verbosity.of(args) == Verbosity.QUIET
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), _RateColumn(),
                  TimeElapsedColumn(), TextColumn("eta"), TimeRemainingColumn(), TextColumn("{task.fields[note]}"),
                  transient=True, console=_stderr_console(), disable=quiet or not sys.stderr.isatty()) as progress:
        task = progress.add_task(label, total=args.examples, note="")
        plain = (_PlainProgress(label, args.examples)
                 if Verbosity.of(args) != Verbosity.QUIET and not sys.stderr.isatty() else None)

        def update(k, note=None):
            progress.update(task, completed=min(k, args.examples), note=note or "")
            if plain is not None:
                plain.update(k, note)
        with termination_as_interrupt() as terminated:      # SIGTERM (a batch scheduler's stop) as Ctrl-C
            try:
                res = run_parallel(args.name, examples=args.examples, seed=args.seed,
                                   negative_control=args.negative_control, workers=args.workers,
                                   scheduler=args.scheduler, counterexample_dir=out_dir, progress=update,
                                   hypothesis_home=_hypothesis_home())
            except KeyboardInterrupt:      # before the campaign could keep anything (starting the workers)
                if not terminated:
                    raise
                message = "terminated (SIGTERM) before any example finished"
                print(f"workbench theorem: {message}", file=sys.stderr)
                if args.json:                 # --json promises one JSON object on standard output
                    print(json.dumps({"error": message, "exit": 143, "command": "theorem"}))
                return 143
    if args.plot:
        from ..io.plots import plot_campaign, save_figure
        suffix = Path(args.plot).suffix.lstrip(".").lower() or "png"
        if suffix not in ("png", "pdf", "svg"):
            raise InputError(f"{args.plot!r}: the plot's suffix must be .png, .pdf or .svg", key="--plot")
        save_figure(plot_campaign(res.ratios, title=label, counterexample=(res.counterexample or {}).get("ratios")),
                    args.plot, [suffix])
    code = (143 if terminated else 130) if res.interrupted else (0 if res.passed else 1)
    if args.json:
        out = res.to_json()
        if terminated:
            out["terminated_by"] = "SIGTERM"
        print(json.dumps(out))
        return code
    if Verbosity.of(args) >= Verbosity.NORMAL:
        shrink = f" (+{res.shrink_calls} re-runs shrinking the counterexample)" if res.shrink_calls else ""
        asked = "" if res.examples == res.asked else f" of {res.asked} asked"
        print(f"{label}: {res.examples} examples{asked}{shrink}, {res.violations} violation(s), seed {res.seed}")
        print(f"  worst ratio over allowance: discrete bound {_ratio(res.worst_ratio)}; continuous bound on the exact "
              f"trajectory {_ratio(res.worst_exact_bound)} (<= 1 means the bound held)")
        if res.worst_scheme is not None or res.worst_accuracy is not None:
            acc = (f"; accuracy e(h/16) / (e(h)/2 + floor) {_ratio(res.worst_accuracy)} on {res.accuracy_checked} "
                   "examples" if res.worst_accuracy is not None else "")
            print(f"  integrator: scheme residual {_ratio(res.worst_scheme)} x tolerance{acc} (<= 1 passes)")
        where = res.worst_at.get("worst_accuracy")
        if where:
            print(f"  worst accuracy at example {where['example']} of chunk {where['chunk']} (its seed "
                  f"{where['seed']}: `--examples {where['chunk_examples']} --seed {where['seed']}` runs that chunk alone)")
        print(f"  jumps checked: {res.jumps_checked} ({res.jumps_changing_e} change e); vacuous examples: {res.vacuous}"
              + (f" (limit {res.max_vacuous_share:.0%}: TOO MANY)" if res.too_vacuous else ""))
        if res.paths and res.examples:
            print("  paths: " + _paths_line(res.paths, res.examples))
        if res.hypothesis_failures:
            print(f"  {res.hypothesis_failures} generated instance(s) failed a hypothesis (a generator bug)")
        if res.counterexample:
            print(f"  shrunk counterexample: {res.counterexample['detail']}")
            for k, v in res.counterexample.get("files", {}).items():
                print(f"  {k}: {v}")
        if args.plot:
            print(f"  plot: {args.plot}")
    if res.interrupted:
        how = "TERMINATED (SIGTERM)" if terminated else "INTERRUPTED"
        print(f"{how} after {res.examples} examples: the summary above is theirs (exit {code})")
        return code
    print("PASS" if res.passed else "FAIL")
    return code


def register(sub) -> None:
    """Add the ``theorem`` command to the parser.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subcommand parsers.
    """
    import argparse

    from theorems import RESULTS
    t = sub.add_parser("theorem", parents=[common_flags()], help="property-based campaign for one result of the paper",
                       description="Run one result of the paper as a property-based campaign: random instances "
                                   "that meet its hypotheses (checked exactly), its conclusion checked numerically "
                                   "along simulated trajectories.  Exit 0: no violation (or, with "
                                   "--negative-control, a violation found, as it must be); 1 otherwise; 2 bad input.",
                       epilog_of=results_help, formatter_class=argparse.RawDescriptionHelpFormatter)
    t.add_argument("name", metavar="NAME", help=f"the result: {', '.join(RESULTS)}")
    t.add_argument("--examples", type=int, default=100, help="random instances to check (default 100)")
    t.add_argument("--seed", type=int, default=0, help="hypothesis seed (the same seed gives the same campaign)")
    t.add_argument("--negative-control", action="store_true",
                   help="break one hypothesis: the campaign must then find (and shrink) a violation")
    t.add_argument("--workers", type=int, default=1, help="local processes; the examples run in chunks of 100 with "
                                                         "seeds derived from --seed, so the result does not depend "
                                                         "on the number of workers (default 1)")
    t.add_argument("--scheduler", metavar="ADDRESS", help="run the chunks on a dask.distributed cluster (e.g. "
                                                           "tcp://host:8786; the dask extra); overrides --workers")
    t.add_argument("--json", action="store_true", help="print the result as one JSON object")
    t.add_argument("--counterexample-dir", help="where a violation's files go (default ./counterexample-NAME-seedS, "
                                                 "or -1, -2, ... when that exists; nothing is written without a violation)")
    t.add_argument("--plot", metavar="FILE.png", help="draw the distribution of the ratio over allowance (.png, "
                                                      ".pdf or .svg)")
    t.set_defaults(func=cmd_theorem)
