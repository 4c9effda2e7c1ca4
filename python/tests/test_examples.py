"""Every example of examples/python runs and exits 0 (each checks its own result)."""
import os
import pathlib
import subprocess
import sys

import pytest

EXAMPLES = pathlib.Path(os.environ.get("DD_OPT_EXAMPLES_DIR", pathlib.Path(__file__).parents[2] / "examples" / "python"))


@pytest.mark.parametrize("example", sorted(p.name for p in EXAMPLES.glob("*.py")))
def test_example_runs(example, tmp_path):
    result = subprocess.run([sys.executable, str(EXAMPLES / example), str(tmp_path)], capture_output=True, text=True,
                            timeout=240)
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.strip()
    for png in tmp_path.glob("*.png"):
        assert png.stat().st_size > 1000
