"""Memos of a campaign's repeated work on identical data.

Hypothesis's mutations change one part of an example and keep the rest, so a campaign asks for the same thing
again and again: in theorem5 at 1000 examples (seed 1, hypothesis 6.177.3), 564 of the 1021 certificates the
instances ask the kernel for are of a plant and witness asked for before (511 of them by the example just
before), and 475 of the 2897 simulations repeat one already run; together 2.1 CPU s of the campaign's 33
(docs/benchmarks.md).  Inside a campaign (:func:`campaign_scope`, entered by
:func:`theorems.campaigns.run_campaign`) such calls are memoized on the exact content of their arguments: the
answer for identical data is the answer already computed, so a campaign's examples, verdicts and figures are
those it had without the memo.  Outside a campaign nothing is memoized (a test that replaces a function sees
every call).

A key is the exact content of the arguments (:func:`exact_key`): integers, Fractions, strings, floats by their
``repr`` (which reads back to the same double), numpy arrays by dtype, shape and bytes, exact matrices by their
entries, dataclasses field by field (and by their public attributes beyond the fields; a private one is a cache
of the fields) and other objects attribute by attribute, each with its type's name.  A value it cannot key (a
function, an object without attributes it knows) raises TypeError, and the call is then made as if there were no
memo: two different arguments are never given one key.

Arguments passed as ``shared`` (a plant, an input, a map: built once per example and passed to each of its
calls) are keyed once per object and then by identity, the object held so that its id is not reused: they must
not change after they are built (``System`` and ``SeparableMap`` are frozen dataclasses; a ``PiecewiseAffine``
is never changed after its constructor).  What a call depends on beside its arguments is fixed for the scope's
life: run_campaign enters it inside ``compiled_loop_preferred()`` and ``single_blas_thread``, and each chunk of a
campaign (one run_campaign) has its own.

The results are shared between the calls that ask for them: callers treat them as values (the campaigns'
checks read trajectories and certificates, never write them; a memoized trajectory's arrays are read-only,
so a write would raise rather than change another example's data).
"""
from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import functools
import itertools
import types
from collections import OrderedDict
from fractions import Fraction
from typing import Callable

import numpy as np

__all__ = ["exact_key", "campaign_scope", "memoized", "MEMO_SIZES"]

# entries kept per kind (least recently used dropped): a repeat is almost always of one of the last few calls
# (theorem5, 1000 examples, seed 1: 544 of the 564 repeated certificates came within 4 calls of the one they
# repeat, 389 of the 475 repeated simulations within 4 calls of their kind and 399 within 16)
MEMO_SIZES = {"certificate": 4, "simulation": 8}

_MISSING = object()
_SCOPE: contextvars.ContextVar = contextvars.ContextVar("campaign_memo", default=None)


def exact_key(obj) -> tuple:
    """A hashable key equal for two arguments exactly when their contents are (module docstring).

    Parameters
    ----------
    obj : object
        The argument.

    Returns
    -------
    tuple

    Raises
    ------
    TypeError
        For a value the key cannot describe exactly.
    """
    keyer = _KEYERS.get(type(obj))
    if keyer is None:
        keyer = _KEYERS[type(obj)] = _keyer_of(type(obj))
    return keyer(obj)


def _sequence(obj) -> tuple:
    return (type(obj).__name__, tuple(map(exact_key, obj)))


def _mapping(obj) -> tuple:
    items = ((exact_key(k), exact_key(v)) for k, v in obj.items())
    return ("dict", tuple(sorted(items, key=lambda kv: repr(kv[0]))))


def _array(obj) -> tuple:
    if obj.dtype == object:
        return ("ndarray-object", obj.shape, tuple(map(exact_key, obj.ravel().tolist())))
    return ("ndarray", obj.dtype.str, obj.shape, np.ascontiguousarray(obj).tobytes())


def _domain_matrix(obj) -> tuple:
    elements = obj.to_list_flat()
    if obj.domain.is_QQ or obj.domain.is_ZZ:
        # a rational by its reduced numerator and denominator, as ints: hashing flint's fmpq itself builds a
        # Python Fraction per entry (Python's numeric hash), which was half of the cost of keying a plant
        flat = tuple(x for e in elements for x in (int(e.numerator), int(e.denominator)))
        return ("DomainMatrix", str(obj.domain), obj.shape, flat)
    # another domain's own elements: hashable, and equal only when equal
    return ("DomainMatrix", str(obj.domain), obj.shape, tuple(elements))


def _keyer_of(cls) -> Callable:
    """How to key a value of type ``cls`` (by type itself, not isinstance: a subclass of int, float or list may
    mean something else, and a subclass's attributes are its own)."""
    from sympy.polys.matrices import DomainMatrix

    if cls in (list, tuple):
        return _sequence
    if cls is dict:
        return _mapping
    if cls is np.ndarray:
        return _array
    if cls is DomainMatrix:
        return _domain_matrix
    if issubclass(cls, np.generic):
        return lambda v: ("numpy", v.dtype.str, exact_key(v.item()))
    name = f"{cls.__module__}.{cls.__qualname__}"
    if dataclasses.is_dataclass(cls) and not hasattr(cls, "__slots__"):
        names = tuple(f.name for f in dataclasses.fields(cls))
        return lambda v: (name, tuple(map(exact_key, [getattr(v, f) for f in names])), _extra(v, names))
    if issubclass(cls, _CODE) or not hasattr(cls, "__dict__") or hasattr(cls, "__slots__"):
        return _refused
    return lambda v: (name, tuple((k, exact_key(a)) for k, a in sorted(vars(v).items())))


def _extra(obj, names) -> tuple:
    """A dataclass's public attributes beyond its fields, keyed too; the private ones are caches of the fields
    (System's ``_float_views``, filled by ``num``: keying them would make a system's key change with its use)."""
    more = [k for k in vars(obj) if k not in names and not k.startswith("_")]
    return tuple((k, exact_key(vars(obj)[k])) for k in sorted(more))


def _refused(obj):
    raise TypeError(f"no exact key for a {type(obj).__name__}")


# code is keyed by nothing it holds: a function's behaviour is not in its attributes
_CODE = (type, types.FunctionType, types.MethodType, types.BuiltinFunctionType, types.ModuleType, functools.partial)

_KEYERS: dict = {type(None): lambda v: ("None",), bool: lambda v: ("bool", v), int: lambda v: ("int", v),
                 str: lambda v: ("str", v), float: lambda v: ("float", repr(v)),
                 Fraction: lambda v: ("Fraction", v.numerator, v.denominator)}


class _Scope:
    """One campaign's memos (an LRU per kind) and the keys of the immutable objects it has seen (by identity,
    each held so that its id cannot be reused by another object while the entry lives)."""

    def __init__(self):
        self.memos = {kind: OrderedDict() for kind in MEMO_SIZES}
        self.keys: dict = {}            # id -> (object, its number)
        self.numbers: dict = {}         # exact key -> the number standing for it (a big key hashed once)
        self.count = itertools.count()  # numbers are never reused: forgetting a key can only cost a miss
        self.hits = {kind: 0 for kind in MEMO_SIZES}

    def key_of(self, obj) -> int:
        """The number standing for ``obj``'s exact key (equal numbers: equal keys)."""
        entry = self.keys.get(id(obj))
        if entry is not None and entry[0] is obj:
            return entry[1]
        key = exact_key(obj)
        number = self.numbers.get(key)
        if number is None:
            if len(self.numbers) > 256:
                self.numbers.clear()
            number = self.numbers[key] = next(self.count)
        if len(self.keys) > 64:
            self.keys.clear()
        self.keys[id(obj)] = (obj, number)
        return number


@contextlib.contextmanager
def campaign_scope():
    """Memoize :func:`memoized` calls until the block ends (one campaign, or one chunk of one)."""
    token = _SCOPE.set(_Scope())
    try:
        yield
    finally:
        _SCOPE.reset(token)


def _frozen(result):
    """The result with its numpy arrays made read-only (a shared trajectory cannot be written through)."""
    for value in getattr(result, "__dict__", {}).values():
        if isinstance(value, np.ndarray):
            value.flags.writeable = False
    return result


def memoized(kind: str, compute: Callable[[], object], args: tuple, shared: tuple = ()):
    """``compute()``, or inside a campaign the result of an earlier call of the same kind on the same ``args``.

    Parameters
    ----------
    kind : str
        A key of MEMO_SIZES.
    compute : callable
        The call, without arguments.
    args : tuple
        Everything the result depends on (keyed by :func:`exact_key`).
    shared : tuple
        Arguments that are immutable and passed again and again as the same object (a frozen System, a map):
        keyed once per object.

    Returns
    -------
    object
    """
    scope = _SCOPE.get()
    if scope is None:
        return compute()
    try:
        key = (tuple(scope.key_of(s) for s in shared), exact_key(args))
    except TypeError:
        return compute()
    memo = scope.memos[kind]
    found = memo.get(key, _MISSING)
    if found is not _MISSING:
        memo.move_to_end(key)
        scope.hits[kind] += 1
        return found
    result = _frozen(compute())
    memo[key] = result
    if len(memo) > MEMO_SIZES[kind]:
        memo.popitem(last=False)
    return result
