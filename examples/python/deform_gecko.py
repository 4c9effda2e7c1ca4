"""Deform the shipped gecko to its handle targets with DOT, and plot it before and after."""
import os
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import dd_opt

data = pathlib.Path(os.environ.get("DD_OPT_PROJECT_DATA_DIR", pathlib.Path(__file__).parents[2] / "data"))
out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")

V, F = dd_opt.read_mesh(data / "gecko.obj", dim=2)
handles = np.loadtxt(data / "gecko_constraints.txt", comments="#", ndmin=2)
vertices, targets = handles[:, 0].astype(np.int64), handles[:, 1:].copy()

X, summary = dd_opt.deform(V, F, vertices, targets, energy="sd", method="dot")
print(f"{summary['increments']} increments, {summary['iterations']} iterations, "
      f"energy/area {summary['energy_per_measure']:.6f}, {summary['flipped']} flipped, {summary['time_s']:.3f} s")

fig, axes = plt.subplots(1, 2, figsize=(10, 5))
for ax, P, title in zip(axes, (V, X), ("rest", "deformed")):
    ax.triplot(P[:, 0], P[:, 1], F, linewidth=0.3)
    ax.plot(targets[:, 0], targets[:, 1], "r.", markersize=4)
    ax.set_title(title)
    ax.set_aspect("equal")
fig.savefig(out / "gecko_deformed.png", dpi=100, bbox_inches="tight")
sys.exit(0 if summary["converged"] and summary["flipped"] == 0 else 1)
