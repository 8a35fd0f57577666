"""The bug zoo (issue 14): plausible integrator bugs, each injected alone into a scratch copy of the project,
each of which the test suite and the theorem campaigns must catch.

A bug is a list of exact source edits (an ``old`` text that must occur exactly once, and its replacement).
For each bug the zoo copies the project's tracked files to a scratch folder (numba's cache comes along for
the files the bug leaves alone), applies the edits and runs two detectors there:

* **suite**: ``python -m pytest -x -q`` on the integrator's tests (:data:`SUITE`); caught = exit code != 0;
* **campaigns**: ``python -m workbench theorem NAME --examples N --seed 1`` for each of :data:`CAMPAIGNS`;
  caught = some campaign exits != 0 (a violation of the bound, the scheme or the accuracy check).

The unpatched copy must pass both (a zoo whose detectors fail on correct code proves nothing).  A bug in the
Python reference loop alone cannot reach the campaigns (they run the compiled loop): its ``campaigns`` entry
is marked not applicable, and the suite must catch it.

Usage::

    python tools/bug_zoo.py [--workers 2] [--examples 100] [--only NAME ...] [--json FILE]
"""
from __future__ import annotations

import argparse
import contextlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SUITE = ("tests/simulation/test_accuracy.py", "tests/simulation/test_lcp.py", "tests/workbench/test_integrate.py",
         "tests/workbench/test_sine_inputs.py", "tests/workbench/test_map_definitions.py",
         "tests/theorems/test_tightness.py", "tests/workbench/test_noise.py")
CAMPAIGNS = ("theorem4", "theorem5", "lemma6", "noise_iss", "noise_extended")
ENGINE = "workbench/simulation/engine.py"
FAST = "workbench/simulation/fastloop.py"
STEPPER = "workbench/simulation/stepper.py"
SOLVER = "workbench/simulation/stepsolver.py"
MAPS = "workbench/model/mappings.py"
SIGNALS = "workbench/model/signals.py"
BOUNDS = "theorems/bounds.py"
LCP = "workbench/simulation/lcp.py"


@dataclass(frozen=True)
class Bug:
    """One injected bug: a name, what it does, its edits (path, old, new), and whether campaigns can see it."""

    name: str
    what: str
    edits: tuple[tuple[str, str, str], ...]
    campaigns_apply: bool = True


BUGS = (
    Bug("u-at-left", "the step uses u(t_k+) for u(t_{k+1}-) (average and constraint), compiled loop",
        ((ENGINE, "u_plus, u_minus = right[:-1], left[1:]", "u_plus, u_minus = right[:-1], right[:-1]"),)),
    Bug("u-at-right-plus", "the step uses u(t_{k+1}+): jumps absorbed into steps, compiled loop",
        ((ENGINE, "u_plus, u_minus = right[:-1], left[1:]", "u_plus, u_minus = right[:-1], right[1:]"),)),
    Bug("theta-half", "theta = 1 silently replaced by 1/2 (both loops)",
        ((ENGINE, "    theta_f = float(Fraction(theta))\n", "    theta_f = 0.5\n"),)),
    Bug("theta-zero", "theta forced to 0: explicit Euler (both loops)",
        ((ENGINE, "    theta_f = float(Fraction(theta))\n", "    theta_f = 0.0\n"),)),
    Bug("loose-solver", "the one-step solver's tolerance loosened to 1e-3 (both loops)",
        ((SOLVER, "SOLVER_TOL = 1e-12", "SOLVER_TOL = 1e-3"), (FAST, "SOLVER_TOL = 1e-12", "SOLVER_TOL = 1e-3"))),
    Bug("reference-u-at-left", "the Python reference loop alone uses u(t_k+) at the right end of the step",
        ((ENGINE, "um = u.float_left(t_next)", "um = u.float_right(t_prev)"),), campaigns_apply=False),
    Bug("euclidean-jump", "jumps project along H^T (Euclidean) instead of G (the metric with G^T P = H)",
        ((ENGINE, "M0 = st.part.H @ st.part.G", "M0 = st.part.H @ st.part.H.T"),
         (ENGINE, "st.part.H, st.part.E, st.part.F, st.part.G, M0,",
          "st.part.H, st.part.E, st.part.F, np.ascontiguousarray(st.part.H.T), M0,"))),
    Bug("jump-not-applied", "the plant's jump is computed and not applied (x stays inadmissible)",
        ((FAST, "                if moved:\n                    x[:] = xp", "                if moved:\n                    pass"),)),
    Bug("observer-y-explicit", "the observer's output injection uses y_k instead of y_{k+1} (theta weights swapped)",
        ((FAST, "vth[i] = theta * vm[i] + (1.0 - theta) * vp[i]", "vth[i] = (1.0 - theta) * vm[i] + theta * vp[i]"),)),
    Bug("u-like-state", "the input weighted like the state (the old scheme: u(t_{k+1}-) with theta = 1)",
        ((FAST, "uth[i] = 0.5 * (u_minus[k, i] + u_plus[k, i])", "uth[i] = u_minus[k, i]"),
         (FAST, "vth[i] = 0.5 * (vm[i] + vp[i])", "vth[i] = vm[i]"))),
    Bug("stale-step-table", "every step uses the first step length's tables (non-uniform grids go wrong)",
        ((STEPPER, "d = self.cache.get(h_exact)", "d = self.cache.get(h_exact) or next(iter(self.cache.values()), None)"),
         # the compiled loop's tables are computed together (Stepper.tables_for): the same fault there
         (STEPPER, "return [self.step_tables(h) for h in lengths]", "return [self.step_tables(lengths[0]) for h in lengths]"))),
    Bug("observer-y-pre-jump", "at a jump the observer reads the plant's output before the jump",
        ((ENGINE, 'theta_f, y_at_jumps == "post",', 'theta_f, y_at_jumps != "post",'),)),
    # issue 24: bugs in what the oracle shares with the model, paths the campaigns did not enter, a weaker harness
    Bug("relay-dead-zone-swapped", "the relay with dead zone built with width and amplitude swapped (still monotone)",
        ((MAPS, 'lambda p: relay_with_dead_zone(p["width"], p["amplitude"])',
          'lambda p: relay_with_dead_zone(p["amplitude"], p["width"])'),)),
    Bug("merge-loses-jump", "input pieces with equal slopes merged even when the value jumps (a step loses its jump)",
        ((SIGNALS, "if prev.slope == p.slope and prev.at(p.start) == p.value:", "if prev.slope == p.slope:"),)),
    Bug("theta-observer-only", "theta reaches the observer but the plant steps with theta = 1",
        ((ENGINE, "plant = Stepper(plant_part, theta_f, n_avg=u.dim)", "plant = Stepper(plant_part, 1.0, n_avg=u.dim)"),)),
    Bug("harness-rate-halved", "the harness checks ||e_{k+1}|| <= ||e_k|| / (1 + h nu / 2): a weaker bound than (36)",
        ((BOUNDS, "denom = 1.0 + dt * theta * rate\n", "denom = 1.0 + dt * theta * rate / 2\n"),), campaigns_apply=False),
    Bug("pivot-drops-F", "the Python loop's pivoting path (l > 10) forms the step's LCP without F (only there)",
        ((STEPPER, "q = self.part.H @ x_free + self.part.E @ v_minus + self.part.F",
          "q = self.part.H @ x_free + self.part.E @ v_minus + (self.part.F if self.solver.m <= 10 else 0.0)"),),
        campaigns_apply=False),
    Bug("stale-warm-start", "the pivoting LCP solver trusts the warm start: one Murty pass, no final residual check",
        ((LCP, "code = murty(M, q, active, lam, tol, MURTY_MAX_ITER)\n    if code >= 0 and lcp_residual(M, q, lam) <= tol:",
          "code = murty(M, q, active, lam, tol, 1)\n    if True:"),)),
    Bug("sine-midpoint", "a sine input read at the step's midpoint for u(t_{k+1}-) (average and constraint), not the "
        "documented trapezoid", ((SIGNALS, "        return v, v.copy()\n", "        tm = np.asarray(ints, dtype=np.float64) / D\n"
                                  "        tm[1:] = (tm[1:] + tm[:-1]) / 2\n        return v, self.sample(tm)\n"),)),
    Bug("noise-not-read", "the observer's widened input drops the noise: it reads y = C x, not C x + v",
        ((ENGINE, "obs_part = replace(obs_part, B=np.hstack([B, np.zeros((n, q)), Ly, Ly]),",
          "obs_part = replace(obs_part, B=np.hstack([B, np.zeros((n, q)), 0 * Ly, Ly]),"),), campaigns_apply=False),
    Bug("noise-gain-halved", "the noise campaign's forcing uses half the proved gains (a false envelope)",
        (("theorems/noise_iss.py", "        return float(self.gain_factor * (k[\"gamma_v\"]",
          "        return float(self.gain_factor / 2 * (k[\"gamma_v\"]"),)),
    # the envelope (N3) bounds -2 (K v)^T (w - w_hat) by 2 kappa delta v_max, at least twice what an instance can
    # reach (|w - w_hat| = a, not 2 a, when only the observer's relay switches): a doubled K v stays inside it, so
    # only the suite's row-by-row test of z_hat sees this bug
    Bug("noise-in-constraint-doubled", "the extended observer's constraint reads K (C x + 2 v): the noise enters z_hat "
        "twice", ((ENGINE, "E=np.hstack([E, np.zeros((ro, q)), Ky, Ky]))", "E=np.hstack([E, np.zeros((ro, q)), 2 * Ky, Ky]))"),),
        campaigns_apply=False),
    Bug("spread-dropped", "the extended observer's campaign checks the envelope without the kappa delta v_max term",
        (("theorems/noise_extended.py", "        return float(self.spread_factor * k[\"kappa\"]",
          "        return 0 * float(self.spread_factor * k[\"kappa\"]"),)),
    # a false rate: every campaign certificate claims 3/2 of the rate the kernel proved.  In theorem4 and lemma6 only
    # the continuous bound on the exact trajectory sees it (tools/zoo_checks.py: 12 and 30 of 100 examples, the
    # discrete bound none); the suite's tightness test pins the margin of a certificate built by hand
    Bug("rate-overstated", "the campaigns' certificates claim 3/2 of the proved rate nu (a false (36)/(50))",
        (("theorems/instances.py",
          "        cert.margins = claimed          # a negative control keeps the bound it claims (and must violate)\n"
          "    return cert\n",
          "        cert.margins = claimed          # a negative control keeps the bound it claims (and must violate)\n"
          "    if \"decay_rate_lower\" in cert.margins:\n"
          "        cert.margins[\"decay_rate_lower\"] *= Fraction(3, 2)\n"
          "    return cert\n"),)),
)


@dataclass
class Outcome:
    """What the detectors said of one bug (None: the unpatched copy)."""

    name: str
    suite_caught: bool
    campaigns_caught: bool | None      # None: not applicable
    failing: list[str] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def caught(self) -> bool:
        """Caught by every detector that applies."""
        return self.suite_caught and self.campaigns_caught is not False


def scratch_copy(dest: Path) -> None:
    """The project's tracked files (and numba's cache) copied to ``dest``, modification times kept.

    Parameters
    ----------
    dest : pathlib.Path
        An empty folder.
    """
    files = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=ROOT, capture_output=True, check=True).stdout
    for rel in files.decode().split("\0"):
        if rel and (ROOT / rel).is_file() and not (ROOT / rel).is_symlink():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / rel, dest / rel)
    if (ROOT / "examples").is_symlink():
        (dest / "examples").symlink_to(os.readlink(ROOT / "examples"))
    cache = ROOT / "workbench" / "simulation" / "__pycache__"
    if cache.is_dir():
        shutil.copytree(cache, dest / "workbench" / "simulation" / "__pycache__",
                        ignore=shutil.ignore_patterns("*.pyc"), dirs_exist_ok=True)


def apply(bug: Bug, dest: Path) -> None:
    """Apply ``bug``'s edits in ``dest``; each ``old`` text must occur exactly once.

    Parameters
    ----------
    bug : Bug
        The bug.
    dest : pathlib.Path
        A scratch copy.

    Raises
    ------
    ValueError
        When an edit does not apply (the zoo is stale: the source moved on).
    """
    for rel, old, new in bug.edits:
        f = dest / rel
        text = f.read_text()
        if text.count(old) != 1:
            raise ValueError(f"{bug.name}: {rel}: {old!r} occurs {text.count(old)} times (expected once)")
        f.write_text(text.replace(old, new))


@contextlib.contextmanager
def patched_copy(bug: Bug | None):
    """A scratch copy of the project with ``bug`` applied (None: none), removed on exit.

    Parameters
    ----------
    bug : Bug or None
        The bug.

    Yields
    ------
    pathlib.Path
        The copy's folder.
    """
    with tempfile.TemporaryDirectory(prefix="bugzoo-") as tmp:
        dest = Path(tmp)
        scratch_copy(dest)
        if bug is not None:
            apply(bug, dest)
        yield dest


def arguments(description: str) -> argparse.ArgumentParser:
    """The options of the zoo's tools: --workers, --examples (per campaign), --only (bug names), --json (a file).

    Parameters
    ----------
    description : str
        The tool's one line.

    Returns
    -------
    argparse.ArgumentParser
    """
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--examples", type=int, default=100)
    ap.add_argument("--only", nargs="*", default=None)
    ap.add_argument("--json", type=Path, default=None)
    return ap


def _run(cmd, cwd: Path) -> tuple[int, str]:
    env = dict(os.environ, PYTHONPATH=str(cwd), PYTHONDONTWRITEBYTECODE="1", HYPOTHESIS_PROFILE="ci",
               HOME=str(cwd / ".home"))
    p = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    return p.returncode, (p.stdout + p.stderr)[-4000:]


def detect(bug: Bug | None, examples: int = 100, campaigns: tuple[str, ...] = CAMPAIGNS) -> Outcome:
    """Inject ``bug`` (None: none) into a scratch copy and run the detectors there.

    Parameters
    ----------
    bug : Bug or None
        The bug.
    examples : int
        Examples per campaign.
    campaigns : tuple of str
        The campaigns to run (stopping at the first that fails; empty: the suite only).

    Returns
    -------
    Outcome
    """
    start = time.perf_counter()
    with patched_copy(bug) as dest:
        probe, where = _run([sys.executable, "-c", "import workbench; print(workbench.__file__)"], dest)
        if probe or not where.strip().startswith(str(dest)):
            raise RuntimeError(f"the scratch copy does not import its own workbench: {where.strip()}")
        failing = []
        code, _ = _run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *SUITE], dest)
        suite = code != 0
        if suite:
            failing.append("suite")
        names, campaigns = campaigns, None
        if names and (bug is None or bug.campaigns_apply):
            campaigns = False
            for name in names:
                code, _ = _run([sys.executable, "-m", "workbench", "theorem", name, "--examples", str(examples),
                                "--seed", "1", "-q"], dest)
                if code != 0:
                    campaigns = True
                    failing.append(name)
                    break
    return Outcome(bug.name if bug else "(none)", suite, campaigns, failing, time.perf_counter() - start)


def main(argv=None) -> int:
    """Run the zoo and print its table; exit 1 unless the clean copy passes and every bug is caught.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments.

    Returns
    -------
    int
    """
    args = arguments(__doc__.split("\n\n")[0]).parse_args(argv)
    bugs = [b for b in BUGS if args.only is None or b.name in args.only]
    with ThreadPoolExecutor(max_workers=args.workers) as pool:
        futures = [pool.submit(detect, None, args.examples)] + [pool.submit(detect, b, args.examples) for b in bugs]
        results = [f.result() for f in futures]
    clean, found = results[0], results[1:]
    from rich.console import Console
    from rich.table import Table
    t = Table(title="bug zoo (issue 14)")
    for col in ("bug", "suite", "campaigns", "failing", "s"):
        t.add_column(col)
    mark = lambda v: "n/a" if v is None else ("caught" if v else "MISSED")
    t.add_row("(none: must pass)", "fails!" if clean.suite_caught else "passes",
              "fails!" if clean.campaigns_caught else "passes", ", ".join(clean.failing), f"{clean.seconds:.0f}")
    for o in found:
        t.add_row(o.name, mark(o.suite_caught), mark(o.campaigns_caught), ", ".join(o.failing), f"{o.seconds:.0f}")
    Console().print(t)
    score = sum(o.caught for o in found)
    print(f"score: {score}/{len(found)} bugs caught by every detector that applies; "
          f"suite {sum(o.suite_caught for o in found)}/{len(found)}, campaigns "
          f"{sum(bool(o.campaigns_caught) for o in found)}/{sum(o.campaigns_caught is not None for o in found)}")
    if args.json:
        args.json.write_text(json.dumps([o.__dict__ for o in results], indent=1))
    ok = not clean.suite_caught and not clean.campaigns_caught and score == len(found)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
