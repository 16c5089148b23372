"""The calls agree with each other (issue 25 item 7): ``ridelab.evaluate`` takes the grid
of scenarios ``ridelab.dask.evaluate`` does, and ``Evaluator.scenario`` is a Scenario that
builds the same evaluator."""

import numpy as np
import pytest

import ridelab
from conftest import same_bits

NAMES = ["controller.k1", "controller.k2"]
GAINS = np.array([[1.43, 9.69], [3.0, 1.0], [0.0, 0.0]])


def test_evaluate_takes_a_sequence_of_scenarios():
    paper = ridelab.Scenario.paper().replace({"simulation.duration": 2.0})
    grid = [paper.replace({"vehicle.sprung_mass": m}) for m in (2.0, 2.45, 3.0)]
    F = ridelab.evaluate(grid, NAMES, GAINS, threads=1)
    assert F.shape == (3, len(GAINS), 5)
    for k, s in enumerate(grid):
        assert same_bits(F[k], ridelab.evaluate(s, NAMES, GAINS, threads=1))
    # a tuple too, and with reasons: one list per scenario
    F2, why = ridelab.evaluate(tuple(grid), NAMES, GAINS, threads=1, reasons=True)
    assert same_bits(F2, F) and len(why) == 3 and all(len(w) == len(GAINS) for w in why)
    with pytest.raises(TypeError, match=r"scenario\[1\]: expected a Scenario, found str"):
        ridelab.evaluate([paper, "paper.toml"], NAMES, GAINS)
    with pytest.raises(TypeError, match="scenario: expected a Scenario or a sequence of Scenarios, found str"):
        ridelab.evaluate("paper.toml", NAMES, GAINS)
    with pytest.raises(ValueError, match="at least one Scenario"):
        ridelab.evaluate([], NAMES, GAINS)


def test_the_evaluators_scenario_builds_the_same_evaluator():
    paper = ridelab.Scenario.paper().replace({"simulation.duration": 2.0})
    e = ridelab.Evaluator(
        paper, NAMES, objectives=["aw_rms", "rhi"],
        constraints={"max_suspension_travel": 0.05}, stability_constraint=True, threads=1,
    )
    s = e.scenario
    assert isinstance(s, ridelab.Scenario)
    again = ridelab.Evaluator(s, NAMES, threads=1)
    assert again.objective_names == e.objective_names == ["aw_rms", "rhi"]
    assert again.constraint_names == e.constraint_names
    assert e.constraint_names[-1] == "max_suspension_travel" and len(e.constraint_names) > 1
    a, b = e.evaluate(GAINS), again.evaluate(GAINS)
    assert same_bits(a.f, b.f) and same_bits(a.g, b.g)
    assert s.to_dict()["tuning"]["stability_constraint"] is True


def test_a_dict_scenarios_csv_road_is_the_file_of_its_working_directory(tmp_path, monkeypatch):
    import pickle
    import shutil

    from conftest import SCENARIOS

    here, elsewhere = tmp_path / "here", tmp_path / "elsewhere"
    here.mkdir()
    elsewhere.mkdir()
    shutil.copy(SCENARIOS / "road-ramp.csv", here / "road.csv")
    monkeypatch.chdir(here)
    s = ridelab.Scenario.from_dict(
        {"road": {"kind": "csv", "path": "road.csv"}, "simulation": {"duration": 1.0}}
    )
    before = ridelab.simulate(s).indicators["rci"]
    # a different road.csv in the new working directory does not change it
    (elsewhere / "road.csv").write_text("time_s,height_m\n0.0,0.0\n2.0,0.0\n")
    monkeypatch.chdir(elsewhere)
    assert ridelab.simulate(s).indicators["rci"] == before
    assert ridelab.simulate(s.replace({"controller.k1": 1.43})).indicators["rci"] == before
    assert ridelab.simulate(pickle.loads(pickle.dumps(s))).indicators["rci"] == before
    # while a new dict scenario reads the new directory's (a flat road)
    flat = ridelab.Scenario.from_dict(
        {"road": {"kind": "csv", "path": "road.csv"}, "simulation": {"duration": 1.0}}
    )
    assert ridelab.simulate(flat).indicators["rci"] != before
