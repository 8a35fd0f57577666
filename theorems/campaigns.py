"""Hypothesis-driven campaigns: a theorem's ``check`` over its ``instances``, with 0 violations expected,
or (negative control) a violation hypothesis must find and shrink; counterexamples as replayable files."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

__all__ = ["Outcome", "CampaignResult", "run_campaign", "campaign_for"]


@dataclass
class Outcome:
    """The conclusion on one instance: whether it holds, the worst discrete and continuous ratios, a detail, the hypotheses checked and the number of steps."""
    holds: bool
    discrete_ratio: float = 0.0            # worst ||e_{k+1}||_P / allowed over steps and jumps
    continuous_ratio: float = 0.0          # worst ||e(t)|| / bound (36)/(50)
    detail: str = ""
    hypotheses: list = field(default_factory=list)
    steps: int = 0
    continuous_over_allowance: float = 0.0  # the same over the scheme's allowance (<= 1 + roundoff)


@dataclass
class CampaignResult:
    """A campaign's result: examples run, violations found, the worst ratios, the seed, the shrunk counterexample (with its replay files)."""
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
        """The result as JSON data (what ``workbench theorem --json`` prints).

        Returns
        -------
        dict
        """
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
    """Drive ``check(instance) -> Outcome`` over ``strategy`` with hypothesis.

    0 violations are expected, or (negative control) a violation that hypothesis must find and shrink;
    ``hypothesis.target`` pushes toward the worst discrete-bound ratio.

    Parameters
    ----------
    name : str
        The result.
    strategy : hypothesis.strategies.SearchStrategy
        The instances.
    check : callable
        instance -> theorems.campaigns.Outcome.
    examples : int
        How many.
    seed : int
        Hypothesis's seed.
    negative_control : bool
        A violation must be found.
    progress : callable, optional
        Called with the number of examples done.
    counterexample_dir : path, optional
        Where a violation's replay files go.

    Returns
    -------
    CampaignResult
    """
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
        if counterexample_dir is not None and hasattr(inst, "certificate") and hasattr(inst, "u"):
            from workbench.io.counterexamples import write_counterexample
            res.counterexample["files"] = write_counterexample(inst, Path(counterexample_dir))
    return res


def campaign_for(name: str, instances: Callable, check: Callable, *, replayable: bool = True) -> Callable:
    """The ``campaign(...)`` of a theorem module: ``instances(negative=...)`` drives ``check``.

    Parameters
    ----------
    name : str
        The result.
    instances : callable
        The module's ``instances``.
    check : callable
        The module's ``check``.
    replayable : bool
        Write counterexample files.

    Returns
    -------
    callable
    """
    def campaign(*, examples: int = 100, seed: int = 0, negative_control: bool = False, progress=None,
                 counterexample_dir=None) -> CampaignResult:
        return run_campaign(name, instances(negative=negative_control), check, examples=examples, seed=seed,
                            negative_control=negative_control, progress=progress,
                            counterexample_dir=counterexample_dir if replayable else None)
    campaign.__doc__ = f"Property-based campaign for {name} (see the module docstring)."
    return campaign
