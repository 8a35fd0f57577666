"""Trajectory files.

CSV columns, in order:

* ``t`` (float) and ``t_exact`` (the exact time as ``p/q``: breakpoints closer than double precision stay
  distinct);
* ``u1..um`` - the input at the row (u(t-) on step rows, u(t+) on post-jump rows);
* ``x1..xn`` and, with an observer, ``xh1..xhn`` and ``e1..en`` (e = x - x_hat);
* ``p1..pl`` and, with an observer, ``ph1..phl`` - the impulse of the multiplier over the step that ends
  at the row (p = h w for a step of length h), or the impulse of the jump on a post-jump row, in the
  Lur'e sign convention w in rho(z) (for an LCS, -p >= 0 is the complementarity impulse);
* ``jump`` - 1 on the post-jump row of a jump time (which appears twice: pre-, then post-jump row).

:func:`read_csv` reads such a file back (floats, plus exact times).
"""
from __future__ import annotations

import itertools
from fractions import Fraction

import numpy as np

from ..model.grid import time_strings

__all__ = ["write_csv", "float_reprs", "read_csv", "exact_time_strings", "value_columns", "csv_columns", "trajectory_table", "write_npz", "write_parquet", "write_trajectory",
           "read_trajectory", "WRITERS"]


def csv_columns(traj) -> list[str]:
    """The column names of :func:`write_csv` for ``traj``.

    Parameters
    ----------
    traj : workbench.simulation.Trajectory
        The trajectory.

    Returns
    -------
    list of str
    """
    n, m, l_dim = traj.x.shape[1], traj.u.shape[1], traj.p.shape[1]
    cols = ["t", "t_exact"] + [f"u{i + 1}" for i in range(m)] + [f"x{i + 1}" for i in range(n)]
    if traj.xhat is not None:
        cols += [f"xh{i + 1}" for i in range(n)] + [f"e{i + 1}" for i in range(n)]
    cols += [f"p{i + 1}" for i in range(l_dim)]
    if traj.xhat is not None:
        cols += [f"ph{i + 1}" for i in range(l_dim)]
    return cols + ["jump"]


def value_columns(traj) -> np.ndarray:
    """The rows' values in the CSV's column order between ``t_exact`` and ``jump``: u, x, (x_hat, e), p, (p_hat).

    Parameters
    ----------
    traj : workbench.simulation.Trajectory
        The trajectory.

    Returns
    -------
    numpy.ndarray
    """
    return np.hstack(value_blocks(traj))


def value_blocks(traj) -> list:
    """The blocks of :func:`value_columns` (u, x, (x_hat, e), p, (p_hat)), each rows x its width, not copied."""
    blocks = [traj.u, traj.x] + ([traj.xhat, traj.e] if traj.xhat is not None else []) + [traj.p]
    if traj.xhat is not None:
        blocks.append(traj.phat)
    return blocks


def write_csv(traj, path) -> None:
    """Write ``traj`` as CSV (columns in the module docstring): the float time as its ``repr``, the exact time as
    ``p/q``, each value as the shortest decimal that reads back as the same double.

    Parameters
    ----------
    traj : workbench.simulation.Trajectory
        The trajectory.
    path : str, pathlib.Path or text stream
        The file to write (or an open text stream, e.g. sys.stdout).
    """
    arr = np.ascontiguousarray(value_columns(traj), dtype=np.float64)
    exact = exact_time_strings(traj.t_int, traj.denom, traj.grid_k, traj.grid_h)
    tf = np.ascontiguousarray(traj.tf, dtype=np.float64)
    ends = np.where(np.asarray(traj.post_jump, dtype=bool), ",1\n", ",0\n").tolist()
    comma = itertools.repeat(",")

    def emit(fh):
        fh.write(",".join(csv_columns(traj)) + "\n")
        # a chunk's texts made in C (orjson, numpy) and interleaved by one join: no Python step per row
        for a in range(0, len(tf), CSV_CHUNK):
            b = min(a + CSV_CHUNK, len(tf))
            fh.write("".join(itertools.chain.from_iterable(
                zip(float_reprs(tf[a:b]), comma, exact[a:b], comma, _value_texts(arr[a:b]), ends[a:b]))))

    if hasattr(path, "write"):
        emit(path)
        return
    with open(path, "w", encoding="utf-8") as fh:
        emit(fh)


CSV_CHUNK = 4096
NPY_CHUNK = 65536


def _value_texts(rows: np.ndarray) -> list[str]:
    """Each row's values as one comma-separated text, each value the shortest decimal that reads back as the same
    double (orjson's shortest round-trip formatting, in C: 7x faster than ``%.17g`` on 150 101 x 12 random doubles,
    read back bit for bit).  A chunk with a non-finite value (orjson would write ``null``) takes ``%.17g``, which
    writes ``nan`` and ``inf``.

    Parameters
    ----------
    rows : numpy.ndarray
        Rows x values, float64, C-contiguous.

    Returns
    -------
    list of str
    """
    if not rows.size or not np.isfinite(rows).all():
        return [",".join("%.17g" % v for v in row) for row in rows.tolist()]
    import orjson

    return orjson.dumps(rows, option=orjson.OPT_SERIALIZE_NUMPY)[2:-2].decode("ascii").split("],[")


def float_reprs(values: np.ndarray) -> list[str]:
    """``repr`` of each double, built by orjson where every value is 0 or has 1e-4 <= |v| < 1e16, else by
    ``repr`` itself.

    Why orjson's text is ``repr``'s there: ``repr`` writes the shortest decimal that reads back as the same
    double and, of the shortest, the one nearest to it (David Gay's dtoa in mode 0), in fixed notation exactly
    when the decimal exponent is in [-4, 16); orjson writes a shortest round-trip decimal too, and its digits
    and its fixed notation there were repr's on every double tried (3.2M, orjson 3.8.3 and 3.13.0).  That is a
    measured fact about orjson, not a documented one, so tests/io/test_trajectory_files.py checks it for the
    installed orjson over random doubles and every decade of the range.  Outside the range the exponents differ
    (``1e-05`` against ``1e-5``), so a chunk with a value there, or a non-finite one, takes ``repr``.  For the CSV's time column (Section 6, h = 1e-3, 150 101
    times, in-process): 27 ms against ``repr``'s 104 ms.

    Parameters
    ----------
    values : numpy.ndarray
        A 1-D float64 array, C-contiguous.

    Returns
    -------
    list of str
    """
    size = np.abs(values)
    if not values.size or not ((size >= REPR_FIXED[0]) & (size < REPR_FIXED[1]) | (values == 0)).all():
        return list(map(repr, values.tolist()))
    import orjson

    return orjson.dumps(values, option=orjson.OPT_SERIALIZE_NUMPY)[1:-1].decode("ascii").split(",")


# the magnitudes [lo, hi) where repr writes a double in fixed notation (and orjson too: float_reprs)
REPR_FIXED = (1e-4, 1e16)


def exact_time_strings(t_int, denom: int, grid_k=None, grid_h=None) -> list[str]:
    """The exact times ``t_int / denom`` in lowest terms as ``p/q`` strings (``p`` when q = 1).

    Parameters
    ----------
    t_int : sequence of int
        Numerators over the common denominator.
    denom : int
        The common denominator.
    grid_k, grid_h : optional
        The rows' multiples of h (``Trajectory.grid_k``, ``grid_h``): the strings of those rows in int64.

    Returns
    -------
    list of str
    """
    return time_strings(t_int, denom, grid_k, grid_h)


def read_csv(path) -> dict:
    """Read a trajectory CSV.

    Parameters
    ----------
    path : str or pathlib.Path
        A file written by :func:`write_csv`.

    Returns
    -------
    dict
        Float arrays by column name, ``jump`` as bool, and ``t_exact`` as a list of Fractions.
    """
    with open(path, encoding="utf-8") as fh:
        header = fh.readline().strip().split(",")
        lines = [line for line in fh if line.strip()]
    k = header.index("t_exact")
    out = {"t_exact": [_fraction(line.split(",", k + 1)[k]) for line in lines]}
    numeric = [i for i in range(len(header)) if i != k]
    # numpy's C parser: the same correctly rounded doubles as float(), 5x faster than a Python loop per value
    data = (np.loadtxt(lines, delimiter=",", usecols=numeric, dtype=float, comments=None, ndmin=2) if lines
            else np.zeros((0, len(numeric))))
    for j, i in enumerate(numeric):
        out[header[i]] = data[:, j]
    out["jump"] = out["jump"].astype(bool)
    return out


def _fraction(text: str) -> Fraction:
    """``p/q`` or ``p`` as a Fraction (in lowest terms whatever the file says), without Fraction's regular
    expression; any other spelling Fraction reads goes through Fraction itself."""
    num, slash, den = text.partition("/")
    try:
        return Fraction(int(num), int(den)) if slash else Fraction(int(num))
    except ValueError:
        return Fraction(text)


def trajectory_table(traj) -> dict:
    """The trajectory's columns (the CSV's, same order): float arrays, ``t_exact`` as ``p/q`` strings and
    ``jump`` as int8.

    Parameters
    ----------
    traj : workbench.simulation.Trajectory
        The trajectory.

    Returns
    -------
    dict
        Column name -> numpy array.
    """
    exact = exact_time_strings(traj.t_int, traj.denom, traj.grid_k, traj.grid_h)
    return _table(traj, np.array(exact, dtype=object))


def _table(traj, t_exact) -> dict:
    """:func:`trajectory_table` with ``t_exact`` given (the NPZ writes it without Python strings)."""
    names = iter(csv_columns(traj)[2:-1])
    out = {"t": np.asarray(traj.tf, dtype=float), "t_exact": t_exact}
    for block in value_blocks(traj):          # columns taken from each block: no copy of the whole table first
        for j in range(block.shape[1]):
            out[next(names)] = block[:, j]
    out["jump"] = np.asarray(traj.post_jump, dtype=np.int8)
    return out


def write_npz(traj, path) -> None:
    """Write ``traj`` as a compressed NumPy archive: one array per CSV column (``t_exact`` as unicode).

    The archive is what ``numpy.savez_compressed`` writes (a zip of ``.npy`` files, read by ``numpy.load``) but
    deflated by ISA-L (:mod:`workbench.io.ziparchive`): on Section 6 at h = 1e-4 (1.5M rows) the exact times'
    fixed-width unicode, 378 MB, deflates in 0.22 s, against 0.89 s with zlib at level 1 and more at
    savez_compressed's level 6.  A float column is stored rather than deflated when a sample spread over its
    rows does not deflate below STORE_ABOVE of its size (:func:`_deflates`): a state's doubles (Section 6's x1:
    12.0 MB -> 11.1 MB) gain too little room for their time; time, inputs, multipliers and errors that decay
    deflate to a third or less and are deflated.  ``t_exact`` is written NPY_CHUNK rows at a time, its code
    points built by numpy from the int64 times (:func:`workbench.model.grid.time_string_blocks`): at 1.5M rows
    its fixed-width unicode array would be 378 MB in memory (the width is that of the longest time, 63
    characters for Section 6's breakpoints).

    Parameters
    ----------
    traj : workbench.simulation.Trajectory
        The trajectory.
    path : str or pathlib.Path
        The file (``.npz``).
    """
    from ..model.grid import time_string_blocks
    from .ziparchive import ZipWriter

    table = _table(traj, None)
    width, blocks = time_string_blocks(traj.t_int, traj.denom, traj.grid_k, traj.grid_h, NPY_CHUNK)
    with open(path, "wb") as raw:
        archive = ZipWriter(raw)
        for name, column in table.items():
            with archive.member(f"{name}.npy", deflate=name == "t_exact" or _deflates(column)) as fh:
                if name != "t_exact":
                    np.lib.format.write_array(fh, column, allow_pickle=False)
                    continue
                np.lib.format.write_array_header_1_0(fh, {"descr": f"<U{width}", "fortran_order": False,
                                                          "shape": (len(traj.t_int),)})
                for block in blocks:         # rows x width code points: the bytes of <U{width}
                    fh.write(block.reshape(-1).view(np.uint8))
        archive.close()


STORE_ABOVE = 2 / 3
SAMPLE_BLOCKS = 8


def _deflates(column: np.ndarray) -> bool:
    """Whether the archive's deflate takes a sample of the column below STORE_ABOVE of its size: SAMPLE_BLOCKS
    blocks spread over the rows (a decaying error deflates badly at the start and well later on), together at most
    NPY_CHUNK values and a quarter of the column (on the 48-contact system, 116 columns of 20,001 rows, samples of
    NPY_CHUNK values, three times a column, made the whole command 4.9 s instead of 3.4 s)."""
    from .ziparchive import deflated_size

    size = max(1, min(NPY_CHUNK, len(column) // 4) // SAMPLE_BLOCKS)
    starts = np.linspace(0, max(len(column) - size, 0), SAMPLE_BLOCKS).astype(int)
    sample = b"".join(np.ascontiguousarray(column[a:a + size]).tobytes() for a in np.unique(starts).tolist())
    return deflated_size(sample) < STORE_ABOVE * len(sample)


def write_parquet(traj, path) -> None:
    """Write ``traj`` as Parquet (pyarrow, the ``data`` extra): the CSV's columns, ``t_exact`` as strings.

    Parameters
    ----------
    traj : workbench.simulation.Trajectory
        The trajectory.
    path : str or pathlib.Path
        The file (``.parquet``).

    Raises
    ------
    ImportError
        Without pyarrow (``pip install 'passivity-workbench[data]'``).
    """
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise ImportError("Parquet output needs pyarrow: pip install 'passivity-workbench[data]'") from None
    table = trajectory_table(traj)
    pq.write_table(pa.table({k: (v.tolist() if k == "t_exact" else v) for k, v in table.items()}), str(path))


WRITERS = {".csv": write_csv, ".npz": write_npz, ".parquet": write_parquet}


def write_trajectory(traj, path) -> None:
    """Write ``traj`` in the format its file name asks for: ``.csv``, ``.npz`` or ``.parquet``.

    Parameters
    ----------
    traj : workbench.simulation.Trajectory
        The trajectory.
    path : str or pathlib.Path
        The file; its suffix picks the format (no suffix: CSV).

    Raises
    ------
    ValueError
        For a suffix that names no format this writes (``.xlsx``: it would not be what the name says).
    """
    from pathlib import Path
    suffix = Path(str(path)).suffix.lower()
    if suffix and suffix not in WRITERS:
        raise ValueError(f"{path}: the suffix {suffix!r} names no trajectory format (.csv, .npz, .parquet)")
    WRITERS.get(suffix, write_csv)(traj, path)


def read_trajectory(path) -> dict:
    """Read a trajectory file written by :func:`write_trajectory` (CSV, NPZ or Parquet).

    Parameters
    ----------
    path : str or pathlib.Path
        The file.

    Returns
    -------
    dict
        Float arrays by column name, ``jump`` as bool, ``t_exact`` as a list of Fractions.
    """
    from pathlib import Path
    suffix = Path(str(path)).suffix.lower()
    if suffix == ".npz":
        with np.load(path, allow_pickle=False) as z:
            out = {k: z[k] for k in z.files}
    elif suffix == ".parquet":
        import pyarrow.parquet as pq
        t = pq.read_table(str(path))
        out = {k: t.column(k).to_numpy(zero_copy_only=False) for k in t.column_names}
    else:
        return read_csv(path)
    out["t_exact"] = [Fraction(str(v)) for v in out["t_exact"]]
    out["jump"] = np.asarray(out["jump"]).astype(bool)
    return out
