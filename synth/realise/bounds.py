"""Entry bounds of the realiser (internal units, r_max = 1): radius limits and the routing mask.

Every optimiser step is boxed by :meth:`Bounds.box`: the limits themselves, the trust region,
and, for entries that must keep a pulley radius |b| >= r_min, the side their current sign is on.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Bounds:
    """Per-entry bounds of the flat matrix (row-major), internal units."""

    lo: np.ndarray
    hi: np.ndarray
    side_free: np.ndarray   # free entries that must keep |b| ≥ r_min (side fixed by the current sign)
    r_min: float

    def box(self, x: np.ndarray, rho: float):
        """(L, U): the step Δ allowed at x within radius ``rho`` (L ≤ Δ ≤ U, never empty)."""
        lo, hi = self.lo.copy(), self.hi.copy()
        if self.side_free.any():
            sf = self.side_free
            pos = x >= 0
            lo[sf & pos] = np.maximum(lo[sf & pos], self.r_min)
            hi[sf & ~pos] = np.minimum(hi[sf & ~pos], -self.r_min)
        L = np.maximum(lo - x, -rho)
        U = np.minimum(hi - x, rho)
        U = np.maximum(U, L)
        return L, U


def make_bounds(n: int, m: int, rmin: float, mask: np.ndarray | None,
                mask_min_fraction: float) -> tuple[Bounds, float]:
    """Entry bounds for radius floor ``rmin`` (units of r_max) and a routing mask.

    Returns the bounds and ``fixed_min``, the smallest |b| of an entry the mask fixes to + or −
    (``rmin``, and at least ``mask_min_fraction``: a routed tendon has a pulley of nonzero radius).
    """
    fixed_min = max(rmin, mask_min_fraction)
    N = n * m
    lo = -np.ones(N)
    hi = np.ones(N)
    side_free = np.zeros(N, dtype=bool)
    if mask is not None:
        fl = mask.ravel()
        lo[fl == "0"] = hi[fl == "0"] = 0.0
        lo[fl == "+"] = fixed_min
        hi[fl == "-"] = -fixed_min
        side_free = (fl == "*") & (rmin > 0)
    else:
        side_free[:] = rmin > 0
    return Bounds(lo, hi, side_free, rmin), fixed_min


def impose_mask(x: np.ndarray, mask: np.ndarray | None, fixed_min: float) -> np.ndarray:
    """Flat start matrices ``x`` (last axis: entries) with the mask's zeros and sides imposed, in place."""
    if mask is not None:
        fl = mask.ravel()
        x[..., fl == "0"] = 0.0
        x[..., fl == "+"] = np.maximum(np.abs(x[..., fl == "+"]), fixed_min)
        x[..., fl == "-"] = -np.maximum(np.abs(x[..., fl == "-"]), fixed_min)
    return x
