"""Theorem 6 applied to the certainty-equivalence loop (55), with the E M terms of (58) kept: the direct route
that the paper names (Section 5.2) and does not carry out.

Statement.  Consider the plant (13) (or the LCS (21)) with D = 0, the extended observer (18)/(19) with gains
L, K and u = M x_hat.  In xi = (x, e), e = x - x_hat, the loop is

    xi' = A_cl xi - G_cl (w, w_hat),   (w, w_hat) in phi(H_cl xi + F_cl),   phi = rho x rho,            (55)
    A_cl = [[A+BM, -BM], [0, A-LC]],  G_cl = [[G, 0], [G, -G]],  H_cl = [[H+EM, -EM], [H+EM, -(H-KC+EM)]],

F_cl = (F, F) (for an LCS, +G_cl and phi = N(R_+^2l; .) with w = -w_lcs).  If (A_cl, G_cl, H_cl) is strictly
passive with Pcl (Pcl > 0, Qcl := -(A_cl^T Pcl + Pcl A_cl) > 0, G_cl^T Pcl = H_cl), G has full column rank,
rho is maximal monotone and 0 in rho(F) (for an LCS: F >= 0), then the loop has a unique locally AC solution
from every xi(0) with H_cl xi(0) + F_cl in dom phi, and ||xi(t)||_Pcl <= exp(-nu t) ||xi(0)||_Pcl for every
nu with Qcl - 2 nu Pcl >= 0.  For E != 0 this covers the state-dependent sweeping process (58), for which
the paper knows no existence result.

Proof.  (Well-posedness.)  G_cl = [[G, 0], [G, -G]] has full column rank 2l when G has rank l.  With
R = Pcl^{1/2} and zeta = R xi, R G_cl = R^{-1} Pcl G_cl = R^{-1} H_cl^T, so
    zeta' in R A_cl R^{-1} zeta - R^{-1} H_cl^T phi(H_cl R^{-1} zeta + F_cl).
H_cl R^{-1} = (R G_cl)^T has full row rank, and phi' := phi(. + F_cl) is maximal monotone (a translate of
one), so zeta -> R^{-1} H_cl^T phi'(H_cl R^{-1} zeta) is maximal monotone (Lemma 1).  The linear part is
monotone: -(R A_cl R^{-1} + R^{-1} A_cl^T R) = R^{-1} Qcl R^{-1} > 0.  A sum of maximal monotone maps, one
of them linear and everywhere defined, is maximal monotone, and Theorem 1 (no input: f = 0) gives a unique
locally AC zeta, hence xi.  The state-dependence of the constraint set through u = M x_hat, which makes (58)
a sweeping process outside Section 2.3, is absorbed: in xi the set-valued part depends on xi alone.
(Decay.)  V = xi^T Pcl xi: along a solution, a.e.,
    dV/dt = 2 xi^T Pcl A_cl xi - 2 xi^T Pcl G_cl wbar = -xi^T Qcl xi - 2 (H_cl xi)^T wbar,
and (H_cl xi)^T wbar = (zbar - F_cl)^T (wbar - 0) >= 0 by monotonicity of phi with 0 in phi(F_cl)
(0 in rho(F); for an LCS 0 <= 0 _|_ F >= 0 needs F >= 0).  So dV/dt <= -xi^T Qcl xi <= -2 nu V.
(What is needed of F.)  Without 0 in rho(F) the origin is not an equilibrium and no decay to 0 can hold:
the kernel's claim "F >= 0" for the LCS form, and the stated assumption "0 in rho(F)" for the lure form.

Discrete analogue (implicit scheme on xi, theta = 1, the scheme of workbench.simulation.simulate_loop):
xi_{k+1} = xi_k + h A_cl xi_{k+1} - G_cl pbar, pbar in h phi(zbar_{k+1}); the same three lines give
(1 + h nu) ||xi_{k+1}||_Pcl^2 <= ||xi_{k+1}||_Pcl ||xi_k||_Pcl, i.e. ||xi_{k+1}||_Pcl <= ||xi_k||_Pcl / (1 + h nu);
at the initial jump (an inadmissible xi(0) projected in the metric Pcl) ||xi(0+)||_Pcl <= ||xi(0-)||_Pcl, as in
(47).  Tolerances: theorems.bounds.

Instances (feasible by construction, E M != 0).  In (x, x_hat) coordinates, with G = [I_l; 0], a storage
S = [[S11, S12], [S12^T, S22]] gives G_xx^T S = H_xx = [[H, E M], [K C, H - K C + E M]] when H = G^T S11,
E M = G^T S12, K C = G^T S12^T and G^T S22 = G^T (S11 + S12 - S12^T); S12's leading l x l block symmetric
makes S22 symmetric.  S11 = a I, S12 with entries in {-1, 0, 1}, S22's free block b I, and a, b one more than
the off-diagonal row sums: S is strictly diagonally dominant, so S > 0 with lambda_min(S) >= 1.  Then
A_xx = [[A, BM], [LC, A - LC + BM]] = -c I + R with R built from random R1, B, L, and c^2 > ||R||_F^2 ||S||_F^2
gives Q_xx = 2 c S - (R^T S + S R) > 0.  xi = T_e (x, x_hat) with T_e = [[I, 0], [I, -I]] (= T_e^{-1}) gives
Pcl = T_e^T S T_e; a random unimodular change of state coordinates makes G general.  E = D_E, K = D_K are
diagonal (entries 1, 2), M = D_E^{-1} G^T S12, C = D_K^{-1} (G^T S12^T).
Hypotheses (exact, by the kernel): the direct certificate (M, L, K, Pcl) verifies; rho maximal monotone with
0 in rho(F) (F = 0 here; declared and checked on the graph).
Conclusion checked: the discrete bound on every step and at the initial jump, to theorems.bounds' tolerance.
Negative control: the loop simulated with A + 2 c I in place of A (the certificate's Qcl is then negative definite:
Q' = -(2 c S + R^T S + S R) < 0 by the same bound that makes Q_xx > 0):
the kernel refutes it and the trajectory leaves the bound.

No direct loop without state feedback (beyond the paper; the kernel's ``closed-loop/infeasible`` proposition).
Claim: if (A_cl, G_cl, H_cl) is strictly passive with Pcl for some M, L, K, then Px = P11 / 2, P11 the (x, x) block
of Pcl, makes (A + BM, G, H + EM) strictly passive, with the same M.  Proof, with S = [I; 0] (2n x n):
1. A_cl S = [[A + BM], [0]] = S (A + BM): the subspace e = 0 is invariant under A_cl (A_cl is block upper
   triangular).
2. S^T Qcl S = -(S^T A_cl^T Pcl S + S^T Pcl A_cl S) = -((A + BM)^T P11 + P11 (A + BM)), and S^T Qcl S > 0 because
   Qcl > 0 and S has full column rank; likewise P11 = S^T Pcl S > 0.
3. G_cl^T = [[G^T, G^T], [0, -G^T]], so the second block row of G_cl^T Pcl = H_cl reads -G^T P21 = H + EM (its
   first block), and the first block row reads G^T P11 + G^T P21 = H + EM (its first block).  Subtracting:
   G^T P11 = 2 (H + EM).
4. Px = P11 / 2 > 0 then satisfies G^T Px = H + EM and (A + BM)^T Px + Px (A + BM) < 0: (A + BM, G, H + EM) is
   strictly passive (5), i.e. M is a state feedback of Theorem 6.
So a Farkas certificate that no (Px, M) exists (the state-feedback design's ``dual``) proves that no M, L, K and
no storage certify the loop by the direct route; the separation route (Theorems 7-9) needs such a (Px, M) with
E = 0 by definition.  ``certify --design closed-loop`` therefore solves the state-feedback problem first and,
when its infeasibility certificate verifies, answers with it (exit 1, status ``infeasible``) instead of searching
the direct route (the diode circuit: about 100 s of failed search before, one small SDP now).  The issue that
asked for this took Pcl's (1, 1) block itself as the certificate; step 3 shows the factor 2 it needs (FINDINGS.md).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from math import isqrt

import numpy as np
from hypothesis import strategies as st

from certificates import Claim, exact
from workbench.errors import StepError
from workbench.model.mappings import SeparableMap, complementarity
from workbench.model.systems import System, system_from_arrays
from workbench.simulation import simulate_loop
from workbench.strategies import integer_rows, monotone_maps
from workbench.synthesis.certificate import Certificate, margins_of

from .bounds import discrete_bound, row_allowances
from .campaigns import Outcome, campaign_for

NAME = "direct_loop"
NEGATIVE = "the loop simulated with A + 2 c I, for which the certificate's Qcl is negative definite"
T_END = Fraction(2)

__all__ = ["NAME", "NEGATIVE", "DirectLoopInstance", "instances", "hypotheses", "conclusion", "check", "campaign"]


@dataclass
class DirectLoopInstance:
    """A loop with a direct certificate by construction (module docstring); ``simulated`` is the plant the
    simulation runs (a negative control's differs from the certificate's)."""

    certificate: Certificate
    simulated: System
    rho: SeparableMap
    x0: list
    xhat0: list
    h: Fraction
    broken: str = ""
    c_shift: int = 0
    extra: dict = field(default_factory=dict)


def _frob2(m) -> Fraction:
    return sum((x * x for row in exact.rows_of(m) for x in row), Fraction(0))


def _unimodular(draw, n: int):
    """A random unit lower triangular integer matrix T and its (integer) inverse."""
    t = exact.matrix([[1 if i == j else (draw(st.integers(-1, 1)) if i > j else 0) for j in range(n)] for i in range(n)])
    return t, t.inv()


@st.composite
def instances(draw, *, negative: bool = False, max_dim: int = 3):
    """Direct-route loops feasible by construction (module docstring)."""
    n = draw(st.integers(1, max_dim))
    l_dim = draw(st.integers(1, min(n, 2)))
    form = draw(st.sampled_from(["lcs", "lure"]))
    s12 = [[Fraction(draw(st.integers(-1, 1))) for _ in range(n)] for _ in range(n)]
    s12[0][0] = Fraction(draw(st.sampled_from([-1, 1])))                 # E M = G^T S12 != 0
    for i in range(l_dim):
        for j in range(i):
            s12[i][j] = s12[j][i]                                        # leading l x l block symmetric
    w = [[s12[i][j] - s12[j][i] for j in range(l_dim, n)] for i in range(l_dim)]   # (S12 - S12^T)[:l, l:]
    # S = [[a I, S12], [S12^T, S22]], S22 = [[a I_l, W], [W^T, b I]]: diagonal dominance with margin 1
    rows_s12 = [sum(abs(x) for x in r) for r in s12]
    cols_s12 = [sum(abs(s12[i][j]) for i in range(n)) for j in range(n)]
    wrow = [sum(abs(x) for x in r) for r in w]
    wcol = [sum(abs(w[i][j]) for i in range(l_dim)) for j in range(n - l_dim)]
    a = 1 + max(rows_s12 + [cols_s12[j] + wrow[j] for j in range(l_dim)])
    b = 1 + max([cols_s12[l_dim + j] + wcol[j] for j in range(n - l_dim)] or [0])
    s22 = [[Fraction(a) if i == j else Fraction(0) for j in range(n)] for i in range(n)]
    for i in range(l_dim):
        for j in range(l_dim, n):
            s22[i][j] = s22[j][i] = w[i][j - l_dim]
    for i in range(l_dim, n):
        s22[i][i] = Fraction(b)
    S12, S22 = exact.matrix(s12), exact.matrix(s22)
    S11 = exact.identity(n) * exact.qq(a)
    S = exact.blocks([[S11, S12], [S12.transpose(), S22]])
    g = exact.matrix([[1 if i == j else 0 for j in range(l_dim)] for i in range(n)])
    d_e = exact.matrix([[draw(st.sampled_from([1, 2])) if i == j else 0 for j in range(l_dim)] for i in range(l_dim)])
    d_k = exact.matrix([[draw(st.sampled_from([1, 2])) if i == j else 0 for j in range(l_dim)] for i in range(l_dim)])
    h = g.transpose() * S11
    e = d_e
    m = d_e.inv() * (g.transpose() * S12)
    k = d_k
    c = d_k.inv() * (g.transpose() * S12.transpose())
    b_in = exact.matrix(integer_rows(draw, n, l_dim, -2, 2))
    l_gain = exact.matrix(integer_rows(draw, n, l_dim, -2, 2))
    r1 = exact.matrix(integer_rows(draw, n, n, -2, 2))
    bm, lc = b_in * m, l_gain * c
    R = exact.blocks([[r1, bm], [lc, r1 - lc + bm]])
    c_shift = isqrt(int(_frob2(R) * _frob2(S)) + 1) + 1                  # c^2 > ||R||_F^2 ||S||_F^2
    a_mat = r1 - exact.identity(n) * exact.qq(c_shift)
    te = exact.blocks([[exact.identity(n), exact.zeros(n, n)], [exact.identity(n), -exact.identity(n)]])
    pcl = te.transpose() * S * te
    # a random unimodular change of state coordinates x -> T x (plant and observer alike)
    t, ti = _unimodular(draw, n)
    tt = exact.blocks([[ti, exact.zeros(n, n)], [exact.zeros(n, n), ti]])
    a_mat, b_in, c, g, h, m, l_gain = t * a_mat * ti, t * b_in, c * ti, t * g, h * ti, m * ti, t * l_gain
    pcl = tt.transpose() * pcl * tt
    rows = exact.rows_of
    system = system_from_arrays(rows(a_mat), rows(g), rows(h), rows(c), B=rows(b_in), E=rows(e), F=[0] * l_dim,
                                form=form, name=f"direct-loop instance n={n} l={l_dim}")
    from certificates.checks import lyapunov_q
    from certificates.control import closed_loop_matrices
    from workbench.model.loops import system_matrices
    a_cl, _, _ = closed_loop_matrices(system_matrices(system), l_gain, k, m)
    qcl = lyapunov_q(a_cl, pcl)
    cert = Certificate(design="closed-loop", status="verified", system=system, route="direct",
                       witness={"M": m, "L": l_gain, "K": k, "Pcl": pcl, "Qcl": qcl}, margins=margins_of(pcl, qcl))
    claimed = dict(cert.margins)
    cert.judged(failed_status="refuted")
    cert.margins = claimed
    rho = (SeparableMap(tuple(complementarity() for _ in range(l_dim))) if form == "lcs"
           else draw(monotone_maps(l_dim, contains_zero=True)))
    x0 = [Fraction(draw(st.integers(-4, 4))) for _ in range(n)]
    xhat0 = [Fraction(draw(st.integers(-4, 4))) for _ in range(n)]
    simulated = system
    if negative:
        simulated = system_from_arrays(rows(a_mat + exact.identity(n) * exact.qq(2 * c_shift)), rows(g), rows(h),
                                       rows(c), B=rows(b_in), E=rows(e), F=[0] * l_dim, form=form, name="broken")
    hstep = draw(st.sampled_from([Fraction(1, 100), Fraction(1, 200)]))
    if c_shift * hstep > Fraction(1, 2):                                  # keep h c small: the scheme's accuracy
        hstep = Fraction(1, 2 * c_shift)
    return DirectLoopInstance(cert, simulated, rho, x0, xhat0, hstep, "A + 2 c I" if negative else "", c_shift)


def hypotheses(inst: DirectLoopInstance) -> list[Claim]:
    """The kernel's claims on the direct certificate of the loop simulated, and the map's properties."""
    c = inst.certificate
    if inst.simulated is not c.system:
        c = Certificate(design="closed-loop", status="verified", system=inst.simulated, route="direct",
                        witness=dict(c.witness), margins={}).judged(failed_status="refuted")
    claims = list(c.verdict.claims)
    claims.append(Claim("0 in rho(F) (F = 0: 0 in rho(0))", inst.rho.zero_in_image_of_zero()))
    claims.append(Claim("rho maximal monotone (declared)", inst.rho.monotone))
    return claims


def conclusion(trajectory, instance) -> Outcome:
    """||xi_{k+1}||_Pcl <= ||xi_k||_Pcl / (1 + h nu) on every step, and at the initial jump (module docstring)."""
    c = instance.certificate
    pcl = c.float("Pcl")
    nu = float(c.margins["decay_rate_lower"])
    lam = float(c.margins["lambda_max_P_upper"])
    xi = np.hstack([trajectory.x, trajectory.x - trajectory.xhat])
    norms = np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", xi, pcl, xi), 0.0))
    s = instance.simulated
    hcl = np.block([[s.num("H") + s.num("E") @ c.float("M"), -(s.num("E") @ c.float("M"))],
                    [s.num("H") + s.num("E") @ c.float("M"),
                     -(s.num("H") - c.float("K") @ s.num("C") + s.num("E") @ c.float("M"))]])
    scale = np.max(np.abs(xi), axis=1) + 1
    zq = 1 + np.max(np.abs(xi @ hcl.T), axis=1)
    dp = np.max(np.abs(np.hstack([trajectory.p, trajectory.phat])), axis=1)
    tols = row_allowances(xi.shape[1], lam, scale, zq, dp)
    bound = discrete_bound(trajectory.tf, norms, trajectory.post_jump, nu, tols)
    jumps = int(np.sum(trajectory.post_jump))
    detail = (f"{len(bound.violations)} rows violate the loop's discrete bound (first at t = {bound.violations[0]})"
              if bound.violations else f"bound holds on every step and at {jumps} jump(s)")
    return Outcome(bound.holds, bound.worst, None, detail, hypotheses(instance), steps=int(np.sum(~trajectory.post_jump)))


def check(inst: DirectLoopInstance) -> Outcome:
    """Simulate the loop (plant and observer coupled through u = M x_hat), then :func:`conclusion`."""
    c = inst.certificate
    try:
        tr = simulate_loop(inst.simulated, c.witness["M"], c.witness["L"], c.witness["K"], T_END, inst.h,
                           x0=inst.x0, xhat0=inst.xhat0, rho=inst.rho)
    except StepError as exc:
        return Outcome(False, float("inf"), float("inf"), f"no unique solution of a step: {exc}", hypotheses(inst))
    from workbench.model.signals import constant
    from workbench.oracle import loop_data

    from .scheme import scheme_check

    out = conclusion(tr, inst)
    data = loop_data(inst.simulated, c.exact("M"), c.exact("L"), c.exact("K"), inst.rho)
    sc = scheme_check(tr, data, constant([0]), 1)                    # the integrator, row by row
    out.scheme = sc.worst
    if not sc.holds:
        out.holds, out.detail = False, f"{out.detail}; {sc.detail()}"
    return out


campaign = campaign_for(NAME, instances, check, replayable=False)
