"""nspfem.run: the packaged command line on a scenario file."""

import csv

import numpy as np
import pytest

import nspfem
from _common import REPO, OMEGA, V0, bar_model


def test_run_vibration_returns_summary_and_writes_history(tmp_path):
    out = tmp_path / "vibration"
    summary = nspfem.run(REPO / "examples/vibration.toml", out=out, no_plots=True, no_vtk=True)
    assert isinstance(summary, dict)
    assert summary["nodes"] == 306
    assert summary["steps"] > 100
    assert "figures" in summary and "tip_ux" in str(summary["figures"])
    with open(out / "history.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    assert header[0] == "t" and "tip_ux" in header and "tip_vx" in header
    t = data[:, 0]
    assert abs(t[-1] - 4.0) < 1e-9
    vx = data[:, header.index("tip_vx")]
    assert np.max(np.abs(vx - V0 * np.cos(OMEGA * t))) <= 0.05 * V0


def test_run_agrees_with_the_model_api(tmp_path):
    out = tmp_path / "short"
    nspfem.run(REPO / "examples/vibration.toml", out=out, end=1.0, no_plots=True, no_vtk=True)
    with open(out / "history.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, last = rows[0], [float(v) for v in rows[-1]]
    assert abs(last[0] - 1.0) < 1e-12
    m, tip = bar_model(nspfem.Behaviour.builtin("elastic"))
    for t in np.arange(1, 21) * 0.05:  # the run ends its steps on the output times
        m.advance_to(t)
    # history.csv holds 13 significant digits.
    assert abs(m.displacements()[tip, 0].mean() - last[header.index("tip_ux")]) < 1e-13


def test_run_failure_raises_with_the_message(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text((REPO / "examples/vibration.toml").read_text().replace("spacing = 0.2", "spacing = -0.2"))
    with pytest.raises(nspfem.Error) as info:
        nspfem.run(bad, out=tmp_path / "bad")
    assert isinstance(info.value, nspfem.RunError)
    assert info.value.returncode != 0
    assert "spacing" in str(info.value)


def test_run_missing_scenario(tmp_path):
    with pytest.raises(nspfem.RunError, match="no_such.toml"):
        nspfem.run(tmp_path / "no_such.toml", out=tmp_path / "x")


def test_run_rejects_a_bad_end(tmp_path):
    with pytest.raises(nspfem.InvalidInput, match="end"):
        nspfem.run(REPO / "examples/vibration.toml", out=tmp_path / "x", end="soon")


def test_checkpoint_of_a_run_loads_in_python(tmp_path):
    out = tmp_path / "ckpt"
    summary = nspfem.run(REPO / "examples/vibration.toml", out=out, end=1.0, checkpoint_every=0.5,
                         no_plots=True, no_vtk=True)
    m = nspfem.Model.load(out / "checkpoint.nspfem")
    assert m.n_nodes == summary["nodes"] == 306
    assert m.time == pytest.approx(1.0) and m.steps == summary["steps"]
    assert m.material_names() == ["bar"]
    m.advance_to(1.5)
    assert m.time == pytest.approx(1.5)
