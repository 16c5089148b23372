"""What a Python user expects of a run and a long call (issue 25 item 8): a road given as
numpy arrays, a run's files written byte for byte as the CLI writes them, the CLI's
figures with matplotlib, and a progress bar for tune and robustness."""

import importlib.util
import pickle
import sys
import types

import numpy as np
import pytest

import ridelab
from conftest import SCENARIOS, same_bits

KNOTS_T = np.array([0.5, 0.6, 1.2, 1.3])
KNOTS_Y = np.array([0.0, 0.03, 0.03, 0.0])


def test_a_road_of_numpy_arrays_is_the_csv_road_of_its_knots(tmp_path, monkeypatch):
    csv = tmp_path / "r.csv"
    csv.write_text("time_s,height_m\n" + "".join(f"{float(t)!r},{float(y)!r}\n" for t, y in zip(KNOTS_T, KNOTS_Y)))
    monkeypatch.chdir(tmp_path)
    from_file = ridelab.Scenario.from_dict(
        {"road": {"kind": "csv", "path": "r.csv"}, "simulation": {"duration": 2.0}}
    )
    from_arrays = ridelab.Scenario.from_dict(
        {"road": {"kind": "table", "time_s": KNOTS_T, "height_m": KNOTS_Y}, "simulation": {"duration": 2.0}}
    )
    a, b = ridelab.simulate(from_file), ridelab.simulate(from_arrays)
    for name in a.trace:
        assert same_bits(a.trace[name], b.trace[name]), name
    assert a.indicators["rci"] == b.indicators["rci"]
    # the knots are the scenario's text: it round-trips and pickles without any file
    assert pickle.loads(pickle.dumps(from_arrays)) == from_arrays
    assert ridelab.Scenario.from_dict(from_arrays.to_dict()) == from_arrays
    assert "kind = \"table\"" in from_arrays.to_toml()
    assert from_arrays.to_dict()["road"]["time_s"] == KNOTS_T.tolist()
    # replace takes arrays too
    moved = from_arrays.replace({"road.time_s": KNOTS_T + 1.0})
    assert moved.to_dict()["road"]["time_s"] == (KNOTS_T + 1.0).tolist()
    with pytest.raises(ridelab.ScenarioError, match=r"\[road\] height_m: has 3 heights for the 4 times"):
        ridelab.Scenario.from_dict({"road": {"kind": "table", "time_s": KNOTS_T, "height_m": KNOTS_Y[:3]}})
    with pytest.raises(ridelab.ScenarioError, match=r"\[road\] time_s: row 2: time 1.2 is not greater than the previous time 1.3"):
        ridelab.Scenario.from_dict({"road": {"kind": "table", "time_s": KNOTS_T[::-1], "height_m": KNOTS_Y}})


@pytest.mark.parametrize(
    "source, args",
    [
        (None, []),
        ("car.toml", ["--set", "simulation.duration=2.0"]),
        ("half-car.toml", []),
    ],
)
def test_to_files_writes_the_clis_bytes(cli, tmp_path, source, args):
    s = ridelab.Scenario.paper() if source is None else ridelab.Scenario.from_toml(SCENARIOS / source)
    if args:
        s = s.replace({"simulation.duration": 2.0})
    run = ridelab.simulate(s)
    mine = tmp_path / "py" / "deeper"
    written = run.to_files(mine)
    assert [p.name for p in written] == ["indicators.json", "trace.csv"]
    cli("simulate", *([] if source is None else [SCENARIOS / source]), *args, "--out", tmp_path / "cli")
    for name in ("indicators.json", "trace.csv"):
        assert (mine / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    # a pickled run writes the same files
    again = pickle.loads(pickle.dumps(run)).to_files(tmp_path / "again")
    assert [p.read_bytes() for p in again] == [p.read_bytes() for p in written]


def test_to_files_names_a_folder_it_cannot_create(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    run = ridelab.simulate(ridelab.Scenario.paper().replace({"simulation.duration": 0.1}))
    with pytest.raises(ridelab.SimulationError, match="cannot create the folder"):
        run.to_files(blocker / "sub")


def test_plot_draws_the_runs_signals():
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    run = ridelab.simulate(ridelab.Scenario.paper().replace({"simulation.duration": 2.0}))
    fig = run.plot()
    titles = [ax.get_title() for ax in fig.axes]
    # the paper's HOSMC: its sliding variable; no a_w panel is empty
    assert titles[:5] == [
        "body displacement and road", "body acceleration", "suspension travel",
        "dynamic tire force", "command",
    ] and "sliding variable" in titles, titles
    travel = fig.axes[2].lines[0].get_ydata()
    assert same_bits(travel, run.trace["suspension_travel"] * 1e3), "travel in mm"
    passive = ridelab.simulate(
        ridelab.Scenario.paper().replace({"simulation.duration": 2.0, "controller.kind": "passive"})
    ).plot()
    assert "sliding variable" not in [ax.get_title() for ax in passive.axes], "σ ≡ 0: no panel"
    half = ridelab.simulate(ridelab.Scenario.from_toml(SCENARIOS / "half-car.toml")).plot()
    assert "pitch" in [ax.get_title() for ax in half.axes]


def test_progress_true_draws_a_bar_and_closes_it(monkeypatch):
    # a stand-in for tqdm.auto, so that the test needs no tqdm and sees every call
    bars = []

    class FakeBar:
        def __init__(self, total, desc, unit):
            self.total, self.desc, self.unit, self.n, self.closed = total, desc, unit, 0, False
            bars.append(self)

        def update(self, k):
            self.n += k

        def close(self):
            self.closed = True

    auto = types.ModuleType("tqdm.auto")
    auto.tqdm = FakeBar
    monkeypatch.setitem(sys.modules, "tqdm", types.ModuleType("tqdm"))
    monkeypatch.setitem(sys.modules, "tqdm.auto", auto)
    s = ridelab.Scenario.paper().replace({"simulation.duration": 0.5})
    ridelab.tune(s, "hosmc", pop=8, gen=3, seed=1, threads=1, progress=True)
    ridelab.robustness(s, 70, threads=1, progress=True)
    assert [(b.desc, b.unit, b.total, b.n, b.closed) for b in bars] == [
        ("tune", "generation", 3, 3, True),
        ("robustness", "sample", 70, 70, True),
    ]
    # an error in the run still closes the bar
    bars.clear()
    with pytest.raises(ridelab.ScenarioError):
        ridelab.tune(s, "hosmc", pop=8, gen=3, max_evals=0, progress=True)
    assert all(b.closed for b in bars)


def test_progress_true_without_tqdm_says_how_to_get_it(monkeypatch):
    if importlib.util.find_spec("tqdm") is not None:
        monkeypatch.setitem(sys.modules, "tqdm", None)
        monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    s = ridelab.Scenario.paper().replace({"simulation.duration": 0.5})
    with pytest.raises(ImportError, match="pip install tqdm"):
        ridelab.tune(s, "hosmc", pop=8, gen=2, progress=True)
    with pytest.raises(TypeError, match=r"progress: expected a callable progress\(done, total\), True"):
        ridelab.robustness(s, 3, progress="yes")


def test_an_unaligned_array_is_read_as_its_values():
    # an array unpickled from a byte buffer (Dask's transfers) may be unaligned for
    # float64; Rust reads numpy's memory in place, which needs the alignment (a debug
    # build panicked with "The pointer must be aligned")
    gains = np.array([[1.43, 9.69], [3.0, 1.0]])
    raw = bytearray(gains.nbytes + 1)
    unaligned = np.frombuffer(raw, dtype=np.float64, offset=1, count=gains.size).reshape(gains.shape)
    unaligned[...] = gains
    assert not unaligned.flags.aligned
    s = ridelab.Scenario.paper().replace({"simulation.duration": 1.0})
    names = ["controller.k1", "controller.k2"]
    assert same_bits(ridelab.evaluate(s, names, unaligned, threads=1), ridelab.evaluate(s, names, gains, threads=1))
