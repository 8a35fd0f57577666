"""A corpus of valid certificates, one per design and branch of the kernel, written by hand with small
exact numbers (every number below is derived in its comment), so that the kernel's tests need
nothing but the kernel.  ``CORPUS[name]()`` returns a fresh plain-data certificate (strings for
numbers, as in a file).

Together the entries reach every claim the kernel can make: tests/certificates/test_claim_table.py
asserts it, and has, for every claim, a certificate in which that claim is the only false one.
"""
from __future__ import annotations

FORMAT = "passivity-workbench/certificate/v1"


def _m(rows):
    return [[str(x) for x in row] for row in rows]


def _cert(design, status, system, witness=None, margins=None, dual=None):
    out = {"format": FORMAT, "design": design, "status": status, "system": system}
    if witness is not None:
        out["witness"] = witness
    if margins is not None:
        out["margins"] = margins
    if dual is not None:
        out["dual"] = dual
    return out


def section6_basic():
    """Paper, Section 6: L = (1/10, 1/10), P = I; A - LC = -I/10 + J/10, Q = I/5; nu = 1/10 (Q - 2 nu P = 0)."""
    system = {"form": "lcs", "A": _m([["1/10", "1/10"], ["3/10", "1/10"]]), "G": _m([[-1], [1]]),
              "H": _m([[-1, 1]]), "C": _m([[2, 2]]), "B": _m([[1], [2]]), "E": _m([[1]]), "F": _m([[0]])}
    return _cert("observer-basic", "verified", system,
                 {"P": _m([[1, 0], [0, 1]]), "L": _m([["1/10"], ["1/10"]]), "K": _m([[0]]),
                  "Q": _m([["1/5", 0], [0, "1/5"]])},
                 {"lambda_min_P_lower": "1", "lambda_max_P_upper": "1", "lambda_min_Q_lower": "1/5",
                  "decay_rate_lower": "1/10"})


def section6_robust():
    """observer-robust on Section 6 with Bd = e1: the paper's witness (P = I, L = (1/10, 1/10), nu = 1/10);
    L^T P L = 1/50 <= gamma_v^2 = 9/400, Bd^T P Bd = 1 = gamma_d^2 (the boundary: >= 0 holds with equality)."""
    c = section6_basic()
    c["design"] = "observer-robust"
    c["system"]["Bd"] = _m([[1], [0]])
    c["witness"].update(gamma_v="3/20", gamma_d="1")
    return c


def relay_robust_extended():
    """observer-robust, route bounded-range: n = l = p = 1, A = -1, G = C = 1, a relay of amplitude 1 (range
    [-1, 1], length 2); P = 1, K = 1, so H = G^T P + K C = 2; L = 1: A - LC = -2, Q = 4, nu = 2 (Q - 2 nu P = 0);
    L^T P L = 1 = gamma_v^2; K^T K = 1 = kappa^2; delta^2 = 4 = 2^2 (every claim on its boundary)."""
    system = {"form": "lure", "A": _m([[-1]]), "G": _m([[1]]), "H": _m([[2]]), "C": _m([[1]]),
              "mapping": {"kind": "relay", "amplitude": "1"}}
    return _cert("observer-robust", "verified", system,
                 {"P": _m([[1]]), "L": _m([[1]]), "K": _m([[1]]), "Q": _m([[4]]), "gamma_v": "1", "kappa": "1",
                  "delta": "2", "route": "bounded-range"},
                 {"lambda_min_P_lower": "1", "lambda_max_P_upper": "1", "lambda_min_Q_lower": "4",
                  "decay_rate_lower": "2"})


def example1_extended():
    """Paper, Example 1: L = (2, 0), K = -1, P = [[1, 1], [1, 2]]; A - LC = -I so Q = 2 P.
    P - I/3 has det 1/9 > 0; 3 I - P has det 1; Q - (2/3) I = 2 (P - I/3); Q - 2 nu P = (2 - 2 nu) P, nu = 1."""
    system = {"form": "lure", "A": _m([[1, 0], [0, -1]]), "G": _m([[1], [0]]), "H": _m([[0, 1]]),
              "C": _m([[1, 0]])}
    return _cert("observer-extended", "verified", system,
                 {"P": _m([[1, 1], [1, 2]]), "L": _m([[2], [0]]), "K": _m([[-1]]), "Q": _m([[2, 2], [2, 4]])},
                 {"lambda_min_P_lower": "1/3", "lambda_max_P_upper": "3", "lambda_min_Q_lower": "2/3",
                  "decay_rate_lower": "1"})


def remark5_feedthrough():
    """(43) with n = l = p = 1: A = -1, G = H = C = 1, D = 1, L = K = 0, P = Q = 1:
    [[-(A)P - PA - Q, -PG + H], [., D + D]] = [[1, 0], [0, 2]] >= 0; Q - 2 nu P = 0 at nu = 1/2."""
    system = {"form": "lure", "A": _m([[-1]]), "G": _m([[1]]), "H": _m([[1]]), "C": _m([[1]]), "D": _m([[1]])}
    return _cert("observer-basic", "verified", system,
                 {"P": _m([[1]]), "L": _m([[0]]), "K": _m([[0]]), "Q": _m([[1]])},
                 {"lambda_min_P_lower": "1", "lambda_max_P_upper": "1", "lambda_min_Q_lower": "1",
                  "decay_rate_lower": "1/2"})


def example1_basic_infeasible():
    """Example 1, basic: G^T P = H forces P_11 = 0.  W1 = e1 e1^T, W2 = 0, Y = (1, 0): (G Y + Y^T G^T)/2 = e1 e1^T,
    <Y, H> = 0 with W1 != 0."""
    system = example1_extended()["system"]
    return _cert("observer-basic", "infeasible", system,
                 dual={"kind": "lmi30-farkas", "W1": _m([[1, 0], [0, 0]]), "W2": _m([[0, 0], [0, 0]]),
                       "Y": _m([[1, 0]])})


def equality_infeasible_extended():
    """G = I, H = [[0, 1], [0, 0]] (not symmetric), C = 0: no symmetric P has G^T P = H - K C = H.
    W1 = W2 = 0, Y = [[0, -1], [1, 0]] (skew: (G Y + Y^T G^T)/2 = 0, Y C^T = 0), <Y, H> = -1 < 0."""
    system = {"form": "lure", "A": _m([[0, 0], [0, 0]]), "G": _m([[1, 0], [0, 1]]), "H": _m([[0, 1], [0, 0]]),
              "C": _m([[0, 0]])}
    return _cert("observer-extended", "infeasible", system,
                 dual={"kind": "lmi30-farkas", "W1": _m([[0, 0], [0, 0]]), "W2": _m([[0, 0], [0, 0]]),
                       "Y": _m([[0, -1], [1, 0]])})


def state_feedback_with_E():
    """Theorem 6 with E: A = B = G = H = 1, E = -1, M = -2: A + BM = -1, H + EM = 3 = G^T Px, Px = 3, Qx = 6;
    Qx - 2 nu Px = 0 at nu = 1.  (Ignoring E, G^T Px = H would need Px = 1.)"""
    system = {"form": "lcs", "A": _m([[1]]), "B": _m([[1]]), "G": _m([[1]]), "H": _m([[1]]), "C": _m([[1]]),
              "E": _m([[-1]]), "F": _m([[0]])}
    return _cert("state-feedback", "verified", system, {"Px": _m([[3]]), "M": _m([[-2]]), "Qx": _m([[6]])},
                 {"lambda_min_P_lower": "3", "lambda_max_P_upper": "3", "lambda_min_Q_lower": "6",
                  "decay_rate_lower": "1"})


def no_state_feedback():
    """The dual of Example 1 (examples/no_state_feedback.toml): H X = G^T forces X_11 = 0.  W1 = e1 e1^T, W2 = 0,
    Y = (1, 0) (l x n): (H^T Y + Y^T H)/2 = e1 e1^T, 2 B^T W2 + E^T Y = 0, <Y, G^T> = 0 with W1 != 0."""
    system = {"form": "lure", "A": _m([[1, 0], [0, -1]]), "B": _m([[1], [0]]), "G": _m([[0], [1]]),
              "H": _m([[1, 0]]), "C": _m([[1, 0]])}
    return _cert("state-feedback", "infeasible", system,
                 dual={"kind": "state-feedback-farkas", "W1": _m([[1, 0], [0, 0]]), "W2": _m([[0, 0], [0, 0]]),
                       "Y": _m([[1, 0]])})


def no_closed_loop():
    """The same Farkas certificate as :func:`no_state_feedback`, as the answer of the closed-loop design: no state
    feedback means no certificate of either loop route (theorems/direct_loop.py, 'No direct loop without state
    feedback')."""
    c = no_state_feedback()
    c["design"] = "closed-loop"
    return c


def no_state_feedback_with_E():
    """A = 1, B = 0, G = H = 1, E = 1: the LMI needs X > 0 and -2 X > 0.  W2 = 1, W1 = A^T W2 + W2 A = 2, Y = 0
    (2 B^T W2 + E^T Y = 0), <Y, G^T> = 0 with (W1, W2) != 0."""
    system = {"form": "lcs", "A": _m([[1]]), "B": _m([[0]]), "G": _m([[1]]), "H": _m([[1]]), "C": _m([[1]]),
              "E": _m([[1]]), "F": _m([[0]])}
    return _cert("state-feedback", "infeasible", system,
                 dual={"kind": "state-feedback-farkas", "W1": _m([[2]]), "W2": _m([[1]]), "Y": _m([[0]])})


def _separation_witness():
    """A = B = C = G = H = 1, M = -2 (Px = 1, Qx = 2), L = 2, K = 0 (Pe = 1, Qe = 2), beta = 2:
    Q_sep = [[2, -2], [-2, 4]] (det 4), W = diag(1, 2), Q_sep - 2 nu W = [[3/2, -2], [-2, 3]] at nu = 1/4 (det 1/2).
    Theorem 7: alpha = delta = gamma = 2, alpha beta delta = 8 > 4, pi = 3/4 ([[5/4, -2], [-2, 13/4]], det 1/16),
    px = pe = 1, c_max = 2, c_min = 1, sigma = 3/2, mu = 3/16.  Pbar = [[2, -1], [-1, 1]], Pbar G_cl = H_cl^T;
    H_cl G_cl = I."""
    return {"Px": _m([[1]]), "M": _m([[-2]]), "Qx": _m([[2]]), "Pe": _m([[1]]), "L": _m([[2]]), "K": _m([[0]]),
            "Qe": _m([[2]]), "beta": "2", "Pbar": _m([[2, -1], [-1, 1]]), "alpha": "2", "delta": "2", "gamma": "2",
            "pi": "3/4", "px_lo": "1", "px_hi": "1", "pe_lo": "1", "pe_hi": "1", "sigma": "3/2", "mu": "3/16"}


_SEP_MARGINS = {"lambda_min_P_lower": "1", "lambda_max_P_upper": "2", "lambda_min_Q_lower": "3/4",
                "decay_rate_lower": "1/4"}


def separation_lcs():
    system = {"form": "lcs", "A": _m([[1]]), "B": _m([[1]]), "G": _m([[1]]), "H": _m([[1]]), "C": _m([[1]]),
              "E": _m([[0]]), "F": _m([[0]])}
    w = {**_separation_witness(), "H_cl_G_cl": _m([[1, 0], [0, 1]]), "route": "separation"}
    return _cert("closed-loop", "verified", system, w, dict(_SEP_MARGINS))


def separation_lure():
    system = {"form": "lure", "A": _m([[1]]), "B": _m([[1]]), "G": _m([[1]]), "H": _m([[1]]), "C": _m([[1]])}
    return _cert("closed-loop", "verified", system, _separation_witness(), dict(_SEP_MARGINS))


def direct_lcs():
    """Direct route, A = B = C = G = H = 1, E = 1/2, M = -3/2, K = -3/4, L = 2: G_cl^T Pcl = H_cl forces
    Pcl = [[1/2, -1/4], [-1/4, 1]]; Qcl = [[1/2, -9/8], [-9/8, 11/4]] (det 7/64).  Pcl - I/3 (det 7/144),
    6/5 I - Pcl (det 31/400), Qcl - I/40 (det 46/1600); nu = 1/25 (the generalized eigenvalue bound is 0.0429).
    With E = 0 no direct certificate exists at n = 1 (the equality forces K = 0 and Qcl indefinite)."""
    system = {"form": "lcs", "A": _m([[1]]), "B": _m([[1]]), "G": _m([[1]]), "H": _m([[1]]), "C": _m([[1]]),
              "E": _m([["1/2"]]), "F": _m([[0]])}
    w = {"route": "direct", "M": _m([["-3/2"]]), "L": _m([[2]]), "K": _m([["-3/4"]]),
         "Pcl": _m([["1/2", "-1/4"], ["-1/4", 1]]), "Qcl": _m([["1/2", "-9/8"], ["-9/8", "11/4"]])}
    return _cert("closed-loop", "verified", system, w,
                 {"lambda_min_P_lower": "1/3", "lambda_max_P_upper": "6/5", "lambda_min_Q_lower": "1/40",
                  "decay_rate_lower": "1/25"})


def no_claim():
    system = example1_extended()["system"]
    return _cert("observer-basic", "infeasible-numerical", system)


CORPUS = {f.__name__: f for f in (section6_basic, example1_extended, remark5_feedthrough, example1_basic_infeasible,
                                  equality_infeasible_extended, state_feedback_with_E, no_state_feedback,
                                  no_state_feedback_with_E, separation_lcs, separation_lure, direct_lcs,
                                  relay_robust_extended)}


# --- builders for the claim table: certificates made to fail exactly one claim -----------------------------

def separation_n3(*, px_skew=0, pe_skew=0, pbar_skew=0, pbar_dent=0, form="lure"):
    """n = 3: A = -I, B = I, M = 0, C = e1^T, L = 0, K = 0, G = e1, H = e1^T, beta = 1.  Px = I + px_skew N,
    Pe = I + pe_skew N with N = e2 e3^T - e3 e2^T (G^T N = 0, so G^T Px = H still); Qx = 2 Px, Qe = 2 Pe
    (symmetric parts 2 I); Q_sep = diag(Qx, Qe) (Px B M = 0); W = I, so the margins are 1, 1, 2, nu = 1.
    Pbar = [[2 I, -I], [-I, I]] + pbar_skew N' - pbar_dent e_x2 e_x2^T (N' on x2, x3 and e_x2 are orthogonal to
    the range of G_cl, so (57) still holds).  Theorem 7: alpha = delta = 2, gamma = 0, pi = 2, sigma = 1, mu = 1."""
    import numpy as np
    n3 = np.array([[0, 0, 0], [0, 0, 1], [0, -1, 0]])
    px = np.eye(3, dtype=int) + px_skew * n3
    pe = np.eye(3, dtype=int) + pe_skew * n3
    pbar = np.block([[2 * np.eye(3, dtype=int), -np.eye(3, dtype=int)], [-np.eye(3, dtype=int), np.eye(3, dtype=int)]])
    pbar[1, 2] += pbar_skew
    pbar[2, 1] -= pbar_skew
    pbar[1, 1] -= pbar_dent
    system = {"form": form, "A": _m(-np.eye(3, dtype=int)), "B": _m(np.eye(3, dtype=int)), "G": _m([[1], [0], [0]]),
              "H": _m([[1, 0, 0]]), "C": _m([[1, 0, 0]])}
    if form == "lcs":
        system.update(E=_m([[0, 0, 0]]), F=_m([[0]]))
    w = {"Px": _m(px), "M": _m(np.zeros((3, 3), dtype=int)), "Qx": _m(2 * px), "Pe": _m(pe), "L": _m([[0], [0], [0]]),
         "K": _m([[0]]), "Qe": _m(2 * pe), "beta": "1", "Pbar": _m(pbar), "alpha": "2", "delta": "2", "gamma": "0",
         "pi": "2", "px_lo": "1", "px_hi": "1", "pe_lo": "1", "pe_hi": "1", "sigma": "1", "mu": "1"}
    return _cert("closed-loop", "verified", system, w,
                 {"lambda_min_P_lower": "1", "lambda_max_P_upper": "1", "lambda_min_Q_lower": "2",
                  "decay_rate_lower": "1"})


def separation_n2(px, pe, a, m, beta):
    """n = 2, G = e1, H = e1^T, C = 0 (so A - LC = A), L = 0, K = 0, B = I: the loop with the given Px, Pe, A, M,
    beta, Pbar from Pe = I-shaped storage [[2 I, -I], [-I, I]]; no margins, no Theorem 7 constants."""
    import numpy as np
    px, pe, a, m = (np.array(v) for v in (px, pe, a, m))
    system = {"form": "lure", "A": _m(a), "B": _m(np.eye(2, dtype=int)), "G": _m([[1], [0]]), "H": _m([[1, 0]]),
              "C": _m([[0, 0]])}
    eye = np.eye(2, dtype=int)
    w = {"Px": _m(px), "M": _m(m), "Pe": _m(pe), "L": _m([[0], [0]]), "K": _m([[0]]), "beta": str(beta),
         "Pbar": _m(np.block([[2 * eye, -eye], [-eye, eye]]))}
    return _cert("closed-loop", "verified", system, w)


def direct_n2(*, a22=-1, s=((1, 0), (0, 1))):
    """The n = 1 direct certificate with a decoupled second state: A = diag(1, a22), B = e1, C = e1^T,
    G = e1, H = e1^T, E = 1/2, M = (-3/2, 0), L = (2, 0), K = -3/4.  The rows of Pcl at x1, e1 are forced
    (G_cl^T Pcl = H_cl); its (x2, e2) block S is free, and Qcl's (x2, e2) block is -2 a22 sym(S)."""
    p = [["1/2", 0, "-1/4", 0], [0, s[0][0], 0, s[0][1]], ["-1/4", 0, 1, 0], [0, s[1][0], 0, s[1][1]]]
    system = {"form": "lcs", "A": _m([[1, 0], [0, a22]]), "B": _m([[1], [0]]), "G": _m([[1], [0]]),
              "H": _m([[1, 0]]), "C": _m([[1, 0]]), "E": _m([["1/2"]]), "F": _m([[0]])}
    w = {"route": "direct", "M": _m([["-3/2", 0]]), "L": _m([[2], [0]]), "K": _m([["-3/4"]]), "Pcl": _m(p)}
    return _cert("closed-loop", "verified", system, w)


def no_state_feedback_E_binding():
    """A = B = G = 1, H = 0, E = 1: H X + E Y_M = G^T forces Y_M = 1, then -(2 X + 2 Y_M) > 0 needs X < -1.
    W2 = 1, Y = -2 (2 B^T W2 + E^T Y = 0 with both terms nonzero), W1 = A^T W2 + W2 A + H^T Y = 2,
    <Y, G^T> = -2 < 0."""
    system = {"form": "lcs", "A": _m([[1]]), "B": _m([[1]]), "G": _m([[1]]), "H": _m([[0]]), "C": _m([[1]]),
              "E": _m([[1]]), "F": _m([[0]])}
    return _cert("state-feedback", "infeasible", system,
                 dual={"kind": "state-feedback-farkas", "W1": _m([[2]]), "W2": _m([[1]]), "Y": _m([[-2]])})


def separation_lcs_small_constants():
    """separation_lcs with beta = 32 and alpha = delta = 1/2 (< 1): alpha beta delta = 8 > gamma^2 = 4;
    [[1/2 - pi, -2], [-2, 16 - pi]] at pi = 1/5 has det 4.74 - 4 > 0; c_max = 32, c_min = 1, sigma = 6
    (36 >= 32), mu = (1/5) / 64 = 1/320.  W = diag(1, 32), Q_sep = [[2, -2], [-2, 64]]:
    Q_sep - W = [[1, -2], [-2, 32]] (det 28), so nu = 1/2; lambda_min(Q_sep) >= 1 (Q_sep - I: det 59)."""
    c = separation_lcs()
    c["witness"].update(beta="32", alpha="1/2", delta="1/2", pi="1/5", sigma="6", mu="1/320")
    c["margins"] = {"lambda_min_P_lower": "1", "lambda_max_P_upper": "32", "lambda_min_Q_lower": "1",
                    "decay_rate_lower": "1/2"}
    return c


CORPUS.update({f.__name__: f for f in (no_state_feedback_E_binding, separation_lcs_small_constants,
                                       section6_robust, no_closed_loop)})
