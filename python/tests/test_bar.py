"""The bar vibration against its analytic first mode, built through the Model API
(the set-up, reference and tolerance of tests/bar_vibration.rs)."""

import numpy as np

import nspfem
from _common import OMEGA, V0, bar_model


def test_bar_matches_first_mode():
    m, tip = bar_model(nspfem.Behaviour.builtin("elastic"))
    assert m.n_nodes == 306 and len(tip) == 6
    amp_u = V0 / OMEGA
    err_u = err_v = 0.0
    for t in np.arange(1, 81) * 0.05:  # the scenario's output times, 0.05 .. 4 s
        m.advance_to(t)
        ux = m.displacements()[tip, 0].mean()
        vx = m.velocities()[tip, 0].mean()
        err_u = max(err_u, abs(ux - amp_u * np.sin(OMEGA * m.time)))
        err_v = max(err_v, abs(vx - V0 * np.cos(OMEGA * m.time)))
    assert abs(m.time - 4.0) < 1e-9
    print(f"max tip errors: u {100 * err_u / amp_u:.2f} %, v {100 * err_v / V0:.2f} % of the amplitudes")
    assert err_v <= 0.05 * V0
    assert err_u <= 0.05 * amp_u


def test_bar_conserves_energy_over_a_period():
    m, _ = bar_model(nspfem.Behaviour.builtin("elastic"))
    e0 = m.kinetic_energy() + m.elastic_energy()
    assert abs(e0 - 0.5 * m.masses() @ (V0 * np.sin(np.pi * m.positions()[:, 0] / 20)) ** 2) < 1e-12 * e0
    drift = 0.0
    while m.time < 4.0 - 1e-12:
        m.advance_to(min(4.0, m.time + 0.1))
        drift = max(drift, abs(m.kinetic_energy() + m.elastic_energy() - e0) / e0)
    print(f"energy drift {100 * drift:.3f} %")
    assert drift <= 0.01
