"""The trajectory writers: the chunked CSV writer is the per-row definition of the format (repr of the float
time, the exact time in lowest terms, each value a decimal that reads back as the same double, the jump flag), on
small and on huge exact denominators (Section 6's accumulating breakpoints); its floats read back exactly."""
import io
from fractions import Fraction as F
from math import gcd
from pathlib import Path

import numpy as np
import orjson
from hypothesis import example, given, settings, strategies as st

from workbench import load_system, simulate
from workbench.io.trajectories import REPR_FIXED, csv_columns, exact_time_strings, float_reprs, read_csv, write_csv
from workbench.model.signals import section6_input, step

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _values(traj) -> np.ndarray:
    blocks = [traj.u, traj.x] + ([traj.xhat, traj.e] if traj.xhat is not None else []) + [traj.p] + \
             ([traj.phat] if traj.xhat is not None else [])
    return np.hstack(blocks)


def _is_the_definition(traj, text: str) -> bool:
    """Header, float time (repr), exact time (lowest terms), jump flag: byte for byte; every value: a decimal that
    reads back as the row's double, bit for bit (the sign of zero included)."""
    lines = text.split("\n")
    if lines[0] != ",".join(csv_columns(traj)) or lines[-1] != "" or len(lines) != len(traj.t_int) + 2:
        return False
    arr = _values(traj)
    for line, ti, row, post in zip(lines[1:], traj.t_int, arr, traj.post_jump):
        fields = line.split(",")
        g = gcd(ti, traj.denom)
        num, den = ti // g, traj.denom // g
        if fields[:2] != [repr(ti / traj.denom), f"{num}" if den == 1 else f"{num}/{den}"] or \
                fields[-1] != str(int(post)):
            return False
        back = np.array([float(f) for f in fields[2:-1]])
        if back.shape != row.shape or not np.array_equal(back.view(np.int64), row.view(np.int64)):
            return False
    return True


def _written(traj) -> str:
    buf = io.StringIO()
    write_csv(traj, buf)
    return buf.getvalue()


def test_csv_is_the_format_definition_on_a_plain_grid(tmp_path):
    s = load_system(EXAMPLES / "section6.toml")
    tr = simulate(s, step(F(1, 2), 1), 5, "1/1000", observer=([[F(1, 10)], [F(1, 10)]], None))
    assert len(tr.t_int) > 4096                     # more than one chunk
    assert _is_the_definition(tr, _written(tr))
    write_csv(tr, tmp_path / "t.csv")
    back = read_csv(tmp_path / "t.csv")
    assert back["t_exact"] == tr.t and np.array_equal(back["x1"], tr.x[:, 0]) and np.array_equal(back["t"], tr.tf)


def test_csv_with_denominators_beyond_int64(tmp_path):
    s = load_system(EXAMPLES / "section6.toml")
    tr = simulate(s, section6_input(100, 4), 4, "1/100")
    assert tr.denom > 2 ** 64
    assert _is_the_definition(tr, _written(tr))
    buf = io.StringIO(_written(tr))
    path = tmp_path / "t.csv"
    path.write_text(buf.getvalue())
    back = read_csv(path)
    assert back["t_exact"] == tr.t and np.array_equal(back["t"], tr.tf) and np.array_equal(back["x2"], tr.x[:, 1])
    assert np.array_equal(back["jump"], tr.post_jump.astype(bool))


def test_csv_times_below_the_fixed_range_are_still_repr():
    """Times below 1e-4 (h = 1e-6): float_reprs' fallback to repr (orjson would write 1e-6, repr 1e-06)."""
    s = load_system(EXAMPLES / "section6.toml")
    tr = simulate(s, step(F(1, 2), 1), F(1, 1000), F(1, 10 ** 6))
    assert any(0 < t < 1e-4 for t in tr.tf)
    assert _is_the_definition(tr, _written(tr))


_DECADES = [10.0 ** k for k in range(-6, 19)]


@given(st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=40), st.sampled_from(_DECADES))
@settings(max_examples=300)
@example([1e-4, 0.0001, 9.999999999999999e-05, 1e16, 9999999999999998.0, -0.0, 0.0, 123.0], 1.0)
@example([float(2 ** 53), 1e15, 1.0000000000000002, 5e-324, 1.7976931348623157e308], 1.0)
def test_float_reprs_is_repr(values, scale):
    """Every double (any magnitude, non-finite ones, both zeros), scaled into every decade: the texts are repr's;
    the decades put most draws into orjson's path [1e-4, 1e16), the rest into repr's."""
    for vals in (values, [v * scale for v in values]):
        assert float_reprs(np.array(vals, dtype=np.float64)) == [repr(v) for v in vals]
    inside = [v * 10 ** k for v in (1.0, 1.2345678901234567, 3.0000000000000004) for k in range(-4, 16)]
    assert float_reprs(np.array(inside)) == [repr(v) for v in inside]


def test_orjson_writes_other_texts_just_below_the_fixed_range():
    """The negative control of the range: just below it orjson's text is not repr's (0.00009999999999999999
    against 9.999999999999999e-05, 1e-6 against 1e-06), so the guard matters: a float_reprs with a wider range
    fails test_float_reprs_is_repr.  (Above it, orjson 3.8 writes 1e16 where repr writes 1e+16; 3.13 writes
    1e+16 too.)"""
    for v in (np.nextafter(REPR_FIXED[0], 0), 1e-6):
        assert orjson.dumps(np.array([v]), option=orjson.OPT_SERIALIZE_NUMPY)[1:-1].decode() != repr(float(v))


def test_read_csv_reads_each_time_exactly_however_it_is_spelled(tmp_path):
    """t_exact in lowest terms whatever the file holds (2/4, -6/8, a decimal): what Fraction reads, exactly."""
    path = tmp_path / "t.csv"
    path.write_text("t,t_exact,x1,jump\n0.5,2/4,1.5,0\n-0.75,-6/8,-2,1\n3,3,0.1,0\n0.5,0.5,1e-300,0\n\n")
    back = read_csv(path)
    assert back["t_exact"] == [F(1, 2), F(-3, 4), F(3), F(1, 2)]
    assert [(x.numerator, x.denominator) for x in back["t_exact"][:2]] == [(1, 2), (-3, 4)]
    assert back["x1"].tolist() == [1.5, -2.0, 0.1, 1e-300] and back["jump"].tolist() == [False, True, False, False]


def test_exact_time_strings_in_lowest_terms():
    assert exact_time_strings([0, 2, 3, 8], 4) == ["0", "1/2", "3/4", "2"]
    big = 2 ** 70
    assert exact_time_strings([big // 2, 3], big) == ["1/2", f"3/{big}"]


def test_a_value_off_by_one_ulp_or_a_non_finite_one():
    """Negative control of the definition check (one value moved by one ulp is caught), and the writer's fallback
    for values orjson cannot write (nan, inf: ``%.17g`` writes them, and they read back)."""
    s = load_system(EXAMPLES / "section6.toml")
    tr = simulate(s, step(F(1, 2), 1), 1, "1/100")
    text = _written(tr)
    assert _is_the_definition(tr, text)
    tr.x[3, 0] = np.nextafter(tr.x[3, 0], np.inf)
    assert not _is_the_definition(tr, text)
    tr.x[3, 0], tr.x[4, 1] = np.nan, -np.inf
    text = _written(tr)
    assert ",nan," in text and ",-inf," in text
    assert _is_the_definition(tr, text.replace(",nan,", ",0.0,")) is False      # the check sees the value
    lines = text.split("\n")
    assert np.isnan(float(lines[4].split(",")[2 + tr.u.shape[1]]))


def test_npz_members_read_back_and_each_is_stored_only_where_deflate_would_not_pay(tmp_path):
    """Every column of the NPZ reads back bit for bit with numpy.load, in the CSV's order; a member is stored only
    when the archive's deflate would keep more than half of its bytes, and a deflated one is at most two thirds of
    them.  Section 6 with the paper's observer (L = (1/10, 1/10), K = 0) has both kinds: x1 (doubles that deflate
    to about 9/10) and e1, the error, whose first rows deflate badly and the rest (a decayed error) well."""
    import zipfile

    from workbench.io.trajectories import write_npz
    from workbench.io.ziparchive import deflated_size
    s = load_system(EXAMPLES / "section6.toml")
    tr = simulate(s, section6_input(100, 150), 150, "1/1000", observer=([[F(1, 10)], [F(1, 10)]], [[0]]))
    path = tmp_path / "t.npz"
    write_npz(tr, path)
    with np.load(path) as z:
        assert z.files == csv_columns(tr)
        assert [F(t) for t in z["t_exact"].tolist()] == tr.t and np.array_equal(z["t"], tr.tf)
        assert np.array_equal(z["x1"], tr.x[:, 0]) and np.array_equal(z["e1"], tr.e[:, 0])
        assert np.array_equal(z["jump"], tr.post_jump.astype(np.int8))
    kinds = {}
    with zipfile.ZipFile(path) as archive:
        assert archive.testzip() is None
        for info in archive.infolist():
            data = archive.read(info)
            ratio = deflated_size(data) / len(data)
            kinds[info.filename] = info.compress_type
            assert ratio > 1 / 2 if info.compress_type == zipfile.ZIP_STORED else ratio <= 2 / 3, info.filename
    assert kinds["x1.npy"] == zipfile.ZIP_STORED and kinds["e1.npy"] == kinds["t_exact.npy"] == zipfile.ZIP_DEFLATED
