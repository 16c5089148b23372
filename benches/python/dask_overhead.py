"""The cost of Dask: a robustness study on a LocalCluster against one process.

``ridelab.dask.robustness`` on a ``LocalCluster`` of ``--workers`` worker processes (one
thread each, each task simulating on one thread) against ``ridelab.robustness`` in this
process on as many threads, for the same samples; the results are checked to be
identical. The scenario is the paper's with the sprung mass drawn uniformly in
[2.0, 3.0] kg (docs/model.md §11), the hosmc controller.

    python benches/python/dask_overhead.py [--samples 20000] [--chunk 2000] [--workers 2]
"""

import argparse
import time

from dask.distributed import Client, LocalCluster

import ridelab
import ridelab.dask


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--samples", type=int, default=20000)
    ap.add_argument("--chunk", type=int, default=2000)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    s = ridelab.Scenario.paper().replace({"uncertainty.vehicle.sprung_mass": {"uniform": [2.0, 3.0]}})
    samples = range(0, a.samples)

    t0 = time.perf_counter()
    cluster = LocalCluster(n_workers=a.workers, threads_per_worker=1, dashboard_address=None)
    client = Client(cluster)
    client.run(lambda: __import__("ridelab"))  # workers import the module before timing
    t_start = time.perf_counter() - t0

    t0 = time.perf_counter()
    many = ridelab.dask.robustness(s, samples, client=client, chunk=a.chunk)
    t_dask = time.perf_counter() - t0
    client.close()
    cluster.close()

    t0 = time.perf_counter()
    one = ridelab.robustness(s, samples, threads=a.workers)
    t_one = time.perf_counter() - t0
    assert many.samples_csv == one.samples_csv
    print(f"{a.samples} robustness samples (paper scenario, hosmc, sprung mass drawn), chunks of {a.chunk}:")
    print(f"  one process, {a.workers} threads:           {t_one:7.2f} s  ({a.samples / t_one:8.0f} samples/s)")
    print(f"  Dask LocalCluster, {a.workers} workers × 1 thread: {t_dask:7.2f} s  ({a.samples / t_dask:8.0f} samples/s)"
          f"  + {t_start:.2f} s to start the cluster")
    print(f"  Dask / one process: {t_dask / t_one:.3f}; the results are identical")


if __name__ == "__main__":
    main()
