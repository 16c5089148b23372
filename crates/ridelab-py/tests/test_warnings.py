"""Warnings reach Python through its ``warnings`` module as ``ridelab.RidelabWarning``
(filterable), and stay in the results (issue 25 item 4)."""

import warnings

import pytest

import ridelab


def test_robustness_of_a_nominal_scenario_says_so():
    with pytest.warns(ridelab.RidelabWarning, match=r"^nominal_samples: .*every sample is the nominal plant"):
        ridelab.robustness(ridelab.Scenario.paper(), 2)


def test_a_wheel_that_leaves_the_road_is_a_warning_and_stays_in_the_indicators():
    s = ridelab.Scenario.paper().replace({"road.height": 0.2})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        run = ridelab.simulate(s)
    codes = [w["code"] for w in run.indicators["warnings"]]
    assert "wheel_leaves_road" in codes
    # each warning of the results once, in their order, with what to check
    emitted = [str(w.message).split(":", 1)[0] for w in caught if w.category is ridelab.RidelabWarning]
    assert emitted == codes
    assert all("(check: " in str(w.message) for w in caught)


def test_the_paper_scenario_runs_without_warnings_and_filters_apply():
    with warnings.catch_warnings():
        warnings.simplefilter("error", ridelab.RidelabWarning)
        ridelab.simulate(ridelab.Scenario.paper())
        s = ridelab.Scenario.paper().replace({"road.height": 0.2})
        with pytest.raises(ridelab.RidelabWarning):
            ridelab.simulate(s)
    assert issubclass(ridelab.RidelabWarning, UserWarning)


def test_tune_warns_about_the_scenario_before_it_runs():
    s = ridelab.Scenario.paper().replace({
        "vehicle.sprung_mass": 400.0,
        "vehicle.unsprung_mass": 40.0,
        "vehicle.suspension_stiffness": 20000.0,
        "vehicle.tire_stiffness": 180000.0,
        "vehicle.suspension_damping": 1500.0,
        "controller.kind": "skyhook",
        # the rig's gain written out (the defaults scale with the car, docs/model.md §12)
        "controller.c_sky": 60.0,
    })
    with pytest.warns(ridelab.RidelabWarning, match="^gains_for_another_car: "):
        ridelab.tune(s, "skyhook", pop=8, gen=1)
