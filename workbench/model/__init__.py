"""The model: systems (:mod:`.systems`), inputs (:mod:`.signals`), set-valued maps (:mod:`.mappings`),
the loop as a plain system (:mod:`.loops`) and the one place numbers change kind (:mod:`.numbers`)."""
from .loops import closed_loop_system, system_matrices
from .mappings import SeparableMap
from .numbers import exact_number, float_view
from .signals import PiecewiseAffine, parse_input_spec
from .systems import System, load_system, read_data_file, system_from_arrays, system_from_statespace

__all__ = ["closed_loop_system", "system_matrices", "SeparableMap", "exact_number", "float_view", "PiecewiseAffine",
           "parse_input_spec", "System", "load_system", "read_data_file", "system_from_arrays", "system_from_statespace"]
