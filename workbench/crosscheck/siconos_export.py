"""A system (and its observer) as a runnable Siconos 4.4 script: ``workbench export --siconos``.

The paper's own simulations (Section 6) were made with Siconos; this module writes the same problem for
it, so a user can rerun a workbench system in the tool the paper used.  The names translate as follows
(Siconos 4.4, ``siconos.kernel``):

========================  ==============================================  ==============================
workbench (the paper)     Siconos                                         note
========================  ==============================================  ==============================
x' = A x + G w + B u      ``FirstOrderLinearTIDS(x0, A)``, ``setbPtr(B u)``  b is refreshed every step
z = H x + E u + F          ``FirstOrderLinearTIR(C=H, B=G)``, ``setePtr``    Siconos's relation C, B are
                                                                           our H, G; e = E u + F
0 <= w _|_ z >= 0 (21)     ``ComplementarityConditionNSL(l)``, ``LCP()``     the LCS only
theta-method (Moreau)      ``EulerMoreauOSI(theta)``, ``TimeStepping``     uniform grid k h
observer (27)-(28)         the plant and observer as one LCS in (x, x_hat)  y = C x fed to the observer
========================  ==============================================  ==============================

The exported script embeds the exact data as ``"p/q"`` strings (converted to doubles by Fraction), the
input's affine pieces, h, T and theta, and runs the workbench's scheme in Siconos (``input_average``: the
input enters b by its step average, as in the workbench's integrator, so on an input with breakpoints on
the grid and an admissible initial state both agree to roundoff; see the cross-check's docstring for the
O(h) differences otherwise: Siconos does not project an inadmissible x(0) or visit off-grid breakpoints).

Only the LCS (21) is exported: Siconos's LCP relation is complementarity, so a system whose canonical map
(:mod:`certificates.canonical`) is another monotone map, or that has a feedthrough D, is refused.  With
an observer certificate, its L and K give the stacked LCS

    (x, x_hat)' = [[A, 0], [L C, A - L C]] (x, x_hat) + diag(G, G) (w, w_hat) + (B, B) u,
    0 <= (w, w_hat) _|_ [[H, 0], [K C, H - K C]] (x, x_hat) + (E, E) u + (F, F) >= 0,

which is the basic observer (28) with y = C x written into its map, w_hat in rho((H - K C) x_hat + K y + E u + F).
"""
from __future__ import annotations

import json
from pathlib import Path

from ..errors import InputError

__all__ = ["siconos_script", "stacked_lcs"]

SCRIPT = Path(__file__).with_name("siconos_script.py")
_ENTRY = "# --- entry point (an exported script replaces what follows) ---"


def _q(x) -> str:
    return f"{x.numerator}/{x.denominator}" if x.denominator != 1 else str(x.numerator)


def _rows(m) -> list[list[str]]:
    return [[_q(v) for v in row] for row in m]


def stacked_lcs(system, L=None, K=None) -> dict:
    """The exact LCS that Siconos runs: the plant, or the plant and basic observer (module docstring).

    Parameters
    ----------
    system : System
        An LCS (its canonical map complementarity, no D).
    L, K : list of list of Fraction, optional
        The observer's gains (n x p, l x p); K None means 0.

    Returns
    -------
    dict
        A, B, G, H, E, F as lists of exact Fraction rows, and ``names`` of the state components.

    Raises
    ------
    InputError
        When the system is not an LCS Siconos's LCP relation can hold.
    """
    from certificates.exact import rows_of, zeros

    can = system.canonical
    if not can.is_complementarity():
        raise InputError(f"the map is {can.kind} ({system.mapping.get('kind', system.form)}), not the "
                         "complementarity of an LCS (21); the Siconos export writes LCS only", key="mapping")
    if can.D is not None:
        raise InputError("has a feedthrough D; Siconos's FirstOrderLinearTIR LCS export has none", key="D")
    n, m, l_dim, p = system.n, system.m, system.l, system.p
    A, B, C, G, H = (rows_of(getattr(system, k)) for k in "ABCGH")
    E = rows_of(can.N) if can.N is not None else rows_of(zeros(l_dim, m))
    F = [r[0] for r in rows_of(can.F)]
    names = [f"x{i + 1}" for i in range(n)]
    if L is None:
        return {"A": A, "B": B, "G": G, "H": H, "E": E, "F": F, "names": names}
    K = K if K is not None else [[0] * p for _ in range(l_dim)]
    mul = lambda X, Y: [[sum((X[i][k] * Y[k][j] for k in range(len(Y))), 0 * X[0][0]) for j in range(len(Y[0]))]
                        for i in range(len(X))]
    LC, KC = mul(L, C), mul(K, C)
    z = lambda r, c: [[0 * A[0][0]] * c for _ in range(r)]
    top = lambda X, Y: [a + b for a, b in zip(X, Y)]
    return {"A": top(A, z(n, n)) + top(LC, [[a - b for a, b in zip(ra, rb)] for ra, rb in zip(A, LC)]),
            "B": B + B,
            "G": top(G, z(n, l_dim)) + top(z(n, l_dim), G),
            "H": top(H, z(l_dim, n)) + top(KC, [[a - b for a, b in zip(ra, rb)] for ra, rb in zip(H, KC)]),
            "E": E + E, "F": F + F, "names": names + [f"xh{i + 1}" for i in range(n)]}


def siconos_script(system, u, *, t_end, h, theta=1, x0=None, L=None, K=None, xhat0=None, source="") -> str:
    """A Python script that simulates ``system`` (and the observer with gains L, K) in Siconos 4.4.

    Run it with an interpreter that imports ``siconos.kernel`` (Debian: ``/usr/bin/python3``):
    ``python3 script.py [TRAJ.csv]`` writes t and the states (and e = x - x_hat) as CSV, to standard output
    without a file name.

    Parameters
    ----------
    system : System
        An LCS.
    u : PiecewiseAffine
        The input.
    t_end, h, theta : Fraction
        Horizon, step, theta of EulerMoreauOSI.
    x0, xhat0 : sequence of Fraction, optional
        Initial states (default: the system file's, else 0).
    L, K : list of list of Fraction, optional
        The observer's gains.
    source : str
        Where the system came from (written into the script's docstring).

    Returns
    -------
    str
        The script's text.
    """
    from fractions import Fraction

    lcs = stacked_lcs(system, L, K)
    n = system.n
    x0 = list(x0 if x0 is not None else (system.x0 or [0] * n))
    state = x0
    if L is not None:
        state = x0 + list(xhat0 if xhat0 is not None else (system.xhat0 or [0] * n))
    data = {k: _rows(lcs[k]) for k in ("A", "B", "G", "H", "E")}
    data.update(F=[_q(Fraction(v)) for v in lcs["F"]], x0=[_q(Fraction(v)) for v in state],
                h=_q(Fraction(h)), t_end=_q(Fraction(t_end)), theta=_q(Fraction(theta)), input_average=True,
                pieces=[[_q(p.start), [_q(v) for v in p.value], [_q(s) for s in p.slope]] for p in u.pieces],
                names=lcs["names"], observer=L is not None, n=n)
    body = SCRIPT.read_text().split(_ENTRY)[0]
    head = (f"# Exported by `workbench export --siconos` from {source or 'a workbench system'}: "
            f"{'the plant and its basic observer (28)' if L is not None else 'the plant'} as a Siconos 4.4 LCS.\n"
            "# Run: python3 THIS_FILE [TRAJ.csv]  (an interpreter that imports siconos.kernel; Debian: /usr/bin/python3)\n"
            "# Writes t and the states as CSV (and e = x - x_hat with an observer). DATA at the end holds the exact\n"
            "# data as \"p/q\" strings; the driver below is the workbench's own Siconos cross-check\n"
            "# (its main() is replaced by the one after DATA: no stdin, CSV out).\n")
    tail = f'''

DATA = json.loads({json.dumps(json.dumps(data, indent=1))})


def main():
    """Run DATA through Siconos and write the trajectory as CSV."""
    import csv

    res = run(DATA)
    names = DATA["names"]
    n = DATA["n"]
    header = ["t"] + names + ([f"e{{i + 1}}" for i in range(n)] if DATA["observer"] else [])
    out = open(sys.argv[1], "w", newline="") if len(sys.argv) > 1 else sys.stdout
    w = csv.writer(out)
    w.writerow(header)
    for t, x in zip(res["t"], res["x"]):
        w.writerow([repr(t)] + [repr(v) for v in x] + ([repr(x[i] - x[n + i]) for i in range(n)]
                                                       if DATA["observer"] else []))
    if out is not sys.stdout:
        out.close()
    print(f"siconos: {{res['steps']}} steps in {{res['seconds']:.2f}} s", file=sys.stderr)


if __name__ == "__main__":
    main()
'''
    return head + body + tail
