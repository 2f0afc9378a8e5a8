"""The retrogressive failure of a sensitive-clay slope (Guo & Yang 2021, 5.1):
runs examples/slope.toml with nspfem.run and plots the front position, the
front velocity and the kinetic energy from history.csv, with the paper's
peaks from the scenario's [[published]] entries.

    python examples/python/slope.py --out out/python_slope            # 5 s, about 2-3 minutes on 2 cores
    python examples/python/slope.py --out out/python_slope --end 0.5  # a quick look

Writes OUT/slope_front.png (and the run's history.csv, summary.json, plots;
VTU frames with --vtk).
"""

from __future__ import annotations

import argparse
import ast
import csv
import re
from pathlib import Path

import numpy as np

import nspfem

SCENARIO = Path(__file__).resolve().parents[1] / "slope.toml"


def published(path: Path) -> dict[str, tuple[str, list[list[float]]]]:
    """The scenario's [[published]] entries: probe -> (label, points)."""
    text = path.read_text()
    try:
        import tomllib  # Python 3.11+

        entries = tomllib.loads(text).get("published", [])
        return {e["probe"]: (e.get("label", "published"), e.get("points", [])) for e in entries}
    except ImportError:  # older Python: the simple form slope.toml uses
        out = {}
        for block in text.split("[[published]]")[1:]:
            probe = re.search(r'probe\s*=\s*"([^"]+)"', block)
            label = re.search(r'label\s*=\s*"([^"]+)"', block)
            pts = re.search(r"points\s*=\s*(\[\[.*?\]\])", block, re.S)
            if probe and pts:
                out[probe.group(1)] = (label.group(1) if label else "published", ast.literal_eval(pts.group(1)))
        return out


def main() -> None:
    ap = argparse.ArgumentParser(description="slope failure: front position and velocity against the paper")
    ap.add_argument("--out", type=Path, default=Path("out/python_slope"))
    ap.add_argument("--end", type=float, default=None, help="stop at this time, s (the scenario's: 5)")
    ap.add_argument("--vtk", action="store_true", help="also write the VTU frames (about 60 MB for 5 s)")
    ap.add_argument("--progress", action="store_true", help="show nspfem's progress bar")
    args = ap.parse_args()

    summary = nspfem.run(SCENARIO, out=args.out, end=args.end, no_vtk=not args.vtk, quiet=not args.progress)
    with open(args.out / "history.csv", newline="") as f:
        rows = list(csv.reader(f))
    data = np.array(rows[1:], dtype=float)
    col = {name: data[:, k] for k, name in enumerate(rows[0])}
    t = col["t"]
    fig_ = summary.get("figures", {})
    print(f"{summary['nodes']} nodes, {summary['steps']} steps to t = {t[-1]:g} s, "
          f"{summary.get('wall_seconds', float('nan')):.1f} s wall")
    for key in ("runout", "retrogression", "peak_front_velocity", "peak_kinetic_energy"):
        if key in fig_:
            print(f"  {key}: {fig_[key]}")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    refs = published(SCENARIO)
    fig, axes = plt.subplots(3, 1, figsize=(7, 9), sharex=True)
    for ax, probe, label in zip(
        axes,
        ("front_x", "front_velocity", "kinetic_energy"),
        ("front position x (m)", "front velocity (m/s)", "kinetic energy (J/m)"),
    ):
        ax.plot(t, col[probe], "-", label="nspfem")
        if probe in refs:
            name, pts = refs[probe]
            pts = np.asarray(pts, dtype=float)
            ax.plot(pts[:, 0], pts[:, 1], "r*", ms=12, label=name)
            i = int(np.argmax(col[probe]))
            ax.plot(t[i], col[probe][i], "ko", mfc="none", ms=8,
                    label=f"nspfem peak {col[probe][i]:.3g} at {t[i]:.2f} s")
        ax.set_ylabel(label)
        ax.legend(fontsize=8)
    axes[-1].set_xlabel("t (s)")
    axes[0].set_title("Sensitive-clay slope (Guo & Yang 2021, 5.1)")
    fig.tight_layout()
    png = args.out / "slope_front.png"
    fig.savefig(png, dpi=120)
    print(f"wrote {png}")


if __name__ == "__main__":
    main()
