"""Result statuses, shared by every stage (realise, solve, bound), and their groups.

A status is a :class:`Status` (a ``StrEnum``: it compares equal to, prints as
and is written to JSON as its value, e.g. ``"realised"``). "No design" is a
status, never an exception. Test membership in a group rather than listing
statuses (cvxpy's ``SOLUTION_PRESENT``):

>>> Status.REALISED in SOLUTION_PRESENT, Status("not_realised") in NO_SOLUTION
(True, True)
>>> f"{Status.NOT_CHIROTOPE}", Status.SOLVED == "solved"
('not_chirotope', True)
"""
from __future__ import annotations

from enum import StrEnum


class Status(StrEnum):
    """What a stage's result is."""

    #: solve: a design, verified exactly by the independent checker.
    SOLVED = "solved"
    #: realise: a matrix with every asked sign, checked exactly; bound: a size with a verified matrix.
    REALISED = "realised"
    #: realise(screen=True): a float matrix and its float figures, a ranking only (not rounded or checked).
    SCREENED = "screened"
    #: realise / solve / bound: no matrix found within the limits (says nothing about existence).
    NOT_REALISED = "not_realised"
    #: realise: the pattern violates a three-term Grassmann–Plücker relation: no real matrix has it.
    NOT_CHIROTOPE = "not_chirotope"
    #: solve: a certificate (synth.atlas: a biquadratic final polynomial, checked exactly) proves no real matrix has the pattern.
    NOT_REALISABLE = "not_realisable"
    #: solve: the criterion accepts no sign pattern for this size (the paper's criterion is only sufficient).
    NO_PATTERN = "no_pattern"
    #: bound: the solver proved that no fault-tolerant uniform chirotope of this size exists.
    INFEASIBLE = "infeasible"
    #: bound: the time limit ended the search at this size.
    TIMEOUT = "timeout"


#: A design (an exact matrix) is present.
SOLUTION_PRESENT = frozenset({Status.SOLVED, Status.REALISED})
#: A float matrix with figures is present (a design, or a screening run's ranking).
FIGURES_PRESENT = frozenset({Status.REALISED, Status.SCREENED})
#: No design was produced.
NO_SOLUTION = frozenset({Status.NOT_REALISED, Status.NOT_CHIROTOPE, Status.NOT_REALISABLE, Status.NO_PATTERN,
                         Status.INFEASIBLE, Status.TIMEOUT})
#: No design can exist: proved (a Grassmann–Plücker violation, or an exhaustive solver answer).
PROVED_IMPOSSIBLE = frozenset({Status.NOT_CHIROTOPE, Status.NOT_REALISABLE, Status.INFEASIBLE})
