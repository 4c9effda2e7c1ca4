"""Composed objectives: derivatives against finite differences, methods reaching PN's minimum,
options honoured or refused by name, fixed nodes, callbacks."""
import numpy as np
import pytest

import dd_opt
from conftest import grid


def membrane(n=9, model="neo-hookean", **params):
    """The unit square pinned at its bottom edge, its top edge lifted by 0.3: (objective, start)."""
    V, F = grid(n)
    objective = dd_opt.Objective(len(V), 2)
    objective.add_simplices(V, F, model=model, **params)
    bottom, top = np.flatnonzero(V[:, 1] == 0.0), np.flatnonzero(V[:, 1] == 1.0)
    objective.fix(np.concatenate([bottom, top]))
    start = V.copy()
    start[:, 1] *= 1.0 + 0.3 * start[:, 1]  # the top edge at 1.3, the interior stretched smoothly
    return objective, start


def finite_difference_gradient(objective, x, h=1e-6):
    g = np.zeros_like(x)
    for i in range(x.shape[0]):
        for c in range(x.shape[1]):
            xp, xm = x.copy(), x.copy()
            xp[i, c] += h
            xm[i, c] -= h
            g[i, c] = (objective.value(xp) - objective.value(xm)) / (2 * h)
    return g


@pytest.mark.parametrize("model", ["neo-hookean", "fixed-corotational", "stable-neo-hookean", "symmetric-dirichlet",
                                   "arap", "mips", "amips", "conformal"])
def test_gradient_matches_finite_differences_for_every_model(model):
    objective, start = membrane(4, model=model, **({"mu": 1.0, "lambda_": 4.0} if "hookean" in model or
                                                     model == "fixed-corotational" else {}))
    rng = np.random.default_rng(1)
    x = start + 0.02 * rng.standard_normal(start.shape)
    f, g = objective.value_gradient(x)
    assert f == objective.value(x)
    fd = finite_difference_gradient(objective, x)
    free = np.ones(len(x), bool)
    free[[0, 1, 2, 3, 12, 13, 14, 15]] = False  # bottom and top rows of the 4 x 4 grid are fixed
    assert np.array_equal(g[~free], np.zeros_like(g[~free]))
    assert np.abs(g[free] - fd[free]).max() <= 1e-6 * max(1.0, np.abs(fd).max())


def test_springs_and_nodal_terms_match_finite_differences():
    rng = np.random.default_rng(2)
    n = 6
    objective = dd_opt.Objective(n, 3)
    edges = np.array([[i, j] for i in range(n) for j in range(i + 1, n)])
    objective.add_springs(edges, stiffness=rng.uniform(1, 2, len(edges)), rest_lengths=rng.uniform(0.5, 1, len(edges)))
    objective.add_nodal_quadratic(rng.uniform(0.5, 1, n), rng.standard_normal((n, 3)), weight=3.0)
    x = rng.standard_normal((n, 3))
    _, g = objective.value_gradient(x)
    assert np.abs(g - finite_difference_gradient(objective, x)).max() < 1e-6


@pytest.mark.parametrize("method", ["dot", "lbfgs-h", "lbfgs", "lbfgs-pd", "lbfgs-jh", "aqp", "gsdd"])
def test_every_method_reaches_pn_minimum(method):
    objective, start = membrane(mu=1.0, lambda_=4.0)
    x_pn, s_pn = dd_opt.solve(objective, start, "pn", gradient_tolerance=1e-9)
    assert s_pn["converged"]
    x, s = dd_opt.solve(objective, start, method, gradient_tolerance=1e-9, max_iterations=20000)
    assert s["converged"], s["termination"]
    assert np.abs(x - x_pn).max() < 1e-6
    assert np.all(np.diff(s["records"]["energy"]) <= 1e-12 * abs(s["records"]["energy"][0]))


def test_fixed_nodes_never_move_and_the_start_is_not_modified():
    objective, start = membrane()
    before = start.copy()
    x, s = dd_opt.solve(objective, start, "dot", subdomains=3, gradient_tolerance=1e-8)
    assert np.array_equal(start, before)
    fixed = (before[:, 1] == 0.0) | np.isclose(before[:, 1], 1.3)
    assert np.array_equal(x[fixed], before[fixed])
    assert s["options"]["stopping"]["gradient_tolerance"] == 1e-8


def test_fixed_coordinates_keep_their_values_and_the_others_move():
    V, F = grid(6)
    objective = dd_opt.Objective(len(V), 2)
    objective.add_simplices(V, F, model="neo-hookean", mu=1.0, lambda_=4.0)
    bottom, top = np.flatnonzero(V[:, 1] == 0.0), np.flatnonzero(V[:, 1] == 1.0)
    objective.fix(bottom)
    objective.fix(top, coordinates=np.array([1]))  # the top edge slides along x at height 1.3
    start = V.copy()
    start[:, 1] *= 1.0 + 0.3 * start[:, 1]
    start[top, 0] += 0.2                            # sheared: it slides back
    x, s = dd_opt.solve(objective, start, "pn", gradient_tolerance=1e-10)
    assert s["converged"]
    assert np.array_equal(x[bottom], start[bottom]) and np.array_equal(x[top, 1], start[top, 1])
    assert np.abs(x[top, 0] - start[top, 0]).min() > 1e-3
    with pytest.raises(ValueError, match=r"coordinates\[0\] = 2 is outside \[0, 2\)"):
        objective.fix(top, coordinates=np.array([2]))


def test_results_are_deterministic_and_equal_across_thread_counts():
    objective, start = membrane()
    x1, s1 = dd_opt.solve(objective, start, "dot", threads=1)
    x2, s2 = dd_opt.solve(objective, start, "dot", threads=2)
    assert np.array_equal(x1, x2) and s1["iterations"] == s2["iterations"]


def test_options_a_method_does_not_use_are_refused_by_name():
    objective, start = membrane()
    with pytest.raises(ValueError, match="history"):
        dd_opt.solve(objective, start, "pn", history=3)
    with pytest.raises(ValueError, match="subdomains"):
        dd_opt.solve(objective, start, "lbfgs", subdomains=4)
    with pytest.raises(ValueError, match='unknown method "newton"'):
        dd_opt.solve(objective, start, "newton")
    with pytest.raises(TypeError):
        dd_opt.solve(objective, start, "pn", tolerance=1e-3)
    with pytest.raises(ValueError, match='history: method "pn" does not use it'):
        dd_opt.solve(objective, start, "pn", history=5)  # PN's default: refused all the same
    with pytest.raises(ValueError, match='overlap_layers: method "lbfgs" does not use it'):
        dd_opt.solve(objective, start, "lbfgs", overlap_layers=0)
    with pytest.raises(ValueError, match="subdomains must be >= 1"):
        dd_opt.solve(objective, start, "dot", subdomains=0)
    x, s = dd_opt.solve(objective, start, "lbfgs", history=3)
    assert s["options"]["history"] == 3


def test_invalid_option_values_are_value_errors_with_the_solvers_messages():
    objective, start = membrane()
    with pytest.raises(ValueError, match="gradient_tolerance must be >= 0"):
        dd_opt.solve(objective, start, "pn", gradient_tolerance=-1.0)
    with pytest.raises(ValueError, match="history must be >= 0"):
        dd_opt.solve(objective, start, "lbfgs", history=-2)
    with pytest.raises(ValueError, match=r"line_search.armijo must be in \[0, 1\)"):
        dd_opt.solve(objective, start, "dot", armijo=1.5)


def test_an_inverted_start_is_reported_not_converged():
    objective, start = membrane()
    start[10] = start[11] + [0.0, 0.5]  # folds the triangles around node 10
    x, s = dd_opt.solve(objective, start, "pn")
    assert not s["converged"] and s["termination"] == "non_finite_value"


def test_callback_stops_the_solve():
    objective, start = membrane()
    x, s = dd_opt.solve(objective, start, "lbfgs", callback=lambda r: r["iteration"] < 2)
    assert s["termination"] == "user_abort" and s["iterations"] == 2


def test_values_at_rest_are_the_models_rest_energies_times_the_area():
    V, F = grid(5)
    for model, rest_density in (("symmetric-dirichlet", 4.0), ("mips", 2.0), ("neo-hookean", 0.0), ("arap", 0.0)):
        objective = dd_opt.Objective(len(V), 2)
        objective.add_simplices(V, F, model=model, weight=3.0)
        assert objective.value(V) == pytest.approx(3.0 * rest_density, abs=1e-12), model
    springs = dd_opt.Objective(3, 3)
    springs.add_springs(np.array([[0, 1], [1, 2]]), np.array([2.0, 4.0]), np.array([1.0, 1.0]), weight=0.5)
    springs.add_nodal_quadratic(np.array([1.0, 0.0, 2.0]), np.zeros((3, 3)))
    x = np.array([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [3.0, 0.5, 0.0]])
    # ½·0.5·2·(3 − 1)² + ½·0.5·4·(0.5 − 1)² + ½·(0 + 0 + 2·(9 + 0.25))
    assert springs.value(x) == pytest.approx(2.0 + 0.25 + 9.25, rel=1e-15)


def test_a_callback_may_evaluate_the_objective_it_watches():
    objective, start = membrane()
    seen = []
    x, s = dd_opt.solve(objective, start, "lbfgs", max_iterations=3,
                        callback=lambda r: seen.append(objective.value(start)))
    assert len(seen) == 3 and all(v == objective.value(start) for v in seen)


def test_a_refused_add_adds_nothing():
    V, F = grid(3)
    objective = dd_opt.Objective(len(V), 2)
    bad = F.copy()
    bad[-1] = bad[-1][::-1]  # only the last triangle inverted
    with pytest.raises(ValueError, match=r"elements\[7\] is not positively oriented"):
        objective.add_simplices(V, bad)
    assert objective.num_simplices == 0
    with pytest.raises(ValueError, match=r"stiffness\[1\] must be >= 0"):
        objective.add_springs(np.array([[0, 1], [1, 2]]), np.array([1.0, -1.0]), np.ones(2))
    assert objective.num_springs == 0


def test_bad_pieces_are_named():
    V, F = grid(3)
    objective = dd_opt.Objective(len(V), 2)
    with pytest.raises(ValueError, match='unknown model "rubber"'):
        objective.add_simplices(V, F, model="rubber")
    with pytest.raises(ValueError, match="mu"):
        objective.add_simplices(V, F, model="neo-hookean", mu=-1.0)
    with pytest.raises(ValueError, match="arap takes no parameter mu"):
        objective.add_simplices(V, F, model="arap", mu=1.0)
    with pytest.raises(ValueError, match="neo-hookean takes no parameter s"):
        objective.add_simplices(V, F, model="neo-hookean", s=2.0)
    with pytest.raises(ValueError, match="conformal is a model of triangles"):
        dd_opt.Objective(4, 3).add_simplices(np.eye(4, 3), np.array([[0, 1, 2, 3]]), model="conformal")
    with pytest.raises(ValueError, match=r"elements\[0\] is not positively oriented"):
        objective.add_simplices(V, F[:, ::-1].copy())
    with pytest.raises(ValueError, match=r"rest must have shape \(9, 2\)"):
        objective.add_simplices(V[:4].copy(), F)
    with pytest.raises(ValueError, match=r"edges\[0\] joins a node to itself"):
        objective.add_springs(np.array([[1, 1]]), np.ones(1), np.ones(1))
    objective.add_nodal_quadratic(np.ones(9), V)
    with pytest.raises(ValueError, match="already holds a nodal quadratic term"):
        objective.add_nodal_quadratic(np.ones(9), V)
    with pytest.raises(ValueError, match="dim must be 2 or 3"):
        dd_opt.Objective(4, 4)
