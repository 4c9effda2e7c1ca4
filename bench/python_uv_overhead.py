"""The cost of the Python module over the command-line tool on one UV solve.

    PYTHONPATH=build/release/python /usr/bin/python3 bench/python_uv_overhead.py MESH [--cli build/release/apps/dd_opt]

Runs `dd_opt.uv` (default options, 2 threads) and `dd_opt uv` on MESH in turn, `--repeats`
times each, and prints the medians of: the Python call's wall time; the setup + solve time the
Python call's own summary reports; the setup + solve time of the CLI's summary.json; and the
overhead of the call over each (the array conversions in and out, the summary dict). The
iteration counts of all runs are printed too: they must be equal.
"""
import argparse
import json
import pathlib
import statistics
import subprocess
import tempfile
import time

import dd_opt

parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
parser.add_argument("mesh")
parser.add_argument("--cli", default="build/release/apps/dd_opt")
parser.add_argument("--repeats", type=int, default=3)
parser.add_argument("--threads", type=int, default=2)
args = parser.parse_args()

V, F = dd_opt.read_mesh(args.mesh)
wall, own, cli, iterations = [], [], [], set()
with tempfile.TemporaryDirectory() as out:
    for _ in range(args.repeats):
        began = time.perf_counter()
        _, summary = dd_opt.uv(V, F, threads=args.threads)
        wall.append(time.perf_counter() - began)
        own.append(summary["time_s"] + summary["setup_time_s"])
        iterations.add(("python", summary["iterations"]))
        subprocess.run([args.cli, "uv", args.mesh, "-o", str(pathlib.Path(out) / "uv.obj"), "--threads",
                        str(args.threads), "--quiet", "--no-pictures"], check=True, stdout=subprocess.DEVNULL)
        c = json.loads((pathlib.Path(out) / "summary.json").read_text())
        cli.append(c["time_s"] + c["setup_time_s"])
        iterations.add(("cli", c["iterations"]))

median = statistics.median
print(f"{args.mesh}: {len(F)} faces, iterations {sorted(iterations)}, medians of {args.repeats}")
print(f"dd_opt.uv wall {median(wall):.3f} s; its setup + solve {median(own):.3f} s; CLI setup + solve {median(cli):.3f} s")
print(f"overhead of dd_opt.uv: {100 * (median(wall) / median(own) - 1):+.2f} % over its own setup + solve, "
      f"{100 * (median(wall) / median(cli) - 1):+.2f} % over the CLI's")
