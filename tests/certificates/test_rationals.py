from decimal import Decimal
from fractions import Fraction

import pytest
from hypothesis import given, strategies as st

from certificates import RationalParseError, format_rational, parse_rational

pytestmark = pytest.mark.kernel


@pytest.mark.parametrize("text, value", [
    ("3", Fraction(3)), ("-3", Fraction(-3)), ("+7", Fraction(7)), ("2/7", Fraction(2, 7)),
    ("-2/8", Fraction(-1, 4)), ("0.1", Fraction(1, 10)), ("1e-3", Fraction(1, 1000)),
    ("-2.5E+2", Fraction(-250)), (".5", Fraction(1, 2)), (" 4 ", Fraction(4)),
    (0.1, Fraction(1, 10)), (1, Fraction(1)), (Decimal("0.3"), Fraction(3, 10)), (Fraction(5, 3), Fraction(5, 3)),
])
def test_accepts_exact_forms(text, value):
    assert parse_rational(text) == value


@pytest.mark.parametrize("bad", [
    "__import__('os')", "1/0", "nan", "inf", "-inf", "1+1", "2**3", "", "1/2/3", "0x10", "1_000",
    True, None, float("nan"), float("inf"), Decimal("NaN"), Decimal("Infinity"), [1], "1e999999",
])
def test_rejects_everything_else(bad):
    with pytest.raises(RationalParseError):
        parse_rational(bad)


@given(st.fractions())
def test_format_parse_round_trip(q):
    assert parse_rational(format_rational(q)) == q


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_float_means_its_decimal_repr(x):
    assert parse_rational(x) == Fraction(Decimal(repr(x)))
