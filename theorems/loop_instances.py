"""Closed-loop instances (Section 5) built feasible by construction, and their decay check.

Construction (exact): Px > 0, G of full column rank, H = G^T Px; R >= 0 diagonal (p x p);
Pe = Px + C^T R C and K = -(C G)^T R, so that G^T Pe = H - K C (R = 0: the basic observer, Pe = Px);
A = Pe^{-1}(-Qe/2 + Se) + L C; B unit lower triangular (integral inverse);
M = B^{-1}(Px^{-1}(-Qx/2 + Sx) - A).  Then (A + B M, G, H) and (A - LC, G, H - KC) are strictly
passive with (Px, Qx) and (Pe, Qe), H G = G^T Px G > 0 and (H - KC) G = G^T Pe G > 0, so H_cl G_cl
is a P-matrix (Theorem 9).

Discrete analogue of Theorem 7 (implicit scheme, derived in theorems/theorem7.py):
  ||xi_{k+1}||_W <= ||xi_k||_W / (1 + h mu),   W = diag(Px, beta Pe),  mu = pi / (2 c_max).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
from hypothesis import strategies as st

from certificates import Claim, exact
from certificates.checks import lyapunov_q
from certificates.control import closed_loop_matrices
from workbench.errors import StepError
from workbench.model.loops import system_matrices
from workbench.model.mappings import SeparableMap, complementarity, normal_cone_interval
from workbench.model.numbers import float_view
from workbench.model.signals import constant
from workbench.model.systems import system_from_arrays
from workbench.simulation import simulate
from workbench.strategies import full_column_rank_rows, integer_rows, monotone_maps, positive_definite_matrix
from workbench.synthesis.certificate import Certificate, margins_of
from workbench.synthesis.loop import closed_loop_constants, pbar_of, separation_matrices

from .bounds import discrete_bound, row_allowances
from .campaigns import Outcome

T_END = Fraction(2)


@dataclass
class ClosedLoopInstance:
    """A closed loop feasible by construction (module docstring): the plant, the exact witness and constants, the map, the initial state, the step, and a negative control's broken gains."""
    system: object                # the plant (workbench System, exact)
    witness: dict                 # Px, M, Qx, Pe, L, K, Qe (exact)
    constants: dict
    rho: SeparableMap             # per component of w (the same map for w and w_hat)
    xi0: list
    h: Fraction
    form: str                     # "lure" (54) or "lcs" (59)
    feedback_only: bool = False   # Theorem 6: the state-feedback loop (52) alone
    broken: str = ""
    gains: dict = field(default_factory=dict)   # M, K actually used when a control breaks them
    rate: float = 0.0             # the certified P-norm rate nu of the unbroken witness (W-norm, or Px-norm)

    def used(self, key):
        """The witness matrix ``key`` actually run (a negative control's broken gain, else the witness's).

        Parameters
        ----------
        key : str
            M, K, ...

        Returns
        -------
        sympy.polys.matrices.DomainMatrix
        """
        return self.gains.get(key, self.witness[key])

    @property
    def sysd(self) -> dict:
        """The plant's exact matrices (A, B, C, G, H, E, F)."""
        return system_matrices(self.system)


def _skew(draw, n):
    up = integer_rows(draw, n, n)
    return exact.matrix([[Fraction(up[i][j] if i < j else (-up[j][i] if i > j else 0)) for j in range(n)]
                         for i in range(n)])


@st.composite
def closed_loop_instances(draw, *, form: str = "lure", basic: bool = False, maps: str = "monotone",
                          feedback_only: bool = False, broken: str = "", max_dim: int = 3):
    """Closed-loop instances feasible by construction (module docstring).

    Parameters
    ----------
    form : {"lure", "lcs"}
        (54) or (59).
    basic : bool
        K = 0 (Theorem 8).
    maps : {"monotone", "polyhedral"}
        The map (lure form).
    feedback_only : bool
        The state-feedback loop (52) alone (Theorem 6).
    broken : str
        "" or "M" (strict passivity of (A + BM, G, H) broken) or "not P" (H_cl G_cl not a P-matrix).
    max_dim : int
        Bound on n.

    Returns
    -------
    hypothesis.strategies.SearchStrategy of ClosedLoopInstance
    """
    n = draw(st.integers(1, max_dim))
    l_dim = draw(st.integers(1, min(n, 2)))
    p = draw(st.integers(1, min(n, 2)))
    half = exact.qq(Fraction(1, 2))
    px = positive_definite_matrix(draw, n)
    g = exact.matrix(full_column_rank_rows(draw, n, l_dim))
    h = g.transpose() * px
    c_rows = integer_rows(draw, p, n)
    c_rows[0][0] = draw(st.sampled_from([-2, -1, 1, 2]))
    c = exact.matrix(c_rows)
    r = exact.zeros(p, p) if basic else exact.matrix(
        [[Fraction(draw(st.integers(0, 2))) if i == j else 0 for j in range(p)] for i in range(p)])
    pe = px + c.transpose() * r * c
    k = -((c * g).transpose() * r)
    l_gain = exact.matrix(integer_rows(draw, n, p))
    a = pe.inv() * (_skew(draw, n) - positive_definite_matrix(draw, n) * half) + l_gain * c
    b = exact.matrix([[Fraction(1) if i == j else (Fraction(draw(st.integers(-2, 2))) if i > j else 0)
                       for j in range(n)] for i in range(n)])
    a_x = px.inv() * (_skew(draw, n) - positive_definite_matrix(draw, n) * half)
    m = b.inv() * (a_x - a)
    qx = lyapunov_q(a + b * m, px)
    qe = lyapunov_q(a - l_gain * c, pe)
    sysd = {"A": a, "B": b, "C": c, "G": g, "H": h}
    witness = {"Px": px, "M": m, "Qx": qx, "Pe": pe, "L": l_gain, "K": k, "Qe": qe}
    if exact.is_zero(k):
        witness["Pbar"] = pbar_of(pe)
    sys_obj = system_from_arrays(exact.rows_of(a), exact.rows_of(g), exact.rows_of(h), exact.rows_of(c),
                                 B=exact.rows_of(b), form=form, name=f"closed-loop instance n={n}")
    consts = closed_loop_constants(sys_obj, px, m, qx, pe, qe)
    if feedback_only:
        rate = float(margins_of(px, qx)["decay_rate_lower"])
    else:
        rate = float(margins_of(*separation_matrices(sys_obj, px, m, qx, qe, pe, consts["beta"]))["decay_rate_lower"])
    if form == "lcs":
        rho = SeparableMap(tuple(complementarity() for _ in range(l_dim)))
    elif maps == "polyhedral":
        rho = SeparableMap(tuple(normal_cone_interval(-float(draw(st.integers(1, 3))), float(draw(st.integers(1, 3))))
                                 for _ in range(l_dim)))
    else:
        rho = draw(monotone_maps(l_dim, contains_zero=True))
    # admissible initial state: H x0 and H x0 - (H - KC) e0 in dom rho (built, not filtered)
    x0 = np.array([draw(st.integers(-3, 3)) for _ in range(n)], dtype=float)
    xh0 = np.array([draw(st.integers(-3, 3)) for _ in range(n)], dtype=float)
    x0 = _into_domain(float_view(h), x0, rho)
    kf = float_view(k)
    xh0 = _into_domain(float_view(h) - kf @ float_view(c), xh0, rho, shift=kf @ float_view(c) @ x0)
    xi0 = list(x0) + ([] if feedback_only else list(x0 - xh0))
    inst = ClosedLoopInstance(sys_obj, witness, consts, rho, xi0,
                              draw(st.sampled_from([Fraction(1, 100), Fraction(1, 200)])), form, feedback_only, broken,
                              rate=rate)
    if broken == "M":
        cgain = draw(st.integers(2, 6))
        inst.gains["M"] = m + (b.inv() * exact.identity(n)) * exact.qq(Fraction(cgain))   # A + B M' = A + B M + c I
    elif broken == "not P":
        cgain = draw(st.integers(3, 8))
        cg = c * g
        inst.gains["K"] = k + cg.transpose() * exact.qq(Fraction(cgain))                  # (H - K' C) G indefinite
    return inst


def _into_domain(Hm, x, rho, shift=None):
    """Move x along H^T until H x + shift lies in dom rho (least-norm correction)."""
    shift = np.zeros(Hm.shape[0]) if shift is None else shift
    z = Hm @ x + shift
    target = z.copy()
    for i, g in enumerate(rho.graphs):
        lo, hi = g.domain()
        target[i] = min(max(z[i], lo), hi)
    dz = target - z
    if np.any(dz):
        x = x + np.linalg.lstsq(Hm, dz, rcond=None)[0]
    return x


def loop_as_system(inst: ClosedLoopInstance):
    """(52) or (54)/(59) as a plain system for the integrator (state (x, e)), and its map.

    Parameters
    ----------
    inst : ClosedLoopInstance
        The instance.

    Returns
    -------
    tuple
        (System, SeparableMap).
    """
    sysd = dict(inst.sysd)
    m, k = inst.used("M"), inst.used("K")
    if inst.feedback_only:
        a_c = sysd["A"] + sysd["B"] * m
        g, h = sysd["G"], sysd["H"]
        rho = inst.rho
    else:
        a_c, g, h = closed_loop_matrices(sysd, inst.witness["L"], k, m)
        rho = SeparableMap(inst.rho.graphs + inst.rho.graphs)
    rows = exact.rows_of
    n2 = a_c.shape[0]
    s = system_from_arrays(rows(a_c), rows(g), rows(h), [[0] * n2], form=inst.form)
    return s, rho


def certificate_of(inst: ClosedLoopInstance) -> Certificate:
    """The certificate of the gains run, judged by the kernel: state feedback (Theorem 6) or the closed
    loop's separation route (Theorems 7-9).

    Parameters
    ----------
    inst : ClosedLoopInstance
        The instance.

    Returns
    -------
    workbench.synthesis.Certificate
    """
    w = {**inst.witness, "M": inst.used("M"), "K": inst.used("K")}
    s = inst.system
    if inst.feedback_only:
        qx = lyapunov_q(s.A + s.B * w["M"], w["Px"])
        cert = Certificate(design="state-feedback", status="verified", system=s,
                           witness={"Px": w["Px"], "M": w["M"], "Qx": qx})
    else:
        w["Qx"] = lyapunov_q(s.A + s.B * w["M"], w["Px"])
        w["Qe"] = lyapunov_q(s.A - w["L"] * s.C, w["Pe"])
        if not exact.is_zero(w["K"]):
            w.pop("Pbar", None)
        cert = Certificate(design="closed-loop", status="verified", system=s, witness=w,
                           constants={"beta": inst.constants["beta"]}, route="separation")
    return cert.judged(failed_status="refuted")


# Theorem 7 assumes the loop's solutions exist; the claims that prove existence (Theorems 8, 9) are not among
# its hypotheses.
WELL_POSEDNESS = ("K == 0 (Theorem 8: the basic observer)", "Pbar given (Theorem 8's well-posedness evidence (57))",
                  "Pbar == Pbar^T", "Pbar positive definite", "Pbar G_cl == H_cl^T (57)",
                  "H_cl G_cl is a P-matrix (Theorem 9)")


def hypotheses(inst: ClosedLoopInstance, *, existence_assumed: bool = False) -> list[Claim]:
    """The kernel's claims on the certificate of the gains run, plus the map's properties.

    Parameters
    ----------
    inst : ClosedLoopInstance
        The instance.
    existence_assumed : bool
        Drop the well-posedness claims of Theorems 8, 9 (Theorem 7 assumes existence).

    Returns
    -------
    list of certificates.Claim
    """
    claims = [c for c in certificate_of(inst).verdict.claims
              if not (existence_assumed and c.name in WELL_POSEDNESS)]
    claims.append(Claim("0 in rho(0)", inst.rho.zero_in_image_of_zero()))
    claims.append(Claim("rho maximal monotone (declared)", inst.rho.monotone))
    return claims


def simulate_loop(inst: ClosedLoopInstance):
    """The loop's trajectory from the instance's initial state.

    Parameters
    ----------
    inst : ClosedLoopInstance
        The instance.

    Returns
    -------
    workbench.simulation.Trajectory

    Raises
    ------
    StepError
        When a step has no unique solution.
    """
    s, rho = loop_as_system(inst)
    return simulate(s, constant([0]), T_END, inst.h, x0=inst.xi0, rho=rho)


def decay_check(inst: ClosedLoopInstance, *, existence_assumed: bool = False) -> Outcome:
    """Simulate the loop, then :func:`decay_conclusion`.

    Parameters
    ----------
    inst : ClosedLoopInstance
        The instance.
    existence_assumed : bool
        As in :func:`hypotheses`.

    Returns
    -------
    theorems.campaigns.Outcome
    """
    from workbench.model.signals import constant
    from workbench.oracle import lure_data

    from .scheme import scheme_check

    hyps = hypotheses(inst, existence_assumed=existence_assumed)
    try:
        traj = simulate_loop(inst)
    except StepError as exc:
        return Outcome(False, float("inf"), float("inf"), f"no unique solution of a step: {exc}", hyps)
    out = decay_conclusion(traj, inst, hyps)
    s, rho = loop_as_system(inst)
    sc = scheme_check(traj, lure_data(s, rho), constant([0]), 1)     # the integrator, row by row
    out.scheme = sc.worst
    if not sc.holds:
        out.holds, out.detail = False, f"{out.detail}; {sc.detail()}"
    return out


def decay_conclusion(traj, inst: ClosedLoopInstance, hyps=()) -> Outcome:
    """||xi_{k+1}||_W <= ||xi_k||_W / (1 + h nu) on every step along ``traj`` (derived in theorems/theorem7.py).

    Parameters
    ----------
    traj : workbench.simulation.Trajectory
        The loop's rows.
    inst : ClosedLoopInstance
        The instance.
    hyps : list of certificates.Claim
        The hypotheses to report.

    Returns
    -------
    theorems.campaigns.Outcome
    """
    s, _ = loop_as_system(inst)
    c = inst.constants
    px = float_view(inst.witness["Px"])
    mu = inst.rate
    if inst.feedback_only:
        W = px
        lam = float(c["px_hi"])
    else:
        pe = float_view(inst.witness["Pe"])
        n = px.shape[0]
        W = np.block([[px, np.zeros((n, n))], [np.zeros((n, n)), float(c["beta"]) * pe]])
        lam = float(max(c["px_hi"], c["beta"] * c["pe_hi"]))
    X = traj.x
    nW = np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", X, W, X), 0.0))
    H = s.num("H")
    scale = np.max(np.abs(X), axis=1) + 1
    zq = 1 + np.max(np.abs(X @ H.T), axis=1)
    dp = np.max(np.abs(traj.p), axis=1)
    start = 1 if len(traj.post_jump) > 1 and traj.post_jump[1] else 0
    tols = row_allowances(X.shape[1], lam, scale, zq, dp, start=start)
    bound = discrete_bound(traj.tf, nW, traj.post_jump, mu, tols, start=start)
    worst, bad = bound.worst, bound.violations
    detail = f"{len(bad)} rows violate the closed-loop decay (first at t = {bad[0]})" if bad else "decay holds"
    return Outcome(not bad, worst, None, detail, hyps, steps=int(np.sum(~traj.post_jump)))
