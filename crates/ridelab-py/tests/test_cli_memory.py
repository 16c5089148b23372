"""`ridelab simulate` runs in memory that does not grow with the run's length beyond the
indicators' 16 B per sample (issue 26 item 8b): the trace is written as it is computed
and a long run's inputs are generated in blocks. Measured as the peak resident memory of
the CLI (``ru_maxrss`` of a child process), so it tests the binary as users run it."""

import subprocess
import sys

import pytest

from conftest import SCENARIOS

MEASURE = """
import resource, subprocess, sys
subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL)
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)  # KiB on Linux
"""


def peak_kib(*args):
    out = subprocess.run([sys.executable, "-c", MEASURE, *map(str, args)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return int(out.stdout)


@pytest.mark.skipif(sys.platform != "linux", reason="ru_maxrss is in KiB on Linux")
@pytest.mark.parametrize("trace", [["--no-trace"], ["--trace-every", "100"]])
def test_a_long_run_takes_no_memory_per_sample_beyond_the_indicators(ridelab_bin, tmp_path, trace):
    # 4·10⁵ samples of the rig with its actuator lag, noise and the comfort filter:
    # before, about 290 B per sample (116 MB here); now the indicators' 16 B (6.4 MB)
    scenario = SCENARIOS / "quanser-rig-uncertain.toml"
    args = [ridelab_bin, "simulate", scenario, "--out", tmp_path, *trace]
    short = peak_kib(*args, "--set", "simulation.duration=5")
    long = peak_kib(*args, "--set", "simulation.duration=400")
    samples = 400 / 1e-3
    per_sample = (long - short) * 1024 / samples
    assert per_sample < 40, f"{per_sample:.1f} B per sample ({short} KiB → {long} KiB)"
