"""The sign patterns printed in Sheu & Lee, as published (results to compare with).

These are the paper's *answers*, kept only to tell a user whether a matrix
satisfies them and to check that synth's own search finds them; no search
or test count is derived from them.
"""
from __future__ import annotations

from synth.signs.combinatorics import parse_label

# (dof, tendons, {minor label: sign})
_TEXT = {
    "(10)": (2, 5, "D12>0 D13>0 D14<0 D15<0 D23<0 D24>0 D25>0 D34<0 D35>0"),
    "(11)": (2, 5, "D12>0 D13>0 D14<0 D15<0 D23<0 D24>0 D25>0 D34>0 D35<0"),
    "(17)": (3, 7, "D123>0 D124>0 D145>0 D135>0 D136>0 D234>0 D246>0 D134>0 D147>0 "
                   "D125<0 D126<0 D137<0 D235<0 D245<0 D236<0 D346<0 D347<0"),
    "(18)": (3, 7, "D123>0 D124>0 D145>0 D135>0 D136>0 D234>0 D246>0 D137>0 D347>0 "
                   "D125<0 D126<0 D235<0 D245<0 D236<0 D346<0 D134<0 D147<0"),
}

#: The five minors the paper disregards in its (3, 7) search.
PAPER_DROPPED_3_7 = ("127", "146", "237", "247", "345")


def _parse(text: str, m: int) -> dict[tuple[int, ...], int]:
    out = {}
    for tok in text.split():
        lab, sgn = (tok[:-2], 1) if tok.endswith(">0") else (tok[:-2], -1)
        out[parse_label(lab, m)] = sgn
    return out


NAMED_PATTERNS: dict[str, tuple[int, int, dict[tuple[int, ...], int]]] = {
    k: (n, m, _parse(t, m)) for k, (n, m, t) in _TEXT.items()
}


def match_named(signs_by_set: dict[tuple[int, ...], int], n: int, m: int) -> dict[str, str]:
    """For each named pattern of this shape: "yes", "negated" (−pattern holds) or "no"."""
    out = {}
    for name, (pn, pm, pat) in NAMED_PATTERNS.items():
        if (pn, pm) != (n, m):
            continue
        if all(signs_by_set[S] == s for S, s in pat.items()):
            out[name] = "yes"
        elif all(signs_by_set[S] == -s for S, s in pat.items()):
            out[name] = "negated"
        else:
            out[name] = "no"
    return out


def pattern_name(pattern: dict, n: int, m: int) -> str:
    """The paper's name of ``pattern`` ("(17)") when it is one of the printed patterns, else ""."""
    for name, (pn, pm, pat) in NAMED_PATTERNS.items():
        if (pn, pm) == (n, m) and pat == pattern:
            return name
    return ""
