"""
Why the instantaneous IDRNN fails on the oscillator and the delayed one succeeds
================================================================================

The plant is the paper's linear oscillator (docs/plants.rst section 2): two components that
rotate into each other, and one action that pushes both the same way.  What an action does
to the output depends on *when* one looks:

- one tick later the output has moved a little in the action's direction;
- a dozen ticks later the rotation has turned the push around, and the output moves the
  *other* way, about as far.

The instantaneous IDRNN (Algorithm 2) learns and inverts the one-tick effect: to move the
output by a given amount next tick it asks for a large action, whose later, opposite effect
the next ticks must then undo with larger actions still.  In transfer-function terms the
output has a zero at 1.045, outside the unit circle, and a one-step inverse grows 1.045 times
a tick.  The delayed IDRNN (Algorithm 3) learns what an action does over ``delay`` ticks and
chooses actions for the reference that far ahead (``simulate`` gives it that preview), so it
sees the whole response before it acts.  ``IDRNN.for_plant`` reads the zero off the plant's
step response (``ic.protocols.unstable_zero``) and chooses ``delay`` 23 itself, the ticks over
which that zero's mode grows e-fold (the paper used 20); ``delay=0`` asks for Algorithm 2.

What to see: the impulse response changes sign after a dozen ticks (left); the instantaneous
IDRNN's error grows by orders of magnitude while the delayed one's falls (right).
"""

# %%
# The plant's impulse response, through python-control
# ----------------------------------------------------
import control
import matplotlib.pyplot as plt
import numpy as np

import ideomotor_ctrl as ic

plant = ic.plants.make("linear-oscillator")
sys = plant.to_iosystem(name="oscillator")
pulse = np.zeros((1, 60))
pulse[0, 0] = 1.0
impulse = control.input_output_response(sys, np.arange(60), pulse, X0=plant.x0)
h = np.asarray(impulse.outputs).ravel()  # y[k] after u[0] = 1
first_negative = int(np.argmax(h < 0))
print(f"impulse response: y[1] = {h[1]:+.3f}, first negative at k = {first_negative}, "
      f"most negative {h.min():+.3f} at k = {int(np.argmin(h))}")

# %%
# The two IDRNNs on the oscillator
# --------------------------------
STEPS = 3000
reference = ic.targets.sine(period=100)
print(f"the zero outside the unit circle: {ic.protocols.unstable_zero(plant):.3f}")
delayed_ctrl = ic.IDRNN.for_plant(plant, seed=0)  # Algorithm 3, delay from the zero
runs = {
    "instantaneous (Algorithm 2)": ic.simulate(plant, ic.IDRNN.for_plant(plant, seed=0, delay=0),
                                               reference, steps=STEPS),
    f"delayed, delay={delayed_ctrl.delay} (Algorithm 3)": ic.simulate(plant, delayed_ctrl,
                                                                     reference, steps=STEPS),
}
errors = {}
for label, run in runs.items():
    errors[label] = run.mae(last=100)
    print(f"{label}: status {run.status}, mean |y - r| over the last 100 ticks "
          f"{errors[label]:.3g}, largest |u| {np.abs(run.u).max():.3g}")

fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
ax[0].stem(np.arange(60), h, basefmt="k-")
ax[0].set(xlabel="time after a unit action pulse (ticks)", ylabel="output y (a.u.)",
          title="impulse response of the oscillator")
k = np.arange(STEPS)
for label, run in runs.items():
    ax[1].semilogy(k, np.abs(run.y[:, 0] - run.r[:, 0]) + 1e-12, lw=0.6, label=label)
ax[1].set(xlabel="time k (ticks)", ylabel="tracking error |y - r| (a.u.)",
          title="IDRNN on the linear oscillator")
ax[1].legend(fontsize=8)
fig.tight_layout()

# %%
# What the example says, checked
# ------------------------------
instantaneous, delayed = errors.values()
assert h[1] > 0 and h.min() < -0.5 * h[1], h[:10]
assert delayed < 0.05 and instantaneous > 100 * delayed, errors
