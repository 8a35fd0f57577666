"""The design registry: which proposition each certificate stands for, what it says, and that the kernel's
objects cannot be changed after the fact."""
import dataclasses

import pytest

from certificates import DESIGN_NAMES, DESIGNS, format_rational, proposition_for, verify_certificate

from certificates import exact
from certificates.canonical import canonical_of

from corpus import CORPUS, no_claim, separation_lure


def canon(form, mapping=None, e=0):
    """The canonical data of a one-multiplier system of ``form`` with the parsed ``mapping`` and E = e."""
    return canonical_of(form, 1, exact.matrix([[e]]), exact.zeros(1, 1), None, mapping)


SIGN = {"components": (("sign", (("amplitude", 1),)),)}

pytestmark = pytest.mark.kernel

EXPECTED = {   # corpus entry: (proposition key, words of its title, words of its statement, number of assumptions)
    "section6_basic": ("observer-basic/(30)", "Theorem 5 with Lemma 4", "K = 0", 1),
    "example1_extended": ("observer-extended/(30)", "Theorem 4 with Lemma 3", "observer (18) with gains L, K", 2),
    "remark5_feedthrough": ("observer-basic/(43)", "Remark 5", "gains L", 2),
    "example1_basic_infeasible": ("observer-basic/(30)-infeasible", "LMI (30) has no solution", "with K = 0", 0),
    "equality_infeasible_extended": ("observer-extended/(30)-infeasible", "Farkas", "K and L", 0),
    "state_feedback_with_E": ("state-feedback/theorem6", "Theorem 6", "(H + E M) x + F", 0),
    "no_state_feedback": ("state-feedback/theorem6-infeasible", "no M", "H X + E Y = G^T", 0),
    "separation_lcs": ("closed-loop/separation-lcs", "Theorem 9 with Theorem 7", "P-matrix", 0),
    "separation_lure": ("closed-loop/separation-lure", "Theorem 8 with Theorem 7", "(57)", 1),
    "direct_lcs": ("closed-loop/direct", "Theorem 6 applied to", "(58)", 0),   # the LCS map is data, F >= 0 a claim
    # the noise gains (beyond the paper): the route chooses the proposition, the basic one by default
    "section6_robust": ("observer-robust/(30)", "basic observer's error under noise", "LMI (30), K = 0", 3),
    "relay_robust_extended": ("observer-robust/bounded-range", "rho of bounded range", "kappa^2 I - K^T K >= 0", 3),
}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_each_certificate_stands_for_its_proposition(name):
    key, title, statement, n_assumptions = EXPECTED[name]
    prop = verify_certificate(CORPUS[name]()).proposition
    assert prop.key == key and title in prop.title and statement in prop.statement
    assert len(prop.assumptions) == n_assumptions


def test_lure_state_feedback_assumes_0_in_rho_of_F():
    c = CORPUS["state_feedback_with_E"]()
    c["system"]["form"] = "lure"
    c["system"].pop("F")
    prop = verify_certificate(c).proposition
    assert prop.assumptions == ("rho is maximal monotone with 0 in rho(F)",)


def test_lure_observers_name_their_well_posedness_lemma():
    basic = proposition_for("observer-basic", "certificate", canon("lure"))
    ext = proposition_for("observer-extended", "certificate", canon("lure"))
    assert "Lemma 2" in basic.title and "(17)" in basic.statement and "K = 0" in basic.statement
    assert "Lemma 3" in ext.title and "(18)" in ext.statement and "K = 0" not in ext.statement
    assert "Lemma 2" in basic.assumptions[0] and "Lemma 3" in ext.assumptions[0]
    lcs_ext = proposition_for("observer-extended", "certificate", canon("lcs"))
    assert "K = 0" not in lcs_ext.title and "gains L, K" in lcs_ext.statement
    assert "Lemma 4" in lcs_ext.title


def test_lure_observers_with_a_time_dependent_map_assume_existence():
    """w in rho(H x + E u(t) + F), E != 0, rho not a normal cone: neither (13) nor Theorem 1 covers the observer, so
    its existence is an assumption; the decay along solutions is what is claimed."""
    for design in ("observer-basic", "observer-extended"):
        prop = proposition_for(design, "certificate", canon("lure", SIGN, e=1))
        assert "unique" not in prop.statement and any("existence is assumed" in a for a in prop.assumptions)
        fixed = proposition_for(design, "certificate", canon("lure", SIGN, e=0))
        assert not any("existence is assumed" in a for a in fixed.assumptions)
    # the same E with the complementarity map is the LCS: Lemma 4 covers S(t) moving with u
    lcs = proposition_for("observer-basic", "certificate", canon("lure", {"components": (("complementarity", ()),)}, e=1))
    assert "Lemma 4" in lcs.title and "unique locally pAC solution" in lcs.statement


def test_no_claim_proposition():
    v = verify_certificate(no_claim())
    assert v.proposition.key == "none" and v.status == "no claim"
    assert proposition_for("closed-loop", "certificate", canon("lure")).key == "closed-loop/separation-lure"
    assert proposition_for("closed-loop", "certificate", canon("lcs"), "direct").key == "closed-loop/direct"


def test_registry_lists_every_design_once():
    assert DESIGN_NAMES == ("observer-basic", "observer-extended", "observer-robust", "state-feedback", "closed-loop")
    assert DESIGNS["closed-loop"].dual_kind == "state-feedback-farkas" and \
        DESIGNS["observer-basic"].dual_kind == "lmi30-farkas"


def test_closed_loop_infeasibility_is_the_state_feedback_farkas_certificate():
    from corpus import no_closed_loop
    v = verify_certificate(no_closed_loop())
    assert v.holds and v.status == "infeasible" and v.proposition.key == "closed-loop/infeasible"
    assert "P11 / 2" in v.proposition.statement
    bad = no_closed_loop()
    bad["dual"]["Y"] = [["-1", "0"]]       # <Y, G^T> = 0 still, but (H^T Y + Y^T H)/2 = -e1 e1^T != W1
    assert not verify_certificate(bad).holds


def test_kernel_objects_are_frozen():
    v = verify_certificate(separation_lure())
    for obj, field in ((v, "status"), (v.claims[0], "holds"), (v.proposition, "title"), (DESIGNS["closed-loop"], "name")):
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(obj, field, None)
    assert "_key" not in repr(v)


@pytest.mark.parametrize("stored, mismatch", [("verified", False), ("unverified", True), ("refuted", True)])
def test_stored_status_pairs_on_a_verified_certificate(stored, mismatch):
    c = separation_lure()
    c["status"] = stored
    v = verify_certificate(c)
    assert v.status == "verified" and (v.status_mismatch is not None) == mismatch
    assert v.to_json()["stored_status"] == stored


@pytest.mark.parametrize("stored, mismatch", [("verified", True), ("unverified", False), ("refuted", False)])
def test_stored_status_pairs_on_a_refuted_certificate(stored, mismatch):
    c = separation_lure()
    c["status"] = stored
    c["witness"]["Px"] = [["2"]]
    v = verify_certificate(c)
    assert v.status == "refuted" and (v.status_mismatch is not None) == mismatch


def test_format_rational_writes_integers_without_denominator():
    assert format_rational(3) == "3" and format_rational(-6) == "-6"
    from fractions import Fraction
    assert format_rational(Fraction(-4, 6)) == "-2/3"


def test_direct_route_assumption_depends_on_the_map():
    """Where the kernel decides 0 in S(0) (a polyhedron, the LCS included) it is a claim, not an assumption."""
    lcs = proposition_for("closed-loop", "certificate", canon("lcs"), "direct")
    lure = proposition_for("closed-loop", "certificate", canon("lure"), "direct")
    sign = proposition_for("closed-loop", "certificate", canon("lure", SIGN), "direct")
    assert lcs.assumptions == ()
    assert lure.assumptions == sign.assumptions == ("rho is maximal monotone with 0 in rho(F)",)


def test_observer_robust_states_its_own_proposition_and_jumps_only_for_polyhedra():
    """The robust certificate proves the envelope (N2), not the basic observer's bound; the jump sentence (P-projections
    onto one set) belongs to the polyhedral maps, where jumps exist."""
    from corpus import section6_robust
    v = verify_certificate(section6_robust())
    assert v.holds and v.proposition.key == "observer-robust/(30)" and "gamma_v v_max" in v.proposition.statement
    assert "nonexpansive" in v.proposition.statement                       # Section 6 is an LCS: polyhedral
    assert "nonexpansive" not in proposition_for("observer-robust", "certificate", canon("lure")).statement


@pytest.mark.parametrize("where", ["gamma_v", "gamma_d"])
def test_a_zero_gain_is_a_gain(where):
    """gamma = 0 proves the envelope when the channel is zero (L = 0, or Bd = 0): the claims are >= 0, not > 0."""
    from corpus import section6_robust
    c = section6_robust()
    if where == "gamma_v":
        # A - LC with L = 0 is A, not Hurwitz here: keep the witness, drop only what the channel claim reads
        c["witness"]["L"] = [["0"], ["0"]]
        c["witness"].pop("Q")
        c.pop("margins")
    else:
        c["system"]["Bd"] = [["0"], ["0"]]
    c["witness"][where] = "0"
    names = {cl.name: cl.holds for cl in verify_certificate(c).claims}
    claim = {"gamma_v": "gamma_v >= 0, gamma_v^2 I - L^T P L >= 0",
             "gamma_d": "gamma_d >= 0, gamma_d^2 I - Bd^T P Bd >= 0"}[where]
    assert names[claim] is True
