"""Fingertip force sets: F = { f : Jᵀf = B t, t_min ≤ t ≤ t_max } and what survives tendon losses.

At a site with translational Jacobian J (d × n over the chosen joints; d = 3 for a site, 2 for a
planar chain) static balance gives Jᵀf = B t for the force f the site exerts on the world. The
torques the tendons make form the zonotope Z = B·[t_min, t_max] ⊂ Rⁿ, and

    F = { f : Jᵀf ∈ Z }

is the section of Z by the range of Jᵀ, read in force coordinates. **H-representation.** Every
facet of Z is normal to the hyperplane spanned by n − 1 independent generators (columns of B); for
such a unit normal c the support of Z is h(c) = Σ_j max(t_min,j c·b_j, t_max,j c·b_j), so

    Z = { τ : c·τ ≤ h(c) for every such ±c }   and   F = { f : (J c)·f ≤ h(c) }.

This holds for any n and d (Jᵀ square or not): a section keeps only the inequalities. When the
generators left after a loss span less than Rⁿ, the normals are taken inside their span and
the directions normal to it become equalities (the set is then flat, or empty).

**Losses.** A broken tendon carries no tension at all: its generator is dropped. The set
*robust* to k losses is the intersection of the sets after every loss of at most k tendons (with
t_min = 0 the losses of exactly k already give it; with t_min > 0 losing a tendon can enlarge
the set, so the smaller losses are included): its H-representation is the union of theirs.

**Vertices and volume.** The vertices are the intersections of the halfspaces
(``scipy.spatial.HalfspaceIntersection`` from an interior point: the origin when it is strictly
inside, else the Chebyshev centre by an LP), the volume that of their convex hull.
:func:`synth.forces.verify.verify_force_set` proves both independently.

>>> import numpy as np
>>> J = np.eye(2); B = np.array([[1.0, -1.0, 0.0, 0.0], [0.0, 0.0, 1.0, -1.0]])
>>> s = force_set(J, B, np.zeros(4), np.ones(4))
>>> round(s.volume, 12), round(s.radius, 12)
(4.0, 1.0)
>>> force_set(J, B, np.zeros(4), np.ones(4), lost=(0,)).radius
0.0
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import combinations

import numpy as np

from synth.errors import InputError

#: Singular values of a generator set below RANK_TOL × its largest are zero (the span is smaller):
#: MuJoCo's moment arms are rounded to 12 significant digits and a design file's are exact, so a
#: genuine direction is far above 1e-10 of the largest and rounding far below it.
RANK_TOL = 1e-10

#: A facet normal (cofactors of n − 1 generators) whose length is at most NORMAL_TOL × the product
#: of their lengths (Hadamard's bound) comes from dependent generators and gives no facet; the
#: cofactors' rounding is about n·eps ≈ 1e-15 of that bound.
NORMAL_TOL = 1e-10

#: Lengths (radii, distances, vertex coordinates) within LENGTH_TOL × the force scale of the set
#: (the largest force any tension can balance, :func:`force_scale`) are the same: sums of m
#: float terms carry a few ulps of that scale. A set whose inscribed Chebyshev ball is smaller
#: than this is flat (volume 0).
LENGTH_TOL = 1e-9

#: Most halfspaces one set may have (a robust set's are the union of its losses'): each costs a
#: row of a d-column table; 2·C(m, n−1) per loss, so a 4 × 7 finger's robust set to one loss has
#: 350 and 8 × 16 with two losses about 1.5 million.
MAX_HALFSPACES = 2_000_000


@dataclass(frozen=True)
class ForceSet:
    """One force set: its halfspaces A f ≤ b, vertices, volume and the radius of the ball inside.

    ``lost`` is the broken tendons (0-based; () intact). ``robust_to`` is k for the set robust to
    every loss of at most k tendons (then ``lost`` is ()), else None. ``radius`` is the radius of the
    largest origin-centred ball inside (0 when the origin is on the boundary, negative when it is
    outside: minus the largest distance of the origin beyond a facet plane). A ``flat`` set has no
    interior (volume 0; no vertices listed); an ``empty`` one has no point at all.
    """

    lost: tuple[int, ...]
    A: np.ndarray
    b: np.ndarray
    vertices: np.ndarray
    volume: float
    radius: float
    flat: bool
    empty: bool
    scale: float
    robust_to: int | None = None
    interior: np.ndarray | None = None

    @property
    def dim(self) -> int:
        return self.A.shape[1]

    def contains(self, f, tol: float | None = None) -> bool:
        """Whether f satisfies every halfspace (within ``tol``, default LENGTH_TOL × the scale)."""
        f = np.asarray(f, dtype=float)
        t = LENGTH_TOL * self.scale if tol is None else tol
        n = np.linalg.norm(self.A, axis=1)
        return bool(np.all(self.A @ f - self.b <= t * np.maximum(n, 1e-300)))


def force_scale(J: np.ndarray, B: np.ndarray, hi: np.ndarray, lo: np.ndarray | None = None) -> float:
    """An upper bound on ‖f‖ over F: Σ_j max|t_j|·‖b_j‖ / σ_min(Jᵀ) (‖Jᵀf‖ ≥ σ_min‖f‖, ‖Bt‖ ≤ Σ|t_j|‖b_j‖)."""
    top = np.maximum(np.abs(hi), 0 if lo is None else np.abs(lo))
    tau = float((top * np.linalg.norm(B, axis=0)).sum())
    s = np.linalg.svd(J, compute_uv=False)
    smin = float(s.min()) if s.size else 0.0
    return tau / smin if smin > 0 else math.inf


def check_inputs(J, B, lo, hi) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Arrays of the right shapes and values, or an InputError naming what is wrong."""
    J = np.atleast_2d(np.asarray(J, dtype=float))
    B = np.atleast_2d(np.asarray(B, dtype=float))
    if J.ndim != 2 or B.ndim != 2:
        raise InputError("jacobian and structure matrix must be 2-D arrays", params=("jacobian",))
    d, n = J.shape
    if B.shape[0] != n:
        raise InputError(f"jacobian: {d} × {n} (force dimensions × joints) but the structure matrix has "
                         f"{B.shape[0]} joint rows; give one Jacobian column per joint row of B",
                         params=("jacobian",))
    if d not in (1, 2, 3):
        raise InputError(f"jacobian: {d} rows; a site's force has 2 (planar) or 3 components", params=("jacobian",))
    m = B.shape[1]
    lo = np.broadcast_to(np.asarray(lo, dtype=float), (m,)).copy() if np.ndim(lo) == 0 else np.asarray(lo, float)
    hi = np.broadcast_to(np.asarray(hi, dtype=float), (m,)).copy() if np.ndim(hi) == 0 else np.asarray(hi, float)
    if lo.shape != (m,) or hi.shape != (m,):
        raise InputError(f"tension limits: expected {m} values (one per tendon), got {lo.size} and {hi.size}",
                         params=("tension_min", "tension_max"))
    for what, x in (("jacobian", J), ("structure matrix", B), ("tension_min", lo), ("tension_max", hi)):
        if not np.all(np.isfinite(x)):
            raise InputError(f"{what}: every entry must be a finite number", params=(what.replace(" ", "_"),))
    if np.any(lo < 0) or np.any(hi <= lo):
        j = int(np.flatnonzero((lo < 0) | (hi <= lo))[0])
        raise InputError(f"tension limits of tendon {j + 1}: need 0 <= tension_min < tension_max, got "
                         f"[{lo[j]:g}, {hi[j]:g}]", params=("tension_min", "tension_max"))
    if np.linalg.matrix_rank(J, tol=RANK_TOL * max(float(np.abs(J).max(initial=0.0)), 1e-300)) < d:
        raise InputError(f"jacobian: rank below {d}: the site cannot move along some force direction, where the "
                         "force the joints balance is unbounded; use the plane the site moves in (a planar chain "
                         "has a 2-row Jacobian) or more joints", params=("jacobian",))
    return J, B, lo, hi


def cofactor_normals(G: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals of the hyperplanes spanned by (r − 1)-subsets of the columns of G (r × p).

    Returns (normals (H × r), subsets (H × (r − 1)) of column indices); dependent subsets are left out.
    """
    r, p = G.shape
    if r == 1:
        return np.ones((1, 1)), np.zeros((1, 0), dtype=np.intp)
    subs = np.array(list(combinations(range(p), r - 1)), dtype=np.intp).reshape(-1, r - 1)
    if len(subs) == 0:
        return np.zeros((0, r)), subs
    M = G.T[subs].transpose(0, 2, 1)                       # (H, r, r−1)
    C = np.empty((len(subs), r))
    for i in range(r):
        Mi = np.delete(M, i, axis=1)
        C[:, i] = (-1) ** i * np.linalg.det(Mi)
    had = np.prod(np.linalg.norm(G, axis=0)[subs], axis=1)
    nrm = np.linalg.norm(C, axis=1)
    keep = nrm > NORMAL_TOL * np.maximum(had, 1e-300)
    return C[keep] / nrm[keep, None], subs[keep]


def support(C: np.ndarray, G: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """h(c) = max over lo ≤ t ≤ hi of c·(G t) = Σ_j max(lo_j c·g_j, hi_j c·g_j), for every row c of C."""
    X = C @ G
    return np.maximum(X * hi, X * lo).sum(axis=1)


def zonotope_halfspaces(B: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                        alive: list[int] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Halfspaces (C, h), C τ ≤ h, of Z = {B t : lo ≤ t ≤ hi} over the columns ``alive`` (default all).

    Full-dimensional Z: ± the unit normals of (n − 1)-subsets. Otherwise the normals inside the
    span of the columns, and ± a basis of its orthogonal complement with h = 0 (equalities).
    """
    n, m = B.shape
    alive = list(range(m)) if alive is None else list(alive)
    G, l, u = B[:, alive], lo[alive], hi[alive]
    if not alive:
        E = np.eye(n)
        return np.vstack([E, -E]), np.zeros(2 * n)
    U, s, _ = np.linalg.svd(G, full_matrices=True)
    r = int((s > RANK_TOL * max(float(s.max(initial=0.0)), 1e-300)).sum())
    rows, rhs = [], []
    if r > 0:
        Ur = U[:, :r]
        N, _ = cofactor_normals(Ur.T @ G)
        if len(N):
            Cf = N @ Ur.T                                       # back to Rⁿ (unit: Ur orthonormal)
            Cf = np.vstack([Cf, -Cf])
            rows.append(Cf)
            rhs.append(support(Cf, G, l, u))
    if r < n:
        W = U[:, r:].T
        rows += [W, -W]
        rhs += [np.zeros(n - r), np.zeros(n - r)]
    return np.vstack(rows), np.concatenate(rhs)


def force_halfspaces(J: np.ndarray, B: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                     lost: tuple[int, ...] = ()) -> tuple[np.ndarray, np.ndarray]:
    """Halfspaces (A, b), A f ≤ b, of the force set after losing the tendons ``lost``."""
    alive = [j for j in range(B.shape[1]) if j not in set(lost)]
    C, h = zonotope_halfspaces(B, lo, hi, alive)
    return C @ J.T, h


def _chebyshev(A: np.ndarray, b: np.ndarray, scale: float):
    """(centre, radius) of the largest ball inside A f ≤ b (radius capped at 2·scale), or None if empty."""
    from scipy.optimize import linprog

    d = A.shape[1]
    nrm = np.linalg.norm(A, axis=1)
    res = linprog(np.r_[np.zeros(d), -1.0], A_ub=np.c_[A, nrm], b_ub=b,
                  bounds=[(None, None)] * d + [(None, 2 * scale)], method="highs")
    if res.status == 2:
        return None
    if res.status != 0:          # pragma: no cover - HiGHS on a bounded, small LP
        from synth.errors import SolverError
        raise SolverError(f"force set: the Chebyshev-centre LP returned status {res.status} ({res.message})")
    return res.x[:d], float(res.x[d])


#: An interior point found without an LP (:func:`_interior_from_hint`) is used only when it lies
#: at least INTERIOR_DEPTH × the force scale inside every halfspace: qhull's dual transform divides
#: by that depth, and a shallower point goes to the Chebyshev LP instead.
INTERIOR_DEPTH = 1e-6


def _interior_from_hint(A: np.ndarray, b: np.ndarray, nrm: np.ndarray, hint: np.ndarray, scale: float):
    """A point deep inside {A f ≤ b} ∋ 0 from points ``hint`` of a larger set (the intact vertices).

    Each hint v is pulled towards the origin until it satisfies every halfspace (the set is convex
    and holds 0); the mean of those points and the origin is inside their hull, so inside the set,
    and strictly inside when they span it. None when it is not deep enough.
    """
    if hint is None or len(hint) == 0:
        return None
    P = hint @ A.T                                        # (V, K)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(P > 0, np.maximum(b, 0.0)[None, :] / P, np.inf)
    alpha = np.minimum(1.0, ratio.min(axis=1))
    pts = hint * alpha[:, None]
    c = pts.sum(axis=0) / (len(pts) + 1)
    depth = float(((b - A @ c) / nrm).min())
    return c if depth > INTERIOR_DEPTH * scale else None


def polytope_from_halfspaces(A: np.ndarray, b: np.ndarray, scale: float, lost=(), robust_to=None,
                             hint: np.ndarray | None = None) -> ForceSet:
    """Vertices, volume and inscribed radius of {f : A f ≤ b} (bounded; ``scale`` bounds ‖f‖).

    ``hint``: points of a set containing this one (the intact vertices), used to find an interior
    point without an LP when the origin is on the boundary.
    """
    from scipy.spatial import ConvexHull, HalfspaceIntersection
    from scipy.spatial import QhullError

    d = A.shape[1]
    tol = LENGTH_TOL * scale
    nrm = np.linalg.norm(A, axis=1)
    null = nrm <= RANK_TOL * max(float(nrm.max(initial=0.0)), 1e-300)
    none = np.zeros((0, d))
    if np.any(b[null] < -tol):            # 0·f ≤ b < 0: no force at all
        return ForceSet(tuple(lost), A, b, none, 0.0, -math.inf, True, True, scale, robust_to)
    A, b, nrm = A[~null], b[~null], nrm[~null]
    dist = b / nrm
    radius = float(dist.min()) if len(dist) else math.inf
    if abs(radius) <= tol:
        radius = 0.0
    inner = _interior_from_hint(A, b, nrm, hint, scale) if -tol <= radius <= tol else None
    if radius > tol:
        centre, cheb = np.zeros(d), radius
    elif inner is not None:
        centre, cheb = inner, INTERIOR_DEPTH * scale
    else:
        ch = _chebyshev(A, b, scale)
        if ch is None:
            return ForceSet(tuple(lost), A, b, none, 0.0, radius, True, True, scale, robust_to)
        centre, cheb = ch
        if cheb < -tol:
            return ForceSet(tuple(lost), A, b, none, 0.0, radius, True, True, scale, robust_to)
    if cheb <= tol:
        return ForceSet(tuple(lost), A, b, none, 0.0, radius, True, False, scale, robust_to, centre)
    if d == 1:                                           # an interval (qhull needs 2 dimensions)
        a = A[:, 0]
        top, bot = float((b[a > 0] / a[a > 0]).min()), float((b[a < 0] / a[a < 0]).max())
        return ForceSet(tuple(lost), A, b, np.array([[bot], [top]]), top - bot, radius, False, False, scale,
                        robust_to, centre)
    # normalised rows: qhull's dual transform then sees distances of comparable size
    H = np.c_[A / nrm[:, None], -b / nrm]
    try:
        hs = HalfspaceIntersection(H, centre)
        V = hs.intersections
        V = V[np.all(np.isfinite(V), axis=1)]
        hull = ConvexHull(V)
    except (QhullError, ValueError):
        return ForceSet(tuple(lost), A, b, none, 0.0, radius, True, False, scale, robust_to, centre)
    V = V[hull.vertices]
    return ForceSet(tuple(lost), A, b, V, float(hull.volume), radius, False, False, scale, robust_to, centre)


def force_set(J, B, lo, hi, lost: tuple[int, ...] = ()) -> ForceSet:
    """The force set after losing the tendons ``lost`` (0-based; () intact).

    Parameters
    ----------
    J : the site's translational Jacobian, d × n (d = 2 or 3 force components, n joints).
    B : the structure matrix, n × m (torque per unit tension).
    lo, hi : tension limits, scalars or one per tendon (0 ≤ lo < hi).
    lost : broken tendons; their generators are dropped.

    Returns
    -------
    ForceSet : halfspaces, vertices, volume, radius of the ball inside.
    """
    J, B, lo, hi = check_inputs(J, B, lo, hi)
    A, b = force_halfspaces(J, B, lo, hi, tuple(lost))
    return polytope_from_halfspaces(A, b, force_scale(J, B, hi, lo), lost=tuple(sorted(lost)))


def losses(m: int, k: int, exactly: bool = False) -> list[tuple[int, ...]]:
    """Every loss of at most ``k`` of ``m`` tendons (or exactly ``k``), () first."""
    sizes = [k] if exactly else range(k + 1)
    return [L for s in sizes for L in combinations(range(m), s)]


def robust_halfspaces(J, B, lo, hi, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Halfspaces of the set robust to every loss of at most ``k`` tendons: the union of theirs."""
    Ls = losses(B.shape[1], k)
    total = sum(2 * math.comb(B.shape[1] - len(L), B.shape[0] - 1) for L in Ls)
    if total > MAX_HALFSPACES:
        raise InputError(f"faults: the set robust to {k} losses has about {total:,} halfspaces, more than "
                         f"{MAX_HALFSPACES:,}; give fewer faults or fewer tendons", params=("faults",))
    parts = [force_halfspaces(J, B, lo, hi, L) for L in Ls]
    A = np.vstack([p[0] for p in parts])
    b = np.concatenate([p[1] for p in parts])
    return A, b


def robust_force_set(J, B, lo, hi, k: int = 1) -> ForceSet:
    """The forces the site is sure to exert after any loss of at most ``k`` tendons (an intersection)."""
    J, B, lo, hi = check_inputs(J, B, lo, hi)
    if not isinstance(k, int) or isinstance(k, bool) or not 0 <= k <= B.shape[1]:
        raise InputError(f"faults: expected an integer from 0 to {B.shape[1]}, got {k!r}", params=("faults",))
    A, b = robust_halfspaces(J, B, lo, hi, k)
    return polytope_from_halfspaces(A, b, force_scale(J, B, hi, lo), robust_to=k)
