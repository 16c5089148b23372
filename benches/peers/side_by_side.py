"""Tuning speed side by side: ridelab against the pymoo + numba peer, in one run.

Times, for each seed and in turn (A B C A B C …, so that drift of the machine's speed hits
all alike):

- A: the peer (peer_tune.py): pymoo's NSGA-II driving the numba simulator, pop × gen,
     numba on ``--threads`` threads (JIT compiled before timing, not counted);
- B: ``ridelab tune --controller hosmc --threads T`` as a whole process, same budget;
- C: pymoo's NSGA-II on ``ridelab.pymoo.TuningProblem`` (ridelab's simulator in pymoo),
     ``threads`` T (skipped with --no-pymoo-ridelab).

and prints each median and the ratios of medians. Compare figures only within one run.

With ``--to-target`` it measures instead the time to reach the peer's result: for each
seed the peer's final front (pop × gen) sets the target, its hypervolume under a common
normalisation (each objective scaled so that the peer's front spans 0 at its best to 1 at
its worst, reference point 1.1, pymoo's exact ``HV``); ``ridelab tune`` is then run as a
whole process with 5, 10, 15, … generations until its final front's hypervolume under the
same normalisation reaches the target, and the time of that run is reported beside the
peer's.

With ``--robustness`` it times instead, in turn (A B A B …, ``--repeats`` times), the
Monte Carlo of ``scenarios/quanser-rig-uncertain.toml`` (docs/model.md §11):

- A: the robustness peer (peer_robustness.py) on ``--samples`` plants, numba on
     ``--threads`` threads: draws, scipy's expm per plant, then one ``prange`` over the
     plants (JIT compiled before timing, not counted);
- B: ``ridelab robustness scenarios/quanser-rig-uncertain.toml --samples N --controllers
     hosmc --threads T --out TMPDIR`` as a whole process;

and prints each median, the ratio peer/ridelab and the CPU model.

    python benches/peers/side_by_side.py --ridelab target/release/ridelab [--seeds 1 2 3]
    python benches/peers/side_by_side.py --ridelab target/release/ridelab --to-target
    python benches/peers/side_by_side.py --ridelab target/release/ridelab --robustness [--repeats 5]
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
ROOT = pathlib.Path(__file__).resolve().parents[2]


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
    ap.add_argument("--to-target", action="store_true",
                    help="time for ridelab to reach the peer's final hypervolume")
    ap.add_argument("--robustness", action="store_true",
                    help="time the robustness Monte Carlo instead (peer_robustness.py)")
    ap.add_argument("--samples", type=int, default=1000, help="plants (--robustness)")
    ap.add_argument("--repeats", type=int, default=5, help="timings of each (--robustness)")
    a = ap.parse_args()

    os.environ.setdefault("NUMBA_NUM_THREADS", str(a.threads))
    if a.robustness:
        return robustness(a)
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

    if a.to_target:
        return to_target(a, data, peer_tune)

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


def robustness(a):
    """The robustness Monte Carlo: the peer and ``ridelab robustness``, in turn."""
    import numba

    import peer_robustness  # sets one BLAS thread before numpy loads (see there)

    numba.set_num_threads(a.threads)
    peer_robustness.warm_up(peer_robustness.inputs())
    scenario = ROOT / "scenarios" / "quanser-rig-uncertain.toml"

    def peer():
        return peer_robustness.timed(a.samples, 1)[0]

    def ridelab_process():
        with tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            subprocess.run([a.ridelab, "robustness", str(scenario), "--samples", str(a.samples),
                            "--controllers", "hosmc", "--threads", str(a.threads), "--out", out],
                           check=True, capture_output=True)
            return time.perf_counter() - t0

    runners = {"numpy/scipy expm + numba (peer)": peer, "ridelab robustness (whole process)": ridelab_process}
    times = {k: [] for k in runners}
    for _ in range(a.repeats):
        for name, run in runners.items():
            times[name].append(run())
    n = int(round(peer_robustness.DURATION / peer_robustness.TS)) + 1
    print(f"{cpu_model()}, {os.cpu_count()} logical CPUs; robustness of {scenario.name}, hosmc, "
          f"{a.samples} plants × {n} samples, {a.repeats} repeats, {a.threads} threads each")
    med = {k: statistics.median(v) for k, v in times.items()}
    for k, v in times.items():
        print(f"  {k:40s} median {med[k]:7.3f} s   ({', '.join(f'{x:.3f}' for x in v)}); "
              f"{a.samples * (n - 1) / med[k]:.3e} state updates/s")
    peer_name, ridelab_name = runners
    print(f"  {peer_name} / {ridelab_name}: {med[peer_name] / med[ridelab_name]:.2f}×")


def front_of(pareto_csv):
    """The psi1 … psi5 columns of a ``pareto.csv``."""
    import csv

    import numpy as np

    with open(pareto_csv, newline="") as f:
        rows = list(csv.DictReader(f))
    return np.array([[float(r[f"psi{i}"]) for i in range(1, 6)] for r in rows])


def to_target(a, data, peer_tune):
    """Time for ``ridelab tune`` to reach the hypervolume of the peer's final front."""
    import numpy as np
    from pymoo.indicators.hv import HV

    print(f"{cpu_model()}, {os.cpu_count()} logical CPUs; target: the peer's front after "
          f"pop {a.pop} × {a.gen} generations; {a.threads} threads each")
    ratios = []
    for s in a.seeds:
        t0 = time.perf_counter()
        res = peer_tune.tune(a.pop, a.gen, s, data)
        t_peer = time.perf_counter() - t0
        ref = np.asarray(res.F)
        lo, hi = ref.min(axis=0), ref.max(axis=0)
        span = np.where(hi > lo, hi - lo, 1.0)
        hv = HV(ref_point=np.full(5, 1.1))
        target = hv((ref - lo) / span)
        reached = None
        for gen in range(5, 10 * a.gen + 1, 5):
            with tempfile.TemporaryDirectory() as out:
                t0 = time.perf_counter()
                subprocess.run([a.ridelab, "tune", "--controller", "hosmc", "--pop", str(a.pop),
                                "--gen", str(gen), "--seed", str(s), "--threads", str(a.threads),
                                "--quiet", "--out", out], check=True, capture_output=True)
                t = time.perf_counter() - t0
                h = hv((front_of(os.path.join(out, "pareto.csv")) - lo) / span)
            if h >= target:
                reached = (gen, t, h)
                break
        if reached is None:
            print(f"  seed {s}: the peer's hypervolume {target:.4f} was not reached in {10 * a.gen} generations")
            continue
        gen, t, h = reached
        ratios.append(t_peer / t)
        print(f"  seed {s}: peer {t_peer:.3f} s to hypervolume {target:.4f}; ridelab {t:.3f} s "
              f"({gen} generations, {h:.4f}): {t_peer / t:.1f}×")
    if ratios:
        print(f"  median ratio {statistics.median(ratios):.1f}×")


if __name__ == "__main__":
    main()
