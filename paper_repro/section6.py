"""Reproduction of the paper's Section 6: the LCS observed by the basic observer, Figures 4 and 5.

Data (paper, Section 6): A = [[0.1, 0.1], [0.3, 0.1]], G = (-1, 1)^T, B = (1, 2)^T, H = (-1, 1),
C = (2, 2), E = 1, F = 0, L = (0.1, 0.1)^T, P = I, x(0) = (10, 0), x_hat(0) = (0, 0), the input u
with N = 100.  Simulated with the reference Moreau integrator (theta = 1 by default).

The layout is showyourwork's: :mod:`paper_repro.data` makes the data, :mod:`paper_repro.fig4` and
:mod:`paper_repro.fig5` draw one figure each (after the kernel rechecks the certificate they plot),
:mod:`paper_repro.claims` recomputes the claims from the files.  :func:`run` runs them in that order
(``workbench repro section6 --out DIR``).

What the paper does not say, and this reproduction reports:
* H x(0) = -10 < 0, so x(0) is not in S(0) = {x : H x + E u(0) + F >= 0}: the hypothesis
  "H x(0) in S(0)" of Lemma 4 / Theorem 5 fails at t = 0.  The integrator projects the state
  (x(0+) = (5, 5), the jump along G of (10)-(11)) and logs the jump; the bound (50) is checked
  from e(0+) (where Theorem 5 applies) and reported from e(0-) too.
* Near t = 3 the input's breakpoints 3 - 2^-n (n <= N = 100) are closer than double precision
  can resolve (for n >~ 52 they all round to 3.0); the grid visits them as exact fractions.
* The bound is tight for this example: A - L C = -0.1 I + 0.1 J is a damped rotation with
  (A - LC) + (A - LC)^T = -0.2 I, so away from active constraints ||e(t)|| decays at exactly the
  certified rate 1/10.  The implicit scheme decays by 1/(1 + h mu) per step, slightly slower than
  exp(-mu h): the continuous-time ratio exceeds 1 by about exp(mu^2 h t / 2) - 1 (7.5e-5 at
  h = 1e-3, t = 15), which vanishes as h -> 0.  The discrete bound holds to roundoff.
"""
from __future__ import annotations

from pathlib import Path

from . import claims, data, fig4, fig5
from .data import PAPER_CERTIFICATE, SYSTEM_FILE, siconos_crosscheck
from .fig4 import figure4
from .fig5 import figure5
from .inputs import trajectory

__all__ = ["run", "figure4", "figure5", "siconos_crosscheck", "PAPER_CERTIFICATE", "SYSTEM_FILE"]


def run(out: str | Path, *, h="1/1000", t_end=15, theta=1, N=100, compare=True, progress=None,
        formats=("png",)) -> dict:
    """Run the reproduction into ``out``: data, Figure 4, Figure 5, claims.

    Parameters
    ----------
    out : str or pathlib.Path
        The output folder.
    h, t_end, theta : rational
        Step, horizon, theta.
    N : int
        Pieces of the sawtooth input.
    compare : bool
        Also run at 10 h for the convergence check.
    progress : callable, optional
        Called with a message before each long step.
    formats : sequence of str
        Figure formats (png, pdf, svg).

    Returns
    -------
    dict
        The report (also report.json).
    """
    data.make(out, h=h, t_end=t_end, theta=theta, N=N, compare=compare, progress=progress)
    if progress:
        progress("drawing the figures")
    tr = trajectory(out)             # read once for the three (150 100 rows at h = 1e-4: about 3 s per reading)
    fig4.main(out, formats, tr)
    fig5.main(out, formats, tr)
    return claims.claims(out, tr)
