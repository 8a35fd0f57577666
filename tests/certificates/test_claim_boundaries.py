"""Claims at their own boundaries, asked of the claim itself (not of the verdict): the kernel's mutation run found
claims whose boundary no certificate of the claim table reached, because another claim already failed there.
Each test here pins one claim's value where only that claim's own test decides it."""
import copy

import pytest

from certificates import proposition_for, verify_certificate
from certificates.canonical import canonical_of
from certificates import exact

from corpus import no_state_feedback_E_binding, separation_lcs

pytestmark = pytest.mark.kernel


def claims(cert) -> dict:
    return {c.name: c.holds for c in verify_certificate(cert).claims}


SIGMA = "sigma^2 >= c_max / c_min, sigma >= 0"
BETA = "beta > 0"
S_OF_U = "S(u) = S(0) - E u (N = M E for some E: u = M x moves z by a translation)"
BTW = "2 B^T W2 + E^T Y == 0"


def _sep(**witness):
    c = separation_lcs()
    c["witness"].update(witness)
    return c


def test_sigma_claim_is_about_sigma_alone():
    """With bounds that other claims refute, the sigma claim still reads sigma >= 0 and sigma^2 >= c_max / c_min:
    c_max / c_min = 1/8 is met by sigma = 1/2 (sigma >= 1 would not be), and c_max = 0 by sigma = 0."""
    assert claims(_sep(px_lo="1", px_hi="1/8", pe_lo="1", pe_hi="1/16", sigma="1/2"))[SIGMA] is True
    assert claims(_sep(px_lo="1", px_hi="0", pe_lo="1", pe_hi="0", sigma="0"))[SIGMA] is True
    assert claims(_sep(px_lo="1", px_hi="1/8", pe_lo="1", pe_hi="1/16", sigma="-1/2"))[SIGMA] is False


def test_beta_zero_is_not_positive():
    c = _sep(beta="0")
    assert claims(c)[BETA] is False and claims(_sep(beta="1/1000"))[BETA] is True


def _mapped(mapping, plant_e=None):
    """no_state_feedback_E_binding (A = B = G = 1, H = 0, E = 1) in the lure form, E in the map's N."""
    c = copy.deepcopy(no_state_feedback_E_binding())
    c["system"]["form"] = "lure"
    c["system"].pop("F")
    c["system"].pop("E")
    if plant_e is not None:
        c["system"]["E"] = plant_e
    c["system"]["mapping"] = mapping
    return c


def test_state_feedback_farkas_uses_the_canonical_E_when_the_map_holds_it():
    """N = M E with M = 1, N = 1: the canonical E is 1 (the plant has none), and 2 B^T W2 + E^T Y = 2 - 2 = 0."""
    v = verify_certificate(_mapped({"kind": "normal-cone", "M": [["1"]], "N": [["1"]], "F": ["0"]}))
    assert v.holds and v.status == "infeasible"
    names = {c.name: c.holds for c in v.claims}
    assert names[S_OF_U] is True and names[BTW] is True


def test_state_feedback_farkas_refuses_a_map_that_u_does_not_translate():
    """Plant E = 1 with the map's N = (0, 1) on M = (1, 1): N_canonical = (1, 2) is not M E for any E, so the
    claim S(u) = S(0) - E u fails, and it alone (2 B^T W2 + E^T Y uses the plant's E = 1 and holds)."""
    v = verify_certificate(_mapped({"kind": "normal-cone", "M": [["1"], ["1"]], "N": [["0"], ["1"]], "F": ["0", "0"]},
                                   plant_e=[["1"]]))
    assert [c.name for c in v.failed] == [S_OF_U]


def test_basic_observer_scope_names_lemma_4_only_where_a_polyhedron_is_possible():
    sign = canonical_of("lure", 1, None, exact.zeros(1, 1), None, {"components": (("sign", (("amplitude", 1),)),)})
    unspecified = canonical_of("lure", 1, None, exact.zeros(1, 1), None, None)
    separable = proposition_for("observer-basic", "certificate", sign)
    general = proposition_for("observer-basic", "certificate", unspecified)
    assert "Lemma 2" in separable.assumptions[0] and "Lemma 4" not in separable.assumptions[0]
    assert "Lemma 4" in general.assumptions[0]
