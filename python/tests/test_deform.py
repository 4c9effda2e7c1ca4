"""dd_opt.deform: the gecko with its handles, and a 3D bar, against the C++ result's invariants."""
import json
import subprocess

import numpy as np
import pytest

import dd_opt
from conftest import PROJECT_DATA, cli, grid


def read_handles(path):
    rows = [line.split() for line in path.read_text().splitlines() if line.strip() and not line.startswith("#")]
    return np.array([int(r[0]) for r in rows]), np.array([[float(v) for v in r[1:]] for r in rows])


def test_gecko_reaches_the_handles_without_flips():
    V, F = dd_opt.read_mesh(PROJECT_DATA / "gecko.obj", dim=2)
    handles, targets = read_handles(PROJECT_DATA / "gecko_constraints.txt")
    X, s = dd_opt.deform(V, F, handles, targets, method="pn")
    assert s["converged"] and s["flipped"] == 0 and s["max_flipped_at_any_iterate"] == 0
    assert np.array_equal(X[handles], targets)
    assert X.shape == V.shape


def test_gecko_equals_the_command_line_tool(tmp_path):
    V, F = dd_opt.read_mesh(PROJECT_DATA / "gecko.obj", dim=2)
    handles, targets = read_handles(PROJECT_DATA / "gecko_constraints.txt")
    X, s = dd_opt.deform(V, F, handles, targets, method="dot", threads=2)
    subprocess.run([str(cli()), "deform", str(PROJECT_DATA / "gecko.obj"), "--handles",
                    str(PROJECT_DATA / "gecko_constraints.txt"), "-o", str(tmp_path), "--method", "dot",
                    "--threads", "2", "--quiet", "--no-picture"], check=True, stdout=subprocess.DEVNULL)
    c = json.loads((tmp_path / "summary.json").read_text())
    assert (s["iterations"], s["increments"], s["energy"]) == (c["iterations"], c["increments"], c["energy"])


def test_methods_agree_on_a_stretched_square():
    V, F = grid(8)
    left = np.flatnonzero(V[:, 0] == 0.0)
    right = np.flatnonzero(V[:, 0] == 1.0)
    handles = np.concatenate([left, right])
    targets = np.vstack([V[left], V[right] + [0.5, 0.0]])
    results = {m: dd_opt.deform(V, F, handles, targets, method=m, tolerance=1e-6)
               for m in ("pn", "dot", "lbfgs-h")}
    for m, (X, s) in results.items():
        assert s["converged"], m
    assert np.abs(results["dot"][0] - results["pn"][0]).max() < 1e-4
    assert abs(results["dot"][1]["energy"] - results["pn"][1]["energy"]) < 1e-8 * results["pn"][1]["energy"]


def test_deform_callback_receives_the_solve_number_and_flips_and_can_stop():
    V, F = grid(6)
    handles = np.flatnonzero(V[:, 0] == 1.0)
    fixed = np.flatnonzero(V[:, 0] == 0.0)
    seen = []

    def watch(record):
        seen.append((record["solve"], record["flipped"]))
        return False

    X, s = dd_opt.deform(V, F, np.concatenate([fixed, handles]),
                         np.vstack([V[fixed], V[handles] + [0.3, 0.0]]), method="pn", callback=watch)
    assert seen == [(1, 0)]
    assert s["termination"] == "user_abort" and not s["converged"]


def test_penalty_and_increments_reach_the_same_gecko_minimum():
    V, F = dd_opt.read_mesh(PROJECT_DATA / "gecko.obj", dim=2)
    handles, targets = read_handles(PROJECT_DATA / "gecko_constraints.txt")
    runs = {st: dd_opt.deform(V, F, handles, targets, method="pn", tolerance=1e-6, handle_strategy=st)
            for st in ("penalty", "increments")}
    (Xp, sp), (Xi, si) = runs["penalty"], runs["increments"]
    assert sp["converged"] and si["converged"]
    assert sp["penalty_stages"] >= 1 and si["penalty_stages"] == 0
    assert sp["max_flipped_at_any_iterate"] == 0 and np.array_equal(Xp[handles], targets)
    assert abs(sp["energy"] - si["energy"]) <= 1e-8 * si["energy"]


def test_deform_errors_name_the_cause():
    V, F = grid(4)
    with pytest.raises(ValueError, match=r"targets must have shape \(2, 2\)"):
        dd_opt.deform(V, F, np.array([0, 1]), np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"handles\[1\] = 99 is outside"):
        dd_opt.deform(V, F, np.array([0, 99]), np.zeros((2, 2)))
    with pytest.raises(ValueError, match='unknown energy "rubber"'):
        dd_opt.deform(V, F, np.array([0]), np.zeros((1, 2)), energy="rubber")
    with pytest.raises(ValueError, match="elements must have shape"):
        dd_opt.deform(V, np.zeros((2, 4), dtype=np.int64), np.array([0]), np.zeros((1, 2)))
    with pytest.raises(ValueError, match='unknown handle_strategy "springs"'):
        dd_opt.deform(V, F, np.array([0]), np.zeros((1, 2)), handle_strategy="springs")
    with pytest.raises(ValueError, match="penalty_growth is used only by handle_strategy penalty"):
        dd_opt.deform(V, F, np.array([0]), np.zeros((1, 2)), handle_strategy="increments", penalty_growth=2.0)
