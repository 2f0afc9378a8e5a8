"""Exceptions: one class per ``nspfem_status`` of the C API.

Every C call's status is checked; a failure raises the :class:`Error`
subclass of its status, carrying the library's message
(``nspfem_last_error()``, copied right after the failing call), the status
number and name, and the C function that failed. Errors found in Python
before a call (wrong shapes, NaN, wrong types) raise the same classes with
``function=None``; :class:`InvalidInput` and :class:`InvalidLength` are also
:class:`ValueError`, :class:`InvalidNode` an :class:`IndexError`,
:class:`UnknownName` a :class:`LookupError` and :class:`IoError` an
:class:`OSError`, so generic handlers catch them too.
"""

from __future__ import annotations

from typing import Optional

from ._lib import lib

__all__ = [
    "Error",
    "NullArgument",
    "InvalidLength",
    "InvalidInput",
    "InvalidNode",
    "UnknownName",
    "MissingProperty",
    "MeshError",
    "IntegrationError",
    "NonFiniteError",
    "LibraryError",
    "IoError",
    "BufferTooSmall",
    "InternalError",
    "CheckpointError",
    "TimeStepError",
    "StepLimitError",
    "CancelledError",
    "RunError",
    "check",
    "error_for",
]


class Error(Exception):
    """Base class of every nspfem error.

    Attributes:
        message: the library's message (or the Python check's).
        status: the ``nspfem_status`` number (0 for errors that have none,
            e.g. a failed ``nspfem run``).
        status_name: ``"NSPFEM_STATUS_..."``.
        function: the C function that failed, or ``None`` for a check done
            in Python before any call.
    """

    status: int = 0
    status_name: str = ""

    def __init__(self, message: str, function: Optional[str] = None, status: Optional[int] = None):
        super().__init__(message)
        self.message = message
        self.function = function
        if status is not None:
            self.status = int(status)
        self.status_name = _status_name(self.status) if self.status else ""

    def __str__(self) -> str:
        return self.message


def _status_name(status: int) -> str:
    return lib.nspfem_status_name(int(status)).decode()


class NullArgument(Error):
    """NSPFEM_STATUS_NULL_ARGUMENT (1): a required pointer was NULL."""

    status = 1


class InvalidLength(Error, ValueError):
    """NSPFEM_STATUS_INVALID_LENGTH (2): an array had the wrong length or shape."""

    status = 2


class InvalidInput(Error, ValueError):
    """NSPFEM_STATUS_INVALID_INPUT (3): a value out of range, not finite or inconsistent."""

    status = 3


class InvalidNode(Error, IndexError):
    """NSPFEM_STATUS_INVALID_NODE (4): a node index out of range, or the node is unusable."""

    status = 4


class UnknownName(Error, LookupError):
    """NSPFEM_STATUS_UNKNOWN_NAME (5): no property/variable/parameter/material of that name."""

    status = 5


class MissingProperty(Error):
    """NSPFEM_STATUS_MISSING_PROPERTY (6): a material property the behaviour needs is missing."""

    status = 6


class MeshError(Error):
    """NSPFEM_STATUS_MESH (7): the nodes cannot be meshed."""

    status = 7


class IntegrationError(Error):
    """NSPFEM_STATUS_INTEGRATION (8): the behaviour integration failed.

    The model is as before the failing step. For a :class:`~nspfem.PythonBehaviour`
    the message contains the Python exception's type and text.
    """

    status = 8


class NonFiniteError(Error):
    """NSPFEM_STATUS_NON_FINITE (9): a step produced a non-finite value (model as before)."""

    status = 9


class LibraryError(Error):
    """NSPFEM_STATUS_LIBRARY (10): an MFront library could not be loaded or used."""

    status = 10


class IoError(Error, OSError):
    """NSPFEM_STATUS_IO (11): a file could not be read or written."""

    status = 11


class BufferTooSmall(Error):
    """NSPFEM_STATUS_BUFFER_TOO_SMALL (12); the wrappers size their buffers, so never expected."""

    status = 12


class InternalError(Error):
    """NSPFEM_STATUS_PANIC (13): an internal error (a caught panic); please report it."""

    status = 13


class CheckpointError(Error):
    """NSPFEM_STATUS_CHECKPOINT (14): a checkpoint file is damaged, foreign or inconsistent."""

    status = 14


class TimeStepError(Error):
    """NSPFEM_STATUS_TIME_STEP (15): the time step fell below its floor (model as before the step)."""

    status = 15


class StepLimitError(Error):
    """NSPFEM_STATUS_STEP_LIMIT (16): a call took the most steps allowed (model as after the last step)."""

    status = 16


class CancelledError(Error):
    """NSPFEM_STATUS_CANCELLED (17): the step callback asked to stop.

    When the callback raised, that exception is this one's ``__cause__``.
    """

    status = 17


class RunError(Error):
    """``nspfem run`` failed; ``message`` is its stderr, ``returncode`` its exit status."""

    def __init__(self, message: str, returncode: int, command: list[str]):
        super().__init__(message)
        self.returncode = returncode
        self.command = command


_BY_STATUS: dict[int, type[Error]] = {
    cls.status: cls
    for cls in (
        NullArgument,
        InvalidLength,
        InvalidInput,
        InvalidNode,
        UnknownName,
        MissingProperty,
        MeshError,
        IntegrationError,
        NonFiniteError,
        LibraryError,
        IoError,
        BufferTooSmall,
        InternalError,
        CheckpointError,
        TimeStepError,
        StepLimitError,
        CancelledError,
    )
}


def error_for(status: int, message: str, function: Optional[str] = None) -> Error:
    """The exception for a failed call of ``function`` with this status and message."""
    cls = _BY_STATUS.get(int(status), Error)
    return cls(message, function=function, status=int(status))


def check(status: int, function: str) -> None:
    """Raises the exception of ``status`` (with the library's last error) unless it is 0.

    Must be called right after the C call, on the same thread, so that the
    per-thread message is the call's own.
    """
    if status:
        raw = lib.nspfem_last_error()
        message = raw.decode("utf-8", "replace") if raw else ""
        raise error_for(status, message or _status_name(status), function)
