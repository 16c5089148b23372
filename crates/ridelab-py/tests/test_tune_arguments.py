"""``ridelab.tune`` takes what ``ridelab tune`` does (issue 25 item 7): objectives (the
presets too), constraints, bounds and the stopping rules, each the same bits as the CLI
with the same keys; a progress callable per generation; Ctrl-C within a generation."""

import _thread
import threading
import time

import pytest

import ridelab
from conftest import SCENARIOS


def test_tune_arguments_are_the_scenarios_tuning_keys(cli, tmp_path):
    path = SCENARIOS / "paper.toml"
    s = ridelab.Scenario.from_toml(path).replace({"simulation.duration": 2.0})
    seen = []
    r = ridelab.tune(
        s, "hosmc", pop=8, gen=3, seed=2, threads=1,
        objectives="comfort",
        constraints={"max_suspension_travel": 0.05},
        bounds={"k1": (0.5, 5.0)},
        max_evals=16,
        progress=lambda g, n: seen.append((g, n)),
    )
    cli("tune", path, "--controller", "hosmc", "--pop", 8, "--gen", 3, "--seed", 2,
        "--max-evals", 16, "--set", "simulation.duration=2.0",
        "--set", 'tuning.objectives="comfort"',
        "--set", "tuning.constraints.max_suspension_travel=0.05",
        "--set", "tuning.bounds.hosmc.k1=[0.5, 5.0]",
        "--threads", 2, "--quiet", "--out", tmp_path)
    assert r.pareto_csv == (tmp_path / "pareto.csv").read_text()
    assert r.compromise_json == (tmp_path / "compromise.json").read_text()
    assert r.history_csv.splitlines()[0] == (tmp_path / "history.csv").read_text().splitlines()[0]
    assert r.objectives == ["aw_rms", "rhi", "max_suspension_travel"]
    # 16 evaluations: the initial population and one generation
    assert seen == [(1, 3), (2, 3)]
    assert list(r.history["generation"]) == [1, 2]
    assert all(0.5 <= k <= 5.0 for k in r.pareto["k1"])
    assert all(t <= 0.05 for t in r.pareto["max_suspension_travel"])


def test_tune_argument_errors_name_the_argument():
    s = ridelab.Scenario.paper().replace({"simulation.duration": 2.0})
    with pytest.raises(TypeError, match="objectives"):
        ridelab.tune(s, objectives=3)
    with pytest.raises(ridelab.ScenarioError, match='unknown preset "comfy"'):
        ridelab.tune(s, objectives="comfy")
    with pytest.raises(ridelab.ScenarioError, match='unknown indicator "bogus"'):
        ridelab.tune(s, objectives=["aw_rms", "bogus"])
    with pytest.raises(TypeError, match=r'bounds\["k1"\]: expected \(lower, upper\)'):
        ridelab.tune(s, bounds={"k1": 3})
    with pytest.raises(ridelab.ScenarioError, match="max_time"):
        ridelab.tune(s, max_time=-1.0)
    with pytest.raises(ridelab.ScenarioError, match="max_evals"):
        ridelab.tune(s, max_evals=0)
    with pytest.raises(TypeError, match="progress"):
        ridelab.tune(s, progress=3)


def test_an_error_in_progress_stops_the_run_and_is_raised():
    s = ridelab.Scenario.paper().replace({"simulation.duration": 2.0})
    calls = []

    def progress(g, n):
        calls.append(g)
        if g == 2:
            raise ValueError("enough")

    with pytest.raises(ValueError, match="enough"):
        ridelab.tune(s, "smc", pop=8, gen=50, threads=1, progress=progress)
    assert calls == [1, 2]


def test_tune_stops_on_ctrl_c():
    # 10⁴ generations of 100: many minutes uninterrupted
    s = ridelab.Scenario.paper()
    timer = threading.Timer(0.5, _thread.interrupt_main)
    t0 = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            ridelab.tune(s, "hosmc", pop=100, gen=10_000, threads=1)
    finally:
        timer.cancel()
    assert time.perf_counter() - t0 < 5.0


def test_robustness_reports_progress_in_stretches():
    s = ridelab.Scenario.from_toml(SCENARIOS / "quanser-rig-uncertain.toml").replace(
        {"simulation.duration": 0.5, "road.start": 0.1}
    )
    seen = []
    r = ridelab.robustness(s, range(3, 9), threads=1, progress=lambda done, n: seen.append((done, n)))
    assert seen and seen[-1] == (6, 6)
    assert [d for d, _ in seen] == sorted(d for d, _ in seen) and all(n == 6 for _, n in seen)
    # the rows do not depend on it
    assert r.samples_csv == ridelab.robustness(s, range(3, 9), threads=1).samples_csv
    with pytest.raises(TypeError, match="progress"):
        ridelab.robustness(s, 2, progress="yes")
