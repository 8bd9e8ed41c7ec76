"""Realisability atlas: every class of fault-tolerant uniform chirotopes realised or refuted.

:func:`decide` settles one pattern (an exact integer matrix, a biquadratic
final polynomial, or ``undecided``); :func:`build_atlas` decides every class
of a classification; :mod:`synth.atlas.check` re-checks answers exactly;
:func:`extension_classes` (single-element extension, exact canonical forms) and
:func:`reorientation_classes` (SAT) enumerate uniform oriented matroids up to
relabelling, sign and reorientation (the literature's counts);
:func:`pattern_certificate` writes one pattern's certificate file.
"""
from synth.atlas.atlas import Atlas, ClassEntry, build_atlas, certificate_json, decide_classes, pattern_certificate
from synth.atlas.decide import CERTIFICATE, MATRIX, UNDECIDED, Decision, decide
from synth.atlas.extension import canonical_forms, extension_classes
from synth.atlas.reorientation import reorientation_classes, reorientation_key

__all__ = ["CERTIFICATE", "MATRIX", "UNDECIDED", "Atlas", "ClassEntry", "Decision", "build_atlas",
           "canonical_forms", "certificate_json", "decide", "decide_classes", "extension_classes",
           "pattern_certificate", "reorientation_classes", "reorientation_key"]
