"""Simulated trajectories: rows in time order with exact times, the logged jumps, and the named
outcomes of a failed step."""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum
from fractions import Fraction

import numpy as np

from ..model.grid import float_times

__all__ = ["Jump", "Trajectory", "StepFailure", "Stage"]


class StepFailure(IntEnum):
    """Why a one-step (or jump) problem was not solved (the compiled loop's status code)."""

    NONE = 0
    NO_SOLUTION = 1
    DIFFERENT_STATES = 2
    TOO_MANY_PIECES = 3
    JUMP_WITH_D = 4

    def describe(self) -> str:
        """The failure in words.

        Returns
        -------
        str
        """
        return {1: "has no solution", 2: "has solutions giving different states",
                3: f"has more than {ENUMERATION_MAX} components and no pivoting solver applies (the pivoting LCP "
                   "solver needs every component complementarity and H W G + (H W G)^T > 0; the piece "
                   "enumeration would try every combination)",
                4: "needs a state jump, and a state jump with D != 0 in (41) is outside the paper's framework "
                   "(Remark 5)"}.get(int(self), "was solved")


# Above this many components the one-step problem is not solved by enumerating piece combinations (2^l and
# more): complementarity maps go to the pivoting LCP solver (workbench.simulation.lcp).
ENUMERATION_MAX = 10


class Stage(IntEnum):
    """Which problem of a step failed."""

    PLANT_STEP = 0
    OBSERVER_STEP = 1
    PLANT_JUMP = 2
    OBSERVER_JUMP = 3

    @property
    def who(self) -> str:
        """``plant`` or ``observer``."""
        return "observer" if self in (Stage.OBSERVER_STEP, Stage.OBSERVER_JUMP) else "plant"

    @property
    def problem(self) -> str:
        """``one-step`` or ``jump``."""
        return "jump" if self in (Stage.PLANT_JUMP, Stage.OBSERVER_JUMP) else "one-step"


@dataclass
class Jump:
    """A logged jump at the exact time ``t``: the states before and after (and the observer's)."""
    t: Fraction
    x_pre: np.ndarray
    x_post: np.ndarray
    xhat_pre: np.ndarray | None = None
    xhat_post: np.ndarray | None = None

    @property
    def error_pre(self):
        """e(t-) = x(t-) - x_hat(t-), or None without an observer."""
        return None if self.xhat_pre is None else self.x_pre - self.xhat_pre

    @property
    def error_post(self):
        """e(t+), or None without an observer."""
        return None if self.xhat_post is None else self.x_post - self.xhat_post


@dataclass(repr=False)
class Trajectory:
    """Rows in time order; a jump time appears twice (pre-, then post-jump row).

    Times are exact: ``t_int[i] / denom`` (integers over one common denominator, so that
    breakpoints closer than double precision stay distinct); ``t`` gives them as Fractions."""

    t_int: list[int]
    denom: int
    u: np.ndarray
    x: np.ndarray
    xhat: np.ndarray | None
    p: np.ndarray                 # plant impulses over the step ending at each row (Lur'e sign)
    phat: np.ndarray | None
    post_jump: np.ndarray         # True on the second row of a jump time
    jumps: list[Jump] = field(default_factory=list)
    h: float = 0.0
    theta: float = 1.0
    residual: float = 0.0         # largest one-step equation residual seen
    breakpoints_below_double: int = 0
    d: np.ndarray | None = None   # the plant's disturbance d(t) at each row (simulate(..., disturbance=))
    v: np.ndarray | None = None   # the measurement noise v(t) at each row (simulate(..., noise=)): y = C x + v
    grid_k: np.ndarray | None = None   # per row: the multiple k of grid_h its time is (-1: not known); lets the
    grid_h: Fraction | None = None     # readers of t_int / denom skip per-row big integers (model/grid.py)

    def __repr__(self) -> str:
        rows = len(self.t_int)
        span = f"t in [{float(self.t_int[0]) / self.denom:g}, {float(self.t_int[-1]) / self.denom:g}]" if rows else "empty"
        obs = ", with observer" if self.xhat is not None else ""
        return (f"Trajectory({rows} rows, {span}, n={self.x.shape[1] if rows else 0}{obs}, {len(self.jumps)} jumps, "
                f"h={self.h:g}, theta={self.theta:g})")

    __str__ = __repr__

    @property
    def t(self) -> list[Fraction]:
        """The exact row times (Fractions)."""
        cached = self.__dict__.get("_t")
        if cached is None:
            cached = self.__dict__["_t"] = [Fraction(i, self.denom) for i in self.t_int]
        return cached

    @property
    def tf(self) -> np.ndarray:
        """The row times as floats."""
        cached = self.__dict__.get("_tf")
        if cached is None:
            cached = float_times(self.t_int, self.denom, self.grid_k, self.grid_h)
            self.__dict__["_tf"] = cached
        return cached

    @property
    def e(self) -> np.ndarray | None:
        """e = x - x_hat per row, or None without an observer: a new array on each reading (read it once
        before a loop over rows)."""
        return None if self.xhat is None else self.x - self.xhat

    def head(self, rows: int) -> "Trajectory":
        """The first ``rows`` rows (and the jumps among them).

        Parameters
        ----------
        rows : int
            How many rows to keep.

        Returns
        -------
        Trajectory
        """
        from dataclasses import replace
        cut = lambda a: None if a is None else a[:rows]
        t_last = Fraction(self.t_int[rows - 1], self.denom) if rows else Fraction(-1)
        jumps = [j for j in self.jumps if j.t < t_last or (j.t == t_last and bool(self.post_jump[rows - 1]))]
        return replace(self, t_int=self.t_int[:rows], u=cut(self.u), x=cut(self.x), xhat=cut(self.xhat),
                       p=cut(self.p), phat=cut(self.phat), post_jump=cut(self.post_jump), jumps=jumps,
                       d=cut(self.d), v=cut(self.v), grid_k=cut(self.grid_k))

    def to_control(self, system=None):
        """A python-control ``TimeResponseData`` view: ``time`` (floats, a jump's two rows at the same time),
        ``states`` x as (n, T), ``inputs`` u as (m, T), ``outputs`` x and, with an observer, x_hat, as (rows, T),
        each named (x1 .., u1 .., xhat1 ..), the convention of python-control's simulations.

        Parameters
        ----------
        system : System, optional
            With it the outputs are the measured y = C x (and x_hat), named y1 ...

        Returns
        -------
        control.TimeResponseData
        """
        import control
        n, m = self.x.shape[1], self.u.shape[1]
        states = [f"x{i + 1}" for i in range(n)]
        if system is not None:
            outs, labels = [self.x @ system.num("C").T], [f"y{i + 1}" for i in range(system.p)]
        else:
            outs, labels = [self.x], list(states)
        if self.xhat is not None:
            outs.append(self.xhat)
            labels += [f"xhat{i + 1}" for i in range(n)]
        return control.TimeResponseData(time=self.tf, outputs=np.hstack(outs).T, states=self.x.T, inputs=self.u.T,
                                        output_labels=labels, state_labels=states,
                                        input_labels=[f"u{i + 1}" for i in range(m)],
                                        title="workbench simulation (Moreau time-stepping)")

    def to_file(self, path) -> None:
        """Write the trajectory in the format the suffix names: ``.csv``, ``.npz`` or ``.parquet``
        (:func:`workbench.io.trajectories.write_trajectory`).

        Parameters
        ----------
        path : str or pathlib.Path
            The file.
        """
        from ..io.trajectories import write_trajectory
        write_trajectory(self, path)

    def to_dataframe(self):
        """The trajectory as a pandas DataFrame with the CSV's columns (``t_exact`` as Fractions).

        Returns
        -------
        pandas.DataFrame

        Raises
        ------
        ImportError
            Without pandas (``pip install 'passivity-workbench[data]'``).
        """
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("to_dataframe needs pandas: pip install 'passivity-workbench[data]'") from None
        from ..io.trajectories import trajectory_table
        table = trajectory_table(self)
        table["t_exact"] = list(self.t)
        table["jump"] = table["jump"].astype(bool)
        return pd.DataFrame(table)

    def plot(self, *, bound=None, title: str = "", loop_bound=None):
        """States, estimates, input and ||e(t)|| (:func:`workbench.io.plots.plot_trajectory`).

        Parameters
        ----------
        bound : tuple, optional
            (P, nu) of a certificate: draw ||e(t)||_P against exp(-nu t) ||e(0+)||_P.
        title : str
            The title.
        loop_bound : tuple, optional
            (Pcl, nu) of a direct-route loop certificate: ||xi(t)||_Pcl against exp(-nu t) ||xi(0+)||_Pcl.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from ..io.plots import plot_trajectory
        return plot_trajectory(self, bound=bound, title=title, loop_bound=loop_bound)

    def _repr_html_(self) -> str:
        obs = "with observer" if self.xhat is not None else "plant only"
        t_end = float(self.tf[-1]) if len(self.t_int) else 0.0
        return (f"<b>Trajectory</b> ({obs}): {len(self.t_int)} rows, t in [0, {t_end:g}], h = {self.h:g}, "
                f"theta = {self.theta:g}, {len(self.jumps)} jump(s), largest one-step residual {self.residual:.2e}")

    def to_csv(self, path) -> None:
        """Write the trajectory as CSV (:func:`workbench.io.trajectories.write_csv`).

        Parameters
        ----------
        path : str or pathlib.Path
            The file.
        """
        from ..io.trajectories import write_csv
        write_csv(self, path)
