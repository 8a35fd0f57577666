"""Run an LCS x' = A x + G w + B u(t), 0 <= w _|_ H x + E u(t) + F >= 0 through Siconos 4.4.

Executed by the system interpreter (/usr/bin/python3, Debian's python3-siconos and numpy);
imports nothing from the workbench.  Reads one JSON object on stdin, writes one on stdout.
Siconos's own conventions are kept on purpose (they are what the cross-check measures):
EulerMoreauOSI(theta) on the uniform grid k h, u evaluated at the right end of each step
(b = B u(t_{k+1}), e = E u(t_{k+1}) + F), no projection of an inadmissible initial state.  With
``"input_average": true`` the input enters b by its step average, b = B u(t_k + h / 2) (u is affine on every
step), which is the workbench's scheme: then both run one scheme and must agree to roundoff.
"""
import bisect
import json
import sys
import time
from fractions import Fraction

import numpy as np
import siconos.kernel as sk


def run(d: dict) -> dict:
    """Simulate the LCS of ``d`` (floats, or exact rationals written as "p/q" strings) in Siconos."""
    d = {k: _floats(v) if k in _NUMERIC else v for k, v in d.items()}
    A, B, G, H = (np.array(d[k], dtype=float) for k in ("A", "B", "G", "H"))
    E, F = np.array(d["E"], dtype=float), np.array(d["F"], dtype=float).reshape(-1)
    x0 = np.array(d["x0"], dtype=float)
    h, t_end, theta = float(d["h"]), float(d["t_end"]), float(d["theta"])
    starts = [p[0] for p in d["pieces"]]
    vals = [np.array(p[1], dtype=float) for p in d["pieces"]]
    slopes = [np.array(p[2], dtype=float) for p in d["pieces"]]

    def u(t):
        i = max(bisect.bisect_right(starts, t + 1e-12 * max(1.0, abs(t))) - 1, 0)
        return vals[i] + slopes[i] * (t - starts[i])

    l = G.shape[1]
    ds = sk.FirstOrderLinearTIDS(x0, A)
    ds.setbPtr(B @ u(0.0))
    rel = sk.FirstOrderLinearTIR(H, G)
    rel.setePtr(E @ u(0.0) + F)
    inter = sk.Interaction(sk.ComplementarityConditionNSL(l), rel)
    nsds = sk.NonSmoothDynamicalSystem(0.0, t_end)
    nsds.insertDynamicalSystem(ds)
    nsds.link(inter, ds)
    sim = sk.TimeStepping(nsds, sk.TimeDiscretisation(0.0, h))
    sim.insertIntegrator(sk.EulerMoreauOSI(theta))
    sim.insertNonSmoothProblem(sk.LCP())
    ts, xs = [0.0], [x0.tolist()]
    steps = int(round(t_end / h))
    t0 = time.perf_counter()
    for k in range(steps):
        t_next = (k + 1) * h
        uk = u(t_next)
        ds.setbPtr(B @ (u(t_next - h / 2) if d.get("input_average") else uk))
        rel.setePtr(E @ uk + F)
        sim.computeOneStep()
        ts.append(t_next)
        xs.append(np.array(ds.x()).tolist())
        sim.nextStep()
    return {"available": True, "t": ts, "x": xs, "seconds": time.perf_counter() - t0, "steps": steps}


_NUMERIC = ("A", "B", "G", "H", "E", "F", "x0", "h", "t_end", "theta", "pieces")


def _floats(v):
    """Nested lists of numbers or "p/q" strings as floats (Fraction first: exact until the last step)."""
    if isinstance(v, list):
        return [_floats(x) for x in v]
    return float(Fraction(v)) if isinstance(v, str) else v


# --- entry point (an exported script replaces what follows) ---
def main():
    json.dump(run(json.load(sys.stdin)), sys.stdout)


if __name__ == "__main__":
    main()
