"""Every example of examples/python runs and exits 0 (each checks its own result)."""
import os
import pathlib
import subprocess
import sys

import pytest

EXAMPLES = pathlib.Path(os.environ.get("DD_OPT_EXAMPLES_DIR", pathlib.Path(__file__).parents[2] / "examples" / "python"))


# What each example writes into the folder it is given.
OUTPUTS = {
    "composed_energies.py": [],
    "deform_gecko.py": ["gecko_deformed.png"],
    "simulation_iterations.py": ["iterations_per_frame.png"],
    "uv_checkerboard.py": ["cat_uv_checkerboard.png", "cat_uv.obj"],
}


def test_every_example_is_listed():
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(OUTPUTS)


@pytest.mark.parametrize("example", sorted(OUTPUTS))
def test_example_runs_and_writes_its_outputs(example, tmp_path):
    result = subprocess.run([sys.executable, str(EXAMPLES / example), str(tmp_path)], capture_output=True, text=True,
                            timeout=240)
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.strip()
    for name in OUTPUTS[example]:
        assert (tmp_path / name).stat().st_size > 1000, name
