"""The FMU of `ridelab export` (docs/model.md §15) in FMPy: it validates, it reproduces a
ridelab trace's commands bit for bit when driven by the trace's measurements, and a closed
loop of FMPy's co-simulation with a plant of this file's own reproduces ridelab's loop with
the one sample of delay that a co-simulation master adds ([actuator] delay_samples = 1)."""

import csv
import ctypes
import os
import pathlib
import subprocess

import numpy as np
import pytest

import fmpy
from fmpy import extract, read_model_description, simulate_fmu
from fmpy import fmi2
from fmpy.fmi2 import FMU2Slave
from fmpy.logging import addLoggerProxy
from fmpy.validation import validate_fmu

ROOT = pathlib.Path(__file__).resolve().parents[3]
_KEEP_ALIVE = []

# Sensor noise and quantisation on every signal, so the inputs are what a rig measures.
SENSORS = """
[sensors]
noise = [1e-4, 2e-3, 1e-4, 2e-3]
quantization = [1e-5, 1e-4, 1e-5, 1e-4]
seed = 7
"""

CONTROLLERS = {
    "passive": '[controller]\nkind = "passive"\n',
    "smc": '[controller]\nkind = "smc"\nk = 0.8\nswitching = "sat"\nboundary_layer = 0.02\n'
    "[controller.nominal]\nsprung_mass = 2.6\n",
    "hosmc": '[controller]\nkind = "hosmc"\nk1 = 1.6\nk2 = 8.0\n',
    "skyhook": '[controller]\nkind = "skyhook"\nc_sky = 45.0\nc_ground = 5.0\n',
    "lqr": '[controller]\nkind = "lqr"\nq_travel = 2e4\n',
}

HALF_CAR = '[vehicle]\nmodel = "half_car"\n[road]\nkind = "bump"\nstart = 0.2\nspeed = 15.0\n'


def binary():
    env = os.environ.get("RIDELAB_BIN")
    if env:
        return pathlib.Path(env)
    for profile in ("release", "debug"):
        p = ROOT / "target" / profile / "ridelab"
        if p.exists():
            return p
    pytest.exit("no ridelab binary: build it (cargo build) or set RIDELAB_BIN", returncode=1)


def ridelab(*args):
    p = subprocess.run([str(binary()), *map(str, args)], capture_output=True, text=True)
    assert p.returncode == 0, f"ridelab {' '.join(map(str, args))}:\n{p.stderr}"
    return p


def read_trace(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {h: np.array([float(r[i]) for r in rows[1:]]) for i, h in enumerate(rows[0])}


def bits(x):
    return np.asarray(x, dtype=np.float64).view(np.uint64)


def exported(tmp_path, name, scenario_text):
    """(trace, fmu path, Ts) of a scenario: ridelab simulate and ridelab export."""
    scenario = tmp_path / f"{name}.toml"
    scenario.write_text(scenario_text)
    ridelab("simulate", scenario, "--out", tmp_path / "run")
    ridelab("export", scenario, "--out", tmp_path / "export")
    return read_trace(tmp_path / "run" / "trace.csv"), tmp_path / "export" / f"{name}.fmu"


QUARTER = [(kind, "[simulation]\nduration = 0.5\n" + SENSORS + text) for kind, text in CONTROLLERS.items()]
HALF = [
    ("half-" + kind, "[simulation]\nduration = 0.5\n" + HALF_CAR + SENSORS + text.replace("[controller.nominal]\nsprung_mass = 2.6\n", ""))
    for kind, text in CONTROLLERS.items()
]


@pytest.mark.parametrize("name, text", QUARTER + HALF, ids=[n for n, _ in QUARTER + HALF])
def test_fmpy_driven_by_the_trace_gives_its_commands_one_step_later(tmp_path, name, text):
    trace, fmu = exported(tmp_path, name, text)
    assert validate_fmu(str(fmu)) == [], "FMPy's validator finds nothing"
    md = read_model_description(str(fmu))
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    half = name.startswith("half-")
    assert inputs == (
        ["zbf_meas", "zbf_dot_meas", "zf_meas", "zf_dot_meas", "zbr_meas", "zbr_dot_meas", "zr_meas", "zr_dot_meas"]
        if half
        else ["ys_meas", "ys_dot_meas", "yus_meas", "yus_dot_meas"]
    )
    assert outputs == (["u_front", "u_rear"] if half else ["u"])
    ts = float(md.defaultExperiment.stepSize)
    t = trace["t"]
    signals = np.zeros(len(t), dtype=[("time", np.float64)] + [(n, np.float64) for n in inputs])
    signals["time"] = t
    for n in inputs:
        signals[n] = trace[n]
    result = simulate_fmu(
        str(fmu), start_time=0.0, stop_time=t[-1], output_interval=ts, input=signals, output=outputs
    )
    assert len(result) == len(t) + 1 or len(result) == len(t)
    commands = ["u_cmd_front", "u_cmd_rear"] if half else ["u_cmd"]
    for out, column in zip(outputs, commands):
        got = result[out]
        # at t_0 nothing has run; at t_{k+1} the command c_k of the inputs of t_k
        assert got[0] == 0.0
        n = len(t) - 1
        assert np.array_equal(bits(got[1 : n + 1]), bits(trace[column][:n])), out
        assert np.any(trace[column][:n] != 0.0) or name.endswith("passive")


def started(fmu, unzipdir, callbacks=None):
    """(model description, value references by name, an FMU2Slave in step mode at t = 0)."""
    md = read_model_description(str(fmu))
    slave = FMU2Slave(
        guid=md.guid,
        unzipDirectory=extract(str(fmu), unzipdir=unzipdir),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="controller",
    )
    slave.instantiate(callbacks=callbacks)
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    return md, {v.name: v.valueReference for v in md.modelVariables}, slave


def expm(m):
    """e^M by scaling and squaring with a degree-24 Taylor series (relative error near
    the rounding of the products for ||M|| <= 0.5 after scaling)."""
    norm = np.abs(m).sum(axis=1).max()
    s = max(0, int(np.ceil(np.log2(norm / 0.5)))) if norm > 0.5 else 0
    a = m / 2.0**s
    term = np.eye(len(m))
    total = term.copy()
    for j in range(1, 25):
        term = term @ a / j
        total = total + term
    for _ in range(s):
        total = total @ total
    return total


def quarter_car_step(ts, omega):
    """The exact zero-order-hold step of the quarter car (docs/model.md §1, the paper's
    parameters, flat road) driven by u (held) and d(t) = sin(omega·t) (exact, through the
    harmonic oscillator w = [sin, cos]): z = [x (4), w (2)], z_{k+1} = Φ z_k + Γ u_k."""
    ms, mus, ks, bs, kt, bt = 2.45, 1.0, 900.0, 7.5, 2500.0, 5.0
    a = np.zeros((7, 7))
    a[0, 1] = 1.0
    a[1, :4] = [-ks / ms, -bs / ms, ks / ms, bs / ms]
    a[2, 3] = 1.0
    a[3, :4] = [ks / mus, bs / mus, -(ks + kt) / mus, -(bs + bt) / mus]
    # the force u + d pushes the body up and the wheel down; d = w[0]
    a[1, 4] = 1.0 / ms
    a[3, 4] = -1.0 / mus
    a[4, 5] = omega
    a[5, 4] = -omega
    # the held command as a 7th state with zero rate
    a[1, 6] = 1.0 / ms
    a[3, 6] = -1.0 / mus
    e = expm(a * ts)
    return e[:6, :6], e[:6, 6]


# Relative to each signal's largest value. Both plants are exact discretisations and differ
# by rounding only: observed at most 4.2e-13 for skyhook, lqr and smc (sat), 2.4e-11 for
# hosmc (whose sign(σ) passes small differences on); the tolerances are about 10 times that.
CLOSED_LOOP_TOLERANCE = {"skyhook": 5e-12, "lqr": 5e-12, "smc": 5e-12, "hosmc": 3e-10}


@pytest.mark.parametrize("kind", ["skyhook", "lqr", "hosmc", "smc"])
def test_a_python_closed_loop_with_the_fmu_is_ridelab_with_one_sample_of_delay(tmp_path, kind):
    text = "[road]\nkind = \"flat\"\n[simulation]\nduration = 1.0\n" + CONTROLLERS[kind]
    _, fmu = exported(tmp_path, kind, text)
    # ridelab's loop with the delay of a Jacobi master
    ridelab("simulate", tmp_path / f"{kind}.toml", "--set", "actuator.delay_samples=1", "--out", tmp_path / "delayed")
    ref = read_trace(tmp_path / "delayed" / "trace.csv")
    md, vr, slave = started(fmu, tmp_path / "unzipped")
    ts = float(md.defaultExperiment.stepSize)
    phi, gamma = quarter_car_step(ts, 2.0 * np.pi * 1.0)
    meas = [vr[n] for n in ("ys_meas", "ys_dot_meas", "yus_meas", "yus_dot_meas")]
    z = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1.0])  # at rest; w = [sin 0, cos 0]
    xs, us = [], []
    for k in range(len(ref["t"])):
        # Jacobi: the plant gets the output available at t_k (c_{k-1}), the FMU the
        # plant's outputs at t_k
        u = slave.getReal([vr["u"]])[0]
        slave.setReal(meas, list(z[:4]))
        slave.doStep(currentCommunicationPoint=k * ts, communicationStepSize=ts)
        xs.append(z[:4].copy())
        us.append(u)
        z = phi @ z + gamma * u
    slave.terminate()
    slave.freeInstance()
    xs, us = np.array(xs), np.array(us)
    # ridelab's u is the held command, here c_{k-1}: the same sequence
    scale = np.abs(ref["u"]).max()
    assert scale > 0.0
    tol = CLOSED_LOOP_TOLERANCE[kind]
    assert np.abs(us - ref["u"]).max() <= tol * scale, np.abs(us - ref["u"]).max() / scale
    for i, name in enumerate(["ys", "ys_dot", "yus", "yus_dot"]):
        err = np.abs(xs[:, i] - ref[name]).max() / np.abs(ref[name]).max()
        assert err <= tol, f"{name}: {err:.3e}"


def test_fmu_state_can_be_saved_and_restored(tmp_path):
    _, fmu = exported(tmp_path, "hosmc", "[simulation]\nduration = 1.0\n" + CONTROLLERS["hosmc"])
    md, vr, slave = started(fmu, tmp_path / "u")
    meas = [vr[n] for n in ("ys_meas", "ys_dot_meas", "yus_meas", "yus_dot_meas")]

    def run(k0, n):
        out = []
        for k in range(k0, k0 + n):
            slave.setReal(meas, [-0.01 + 1e-4 * k, 0.02, 0.001, -0.03])
            slave.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
            out.append(slave.getReal([vr["u"]])[0])
        return out

    run(0, 5)
    state = slave.getFMUstate()
    first = run(5, 20)
    slave.setFMUstate(state)
    again = run(5, 20)
    # the super-twisting integral is part of a serialised state
    assert md.coSimulation.canSerializeFMUstate
    saved = slave.serializeFMUstate(state)
    slave.freeFMUstate(state)
    assert np.array_equal(bits(first), bits(again))
    state = slave.deSerializeFMUstate(saved)
    slave.setFMUstate(state)
    slave.freeFMUstate(state)
    assert np.array_equal(bits(run(5, 20)), bits(first))
    # the integral state moved the command (super-twisting: v changes every step)
    assert len(set(first)) > 1
    # a gain is tunable while stepping and the command follows (the integral state
    # carries over: crates/ridelab-ffi's integral_states_carry_over_to_a_rebuilt_controller)
    assert next(v for v in md.modelVariables if v.name == "k1").variability == "tunable"
    at = slave.getFMUstate()
    same_gain = run(25, 1)
    slave.setFMUstate(at)
    slave.setReal([vr["k1"]], [2.0])
    new_gain = run(25, 1)
    slave.freeFMUstate(at)
    assert new_gain != same_gain
    # a fixed parameter cannot change while stepping; a communication point off the grid
    # is refused
    with pytest.raises(Exception):
        slave.setReal([vr["sample_time"]], [2e-3])
    with pytest.raises(Exception):
        slave.doStep(currentCommunicationPoint=0.5, communicationStepSize=1e-3)
    with pytest.raises(Exception):
        slave.doStep(currentCommunicationPoint=26e-3, communicationStepSize=1.5e-3)
    slave.terminate()
    slave.freeInstance()


def test_unsupported_functions_return_an_error_with_a_logged_message(tmp_path):
    _, fmu = exported(tmp_path, "skyhook", "[simulation]\nduration = 1.0\n" + CONTROLLERS["skyhook"])
    messages = []

    def logger(component, instance, status, category, message):
        messages.append((status, message.decode()))

    # FMPy's own callbacks with this logger behind its proxy (which formats the message)
    callbacks = fmi2.fmi2CallbackFunctions()
    callbacks.logger = fmi2.fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2.fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
    callbacks.freeMemory = fmi2.fmi2CallbackFreeMemoryTYPE(fmpy.free)
    addLoggerProxy(ctypes.byref(callbacks))
    # FMPy's proxy keeps the Python logger in a global of its own, used by every FMU after
    # this one: the logger must outlive the test
    _KEEP_ALIVE.append((callbacks, logger))

    md, vr, slave = started(fmu, tmp_path / "u", callbacks)
    with pytest.raises(Exception):
        slave.getDirectionalDerivative([0], [1], [1.0])
    assert messages and messages[-1][0] == 3 and "fmi2GetDirectionalDerivative is not supported" in messages[-1][1]
    # a tunable gain changes between steps, and the command follows
    slave.setReal([vr["ys_dot_meas"]], [0.5])
    slave.doStep(0.0, 1e-3)
    before = slave.getReal([vr["u"]])[0]
    slave.setReal([vr["c_sky"]], [90.0])
    slave.doStep(1e-3, 1e-3)
    assert before == -45.0 * 0.5 and slave.getReal([vr["u"]])[0] == -90.0 * 0.5
    with pytest.raises(Exception):
        slave.setReal([vr["c_sky"]], [-1.0])
    assert "c_sky" in messages[-1][1]
    slave.terminate()
    slave.freeInstance()


@pytest.mark.parametrize("kind", ["lqr", "smc", "hosmc"])
def test_a_serialised_state_replays_the_same_commands(tmp_path, kind):
    _, fmu = exported(tmp_path, kind, "[simulation]\nduration = 1.0\n" + CONTROLLERS[kind])
    md, vr, slave = started(fmu, tmp_path / "u")
    assert md.coSimulation.canSerializeFMUstate
    meas = [vr[n] for n in ("ys_meas", "ys_dot_meas", "yus_meas", "yus_dot_meas")]
    tunable = next(v.name for v in md.modelVariables if v.variability == "tunable")

    def run(k0, n):
        out = []
        for k in range(k0, k0 + n):
            slave.setReal(meas, [0.003 * np.sin(k), -0.02, 0.001 * k, 0.04])
            slave.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
            out.append(slave.getReal([vr["u"]])[0])
        return out

    run(0, 3)
    # a tuned gain is part of the state
    slave.setReal([vr[tunable]], [1.5 * slave.getReal([vr[tunable]])[0]])
    saved = slave.serializeFMUstate(slave.getFMUstate())
    first = run(3, 10)
    state = slave.deSerializeFMUstate(saved)
    slave.setFMUstate(state)
    again = run(3, 10)
    assert np.array_equal(bits(first), bits(again))
    slave.freeFMUstate(state)
    with pytest.raises(Exception):
        slave.deSerializeFMUstate(saved[:-8])
    slave.terminate()
    slave.freeInstance()
