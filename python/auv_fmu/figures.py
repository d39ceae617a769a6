"""The figures of the tools: the case study's depth, fin and adaptation plots (cf. the paper's
Figs. 4 and 5), the plant's doublet response and the Monte Carlo study's pass/fail map. matplotlib
(Agg backend) is imported on first use."""

import math

import numpy as np

from .master import CONTROLLER_PREFIX, PLANT_PREFIX
from .metrics import DEG


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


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


def plot_depth(result, m, path, subtitle):
    plt = _pyplot()
    t = result["time"]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(t, result[PLANT_PREFIX + "y_e"], label="y_e (depth)", color="C0")
    ax.plot(t, result[CONTROLLER_PREFIX + "y_ref"], label="y_ref (filtered reference y_em)", color="C1", linestyle="--")
    ax.axhline(m["y_cmd"], color="0.5", linewidth=0.8, linestyle=":", label=f"command {m['y_cmd']:g} m")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("depth y_e [m] (positive down)")
    ax.set_title("Depth response of the AUV (cf. the paper's Fig. 4)\n" + subtitle, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_delta_e(result, path, subtitle):
    plt = _pyplot()
    t = result["time"]
    d = result[CONTROLLER_PREFIX + "delta_e"] * DEG
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.step(t, d, where="post", color="k", linewidth=0.6, label="delta_e (held over each step)")
    ax.plot(t, moving_average(t, d, 1.0), color="C3", linewidth=1.5, label="1 s moving average")
    lim = float(max(abs(d.min()), abs(d.max())))
    for s in (-1, 1):
        ax.axhline(s * lim, color="0.5", linewidth=0.8, linestyle=":")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("delta_e [deg]")
    ax.set_title("Control input: depth-plane deflection (cf. the paper's Fig. 5)\n" + subtitle, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", framealpha=0.9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_adaptation(result, path, subtitle, k_bounds=None, epsilon=None):
    plt = _pyplot()
    t = result["time"]
    c = lambda name: result[CONTROLLER_PREFIX + name]  # noqa: E731
    fig, ax = plt.subplots(4, 1, sharex=True, figsize=(8, 10))
    ax[0].plot(t, c("k_hat"), color="C0", label="k_hat")
    if k_bounds:
        for b, lab in zip(k_bounds, ("k_min", "k_max")):
            ax[0].axhline(b, color="0.5", linewidth=0.8, linestyle=":")
            ax[0].annotate(lab, (t[-1], b), fontsize=8, ha="right", va="bottom", color="0.4")
    ax[0].set_ylabel("k_hat [1/m]")
    ax[1].plot(t, c("norm_W_ih"), label="||W_ih||")
    ax[1].plot(t, c("norm_W_ho"), label="||W_ho||")
    ax[1].set_ylabel("weight norms")
    for i in range(1, 5):
        ax[2].plot(t, c(f"b_hat_{i}"), label=f"b_hat_{i}")
    ax[2].set_ylabel("b_hat")
    ax[3].plot(t, c("S"), color="C4", linewidth=0.8, label="S")
    if epsilon:
        for s in (-1, 1):
            ax[3].axhline(s * epsilon, color="0.5", linewidth=0.8, linestyle=":")
    ax[3].set_ylabel("S [m/s]")
    ax[3].set_xlabel("time [s]")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(loc="best", fontsize=8)
    fig.suptitle("Adaptation: k_hat, NN weight norms, b_hat, sliding surface\n" + subtitle, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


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
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_monte_carlo(path, table, passed, errored, ranked, title, settled_tolerance):
    plt = _pyplot()
    passed = np.asarray(passed, dtype=bool)
    errored = np.asarray(errored, dtype=bool)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 5))
    cx, cy = ranked[0][2], ranked[1][2] if len(ranked) > 1 else ranked[0][2]
    x, y = np.asarray(table[cx]), np.asarray(table[cy])
    failed = ~passed & ~errored
    ax1.scatter(x[passed], y[passed], s=14, c="tab:green", marker="o", label=f"settled ({passed.sum()})")
    ax1.scatter(x[failed], y[failed], s=22, c="tab:red", marker="x", label=f"not settled ({failed.sum()})")
    if errored.any():
        ax1.scatter(x[errored], y[errored], s=22, c="k", marker="s", label=f"raised ({errored.sum()})")
    r = {col: rr for _, rr, col in ranked}

    def label(col):
        kind = "factor on " + col[len("factor_"):] if col.startswith("factor_") else "disturbance " + col
        return f"{kind} (r = {r[col]:+.2f})" if not math.isnan(r[col]) else kind

    ax1.set_xlabel(label(cx))
    ax1.set_ylabel(label(cy))
    if math.isnan(ranked[0][1]):
        ax1.set_title("pass/fail over the first two factors\n(one outcome for all runs: no correlation)", fontsize=10)
    else:
        ax1.set_title("pass/fail over the two drawn quantities most correlated\nwith settling (point-biserial r)",
                      fontsize=10)
    ax1.grid(True, alpha=0.3)
    ax1.legend(loc="best", fontsize=8, framealpha=0.9)

    err = np.abs(np.asarray(table["final_error_m"], dtype=float))
    ok = np.isfinite(err)
    pos = err[ok & (err > 0)]
    if len(pos):
        lo, hi = pos.min(), pos.max()
        if hi <= lo:
            lo, hi = lo / 2, hi * 2
        bins = np.logspace(np.log10(lo), np.log10(hi), 40)
        data = [np.abs(np.asarray(table["final_error_m"]))[passed & ok & (err > 0)],
                np.abs(np.asarray(table["final_error_m"]))[~passed & ok & (err > 0)]]
        ax2.hist(data, bins=bins, stacked=True, color=["tab:green", "tab:red"], label=["settled", "not settled"])
        ax2.set_xscale("log")
        ax2.axvline(settled_tolerance, color="0.3", linestyle=":", linewidth=1,
                    label=f"{settled_tolerance:g} m")
        ax2.legend(loc="best", fontsize=8)
    else:
        ax2.text(0.5, 0.5, "no finite final error", ha="center", va="center", transform=ax2.transAxes)
    ax2.set_xlabel("|y_e(60 s) - y_cmd| [m]")
    ax2.set_ylabel("runs")
    ax2.set_title("final error" + (f" ({(~ok).sum()} runs without one)" if (~ok).any() else ""), fontsize=10)
    ax2.grid(True, alpha=0.3)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
