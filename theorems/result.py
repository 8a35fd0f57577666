"""The shape every theorem module has (a ``typing.Protocol``; tests/theorems/test_results.py enforces it).

A module of :data:`theorems.RESULTS` reads like the paper: its docstring is the statement (with the
paper's equation numbers), the hypotheses as exact checks, the conclusion and its tolerance, and the
negative control.  Its functions:

* ``instances(negative=False)`` - a hypothesis strategy of instances valid by construction (or, with
  ``negative``, breaking exactly the hypothesis named in ``NEGATIVE``);
* ``hypotheses(instance)`` - the hypotheses as claims, the exact ones from the kernel's verdict;
* ``conclusion(evidence, instance)`` - the numerical conclusion on given evidence (a trajectory, a
  certificate, solved inclusions), an :class:`~theorems.campaigns.Outcome`;
* ``check(instance)`` - produce the evidence, then the conclusion;
* ``campaign(examples=..., seed=..., negative_control=..., progress=..., counterexample_dir=...)``.
"""
from __future__ import annotations

from typing import Protocol, runtime_checkable

__all__ = ["Result"]


@runtime_checkable
class Result(Protocol):
    """A theorem module (module docstring)."""

    NAME: str
    NEGATIVE: str

    def instances(self, *, negative: bool = False):
        """A hypothesis strategy of instances.

        Parameters
        ----------
        negative : bool
            Break exactly the hypothesis named in ``NEGATIVE``.

        Returns
        -------
        hypothesis.strategies.SearchStrategy
        """

    def hypotheses(self, instance) -> list:
        """The hypotheses as claims.

        Parameters
        ----------
        instance : object
            An instance.

        Returns
        -------
        list of certificates.Claim
        """

    def conclusion(self, evidence, instance):
        """The numerical conclusion on given evidence.

        Parameters
        ----------
        evidence : object
            A trajectory, a certificate or solved inclusions.
        instance : object
            The instance.

        Returns
        -------
        theorems.campaigns.Outcome
        """

    def check(self, instance):
        """Evidence, then conclusion.

        Parameters
        ----------
        instance : object
            An instance.

        Returns
        -------
        theorems.campaigns.Outcome
        """

    def campaign(self, *, examples: int = 100, seed: int = 0, negative_control: bool = False, progress=None,
                 counterexample_dir=None):
        """A property-based campaign.

        Parameters
        ----------
        examples : int
            How many instances.
        seed : int
            Hypothesis's seed.
        negative_control : bool
            Run the negative control (a violation must be found).
        progress : callable, optional
            Called with the number of examples done.
        counterexample_dir : path, optional
            Where a violation's files go.

        Returns
        -------
        theorems.campaigns.CampaignResult
        """
