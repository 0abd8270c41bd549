"""Type stubs of the native module `diametral._native` (Rust, PyO3)."""

from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

__version__: str
DEFAULT_PRESET: str
TRAJECTORY_COLUMNS: List[str]
SWEEP_RESULT_COLUMNS: List[str]

class ConfigError(ValueError): ...
class InternalError(RuntimeError): ...

class NativeConfig:
    @staticmethod
    def preset(name: str) -> NativeConfig: ...
    @staticmethod
    def load(path: str) -> NativeConfig: ...
    @staticmethod
    def from_toml(text: str, name: str) -> NativeConfig: ...
    def to_toml(self) -> str: ...
    def to_json(self) -> str: ...
    def source(self) -> Tuple[str, str]: ...
    def replace(self, items: Sequence[Tuple[str, Any]]) -> NativeConfig: ...

class NativeRun:
    def summary_json(self) -> str: ...
    def feasible(self) -> bool: ...
    def trajectory(
        self,
    ) -> Tuple[Dict[str, npt.NDArray[np.float64]], npt.NDArray[np.uint8], List[str]]: ...
    def legs(self) -> Dict[str, npt.NDArray[np.float64]]: ...
    def forces(self) -> Dict[str, npt.NDArray[np.float64]]: ...
    def files(self) -> List[Tuple[str, bytes]]: ...
    def save(self, directory: str) -> List[str]: ...
    def report_html(self) -> str: ...

def presets() -> List[Tuple[str, str]]: ...
def simulate(config: NativeConfig) -> NativeRun: ...
def sweep(
    config: NativeConfig,
    axes: Sequence[Tuple[str, Sequence[float]]],
    threads: Optional[int] = None,
) -> Tuple[
    Dict[str, npt.NDArray[np.float64]],
    npt.NDArray[np.bool_],
    List[Tuple[str, List[str]]],
    float,
    int,
]: ...
def scheme(scheme: int, legs: Any) -> str: ...
def limits(config: NativeConfig, scan: Optional[Tuple[float, float]] = None) -> str: ...
def periodic(config: NativeConfig, apex_margin: float) -> str: ...
def _panic_for_test(in_worker: bool) -> None: ...
def optimize(
    config: NativeConfig,
    objective: str,
    knots: int,
    free: Sequence[Tuple[str, float, float]],
    margins: Sequence[Tuple[str, float]],
    apex_margin: Optional[float],
    periodic: bool,
    rate_bounds: Tuple[float, float],
    starts: int,
    max_evaluations: int,
    seed: int,
    threads: Optional[int],
) -> Tuple[str, str, Optional[str]]: ...
def pareto(
    config: NativeConfig,
    first: str,
    second: str,
    points: int,
    objective: str,
    knots: int,
    free: Sequence[Tuple[str, float, float]],
    margins: Sequence[Tuple[str, float]],
    apex_margin: Optional[float],
    periodic: bool,
    rate_bounds: Tuple[float, float],
    starts: int,
    max_evaluations: int,
    seed: int,
    threads: Optional[int],
) -> Tuple[str, str, str]: ...
