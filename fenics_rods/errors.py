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


class OutputError(FenicsRodsError, OSError):
    """The results could not be written into the output folder (a full disk, a quota, a
    file-size limit, an I/O error): raised on every rank at once, with the staging folder
    removed and DIR's earlier results as they were (the CLI's exit status 2, as for a folder
    it cannot write into).

    Args:
        folder: the output folder.
        reason: the system's text for the failure, e.g. "No space left on device".
    """

    def __init__(self, folder: str, reason: str) -> None:
        self.folder = str(folder)
        self.reason = reason
        super().__init__(
            f"cannot write the results into {self.folder!r}: {reason}; free space and run "
            "again (or write elsewhere: --out)"
        )

    def __reduce__(self):  # pickled whole (its arguments are not OSError's)
        return (type(self), (self.folder, self.reason))
