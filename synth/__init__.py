"""synth — design and analysis of fault-tolerant tendon-driven manipulators.

The public API, stage by stage (each name is also importable from its stage's subpackage):

- problem: :class:`ProblemSpec` (one validated problem), :class:`Design`, :class:`Limits`,
  :func:`load_design`, :func:`write_design`, :func:`parse_matrix`;
- analysis of a given matrix: :func:`analyse`, :func:`capacity_profile`, :func:`distribute`;
- signs: :func:`compute_minors`, :func:`fault_tolerance_from_signs`, :func:`fatal_sets`;
- search: :func:`enumerate_patterns`; realise: :func:`realise`;
- verify: :func:`verify_fault_tolerance`, :func:`verify_signs`;
- pipelines: :func:`solve`, :func:`minimum_tendons`;
- results and tuning: :class:`Status` (with its groups in :mod:`synth.status`), the settings
  classes of :mod:`synth.settings`, the errors :class:`SynthError`, :class:`InputError`,
  :class:`SolverError`.

The stages that load solvers (search, pipelines, tensions) are imported on first use, so
``import synth`` stays light. ``synth.realise`` is the function (its subpackage's modules are
imported as ``synth.realise.api`` and so on, or ``from synth.realise import ...``).

>>> from synth import analyse
>>> a = analyse([[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]])
>>> a.fault_tolerance
1
"""
from importlib import import_module

__version__ = "0.1.0"

from synth.analysis.analyse import Analysis, analyse  # noqa: E402
from synth.analysis.capacity import capacity_profile  # noqa: E402
from synth.errors import InputError, SolverError, SynthError  # noqa: E402
from synth.problem.design import Design, Limits, load_design, parse_matrix, write_design  # noqa: E402
from synth.problem.spec import ProblemSpec  # noqa: E402
from synth.realise import Realisation, realise  # noqa: E402  (eager: the function, not the subpackage)
from synth.settings import (  # noqa: E402
    BoundSettings,
    PolishSettings,
    RealiseSettings,
    RoundingSettings,
    ScreeningSettings,
    SearchSettings,
    SolveSettings,
    StartSettings,
    TrustRegion,
)
from synth.signs.chirotope import fatal_sets, fault_tolerance_from_signs  # noqa: E402
from synth.signs.minors import compute_minors  # noqa: E402
from synth.status import Status  # noqa: E402

#: Public names loaded on first use: name → module.
_LAZY = {
    "solve": "synth.pipeline.solve", "SolveResult": "synth.pipeline.solve",
    "minimum_tendons": "synth.pipeline.bound", "BoundResult": "synth.pipeline.bound",
    "enumerate_patterns": "synth.search.enumerate", "PatternSearch": "synth.search.enumerate",
    "distribute": "synth.analysis.tensions",
    "verify_fault_tolerance": "synth.verify.checks", "verify_signs": "synth.verify.checks",
}


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'synth' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


__all__ = ["Analysis", "BoundResult", "BoundSettings", "Design", "InputError", "Limits", "PatternSearch",
           "PolishSettings", "ProblemSpec", "RealiseSettings", "Realisation", "RoundingSettings",
           "ScreeningSettings", "SearchSettings", "SolveResult", "SolveSettings", "SolverError", "StartSettings",
           "Status", "SynthError", "TrustRegion", "analyse", "capacity_profile", "compute_minors", "distribute",
           "enumerate_patterns", "fatal_sets", "fault_tolerance_from_signs", "load_design", "minimum_tendons",
           "parse_matrix", "realise", "solve", "verify_fault_tolerance", "verify_signs", "write_design"]
