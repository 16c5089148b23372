"""Bad input raises ridelab.ScenarioError (a ValueError) with the CLI's message; a failed
run raises SimulationError; rows that cannot be simulated are NaN with a reason."""

import numpy as np
import pytest

import ridelab
from conftest import SCENARIOS


def cli_message(cli, *args):
    p = cli(*args, check=False)
    assert p.returncode in (1, 2), p
    assert p.stderr.startswith("error: ")
    return p.returncode, p.stderr[len("error: "):].rstrip("\n")


def test_scenario_error_is_a_value_error():
    assert issubclass(ridelab.ScenarioError, ValueError)
    assert issubclass(ridelab.SimulationError, RuntimeError)


def test_bad_file_has_the_cli_message(cli, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[vehicle]\nsprung_mass = -2.0\n")
    code, msg = cli_message(cli, "check", bad)
    assert code == 2
    with pytest.raises(ridelab.ScenarioError) as e:
        ridelab.Scenario.from_toml(bad)
    assert str(e.value) == msg

    missing = tmp_path / "missing.toml"
    _, msg = cli_message(cli, "check", missing)
    with pytest.raises(ridelab.ScenarioError) as e:
        ridelab.Scenario.from_toml(missing)
    assert str(e.value) == msg


@pytest.mark.parametrize(
    "changes, sets",
    [
        ({"controller.k": 0.8}, ["controller.k=0.8"]),
        ({"controller.kind": "smc", "controller.k": -1}, ["controller.kind=smc", "controller.k=-1"]),
        ({"simulation.sample_time": 0.003}, ["simulation.sample_time=0.003"]),
        ({"road.kind": "cobblestones"}, ["road.kind=cobblestones"]),
        ({"vehicle": 3}, ["vehicle=3"]),
    ],
)
def test_replace_has_the_cli_set_message_in_pythons_words(cli, tmp_path, changes, sets):
    path = SCENARIOS / "paper.toml"
    args = ["check", path] + [a for s in sets for a in ("--set", s)]
    code, msg = cli_message(cli, *args)
    assert code == 2
    with pytest.raises(ridelab.ScenarioError) as e:
        ridelab.Scenario.from_toml(path).replace(changes)
    # the CLI's message, naming replace where the CLI names --set (issue 25 item 5)
    python = msg.replace(" (with --set)", " (with replace)").replace(
        "expected TABLE.KEY=VALUE, e.g. controller.k=0.8",
        'expected a key "TABLE.KEY" (e.g. {"controller.k": 0.8}) or a table\'s dict '
        '(e.g. {"controller": {"k": 0.8}})',
    )
    if python.startswith("--set "):
        python = "replace: " + python[len("--set "):]
    assert str(e.value) == python and "--set" not in str(e.value)


def test_replace_takes_a_tables_dict():
    paper = ridelab.Scenario.paper()
    nested = paper.replace({"controller": {"kind": "smc", "k": 0.8}, "vehicle": {"sprung_mass": 3.0}})
    flat = paper.replace({"controller.kind": "smc", "controller.k": 0.8, "vehicle.sprung_mass": 3.0})
    assert nested == flat and nested.overrides == flat.overrides
    deep = paper.replace({"controller": {"kind": "lqr", "nominal": {"sprung_mass": 2.0}}})
    assert deep.overrides == ["controller.kind=\"lqr\"", "controller.nominal.sprung_mass=2.0"]
    with pytest.raises(ridelab.ScenarioError, match=r"^<embedded paper scenario> \(with replace\): \[vehicle\] sprung_mass"):
        paper.replace({"vehicle": {"sprung_mass": -1.0}})


def test_tunes_arguments_are_named_as_python_names_them():
    s = ridelab.Scenario.paper().replace({"simulation.duration": 0.5})
    for kwargs, message in [
        ({"pop": 0}, "pop: expected a population of at least 2, found 0"),
        ({"pop": -1}, "pop: expected a population of at least 2, found -1"),
        ({"gen": 0}, "gen: expected at least 1 generation, found 0"),
        ({"gen": -5}, "gen: expected at least 1 generation, found -5"),
        ({"algorithm": "nsga9"}, "algorithm: expected nsga2 | nsga3 | gamultiobj, found nsga9"),
        ({"seed": -1}, "seed: expected an integer from 0 to 18446744073709551615, found -1"),
        ({"seed": 2**64}, "seed: expected an integer from 0 to 18446744073709551615, found 18446744073709551616"),
    ]:
        with pytest.raises(ridelab.ScenarioError) as e:
            ridelab.tune(s, "hosmc", **kwargs)
        assert str(e.value) == message, kwargs
    with pytest.raises(ridelab.ScenarioError, match="^seed: expected an integer from 0"):
        ridelab.robustness(s, 2, seed=-3)


def test_from_dict_names_the_dict():
    with pytest.raises(ridelab.ScenarioError, match=r"^<dict>: \[vehicle\]: unknown key `mass`"):
        ridelab.Scenario.from_dict({"vehicle": {"mass": 3.0}})
    with pytest.raises(ridelab.ScenarioError, match="no TOML form"):
        ridelab.Scenario.from_dict({"vehicle": {"sprung_mass": None}})
    s = ridelab.Scenario.from_dict({"controller": {"kind": "smc", "k": 0.8}, "simulation": {"duration": 2}})
    assert s.controller == "smc" and s.gains["k"] == 0.8 and s.duration == 2.0
    assert s == ridelab.Scenario.paper().replace({"controller.kind": "smc", "controller.k": 0.8,
                                                   "simulation.duration": 2.0})


def test_diverged_run_raises_with_the_cli_message(cli, tmp_path):
    sets = ["controller.kind=skyhook", "controller.c_sky=100000"]
    code, msg = cli_message(cli, "simulate", *[a for s in sets for a in ("--set", s)], "--out", tmp_path)
    assert code == 1
    s = ridelab.Scenario.paper().replace({"controller.kind": "skyhook", "controller.c_sky": 100000})
    with pytest.raises(ridelab.SimulationError) as e:
        ridelab.simulate(s)
    assert str(e.value) == msg
    assert "diverged" in msg

    F, reasons = ridelab.evaluate(s, ["c_sky", "c_ground"], [[60.0, 0.0], [1e5, 0.0], [-5.0, 0.0]], reasons=True)
    assert np.isfinite(F[0]).all() and np.isnan(F[1:]).all()
    assert reasons[0] is None
    assert reasons[1] == msg
    assert "c_sky" in reasons[2]


def test_evaluator_errors_and_constraints():
    s = ridelab.Scenario.paper()
    with pytest.raises(ridelab.ScenarioError, match="not a decision variable"):
        ridelab.evaluate(s, ["controller.k"], [[1.0]])
    with pytest.raises(ridelab.ScenarioError, match="given twice"):
        ridelab.evaluate(s, ["k1", "controller.k1"], [[1.0, 1.0]])
    with pytest.raises(ridelab.ScenarioError, match=r"m × 2"):
        ridelab.evaluate(s, ["k1", "k2"], [[1.0, 2.0, 3.0]])
    with pytest.raises(ridelab.ScenarioError, match="not an indicator|expected"):
        ridelab.evaluate(s, ["k1", "k2"], [[1.0, 2.0]], ["comfort"])
    with pytest.raises(ridelab.ScenarioError, match="no parameters"):
        ridelab.evaluate(ridelab.Scenario.paper().replace({"controller.kind": "passive"}), [], np.zeros((1, 0)))

    e = ridelab.Evaluator(s, ["k1", "k2", "alpha"], ["rci", "psi3"],
                          constraints={"max_suspension_travel": 0.01}, stability_constraint=True)
    assert e.constraint_names == ["stability_g1", "stability_g2", "max_suspension_travel"]
    assert e.variables == ["k1", "k2", "alpha"]
    r = e.evaluate([[1.43, 9.69, 10.0], [0.1, 0.1, 10.0], [1.43, 9.69, -1.0]])
    assert r.ok.tolist() == [True, True, False] and r.reasons[2] is not None and "alpha" in r.reasons[2]
    assert r.g.shape == (3, 3) and r.g[1, 0] > 0  # k1 = 0.1 < 2Δ
    assert r.feasible.tolist() == [bool((r.g[0] <= 0).all()), False, False]
    # alpha as a variable gives the bits of the scenario's own alpha
    assert np.array_equal(r.f[0], ridelab.evaluate(s, ["k1", "k2"], [[1.43, 9.69]], ["rci", "psi3"])[0])


def test_tune_errors_have_the_cli_messages_naming_the_arguments(cli, tmp_path):
    code, msg = cli_message(cli, "tune", "--controller", "hosmc", "--pop", 100001, "--out", tmp_path)
    with pytest.raises(ridelab.ScenarioError) as e:
        ridelab.tune(ridelab.Scenario.paper(), "hosmc", pop=100001)
    assert "(--pop or [tuning] population)" in msg
    assert str(e.value) == msg.replace("--pop", "pop") and "--" not in str(e.value)
    with pytest.raises(ridelab.ScenarioError, match='controller: kind "passive" has no gains to tune; expected smc, hosmc, skyhook or lqr'):
        ridelab.tune(ridelab.Scenario.paper(), "passive")
    with pytest.raises(ridelab.ScenarioError, match="expected smc, hosmc"):
        ridelab.tune(ridelab.Scenario.paper(), "pid")


def test_robustness_errors(cli, tmp_path):
    code, msg = cli_message(cli, "robustness", "--controllers", "hosmc,pid", "--out", tmp_path)
    with pytest.raises(ridelab.ScenarioError) as e:
        ridelab.robustness(ridelab.Scenario.paper(), 3, controllers=["hosmc", "pid"])
    # the same message, naming the Python argument instead of the flag
    assert str(e.value) == msg.replace("--controllers", "controllers")
    with pytest.raises(ridelab.ScenarioError, match="step 1"):
        ridelab.robustness(ridelab.Scenario.paper(), range(0, 10, 2))
    a = ridelab.robustness(ridelab.Scenario.paper(), range(0, 2))
    b = ridelab.robustness(ridelab.Scenario.paper(), range(3, 4))
    with pytest.raises(ridelab.ScenarioError, match="starting at sample 2"):
        ridelab.RobustnessResult.concat([a, b])


def test_pickle_keeps_source_and_overrides():
    import pickle

    s = ridelab.Scenario.from_toml(SCENARIOS / "csv-road.toml").replace({"controller.k1": 2.0})
    t = pickle.loads(pickle.dumps(s))
    assert t == s and t.overrides == s.overrides and t.source == s.source
    # replace after unpickling is still --set on the original file
    assert t.replace({"controller.k2": 5.0}) == s.replace({"controller.k2": 5.0})
    assert t.replace({"controller.k2": 5.0}).overrides == ["controller.k1=2.0", "controller.k2=5.0"]


def test_robustness_of_the_half_car_pickles_and_has_its_indicators():
    s = ridelab.Scenario.from_toml(SCENARIOS / "half-car.toml").replace({"simulation.duration": 1.0})
    r = ridelab.robustness(s, 2, controllers=["passive", "skyhook"])
    assert "pitch_rci" in r.samples and "rms_suspension_travel" not in r.samples
    restore, args = r.__reduce__()
    assert restore(*args).samples_csv == r.samples_csv


def test_half_car_objectives_are_its_own_indicators():
    s = ridelab.Scenario.from_toml(SCENARIOS / "half-car.toml")
    with pytest.raises(ridelab.ScenarioError, match="rms_suspension_travel"):
        ridelab.tune(s.replace({"tuning.objectives": ["rms_suspension_travel"]}), "skyhook", pop=8, gen=2)


def test_threads_are_capped_at_the_cores_and_zero_is_an_error(cli, tmp_path):
    s = ridelab.Scenario.paper().replace({"simulation.duration": 0.5})
    code, msg = cli_message(cli, "robustness", "--threads", 0, "--out", tmp_path)
    assert code == 2
    with pytest.raises(ridelab.ScenarioError) as e:
        ridelab.robustness(s, 2, threads=0)
    assert str(e.value) == msg.replace("--threads", "threads")
    for call in (
        lambda: ridelab.evaluate(s, ["k1", "k2"], [[1.43, 9.69]], threads=0),
        lambda: ridelab.tune(s, "smc", pop=8, gen=2, threads=0),
        lambda: ridelab.frequency(s, threads=0),
    ):
        with pytest.raises(ridelab.ScenarioError, match="threads: expected at least 1 thread, found 0"):
            call()
    # far more than the cores: capped (it once grew until the OOM killer ended it), and
    # the same bits as one thread
    values = np.column_stack([np.linspace(0.5, 9.0, 40), np.linspace(1.0, 40.0, 40)])
    one = ridelab.evaluate(s, ["k1", "k2"], values, threads=1)
    assert np.array_equal(ridelab.evaluate(s, ["k1", "k2"], values, threads=100000), one, equal_nan=True)
    a = ridelab.robustness(s, 3, threads=1)
    assert ridelab.robustness(s, 3, threads=100000).samples_csv == a.samples_csv


def test_a_bad_pickled_robustness_result_is_an_error_not_a_panic():
    s = ridelab.Scenario.from_toml(SCENARIOS / "quanser-rig-uncertain.toml").replace({"simulation.duration": 0.5})
    r = ridelab.robustness(s, 2, controllers=["passive", "hosmc"])
    restore, args = r.__reduce__()
    assert restore(*args).samples_csv == r.samples_csv
    scenario, controllers, seed, start, stop, rows = args
    index, values, runs = rows[0]
    bad_rows = [
        ([(index, values, [runs[0][:3], runs[1]])] + rows[1:], "indicator values per run"),
        ([(index, values, runs[:1])] + rows[1:], "a run per controller"),
        ([(index, values[:1], runs)] + rows[1:], "drawn values"),
        ([(index + 1, values, runs)] + rows[1:], "expected sample 0"),
        (rows[:1], "expected 2 rows"),
    ]
    for bad, needle in bad_rows:
        with pytest.raises(ridelab.ScenarioError, match=needle):
            restore(scenario, controllers, seed, start, stop, bad)
