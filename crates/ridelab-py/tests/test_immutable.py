"""Results are immutable (issue 25 item 6): what a getter returns can be changed by the
caller without changing the result, and arrays handed out are read-only."""

import numpy as np
import pytest

import ridelab

S = ridelab.Scenario.paper().replace({"simulation.duration": 2.0})


def test_a_runs_indicators_and_trace_cannot_be_changed():
    run = ridelab.simulate(S)
    rci = run.indicators["rci"]
    run.indicators["rci"] = -1.0
    run.indicators["gains"]["k1"] = -1.0
    assert run.indicators["rci"] == rci and run.indicators["gains"]["k1"] == 1.43
    t = run.trace["ys"]
    with pytest.raises(ValueError, match="read-only"):
        t[0] = 1.0
    run.trace["ys"] = np.zeros(3)
    assert len(run.trace["ys"]) == len(t)
    # a copy is the caller's own
    mine = run.trace["ys"].copy()
    mine[0] = 1.0
    assert run.trace["ys"][0] == t[0] != 1.0
    assert run.to_pandas()["ys"].iloc[-1] == t[-1]


def test_a_tune_result_and_an_evaluation_cannot_be_changed():
    r = ridelab.tune(S, "hosmc", pop=8, gen=2, threads=1)
    for a in (r.x, r.f, r.pareto["k1"], r.history["generation"]):
        with pytest.raises(ValueError, match="read-only"):
            a[0] = 0
    r.compromise["index"] = -1
    assert r.compromise["index"] != -1
    with pytest.raises(AttributeError):
        r.x = np.zeros((1, 2))
    e = ridelab.Evaluator(S, ["k1", "k2"], threads=1).evaluate([[1.43, 9.69], [-1.0, 1.0]])
    for a in (e.f, e.g, e.ok, e.feasible):
        with pytest.raises(ValueError, match="read-only"):
            a[0] = 0
    e.reasons[1] = "changed"
    assert e.reasons[1] != "changed" and e.reasons[0] is None


def test_frozen_results_pickle_frozen():
    import pickle

    run = pickle.loads(pickle.dumps(ridelab.simulate(S)))
    with pytest.raises(ValueError, match="read-only"):
        run.trace["ys"][0] = 1.0
    r = pickle.loads(pickle.dumps(ridelab.tune(S, "hosmc", pop=8, gen=2, threads=1)))
    with pytest.raises(ValueError, match="read-only"):
        r.x[0, 0] = 0
