"""Ctrl-C stops a long call within a fraction of a second (issue 25 item 2): ``evaluate``
and ``robustness`` work in stretches and check for signals between them, so an interrupt
raises ``KeyboardInterrupt`` long before the call would have finished, and the next call
works."""

import _thread
import threading
import time

import numpy as np
import pytest

import ridelab

NAMES = ["controller.k1", "controller.k2"]


def interrupted_after(seconds, call):
    """Run ``call`` with a Ctrl-C (``_thread.interrupt_main``) after ``seconds``; the wall
    time until ``KeyboardInterrupt``."""
    timer = threading.Timer(seconds, _thread.interrupt_main)
    t0 = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
    finally:
        timer.cancel()
    return time.perf_counter() - t0


def test_evaluate_stops_on_ctrl_c():
    e = ridelab.Evaluator(ridelab.Scenario.paper(), NAMES, threads=1)
    # the whole call would take ~25 times the stretch of 40 000 rows timed here
    small = np.tile([[1.43, 9.69]], (40_000, 1))
    t0 = time.perf_counter()
    e(small)
    whole = 25 * (time.perf_counter() - t0)
    xs = np.tile(small, (25, 1))
    assert interrupted_after(0.3, lambda: e(xs)) < min(3.0, 0.3 * whole), whole
    np.testing.assert_array_equal(e(xs[:3]), e(xs[:1]).repeat(3, axis=0))


def test_robustness_stops_on_ctrl_c():
    s = ridelab.Scenario.from_toml(
        __import__("pathlib").Path(__file__).resolve().parents[3] / "scenarios" / "quanser-rig-uncertain.toml"
    )
    # 100 000 drawn plants: minutes uninterrupted
    assert interrupted_after(0.3, lambda: ridelab.robustness(s, 100_000, threads=1)) < 3.0
    assert len(ridelab.robustness(s, 2, threads=1).samples["sample"]) == 2
