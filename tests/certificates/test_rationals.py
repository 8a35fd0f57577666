from decimal import Decimal
from fractions import Fraction

import pytest
from hypothesis import given, strategies as st

from certificates import RationalParseError, format_rational, parse_rational
from certificates.rationals import parse_rational_pair

pytestmark = pytest.mark.kernel


@pytest.mark.parametrize("text, value", [
    ("3", Fraction(3)), ("-3", Fraction(-3)), ("+7", Fraction(7)), ("2/7", Fraction(2, 7)),
    ("-2/8", Fraction(-1, 4)), ("0.1", Fraction(1, 10)), ("1e-3", Fraction(1, 1000)),
    ("-2.5E+2", Fraction(-250)), (".5", Fraction(1, 2)), (" 4 ", Fraction(4)),
    (1, Fraction(1)), (Decimal("0.3"), Fraction(3, 10)), (Fraction(5, 3), Fraction(5, 3)), (Decimal("1e-3"), Fraction(1, 1000)),
])
def test_accepts_exact_forms(text, value):
    assert parse_rational(text) == value


@pytest.mark.parametrize("bad", [
    "__import__('os')", "1/0", "nan", "inf", "-inf", "1+1", "2**3", "", "1/2/3", "0x10", "1_000",
    True, None, float("nan"), float("inf"), Decimal("NaN"), Decimal("Infinity"), [1], "1e999999", 0.1, 1.0,
    "1" * 5000, "1/" + "3" * 5000, "1e-9999", "7e9999", Decimal("1e9999"), 2 ** 5000, Fraction(1, 2 ** 5000),
])
def test_rejects_everything_else(bad):
    with pytest.raises(RationalParseError):
        parse_rational(bad)


@given(st.fractions())
def test_format_parse_round_trip(q):
    assert parse_rational(format_rational(q)) == q


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_floats_are_refused_at_the_kernels_door(x):
    """A binary float is not the decimal a user wrote: the engine converts (workbench.systems.exact_number)."""
    with pytest.raises(RationalParseError, match="is a binary float"):
        parse_rational(x)


@pytest.mark.parametrize("text, bits_ok", [("9" * 1233, True), ("9" * 1234, False)])
def test_entry_size_limit_boundary_pair(text, bits_ok):
    """MAX_ENTRY_BITS = 4096: 10^1233 - 1 has 4096 bits, 10^1234 - 1 has 4100."""
    from certificates.limits import MAX_ENTRY_BITS
    assert (int(text).bit_length() <= MAX_ENTRY_BITS) == bits_ok
    if bits_ok:
        assert parse_rational(text) == int(text)
    else:
        with pytest.raises(RationalParseError, match="MAX_ENTRY_BITS"):
            parse_rational(text)


# --- parse_rational_pair: the direct path for matrix entries must say exactly what parse_rational says ---

def _pair_or_error(f, value):
    try:
        out = f(value)
    except RationalParseError as exc:
        return type(exc), str(exc)
    return (out.numerator, out.denominator) if isinstance(out, Fraction) else out


ACCEPTED = ["3", "-3", "+7", "2/7", "-2/8", "4/6", "0/5", "-0/3", "0", "12/4", "0.1", " 4 ", "1e-3",
            "9" * 1233 + "/3", "1/" + "9" * 1233, "-" + "2" * 1000 + "/" + "4" * 1000]
REFUSED = ["1/0", "0/0", "-5/0", "9" * 1234, "1/" + "9" * 1234, "3" * 1234 + "/3", "1" * 5000, "1/2/3", "",
           "nan", 0.5, None, True]


@pytest.mark.parametrize("value", ACCEPTED + REFUSED + [5, Fraction(6, 4), Decimal("0.25")])
def test_pair_parse_says_what_parse_rational_says(value):
    assert _pair_or_error(parse_rational_pair, value) == _pair_or_error(parse_rational, value)


@pytest.mark.parametrize("value, pair", [("4/6", (2, 3)), ("-2/8", (-1, 4)), ("0/5", (0, 1)), ("7", (7, 1)),
                                         ("12/4", (3, 1)), ("3" * 1233 + "/3", (int("1" * 1233), 1))])
def test_pair_parse_is_in_lowest_terms(value, pair):
    assert parse_rational_pair(value) == pair


@given(st.integers(-10 ** 40, 10 ** 40), st.integers(0, 10 ** 40), st.sampled_from(["", "+"]))
def test_pair_parse_agrees_on_any_fraction_text(p, q, plus):
    text = (plus if p >= 0 else "") + f"{p}/{q}"
    assert _pair_or_error(parse_rational_pair, text) == _pair_or_error(parse_rational, text)


@given(st.lists(st.lists(st.fractions(), min_size=1, max_size=4), min_size=1, max_size=4)
       .filter(lambda rows: len({len(r) for r in rows}) == 1))
def test_text_rows_is_each_entrys_format_rational(rows):
    """A matrix's file form (exact.text_rows, written from the ground type's numerator and denominator) is
    format_rational of each entry ("3", "-2/7"; zero "0"), and reads back to the same numbers."""
    from certificates import exact

    m = exact.matrix(rows)
    text = exact.text_rows(m)
    assert text == [[format_rational(q) for q in row] for row in rows]
    assert exact.rows_of(exact.matrix(text)) == rows


def test_text_rows_from_sympys_own_rationals():
    """The same text from sympy's PythonMPQ entries (sympy's ground type without python-flint), including a
    negative, an integer and zero."""
    from sympy.external.pythonmpq import PythonMPQ

    from certificates import exact

    class Rows:          # text_rows reads a matrix through to_list() only
        def to_list(self):
            return [[PythonMPQ(-6, 4), PythonMPQ(5, 1)], [PythonMPQ(0, 3), PythonMPQ(7, -21)]]

    assert exact.text_rows(Rows()) == [["-3/2", "5"], ["0", "-1/3"]]
