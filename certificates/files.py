"""Certificate files, format ``passivity-workbench/certificate/v1`` (v1.1 additions included).

Reading is strict: the file is at most ``MAX_FILE_BYTES``, valid UTF-8 JSON with no duplicate
keys, nested at most ``MAX_DEPTH`` deep; every key is known (unknown top-level, system, witness,
margin and dual keys are refused, naming the key); every matrix is a list of rows of exactly
parseable entries within the limits of :mod:`certificates.limits`, and its shape agrees with the
system.  Any problem raises a :class:`~certificates.errors.KernelError` naming the key.

:func:`verify_certificate` recomputes every claim from the system and the witness; the claims
and the status stored in the file are never trusted (a stored status that disagrees with the
kernel's is reported in the verdict).
"""
from __future__ import annotations

import json
import re
from decimal import Decimal
from pathlib import Path

from . import exact
from .canonical import LIST_PARAMS, SEPARABLE_PARAMS, canonical_of
from .checks import check_observer, check_observer_infeasible
from .control import check_closed_loop, check_state_feedback, check_state_feedback_infeasible
from .designs import DESIGNS, MARGIN_KEYS, STORED_STATUSES, THEOREM7_CONSTANTS, proposition_for
from .errors import CertificateFormatError, LimitError, MatrixShapeError, RationalParseError
from .limits import (MAX_CHANNELS, MAX_CONTAINERS, MAX_DEPTH, MAX_DIGITS, MAX_FILE_BYTES, MAX_FREE_ITEMS, MAX_MAP_PIECES,
                     MAX_MULTIPLIERS, MAX_STATES, MAX_VALUES)
from .rationals import parse_rational
from .verdict import Verdict, Ledger

__all__ = ["FORMAT", "read_certificate", "parse_json", "parse_certificate", "parse_system", "verify_certificate",
           "json_depth"]

FORMAT = "passivity-workbench/certificate/v1"
TOP_KEYS = ("format", "design", "status", "system", "witness", "margins", "dual", "claims", "provenance",
            "proposition", "verdict")
SYSTEM_KEYS = ("form", "name", "A", "B", "C", "G", "H", "E", "F", "D", "Bd", "mapping")
POLYHEDRAL_KEYS = ("kind", "M", "N", "F")
DUAL_KEYS = ("kind", "W1", "W2", "Y")
FORMS = ("lcs", "lure")
MAX_NAME = 10_000
FREE_FORM_KEYS = ("provenance", "claims", "proposition", "verdict")


def _no_duplicates(pairs):
    out = {}
    for key, value in pairs:
        if key in out:
            raise CertificateFormatError(f"duplicate key {key!r} in a JSON object")
        out[key] = value
    return out


def _int(text: str) -> int:
    if len(text) > MAX_DIGITS:
        raise LimitError(f"an integer of {len(text)} digits exceeds the limit MAX_DIGITS = {MAX_DIGITS}")
    return int(text)


def _constant(name: str):
    raise CertificateFormatError(f"{name} is not a finite number")


def json_depth(obj) -> int:
    """The nesting depth of arrays and objects, computed without recursion.

    Parameters
    ----------
    obj : object
        Parsed JSON.

    Returns
    -------
    int
        0 for a scalar; stops counting past ``MAX_DEPTH``.
    """
    depth, stack = 0, [(obj, 1)]
    while stack:
        x, d = stack.pop()
        if isinstance(x, (dict, list)):
            depth = max(depth, d)
            if depth > MAX_DEPTH:
                return depth
            stack.extend((y, d + 1) for y in (x.values() if isinstance(x, dict) else x))
    return depth


_ESCAPES = re.compile(r"\\.", re.DOTALL)
_STRINGS = re.compile(r'"[^"]*"')
_STRUCTURE = {ord(c): None for c in map(chr, range(128)) if c not in "[]{},"}    # ASCII non-structure, deleted
_NOT_STRUCTURE = re.compile(r"[^\[\]{},]+")      # any other character (non-ASCII outside strings: invalid JSON)
_DEPTH_STEP = {"[": 1, "{": 1, "]": -1, "}": -1}


def _prescan(text: str) -> None:
    """Bound the work of parsing before it is done: the containers, values and nesting depth of a JSON text,
    read outside its strings (escape pairs removed first, so that every string is a plain "..." run; a linear
    pass in C), against ``MAX_CONTAINERS``, ``MAX_VALUES`` and ``MAX_DEPTH``."""
    from itertools import accumulate
    outside = _STRINGS.sub("", _ESCAPES.sub("", text))
    # translate is fast on ASCII; a character beyond ASCII outside the strings (invalid JSON, which the parser then
    # refuses) goes through the regex, which keeps only brackets and commas whatever the characters
    structure = outside.translate(_STRUCTURE) if outside.isascii() else _NOT_STRUCTURE.sub("", outside)
    containers = structure.count("[") + structure.count("{")
    if containers > MAX_CONTAINERS:
        raise LimitError(f"{containers} arrays and objects exceed the limit MAX_CONTAINERS = {MAX_CONTAINERS}")
    values = structure.count(",") + 1
    if values > MAX_VALUES:
        raise LimitError(f"{values} values exceed the limit MAX_VALUES = {MAX_VALUES}")
    brackets = structure.replace(",", "")
    if brackets and max(accumulate(map(_DEPTH_STEP.__getitem__, brackets))) > MAX_DEPTH:
        raise LimitError(f"nesting deeper than the limit MAX_DEPTH = {MAX_DEPTH}")


def parse_json(text: str, where: str = "") -> object:
    """Strict JSON: numbers as Decimal or int within the limits, no NaN, no duplicate keys, bounded containers,
    values and depth (checked before parsing, :func:`_prescan`).

    Parameters
    ----------
    text : str
        The JSON text.
    where : str
        Unused (kept for callers that name the source).

    Returns
    -------
    object

    Raises
    ------
    CertificateFormatError
        For malformed JSON, NaN or a duplicate key.
    LimitError
        For a number, a count of containers or values, or a nesting beyond the limits.
    """
    _prescan(text)
    try:
        obj = json.loads(text, parse_float=Decimal, parse_int=_int, parse_constant=_constant,
                         object_pairs_hook=_no_duplicates)
    except json.JSONDecodeError as exc:
        raise CertificateFormatError(f"malformed JSON: {exc.msg} at line {exc.lineno} column {exc.colno}") from None
    return obj          # (no RecursionError: _prescan has bounded the nesting to MAX_DEPTH = 32 levels)


def _free_form(obj: dict) -> None:
    """The parts written for readers (``provenance``, ``claims``, ``proposition``, ``verdict``) are never read by
    the kernel; they are bounded all the same: at most ``MAX_FREE_ITEMS`` values and ``MAX_DEPTH`` levels each,
    walked without recursion and stopped at the first excess."""
    for key in FREE_FORM_KEYS:
        if key not in obj:
            continue
        count, stack = 0, [(obj[key], 1)]
        while stack:
            x, d = stack.pop()
            count += 1
            if count > MAX_FREE_ITEMS:
                raise LimitError(f"{key}: more than MAX_FREE_ITEMS = {MAX_FREE_ITEMS} values")
            if d > MAX_DEPTH:
                raise LimitError(f"{key}: nesting deeper than the limit MAX_DEPTH = {MAX_DEPTH}")
            if isinstance(x, str) and len(x) > MAX_NAME:
                raise LimitError(f"{key}: a string longer than {MAX_NAME} characters")
            if isinstance(x, (dict, list)):
                stack.extend((y, d + 1) for y in (x.values() if isinstance(x, dict) else x))


def read_certificate(path: str | Path) -> dict:
    """Read a certificate file into plain data (numbers as Decimal or int, never float).

    Parameters
    ----------
    path : str or pathlib.Path
        The file.

    Returns
    -------
    dict

    Raises
    ------
    CertificateFormatError
        When the file cannot be read, is not UTF-8, not JSON or not an object.
    LimitError
        Beyond ``MAX_FILE_BYTES``, ``MAX_DEPTH`` or a number limit.
    """
    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise CertificateFormatError(f"cannot read: {exc.strerror}") from None
    if len(raw) > MAX_FILE_BYTES:
        raise LimitError(f"the file exceeds the limit MAX_FILE_BYTES = {MAX_FILE_BYTES}")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise CertificateFormatError("not UTF-8 text") from None
    obj = parse_json(text)
    if not isinstance(obj, dict):
        raise CertificateFormatError("top level must be a JSON object")
    return obj


def _object(obj: dict, key: str, where: str = "") -> dict:
    val = obj.get(key)
    if not isinstance(val, dict):
        raise CertificateFormatError(f"{where}{key}: missing or not an object")
    return val


def _unknown(obj: dict, allowed, where: str) -> None:
    extra = sorted(k for k in obj if k not in allowed)
    if extra:
        raise CertificateFormatError(f"{where}{extra[0]}: unknown key (allowed: {', '.join(allowed)})")


_LIMIT = {"n": (MAX_STATES, "MAX_STATES"), "l": (MAX_MULTIPLIERS, "MAX_MULTIPLIERS"),
          "p": (MAX_CHANNELS, "MAX_CHANNELS"), "m": (MAX_CHANNELS, "MAX_CHANNELS"), "q": (MAX_CHANNELS, "MAX_CHANNELS")}


def _matrix(obj: dict, section: str, key: str, shape: tuple, dims: tuple[str, str] = ("", ""), *,
            vector: bool = False):
    """The exact matrix ``obj[key]``, its size checked before any entry is parsed: a free dimension
    (``shape`` None) against the limit of its name in ``dims`` ("n", "l", "p", "m"), a fixed one against
    ``shape`` (whose sizes come from limited dimensions)."""
    where = f"{section}.{key}"
    if key not in obj:
        raise CertificateFormatError(f"{where}: missing")
    rows = obj[key]
    if vector and isinstance(rows, list) and rows and all(not isinstance(r, list) for r in rows):
        rows = [[r] for r in rows]
    if not isinstance(rows, list) or not rows or not isinstance(rows[0], list):
        raise CertificateFormatError(f"{where}: must be a non-empty list of rows")
    for got, want, dim in zip((len(rows), len(rows[0])), shape, dims):
        if want is None:
            lim, name = _LIMIT[dim]
            if got > lim:
                raise LimitError(f"{where}: {dim} = {got} exceeds the limit {name} = {lim}")
    for want, got, what in zip(shape, (len(rows), len(rows[0])), ("rows", "columns")):
        if want is not None and want != got:
            raise CertificateFormatError(f"{where}: {got} {what}, expected {want}")
    try:
        return exact.matrix(rows)
    except LimitError as exc:
        raise LimitError(f"{where}: {exc}") from None
    except (RationalParseError, MatrixShapeError) as exc:
        raise CertificateFormatError(f"{where}: {exc}") from None


def _rational(obj: dict, section: str, key: str):
    try:
        return parse_rational(obj[key])
    except LimitError as exc:
        raise LimitError(f"{section}.{key}: {exc}") from None
    except RationalParseError as exc:
        raise CertificateFormatError(f"{section}.{key}: {exc}") from None


def _map_value(comp: dict, where: str, name: str):
    if name in LIST_PARAMS:
        vals = comp[name]
        if not isinstance(vals, list) or len(vals) > MAX_MAP_PIECES:
            raise CertificateFormatError(f"{where}.{name}: must be a list of at most {MAX_MAP_PIECES} numbers")
        return tuple(_rational({f"{name}[{i}]": v}, where, f"{name}[{i}]") for i, v in enumerate(vals))
    return _rational(comp, where, name)


def _components(mp: dict, l_dim: int) -> tuple:
    comps = mp["component"] if "component" in mp else [mp] * l_dim
    if "component" in mp:
        _unknown(mp, ("component",), "system.mapping.")
        if not isinstance(comps, list) or len(comps) != l_dim:
            raise CertificateFormatError(f"system.mapping.component: must be a list of l = {l_dim} tables")
    out = []
    for i, comp in enumerate(comps):
        where = "system.mapping" if "component" not in mp else f"system.mapping.component[{i}]"
        if not isinstance(comp, dict):
            raise CertificateFormatError(f"{where}: not an object")
        kind = comp.get("kind")
        if not isinstance(kind, str) or kind not in SEPARABLE_PARAMS:
            raise CertificateFormatError(f"{where}.kind: {str(kind)[:40]!r} is not one of "
                                         f"{', '.join(['normal-cone', *SEPARABLE_PARAMS])}")
        names = SEPARABLE_PARAMS[kind]
        _unknown(comp, ("kind",) + names, f"{where}.")
        for name in names:
            if name not in comp:
                raise CertificateFormatError(f"{where}.{name}: missing (a certificate states every parameter)")
        out.append((kind, tuple((name, _map_value(comp, where, name)) for name in names)))
    return tuple(out)


def _mapping(sysd: dict, form: str, l_dim: int, m_dim: int | None) -> dict | None:
    """The certificate's ``system.mapping`` as exact data for :func:`certificates.canonical.canonical_of`."""
    if "mapping" not in sysd:
        return None
    mp = sysd["mapping"]
    if not isinstance(mp, dict):
        raise CertificateFormatError("system.mapping: not an object")
    if form == "lcs":
        if mp != {"kind": "complementarity"}:
            raise CertificateFormatError("system.mapping: the lcs form (21) is complementarity (use form lure for "
                                         "another map)")
        return None
    if mp.get("kind") != "normal-cone":
        return {"components": _components(mp, l_dim)}
    _unknown(mp, POLYHEDRAL_KEYS, "system.mapping.")
    mm = _matrix(mp, "system.mapping", "M", (None, l_dim), ("l", "l"))
    r = mm.shape[0]
    if "N" in mp and m_dim is None:
        raise CertificateFormatError("system.mapping.N: given without B")
    n0 = (_matrix(mp, "system.mapping", "N", (r, m_dim)) if "N" in mp else
          exact.zeros(r, m_dim) if m_dim is not None else None)
    f0 = _matrix(mp, "system.mapping", "F", (r, 1), vector=True) if "F" in mp else exact.zeros(r, 1)
    return {"kind": "normal-cone", "M": mm, "N": n0, "F": f0}


def parse_system(sysd: object, needs_b: bool = False) -> dict:
    """A certificate's ``system`` object as exact data, with its canonical form (:mod:`certificates.canonical`).

    Parameters
    ----------
    sysd : object
        The ``system`` object as read from JSON.
    needs_b : bool
        B is required (state feedback and the loop).

    Returns
    -------
    dict
        ``form``, ``name``, ``A``, ``G``, ``H``, ``C``, ``B`` and ``E`` (when B is stated), ``F``, ``D`` (when
        stated), ``Bd`` (when stated), ``canonical``, ``has_d``, ``dims``.

    Raises
    ------
    CertificateFormatError, LimitError
        Naming the key.
    """
    if not isinstance(sysd, dict):
        raise CertificateFormatError("system: missing or not an object")
    _unknown(sysd, SYSTEM_KEYS, "system.")
    form = sysd.get("form")
    if not isinstance(form, str) or form not in FORMS:
        raise CertificateFormatError(f"system.form: {str(form)[:60]!r} is not one of {', '.join(map(repr, FORMS))} "
                                     "(it decides the sign conventions, so it is required)")
    name = sysd.get("name", "")
    if not isinstance(name, str) or len(name) > MAX_NAME:
        raise CertificateFormatError(f"system.name: must be a string of at most {MAX_NAME} characters")
    a = _matrix(sysd, "system", "A", (None, None), ("n", "n"))
    n = a.shape[0]
    if a.shape != (n, n):
        raise CertificateFormatError(f"system.A: shape {a.shape[0]}x{a.shape[1]} is not square")
    g = _matrix(sysd, "system", "G", (n, None), ("n", "l"))
    l_dim = g.shape[1]
    s = {"form": form, "name": name, "A": a, "G": g, "H": _matrix(sysd, "system", "H", (l_dim, n), ("l", "n")),
         "C": _matrix(sysd, "system", "C", (None, n), ("p", "n"))}
    p_dim, m_dim = s["C"].shape[0], None
    if "B" in sysd or needs_b:
        s["B"] = _matrix(sysd, "system", "B", (n, None), ("n", "m"))
        m_dim = s["B"].shape[1]
    if "E" in sysd:
        if m_dim is None:
            raise CertificateFormatError("system.E: given without B")
        s["E"] = _matrix(sysd, "system", "E", (l_dim, m_dim), ("l", "m"))
    elif m_dim is not None:
        s["E"] = exact.zeros(l_dim, m_dim)
    s["F"] = (_matrix(sysd, "system", "F", (l_dim, 1), ("l", "l"), vector=True) if "F" in sysd
              else exact.zeros(l_dim, 1))
    if "D" in sysd:
        if form == "lcs":
            raise CertificateFormatError("system.D: the lcs form (21) has no D (only the lure form (41) does)")
        s["D"] = _matrix(sysd, "system", "D", (l_dim, l_dim), ("l", "l"))
    if "Bd" in sysd:        # the disturbance channel x' = ... + Bd d (observer-robust)
        s["Bd"] = _matrix(sysd, "system", "Bd", (n, None), ("n", "q"))
    mapping = _mapping(sysd, form, l_dim, m_dim)
    if mapping is not None and mapping.get("kind") == "normal-cone" and "D" in s and not exact.is_zero(s["D"]):
        raise CertificateFormatError("system.D: a normal-cone map (the sweeping process (16)) has no feedthrough D")
    s["canonical"] = canonical_of(form, l_dim, s.get("E"), s["F"], s.get("D"), mapping)
    s["has_d"] = s["canonical"].D is not None
    s["dims"] = (n, l_dim, p_dim, m_dim)
    return s


def _system(obj: dict, needs_b: bool) -> dict:
    if not isinstance(obj.get("system"), dict):
        raise CertificateFormatError("system: missing or not an object")
    return parse_system(obj["system"], needs_b)


def _margins(obj: dict) -> dict:
    if "margins" not in obj:
        return {}
    margins = obj["margins"]
    if not isinstance(margins, dict):
        raise CertificateFormatError("margins: not an object")
    _unknown(margins, MARGIN_KEYS, "margins.")
    return {key: _rational(margins, "margins", key) for key in margins}


def _witness(obj: dict, design: str, s: dict) -> tuple[dict, str]:
    wit = _object(obj, "witness")
    spec = DESIGNS[design]
    routes = tuple(spec.witness_required)           # the first is the default
    route = wit.get("route", routes[0])
    if not isinstance(route, str) or route not in routes:
        raise CertificateFormatError(f"witness.route: {str(route)[:40]!r} is not "
                                     + (" or ".join(map(repr, routes)) if routes != ("",) else "allowed for " + design))
    required, optional = spec.witness_required[route], spec.witness_optional[route]
    _unknown(wit, required + optional, "witness.")
    for key in required:
        if key not in wit:
            raise CertificateFormatError(f"witness.{key}: missing (required by {design}"
                                         f"{' route ' + route if route else ''})")
    n, l_dim, p_dim, m_dim = s["dims"]
    size = {"n": n, "2n": 2 * n, "l": l_dim, "2l": 2 * l_dim, "p": p_dim, "m": m_dim}
    dims = {"P": ("n", "n"), "Q": ("n", "n"), "L": ("n", "p"), "K": ("l", "p"), "Px": ("n", "n"), "Qx": ("n", "n"),
            "M": ("m", "n"), "Pe": ("n", "n"), "Qe": ("n", "n"), "Pbar": ("2n", "2n"), "H_cl_G_cl": ("2l", "2l"),
            "Pcl": ("2n", "2n"), "Qcl": ("2n", "2n")}
    w = {key: _matrix(wit, "witness", key, tuple(size[d] for d in dims[key])) for key in wit if key in dims}
    if design in ("observer-basic", "observer-robust") and "K" not in w:
        w["K"] = exact.zeros(l_dim, p_dim)
    if design == "observer-robust":
        for key in ("gamma_v", "kappa", "delta"):
            if key in wit:
                w[key] = _rational(wit, "witness", key)
        if ("gamma_d" in wit) != ("Bd" in s):
            raise CertificateFormatError("witness.gamma_d: " + ("missing (the system has a disturbance channel Bd)"
                                         if "Bd" in s else "given, but the system has no disturbance channel Bd"))
        if "gamma_d" in wit:
            w["gamma_d"] = _rational(wit, "witness", "gamma_d")
    if design.startswith("observer") and s["has_d"] and "Q" not in w:
        raise CertificateFormatError("witness.Q: missing (with D != 0 the design is (43), whose witness is (P, Q))")
    if route == "separation":
        w["beta"] = _rational(wit, "witness", "beta")
        present = [key for key in THEOREM7_CONSTANTS if key in wit]
        if present and len(present) != len(THEOREM7_CONSTANTS):
            missing = [key for key in THEOREM7_CONSTANTS if key not in wit]
            raise CertificateFormatError(f"witness.{missing[0]}: missing (Theorem 7's constants come all or none)")
        w["constants"] = {key: _rational(wit, "witness", key) for key in present}
    return w, route


def _dual(obj: dict, design: str, s: dict) -> dict:
    dual = _object(obj, "dual")
    _unknown(dual, DUAL_KEYS, "dual.")
    kind = DESIGNS[design].dual_kind
    if dual.get("kind") != kind:
        raise CertificateFormatError(f"dual.kind: {dual.get('kind')!r} is not {kind!r}")
    n, l_dim, _, _ = s["dims"]
    return {"W1": _matrix(dual, "dual", "W1", (n, n)), "W2": _matrix(dual, "dual", "W2", (n, n)),
            "Y": _matrix(dual, "dual", "Y", (l_dim, n))}


def parse_certificate(obj: dict) -> dict:
    """Validate a certificate's structure and return its exact data.

    Parameters
    ----------
    obj : dict
        Plain data as read from JSON.

    Returns
    -------
    dict
        ``design``, ``status``, ``kind``, ``route``, ``system``, ``witness``, ``margins``, ``dual``.

    Raises
    ------
    CertificateFormatError
        Naming the key that is unknown, missing or malformed.
    LimitError
        Naming the limit exceeded.
    """
    if not isinstance(obj, dict):
        raise CertificateFormatError("top level must be a JSON object")
    _unknown(obj, TOP_KEYS, "")
    _free_form(obj)
    if obj.get("format") != FORMAT:
        raise CertificateFormatError(f"format: expected {FORMAT!r}, got {str(obj.get('format'))[:60]!r}")
    design = obj.get("design")
    if not isinstance(design, str) or design not in DESIGNS:
        raise CertificateFormatError(f"design: {str(design)[:60]!r} is not one of {', '.join(DESIGNS)}")
    status = obj.get("status")
    if not isinstance(status, str) or status not in STORED_STATUSES:
        raise CertificateFormatError(f"status: {str(status)[:60]!r} is not one of {', '.join(STORED_STATUSES)}")
    for key, kind in (("claims", list), ("provenance", dict)):
        if key in obj and not isinstance(obj[key], kind):
            raise CertificateFormatError(f"{key}: must be a JSON {'array' if kind is list else 'object'}")
    s = _system(obj, needs_b=design in ("state-feedback", "closed-loop"))
    out = {"design": design, "status": status, "system": s, "witness": None, "margins": {}, "dual": None,
           "route": ""}
    if status == "infeasible":
        if DESIGNS[design].dual_kind is None:
            raise CertificateFormatError(f"status: no exact infeasibility certificate exists for {design} "
                                         "(certify its parts)")
        for key in ("witness", "margins"):
            if key in obj:
                raise CertificateFormatError(f"{key}: an infeasibility certificate has a dual, not a {key}")
        out["kind"] = "infeasibility"
        out["dual"] = _dual(obj, design, s)
        return out
    if status in ("infeasible-numerical", "not-applicable"):
        for key in ("witness", "margins", "dual"):
            if key in obj:
                raise CertificateFormatError(f"{key}: a certificate with status {status} carries none")
        out["kind"] = "none"
        return out
    if "dual" in obj:
        raise CertificateFormatError(f"dual: a certificate with status {status!r} has a witness, not a dual")
    out["kind"] = "certificate"
    out["witness"], out["route"] = _witness(obj, design, s)
    out["margins"] = _margins(obj)
    return out


def verify_certificate(obj: dict) -> Verdict:
    """The kernel's verdict on a certificate: every claim recomputed from the system and the witness.

    Parameters
    ----------
    obj : dict
        Plain data as read from JSON (the stored claims and status are never trusted).

    Returns
    -------
    Verdict

    Raises
    ------
    CertificateFormatError, LimitError
        For a malformed file (exit 2 on the command line).
    """
    cert = parse_certificate(obj)
    design, kind, s = cert["design"], cert["kind"], cert["system"]
    v = Ledger()
    if kind == "infeasibility":
        (check_observer_infeasible if design.startswith("observer") else check_state_feedback_infeasible)(v, cert)
    elif kind == "certificate":
        {"observer-basic": check_observer, "observer-extended": check_observer, "observer-robust": check_observer,
         "state-feedback": check_state_feedback,
         "closed-loop": check_closed_loop}[design](v, cert)
    prop = proposition_for(design, kind, s["canonical"], cert["route"])
    return v.verdict(design, prop, kind, cert["status"])

