"""Stage 3 — search: SAT/SMT enumeration of sign patterns, with symmetry reduction.

:func:`enumerate_patterns` (:mod:`~synth.search.enumerate`); tuning: :class:`synth.settings.SearchSettings`.
"""
from synth.search.enumerate import PatternSearch, compare_with_paper, encode, enumerate_patterns, find_pattern

__all__ = ["PatternSearch", "compare_with_paper", "encode", "enumerate_patterns", "find_pattern"]
