"""The kernel's one error root.  Every error the kernel raises on purpose is a
:class:`KernelError`, which is a ``ValueError``: the input (a number, a matrix, a file) is
not something the kernel can read.  A kernel error is never a verdict; a false claim is
(see :mod:`certificates.verdict`).  The command line maps every ``KernelError`` to exit 2.
"""
from __future__ import annotations

__all__ = ["KernelError", "RationalParseError", "MatrixShapeError", "CertificateFormatError", "LimitError"]


class KernelError(ValueError):
    """Root: the kernel cannot read this input (the message says where and why)."""


class RationalParseError(KernelError):
    """A value that is not an exactly readable rational number."""


class MatrixShapeError(KernelError):
    """Rows of unequal length, an empty matrix where one is needed, mismatched shapes."""


class CertificateFormatError(KernelError):
    """The file is not a readable certificate; the message names the key."""


class LimitError(CertificateFormatError, RationalParseError):
    """An input beyond one of the documented limits of :mod:`certificates.limits` (a number too
    large is both unreadable as a rational and a malformed file)."""
