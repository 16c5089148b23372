"""Tuning speed side by side: ridelab against the pymoo + numba peer, in one run.

Times, for each seed and in turn (A B C A B C …, so that drift of the machine's speed hits
all alike):

- A: the peer (peer_tune.py): pymoo's NSGA-II driving the numba simulator, pop × gen,
     numba on ``--threads`` threads (JIT compiled before timing, not counted);
- B: ``ridelab tune --controller hosmc --threads T`` as a whole process, same budget;
- C: pymoo's NSGA-II on ``ridelab.pymoo.TuningProblem`` (ridelab's simulator in pymoo),
     ``threads`` T (skipped with --no-pymoo-ridelab).

and prints each median and the ratios of medians. Compare figures only within one run.

    python benches/peers/side_by_side.py --ridelab target/release/ridelab [--seeds 1 2 3]
"""

import argparse
import os
import pathlib
import platform
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))


def cpu_model():
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        return next(line.split(":", 1)[1].strip() for line in out.splitlines() if line.startswith("Model name"))
    except Exception:
        return platform.processor() or "unknown"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ridelab", default="target/release/ridelab")
    ap.add_argument("--pop", type=int, default=100)
    ap.add_argument("--gen", type=int, default=100)
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--no-pymoo-ridelab", action="store_true")
    a = ap.parse_args()

    os.environ.setdefault("NUMBA_NUM_THREADS", str(a.threads))
    import numba

    import peer_tune

    numba.set_num_threads(a.threads)
    data = peer_tune.discretise()
    peer_tune.warm_up(data)

    def peer(seed):
        peer_tune.tune(a.pop, a.gen, seed, data)

    def ridelab_process(seed):
        with tempfile.TemporaryDirectory() as out:
            subprocess.run([a.ridelab, "tune", "--controller", "hosmc", "--pop", str(a.pop), "--gen", str(a.gen),
                            "--seed", str(seed), "--threads", str(a.threads), "--quiet", "--out", out],
                           check=True, capture_output=True)

    runners = {"pymoo NSGA-II + numba (peer)": peer, "ridelab tune (whole process)": ridelab_process}
    if not a.no_pymoo_ridelab:
        from pymoo.algorithms.moo.nsga2 import NSGA2
        from pymoo.optimize import minimize

        import ridelab
        import ridelab.pymoo

        problem = ridelab.pymoo.TuningProblem(ridelab.Scenario.paper(), ["controller.k1", "controller.k2"],
                                              threads=a.threads)

        def pymoo_ridelab(seed):
            minimize(problem, NSGA2(pop_size=a.pop), ("n_gen", a.gen), seed=seed)

        runners["pymoo NSGA-II on ridelab.pymoo.TuningProblem"] = pymoo_ridelab

    times = {k: [] for k in runners}
    for s in a.seeds:
        for name, run in runners.items():
            t0 = time.perf_counter()
            run(s)
            times[name].append(time.perf_counter() - t0)

    print(f"{cpu_model()}, {os.cpu_count()} logical CPUs; pop {a.pop} × {a.gen} generations, "
          f"seeds {a.seeds}, {a.threads} threads each")
    med = {k: statistics.median(v) for k, v in times.items()}
    for k, v in times.items():
        print(f"  {k:48s} median {med[k]:7.3f} s   ({', '.join(f'{x:.3f}' for x in v)})")
    peer_name = next(iter(runners))
    for k in list(runners)[1:]:
        print(f"  {peer_name} / {k}: {med[peer_name] / med[k]:.2f}×")


if __name__ == "__main__":
    main()
