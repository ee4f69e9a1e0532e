"""Type stub of the avc extension module (Rust, pyo3). See the docstrings for examples."""

from os import PathLike
from typing import Any, Literal, Optional, Sequence, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, PathLike[str]]
_Real = npt.ArrayLike
_F64 = npt.NDArray[np.float64]
_C128 = npt.NDArray[np.complex128]

class AvcError(Exception):
    """Bad input or a failed computation: the message `avc` (the CLI) prints for it."""

class Frf:
    """An FRF: .f (lines,) Hz, .h (lines, outputs, inputs) complex, .coherence, .std."""

    @property
    def f(self) -> _F64: ...
    @property
    def h(self) -> _C128: ...
    @property
    def coherence(self) -> Optional[_F64]: ...
    @property
    def std(self) -> Optional[_F64]: ...
    @property
    def outputs(self) -> list[str]: ...
    @property
    def inputs(self) -> list[str]: ...
    @property
    def averages(self) -> Optional[int]: ...
    @property
    def df(self) -> Optional[float]: ...
    def save(self, path: _Path, comments: Sequence[str] = ...) -> None: ...

def frf(
    u: _Real,
    y: _Real,
    fs: float,
    nperseg: int = 16384,
    noverlap: Optional[int] = None,
    window: Literal["hann", "hann-symmetric", "hamming", "flattop", "rectangular"] = "hann",
    detrend: Literal["none", "constant", "linear"] = "constant",
    estimator: Literal["h1", "h2", "lpm"] = "h1",
    fmin: Optional[float] = None,
    fmax: Optional[float] = None,
    inputs: Optional[Sequence[str]] = None,
    outputs: Optional[Sequence[str]] = None,
    lpm_degree: int = 2,
    lpm_half_width: Optional[int] = None,
) -> Frf:
    """Welch H1/H2 (scipy csd conventions) with coherence and std, or the LPM."""

@overload
def read_frf(
    path: _Path, format: Literal["auto", "csv", "uff"] = "auto", full: Literal[False] = False
) -> tuple[_F64, _C128, Optional[_F64]]: ...
@overload
def read_frf(path: _Path, format: Literal["auto", "csv", "uff"] = "auto", *, full: Literal[True]) -> Frf: ...
def write_frf(
    path: _Path,
    f: _Real,
    h: npt.ArrayLike,
    coherence: Optional[_Real] = None,
    outputs: Optional[Sequence[str]] = None,
    inputs: Optional[Sequence[str]] = None,
    std: Optional[_Real] = None,
    comments: Sequence[str] = ...,
) -> None: ...
def read_record(
    path: _Path,
    format: Literal["auto", "csv", "uff", "mat"] = "auto",
    variable: Optional[str] = None,
    time_column: Optional[int] = None,
    fs: Optional[float] = None,
) -> tuple[float, dict[str, _F64]]: ...

class Model:
    """A state-space model with channel names (the project's model JSON)."""

    def __init__(
        self,
        a: _Real,
        b: _Real,
        c: _Real,
        d: _Real,
        ts: Optional[float] = None,
        inputs: Optional[Sequence[str]] = None,
        outputs: Optional[Sequence[str]] = None,
    ) -> None: ...
    @property
    def a(self) -> _F64: ...
    @property
    def b(self) -> _F64: ...
    @property
    def c(self) -> _F64: ...
    @property
    def d(self) -> _F64: ...
    @property
    def ts(self) -> Optional[float]: ...
    @property
    def inputs(self) -> list[str]: ...
    @property
    def outputs(self) -> list[str]: ...
    @property
    def fit(self) -> Optional[float]: ...
    @property
    def singular_values(self) -> Optional[_F64]: ...
    def poles(self) -> _C128: ...
    def modes(self) -> _F64:
        """Rows (frequency Hz, damping ratio) by increasing frequency."""
    def freqresp(self, f: _Real) -> _C128: ...
    def save(self, path: _Path, description: Optional[str] = None) -> None: ...
    def to_json(self) -> str: ...

def load_model(path: _Path) -> Model: ...
def identify(
    f: _Real,
    h: npt.ArrayLike,
    order: Union[int, Literal["auto"]],
    domain: Literal["continuous", "discrete"] = "continuous",
    ts: Optional[float] = None,
    fmin: Optional[float] = None,
    fmax: Optional[float] = None,
    q: Optional[int] = None,
    alpha: Optional[float] = None,
    d_zero: bool = False,
    stable: Literal["reflect", "shift", "none"] = "reflect",
    weight: Literal["none", "coherence", "std"] = "none",
    coherence: Optional[_Real] = None,
    std: Optional[_Real] = None,
    refine: Optional[Literal["ml"]] = None,
    exp_decay: Optional[float] = None,
    inputs: Optional[Sequence[str]] = None,
    outputs: Optional[Sequence[str]] = None,
) -> Model: ...

class Controller:
    """The real-time repetitive MPC: step(y) -> u once per period ts."""

    @property
    def ninputs(self) -> int: ...
    @property
    def noutputs(self) -> int: ...
    @property
    def ts(self) -> float: ...
    def step(self, y: Union[float, Sequence[float], _F64]) -> _F64: ...
    def step_into(self, y: Union[float, Sequence[float], _F64], out: _F64) -> None: ...
    def reset(self) -> None: ...
    def set_applied_input(self, u: _Real) -> None: ...
    def telemetry(self) -> tuple[Optional[float], Optional[float]]: ...
    def state_estimate(self) -> _F64: ...

class Design:
    """A repetitive Laguerre MPC design (avc design)."""

    @property
    def ts(self) -> float: ...
    @property
    def inputs(self) -> list[str]: ...
    @property
    def outputs(self) -> list[str]: ...
    @property
    def internal_model(self) -> list[str]: ...
    @property
    def gain(self) -> _F64: ...
    @property
    def kalman_gain(self) -> _F64: ...
    @property
    def eigenvalues(self) -> _C128: ...
    @property
    def lqr_eigenvalues(self) -> _C128: ...
    @property
    def observer_eigenvalues(self) -> _C128: ...
    @property
    def full_loop_radius(self) -> float: ...
    @property
    def decision_variables(self) -> int: ...
    @property
    def settings(self) -> dict[str, Any]: ...
    @property
    def plant(self) -> Model: ...
    def controller(
        self, drc: Optional[bool] = None, saturation: Optional[Literal["rollout", "paper"]] = None
    ) -> Controller: ...
    def to_json(self) -> str: ...
    def save(self, path: _Path) -> None: ...

def design(
    plant: Union[Model, _Path],
    disturbance: Union[Model, _Path],
    config: Union[None, dict[str, Any], _Path] = None,
) -> Design: ...
def load_design(path: _Path) -> Design: ...

class Runs:
    """A runs directory in memory: runs["mpc"] -> dict channel -> array."""

    @property
    def manifest(self) -> dict[str, Any]: ...
    @property
    def controllers(self) -> list[str]: ...
    @property
    def fs(self) -> Optional[float]: ...
    @property
    def command_scale(self) -> Optional[float]: ...
    @property
    def output_delay(self) -> Optional[int]: ...
    def __getitem__(self, controller: str) -> dict[str, _F64]: ...
    def __len__(self) -> int: ...
    def __contains__(self, controller: str) -> bool: ...
    def save(self, dir: _Path) -> None: ...

def simulate(
    design: Union[Design, _Path],
    scenario: Literal["pulse", "chirp", "random", "saturation"],
    controllers: Sequence[str] = ...,
    rig: Optional[_Path] = None,
    duration: Optional[float] = None,
    out: Optional[_Path] = None,
) -> Runs: ...
def read_runs(path: _Path, format: Literal["auto", "csv", "uff", "mat"] = "auto") -> Runs: ...
def analyze(
    runs: Union[Runs, _Path],
    nperseg: Optional[int] = None,
    mode_window: float = 0.05,
    amplification_db: float = 1.0,
    out: Optional[_Path] = None,
) -> dict[str, Any]: ...
