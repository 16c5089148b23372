"""The Python results equal the CLI's files: same scenario, same bits."""

import numpy as np
import pytest

import ridelab
from conftest import SCENARIOS, floats, read_csv, read_json, same_bits


def assert_trace_equal(trace, path):
    file = read_csv(path)
    assert list(trace) == list(file), "the trace has the columns of trace.csv, in order"
    assert [c for c, _ in ridelab.TRACE_COLUMNS] == list(file)
    for name, cells in file.items():
        assert same_bits(trace[name], floats(cells)), name


@pytest.mark.parametrize(
    "source, changes, set_args",
    [
        (None, {}, []),
        ("smc.toml", {"controller.k": 0.8}, ["--set", "controller.k=0.8"]),
        ("quanser-rig.toml", {}, []),
        ("csv-road.toml", {"simulation.duration": 3.0}, ["--set", "simulation.duration=3.0"]),
        ("lqr.toml", {}, []),
    ],
)
def test_simulate_equals_cli_files(cli, tmp_path, source, changes, set_args):
    s = ridelab.Scenario.paper() if source is None else ridelab.Scenario.from_toml(SCENARIOS / source)
    s = s.replace(changes) if changes else s
    run = ridelab.simulate(s)
    args = ([] if source is None else [SCENARIOS / source]) + set_args
    cli("simulate", *args, "--out", tmp_path)
    assert run.indicators == read_json(tmp_path / "indicators.json")
    assert_trace_equal(run.trace, tmp_path / "trace.csv")
    df = run.to_pandas()
    assert list(df.columns) == list(run.trace) and len(df) == run.indicators["samples"]


def simulate_both(cli, tmp_path, path):
    """``ridelab.simulate`` and ``ridelab simulate`` of the file ``path``: the run, after
    checking that it equals the CLI's files bit for bit; and the CLI's trace columns."""
    run = ridelab.simulate(ridelab.Scenario.from_toml(path))
    cli("simulate", path, "--out", tmp_path)
    assert run.indicators == read_json(tmp_path / "indicators.json")
    file = read_csv(tmp_path / "trace.csv")
    assert list(run.trace) == list(file)
    for name, cells in file.items():
        assert same_bits(run.trace[name], floats(cells)), name
    return run, list(file)


@pytest.mark.parametrize("source", ["car.toml", "car-semi-active.toml"])
def test_a_car_on_its_sensors_equals_cli_files(cli, tmp_path, source):
    # a car's sensors and the Kalman filter (docs/model.md §16): the trace names the law's
    # inputs *_hat and adds the measured signals, as trace.csv does
    _, columns = simulate_both(cli, tmp_path, SCENARIOS / source)
    assert "ys_hat" in columns and "ys_meas" not in columns
    assert columns[-2:] == ["ys_ddot_meas", "suspension_travel_meas"]


def test_simulate_the_half_car_equals_cli_files(cli, tmp_path):
    run, _ = simulate_both(cli, tmp_path, SCENARIOS / "half-car.toml")
    assert run.indicators["model"] == "half_car" and isinstance(run.indicators["psi3"], int)


def test_to_toml_is_what_check_prints(cli):
    path = SCENARIOS / "smc-boundary-layer.toml"
    out = cli("check", path, "--set", "controller.k=0.7").stdout
    s = ridelab.Scenario.from_toml(path).replace({"controller.k": 0.7})
    assert out.split("\n", 1)[1] == s.to_toml()
    assert ridelab.Scenario.from_dict(s.to_dict()) == s


def test_evaluate_equals_simulate_with_set(cli, tmp_path):
    s = ridelab.Scenario.paper()
    gains = np.array([[1.43, 9.69], [3.047, 1.251], [0.0, 0.0], [7.5, 42.0]])
    objectives = ["psi1", "psi2", "psi3", "psi4", "psi5", "rci", "aw_rms", "max_suspension_travel"]
    F = ridelab.evaluate(s, ["controller.k1", "controller.k2"], gains, objectives, threads=2)
    assert F.shape == (4, len(objectives))
    for i, (k1, k2) in enumerate(gains):
        out = tmp_path / str(i)
        cli("simulate", "--set", f"controller.k1={float(k1)!r}", "--set", f"controller.k2={float(k2)!r}", "--out", out)
        doc = read_json(out / "indicators.json")
        assert same_bits(F[i], [doc[o] for o in objectives]), (k1, k2)
    # any number of threads, any batch: the same bits
    assert same_bits(ridelab.evaluate(s, ["k2", "k1"], gains[:, ::-1], objectives, threads=1), F)
    assert same_bits(ridelab.evaluate(s, ["k1", "k2"], gains[2:3], objectives), F[2:3])


def test_tune_equals_cli_files(cli, tmp_path):
    s = ridelab.Scenario.from_toml(SCENARIOS / "paper.toml")
    r = ridelab.tune(s, "hosmc", pop=16, gen=6, seed=3, threads=1)
    cli("tune", SCENARIOS / "paper.toml", "--controller", "hosmc", "--pop", 16, "--gen", 6,
        "--seed", 3, "--threads", 2, "--quiet", "--out", tmp_path)
    assert r.pareto_csv == (tmp_path / "pareto.csv").read_text()
    assert r.compromise_json == (tmp_path / "compromise.json").read_text()
    assert r.compromise == read_json(tmp_path / "compromise.json")
    history = read_csv(tmp_path / "history.csv")
    for c in ("generation", "evaluations", "front_size", "n_feasible", "hypervolume"):
        assert same_bits(r.history[c], floats(history[c])), c
    pareto = read_csv(tmp_path / "pareto.csv")
    assert list(r.pareto) == list(pareto)
    assert r.variables == ["k1", "k2"] and r.objectives == ["psi1", "psi2", "psi3", "psi4", "psi5"]
    assert same_bits(r.x, np.column_stack([floats(pareto[c]) for c in r.variables]))
    assert same_bits(r.f, np.column_stack([floats(pareto[c]) for c in r.objectives]))
    assert list(r.pareto["stable"]) == [v == "true" for v in pareto["stable"]]
    # the front's objectives are those evaluate gives for its members
    assert same_bits(ridelab.evaluate(s, r.variables, r.x), r.f)
    assert len(r.to_pandas()) == len(r.x)


def test_tune_the_half_car_equals_cli_files(cli, tmp_path):
    path = SCENARIOS / "half-car.toml"
    objectives = ["aw_rms", "pitch_rci", "max_suspension_travel"]
    s = ridelab.Scenario.from_toml(path).replace(
        {"tuning.objectives": objectives, "simulation.duration": 2.0}
    )
    r = ridelab.tune(s, "skyhook", pop=8, gen=3, seed=2, threads=1)
    cli("tune", path, "--controller", "skyhook", "--pop", 8, "--gen", 3, "--seed", 2,
        "--set", 'tuning.objectives=["aw_rms", "pitch_rci", "max_suspension_travel"]',
        "--set", "simulation.duration=2.0", "--threads", 2, "--quiet", "--out", tmp_path)
    assert r.pareto_csv == (tmp_path / "pareto.csv").read_text()
    assert r.compromise_json == (tmp_path / "compromise.json").read_text()
    assert r.objectives == objectives and r.variables == ["c_sky", "c_ground"]
    assert r.f.shape == (len(r.x), 3) and r.f.dtype == np.float64
    # the front's objectives are those evaluate gives for its members
    assert same_bits(ridelab.evaluate(s, r.variables, r.x, objectives), r.f)


def test_frequency_of_the_half_car_equals_cli_files(cli, tmp_path):
    path = SCENARIOS / "half-car.toml"
    s = ridelab.Scenario.from_toml(path).replace({"frequency.points": 3})
    got = ridelab.frequency(s, controllers=["passive", "skyhook"])
    cli("frequency", path, "--set", "frequency.points=3", "--controllers", "passive,skyhook",
        "--quiet", "--out", tmp_path)
    for kind, columns in got.items():
        file = read_csv(tmp_path / f"frequency-{kind}.csv")
        assert list(columns) == list(file)
        for c, cells in file.items():
            assert same_bits(columns[c], floats(cells)), (kind, c)
    assert "theta_ddot_exact" in got["passive"] and "theta_ddot_exact" not in got["skyhook"]


def test_robustness_equals_cli_files_and_ranges_compose(cli, tmp_path):
    path = SCENARIOS / "quanser-rig-uncertain.toml"
    s = ridelab.Scenario.from_toml(path)
    full = ridelab.robustness(s, 40, controllers=["passive", "hosmc"], threads=2)
    cli("robustness", path, "--samples", 40, "--controllers", "passive,hosmc", "--quiet", "--out", tmp_path)
    assert full.samples_csv == (tmp_path / "samples.csv").read_text()
    assert full.summary_json == (tmp_path / "summary.json").read_text()
    assert full.summary == read_json(tmp_path / "summary.json")
    # rows a..b-1 of the full run, whatever the thread count
    part = ridelab.robustness(s, range(13, 29), controllers=["passive", "hosmc"], threads=1)
    lines = full.samples_csv.splitlines(keepends=True)
    assert part.samples_csv == lines[0] + "".join(lines[1 + 2 * 13 : 1 + 2 * 29])
    table = full.samples
    assert list(table["sample"][:4]) == [0, 0, 1, 1]
    assert list(table["controller"][:2]) == ["passive", "hosmc"]
    joined = ridelab.RobustnessResult.concat(
        [ridelab.robustness(s, range(0, 13), controllers=["passive", "hosmc"]), part,
         ridelab.robustness(s, range(29, 40), controllers=["passive", "hosmc"])]
    )
    assert joined.samples_csv == full.samples_csv and joined.summary_json == full.summary_json


def test_frequency_equals_cli_files(cli, tmp_path):
    s = ridelab.Scenario.paper().replace({"frequency.points": 4, "frequency.max": 8.0})
    got = ridelab.frequency(s, controllers=["passive", "hosmc"])
    cli("frequency", "--set", "frequency.points=4", "--set", "frequency.max=8.0",
        "--controllers", "passive,hosmc", "--quiet", "--out", tmp_path)
    assert list(got) == ["passive", "hosmc"]
    for kind, columns in got.items():
        file = read_csv(tmp_path / f"frequency-{kind}.csv")
        assert list(columns) == list(file)
        for c, cells in file.items():
            assert same_bits(columns[c], floats(cells)), (kind, c)


def test_scenarios_from_dicts_run_like_the_files(cli, tmp_path, monkeypatch):
    """A scenario built from a dict simulates and tunes to the CLI's bits (issue 25: it
    failed with "<dict>: cannot read"), and no file named after it is read or hashed."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "<dict>").write_text("not a scenario")
    s = ridelab.Scenario.from_dict({"controller": {"kind": "smc", "k": 0.8}, "simulation": {"duration": 2.0}})
    assert s.source == "<dict>"
    run = ridelab.simulate(s)
    cli("simulate", "--set", "controller.kind=smc", "--set", "controller.k=0.8",
        "--set", "simulation.duration=2.0", "--out", tmp_path / "sim")
    doc = read_json(tmp_path / "sim" / "indicators.json")
    assert run.indicators["scenario"]["inputs"] == []
    assert run.indicators["scenario"]["fingerprint"] == doc["scenario"]["fingerprint"]
    for key in ("rci", "rhi", "ci", "psi1", "aw_rms"):
        assert run.indicators[key] == doc[key], key
    # the paper as a dict, and a replacement of it, run too
    paper = ridelab.Scenario.from_dict(ridelab.Scenario.paper().to_dict())
    assert ridelab.simulate(paper).indicators["rci"] == ridelab.simulate(ridelab.Scenario.paper()).indicators["rci"]
    r = ridelab.tune(paper.replace({"simulation.duration": 2.0}), "smc", pop=8, gen=2, seed=1, threads=1)
    assert r.x.shape[0] >= 1 and np.all(np.isfinite(r.f))
