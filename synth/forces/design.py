"""Force sets of a design file with a ``[forces]`` table: a planar chain or a given site Jacobian.

::

    [forces]
    link_lengths = [0.045, 0.025, 0.02]   # planar chain (2-D force), joint 1 at the origin
    posture = [0.3, 0.6, 0.4]             # joint angles in radians (default 0)
    # or
    jacobian = [[...], [...], [...]]      # the site's Jacobian, 2 or 3 rows, one column per joint
    direction = [0, -1]                   # optional: the largest force along it

>>> fp = load_force_problem("problems/planar_finger.toml")
>>> fp.jacobian.shape, fp.design.tendons
((2, 3), 6)
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from synth.errors import InputError
from synth.forces.planar import check_links, planar_jacobian
from synth.problem.design import Design, design_from_dict, read_text_file

_KEYS = {"link_lengths", "posture", "jacobian", "direction"}


@dataclass(frozen=True)
class ForceProblem:
    """A design and its site: the Jacobian, and the chain's link lengths when it is a planar chain."""

    design: Design
    jacobian: np.ndarray
    link_lengths: tuple[float, ...] | None = None
    posture: tuple[float, ...] | None = None
    direction: tuple[float, ...] | None = None


def _numbers(v, where: str) -> list[float]:
    if not isinstance(v, list) or not v:
        raise InputError(f"{where}: expected a list of numbers")
    out = []
    for i, x in enumerate(v):
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            raise InputError(f"{where}[{i + 1}]: expected a finite number, got {x!r}")
        out.append(float(x))
    return out


def forces_from_table(tab: dict, design: Design, where: str, posture=None) -> ForceProblem:
    """Read a ``[forces]`` table for ``design`` (``posture`` overrides the table's)."""
    if not isinstance(tab, dict):
        raise InputError(f"{where}: [forces] must be a table")
    bad = set(tab) - _KEYS
    if bad:
        raise InputError(f"{where}: [forces] unknown field(s) {', '.join(sorted(bad))}; allowed: "
                         f"{', '.join(sorted(_KEYS))}")
    n = design.dof
    if ("link_lengths" in tab) == ("jacobian" in tab):
        raise InputError(f"{where}: [forces] needs link_lengths (a planar chain) or jacobian (a site's), one of them")
    direction = None
    if "direction" in tab:
        direction = tuple(_numbers(tab["direction"], f"{where}: [forces] direction"))
    if "jacobian" in tab:
        J = tab["jacobian"]
        if not isinstance(J, list) or not all(isinstance(r, list) for r in J):
            raise InputError(f"{where}: [forces] jacobian must be a list of rows (2 or 3), one column per joint")
        rows = [_numbers(r, f"{where}: [forces] jacobian row {i + 1}") for i, r in enumerate(J)]
        if len(rows) not in (2, 3) or any(len(r) != n for r in rows):
            raise InputError(f"{where}: [forces] jacobian must have 2 or 3 rows of {n} entries (one per joint)")
        if posture is not None:
            raise InputError("posture: a design file's jacobian is for one posture; give link_lengths to vary it",
                             params=("posture",))
        return ForceProblem(design, np.array(rows), None, None, direction)
    L = check_links(_numbers(tab["link_lengths"], f"{where}: [forces] link_lengths"), f"{where}: [forces] link_lengths")
    if L.size != n:
        raise InputError(f"{where}: [forces] link_lengths has {L.size} links but the design has {n} joints")
    q = posture if posture is not None else tab.get("posture", [0.0] * n)
    q = _numbers(list(q), f"{where}: [forces] posture")
    if len(q) != n:
        raise InputError(f"{where}: [forces] posture has {len(q)} angles for {n} joints")
    return ForceProblem(design, planar_jacobian(L, q), tuple(L.tolist()), tuple(q), direction)


def load_force_problem(path: str | Path, posture=None) -> ForceProblem | None:
    """The design file's force problem, or None when it has no ``[forces]`` table."""
    p = Path(path)
    text = read_text_file(p, what="design file (TOML, see problems/ for examples)")
    try:
        data = tomllib.loads(text)
    except (tomllib.TOMLDecodeError, ValueError, RecursionError) as e:
        raise InputError(f"{p}: not valid TOML ({e})") from None
    if "forces" not in data:
        return None
    d = design_from_dict(data, where=str(p))
    return forces_from_table(data["forces"], d, str(p), posture)
