"""Errors raised for bad user input.

Every error a user can cause by a study file, an image or a command-line option is an
:class:`InputError`: the command line prints its message on one line and exits with
code 2, without a traceback and without writing anything.
"""

from __future__ import annotations


class InputError(ValueError):
    """Bad user input: a key, file or option with a value outside what is expected.

    Parameters
    ----------
    message : str
        What was expected and what was received.
    key : str, optional
        The config key (``"specimen.notch_depth"``), option or file at fault, if any.
    """

    def __init__(self, message: str, *, key: str | None = None):
        self.key = key
        self.detail = message
        super().__init__(f"{key}: {message}" if key else message)


class FieldError(InputError):
    """Raised inside pydantic validators: carries the key relative to the model.

    Pydantic wraps ``ValueError`` raised in validators; the formatter in
    :mod:`beamparticle.sections` recovers ``key`` from the wrapped error so the message
    names the offending key even for checks that involve several fields.
    """


def invalid(key: str, expected: str, got: object) -> FieldError:
    """Return the error for `key`, which should be `expected` but is `got`."""
    return FieldError(f"expected {expected}, got {got!r}", key=key)


class ComputationError(RuntimeError):
    """A computation that could not go on (a solver that failed to converge).

    Not the user's input at fault as such, but reported the same way by the command
    line: one line on standard error, no traceback, nothing written, exit code 1.
    """
