"""Stage 5 — verify: exact, independent re-checks of every claim (certificates, minor signs, levels).

Modules: :mod:`~synth.verify.checks` (fault tolerance and signs, one LP per failure set with exact
certificates), :mod:`~synth.verify.certificates` (exact positive null vectors and witnesses),
:mod:`~synth.verify.tolerance` (certified tolerance to manufacturing error; imported on use, it
reads the capacity of :mod:`synth.analysis`).
"""
from synth.verify.certificates import check_witness, positive_null_vector
from synth.verify.checks import Verification, exact_minor_signs, verify_fault_tolerance, verify_signs

__all__ = ["Verification", "check_witness", "exact_minor_signs", "positive_null_vector", "verify_fault_tolerance",
           "verify_signs"]
