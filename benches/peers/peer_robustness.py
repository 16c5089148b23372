"""The robustness peer a Python user would write: numpy/scipy per plant, a numba loop.

The Monte Carlo of ``ridelab robustness scenarios/quanser-rig-uncertain.toml
--controllers hosmc`` (docs/model.md §11): the paper scenario (§1, §2: the quarter car,
the default bump, the 1 N 1 Hz disturbance, Ts = 1 ms over 10 s) with the loop of the
Quanser rig (scenarios/quanser-rig.toml): a first-order actuator, τ = 5 ms, a fifth plant
state (§8.5), saturated at ±39 N (§8.1) and one sample late (§8.3); encoders of 0.94 mm
on both positions whose backward differences are the velocities (§9); the super-twisting
controller with equivalent control (§4) on its NOMINAL model, the undrawn paper vehicle
(§11), while each sample's plant has a drawn sprung mass (uniform on [1.96, 2.94] kg) and
suspension stiffness (uniform on [810, 990] N/m). Every indicator comes from the true
state (§9), all of samples.csv's: rci, rhi, cei, ci, psi1 … psi5 and the maxima and
travel of §5, and aw_rms, vdv, mtvv, crest_factor of the ISO 2631-1 weighted acceleration
(§10).

Per plant, as a Python user would: A, b and the input channels of the drawn plant with
the lag state, augmented by the 8 states of the Wk filter (§10, the realisation of
crates/ridelab-model/src/iso2631.rs, ported here) driven by the continuous sprung
acceleration — 13 states; Φ, Γ and the forcing w_k of the bump and the sine disturbance
read off Van Loan's block exponentials (§3, scipy's ``expm``, three 39 × 39 per plant),
as peer_tune.py does: w_k = G·C[k], with G (13 × 7) the plant's forcing columns (the
J0, Jc, Js applied to the input channels) and C[k] the plant-independent coefficients of
the inputs' constant, cos and sin parts at t_k. The loop forms w_k from them as it goes
(a table of the w_k of 1000 plants would take 1 GB). The set-up runs plant after plant
in Python; then one numba call runs every plant's loop, ``prange`` over the plants (in
parallel on the numba threads).

The draws are numpy's (``default_rng(seed)``), not ridelab's generator (§9, §11): the
timing does not depend on them; ``indicators_for(ms, ks)`` gives the indicators of one
given plant, which test_peer.py compares with ridelab's samples.csv.

    pip install numpy scipy numba
    python benches/peers/peer_robustness.py [--samples 1000] [--threads 2] [--seed 1]
"""

import argparse
import math
import os
import time

# The set-up's matrix products are 39 × 39: BLAS threads gain nothing there, and on a
# busy 2-core machine they made it up to 30 times slower. One BLAS thread (set before
# numpy loads BLAS; a value already set is kept).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402
from numba import njit, prange  # noqa: E402

from peer_tune import van_loan  # noqa: E402  (the same Van Loan exponentials, §3)

# docs/model.md §1, §2, §4: the paper scenario (the nominal model is this vehicle, §11)
MS, MUS, KS, BS, KT, BT = 2.45, 1.0, 900.0, 7.5, 2500.0, 5.0
BUMP_H, BUMP_T0, BUMP_L = 0.02, 1.0, 0.25
DIST_A, DIST_F = 1.0, 1.0
ALPHA, K1, K2 = 10.0, 1.43, 9.69
TS, DURATION = 1e-3, 10.0
# docs/model.md §8, §9: scenarios/quanser-rig.toml
TAU, FORCE_LIMIT, DELAY = 0.005, 39.0, 1
QUANT = 0.00094  # on ys and yus; velocities are backward differences
# docs/model.md §11: scenarios/quanser-rig-uncertain.toml [uncertainty.vehicle]
MS_RANGE, KS_RANGE = (1.96, 2.94), (810.0, 990.0)

NX, NZ = 5, 8  # plant with the lag state; Wk filter
N = NX + NZ
G_ACC = 9.80665  # m/s², for max_tire_force_ratio (§5)
NW = max(1, round(1.0 / TS))  # the MTVV window (§10)
# every indicator of samples.csv, in its order (§5, §10)
NAMES = ("rci", "rhi", "cei", "ci", "psi1", "psi2", "psi3", "psi4", "psi5", "max_suspension_travel",
         "rms_suspension_travel", "max_tire_force_ratio", "max_abs_u", "max_abs_ys_ddot", "aw_rms", "vdv",
         "mtvv", "crest_factor")


def wk_filter():
    """A_w (8 × 8), b_w, c_w of ISO 2631-1's Wk (docs/model.md §10): the four second-order
    sections H_h → H_l → H_t → H_s in series, each in the scaled controllable canonical form
    of crates/ridelab-model/src/iso2631.rs (WkFilter::new, ported)."""
    tau = 2 * math.pi
    w1, w2, w3, w4, w5, w6 = (tau * f for f in (0.4, 100.0, 12.5, 12.5, 2.37, 3.35))
    q1 = q2 = 1 / math.sqrt(2)
    q4, q5, q6 = 0.63, 0.91, 0.91
    # (ω, Q, [n0, n1, n2]) of H(s) = (n2 s² + n1 s + n0) / (s² + (ω/Q) s + ω²)
    sections = ((w1, q1, (0.0, 0.0, 1.0)), (w2, q2, (w2 * w2, 0.0, 0.0)),
                (w4, q4, (w4 * w4, w4 * w4 / w3, 0.0)), (w6, q6, (w5 * w5, w5 / q5, 1.0)))
    A, b = np.zeros((NZ, NZ)), np.zeros(NZ)
    row, feed = np.zeros(NZ), 1.0  # the next section's input: row·z + feed·a
    for i, (w, q, (n0, n1, n2)) in enumerate(sections):
        o = 2 * i
        A[o:o + 2, o:o + 2] = [[0.0, w], [-w, -w / q]]
        A[o + 1, :o] = row[:o]  # b_i = [0, 1]
        b[o + 1] = feed
        c = ((n0 - n2 * w * w) / w, n1 - n2 * w / q)
        row = row * n2 if n2 != 0.0 else np.zeros(NZ)
        row[o], row[o + 1] = c
        feed *= n2
    assert feed == 0.0  # strictly proper: a_w = c_w·z
    return A, b, row


WK = wk_filter()


def augmented(ms, ks):
    """The drawn plant (§1) with the lag state f_a (§8.5) and the Wk filter on its continuous
    sprung acceleration (§10): A (13 × 13), the command's column b, the road's channels
    e_y, e_v (per m, per m/s of y0, ẏ0) and the disturbance's e_d (per N of d)."""
    Af, bf, _ = WK
    A = np.zeros((N, N))
    A[:4, :4] = [[0.0, 1.0, 0.0, 0.0],
                 [-ks / ms, -BS / ms, ks / ms, BS / ms],
                 [0.0, 0.0, 0.0, 1.0],
                 [ks / MUS, BS / MUS, -(ks + KT) / MUS, -(BS + BT) / MUS]]
    force = np.array([0.0, 1.0 / ms, 0.0, -1.0 / MUS])
    A[:4, 4] = force  # the lag's force drives the masses
    A[4, 4] = -1.0 / TAU
    # ÿs = [−bs(x2 − x4) − ks(x1 − x3) + f_a + d] / ms drives the filter
    acc = np.array([-ks / ms, -BS / ms, ks / ms, BS / ms, 1.0 / ms])
    A[NX:, :NX] = np.outer(bf, acc)
    A[NX:, NX:] = Af
    b = np.zeros(N)
    b[4] = 1.0 / TAU
    e_y, e_v, e_d = np.zeros(N), np.zeros(N), np.zeros(N)
    e_y[3], e_v[3] = KT / MUS, BT / MUS
    e_d[:4] = force  # the disturbance adds to the force directly
    e_d[NX:] = bf / ms
    return A, b, e_y, e_v, e_d


WB, WD = 2 * math.pi / BUMP_L, 2 * math.pi * DIST_F
KB0, KB1 = round(BUMP_T0 / TS), round((BUMP_T0 + BUMP_L) / TS)  # the bump's samples


def inputs():
    """What every plant shares: n, the input coefficients C (n−1 × 7) of the forcing
    columns, d(t_k) and y0(t_k) (n each)."""
    n = int(round(DURATION / TS)) + 1
    t = np.arange(n) * TS  # t_k = k·Ts, a product (§3)
    kb0, kb1 = KB0, KB1
    for k, edge in ((kb0, BUMP_T0), (kb1, BUMP_T0 + BUMP_L)):
        if abs(k * TS - edge) > 1e-9 * TS:
            raise ValueError("this peer needs the bump's ends on sample instants")
    C = np.zeros((n - 1, 7))
    # d(t_k + s) = a·sin(ωd t_k)·cos(ωd s) + a·cos(ωd t_k)·sin(ωd s)
    C[:, 0] = DIST_A * np.sin(WD * t[:-1])
    C[:, 1] = DIST_A * np.cos(WD * t[:-1])
    # on the bump: y0 = h/2 − h/2·cos(ωb(p + s)), ẏ0 = h/2·ωb·sin(ωb(p + s)), p = t_k − t0
    h2 = 0.5 * BUMP_H
    p = WB * (t[kb0:kb1] - BUMP_T0)
    cp, sp = np.cos(p), np.sin(p)
    C[kb0:kb1, 2] = h2                # constant part of y0, through J0·e_y
    C[kb0:kb1, 3] = -h2 * cp          # cos parts: y0 through Jc·e_y, ẏ0 through Jc·e_v
    C[kb0:kb1, 4] = h2 * WB * sp
    C[kb0:kb1, 5] = h2 * sp           # sin parts: through Js·e_y, Js·e_v
    C[kb0:kb1, 6] = h2 * WB * cp
    d = DIST_A * np.sin(WD * t)
    y0 = np.zeros(n)
    y0[kb0:kb1] = h2 * (1.0 - np.cos(WB * (t[kb0:kb1] - BUMP_T0)))  # 0 from t0 + L on (§2)
    return n, C, d, y0


def discretise(ms, ks):
    """Φ (13 × 13), Γ (13) and the forcing columns G (13 × 7) of one plant: w_k = G·C[k]."""
    A, b, e_y, e_v, e_d = augmented(ms, ks)
    Phi, J0 = van_loan(A, TS)
    _, Jcb, Jsb = van_loan(A, TS, WB)
    _, Jcd, Jsd = van_loan(A, TS, WD)
    G = np.column_stack([Jcd @ e_d, Jsd @ e_d, J0 @ e_y, Jcb @ e_y, Jcb @ e_v, Jsb @ e_y, Jsb @ e_v])
    return Phi, J0 @ b, G


def discretise_all(ms, ks):
    """Φ (plants × 13 × 13), Γ (plants × 13) and G (plants × 13 × 7) of the plants
    (ms[i], ks[i]), one after the other (scipy's expm, three per plant)."""
    P = len(ms)
    Phi, Gam, G = np.empty((P, N, N)), np.empty((P, N)), np.empty((P, N, 7))
    for i in range(P):
        Phi[i], Gam[i], G[i] = discretise(ms[i], ks[i])
    return Phi, Gam, G


@njit(cache=True)
def round_half_away(z):
    """Rounding half away from zero (docs/model.md §9)."""
    r = math.trunc(z)
    if abs(z - r) >= 0.5:
        r += math.copysign(1.0, z)
    return r


@njit(cache=True)
def run(Phi, Gam, G, C, d, y0, cw, ms, ks, out):
    """One closed-loop run of the drawn plant (ms, ks): its indicators into ``out``."""
    n = d.shape[0]
    x = np.zeros(N)
    y = np.empty(N)
    ring = np.zeros(max(DELAY, 1))  # the delay line of §8.3
    head = 0
    inv_ms = 1.0 / ms
    kt_dt = K2 * TS
    v = 0.0
    pm1 = pm3 = 0.0
    us = np.empty(n)  # ū_k, ÿs_k, a_w(t_k)²: for psi4, psi5 and mtvv
    accs = np.empty(n)
    aw2s = np.empty(n)
    u_prev = acc_prev = 0.0
    s_acc2 = s_tire2 = s_u2 = s_ud2 = psi1 = s_trav2 = 0.0
    max_trav = max_u = max_acc = max_tire = 0.0
    s_aw2 = s_aw4 = max_aw = 0.0
    crossings = 0
    for k in range(n):
        # §9: encoders on ys and yus, backward differences for the velocities
        m1 = QUANT * round_half_away(x[0] / QUANT)
        m3 = QUANT * round_half_away(x[2] / QUANT)
        if k == 0:
            m2 = m4 = 0.0
        else:
            m2 = (m1 - pm1) / TS
            m4 = (m3 - pm3) / TS
        pm1, pm3 = m1, m3
        # §4: super-twisting with equivalent control on the nominal model (§11)
        sigma = ALPHA * (0.0 - m1) + (0.0 - m2)
        equivalent = MS * (ALPHA * (0.0 - m2)) + (BS * (m2 - m4) + KS * (m1 - m3))
        s = 1.0 if sigma > 0.0 else (-1.0 if sigma < 0.0 else 0.0)
        c = equivalent + (math.sqrt(abs(sigma)) * (MS * K1 * s) - MS * v)
        v = v - s * kt_dt
        # §8.1, §8.3: saturation, then the delay (ū_k = r_{k−D}, 0 before)
        r = min(max(c, -FORCE_LIMIT), FORCE_LIMIT)
        if DELAY == 0:
            u = r
        else:
            u = ring[head]
            ring[head] = r
            head = (head + 1) % DELAY
        # §5, §8: indicators of the true state; the force acting now is f_a(t_k) = x5
        acc = (-(BS * (x[1] - x[3]) + ks * (x[0] - x[2])) + x[4] + d[k]) * inv_ms
        us[k], accs[k] = u, acc
        s_acc2 += acc * acc
        max_acc = max(max_acc, abs(acc))
        tire = KT * (x[2] - y0[k])
        s_tire2 += tire * tire
        max_tire = max(max_tire, abs(tire))
        s_u2 += u * u
        if k > 0:
            ud = (u - u_prev) / TS
            s_ud2 += ud * ud
            if acc * acc_prev < 0.0:
                crossings += 1
        u_prev, acc_prev = u, acc
        psi1 += abs(0.0 - x[0])
        trav = x[0] - x[2]
        s_trav2 += trav * trav
        max_trav = max(max_trav, abs(trav))
        max_u = max(max_u, abs(u))
        # §10: a_w = c_w·z from the filter's states
        aw = 0.0
        for j in range(NZ):
            aw += cw[j] * x[NX + j]
        aw2 = aw * aw
        aw2s[k] = aw2
        s_aw2 += aw2
        s_aw4 += aw2 * aw2
        max_aw = max(max_aw, abs(aw))
        # §3: x_{k+1} = Φ·x_k + Γ·ū_k + w_k; the plant's rows do not read the filter
        if k + 1 < n:
            bump = KB0 <= k < KB1
            for i in range(N):
                acc_i = G[i, 0] * C[k, 0] + G[i, 1] * C[k, 1]  # w_k: the disturbance,
                if bump:  # and the bump on [t0, t0 + L)
                    for col in range(2, 7):
                        acc_i += G[i, col] * C[k, col]
                for j in range(NX if i < NX else N):
                    acc_i += Phi[i, j] * x[j]
                y[i] = acc_i + Gam[i] * u
            x[:] = y
    # psi4, psi5: mean(|z_k − mean(|z|)|) (§5), a second pass
    mu = ma = 0.0
    for k in range(n):
        mu += abs(us[k])
        ma += abs(accs[k])
    mu /= n
    ma /= n
    dev_u = dev_a = 0.0
    for k in range(n):
        dev_u += abs(us[k] - mu)
        dev_a += abs(accs[k] - ma)
    # mtvv: the largest 1 s running mean of a_w² (§10), a running sum
    if n < NW:
        max_win = s_aw2 * NW / n
    else:
        win = 0.0
        for k in range(NW):
            win += aw2s[k]
        max_win = win
        for k in range(NW, n):
            win += aw2s[k] - aw2s[k - NW]
            max_win = max(max_win, win)
    out[0] = math.sqrt(s_acc2 / n)
    out[1] = math.sqrt(s_tire2 / n)
    out[2] = math.sqrt(s_u2 / n)
    out[3] = math.sqrt(s_ud2 / n)
    out[4] = psi1
    out[5] = out[3]  # psi2 is ci
    out[6] = crossings
    out[7] = dev_u / n
    out[8] = dev_a / n
    out[9] = max_trav
    out[10] = math.sqrt(s_trav2 / n)
    out[11] = max_tire / ((ms + MUS) * G_ACC)
    out[12] = max_u
    out[13] = max_acc
    aw_rms = math.sqrt(s_aw2 / n)
    out[14] = aw_rms
    out[15] = (TS * s_aw4) ** 0.25
    out[16] = math.sqrt(max_win / NW)
    out[17] = max_aw / aw_rms if aw_rms > 0.0 else 0.0


@njit(cache=True, parallel=True)
def plants(Phi, Gam, G, C, d, y0, cw, ms, ks):
    """The indicators of every plant (rows), plants in parallel."""
    F = np.empty((ms.shape[0], len(NAMES)))
    for i in prange(ms.shape[0]):
        run(Phi[i], Gam[i], G[i], C, d, y0, cw, ms[i], ks[i], F[i])
    return F


def monte_carlo(ms, ks, shared):
    """The indicators (plants × len(NAMES)) of the plants (ms[i], ks[i])."""
    n, C, d, y0 = shared
    return plants(*discretise_all(ms, ks), C, d, y0, WK[2], ms, ks)


def indicators_for(sprung_mass, suspension_stiffness, shared=None):
    """The peer's indicators of one plant, as a dict named as in ridelab's samples.csv."""
    shared = shared or inputs()
    F = monte_carlo(np.array([float(sprung_mass)]), np.array([float(suspension_stiffness)]), shared)[0]
    return dict(zip(NAMES, F))


def draws(samples, seed):
    """numpy's draws of (ms, ks), uniform as [uncertainty.vehicle] says (not ridelab's bits)."""
    rng = np.random.default_rng(seed)
    return rng.uniform(*MS_RANGE, samples), rng.uniform(*KS_RANGE, samples)


def warm_up(shared):
    """Compile the numba functions (cached on disk after the first run)."""
    monte_carlo(np.array([MS, 2.0]), np.array([KS, 850.0]), shared)


def timed(samples, seed):
    """The whole Monte Carlo after warm_up: (wall time in s, indicators)."""
    t0 = time.perf_counter()
    shared = inputs()
    ms, ks = draws(samples, seed)
    F = monte_carlo(ms, ks, shared)
    return time.perf_counter() - t0, F, shared[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--samples", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--threads", type=int, default=2, help="numba threads")
    a = ap.parse_args()
    import numba

    numba.set_num_threads(a.threads)
    warm_up(inputs())
    wall, F, n = timed(a.samples, a.seed)
    steps = a.samples * (n - 1)
    print(f"numpy/scipy expm + numba, {a.samples} plants × {n} samples, {a.threads} threads: {wall:.3f} s "
          f"(set-up and loop), {steps / wall:.3e} state updates/s")
    for name in ("rci", "aw_rms"):
        p5, p50, p95 = np.percentile(F[:, NAMES.index(name)], [5, 50, 95])
        print(f"  {name} p50 {p50:.4e} [p5 {p5:.4e}, p95 {p95:.4e}]")


if __name__ == "__main__":
    main()
