"""One error family for synth.

Every error a user can cause is a :class:`SynthError`; the CLI prints its
message on one line and exits with status 2. Infeasibility of a *problem*
(no design exists, a pattern is not realisable) is a result status, never an
exception.
"""


class SynthError(Exception):
    """Base class of all errors synth raises on purpose."""


class InputError(SynthError, ValueError):
    """Bad input: a malformed file, a wrong shape, NaN, contradictory limits.

    The message names what is wrong and how to fix it.
    """


class SolverError(SynthError, RuntimeError):
    """A backend solver returned a status synth does not know how to use."""
