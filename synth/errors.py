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

    The message names what is wrong and how to fix it. ``params`` lists the
    library parameters the message names, spelt as in the function signature
    (``"margin"``, ``"tension_max"``, ``"m"``); the CLI shows its own flags in
    their place (:func:`synth.cli.common.flag_message`).

    >>> e = InputError("margin: must be a number >= 0, got -1", params=("margin",))
    >>> str(e), e.params
    ('margin: must be a number >= 0, got -1', ('margin',))
    """

    def __init__(self, *args, params: tuple[str, ...] = ()):
        super().__init__(*args)
        self.params = tuple(params)


class SolverError(SynthError, RuntimeError):
    """A backend solver returned a status synth does not know how to use."""
