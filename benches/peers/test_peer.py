"""The peers' results equal ridelab's: peer_tune.py's objectives on the paper scenario,
peer_robustness.py's indicators on the plants of a robustness run.

The peer (peer_tune.py) and ridelab discretise the same plant exactly but compute the
matrix exponentials differently (scipy's Padé approximant; ridelab's scaled and squared
Taylor series), so they agree to rounding, not bit for bit: on the paper's gains
(k1 = 1.43, k2 = 9.69) the largest relative difference of psi1, psi2, psi4, psi5 is
1.7e-13 (psi1, a sum of 10 001 magnitudes), and psi3, a count, is equal. The test
allows 1e-9 relative and an equal psi3. (Gains far out in the box make the sampled loop
chatter, and there the two drift apart like any two roundings of a chaotic sequence:
k1 = 9, k2 = 2 differs by 1.4e-4 in psi2; such gains are not tested.)

The robustness peer (peer_robustness.py) is compared with the samples.csv of ``ridelab
robustness scenarios/quanser-rig-uncertain.toml --samples 3 --controllers hosmc`` (the
binary of $RIDELAB_BIN, else target/release or target/debug, as
crates/ridelab-py/tests/conftest.py finds it): each drawn plant (sprung mass, suspension
stiffness) is run by the peer and each of the 18 indicators of samples.csv must equal
ridelab's to 1e-9 relative, psi3 (a count) exactly. The bound is not loose for this loop: the
controller reads only encoder counts (positions quantised to 0.94 mm, velocities their
differences) and its integral moves by ±k2·Ts with their sign, so its commands are the
same numbers in both as long as no count differs; the states then differ only by the
exponentials' rounding (scipy's Padé against ridelab's Taylor series, no FMA in the
peer), which the stable plant does not amplify. Observed on the three plants: 3.2e-13
at most (aw_rms; vdv and mtvv 2.4e-13, crest_factor 2.0e-13, every other one 8.3e-14
at most), cei, ci (= psi2), psi3, psi4 and max_abs_u equal or within 1.4e-16. A count
flipped by that rounding (a position within ~1e-14 m of a half count) would change the
run altogether, not by 1e-9.
"""

import csv
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("numba")
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

import peer_robustness  # noqa: E402
import peer_tune  # noqa: E402

import ridelab  # noqa: E402

RTOL = 1e-9


@pytest.fixture(scope="module")
def data():
    return peer_tune.discretise()


@pytest.mark.parametrize("gains", [(1.43, 9.69), (3.047, 1.251), (0.5, 40.0)])
def test_objectives_equal_ridelab(data, gains):
    peer = peer_tune.population(np.array([gains]), *data)[0]
    ours = ridelab.evaluate(ridelab.Scenario.paper(), ["controller.k1", "controller.k2"], [gains])[0]
    assert peer[2] == ours[2], "psi3 (a count) is equal"
    rel = np.abs(peer - ours) / np.abs(ours)
    assert rel.max() <= RTOL, rel


def test_peer_scenario_is_ridelabs_paper_scenario():
    s = ridelab.Scenario.paper()
    d = s.to_dict()
    v = d["vehicle"]
    assert (v["sprung_mass"], v["unsprung_mass"], v["suspension_stiffness"], v["suspension_damping"],
            v["tire_stiffness"], v["tire_damping"]) == (peer_tune.MS, peer_tune.MUS, peer_tune.KS,
                                                         peer_tune.BS, peer_tune.KT, peer_tune.BT)
    assert (d["road"]["kind"], d["road"]["height"], d["road"]["start"], d["road"]["length"]) == (
        "bump", peer_tune.BUMP_H, peer_tune.BUMP_T0, peer_tune.BUMP_L)
    assert (d["disturbance"]["amplitude"], d["disturbance"]["frequency"]) == (peer_tune.DIST_A, peer_tune.DIST_F)
    assert (s.sample_time, s.duration, s.gains["alpha"]) == (peer_tune.TS, peer_tune.DURATION, peer_tune.ALPHA)
    assert ridelab.Evaluator(s, ["k1", "k2"]).bounds == list(peer_tune.BOUNDS)


def test_peer_tunes(data):
    res = peer_tune.tune(12, 3, 1, data)
    assert res.F.shape[1] == 5 and len(res.X) >= 1


ROOT = pathlib.Path(__file__).resolve().parents[2]


def _ridelab_bin():
    """The ridelab binary, found as crates/ridelab-py/tests/conftest.py finds it."""
    env = os.environ.get("RIDELAB_BIN")
    if env:
        return pathlib.Path(env)
    for profile in ("release", "debug"):
        p = ROOT / "target" / profile / "ridelab"
        if p.exists():
            return p
    pytest.fail("no ridelab binary: build it (cargo build) or set RIDELAB_BIN")


def test_robustness_indicators_equal_ridelab(tmp_path):
    out = tmp_path / "rob"
    p = subprocess.run([str(_ridelab_bin()), "robustness", str(ROOT / "scenarios" / "quanser-rig-uncertain.toml"),
                        "--samples", "3", "--controllers", "hosmc", "--out", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    with open(out / "samples.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 3
    assert list(rows[0])[4:-1] == list(peer_robustness.NAMES), "every indicator, in samples.csv's order"
    shared = peer_robustness.inputs()
    worst = 0.0
    for r in rows:
        assert r["controller"] == "hosmc" and r["diverged"] == "false"
        peer = peer_robustness.indicators_for(float(r["vehicle.sprung_mass"]),
                                              float(r["vehicle.suspension_stiffness"]), shared)
        assert peer["psi3"] == int(r["psi3"]), "psi3 (a count) is equal"
        for name, value in peer.items():
            ours = float(r[name])
            rel = abs(value - ours) / abs(ours)
            assert rel <= RTOL, (r["sample"], name, value, ours, rel)
            worst = max(worst, rel)
    print(f"largest relative difference: {worst:.2e}")


def test_robustness_peer_scenario_is_the_toml():
    tomllib = pytest.importorskip("tomllib")  # Python >= 3.11
    with open(ROOT / "scenarios" / "quanser-rig-uncertain.toml", "rb") as f:
        s = tomllib.load(f)
    pr = peer_robustness
    assert set(s) == {"actuator", "sensors", "uncertainty"}, "every other key at the paper's default"
    assert s["actuator"] == {"kind": "first_order", "time_constant": pr.TAU, "force_limit": pr.FORCE_LIMIT,
                             "delay_samples": pr.DELAY}
    assert s["sensors"] == {"quantization": [pr.QUANT, 0.0, pr.QUANT, 0.0], "velocity": "difference"}
    assert s["uncertainty"]["vehicle"] == {"sprung_mass": {"uniform": list(pr.MS_RANGE)},
                                           "suspension_stiffness": {"uniform": list(pr.KS_RANGE)}}
    # the paper scenario's defaults, as peer_tune.py has them (checked against ridelab above)
    assert (pr.MS, pr.MUS, pr.KS, pr.BS, pr.KT, pr.BT) == (peer_tune.MS, peer_tune.MUS, peer_tune.KS,
                                                           peer_tune.BS, peer_tune.KT, peer_tune.BT)
    assert (pr.BUMP_H, pr.BUMP_T0, pr.BUMP_L, pr.DIST_A, pr.DIST_F, pr.ALPHA, pr.TS, pr.DURATION) == (
        peer_tune.BUMP_H, peer_tune.BUMP_T0, peer_tune.BUMP_L, peer_tune.DIST_A, peer_tune.DIST_F,
        peer_tune.ALPHA, peer_tune.TS, peer_tune.DURATION)
    assert (pr.K1, pr.K2) == (1.43, 9.69)


def test_robustness_peer_wk_filter_matches_the_rational_form():
    """The ported realisation gives ISO 2631-1 Table 3's |Wk| (to 0.5 %: the table rounds)."""
    A, b, c = peer_robustness.WK
    for f, table in ((0.5, 0.418), (6.3, 1.054), (63.0, 0.186)):
        s = 2j * np.pi * f
        h = c @ np.linalg.solve(s * np.eye(8) - A, b)
        assert abs(abs(h) - table) <= 5e-3 * table, (f, abs(h))

