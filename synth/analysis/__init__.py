"""Analysis of a given matrix: controllability, fault tolerance, fatal sets, capacity, tensions.

Modules: :mod:`~synth.analysis.analyse` (the exact analysis ``synth check`` prints),
:mod:`~synth.analysis.capacity` (capacity radius after failures), :mod:`~synth.analysis.tensions`
(tension distribution for a torque), :mod:`~synth.analysis.lp` (the LP method for large models).
A new analysis method is a module here with a function of a :class:`synth.Design` returning
plain data (see ``docs/architecture.md``).
"""
from synth.analysis.analyse import Analysis, analyse
from synth.analysis.capacity import CapacityReport, capacity_profile
from synth.analysis.tensions import TensionResult, distribute

__all__ = ["Analysis", "CapacityReport", "TensionResult", "analyse", "capacity_profile", "distribute"]
