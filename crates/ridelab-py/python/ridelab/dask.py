"""Spread ridelab batches over a Dask cluster (``dask.distributed``).

    from dask.distributed import Client, LocalCluster
    import ridelab, ridelab.dask

    client = Client(LocalCluster(n_workers=2, threads_per_worker=1))   # or Client("tcp://host:8786")
    F = ridelab.dask.evaluate(ridelab.Scenario.paper(), ["controller.k1", "controller.k2"],
                              values, client=client, chunk=2000)

    study = ridelab.dask.robustness(scenario, range(0, 100_000), client=client, chunk=5000)

Each chunk of candidates (or of samples) is one task; the results are gathered in order and equal the
single-process ``ridelab.evaluate`` bit for bit (every candidate is its own simulation:
how the batch is cut changes nothing). Scenarios travel as their source text and
overrides (a csv road is read again from its path on the worker). Each task simulates on
``threads`` threads (default 1: Dask runs one task per worker thread, and the GIL is
released while a task simulates, so a worker's threads all compute).
"""

from __future__ import annotations

from typing import Optional, Sequence, Union

import numpy as np

from ._ridelab import RobustnessResult, Scenario
from ._ridelab import evaluate as _evaluate
from ._ridelab import robustness as _robustness

__all__ = ["evaluate", "robustness"]


def _evaluate_chunk(scenario, names, values, objectives, threads):
    return _evaluate(scenario, names, values, objectives, threads=threads)


def _chunks(n: int, chunk: int):
    if chunk < 1:
        raise ValueError(f"chunk: expected at least 1, found {chunk}")
    return [(a, min(a + chunk, n)) for a in range(0, n, chunk)]


def evaluate(
    scenario: Union[Scenario, Sequence[Scenario]],
    names: Sequence[str],
    values,
    objectives: Optional[Sequence[str]] = None,
    *,
    client,
    chunk: int = 1000,
    threads: int = 1,
) -> np.ndarray:
    """``ridelab.evaluate`` over a Dask cluster, in chunks of ``chunk`` candidates.

    ``scenario`` is one Scenario, or a sequence of them (a grid of scenarios, e.g. built
    with ``replace``), each evaluated on every row of ``values`` (m × len(names)).
    Returns the m × p objectives (NaN rows as ``ridelab.evaluate``), or for a sequence of
    k scenarios a k × m × p array; identical bit for bit to the single-process result.
    ``client`` is a ``dask.distributed.Client``.
    """
    values = np.ascontiguousarray(values, dtype=float)
    if values.ndim != 2 or values.shape[1] != len(names):
        raise ValueError(
            f"values: expected an m × {len(names)} array (one column per name), found shape {values.shape}"
        )
    single = isinstance(scenario, Scenario)
    scenarios = [scenario] if single else list(scenario)
    names = list(names)
    objectives = None if objectives is None else list(objectives)
    pieces = _chunks(values.shape[0], chunk)
    futures = [
        [
            client.submit(_evaluate_chunk, s, names, values[a:b], objectives, threads, pure=False)
            for a, b in pieces
        ]
        for s in scenarios
    ]
    gathered = client.gather(futures)
    if values.shape[0] == 0:
        # the width comes from the scenario's objectives
        p = _evaluate(scenarios[0], names, values, objectives).shape[1] if scenarios else 0
        out = np.empty((len(scenarios), 0, p))
    else:
        out = np.stack([np.vstack(parts) for parts in gathered])
    return out[0] if single else out


def _robustness_chunk(scenario, samples, controllers, seed, threads):
    return _robustness(scenario, samples, controllers=controllers, seed=seed, threads=threads)


def robustness(
    scenario: Scenario,
    samples=None,
    *,
    client,
    chunk: int = 1000,
    controllers: Optional[Sequence[str]] = None,
    seed: Optional[int] = None,
    threads: int = 1,
) -> RobustnessResult:
    """``ridelab.robustness`` over a Dask cluster, in chunks of ``chunk`` samples.

    ``samples`` is a number n (samples 0 … n−1), ``range(a, b)`` or None
    (``[uncertainty] samples``). Each chunk ``range(lo, hi)`` is one task: sample i's
    draws depend only on the seed and i (docs/model.md §11), so the gathered rows, joined
    in order with ``RobustnessResult.concat``, are the single-process result bit for bit
    (``samples``, ``samples_csv``, ``summary``). ``client`` is a
    ``dask.distributed.Client``, keyword-only as in ``evaluate``.
    """
    if client is None:
        raise ValueError("client: expected a dask.distributed.Client")
    if samples is None:
        samples = scenario.to_dict()["uncertainty"]["samples"]
    if isinstance(samples, range):
        if samples.step != 1:
            raise ValueError(f"samples: expected range(a, b) with step 1, found {samples}")
        a, b = samples.start, samples.stop
    else:
        a, b = 0, int(samples)
    controllers = None if controllers is None else list(controllers)
    futures = [
        client.submit(_robustness_chunk, scenario, range(a + lo, a + hi), controllers, seed, threads, pure=False)
        for lo, hi in _chunks(b - a, chunk)
    ]
    if not futures:
        # let the single-process function give its error for an empty range
        return _robustness(scenario, range(a, b), controllers=controllers, seed=seed, threads=threads)
    return RobustnessResult.concat(client.gather(futures))
