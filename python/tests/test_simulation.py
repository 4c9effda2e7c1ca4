"""dd_opt.Simulation: a JSON-scene dict, an original DOT script, checkpoint and resume."""
import _thread
import json
import subprocess
import threading
import time

import numpy as np
import pytest

import dd_opt
from conftest import SHARED_DATA, cli

GRID_SCENE = {
    "name": "grid",
    "mesh": {"grid": {"resolution": 200}},
    "material": {"young": 100, "density": 1},
    "time": {"dt": 0.025, "frames": 6},
    "script": {"name": "stretch"},
    "solver": {"method": "dot", "subdomains": 2},
    "tolerance": {"cn": 1e-5},
}


def test_a_dict_scene_steps_to_the_cn_target():
    sim = dd_opt.Simulation(GRID_SCENE)
    assert sim.frame == 0 and sim.dimension == 2 and sim.method == "dot"
    records = sim.run()
    assert len(records) == 6 and sim.frame == 6
    assert all(r["converged"] and r["grad_norm"] <= r["target"] for r in records)
    assert sim.positions.shape == (sim.velocities.shape[0], 2)
    assert sim.last_summary["converged"]
    assert sim.scene["solver"]["subdomains"] == 2


def test_frames_equal_the_command_line_tools_bit_for_bit(tmp_path):
    (tmp_path / "grid.json").write_text(json.dumps(GRID_SCENE))
    subprocess.run([str(cli()), "simulate", str(tmp_path / "grid.json"), "--out", str(tmp_path / "out"), "--threads", "2",
                    "--quiet", "--no-pictures"], check=True, stdout=subprocess.DEVNULL)
    frames = json.loads((tmp_path / "out" / "summary.json").read_text())["frames"]
    records = dd_opt.Simulation(GRID_SCENE, threads=2).run()
    assert [(r["iterations"], r["grad_norm"]) for r in records] == [(f["iterations"], f["grad_norm"]) for f in frames]


def test_method_override_and_same_iterations_as_a_second_run():
    a = dd_opt.Simulation(GRID_SCENE, method="pn")
    b = dd_opt.Simulation(GRID_SCENE, method="pn")
    ra, rb = a.run(3), b.run(3)
    assert a.method == "pn"
    assert [r["iterations"] for r in ra] == [r["iterations"] for r in rb]
    assert np.array_equal(a.positions, b.positions)


def test_resume_from_a_checkpoint_continues_bit_identically(tmp_path):
    straight = dd_opt.Simulation(GRID_SCENE)
    straight.run(4)
    first = dd_opt.Simulation(GRID_SCENE)
    first.run(2)
    first.checkpoint(tmp_path / "state.bin")
    resumed = dd_opt.Simulation(GRID_SCENE)
    resumed.resume(tmp_path / "state.bin")
    assert resumed.frame == 2
    resumed.run(2)
    assert np.array_equal(resumed.positions, straight.positions)
    assert np.array_equal(resumed.velocities, straight.velocities)


def test_an_original_dot_script_runs_with_its_mesh_directory():
    script = SHARED_DATA / "dot-scenes" / "bunny5K_LTSS_DOT.txt"
    if not script.exists():
        pytest.skip(f"no shared data at {SHARED_DATA}")
    sim = dd_opt.Simulation(script, mesh_dir=SHARED_DATA / "tet")
    r = sim.step()
    assert r["converged"] and sim.dimension == 3 and sim.method == "dot"


def test_the_callback_sees_every_iteration_and_false_ends_the_frame_and_the_run():
    sim = dd_opt.Simulation(GRID_SCENE)
    seen = []
    record = sim.step(callback=lambda r: seen.append(r["iteration"]))
    assert seen == list(range(1, record["iterations"] + 1)) and record["converged"]
    records = sim.run(4, callback=lambda r: r["iteration"] < 2)
    assert len(records) == 1 and records[0]["termination"] == "user_abort" and records[0]["iterations"] == 2
    assert sim.frame == 2
    assert sim.step()["converged"]


def test_ctrl_c_ends_a_run_with_keyboard_interrupt():
    sim = dd_opt.Simulation(dict(GRID_SCENE, time={"dt": 0.025, "frames": 1000}))
    timer = threading.Timer(0.3, _thread.interrupt_main)
    began = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        sim.run(callback=lambda r: time.sleep(0.005))
    timer.join()
    assert time.monotonic() - began < 5.0 and 0 < sim.frame < 1000


def test_scene_errors_name_the_field():
    bad = dict(GRID_SCENE, material={"young": 100, "density": 1, "poisson": 0.5})
    with pytest.raises(dd_opt.SceneError, match="/material/poisson"):
        dd_opt.Simulation(bad)
    with pytest.raises(dd_opt.SceneError, match="youngs"):
        dd_opt.Simulation(dict(GRID_SCENE, material={"youngs": 1}))
    with pytest.raises(ValueError, match="unknown method"):
        dd_opt.Simulation(GRID_SCENE, method="nope")
