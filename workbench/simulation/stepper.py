"""The theta-method step of one LurePart, cached by exact step length (module docstring of
:mod:`workbench.simulation.engine` for the scheme)."""
from __future__ import annotations

from fractions import Fraction

import numpy as np

from ..errors import StepError
from .parts import LurePart
from .stepsolver import StepSolver, scaled_piece

__all__ = ["Stepper", "JUMP_TOL"]

# A jump that moves every component x_i by less than JUMP_TOL (1 + |x_i|) is roundoff, not a jump.  Per component:
# relative to the largest component, a state of 1.5e6 hid a jump of 8e-9 that a component of 0.27 needed
# (theorem5, seed 3, 10,000 examples; FINDINGS 24).
JUMP_TOL = 1e-12


class Stepper:
    """Step data of one LurePart, cached by exact step length."""

    def __init__(self, part: LurePart, theta: float, n_avg: int | None = None):
        self.part, self.theta = part, theta
        # the first n_avg input components are the exogenous input u: its exact step average (u is affine on
        # every step); the rest (the observer's y = C x) is weighted like the state (theta)
        self.n_avg = part.B.shape[1] if n_avg is None else n_avg
        self.n = part.A.shape[0]
        self.cache: dict[Fraction, tuple] = {}
        self.solver = StepSolver(part.rho)
        self.monotone = part.rho.monotone
        self.residual = 0.0

    def step_tables(self, h_exact: Fraction):
        """(h, Phi, Gam, W G, M, unique) of the step of exact length ``h_exact`` (cached).

        Parameters
        ----------
        h_exact : fractions.Fraction
            The step length.

        Returns
        -------
        tuple
        """
        d = self.cache.get(h_exact)
        if d is None:
            d = self._computed([h_exact])[0]
            if len(self.cache) < 4096:
                self.cache[h_exact] = d
        return d

    def tables_for(self, lengths) -> list[tuple]:
        """:meth:`step_tables` of each exact step length, those not cached computed together (:meth:`_computed`),
        where a length at a time cost about 100 us (a theorem5 run has about twenty lengths: the input's and the
        jumps' breakpoints off the grid).

        Parameters
        ----------
        lengths : sequence of fractions.Fraction
            The step lengths.

        Returns
        -------
        list of tuple
            ``step_tables(h)`` for each ``h`` of ``lengths``, in order.
        """
        missing = [h for h in dict.fromkeys(lengths) if h not in self.cache]
        for h_exact, d in zip(missing, self._computed(missing) if len(missing) > 1 else ()):
            if len(self.cache) >= 4096:
                break
            self.cache[h_exact] = d
        return [self.step_tables(h) for h in lengths]

    def _computed(self, lengths) -> list[tuple]:
        """The tables of the steps of the given exact lengths, as stacks: W = (I - h theta A)^-1,
        Phi = W (I + h (1 - theta) A), Gam = h W B, W G, M = H W G (+ D / h), and whether sym(M) > 0 (with a
        monotone map: the step's solution is unique).  numpy's stacked ``inv``, ``@`` and ``eigvalsh`` run the same
        LAPACK and BLAS routine on each matrix of a stack as on one matrix, so a length's tables do not depend on
        the lengths computed beside it, to the bit: numpy's implementation, not its documentation, checked for the
        numpy installed by tests/simulation/test_step_tables.py against these formulas one length at a time."""
        hs = np.array([float(h) for h in lengths])
        A, B, G, H = self.part.A, self.part.B, self.part.G, self.part.H
        eye = np.eye(self.n)
        W = np.linalg.inv(eye - (hs * self.theta)[:, None, None] * A)
        Phi = W @ (eye + (hs * (1 - self.theta))[:, None, None] * A)
        Gam = (hs[:, None, None] * W) @ B
        WG = W @ G
        M = H @ WG
        if self.part.D is not None:
            M = M + self.part.D / hs[:, None, None]
        if M.shape[1]:
            pd = np.all(np.linalg.eigvalsh(M + np.swapaxes(M, 1, 2)) > 0, axis=1)
        else:
            pd = np.ones(len(lengths), bool)
        return [(float(hs[i]), Phi[i], Gam[i], WG[i], M[i], bool(pd[i]) and self.monotone) for i in range(len(lengths))]

    def step(self, x, v_plus, v_minus, h_exact: Fraction):
        """One theta-method step: x_{k+1} = x_free - W G p, p in h rho(q - M p).

        Parameters
        ----------
        x : numpy.ndarray
            x_k.
        v_plus, v_minus : numpy.ndarray
            The input at t_k+ and t_{k+1}-.
        h_exact : fractions.Fraction
            The step length.

        Returns
        -------
        tuple of numpy.ndarray
            (x_{k+1}, p).
        """
        h, Phi, Gam, WG, M, unique = self.step_tables(h_exact)
        v_theta = self.theta * v_minus + (1 - self.theta) * v_plus
        k = self.n_avg
        v_theta[:k] = 0.5 * (v_minus[:k] + v_plus[:k])
        x_free = Phi @ x + Gam @ v_theta
        q = self.part.H @ x_free + self.part.E @ v_minus + self.part.F
        p = self.solver.solve(M, q, h, unique, state_map=WG)
        self._residual(q - M @ p, p, h)
        return x_free - WG @ p, p

    def jump(self, x_minus, v_plus):
        """The h = 0 problem: the projection of x(t-) onto the admissible set for v(t+) (10)-(11).

        Parameters
        ----------
        x_minus : numpy.ndarray
            x(t-).
        v_plus : numpy.ndarray
            The input after the jump.

        Returns
        -------
        tuple of numpy.ndarray
            (x(t+), the jump's impulse).
        """
        G, H = self.part.G, self.part.H
        if not self.may_jump:
            q = H @ x_minus + self.part.E @ v_plus + self.part.F
            if self.solver.zero_solves(q, 0.0, scale=self.z_scale(x_minus, v_plus)):
                return x_minus, np.zeros(q.shape[0])
            from .trajectory import StepFailure
            raise StepError(f"the jump problem {StepFailure.JUMP_WITH_D.describe()}")
        M = H @ G
        q = H @ x_minus + self.part.E @ v_plus + self.part.F
        scale = self.z_scale(x_minus, v_plus)
        if self.solver.zero_solves(q, 0.0, scale=scale):      # admissible already: the state does not move
            return x_minus, np.zeros(q.shape[0])
        pd = bool(np.all(np.linalg.eigvalsh(M + M.T) > 0)) if M.size else True
        p = self.solver.solve(M, q, 0.0, pd and self.monotone, state_map=G)
        self._residual(q - M @ p, p, 0.0)
        x_plus = x_minus - G @ p
        if np.all(np.abs(x_plus - x_minus) <= JUMP_TOL * (1.0 + np.abs(x_minus))):
            return x_minus, np.zeros(q.shape[0])              # a roundoff-sized "jump" is none
        return x_plus, p

    @property
    def may_jump(self) -> bool:
        """False with D != 0 in (41): a jump is outside the paper's framework (Remark 5), and a state that needs
        one is a failure (here and in the compiled loop)."""
        return not (self.part.D is not None and np.any(self.part.D))

    def z_scale(self, x, v) -> np.ndarray:
        """Per component, the size of the terms of z = H x + E v + F: 1 + |H| |x| + |E| |v| + |F| (the scale of
        z's roundoff, which a small z cannot show: a state of 2e3 sliding on z = 0 has z ~ 1e-12).

        Parameters
        ----------
        x, v : numpy.ndarray
            State and input.

        Returns
        -------
        numpy.ndarray
        """
        P = self.part
        return 1.0 + np.abs(P.H) @ np.abs(x) + np.abs(P.E) @ np.abs(v) + np.abs(P.F)

    def _residual(self, z, p, h):
        """Distance of (z, p) from the graph of h rho, measured per component (roundoff only)."""
        worst = 0.0
        for zi, pi, g in zip(z, p, self.part.rho.graphs):
            best = np.inf
            for pc in (scaled_piece(x, h) for x in g.pieces):
                if pc[0] == "slope":
                    zc = min(max(zi, pc[3]), pc[4])
                    best = min(best, abs(zi - zc) + abs(pi - (pc[1] * zc + pc[2])))
                else:
                    pcl = min(max(pi, pc[2]), pc[3])
                    best = min(best, abs(zi - pc[1]) + abs(pi - pcl))
            worst = max(worst, best)
        self.residual = max(self.residual, worst)
