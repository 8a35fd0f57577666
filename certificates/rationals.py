"""Strict, exact parsing of numbers: the one place where text becomes a rational.

Accepted (contract, "System files"):
  * Python ``int`` (never ``bool``), ``fractions.Fraction``, ``decimal.Decimal``;
  * strings holding an integer (``"-3"``), a fraction (``"2/7"``) or a decimal
    with optional exponent (``"0.1"``, ``"1e-3"``, ``"-2.5E+2"``);
  * Python ``float``: read as the decimal it is written as (``repr``), so ``0.1`` is
    1/10, not the nearest binary double.  File readers should pass
    ``parse_float=decimal.Decimal`` to the TOML/JSON parser so the written digits
    arrive untouched.

Rejected with :class:`RationalParseError`: anything else (``nan``, ``inf``,
expressions, ``"1/0"``, booleans, ``None``).  Nothing is ever evaluated.
"""
from __future__ import annotations

import re
from decimal import Decimal
from fractions import Fraction

__all__ = ["RationalParseError", "parse_rational", "format_rational"]

_INTEGER = re.compile(r"[+-]?[0-9]+")
_FRACTION = re.compile(r"([+-]?[0-9]+)/([0-9]+)")
_DECIMAL = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?")
_MAX_TEXT = 100_000  # digits beyond this are a mistake or an attack, not data
_MAX_EXPONENT = 10_000


class RationalParseError(ValueError):
    """A value that is not an exactly readable rational number."""


def parse_rational(value: object) -> Fraction:
    """Return ``value`` as an exact :class:`Fraction` or raise :class:`RationalParseError`."""
    if isinstance(value, bool) or value is None:
        raise RationalParseError(f"{value!r} is not a number")
    if isinstance(value, int):
        return Fraction(value)
    if isinstance(value, Fraction):
        return value
    if isinstance(value, Decimal):
        if not value.is_finite():
            raise RationalParseError(f"{value} is not a finite number")
        return _fraction_of_decimal(value)
    if isinstance(value, float):
        if value != value or value in (float("inf"), float("-inf")):
            raise RationalParseError(f"{value!r} is not a finite number")
        return _fraction_of_decimal(Decimal(repr(value)))
    if isinstance(value, str):
        return _parse_text(value)
    raise RationalParseError(f"{value!r} (a {type(value).__name__}) is not a number")


def _parse_text(text: str) -> Fraction:
    s = text.strip()
    if not s or len(s) > _MAX_TEXT:
        raise RationalParseError(f"{text[:40]!r} is not a number")
    if _INTEGER.fullmatch(s):
        return Fraction(int(s))
    m = _FRACTION.fullmatch(s)
    if m:
        den = int(m.group(2))
        if den == 0:
            raise RationalParseError(f"{text!r} has a zero denominator")
        return Fraction(int(m.group(1)), den)
    if _DECIMAL.fullmatch(s):
        return _fraction_of_decimal(Decimal(s))
    raise RationalParseError(
        f"{text[:40]!r} is not an integer, a fraction p/q or a decimal (expressions are never evaluated)")


def _fraction_of_decimal(d: Decimal) -> Fraction:
    if abs(d.as_tuple().exponent) > _MAX_EXPONENT:
        raise RationalParseError(f"{d} has an exponent beyond +-{_MAX_EXPONENT}")
    return Fraction(d)


def format_rational(q: Fraction | int) -> str:
    """The contract's text form of a rational: ``"3"``, ``"-2/7"``."""
    q = Fraction(q)
    return str(q.numerator) if q.denominator == 1 else f"{q.numerator}/{q.denominator}"
