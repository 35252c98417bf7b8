"""The exceptions of the DEM core's Python face, one per status the core answers with.

A nonzero status of a core call becomes :func:`error_for` (its class from the status, its text
the core's message); a shortfall of an insertion is a warning or, when asked, an error.
"""
from __future__ import annotations

from afrlift.dem._library import lib


class DemError(RuntimeError):
    """The DEM core refused a call or stopped a run; ``code`` is the core's status."""

    def __init__(self, code: int, message: str) -> None:
        super().__init__(message)
        self.code = code

    def __reduce__(self):  # so the error survives a process pool with its message
        return type(self), (self.code, str(self))


class DemArgumentError(DemError, ValueError):
    """The core rejected an argument (status DEM_ERR_ARGUMENT)."""


class DemBlowUpError(DemError):
    """The run blew up (NaN, runaway speed) or lost a particle out of the domain."""


class DemInsertionShortfall(UserWarning):
    """An insertion placed fewer particles than it was asked for (the region was full)."""


class DemInsertionError(DemError, ValueError):
    """An insertion with ``shortfall="raise"`` placed fewer particles than it was asked for;
    the particles it placed stay in the simulation."""


_ERRORS = {lib.DEM_ERR_ARGUMENT: DemArgumentError, lib.DEM_ERR_BLOWUP: DemBlowUpError,
           lib.DEM_ERR_LOST: DemBlowUpError}


def error_for(status: int, message: str) -> DemError:
    """The exception for a nonzero ``status`` of the core, carrying the core's ``message``."""
    return _ERRORS.get(status, DemError)(status, message)
