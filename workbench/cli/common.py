"""What the commands share: the console (no markup: user text is printed as written), tables, file names."""
from __future__ import annotations

from pathlib import Path

from ..errors import InputError

__all__ = ["console", "free_path", "claims_table", "print_proposition"]


def console():
    """A rich console that prints text as written (markup off)."""
    from rich.console import Console
    # markup=False: names, paths, statuses and claim names are user text (or contain brackets), never markup
    return Console(highlight=False, soft_wrap=True, markup=False)


def free_path(path: Path) -> Path:
    """``path``, or ``path`` with -1, -2, ... so that no existing file is overwritten.

    Parameters
    ----------
    path : pathlib.Path
        The wished-for file.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    InputError
        When 10,000 names are taken.
    """
    if not path.exists():
        return path
    for i in range(1, 10_000):
        cand = path.with_name(f"{path.stem}-{i}{path.suffix}")
        if not cand.exists():
            return cand
    raise InputError("no free file name", file=str(path))


def claims_table(title: str, claims, margins: dict | None = None):
    """A table of claims (and margins) for the terminal.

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
    table = Table(title=Text(title), show_lines=False)
    table.add_column("claim")
    table.add_column("holds", justify="center")
    for c in claims:
        table.add_row(Text(c.name), Text("yes", style="green") if c.holds else Text("NO", style="bold red"))
    if margins:
        for k, v in margins.items():
            table.add_row(Text(f"{k} = {v}"), Text(f"~{float(v):.6g}"))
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
