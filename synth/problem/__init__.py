"""Stage 1 — the problem: design files, limits, exact matrices, the validated problem spec.

Modules: :mod:`~synth.problem.spec` (:class:`ProblemSpec`, validated once), :mod:`~synth.problem.design`
(design files, :class:`Limits`), :mod:`~synth.problem.patterns` (minor-sign patterns as text).
"""
from synth.problem.design import Design, Limits, load_design, parse_matrix, write_design
from synth.problem.patterns import parse_pattern
from synth.problem.spec import ProblemSpec, parse_routing

__all__ = ["Design", "Limits", "ProblemSpec", "load_design", "parse_matrix", "parse_pattern", "parse_routing",
           "write_design"]
