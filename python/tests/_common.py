"""Shared by the tests: the repository, the bar of examples/vibration.toml,
a NumPy elastic behaviour, snapshots of every field."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import nspfem

#: The repository (the tests run the scenarios of its examples/ folder).
REPO = Path(os.environ.get("NSPFEM_REPO", Path(__file__).resolve().parents[2]))

requires_host = pytest.mark.skipif(
    not nspfem.HAS_HOST_BEHAVIOURS,
    reason="the installed libnspfem has no nspfem_behaviour_new_host (include/nspfem.h does not declare it yet): "
    "Python behaviours cannot run",
)

# The bar (Guo & Yang 2021, 4.1; examples/vibration.toml).
L, H, SPACING = 10.0, 1.0, 0.2
E, RHO = 100.0, 1.0
V0 = 0.1  # m/s
OMEGA = np.pi / 2  # rad/s = (pi / 2L) sqrt(E / rho)


def bar_nodes() -> np.ndarray:
    """51 × 6 nodes, row after row, as the scenario's rectangle generator places them."""
    nx, ny = 50, 5
    i, j = np.meshgrid(np.arange(nx + 1), np.arange(ny + 1))
    return np.column_stack([(L * i / nx).ravel(), (H * j / ny).ravel()])


def bar_model(behaviour: nspfem.Behaviour, nu: float = 0.0):
    """The bar through the Model API; returns (model, tip node indices)."""
    xy = bar_nodes()
    m = nspfem.Model(xy, SPACING, alpha=1.5)
    m.add_material("bar", behaviour, RHO, np.arange(len(xy)), {"YoungModulus": E, "PoissonRatio": nu})
    x, y = xy[:, 0], xy[:, 1]
    m.prescribe_velocity(np.flatnonzero((y == 0.0) | (y == H)), "y", 0.0)
    left = np.flatnonzero(x == 0.0)
    m.prescribe_velocity(left, "x", 0.0)
    m.prescribe_velocity(left, "y", 0.0)
    v = np.zeros_like(xy)
    v[:, 0] = V0 * np.sin(np.pi * x / (2 * L))
    m.set_velocities(v)
    return m, np.flatnonzero(x == L)


class NumpyElastic(nspfem.PythonBehaviour):
    """Plane-strain isotropic linear elasticity, MFront's 4-component convention."""

    name = "numpy_elastic"
    material_properties = ["YoungModulus", "PoissonRatio"]

    def integrate(self, dt, nodes, strain0, dstrain, stress0, isv0, mp):
        young, nu = mp[:, 0:1], mp[:, 1:2]
        lam = young * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
        two_mu = 2.0 * (young / (2.0 * (1.0 + nu)))
        tr = dstrain[:, 0:1] + dstrain[:, 1:2] + dstrain[:, 2:3]
        ds = two_mu * dstrain
        ds[:, :3] += lam * tr
        return stress0 + ds


def fields(m: nspfem.Model, isv: tuple[str, ...] = ()) -> dict[str, bytes]:
    """Every field of the model (and its clock) as bytes, for bit-for-bit comparisons."""
    out = {
        "time": np.float64(m.time).tobytes(),
        "dt": np.float64(m.dt).tobytes(),
        "steps": np.uint64(m.steps).tobytes(),
    }
    for name in (
        "positions", "initial_positions", "displacements", "velocities", "accelerations", "stresses",
        "strains", "masses", "nodal_areas", "boundary_flags", "prescribed_flags", "triangles",
    ):
        out[name] = getattr(m, name)().tobytes()
    for name in isv:
        out["isv:" + name] = m.internal_state(name).tobytes()
    return out
