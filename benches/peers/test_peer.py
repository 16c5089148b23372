"""The peer's objectives equal ridelab's on the paper scenario.

The peer (peer_tune.py) and ridelab discretise the same plant exactly but compute the
matrix exponentials differently (scipy's Padé approximant; ridelab's scaled and squared
Taylor series), so they agree to rounding, not bit for bit: on the paper's gains
(k1 = 1.43, k2 = 9.69) the largest relative difference of psi1, psi2, psi4, psi5 is
1.7e-13 (psi1, a sum of 10 001 magnitudes), and psi3, a count, is equal. The test
allows 1e-9 relative and an equal psi3. (Gains far out in the box make the sampled loop
chatter, and there the two drift apart like any two roundings of a chaotic sequence:
k1 = 9, k2 = 2 differs by 1.4e-4 in psi2; such gains are not tested.)
"""

import pathlib
import sys

import numpy as np
import pytest

pytest.importorskip("numba")
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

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
