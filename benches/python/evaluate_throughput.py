"""Throughput of ``ridelab.evaluate`` from Python against ``ridelab tune``'s own evaluation.

- ``ridelab tune --controller hosmc --pop 100 --gen 100 --threads T``: its history.csv
  gives the wall time spent evaluating (``evaluation_s``) for its 10 000 candidates;
- ``ridelab.evaluate`` of 10 000 hosmc candidates (uniform in k1 ∈ [0, 10], k2 ∈ [0, 50])
  on the paper scenario in one call, ``threads`` T;
- the same 10 000 in 100 calls of 100 through one ``ridelab.Evaluator`` (a generation at a
  time, as pymoo calls it).

In turn, ``--repeat`` times (A B C A B C …), medians printed. Candidates cost the same
whatever their gains (a fixed-step simulation of 10 001 samples each).

    python benches/python/evaluate_throughput.py --ridelab target/release/ridelab [--threads 2]
"""

import argparse
import csv
import os
import statistics
import subprocess
import tempfile
import time

import numpy as np

import ridelab


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ridelab", default="target/release/ridelab")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    s = ridelab.Scenario.paper()
    X = np.random.default_rng(1).uniform([0.0, 0.0], [10.0, 50.0], size=(10_000, 2))
    e = ridelab.Evaluator(s, ["controller.k1", "controller.k2"], threads=a.threads)

    def tune_eval():
        with tempfile.TemporaryDirectory() as out:
            subprocess.run([a.ridelab, "tune", "--controller", "hosmc", "--pop", "100", "--gen", "100",
                            "--threads", str(a.threads), "--quiet", "--out", out], check=True, capture_output=True)
            with open(os.path.join(out, "history.csv")) as f:
                rows = list(csv.DictReader(f))
        return sum(float(r["evaluation_s"]) for r in rows), int(rows[-1]["evaluations"])

    def one_call():
        t = time.perf_counter()
        ridelab.evaluate(s, ["controller.k1", "controller.k2"], X, threads=a.threads)
        return time.perf_counter() - t, len(X)

    def batches():
        t = time.perf_counter()
        for i in range(0, len(X), 100):
            e(X[i:i + 100])
        return time.perf_counter() - t, len(X)

    runs = {"ridelab tune (evaluation_s of history.csv)": tune_eval,
            "ridelab.evaluate, one call of 10 000": one_call,
            "ridelab.Evaluator, 100 calls of 100": batches}
    rates = {k: [] for k in runs}
    one_call()  # warm-up
    for _ in range(a.repeat):
        for k, f in runs.items():
            seconds, n = f()
            rates[k].append(n / seconds)
    base = statistics.median(rates[next(iter(runs))])
    print(f"hosmc candidates on the paper scenario (10 001 samples each), {a.threads} threads:")
    for k, v in rates.items():
        m = statistics.median(v)
        print(f"  {k:45s} {m:9.0f} candidates/s  ({m * 10001 / 1e6:6.1f} M steps/s)  {m / base:5.2f} of tune's")


if __name__ == "__main__":
    main()
