"""Pipelines over the stages: ``solve`` (search → realise → verify) and ``bound`` (fewest tendons)."""
from synth.pipeline.bound import BoundResult, minimum_tendons
from synth.pipeline.solve import SolveResult, solve

__all__ = ["BoundResult", "SolveResult", "minimum_tendons", "solve"]
