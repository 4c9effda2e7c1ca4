"""UV-parameterize the shipped cat with DOT; plot the layout and the cat textured with a
checkerboard through its UV map (square checks on the surface mean low distortion)."""
import os
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

import dd_opt

data = pathlib.Path(os.environ.get("DD_OPT_PROJECT_DATA_DIR", pathlib.Path(__file__).parents[2] / "data"))
out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")

V, F = dd_opt.read_mesh(data / "cat_f1500.obj")
UV, summary = dd_opt.uv(V, F, method="dot", tolerance=1e-5)
print(f"{summary['iterations']} iterations, energy/area {summary['energy_normalized']:.6f}, "
      f"{summary['flipped']} flipped faces, {summary['time_s']:.3f} s")

# A face's checker colour from its UV centroid: 8 squares across the layout.
centroids = UV[F].mean(axis=1)
cells = np.floor(8 * (centroids - UV.min(axis=0)) / np.ptp(UV, axis=0).max()).astype(int)
colour = np.where(cells.sum(axis=1) % 2 == 0, 0.15, 0.9)

fig = plt.figure(figsize=(12, 6))
layout = fig.add_subplot(1, 2, 1)
layout.triplot(UV[:, 0], UV[:, 1], F, linewidth=0.2, color="k")
layout.set_aspect("equal")
layout.set_title("UV layout")
layout.set_axis_off()
surface = fig.add_subplot(1, 2, 2, projection="3d")
surface.add_collection3d(Poly3DCollection(V[F], facecolors=plt.cm.gray(colour), edgecolors="none"))
surface.auto_scale_xyz(*[(V[:, k].min(), V[:, k].max()) for k in range(3)])
surface.view_init(elev=20, azim=-60, vertical_axis="y")
surface.set_title("checkerboard through the UV map")
surface.set_axis_off()
fig.savefig(out / "cat_uv_checkerboard.png", dpi=100, bbox_inches="tight")
dd_opt.write_obj(out / "cat_uv.obj", V, F, uv=UV)
sys.exit(0 if summary["converged"] and summary["flipped"] == 0 else 1)
