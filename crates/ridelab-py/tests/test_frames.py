"""Labelled tables (issue 25 item 8): robustness as (controller, sample) × column with
units, frequency as (controller, frequency) × gain, each the same numbers as the dicts."""

import numpy as np
import pytest

import ridelab
from conftest import SCENARIOS, same_bits

pd = pytest.importorskip("pandas")


def test_robustness_to_pandas_is_indexed_by_controller_and_sample_with_units():
    s = ridelab.Scenario.from_toml(SCENARIOS / "quanser-rig-uncertain.toml").replace(
        {"simulation.duration": 0.5, "road.start": 0.1}
    )
    r = ridelab.robustness(s, range(2, 5), controllers=["passive", "hosmc"], threads=1)
    df = r.to_pandas()
    assert df.index.names == ["controller", "sample"]
    assert list(df.index) == [(k, i) for i in range(2, 5) for k in ("passive", "hosmc")]
    flat = r.samples
    for c in df.columns:
        assert same_bits(df[c].to_numpy(dtype=float), np.asarray(flat[c], dtype=float)), c
    units = df.attrs["units"]
    assert units["rci"] == "m/s^2" and units["rhi"] == "N" and units["diverged"] == "-"
    assert units["vehicle.sprung_mass"] == "kg"
    assert df.loc[("hosmc", 3), "rci"] == flat["rci"][3]


def test_frequency_to_pandas_is_indexed_by_controller_and_frequency():
    s = ridelab.Scenario.paper().replace({"frequency.points": 4})
    f = ridelab.frequency(s, controllers=["passive", "smc"], threads=1)
    assert isinstance(f, ridelab.FrequencyResult) and list(f) == ["passive", "smc"]
    df = f.to_pandas()
    assert df.index.names == ["controller", "frequency_hz"]
    for k, cols in f.items():
        part = df.loc[k]
        assert same_bits(part.index.to_numpy(), cols["frequency_hz"])
        for c, v in cols.items():
            if c != "frequency_hz":
                assert same_bits(part[c].to_numpy(), v), (k, c)
    # the exact magnitudes are the passive car's only
    assert df.loc["smc"].filter(like="_exact").isna().all().all()
