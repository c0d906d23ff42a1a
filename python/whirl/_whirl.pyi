"""Type stubs of the native module (crates/whirl-py)."""

from os import PathLike
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

class WhirlError(Exception): ...
class InputError(WhirlError): ...
class SolveError(WhirlError): ...

class Model:
    @staticmethod
    def load(path: Union[str, PathLike[str]]) -> "Model": ...
    @staticmethod
    def loads(text: str) -> "Model": ...
    def set(self, path: str, value: float) -> "Model": ...
    def get(self, path: str) -> Optional[float]: ...
    def to_toml(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def sha256(self) -> str: ...

def modal(model: Model, speed_rpm: float = 0.0, modes: int = 8) -> dict[str, Any]: ...
def campbell(model: Model, speeds_rpm: Sequence[float], modes: int = 8, order: float = 1.0) -> dict[str, Any]: ...
def unbalance(model: Model, speeds_rpm: Sequence[float], nodes: Sequence[int]) -> dict[str, Any]: ...
def simulate(model: Model) -> dict[str, Any]: ...
def sweep(
    model: Model,
    params: Sequence[Tuple[str, Sequence[float]]],
    continuation: Optional[str] = None,
    discard_revs: Optional[float] = None,
    record_revs: Optional[float] = None,
    steps_per_rev: Optional[float] = None,
    listed: bool = False,
    out: Optional[Union[str, PathLike[str]]] = None,
    shard: Optional[Tuple[int, int]] = None,
    chunk: int = 8,
    threads: int = 0,
    timeseries: bool = False,
) -> dict[str, Union[npt.NDArray[np.float64], npt.NDArray[np.int64], list[str]]]: ...
def branch(
    model: Model,
    param: str,
    start: float,
    end: float,
    harmonics: int = 7,
    subharmonic: int = 1,
    stability: bool = True,
    max_points: int = 2000,
    start_transient: Optional[float] = None,
    orbits: Sequence[float] = (),
) -> dict[str, Any]: ...
def merge(dirs: Sequence[Union[str, PathLike[str]]], out: Union[str, PathLike[str]]) -> int: ...
