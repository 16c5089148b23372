"""Type stubs of the compiled part of ``ridelab`` (``ridelab._ridelab``).

Units are SI (m, s, kg, N, N/m, N·s/m, m/s²); "§n" is docs/model.md §n of the repository.
"""

from os import PathLike
from pathlib import Path
from typing import (
    Any, Callable, Dict, List, Literal, Mapping, Optional, Sequence, Tuple, Union, final, overload,
)

import numpy as np
import numpy.typing as npt

__version__: str
__all__ = [
    "Evaluation",
    "Evaluator",
    "INDICATOR_NAMES",
    "RidelabWarning",
    "RobustnessResult",
    "Run",
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "TRACE_COLUMNS",
    "TuneResult",
    "__version__",
    "evaluate",
    "frequency",
    "robustness",
    "simulate",
    "tune",
]

#: Every indicator name of ``indicators.json`` usable as an objective or constraint (§5, §10).
INDICATOR_NAMES: Tuple[str, ...]
#: The columns of ``trace.csv`` as (name, unit), in the file's order (§7).
TRACE_COLUMNS: Tuple[Tuple[str, str], ...]

_ArrayLike2 = Union[npt.ArrayLike, Sequence[Sequence[float]]]

class ScenarioError(ValueError):
    """Bad input; the message is the one ``ridelab`` prints after ``error: ``."""

class SimulationError(RuntimeError):
    """A run that failed on valid input (a diverged simulation, §3), with the CLI's message."""

class RidelabWarning(UserWarning):
    """What ridelab accepts but that cannot be what was meant (README's warnings table),
    emitted by ``simulate``, ``tune`` and ``robustness`` as ``CODE: message (check: …)``."""

@final
class Scenario:
    """A validated scenario (§7), every key defaulted to the paper scenario (§2). Immutable."""

    @staticmethod
    def paper() -> Scenario:
        """The embedded paper scenario: bump road, 1 N 1 Hz disturbance, hosmc with k1 = 1.43,
        k2 = 9.69, Ts = 1 ms, 10 s (§2)."""
    @staticmethod
    def from_toml(path: Union[str, PathLike]) -> Scenario:
        """Read a scenario file as ``ridelab simulate PATH`` does."""
    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> Scenario:
        """A scenario from a dict of tables (as the TOML file holds them); messages name ``<dict>``."""
    def replace(self, changes: Mapping[str, Any]) -> Scenario:
        """A copy with ``{"TABLE.KEY": value}`` applied (a table's dict, ``{"TABLE": {"KEY":
        value}}``, the same): the CLI's ``--set TABLE.KEY=VALUE``."""
    def to_toml(self) -> str:
        """Every key resolved, as TOML that reads back to an equal scenario (``ridelab check``)."""
    def to_dict(self) -> Dict[str, Any]:
        """``to_toml()`` as a dict of tables; ``Scenario.from_dict(s.to_dict()) == s``."""
    @property
    def source(self) -> Optional[str]:
        """The file it was read from, ``"<dict>"``, or None for the paper scenario."""
    @property
    def overrides(self) -> List[str]:
        """The ``TABLE.KEY=VALUE`` overrides applied by ``replace``, in order."""
    @property
    def controller(self) -> str:
        """The controller kind: passive, smc, hosmc, skyhook or lqr (§4, §12)."""
    @property
    def gains(self) -> Dict[str, float]:
        """The controller's parameters in their units (§4, §12)."""
    @property
    def sample_time(self) -> float:
        """Ts (s), §3."""
    @property
    def duration(self) -> float:
        """Duration (s), §3."""
    @property
    def samples(self) -> int:
        """Number of samples n = duration/Ts + 1 (§3)."""
    def __eq__(self, value: object, /) -> bool: ...
    def __hash__(self) -> int: ...

@final
class Run:
    """One simulation: what ``ridelab simulate`` writes."""

    @property
    def indicators(self) -> Dict[str, Any]:
        """``indicators.json``: rci (m/s²), rhi (N), cei (N), ci (N/s), psi1..psi5, … (§5, §10)."""
    @property
    def trace(self) -> Dict[str, np.ndarray]:
        """``trace.csv`` as float64 arrays, one per column in the file's order (§7)."""
    def to_pandas(self) -> Any:
        """The trace as a ``pandas.DataFrame``."""
    def to_files(self, dir: Union[str, "PathLike[str]"]) -> List[Path]:
        """Write ``indicators.json`` and ``trace.csv`` into ``dir`` as ``ridelab simulate
        --out dir`` does, byte for byte; returns their paths."""
    def plot(self) -> Any:
        """The figures of ``ridelab simulate --plot`` with matplotlib: a
        ``matplotlib.figure.Figure`` (``ridelab.plot.run``)."""

def simulate(scenario: Scenario) -> Run:
    """Simulate the scenario's controller once (§3–§5): ``ridelab simulate`` in memory.
    Raises SimulationError if the loop diverges."""

@final
class Evaluation:
    """Per candidate (row): objectives ``f`` (m × p, NaN rows when not simulated),
    constraints ``g`` (m × q, feasible when ≤ 0), ``ok`` (simulated), ``feasible`` and
    ``reasons`` (the CLI's message for rows that are not ok, else None). Immutable: the
    arrays are read-only."""

    @property
    def f(self) -> np.ndarray: ...
    @property
    def g(self) -> np.ndarray: ...
    @property
    def ok(self) -> np.ndarray: ...
    @property
    def feasible(self) -> np.ndarray: ...
    @property
    def reasons(self) -> List[Optional[str]]: ...
    @property
    def objective_names(self) -> List[str]: ...
    @property
    def constraint_names(self) -> List[str]: ...

@final
class Evaluator:
    """The tuning problem of ``ridelab tune`` (§6, §12) for the scenario's controller,
    evaluating batches in lanes on ``threads`` threads with the GIL released.

    ``names``: decision variables, with or without ``controller.``: k, alpha (smc);
    k1, k2, alpha (hosmc); c_sky, c_ground (skyhook); log10_q_acceleration,
    log10_q_travel, log10_q_tire, log10_q_velocity, log10_r (lqr). Unnamed variables
    keep the scenario's values."""

    def __new__(
        cls,
        scenario: Scenario,
        names: Sequence[str],
        objectives: Union[str, Sequence[str], None] = None,
        constraints: Optional[Mapping[str, float]] = None,
        stability_constraint: Optional[bool] = None,
        threads: Optional[int] = None,
    ) -> Evaluator: ...
    def __call__(self, values: _ArrayLike2) -> np.ndarray:
        """Objectives of each row of ``values`` (m × len(names)): an m × p array."""
    def evaluate(self, values: _ArrayLike2) -> Evaluation:
        """Objectives, constraints and reasons."""
    @property
    def names(self) -> List[str]: ...
    @property
    def variables(self) -> List[str]: ...
    @property
    def objective_names(self) -> List[str]: ...
    @property
    def constraint_names(self) -> List[str]: ...
    @property
    def bounds(self) -> List[Tuple[float, float]]:
        """``[tuning.bounds]`` of the named variables, in their decision units."""
    @property
    def scenario(self) -> Scenario:
        """The scenario with the evaluator's objectives, constraints and stability constraint
        written in: ``Evaluator(e.scenario, e.names)`` evaluates the same."""
    def __repr__(self) -> str: ...

@overload
def evaluate(
    scenario: Scenario,
    names: Sequence[str],
    values: _ArrayLike2,
    objectives: Union[str, Sequence[str], None] = None,
    *,
    threads: Optional[int] = None,
    reasons: Literal[False] = False,
) -> np.ndarray: ...
@overload
def evaluate(
    scenario: Scenario,
    names: Sequence[str],
    values: _ArrayLike2,
    objectives: Union[str, Sequence[str], None] = None,
    *,
    threads: Optional[int] = None,
    reasons: Literal[True],
) -> Tuple[np.ndarray, List[Optional[str]]]: ...
@overload
def evaluate(
    scenario: Sequence[Scenario],
    names: Sequence[str],
    values: _ArrayLike2,
    objectives: Union[str, Sequence[str], None] = None,
    *,
    threads: Optional[int] = None,
    reasons: Literal[False] = False,
) -> np.ndarray:
    """Each of k scenarios on every row: a k × m × p array."""
@overload
def evaluate(
    scenario: Sequence[Scenario],
    names: Sequence[str],
    values: _ArrayLike2,
    objectives: Union[str, Sequence[str], None] = None,
    *,
    threads: Optional[int] = None,
    reasons: Literal[True],
) -> Tuple[np.ndarray, List[List[Optional[str]]]]: ...

@final
class TuneResult:
    """What ``ridelab tune`` writes: ``pareto`` (pareto.csv columns), ``x``/``f`` (decision
    variables and objectives of the front), ``compromise`` (compromise.json), ``history``
    (history.csv columns) and the files' text. Immutable: the arrays are read-only and
    ``compromise`` is a fresh copy on each access."""

    @property
    def variables(self) -> List[str]: ...
    @property
    def objectives(self) -> List[str]: ...
    @property
    def pareto(self) -> Dict[str, np.ndarray]: ...
    @property
    def x(self) -> np.ndarray: ...
    @property
    def f(self) -> np.ndarray: ...
    @property
    def compromise(self) -> Dict[str, Any]: ...
    @property
    def history(self) -> Dict[str, np.ndarray]: ...
    @property
    def pareto_csv(self) -> str: ...
    @property
    def history_csv(self) -> str: ...
    @property
    def compromise_json(self) -> str: ...
    def to_pandas(self) -> Any: ...

def tune(
    scenario: Scenario,
    controller: Optional[str] = None,
    *,
    pop: Optional[int] = None,
    gen: Optional[int] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    algorithm: Optional[str] = None,
    stability_constraint: bool = False,
    objectives: Union[str, Sequence[str], None] = None,
    constraints: Optional[Mapping[str, float]] = None,
    bounds: Optional[Mapping[str, Tuple[float, float]]] = None,
    max_evals: Optional[int] = None,
    max_time: Optional[float] = None,
    progress: Union[Callable[[int, int], object], bool, None] = None,
) -> TuneResult:
    """``ridelab tune --controller CONTROLLER`` in memory (§6, §12): the same front,
    compromise and history for the same arguments; ``objectives`` (``"paper"``,
    ``"comfort"`` or indicator names), ``constraints`` and ``bounds`` change ``[tuning]``;
    ``progress(generation, generations)`` after each generation (``progress=True``: a
    tqdm progress bar, a widget in a notebook); Ctrl-C stops it."""

@final
class RobustnessResult:
    """Rows ``start … stop−1`` of a robustness study (§11): ``samples`` (samples.csv columns),
    ``summary`` (summary.json), the files' text; ``concat`` joins adjacent ranges."""

    @property
    def start(self) -> int: ...
    @property
    def stop(self) -> int: ...
    @property
    def controllers(self) -> List[str]: ...
    @property
    def samples(self) -> Dict[str, np.ndarray]: ...
    @property
    def samples_csv(self) -> str: ...
    @property
    def summary(self) -> Dict[str, Any]: ...
    @property
    def summary_json(self) -> str: ...
    def to_pandas(self) -> Any: ...
    @staticmethod
    def concat(parts: Sequence[RobustnessResult]) -> RobustnessResult: ...
    def __len__(self) -> int: ...

def robustness(
    scenario: Scenario,
    samples: Union[int, range, None] = None,
    *,
    controllers: Union[str, Sequence[str], None] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    progress: Union[Callable[[int, int], object], bool, None] = None,
) -> RobustnessResult:
    """``ridelab robustness`` in memory (§11); ``samples=range(a, b)`` gives exactly rows
    a … b−1 of the full run; ``progress(done, total)`` after each stretch of samples
    (``progress=True``: a tqdm progress bar)."""

def frequency(
    scenario: Scenario,
    *,
    controllers: Union[str, Sequence[str], None] = None,
    threads: Optional[int] = None,
) -> Dict[str, Dict[str, np.ndarray]]:
    """``ridelab frequency`` in memory (§13): per controller, the columns of frequency.csv."""
