"""SMS-EMOA (pymoo) on the super-twisting gains of the paper scenario.

pymoo's algorithm, ridelab's simulator: ``ridelab.pymoo.TuningProblem`` evaluates each
population in one batch on all cores (docs/model.md §6: psi1..psi5 over k1 ∈ [0, 10],
k2 ∈ [0, 50]). Then the compromise of the final front, chosen as ridelab does (closest
to the ideal point after normalising by the front's range), and a check that its
objectives are those of a direct ``ridelab.evaluate``.

    pip install ./crates/ridelab-py pymoo
    python examples/python/pymoo_smsemoa.py [--pop 50] [--gen 60] [--seed 1]
"""

import argparse
import time

import numpy as np
from pymoo.algorithms.moo.sms import SMSEMOA
from pymoo.optimize import minimize

import ridelab
import ridelab.pymoo

ap = argparse.ArgumentParser(description=__doc__)
ap.add_argument("--pop", type=int, default=50)
ap.add_argument("--gen", type=int, default=60)
ap.add_argument("--seed", type=int, default=1)
a = ap.parse_args()

scenario = ridelab.Scenario.paper()
names = ["controller.k1", "controller.k2"]
problem = ridelab.pymoo.TuningProblem(scenario, names, bounds=[(0.0, 10.0), (0.0, 50.0)])

t0 = time.perf_counter()
res = minimize(problem, SMSEMOA(pop_size=a.pop), ("n_gen", a.gen), seed=a.seed, verbose=False)
print(f"SMS-EMOA, pop {a.pop} × {a.gen} generations: {time.perf_counter() - t0:.2f} s, "
      f"{len(res.X)} non-dominated members")

# the compromise of docs/model.md §6
F = res.F
span = np.where(F.max(0) > F.min(0), F.max(0) - F.min(0), 1.0)
best = int(np.argmin(np.linalg.norm((F - F.min(0)) / span, axis=1)))
k1, k2 = res.X[best]
print(f"compromise: k1 = {k1:.4f} m^½/s^1.5, k2 = {k2:.4f} m/s³")
print("  " + ", ".join(f"{n} = {v:.6g}" for n, v in zip(problem.objective_names, F[best])))

assert np.array_equal(ridelab.evaluate(scenario, names, res.X), res.F)
run = ridelab.simulate(scenario.replace({"controller.k1": float(k1), "controller.k2": float(k2)}))
print(f"  simulated: rci {run.indicators['rci']:.4f} m/s², stability conditions "
      f"{'met' if run.indicators['stability']['satisfied'] else 'not met'} (docs/model.md §4)")
