"""Figures of runs (matplotlib, imported lazily with the Agg backend).

Colours follow the paper's figures: plant states grey, measurement ``y`` blue, action ``u``
red, reference ``r`` green; the IDRNN's perception orange and future prediction cyan.
"""

from __future__ import annotations

import numpy as np

COLOURS = {"x": "0.7", "y": "tab:blue", "u": "tab:red", "r": "tab:green",
           "perception": "tab:orange", "future": "tab:cyan", "prediction": "tab:purple"}


def pyplot():
    """``matplotlib.pyplot`` on the non-interactive Agg backend."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def time_axis(dt, n: int) -> np.ndarray:
    """The times of ``n`` ticks: seconds where ``dt`` is a number, else tick numbers.

    Examples
    --------
    >>> time_axis(2.0, 3).tolist(), time_label(2.0), time_label(True)
    ([0.0, 2.0, 4.0], 'time (s)', 'tick')
    """
    step = 1.0 if dt is True or dt is None else float(dt)
    return np.arange(n) * step


def time_label(dt) -> str:
    """The label of the time axis (:func:`time_axis`)."""
    return "tick" if dt is True or dt is None else "time (s)"


def plot_run(run, ax=None, *, plant=None, states: bool = True, signals=(),
             title: str | None = None, start: int = 0, stop: int | None = None):
    """Plot one run like the paper's figures 2 to 6: states, ``y``, ``u`` and ``r``.

    Parameters
    ----------
    run : SimulationResult
        The run (its ``x`` is drawn when it was recorded and ``states`` is true).
    ax : matplotlib Axes, optional
        Where to draw (a new figure otherwise).
    plant : Plant, optional
        The plant of the run: its signal labels and units name the curves, and time is in
        seconds where it has a sample time (ticks otherwise).
    states : bool
        Draw the recorded plant states (grey).
    signals : sequence of str
        Recorded controller signals to add (``"perception"``, ``"future"``).
    title : str, optional
        Axes title.
    start, stop : int
        Tick range.

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> plant = ic.plants.make("heating-tank")
    >>> run = ic.simulate(plant, ic.PID(kp=0.2, ki=0.01, dt=plant.dt, direction=-1), 30.0, 50)
    >>> ax = plot_run(run, plant=plant)
    >>> ax.get_xlabel(), ax.get_legend().get_texts()[0].get_text()
    ('time (s)', 'u: hot-water flow (L/min)')
    """
    plt = pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.2))
    y_label = plant.output_labels[0] if plant is not None else "measurement"
    u_label = plant.input_labels[0] if plant is not None else "action"
    dt = getattr(plant, "dt", True)
    sl = slice(start, stop)
    k = time_axis(dt, len(run.y))[sl]
    if states and run.x is not None:
        ax.plot(k, run.x[sl, : min(run.x.shape[1], 10)], color=COLOURS["x"], lw=0.6)
    ax.plot(k, run.u[sl, 0], color=COLOURS["u"], lw=0.7, label=f"u: {u_label}")
    for name in signals:
        if name in run.signals and not np.isnan(run.signals[name]).all():
            ax.plot(k, run.signals[name][sl, 0], color=COLOURS.get(name, "k"), lw=0.8,
                    label=name)
    ax.plot(k, run.r[sl, 0], color=COLOURS["r"], lw=1.0, ls="--", label="r: reference")
    ax.plot(k, run.y[sl, 0], color=COLOURS["y"], lw=1.0, label=f"y: {y_label}")
    ax.set_xlabel(time_label(dt))
    ax.set_ylabel("signal (units in the legend)")
    ax.legend(loc="upper right", fontsize=8, ncol=2)
    if title:
        ax.set_title(title, fontsize=9)
    return ax
