"""Axial vibration of an elastic bar through the nspfem Python API, against
its analytic first mode (Guo & Yang 2021, section 4.1; examples/vibration.toml).

L = 10 m, H = 1 m, E = 100 Pa, nu = 0, rho = 1 kg/m3, h = 0.2 m (51 x 6 nodes),
left end fixed, top and bottom fixed in y, v(x, 0) = 0.1 sin(pi x / 2L):
u_tip(t) = (0.1 / omega) sin(omega t), omega = pi/2 rad/s.

    python examples/python/bar.py --out out/python_bar [--python] [--end 4]

Writes OUT/bar_tip.png and prints the largest errors (tests/bar_vibration.rs
allows 5 % of the amplitudes). --python integrates the law with a NumPy
PythonBehaviour instead of the built-in `elastic` (the same result to round-off).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import nspfem

L, H, H_SPACING, E, RHO, V0 = 10.0, 1.0, 0.2, 100.0, 1.0, 0.1
OMEGA = np.pi / (2 * L) * np.sqrt(E / RHO)


class NumpyElastic(nspfem.PythonBehaviour):
    """Plane-strain isotropic linear elasticity (MFront's (xx, yy, zz, √2 xy))."""

    name = "numpy_elastic"
    material_properties = ["YoungModulus", "PoissonRatio"]

    def integrate(self, dt, nodes, strain0, dstrain, stress0, isv0, mp):
        young, nu = mp[:, 0:1], mp[:, 1:2]
        lam = young * nu / ((1 + nu) * (1 - 2 * nu))
        tr = dstrain[:, :3].sum(axis=1, keepdims=True)
        ds = young / (1 + nu) * dstrain
        ds[:, :3] += lam * tr
        return stress0 + ds


def build(behaviour: nspfem.Behaviour) -> tuple[nspfem.Model, np.ndarray]:
    i, j = np.meshgrid(np.arange(51), np.arange(6))
    xy = np.column_stack([(L * i / 50).ravel(), (H * j / 5).ravel()])
    m = nspfem.Model(xy, H_SPACING)
    m.add_material("bar", behaviour, RHO, np.arange(len(xy)), {"YoungModulus": E, "PoissonRatio": 0.0})
    x, y = xy.T
    m.prescribe_velocity(np.flatnonzero((y == 0) | (y == H)), "y")
    m.prescribe_velocity(np.flatnonzero(x == 0), "x")
    m.prescribe_velocity(np.flatnonzero(x == 0), "y")
    m.set_velocities(np.column_stack([V0 * np.sin(np.pi * x / (2 * L)), np.zeros_like(x)]))
    return m, np.flatnonzero(x == L)


def main() -> None:
    ap = argparse.ArgumentParser(description="bar vibration against its first mode")
    ap.add_argument("--out", type=Path, default=Path("out/python_bar"))
    ap.add_argument("--end", type=float, default=4.0, help="end time, s (one period: 4)")
    ap.add_argument("--python", action="store_true", help="integrate with a NumPy PythonBehaviour")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    behaviour = nspfem.Behaviour.from_python(NumpyElastic()) if args.python else nspfem.Behaviour.builtin("elastic")
    m, tip = build(behaviour)
    t, u, v = [0.0], [0.0], [V0]
    while m.time < args.end - 1e-12:
        m.advance_to(min(args.end, m.time + 0.05))
        t.append(m.time)
        u.append(m.displacements()[tip, 0].mean())
        v.append(m.velocities()[tip, 0].mean())
    t, u, v = map(np.asarray, (t, u, v))
    u_ref, v_ref = V0 / OMEGA * np.sin(OMEGA * t), V0 * np.cos(OMEGA * t)
    err_u = np.abs(u - u_ref).max() / (V0 / OMEGA)
    err_v = np.abs(v - v_ref).max() / V0
    print(f"{m.n_nodes} nodes, {m.steps} steps, behaviour {behaviour.name!r}")
    print(f"max tip displacement error {100 * err_u:.2f} % of {V0 / OMEGA:.4f} m, "
          f"velocity error {100 * err_v:.2f} % of {V0} m/s")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    tt = np.linspace(0, t[-1], 400)
    ax.plot(tt, V0 / OMEGA * np.sin(OMEGA * tt), "k-", lw=1, label="analytic first mode")
    ax.plot(t, u, "o", ms=3, label=f"nspfem ({behaviour.name}), error {100 * err_u:.2f} %")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("tip displacement $u_x$ (m)")
    ax.set_title(f"Bar vibration, {m.n_nodes} nodes")
    ax.legend()
    fig.tight_layout()
    png = args.out / "bar_tip.png"
    fig.savefig(png, dpi=120)
    print(f"wrote {png}")


if __name__ == "__main__":
    main()
