"""``workbench certify SYSTEM --design D [-o CERT.json|-] [--json]``: synthesize, round, recheck exactly.

Nothing is written without ``-o`` (``-o -`` writes the certificate to standard output, and the report then
goes to standard error).  Exit 0: verified; 1: no certificate (infeasible with an exact proof,
infeasible-numerical, or not-applicable: the system is outside the design's theorem); 2: bad input.
"""
from __future__ import annotations

import json
from fractions import Fraction

from ..errors import InputError
from .common import Verbosity, claims_table, common_flags, console, decimal, input_path, print_proposition, \
    write_output

__all__ = ["register", "cmd_certify", "parse_solver_options", "DESIGN_CHOICES"]

# the kernel's certificates.DESIGN_NAMES, spelled here so that the parser (and so --help) does not import the
# kernel (38 ms of imports); tests/workbench/test_cli_hygiene.py checks that the two are the same
DESIGN_CHOICES = ("observer-basic", "observer-extended", "observer-robust", "state-feedback", "closed-loop")


def parse_solver_options(items: list[str] | None) -> dict:
    """``--solver-opt KEY=VALUE`` items as keyword arguments (integers, floats, true/false, else text).

    Parameters
    ----------
    items : list of str or None
        The items.

    Returns
    -------
    dict

    Raises
    ------
    InputError
        For an item without ``=``.
    """
    out = {}
    for item in items or ():
        key, sep, text = item.partition("=")
        if not sep or not key:
            raise InputError(f"{item!r}: expected KEY=VALUE", key="--solver-opt")
        low = text.lower()
        if low in ("true", "false"):
            value = low == "true"
        else:
            try:
                value = int(text)
            except ValueError:
                try:
                    value = float(text)
                except ValueError:
                    value = text
        out[key] = value
    return out


def cmd_certify(args) -> int:
    """``workbench certify``: synthesize, round, recheck exactly, write the certificate where asked.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        0 verified, 1 otherwise.
    """
    from certificates import format_rational
    from ..model.systems import load_system
    from ..synthesis import certify

    if args.output == "-" and args.json:
        raise InputError("-o - and --json would both write to standard output; choose one", key="-o")
    system = load_system(input_path(args.system))
    import time
    t0 = time.perf_counter()
    cert = certify(system, args.design, maximize_rate=args.maximize_rate, solvers=args.solver,
                   solver_options=parse_solver_options(args.solver_opt),
                   route=None if args.route == "auto" else args.route)
    seconds = time.perf_counter() - t0
    where = None
    if args.output:
        where = write_output(args.output, lambda f: cert.save(f) if not hasattr(f, "write")
                             else f.write(json.dumps(cert.to_json(), indent=2) + "\n"))
    ok = cert.verified and cert.status == "verified"
    level = Verbosity.of(args)
    if args.json:
        obj = {"status": cert.status, "design": cert.design, "system": str(args.system), "certificate": where,
               "claims": [c.to_json() for c in (cert.verdict.claims if cert.verdict else [])],
               "margins": {k: format_rational(v) for k, v in cert.margins.items()},
               "margins_float": {k: float(v) for k, v in cert.margins.items()},
               "provenance": cert.provenance,
               # the solver's time (the SDP solves, from the provenance) and the whole synthesis with the kernel's check
               "seconds": {"solve": cert.provenance.get("solve_seconds"), "certify": round(seconds, 4)}}
        if cert.verdict is not None:
            obj["proposition"] = cert.verdict.proposition.to_json()
        if cert.route:
            obj["route"] = cert.route
        if cert.witness:
            obj["gains"] = {k: [[format_rational(x) for x in r] for r in cert.exact(k)]
                            for k in ("L", "K", "M") if k in cert.witness}
        if cert.constants and ok:
            obj["constants"] = {k: format_rational(v) for k, v in cert.constants.items()}
        print(json.dumps(obj))
        return 0 if ok else 1
    con = console(stderr=args.output == "-")
    if level >= Verbosity.NORMAL:
        con.print(f"{system.summary()}  design={cert.design}")
        if cert.verdict is not None:
            print_proposition(con, cert.verdict)
            con.print(claims_table(f"kernel verdict: {cert.status}", cert.verdict.claims, cert.margins))
        elif cert.status == "not-applicable":
            con.print(f"status: not-applicable: {cert.provenance.get('why')}")
        else:
            con.print(f"status: {cert.status} (no exact certificate of either kind was found)")
        if cert.witness:
            con.print(gains_text(cert, where, full=getattr(args, "show_gains", False)))
        if ok and cert.constants.get("mu") is not None:
            c = cert.constants
            con.print(f"closed loop (Theorem 7): |(x, e)(t)| <= {decimal(c['sigma'])} |(x, e)(0)| "
                      f"exp(-{decimal(c['mu'])} t), beta = {decimal(c['beta'])}")
        for name, r in cert.provenance.get("routes", {}).items():
            what = r.get("why") or (f"rate nu = {decimal(Fraction(r['decay_rate_lower']), rounding='down')}"
                                    if r.get("decay_rate_lower") else
                                    f"asymptote {r['asymptote']:.6g}" if r.get("asymptote") is not None
                                    else "no certificate")
            con.print(f"route {name}: {r['status']}: {what}")
    if level >= Verbosity.VERBOSE:
        sol = cert.provenance.get("solvers", {})
        con.print(f"solvers: {json.dumps(sol)}")
        con.print("provenance: " + json.dumps({k: v for k, v in cert.provenance.items()
                                                if k not in ("solvers", "routes")}, default=str))
    nu = cert.margins.get("decay_rate_lower")
    if ok and nu is not None:
        norm = {"state-feedback": "||x(t)||_Px", "closed-loop": "||xi(t)||_W" if cert.route != "direct"
                else "||xi(t)||_Pcl"}.get(cert.design, "||e(t)||_P")
        final = f"verified: {norm} <= exp(-nu t) {norm.replace('(t)', '(0)')} with nu = {decimal(nu, rounding='down')}"
        if cert.design == "observer-robust":
            final = _robust_line(cert, nu)
    else:
        final = f"{cert.status}: no certificate proves {cert.design} for this system"
    con.print(final + (f"; wrote {where}" if where and where != "<stdout>" else
                       "" if where else " (nothing written: give -o FILE to keep the certificate)"))
    return 0 if ok else 1


SMALL_GAIN = 12        # entries: a gain up to this size is printed in full, a larger one summarized


def gains_text(cert, where, *, full: bool = False) -> str:
    """The gains for the terminal: in full when small (or asked for), else shape, norm and where they are.

    Parameters
    ----------
    cert : Certificate
        The certificate.
    where : str or None
        The file it was written to.
    full : bool
        Print every entry (``--show-gains``).

    Returns
    -------
    str
    """
    import numpy as np

    parts, summarized = [], False
    for k in ("L", "K", "M"):
        if k not in cert.witness:
            continue
        g = cert.float(k)
        if full or g.size <= SMALL_GAIN:
            parts.append(f"{k} = {g.round(6).tolist()}")
        else:
            summarized = True
            parts.append(f"{k}: {g.shape[0]} x {g.shape[1]}, ||{k}||_2 = {np.linalg.norm(g, 2):.4g}, "
                         f"max |entry| = {np.max(np.abs(g)):.4g}")
    text = "   ".join(parts)
    if summarized:
        text += (f"  (exact values in {where}" if where and where != "<stdout>" else "  (write them with -o FILE")
        text += "; --show-gains prints them)"
    return text


def _robust_line(cert, nu) -> str:
    """The envelope (N2) of theorems/noise_iss.py with the proved gains, and its asymptote for the file's bounds."""
    c, s = cert.constants, cert.system
    gv, gd = c["gamma_v"], c.get("gamma_d")
    terms = [f"gamma_v v_max"] + (["gamma_d d_max"] if gd is not None else [])
    line = (f"verified: ||e(t)||_P <= exp(-nu t) ||e(0+)||_P + ({' + '.join(terms)}) (1 - exp(-nu t)) / nu with "
            f"nu = {decimal(nu, rounding='down')}, gamma_v = {decimal(gv, rounding='up')}"
            + (f", gamma_d = {decimal(gd, rounding='up')}" if gd is not None else ""))
    if cert.route == "bounded-range":
        return _bounded_range_line(cert, nu)
    if s.v_max is not None or s.d_max is not None:
        asym = (gv * (s.v_max or 0) + (gd or 0) * (s.d_max or 0)) / nu
        line += (f"; with v_max = {decimal(s.v_max or 0)}" + (f", d_max = {decimal(s.d_max or 0)}" if gd is not None
                                                              else "") + f": asymptote {decimal(asym, rounding='up')}")
    return line


def _bounded_range_line(cert, nu) -> str:
    """The envelope (N3) of theorems/noise_iss.py (the extended observer, a map of bounded range)."""
    from ..synthesis.robust import certified_asymptote

    c, s = cert.constants, cert.system
    gd = c.get("gamma_d")
    g = "gamma_v v_max" + (" + gamma_d d_max" if gd is not None else "")
    line = (f"verified: ||e(t)||_P^2 <= exp(-nu t) ||e(0)||_P^2 + (g^2 / nu + 2 kappa delta v_max) (1 - exp(-nu t)) "
            f"/ nu, g = {g}, with nu = {decimal(nu, rounding='down')}, gamma_v = {decimal(c['gamma_v'], rounding='up')}"
            + (f", gamma_d = {decimal(gd, rounding='up')}" if gd is not None else "")
            + f", kappa = {decimal(c['kappa'], rounding='up')}, delta = {decimal(c['delta'], rounding='up')}")
    if s.v_max is not None or s.d_max is not None:
        line += (f"; with v_max = {decimal(s.v_max or 1)}" + (f", d_max = {decimal(s.d_max or 1)}" if gd is not None
                                                              else "")
                 + f": asymptote {certified_asymptote(cert):.6g}")
    return line


def register(sub) -> None:
    """Add the ``certify`` command to the parser.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subcommand parsers.
    """
    c = sub.add_parser("certify", parents=[common_flags()], help="synthesize and exactly verify a certificate",
                       description="Synthesize gains and a certificate for one design by LMI, round them to exact "
                                   "rationals and recheck them with the exact kernel.  Exit 0: verified; 1: no "
                                   "certificate (the status says which kind); 2: bad input.")
    c.add_argument("system", help="system file (TOML, or JSON by its .json suffix; - reads standard input)")
    c.add_argument("--design", required=True, choices=DESIGN_CHOICES,
                   help="observer-basic (30) with K = 0; observer-extended (30); observer-robust (the basic observer "
                        "with the least proved noise and disturbance gains, [noise]/[disturbance] in the file); "
                        "state-feedback (Theorem 6); closed-loop (Theorems 7-9, or Theorem 6 on the loop)")
    c.add_argument("-o", "--output", metavar="CERT.json",
                   help="write the certificate here (- for standard output); without -o nothing is written")
    c.add_argument("--json", action="store_true", help="print the result as one JSON object on standard output")
    c.add_argument("--show-gains", action="store_true",
                   help=f"print every entry of the gains (by default a gain of more than {SMALL_GAIN} entries is "
                        "summarized: shape, norm, largest entry)")
    c.add_argument("--maximize-rate", action="store_true",
                   help="certify the largest P-norm rate nu (Q - 2 nu P >= 0) rather than the largest margin")
    c.add_argument("--route", choices=("auto", "separation", "direct", "basic", "bounded-range"), default="auto",
                   help="closed-loop: Theorems 7-9 (separation), Theorem 6 on the loop (direct); observer-robust: the "
                        "basic observer (basic) or the extended observer for a map of bounded range (bounded-range); "
                        "auto: every route that applies, the sharper certificate kept")
    c.add_argument("--solver", action="append", metavar="NAME",
                   help="cvxpy SDP solver to use (CLARABEL, SCS, MOSEK, ...; repeat to try several in order; "
                        "default CLARABEL then SCS)")
    c.add_argument("--solver-opt", action="append", metavar="KEY=VALUE",
                   help="a solver option, cvxpy's name (e.g. max_iter=500, tol_gap_abs=1e-10); repeatable")
    c.set_defaults(func=cmd_certify)
