"""Text that reaches the terminal: every string that comes from a file or the command line (system names,
file names, keys) is printed with its control characters escaped, so that no file can move the cursor,
recolour the screen or forge a line above the truthful one."""
from __future__ import annotations

__all__ = ["printable"]


def printable(text: str, *, keep_newlines: bool = False) -> str:
    """``text`` with every non-printable character written as its Python escape (``\\x1b``, ``\\u202e``).

    Parameters
    ----------
    text : str
        The text.
    keep_newlines : bool
        Leave ``\\n`` as it is (multi-line messages of the workbench's own).

    Returns
    -------
    str
    """
    text = str(text)
    if text.isprintable():
        return text
    return "".join(ch if ch.isprintable() or (keep_newlines and ch == "\n") else repr(ch)[1:-1] for ch in text)
