"""FMU state: get/set, serialize/deserialize (also into a fresh process), corrupted buffers."""

import json
import math
import os
import random
import subprocess
import sys

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException

from fmu_util import input_signal, outputs, run_loop
from reference_model import OUTPUTS

H = 0.01
# keeps changing after t = 5 so that the continuation exercises the input too
SCHEDULE = [
    (0.0, 0.0),
    (1.0, math.radians(5.0)),
    (4.0, -math.radians(5.0)),
    (7.0, math.radians(3.0)),
    (9.0, 0.0),
]
WORKER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "state_worker.py")


def bits(a):
    return np.asarray(a, dtype=np.float64).tobytes()


def first_differences(a, b, n=3):
    a, b = np.asarray(a), np.asarray(b)
    idx = np.argwhere(a != b)[:n]
    return [(int(i), OUTPUTS[int(j)], float(a[i, j]), float(b[i, j])) for i, j in idx]


@pytest.fixture
def at_5s(new_plant):
    """An initialized plant advanced to t = 5 s, with its FMU state and the uninterrupted run to 10 s."""
    p = new_plant()
    p.initialize()
    run_loop(p, SCHEDULE, 0.0, 5.0, H, record=False)
    out5 = outputs(p)
    state = p.fmu.getFMUstate()
    _, first = run_loop(p, SCHEDULE, 5.0, 10.0, H)
    assert bits(first[0]) == bits(out5)
    assert np.max(np.abs(first[-1] - first[0])) > 1e-3  # the continuation changes the state
    return p, state, out5, first


def test_get_and_set_fmu_state_replays_bit_identically(at_5s):
    p, state, out5, first = at_5s
    p.fmu.setFMUstate(state)
    assert bits(outputs(p)) == bits(out5), "outputs right after setFMUstate differ from those at t = 5"
    _, second = run_loop(p, SCHEDULE, 5.0, 10.0, H)
    assert bits(second) == bits(first), f"replay differs: {first_differences(first, second)}"
    # the state can be set again (it is not consumed) and freed
    p.fmu.setFMUstate(state)
    _, third = run_loop(p, SCHEDULE, 5.0, 10.0, H)
    assert bits(third) == bits(first)
    p.fmu.freeFMUstate(state)


def test_get_fmu_state_twice_reuses_the_state_object(at_5s):
    """FMI 2.0: fmi2GetFMUstate with a non-NULL state overwrites that state."""
    p, state, out5, first = at_5s
    import ctypes

    p.fmu.fmi2GetFMUstate(p.fmu.component, ctypes.byref(state))  # now holds t = 10
    out10 = outputs(p)
    p.fmu.setFMUstate(state)
    assert bits(outputs(p)) == bits(out10)
    p.fmu.freeFMUstate(state)


def test_serialized_state_round_trips_in_process(at_5s, new_plant):
    p, state, out5, first = at_5s
    data = p.fmu.serializeFMUstate(state)
    assert isinstance(data, bytes) and len(data) > 0
    q = new_plant()
    q.initialize()
    restored = q.fmu.deSerializeFMUstate(data)
    q.fmu.setFMUstate(restored)
    q.fmu.freeFMUstate(restored)
    assert bits(outputs(q)) == bits(out5)
    _, second = run_loop(q, SCHEDULE, 5.0, 10.0, H)
    assert bits(second) == bits(first), f"{first_differences(first, second)}"


def test_serialization_is_deterministic(at_5s):
    p, state, _, _ = at_5s
    assert p.fmu.serializeFMUstate(state) == p.fmu.serializeFMUstate(state)


@pytest.mark.parametrize("mode", ["after_instantiate", "after_init"])
def test_serialized_state_restored_in_a_fresh_process(at_5s, plant_dir, tmp_path, mode):
    """mode after_instantiate is fmpy's own pattern (simulate_fmu(fmu_state=...)): the new
    instance is only instantiated, then its state is set; after_init initializes it first."""
    p, state, out5, first = at_5s
    state_file = tmp_path / "state.bin"
    state_file.write_bytes(p.fmu.serializeFMUstate(state))
    args = {
        "unzipdir": plant_dir,
        "state_file": str(state_file),
        "mode": mode,
        "schedule": SCHEDULE,
        "t_start": 5.0,
        "t_end": 10.0,
        "h": H,
    }
    proc = subprocess.run([sys.executable, WORKER, json.dumps(args)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, f"worker failed ({proc.returncode}):\n{proc.stdout[-2000:]}\n{proc.stderr[-4000:]}"
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert bits(result["restored"]) == bits(out5), (result["restored"], out5)
    rows = np.array(result["rows"])
    assert rows.shape == first.shape
    assert bits(rows) == bits(first), f"{first_differences(first, rows)}"


def test_simulate_fmu_continues_from_serialized_state(at_5s, plant_dir, plant_md):
    p, state, out5, first = at_5s
    data = p.fmu.serializeFMUstate(state)
    res = simulate_fmu(plant_dir, model_description=plant_md, start_time=5.0, stop_time=10.0, output_interval=H,
                       input=input_signal(SCHEDULE, 10.0), output=OUTPUTS, fmu_state=data)
    got = np.column_stack([res[n] for n in OUTPUTS])
    assert got.shape == first.shape
    assert np.max(np.abs(got - first)) < 1e-12


# ---------------------------------------------------------------------------
# Corrupted buffers
# ---------------------------------------------------------------------------


def corruptions(data):
    n = len(data)
    rng = random.Random(20240611)
    out = []
    positions = range(n) if n <= 65536 else sorted(rng.sample(range(n), 4096))
    for i in positions:
        for mask in (0x01, 0xFF):
            b = bytearray(data)
            b[i] ^= mask
            out.append((f"byte {i} ^ {mask:#04x}", bytes(b)))
    for m in sorted({0, 1, n // 2, n - 1}):
        if m < n:
            out.append((f"truncated to {m} of {n} bytes", data[:m]))
    for m in (n, 64, 1000):
        out.append((f"{m} random bytes", bytes(rng.getrandbits(8) for _ in range(m))))
    return out


def test_corrupted_buffers_are_rejected_and_the_instance_keeps_working(at_5s):
    p, state, out5, first = at_5s
    data = p.fmu.serializeFMUstate(state)
    p.fmu.setFMUstate(state)
    accepted = []
    get_failed = []
    for label, bad in corruptions(data):
        try:
            s = p.fmu.deSerializeFMUstate(bad)
        except FMICallException:
            pass
        else:
            accepted.append(label)
            p.fmu.freeFMUstate(s)
        # values can still be read, and are those of the current state
        try:
            now = outputs(p)
        except FMICallException as e:
            get_failed.append(f"{label}: {e}")
        else:
            if bits(now) != bits(out5):
                get_failed.append(f"{label}: outputs changed to {now}")
        p.fmu.setFMUstate(state)  # FMI 2.0: leaves the error state, if the instance entered it
    assert not accepted, f"{len(accepted)} corrupted buffers (of {len(data)} bytes) accepted, e.g. {accepted[:10]}"
    assert not get_failed, get_failed[:5]
    _, again = run_loop(p, SCHEDULE, 5.0, 10.0, H)
    assert bits(again) == bits(first)


def test_reset_works_after_a_rejected_buffer(at_5s, new_plant):
    p, state, out5, first = at_5s
    data = bytearray(p.fmu.serializeFMUstate(state))
    data[len(data) // 2] ^= 0xFF
    with pytest.raises(FMICallException):
        p.fmu.deSerializeFMUstate(bytes(data))
    p.get("v")  # still readable
    p.fmu.reset()
    p.initialize()
    run_loop(p, SCHEDULE, 0.0, 5.0, H, record=False)
    assert bits(outputs(p)) == bits(out5), "after reset the instance does not reproduce a fresh run"
