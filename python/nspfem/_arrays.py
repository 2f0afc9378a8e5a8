"""Validation and conversion of the arrays and scalars passed to the C API.

Every check names the argument at fault and raises :class:`InvalidLength`
(wrong shape) or :class:`InvalidInput` (wrong type, NaN, infinity, negative
index); both are :class:`ValueError`.
"""

from __future__ import annotations

import math
import numbers
from typing import Any, Optional, Sequence

import numpy as np

from .errors import InvalidInput, InvalidLength, InvalidNode

try:
    from numpy.typing import ArrayLike
except ImportError:  # numpy < 1.20
    ArrayLike = Any  # type: ignore[misc,assignment]


def as_float(value: Any, name: str, *, finite: bool = True) -> float:
    """``value`` as a Python float; ``InvalidInput`` naming ``name`` otherwise."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Real, np.floating, np.integer)):
        raise InvalidInput(f"{name} must be a real number, got {value!r} ({type(value).__name__})")
    v = float(value)
    if finite and not math.isfinite(v):
        raise InvalidInput(f"{name} must be finite, got {v!r}")
    return v


def as_index(value: Any, name: str) -> int:
    """``value`` as a non-negative Python int (node, group, body index)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Integral, np.integer)):
        raise InvalidInput(f"{name} must be an integer index, got {value!r} ({type(value).__name__})")
    v = int(value)
    if v < 0:
        raise InvalidInput(f"{name} must be a non-negative index, got {v}")
    return v


def as_count(value: Any, name: str, minimum: int = 0) -> int:
    """``value`` as a Python int ≥ ``minimum``."""
    v = as_index(value, name)
    if v < minimum:
        raise InvalidInput(f"{name} must be at least {minimum}, got {v}")
    return v


def as_name(value: Any, name: str) -> bytes:
    """A ``str`` as NUL-free UTF-8 bytes for a ``const char *`` argument."""
    if not isinstance(value, str):
        raise InvalidInput(f"{name} must be a str, got {value!r} ({type(value).__name__})")
    if "\0" in value:
        raise InvalidInput(f"{name} must not contain a NUL character: {value!r}")
    return value.encode("utf-8")


def as_path(value: Any, name: str) -> bytes:
    """A path-like as bytes for a ``const char *`` argument."""
    import os

    try:
        p = os.fsencode(value)
    except TypeError:
        raise InvalidInput(f"{name} must be a path (str or os.PathLike), got {value!r}") from None
    if b"\0" in p:
        raise InvalidInput(f"{name} must not contain a NUL character: {value!r}")
    return p


def float_array(
    value: ArrayLike,
    name: str,
    shape: Sequence[Optional[int]],
    *,
    finite: bool = True,
    shape_text: Optional[str] = None,
) -> np.ndarray:
    """``value`` as a C-contiguous float64 array of ``shape`` (``None`` = any length).

    Raises ``InvalidInput`` for non-numeric data or non-finite values and
    ``InvalidLength`` for a wrong shape, both naming ``name``.
    """
    try:
        arr = np.asarray(value)
    except Exception as e:  # ragged lists and the like
        raise InvalidInput(f"{name} must be an array of numbers: {e}") from None
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.number) or arr.dtype == bool):
        raise InvalidInput(f"{name} must hold real numbers, got an array of dtype {arr.dtype}")
    if np.issubdtype(arr.dtype, np.complexfloating):
        raise InvalidInput(f"{name} must hold real numbers, got complex values")
    want = shape_text or "(" + ", ".join("n" if s is None else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"
    if arr.ndim != len(shape) or any(s is not None and s != a for s, a in zip(shape, arr.shape)):
        raise InvalidLength(f"{name} must have shape {want}, got shape {arr.shape}")
    out = np.ascontiguousarray(arr, dtype=np.float64)
    if finite and out.size and not np.isfinite(out).all():
        bad = np.flatnonzero(~np.isfinite(out.reshape(-1)))
        first = np.unravel_index(bad[0], out.shape) if out.ndim > 1 else (int(bad[0]),)
        idx = ", ".join(str(int(i)) for i in first)
        raise InvalidInput(
            f"{name} must be finite: {len(bad)} value(s) are NaN or infinite, the first at [{idx}] ({out[first]!r})"
        )
    return out


def float_array_any(value: ArrayLike, name: str) -> np.ndarray:
    """``value`` (a scalar or an array of any shape) as a contiguous finite float64 array."""
    try:
        ndim = np.ndim(value)
    except Exception as e:
        raise InvalidInput(f"{name} must be a number or an array of numbers: {e}") from None
    return float_array(np.atleast_1d(value), name, [None] * max(ndim, 1))


def index_array(value: ArrayLike, name: str, upper: Optional[int] = None) -> np.ndarray:
    """``value`` as a 1-D C-contiguous array of ``size_t`` (node indices).

    Accepts integer arrays and lists, a single integer, and boolean masks of
    length ``upper`` (converted with ``np.flatnonzero``).
    """
    if isinstance(value, (numbers.Integral, np.integer)) and not isinstance(value, (bool, np.bool_)):
        value = [int(value)]
    try:
        arr = np.asarray(value)
    except Exception as e:
        raise InvalidInput(f"{name} must be an array of node indices: {e}") from None
    if arr.dtype == bool:
        if arr.ndim != 1 or (upper is not None and arr.shape[0] != upper):
            raise InvalidLength(
                f"{name}: a boolean mask must have shape ({upper},) (one per node), got {arr.shape}"
            )
        arr = np.flatnonzero(arr)
    if arr.ndim != 1:
        raise InvalidLength(f"{name} must be a 1-D array of node indices, got shape {arr.shape}")
    if arr.size == 0:
        arr = arr.astype(np.intp)
    if not np.issubdtype(arr.dtype, np.integer):
        raise InvalidInput(f"{name} must hold integer node indices, got dtype {arr.dtype}")
    if arr.size and arr.min() < 0:
        raise InvalidInput(f"{name} must hold non-negative node indices, got {int(arr.min())}")
    if upper is not None and arr.size and arr.max() >= upper:
        k = int(np.argmax(arr >= upper))
        raise InvalidNode(f"{name}[{k}] = {int(arr[k])} is out of range: the model has {upper} nodes")
    return np.ascontiguousarray(arr, dtype=np.uintp)


def names_array(names: Sequence[bytes]):
    """A ``const char *const *`` array for ``names`` (keep the result alive during the call)."""
    import ctypes

    arr = (ctypes.c_char_p * max(len(names), 1))(*names)
    return arr


def address(c_array: Any) -> int:
    """Address of a ctypes array (for ``c_void_p`` arguments)."""
    import ctypes

    return ctypes.addressof(c_array)


def ptr(a: np.ndarray) -> int:
    """Address of a contiguous array's first element (for ``c_void_p`` arguments)."""
    return a.ctypes.data
