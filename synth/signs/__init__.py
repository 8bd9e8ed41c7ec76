"""Sign layer: exact arithmetic, minors, labels, chirotopes and their symmetry group.

Modules: :mod:`~synth.signs.exact` (rationals, exact determinants), :mod:`~synth.signs.combinatorics`
(minor labels and indices), :mod:`~synth.signs.minors` (all n×n minors, signs exact),
:mod:`~synth.signs.chirotope` (hyperplane sides, fault tolerance, fatal sets, Grassmann–Plücker
relations: everything that reads signs only), :mod:`~synth.signs.symmetry` (tendon renumbering
and global sign).
"""
from synth.signs.chirotope import (
    fatal_sets,
    fault_tolerance_from_signs,
    grassmann_plucker_violation,
    gp_relations,
    hyperplane_counts,
    is_uniform_chirotope,
)
from synth.signs.combinatorics import label, minor_index, parse_label
from synth.signs.minors import compute_minors

__all__ = ["compute_minors", "fatal_sets", "fault_tolerance_from_signs", "gp_relations", "grassmann_plucker_violation",
           "hyperplane_counts", "is_uniform_chirotope", "label", "minor_index", "parse_label"]
