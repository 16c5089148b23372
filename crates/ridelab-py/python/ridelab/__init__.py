"""ridelab: design and tune active suspension controllers, from Python.

The same Rust core as the ``ridelab`` command line, in-process: scenarios
(docs/model.md §7), one simulation (§3–§5), batch evaluation of candidate gains on all
threads with the GIL released, and the tune command (§6, §12), and the robustness (§11) and frequency (§13) commands.

    >>> import ridelab
    >>> s = ridelab.Scenario.paper()                    # the paper scenario (§2)
    >>> run = ridelab.simulate(s)                       # ridelab simulate
    >>> run.indicators["rci"]                           # ride comfort, m/s² (§5)
    >>> F = ridelab.evaluate(s, ["controller.k1", "controller.k2"], [[1.43, 9.69], [3.0, 1.0]])
    >>> result = ridelab.tune(s, "hosmc", pop=100, gen=100, seed=1)   # ridelab tune
    >>> study = ridelab.robustness(s, range(0, 100))                  # ridelab robustness

``ridelab.pymoo.TuningProblem`` is the same evaluation as a pymoo ``Problem``;
``ridelab.dask`` spreads batches over a ``dask.distributed.Client``.
"""

from typing import Any, Dict, Optional, Sequence, Union

from ._ridelab import (
    INDICATOR_NAMES,
    TRACE_COLUMNS,
    Evaluation,
    Evaluator,
    RidelabWarning,
    RobustnessResult,
    Run,
    Scenario,
    ScenarioError,
    SimulationError,
    TuneResult,
    __version__,
    evaluate,
    robustness,
    simulate,
    tune,
)
from ._ridelab import frequency as _frequency


class FrequencyResult(Dict[str, Dict[str, Any]]):
    """``frequency``'s result: ``{controller: {column: array}}`` in the controllers' order
    (the columns of ``frequency.csv``), and ``to_pandas()``."""

    def to_pandas(self) -> Any:
        """One ``pandas.DataFrame`` indexed by ``(controller, frequency_hz)``, a column per
        gain (the passive car's exact magnitudes ``*_exact`` NaN for the others)."""
        import pandas as pd

        frames = {k: pd.DataFrame(v).set_index("frequency_hz") for k, v in self.items()}
        return pd.concat(frames, names=["controller"])


def frequency(
    scenario: Scenario,
    *,
    controllers: Union[str, Sequence[str], None] = None,
    threads: Optional[int] = None,
) -> FrequencyResult:
    return FrequencyResult(_frequency(scenario, controllers=controllers, threads=threads))


frequency.__doc__ = _frequency.__doc__

__all__ = [
    "FrequencyResult",
    "INDICATOR_NAMES",
    "TRACE_COLUMNS",
    "Evaluation",
    "Evaluator",
    "RidelabWarning",
    "RobustnessResult",
    "Run",
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "TuneResult",
    "__version__",
    "evaluate",
    "frequency",
    "robustness",
    "simulate",
    "tune",
]
