"""workbench.strategies.cached_strategy: a strategy built once draws what a new one draws.

The proposition is about campaigns: theorem5 at a fixed seed is the same campaign, field for field, whether the
instances' strategies are built once (the default) or built anew at every draw, as before they were cached."""
import math

import pytest

import theorems.instances as instances
import workbench.strategies._internal as internal


def _campaign(monkeypatch, build):
    from theorems import theorem5
    monkeypatch.setattr(internal, "cached_strategy", build)
    monkeypatch.setattr(instances, "cached_strategy", build)
    return theorem5.campaign(examples=40, seed=7)


def _fields(res) -> dict:
    return {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in vars(res).items()}


def _fresh(factory, *args, **kwargs):
    return factory(*args, **kwargs)


@pytest.mark.theorem5
def test_a_campaign_draws_the_same_with_strategies_built_once_or_anew(monkeypatch):
    cached = _campaign(monkeypatch, internal.cached_strategy)
    fresh = _campaign(monkeypatch, _fresh)
    assert cached.examples == 40
    assert _fields(cached) == _fields(fresh)


@pytest.mark.theorem5
def test_the_comparison_sees_a_strategy_that_draws_otherwise(monkeypatch):
    """Negative control: sampled_from over the options in reverse order is another campaign."""
    from hypothesis import strategies as st

    def reversed_samples(factory, *args, **kwargs):
        if factory is st.sampled_from:
            return st.sampled_from(tuple(args[0])[::-1])
        return factory(*args, **kwargs)

    cached = _campaign(monkeypatch, internal.cached_strategy)
    other = _campaign(monkeypatch, reversed_samples)
    assert _fields(cached) != _fields(other)
