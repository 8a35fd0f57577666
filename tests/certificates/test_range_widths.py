"""The range lengths behind the bounded-range noise claim (certificates.canonical.range_widths): each kind's
range written out by hand from its graph (docs/systems.md), and the unbounded kinds refused."""
from fractions import Fraction as Fr

import pytest

from certificates import verify_certificate
from certificates.canonical import canonical_of, range_widths
from certificates.exact import matrix

pytestmark = pytest.mark.kernel


def widths(*components):
    l_dim = len(components)
    comps = tuple((kind, tuple((k, v) for k, v in params.items())) for kind, params in components)
    return range_widths(canonical_of("lure", l_dim, None, matrix([[0]] * l_dim), None, {"components": comps}))


@pytest.mark.parametrize("component, width", [
    (("relay", {"amplitude": Fr(3, 2)}), Fr(3)),                   # w in [-3/2, 3/2]
    (("sign", {"amplitude": Fr(1, 3)}), Fr(2, 3)),
    (("coulomb", {"mu": Fr(2)}), Fr(4)),
    (("saturation", {"slope": Fr(7), "limit": Fr(1, 5)}), Fr(2, 5)),   # the slope does not matter
    (("relay-dead-zone", {"width": Fr(9), "amplitude": Fr(1)}), Fr(2)),
    (("dead-zone", {"width": Fr(1), "slope": Fr(0)}), Fr(0)),       # w = 0 everywhere
    # w = 1 left of 0, a jump of 2 at 0, slope 1/2 on [0, 4] (+2), a jump of 1 at 4, flat: range [1, 6]
    (("piecewise-linear", {"breaks": (Fr(0), Fr(4)), "slopes": (Fr(0), Fr(1, 2), Fr(0)), "jumps": (Fr(2), Fr(1)),
                           "w0": Fr(1)}), Fr(5)),
    (("piecewise-linear", {"breaks": (), "slopes": (Fr(0),), "jumps": (), "w0": Fr(-4)}), Fr(0)),   # constant
    # not monotone (a negative jump), still a connected path: range [-3, 0] from the nodes 0, -3, -1
    (("piecewise-linear", {"breaks": (Fr(0), Fr(1)), "slopes": (Fr(0), Fr(0), Fr(0)), "jumps": (Fr(-3), Fr(2)),
                           "w0": Fr(0)}), Fr(3)),
])
def test_bounded_kinds(component, width):
    assert widths(component) == [width]
    assert widths(component, ("relay", {"amplitude": Fr(1)})) == [width, Fr(2)]


@pytest.mark.parametrize("component", [
    ("complementarity", {}),
    ("normal-cone-interval", {"lo": Fr(-1), "hi": Fr(1)}),
    ("dead-zone", {"width": Fr(1), "slope": Fr(1, 100)}),
    ("piecewise-linear", {"breaks": (Fr(0),), "slopes": (Fr(0), Fr(1)), "jumps": (Fr(1),), "w0": Fr(0)}),
    ("piecewise-linear", {"breaks": (Fr(0),), "slopes": (Fr(1, 9), Fr(0)), "jumps": (Fr(1),), "w0": Fr(0)}),
])
def test_unbounded_kinds(component):
    assert widths(component) is None
    assert widths(("relay", {"amplitude": Fr(1)}), component) is None     # one unbounded component is enough


def test_polyhedral_and_unstated_maps_are_unbounded():
    assert range_widths(canonical_of("lcs", 1, None, matrix([[0]]), None, None)) is None
    assert range_widths(canonical_of("lure", 1, None, matrix([[0]]), None, None)) is None
    poly = {"kind": "normal-cone", "M": matrix([[1]]), "N": None, "F": matrix([[1]])}
    assert range_widths(canonical_of("lure", 1, None, matrix([[0]]), None, poly)) is None


def test_delta_is_judged_on_the_sum_of_squares():
    """Two relays of amplitude 1 (the mapping table applies to each component): |w - w_hat|^2 <= 2^2 + 2^2 = 8,
    so delta = 3 (9 >= 8) holds and 14/5 (7.84) fails, where one component's width, 2, would pass both."""
    from corpus import relay_robust_extended

    def cert(delta):
        c = relay_robust_extended()
        c["system"].update(G=[["1", "1"]], H=[["2"], ["2"]])     # l = 2: H = G^T P + K C with K = (1, 1)
        c["witness"]["K"] = [["1"], ["1"]]
        c["witness"]["delta"] = delta
        return c

    names = {c.name: c.holds for c in verify_certificate(cert("3")).claims}
    assert names["rho has bounded range: delta >= 0, delta^2 >= sum of its components' squared range widths"]
    names = {c.name: c.holds for c in verify_certificate(cert("14/5")).claims}
    assert not names["rho has bounded range: delta >= 0, delta^2 >= sum of its components' squared range widths"]


def test_zero_kappa_and_zero_delta_are_proofs_too():
    """kappa = 0 with K = 0, and delta = 0 for a map whose range is one point (a dead zone of slope 0), are
    valid bounds on their boundary: the claims are >= 0, not > 0 (nor >= 1)."""
    from corpus import relay_robust_extended

    c = relay_robust_extended()
    c["system"]["H"] = [["1"]]                     # K = 0: H = G^T P = 1
    c["witness"].update(K=[["0"]], kappa="0")
    v = verify_certificate(c)
    assert v.holds, v.failed
    c["witness"]["kappa"] = "1/2"                  # and a kappa in (0, 1) with K = 1/2: H = 1 + 1/2
    c["system"]["H"], c["witness"]["K"] = [["3/2"]], [["1/2"]]
    v = verify_certificate(c)
    assert v.holds, v.failed
    c["system"]["mapping"] = {"kind": "dead-zone", "width": "1", "slope": "0"}
    c["witness"]["delta"] = "0"
    v = verify_certificate(c)
    assert v.holds, v.failed
