"""Hypothesis-driven campaigns: a theorem's ``check`` over its ``instances``, with 0 violations expected,
or (negative control) a violation hypothesis must find and shrink; counterexamples as replayable files."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

__all__ = ["Outcome", "CampaignResult", "run_campaign", "campaign_for"]


@dataclass
class Outcome:
    """The conclusion on one instance: whether it holds, the worst ratios over their allowances (None where the
    result has no bound), a detail, the hypotheses checked, the steps and jumps checked, and whether the
    instance exercised what the result speaks about (``vacuous``: e.g. no jump for Lemma 6)."""
    holds: bool
    discrete_ratio: float | None = None     # worst ||e_{k+1}||_P / allowed over steps and jumps (<= 1 holds)
    continuous_ratio: float | None = None   # worst ||e(t)|| / bound (36)/(50) on the discrete trajectory
    detail: str = ""
    hypotheses: list = field(default_factory=list)
    steps: int = 0
    continuous_over_allowance: float | None = None  # the same over the scheme's allowance (<= 1 + roundoff)
    jumps: int = 0                           # jumps at t > 0 checked
    jumps_changing_e: int = 0                # those that change e = x - x_hat (the ones (47) speaks of)
    vacuous: bool = False
    accuracy: float | None = None            # e(h/16) / (e(h)/2 + floor) against the exact reference (<= 1)
    row_ratios: object = None                # per-row ratio over allowance (kept for a failing instance)
    exact_bound: float | None = None         # the continuous bound on the exact trajectory (<= 1)
    scheme: float | None = None              # the worst scheme residual over the harness's tolerance (<= 1)


@dataclass
class CampaignResult:
    """A campaign's result: examples asked and run (``shrink_calls`` are the re-runs of a failure while it is
    shrunk, not examples), violations, the worst ratios over allowance (None: the result has no bound), the
    per-example ratios, jumps checked, vacuous examples, the seed, the shrunk counterexample.

    ``worst_at[key]`` says where each worst ratio was first met: its chunk (:mod:`theorems.parallel`), the
    example's number in that chunk (from 1), the chunk's seed and its size, so that ``workbench theorem NAME
    --examples SIZE --seed SEED`` runs that chunk alone and meets the same value at the same example."""
    theorem: str
    examples: int
    violations: int
    worst_ratio: float | None
    worst_continuous_ratio: float | None
    seed: int
    negative_control: bool
    counterexample: dict | None = None
    hypothesis_failures: int = 0
    notes: list = field(default_factory=list)
    worst_continuous_over_allowance: float | None = None
    asked: int = 0
    shrink_calls: int = 0
    ratios: list = field(default_factory=list)
    jumps_checked: int = 0
    jumps_changing_e: int = 0
    vacuous: int = 0
    max_vacuous_share: float = 1.0
    worst_accuracy: float | None = None
    worst_exact_bound: float | None = None
    worst_scheme: float | None = None
    accuracy_checked: int = 0
    interrupted: bool = False            # stopped by Ctrl-C: the counts are those of the examples finished
    paths: dict = field(default_factory=dict)   # path label -> examples on it (map kinds, l > 10, theta, inputs)
    worst_at: dict = field(default_factory=dict)  # worst_* key -> where it was first met (below)

    @property
    def too_vacuous(self) -> bool:
        """More examples than the result's stated share exercised nothing it speaks about."""
        return self.examples > 0 and self.vacuous > self.max_vacuous_share * self.examples

    @property
    def passed(self) -> bool:
        """No violation and not too vacuous (positive campaign), or a violation found (negative control); an
        interrupted campaign has not passed."""
        if self.negative_control:
            return self.violations > 0
        return (self.violations == 0 and not self.hypothesis_failures and not self.too_vacuous
                and not self.interrupted)

    def to_json(self) -> dict:
        """The result as JSON data (what ``workbench theorem --json`` prints).

        Returns
        -------
        dict
        """
        return {"theorem": self.theorem, "examples": self.examples, "asked": self.asked,
                "shrink_calls": self.shrink_calls, "violations": self.violations,
                "worst_ratio": self.worst_ratio, "worst_continuous_ratio": self.worst_continuous_ratio,
                "worst_continuous_over_allowance": self.worst_continuous_over_allowance,
                "worst_accuracy": self.worst_accuracy, "accuracy_checked": self.accuracy_checked,
                "worst_exact_bound": self.worst_exact_bound, "worst_scheme": self.worst_scheme,
                "jumps_checked": self.jumps_checked, "jumps_changing_e": self.jumps_changing_e,
                "vacuous": self.vacuous,
                "max_vacuous_share": self.max_vacuous_share,
                "seed": self.seed, "negative_control": self.negative_control, "passed": self.passed,
                "hypothesis_failures": self.hypothesis_failures, "counterexample": self.counterexample,
                "notes": self.notes, "interrupted": self.interrupted, "paths": dict(sorted(self.paths.items())),
                "worst_at": {k: dict(v) for k, v in sorted(self.worst_at.items())}}


# the worst ratios of a campaign and the Outcome field each is the maximum of
WORST_FIELDS = (("worst_ratio", "discrete_ratio"), ("worst_continuous_ratio", "continuous_ratio"),
                ("worst_continuous_over_allowance", "continuous_over_allowance"), ("worst_accuracy", "accuracy"),
                ("worst_exact_bound", "exact_bound"), ("worst_scheme", "scheme"))


def raises_worst(current, value) -> bool:
    """Whether ``value`` is a new worst over ``current`` (None: no value yet); a tie keeps the earlier example."""
    return value is not None and (current is None or value > current)


class _Violation(AssertionError):
    pass


def run_campaign(name: str, strategy, check: Callable, *, examples: int = 100, seed: int = 0,
                 negative_control: bool = False, progress: Callable[[int], None] | None = None,
                 counterexample_dir: str | Path | None = None, max_vacuous_share: float = 1.0) -> CampaignResult:
    """Drive ``check(instance) -> Outcome`` over ``strategy`` with hypothesis.

    0 violations are expected, or (negative control) a violation that hypothesis must find and shrink.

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
    max_vacuous_share : float
        The share of vacuous examples above which a positive campaign fails.

    Returns
    -------
    CampaignResult
    """
    from hypothesis import HealthCheck, Phase, given, settings
    from hypothesis import seed as hseed

    from workbench.blas import single_blas_thread
    from workbench.collector import rare_collections
    from workbench.simulation.engine import compiled_loop_preferred

    from .memo import campaign_scope

    res = CampaignResult(name, 0, 0, None, None, seed, negative_control, asked=examples,
                         max_vacuous_share=max_vacuous_share)
    state = {"last_fail": None}

    # no Phase.target: hypothesis's targeted phase breeds variants of its best-scoring example, which kept the
    # paths of one example for half a campaign (theorem4, 300 examples: 157 relays, 170 with n = 1) and made the
    # vacuous share swing with the seed; the paths are drawn evenly instead (theorems/instances.py), and the
    # tightness controls (tests/theorems/test_tightness.py) show the bound checked is the theorem's
    @settings(max_examples=examples, deadline=None, database=None, derandomize=False,
              suppress_health_check=list(HealthCheck), phases=[Phase.generate, Phase.shrink],
              report_multiple_bugs=False)
    @hseed(seed)
    @given(strategy)
    def prop(inst):
        out = check(inst)
        if state["last_fail"] is not None:        # hypothesis is shrinking a failure: not a new example
            res.shrink_calls += 1
            if not out.holds:
                state["last_fail"] = (inst, out)
                raise _Violation(out.detail)
            return
        res.examples += 1
        if progress:
            progress(res.examples)
        if not negative_control and not all(c.holds for c in out.hypotheses):
            res.hypothesis_failures += 1
        for key, attr in WORST_FIELDS:
            value = getattr(out, attr)
            if raises_worst(getattr(res, key), value):
                setattr(res, key, value)
                res.worst_at[key] = {"chunk": 0, "example": res.examples, "seed": seed, "chunk_examples": examples}
        res.accuracy_checked += out.accuracy is not None
        res.jumps_checked += out.jumps
        res.jumps_changing_e += out.jumps_changing_e
        res.vacuous += bool(out.vacuous)
        for label in getattr(inst, "paths", ()):
            res.paths[label] = res.paths.get(label, 0) + 1
        if out.discrete_ratio is not None:
            res.ratios.append(float(out.discrete_ratio))
        if not out.holds:
            state["last_fail"] = (inst, out)
            raise _Violation(out.detail)

    try:
        # small dense algebra on one BLAS thread (workbench.blas); every run in the compiled loop, its load paid once;
        # the repeated certificates and simulations of hypothesis's examples computed once (theorems/memo.py); the
        # cyclic collector in larger batches (workbench.collector)
        with single_blas_thread, compiled_loop_preferred(), campaign_scope(), rare_collections:
            prop()
    except _Violation:
        pass
    except KeyboardInterrupt:     # Ctrl-C: keep what the finished examples found
        res.interrupted = True
        if state["last_fail"] is None:
            return res
    except BaseExceptionGroup:    # several distinct failures: still a violation
        pass
    if state["last_fail"] is not None:
        inst, out = state["last_fail"]
        res.violations = 1
        res.counterexample = {"detail": out.detail, "broken": getattr(inst, "broken", "")}
        if out.row_ratios is not None:
            rr = [float(v) for v in out.row_ratios]
            stride = max(1, len(rr) // 2000)
            res.counterexample["ratios"] = rr[::stride]
        if counterexample_dir is not None and hasattr(inst, "certificate") and hasattr(inst, "u"):
            from workbench.io.counterexamples import write_counterexample
            res.counterexample["files"] = write_counterexample(inst, Path(counterexample_dir))
    return res


def campaign_for(name: str, instances: Callable, check: Callable, *, replayable: bool = True,
                 max_vacuous_share: float = 1.0) -> Callable:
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
    max_vacuous_share : float
        The share of vacuous examples above which the campaign fails (1: no limit).

    Returns
    -------
    callable
    """
    def campaign(*, examples: int = 100, seed: int = 0, negative_control: bool = False, progress=None,
                 counterexample_dir=None) -> CampaignResult:
        return run_campaign(name, instances(negative=negative_control), check, examples=examples, seed=seed,
                            negative_control=negative_control, progress=progress,
                            counterexample_dir=counterexample_dir if replayable else None,
                            max_vacuous_share=max_vacuous_share)
    campaign.__doc__ = f"Property-based campaign for {name} (see the module docstring)."
    return campaign
