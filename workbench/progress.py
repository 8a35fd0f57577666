"""The phases of long work, named where the work is done and shown by whoever listens (the command line's status
line on a terminal); without a listener a phase costs a function call and shows nothing.

    with phase("solving LMI (30) with CLARABEL (n = 60)"):
        ...

A listener is a callable receiving the running phases' text when one starts or ends (``None`` when the outermost
ends); :func:`listening` installs one for the duration of a block.  Phases nest: the text is the outer phase and
the innermost one, ``"outer > inner"``.
"""
from __future__ import annotations

import threading
from contextlib import contextmanager
from typing import Callable, Iterator

__all__ = ["phase", "listening", "note"]

_LISTENERS: list[Callable[[str | None], None]] = []
_STACK = threading.local()


def _tell() -> None:
    stack = getattr(_STACK, "names", None) or []
    text = " > ".join(stack if len(stack) <= 2 else [stack[0], stack[-1]]) or None
    for f in list(_LISTENERS):
        f(text)


@contextmanager
def phase(text: str) -> Iterator[None]:
    """Announce a phase of work for its duration (module docstring).

    Parameters
    ----------
    text : str
        What is being done, for a person ("rounding to 8 digits and checking exactly").

    Returns
    -------
    contextlib.AbstractContextManager
        The phase, for a ``with`` statement.
    """
    stack = getattr(_STACK, "names", None)
    if stack is None:
        stack = _STACK.names = []
    stack.append(text)
    _tell()
    try:
        yield
    finally:
        stack.pop()
        _tell()


def note(text: str) -> None:
    """Update the current phase's text (a step count, the start being tried) without opening a new phase.

    Parameters
    ----------
    text : str
        The new text.
    """
    stack = getattr(_STACK, "names", None)
    if stack:
        stack[-1] = text
        _tell()


@contextmanager
def listening(callback: Callable[[str | None], None]) -> Iterator[None]:
    """Send every phase's text to ``callback`` while the block runs.

    Parameters
    ----------
    callback : callable
        Called with the phase's text, or None when no phase is running.

    Returns
    -------
    contextlib.AbstractContextManager
        The listening, for a ``with`` statement.
    """
    _LISTENERS.append(callback)
    try:
        yield
    finally:
        _LISTENERS.remove(callback)
