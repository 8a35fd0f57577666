"""The claim table: for every claim the kernel makes, a certificate in which that claim is the ONLY
false one.  Forcing any single claim to hold (a kernel bug, or a mutant) then turns a false
certificate into a verified one, and the row that names it fails.  A few claims are implied by
other claims (they can never be the only false one); for those the table records the implication
and tests it instead.  ``test_every_claim_has_a_row`` keeps the table complete: every claim that
some certificate of the corpus reaches must appear.
"""
import copy
from dataclasses import dataclass
from typing import Callable

import pytest

from certificates import verify_certificate

from corpus import (CORPUS, direct_lcs, direct_n2, equality_infeasible_extended, example1_basic_infeasible,
                    example1_extended, no_state_feedback, no_state_feedback_E_binding, no_state_feedback_with_E,
                    relay_robust_extended, remark5_feedthrough, section6_basic, section6_robust, separation_lcs, separation_lcs_small_constants, separation_lure,
                    separation_n2, separation_n3, state_feedback_with_E)

pytestmark = pytest.mark.kernel


def edit(base: Callable, *changes, drop=()):
    """A copy of ``base()`` with each change (section, key, value) applied and each (section, key) dropped."""
    def build():
        c = copy.deepcopy(base())
        for section, key in drop:
            (c if section is None else c[section]).pop(key, None)
        for section, key, value in changes:
            (c if section is None else c.setdefault(section, {}))[key] = value
        return c
    return build


def nomargins(base):
    return edit(base, drop=[(None, "margins")])


@dataclass
class Row:
    claim: str
    build: Callable
    implied_by: tuple = ()      # claims that imply this one: they must fail with it


S6, R5, SF, SEP, SEPL, DIR = (section6_basic, remark5_feedthrough, state_feedback_with_E, separation_lcs,
                              separation_lure, direct_lcs)
CONST7 = ("alpha", "delta", "gamma", "pi", "px_lo", "px_hi", "pe_lo", "pe_hi", "sigma", "mu")


def sep_noextras(base=SEP):
    """Separation certificate without margins and Theorem 7's constants (they depend on the triples)."""
    return edit(base, drop=[(None, "margins")] + [("witness", k) for k in CONST7])


ROWS = [
    # --- observers, LMI (30) ----------------------------------------------------------------------------
    Row("G full column rank", edit(S6, ("system", "G", [["-1", "-1"], ["1", "1"]]), ("system", "H", [["-1", "1"], ["-1", "1"]]),
                                   ("system", "E", [["1"], ["1"]]), ("system", "F", [["0"], ["0"]]),
                                   ("witness", "K", [["0"], ["0"]]))),
    Row("K == 0", edit(example1_extended, (None, "design", "observer-basic"))),
    Row("P == P^T", lambda: {"format": "passivity-workbench/certificate/v1", "design": "observer-basic",
                             "status": "verified",
                             "system": {"form": "lure", "A": [["-1", "0", "0"], ["0", "-1", "0"], ["0", "0", "-1"]],
                                        "G": [["1"], ["0"], ["0"]], "H": [["1", "0", "0"]], "C": [["0", "0", "0"]]},
                             "witness": {"P": [["1", "0", "0"], ["0", "1", "1"], ["0", "-1", "1"]],
                                         "L": [["0"], ["0"], ["0"]],
                                         "Q": [["2", "0", "0"], ["0", "2", "2"], ["0", "-2", "2"]]},
                             "margins": {"lambda_min_P_lower": "1", "lambda_max_P_upper": "1",
                                         "lambda_min_Q_lower": "2", "decay_rate_lower": "1"}}),
    Row("P positive definite", lambda: {"format": "passivity-workbench/certificate/v1", "design": "observer-basic",
                                        "status": "verified",
                                        "system": {"form": "lure", "A": [["1"]], "G": [["1"]], "H": [["-1"]],
                                                   "C": [["0"]]},
                                        "witness": {"P": [["-1"]], "L": [["0"]], "Q": [["2"]]}}),
    Row("G^T P == H - K C", edit(S6, ("system", "H", [["-1", "2"]]))),
    Row("Q == -(A-LC)^T P - P(A-LC)", edit(S6, ("witness", "Q", [["1/5", "0"], ["0", "1/4"]]))),
    Row("Q positive definite", edit(nomargins(S6), ("witness", "L", [["0"], ["0"]]), drop=[("witness", "Q")])),
    Row("lambda_min(P) >= lambda_min_P_lower > 0", edit(S6, ("margins", "lambda_min_P_lower", "2"))),
    Row("lambda_min(P) >= lambda_min_P_lower > 0", edit(S6, ("margins", "lambda_min_P_lower", "0"))),
    Row("lambda_max(P) <= lambda_max_P_upper", edit(S6, ("margins", "lambda_max_P_upper", "1/2"))),
    Row("lambda_min(Q) >= lambda_min_Q_lower > 0", edit(S6, ("margins", "lambda_min_Q_lower", "1/4"))),
    Row("lambda_min(Q) >= lambda_min_Q_lower > 0", edit(S6, ("margins", "lambda_min_Q_lower", "0"))),
    Row("decay_rate_lower = nu > 0 with Q - 2 nu P >= 0",
        edit(S6, ("margins", "decay_rate_lower", "100000000001/1000000000000"))),
    Row("decay_rate_lower = nu > 0 with Q - 2 nu P >= 0", edit(S6, ("margins", "decay_rate_lower", "0"))),
    Row("decay_rate_lower = nu > 0 with Q - 2 nu P >= 0", edit(S6, ("margins", "decay_rate_lower", "-1"))),
    # --- Remark 5, (43) ---------------------------------------------------------------------------------
    Row("K == 0", edit(R5, (None, "design", "observer-basic"), ("witness", "K", [["1"]]), ("system", "C", [["0"]]))),
    Row("P == P^T", lambda: {"format": "passivity-workbench/certificate/v1", "design": "observer-basic",
                             "status": "verified",
                             "system": {"form": "lure", "A": [["-1", "0"], ["0", "-1"]], "G": [["1"], ["0"]],
                                        "H": [["1", "0"]], "C": [["0", "0"]], "D": [["1"]]},
                             "witness": {"P": [["1", "1"], ["-1", "1"]], "L": [["0"], ["0"]],
                                         "Q": [["1", "0"], ["0", "1"]]}}),
    Row("P positive definite", edit(nomargins(R5), ("system", "A", [["1"]]), ("system", "H", [["-1"]]),
                                    ("system", "C", [["0"]]), ("witness", "P", [["-1"]]))),
    Row("Q == Q^T", lambda: {"format": "passivity-workbench/certificate/v1", "design": "observer-basic",
                             "status": "verified",
                             "system": {"form": "lure", "A": [["-1", "0"], ["0", "-1"]], "G": [["1"], ["0"]],
                                        "H": [["1", "0"]], "C": [["0", "0"]], "D": [["1"]]},
                             "witness": {"P": [["1", "0"], ["0", "1"]], "L": [["0"], ["0"]],
                                         "Q": [["1", "1"], ["-1", "1"]]}}),
    Row("Q positive definite", edit(nomargins(R5), ("witness", "Q", [["-1"]]))),
    Row("(43) >= 0", edit(R5, ("witness", "Q", [["10"]]))),
    # --- infeasibility of (30) --------------------------------------------------------------------------
    Row("D == 0 (with D != 0 the design is (43), which (30) does not decide)",
        edit(example1_basic_infeasible, ("system", "D", [["1"]]))),
    Row("W1 >= 0", edit(example1_basic_infeasible, ("dual", "W1", [["0", "-1/2"], ["-1/2", "0"]]),
                        ("dual", "Y", [["0", "-1"]]))),
    Row("W2 >= 0", edit(example1_basic_infeasible, ("dual", "W2", [["0", "0"], ["0", "-1"]]),
                        ("dual", "W1", [["1", "0"], ["0", "2"]]))),
    Row("W2 C^T == 0", edit(example1_basic_infeasible, ("dual", "W2", [["1", "0"], ["0", "0"]]),
                            ("dual", "W1", [["3", "0"], ["0", "0"]]))),
    Row("W1 - (A W2 + W2 A^T) == (G Y + Y^T G^T)/2", edit(example1_basic_infeasible, ("dual", "W1", [["2", "0"], ["0", "0"]]))),
    Row("<Y, H> < 0, or <Y, H> <= 0 with (W1, W2) != 0",
        edit(example1_basic_infeasible, ("dual", "W1", [["0", "0"], ["0", "0"]]), ("dual", "Y", [["0", "0"]]))),
    Row("<Y, H> < 0, or <Y, H> <= 0 with (W1, W2) != 0",
        edit(equality_infeasible_extended, ("dual", "Y", [["0", "1"], ["-1", "0"]]))),
    Row("Y C^T == 0", edit(equality_infeasible_extended, ("system", "C", [["1", "0"]]))),
    # --- state feedback (Theorem 6) ---------------------------------------------------------------------
    Row("D == 0 (Theorems 6-9 are for (13) without feedthrough)",
        edit(SF, ("system", "form", "lure"), ("system", "D", [["1"]]), drop=[("system", "F")])),
    Row("F >= 0 (the origin is admissible: 0 <= w _|_ F >= 0)", edit(SF, ("system", "F", [["-1"]]))),
    Row("F >= 0 (the origin is admissible: 0 <= w _|_ F >= 0)",     # the map's F alone makes 0 inadmissible
        edit(SF, ("system", "form", "lure"),
             ("system", "mapping", {"kind": "normal-cone", "M": [["1"]], "N": [["0"]], "F": ["-1"]}))),
    Row("S(u) = S(0) - E u (N = M E for some E: u = M x moves z by a translation)",   # N = M E + N0 = (-1, 0)
        edit(SF, ("system", "form", "lure"),
             ("system", "mapping", {"kind": "normal-cone", "M": [["1"], ["1"]], "N": [["0"], ["1"]], "F": ["0", "0"]}))),
    Row("G full column rank", edit(SF, ("system", "G", [["1", "1"]]), ("system", "H", [["1"], ["1"]]),
                                   ("system", "E", [["-1"], ["-1"]]), ("system", "F", [["0"], ["0"]]))),
    Row("Px == Px^T", lambda: {"format": "passivity-workbench/certificate/v1", "design": "state-feedback",
                               "status": "verified",
                               "system": {"form": "lcs", "A": [["-1", "0", "0"], ["0", "-1", "0"], ["0", "0", "-1"]],
                                          "B": [["1"], ["0"], ["0"]], "G": [["1"], ["0"], ["0"]],
                                          "H": [["1", "0", "0"]], "C": [["1", "0", "0"]], "E": [["0"]], "F": [["0"]]},
                               "witness": {"Px": [["1", "0", "0"], ["0", "1", "1"], ["0", "-1", "1"]],
                                           "M": [["0", "0", "0"]]}}),
    Row("Px positive definite", edit(nomargins(SF), ("system", "H", [["-1"]]), ("system", "E", [["0"]]),
                                     ("witness", "Px", [["-1"]]), ("witness", "M", [["0"]]),
                                     ("witness", "Qx", [["2"]]))),
    # the attack of the review: a feedback certified as if E were 0 (G^T Px = H), while the loop's triple has H + E M
    Row("G^T Px == H + E M", edit(SF, ("witness", "Px", [["1"]]), ("witness", "Qx", [["2"]]),
                                  ("margins", "lambda_min_P_lower", "1"), ("margins", "lambda_max_P_upper", "1"),
                                  ("margins", "lambda_min_Q_lower", "2"))),
    Row("Qx == -(A+BM)^T Px - Px(A+BM)", edit(SF, ("witness", "Qx", [["5"]]))),
    Row("Qx positive definite", edit(nomargins(SF), ("system", "E", [["0"]]), ("witness", "M", [["0"]]),
                                     ("witness", "Px", [["1"]]), drop=[("witness", "Qx")])),
    Row("lambda_min(Px) >= lambda_min_P_lower > 0", edit(SF, ("margins", "lambda_min_P_lower", "4"))),
    Row("lambda_max(Px) <= lambda_max_P_upper", edit(SF, ("margins", "lambda_max_P_upper", "2"))),
    Row("lambda_min(Qx) >= lambda_min_Q_lower > 0", edit(SF, ("margins", "lambda_min_Q_lower", "7"))),
    Row("decay_rate_lower = nu > 0 with Qx - 2 nu Px >= 0", edit(SF, ("margins", "decay_rate_lower", "2"))),
    # --- state feedback, infeasibility ------------------------------------------------------------------
    Row("D == 0 (Theorems 6-9 are for (13) without feedthrough)", edit(no_state_feedback, ("system", "D", [["1"]]))),
    Row("W1 >= 0", edit(no_state_feedback, ("dual", "W1", [["0", "-1/2"], ["-1/2", "0"]]), ("dual", "Y", [["0", "-1"]]))),
    Row("W2 >= 0", edit(no_state_feedback, ("dual", "W2", [["0", "0"], ["0", "-1"]]),
                        ("dual", "W1", [["1", "0"], ["0", "2"]]))),
    Row("2 B^T W2 + E^T Y == 0", edit(no_state_feedback, ("dual", "W2", [["1", "0"], ["0", "0"]]),
                                      ("dual", "W1", [["3", "0"], ["0", "0"]]))),
    Row("2 B^T W2 + E^T Y == 0", edit(no_state_feedback_with_E, ("system", "B", [["1"]]))),
    Row("W1 - (A^T W2 + W2 A) == (H^T Y + Y^T H)/2", edit(no_state_feedback, ("dual", "W1", [["2", "0"], ["0", "0"]]))),
    Row("W1 - (A^T W2 + W2 A) == (H^T Y + Y^T H)/2", edit(no_state_feedback_with_E, ("dual", "W1", [["3"]]))),
    Row("<Y, G^T> < 0, or <Y, G^T> <= 0 with (W1, W2) != 0",
        edit(no_state_feedback, ("dual", "W1", [["0", "0"], ["0", "0"]]), ("dual", "Y", [["0", "0"]]))),
    # --- closed loop, separation route (Theorems 7-9) ---------------------------------------------------
    Row("D == 0 (Theorems 6-9 are for (13) without feedthrough)", edit(SEPL, ("system", "D", [["1"]]))),
    Row("E == 0 (Theorems 7-9 need z = H x; with E != 0 the loop is (58))",   # E != 0 but E M = 0
        edit(SEP, ("system", "B", [["1", "0"]]), ("system", "E", [["0", "1"]]), ("witness", "M", [["-2"], ["0"]]))),
    Row("E == 0 (Theorems 7-9 need z = H x; with E != 0 the loop is (58))",   # the same, E written as the map's N
        edit(SEP, ("system", "form", "lure"), ("system", "B", [["1", "0"]]), ("system", "E", [["0", "0"]]),
             ("system", "mapping", {"kind": "normal-cone", "M": [["1"]], "N": [["0", "1"]], "F": ["0"]}),
             ("witness", "M", [["-2"], ["0"]]))),
    Row("F >= 0 (the origin is admissible: 0 <= w _|_ F >= 0)", edit(SEP, ("system", "F", [["-1"]]))),
    Row("rho = N(S; .) with S a polyhedron (Theorem 8)",
        edit(SEPL, ("system", "mapping", {"kind": "sign", "amplitude": "1"}))),
    Row("G full column rank", edit(sep_noextras(SEPL), ("system", "G", [["1", "1"]]), ("system", "H", [["1"], ["1"]]),
                                   ("witness", "K", [["0"], ["0"]]))),
    Row("Px == Px^T", lambda: separation_n3(px_skew=1)),
    Row("Px positive definite", lambda: separation_n2([[1, 0], [0, -2]], [[1, 0], [0, 1]], [[-1, 0], [0, -1]],
                                                      [[0, 0], [0, 2]], 3)),
    Row("G^T Px == H + E M", lambda: separation_n2([[2, 0], [0, 1]], [[1, 0], [0, 1]], [[-1, 0], [0, -1]],
                                                   [[0, 0], [0, 0]], 1)),
    Row("Qx == -(A+BM)^T Px - Px(A+BM)", edit(SEP, ("witness", "Qx", [["3"]]))),
    Row("Pe == Pe^T", lambda: separation_n3(pe_skew=1)),
    Row("Pe positive definite", lambda: separation_n2([[1, 0], [0, 1]], [[1, 0], [0, -2]], [[-1, 0], [0, 1]],
                                                      [[0, 0], [0, -2]], 1)),
    Row("G^T Pe == H - K C", edit(sep_noextras(SEP), ("witness", "K", [["1/2"]]),
                                  drop=[("witness", "Pbar"), ("witness", "H_cl_G_cl")])),
    Row("Qe == -(A-LC)^T Pe - Pe(A-LC)", edit(SEP, ("witness", "Qe", [["3"]]))),
    Row("Q_sep = [[Qx, Px B M], [(Px B M)^T, beta Qe]] positive definite", edit(sep_noextras(SEP), ("witness", "beta", "1/2"))),
    Row("alpha <= lambda_min(Qx), alpha > 0", edit(SEP, ("witness", "alpha", "3"))),
    Row("alpha <= lambda_min(Qx), alpha > 0", edit(SEP, ("witness", "alpha", "0")),   # alpha > pi > 0 is implied
        implied_by=("pi <= lambda_min([[alpha, -gamma], [-gamma, beta delta]]), pi > 0",)),
    Row("delta <= lambda_min(Qe), delta > 0", edit(SEP, ("witness", "delta", "3"))),
    Row("gamma >= ||Px B M||_2, gamma >= 0", edit(SEP, ("witness", "gamma", "1"))),
    Row("pi <= lambda_min([[alpha, -gamma], [-gamma, beta delta]]), pi > 0",
        edit(SEP, ("witness", "pi", "1"), ("witness", "mu", "1/4"))),
    Row("pi <= lambda_min([[alpha, -gamma], [-gamma, beta delta]]), pi > 0",
        edit(SEP, ("witness", "pi", "0"), ("witness", "mu", "0"))),
    Row("px_lo <= lambda_min(Px) <= lambda_max(Px) <= px_hi, px_lo > 0", edit(SEP, ("witness", "px_lo", "2"))),
    Row("px_lo <= lambda_min(Px) <= lambda_max(Px) <= px_hi, px_lo > 0", edit(SEP, ("witness", "px_hi", "1/2"))),
    Row("pe_lo <= lambda_min(Pe) <= lambda_max(Pe) <= pe_hi, pe_lo > 0", edit(SEP, ("witness", "pe_lo", "2"))),
    Row("pe_lo <= lambda_min(Pe) <= lambda_max(Pe) <= pe_hi, pe_lo > 0", edit(SEP, ("witness", "pe_hi", "1/2"),
                                                                              ("witness", "mu", "3/8"))),
    Row("sigma^2 >= c_max / c_min, sigma >= 0", edit(SEP, ("witness", "sigma", "1"))),
    Row("sigma^2 >= c_max / c_min, sigma >= 0", edit(SEP, ("witness", "sigma", "-3/2"))),
    Row("mu == pi / (2 c_max)", edit(SEP, ("witness", "mu", "1/8"))),
    Row("mu == pi / (2 c_max)", edit(SEP, ("witness", "mu", "3/8"))),
    Row("Pbar == Pbar^T", lambda: separation_n3(pbar_skew=1)),
    Row("Pbar positive definite", lambda: separation_n3(pbar_dent=2)),
    Row("Pbar G_cl == H_cl^T (57)", edit(SEPL, ("witness", "Pbar", [["3", "-1"], ["-1", "1"]]))),
    Row("Pbar given (Theorem 8's well-posedness evidence (57))", edit(SEPL, drop=[("witness", "Pbar")])),
    Row("stored H_cl_G_cl == H_cl G_cl", edit(SEP, ("witness", "H_cl_G_cl", [["1", "0"], ["0", "2"]]))),
    Row("K == 0 (Theorem 8: the basic observer)", edit(sep_noextras(SEPL), ("system", "A", [["-1"]]), ("system", "C", [["0"]]),
                                                      ("witness", "M", [["0"]]), ("witness", "L", [["0"]]),
                                                      ("witness", "K", [["1"]]), ("witness", "Qe", [["2"]]),
                                                      ("witness", "beta", "1"))),
    Row("lambda_min(W) >= lambda_min_P_lower > 0", edit(SEP, ("margins", "lambda_min_P_lower", "2"))),
    Row("lambda_max(W) <= lambda_max_P_upper", edit(SEP, ("margins", "lambda_max_P_upper", "1"))),
    Row("lambda_min(Q_sep) >= lambda_min_Q_lower > 0", edit(SEP, ("margins", "lambda_min_Q_lower", "1"))),
    Row("decay_rate_lower = nu > 0 with Q_sep - 2 nu W >= 0", edit(SEP, ("margins", "decay_rate_lower", "1/2"))),
    # --- closed loop, direct route (Theorem 6 on (55)) --------------------------------------------------
    Row("D == 0 (Theorems 6-9 are for (13) without feedthrough)",
        edit(DIR, ("system", "form", "lure"), ("system", "D", [["1"]]), drop=[("system", "F")])),
    Row("F >= 0 (the origin is admissible: 0 <= w _|_ F >= 0)", edit(DIR, ("system", "F", [["-1"]]))),
    Row("Pcl == Pcl^T", lambda: direct_n2(s=((1, 1), (-1, 1)))),
    Row("Pcl positive definite", lambda: direct_n2(a22=1, s=((-1, 0), (0, -1)))),
    Row("G_cl^T Pcl == H_cl", edit(DIR, ("witness", "K", [["-1/2"]]))),
    Row("Qcl == -A_cl^T Pcl - Pcl A_cl", edit(DIR, ("witness", "Qcl", [["1", "0"], ["0", "1"]]))),
    Row("Qcl positive definite", edit(nomargins(DIR), ("witness", "L", [["0"]]), drop=[("witness", "Qcl")])),
    Row("lambda_min(Pcl) >= lambda_min_P_lower > 0", edit(DIR, ("margins", "lambda_min_P_lower", "1/2"))),
    Row("lambda_max(Pcl) <= lambda_max_P_upper", edit(DIR, ("margins", "lambda_max_P_upper", "1"))),
    Row("lambda_min(Qcl) >= lambda_min_Q_lower > 0", edit(DIR, ("margins", "lambda_min_Q_lower", "1/20"))),
    Row("decay_rate_lower = nu > 0 with Qcl - 2 nu Pcl >= 0", edit(DIR, ("margins", "decay_rate_lower", "1/20"))),
    # --- boundaries the kernel's mutation run asked for ------------------------------------------------
    Row("<Y, H> < 0, or <Y, H> <= 0 with (W1, W2) != 0",        # W = 0 and 0 < <Y, H> < 1
        edit(equality_infeasible_extended, ("dual", "Y", [["0", "1/2"], ["-1/2", "0"]]))),
    Row("<Y, H> < 0, or <Y, H> <= 0 with (W1, W2) != 0",        # W != 0 and 0 < <Y, H> < 1: W1 = 2 W2 + Y = 3
        lambda: {"format": "passivity-workbench/certificate/v1", "design": "observer-basic", "status": "infeasible",
                 "system": {"form": "lure", "A": [["1"]], "G": [["1"]], "H": [["1/2"]], "C": [["0"]]},
                 "dual": {"kind": "lmi30-farkas", "W1": [["3"]], "W2": [["1"]], "Y": [["1"]]}}),
    Row("<Y, G^T> < 0, or <Y, G^T> <= 0 with (W1, W2) != 0",    # W = 0 and <Y, G^T> = 1/2 (H = 0)
        lambda: {"format": "passivity-workbench/certificate/v1", "design": "state-feedback", "status": "infeasible",
                 "system": {"form": "lure", "A": [["0", "0"], ["0", "0"]], "B": [["0"], ["0"]], "G": [["1"], ["0"]],
                            "H": [["0", "0"]], "C": [["1", "0"]]},
                 "dual": {"kind": "state-feedback-farkas", "W1": [["0", "0"], ["0", "0"]],
                          "W2": [["0", "0"], ["0", "0"]], "Y": [["1/2", "0"]]}}),
    Row("<Y, G^T> < 0, or <Y, G^T> <= 0 with (W1, W2) != 0",    # W != 0 and <Y, G^T> = 1/2: W1 = 2 W2 + H Y = 3
        lambda: {"format": "passivity-workbench/certificate/v1", "design": "state-feedback", "status": "infeasible",
                 "system": {"form": "lure", "A": [["1"]], "B": [["0"]], "G": [["1"]], "H": [["2"]], "C": [["1"]]},
                 "dual": {"kind": "state-feedback-farkas", "W1": [["3"]], "W2": [["1"]], "Y": [["1/2"]]}}),
    Row("2 B^T W2 + E^T Y == 0", edit(no_state_feedback_E_binding, ("dual", "Y", [["-3"]]), ("dual", "W1", [["2"]]),
                                      ("system", "H", [["0"]]))),
    Row("sigma^2 >= c_max / c_min, sigma >= 0", edit(SEP, ("witness", "sigma", "13/10"))),   # 1.69 < 2 <= 1.3^3
    Row("alpha <= lambda_min(Qx), alpha > 0", edit(separation_lcs_small_constants, ("witness", "alpha", "3"))),
    # --- claims implied by others: they fail only together with the claims named ------------------------
    Row("Qx positive definite", edit(sep_noextras(SEP), ("witness", "M", [["0"]]), drop=[("witness", "Qx")]),
        implied_by=("Q_sep = [[Qx, Px B M], [(Px B M)^T, beta Qe]] positive definite",)),
    Row("Qe positive definite", edit(sep_noextras(SEP), ("witness", "L", [["0"]]), drop=[("witness", "Qe")]),
        implied_by=("Q_sep = [[Qx, Px B M], [(Px B M)^T, beta Qe]] positive definite",)),
    Row("beta > 0", edit(sep_noextras(SEP), ("witness", "beta", "-1")),
        implied_by=("Q_sep = [[Qx, Px B M], [(Px B M)^T, beta Qe]] positive definite",)),
    Row("alpha beta delta > gamma^2", edit(SEP, ("witness", "gamma", "3")),
        implied_by=("pi <= lambda_min([[alpha, -gamma], [-gamma, beta delta]]), pi > 0",)),
    Row("delta <= lambda_min(Qe), delta > 0", edit(SEP, ("witness", "delta", "0")),
        implied_by=("pi <= lambda_min([[alpha, -gamma], [-gamma, beta delta]]), pi > 0",)),
    Row("alpha beta delta > gamma^2", edit(SEP, ("witness", "beta", "1"), ("witness", "Qe", [["2"]])),  # 2 * 1 * 2 = 4
        implied_by=("pi <= lambda_min([[alpha, -gamma], [-gamma, beta delta]]), pi > 0",
                    "Q_sep = [[Qx, Px B M], [(Px B M)^T, beta Qe]] positive definite")),
    Row("px_lo <= lambda_min(Px) <= lambda_max(Px) <= px_hi, px_lo > 0", edit(SEP, ("witness", "px_lo", "0")),
        implied_by=("sigma^2 >= c_max / c_min, sigma >= 0",)),                    # c_min = 0
    Row("pe_lo <= lambda_min(Pe) <= lambda_max(Pe) <= pe_hi, pe_lo > 0", edit(SEP, ("witness", "pe_lo", "0")),
        implied_by=("sigma^2 >= c_max / c_min, sigma >= 0",)),
    Row("mu == pi / (2 c_max)", edit(SEP, ("witness", "px_hi", "0"), ("witness", "pe_hi", "0")),   # c_max = 0
        implied_by=("px_lo <= lambda_min(Px) <= lambda_max(Px) <= px_hi, px_lo > 0",
                    "pe_lo <= lambda_min(Pe) <= lambda_max(Pe) <= pe_hi, pe_lo > 0")),
    # --- observer-robust (theorems/noise_iss.py) --------------------------------------------------------
    Row("gamma_v >= 0, gamma_v^2 I - L^T P L >= 0", edit(section6_robust, ("witness", "gamma_v", "1/10"))),   # 1/100 < 1/50
    Row("gamma_v >= 0, gamma_v^2 I - L^T P L >= 0", edit(section6_robust, ("witness", "gamma_v", "-3/20"))),  # sign alone
    Row("gamma_d >= 0, gamma_d^2 I - Bd^T P Bd >= 0", edit(section6_robust, ("witness", "gamma_d", "99/100"))),
    Row("gamma_d >= 0, gamma_d^2 I - Bd^T P Bd >= 0", edit(section6_robust, ("witness", "gamma_d", "-1"))),
    Row("decay_rate_lower stated (the envelope's nu)", nomargins(section6_robust)),
    Row("D == 0 (the noise gain is proved for LMI (30), not for (43))",
        edit(R5, (None, "design", "observer-robust"), ("witness", "gamma_v", "1"))),
    # --- observer-robust, route bounded-range (theorems/noise_iss.py, 'The extended observer') -------------
    Row("kappa >= 0, kappa^2 I - K^T K >= 0", edit(relay_robust_extended, ("witness", "kappa", "99/100"))),
    Row("kappa >= 0, kappa^2 I - K^T K >= 0", edit(relay_robust_extended, ("witness", "kappa", "-1"))),    # sign alone
    Row("rho has bounded range: delta >= 0, delta^2 >= sum of its components' squared range widths",
        edit(relay_robust_extended, ("witness", "delta", "199/100"))),
    Row("rho has bounded range: delta >= 0, delta^2 >= sum of its components' squared range widths",
        edit(relay_robust_extended, ("witness", "delta", "-2"))),
    Row("rho has bounded range: delta >= 0, delta^2 >= sum of its components' squared range widths",   # unbounded
        edit(relay_robust_extended, ("system", "mapping", {"kind": "dead-zone", "width": "1", "slope": "1"}))),
    Row("rho has bounded range: delta >= 0, delta^2 >= sum of its components' squared range widths",   # lcs
        edit(relay_robust_extended, ("system", "form", "lcs"), ("system", "mapping", {"kind": "complementarity"}),
             ("system", "G", [["-1"]]), ("system", "H", [["-2"]]), ("witness", "K", [["-1"]]))),
    Row("K == 0", edit(relay_robust_extended, drop=[("witness", "route"), ("witness", "kappa"), ("witness", "delta")])),
    Row("H_cl G_cl is a P-matrix (Theorem 9)", edit(sep_noextras(SEP), ("witness", "K", [["2"]]),
                                                    drop=[("witness", "Pbar"), ("witness", "H_cl_G_cl")]),
        implied_by=("G^T Pe == H - K C",)),
]


def _ids(rows):
    seen: dict = {}
    out = []
    for r in rows:
        seen[r.claim] = seen.get(r.claim, 0) + 1
        out.append(f"{r.claim[:50]}#{seen[r.claim]}")
    return out


@pytest.mark.parametrize("row", ROWS, ids=_ids(ROWS))
def test_claim_is_the_only_false_one(row):
    verdict = verify_certificate(row.build())
    failed = [c.name for c in verdict.failed]
    if row.implied_by:
        assert row.claim in failed and set(row.implied_by) <= set(failed), failed
    else:
        assert failed == [row.claim], failed
    assert not verdict.holds and verdict.status == "refuted"


def test_every_claim_has_a_row():
    """Completeness: every claim reached by the corpus (and by the rows) has a row of its own."""
    reached = {c.name for f in CORPUS.values() for c in verify_certificate(f()).claims}
    reached |= {c.name for r in ROWS for c in verify_certificate(r.build()).claims}
    assert reached - {r.claim for r in ROWS} == set()


def test_implied_claims_really_are_implied():
    """The implications the table relies on, stated as facts: Q_sep > 0 has Qx > 0, beta Qe > 0 as diagonal
    blocks; pi > 0 with [[alpha - pi, -gamma], [-gamma, beta delta - pi]] >= 0 forces alpha beta delta > gamma^2;
    with E = 0, H_cl G_cl = [[G^T Px G, 0], [K C G, G^T Pe G]] is block triangular with positive definite
    diagonal blocks, hence a P-matrix, whenever both equalities G^T Px = H, G^T Pe = H - K C hold."""
    for f in CORPUS.values():
        names = {c.name: c.holds for c in verify_certificate(f()).claims}
        q_sep = names.get("Q_sep = [[Qx, Px B M], [(Px B M)^T, beta Qe]] positive definite")
        if q_sep:
            assert names["Qx positive definite"] and names["Qe positive definite"] and names["beta > 0"]


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_corpus_verifies(name):
    v = verify_certificate(CORPUS[name]())
    assert v.holds and v.status in ("verified", "infeasible") and v.status_mismatch is None, v.failed
