"""ridelab.dask on a LocalCluster with 2 worker processes: the single-process result,
bit for bit."""

import numpy as np
import pytest

pytest.importorskip("distributed")

from dask.distributed import Client, LocalCluster  # noqa: E402

import ridelab  # noqa: E402
import ridelab.dask  # noqa: E402
from conftest import SCENARIOS, same_bits  # noqa: E402


@pytest.fixture(scope="module")
def client():
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_evaluate_in_chunks_equals_one_process(client):
    s = ridelab.Scenario.paper()
    rng = np.random.default_rng(7)
    values = rng.uniform([0.0, 0.0], [10.0, 50.0], size=(600, 2))
    values[5] = [-1.0, 3.0]  # a row that cannot be simulated: NaN in both
    one = ridelab.evaluate(s, ["k1", "k2"], values)
    many = ridelab.dask.evaluate(s, ["k1", "k2"], values, client=client, chunk=77)
    assert same_bits(many, one) and np.isnan(one[5]).all()
    grid = [s, s.replace({"controller.alpha": 5.0}), s.replace({"simulation.sample_time": 0.002})]
    g = ridelab.dask.evaluate(grid, ["k1", "k2"], values[:50], ["rci", "psi3"], client=client, chunk=20)
    assert g.shape == (3, 50, 2)
    for i, sc in enumerate(grid):
        assert same_bits(g[i], ridelab.evaluate(sc, ["k1", "k2"], values[:50], ["rci", "psi3"]))


def test_robustness_in_chunks_equals_one_process(client):
    s = ridelab.Scenario.from_toml(SCENARIOS / "quanser-rig-uncertain.toml")
    one = ridelab.robustness(s, range(5, 125), controllers=["passive", "hosmc"])
    many = ridelab.dask.robustness(s, range(5, 125), client=client, chunk=23, controllers=["passive", "hosmc"])
    assert (many.start, many.stop) == (5, 125)
    assert many.samples_csv == one.samples_csv
    assert many.summary_json == one.summary_json
    # the client is keyword-only, as in ridelab.dask.evaluate
    with pytest.raises(TypeError):
        ridelab.dask.robustness(s, range(5, 10), client)
