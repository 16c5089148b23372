"""ridelab.pymoo.TuningProblem: a pymoo Problem whose front equals a direct evaluate."""

import numpy as np
import pytest

pytest.importorskip("pymoo")

from pymoo.algorithms.moo.nsga2 import NSGA2  # noqa: E402
from pymoo.optimize import minimize  # noqa: E402

import ridelab  # noqa: E402
import ridelab.pymoo  # noqa: E402
from conftest import same_bits  # noqa: E402

NAMES = ["controller.k1", "controller.k2"]


def test_front_equals_direct_evaluate():
    s = ridelab.Scenario.paper()
    problem = ridelab.pymoo.TuningProblem(s, NAMES, bounds=[(0.0, 10.0), (0.0, 50.0)])
    assert (problem.n_var, problem.n_obj, problem.n_ieq_constr) == (2, 5, 1)
    assert problem.objective_names == ["psi1", "psi2", "psi3", "psi4", "psi5"]
    res = minimize(problem, NSGA2(pop_size=20), ("n_gen", 5), seed=1)
    assert len(res.X) >= 1
    assert same_bits(ridelab.evaluate(s, NAMES, res.X), res.F)
    assert (res.G <= 0).all()


def test_default_bounds_constraints_and_failed_rows():
    s = ridelab.Scenario.paper()
    problem = ridelab.pymoo.TuningProblem(
        s, NAMES, objectives=["rci", "rhi"], constraints={"max_suspension_travel": 0.02},
        stability_constraint=True,
    )
    assert problem.xl.tolist() == [0.0, 0.0] and problem.xu.tolist() == [10.0, 50.0]
    assert problem.constraint_names == ["stability_g1", "stability_g2", "max_suspension_travel", "simulated"]
    out = problem.evaluate(np.array([[1.43, 9.69], [-1.0, 1.0]]), return_as_dictionary=True)
    F, G = out["F"], out["G"]
    assert same_bits(F[0], ridelab.evaluate(s, NAMES, [[1.43, 9.69]], ["rci", "rhi"])[0])
    assert np.isinf(F[1]).all() and G[1, -1] == np.inf and G[0, -1] == 0.0
