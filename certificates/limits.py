"""The kernel's documented limits.  Inputs beyond them are refused (``LimitError``, exit 2)
before any expensive work, so that no file can make the kernel run for minutes or ask for
more memory than the machine has.  The defaults hold every certificate of a system with
n = 400 states and l = 64 multipliers (the closed loop then has 2n = 800 states).

=====================  =========  ====================================================
limit                  default    what it bounds
=====================  =========  ====================================================
``MAX_STATES``         512        n, the plant's state dimension (2n for the loop)
``MAX_MULTIPLIERS``    128        l, the number of multiplier pairs (w, z)
``MAX_CHANNELS``       512        p (outputs) and m (inputs)
``MAX_ENTRY_BITS``     4096       bits of the numerator and of the denominator of any entry
``MAX_DIGITS``         2600       decimal digits of a number written in a file (for a decimal,
                                  its digits plus the size of its exponent)
``MAX_FILE_BYTES``     256 MiB    size of a certificate file
``MAX_DEPTH``          32         nesting of JSON arrays and objects
``MAX_CONTAINERS``     100000     JSON arrays and objects in one file (every matrix row
                                  is one; counted before parsing)
``MAX_VALUES``         4000000    JSON values in one file (a certificate of the loop at
                                  n = 512 holds about 2.6 million; counted before parsing)
``MAX_FREE_ITEMS``     100000     values in each part written for readers (provenance,
                                  claims, proposition, verdict), which the kernel never reads
``MAX_P_MATRIX``       16         size of a block that only the exponential P-matrix
                                  test can decide (2^16 principal minors)
``MAX_MAP_PIECES``     64         entries of a list parameter of a map (piecewise-linear
                                  breaks, slopes, jumps)
``MAX_FAST_WORK``      2^37       n^3 bits: the precisions the fast definiteness test tries
                                  (64 bits always, then 4x higher while n^3 bits stays below)
``MAX_EXACT_WORK``     2^37       k^4 b + k^3 b^2 / 64 for the exact (characteristic polynomial)
                                  test of a k x k block whose entries have b bits over a
                                  common denominator (about 3 s here): beyond it the test refuses
=====================  =========  ====================================================

The rows r of a polyhedral map (``mapping.M``) are bounded by ``MAX_MULTIPLIERS``.
"""
from __future__ import annotations

__all__ = ["MAX_STATES", "MAX_MULTIPLIERS", "MAX_CHANNELS", "MAX_ENTRY_BITS", "MAX_DIGITS", "MAX_FILE_BYTES",
           "MAX_DEPTH", "MAX_P_MATRIX", "MAX_MAP_PIECES", "MAX_FAST_WORK", "MAX_EXACT_WORK", "MAX_CONTAINERS",
           "MAX_VALUES", "MAX_FREE_ITEMS"]

MAX_STATES = 512
MAX_MULTIPLIERS = 128
MAX_CHANNELS = 512
MAX_ENTRY_BITS = 4096
MAX_DIGITS = 2600
MAX_FILE_BYTES = 256 * 2 ** 20
MAX_DEPTH = 32
MAX_CONTAINERS = 100_000
MAX_VALUES = 4_000_000
MAX_FREE_ITEMS = 100_000
MAX_P_MATRIX = 16
MAX_MAP_PIECES = 64
MAX_FAST_WORK = 2 ** 37
MAX_EXACT_WORK = 2 ** 37
