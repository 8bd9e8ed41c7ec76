"""Independent checks of force sets, and the largest force along a direction with its certificate.

A :class:`synth.forces.polytope.ForceSet` is computed from its halfspaces. The checks here do not
trust that computation:

* **inner** — every listed vertex v is a force the tendons balance: one sparse LP (HiGHS) finds
  tensions t_v for all vertices at once, clipped to their limits, and the residual
  ‖Jᵀv − B t_v‖ is recomputed here and must be at most RESIDUAL_TOL × the torques involved. So
  conv(V) ⊆ F.
* **outer** — every facet w·f ≤ e of conv(V) (qhull's, from the vertices alone) is valid for F:
  by a halfspace of F parallel to it (a one-multiplier dual certificate, checked with the bound
  ‖f‖ ≤ scale), else by an LP, max w·f over {A f ≤ b} ≤ e + tol. Each halfspace
  c·Jᵀf ≤ h(c) is valid for F by the definition of the support h, so F ⊆ {A f ≤ b} ⊆ conv(V).

Together F = conv(V) within the tolerance: the volume, the vertices and the ball inside
(the smallest facet distance of conv(V), a lower bound, against the smallest halfspace
distance, an upper bound) are proved.

:func:`max_force_along` is the LP max s such that s·u ∈ F, with the tensions that achieve it and
a dual bound h_Z(y)/(y·Jᵀu) ≥ s for the LP's dual y, recomputed here.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from synth.errors import InputError, SolverError
from synth.forces.polytope import LENGTH_TOL, ForceSet, check_inputs, force_scale, support

#: A vertex's tensions balance Jᵀv when ‖Jᵀv − B t‖∞ ≤ RESIDUAL_TOL × the torque scale of the data
#: (:func:`torque_scale`, the largest torque component any tensions make); HiGHS's feasibility
#: tolerance is 1e-9 and the answer is polished by least squares to ~1e-15, so 1e-8 leaves margin
#: while a real misfit (a vertex off the set by a millionth of its size) is far above it.
RESIDUAL_TOL = 1e-8

#: The directional maximum is verified when its certified lower (tensions) and upper (dual) bounds
#: differ by at most this fraction: HiGHS's optimality tolerance is ~1e-9 relative.
DIRECTION_TOL = 1e-7


@dataclass(frozen=True)
class SetCheck:
    """What the independent checks found for one force set."""

    vertices_feasible: bool        # every vertex has tensions within limits that balance it
    facets_valid: bool             # every facet of conv(vertices) holds over the halfspaces
    worst_residual: float          # largest relative residual of a vertex's tensions
    worst_excess: float            # largest excess of a halfspace-LP over a hull facet (force units)
    radius_lower: float            # smallest facet distance of conv(vertices) (or 0/neg for flat sets)
    radius_upper: float            # smallest halfspace distance
    lps: int

    @property
    def ok(self) -> bool:
        return self.vertices_feasible and self.facets_valid

    def to_json(self) -> dict:
        return {"vertices_feasible": self.vertices_feasible, "facets_valid": self.facets_valid,
                "worst_residual": self.worst_residual, "worst_excess": self.worst_excess,
                "radius_lower": self.radius_lower, "radius_upper": self.radius_upper, "lps": self.lps, "ok": self.ok}


def vertex_tensions(J, B, lo, hi, V: np.ndarray, alive: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """Tensions (only the ``alive`` tendons, the others 0) balancing every vertex, and relative residuals.

    One block-diagonal LP (a feasibility problem) for all vertices; then each block clipped to the
    limits and corrected by least squares on the tendons strictly inside them.
    """
    from scipy.optimize import linprog
    from scipy.sparse import block_diag, csr_matrix

    nv, n, m = len(V), B.shape[0], B.shape[1]
    T = np.zeros((nv, m))
    if nv == 0:
        return T, np.zeros(0)
    Ba = B[:, alive]
    p = len(alive)
    tau = V @ J                                            # (nv, n): Jᵀv per row
    if p:
        Aeq = block_diag([csr_matrix(Ba)] * nv, format="csr")
        res = linprog(np.zeros(nv * p), A_eq=Aeq, b_eq=tau.ravel(),
                      bounds=list(zip(np.tile(lo[alive], nv), np.tile(hi[alive], nv))), method="highs")
        if res.status == 0:
            X = res.x.reshape(nv, p)
        elif res.status == 2:
            X = np.tile(lo[alive], (nv, 1))                 # some vertex is not balanced: its residual shows it
            # solve each vertex on its own, so that only the bad ones show
            for k in range(nv):
                r1 = linprog(np.zeros(p), A_eq=Ba, b_eq=tau[k], bounds=list(zip(lo[alive], hi[alive])),
                             method="highs", options={"presolve": False})   # presolve misjudges some points near 0
                if r1.status == 0:
                    X[k] = r1.x
        else:  # pragma: no cover
            raise SolverError(f"force set check: HiGHS returned status {res.status} ({res.message})")
        X = np.clip(X, lo[alive], hi[alive])
        ts = torque_scale(B, lo, hi)
        for k in range(nv):                                # polish the free tensions by least squares
            if np.abs(tau[k] - Ba @ X[k]).max() <= 1e-3 * RESIDUAL_TOL * ts:
                continue
            free = (X[k] > lo[alive] + 1e-12 * hi[alive]) & (X[k] < hi[alive] - 1e-12 * hi[alive])
            if free.any():
                r = tau[k] - Ba @ X[k]
                dx, *_ = np.linalg.lstsq(Ba[:, free], r, rcond=None)
                x2 = X[k].copy()
                x2[free] = np.clip(x2[free] + dx, lo[alive][free], hi[alive][free])
                if np.abs(tau[k] - Ba @ x2).max() <= np.abs(r).max():
                    X[k] = x2
        T[:, alive] = X
    resid = np.abs(tau - T @ B.T).max(axis=1) if nv else np.zeros(0)
    return T, resid / torque_scale(B, lo, hi)


def balanced_after_losses(J, B, lo, hi, V: np.ndarray, alive_sets) -> float:
    """The largest relative residual of tensions balancing every point of V after every loss in ``alive_sets``.

    One block-diagonal LP for all (loss, point) pairs (the workspace's per-posture check); the
    tensions are clipped to the limits and the residual recomputed here, as in :func:`vertex_tensions`.
    """
    from scipy.optimize import linprog
    from scipy.sparse import block_diag, csr_matrix

    if len(V) == 0:
        return 0.0
    tau = V @ J
    blocks, rhs, bnd, spans = [], [], [], []
    for alive in alive_sets:
        Ba = B[:, alive]
        for k in range(len(V)):
            blocks.append(csr_matrix(Ba))
            rhs.append(tau[k])
            bnd += list(zip(lo[alive], hi[alive]))
            spans.append((alive, k))
    res = linprog(np.zeros(len(bnd)), A_eq=block_diag(blocks, format="csr"), b_eq=np.concatenate(rhs),
                  bounds=bnd, method="highs")
    if res.status != 0:
        # one (loss, point) at a time, so that a misjudged block does not fail the others
        worst = 0.0
        for alive in alive_sets:
            _, r = vertex_tensions(J, B, lo, hi, V, list(alive))
            worst = max(worst, float(r.max(initial=0.0)))
        return worst
    x, pos, worst = res.x, 0, 0.0
    ts = torque_scale(B, lo, hi)
    for alive, k in spans:
        t = np.clip(x[pos:pos + len(alive)], lo[alive], hi[alive])
        pos += len(alive)
        worst = max(worst, float(np.abs(tau[k] - B[:, alive] @ t).max()) / ts)
    return worst


def torque_scale(B, lo, hi) -> float:
    """Σ_j max(|lo_j|, |hi_j|)·‖b_j‖∞: the largest torque component the tendons make (residuals are relative to it)."""
    return max(float((np.maximum(np.abs(lo), np.abs(hi)) * np.abs(B).max(axis=0, initial=0.0)).sum()), 1e-300)


def verify_force_set(J, B, lo, hi, s: ForceSet, alive_sets: list[list[int]] | None = None) -> SetCheck:
    """Check ``s`` independently (see the module docstring).

    ``alive_sets``: the tendons left in each loss the set must survive (a robust set's vertices must
    be balanced after every one of its losses); default: all tendons but ``s.lost``.
    """
    from scipy.optimize import linprog
    from scipy.spatial import ConvexHull, QhullError

    J, B, lo, hi = check_inputs(J, B, lo, hi)
    m = B.shape[1]
    if alive_sets is None:
        alive_sets = [[j for j in range(m) if j not in s.lost]]
    tol = LENGTH_TOL * s.scale
    nrm = np.linalg.norm(s.A, axis=1)
    upper = float((s.b / np.maximum(nrm, 1e-300)).min()) if len(s.b) else math.inf
    if s.flat:
        # no interior: the claim is volume 0 (and, when not empty, the interior point's feasibility)
        lps, feas, worst = 0, True, 0.0
        if s.interior is not None and not s.empty:
            for alive in alive_sets:
                _, r = vertex_tensions(J, B, lo, hi, s.interior[None], alive)
                worst = max(worst, float(r.max()))
                lps += 1
            feas = worst <= RESIDUAL_TOL
        # the radius: when the origin is not strictly inside, the radius is ≤ 0
        return SetCheck(feas, True, worst, 0.0, min(upper, 0.0), min(upper, 0.0), lps)
    worst, lps = 0.0, 0
    for alive in alive_sets:
        _, r = vertex_tensions(J, B, lo, hi, s.vertices, alive)
        worst = max(worst, float(r.max(initial=0.0)))
        lps += 1
    feas = worst <= RESIDUAL_TOL
    try:
        hull = ConvexHull(s.vertices)
    except QhullError:  # pragma: no cover - the set was built from this hull
        return SetCheck(feas, False, worst, math.inf, -math.inf, upper, lps)
    eq = np.unique(np.round(hull.equations, 12), axis=0)
    excess = 0.0
    d = s.A.shape[1]
    # A facet w·f ≤ e of the hull holds over F when some halfspace of F is parallel to it: for f ∈ F,
    # w·f = a_i·f + (w − a_i)·f ≤ b_i + ‖w − a_i‖·scale (a_i the unit row, ‖f‖ ≤ scale over F). That is a
    # dual certificate with one nonzero multiplier, checked here; any other facet gets an LP over the halfspaces.
    N = s.A / np.maximum(nrm, 1e-300)[:, None]
    bn = s.b / np.maximum(nrm, 1e-300)
    W, E = eq[:, :d], -eq[:, d]
    best = np.argmax(W @ N.T, axis=1)
    bound = bn[best] + np.linalg.norm(W - N[best], axis=1) * s.scale
    for k in np.flatnonzero(bound > E + tol):
        w, e = W[k], E[k]
        res = linprog(-w, A_ub=s.A, b_ub=s.b, bounds=[(None, None)] * d, method="highs")
        lps += 1
        if res.status != 0:
            excess = math.inf
            break
        excess = max(excess, float(-res.fun) - e)
    if math.isfinite(excess):
        certified = bound <= E + tol
        if certified.any():
            excess = max(excess, float((bound - E)[certified].max()))
    valid = excess <= tol
    lower = float((-hull.equations[:, d]).min())          # unit normals: offsets are the distances
    if abs(lower) <= tol:                                  # the origin on the boundary, within rounding
        lower = 0.0
    return SetCheck(feas, valid, worst, excess, lower, upper, lps)


@dataclass(frozen=True)
class DirectionalForce:
    """The largest force s·u (s ≥ 0) the site exerts along the unit direction u."""

    direction: tuple[float, ...]
    value: float | None            # the LP's s (None: no force along u: the ray misses the set)
    lower: float | None            # certified: tensions within limits achieve it (residual checked)
    upper: float | None            # certified: a dual bound no force along u exceeds
    tensions: tuple[float, ...] | None
    dual: tuple[float, ...] | None
    scale: float = 0.0             # the force scale of the data (:func:`synth.forces.polytope.force_scale`)

    @property
    def verified(self) -> bool:
        """The certified bounds agree: within DIRECTION_TOL of the value, or LENGTH_TOL of the force scale."""
        if self.value is None:
            return True
        return self.lower is not None and self.upper is not None and \
            self.upper - self.lower <= max(DIRECTION_TOL * max(abs(self.upper), abs(self.lower)),
                                           LENGTH_TOL * self.scale)

    def to_json(self) -> dict:
        return {"direction": list(self.direction), "max_force": self.lower, "upper_bound": self.upper,
                "tensions": None if self.tensions is None else list(self.tensions),
                "dual": None if self.dual is None else list(self.dual), "verified": self.verified}


def unit_direction(u, d: int) -> np.ndarray:
    u = np.asarray(u, dtype=float).ravel()
    if u.shape != (d,):
        raise InputError(f"direction: expected {d} components (the force is {d}-D), got {u.size}",
                         params=("direction",))
    nu = float(np.linalg.norm(u))
    if not np.all(np.isfinite(u)) or nu == 0:
        raise InputError("direction: expected a nonzero finite vector, e.g. 0,0,-1", params=("direction",))
    return u / nu


def max_force_along(J, B, lo, hi, u, lost: tuple[int, ...] = ()) -> DirectionalForce:
    """max s such that s·u is a force the site exerts (tendons ``lost`` broken), with a certificate.

    LP over (s, t): max s, s·Jᵀu = B t, lo ≤ t ≤ hi, s ≥ 0 (None when the ray from 0 misses the set). The tensions are checked (residual relative to
    the torques) and the dual y gives the bound s ≤ h_Z(y) / (y·Jᵀu) for every feasible s.
    """
    from scipy.optimize import linprog

    J, B, lo, hi = check_inputs(J, B, lo, hi)
    d, n = J.shape
    m = B.shape[1]
    u = unit_direction(u, d)
    alive = [j for j in range(m) if j not in set(lost)]
    g = J.T @ u
    Ba = B[:, alive]
    p = len(alive)
    scale = force_scale(J, B, hi, lo)
    res = linprog(np.r_[-1.0, np.zeros(p)], A_eq=np.c_[g, -Ba], b_eq=np.zeros(n),
                  bounds=[(0.0, 2 * scale)] + list(zip(lo[alive], hi[alive])), method="highs")
    if res.status == 2:
        return DirectionalForce(tuple(u), None, None, None, None, None, scale)
    if res.status != 0:  # pragma: no cover
        raise SolverError(f"directional force: HiGHS returned status {res.status} ({res.message})")
    s = float(res.x[0])
    t = np.zeros(m)
    t[alive] = np.clip(res.x[1:], lo[alive], hi[alive])
    # the force the tensions balance, projected on u: least squares s' with s' g ≈ B t
    tau = B @ t
    s_fit = float(g @ tau / (g @ g))
    resid = float(np.abs(s_fit * g - tau).max())
    size = float(np.abs(s_fit * g).max() + (np.abs(t) * np.abs(B).max(axis=0)).sum())
    lower = s_fit if resid <= RESIDUAL_TOL * max(size, 1e-300) else None
    upper, dual = None, None
    y = getattr(getattr(res, "eqlin", None), "marginals", None)
    if y is not None:
        y = np.asarray(y, dtype=float)
        for cand in (y, -y):
            yg = float(cand @ g)
            if yg > 0:
                hz = float(support(cand[None], Ba, lo[alive], hi[alive])[0])
                ub = hz / yg
                ub += 4 * np.finfo(float).eps * (np.abs(cand) @ np.abs(Ba) @ np.maximum(np.abs(lo[alive]),
                                                                                     hi[alive])) / yg
                if upper is None or ub < upper:
                    upper, dual = float(ub), tuple(float(x) for x in cand / yg)
    return DirectionalForce(tuple(float(x) for x in u), s, lower, upper, tuple(float(x) for x in t), dual, scale)
