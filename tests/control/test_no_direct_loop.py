"""No direct loop without state feedback (theorems/direct_loop.py): the proposition, not the algebra.  On every
direct-route certificate the campaign constructs, Px = P11 / 2 (P11 the (x, x) block of Pcl) is a state-feedback
certificate for the same M, verified by the kernel; and certify --design closed-loop answers an exactly infeasible
state feedback with the exact closed-loop infeasibility certificate (the diode circuit), exit 1."""
import json
from fractions import Fraction

import pytest
from hypothesis import given, settings

from certificates import exact, verify_certificate
from certificates.checks import lyapunov_q
from theorems.direct_loop import instances
from workbench.cli import main
from workbench.shipped import example_path
from workbench.synthesis.certificate import Certificate, margins_of

pytestmark = pytest.mark.direct_loop


@settings(max_examples=40, deadline=None)
@given(instances())
def test_the_x_block_of_a_direct_certificate_is_a_state_feedback(inst):
    c = inst.certificate
    assert c.verdict.holds
    s, n = c.system, c.system.n
    p11 = c.witness["Pcl"].extract(list(range(n)), list(range(n)))
    px = p11 * exact.qq(Fraction(1, 2))
    m = c.witness["M"]
    qx = lyapunov_q(s.A + s.B * m, px)
    sf = Certificate(design="state-feedback", status="verified", system=s, witness={"Px": px, "M": m, "Qx": qx},
                     margins=margins_of(px, qx)).judged()
    assert sf.verdict.holds, [cl.name for cl in sf.verdict.failed]
    # negative control: P11 itself (without the 1/2) fails the equality G^T Px = H + E M unless H + E M = 0
    if not exact.is_zero(s.H + s.canonical.E * m if s.canonical.E is not None else s.H):
        wrong = Certificate(design="state-feedback", status="verified", system=s,
                            witness={"Px": p11, "M": m, "Qx": lyapunov_q(s.A + s.B * m, p11)}).judged()
        assert not wrong.verdict.holds


def test_closed_loop_on_the_diode_circuit_is_exactly_infeasible(tmp_path, capsys):
    out = tmp_path / "loop.json"
    assert main(["certify", str(example_path("diode_circuit.toml")), "--design", "closed-loop", "-o", str(out),
                 "-q"]) == 1
    data = json.loads(out.read_text())
    assert data["status"] == "infeasible" and data["dual"]["kind"] == "state-feedback-farkas"
    v = verify_certificate(data)
    assert v.holds and v.proposition.key == "closed-loop/infeasible"
    assert main(["verify", str(out), "--expect", "infeasible", "-q"]) == 0
