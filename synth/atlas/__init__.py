"""Realisability atlas: every class of fault-tolerant uniform chirotopes realised or refuted.

:func:`decide` settles one pattern (an exact integer matrix, a biquadratic
final polynomial, or ``undecided``); :func:`build_atlas` decides every class
of a classification; :mod:`synth.atlas.check` re-checks answers exactly;
:func:`reorientation_classes` enumerates uniform oriented matroids up to
relabelling, sign and reorientation (the literature's counts).
"""
from synth.atlas.atlas import Atlas, ClassEntry, build_atlas, certificate_json, decide_classes
from synth.atlas.decide import CERTIFICATE, MATRIX, UNDECIDED, Decision, decide
from synth.atlas.reorientation import reorientation_classes, reorientation_key

__all__ = ["CERTIFICATE", "MATRIX", "UNDECIDED", "Atlas", "ClassEntry", "Decision", "build_atlas",
           "certificate_json", "decide", "decide_classes", "reorientation_classes", "reorientation_key"]
