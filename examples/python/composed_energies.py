"""A composition of shipped energies: a neo-Hookean sheet pinned along its top edge, its bottom
corners tied by springs to two anchors, every node pulled down by a nodal quadratic term; solved
with DOT and with projected Newton, which must agree."""
import sys

import numpy as np

import dd_opt

n = 21                                            # n x n nodes on the unit square
xs = np.linspace(0.0, 1.0, n)
V = np.array([[x, y] for y in xs for x in xs])
F = np.array([[v, v + 1, v + n + 1] for j in range(n - 1) for v in range(j * n, j * n + n - 1)] +
             [[v, v + n + 1, v + n] for j in range(n - 1) for v in range(j * n, j * n + n - 1)])
top = np.flatnonzero(V[:, 1] == 1.0)
corners = np.array([0, n - 1])                   # the bottom corners, pulled towards anchors

sheet = dd_opt.Objective(len(V) + 2, 2)           # two more nodes: the anchors
rest = np.vstack([V, [[-0.5, -0.5], [1.5, -0.5]]])
sheet.add_simplices(rest, F, model="neo-hookean", mu=10.0, lambda_=40.0)
sheet.add_springs(np.array([[corners[0], len(V)], [corners[1], len(V) + 1]]), stiffness=np.array([5.0, 5.0]),
                  rest_lengths=np.array([0.0, 0.0]))
# ½ m |x − t|² with t the rest position 9.81 lower: each node pulled down and back towards rest.
mass = np.full(len(rest), 1.0 / len(V))
sheet.add_nodal_quadratic(mass, rest - [0.0, 9.81], weight=1.0)
sheet.fix(np.concatenate([top, [len(V), len(V) + 1]]))

x_pn, pn = dd_opt.solve(sheet, rest, "pn", gradient_tolerance=1e-10)
x_dot, dot = dd_opt.solve(sheet, rest, "dot", subdomains=4, gradient_tolerance=1e-10)
print(f"pn: {pn['iterations']} iterations, energy {pn['final_energy']:.10f}")
print(f"dot: {dot['iterations']} iterations, energy {dot['final_energy']:.10f}")
print(f"bottom corners at {x_pn[corners].round(4).tolist()}; max |x_dot - x_pn| = {np.abs(x_dot - x_pn).max():.1e}")
sys.exit(0 if pn["converged"] and dot["converged"] and np.abs(x_dot - x_pn).max() < 1e-6 else 1)
