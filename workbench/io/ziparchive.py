"""A zip archive written member by member with the fastest deflate installed: what ``numpy.load`` reads as an NPZ.

Why not :mod:`zipfile`: it deflates with the interpreter's zlib and takes no other compressor.  ISA-L's deflate
(the ``isal`` package, a dependency) writes the same format four times faster: on Section 6 at h = 1e-4 the
exact times' 378 MB of fixed-width unicode deflate in 0.22 s to 18.4 MB, against 0.89 s to 12.9 MB for zlib at
level 1 (docs/benchmarks.md, "The NPZ deflated by ISA-L").  Without ``isal`` the archive is deflated by zlib at
level 1, as before; either way any zip reader inflates it (the stream is plain deflate, RFC 1951).

The layout is the zip64 one of PKWARE's APPNOTE (4.3.7, 4.3.12, 4.3.14-4.3.16, 4.5.3), the layout
``zipfile.ZipFile.open(name, "w", force_zip64=True)`` writes too, so that no member's size or offset limits the
archive:

* per member, a local header whose 32-bit sizes are 0xFFFFFFFF and whose zip64 extra field (id 1) holds the
  uncompressed and compressed sizes in 64 bits; the header is written first with zeros and filled in once the
  member is written (the file is seekable), as zipfile does;
* the central directory, one entry per member with the zip64 extra field (sizes and the local header's offset);
* the zip64 end-of-central-directory record, its locator, and the classic end record whose fields are the
  0xFFFF / 0xFFFFFFFF markers that send readers to the zip64 record.

Every member is dated 1980-01-01 00:00 (the zip epoch), so the same trajectory gives the same bytes.
"""
from __future__ import annotations

import struct
import zlib
from contextlib import contextmanager

try:
    from isal import isal_zlib as DEFLATER
    DEFLATE_LEVEL = 2                  # ISA-L's default level; its levels 1 and 2 gave the same bytes here
except ImportError:                     # isal is a dependency: for an install without it (tested by monkeypatch)
    DEFLATER = zlib
    DEFLATE_LEVEL = 1

__all__ = ["ZipWriter", "deflated_size", "DEFLATER", "DEFLATE_LEVEL"]

STORED, DEFLATED = 0, 8
VERSION = 45                            # zip64 (APPNOTE 4.4.3.2)
MADE_BY = (3 << 8) | VERSION            # host 3: Unix, so that the mode in the external attributes is read
MODE = 0o100644 << 16                   # a regular file, rw-r--r--
DOS_DATE, DOS_TIME = (0 << 9) | (1 << 5) | 1, 0     # 1980-01-01 00:00
FULL32, FULL16 = 0xFFFFFFFF, 0xFFFF

_LOCAL = struct.Struct("<IHHHHHIIIHH")           # 30 bytes, APPNOTE 4.3.7
_LOCAL_EXTRA = struct.Struct("<HHQQ")            # zip64 extra: id, size, uncompressed, compressed
_CENTRAL = struct.Struct("<IHHHHHHIIIHHHHHII")   # 46 bytes, APPNOTE 4.3.12
_CENTRAL_EXTRA = struct.Struct("<HHQQQ")         # zip64 extra: id, size, uncompressed, compressed, offset
_END64 = struct.Struct("<IQHHIIQQQQ")            # 56 bytes, APPNOTE 4.3.14
_LOCATOR = struct.Struct("<IIQI")                # 20 bytes, APPNOTE 4.3.15
_END = struct.Struct("<IHHHHIIH")                # 22 bytes, APPNOTE 4.3.16


def deflated_size(data: bytes) -> int:
    """The size of ``data`` deflated as the archive deflates its members.

    Parameters
    ----------
    data : bytes
        The bytes.

    Returns
    -------
    int
        The deflate stream's length.
    """
    c = DEFLATER.compressobj(DEFLATE_LEVEL, zlib.DEFLATED, -15)
    return len(c.compress(data)) + len(c.flush())


class _Member:
    """The writable end of one member: counts, checksums and (when deflated) compresses what is written."""

    def __init__(self, fh, deflate: bool):
        self._fh = fh
        self._c = DEFLATER.compressobj(DEFLATE_LEVEL, zlib.DEFLATED, -15) if deflate else None
        self.crc = 0
        self.size = 0
        self.compressed = 0

    def write(self, data) -> int:
        data = memoryview(data).cast("B")
        self.crc = DEFLATER.crc32(data, self.crc)
        self.size += len(data)
        out = self._c.compress(data) if self._c is not None else data
        self.compressed += len(out)
        self._fh.write(out)
        return len(data)

    def finish(self) -> None:
        if self._c is not None:
            out = self._c.flush()
            self.compressed += len(out)
            self._fh.write(out)


class ZipWriter:
    """A zip64 archive on a seekable binary file, written one member at a time.

    Parameters
    ----------
    fh : binary file
        Open for writing at its start, seekable.
    """

    def __init__(self, fh):
        self._fh = fh
        self._entries = []           # (name bytes, flags, method, crc, size, compressed, offset)

    @contextmanager
    def member(self, name: str, deflate: bool):
        """Write one member: the ``with`` block's target takes ``write(bytes)``.

        Parameters
        ----------
        name : str
            The member's name in the archive.
        deflate : bool
            Deflate it (else it is stored).

        Yields
        ------
        object
            A writable with ``write(bytes-like)``.
        """
        fh = self._fh
        raw = name.encode("utf-8")
        flags = 0x800 if not raw.isascii() else 0       # bit 11: the name is UTF-8
        method = DEFLATED if deflate else STORED
        offset = fh.tell()
        fh.write(self._local(raw, flags, method, 0, 0, 0))
        out = _Member(fh, deflate)
        yield out
        out.finish()
        end = fh.tell()
        fh.seek(offset)
        fh.write(self._local(raw, flags, method, out.crc, out.size, out.compressed))
        fh.seek(end)
        self._entries.append((raw, flags, method, out.crc, out.size, out.compressed, offset))

    @staticmethod
    def _local(raw, flags, method, crc, size, compressed) -> bytes:
        return (_LOCAL.pack(0x04034B50, VERSION, flags, method, DOS_TIME, DOS_DATE, crc, FULL32, FULL32, len(raw),
                            _LOCAL_EXTRA.size) + raw + _LOCAL_EXTRA.pack(1, 16, size, compressed))

    def close(self) -> None:
        """Write the central directory and the end records."""
        fh = self._fh
        start = fh.tell()
        for raw, flags, method, crc, size, compressed, offset in self._entries:
            fh.write(_CENTRAL.pack(0x02014B50, MADE_BY, VERSION, flags, method, DOS_TIME, DOS_DATE, crc, FULL32,
                                   FULL32, len(raw), _CENTRAL_EXTRA.size, 0, 0, 0, MODE, FULL32) + raw
                     + _CENTRAL_EXTRA.pack(1, 24, size, compressed, offset))
        end64 = fh.tell()
        count, length = len(self._entries), end64 - start
        fh.write(_END64.pack(0x06064B50, _END64.size - 12, MADE_BY, VERSION, 0, 0, count, count, length, start))
        fh.write(_LOCATOR.pack(0x07064B50, 0, end64, 1))
        fh.write(_END.pack(0x06054B50, 0, 0, min(count, FULL16), min(count, FULL16), min(length, FULL32), FULL32,
                           0))
