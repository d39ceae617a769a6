"""Figures of merit of a depth-loop run, from sampled signals (numpy arrays over the communication
points t_i): step response of the depth y_e to the command y_cmd, bounds, and the smoothness of the
fin command delta_e (issue 8, item 4). judge_run turns a run (or one leg of a mission) into all of
them at once, a RunFigures; the case study, the mission, the Monte Carlo study and the check judge
their runs with it and nothing else.

Conventions: a window (t0, t1) holds the samples with t0 - 1e-9 <= t <= t1 + 1e-9; angles are
returned in degrees where the name says so (_deg), else in SI units. A quantity that cannot be
computed (window not covered, no crossing) is None.
"""

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .defaults import (DEFAULT_DELTA_MAX, RATE_AFTER, SETTLE_SECONDS, SETTLE_WINDOW, SETTLED_TOLERANCE,
                       SETTLING_BAND, SMOOTH_RATE_DEG_S, SMOOTH_REVERSALS_PER_S)

DEG = 180.0 / math.pi
TIME_TOL = 1e-9
ZERO_DEFLECTION = 1e-6  # rad: |delta_e| at or below this has no sign (sign reversals skip it)
AT_LIMIT = 1e-9  # |delta_e| >= delta_max (1 - AT_LIMIT) counts as at the limit


def window_mask(t, window):
    t0, t1 = window
    t = np.asarray(t)
    return (t >= t0 - TIME_TOL) & (t <= t1 + TIME_TOL)


def covers(t, window):
    """Whether the samples reach from the window's start to its end."""
    return len(t) > 0 and t[0] <= window[0] + TIME_TOL and t[-1] >= window[1] - TIME_TOL


def first_crossing(t, y, level):
    """First time y reaches level (from y[0]'s side), linearly interpolated; None if never."""
    rising = level >= y[0]
    hit = np.nonzero(y >= level if rising else y <= level)[0]
    if len(hit) == 0:
        return None
    i = int(hit[0])
    if i == 0:
        return float(t[0])
    y0, y1 = y[i - 1], y[i]
    return float(t[i - 1] + (t[i] - t[i - 1]) * (level - y0) / (y1 - y0))


def value_at(t, y, when):
    """y at time when, linearly interpolated; None outside the samples."""
    if when < t[0] - TIME_TOL or when > t[-1] + TIME_TOL:
        return None
    return float(np.interp(when, t, y))


def rise_time(t, y, y_cmd):
    """10-90 % rise time of y from y[0] towards y_cmd (None if either level is never reached)."""
    y0 = float(y[0])
    span = y_cmd - y0
    if not span:
        return None
    t10 = first_crossing(t, y, y0 + 0.1 * span)
    t90 = first_crossing(t, y, y0 + 0.9 * span)
    return t90 - t10 if t10 is not None and t90 is not None else None


def settling_time(t, y, y_cmd, band):
    """The last sample time at which |y - y_cmd| > band (t[0] if never; None if still outside at
    the end)."""
    outside = np.nonzero(np.abs(y - y_cmd) > band)[0]
    if len(outside) == 0:
        return float(t[0])
    if outside[-1] == len(t) - 1:
        return None
    return float(t[outside[-1]])


def overshoot(y, y_cmd):
    """(overshoot in % of the step y[0] -> y_cmd, the peak in the step's direction)."""
    span = y_cmd - float(y[0])
    peak = float(np.max(y) if span >= 0 else np.min(y))
    return (max(0.0, (peak - y_cmd) / span * 100.0) if span else 0.0), peak


def max_abs_error(t, y, y_cmd, window=SETTLE_WINDOW):
    """max |y - y_cmd| over the window (None if the samples do not cover it)."""
    if not covers(t, window):
        return None
    return float(np.max(np.abs(np.asarray(y)[window_mask(t, window)] - y_cmd)))


def max_abs(x, t=None, window=None):
    """max |x| (over the window, when given)."""
    x = np.asarray(x)
    if window is not None:
        x = x[window_mask(t, window)]
    return float(np.max(np.abs(x))) if len(x) else None


def sign_reversals(t, d, window=SETTLE_WINDOW, zero=ZERO_DEFLECTION):
    """Number of sign changes of d between consecutive samples in the window, skipping the samples
    with |d| <= zero (they have no sign)."""
    x = np.asarray(d)[window_mask(t, window)]
    x = x[np.abs(x) > zero]
    s = np.sign(x)
    return int(np.count_nonzero(s[1:] != s[:-1]))


def window_seconds(t, window):
    """The time the samples in the window span (last minus first sample time)."""
    tw = np.asarray(t)[window_mask(t, window)]
    return float(tw[-1] - tw[0]) if len(tw) > 1 else 0.0


def reversals_per_second(t, d, window=SETTLE_WINDOW, zero=ZERO_DEFLECTION):
    """sign_reversals over the window per second of the time its samples span (nan if under 2 samples)."""
    seconds = window_seconds(t, window)
    return sign_reversals(t, d, window, zero) / seconds if seconds > 0 else float("nan")


def saturated_share(t, d, delta_max, window=SETTLE_WINDOW):
    """Share (0..1) of the samples in the window with |d| >= delta_max (1 - 1e-9)."""
    x = np.asarray(d)[window_mask(t, window)]
    return float(np.mean(np.abs(x) >= delta_max * (1.0 - AT_LIMIT))) if len(x) else float("nan")


def rates_deg_s(t, d, after=RATE_AFTER, until=None):
    """|d delta/dt| in deg/s, from finite differences of consecutive samples, over the pairs of
    samples both at or after `after` (and at or before `until`, when given); empty if there is no such pair."""
    t = np.asarray(t, dtype=float)
    d = np.asarray(d, dtype=float)
    keep = t >= after - TIME_TOL
    if until is not None:
        keep &= t <= until + TIME_TOL
    t, d = t[keep], d[keep]
    if len(t) < 2:
        return np.zeros(0)
    return np.abs(np.diff(d) / np.diff(t)) * DEG


def max_rate_deg_s(t, d, after=RATE_AFTER, until=None):
    """max of rates_deg_s (0 if there is no pair of samples)."""
    r = rates_deg_s(t, d, after, until)
    return float(np.max(r)) if len(r) else 0.0


RATE_PERCENTILE = 99.0  # the fin command rate a servo must follow most of the time: its 99th percentile


def rate_p99_deg_s(t, d, after=RATE_AFTER, until=None):
    """The 99th percentile of rates_deg_s (numpy's linear interpolation; 0 if there is no pair): under
    sensor noise the max rate is one extreme sample, the p99 what a fin servo meets 99 % of the time."""
    r = rates_deg_s(t, d, after, until)
    return float(np.percentile(r, RATE_PERCENTILE)) if len(r) else 0.0


def std_deg(t, d, window=SETTLE_WINDOW):
    """The standard deviation (population, ddof 0) of d over the window, in deg (nan if no sample)."""
    x = np.asarray(d, dtype=float)[window_mask(t, window)]
    return float(np.std(x)) * DEG if len(x) else float("nan")


def is_smooth(reversals_per_s, rate_deg_s, max_reversals_per_s=SMOOTH_REVERSALS_PER_S,
              max_rate=SMOOTH_RATE_DEG_S):
    """Smooth: at most 1 sign reversal per second and a fin command rate of at most 60 deg/s
    (False for nan)."""
    return bool(reversals_per_s <= max_reversals_per_s and rate_deg_s <= max_rate)


def settling_window(t):
    """The window a run is judged over when none is given: SETTLE_WINDOW (50-60 s) when the samples
    cover it, else their last SETTLE_SECONDS (10 s), or all of them when they span less."""
    if covers(t, SETTLE_WINDOW):
        return SETTLE_WINDOW
    return max(float(t[0]), float(t[-1]) - SETTLE_SECONDS), float(t[-1])


@dataclass(frozen=True)
class RunFigures:
    """The figures of one run, or of one leg of a mission (judge_run). The span is the stretch of
    samples judged (the whole run, or a leg); the window the settling window inside it."""

    y_cmd: float  # m: the command judged against
    span: tuple  # (t0, t1) s
    window: tuple  # (w0, w1) s: tracking error, sign reversals and saturation are taken over it
    window_seconds: float  # s: the time the window's samples span
    y0: float  # m: y_e at the span's start
    final_error: float  # m: y_e - y_cmd at the span's end
    max_err: Optional[float]  # m: max |y_e - y_cmd| over the window (None: the samples do not cover it)
    settle_tol: float  # m
    settled: bool  # max_err <= settle_tol
    rise_time: Optional[float]  # s: 10-90 % of the step y0 -> y_cmd (None: a level never reached)
    settling_band: float  # m: SETTLING_BAND of |y_cmd|
    settling_time: Optional[float]  # s: the last sample time outside the band (None: outside at the end)
    overshoot_pct: float  # % of the step y0 -> y_cmd
    peak: float  # m: the extreme of y_e in the step's direction
    max_abs_theta_deg: float  # over the span
    max_abs_delta_e_deg: float  # over the span
    reversals: int  # sign reversals of delta_e over the window
    reversals_per_s: float  # reversals per second of the window's samples (nan: under 2 samples)
    delta_max: float  # rad: the fin limit of saturated_share
    saturated_share: float  # 0..1: share of the window's samples with |delta_e| at delta_max
    rate_from: float  # s: the fin command rate is taken from max(span start, rate_after) ...
    max_rate_deg_s: float  # ... to the span's end: max |d delta_e/dt| (deg/s)
    smooth: bool  # reversals_per_s <= 1 and max_rate_deg_s <= 60 (is_smooth)
    rate_p99_deg_s: float  # the 99th percentile of |d delta_e/dt| over the same pairs as max_rate_deg_s
    delta_e_std_deg: float  # the standard deviation of delta_e over the window (deg)


def judge_run(t, y_e, theta, delta_e, y_cmd, delta_max=DEFAULT_DELTA_MAX, window=None, span=None,
              settle_tol=SETTLED_TOLERANCE, rate_after=RATE_AFTER):
    """The figures (RunFigures) of the samples t, y_e, theta (rad), delta_e (rad) for the command
    y_cmd: those of the whole run, or of span = (t0, t1) only (a mission leg: its step response from
    y_e(t0), its max |theta| and |delta_e|, its fin rate). The window (default: settling_window of the
    span's samples) is where the tracking error, the sign reversals and the saturated share are taken."""
    t = np.asarray(t, dtype=float)
    y_e, theta, delta_e = (np.asarray(x, dtype=float) for x in (y_e, theta, delta_e))
    if span is not None:
        keep = window_mask(t, span)
        t, y_e, theta, delta_e = t[keep], y_e[keep], theta[keep], delta_e[keep]
    if len(t) == 0:
        raise ValueError(f"judge_run: no samples in the span {span}")
    span = (float(t[0]), float(t[-1])) if span is None else (float(span[0]), float(span[1]))
    window = settling_window(t) if window is None else (float(window[0]), float(window[1]))
    with np.errstate(invalid="ignore"):  # a run that went non-finite is judged too (and fails)
        overshoot_pct, peak = overshoot(y_e, y_cmd)
        max_err = max_abs_error(t, y_e, y_cmd, window)
        band = SETTLING_BAND * abs(y_cmd)
        reversals_per_s = reversals_per_second(t, delta_e, window)
        rate_from = max(span[0], rate_after)
        max_rate = max_rate_deg_s(t, delta_e, rate_from, span[1])
        return RunFigures(
            y_cmd=y_cmd, span=span, window=window, window_seconds=window_seconds(t, window), y0=float(y_e[0]),
            final_error=float(y_e[-1] - y_cmd), max_err=max_err, settle_tol=settle_tol,
            settled=max_err is not None and bool(max_err <= settle_tol),
            rise_time=rise_time(t, y_e, y_cmd), settling_band=band, settling_time=settling_time(t, y_e, y_cmd, band),
            overshoot_pct=overshoot_pct, peak=peak,
            max_abs_theta_deg=max_abs(theta) * DEG, max_abs_delta_e_deg=max_abs(delta_e) * DEG,
            reversals=sign_reversals(t, delta_e, window), reversals_per_s=reversals_per_s,
            delta_max=delta_max, saturated_share=saturated_share(t, delta_e, delta_max, window),
            rate_from=rate_from, max_rate_deg_s=max_rate, smooth=is_smooth(reversals_per_s, max_rate),
            rate_p99_deg_s=rate_p99_deg_s(t, delta_e, rate_from, span[1]),
            delta_e_std_deg=std_deg(t, delta_e, window))
