"""Cost of a behaviour written in Python (NumPy) against the built-in `elastic`.

The same elastic block (gravity, base fixed) is stepped with each behaviour,
alternately, several times; the script prints the median wall time per step
and per node and step, and the difference: the price of integrating in Python
(the trampoline, the NumPy views and the NumPy arithmetic, under the GIL).

    python examples/python/bench_behaviour.py --nodes 2000 10000 --steps 50 --repeats 5
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import nspfem


class NumpyElastic(nspfem.PythonBehaviour):
    """Plane-strain isotropic linear elasticity, MFront's 4-component convention."""

    name = "numpy_elastic"
    material_properties = ["YoungModulus", "PoissonRatio"]

    def integrate(self, dt, nodes, strain0, dstrain, stress0, isv0, mp):
        young, nu = mp[:, 0:1], mp[:, 1:2]
        lam = young * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
        two_mu = young / (1.0 + nu)
        tr = dstrain[:, 0:1] + dstrain[:, 1:2] + dstrain[:, 2:3]
        ds = two_mu * dstrain
        ds[:, :3] += lam * tr
        return stress0 + ds


def block(n_target: int) -> tuple[np.ndarray, float]:
    """A 2:1 square lattice of about n_target nodes, spacing 0.1 m."""
    ny = max(2, int(round(np.sqrt(n_target / 2))))
    nx = max(2, int(round(n_target / ny)))
    h = 0.1
    x, y = np.meshgrid(np.arange(nx) * h, np.arange(ny) * h)
    return np.column_stack([x.ravel(), y.ravel()]), h


def timed_run(behaviour: nspfem.Behaviour, xy: np.ndarray, h: float, steps: int) -> float:
    """Seconds per step of `steps` steps (after 3 warm-up steps)."""
    m = nspfem.Model(xy, h)
    m.add_material("block", behaviour, 2000.0, np.arange(len(xy)), {"YoungModulus": 1e7, "PoissonRatio": 0.3})
    m.prescribe_velocity(np.flatnonzero(xy[:, 1] == 0), "x")
    m.prescribe_velocity(np.flatnonzero(xy[:, 1] == 0), "y")
    m.set_gravity(0.0, -10.0)
    for _ in range(3):
        m.step()
    t0 = time.perf_counter()
    for _ in range(steps):
        m.step()
    return (time.perf_counter() - t0) / steps


def callback_cost(n: int, calls: int) -> float:
    """Seconds per call of the integrate trampoline on n points, called directly
    (no solver): the Python side of a step (views, NumPy, result checks, copy)."""
    import ctypes

    from nspfem import host
    from nspfem._lib import HostPoints

    b = nspfem.Behaviour.from_python(NumpyElastic())
    key = next(k for k, v in host._REGISTRY.items() if v.obj is b.python_object)
    rng = np.random.default_rng(0)
    nodes = np.arange(n, dtype=np.uintp)
    e0, de, s0 = (rng.normal(size=(n, 4)) for _ in range(3))
    s1 = s0.copy()
    mp = np.tile([1e7, 0.3], (n, 1))
    isv = np.zeros((n, 0))
    pts = HostPoints(n, 1e-3, nodes.ctypes.data, e0.ctypes.data, de.ctypes.data, s0.ctypes.data,
                     s1.ctypes.data, isv.ctypes.data, isv.ctypes.data, 0, mp.ctypes.data, 2)
    failed, rdt, msg = ctypes.c_size_t(), ctypes.c_double(), ctypes.create_string_buffer(256)
    fn = ctypes.cast(host._INTEGRATE, ctypes.c_void_p).value
    c_fn = host.HOST_INTEGRATE(fn)  # call through the C function pointer: includes the C->Python entry
    args = (key, ctypes.addressof(pts), ctypes.addressof(failed), ctypes.addressof(rdt), ctypes.addressof(msg), 256)
    for _ in range(3):
        assert c_fn(*args) == 0
    t = []
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(calls):
            c_fn(*args)
        t.append((time.perf_counter() - t0) / calls)
    return statistics.median(t)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--nodes", type=int, nargs="+", default=[2000, 10000])
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    print("the integrate callback alone (called through its C pointer, no solver):")
    print(f"{'points':>7} {'µs/call':>10} {'ns/point':>10}")
    for n in [1, 100] + args.nodes:
        c = callback_cost(n, max(20, 200000 // max(n, 1)))
        print(f"{n:7d} {1e6 * c:10.1f} {1e9 * c / n:10.1f}")
    print("whole steps of the same model, built-in `elastic` against the Python one (medians):")
    builtin = nspfem.Behaviour.builtin("elastic")
    python = nspfem.Behaviour.from_python(NumpyElastic())
    print(f"{'nodes':>7} {'built-in µs/step':>17} {'Python µs/step':>15} {'built-in ns/node':>17} "
          f"{'Python ns/node':>15} {'overhead ns/node':>17} {'overhead µs/step':>17}")
    for n in args.nodes:
        xy, h = block(n)
        tb, tp = [], []
        for _ in range(args.repeats):  # alternate, so that a busy machine hurts both alike
            tb.append(timed_run(builtin, xy, h, args.steps))
            tp.append(timed_run(python, xy, h, args.steps))
        b, p = statistics.median(tb), statistics.median(tp)
        N = len(xy)
        print(f"{N:7d} {1e6 * b:17.1f} {1e6 * p:15.1f} {1e9 * b / N:17.1f} {1e9 * p / N:15.1f} "
              f"{1e9 * (p - b) / N:17.1f} {1e6 * (p - b):17.1f}")


if __name__ == "__main__":
    main()
