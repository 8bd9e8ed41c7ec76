"""synth — design and analysis of fault-tolerant tendon-driven manipulators.

The public API, stage by stage (each name is also importable from its stage's subpackage):

- problem: :class:`ProblemSpec` (one validated problem), :class:`Design`, :class:`Limits`,
  :func:`load_design`, :func:`write_design`, :func:`parse_matrix`;
- analysis of a given matrix: :func:`analyse`, :func:`capacity_profile`, :func:`distribute`;
- signs: :func:`compute_minors`, :func:`fault_tolerance_from_signs`, :func:`fatal_sets`;
- search: :func:`enumerate_patterns`; realise: :func:`realise`;
- verify: :func:`verify_fault_tolerance`, :func:`verify_signs`;
- report: :func:`export_mjcf` (a MuJoCo model, read back before it is written), :func:`fmt_down` and
  :func:`fmt_up` (numbers that back a claim, rounded towards safety);
- pipelines: :func:`solve`, :func:`minimum_tendons`;
- topologies: :class:`Topology`, :func:`parse_topology`, :func:`topology_from_table`,
  :func:`topology_from_mujoco`, :func:`structural_zeros`, :func:`topology_bound`, :func:`routing_bound`,
  :func:`unrestricted_bound`, :func:`alternating_matrix`;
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
import sys as _sys
import types as _types
from importlib import import_module

__version__ = "0.1.0"

#: Public names, loaded on first use (``import synth`` imports no numpy, scipy or solver, so the
#: command line can install its Ctrl-C handling before any heavy import): name → module.
_LAZY = {
    "Analysis": "synth.analysis.analyse", "analyse": "synth.analysis.analyse",
    "capacity_profile": "synth.analysis.capacity",
    "InputError": "synth.errors", "SolverError": "synth.errors", "SynthError": "synth.errors",
    "Design": "synth.problem.design", "Limits": "synth.problem.design", "load_design": "synth.problem.design",
    "parse_matrix": "synth.problem.design", "write_design": "synth.problem.design",
    "ProblemSpec": "synth.problem.spec",
    "Realisation": "synth.realise.result", "realise": "synth.realise.api",
    **{k: "synth.settings" for k in ("BoundSettings", "PolishSettings", "RealiseSettings", "RoundingSettings",
                                      "ScreeningSettings", "SearchSettings", "SolveSettings", "StartSettings",
                                      "TrustRegion")},
    "fatal_sets": "synth.signs.chirotope", "fault_tolerance_from_signs": "synth.signs.chirotope",
    "compute_minors": "synth.signs.minors",
    "Status": "synth.status",
    "solve": "synth.pipeline.solve", "SolveResult": "synth.pipeline.solve",
    "design_hand": "synth.pipeline.hand", "hand_routing": "synth.pipeline.hand",
    "minimum_tendons": "synth.pipeline.bound", "BoundResult": "synth.pipeline.bound",
    **{k: "synth.pipeline.topology" for k in ("TopologyBound", "RoutingBound", "topology_bound", "routing_bound",
                                              "unrestricted_bound", "alternating_matrix")},
    **{k: "synth.problem.topology" for k in ("Topology", "parse_topology", "topology_from_table")},
    "topology_from_mujoco": "synth.models.skeleton", "structural_zeros": "synth.signs.structural",
    "check_model": "synth.models.check", "read_model": "synth.models.mujoco",
    "enumerate_patterns": "synth.search.enumerate", "PatternSearch": "synth.search.enumerate",
    "distribute": "synth.analysis.tensions",
    **{k: "synth.forces" for k in ("ForceAnalysis", "ForceSet", "analyse_forces", "force_set", "max_force_along",
                                   "robust_force_set", "planar_jacobian")},
    "model_forces": "synth.forces.model", "force_workspace": "synth.forces.workspace",
    "verify_fault_tolerance": "synth.verify.checks", "verify_signs": "synth.verify.checks",
    "export_mjcf": "synth.report.mjcf_export", "fmt_down": "synth.numfmt", "fmt_up": "synth.numfmt",
}


class _Package(_types.ModuleType):
    """``synth.realise`` stays the function: importing the subpackage does not rebind it."""

    def __setattr__(self, name, value):
        if name == "realise" and isinstance(value, _types.ModuleType):
            return                 # the import system binding the subpackage; it is in sys.modules
        super().__setattr__(name, value)


_sys.modules[__name__].__class__ = _Package


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'synth' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


__all__ = ["ForceAnalysis", "ForceSet", "analyse_forces", "force_set", "force_workspace", "max_force_along",
           "model_forces", "planar_jacobian", "robust_force_set",
           "Analysis", "BoundResult", "BoundSettings", "Design", "InputError", "Limits", "PatternSearch",
           "PolishSettings", "ProblemSpec", "RealiseSettings", "Realisation", "RoundingSettings",
           "ScreeningSettings", "SearchSettings", "SolveResult", "SolveSettings", "SolverError", "StartSettings",
           "Status", "SynthError", "TrustRegion", "analyse", "capacity_profile", "compute_minors", "design_hand",
           "distribute", "enumerate_patterns", "export_mjcf", "fmt_down", "fmt_up", "fatal_sets", "fault_tolerance_from_signs", "hand_routing", "load_design", "minimum_tendons",
           "parse_matrix", "realise", "solve", "verify_fault_tolerance", "verify_signs", "write_design",
           "Topology", "TopologyBound", "RoutingBound", "alternating_matrix", "parse_topology", "routing_bound",
           "structural_zeros", "topology_bound", "topology_from_mujoco", "topology_from_table", "unrestricted_bound"]
