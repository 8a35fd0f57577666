"""Cross-checks against Siconos 4.4 (Debian's python3-siconos), run in the system interpreter.

Siconos is importable by /usr/bin/python3, which has numpy but not the workbench's other
dependencies, so the LCS goes over a pipe as JSON to :mod:`workbench.siconos_script`.
"""
from __future__ import annotations

import json
import subprocess
from functools import lru_cache
from pathlib import Path

import numpy as np

__all__ = ["available", "why_unavailable", "run_lcs", "run_section6", "SYSTEM_PYTHON"]

SYSTEM_PYTHON = "/usr/bin/python3"
SCRIPT = Path(__file__).with_name("siconos_script.py")


@lru_cache(maxsize=1)
def _probe() -> str:
    if not Path(SYSTEM_PYTHON).exists():
        return f"{SYSTEM_PYTHON} not found"
    r = subprocess.run([SYSTEM_PYTHON, "-c", "import siconos.kernel, numpy"], capture_output=True, text=True)
    if r.returncode != 0:
        return ("siconos is not importable by /usr/bin/python3 "
                "(apt-get install python3-siconos): " + (r.stderr.strip().splitlines() or ["?"])[-1])
    return ""


def available() -> bool:
    """Siconos is importable by /usr/bin/python3.

    Returns
    -------
    bool
    """
    return _probe() == ""


def why_unavailable() -> str:
    """Why Siconos cannot run here (``available`` when it can).

    Returns
    -------
    str
    """
    return _probe() or "available"


def run_lcs(A, B, G, H, E, F, x0, u, *, h, t_end, theta=1.0, input_average=False) -> dict:
    """Simulate the LCS x' = A x + G w + B u(t), 0 <= w _|_ H x + E u(t) + F >= 0 in Siconos 4.4.

    Parameters
    ----------
    A, B, G, H, E, F : array_like
        The LCS.
    x0 : array_like
        Initial state (not projected: Siconos's convention).
    u : PiecewiseAffine
        The input (evaluated at the right end of each step, Siconos's convention).
    h, t_end, theta : number
        Step, horizon, theta of EulerMoreauOSI.
    input_average : bool
        b = B u(t_k + h/2), the input's step average (the workbench's scheme), instead of Siconos's
        b = B u(t_{k+1}); the constraint keeps u(t_{k+1}) either way.

    Returns
    -------
    dict
        ``available``, and ``t``, ``x``, ``seconds``, ``steps`` (or ``why`` it failed).
    """
    payload = {"A": np.asarray(A, float).tolist(), "B": np.asarray(B, float).tolist(),
               "G": np.asarray(G, float).tolist(), "H": np.asarray(H, float).tolist(),
               "E": np.asarray(E, float).tolist(), "F": np.asarray(F, float).reshape(-1).tolist(),
               "x0": np.asarray(x0, float).tolist(), "h": float(h), "t_end": float(t_end), "theta": float(theta),
               "input_average": bool(input_average),
               "pieces": [[float(p.start), [float(v) for v in p.value], [float(s) for s in p.slope]]
                          for p in u.pieces]}
    r = subprocess.run([SYSTEM_PYTHON, str(SCRIPT)], input=json.dumps(payload), capture_output=True, text=True)
    if r.returncode != 0:
        return {"available": False, "why": "siconos run failed: " + (r.stderr.strip().splitlines() or ["?"])[-1]}
    return json.loads(r.stdout)


def section6_lcs(system, L):
    """Plant and basic observer of Section 6 as one 4-state LCS with 2 complementarity pairs."""
    A, B, C, G, H = (system.num(k) for k in ("A", "B", "C", "G", "H"))
    E, F = system.num("E"), system.num("F").reshape(-1)
    L = np.asarray(L, dtype=float)
    n, l_dim = A.shape[0], G.shape[1]
    Z = np.zeros
    Ab = np.block([[A, Z((n, n))], [L @ C, A - L @ C]])
    Bb = np.vstack([B, B])
    Gb = np.block([[G, Z((n, l_dim))], [Z((n, l_dim)), G]])
    Hb = np.block([[H, Z((l_dim, n))], [Z((l_dim, n)), H]])
    return Ab, Bb, Gb, Hb, np.vstack([E, E]), np.concatenate([F, F])


def run_section6(h, t_end, theta, N) -> dict:
    """The Section 6 plant and basic observer (L = (0.1, 0.1)) through Siconos, as one 4-state LCS.

    Parameters
    ----------
    h, t_end, theta : number
        Step, horizon, theta.
    N : int
        Pieces of the sawtooth input.

    Returns
    -------
    dict
        As :func:`run_lcs`.
    """
    from fractions import Fraction

    from ..model.signals import section6_input
    from ..model.systems import load_system

    from ..shipped import example_path

    system = load_system(example_path("section6.toml"))
    Ab, Bb, Gb, Hb, Eb, Fb = section6_lcs(system, [[0.1], [0.1]])
    x0 = [float(v) for v in system.x0] + [float(v) for v in system.xhat0]
    return run_lcs(Ab, Bb, Gb, Hb, Eb, Fb, x0, section6_input(N, t_end=t_end), h=Fraction(h), t_end=t_end, theta=theta)
