"""One canonical system behind every verdict (contract v1.2).

A system file can write one system several ways: the LCS (21) ``0 <= w _|_ H x + E u + F >= 0``; the
Lur'e form with ``kind = "complementarity"`` and the same E, F; the Lur'e form with a polyhedral normal
cone (12) ``S(t) = {z : M z + N u + F >= 0}`` with M = I and N = E (or E written in the plant instead of
N, or both).  These are one system, and every hypothesis of a proposition (E == 0 for the separation
route, the origin admissible, D) is a property of the system, not of its spelling.  This module reduces
every spelling, once, to the data the propositions are stated on:

``polyhedral``
    w in N(S(u(t)); z), z = H x, S(u) = {z : M z + N u + F >= 0} (paper (12), (16), (24)), where the
    file's E and F are folded into the polyhedron: a Lur'e ``normal-cone`` map on z = H x + E u + F_z
    with S = {M z + N_0 u + F_0 >= 0} is S(u) = {z : M z + (M E + N_0) u + (M F_z + F_0) >= 0}, and the
    LCS (21) and the Lur'e complementarity map are M = I, N = E, F = F.  D must be 0 here (the sweeping
    process (16) has no feedthrough).
``separable``
    w in rho(H x - D w + E u + F) with rho time-independent and componentwise (the kinds of
    :data:`SEPARABLE_PARAMS`), D possibly nonzero (Remark 5, (41)).
``unspecified``
    a Lur'e certificate that does not state its map (format v1): w in rho(H x - D w + E u + F) with rho
    an assumed maximal monotone map.

What the propositions ask of the canonical data (each a method below):

* the constraint's input feedthrough is zero (:meth:`Canonical.input_free`): N == 0 for a polyhedron,
  E == 0 otherwise.  With u = M x_hat, the separation route of Theorems 7-9 needs it; a nonzero one
  makes the loop the state-dependent sweeping process (58).
* the input moves the constraint by a translation of z (:attr:`Canonical.E`): for a polyhedron, some E
  with N = M E.  Then S(u) = S(0) - E u, i.e. z in S(u) iff z + E u in S(0), and N(S(u); z) =
  N(S(0); z + E u): the map is rho_0(H x + E u) with rho_0 = N(S(0); .) time-independent, which is
  the form Theorem 6 (u = M x, z = (H + E M) x) and the direct loop route need.  When M does not have
  full column rank, E is not unique: any two differ by a matrix K with M K = 0, and since
  S(0) + k = S(0) for M k = 0, every choice gives the same map; :func:`translation` picks the solution
  whose free unknowns (the non-pivot columns of M's reduced row echelon form) are 0.
* the origin is admissible (:meth:`Canonical.origin_admissible`): 0 in S(0), i.e. F >= 0, for a
  polyhedron; for a product of intervals N([lo, hi]; . + F) it is lo <= F <= hi componentwise; for
  any other map it is not data the kernel can decide (None: the proposition assumes 0 in rho(F)).
* the map is a normal cone of a polyhedron (:meth:`Canonical.is_normal_cone`), as Lemmas 3, 4 and
  Theorem 8 need: a polyhedron, or a separable map whose every component is complementarity or
  N([lo, hi]; .) (a box).
* the map is the complementarity of the LCS (21) (:meth:`Canonical.is_complementarity`): a
  polyhedron with M = I, the case of Theorem 9.

Two spellings are the same system when :func:`differences` finds nothing: the same A, B, C, G, H, D
and the same canonical map, polyhedra compared as sets of rows of [M N F] each scaled by a positive
number (the same half-spaces) without the zero rows.  Two descriptions of one polyhedron by different
sets of half-spaces (an implied row added) are different systems here: the comparison is conservative.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from . import exact
from .exact import entrywise_nonnegative, equal, identity, is_zero, rows_of

__all__ = ["Canonical", "canonical_of", "translation", "differences", "range_widths", "SEPARABLE_PARAMS",
           "NORMAL_CONE_KINDS"]

# the separable kinds of a [mapping] table and their parameters (list-valued ones for piecewise-linear)
SEPARABLE_PARAMS = {
    "complementarity": (), "sign": ("amplitude",), "relay": ("amplitude",), "coulomb": ("mu",),
    "saturation": ("slope", "limit"), "dead-zone": ("width", "slope"), "normal-cone-interval": ("lo", "hi"),
    "relay-dead-zone": ("width", "amplitude"), "piecewise-linear": ("breaks", "slopes", "jumps", "w0"),
}
LIST_PARAMS = ("breaks", "slopes", "jumps")
# components that are normal cones of an interval (a half-line for complementarity): their product is N(box)
NORMAL_CONE_KINDS = ("complementarity", "normal-cone-interval")


@dataclass(frozen=True)
class Canonical:
    """The canonical data of a system (module docstring); built only by :func:`canonical_of`."""

    kind: str                                  # "polyhedral" | "separable" | "unspecified"
    D: DomainMatrix | None = None              # the feedthrough of (41), None when zero or absent
    M: DomainMatrix | None = None              # polyhedral: S(u) = {z : M z + N u + F >= 0}
    N: DomainMatrix | None = None              # polyhedral: None when the system has no input
    F: DomainMatrix | None = None              # polyhedral: r x 1; separable: the offset of z, l x 1
    E: DomainMatrix | None = None              # the translation (polyhedral, None if there is none) or E
    components: tuple = field(default=())      # separable: ((kind, ((param, value), ...)), ...)

    def input_free(self) -> bool:
        """The constraint does not depend on u: N == 0 (polyhedral) or E == 0.

        Returns
        -------
        bool
        """
        m = self.N if self.kind == "polyhedral" else self.E
        return m is None or is_zero(m)

    def is_normal_cone(self) -> bool | None:
        """rho is the normal cone of a polyhedron.

        Returns
        -------
        bool or None
            None when the certificate does not say what rho is.
        """
        if self.kind == "unspecified":
            return None
        return self.kind == "polyhedral" or all(kind in NORMAL_CONE_KINDS for kind, _ in self.components)

    def is_complementarity(self) -> bool:
        """The LCS (21): a polyhedron with M = I.

        Returns
        -------
        bool
        """
        return self.kind == "polyhedral" and self.M.shape[0] == self.M.shape[1] and \
            equal(self.M, identity(self.M.shape[0]))

    def origin_admissible(self) -> bool | None:
        """0 in S(0) (polyhedral: F >= 0; intervals: lo <= F_i <= hi).

        Returns
        -------
        bool or None
            None when the kernel cannot decide (another map: 0 in rho(F) is then an assumption).
        """
        if self.kind == "polyhedral":
            return entrywise_nonnegative(self.F)
        if self.kind == "unspecified" or not all(kind in NORMAL_CONE_KINDS for kind, _ in self.components):
            return None
        for (kind, params), (f,) in zip(self.components, rows_of(self.F)):
            lo, hi = (Fraction(0), None) if kind == "complementarity" else (dict(params)["lo"], dict(params)["hi"])
            if f < lo or (hi is not None and f > hi):
                return False
        return True


def _range_width(kind: str, params: dict) -> Fraction | None:
    """The length of the range {w : w in rho_i(z) for some z} of one component, or None when it is unbounded.

    The relay, sign and Coulomb graphs take every value in [-a, a] (a = amplitude, mu), the saturation every
    value in [-limit, limit], the relay with dead zone every value in [-a, a]; a dead zone of slope 0 is w = 0.
    A piecewise-linear graph (w = w0 left of breaks[0], then a vertical segment jumps[j] at breaks[j] and
    slopes[j + 1] up to the next break) is bounded when its two outer slopes are 0, and its graph is then a
    connected path through the node values below, so its range is [min, max] of them (for any signs: the
    length is right even for a graph that is not monotone).
    """
    if kind in ("sign", "relay", "relay-dead-zone"):
        return 2 * abs(params["amplitude"])
    if kind == "coulomb":
        return 2 * abs(params["mu"])
    if kind == "saturation":
        return 2 * abs(params["limit"])
    if kind == "dead-zone":
        return Fraction(0) if params["slope"] == 0 else None
    if kind == "piecewise-linear":
        breaks, slopes, jumps = params["breaks"], params["slopes"], params["jumps"]
        if not slopes or slopes[0] != 0 or slopes[-1] != 0 or len(slopes) != len(breaks) + 1 \
                or len(jumps) != len(breaks):
            return None
        nodes, w = [params["w0"]], params["w0"]
        for j, b in enumerate(breaks):
            w += jumps[j]
            nodes.append(w)
            if j + 1 < len(breaks):
                w += slopes[j + 1] * (breaks[j + 1] - b)
                nodes.append(w)
        return max(nodes) - min(nodes)
    return None                                   # complementarity, normal-cone-interval: unbounded


def range_widths(c: Canonical) -> list[Fraction] | None:
    """The range lengths of rho's components (delta^2 >= their sum of squares bounds |w - w_hat|^2 for any w,
    w_hat in the range), or None when some component's range is unbounded, the map is a polyhedral normal cone
    (unbounded: every normal cone is a cone) or the system does not state rho.

    Parameters
    ----------
    c : Canonical
        The canonical data.

    Returns
    -------
    list of fractions.Fraction or None
    """
    if c.kind != "separable":
        return None
    out = [_range_width(kind, dict(params)) for kind, params in c.components]
    return None if any(x is None for x in out) else out


def translation(m: DomainMatrix, n: DomainMatrix) -> DomainMatrix | None:
    """An exact E with M E = N (free unknowns 0, module docstring), or None when there is none.

    Parameters
    ----------
    m, n : sympy.polys.matrices.DomainMatrix
        M (r x l) and N (r x k).

    Returns
    -------
    sympy.polys.matrices.DomainMatrix or None
    """
    r, l_dim = m.shape
    if is_zero(n):
        return exact.zeros(l_dim, n.shape[1])
    if r == l_dim and equal(m, identity(r)):
        return n
    red, pivots = DomainMatrix.hstack(m, n).rref()
    rows = red.to_list()
    if any(p >= l_dim for p in pivots):          # a pivot in N's columns: 0 = nonzero, inconsistent
        return None
    out = [[QQ(0)] * n.shape[1] for _ in range(l_dim)]
    for i, p in enumerate(pivots):
        out[p] = rows[i][l_dim:]
    return DomainMatrix(out, (l_dim, n.shape[1]), QQ).to_dense()


def canonical_of(form: str, l_dim: int, e: DomainMatrix | None, f: DomainMatrix, d: DomainMatrix | None,
                 mapping: dict | None) -> Canonical:
    """The canonical data of a system (module docstring).

    Parameters
    ----------
    form : {"lcs", "lure"}
        The file's sign convention.
    l_dim : int
        l.
    e : sympy.polys.matrices.DomainMatrix or None
        E (l x m), None when the system states no input.
    f : sympy.polys.matrices.DomainMatrix
        F (l x 1).
    d : sympy.polys.matrices.DomainMatrix or None
        D (lure form only).
    mapping : dict or None
        The parsed map: ``{"kind": "normal-cone", "M", "N", "F"}`` (exact matrices, N None without input),
        ``{"components": ((kind, params), ...)}``, or None (lcs: complementarity; lure: unspecified).

    Returns
    -------
    Canonical
    """
    d = None if d is None or is_zero(d) else d
    if mapping is None and form == "lcs":
        mapping = {"components": (("complementarity", ()),) * l_dim}
    if mapping is None:
        return Canonical("unspecified", D=d, F=f, E=e)
    if mapping.get("kind") == "normal-cone":
        mm = mapping["M"]
        n0, f0 = mapping["N"], mapping["F"]
        n_eff = None if e is None else mm * e + (n0 if n0 is not None else exact.zeros(mm.shape[0], e.shape[1]))
        return Canonical("polyhedral", D=d, M=mm, N=n_eff, F=mm * f + f0,
                         E=None if n_eff is None else translation(mm, n_eff))
    comps = tuple(mapping["components"])
    if d is None and all(kind == "complementarity" for kind, _ in comps):
        return Canonical("polyhedral", M=identity(l_dim), N=e, F=f, E=e)
    return Canonical("separable", D=d, F=f, E=e, components=comps)


def _row_set(c: Canonical) -> frozenset:
    """The half-spaces of a polyhedron: rows of [M N F] scaled so that the first nonzero entry is +-1."""
    with_input = c.N is not None and not is_zero(c.N)     # no input and a zero N are the same constraint
    blocks = [rows_of(b) for b in [c.M] + ([c.N] if with_input else []) + [c.F]]
    rows = [[x for b in blocks for x in b[i]] for i in range(c.M.shape[0])]
    out = set()
    for row in rows:
        lead = next((x for x in row if x != 0), None)
        if lead is not None:
            out.add(tuple(x / abs(lead) for x in row))
    return frozenset(out)


def _same(a, b) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return equal(a, b)


def _same_input(a, b) -> bool:
    """E (or B) of two systems; a system that states no input is one whose input matrix is 0."""
    if a is None or b is None:
        return all(x is None or is_zero(x) for x in (a, b))
    return equal(a, b)


def differences(a: dict, b: dict) -> list[str]:
    """What differs between two parsed systems (:func:`certificates.files.parse_system`), as canonical
    systems: the names of the data that differ (empty: the same system, whatever the spelling).

    Parameters
    ----------
    a, b : dict
        Parsed systems (``A``, ``B`` (optional), ``C``, ``G``, ``H``, ``canonical``).

    Returns
    -------
    list of str
    """
    out = [key for key in ("A", "C", "G", "H") if not equal(a[key], b[key])]
    if not _same_input(a.get("B"), b.get("B")):
        out.append("B")
    if not _same_input(a.get("Bd"), b.get("Bd")):
        out.append("Bd (the disturbance channel)")
    if out:
        return out
    ca, cb = a["canonical"], b["canonical"]
    if not _same(ca.D, cb.D):
        out.append("D (the feedthrough of (41))")
    if ca.kind != cb.kind:
        out.append(f"the set-valued map ({ca.kind} against {cb.kind})")
    elif ca.kind == "polyhedral":
        if _row_set(ca) != _row_set(cb):
            out.append("the constraint set S(u) = {z : M z + N u + F >= 0} (mapping M, N, F with E and F)")
    else:
        if not _same_input(ca.E, cb.E):
            out.append("E (the constraint's input feedthrough)")
        if not _same(ca.F, cb.F):
            out.append("F")
        if ca.components != cb.components:
            out.append("the set-valued map's kind or parameters")
    return out
