import os
import pathlib

import pytest

PROJECT_DATA = pathlib.Path(os.environ.get("DD_OPT_PROJECT_DATA_DIR", pathlib.Path(__file__).parents[2] / "data"))
SHARED_DATA = pathlib.Path(os.environ.get("DD_OPT_SHARED_DATA_DIR", pathlib.Path(__file__).parents[3] / "shared" / "data"))


def cli():
    """The dd_opt executable: $DD_OPT_CLI (set by ctest; it must exist), else the one of the
    module's build tree (skips without one)."""
    import dd_opt

    if "DD_OPT_CLI" in os.environ:
        path = pathlib.Path(os.environ["DD_OPT_CLI"])
        assert path.exists(), f"DD_OPT_CLI={path} does not exist"
        return path
    path = pathlib.Path(dd_opt.__file__).parents[2] / "apps" / "dd_opt"
    if not path.exists():
        pytest.skip(f"no dd_opt executable at {path}")
    return path


@pytest.fixture
def cat():
    import dd_opt

    return dd_opt.read_mesh(PROJECT_DATA / "cat_f1500.obj")


def grid(n, dim=2):
    """An n x n grid of the unit square in triangles (positively oriented), as (V, F)."""
    import numpy as np

    xs = np.linspace(0.0, 1.0, n)
    V = np.array([[x, y] for y in xs for x in xs], dtype=np.float64)
    F = []
    for j in range(n - 1):
        for i in range(n - 1):
            v = j * n + i
            F.append([v, v + 1, v + n + 1])
            F.append([v, v + n + 1, v + n])
    return V, np.array(F, dtype=np.int64)
