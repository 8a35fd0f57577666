"""The certificate as the engine holds it, its file form, and the margins the kernel is asked to prove.

A :class:`Certificate` carries exact witnesses (``DomainMatrix``), exact margins and, once judged, the
kernel's frozen verdict; its ``status`` is "verified" (or "infeasible") only on that verdict.  The file it
writes is format ``passivity-workbench/certificate/v1`` (docs/formats.md).  :func:`margins_of` proposes
rational eigenvalue bounds and the P-norm rate nu with Q - 2 nu P >= 0 (contract v1.1), the largest the
generalized eigenvalues allow and never below lambda_min(Q) / (2 lambda_max(P)); the kernel proves or
refutes each.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

import numpy as np
from sympy.polys.matrices import DomainMatrix

from certificates import DESIGNS, FORMAT, Verdict, exact, format_rational, verify_certificate

from ..model.numbers import float_view
from ..model.systems import System
from .rounding import rational_above, rational_below

__all__ = ["Certificate", "verify", "margins_of", "plainly_indefinite"]


@dataclass(repr=False)
class Certificate:
    """A certificate with exact witness, exact margins and the kernel's verdict."""

    design: str
    status: str                      # verified | infeasible | infeasible-numerical | unverified | refuted
    system: System
    witness: dict[str, DomainMatrix] = field(default_factory=dict)
    margins: dict[str, Fraction] = field(default_factory=dict)
    dual: dict | None = None
    verdict: Verdict | None = None
    provenance: dict = field(default_factory=dict)
    constants: dict[str, Fraction] = field(default_factory=dict)   # witness scalars: beta, Theorem 7's constants
    route: str = ""                  # closed loop: "separation" or "direct"

    def __repr__(self) -> str:
        route = f" route {self.route}" if self.route else ""
        nu = self.margins.get("decay_rate_lower")
        rate = f", nu >= {float(nu):.6g}" if nu is not None else ""
        gains = ", ".join(f"{k} {self.witness[k].shape[0]}x{self.witness[k].shape[1]}" for k in ("L", "K", "M")
                          if k in self.witness)
        return (f"Certificate({self.design}{route}: {self.status}, {self.system.summary()}{rate}"
                f"{', ' + gains if gains else ''})")

    __str__ = __repr__

    @property
    def verified(self) -> bool:
        """True when the kernel's verdict holds and the status says so."""
        return self.verdict is not None and self.verdict.holds and self.status in ("verified", "infeasible")

    def exact(self, key: str) -> list[list[Fraction]]:
        """Witness matrix ``key`` as rows of Fractions.

        Parameters
        ----------
        key : str
            A witness key (P, L, K, Px, M, ...).

        Returns
        -------
        list of list of fractions.Fraction
        """
        return exact.rows_of(self.witness[key])

    def float(self, key: str) -> np.ndarray:
        """Witness matrix ``key`` as floats (for simulation and plots).

        Parameters
        ----------
        key : str
            A witness key.

        Returns
        -------
        numpy.ndarray
        """
        return float_view(self.witness[key])

    @property
    def L(self) -> np.ndarray:
        """The observer gain L as floats."""
        return self.float("L")

    @property
    def K(self) -> np.ndarray:
        """The observer gain K as floats."""
        return self.float("K")

    @property
    def M(self) -> np.ndarray:
        """The state-feedback gain M (u = M x, or u = M x_hat in the loop) as floats."""
        return self.float("M")

    def observer_statespace(self):
        """The observer's linear part as a ``control.StateSpace``: x_hat' = (A - LC) x_hat + [B, L] (u, y)
        (+ the multiplier channel, which is not linear), output x_hat; inputs named u1 .., y1 .., states and
        outputs xhat1 .. (so that ``control.interconnect`` connects it by name).

        Returns
        -------
        control.StateSpace

        Raises
        ------
        KeyError
            When the certificate holds no observer gain L.
        """
        import control
        s = self.system
        L = self.float("L")
        A, B, C = s.num("A"), s.num("B"), s.num("C")
        names = [f"xhat{i + 1}" for i in range(s.n)]
        return control.ss(A - L @ C, np.hstack([B, L]), np.eye(s.n), np.zeros((s.n, s.m + s.p)),
                          inputs=[f"u{i + 1}" for i in range(s.m)] + [f"y{i + 1}" for i in range(s.p)],
                          outputs=names, states=names, name="observer")

    def loop_statespace(self):
        """The certainty-equivalence loop's linear part in xi = (x, e) as a ``control.StateSpace`` with A_cl
        (state feedback: A + BM), no input (the loop has none: u = M x_hat), output xi, states named x1 .., e1 ..
        (the multiplier channels G_cl w are not linear).

        Returns
        -------
        control.StateSpace

        Raises
        ------
        KeyError
            When the certificate holds no feedback M.
        """
        import control
        s = self.system
        A, B, C, M = s.num("A"), s.num("B"), s.num("C"), self.float("M")
        x = [f"x{i + 1}" for i in range(s.n)]
        if "L" not in self.witness:
            return control.ss(A + B @ M, np.zeros((s.n, 0)), np.eye(s.n), np.zeros((s.n, 0)), states=x, outputs=x,
                              name="state feedback")
        L = self.float("L")
        n = s.n
        a_cl = np.block([[A + B @ M, -B @ M], [np.zeros((n, n)), A - L @ C]])
        xi = x + [f"e{i + 1}" for i in range(n)]
        return control.ss(a_cl, np.zeros((2 * n, 0)), np.eye(2 * n), np.zeros((2 * n, 0)), states=xi, outputs=xi,
                          name="certainty-equivalence loop")

    def _repr_html_(self) -> str:
        from html import escape
        head = f"<b>Certificate</b> {escape(self.design)}: <b>{escape(self.status)}</b>"
        if self.route:
            head += f" (route {escape(self.route)})"
        body = f"<br>{escape(self.system.summary())}"
        if self.verdict is not None:
            body += f"<br><i>{escape(self.verdict.proposition.title)}</i>"
            bad = [c.name for c in self.verdict.failed]
            body += f"<br>{len(self.verdict.claims)} claims, " + (f"failed: {escape('; '.join(bad))}" if bad
                                                                   else "every one holds exactly")
        if self.margins:
            def shown(k, v):        # a lower bound rounded down, an upper bound up: the decimal is itself a bound
                import math
                q = Fraction(v)
                if q == 0:
                    return "0"
                unit = Fraction(10) ** (math.floor(math.log10(abs(float(q)))) + 1 - 6)
                k_ = math.ceil(q / unit) if k.endswith("_upper") else math.floor(q / unit)
                text = f"{float(k_ * unit):.6g}"
                return text if Fraction(text) == q else f"~{text}"
            body += "<table>" + "".join(f"<tr><td>{escape(k)}</td><td>{shown(k, v)}</td><td><code>{v}</code></td>"
                                        f"</tr>" for k, v in self.margins.items()) + "</table>"
        gains = [k for k in ("L", "K", "M") if k in self.witness]
        if gains:
            body += "<br>" + ", ".join(f"{k} = {np.array2string(self.float(k), precision=4)}" for k in gains)
        if self.status == "not-applicable":
            body += f"<br>{escape(str(self.provenance.get('why')))}"
        return head + body

    @property
    def decay_rate(self) -> Fraction | None:
        """The proved P-norm rate nu (``margins.decay_rate_lower``), or None."""
        return self.margins.get("decay_rate_lower")

    def to_json(self) -> dict:
        """The certificate file's data (format ``passivity-workbench/certificate/v1``, docs/formats.md).

        Returns
        -------
        dict
        """
        out: dict = {"format": FORMAT, "design": self.design, "status": self.status, "system": self.system.record()}
        if self.witness:
            wit = {k: exact.text_rows(v) for k, v in self.witness.items()}
            wit.update({k: format_rational(v) for k, v in self.constants.items()})
            if self.route:
                wit["route"] = self.route
            out["witness"] = wit
        if self.margins:
            out["margins"] = {k: format_rational(v) for k, v in self.margins.items()}
        if self.dual is not None:
            out["dual"] = {"kind": DESIGNS[self.design].dual_kind,
                           **{k: exact.text_rows(v) for k, v in self.dual.items() if k != "kind"}}
        if self.verdict is not None:
            out["proposition"] = self.verdict.proposition.to_json()
            out["claims"] = [c.to_json() for c in self.verdict.claims]
        if self.provenance:
            out["provenance"] = self.provenance
        return out

    def judged(self, *, failed_status: str = "unverified") -> "Certificate":
        """Ask the kernel.  ``status`` becomes the kernel's ("verified" or "infeasible") only on its verdict,
        else ``failed_status``; an unverified certificate loses its margins and constants (no unproved bound is
        ever stored or printed).

        Parameters
        ----------
        failed_status : str
            The status of a certificate the kernel refutes.

        Returns
        -------
        Certificate
            ``self``.
        """
        claimed = self.status
        if self.status not in ("infeasible",):
            self.status = "verified"          # what is being claimed; the kernel decides
        from ..progress import phase
        with phase(f"the kernel checks the {self.design} certificate exactly"):
            self.verdict = verify(self)
        if self.verdict.holds:
            self.status = self.verdict.status
        else:
            self.status = failed_status if claimed != "infeasible" else "unverified"
            self.margins = {}
            # witness scalars the file needs to be read again (not bounds proved: the status says nothing is)
            self.constants = {k: v for k, v in self.constants.items()
                              if k in ("beta", "gamma_v", "gamma_d", "kappa", "delta")}
        return self

    def save(self, path: str | Path) -> None:
        """Write the certificate file.

        Parameters
        ----------
        path : str or pathlib.Path
            The file (its folder is created).
        """
        import json
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.to_json(), indent=2) + "\n", encoding="utf-8")


def verify(cert: "Certificate | dict | str | Path") -> Verdict:
    """The kernel's verdict on a certificate object, its JSON data, or a file.

    Parameters
    ----------
    cert : Certificate, dict, str or pathlib.Path
        What to check.

    Returns
    -------
    certificates.Verdict
    """
    from certificates import parse_json, read_certificate
    if isinstance(cert, Certificate):
        import json
        return verify_certificate(parse_json(json.dumps(cert.to_json())))
    if isinstance(cert, (str, Path)):
        return verify_certificate(read_certificate(cert))
    return verify_certificate(cert)


def _bound(mat: DomainMatrix, guess: float, lower: bool, proved: bool = True) -> Fraction | None:
    """A short rational bound on an extreme eigenvalue that the kernel's PSD test accepts (``proved``), or the
    first candidate of that search, untested (``proved=False``: :func:`margins_of`)."""
    n = mat.shape[0]
    eye = exact.identity(n)
    simple = Fraction(guess).limit_denominator(1000)   # exact when the eigenvalue is a simple rational
    if abs(float(simple) - guess) <= 1e-12 * max(1.0, abs(guess)):
        if not proved:
            return simple
        shifted = mat - eye * exact.qq(simple) if lower else eye * exact.qq(simple) - mat
        if exact.is_positive_semidefinite(shifted):
            return simple
    slack = 1e-9 * max(1.0, abs(guess))
    if not proved:
        return rational_below(guess - slack) if lower else rational_above(guess + slack)
    for _ in range(12):
        if lower:
            q = rational_below(guess - slack)
            ok = exact.is_positive_semidefinite(mat - eye * exact.qq(q))
        else:
            q = rational_above(guess + slack)
            ok = exact.is_positive_semidefinite(eye * exact.qq(q) - mat)
        if ok:
            return q
        slack = slack * 100 + 1e-12
    return None


def _rate(p: DomainMatrix, q: DomainMatrix, base: Fraction, proved: bool = True) -> Fraction:
    """The P-norm rate: the largest short rational nu with Q - 2 nu P >= 0 (exact), at least ``base``.

    The sharp value is half the smallest generalized eigenvalue of (Q, P); it is tried as a simple rational
    first (exact when it is one, as for Section 6's witness: 1/10), then rounded down to 12 significant digits
    after shrinking the float guess by 1e-12, 1e-9, 1e-6, 1e-3 in turn (the first the exact test accepts;
    ``proved=False``: the first candidate, untested)."""
    from scipy.linalg import eigh
    pf, qf = float_view(p), float_view(q)
    try:
        guess = 0.5 * float(eigh(qf, pf, eigvals_only=True)[0])
    except (ValueError, np.linalg.LinAlgError):
        return base
    simple = Fraction(guess).limit_denominator(1000)
    candidates = [simple] if abs(float(simple) - guess) <= 1e-12 * abs(guess) else []
    candidates += [rational_below(guess * (1 - shrink), sig=12) for shrink in (1e-12, 1e-9, 1e-6, 1e-3)]
    for nu in candidates:
        if nu <= base:
            return base
        if not proved or exact.is_positive_semidefinite(q - p * exact.qq(2 * nu)):
            return nu
    return base


def plainly_indefinite(*mats: DomainMatrix) -> bool:
    """True when one of the symmetric matrices has, in floating point, an eigenvalue below -1e-9 times its largest
    magnitude.  LAPACK's symmetric eigenvalues are within about n eps ||X|| of the exact ones (n = 100: 2e-14),
    so such a matrix is not positive semidefinite and the kernel would refute a witness holding it.  The synthesis
    loops use this to skip the kernel's check (and its file round trip: 0.8 s of a failed rounding at n = 60) on
    rounded candidates that cannot verify; it never accepts anything.

    Parameters
    ----------
    *mats : sympy.polys.matrices.DomainMatrix
        Symmetric matrices (a witness's P and Q).

    Returns
    -------
    bool
    """
    for mat in mats:
        ev = np.linalg.eigvalsh(float_view(mat))
        if ev.size and ev[0] < -1e-9 * max(abs(ev[0]), abs(ev[-1])):
            return True
    return False


def margins_of(p: DomainMatrix, q: DomainMatrix, *, proved: bool = True) -> dict[str, Fraction]:
    """Rational margins of the pair (P, Q) for the kernel to prove: eigenvalue bounds and the P-norm rate.

    Each margin is the first of a list of short rational candidates that an exact test accepts.  With
    ``proved=False`` each is the first candidate, untested.  The kernel checks every margin a certificate states
    (certificates.checks), so when it verifies a certificate stating these, each first candidate holds and is
    what the tested search returns; a caller whose certificate is refuted asks again with ``proved=True``
    (theorems.instances.observer_certificate), and so gets the tested margins in every case without paying for
    the tests twice where they hold (the campaigns' wide instances, n = 11..24: 9.8 of the certificate's 34 ms).

    Parameters
    ----------
    p, q : sympy.polys.matrices.DomainMatrix
        The storage and its dissipation (both symmetric).
    proved : bool
        Test each candidate exactly (the margins returned hold) or not (the caller has the kernel decide).

    Returns
    -------
    dict
        ``lambda_min_P_lower``, ``lambda_max_P_upper``, ``lambda_min_Q_lower``, ``decay_rate_lower`` (empty when
        P or Q is not positive definite in floating point).
    """
    ev_p = np.linalg.eigvalsh(float_view(p))
    ev_q = np.linalg.eigvalsh(float_view(q))
    out: dict[str, Fraction] = {}
    if ev_p[0] <= 0 or ev_q[0] <= 0 or not exact.is_symmetric(p) or not exact.is_symmetric(q):
        return out
    lo_p, hi_p = _bound(p, ev_p[0], True, proved), _bound(p, ev_p[-1], False, proved)
    lo_q = _bound(q, ev_q[0], True, proved)
    if lo_p is not None and lo_p > 0:
        out["lambda_min_P_lower"] = lo_p
    if hi_p is not None:
        out["lambda_max_P_upper"] = hi_p
    if lo_q is not None and lo_q > 0:
        out["lambda_min_Q_lower"] = lo_q
    if "lambda_min_Q_lower" in out and "lambda_max_P_upper" in out:
        out["decay_rate_lower"] = _rate(p, q, out["lambda_min_Q_lower"] / (2 * out["lambda_max_P_upper"]), proved)
    return out
