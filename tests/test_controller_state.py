"""Controller FMU state: get/set, serialize/deserialize (also into a fresh process), corrupted
and foreign buffers. The controller runs alone, driven by a synthetic sensor signal.

Run as a script, this file is the worker of the fresh-process test:
    python tests/test_controller_state.py '<json: unzipdir, state_file, mode, t_start, t_end, h>'
"""

import ctypes
import json
import math
import os
import random
import subprocess
import sys

import numpy as np

H = 0.01
INPUTS = ["y_e", "dy_e", "theta", "omega_z1", "v", "y_cmd"]
# everything the controller computes: the command, the law's terms and the adaptive states
RECORD = ["delta_e", "S", "e", "y_ref", "dy_ref", "ddy_ref", "Y_hat", "u_c", "k_hat", "norm_W_ih", "norm_W_ho",
          "b_hat_1", "b_hat_2", "b_hat_3", "b_hat_4"]
ESTIMATES = ["k_hat", "norm_W_ih", "norm_W_ho", "b_hat_1", "b_hat_2", "b_hat_3", "b_hat_4"]


TAU_REF = 5.0  # the controller's default prefilter time constant


def reference(t, y0=0.0, y1=50.0):
    """The critically damped prefilter's response to a step y0 -> y1 at t = 0 (value, rate)."""
    x = t / TAU_REF
    return y1 + (y0 - y1) * (1.0 + x) * math.exp(-x), (y1 - y0) * x / TAU_REF * math.exp(-x)


def sensors(t):
    """Synthetic measurements near the reference dive, the pitch near the path angle dy/v it asks (so
    that the law does not just saturate: with the retuned outer loop a level pitch pins delta_e),
    with a depth wobble, a pitch oscillation, a speed ripple and a command change at 7 s, so
    that the continuation after t = 5 s exercises every input."""
    y, dy = reference(t)
    return {
        "y_e": y + 0.4 * math.sin(1.3 * t),
        "dy_e": dy + 0.52 * math.cos(1.3 * t),
        "theta": dy / 30.0 + 0.12 * math.sin(0.6 * t),
        "omega_z1": 0.072 * math.cos(0.6 * t),
        "v": 30.0 + 0.5 * math.sin(0.25 * t),
        "y_cmd": 50.0 if t < 7.0 else 48.0,
    }


def comm_points(t_start, t_end, h):
    n = int(round((t_end - t_start) / h))
    assert abs(t_start + n * h - t_end) < 1e-9 * max(1.0, abs(t_end))
    return [t_start + i * h for i in range(n + 1)]


def run(c, t_start, t_end, h=H, record=True):
    """Fixed-step loop: before each step the inputs are set to sensors(t_i). Returns the
    recorded outputs (n+1, len(RECORD)) at t_start and after each step."""
    ts = comm_points(t_start, t_end, h)
    rows = [c.get(*RECORD)] if record else []
    for t, t_next in zip(ts[:-1], ts[1:]):
        c.set(**sensors(t))
        c.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
        if record:
            rows.append(c.get(*RECORD))
    return np.array(rows)


def worker_main():
    from fmpy import read_model_description

    from auv_fmu import Slave

    args = json.loads(sys.argv[1])
    md = read_model_description(args["unzipdir"], validate=False)
    c = Slave(args["unzipdir"], md, instance_name="restored", role="controller")
    if args["mode"] == "after_init":
        c.initialize()
    elif args["mode"] != "after_instantiate":
        raise SystemExit("unknown mode " + args["mode"])
    with open(args["state_file"], "rb") as f:
        data = f.read()
    state = c.fmu.deSerializeFMUstate(data)
    c.fmu.setFMUstate(state)
    c.fmu.freeFMUstate(state)
    restored = c.get(*RECORD)
    rows = run(c, args["t_start"], args["t_end"], args["h"])
    # json writes floats with repr(), which round-trips them exactly
    print(json.dumps({"restored": restored, "rows": rows.tolist()}))
    c.free()


if __name__ == "__main__":
    worker_main()
    sys.exit(0)

# ---------------------------------------------------------------------------
# the tests
# ---------------------------------------------------------------------------

import pytest  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.fmi2 import fmi2Error  # noqa: E402


def bits(a):
    return np.asarray(a, dtype=np.float64).tobytes()


def first_differences(a, b, n=3):
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape:
        return f"shapes {a.shape} vs {b.shape}"
    idx = np.argwhere(a != b)[:n]
    return [(int(i), RECORD[int(j)], float(a[i, j]), float(b[i, j])) for i, j in idx]


def changed(rows, names):
    j = [RECORD.index(n) for n in names]
    return np.max(np.abs(rows[-1, j] - rows[0, j]))


@pytest.fixture
def at_5s(new_controller):
    """An initialized controller driven to t = 5 s, its FMU state there and the uninterrupted run to 10 s."""
    c = new_controller()
    c.initialize()
    run(c, 0.0, 5.0, record=False)
    out5 = c.get(*RECORD)
    state = c.fmu.getFMUstate()
    first = run(c, 5.0, 10.0)
    assert bits(first[0]) == bits(out5)
    # the continuation changes the adaptive states, so that replaying them is a real test
    assert changed(first, ["norm_W_ho", "norm_W_ih", "b_hat_1"]) > 1e-6, "estimates frozen during 5..10 s"
    assert np.ptp(first[:, RECORD.index("delta_e")]) > 1e-3, "delta_e constant during 5..10 s"
    assert np.all(np.isfinite(first))
    return c, state, out5, first


def test_get_and_set_fmu_state_replays_bit_identically(at_5s):
    c, state, out5, first = at_5s
    c.fmu.setFMUstate(state)
    assert bits(c.get(*RECORD)) == bits(out5), "outputs right after setFMUstate differ from those at t = 5"
    second = run(c, 5.0, 10.0)
    assert bits(second) == bits(first), f"replay differs: {first_differences(first, second)}"
    # the state is not consumed by setFMUstate
    c.fmu.setFMUstate(state)
    third = run(c, 5.0, 10.0)
    assert bits(third) == bits(first), f"second replay differs: {first_differences(first, third)}"
    c.fmu.freeFMUstate(state)


def test_set_fmu_state_restores_time_and_inputs(at_5s):
    """After setFMUstate the instance is at t = 5 again (a step from 10 s is refused) and its
    inputs are those of t = 5."""
    c, state, out5, first = at_5s
    inputs_at_10 = c.get(*INPUTS)
    c.fmu.setFMUstate(state)
    with pytest.raises(FMICallException):
        c.fmu.doStep(currentCommunicationPoint=10.0, communicationStepSize=H)
    c.fmu.setFMUstate(state)  # leaves the error state
    assert c.get(*INPUTS) != inputs_at_10
    c.fmu.doStep(currentCommunicationPoint=5.0, communicationStepSize=H)


def test_get_fmu_state_twice_reuses_the_state_object(at_5s):
    """FMI 2.0: fmi2GetFMUstate with a non-NULL state overwrites that state."""
    c, state, out5, first = at_5s
    c.fmu.fmi2GetFMUstate(c.fmu.component, ctypes.byref(state))  # now holds t = 10
    out10 = c.get(*RECORD)
    c.fmu.setFMUstate(state)
    assert bits(c.get(*RECORD)) == bits(out10)
    c.fmu.doStep(currentCommunicationPoint=10.0, communicationStepSize=H)
    c.fmu.freeFMUstate(state)


def test_serialized_state_round_trips_in_process(at_5s, new_controller):
    c, state, out5, first = at_5s
    data = c.fmu.serializeFMUstate(state)
    assert isinstance(data, bytes) and len(data) > 0
    q = new_controller()
    q.initialize()
    restored = q.fmu.deSerializeFMUstate(data)
    q.fmu.setFMUstate(restored)
    q.fmu.freeFMUstate(restored)
    assert bits(q.get(*RECORD)) == bits(out5)
    second = run(q, 5.0, 10.0)
    assert bits(second) == bits(first), f"{first_differences(first, second)}"


def test_serialization_is_deterministic(at_5s):
    c, state, _, _ = at_5s
    assert c.fmu.serializeFMUstate(state) == c.fmu.serializeFMUstate(state)


def test_serialized_state_carries_the_parameters_and_the_network_size(new_controller):
    """A state of a controller with other parameters (hidden = 4, known_terms, other gains)
    restored into a default instance continues exactly like the original: the parameters and
    the weights of the smaller network are part of the state."""
    a = new_controller()
    a.fmu.setupExperiment(startTime=0.0)
    a.set(Gamma_ho=3.0, Gamma_ih=0.5, epsilon=0.2)
    a.fmu.setInteger([a.vr["hidden"]], [4])
    a.fmu.setBoolean([a.vr["known_terms"]], [True])
    a.fmu.enterInitializationMode()
    a.fmu.exitInitializationMode()
    run(a, 0.0, 5.0, record=False)
    data = a.fmu.serializeFMUstate(a.fmu.getFMUstate())
    expected = run(a, 5.0, 10.0)

    b = new_controller()
    b.initialize()
    s = b.fmu.deSerializeFMUstate(data)
    b.fmu.setFMUstate(s)
    b.fmu.freeFMUstate(s)
    assert b.fmu.getInteger([b.vr["hidden"]]) == [4]
    assert b.fmu.getBoolean([b.vr["known_terms"]]) == [True]
    assert b.get("Gamma_ho", "Gamma_ih", "epsilon") == [3.0, 0.5, 0.2]
    got = run(b, 5.0, 10.0)
    assert bits(got) == bits(expected), f"{first_differences(expected, got)}"

    # and the default instance's own continuation is a different one (the test is not vacuous)
    d = new_controller()
    d.initialize()
    run(d, 0.0, 5.0, record=False)
    assert bits(run(d, 5.0, 10.0)) != bits(expected)


@pytest.mark.parametrize("mode", ["after_instantiate", "after_init"])
def test_serialized_state_restored_in_a_fresh_process(at_5s, controller_dir, tmp_path, mode):
    """after_instantiate is fmpy's own pattern (simulate_fmu(fmu_state=...)): the new instance is
    only instantiated, then its state is set; after_init initializes it first."""
    c, state, out5, first = at_5s
    state_file = tmp_path / "state.bin"
    state_file.write_bytes(c.fmu.serializeFMUstate(state))
    args = {"unzipdir": controller_dir, "state_file": str(state_file), "mode": mode,
            "t_start": 5.0, "t_end": 10.0, "h": H}
    proc = subprocess.run([sys.executable, os.path.abspath(__file__), json.dumps(args)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, f"worker failed ({proc.returncode}):\n{proc.stdout[-2000:]}\n{proc.stderr[-4000:]}"
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert bits(result["restored"]) == bits(out5), (result["restored"], out5)
    rows = np.array(result["rows"])
    assert rows.shape == first.shape
    assert bits(rows) == bits(first), f"{first_differences(first, rows)}"


# ---------------------------------------------------------------------------
# Corrupted and foreign buffers
# ---------------------------------------------------------------------------


def corruptions(data):
    n = len(data)
    rng = random.Random(20240612)
    out = []
    positions = range(n) if n <= 65536 else sorted(rng.sample(range(n), 4096))
    for i in positions:
        for mask in (0x01, 0xFF):
            b = bytearray(data)
            b[i] ^= mask
            out.append((f"byte {i} ^ {mask:#04x}", bytes(b)))
    for m in sorted({0, 1, 8, n // 2, n - 8, n - 1}):
        if m < n:
            out.append((f"truncated to {m} of {n} bytes", data[:m]))
    out.append((f"{n} bytes + 1 appended", data + b"\0"))
    out.append(("the buffer twice", data + data))
    for m in (n, 64, 1000):
        out.append((f"{m} random bytes", bytes(rng.getrandbits(8) for _ in range(m))))
    return out


def test_corrupted_buffers_are_rejected_and_the_instance_keeps_working(at_5s):
    c, state, out5, first = at_5s
    data = c.fmu.serializeFMUstate(state)
    c.fmu.setFMUstate(state)
    accepted, get_failed = [], []
    for label, bad in corruptions(data):
        try:
            s = c.fmu.deSerializeFMUstate(bad)
        except FMICallException:
            pass
        else:
            accepted.append(label)
            c.fmu.freeFMUstate(s)
        # values can still be read, and are those of the current state
        try:
            now = c.get(*RECORD)
        except FMICallException as e:
            get_failed.append(f"{label}: {e}")
        else:
            if bits(now) != bits(out5):
                get_failed.append(f"{label}: outputs changed to {now}")
        c.fmu.setFMUstate(state)  # FMI 2.0: leaves the error state, if the instance entered it
    assert not accepted, f"{len(accepted)} corrupted buffers (of {len(data)} bytes) accepted, e.g. {accepted[:10]}"
    assert not get_failed, get_failed[:5]
    again = run(c, 5.0, 10.0)
    assert bits(again) == bits(first)


def test_reset_works_after_a_rejected_buffer(at_5s):
    c, state, out5, first = at_5s
    data = bytearray(c.fmu.serializeFMUstate(state))
    data[len(data) // 2] ^= 0xFF
    with pytest.raises(FMICallException):
        c.fmu.deSerializeFMUstate(bytes(data))
    c.get("delta_e")  # still readable
    c.fmu.reset()
    c.initialize()
    run(c, 0.0, 5.0, record=False)
    assert bits(c.get(*RECORD)) == bits(out5), "after reset the instance does not reproduce a fresh run"


@pytest.fixture
def plant_state_bytes(new_plant):
    p = new_plant()
    p.initialize()
    for i in range(100):
        p.set(delta_e=0.05)
        p.fmu.doStep(currentCommunicationPoint=i * H, communicationStepSize=H)
    s = p.fmu.getFMUstate()
    data = p.fmu.serializeFMUstate(s)
    return p, s, data


def test_a_plant_state_buffer_is_rejected_by_the_controller(at_5s, plant_state_bytes):
    c, state, out5, first = at_5s
    p, plant_state, data = plant_state_bytes
    with pytest.raises(FMICallException):
        c.fmu.deSerializeFMUstate(data)
    assert any("AuvDepthPlant" in m or "GUID" in m or "another model" in m
               for (status, _, m) in c.messages() if status >= fmi2Error), \
        f"the rejection does not say the buffer is of another model: {c.messages()[-3:]}"
    c.fmu.setFMUstate(state)
    assert bits(c.get(*RECORD)) == bits(out5)
    assert bits(run(c, 5.0, 10.0)) == bits(first)


def test_a_plant_fmu_state_object_is_rejected_by_the_controller(at_5s, plant_state_bytes):
    """An FMU state pointer of another FMU (here the plant's) passed to the controller's
    fmi2SetFMUstate is refused, not misread."""
    c, state, out5, first = at_5s
    p, plant_state, data = plant_state_bytes
    with pytest.raises(FMICallException):
        c.fmu.setFMUstate(plant_state)
    c.fmu.setFMUstate(state)
    assert bits(c.get(*RECORD)) == bits(out5)
    assert bits(run(c, 5.0, 10.0)) == bits(first)
    p.fmu.setFMUstate(plant_state)  # still the plant's valid state
