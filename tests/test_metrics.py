"""auv_fmu.metrics on synthetic signals whose answers are known by construction."""

import math

import numpy as np
import pytest

from auv_fmu import metrics as mt

DEG = 180.0 / math.pi
H = 0.001
T = np.arange(60001) * H  # 0 .. 60 s at 1 ms (t[50000] == 50.0 exactly)
DELTA_MAX = math.radians(30.0)


def square(f, amplitude=DELTA_MAX, t=T):
    """+amplitude / -amplitude, switching at t = (k/2 - 1/4)/f: 2 f sign changes per second."""
    return np.where(np.mod(f * t + 0.25, 1.0) < 0.5, amplitude, -amplitude)


# ---------------------------------------------------------------------------
# sign reversals
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("f", [0.5, 2.0, 5.0, 12.5])
def test_square_wave_reverses_twice_per_period(f):
    d = square(f)
    assert mt.sign_reversals(T, d) == round(2 * f * 10)
    assert mt.reversals_per_second(T, d) == pytest.approx(2 * f, rel=1e-12)


def test_reversals_only_count_inside_the_window():
    d = np.where(T < 50.0, square(20.0), 0.1)  # chattering up to 50 s, then constant
    d[T > 60.0 - 1e-9] = -0.1  # the last sample (60 s) flips: inside the window (inclusive)
    assert mt.sign_reversals(T, d) == 1
    assert mt.sign_reversals(T, d, window=(10.0, 20.0)) == 400


def test_samples_near_zero_have_no_sign():
    """+a, 0, -a, 0, +a ...: the zeros are skipped, so every +a -> -a counts once; alternating signs of
    magnitude 1e-7 (below 1e-6 rad) count as none."""
    d = square(1.0)
    d[np.abs(np.diff(np.sign(d), prepend=d[0])) > 0] = 0.0  # a zero sample at each switch
    assert mt.sign_reversals(T, d) == 20
    tiny = 1e-7 * square(50.0, 1.0)
    assert mt.sign_reversals(T, tiny) == 0
    assert mt.sign_reversals(T, tiny, zero=1e-8) == 1000


def test_constant_signal_has_no_reversal():
    assert mt.sign_reversals(T, np.full_like(T, -0.2)) == 0


# ---------------------------------------------------------------------------
# saturation share
# ---------------------------------------------------------------------------


def test_saturated_share_counts_samples_at_the_limit():
    d = np.full_like(T, 0.5 * DELTA_MAX)
    w = mt.window_mask(T, (50.0, 60.0))
    idx = np.nonzero(w)[0]  # 10001 samples
    d[idx[:2500]] = DELTA_MAX
    d[idx[2500:5000]] = -DELTA_MAX * (1 - 1e-10)  # within 1e-9 of the limit: at the limit
    d[idx[5000:5100]] = DELTA_MAX * (1 - 1e-8)  # not
    d[~w] = DELTA_MAX  # outside the window: not counted
    assert mt.saturated_share(T, d, DELTA_MAX) == pytest.approx(5000 / 10001, rel=1e-12)


def test_square_wave_at_the_limit_is_saturated_all_the_time():
    assert mt.saturated_share(T, square(3.0), DELTA_MAX) == 1.0


# ---------------------------------------------------------------------------
# fin command rate
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("slope_deg_s", [0.5, 20.0, 59.0, 75.0])
def test_ramp_rate_is_its_slope(slope_deg_s):
    d = math.radians(slope_deg_s) * (T - 30.0)
    assert mt.max_rate_deg_s(T, d) == pytest.approx(slope_deg_s, rel=1e-9)


def test_rate_ignores_what_happens_before_10_s():
    d = np.where(T < 9.0, DELTA_MAX, 0.0) + math.radians(5.0) * T  # a 30 deg jump at 9 s, then a 5 deg/s ramp
    assert mt.max_rate_deg_s(T, d) == pytest.approx(5.0, rel=1e-9)
    assert mt.max_rate_deg_s(T, d, after=0.0) == pytest.approx((30.0 - 5.0 * H) / H, rel=1e-9)  # down 30, up 5 H


def test_a_jump_after_10_s_is_its_size_over_the_step():
    t = np.arange(6001) * 0.01
    d = np.where(t < 20.0 - 1e-9, 0.0, math.radians(3.0))  # a 3 deg step between 19.99 and 20 s
    assert mt.max_rate_deg_s(t, d) == pytest.approx(300.0, rel=1e-9)


@pytest.mark.parametrize("jumps, p99", [(20, 2.0), (49, 2.0), (50, 6.0), (80, 402.0)])
def test_rate_p99_ignores_the_rarest_percent_of_the_pairs(jumps, p99):
    """5000 pairs after 10 s at 10 ms (10-60 s), a 2 deg/s ramp; `jumps` of them also carry a 4 deg
    jump (402 deg/s): up to 49 the 99th percentile (linear, at rank 0.99 x 4999 = 4949.01 of the
    sorted rates) is the ramp's rate; with 50 it lies 1 % of the way to a jump's; from 51 on a jump's."""
    t = np.arange(6001) * 0.01
    steps = np.zeros(6001)
    steps[1000 + 50 * np.arange(1, jumps + 1)] = 4.0  # jump k between samples 1000 + 50 k - 1 and 1000 + 50 k
    d = np.radians(2.0 * t + np.cumsum(steps))
    assert mt.rate_p99_deg_s(t, d) == pytest.approx(p99, rel=1e-9)
    assert mt.max_rate_deg_s(t, d) == pytest.approx(402.0, rel=1e-9)
    assert mt.rate_p99_deg_s(t[:3], d[:3]) == 0.0  # no pair after 10 s


def test_std_of_a_sine_over_whole_periods():
    d = math.radians(0.2) * np.sin(2 * math.pi * 5.0 * T) + 0.3  # 50 whole periods in 50-60 s, offset
    assert mt.std_deg(T, d) == pytest.approx(0.2 / math.sqrt(2.0), rel=1e-3)
    f = mt.judge_run(T, EXP, 0.0 * T, d, 50.0, DELTA_MAX)
    assert f.delta_e_std_deg == mt.std_deg(T, d)
    assert f.rate_p99_deg_s == pytest.approx(0.2 * 2 * math.pi * 5.0, rel=1e-3)  # the sine's peak rate


def test_rate_until_ignores_what_happens_after_the_window():
    t = np.arange(6001) * 0.01
    d = np.where(t < 40.0 - 1e-9, 0.0, math.radians(3.0)) + math.radians(2.0) * t  # 2 deg/s, 3 deg jump at 40 s
    assert mt.max_rate_deg_s(t, d, after=10.0, until=39.99) == pytest.approx(2.0, rel=1e-9)
    assert mt.max_rate_deg_s(t, d, after=10.0, until=40.0) == pytest.approx(302.0, rel=1e-9)  # the jump's pair
    assert mt.max_rate_deg_s(t, d, after=40.0, until=60.0) == pytest.approx(2.0, rel=1e-9)


def test_smooth_needs_few_reversals_and_a_slow_rate():
    assert mt.is_smooth(0.0, 10.0)
    assert mt.is_smooth(1.0, 60.0)  # both limits inclusive
    assert not mt.is_smooth(1.1, 10.0)
    assert not mt.is_smooth(0.0, 60.5)
    assert not mt.is_smooth(float("nan"), 0.0)


def test_chattering_square_wave_is_not_smooth_a_slow_sine_is():
    chatter = mt.judge_run(T, np.full_like(T, 50.0), 0 * T, square(10.0), 50.0, DELTA_MAX)
    assert chatter.reversals_per_s == pytest.approx(20.0) and chatter.saturated_share == 1.0
    assert chatter.smooth is False
    slow = 0.1 * np.sin(2 * math.pi * 0.02 * T)  # 0.02 Hz: max rate 0.1 * 2 pi 0.02 rad/s = 0.72 deg/s
    m = mt.judge_run(T, np.full_like(T, 50.0), 0 * T, slow, 50.0, DELTA_MAX)
    assert m.max_rate_deg_s == pytest.approx(0.1 * 2 * math.pi * 0.02 * DEG, rel=1e-5)
    assert m.reversals_per_s == 0.0  # positive over (50, 60] s; at 50 s it is 0 to rounding (no sign)
    assert m.smooth is True


# ---------------------------------------------------------------------------
# step response
# ---------------------------------------------------------------------------

TAU = 4.0
EXP = 50.0 * (1.0 - np.exp(-T / TAU))  # first-order response to a 50 m step


def test_rise_time_of_a_first_order_response_is_tau_ln9():
    assert mt.rise_time(T, EXP, 50.0) == pytest.approx(TAU * math.log(9.0), abs=1e-6)


def test_settling_time_is_the_last_sample_outside_the_band():
    # |y - 50| = 50 exp(-t/tau) > 1 m until tau ln 50
    assert mt.settling_time(T, EXP, 50.0, 1.0) == pytest.approx(TAU * math.log(50.0), abs=H)
    assert mt.settling_time(T, np.full_like(T, 50.0), 50.0, 1.0) == 0.0
    assert mt.settling_time(T, 0.5 * EXP, 50.0, 1.0) is None  # never gets there


def test_overshoot_of_a_bump():
    y = EXP + 5.0 * np.exp(-((T - 20.0) / 2.0) ** 2)  # peak about 55 m near 20 s
    pct, peak = mt.overshoot(y, 50.0)
    assert peak == pytest.approx(np.max(y))
    assert pct == pytest.approx((peak - 50.0) / 50.0 * 100.0)
    assert 9.0 < pct < 10.0
    assert mt.overshoot(EXP, 50.0) == (0.0, pytest.approx(EXP[-1]))
    down = 50.0 - 55.0 * (1.0 - np.exp(-T / TAU))  # a step 50 -> 0 m that goes on to about -5 m
    pct_down, peak_down = mt.overshoot(down, 0.0)
    assert peak_down == pytest.approx(down.min())
    assert pct_down == pytest.approx(10.0, abs=1e-3)


def test_max_error_over_the_window():
    y = np.full_like(T, 50.0)
    y[T < 50.0 - 1e-9] = 0.0  # far off before the window: not counted
    y[50000] = 50.3  # at 50 s: inside
    y[-1] = 49.8  # at 60 s: inside
    assert mt.max_abs_error(T, y, 50.0) == pytest.approx(0.3)
    y[50000] = 50.0
    assert mt.max_abs_error(T, y, 50.0) == pytest.approx(0.2)
    assert mt.max_abs_error(T[:55000], y[:55000], 50.0) is None  # does not reach 60 s


def test_max_abs_theta_and_delta_in_degrees():
    theta = math.radians(12.5) * np.sin(T)
    m = mt.judge_run(T, EXP, theta, -0.5 * DELTA_MAX + 0 * T, 50.0, DELTA_MAX)
    assert m.max_abs_theta_deg == pytest.approx(12.5, rel=1e-6)
    assert m.max_abs_delta_e_deg == pytest.approx(15.0)
    assert m.max_err == pytest.approx(50.0 * math.exp(-50.0 / TAU))


# ---------------------------------------------------------------------------
# judge_run: every figure of a run, and of one leg of it
# ---------------------------------------------------------------------------


def staircase_fin(t):
    """delta_e built sample by sample: chattering at +-delta_max before 10 s (neither in the window nor
    in the rate), +delta_max from 10 to 52.5 s, -delta_max / 2 from 52.5 to 55 s, +delta_max / 5 from 55 s.
    Over the window 50-60 s (samples 50000..60000): 2 reversals, 2500 of 10001 samples at the limit, and
    the largest step 1.5 delta_max (45 deg) in one sample."""
    d = np.where(t < 10.0 - 1e-9, square(5.0, t=t), DELTA_MAX)
    i = np.arange(len(t))
    d[(i >= 52500) & (i < 55000)] = -0.5 * DELTA_MAX
    d[i >= 55000] = 0.2 * DELTA_MAX
    return d


def test_judge_run_figures_of_a_whole_run():
    theta = math.radians(12.5) * np.sin(T)
    f = mt.judge_run(T, EXP, theta, staircase_fin(T), 50.0, DELTA_MAX)
    assert f.span == (0.0, 60.0) and f.window == (50.0, 60.0) and f.window_seconds == 10.0
    assert f.y_cmd == 50.0 and f.y0 == 0.0
    assert f.final_error == pytest.approx(-50.0 * math.exp(-60.0 / TAU), rel=1e-9)
    assert f.max_err == pytest.approx(50.0 * math.exp(-50.0 / TAU), rel=1e-9)  # at the window's first sample
    assert f.settle_tol == 0.1 and f.settled is True
    assert f.rise_time == pytest.approx(TAU * math.log(9.0), abs=1e-6)
    assert f.settling_band == 1.0  # 2 % of 50 m
    assert f.settling_time == pytest.approx(TAU * math.log(50.0), abs=H)
    assert f.overshoot_pct == 0.0 and f.peak == pytest.approx(50.0 * (1.0 - math.exp(-60.0 / TAU)), rel=1e-12)
    assert f.max_abs_theta_deg == pytest.approx(12.5, rel=1e-6)
    assert f.max_abs_delta_e_deg == pytest.approx(30.0, rel=1e-12)
    assert f.reversals == 2 and f.reversals_per_s == pytest.approx(0.2, rel=1e-12)
    assert f.delta_max == DELTA_MAX and f.saturated_share == pytest.approx(2500 / 10001, rel=1e-12)
    assert f.rate_from == 10.0 and f.max_rate_deg_s == pytest.approx(45.0 / H, rel=1e-9)
    assert f.smooth is False  # 0.2 reversals/s, but 45000 deg/s


T2 = np.arange(120001) * H  # 0 .. 120 s: two legs of 60 s
Y1 = 50.0 * (1.0 - math.exp(-60.0 / TAU))  # the depth at 60 s, where the command goes 50 -> 20 m


def two_legs():
    """y_e: the first-order step to 50 m, then from Y1 to 20 m; theta 20 deg in amplitude in the first
    leg, 5 deg in the second; delta_e: a 3 deg jump at 30 s, then from 60 s a 2 deg/s ramp."""
    y = np.where(T2 < 60.0, 50.0 * (1.0 - np.exp(-T2 / TAU)), 20.0 + (Y1 - 20.0) * np.exp(-(T2 - 60.0) / TAU))
    theta = np.where(T2 < 60.0, math.radians(20.0), math.radians(5.0)) * np.sin(T2)
    d = np.where(T2 < 30.0, 0.0, math.radians(3.0)) + np.where(T2 < 60.0, 0.0, math.radians(2.0) * (T2 - 60.0))
    return y, theta, d


def test_judge_run_figures_of_a_leg_are_those_of_its_samples_only():
    y, theta, d = two_legs()
    leg1 = mt.judge_run(T2, y, theta, d, 50.0, span=(0.0, 60.0), window=(50.0, 60.0))
    assert leg1.max_abs_theta_deg == pytest.approx(20.0, rel=1e-6)
    assert leg1.max_rate_deg_s == pytest.approx(3.0 / H, rel=1e-9)  # the jump at 30 s
    assert leg1.max_err == pytest.approx(50.0 * math.exp(-50.0 / TAU), rel=1e-9)
    f = mt.judge_run(T2, y, theta, d, 20.0, span=(60.0, 120.0), window=(110.0, 120.0))
    assert f.span == (60.0, 120.0) and f.window == (110.0, 120.0) and f.window_seconds == 10.0
    assert f.y0 == pytest.approx(Y1, rel=1e-12)  # the step starts where the leg does
    assert f.rise_time == pytest.approx(TAU * math.log(9.0), abs=1e-6)
    assert f.settling_band == pytest.approx(0.4, rel=1e-12)  # 2 % of 20 m
    assert f.settling_time == pytest.approx(60.0 + TAU * math.log((Y1 - 20.0) / 0.4), abs=H)
    assert f.overshoot_pct == 0.0 and f.peak == pytest.approx(20.0 + (Y1 - 20.0) * math.exp(-15.0), rel=1e-12)
    assert f.max_err == pytest.approx((Y1 - 20.0) * math.exp(-50.0 / TAU), rel=1e-9)
    assert f.final_error == pytest.approx((Y1 - 20.0) * math.exp(-60.0 / TAU), rel=1e-9)
    assert f.max_abs_theta_deg == pytest.approx(5.0, rel=1e-6)  # not the first leg's 20 deg
    assert f.rate_from == 60.0 and f.max_rate_deg_s == pytest.approx(2.0, rel=1e-9)  # not the jump at 30 s
    assert f.max_abs_delta_e_deg == pytest.approx(3.0 + 2.0 * 60.0, rel=1e-9)
    assert f.reversals == 0 and f.saturated_share == 1.0  # 123 deg > delta_max all over 110-120 s
    assert f.settled is True and f.smooth is True


def test_judge_run_window_of_a_shorter_run_is_its_last_10_s():
    n30 = 30001  # 0 .. 30 s
    f = mt.judge_run(T[:n30], EXP[:n30], 0 * T[:n30], staircase_fin(T)[:n30], 50.0)
    assert f.window == (20.0, 30.0) and f.max_err == pytest.approx(50.0 * math.exp(-20.0 / TAU), rel=1e-9)
    assert f.saturated_share == 1.0 and f.reversals == 0  # delta_max from 10 s on
    short = mt.judge_run(T[:5001], EXP[:5001], 0 * T[:5001], square(1.0)[:5001], 50.0)  # 0 .. 5 s: all of it
    assert short.window == (0.0, 5.0) and short.window_seconds == 5.0
    assert short.max_err == 50.0 and short.reversals == 10  # y_e(0) = 0; the square wave flips twice a second


def test_judge_run_window_not_covered_is_not_settled():
    n = 55001  # 0 .. 55 s: the samples stop inside the window 50-60 s
    f = mt.judge_run(T[:n], EXP[:n], 0 * T[:n], staircase_fin(T)[:n], 50.0, window=(50.0, 60.0))
    assert f.max_err is None and f.settled is False
    assert f.reversals == 2 and f.window_seconds == 5.0  # the samples 50-55 s are still judged (55 s: +delta_max/5)
    tight = mt.judge_run(T, EXP, 0 * T, staircase_fin(T), 50.0, settle_tol=1e-4)  # max_err is 1.86e-4 m
    assert tight.settled is False


def test_judge_run_refuses_a_span_without_samples():
    with pytest.raises(ValueError, match="no samples in the span"):
        mt.judge_run(T, EXP, 0 * T, 0 * T, 50.0, span=(70.0, 80.0))
