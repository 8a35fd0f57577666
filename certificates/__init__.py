"""The trusted kernel: exact rational checks of certificates, and nothing else.

It imports only the standard library and sympy (DomainMatrix over QQ, FLINT-backed when
python-flint is installed); a test enforces that.  Anything it calls "verified" is true
whoever produced the witness.  Public surface:

* :func:`parse_rational`, :func:`format_rational` - strict exact numbers;
* :mod:`certificates.exact` - exact matrices and definiteness tests;
* :mod:`certificates.checks` - every claim the kernel can prove (the list is there);
* :func:`read_certificate`, :func:`verify_certificate`, :func:`write_certificate`.
"""
from .checks import Claim, Verdict
from .files import (FORMAT, CertificateFormatError, parse_certificate, read_certificate,
                    verify_certificate, write_certificate)
from .rationals import RationalParseError, format_rational, parse_rational

__all__ = ["Claim", "Verdict", "FORMAT", "CertificateFormatError", "parse_certificate",
           "read_certificate", "verify_certificate", "write_certificate", "RationalParseError",
           "format_rational", "parse_rational"]
