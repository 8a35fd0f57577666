"""theorems/memo.py: the campaign's memo of repeated certificates and simulations.

The propositions: a key is equal exactly when the content is (a change of one bit, of a type or of a shape gives
another key); outside a campaign every call is made; inside one a repeated call returns the first result
without computing it again; and a campaign's result is the same with the memo as without it."""
import contextlib
import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from certificates import exact
from theorems import memo
from theorems.memo import campaign_scope, exact_key, memoized

# nested data as the memo's arguments hold it: Fractions, ints, floats (every double), strings, lists, tuples, dicts
LEAVES = st.one_of(st.fractions(max_denominator=50), st.integers(-5, 5), st.floats(allow_nan=False),
                   st.text(max_size=3), st.none(), st.booleans())
DATA = st.recursive(LEAVES, lambda inner: st.one_of(st.lists(inner, max_size=3), st.tuples(inner, inner),
                                                    st.dictionaries(st.text(max_size=2), inner, max_size=3)),
                    max_leaves=12)


def _same_content(a, b) -> bool:
    """Equality of content, type for type (1 == 1.0 == True and [1] != (1,) are what a key must tell apart)."""
    if type(a) is not type(b):
        return False
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(_same_content(x, y) for x, y in zip(a, b))
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same_content(a[k], b[k]) for k in a)
    if isinstance(a, float):
        return a.hex() == b.hex()
    return a == b


def _keys_agree(key, a, b) -> bool:
    return (key(a) == key(b)) == _same_content(a, b)


def _variant(v, change: int):
    """``v`` with one small change (``change`` picks it) at its first place that allows it, or the same content
    in new objects (a dict's items in reversed order) where none does."""
    if isinstance(v, (list, tuple)):
        if change == 0 and v:
            return (tuple if isinstance(v, list) else list)(v)          # the same items, the other sequence type
        return type(v)(_variant(x, change) for x in v)
    if isinstance(v, dict):
        return {k: _variant(v[k], change) for k in reversed(list(v))}
    if isinstance(v, bool) or v is None or isinstance(v, str):
        return v
    if isinstance(v, int):
        return float(v) if change == 1 else v
    if isinstance(v, Fraction):
        return float(v) if change == 2 else v
    if isinstance(v, float):
        return math.nextafter(v, math.inf) if change == 3 and math.isfinite(v) else v
    return v


PAIRS = st.tuples(DATA, st.integers(0, 4)).map(lambda vc: (vc[0], _variant(*vc)))


@given(PAIRS)
def test_keys_are_equal_exactly_when_contents_are(pair):
    assert _keys_agree(exact_key, *pair)


def test_the_property_finds_a_key_that_loses_the_type():
    """Negative control: a key by JSON text (a list and a tuple, 1 and 1.0 read alike) fails the property."""
    import json
    from hypothesis import find

    lossy = lambda v: json.dumps(v, default=str, sort_keys=True)       # noqa: E731
    a, b = find(PAIRS, lambda ab: not _keys_agree(lossy, *ab), settings=settings(database=None))
    assert not _same_content(a, b) and lossy(a) == lossy(b)


def test_keys_tell_apart_what_equality_of_numbers_does_not():
    """Each pair compares equal (or prints alike) in Python and means something else to a computation."""
    pairs = [(1, 1.0), (1, True), (Fraction(1, 2), 0.5), (0.0, -0.0), ([1], (1,)), (1.0, 1.0 + 2 ** -52),
             (np.zeros(2), np.zeros(2, dtype=np.float32)), (np.zeros((2, 1)), np.zeros((1, 2))),
             (np.array([0.1]), np.array([0.1 + 2 ** -56])),
             (exact.matrix([[Fraction(1, 3)]]), exact.matrix([[Fraction(1, 3) + Fraction(1, 10 ** 30)]])),
             (exact.matrix([[1, 2]]), exact.matrix([[1], [2]])), (np.float32(0.5), np.float64(0.5))]
    for a, b in pairs:
        assert exact_key(a) != exact_key(b), (a, b)
    # numpy's repr rounds to 8 digits: a key made of it would call these two equal (the negative control)
    a, b = np.array([0.1]), np.array([0.1 + 2 ** -56])
    assert repr(a) == repr(b) and exact_key(a) != exact_key(b)


# exact matrices as a plant holds them: small rationals, and a variant with one entry changed (its numerator and
# denominator swapped, its sign, its numerator or denominator moved by one) or the same entries in a new matrix
EXACT = st.tuples(st.integers(1, 3), st.integers(1, 3)).flatmap(
    lambda rc: st.tuples(st.lists(st.lists(st.fractions(-4, 4, max_denominator=6), min_size=rc[1], max_size=rc[1]),
                                  min_size=rc[0], max_size=rc[0]),
                         st.integers(0, 4), st.integers(0, rc[0] * rc[1] - 1)))


def _entry_changed(rows, change: int, at: int):
    flat = [v for row in rows for v in row]
    v = flat[at]
    flat[at] = [v if v == 0 else 1 / v, -v, Fraction(v.numerator + 1, v.denominator),
                Fraction(v.numerator, v.denominator + 1), v][change]
    cols = len(rows[0])
    return [flat[i:i + cols] for i in range(0, len(flat), cols)]


@given(EXACT)
def test_exact_matrices_have_equal_keys_exactly_when_their_entries_are(data):
    rows, change, at = data
    a, b = exact.matrix(rows), exact.matrix(_entry_changed(rows, change, at))
    assert (exact_key(a) == exact_key(b)) == (a.shape == b.shape and a.to_list() == b.to_list())


def test_the_matrix_property_finds_a_key_without_denominators():
    """Negative control: a key of the numerators alone calls 1/2 and 1/3 alike, and the property finds it."""
    from hypothesis import Phase, find

    lossy = lambda m: (m.shape, tuple(int(e.numerator) for e in m.to_list_flat()))     # noqa: E731

    def agrees(data):
        rows, change, at = data
        a, b = exact.matrix(rows), exact.matrix(_entry_changed(rows, change, at))
        return (lossy(a) == lossy(b)) == (a.to_list() == b.to_list())

    found = find(EXACT, lambda d: not agrees(d), settings=settings(database=None, max_examples=2000,
                                                                       phases=[Phase.generate]))
    assert not agrees(found)


def test_keys_of_equal_objects_are_equal():
    m1, m2 = exact.matrix([[Fraction(1, 3), 2]]), exact.matrix([[Fraction(2, 6), 2]])
    assert exact_key(m1) == exact_key(m2)
    assert exact_key(np.arange(3.0)) == exact_key(np.arange(3.0))


def test_code_has_no_key():
    with pytest.raises(TypeError):
        exact_key(lambda: 1)
    with pytest.raises(TypeError):
        exact_key(object())


def _counting():
    calls = []

    def compute(value):
        calls.append(value)
        return {"value": value}
    return calls, compute


def test_outside_a_campaign_every_call_is_made():
    calls, compute = _counting()
    for _ in range(3):
        memoized("simulation", lambda: compute(1), (1,))
    assert calls == [1, 1, 1]


def test_inside_a_campaign_a_repeat_returns_the_first_result():
    calls, compute = _counting()
    with campaign_scope():
        first = memoized("simulation", lambda: compute(1), (Fraction(1, 2), [0.5]))
        again = memoized("simulation", lambda: compute(1), (Fraction(1, 2), [0.5]))
        other = memoized("simulation", lambda: compute(2), (Fraction(1, 2), [0.5 + 2 ** -53]))
        kind = memoized("certificate", lambda: compute(3), (Fraction(1, 2), [0.5]))
    assert again is first and other is not first and kind is not first
    assert calls == [1, 2, 3]
    memoized("simulation", lambda: compute(4), (Fraction(1, 2), [0.5]))      # the campaign ended: computed
    assert calls == [1, 2, 3, 4]


def test_the_memo_keeps_its_last_entries_only():
    calls, compute = _counting()
    size = memo.MEMO_SIZES["certificate"]
    with campaign_scope():
        for i in range(size + 1):
            memoized("certificate", lambda i=i: compute(i), (i,))
        memoized("certificate", lambda: compute(0), (0,))          # dropped: computed again
        memoized("certificate", lambda: compute(size), (size,))    # kept
    assert calls == list(range(size + 1)) + [0]


def test_arguments_without_a_key_are_computed_every_time():
    calls, compute = _counting()
    with campaign_scope():
        for _ in range(2):
            memoized("simulation", lambda: compute(1), (lambda: 0,))
    assert calls == [1, 1]


def test_a_memoized_result_cannot_be_written_through():
    class Result:
        def __init__(self):
            self.x = np.zeros(3)
    with campaign_scope():
        r = memoized("simulation", Result, (1,))
        with pytest.raises(ValueError):
            r.x[0] = 1.0


def test_shared_arguments_are_keyed_by_content_too():
    """Two distinct objects with the same content share an entry; a different content does not."""
    from workbench.model.signals import Piece, PiecewiseAffine
    calls, compute = _counting()
    u1 = PiecewiseAffine([Piece(Fraction(0), (Fraction(1),), (Fraction(0),))])
    u2 = PiecewiseAffine([Piece(Fraction(0), (Fraction(1),), (Fraction(0),))])
    u3 = PiecewiseAffine([Piece(Fraction(0), (Fraction(1),), (Fraction(1, 10 ** 9),))])
    with campaign_scope():
        for u in (u1, u2, u3, u1):
            memoized("simulation", lambda: compute(1), (), shared=(u,))
    assert calls == [1, 1]


@pytest.mark.theorem5
def test_a_campaign_is_the_same_with_and_without_the_memo(monkeypatch):
    """theorem5 (jumps, the forced jump's pre-run, accuracy runs) at a fixed seed: the same result field for
    field, and the memo was used (else this would compare a campaign with itself)."""
    from theorems import theorem5

    hits = []
    real = memo.campaign_scope

    @contextlib.contextmanager
    def counted():
        with real():
            yield
            hits.append(dict(memo._SCOPE.get().hits))

    monkeypatch.setattr(memo, "campaign_scope", counted)
    with_memo = theorem5.campaign(examples=60, seed=5)
    monkeypatch.setattr(memo, "campaign_scope", contextlib.nullcontext)
    without = theorem5.campaign(examples=60, seed=5)
    assert sum(h["certificate"] for h in hits) > 0 and sum(h["simulation"] for h in hits) > 0, hits
    assert with_memo.examples == without.examples == 60
    for field in vars(without):
        a, b = getattr(with_memo, field), getattr(without, field)
        same = a == b or (isinstance(a, float) and math.isnan(a) and math.isnan(b))
        assert same, field
