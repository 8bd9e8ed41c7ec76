"""Forces where the hand meets the world: the set of forces a site can exert, intact and after losses.

:func:`analyse_forces` (one posture), :func:`force_set`, :func:`robust_force_set`,
:func:`max_force_along`, :func:`verify_force_set`; Jacobians of planar chains
(:func:`planar_jacobian`) and of MuJoCo sites (:mod:`synth.forces.model`).
"""
from synth.forces.analyse import ForceAnalysis, analyse_forces
from synth.forces.planar import planar_jacobian
from synth.forces.polytope import ForceSet, force_set, robust_force_set
from synth.forces.verify import DirectionalForce, max_force_along, verify_force_set

__all__ = ["DirectionalForce", "ForceAnalysis", "ForceSet", "analyse_forces", "force_set", "max_force_along",
           "planar_jacobian", "robust_force_set", "verify_force_set"]
