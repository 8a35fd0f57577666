"""Claims and verdicts: what the kernel says about a certificate.

A :class:`Claim` is one exact fact, true or false.  A :class:`Verdict` is the kernel's
answer on one certificate: the proposition the certificate stands for (the design's
statement, :mod:`certificates.designs`), every claim checked, and the status that follows
from them.  Verdicts are frozen and are built only by the kernel (through
:class:`Ledger`); constructing one elsewhere raises ``TypeError``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["Claim", "Proposition", "Verdict", "STATUSES", "Ledger"]

# status of a verdict: a positive certificate whose claims all hold; an infeasibility
# certificate whose claims all hold; some claim false; a file that makes no exact claim
STATUSES = ("verified", "infeasible", "refuted", "no claim")
# (status in the file, kernel's status) pairs that agree
_AGREE = {("verified", "verified"), ("infeasible", "infeasible"), ("unverified", "refuted"), ("refuted", "refuted"),
          ("infeasible-numerical", "no claim"), ("not-applicable", "no claim")}
_KERNEL = object()


@dataclass(frozen=True)
class Claim:
    """One exact fact about a certificate: its name, whether it holds, and a detail (a value that explains it)."""
    name: str
    holds: bool
    detail: str = ""

    def to_json(self) -> dict:
        """The claim as JSON data.

        Returns
        -------
        dict
            ``name``, ``holds`` and (when there is one) ``detail``.
        """
        out = {"name": self.name, "holds": self.holds}
        if self.detail:
            out["detail"] = self.detail
        return out


@dataclass(frozen=True)
class Proposition:
    """What a verified certificate of a design proves: the statement (with the paper's theorem and
    equation numbers), the assumptions on the set-valued map and the plant's solutions that the
    statement quantifies over (not data in the certificate, so not checked), and the hypotheses
    on the data that the kernel proves (the claims)."""

    key: str
    title: str
    statement: str
    assumptions: tuple[str, ...] = ()

    def to_json(self) -> dict:
        """The proposition as JSON data.

        Returns
        -------
        dict
            ``key``, ``title``, ``statement``, ``assumptions``.
        """
        return {"key": self.key, "title": self.title, "statement": self.statement,
                "assumptions": list(self.assumptions)}


@dataclass(frozen=True)
class Verdict:
    """The kernel's answer: frozen, built only by the kernel."""

    design: str
    proposition: Proposition
    claims: tuple[Claim, ...]
    kind: str                          # "certificate" | "infeasibility" | "none"
    stored_status: str = ""            # the status the file claimed ("" when there was no file)
    _key: object = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        if self._key is not _KERNEL:
            raise TypeError("verdicts are built only by the kernel (certificates.verify_certificate)")

    @property
    def holds(self) -> bool:
        """True when every claim holds (and the file made a claim)."""
        return self.kind != "none" and bool(self.claims) and all(c.holds for c in self.claims)

    @property
    def failed(self) -> list[Claim]:
        """The claims that are false."""
        return [c for c in self.claims if not c.holds]

    @property
    def status(self) -> str:
        """``verified`` (a certificate, every claim true), ``infeasible`` (an infeasibility certificate,
        every claim true), ``refuted`` (some claim false) or ``no claim`` (the file makes none).
        """
        if self.kind == "none":
            return "no claim"
        if not self.holds:
            return "refuted"
        return "infeasible" if self.kind == "infeasibility" else "verified"

    @property
    def status_mismatch(self) -> str | None:
        """Why the status stored in the file disagrees with the kernel's, or None."""
        if (self.stored_status, self.status) in _AGREE:
            return None
        return f"the file says status {self.stored_status!r}; the kernel's verdict is {self.status!r}"

    def to_json(self) -> dict:
        """The verdict as JSON data (what ``workbench verify --json`` prints).

        Returns
        -------
        dict
            ``status``, ``design``, ``proposition``, ``claims``, ``failed``, ``stored_status``, ``status_mismatch``.
        """
        return {"status": self.status, "design": self.design, "proposition": self.proposition.to_json(),
                "claims": [c.to_json() for c in self.claims], "failed": [c.name for c in self.failed],
                "stored_status": self.stored_status, "status_mismatch": self.status_mismatch}

    def _repr_html_(self) -> str:
        def escape(text: str) -> str:
            return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
        rows = "".join(f"<tr><td>{escape(c.name)}</td><td>{'yes' if c.holds else '<b>NO</b>'}</td></tr>"
                       for c in self.claims)
        return (f"<b>Verdict</b> {escape(self.design)}: <b>{escape(self.status)}</b><br>"
                f"<i>{escape(self.proposition.title)}</i><table>{rows}</table>")


class Ledger:
    """The kernel's working list of claims for one certificate; its :meth:`verdict` is the only way to a
    :class:`Verdict`.  Only the kernel's check modules use it (tests/test_architecture.py)."""

    def __init__(self):
        self.claims: list[Claim] = []

    def add(self, name: str, holds: bool, detail: str = "") -> bool:
        """Record a claim.

        Parameters
        ----------
        name : str
            The claim.
        holds : bool
            Whether it holds (computed from the data).
        detail : str
            A value that explains it.

        Returns
        -------
        bool
            ``holds``.
        """
        self.claims.append(Claim(name, bool(holds), detail))
        return bool(holds)

    def verdict(self, design: str, proposition: Proposition, kind: str, stored_status: str) -> Verdict:
        """The frozen verdict of the recorded claims.

        Parameters
        ----------
        design : str
            The design.
        proposition : Proposition
            What the certificate stands for.
        kind : {"certificate", "infeasibility", "none"}
            What the file claims.
        stored_status : str
            The status the file says.

        Returns
        -------
        Verdict
        """
        return Verdict(design, proposition, tuple(self.claims), kind, stored_status, _KERNEL)
