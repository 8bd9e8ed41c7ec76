"""Hands and grippers: fingers (chains) on shared base joints, designed by composition.

:func:`design_hand` takes a topology — a :class:`synth.problem.topology.Topology` (or anything
with ``n``, ``m`` and ``routing()``), or a routing mask — and designs it with :func:`synth.solve`,
which composes block-structured masks (:mod:`synth.pipeline.compose`): each finger block is
designed alone, the whole is verified independently and polished under the mask where its exact
capacity fits. :func:`hand_routing` writes the mask of the usual hand: ``base`` shared joints,
then fingers of given lengths, every tendon of a finger crossing the base and all of the finger's
joints.

>>> n, m, mask = hand_routing(1, (2, 2), (6, 6))
>>> (n, m), mask
((5, 12), '************;******000000;******000000;000000******;000000******')
"""
from __future__ import annotations

from typing import Callable

from synth.errors import InputError
from synth.pipeline.solve import SolveResult, solve
from synth.problem.spec import check_whole


def hand_routing(base: int, fingers, tendons=None, faults: int = 1) -> tuple[int, int, str]:
    """(n, m, mask) of ``base`` shared joints and fingers of ``fingers[k]`` joints, finger k with
    ``tendons[k]`` tendons (default the fewest that can be f-fault tolerant on its own joints
    and the base: base + joints + 2f + 1), each crossing the base and all of the finger's joints."""
    base = check_whole("base", base, 0)
    fingers = [check_whole("fingers", k, 1) for k in fingers]
    if not fingers:
        raise InputError("fingers: give at least one finger length, e.g. (4, 4, 4, 4, 5)", params=("fingers",))
    f = check_whole("faults", faults, 0)
    tendons = [base + k + 2 * f + 1 for k in fingers] if tendons is None else [check_whole("tendons", t, 1)
                                                                               for t in tendons]
    if len(tendons) != len(fingers):
        raise InputError(f"tendons: one count per finger ({len(fingers)}), got {len(tendons)}", params=("tendons",))
    cols, off = [], base
    for k, t in zip(fingers, tendons):
        cols += [set(range(base)) | set(range(off, off + k))] * t
        off += k
    n = off
    return n, len(cols), ";".join("".join("*" if i in c else "0" for c in cols) for i in range(n))


def design_hand(topology, faults: int = 1, *, time_limit: float | None = None, seed: int = 0,
                progress: Callable[[str], None] | None = None, **problem_fields) -> SolveResult:
    """Design a hand or gripper topology that survives any ``faults`` broken tendons.

    Parameters
    ----------
    topology : a :class:`synth.problem.topology.Topology` (its ``routing()`` mask), or a
        routing mask string ``"***;*00;0**"`` (rows: joints).
    faults : broken tendons to survive.
    time_limit : seconds for the whole run (default: :data:`synth.pipeline.compose.DEFAULT_COMPOSE_TIME`
        when the mask has block structure).
    problem_fields : the other fields of :func:`synth.solve` (``radius_max``, ``tension_max``, …).

    Returns
    -------
    SolveResult : ``method == "composed"`` when the mask has block structure.

    Examples
    --------
    >>> r = design_hand("*******;****000;0000***", faults=0, time_limit=30)
    >>> r.ok, r.method, r.fault_tolerance >= 0
    (True, 'composed', True)
    """
    if isinstance(topology, str):
        mask = topology
        rows = [r for r in mask.replace("\n", ";").split(";") if r.strip()]
        n, m = len(rows), len(rows[0].replace(" ", ""))
    elif hasattr(topology, "routing"):
        mask, n, m = topology.routing(), topology.n, topology.m
    else:
        raise InputError(f"topology: expected a Topology or a routing mask, got {type(topology).__name__}",
                         params=("topology",))
    return solve(n, m, faults=faults, routing=mask, time_limit=time_limit, seed=seed, progress=progress,
                 **problem_fields)
