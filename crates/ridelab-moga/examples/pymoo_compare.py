"""pymoo's side of the IGD study in examples/igd_study.rs (same budgets, seeds and
reference fronts), for the figures in the crate README.

    python3 -m venv venv && venv/bin/pip install pymoo==0.6.1.5
    venv/bin/python crates/ridelab-moga/examples/pymoo_compare.py [generations] [seeds] [prefix]
"""
import sys
import time

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.algorithms.moo.nsga3 import NSGA3
from pymoo.indicators.igd import IGD
from pymoo.indicators.igd_plus import IGDPlus
from pymoo.optimize import minimize
from pymoo.problems import get_problem
from pymoo.util.ref_dirs import get_reference_directions

ZDT3_REGIONS = [(0.0, 0.0830015349), (0.1822287280, 0.2577623634), (0.4093136748, 0.4538821041),
                (0.6183967944, 0.6525117038), (0.8233317983, 0.8518328654)]


def nondominated(F):
    keep = []
    for i, f in enumerate(F):
        dominated = np.any(np.all(F <= f, axis=1) & np.any(F < f, axis=1))
        if not dominated:
            keep.append(i)
    return F[keep]


def reference(name, m, n=1000):
    """The same 1000-point samples as ridelab_moga's `pareto_front(1000)`."""
    if name in ("zdt1", "zdt2"):
        f1 = np.linspace(0, 1, n)
        return np.c_[f1, 1 - np.sqrt(f1) if name == "zdt1" else 1 - f1 ** 2]
    if name == "zdt3":
        f1 = np.concatenate([np.linspace(a, b, n // 5) for a, b in ZDT3_REGIONS])
        return nondominated(np.c_[f1, 1 - np.sqrt(f1) - f1 * np.sin(10 * np.pi * f1)])
    p = 1
    from math import comb
    while comb(p + m - 1, m - 1) < n:
        p += 1
    w = get_reference_directions("das-dennis", m, n_partitions=p)
    return w / np.linalg.norm(w, axis=1)[:, None]


def main():
    gens = int(sys.argv[1]) if len(sys.argv) > 1 else 250
    seeds = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    cases = [("zdt1", 2, "nsga2", 100), ("zdt2", 2, "nsga2", 100), ("zdt3", 2, "nsga2", 100),
             ("dtlz2", 3, "nsga2", 100), ("dtlz2", 3, "nsga3", 100), ("dtlz2", 5, "nsga3", 212)]
    print(f"pymoo {__import__('pymoo').__version__}: medians over seeds 1..{seeds}, {gens} generations")
    print(f"{'problem':<8} {'alg':<6} {'pop':>4} {'IGD':>9} {'IGD+':>9} {'ms/gen':>8}")
    only = sys.argv[3] if len(sys.argv) > 3 else ""
    for name, m, alg, pop in cases:
        if not name.startswith(only):
            continue
        problem = get_problem(name) if m == 2 else get_problem(name, n_obj=m)
        ref = reference(name, m)
        igds, igdp, times = [], [], []
        for seed in range(1, seeds + 1):
            if alg == "nsga2":
                a = NSGA2(pop_size=pop)
            else:
                parts = 12 if m == 3 else 6
                a = NSGA3(pop_size=pop, ref_dirs=get_reference_directions("das-dennis", m, n_partitions=parts))
            t = time.perf_counter()
            res = minimize(problem, a, ("n_gen", gens), seed=seed, verbose=False)
            times.append((time.perf_counter() - t) / gens * 1e3)
            igds.append(IGD(ref)(res.F))
            igdp.append(IGDPlus(ref)(res.F))
        print(f"{name}/{m:<3} {alg:<6} {pop:>4} {np.median(igds):>9.5f} {np.median(igdp):>9.5f} {np.median(times):>8.2f}")


if __name__ == "__main__":
    main()
