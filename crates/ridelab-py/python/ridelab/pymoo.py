"""ridelab's tuning problem as a pymoo ``Problem``.

    from pymoo.algorithms.moo.sms import SMSEMOA
    from pymoo.optimize import minimize
    import ridelab, ridelab.pymoo

    problem = ridelab.pymoo.TuningProblem(
        ridelab.Scenario.paper(), ["controller.k1", "controller.k2"],
        bounds=[(0, 10), (0, 50)])
    res = minimize(problem, SMSEMOA(pop_size=100), ("n_gen", 100), seed=1)

``_evaluate`` is vectorised: pymoo hands it the whole population and one
``ridelab.Evaluator`` call simulates it in lanes on all threads (the GIL released), so
pymoo's algorithms (NSGA-II, NSGA-III, SMS-EMOA, MOEA/D, …) run on ridelab's simulator.
Needs pymoo >= 0.6.1.
"""

from __future__ import annotations

from typing import Mapping, Optional, Sequence, Tuple

import numpy as np
from pymoo.core.problem import Problem

from ._ridelab import Evaluator, Scenario

__all__ = ["TuningProblem"]


class TuningProblem(Problem):
    """Minimise indicators of one simulation over a controller's parameters.

    Parameters
    ----------
    scenario : ridelab.Scenario
        The scenario; its controller kind decides which ``names`` exist.
    names : sequence of str
        Decision variables (see ``ridelab.Evaluator``), e.g.
        ``["controller.k1", "controller.k2"]`` for hosmc.
    bounds : sequence of (lower, upper), optional
        The box of each name, in the parameters' units (log10 for lqr weights); default
        the scenario's ``[tuning.bounds]``, as ``ridelab tune`` searches
        (docs/model.md §6: k1 in [0, 10], k2 in [0, 50]).
    objectives : sequence of str, optional
        Indicators to minimise (``ridelab.INDICATOR_NAMES``); default the scenario's
        ``[tuning] objectives``, psi1..psi5 (docs/model.md §5).
    constraints : mapping of str to float, optional
        Upper bounds on indicators, ``g = value - bound <= 0`` (docs/model.md §12).
    stability_constraint : bool, optional
        The stability conditions of docs/model.md §4 as constraints.
    threads : int, optional
        Simulation threads (default all cores); the results do not depend on it.

    ``G`` has the columns ``evaluator.constraint_names`` and then ``simulated``: 0 for a
    candidate that was simulated, +inf for one that could not be (invalid gains, a
    diverged loop: its objectives are NaN, and ridelab's own engine counts it as
    infeasible with violation +inf likewise); such a row's ``F`` is +inf.
    """

    def __init__(
        self,
        scenario: Scenario,
        names: Sequence[str],
        bounds: Optional[Sequence[Tuple[float, float]]] = None,
        objectives: Optional[Sequence[str]] = None,
        constraints: Optional[Mapping[str, float]] = None,
        *,
        stability_constraint: Optional[bool] = None,
        threads: Optional[int] = None,
        **kwargs,
    ) -> None:
        self.evaluator = Evaluator(
            scenario,
            list(names),
            None if objectives is None else list(objectives),
            None if constraints is None else dict(constraints),
            stability_constraint,
            threads,
        )
        box = np.asarray(self.evaluator.bounds if bounds is None else bounds, dtype=float)
        if box.shape != (len(names), 2):
            raise ValueError(f"bounds: expected {len(names)} pairs (lower, upper), found {box.tolist()}")
        super().__init__(
            n_var=len(names),
            n_obj=len(self.evaluator.objective_names),
            n_ieq_constr=len(self.evaluator.constraint_names) + 1,
            xl=box[:, 0],
            xu=box[:, 1],
            vtype=float,
            **kwargs,
        )

    @property
    def objective_names(self) -> list:
        """The objectives, the columns of ``F``."""
        return self.evaluator.objective_names

    @property
    def constraint_names(self) -> list:
        """The columns of ``G``."""
        return self.evaluator.constraint_names + ["simulated"]

    def _evaluate(self, x, out, *args, **kwargs):
        e = self.evaluator.evaluate(np.asarray(x, dtype=float))
        failed = ~e.ok
        f = np.where(failed[:, None], np.inf, e.f)  # a new array: e.f is read-only
        simulated = np.where(failed, np.inf, 0.0)[:, None]
        out["F"] = f
        out["G"] = np.hstack([e.g, simulated])
