"""The exceptions users see: bad input and numerical failure."""

from __future__ import annotations


class FenicsRodsError(Exception):
    """Base class of every error fenics_rods raises on purpose."""


class SceneError(FenicsRodsError, ValueError):
    """Bad input: a scene key has a value that is not allowed.

    Args:
        key: dotted path of the offending key, e.g. ``rod.length`` or ``load[2].value``.
        message: what is allowed and what was given.
    """

    def __init__(self, key: str, message: str) -> None:
        self.key = key
        self.message = message
        super().__init__(f"{key}: {message}" if key else message)


class ConvergenceError(FenicsRodsError, RuntimeError):
    """A nonlinear solve did not converge (after every allowed step cut)."""
