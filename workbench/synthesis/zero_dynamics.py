"""A candidate of LMI (30) without an SDP when the zero dynamics of (A, G, C) are asymptotically stable, and from a
small sparse SDP in their modal coordinates when they are not (l = p).

Untrusted like the rest of the engine: it proposes a float (P, L, K) that :mod:`workbench.synthesis.observer`
rounds and the kernel judges.  The construction costs a few n x n factorizations and one Lyapunov equation, the
modal SDP one SCS solve whose iterations cost two (n - p) x (n - p) eigenvalue problems, where the SDP of
:mod:`workbench.synthesis.lmi` in (P, L) costs seconds to minutes from n = 60 on (docs/benchmarks.md), so
``certify`` tries them first for large observers and beyond that SDP's size limit.

The construction (l <= p < n; C of full row rank; range G + ker C direct).  Take the coordinates x = S x' of
:func:`workbench.synthesis.lmi.kernel_coordinates`, S = [Q_G, W, N] with G = Q_G R, N an orthonormal basis of
ker C and W one of the rest, and write P' = S^T P S, A' = S^-1 A S, with the index blocks g (the first l), w (the
next p - l) and k (the last n - p, ker C).  By the gain elimination of :mod:`workbench.synthesis.lmi` (module
docstring), L with Q = -(A - L C)^T P - P (A - L C) > 0 exists iff

    (a)  P > 0,   (b)  M := -(A'^T P' + P' A')[k, k] > 0,

and L is then explicit (:func:`workbench.synthesis.lmi.output_injection`).  The equality of (30) fixes rows of P':
basic (K = 0), G^T P = H gives P'[g, :] = R^-T H S; extended (K free), G^T P N = H N gives P'[g, k] = R^-T H N and
leaves P'[g, g] and P'[g, w] free (K C = H - G^T P is then solvable, K = (H - G^T P) C^+).

Let F = P'[g, g w k] (fixed, or for the extended observer chosen: P'[g, g] = c I with c = ||P'[g, k]||, P'[g, w] = 0)
and require P'[g, g] > 0 (basic: this is R^-T (H G) R^-1 > 0, i.e. H G symmetric positive definite; else the
construction does not apply).  Put X_min = F[:, l:]^T P'[g, g]^-1 F[:, l:] and fill the free block of P' as

    P'[w k, w k] = X_min + diag(beta I, Y),   beta > 0, Y symmetric (n - p) x (n - p).

By the Schur complement with respect to P'[g, g] > 0, P' > 0 (so (a)) iff diag(beta I, Y) > 0, i.e. iff Y > 0.
For (b): (A'^T P')[k, k] = sum_j A'[j, k]^T P'[j, k]; the w-rows of diag(beta I, 0) contribute A'[w, k]^T * 0 = 0
on the k columns (diag(beta I, Y)[w, k] = 0), so beta does not enter M and

    M = M0 - (A_kk^T Y + Y A_kk),   A_kk = A'[k, k],   M0 = M at Y = 0, beta = 0.

If A_kk is Hurwitz, choose M = kappa I: Y = Y0 + kappa Y1 with A_kk^T Y0 + Y0 A_kk = M0 and
A_kk^T Y1 + Y1 A_kk = -I, where Y1 = int_0^oo exp(A_kk^T t) exp(A_kk t) dt > 0.  Then Y > 0 iff kappa > kappa*,
kappa* = lambda_max(-Y1^-1/2 Y0 Y1^-1/2), and (a), (b) hold for every kappa > max(kappa*, 0).  So:

    if A_kk is Hurwitz and (basic) H G = (H G)^T > 0, then (30) is feasible, with the P, L built above.

For l = p, A_kk is the matrix of the zero dynamics of (A, G, C) (x in ker C, driven along range G so that C x stays
0), so the condition reads "(A, G, C) is minimum phase".  For l < p it is A compressed to ker C along range G + range
W, and W (orthonormal in the coordinates used) depends on those coordinates: the construction tries the balanced
data and the plant's own (:data:`BALANCINGS`).  On users' data with C = [H; C2] and p = l + 2 the balanced A_kk had
an eigenvalue at 1e-7 (so the construction stopped there) while the plant's coordinates gave a Hurwitz A_kk and a
verified certificate, for 3 of 12 systems.  It is also necessary when the map's input is measured and
l = p, i.e. H = Theta C with Theta invertible (the classical setting of making a system strictly positive real by
output injection).  Proof: H N = 0, so the equality gives P'[g, k] = R^-T H N = 0 for both observers (and, basic,
P'[g, :] = [P'[g, g], 0]); with l = p there is no w block, so P' = [[P'[g, g], P'[g, k]], [., X]] with X = P'[k, k],
and (A'^T P')[k, k] = A'[g, k]^T P'[g, k] + A_kk^T X = A_kk^T X.  A solution of (30) then has X > 0 (a principal
block of P' > 0) and M = -(A_kk^T X + X A_kk) > 0, so A_kk is Hurwitz (Lyapunov), and, basic, P'[g, g] =
R^-T (H G) R^-1 > 0.  So for H = Theta C, l = p: the basic observer exists iff H G = (H G)^T > 0 and (A, G, C) is
minimum phase, the extended one iff (A, G, C) is minimum phase.  For other H the condition is sufficient only,
and the SDP decides the other cases.

When the zero dynamics are not Hurwitz (l = p): the modal SDP.  With l = p there is no w block, and with the
fixed part above (basic: P'[g, :] = F; extended: P'[g, g] = c I chosen), P' > 0 iff Y = P'[k, k] - X_min > 0, and
M = M0 - (A_kk^T Y + Y A_kk) (the derivation above with beta absent).  So a candidate is a Y with

    (c)  Y > 0,   (d)  M0 - (A_kk^T Y + Y A_kk) > 0,

and for the basic observer every solution of (30) is of this form (the remark below: Y = P'[k, k] - X_min), so (c),
(d) are feasible iff (30) is; for the extended one, with P'[g, g] fixed to c I, they are sufficient only.  Take a
real block modal form A_kk V = V lam (:func:`modal_basis`: lam block diagonal, mostly 1 x 1 and 2 x 2 blocks, close
eigenvalues sharing one; V's columns scaled to unit norm and lam rescaled with them, which keeps its blocks) and
solve, with M0h = V^T M0 V / ||V^T M0 V||,

    maximize t over Yh = Yh^T, s >= 0:   Yh - t I >= 0,   s M0h - (lam^T Yh + Yh lam) - t I >= 0,   trace Yh = m

(:func:`workbench.synthesis.lmi.modal_lyapunov_lmi`).  If t > 0 and s > 0, Y = V^-T Yh V^-1 ||V^T M0 V|| / s
satisfies (c) and (d): both are congruences by V^-1, since V^-T lam^T Yh V^-1 = A_kk^T V^-T Yh V^-1 (lam^T =
V^T A_kk^T V^-T) and likewise for Yh lam.  Conversely a solution Y of (c), (d) gives Yh = V^T Y V, s = 1, scaled to
trace m, with t > 0, so the optimum is positive exactly when (c), (d) are feasible (or A_kk is Hurwitz, where
s = 0 is possible; then the construction above applies, and the code asks for s > 0).  The point of the coordinates:
entry (i, j) of lam^T Yh + Yh lam reads only the entries of Yh in the rows of i's block and the columns of j's (at
most four for blocks of size 2), so SCS's linear system is almost diagonal and an iteration costs the two eigenvalue
problems of its cone projections (users' data, basic, n = 100: 1000 iterations in 2.8 s, where the SDP in (P, L)
pays 36 ms for each of its 875).  Where V is ill-conditioned (cond(V) > MODAL_MAX_COND) or l < p (the w block's
terms A'[w, k]^T P'[w, k] are dense in Yh), this is not tried.  The margins are those of the modal coordinates, not
the plant's, and Y = V^-T Yh V^-1 has cond(Y) <= cond(V)^2 cond(Yh): with the plain eigenvector basis (cond(V) =
1900 at n = 200, l = p = 20, two real eigenvalues 6e-5 apart) SCS's Yh was indefinite at eps = 1e-6 and 1e-7, and
at 1e-8 cond(P) was 6e9, where the explicit L computed in floats left Q indefinite; with :func:`modal_basis`
(cond(V) = 296, that pair in one block) the n = 200 candidate verifies at 16 digits (docs/benchmarks.md).  There
cond(P) is still up to 1e9, so these candidates carry ``refit_gain``: the rounding solves P L = Z again with the
rounded, projected P, keeping the designed Z = P L (another seed at n = 200 verified only so).  A tighter
objective (margins measured in the plant's coordinates, t V^T V in the cones) made SCS take 172,000 iterations at
n = 100 and was not kept.

Remark (an exact reduction, tried as an algorithm and not kept).  For l = p (basic) every solution has the form
above with Y = P'[k, k] - X_min > 0 and M = M0 - (A_kk^T Y + Y A_kk) > 0.  Split A_kk = V diag(A1, A2) V^-1 with A1
Hurwitz and A2 without eigenvalues in the open left half-plane (ordered real Schur form, then a Sylvester equation
for the coupling) and write Y = V^-T Yh V^-1, M0h = V^T M0 V.  Necessity: the (2, 2) blocks of Yh > 0 and of
V^T M V = M0h - (diag(A1, A2)^T Yh + Yh diag(A1, A2)) > 0 give Y22 > 0 with M0h22 - (A2^T Y22 + Y22 A2) > 0.
Sufficiency: take Yh = diag(Y11, Y22) with that Y22 and Y11 from A1^T Y11 + Y11 A1 = M0h11 - kappa I; then V^T M V =
[[kappa I, M0h12], [M0h21, M22]], positive definite once kappa exceeds lambda_max(M22^-1/2 M0h21 M0h12 M22^-1/2) and
the kappa* that makes Y11 > 0.  So (30) (basic, l = p) is feasible iff that LMI of the size of the anti-stable part
is (4 to 13 of 90 to 180 modes on the users' data at n = 100 and 200).  As an algorithm it failed on those data:
37 of the 85 stable modes at n = 100 lie within 1e-3 of the imaginary axis (||A_kk|| = 1.6), Y11 then weighs
them by 1/|Re lambda|, cond(P) reached 4e8 where the SDP's P has a few thousand, and no rounding up to 14 digits
verified, after 10 s that the SDP then paid on top (2026-12-23, docs/benchmarks.md).

A rate nu > 0 asks for Q - 2 nu P > 0: the same construction with A_kk + nu I (and M0 with the term -2 nu P'[k, k]
of the fixed part) in place of A_kk; here nu = 0, and the kernel states the rate the rounded witness proves.
"""
from __future__ import annotations

import numpy as np

from dataclasses import dataclass

from .lmi import (LmiResult, balancing, kernel_coordinates, modal_lyapunov_lmi, output_injection, plant_candidate,
                  scaled_plant)

__all__ = ["zero_dynamics_candidates", "zero_dynamics_abscissa", "modal_basis", "BALANCINGS"]

# kappa = max(kappa*, 0) + 2^j u, u the scale at which kappa Y1 is comparable with P's fixed part, for these j: the
# float margin of the resulting (P, Q) picks one (each try costs a few n x n products and two eigenvalue problems)
KAPPA_STEPS = range(-10, 11, 2)

# the modal basis of A_kk is used while its condition number stays below this (users' data: 200 at n = 100, 1900 at
# n = 200); Y = V^-T Yh V^-1 carries SCS's error on Yh up to cond(V)^2 times
MODAL_MAX_COND = 1e6
# modal_basis joins eigenvalues into one block while the Sylvester coupling that separates them has an entry above this
MODAL_COUPLING_BOUND = 10.0


def _scaled(A, G, H, C, balanced: bool):
    """:func:`workbench.synthesis.lmi.scaled_plant` of the data, balanced or not: (scaled data, d, norms)."""
    A = np.asarray(A, dtype=float)
    d = balancing(A) if balanced else np.ones(A.shape[0])
    scaled, norms = scaled_plant(A, G, H, C, d)
    return scaled, d, norms


# the coordinates tried, in order: for l = p the zero dynamics do not depend on them; for l < p the complement W of
# range G + ker C is orthonormal in the coordinates used, so the balancing changes A_kk (and whether it is Hurwitz)
BALANCINGS = (True, False)


def zero_dynamics_abscissa(A, G, H, C, *, extended: bool) -> float | None:
    """The largest real part of the eigenvalues of A_kk (module docstring), the smallest over the coordinates
    :data:`BALANCINGS` tried, or None where no coordinates apply (l > p, p = n, C rank deficient, basic H G not
    symmetric, ill-conditioned S).  For l = p these are the zero dynamics of (A, G, C) in any coordinates.

    Parameters
    ----------
    A, G, H, C : array_like
        The plant (floats).
    extended : bool
        K free or K = 0.

    Returns
    -------
    float or None
    """
    out = []
    for balanced in BALANCINGS:
        (As, Gs, Hs, Cs), _, _ = _scaled(A, G, H, C, balanced)
        coords = kernel_coordinates(Gs, Cs, Hs, extended=extended)
        if coords is not None:
            S, p = coords[0], Cs.shape[0]
            out.append(float(np.linalg.eigvals(np.linalg.solve(S, As @ S)[p:, p:]).real.max()))
    return min(out) if out else None


def zero_dynamics_candidates(A, G, H, C, *, extended: bool, sdp=None):
    """The candidates (P, L, K) of the module docstring's construction, lazily, in the coordinates of
    :data:`BALANCINGS` (none where it does not apply: the coordinates do not exist, A_kk is not Hurwitz, or, basic,
    H G is not symmetric positive definite); then, with ``sdp``, those of the modal SDP (l = p).

    For the extended observer the basic construction (K = 0) comes first: where it applies, its exact rounding
    keeps small numbers, while projecting a free K (G^T P = H - K C solved exactly for K, then P) gave entries of
    more than the kernel's 2600 digits at n = 200, l = p = 20 (users' data with a measured input).

    Parameters
    ----------
    A, G, H, C : array_like
        The plant (floats).
    extended : bool
        K free (extended observer) or K = 0.
    sdp : SolverChoice, optional
        Given (naming SCS), then, for l = p, the reduced SDP of the module docstring in modal coordinates (one SCS
        solve per observer form, logged in the choice), where the construction gave nothing.

    Yields
    ------
    LmiResult
        ``margin`` is min(lambda_min(P) / lambda_max(P), lambda_min(Q) / lambda_max(Q)) of the float candidate.
    """
    kinds = (False, True) if extended else (False,)
    reductions = {}
    for free_k in kinds:
        for balanced in BALANCINGS:
            red = reductions[free_k, balanced] = _reduction(A, G, H, C, free_k=free_k, balanced=balanced)
            cand = None if red is None else _construction(red)
            if cand is not None:
                yield cand
    if sdp is None:
        return
    for free_k in kinds:                      # the modal SDP in the balanced coordinates, reduced above
        red = reductions[free_k, True]
        cand = None if red is None else _modal_sdp(red, sdp)
        if cand is not None:
            yield cand


@dataclass
class _Reduction:
    """The data of the module docstring in the coordinates x = S x' on scaled data: P' fixed part P0 (F in its
    g rows, X_min in its w k block), A' and M0 = M at Y = 0, beta = 0."""
    A: np.ndarray
    C: np.ndarray
    scaled: tuple
    d: np.ndarray
    norms: tuple
    S: np.ndarray
    N: np.ndarray
    Rc: np.ndarray
    Ap: np.ndarray
    P0: np.ndarray
    l_dim: int
    p: int
    free_k: bool
    balanced: bool

    @property
    def akk(self) -> np.ndarray:
        return self.Ap[self.p:, self.p:]

    def m_of(self, Pp: np.ndarray) -> np.ndarray:
        """M = -(A'^T P' + P' A')[k, k]."""
        Y = self.Ap.T @ Pp
        return -(Y + Y.T)[self.p:, self.p:]

    def candidate(self, Pp: np.ndarray):
        """(margin, P, L, K) in the plant's coordinates from P' (L explicit, K by least squares when free), or
        None where the scaling cannot be undone."""
        As, Gs, Hs, Cs = self.scaled
        Si = np.linalg.inv(self.S)
        Pv = Si.T @ Pp @ Si
        Pv = (Pv + Pv.T) / 2
        Zv = output_injection(-(As.T @ Pv + Pv @ As), Cs, self.N, self.Rc)
        Kv = np.linalg.lstsq(Cs.T, (Hs - Gs.T @ Pv).T, rcond=None)[0].T if self.free_k else None
        back = plant_candidate(Pv, Zv, Kv, 1.0, self.d, self.norms, (self.l_dim, self.p))
        if back is None:
            return None
        P, Lv, K = back
        Q = -((self.A - Lv @ self.C).T @ P + P @ (self.A - Lv @ self.C))
        ep, eq = np.linalg.eigvalsh(P), np.linalg.eigvalsh((Q + Q.T) / 2)
        return float(min(ep[0] / ep[-1], eq[0] / eq[-1])), P, Lv, K


def _reduction(A, G, H, C, *, free_k: bool, balanced: bool) -> _Reduction | None:
    """The reduction of the module docstring, or None where it does not apply (no coordinates, or, basic, H G not
    symmetric positive definite)."""
    A, G, H, C = (np.asarray(x, dtype=float) for x in (A, G, H, C))
    n, l_dim, p = A.shape[0], G.shape[1], C.shape[0]
    (As, Gs, Hs, Cs), d, norms = _scaled(A, G, H, C, balanced)
    coords = kernel_coordinates(Gs, Cs, Hs, extended=free_k)
    if coords is None:
        return None
    S, R, N, Rc = coords
    Ap = np.linalg.solve(S, As @ S)
    rt_inv = np.linalg.inv(R.T)
    F = np.zeros((l_dim, n))
    if free_k:
        F[:, p:] = rt_inv @ Hs @ N
        F[:, :l_dim] = max(np.linalg.norm(F[:, p:], 2), 1.0) * np.eye(l_dim)
    else:
        F = rt_inv @ Hs @ S
        F[:, :l_dim] = (F[:, :l_dim] + F[:, :l_dim].T) / 2
    pgg = F[:, :l_dim]
    try:
        np.linalg.cholesky(pgg)
    except np.linalg.LinAlgError:
        return None                            # (basic) H G not positive definite: (30) has no solution with P > 0
    rest = F[:, l_dim:]
    xmin = rest.T @ np.linalg.solve(pgg, rest)
    P0 = np.zeros((n, n))
    P0[:l_dim, :] = F
    P0[l_dim:, :l_dim] = rest.T
    P0[l_dim:, l_dim:] = (xmin + xmin.T) / 2
    return _Reduction(A, C, (As, Gs, Hs, Cs), d, norms, S, N, Rc, Ap, P0, l_dim, p, free_k, balanced)


def _construction(red: _Reduction) -> LmiResult | None:
    from scipy.linalg import solve_continuous_lyapunov

    akk, l_dim, p, P0 = red.akk, red.l_dim, red.p, red.P0
    if not np.linalg.eigvals(akk).real.max() < 0:
        return None
    m0 = red.m_of(P0)
    # A_kk^T Y + Y A_kk = Q (scipy: a X + X a^H = q with a = A_kk^T)
    y0 = solve_continuous_lyapunov(akk.T, m0)
    y1 = solve_continuous_lyapunov(akk.T, -np.eye(akk.shape[0]))
    y0, y1 = (y0 + y0.T) / 2, (y1 + y1.T) / 2
    try:
        c1 = np.linalg.cholesky(y1)
    except np.linalg.LinAlgError:
        return None                            # A_kk too close to the imaginary axis for floats
    ci = np.linalg.inv(c1)
    kappa_star = float(np.linalg.eigvalsh(-(ci @ y0 @ ci.T))[-1])
    # the scale at which kappa Y1 is comparable with the fixed part of P'
    unit = max(np.linalg.norm(P0, 2), 1e-300) / np.linalg.norm(y1, 2)

    def candidate(kappa: float):
        y = y0 + kappa * y1
        y = (y + y.T) / 2
        ey = np.linalg.eigvalsh(y)
        if not ey[0] > 0:
            return None
        Pp = P0.copy()
        Pp[l_dim:p, l_dim:p] += float(np.sqrt(ey[0] * ey[-1])) * np.eye(p - l_dim)
        Pp[p:, p:] += y
        return red.candidate(Pp)

    # every kappa > max(kappa*, 0) gives a solution (module docstring); the one with the best float margin is kept
    found = [c for c in (candidate(max(kappa_star, 0.0) + unit * 2.0 ** j) for j in KAPPA_STEPS) if c is not None]
    if not found:
        return None
    margin, P, Lv, K = max(found, key=lambda c: c[0])
    return LmiResult(status="optimal", margin=margin, P=P, L=Lv, K=K, solver="none (zero dynamics)", refit_gain=True,
                     formulation="zero dynamics Hurwitz: P from a Lyapunov equation, L explicit" +
                     ("" if red.free_k else ", K = 0") + (", balanced coordinates" if red.balanced else ""))


def _modal_sdp(red: _Reduction, solvers) -> LmiResult | None:
    """The candidate of the module docstring's reduced SDP (l = p), or None where it does not apply (a w block,
    an ill-conditioned modal basis) or SCS gives no point with a positive margin."""
    if red.l_dim != red.p:
        return None
    V, lam = modal_basis(red.akk)
    unit_columns = np.linalg.norm(V, axis=0)
    V = V / unit_columns                  # A_kk V = V lam with lam block diagonal, kept so by the column scaling
    lam = lam * unit_columns[:, None] / unit_columns[None, :]
    if not np.linalg.cond(V) <= MODAL_MAX_COND:
        return None
    m0 = V.T @ red.m_of(red.P0) @ V
    unit = max(float(np.linalg.norm(m0, 2)), 1e-300)
    sol = modal_lyapunov_lmi(lam, m0 / unit, solvers=solvers)
    if sol is None:
        return None
    yh, s, _, status = sol
    Vi = np.linalg.inv(V)
    y = Vi.T @ yh @ Vi * (unit / s)           # Y = V^-T Yh V^-1 ||V^T M0 V|| / s (module docstring)
    Pp = red.P0.copy()
    Pp[red.p:, red.p:] += (y + y.T) / 2
    cand = red.candidate(Pp)
    if cand is None:
        return None
    margin, P, Lv, K = cand
    return LmiResult(status=status, margin=margin, P=P, L=Lv, K=K, solver="SCS", refit_gain=True,
                     formulation="zero dynamics' Lyapunov inequality in modal coordinates (SCS), L explicit" +
                     ("" if red.free_k else ", K = 0") + (", balanced coordinates" if red.balanced else ""))


def modal_basis(a: np.ndarray):
    """V and block diagonal lam with a V = V lam (up to roundoff): the real Schur form a Z = Z T, then T block
    diagonalized by Sylvester equations in the manner of Bavely and Stewart (1979).  Walking down T's diagonal, the
    leading block T11 is split off the rest T22 by the similarity [[I, X], [0, I]], T11 X - X T22 = -T12, which zeroes
    T12; while X has an entry above MODAL_COUPLING_BOUND (T11 shares a near-multiple eigenvalue with T22), the
    eigenvalue of T22 nearest to T11's mean is first moved next to T11 (LAPACK's dtrexc, orthogonal) and joined to
    it.  So close eigenvalues share a block instead of nearly parallel eigenvectors: on the users'-data basic
    observer at n = 200 the eigenvector basis has cond(V) = 1900 (unit columns), this one 296, with one 2 x 2 block
    joining two real eigenvalues 6e-5 apart; the other blocks are 1 x 1 and 2 x 2 as in the eigenvector basis.

    Parameters
    ----------
    a : numpy.ndarray
        Square.

    Returns
    -------
    tuple of numpy.ndarray
        (V, lam): V's columns are not normalized; lam is block diagonal (and quasi-triangular in each block).
    """
    from scipy.linalg import schur, solve_sylvester
    from scipy.linalg.lapack import dtrexc

    T, V = schur(np.asarray(a, dtype=float), output="real")
    m = T.shape[0]
    size = lambda i: 2 if i + 1 < m and T[i + 1, i] != 0 else 1
    bounds = []
    i = 0
    while i < m:
        j = i + size(i)
        while j < m:
            X = solve_sylvester(T[i:j, i:j], -T[j:, j:], -T[i:j, j:])
            if np.abs(X).max() <= MODAL_COUPLING_BOUND:
                V[:, j:] += V[:, i:j] @ X
                T[i:j, j:] = 0
                break
            mu = np.linalg.eigvals(T[i:j, i:j]).mean()
            starts, k = [], j
            while k < m:
                starts.append(k)
                k += size(k)
            nearest = min(starts, key=lambda k: np.abs(np.linalg.eigvals(T[k:k + size(k), k:k + size(k)]) - mu).min())
            if nearest != j:
                T, V, info = dtrexc(T, V, nearest + 1, j + 1)
                if info != 0:                      # the exchange failed (too close to swap): no block form
                    return _eigenvector_basis(a)
            j += size(j)
        bounds.append((i, j))
        i = j
    lam = np.zeros_like(T)
    for i, j in bounds:
        lam[i:j, i:j] = T[i:j, i:j]
    return V, lam


def _eigenvector_basis(a: np.ndarray):
    from scipy.linalg import cdf2rdf, eig

    w, V = eig(a)
    lam, V = cdf2rdf(w, V)
    return V, lam
