"""What a notebook user touches: reprs, numpy views, DataFrames, plots; and the polyhedral step with
dependent constraints (non-unique multipliers, one state) that the shipped sweeping example needs."""
from fractions import Fraction as F
from pathlib import Path

import numpy as np
import pytest

from workbench import load_system
from workbench.model.signals import parse_input_spec, section6_input
from workbench.simulation import simulate
from workbench.synthesis import certify

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def s6():
    return load_system(EXAMPLES / "section6.toml")


@pytest.fixture(scope="module")
def traj(s6):
    return simulate(s6, section6_input(100, 5), 5, F(1, 100), observer=([[F(1, 10)], [F(1, 10)]], [[0]]))


def test_reprs_say_what_the_object_is(s6):
    assert "Section 6 example" in repr(s6) and "DomainMatrix" not in repr(s6)
    html = s6._repr_html_()
    assert "<table>" in html and "1/10" in html and "paper (21)" in html
    cert = certify(s6, "observer-basic")
    assert "verified" in cert._repr_html_() and "every one holds exactly" in cert._repr_html_()
    assert "<b>Verdict</b>" in cert.verdict._repr_html_() and "Q positive definite" in cert.verdict._repr_html_()


def test_numeric_views_are_the_exact_data_as_floats(s6):
    assert isinstance(s6.numeric.A, np.ndarray) and s6.numeric.A[1, 0] == 0.3 and s6.numeric.D is None


def test_dataframe_has_the_csv_columns_and_exact_times(traj, tmp_path):
    from workbench.io.trajectories import csv_columns
    df = traj.to_dataframe()
    assert list(df.columns) == csv_columns(traj)
    assert df["t_exact"].iloc[-1] == F(5) and df["jump"].dtype == bool and len(df) == len(traj.t_int)
    assert "Trajectory" in traj._repr_html_() and "jump" in traj._repr_html_()


def test_trajectory_plot_draws_the_bound(traj, tmp_path):
    from workbench.io.plots import save_figure
    fig = traj.plot(bound=([[1, 0], [0, 1]], 0.1), title="Section 6")
    labels = [line.get_label() for line in fig.axes[2].get_lines()]
    assert any("certified" in lab for lab in labels) and len(fig.axes) == 3
    files = save_figure(fig, tmp_path / "f", ("png", "svg", "pdf"))
    assert all(f.stat().st_size > 1000 for f in files)


def test_npz_and_parquet_round_trip(traj, tmp_path):
    from workbench.io.trajectories import read_trajectory
    for suffix in (".csv", ".npz", ".parquet"):
        out = tmp_path / f"t{suffix}"
        traj.to_file(out)
        back = read_trajectory(out)
        assert np.array_equal(back["x1"], traj.x[:, 0]) and back["t_exact"] == traj.t


def test_polyhedral_step_with_dependent_constraints_is_solved():
    """The sweeping example's observer at t = 1/1000: the 3 x 3 step matrix has rank 2, so the all-vertical
    piece combination is singular; its roundoff "solution" (entries ~1e16) must not count as a second state."""
    import json
    s = load_system(EXAMPLES / "sweeping_polyhedron.toml")
    cert = certify(s, "observer-basic")
    assert cert.verified
    u = parse_input_spec("section6", t_end=2, dim=1)
    tr = simulate(s, u, 2, F(1, 1000), observer=(cert.exact("L"), cert.exact("K")))
    assert len(tr.t_int) > 2000 and tr.residual < 1e-9


def test_negative_control_without_the_pivot_threshold_the_step_fails(monkeypatch):
    import workbench.simulation.stepsolver as ss
    s = load_system(EXAMPLES / "sweeping_polyhedron.toml")
    cert = certify(s, "observer-basic")
    monkeypatch.setattr(ss, "PIVOT_TOL", 0.0)
    u = parse_input_spec("section6", t_end=2, dim=1)
    from workbench.errors import StepError
    with pytest.raises(StepError, match="different states"):
        simulate(s, u, F(1, 10), F(1, 1000), observer=(cert.exact("L"), cert.exact("K")), engine="reference")
