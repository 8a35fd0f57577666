"""The (P, L) form of (30) assembled as linear maps (workbench.synthesis.lmi._observer_problem) is the problem the
matrix atoms write (_observer_problem_atoms): the solver gets the same data, entry for entry, on users'-data
observers (basic and extended, l = 1 and l > 1, the corner's solvability equations, a rate and a rate that is
a cvxpy Parameter), and the candidate comes back to the plant's coordinates the same way.

Tolerance: the two forms sum the same products in another order, so the data agree to roundoff of entries of
size about 1 (these data are scaled to norm 1): 1e-12 absolute; a wrong map (a transpose, the corner's factor,
a dropped term) moves entries by about their own size.
"""
import numpy as np
import pytest

from workbench.strategies.users_data import users_problem
from workbench.synthesis import lmi

pytestmark = pytest.mark.synthesis


def _scaled(n, design, seed, **kw):
    s = users_problem(n, design=design, seed=seed, **kw).system
    A, G, H, C = (s.num(k) for k in "AGHC")
    return A / lmi._norm(A), G / lmi._norm(G), H / lmi._norm(H), C / lmi._norm(C)


def _data(problem, solver):
    import cvxpy as cp
    return problem.get_problem_data(getattr(cp, solver))[0]


CASES = [(6, "observer-basic", 1, {}), (10, "observer-basic", 2, {"l_dim": 3, "p": 3}),
         (7, "observer-extended", 3, {}), (12, "observer-extended", 4, {"l_dim": 3, "p": 4}),
         (9, "observer-extended", 5, {"l_dim": 1, "p": 2})]


@pytest.mark.parametrize("n, design, seed, kw", CASES, ids=[f"{d}-n{n}-{k}" for n, d, _, k in CASES])
@pytest.mark.parametrize("rate", [0.0, 0.003, "parameter"])
def test_the_assembled_form_gives_the_solver_the_atoms_data(n, design, seed, kw, rate):
    import cvxpy as cp
    data = _scaled(n, design, seed, **kw)
    extended = design == "observer-extended"
    assert lmi._equality_basis(data[1], data[2], extended=extended) is not None     # the assembled branch
    forms = []
    for build in (lmi._observer_problem, lmi._observer_problem_atoms):
        nu = rate
        if rate == "parameter":
            nu = cp.Parameter(nonneg=True)
            nu.value = 0.002
        forms.append(build(*data, extended, nu)[0])
    for solver in ("SCS", "CLARABEL"):
        a, b = (_data(f, solver) for f in forms)
        assert a["A"].shape == b["A"].shape and str(a["dims"]) == str(b["dims"])
        assert abs(a["A"] - b["A"]).max() <= 1e-12
        assert np.abs(a["b"] - b["b"]).max() <= 1e-12 and np.abs(a["c"] - b["c"]).max() <= 1e-12


@pytest.mark.parametrize("design", ["observer-basic", "observer-extended"])
def test_the_candidate_is_feasible_for_30_in_the_plants_coordinates(design):
    # solved in the assembled form, the candidate (P, Z, K) mapped back from the orthogonal coordinates satisfies
    # (30) on the scaled data at the margin t the solver reports: the equality to roundoff, trace P = 1, P >= t I
    # and Q >= t I to the solver's tolerance (Clarabel's default 1e-8 on residuals of these norm-1 data moves an
    # eigenvalue of an 8 x 8 matrix by at most about 8e-8: 1e-7); and t is the atoms form's t to that tolerance
    data = _scaled(8, design, 6, l_dim=2, p=3)
    As, Gs, Hs, Cs = data
    extended = design == "observer-extended"
    solved = []
    for build in (lmi._observer_problem_atoms, lmi._observer_problem):       # the assembled form's kept, last
        prob, _, t, s, candidate = build(*data, extended, 0.0)
        prob.solve(solver="CLARABEL")
        assert prob.status == "optimal" and t.value > 1e-4
        solved.append(float(t.value))
    P, Z, K = candidate()
    tv, sv = float(t.value), float(s.value)
    KC = K @ Cs if extended else 0
    assert np.abs(P - P.T).max() <= 1e-12     # symmetric by construction (the corner symmetrized), not by the solver
    assert np.abs(Gs.T @ P + KC - sv * Hs).max() <= 1e-12
    assert abs(np.trace(P) - 1) <= 1e-7
    Q = -(As.T @ P + P @ As) + Cs.T @ Z.T + Z @ Cs
    assert np.linalg.eigvalsh((P + P.T) / 2)[0] >= tv - 1e-7
    assert np.linalg.eigvalsh((Q + Q.T) / 2)[0] >= tv - 1e-7
    assert abs(solved[0] - solved[1]) <= 1e-7
