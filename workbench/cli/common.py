"""What the commands share: the console (no markup: user text is printed as written), tables, numbers on
screen, outputs (``-o -`` is standard output), inputs (``-`` is standard input), and the common flags.

Numbers on screen are decimals (``~0.0552184`` when the exact value is not that decimal); exact values go to
files and to ``--json``.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
from contextlib import contextmanager
from fractions import Fraction
from pathlib import Path

from ..errors import InputError
from ..text import printable

__all__ = ["phase_display", "console", "SafeConsole", "claims_table", "print_proposition", "decimal", "margin_text", "write_output", "input_path",
           "common_flags", "Verbosity"]


class Verbosity:
    """-q (0): only the final line; default (1); -v (2): solver and provenance details."""
    QUIET, NORMAL, VERBOSE = 0, 1, 2

    @staticmethod
    def of(args) -> int:
        """The level of the parsed flags.

        Parameters
        ----------
        args : argparse.Namespace
            Parsed arguments (``quiet``, ``verbose``).

        Returns
        -------
        int
        """
        if getattr(args, "quiet", False):
            return Verbosity.QUIET
        return Verbosity.VERBOSE if getattr(args, "verbose", False) else Verbosity.NORMAL


def common_flags() -> argparse.ArgumentParser:
    """A parent parser with ``-v/--verbose`` and ``-q/--quiet``.

    Returns
    -------
    argparse.ArgumentParser
    """
    p = argparse.ArgumentParser(add_help=False)
    g = p.add_mutually_exclusive_group()
    g.add_argument("-v", "--verbose", action="store_true", help="more detail (solver log, provenance)")
    g.add_argument("-q", "--quiet", action="store_true", help="print only the final line (errors still go to stderr)")
    return p


class SafeConsole:
    """A rich console whose ``print`` escapes the control characters of every plain string it is given (file
    names, system names: a terminal sequence in them would otherwise reach the terminal raw)."""

    def __init__(self, con):
        self._con = con

    def print(self, *objects, **kwargs) -> None:
        """Print, strings escaped (:func:`workbench.text.printable`).

        Parameters
        ----------
        *objects
            Strings and rich renderables.
        **kwargs
            As ``rich.console.Console.print``.
        """
        from ..text import printable
        self._con.print(*(printable(o, keep_newlines=True) if isinstance(o, str) else o for o in objects), **kwargs)

    def __getattr__(self, name):
        return getattr(self._con, name)


def console(stderr: bool = False) -> SafeConsole:
    """A rich console that prints text as written (markup off, control characters escaped).

    Parameters
    ----------
    stderr : bool
        Print to standard error (when standard output carries data, ``-o -``).

    Returns
    -------
    SafeConsole
    """
    from rich.console import Console
    # markup=False: names, paths, statuses and claim names are user text (or contain brackets), never markup
    return SafeConsole(Console(highlight=False, soft_wrap=True, markup=False, stderr=stderr))


def decimal(v, digits: int = 6, rounding: str = "nearest") -> str:
    """A number for the screen: the exact value when it is a short decimal, else ``~`` and ``digits``
    significant digits, rounded ``down`` for lower bounds and ``up`` for upper bounds (so that the decimal
    shown is itself a bound).

    Parameters
    ----------
    v : Fraction, int or float
        The value.
    digits : int
        Significant digits.
    rounding : {"nearest", "down", "up"}
        How to round.

    Returns
    -------
    str
    """
    import math

    if isinstance(v, float) or rounding == "nearest" or v == 0:
        text = f"{float(v):.{digits}g}"
    else:
        q = Fraction(v)
        e = math.floor(math.log10(abs(float(q)))) + 1 - digits
        unit = Fraction(10) ** e
        k = math.floor(q / unit) if rounding == "down" else math.ceil(q / unit)
        text = f"{float(k * unit):.{digits}g}"
    if isinstance(v, (Fraction, int)) and Fraction(text) == Fraction(v):
        return text
    return text if isinstance(v, float) else f"~{text}"


def margin_text(key: str, v) -> str:
    """A margin for the screen, rounded in its safe direction (``*_lower`` down, ``*_upper`` up).

    Parameters
    ----------
    key : str
        The margin's name.
    v : Fraction
        Its exact value.

    Returns
    -------
    str
    """
    return decimal(v, rounding="up" if key.endswith("_upper") else "down")


def write_output(target: str, write, *, binary: bool = False) -> str:
    """Write through ``write(fileobj_or_path)`` to ``target``: ``-`` is standard output; a file is written
    atomically (a temporary file renamed over it), so an error leaves an existing file as it was.

    Parameters
    ----------
    target : str
        A path or ``-``.
    write : callable
        Called with a path (files) or a text/binary stream (``-``).
    binary : bool
        Standard output in binary mode.

    Returns
    -------
    str
        Where it went (``<stdout>`` or the path).
    """
    if target == "-":
        stream = sys.stdout.buffer if binary else sys.stdout
        write(stream)
        stream.flush()
        return "<stdout>"
    path = Path(target)
    if path.is_dir():
        raise InputError("is a folder; give a file name", file=target)
    if not path.parent.exists():
        raise InputError(f"folder {path.parent} does not exist", file=target)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    try:
        write(Path(tmp))
        # mkstemp's file is 0600: give the result the mode a plain open() would (the old file's when it exists)
        if path.exists():
            mode = path.stat().st_mode & 0o777
        else:
            mask = os.umask(0)
            os.umask(mask)
            mode = 0o666 & ~mask
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return str(path)


def input_path(name: str, suffix: str = ".toml") -> Path:
    """A path to read: ``-`` is standard input, copied to a temporary file (JSON when it starts with ``{``,
    else ``suffix``) so that the readers see a file with the right extension.

    Parameters
    ----------
    name : str
        A path or ``-``.
    suffix : str
        The extension for standard input that does not start with ``{``.

    Returns
    -------
    pathlib.Path
    """
    if name != "-":
        return Path(name)
    data = sys.stdin.buffer.read()
    ext = ".json" if data.lstrip()[:1] == b"{" else suffix
    fd, tmp = tempfile.mkstemp(prefix="workbench-stdin-", suffix=ext)
    with os.fdopen(fd, "wb") as fh:
        fh.write(data)
    import atexit
    atexit.register(lambda: os.path.exists(tmp) and os.unlink(tmp))
    return Path(tmp)


def claims_table(title: str, claims, margins: dict | None = None):
    """A table of claims (and margins, as decimals) for the terminal.

    Parameters
    ----------
    title : str
        The table's title (printed as written).
    claims : sequence of certificates.Claim
        The claims.
    margins : dict, optional
        Margins to list below.

    Returns
    -------
    rich.table.Table
    """
    from rich.table import Table
    from rich.text import Text

    from ..text import printable
    table = Table(title=Text(printable(title)), show_lines=False)
    table.add_column("claim")
    table.add_column("holds", justify="center")
    for c in claims:
        table.add_row(Text(c.name), Text("yes", style="green") if c.holds else Text("NO", style="bold red"))
    if margins:
        for k, v in margins.items():
            table.add_row(Text(f"{k} = {margin_text(k, v)}"), Text("proved", style="green"))
    return table


def print_proposition(con, verdict) -> None:
    """Print the proposition a verdict stands for, and what it assumes.

    Parameters
    ----------
    con : rich.console.Console
        Where to print.
    verdict : certificates.Verdict
        The verdict.
    """
    from rich.text import Text
    prop = verdict.proposition
    con.print(Text(f"proposition: {prop.title}", style="bold"))
    con.print(Text(prop.statement))
    for a in prop.assumptions:
        con.print(Text(f"  assumed (not data in the certificate): {a}"))


@contextmanager
def phase_display(args):
    """On a terminal, a status line (spinner, the current phase of :mod:`workbench.progress`, time elapsed) on
    standard error while the command runs; it appears with the first phase and vanishes at the end.  Nothing with
    ``--json``, ``-q``, or when standard error is not a terminal.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    contextlib.AbstractContextManager
        The display, for a ``with`` statement.
    """
    from ..progress import listening
    if getattr(args, "json", False) or Verbosity.of(args) == Verbosity.QUIET or not sys.stderr.isatty():
        yield
        return
    shown: dict = {}

    def show(text):
        if "progress" not in shown:
            if text is None:
                return
            from rich.console import Console
            from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn
            bar = Progress(SpinnerColumn(), TextColumn("{task.description}", markup=False), TimeElapsedColumn(),
                           console=Console(stderr=True), transient=True)
            bar.start()
            shown["progress"], shown["task"] = bar, bar.add_task(text, total=None)
        shown["progress"].update(shown["task"], description=printable(text or ""))
    try:
        with listening(show):
            yield
    finally:
        if "progress" in shown:
            shown["progress"].stop()
