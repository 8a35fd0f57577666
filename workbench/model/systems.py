"""System data: the plants of the paper, read exactly from TOML/JSON files or built from arrays.

Forms (contract, "System files"):
  * ``lcs``:  x' = A x + G w + B u,  z = H x + E u + F,  0 <= w _|_ z >= 0          (paper (21))
  * ``lure``: x' = A x - G w + B u,  w in rho(H x - D w + E u)                     (paper (13), (41))
Both forms share the triple (A, G, H) whose strict passivity (5) the designs of Section 4 need:
for (21) the complementarity multiplier is w = -lambda with lambda in N(R_+^l; z) (paper (22)-(24)).

Every number is read exactly (:func:`certificates.parse_rational`); a float in a file means the
decimal written there, because the parsers are given ``parse_float=Decimal``.
"""
from __future__ import annotations

import json
import tomllib
from dataclasses import dataclass, field
from functools import cached_property
from decimal import Decimal
from fractions import Fraction
from pathlib import Path
from typing import Any, Mapping

import numpy as np
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from certificates import KernelError, exact
from certificates.limits import MAX_CHANNELS, MAX_MULTIPLIERS, MAX_STATES
from certificates.rationals import parse_rational

from ..errors import InputError
from .numbers import check_float_range, checked_float, exact_number, float_view

__all__ = ["System", "NumericSystem", "load_system", "system_from_arrays", "system_from_statespace", "FORMS",
           "read_data_file", "FORM_TEXT", "mapping_record"]

FORMS = ("lcs", "lure")
MATRIX_KEYS = ("A", "B", "C", "G", "H", "E", "F", "D")
VECTOR_KEYS = ("F",)
TOP_KEYS = ("name", "form", "description", "matrices", "initial", "mapping", "noise", "disturbance")


@dataclass(frozen=True, repr=False)
class System:
    """A Lur'e system or LCS with exact data.  Matrices are exact ``DomainMatrix`` over QQ;
    :meth:`num` gives the float view used by the untrusted numerics."""

    form: str
    A: Any
    G: Any
    H: Any
    C: Any
    B: Any
    E: Any
    F: Any          # l x 1
    D: Any | None = None
    name: str = ""
    x0: tuple[Fraction, ...] | None = None
    xhat0: tuple[Fraction, ...] | None = None
    mapping: Mapping[str, Any] = field(default_factory=dict)
    source: str = ""
    Bd: Any | None = None           # [disturbance] Bd: x' = ... + Bd d (n x q), observer-robust
    d_max: Fraction | None = None   # [disturbance] d_max: the stated bound on |d(t)|
    v_max: Fraction | None = None   # [noise] v_max: the stated bound on |v(t)|, y = C x + v

    @property
    def n(self) -> int:
        """The number of states."""
        return self.A.shape[0]

    @property
    def l(self) -> int:  # noqa: E743 - the paper's name for the multiplier dimension
        """The number of multiplier pairs (w, z)."""
        return self.G.shape[1]

    @property
    def p(self) -> int:
        """The number of measured outputs."""
        return self.C.shape[0]

    @property
    def m(self) -> int:
        """The number of inputs."""
        return self.B.shape[1]

    def num(self, key: str) -> np.ndarray:
        """Float view of matrix ``key`` (the exact data stays the reference).

        Parameters
        ----------
        key : str
            One of A, B, C, G, H, E, F, D.

        Returns
        -------
        numpy.ndarray
            A new array each call (the view is converted once per system and copied: callers may write to it).
        """
        views = self.__dict__.setdefault("_float_views", {})      # the dataclass is frozen; its data never change
        view = views.get(key)
        if view is None:
            view = views[key] = float_view(getattr(self, key))
        return view.copy()

    def summary(self) -> str:
        """One line: name (control characters escaped), form and dimensions.

        Returns
        -------
        str
        """
        from ..text import printable
        return f"{printable(self.name) or 'system'} ({self.form}, n={self.n}, l={self.l}, p={self.p}, m={self.m})"

    @property
    def numeric(self) -> "NumericSystem":
        """The matrices as numpy float arrays (``system.numeric.A``); the exact data stays the reference."""
        return NumericSystem(**{k: (None if getattr(self, k) is None else self.num(k)) for k in MATRIX_KEYS})

    def to_statespace(self):
        """The linear part (A, B, C, 0) as a ``control.StateSpace`` (floats; the multiplier channel G w is
        not part of it), signals named u1 .., y1 .., x1 .. (the observer's inputs carry the same names).

        Returns
        -------
        control.StateSpace
        """
        import control
        x = [f"x{i + 1}" for i in range(self.n)]
        return control.ss(self.num("A"), self.num("B"), self.num("C"), np.zeros((self.p, self.m)), states=x,
                          inputs=[f"u{i + 1}" for i in range(self.m)], outputs=[f"y{i + 1}" for i in range(self.p)],
                          name=self.name or "plant")

    def record(self) -> dict:
        """The system as a certificate writes it (format v1.2, docs/formats.md): form, name, every matrix as
        exact text and the map exactly, every parameter stated (the kernel reads it with
        :func:`certificates.files.parse_system` and reduces it to its canonical form).

        Returns
        -------
        dict
        """
        out = {"form": self.form, "name": self.name,
               **{k: exact.text_rows(getattr(self, k)) for k in ("A", "G", "H", "C", "B", "E", "F")}}
        if self.D is not None:
            out["D"] = exact.text_rows(self.D)
        if self.Bd is not None:
            out["Bd"] = exact.text_rows(self.Bd)
        mapping = mapping_record(self)
        if mapping is not None:
            out["mapping"] = mapping
        return out

    @cached_property
    def parsed(self) -> dict:
        """The kernel's reading of :meth:`record`.

        Returns
        -------
        dict
            Exact matrices and ``canonical`` (:func:`certificates.files.parse_system`).
        """
        from certificates.files import parse_system
        return parse_system(self.record())

    @property
    def effective_E(self):
        """The constraint's input feedthrough as a translation of z (the canonical E: the plant's E, or for a
        polyhedral map the E with N = M E), the E of the triple (A + BM, G, H + EM) and of the loop's H_cl;
        None when the map's set does not move by a translation (Theorem 6 and the loop routes do not apply).

        Returns
        -------
        sympy.polys.matrices.DomainMatrix or None
        """
        return self.canonical.E

    @property
    def canonical(self):
        """The canonical data every proposition and both integrator loops use (:mod:`certificates.canonical`):
        E and the map's N together, F, D and the map on z = H x, whatever the file's spelling.

        Returns
        -------
        certificates.canonical.Canonical
        """
        return self.parsed["canonical"]

    def _repr_html_(self) -> str:
        from html import escape
        rows = "".join(f"<tr><td><b>{k}</b></td><td><code>{escape(str(exact.text_rows(getattr(self, k))))}"
                       f"</code></td></tr>" for k in MATRIX_KEYS if getattr(self, k) is not None)
        return (f"<b>{escape(self.summary())}</b><br><i>{escape(FORM_TEXT[self.form])}</i>"
                f"<table>{rows}</table>")

    def __repr__(self) -> str:
        return f"System({self.summary()}{', source=' + repr(self.source) if self.source else ''})"


@dataclass(frozen=True)
class NumericSystem:
    """Float views of a system's matrices (:attr:`System.numeric`); D is None without feedthrough."""
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    G: np.ndarray
    H: np.ndarray
    E: np.ndarray
    F: np.ndarray
    D: np.ndarray | None = None


FORM_TEXT = {"lcs": "x' = A x + G w + B u, z = H x + E u + F, 0 <= w _|_ z >= 0 (paper (21))",
             "lure": "x' = A x - G w + B u, w in rho(H x - D w + E u) (paper (13), (41))"}


def read_data_file(path: Path) -> object:
    """A TOML file, or JSON by its ``.json`` suffix, read strictly: numbers exact (TOML/JSON floats as the
    decimal written), JSON without duplicate keys, nesting and number sizes within the kernel's limits.

    Parameters
    ----------
    path : pathlib.Path
        The file.

    Returns
    -------
    object

    Raises
    ------
    InputError
        One line naming the file and what is wrong.
    """
    from certificates import KernelError, parse_json
    from certificates.files import json_depth
    from certificates.limits import MAX_DEPTH, MAX_FILE_BYTES

    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise InputError(f"cannot read ({exc.strerror})", file=str(path)) from None
    if len(raw) > MAX_FILE_BYTES:
        raise InputError(f"larger than the limit MAX_FILE_BYTES = {MAX_FILE_BYTES}", file=str(path))
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError("not UTF-8 text", file=str(path)) from None
    if Path(path).suffix.lower() == ".json":
        try:
            return parse_json(text)
        except KernelError as exc:
            raise InputError(str(exc), file=str(path)) from None
    try:
        data = tomllib.loads(text, parse_float=Decimal)
    except RecursionError:
        raise InputError(f"nesting deeper than the limit MAX_DEPTH = {MAX_DEPTH}", file=str(path)) from None
    except ValueError as exc:        # TOMLDecodeError, and integers beyond Python's 4300-digit conversion limit
        raise InputError(f"malformed TOML: {' '.join(str(exc).split())[:200]}", file=str(path)) from None
    if json_depth(data) > MAX_DEPTH:
        raise InputError(f"nesting deeper than the limit MAX_DEPTH = {MAX_DEPTH}", file=str(path))
    return data


def load_system(path: str | Path) -> System:
    """Read a system file (TOML, or JSON by its ``.json`` suffix) exactly and validate it.

    Parameters
    ----------
    path : str or pathlib.Path
        The file (schema: docs/formats.md).

    Returns
    -------
    System

    Raises
    ------
    InputError
        Naming the file, the key and what is wrong.
    """
    path = Path(path)
    data = read_data_file(path)
    if not isinstance(data, dict):
        raise InputError("top level must be a table/object", file=str(path))
    return _system_from_mapping(data, source=str(path))


def _matrix(value: Any, key: str, src: str, vector: bool = False):
    if isinstance(value, DomainMatrix):         # exact already (system_from_arrays): no number to read
        if not value.domain.is_QQ and not value.domain.is_ZZ:
            raise InputError(f"a DomainMatrix over {value.domain}, not over QQ", file=src, key=key)
        m = (value.convert_to(QQ) if value.domain.is_ZZ else value).to_dense()     # as exact.matrix gives them
        if min(m.shape) == 0:
            raise InputError("must be a non-empty list of rows", file=src, key=key)
        check_float_range(m, key=key, file=src)
        return m
    if vector and isinstance(value, list) and all(not isinstance(v, list) for v in value):
        value = [[v] for v in value]
    if not isinstance(value, list) or not value:
        raise InputError("must be a non-empty list of rows", file=src, key=key)
    if not all(isinstance(r, list) for r in value):
        value = [value] if not vector else value  # a single row written flat, e.g. C = [2, 2]
    try:
        m = exact.matrix([[exact_number(v) for v in row] if isinstance(row, list) else row for row in value])
    except KernelError as exc:
        raise InputError(str(exc), file=src, key=key) from None
    check_float_range(m, key=key, file=src)
    return m


def _vector(value: Any, key: str, src: str, length: int) -> tuple[Fraction, ...]:
    if not isinstance(value, list):
        raise InputError("must be a list of numbers", file=src, key=key)
    if len(value) != length:
        raise InputError(f"has {len(value)} entries, expected {length}", file=src, key=key)
    out = []
    for i, v in enumerate(value):
        try:
            out.append(parse_rational(exact_number(v)))
        except KernelError as exc:
            raise InputError(f"entry {i}: {exc}", file=src, key=key) from None
        checked_float(out[-1], key=f"{key}[{i}]", file=src)
    return tuple(out)


def _system_from_mapping(data: Mapping[str, Any], source: str = "") -> System:
    src = source or "<system>"
    unknown_top = sorted(set(data) - set(TOP_KEYS))
    if unknown_top:
        raise InputError(f"unknown key (known: {', '.join(TOP_KEYS)})", file=src, key=unknown_top[0])
    form = data.get("form")
    if form not in FORMS:
        raise InputError(f"{form!r} is not one of {', '.join(map(repr, FORMS))} (required: it fixes the sign "
                         "convention of G and w)", file=src, key="form")
    mats = data.get("matrices")
    if not isinstance(mats, dict):
        raise InputError("missing [matrices] table", file=src, key="matrices")
    unknown = sorted(set(mats) - set(MATRIX_KEYS))
    if unknown:
        raise InputError(f"unknown matrix {unknown[0]!r} (known: {', '.join(MATRIX_KEYS)})",
                         file=src, key=f"matrices.{unknown[0]}")
    for key in ("A", "G", "H", "C"):
        if key not in mats:
            raise InputError("missing (A, G, H and C are required)", file=src, key=f"matrices.{key}")
    for key, val in mats.items():
        if isinstance(val, DomainMatrix):
            rows, cols = val.shape
        else:
            rows = len(val) if isinstance(val, list) else 0
            cols = len(val[0]) if rows and isinstance(val[0], list) else rows
        if max(rows, cols) > max(MAX_STATES, MAX_CHANNELS):
            raise InputError(f"{rows} x {cols} is beyond the limits (MAX_STATES = {MAX_STATES}, MAX_CHANNELS = "
                             f"{MAX_CHANNELS})", file=src, key=f"matrices.{key}")
    m = {k: _matrix(v, f"matrices.{k}", src, vector=(k in VECTOR_KEYS)) for k, v in mats.items()}
    n = m["A"].shape[0]

    def need(key: str, shape: tuple[int, int]):
        if m[key].shape != shape:
            raise InputError(f"shape {m[key].shape[0]}x{m[key].shape[1]}, expected {shape[0]}x{shape[1]}",
                             file=src, key=f"matrices.{key}")

    need("A", (n, n))
    if m["G"].shape[0] != n:
        raise InputError(f"has {m['G'].shape[0]} rows, expected n = {n}", file=src, key="matrices.G")
    l_dim = m["G"].shape[1]
    need("H", (l_dim, n))
    if m["C"].shape[1] != n:
        raise InputError(f"has {m['C'].shape[1]} columns, expected n = {n}", file=src, key="matrices.C")
    if "B" in m:
        if m["B"].shape[0] != n:
            raise InputError(f"has {m['B'].shape[0]} rows, expected n = {n}", file=src, key="matrices.B")
        b = m["B"]
    else:
        b = exact.zeros(n, 1)
    mu = b.shape[1]
    e = m.get("E", exact.zeros(l_dim, mu))
    need_e = (l_dim, mu)
    if e.shape != need_e:
        raise InputError(f"shape {e.shape[0]}x{e.shape[1]}, expected {need_e[0]}x{need_e[1]}",
                         file=src, key="matrices.E")
    f = m.get("F", exact.zeros(l_dim, 1))
    if f.shape != (l_dim, 1):
        raise InputError(f"has {f.shape[0]} entries, expected l = {l_dim}", file=src, key="matrices.F")
    d = m.get("D")
    if d is not None:
        if form == "lcs":
            raise InputError("the lcs form (21) has no D; a feedthrough w in rho(H x - D w + E u) is the lure form (41)",
                             file=src, key="matrices.D")
        need("D", (l_dim, l_dim))
    for name, val, lim, lname in (("n", n, MAX_STATES, "MAX_STATES"), ("l", l_dim, MAX_MULTIPLIERS, "MAX_MULTIPLIERS"),
                                  ("p", m["C"].shape[0], MAX_CHANNELS, "MAX_CHANNELS"),
                                  ("m", mu, MAX_CHANNELS, "MAX_CHANNELS")):
        if val > lim:
            raise InputError(f"{name} = {val} exceeds the limit {lname} = {lim}", file=src, key="matrices")
    if exact.rank(m["G"]) != l_dim:
        raise InputError(f"G must have full column rank {l_dim} (rank is {exact.rank(m['G'])}); "
                         "the paper assumes it throughout Sections 3-5", file=src, key="matrices.G")
    init = data.get("initial", {})
    if not isinstance(init, dict):
        raise InputError("must be a table", file=src, key="initial")
    unknown_init = sorted(set(init) - {"x0", "xhat0"})
    if unknown_init:
        raise InputError("unknown key (known: x0, xhat0)", file=src, key=f"initial.{unknown_init[0]}")
    x0 = _vector(init["x0"], "initial.x0", src, n) if "x0" in init else None
    xh0 = _vector(init["xhat0"], "initial.xhat0", src, n) if "xhat0" in init else None
    mapping = data.get("mapping", {"kind": "complementarity"} if form == "lcs" else {})
    if not isinstance(mapping, dict):
        raise InputError("must be a table", file=src, key="mapping")
    _check_mapping(mapping, form, l_dim, mu, src)
    if mapping.get("kind") == "normal-cone" and d is not None and not exact.is_zero(d):
        raise InputError("a normal-cone map (the sweeping process (16)) has no feedthrough D; D belongs to the lure "
                         "form (41) with a separable map", file=src, key="matrices.D")
    name = data.get("name", "")
    if not isinstance(name, str):
        raise InputError("must be a string", file=src, key="name")
    v_max, bd, d_max = _noise_tables(data, n, src)
    return System(form=form, A=m["A"], G=m["G"], H=m["H"], C=m["C"], B=b, E=e, F=f, D=d,
                  name=name, x0=x0, xhat0=xh0, mapping=mapping, source=source, Bd=bd, d_max=d_max, v_max=v_max)


def _bound(table: Mapping[str, Any], key: str, src: str) -> Fraction:
    try:
        q = parse_rational(exact_number(table[key.split(".")[1]]))
    except KernelError as exc:
        raise InputError(str(exc), file=src, key=key) from None
    checked_float(q, key=key, file=src)
    if q < 0:
        raise InputError(f"{q} is negative; a bound on |v| or |d| is >= 0", file=src, key=key)
    return q


def _noise_tables(data: Mapping[str, Any], n: int, src: str):
    """``[noise] v_max`` and ``[disturbance] Bd, d_max`` (docs/formats.md), strictly: (v_max, Bd, d_max)."""
    out = []
    for table, keys in (("noise", ("v_max",)), ("disturbance", ("Bd", "d_max"))):
        t = data.get(table)
        if t is None:
            out.append({})
            continue
        if not isinstance(t, dict):
            raise InputError("must be a table", file=src, key=table)
        unknown = sorted(set(t) - set(keys))
        if unknown:
            raise InputError(f"unknown key (known: {', '.join(keys)})", file=src, key=f"{table}.{unknown[0]}")
        for k in keys:
            if k not in t:
                raise InputError(f"missing (the [{table}] table needs {', '.join(keys)})", file=src, key=f"{table}.{k}")
        out.append(t)
    noise, dist = out
    v_max = _bound(noise, "noise.v_max", src) if noise else None
    if not dist:
        return v_max, None, None
    bd = _matrix(dist["Bd"], "disturbance.Bd", src)
    if bd.shape[0] != n:
        raise InputError(f"has {bd.shape[0]} rows, expected n = {n}", file=src, key="disturbance.Bd")
    if bd.shape[1] > MAX_CHANNELS:
        raise InputError(f"{bd.shape[1]} columns exceed the limit MAX_CHANNELS = {MAX_CHANNELS}", file=src,
                         key="disturbance.Bd")
    return v_max, bd, _bound(dist, "disturbance.d_max", src)


def _check_mapping(spec: Mapping[str, Any], form: str, l_dim: int, m_dim: int, src: str) -> None:
    """The ``[mapping]`` table checked strictly (docs/systems.md): its kind, its parameters and their values;
    for ``normal-cone`` the matrices M (r x l), N (r x m) and F (r) of S(t) = {z : M z + N u + F >= 0} (12)."""
    from .mappings import POLYHEDRAL_KEYS, POLYHEDRAL_KIND, component_specs, mapping_parameters

    kind = spec.get("kind", "complementarity")
    if form == "lcs":
        if kind != "complementarity" or set(spec) - {"kind"}:
            raise InputError(f"the lcs form (21) is complementarity: 0 <= w _|_ z >= 0; for kind {kind!r} use "
                             "form = \"lure\" (13)", file=src, key="mapping.kind")
        return
    if kind != POLYHEDRAL_KIND or "component" in spec:
        for i, comp in enumerate(component_specs(spec, l_dim, source=src)):
            mapping_parameters(comp, source=src, prefix="mapping" if "component" not in spec else
                               f"mapping.component[{i}]")
        return
    unknown = sorted(set(spec) - {"kind", *POLYHEDRAL_KEYS})
    if unknown:
        raise InputError(f"unknown key ({POLYHEDRAL_KIND} takes {', '.join(POLYHEDRAL_KEYS)})", file=src,
                         key=f"mapping.{unknown[0]}")
    if "M" not in spec:
        raise InputError(f"missing ({POLYHEDRAL_KIND} needs M, and optionally N and F)", file=src, key="mapping.M")
    mm = _matrix(spec["M"], "mapping.M", src)
    r = mm.shape[0]
    if mm.shape[1] != l_dim:
        raise InputError(f"has {mm.shape[1]} columns, expected l = {l_dim}", file=src, key="mapping.M")
    if "N" in spec and _matrix(spec["N"], "mapping.N", src).shape != (r, m_dim):
        raise InputError(f"shape must be {r}x{m_dim} (rows of M x inputs)", file=src, key="mapping.N")
    if "F" in spec and _matrix(spec["F"], "mapping.F", src, vector=True).shape != (r, 1):
        raise InputError(f"must have {r} entries (the rows of M)", file=src, key="mapping.F")


def mapping_record(system: System) -> dict | None:
    """The system's ``[mapping]`` as exact certificate data (None for an LCS, whose map the form fixes, and for a
    lure system without a map): ``normal-cone`` with M, N and F written out, or the separable kinds with every
    parameter stated (defaults filled in), one table for all components or ``component`` tables.

    Parameters
    ----------
    system : System
        The system (its mapping was checked when it was loaded).

    Returns
    -------
    dict or None
    """
    from .mappings import POLYHEDRAL_KIND, component_specs, exact_parameters

    spec = dict(system.mapping)
    if system.form == "lcs" or not spec:
        return None
    if spec.get("kind") == POLYHEDRAL_KIND:
        mm = _matrix(spec["M"], "mapping.M", system.source)
        r = mm.shape[0]
        nn = _matrix(spec["N"], "mapping.N", system.source) if "N" in spec else exact.zeros(r, system.m)
        ff = _matrix(spec["F"], "mapping.F", system.source, vector=True) if "F" in spec else exact.zeros(r, 1)
        return {"kind": POLYHEDRAL_KIND, "M": exact.text_rows(mm), "N": exact.text_rows(nn),
                "F": [row[0] for row in exact.text_rows(ff)]}
    comps = []
    for i, comp in enumerate(component_specs(spec, system.l, source=system.source)):
        kind, values = exact_parameters(comp, source=system.source)
        comps.append({"kind": kind, **values})
    if all(c == comps[0] for c in comps):
        return comps[0]
    return {"component": comps}


def _rows_from_array(x, key: str) -> list[list[object]] | DomainMatrix:
    """Exact rows from numbers: floats are read as the decimal repr() writes (0.1 -> 1/10); an exact matrix as it
    is."""
    if isinstance(x, DomainMatrix):
        return x
    arr = x if isinstance(x, list) else np.asarray(x, dtype=object).tolist()
    if not isinstance(arr, list) or not arr:
        raise InputError("must be a non-empty 2-D array", key=key)
    if not isinstance(arr[0], list):
        arr = [arr]
    return [[exact_number(v) for v in row] for row in arr]


def system_from_arrays(A, G, H, C, B=None, E=None, F=None, D=None, *, form: str = "lcs",
                       name: str = "", x0=None, xhat0=None, Bd=None, d_max=None, v_max=None) -> System:
    """A :class:`System` from array-likes (numpy arrays, lists of numbers, strings or Fractions) or exact matrices
    (sympy ``DomainMatrix`` over QQ or ZZ, taken as they are: the campaigns build their systems from them).

    Floats mean the decimal ``repr`` writes (0.1 is 1/10).  Every matrix passes the same checks as a system
    file's (shapes, limits, the full column rank of G, the float range of each entry).

    Parameters
    ----------
    A, G, H, C : array_like or DomainMatrix
        Required matrices.
    B, E, F, D : array_like or DomainMatrix, optional
        Input, feedthrough of u, offset, feedthrough of w.
    form : {"lcs", "lure"}
        The sign convention (docs/formats.md).
    name : str
        A name.
    x0, xhat0 : array_like, optional
        Initial states.
    Bd, d_max : array_like and number, optional
        The disturbance channel x' = ... + Bd d and the bound on the norm of d (both or neither).
    v_max : number, optional
        The bound on the norm of the measurement noise v, y = C x + v.

    Returns
    -------
    System

    Raises
    ------
    InputError
        For malformed data.
    """
    mats: dict[str, Any] = {"A": A, "G": G, "H": H, "C": C}
    for k, v in (("B", B), ("E", E), ("F", F), ("D", D)):
        if v is not None:
            mats[k] = v
    data: dict[str, Any] = {"form": form, "name": name,
                            "matrices": {k: (_rows_from_array(v, k) if k != "F" or isinstance(v, DomainMatrix) else
                                             [r[0] if isinstance(r, list) else r for r in
                                              _rows_from_array(np.reshape(np.asarray(v, dtype=object), (-1, 1)), k)])
                                         for k, v in mats.items()}}
    init = {}
    if x0 is not None:
        init["x0"] = [exact_number(v) for v in list(np.asarray(x0, dtype=object))]
    if xhat0 is not None:
        init["xhat0"] = [exact_number(v) for v in list(np.asarray(xhat0, dtype=object))]
    if init:
        data["initial"] = init
    if v_max is not None:
        data["noise"] = {"v_max": exact_number(v_max)}
    if Bd is not None or d_max is not None:
        data["disturbance"] = {k: v for k, v in (("Bd", None if Bd is None else _rows_from_array(Bd, "Bd")),
                                                 ("d_max", None if d_max is None else exact_number(d_max)))
                               if v is not None}
    return _system_from_mapping(data, source=name or "<arrays>")


def system_from_statespace(ss, G, H, *, form: str = "lcs", E=None, F=None, D=None, name: str = "") -> System:
    """A :class:`System` from a ``control.StateSpace`` (A, B, C) and the Lur'e data G, H.

    A transfer function is converted with ``control.ss`` (a minimal realization's coordinates: G and H must be
    written in them, so a note is printed).  Discrete-time systems are refused (the paper is continuous-time),
    and so is a nonzero feedthrough ``ss.D`` from u to y, which the observers (19)/(33) do not model.

    Parameters
    ----------
    ss : control.StateSpace or control.TransferFunction
        The linear part (continuous time).
    G, H : array_like
        How the multiplier enters and the constrained output.
    form : {"lcs", "lure"}
        The sign convention.
    E, F : array_like, optional
        Feedthrough of u into z, offset.
    D : array_like, optional
        The multiplier's feedthrough w in rho(H x - D w + E u) (41) (lure form, Remark 5).
    name : str
        A name.

    Returns
    -------
    System

    Raises
    ------
    InputError
        For a discrete-time system, an object that is not a python-control LTI system, or D_ss != 0.

    References
    ----------
    Brogliato & Heemels, (1), (21), (41).
    """
    import warnings

    try:
        import control
    except ImportError:
        raise InputError("python-control is not installed", key="ss") from None
    if isinstance(ss, control.TransferFunction):
        warnings.warn("system_from_statespace: converting a transfer function with control.ss; G and H must be "
                      "written in the coordinates of that realization (control.ss(tf).A)", stacklevel=2)
        ss = control.ss(ss)
    if not isinstance(ss, control.StateSpace):
        raise InputError(f"expected a control.StateSpace or TransferFunction, got {type(ss).__name__}", key="ss")
    if ss.dt not in (0, None):
        raise InputError(f"discrete-time system (dt = {ss.dt}): the paper's observers are for continuous time; "
                         "use control.d2c or build the continuous-time model", key="ss.dt")
    if np.any(np.asarray(ss.D) != 0):
        raise InputError("ss.D != 0: a direct feedthrough from u to y is not modelled (y = C x in (19)/(33)); "
                         "the multiplier's feedthrough goes in D=... (41)", key="ss.D")
    return system_from_arrays(ss.A, G, H, ss.C, B=ss.B, E=E, F=F, D=D, form=form, name=name)
