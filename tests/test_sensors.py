"""The sensors FMU (target/fmu/AuvSensors.fmu) from fmpy: the validator, the noise's statistics
over many samples (tolerances from the sample count), the exact noise against an independent
ChaCha12 written here from Bernstein's definition, quantization, delay, sample-and-hold,
dropout rate, the parameter sets, bad values, and determinism across two processes and
through a rollback.

Timing (README, "The sensors"): the input set before the step from t_k to t_k+1 is what the
samples in (t_k, t_k+1] take; sample 0 takes the inputs set before initialization ends.

Run as a script, this file is the worker of the two-process test:
    python tests/test_sensors.py '<json: fmu, seed, steps>'   (prints the outputs' bits)
"""

import json
import math
import os
import struct
import subprocess
import sys

import numpy as np
import pytest

from auv_fmu import Slave

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SENSORS_FMU = os.environ.get("AUV_SENSORS_FMU", os.path.join(REPO_ROOT, "target", "fmu", "AuvSensors.fmu"))
SETS = os.path.join(REPO_ROOT, "target", "fmu", "parameter-sets", "AuvSensors")
CHANNELS = ["y_e", "dy_e", "theta", "omega_z1", "v"]
MEASURED = [c + "_measured" for c in CHANNELS]
H = 0.01
# true values of a vehicle at 20 m, slowly diving, pitched down a little, at 29 m/s
TRUTH = {"y_e": 20.0, "dy_e": 0.3, "theta": -0.02, "omega_z1": 0.004, "v": 29.0}


def sensors(start_values=None, start_time=0.0):
    if not os.path.isfile(SENSORS_FMU):
        pytest.fail(f"{SENSORS_FMU} is missing: build it with `cargo run --release -p packaging`", pytrace=False)
    s = Slave(SENSORS_FMU, role="sensors")
    s.enter_initialization(start_time=start_time, start_values={**TRUTH, **(start_values or {})})
    return s


def run(s, steps, inputs=None, h=H, start_time=0.0):
    """Initialize (inputs(0) before that when given) and take `steps` steps of h, inputs(k) set
    before step k; returns (outputs at initialization, outputs after each step (steps, 5))."""
    if inputs:
        s.set(**inputs(0))
    s.exit_initialization()
    first = s.get(*MEASURED)
    rows = []
    for k in range(steps):
        if inputs:
            s.set(**inputs(k))
        s.step(start_time + k * h, h)
        rows.append(s.get(*MEASURED))
    return np.array(first), np.array(rows)


# ------------------------------------------------------------------------------------------
# An independent ChaCha12 (D. J. Bernstein, "ChaCha, a variant of Salsa20"; the word layout
# rand_chacha documents: constants, key, 64-bit block counter, 64-bit stream id) and the
# FMU's documented conversion: three u64 per sample (low word first), u1 = (top 53 bits + 1)
# 2^-53, u2 = top 53 bits 2^-53, z = sqrt(-2 ln u1) cos(2 pi u2), u3 the dropout uniform.
# ------------------------------------------------------------------------------------------

MASK = 0xFFFFFFFF


def _rotl(x, n):
    return ((x << n) | (x >> (32 - n))) & MASK


def _quarter(s, a, b, c, d):
    s[a] = (s[a] + s[b]) & MASK
    s[d] = _rotl(s[d] ^ s[a], 16)
    s[c] = (s[c] + s[d]) & MASK
    s[b] = _rotl(s[b] ^ s[c], 12)
    s[a] = (s[a] + s[b]) & MASK
    s[d] = _rotl(s[d] ^ s[a], 8)
    s[c] = (s[c] + s[d]) & MASK
    s[b] = _rotl(s[b] ^ s[c], 7)


def chacha12_block(key, counter, stream):
    state = (list(struct.unpack("<4I", b"expand 32-byte k")) + list(struct.unpack("<8I", key))
             + [counter & MASK, counter >> 32, stream & MASK, stream >> 32])
    w = state[:]
    for _ in range(6):  # 12 rounds: 6 double rounds
        _quarter(w, 0, 4, 8, 12), _quarter(w, 1, 5, 9, 13), _quarter(w, 2, 6, 10, 14), _quarter(w, 3, 7, 11, 15)
        _quarter(w, 0, 5, 10, 15), _quarter(w, 1, 6, 11, 12), _quarter(w, 2, 7, 8, 13), _quarter(w, 3, 4, 9, 14)
    return [(x + y) & MASK for x, y in zip(w, state)]


def reference_draws(seed, channel, samples):
    """[(z, u3)] of samples 0..samples-1 of `channel` (stream = channel index, key = seed's bytes)."""
    key = struct.pack("<i", seed) + bytes(28)
    words = []
    for block in range((6 * samples + 15) // 16):
        words += chacha12_block(key, block, channel)
    out = []
    for k in range(samples):
        u = [words[6 * k + 2 * i] | (words[6 * k + 2 * i + 1] << 32) for i in range(3)]
        u1, u2, u3 = ((u[0] >> 11) + 1) * 2.0**-53, (u[1] >> 11) * 2.0**-53, (u[2] >> 11) * 2.0**-53
        out.append((math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2), u3))
    return out


def test_the_independent_chacha12_reproduces_the_rfc_7539_test_vector():
    # RFC 7539 section 2.3.2 is ChaCha20 with a 32-bit counter and 96-bit nonce; with 20 rounds
    # and the layout mapped (counter word 12 = 1, words 13-15 = the nonce) the block must match.
    key = bytes(range(32))
    state_words = [1, 0x09000000, 0x4A000000, 0x00000000]
    s = list(struct.unpack("<4I", b"expand 32-byte k")) + list(struct.unpack("<8I", key)) + state_words
    w = s[:]
    for _ in range(10):
        _quarter(w, 0, 4, 8, 12), _quarter(w, 1, 5, 9, 13), _quarter(w, 2, 6, 10, 14), _quarter(w, 3, 7, 11, 15)
        _quarter(w, 0, 5, 10, 15), _quarter(w, 1, 6, 11, 12), _quarter(w, 2, 7, 8, 13), _quarter(w, 3, 4, 9, 14)
    out = [(x + y) & MASK for x, y in zip(w, s)]
    assert out[:4] == [0xE4E7F110, 0x15593BD1, 0x1FDD0F50, 0xC47120A3]


def test_fmpy_validates_the_fmu():
    from fmpy.validation import validate_fmu

    sensors().free()
    assert validate_fmu(SENSORS_FMU) == []


def test_the_noise_is_the_documented_chacha12_stream_sample_for_sample():
    """Every channel's first 300 measurements are truth + sigma z_k with z_k from the reference
    generator above (to the rounding of log and cos: within 1e-15 relative)."""
    seed, n = 12345, 300
    sigmas = {"y_e": 0.05, "dy_e": 0.02, "theta": 0.0017, "omega_z1": 0.0017, "v": 0.02}
    s = sensors({"seed": seed, **{f"sigma_{c}": x for c, x in sigmas.items()}})
    first, rows = run(s, n - 1)
    s.free()
    got = np.vstack([first, rows])
    for i, c in enumerate(CHANNELS):
        z = np.array([d[0] for d in reference_draws(seed, i, n)])
        expected = TRUTH[c] + sigmas[c] * z
        np.testing.assert_allclose(got[:, i], expected, rtol=1e-15, atol=1e-15 * sigmas[c], err_msg=c)


def test_noise_statistics_over_20000_samples():
    """Mean (bias), standard deviation and lag-1 correlation of each channel's error, within four
    standard errors of the sample count: mean sigma/sqrt(n), std sigma/sqrt(2(n-1)), r 1/sqrt(n)."""
    n = 20_000
    sigmas = {"y_e": 0.05, "dy_e": 0.02, "theta": 0.0017, "omega_z1": 0.0017, "v": 0.02}
    biases = {"y_e": 0.1, "dy_e": 0.0, "theta": -0.001, "omega_z1": 0.0, "v": 0.05}
    s = sensors({"seed": 7, **{f"sigma_{c}": x for c, x in sigmas.items()},
                 **{f"bias_{c}": x for c, x in biases.items()}})
    _, rows = run(s, n)
    s.free()
    for i, c in enumerate(CHANNELS):
        e = rows[:, i] - TRUTH[c]
        sigma = sigmas[c]
        assert abs(e.mean() - biases[c]) < 4 * sigma / math.sqrt(n), c
        assert abs(e.std(ddof=1) - sigma) < 4 * sigma / math.sqrt(2 * (n - 1)), c
        d = e - e.mean()
        r = (d[1:] * d[:-1]).sum() / (d * d).sum()
        assert abs(r) < 4 / math.sqrt(n), f"{c}: lag-1 correlation {r}"
    # the channels are independent streams
    r = np.corrcoef(rows[:, 0] - TRUTH["y_e"], rows[:, 1] - TRUTH["dy_e"])[0, 1]
    assert abs(r) < 4 / math.sqrt(n)


def test_quantization_outputs_multiples_of_the_resolution():
    """A 0.1 m step under 0.03 m noise: every output a multiple of 0.1, and the share of each
    level the probability that the normal noise rounds there (from the normal CDF), within four
    standard errors; no noise: the nearest multiple itself."""
    n, res, sigma, x = 5000, 0.1, 0.03, 20.04
    s = sensors({"sigma_y_e": sigma, "resolution_y_e": res, "resolution_theta": 0.01, "y_e": x})
    _, rows = run(s, n)
    s.free()
    q = rows[:, 0] / res
    assert np.all(np.abs(q - np.round(q)) < 1e-9)
    levels = np.round(q).astype(int)

    def cdf(v):
        return 0.5 * (1.0 + math.erf((v - x) / (sigma * math.sqrt(2.0))))

    for j in (199, 200, 201):
        p = cdf((j + 0.5) * res) - cdf((j - 0.5) * res)
        share = (levels == j).mean()
        assert abs(share - p) < 4 * math.sqrt(p * (1 - p) / n) + 1e-12, (j, share, p)
    assert set(levels) <= {198, 199, 200, 201, 202}
    # no noise on theta: the nearest multiple of 0.01 to -0.02 is -0.02 itself
    assert np.all(np.abs(rows[:, 2] - (-0.02)) < 1e-12)


def test_a_delay_of_d_samples_shifts_the_output_by_d_samples():
    d, n = 5, 40
    s = sensors({"delay_dy_e": d, "delay_v": 1})
    first, rows = run(s, n, inputs=lambda k: {"dy_e": 1.0 + k, "v": 20.0 + k})
    s.free()
    # sample j (at t_j = j h) takes dy_e = 1 + (j - 1); sample 0 takes the value set before
    # initialization (1.0); the output after step k (sample k + 1) is sample k + 1 - d's.
    assert first[1] == 1.0
    for k in range(n):
        j = k + 1 - d
        expected = 1.0 if j <= 0 else 1.0 + (j - 1)
        assert rows[k, 1] == expected, k
        assert rows[k, 4] == (20.0 if k == 0 else 20.0 + k - 1), k


@pytest.mark.parametrize("start_time", [0.0, 100.0])
def test_outputs_hold_between_samples_of_a_longer_period(start_time):
    """Period 0.05 s under 10 ms steps: the output changes only on steps ending at start + a
    multiple of 50 ms, and then shows the input of that step's start."""
    s = sensors({"period_theta": 0.05}, start_time=start_time)
    _, rows = run(s, 100, inputs=lambda k: {"theta": 0.001 * k}, start_time=start_time)
    s.free()
    for k in range(100):
        last_sample_end = (k + 1) // 5 * 5  # the step count at the last sample instant
        # (sample 0 took theta = 0, set before initialization ended)
        expected = 0.0 if last_sample_end == 0 else 0.001 * (last_sample_end - 1)
        assert rows[k, 2] == pytest.approx(expected, abs=1e-15), f"step {k}"


def test_dropout_rate_and_hold():
    """Dropout 0.3 on a ramp (every sample new): the share of steps whose output repeats the
    previous one is 0.3 within four standard errors, and a repeated output is the last delivered."""
    n, p = 20_000, 0.3
    s = sensors({"dropout_y_e": p, "seed": 3})
    _, rows = run(s, n, inputs=lambda k: {"y_e": float(k)})
    s.free()
    y = rows[:, 0]
    # step k (k >= 1) takes sample k + 1 of y_e = k; step 0's sample equals sample 0 (both take
    # the value set before initialization), so the count starts at step 1
    held = y[1:] == y[:-1]
    rate = held.mean()
    assert abs(rate - p) < 4 * math.sqrt(p * (1 - p) / (n - 1)), rate
    # a delivered output is its step's input; a held one the last delivered (the ramp never repeats)
    ks = np.arange(1, n)
    assert np.all(y[1:][~held] == ks[~held].astype(float))
    # the dropout decisions are the reference generator's u3 < p (step k takes sample k + 1)
    draws = reference_draws(3, 0, 202)
    assert list(held[:200]) == [draws[k + 1][1] < p for k in range(1, 201)]


def test_the_parameter_sets_hold_the_issues_figures():
    with open(os.path.join(SETS, "sensors-typical.json"), encoding="utf-8") as f:
        typical = json.load(f)
    with open(os.path.join(SETS, "sensors-noisy.json"), encoding="utf-8") as f:
        noisy = json.load(f)
    figures = {"y_e": 0.05, "dy_e": 0.02, "theta": math.radians(0.1), "omega_z1": math.radians(0.1), "v": 0.02}
    for c, sigma in figures.items():
        assert typical[f"sigma_{c}"] == pytest.approx(sigma, rel=1e-15)
        assert noisy[f"sigma_{c}"] == pytest.approx(3 * sigma, rel=1e-15)
        assert typical.get(f"bias_{c}", 0.0) == 0.0 and noisy.get(f"bias_{c}", 0.0) == 0.0
    # and the FMU takes them as start values
    s = sensors(typical)
    run(s, 10)
    s.free()


@pytest.mark.parametrize("name, value", [("sigma_y_e", -0.1), ("resolution_theta", -1e-3), ("dropout_v", 1.01),
                                         ("dropout_dy_e", -0.5), ("delay_omega_z1", -1), ("period_y_e", 0.0),
                                         ("period_theta", -0.01)])
def test_bad_values_are_refused_naming_the_variable(name, value):
    s = sensors()
    with pytest.raises(Exception) as e:
        s.set(**{name: value})
    assert name in str(e.value) or name in " ".join(m[-1] for m in s.messages())
    s.free()


def _bits(rows):
    return [[struct.unpack("<Q", struct.pack("<d", x))[0] for x in row] for row in rows]


def _worker_run(seed, steps):
    s = sensors({"seed": seed, "sigma_y_e": 0.05, "sigma_theta": 0.0017, "dropout_dy_e": 0.2, "sigma_dy_e": 0.02,
                 "delay_v": 3, "sigma_v": 0.02})
    first, rows = run(s, steps, inputs=lambda k: {"y_e": 20.0 + 0.01 * k, "dy_e": 0.3 + 0.001 * k})
    s.free()
    return _bits(np.vstack([first, rows]))


def test_the_same_seed_gives_the_same_bits_in_another_process():
    here = _worker_run(2024, 500)
    env = dict(os.environ, AUV_SENSORS_FMU=SENSORS_FMU)
    out = subprocess.run([sys.executable, os.path.abspath(__file__), json.dumps({"seed": 2024, "steps": 500})],
                         capture_output=True, text=True, check=True, env=env, cwd=os.path.dirname(__file__))
    assert json.loads(out.stdout) == here
    assert _worker_run(2025, 500) != here


def test_a_rollback_sees_the_same_noise_again():
    """fmi2GetFMUstate, 200 steps, fmi2SetFMUstate, the same 200 steps: the same bits; the
    serialized state in a fresh instance too."""
    start = {"seed": 9, "sigma_y_e": 0.05, "delay_y_e": 4, "dropout_theta": 0.3, "sigma_theta": 0.0017,
             "period_v": 0.03, "sigma_v": 0.02}
    s = sensors(start)
    run(s, 50)
    state = s.fmu.getFMUstate()

    def continue_from(inst):
        rows = []
        for k in range(50, 250):
            inst.set(y_e=20.0 + 0.02 * k)
            inst.step(k * H, H)
            rows.append(inst.get(*MEASURED))
        return _bits(rows)

    first = continue_from(s)
    s.fmu.setFMUstate(state)
    assert continue_from(s) == first
    data = s.fmu.serializeFMUstate(state)
    s.fmu.freeFMUstate(state)
    s.free()
    fresh = sensors({"seed": 1})
    run(fresh, 3)
    restored = fresh.fmu.deSerializeFMUstate(data)
    fresh.fmu.setFMUstate(restored)
    fresh.fmu.freeFMUstate(restored)
    assert continue_from(fresh) == first
    fresh.free()


if __name__ == "__main__":
    args = json.loads(sys.argv[1])
    print(json.dumps(_worker_run(args["seed"], args["steps"])))
