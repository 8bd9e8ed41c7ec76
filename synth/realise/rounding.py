"""Rounding: the optimised float matrix becomes an exact one with short decimals, losing nothing.

The fewest decimals (of r_max) that keep the pattern, the margin and the objective (within
``RoundingSettings.loss``) are used; the last level keeps each float's own shortest decimal —
the optimised matrix itself — where entries a few ulps inside ±r_max may snap onto it within
``snap_loss``. Entries near zero are tried as exact zeros first (a tendon that skips the joint).
Every candidate is pre-screened in floating point; the exact rationals are built only for one
that passes, clipped exactly into the limits and the mask. Its signs are checked exactly later
(:func:`synth.verify.verify_signs`).
"""
from __future__ import annotations

from fractions import Fraction
from typing import TYPE_CHECKING

import numpy as np

from synth.realise.differentials import minors_and_grads
from synth.signs.exact import to_fraction
from synth.tolerances import MARGIN_KEEP, MARGIN_KEEP_ABS, OBJECTIVE_FLOOR

if TYPE_CHECKING:
    from synth.realise.setup import Setup


def round_float(Bf: np.ndarray, digits: int | None, r_max: float, r_min: float, mask: np.ndarray | None,
                fixed_min: float) -> np.ndarray:
    """:func:`round_matrix` in floating point (to pre-screen precisions cheaply)."""
    if digits is None:
        q = Bf.copy()
    else:
        unit = r_max / 10 ** digits
        q = np.round(Bf / unit) * unit
    q = np.clip(q, -r_max, r_max)
    ch = np.full(Bf.shape, "*") if mask is None else mask
    lo = max(r_min, fixed_min)
    q = np.where(ch == "0", 0.0, q)
    q = np.where((ch == "+") & (q < lo), lo, q)
    q = np.where((ch == "-") & (q > -lo), -lo, q)
    small = (ch == "*") & (r_min > 0) & (np.abs(q) < r_min)
    return np.where(small, np.where(Bf >= 0, r_min, -r_min), q)


def round_matrix(Bf: np.ndarray, digits: int | None, r_max: Fraction, r_min: Fraction, mask: np.ndarray | None,
                 fixed_min: Fraction) -> tuple[tuple[Fraction, ...], ...]:
    """Round entries to ``digits`` decimals of r_max (None: each float's shortest decimal, i.e.
    the float itself), then clip exactly into limits and mask."""
    n, m = Bf.shape
    unit = None if digits is None else r_max / 10 ** digits
    rows = []
    for i in range(n):
        row = []
        for j in range(m):
            ch = "*" if mask is None else mask[i, j]
            x = Bf[i, j]
            if ch == "0":
                row.append(Fraction(0))
                continue
            q = to_fraction(float(x)) if unit is None else Fraction(round(x / float(unit))) * unit
            if q > r_max:
                q = r_max
            if q < -r_max:
                q = -r_max
            lo = max(r_min, fixed_min) if ch in "+-" else r_min
            if ch == "+" and q < lo:
                q = lo
            elif ch == "-" and q > -lo:
                q = -lo
            elif ch == "*" and r_min > 0 and abs(q) < r_min:
                q = r_min if x >= 0 else -r_min
            row.append(q)
        rows.append(tuple(row))
    return tuple(rows)


def _variants(setup: "Setup", xf: np.ndarray) -> list[tuple[np.ndarray, bool]]:
    """The matrices to round, in order, each with whether it snapped entries onto ±r_max."""
    rs = setup.settings.rounding
    # entries that are nearly 0 are tried as exact zeros first (a tendon that skips the joint)
    snap = np.abs(xf) < rs.snap_zero
    if setup.mask is not None:
        snap &= (setup.mask == "*")
    snap &= setup.rmin == 0
    variants = [np.where(snap, 0.0, xf), xf] if snap.any() else [xf]
    at_bound = (np.abs(np.abs(xf) - 1.0) < rs.snap_bound) & (np.abs(xf) != 1.0)
    if at_bound.any():
        return [(np.where(at_bound, np.sign(v), v), True) for v in variants] + [(v, False) for v in variants]
    return [(v, False) for v in variants]


def keeps_design(setup: "Setup", Mf: np.ndarray, floor: float) -> bool:
    """Does the float matrix (internal units) keep the pattern's signs with margin δ, and an
    objective of at least ``floor``?"""
    if len(setup.sets):
        D = minors_and_grads(Mf, setup.sets, grads=False)[0]
        if (setup.sig * D < setup.delta * (1 - MARGIN_KEEP) + MARGIN_KEEP_ABS).any():
            return False
    return setup.objective == "margin" or setup.fac.evaluate(Mf)[0].min() >= floor


def round_design(setup: "Setup", x: np.ndarray, target: float) -> tuple[tuple[Fraction, ...], ...] | None:
    """The exact matrix (user units) for the optimised ``x`` of objective ``target``, or None when
    no rounding keeps the pattern and the margin."""
    rs = setup.settings.rounding
    R, lim = setup.R, setup.limits
    xf = x.reshape(setup.n, setup.m)
    Rf = to_fraction(float(lim.radius_max))
    rminf = to_fraction(float(lim.radius_min))
    fminf = max(rminf, Rf * to_fraction(setup.settings.mask_min_fraction))
    floor = target - rs.loss * max(abs(target), OBJECTIVE_FLOOR)
    snap_floor = target - rs.snap_loss * max(abs(target), OBJECTIVE_FLOOR)
    variants = _variants(setup, xf)
    for digits, (xv, snapped) in ((d, v) for d in tuple(rs.digits) + (None,) for v in variants):
        fl = snap_floor if (digits is None and snapped) else floor
        if not keeps_design(setup, round_float(xv * R, digits, R, float(lim.radius_min), setup.mask, float(fminf)) / R,
                            fl):
            continue        # cheap float pre-check; the exact rationals are built only for a candidate
        M = round_matrix(xv * R, digits, Rf, rminf, setup.mask, fminf)
        if keeps_design(setup, np.array([[float(q) for q in r] for r in M]) / R, fl):
            return M
    return None
