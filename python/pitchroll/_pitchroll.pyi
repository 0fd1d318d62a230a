"""The native part of pitchroll (Rust, PyO3): the experiments' runs and their results."""

from os import PathLike
from typing import Any, Callable, Dict, List, Optional, Tuple, Union

import numpy as np

__version__: str

class InvalidInput(ValueError):
    """An argument pitchroll cannot take: which one, its value, and what is allowed."""

Column = Union[np.ndarray, List[str]]
Progress = Optional[Callable[[int, int], Any]]
Path = Union[str, PathLike]

class NativeResult:
    @property
    def kind(self) -> str: ...
    @property
    def spec(self) -> str: ...
    @property
    def title(self) -> str: ...
    @property
    def completeness(self) -> Tuple[int, int]: ...
    def report(self) -> Optional[str]: ...
    def json(self) -> Optional[str]: ...
    def tables(self) -> List[Tuple[Optional[str], Dict[str, Column]]]: ...
    def write(
        self,
        *,
        csv: Optional[Path] = None,
        png: Optional[Path] = None,
        rrd: Optional[Path] = None,
        json: Optional[Path] = None,
    ) -> List[str]: ...

def sweep(
    args: Dict[str, Any], progress: Progress, threads: Optional[int], partial: bool
) -> NativeResult: ...
def basin(
    args: Dict[str, Any], progress: Progress, threads: Optional[int], partial: bool
) -> NativeResult: ...
def defaults() -> Dict[str, Any]: ...
def atlas(
    args: Dict[str, Any], progress: Progress, threads: Optional[int], partial: bool
) -> NativeResult: ...
def bifurcation(
    args: Dict[str, Any], progress: Progress, threads: Optional[int], partial: bool
) -> NativeResult: ...
def integrity(
    args: Dict[str, Any], progress: Progress, threads: Optional[int], partial: bool
) -> NativeResult: ...
