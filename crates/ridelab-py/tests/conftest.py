"""Shared fixtures: the repository, the ridelab binary the Python results are compared
with, and a runner for it."""

import csv
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
SCENARIOS = ROOT / "scenarios"


def _binary():
    env = os.environ.get("RIDELAB_BIN")
    if env:
        return pathlib.Path(env)
    for profile in ("release", "debug"):
        p = ROOT / "target" / profile / "ridelab"
        if p.exists():
            return p
    pytest.exit("no ridelab binary: build it (cargo build) or set RIDELAB_BIN", returncode=1)


@pytest.fixture(scope="session")
def ridelab_bin():
    return _binary()


@pytest.fixture(scope="session")
def cli(ridelab_bin):
    """Run ``ridelab ARGS``; returns the CompletedProcess (never raises)."""

    def run(*args, check=True):
        p = subprocess.run([str(ridelab_bin), *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"ridelab {' '.join(map(str, args))} failed ({p.returncode}):\n{p.stderr}")
        return p

    return run


def read_csv(path):
    """A CLI csv file as {column: list of str}."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {h: [r[i] for r in body] for i, h in enumerate(header)}


def floats(cells):
    return np.array([float(c) if c != "" else np.nan for c in cells])


def same_bits(a, b):
    """Equal as float64 bit patterns (so -0.0 != 0.0 and NaN == NaN of the same payload)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return a.shape == b.shape and a.tobytes() == b.tobytes()


def read_json(path):
    with open(path) as f:
        return json.load(f)
