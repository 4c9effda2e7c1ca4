"""A short elastodynamics run with DOT and with projected Newton: iterations per frame, plotted."""
import sys
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import dd_opt

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
scene = {
    "name": "stretched_sheet",
    "mesh": {"grid": {"resolution": 1000}},       # the 2D procedural grid, 1000 triangles
    "material": {"young": 100, "density": 1},
    "time": {"dt": 0.025, "frames": 20},
    "script": {"name": "stretch"},
    "solver": {"subdomains": 4},
    "tolerance": {"cn": 1e-5},
}

fig, ax = plt.subplots()
ok = True
for method in ("dot", "pn"):
    simulation = dd_opt.Simulation(scene, method=method)
    frames = simulation.run()
    iterations = [f["iterations"] for f in frames]
    ok = ok and all(f["converged"] for f in frames)
    print(f"{method}: {sum(iterations) / len(iterations):.2f} iterations per frame, "
          f"{sum(f['time_s'] for f in frames):.3f} s")
    ax.plot(range(1, len(frames) + 1), iterations, marker="o", label=method)
ax.set_xlabel("frame")
ax.set_ylabel("iterations")
ax.legend()
fig.savefig(out / "iterations_per_frame.png", dpi=100, bbox_inches="tight")
sys.exit(0 if ok else 1)
