"""A robustness study on a Dask cluster: every controller on a population of plants.

The scenario's ``[uncertainty]`` draws the plant (docs/model.md §11: here the Quanser rig
with a ±20 % sprung mass and a ±10 % spring, both uniform); each chunk of samples is one
Dask task, and the gathered result is the single-process one bit for bit, because sample
i's draws depend only on the seed and i. Without ``--scheduler`` it starts a
``LocalCluster``; with one it runs unchanged on that cluster (every worker needs the
``ridelab`` package; the scenario travels as its text).

    pip install ./crates/ridelab-py "dask[distributed]" pandas
    python examples/python/dask_robustness.py [--samples 4000] [--chunk 500] [--compare]
    python examples/python/dask_robustness.py --scheduler tcp://10.0.0.5:8786

It prints the per-controller quantiles of the headline indicators from ``summary.json``
and the time against one process.
"""

import argparse
import pathlib
import time

from dask.distributed import Client, LocalCluster

import ridelab
import ridelab.dask

ROOT = pathlib.Path(__file__).resolve().parents[2]

ap = argparse.ArgumentParser(description=__doc__)
ap.add_argument("--scheduler", help="address of a running scheduler (default: a LocalCluster)")
ap.add_argument("--workers", type=int, default=2, help="LocalCluster workers (processes)")
ap.add_argument("--samples", type=int, default=4000)
ap.add_argument("--chunk", type=int, default=500)
ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "quanser-rig-uncertain.toml"))
ap.add_argument("--controllers", default="passive,skyhook,hosmc")
ap.add_argument("--compare", action="store_true", help="also run in one process and compare")
a = ap.parse_args()

if __name__ == "__main__":
    cluster = None if a.scheduler else LocalCluster(n_workers=a.workers, threads_per_worker=1,
                                                     dashboard_address=None)
    client = Client(a.scheduler or cluster)
    print(f"Dask: {client}")
    scenario = ridelab.Scenario.from_toml(a.scenario)
    controllers = a.controllers.split(",")

    t0 = time.perf_counter()
    study = ridelab.dask.robustness(scenario, range(0, a.samples), client=client, chunk=a.chunk,
                                    controllers=controllers)
    t_dask = time.perf_counter() - t0
    print(f"{a.samples} plants × {len(controllers)} controllers on Dask: {t_dask:.2f} s")

    summary = study.summary
    for c in controllers:
        ind = summary["controllers"][c]["indicators"]
        print(f"  {c:8s} " + "  ".join(
            f"{k} p50 {ind[k]['p50']:.4g} [p5 {ind[k]['p5']:.4g}, p95 {ind[k]['p95']:.4g}]"
            for k in ("rci", "rhi", "max_suspension_travel")))

    if a.compare:
        t0 = time.perf_counter()
        one = ridelab.robustness(scenario, range(0, a.samples), controllers=controllers)
        t_one = time.perf_counter() - t0
        assert one.samples_csv == study.samples_csv and one.summary_json == study.summary_json
        print(f"one process: {t_one:.2f} s; the Dask result is identical bit for bit")
    client.close()
    if cluster is not None:
        cluster.close()
