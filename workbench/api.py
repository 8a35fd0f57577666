"""The Python API as easy as the command line: :func:`simulate` and :func:`certify` take what a user has at hand.

* a system: a :class:`~workbench.model.systems.System`, or the path of a system file;
* an input: a :class:`~workbench.model.signals.PiecewiseAffine` or sine input, the command line's SPEC text
  (``"section6"``, ``"step:1:2"``, ``"zero"``, a file), or a constant (a number or one per channel);
* an observer or a controller: a :class:`~workbench.synthesis.certificate.Certificate`, the path of a certificate
  file, or the gains themselves (``(L, K)``; ``(M, L, K)``);
* times and steps: exact numbers in any spelling (``"1/1000"``, ``Fraction(1, 1000)``, ``0.001`` meaning the
  decimal 1/1000).

A certificate given beside a system must be for that system (the same canonical system, contract v1.2); errors
name the parameter (``h``, ``t_end``, ``observer``), as the command line names its flags.
"""
from __future__ import annotations

from fractions import Fraction
from pathlib import Path

from .errors import InputError

__all__ = ["simulate", "certify"]


def _system(system):
    from .model.systems import System, load_system
    if isinstance(system, System):
        return system
    if isinstance(system, (str, Path)):
        return load_system(system)
    raise InputError(f"expected a System or the path of a system file, got {type(system).__name__}", key="system")


def _exact(value, key: str) -> Fraction:
    from certificates import KernelError, parse_rational

    from .model.numbers import exact_number, float_problem
    try:
        q = parse_rational(exact_number(value))
    except (KernelError, TypeError) as exc:
        raise InputError(str(exc), key=key) from None
    why = float_problem(q)
    if why:
        raise InputError(why, key=key)
    return q


def _input(u, t_end, m: int):
    from .model.signals import PiecewiseAffine, SineInput, constant, parse_input_spec
    if isinstance(u, (PiecewiseAffine, SineInput)):
        return u
    if u is None:
        return constant([0] * m)
    if isinstance(u, (str, Path)):
        return parse_input_spec(str(u), t_end=t_end, dim=m)
    import numpy as np
    values = np.atleast_1d(np.asarray(u, dtype=object)).ravel().tolist()
    if len(values) == 1 and m > 1:
        values = values * m
    if len(values) != m:
        raise InputError(f"a constant input needs {m} value(s) (m), got {len(values)}", key="u")
    return constant([_exact(v, "u") for v in values])


def _certificate_data(cert, key: str) -> dict:
    """A certificate as the kernel parses it, from a Certificate or a file."""
    import json

    from certificates import KernelError, parse_certificate, parse_json, read_certificate

    from .synthesis.certificate import Certificate
    try:
        if isinstance(cert, Certificate):
            return parse_certificate(parse_json(json.dumps(cert.to_json())))
        if isinstance(cert, (str, Path)):
            return parse_certificate(read_certificate(cert))
    except KernelError as exc:
        raise InputError(str(exc), file=str(cert) if isinstance(cert, (str, Path)) else None, key=key) from None
    raise InputError(f"expected a Certificate, a certificate file or the gains, got {type(cert).__name__}", key=key)


def _bound(data: dict, system, key: str) -> None:
    from certificates.canonical import differences
    diffs = differences(data["system"], system.parsed)
    if diffs:
        raise InputError(f"the certificate is for another system: {diffs[0]} differs", key=key)


def _gains(cert, system, key: str, names: tuple[str, ...]):
    if isinstance(cert, (tuple, list)):
        if len(cert) != len(names):
            raise InputError(f"expected the gains ({', '.join(names)})", key=key)
        return tuple(cert)
    data = _certificate_data(cert, key)
    _bound(data, system, key)
    w = data["witness"]
    if w is None or any(name not in w for name in names):
        raise InputError(f"the certificate (design {data['design']}, status {data['status']}) carries no "
                         f"{', '.join(names)}", key=key)
    from certificates import exact
    return tuple(exact.rows_of(w[name]) for name in names)


def simulate(system, u=None, t_end=None, h=None, *, observer=None, controller=None, theta=1, x0=None, xhat0=None,
             max_steps: int | None = None, **options):
    """Simulate a plant, a plant with its observer, or the certainty-equivalence loop (module docstring).

    Parameters
    ----------
    system : System or path
        The plant, or its system file.
    u : input, SPEC text, number or sequence, optional
        The input (default 0; with ``controller`` there is none).
    t_end, h : exact number
        Horizon and step (``15``, ``"1/1000"``, ``0.001``).
    observer : Certificate, path or (L, K), optional
        Simulate the observer too, with these gains (a certificate must be for ``system``).
    controller : Certificate, path or (M, L, K), optional
        Simulate the loop u = M x_hat with its observer instead (a closed-loop certificate).
    theta : exact number
        The scheme's theta, in [1/2, 1].
    x0, xhat0 : sequence of numbers, optional
        Initial states (default: the system file's).
    max_steps : int, optional
        The most grid steps allowed (``workbench.simulation.engine.MAX_STEPS`` by default).
    **options
        Passed to :func:`workbench.simulation.simulate` (``rho``, ``engine``, ...).

    Returns
    -------
    workbench.simulation.Trajectory

    Raises
    ------
    InputError
        Naming the parameter (``system``, ``u``, ``t_end``, ``h``, ``observer``, ``controller``, ...).
    """
    from .simulation import simulate as run, simulate_loop

    if t_end is None or h is None:
        raise InputError("t_end and h are required (for example simulate(s, 'section6', 15, '1/1000'))",
                         key="t_end" if t_end is None else "h")
    system = _system(system)
    t_end, h, theta = _exact(t_end, "t_end"), _exact(h, "h"), _exact(theta, "theta")
    if controller is not None:
        if observer is not None or u is not None:
            raise InputError("the loop u = M x_hat has its own input and observer: give controller alone",
                             key="controller")
        M, L, K = _gains(controller, system, "controller", ("M", "L", "K"))
        from certificates import exact
        mat = lambda g: g if hasattr(g, "shape") and not isinstance(g, list) else exact.matrix(g)
        return simulate_loop(system, mat(M), mat(L), mat(K), t_end, h, theta=theta, x0=x0, xhat0=xhat0,
                             max_steps=max_steps, **options)
    gains = None if observer is None else _gains(observer, system, "observer", ("L", "K"))
    return run(system, _input(u, t_end, system.m), t_end, h, theta=theta, x0=x0, xhat0=xhat0, observer=gains,
               max_steps=max_steps, **options)


def certify(system, design: str = "observer-basic", **options):
    """Synthesize and exactly verify a certificate (:func:`workbench.synthesis.certify`), from a System or the path
    of a system file.

    Parameters
    ----------
    system : System or path
        The plant, or its system file.
    design : str
        A design of the registry (``observer-basic``, ``observer-extended``, ``observer-robust``, ``state-feedback``,
        ``closed-loop``).
    **options
        As :func:`workbench.synthesis.certify` (``maximize_rate``, ``route``: ``separation``/``direct`` for the
        loop, ``basic``/``bounded-range`` for ``observer-robust``; ``solvers``, ``solver_options``).

    Returns
    -------
    workbench.synthesis.certificate.Certificate
    """
    from .synthesis import certify as run
    return run(_system(system), design, **options)
