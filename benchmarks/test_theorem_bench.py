"""Campaign speed (issue 4): examples per second of the theorem4 campaign, n <= 4, h = 1/500 and
T = 2 (1000 steps per trajectory, plant + observer).  Goal: >= 50 examples/s on one core."""
from fractions import Fraction


from theorems import theorem4
from theorems.campaigns import run_campaign
from theorems.instances import observer_instances


def test_theorem4_campaign(benchmark):
    strategy = observer_instances(form="lure", max_dim=4)

    def thousand_steps(inst):
        inst.h = Fraction(1, 500)
        return theorem4.check(inst)

    theorem4.campaign(examples=5, seed=0)   # warm the numba cache
    res = benchmark.pedantic(run_campaign, args=("theorem4", strategy, thousand_steps),
                             kwargs={"examples": 200, "seed": 3}, rounds=1, iterations=1)
    assert res.violations == 0
    rate = res.examples / benchmark.stats.stats.median
    benchmark.extra_info["examples_per_second"] = rate
    print(f"\ntheorem4 campaign: {res.examples} examples of 1000 steps, {rate:.1f} examples/s")
