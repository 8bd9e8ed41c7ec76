"""synth — design and analysis of fault-tolerant tendon-driven manipulators.

>>> from synth import analyse
>>> a = analyse([[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]])
>>> a.fault_tolerance
1
"""
__version__ = "0.1.0"

from synth.analysis.analyse import Analysis, analyse  # noqa: E402
from synth.analysis.capacity import capacity_profile  # noqa: E402
from synth.errors import InputError, SolverError, SynthError  # noqa: E402
from synth.problem.design import Design, Limits, load_design, parse_matrix, write_design  # noqa: E402
from synth.signs.chirotope import fatal_sets, fault_tolerance_from_signs  # noqa: E402
from synth.signs.minors import compute_minors  # noqa: E402

__all__ = ["Analysis", "Design", "InputError", "Limits", "SolverError", "SynthError", "analyse",
           "capacity_profile", "compute_minors", "fatal_sets", "fault_tolerance_from_signs",
           "load_design", "parse_matrix", "write_design"]
