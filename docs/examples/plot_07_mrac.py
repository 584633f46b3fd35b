"""
An adaptive network against model-reference adaptive control
============================================================

The plant is the textbook first-order lag ``G(s) = b / (s + a)`` with ``a = 1``, ``b = 2``
(Astrom and Wittenmark, *Adaptive Control*, example 5.2), sampled at 0.1 s with
``control.sample_system`` and made a plant by :func:`ideomotor_ctrl.plants.from_iosystem`.
Two references: the textbook's square wave of +-1 and 20 s period, and the paper's sine (here
of 10 s period).

Model-reference adaptive control (MRAC, :class:`ideomotor_ctrl.controllers.mrac.MRAC`) with the
MIT rule asks the plant to behave like a reference model ``G_m(s) = a_m / (s + a_m)``,
``a_m = 2``: the control law ``u = theta_1 r - theta_2 y`` has two gains, adapted by the
gradient of the squared model error ``e = y - y_m``,

.. math::

   \\dot\\theta_1 = -\\gamma\\, e \\,\\frac{a_m}{s + a_m} r, \\qquad
   \\dot\\theta_2 = \\gamma\\, e \\,\\frac{a_m}{s + a_m} y,

whose ideal values are ``theta_1 = a_m / b`` and ``theta_2 = (a_m - a) / b`` in continuous
time; for the sampled plant ``y[k+1] = a_d y[k] + b_d u[k]`` and the sampled model they are
:func:`~ideomotor_ctrl.controllers.mrac.matching_parameters`.  MRAC knows the plant's structure
(first order, the sign of ``b``) and is told what response to aim for; the IDRNN knows neither
and aims at the reference itself.

What to see: on the square wave MRAC's gains converge to their ideal values and its output to
the model's response, which lags every edge by the model's time constant; the IDRNN aims at
the next tick's reference, and a jump of the reference asks for more than the actuator gives,
so for a few ticks after each edge its action swings between the limits; the two end at
about the same distance from the square wave.  On the sine the IDRNN's one-step inverse of
this linear plant is exact, where MRAC follows its model, whose response lags and shrinks the
sine: each method is best at what it was built for.
"""

# %%
# The plant and the MRAC controller
# ---------------------------------
import control
import matplotlib.pyplot as plt
import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl.controllers.mrac import MRAC, matching_parameters

A, B, A_M, GAMMA, DT, STEPS = 1.0, 2.0, 2.0, 1.0, 0.1, 4000
lag = control.ss(control.sample_system(control.tf([B], [1.0, A]), DT), name="lag")
plant = ic.plants.from_iosystem(lag, u_min=-10, u_max=10)
references = {"square wave, 20 s": ic.targets.steps([1.0, -1.0], duration=100),
              "sine, 10 s": ic.targets.sine(period=100)}

# %%
# Run both on both references
# ---------------------------
a_d, b_d = float(lag.A[0, 0]), float(lag.C[0, 0] * lag.B[0, 0])  # the sampled plant
ideal = matching_parameters(a_d, b_d, model_time_constant=1.0 / A_M, dt=DT)
print(f"sampled plant: a_d = {a_d:.4f}, b_d = {b_d:.4f}; ideal gains {ideal[0]:.3f}, "
      f"{ideal[1]:.3f} (continuous time: {A_M / B:.3f}, {(A_M - A) / B:.3f})")
last = slice(STEPS - 1000, STEPS)
results = {}
for name, reference in references.items():
    mrac = MRAC.for_plant(plant, rule="mit", gamma=GAMMA, model_time_constant=1.0 / A_M)
    run_mrac = ic.simulate(plant, mrac, reference, steps=STEPS,
                           record=("y_m", "theta_1", "theta_2"))
    model, theta_1, theta_2 = (run_mrac.signals[k][:, 0] for k in ("y_m", "theta_1",
                                                                  "theta_2"))
    run_idrnn = ic.simulate(plant, ic.IDRNN.for_plant(plant, seed=0), reference, steps=STEPS)
    results[name] = {"mrac": run_mrac, "idrnn": run_idrnn, "model": model,
                     "theta": (theta_1, theta_2),
                     "model error": float(np.mean(np.abs(run_mrac.y[last, 0] - model[last]))),
                     "mrac |y - r|": run_mrac.mae(last=1000),
                     "idrnn |y - r|": run_idrnn.mae(last=1000)}
    print(f"{name}: MRAC gains at the end theta_1 {theta_1[-1]:.3f} (ideal {ideal[0]:.3f}), "
          f"theta_2 {theta_2[-1]:.3f} (ideal {ideal[1]:.3f})")
    print(f"{name}, last 100 s: MRAC mean |y - y_m| {results[name]['model error']:.2e}; "
          f"mean |y - r|: MRAC {results[name]['mrac |y - r|']:.2e}, IDRNN "
          f"{results[name]['idrnn |y - r|']:.2e}")

# %%
# Figure
# ------
seconds = np.arange(STEPS) * DT
fig, ax = plt.subplots(3, 2, figsize=(12, 8), sharex=True)
for column, (name, res) in enumerate(results.items()):
    top, middle, bottom = ax[:, column]
    top.plot(seconds, res["mrac"].r[:, 0], "k", lw=0.8, label="reference r")
    top.plot(seconds, res["model"], "k:", lw=1, label="reference model y_m")
    top.plot(seconds, res["mrac"].y[:, 0], lw=0.8, label="y, MRAC (MIT rule)")
    top.plot(seconds, res["idrnn"].y[:, 0], lw=0.8, label="y, IDRNN")
    top.set(ylabel="plant output y (a.u.)", ylim=(-2, 2), title=f"2 / (s + 1), {name}")
    top.legend(loc="upper right", fontsize=6, ncol=2)
    middle.plot(seconds, res["mrac"].u[:, 0], lw=0.6, label="MRAC")
    middle.plot(seconds, res["idrnn"].u[:, 0], lw=0.6, label="IDRNN")
    middle.set(ylabel="action u (a.u.)", ylim=(-10.5, 10.5))
    middle.legend(loc="upper right", fontsize=6)
    bottom.plot(seconds, res["theta"][0], label="theta_1 (feedforward)")
    bottom.plot(seconds, res["theta"][1], label="theta_2 (feedback)")
    for value in ideal:
        bottom.axhline(value, color="grey", lw=0.6, ls="--")
    bottom.set(xlabel="time (s)", ylabel="MRAC gains (1)")
    bottom.legend(loc="lower right", fontsize=6)
fig.tight_layout()

# %%
# What the example says, checked
# ------------------------------
square, sine = results.values()
theta_1, theta_2 = square["theta"]
assert abs(theta_1[-1] - ideal[0]) < 0.02 * ideal[0] and abs(theta_2[-1] - ideal[1]) < 0.02
assert square["model error"] < 0.01 and square["idrnn |y - r|"] < 1.5 * square["mrac |y - r|"]
assert sine["idrnn |y - r|"] < 0.01 * sine["mrac |y - r|"], sine
