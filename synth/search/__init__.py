"""Stage 3 — search: SAT/SMT enumeration of sign patterns, with symmetry reduction.

Modules: :mod:`~synth.search.encoding` (the criteria as clauses and cardinalities),
:mod:`~synth.search.backends` (SAT and z3 solvers behind one interface),
:mod:`~synth.search.enumerate` (:func:`enumerate_patterns`: counts, classes, representatives;
the paper's criterion against the exact one). Tuning: :class:`synth.settings.SearchSettings`.
"""
from synth.search.backends import BACKENDS, interrupt_searches, make_backend
from synth.search.encoding import Encoding, add_symmetry_breaking, encode, encode_exact, encode_paper
from synth.search.enumerate import (
    OrbitAnalyser,
    PatternSearch,
    compare_with_paper,
    enumerate_patterns,
    exact_extension_exists,
    find_pattern,
    parse_drop,
)

__all__ = ["BACKENDS", "Encoding", "OrbitAnalyser", "PatternSearch", "add_symmetry_breaking", "compare_with_paper",
           "encode", "encode_exact", "encode_paper", "enumerate_patterns", "exact_extension_exists", "find_pattern",
           "interrupt_searches", "make_backend", "parse_drop"]
