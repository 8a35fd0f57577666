"""Shared machinery of the theorem modules: instances, exact hypotheses, discrete bounds,
hypothesis-driven campaigns with negative controls, and replayable counterexamples.

Tolerances (one place, derived, never hand-tuned):
* the one-step problems are solved to the acceptance tolerance ``SOLVER_TOL`` = 1e-12 relative
  to 1 + |q| (:mod:`workbench.integrate`); the linear algebra of a step on n <= 8 states adds
  ``(4 n^2 + 64) eps`` relative to the largest state entry;
* a pair (z, p) accepted within SOLVER_TOL of the graph perturbs the monotonicity term
  (z - z_hat)^T (p - p_hat) >= 0 of the proofs by at most 2 SOLVER_TOL (1 + |q|) |p - p_hat|, and
  ||e||^2 <= a ||e|| + b implies ||e|| <= a + sqrt(b); hence the per-step allowance
      tol_k = sqrt(lambda_max(P)) [ (SOLVER_TOL + (4 n^2 + 64) eps) S_k + sqrt(2 SOLVER_TOL Q_k |dp_k|) ]
  with S_k the largest |x|, |x_hat| entry at t_k, t_{k+1} and Q_k = 1 + max |z|, |z_hat|.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Callable

import numpy as np

from certificates import exact
from certificates import Claim
from certificates.checks import lyapunov_q
from workbench.certify import Certificate, margins_of
from workbench.integrate import SOLVER_TOL, Trajectory, simulate
from workbench.mappings import SeparableMap, is_monotone_graph
from workbench.signals import PiecewiseAffine
from workbench.systems import System

EPS = float(np.finfo(float).eps)

__all__ = ["ObserverInstance", "Outcome", "observer_certificate", "step_allowance", "check_discrete_bound",
           "continuous_ratio", "run_campaign", "campaign_for", "CampaignResult", "write_counterexample",
           "hypotheses_of_observer"]


@dataclass
class ObserverInstance:
    """Plant + observer + input + initial states + step, with the exact observer certificate."""

    system: System
    rho: SeparableMap
    certificate: Certificate
    u: PiecewiseAffine
    x0: list
    xhat0: list
    h: Fraction
    t_end: Fraction
    extended: bool = False
    y_at_jumps: str = "post"
    observer_uses_D: bool = True
    broken: str = ""                       # the hypothesis a negative control breaks
    observer_rho: SeparableMap | None = None
    gains: tuple | None = None             # (L, K) actually used, when they differ from the certificate's

    @property
    def used_gains(self) -> tuple:
        c = self.certificate
        return self.gains if self.gains is not None else (c.exact("L"), c.exact("K"))

    def simulate(self) -> Trajectory:
        return simulate(self.system, self.u, self.t_end, self.h, x0=self.x0, xhat0=self.xhat0, rho=self.rho,
                        observer=self.used_gains, observer_rho=self.observer_rho,
                        y_at_jumps=self.y_at_jumps, observer_uses_D=self.observer_uses_D)


@dataclass
class Outcome:
    holds: bool
    discrete_ratio: float = 0.0            # worst ||e_{k+1}||_P / allowed over steps and jumps
    continuous_ratio: float = 0.0          # worst ||e(t)|| / bound (36)/(50)
    detail: str = ""
    hypotheses: list = field(default_factory=list)
    steps: int = 0
    continuous_over_allowance: float = 0.0  # the same over the scheme's allowance (<= 1 + roundoff)


def observer_certificate(system: System, P, L, K, design: str) -> Certificate:
    """The exact certificate (P, L, K, Q, margins) of a constructed witness, judged by the kernel."""
    p = P if not isinstance(P, list) else exact.matrix(P)
    l_gain = L if not isinstance(L, list) else exact.matrix(L)
    k = K if not isinstance(K, list) else exact.matrix(K)
    q = lyapunov_q(system.A - l_gain * system.C, p)
    cert = Certificate(design=design, status="verified", system=system,
                       witness={"P": p, "L": l_gain, "K": k, "Q": q}, margins=margins_of(p, q))
    claimed = dict(cert.margins)
    cert.judged(failed_status="refuted")
    if not cert.margins:
        cert.margins = claimed          # a negative control keeps the bound it claims (and must violate)
    return cert


def hypotheses_of_observer(inst: ObserverInstance) -> list[Claim]:
    """The exact verdicts (kernel) and the structural checks shared by Lemmas 2-6, Theorems 4-5.
    With gains other than the certificate's (a negative control), the kernel judges those gains."""
    if inst.gains is not None:
        c = inst.certificate
        claims = list(observer_certificate(inst.system, c.witness["P"], exact.matrix(inst.gains[0]),
                                           exact.matrix(inst.gains[1]), c.design).verdict.claims)
    else:
        claims = list(inst.certificate.verdict.claims)
    claims.append(Claim("rho maximal monotone (declared; sampled)",
                        inst.rho.monotone and all(is_monotone_graph(g) for g in inst.rho.graphs)))
    return claims


def step_allowance(n: int, lam_max_p: float, states_scale: np.ndarray, q_scale: np.ndarray,
                   dp: np.ndarray) -> np.ndarray:
    """tol_k of the module docstring, per row."""
    lin = SOLVER_TOL + (4 * n * n + 64) * EPS
    return math.sqrt(lam_max_p) * (lin * states_scale + np.sqrt(2 * SOLVER_TOL * q_scale * dp))


def check_discrete_bound(traj: Trajectory, inst: ObserverInstance, *, start: int = 0) -> tuple[float, list, np.ndarray]:
    """The implicit scheme's analogue of (36)/(50) (proved in theorems/theorem4.py):
    ||e_{k+1}||_P <= ||e_k||_P / (1 + h_k mu) on steps, ||e(t+)||_P <= ||e(t-)||_P at jumps (47),
    each up to tol_k.  Returns (worst ratio ||e_{k+1}||_P / (allowed + tol_k), which is <= 1 exactly
    when every row passes; violating times; ||e||_P)."""
    c = inst.certificate
    P = c.float("P")
    mu = float(c.margins["decay_rate_lower"])
    lam = float(c.margins["lambda_max_P_upper"])
    e = traj.e
    nP = np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", e, P, e), 0.0))
    t = traj.tf
    post = traj.post_jump
    H = inst.system.num("H")
    scale_x = np.maximum(np.max(np.abs(traj.x), axis=1), np.max(np.abs(traj.xhat), axis=1))
    zq = 1 + np.maximum(np.max(np.abs(traj.x @ H.T), axis=1), np.max(np.abs(traj.xhat @ H.T), axis=1))
    dp = np.max(np.abs(traj.p - traj.phat), axis=1)
    worst, bad = 0.0, []
    n = inst.system.n
    tols = np.zeros(len(t))
    for k in range(start + 1, len(t)):
        dt = 0.0 if post[k] else t[k] - t[k - 1]
        allowed = nP[k - 1] / (1.0 + dt * mu)
        tol = step_allowance(n, lam, max(scale_x[k], scale_x[k - 1]) + 1.0, max(zq[k], zq[k - 1]), dp[k])
        tols[k] = tol
        worst = max(worst, float(nP[k] / (allowed + tol)))     # <= 1 exactly when the row passes
        if nP[k] > allowed + tol:
            bad.append(float(t[k]))
    inst._row_tolerances = tols      # for continuous_ratio(..., over_allowance=True)
    return worst, bad, nP


def continuous_ratio(traj: Trajectory, inst: ObserverInstance, start: int = 0, *,
                     over_allowance: bool = False) -> float:
    """max ||e(t)|| / (sqrt(kappa) ||e(0)|| exp(-mu t)), the bound (36)/(50) with certified constants.

    A discrete trajectory decays by prod (1 + h_k mu)^{-1} >= exp(-mu t), so its ratio may exceed 1
    by the allowance exp(mu t_k) prod_{j <= k} (1 + h_j mu)^{-1} (<= exp(mu^2 h t / 2)), which tends
    to 1 as h -> 0.  ``over_allowance`` divides by it: that ratio is <= 1 when the discrete bound holds."""
    c = inst.certificate
    mu = float(c.margins["decay_rate_lower"])
    kappa = float(c.margins["lambda_max_P_upper"] / c.margins["lambda_min_P_lower"])
    e = traj.e[start:]
    t = traj.tf[start:]
    e0 = float(np.linalg.norm(e[0]))
    if e0 == 0:
        return 0.0
    log_bound = np.log(math.sqrt(kappa) * e0) - mu * t
    norms = np.linalg.norm(e, axis=1)
    if over_allowance:
        # unrolling ||e_k||_P <= ||e_{k-1}||_P / (1 + h mu) + tol_k: ||e_k|| <= sqrt(kappa) ||e_0|| prod + sum tol_j / sqrt(lambda_min P)
        steps = np.where(traj.post_jump[start:], 0.0, np.r_[0.0, np.diff(t)])
        bound = math.sqrt(kappa) * e0 * np.cumprod(1.0 / (1.0 + steps * mu))
        tols = getattr(inst, "_row_tolerances", None)
        if tols is not None:
            bound = bound + np.cumsum(tols[start:]) / math.sqrt(float(c.margins["lambda_min_P_lower"]))
        # the float evaluation of the bound itself: a length-k product and a few operations, (k + 8) eps
        fl = 1.0 + (np.arange(len(bound)) + 8) * EPS
        return float(np.max(norms / (bound * fl)))
    with np.errstate(divide="ignore"):
        return float(np.max(np.exp(np.log(norms) - log_bound)))


# --- campaigns -------------------------------------------------------------------------------

@dataclass
class CampaignResult:
    theorem: str
    examples: int
    violations: int
    worst_ratio: float
    worst_continuous_ratio: float
    seed: int
    negative_control: bool
    counterexample: dict | None = None
    hypothesis_failures: int = 0
    notes: list = field(default_factory=list)
    worst_continuous_over_allowance: float = 0.0

    @property
    def passed(self) -> bool:
        """No violation (positive campaign), or a violation found (negative control)."""
        if self.hypothesis_failures and not self.negative_control:
            return False
        return (self.violations > 0) if self.negative_control else (self.violations == 0)

    def to_json(self) -> dict:
        return {"theorem": self.theorem, "examples": self.examples, "violations": self.violations,
                "worst_ratio": self.worst_ratio, "worst_continuous_ratio": self.worst_continuous_ratio,
                "worst_continuous_over_allowance": self.worst_continuous_over_allowance,
                "seed": self.seed, "negative_control": self.negative_control, "passed": self.passed,
                "hypothesis_failures": self.hypothesis_failures, "counterexample": self.counterexample,
                "notes": self.notes}


class _Violation(AssertionError):
    pass


def run_campaign(name: str, strategy, check: Callable, *, examples: int = 100, seed: int = 0,
                 negative_control: bool = False, progress: Callable[[int], None] | None = None,
                 counterexample_dir: str | Path | None = None) -> CampaignResult:
    """Drive ``check(instance) -> Outcome`` over ``strategy`` with hypothesis: 0 violations expected,
    or (negative control) a violation that hypothesis must find and shrink.  ``hypothesis.target``
    pushes toward the worst discrete-bound ratio."""
    from hypothesis import HealthCheck, Phase, given, settings, target
    from hypothesis import seed as hseed

    res = CampaignResult(name, 0, 0, 0.0, 0.0, seed, negative_control)
    state = {"last_fail": None}

    @settings(max_examples=examples, deadline=None, database=None, derandomize=False,
              suppress_health_check=list(HealthCheck), phases=[Phase.generate, Phase.target, Phase.shrink],
              report_multiple_bugs=False)
    @hseed(seed)
    @given(strategy)
    def prop(inst):
        out = check(inst)
        res.examples += 1
        if progress:
            progress(res.examples)
        if not negative_control and not all(c.holds for c in out.hypotheses):
            res.hypothesis_failures += 1
        res.worst_ratio = max(res.worst_ratio, out.discrete_ratio)
        res.worst_continuous_ratio = max(res.worst_continuous_ratio, out.continuous_ratio)
        res.worst_continuous_over_allowance = max(res.worst_continuous_over_allowance, out.continuous_over_allowance)
        target(float(min(out.discrete_ratio, 1e6)), label="discrete bound ratio")
        if not out.holds:
            state["last_fail"] = (inst, out)
            raise _Violation(out.detail)

    try:
        prop()
    except _Violation:
        pass
    except BaseExceptionGroup:    # several distinct failures: still a violation
        pass
    if state["last_fail"] is not None:
        inst, out = state["last_fail"]
        res.violations = 1
        res.counterexample = {"detail": out.detail, "broken": getattr(inst, "broken", "")}
        if counterexample_dir is not None and isinstance(inst, ObserverInstance):
            res.counterexample["files"] = write_counterexample(inst, Path(counterexample_dir))
    return res


def campaign_for(name: str, instances: Callable, check: Callable, *, replayable: bool = True) -> Callable:
    """The ``campaign(...)`` of a theorem module: ``instances(negative=...)`` drives ``check``."""
    def campaign(*, examples: int = 100, seed: int = 0, negative_control: bool = False, progress=None,
                 counterexample_dir=None) -> CampaignResult:
        return run_campaign(name, instances(negative=negative_control), check, examples=examples, seed=seed,
                            negative_control=negative_control, progress=progress,
                            counterexample_dir=counterexample_dir if replayable else None)
    campaign.__doc__ = f"Property-based campaign for {name} (see the module docstring)."
    return campaign


# --- counterexamples as replayable files ----------------------------------------------------------

def _toml_matrix(m) -> str:
    return "[" + ", ".join("[" + ", ".join(f'"{x}"' for x in row) + "]" for row in exact.text_rows(m)) + "]"


def write_counterexample(inst: ObserverInstance, out: Path) -> dict:
    """The shrunk counterexample as files ``workbench certify`` / ``simulate`` replay:
    system.toml, input.toml (pieces), observer.cert.json, and the command lines."""
    out.mkdir(parents=True, exist_ok=True)
    s = inst.system
    lines = [f'name = "counterexample ({inst.broken or "no hypothesis broken"})"', f'form = "{s.form}"', "",
             "[matrices]"]
    for key in ("A", "B", "C", "G", "H", "E"):
        lines.append(f"{key} = {_toml_matrix(getattr(s, key))}")
    lines.append("F = [" + ", ".join(f'"{r[0]}"' for r in exact.text_rows(s.F)) + "]")
    if s.D is not None:
        lines.append(f"D = {_toml_matrix(s.D)}")
    lines += ["", "[initial]", "x0 = [" + ", ".join(repr(float(v)) for v in inst.x0) + "]",
              "xhat0 = [" + ", ".join(repr(float(v)) for v in inst.xhat0) + "]"]
    kinds = {g.name for g in inst.rho.graphs}
    lines += ["", "# the map of the campaign (per component): " + ", ".join(g.name for g in inst.rho.graphs)]
    if s.form == "lure" and len(kinds) == 1:
        base = next(iter(kinds)).split("(")[0].split("[")[0]
        known = {"sign": "sign", "complementarity": "complementarity", "saturation": "saturation",
                 "dead_zone": "dead-zone", "normal_cone": "normal-cone-interval"}
        if base in known:
            lines += ["[mapping]", f'kind = "{known[base]}"']
    (out / "system.toml").write_text("\n".join(lines) + "\n")
    pieces = []
    for p in inst.u.pieces:
        pieces += ["[[piece]]", f'start = "{p.start}"', "value = [" + ", ".join(f'"{v}"' for v in p.value) + "]",
                   "slope = [" + ", ".join(f'"{v}"' for v in p.slope) + "]", ""]
    (out / "input.toml").write_text("\n".join(pieces))
    cert = inst.certificate
    if inst.gains is not None:     # the gains the campaign ran, which the kernel refutes
        cert = observer_certificate(s, cert.witness["P"], exact.matrix(inst.gains[0]), exact.matrix(inst.gains[1]),
                                    cert.design)
    cert.save(out / "observer.cert.json")
    cmds = {"certify": f"workbench certify {out / 'system.toml'} --design "
                       f"{'observer-extended' if inst.extended else 'observer-basic'}",
            "verify": f"workbench verify {out / 'observer.cert.json'}",
            "simulate": f"workbench simulate {out / 'system.toml'} --input {out / 'input.toml'} --t-end {inst.t_end} "
                        f"--h {inst.h} --observer {out / 'observer.cert.json'} -o {out / 'trajectory.csv'}"}
    (out / "REPLAY.md").write_text("# Replay\n\n" + "\n".join(f"    {c}" for c in cmds.values()) + "\n")
    return {"dir": str(out), **cmds}
