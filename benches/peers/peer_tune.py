"""The peer a Python user would write: pymoo's NSGA-II driving a numba simulator.

The paper's tuning problem (docs/model.md §6) on the paper scenario (§2): the quarter car
of §1 with the default bump and the 1 N, 1 Hz disturbance, Ts = 1 ms over 10 s, the
super-twisting controller of §4 (α = 10 1/s, equivalent control, forward-Euler v), and
the fitness functions psi1 … psi5 of §5 as objectives over k1 ∈ [0, 10], k2 ∈ [0, 50].

The plant is discretised exactly as §3 describes: x_{k+1} = Φ·x_k + Γ·ū_k + w_k, where
Φ = e^{A·Ts}, Γ = J0·b, and w_k — the exact response to the road and the disturbance over
the interval — is a combination of J0 (constant inputs) and Jc, Js (the inputs' cos and
sin parts), read off Van Loan's block exponentials once. The bump's ends lie on sample
instants in the paper scenario, so no interval is split. A generation is one numba call
over the population (``prange``: candidates in parallel on the numba threads).

    pip install numpy scipy numba pymoo
    python benches/peers/peer_tune.py [--pop 100] [--gen 100] [--seed 1] [--threads 2]
"""

import argparse
import math
import time

import numpy as np
import scipy.linalg
from numba import njit, prange

# docs/model.md §1, §2, §4: the paper scenario
MS, MUS, KS, BS, KT, BT = 2.45, 1.0, 900.0, 7.5, 2500.0, 5.0
BUMP_H, BUMP_T0, BUMP_L = 0.02, 1.0, 0.25
DIST_A, DIST_F = 1.0, 1.0
ALPHA = 10.0
TS, DURATION = 1e-3, 10.0
BOUNDS = ((0.0, 10.0), (0.0, 50.0))


def plant():
    """A, b (force), e_y, e_v (road height and rate) of docs/model.md §1."""
    A = np.array([
        [0.0, 1.0, 0.0, 0.0],
        [-KS / MS, -BS / MS, KS / MS, BS / MS],
        [0.0, 0.0, 0.0, 1.0],
        [KS / MUS, BS / MUS, -(KS + KT) / MUS, -(BS + BT) / MUS],
    ])
    b = np.array([0.0, 1.0 / MS, 0.0, -1.0 / MUS])
    e_y = np.array([0.0, 0.0, 0.0, KT / MUS])
    e_v = np.array([0.0, 0.0, 0.0, BT / MUS])
    return A, b, e_y, e_v


def van_loan(A, h, omega=None):
    """(Φ, J0) or, with ω, (Φ, Jc, Js) over one interval h (docs/model.md §3)."""
    n = A.shape[0]
    I, Z = np.eye(n), np.zeros((n, n))
    if omega is None:
        M = np.block([[A, I, Z], [Z, Z, I], [Z, Z, Z]])
        E = scipy.linalg.expm(M * h)
        return E[:n, :n], E[:n, n:2 * n]
    M = np.block([[A, I, Z], [Z, Z, -omega * I], [Z, omega * I, Z]])
    E = scipy.linalg.expm(M * h)
    return E[:n, :n], E[:n, n:2 * n], -E[:n, 2 * n:]


def discretise():
    """Φ, Γ, the w_k (n−1 × 4) and d(t_k) (n) of the paper scenario."""
    n = int(round(DURATION / TS)) + 1
    t = np.arange(n) * TS  # t_k = k·Ts, a product (§3)
    A, b, e_y, e_v = plant()
    wb, wd = 2 * math.pi / BUMP_L, 2 * math.pi * DIST_F
    Phi, J0 = van_loan(A, TS)
    _, Jcb, Jsb = van_loan(A, TS, wb)
    _, Jcd, Jsd = van_loan(A, TS, wd)
    Gam = J0 @ b
    kb0 = round(BUMP_T0 / TS)
    kb1 = round((BUMP_T0 + BUMP_L) / TS)
    for k, edge in ((kb0, BUMP_T0), (kb1, BUMP_T0 + BUMP_L)):
        if abs(k * TS - edge) > 1e-9 * TS:
            raise ValueError("this peer needs the bump's ends on sample instants")
    W = np.empty((n - 1, 4))
    h2 = 0.5 * BUMP_H
    for k in range(n - 1):
        # d(t_k + s) = a·sin(ωd t_k)·cos(ωd s) + a·cos(ωd t_k)·sin(ωd s), through b
        w = b * (DIST_A * math.sin(wd * t[k])) @ Jcd.T + b * (DIST_A * math.cos(wd * t[k])) @ Jsd.T
        if kb0 <= k < kb1:
            # y0 = h/2 − h/2·cos(ωb(p + s)), ẏ0 = h/2·ωb·sin(ωb(p + s)), p = t_k − t0
            p = wb * (t[k] - BUMP_T0)
            cp, sp = math.cos(p), math.sin(p)
            const = e_y * h2
            cos_part = e_y * (-h2 * cp) + e_v * (h2 * wb * sp)
            sin_part = e_y * (h2 * sp) + e_v * (h2 * wb * cp)
            w = w + J0 @ const + Jcb @ cos_part + Jsb @ sin_part
        W[k] = w
    d = DIST_A * np.sin(wd * t)
    return np.ascontiguousarray(Phi), np.ascontiguousarray(Gam), W, d


@njit(cache=True, fastmath=False)
def psi(Phi, Gam, W, d, k1, k2, out):
    """psi1 … psi5 (docs/model.md §5) of one run with gains k1, k2 into ``out``."""
    n = d.shape[0]
    u = np.empty(n)
    acc = np.empty(n)
    x1 = x2 = x3 = x4 = 0.0
    v = 0.0
    psi1 = 0.0
    ud2 = 0.0
    crossings = 0
    for k in range(n):
        sigma = ALPHA * (0.0 - x1) + (0.0 - x2)
        f = -(BS * (x2 - x4) + KS * (x1 - x3)) / MS
        phi = ALPHA * (0.0 - x2) + 0.0 - f
        s = 1.0 if sigma > 0.0 else (-1.0 if sigma < 0.0 else 0.0)
        uk = MS * phi + MS * k1 * math.sqrt(abs(sigma)) * s - MS * v
        v = v - k2 * s * TS
        u[k] = uk
        acc[k] = (-BS * (x2 - x4) - KS * (x1 - x3) + uk + d[k]) / MS
        psi1 += abs(0.0 - x1)
        if k > 0:
            r = (uk - u[k - 1]) / TS
            ud2 += r * r
            if acc[k] * acc[k - 1] < 0.0:
                crossings += 1
        if k + 1 < n:
            w = W[k]
            y1 = Phi[0, 0] * x1 + Phi[0, 1] * x2 + Phi[0, 2] * x3 + Phi[0, 3] * x4 + Gam[0] * uk + w[0]
            y2 = Phi[1, 0] * x1 + Phi[1, 1] * x2 + Phi[1, 2] * x3 + Phi[1, 3] * x4 + Gam[1] * uk + w[1]
            y3 = Phi[2, 0] * x1 + Phi[2, 1] * x2 + Phi[2, 2] * x3 + Phi[2, 3] * x4 + Gam[2] * uk + w[2]
            y4 = Phi[3, 0] * x1 + Phi[3, 1] * x2 + Phi[3, 2] * x3 + Phi[3, 3] * x4 + Gam[3] * uk + w[3]
            x1, x2, x3, x4 = y1, y2, y3, y4
    mu = 0.0
    ma = 0.0
    for k in range(n):
        mu += abs(u[k])
        ma += abs(acc[k])
    mu /= n
    ma /= n
    dev_u = 0.0
    dev_a = 0.0
    for k in range(n):
        dev_u += abs(u[k] - mu)
        dev_a += abs(acc[k] - ma)
    out[0] = psi1
    out[1] = math.sqrt(ud2 / n)
    out[2] = crossings
    out[3] = dev_u / n
    out[4] = dev_a / n


@njit(cache=True, parallel=True)
def population(X, Phi, Gam, W, d):
    """psi1 … psi5 of every row (k1, k2) of X, rows in parallel."""
    F = np.empty((X.shape[0], 5))
    for i in prange(X.shape[0]):
        psi(Phi, Gam, W, d, X[i, 0], X[i, 1], F[i])
    return F


def make_problem(data):
    from pymoo.core.problem import Problem

    class PaperTuning(Problem):
        def __init__(self):
            super().__init__(n_var=2, n_obj=5, xl=np.array([b[0] for b in BOUNDS]),
                             xu=np.array([b[1] for b in BOUNDS]))

        def _evaluate(self, X, out, *args, **kwargs):
            out["F"] = population(np.ascontiguousarray(X, dtype=float), *data)

    return PaperTuning()


def tune(pop, gen, seed, data):
    """NSGA-II (pymoo's defaults: SBX η 15, polynomial mutation η 20) for pop × gen."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.optimize import minimize

    return minimize(make_problem(data), NSGA2(pop_size=pop), ("n_gen", gen), seed=seed)


def warm_up(data):
    """Compile the numba functions (cached on disk after the first run)."""
    population(np.array([[1.43, 9.69], [3.0, 1.0]]), *data)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pop", type=int, default=100)
    ap.add_argument("--gen", type=int, default=100)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--threads", type=int, default=2, help="numba threads")
    a = ap.parse_args()
    import numba

    numba.set_num_threads(a.threads)
    data = discretise()
    warm_up(data)
    t0 = time.perf_counter()
    res = tune(a.pop, a.gen, a.seed, data)
    print(f"pymoo NSGA-II + numba, pop {a.pop} × {a.gen}: {time.perf_counter() - t0:.3f} s, "
          f"{len(res.X)} members; at the paper's gains psi = {population(np.array([[1.43, 9.69]]), *data)[0]}")


if __name__ == "__main__":
    main()
