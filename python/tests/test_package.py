"""The package: every public name documented and in the type stubs, the name lists, help()."""
import ast
import pathlib
import pydoc
import re

import numpy as np

import dd_opt
from conftest import PROJECT_DATA


def stub_names():
    stub = pathlib.Path(dd_opt.__file__).with_suffix(".pyi")
    tree = ast.parse(stub.read_text())
    return {node.name for node in tree.body if isinstance(node, (ast.FunctionDef, ast.ClassDef))}


def test_every_public_name_is_in_the_type_stubs_and_has_a_docstring():
    assert set(dd_opt.__all__) <= stub_names()
    for name in dd_opt.__all__:
        assert getattr(dd_opt, name).__doc__, name


def test_help_shows_the_parameters_and_their_defaults():
    text = pydoc.render_doc(dd_opt.uv, renderer=pydoc.plaintext)
    for parameter in ("energy: str = 'symmetric-dirichlet'", "method: str = 'dot'", "tolerance: float = 0.001",
                      "callback: object = None"):
        assert parameter in text, parameter


def test_the_type_stubs_give_the_module_s_defaults():
    stub = ast.parse(pathlib.Path(dd_opt.__file__).with_suffix(".pyi").read_text())
    checked = 0
    for node in stub.body:
        if not isinstance(node, ast.FunctionDef) or not hasattr(dd_opt, node.name):
            continue
        text = pydoc.render_doc(getattr(dd_opt, node.name), renderer=pydoc.plaintext)
        args = node.args
        pairs = list(zip(args.args[len(args.args) - len(args.defaults):], args.defaults))
        pairs += [(a, d) for a, d in zip(args.kwonlyargs, args.kw_defaults) if d is not None]
        for arg, default in pairs:
            if isinstance(default, ast.Constant):
                pattern = rf"\b{arg.arg}: [^=,]+ = {re.escape(repr(default.value))}[,)]"
                assert re.search(pattern, text), f"{node.name}({arg.arg}=...): the stub says {default.value!r}"
                checked += 1
    assert checked > 20


def test_name_lists():
    assert {"dot", "pn", "lbfgs-h", "lbfgs-pd", "aqp"} <= set(dd_opt.methods())
    assert "symmetric-dirichlet" in dd_opt.uv_energies()
    assert dd_opt.model_names()[:3] == ["fixed-corotational", "stable-neo-hookean", "neo-hookean"]


def test_a_tet_mesh_reads_as_vertices_and_tets(tmp_path):
    V, T = dd_opt.read_mesh(PROJECT_DATA / "bunny5K.msh")
    assert V.shape[1] == 3 and T.shape[1] == 4 and T.min() == 0 and T.max() < len(V)
    dd_opt.write_vtu(tmp_path / "bunny.vtu", V, T, point_data={"displacement": np.zeros_like(V)})
    assert b"UnstructuredGrid" in (tmp_path / "bunny.vtu").read_bytes()[:400]
