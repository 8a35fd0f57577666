"""Observer instances for the campaigns, valid by construction (hypothesis strategies), with the exact
certificate of their constructed witness; negative controls break exactly one hypothesis and say which."""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np
from hypothesis import strategies as st

from certificates import Claim, exact
from certificates.checks import lyapunov_q
from workbench.model.mappings import SeparableMap, complementarity, is_monotone_graph, normal_cone_interval
from workbench.model.signals import PiecewiseAffine
from workbench.model.systems import System, system_from_arrays
from workbench.simulation import Trajectory, simulate
from workbench.strategies import (admissible_state, domain_points, monotone_maps, non_monotone_maps, observer_problems,
                                  pac_inputs, step_sizes)
from workbench.synthesis.certificate import Certificate, margins_of

__all__ = ["ObserverInstance", "observer_certificate", "hypotheses_of_observer", "observer_instances", "T_END"]

T_END = Fraction(2)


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
        return simulate(self.system, self.u, self.t_end, h, x0=self.x0, xhat0=self.xhat0, rho=self.rho,
                        observer=self.used_gains, observer_rho=self.observer_rho,
                        y_at_jumps=self.y_at_jumps, observer_uses_D=self.observer_uses_D)


def observer_certificate(system: System, P, L, K, design: str) -> Certificate:
    """The exact certificate (P, L, K, Q, margins) of a constructed witness, judged by the kernel.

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
    p = P if not isinstance(P, list) else exact.matrix(P)
    l_gain = L if not isinstance(L, list) else exact.matrix(L)
    k = K if not isinstance(K, list) else exact.matrix(K)
    q = lyapunov_q(system.A - l_gain * system.C, p)
    cert = Certificate(design=design, status="verified", system=system,
                       witness={"P": p, "L": l_gain, "K": k, "Q": q}, margins=margins_of(p, q))
    claimed = dict(cert.margins)
    cert.judged(failed_status="refuted")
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
    claims.append(Claim("rho maximal monotone (declared; sampled)",
                        inst.rho.monotone and all(is_monotone_graph(g) for g in inst.rho.graphs)))
    return claims


def _rows(m):
    return exact.rows_of(m)


@st.composite
def observer_instances(draw, *, form: str = "lure", extended: bool = False, jumps: bool = False,
                       maps: str = "monotone", max_dim: int = 4, with_D: bool = False, broken: str = "",
                       accumulating: bool = False, hard: bool = False):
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

    Returns
    -------
    hypothesis.strategies.SearchStrategy of ObserverInstance
    """
    need_k = broken in ("y(t-)", "K")
    prob = draw(observer_problems(min_dim=1, max_dim=max_dim, extended=extended or need_k,
                                  max_multipliers=max_dim if hard else 2, max_scale_exponent=1 if hard else 0,
                                  tiny_margin_exponent=6 if hard else 0,
                                  nonzero_k=need_k, nonzero_c=broken in ("L", "K", "y(t-)")))
    s0 = prob.system
    n, l_dim = s0.n, s0.l
    ints = lambda r, c, lo=-2, hi=2: [[draw(st.integers(lo, hi)) for _ in range(c)] for _ in range(r)]
    E = ints(l_dim, 1, 1, 3) if form == "lcs" else [[0] for _ in range(l_dim)]
    F = [draw(st.integers(0, 2)) for _ in range(l_dim)] if form == "lcs" else [0] * l_dim
    D = None
    if with_D:
        d = draw(st.integers(1, 3))
        skew = draw(st.integers(-2, 2))
        D = [[Fraction(d) if i == j else (Fraction(skew) if i < j else Fraction(-skew)) for j in range(l_dim)]
             for i in range(l_dim)]                           # D + D^T = 2 d I > 0
    K = prob.K0
    H_rows = _rows(s0.H)
    if extended or need_k:
        # the plant must be well posed too (Assumptions 1, 2): H G = G^T P0 G + K0 C G > 0 needs care.
        # K0 = kappa (C G)^T makes K0 C G = kappa (C G)^T (C G) >= 0; H = G^T P0 + K0 C keeps the witness.
        kappa = draw(st.integers(1 if need_k else 0, 2))
        cg = exact.matrix(_rows(s0.C)) * exact.matrix(_rows(s0.G))
        k_m = cg.transpose() * exact.qq(Fraction(kappa))
        K = _rows(k_m)
        H_rows = _rows(exact.matrix(_rows(s0.G)).transpose() * exact.matrix(prob.P0) + k_m * exact.matrix(_rows(s0.C)))
    system = system_from_arrays(_rows(s0.A), _rows(s0.G), H_rows, _rows(s0.C), B=_rows(s0.B), E=E, F=F, D=D,
                                form="lcs" if form == "lcs" else "lure", name=s0.name)
    if form == "lcs":
        rho = SeparableMap(tuple(complementarity() for _ in range(l_dim)))
    elif maps == "polyhedral":
        gs = []
        for _ in range(l_dim):
            lo = -draw(st.integers(1, 4))
            gs.append(normal_cone_interval(float(lo), float(lo + draw(st.integers(1, 6)))))
        rho = SeparableMap(tuple(gs))
    elif maps == "non-monotone":
        rho = draw(non_monotone_maps(l_dim))
    else:
        rho = draw(monotone_maps(l_dim))
    design = "observer-extended" if (extended or need_k) else "observer-basic"
    cert = observer_certificate(system, prob.P0, prob.L0, K, design)
    u = draw(pac_inputs(dim=1, t_end=T_END, jumps=jumps, accumulating=accumulating,
                        max_amplitude=5 if form == "lcs" else 2))
    fr = lambda: draw(st.integers(0, 8)) / 8
    x0 = admissible_state(system, rho, u, [fr() for _ in range(l_dim)])
    x0 = (np.array(x0) + _null_part(system, draw, n)).tolist()
    xhat0 = _admissible_observer_state(system, rho, u, x0, K, [fr() for _ in range(l_dim)], draw)
    if jumps and form == "lcs":
        xhat0 = _separated_observer_state(system, K, xhat0, draw)
    h = draw(step_sizes())
    if jumps and form == "lcs":
        u = _with_forced_jump(system, rho, u, x0, h, draw, observer=(prob.L0, K), xhat0=xhat0)
    inst = ObserverInstance(system=system, rho=rho, certificate=cert, u=u, x0=x0, xhat0=xhat0, h=h, t_end=T_END,
                            extended=design == "observer-extended", broken=broken)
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


def _with_forced_jump(system, rho, u, x0, h, draw, observer=None, xhat0=None):
    """``u`` with one more breakpoint t_j in (0, T) where it drops far enough that z(t_j+) < 0 at x(t_j-): the
    plant is simulated to t_j to measure z(t_j-), and E > 0 (entries 1 to 3) gives the drop.  Lemma 6 and
    Theorem 5 are about jumps; without a real jump at t > 0 an instance checks nothing of them.

    A jump changes e only where z(t_j-) != z_hat(t_j-): where both sit on the constraint (z = z_hat = 0, sliding)
    the drop moves x and x_hat by the same vector.  So with an ``observer`` (L, K) the run without the extra drop
    is simulated first and t_j is drawn among the candidate times where |z - z_hat| is not roundoff (all of them
    when there is none)."""
    from workbench.model.signals import Piece

    existing = set(u.starts)
    free = [T_END * Fraction(j, 64) for j in range(8, 57) if T_END * Fraction(j, 64) not in existing]
    if observer is not None:
        run = simulate(system, u, T_END, h, x0=x0, rho=rho, observer=observer, xhat0=xhat0)
        H, C, E, F = system.num("H"), system.num("C"), system.num("E"), system.num("F").reshape(-1)
        Kf = np.array([[float(v) for v in row] for row in observer[1]])
        z = run.x @ H.T + run.u @ E.T + F
        zh = run.xhat @ (H - Kf @ C).T + run.x @ (Kf @ C).T + run.u @ E.T + F
        apart = np.max(np.abs(z - zh), axis=1) > 1e-6 * (1 + np.max(np.abs(z), axis=1))
        tf = run.tf
        separated = [t for t in free if apart[min(int(np.searchsorted(tf, float(t))), len(tf) - 1)]]
        free = separated or free
    tj = draw(st.sampled_from(free))
    traj = simulate(system, u, tj, h, x0=x0, rho=rho)
    E, H, F = system.num("E").reshape(-1), system.num("H"), system.num("F").reshape(-1)
    um = np.array([float(v) for v in u.left(tj)])
    z = H @ traj.x[-1] + E * um[0] + F
    drop = int(np.ceil(float(np.max((z + 1.0) / E)))) + draw(st.integers(0, 3))
    before = u.right(tj)
    return PiecewiseAffine(list(u.pieces) + [Piece(tj, tuple(v - drop for v in before), (Fraction(0),))])


def _separated_observer_state(system, K, xhat0, draw):
    """x_hat(0) moved by d with (H - K C) d = s 1, s > 0: still admissible for the LCS (z_hat only grows), and
    (H - K C) e(0) != 0.  Without it a third of the jump instances started with e(0) = 0 or H e(0) = 0, where a
    forced jump moves x and x_hat by the same vector and leaves e as it was: a jump that checks nothing of (47)."""
    H, C = system.num("H"), system.num("C")
    Kf = np.array([[float(v) for v in row] for row in K])
    shift = draw(st.sampled_from([0.5, 1.0, 2.0]))
    d, *_ = np.linalg.lstsq(H - Kf @ C, shift * np.ones(H.shape[0]), rcond=None)
    return (np.array(xhat0) + d).tolist()


def _null_part(system, draw, n):
    """A random vector in null(H) (keeps H x0 and so admissibility)."""
    H = system.num("H")
    _, sv, vt = np.linalg.svd(H)
    rank = int(np.sum(sv > 1e-12))
    basis = vt[rank:]
    if basis.shape[0] == 0:
        return np.zeros(n)
    coef = np.array([draw(st.integers(-3, 3)) for _ in range(basis.shape[0])], dtype=float)
    return coef @ basis


def _admissible_observer_state(system, rho, u, x0, K, r, draw):
    """x_hat(0) with (H - K C) x_hat + K y(0) + E u(0) + F in dom rho (Lemma 3 / Lemma 4)."""
    H, C, E, F = system.num("H"), system.num("C"), system.num("E"), system.num("F").reshape(-1)
    Kf = np.array([[float(v) for v in row] for row in K])
    u0 = np.array([float(v) for v in u.right(0)])
    rhs = domain_points(rho, r) - Kf @ (C @ np.array(x0)) - E @ u0 - F
    xh, *_ = np.linalg.lstsq(H - Kf @ C, rhs, rcond=None)
    return xh.tolist()
