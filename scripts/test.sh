#!/usr/bin/env bash
# The tests, Rust and Python: `cargo test --workspace`, then the Python package's tests
# (crates/ridelab-py/tests), the exported FMU's (crates/ridelab-fmu/tests, with FMPy) and
# the peer benchmark's (benches/peers) with pytest.
#
#     scripts/test.sh            # from anywhere in the repository
#
# Python: a virtual environment in .venv (or $RIDELAB_VENV), created if missing with
# python3 (>= 3.9), with maturin, pytest, numpy, pandas, pymoo, dask[distributed], numba,
# fmpy (0.3.32, the FMI 2.0 master the FMU's tests run) and mypy (the stubs' test) from PyPI, and the package
# itself (`pip install ./crates/ridelab-py`, a release build by maturin into target/). The Python results are compared with the files of the
# ridelab binary that `cargo test` has just built (target/debug/ridelab).
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo test --workspace"
cargo test --workspace

venv="${RIDELAB_VENV:-.venv}"
python="${PYTHON:-python3}"
echo "== Python: $venv"
if [ ! -x "$venv/bin/python" ]; then
    "$python" -c 'import sys; assert sys.version_info >= (3, 9), "Python >= 3.9 is needed, found " + sys.version' 
    "$python" -m venv "$venv"
fi
venv="$(cd "$venv" && pwd)"            # absolute, also for a relative $RIDELAB_VENV
export PATH="$venv/bin:$PATH"          # maturin, called by pip, must be on PATH
pip="$venv/bin/python -m pip"
t0=$(date +%s)
$pip install --quiet --disable-pip-version-check \
    "maturin>=1.9.4,<2" pytest numpy pandas "pymoo>=0.6.1" "dask[distributed]" numba \
    "fmpy==0.3.32" "mypy==2.5.0" matplotlib
echo "   (PyPI packages ready in $(( $(date +%s) - t0 )) s)"
echo "== pip install ./crates/ridelab-py"
t0=$(date +%s)
$pip install --quiet --disable-pip-version-check --no-build-isolation ./crates/ridelab-py
echo "   (built and installed in $(( $(date +%s) - t0 )) s)"

echo "== pytest"
export RIDELAB_BIN="$PWD/target/debug/ridelab"
"$venv/bin/python" -m pytest -q -p no:cacheprovider crates/ridelab-py/tests crates/ridelab-fmu/tests benches/peers
