"""Pipelines over the stages: ``solve`` (search → realise → verify) and ``bound`` (fewest tendons)."""
