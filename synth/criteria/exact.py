"""The exact criterion: a uniform chirotope whose every hyperplane has ≥ k+1 tendons on each side."""
from __future__ import annotations

from math import comb

import numpy as np

from synth.criteria.generate import minor_name
from synth.signs.chirotope import (
    fault_tolerance_from_signs,
    gp_relations,
    hyperplane_sides,
    is_uniform_chirotope,
)
from synth.signs.combinatorics import label, minor_index


def exact_criterion_holds(signs: np.ndarray, n: int, m: int, faults: int = 1) -> bool:
    """Uniform chirotope and every hyperplane has ≥ faults+1 tendons strictly on each side."""
    signs = np.asarray(signs)
    return is_uniform_chirotope(signs, n, m) and fault_tolerance_from_signs(signs, n, m) >= faults


def masked_exact_criterion_holds(signs: np.ndarray, allowed, faults: int = 1) -> bool:
    """The exact criterion under a routing mask: a generic pattern of the mask (zero exactly on its
    structural zeros, GP relations with the zero terms dropped) whose every hyperplane has
    ≥ faults+1 tendons strictly on each side (:mod:`synth.signs.structural`)."""
    from synth.signs.structural import allowed_of, is_generic_pattern
    a = allowed_of(allowed)
    n, m = a.shape
    signs = np.asarray(signs)
    return is_generic_pattern(signs, a) and fault_tolerance_from_signs(signs, n, m) >= faults


def format_exact_criterion(n: int, m: int, faults: int = 1) -> str:
    """Summary of the exact criterion's constraints (the full list is long)."""
    hs = hyperplane_sides(n, m)
    lines = [f"variables: all {comb(m, n)} minors D_S (uniform: every D_S ≠ 0)",
             f"chirotope: {len(gp_relations(n, m))} three-term Grassmann–Plücker relations, e.g."]
    for r in gp_relations(n, m)[:2]:
        lines.append("    not all of one sign: " + ", ".join(
            f"{'+' if c > 0 else '-'}{minor_name(S, m)}·{minor_name(T, m)}" for c, S, T in r.terms))
    lines.append(f"hyperplanes: {len(hs.hyper)} sets of {n - 1} tendons, each with ≥ {faults + 1} of the other "
                 f"{m - n + 1} tendons strictly on each side, e.g.")
    for S, row in list(zip(hs.hyper, hs.sides))[:2]:
        terms = ", ".join(f"{'+' if f > 0 else '-'}{minor_name(minor_index(n, m).sets[p].tolist(), m)}" for _, p, f in row)
        lines.append(f"    span {{{label(S, m) or '∅'}}}: at least {faults + 1} of [{terms}] positive and "
                     f"at least {faults + 1} negative")
    return "\n".join(lines)

