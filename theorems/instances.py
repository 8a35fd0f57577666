"""Observer instances for the campaigns, valid by construction (hypothesis strategies), with the exact
certificate of their constructed witness; negative controls break exactly one hypothesis and say which."""
from __future__ import annotations

from dataclasses import dataclass, replace
from fractions import Fraction

import numpy as np
from hypothesis import strategies as st

from certificates import Claim, exact
from certificates.checks import lyapunov_q
from workbench.model.mappings import SeparableMap, is_monotone_graph, mapping_from_spec
from workbench.model.signals import Piece, PiecewiseAffine, SineInput
from workbench.model.systems import System, system_from_arrays
from workbench.oracle.reading import OracleInput
from workbench.simulation import Trajectory, simulate
from workbench.strategies import (MAP_TABLE_KINDS, admissible_state, cached_integers, cached_sampled_from,
                                  cached_strategy, domain_points, integer_rows, monotone_map_tables,
                                  non_monotone_maps, observer_problems, pac_input_pieces, sine_channels, step_sizes)
from workbench.synthesis.certificate import Certificate, margins_of

from .memo import memoized

__all__ = ["ObserverInstance", "observer_certificate", "hypotheses_of_observer", "observer_instances", "T_END",
           "THETAS", "WIDE_L"]

T_END = Fraction(2)
# the thetas a campaign draws where the discrete bound is derived for them (theorems/theorem4.py)
THETAS = (Fraction(1, 2), Fraction(2, 3), Fraction(1))
# the multiplier counts of the "wide" instances: beyond the engine's enumeration (10), its pivoting LCP path
WIDE_L = tuple(range(11, 25))


@dataclass
class ObserverInstance:
    """Plant + observer + input + initial states + step, with the exact observer certificate."""

    system: System
    rho: SeparableMap
    certificate: Certificate
    u: PiecewiseAffine
    x0: list
    xhat0: list
    h: Fraction
    t_end: Fraction
    extended: bool = False
    y_at_jumps: str = "post"
    observer_uses_D: bool = True
    broken: str = ""                       # the hypothesis a negative control breaks
    observer_rho: SeparableMap | None = None
    gains: tuple | None = None             # (L, K) actually used, when they differ from the certificate's
    theta: Fraction = Fraction(1)          # the scheme's theta (theorems/theorem4.py: the bound for theta < 1)
    rho_table: dict | None = None          # the [mapping] table drawn (the oracle reads it by its own code)
    u_data: object | None = None           # the input's data as drawn (workbench.oracle.reading.OracleInput)

    @property
    def paths(self) -> tuple:
        """The paths this instance runs (the campaign report's shares): n, each map kind, l > 10 (the engine's
        pivoting LCP path, docs/simulation.md), theta and the input kind.

        Returns
        -------
        tuple of str
        """
        out = [f"n={self.system.n}", f"theta={self.theta}"]
        if self.rho_table is None:
            out.append("map:hand-built")
        elif "component" in self.rho_table:
            out += sorted({f"map:{c['kind']}" for c in self.rho_table["component"]})
        else:
            out.append(f"map:{self.rho_table.get('kind', 'complementarity')}")
        if self.system.l > 10:
            out.append("l>10 (pivoting)")
        sines = isinstance(self.u_data, OracleInput) and self.u_data.sines
        out.append("input:sine" if sines else ("input:affine, jumps" if self.u.jumps(self.t_end) else "input:affine"))
        return tuple(out)

    @property
    def used_gains(self) -> tuple:
        """(L, K) actually run: the certificate's, or a negative control's broken ones."""
        c = self.certificate
        return self.gains if self.gains is not None else (c.exact("L"), c.exact("K"))

    def certificate_of_run(self) -> Certificate:
        """The certificate of the gains actually run (a negative control's broken gains: refuted).

        Returns
        -------
        workbench.synthesis.Certificate
        """
        if self.gains is None:
            return self.certificate
        c = self.certificate
        return observer_certificate(self.system, c.witness["P"], exact.matrix(self.gains[0]),
                                    exact.matrix(self.gains[1]), c.design)

    def simulate(self) -> Trajectory:
        """Simulate plant and observer.

        Returns
        -------
        workbench.simulation.Trajectory
        """
        return self.simulate_with(h=self.h)

    def simulate_with(self, *, h) -> Trajectory:
        """Simulate plant and observer with another step (the accuracy check's h/2).

        Parameters
        ----------
        h : rational
            The step.

        Returns
        -------
        workbench.simulation.Trajectory
        """
        return _simulated(self.system, self.u, self.t_end, h, theta=self.theta, x0=self.x0, xhat0=self.xhat0,
                          rho=self.rho, observer=self.used_gains, observer_rho=self.observer_rho,
                          y_at_jumps=self.y_at_jumps, observer_uses_D=self.observer_uses_D)


def _simulated(system: System, u, t_end, h, **options) -> Trajectory:
    """``simulate(system, u, t_end, h, **options)``, memoized inside a campaign (theorems/memo.py: hypothesis
    runs the same plant, input and step again and again)."""
    maps = ("rho", "observer_rho")              # frozen, and the same objects on every call of an example
    rest = {k: v for k, v in options.items() if k not in maps}
    return memoized("simulation", lambda: simulate(system, u, t_end, h, **options), (t_end, h, rest),
                    shared=(system, u, *(options.get(k) for k in maps)))


def observer_certificate(system: System, P, L, K, design: str) -> Certificate:
    """The exact certificate (P, L, K, Q, margins) of a constructed witness, judged by the kernel; inside a
    campaign memoized on (system, P, L, K, design), which hypothesis draws again and again (theorems/memo.py).

    Parameters
    ----------
    system : System
        The plant.
    P, L, K : list or DomainMatrix
        The witness.
    design : str
        observer-basic or observer-extended.

    Returns
    -------
    workbench.synthesis.Certificate
        A refuted one keeps the margins it claims (a negative control's bound).
    """
    return memoized("certificate", lambda: _judged_certificate(system, P, L, K, design), (P, L, K, design),
                    shared=(system,))


def _judged_certificate(system: System, P, L, K, design: str) -> Certificate:
    p = P if not isinstance(P, list) else exact.matrix(P)
    l_gain = L if not isinstance(L, list) else exact.matrix(L)
    k = K if not isinstance(K, list) else exact.matrix(K)
    q = lyapunov_q(system.A - l_gain * system.C, p)
    # the margins proposed untested and proved by the kernel's check; a refuted certificate is judged again
    # with the margins margins_of proves itself, so that the result is that of proved margins whatever happens
    for proved in (False, True):
        cert = Certificate(design=design, status="verified", system=system,
                           witness={"P": p, "L": l_gain, "K": k, "Q": q}, margins=margins_of(p, q, proved=proved))
        claimed = dict(cert.margins)
        cert.judged(failed_status="refuted")
        if cert.verdict.holds or not claimed:     # no margin claimed: none untested, the same verdict again
            break
    if not cert.margins:
        cert.margins = claimed          # a negative control keeps the bound it claims (and must violate)
    return cert


def hypotheses_of_observer(inst: ObserverInstance) -> list[Claim]:
    """The kernel's claims on the gains run, and the map's properties (Lemmas 2-6, Theorems 4-5).

    Parameters
    ----------
    inst : ObserverInstance
        The instance.

    Returns
    -------
    list of certificates.Claim
    """
    claims = list(inst.certificate_of_run().verdict.claims)
    if inst.rho is None:                      # rho = N_S of the system's polyhedron S (F_S > 0: 0 in S)
        fs = inst.rho_table["F"]
        claims.append(Claim("rho = N_S maximal monotone (S closed convex, nonempty: F_S > 0)", min(fs) > 0))
        return claims
    claims.append(Claim("rho maximal monotone (declared; sampled)",
                        inst.rho.monotone and all(is_monotone_graph(g) for g in inst.rho.graphs)))
    return claims


def _rows(m):
    return exact.rows_of(m)


@st.composite
def observer_instances(draw, *, form: str = "lure", extended: bool = False, jumps: bool = False,
                       maps: str = "monotone", max_dim: int = 4, with_D: bool = False, broken: str = "",
                       accumulating: bool = False, hard: bool = False, thetas: tuple = (Fraction(1),),
                       smooth_inputs: bool = False, wide_share: int = 0, polyhedral_share: int = 0,
                       map_kinds: tuple = MAP_TABLE_KINDS):
    """Observer instances valid by construction.

    Parameters
    ----------
    form : {"lure", "lcs"}
        (13) with a random maximal monotone rho, or (21) with E != 0 (input jumps move the admissible set).
    extended : bool
        The extended observer.
    jumps : bool
        pAC inputs with jumps (else AC).
    maps : {"monotone", "polyhedral", "non-monotone"}
        The map.
    max_dim : int
        Bound on n.
    with_D : bool
        A feedthrough D (Remark 5).
    broken : str
        "" or the hypothesis a negative control breaks: "L", "K", "y(t-)", "D ignored".
    accumulating : bool
        Breakpoints accumulating like the Section 6 input.
    hard : bool
        l up to n, margins down to 1e-6, scaled states.
    thetas : tuple of Fraction
        The scheme's thetas to draw from (evenly).
    smooth_inputs : bool
        Half the inputs are sines (no jumps: not with ``jumps``).
    wide_share : int
        0, or k: one instance in k (on average) has l = n in WIDE_L with complementarity (the pivoting path).
    polyhedral_share : int
        0, or k: one instance in k (of the others) has the polyhedral map rho = N_S, S = {z : M_S z + F_S >= 0}
        (the ``normal-cone`` kind with a matrix M_S; F_S > 0 puts 0 inside S), carried by the system itself.
    map_kinds : tuple of str
        The ``[mapping]`` kinds a monotone map's components are drawn from (evenly).

    Returns
    -------
    hypothesis.strategies.SearchStrategy of ObserverInstance
    """
    need_k = broken in ("y(t-)", "K")
    # each path (n, l, map kind, theta, input kind) is its own sampled_from draw (even over its choices): one
    # seeded random for all of them was worse, hypothesis's mutations copy the seed and with it every path at once
    pick = lambda options: draw(cached_sampled_from(tuple(options)))
    wide = bool(wide_share) and maps == "monotone" and pick(range(wide_share)) == 0
    if wide:
        n_dim = l_wide = pick(WIDE_L)
    else:
        n_dim = pick(range(1, max_dim + 1))
        l_wide = pick(range(1, min(n_dim, max_dim if hard else 2) + 1))
    prob = draw(cached_strategy(observer_problems, min_dim=n_dim, max_dim=n_dim, extended=extended or need_k,
                                min_multipliers=l_wide, max_multipliers=l_wide,
                                max_scale_exponent=1 if hard and not wide else 0,
                                tiny_margin_exponent=6 if hard and not wide else 0,
                                nonzero_k=need_k, nonzero_c=broken in ("L", "K", "y(t-)")))
    s0 = prob.system
    n, l_dim = s0.n, s0.l
    ints = lambda r, c, lo=-2, hi=2: integer_rows(draw, r, c, lo, hi)
    E = ints(l_dim, 1, 1, 3) if form == "lcs" else [[0] for _ in range(l_dim)]
    F = [draw(cached_integers(0, 2)) for _ in range(l_dim)] if form == "lcs" else [0] * l_dim
    D = None
    if with_D:
        d = draw(cached_integers(1, 3))
        skew = draw(cached_integers(-2, 2))
        D = [[Fraction(d) if i == j else (Fraction(skew) if i < j else Fraction(-skew)) for j in range(l_dim)]
             for i in range(l_dim)]                           # D + D^T = 2 d I > 0
    K = prob.K0
    h_matrix = s0.H
    if extended or need_k:
        # the plant must be well posed too (Assumptions 1, 2): H G = G^T P0 G + K0 C G > 0 needs care.
        # K0 = kappa (C G)^T makes K0 C G = kappa (C G)^T (C G) >= 0; H = G^T P0 + K0 C keeps the witness.
        kappa = draw(cached_integers(1 if need_k else 0, 2))
        k_m = (s0.C * s0.G).transpose() * exact.qq(Fraction(kappa))
        K = _rows(k_m)
        h_matrix = s0.G.transpose() * exact.matrix(prob.P0) + k_m * s0.C
    system = system_from_arrays(s0.A, s0.G, h_matrix, s0.C, B=s0.B, E=E, F=F, D=D,
                                form="lcs" if form == "lcs" else "lure", name=s0.name)
    # the map as a user writes it ([mapping] table), built by the engine's reader; the oracle reads the same table
    table = None
    if form == "lcs" or wide:
        table = {"kind": "complementarity"}
    elif maps == "polyhedral":
        comps = []
        for _ in range(l_dim):
            lo = -draw(cached_integers(1, 4))
            comps.append({"kind": "normal-cone-interval", "lo": lo, "hi": lo + draw(cached_integers(1, 6))})
        table = {"component": comps}
    elif maps != "non-monotone" and polyhedral_share and not wide and pick(range(polyhedral_share)) == 0:
        r = pick((1, 2, 3))
        table = {"kind": "normal-cone", "M": ints(r, l_dim), "F": [pick((1, 2, 3)) for _ in range(r)]}
        system = replace(system, mapping=table)
    elif maps != "non-monotone":
        table = draw(monotone_map_tables(l_dim, component_kinds=[pick(map_kinds) for _ in range(l_dim)]))
    polyhedral = table is not None and table.get("kind") == "normal-cone"
    if polyhedral:
        rho = None                            # the system carries the map (engine and oracle read it there)
    else:
        rho = mapping_from_spec(table, l_dim) if table is not None else draw(non_monotone_maps(l_dim))
    design = "observer-extended" if (extended or need_k) else "observer-basic"
    cert = observer_certificate(system, prob.P0, prob.L0, K, design)
    if smooth_inputs and not jumps and pick((False, True)):
        channels = draw(cached_strategy(sine_channels, dim=1, max_amplitude=2))
        u, u_data = SineInput(channels), OracleInput(sines=[(0, *c) for c in channels], dim=1)
    else:
        pieces = draw(cached_strategy(pac_input_pieces, dim=1, t_end=T_END, jumps=jumps,
                                      accumulating=accumulating, max_amplitude=5 if form == "lcs" else 2))
        u, u_data = PiecewiseAffine([Piece(*p) for p in pieces]), OracleInput(pieces)
    fr = lambda: draw(cached_integers(0, 8)) / 8
    if polyhedral:                            # z = H x in S: x0 with z = 0 (inside: F_S > 0), x_hat0 with a small z
        x0 = _null_part(system, draw, n).tolist()
        xhat0 = _inside_polyhedron(system, table, [fr() - 0.5 for _ in range(l_dim)])
    else:
        x0 = admissible_state(system, rho, u, [fr() for _ in range(l_dim)])
        x0 = (np.array(x0) + _null_part(system, draw, n)).tolist()
        xhat0 = _admissible_observer_state(system, rho, u, x0, K, [fr() for _ in range(l_dim)], draw)
    if jumps and form == "lcs":
        xhat0 = _separated_observer_state(system, K, xhat0, draw)
    h = draw(cached_strategy(step_sizes))
    theta = pick(thetas)
    if wide:
        h, theta = _pivoting_step(system, prob.L0, K, h, theta)
    if jumps and form == "lcs":
        extra = _forced_jump(system, rho, u, x0, h, draw, observer=(prob.L0, K), xhat0=xhat0,
                             taken={p[0] for p in pieces}, theta=theta)
        pieces = pieces + [extra]           # both readings from the same data (the engine's merges come after)
        u, u_data = PiecewiseAffine([Piece(*p) for p in pieces]), OracleInput(pieces)
    inst = ObserverInstance(system=system, rho=rho, certificate=cert, u=u, x0=x0, xhat0=xhat0, h=h, t_end=T_END,
                            extended=design == "observer-extended", broken=broken,
                            theta=theta, rho_table=table, u_data=u_data)
    if broken == "L":
        c = draw(st.integers(2, 6))
        bad_l = exact.matrix(prob.L0) - exact.matrix(_rows(s0.C)).transpose() * exact.qq(Fraction(c))
        inst.gains = (exact.rows_of(bad_l), K)
    elif broken == "K":
        # K' with (H - K' C) G = (H - K C) G - c (C G)^T (C G) - ..., pushed to an indefinite matrix
        c = draw(st.integers(3, 8))
        cg = exact.matrix(_rows(s0.C)) * exact.matrix(_rows(s0.G))
        bad_k = exact.matrix(K) + (cg.transpose()) * exact.qq(Fraction(c))
        inst.gains = (prob.L0, exact.rows_of(bad_k))   # (H - K' C) G = (H - K C) G - c (C G)^T C G
    elif broken == "y(t-)":
        inst.y_at_jumps = "pre"
    elif broken == "D ignored":
        inst.observer_uses_D = False
    return inst


_JUMP_CANDIDATES = tuple(T_END * Fraction(j, 64) for j in range(1, 57))      # the forced jump's times t_j


def _forced_jump(system, rho, u, x0, h, draw, observer=None, xhat0=None, taken=(), theta=1):
    """The piece (t_j, value, slope) that gives ``u`` one more breakpoint t_j in (0, T) where it drops far enough
    that z(t_j+) < 0 at x(t_j-): the plant is simulated to t_j to measure z(t_j-), and E > 0 (entries 1 to 3)
    gives the drop.  Lemma 6 and
    Theorem 5 are about jumps; without a real jump at t > 0 an instance checks nothing of them.

    A jump changes e only where z(t_j-) != z_hat(t_j-): where both sit on the constraint (z = z_hat = 0, sliding)
    the drop moves x and x_hat by the same vector.  So with an ``observer`` (L, K) the run without the extra drop
    is simulated first and t_j is drawn among the candidate times (from T/32 on: sliding of both, which pins e to
    null(H - K C), often starts early) where |z - z_hat| is not roundoff, or is the time where it is largest."""
    existing = set(u.starts) | set(taken)      # the data's starts too (a continuation the engine merged away)
    free = [t for t in _JUMP_CANDIDATES if t not in existing]
    if observer is not None:
        run = _simulated(system, u, T_END, h, theta=theta, x0=x0, rho=rho, observer=observer, xhat0=xhat0)
        H, C, E, F = system.num("H"), system.num("C"), system.num("E"), system.num("F").reshape(-1)
        Kf = np.array([[float(v) for v in row] for row in observer[1]])
        z = run.x @ H.T + run.u @ E.T + F
        zh = run.xhat @ (H - Kf @ C).T + run.x @ (Kf @ C).T + run.u @ E.T + F
        gap = np.max(np.abs(z - zh), axis=1) / (1 + np.max(np.abs(z), axis=1))
        tf = run.tf
        at = gap[np.minimum(np.searchsorted(tf, [float(t) for t in free]), len(tf) - 1)]
        separated = [t for t, g in zip(free, at) if g > 1e-6]
        # none apart (both slide on the constraint, e in null(H - K C)): the time where they are farthest apart
        free = separated or [free[int(np.argmax(at))]]
    tj = draw(cached_sampled_from(tuple(free)))
    E, H, F = system.num("E").reshape(-1), system.num("H"), system.num("F").reshape(-1)
    if observer is not None:
        # z(t_j-) from the run already made: the largest z on the rows within a step of t_j (t_j is off the grid;
        # x moves by O(h |x'|) in between, and the drop below has a margin of 1 in z on top)
        near = np.flatnonzero(np.abs(run.tf - float(tj)) <= float(h))
        z = np.max(run.x[near] @ H.T + run.u[near] * E + F, axis=0)
    else:
        traj = _simulated(system, u, tj, h, theta=theta, x0=x0, rho=rho)
        z = H @ traj.x[-1] + E * float(u.left(tj)[0]) + F
    drop = int(np.ceil(float(np.max((z + 1.0) / E)))) + draw(cached_integers(0, 3))
    before = u.right(tj)
    return (tj, tuple(v - drop for v in before), (Fraction(0),))


def _pivoting_step(system, L, K, h, theta):
    """(h, theta) for which the pivoting LCP path applies to plant and observer: sym(H W G) > 0 with
    W = (I - h theta A)^-1 (docs/simulation.md; without it the integrator refuses the step, a limitation of the
    scheme and not of the theorem).  The drawn pair if it does, else the smallest step with theta = 1; an
    instance where neither does is rejected (rare: large |A| at n >= 11)."""
    from hypothesis import assume

    A, G, H, C = system.num("A"), system.num("G"), system.num("H"), system.num("C")
    Lf = np.array([[float(Fraction(v)) for v in row] for row in L], dtype=float).reshape(system.n, -1)
    Kf = np.array([[float(Fraction(v)) for v in row] for row in K], dtype=float).reshape(system.l, -1)

    def ok(hh, th):
        for a, hk in ((A, H), (A - Lf @ C, H - Kf @ C)):
            W = np.linalg.inv(np.eye(system.n) - float(hh) * float(th) * a)
            S = hk @ W @ G
            if np.min(np.linalg.eigvalsh(S + S.T)) <= 1e-9 * (1 + np.max(np.abs(S))):
                return False
        return True

    for hh, th in ((h, theta), (Fraction(1, 500), Fraction(1))):
        if ok(hh, th):
            return hh, th
    assume(False)
    return h, theta


def _separated_observer_state(system, K, xhat0, draw):
    """x_hat(0) moved by d with (H - K C) d = s 1, s > 0: still admissible for the LCS (z_hat only grows), and
    (H - K C) e(0) != 0.  Without it a third of the jump instances started with e(0) = 0 or H e(0) = 0, where a
    forced jump moves x and x_hat by the same vector and leaves e as it was: a jump that checks nothing of (47)."""
    H, C = system.num("H"), system.num("C")
    Kf = np.array([[float(v) for v in row] for row in K])
    shift = draw(cached_sampled_from((0.5, 1.0, 2.0)))
    d, *_ = np.linalg.lstsq(H - Kf @ C, shift * np.ones(H.shape[0]), rcond=None)
    return (np.array(xhat0) + d).tolist()


def _inside_polyhedron(system, table, direction):
    """x with z = H x = c d inside S = {z : M_S z + F_S >= 0}: c = min(F_S) / (2 (1 + |M_S| |d|)) keeps
    M_S z + F_S >= F_S / 2 > 0."""
    H = system.num("H")
    M = np.array(table["M"], dtype=float)
    Fs = np.array(table["F"], dtype=float)
    d = np.array(direction, dtype=float)
    c = float(np.min(Fs)) / (2.0 * (1.0 + float(np.max(np.abs(M) @ np.abs(d)))))
    x, *_ = np.linalg.lstsq(H, c * d, rcond=None)
    return x.tolist()


def _null_part(system, draw, n):
    """A random vector in null(H) (keeps H x0 and so admissibility)."""
    H = system.num("H")
    _, sv, vt = np.linalg.svd(H)
    rank = int(np.sum(sv > 1e-12))
    basis = vt[rank:]
    if basis.shape[0] == 0:
        return np.zeros(n)
    coef = np.array([draw(cached_integers(-3, 3)) for _ in range(basis.shape[0])], dtype=float)
    return coef @ basis


def _admissible_observer_state(system, rho, u, x0, K, r, draw):
    """x_hat(0) with (H - K C) x_hat + K y(0) + E u(0) + F in dom rho (Lemma 3 / Lemma 4)."""
    H, C, E, F = system.num("H"), system.num("C"), system.num("E"), system.num("F").reshape(-1)
    Kf = np.array([[float(v) for v in row] for row in K])
    u0 = np.array([float(v) for v in u.right(0)])
    rhs = domain_points(rho, r) - Kf @ (C @ np.array(x0)) - E @ u0 - F
    xh, *_ = np.linalg.lstsq(H - Kf @ C, rhs, rcond=None)
    return xh.tolist()
