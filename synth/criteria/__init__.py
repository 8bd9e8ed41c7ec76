"""Stage 2 — criteria: Boolean conditions on minor signs (the paper's, generated; and the exact one).

Modules: :mod:`~synth.criteria.generate` (the paper's rational-basis criterion, generated for any
size), :mod:`~synth.criteria.exact` (the exact criterion: chirotope and hyperplane counts),
:mod:`~synth.criteria.named` (the patterns the paper prints, to compare with).
"""
from synth.criteria.exact import exact_criterion_holds
from synth.criteria.generate import format_paper_criterion, paper_criterion_holds, paper_formula, paper_variables
from synth.criteria.named import NAMED_PATTERNS, PAPER_DROPPED_3_7, pattern_name

__all__ = ["NAMED_PATTERNS", "PAPER_DROPPED_3_7", "exact_criterion_holds", "format_paper_criterion",
           "paper_criterion_holds", "paper_formula", "paper_variables", "pattern_name"]
