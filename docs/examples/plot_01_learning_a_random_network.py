"""
A network learns to control a network it knows nothing about
=============================================================

The plant is one draw of the paper's random network ``rnn-oscillatory`` (docs/plants.rst
section 1): five neurons with random weights, one input and one output, oscillating on its own.
The controller is the IDRNN with its default parameters, a reservoir of 100 neurons that is
told nothing of the plant: not its equations, not its size, not even the sign of its gain.

It learns in two stages, both online, a tick at a time:

1. the *perception* (the paper's ``W^{pr}``) learns to predict the plant's next output from the
   reservoir's activity; for its first 500 ticks (``warmup=500``) the network only babbles
   (random actions) and watches what they do;
2. the *motor area* (``W^{ar}``) then learns to choose the action whose predicted effect is the
   reference, the ideomotor principle (docs/concepts.rst).

What to see: the prediction error falls during the babbling, before any control is attempted;
when the motor area switches on (grey line) the tracking error falls by orders of magnitude
within a few hundred ticks.
"""

# %%
# Run the loop
# ------------
# ``record=("prediction",)`` keeps the network's prediction of each output, made before the
# output was seen.
import matplotlib.pyplot as plt
import numpy as np

import ideomotor_ctrl as ic

STEPS, WARMUP = 3000, 500
plant = ic.plants.make("rnn-oscillatory", seed=3)
ctrl = ic.IDRNN.for_plant(plant, seed=0, warmup=WARMUP)
run = ic.simulate(plant, ctrl, ic.targets.sine(period=100), steps=STEPS, record=("prediction",))

k = np.arange(STEPS)
y, r, u = run.y[:, 0], run.r[:, 0], run.u[:, 0]
prediction_error = np.abs(y - run.signals["prediction"][:, 0])
tracking_error = np.abs(y - r)

# %%
# Prediction first, control second
# --------------------------------
# Errors are drawn on a log scale, smoothed over 20 ticks (a moving mean).


def moving_mean(x: np.ndarray, width: int = 20) -> np.ndarray:
    """Mean of ``x`` over the ``width`` ticks up to each tick."""
    c = np.cumsum(np.insert(x, 0, 0.0))
    out = np.empty_like(x)
    out[:width] = c[1:width + 1] / np.arange(1, width + 1)
    out[width:] = (c[width + 1:] - c[1:-width]) / width
    return out


fig, ax = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
ax[0].plot(k, r, "k--", lw=1, label="reference r")
ax[0].plot(k, y, lw=0.8, label="plant output y")
ax[0].set(ylabel="network output y (a.u.)",
          title="IDRNN on rnn-oscillatory (seed 3)")
ax[0].legend(loc="upper right", fontsize=8)
ax[1].plot(k, u, lw=0.6, color="C2")
ax[1].set(ylabel="action u (a.u.)")
ax[2].semilogy(k, moving_mean(prediction_error), label="prediction error |y - y_hat|")
ax[2].semilogy(k, moving_mean(tracking_error), label="tracking error |y - r|")
ax[2].set(xlabel="time k (ticks)", ylabel="error (a.u.)")
ax[2].legend(loc="lower left", fontsize=8)
for a in ax:
    a.axvline(WARMUP, color="grey", lw=0.8)
fig.tight_layout()

# %%
# The numbers behind the picture
# ------------------------------
babble = slice(WARMUP - 100, WARMUP)
print(f"ticks {babble.start}-{babble.stop} (babbling): mean prediction error "
      f"{prediction_error[babble].mean():.2e}, mean tracking error "
      f"{tracking_error[babble].mean():.2e}")
print(f"last 100 ticks (controlling): mean prediction error "
      f"{prediction_error[-100:].mean():.2e}, mean tracking error {run.mae(last=100):.2e}")
# what the example says, checked: the perception learned before the motor area, then control
assert prediction_error[babble].mean() < 0.1 * tracking_error[babble].mean()
assert run.mae(last=100) < 0.01 * tracking_error[babble].mean()
