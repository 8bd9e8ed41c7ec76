"""Planar chains given by their link lengths: the tip's 2 × n Jacobian at a posture.

Joint i turns link i about the end of link i − 1 (joint 1 at the origin); the absolute angle of
link i is φ_i = q_1 + … + q_i and the tip is at Σ_i l_i (cos φ_i, sin φ_i), so

    J[:, j] = Σ_{i ≥ j} l_i (−sin φ_i, cos φ_i).

>>> import numpy as np
>>> planar_jacobian([1.0, 1.0], [0.0, np.pi / 2]).round(12).tolist()
[[-1.0, -1.0], [1.0, 0.0]]
"""
from __future__ import annotations


import numpy as np

from synth.errors import InputError


def check_links(lengths, where: str = "link_lengths") -> np.ndarray:
    L = np.asarray(lengths, dtype=float).ravel() if not isinstance(lengths, (str, bytes)) else None
    if L is None or L.size == 0 or not np.all(np.isfinite(L)) or np.any(L <= 0):
        raise InputError(f"{where}: expected positive finite link lengths, one per joint, e.g. [0.045, 0.025, 0.02]",
                         params=("link_lengths",))
    return L


def planar_jacobian(lengths, angles=None) -> np.ndarray:
    """2 × n Jacobian of the tip of a planar revolute chain (angles in radians, default all 0)."""
    L = check_links(lengths)
    q = np.zeros(L.size) if angles is None else np.asarray(angles, dtype=float).ravel()
    if q.shape != L.shape or not np.all(np.isfinite(q)):
        raise InputError(f"posture: expected {L.size} finite joint angles (radians), one per link, got {q.size}",
                         params=("posture",))
    phi = np.cumsum(q)
    cx, sy = L * np.cos(phi), L * np.sin(phi)
    J = np.vstack([-np.cumsum(sy[::-1])[::-1], np.cumsum(cx[::-1])[::-1]])
    return J + 0.0


def planar_jacobians(lengths, Q: np.ndarray) -> np.ndarray:
    """Jacobians at many postures: (N, 2, n)."""
    L = check_links(lengths)
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    phi = np.cumsum(Q, axis=1)
    cx, sy = L * np.cos(phi), L * np.sin(phi)
    jx = -np.cumsum(sy[:, ::-1], axis=1)[:, ::-1]
    jy = np.cumsum(cx[:, ::-1], axis=1)[:, ::-1]
    return np.stack([jx, jy], axis=1)


