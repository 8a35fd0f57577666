"""The design registry: every design name, the proposition a verified certificate of it proves,
and what its files hold.  This is the one home of the list of designs (the engine, the command
line and the docs read it from here).

Each design is a proposition.  Which one depends on the system data: an observer design for a
system with D != 0 is Remark 5's quadruple (43), not LMI (30); a closed-loop certificate is
either the separation route of Theorems 7-9 (``witness.route`` absent or ``"separation"``) or
the direct route (``"direct"``: Theorem 6 applied to the whole loop (55), E M terms kept).
A proposition's *assumptions* are what it quantifies over (the set-valued map rho, the plant's
solutions); they are not data in the certificate.  Its *hypotheses on the data* are the claims
the kernel proves; a verdict is ``verified`` only when every one of them holds.
"""
from __future__ import annotations

from dataclasses import dataclass

from .verdict import Proposition

__all__ = ["Design", "DESIGNS", "DESIGN_NAMES", "STORED_STATUSES", "proposition_for"]

STORED_STATUSES = ("verified", "infeasible", "infeasible-numerical", "not-applicable", "unverified", "refuted")
MARGIN_KEYS = ("lambda_min_P_lower", "lambda_max_P_upper", "lambda_min_Q_lower", "decay_rate_lower")
THEOREM7_CONSTANTS = ("alpha", "delta", "gamma", "pi", "px_lo", "px_hi", "pe_lo", "pe_hi", "sigma", "mu")


@dataclass(frozen=True)
class Design:
    """One design of the registry: its name, a summary, the witness keys each route requires and allows, the
    kind of its infeasibility certificate (if it has one) and the pair (P, Q) its margins are about.
    """
    name: str
    summary: str
    witness_required: dict          # route -> keys that must be present
    witness_optional: dict          # route -> keys that may be present
    dual_kind: str | None           # kind of its infeasibility certificate, if it has one
    margin_matrices: dict           # route -> (P, Q) the margins are about


DESIGNS = {
    "observer-basic": Design(
        "observer-basic", "basic observer (17)/(19): LMI (30) with K = 0 (Remark 5's (43) when D != 0)",
        {"": ("P", "L")}, {"": ("K", "Q")}, "lmi30-farkas", {"": ("P", "Q")}),
    "observer-extended": Design(
        "observer-extended", "extended observer (18)/(19): LMI (30) (Remark 5's (43) when D != 0)",
        {"": ("P", "L", "K")}, {"": ("Q",)}, "lmi30-farkas", {"": ("P", "Q")}),
    "observer-robust": Design(
        "observer-robust", "basic observer (17)/(19) under measurement noise y = C x + v and a disturbance Bd d: "
        "LMI (30) with K = 0 and proved gains gamma_v, gamma_d (beyond the paper: theorems/noise_iss.py); route "
        "bounded-range: the extended observer (18), K != 0, for a map of bounded range, with kappa >= ||K|| and "
        "delta >= diam(range rho) proved",
        {"basic": ("P", "L", "gamma_v"), "bounded-range": ("P", "L", "K", "gamma_v", "kappa", "delta")},
        {"basic": ("K", "Q", "gamma_d", "route"), "bounded-range": ("Q", "gamma_d", "route")}, "lmi30-farkas",
        {"basic": ("P", "Q"), "bounded-range": ("P", "Q")}),
    "state-feedback": Design(
        "state-feedback", "state feedback u = M x (Theorem 6): (A + BM, G, H + EM) strictly passive",
        {"": ("Px", "M")}, {"": ("Qx",)}, "state-feedback-farkas", {"": ("Px", "Qx")}),
    "closed-loop": Design(
        "closed-loop", "certainty-equivalence loop u = M x_hat: separation (Theorems 7-9) or direct (Theorem 6 "
        "on (55))",
        {"separation": ("Px", "M", "Pe", "L", "K", "beta"), "direct": ("M", "L", "K", "Pcl")},
        {"separation": ("Qx", "Qe", "Pbar", "H_cl_G_cl", "route") + THEOREM7_CONSTANTS,
         "direct": ("Qcl", "route")},
        "state-feedback-farkas", {"separation": ("W = diag(Px, beta Pe)", "Q_sep"), "direct": ("Pcl", "Qcl")}),
}
DESIGN_NAMES = tuple(DESIGNS)

_SOLUTIONS = "x(.) is any solution of the plant (Assumption 1 or 2); the statement is about every such solution"


def _observer(design: str, c) -> Proposition:
    basic = design == "observer-basic"
    gains = "L" if basic else "L, K"
    if c.D is not None:
        return Proposition(
            f"{design}/(43)", "Remark 5: the quadruple (A - LC, G, H - KC, D) of (43)",
            f"(A - LC, G, H - KC, D) is strictly passive in the sense of (43) with P, Q > 0 (K = 0 for the basic "
            f"observer) and G has full column rank.  Along every pair of solutions of (41) and the observer (42) with "
            f"gains {gains}, e = x - x_hat satisfies d/dt e^T P e <= -e^T Q e, so ||e(t)||_P <= exp(-nu t) "
            "||e(0)||_P for every nu with Q - 2 nu P >= 0 (the bound (36)).",
            ("rho is monotone", "the plant (41) and the observer (42) have locally AC solutions: the paper proves no "
             "well-posedness for D != 0 (Remark 5), so existence is assumed, not asserted"))
    lmi = f"(A - LC, G, H - KC) is strictly passive (5) with P and Q = -(A-LC)^T P - P(A-LC) (LMI (30)" \
          f"{', K = 0' if basic else ''}) and G has full column rank."
    decay = "||e(t)||_P <= exp(-nu t) ||e(0)||_P for every nu with Q - 2 nu P >= 0"
    if c.kind == "polyhedral":
        return Proposition(
            f"{design}/(30)", f"Theorem 5 with Lemma 4 and Lemma 6: LMI (30){' with K = 0' if basic else ''}",
            f"{lmi}  For the system with rho = N(S(t); .), S(t) = {{z : M z + N u(t) + F >= 0}} polyhedral (12) (the "
            f"LCS (21) is M = I, N = E), a locally pAC input u and a solution x with H x(0) in S(0), the observer (19) "
            f"with gains {gains} has a unique locally pAC solution from every admissible x_hat(0) (Lemma 4), its jumps "
            f"satisfy (47) (Lemma 6), and {decay}, which gives (50) (Theorem 5).",
            (_SOLUTIONS,) if c.is_complementarity() else
            ("S(t) is nonempty for every t (Lemma 4; automatic for the LCS, M = I)", _SOLUTIONS))
    if not c.input_free() and not c.is_normal_cone():
        return Proposition(
            f"{design}/(30)", f"Theorem 4's bound along solutions: LMI (30){' with K = 0' if basic else ''}, "
                              "time-dependent map",
            f"{lmi}  For w in rho(H x + E u(t) + F) with E != 0 (a time-dependent map that neither (13) nor "
            f"Theorem 1 covers), along every solution x of the plant and every solution x_hat of the observer with "
            f"gains {gains}, {decay} (the argument of Theorem 4: (38)-(40) hold at every t, monotonicity of "
            "rho(. + E u(t) + F) for each fixed t is all it uses).",
            ("rho is maximal monotone", "the observer has a solution: with E != 0 its map is time-dependent and the "
             "paper's well-posedness results (Lemmas 2-5) do not cover it, so existence is assumed, not asserted",
             _SOLUTIONS))
    if c.is_normal_cone():
        scope = "rho = N(S; .) with S a box (a product of intervals), a polyhedron (12) (Lemma 3, Lemma 4)"
    elif basic:
        scope = ("rho is maximal monotone and time-independent (Lemma 2)" if c.kind == "separable" else
                 "rho is maximal monotone and time-independent (Lemma 2), or rho = N(S(t); .) with S(t) polyhedral "
                 "(12) (Lemma 4)")
    else:
        scope = ("rho = N(S; .) with S a nonempty polyhedron (Lemma 3) or N(S(t); .) with S(t) polyhedral (Lemma 4), "
                 "for well-posedness; for any other monotone rho the bound holds along every observer solution, whose "
                 "existence is then not asserted")
    return Proposition(
        f"{design}/(30)", f"Theorem 4 with Lemma {'2' if basic else '3'}: LMI (30){' with K = 0' if basic else ''}",
        f"{lmi}  For the Lur'e system (13) and a solution x with x(0) in dom(rho o H), the observer "
        f"({'17' if basic else '18'}) with gains {gains} has a unique solution from every admissible x_hat(0) and "
        f"{decay}, which gives (36) (Theorem 4).",
        (scope, _SOLUTIONS))


def _robust_bounded_range() -> Proposition:
    return Proposition(
        "observer-robust/bounded-range", "The extended observer's error under noise, rho of bounded range (beyond "
                                         "the paper)",
        "(A - LC, G, H - KC) is strictly passive with P, Q (LMI (30)), G has full column rank, D = 0, Q - 2 nu P >= 0 "
        "with nu = decay_rate_lower, gamma_v^2 I - L^T P L >= 0, (with a disturbance channel) gamma_d^2 I - Bd^T P Bd "
        ">= 0, kappa^2 I - K^T K >= 0, and every component of rho has a bounded range, with delta^2 at least the "
        "sum of their squared lengths (so |w - w_hat| <= delta for any two values of rho).  For the plant x' = A x + "
        "B u + G w + Bd d, y = C x + v, with v and d measurable and essentially bounded by v_max and d_max, along "
        "every solution of the plant and of the extended observer x_hat' = A x_hat + B u + G w_hat + L (y - C "
        "x_hat), w_hat in rho(H x_hat + K (y - C x_hat) + E u + F), e = x - x_hat satisfies ||e(t)||_P^2 <= "
        "exp(-nu t) ||e(0)||_P^2 + (g^2 / nu + 2 kappa delta v_max)(1 - exp(-nu t)) / nu with g = gamma_v v_max + "
        "gamma_d d_max (z - z_hat = (H - KC) e - K v leaves 2 v^T K^T (w - w_hat) <= 2 kappa delta |v| in "
        "d/dt e^T P e; a map of bounded range has full domain, so nothing jumps; proof line by line in "
        "theorems/noise_iss.py, 'The extended observer').",
        ("rho is maximal monotone and time-independent (shifted by E u(t) + F)",
         "the plant and the extended observer have locally AC solutions for the given u, v, d: existence with noise "
         "is assumed, not asserted", _SOLUTIONS))


def _robust(c, route: str = "basic") -> Proposition:
    if route == "bounded-range":
        return _robust_bounded_range()
    jumps = ("; at a jump of the LCS or the sweeping process both x and x_hat are P-projected onto the same set "
             "{x : H x + E u(t+) + F in S} (K = 0: the observer's constraint does not read y, so not v), and a "
             "projection is nonexpansive in ||.||_P, so a jump never raises ||e||_P" if c.kind == "polyhedral" else "")
    return Proposition(
        "observer-robust/(30)", "The basic observer's error under noise and disturbance (beyond the paper)",
        "(A - LC, G, H) is strictly passive with P, Q (LMI (30), K = 0), G has full column rank, Q - 2 nu P >= 0 with "
        "nu = decay_rate_lower, gamma_v^2 I - L^T P L >= 0 and (with a disturbance channel) gamma_d^2 I - Bd^T P Bd "
        ">= 0.  For the plant x' = A x + B u + G w + Bd d, y = C x + v, with v and d measurable and essentially "
        "bounded by v_max and d_max, along every solution of the plant and of the observer x_hat' = A x_hat + B u + "
        "G w_hat + L (y - C x_hat), e = x - x_hat satisfies ||e(t)||_P <= exp(-nu t) ||e(0+)||_P + (gamma_v v_max + "
        "gamma_d d_max)(1 - exp(-nu t))/nu (the monotone terms (w - w_hat)^T (z - z_hat) <= 0 drop out of "
        f"d/dt e^T P e; proof line by line in theorems/noise_iss.py){jumps}.",
        ("rho is monotone (time-independent, or the polyhedral N(S(u(t)); .) of (12))",
         "the plant and the observer have locally AC (pAC with jumps) solutions for the given u, v, d: existence "
         "with noise is the paper's Lemmas 2-4 with the input B u + L v, assumed here, not asserted",
         _SOLUTIONS))


def _observer_infeasible(design: str) -> Proposition:
    basic = design != "observer-extended"
    return Proposition(
        f"{design}/(30)-infeasible", "Farkas certificate: LMI (30) has no solution",
        f"No P = P^T > 0{'' if basic else ', K'} and L make (A - LC, G, H{'' if basic else ' - KC'}) strictly passive: "
        f"LMI (30){' with K = 0' if basic else ''} has no solution (D = 0, so (30) is the design's LMI).  The design "
        "procedure of Section 4 has no observer to offer for this system; this says nothing of observers "
        "designed otherwise.", ())


def _state_feedback(c) -> Proposition:
    return Proposition(
        "state-feedback/theorem6", "Theorem 6: state feedback u = M x with the triple (A + BM, G, H + EM)",
        "(A + BM, G, H + EM) is strictly passive with Px, Qx and G has full column rank.  With u = M x the loop is "
        "(52) with z = (H + E M) x + F (for a polyhedron S(u) = S(0) - E u: N = M E); it has a unique locally AC "
        "solution from every admissible x(0) and ||x(t)||_Px <= exp(-nu t) ||x(0)||_Px for every nu with "
        "Qx - 2 nu Px >= 0: globally exponentially stable (Definition 3, (53)).",
        _origin_assumption(c))


def _origin_assumption(c) -> tuple:
    """What the kernel cannot decide about the map (the origin admissible), as an assumption."""
    if c.origin_admissible() is not None:
        return ()
    return ("rho is maximal monotone with 0 in rho(F)",)


def _state_feedback_infeasible() -> Proposition:
    return Proposition(
        "state-feedback/theorem6-infeasible", "Farkas certificate: no M makes (A + BM, G, H + EM) strictly passive",
        "No Px = Px^T > 0 and M satisfy (A + BM)^T Px + Px (A + BM) < 0 and G^T Px = H + E M (equivalently, no "
        "X = X^T > 0 and Y with A X + X A^T + B Y + Y^T B^T < 0, H X + E Y = G^T): Theorem 6 has no state feedback "
        "to offer for this system.", ())


def _closed_loop_infeasible() -> Proposition:
    return Proposition(
        "closed-loop/infeasible", "Farkas certificate: no state feedback, hence no certificate of either loop route",
        "No Px = Px^T > 0 and M make (A + BM, G, H + EM) strictly passive (the state-feedback Farkas certificate).  "
        "Then no M, L, K and no storage certify the certainty-equivalence loop by either route: the separation route "
        "(Theorems 7-9) needs such a (Px, M) with E = 0, and a direct-route certificate (Pcl, Qcl > 0, G_cl^T Pcl = "
        "H_cl) would give one, Px = P11 / 2 with P11 the (x, x) block of Pcl (proof: theorems/direct_loop.py, "
        "'No direct loop without state feedback').  This says nothing of loops certified otherwise.", ())


def _closed_loop(c, route: str) -> Proposition:
    if route == "direct":
        return Proposition(
            "closed-loop/direct", "Theorem 6 applied to the certainty-equivalence loop (55), E M terms kept",
            "In xi = (x, e), e = x - x_hat, u = M x_hat, the loop of the plant and the observer with gains L, K is "
            "xi' = A_cl xi -+ G_cl (w, w_hat), (w, w_hat) in rho x rho(H_cl xi + (F, F)), with A_cl = [[A+BM, -BM], "
            "[0, A-LC]], G_cl = [[G, 0], [G, -G]], H_cl = [[H+EM, -EM], [H+EM, -(H-KC+EM)]] (E the constraint's input "
            "feedthrough, for a polyhedron the translation with N = M E; for E != 0 this is the state-dependent "
            "sweeping process (58) that Theorems 7-9 do not cover).  (A_cl, G_cl, H_cl) is strictly passive with "
            "Pcl, Qcl and G has full column rank, so by Theorem 6 (Lemma 1, Theorem 1) the loop has a unique locally "
            "AC solution from every admissible initial state and ||xi(t)||_Pcl <= exp(-nu t) ||xi(0)||_Pcl for every "
            "nu with Qcl - 2 nu Pcl >= 0 (proof: theorems/direct_loop.py).",
            _origin_assumption(c))
    if c.is_complementarity():
        return Proposition(
            "closed-loop/separation-lcs", "Theorem 9 with Theorem 7: separation principle for the LCS loop (59)",
            "(A + BM, G, H) and (A - LC, G, H - KC) are strictly passive with (Px, Qx), (Pe, Qe), G has full column "
            "rank, E = 0, F >= 0 and H_cl G_cl is a P-matrix: the loop (59) with u = M x_hat has a locally AC "
            "solution from every (x0, e0) with H_cl (x0, e0) + (F, F) >= 0 (Theorem 9), and with "
            "V = x^T Px x + beta e^T Pe e, dV/dt <= -xi^T Q_sep xi, Q_sep = [[Qx, Px B M], [(Px B M)^T, beta Qe]] > 0 "
            "(Theorem 7, derived in theorems/theorem7.py): globally exponentially stable, ||xi(t)||_W <= exp(-nu t) "
            "||xi(0)||_W for every nu with Q_sep - 2 nu W >= 0, W = diag(Px, beta Pe).", ())
    known = c.is_normal_cone() is not None
    return Proposition(
        "closed-loop/separation-lure", "Theorem 8 with Theorem 7: separation principle, basic observer, rho = N(S; .)",
        "(A + BM, G, H) and (A - LC, G, H) are strictly passive with (Px, Qx), (Pe, Qe), G has full column rank, "
        "the constraint does not depend on u (E = 0, N = 0), K = 0 and Pbar = Pbar^T > 0 satisfies Pbar G_cl = "
        "H_cl^T (57): the loop (54) with u = M x_hat has a unique locally AC solution from every initial state with "
        "H_cl (x0, e0) + (F, F) in dom(phi) (Theorem 8), and dV/dt <= -xi^T Q_sep xi with Q_sep > 0 (Theorem 7): "
        "globally exponentially stable, ||xi(t)||_W <= exp(-nu t) ||xi(0)||_W for every nu with Q_sep - 2 nu W >= 0, "
        "W = diag(Px, beta Pe).",
        () if known else ("rho = N(S; .) with S a polyhedron (12), N = 0, and 0 in rho(F) (Theorem 8)",))


NO_CLAIM = Proposition("none", "no exact claim",
                       "The file's status is infeasible-numerical (the solver found no certificate of either kind) or "
                       "not-applicable (the system is outside the design's theorem): nothing is proved.", ())


def proposition_for(design: str, kind: str, canonical, route: str = "") -> Proposition:
    """The proposition a certificate of ``design`` stands for.

    Parameters
    ----------
    design : str
        A design name.
    kind : {"certificate", "infeasibility", "none"}
        What the file claims.
    canonical : certificates.canonical.Canonical
        The system's canonical data (the propositions are stated on it, never on the file's spelling).
    route : str
        The closed loop's route ("separation", "direct"; "" for the others).

    Returns
    -------
    Proposition
    """
    if kind == "none":
        return NO_CLAIM
    if design == "observer-robust" and kind == "certificate":
        return _robust(canonical, route or "basic")
    if design.startswith("observer"):
        return _observer_infeasible(design) if kind == "infeasibility" else _observer(design, canonical)
    if design == "state-feedback":
        return _state_feedback_infeasible() if kind == "infeasibility" else _state_feedback(canonical)
    if kind == "infeasibility":
        return _closed_loop_infeasible()
    return _closed_loop(canonical, route or "separation")
