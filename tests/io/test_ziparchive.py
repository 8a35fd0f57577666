"""The NPZ's zip writer (workbench.io.ziparchive): what it writes, every zip reader at hand reads back.

Readers: Python's zipfile (its own CRC check, ``testzip``), numpy.load (the NPZ's users), and Info-ZIP's
``unzip -t`` where installed (a reader that shares no code with ours or Python's)."""
import io
import shutil
import struct
import subprocess
import zipfile
import zlib

import numpy as np
import pytest

from workbench.io import ziparchive
from workbench.io.ziparchive import ZipWriter, deflated_size


def _archive(path, members):
    with open(path, "wb") as raw:
        archive = ZipWriter(raw)
        for name, (data, deflate) in members.items():
            with archive.member(name, deflate=deflate) as fh:
                for a in range(0, len(data), 1000):          # several writes per member
                    fh.write(data[a:a + 1000])
        archive.close()


def _members():
    rng = np.random.default_rng(7)
    buf = io.BytesIO()
    np.lib.format.write_array(buf, rng.standard_normal(5000), allow_pickle=False)
    return {"noise.npy": (buf.getvalue(), False), "zeros.bin": (bytes(100_000), True),
            "text/é.txt": ("ünïcode names ".encode() * 300, True), "empty": (b"", True), "empty-stored": (b"", False)}


def test_every_reader_reads_back_each_member_with_its_method_and_checksum(tmp_path):
    path = tmp_path / "a.zip"
    members = _members()
    _archive(path, members)
    with zipfile.ZipFile(path) as z:
        assert z.testzip() is None                       # every member's CRC-32 checked against its data
        assert [i.filename for i in z.infolist()] == list(members)
        for info in z.infolist():
            data, deflate = members[info.filename]
            assert z.read(info) == data
            assert info.compress_type == (zipfile.ZIP_DEFLATED if deflate else zipfile.ZIP_STORED)
            assert info.file_size == len(data) and info.date_time == (1980, 1, 1, 0, 0, 0)
            assert info.CRC == zlib.crc32(data)
    assert zipfile.ZipFile(path).getinfo("zeros.bin").compress_size < 1000
    if shutil.which("unzip"):
        out = subprocess.run(["unzip", "-t", str(path)], capture_output=True, text=True)
        assert out.returncode == 0 and "No errors detected" in out.stdout, out.stdout + out.stderr


def test_numpy_load_reads_the_archive_as_an_npz(tmp_path):
    path = tmp_path / "a.npz"
    arrays = {"x": np.arange(10.0), "s": np.array(["1/3", "22/7"]), "j": np.array([0, 1], np.int8)}
    with open(path, "wb") as raw:
        archive = ZipWriter(raw)
        for k, v in arrays.items():
            with archive.member(f"{k}.npy", deflate=k != "x") as fh:
                np.lib.format.write_array(fh, v, allow_pickle=False)
        archive.close()
    with np.load(path) as z:
        assert z.files == list(arrays)
        for k, v in arrays.items():
            assert z[k].dtype == v.dtype and np.array_equal(z[k], v)


def test_the_same_members_give_the_same_bytes(tmp_path):
    _archive(tmp_path / "a.zip", _members())
    _archive(tmp_path / "b.zip", _members())
    assert (tmp_path / "a.zip").read_bytes() == (tmp_path / "b.zip").read_bytes()


def test_the_sizes_and_offsets_live_in_the_zip64_fields(tmp_path):
    """The 32-bit fields are the zip64 markers and the zip64 records hold the values: so no member's size or
    offset beyond 4 GiB can wrap (a test of the layout; 4 GiB members are not written here)."""
    path = tmp_path / "a.zip"
    _archive(path, _members())
    data = path.read_bytes()
    end = data.rindex(b"PK\x05\x06")
    assert struct.unpack_from("<I", data, end + 16)[0] == 0xFFFFFFFF        # the directory's offset
    assert data[end - 20:end - 16] == b"PK\x06\x07"                           # the zip64 locator precedes it
    with zipfile.ZipFile(path) as z:
        for info in z.infolist():
            assert struct.unpack_from("<II", data, info.header_offset + 18) == (0xFFFFFFFF, 0xFFFFFFFF)


def test_without_isal_the_archive_is_deflated_by_zlib_and_reads_back_the_same(tmp_path, monkeypatch):
    monkeypatch.setattr(ziparchive, "DEFLATER", zlib)
    monkeypatch.setattr(ziparchive, "DEFLATE_LEVEL", 1)
    members = _members()
    _archive(tmp_path / "z.zip", members)
    with zipfile.ZipFile(tmp_path / "z.zip") as z:
        assert z.testzip() is None and all(z.read(k) == v[0] for k, v in members.items())
    data = members["zeros.bin"][0]
    assert deflated_size(data) == len(zlib.compress(data, 1)) - 6            # zlib's stream less header and checksum


@pytest.mark.parametrize("flip", ["data", "crc"])
def test_negative_control_a_damaged_archive_fails_the_check(tmp_path, flip):
    """The check above can fail: a flipped byte in a deflated member's data, or a wrong checksum in the
    central directory, is found by testzip (or by inflating)."""
    path = tmp_path / "a.zip"
    _archive(path, _members())
    data = bytearray(path.read_bytes())
    with zipfile.ZipFile(path) as z:
        info = z.getinfo("text/é.txt")
    raw_name = "text/é.txt".encode()
    if flip == "data":
        at = info.header_offset + 30 + len(raw_name) + 20 + 5       # inside its deflate stream
    else:
        central = data.index(b"PK\x01\x02")                         # the central directory's first entry
        at = data.index(raw_name, central) - 46 + 16                  # the entry's CRC-32 (APPNOTE 4.3.12)
    data[at] ^= 0xFF
    path.write_bytes(bytes(data))
    with zipfile.ZipFile(path) as z:
        try:
            bad = z.testzip()
        except (zlib.error, zipfile.BadZipFile):
            bad = "text/é.txt"
    assert bad == "text/é.txt"
