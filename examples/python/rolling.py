"""Elastic cylinder rolling down a 60-degree incline (Guo & Yang 2021, 4.2),
through nspfem.run on examples/rolling_slip.toml (mu = 0.3) and
examples/rolling_stick.toml (mu = 0.9), against the analytic centre
displacement of a rigid cylinder:

    slip  (tan theta > 3 mu):  1/2 g t^2 (sin theta - mu cos theta)
    stick (tan theta <= 3 mu): 1/3 g t^2 sin theta

    python examples/python/rolling.py --out out/python_rolling [--case slip|stick|both] [--end 2]

Writes OUT/rolling.png (and each run's files in OUT/slip, OUT/stick); prints
the largest relative error for t >= 0.5 s (tests/contact_examples.rs allows 5 %).
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

import nspfem

EXAMPLES = Path(__file__).resolve().parents[1]
G, THETA = 10.0, np.pi / 3
CASES = {
    "slip": (EXAMPLES / "rolling_slip.toml", lambda t: 0.5 * G * t**2 * (np.sin(THETA) - 0.3 * np.cos(THETA))),
    "stick": (EXAMPLES / "rolling_stick.toml", lambda t: G * t**2 * np.sin(THETA) / 3),
}


def history(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    data = np.array(rows[1:], dtype=float)
    return {name: data[:, k] for k, name in enumerate(rows[0])}


def main() -> None:
    ap = argparse.ArgumentParser(description="rolling cylinder against the analytic centre displacement")
    ap.add_argument("--out", type=Path, default=Path("out/python_rolling"))
    ap.add_argument("--case", choices=["slip", "stick", "both"], default="both")
    ap.add_argument("--end", type=float, default=None, help="end time, s (the scenarios': 2)")
    args = ap.parse_args()
    cases = ["slip", "stick"] if args.case == "both" else [args.case]

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for case in cases:
        scenario, exact = CASES[case]
        out = args.out / case
        summary = nspfem.run(scenario, out=out, end=args.end, no_vtk=True, no_plots=True)
        h = history(out / "history.csv")
        t, d = h["t"], h["centre_disp"]
        late = t >= 0.5
        rel = d[late] / exact(t[late]) - 1
        err = rel[np.argmax(np.abs(rel))] if late.any() else float("nan")  # signed, largest in size
        print(f"{case}: {summary['nodes']} nodes, {summary['steps']} steps, "
              f"centre displacement {d[-1]:.4f} m at {t[-1]:g} s (analytic {exact(t[-1]):.4f} m), "
              f"largest relative error for t >= 0.5 s: {100 * err:+.2f} %")
        ax.plot(t, exact(t), "k-", lw=1)
        ax.plot(t[::4], d[::4], "o", ms=3, label=f"{case} ({scenario.name}), largest error {100 * err:+.1f} %")
    ax.plot([], [], "k-", lw=1, label="rigid cylinder, analytic")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("centre displacement along the incline (m)")
    ax.set_title("Elastic cylinder on a 60° incline")
    ax.legend()
    fig.tight_layout()
    png = args.out / "rolling.png"
    args.out.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=120)
    print(f"wrote {png}")


if __name__ == "__main__":
    main()
