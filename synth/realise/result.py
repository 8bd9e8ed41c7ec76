"""The realiser's result: :class:`Realisation`."""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from synth.problem.design import Limits
from synth.status import SOLUTION_PRESENT, Status
from synth.verify.checks import Verification


@dataclass(frozen=True)
class Realisation:
    """Result of :func:`synth.realise`.

    ``status`` is :attr:`Status.REALISED` (``matrix`` holds, exactly, every sign of
    ``pattern`` — checked by :func:`synth.verify.verify_signs`), :attr:`Status.NOT_REALISED`
    (no matrix found within the limits; says nothing about existence),
    :attr:`Status.NOT_CHIROTOPE` (the pattern violates a three-term Grassmann–Plücker
    relation: no real matrix can have it) or :attr:`Status.SCREENED` (``screen=True``: the best
    float matrix in ``float_matrix`` with its float figures, a ranking, not a design).
    """

    status: Status
    dof: int
    tendons: int
    pattern: dict[tuple[int, ...], int]
    matrix: tuple[tuple[Fraction, ...], ...] | None
    minor_margin: float | None            # min |D_S| over the pattern's minors (all minors if none)
    capacity_radius: float | None         # tensions in [t_min, t_max], nothing broken
    fault_tolerant_capacity: float | None  # min over ≤ f failures
    torque_box_scale: float | None        # only for objective="torque_box"
    objective: str
    faults: int
    limits: Limits
    seed: int
    starts_tried: int
    iterations: int
    seconds: float
    message: str
    verification: Verification | None = None
    gp_violation: tuple | None = None     # (A, a, b, c, d) 0-based for "not_chirotope"
    float_matrix: np.ndarray | None = None   # "screened" (``screen=True``): the float matrix only

    @property
    def ok(self) -> bool:
        return self.status in SOLUTION_PRESENT

    def matrix_float(self) -> np.ndarray | None:
        if self.matrix is None:
            return None if self.float_matrix is None else np.array(self.float_matrix, float)
        return np.array([[float(x) for x in r] for r in self.matrix])
