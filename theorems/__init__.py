"""The paper, result by result: one module per statement (see each module's docstring).

Every module has ``NAME``, ``NEGATIVE`` (the hypothesis its negative control breaks),
``instances(negative=...)`` (a hypothesis strategy, valid by construction), ``hypotheses(instance)``
(exact verdicts through the kernel), ``check(instance) -> Outcome`` (the numerical conclusion with a
derived tolerance) and ``campaign(...)`` (what ``workbench theorem NAME`` and the tests run).
"""
import importlib

RESULTS = ("example1", "lemma1", "lemma2", "lemma3", "theorem4", "lemma6", "theorem5", "remark5",
           "theorem6", "theorem7", "theorem8", "theorem9", "direct_loop", "noise_iss", "noise_extended")


def module(name: str):
    """The module of result ``name``.

    Parameters
    ----------
    name : str
        One of :data:`RESULTS`.

    Returns
    -------
    types.ModuleType

    Raises
    ------
    KeyError
        For an unknown name.
    """
    if name not in RESULTS:
        raise KeyError(name)
    return importlib.import_module(f"theorems.{name}")
