"""evaluate releases the GIL: Python code runs while it simulates, and two Python threads
calling it at once overlap."""

import os
import threading
import time

import numpy as np
import pytest

import ridelab

VALUES = np.column_stack([np.linspace(0.5, 9.0, 384), np.linspace(1.0, 40.0, 384)])


@pytest.fixture(scope="module")
def evaluator():
    return ridelab.Evaluator(ridelab.Scenario.paper(), ["k1", "k2"], threads=1)


def test_python_runs_during_evaluate(evaluator):
    # While a second thread is inside evaluate, this thread keeps running bytecode: with
    # the GIL held it would stop for the whole call (one gap as long as the call).
    span = {}

    def work():
        span["a"] = time.perf_counter()
        evaluator(VALUES)
        span["b"] = time.perf_counter()

    th = threading.Thread(target=work)
    stamps = []
    th.start()
    while th.is_alive():
        stamps.append(time.perf_counter())
    th.join()
    a, b = span["a"], span["b"]
    inside = [t for t in stamps if a <= t <= b]
    gap = np.diff([a, *inside, b]).max()
    print(f"evaluate took {b - a:.3f} s; {len(inside)} iterations of this thread meanwhile, longest gap {gap:.4f} s")
    assert len(inside) > 1000 and gap < 0.5 * (b - a)


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="needs two cores")
def test_two_threads_overlap(evaluator):
    # Wall time of two Python threads each evaluating a batch, over the serial time of the
    # two batches (ideal 0.5 on two idle cores; 1.0 if the GIL serialised them), beside
    # the same ratio for ridelab's own two threads on the joined batch: the machine's
    # parallelism at that moment (other work on a shared machine takes some of it).
    both = ridelab.Evaluator(ridelab.Scenario.paper(), ["k1", "k2"], threads=2)
    joined = np.vstack([VALUES, VALUES])
    expected = evaluator(VALUES)

    def timed(f):
        t = time.perf_counter()
        f()
        return time.perf_counter() - t

    def two_python_threads():
        results = [None, None]

        def work(i):
            results[i] = evaluator(VALUES)

        threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
        for th in threads:
            th.start()
        for th in threads:
            th.join()
        assert all(np.array_equal(r, expected, equal_nan=True) for r in results)

    serial, python, rust = [], [], []
    for _ in range(7):  # interleaved, so that drift hits all three alike
        serial.append(timed(lambda: (evaluator(VALUES), evaluator(VALUES))))
        python.append(timed(two_python_threads))
        rust.append(timed(lambda: both(joined)))
    py_ratio, rust_ratio = min(python) / min(serial), min(rust) / min(serial)
    print(f"wall time over serial: two Python threads {py_ratio:.2f}, ridelab's two threads {rust_ratio:.2f}")
    if rust_ratio > 0.8:
        pytest.skip(f"no second core free now (ridelab's own two threads: {rust_ratio:.2f} of serial)")
    assert py_ratio < 0.85 and py_ratio < rust_ratio + 0.2, (py_ratio, rust_ratio)
