"""Hypothesis strategies for the paper's objects, built valid by construction (never filtered), with
keyword-only bounds validated loudly (hypothesis's own style).  Every property test that uses them has a
negative control that breaks one hypothesis.

* :func:`observer_problems` - systems for which LMI (30) is feasible by construction (exact witness);
* :func:`infeasible_observer_problems` - H G not symmetric: no basic observer (a negative control);
* :func:`strictly_passive_triples`, :func:`grid_observer_problem`;
* :func:`monotone_graphs`, :func:`monotone_maps`, :func:`non_monotone_maps` - set-valued maps;
* :func:`monotone_map_tables` - ``[mapping]`` tables over every kind, drawn evenly;
* :func:`pac_inputs` - piecewise-AC inputs with exact breakpoints (:func:`pac_input_pieces`: their data);
  :func:`sine_channels`; :func:`step_sizes`;
* draw helpers for composites: :func:`cached_strategy`, :func:`cached_integers`, :func:`cached_sampled_from`
  (a strategy built once), :func:`integer_rows`, :func:`full_column_rank_rows`,
  :func:`positive_definite_matrix`, :func:`domain_points`, :func:`admissible_state`.
"""
from ._internal import (cached_strategy, cached_integers, cached_sampled_from, integer_rows, full_column_rank_rows, positive_definite_matrix, ObserverProblem, observer_problems, infeasible_observer_problems, strictly_passive_triples, monotone_graphs, monotone_maps, non_monotone_maps, pac_inputs, step_sizes, grid_observer_problem, decimal_observer_problem, many_contact_lcs, admissible_state, domain_points, pac_input_pieces, sine_channels, monotone_map_tables, MAP_TABLE_KINDS)

__all__ = ["cached_strategy", "cached_integers", "cached_sampled_from", "integer_rows", "full_column_rank_rows", "positive_definite_matrix", "ObserverProblem", "observer_problems", "infeasible_observer_problems", "strictly_passive_triples", "monotone_graphs", "monotone_maps", "non_monotone_maps", "pac_inputs", "step_sizes", "grid_observer_problem", "decimal_observer_problem", "many_contact_lcs", "admissible_state", "domain_points", "pac_input_pieces", "sine_channels", "monotone_map_tables", "MAP_TABLE_KINDS"]
