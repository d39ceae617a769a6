"""The figures of the tools: the case study's depth, fin and adaptation plots (cf. the paper's
Figs. 4 and 5), the plant's doublet response and the Monte Carlo study's pass/fail map. matplotlib
(Agg backend) is imported on first use."""

import math

import numpy as np

from .master import CONTROLLER_PREFIX, PLANT_PREFIX, SENSORS_PREFIX
from .metrics import DEG


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig, path, dpi=120):
    """Lay out, write and close a figure."""
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    _pyplot().close(fig)


def finish(fig, axes, title, path, dpi=120):
    """Grid and legend on every axis, the figure's title, then save."""
    for a in axes:
        a.grid(True, alpha=0.3)
        a.legend(loc="best", fontsize=8)
    fig.suptitle(title, fontsize=10)
    save(fig, path, dpi)


def moving_average(t, x, window):
    if len(t) < 2:
        return x
    n = max(1, int(round(window / (t[1] - t[0]))))
    if n <= 1 or n > len(x):
        return x
    c = np.cumsum(np.insert(x, 0, 0.0))
    out = np.empty_like(x)
    out[n - 1:] = (c[n:] - c[:-n]) / n
    out[: n - 1] = c[1:n] / np.arange(1, n)
    return out


RUN_COLORS = ("C0", "C3", "C2", "C1", "C4", "C5")


def plot_measured(result, figures_, path, subtitle):
    """The loop with sensors (closed_loop(..., sensors=...)): top, the true depth y_e, the measured
    one (sensors.y_e_measured, what the controller reads) and the filtered reference; middle, the
    same from 45 s on, where the noise is seen against the settled depth; bottom, the fin command
    delta_e (and the applied fin, when the plant has a servo). figures_: the run's metrics.RunFigures."""
    plt = _pyplot()
    t = result["time"]
    fig, ax = plt.subplots(3, 1, figsize=(8, 9), gridspec_kw={"height_ratios": [3, 2, 2]})
    late = t >= 45.0 - 1e-9
    for a, keep in ((ax[0], slice(None)), (ax[1], late)):
        a.plot(t[keep], result[SENSORS_PREFIX + "y_e_measured"][keep], color="C1", linewidth=0.6,
               label="measured y_e (sensors.y_e_measured)")
        a.plot(t[keep], result[PLANT_PREFIX + "y_e"][keep], color="C0", linewidth=1.4, label="true y_e (plant)")
        a.plot(t[keep], result[CONTROLLER_PREFIX + "y_ref"][keep], color="k", linestyle="--", linewidth=0.8,
               label="y_ref")
        a.set_ylabel("depth [m] (positive down)")
    ax[1].axhline(figures_.y_cmd, color="0.5", linewidth=0.8, linestyle=":", label=f"command {figures_.y_cmd:g} m")
    ax[0].set_title("Depth with sensors: true and measured (top; from 45 s, middle), fin command (bottom)\n"
                    + subtitle, fontsize=10)
    applied = result.get(PLANT_PREFIX + "delta_applied")
    if applied is not None:  # under the command: without a servo it is the command one step late
        ax[2].plot(t, applied * DEG, color="0.55", linewidth=1.2, label="delta_applied (the plant's fin, after its servo)")
    ax[2].plot(t, result[CONTROLLER_PREFIX + "delta_e"] * DEG, color="C3", linewidth=0.5,
               label=f"delta_e command (std {figures_.delta_e_std_deg:.3g} deg over "
                     f"{figures_.window[0]:g}-{figures_.window[1]:g} s, rate p99 after {figures_.rate_from:g} s "
                     f"{figures_.rate_p99_deg_s:.3g} deg/s)")
    ax[2].set_ylabel("delta_e [deg]")
    ax[2].set_xlabel("time [s]")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(loc="best", fontsize=7)
    save(fig, path)


def plot_depth(runs, path, subtitle):
    """The paper's Fig. 4 for one or more runs side by side: runs = [(label, result, figures)], the
    figures a metrics.RunFigures (y_cmd). Top: y_e of each run, the filtered reference
    y_ref (of the first run; the prefilter is the same in every structure) and the command; bottom:
    the tracking error y_e - y_ref of each run."""
    plt = _pyplot()
    fig, (ax, ax2) = plt.subplots(2, 1, sharex=True, figsize=(8, 6.5), gridspec_kw={"height_ratios": [3, 2]})
    for k, (label, result, _) in enumerate(runs):
        t = result["time"]
        ax.plot(t, result[PLANT_PREFIX + "y_e"], label=f"y_e: {label}", color=RUN_COLORS[k % len(RUN_COLORS)],
                linewidth=1.6 if k == 0 else 1.0)
        ax2.plot(t, result[PLANT_PREFIX + "y_e"] - result[CONTROLLER_PREFIX + "y_ref"], label=label,
                 color=RUN_COLORS[k % len(RUN_COLORS)], linewidth=1.0)
    first = runs[0][1]
    ax.plot(first["time"], first[CONTROLLER_PREFIX + "y_ref"], label="y_ref (filtered reference y_em)", color="k",
            linestyle="--", linewidth=0.8)
    y_cmd = runs[0][2].y_cmd
    ax.axhline(y_cmd, color="0.5", linewidth=0.8, linestyle=":", label=f"command {y_cmd:g} m")
    ax.set_ylabel("depth y_e [m] (positive down)")
    ax.set_title("Depth response of the AUV (cf. the paper's Fig. 4)\n" + subtitle, fontsize=10)
    ax.legend(loc="lower right", fontsize=8)
    ax2.axhline(0.0, color="0.5", linewidth=0.8)
    ax2.set_ylabel("y_e - y_ref [m]")
    ax2.set_xlabel("time [s]")
    ax2.legend(loc="best", fontsize=8)
    for a in (ax, ax2):
        a.grid(True, alpha=0.3)
    save(fig, path)


def _smoothness_text(f):
    if f.reversals_per_s != f.reversals_per_s:  # nan: under 2 samples in the window
        return ""
    return (f"{f.window[0]:g}-{f.window[1]:g} s: {f.reversals_per_s:.1f} sign reversals/s, "
            f"{100.0 * f.saturated_share:.1f} % at +-delta_max; max rate after {f.rate_from:g} s "
            f"{f.max_rate_deg_s:.4g} deg/s: {'smooth' if f.smooth else 'NOT smooth'}")


def plot_delta_e(runs, path, subtitle):
    """The paper's Fig. 5, one panel per run (runs = [(label, result, RunFigures)]): delta_e held over
    each step and its 1 s moving average, each panel titled with its smoothness figures."""
    plt = _pyplot()
    fig, axes = plt.subplots(len(runs), 1, sharex=True, figsize=(8, 1.0 + 3.2 * len(runs)), squeeze=False)
    for ax, (label, result, f) in zip(axes[:, 0], runs):
        t = result["time"]
        d = result[CONTROLLER_PREFIX + "delta_e"] * DEG
        ax.step(t, d, where="post", color="k", linewidth=0.6, label="delta_e (held over each step)")
        ax.plot(t, moving_average(t, d, 1.0), color="C3", linewidth=1.5, label="1 s moving average")
        lim = float(max(abs(d.min()), abs(d.max())))
        for s in (-1, 1):
            ax.axhline(s * lim, color="0.5", linewidth=0.8, linestyle=":")
        ax.set_ylabel("delta_e [deg]")
        text = _smoothness_text(f)
        ax.set_title(label + ("\n" + text if text else ""), fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", framealpha=0.9, fontsize=8)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle("Control input: depth-plane deflection (cf. the paper's Fig. 5)\n" + subtitle, fontsize=10)
    save(fig, path)


def plot_adaptation(result, path, subtitle, k_bounds=None, epsilon=None, k_name="k_hat", s_name="S",
                    k_unit="1/m", s_unit="m/s"):
    """k_hat, the weight norms, b_hat and the sliding surface of the ACTIVE structure (depth law:
    k_hat, S; pitch cascade: k_hat_t, S_t)."""
    plt = _pyplot()
    t = result["time"]
    c = lambda name: result[CONTROLLER_PREFIX + name]  # noqa: E731
    fig, ax = plt.subplots(4, 1, sharex=True, figsize=(8, 10))
    ax[0].plot(t, c(k_name), color="C0", label=k_name)
    if k_bounds:
        for b, lab in zip(k_bounds, ("lower bound", "upper bound")):
            ax[0].axhline(b, color="0.5", linewidth=0.8, linestyle=":")
            ax[0].annotate(lab, (t[-1], b), fontsize=8, ha="right", va="bottom", color="0.4")
    ax[0].set_ylabel(f"{k_name} [{k_unit}]")
    ax[1].plot(t, c("norm_W_ih"), label="||W_ih||")
    ax[1].plot(t, c("norm_W_ho"), label="||W_ho||")
    ax[1].set_ylabel("weight norms")
    for i in range(1, 5):
        ax[2].plot(t, c(f"b_hat_{i}"), label=f"b_hat_{i}")
    ax[2].set_ylabel("b_hat")
    ax[3].plot(t, c(s_name), color="C4", linewidth=0.8, label=s_name)
    if epsilon:
        for s in (-1, 1):
            ax[3].axhline(s * epsilon, color="0.5", linewidth=0.8, linestyle=":")
    ax[3].set_ylabel(f"{s_name} [{s_unit}]")
    ax[3].set_xlabel("time [s]")
    finish(fig, ax, "Adaptation: k_hat, NN weight norms, b_hat, sliding surface\n" + subtitle, path)


def plot_doublet(result, path, title):
    plt = _pyplot()
    t = result["time"]
    deg = DEG
    fig, ax = plt.subplots(4, 1, sharex=True, figsize=(8, 9))
    ax[0].step(t, result["delta_e"] * deg, where="post", color="k")
    ax[0].set_ylabel("delta_e [deg]")
    ax[1].plot(t, result["y_e"], color="C0")
    ax[1].set_ylabel("y_e [m] (down)")
    ax[1].invert_yaxis()
    ax[2].plot(t, result["theta"] * deg, label="theta")
    ax[2].plot(t, result["alpha"] * deg, label="alpha")
    ax[2].plot(t, result["Theta"] * deg, label="Theta", linestyle="--")
    ax[2].set_ylabel("angle [deg]")
    ax[2].legend(loc="best")
    ax[3].plot(t, result["v"], color="C3")
    ax[3].set_ylabel("v [m/s]")
    ax[3].set_xlabel("time [s]")
    ax[3].ticklabel_format(axis="y", useOffset=False)
    if np.ptp(result["v"]) < 1e-2:  # a nearly constant speed: keep the axis readable
        mid = float(np.mean(result["v"]))
        ax[3].set_ylim(mid - 0.01, mid + 0.01)
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.suptitle(title)
    save(fig, path)


def plot_monte_carlo(path, table, passed, errored, ranked, title, settled_tolerance, settled=None):
    """passed: the runs that passed (settled and smooth); settled (optional): those that settled, so
    that a settled run that failed (chattered) is shown apart from one that did not settle."""
    plt = _pyplot()
    passed = np.asarray(passed, dtype=bool)
    errored = np.asarray(errored, dtype=bool)
    settled = passed if settled is None else np.asarray(settled, dtype=bool)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 5))
    cx, cy = ranked[0][2], ranked[1][2] if len(ranked) > 1 else ranked[0][2]
    x, y = np.asarray(table[cx]), np.asarray(table[cy])
    failed = ~settled & ~errored
    rough = settled & ~passed & ~errored
    ax1.scatter(x[passed], y[passed], s=14, c="tab:green", marker="o",
                label=f"{'settled' if settled is passed else 'settled and smooth'} ({passed.sum()})")
    if rough.any():
        ax1.scatter(x[rough], y[rough], s=18, c="tab:orange", marker="^", label=f"settled, not smooth ({rough.sum()})")
    ax1.scatter(x[failed], y[failed], s=40, c="tab:red", marker="x", label=f"not settled ({failed.sum()})", zorder=3)
    if errored.any():
        ax1.scatter(x[errored], y[errored], s=30, c="k", marker="s", label=f"raised ({errored.sum()})", zorder=3)
    r = {col: rr for _, rr, col in ranked}

    def label(col):
        kind = "factor on " + col[len("factor_"):] if col.startswith("factor_") else "disturbance " + col
        return f"{kind} (r = {r[col]:+.2f})" if not math.isnan(r[col]) else kind

    ax1.set_xlabel(label(cx))
    ax1.set_ylabel(label(cy))
    if math.isnan(ranked[0][1]):
        ax1.set_title("pass/fail over the first two factors\n(one outcome for all runs: no correlation)", fontsize=10)
    else:
        ax1.set_title("pass/fail over the two drawn quantities most correlated\nwith passing (point-biserial r)",
                      fontsize=10)
    ax1.grid(True, alpha=0.3)
    ax1.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=4, fontsize=8, framealpha=0.9)

    # the settling criterion's figure when the table has it, else the final error
    err_col = "max_err_50_60_m" if "max_err_50_60_m" in table else "final_error_m"
    err = np.abs(np.asarray(table[err_col], dtype=float))
    ok = np.isfinite(err)
    pos = err[ok & (err > 0)]
    if len(pos):
        lo, hi = pos.min(), pos.max()
        if hi <= lo:
            lo, hi = lo / 2, hi * 2
        bins = np.logspace(np.log10(lo), np.log10(hi), 40)
        data = [err[settled & ok & (err > 0)], err[~settled & ok & (err > 0)]]
        ax2.hist(data, bins=bins, stacked=True, color=["tab:green", "tab:red"], label=["settled", "not settled"])
        ax2.set_xscale("log")
        ax2.set_yscale("log")  # so that a few failing runs show beside hundreds of passing ones
        ax2.axvline(settled_tolerance, color="0.3", linestyle=":", linewidth=1,
                    label=f"{settled_tolerance:g} m")
        ax2.legend(loc="best", fontsize=8)
    else:
        ax2.text(0.5, 0.5, "no finite error", ha="center", va="center", transform=ax2.transAxes)
    if err_col == "max_err_50_60_m":
        ax2.set_xlabel("max |y_e - y_cmd| over 50-60 s [m]")
        what = "settling error"
    else:
        ax2.set_xlabel("|y_e(60 s) - y_cmd| [m]")
        what = "final error"
    ax2.set_ylabel("runs (log)")
    ax2.set_title(what + (f" ({(~ok).sum()} runs without one)" if (~ok).any() else ""), fontsize=10)
    ax2.grid(True, alpha=0.3)
    fig.suptitle(title, fontsize=10)
    save(fig, path, dpi=110)
