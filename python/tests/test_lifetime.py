"""Reference counts and memory over repeated calls, and Ctrl-C during a solve."""
import gc
import sys
import threading
import time
import _thread

import numpy as np
import pytest

import dd_opt
from conftest import grid


def resident_kib():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4


def small_disk():
    V, F = grid(5)
    return np.hstack([V, np.zeros((len(V), 1))]), F


def test_a_thousand_calls_leak_neither_references_nor_memory():
    V, F = small_disk()
    objective = dd_opt.Objective(len(V), 2)
    objective.add_simplices(V[:, :2].copy(), F)
    objective.fix(np.array([0, 4]))
    start = V[:, :2] * [1.2, 1.0]

    def calls():
        dd_opt.uv(V, F, method="pn")
        dd_opt.solve(objective, start, "lbfgs", callback=lambda r: None)
        dd_opt.deform(V[:, :2].copy(), F, np.array([0, 4]), np.array([[0.0, 0.0], [1.2, 0.0]]), method="pn")

    for _ in range(50):  # warm-up: caches, allocator pools, the registries
        calls()
    gc.collect()
    refs_before = (sys.getrefcount(V), sys.getrefcount(F), sys.getrefcount(start))
    memory_before = resident_kib()
    for _ in range(1000):
        calls()
    gc.collect()
    assert (sys.getrefcount(V), sys.getrefcount(F), sys.getrefcount(start)) == refs_before
    growth = resident_kib() - memory_before
    assert growth < 2048, f"resident memory grew by {growth} KiB over 1000 calls"


def large_membrane():
    V, F = grid(120)
    objective = dd_opt.Objective(len(V), 2)
    objective.add_simplices(V, F, model="neo-hookean", mu=1.0, lambda_=4.0)
    bottom, top = np.flatnonzero(V[:, 1] == 0.0), np.flatnonzero(V[:, 1] == 1.0)
    objective.fix(np.concatenate([bottom, top]))
    start = V.copy()
    start[:, 1] *= 1.0 + 0.3 * start[:, 1]
    return objective, start


@pytest.mark.parametrize("callback", [None, lambda record: time.sleep(0.01)], ids=["no callback", "a callback"])
def test_ctrl_c_interrupts_a_solve_and_the_objective_stays_usable(callback):
    objective, start = large_membrane()
    timer = threading.Timer(0.5, _thread.interrupt_main)
    began = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        # Plain L-BFGS on 29K DOFs with a tiny tolerance: far more than 0.5 s of iterations.
        dd_opt.solve(objective, start, "lbfgs", gradient_tolerance=1e-14, max_iterations=200000, callback=callback)
    # The solve stops within an iteration of the signal (without the check it runs ~40 s here).
    assert time.monotonic() - began < 5.0
    timer.join()
    x, s = dd_opt.solve(objective, start, "lbfgs", max_iterations=2)
    assert s["iterations"] == 2


def test_the_gil_is_released_during_a_solve():
    objective, start = large_membrane()
    count, done = [0], [False]

    def spin():
        while not done[0]:
            count[0] += 1

    thread = threading.Thread(target=spin)
    thread.start()
    try:
        dd_opt.solve(objective, start, "lbfgs", max_iterations=60, records=False)
    finally:
        done[0] = True
        thread.join()
    # With the GIL held through the solve the thread would run only while the solver waits for
    # it between iterations.
    assert count[0] > 1000000
