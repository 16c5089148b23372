"""Arguments as a Python user passes them (issue 25 item 5): one candidate as a 1-D array,
one name as a str, and errors that name the Python argument, not a CLI flag."""

import numpy as np
import pytest

import ridelab
from helpers import same

NAMES = ["controller.k1", "controller.k2"]


def test_one_candidate_as_a_1d_array_is_one_row():
    s = ridelab.Scenario.paper()
    row = ridelab.evaluate(s, NAMES, [1.43, 9.69])
    assert row.shape == (1, 5)
    np.testing.assert_array_equal(row, ridelab.evaluate(s, NAMES, [[1.43, 9.69]]))
    e = ridelab.Evaluator(s, NAMES)
    np.testing.assert_array_equal(e(np.array([1.43, 9.69])), row)
    with pytest.raises(ridelab.ScenarioError, match=r"^values: expected an m × 2 array"):
        ridelab.evaluate(s, NAMES, "1.43, 9.69")
    with pytest.raises(ridelab.ScenarioError, match=r"^values: expected an m × 2 array"):
        ridelab.evaluate(s, NAMES, [1.43, 9.69, 3.0])


def test_one_name_as_a_str():
    s = ridelab.Scenario.paper()
    one = ridelab.evaluate(s, NAMES, [[1.43, 9.69]], objectives="rci")
    np.testing.assert_array_equal(one, ridelab.evaluate(s, NAMES, [[1.43, 9.69]], objectives=["rci"]))
    assert one.shape == (1, 1)
    with pytest.raises(ridelab.ScenarioError, match=r"^objectives: expected a list of names"):
        ridelab.evaluate(s, NAMES, [[1.43, 9.69]], objectives=3)
    one, listed = ridelab.frequency(s, controllers="passive"), ridelab.frequency(s, controllers=["passive"])
    assert same(one, listed)


def test_errors_name_the_python_argument():
    s = ridelab.Scenario.paper()
    with pytest.raises(ridelab.ScenarioError, match=r"^threads: expected a number of threads ≥ 1 .*found -1"):
        ridelab.evaluate(s, NAMES, [[1.43, 9.69]], threads=-1)
    with pytest.raises(ridelab.ScenarioError, match=r"^threads"):
        ridelab.robustness(s, 2, threads=0)
    with pytest.raises(ridelab.ScenarioError, match=r"^samples: expected range\(a, b\)"):
        ridelab.robustness(s, range(3, 3))


def test_an_evaluator_says_what_it_evaluates():
    s = ridelab.Scenario.paper()
    e = ridelab.Evaluator(s, NAMES, objectives=["rci", "rhi"], constraints={"max_suspension_travel": 0.03})
    r = repr(e)
    assert r.startswith("Evaluator(hosmc on <embedded paper scenario>: [") and "] -> [rci, rhi]" in r, r
    assert all(n in r for n in e.names) and all(c in r for c in e.constraint_names), r
    assert ", constraints [" in r and "default" not in r.lower(), r
    assert ", constraints" not in repr(ridelab.Evaluator(s, NAMES)), repr(ridelab.Evaluator(s, NAMES))
