"""``workbench theorem NAME [--examples N] [--seed S] [--negative-control] [--json]`` (contract)."""
from __future__ import annotations

import json
import sys
from pathlib import Path

from ..errors import InputError

__all__ = ["register"]


def cmd_theorem(args) -> int:
    from theorems import RESULTS, module

    if args.name not in RESULTS:
        raise InputError(f"{args.name!r} is not one of {', '.join(RESULTS)}", key="NAME")
    try:
        mod = module(args.name)
    except ImportError:
        raise InputError(f"{args.name} is not implemented yet", key="NAME") from None
    if args.examples < 1:
        raise InputError(f"--examples={args.examples} must be >= 1", key="--examples")
    out_dir = Path(args.counterexample_dir or f"counterexample-{args.name}-seed{args.seed}"
                   f"{'-negative' if args.negative_control else ''}")
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    label = f"{args.name}{' (negative control: ' + mod.NEGATIVE + ')' if args.negative_control else ''}"
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  transient=True, disable=args.json or not sys.stderr.isatty()) as progress:
        task = progress.add_task(label, total=args.examples)
        res = mod.campaign(examples=args.examples, seed=args.seed, negative_control=args.negative_control,
                           progress=lambda k: progress.update(task, completed=min(k, args.examples)),
                           counterexample_dir=out_dir)
    if args.json:
        print(json.dumps(res.to_json()))
    else:
        print(f"{label}: {res.examples} examples, {res.violations} violation(s), worst discrete-bound ratio "
              f"{res.worst_ratio:.6g}, worst continuous-bound ratio {res.worst_continuous_ratio:.6g}, seed {res.seed}")
        if res.hypothesis_failures:
            print(f"  {res.hypothesis_failures} generated instance(s) failed a hypothesis (a generator bug)")
        if res.counterexample:
            print(f"  shrunk counterexample: {res.counterexample['detail']}")
            for k, v in res.counterexample.get("files", {}).items():
                print(f"  {k}: {v}")
        print("PASS" if res.passed else "FAIL")
    return 0 if res.passed else 1


def register(sub) -> None:
    """Add the ``theorem`` command to the parser.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subcommand parsers.
    """
    t = sub.add_parser("theorem", help="property-based campaign for one result of the paper")
    t.add_argument("name")
    t.add_argument("--examples", type=int, default=100)
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--negative-control", action="store_true")
    t.add_argument("--json", action="store_true")
    t.add_argument("--counterexample-dir", help="where a violation's files go (default ./counterexample-NAME-seedS)")
    t.set_defaults(func=cmd_theorem)
