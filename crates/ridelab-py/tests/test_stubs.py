"""The type stubs as a type checker reads them (issue 25 item 6): mypy on code that calls
ridelab as documented finds nothing, and the ``evaluate`` overloads pick the return
type from ``reasons`` (with ``bool`` defaults the second was never matched)."""

import subprocess
import sys

import pytest

pytest.importorskip("mypy")

CODE = '''
from typing import List, Optional, Tuple

import numpy as np

import ridelab

s = ridelab.Scenario.paper()
f: np.ndarray = ridelab.evaluate(s, ["controller.k1"], [[1.0]])
r: Tuple[np.ndarray, List[Optional[str]]] = ridelab.evaluate(
    s, ["controller.k1"], [[1.0]], reasons=True
)
one: np.ndarray = ridelab.evaluate(s, ["controller.k1"], [1.0], objectives="rci", threads=1)
run: ridelab.Run = ridelab.simulate(s)
w: type = ridelab.RidelabWarning
'''


def test_mypy_accepts_documented_calls(tmp_path):
    path = tmp_path / "calls.py"
    path.write_text(CODE)
    out = subprocess.run(
        [sys.executable, "-m", "mypy", "--no-error-summary", "--cache-dir", str(tmp_path / "cache"), str(path)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert out.returncode == 0, out.stdout + out.stderr
    assert out.stdout == ""


def test_stubtest_finds_the_stubs_equal_to_the_module(tmp_path):
    """mypy's stubtest compares the stubs with the compiled module: every name, signature
    (``Evaluator.__new__``), property and ``@final`` class as at run time."""
    out = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "ridelab._ridelab"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert out.returncode == 0, out.stdout + out.stderr
