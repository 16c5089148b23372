# %% [markdown]
# # One run of the paper scenario, from Python
#
# Simulate the super-twisting controller on the paper scenario (docs/model.md §2), plot
# the body's response and the command, and check that the numbers are the ones
# `ridelab simulate` writes. Run it as a script or cell by cell (`# %%` cells, e.g. in
# VS Code or Jupyter with jupytext):
#
#     pip install ./crates/ridelab-py matplotlib pandas
#     python examples/python/simulate_and_plot.py [--ridelab target/release/ridelab] [--out out/python]

# %%
import argparse
import pathlib
import shutil
import subprocess

import matplotlib

matplotlib.use("Agg")  # write files; no window
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

import ridelab

ap = argparse.ArgumentParser(description=__doc__)
ap.add_argument("--ridelab", default=shutil.which("ridelab") or "target/release/ridelab",
                help="the ridelab binary to compare with")
ap.add_argument("--out", default="out/python", help="folder for the PNG and the CLI's files")
args, _ = ap.parse_known_args()
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)

# %% The paper scenario and a variant with other gains (the CLI's --set)
paper = ridelab.Scenario.paper()
tuned = paper.replace({"controller.k1": 3.047, "controller.k2": 1.251})
runs = {"paper gains": ridelab.simulate(paper), "tuned gains": ridelab.simulate(tuned)}
for name, run in runs.items():
    i = run.indicators
    print(f"{name:12s} rci {i['rci']:.4f} m/s²  rhi {i['rhi']:.4f} N  cei {i['cei']:.4f} N  "
          f"ci {i['ci']:.2f} N/s  psi3 {i['psi3']}")

# %% Plot: body displacement, sprung acceleration and command over the bump
fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
for name, run in runs.items():
    df = run.to_pandas()
    window = df[(df.t >= 0.8) & (df.t <= 2.0)]
    axes[0].plot(window.t, window.ys * 1e3, label=name)
    axes[1].plot(window.t, window.ys_ddot, label=name)
    axes[2].plot(window.t, window.u, label=name)
axes[0].plot(window.t, window.y0 * 1e3, "k:", label="road y0")
axes[0].set_ylabel("ys (mm)")
axes[1].set_ylabel("ÿs (m/s²)")
axes[2].set_ylabel("ū (N)")
axes[2].set_xlabel("t (s)")
axes[0].legend()
fig.suptitle("Super-twisting control on the paper's bump (docs/model.md §2, §4)")
fig.tight_layout()
png = out / "paper_bump.png"
fig.savefig(png, dpi=120)
print(f"wrote {png}")

# %% The same numbers as `ridelab simulate` (same scenario, same bits)
cli_out = out / "cli"
subprocess.run([args.ridelab, "simulate", "--out", str(cli_out)], check=True, capture_output=True)
trace = pd.read_csv(cli_out / "trace.csv")
mine = runs["paper gains"].to_pandas()
assert list(trace.columns) == list(mine.columns)
assert all(np.array_equal(trace[c].to_numpy(), mine[c].to_numpy()) for c in trace.columns)
import json

assert json.loads((cli_out / "indicators.json").read_text()) == runs["paper gains"].indicators
print(f"trace.csv and indicators.json of `{args.ridelab} simulate` equal the Python run bit for bit")
