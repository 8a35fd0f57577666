"""The kernel on the paper's own witnesses, boundary pairs, and mutated certificates."""
import copy
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import given, strategies as st

from certificates import CertificateFormatError, format_rational, read_certificate, verify_certificate

pytestmark = pytest.mark.kernel
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _load(name):
    return read_certificate(EXAMPLES / name)


def test_section6_paper_witness_verifies():
    """Section 6: L = (0.1, 0.1)^T, P = I, Q = 0.2 I, decay rate 1/10 (paper, Section 6)."""
    v = verify_certificate(_load("section6.paper-witness.cert.json"))
    assert v.holds, v.failed


@pytest.mark.example1
def test_example1_paper_extended_witness_verifies():
    """Example 1: L = (2, 0)^T, K = -1, P = [[1, 1], [1, 2]] (paper (20))."""
    v = verify_certificate(_load("example1.paper-witness.cert.json"))
    assert v.holds, v.failed


@pytest.mark.example1
def test_example1_paper_witness_is_not_a_basic_observer():
    cert = _load("example1.paper-witness.cert.json")
    cert["design"] = "observer-basic"
    v = verify_certificate(cert)
    assert {c.name for c in v.failed} == {"K == 0"}


@pytest.mark.parametrize("key, edge", [("lambda_min_Q_lower", "1/5"), ("lambda_min_P_lower", "1"),
                                       ("lambda_max_P_upper", "1")])
def test_margin_boundary_pairs(key, edge):
    """On the edge the margin holds; one rational step past it, it does not."""
    step = Fraction(1, 10 ** 12)
    cert = _load("section6.paper-witness.cert.json")
    cert["margins"].pop("decay_rate_lower")
    cert["margins"][key] = edge
    assert verify_certificate(cert).holds
    past = Fraction(edge) + (-step if key == "lambda_max_P_upper" else step)
    cert["margins"][key] = format_rational(past)
    assert [c.name for c in verify_certificate(cert).failed] and not verify_certificate(cert).holds


def test_decay_rate_is_the_p_norm_rate_boundary_pair():
    """Contract v1.1: decay_rate_lower = nu is proved by Q - 2 nu P >= 0.  Section 6: Q = P / 5, so nu = 1/10
    is on the edge (Q - 2 nu P = 0) and verifies; one rational step past it fails."""
    cert = _load("section6.paper-witness.cert.json")
    assert verify_certificate(cert).holds
    cert["margins"]["decay_rate_lower"] = format_rational(Fraction(1, 10) + Fraction(1, 10 ** 12))
    assert [c.name for c in verify_certificate(cert).failed] == ["decay_rate_lower = nu > 0 with Q - 2 nu P >= 0"]


def test_stored_claims_are_not_trusted():
    cert = _load("section6.paper-witness.cert.json")
    cert["witness"]["L"] = [["0"], ["0"]]
    cert["claims"] = [{"name": "Q positive definite", "holds": True}]
    v = verify_certificate(cert)
    assert "Q == -(A-LC)^T P - P(A-LC)" in {c.name for c in v.failed}


@given(st.sampled_from(["P", "L", "Q"]), st.data(),
       st.fractions(min_value=Fraction(-1, 10), max_value=Fraction(1, 10)).filter(lambda q: q != 0))
def test_single_entry_mutations_are_caught_or_harmless(key, data, delta):
    """Changing one witness entry by a small rational either keeps every claim or names the false one."""
    cert = _load("section6.paper-witness.cert.json")
    rows = cert["witness"][key]
    i = data.draw(st.integers(0, len(rows) - 1))
    j = data.draw(st.integers(0, len(rows[0]) - 1))
    mutated = copy.deepcopy(cert)
    mutated["witness"][key][i][j] = format_rational(Fraction(rows[i][j]) + delta)
    v = verify_certificate(mutated)
    assert v.claims
    assert not v.holds and v.failed     # every entry of this witness is pinned by some claim
    assert all(isinstance(c.name, str) and c.name for c in v.failed)


@pytest.mark.parametrize("mutate, where", [
    (lambda c: c.update(format="other/v0"), "format"),
    (lambda c: c.update(design="nope"), "design"),
    (lambda c: c["witness"].pop("P"), "witness.P: missing"),
    (lambda c: c["witness"].update(P=[["1", "0"]]), "witness.P: 1 rows"),
    (lambda c: c["witness"]["L"][0].__setitem__(0, "__import__('os')"), "witness.L"),
    (lambda c: c["system"].update(A=[["1", "2", "3"]]), "system.A"),
    (lambda c: c["margins"].update(decay_rate_lower="abc"), "margins.decay_rate_lower"),
])
def test_malformed_certificates_name_the_key(mutate, where):
    cert = _load("section6.paper-witness.cert.json")
    mutate(cert)
    with pytest.raises(CertificateFormatError, match=where.replace("(", r"\(").replace(")", r"\)")):
        verify_certificate(cert)


def test_nan_in_a_file_is_rejected(tmp_path):
    f = tmp_path / "c.json"
    text = (EXAMPLES / "section6.paper-witness.cert.json").read_text().replace('"1/10"]', 'NaN]', 1)
    f.write_text(text)
    with pytest.raises(CertificateFormatError):
        verify_certificate(read_certificate(f))


@pytest.mark.example1
def test_example1_basic_infeasibility_certificate():
    """P_11 is forced to 0 by G^T P = H (paper, Example 1): W1 = e1 e1^T, Y = (1, 0)."""
    cert = {"format": "passivity-workbench/certificate/v1", "design": "observer-basic", "status": "infeasible",
            "system": {"form": "lure", "A": [[1, 0], [0, -1]], "G": [[1], [0]], "H": [[0, 1]], "C": [[1, 0]]},
            "dual": {"kind": "lmi30-farkas", "W1": [[1, 0], [0, 0]], "W2": [[0, 0], [0, 0]], "Y": [[1, 0]]}}
    assert verify_certificate(cert).holds
    bad = copy.deepcopy(cert)
    bad["dual"]["Y"] = [[1, 1]]            # <Y, H> = 1 > 0: no longer a proof
    assert not verify_certificate(bad).holds
    bad = copy.deepcopy(cert)
    bad["dual"]["W1"] = [[0, 0], [0, 0]]   # the zero multiplier proves nothing
    assert not verify_certificate(bad).holds
    ext = copy.deepcopy(cert)
    ext["design"] = "observer-extended"    # with K free the same multiplier fails Y C^T = 0
    assert [c.name for c in verify_certificate(ext).failed] == ["Y C^T == 0"]
