# Type stubs of the dd_opt package (its functions are compiled, in dd_opt._core).
from os import PathLike
from typing import Any, Callable, Optional, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike[str]]
_Real = npt.NDArray[np.float64]
_Indices = npt.NDArray[np.integer[Any]]
_Summary = dict[str, Any]
_Callback = Optional[Callable[[dict[str, Any]], Optional[bool]]]

class MeshError(ValueError): ...
class SceneError(ValueError): ...
class DeformError(ValueError): ...
class TopologyError(ValueError): ...

def read_mesh(path: _Path, dim: Optional[int] = None) -> tuple[_Real, npt.NDArray[np.int32]]: ...
def write_obj(path: _Path, V: _Real, F: _Indices, uv: Optional[_Real] = None) -> None: ...
def write_vtu(
    path: _Path,
    V: _Real,
    elements: _Indices,
    point_data: Optional[dict[str, _Real]] = None,
    cell_data: Optional[dict[str, _Real]] = None,
) -> None: ...
def uv(
    V: _Real,
    F: _Indices,
    *,
    energy: str = "symmetric-dirichlet",
    method: str = "dot",
    tolerance: float = 1e-3,
    max_iterations: int = 20000,
    subdomains: int = 0,
    history: int = 5,
    initial: str = "cotan",
    refresh_interval: int = 20,
    refresh_energy_drop: float = 0.05,
    symmetric_merge: bool = True,
    overlap_layers: int = -1,
    coarse_space: str = "affine",
    hessian: str = "projected",
    bcqn_cure: bool = True,
    bcqn_blend: str = "adaptive",
    records: bool = True,
    threads: int = 0,
    callback: _Callback = None,
) -> tuple[_Real, _Summary]: ...
def deform(
    V: _Real,
    elements: _Indices,
    handles: _Indices,
    targets: _Real,
    *,
    energy: str = "sd",
    method: str = "pn",
    tolerance: float = 1e-5,
    increment_tolerance: float = 1e-2,
    max_iterations: int = 20000,
    max_halvings: int = 20,
    handle_strategy: str = "penalty",
    penalty_weight: float = 1.0,
    penalty_growth: float = 10.0,
    max_penalty_stages: int = 12,
    subdomains: int = 4,
    history: int = 5,
    mu: float = 1.0,
    lambda_: float = 1.0,
    bcqn_cure: bool = True,
    bcqn_blend: str = "adaptive",
    threads: int = 0,
    callback: _Callback = None,
) -> tuple[_Real, _Summary]: ...

class Simulation:
    def __init__(
        self,
        scene: Union[dict[str, Any], _Path],
        *,
        mesh_dir: Optional[_Path] = None,
        method: Optional[str] = None,
        threads: int = 0,
    ) -> None: ...
    def step(self, *, callback: _Callback = None) -> dict[str, Any]: ...
    def run(self, frames: Optional[int] = None, *, callback: _Callback = None) -> list[dict[str, Any]]: ...
    @property
    def positions(self) -> _Real: ...
    @property
    def velocities(self) -> _Real: ...
    @property
    def elements(self) -> npt.NDArray[np.int32]: ...
    @property
    def frame(self) -> int: ...
    @property
    def dimension(self) -> int: ...
    @property
    def method(self) -> str: ...
    @property
    def last_summary(self) -> _Summary: ...
    @property
    def scene(self) -> dict[str, Any]: ...
    def checkpoint(self, path: _Path) -> None: ...
    def resume(self, path: _Path) -> None: ...

class Objective:
    def __init__(self, num_nodes: int, dim: int) -> None: ...
    def add_simplices(
        self,
        rest: _Real,
        elements: _Indices,
        *,
        model: str = "neo-hookean",
        mu: Optional[float] = None,
        lambda_: Optional[float] = None,
        s: Optional[float] = None,
        weight: float = 1.0,
    ) -> None: ...
    def add_springs(self, edges: _Indices, stiffness: _Real, rest_lengths: _Real, *, weight: float = 1.0) -> None: ...
    def add_nodal_quadratic(self, weights: _Real, targets: _Real, *, weight: float = 1.0) -> None: ...
    def fix(self, nodes: _Indices, coordinates: Optional[_Indices] = None) -> None: ...
    def value(self, x: _Real) -> float: ...
    def value_gradient(self, x: _Real) -> tuple[float, _Real]: ...
    @property
    def num_nodes(self) -> int: ...
    @property
    def dim(self) -> int: ...
    @property
    def num_simplices(self) -> int: ...
    @property
    def num_springs(self) -> int: ...

def solve(
    objective: Objective,
    x0: _Real,
    method: str = "pn",
    *,
    gradient_tolerance: Optional[float] = None,
    relative_gradient_tolerance: Optional[float] = None,
    function_tolerance: Optional[float] = None,
    max_iterations: Optional[int] = None,
    min_iterations: Optional[int] = None,
    history: Optional[int] = None,
    armijo: Optional[float] = None,
    subdomains: Optional[int] = None,
    overlap_layers: Optional[int] = None,
    records: bool = True,
    threads: int = 0,
    callback: _Callback = None,
) -> tuple[_Real, _Summary]: ...
def methods() -> list[str]: ...
def model_names() -> list[str]: ...
def uv_energies() -> list[str]: ...
