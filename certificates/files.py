"""Certificate files, format ``passivity-workbench/certificate/v1`` (contract, "Certificate files").

Reading is strict: every matrix is a list of rows of exactly parseable entries, every
shape must agree with the system, and any problem raises :class:`CertificateFormatError`
naming the key.  :func:`verify_certificate` recomputes every claim from the system and
the witness; the claims stored in the file are never trusted.
"""
from __future__ import annotations

import json
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

from . import exact
from .checks import OBSERVER_DESIGNS, Verdict, check_observer, check_observer_infeasible
from .control import CLOSED_LOOP_CONSTANTS, check_closed_loop, check_state_feedback, closed_loop_matrices
from .exact import MatrixShapeError
from .rationals import RationalParseError, format_rational, parse_rational

__all__ = ["FORMAT", "CertificateFormatError", "read_certificate", "parse_certificate",
           "verify_certificate", "write_certificate", "KNOWN_DESIGNS"]

FORMAT = "passivity-workbench/certificate/v1"
KNOWN_DESIGNS = OBSERVER_DESIGNS + ("state-feedback", "closed-loop")
MARGIN_KEYS = ("lambda_min_P_lower", "lambda_max_P_upper", "lambda_min_Q_lower", "decay_rate_lower")


class CertificateFormatError(ValueError):
    """The file is not a readable certificate; the message names the key."""


def _reject_constant(name: str):
    raise CertificateFormatError(f"{name} is not a finite number")


def read_certificate(path: str | Path) -> dict:
    """Parse a certificate file into plain data (numbers as Decimal, never float)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise CertificateFormatError(f"cannot read: {exc.strerror if isinstance(exc, OSError) else exc}") from None
    try:
        obj = json.loads(text, parse_float=Decimal, parse_constant=_reject_constant)
    except json.JSONDecodeError as exc:
        raise CertificateFormatError(f"not JSON: {exc.msg} at line {exc.lineno} column {exc.colno}") from None
    if not isinstance(obj, dict):
        raise CertificateFormatError("top level must be a JSON object")
    return obj


def _matrix(obj: dict, section: str, key: str, shape: tuple[int | None, int | None]):
    where = f"{section}.{key}"
    if key not in obj:
        raise CertificateFormatError(f"{where}: missing")
    rows = obj[key]
    try:
        m = exact.matrix(rows) if rows else None
    except (RationalParseError, MatrixShapeError) as exc:
        raise CertificateFormatError(f"{where}: {exc}") from None
    if m is None:
        raise CertificateFormatError(f"{where}: empty matrix")
    for want, got, what in zip(shape, m.shape, ("rows", "columns")):
        if want is not None and want != got:
            raise CertificateFormatError(f"{where}: {got} {what}, expected {want}")
    return m


def parse_certificate(obj: dict) -> dict:
    """Validate the structure and return exact data: design, status, system, witness, margins, dual."""
    if obj.get("format") != FORMAT:
        raise CertificateFormatError(f"format: expected {FORMAT!r}, got {obj.get('format')!r}")
    design = obj.get("design")
    if design not in KNOWN_DESIGNS:
        raise CertificateFormatError(f"design: {design!r} is not one of {', '.join(KNOWN_DESIGNS)}")
    status = obj.get("status")
    if not isinstance(status, str):
        raise CertificateFormatError("status: missing or not a string")
    sysd = obj.get("system")
    if not isinstance(sysd, dict):
        raise CertificateFormatError("system: missing or not an object")
    a = _matrix(sysd, "system", "A", (None, None))
    n = a.shape[0]
    if a.shape != (n, n):
        raise CertificateFormatError(f"system.A: shape {a.shape} is not square")
    g = _matrix(sysd, "system", "G", (n, None))
    l_dim = g.shape[1]
    h = _matrix(sysd, "system", "H", (l_dim, n))
    c = _matrix(sysd, "system", "C", (None, n))
    p_dim = c.shape[0]
    system = {"A": a, "G": g, "H": h, "C": c, "form": sysd.get("form")}
    if "D" in sysd:
        system["D"] = _matrix(sysd, "system", "D", (l_dim, l_dim))
    if design in ("state-feedback", "closed-loop"):
        system["B"] = _matrix(sysd, "system", "B", (n, None))
        if "E" in sysd:
            system["E"] = _matrix(sysd, "system", "E", (l_dim, system["B"].shape[1]))
    out = {"design": design, "status": status, "system": system, "witness": None, "margins": {}, "dual": None}
    if design == "closed-loop" and status == "infeasible":
        raise CertificateFormatError("status: no exact infeasibility certificate format exists for closed-loop "
                                     "(certify its state-feedback and observer parts)")
    if design == "state-feedback" and status == "infeasible":
        dual = obj.get("dual")
        if not isinstance(dual, dict) or dual.get("kind") != "state-feedback-farkas":
            raise CertificateFormatError("dual: a state-feedback infeasibility certificate needs "
                                         "a dual object of kind 'state-feedback-farkas'")
        out["dual"] = {"W1": _matrix(dual, "dual", "W1", (n, n)), "W2": _matrix(dual, "dual", "W2", (n, n)),
                       "Y": _matrix(dual, "dual", "Y", (system["B"].shape[1], n)), "kind": dual["kind"]}
        return out
    if design in ("state-feedback", "closed-loop") and status != "infeasible-numerical":
        return _parse_control(obj, out, n, l_dim, p_dim, system["B"].shape[1])
    if status == "infeasible":
        dual = obj.get("dual")
        if not isinstance(dual, dict):
            raise CertificateFormatError("dual: an infeasible certificate needs a dual object")
        if dual.get("kind") != "lmi30-farkas":
            raise CertificateFormatError(f"dual.kind: {dual.get('kind')!r} is not 'lmi30-farkas'")
        out["dual"] = {"W1": _matrix(dual, "dual", "W1", (n, n)), "W2": _matrix(dual, "dual", "W2", (n, n)),
                       "Y": _matrix(dual, "dual", "Y", (l_dim, n)), "kind": dual["kind"]}
        return out
    if status == "infeasible-numerical":
        return out
    wit = obj.get("witness")
    if not isinstance(wit, dict):
        raise CertificateFormatError("witness: missing or not an object")
    witness = {"P": _matrix(wit, "witness", "P", (n, n)), "L": _matrix(wit, "witness", "L", (n, p_dim))}
    if "K" in wit:
        witness["K"] = _matrix(wit, "witness", "K", (l_dim, p_dim))
    elif design == "observer-basic":
        witness["K"] = exact.zeros(l_dim, p_dim)
    else:
        raise CertificateFormatError("witness.K: missing (required by observer-extended)")
    if "Q" in wit:
        witness["Q"] = _matrix(wit, "witness", "Q", (n, n))
    out["margins"] = _margins(obj)
    out["witness"] = witness
    return out


def _scalar(wit: dict, key: str):
    if key not in wit:
        raise CertificateFormatError(f"witness.{key}: missing")
    try:
        return parse_rational(wit[key])
    except RationalParseError as exc:
        raise CertificateFormatError(f"witness.{key}: {exc}") from None


def _margins(obj: dict) -> dict:
    margins = obj.get("margins", {})
    if not isinstance(margins, dict):
        raise CertificateFormatError("margins: not an object")
    out = {}
    for key in MARGIN_KEYS:
        if key in margins:
            try:
                out[key] = parse_rational(margins[key])
            except RationalParseError as exc:
                raise CertificateFormatError(f"margins.{key}: {exc}") from None
    return out


def _parse_control(obj: dict, out: dict, n: int, l_dim: int, p_dim: int, m_dim: int) -> dict:
    wit = obj.get("witness")
    if not isinstance(wit, dict):
        raise CertificateFormatError("witness: missing or not an object")
    w = {"Px": _matrix(wit, "witness", "Px", (n, n)), "M": _matrix(wit, "witness", "M", (m_dim, n))}
    if "Qx" in wit:
        w["Qx"] = _matrix(wit, "witness", "Qx", (n, n))
    if out["design"] == "closed-loop":
        w["Pe"] = _matrix(wit, "witness", "Pe", (n, n))
        w["L"] = _matrix(wit, "witness", "L", (n, p_dim))
        w["K"] = _matrix(wit, "witness", "K", (l_dim, p_dim))
        for key in ("Qe",):
            if key in wit:
                w[key] = _matrix(wit, "witness", key, (n, n))
        if "Pbar" in wit:
            w["Pbar"] = _matrix(wit, "witness", "Pbar", (2 * n, 2 * n))
        if "H_cl_G_cl" in wit:
            w["H_cl_G_cl"] = _matrix(wit, "witness", "H_cl_G_cl", (2 * l_dim, 2 * l_dim))
        out["constants"] = {key: _scalar(wit, key) for key in CLOSED_LOOP_CONSTANTS if key in wit}
    out["witness"] = w
    out["margins"] = _margins(obj)
    return out


def verify_certificate(obj: dict) -> Verdict:
    """The kernel's verdict on a certificate (plain data as read from JSON)."""
    cert = parse_certificate(obj)
    if cert["design"] == "state-feedback" and cert["status"] == "infeasible":
        from .control import check_state_feedback_infeasible
        return check_state_feedback_infeasible(cert["system"], cert["dual"])
    if cert["design"] == "state-feedback" and cert["witness"] is not None:
        return check_state_feedback(cert["system"], cert["witness"], margins=cert["margins"])
    if cert["design"] == "closed-loop" and cert["witness"] is not None:
        v = check_closed_loop(cert["system"], cert["witness"], cert["constants"], cert["system"].get("form") or "")
        if "H_cl_G_cl" in cert["witness"]:
            _, g_cl, h_cl = closed_loop_matrices(cert["system"], cert["witness"]["L"], cert["witness"]["K"],
                                                 cert["witness"]["M"])
            from .exact import equal
            v.add("stored H_cl G_cl == H_cl G_cl", equal(cert["witness"]["H_cl_G_cl"], h_cl * g_cl))
        return v
    if cert["status"] == "infeasible":
        return check_observer_infeasible(cert["system"], cert["dual"], cert["design"])
    if cert["status"] == "infeasible-numerical":
        v = Verdict()
        v.add("an exact claim is made", False, "status infeasible-numerical carries no exact certificate")
        return v
    return check_observer(cert["system"], cert["witness"], cert["margins"], cert["design"])


def write_certificate(path: str | Path, obj: dict) -> None:
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(json.dumps(obj, indent=2) + "\n", encoding="utf-8")


def fraction_text(q: Fraction) -> str:
    return format_rational(q)
