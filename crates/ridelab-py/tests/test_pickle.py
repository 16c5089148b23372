"""Every result type pickles and round-trips equal (issue 25 item 3), so that
``client.submit(ridelab.simulate, s)`` works on Dask; ``copy.deepcopy`` too."""

import copy
import pickle

import numpy as np
import pytest

import ridelab
from helpers import same

NAMES = ["controller.k1", "controller.k2"]


def fields(o, names):
    return {n: getattr(o, n) for n in names}


CASES = {
    "Run": (lambda s: ridelab.simulate(s), ["indicators", "trace"]),
    "TuneResult": (
        lambda s: ridelab.tune(s, "hosmc", pop=8, gen=2, seed=3),
        ["variables", "objectives", "pareto", "x", "f", "compromise", "history",
         "pareto_csv", "history_csv", "compromise_json"],
    ),
    "Evaluation": (
        lambda s: ridelab.Evaluator(s, NAMES).evaluate([[1.43, 9.69], [-1.0, 2.0]]),
        ["f", "g", "ok", "feasible", "reasons", "objective_names", "constraint_names"],
    ),
}


@pytest.mark.parametrize("name", sorted(CASES))
@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
def test_results_round_trip(name, how):
    make, names = CASES[name]
    o = make(ridelab.Scenario.paper())
    back = pickle.loads(pickle.dumps(o)) if how == "pickle" else copy.deepcopy(o)
    assert type(back) is type(o)
    assert same(fields(back, names), fields(o, names))


def test_an_evaluator_pickles_and_evaluates_the_same():
    s = ridelab.Scenario.paper()
    e = ridelab.Evaluator(s, NAMES, objectives="rci", constraints={"max_suspension_travel": 0.05})
    back = pickle.loads(pickle.dumps(e))
    xs = [[1.43, 9.69], [3.0, 1.0]]
    np.testing.assert_array_equal(back(xs), e(xs))
    np.testing.assert_array_equal(back.evaluate(xs).g, e.evaluate(xs).g)
    assert back.constraint_names == e.constraint_names
