"""Which of a campaign's checks catches each bug of the zoo (issue 20: "say what a check buys in the bug zoo
before you thin it").

The bug zoo (``tools/bug_zoo.py``) asks whether some campaign fails with a bug; a campaign stops at its first
failing example.  Here every example of every campaign is judged by each check separately and the campaign
goes on to the end, so that the table says, per bug, how many examples each check flags and how many it alone
flags.  The checks of an observer campaign (``theorems/conclusions.py``, ``theorems/integrator_checks.py``):

* ``conclusion``: the theorem's own discrete bound along the run (36)/(47)/(50), or the noise envelope;
* ``scheme``: the scheme's residual, row by row;
* ``accuracy``: the run against the exact event-driven reference (e(h/16) within e(h)/2 + floor);
* ``exact bound``: the continuous bound on the exact trajectory;
* ``step``: a step without a unique solution (the engine refused it);
* ``error``: the check raised (hypothesis would report it as a failure).

A bug that only one check flags is one that thinning that check would lose; a bug that a check flags on a share
s of the examples would, with the check run on one example in k, be flagged on about s / k of them.  The clean
copy is measured too: any flag there is a false alarm and makes the table worthless.

Each (bug, campaign) runs in a scratch copy of the project (the zoo's own, ``bug_zoo.scratch_copy``), in a child
interpreter that wraps the checks with recorders and reports each outcome as held, so that hypothesis draws the
campaign's examples to the end (the examples are the campaign's own up to its first failure; after it, where the
zoo's campaign would shrink, this one draws on).

Usage::

    python tools/zoo_checks.py [--workers 2] [--examples 100] [--only NAME ...] [--json FILE]
"""
from __future__ import annotations

import importlib.util
import json
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CHECKS = ("conclusion", "scheme", "accuracy", "exact bound", "step", "error")

# run in the scratch copy: python -c DRIVER NAME EXAMPLES; prints one JSON line (the module run, per-example flags)
DRIVER = r'''
import importlib, io, contextlib, json, sys
name, examples = sys.argv[1], int(sys.argv[2])
import theorems.conclusions as conclusions
import theorems.integrator_checks as integrator_checks
from theorems.campaigns import Outcome, run_campaign
mod = importlib.import_module(f"theorems.{name}")
flags = []
orig_ic = integrator_checks.observer_integrator_check
def recorded_ic(traj, inst, **kw):
    ic = orig_ic(traj, inst, **kw)
    flags[-1].extend(ic.failing)
    return ic
integrator_checks.observer_integrator_check = recorded_ic
orig_with = conclusions.with_integrator_checks
def recorded_with(out, traj, inst, **kw):
    if not out.holds: flags[-1].append("conclusion")
    flags[-1].append("(integrator checked)")
    return orig_with(out, traj, inst, **kw)
conclusions.with_integrator_checks = recorded_with
if hasattr(mod, "with_integrator_checks"): mod.with_integrator_checks = recorded_with
def check(inst):
    flags.append([])
    try:
        out = mod.check(inst)
    except Exception:
        flags[-1].append("error")
        return Outcome(True)
    f = flags[-1]
    if not out.holds:
        if str(out.detail).startswith("no unique solution of a step"): f.append("step")
        elif "(integrator checked)" not in f: f.append("conclusion")
    out.holds = True
    return out
with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
    run_campaign(name, mod.instances(negative=False), check, examples=examples, seed=1, negative_control=False,
                 progress=None, counterexample_dir=None)
print(json.dumps({"where": mod.__file__, "flags": [[x for x in f if not x.startswith("(")] for f in flags]}))
'''


def _zoo():
    spec = importlib.util.spec_from_file_location("bug_zoo", ROOT / "tools" / "bug_zoo.py")
    zoo = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("bug_zoo", zoo)
    spec.loader.exec_module(zoo)
    return zoo


def flags_of(zoo, bug, name: str, examples: int) -> list[list[str]]:
    """Per example of campaign ``name`` (seed 1) with ``bug`` injected (None: the clean copy), the checks that
    flag it.

    Parameters
    ----------
    zoo : module
        ``tools/bug_zoo.py``.
    bug : bug_zoo.Bug or None
        The bug.
    name : str
        The campaign.
    examples : int
        Examples.

    Returns
    -------
    list of list of str
        Names from :data:`CHECKS`, per example.
    """
    with zoo.patched_copy(bug) as dest:
        code, out = zoo._run([sys.executable, "-c", DRIVER, name, str(examples)], dest)
        if code != 0:
            raise RuntimeError(f"{bug.name if bug else '(none)'} / {name}: the driver failed: {out[-1500:]}")
        got = json.loads(out.strip().splitlines()[-1])
        if not got["where"].startswith(str(dest)):    # the bug would not be in what ran (bug_zoo.detect's probe)
            raise RuntimeError(f"the scratch copy does not import its own theorems: {got['where']}")
        return got["flags"]


def summary(per_example: list[list[str]]) -> dict:
    """Examples, and per check the examples it flags and those it alone flags.

    Parameters
    ----------
    per_example : list of list of str
        :func:`flags_of`'s answer (or several campaigns' answers joined).

    Returns
    -------
    dict
    """
    out = {"examples": len(per_example), "flagged": sum(bool(f) for f in per_example)}
    for c in CHECKS:
        out[c] = sum(c in f for f in per_example)
        out[c + " alone"] = sum(f == [c] for f in per_example)
    return out


def main(argv=None) -> int:
    """Run every (bug, campaign) pair and print the table.

    Parameters
    ----------
    argv : list of str, optional
        The command line of ``tools/bug_zoo.py`` (``bug_zoo.arguments``).

    Returns
    -------
    int
        0, or 1 when the clean copy is flagged anywhere.
    """
    zoo = _zoo()
    args = zoo.arguments(__doc__.split("\n\n")[0]).parse_args(argv)
    bugs = [None] + [b for b in zoo.BUGS if b.campaigns_apply and (args.only is None or b.name in args.only)]
    jobs = [(b, c) for b in bugs for c in zoo.CAMPAIGNS]
    start = time.perf_counter()
    with ThreadPoolExecutor(max_workers=args.workers) as pool:
        results = list(pool.map(lambda j: flags_of(zoo, j[0], j[1], args.examples), jobs))
    table = {}
    for (b, c), flags in zip(jobs, results):
        table.setdefault(b.name if b else "(none)", {})[c] = summary(flags)
    from rich.console import Console
    from rich.table import Table
    t = Table(title=f"zoo bugs by check ({args.examples} examples per campaign, seed 1; "
                    f"flagged / alone, summed over {', '.join(zoo.CAMPAIGNS)})")
    for col in ("bug", "examples", *CHECKS, "campaigns flagging"):
        t.add_column(col)
    for bug, per in table.items():
        tot = {k: sum(s[k] for s in per.values()) for k in next(iter(per.values()))}
        t.add_row(bug, str(tot["examples"]), *(f"{tot[c]} / {tot[c + ' alone']}" for c in CHECKS),
                  ", ".join(c for c, s in per.items() if s["flagged"]) or "-")
    Console(width=200).print(t)
    print(f"{len(jobs)} campaign runs in {time.perf_counter() - start:.0f} s")
    if args.json:
        args.json.write_text(json.dumps(table, indent=1))
    clean = table["(none)"]
    return 1 if any(s["flagged"] for s in clean.values()) else 0


if __name__ == "__main__":
    sys.exit(main())
