"""The figures of a report: each controller's trajectory on its shown seed, and the primary
metric of every seed per controller.

Axes carry the plant's signal labels and units (:attr:`Plant.output_labels
<ideomotor_ctrl.plants.Plant>`, ``input_labels``) and time in seconds where the plant has a
sample time.  The y and u ranges are those of the controllers that work; a failing one (the
report's rule: it did not finish, its output runs away, or its error is above the reference's
amplitude) is drawn dotted, clipped to them, and marked in the legend below the panels.
Drawn with matplotlib's Agg backend, returned as PNG bytes.

Examples
--------
>>> colours(["idrnn", "pid"])
{'idrnn': '#1f77b4', 'pid': '#ff7f0e'}
"""

from __future__ import annotations

import io
import math

import numpy as np

from ..plotting import time_axis, time_label

ZOOM = 300  # ticks shown in the close-up panel
LEGEND_SIZE = 9


def colours(labels: list[str]) -> dict[str, str]:
    """One colour per controller label, in scenario order (matplotlib's tab10)."""
    tab10 = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
             "#7f7f7f", "#bcbd22", "#17becf"]
    return {lab: tab10[i % len(tab10)] for i, lab in enumerate(labels)}


def _png(fig) -> bytes:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80)
    plt.close(fig)
    return buf.getvalue()


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _stride(n: int, points: int = 2000) -> int:
    return max(1, n // points)


def _works(meta: dict, primary: str, worst: float) -> bool:
    """Finished, its output not running away and its error not above ``worst``."""
    return (meta["status"] == "finished" and not meta.get("running_away", False)
            and meta.get("metrics", {}).get(primary, 0.0) <= worst)


def _range(values: list[np.ndarray], pad_share: float, floor: float) -> tuple[float, float]:
    """A padded range covering 0.5 to 99.5 % of the finite ``values``."""
    ok = np.concatenate([v[np.isfinite(v)] for v in values]) if values else np.zeros(0)
    if not ok.size:
        return -1.0, 1.0
    lo, hi = (float(v) for v in np.percentile(ok, [0.5, 99.5]))
    pad = max(pad_share * (hi - lo), floor)
    return lo - pad, hi + pad


def trajectory_figure(plant, runs: dict[str, tuple[dict, dict, int]], cols: dict[str, str],
                      signals: tuple[str, str, object], worst: float = math.inf) -> bytes:
    """Output and reference (whole run and its last ticks), the applied action and, where the
    scenario has one, the sliding index, of each controller on its shown seed.

    ``runs`` maps a controller label to ``(arrays, meta, seed)``; ``signals`` is ``(output
    label, action label, dt)`` of the plant; a run whose primary metric exceeds ``worst``
    fails (the report's rule) and is drawn clipped to the others' range."""
    plt = _pyplot()
    y_label, u_label, dt = signals
    n_all = max(len(a["r"]) for a, _, _ in runs.values())
    if n_all == 0:  # every run ended before its first tick was recorded: its status says why
        fig, ax = plt.subplots(1, 1, figsize=(8, 1.0))
        ax.axis("off")
        ax.text(0.5, 0.5, "no run recorded a tick: "
                + "; ".join(f"{lab} {meta['status']}" for lab, (_, meta, _) in runs.items()),
                ha="center", va="center", fontsize=LEGEND_SIZE, wrap=True)
        return _png(fig)
    window = plant.metrics["window"]
    n_panels = 4 if window > 0 else 3
    fig, axes = plt.subplots(n_panels, 1, figsize=(8, 2.1 * n_panels + 0.8 + 0.2 * len(runs)))
    t_all = time_axis(dt, n_all)
    z = slice(max(0, n_all - ZOOM), n_all)
    y_ok, u_ok, refs = [], [], []
    for lab, (arrays, meta, seed) in runs.items():
        y, u, r = arrays["y"][:, 0], arrays["u"][:, 0], arrays["r"][:, 0]
        t = t_all[: len(y)]
        s = _stride(len(y))
        fails = not _works(meta, plant.metrics["primary"], worst)
        what = (f"{meta['status']} at {len(y)}" if meta["status"] != "finished" else
                "runs away" if meta.get("running_away") else "failed")
        tag = f"{lab} (seed {seed}" + (f", {what}, dotted)" if fails else ")")
        style = {"color": cols[lab], "ls": ":" if fails else "-"}
        axes[0].plot(t[::s], y[::s], lw=0.8, label=tag, **style)
        axes[1].plot(t[z][: len(y[z])], y[z], lw=1.0, **style)
        axes[2].plot(t[::s], u[::s], lw=0.6, **style)
        if not fails:
            y_ok.append(y)
            u_ok.append(u)
            if window > 0:
                _index_line(axes[3], plant, y, r, t, cols[lab])
        refs.append(r)
    r_all = max(refs, key=len)
    s = _stride(len(r_all))
    axes[0].plot(t_all[: len(r_all)][::s], r_all[::s], "k--", lw=0.7, label="reference")
    axes[1].plot(t_all[z][: len(r_all[z])], r_all[z], "k--", lw=0.8)
    axes[1].set_xlim(t_all[z.start], t_all[z.stop - 1])
    lo, hi = _range([r_all] + y_ok, 0.1, 0.05 * max(float(np.ptp(r_all)), 1e-3))
    for ax in axes[:2]:
        ax.set_ylim(lo, hi)
    axes[2].set_ylim(*_range(u_ok, 0.2, 1e-3))
    axes[0].set_ylabel(y_label)
    fig.legend(*axes[0].get_legend_handles_labels(), fontsize=LEGEND_SIZE, ncol=2,
               loc="lower center", frameon=False)
    axes[1].set_ylabel(f"{y_label},\nlast {ZOOM} ticks")
    axes[2].set_ylabel(f"{u_label}, applied")
    if window > 0:
        axes[3].set_ylabel(f"index over {window} ticks\n(units of the output)")
    for ax in axes:
        ax.set_xlabel(time_label(dt))
    rows = (len(runs) + 2) // 2
    fig.tight_layout(rect=(0, 0.035 * rows + 0.01, 1, 1))
    return _png(fig)


def _index_line(ax, plant, y, r, t, colour) -> None:
    """The sliding mean of ``|r[k] - y[k + delay]|`` over the scenario's window."""
    window, d = plant.metrics["window"], plant.metrics["delay"]
    e = np.abs(r[: len(r) - d] - y[d:]) if d else np.abs(r - y)
    if len(e) < window:
        return
    c = np.concatenate([[0.0], np.cumsum(e)])
    idx = (c[window:] - c[:-window]) / window
    ki = np.arange(window - 1 + d, window - 1 + d + len(idx))
    si = _stride(len(idx))
    ax.semilogy(t[ki[::si]], np.maximum(idx[::si], 1e-12), color=colour, lw=1)


def metric_label(plant, y_label: str) -> str:
    """What the primary metric of ``plant`` is, in words and units."""
    m = plant.metrics
    unit = y_label[y_label.rfind("(") + 1: -1] if y_label.endswith(")") else ""
    unit = "" if unit == "dimensionless" else f" ({unit})"
    if m["primary"] == "mae_last":
        return f"mean |r - y| over the last {m['last']} ticks{unit}"
    return m["primary"] + unit


def distribution_figure(plant, metas: list[dict], controllers, cols: dict[str, str],
                        y_label: str = "y") -> bytes:
    """The primary metric of every seed per controller (log scale), failures on top."""
    plt = _pyplot()
    primary = plant.metrics["primary"]
    fig, ax = plt.subplots(figsize=(8, 3.4))
    labels = [c.label for c in controllers if c.runs_on(plant.label)]
    mine = [m for m in metas if m["task"]["plant"]["label"] == plant.label]
    finite_all = [m["metrics"][primary] for m in mine
                  if math.isfinite(m["metrics"][primary]) and m["metrics"][primary] > 0]
    top = 10 * max(finite_all) if finite_all else 1.0
    bottom = min(finite_all) / 10 if finite_all else 1e-3
    for i, lab in enumerate(labels):
        vals = np.array([m["metrics"][primary] for m in mine
                         if m["task"]["controller"]["label"] == lab], dtype=float)
        ok = np.maximum(vals[np.isfinite(vals)], bottom)
        jitter = np.linspace(-0.15, 0.15, max(len(ok), 1))[: len(ok)]
        ax.scatter(i + jitter, ok, s=14, color=cols[lab], alpha=0.8, zorder=3)
        if len(ok):
            ax.boxplot([ok], positions=[i], widths=0.5, showfliers=False, zorder=2,
                       medianprops={"color": "k"})
        n_fail = int(np.sum(~np.isfinite(vals)))
        if n_fail:
            ax.scatter([i], [top], marker="x", s=40, color=cols[lab], zorder=3)
            ax.annotate(f"{n_fail} failed", (i, top), textcoords="offset points",
                        xytext=(6, -3), fontsize=LEGEND_SIZE)
    for thr in plant.metrics["success"]:
        ax.axhline(thr, color="0.6", lw=0.6, ls=":")
    if "value" in plant.paper:
        ax.axhline(float(plant.paper["value"]), color="k", lw=0.8, ls="--",
                   label=f"paper ({plant.paper.get('figure', '')}, one draw)")
        ax.legend(fontsize=LEGEND_SIZE, loc="lower right")
    ax.set_yscale("log")
    ax.set_ylim(bottom, top * 3)
    ax.set_xticks(range(len(labels)), labels, fontsize=LEGEND_SIZE, rotation=20)
    ax.set_xlim(-0.6, len(labels) - 0.4)
    ax.set_xlabel("controller (one dot per seed; dotted lines: the success thresholds)")
    ax.set_ylabel(metric_label(plant, y_label))
    fig.tight_layout()
    return _png(fig)


__all__ = ["ZOOM", "colours", "distribution_figure", "metric_label", "trajectory_figure"]
