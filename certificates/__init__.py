"""The trusted kernel: exact rational checks of certificates, and nothing else.

It imports only the standard library and sympy (DomainMatrix over QQ, FLINT-backed when
python-flint is installed); a test enforces that.  Anything it calls "verified" is true
whoever produced the witness.  Public surface:

* :func:`parse_rational`, :func:`format_rational` - strict exact numbers (no floats);
* :mod:`certificates.exact` - exact matrices, definiteness and P-matrix tests;
* :mod:`certificates.designs` - the design registry: the proposition each design proves;
* :mod:`certificates.checks`, :mod:`certificates.control` - every claim the kernel can prove;
* :func:`read_certificate`, :func:`verify_certificate` (the kernel reads; the engine writes files);
* :class:`Verdict` (frozen, built only here), :class:`Claim`, :class:`Proposition`;
* :mod:`certificates.errors` - one error root, :class:`KernelError`; :mod:`certificates.limits`.
"""
from .designs import DESIGN_NAMES, DESIGNS, proposition_for
from .errors import CertificateFormatError, KernelError, LimitError, MatrixShapeError, RationalParseError
from .rationals import format_rational, parse_rational
from .verdict import Claim, Proposition, Verdict

# The file functions (and through them sympy) load on first use: a command that only parses its arguments
# (``workbench --version``) needs none of it.
_FROM_FILES = ("FORMAT", "parse_certificate", "parse_json", "read_certificate", "verify_certificate")


def __getattr__(name: str):
    if name in _FROM_FILES:
        from . import files
        return getattr(files, name)
    raise AttributeError(f"module 'certificates' has no attribute {name!r}")

__all__ = ["Claim", "Proposition", "Verdict", "FORMAT", "DESIGNS", "DESIGN_NAMES", "proposition_for",
           "parse_certificate", "parse_json", "read_certificate", "verify_certificate",
           "KernelError", "CertificateFormatError", "LimitError", "MatrixShapeError", "RationalParseError",
           "format_rational", "parse_rational"]
