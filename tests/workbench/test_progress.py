"""Long work names its phases (workbench.progress): certify says solver, rounding and exact check; simulate says
its steps (and that the compiled loop is loaded); without a listener nothing is shown, and phases nest."""
from fractions import Fraction as F
from pathlib import Path

from workbench import load_system
from workbench.progress import listening, note, phase
from workbench.simulation import simulate
from workbench.synthesis import certify

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _heard(run):
    seen = []
    with listening(seen.append):
        run()
    return seen


def test_phases_nest_and_end_with_none():
    def run():
        with phase("outer"):
            with phase("inner"):
                note("inner, step 2")
    assert _heard(run) == ["outer", "outer > inner", "outer > inner, step 2", "outer", None]
    assert _heard(lambda: note("no phase: nothing")) == []          # control: a note outside a phase is silent


def test_certify_names_solver_rounding_and_the_exact_check():
    seen = [t for t in _heard(lambda: certify(load_system(EXAMPLES / "section6.toml"), "observer-basic")) if t]
    assert any(t.startswith("solving an SDP with CLARABEL") for t in seen)
    assert any(t.startswith("rounding the solver's candidate to 4 digits") for t in seen)
    assert any(t.endswith("> the kernel checks the observer-basic certificate exactly") for t in seen)


def test_simulate_names_its_steps_on_the_compiled_loop():
    s = load_system(EXAMPLES / "section6.toml")
    from workbench.model.signals import section6_input
    seen = [t for t in _heard(lambda: simulate(s, section6_input(100, 2), 2, F(1, 1000), engine="fast")) if t]
    assert any(t.startswith("simulating 2000 steps") for t in seen)
    short = [t for t in _heard(lambda: simulate(s, section6_input(100, 1), F(1, 10), F(1, 1000))) if t]
    assert short == []          # 100 steps: the Python loop, too short to announce
