"""Strict, exact parsing of numbers: the one place where text becomes a rational.

Accepted (the system-file and certificate formats):
  * Python ``int`` (never ``bool``), ``fractions.Fraction``, ``decimal.Decimal``;
  * strings holding an integer (``"-3"``), a fraction (``"2/7"``) or a decimal with optional
    exponent (``"0.1"``, ``"1e-3"``, ``"-2.5E+2"``).

Refused with :class:`RationalParseError`: floats (a binary double is not the decimal a user
wrote; the engine converts floats once, before they reach the kernel), ``nan``, ``inf``,
expressions, ``"1/0"``, booleans, ``None``, and numbers beyond the limits of
:mod:`certificates.limits` (more than ``MAX_DIGITS`` digits, exponent included, or more than
``MAX_ENTRY_BITS`` bits in numerator or denominator; the digit limit also keeps every text below
Python's 4300-digit conversion limit).  Nothing is ever evaluated.
"""
from __future__ import annotations

import re
from decimal import Decimal
from fractions import Fraction
from math import gcd

from .errors import LimitError, RationalParseError
from .limits import MAX_DIGITS, MAX_ENTRY_BITS

__all__ = ["RationalParseError", "parse_rational", "parse_rational_pair", "format_rational"]

_INTEGER = re.compile(r"[+-]?[0-9]+")
_FRACTION = re.compile(r"([+-]?[0-9]+)/([0-9]+)")
_DECIMAL = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?")


def parse_rational(value: object) -> Fraction:
    """An exact rational, or a refusal (module docstring for what is accepted).

    Parameters
    ----------
    value : int, fractions.Fraction, decimal.Decimal or str
        The number as written.

    Returns
    -------
    fractions.Fraction

    Raises
    ------
    RationalParseError
        For anything else, floats included.
    LimitError
        Beyond ``MAX_DIGITS`` digits or ``MAX_ENTRY_BITS`` bits (also a RationalParseError).
    """
    if isinstance(value, bool) or value is None:
        raise RationalParseError(f"{value!r} is not a number")
    if isinstance(value, int):
        return _bounded(Fraction(value))
    if isinstance(value, Fraction):
        return _bounded(value)
    if isinstance(value, Decimal):
        return _of_decimal(value)
    if isinstance(value, float):
        raise RationalParseError(f"{value!r} is a binary float; the kernel reads exact numbers only "
                                 "(write it as a string or a decimal)")
    if isinstance(value, str):
        return _parse_text(value)
    raise RationalParseError(f"{value!r} (a {type(value).__name__}) is not a number")


def parse_rational_pair(value: object) -> tuple[int, int]:
    """The numerator and denominator of :func:`parse_rational` (value): coprime, denominator > 0.

    The way matrix entries are read: text ``"p"`` or ``"p/q"`` (what certificates write) within the
    limits is taken apart directly, five times faster than through ``Fraction``; anything else, and any
    text the direct path would refuse, goes through :func:`parse_rational`, which accepts or refuses it
    with its message.

    Parameters
    ----------
    value : int, fractions.Fraction, decimal.Decimal or str
        The number as written.

    Returns
    -------
    tuple of int
        (numerator, denominator).

    Raises
    ------
    RationalParseError
        As :func:`parse_rational`.
    """
    if type(value) is str and len(value) <= MAX_DIGITS and value.isascii():
        head, slash, tail = value.partition("/")
        body = head[1:] if head[:1] in ("+", "-") else head
        if body.isdigit() and (not slash or tail.isdigit()):      # ASCII digits only: what the regex of p/q accepts
            num = int(head)
            den = int(tail) if slash else 1
            if den:
                if den != 1:
                    g = gcd(num, den)
                    num, den = num // g, den // g
                if _within_bits(num, den):
                    return num, den
    q = parse_rational(value)
    return q.numerator, q.denominator


def _parse_text(text: str) -> Fraction:
    s = text.strip()
    digits = len(s) - sum(s.count(c) for c in "+-./eE")      # what a well-formed number writes besides digits
    if digits > MAX_DIGITS:
        raise LimitError(f"a number written with {digits} digits exceeds the limit MAX_DIGITS = {MAX_DIGITS}")
    if _INTEGER.fullmatch(s):
        return _bounded(Fraction(int(s)))
    m = _FRACTION.fullmatch(s)
    if m:
        den = int(m.group(2))
        if den == 0:
            raise RationalParseError(f"{s!r} has a zero denominator")
        return _bounded(Fraction(int(m.group(1)), den))
    if _DECIMAL.fullmatch(s):
        return _of_decimal(Decimal(s))
    raise RationalParseError(
        f"{s[:40]!r} is not an integer, a fraction p/q or a decimal (expressions are never evaluated)")


def _of_decimal(d: Decimal) -> Fraction:
    if not d.is_finite():
        raise RationalParseError(f"{d} is not a finite number")
    sign, digits, exponent = d.as_tuple()
    if len(digits) + abs(exponent) > MAX_DIGITS:
        raise LimitError(f"{str(d)[:20]}... has {len(digits)} digits and exponent {exponent}: beyond the limit "
                         f"MAX_DIGITS = {MAX_DIGITS}")
    return _bounded(Fraction(d))


def _within_bits(num: int, den: int) -> bool:
    return max(num.bit_length(), den.bit_length()) <= MAX_ENTRY_BITS


def _bounded(q: Fraction) -> Fraction:
    if not _within_bits(q.numerator, q.denominator):
        raise LimitError(f"a number with a {max(q.numerator.bit_length(), q.denominator.bit_length())}-bit "
                         f"numerator or denominator exceeds the limit MAX_ENTRY_BITS = {MAX_ENTRY_BITS}")
    return q


def format_rational(q: Fraction | int) -> str:
    """The text form of a rational in files: ``"3"``, ``"-2/7"``.

    Parameters
    ----------
    q : fractions.Fraction or int
        The number.

    Returns
    -------
    str
    """
    q = Fraction(q)
    return str(q.numerator) if q.denominator == 1 else f"{q.numerator}/{q.denominator}"
