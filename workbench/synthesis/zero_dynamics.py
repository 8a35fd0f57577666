"""A candidate of LMI (30) without an SDP, when the zero dynamics of (A, G, C) are asymptotically stable.

Untrusted like the rest of the engine: it proposes a float (P, L, K) that :mod:`workbench.synthesis.observer`
rounds and the kernel judges.  It costs a few n x n factorizations and one Lyapunov equation, where the SDP of
:mod:`workbench.synthesis.lmi` costs seconds to minutes from n = 60 on (docs/benchmarks.md), so ``certify`` tries it
first for large observers and, because it needs no solver, beyond the SDP's size limit.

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

from .lmi import LmiResult, balancing, kernel_coordinates, output_injection, plant_candidate, scaled_plant

__all__ = ["zero_dynamics_candidates", "zero_dynamics_abscissa", "BALANCINGS"]

# kappa = max(kappa*, 0) + 2^j u, u the scale at which kappa Y1 is comparable with P's fixed part, for these j: the
# float margin of the resulting (P, Q) picks one (each try costs a few n x n products and two eigenvalue problems)
KAPPA_STEPS = range(-10, 11, 2)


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


def zero_dynamics_candidates(A, G, H, C, *, extended: bool):
    """The candidates (P, L, K) of the module docstring's construction, lazily, in the coordinates of
    :data:`BALANCINGS`; none where it does not apply (the coordinates do not exist, A_kk is not Hurwitz, or, basic,
    H G is not symmetric positive definite).

    For the extended observer the basic construction (K = 0) comes first: where it applies, its exact rounding
    keeps small numbers, while projecting a free K (G^T P = H - K C solved exactly for K, then P) gave entries of
    more than the kernel's 2600 digits at n = 200, l = p = 20 (users' data with a measured input).

    Parameters
    ----------
    A, G, H, C : array_like
        The plant (floats).
    extended : bool
        K free (extended observer) or K = 0.

    Yields
    ------
    LmiResult
        ``margin`` is min(lambda_min(P) / lambda_max(P), lambda_min(Q) / lambda_max(Q)) of the float candidate.
    """
    for free_k in ((False, True) if extended else (False,)):
        for balanced in BALANCINGS:
            cand = _construction(A, G, H, C, free_k=free_k, balanced=balanced)
            if cand is not None:
                yield cand


def _construction(A, G, H, C, *, free_k: bool, balanced: bool) -> LmiResult | None:
    from scipy.linalg import solve_continuous_lyapunov

    A, G, H, C = (np.asarray(x, dtype=float) for x in (A, G, H, C))
    n, l_dim, p = A.shape[0], G.shape[1], C.shape[0]
    (As, Gs, Hs, Cs), d, norms = _scaled(A, G, H, C, balanced)
    coords = kernel_coordinates(Gs, Cs, Hs, extended=free_k)
    if coords is None:
        return None
    S, R, N, Rc = coords
    Ap = np.linalg.solve(S, As @ S)
    akk = Ap[p:, p:]
    if not np.linalg.eigvals(akk).real.max() < 0:
        return None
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

    def m_of(P):
        Y = Ap.T @ P
        return -(Y + Y.T)[p:, p:]

    m0 = m_of(P0)
    # A_kk^T Y + Y A_kk = Q (scipy: a X + X a^H = q with a = A_kk^T)
    y0 = solve_continuous_lyapunov(akk.T, m0)
    y1 = solve_continuous_lyapunov(akk.T, -np.eye(n - p))
    y0, y1 = (y0 + y0.T) / 2, (y1 + y1.T) / 2
    try:
        c1 = np.linalg.cholesky(y1)
    except np.linalg.LinAlgError:
        return None                            # A_kk too close to the imaginary axis for floats
    ci = np.linalg.inv(c1)
    kappa_star = float(np.linalg.eigvalsh(-(ci @ y0 @ ci.T))[-1])
    Si = np.linalg.inv(S)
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
        Pv = Si.T @ Pp @ Si
        Pv = (Pv + Pv.T) / 2
        Zv = output_injection(-(As.T @ Pv + Pv @ As), Cs, N, Rc)
        Kv = np.linalg.lstsq(Cs.T, (Hs - Gs.T @ Pv).T, rcond=None)[0].T if free_k else None
        back = plant_candidate(Pv, Zv, Kv, 1.0, d, norms, (l_dim, p))
        if back is None:
            return None
        P, Lv, K = back
        Q = -((A - Lv @ C).T @ P + P @ (A - Lv @ C))
        ep, eq = np.linalg.eigvalsh(P), np.linalg.eigvalsh((Q + Q.T) / 2)
        return float(min(ep[0] / ep[-1], eq[0] / eq[-1])), P, Lv, K

    # every kappa > max(kappa*, 0) gives a solution (module docstring); the one with the best float margin is kept
    found = [c for c in (candidate(max(kappa_star, 0.0) + unit * 2.0 ** j) for j in KAPPA_STEPS) if c is not None]
    if not found:
        return None
    margin, P, Lv, K = max(found, key=lambda c: c[0])
    return LmiResult(status="optimal", margin=margin, P=P, L=Lv, K=K, solver="none (zero dynamics)",
                     formulation="zero dynamics Hurwitz: P from a Lyapunov equation, L explicit" +
                     ("" if free_k else ", K = 0") + (", balanced coordinates" if balanced else ""))
