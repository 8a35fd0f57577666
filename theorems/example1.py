"""Example 1 (Section 3.3): a system with an extended observer but no basic observer.

Statement.  A = diag(1, -1), C = (1, 0), G = (1, 0)^T, H = (0, 1)  (20).  G^T P = H forces the
first row of P to be (0, 1), so P_11 = 0 and no P > 0 exists: (A - LC, G, H) cannot be made
strictly passive.  With L = (2, 0)^T, K = -1: A - LC = -I, H - KC = (1, 1), and P = [[1, 1], [1, 2]]
gives (A - LC, G, H - KC) strictly passive.

Checked exactly: the paper's witness (examples/example1.paper-witness.cert.json) verifies;
``workbench certify`` finds an exact infeasibility certificate for the basic design and a
verified extended observer.
Campaign (the same phenomenon, generalized): G = e_1, H = e_j^T (j != 1) in dimension n, any A, C:
G^T P = H forces P_11 = 0, so the basic design must come back with an exact Farkas certificate
(W1 = e_1 e_1^T).  Negative control: problems feasible by construction, for which the claim
"no basic observer" must fail.
"""
from __future__ import annotations


from hypothesis import strategies as st

from certificates import read_certificate, verify_certificate
from workbench.shipped import example_path
from certificates import Claim
from workbench.synthesis import certify
from workbench.strategies import observer_problems
from workbench.model.systems import load_system, system_from_arrays

from .campaigns import Outcome, campaign_for

NAME = "example1"
NEGATIVE = "problems that do have a basic observer"


def paper_claims() -> list[Claim]:
    """The paper's three statements about Example 1, checked: the extended witness verifies, the basic design
    comes back with an exact infeasibility certificate, the extended design with a verified certificate.

    Returns
    -------
    list of certificates.Claim
    """
    s = load_system(example_path("example1.toml"))
    basic = certify(s, "observer-basic")
    ext = certify(s, "observer-extended")
    witness = verify_certificate(read_certificate(example_path("example1.paper-witness.cert.json")))
    return [Claim("the paper's extended witness verifies", witness.holds),
            Claim("basic design: exact infeasibility certificate", basic.status == "infeasible" and basic.verdict.holds),
            Claim("extended design: verified certificate", ext.status == "verified")]


@st.composite
def instances(draw, *, negative: bool = False):
    """Instances valid by construction (with ``negative``: breaking the hypothesis named in NEGATIVE)."""
    if negative:
        return draw(observer_problems(min_dim=2, max_dim=4)).system
    n = draw(st.integers(2, 4))
    j = draw(st.integers(1, n - 1))
    A = [[draw(st.integers(-3, 3)) for _ in range(n)] for _ in range(n)]
    C = [[draw(st.integers(-2, 2)) for _ in range(n)]]
    G = [[1 if i == 0 else 0] for i in range(n)]
    H = [[1 if i == j else 0 for i in range(n)]]
    return system_from_arrays(A, G, H, C, form="lure", name=f"Example-1 type n={n} j={j}")


def hypotheses(system):
    """The result's hypotheses as claims (the exact ones from the kernel's verdict)."""
    return [Claim("G^T P = H forces P_11 = 0", system.G.to_list()[0][0] == 1 and system.H.to_list()[0][0] == 0)]


def conclusion(certificate, system) -> Outcome:
    """The basic design came back with an exact infeasibility certificate that the kernel verifies."""
    ok = certificate.status == "infeasible" and certificate.verdict is not None and certificate.verdict.holds
    return Outcome(ok, None, None, f"basic design status {certificate.status}", hypotheses(system))


def check(system) -> Outcome:
    """Certify the basic design (the evidence), then :func:`conclusion`."""
    return conclusion(certify(system, "observer-basic"), system)


campaign = campaign_for(NAME, instances, check, replayable=False)
