"""Realisability atlas: every class of fault-tolerant uniform chirotopes realised or refuted.

:func:`decide` settles one pattern (an exact integer matrix, a biquadratic
final polynomial, or ``undecided``); :func:`build_atlas` decides every class
of a classification; :mod:`synth.atlas.check` re-checks answers exactly.
"""
from synth.atlas.atlas import Atlas, ClassEntry, build_atlas, certificate_json, decide_classes
from synth.atlas.decide import CERTIFICATE, MATRIX, UNDECIDED, Decision, decide

__all__ = ["Atlas", "ClassEntry", "Decision", "build_atlas", "certificate_json", "decide", "decide_classes",
           "MATRIX", "CERTIFICATE", "UNDECIDED"]
