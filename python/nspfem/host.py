"""Behaviours integrated in Python (``nspfem_behaviour_new_host``).

A :class:`PythonBehaviour` subclass describes its variables and implements
:meth:`PythonBehaviour.integrate` with NumPy; :meth:`nspfem.Behaviour.from_python`
turns an instance into a behaviour handle. The C library calls three
module-level ctypes trampolines (created once, never freed) with a small
integer key as the ``user`` pointer; the key maps to the Python object in a
registry until the library's ``destroy`` callback (the last model or handle
using it is gone) removes it.

The solver calls ``integrate`` while holding no GIL; the trampoline takes it
(ctypes does so on entry of a callback, from whatever thread calls it), so a
step with a Python behaviour runs its integration under the GIL and the rest
of the step without it.
"""

from __future__ import annotations

import ctypes
import itertools
import threading
import traceback
import warnings
from ctypes import byref, c_void_p
from typing import Any, Optional, Sequence, Union

import numpy as np

from . import _arrays as A
from ._lib import (
    HAS_HOST_BEHAVIOURS,
    HOST_DESTROY,
    HOST_INTEGRATE,
    HOST_STEP_OUTCOME,
    HostCallbacks,
    HostPoints,
    lib,
)
from .errors import Error, InvalidInput, check

__all__ = ["PythonBehaviour", "IntegrationFailure", "wrap_python_behaviour"]


class IntegrationFailure(Exception):
    """Raise from :meth:`PythonBehaviour.integrate` to fail the integration cleanly.

    Args:
        message: what went wrong (it ends up in the :class:`nspfem.IntegrationError`
            or :class:`nspfem.TimeStepError` raised to the caller when no retry succeeds).
        point: index (within the arrays given to ``integrate``) of the failing point.
        rdt: suggested ratio of the next trial time step to this one, in (0, 1);
            ``None`` lets the solver choose. The solver retries the step with a
            smaller time step (``nspfem.Model.set_step_limits`` bounds it).
    """

    def __init__(self, message: str, point: Optional[int] = None, rdt: Optional[float] = None):
        super().__init__(message)
        self.message = message
        self.point = point
        self.rdt = rdt


class PythonBehaviour:
    """Base class of constitutive behaviours written in Python.

    Subclasses set the class (or instance) attributes

    - ``name`` (str): the behaviour's name, as the model reports it;
    - ``internal_state_variables`` (list of str): scalar state variables, one
      column each of ``isv0``/``isv1`` (empty for none);
    - ``material_properties`` (list of str): properties per node, given to
      :meth:`nspfem.Model.add_material` and passed as columns of ``material_properties``;
    - ``wave_speed`` (float, m/s): P-wave speed for the CFL time step; 0 means
      from the properties ``YoungModulus`` and ``PoissonRatio`` (which must
      then be among ``material_properties``)

    and implement :meth:`integrate`. Optional :meth:`commit` / :meth:`reject`
    hear whether the last integration's results were kept (step accepted) or
    discarded (a rejected trial step, retried with a smaller time step).

    Conventions are MFront's plane strain ones: 4 components per point,
    ``(xx, yy, zz, √2·xy)`` for strains and stresses, Cauchy stress in Pa,
    tension positive.

    Any exception raised by :meth:`integrate` (or a result of the wrong shape
    or with NaN) fails the step cleanly: the model is left as before the
    step and the caller gets an :class:`nspfem.IntegrationError` whose
    message holds the Python exception's type and text (and whose
    ``__cause__`` is the exception itself when it was raised on the calling
    thread's call). Raise :class:`IntegrationFailure` to ask for a retry
    with a smaller step.

    Example (isotropic linear elasticity)::

        class Elastic(nspfem.PythonBehaviour):
            name = "py_elastic"
            material_properties = ["YoungModulus", "PoissonRatio"]

            def integrate(self, dt, nodes, strain0, dstrain, stress0, isv0, mp):
                E, nu = mp[:, 0:1], mp[:, 1:2]
                lam = E * nu / ((1 + nu) * (1 - 2 * nu))
                two_mu = E / (1 + nu)
                tr = dstrain[:, 0:1] + dstrain[:, 1:2] + dstrain[:, 2:3]
                ds = two_mu * dstrain
                ds[:, :3] += lam * tr
                return stress0 + ds
    """

    name: str = "python"
    internal_state_variables: Sequence[str] = ()
    material_properties: Sequence[str] = ()
    wave_speed: float = 0.0

    def integrate(
        self,
        dt: float,
        nodes: np.ndarray,
        strain0: np.ndarray,
        dstrain: np.ndarray,
        stress0: np.ndarray,
        isv0: np.ndarray,
        material_properties: np.ndarray,
    ) -> Union[np.ndarray, tuple[np.ndarray, np.ndarray]]:
        """Integrates the behaviour over one time step at ``n`` points.

        Args:
            dt: time step, s.
            nodes: (n,) model node index of each point (read-only view).
            strain0: (n, 4) total strain at the start of the step.
            dstrain: (n, 4) strain increment over the step.
            stress0: (n, 4) stress at the start of the step, Pa.
            isv0: (n, n_isv) internal state at the start of the step.
            material_properties: (n, n_mp) the material properties, in the
                order of ``material_properties``.

        The arrays are read-only views on the solver's buffers, valid only
        during the call (copy what you keep).

        Returns:
            ``stress1`` of shape (n, 4), or ``(stress1, isv1)`` with ``isv1``
            of shape (n, n_isv). Without ``isv1`` the state stays ``isv0``.
            The results are copied into the solver's buffers.
        """
        raise NotImplementedError(f"{type(self).__name__}.integrate is not implemented")

    def commit(self) -> None:
        """Called when the results of the last :meth:`integrate` were kept."""

    def reject(self) -> None:
        """Called when the results of the last :meth:`integrate` were discarded."""


class _Binding:
    """What the registry keeps for one wrapped Python behaviour."""

    __slots__ = ("obj", "name", "n_isv", "n_mp", "callbacks", "last_exception", "__weakref__")

    def __init__(self, obj: Any, name: str, n_isv: int, n_mp: int):
        self.obj = obj
        self.name = name
        self.n_isv = n_isv
        self.n_mp = n_mp
        self.callbacks: Optional[HostCallbacks] = None
        self.last_exception: Optional[BaseException] = None


_REGISTRY: dict[int, _Binding] = {}
_KEYS = itertools.count(1)
_LOCK = threading.Lock()


class _View:
    """An ``__array_interface__`` holder: a NumPy view on C memory, no copy."""

    __slots__ = ("__array_interface__",)

    def __init__(self, address: int, shape: tuple[int, ...], typestr: str, readonly: bool):
        self.__array_interface__ = {
            "data": (address, readonly),
            "shape": shape,
            "typestr": typestr,
            "version": 3,
        }


def _view(address: Optional[int], shape: tuple[int, ...], readonly: bool, typestr: str = "<f8") -> np.ndarray:
    if not address or 0 in shape:
        a = np.zeros(shape, dtype=np.dtype(typestr))
        a.flags.writeable = not readonly
        return a
    return np.asarray(_View(address, shape, typestr, readonly))


_SIZE_T = "<u%d" % ctypes.sizeof(ctypes.c_size_t)


def _result(obj: Any, value: Any, n: int, n_isv: int, nodes: np.ndarray):
    """Validates what ``integrate`` returned: (stress1, isv1 or None)."""
    cls = type(obj).__name__
    if isinstance(value, tuple):
        if len(value) != 2:
            raise TypeError(f"{cls}.integrate returned a tuple of {len(value)} items; expected stress1 or (stress1, isv1)")
        stress1, isv1 = value
    else:
        stress1, isv1 = value, None
    out: list[Optional[np.ndarray]] = []
    for label, arr, shape in (("stress1", stress1, (n, 4)), ("isv1", isv1, (n, n_isv))):
        if arr is None:
            if label == "stress1":
                raise TypeError(f"{cls}.integrate returned None; expected stress1 of shape {shape}")
            out.append(None)
            continue
        a = np.asarray(arr)
        if a.shape != shape:
            raise ValueError(f"{cls}.integrate returned {label} of shape {a.shape}; expected {shape} for {n} points")
        if not (np.issubdtype(a.dtype, np.floating) or np.issubdtype(a.dtype, np.integer)):
            raise TypeError(f"{cls}.integrate returned {label} of dtype {a.dtype}; expected float64")
        finite = np.isfinite(a)
        if not finite.all():
            k = int(np.flatnonzero(~finite.all(axis=1))[0])
            raise IntegrationFailure(
                f"{cls}.integrate returned a non-finite {label} at point {k} (node {int(nodes[k])}): {a[k]!r}", point=k
            )
        out.append(a)
    return out[0], out[1]


def _write_message(address: int, length: int, text: str) -> None:
    if not address or length == 0:
        return
    data = text.encode("utf-8", "replace")[: length - 1]
    data = data.decode("utf-8", "ignore").encode("utf-8")  # no cut character
    ctypes.memmove(address, data + b"\0", len(data) + 1)


def _integrate(user: Optional[int], points: Optional[int], failed_point: Optional[int], rdt: Optional[int],
               message: Optional[int], message_len: int) -> int:
    binding = None
    try:
        binding = _REGISTRY[user or 0]
        if not points:
            raise ValueError("the library passed no points")
        p = HostPoints.from_address(points)
        n, n_isv, n_mp = p.n, p.n_isv, p.n_mp
        if n == 0:
            return 0
        nodes = _view(p.nodes, (n,), True, _SIZE_T)
        strain0 = _view(p.strain0, (n, 4), True)
        dstrain = _view(p.dstrain, (n, 4), True)
        stress0 = _view(p.stress0, (n, 4), True)
        isv0 = _view(p.isv0, (n, n_isv), True)
        mp = _view(p.material_properties, (n, n_mp), True)
        value = binding.obj.integrate(p.dt, nodes, strain0, dstrain, stress0, isv0, mp)
        stress1, isv1 = _result(binding.obj, value, n, n_isv, nodes)
        # Everything checked: only now write the solver's buffers.
        np.copyto(_view(p.stress1, (n, 4), False), stress1, casting="unsafe")
        if isv1 is not None and n_isv:
            np.copyto(_view(p.isv1, (n, n_isv), False), isv1, casting="unsafe")
        return 0
    except BaseException as e:  # everything: nothing may unwind into C
        try:
            # The frames' locals hold views on the solver's buffers, which are
            # freed after the step: drop them (the traceback's lines stay).
            traceback.clear_frames(e.__traceback__)
            if binding is not None:
                binding.last_exception = e
            if isinstance(e, IntegrationFailure):
                text = e.message
                if e.point is not None and failed_point:
                    ctypes.c_size_t.from_address(failed_point).value = max(0, int(e.point))
                if e.rdt is not None and rdt and 0.0 < float(e.rdt) < 1.0:
                    ctypes.c_double.from_address(rdt).value = float(e.rdt)
            else:
                text = f"{type(e).__name__}: {e}"
                where = [f for f in traceback.extract_tb(e.__traceback__) if f.filename != __file__]
                if where:  # the innermost frame of the behaviour's own code
                    text += f" (Python, {where[-1].filename}:{where[-1].lineno} in {where[-1].name})"
            _write_message(message or 0, message_len, text)
        except BaseException:
            pass
        return 1


def _step_outcome(user: Optional[int], accepted: int) -> None:
    try:
        binding = _REGISTRY.get(user or 0)
        if binding is None:
            return
        if accepted:
            binding.last_exception = None  # a retry succeeded: that failure is history
        method = getattr(binding.obj, "commit" if accepted else "reject", None)
        if method is not None:
            method()
    except BaseException as e:
        try:
            warnings.warn(
                f"nspfem: {type(e).__name__} in the {'commit' if accepted else 'reject'} method of "
                f"Python behaviour: {e} (the step's outcome stands)",
                RuntimeWarning,
                stacklevel=1,
            )
        except BaseException:
            pass


def _destroy(user: Optional[int]) -> None:
    try:
        with _LOCK:
            _REGISTRY.pop(user or 0, None)
    except BaseException:
        pass


# Created once and never freed: the library may call them until the end of the process.
_INTEGRATE = HOST_INTEGRATE(_integrate)
_STEP_OUTCOME = HOST_STEP_OUTCOME(_step_outcome)
_DESTROY = HOST_DESTROY(_destroy)


def _names(obj: Any, attr: str) -> list[str]:
    value = getattr(obj, attr, ())
    if isinstance(value, str) or not all(isinstance(v, str) for v in value):
        raise InvalidInput(f"{type(obj).__name__}.{attr} must be a list of str, got {value!r}")
    names = list(value)
    dup = {v for v in names if names.count(v) > 1}
    if dup:
        raise InvalidInput(f"{type(obj).__name__}.{attr} names {sorted(dup)} more than once")
    return names


def wrap_python_behaviour(obj: Any) -> int:
    """Creates an ``nspfem_behaviour`` for ``obj``; returns the raw handle."""
    if not HAS_HOST_BEHAVIOURS:
        raise Error(
            "this libnspfem has no nspfem_behaviour_new_host: Python behaviours need a newer "
            "library (rebuild and reinstall the package)"
        )
    if isinstance(obj, type):
        raise InvalidInput(f"Behaviour.from_python wants an instance: pass {obj.__name__}(), not the class")
    cls = type(obj).__name__
    if not callable(getattr(obj, "integrate", None)):
        raise InvalidInput(f"{cls} has no integrate method")
    name = getattr(obj, "name", None)
    if not isinstance(name, str) or not name:
        raise InvalidInput(f"{cls}.name must be a non-empty str, got {name!r}")
    isv = _names(obj, "internal_state_variables")
    mp = _names(obj, "material_properties")
    c = A.as_float(getattr(obj, "wave_speed", 0.0), f"{cls}.wave_speed")
    if c < 0:
        raise InvalidInput(f"{cls}.wave_speed must be ≥ 0 (0: from YoungModulus and PoissonRatio), got {c}")
    if c == 0 and not {"YoungModulus", "PoissonRatio"} <= set(mp):
        raise InvalidInput(
            f"{cls}.wave_speed is 0, so the wave speed comes from the material properties "
            f"YoungModulus and PoissonRatio, which {cls}.material_properties ({mp}) lacks; set wave_speed (m/s)"
        )
    isv_b = [A.as_name(v, f"{cls}.internal_state_variables") for v in isv]
    mp_b = [A.as_name(v, f"{cls}.material_properties") for v in mp]
    isv_arr = A.names_array(isv_b)
    mp_arr = A.names_array(mp_b)
    binding = _Binding(obj, name, len(isv), len(mp))
    binding.callbacks = HostCallbacks(_INTEGRATE, _STEP_OUTCOME, _DESTROY)
    with _LOCK:
        key = next(_KEYS)
        _REGISTRY[key] = binding
    out = c_void_p()
    try:
        check(
            lib.nspfem_behaviour_new_host(
                A.as_name(name, f"{cls}.name"),
                ctypes.cast(isv_arr, c_void_p),
                len(isv),
                ctypes.cast(mp_arr, c_void_p),
                len(mp),
                c,
                byref(binding.callbacks),
                key,
                byref(out),
            ),
            "nspfem_behaviour_new_host",
        )
    except BaseException:
        _destroy(key)  # the library does not call destroy when creation fails
        raise
    return int(out.value or 0)


def pending_exception(behaviour_objects: Sequence[Any]) -> Optional[BaseException]:
    """The last exception raised inside one of these Python behaviours (and forgets it)."""
    ids = {id(o) for o in behaviour_objects}
    for b in list(_REGISTRY.values()):
        if id(b.obj) in ids and b.last_exception is not None:
            e, b.last_exception = b.last_exception, None
            return e
    return None


def forget_exceptions(behaviour_objects: Sequence[Any]) -> None:
    """Drops the exceptions recorded for these objects (before a new call)."""
    ids = {id(o) for o in behaviour_objects}
    for b in list(_REGISTRY.values()):
        if id(b.obj) in ids:
            b.last_exception = None
