"""Stage 6 — report: text, figures and MuJoCo models of results.

Modules: :mod:`~synth.report.text` (``synth check``), :mod:`~synth.report.solve` (``synth solve``),
:mod:`~synth.report.plot` (figures; loads matplotlib, imported on use), :mod:`~synth.report.mjcf`
(MuJoCo models), :mod:`~synth.report.workspace`.
"""
from synth.report.solve import solve_text
from synth.report.text import check_text

__all__ = ["check_text", "solve_text"]
