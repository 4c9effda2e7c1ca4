"""dd_opt: domain-decomposed quasi-Newton optimization on meshes, on NumPy arrays.

The three problems::

    UV, summary = dd_opt.uv(V, F, method="dot")                   # UV parameterization
    X, summary = dd_opt.deform(V, T, handles, targets)            # static deformation
    sim = dd_opt.Simulation("scene.json"); sim.run(40)            # elastodynamics

and objectives composed of the shipped element energies, solved by any method by name::

    objective = dd_opt.Objective(len(V), 2)
    objective.add_simplices(V, F, model="neo-hookean", mu=1.0, lambda_=4.0)
    objective.fix(pinned)
    x, summary = dd_opt.solve(objective, start, method="dot", subdomains=4)

Arrays are converted once on the way in (float64 positions, integer indices, C- or
Fortran-contiguous; anything else is a TypeError or ValueError naming the argument) and once
on the way out. Summaries are dicts with the fields of the command-line tool's summary.json;
their per-iteration records are one NumPy array per field. Solves release the GIL; Ctrl-C
interrupts them (KeyboardInterrupt) and a callback returning False stops them.
"""

from ._core import (
    DeformError,
    MeshError,
    Objective,
    SceneError,
    Simulation,
    TopologyError,
    deform,
    methods,
    model_names,
    read_mesh,
    solve,
    uv,
    uv_energies,
    write_obj,
    write_vtu,
)

__all__ = [
    "DeformError",
    "MeshError",
    "Objective",
    "SceneError",
    "Simulation",
    "TopologyError",
    "deform",
    "methods",
    "model_names",
    "read_mesh",
    "solve",
    "uv",
    "uv_energies",
    "write_obj",
    "write_vtu",
]
