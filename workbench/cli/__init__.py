"""The ``workbench`` command line: one module per command (certify, verify, simulate, theorem; repro from
:mod:`paper_repro.cli`).

Exit codes: 0 success / claim holds; 1 no certificate or a claim is false; 2 bad input (one line on stderr
naming file, key and problem, never a traceback).
"""
from __future__ import annotations

import argparse
import os
import sys

from ..errors import InputError, WorkbenchError

__all__ = ["main", "build_parser", "version"]


class _Parser(argparse.ArgumentParser):
    """One-line errors; ``epilog_of``: a function giving the epilog when help is printed (the theorem
    command's list of results imports every theorem module, which no other use of the parser needs)."""

    def __init__(self, *args, epilog_of=None, **kwargs):
        super().__init__(*args, **kwargs)
        self._epilog_of = epilog_of

    def format_help(self) -> str:
        if self._epilog_of is not None:
            self.epilog, self._epilog_of = self._epilog_of(), None
        return super().format_help()

    def error(self, message: str):  # one line, exit 2 (argparse's own convention too)
        self.exit(2, f"{self.prog}: error: {message}\n")


class _Version(argparse.Action):
    """``--version``: the installed version, read (importlib.metadata, 30 ms) only when asked for."""

    def __init__(self, option_strings, dest, **kwargs):
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"workbench {version()}")
        parser.exit(0)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every command.

    Returns
    -------
    argparse.ArgumentParser
    """
    from paper_repro import cli as repro
    from . import certify, examples, export, simulate, theorem, verify

    p = _Parser(prog="workbench", description="Observers and certainty-equivalence control for "
                "set-valued Lur'e systems (Brogliato & Heemels), with exact certificates.",
                epilog="Exit codes: 0 success; 1 no certificate, a false claim, a violation or a simulation that left "
                       "the doubles; 2 bad input; 3 an internal error (a bug: WORKBENCH_DEBUG=1 shows it); 130 "
                       "interrupted; 143 a campaign stopped by SIGTERM (its finished examples reported).  Help on a "
                       "command: workbench COMMAND --help; the Python API: python -m pydoc "
                       "workbench; the example files: workbench examples; the documentation site is built from "
                       "docs/ in the source tree (python -m sphinx -b html docs out/docs).")
    p.add_argument("--version", action=_Version, help="show the version and exit")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser, metavar="COMMAND")
    for mod in (certify, verify, simulate, theorem, repro, export, examples):
        mod.register(sub)
    return p


def version() -> str:
    """The installed package's version (``passivity-workbench``).

    Returns
    -------
    str
    """
    from importlib import metadata
    try:
        return metadata.version("passivity-workbench")
    except metadata.PackageNotFoundError:        # run from a checkout that was never installed
        return "unknown (not installed)"


def _kernel_error() -> type:
    """The kernel's KernelError, imported when an error is being matched: the parser and --help do not import the
    kernel (whatever raises a KernelError has imported it already)."""
    from certificates import KernelError

    return KernelError


def main(argv: list[str] | None = None) -> int:
    """Run the command line.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default: sys.argv[1:]).

    Returns
    -------
    int
        The exit code: 0 success, 1 no certificate or a false claim, 2 bad input.
    """
    argv = sys.argv[1:] if argv is None else argv
    if argv == ["--version"]:    # answered before the commands and the kernel are imported (about 90 ms of 380)
        print(f"workbench {version()}")
        return 0
    parser = build_parser()
    if not argv:                 # a bare `workbench`: what it can do, not only that a command is missing
        parser.print_help(sys.stderr)
        return 2
    args = parser.parse_args(argv)
    from ..collector import rare_collections
    try:
        # the cyclic collector in larger batches while the command imports and runs (workbench.collector)
        with rare_collections:
            if args.command == "theorem":        # campaigns draw their own progress bar
                code = args.func(args)
            else:
                from .common import phase_display
                with phase_display(args):
                    code = args.func(args)
        sys.stdout.flush()
        return code
    except BrokenPipeError:
        # the reader went away (``workbench verify --json X | head``): stop quietly, as cat does
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except (InputError, _kernel_error()) as exc:     # evaluated only when an exception is matched
        print(f"workbench {args.command}: {_one_line(str(exc))}", file=sys.stderr)
        if getattr(args, "json", False):     # --json promises one JSON object on standard output
            import json
            print(json.dumps({"error": _one_line(str(exc)), "exit": 2, "command": args.command}))
        return 2
    except WorkbenchError as exc:
        print(f"workbench {args.command}: {_one_line(str(exc))}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("workbench: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # an internal error still gets one line, not a traceback
        if os.environ.get("WORKBENCH_DEBUG"):
            raise
        print(f"workbench {args.command}: internal error: {type(exc).__name__}: {exc} "
              "(set WORKBENCH_DEBUG=1 for the traceback)", file=sys.stderr)
        return 3


def _one_line(text: str) -> str:
    from ..text import printable
    return printable(" ".join(text.split()))


if __name__ == "__main__":
    sys.exit(main())
